// Cross-key checks and warnings (see checks.hpp), the settlement grid's cases and the bounce
// estimate the warnings use.
#include "study/checks.hpp"

#include <fmt/core.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "irregularity/spectrum.hpp"
#include "kernels/input_error.hpp"
#include "kernels/settlement.hpp"
#include "kernels/vehicle.hpp"
#include "kernels/vehicle_roll.hpp"
#include "study/text.hpp"

namespace ttb {
namespace {

// z with P(|Z| <= z) = confidence for a standard normal Z: bisection of erf(z/sqrt 2) =
// confidence on [0, 40] to the last bit (erf is increasing; 200 halvings exceed the 2^-52
// relative resolution of the bracket).
double two_sided_normal_quantile(double confidence) {
  double lo = 0.0, hi = 40.0;
  for (int i = 0; i < 200 && lo < hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid == lo || mid == hi) break;
    (std::erf(mid / std::numbers::sqrt2) < confidence ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace

namespace study_detail {

void rethrow_with_prefix(const InputError& e, const std::string& prefix) {
  if (e.key().empty()) throw InputError(prefix + ": " + e.what());
  throw InputError(prefix + "." + e.what());
}

namespace {

void require_increasing(const std::vector<double>& v, const std::string& key,
                        const std::string& unit) {
  for (std::size_t i = 1; i < v.size(); ++i)
    if (!(v[i] > v[i - 1]))
      throw InputError(fmt::format("{}[{}]", key, i), with_unit(v[i], unit),
                       fmt::format("must be > the previous value {} (strictly increasing)",
                                   with_unit(v[i - 1], unit)));
}

void validate_irregularity(const IrregularityConfig& irr, const InputFile* table) {
  if (!(irr.lambda_min_m < irr.lambda_max_m))
    throw InputError(
        "irregularity.lambda_min_m", with_unit(irr.lambda_min_m, "m"),
        fmt::format("must be < irregularity.lambda_max_m = {}", with_unit(irr.lambda_max_m, "m")));
  if (irr.dx_m > 0.5 * irr.lambda_min_m)
    throw InputError(
        "irregularity.dx_m", with_unit(irr.dx_m, "m"),
        fmt::format("must be <= irregularity.lambda_min_m / 2 = {} to resolve the band (Nyquist)",
                    with_unit(0.5 * irr.lambda_min_m, "m")));
  try {
    (void)irregularity::make_spectrum(irr.spectrum, irr.component,
                                      table ? &table->content : nullptr);
  } catch (const InputError& e) {
    rethrow_with_prefix(e, "irregularity");
  }
}

void validate_settlement_grid(const SettlementConfig& st, int n_spans) {
  require_increasing(st.values_mm, "settlement.values_mm", "mm");
  std::set<int> seen;
  for (std::size_t i = 0; i < st.supports.size(); ++i) {
    const int j = st.supports[i];
    if (j < 0 || j > n_spans)
      throw InputError(
          fmt::format("settlement.supports[{}]", i), std::to_string(j),
          fmt::format("must be a support index 0..{} (0 and {} are the abutments of the {} spans)",
                      n_spans, n_spans, n_spans));
    if (!seen.insert(j).second)
      throw InputError(fmt::format("settlement.supports[{}]", i), std::to_string(j),
                       "is listed twice");
  }
  const bool any_nonzero =
      std::any_of(st.values_mm.begin(), st.values_mm.end(), [](double v) { return v != 0.0; });
  if (any_nonzero && st.supports.empty())
    throw InputError("settlement.supports", "(missing)",
                     "required when settlement.values_mm has a non-zero value");
}

void validate_histograms(const Study& s) {
  const auto& values_mm = s.settlement.values_mm;
  for (std::size_t i = 0; i < s.output.histograms.size(); ++i) {
    const auto& c = s.output.histograms[i];
    if (std::find(s.speeds_kmh.begin(), s.speeds_kmh.end(), c.speed_kmh) == s.speeds_kmh.end())
      throw InputError(fmt::format("output.histograms[{}].speed_kmh", i),
                       with_unit(c.speed_kmh, "km/h"),
                       fmt::format("must be one of speeds_kmh ({})", join_numbers(s.speeds_kmh)));
    if (std::find(values_mm.begin(), values_mm.end(), c.settlement_mm) == values_mm.end())
      throw InputError(
          fmt::format("output.histograms[{}].settlement_mm", i), with_unit(c.settlement_mm, "mm"),
          fmt::format("must be one of settlement.values_mm ({})", join_numbers(values_mm)));
  }
}

void validate_model(const ModelParams& m, const SettlementConfig& st) {
  if (m.rails != 1 && m.rails != 2)
    throw InputError("model.rails", std::to_string(m.rails), "must be 1 or 2");
  if (m.rails == 2) {  // the roll data of every car (kernels/vehicle_roll.hpp)
    for (const CarParams& car : m.train.cars) builtin_roll_params(car, "train.consist");
  }
  const int order = m.metrics.filter_order;
  if (order != 2 && order != 4 && order != 6 && order != 8)
    throw InputError("metrics.filter_order", std::to_string(order), "must be 2, 4, 6 or 8");
  try {
    for (std::size_t i = 0; i < st.values_mm.size(); ++i) {
      const auto settlements = st.case_settlements(i);
      irregularity::validate_settlements(m.bridge, settlements);
    }
  } catch (const InputError& e) {
    rethrow_with_prefix(e, "settlement");
  }
}

// Settlement values that look like metres typed into values_mm: some value is non-zero and
// every non-zero |value| is below this, mm. 0.5 mm is less than the resolution of a levelling
// survey of a pier and far below any settlement a study would grade (codes limit 20-40 mm),
// while 0.5 m = 500 mm is more than any pier takes (so a metre value lands below it).
constexpr double kMetreLikeSettlementMm = 0.5;

void warn_car_types(const Study& s, std::vector<std::string>& out) {
  std::set<std::string> warned_types;
  for (const auto& car : s.model.train.cars) {
    if (!warned_types.insert(car.name).second) continue;
    const double f = carbody_bounce_frequency_hz(car);
    if (f < 0.5 || f > 2.0)
      out.push_back(
          fmt::format("car type \"{}\": estimated carbody bounce frequency {:.3g} Hz is outside "
                      "0.5-2 Hz; check "
                      "that suspension values are per axle box / air spring (docs/model.md)",
                      car.name, f));
  }
}

void warn_settlements(const Study& s, std::vector<std::string>& out) {
  const auto& values = s.settlement.values_mm;
  for (double v : values)
    if (std::abs(v) > 100.0)
      out.push_back(fmt::format(
          "settlement.values_mm has {} mm, above 100 mm: check the unit (mm, not m or µm)",
          number_text(v)));
  std::vector<std::string> as_mm;
  bool metre_like = true;
  for (double v : values) {
    if (v == 0.0) continue;
    if (!(std::abs(v) < kMetreLikeSettlementMm)) metre_like = false;
    as_mm.push_back(fmt::format("{:.6g}", v * 1000.0));
  }
  if (metre_like && !as_mm.empty())
    out.push_back(fmt::format(
        "settlement.values_mm = [{}]: every non-zero value is below {} mm; values_mm is in "
        "millimetres; did you mean {} mm?",
        join_numbers(values), number_text(kMetreLikeSettlementMm), fmt::join(as_mm, ", ")));
}

// The softest track of the study: a transition zone with bridge.transition_stiffness_factor < 1
// softens the ballast and subgrade near the abutments, and the critical speed falls with them.
TrackParams softest_track(const Study& s) {
  TrackParams t = s.model.track;
  const BridgeParams& b = s.model.bridge;
  if (b.transition_length > 0.0 && b.transition_stiffness_factor < 1.0) {
    t.ballast_stiffness *= b.transition_stiffness_factor;
    t.subgrade_stiffness *= b.transition_stiffness_factor;
  }
  return t;
}

void warn_speeds(const Study& s, std::vector<std::string>& out) {
  for (std::size_t i = 0; i < s.speeds_kmh.size(); ++i) {
    const double v = s.speeds_kmh[i];
    if (v < kLowestPlausibleSpeedKmh)
      out.push_back(fmt::format(
          "speeds_kmh[{}] = {} km/h is below {} km/h: the response is quasi-static there (a "
          "static analysis gives it) and the run takes steps in proportion to 1/v; check the "
          "unit (km/h)",
          i, number_text(v), number_text(kLowestPlausibleSpeedKmh)));
    else if (v > kHighestPlausibleSpeedKmh)
      out.push_back(fmt::format(
          "speeds_kmh[{}] = {} km/h is above {} km/h, beyond the speeds the built-in vehicle "
          "and track data describe (docs/config.md); the track's critical speed is {:.4g} km/h",
          i, number_text(v), number_text(kHighestPlausibleSpeedKmh),
          3.6 * track_critical_speed_m_s(softest_track(s))));
  }
}

void warn_sperling_record(const Study& s, std::vector<std::string>& out) {
  const double window_s = s.model.metrics.sperling_window_s;
  std::vector<std::string> short_at;
  for (double v : s.speeds_kmh) {
    const double record_s = counting_record_s(s.model, v / 3.6);
    if (record_s < window_s)
      short_at.push_back(fmt::format("{:.3g} s at {} km/h", record_s, number_text(v)));
  }
  if (short_at.empty()) return;
  const bool whole_run = s.model.metrics.window == CountingWindow::kWholeRun;
  out.push_back(fmt::format(
      "metrics.sperling_window_s = {} s is longer than the counting record ({}; metrics.window "
      "= \"{}\"): Sperling W is then evaluated over the shorter record as one window, not over "
      "{} s windows as the code asks; lengthen the record (metrics.window_extend_*_m, more "
      "spans) or shorten the window",
      number_text(window_s), fmt::join(short_at, ", "), whole_run ? "whole-run" : "wheel-on-bridge",
      number_text(window_s)));
}

void warn_realisations(const Study& s, std::vector<std::string>& out) {
  const double p = s.statistics.allowable.probability;
  const int needed = min_realisations_for(p, kExceedanceConfidence);
  if (s.realisations >= needed) return;
  const double z = two_sided_normal_quantile(kExceedanceConfidence);
  out.push_back(fmt::format(
      "realisations = {} cannot show the allowable-settlement target P <= {} "
      "(statistics.allowable.probability): even with no exceedance the {:g} % Wilson upper "
      "bound z^2/(n + z^2) is {:.3g}; showing it needs realisations >= {}",
      s.realisations, number_text(p), 100.0 * kExceedanceConfidence,
      z * z / (s.realisations + z * z), needed));
}

void validate_speeds(const Study& s) {
  const double v_cr = track_critical_speed_m_s(softest_track(s));
  for (std::size_t i = 0; i < s.speeds_kmh.size(); ++i)
    if (!(s.speeds_kmh[i] / 3.6 < v_cr))
      throw InputError(
          fmt::format("speeds_kmh[{}]", i), with_unit(s.speeds_kmh[i], "km/h"),
          fmt::format("must be < {:.4g} km/h, the critical speed of the track (beam on an elastic "
                      "foundation, v_cr = (4 k EI / m^2)^(1/4) from the track keys; the "
                      "moving-load model assumes sub-critical speed; docs/config.md)",
                      3.6 * v_cr));
}

}  // namespace

void validate(Study& s) {
  const auto& bridge = s.model.bridge;
  if (bridge.modes_per_span > 2 * bridge.elements_per_span)
    throw InputError("bridge.modes_per_span", std::to_string(bridge.modes_per_span),
                     fmt::format("must be <= 2 x bridge.elements_per_span = {} (the FE model's "
                                 "free degrees of freedom per span)",
                                 2 * bridge.elements_per_span));
  if (!(bridge.approach_slab_length < bridge.approach_length))
    throw InputError("bridge.approach_slab_length_m", with_unit(bridge.approach_slab_length, "m"),
                     fmt::format("must be < bridge.approach_length_m = {} (the slab lies on the "
                                 "modelled embankment)",
                                 with_unit(bridge.approach_length, "m")));
  if (!(bridge.transition_length < bridge.approach_length))
    throw InputError("bridge.transition_length_m", with_unit(bridge.transition_length, "m"),
                     fmt::format("must be < bridge.approach_length_m = {} (the graded zone lies "
                                 "on the modelled embankment)",
                                 with_unit(bridge.approach_length, "m")));
  require_increasing(s.speeds_kmh, "speeds_kmh", "km/h");
  validate_speeds(s);
  validate_irregularity(s.irregularity, s.input("irregularity.spectrum"));
  validate_settlement_grid(s.settlement, static_cast<int>(bridge.spans.size()));
  require_increasing(s.statistics.percentiles, "statistics.percentiles", "%");
  validate_histograms(s);
  validate_model(s.model, s.settlement);
  s.warnings = study_warnings(s);
}

}  // namespace study_detail

std::vector<SupportSettlement> SettlementConfig::make(const std::vector<int>& supports,
                                                      double value_mm) {
  std::vector<SupportSettlement> out;
  for (int j : supports) out.push_back(SupportSettlement{j, value_mm * 1e-3});
  return out;
}

std::vector<SupportSettlement> SettlementConfig::case_settlements(std::size_t index) const {
  return make(supports, values_mm.at(index));
}

// The physics lives in kernels/: the study only uses the estimate for its warning.
double carbody_bounce_frequency_hz(const CarParams& car) { return carbody_bounce_estimate_hz(car); }

double track_critical_speed_m_s(const TrackParams& t) {
  const double a = t.sleeper_spacing;
  const double k =
      1.0 / (1.0 / t.pad_stiffness + 1.0 / t.ballast_stiffness + 1.0 / t.subgrade_stiffness) /
      a;                                                           // N/m per m of rail
  const double EI = t.rail.youngs_modulus * t.rail.second_moment;  // N m²
  const double m = t.rail.mass_per_length + (t.half_sleeper_mass + t.ballast_mass) / a;  // kg/m
  return std::pow(4.0 * k * EI / (m * m), 0.25);
}

// The window of kernels/model.cpp (CoupledModel: x_lead0, x_rear0, travel, T.window_begin/end)
// in continuous time: wheels at t = 0 from the train geometry, the bridge end from the spans.
double counting_record_s(const ModelParams& p, double v) {
  const auto& cars = p.train.cars;
  if (cars.empty() || p.bridge.spans.empty() || !(v > 0.0)) return 0.0;
  double x_lead0 = -std::numeric_limits<double>::infinity();
  double x_rear0 = std::numeric_limits<double>::infinity();
  double centre = -p.solver.lead_in_m - wheelset_offsets(cars[0])[0];
  for (std::size_t c = 0; c < cars.size(); ++c) {
    if (c > 0) centre -= cars[c - 1].length;
    for (double off : wheelset_offsets(cars[c])) {
      x_lead0 = std::max(x_lead0, centre + off);
      x_rear0 = std::min(x_rear0, centre + off);
    }
  }
  double bridge_end = 0.0;
  for (const auto& span : p.bridge.spans) bridge_end += span.length;
  bridge_end += static_cast<double>(p.bridge.spans.size() - 1) * p.bridge.joint_gap;
  const double t_end = (bridge_end + p.solver.run_out_m - x_rear0) / v;
  const double t_ramp = p.solver.irregularity_ramp_m / v;
  if (p.metrics.window == CountingWindow::kWholeRun) return std::max(0.0, t_end - t_ramp);
  const double tb =
      std::max(t_ramp, std::max(0.0, (-p.metrics.window_extend_before_m - x_lead0) / v));
  const double te = std::min(t_end, (bridge_end + p.metrics.window_extend_after_m - x_rear0) / v);
  return std::max(0.0, te - tb);
}

int min_realisations_for(double probability, double confidence) {
  const double z = two_sided_normal_quantile(confidence);
  // n >= z² (1/p - 1); the ceiling, with the product rounded to 1e-9 first so that an exact
  // integer (e.g. z² = 4, p = 0.2: 16) is not pushed up by the last bit.
  const double n = z * z * (1.0 / probability - 1.0);
  return static_cast<int>(std::ceil(n - 1e-9 * std::max(1.0, n)));
}

std::vector<std::string> study_warnings(const Study& s) {
  std::vector<std::string> out;
  study_detail::warn_car_types(s, out);
  study_detail::warn_settlements(s, out);
  study_detail::warn_speeds(s, out);
  study_detail::warn_sperling_record(s, out);
  study_detail::warn_realisations(s, out);
  return out;
}

void print_warnings(const Study& study) {
  for (const auto& w : study.warnings) fmt::print(stderr, "ttb: warning: {}\n", w);
}

}  // namespace ttb
