#!/usr/bin/env bash
# Quick start, part 1: install, build, and interpolate the bent-tube sample
# (a tube bent by 180 degrees) into tube.glb in the current directory.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/scripts/build.sh"
"$here/build/shellmorph" interpolate "$here/samples/tube.obj" "$here/samples/tube_bent180.obj" \
  --pins "$here/samples/tube_pins.txt" --frames 24 -o tube.glb
echo "wrote $(pwd)/tube.glb: 24 frames of the tube bending by 180 degrees" >&2
