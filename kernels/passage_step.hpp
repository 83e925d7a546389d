#pragma once
/// \file
/// One step of the passage's step loop (kernels/passage.cpp): Zhai's update of the advanced DOFs
/// from t_n to t_{n+1} (kernels/zhai.hpp) and the accelerations A_{n+1} = M⁻¹ F(X_{n+1}, V_{n+1},
/// t_{n+1}) of kernels/coupled_forces.hpp, in two forms that compute the same numbers:
///
/// - step_separate_passes: the integrator over every advanced block, then the force blocks over
///   the whole state (the loop as first written; the reference of tests/test_kernels_step.cpp);
/// - step_fused (what simulate_passage runs): the track is swept in chunks of a few kilobytes,
///   and each chunk's DOFs are updated just before the force block that reads them, so a DOF's
///   x, v and the slot of its new acceleration are still in L1 when its forces are computed
///   instead of being streamed through the cache twice per step (docs/performance.md).
///
/// Why the numbers are the same, bit for bit: every DOF's update is the same expression of the
/// same operands; every force block reads only updated DOFs (the rail node right of a chunk and
/// the ballast block right of a chunk, which the chunk's bending and shear read, are updated
/// ahead of it; DOFs outside the window are frozen in both forms); and every acceleration
/// receives its contributions in the order of compute_accelerations (vehicle; rail bending, then
/// contact, then the pads, for every rail DOF; seat, shear from the left, shear to the right, for
/// every ballast block; pads, then the deck's ballast, for every bridge sleeper): the blocks run in
/// that order over the chunks (all rail bending, then contact, then the foundation chunk by
/// chunk, then the deck), and a chunk of the foundation adds exactly the contributions the whole
/// window would add to its DOFs, in the same order (foundation_forces on a sub-window).
/// The update of a DOF reads A_{n−1} from the slot where A_{n+1} is then written, so each slot
/// must be written only after its DOF's update: every DOF a force block writes is updated before
/// that block runs (the chunk's own DOFs; contact and deck run after all of theirs).

#include <algorithm>
#include <cstddef>
#include <vector>

#include "kernels/coupled_forces.hpp"
#include "kernels/zhai.hpp"

namespace ttb::detail {

/// Where the irregularity of a passage is (kernels/passage.hpp simulate_passage's arguments).
struct StepIrregularity {
  const double* eta = nullptr;  ///< lane-major η, m (two rails: rail-major, rail r at r·stride)
  double x0 = 0.0;              ///< m
  double dx = 1.0;              ///< m
  std::size_t rail_stride = 0;  ///< doubles between the two rails' arrays
};

/// Rail nodes (and sleepers) per chunk of step_fused: about 16 KiB of x, v, A_n, A_{n−1} of the
/// chunk's rail DOFs (kRailDofsPerNode per node, 4 arrays of V), a third of a 48 KiB L1 data
/// cache, so the chunk and its neighbours stay there: 32 for 8-lane batches, 256 for double.
template <class V>
constexpr std::size_t fused_chunk_nodes() {
  constexpr std::size_t per_node = kRailDofsPerNode * 4 * sizeof(V);  // bytes
  return std::max<std::size_t>(4, std::size_t{16384} / per_node);
}

/// The reference step (file comment): the integrator over vehicle, track window w and modes,
/// A_n/A_{n−1} swapped, then compute_accelerations into `a` (which then holds A_{n+1}).
template <class V>
inline void step_separate_passes(const ModelTables& T, const StepIrregularity& e, double t, V* x,
                                 V* v, std::vector<V>& a, ZhaiStepper<V>& stepper, V* wheel_load,
                                 const TrackRange& w, const SeatForces<V>& seats) {
  const StateLayout& L = T.layout;
  const V* an = a.data();
  stepper.advance_keep_history(x, v, an, L.vehicle, T.dt);
  for (std::size_t r = 0; r < L.rails; ++r) {  // the one-rail blocks, then the right rail's
    stepper.advance_keep_history(x, v, an, w.rail(L, r), T.dt);
    stepper.advance_keep_history(x, v, an, w.sleepers(L, r), T.dt);
    stepper.advance_keep_history(x, v, an, w.ballast(L, r), T.dt);
  }
  stepper.advance_keep_history(x, v, an, L.modal, T.dt);  // bridge modes: always
  stepper.end_step_swap(a);  // a now holds A_{n−1}: overwritten below for every advanced DOF
  compute_accelerations<V>(T, e.eta, e.x0, e.dx, t, x, v, a.data(), wheel_load, w, seats,
                           e.rail_stride);
}

/// The fused step (file comment), the same numbers as step_separate_passes. chunk: rail nodes
/// and sleepers per chunk (≥ 1; fused_chunk_nodes<V>() in the step loop, small values in tests
/// to put chunk edges everywhere).
template <class V>
inline void step_fused(const ModelTables& T, const StepIrregularity& e, double t, V* x, V* v,
                       std::vector<V>& a_buffer, ZhaiStepper<V>& stepper, V* wheel_load,
                       const TrackRange& w, const SeatForces<V>& seats,
                       std::size_t chunk = fused_chunk_nodes<V>()) {
  const StateLayout& L = T.layout;
  const std::vector<std::size_t>& ballast_before = T.track.ballast_before;
  chunk = std::max<std::size_t>(1, chunk);
  stepper.begin_step_swap(a_buffer);  // history = A_n; a = A_{n−1}, then A_{n+1} DOF by DOF
  V* a = a_buffer.data();
  const auto advance = [&](std::size_t begin, std::size_t count) {
    stepper.advance_swapped(x, v, a, DofBlock{begin, count}, T.dt);
  };
  advance(L.vehicle.begin, L.vehicle.count);
  advance(L.modal.begin, L.modal.count);  // the deck (last) reads every mode
  vehicle_forces<V>(T, x, v, a);

  // Rail bending, chunk [c0, c1) of nodes after nodes up to c1 (its right neighbour) advanced.
  const std::size_t n_lo = w.r_lo / kRailDofsPerNode, n_hi = w.r_hi / kRailDofsPerNode;
  for (std::size_t r = 0; r < L.rails; ++r) {
    const std::size_t rb = L.rail_dof(r, 0);
    std::size_t advanced = n_lo;  // nodes [n_lo, advanced) are at t_{n+1}
    for (std::size_t c0 = n_lo; c0 < n_hi; c0 += chunk) {
      const std::size_t c1 = std::min(n_hi, c0 + chunk);
      const std::size_t upto = std::min(n_hi, c1 + 1);
      advance(rb + kRailDofsPerNode * advanced, kRailDofsPerNode * (upto - advanced));
      advanced = upto;
      TrackRange sub = w;
      sub.r_lo = kRailDofsPerNode * c0;
      sub.r_hi = kRailDofsPerNode * c1;
      rail_forces<V>(T, x, a, sub, rb);
    }
  }
  // Contact: every rail DOF of the window and every wheelset is at t_{n+1}.
  if (L.rails == 2) {
    contact_forces_two_rails<V>(T, e.eta, e.rail_stride, e.x0, e.dx, t, x, a, wheel_load);
  } else {
    contact_forces<V>(T, e.eta, e.x0, e.dx, t, x, a, wheel_load);
  }
  // Foundation, chunk [s0, s1) of sleepers after its sleepers (bounce, and roll with two rails)
  // and its ballast blocks plus the next one (the right block of its last shear pair) advanced.
  std::size_t b_advanced = w.b_lo;
  for (std::size_t s0 = w.s_lo; s0 < w.s_hi; s0 += chunk) {
    const std::size_t s1 = std::min(w.s_hi, s0 + chunk);
    const std::size_t b_upto = std::min(w.b_hi, ballast_before[s1] + 1);
    for (std::size_t r = 0; r < L.rails; ++r) {
      advance(L.sleepers.begin + r * L.n_sleepers + s0, s1 - s0);
      advance(L.ballast_block(r, b_advanced), b_upto - b_advanced);
    }
    b_advanced = b_upto;
    TrackRange sub = w;
    sub.s_lo = s0;
    sub.s_hi = s1;
    sub.b_lo = ballast_before[s0];
    sub.b_hi = ballast_before[s1];
    if (L.rails == 2) {
      foundation_forces_two_rails<V>(T, x, v, a, sub, seats);
    } else {
      foundation_forces<V>(T, x, v, a, sub, seats);
    }
  }
  // Deck: every mode and every bridge sleeper of the window is at t_{n+1}.
  if (L.rails == 2) {
    deck_forces_two_rails<V>(T, x, v, a, w, seats);
  } else {
    deck_forces<V>(T, x, v, a, w, seats);
  }
  stepper.end_step();
}

}  // namespace ttb::detail
