#!/usr/bin/env bash
# hjc against BEACLS (the C++ level-set library of the Berkeley
# Hybrid Systems Lab) on Air3D, side by side on this machine: 51x40x50,
# T = 2.8, WENO5 / TVD RK3, CFL 0.75, global Lax-Friedrichs, with 1 and 2
# threads in double and single precision. The runs alternate (BEACLS, hjc),
# so that a drift of the machine's speed reaches both alike. Prints a
# Markdown table (min and median of N runs). A benchmark, not a test.
#
#   apt-get install libmatio-dev
#   bash scripts/beacls.sh /path/to/beacls            # 3 runs each
#   bash scripts/beacls.sh /path/to/beacls --runs 5
#
# The BEACLS copy is not modified: its level-set module and its air3D sample
# are copied into a temporary folder and built there twice (double and
# single), CPU only, with BEACLS's own Makefile flags (-O3 -march=native).
# One edit is made to the copy of samples/air3D/air3D.cpp: its
# ApproximationAccuracy from medium (ENO2, RK2) to veryHigh (WENO5, RK3),
# the scheme hjc runs. Both figures are whole-process wall times (GNU
# time); hjc's with V stored at t = 0 only (--every 1000). The BEACLS
# sample integrates in 8 slices of 0.35, each ending on its slice's end, so
# it takes a few steps more than hjc's 385.
set -euo pipefail
cd "$(dirname "$0")/.."
[[ $# -ge 1 && "$1" != -* ]] || { sed -n '2,21p' "$0"; exit 2; }
src="$1"
shift
runs=3
while [[ $# -gt 0 ]]; do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    *) echo "beacls.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ "$runs" =~ ^[1-9][0-9]*$ ]] || { echo "beacls.sh: --runs needs a positive integer, got '$runs'" >&2; exit 2; }
for d in sources/modules/levelset sources/samples/air3D builds/includes; do
  [[ -d "$src/$d" ]] || { echo "beacls.sh: $src has no $d (is it a BEACLS copy?)" >&2; exit 2; }
done
[[ -r /usr/include/matio.h ]] || { echo "beacls.sh: needs matio's headers (apt-get install libmatio-dev)" >&2; exit 2; }
command -v /usr/bin/time >/dev/null || { echo "beacls.sh: needs GNU time (apt-get install time)" >&2; exit 2; }
hjc="${HJC:-build/cli/hjc}"
if [[ -z "${HJC:-}" && ! -x "$hjc" ]]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build --target hjc >/dev/null
fi
[[ -x "$hjc" ]] || { echo "beacls.sh: no hjc at $hjc" >&2; exit 2; }
src=$(cd "$src" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

build() {  # $1: double or single
  local p="$1" s=N d="$tmp/$1"
  [[ "$p" == single ]] && s=Y
  mkdir -p "$d/sources/modules" "$d/sources/samples" "$d/builds/x86_64/lib"
  cp -r "$src/sources/modules/levelset" "$d/sources/modules/"
  cp -r "$src/sources/samples/air3D" "$d/sources/samples/"
  cp -r "$src/builds/includes" "$d/builds/"
  local main="$d/sources/samples/air3D/air3D.cpp"
  sed -i 's/ApproximationAccuracy_Type accuracy = ApproximationAccuracy_medium;/ApproximationAccuracy_Type accuracy = ApproximationAccuracy_veryHigh;/' "$main"
  grep -q '^[[:space:]]*ApproximationAccuracy_Type accuracy = ApproximationAccuracy_veryHigh;' "$main" ||
    { echo "beacls.sh: could not set air3D.cpp's accuracy to veryHigh (another BEACLS version?)" >&2; exit 1; }
  local opts=(SINGLE_PRECISION_ON=$s VISUALIZE_ON=N GUI_ON=N GPU_ON=N MATIO_INC_DIR=/usr/include
              MATIO_LIB_DIR=/usr/lib/x86_64-linux-gnu)
  make -C "$d/sources/modules/levelset" -j"$(nproc)" "${opts[@]}" all >"$d/build.log" 2>&1 ||
    { tail -20 "$d/build.log" >&2; echo "beacls.sh: building BEACLS's level-set module failed" >&2; exit 1; }
  make -C "$d/sources/samples/air3D" "${opts[@]}" air3D.o Air3DSchemeData.o >>"$d/build.log" 2>&1 ||
    { tail -20 "$d/build.log" >&2; echo "beacls.sh: building the air3D sample failed" >&2; exit 1; }
  # linked by hand: the sample's Makefile also links helperOC, which air3D does not use
  g++ -o "$tmp/air3D_$p" "$d/sources/samples/air3D/air3D.o" "$d/sources/samples/air3D/Air3DSchemeData.o" \
    "$d/builds/x86_64/lib/liblevelset.a" -lmatio -lz $(pkg-config --libs hdf5) -fopenmp -lpthread
}
echo "beacls.sh: building BEACLS's air3D in double and single precision (a few minutes)" >&2
build double
build single

cpu=$(lscpu 2>/dev/null | sed -n 's/^Model name: *//p' | head -1)
echo "hjc against BEACLS on Air3D, $(date -u +%Y-%m-%d), ${cpu:-unknown CPU}, $(nproc) cores, $("$hjc" --version | head -1), BEACLS $(git -C "$src" log -1 --format=%h 2>/dev/null || echo "(not a git checkout)"), $runs runs each"
echo
echo "| precision | threads | BEACLS min / median (s) | hjc min / median (s) | BEACLS / hjc (medians) |"
echo "|---|---|---|---|---|"
for p in double single; do
  extra=()
  [[ "$p" == single ]] && extra=(--precision single)
  for th in 1 2; do
    tb=() th_=()
    for ((i = 0; i < runs; i++)); do
      # arguments: dump_file chunk_lines (0: BEACLS's choice) use_cuda num_threads
      (cd "$tmp" && /usr/bin/time -f '%e' -o "$tmp/time" "$tmp/air3D_$p" 0 0 0 "$th" >"$tmp/beacls.log" 2>&1) ||
        { cat "$tmp/beacls.log" >&2; echo "beacls.sh: BEACLS's air3D failed" >&2; exit 1; }
      grep -q 'tNow = 2.8' "$tmp/beacls.log" || { cat "$tmp/beacls.log" >&2; echo "beacls.sh: BEACLS did not reach t = 2.8" >&2; exit 1; }
      tb+=("$(cat "$tmp/time")")
      /usr/bin/time -f '%e' -o "$tmp/time" "$hjc" compile specs/air3d.stl --every 1000 --threads "$th" "${extra[@]}" \
        -o "$tmp/hjc.h5" -q || { echo "beacls.sh: hjc failed" >&2; exit 1; }
      th_+=("$(cat "$tmp/time")")
    done
    python3 - "$p" "$th" "${tb[*]}" "${th_[*]}" <<'PY'
import statistics, sys
p, th, b, h = sys.argv[1:]
b = [float(x) for x in b.split()]
h = [float(x) for x in h.split()]
print(f"| {p} | {th} | {min(b):.2f} / {statistics.median(b):.2f} | {min(h):.3f} / {statistics.median(h):.3f} | "
      f"{statistics.median(b) / statistics.median(h):.1f}x |")
PY
  done
done
