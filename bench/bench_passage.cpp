// Realisation-steps per second of one coupled passage (docs/performance.md), one thread:
// the same kernel for double (one realisation) and ttb::Batch (kLanes realisations at once).
// The ratio Batch/double is the SIMD speed-up (target: close to the lane count).
// Case: the classic bridge (9 × 40 m) and the default 6-car Pioneer consist at 200 km/h,
// one whole passage per iteration, with the default active track window and the whole track.
// Quick mode (--short, or TTB_BENCH_QUICK=1 as set by
// bench/run --quick): a 2-car train on 2 spans. Prints realisation-steps/s as "rs_per_s".
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench/common.hpp"
#include "kernels/coupled_forces.hpp"
#include "kernels/passage.hpp"
#include "kernels/settlement.hpp"

namespace {

using ttb_bench::bench_params;

// The seats of the unsettled track under dead weight, compression-only (settlement.model =
// "unilateral", kernels/seat_contact.hpp); empty offsets: bonded.
ttb::FoundationPreload dead_weight_seats(const ttb::CoupledModel& model, bool unilateral) {
  const ttb::ModelParams p = bench_params(-1);
  ttb::irregularity::SettlementOptions o;
  o.model = ttb::irregularity::SupportModel::kUnilateral;
  const std::vector<ttb::SupportSettlement> none = {{0, 0.0}};
  const auto profile = ttb::irregularity::solve_settlement(
      p.bridge, p.track, ttb::irregularity::model_sleepers(model.tables()), none, o);
  ttb::FoundationPreload seats;
  seats.preload_n = profile.seat_force();
  if (unilateral) seats.offset_n = profile.seat_force();  // no gap: F0 − k·0
  return seats;
}

// Arg of BM_Passage: active track margin, m (-1 = the default, 0 = whole track); of
// BM_PassageSeats: 0 = bonded ballast with seat forces reported, 1 = compression-only ballast;
// of BM_PassageRails: model.rails.
// seats: -1 no seat data (bonded, no seat metrics), 0 bonded with seat forces, 1 unilateral.
// rails: model.rails (2: the right rail gets the left one's profile minus a 0.5 mm cross-level
// of 13 m wavelength).
// fused: the step form (kernels/passage_step.hpp): true the fused sweep (the default), false the
// separate passes of the loop as first written (the same numbers).
template <class V>
void run_passages(benchmark::State& state, double margin, int seats_mode, int rails = 1,
                  bool fused = true) {
  constexpr std::size_t L = ttb::kLanes<V>;
  ttb::ModelParams params = bench_params(margin);
  params.rails = rails;
  const ttb::CoupledModel model(params, 200.0 / 3.6);
  const double x0 = model.irregularity_x_min(), dx = 0.25;
  const std::size_t n = static_cast<std::size_t>((model.irregularity_x_max() - x0) / dx) + 2;
  std::vector<double> eta(static_cast<std::size_t>(rails) * n * L);
  for (std::size_t r = 0; r < static_cast<std::size_t>(rails); ++r)
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t l = 0; l < L; ++l) {
        const double x = x0 + static_cast<double>(i) * dx;
        eta[(r * n + i) * L + l] =
            1e-3 * (std::sin(2 * M_PI * x / 7.0 + static_cast<double>(l)) +
                    std::sin(2 * M_PI * x / 31.0 + 2.0 * static_cast<double>(l))) -
            (r == 1 ? 0.5e-3 * std::sin(2 * M_PI * x / 13.0) : 0.0);
      }
  ttb::PassageWorkspace<V> ws(model);
  using Form = typename ttb::PassageWorkspace<V>::StepForm;
  ws.step_form = fused ? Form::kFused : Form::kSeparatePasses;
  std::vector<ttb::PassageMetrics> out(L);
  const bool with_seats = seats_mode >= 0;
  const ttb::FoundationPreload seats =
      with_seats ? dead_weight_seats(model, seats_mode == 1) : ttb::FoundationPreload{};
  for (auto _ : state) {
    ttb::simulate_passage<V>(model, eta, x0, dx, ws, out, nullptr, with_seats ? &seats : nullptr);
    benchmark::DoNotOptimize(out.data());
  }
  const double rs = static_cast<double>(model.steps()) * static_cast<double>(L);
  state.counters["rs_per_s"] =
      benchmark::Counter(rs, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["lanes"] = static_cast<double>(L);
  state.counters["dof"] = static_cast<double>(model.n_dof());
  state.counters["steps"] = static_cast<double>(model.steps());
  // DOFs advanced per step, averaged over the passage (vehicle, modes and the active track
  // window of every rail): the state the roofline of docs/performance.md counts.
  const ttb::ModelTables& T = model.tables();
  double advanced = 0.0;
  for (std::size_t step = 1; step <= T.steps; ++step) {
    const ttb::detail::TrackRange w =
        ttb::detail::active_track(T, static_cast<double>(step) * T.dt);
    advanced += static_cast<double>(T.layout.vehicle.count + T.layout.modal.count) +
                static_cast<double>(T.layout.rails) *
                    static_cast<double>((w.r_hi - w.r_lo) + (w.s_hi - w.s_lo) + (w.b_hi - w.b_lo));
  }
  state.counters["advanced_dof"] = advanced / static_cast<double>(T.steps);
}

template <class V>
void BM_Passage(benchmark::State& state) {
  run_passages<V>(state, static_cast<double>(state.range(0)), -1);
}

template <class V>
void BM_PassageSeats(benchmark::State& state) {
  run_passages<V>(state, -1.0, static_cast<int>(state.range(0)));
}

template <class V>
void BM_PassageRails(benchmark::State& state) {
  run_passages<V>(state, -1.0, 1, static_cast<int>(state.range(0)));
}

// The step forms side by side (args: fused 0|1, rails 1|2; unilateral seats, default window):
// bench/ratios.py prints fused / separate passes, the gain of the fused sweep in this run.
template <class V>
void BM_PassageStep(benchmark::State& state) {
  run_passages<V>(state, -1.0, 1, static_cast<int>(state.range(1)), state.range(0) != 0);
}

BENCHMARK_TEMPLATE(BM_Passage, double)
    ->ArgName("margin")
    ->Arg(-1)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_Passage, ttb::Batch)
    ->ArgName("margin")
    ->Arg(-1)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond);
// The default window with seat data (settlement studies): what the unilateral ballast and the
// seat metrics cost over BM_Passage<Batch>/margin:-1.
BENCHMARK_TEMPLATE(BM_PassageSeats, ttb::Batch)
    ->ArgName("unilateral")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);
// One rail against two (model.rails = 2, cross-level), the default window and unilateral seats
// as in a settlement study: the cost ratio of the two-rail passage (docs/performance.md).
BENCHMARK_TEMPLATE(BM_PassageRails, ttb::Batch)
    ->ArgName("rails")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond);

BENCHMARK_TEMPLATE(BM_PassageStep, double)
    ->ArgNames({"fused", "rails"})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({0, 2})
    ->Args({1, 2})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_PassageStep, ttb::Batch)
    ->ArgNames({"fused", "rails"})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({0, 2})
    ->Args({1, 2})
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) { return ttb_bench::run_main(argc, argv); }
