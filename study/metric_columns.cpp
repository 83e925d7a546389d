#include "study/metric_columns.hpp"

#include <fmt/core.h>

#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "kernels/input_error.hpp"
#include "kernels/wheel_unloading.hpp"

namespace ttb {
namespace {

double per_index(const std::vector<double>& v, std::size_t i) {
  return i < v.size() ? v[i] : std::numeric_limits<double>::quiet_NaN();
}

const std::vector<MetricColumn>& scalar_columns() {
  static const std::vector<MetricColumn> columns = {
      {"wheel_load_reduction", "-",
       "max over wheels of (P_static - P_min)/P_static, low-passed loads", false,
       [](const PassageMetrics& m) { return m.wheel_load_reduction; }},
      {"carbody_acc_m_s2", "m/s^2",
       "peak |carbody vertical acceleration|, max of centre and above bogies", false,
       [](const PassageMetrics& m) { return m.carbody_acc_m_s2; }},
      {"sperling", "-", "vertical Sperling ride index W, max over cars and points", false,
       [](const PassageMetrics& m) { return m.sperling; }},
      {"deck_disp_mm", "mm", "peak |train-induced mid-span deck displacement|, max over spans",
       false, [](const PassageMetrics& m) { return m.deck_disp_mm; }},
      {"deck_acc_m_s2", "m/s^2", "peak |mid-span deck acceleration|, max over spans", false,
       [](const PassageMetrics& m) { return m.deck_acc_m_s2; }},
      {"contact_loss_count", "1",
       "transitions into loss of wheel-rail contact, summed over wheels (2 per wheelset)", true,
       [](const PassageMetrics& m) { return static_cast<double>(m.contact_loss_count); }},
      {"contact_loss_duration_s", "s", "time out of contact summed over wheels (2 per wheelset)",
       false, [](const PassageMetrics& m) { return m.contact_loss_duration_s; }},
      {"carbody_acc_centre_m_s2", "m/s^2", "peak |carbody acceleration| at the carbody centres",
       false, [](const PassageMetrics& m) { return m.carbody_acc_centre_m_s2; }},
      {"carbody_acc_bogie_m_s2", "m/s^2", "peak |carbody acceleration| above the bogie centres",
       false, [](const PassageMetrics& m) { return m.carbody_acc_bogie_m_s2; }},
      {"deck_deflection_to_span", "-", "max over spans of peak mid-span displacement / span length",
       false, [](const PassageMetrics& m) { return m.deck_deflection_to_span; }},
      {"min_wheel_load_n", "N", "smallest low-passed wheel load over all wheels", false,
       [](const PassageMetrics& m) { return m.min_wheel_load_N; }},
      {"max_wheel_load_n", "N", "largest low-passed wheel load over all wheels", false,
       [](const PassageMetrics& m) { return m.max_wheel_load_N; }},
      {"hanging_sleeper_impacts", "1",
       "closures (open to contact) of the rail seats that hang statically (2 seats per sleeper)",
       true,
       [](const PassageMetrics& m) { return static_cast<double>(m.hanging_sleeper_impacts); }},
      {"hanging_seat_force_n", "N", "largest ballast force at a statically hanging rail seat",
       false, [](const PassageMetrics& m) { return m.hanging_seat_force_N; }},
      {"peak_seat_force_n", "N", "largest ballast force under one rail seat, dead weight included",
       false, [](const PassageMetrics& m) { return m.peak_seat_force_N; }},
      {"wheel_load_reduction_raw", "-",
       "max over wheels of (P_static - P_min)/P_static, raw (unfiltered) loads", false,
       [](const PassageMetrics& m) { return m.wheel_load_reduction_raw; }},
      {"carbody_acc_raw_m_s2", "m/s^2",
       "peak |carbody vertical acceleration|, centre and above bogies, raw (unfiltered)", false,
       [](const PassageMetrics& m) { return m.carbody_acc_raw_m_s2; }},
      {"deck_acc_raw_m_s2", "m/s^2",
       "peak |mid-span deck acceleration|, max over spans, raw (unfiltered)", false,
       [](const PassageMetrics& m) { return m.deck_acc_raw_m_s2; }},
  };
  return columns;
}

const std::vector<MetricColumn>& two_rail_columns() {
  static const std::vector<MetricColumn> columns = {
      {"wheelset_unloading", "-",
       "max over wheelsets of the GB 5599-85 rate (P_high - P_low)/(P_high + P_low) of the two "
       "wheel loads, low-passed loads (two rails only)",
       false, [](const PassageMetrics& m) { return m.wheelset_unloading; }},
      {"wheelset_unloading_raw", "-",
       "max over wheelsets of the GB 5599-85 rate (P_high - P_low)/(P_high + P_low) of the two "
       "wheel loads, raw (unfiltered) loads (two rails only)",
       false, [](const PassageMetrics& m) { return m.wheelset_unloading_raw; }},
  };
  return columns;
}

}  // namespace

std::span<const MetricColumn> scalar_metric_columns() { return scalar_columns(); }

std::span<const MetricColumn> two_rail_metric_columns() { return two_rail_columns(); }

std::vector<std::string> metric_column_names() {
  std::vector<std::string> names;
  for (const auto& c : scalar_columns()) names.push_back(c.name);
  for (const auto& c : two_rail_columns()) names.push_back(c.name);
  return names;
}

const MetricColumn* find_metric_column(std::string_view name) {
  for (const auto& c : scalar_columns())
    if (c.name == name) return &c;
  for (const auto& c : two_rail_columns())
    if (c.name == name) return &c;
  return nullptr;
}

bool is_two_rail_metric(std::string_view name) {
  for (const auto& c : two_rail_columns())
    if (c.name == name) return true;
  return false;
}

void require_metric_for_rails(const std::string& key, const std::string& metric,
                              std::size_t rails) {
  if (rails != 2 && is_two_rail_metric(metric))
    throw InputError(key, "\"" + metric + "\"",
                     fmt::format("is a wheelset (two-rail) metric and the model has {} modelled "
                                 "rail(s): it needs model.rails = 2 (with one rail the GB 5599-85 "
                                 "rate is identically 0); use wheel_load_reduction instead",
                                 rails));
}

std::vector<MetricColumn> metric_table(std::size_t n_cars, std::size_t n_spans, std::size_t rails) {
  if (rails != 1 && rails != 2)
    throw std::invalid_argument(fmt::format("metric_table: rails = {}, must be 1 or 2", rails));
  std::vector<MetricColumn> t(scalar_columns().begin(), scalar_columns().end());
  if (rails == 2) t.insert(t.end(), two_rail_columns().begin(), two_rail_columns().end());
  for (std::size_t i = 0; i < n_cars; ++i)
    t.push_back(
        {fmt::format("wheel_load_reduction_car{}", i + 1), "-",
         fmt::format("wheel load reduction of car {} (running order)", i + 1), false,
         [i](const PassageMetrics& m) { return per_index(m.wheel_load_reduction_per_car, i); }});
  for (std::size_t i = 0; rails == 2 && i < n_cars; ++i)
    t.push_back(
        {fmt::format("wheelset_unloading_car{}", i + 1), "-",
         fmt::format("GB 5599-85 wheelset unloading rate of car {} (running order)", i + 1), false,
         [i](const PassageMetrics& m) { return per_index(m.wheelset_unloading_per_car, i); }});
  for (std::size_t j = 0; j < n_spans; ++j)
    t.push_back({fmt::format("deck_disp_mm_span{}", j + 1), "mm",
                 fmt::format("peak mid-span displacement of span {}", j + 1), false,
                 [j](const PassageMetrics& m) { return per_index(m.deck_disp_mm_per_span, j); }});
  for (std::size_t j = 0; j < n_spans; ++j)
    t.push_back({fmt::format("deck_acc_m_s2_span{}", j + 1), "m/s^2",
                 fmt::format("peak mid-span acceleration of span {}", j + 1), false,
                 [j](const PassageMetrics& m) { return per_index(m.deck_acc_m_s2_per_span, j); }});
  return t;
}

std::vector<MetricColumn> metric_table(const CoupledModel& model) {
  return metric_table(model.n_cars(), model.n_spans(), modelled_rails(model.tables()));
}

std::string format_metric_value(double value, bool integer) {
  if (std::isnan(value)) return "nan";
  if (integer && std::isfinite(value)) return fmt::format("{}", static_cast<long long>(value));
  std::array<char, 32> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  return std::string(buf.data(), res.ptr);
}

std::vector<CodeLimit> code_limits(const LimitsConfig& l, std::size_t rails) {
  std::vector<CodeLimit> limits = {
      {"wheel_load_reduction", "wheel_load_reduction", l.wheel_load_reduction, "-",
       "TB 10621-2014 / GB 5599: dynamic wheel load reduction rate <= 0.60"},
      {"wheel_load_reduction_danger", "wheel_load_reduction", l.wheel_load_reduction_danger, "-",
       "GB 5599-85 danger limit 0.65"},
      {"carbody_acc", "carbody_acc_m_s2", l.carbody_acc_g * kLimitGravity, "m/s^2",
       "TB 10621-2014: carbody vertical acceleration <= 0.13 g"},
      {"sperling_excellent", "sperling", l.sperling_excellent, "-", "GB 5599: W <= 2.5 excellent"},
      {"sperling_good", "sperling", l.sperling_good, "-", "GB 5599: W <= 2.75 good"},
      {"sperling_pass", "sperling", l.sperling_pass, "-", "GB 5599: W <= 3.0 pass"},
      {"deck_acc", "deck_acc_m_s2", l.deck_acc_g * kLimitGravity, "m/s^2",
       "EN 1990 Annex A2 A2.4.4.2.1: ballasted track <= 3.5 m/s²"},
      {"deck_deflection", "deck_deflection_to_span", 1.0 / l.deck_deflection_span_ratio, "-",
       "deflection <= span / deck_deflection_span_ratio (indicative, docs/config.md)"},
  };
  if (rails == 2) {
    // The GB 5599-85 limits are limits on the wheelset's rate; the same two keys set them for
    // both readings of ΔP/P̄ (docs/config.md).
    limits.push_back({"wheelset_unloading", "wheelset_unloading", l.wheel_load_reduction, "-",
                      "GB 5599-85: wheelset wheel load reduction rate <= 0.60"});
    limits.push_back({"wheelset_unloading_danger", "wheelset_unloading",
                      l.wheel_load_reduction_danger, "-", "GB 5599-85 danger limit 0.65"});
  }
  return limits;
}

std::vector<std::string> code_limit_names() {
  std::vector<std::string> names;
  for (const CodeLimit& l : code_limits(LimitsConfig{}, 2)) names.push_back(l.name);
  return names;
}

}  // namespace ttb
