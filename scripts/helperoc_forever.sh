#!/usr/bin/env bash
# hjc against helperOC (HJIPDE_solve with stopConverge, in GNU Octave) on
# Air3D's collision avoidance forever, specs/air3d_forever.stl: both runs'
# convergence times and wall times, how many nodes' signs differ, whether
# each such node lies within a cell of the other's zero set, and how far
# the values are apart. The set-up is bench/peers/helperoc_air3d_forever.m
# (see bench/peers/README.md). A comparison, not a test: minutes.
#
#   apt-get install octave
#   bash scripts/helperoc_forever.sh /path/to/ToolboxLS /path/to/helperOC
#   THRESHOLD=1e-5 DT=0.1 IGNORE_BOUNDARY=0 T_MAX=20 bash scripts/helperoc_forever.sh TLS HOC
#
# THRESHOLD (helperOC's convergeThreshold, default 1e-4), DT (its output
# spacing, 0.1), IGNORE_BOUNDARY (1: helperOC's ignoreBoundary, 1), T_MAX
# (the last output time, 20). helperOC fixes its CFL at 0.8, so hjc runs
# at the spec's 0.75 and at 0.8.
set -euo pipefail
cd "$(dirname "$0")/.."
[[ $# -eq 2 && -d "$1/Kernel" && -d "$2/valFuncs" ]] || { sed -n '2,16p' "$0"; exit 2; }
tls=$(cd "$1" && pwd)
hoc=$(cd "$2" && pwd)
command -v octave >/dev/null || { echo "helperoc_forever.sh: needs GNU Octave (apt-get install octave)" >&2; exit 2; }
hjc="${HJC:-build/cli/hjc}"
[[ -x "$hjc" ]] || { echo "helperoc_forever.sh: no hjc at $hjc (build it, or set HJC)" >&2; exit 2; }
py=python3
[[ -x /usr/bin/python3 ]] && py=/usr/bin/python3  # Debian's, which has h5py
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# the heap kept, as scripts/toolboxls.sh does
env GLIBC_TUNABLES=glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=4294967296:glibc.malloc.top_pad=67108864 \
  octave --no-gui --no-window-system -q --eval "addpath(genpath('$tls/Kernel')); addpath(genpath('$hoc')); \
    addpath('bench/peers'); helperoc_air3d_forever('$tmp/hoc.txt', ${THRESHOLD:-1e-4}, ${DT:-0.1}, ${IGNORE_BOUNDARY:-1}, ${T_MAX:-20})" \
  >"$tmp/hoc.log" 2>&1 || true
grep -q '^helperoc air3d_forever:' "$tmp/hoc.log" || { echo "helperoc_forever.sh: the helperOC run failed:" >&2; cat "$tmp/hoc.log" >&2; exit 1; }
cat "$tmp/hoc.log" | grep -v 'quiet mode\|execution_exception'

for cfl in 0.75 0.8; do
  echo
  echo "hjc, CFL $cfl:"
  start=$(date +%s.%N)
  "$hjc" compile specs/air3d_forever.stl --cfl "$cfl" -o "$tmp/hjc.h5" >"$tmp/hjc.log" 2>&1 \
    || { echo "helperoc_forever.sh: hjc failed:" >&2; cat "$tmp/hjc.log" >&2; exit 1; }
  printf "  %s, %.2f s wall\n" "$(grep -m1 "converged after" "$tmp/hjc.log" | sed "s/^ *//")" "$(echo "$(date +%s.%N) - $start" | bc)"
  "$py" - "$tmp/hjc.h5" "$tmp/hoc.txt" <<'PY'
import sys
import h5py
import numpy as np
with h5py.File(sys.argv[1], "r") as f:
    v = f["value"][...]
h = np.loadtxt(sys.argv[2]).reshape(v.shape)
def near_flip(s):  # nodes with a 3x3x3 neighbour of the other sign (psi periodic)
    p = np.pad(s, ((1, 1), (1, 1), (0, 0)), mode="edge")
    p = np.concatenate([p[:, :, -1:], p, p[:, :, :1]], axis=2)
    n = np.zeros(s.shape, bool)
    for i in range(27):
        n |= p[i // 9:i // 9 + s.shape[0], i // 3 % 3:i // 3 % 3 + s.shape[1], i % 3:i % 3 + s.shape[2]] != s
    return n
a, b = v > 0, h > 0  # safe: V > 0 in both (helperOC's data0 is far itself)
diff = a != b
print(f"  sign disagreements: {diff.sum()} of {v.size} nodes (safe: hjc {a.mean():.2%}, helperOC {b.mean():.2%}); "
      f"within a cell of helperOC's zero set {(diff & near_flip(b)).sum()}, of hjc's {(diff & near_flip(a)).sum()}")
d = np.abs(v - h)
print(f"  max |V_hjc - V_helperOC|: interior (8 cells from the x, y edges) {d[8:-8, 8:-8].max():.3g}, "
      f"where |V_hjc| <= 1 {d[np.abs(v) <= 1].max():.3g}, whole grid {d.max():.3g}")
PY
done
