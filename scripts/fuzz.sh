#!/usr/bin/env bash
# Fuzzes the study-file reader (fuzz/fuzz_study.cpp) with libFuzzer for a bounded time.
# Usage: scripts/fuzz.sh [SECONDS]   (default 60)
# Uses the `asan` preset's build (build/asan: clang++, ASan + UBSan, libFuzzer coverage on the
# study reader and toml++; scripts/sanitize.sh builds the same tree, so after it only fuzz_study
# is left to link), builds fuzz_study, and runs it on a COPY of fuzz/corpus (the committed seeds
# stay small; what the fuzzer adds is thrown away, crash/timeout reproducers are kept in
# build/asan/fuzz-findings/). Exit 0 when the run ends clean; non-zero on a finding (crash,
# sanitizer report, uncaught non-InputError exception, hang over -timeout=10 s, round-trip
# mismatch), with the reproducer's path and content printed.
# Env: JOBS (build parallelism, default nproc), FUZZ_ARGS (extra libFuzzer flags).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
jobs=${JOBS:-$(nproc)}
build=build/asan
if ! command -v clang++ >/dev/null; then
  echo "fuzz: clang++ not found (scripts/setup.sh installs clang, libclang-rt-14-dev, libomp-14-dev, llvm-14)" >&2
  exit 1
fi

t0=$(date +%s)
scripts/sanitize.sh --configure-only
cmake --build --preset asan -j "$jobs" --target fuzz_study
t1=$(date +%s)
echo "fuzz: build took $((t1 - t0)) s"

work="$build/fuzz-corpus-run"
findings="$build/fuzz-findings"
rm -rf "$work"
mkdir -p "$work" "$findings"
cp fuzz/corpus/* "$work/"
rm -f "$findings"/*

# detect_leaks=1: a leak in the reader is a finding too. halt_on_error: the first UBSan report
# stops the run (libFuzzer then saves the input as a crash).
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
# shellcheck source=scripts/sanitizer-env.sh
source scripts/sanitizer-env.sh
log="$build/fuzz.log"
status=0
# shellcheck disable=SC2086
"$build/fuzz_study" -max_total_time="$seconds" -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
  -print_final_stats=1 -artifact_prefix="$findings/" ${FUZZ_ARGS:-} "$work" fuzz/corpus \
  >"$log" 2>&1 || status=$?
t2=$(date +%s)
grep -E '^#[0-9]+ +(DONE|INITED)|stat::number_of_executed_units|stat::average_exec_per_sec|stat::new_units_added' "$log" || true
echo "fuzz: ran $((t2 - t1)) s, corpus $(ls "$work" | wc -l) inputs (seeds $(ls fuzz/corpus | wc -l))"
shopt -s nullglob
found=("$findings"/*)
if [ "$status" -ne 0 ] || [ ${#found[@]} -gt 0 ]; then
  echo "fuzz: FINDING (libFuzzer exit $status); log $log" >&2
  grep -E 'ERROR|FINDING|runtime error|terminate|SUMMARY|deadly|timeout' "$log" | head -20 >&2 || true
  for f in "${found[@]}"; do
    echo "--- reproducer $f ($(stat -c %s "$f") bytes; rerun: $build/fuzz_study $f) ---" >&2
    head -c 2000 "$f" | cat -v >&2
    echo >&2
  done
  exit 1
fi
echo "fuzz: clean"
