// `ttb settlement` end to end through the built program (TTB_EXE): the CSV it writes equals the
// library profile, a study file supplies the parameters, and every bad input exits 2 with a
// message naming the argument, before any output is written.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "kernels/model.hpp"
#include "kernels/params.hpp"
#include "kernels/settlement.hpp"
#include "study/study.hpp"
#include "test_io_common.hpp"

namespace fs = std::filesystem;
namespace ti = ttb::irregularity;

namespace {

using Result = ttb_test::CommandResult;
using ttb_test::slurp;

fs::path tmp_dir() { return ttb_test::process_scratch_dir("settlement_cli"); }

Result run(const std::string& args) { return ttb_test::run_ttb("settlement " + args, tmp_dir()); }

struct Row {
  double x, deck, rail;
};

std::vector<Row> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "x_m,deck_m,rail_m");
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    Row r{};
    EXPECT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf", &r.x, &r.deck, &r.rail), 3) << line;
    rows.push_back(r);
  }
  return rows;
}

// The library profile on the sleepers of the dynamic model of `params` (what the CLI solves on;
// the sleeper table does not depend on the speed).
ti::SettlementProfile library(const ttb::ModelParams& params,
                              const std::vector<ttb::SupportSettlement>& s,
                              ti::SupportModel model = ti::SupportModel::kUnilateral) {
  const ttb::CoupledModel coupled(params, 200.0 / 3.6);
  ti::SettlementOptions o;
  o.model = model;
  return ti::solve_settlement(params.bridge, params.track, ti::model_sleepers(coupled.tables()), s,
                              o);
}

}  // namespace

TEST(SettlementCli, WritesTheLibraryProfileAtEverySleeper) {
  const fs::path csv = tmp_dir() / "pier4.csv";
  fs::remove(csv);
  const Result r = run("--spans 9x40 --support 4 --delta 0.03 --out '" + csv.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = read_csv(csv);
  const std::vector<ttb::SupportSettlement> s = {{4, 0.03}};
  const auto p = library(ttb::ModelParams{}, s);
  ASSERT_EQ(rows.size(), p.sleeper_x().size());  // the dynamic model's sleepers
  EXPECT_LE(p.sleeper_x().front(), -60.0);       // at least the approaches
  EXPECT_GE(p.sleeper_x().back(), 420.0);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    // x printed with 6 decimals (1e-6 m), displacements with 10 significant digits: bounds
    // are half a unit of the last printed digit.
    EXPECT_NEAR(rows[i].x, p.sleeper_x()[i], 0.5e-6);
    EXPECT_NEAR(rows[i].deck, p.deck(p.sleeper_x()[i]), 0.5e-9 * 0.03);
    EXPECT_NEAR(rows[i].rail, p.rail(p.sleeper_x()[i]), 0.5e-9 * 0.03);
  }
  EXPECT_FALSE(fs::exists(csv.string() + ".part"));
}

TEST(SettlementCli, GridSpacingListSpansAndSeveralSupports) {
  const fs::path csv = tmp_dir() / "list.csv";
  const Result r =
      run("--spans 40,40,32 --support 1 --delta 0.01 --support 3 --delta 0.005 "
          "--dx 0.25 --approach 30 --out '" +
          csv.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = read_csv(csv);
  // the dynamic model's sleepers from its first to its last, on a 0.25 m grid.
  ttb::ModelParams params;
  params.bridge.spans.assign(3, ttb::SpanParams{});
  params.bridge.spans[2].length = 32.0;
  params.bridge.approach_length = 30.0;
  const auto p = library(params, {{1, 0.01}, {3, 0.005}});
  ASSERT_FALSE(rows.empty());
  EXPECT_NEAR(rows.front().x, p.x_min(), 1e-6);
  EXPECT_NEAR(rows[1].x - rows[0].x, 0.25, 1e-6);
  EXPECT_LE(rows.back().x, p.x_max() + 1e-6);
  EXPECT_GT(rows.back().x, p.x_max() - 0.25);
  // Compared at the exact x the command used (x_min + i dx; the CSV prints x to 1e-6 m, and at
  // a rail slope of ~1e-4 that rounding alone would exceed the 10-digit tolerance). The deck
  // column is the library's deck: 10 mm at support 1 (x = 40), 5 mm at the last abutment
  // (x = 112), each span rotated rigidly.
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double x = p.x_min() + static_cast<double>(i) * 0.25;
    EXPECT_NEAR(rows[i].x, x, 0.5e-6);
    EXPECT_NEAR(rows[i].rail, p.rail(x), 0.5e-9 * 0.01) << x;
    EXPECT_NEAR(rows[i].deck, p.deck(x), 0.5e-9 * 0.01) << x;
  }
  EXPECT_NEAR(p.deck(40.0), 0.01, 1e-12);
  EXPECT_NEAR(p.deck(112.0), 0.005, 1e-12);
  EXPECT_NEAR(p.deck(96.0), 0.0025, 1e-12);  // support 2 (x = 80) does not settle
}

TEST(SettlementCli, StudyFileSuppliesTheParameters) {
  // A study with softer ballast changes the profile; compare with the library on the same
  // parameters (the study reader's defaults are docs/parameters.md, so only ballast differs).
  const fs::path study = tmp_dir() / "soft.toml";
  {
    std::ofstream f(study);
    f << "name = \"soft\"\nspeeds_kmh = [200]\n[bridge]\nspans = { count = 5, length_m = 30.0 }\n"
         "[track]\nballast_stiffness_n_per_m = 5.0e7\n";
  }
  const fs::path csv = tmp_dir() / "study.csv";
  const Result r =
      run("'" + study.string() + "' --support 2 --delta 0.02 --out '" + csv.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  ttb::ModelParams params;
  params.bridge.spans.assign(5, ttb::SpanParams{});
  for (auto& sp : params.bridge.spans) sp.length = 30.0;
  params.track.ballast_stiffness = 5.0e7;
  const auto p = library(params, {{2, 0.02}});
  const auto rows = read_csv(csv);
  ASSERT_EQ(rows.size(), p.sleeper_x().size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    EXPECT_NEAR(rows[i].rail, p.rail(p.sleeper_x()[i]), 0.5e-9 * 0.02);
}

TEST(SettlementCli, SupportsFileHasEverySeatAndTheModelOptionWorks) {
  // 30 mm at the first abutment: sleepers hang (gap > 0, no force); the file's rows are the
  // library's seats to the printed precision (10 significant digits: half a unit of the last).
  const fs::path csv = tmp_dir() / "abut.csv";
  const fs::path seats = tmp_dir() / "abut_seats.csv";
  fs::remove(seats);
  const Result r = run("--support 0 --delta 0.03 --out '" + csv.string() + "' --supports '" +
                       seats.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto p = library(ttb::ModelParams{}, {{0, 0.03}});
  std::ifstream in(seats);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "x_m,seat_force_N,gap_m");
  std::size_t i = 0, hanging = 0;
  while (std::getline(in, line)) {
    double x = 0, f = 0, g = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf", &x, &f, &g), 3) << line;
    ASSERT_LT(i, p.sleeper_x().size());
    EXPECT_NEAR(x, p.sleeper_x()[i], 0.5e-6);
    EXPECT_NEAR(f, p.seat_force()[i], 0.5e-9 * std::abs(p.seat_force()[i]) + 1e-300);
    EXPECT_NEAR(g, p.gap()[i], 0.5e-9 * p.gap()[i] + 1e-300);
    hanging += g > 0.0 ? 1 : 0;
    ++i;
  }
  EXPECT_EQ(i, p.sleeper_x().size());
  EXPECT_GT(hanging, 0u);
  EXPECT_FALSE(fs::exists(seats.string() + ".part"));

  // --model linear and deck: the rail column is that model's profile.
  for (auto [name, model] : {std::pair{"linear", ti::SupportModel::kLinear},
                             std::pair{"deck", ti::SupportModel::kDeck}}) {
    const Result rm = run(std::string("--support 0 --delta 0.03 --model ") + name + " --out '" +
                          csv.string() + "'");
    ASSERT_EQ(rm.code, 0) << rm.err;
    const auto pm = library(ttb::ModelParams{}, {{0, 0.03}}, model);
    const auto rows_m = read_csv(csv);  // one row per sleeper, compared at its exact x
    ASSERT_EQ(rows_m.size(), pm.sleeper_x().size()) << name;
    for (std::size_t j = 0; j < rows_m.size(); ++j)
      EXPECT_NEAR(rows_m[j].rail, pm.rail(pm.sleeper_x()[j]), 0.5e-9 * 0.03)
          << name << " " << rows_m[j].x;
  }
}

TEST(SettlementCli, ApproachSlabOptionGivesTheLibraryProfile) {
  // --approach-slab 6: the profile of the library with bridge.approach_slab_length = 6 m, to the
  // CSV's 10 significant digits (0.5e-9 relative of the 10 mm settlement), and the deck column
  // is the slab's ramp.
  const fs::path csv = tmp_dir() / "slab.csv";
  const Result r = run("--support 0 --delta 0.01 --approach-slab 6 --out '" + csv.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  ttb::ModelParams params;
  params.bridge.approach_slab_length = 6.0;
  const auto p = library(params, {{0, 0.01}});
  std::size_t on_slab = 0;
  const auto rows = read_csv(csv);  // one row per sleeper, compared at its exact x
  ASSERT_EQ(rows.size(), p.sleeper_x().size());
  for (std::size_t j = 0; j < rows.size(); ++j) {
    const auto& row = rows[j];
    EXPECT_NEAR(row.rail, p.rail(p.sleeper_x()[j]), 0.5e-9 * 0.01) << row.x;
    EXPECT_NEAR(row.deck, p.deck(p.sleeper_x()[j]), 0.5e-9 * 0.01) << row.x;
    if (row.x < -0.3 && row.x > -5.7) {
      EXPECT_GT(row.deck, 0.0) << row.x;
      ++on_slab;
    }
  }
  EXPECT_GT(on_slab, 5u);
}

TEST(SettlementCli, TransitionOptionsGiveTheLibraryProfile) {
  // --transition-length 6 --transition-factor 2.5: the library's unilateral profile with the
  // graded zone, to the CSV's 10 significant digits; it differs from the ungraded profile
  // (the zone reaches the command); a factor <= 0 is refused naming the option (exit 2).
  const fs::path csv = tmp_dir() / "graded.csv";
  const Result r =
      run("--support 0 --delta 0.01 --transition-length 6 --transition-factor 2.5 "
          "--out '" +
          csv.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  ttb::ModelParams params;
  params.bridge.transition_length = 6.0;
  params.bridge.transition_stiffness_factor = 2.5;
  const auto p = library(params, {{0, 0.01}});
  const auto flat = library(ttb::ModelParams{}, {{0, 0.01}});
  const auto rows = read_csv(csv);
  ASSERT_EQ(rows.size(), p.sleeper_x().size());
  double moved = 0.0;
  for (std::size_t j = 0; j < rows.size(); ++j) {
    EXPECT_NEAR(rows[j].rail, p.rail(p.sleeper_x()[j]), 0.5e-9 * 0.01) << rows[j].x;
    moved = std::max(moved, std::abs(rows[j].rail - flat.rail(p.sleeper_x()[j])));
  }
  EXPECT_GT(moved, 1e-5);  // m: well above the CSV's digits
  const Result bad =
      run("--support 0 --delta 0.01 --transition-length 6 --transition-factor 0 "
          "--out '" +
          (tmp_dir() / "bad.csv").string() + "'");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--transition-factor = 0: must be a finite number > 0"), std::string::npos)
      << bad.err;
  EXPECT_FALSE(fs::exists(tmp_dir() / "bad.csv"));
}

TEST(SettlementCli, BadInputExitsTwoWithAMessageAndWritesNothing) {
  const fs::path csv = tmp_dir() / "must_not_exist.csv";
  const std::vector<ttb_test::RefusedInput> cases = {
      {"--support 10 --delta 0.03", "0..9"},
      {"--support -1 --delta 0.03", "0..9"},
      {"--spans 3x40 --support 4 --delta 0.03", "0..3"},
      {"--support 4 --delta 0.03 --support 5", "--support/--delta"},
      {"--support 4 --support 4 --delta 0.01 --delta 0.02", "once"},
      {"--spans 9x-40 --support 4 --delta 0.03", "--spans"},
      {"--spans 40,0,40 --support 1 --delta 0.03", "must be > 0"},
      {"--spans abc --support 4 --delta 0.03", "NxL"},
      {"--spans 9x40x2 --support 4 --delta 0.03", "NxL"},
      {"--spans 40,,40 --support 1 --delta 0.03", "NxL"},
      {"--support 4 --delta 0.03 --dx 0", "--dx"},
      {"--support 4 --delta 0.03 --pad-stiffness 0", "--pad-stiffness"},
      {"--support 4 --delta 0.03 --ballast-stiffness -1e8", "--ballast-stiffness"},
      {"--support 4 --delta 0.03 --subgrade-stiffness 0", "--subgrade-stiffness"},
      {"--support 4 --delta 30", "metres"},
      {"--support 4 --delta 0.03 --approach 0", "--approach"},
      {"--support 0 --delta 0.03 --approach-slab -1", "--approach-slab"},
      {"--support 0 --delta 0.03 --approach-slab 60", "--approach-slab"},
      {"--support 4 --delta 0.03 --model bonded", "--model"},
      {"--support 4 --delta 0.03 --model deck --supports '" + (tmp_dir() / "s.csv").string() + "'",
       "--supports"},
      {"'" + (tmp_dir() / "no_such_study.toml").string() + "' --support 4 --delta 0.03",
       "no_such_study"},
  };
  for (const auto& c : cases) {
    fs::remove(csv);
    const Result r = run(c.args + " --out '" + csv.string() + "'");
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << c.args << "\nstderr: " << r.err;
    EXPECT_FALSE(fs::exists(csv)) << c.args;
    EXPECT_FALSE(fs::exists(csv.string() + ".part")) << c.args;
  }
  // An output directory that does not exist is refused up front.
  const Result r =
      run("--support 4 --delta 0.03 --out '" + (tmp_dir() / "nope" / "x.csv").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
}

TEST(SettlementCli, PlotWritesAPng) {
  // --plot runs /usr/bin/python3 plots/plot_settlement.py on the CSV just written.
  const fs::path csv = tmp_dir() / "plot.csv";
  const fs::path png = tmp_dir() / "plot.png";
  fs::remove(png);
  const Result r =
      run("--support 0 --delta 0.01 --out '" + csv.string() + "' --plot '" + png.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string bytes = slurp(png);
  ASSERT_GT(bytes.size(), 1000u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");  // PNG signature \x89 P N G
}

TEST(SettlementCli, MissingPythonIsAWarningAndTheCsvStays) {
  // A plot that cannot be drawn never costs the profile: exit 0, one warning, CSV written.
  const fs::path csv = tmp_dir() / "nopy.csv";
  const fs::path png = tmp_dir() / "nopy.png";
  fs::remove(csv);
  ::setenv("TTB_PYTHON", "/nonexistent/python", 1);
  const Result r =
      run("--support 2 --delta 0.01 --out '" + csv.string() + "' --plot '" + png.string() + "'");
  ::unsetenv("TTB_PYTHON");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: no plots"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(csv));
  EXPECT_FALSE(fs::exists(png));
}
