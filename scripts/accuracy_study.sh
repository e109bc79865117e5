#!/usr/bin/env bash
# The convergence study of docs/accuracy.md: builds hjc (Release, in build/)
# and runs bench/accuracy_study.cpp, which solves each problem with a known
# answer at three or more resolutions and prints the errors and observed
# orders as Markdown. A benchmark, not a test: about 4 minutes on two cores
# (--fine adds the 61x31x61x31 warehouse-story grid, about 6 more).
#
#   bash scripts/accuracy_study.sh [--threads N] [--fine] [disk|counter|air3d|story|drone ...] > study.md
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh >&2
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >&2
cmake --build build -j "$(nproc)" --target hjc-accuracy >&2
exec build/bench/hjc-accuracy --threads "$(nproc)" "$@"
