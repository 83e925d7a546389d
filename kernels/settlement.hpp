#pragma once
/// \file
/// Settlement-induced rail profile (docs/settlement.md): a static finite-element model
/// of the continuous rail (Hermite Euler–Bernoulli elements) on discrete elastic supports at the
/// sleepers, whose bases follow the rigidly rotated deck spans (bridge) or the ground
/// (embankments). The result is the EXTRA rail profile due to support settlement only (gravity
/// is not part of it, docs/model.md reference line); the dynamic model adds it to the random
/// irregularity.
///
/// Sign convention: displacements positive DOWNWARD, metres; x along the track, x = 0 at
/// support 0 (first abutment), the approach embankment is x < 0. Solver functions do no I/O.

#include <span>
#include <string>
#include <utility>
#include <vector>

#include "kernels/params.hpp"

namespace ttb {
struct ModelTables;
}

namespace ttb::irregularity {

/// How the rail's supports respond to the settlement (study key `settlement.model`,
/// docs/settlement.md):
///   kUnilateral  the ballast (sleeper–ballast on the embankment, sleeper–deck on the bridge)
///                carries compression only; the rail, sleepers and their dead weight are solved
///                by an active-set method and sleepers may hang (the default);
///   kLinear      every support bonded (ballast in tension too): the classic linear model;
///   kDeck        no model: the rail follows the deck (or ground) exactly, sharp kinks and a
///                full step at a settled abutment (an upper bound).
enum class SupportModel { kUnilateral, kLinear, kDeck };

/// The study-file spelling of a SupportModel: "unilateral", "linear", "deck".
const char* support_model_name(SupportModel m);
/// The SupportModel of a study-file name; throws ttb::InputError naming `key` otherwise.
SupportModel support_model_from_name(const std::string& name, const std::string& key);

/// Options of the static model.
struct SettlementOptions {
  /// Support model (see SupportModel).
  SupportModel model = SupportModel::kUnilateral;
  /// Hermite beam elements per sleeper bay (>= 1). With loads and springs only at the
  /// sleepers the cubic Hermite element is the exact Euler–Bernoulli solution between them,
  /// so refinement changes nothing but round-off (tested); it is kept for distributed loads.
  int elements_per_sleeper_bay = 2;
  /// true: rail clamped (w = 0, w' = 0) at both model ends, far on the embankments.
  /// false: free ends (no moment, no shear); the springs alone hold the rail.
  bool clamp_ends = true;
  /// Bound on the active-set iterations of the unilateral solve (solve_rail_on_seats); the
  /// solve throws std::runtime_error, naming the count, if the contact set has not settled.
  int max_active_set_iterations = 1000;
};

/// One rail seat (sleeper) of the dynamic model: its position, m, and whether it rests on the
/// deck (true) or on an embankment ballast block (false).
struct SleeperSeat {
  double x = 0.0;
  bool on_bridge = false;
};

/// A downward point load on the rail, for validation (Winkler check). x in m, force in N.
struct PointLoad {
  double x = 0.0;
  double force = 0.0;
};

/// Discrete elastic supports of a rail: one spring per sleeper (per rail seat).
struct RailSupports {
  std::vector<double> x;          ///< sleeper positions, m, strictly increasing (>= 2)
  std::vector<double> stiffness;  ///< series stiffness of each support, N/m, > 0
  std::vector<double> base;       ///< prescribed displacement of each spring base, m, downward
};

/// The solved rail: nodal deflections and rotations of the Hermite mesh, evaluable anywhere.
class RailSolution {
 public:
  RailSolution() = default;
  RailSolution(double bending_stiffness, std::vector<double> node_x, std::vector<double> w,
               std::vector<double> theta);

  /// Rail deflection w(x), m, downward; cubic Hermite interpolation inside elements (the
  /// exact beam solution between loaded/supported nodes). 0 outside [x_min, x_max].
  double deflection(double x_m) const;
  /// Slope w'(x), rad (downward deflection increasing with x is positive).
  double slope(double x_m) const;
  /// Bending moment M = -EI w''(x), N m, sagging positive (w is downward, so the sag under a
  /// downward load has w'' < 0 and M > 0). Inside an element w'' is linear; at a node the
  /// value of the element to the right is taken (the last node uses the element to its left).
  double moment(double x_m) const;

  const std::vector<double>& node_x() const { return node_x_; }     ///< mesh nodes, m
  const std::vector<double>& node_w() const { return w_; }          ///< nodal w, m
  const std::vector<double>& node_theta() const { return theta_; }  ///< nodal w', rad
  /// Mesh extent, m (0 for a default-constructed, empty solution).
  double x_min() const { return node_x_.empty() ? 0.0 : node_x_.front(); }
  double x_max() const { return node_x_.empty() ? 0.0 : node_x_.back(); }

 private:
  /// Index e of the element [node_x_[e], node_x_[e+1]] that holds x (x inside the mesh).
  std::size_t element_of(double x_m) const;

  double bending_stiffness_ = 0.0;  // EI, N m²
  std::vector<double> node_x_;      // m
  std::vector<double> w_;           // m
  std::vector<double> theta_;       // rad
};

/// The rail seats of a unilateral static model, one per sleeper: rail – pad (bilateral) –
/// sleeper (its dead weight) – foundation (compression only, or bonded) – base.
struct SeatSupports {
  std::vector<double> x;                     ///< sleeper positions, m, strictly increasing (>= 2)
  std::vector<double> pad_stiffness;         ///< pad, N/m, > 0
  std::vector<double> foundation_stiffness;  ///< ballast (+ subgrade in series), N/m, > 0
  /// Foundation surface where the foundation spring is unloaded, m, downward.
  std::vector<double> base;
  std::vector<double> sleeper_weight;  ///< dead weight hung on each pad, N, downward, >= 0
};

/// The state of every seat of a static solution.
struct SeatState {
  std::vector<double> seat_force;  ///< foundation force, N, compression positive (0 when open)
  std::vector<double> gap;         ///< sleeper above the foundation surface, m (0 in contact)
  std::vector<char> contact;       ///< 1: in contact (or bonded), 0: open (hanging sleeper)
  int iterations = 0;              ///< active-set iterations taken (1: the first guess held)
};

/// A static rail with the state of its seats.
struct SeatSolution {
  RailSolution rail;
  SeatState seats;
};

/// Rail (Hermite elements, EI in N m²) and sleepers on pads and foundations, under the rail's
/// own weight (N/m, downward) and point loads. `unilateral` = true: each foundation carries
/// compression only. With the sleeper z_i (downward), the foundation force is
/// F_i = k_f,i (z_i − b_i) where z_i ≥ b_i (contact) and 0 with gap b_i − z_i where z_i < b_i.
/// Solved by the primal–dual active-set method (semismooth Newton on the convex energy
/// Σ ½ k_f max(0, z − b)²): start all in contact; each iteration eliminates the sleepers
/// (contact: pad and foundation in series; open: the sleeper hangs on its pad), solves the
/// rail, then drops contacts with F < 0 and closes gaps with z > b; it stops when the set
/// does not change, which is the certificate: every seat in contact has F ≥ 0, every open one
/// a gap ≥ 0 (docs/settlement.md). Throws std::runtime_error after
/// options.max_active_set_iterations without a fixed point; ttb::InputError for bad input.
/// `unilateral` = false: every foundation bonded (one linear solve).
SeatSolution solve_rail_on_seats(double bending_stiffness, const SeatSupports& seats,
                                 double rail_weight_n_m, std::span<const PointLoad> loads,
                                 bool unilateral, const SettlementOptions& options = {});

/// Solves the static rail on discrete springs: assembles K (Hermite beam elements, EI in N m²,
/// `options.elements_per_sleeper_bay` per bay, springs k_i at the sleepers) and
/// f (point loads + k_i b_i) and solves K u = f with Eigen's SimplicialLDLT.
/// Point loads must lie inside [supports.x.front(), supports.x.back()]; a load between mesh
/// nodes is lumped to the nodes of its element by the consistent Hermite load vector (exact
/// for nodal loads; place loads on nodes for validation).
/// Throws ttb::InputError for non-positive EI or stiffness, non-increasing x, loads outside.
RailSolution solve_rail_on_supports(double bending_stiffness, const RailSupports& supports,
                                    std::span<const PointLoad> loads,
                                    const SettlementOptions& options = {});

/// x of each support 0..n, m (x = 0 at support 0). A pier with a joint gap sits at the gap
/// centre; span i runs from the end of the gap at support i to the start of the gap at
/// support i + 1 (abutments have no gap).
std::vector<double> support_positions(const ttb::BridgeParams& bridge);

/// Throws ttb::InputError unless every entry names a support 0..n (n = number of spans) at
/// most once and has a finite settlement. Also checks the bridge geometry (span lengths > 0,
/// joint gap >= 0, approach length > 0). Keys follow the study file (study/study.hpp):
/// `settlements[i].support`, `bridge.spans[i].length_m`, `bridge.approach_length_m`, ...
void validate_settlements(const ttb::BridgeParams& bridge,
                          std::span<const ttb::SupportSettlement> settlements);

/// Result of the settlement model: rail and deck (or ground) profile, downward, metres.
class SettlementProfile {
 public:
  SettlementProfile(RailSolution rail, std::vector<double> sleeper_x,
                    std::vector<double> span_start, std::vector<double> span_end,
                    std::vector<double> end_settlement_left,
                    std::vector<double> end_settlement_right, double approach_slab_m = 0.0);

  /// Settlement-induced rail profile at any x, m, downward (0 outside the model, where the
  /// rail lies undisturbed on the embankment).
  double rail(double x_m) const {
    return model_ == SupportModel::kDeck ? deck_within_model(x_m) : rail_.deflection(x_m);
  }
  /// Deck displacement at x (rigid rotation of the span between its two end settlements),
  /// ground (0) on the embankments, the pier's settlement inside a joint gap. At a span end
  /// on an abutment the span's value is returned (x = 0 and x = bridge end are on the deck).
  /// With an approach slab of length a (BridgeParams::approach_slab_length) the embankment
  /// within a of an abutment follows the slab: Δ_abutment (1 − |x − x_abutment|/a).
  double deck(double x_m) const;
  /// Rail bending moment -EI w''(x), N m, sagging positive, due to the settlement (NaN for
  /// SupportModel::kDeck, whose rail has kinks).
  double rail_moment(double x_m) const;

  /// The support model this profile was solved with.
  SupportModel model() const { return model_; }
  /// Per sleeper (sleeper_x()): foundation force of the settled track under dead weight, N,
  /// compression positive (negative only for kLinear: a bonded support in tension); empty for
  /// kDeck.
  const std::vector<double>& seat_force() const { return seats_.seat_force; }
  /// Per sleeper: gap under a hanging sleeper, m (0 in contact; always 0 for kLinear); empty
  /// for kDeck.
  const std::vector<double>& gap() const { return seats_.gap; }
  /// The settled seats' state (empty for kDeck).
  const SeatState& seats() const { return seats_; }

  const std::vector<double>& sleeper_x() const { return sleeper_x_; }  ///< m
  double x_min() const { return rail_.x_min(); }  ///< model start (first sleeper), m
  double x_max() const { return rail_.x_max(); }  ///< model end (last sleeper), m
  const RailSolution& rail_solution() const { return rail_; }

  /// Rail profile on the grid x0 + i dx, i = 0..out.size()-1 (m), for the dynamic run.
  void sample(double x0, double dx, std::span<double> out) const;

  /// This deck geometry with a solved rail (how solve_settlement assembles its result).
  SettlementProfile with_rail(RailSolution rail, std::vector<double> sleeper_x,
                              SupportModel model = SupportModel::kLinear, SeatState seats = {}) && {
    rail_ = std::move(rail);
    sleeper_x_ = std::move(sleeper_x);
    model_ = model;
    seats_ = std::move(seats);
    return std::move(*this);
  }

 private:
  RailSolution rail_;
  SupportModel model_ = SupportModel::kLinear;
  SeatState seats_;
  std::vector<double> sleeper_x_;
  std::vector<double> span_start_, span_end_;  // m
  std::vector<double> end_left_, end_right_;   // settlement of each span's ends, m
  double slab_ = 0.0;                          // approach slab length at each abutment, m

  // deck(x) inside [x_min, x_max], 0 outside (the kDeck rail).
  double deck_within_model(double x_m) const {
    return x_m < x_min() || x_m > x_max() ? 0.0 : deck(x_m);
  }
};

/// The per-rail-seat support stiffnesses are ttb::bridge_seat_stiffness() and
/// ttb::embankment_seat_stiffness() (kernels/track.hpp).

/// The discrete supports of the settlement model (what solve_settlement solves on):
/// sleepers at the positions of ttb::sleeper_grid() (the dynamic model's: span joints mid-bay)
/// over [-approach, bridge end + approach]; bridge stiffness on sleepers with 0 <= x <= bridge end,
/// embankment stiffness elsewhere (ballast and subgrade times ttb::transition_factor in a
/// transition zone, BridgeParams::transition_length); spring bases at the deck (or ground)
/// displacement. Validates like solve_settlement.
RailSupports settlement_supports(const ttb::BridgeParams& bridge, const ttb::TrackParams& track,
                                 std::span<const ttb::SupportSettlement> settlements);

/// The rail seats of a coupled model, from its element table (kernels/model.hpp): the
/// settlement model of a study solves on exactly the sleepers of the dynamic model.
std::vector<SleeperSeat> model_sleepers(const ttb::ModelTables& tables);

/// The unilateral seats of the settlement model on the given sleepers: pad k_pad; foundation
/// k_ballast on the bridge (base = deck(x)), k_ballast and k_subgrade in series on the
/// embankment (base = W_block / k_subgrade, the ballast block's weight on the subgrade);
/// sleeper weight = half sleeper mass × g. In a transition zone an embankment seat's ballast
/// and subgrade stiffness are f k (f = ttb::transition_factor at its x, the dynamic model's
/// per-seat factor), so base = W_block / (f k_subgrade). Validates like solve_settlement.
SeatSupports settlement_seats(const ttb::BridgeParams& bridge, const ttb::TrackParams& track,
                              std::span<const SleeperSeat> sleepers,
                              std::span<const ttb::SupportSettlement> settlements);

/// solve_settlement on the given sleepers (model_sleepers() of the study's model), with the
/// support model of options.model: kLinear as below; kUnilateral: the settled and the
/// unsettled track are each solved under dead weight by solve_rail_on_seats and the profile is
/// their difference (for a settlement that opens no gap it equals kLinear to round-off);
/// kDeck: rail(x) = deck(x).
SettlementProfile solve_settlement(const ttb::BridgeParams& bridge, const ttb::TrackParams& track,
                                   std::span<const SleeperSeat> sleepers,
                                   std::span<const ttb::SupportSettlement> settlements,
                                   const SettlementOptions& options = {});

/// Builds and solves the LINEAR settlement model on a uniform sleeper grid (stand-alone use and
/// tests; a study uses the overload above with its model's sleepers): sleepers at the positions of
/// ttb::sleeper_grid() (span joints mid-bay) over [-approach, bridge end + approach];
/// springs of bridge stiffness on sleepers with 0 <= x <= bridge end, embankment stiffness
/// elsewhere; spring bases at deck(x); no dead weight (linear: it does not change the
/// settlement part). options.model must be kLinear. Throws ttb::InputError on bad geometry,
/// stiffness or settlements.
SettlementProfile solve_settlement(const ttb::BridgeParams& bridge, const ttb::TrackParams& track,
                                   std::span<const ttb::SupportSettlement> settlements,
                                   const SettlementOptions& options = {});

}  // namespace ttb::irregularity
