#!/usr/bin/env bash
# Builds the front end (grammar, validate, hjc) with AddressSanitizer and
# UBSan in build-asan/ and runs every front-end test there, the `slow`
# robustness run included: mutated specs, 10,000-deep nesting, huge inputs
# must end in success or a diagnostic with no memory error and no undefined
# behaviour. HJC_FUZZ_ITERATIONS sets the number of mutations per run
# (default 30000 here: sanitized code is ~20x slower).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${JOBS:-$(nproc)}"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHJC_SANITIZE=ON -DHJC_BUILD_BENCH=OFF
cmake --build build-asan -j "$jobs" --target hjc test_grammar_cases test_grammar_files test_grammar_golden \
  test_validate test_check_cli test_grammar_robustness
export HJC_FUZZ_ITERATIONS="${HJC_FUZZ_ITERATIONS:-30000}"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
ctest --test-dir build-asan -L grammar --output-on-failure -j "$jobs"
