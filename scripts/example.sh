#!/usr/bin/env bash
# Installs dependencies, builds hjc in build/ and runs the main job on the
# example specs. This is the README's first command.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)"
./build/compiler/hjc check specs/*.stl
