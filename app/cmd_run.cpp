// `ttb run STUDY.toml --speed KMH --settlement MM [--support J] [--realisation K] [--smooth]
//          [--profile FILE] [--lanes 1|W] [--history-every N] --out DIR [--force]`
// One passage of one realisation: DIR/metrics.csv (one row, the metric_columns table),
// DIR/history.h5 (time histories with "units" attributes), DIR/study_resolved.toml, and the
// metrics on stdout. Everything (study, arguments, model set-up incl. the stability check) is
// validated BEFORE DIR is created; files are written under temporary names and renamed, with
// metrics.csv last, so a DIR with metrics.csv is complete.
#include <fmt/core.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "app/commands.hpp"
#include "ensemble/case_setup.hpp"
#include "ensemble/output_dir.hpp"
#include "io/hdf5.hpp"
#include "io/staged_file.hpp"
#include "kernels/input_error.hpp"
#include "kernels/ops.hpp"
#include "kernels/passage.hpp"
#include "kernels/settlement.hpp"
#include "study/metric_columns.hpp"
#include "study/study.hpp"
#include "ttb_version.hpp"

namespace ttb::cli {
namespace {

namespace fs = std::filesystem;

// The one case to run (speed, settlement, realisation), how, and where its files go.
struct RunArgs {
  double speed_kmh = 0.0;      // km/h
  double settlement_mm = 0.0;  // mm, downward
  std::vector<int> supports;   // settled supports; empty: the study's
  std::uint64_t realisation = 0;
  bool smooth = false;
  std::string profile;  // measured geometry replacing the random irregularity; empty: none
  int lanes = 1;
  int history_every = 10;  // time steps per record
  std::string study_path;
  std::string out;
  bool force = false;
};

/// The study reduced to the one case of the arguments (checked with the arguments' names).
Study single_case_study(const Study& study, const RunArgs& a) {
  require(a.speed_kmh > 0.0 && std::isfinite(a.speed_kmh), "--speed", a.speed_kmh, "km/h",
          "must be > 0");
  require(std::isfinite(a.settlement_mm), "--settlement", a.settlement_mm, "mm", "must be finite");
  require(a.history_every >= 1, "--history-every", a.history_every, "steps", "must be >= 1");
  const int w = static_cast<int>(kLanes<Batch>);
  if (a.lanes != 1 && a.lanes != w)
    throw InputError("--lanes", std::to_string(a.lanes),
                     fmt::format("must be 1 (scalar kernel) or {} (this build's SIMD batch, lane 0 "
                                 "reported: the arithmetic of `ttb study`)",
                                 w));
  Study s = study;
  s.speeds_kmh = {a.speed_kmh};
  s.settlement.values_mm = {a.settlement_mm};
  const int n_spans = static_cast<int>(s.model.bridge.spans.size());
  if (!a.supports.empty()) {
    for (int j : a.supports)
      if (j < 0 || j > n_spans)
        throw InputError("--support", std::to_string(j),
                         fmt::format("must be a support index 0..{} (0 and {} are the abutments)",
                                     n_spans, n_spans));
    s.settlement.supports = a.supports;
  }
  if (a.settlement_mm != 0.0 && s.settlement.supports.empty())
    throw InputError("--support", "(missing)",
                     "required: the study lists no settled support (settlement.supports)");
  try {
    const auto settlements = s.settlement.case_settlements(0);
    irregularity::validate_settlements(s.model.bridge, settlements);
  } catch (const InputError& e) {
    throw InputError(std::string("--support/--settlement: ") + e.what());
  }
  // The study's own settlement-grid warnings do not concern this one case: say it for --settlement.
  std::erase_if(s.warnings,
                [](const std::string& text) { return text.starts_with("settlement.values_mm"); });
  if (std::abs(a.settlement_mm) > 100.0)
    s.warnings.push_back(
        fmt::format("--settlement {} mm is above 100 mm: check the unit (mm)", a.settlement_mm));
  if (a.smooth && !a.profile.empty())
    throw InputError("--profile", a.profile,
                     "cannot be combined with --smooth (--smooth runs the settlement profile "
                     "alone)");
  if (a.smooth) {
    // Settlement only: neither the random part nor a measured geometry of the study.
    s.irregularity.enabled = false;
    s.irregularity.profile.clear();
    s.irregularity.profile_use = "base";
    std::erase_if(s.inputs, [](const InputFile& f) { return f.key == "irregularity.profile"; });
  }
  if (!a.profile.empty()) {
    // The measured geometry replaces the study's random irregularity (and its own profile).
    s.irregularity.enabled = false;
    try {
      set_measured_profile(s, a.profile, "base");
    } catch (const InputError& e) {
      if (!std::string_view(e.what()).starts_with("irregularity.profile")) throw;
      throw InputError("--profile: " + std::string(e.what()));
    }
  }
  s.output.histograms.clear();
  return s;
}

void check_out_dir(const RunArgs& a) {
  std::error_code ec;
  const fs::path dir(a.out);
  if (!fs::exists(dir, ec)) {
    // It will be created after the passage: make sure now that it can be.
    fs::path parent = fs::absolute(dir, ec).parent_path();
    while (!parent.empty() && !fs::exists(parent, ec) && parent != parent.parent_path())
      parent = parent.parent_path();
    if (!fs::is_directory(parent, ec))
      throw InputError("--out", a.out,
                       fmt::format("cannot be created: {} is not a directory", parent.string()));
    check_writable_dir(parent, "--out");
    return;
  }
  // An existing DIR follows the study's rules: empty, or --force on a directory ttb completed
  // (it holds the marker), never the working directory, $HOME or the study's directory.
  check_output_dir(dir, a.force, a.study_path);
}

// history.h5: the recorded histories (rows = records, columns = wheels/cars/spans) and the
// irregularity the wheels rode, each with units.
void write_history(const fs::path& path, const HistoryRecorder& h, const CaseSetup& setup,
                   std::span<const double> eta_lane0, const RunArgs& a, const Study& study,
                   const PassageMetrics& m) {
  io::StagedFile staged(path);
  io::H5Writer file(staged.part());
  io::H5Group& root = file.root();
  root.attribute("ttb_version", version::kVersion);
  root.attribute("git_commit", version::kGitCommit);
  root.attribute("study_source", study.source);
  root.attribute("study_hash", study_hash(study));
  root.attribute("study_resolved_toml", resolved_toml(study));
  root.attribute("speed_kmh", a.speed_kmh);
  root.attribute("settlement_mm", a.settlement_mm);
  root.attribute("realisation", static_cast<std::int64_t>(a.realisation));
  root.attribute("seed", static_cast<std::int64_t>(study.seed));
  root.attribute("smooth", a.smooth ? "true" : "false");
  root.attribute("rails", static_cast<std::int64_t>(study.model.rails));
  if (setup.has_measured_profile()) {
    root.attribute("profile", study.irregularity.profile);
    root.attribute("profile_use", study.irregularity.profile_use);
    root.attribute("profile_x0_m", setup.measured_x0(a.realisation));
  }
  root.attribute("status", lane_status_name(m.status));
  root.attribute("time_step_s", setup.model(0).time_step());
  root.attribute("record_every_steps", std::int64_t{a.history_every});
  const std::size_t n = h.n_records;
  struct Table {
    const char* name;
    const std::vector<double>& values;
    std::size_t columns;
    const char* units;
    const char* description;
  };
  const Table tables[] = {
      {"wheel_x_m", h.wheel_x_m, h.n_wheels, "m",
       "wheel positions (x = 0 at support 0), running order (model.rails = 2: left and right "
       "wheel of each wheelset, 2k and 2k + 1)"},
      {"wheel_load_N", h.wheel_load_N, h.n_wheels, "N",
       "raw Hertz wheel load; model.rails = 2: left and right wheel of each wheelset"},
      {"wheel_load_filtered_N", h.wheel_load_filtered_N, h.n_wheels, "N",
       "wheel load low-passed as for the wheel-load-reduction metric"},
      {"carbody_acc_m_s2", h.carbody_acc_m_s2, h.n_cars, "m/s^2",
       "carbody centre vertical acceleration, raw, downward positive"},
      {"deck_disp_m", h.deck_disp_m, h.n_spans, "m",
       "train-induced mid-span deck displacement, downward positive"},
      {"deck_acc_m_s2", h.deck_acc_m_s2, h.n_spans, "m/s^2", "mid-span deck acceleration, raw"}};
  root.write("time_s", h.time_s, {n}, "s", "time of each record");
  for (const Table& t : tables)
    root.write(t.name, t.values, {n, t.columns}, t.units, t.description);
  root.write("contact", h.contact, {n, h.n_wheels}, "1", "1 = wheel in contact, 0 = contact lost");

  io::H5Group irr = root.group("irregularity");
  std::vector<double> x(setup.eta_points());
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = setup.eta_x0() + static_cast<double>(i) * setup.eta_dx();
  irr.write("x_m", x, {x.size()}, "m", "grid of the irregularity");
  irr.write(
      "eta_m", eta_lane0, {eta_lane0.size()}, "m",
      "total irregularity the wheels ride (random + settlement), downward positive (rail lower); "
      "model.rails = 2: the left rail");
  const auto settle = setup.settlement_on_grid(0);
  irr.write("settlement_profile_m", settle, {settle.size()}, "m",
            "settlement-induced rail profile, downward positive");
  file.close();
  staged.commit();
}

template <class V>
PassageMetrics run_passage(const CaseSetup& setup, std::uint64_t realisation,
                           HistoryRecorder& history, std::vector<double>& eta_lane0) {
  constexpr std::size_t L = kLanes<V>;
  const CoupledModel& model = setup.model(0);
  std::vector<double> eta(setup.passage_eta_size(L));  // two rails: rail-major, left first
  EtaScratch scratch;
  const std::uint64_t ks[1] = {realisation};
  setup.fill_passage_eta(0, ks, L, eta, scratch);
  eta_lane0.resize(setup.eta_points());
  for (std::size_t i = 0; i < eta_lane0.size(); ++i) eta_lane0[i] = eta[i * L];
  PassageWorkspace<V> ws(model);
  std::vector<PassageMetrics> out(L);
  history.lane = 0;
  simulate_passage<V>(model, eta, setup.eta_x0(), setup.eta_dx(), ws, out, &history,
                      &setup.foundation(0));
  return out[0];
}

void run(const RunArgs& a) {
  // ---- validate everything before any output ----
  const Study study = load_study(a.study_path);
  Study single = single_case_study(study, a);
  if (!single.random.empty()) {
    // Random system parameters: this realisation's values (as `ttb study` samples them), set
    // into the study, which then runs as a fixed one (study_resolved.toml holds the values).
    const auto values = random_parameter_values(single, a.realisation);
    for (std::size_t i = 0; i < values.size(); ++i)
      fmt::print("ttb run: realisation {}: {} = {}\n", a.realisation, single.random[i].key,
                 values[i]);
    single = with_parameter_values(single, values);
    single.random.clear();
  }
  check_out_dir(a);
  const CaseSetup setup(single);  // builds the model: may refuse (e.g. unstable time step)
  print_warnings(single);

  // ---- compute ----
  HistoryRecorder history;
  history.every_steps = a.history_every;
  std::vector<double> eta_lane0;
  const PassageMetrics m = a.lanes == 1
                               ? run_passage<double>(setup, a.realisation, history, eta_lane0)
                               : run_passage<Batch>(setup, a.realisation, history, eta_lane0);

  // ---- write ----
  // The three files are a set: written into a staging directory beside DIR and renamed onto
  // DIR together, so a failed write leaves the old DIR (or none), never a part of the set.
  const fs::path dir(a.out);
  const fs::path staging = io::make_staging_dir(dir);
  try {
    write_history(staging / "history.h5", history, setup, eta_lane0, a, single, m);
    io::write_file_atomically(staging / "study_resolved.toml", resolved_toml(single));
    const CoupledModel& model = setup.model(0);
    const auto columns = metric_table(model);
    std::string header = "speed_kmh,settlement_mm,realisation,status";
    std::string row = fmt::format("{},{},{},{}", format_metric_value(a.speed_kmh, false),
                                  format_metric_value(a.settlement_mm, false), a.realisation,
                                  lane_status_name(m.status));
    for (const auto& c : columns) {
      header += "," + c.name;
      row += "," + format_metric_value(c.value(m), c.integer);
    }
    io::write_file_atomically(staging / "metrics.csv", header + "\n" + row + "\n");
    write_results_marker(
        staging, fmt::format("ttb {} {} run {} hash {}\n", version::kVersion, version::kGitCommit,
                             single.name, study_hash(single)));
    io::commit_staging_dir(staging, dir);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(staging, ec);
    throw;
  }

  // ---- report ----
  fmt::print("ttb run: {} at {} km/h, settlement {} mm, realisation {}{} ({} lane{})\n",
             single.name, a.speed_kmh, a.settlement_mm, a.realisation,
             a.smooth ? ", smooth track" : "", a.lanes, a.lanes == 1 ? "" : "s, lane 0 reported");
  if (setup.has_measured_profile())
    fmt::print("  measured geometry {} ({}): grid point x = {} m rides the record at x = {} m\n",
               single.irregularity.profile, single.irregularity.profile_use, setup.eta_x0(),
               setup.measured_x0(a.realisation));
  auto print_metric = [&](const MetricColumn& c) {
    fmt::print("  {:<26} {:>24}  {}\n", c.name, format_metric_value(c.value(m), c.integer), c.unit);
  };
  for (const auto& c : scalar_metric_columns()) print_metric(c);
  if (modelled_rails(setup.model(0).tables()) == 2)
    for (const auto& c : two_rail_metric_columns()) print_metric(c);
  fmt::print("  {:<26} {:>24}\n", "status", lane_status_name(m.status));
  fmt::print("  {:<26} {:>24}  s ({})\n", "time_step",
             format_metric_value(setup.model(0).time_step(), false),
             setup.model(0).time_step_auto() ? "auto" : "as given");
  fmt::print("  {:<26} {:>24}\n", "model.rails", single.model.rails);
  fmt::print("wrote {}/metrics.csv, history.h5, study_resolved.toml\n", a.out);
  if (m.status != LaneStatus::kOk)
    throw std::runtime_error(
        fmt::format("the passage did not finish normally: {} ({}); metrics.csv "
                    "records the status",
                    lane_status_name(m.status), m.status_reason));
}

}  // namespace

void register_run_command(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "run", "Run one passage (one speed, settlement, realisation) and write its histories");
  auto args = std::make_shared<RunArgs>();
  sub->add_option("study", args->study_path, "study file (TOML)")->required();
  sub->add_option("--speed", args->speed_kmh, "train speed, km/h")->required();
  sub->add_option("--settlement", args->settlement_mm,
                  "settlement of the settled support(s), mm (downward)")
      ->required();
  sub->add_option("--support", args->supports,
                  "settled support index 0..n_spans (default: the study's)");
  sub->add_option("--realisation", args->realisation, "realisation index k (default 0)");
  sub->add_flag("--smooth", args->smooth,
                "drop the random irregularity and any measured geometry (settlement profile only)");
  sub->add_option("--profile", args->profile,
                  "measured geometry CSV (x_m,left_m,right_m or x_m,vertical_m,cross_level_m) at "
                  "its own x instead of the random irregularity; one rail rides (left+right)/2");
  sub->add_option("--lanes", args->lanes,
                  "1: scalar kernel (default); the SIMD width: the batch kernel, lane 0");
  sub->add_option("--history-every", args->history_every,
                  "record histories every N time steps (default 10)");
  sub->add_option("--out", args->out, "output directory")->required();
  sub->add_flag("--force", args->force,
                "replace an output directory that ttb completed (it holds .ttb-results)");
  sub->callback([args] { run(*args); });
}

}  // namespace ttb::cli
