// The graded-stiffness transition zone (bridge.transition_length_m and
// bridge.transition_stiffness_factor; docs/model.md "Transition zone"):
// - the element table: every embankment seat's ballast and subgrade (k and c) are f(d) times the
//   nominal elements, f the linear ramp from F at the abutment to 1 at d = ℓ (written out here
//   on its own); bridge seats and seats beyond the zone keep the nominal elements bit for bit;
//   the foundation force blocks of one and of two rails apply each seat's own elements;
// - the settlement statics' seats carry the same factor (series stiffness and block sag);
// - a uniformly loaded rail across a graded abutment (the rail's weight, sleeper weights, no
//   settlement): far from the abutment the closed form of each side (each seat carries q a),
//   and along the whole track an independent finite-difference solve of
//   EI w'''' + Σ_i k_i δ(x − x_i) (w − c_i) = q, which converges at second order onto the FE
//   solution;
// - bad transition keys are refused naming the key, its value and what was expected.
#include <gtest/gtest.h>

#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "kernels/coupled_forces.hpp"
#include "kernels/input_error.hpp"
#include "kernels/model.hpp"
#include "kernels/params.hpp"
#include "kernels/settlement.hpp"
#include "kernels/track.hpp"
#include "models/tiny_study.hpp"
#include "study/study.hpp"

namespace ti = ttb::irregularity;

namespace {

constexpr double kLength = 6.0;  // ℓ, m
constexpr double kFactor = 2.5;  // F, -: near k_bridge / k_embankment of the foundation (2.78)
constexpr double kEps = std::numeric_limits<double>::epsilon();

// f(d) = 1 + (F − 1)(1 − d/ℓ) on [0, ℓ], 1 beyond: the specification, written independently
// of ttb::transition_factor (the same function to rounding).
double expected_factor(double d) {
  return d <= kLength ? 1.0 + (kFactor - 1.0) * (1.0 - d / kLength) : 1.0;
}

// Tolerance on a seat's factor f ≥ 1 (relative): the element table takes x from the sleeper
// grid, ti::model_sleepers from rail_x0 + h · node; each is a product and a sum of values below
// 64 m, so they differ by a few ulp(64 m) (8 allowed), which moves f by (F − 1) δx / ℓ; the two
// forms of f and the products with k add a few eps (8).
const double kFactorTolerance = (kFactor - 1.0) * 8.0 * 64.0 * kEps / kLength + 8.0 * kEps;

// Two 20 m spans, 20 m approaches, the transition above; a two-car train.
ttb::ModelParams graded_model(int rails) {
  ttb::ModelParams p;
  p.rails = rails;
  p.train.cars.resize(2);
  p.train.cars[1] = ttb::pioneer_trailer();
  p.bridge.spans.assign(2, ttb::SpanParams{});
  for (auto& s : p.bridge.spans) s.length = 20.0;
  p.bridge.approach_length = 20.0;
  p.bridge.modes_per_span = 3;
  p.bridge.elements_per_span = 10;
  p.bridge.transition_length = kLength;
  p.bridge.transition_stiffness_factor = kFactor;
  p.solver.lead_in_m = 15.0;
  p.solver.irregularity_ramp_m = 10.0;
  p.solver.run_out_m = 5.0;
  p.solver.track_end_buffer_m = 15.0;
  return p;
}

// Distance of an embankment sleeper at x from its abutment (bridge from 0 to bridge_end), m.
double abutment_distance(double x, double bridge_end) { return x < 0.0 ? -x : x - bridge_end; }

}  // namespace

TEST(Transition, ElementTableIsGradedOnTheEmbankmentOnly) {
  const ttb::CoupledModel model(graded_model(1), 250.0 / 3.6);
  const ttb::ModelTables& T = model.tables();
  const ttb::TrackElements& E = T.track;
  const auto sleepers = ti::model_sleepers(T);
  std::size_t graded_before = 0, graded_after = 0;
  for (std::size_t s = 0; s < E.seats.size(); ++s) {
    const ttb::RailSeat& seat = E.seats[s];
    SCOPED_TRACE("seat " + std::to_string(s) + " at x = " + std::to_string(sleepers[s].x));
    if (seat.ballast < 0) {  // the bridge: never graded
      EXPECT_EQ(seat.ballast_element.k_n_m, E.ballast.k_n_m);
      EXPECT_EQ(seat.ballast_element.c_n_s_m, E.ballast.c_n_s_m);
      continue;
    }
    const double d = abutment_distance(sleepers[s].x, T.bridge_end);
    if (d > kLength) {  // beyond the zone: the nominal elements, bit for bit
      EXPECT_EQ(seat.ballast_element.k_n_m, E.ballast.k_n_m);
      EXPECT_EQ(seat.ballast_element.c_n_s_m, E.ballast.c_n_s_m);
      EXPECT_EQ(seat.subgrade_element.k_n_m, E.subgrade.k_n_m);
      EXPECT_EQ(seat.subgrade_element.c_n_s_m, E.subgrade.c_n_s_m);
      continue;
    }
    (sleepers[s].x < 0.0 ? graded_before : graded_after) += 1;
    const double f = expected_factor(d), tol = kFactorTolerance * f;
    EXPECT_NEAR(seat.ballast_element.k_n_m, f * E.ballast.k_n_m, tol * E.ballast.k_n_m);
    EXPECT_NEAR(seat.ballast_element.c_n_s_m, f * E.ballast.c_n_s_m, tol * E.ballast.c_n_s_m);
    EXPECT_NEAR(seat.subgrade_element.k_n_m, f * E.subgrade.k_n_m, tol * E.subgrade.k_n_m);
    EXPECT_NEAR(seat.subgrade_element.c_n_s_m, f * E.subgrade.c_n_s_m, tol * E.subgrade.c_n_s_m);
    EXPECT_GT(f, 1.0);
  }
  // ℓ = 6 m at 0.6 m spacing: 10 sleepers per side (the joints' half bay: d = 0.3, 0.9, ...).
  EXPECT_EQ(graded_before, 10u);
  EXPECT_EQ(graded_after, 10u);
  // The nominal values are the track keys (the far embankment and the bridge).
  const ttb::TrackParams track;
  EXPECT_EQ(E.ballast.k_n_m, track.ballast_stiffness);
  EXPECT_EQ(E.subgrade.k_n_m, track.subgrade_stiffness);
}

TEST(Transition, FoundationForcesApplyTheSeatsOwnElements) {
  // A ballast block displaced alone by u (everything else at rest): the block feels
  // −(f k_b + f k_g) u / m_b and its sleeper f k_b u / m_s, with f its seat's factor. One rail
  // and two rails (both rails' blocks displaced: the same per side); exact but for the
  // rounding of two sums and a product (4 eps) and the factor's tolerance.
  constexpr double u = 1e-4;  // m
  for (int rails : {1, 2}) {
    SCOPED_TRACE("rails = " + std::to_string(rails));
    const ttb::CoupledModel model(graded_model(rails), 250.0 / 3.6);
    const ttb::ModelTables& T = model.tables();
    const ttb::StateLayout& L = T.layout;
    const auto sleepers = ti::model_sleepers(T);
    const ttb::TrackParams track;
    std::size_t checked = 0;
    for (std::size_t s = 0; s < T.track.seats.size(); ++s) {
      const int b = T.track.seats[s].ballast;
      if (b < 0) continue;
      const double d = abutment_distance(sleepers[s].x, T.bridge_end);
      if (d > 2.0 * kLength) continue;  // the zone and a few nominal seats beside it
      std::vector<double> x(L.n_dof, 0.0), v(L.n_dof, 0.0), a(L.n_dof, 0.0);
      const std::size_t bi = static_cast<std::size_t>(b);
      for (std::size_t r = 0; r < L.rails; ++r) x[L.ballast_block(r, bi)] = u;
      const ttb::detail::TrackRange win = ttb::detail::full_track(T);
      if (rails == 2) {
        ttb::detail::foundation_forces_two_rails<double>(T, x.data(), v.data(), a.data(), win);
      } else {
        ttb::detail::foundation_forces<double>(T, x.data(), v.data(), a.data(), win);
      }
      const double f = expected_factor(d);
      const double kb = f * track.ballast_stiffness, kg = f * track.subgrade_stiffness;
      const double a_block = -(kb + kg) * u / track.ballast_mass;
      const double a_sleeper = kb * u / track.half_sleeper_mass;
      for (std::size_t r = 0; r < L.rails; ++r)
        EXPECT_NEAR(a[L.ballast_block(r, bi)], a_block,
                    (kFactorTolerance + 4 * kEps) * std::abs(a_block))
            << "seat " << s;
      EXPECT_NEAR(a[L.sleeper_bounce(s)], a_sleeper,
                  (kFactorTolerance + 4 * kEps) * std::abs(a_sleeper))
          << "seat " << s;
      if (rails == 2) {
        EXPECT_EQ(a[L.sleeper_roll(s)], 0.0) << "seat " << s;
      }
      ++checked;
    }
    EXPECT_EQ(checked, 40u);  // 20 sleepers within 2ℓ of each abutment
  }
}

TEST(Transition, SettlementSeatsCarryTheSameFactor) {
  const ttb::ModelParams p = graded_model(1);
  const ttb::CoupledModel model(p, 250.0 / 3.6);
  const auto sleepers = ti::model_sleepers(model.tables());
  const ti::SeatSupports seats = ti::settlement_seats(p.bridge, p.track, sleepers, {});
  const ttb::TrackParams& t = p.track;
  const double g = ttb::CoupledModel::kGravity;
  const double k_series = t.ballast_stiffness * t.subgrade_stiffness /
                          (t.ballast_stiffness + t.subgrade_stiffness);  // N/m
  for (std::size_t s = 0; s < sleepers.size(); ++s) {
    SCOPED_TRACE("seat " + std::to_string(s));
    if (sleepers[s].on_bridge) {
      EXPECT_EQ(seats.foundation_stiffness[s], t.ballast_stiffness);
      continue;
    }
    const double f = expected_factor(abutment_distance(sleepers[s].x, model.tables().bridge_end));
    // Series of two springs in two forms and a product: a few roundings each (16 eps).
    EXPECT_NEAR(seats.foundation_stiffness[s], f * k_series, 16 * kEps * f * k_series);
    const double sag = t.ballast_mass * g / (f * t.subgrade_stiffness);
    EXPECT_NEAR(seats.base[s], sag, 16 * kEps * sag);
  }
}

namespace {

// The track of the static check: one 40 m span, 60 m approaches, sleepers mid-bay at the
// joints (x = 0.3 + 0.6 k) from −59.7 to 99.7 m; on the bridge 0 ≤ x ≤ 40.
ttb::BridgeParams static_bridge() {
  ttb::BridgeParams b;
  b.spans.assign(1, ttb::SpanParams{});
  b.approach_length = 60.0;
  b.transition_length = kLength;
  b.transition_stiffness_factor = kFactor;
  return b;
}

std::vector<ti::SleeperSeat> static_sleepers() {
  std::vector<ti::SleeperSeat> out;
  for (int k = -100; k <= 166; ++k) {
    const double x = 0.3 + 0.6 * k;
    out.push_back({x, x >= 0.0 && x <= 40.0});
  }
  return out;
}

// The rail seat as the rail sees it: pad k_p, sleeper of weight W, foundation k_f on base b.
// The sleeper's balance k_p (w − z) + W = k_f (z − b) eliminates z: the rail feels
// k_s (w − c) with k_s = k_p k_f / (k_p + k_f) and c = b + W / k_f.
struct EffectiveSeat {
  double k, c;
};

EffectiveSeat effective_seat(const ttb::TrackParams& t, const ti::SleeperSeat& seat) {
  const double g = ttb::CoupledModel::kGravity, W = t.half_sleeper_mass * g;
  double kf = t.ballast_stiffness, b = 0.0;  // the bridge: ballast on the (unsettled) deck
  if (!seat.on_bridge) {
    const double f = expected_factor(abutment_distance(seat.x, 40.0));
    kf = f * t.ballast_stiffness * t.subgrade_stiffness /
         (t.ballast_stiffness + t.subgrade_stiffness);
    b = t.ballast_mass * g / (f * t.subgrade_stiffness);  // the block's rest on the subgrade
  }
  return {t.pad_stiffness * kf / (t.pad_stiffness + kf), b + W / kf};
}

// Finite differences on nodes x_0 + j h, h = a/m (every m-th node a sleeper), rail clamped at
// the first and last sleeper as solve_rail_on_seats clamps it (w' = 0: ghost w_{−1} = w_1; w at
// the sag of uniform track there, c + q a / k_s, so the clamp neither lifts nor presses the
// rail): per interior node
//   EI (w_{j−2} − 4 w_{j−1} + 6 w_j − 4 w_{j+1} + w_{j+2}) / h⁴ + [sleeper] (k_s/h)(w_j − c) = q.
// Returns w at the sleepers. The 5-point stencil is exact on quartics; a point spring at a
// node is spread over the node and its neighbours with weights 8/12, 2/12, 2/12 of a cubic's
// shear jump (zero first moment), so the error is O(h²).
std::vector<double> finite_difference_rail(const ttb::TrackParams& t,
                                           const std::vector<ti::SleeperSeat>& sleepers, int m,
                                           double q) {
  const double a = 0.6, h = a / m;
  const double EI = t.rail.youngs_modulus * t.rail.second_moment;
  const int n_nodes = static_cast<int>(sleepers.size() - 1) * m + 1;
  const int n = n_nodes - 2;  // unknowns: nodes 1 .. n_nodes − 2
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::VectorXd rhs = Eigen::VectorXd::Constant(n, q);
  const double s = EI / (h * h * h * h);
  const double stencil[5] = {1.0, -4.0, 6.0, -4.0, 1.0};
  auto sag = [&](const ti::SleeperSeat& seat) {
    const EffectiveSeat e = effective_seat(t, seat);
    return e.c + q * a / e.k;
  };
  const double w_first = sag(sleepers.front()), w_last = sag(sleepers.back());
  for (int j = 1; j <= n; ++j) {
    for (int o = -2; o <= 2; ++o) {
      int node = j + o;
      if (node == -1) node = 1;                 // ghost of the clamped left end
      if (node == n_nodes) node = n_nodes - 2;  // ghost of the clamped right end
      if (node == 0 || node == n_nodes - 1) {   // the clamped ends' known w
        rhs[j - 1] -= s * stencil[o + 2] * (node == 0 ? w_first : w_last);
        continue;
      }
      trip.emplace_back(j - 1, node - 1, s * stencil[o + 2]);
    }
    if (j % m == 0) {
      const EffectiveSeat e = effective_seat(t, sleepers[static_cast<std::size_t>(j / m)]);
      trip.emplace_back(j - 1, j - 1, e.k / h);
      rhs[j - 1] += e.k / h * e.c;
    }
  }
  Eigen::SparseMatrix<double> K(n, n);
  K.setFromTriplets(trip.begin(), trip.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu(K);
  const Eigen::VectorXd w = lu.solve(rhs);
  std::vector<double> out(sleepers.size(), 0.0);
  for (std::size_t k = 1; k + 1 < sleepers.size(); ++k)
    out[k] = w[static_cast<Eigen::Index>(k) * m - 1];
  return out;
}

}  // namespace

TEST(Transition, UniformLoadFarFieldsAndAnIndependentFiniteDifferenceSolve) {
  const ttb::TrackParams t;
  const ttb::BridgeParams b = static_bridge();
  const auto sleepers = static_sleepers();
  const double EI = t.rail.youngs_modulus * t.rail.second_moment;
  const double q = t.rail.mass_per_length * ttb::CoupledModel::kGravity;  // N/m
  const ti::SeatSupports seats = ti::settlement_seats(b, t, sleepers, {});
  const ti::SeatSolution fe = ti::solve_rail_on_seats(EI, seats, q, {}, false);
  // Far from the abutment (27 m into the embankment, 20 m onto the span; e^{−β d} < 1e-11 with
  // β ≈ 1.15 and 1.29 1/m) the track is periodic: every seat carries q a, so
  // w = c + q a / k_s. FE round-off: cond(K) ~ 1e8 times eps gives ~1e-8 relative; 1e-7.
  for (const double x_far : {-33.3, 20.1}) {
    const auto it = std::find_if(sleepers.begin(), sleepers.end(), [&](const ti::SleeperSeat& s) {
      return std::abs(s.x - x_far) < 0.01;
    });
    ASSERT_NE(it, sleepers.end());
    const EffectiveSeat e = effective_seat(t, *it);
    const double w = e.c + q * 0.6 / e.k;
    EXPECT_NEAR(fe.rail.deflection(it->x), w, 1e-7 * w) << "x = " << it->x;
  }
  // The graded zone lowers the deflection towards the abutment: at the seat next to it the
  // foundation is F times stiffer than far away, so the rail sits higher than on the far
  // embankment (a check that the zone is there at all).
  const double w_far = fe.rail.deflection(-33.3), w_edge = fe.rail.deflection(-0.3);
  EXPECT_LT(w_edge, w_far);

  // Independent FD solves at h = a/4, a/8, a/16: second-order convergence onto the FE nodal
  // values (exact for the Euler–Bernoulli beam at nodes: Hermite elements with consistent
  // loads). With error e(h) = C h² + O(h⁴) the successive maximum differences fall by 4 (ratio
  // asserted in [3, 5]), and the error of the finest solve is a third of its difference from
  // the middle one: asserted below that difference (a factor 3 of margin).
  std::vector<double> err;
  std::vector<std::vector<double>> fd;
  for (int m : {4, 8, 16}) {
    fd.push_back(finite_difference_rail(t, sleepers, m, q));
    double e = 0.0;
    for (std::size_t k = 1; k + 1 < sleepers.size(); ++k)
      e = std::max(e, std::abs(fd.back()[k] - fe.rail.deflection(sleepers[k].x)));
    err.push_back(e);
  }
  double diff = 0.0;
  for (std::size_t k = 1; k + 1 < sleepers.size(); ++k)
    diff = std::max(diff, std::abs(fd[2][k] - fd[1][k]));
  std::printf(
      "graded abutment, uniform load: w far embankment %.4f mm, at the abutment %.4f mm; FD "
      "max error %.3e / %.3e / %.3e m (h = a/4, a/8, a/16), ratios %.2f %.2f\n",
      1e3 * w_far, 1e3 * w_edge, err[0], err[1], err[2], err[0] / err[1], err[1] / err[2]);
  EXPECT_GT(err[0] / err[1], 3.0);
  EXPECT_LT(err[0] / err[1], 5.0);
  EXPECT_GT(err[1] / err[2], 3.0);
  EXPECT_LT(err[1] / err[2], 5.0);
  EXPECT_LT(err[2], diff);
}

TEST(Transition, BadKeysAreRefusedNamingTheKey) {
  auto message = [](const ttb::BridgeParams& b) -> std::string {
    try {
      ttb::validate_transition(b);
    } catch (const ttb::InputError& e) {
      return e.what();
    }
    return "";
  };
  ttb::BridgeParams b;  // approach 60 m
  b.transition_length = -1.0;
  EXPECT_NE(message(b).find("bridge.transition_length_m = -1 m: must be >= 0"), std::string::npos)
      << message(b);
  b.transition_length = 60.0;
  EXPECT_NE(message(b).find("bridge.transition_length_m = 60 m: must be >= 0 and < "
                            "bridge.approach_length_m = 60 m"),
            std::string::npos)
      << message(b);
  b.transition_length = std::nan("");
  EXPECT_NE(message(b).find("bridge.transition_length_m"), std::string::npos);
  b.transition_length = 10.0;
  EXPECT_EQ(message(b), "");
  for (double F : {0.0, -2.0, std::numeric_limits<double>::infinity()}) {
    b.transition_stiffness_factor = F;
    EXPECT_NE(message(b).find("bridge.transition_stiffness_factor"), std::string::npos) << F;
    EXPECT_NE(message(b).find("must be a finite number > 0"), std::string::npos) << F;
  }
  // The model and the settlement solve refuse them as well (the library's own checks).
  ttb::ModelParams p = graded_model(1);
  p.bridge.transition_stiffness_factor = 0.0;
  EXPECT_THROW(ttb::CoupledModel(p, 250.0 / 3.6), ttb::InputError);
  p.bridge.transition_stiffness_factor = kFactor;
  p.bridge.transition_length = 25.0;  // > the 20 m approach
  EXPECT_THROW(ttb::CoupledModel(p, 250.0 / 3.6), ttb::InputError);
  EXPECT_THROW(ti::solve_settlement(p.bridge, p.track, {}), ttb::InputError);
}

TEST(Transition, StudyKeysAreParsedAndCheckedAgainstTheApproach) {
  // The study file: both keys read into BridgeParams; a zone longer than the approach, a
  // negative length and a factor <= 0 are refused naming the key (exit 2 at the CLI).
  const ttb::Study s =
      ttb::parse_study(ttb_test::abutment_study_toml(
                           "unilateral", "[0, 10]", 0.0, 0.0,
                           "transition_length_m = 6.0\ntransition_stiffness_factor = 2.5\n"),
                       "graded.toml");
  EXPECT_EQ(s.model.bridge.transition_length, 6.0);
  EXPECT_EQ(s.model.bridge.transition_stiffness_factor, 2.5);
  auto refused = [](const std::string& lines) -> std::string {
    try {
      ttb::parse_study(ttb_test::abutment_study_toml("unilateral", "[0, 10]", 0.0, 0.0, lines),
                       "bad.toml");
    } catch (const ttb::InputError& e) {
      return e.what();
    }
    return "";
  };
  const std::string too_long = refused("transition_length_m = 25.0\n");
  EXPECT_NE(too_long.find("bridge.transition_length_m = 25 m: must be < bridge.approach_length_m "
                          "= 20 m"),
            std::string::npos)
      << too_long;
  const std::string negative = refused("transition_length_m = -3.0\n");
  EXPECT_NE(negative.find("bridge.transition_length_m"), std::string::npos) << negative;
  EXPECT_NE(negative.find(">= 0"), std::string::npos) << negative;
  const std::string zero = refused("transition_length_m = 6.0\ntransition_stiffness_factor = 0\n");
  EXPECT_NE(zero.find("bridge.transition_stiffness_factor"), std::string::npos) << zero;
  EXPECT_NE(zero.find("> 0"), std::string::npos) << zero;
}

TEST(Transition, StabilityBoundSeesTheStiffestSeat) {
  // The Gershgorin bound of CoupledModel sums |K_ij| / sqrt(m_i m_j) over each row of the
  // assembled track stiffness, which holds every seat's own ballast: a sleeper's row alone
  // gives ω_max² ≥ (k_pad + f k_b) / m_s (its diagonal; both-rails scaling cancels). With
  // F = 1000 the stiffest seat (d = a/2 from the abutment: f = F − (F − 1) a / (2ℓ)) lifts the
  // bound above the ungraded model's, and the automatic time step falls with it.
  ttb::ModelParams p = graded_model(1);
  p.bridge.transition_stiffness_factor = 1000.0;
  const ttb::CoupledModel stiff(p, 250.0 / 3.6);
  p.bridge.transition_length = 0.0;
  const ttb::CoupledModel plain(p, 250.0 / 3.6);
  double f_max = 0.0;
  for (const ttb::RailSeat& seat : stiff.tables().track.seats)
    f_max = std::max(f_max, seat.ballast_element.k_n_m / stiff.tables().track.ballast.k_n_m);
  const ttb::TrackParams t;
  const double a_half = 0.5 * (20.0 / 33.0);  // half the laid bay of a 20 m span, m
  EXPECT_NEAR(f_max, 1000.0 - 999.0 * a_half / kLength, 1e-9 * f_max);
  const double sleeper_row = (t.pad_stiffness + f_max * t.ballast_stiffness) / t.half_sleeper_mass;
  std::printf("omega_max: ungraded %.5e rad/s, F = 1000: %.5e rad/s (sleeper row %.5e)\n",
              plain.omega_max(), stiff.omega_max(), std::sqrt(sleeper_row));
  EXPECT_GE(stiff.omega_max() * stiff.omega_max(), sleeper_row);
  EXPECT_GT(stiff.omega_max(), plain.omega_max());
  EXPECT_LT(stiff.time_step(), plain.time_step());
}
