// Lane equivalence (docs/architecture.md): a ttb::Batch passage with a DIFFERENT
// irregularity in every lane gives, lane by lane, the metrics of the double passage of that
// lane's irregularity. The same kernel body runs for both types; every operation is
// lane-wise IEEE (add, mul, sqrt, max/min, select) in the same order, so with
// -ffp-contract=off the results are BITWISE equal (measured: 0 ULP) and the test asserts
// equality. GCC's default -ffp-contract=fast lets the optimiser fuse a*b+c into an FMA in
// one instantiation and not in the other; the 1-ULP differences then accumulate over the
// run (measured 1e-13 relative). The test detects contraction at run time and, when it is
// on, bounds the difference instead: one ULP (1.1e-16) per operation and step, summed over
// N ≈ 3e4 steps and amplified at most ~100× by the (stable, damped) dynamics, ≤ 3.3e-10
// relative → 1e-9. The largest ULP distance is printed either way.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "kernels/passage.hpp"
#include "models/small_model.hpp"

namespace {

using ttb_test::small_params;

// Random-looking irregularity of lane l: a sum of sines, wavelengths 2–60 m, amplitude
// ~1–3 mm, lane-dependent phases (deterministic).
double eta_of(std::size_t lane, double x) {
  double e = 0.0;
  for (int j = 0; j < 7; ++j) {
    const double lambda = 2.0 * std::pow(30.0, j / 6.0);
    const double amp = 0.6e-3 * (1.0 + 0.3 * static_cast<double>((lane + j) % 3));
    const double phase = 1.7 * static_cast<double>(lane) * (j + 1) + 0.3 * j;
    e += amp * std::sin(2.0 * M_PI * x / lambda + phase);
  }
  return e;
}

std::int64_t ulp_distance(double a, double b) {
  if (a == b) return 0;
  std::int64_t ia, ib;
  std::memcpy(&ia, &a, 8);
  std::memcpy(&ib, &b, 8);
  if (ia < 0) ia = std::numeric_limits<std::int64_t>::min() - ia;
  if (ib < 0) ib = std::numeric_limits<std::int64_t>::min() - ib;
  return std::llabs(ia - ib);
}

// True when the compiler fuses a*b + c (FMA contraction): (1+2⁻³⁰)² − (1+2⁻²⁹) is 2⁻⁶⁰
// exactly with a fused multiply-add and 0 with a rounded product.
bool fp_contraction_active() {
  volatile double va = 1.0 + std::ldexp(1.0, -30), vc = -(1.0 + std::ldexp(1.0, -29));
  const double a = va, c = vc;
  return a * a + c != 0.0;
}

void expect_same(double a, double b, const std::string& what) {
  if (!fp_contraction_active()) {
    EXPECT_EQ(a, b) << what << ": " << a << " vs " << b;
  } else {
    EXPECT_NEAR(a, b, 1e-9 * std::max({std::fabs(a), std::fabs(b), 1e-300})) << what;
  }
}

std::vector<double> flatten(const ttb::PassageMetrics& m) {
  std::vector<double> v = {m.wheel_load_reduction,
                           m.carbody_acc_m_s2,
                           m.carbody_acc_centre_m_s2,
                           m.carbody_acc_bogie_m_s2,
                           m.sperling,
                           m.deck_disp_mm,
                           m.deck_acc_m_s2,
                           m.deck_deflection_to_span,
                           static_cast<double>(m.contact_loss_count),
                           m.contact_loss_duration_s,
                           m.min_wheel_load_N,
                           m.max_wheel_load_N};
  v.insert(v.end(), m.wheel_load_reduction_per_car.begin(), m.wheel_load_reduction_per_car.end());
  v.insert(v.end(), m.deck_disp_mm_per_span.begin(), m.deck_disp_mm_per_span.end());
  v.insert(v.end(), m.deck_acc_m_s2_per_span.begin(), m.deck_acc_m_s2_per_span.end());
  return v;
}

TEST(Lanes, BatchLanesEqualDoubleRunsOfTheirIrregularity) {
  constexpr std::size_t L = ttb::kLanes<ttb::Batch>;
  const ttb::CoupledModel model(small_params(), 220.0 / 3.6);
  const double x0 = model.irregularity_x_min(), dx = 0.25;
  const std::size_t n = static_cast<std::size_t>((model.irregularity_x_max() - x0) / dx) + 2;
  std::vector<double> eta_batch(n * L);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t l = 0; l < L; ++l)
      eta_batch[i * L + l] = eta_of(l, x0 + static_cast<double>(i) * dx);

  ttb::PassageWorkspace<ttb::Batch> wb(model);
  std::vector<ttb::PassageMetrics> out_batch(L);
  ttb::HistoryRecorder hb;
  hb.every_steps = 50;
  hb.lane = L - 1;
  ttb::simulate_passage<ttb::Batch>(model, eta_batch, x0, dx, wb, out_batch, &hb);

  ttb::PassageWorkspace<double> wd(model);
  std::int64_t worst = 0;
  double prev_wlr = -1.0;
  bool lanes_differ = false;
  for (std::size_t l = 0; l < L; ++l) {
    std::vector<double> eta(n);
    for (std::size_t i = 0; i < n; ++i) eta[i] = eta_of(l, x0 + static_cast<double>(i) * dx);
    std::vector<ttb::PassageMetrics> out(1);
    ttb::HistoryRecorder hd;
    hd.every_steps = 50;
    ttb::simulate_passage<double>(model, eta, x0, dx, wd, out, l == L - 1 ? &hd : nullptr);
    ASSERT_EQ(out_batch[l].status, ttb::LaneStatus::kOk);
    ASSERT_EQ(out[0].status, ttb::LaneStatus::kOk);
    const auto a = flatten(out_batch[l]), b = flatten(out[0]);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      worst = std::max(worst, ulp_distance(a[i], b[i]));
      expect_same(a[i], b[i], "lane " + std::to_string(l) + " metric " + std::to_string(i));
    }
    if (l == L - 1) {
      for (std::size_t i = 0; i < hd.wheel_load_N.size(); ++i)
        expect_same(hd.wheel_load_N[i], hb.wheel_load_N[i], "history sample " + std::to_string(i));
    }
    if (prev_wlr >= 0.0 && out[0].wheel_load_reduction != prev_wlr) lanes_differ = true;
    prev_wlr = out[0].wheel_load_reduction;
  }
  std::printf("lanes %zu, FMA contraction %s, largest ULP distance batch vs double: %lld\n", L,
              fp_contraction_active() ? "on" : "off", static_cast<long long>(worst));
  EXPECT_TRUE(lanes_differ || L == 1) << "the lanes must carry different realisations";
}

TEST(Lanes, NonFiniteLaneIsFlaggedAndOthersAreUntouched) {
  constexpr std::size_t L = ttb::kLanes<ttb::Batch>;
  if (L < 2) GTEST_SKIP() << "needs a batch of at least 2 lanes";
  ttb::ModelParams p = small_params();
  p.solver.health_check_interval = 500;
  const ttb::CoupledModel model(p, 200.0 / 3.6);
  const double x0 = model.irregularity_x_min(), dx = 0.25;
  const std::size_t n = static_cast<std::size_t>((model.irregularity_x_max() - x0) / dx) + 2;
  std::vector<double> eta(n * L), eta1(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t l = 0; l < L; ++l)
      eta[i * L + l] = eta_of(l, x0 + static_cast<double>(i) * dx);
    eta1[i] = eta_of(1, x0 + static_cast<double>(i) * dx);
  }
  // Lane 0 meets an infinite irregularity (rail infinitely high: δ = +∞, P = +∞, the state
  // turns Inf/NaN) 5 m into the bridge.
  const std::size_t i_bad = static_cast<std::size_t>((5.0 - x0) / dx);
  for (std::size_t i = i_bad; i < i_bad + 4; ++i)
    eta[i * L + 0] = -std::numeric_limits<double>::infinity();
  ttb::PassageWorkspace<ttb::Batch> ws(model);
  std::vector<ttb::PassageMetrics> out(L);
  ttb::simulate_passage<ttb::Batch>(model, eta, x0, dx, ws, out);
  EXPECT_EQ(out[0].status, ttb::LaneStatus::kNonFinite);
  EXPECT_FALSE(out[0].status_reason.empty());
  EXPECT_TRUE(std::isnan(out[0].sperling));
  EXPECT_TRUE(std::isfinite(out[0].wheel_load_reduction));  // frozen at the last good check
  // Lane 1 is exactly its own double run.
  ttb::PassageWorkspace<double> wd(model);
  std::vector<ttb::PassageMetrics> o1(1);
  ttb::simulate_passage<double>(model, eta1, x0, dx, wd, o1);
  EXPECT_EQ(out[1].status, ttb::LaneStatus::kOk);
  const auto a = flatten(out[1]), b = flatten(o1[0]);
  for (std::size_t i = 0; i < a.size(); ++i) expect_same(a[i], b[i], "metric " + std::to_string(i));
}

}  // namespace
