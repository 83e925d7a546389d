// The coupled passage: smooth-track behaviour, time-step and bridge-mode
// convergence of every metric, and the history recorder. Small case: motor + trailer car,
// 2 × 40 m spans, short approaches (each passage ≈ 0.5 s here).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "kernels/passage.hpp"
#include "kernels/vehicle.hpp"
#include "models/small_model.hpp"

namespace {

using ttb_test::small_params;

struct PassageRun {
  ttb::PassageMetrics m;
  ttb::HistoryRecorder h;
};

// One double passage with irregularity amplitude `amp` (m) of a fixed sum of sines with
// wavelengths 4–60 m (no contact loss at these amplitudes).
PassageRun run(const ttb::ModelParams& p, double speed_kmh, double amp, int history_every = 0) {
  const ttb::CoupledModel model(p, speed_kmh / 3.6);
  const double x0 = model.irregularity_x_min(), dx = 0.1;
  const std::size_t n = static_cast<std::size_t>((model.irregularity_x_max() - x0) / dx) + 2;
  std::vector<double> eta(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = x0 + static_cast<double>(i) * dx;
    eta[i] =
        amp * (std::sin(2 * M_PI * x / 4.3) + 0.8 * std::sin(2 * M_PI * x / 11.0 + 1.0) +
               1.5 * std::sin(2 * M_PI * x / 27.0 + 2.0) + 2.0 * std::sin(2 * M_PI * x / 61.0));
  }
  ttb::PassageWorkspace<double> ws(model);
  std::vector<ttb::PassageMetrics> out(1);
  PassageRun r;
  r.h.every_steps = history_every > 0 ? history_every : 1;
  ttb::simulate_passage<double>(model, eta, x0, dx, ws, out, history_every > 0 ? &r.h : nullptr);
  r.m = out[0];
  return r;
}

TEST(Passage, SmoothTrackGivesSmallWheelLoadReductionAndNoContactLoss) {
  const PassageRun r = run(small_params(), 200.0, 0.0, 100);
  const ttb::PassageMetrics& m = r.m;
  std::printf("smooth 200 km/h: WLR %.4f, carbody %.4f m/s², W %.3f, deck %.3f mm, %.3f m/s²\n",
              m.wheel_load_reduction, m.carbody_acc_m_s2, m.sperling, m.deck_disp_mm,
              m.deck_acc_m_s2);
  EXPECT_EQ(m.status, ttb::LaneStatus::kOk);
  EXPECT_EQ(m.contact_loss_count, 0);
  EXPECT_EQ(m.contact_loss_duration_s, 0.0);
  // What excites a smooth track: the deck sag w ≈ 1.5 mm over L = 40 m passed at v gives
  // accelerations w (πv/L)² ≈ 0.03 m/s² and load changes of a few 0.1 %, the support
  // stiffness step at the abutments and the sleeper-passing frequency v/0.6 m ≈ 93 Hz (above
  // the 20 Hz wheel-load filter). A 5 % bound is 3× the bridge-transition estimate and
  // 12× below the 0.6 limit.
  EXPECT_LT(m.wheel_load_reduction, 0.05);
  EXPECT_GT(m.wheel_load_reduction, 0.0);
  EXPECT_LT(m.carbody_acc_m_s2, 0.3);
  // The deck deflects (train-induced part only, from zero): a 2-car train's axle loads on
  // a 40 m span, static estimate Σ P_i w(x_i) of the order of 1–2 mm.
  EXPECT_GT(m.deck_disp_mm, 0.5);
  EXPECT_LT(m.deck_disp_mm, 3.0);
  ASSERT_EQ(m.deck_disp_mm_per_span.size(), 2u);
  ASSERT_EQ(m.wheel_load_reduction_per_car.size(), 2u);
  // The history: all wheels in contact throughout, wheel loads near the static loads.
  for (std::uint8_t c : r.h.contact) EXPECT_EQ(c, 1);
  EXPECT_EQ(r.h.time_s.size(), r.h.n_records);
}

TEST(Passage, SlowSmoothPassageDeflectsTheDeckByTheStaticInfluenceLine) {
  // At 20 km/h the deck response is quasi-static: the mid-span deflection peak equals the
  // static maximum of Σ_i P_i w_static(L/2; x_i) with the two cars' axle loads (2 rails), to
  // within the dynamic amplification at α = v/(2 f1 L) ≈ 0.02 (≈ +2 % per docs/validation.md's
  // moving-force table trend) and the load spreading of rail and ballast over ±1 m
  // (changes a 40 m influence line by < 0.1 %). Tolerance 3 %.
  ttb::ModelParams p = small_params();
  const PassageRun r = run(p, 20.0, 0.0);
  const ttb::SpanParams& s = p.bridge.spans[0];
  const double L = s.length, EI = s.youngs_modulus * s.second_moment;
  // Static mid-span deflection for a unit load at a: a (3L² − 4a²)/(48 EI), a ≤ L/2.
  auto influence = [&](double a) {
    if (a < 0.0 || a > L) return 0.0;
    const double b = std::min(a, L - a);
    return b * (3 * L * L - 4 * b * b) / (48 * EI);
  };
  const double g = ttb::CoupledModel::kGravity;
  std::vector<double> axle_x, axle_P;
  double centre = 0.0;
  for (std::size_t c = 0; c < p.train.cars.size(); ++c) {
    const ttb::CarParams& car = p.train.cars[c];
    if (c > 0) centre -= p.train.cars[c - 1].length;
    for (double off : ttb::wheelset_offsets(car)) {
      axle_x.push_back(centre + off);
      axle_P.push_back(g * (car.carbody_mass / 4 + car.bogie_mass / 2 + car.wheelset_mass));
    }
  }
  double w_max = 0.0;
  for (double shift = -60.0; shift < 100.0; shift += 0.01) {
    double w = 0.0;
    for (std::size_t i = 0; i < axle_x.size(); ++i) w += axle_P[i] * influence(axle_x[i] + shift);
    w_max = std::max(w_max, w);
  }
  std::printf("20 km/h: deck %.4f mm, static influence line %.4f mm\n", r.m.deck_disp_mm,
              1e3 * w_max);
  EXPECT_NEAR(r.m.deck_disp_mm, 1e3 * w_max, 0.03 * 1e3 * w_max);
}

// Relative change of each metric between two runs (or absolute where the value is ~0).
void expect_converged(const ttb::PassageMetrics& a, const ttb::PassageMetrics& b, double rel,
                      const char* what) {
  auto check = [&](double x, double y, const char* name) {
    std::printf("  %-26s %.6g  %.6g  (%.3f %%)\n", name, x, y,
                100 * std::fabs(x - y) / std::fabs(y));
    EXPECT_LE(std::fabs(x - y), rel * std::fabs(y)) << what << ": " << name;
  };
  check(a.wheel_load_reduction, b.wheel_load_reduction, "wheel_load_reduction");
  check(a.carbody_acc_centre_m_s2, b.carbody_acc_centre_m_s2, "carbody_acc_centre_m_s2");
  check(a.carbody_acc_bogie_m_s2, b.carbody_acc_bogie_m_s2, "carbody_acc_bogie_m_s2");
  check(a.sperling, b.sperling, "sperling");
  check(a.deck_disp_mm, b.deck_disp_mm, "deck_disp_mm");
  check(a.deck_acc_m_s2, b.deck_acc_m_s2, "deck_acc_m_s2");
  check(a.min_wheel_load_N, b.min_wheel_load_N, "min_wheel_load_N");
  check(a.max_wheel_load_N, b.max_wheel_load_N, "max_wheel_load_N");
  EXPECT_EQ(a.contact_loss_count, b.contact_loss_count) << what;
}

TEST(Passage, HalvingTheTimeStepChangesEveryMetricLessThanOnePercent) {
  // Requirement: the default Δt is converged when Δt/2 changes every metric by < 1 %.
  ttb::ModelParams p = small_params();
  const PassageRun a = run(p, 220.0, 0.5e-3);
  p.solver.time_step = ttb::CoupledModel(p, 220.0 / 3.6).time_step() / 2.0;
  const PassageRun b = run(p, 220.0, 0.5e-3);
  ASSERT_EQ(a.m.contact_loss_count, 0);
  expect_converged(a.m, b.m, 0.01, "dt vs dt/2");
}

TEST(Passage, RawMetricsAreTheUnfilteredPeaks) {
  // The raw columns are the same peaks without the low-passes: with every cut-off 0 (raw)
  // the filtered metrics must equal them exactly, and the raw ones must not depend on the
  // filter settings at all (the same arithmetic on the same unfiltered signals).
  ttb::ModelParams p = small_params();
  const PassageRun f = run(p, 220.0, 0.5e-3);
  p.metrics.wheel_load_cutoff_hz = 0.0;
  p.metrics.carbody_acc_cutoff_hz = 0.0;
  p.metrics.deck_acc_filtered = false;
  const PassageRun r = run(p, 220.0, 0.5e-3);
  std::printf("WLR %.5f raw %.5f; carbody %.4f raw %.4f m/s²; deck %.4f raw %.4f m/s²\n",
              f.m.wheel_load_reduction, f.m.wheel_load_reduction_raw, f.m.carbody_acc_m_s2,
              f.m.carbody_acc_raw_m_s2, f.m.deck_acc_m_s2, f.m.deck_acc_raw_m_s2);
  EXPECT_EQ(r.m.wheel_load_reduction, r.m.wheel_load_reduction_raw);
  EXPECT_EQ(r.m.carbody_acc_m_s2, r.m.carbody_acc_raw_m_s2);
  EXPECT_EQ(r.m.deck_acc_m_s2, r.m.deck_acc_raw_m_s2);
  EXPECT_EQ(f.m.wheel_load_reduction_raw, r.m.wheel_load_reduction_raw);
  EXPECT_EQ(f.m.carbody_acc_raw_m_s2, r.m.carbody_acc_raw_m_s2);
  EXPECT_EQ(f.m.deck_acc_raw_m_s2, r.m.deck_acc_raw_m_s2);
  // And the filters do act: the 20 Hz / 10 Hz / ≈ 34 Hz low-passes remove the high-frequency
  // part, so a filtered peak differing from its raw one shows the two are not the same signal.
  EXPECT_NE(f.m.wheel_load_reduction, f.m.wheel_load_reduction_raw);
  EXPECT_NE(f.m.deck_acc_m_s2, f.m.deck_acc_raw_m_s2);
}

TEST(Passage, DoublingTheBridgeModesChangesDeckDisplacementLessThanOnePercent) {
  ttb::ModelParams p = small_params();
  const PassageRun a = run(p, 220.0, 0.5e-3);
  p.bridge.modes_per_span *= 2;
  const PassageRun b = run(p, 220.0, 0.5e-3);
  std::printf("deck displacement %d modes %.5f mm, %d modes %.5f mm\n",
              small_params().bridge.modes_per_span, a.m.deck_disp_mm, p.bridge.modes_per_span,
              b.m.deck_disp_mm);
  EXPECT_LE(std::fabs(a.m.deck_disp_mm - b.m.deck_disp_mm), 0.01 * b.m.deck_disp_mm);
  // The low-passed deck acceleration (≤ max(30 Hz, 1.5 f1, f3) ≈ 34 Hz, i.e. modes 1 and 3)
  // is converged as well; the raw one is not expected to be.
  EXPECT_LE(std::fabs(a.m.deck_acc_m_s2 - b.m.deck_acc_m_s2), 0.01 * b.m.deck_acc_m_s2);
}

}  // namespace

namespace {

TEST(Passage, WiderCountingWindowNeverLowersAPeak) {
  // Peaks are maxima over the window: counting the whole run (after the fade-in) can only
  // raise them. Catches a window that is applied to some metrics and not to others.
  ttb::ModelParams p = small_params();
  const PassageRun a = run(p, 200.0, 0.5e-3);
  p.metrics.window = ttb::CountingWindow::kWholeRun;
  const PassageRun b = run(p, 200.0, 0.5e-3);
  EXPECT_GE(b.m.wheel_load_reduction, a.m.wheel_load_reduction);
  EXPECT_GE(b.m.carbody_acc_centre_m_s2, a.m.carbody_acc_centre_m_s2);
  EXPECT_GE(b.m.carbody_acc_bogie_m_s2, a.m.carbody_acc_bogie_m_s2);
  EXPECT_GE(b.m.deck_disp_mm, a.m.deck_disp_mm);
  EXPECT_GE(b.m.deck_acc_m_s2, a.m.deck_acc_m_s2);
  EXPECT_GE(b.m.max_wheel_load_N, a.m.max_wheel_load_N);
  EXPECT_LE(b.m.min_wheel_load_N, a.m.min_wheel_load_N);
  // And the on-bridge window is strictly inside: the approach adds wheel-load peaks.
  EXPECT_GT(b.m.wheel_load_reduction, 0.0);
}

TEST(Passage, ContactLossIsCountedAndTimedConsistentlyWithTheHistory) {
  // An 8 mm irregularity at 4.3 m wavelength (and the rest of the sum, ×8 mm) at 220 km/h
  // unloads the wheels completely now and then. The metric counts transitions into P = 0
  // inside the window and sums the time at P = 0 per physical wheel; the history (every step,
  // lane 0) records the one-rail model's wheel of each wheelset, which stands for both of its
  // wheels (kernels/metrics.hpp "Counts"), so the metric is twice its 1 → 0 transitions and
  // twice its time at zero.
  ttb::ModelParams p = small_params();
  const ttb::CoupledModel model(p, 220.0 / 3.6);
  const PassageRun r = run(p, 220.0, 8e-3, 1);
  ASSERT_GT(r.m.contact_loss_count, 0) << "the test case must lose contact";
  const ttb::ModelTables& T = model.tables();
  int transitions = 0;
  double time_out = 0.0;
  for (std::size_t s = T.window_begin; s < T.window_end; ++s) {
    for (std::size_t k = 0; k < r.h.n_wheels; ++k) {
      const bool now = r.h.contact[s * r.h.n_wheels + k] != 0;
      const bool before = r.h.contact[(s - 1) * r.h.n_wheels + k] != 0;
      if (before && !now) ++transitions;
      if (!now) time_out += T.dt;
    }
  }
  EXPECT_EQ(r.m.contact_loss_count, 2 * transitions);
  // Sum of the same N values dt in a different order: round-off only. Recursive summation of
  // N terms errs by at most (N − 1) u S (u = 2⁻⁵³, S the sum; Higham, Accuracy and Stability of
  // Numerical Algorithms, 2002, §4.2), so the two sums differ by at most 2 N u S (measured
  // 2.0e-12 s for N ≈ 7.4e4 terms of Δt = 7.6e-5 s, bound 9.1e-11 s); the metric's 2N terms
  // (each wheel's time twice) against 2·time_out (exact doubling): 4 N u S.
  const double n_terms = time_out / T.dt;
  EXPECT_NEAR(r.m.contact_loss_duration_s, 2.0 * time_out,
              4.0 * n_terms * 0x1p-53 * 2.0 * time_out);
  EXPECT_GT(r.m.contact_loss_duration_s, 0.0);
  EXPECT_GT(r.m.wheel_load_reduction, 0.9);  // the filtered load reaches (near) zero
}

}  // namespace
