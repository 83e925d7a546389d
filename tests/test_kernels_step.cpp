// The fused step of the passage loop (kernels/passage_step.hpp step_fused) against the step as
// separate passes (step_separate_passes, the loop as first written): the whole passage, every
// metric, the final state (x, v, A_{n+1}, A_n) and lane 0's time history recorded at every step
// must be the same bit for bit, for one and two rails, the active window and the whole track,
// ballast shear on and off, compression-only seats, and chunk sizes that put a chunk edge at
// every node (1), at odd places (3) and the default. The separate passes are the reference: the
// claim is exact equality (same operations, same order), so the comparison is ==, no tolerance.
// A bug that reads a DOF before its update, writes an acceleration before its update has read
// A_{n−1}, or changes the order of the contributions to an acceleration, changes some number.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include "kernels/passage.hpp"
#include "kernels/passage_step.hpp"
#include "kernels/settlement.hpp"

namespace {

// 2 cars on 2 spans of 40 m at 250 km/h (the benchmark's quick model), rails and shear as given;
// margin: solver.active_track_margin_m (0: the whole track; < 0: the default window).
ttb::ModelParams params(int rails, bool shear, double margin) {
  ttb::ModelParams p;
  p.train.cars = {ttb::CarParams{}, ttb::pioneer_trailer()};
  p.bridge.spans = std::vector<ttb::SpanParams>(2);
  p.rails = rails;
  p.track.ballast_shear = shear;
  if (margin >= 0.0) p.solver.active_track_margin_m = margin;
  return p;
}

// η per lane and rail: two sines with lane phases plus a 4 mm dip on the first span (the
// compression-only seats open there); the right rail adds a 0.5 mm cross-level sine.
std::vector<double> make_eta(const ttb::CoupledModel& m, int rails, double x0, double dx,
                             std::size_t L) {
  const std::size_t n = static_cast<std::size_t>((m.irregularity_x_max() - x0) / dx) + 2;
  std::vector<double> eta(static_cast<std::size_t>(rails) * n * L);
  for (std::size_t r = 0; r < static_cast<std::size_t>(rails); ++r)
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t l = 0; l < L; ++l) {
        const double x = x0 + static_cast<double>(i) * dx, p = static_cast<double>(l);
        double e = 1e-3 * std::sin(2 * std::numbers::pi * x / 7.0 + p) +
                   1e-3 * std::sin(2 * std::numbers::pi * x / 31.0 + 2.0 * p);
        if (x > 10.0 && x < 22.0)
          e += 2e-3 * (1.0 - std::cos(2 * std::numbers::pi * (x - 10.0) / 12.0));
        if (r == 1) e -= 0.5e-3 * std::sin(2 * std::numbers::pi * x / 13.0 + p);
        eta[(r * n + i) * L + l] = e;
      }
  return eta;
}

// Compression-only seats of the unsettled track (bench/bench_passage.cpp dead_weight_seats).
ttb::FoundationPreload seats_of(const ttb::CoupledModel& model, const ttb::ModelParams& p) {
  ttb::irregularity::SettlementOptions o;
  o.model = ttb::irregularity::SupportModel::kUnilateral;
  const std::vector<ttb::SupportSettlement> none = {{0, 0.0}};
  const auto profile = ttb::irregularity::solve_settlement(
      p.bridge, p.track, ttb::irregularity::model_sleepers(model.tables()), none, o);
  ttb::FoundationPreload seats;
  seats.preload_n = profile.seat_force();
  seats.offset_n = profile.seat_force();
  return seats;
}

template <class V>
struct Run {
  std::vector<ttb::PassageMetrics> out;
  ttb::HistoryRecorder history;
  std::vector<V> x, v, a, a_prev;
};

template <class V>
Run<V> run(const ttb::CoupledModel& model, const std::vector<double>& eta, double x0, double dx,
           const ttb::FoundationPreload& seats, typename ttb::PassageWorkspace<V>::StepForm form,
           std::size_t chunk) {
  ttb::PassageWorkspace<V> ws(model);
  ws.step_form = form;
  ws.fused_chunk = chunk;
  Run<V> r;
  r.out.resize(ttb::kLanes<V>);
  r.history.every_steps = 1;
  ttb::simulate_passage<V>(model, eta, x0, dx, ws, r.out, &r.history, &seats);
  r.x = ws.x;
  r.v = ws.v;
  r.a = ws.a;
  r.a_prev.assign(ws.stepper.a_prev(), ws.stepper.a_prev() + ws.stepper.size());
  return r;
}

// Bitwise equality of two arrays of V (memcmp: also tells -0 from +0 and NaN payloads).
template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

void expect_same(const ttb::PassageMetrics& a, const ttb::PassageMetrics& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.wheel_load_reduction, b.wheel_load_reduction);
  EXPECT_EQ(a.wheel_load_reduction_per_car, b.wheel_load_reduction_per_car);
  EXPECT_EQ(a.wheel_load_reduction_raw, b.wheel_load_reduction_raw);
  EXPECT_EQ(a.carbody_acc_m_s2, b.carbody_acc_m_s2);
  EXPECT_EQ(a.carbody_acc_raw_m_s2, b.carbody_acc_raw_m_s2);
  EXPECT_EQ(a.sperling, b.sperling);
  EXPECT_EQ(a.deck_disp_mm_per_span, b.deck_disp_mm_per_span);
  EXPECT_EQ(a.deck_acc_m_s2_per_span, b.deck_acc_m_s2_per_span);
  EXPECT_EQ(a.deck_acc_raw_m_s2, b.deck_acc_raw_m_s2);
  EXPECT_EQ(a.contact_loss_count, b.contact_loss_count);
  EXPECT_EQ(a.min_wheel_load_N, b.min_wheel_load_N);
  EXPECT_EQ(a.max_wheel_load_N, b.max_wheel_load_N);
  EXPECT_EQ(a.hanging_sleeper_impacts, b.hanging_sleeper_impacts);
  EXPECT_EQ(a.peak_seat_force_N, b.peak_seat_force_N);
  EXPECT_EQ(a.wheelset_unloading, b.wheelset_unloading);
  EXPECT_EQ(a.wheelset_unloading_raw, b.wheelset_unloading_raw);
}

template <class V>
void check(int rails, bool shear, double margin, std::size_t chunk) {
  SCOPED_TRACE(::testing::Message()
               << "lanes " << ttb::kLanes<V> << ", rails " << rails << ", shear " << shear
               << ", margin " << margin << ", chunk " << chunk);
  const ttb::ModelParams p = params(rails, shear, margin);
  const ttb::CoupledModel model(p, 250.0 / 3.6);
  const double x0 = model.irregularity_x_min(), dx = 0.25;
  const std::vector<double> eta = make_eta(model, rails, x0, dx, ttb::kLanes<V>);
  const ttb::FoundationPreload seats = seats_of(model, p);
  using Form = typename ttb::PassageWorkspace<V>::StepForm;
  const Run<V> ref = run<V>(model, eta, x0, dx, seats, Form::kSeparatePasses, 0);
  const Run<V> fused = run<V>(model, eta, x0, dx, seats, Form::kFused, chunk);
  ASSERT_EQ(ref.out[0].status, ttb::LaneStatus::kOk);  // a real passage, not a diverged one
  for (std::size_t l = 0; l < ttb::kLanes<V>; ++l) expect_same(ref.out[l], fused.out[l]);
  EXPECT_TRUE(same_bits(ref.x, fused.x));
  EXPECT_TRUE(same_bits(ref.v, fused.v));
  EXPECT_TRUE(same_bits(ref.a, fused.a));
  EXPECT_TRUE(same_bits(ref.a_prev, fused.a_prev));
  EXPECT_TRUE(same_bits(ref.history.wheel_load_N, fused.history.wheel_load_N));
  EXPECT_TRUE(same_bits(ref.history.carbody_acc_m_s2, fused.history.carbody_acc_m_s2));
  EXPECT_TRUE(same_bits(ref.history.deck_acc_m_s2, fused.history.deck_acc_m_s2));
}

TEST(FusedStep, OneRailEqualsSeparatePassesBitForBit) {
  check<ttb::Batch>(1, false, -1.0, 0);
  check<ttb::Batch>(1, true, -1.0, 3);
  check<double>(1, true, -1.0, 1);
  check<double>(1, false, 0.0, 0);
}

TEST(FusedStep, TwoRailsEqualSeparatePassesBitForBit) {
  check<ttb::Batch>(2, true, -1.0, 0);
  check<ttb::Batch>(2, false, -1.0, 1);
  check<double>(2, true, 0.0, 3);
}

}  // namespace
