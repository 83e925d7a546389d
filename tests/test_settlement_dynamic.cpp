// Dynamic unilateral ballast (kernels/seat_contact.hpp, docs/settlement.md "Dynamic unilateral
// contact"): the force law itself (bonded = the linear expression exactly; open seats carry
// nothing, not even damping; the total never pulls), lanes equal to the scalar law bit for
// bit, Newton's third law of the element in the assembled force model (what the ballast takes
// from a sleeper it gives to the block or the deck modes), and a passage over a settled
// abutment: hanging sleepers in the static state, impacts counted, a peak seat force above the
// static one, the SIMD batch equal to the scalar path, and the linear model unchanged; the
// passage's start: the train at rest on the settled track in equilibrium under the unilateral
// law (kernels/seat_statics.hpp), open seats those of the static solve.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "ensemble/case_setup.hpp"
#include "kernels/coupled_forces.hpp"
#include "kernels/passage.hpp"
#include "kernels/seat_contact.hpp"
#include "kernels/seat_statics.hpp"
#include "kernels/track_elements.hpp"
#include "models/tiny_study.hpp"
#include "study/metric_columns.hpp"
#include "study/study.hpp"

namespace {

using ttb::Batch;
using ttb::detail::ballast_force;
using ttb::detail::SeatForces;

constexpr double kK = 1.3775e8;  // N/m, the default ballast per rail seat
constexpr double kC = 5.88e4;    // N s/m

TEST(BallastForce, BondedIsTheLinearExpressionAndReportsTheTotal) {
  const double preload[1] = {1600.0};
  double total[1] = {0.0};
  SeatForces<double> bonded{preload, nullptr, total};
  for (double d : {-1e-3, -1e-5, 0.0, 2e-4})
    for (double dv : {-0.05, 0.0, 0.1}) {
      const double f = ballast_force<double>(d, dv, kK, kC, bonded, 0);
      EXPECT_EQ(f, d * kK + dv * kC);  // the element of the linear track, bit for bit
      EXPECT_EQ(total[0], f + 1600.0);
    }
  // No seat arrays at all: the same expression (the passage without a FoundationPreload).
  EXPECT_EQ(ballast_force<double>(-3e-4, 0.02, kK, kC, SeatForces<double>{}, 0),
            -3e-4 * kK + 0.02 * kC);
}

TEST(BallastForce, UnilateralLaw) {
  // Seat 0 in contact with preload F0 = 1600 N; seat 1 hanging with gap g = 0.5 mm (F0 = 0).
  const double g = 0.5e-3;
  const double preload[2] = {1600.0, 0.0};
  const double offset[2] = {1600.0, -kK * g};
  double total[2] = {0.0, 0.0};
  SeatForces<double> seats{preload, offset, total};
  // In contact, well compressed: f = k d + c ḋ (to the rounding of F0 + f − F0).
  const double f0 = ballast_force<double>(2e-4, 0.01, kK, kC, seats, 0);
  EXPECT_NEAR(f0, 2e-4 * kK + 0.01 * kC, 1600.0 * 4e-16);
  EXPECT_NEAR(total[0], 1600.0 + 2e-4 * kK + 0.01 * kC, 1e-9);
  // Lifted beyond the preload (k d < −F0): the sleeper leaves the ballast, F = 0, f = −F0.
  EXPECT_EQ(ballast_force<double>(-2.0 * 1600.0 / kK, 0.0, kK, kC, seats, 0), -1600.0);
  EXPECT_EQ(total[0], 0.0);
  // Compressed but pulling away fast: the damper cannot make the total negative.
  EXPECT_EQ(ballast_force<double>(1e-6, -10.0, kK, kC, seats, 0), -1600.0);
  EXPECT_EQ(total[0], 0.0);
  // Hanging seat: nothing before the gap closes, whatever the closing speed (no damper force
  // across an open gap).
  for (double d : {-1e-3, 0.0, 0.25e-3, g})
    for (double dv : {0.0, 0.5, 5.0}) {
      EXPECT_EQ(ballast_force<double>(d, dv, kK, kC, seats, 1), 0.0) << d << " " << dv;
      EXPECT_EQ(total[1], 0.0);
    }
  // Past the gap: spring from the gap on, damper while compressed.
  const double d = g + 0.1e-3, dv = 0.3;
  const double f1 = ballast_force<double>(d, dv, kK, kC, seats, 1);
  // k d + (−k g) rounds once (|k d| ≤ 8.3e4 N, ulp 1.5e-11 N): bound 1e-10 N.
  EXPECT_NEAR(f1, kK * (d - g) + kC * dv, 1e-10);
  EXPECT_EQ(total[1], f1);
  EXPECT_GT(f1, 0.0);
}

TEST(BallastForce, LanesEqualTheScalarLawBitForBit) {
  constexpr std::size_t L = ttb::kLanes<Batch>;
  const double preload[2] = {1600.0, 0.0};
  const double offset[2] = {1600.0, -kK * 0.4e-3};
  // Per lane a different state, mixing open, closing and compressed seats.
  alignas(64) double d[L], dv[L];
  for (std::size_t l = 0; l < L; ++l) {
    d[l] = -0.6e-3 + 0.37e-3 * static_cast<double>(l);
    dv[l] = (l % 2 == 0 ? 1.0 : -1.0) * 0.07 * static_cast<double>(l + 1);
  }
  for (std::size_t s = 0; s < 2; ++s) {
    Batch total_b[2];
    double total_d[2];
    const Batch fb = ballast_force<Batch>(Batch::load_unaligned(d), Batch::load_unaligned(dv), kK,
                                          kC, SeatForces<Batch>{preload, offset, total_b}, s);
    for (std::size_t l = 0; l < L; ++l) {
      const double fd = ballast_force<double>(d[l], dv[l], kK, kC,
                                              SeatForces<double>{preload, offset, total_d}, s);
      EXPECT_EQ(ttb::ops::lane(fb, l), fd) << "seat " << s << " lane " << l;
      EXPECT_EQ(ttb::ops::lane(total_b[s], l), total_d[s]) << "seat " << s << " lane " << l;
    }
  }
}

// The abutment case of the tiny study (tests/models/tiny_study.hpp).
ttb::Study abutment_study(const std::string& model, const std::string& values_mm = "[0, 10]",
                          double slab_m = 0.0, double lead_in_m = 0.0,
                          const std::string& bridge_lines = "") {
  return ttb::parse_study(
      ttb_test::abutment_study_toml(model, values_mm, slab_m, lead_in_m, bridge_lines),
      "abutment.toml");
}

// The graded transition zone of the dynamic tests (docs/model.md "Transition zone"): 6 m,
// foundation 2.5 times stiffer at the abutment.
const std::string kGraded = "transition_length_m = 6.0\ntransition_stiffness_factor = 2.5\n";

// Passage of realisations first..first+lanes_used-1 of (speed 0, settlement case s), in `ws`
// when given (its state after the run is then the caller's to read).
template <class V>
std::vector<ttb::PassageMetrics> run_case(const ttb::CaseSetup& setup, std::size_t s,
                                          bool with_seats, std::size_t lanes_used,
                                          std::uint64_t first = 0,
                                          ttb::PassageWorkspace<V>* ws = nullptr) {
  constexpr std::size_t L = ttb::kLanes<V>;
  std::vector<std::uint64_t> ids(lanes_used);
  for (std::size_t l = 0; l < lanes_used; ++l) ids[l] = first + l;
  std::vector<double> eta(setup.eta_size(L));
  ttb::EtaScratch scratch;
  setup.fill_eta(s, ids, L, eta, scratch);
  std::optional<ttb::PassageWorkspace<V>> own;
  if (ws == nullptr) ws = &own.emplace(setup.model(0));
  std::vector<ttb::PassageMetrics> out(L);
  ttb::simulate_passage<V>(setup.model(0), eta, setup.eta_x0(), setup.eta_dx(), *ws, out, nullptr,
                           with_seats ? &setup.foundation(s) : nullptr);
  out.resize(lanes_used);
  return out;
}

TEST(SettlementDynamic, ForceBalanceOfTheUnilateralElement) {
  // Any state: the unilateral element changes the ballast force of a seat from the bonded
  // f_lin to f_uni; the sleeper must lose exactly what the ballast block (embankment) or the
  // deck modes (bridge, through kRailsPerTrack φ_j) gain, and nothing else may change. Compared
  // between the two laws on the same state, Δa·m of every DOF is exactly that.
  const ttb::Study study = abutment_study("unilateral");
  const ttb::CaseSetup setup(study);
  const ttb::ModelTables& T = setup.model(0).tables();
  const ttb::FoundationPreload& seats = setup.foundation(1);
  ASSERT_TRUE(seats.unilateral());
  const std::size_t n = T.layout.n_dof;
  std::vector<double> x(T.initial_x), v(n, 0.0);
  // A deterministic perturbation of the track that opens some seats and closes others.
  for (std::size_t i = T.layout.sleepers.begin; i < T.layout.sleepers.end(); ++i) {
    const double s = static_cast<double>(i - T.layout.sleepers.begin);
    x[i] += 2e-4 * std::sin(0.7 * s) - 1e-4;
    v[i] = 0.05 * std::cos(1.3 * s);
  }
  std::vector<double> eta(setup.eta_size(1), 0.0);
  std::vector<double> a_lin(n), a_uni(n), P(T.n_wheels), total(T.layout.sleepers.count);
  const double x0 = setup.eta_x0(), dx = setup.eta_dx();
  ttb::detail::compute_accelerations<double>(T, eta.data(), x0, dx, 0.0, x.data(), v.data(),
                                             a_lin.data(), P.data());
  const SeatForces<double> law{seats.preload_n.data(), seats.offset_n.data(), total.data()};
  ttb::detail::compute_accelerations<double>(T, eta.data(), x0, dx, 0.0, x.data(), v.data(),
                                             a_uni.data(), P.data(), law);
  const ttb::TrackElements& E = T.track;
  const std::size_t sb = T.layout.sleepers.begin, bb = T.layout.ballast.begin;
  std::vector<double> expected(n, 0.0);  // Δ(m a) per DOF from f_uni − f_lin
  std::size_t open = 0, on_bridge = 0;
  double scale = 0.0;  // largest |m a| of a touched DOF, N: the rounding scale of the sums
  for (std::size_t s = 0; s < T.layout.sleepers.count; ++s) {
    const std::size_t q = sb + s;
    double zb = 0.0, vb = 0.0;
    const ttb::SpanTables* span = nullptr;
    if (E.seats[s].ballast >= 0) {
      const std::size_t g = bb + static_cast<std::size_t>(E.seats[s].ballast);
      zb = x[g];
      vb = v[g];
    } else {
      for (const auto& sp : T.spans)
        if (s >= sp.sleeper_begin && s < sp.sleeper_end) span = &sp;
      ASSERT_NE(span, nullptr);
      for (int j = 0; j < span->n_modes; ++j) {
        const double phi = span->phi[(s - span->sleeper_begin) * span->n_modes + j];
        zb += x[span->mode_begin + j] * phi;
        vb += v[span->mode_begin + j] * phi;
      }
    }
    const double d = x[q] - zb, dv = v[q] - vb;
    const double f_lin =
        d * E.seats[s].ballast_element.k_n_m + dv * E.seats[s].ballast_element.c_n_s_m;
    const double F = total[s];
    EXPECT_GE(F, 0.0) << "seat " << s;  // never pulls
    const double f_uni = F - seats.preload_n[s];
    if (F == 0.0) ++open;
    const double df = f_uni - f_lin;
    expected[q] -= df;
    if (span == nullptr) {
      expected[bb + static_cast<std::size_t>(E.seats[s].ballast)] += df;
    } else {
      ++on_bridge;
      for (int j = 0; j < span->n_modes; ++j)
        expected[span->mode_begin + j] +=
            df * ttb::kRailsPerTrack * span->phi[(s - span->sleeper_begin) * span->n_modes + j];
    }
    scale = std::max({scale, std::abs(f_lin), std::abs(F) + seats.preload_n[s]});
  }
  EXPECT_GT(open, 0u) << "the perturbation should open some seats";
  EXPECT_GT(on_bridge, 0u);
  // Each Δ(m a) is a difference of sums of O(10) terms of size ≤ scale: 32 ε scale bounds the
  // rounding (modal DOFs: mass 1, the sum runs over a span's sleepers, ≤ 64 terms: 128 ε).
  const double eps = std::numeric_limits<double>::epsilon();
  for (std::size_t i = 0; i < n; ++i) {
    const bool modal = i >= T.layout.modal.begin && i < T.layout.modal.end();
    const double m = modal ? 1.0 : 1.0 / T.inv_mass[i];
    const double got = (a_uni[i] - a_lin[i]) * m;
    const double tol = (modal ? 128.0 : 32.0) * eps * scale;
    EXPECT_NEAR(got, expected[i], tol) << "DOF " << i << " " << ttb::dof_name(T.layout, i);
  }
  std::printf("force balance: %zu of %zu seats open, %zu on the bridge\n", open,
              T.layout.sleepers.count, on_bridge);
}

TEST(SettlementDynamic, AbutmentStepHangsSleepersThatTheTrainStrikes) {
  const ttb::CaseSetup setup(abutment_study("unilateral"));
  // Static state: no settlement, every seat in contact with its dead-weight preload; 10 mm at
  // the abutment: hanging sleepers (offset F0 − k g < 0 exactly where the gap is open).
  const ttb::FoundationPreload& flat = setup.foundation(0);
  const ttb::FoundationPreload& step = setup.foundation(1);
  ASSERT_TRUE(flat.unilateral());
  ASSERT_TRUE(step.unilateral());
  std::size_t hanging = 0;
  double static_peak = 0.0;
  for (std::size_t s = 0; s < flat.preload_n.size(); ++s) {
    EXPECT_GT(flat.offset_n[s], 0.0) << "seat " << s;
    if (step.offset_n[s] < 0.0) {  // hanging: no static seat force
      ++hanging;
      EXPECT_EQ(step.preload_n[s], 0.0) << "seat " << s;
    }
    static_peak = std::max(static_peak, step.preload_n[s]);
  }
  EXPECT_GT(hanging, 0u);

  const auto flat_run = run_case<double>(setup, 0, true, 1);
  const auto step_run = run_case<double>(setup, 1, true, 1);
  const ttb::PassageMetrics& f = flat_run[0];
  const ttb::PassageMetrics& m = step_run[0];
  std::printf(
      "10 mm abutment step: %zu hanging sleepers, static peak seat force %.1f N; passage: %d "
      "hanging-sleeper impacts, their peak force %.1f N, peak seat force %.1f N (no settlement: "
      "%d, %.1f N, %.1f N)\n",
      hanging, static_peak, m.hanging_sleeper_impacts, m.hanging_seat_force_N, m.peak_seat_force_N,
      f.hanging_sleeper_impacts, f.hanging_seat_force_N, f.peak_seat_force_N);
  EXPECT_EQ(m.status, ttb::LaneStatus::kOk);
  // No settlement: nothing hangs, so nothing is counted there (whatever lifts and re-lands).
  EXPECT_EQ(f.hanging_sleeper_impacts, 0);
  EXPECT_EQ(f.hanging_seat_force_N, 0.0);
  // The wheels close some of the static gaps: impacts, and a force at a once-hanging seat.
  EXPECT_GT(m.hanging_sleeper_impacts, 0);
  EXPECT_GT(m.hanging_seat_force_N, 0.0);
  // Every seat carries dead weight and wheel load in both runs; the step concentrates it on
  // fewer seats (the edge sleeper carries the rail over the step statically).
  EXPECT_GT(f.peak_seat_force_N, 0.0);
  EXPECT_GT(m.peak_seat_force_N, f.peak_seat_force_N);
  EXPECT_GE(m.peak_seat_force_N, m.hanging_seat_force_N);
}

TEST(SettlementDynamic, ApproachSlabSoftensTheAbutmentImpact) {
  // The same 10 mm abutment settlement on a 6 m approach slab: the static gaps shrink from
  // millimetres to a fraction of one (test_settlement_slab), so the wheels strike the
  // once-hanging seats with less force, and the largest seat force falls towards that of the
  // track without settlement.
  const ttb::CaseSetup step(abutment_study("unilateral"));
  const ttb::CaseSetup slab(abutment_study("unilateral", "[0, 10]", 6.0));
  const auto m_step = run_case<double>(step, 1, true, 1);
  const auto m_slab = run_case<double>(slab, 1, true, 1);
  const auto m_flat = run_case<double>(slab, 0, true, 1);
  std::printf(
      "10 mm abutment, step vs 6 m slab: hanging impacts %d / %d, their peak %.1f / %.1f "
      "N, peak seat force %.1f / %.1f N (no settlement %.1f N)\n",
      m_step[0].hanging_sleeper_impacts, m_slab[0].hanging_sleeper_impacts,
      m_step[0].hanging_seat_force_N, m_slab[0].hanging_seat_force_N, m_step[0].peak_seat_force_N,
      m_slab[0].peak_seat_force_N, m_flat[0].peak_seat_force_N);
  EXPECT_LT(m_slab[0].hanging_seat_force_N, m_step[0].hanging_seat_force_N);
  EXPECT_LT(m_slab[0].peak_seat_force_N, m_step[0].peak_seat_force_N);
}

TEST(SettlementDynamic, BatchEqualsScalarWithUnilateralBallast) {
  // Lane equivalence with the compression-only ballast (per lane a different irregularity,
  // so seats open and close at different steps in different lanes). -ffp-contract=off
  // (CMakeLists.txt) makes both instantiations the same IEEE operations: bitwise equal.
  const ttb::CaseSetup setup(abutment_study("unilateral"));
  constexpr std::size_t L = ttb::kLanes<Batch>;
  const auto batch = run_case<Batch>(setup, 1, true, L);
  const auto cols = ttb::metric_table(setup.model(0));
  for (std::size_t l = 0; l < L; ++l) {
    const auto one = run_case<double>(setup, 1, true, 1, l);
    for (const auto& c : cols) {
      const double a = c.value(batch[l]), b = c.value(one[0]);
      if (std::isnan(a) && std::isnan(b)) continue;
      EXPECT_EQ(a, b) << c.name << " lane " << l;
    }
  }
}

TEST(SettlementDynamic, LinearModelKeepsTheBondedTrackBitForBit) {
  // settlement.model = "linear": bonded ballast; the seat forces only add a reported column.
  // Every other metric equals the passage without any seat data, bit for bit.
  const ttb::CaseSetup setup(abutment_study("linear"));
  ASSERT_FALSE(setup.foundation(1).unilateral());
  const auto with = run_case<double>(setup, 1, true, 1);
  const auto without = run_case<double>(setup, 1, false, 1);
  const auto cols = ttb::metric_table(setup.model(0));
  for (const auto& c : cols) {
    if (c.name == "peak_seat_force_n") continue;  // the one column seat data adds
    EXPECT_EQ(c.value(with[0]), c.value(without[0])) << c.name;
  }
  EXPECT_EQ(with[0].hanging_sleeper_impacts, 0);
  EXPECT_EQ(with[0].hanging_seat_force_N, 0.0);
  EXPECT_GT(with[0].peak_seat_force_N, 0.0);
  EXPECT_EQ(without[0].peak_seat_force_N, 0.0);
}

// The step loop's force model at rest at t = 0 on smooth track, in state x: accelerations a,
// wheel loads P (N) and the total seat forces F (N) under the seats' law.
struct RestForces {
  std::vector<double> a, P, F;
};
RestForces rest_forces(const ttb::ModelTables& T, const ttb::FoundationPreload& seats,
                       const std::vector<double>& x) {
  RestForces r{std::vector<double>(T.layout.n_dof), std::vector<double>(T.n_wheels),
               std::vector<double>(T.layout.sleepers.count)};
  const std::vector<double> v(T.layout.n_dof, 0.0);
  const std::vector<double> eta(4, 0.0);  // smooth track; ramp(0) = 0 anyway
  const SeatForces<double> law{seats.preload_n.data(), seats.offset_n.data(), r.F.data()};
  ttb::detail::compute_accelerations<double>(T, eta.data(), T.eta_x_min - 1.0,
                                             (T.eta_x_max - T.eta_x_min) + 2.0, 0.0, x.data(),
                                             v.data(), r.a.data(), r.P.data(), law);
  return r;
}

// Round-off bound of the residual force m a of every DOF at rest in state x (N; symmetric form:
// both rails, the deck's own modal units), for a state that is an equilibrium to round-off.
// The force model sums, per DOF, products of the state with the element stiffnesses (rail
// bending, pads, ballast, subgrade, shear, deck couplings: the entries of the bonded symmetric
// stiffness, each element's |k e eᵀ| separately), the seat law's constants F0 and F0 − k g, the
// wheel loads through the stencil and, on the vehicle, gravity and the car stiffness. With S_i
// the sum of the absolute values of those terms, one evaluation errs by at most γ_n S_i (Higham,
// Accuracy and Stability of Numerical Algorithms, 2nd ed., §3.1, γ_n = nε/(1 − nε)), n the
// longest chain of operations into one DOF: a modal DOF sums its span's sleepers (each a sum
// over the span's modes), hence n ≤ sleepers + modes + 8. The Hertz load P = k d^{3/2} comes
// from d = z_w − z_rail, whose absolute error ε (|z_w| + Σ|N_j u_j|) becomes a relative error
// of 1.5 (|z_w| + Σ|N_j u_j|)/d in P: that factor multiplies the wheel terms. A state refined by
// Newton steps on this residual has a true residual of at most γ_n S + ε S (the last
// evaluation, and the rounding of x + δ); measuring it adds γ_n S: bound (2n + 1) ε S_i
// (γ_n ≈ nε here, nε < 1e-13).
std::vector<double> rest_residual_bound(const ttb::ModelTables& T,
                                        const ttb::FoundationPreload& seats,
                                        const std::vector<double>& x,
                                        const std::vector<double>& P) {
  const ttb::StateLayout& L = T.layout;
  const std::size_t tb = L.track_begin();
  std::vector<double> S(L.n_dof, 0.0);
  for (const ttb::MatrixEntry& e : ttb::assemble_track_stiffness(T))
    S[tb + e.row] += std::abs(e.value * x[tb + e.col]);
  const double r2 = ttb::kRailsPerTrack;
  for (std::size_t s = 0; s < L.sleepers.count; ++s) {
    const double w = r2 * (std::abs(seats.preload_n[s]) + std::abs(seats.offset_n[s]));
    S[L.sleepers.begin + s] += w;
    const int b = T.track.seats[s].ballast;
    if (b >= 0) {
      S[L.ballast.begin + static_cast<std::size_t>(b)] += w;
      continue;
    }
    for (const ttb::SpanTables& sp : T.spans)
      if (s >= sp.sleeper_begin && s < sp.sleeper_end)
        for (int j = 0; j < sp.n_modes; ++j)
          S[sp.mode_begin + static_cast<std::size_t>(j)] +=
              w * std::abs(sp.phi[(s - sp.sleeper_begin) * static_cast<std::size_t>(sp.n_modes) +
                                  static_cast<std::size_t>(j)]);
  }
  for (std::size_t k = 0; k < T.n_wheels; ++k) {
    const ttb::RailStencil st = ttb::rail_stencil(T, T.wheel_x0[k]);
    const std::size_t n0 = L.rail.begin + st.i0, wd = T.wheel_dof[k];
    double z = std::abs(x[wd]), zr = 0.0;
    for (std::size_t j = 0; j < ttb::kRailStencilPoints; ++j) {
      z += std::abs(st.w[j] * x[n0 + j]);
      zr += st.w[j] * x[n0 + j];
    }
    const double d = x[wd] - zr;  // compression (+ the element's local deflection), m
    const double hertz = 1.0 + 1.5 * z / d;
    for (std::size_t j = 0; j < ttb::kRailStencilPoints; ++j)
      S[n0 + j] += r2 * P[k] * std::abs(st.w[j]) * hertz;
    S[wd] += r2 * P[k] * hertz;
  }
  for (std::size_t c = 0; c < T.n_cars; ++c)
    for (std::size_t i = 0; i < ttb::kDofsPerCar; ++i) {
      const std::size_t di = L.car_dof(c, i);
      S[di] += std::abs(T.gravity_force[di]);
      for (std::size_t j = 0; j < ttb::kDofsPerCar; ++j)
        S[di] += std::abs(T.cars[c].stiffness[ttb::kDofsPerCar * i + j] * x[L.car_dof(c, j)]);
    }
  std::size_t n = 8;
  for (const ttb::SpanTables& sp : T.spans)
    n = std::max(n, sp.sleeper_end - sp.sleeper_begin + static_cast<std::size_t>(sp.n_modes) + 8);
  const double eps = std::numeric_limits<double>::epsilon();
  for (double& b : S) b *= static_cast<double>(2 * n + 1) * eps;
  return S;
}

// Residual force m a per DOF, N (symmetric form, as rest_residual_bound).
std::vector<double> rest_residual(const ttb::ModelTables& T, const std::vector<double>& a) {
  std::vector<double> r(a.size());
  const std::size_t tb = T.layout.track_begin();
  for (std::size_t i = 0; i < a.size(); ++i) {
    const bool modal = i >= T.layout.modal.begin;
    const double m = modal ? 1.0 : (i >= tb ? ttb::kRailsPerTrack : 1.0) / T.inv_mass[i];
    r[i] = m * a[i];
  }
  return r;
}

// The seated start of settlement case 1 of `setup` (see the tests below): the residual of the
// step loop's force model at rest within its round-off bound at every DOF, the open seats those
// of the static solve, the train closing seats that hang under dead weight alone, the bonded
// start far out of balance, and the passage's t = 0 accelerations these, bit for bit.
void expect_seated_start(const ttb::CaseSetup& setup) {
  const ttb::ModelTables& T = setup.model(0).tables();
  const ttb::FoundationPreload& seats = setup.foundation(1);
  ASSERT_TRUE(seats.unilateral());
  ASSERT_EQ(seats.initial_x.size(), T.layout.n_dof);
  const ttb::SeatedStatics st = ttb::solve_seated_statics(setup.model(0), seats);
  EXPECT_EQ(st.x, seats.initial_x);  // what the case set-up stored
  const RestForces r = rest_forces(T, seats, seats.initial_x);
  const std::vector<double> bound = rest_residual_bound(T, seats, seats.initial_x, r.P);
  const std::vector<double> res = rest_residual(T, r.a);
  double worst = 0.0;
  for (std::size_t i = 0; i < T.layout.n_dof; ++i) {
    EXPECT_LE(std::abs(res[i]), bound[i]) << "DOF " << i << " " << ttb::dof_name(T.layout, i);
    worst = std::max(worst, std::abs(res[i]) / bound[i]);
  }
  // The open seats at t = 0 are the static solve's (certificate: F > 0 exactly where closed),
  // and the train has closed some seats that hang under dead weight alone.
  std::size_t closed_by_train = 0, open_at_start = 0;
  for (std::size_t s = 0; s < T.layout.sleepers.count; ++s) {
    EXPECT_EQ(r.F[s] > 0.0 ? 0 : 1, st.open[s]) << "seat " << s;
    EXPECT_GE(r.F[s], 0.0) << "seat " << s;
    open_at_start += st.open[s];
    if (seats.offset_n[s] < 0.0 && r.F[s] > 0.0) ++closed_by_train;
  }
  EXPECT_GT(closed_by_train, 0u);
  EXPECT_GT(open_at_start, 0u);
  // The bonded start under the same law is far out of balance (the test sees the difference).
  const RestForces r_bonded = rest_forces(T, seats, T.initial_x);
  const std::vector<double> res_bonded = rest_residual(T, r_bonded.a);
  double worst_bonded = 0.0, worst_bonded_n = 0.0;
  for (std::size_t i = 0; i < T.layout.n_dof; ++i) {
    worst_bonded = std::max(worst_bonded, std::abs(res_bonded[i]) / bound[i]);
    worst_bonded_n = std::max(worst_bonded_n, std::abs(res_bonded[i]));
  }
  std::printf(
      "seated start: %d active-set solves, %d refinements, residual %.3e N (%.3f of its "
      "round-off bound); %zu seats open, %zu closed by the train; bonded start under the same "
      "law: residual %.3e N (%.3g x the bound)\n",
      st.active_set_iterations, st.refinement_steps, st.residual_n, worst, open_at_start,
      closed_by_train, worst_bonded_n, worst_bonded);
  EXPECT_GT(worst_bonded, 1e3);
  // The passage starts there: its t = 0 accelerations are these, bit for bit.
  ttb::PassageWorkspace<double> ws(setup.model(0));
  const auto out = run_case<double>(setup, 1, true, 1, 0, &ws);
  EXPECT_EQ(out[0].status, ttb::LaneStatus::kOk);
  EXPECT_EQ(ws.a_initial, r.a);
}

TEST(SettlementDynamic, PassageStartsFromTheUnilateralEquilibriumWithTheTrainOnIt) {
  // 10 mm at the first abutment and a 3 m lead-in: the leading wheelset stands at x = −3 m, on
  // the sleepers that hang over the step's embankment side (gaps of about a tenth of a
  // millimetre), so its load closes gaps the dead weight left open. The bonded start pushes
  // through those gaps; the start must instead obey the step loop's unilateral law at rest.
  expect_seated_start(ttb::CaseSetup(abutment_study("unilateral", "[0, 10]", 0.0, 3.0)));
}

TEST(SettlementDynamic, SeatedStartOnAGradedTransition) {
  // The same start on the graded transition zone: the element table's per-seat ballast and
  // subgrade (k and c up to 2.5 x nominal under the wheelset) enter the static solve, the
  // settlement statics (gaps, block sag) and the seat law's offsets F0 − k_s g_s; the start
  // must obey the step loop's law with those per-seat values.
  expect_seated_start(ttb::CaseSetup(abutment_study("unilateral", "[0, 10]", 0.0, 3.0, kGraded)));
}

TEST(SettlementDynamic, BatchEqualsScalarOnAGradedTransition) {
  // Lane equivalence with the graded zone (per-seat coefficients are set-up data, the same in
  // every lane) and the compression-only ballast: bitwise, as without the zone.
  const ttb::CaseSetup setup(abutment_study("unilateral", "[0, 10]", 0.0, 0.0, kGraded));
  constexpr std::size_t L = ttb::kLanes<Batch>;
  const auto batch = run_case<Batch>(setup, 1, true, L);
  const auto cols = ttb::metric_table(setup.model(0));
  for (std::size_t l = 0; l < L; ++l) {
    const auto one = run_case<double>(setup, 1, true, 1, l);
    for (const auto& c : cols) {
      const double a = c.value(batch[l]), b = c.value(one[0]);
      if (std::isnan(a) && std::isnan(b)) continue;
      EXPECT_EQ(a, b) << c.name << " lane " << l;
    }
  }
}

TEST(SettlementDynamic, UnitFactorIsTheUngradedTrackBitForBit) {
  // F = 1 over 6 m: f = 1 + 0 · d/ℓ = 1 exactly, so every element, every seat array of the
  // settlement statics and every metric equal the track without a zone, bit for bit (the
  // per-seat reads change no arithmetic).
  const ttb::CaseSetup plain(abutment_study("unilateral"));
  const ttb::CaseSetup unit(
      abutment_study("unilateral", "[0, 10]", 0.0, 0.0,
                     "transition_length_m = 6.0\ntransition_stiffness_factor = 1.0\n"));
  for (std::size_t j = 0; j < 2; ++j) {
    EXPECT_EQ(unit.foundation(j).preload_n, plain.foundation(j).preload_n);
    EXPECT_EQ(unit.foundation(j).offset_n, plain.foundation(j).offset_n);
    EXPECT_EQ(unit.foundation(j).initial_x, plain.foundation(j).initial_x);
    const auto a = run_case<double>(plain, j, true, 1), b = run_case<double>(unit, j, true, 1);
    for (const auto& c : ttb::metric_table(plain.model(0)))
      EXPECT_EQ(c.value(a[0]), c.value(b[0])) << c.name << " case " << j;
  }
}

TEST(SettlementDynamic, AbutmentStepWithoutZoneOnASlabAndOnAGradedZone) {
  // The 10 mm abutment settlement three ways (docs/settlement.md "Transition zone"): no zone, a
  // 6 m approach slab, a 6 m graded zone (F = 2.5). The slab turns the step into a ramp (test
  // above); the graded zone changes only stiffness, so the step stays a step and sleepers
  // still hang. Printed for the docs; asserted: every run healthy, impacts at hanging seats in
  // the graded case (the step is still there).
  const ttb::CaseSetup none(abutment_study("unilateral"));
  const ttb::CaseSetup slab(abutment_study("unilateral", "[0, 10]", 6.0));
  const ttb::CaseSetup graded(abutment_study("unilateral", "[0, 10]", 0.0, 0.0, kGraded));
  const ttb::CaseSetup* cases[3] = {&none, &slab, &graded};
  const char* names[3] = {"none", "slab", "graded"};
  for (int i = 0; i < 3; ++i) {
    const auto flat = run_case<double>(*cases[i], 0, true, 1);
    const auto step = run_case<double>(*cases[i], 1, true, 1);
    std::size_t hanging = 0;
    for (double o : cases[i]->foundation(1).offset_n) hanging += o < 0.0;
    std::printf(
        "%-6s 0 / 10 mm: WLR %.4f / %.4f, carbody %.4f / %.4f m/s2, peak seat %.1f / %.1f N; "
        "10 mm: %zu hanging seats, %d impacts, their peak %.1f N\n",
        names[i], flat[0].wheel_load_reduction, step[0].wheel_load_reduction,
        flat[0].carbody_acc_m_s2, step[0].carbody_acc_m_s2, flat[0].peak_seat_force_N,
        step[0].peak_seat_force_N, hanging, step[0].hanging_sleeper_impacts,
        step[0].hanging_seat_force_N);
    EXPECT_EQ(flat[0].status, ttb::LaneStatus::kOk) << names[i];
    EXPECT_EQ(step[0].status, ttb::LaneStatus::kOk) << names[i];
    if (i == 2) EXPECT_GT(step[0].hanging_sleeper_impacts, 0);
  }
}

TEST(SettlementDynamic, BondedStartKeptWhereNoSeatHangsOrOpens) {
  // Without settlement every seat carries its dead weight with no gap, and under the train at
  // the default lead-in none lifts off: the bonded equilibrium obeys the law, and is kept
  // (empty initial_x: the passage and its outputs are those of the bonded start, bit for bit).
  const ttb::CaseSetup setup(abutment_study("unilateral"));
  const ttb::FoundationPreload& flat = setup.foundation(0);
  ASSERT_TRUE(flat.unilateral());
  EXPECT_TRUE(flat.initial_x.empty());
  const ttb::SeatedStatics st = ttb::solve_seated_statics(setup.model(0), flat);
  EXPECT_EQ(st.active_set_iterations, 0);
  for (std::size_t s = 0; s < st.open.size(); ++s) EXPECT_EQ(st.open[s], 0) << "seat " << s;
  // Linear ballast: nothing to solve.
  const ttb::CaseSetup linear(abutment_study("linear"));
  EXPECT_TRUE(linear.foundation(1).initial_x.empty());
}

}  // namespace
