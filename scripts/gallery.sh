#!/usr/bin/env bash
# The paper's examples as a gallery: for Counter-Example 1 and Examples 1, 2
# (the warehouse story) and 3 (dosing), compiles the spec, prints its plan,
# simulates the closed loop from chosen starts, draws V with the traces,
# certifies V against the spec, and writes docs/examples.md with the
# pictures under docs/img/gallery/. Run from anywhere, after a build
# (bash scripts/test.sh or scripts/example.sh); about 3 minutes on two cores.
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

# example NAME FILE SPEC "COMPILE FLAGS" "PLOT FLAGS" "START1;START2;..." TITLE
example() {
  local name=$1 file=$2 spec=$3 cflags=$4 pflags=$5 starts=$6 title=$7
  local h5="$work/$name.h5"
  echo "gallery: $name" >&2
  {
    echo "## $title"
    echo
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

cat > "$out" <<'HEAD'
# Gallery: the paper's examples

Produced by `bash scripts/gallery.sh` (do not edit by hand): for each
example, the spec, the plan hjc compiles it into, the compile summary with
its wall time, closed loops under the worst-case disturbance
(`docs/simulate.md`), a picture of V with those traces, and the Monte-Carlo
certification of V against the spec. Times are of the machine the script
last ran on (two cores).

HEAD

example line specs/line.stl gra "" "" "x=-2;x=1.5" \
  "Counter-Example 1: reach or end below 1, on a line"
example drone specs/drone.stl comm_or_land "" "" "px=3,py=3;px=0,py=0" \
  "Example 1: the drone, reach the pad or stay in range"
example story specs/warehouse_story.stl either "" "--slice bx=9,by=2.5" "ax=3,ay=2.5,bx=9,by=2.5" \
  "Example 2: the warehouse story, A or B at the shelf"
example patient specs/patient.stl dosing "--nodes 21" "--slice D2=0,Y=0" "D1=0,D2=0,E=0,Y=0;D1=2,D2=2,E=1,Y=2" \
  "Example 3: dosing with infusion sessions"

mv "$out" docs/examples.md
echo "gallery: wrote docs/examples.md and $img/" >&2
