#!/usr/bin/env bash
# Two hjc builds compared side by side: both compile the same spec at once,
# one thread each, each pinned to its own core, and then again with the
# cores swapped. Prints each run's solving seconds (hjc's own figure, the
# time-stepping alone) and B/A, and the geometric mean of B/A over all runs.
#
#   bash scripts/ab.sh OLD_HJC NEW_HJC SPEC [ROUNDS] [-- compile options]
#   bash scripts/ab.sh /tmp/old/build/cli/hjc build/cli/hjc specs/air3d.stl 2
#
# Why side by side: on a shared virtual machine the speed drifts by 10-20%
# from minute to minute, so runs one after the other compare the drift as
# much as the builds; two runs at once see the same drift. The two cores
# need not be equally fast (one may share its physical core with another
# guest); swapping them and taking the geometric mean cancels a constant
# factor between them. A benchmark, not a test; needs two cores (taskset,
# from util-linux). One-thread figures only: a two-thread comparison needs
# the whole machine for each run (scripts/bench.sh, runs in turns).
set -euo pipefail
[[ $# -ge 3 ]] || { sed -n '2,17p' "$0"; exit 2; }
a="$1" b="$2" spec="$3"
shift 3
rounds=2
if [[ $# -gt 0 && "$1" != "--" ]]; then
  rounds="$1"
  shift
fi
[[ $# -gt 0 && "$1" == "--" ]] && shift
for x in "$a" "$b"; do [[ -x "$x" ]] || { echo "ab.sh: no executable $x" >&2; exit 2; }; done
[[ -r "$spec" ]] || { echo "ab.sh: cannot read $spec" >&2; exit 2; }
command -v taskset >/dev/null || { echo "ab.sh: needs taskset (util-linux)" >&2; exit 2; }
[[ $(nproc) -ge 2 ]] || { echo "ab.sh: needs two cores" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

solving() {  # the last "(Xs solving" figure of a compile log
  grep -o '([0-9.]*s solving' "$1" | tail -1 | tr -d '(s solving'
}
ratios=()
for ((i = 0; i < rounds; ++i)); do
  for swap in 0 1; do
    ca=$swap cb=$((1 - swap))
    taskset -c "$ca" "$a" compile "$spec" --threads 1 -o "$tmp/a.h5" "$@" >"$tmp/a.log" 2>&1 &
    pa=$!
    taskset -c "$cb" "$b" compile "$spec" --threads 1 -o "$tmp/b.h5" "$@" >"$tmp/b.log" 2>&1 &
    pb=$!
    wait "$pa" || { cat "$tmp/a.log" >&2; exit 1; }
    wait "$pb" || { cat "$tmp/b.log" >&2; exit 1; }
    ta=$(solving "$tmp/a.log") tb=$(solving "$tmp/b.log")
    r=$(awk -v x="$ta" -v y="$tb" 'BEGIN { printf "%.4f", y / x }')
    ratios+=("$r")
    echo "A (core $ca) ${ta} s   B (core $cb) ${tb} s   B/A $r"
  done
done
printf '%s\n' "${ratios[@]}" | awk '{ s += log($1); n++ } END { printf "geometric mean of B/A over %d runs: %.4f\n", n, exp(s / n) }'
