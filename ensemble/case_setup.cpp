#include "ensemble/case_setup.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "irregularity/normals.hpp"
#include "irregularity/spectrum.hpp"
#include "kernels/input_error.hpp"
#include "kernels/seat_statics.hpp"
#include "kernels/two_rails.hpp"

namespace ttb {

WheelRange passage_wheel_range(const ModelParams& params) {
  const auto& cars = params.train.cars;
  // Leading wheel to rear-most wheel: half the first car's wheel base span ahead of its
  // centre, the centre spacings, and the last car's behind its centre.
  double lead_to_rear = cars.front().half_bogie_distance + cars.front().half_wheelbase +
                        cars.back().half_bogie_distance + cars.back().half_wheelbase;
  for (std::size_t i = 0; i + 1 < cars.size(); ++i) lead_to_rear += cars[i].length;
  const double bridge_end = irregularity::support_positions(params.bridge).back();
  return {-params.solver.lead_in_m - lead_to_rear,
          bridge_end + params.solver.run_out_m + lead_to_rear};
}

namespace {

/// The kernel names parameters by their struct fields (`solver.time_step`); the study file
/// by keys with units (`solver.time_step_s`). Rewrites the fields whose key differs.
std::string study_key_names(std::string message) {
  static const std::pair<std::string, std::string> kRenames[] = {
      {"solver.time_step", "solver.time_step_s"}};
  for (const auto& [field, key] : kRenames) {
    for (std::size_t pos = message.find(field); pos != std::string::npos;
         pos = message.find(field, pos + key.size())) {
      const std::size_t end = pos + field.size();
      const bool ident =
          end < message.size() &&
          (std::isalnum(static_cast<unsigned char>(message[end])) || message[end] == '_');
      if (!ident) message.replace(pos, field.size(), key);
    }
  }
  return message;
}

}  // namespace

CaseSetup::CaseSetup(const Study& study, RailCount rails) : study_(study), rails_(rails) {
  const ModelParams& params = study_.model;
  eta_dx_ = study_.irregularity.dx_m;

  // ---- the grid (speed-independent, see the header) ----
  const WheelRange range = passage_wheel_range(params);
  const double lo = range.x_min - kGridMargin;
  const double hi = range.x_max + kGridMargin;
  const double i0 = std::floor(lo / eta_dx_);
  eta_x0_ = i0 * eta_dx_;
  eta_points_ = static_cast<std::size_t>(std::ceil(hi / eta_dx_) - i0) + 1;

  // ---- models, one per speed (the kernel validates and may refuse, e.g. Δt) ----
  for (double v_kmh : study_.speeds_kmh) models_.push_back(make_model(params, v_kmh));

  // ---- settlement profiles, one per settlement case, sampled on the grid ----
  for (std::size_t s = 0; s < study_.settlement.values_mm.size(); ++s) {
    profiles_.emplace_back(std::nullopt);
    foundation_.emplace_back();
    settlement_eta_.push_back(
        settlement_grid(params, *models_.front(), s, &profiles_.back(), &foundation_.back()));
  }

  // ---- the sample generator (shared, immutable) ----
  if (study_.irregularity.enabled) {
    const auto& irr = study_.irregularity;
    const InputFile* table = study_.input("irregularity.spectrum");
    irregularity::SampleSpec spec;
    spec.length_m = static_cast<double>(eta_points_ - 1) * eta_dx_;
    spec.dx_m = eta_dx_;
    spec.lambda_min_m = irr.lambda_min_m;
    spec.lambda_max_m = irr.lambda_max_m;
    spec.random_amplitude = irr.random_amplitude;
    irregularity::SampleKeys keys;
    keys.length = "irregularity grid length_m";
    keys.dx = "irregularity.dx_m";
    keys.lambda_min = "irregularity.lambda_min_m";
    keys.lambda_max = "irregularity.lambda_max_m";
    std::shared_ptr<const irregularity::Spectrum> spectrum =
        irregularity::make_spectrum(irr.spectrum, irr.component, table ? &table->content : nullptr);
    generator_ = std::make_unique<irregularity::SampleGenerator>(spectrum, spec, keys);
    if (generator_->size() != eta_points_)
      throw std::logic_error(fmt::format("case set-up: sample has {} points, grid {}",
                                         generator_->size(), eta_points_));
    if (rails_ == RailCount::kTwo && irr.cross_level) {
      // As RailPairGenerator::from_family: a table holds no cross-level.
      if (table != nullptr)
        throw InputError("irregularity.cross_level", "true",
                         "a PSD table (" + irr.spectrum +
                             ") holds one spectrum and no cross-level; use german-low, "
                             "german-high or chinese-hsr, or set it to false");
      cross_level_ = std::make_unique<irregularity::SampleGenerator>(
          irregularity::make_spectrum(irr.spectrum, "cross-level"), spec, keys);
    }
  }

  // ---- the measured geometry, from the bytes load_study hashed ----
  if (!study_.irregularity.profile.empty()) {
    const InputFile* input = study_.input("irregularity.profile");
    if (input == nullptr)
      throw std::logic_error("case set-up: irregularity.profile has no entry in Study::inputs");
    measured_ = std::make_unique<irregularity::MeasuredRailGeometry>(
        irregularity::MeasuredRailGeometry::from_text(input->content, input->resolved_path));
    const double length = static_cast<double>(eta_points_ - 1) * eta_dx_;
    const double x_end = eta_x0_ + length;
    if (study_.irregularity.profile_use == "windows") {
      window_range_m_ = measured_->x_max() - measured_->x_min() - length;
      if (!(window_range_m_ >= 0.0))
        throw InputError("irregularity.profile", input->path,
                         fmt::format("covers {} m (x = {} to {} m) but a window must be as long "
                                     "as the run grid, {} m (x = {} to {} m)",
                                     measured_->x_max() - measured_->x_min(), measured_->x_min(),
                                     measured_->x_max(), length, eta_x0_, x_end));
    } else {
      if (eta_x0_ < measured_->x_min() || x_end > measured_->x_max())
        throw InputError("irregularity.profile", input->path,
                         fmt::format("covers x = {} to {} m but the run grid needs x = {} to {} "
                                     "m (profile_use = \"base\": the record at its own x, x = 0 "
                                     "at support 0)",
                                     measured_->x_min(), measured_->x_max(), eta_x0_, x_end));
      measured_base_.resize(eta_points_);
      measured_->resample_vertical(eta_x0_, eta_dx_, measured_base_);
      if (rails_ == RailCount::kTwo) {
        measured_base_left_.resize(eta_points_);
        measured_base_right_.resize(eta_points_);
        measured_->resample(eta_x0_, eta_dx_, measured_base_left_, measured_base_right_);
      }
    }
  }
}

double CaseSetup::measured_x0(std::uint64_t realisation) const {
  if (!measured_) throw std::logic_error("measured_x0: the study has no measured profile");
  if (study_.irregularity.profile_use != "windows") return eta_x0_;
  double u[1];
  irregularity::fill_uniforms(
      irregularity::DrawKey{.seed = study_.seed, .domain = kWindowTag, .i0 = 0, .i1 = realisation},
      u);
  return measured_->x_min() + u[0] * window_range_m_;
}

std::unique_ptr<CoupledModel> CaseSetup::make_model(const ModelParams& params, double v_kmh) const {
  std::unique_ptr<CoupledModel> model;
  try {
    model = std::make_unique<CoupledModel>(params, v_kmh / 3.6);
  } catch (const InputError& e) {
    throw InputError(study_key_names(e.what()));
  }
  const double x_end = eta_x0_ + static_cast<double>(eta_points_ - 1) * eta_dx_;
  if (model->irregularity_x_min() < eta_x0_ || model->irregularity_x_max() > x_end)
    throw std::logic_error(fmt::format(
        "case set-up: model at {} km/h needs irregularity on [{}, {}] m, grid is [{}, {}] m", v_kmh,
        model->irregularity_x_min(), model->irregularity_x_max(), eta_x0_, x_end));
  return model;
}

std::vector<double> CaseSetup::settlement_grid(
    const ModelParams& params, const CoupledModel& model, std::size_t s,
    std::optional<irregularity::SettlementProfile>* profile, FoundationPreload* seats) const {
  namespace ti = irregularity;
  auto settlements = study_.settlement.case_settlements(s);
  const bool any = std::any_of(settlements.begin(), settlements.end(),
                               [](const SupportSettlement& x) { return x.settlement != 0.0; });
  // On the dynamic model's own rail seats (the same for every speed: the grid is).
  const auto sleepers = ti::model_sleepers(model.tables());
  ti::SettlementOptions options;
  options.model = ti::support_model_from_name(study_.settlement.model, "settlement.model");
  std::vector<double> on_grid(eta_points_, 0.0);
  std::optional<ti::SettlementProfile> solved;
  if (any)
    solved.emplace(
        ti::solve_settlement(params.bridge, params.track, sleepers, settlements, options));
  // The seats for the passage: the settled track's (unilateral, linear) or, for the deck model
  // (which solves no seats) and a case without settlement, those of the track under dead weight.
  const ti::SettlementProfile* with_seats = solved ? &*solved : nullptr;
  std::optional<ti::SettlementProfile> dead_weight;
  if (with_seats == nullptr || options.model == ti::SupportModel::kDeck) {
    ti::SettlementOptions o = options;
    if (o.model == ti::SupportModel::kDeck) o.model = ti::SupportModel::kLinear;
    for (auto& x : settlements) x.settlement = 0.0;
    dead_weight.emplace(
        ti::solve_settlement(params.bridge, params.track, sleepers, settlements, o));
    with_seats = &*dead_weight;
  }
  seats->preload_n = with_seats->seat_force();
  seats->offset_n.clear();
  if (options.model == ti::SupportModel::kUnilateral) {
    const auto& rail_seats = model.tables().track.seats;
    seats->offset_n.resize(seats->preload_n.size());
    for (std::size_t i = 0; i < seats->offset_n.size(); ++i) {
      const double k = rail_seats[i].ballast_element.k_n_m;  // N/m per rail seat (graded)
      seats->offset_n[i] = seats->preload_n[i] - k * with_seats->gap()[i];
    }
    // The train at rest on that track under the same law (empty: the bonded start is it).
    if (model.tables().layout.rails == 2) {
      // Laterally symmetric cars on a track that settles without twist: the seated statics
      // is symmetric, the one-rail model's on both rails with zero roll (exact;
      // kernels/two_rails.hpp).
      ModelParams p1 = model.params();
      p1.rails = 1;
      const CoupledModel one(p1, model.speed());
      const std::vector<double> x1 = solve_seated_statics(one, *seats).x;
      seats->initial_x.clear();
      if (!x1.empty()) {
        seats->initial_x.assign(model.n_dof(), 0.0);
        symmetric_state_to_two_rails(one.tables().layout, model.tables().layout, x1.data(),
                                     seats->initial_x.data());
      }
    } else {
      seats->initial_x = solve_seated_statics(model, *seats).x;
    }
  }
  if (!any) return on_grid;
  solved->sample(eta_x0_, eta_dx_, on_grid);
  if (profile != nullptr) *profile = std::move(solved);
  return on_grid;
}

std::vector<double> random_parameter_normals(const Study& study, std::uint64_t realisation) {
  // Philox key word 1 of the random parameters' streams ("ttbParm").
  constexpr std::uint64_t kParameterTag = 0x7474625061726d00ull;
  std::vector<double> z(study.random.size());
  double one[1];
  for (std::size_t i = 0; i < z.size(); ++i) {
    irregularity::fill_standard_normals(
        irregularity::DrawKey{.seed = study.seed,
                              .domain = kParameterTag,
                              .i0 = random_parameter_stream(study.random[i].key),
                              .i1 = realisation},
        one);
    z[i] = one[0];
  }
  return z;
}

std::vector<double> random_parameter_values(const Study& study, std::uint64_t realisation) {
  std::vector<double> x = random_parameter_normals(study, realisation);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = random_parameter_value(study.random[i], x[i]);
  return x;
}

CaseSetup::RealisationModel CaseSetup::realisation_model(std::size_t speed_index,
                                                         std::size_t settlement_index,
                                                         std::span<const double> values) const {
  const Study s = with_parameter_values(study_, values);
  RealisationModel out;
  out.model = make_model(s.model, study_.speeds_kmh.at(speed_index));
  out.settlement_eta = settlement_grid(s.model, *out.model, settlement_index, nullptr, &out.seats);
  return out;
}

const irregularity::SettlementProfile* CaseSetup::settlement_profile(std::size_t s) const {
  const auto& p = profiles_.at(s);
  return p ? &*p : nullptr;
}

irregularity::RandomKey CaseSetup::random_key(std::uint64_t realisation) const {
  irregularity::RandomKey key;
  key.seed = study_.seed;
  key.case_index = 0;  // common random numbers: the same track in every case
  key.realisation = realisation;
  key.stream = 0;  // vertical
  return key;
}

void CaseSetup::random_irregularity(std::uint64_t realisation, std::span<double> out,
                                    EtaScratch& scratch) const {
  if (out.size() != eta_points_) throw std::invalid_argument("random_irregularity: wrong size");
  if (generator_) {
    generator_->generate(random_key(realisation), out, scratch.workspace_);
  } else {
    std::fill(out.begin(), out.end(), 0.0);
  }
  if (!measured_) return;
  if (!measured_base_.empty()) {
    for (std::size_t i = 0; i < eta_points_; ++i) out[i] += measured_base_[i];
    return;
  }
  // "windows": the record from x_k on (added, like the base; load_study makes the random
  // part zero here, and 0 + v = v exactly).
  scratch.measured_.resize(eta_points_);
  measured_->resample_vertical(measured_x0(realisation), eta_dx_, scratch.measured_);
  for (std::size_t i = 0; i < eta_points_; ++i) out[i] += scratch.measured_[i];
}

void CaseSetup::fill_eta(std::size_t settlement_index, std::span<const std::uint64_t> realisations,
                         std::size_t lanes, std::span<double> eta, EtaScratch& scratch) const {
  fill_eta(settlement_eta_.at(settlement_index), realisations, lanes, eta, scratch);
}

void CaseSetup::fill_eta(std::span<const double> settle,
                         std::span<const std::uint64_t> realisations, std::size_t lanes,
                         std::span<double> eta, EtaScratch& scratch) const {
  if (realisations.empty() || realisations.size() > lanes || eta.size() != eta_size(lanes) ||
      settle.size() != eta_points_)
    throw std::invalid_argument("fill_eta: bad realisations/lanes/eta/settlement size");
  scratch.sample_.resize(eta_points_);
  for (std::size_t l = 0; l < lanes; ++l) {
    if (l < realisations.size()) {
      random_irregularity(realisations[l], scratch.sample_, scratch);
      for (std::size_t i = 0; i < eta_points_; ++i)
        eta[i * lanes + l] = scratch.sample_[i] + settle[i];
    } else {
      for (std::size_t i = 0; i < eta_points_; ++i) eta[i * lanes + l] = eta[i * lanes];
    }
  }
}

void CaseSetup::rail_irregularity(std::uint64_t realisation, std::span<double> left,
                                  std::span<double> right, EtaScratch& scratch) const {
  if (rails_ != RailCount::kTwo)
    throw std::logic_error("rail_irregularity: the case set-up was made for one rail");
  if (left.size() != eta_points_ || right.size() != eta_points_)
    throw std::invalid_argument("rail_irregularity: wrong size");
  if (generator_) {
    generator_->generate(random_key(realisation), left, scratch.workspace_);
  } else {
    std::fill(left.begin(), left.end(), 0.0);
  }
  if (cross_level_) {
    irregularity::RandomKey key = random_key(realisation);
    key.stream = irregularity::kCrossLevelStream;
    scratch.cross_level_.resize(eta_points_);
    cross_level_->generate(key, scratch.cross_level_, scratch.workspace_);
    for (std::size_t i = 0; i < eta_points_; ++i) {
      const double v = left[i];
      const double half = 0.5 * scratch.cross_level_[i];  // Δz/2, exact scaling
      left[i] = v + half;
      right[i] = v - half;
    }
  } else {
    std::copy(left.begin(), left.end(), right.begin());
  }
  if (!measured_) return;
  if (!measured_base_left_.empty()) {
    for (std::size_t i = 0; i < eta_points_; ++i) {
      left[i] += measured_base_left_[i];
      right[i] += measured_base_right_[i];
    }
    return;
  }
  scratch.measured_.resize(eta_points_);
  scratch.measured_right_.resize(eta_points_);
  measured_->resample(measured_x0(realisation), eta_dx_, scratch.measured_,
                      scratch.measured_right_);
  for (std::size_t i = 0; i < eta_points_; ++i) {
    left[i] += scratch.measured_[i];
    right[i] += scratch.measured_right_[i];
  }
}

void CaseSetup::fill_eta_rails(std::size_t settlement_index,
                               std::span<const std::uint64_t> realisations, std::size_t lanes,
                               std::span<double> eta, EtaScratch& scratch) const {
  fill_eta_rails(settlement_eta_.at(settlement_index), realisations, lanes, eta, scratch);
}

void CaseSetup::fill_eta_rails(std::span<const double> settle,
                               std::span<const std::uint64_t> realisations, std::size_t lanes,
                               std::span<double> eta, EtaScratch& scratch) const {
  if (settle.size() != eta_points_)
    throw std::invalid_argument("fill_eta_rails: settlement profile size != eta_points()");
  if (realisations.empty() || realisations.size() > lanes || eta.size() != eta_rails_size(lanes))
    throw std::invalid_argument("fill_eta_rails: bad realisations/lanes/eta size");
  scratch.left_.resize(eta_points_);
  scratch.right_.resize(eta_points_);
  const std::size_t n = eta_points_;
  for (std::size_t l = 0; l < lanes; ++l) {
    if (l < realisations.size()) {
      rail_irregularity(realisations[l], scratch.left_, scratch.right_, scratch);
      for (std::size_t i = 0; i < n; ++i) {
        eta[i * lanes + l] = scratch.left_[i] + settle[i];
        eta[(n + i) * lanes + l] = scratch.right_[i] + settle[i];
      }
    } else {
      for (std::size_t i = 0; i < 2 * n; ++i) eta[i * lanes + l] = eta[i * lanes];
    }
  }
}

}  // namespace ttb
