#!/usr/bin/env bash
# The compile benchmark: `hjc compile` wall time on the example problems with
# 1 and 2 threads, as a Markdown table (min and median of N runs, steps, node
# updates per second, peak memory). A benchmark, not a test: run it on an
# otherwise idle machine and compare figures only within one run.
#
#   bash scripts/bench.sh                 # builds hjc if needed; 5 runs each
#   bash scripts/bench.sh --runs 3 --problems drone,air3d --threads 1,2,4
#   bash scripts/bench.sh --compile-args "--every 1000"   # V at the slices' ends only
#   HJC=path/to/hjc bash scripts/bench.sh # another build (e.g. an older commit)
#
# Problems (each spec as written, with its own output snapshots, unless noted):
#   drone     specs/drone.stl at 201 x 201 nodes, CFL 0.8 (T = 10, WENO5/RK3)
#   air3d     specs/air3d.stl (51 x 40 x 50, T = 2.8)
#   warehouse specs/warehouse.stl (41 x 21 x 41 x 21)
#   patient   specs/patient.stl (31^4)
# "solve updates/s" is hjc's own figure (node updates, RK stages counted, over
# the time-stepping alone); "updates/s" is the same updates over the whole
# wall time (parse, setup and the file included). Peak memory is the process's maximum resident set.
set -euo pipefail
cd "$(dirname "$0")/.."

runs=5
problems=drone,air3d,warehouse,patient
threads=1,2
compile_args=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --problems) problems="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --compile-args) compile_args="$2"; shift 2 ;;
    -h|--help) sed -n '2,21p' "$0"; exit 0 ;;
    *) echo "bench.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$runs" =~ ^[1-9][0-9]*$ ]] || { echo "bench.sh: --runs needs a positive integer, got '$runs'" >&2; exit 2; }

hjc="${HJC:-build/cli/hjc}"
if [[ -z "${HJC:-}" && ! -x "$hjc" ]]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build --target hjc >/dev/null
fi
[[ -x "$hjc" ]] || { echo "bench.sh: no hjc at $hjc" >&2; exit 2; }
command -v /usr/bin/time >/dev/null || { echo "bench.sh: needs GNU time (apt-get install time)" >&2; exit 2; }

precisions=double
if "$hjc" compile --help 2>/dev/null | grep -q -- '--precision'; then precisions="double single"; fi

args_of() {
  case "$1" in
    drone) echo "specs/drone.stl --nodes 201 --cfl 0.8" ;;
    air3d) echo "specs/air3d.stl" ;;
    warehouse) echo "specs/warehouse.stl" ;;
    patient) echo "specs/patient.stl" ;;
    *) echo "bench.sh: unknown problem '$1' (drone, air3d, warehouse, patient)" >&2; exit 2 ;;
  esac
}

py=python3
[[ -x /usr/bin/python3 ]] && py=/usr/bin/python3  # Debian's, which has h5py (a pyenv shim may shadow it)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

cpu=$(lscpu 2>/dev/null | sed -n 's/^Model name: *//p' | head -1)
echo "hjc compile${compile_args:+ $compile_args}, $(date -u +%Y-%m-%d), ${cpu:-unknown CPU}, $(nproc) cores, $("$hjc" --version 2>/dev/null | head -1), $runs runs each"
echo
echo "| problem | nodes | threads | precision | wall min (s) | wall median (s) | steps | updates/s | solve updates/s | peak memory (MiB) |"
echo "|---|---|---|---|---|---|---|---|---|---|"
IFS=, read -ra plist <<<"$problems"
IFS=, read -ra tlist <<<"$threads"
for p in "${plist[@]}"; do
  read -ra a <<<"$(args_of "$p")"
  for prec in $precisions; do
    read -ra extra <<<"$compile_args"
    [[ "$prec" == single ]] && extra+=(--precision single)
    for th in "${tlist[@]}"; do
      walls=()
      summary="" rss=0
      for ((i = 0; i < runs; i++)); do
        /usr/bin/time -f '%e %M' -o "$tmp/time" "$hjc" compile "${a[@]}" "${extra[@]}" --threads "$th" \
          -o "$tmp/out.h5" >"$tmp/log" 2>&1 || { echo "bench.sh: $p failed:" >&2; cat "$tmp/log" >&2; exit 1; }
        read -r wall kb <"$tmp/time"
        walls+=("$wall")
        ((kb > rss)) && rss=$kb
        summary=$(grep -E '^[A-Za-z_][A-Za-z_0-9]*: [0-9]+ stages?, ' "$tmp/log" | tail -1)
      done
      steps=$(sed -nE 's/.* ([0-9]+) steps.*/\1/p' <<<"$summary")
      solving=$(sed -nE 's/.*\(([0-9.]+)s solving.*/\1/p' <<<"$summary")
      solve_rate=$(sed -nE 's/.*, ([0-9.]+[kMG]?) node updates\/s.*/\1/p' <<<"$summary")
      nodes=$("$py" - "$tmp/out.h5" <<'EOF' 2>/dev/null || true
import sys
try:
    import h5py
except ImportError:
    sys.exit(0)
with h5py.File(sys.argv[1], "r") as f:
    print("x".join(str(int(n)) for n in f["grid/nodes"][...]))
EOF
)
      python3 - "$p" "${nodes:-?}" "$th" "$prec" "$steps" "${solve_rate:-?}" "${solving:-0}" "$rss" "${walls[@]}" <<'EOF'
import statistics, sys
p, nodes, th, prec, steps, solve_rate, solving, rss, *walls = sys.argv[1:]
w = sorted(float(x) for x in walls)
scale = {"": 1, "k": 1e3, "M": 1e6, "G": 1e9}
try:  # the updates of the last run (hjc's rate times its solving time) over the fastest wall time
    updates = float(solve_rate.rstrip("kMG")) * scale[solve_rate[-1] if solve_rate[-1] in "kMG" else ""] * float(solving)
    rate = f"{updates / w[0] / 1e6:.1f}M"
except (ValueError, KeyError, IndexError):
    rate = "?"
print(f"| {p} | {nodes} | {th} | {prec} | {w[0]:.3f} | {statistics.median(w):.3f} | {steps} | {rate} | {solve_rate} | {int(rss) / 1024:.1f} |")
EOF
    done
  done
done
