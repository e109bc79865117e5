#!/usr/bin/env bash
# Strong scaling on this machine and a weak-scaling model for a cluster:
#   scripts/bench_mpi.sh [BUILD_DIR] [RUNS]
# For Air3D, the warehouse and the 6-D quadrotor at their own grids (with
# `--every 1000`: no snapshots but each stage's ends), it runs `hjc compile`
# on 1 rank x 2 threads and under `mpirun -n 2` on 2 ranks x 1 thread, RUNS
# times each in turns (default 3), and prints a Markdown table: the median
# solving time of each, their ratio, the halo bytes a rank sends per
# exchange, the seconds rank 0 spent exchanging and their share of its
# solve. Then the model (docs/scale.md): from the measured node updates per
# second per core and the halo volume, how long a step of the grids that
# fit 64 nodes of 128 GiB takes at 10 and 100 Gb/s. A benchmark, not a test:
# run it on an idle machine. Needs an MPI build (cmake -DHJC_MPI=ON).
set -euo pipefail
BUILD=${1:-build}
RUNS=${2:-3}
HJC="$BUILD/cli/hjc"
"$HJC" --version | grep -q "with parallel HDF5" || { echo "$HJC is not built with MPI" >&2; exit 1; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }
solving() { sed -n 's/.*(\([0-9.]*\)s solving.*/\1/p' "$1" | head -1; }

echo "| problem | nodes | 1 rank x 2 threads (s) | 2 ranks x 1 thread (s) | ratio | halo per exchange | exchanging on rank 0 (s) | share of its solve | node updates/s per core |"
echo "|---|---|---|---|---|---|---|---|---|"
rates=()
for p in air3d warehouse quad6d; do
  spec="specs/$p.stl"
  one=(); two=(); halo=""; xs=(); rate=""
  for r in $(seq "$RUNS"); do
    "$HJC" compile "$spec" -o "$OUT/one.h5" --threads 2 --every 1000 2> "$OUT/one.log" > /dev/null
    one+=("$(solving "$OUT/one.log")")
    mpirun --oversubscribe -n 2 "$HJC" compile "$spec" -o "$OUT/two.h5" --threads 1 --every 1000 2> "$OUT/two.log" > /dev/null
    two+=("$(solving "$OUT/two.log")")
    halo=$(sed -n 's/.*(\(.*\) per halo exchange.*/\1/p' "$OUT/two.log")
    xs+=("$(sed -n 's/.* V; \([0-9.]*\)s exchanging.*/\1/p' "$OUT/two.log")")
    rate=$(sed -n 's/.* \([0-9.]*[kMG]\) node updates\/s, peak.*/\1/p' "$OUT/two.log")
  done
  nodes=$(/usr/bin/python3 -c "import h5py,numpy;print(int(numpy.prod(h5py.File('$OUT/one.h5')['grid/nodes'][()])))" 2>/dev/null || echo "?")
  m1=$(printf '%s\n' "${one[@]}" | median)
  m2=$(printf '%s\n' "${two[@]}" | median)
  mx=$(printf '%s\n' "${xs[@]}" | median)
  per_core=$(awk -v r="$rate" 'BEGIN {u = substr(r, length(r)); v = substr(r, 1, length(r) - 1);
    s = (u == "G") ? 1e9 : (u == "M") ? 1e6 : (u == "k") ? 1e3 : 1; printf "%.3g", v * s / 2}')
  echo "| $p | $nodes | $m1 | $m2 | $(awk "BEGIN {printf \"%.2f\", $m2 / $m1}") | $halo | $mx | $(awk "BEGIN {printf \"%.1f%%\", 100 * $mx / $m2}") | $per_core |"
  rates+=("$rate")
done

# The model: per core, R node updates per second (the warehouse's, from the
# run above, halved: two cores); a step of RK3 is 3 RK stages, each exchanging
# the halos of one double array (3 layers on each side of each split axis),
# plus one byte array (the local bounds' marks). 64 nodes of 32 cores and
# 128 GiB, one rank per node with 32 threads; the ranks split the axes as hjc
# chooses (rt::choose_ranks_per_axis: the fewest halo nodes), and a rank also
# computes the halos of the axes after the first that it splits.
python3 - "${rates[1]}" <<'PY'
import itertools, sys
r = sys.argv[1]
scale = {"k": 1e3, "M": 1e6, "G": 1e9}
per_core = float(r[:-1]) * scale[r[-1]] / 2
B_NODE = 64           # bytes per node a double solve holds (peak RSS: 56 on the warehouse at 61x31x61x31; docs/scale.md)
RANKS, CORES, MEM = 64, 32, 128 * 2**30

def splits(ranks, d):
    if d == 1:
        yield (ranks,)
        return
    for f in range(ranks, 0, -1):
        if ranks % f == 0:
            for rest in splits(ranks // f, d - 1):
                yield (f,) + rest

def halo_nodes(n, split):
    d = len(split)
    total = 0.0
    for k, p in enumerate(split):
        if p == 1:
            continue
        face = 2 * 3
        for j in range(d):
            if j != k:
                face *= n / split[j]
        total += face
    return total

print()
print(f"Model: {per_core:.3g} node updates/s per core (the warehouse, measured), {B_NODE} B/node, {RANKS} nodes of {CORES} cores and 128 GiB")
print()
print("| grid | nodes | ranks per axis | nodes per rank (with halos) | fits in 128 GiB | compute per step (s) | halo per step per rank (MB) | step at 10 Gb/s (s) | step at 100 Gb/s (s) |")
print("|---|---|---|---|---|---|---|---|---|")
for d, n in [(4, 101), (4, 201), (5, 61), (5, 81), (6, 41), (6, 51)]:
    total = n ** d
    best = min((s for s in splits(RANKS, d) if all(n / p >= 3 for p in s)), key=lambda s: halo_nodes(n, s))
    local = 1.0
    for k, p in enumerate(best):
        local *= n / p + (6 if p > 1 and k > 0 else 0)   # halos along later axes are computed too
    fits = local * B_NODE <= MEM
    compute = 3 * local / (per_core * CORES)
    halo = halo_nodes(n, best) * (3 * 8 + 1)             # bytes sent per step
    t10, t100 = halo * 8 / 10e9, halo * 8 / 100e9
    print(f"| {n}^{d} | {total:.3g} | {'x'.join(map(str, best))} | {local:.3g} | {'yes' if fits else 'no'} "
          f"| {compute:.3g} | {halo / 1e6:.3g} | {compute + t10:.3g} | {compute + t100:.3g} |")
PY
