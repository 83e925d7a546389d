// The step loop of one passage (kernels/passage.hpp), explicitly instantiated for V = double and
// V = ttb::Batch. A per-ISA or GPU build replaces this translation unit.
#include "kernels/passage.hpp"

#include <algorithm>
#include <cassert>
#include <stdexcept>

#include "kernels/coupled_forces.hpp"
#include "kernels/passage_step.hpp"

namespace ttb {
namespace {

// Caller bugs, found before the loop (std::invalid_argument).
template <class V>
void check_passage_inputs(const ModelTables& T, std::span<const double> eta, double eta_x0,
                          double eta_dx, const PassageWorkspace<V>& ws,
                          std::span<PassageMetrics> out, const HistoryRecorder* history,
                          const FoundationPreload* seats) {
  constexpr std::size_t L = kLanes<V>;
  if (seats != nullptr) {  // one entry per sleeper: with two rails both rails' seats share it
    const std::size_t n = T.layout.n_sleepers;
    if (seats->preload_n.size() != n || (seats->unilateral() && seats->offset_n.size() != n))
      throw std::invalid_argument("simulate_passage: seat preload sizes != sleeper count");
    if (!seats->initial_x.empty() && seats->initial_x.size() != T.layout.n_dof)
      throw std::invalid_argument("simulate_passage: seat initial state size != state size");
  }
  if (out.size() < L) throw std::invalid_argument("simulate_passage: out.size() < kLanes<V>");
  const std::size_t per_point = L * T.layout.rails;  // rail-major with two rails
  if (!(eta_dx > 0.0) || eta.size() % per_point != 0 || eta.size() < 2 * per_point)
    throw std::invalid_argument("simulate_passage: bad irregularity array");
  const std::size_t n_eta = eta.size() / per_point;
  if (eta_x0 > T.eta_x_min || eta_x0 + static_cast<double>(n_eta - 1) * eta_dx < T.eta_x_max)
    throw std::invalid_argument("simulate_passage: irregularity does not cover the run");
  if (ws.x.size() != T.layout.n_dof)
    throw std::invalid_argument("simulate_passage: foreign workspace");
  if (history != nullptr && history->lane >= L)
    throw std::invalid_argument("simulate_passage: history->lane >= kLanes<V>");
}

// Sizes the recorder's outputs (allocation happens here, before the loop); returns the record
// interval in steps.
std::size_t size_history(const ModelTables& T, HistoryRecorder& h) {
  const std::size_t every = static_cast<std::size_t>(std::max(1, h.every_steps));
  h.n_records = T.steps / every + 1;
  h.n_wheels = T.layout.rails * T.n_wheels;  // two rails: left 2k, right 2k + 1
  h.n_cars = T.n_cars;
  h.n_spans = T.spans.size();
  h.time_s.assign(h.n_records, 0.0);
  h.wheel_x_m.assign(h.n_records * h.n_wheels, 0.0);
  h.wheel_load_N.assign(h.n_records * h.n_wheels, 0.0);
  h.wheel_load_filtered_N.assign(h.n_records * h.n_wheels, 0.0);
  h.carbody_acc_m_s2.assign(h.n_records * h.n_cars, 0.0);
  h.deck_disp_m.assign(h.n_records * h.n_spans, 0.0);
  h.deck_acc_m_s2.assign(h.n_records * h.n_spans, 0.0);
  h.contact.assign(h.n_records * h.n_wheels, 0);
  return every;
}

// Record r of the recorder's lane at time t (s).
template <class V>
void record_history(const ModelTables& T, const PassageWorkspace<V>& ws, std::size_t r, double t,
                    HistoryRecorder& h) {
  const std::size_t ln = h.lane;
  const V* x = ws.x.data();
  const V* a = ws.a.data();
  h.time_s[r] = t;
  const std::size_t nw = h.n_wheels, rails = T.layout.rails;
  for (std::size_t k = 0; k < nw; ++k) {  // wheel k of wheelset k / rails
    h.wheel_x_m[r * nw + k] = T.wheel_x0[k / rails] + T.speed * t;
    const double P = ops::lane(ws.wheel_load[k], ln);
    h.wheel_load_N[r * nw + k] = P;
    h.wheel_load_filtered_N[r * nw + k] =
        T.wheel_static_load[k / rails] + ops::lane(ws.metrics.filtered_load_change(k), ln);
    h.contact[r * nw + k] = P > 0.0 ? 1 : 0;
  }
  for (std::size_t c = 0; c < T.n_cars; ++c)
    h.carbody_acc_m_s2[r * T.n_cars + c] = ops::lane(a[T.layout.car_dof(c, kCarbodyBounce)], ln);
  for (std::size_t s = 0; s < T.spans.size(); ++s) {
    const SpanTables& sp = T.spans[s];
    double w = 0.0, acc = 0.0;
    for (int j = 0; j < sp.n_modes; ++j) {
      w += sp.phi_mid[j] * ops::lane(x[sp.mode_begin + j], ln);
      acc += sp.phi_mid[j] * ops::lane(a[sp.mode_begin + j], ln);
    }
    h.deck_disp_m[r * h.n_spans + s] = w;
    h.deck_acc_m_s2[r * h.n_spans + s] = acc;
  }
}

}  // namespace

template <class V>
void simulate_passage(const CoupledModel& model, std::span<const double> eta_lane_major,
                      double eta_x0, double eta_dx, PassageWorkspace<V>& ws,
                      std::span<PassageMetrics> out, HistoryRecorder* history,
                      const FoundationPreload* seats) {
  const ModelTables& T = model.tables();
  const StateLayout& L = T.layout;
  check_passage_inputs(T, eta_lane_major, eta_x0, eta_dx, ws, out, history, seats);
  detail::SeatForces<V> seat_law;  // all null: bonded ballast
  if (seats != nullptr && L.rails == 2) {
    // The rail seats r·n_sleepers + s of both rails: the same settled static state under both
    // (the settlement profile is the same on both rails). ws.rail_seats has its capacity after
    // the first passage of a workspace.
    const std::size_t n = L.n_sleepers;
    ws.rail_seats.preload_n.resize(2 * n);
    ws.rail_seats.offset_n.resize(seats->unilateral() ? 2 * n : 0);
    for (std::size_t r = 0; r < 2; ++r) {
      std::copy(seats->preload_n.begin(), seats->preload_n.end(),
                ws.rail_seats.preload_n.begin() + static_cast<std::ptrdiff_t>(r * n));
      if (seats->unilateral())
        std::copy(seats->offset_n.begin(), seats->offset_n.end(),
                  ws.rail_seats.offset_n.begin() + static_cast<std::ptrdiff_t>(r * n));
    }
    ws.rail_seats.initial_x = seats->initial_x;  // the two-rail state (CaseSetup), or empty
    seats = &ws.rail_seats;
  }
  if (seats != nullptr) {
    seat_law.preload = seats->preload_n.data();
    seat_law.offset = seats->unilateral() ? seats->offset_n.data() : nullptr;
    seat_law.total = ws.seat_force.data();
  }
  // Rail r's η starts at eta + r·eta_stride (two rails, rail-major).
  const std::size_t eta_stride = eta_lane_major.size() / L.rails;
  const detail::StepIrregularity irr{eta_lane_major.data(), eta_x0, eta_dx, eta_stride};
  V* x = ws.x.data();
  V* v = ws.v.data();
  ZhaiStepper<V>& stepper = ws.stepper;
  V* P = ws.wheel_load.data();
  const double* eta = eta_lane_major.data();
  const std::size_t rec_every = history != nullptr ? size_history(T, *history) : 0;
  auto record = [&](std::size_t step, double t) {
    if (history != nullptr && step % rec_every == 0)
      record_history(T, ws, step / rec_every, t, *history);
  };

  // Initial state: the static equilibrium on smooth track, at rest (over compression-only
  // ballast, the one under that law: FoundationPreload::initial_x).
  const std::vector<double>& x_static =
      seats != nullptr && !seats->initial_x.empty() ? seats->initial_x : T.initial_x;
  for (std::size_t i = 0; i < L.n_dof; ++i) {
    x[i] = V(x_static[i]);
    v[i] = V(0.0);
  }
  stepper.start();
  detail::compute_accelerations<V>(T, eta, eta_x0, eta_dx, 0.0, x, v, ws.a.data(), P, seat_law,
                                   eta_stride);
  std::copy(ws.a.begin(), ws.a.end(), ws.a_initial.begin());
  ws.metrics.reset(T, x, seats);
  ws.metrics.update(T, 0, x, ws.a.data(), P);
  if (seats != nullptr) ws.metrics.update_seats(T, 0, ws.seat_force.data(), 0, L.sleepers.count);
  record(0, 0.0);

  // A_n and A_{n−1} live in two buffers that exchange roles every step (end_step_swap), so no
  // copy of A_n is made. A track DOF that enters the window was never advanced: it must start
  // from a = A(t = 0) and A_{−1} = 0, as with one buffer and a history untouched outside the
  // window; the swaps leave other values there, so both are restored on entry. Window ends
  // only move forward (detail::active_track), so entry happens at the upper ends only.
  auto restore_entering = [&](std::size_t begin, std::size_t lo, std::size_t hi) {
    V* a = ws.a.data();
    V* ap = stepper.a_prev();
    for (std::size_t i = begin + lo; i < begin + hi; ++i) {
      a[i] = ws.a_initial[i];
      ap[i] = V(0.0);
    }
  };
  detail::TrackRange entered = detail::active_track(T, T.dt);  // advanced from step 1 on
  const std::size_t chunk = ws.fused_chunk > 0 ? ws.fused_chunk : detail::fused_chunk_nodes<V>();
  const std::size_t health_every = static_cast<std::size_t>(std::max(1, T.health_interval));
  for (std::size_t step = 1; step <= T.steps; ++step) {
    const double t = static_cast<double>(step) * T.dt;
    // The same window for the update to t and the forces at t.
    const detail::TrackRange w = detail::active_track(T, t);
    assert(w.r_lo >= entered.r_lo && w.s_lo >= entered.s_lo && w.b_lo >= entered.b_lo);
    for (std::size_t r = 0; r < L.rails; ++r) {  // two rails: each rail, sleeper roll
      restore_entering(L.rail_dof(r, 0), std::max(entered.r_hi, w.r_lo), w.r_hi);
      restore_entering(L.sleepers.begin + r * L.n_sleepers, std::max(entered.s_hi, w.s_lo), w.s_hi);
      restore_entering(L.ballast_block(r, 0), std::max(entered.b_hi, w.b_lo), w.b_hi);
    }
    entered.r_hi = std::max(entered.r_hi, w.r_hi);
    entered.s_hi = std::max(entered.s_hi, w.s_hi);
    entered.b_hi = std::max(entered.b_hi, w.b_hi);
    entered.r_lo = w.r_lo;
    entered.s_lo = w.s_lo;
    entered.b_lo = w.b_lo;
    // Zhai's update and the forces at t, fused chunk by chunk over the track (kernels/
    // passage_step.hpp: the numbers of the separate passes, bit for bit); ws.a then holds A_{n+1}
    // and the stepper's history A_n.
    if (ws.step_form == PassageWorkspace<V>::StepForm::kSeparatePasses) {
      detail::step_separate_passes<V>(T, irr, t, x, v, ws.a, stepper, P, w, seat_law);
    } else {
      detail::step_fused<V>(T, irr, t, x, v, ws.a, stepper, P, w, seat_law, chunk);
    }
    V* a_new = ws.a.data();
    ws.metrics.update(T, step, x, a_new, P);
    for (std::size_t r = 0; seats != nullptr && r < L.rails; ++r)  // rail seats r·n + s
      ws.metrics.update_seats(T, step, ws.seat_force.data(), r * L.n_sleepers + w.s_lo,
                              r * L.n_sleepers + w.s_hi);
    record(step, t);
    if (step % health_every == 0 || step == T.steps) {
      ws.metrics.check_health(T, step, x, v, a_new, stepper.a_prev());
      const auto alive = ws.metrics.alive() > V(0.5);
      for (V& ai : ws.a_initial) ai = ops::select(alive, ai, V(0.0));
    }
  }
  ws.metrics.finish(T, out);
}

template void simulate_passage<double>(const CoupledModel&, std::span<const double>, double, double,
                                       PassageWorkspace<double>&, std::span<PassageMetrics>,
                                       HistoryRecorder*, const FoundationPreload*);
template void simulate_passage<Batch>(const CoupledModel&, std::span<const double>, double, double,
                                      PassageWorkspace<Batch>&, std::span<PassageMetrics>,
                                      HistoryRecorder*, const FoundationPreload*);

}  // namespace ttb
