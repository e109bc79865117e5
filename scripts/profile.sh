#!/usr/bin/env bash
# Where `hjc compile` spends its time, per phase of the solver, from a perf
# profile (Debian package linux-perf). Prints a Markdown table: the share of
# the process's samples (all threads) in each phase.
#
#   bash scripts/profile.sh specs/air3d.stl                     # all cores
#   bash scripts/profile.sh specs/drone.stl --nodes 201 --threads 1
#
# Arguments after the spec go to `hjc compile` as they are. HJC=path picks
# another build. The phases are read off the call stacks (DWARF unwinding):
# a sample belongs to the first frame, from the innermost out, that names a
# phase below; kernels inlined into the block loop (the central costate, the
# global Lax-Friedrichs term, the RK combination) are reported together as
# "block loop (inlined kernels)".
set -euo pipefail
cd "$(dirname "$0")/.."
[[ $# -ge 1 ]] || { sed -n '2,14p' "$0"; exit 2; }
command -v perf >/dev/null || { echo "profile.sh: needs perf (apt-get install linux-perf)" >&2; exit 2; }
hjc="${HJC:-build/cli/hjc}"
[[ -x "$hjc" ]] || { echo "profile.sh: no hjc at $hjc (build it first)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

perf record -q -o "$tmp/perf.data" -F "${PROFILE_HZ:-999}" --call-graph dwarf,32768 -- \
  "$hjc" compile "$@" -o "$tmp/out.h5" >"$tmp/log" 2>&1 || { cat "$tmp/log" >&2; exit 1; }
grep -E ' steps, ' "$tmp/log" | tail -1
perf script -i "$tmp/perf.data" -F comm,tid,ip,sym 2>/dev/null | python3 -c '
import collections, re, sys

# (phase, pattern on a frame symbol), tried in this order on each frame from the innermost out
PHASES = [
    ("file: shuffle, deflate, HDF5", r"write_value_file|filtered_chunk|deflate|^H5"),
    ("snapshots (copies of V)", r"GroupSolver(?:<\w+>)?::(?:solve\(\)::\{lambda|copy_out)"),
    ("WENO5/ENO derivatives", r"weno5_|eno[23]_|upwind1_|kernel_row"),
    ("edge ghosts", r"ghost_rows|ghost_range|EdgeRule|fill_padded_axis|stencil_rows_along|edge_"),
    ("Hamiltonian", r"hamiltonian_row|add_factor|alpha_row"),
    ("local bounds", r"clip_to_reach|near_binding|near_of_slab|add_rise|dilate|local_bounds"),
    ("projection, step bounds, NaN check", r"finish_block|gra_project|clip_to_range|mark_binding|any_nan|fold_claims"),
    ("CFL step (alpha maxima)", r"next_step|update_alpha|cfl_step|alpha_max"),
    ("time-dependent coefficients", r"evaluate_coefficients"),
    ("block loop (inlined kernels)", r"GroupSolver(?:<\w+>)?::rk_stage|block_derivatives"),
    ("thread pool: waiting, waking", r"ThreadPool::|spin_until|futex|sched_yield|__sched_yield"),
    ("setup: fields, stages", r"compile_stage|GroupSolver(?:<\w+>)?::setup|materialize|evaluate_field|Evaluator"),
    ("parse, check, plan", r"parse_file|parse_source|build_model|plan_spec|make_plan|validate|check_model"),
    ("setup: other (allocation, copies)", r"solve_plan|hjc::solve\b|solve_group"),
]
compiled = [(n, re.compile(p)) for n, p in PHASES]
counts = collections.Counter()
total = 0
stack = []
def flush():
    global total
    if not stack:
        return
    total += 1
    for sym in stack:
        for name, pat in compiled:
            if pat.search(sym):
                counts[name] += 1
                return
    counts["other (libc, kernel, start-up)"] += 1
for line in sys.stdin:
    line = line.rstrip("\n")
    if not line.strip():
        flush(); stack = []
        continue
    if not line.startswith((" ", "\t")):
        flush(); stack = []
        continue
    parts = line.split(None, 1)
    stack.append(parts[1] if len(parts) > 1 else "")
flush()
print()
print("| phase | share of samples |")
print("|---|---|")
for name, _ in PHASES + [("other (libc, kernel, start-up)", None)]:
    if counts[name]:
        print(f"| {name} | {100.0 * counts[name] / total:.1f}% |")
print(f"| (samples) | {total} |")
'
