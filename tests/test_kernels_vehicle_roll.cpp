// The 17-DOF car with roll (kernels/vehicle_roll.hpp): its vertical block is the 10-DOF car,
// roll decouples for a symmetric car, rigid roll is free, the static wheel loads are the
// 10-DOF ones with zero roll, a carbody roll moment is shared by the wheelsets as statics
// demands, and the roll frequencies on rigid track and of the free car (the whole 7×7 roll
// block, wheelset rows included) equal the closed forms.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "kernels/input_error.hpp"
#include "kernels/vehicle.hpp"
#include "kernels/vehicle_roll.hpp"

namespace {

using ttb::CarParams;
using ttb::CarRollParams;

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kG = 9.81;

struct Car {
  CarParams p;
  CarRollParams r;
};

std::array<Car, 2> builtin_cars() {
  return {Car{CarParams{}, ttb::pioneer_motor_roll()},
          Car{ttb::pioneer_trailer(), ttb::pioneer_trailer_roll()}};
}

// 2-norm condition number of the 9×9 body block of K (wheelsets held), which
// car_roll_statics solves.
double body_block_condition(const Car& c) {
  const ttb::RollCarMatrices m = ttb::assemble_car_roll(c.p, c.r);
  const auto dofs = ttb::roll_car_body_dofs();
  Eigen::Matrix<double, ttb::kRollCarBodyDofs, ttb::kRollCarBodyDofs> kbb;
  for (int i = 0; i < ttb::kRollCarBodyDofs; ++i)
    for (int j = 0; j < ttb::kRollCarBodyDofs; ++j) kbb(i, j) = m.stiffness(dofs[i], dofs[j]);
  Eigen::SelfAdjointEigenSolver<decltype(kbb)> es(kbb);
  return es.eigenvalues().maxCoeff() / es.eigenvalues().minCoeff();
}

}  // namespace

TEST(VehicleRoll, VerticalBlockIsThePlanarCarAndRollDecouples) {
  for (const Car& c : builtin_cars()) {
    const ttb::RollCarMatrices m = ttb::assemble_car_roll(c.p, c.r);
    const ttb::CarMatrices planar = ttb::assemble_car(c.p);
    // Each planar element (2k, 2c) is a left/right pair (k, c) with the same vertical
    // incidence, summed before it is added: x + x = 2x = (2k e_i) e_j exactly, added in the
    // planar element order, so the vertical block is the planar one bit for bit.
    for (int i = 0; i < ttb::kCarDofs; ++i) {
      EXPECT_EQ(m.mass[i], planar.mass[i]) << i;
      for (int j = 0; j < ttb::kCarDofs; ++j) {
        EXPECT_EQ(m.stiffness(i, j), planar.stiffness(i, j)) << i << "," << j;
        EXPECT_EQ(m.damping(i, j), planar.damping(i, j)) << i << "," << j;
      }
    }
    // Vertical–roll coupling: the left (+b) and right (−b) terms of each pair are exact
    // negatives, so the coupling is zero exactly.
    for (int i = 0; i < ttb::kCarDofs; ++i)
      for (int j = ttb::kCarDofs; j < ttb::kRollCarDofs; ++j) {
        EXPECT_EQ(m.stiffness(i, j), 0.0) << i << "," << j;
        EXPECT_EQ(m.damping(j, i), 0.0) << j << "," << i;
      }
    EXPECT_EQ(m.mass[ttb::kCarbodyRoll], c.r.carbody_roll_inertia);
    EXPECT_EQ(m.mass[ttb::bogie_roll(1)], c.r.bogie_roll_inertia);
    EXPECT_EQ(m.mass[ttb::wheelset_roll(3)], c.r.wheelset_roll_inertia);
    // Rigid roll of the whole car (every body by the same angle about the centre line)
    // deforms no spring. K·v sums 24 terms of size ≤ max|K|: round-off only.
    ttb::RollCarVector roll = ttb::RollCarVector::Zero();
    roll.tail<ttb::kRollCarDofs - ttb::kCarDofs>().setOnes();
    EXPECT_LT((m.stiffness * roll).cwiseAbs().maxCoeff(),
              24.0 * kEps * m.stiffness.cwiseAbs().maxCoeff());
    // Symmetric to round-off: entry (i, j) is Σ (k e_i) e_j, entry (j, i) Σ (k e_j) e_i.
    EXPECT_LE((m.stiffness - m.stiffness.transpose()).cwiseAbs().maxCoeff(),
              24.0 * kEps * m.stiffness.cwiseAbs().maxCoeff());
  }
}

TEST(VehicleRoll, StaticWheelLoadsAreThePlanarOnesWithZeroRoll) {
  for (const Car& c : builtin_cars()) {
    const ttb::RollCarStatics s = ttb::car_roll_statics(c.p, c.r, kG);
    const auto planar = ttb::car_static_wheel_loads(c.p, kG);
    const double share = kG * (c.p.carbody_mass / 4 + c.p.bogie_mass / 2 + c.p.wheelset_mass) / 2;
    // The vertical block is the planar K, but the solve is of the 9×9 body block (the
    // decoupled roll rows change the factorisation's operation order): both solves are
    // backward stable, so the loads agree within a few κ ε (κ the condition number).
    const double kappa = body_block_condition(c);
    const double tol = 100.0 * kappa * kEps * share;
    std::printf("%s: body-block condition %.3g, static wheel load %.1f N (tolerance %.2g N)\n",
                c.p.name.c_str(), kappa, share, tol);
    for (std::size_t j = 0; j < ttb::kWheelsetsPerCar; ++j) {
      EXPECT_NEAR(s.left[j], planar[j], tol) << j;
      EXPECT_NEAR(s.left[j], share, tol) << j;
      // Roll is decoupled exactly and its load is zero, so the roll solution and the
      // left–right difference are zero exactly (no rounding enters them).
      EXPECT_EQ(s.left[j], s.right[j]) << j;
    }
    for (int i = 6; i < ttb::kRollCarBodyDofs; ++i) EXPECT_EQ(s.body[i], 0.0) << i;
  }
}

TEST(VehicleRoll, CarbodyRollMomentIsSharedByTheWheelsets) {
  // A roll moment M on the carbody (left side down) on rigid level track: moment balance of
  // the whole car, Σ_j (P_L − P_R) b₀ = M, and the fore–aft symmetry of the car give every
  // wheelset P_L − P_R = M/(4 b₀) with P_L + P_R unchanged. The carbody rolls by
  // M / (2 K_s K_p/(K_s + K_p)) (two bogies, each air-spring pair in series with its four axle
  // boxes; K_s = 2 k_s b₂², K_p = 4 k_p b₁²) and each bogie by (M/2)/K_p.
  constexpr double kMoment = 5.0e4;  // N m
  for (const Car& c : builtin_cars()) {
    const ttb::RollCarStatics s = ttb::car_roll_statics(c.p, c.r, kG, kMoment);
    const double share = kG * (c.p.carbody_mass / 4 + c.p.bogie_mass / 2 + c.p.wheelset_mass) / 2;
    const double b0 = c.r.contact_half_spacing;
    const double ks = 2 * c.p.secondary_stiffness * std::pow(c.r.secondary_half_spacing, 2);
    const double kp = 4 * c.p.primary_stiffness * std::pow(c.r.primary_half_spacing, 2);
    // Backward-stable solve: relative error within a few κ ε (κ ≈ 110, printed by the
    // previous test); 100 κ ε.
    const double tol = 100.0 * body_block_condition(c) * kEps;
    for (std::size_t j = 0; j < ttb::kWheelsetsPerCar; ++j) {
      EXPECT_NEAR(s.left[j] - s.right[j], kMoment / (4 * b0), tol * share) << j;
      EXPECT_NEAR(s.left[j] + s.right[j], 2 * share, tol * share) << j;
    }
    const double phi_c = kMoment / (2 * ks * kp / (ks + kp));
    EXPECT_NEAR(s.body[6], phi_c, tol * phi_c);
    EXPECT_NEAR(s.body[7], 0.5 * kMoment / kp, tol * phi_c);
    EXPECT_NEAR(s.body[8], 0.5 * kMoment / kp, tol * phi_c);
  }
}

TEST(VehicleRoll, RollFrequenciesOnRigidTrackAreTheClosedForm) {
  for (const Car& c : builtin_cars()) {
    const ttb::RollCarMatrices m = ttb::assemble_car_roll(c.p, c.r);
    // The 9 body DOFs with the wheelsets held: generalised eigenproblem K v = ω² M v.
    const auto dofs = ttb::roll_car_body_dofs();
    Eigen::Matrix<double, ttb::kRollCarBodyDofs, ttb::kRollCarBodyDofs> kbb, mbb;
    mbb.setZero();
    for (int i = 0; i < ttb::kRollCarBodyDofs; ++i) {
      for (int j = 0; j < ttb::kRollCarBodyDofs; ++j) kbb(i, j) = m.stiffness(dofs[i], dofs[j]);
      mbb(i, i) = m.mass[dofs[i]];
    }
    Eigen::GeneralizedSelfAdjointEigenSolver<decltype(kbb)> es(kbb, mbb);
    const auto& lambda = es.eigenvalues();
    const ttb::RollFrequencies f = ttb::car_roll_frequencies(c.p, c.r);
    // The solver is backward stable: |Δλ| ≤ c·n·ε·λ_max, i.e. a relative error of
    // n ε λ_max/λ (n = 9, c ≈ 1; take 10 n) in λ and half of it in f = √λ/2π.
    const double two_pi = 2 * std::numbers::pi;
    for (const double hz : {f.carbody_hz, f.bogie_in_phase_hz, f.bogie_anti_phase_hz}) {
      const double w2 = std::pow(two_pi * hz, 2);
      double nearest = lambda[0];
      for (int i = 1; i < lambda.size(); ++i)
        if (std::abs(lambda[i] - w2) < std::abs(nearest - w2)) nearest = lambda[i];
      const double tol = 10.0 * 9.0 * kEps * lambda.maxCoeff();
      EXPECT_NEAR(nearest, w2, tol) << c.p.name << " " << hz << " Hz";
    }
    std::printf(
        "%s: carbody roll %.3f Hz, bogie roll in phase %.2f Hz, anti-phase %.2f Hz; carbody "
        "bounce %.3f Hz (estimate)\n",
        c.p.name.c_str(), f.carbody_hz, f.bogie_in_phase_hz, f.bogie_anti_phase_hz,
        ttb::carbody_bounce_estimate_hz(c.p));
    // Without roll inertia on the bogies the carbody mode is the series spring alone: a
    // limit of the closed form, as a check of its algebra.
    CarRollParams light = c.r;
    light.bogie_roll_inertia = 1e-9 * c.r.bogie_roll_inertia;
    const double ks = 2 * c.p.secondary_stiffness * std::pow(c.r.secondary_half_spacing, 2);
    const double kp = 4 * c.p.primary_stiffness * std::pow(c.r.primary_half_spacing, 2);
    const double series_hz = std::sqrt(2 * ks * kp / (ks + kp) / c.r.carbody_roll_inertia) / two_pi;
    // The bogie's inertia enters the low root as I_t/I_c·O(1) = 1e-9·0.02 relative.
    EXPECT_NEAR(ttb::car_roll_frequencies(c.p, light).carbody_hz, series_hz, 1e-9 * series_hz);
  }
}

TEST(VehicleRoll, FreeCarRollBlockEigenvaluesAreTheClosedForm) {
  // The free car (no track): the 7×7 roll block (φ_c, φ_t1, φ_t2, φ_w1..φ_w4) of K and M, the
  // wheelset rows included, which the test above (wheelsets held) does not see. Per bogie
  // K_s = 2 k_s b₂² to the carbody; per wheelset k_w = 2 k_p b₁² to its bogie. By the car's
  // fore–aft and in-bogie symmetry the 7 modes split into
  //  (a) the two wheelsets of one bogie in antiphase, bogie and carbody still: λ = k_w/I_w,
  //      once per bogie;
  //  (b) the bogies in antiphase, each with its wheelsets in phase, carbody still:
  //      I_t φ̈_t = −K_s φ_t − 2k_w(φ_t − φ_w), I_w φ̈_w = −k_w(φ_w − φ_t), so
  //      I_t I_w λ² − ((K_s + 2k_w) I_w + k_w I_t) λ + K_s k_w = 0;
  //  (c) everything in phase: A = M⁻¹K on (φ_c, φ_t, φ_w) has the rigid roll λ = 0 and the roots
  //      of λ² − tr(A) λ + E₂ = 0, tr(A) = 2K_s/I_c + (K_s + 2k_w)/I_t + k_w/I_w and E₂, the
  //      sum of A's principal 2×2 minors, = 4K_s k_w/(I_c I_t) + 2K_s k_w/(I_c I_w)
  //      + K_s k_w/(I_t I_w).
  for (const Car& c : builtin_cars()) {
    const ttb::RollCarMatrices m = ttb::assemble_car_roll(c.p, c.r);
    constexpr int n = ttb::kRollCarDofs - ttb::kCarDofs;  // 7
    const Eigen::Matrix<double, n, n> k = m.stiffness.bottomRightCorner<n, n>();
    const Eigen::Matrix<double, n, n> mass = m.mass.tail<n>().asDiagonal();
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix<double, n, n>> es(k, mass);
    const Eigen::Matrix<double, n, 1> lambda = es.eigenvalues();  // ascending

    const double ks = 2 * c.p.secondary_stiffness * std::pow(c.r.secondary_half_spacing, 2);
    const double kw = 2 * c.p.primary_stiffness * std::pow(c.r.primary_half_spacing, 2);
    const double ic = c.r.carbody_roll_inertia, it = c.r.bogie_roll_inertia;
    const double iw = c.r.wheelset_roll_inertia;
    // Roots of a λ² − b λ + e = 0 (b, e > 0, real roots), the small one without cancellation.
    auto roots = [](double a, double b, double e) {
      const double big = (b + std::sqrt(b * b - 4 * a * e)) / (2 * a);
      return std::array<double, 2>{e / (a * big), big};
    };
    const auto mb = roots(it * iw, (ks + 2 * kw) * iw + kw * it, ks * kw);
    const double tr = 2 * ks / ic + (ks + 2 * kw) / it + kw / iw;
    const double e2 = 4 * ks * kw / (ic * it) + 2 * ks * kw / (ic * iw) + ks * kw / (it * iw);
    const auto mc = roots(1.0, tr, e2);
    std::array<double, n> closed = {0.0, mc[0], mc[1], mb[0], mb[1], kw / iw, kw / iw};
    std::sort(closed.begin(), closed.end());
    // Backward-stable solver: |Δλ| ≤ c n ε λ_max (n = 7, c ≈ 1; take 10 n), absolute, so the
    // rigid roll's 0 is met to the same bound. The closed forms err by a few ε relative.
    const double tol = 10.0 * n * kEps * lambda.maxCoeff();
    for (int i = 0; i < n; ++i)
      EXPECT_NEAR(lambda[i], closed[static_cast<std::size_t>(i)], tol) << c.p.name << " mode " << i;
    const double two_pi = 2 * std::numbers::pi;
    std::printf(
        "%s free car: in-phase roll %.3f / %.2f Hz, bogies antiphase %.2f / %.2f Hz, wheelsets "
        "antiphase %.2f Hz\n",
        c.p.name.c_str(), std::sqrt(mc[0]) / two_pi, std::sqrt(mc[1]) / two_pi,
        std::sqrt(mb[0]) / two_pi, std::sqrt(mb[1]) / two_pi, std::sqrt(kw / iw) / two_pi);
  }
}

TEST(VehicleRoll, BuiltInRollParametersByCarName) {
  EXPECT_EQ(ttb::builtin_roll_params(CarParams{}, "k").carbody_roll_inertia,
            ttb::pioneer_motor_roll().carbody_roll_inertia);
  EXPECT_EQ(ttb::builtin_roll_params(ttb::pioneer_trailer(), "k").bogie_roll_inertia,
            ttb::pioneer_trailer_roll().bogie_roll_inertia);
  CarParams other;
  other.name = "my-car";
  try {
    ttb::builtin_roll_params(other, "model.train.cars[2].name");
    FAIL() << "an unknown car has no built-in roll parameters";
  } catch (const ttb::InputError& e) {
    EXPECT_EQ(e.key(), "model.train.cars[2].name");
    EXPECT_NE(std::string(e.what()).find("my-car"), std::string::npos) << e.what();
  }
}
