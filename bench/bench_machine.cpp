// The machine's roofs for the roofline of the step loop (docs/performance.md): memory bandwidth
// of a STREAM-like triad (McCalpin's STREAM "triad", a[i] = b[i] + s·c[i]) at array sizes that
// live in L1, L2 and main memory, and the peak rate of independent multiplies and adds on
// ttb::Batch (the operations the kernels use: -ffp-contract=off, so no fused multiply-add).
// Counters: "bytes_per_s" (the triad moves 3 × 8 bytes per element: two loads and one store;
// write-allocate traffic not counted, as STREAM does) and "flop_per_s". One thread. Quick mode
// (TTB_BENCH_QUICK=1) runs the same sizes: each row is a fraction of a second.
#include <benchmark/benchmark.h>

#include <cstddef>
#include <vector>

#include "bench/common.hpp"
#include "kernels/ops.hpp"

namespace {

// Arg: array length in KiB per array (three arrays).
void BM_Triad(benchmark::State& state) {
  const std::size_t n = static_cast<std::size_t>(state.range(0)) * 1024 / sizeof(double);
  std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
  const double s = 0.5;
  for (auto _ : state) {
    double* pa = a.data();
    const double* pb = b.data();
    const double* pc = c.data();
    for (std::size_t i = 0; i < n; ++i) pa[i] = pb[i] + s * pc[i];
    benchmark::DoNotOptimize(pa);
    benchmark::ClobberMemory();
  }
  state.counters["bytes_per_s"] = benchmark::Counter(static_cast<double>(3 * n * sizeof(double)),
                                                     benchmark::Counter::kIsIterationInvariantRate);
  state.counters["kib_per_array"] = static_cast<double>(state.range(0));
}

// 16 independent chains of x = x·m + d on ttb::Batch (a multiply and an add per lane and link:
// 2 flops), enough chains to cover the latency of both units.
void BM_PeakMulAdd(benchmark::State& state) {
  constexpr int kChains = 16;
  constexpr int kLinks = 1024;
  using V = ttb::Batch;
  const V m(0.999999), d(1e-9);
  V x[kChains];
  for (int k = 0; k < kChains; ++k) x[k] = V(1.0 + 0.01 * k);
  for (auto _ : state) {
    for (int i = 0; i < kLinks; ++i)
      for (int k = 0; k < kChains; ++k) x[k] = x[k] * m + d;
    benchmark::DoNotOptimize(x);
  }
  const double flops = 2.0 * kChains * kLinks * static_cast<double>(ttb::kLanes<V>);
  state.counters["flop_per_s"] =
      benchmark::Counter(flops, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["lanes"] = static_cast<double>(ttb::kLanes<V>);
}

BENCHMARK(BM_Triad)->ArgName("kib")->Arg(8)->Arg(256)->Arg(1024)->Arg(65536);
BENCHMARK(BM_PeakMulAdd);

}  // namespace

int main(int argc, char** argv) { return ttb_bench::run_main(argc, argv); }
