#pragma once
/// \file
/// Peak metrics accumulated during the step loop (docs/model.md "Metrics per run";
/// docs/model.md "Metrics"), over the counting window of ModelTables (steps
/// [window_begin, window_end)). Filters run from t = 0 so they are settled by the window.
///
/// - Wheel load reduction (P̄ − P_min)/P̄ per wheel, P̄ = static wheel load, P low-passed at
///   metrics.wheel_load_cutoff_hz (the filter acts on P − P̄ from a zero state, which equals
///   filtering P from its steady state P̄).
/// - With two modelled rails (rails = 2: loads P[2k] left and P[2k + 1] right of wheelset k,
///   the order of the two-rail contact kernel) the per-wheel measures run over all 2·n wheels,
///   and the GB 5599-85 wheelset rate ΔP/P̄ = (P_high − P_low)/(P_high + P_low)
///   (kernels/wheel_unloading.hpp) is peaked per wheelset from the low-passed loads
///   P̄ + LP(P − P̄) and from the raw loads. With one rail (one load per wheelset) the rate is
///   identically 0 and is not accumulated; that path keeps its operations unchanged.
/// - Carbody vertical acceleration at the car centre and above both bogie centres
///   (z̈_c ± l_c β̈_c), low-passed at metrics.carbody_acc_cutoff_hz, peak |·|.
/// - Sperling W (vertical) of the same three points, raw acceleration into a SperlingRecorder
///   (kernels/sperling.hpp: anti-alias low-pass, decimation to metrics.sperling_record_rate_hz)
///   during the window; after the run sperling_index_max_over_windows per record (windows of
///   metrics.sperling_window_s); the metric is the maximum over cars and points.
/// - Deck mid-span displacement w = Σ φ_j(L/2) q_j and acceleration Σ φ_j(L/2) q̈_j per span,
///   acceleration low-passed at SpanTables::acc_cutoff_hz (0 = raw), peak |·|.
/// - The same three peaks RAW (wheel load P − P̄, carbody and deck acceleration before their
///   low-pass), beside the filtered ones: the raw values see every frequency the model carries,
///   so they are the quantities a discretisation convergence check measures (docs/model.md).
/// - Contact loss: count of transitions from P > 0 to P = 0 (δ ≤ 0) inside the window and the
///   time spent without contact, both summed over the train's physical wheels (two per
///   wheelset; see "Counts" below).
/// - Rail seats (update_seats, when the passage has a FoundationPreload): the peak foundation
///   force F over the active sleepers, N, and, with unilateral ballast, the hanging-sleeper
///   impacts: at the seats that hang in the static state (gap > 0), the count of transitions
///   from open (F = 0) to contact (F > 0) inside the window, summed over the physical rail
///   seats (two per sleeper), and the peak F among them, N.
/// - Counts: contact losses and seat closures are counted per physical wheel and per physical
///   rail seat, whatever the rail count. With two rails each is modelled; with one rail the
///   modelled wheel stands for both wheels of its wheelset and the modelled seat for both rail
///   seats of its sleeper (the symmetric half of the track), so each of its events counts
///   twice and each of its out-of-contact times is added twice in a row, the order in which the
///   two-rail sum adds a left and a right wheel (2k, 2k + 1). Symmetric two-rail input
///   therefore gives the one-rail counts and duration bit for bit.
///
/// Lane health (docs/architecture.md, docs/model.md): check_health() flags lanes whose state is
/// non-finite or whose displacement from the static equilibrium the run starts from,
/// |x − x_static| (ModelTables::initial_x, or FoundationPreload::initial_x), exceeds
/// solver.displacement_bound_m on any physical DOF (modal coordinates: finiteness only), freezes
/// their metrics at the previous check (accumulators are rolled back with select) and parks the
/// lane at the initial state. The status reason names the DOF (dof_name), its value and the bound.
/// Nothing here throws or allocates after construction, except finish().

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "kernels/filters.hpp"
#include "kernels/model.hpp"
#include "kernels/ops.hpp"
#include "kernels/seat_contact.hpp"
#include "kernels/sperling.hpp"
#include "kernels/wheel_unloading.hpp"

namespace ttb {

template <class V>
class MetricAccumulator {
 public:
  /// The model's own rail count (modelled_rails, kernels/wheel_unloading.hpp) and static loads.
  explicit MetricAccumulator(const CoupledModel& model)
      : MetricAccumulator(model, modelled_rails(model.tables())) {}

  /// rails: modelled rails, 1 (one load per wheelset) or 2 (P[2k] left, P[2k + 1] right of
  /// wheelset k); n_wheels() = rails × the model's wheelsets. static_loads: P₀ of every wheel
  /// in that order (N, > 0); empty: each wheel gets its wheelset's static wheel load
  /// (ModelTables::wheel_static_load, the symmetric car's per-wheel share). Throws
  /// std::invalid_argument for another rail count or a static_loads of the wrong size.
  MetricAccumulator(const CoupledModel& model, std::size_t rails,
                    std::span<const double> static_loads = {}) {
    const ModelTables& T = model.tables();
    const MetricParams& m = T.metrics;
    if (rails != 1 && rails != 2)
      throw std::invalid_argument("MetricAccumulator: rails must be 1 or 2");
    rails_ = rails;
    n_wheels_ = rails * T.n_wheels;
    n_rated_wheelsets_ = rails == 2 ? T.n_wheels : 0;
    if (!static_loads.empty() && static_loads.size() != n_wheels_)
      throw std::invalid_argument("MetricAccumulator: static_loads.size() != rails x wheelsets");
    static_load_.resize(n_wheels_);
    wheel_car_.resize(n_wheels_);
    for (std::size_t w = 0; w < n_wheels_; ++w) {
      static_load_[w] = static_loads.empty() ? T.wheel_static_load[w / rails] : static_loads[w];
      wheel_car_[w] = T.wheel_car[w / rails];
    }
    n_cars_ = T.n_cars;
    n_spans_ = T.spans.size();
    wheel_lp_ = butterworth_lowpass(m.wheel_load_cutoff_hz, T.dt, m.filter_order);
    carbody_lp_ = butterworth_lowpass(m.carbody_acc_cutoff_hz, T.dt, m.filter_order);
    for (const SpanTables& s : T.spans)
      deck_lp_.push_back(butterworth_lowpass(s.acc_cutoff_hz, T.dt, m.filter_order));
    sperling_options_.window_s = m.sperling_window_s;
    sperling_options_.sample_rate_hz = m.sperling_record_rate_hz;
    const double window_s =
        static_cast<double>(T.window_end > T.window_begin ? T.window_end - T.window_begin : 0) *
        T.dt;
    capacity_ = SperlingRecorder<V>::capacity_for(window_s, T.dt, sperling_options_);
    records_.assign(kCarbodyPoints * n_cars_ * capacity_ * kLanes<V>, 0.0);
    for (std::size_t r = 0; r < kCarbodyPoints * n_cars_; ++r)
      recorders_.emplace_back(T.dt, sperling_options_, &records_[r * capacity_ * kLanes<V>],
                              capacity_);

    wheel_state_.resize(n_wheels_);
    carbody_state_.resize(kCarbodyPoints * n_cars_);
    deck_state_.resize(n_spans_);
    filtered_load_change_.resize(n_wheels_);
    in_contact_.resize(n_wheels_);
    seat_contact_.resize(T.layout.sleepers.count);
    seat_hanging_.resize(T.layout.sleepers.count);
    // Accumulators, all rolled back together on a lane failure:
    // per wheel: min ΔP, max ΔP, loss count, loss time, raw min ΔP; per rated wheelset (two
    // rails only): peak GB rate of the low-passed and of the raw loads; per car: peak centre,
    // peak bogie, raw peak of the three points; per span: peak |w|, peak |ẅ|, raw peak |ẅ|; the
    // track: hanging-sleeper impacts and their peak force, peak seat force.
    acc_.resize(track_slot(kTrackSlots));
    acc_ok_.resize(acc_.size());
    initial_x_ = T.initial_x;
  }

  /// Filtered P − P̄ of wheel k (N), for the history recorder.
  const V& filtered_load_change(std::size_t k) const { return filtered_load_change_[k]; }

  /// Wheel loads update() reads: rails() × the model's wheelsets.
  std::size_t n_wheels() const { return n_wheels_; }
  /// Modelled rails (1 or 2).
  std::size_t rails() const { return rails_; }
  /// Physical wheels (rail seats) one modelled wheel (seat) stands for: 2 with one rail (the
  /// symmetric half), 1 with two. The contact-loss and seat-closure counts use it.
  std::size_t sides_per_modelled() const { return rails_ == 1 ? 2 : 1; }
  /// P₀ of wheel w, N.
  double static_load(std::size_t w) const { return static_load_[w]; }

  /// 1 in the lanes still healthy at the last check_health, 0 in failed ones.
  const V& alive() const { return alive_; }

  /// Start of a passage (state x at t = 0; seats: as given to simulate_passage, or nullptr).
  void reset(const ModelTables& T, const V* /*x*/, const FoundationPreload* seats = nullptr) {
    unilateral_ = seats != nullptr && seats->unilateral();
    // The static state the passage starts from (the health check measures from it).
    const std::vector<double>& x_static =
        seats != nullptr && !seats->initial_x.empty() ? seats->initial_x : T.initial_x;
    if (initial_x_ != x_static) initial_x_ = x_static;
    // A seat starts in contact where its spring is compressed at x = 0 (F0 − k g > 0); it
    // hangs where the static gap is open (F0 − k g = −k g < 0).
    for (std::size_t s = 0; s < seat_contact_.size(); ++s) {
      seat_contact_[s] = V(!unilateral_ || seats->offset_n[s] > 0.0 ? 1.0 : 0.0);
      seat_hanging_[s] = unilateral_ && seats->offset_n[s] < 0.0 ? 1.0 : 0.0;
    }
    for (auto& s : wheel_state_) s = ButterworthState<V>{};
    for (auto& s : carbody_state_) s = ButterworthState<V>{};
    for (auto& s : deck_state_) s = ButterworthState<V>{};
    for (auto& f : filtered_load_change_) f = V(0.0);
    for (auto& c : in_contact_) c = V(1.0);
    for (std::size_t k = 0; k < n_wheels_; ++k) {
      acc_[wheel_slot(kMinLoadChange, k)] = V(0.0);     // min ΔP, N
      acc_[wheel_slot(kMaxLoadChange, k)] = V(0.0);     // max ΔP, N
      acc_[wheel_slot(kLossCount, k)] = V(0.0);         // contact-loss count
      acc_[wheel_slot(kLossTime, k)] = V(0.0);          // time without contact, s
      acc_[wheel_slot(kRawMinLoadChange, k)] = V(0.0);  // raw min ΔP, N
    }
    // Wheelset rates, cars, spans, track: peaks from 0 (a wheelset at rest has rate 0).
    for (std::size_t i = wheelset_slot(0, 0); i < acc_.size(); ++i) acc_[i] = V(0.0);
    acc_ok_ = acc_;
    alive_ = V(1.0);
    for (std::size_t r = 0; r < recorders_.size(); ++r)
      recorders_[r] = SperlingRecorder<V>(T.dt, sperling_options_,
                                          &records_[r * capacity_ * kLanes<V>], capacity_);
    for (std::size_t l = 0; l < kLanes<V>; ++l) {
      status_[l] = LaneStatus::kOk;
      fail_step_[l] = 0;
      fail_dof_[l] = 0;
      fail_value_[l] = 0.0;
    }
  }

  /// One step's metrics: state x, accelerations a, wheel loads P (N, n_wheels() of them, in
  /// the order of the constructor's `rails`) after step `step`.
  void update(const ModelTables& T, std::size_t step, const V* x, const V* a, const V* P) {
    const bool in_window = step >= T.window_begin && step < T.window_end;
    for (std::size_t k = 0; k < n_wheels_; ++k) {
      const V raw = P[k] - static_load_[k];
      const V y = wheel_state_[k].filter(raw, wheel_lp_);
      filtered_load_change_[k] = y;
      const V contact = ops::select(P[k] > V(0.0), V(1.0), V(0.0));
      if (in_window) {
        acc_[wheel_slot(kRawMinLoadChange, k)] =
            ops::min(acc_[wheel_slot(kRawMinLoadChange, k)], raw);
        acc_[wheel_slot(kMinLoadChange, k)] = ops::min(acc_[wheel_slot(kMinLoadChange, k)], y);
        acc_[wheel_slot(kMaxLoadChange, k)] = ops::max(acc_[wheel_slot(kMaxLoadChange, k)], y);
        // A loss starts where the previous step was in contact and this one is not.
        acc_[wheel_slot(kLossCount, k)] =
            acc_[wheel_slot(kLossCount, k)] + in_contact_[k] * (1.0 - contact);
        acc_[wheel_slot(kLossTime, k)] = acc_[wheel_slot(kLossTime, k)] + (1.0 - contact) * T.dt;
      }
      in_contact_[k] = contact;
    }
    if (in_window) {
      // GB 5599-85 rate per wheelset (two rails; n_rated_wheelsets_ = 0 with one): from the
      // low-passed loads P̄ + LP(P − P̄) and from the raw loads.
      for (std::size_t k = 0; k < n_rated_wheelsets_; ++k) {
        const std::size_t l = 2 * k, r = 2 * k + 1;
        const V filtered = wheelset_unloading_rate(V(static_load_[l]) + filtered_load_change_[l],
                                                   V(static_load_[r]) + filtered_load_change_[r]);
        V& peak = acc_[wheelset_slot(kWheelsetRate, k)];
        peak = ops::max(peak, filtered);
        V& raw_peak = acc_[wheelset_slot(kRawWheelsetRate, k)];
        raw_peak = ops::max(raw_peak, wheelset_unloading_rate(P[l], P[r]));
      }
    }
    for (std::size_t c = 0; c < n_cars_; ++c) {
      const V zc = a[T.layout.car_dof(c, kCarbodyBounce)];
      const V bc = a[T.layout.car_dof(c, kCarbodyPitch)];
      const double lc = T.cars[c].half_bogie_distance;
      const V pts[kCarbodyPoints] = {zc, zc + bc * lc, zc - bc * lc};
      for (std::size_t p = 0; p < kCarbodyPoints; ++p) {
        const V y = carbody_state_[kCarbodyPoints * c + p].filter(pts[p], carbody_lp_);
        if (in_window) {
          V& peak = acc_[car_slot(p == 0 ? kCentrePeak : kBogiePeak, c)];
          peak = ops::max(peak, ops::abs(y));
          V& raw_peak = acc_[car_slot(kRawPeak, c)];
          raw_peak = ops::max(raw_peak, ops::abs(pts[p]));
          recorders_[kCarbodyPoints * c + p].push(pts[p]);
        }
      }
    }
    for (std::size_t s = 0; s < n_spans_; ++s) {
      const SpanTables& sp = T.spans[s];
      V w(0.0), acc(0.0);
      for (int j = 0; j < sp.n_modes; ++j) {
        w = w + x[sp.mode_begin + j] * sp.phi_mid[j];
        acc = acc + a[sp.mode_begin + j] * sp.phi_mid[j];
      }
      const V acc_raw = acc;
      acc = deck_state_[s].filter(acc, deck_lp_[s]);
      if (in_window) {
        V& pw = acc_[span_slot(kDispPeak, s)];
        V& pa = acc_[span_slot(kAccPeak, s)];
        V& pr = acc_[span_slot(kRawAccPeak, s)];
        pw = ops::max(pw, ops::abs(w));
        pa = ops::max(pa, ops::abs(acc));
        pr = ops::max(pr, ops::abs(acc_raw));
      }
    }
  }

  /// The rail seats after step `step`: total foundation force F (N) of sleepers [s_lo, s_hi)
  /// (the active window; the others were not advanced).
  void update_seats(const ModelTables& T, std::size_t step, const V* seat_force, std::size_t s_lo,
                    std::size_t s_hi) {
    const bool in_window = step >= T.window_begin && step < T.window_end;
    V& impacts = acc_[track_slot(kHangingImpacts)];
    V& peak_hanging = acc_[track_slot(kHangingSeatForce)];
    V& peak = acc_[track_slot(kPeakSeatForce)];
    for (std::size_t s = s_lo; s < s_hi; ++s) {
      const V F = seat_force[s];
      if (in_window) peak = ops::max(peak, F);
      if (!unilateral_) continue;  // set-up data: a bonded seat has no gap to close
      const V contact = ops::select(F > V(0.0), V(1.0), V(0.0));
      const double hanging = seat_hanging_[s];  // set-up data, 0 or 1
      if (in_window) {
        impacts = impacts + (1.0 - seat_contact_[s]) * contact * hanging;
        peak_hanging = ops::max(peak_hanging, F * hanging);
      }
      seat_contact_[s] = contact;
    }
  }

  /// Lane health after step `step`: see the file comment. Parks failed lanes.
  void check_health(const ModelTables& T, std::size_t step, V* x, V* v, V* a, V* ap) {
    V non_finite(0.0), out_of_bounds(0.0);
    const V bound(T.displacement_bound);
    const std::size_t n_physical = T.layout.modal.begin;  // modal coordinates are not lengths
    for (std::size_t i = 0; i < T.layout.n_dof; ++i) {
      non_finite = ops::max(non_finite, ops::select(ops::isfinite(x[i]), V(0.0), V(1.0)));
      non_finite = ops::max(non_finite, ops::select(ops::isfinite(v[i]), V(0.0), V(1.0)));
    }
    for (std::size_t i = 0; i < n_physical; ++i) {
      const V deviation = ops::abs(x[i] - V(initial_x_[i]));  // |x − x_static|, m (rad: pitch)
      out_of_bounds = ops::max(out_of_bounds, ops::select(deviation > bound, V(1.0), V(0.0)));
    }
    for (std::size_t l = 0; l < kLanes<V>; ++l) {
      if (status_[l] != LaneStatus::kOk) continue;
      if (ops::lane(non_finite, l) > 0.5) {
        status_[l] = LaneStatus::kNonFinite;
        fail_step_[l] = step;
        locate_failure(T, l, x, v, false);
      } else if (ops::lane(out_of_bounds, l) > 0.5) {
        status_[l] = LaneStatus::kOutOfBounds;
        fail_step_[l] = step;
        locate_failure(T, l, x, v, true);
      }
    }
    alignas(64) double alive[kLanes<V>];
    for (std::size_t l = 0; l < kLanes<V>; ++l)
      alive[l] = status_[l] == LaneStatus::kOk ? 1.0 : 0.0;
    alive_ = ops::load<V>(alive);
    const auto ok = alive_ > V(0.5);
    for (std::size_t i = 0; i < acc_.size(); ++i) {
      acc_[i] = ops::select(ok, acc_[i], acc_ok_[i]);
      acc_ok_[i] = acc_[i];
    }
    for (std::size_t i = 0; i < T.layout.n_dof; ++i) {
      x[i] = ops::select(ok, x[i], V(initial_x_[i]));
      v[i] = ops::select(ok, v[i], V(0.0));
      a[i] = ops::select(ok, a[i], V(0.0));
      ap[i] = ops::select(ok, ap[i], V(0.0));
    }
  }

  /// Writes the metrics of every lane (allocates the per-car/per-span vectors).
  void finish(const ModelTables& T, std::span<PassageMetrics> out) {
    for (std::size_t l = 0; l < kLanes<V>; ++l) {
      PassageMetrics& m = out[l];
      m = PassageMetrics{};
      m.wheel_load_reduction_per_car.assign(n_cars_, 0.0);
      double pmin = 0.0, pmax = 0.0;
      bool first = true;
      for (std::size_t k = 0; k < n_wheels_; ++k) {
        const double Pbar = static_load_[k];
        const double dmin = ops::lane(acc_[wheel_slot(kMinLoadChange, k)], l),
                     dmax = ops::lane(acc_[wheel_slot(kMaxLoadChange, k)], l);
        const double r = -dmin / Pbar;
        const std::size_t c = wheel_car_[k];
        m.wheel_load_reduction_per_car[c] = std::max(m.wheel_load_reduction_per_car[c], r);
        m.wheel_load_reduction = std::max(m.wheel_load_reduction, r);
        m.wheel_load_reduction_raw =
            std::max(m.wheel_load_reduction_raw,
                     -ops::lane(acc_[wheel_slot(kRawMinLoadChange, k)], l) / Pbar);
        if (first || Pbar + dmin < pmin) pmin = Pbar + dmin;
        if (first || Pbar + dmax > pmax) pmax = Pbar + dmax;
        first = false;
        // Per physical wheel ("Counts" in the file comment): a one-rail wheel is two.
        const int count =
            static_cast<int>(std::lround(ops::lane(acc_[wheel_slot(kLossCount, k)], l)));
        const double time_out = ops::lane(acc_[wheel_slot(kLossTime, k)], l);
        for (std::size_t side = 0; side < sides_per_modelled(); ++side) {
          m.contact_loss_count += count;
          m.contact_loss_duration_s += time_out;
        }
      }
      m.min_wheel_load_N = pmin;
      m.max_wheel_load_N = pmax;
      if (rails_ == 2) m.wheelset_unloading_per_car.assign(n_cars_, 0.0);
      for (std::size_t k = 0; k < n_rated_wheelsets_; ++k) {
        const double rate = ops::lane(acc_[wheelset_slot(kWheelsetRate, k)], l);
        const std::size_t c = wheel_car_[2 * k];
        m.wheelset_unloading_per_car[c] = std::max(m.wheelset_unloading_per_car[c], rate);
        m.wheelset_unloading = std::max(m.wheelset_unloading, rate);
        m.wheelset_unloading_raw = std::max(m.wheelset_unloading_raw,
                                            ops::lane(acc_[wheelset_slot(kRawWheelsetRate, k)], l));
      }
      m.hanging_sleeper_impacts =
          static_cast<int>(sides_per_modelled()) *
          static_cast<int>(std::lround(ops::lane(acc_[track_slot(kHangingImpacts)], l)));
      m.hanging_seat_force_N = ops::lane(acc_[track_slot(kHangingSeatForce)], l);
      m.peak_seat_force_N = ops::lane(acc_[track_slot(kPeakSeatForce)], l);
      for (std::size_t c = 0; c < n_cars_; ++c) {
        m.carbody_acc_centre_m_s2 =
            std::max(m.carbody_acc_centre_m_s2, ops::lane(acc_[car_slot(kCentrePeak, c)], l));
        m.carbody_acc_bogie_m_s2 =
            std::max(m.carbody_acc_bogie_m_s2, ops::lane(acc_[car_slot(kBogiePeak, c)], l));
        m.carbody_acc_raw_m_s2 =
            std::max(m.carbody_acc_raw_m_s2, ops::lane(acc_[car_slot(kRawPeak, c)], l));
      }
      m.carbody_acc_m_s2 = std::max(m.carbody_acc_centre_m_s2, m.carbody_acc_bogie_m_s2);
      m.deck_disp_mm_per_span.assign(n_spans_, 0.0);
      m.deck_acc_m_s2_per_span.assign(n_spans_, 0.0);
      for (std::size_t s = 0; s < n_spans_; ++s) {
        const double w = ops::lane(acc_[span_slot(kDispPeak, s)], l);
        const double aa = ops::lane(acc_[span_slot(kAccPeak, s)], l);
        m.deck_disp_mm_per_span[s] = 1e3 * w;
        m.deck_acc_m_s2_per_span[s] = aa;
        m.deck_disp_mm = std::max(m.deck_disp_mm, 1e3 * w);
        m.deck_acc_m_s2 = std::max(m.deck_acc_m_s2, aa);
        m.deck_acc_raw_m_s2 =
            std::max(m.deck_acc_raw_m_s2, ops::lane(acc_[span_slot(kRawAccPeak, s)], l));
        m.deck_deflection_to_span = std::max(m.deck_deflection_to_span, w / T.spans[s].length);
      }
      m.status = status_[l];
      if (status_[l] == LaneStatus::kOk) {
        m.sperling = 0.0;
        for (const SperlingRecorder<V>& rec : recorders_) {
          const double W =
              sperling_index_max_over_windows(rec.lane_record(l), rec.effective_options());
          m.sperling = std::max(m.sperling, W);
        }
      } else {
        // The record past the failure is not physics; a Sperling value of part of the window
        // would look complete, so none is given.
        m.sperling = std::nan("");
        const double t_fail = static_cast<double>(fail_step_[l]) * T.dt;
        const std::size_t i = fail_dof_[l];
        const std::string where =
            dof_name(T.layout, i) + " (state index " + std::to_string(i) + ")";
        if (status_[l] == LaneStatus::kNonFinite) {
          m.status_reason = "non-finite state at " + where;
        } else {
          const DofBlock& veh = T.layout.vehicle;
          const bool pitch =
              i >= veh.begin && i < veh.end() && is_pitch_dof((i - veh.begin) % kDofsPerCar);
          m.status_reason =
              "displacement from static equilibrium x - x_static = " + format_g(fail_value_[l]) +
              (pitch ? " rad" : " m") + " at " + where +
              " beyond solver.displacement_bound_m = " + format_g(T.displacement_bound) + " m";
        }
        m.status_reason += ", detected at t = " + std::to_string(t_fail) +
                           " s; metrics frozen at the previous health check";
      }
    }
  }

 private:
  // printf's "%.6g" without <cstdio> (kernels do no I/O): shortest general form, 6 digits.
  static std::string format_g(double value) {
    char buf[32];
    const auto [end, ec] =
        std::to_chars(buf, buf + sizeof buf, value, std::chars_format::general, 6);
    return ec == std::errc() ? std::string(buf, end) : std::string("?");
  }
  // Cold path, once per failed lane: the DOF that failed lane l, for the status reason. For a
  // bound failure the physical DOF of largest |x − x_static| and its signed x − x_static (m or
  // rad); for a non-finite state the first DOF whose x or v is not finite.
  void locate_failure(const ModelTables& T, std::size_t l, const V* x, const V* v,
                      bool bound_failure) {
    fail_dof_[l] = 0;
    fail_value_[l] = 0.0;
    if (bound_failure) {
      double worst = -1.0;
      for (std::size_t i = 0; i < T.layout.modal.begin; ++i) {
        const double d = ops::lane(x[i], l) - initial_x_[i];
        if (std::fabs(d) > worst) {
          worst = std::fabs(d);
          fail_dof_[l] = i;
          fail_value_[l] = d;
        }
      }
      return;
    }
    for (std::size_t i = 0; i < T.layout.n_dof; ++i) {
      if (!std::isfinite(ops::lane(x[i], l)) || !std::isfinite(ops::lane(v[i], l))) {
        fail_dof_[l] = i;
        return;
      }
    }
  }
  // Carbody points that are filtered, recorded and peaked: centre, over the front and the rear
  // bogie centre.
  static constexpr std::size_t kCarbodyPoints = 1 + kBogiesPerCar;
  // Accumulator slots, in acc_ order: per wheel, per rated wheelset, per car, per span, track.
  enum WheelSlot : std::size_t {
    kMinLoadChange,
    kMaxLoadChange,
    kLossCount,
    kLossTime,
    kRawMinLoadChange,
    kWheelSlots
  };
  enum WheelsetSlot : std::size_t { kWheelsetRate, kRawWheelsetRate, kWheelsetSlots };
  enum CarSlot : std::size_t { kCentrePeak, kBogiePeak, kRawPeak, kCarSlots };
  enum SpanSlot : std::size_t { kDispPeak, kAccPeak, kRawAccPeak, kSpanPeaks };
  enum TrackSlot : std::size_t { kHangingImpacts, kHangingSeatForce, kPeakSeatForce, kTrackSlots };
  std::size_t wheel_slot(std::size_t slot, std::size_t k) const { return slot * n_wheels_ + k; }
  std::size_t wheelset_slot(std::size_t slot, std::size_t k) const {
    return kWheelSlots * n_wheels_ + slot * n_rated_wheelsets_ + k;
  }
  std::size_t car_slot(std::size_t slot, std::size_t c) const {
    return wheelset_slot(kWheelsetSlots, 0) + slot * n_cars_ + c;
  }
  std::size_t span_slot(std::size_t slot, std::size_t s) const {
    return car_slot(kCarSlots, 0) + slot * n_spans_ + s;
  }
  std::size_t track_slot(std::size_t slot) const { return span_slot(kSpanPeaks, 0) + slot; }
  std::size_t rails_ = 1;              // modelled rails (1 or 2)
  std::size_t n_wheels_ = 0;           // wheel loads per update: rails_ × wheelsets
  std::size_t n_rated_wheelsets_ = 0;  // wheelsets with a GB rate: the wheelsets if rails_ = 2
  std::size_t n_cars_ = 0, n_spans_ = 0;
  std::vector<double> static_load_;     // P₀ per wheel, N
  std::vector<std::size_t> wheel_car_;  // car of each wheel
  bool unilateral_ = false;             // the passage's ballast is compression-only
  std::vector<V> seat_contact_;         // per sleeper: 1 in contact at the last update, else 0
  std::vector<double> seat_hanging_;    // per sleeper: 1 where the static gap is open, else 0
  ButterworthLowPass wheel_lp_, carbody_lp_;
  std::vector<ButterworthLowPass> deck_lp_;
  SperlingOptions sperling_options_;
  std::size_t capacity_ = 0;                    // Sperling samples per lane and signal
  std::vector<SperlingRecorder<V>> recorders_;  // (car, point)
  std::vector<ButterworthState<V>> wheel_state_, carbody_state_, deck_state_;
  std::vector<V> filtered_load_change_, in_contact_;
  std::vector<V> acc_, acc_ok_;
  std::vector<double> records_;  // signal × lane × sample (SperlingRecorder layout)
  std::vector<double> initial_x_;
  V alive_ = V(1.0);
  LaneStatus status_[kLanes<V>] = {};
  std::size_t fail_step_[kLanes<V>] = {};
  std::size_t fail_dof_[kLanes<V>] = {};  // state index that failed the lane (locate_failure)
  double fail_value_[kLanes<V>] = {};     // its x − x_static at the failure, m (rad: pitch)
};

}  // namespace ttb
