#!/usr/bin/env bash
# Installs dependencies, builds hjc in build/ and runs the main job: checks
# the example specs, compiles the drone example into its value function,
# evaluates it at two points, simulates the closed loop from both and draws
# V with the two traces. This is the README's first command.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)"
./build/cli/hjc check specs/*.stl
# The drone over water (paper Example 1) on a 401 x 401 grid: about 3 s on
# two cores. Writes specs/drone.h5 (the spec's `output` file), which keeps
# V(., t) every 0.25 s for the controller.
./build/cli/hjc compile specs/drone.stl --nodes 401
# Carried into the L by the gusts: satisfiable. At the origin: not.
./build/cli/hjc eval specs/drone.h5 --at px=3,py=3
./build/cli/hjc eval specs/drone.h5 --at px=0,py=0
# The closed loop from both, under the worst-case disturbance: the spec's
# robustness on each trace has the sign of V.
./build/cli/hjc simulate specs/drone.h5 --from px=3,py=3 -o specs/drone_from_3_3.csv
./build/cli/hjc simulate specs/drone.h5 --from px=0,py=0 -o specs/drone_from_0_0.csv
# V with both traces (docs/img/drone_traces.png is this picture).
./build/cli/hjc plot specs/drone.h5 --trace specs/drone_from_3_3.csv --trace specs/drone_from_0_0.csv \
  -o specs/drone.png
