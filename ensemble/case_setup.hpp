#pragma once
/// \file
/// The ONE place that turns (study, speed index, settlement index, realisation indices) into
/// kernel input. `ttb run` and `ttb study` both go through it, so `ttb run` of (speed,
/// settlement, realisation) computes exactly the study's row for it.
///
/// Irregularity grid. Every model of a study (all speeds) reads η on ONE grid
/// x_i = eta_x0() + i·eta_dx(), i < eta_points(), with eta_dx = irregularity.dx_m. The grid
/// depends on the train, the bridge and solver.lead_in_m / run_out_m only, not on the speed
/// or on which speeds a command builds: it spans the rear-most wheel at t = 0
/// (leading wheel at −lead_in_m) to the leading wheel at the end of the run (last wheel
/// run_out_m past the last abutment), plus kGridMargin on both sides, with eta_x0 a multiple
/// of dx. Each model's [irregularity_x_min, irregularity_x_max] is checked to lie inside.
///
/// Random sample. The sample generator's grid is s_i = i·dx from 0 with the same number of
/// points; it is SHIFTED onto the model range: η_random(eta_x0 + i·dx) = s_i.
///
/// COMMON RANDOM NUMBERS: realisation k is the same track for every speed and every settlement
/// case, RandomKey{seed, case_index = 0, realisation = k, stream = 0}. Differences between
/// settlements (and speeds) at equal k are then differences of the mechanics, not of sampling
/// noise, which sharpens the comparison of neighbouring cases (the exceedance curve against
/// settlement is smooth, the allowable settlement stable); each case's own statistics are
/// unaffected. The flip side: neighbouring cases' estimates are correlated, so their
/// confidence intervals must not be combined as if independent.
///
/// η = random sample (if irregularity.enabled) + settlement-induced rail profile
/// (kernels/settlement.hpp, sampled on the same grid), m, positive downward (rail lower).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "irregularity/rails.hpp"
#include "irregularity/sample.hpp"
#include "kernels/model.hpp"
#include "kernels/seat_contact.hpp"
#include "kernels/settlement.hpp"
#include "study/study.hpp"

namespace ttb {

/// The standard normals of realisation k's random parameters (CaseSetup::parameter_normals).
std::vector<double> random_parameter_normals(const Study& study, std::uint64_t realisation);
/// Their values x_i = random_parameter_value(study.random[i], z_i), in each key's unit.
std::vector<double> random_parameter_values(const Study& study, std::uint64_t realisation);

/// Per-thread scratch of CaseSetup::fill_eta (one sample, a measured window, the FFT buffers).
class EtaScratch {
 public:
  EtaScratch() = default;

 private:
  friend class CaseSetup;
  std::vector<double> sample_;
  std::vector<double> measured_;  ///< a measured window on the grid
  std::vector<double> measured_right_, cross_level_, left_, right_;  ///< two-rail scratch
  irregularity::SampleGenerator::Workspace workspace_;
};

/// How many rails η is made for: one or two (left and right, docs/architecture.md "Two
/// rails"); a study's own is its model.rails.
enum class RailCount { kOne = 1, kTwo = 2 };

class CaseSetup {
 public:
  /// Margin of the irregularity grid beyond the wheel range on each side, m (covers the
  /// wheel travel of one time step and the kernel's interpolation stencil).
  static constexpr double kGridMargin = 5.0;

  /// Builds the CoupledModel of every speed of `study`, the settlement profile of every
  /// settlement case and the (shared, immutable) sample generator. Throws InputError for a
  /// model the kernel refuses (e.g. an unstable time step) or a band the grid cannot hold,
  /// so callers construct it BEFORE creating any output.
  /// η is made for the study's model.rails.
  explicit CaseSetup(const Study& study)
      : CaseSetup(study, study.model.rails == 2 ? RailCount::kTwo : RailCount::kOne) {}
  /// With RailCount::kTwo also the cross-level process (irregularity.cross_level: the
  /// family's cross-level spectrum, Philox stream irregularity::kCrossLevelStream; a PSD table
  /// has none, which is then an InputError naming irregularity.cross_level) for the two-rail
  /// η below.
  CaseSetup(const Study& study, RailCount rails);

  const Study& study() const { return study_; }
  std::size_t speed_count() const { return models_.size(); }
  std::size_t settlement_count() const { return settlement_eta_.size(); }
  double speed_kmh(std::size_t speed_index) const { return study_.speeds_kmh.at(speed_index); }
  double settlement_mm(std::size_t settlement_index) const {
    return study_.settlement.values_mm.at(settlement_index);
  }
  /// The coupled model at speed speeds_kmh[speed_index] (shared by all threads).
  const CoupledModel& model(std::size_t speed_index) const { return *models_.at(speed_index); }
  /// Settlement profile of a case; nullptr when the case has no settlement.
  const irregularity::SettlementProfile* settlement_profile(std::size_t settlement_index) const;

  double eta_x0() const { return eta_x0_; }  ///< m
  double eta_dx() const { return eta_dx_; }  ///< m
  std::size_t eta_points() const { return eta_points_; }
  /// Size of the lane-major η array for `lanes` lanes.
  std::size_t eta_size(std::size_t lanes) const { return eta_points_ * lanes; }
  /// The sample generator (nullptr if irregularity.enabled is false).
  const irregularity::SampleGenerator* generator() const { return generator_.get(); }

  /// Random key of realisation k (common random numbers: the same for every case).
  irregularity::RandomKey random_key(std::uint64_t realisation) const;

  /// Fills the lane-major η (eta[i·lanes + l], eta.size() == eta_size(lanes)) of settlement
  /// case `settlement_index` for lanes l < realisations.size() with realisation
  /// realisations[l]; lanes beyond (a partial last batch) repeat lane 0's η, so every lane
  /// computes finite numbers. 1 <= realisations.size() <= lanes. Thread-safe with one
  /// scratch per thread.
  void fill_eta(std::size_t settlement_index, std::span<const std::uint64_t> realisations,
                std::size_t lanes, std::span<double> eta, EtaScratch& scratch) const;

  /// The irregularity of realisation k on the grid without the settlement profile
  /// (out.size() == eta_points()): the random sample (zeros when irregularity.enabled is
  /// false) plus the measured geometry's vertical profile v = (left + right)/2 when the study
  /// has irregularity.profile (below).
  void random_irregularity(std::uint64_t realisation, std::span<double> out,
                           EtaScratch& scratch) const;

  // ---- two rails (RailCount::kTwo; docs/architecture.md "Two rails") ----
  //
  // Left and right rail of realisation k: v the vertical sample (the one-rail sample itself,
  // stream 0), Δz the cross-level sample (stream 2; zero without cross-level),
  //   left = v + Δz/2 (+ measured left), right = v − Δz/2 (+ measured right),
  // the same arithmetic as irregularity::RailPairGenerator. Without cross-level and with a
  // measured geometry whose rails are equal, left = right = random_irregularity(k) bit for bit:
  // the symmetric input that makes the two-rail model the one-rail model.

  RailCount rail_count() const { return rails_; }
  /// Size of the rail-major two-rail η for `lanes` lanes: 2·eta_points()·lanes.
  std::size_t eta_rails_size(std::size_t lanes) const { return 2 * eta_points_ * lanes; }
  /// The cross-level (Δz) generator; nullptr with one rail, without irregularity or without
  /// cross-level.
  const irregularity::SampleGenerator* cross_level_generator() const { return cross_level_.get(); }
  /// Both rails of realisation k without the settlement profile (sizes eta_points()).
  /// Precondition: rail_count() == kTwo (std::logic_error otherwise).
  void rail_irregularity(std::uint64_t realisation, std::span<double> left, std::span<double> right,
                         EtaScratch& scratch) const;
  /// fill_eta for two rails: eta[(r·eta_points() + i)·lanes + l], r = 0 left, 1 right, each
  /// rail plus the case's settlement profile (the deck settles without twist); lanes beyond
  /// realisations.size() repeat lane 0. eta.size() == eta_rails_size(lanes).
  void fill_eta_rails(std::size_t settlement_index, std::span<const std::uint64_t> realisations,
                      std::size_t lanes, std::span<double> eta, EtaScratch& scratch) const;
  /// The same with a given settlement profile on the grid (a realisation's own, as fill_eta).
  void fill_eta_rails(std::span<const double> settle, std::span<const std::uint64_t> realisations,
                      std::size_t lanes, std::span<double> eta, EtaScratch& scratch) const;

  // ---- η for the passage of this set-up's rail count ----
  /// eta_size (one rail) or eta_rails_size (two rails).
  std::size_t passage_eta_size(std::size_t lanes) const {
    return rails_ == RailCount::kTwo ? eta_rails_size(lanes) : eta_size(lanes);
  }
  /// fill_eta (one rail) or fill_eta_rails (two rails); eta.size() == passage_eta_size(lanes).
  void fill_passage_eta(std::span<const double> settle, std::span<const std::uint64_t> realisations,
                        std::size_t lanes, std::span<double> eta, EtaScratch& scratch) const {
    if (rails_ == RailCount::kTwo)
      fill_eta_rails(settle, realisations, lanes, eta, scratch);
    else
      fill_eta(settle, realisations, lanes, eta, scratch);
  }
  void fill_passage_eta(std::size_t settlement_index, std::span<const std::uint64_t> realisations,
                        std::size_t lanes, std::span<double> eta, EtaScratch& scratch) const {
    fill_passage_eta(settlement_on_grid(settlement_index), realisations, lanes, eta, scratch);
  }

  // ---- measured geometry (irregularity.profile, irregularity.profile_use) ----
  //
  // "base": the record at its own x, η_measured(eta_x0 + i·dx) = v(eta_x0 + i·dx), the same in
  // every realisation; the record must cover the grid. "windows": realisation k rides the
  // record from x_k = x_first + u_k·(x_last − x_first − L) on, L = (eta_points − 1)·dx the grid
  // length: η_measured(eta_x0 + i·dx) = v(x_k + i·dx). u_k ∈ [0, 1) is word 0 of the Philox
  // block {seed, kWindowTag; 0, k, 0, 0} (irregularity/normals.hpp), a pure function of
  // (seed, k): the same window in every case (common random numbers) and on every thread,
  // lane and rank. The record must be at least L long. v is linear between the record's rows.

  /// Philox key word 1 of the window offsets ("ttbWind").
  static constexpr std::uint64_t kWindowTag = 0x74746257696e6400ull;
  /// True when the study has a measured geometry.
  bool has_measured_profile() const { return measured_ != nullptr; }
  /// "base": v on the grid (eta_points() values, m), added to every realisation's random
  /// sample before the settlement; empty without a measured geometry or for "windows".
  std::span<const double> measured_base_on_grid() const { return measured_base_; }
  /// x in the record (m) that grid point 0 rides in realisation k: eta_x0() for "base", x_k
  /// above for "windows". Precondition: has_measured_profile().
  double measured_x0(std::uint64_t realisation) const;

  /// The static state of the rail seats of settlement case s for the passage
  /// (kernels/seat_contact.hpp), on the sleepers of model(): settlement.model = "unilateral":
  /// the seat forces and gaps of the settled track under dead weight (compression-only ballast,
  /// offsets set); "linear": the bonded seat forces (no offsets: bonded ballast); "deck": the
  /// dead-weight seat forces of the unsettled track (bonded). Also for cases without settlement.
  /// With unilateral ballast, initial_x is the train at rest on that track under the same law
  /// (kernels/seat_statics.hpp; empty where the bonded start already is that equilibrium).
  const FoundationPreload& foundation(std::size_t settlement_index) const {
    return foundation_.at(settlement_index);
  }

  /// The settlement profile of a case on the grid (eta_points() values, m).
  std::span<const double> settlement_on_grid(std::size_t settlement_index) const {
    return settlement_eta_.at(settlement_index);
  }

  // ---- random system parameters (study.random, study/random_params.hpp) ----

  /// True when the study has `[[random]]` parameters: every realisation then has its own
  /// model (realisation_model), and model()/settlement_on_grid() hold the NOMINAL values.
  bool has_random_parameters() const { return !study_.random.empty(); }
  std::size_t random_parameter_count() const { return study_.random.size(); }
  /// The standard normals of realisation k, one per random parameter (COMMON RANDOM NUMBERS:
  /// the same in every case): z_i = fill_standard_normals(DrawKey{seed, kParameterTag,
  /// i0 = random_parameter_stream(key_i), i1 = k}) word 0, i.e. Box–Muller of the first two
  /// uniforms of that Philox block (irregularity/normals.hpp).
  std::vector<double> parameter_normals(std::uint64_t realisation) const {
    return random_parameter_normals(study_, realisation);
  }
  /// x_i = random_parameter_value(study.random[i], z_i) of realisation k, in each key's unit.
  std::vector<double> parameter_values(std::uint64_t realisation) const {
    return random_parameter_values(study_, realisation);
  }

  /// The model of one (speed, settlement) case with the parameter values `values` (one per
  /// random parameter): the coupled model and the settlement profile on the grid (the static
  /// settlement solve depends on the track and bridge stiffness).
  struct RealisationModel {
    std::unique_ptr<CoupledModel> model;
    std::vector<double> settlement_eta;  ///< eta_points() values, m
    FoundationPreload seats;             ///< the settled track's rail seats (foundation())
  };
  RealisationModel realisation_model(std::size_t speed_index, std::size_t settlement_index,
                                     std::span<const double> values) const;

  /// fill_eta with an explicit settlement profile on the grid (a RealisationModel's).
  void fill_eta(std::span<const double> settlement_eta, std::span<const std::uint64_t> realisations,
                std::size_t lanes, std::span<double> eta, EtaScratch& scratch) const;

 private:
  Study study_;
  std::vector<std::unique_ptr<CoupledModel>> models_;
  std::vector<std::optional<irregularity::SettlementProfile>> profiles_;
  std::vector<std::vector<double>> settlement_eta_;
  std::vector<FoundationPreload> foundation_;
  std::unique_ptr<irregularity::SampleGenerator> generator_;
  std::unique_ptr<irregularity::MeasuredRailGeometry> measured_;
  std::vector<double> measured_base_;                             ///< "base": v on the grid, m
  std::vector<double> measured_base_left_, measured_base_right_;  ///< "base", two rails, m
  RailCount rails_ = RailCount::kOne;
  std::unique_ptr<irregularity::SampleGenerator> cross_level_;
  double window_range_m_ = 0.0;  ///< "windows": x_last − x_first − L, m (>= 0)
  std::unique_ptr<CoupledModel> make_model(const ModelParams& params, double v_kmh) const;
  std::vector<double> settlement_grid(const ModelParams& params, const CoupledModel& model,
                                      std::size_t settlement_index,
                                      std::optional<irregularity::SettlementProfile>* profile,
                                      FoundationPreload* seats) const;
  double eta_x0_ = 0.0, eta_dx_ = 0.0;
  std::size_t eta_points_ = 0;
};

/// x range (m) the wheels cover during a passage of `params` (speed-independent): rear-most
/// wheel at t = 0 to the leading wheel at the end. Used for the irregularity grid.
struct WheelRange {
  double x_min = 0.0;
  double x_max = 0.0;
};
WheelRange passage_wheel_range(const ModelParams& params);

}  // namespace ttb
