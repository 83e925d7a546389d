// `ttb settlement`: the settlement-induced rail profile of one case (kernels/settlement.hpp)
// as CSV x_m,deck_m,rail_m over the whole model (and, with --supports, x_m,seat_force_N,gap_m
// per rail seat), optionally drawn by plots/plot_settlement.py.
// Everything is validated before the first byte is written; the profile, the seats and the plot
// are written to FILE.part and published together (io/staged_file.hpp, io::publish_all), so a
// failed run never leaves a complete-looking file or part of the set.
#include <fmt/core.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "app/commands.hpp"
#include "ensemble/output_dir.hpp"
#include "io/plot.hpp"
#include "io/staged_file.hpp"
#include "kernels/input_error.hpp"
#include "kernels/model.hpp"
#include "kernels/params.hpp"
#include "kernels/settlement.hpp"
#include "study/study.hpp"

namespace ttb::cli {
namespace {

namespace fs = std::filesystem;
namespace ti = ttb::irregularity;

constexpr std::size_t kMaxPoints = 10'000'000;  // CSV rows; guards against a typo in --dx

struct SettlementArgs {
  std::string study_path;
  std::string spans_text = "9x40";
  std::vector<int> supports;
  std::vector<double> deltas;  // m
  std::string out;
  std::string supports_out;  // --supports: x_m,seat_force_N,gap_m per rail seat
  std::string model_name;    // --model (default: the study's settlement.model)
  std::string plot;
  std::optional<double> dx;                      // m
  std::optional<double> approach;                // m
  std::optional<double> slab;                    // m, approach slab at each abutment
  std::optional<double> transition_length;       // m, graded foundation at each abutment
  std::optional<double> transition_factor;       // -, its stiffness factor at the abutment
  std::optional<double> gap;                     // m
  std::optional<double> pad, ballast, subgrade;  // N/m per rail seat
  int elements_per_bay = ti::SettlementOptions{}.elements_per_sleeper_bay;
  bool free_ends = false;
};

std::optional<double> parse_number(std::string_view s) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty()) return std::nullopt;
  return v;
}

/// `NxL` (N spans of L m, e.g. 9x40) or a comma list of span lengths in m (40,40,32).
std::vector<double> parse_spans(const std::string& text) {
  const std::string expected =
      "expected NxL (N spans of L m, e.g. 9x40) or a comma list of span lengths in m "
      "(e.g. 40,40,32)";
  std::vector<double> lengths;
  const auto x = text.find_first_of("xX");
  if (x != std::string::npos) {
    const std::string_view count_text(text.data(), x);
    const std::string_view length_text(text.data() + x + 1, text.size() - x - 1);
    int count = 0;
    const auto [end, ec] =
        std::from_chars(count_text.data(), count_text.data() + count_text.size(), count);
    const auto length = parse_number(length_text);
    if (ec != std::errc() || end != count_text.data() + count_text.size() || !length)
      throw InputError("--spans", text, expected);
    if (count < 1 || count > 10000)
      throw InputError("--spans", text, "the span count N must be 1..10000");
    lengths.assign(static_cast<std::size_t>(count), *length);
  } else {
    std::size_t start = 0;
    while (start <= text.size()) {
      const std::size_t comma = std::min(text.find(',', start), text.size());
      const auto length = parse_number(std::string_view(text).substr(start, comma - start));
      if (!length) throw InputError("--spans", text, expected);
      lengths.push_back(*length);
      start = comma + 1;
    }
  }
  for (std::size_t i = 0; i < lengths.size(); ++i)
    if (!(std::isfinite(lengths[i]) && lengths[i] > 0.0))
      throw InputError("--spans", text,
                       fmt::format("span {} has length {}: every span length must be > 0", i,
                                   with_unit(lengths[i], "m")));
  return lengths;
}

// Leaves a path whose directory does not exist to fail here, before anything is written.
void require_writable_location(const std::string& key, const std::string& path) {
  const fs::path parent = fs::absolute(fs::path(path)).parent_path();
  std::error_code ec;
  if (!fs::is_directory(parent, ec))
    throw InputError(key, path, "its directory " + parent.string() + " does not exist");
  if (fs::is_directory(fs::path(path), ec)) throw InputError(key, path, "is a directory");
  // A read-only or otherwise unwritable directory is refused here (exit 2), not when the CSV
  // is created after the solve.
  ttb::check_writable_dir(parent, key);
}

void run_settlement(const SettlementArgs& a, const CLI::App& sub) {
  // ---- parameters: defaults or the study's, then command-line overrides ----
  ModelParams model;
  std::string support_model = "unilateral";
  double speed_kmh = 200.0;  // the sleeper table does not depend on the speed (lead-in in m)
  if (!a.study_path.empty()) {
    const Study study = load_study(a.study_path);
    model = study.model;
    support_model = study.settlement.model;
    if (!study.speeds_kmh.empty()) speed_kmh = study.speeds_kmh.front();
  }
  if (!a.model_name.empty()) support_model = a.model_name;
  ttb::BridgeParams bridge = model.bridge;
  ttb::TrackParams track = model.track;
  if (a.study_path.empty() || sub.count("--spans") > 0) {
    const auto lengths = parse_spans(a.spans_text);
    const SpanParams like = bridge.spans.empty() ? SpanParams{} : bridge.spans.front();
    bridge.spans.assign(lengths.size(), like);
    for (std::size_t i = 0; i < lengths.size(); ++i) bridge.spans[i].length = lengths[i];
  }
  if (a.approach) {
    require(std::isfinite(*a.approach) && *a.approach > 0.0, "--approach", *a.approach, "m",
            "must be > 0");
    bridge.approach_length = *a.approach;
  }
  if (a.slab) {
    require(std::isfinite(*a.slab) && *a.slab >= 0.0 && *a.slab < bridge.approach_length,
            "--approach-slab", *a.slab, "m",
            fmt::format("must be >= 0 and below the approach length {} m", bridge.approach_length));
    bridge.approach_slab_length = *a.slab;
  }
  if (a.transition_length) {
    require(std::isfinite(*a.transition_length) && *a.transition_length >= 0.0 &&
                *a.transition_length < bridge.approach_length,
            "--transition-length", *a.transition_length, "m",
            fmt::format("must be >= 0 and below the approach length {} m", bridge.approach_length));
    bridge.transition_length = *a.transition_length;
  }
  if (a.transition_factor) {
    require(std::isfinite(*a.transition_factor) && *a.transition_factor > 0.0,
            "--transition-factor", *a.transition_factor, "", "must be a finite number > 0");
    bridge.transition_stiffness_factor = *a.transition_factor;
  }
  if (a.gap) {
    require(std::isfinite(*a.gap) && *a.gap >= 0.0, "--gap", *a.gap, "m", "must be >= 0");
    bridge.joint_gap = *a.gap;
  }
  auto stiffness = [](const std::optional<double>& v, const char* key, double& target) {
    if (!v) return;
    require(std::isfinite(*v) && *v > 0.0, key, *v, "N/m", "must be > 0");
    target = *v;
  };
  stiffness(a.pad, "--pad-stiffness", track.pad_stiffness);
  stiffness(a.ballast, "--ballast-stiffness", track.ballast_stiffness);
  stiffness(a.subgrade, "--subgrade-stiffness", track.subgrade_stiffness);
  require(a.elements_per_bay >= 1 && a.elements_per_bay <= 64, "--elements-per-bay",
          a.elements_per_bay, "", "must be 1..64");

  // ---- settlements ----
  if (a.supports.size() != a.deltas.size())
    throw InputError("--support/--delta",
                     fmt::format("{} / {}", a.supports.size(), a.deltas.size()),
                     "give one --delta (m) for every --support, in the same order");
  std::vector<SupportSettlement> settlements;
  for (std::size_t i = 0; i < a.supports.size(); ++i) {
    const int n = static_cast<int>(bridge.spans.size());
    if (a.supports[i] < 0 || a.supports[i] > n)
      throw InputError("--support", std::to_string(a.supports[i]),
                       fmt::format("must be a support index 0..{} (0 and {} are the abutments of "
                                   "{} spans)",
                                   n, n, n));
    require(std::isfinite(a.deltas[i]) && std::abs(a.deltas[i]) < 1.0, "--delta", a.deltas[i], "m",
            "must be finite and below 1 m in magnitude (the unit is metres: 0.03 = 30 mm)");
    settlements.push_back({a.supports[i], a.deltas[i]});
  }

  ti::SettlementOptions options;
  options.model = ti::support_model_from_name(support_model, "--model");
  options.elements_per_sleeper_bay = a.elements_per_bay;
  options.clamp_ends = !a.free_ends;
  if (!a.supports_out.empty() && options.model == ti::SupportModel::kDeck)
    throw InputError("--supports", a.supports_out,
                     "needs --model unilateral or linear (the deck model solves no supports)");
  ti::validate_settlements(bridge, settlements);
  // The sleepers of the dynamic model (its element table), so that the profile is solved on
  // exactly the rail seats the passage uses.
  model.bridge = bridge;
  model.track = track;
  const CoupledModel coupled(model, speed_kmh / 3.6);
  const ti::SettlementProfile profile = ti::solve_settlement(
      bridge, track, ti::model_sleepers(coupled.tables()), settlements, options);

  // ---- the output grid ----
  std::vector<double> xs;
  if (a.dx) {
    require(std::isfinite(*a.dx) && *a.dx > 0.0, "--dx", *a.dx, "m", "must be > 0");
    const double span = profile.x_max() - profile.x_min();
    require(span / *a.dx < static_cast<double>(kMaxPoints), "--dx", *a.dx, "m",
            fmt::format("gives more than {} points over {} m", kMaxPoints, span));
    const auto n = static_cast<std::size_t>(std::floor(span / *a.dx + 1e-9)) + 1;
    for (std::size_t i = 0; i < n; ++i)
      xs.push_back(profile.x_min() + static_cast<double>(i) * *a.dx);
  } else {
    xs = profile.sleeper_x();
  }

  require_writable_location("--out", a.out);
  if (!a.supports_out.empty()) require_writable_location("--supports", a.supports_out);
  if (!a.plot.empty()) require_writable_location("--plot", a.plot);

  // ---- write: the files are a set. Each is written to FILE.part and finished (flushed,
  // fsynced, closed, errors checked); the plot is drawn from the finished CSV into PLOT.part;
  // only then are all published (io::publish_all), so a failed write leaves none of them. A
  // plot that cannot be drawn is a warning (io/plot.hpp): its .part goes, the CSVs are published.
  io::StagedFile csv(a.out);
  std::unique_ptr<io::StagedFile> seats_file, plot_file;
  if (!a.supports_out.empty()) seats_file = std::make_unique<io::StagedFile>(a.supports_out);
  if (!a.plot.empty()) plot_file = std::make_unique<io::StagedFile>(a.plot);
  csv.write("x_m,deck_m,rail_m\n");
  for (double x : xs)
    csv.write(fmt::format("{:.6f},{:.9e},{:.9e}\n", x, profile.deck(x), profile.rail(x)));
  csv.finish();
  std::size_t hanging = 0;
  if (seats_file) {
    seats_file->write("x_m,seat_force_N,gap_m\n");
    const auto& xs_seat = profile.sleeper_x();
    for (std::size_t i = 0; i < xs_seat.size(); ++i) {
      seats_file->write(fmt::format("{:.6f},{:.9e},{:.9e}\n", xs_seat[i], profile.seat_force()[i],
                                    profile.gap()[i]));
      if (profile.gap()[i] > 0.0) ++hanging;
    }
    seats_file->finish();
  }
  if (plot_file) {
    if (io::run_plot_script({"plot_settlement.py",
                             {csv.part().string(), "--out", plot_file->part().string()},
                             a.plot + ".log",
                             {a.out, "--out", a.plot}})) {
      plot_file->finish();
    } else {
      plot_file.reset();
    }
  }
  io::publish_all({&csv, seats_file.get(), plot_file.get()});

  double peak = 0.0, peak_x = 0.0, worst = 0.0;
  for (double x : xs) {
    if (std::abs(profile.rail(x)) > std::abs(peak)) peak = profile.rail(x), peak_x = x;
    worst = std::max(worst, std::abs(profile.rail(x) - profile.deck(x)));
  }
  fmt::print(
      "ttb settlement ({} supports): {} points ({:.1f} .. {:.1f} m) -> {}; rail peak {:.3f} mm "
      "at x = {:.1f} m, largest |rail - deck| {:.3f} mm\n",
      ti::support_model_name(profile.model()), xs.size(), profile.x_min(), profile.x_max(), a.out,
      peak * 1e3, peak_x, worst * 1e3);
  if (!a.supports_out.empty())
    fmt::print("ttb settlement: {} rail seats -> {}; {} hanging (gap > 0)\n",
               profile.sleeper_x().size(), a.supports_out, hanging);
  if (plot_file) fmt::print("ttb settlement: plot -> {}\n", a.plot);
}

}  // namespace

void register_settlement_command(CLI::App& app) {
  auto args = std::make_shared<SettlementArgs>();
  auto* sub = app.add_subcommand(
      "settlement",
      "static rail profile due to support settlement: CSV x_m,deck_m,rail_m (downward, m), "
      "optionally the rail seats' forces and gaps");
  sub->add_option(
      "study", args->study_path,
      "study file (TOML): bridge and track parameters (default: docs/parameters.md values)");
  sub->add_option("--spans", args->spans_text,
                  "spans: NxL (e.g. 9x40) or a comma list of lengths in m (default 9x40, or the "
                  "study's)");
  sub->add_option("--support", args->supports, "settled support 0..n_spans (repeatable)")
      ->required();
  sub->add_option("--delta", args->deltas,
                  "settlement of the matching --support, m, downward (repeatable)")
      ->required();
  sub->add_option("--out", args->out, "output CSV file")->required();
  sub->add_option("--supports", args->supports_out,
                  "also write x_m,seat_force_N,gap_m per rail seat (compression positive, "
                  "dead weight included; gap > 0: a hanging sleeper)");
  sub->add_option("--model", args->model_name,
                  "support model: unilateral (compression-only ballast), linear (bonded) or "
                  "deck (rail = deck); default the study's settlement.model, else unilateral");
  sub->add_option("--plot", args->plot, "also draw deck and rail to this PNG");
  sub->add_option("--dx", args->dx, "output grid spacing, m (default: every sleeper)");
  sub->add_option("--approach", args->approach, "embankment length each side, m (default 60)");
  sub->add_option("--approach-slab", args->slab,
                  "transition zone: rigid approach slab at each abutment, m (default 0: none, "
                  "or the study's bridge.approach_slab_length_m)");
  sub->add_option("--transition-length", args->transition_length,
                  "transition zone: graded foundation over this length at each abutment, m "
                  "(default 0: none, or the study's bridge.transition_length_m)");
  sub->add_option("--transition-factor", args->transition_factor,
                  "ballast and subgrade stiffness at the abutment over the embankment's in that "
                  "zone (default 1, or the study's bridge.transition_stiffness_factor)");
  sub->add_option("--gap", args->gap, "gap between span ends at a pier, m (default 0)");
  sub->add_option("--pad-stiffness", args->pad, "pad stiffness per rail seat, N/m");
  sub->add_option("--ballast-stiffness", args->ballast, "ballast stiffness per rail seat, N/m");
  sub->add_option("--subgrade-stiffness", args->subgrade, "subgrade stiffness per rail seat, N/m");
  sub->add_option("--elements-per-bay", args->elements_per_bay,
                  "Hermite rail elements per sleeper bay (default 2; results are mesh-exact)");
  sub->add_flag("--free-ends", args->free_ends, "free rail ends instead of clamped");
  sub->callback([args, sub] { run_settlement(*args, *sub); });
}

}  // namespace ttb::cli
