#!/usr/bin/env bash
# Peak resident memory of `hjc compile` per grid node (docs/scale.md,
# "Peak memory, measured"): one process, 2 threads, --every 1000.
# "in all" divides the whole peak RSS by the nodes; "beyond the process"
# first subtracts the peak of the same spec at 5 nodes per axis (the
# libraries and threads). Usage: scripts/peak_memory.sh [BUILD_DIR]
set -euo pipefail
build=${1:-build}
hjc="$build/cli/hjc"
here=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# the warehouse's arrays are the same at every step: a shorter horizon has the same peak
sed 's/U\[0,60\]/U[0,6]/; s/U\[0,40\]/U[0,4]/' "$here/specs/warehouse.stl" > "$tmp/warehouse_short.stl"

peak_kib() {  # peak RSS in KiB of hjc compile "$@"
  /usr/bin/time -f "%M" -o "$tmp/rss" "$hjc" compile "$@" --every 1000 --threads 2 -q -o "$tmp/out.h5" >/dev/null
  cat "$tmp/rss"
}
nodes_of() {  # the grid's node count, from the file
  /usr/bin/python3 -c "import h5py, numpy; print(int(numpy.prod(h5py.File('$tmp/out.h5')['grid/nodes'][()])))"
}

printf '| run | nodes | peak RSS | B/node in all | B/node beyond the process |\n|---|---|---|---|---|\n'
row() {  # name, spec, extra args...
  local name=$1 spec=$2
  shift 2
  local base peak nodes
  base=$(peak_kib "$spec" --nodes 5)
  peak=$(peak_kib "$spec" "$@")
  nodes=$(nodes_of)
  awk -v n="$name" -v N="$nodes" -v p="$peak" -v b="$base" 'BEGIN {
    printf "| %s | %d | %.1f MiB | %.0f | %.0f |\n", n, N, p / 1024, p * 1024 / N, (p - b) * 1024 / N }'
}
row "warehouse" "$here/specs/warehouse.stl"
row "warehouse at 61 x 31 x 61 x 31" "$tmp/warehouse_short.stl" --nodes ax=61,ay=31,bx=61,by=31
row "quad6d (single, its spec's precision)" "$here/specs/quad6d.stl"
row "quad6d --precision double" "$here/specs/quad6d.stl" --precision double
