// The metric accumulator with two modelled rails (kernels/metrics.hpp, rails = 2), fed
// synthetic wheel-load histories in the two-rail kernel's order (P[2k] left, P[2k + 1] right of
// wheelset k) while the state stays at rest, so that only the wheel-load measures move:
// - the raw measures equal kernels/wheel_unloading.hpp's WheelUnloadingPeaks over the counting
//   window bit for bit (same lane-wise operations on the same loads);
// - the low-passed ones equal the same peaks of an independent Butterworth chain run on
//   P − P₀ from step 0 (the accumulator's documented filter) bit for bit, and a slow load
//   transfer P₀(1 ± a sin) gives the rate a to the filter's and the sampling's error;
// - a wheelset that unloads both wheels together has rate exactly 0, per car the maximum of
//   its wheelsets is reported;
// - rails = 1 reads one load per wheelset and reports no wheelset rate;
// - contact losses are counted per physical wheel: symmetric two-rail loads give the one-rail
//   count and duration bit for bit (a one-rail wheel stands for both wheels of its wheelset),
//   a loss of the left wheels alone counts half of it;
// - an 8-lane batch gives every lane the double accumulator's metrics bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>
#include <stdexcept>
#include <vector>

#include "kernels/filters.hpp"
#include "kernels/metrics.hpp"
#include "kernels/model.hpp"
#include "kernels/wheel_unloading.hpp"
#include "models/small_model.hpp"

namespace {

// The small model of the lane tests: a motor and a trailer car over two 40 m spans.
using ttb_test::small_params;

constexpr double kTransferHz = 1.0;  // load transfer frequency, Hz (20x below the 20 Hz cutoff)

// Amplitude of wheelset k's load transfer in lane `lane`, -: distinct per wheelset and lane.
double amplitude(std::size_t k, std::size_t lane) {
  return 0.05 + 0.04 * static_cast<double>(k) + 0.01 * static_cast<double>(lane);
}

// Loads of every wheel at step n (rails = 2 order), N. Wheelset 3 (car 0's last) unloads both
// wheels together, P₀(1 − b sin); the others transfer load, P₀(1 ± a_k sin(ωt + k)).
void loads_at(const ttb::ModelTables& T, std::size_t n, std::size_t lane, double* P) {
  const double t = static_cast<double>(n) * T.dt;
  for (std::size_t k = 0; k < T.n_wheels; ++k) {
    const double P0 = T.wheel_static_load[k];
    const double s = std::sin(2.0 * std::numbers::pi * kTransferHz * t + static_cast<double>(k));
    const double a = amplitude(k, lane);
    if (k == 3) {
      P[2 * k] = P[2 * k + 1] = P0 * (1.0 - a * s);
    } else {
      P[2 * k] = P0 * (1.0 + a * s);
      P[2 * k + 1] = P0 * (1.0 - a * s);
    }
  }
}

struct Reference {
  double wheel_raw = 0.0, wheel_filtered = 0.0;  // max over wheels of (P₀ − P)/P₀
  double set_raw = 0.0, set_filtered = 0.0;      // max over wheelsets of the GB rate
  std::vector<double> set_filtered_per_car;
};

// The measures recomputed outside the accumulator: WheelUnloadingPeaks on the raw loads and
// on P₀ + LP(P − P₀) of an independent filter chain, over the counting window.
Reference reference(const ttb::ModelTables& T, std::size_t lane) {
  const std::size_t nw = 2 * T.n_wheels;
  std::vector<double> p0(nw);
  for (std::size_t w = 0; w < nw; ++w) p0[w] = T.wheel_static_load[w / 2];
  ttb::WheelUnloadingPeaks<double> raw(p0), filtered(p0);
  const ttb::ButterworthLowPass lp =
      ttb::butterworth_lowpass(T.metrics.wheel_load_cutoff_hz, T.dt, T.metrics.filter_order);
  std::vector<ttb::ButterworthState<double>> state(nw);
  std::vector<double> P(nw), y(nw), Pf(nw), y_min(nw, 0.0);
  for (std::size_t n = 0; n <= T.steps; ++n) {
    loads_at(T, n, lane, P.data());
    for (std::size_t w = 0; w < nw; ++w) {
      y[w] = state[w].filter(P[w] - p0[w], lp);
      Pf[w] = p0[w] + y[w];
    }
    if (n < T.window_begin || n >= T.window_end) continue;
    raw.update(P);
    filtered.update(Pf);
    for (std::size_t w = 0; w < nw; ++w) y_min[w] = std::min(y_min[w], y[w]);
  }
  Reference r;
  r.wheel_raw = raw.max_wheel_peak();
  // The filtered per-wheel value as −min LP(P − P₀)/P₀ (the rounding of P₀ − (P₀ + y) would
  // differ from −y in the last bit).
  for (std::size_t w = 0; w < nw; ++w)
    r.wheel_filtered = std::max(r.wheel_filtered, -y_min[w] / p0[w]);
  r.set_raw = raw.max_wheelset_peak();
  r.set_filtered = filtered.max_wheelset_peak();
  r.set_filtered_per_car.assign(T.n_cars, 0.0);
  for (std::size_t k = 0; k < T.n_wheels; ++k) {
    double& c = r.set_filtered_per_car[T.wheel_car[k]];
    c = std::max(c, filtered.wheelset_peak(k));
  }
  return r;
}

// Runs the accumulator (value type V) over the history at rest (x = initial state, a = 0),
// loads from loads_at (lane l of V gets the history of lane first_lane + l).
template <class V>
std::vector<ttb::PassageMetrics> accumulate(const ttb::CoupledModel& model, std::size_t rails,
                                            std::size_t first_lane = 0) {
  const ttb::ModelTables& T = model.tables();
  constexpr std::size_t L = ttb::kLanes<V>;
  ttb::MetricAccumulator<V> acc(model, rails);
  const std::size_t nd = T.layout.n_dof;
  std::vector<V> x(nd), a(nd, V(0.0));
  for (std::size_t i = 0; i < nd; ++i) x[i] = V(T.initial_x[i]);
  const std::size_t nw = acc.n_wheels();
  std::vector<V> P(nw);
  std::vector<double> lane_loads(2 * T.n_wheels);
  alignas(64) double buf[L];
  acc.reset(T, x.data());
  for (std::size_t n = 0; n <= T.steps; ++n) {
    for (std::size_t w = 0; w < nw; ++w) {
      for (std::size_t l = 0; l < L; ++l) {
        loads_at(T, n, first_lane + l, lane_loads.data());
        // One rail: wheelset k's load is its left wheel's.
        buf[l] = rails == 2 ? lane_loads[w] : lane_loads[2 * w];
      }
      P[w] = ttb::ops::load<V>(buf);
    }
    acc.update(T, n, x.data(), a.data(), P.data());
  }
  std::vector<ttb::PassageMetrics> out(L);
  acc.finish(T, out);
  return out;
}

TEST(KernelsMetricsRails, TwoRailMeasuresEqualTheReferenceBitForBit) {
  const ttb::CoupledModel model(small_params(), 200.0 / 3.6);
  const ttb::ModelTables& T = model.tables();
  ASSERT_EQ(T.n_wheels, 8u);
  ASSERT_GT(T.window_end, T.window_begin);
  // At least one whole transfer period inside the window, and the filter settled at its
  // start: the slowest pole of the 4th-order 20 Hz Butterworth decays at 2π·20·sin(π/8) =
  // 48 1/s, so the start-up transient is below e^-10 after 0.2 s.
  ASSERT_GT(static_cast<double>(T.window_end - T.window_begin) * T.dt, 1.0 / kTransferHz);
  ASSERT_GT(static_cast<double>(T.window_begin) * T.dt, 0.2);

  const ttb::PassageMetrics m = accumulate<double>(model, 2)[0];
  const Reference r = reference(T, 0);
  EXPECT_EQ(m.wheel_load_reduction_raw, r.wheel_raw);
  EXPECT_EQ(m.wheel_load_reduction, r.wheel_filtered);
  EXPECT_EQ(m.wheelset_unloading_raw, r.set_raw);
  EXPECT_EQ(m.wheelset_unloading, r.set_filtered);
  ASSERT_EQ(m.wheelset_unloading_per_car.size(), T.n_cars);
  for (std::size_t c = 0; c < T.n_cars; ++c)
    EXPECT_EQ(m.wheelset_unloading_per_car[c], r.set_filtered_per_car[c]) << "car " << c;

  // Physics of the history: the largest transfer is wheelset 7's, a = 0.05 + 7·0.04 = 0.33
  // (car 1), car 0's largest wheelset 2's, 0.13 (wheelset 3 unloads both wheels: rate 0, but
  // (P₀ − P)/P₀ = 0.17 per wheel). Raw: the sampled peak of a sine is below a by at most
  // a(2π f Δt)²/8 ≤ 2e-8 a; plus rounding. Filtered: linear, so LP(−x) = −LP(x) bitwise and the
  // rate is |LP(a P₀ sin)|/P₀ = a|H(f)| at the sampled peak; |H(1 Hz)| = 1/√(1 + (1/20)⁸) =
  // 1 − 2e-11 and the bilinear warping of 1 Hz at Δt ≈ 1e-4 s is 1e-8 relative: 1e-6 a bounds
  // every term with a margin of 50.
  EXPECT_NEAR(m.wheelset_unloading_raw, 0.33, 1e-6 * 0.33);
  EXPECT_NEAR(m.wheelset_unloading, 0.33, 1e-6 * 0.33);
  EXPECT_NEAR(m.wheelset_unloading_per_car[0], 0.13, 1e-6 * 0.13);
  EXPECT_NEAR(m.wheelset_unloading_per_car[1], 0.33, 1e-6 * 0.33);
  EXPECT_NEAR(m.wheel_load_reduction_raw, 0.33, 1e-6 * 0.33);
  EXPECT_NEAR(m.wheel_load_reduction_per_car[0], 0.17, 1e-6 * 0.17);
}

TEST(KernelsMetricsRails, EqualUnloadingOfBothWheelsHasRateZero) {
  // Every wheelset unloading both wheels together: the GB rate sees nothing, exactly.
  ttb::ModelParams p = small_params();
  const ttb::CoupledModel model(p, 200.0 / 3.6);
  const ttb::ModelTables& T = model.tables();
  ttb::MetricAccumulator<double> acc(model, 2);
  ASSERT_EQ(acc.n_wheels(), 2 * T.n_wheels);
  std::vector<double> x(T.initial_x), a(T.layout.n_dof, 0.0), P(acc.n_wheels());
  acc.reset(T, x.data());
  for (std::size_t n = 0; n <= T.steps; ++n) {
    const double s = std::sin(2.0 * std::numbers::pi * 3.0 * static_cast<double>(n) * T.dt);
    for (std::size_t w = 0; w < P.size(); ++w) P[w] = acc.static_load(w) * (1.0 - 0.2 * s);
    acc.update(T, n, x.data(), a.data(), P.data());
  }
  ttb::PassageMetrics m;
  acc.finish(T, std::span<ttb::PassageMetrics>(&m, 1));
  EXPECT_EQ(m.wheelset_unloading, 0.0);
  EXPECT_EQ(m.wheelset_unloading_raw, 0.0);
  EXPECT_NEAR(m.wheel_load_reduction_raw, 0.2, 1e-6 * 0.2);  // sampled-peak bound as above
}

TEST(KernelsMetricsRails, OneRailReadsOneLoadPerWheelsetAndReportsNoRate) {
  const ttb::CoupledModel model(small_params(), 200.0 / 3.6);
  const ttb::ModelTables& T = model.tables();
  EXPECT_EQ(ttb::modelled_rails(T), 1u);  // the one-rail layout
  ttb::MetricAccumulator<double> acc(model);
  EXPECT_EQ(acc.rails(), 1u);
  EXPECT_EQ(acc.n_wheels(), T.n_wheels);
  const ttb::PassageMetrics m = accumulate<double>(model, 1)[0];
  EXPECT_EQ(m.wheelset_unloading, 0.0);
  EXPECT_EQ(m.wheelset_unloading_raw, 0.0);
  EXPECT_TRUE(m.wheelset_unloading_per_car.empty());
  // One load per wheelset, its left wheel's: the per-wheel measure is the left wheels' one.
  const Reference r = reference(T, 0);
  double left_raw = 0.0;
  for (std::size_t n = T.window_begin; n < T.window_end; ++n) {
    std::vector<double> P(2 * T.n_wheels);
    loads_at(T, n, 0, P.data());
    for (std::size_t k = 0; k < T.n_wheels; ++k)
      left_raw = std::max(left_raw, ttb::wheel_unloading(P[2 * k], T.wheel_static_load[k]));
  }
  EXPECT_EQ(m.wheel_load_reduction_raw, left_raw);
  EXPECT_LE(m.wheel_load_reduction_raw, r.wheel_raw);
}

// Contact-loss count and duration of the accumulator (rails 1 or 2) fed, at rest, the loads
// load(n, k, side) of wheelset k (side 0 left, 1 right; one rail reads side 0).
template <class Load>
ttb::PassageMetrics contact_run(const ttb::CoupledModel& model, std::size_t rails, Load load) {
  const ttb::ModelTables& T = model.tables();
  ttb::MetricAccumulator<double> acc(model, rails);
  std::vector<double> x(T.initial_x), a(T.layout.n_dof, 0.0), P(acc.n_wheels());
  acc.reset(T, x.data());
  for (std::size_t n = 0; n <= T.steps; ++n) {
    for (std::size_t w = 0; w < P.size(); ++w) P[w] = load(n, w / rails, w % rails);
    acc.update(T, n, x.data(), a.data(), P.data());
  }
  ttb::PassageMetrics m;
  acc.finish(T, std::span<ttb::PassageMetrics>(&m, 1));
  return m;
}

TEST(KernelsMetricsRails, ContactLossIsCountedPerWheel) {
  // Every wheelset k unloads as P₀ max(0, 1 − 1.3 sin(2π 3 Hz t + k)): out of contact for a
  // part of every period. One rail: the modelled wheel stands for both wheels of the wheelset,
  // which lose contact together, so each transition counts twice (kernels/metrics.hpp
  // "Counts"). Symmetric two-rail loads: both wheels modelled, each counts once: the same
  // count, and the same duration bit for bit (each one-rail time is added twice in a row, the
  // order of the two-rail sum's left and right wheel). Left wheels alone lifting (the right
  // ones at P₀(1 + 0.3 sin), never 0): half the count.
  const ttb::CoupledModel model(small_params(), 200.0 / 3.6);
  const ttb::ModelTables& T = model.tables();
  const auto lifting = [&T](std::size_t n, std::size_t k) {
    const double t = static_cast<double>(n) * T.dt;
    const double s = std::sin(2.0 * std::numbers::pi * 3.0 * t + static_cast<double>(k));
    return T.wheel_static_load[k] * std::max(0.0, 1.0 - 1.3 * s);
  };
  const auto steady = [&T](std::size_t n, std::size_t k) {
    const double t = static_cast<double>(n) * T.dt;
    const double s = std::sin(2.0 * std::numbers::pi * 3.0 * t + static_cast<double>(k));
    return T.wheel_static_load[k] * (1.0 + 0.3 * s);
  };
  const auto symmetric = [&](std::size_t n, std::size_t k, std::size_t) { return lifting(n, k); };
  const auto left_only = [&](std::size_t n, std::size_t k, std::size_t side) {
    return side == 0 ? lifting(n, k) : steady(n, k);
  };
  // Independent count of the 1 → 0 transitions of the wheelsets' histories in the window.
  int transitions = 0;
  for (std::size_t k = 0; k < T.n_wheels; ++k)
    for (std::size_t n = T.window_begin; n < T.window_end; ++n)
      transitions += n > 0 && lifting(n - 1, k) > 0.0 && !(lifting(n, k) > 0.0);
  ASSERT_GT(transitions, 0);
  const ttb::PassageMetrics one = contact_run(model, 1, symmetric);
  const ttb::PassageMetrics two = contact_run(model, 2, symmetric);
  const ttb::PassageMetrics left = contact_run(model, 2, left_only);
  EXPECT_EQ(one.contact_loss_count, 2 * transitions);
  EXPECT_EQ(two.contact_loss_count, one.contact_loss_count);
  EXPECT_EQ(two.contact_loss_duration_s, one.contact_loss_duration_s);
  EXPECT_GT(two.contact_loss_duration_s, 0.0);
  EXPECT_EQ(left.contact_loss_count, transitions);
  // Each wheel's time is the same recursive sum in both runs; the totals add the left wheels'
  // times once (8 terms, sum S_L) and the one-rail ones twice (16 terms, 2 S_L). Recursive
  // summation of N terms errs by at most (N − 1) u S (Higham 2002, §4.2): |2 fl(S_L) − 2 S_L|
  // ≤ 14 u S_L and |fl(one) − 2 S_L| ≤ 30 u S_L, together 22 u of the one-rail total; 32 u.
  EXPECT_NEAR(2.0 * left.contact_loss_duration_s, one.contact_loss_duration_s,
              32.0 * 0x1p-53 * one.contact_loss_duration_s);
}

TEST(KernelsMetricsRails, BadRailCountOrStaticLoadsAreRefused) {
  const ttb::CoupledModel model(small_params(), 200.0 / 3.6);
  EXPECT_THROW(ttb::MetricAccumulator<double>(model, 3), std::invalid_argument);
  const std::vector<double> wrong(3, 1.0);
  EXPECT_THROW(ttb::MetricAccumulator<double>(model, 2, wrong), std::invalid_argument);
  // Explicit per-wheel static loads are the ones used.
  std::vector<double> p0(2 * model.n_wheels());
  for (std::size_t w = 0; w < p0.size(); ++w) p0[w] = 6.0e4 + 100.0 * static_cast<double>(w);
  const ttb::MetricAccumulator<double> acc(model, 2, p0);
  for (std::size_t w = 0; w < p0.size(); ++w) EXPECT_EQ(acc.static_load(w), p0[w]);
}

TEST(KernelsMetricsRails, BatchLanesEqualTheDoubleAccumulatorBitForBit) {
  // Every lane its own history (amplitudes differ by lane); each lane of the batch against the
  // double accumulator run on that lane's history, every wheel-load field, and the reference.
  const ttb::CoupledModel model(small_params(), 200.0 / 3.6);
  const ttb::ModelTables& T = model.tables();
  const auto batch = accumulate<ttb::Batch>(model, 2);
  for (std::size_t l = 0; l < ttb::kLanes<ttb::Batch>; ++l) {
    const ttb::PassageMetrics& m = batch[l];
    const ttb::PassageMetrics d = accumulate<double>(model, 2, l)[0];
    EXPECT_EQ(m.wheelset_unloading, d.wheelset_unloading) << "lane " << l;
    EXPECT_EQ(m.wheelset_unloading_raw, d.wheelset_unloading_raw) << "lane " << l;
    EXPECT_EQ(m.wheelset_unloading_per_car, d.wheelset_unloading_per_car) << "lane " << l;
    EXPECT_EQ(m.wheel_load_reduction, d.wheel_load_reduction) << "lane " << l;
    EXPECT_EQ(m.wheel_load_reduction_raw, d.wheel_load_reduction_raw) << "lane " << l;
    EXPECT_EQ(m.wheel_load_reduction_per_car, d.wheel_load_reduction_per_car) << "lane " << l;
    EXPECT_EQ(m.min_wheel_load_N, d.min_wheel_load_N) << "lane " << l;
    EXPECT_EQ(m.max_wheel_load_N, d.max_wheel_load_N) << "lane " << l;
    EXPECT_EQ(m.contact_loss_count, d.contact_loss_count) << "lane " << l;
    const Reference r = reference(T, l);
    EXPECT_EQ(m.wheelset_unloading, r.set_filtered) << "lane " << l;
    EXPECT_EQ(m.wheelset_unloading_raw, r.set_raw) << "lane " << l;
    // Lanes carry different histories: wheelset 7's amplitude 0.33 + 0.01 l (bound as above).
    const double a7 = amplitude(7, l);
    EXPECT_NEAR(m.wheelset_unloading, a7, 1e-6 * a7) << "lane " << l;
  }
}

}  // namespace
