#!/usr/bin/env bash
# Single precision against double: `hjc compile` of each problem in both
# precisions (each stored in its own precision), and the difference of every
# value array of the two files (V at 0 and every snapshot of every stage).
# Prints a Markdown table: max |V|, max |dV|, max |dV| / max |V|, the RMS
# difference, and the wall time of each (one run; scripts/bench.sh times).
#
#   bash scripts/precision_study.sh                   # line, drone, air3d
#   bash scripts/precision_study.sh --problems drone,warehouse
#
# Problems: line (specs/line.stl, Counter-Example 1, `gra`), drone
# (specs/drone.stl at 201 x 201, CFL 0.8), air3d (specs/air3d.stl),
# warehouse (specs/warehouse.stl), patient (specs/patient.stl).
set -euo pipefail
cd "$(dirname "$0")/.."

problems=line,drone,air3d
while [[ $# -gt 0 ]]; do
  case "$1" in
    --problems) problems="$2"; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "precision_study.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done

hjc="${HJC:-build/cli/hjc}"
[[ -x "$hjc" ]] || { echo "precision_study.sh: no hjc at $hjc (build it first)" >&2; exit 2; }
py=python3
[[ -x /usr/bin/python3 ]] && py=/usr/bin/python3  # Debian's, which has h5py
"$py" -c 'import h5py, numpy' 2>/dev/null || { echo "precision_study.sh: needs h5py and numpy" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

args_of() {
  case "$1" in
    line) echo "specs/line.stl --spec gra" ;;
    drone) echo "specs/drone.stl --nodes 201 --cfl 0.8" ;;
    air3d) echo "specs/air3d.stl" ;;
    warehouse) echo "specs/warehouse.stl" ;;
    patient) echo "specs/patient.stl" ;;
    *) echo "precision_study.sh: unknown problem '$1'" >&2; exit 2 ;;
  esac
}

echo "| problem | value arrays | max abs V | max abs dV | max abs dV / max abs V | RMS dV | wall double (s) | wall single (s) |"
echo "|---|---|---|---|---|---|---|---|"
IFS=, read -ra plist <<<"$problems"
for p in "${plist[@]}"; do
  read -ra a <<<"$(args_of "$p")"
  for prec in double single; do
    start=$EPOCHREALTIME
    "$hjc" compile "${a[@]}" --precision "$prec" -o "$tmp/$prec.h5" --quiet >"$tmp/log" 2>&1 ||
      { echo "precision_study.sh: $p ($prec) failed:" >&2; cat "$tmp/log" >&2; exit 1; }
    echo "$start $EPOCHREALTIME" >"$tmp/$prec.wall"
  done
  "$py" - "$p" "$tmp/double.h5" "$tmp/single.h5" "$(cat "$tmp/double.wall")" "$(cat "$tmp/single.wall")" <<'EOF'
import sys
import h5py, numpy as np
p, fd, fs, wd, ws = sys.argv[1:]
wd, ws = (float(w.split()[1]) - float(w.split()[0]) for w in (wd, ws))
with h5py.File(fd, "r") as d, h5py.File(fs, "r") as s:
    assert d.attrs["precision"] in (b"double", "double") and s.attrs["precision"] in (b"single", "single")
    pairs = [(d["value"][...], s["value"][...])]
    for name in d["stages"]:
        pairs.append((d["stages"][name]["values"][...], s["stages"][name]["values"][...]))
vmax = max(float(np.max(np.abs(a))) for a, _ in pairs)
dmax = max(float(np.max(np.abs(a - b.astype(np.float64)))) for a, b in pairs)
sq = sum(float(np.sum((a - b.astype(np.float64)) ** 2)) for a, b in pairs)
count = sum(a.size for a, _ in pairs)
arrays = 1 + sum(a.shape[0] for a, _ in pairs[1:])
print(f"| {p} | {arrays} | {vmax:.4g} | {dmax:.3g} | {dmax / vmax:.2e} | {(sq / count) ** 0.5:.2e} | {wd:.2f} | {ws:.2f} |")
EOF
done
