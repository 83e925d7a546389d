# Sourced by scripts/sanitize.sh and scripts/fuzz.sh: what both sanitized runs share. Each sets
# its own ASAN_OPTIONS (the fuzzer needs no string/stack-return extras).
# halt_on_error: the first UBSan report stops the process (a failed test, a fuzzer crash).
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# Symbolized reports (file:line) need llvm-symbolizer; Debian's llvm-14 has it off PATH.
if [ -x /usr/lib/llvm-14/bin/llvm-symbolizer ]; then
  export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
fi
