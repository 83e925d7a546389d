// The two-rail state layout (kernels/layout.hpp, docs/architecture.md "Two rails"): rails = 1
// is the vertical model's layout index for index; rails = 2 has 17-DOF cars, rail-major rail
// and ballast blocks, sleeper bounce then roll, every index in exactly one block with its own
// name, and the roll DOF names agree with kernels/vehicle_roll.hpp; the symmetric static
// state goes to both rails with zero roll (kernels/two_rails.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "kernels/layout.hpp"
#include "kernels/two_rails.hpp"
#include "kernels/vehicle_roll.hpp"

namespace {

constexpr std::size_t kCars = 3, kRail = 200, kSleepers = 50, kBallast = 20, kModal = 6;

}  // namespace

TEST(KernelsLayoutRails, OneRailIsTheVerticalLayout) {
  const ttb::StateLayout L = ttb::StateLayout::make(kCars, kRail, kSleepers, kBallast, kModal);
  const ttb::StateLayout L1 =
      ttb::StateLayout::make(kCars, kRail, kSleepers, kBallast, kModal, /*rails=*/1);
  EXPECT_EQ(L.rails, 1u);
  EXPECT_EQ(L.dofs_per_car, ttb::kDofsPerCar);
  // The blocks of the file comment, one after the other, with the vertical model's sizes.
  EXPECT_EQ(L.vehicle.begin, 0u);
  EXPECT_EQ(L.vehicle.count, ttb::kDofsPerCar * kCars);
  EXPECT_EQ(L.rail.begin, L.vehicle.end());
  EXPECT_EQ(L.rail.count, kRail);
  EXPECT_EQ(L.sleepers.begin, L.rail.end());
  EXPECT_EQ(L.sleepers.count, kSleepers);
  EXPECT_EQ(L.ballast.begin, L.sleepers.end());
  EXPECT_EQ(L.ballast.count, kBallast);
  EXPECT_EQ(L.modal.begin, L.ballast.end());
  EXPECT_EQ(L.n_dof, ttb::kDofsPerCar * kCars + kRail + kSleepers + kBallast + kModal);
  for (std::size_t i = 0; i < L.n_dof; ++i) EXPECT_EQ(ttb::dof_name(L, i), ttb::dof_name(L1, i));
  EXPECT_EQ(L.car_dof(2, ttb::wheelset_dof(1)), 2 * ttb::kDofsPerCar + ttb::wheelset_dof(1));
  EXPECT_EQ(L.rail_dof(0, 17), L.rail.begin + 17);
  EXPECT_EQ(L.sleeper_bounce(4), L.sleepers.begin + 4);
  EXPECT_EQ(L.ballast_block(0, 7), L.ballast.begin + 7);
}

TEST(KernelsLayoutRails, TwoRailBlocksAreRailMajor) {
  const ttb::StateLayout L =
      ttb::StateLayout::make(kCars, kRail, kSleepers, kBallast, kModal, /*rails=*/2);
  EXPECT_EQ(L.rails, 2u);
  EXPECT_EQ(L.dofs_per_car, 17u);
  EXPECT_EQ(L.dofs_per_car, static_cast<std::size_t>(ttb::kRollCarDofs));
  EXPECT_EQ(L.vehicle.count, 17 * kCars);
  EXPECT_EQ(L.rail.begin, L.vehicle.end());
  EXPECT_EQ(L.rail.count, 2 * kRail);
  EXPECT_EQ(L.sleepers.begin, L.rail.end());
  EXPECT_EQ(L.sleepers.count, 2 * kSleepers);
  EXPECT_EQ(L.ballast.begin, L.sleepers.end());
  EXPECT_EQ(L.ballast.count, 2 * kBallast);
  EXPECT_EQ(L.modal.begin, L.ballast.end());
  EXPECT_EQ(L.modal.count, kModal);  // no deck torsion: the modes are the one-rail ones
  EXPECT_EQ(L.n_dof, 17 * kCars + 2 * (kRail + kSleepers + kBallast) + kModal);
  // Each rail contiguous, the right one after the left one.
  EXPECT_EQ(L.rail_dof(0, 0), L.rail.begin);
  EXPECT_EQ(L.rail_dof(1, 0), L.rail_dof(0, kRail - 1) + 1);
  EXPECT_EQ(L.rail_dof(1, kRail - 1) + 1, L.rail.end());
  EXPECT_EQ(L.sleeper_roll(0), L.sleeper_bounce(kSleepers - 1) + 1);
  EXPECT_EQ(L.sleeper_roll(kSleepers - 1) + 1, L.sleepers.end());
  EXPECT_EQ(L.ballast_block(1, 0), L.ballast_block(0, kBallast - 1) + 1);
  EXPECT_EQ(L.ballast_block(1, kBallast - 1) + 1, L.ballast.end());
  // The vertical DOFs of a car keep their CarDof offsets; roll follows at 10..16.
  EXPECT_EQ(L.car_dof(1, ttb::kCarbodyBounce), 17u);
  EXPECT_EQ(L.car_dof(1, static_cast<std::size_t>(ttb::wheelset_roll(3))), 17u + 16u);
}

TEST(KernelsLayoutRails, TwoRailNamesAreUniqueAndFollowTheRollCar) {
  const ttb::StateLayout L =
      ttb::StateLayout::make(kCars, kRail, kSleepers, kBallast, kModal, /*rails=*/2);
  using ttb::dof_name;
  const auto roll = [](int d) { return static_cast<std::size_t>(d); };
  EXPECT_EQ(dof_name(L, L.car_dof(2, ttb::kCarbodyBounce)), "car 2 carbody bounce");
  EXPECT_EQ(dof_name(L, L.car_dof(1, ttb::wheelset_dof(3))), "car 1 wheelset 3");
  EXPECT_EQ(dof_name(L, L.car_dof(0, roll(ttb::kCarbodyRoll))), "car 0 carbody roll");
  EXPECT_EQ(dof_name(L, L.car_dof(1, roll(ttb::bogie_roll(0)))), "car 1 front bogie roll");
  EXPECT_EQ(dof_name(L, L.car_dof(1, roll(ttb::bogie_roll(1)))), "car 1 rear bogie roll");
  EXPECT_EQ(dof_name(L, L.car_dof(2, roll(ttb::wheelset_roll(2)))), "car 2 wheelset 2 roll");
  EXPECT_EQ(dof_name(L, L.rail_dof(0, 2 * 57)), "left rail node 57");
  EXPECT_EQ(dof_name(L, L.rail_dof(1, 2 * 57 + 1)), "right rail node 57 rotation");
  EXPECT_EQ(dof_name(L, L.sleeper_bounce(40)), "sleeper 40");
  EXPECT_EQ(dof_name(L, L.sleeper_roll(40)), "sleeper 40 roll");
  EXPECT_EQ(dof_name(L, L.ballast_block(0, 7)), "left ballast block 7");
  EXPECT_EQ(dof_name(L, L.ballast_block(1, 7)), "right ballast block 7");
  EXPECT_EQ(dof_name(L, L.modal.begin + 5), "modal coordinate 5");
  EXPECT_EQ(dof_name(L, L.n_dof),
            "state index " + std::to_string(L.n_dof) + " (outside the layout)");
  // Every index has its own name: no two DOFs of the state share one.
  std::set<std::string> names;
  for (std::size_t i = 0; i < L.n_dof; ++i) EXPECT_TRUE(names.insert(dof_name(L, i)).second) << i;
}

TEST(KernelsLayoutRails, OtherRailCountsAreRefused) {
  EXPECT_THROW(ttb::StateLayout::make(kCars, kRail, kSleepers, kBallast, kModal, 0),
               std::invalid_argument);
  EXPECT_THROW(ttb::StateLayout::make(kCars, kRail, kSleepers, kBallast, kModal, 3),
               std::invalid_argument);
}

// The two-rail static state from the one-rail one: every one-rail value lands, bit for bit, on
// its DOF on both rails; every roll DOF is exactly zero; nothing else is written.
TEST(KernelsLayoutRails, SymmetricStateGoesToBothRailsWithZeroRoll) {
  const ttb::StateLayout one = ttb::StateLayout::make(kCars, kRail, kSleepers, kBallast, kModal);
  const ttb::StateLayout two =
      ttb::StateLayout::make(kCars, kRail, kSleepers, kBallast, kModal, /*rails=*/2);
  std::vector<double> x1(one.n_dof), x2(two.n_dof, -7.0);
  for (std::size_t i = 0; i < one.n_dof; ++i) x1[i] = 1e-3 * std::sin(1.0 + 0.37 * i);  // distinct
  ttb::symmetric_state_to_two_rails(one, two, x1.data(), x2.data());
  std::vector<int> hit(two.n_dof, 0);
  auto expect = [&](std::size_t i2, std::size_t i1) {
    EXPECT_EQ(x2[i2], x1[i1]) << ttb::dof_name(two, i2);
    // the same kind of DOF: "car ", "rail" (after "left "/"right "), "slee", "ball", "moda"
    EXPECT_NE(ttb::dof_name(two, i2).find(ttb::dof_name(one, i1).substr(0, 4)), std::string::npos);
    ++hit[i2];
  };
  for (std::size_t c = 0; c < kCars; ++c) {
    for (std::size_t d = 0; d < ttb::kDofsPerCar; ++d) expect(two.car_dof(c, d), one.car_dof(c, d));
  }
  for (std::size_t r = 0; r < 2; ++r) {
    for (std::size_t j = 0; j < kRail; ++j) expect(two.rail_dof(r, j), one.rail_dof(0, j));
    for (std::size_t b = 0; b < kBallast; ++b)
      expect(two.ballast_block(r, b), one.ballast_block(0, b));
  }
  for (std::size_t s = 0; s < kSleepers; ++s) expect(two.sleeper_bounce(s), one.sleeper_bounce(s));
  for (std::size_t m = 0; m < kModal; ++m) expect(two.modal.begin + m, one.modal.begin + m);
  std::size_t zeros = 0;
  for (std::size_t i = 0; i < two.n_dof; ++i) {
    EXPECT_LE(hit[i], 1) << ttb::dof_name(two, i);
    if (hit[i] == 0) {
      EXPECT_EQ(x2[i], 0.0) << ttb::dof_name(two, i);
      EXPECT_NE(ttb::dof_name(two, i).find(" roll"), std::string::npos) << ttb::dof_name(two, i);
      ++zeros;
    }
  }
  // The roll DOFs: 7 per car and one per sleeper.
  EXPECT_EQ(zeros, 7 * kCars + kSleepers);
  // Layouts of different tracks are refused.
  const ttb::StateLayout other =
      ttb::StateLayout::make(kCars, kRail + 2, kSleepers, kBallast, kModal, /*rails=*/2);
  std::vector<double> x3(other.n_dof);
  EXPECT_THROW(ttb::symmetric_state_to_two_rails(one, other, x1.data(), x3.data()),
               std::invalid_argument);
  EXPECT_THROW(ttb::symmetric_state_to_two_rails(two, two, x2.data(), x3.data()),
               std::invalid_argument);
}
