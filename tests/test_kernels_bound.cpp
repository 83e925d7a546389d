// The displacement bound of the lane-health check (kernels/metrics.hpp check_health): it acts on
// the displacement from the static equilibrium the run starts from, |x − x_static|, not on the
// displacement from the unloaded position, and a lane that trips it is named by DOF, value and
// key. Small case: motor + trailer car, 2 × 40 m spans, short approaches.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "kernels/layout.hpp"
#include "kernels/passage.hpp"
#include "models/small_model.hpp"

namespace {

ttb::ModelParams small_params(double bound_m) {
  ttb::ModelParams p = ttb_test::small_params();
  p.solver.displacement_bound_m = bound_m;
  return p;
}

// Irregularity of every lane: a constant offset `eta_m` (m, + = rail lower) per lane, faded in
// by the step loop over solver.irregularity_ramp_m.
template <class V>
std::vector<ttb::PassageMetrics> run(const ttb::CoupledModel& model,
                                     const std::vector<double>& eta_m) {
  constexpr std::size_t L = ttb::kLanes<V>;
  const double x0 = model.irregularity_x_min(), dx = 0.5;
  const std::size_t n = static_cast<std::size_t>((model.irregularity_x_max() - x0) / dx) + 2;
  std::vector<double> eta(n * L);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t l = 0; l < L; ++l) eta[i * L + l] = eta_m[l];
  ttb::PassageWorkspace<V> ws(model);
  std::vector<ttb::PassageMetrics> out(L);
  ttb::simulate_passage<V>(model, eta, x0, dx, ws, out);
  return out;
}

// The number after `key` in `text` (NaN when absent).
double number_after(const std::string& text, const std::string& key) {
  const std::size_t p = text.find(key);
  if (p == std::string::npos) return std::nan("");
  return std::strtod(text.c_str() + p + key.size(), nullptr);
}

}  // namespace

TEST(KernelsBound, DofNamesFollowTheLayout) {
  const ttb::StateLayout L = ttb::StateLayout::make(3, 200, 50, 20, 6);
  EXPECT_EQ(ttb::dof_name(L, L.car_dof(2, ttb::kCarbodyBounce)), "car 2 carbody bounce");
  EXPECT_EQ(ttb::dof_name(L, L.car_dof(0, ttb::bogie_pitch(1))), "car 0 rear bogie pitch");
  EXPECT_EQ(ttb::dof_name(L, L.car_dof(1, ttb::wheelset_dof(3))), "car 1 wheelset 3");
  EXPECT_EQ(ttb::dof_name(L, L.rail.begin + 2 * 57), "rail node 57");
  EXPECT_EQ(ttb::dof_name(L, L.rail.begin + 2 * 57 + 1), "rail node 57 rotation");
  EXPECT_EQ(ttb::dof_name(L, L.sleepers.begin), "sleeper 0");
  EXPECT_EQ(ttb::dof_name(L, L.ballast.end() - 1), "ballast block 19");
  EXPECT_EQ(ttb::dof_name(L, L.modal.begin + 5), "modal coordinate 5");
}

// The Pioneer motor car's air springs are soft: its carbody sits well below a 0.2 m bound at
// static equilibrium, measured from the unloaded position. The old check (|x| > bound) flagged
// every such run at the first health check; from the static state the smooth-track dynamics are
// millimetres, 100 times below the bound.
TEST(KernelsBound, SoftSuspensionBeyondTheBoundAtRestRunsOk) {
  const double bound = 0.2;  // m
  const ttb::CoupledModel model(small_params(bound), 200.0 / 3.6);
  const ttb::ModelTables& T = model.tables();
  const double static_carbody = T.initial_x[T.layout.car_dof(0, ttb::kCarbodyBounce)];
  ASSERT_GT(static_carbody, bound) << "the premise: static deflection beyond the bound";
  const auto out = run<double>(model, {0.0});
  EXPECT_EQ(out[0].status, ttb::LaneStatus::kOk) << out[0].status_reason;
  EXPECT_EQ(out[0].status_reason, "");
}

// A genuine excursion: the rail raised by 1 m (η = −1 m, faded in) lifts every wheel ~1 m off
// its static position, 5× the 0.2 m bound. In a batch only that lane trips; its reason names a
// vehicle DOF, the value beyond the bound and the key with its value; the other lanes equal
// the scalar run of the same input exactly.
TEST(KernelsBound, GenuineExcursionIsFlaggedWithDofValueAndKey) {
  const double bound = 0.2;  // m
  const ttb::CoupledModel model(small_params(bound), 200.0 / 3.6);
  constexpr std::size_t L = ttb::kLanes<ttb::Batch>;
  std::vector<double> eta(L, 0.0);
  const std::size_t bad = L - 1;
  eta[bad] = -1.0;
  const auto out = run<ttb::Batch>(model, eta);
  const auto ref = run<double>(model, {0.0});
  const auto ref_bad = run<double>(model, {-1.0});
  for (std::size_t l = 0; l < L; ++l) {
    if (l == bad) continue;
    EXPECT_EQ(out[l].status, ttb::LaneStatus::kOk) << l << ": " << out[l].status_reason;
    EXPECT_EQ(out[l].wheel_load_reduction, ref[0].wheel_load_reduction) << l;
    EXPECT_EQ(out[l].deck_disp_mm, ref[0].deck_disp_mm) << l;
  }
  const ttb::PassageMetrics& m = out[bad];
  ASSERT_EQ(m.status, ttb::LaneStatus::kOutOfBounds) << m.status_reason;
  EXPECT_EQ(m.status_reason, ref_bad[0].status_reason);  // lane = scalar, reason included
  EXPECT_NE(m.status_reason.find("solver.displacement_bound_m = 0.2 m"), std::string::npos)
      << m.status_reason;
  EXPECT_NE(m.status_reason.find(" at car "), std::string::npos) << m.status_reason;
  EXPECT_NE(m.status_reason.find("(state index "), std::string::npos) << m.status_reason;
  const double value = number_after(m.status_reason, "x - x_static = ");
  EXPECT_LT(value, -bound) << m.status_reason;  // lifted: upward is negative
  EXPECT_TRUE(std::isnan(m.sperling));
}
