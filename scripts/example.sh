#!/usr/bin/env bash
# Installs dependencies, builds hjc in build/ and runs the main job: checks
# the example specs, compiles the drone example into its value function and
# evaluates it at two points. This is the README's first command.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)"
./build/compiler/hjc check specs/*.stl
# The drone over water (paper Example 1) on an 801 x 801 grid: about 15 s
# on two cores. Writes specs/drone.h5 (the spec's `output` file).
./build/compiler/hjc compile specs/drone.stl --nodes 801
# Carried into the L by the gusts: satisfiable. At the origin: not.
./build/compiler/hjc eval specs/drone.h5 --at px=3,py=3
./build/compiler/hjc eval specs/drone.h5 --at px=0,py=0
