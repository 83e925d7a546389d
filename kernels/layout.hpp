#pragma once
/// \file
/// Topology of the coupled model in names: the DOFs of one car, the blocks of the global state
/// vector, and the one place where "both rails are identical" is spelled (docs/model.md).
///
/// Global state, lane-major, in block order:
///   vehicle  kDofsPerCar per car, car 0 (the leading car) first, each in CarDof order
///   rail     the nodes of the modelled rail, left to right, two DOFs each (w, h w')
///   sleepers one per sleeper position, left to right
///   ballast  one block per embankment sleeper (none under bridge sleepers)
///   modal    the modal coordinates of every span, span 0 first
/// With two modelled rails (StateLayout::make(..., rails = 2); docs/architecture.md "Two rails")
/// a car has kRollDofsPerCar DOFs (CarDof order, then roll), the rail and ballast blocks hold
/// the left rail's part and then the right rail's (rail-major, each rail contiguous), and the
/// sleeper block holds every sleeper's bounce and then every sleeper's roll.
/// Everything that indexes the state goes through StateLayout and CarDof; a second rail or
/// another DOF block is added here and in the blocks' force functions (kernels/forces.hpp).

#include <cstddef>
#include <stdexcept>
#include <string>

namespace ttb {

/// Rails carried by one track. Both rails are identical in the vertical model, so ONE rail is
/// modelled and everything the other rail contributes is this factor times the modelled rail:
/// a wheelset carries kRailsPerTrack wheels, a car has one suspension element per side (per
/// rail) at each attachment, the deck and the symmetric (static, stability) track system see
/// kRailsPerTrack times the modelled rail's forces, stiffnesses and masses. Dimensionless.
/// A two-rail model replaces every use of this constant with the second rail's own terms.
inline constexpr double kRailsPerTrack = 2.0;

/// Load per wheel (N) of a wheelset whose total vertical reaction is `axle_load_n` (N).
inline constexpr double wheel_load_from_axle(double axle_load_n) {
  return axle_load_n / kRailsPerTrack;
}

// ---- one car (Zhai's 10-DOF vertical car) ----
inline constexpr std::size_t kBogiesPerCar = 2;       ///< front (index 0) and rear
inline constexpr std::size_t kWheelsetsPerBogie = 2;  ///< front (index 0) and rear
inline constexpr std::size_t kWheelsetsPerCar = kBogiesPerCar * kWheelsetsPerBogie;
/// Carbody and bogies: bounce and pitch each.
inline constexpr std::size_t kBodyDofsPerCar = 2 + 2 * kBogiesPerCar;
inline constexpr std::size_t kDofsPerCar = kBodyDofsPerCar + kWheelsetsPerCar;
/// DOFs of one car with roll (two modelled rails): the kDofsPerCar vertical DOFs in CarDof
/// order, then roll of the carbody, of each bogie and of each wheelset (kernels/vehicle_roll.hpp
/// names them: kCarbodyRoll, bogie_roll, wheelset_roll).
inline constexpr std::size_t kRollDofsPerCar = kDofsPerCar + 1 + kBogiesPerCar + kWheelsetsPerCar;

/// The DOFs of one car, in state order. Bounce in m (down +), pitch in rad (nose-down +: a
/// point a metres ahead of a body centre moves z + a β).
enum CarDof : std::size_t {
  kCarbodyBounce = 0,     ///< z_c
  kCarbodyPitch = 1,      ///< β_c
  kFrontBogieBounce = 2,  ///< z_t1
  kFrontBogiePitch = 3,   ///< β_t1
  kRearBogieBounce = 4,   ///< z_t2
  kRearBogiePitch = 5,    ///< β_t2
  kFirstWheelset = 6,     ///< z_w1 (front); z_wj = kFirstWheelset + j − 1
};

/// Bounce DOF of bogie b (0 = front), pitch DOF = bogie_bounce(b) + 1.
constexpr std::size_t bogie_bounce(std::size_t b) { return kFrontBogieBounce + 2 * b; }
constexpr std::size_t bogie_pitch(std::size_t b) { return bogie_bounce(b) + 1; }
/// DOF of wheelset j of the car (0 = front).
constexpr std::size_t wheelset_dof(std::size_t j) { return kFirstWheelset + j; }
/// Wheelset w (0 = front) of bogie b.
constexpr std::size_t bogie_wheelset(std::size_t b, std::size_t w) {
  return b * kWheelsetsPerBogie + w;
}
/// True for the translational (bounce) DOFs of a car, which carry gravity.
constexpr bool is_bounce_dof(std::size_t i) {
  return i == kCarbodyBounce || (i < kBodyDofsPerCar && i % 2 == 0) || i >= kFirstWheelset;
}

/// A contiguous range of the state vector.
struct DofBlock {
  std::size_t begin = 0;  ///< first index
  std::size_t count = 0;  ///< number of DOFs
  constexpr std::size_t end() const { return begin + count; }
};

/// The blocks of the global state vector (file comment).
struct StateLayout {
  DofBlock vehicle;   ///< dofs_per_car per car
  DofBlock rail;      ///< rail DOFs of every modelled rail, rail-major
  DofBlock sleepers;  ///< sleeper bounce, one per sleeper position (then roll with two rails)
  DofBlock ballast;   ///< one per embankment sleeper and modelled rail, rail-major
  DofBlock modal;     ///< bridge modal coordinates
  std::size_t n_dof = 0;
  std::size_t rails = 1;  ///< modelled rails: 1 (symmetric track) or 2 (left, right)
  std::size_t dofs_per_car = kDofsPerCar;  ///< kDofsPerCar (one rail) or kRollDofsPerCar (two)
  std::size_t rail_dofs_per_rail = 0;      ///< rail DOFs of one modelled rail
  std::size_t n_sleepers = 0;              ///< sleeper positions (bounce DOFs)
  std::size_t ballast_per_rail = 0;        ///< ballast blocks under one modelled rail

  /// Blocks laid out one after the other in the order of the file comment. n_rail, n_ballast
  /// are per modelled rail; `rails` is 1 or 2 (std::invalid_argument otherwise). With one rail
  /// the layout is the one of the vertical model: same blocks, same indices.
  static constexpr StateLayout make(std::size_t n_cars, std::size_t n_rail, std::size_t n_sleepers,
                                    std::size_t n_ballast, std::size_t n_modal,
                                    std::size_t rails = 1) {
    if (rails != 1 && rails != 2) throw std::invalid_argument("StateLayout: rails must be 1 or 2");
    StateLayout s;
    s.rails = rails;
    s.dofs_per_car = rails == 1 ? kDofsPerCar : kRollDofsPerCar;
    s.rail_dofs_per_rail = n_rail;
    s.n_sleepers = n_sleepers;
    s.ballast_per_rail = n_ballast;
    s.vehicle = {0, s.dofs_per_car * n_cars};
    s.rail = {s.vehicle.end(), rails * n_rail};
    s.sleepers = {s.rail.end(), rails * n_sleepers};  // bounce; with two rails then roll
    s.ballast = {s.sleepers.end(), rails * n_ballast};
    s.modal = {s.ballast.end(), n_modal};
    s.n_dof = s.modal.end();
    return s;
  }
  /// Index of DOF d of car c (d < dofs_per_car).
  constexpr std::size_t car_dof(std::size_t c, std::size_t d) const {
    return vehicle.begin + dofs_per_car * c + d;
  }
  /// Index of DOF j of modelled rail r (0 = left; the only rail with one rail).
  constexpr std::size_t rail_dof(std::size_t r, std::size_t j) const {
    return rail.begin + rail_dofs_per_rail * r + j;
  }
  /// Bounce DOF of sleeper s.
  constexpr std::size_t sleeper_bounce(std::size_t s) const { return sleepers.begin + s; }
  /// Roll DOF of sleeper s (two rails only).
  constexpr std::size_t sleeper_roll(std::size_t s) const {
    return sleepers.begin + n_sleepers + s;
  }
  /// Ballast block b under modelled rail r.
  constexpr std::size_t ballast_block(std::size_t r, std::size_t b) const {
    return ballast.begin + ballast_per_rail * r + b;
  }
  /// First track DOF (rail, sleepers, ballast and modal blocks follow the vehicle).
  constexpr std::size_t track_begin() const { return rail.begin; }
};

/// True for the pitch DOFs of a car (rad; every other physical DOF is a length, m).
constexpr bool is_pitch_dof(std::size_t d) { return d < kBodyDofsPerCar && d % 2 == 1; }

/// Name of state index i by its block and index in the block, 0-based as in the state:
/// "car 2 carbody bounce", "car 0 rear bogie pitch", "car 1 wheelset 3", "rail node 123",
/// "rail node 123 rotation", "sleeper 40", "ballast block 7", "modal coordinate 5"; with two
/// rails also "car 0 carbody roll", "car 1 front bogie roll", "car 1 wheelset 2 roll",
/// "left rail node 17", "right rail node 17 rotation", "sleeper 40 roll", "right ballast
/// block 7". For messages (allocates).
inline std::string dof_name(const StateLayout& L, std::size_t i) {
  auto in = [](const DofBlock& b, std::size_t k) { return k >= b.begin && k < b.end(); };
  const bool two = L.rails == 2;
  auto side = [&](std::size_t k, std::size_t per_rail) {
    return !two ? std::string() : (k < per_rail ? "left " : "right ");
  };
  if (in(L.vehicle, i)) {
    const std::size_t c = (i - L.vehicle.begin) / L.dofs_per_car,
                      d = (i - L.vehicle.begin) % L.dofs_per_car;
    constexpr const char* kBody[kBodyDofsPerCar] = {"carbody bounce",     "carbody pitch",
                                                    "front bogie bounce", "front bogie pitch",
                                                    "rear bogie bounce",  "rear bogie pitch"};
    std::string what;
    if (d < kBodyDofsPerCar) {
      what = kBody[d];
    } else if (d < kDofsPerCar) {
      what = "wheelset " + std::to_string(d - kFirstWheelset);
    } else if (d == kDofsPerCar) {
      what = "carbody roll";
    } else if (d < kDofsPerCar + 1 + kBogiesPerCar) {
      what = d == kDofsPerCar + 1 ? "front bogie roll" : "rear bogie roll";
    } else {
      what = "wheelset " + std::to_string(d - kDofsPerCar - 1 - kBogiesPerCar) + " roll";
    }
    return "car " + std::to_string(c) + " " + what;
  }
  if (in(L.rail, i)) {  // two DOFs per rail node: deflection w, scaled rotation h w'
    const std::size_t k = i - L.rail.begin, r = k % L.rail_dofs_per_rail;
    return side(k, L.rail_dofs_per_rail) + "rail node " + std::to_string(r / 2) +
           (r % 2 == 0 ? "" : " rotation");
  }
  if (in(L.sleepers, i)) {
    const std::size_t k = i - L.sleepers.begin;
    return "sleeper " + std::to_string(k % L.n_sleepers) + (k < L.n_sleepers ? "" : " roll");
  }
  if (in(L.ballast, i)) {
    const std::size_t k = i - L.ballast.begin;
    return side(k, L.ballast_per_rail) + "ballast block " + std::to_string(k % L.ballast_per_rail);
  }
  if (in(L.modal, i)) return "modal coordinate " + std::to_string(i - L.modal.begin);
  return "state index " + std::to_string(i) + " (outside the layout)";
}

}  // namespace ttb
