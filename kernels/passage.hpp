#pragma once
/// \file
/// The step loop of one train passage over the bridge (docs/model.md, docs/model.md), written
/// once over the value type V: `double` (one realisation) or `ttb::Batch` (one realisation per
/// lane). Zhai's explicit method (kernels/zhai.hpp) advances the whole state; accelerations
/// come from a lumped (diagonal) mass matrix. The loop allocates nothing, does no I/O, throws
/// nothing and never branches on lane data (ops::select); metrics are accumulated on the fly
/// (kernels/metrics.hpp) and lane health is checked every solver.health_check_interval steps.
/// Only the active track window (solver.active_track_margin_m, detail::active_track) of the
/// rail, sleepers and ballast is advanced each step; vehicle and bridge modes always are.
/// The loop is compiled once, in kernels/passage.cpp, for V = double and V = ttb::Batch
/// (explicit instantiation; `extern template` below): the unit a per-ISA or GPU build swaps.
///
/// Usage (one thread; the model is shared, the workspace is per thread):
/// ```
/// ttb::CoupledModel model(params, speed_m_s);
/// ttb::PassageWorkspace<ttb::Batch> ws(model);
/// std::vector<ttb::PassageMetrics> out(ttb::kLanes<ttb::Batch>);
/// ttb::simulate_passage(model, eta, eta_x0, eta_dx, ws, out);
/// ```

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "kernels/metrics.hpp"
#include "kernels/model.hpp"
#include "kernels/ops.hpp"
#include "kernels/seat_contact.hpp"
#include "kernels/zhai.hpp"

namespace ttb {

/// Optional time histories of ONE lane, every `every_steps` steps (set the two inputs, then
/// pass to simulate_passage, which sizes and fills the outputs before/while running).
struct HistoryRecorder {
  // ---- inputs ----
  int every_steps = 10;  ///< record interval, steps (≥ 1)
  std::size_t lane = 0;  ///< which lane of the batch, < kLanes<V>
  // ---- outputs (row-major: record × item) ----
  std::size_t n_records = 0, n_wheels = 0, n_cars = 0, n_spans = 0;
  std::vector<double> time_s;  ///< n_records, s
  /// n_wheels: one per wheelset (one rail) or two (model.rails = 2: left 2k, right 2k + 1)
  std::vector<double> wheel_x_m;              ///< n_records × n_wheels, wheel positions, m
  std::vector<double> wheel_load_N;           ///< n_records × n_wheels, raw Hertz force, N
  std::vector<double> wheel_load_filtered_N;  ///< same, low-passed as for the metric, N
  std::vector<double> carbody_acc_m_s2;       ///< n_records × n_cars, centre, raw, m/s² (down +)
  std::vector<double> deck_disp_m;            ///< n_records × n_spans, mid-span, m (down +)
  std::vector<double> deck_acc_m_s2;          ///< n_records × n_spans, mid-span, raw, m/s²
  std::vector<std::uint8_t> contact;          ///< n_records × n_wheels, 1 = in contact
};

/// Everything one passage writes, allocated once per model (reuse it for many passages).
template <class V>
class PassageWorkspace {
 public:
  explicit PassageWorkspace(const CoupledModel& model)
      : x(model.n_dof()),
        v(model.n_dof()),
        a(model.n_dof()),
        stepper(model.n_dof()),
        wheel_load(model.tables().layout.rails * model.n_wheels()),
        metrics(model),
        a_initial(model.n_dof()),
        seat_force(model.tables().layout.sleepers.count) {}

  std::vector<V> x, v, a;  ///< state (m, m/s, m/s²; rad… for pitch, modal units)
  ZhaiStepper<V> stepper;  ///< the integrator and its history (A_{n−1})
  /// Current Hertz force per wheel, N: one per wheelset (one rail), or 2 per wheelset with two
  /// rails (left 2k, right 2k + 1 of wheelset k).
  std::vector<V> wheel_load;
  MetricAccumulator<V> metrics;  ///< filters, peaks, Sperling records, lane health
  /// A at t = 0 (m/s², …): what a track DOF entering the active window starts from (its lanes
  /// zeroed where a lane has failed, as the health check zeroes a).
  std::vector<V> a_initial;
  /// Foundation force per sleeper (two rails: per rail seat r·n_sleepers + s) at the current
  /// step, N, compression positive (written for the active sleepers when simulate_passage is
  /// given a FoundationPreload).
  std::vector<V> seat_force;
  /// Two rails: the caller's per-sleeper FoundationPreload for the rail seats of both rails
  /// (r·n_sleepers + s), filled by simulate_passage.
  FoundationPreload rail_seats;
  /// How simulate_passage takes a step (kernels/passage_step.hpp); both forms give the same
  /// numbers bit for bit. The separate passes are the reference for tests and benchmarks.
  enum class StepForm { kFused, kSeparatePasses };
  StepForm step_form = StepForm::kFused;
  /// Rail nodes and sleepers per chunk of the fused step; 0: detail::fused_chunk_nodes<V>().
  std::size_t fused_chunk = 0;
};

/// Runs one passage of `model` for kLanes<V> realisations at once.
///
/// eta_lane_major: irregularity η (m, positive = rail LOWER, i.e. downward like the
/// displacements), eta[i * kLanes<V> + lane] at x_i = eta_x0 + i·eta_dx (m); it must cover
/// [model.irregularity_x_min(), model.irregularity_x_max()] (throws std::invalid_argument
/// before the loop otherwise — a caller bug, not a user error). η is random irregularity plus
/// settlement profile; it is faded in over solver.irregularity_ramp_m of travel. Two rails
/// (model.tables().layout.rails = 2): rail-major, eta[(r·points + i)·kLanes<V> + lane], r = 0
/// left, 1 right (CaseSetup::fill_eta_rails).
/// out: kLanes<V> metrics, one per lane (sized by the caller). history: optional, one lane.
/// seats: the static state of the settled track's rail seats (one entry per sleeper, the same
/// for every lane; kernels/seat_contact.hpp): with offsets, the ballast is compression-only
/// with the static gaps as initial state; the metrics then count sleeper impacts and the peak
/// seat force. nullptr: bonded ballast, those two metrics 0.
template <class V>
void simulate_passage(const CoupledModel& model, std::span<const double> eta_lane_major,
                      double eta_x0, double eta_dx, PassageWorkspace<V>& ws,
                      std::span<PassageMetrics> out, HistoryRecorder* history = nullptr,
                      const FoundationPreload* seats = nullptr);

extern template void simulate_passage<double>(const CoupledModel&, std::span<const double>, double,
                                              double, PassageWorkspace<double>&,
                                              std::span<PassageMetrics>, HistoryRecorder*,
                                              const FoundationPreload*);
extern template void simulate_passage<Batch>(const CoupledModel&, std::span<const double>, double,
                                             double, PassageWorkspace<Batch>&,
                                             std::span<PassageMetrics>, HistoryRecorder*,
                                             const FoundationPreload*);

}  // namespace ttb
