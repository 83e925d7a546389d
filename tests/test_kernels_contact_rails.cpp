// Two-rail contact (contact_forces_two_rails, kernels/coupled_forces.hpp) on hand-built tables
// of four wheelsets on a short Hermite rail: with equal rails, equal irregularity and zero roll
// every wheel load and acceleration is the one-rail contact_forces' bit for bit; with roll and
// different rails each wheel's load is the one-rail load of its own contact point, rail and
// irregularity (bitwise), and the wheelset gets -(P_L + P_R)/M_w and -b0 (P_L - P_R)/I_w; every
// SIMD lane equals the scalar path.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kernels/coupled_forces.hpp"
#include "kernels/ops.hpp"

namespace {

constexpr std::size_t kWheels = 4, kNodes = 30, kEtaPoints = 64;
constexpr double kB0 = 0.7465;  // m, b0 of the Pioneer cars (kernels/vehicle_roll.hpp)

// Four wheelsets of one car on kNodes rail nodes (h = 0.6 m); masses of the Pioneer motor car
// (wheelset 2200 kg, roll inertia 1080 kg m^2) and a 60 kg/m rail (EI = 6.625e6 N m^2).
ttb::ModelTables tables(std::size_t rails) {
  ttb::ModelTables T;
  T.layout = ttb::StateLayout::make(1, ttb::kRailDofsPerNode * kNodes, 0, 0, 0, rails);
  T.n_cars = 1;
  T.n_wheels = kWheels;
  T.rail_x0 = 0.0;
  T.rail_h = 0.6;
  T.rail_ei = 6.625e6;
  T.rail_nodes = kNodes;
  T.speed = 50.0;
  T.ramp_time = 0.0;
  const double G = 5.0e-8;  // m/N^(2/3), a Hertz flexibility of the size of contact.hpp's
  const double x0[kWheels] = {9.9, 7.4, 4.43, 1.92};
  for (std::size_t k = 0; k < kWheels; ++k) {
    T.wheel_x0.push_back(x0[k]);
    T.wheel_dof.push_back(T.layout.car_dof(0, ttb::wheelset_dof(k)));
    T.wheel_hertz_factor.push_back(ttb::hertz_force_factor(G));
    if (rails == 2) {
      T.wheel_roll_dof.push_back(T.layout.car_dof(0, ttb::kDofsPerCar + 3 + k));
      T.wheel_contact_half_spacing.push_back(kB0);
    }
  }
  T.inv_mass.assign(T.layout.n_dof, 1.0 / 5000.0);
  for (std::size_t k = 0; k < kWheels; ++k) {
    T.inv_mass[T.wheel_dof[k]] = 1.0 / 2200.0;
    if (rails == 2) T.inv_mass[T.wheel_roll_dof[k]] = 1.0 / 1080.0;
  }
  for (std::size_t r = 0; r < rails; ++r) {
    for (std::size_t i = 0; i < kNodes; ++i) {
      T.inv_mass[T.layout.rail_dof(r, 2 * i)] = 1.0 / (60.64 * 0.6);
      T.inv_mass[T.layout.rail_dof(r, 2 * i + 1)] = 1.0 / 1.37;
    }
  }
  return T;
}

// Wheelset z_w near static contact (about 0.1 mm approach), rail deflections of 1 mm.
double wheel_z(std::size_t k) { return 1.0e-3 + 1.0e-4 * (1.0 + 0.3 * static_cast<double>(k)); }
double rail_w(std::size_t r, std::size_t j) {
  return 1.0e-3 * std::cos(0.2 * static_cast<double>(j) + 0.5 * static_cast<double>(r)) *
         (j % 2 == 0 ? 1.0 : 0.1);
}
double eta_at(std::size_t r, std::size_t i) {
  return 2.0e-5 * std::sin(0.3 * static_cast<double>(i) + 1.1 * static_cast<double>(r));
}

}  // namespace

TEST(KernelsContactRails, SymmetricInputIsTheOneRailContactBitForBit) {
  const ttb::ModelTables T1 = tables(1), T2 = tables(2);
  const double t = 0.01, dx = 0.25, ex0 = 0.0;
  std::vector<double> x1(T1.layout.n_dof, 0.0), x2(T2.layout.n_dof, 0.0);
  std::vector<double> eta1(kEtaPoints), eta2(2 * kEtaPoints);
  for (std::size_t i = 0; i < kEtaPoints; ++i)
    eta1[i] = eta2[i] = eta2[kEtaPoints + i] = eta_at(0, i);
  for (std::size_t k = 0; k < kWheels; ++k) x1[T1.wheel_dof[k]] = x2[T2.wheel_dof[k]] = wheel_z(k);
  for (std::size_t j = 0; j < T1.layout.rail_dofs_per_rail; ++j)
    x1[T1.layout.rail_dof(0, j)] = x2[T2.layout.rail_dof(0, j)] = x2[T2.layout.rail_dof(1, j)] =
        rail_w(0, j);
  std::vector<double> a1(T1.layout.n_dof, 0.125), a2(T2.layout.n_dof, 0.125);
  for (std::size_t k = 0; k < kWheels; ++k) a2[T2.wheel_roll_dof[k]] = 0.0;
  std::vector<double> p1(kWheels), p2(2 * kWheels);
  ttb::detail::contact_forces<double>(T1, eta1.data(), ex0, dx, t, x1.data(), a1.data(), p1.data());
  ttb::detail::contact_forces_two_rails<double>(T2, eta2.data(), kEtaPoints, ex0, dx, t, x2.data(),
                                                a2.data(), p2.data());
  for (std::size_t k = 0; k < kWheels; ++k) {
    ASSERT_GT(p1[k], 0.0) << "the premise: every wheel in contact";
    EXPECT_EQ(p2[2 * k], p1[k]);
    EXPECT_EQ(p2[2 * k + 1], p1[k]);
    EXPECT_EQ(a2[T2.wheel_dof[k]], a1[T1.wheel_dof[k]]);
    EXPECT_EQ(a2[T2.wheel_roll_dof[k]], 0.0);
  }
  for (std::size_t r = 0; r < 2; ++r)
    for (std::size_t j = 0; j < T1.layout.rail_dofs_per_rail; ++j)
      EXPECT_EQ(a2[T2.layout.rail_dof(r, j)], a1[T1.layout.rail_dof(0, j)]) << r << " " << j;
}

TEST(KernelsContactRails, EachWheelIsItsOwnOneRailContact) {
  const ttb::ModelTables T1 = tables(1), T2 = tables(2);
  const double t = 0.013, dx = 0.25, ex0 = 0.0;
  std::vector<double> x2(T2.layout.n_dof, 0.0), eta2(2 * kEtaPoints);
  for (std::size_t r = 0; r < 2; ++r)
    for (std::size_t i = 0; i < kEtaPoints; ++i) eta2[r * kEtaPoints + i] = eta_at(r, i);
  for (std::size_t k = 0; k < kWheels; ++k) {
    x2[T2.wheel_dof[k]] = wheel_z(k);
    x2[T2.wheel_roll_dof[k]] = (k % 2 == 0 ? 1.0 : -1.0) * 4.0e-5;  // rad: ±0.03 mm at b0
  }
  for (std::size_t r = 0; r < 2; ++r)
    for (std::size_t j = 0; j < T2.layout.rail_dofs_per_rail; ++j)
      x2[T2.layout.rail_dof(r, j)] = rail_w(r, j);
  std::vector<double> a2(T2.layout.n_dof, 0.0), p2(2 * kWheels);
  ttb::detail::contact_forces_two_rails<double>(T2, eta2.data(), kEtaPoints, ex0, dx, t, x2.data(),
                                                a2.data(), p2.data());
  std::vector<double> a_rail(T2.layout.n_dof, 0.0);
  for (std::size_t r = 0; r < 2; ++r) {
    // Rail r alone under the wheels' contact points z_w + y phi_w: the one-rail contact.
    const double y = r == 0 ? kB0 : -kB0;
    std::vector<double> x1(T1.layout.n_dof, 0.0), a1(T1.layout.n_dof, 0.0), p1(kWheels);
    for (std::size_t k = 0; k < kWheels; ++k)
      x1[T1.wheel_dof[k]] = x2[T2.wheel_dof[k]] + x2[T2.wheel_roll_dof[k]] * y;
    for (std::size_t j = 0; j < T1.layout.rail_dofs_per_rail; ++j)
      x1[T1.layout.rail_dof(0, j)] = rail_w(r, j);
    ttb::detail::contact_forces<double>(T1, eta2.data() + r * kEtaPoints, ex0, dx, t, x1.data(),
                                        a1.data(), p1.data());
    for (std::size_t k = 0; k < kWheels; ++k) {
      ASSERT_GT(p1[k], 0.0) << "the premise: every wheel in contact";
      EXPECT_EQ(p2[2 * k + r], p1[k]) << "wheelset " << k << " rail " << r;
    }
    for (std::size_t j = 0; j < T1.layout.rail_dofs_per_rail; ++j)
      EXPECT_EQ(a2[T2.layout.rail_dof(r, j)], a1[T1.layout.rail_dof(0, j)]) << r << " " << j;
  }
  for (std::size_t k = 0; k < kWheels; ++k) {
    const double pl = p2[2 * k], pr = p2[2 * k + 1];
    EXPECT_NE(pl, pr) << "the premise: unequal wheels";
    EXPECT_EQ(a2[T2.wheel_dof[k]], 0.0 - (pl + pr) * T2.inv_mass[T2.wheel_dof[k]]);
    EXPECT_EQ(a2[T2.wheel_roll_dof[k]],
              0.0 - (pl - pr) * (kB0 * T2.inv_mass[T2.wheel_roll_dof[k]]));
  }
}

TEST(KernelsContactRails, LanesEqualTheScalarPath) {
  const ttb::ModelTables T = tables(2);
  constexpr std::size_t L = ttb::kLanes<ttb::Batch>;
  const std::size_t n = T.layout.n_dof;
  const double t = 0.02, dx = 0.25, ex0 = 0.0;
  std::vector<double> xs(n * L, 0.0), eta(2 * kEtaPoints * L);
  for (std::size_t l = 0; l < L; ++l) {
    for (std::size_t k = 0; k < kWheels; ++k) {
      xs[T.wheel_dof[k] * L + l] = wheel_z(k) * (1.0 + 0.2 * static_cast<double>(l));
      xs[T.wheel_roll_dof[k] * L + l] = 3.0e-5 * (l % 2 == 0 ? 1.0 : -1.0);
    }
    for (std::size_t r = 0; r < 2; ++r) {
      for (std::size_t j = 0; j < T.layout.rail_dofs_per_rail; ++j)
        xs[T.layout.rail_dof(r, j) * L + l] = rail_w(r, j + l);
      for (std::size_t i = 0; i < kEtaPoints; ++i)
        eta[(r * kEtaPoints + i) * L + l] = eta_at(r, i + 3 * l);
    }
  }
  std::vector<ttb::Batch> xb(n), ab(n, ttb::Batch(0.0)), pb(2 * kWheels, ttb::Batch(0.0));
  for (std::size_t i = 0; i < n; ++i) xb[i] = ttb::ops::load<ttb::Batch>(&xs[i * L]);
  ttb::detail::contact_forces_two_rails<ttb::Batch>(T, eta.data(), kEtaPoints * L, ex0, dx, t,
                                                    xb.data(), ab.data(), pb.data());
  for (std::size_t l = 0; l < L; ++l) {
    std::vector<double> xl(n), al(n, 0.0), pl(2 * kWheels), el(2 * kEtaPoints);
    for (std::size_t i = 0; i < n; ++i) xl[i] = xs[i * L + l];
    for (std::size_t i = 0; i < 2 * kEtaPoints; ++i) el[i] = eta[i * L + l];
    ttb::detail::contact_forces_two_rails<double>(T, el.data(), kEtaPoints, ex0, dx, t, xl.data(),
                                                  al.data(), pl.data());
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(ab[i].get(l), al[i]) << "lane " << l << " " << i;
    for (std::size_t w = 0; w < 2 * kWheels; ++w) EXPECT_EQ(pb[w].get(l), pl[w]) << l << " " << w;
  }
}
