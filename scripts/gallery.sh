#!/usr/bin/env bash
# The paper's examples as a gallery: for Counter-Example 1 and Examples 1, 2
# (the warehouse story) and 3 (dosing), and the 6-D quadrotor beyond the
# paper, compiles the spec, prints its plan, simulates the closed loop from
# chosen starts, draws V with the traces, certifies V against the spec, and
# writes docs/examples.md with the pictures under docs/img/gallery/ (for the
# quadrotor also what a finer grid would need). Run from anywhere, after a
# build (bash scripts/test.sh or scripts/example.sh); about 4 minutes on two
# cores.
#
#   bash scripts/gallery.sh [--samples N]     (certification samples; default 200)
set -euo pipefail
cd "$(dirname "$0")/.."
HJC=${HJC:-./build/cli/hjc}
SAMPLES=200
if [ "${1:-}" = "--samples" ]; then SAMPLES=$2; fi
[ -x "$HJC" ] || { echo "gallery: build hjc first (bash scripts/test.sh)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
img=docs/img/gallery
mkdir -p "$img"
out="$work/examples.md"

# example NAME FILE SPEC "COMPILE FLAGS" "PLOT FLAGS" "START1;START2;..." TITLE [INTRO]
example() {
  local name=$1 file=$2 spec=$3 cflags=$4 pflags=$5 starts=$6 title=$7 intro=${8:-}
  local h5="$work/$name.h5"
  echo "gallery: $name" >&2
  {
    echo "## $title"
    echo
    if [ -n "$intro" ]; then
      echo "$intro" | fold -s -w 76 | sed 's/ *$//'
      echo
    fi
    echo "\`$file\`, spec \`$spec\`:"
    echo
    echo '```'
    grep -v '^\s*#' "$file" | sed '/^\s*$/d'
    echo '```'
    echo
    echo "### The plan (\`hjc plan $file --spec $spec\`)"
    echo
    echo '```'
    "$HJC" plan "$file" --spec "$spec"
    echo '```'
    echo
    echo "### Compiled (\`hjc compile $file --spec $spec $cflags\`)"
    echo
    echo '```'
    "$HJC" compile "$file" --spec "$spec" $cflags -o "$h5" 2>&1 | grep -v '^stage' | sed "s|$work/||"
    echo '```'
    echo
    echo "### Closed loops (\`hjc simulate\`, worst-case disturbance)"
    echo
    echo '```'
  } >> "$out"
  local traces=() i=0
  IFS=';' read -ra list <<< "$starts"
  for s in "${list[@]}"; do
    i=$((i + 1))
    "$HJC" simulate "$h5" --from "$s" -o "$work/$name-$i.csv" | sed "s|$work/||" >> "$out"
    traces+=(--trace "$work/$name-$i.csv")
  done
  {
    echo '```'
    echo
    "$HJC" plot "$h5" $pflags "${traces[@]}" -o "$img/$name.png" > /dev/null
    echo "![$title: V with the closed-loop traces](img/gallery/$name.png)"
    echo
    echo "### Certification (\`hjc certify --samples $SAMPLES --margin 0.1\`)"
    echo
    echo '```'
    "$HJC" certify "$h5" --samples "$SAMPLES" --margin 0.1 --quiet
    echo '```'
    echo
  } >> "$out"
}

# memory FILE SPEC NODES: what the spec would need on NODES per axis, with its
# own snapshots and with only each stage's ends (`--every` the horizon):
# `hjc compile --max-memory 1G` refuses before solving and says how much, and
# how many machines of 128 GiB that is.
memory() {
  local file=$1 spec=$2 nodes=$3 horizon=$4
  local cmd="compile $file --spec $spec --nodes $nodes --max-memory 1G"
  local need_all need_ends
  {
    echo "### On $nodes nodes per axis (\`hjc $cmd\`)"
    echo
    echo '```'
    echo "\$ hjc $cmd"
    "$HJC" $cmd -o "$work/refused.h5" 2>&1 | tee "$work/need_all" || true
    echo "\$ hjc $cmd --every $horizon"
    "$HJC" $cmd --every "$horizon" -o "$work/refused.h5" 2>&1 | tee "$work/need_ends" || true
    echo '```'
    echo
  } >> "$out"
  # "needs about 654.73 GiB" -> GiB
  gib() { grep -oE 'needs about [0-9.]+ [KMGT]iB' "$1" |
          awk '{ f = ($4 == "KiB") ? 1 / 1048576 : ($4 == "MiB") ? 1 / 1024 : ($4 == "TiB") ? 1024 : 1; print $3 * f }'; }
  need_all=$(gib "$work/need_all")
  need_ends=$(gib "$work/need_ends")
  awk -v a="$need_all" -v e="$need_ends" -v n="$nodes" 'function up(x) { return (x == int(x)) ? x : int(x) + 1 }
    BEGIN { printf "On %d nodes per axis the spec needs the memory of %d machines of 128 GiB (%.1f GiB), %d with only each stage'"'"'s ends kept (%.1f GiB).\n\n",
            n, up(a / 128), a, up(e / 128), e }' >> "$out"
}

cat > "$out" <<'HEAD'
# Gallery: the paper's examples

Produced by `bash scripts/gallery.sh` (do not edit by hand): for each
example, the spec, the plan hjc compiles it into, the compile summary with
its wall time, closed loops under the worst-case disturbance
(`docs/simulate.md`), a picture of V with those traces, and the Monte-Carlo
certification of V against the spec. Times are of the machine the script
last ran on (two cores). The last example is not the paper's: a 6-D
quadrotor, with what its spec would need on a finer grid.

HEAD

example line specs/line.stl gra "" "" "x=-2;x=1.5" \
  "Counter-Example 1: reach or end below 1, on a line"
example drone specs/drone.stl comm_or_land "" "" "px=3,py=3;px=0,py=0" \
  "Example 1: the drone, reach the pad or stay in range"
example story specs/warehouse_story.stl either "" "--slice bx=9,by=2.5" "ax=3,ay=2.5,bx=9,by=2.5" \
  "Example 2: the warehouse story, A or B at the shelf"
example patient specs/patient.stl dosing "--nodes 21" "--slice D2=0,Y=0" "D1=0,D2=0,E=0,Y=0;D1=2,D2=2,E=1,Y=2" \
  "Example 3: dosing with infusion sessions"
example quad6d specs/quad6d.stl land "" "--slice vx=0,vy=0,phi=0,omega=0" \
  "x=3,vx=0,y=3,vy=0,phi=0,omega=0;x=-3,vx=-3,y=3,vy=2,phi=0,omega=0" \
  "Beyond the paper: a planar quadrotor lands on a pad, 6-D" \
  "helperOC's planar quadrotor (Quad6D, with its default mass, arm, inertia and thrust limits, without its drag terms) must land on the pad, over it within 1 m, slower than 1 m/s and within 0.5 rad of level, within 3 s, never touching the side walls, the floor or the ceiling, whatever a gust of up to 0.5 m/s^2 on each axis does. Its two rotor thrusts are the controls; the attitude axis is periodic. V(x, 0) > 0 where the thrusts can guarantee that. The spec's grid has 9 to 11 nodes per axis (882,090 in all), computed in single precision: a smoke-test resolution, about 20 s on two cores, on which V is a sketch: the certification below says how far to trust it. The picture is the slice at rest and level."
memory specs/quad6d.stl land 41 3

mv "$out" docs/examples.md
echo "gallery: wrote docs/examples.md and $img/" >&2
