#!/usr/bin/env bash
# hjc against ToolboxLS (Ian Mitchell's MATLAB level-set toolbox, run in
# GNU Octave) on the same problems, side by side on this machine: the drone
# 201^2 (T = 10, CFL 0.8, 625 steps) and Air3D 51x40x50 (T = 2.8, CFL 0.75,
# 385 steps), both WENO5 / TVD RK3 with global Lax-Friedrichs. The runs
# alternate (ToolboxLS, hjc on 1 thread, hjc on 2 threads), so that a drift of
# the machine's speed reaches all three alike. Prints a Markdown table (min
# and median of N runs) and how far the two answers V(., 0) are apart.
#
#   apt-get install octave
#   bash scripts/toolboxls.sh /path/to/ToolboxLS              # 3 runs each
#   bash scripts/toolboxls.sh /path/to/ToolboxLS --runs 5 --problems air3d
#   bash scripts/toolboxls.sh /path/to/ToolboxLS --untuned    # Octave with glibc's default malloc
#
# The ToolboxLS set-ups are bench/peers/toolboxls_*.m (see bench/peers/
# README.md). ToolboxLS's figure is its integration alone (tic/toc around
# odeCFL3: no Octave start-up, no set-up); hjc's is the whole `hjc compile`
# wall time with V stored at t = 0 only (--every 1000). A benchmark, not a
# test.
#
# Octave allocates a fresh array for every operation. With glibc's default
# malloc, arrays above its mmap threshold are mapped and unmapped each time,
# and every first touch of a page is a fault: on a virtual machine where a
# fault costs about 10 us, Air3D took 202 s (69 s of it in the kernel). By
# default the script therefore runs Octave with the heap kept
# (GLIBC_TUNABLES: mmap threshold 32 MiB, no trimming, 64 MiB top pad):
# 47 s on the same machine. --untuned leaves malloc as it is.
set -euo pipefail
cd "$(dirname "$0")/.."
[[ $# -ge 1 && "$1" != -* ]] || { sed -n '2,27p' "$0"; exit 2; }
tls="$1"
shift
runs=3
problems=drone,air3d
tuned=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --problems) problems="$2"; shift 2 ;;
    --untuned) tuned=0; shift ;;
    *) echo "toolboxls.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ "$runs" =~ ^[1-9][0-9]*$ ]] || { echo "toolboxls.sh: --runs needs a positive integer, got '$runs'" >&2; exit 2; }
IFS=, read -ra plist <<<"$problems"
for p in "${plist[@]}"; do
  [[ "$p" == drone || "$p" == air3d ]] || { echo "toolboxls.sh: unknown problem '$p' (drone, air3d)" >&2; exit 2; }
done
[[ -d "$tls/Kernel" ]] || { echo "toolboxls.sh: $tls has no Kernel/ folder (is it a ToolboxLS copy?)" >&2; exit 2; }
command -v octave >/dev/null || { echo "toolboxls.sh: needs GNU Octave (apt-get install octave)" >&2; exit 2; }
command -v /usr/bin/time >/dev/null || { echo "toolboxls.sh: needs GNU time (apt-get install time)" >&2; exit 2; }
hjc="${HJC:-build/cli/hjc}"
if [[ -z "${HJC:-}" && ! -x "$hjc" ]]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build --target hjc >/dev/null
fi
[[ -x "$hjc" ]] || { echo "toolboxls.sh: no hjc at $hjc" >&2; exit 2; }
tls=$(cd "$tls" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
env_tuned=()
if ((tuned)); then
  env_tuned=(GLIBC_TUNABLES=glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=4294967296:glibc.malloc.top_pad=67108864)
fi
py=python3
[[ -x /usr/bin/python3 ]] && py=/usr/bin/python3  # Debian's, which has h5py

hjc_args() {
  case "$1" in
    drone) echo "specs/drone.stl --nodes 201 --cfl 0.8" ;;
    air3d) echo "specs/air3d.stl" ;;
  esac
}

# max and mean |V_hjc - V_ToolboxLS| over the grid at t = 0
compare_answers() {
  "$py" - "$1" "$2" <<'PY' 2>/dev/null || echo "? (needs h5py)"
import sys
import h5py
import numpy as np
with h5py.File(sys.argv[1], "r") as f:
    v = f["value"][...]
t = np.loadtxt(sys.argv[2]).reshape(v.shape)
d = np.abs(v - t)
print(f"{d.max():.3g} / {d.mean():.3g}")
PY
}

malloc=untuned
((tuned)) && malloc=tuned
cpu=$(lscpu 2>/dev/null | sed -n 's/^Model name: *//p' | head -1)
echo "hjc against ToolboxLS, $(date -u +%Y-%m-%d), ${cpu:-unknown CPU}, $(nproc) cores, $("$hjc" --version | head -1), $(octave --version 2>/dev/null | head -1) (malloc $malloc), $runs runs each"
echo
echo "| problem | steps (ToolboxLS / hjc) | ToolboxLS min / median (s) | hjc 1 thread min / median (s) | hjc 2 threads min / median (s) | ToolboxLS / hjc 2 threads (medians) | max / mean abs dV at t = 0 |"
echo "|---|---|---|---|---|---|---|"
for p in "${plist[@]}"; do
  read -ra a <<<"$(hjc_args "$p")"
  t_tls=() t_1=() t_2=() tls_steps="?" hjc_steps="?"
  for ((i = 0; i < runs; i++)); do
    env "${env_tuned[@]}" octave --no-gui --no-window-system -q --eval \
      "addpath(genpath('$tls/Kernel')); addpath('bench/peers'); toolboxls_$p('$tmp/tls.txt')" >"$tmp/tls.log" 2>&1 || true
    s=$(sed -nE "s/^toolboxls $p: ([0-9.]+) s integrating.*/\1/p" "$tmp/tls.log")
    [[ -n "$s" ]] || { echo "toolboxls.sh: the ToolboxLS run of $p failed:" >&2; cat "$tmp/tls.log" >&2; exit 1; }
    t_tls+=("$s")
    tls_steps=$(sed -nE 's/^[[:space:]]*([0-9]+) steps in .*/\1/p' "$tmp/tls.log" | tail -1)
    for th in 1 2; do
      /usr/bin/time -f '%e' -o "$tmp/time" "$hjc" compile "${a[@]}" --every 1000 --threads "$th" -o "$tmp/hjc.h5" \
        >"$tmp/hjc.log" 2>&1 || { echo "toolboxls.sh: hjc failed on $p:" >&2; cat "$tmp/hjc.log" >&2; exit 1; }
      if [[ $th == 1 ]]; then t_1+=("$(cat "$tmp/time")"); else t_2+=("$(cat "$tmp/time")"); fi
    done
    hjc_steps=$(sed -nE 's/.* ([0-9]+) steps, .*solving.*/\1/p' "$tmp/hjc.log" | tail -1)
  done
  python3 - "$p" "$tls_steps / $hjc_steps" "$(compare_answers "$tmp/hjc.h5" "$tmp/tls.txt")" \
    "${t_tls[*]}" "${t_1[*]}" "${t_2[*]}" <<'PY'
import statistics, sys
p, steps, diff, *sets = sys.argv[1:]
tls, one, two = ([float(x) for x in s.split()] for s in sets)
span = lambda xs: f"{min(xs):.3f} / {statistics.median(xs):.3f}"
print(f"| {p} | {steps} | {span(tls)} | {span(one)} | {span(two)} | "
      f"{statistics.median(tls) / statistics.median(two):.0f}x | {diff} |")
PY
done
