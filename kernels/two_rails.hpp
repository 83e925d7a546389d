#pragma once
/// \file
/// The static state of the two-rail model from the symmetric one (docs/architecture.md "Two
/// rails", Statics). The run starts on smooth, level track with laterally symmetric cars, so
/// the static state is symmetric: both rails, both ballast blocks of a seat and the bounce of
/// each sleeper take the one-rail model's values, every roll DOF is zero. This copies a state
/// of the one-rail layout into the two-rail layout of the same track; it is exact (a copy),
/// not an approximation, and it holds for any symmetric state (displacement or velocity).
/// Also the roll block of a car's tables (fill_car_roll_tables).

#include <cstddef>
#include <stdexcept>

#include "kernels/layout.hpp"
#include "kernels/model.hpp"
#include "kernels/vehicle_roll.hpp"

namespace ttb {

/// x2 (two.n_dof values) = x1 (one.n_dof values) copied to both rails with zero roll. `one`
/// must be a one-rail layout and `two` the two-rail layout of the same cars, rail, sleepers,
/// ballast and modes (std::invalid_argument otherwise).
inline void symmetric_state_to_two_rails(const StateLayout& one, const StateLayout& two,
                                         const double* x1, double* x2) {
  const bool same_track =
      one.rails == 1 && two.rails == 2 &&
      one.vehicle.count / one.dofs_per_car == two.vehicle.count / two.dofs_per_car &&
      one.rail_dofs_per_rail == two.rail_dofs_per_rail && one.n_sleepers == two.n_sleepers &&
      one.ballast_per_rail == two.ballast_per_rail && one.modal.count == two.modal.count;
  if (!same_track) {
    throw std::invalid_argument(
        "symmetric_state_to_two_rails: needs a one-rail layout and the two-rail layout of the "
        "same track");
  }
  for (std::size_t i = 0; i < two.n_dof; ++i) x2[i] = 0.0;  // roll stays exactly zero
  const std::size_t cars = one.vehicle.count / one.dofs_per_car;
  for (std::size_t c = 0; c < cars; ++c) {
    for (std::size_t d = 0; d < kDofsPerCar; ++d) x2[two.car_dof(c, d)] = x1[one.car_dof(c, d)];
  }
  for (std::size_t r = 0; r < 2; ++r) {
    for (std::size_t j = 0; j < one.rail_dofs_per_rail; ++j) {
      x2[two.rail_dof(r, j)] = x1[one.rail_dof(0, j)];
    }
    for (std::size_t b = 0; b < one.ballast_per_rail; ++b) {
      x2[two.ballast_block(r, b)] = x1[one.ballast_block(0, b)];
    }
  }
  for (std::size_t s = 0; s < one.n_sleepers; ++s) {
    x2[two.sleeper_bounce(s)] = x1[one.sleeper_bounce(s)];
  }
  for (std::size_t m = 0; m < one.modal.count; ++m) {
    x2[two.modal.begin + m] = x1[one.modal.begin + m];
  }
}

/// Copies the roll block (rows and columns kDofsPerCar..) of the 17-DOF car's K and C into
/// ct.roll_stiffness, ct.roll_damping. The vertical rows of ct (the 10-DOF car) are used
/// unchanged by the two-rail vehicle block, which is right only when the vertical–roll
/// coupling is exactly zero (a laterally symmetric car, assemble_car_roll): anything else is
/// refused with std::invalid_argument.
inline void fill_car_roll_tables(const RollCarMatrices& m, CarTables& ct) {
  constexpr std::size_t nv = kDofsPerCar, nr = CarTables::kRollBlockDofs;
  for (std::size_t i = 0; i < nv + nr; ++i) {
    for (std::size_t j = 0; j < nv + nr; ++j) {
      const bool cross = (i < nv) != (j < nv);
      const auto ii = static_cast<Eigen::Index>(i), jj = static_cast<Eigen::Index>(j);
      if (cross && (m.stiffness(ii, jj) != 0.0 || m.damping(ii, jj) != 0.0)) {
        throw std::invalid_argument(
            "fill_car_roll_tables: the car couples bounce/pitch and roll (not laterally "
            "symmetric); the two-rail vehicle block needs a symmetric car");
      }
      if (i >= nv && j >= nv) {
        ct.roll_stiffness[nr * (i - nv) + (j - nv)] = m.stiffness(ii, jj);
        ct.roll_damping[nr * (i - nv) + (j - nv)] = m.damping(ii, jj);
      }
    }
  }
}

}  // namespace ttb
