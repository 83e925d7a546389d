#pragma once
// Shared by the benchmark programs that have a quick mode (bench_kernels, bench_passage,
// bench_study): `--short` or TTB_BENCH_QUICK=1 (what `bench/run --quick` sets) selects a smaller
// model, the classic one otherwise; the rest of the arguments go to Google Benchmark.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <cstring>
#include <vector>

#include "kernels/params.hpp"

namespace ttb_bench {

/// Quick mode: set by run_main() before any benchmark runs.
inline bool g_short = false;

/// The benchmark model: the classic defaults (6 cars, 9 x 40 m), or 2 cars on 2 spans in quick
/// mode. margin < 0 keeps the default solver.active_track_margin_m, 0 is the whole track.
inline ttb::ModelParams bench_params(double margin) {
  ttb::ModelParams p;
  if (margin >= 0.0) p.solver.active_track_margin_m = margin;
  if (g_short) {
    p.train.cars = {ttb::CarParams{}, ttb::pioneer_trailer()};
    p.bridge.spans = std::vector<ttb::SpanParams>(2);
  }
  return p;
}

inline int run_main(int argc, char** argv) {
  const char* quick = std::getenv("TTB_BENCH_QUICK");
  g_short = quick != nullptr && std::strcmp(quick, "1") == 0;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--short") == 0) {
      g_short = true;
    } else {
      args.push_back(argv[i]);
    }
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace ttb_bench
