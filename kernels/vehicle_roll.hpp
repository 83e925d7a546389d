#pragma once
/// \file
/// The car with roll (17 DOF) for the two-rail model (docs/model.md, "Two rails"; not yet used
/// by the passage). DOFs 0–9 are the vertical car of kernels/vehicle.hpp in ttb::CarDof order;
/// 10–16 are roll, rad: carbody φ_c (10), front and rear bogie φ_t1, φ_t2 (11, 12), wheelsets
/// φ_w1..φ_w4 (13–16, front first).
///
/// Geometry and signs: downward positive; lateral coordinate y positive to the LEFT; roll
/// positive when the left side goes down, so a point a metres ahead of a body centre and y
/// to its left moves z + a β + y φ. Primary spring–damper per axle box at y = ±b₁ (both
/// sides of each wheelset), secondary per air spring at y = ±b₂ (both sides of each bogie),
/// wheel–rail contact points at y = ±b₀ (left wheel +b₀). Roll is about the body's centre
/// line at its centre of mass: no lateral DOFs, no centre-of-gravity height (no gravity
/// stiffness in roll), no anti-roll bar; the suspension is vertical springs only.
///
/// CarParams gives suspension values per side (one axle box / one air spring), so each planar
/// element of car_connectivity() becomes two side elements of k, c each: for a car symmetric
/// about its centre line the vertical 10×10 block of K and C is assemble_car()'s bit for bit
/// and the roll block is decoupled from it exactly (tests/test_kernels_vehicle_roll.cpp).

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <string>

#include "kernels/input_error.hpp"
#include "kernels/layout.hpp"
#include "kernels/params.hpp"
#include "kernels/vehicle.hpp"

namespace ttb {

/// Roll inertias and lateral half distances of one car (docs/parameters.md, with sources).
struct CarRollParams {
  double carbody_roll_inertia = 0.0;     ///< I_cx, kg m²
  double bogie_roll_inertia = 0.0;       ///< I_tx, kg m² (one bogie)
  double wheelset_roll_inertia = 0.0;    ///< I_wx, kg m² (one wheelset)
  double primary_half_spacing = 1.05;    ///< b₁, m: axle box to the car's centre line
  double secondary_half_spacing = 1.01;  ///< b₂, m: air spring to the car's centre line
  double contact_half_spacing = 0.7465;  ///< b₀, m: half the distance of the contact points
};

/// Pioneer motor and trailer cars. No roll data of the Pioneer is published where we could
/// find it: the radii of gyration in roll and the lateral spacings are those of a Chinese EMU
/// of the same size (CRH6, 37.2 t carbody: I_cx 107.6 t m², bogie frame 2.70 t / 2.19 t m²,
/// wheelset 1.935 t / 0.95 t m², air-spring lateral span 2.02 m, primary lateral span 2.10 m,
/// rolling-circle span 1493 mm), each inertia scaled by the Pioneer body's mass:
/// I = M_Pioneer · I_CRH6 / M_CRH6. Source and cross-check: docs/parameters.md.
inline CarRollParams pioneer_motor_roll() {
  CarRollParams r;
  r.carbody_roll_inertia = 42400.0 * 107.6 / 37.2;  // 1.2264e5 kg m²
  r.bogie_roll_inertia = 3400.0 * 2.19 / 2.70;      // 2 758 kg m²
  r.wheelset_roll_inertia = 2200.0 * 0.95 / 1.935;  // 1 080 kg m²
  return r;
}
inline CarRollParams pioneer_trailer_roll() {
  CarRollParams r;
  r.carbody_roll_inertia = 44000.0 * 107.6 / 37.2;  // 1.2727e5 kg m²
  r.bogie_roll_inertia = 1700.0 * 2.19 / 2.70;      // 1 379 kg m²
  r.wheelset_roll_inertia = 1900.0 * 0.95 / 1.935;  // 932.8 kg m²
  return r;
}

/// The built-in roll parameters of a built-in car (by CarParams::name); InputError naming
/// `key` for a car without them.
inline CarRollParams builtin_roll_params(const CarParams& car, const std::string& key) {
  if (car.name == "pioneer-motor") return pioneer_motor_roll();
  if (car.name == "pioneer-trailer") return pioneer_trailer_roll();
  throw InputError(key, car.name,
                   "has no built-in roll parameters (pioneer-motor, pioneer-trailer have)");
}

inline constexpr int kRollCarDofs = kCarDofs + 1 + static_cast<int>(kBogiesPerCar) + kCarWheelsets;
static_assert(static_cast<std::size_t>(kRollCarDofs) == kRollDofsPerCar,
              "the 17-DOF car and the two-rail state layout agree on the DOF count");
inline constexpr int kRollCarBodyDofs = kCarBodyDofs + 1 + static_cast<int>(kBogiesPerCar);
inline constexpr int kCarbodyRoll = kCarDofs;  ///< φ_c
constexpr int bogie_roll(std::size_t b) { return kCarbodyRoll + 1 + static_cast<int>(b); }
constexpr int wheelset_roll(std::size_t j) {
  return kCarbodyRoll + 1 + static_cast<int>(kBogiesPerCar) + static_cast<int>(j);
}
/// Side elements per car: two air springs per bogie, two axle boxes per wheelset.
inline constexpr std::size_t kRollSuspensionElementsPerCar = 2 * kSuspensionElementsPerCar;
using RollCarMatrix = Eigen::Matrix<double, kRollCarDofs, kRollCarDofs>;
using RollCarVector = Eigen::Matrix<double, kRollCarDofs, 1>;

/// One end of a side element: bounce, pitch and roll DOF of the body (−1 if none), the
/// longitudinal offset a (m, ahead +) and lateral offset y (m, left +) from the body centre.
struct RollAttachment {
  int bounce = -1;
  int pitch = -1;
  int roll = -1;
  double offset = 0.0;
  double lateral = 0.0;
};

/// A vertical spring–damper on one side: deformation d = eᵀ q = z_lower(a, y) − z_upper(a, y)
/// with z(a, y) = z + a β + y φ; stiffness and damping per side (N/m, N s/m).
struct RollSuspensionElement {
  RollAttachment upper, lower;
  double stiffness = 0.0;
  double damping = 0.0;
};

/// The side elements of one car: secondary (bogie b, left then right, for b = 0, 1), then
/// primary (wheelset j, left then right, front first).
inline std::array<RollSuspensionElement, kRollSuspensionElementsPerCar> car_roll_connectivity(
    const CarParams& p, const CarRollParams& r) {
  const double lc = p.half_bogie_distance, lt = p.half_wheelbase;
  const double b1 = r.primary_half_spacing, b2 = r.secondary_half_spacing;
  constexpr double kLongitudinal[kWheelsetsPerBogie] = {+1.0, -1.0};  // front (ahead +), rear
  constexpr double kLateral[2] = {+1.0, -1.0};                        // left, right
  auto dof = [](std::size_t i) { return static_cast<int>(i); };
  std::array<RollSuspensionElement, kRollSuspensionElementsPerCar> e{};
  std::size_t n = 0;
  for (std::size_t b = 0; b < kBogiesPerCar; ++b)
    for (const double side : kLateral)
      e[n++] = {
          {dof(kCarbodyBounce), dof(kCarbodyPitch), kCarbodyRoll, kLongitudinal[b] * lc, side * b2},
          {dof(bogie_bounce(b)), -1, bogie_roll(b), 0.0, side * b2},
          p.secondary_stiffness,
          p.secondary_damping};
  for (std::size_t b = 0; b < kBogiesPerCar; ++b)
    for (std::size_t w = 0; w < kWheelsetsPerBogie; ++w)
      for (const double side : kLateral) {
        const std::size_t j = bogie_wheelset(b, w);
        e[n++] = {{dof(bogie_bounce(b)), dof(bogie_pitch(b)), bogie_roll(b), kLongitudinal[w] * lt,
                   side * b1},
                  {dof(wheelset_dof(j)), -1, wheelset_roll(j), 0.0, side * b1},
                  p.primary_stiffness,
                  p.primary_damping};
      }
  return e;
}

/// Mass (diagonal), stiffness and damping of the 17-DOF car.
struct RollCarMatrices {
  RollCarVector mass;
  RollCarMatrix stiffness;
  RollCarMatrix damping;
};

/// K += k e eᵀ, C += c e eᵀ over car_roll_connectivity(), e the element's incidence vector.
/// Each left/right pair is summed first and then added, in car_connectivity()'s element
/// order: the vertical entries of a pair are x + x = 2x, exactly the planar element's
/// (2k e) eᵀ, so for a laterally symmetric car the vertical 10×10 block is assemble_car()'s
/// bit for bit, and the vertical–roll coupling (k b − k b per pair) is exactly zero.
inline RollCarMatrices assemble_car_roll(const CarParams& p, const CarRollParams& r) {
  RollCarMatrices m;
  m.mass.setZero();
  m.mass.head<kCarDofs>() = assemble_car(p).mass;
  m.mass[kCarbodyRoll] = r.carbody_roll_inertia;
  for (std::size_t b = 0; b < kBogiesPerCar; ++b) m.mass[bogie_roll(b)] = r.bogie_roll_inertia;
  for (std::size_t j = 0; j < kWheelsetsPerCar; ++j)
    m.mass[wheelset_roll(j)] = r.wheelset_roll_inertia;
  m.stiffness.setZero();
  m.damping.setZero();
  auto incidence = [](const RollSuspensionElement& el) {
    RollCarVector e = RollCarVector::Zero();
    auto add = [&](const RollAttachment& at, double sign) {
      if (at.bounce >= 0) e[at.bounce] += sign;
      if (at.pitch >= 0) e[at.pitch] += sign * at.offset;
      if (at.roll >= 0) e[at.roll] += sign * at.lateral;
    };
    add(el.lower, +1.0);
    add(el.upper, -1.0);
    return e;
  };
  const auto elements = car_roll_connectivity(p, r);
  for (std::size_t n = 0; n < elements.size(); n += 2) {  // (left, right) pairs
    const RollSuspensionElement& left = elements[n];
    const RollSuspensionElement& right = elements[n + 1];
    const RollCarVector el = incidence(left), er = incidence(right);
    const RollCarMatrix k =
        left.stiffness * el * el.transpose() + right.stiffness * er * er.transpose();
    const RollCarMatrix c =
        left.damping * el * el.transpose() + right.damping * er * er.transpose();
    m.stiffness += k;
    m.damping += c;
  }
  return m;
}

/// Static state of the car on rigid level track: the 9 body DOFs (bounce, pitch, roll of the
/// carbody and bogies, in 17-DOF order restricted to the bodies) and the left/right wheel
/// loads of each wheelset, N, compression positive.
struct RollCarStatics {
  Eigen::Matrix<double, kRollCarBodyDofs, 1> body;  ///< q of the DOFs 0–5 and 10–12
  std::array<double, kWheelsetsPerCar> left{};
  std::array<double, kWheelsetsPerCar> right{};
};

/// Body DOF indices of RollCarStatics::body in the 17-DOF numbering.
inline std::array<int, kRollCarBodyDofs> roll_car_body_dofs() {
  return {0, 1, 2, 3, 4, 5, kCarbodyRoll, bogie_roll(0), bogie_roll(1)};
}

/// Gravity g (m/s²) and a roll moment `carbody_roll_moment` (N m, left side down +) on the
/// carbody; the wheelsets held level at z = 0, φ = 0. Solves K_bb q_b = f_b for the bodies,
/// then each wheelset's reactions: its bounce equation gives P_L + P_R = M_w g − (K q)_z,
/// its roll equation (contact forces push up at y = ±b₀) P_L − P_R = −(K q)_φ / b₀.
inline RollCarStatics car_roll_statics(const CarParams& p, const CarRollParams& r, double g,
                                       double carbody_roll_moment = 0.0) {
  const RollCarMatrices m = assemble_car_roll(p, r);
  const auto dofs = roll_car_body_dofs();
  Eigen::Matrix<double, kRollCarBodyDofs, kRollCarBodyDofs> kbb;
  Eigen::Matrix<double, kRollCarBodyDofs, 1> f = Eigen::Matrix<double, kRollCarBodyDofs, 1>::Zero();
  for (int i = 0; i < kRollCarBodyDofs; ++i) {
    for (int j = 0; j < kRollCarBodyDofs; ++j) kbb(i, j) = m.stiffness(dofs[i], dofs[j]);
    if (dofs[i] < kCarDofs && is_bounce_dof(static_cast<std::size_t>(dofs[i])))
      f[i] = m.mass[dofs[i]] * g;
  }
  f[6] = carbody_roll_moment;
  RollCarStatics s;
  s.body = kbb.ldlt().solve(f);
  const double b0 = r.contact_half_spacing;
  for (std::size_t j = 0; j < kWheelsetsPerCar; ++j) {
    double kq_z = 0.0, kq_phi = 0.0;
    for (int i = 0; i < kRollCarBodyDofs; ++i) {
      kq_z += m.stiffness(static_cast<int>(wheelset_dof(j)), dofs[i]) * s.body[i];
      kq_phi += m.stiffness(wheelset_roll(j), dofs[i]) * s.body[i];
    }
    const double sum = p.wheelset_mass * g - kq_z;  // P_L + P_R
    const double diff = -kq_phi / b0;               // P_L − P_R
    s.left[j] = 0.5 * (sum + diff);
    s.right[j] = 0.5 * (sum - diff);
  }
  return s;
}

/// Roll natural frequencies (Hz) of the car on rigid track (wheelsets held), closed form.
/// Per bogie the two air springs give a roll stiffness K_s = 2 k_s b₂² between carbody and
/// bogie, the four axle boxes K_p = 4 k_p b₁² between bogie and ground. The two bogies
/// rolling against each other leave the carbody still: ω² = (K_s + K_p)/I_t. Rolling
/// together (φ_t1 = φ_t2 = φ_t) with the carbody:
///   I_c φ̈_c = −2 K_s (φ_c − φ_t),   I_t φ̈_t = −K_s (φ_t − φ_c) − K_p φ_t,
/// so I_c I_t ω⁴ − (2 K_s I_t + (K_s + K_p) I_c) ω² + 2 K_s K_p = 0: the lower root is the
/// carbody roll mode, the upper the bogies' in-phase roll.
struct RollFrequencies {
  double carbody_hz = 0.0;
  double bogie_in_phase_hz = 0.0;
  double bogie_anti_phase_hz = 0.0;
};
inline RollFrequencies car_roll_frequencies(const CarParams& p, const CarRollParams& r) {
  const double ks = 2.0 * p.secondary_stiffness * r.secondary_half_spacing *
                    r.secondary_half_spacing;  // N m/rad per bogie
  const double kp = 2.0 * static_cast<double>(kWheelsetsPerBogie) * p.primary_stiffness *
                    r.primary_half_spacing * r.primary_half_spacing;  // N m/rad per bogie
  const double ic = r.carbody_roll_inertia, it = r.bogie_roll_inertia;
  const double a = ic * it, b = 2.0 * ks * it + (ks + kp) * ic, c = 2.0 * ks * kp;
  const double root = std::sqrt(b * b - 4.0 * a * c);
  const double w2_low = 2.0 * c / (b + root);  // the small root without cancellation
  const double w2_high = (b + root) / (2.0 * a);
  const double two_pi = 2.0 * std::numbers::pi;
  return {std::sqrt(w2_low) / two_pi, std::sqrt(w2_high) / two_pi,
          std::sqrt((ks + kp) / it) / two_pi};
}

}  // namespace ttb
