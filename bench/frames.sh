#!/usr/bin/env bash
# Per-frame iterations and seconds of `shellmorph interpolate` on the samples
# and, when ../shared/data is there, on the real keyframe pairs.
#
#   bench/frames.sh [FRAMES]        (after ./scripts/build.sh; default 24 frames)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
tool="$here/build/shellmorph"
frames=${1:-24}
data="$here/../shared/data"
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

run() {
  local name=$1; shift
  local start end
  start=$(date +%s.%N)
  "$tool" interpolate "$@" --frames "$frames" -o "$work/$name.glb" -v 2>"$work/$name.log"
  end=$(date +%s.%N)
  awk -v name="$name" -v wall="$(echo "$end - $start" | bc)" '
    /^frame/ { for (f = 1; f <= NF; ++f) { split($f, kv, "="); value[kv[1]] = kv[2] }
               s = $NF; sub("s", "", s)
               n++; it += value["iterations"]; fa += value["factorizations"]; cg += value["cg"]
               sec += s
               if (value["iterations"] > maxit) maxit = value["iterations"]; if (s > maxs) maxs = s }
    END { printf "%-10s %6d %8.2f %6d %10.2f %6.1f %8.3f %8.3f %8.2f\n", name, n, it / n, maxit, fa / n, cg / n, sec / n, maxs, wall }' \
    "$work/$name.log"
}

echo "$frames frames ($((frames - 2)) solved); s/frame: solve time per frame; wall_s: whole run with I/O"
printf "%-10s %6s %8s %6s %10s %6s %8s %8s %8s\n" case frames iters max_it factoriz cg s/frame max_s wall_s
run box "$here/samples/box.obj" "$here/samples/box_pulled.obj" --pins "$here/samples/box_pins.txt"
run tube90 "$here/samples/tube.obj" "$here/samples/tube_bent90.obj" --pins "$here/samples/tube_pins.txt"
run tube180 "$here/samples/tube.obj" "$here/samples/tube_bent180.obj" --pins "$here/samples/tube_pins.txt"
if [ -d "$data" ]; then
  run finger "$data/finger0.ply" "$data/finger1.ply" --pins "$data/finger_pins.txt"
  run cactus "$data/cactus0.ply" "$data/cactus18.ply" --pins "$data/cactus_pins.txt"
fi
