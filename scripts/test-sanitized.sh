#!/usr/bin/env bash
# Builds hjc with AddressSanitizer + UBSan in build-asan/ (HJC_SANITIZE=ON,
# RelWithDebInfo; MPI when mpicc and parallel HDF5 are there, as the default
# build does) and runs the default test suite under them: every test not
# labelled `slow`. The tests' environment (ASAN_OPTIONS, LSAN_OPTIONS with
# cmake/lsan.supp, UBSAN_OPTIONS; the Python tests' preloaded runtimes) is
# set by CMake on each test (cmake/HjcSanitize.cmake), so
# `ctest --test-dir build-asan` alone runs them the same way. Any finding
# aborts the process it is in, and its test fails.
#
# The value-file fuzz test reads 20,000 damaged files here (its
# SANITIZED_ENVIRONMENT in tests/runtime/CMakeLists.txt), 400 in the default
# build. scripts/sanitize.sh shares build-asan/ (the same configuration; it
# builds the front end only).
#
# JOBS sets the build's and the tests' parallelism (default: nproc). On a
# shared 2-core machine with JOBS=1 the build alone takes more than an hour.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${JOBS:-$(nproc)}"
mpi=OFF
if command -v mpicc >/dev/null 2>&1; then mpi=AUTO; fi
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHJC_SANITIZE=ON -DHJC_BUILD_BENCH=OFF \
  -DHJC_MPI="$mpi"
cmake --build build-asan -j "$jobs"
ctest --test-dir build-asan --output-on-failure -j "$jobs" -LE slow
