// The two-rail vehicle block (vehicle_forces with layout.rails = 2, kernels/coupled_forces.hpp):
// on hand-built tables of one 17-DOF car it gives M⁻¹(M g − K q − C q̇) of assemble_car_roll's
// K and C; its vertical rows are the one-rail block's bit for bit (the roll DOFs do not reach
// them); zero roll stays exactly zero; every SIMD lane equals the scalar path bitwise.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "kernels/coupled_forces.hpp"
#include "kernels/ops.hpp"
#include "kernels/params.hpp"
#include "kernels/two_rails.hpp"
#include "kernels/vehicle.hpp"
#include "kernels/vehicle_roll.hpp"

namespace {

constexpr double kG = 9.81;  // m/s², any value: the test compares two evaluations of one formula

// Tables of the Pioneer motor car (CarParams{}) alone, one or two rails (vehicle block only).
ttb::ModelTables car_tables(std::size_t rails) {
  const ttb::CarParams cp = ttb::CarParams{};
  const ttb::RollCarMatrices m = ttb::assemble_car_roll(cp, ttb::pioneer_motor_roll());
  const ttb::CarMatrices m1 = ttb::assemble_car(cp);
  ttb::ModelTables T;
  T.layout = ttb::StateLayout::make(1, 0, 0, 0, 0, rails);
  T.n_cars = 1;
  T.cars.resize(1);
  ttb::CarTables& ct = T.cars[0];
  for (int i = 0; i < ttb::kCarDofs; ++i) {
    ct.mass[i] = m1.mass[i];
    for (int j = 0; j < ttb::kCarDofs; ++j) {
      ct.stiffness[ttb::kDofsPerCar * i + j] = m1.stiffness(i, j);
      ct.damping[ttb::kDofsPerCar * i + j] = m1.damping(i, j);
    }
  }
  if (rails == 2) ttb::fill_car_roll_tables(m, ct);
  T.inv_mass.resize(T.layout.n_dof);
  T.gravity_force.assign(T.layout.n_dof, 0.0);
  for (std::size_t i = 0; i < T.layout.n_dof; ++i) {
    T.inv_mass[i] = 1.0 / m.mass[static_cast<Eigen::Index>(i)];
    if (i < ttb::kDofsPerCar && ttb::is_bounce_dof(i)) T.gravity_force[i] = m.mass[i] * kG;
  }
  return T;
}

// A state with every DOF distinct and of its physical size (mm, mrad).
void fill_state(std::vector<double>& x, std::vector<double>& v, std::size_t n, bool roll) {
  x.assign(n, 0.0);
  v.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (i >= ttb::kDofsPerCar && !roll) continue;
    x[i] = 1e-3 * std::sin(0.7 + 1.3 * i);
    v[i] = 1e-2 * std::cos(0.4 + 0.9 * i);
  }
}

}  // namespace

TEST(KernelsVehicleRails, TwoRailCarIsTheSeventeenDofCar) {
  const ttb::ModelTables T = car_tables(2);
  const ttb::RollCarMatrices m =
      ttb::assemble_car_roll(ttb::CarParams{}, ttb::pioneer_motor_roll());
  std::vector<double> x, v, a(T.layout.n_dof);
  fill_state(x, v, T.layout.n_dof, /*roll=*/true);
  ttb::detail::vehicle_forces<double>(T, x.data(), v.data(), a.data());
  for (std::size_t i = 0; i < T.layout.n_dof; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    double f = T.gravity_force[i], scale = std::abs(f);
    for (std::size_t j = 0; j < T.layout.n_dof; ++j) {
      const auto jj = static_cast<Eigen::Index>(j);
      f -= m.stiffness(ii, jj) * x[j] + m.damping(ii, jj) * v[j];
      scale += std::abs(m.stiffness(ii, jj) * x[j]) + std::abs(m.damping(ii, jj) * v[j]);
    }
    // Same sum in another order: |error| <= gamma_n * sum|terms|, n = 2*17 + 1 terms, and one
    // rounding of the product by 1/m: 40 eps * scale / m bounds both.
    const double tol = 40.0 * std::numeric_limits<double>::epsilon() * scale * T.inv_mass[i];
    EXPECT_NEAR(a[i], f * T.inv_mass[i], tol) << ttb::dof_name(T.layout, i);
  }
}

TEST(KernelsVehicleRails, VerticalRowsAreTheOneRailRowsBitForBit) {
  const ttb::ModelTables T1 = car_tables(1), T2 = car_tables(2);
  std::vector<double> x1, v1, x2, v2, a1(T1.layout.n_dof), a2(T2.layout.n_dof);
  fill_state(x1, v1, T1.layout.n_dof, false);
  fill_state(x2, v2, T2.layout.n_dof, /*roll=*/true);  // rolling: must not reach vertical rows
  ttb::detail::vehicle_forces<double>(T1, x1.data(), v1.data(), a1.data());
  ttb::detail::vehicle_forces<double>(T2, x2.data(), v2.data(), a2.data());
  for (std::size_t i = 0; i < ttb::kDofsPerCar; ++i) EXPECT_EQ(a2[i], a1[i]) << i;
  // Without roll the roll rows are exactly zero.
  fill_state(x2, v2, T2.layout.n_dof, /*roll=*/false);
  ttb::detail::vehicle_forces<double>(T2, x2.data(), v2.data(), a2.data());
  for (std::size_t i = 0; i < ttb::kDofsPerCar; ++i) EXPECT_EQ(a2[i], a1[i]) << i;
  for (std::size_t i = ttb::kDofsPerCar; i < T2.layout.n_dof; ++i) EXPECT_EQ(a2[i], 0.0) << i;
}

TEST(KernelsVehicleRails, LanesEqualTheScalarPath) {
  const ttb::ModelTables T = car_tables(2);
  constexpr std::size_t L = ttb::kLanes<ttb::Batch>;
  const std::size_t n = T.layout.n_dof;
  std::vector<double> xs(n * L), vs(n * L), as(n * L), a(n * L);
  std::vector<double> x, v;
  for (std::size_t l = 0; l < L; ++l) {
    fill_state(x, v, n, true);
    for (std::size_t i = 0; i < n; ++i) {
      xs[i * L + l] = x[i] * (1.0 + 0.1 * l);
      vs[i * L + l] = v[i] * (1.0 - 0.07 * l);
    }
  }
  std::vector<ttb::Batch> xb(n), vb(n), ab(n);
  for (std::size_t i = 0; i < n; ++i) {
    xb[i] = ttb::ops::load<ttb::Batch>(&xs[i * L]);
    vb[i] = ttb::ops::load<ttb::Batch>(&vs[i * L]);
  }
  ttb::detail::vehicle_forces<ttb::Batch>(T, xb.data(), vb.data(), ab.data());
  std::vector<double> xl(n), vl(n), al(n);
  for (std::size_t l = 0; l < L; ++l) {
    for (std::size_t i = 0; i < n; ++i) xl[i] = xs[i * L + l], vl[i] = vs[i * L + l];
    ttb::detail::vehicle_forces<double>(T, xl.data(), vl.data(), al.data());
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(ab[i].get(l), al[i]) << "lane " << l << " " << i;
  }
}

TEST(KernelsVehicleRails, AsymmetricCarIsRefused) {
  ttb::RollCarMatrices m = ttb::assemble_car_roll(ttb::CarParams{}, ttb::pioneer_motor_roll());
  m.stiffness(ttb::kCarbodyBounce, ttb::kCarbodyRoll) = 1.0;  // a bounce-roll coupling
  ttb::CarTables ct;
  EXPECT_THROW(ttb::fill_car_roll_tables(m, ct), std::invalid_argument);
}
