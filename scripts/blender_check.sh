#!/usr/bin/env bash
# Imports a shellmorph animation into Blender (headless, its own glTF
# importer) and checks that every morph target became a shape key and that
# the animation plays them: one key at a time, each at weight 1 on its own
# frame.
#
#   scripts/blender_check.sh [FILE.glb|FILE.gltf]...
#
# Without files it writes three with build/shellmorph (or $SHELLMORPH): the
# sample tube bending by 90 degrees in 9 frames (.glb), the sample box being
# pulled in 5 frames (.gltf, sparse targets for the pinned face), and the
# textured box of tests/golden being stretched (.glb: UVs, vertex colors,
# material, embedded PNG, node transforms).
# Installs blender and python3-numpy with apt-get when blender is missing
# (root, or sudo). Not part of the test suite: Blender is a large package and
# takes seconds to start.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

if ! command -v blender >/dev/null 2>&1; then
  echo "blender_check: blender is missing; installing blender and python3-numpy" >&2
  sudo=""
  [[ $(id -u) -ne 0 ]] && sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq blender python3-numpy >/dev/null
fi

files=("$@")
if [[ ${#files[@]} -eq 0 ]]; then
  work=$(mktemp -d "${TMPDIR:-/tmp}/blender_check.XXXXXX")
  trap 'rm -rf "$work"' EXIT
  shellmorph=${SHELLMORPH:-$here/build/shellmorph}
  samples=$here/samples
  export OPENBLAS_NUM_THREADS=1
  "$shellmorph" interpolate "$samples/tube.obj" "$samples/tube_bent90.obj" \
    --pins "$samples/tube_pins.txt" --frames 9 -o "$work/tube_bent90.glb"
  "$shellmorph" interpolate "$samples/box.obj" "$samples/box_pulled.obj" \
    --pins "$samples/box_pins.txt" --frames 5 -o "$work/box_pulled.gltf"
  golden=$here/tests/golden
  "$shellmorph" interpolate "$golden/textured_box.gltf" "$golden/textured_box_stretched.gltf" \
    --pins "$golden/textured_box_pins.txt" --frames 5 -o "$work/textured_box.glb"
  files=("$work/tube_bent90.glb" "$work/box_pulled.gltf" "$work/textured_box.glb")
fi

status=0
for file in "${files[@]}"; do
  echo "== $file"
  # Blender prints its own start-up and importer chatter; our lines start with
  # "check:". With pipefail, Blender's exit code (1 on a failed check) counts.
  if ! blender -b --factory-startup --python-exit-code 1 \
      --python "$here/scripts/blender_check.py" -- "$file" 2>&1 | grep '^check:'; then
    status=1
  fi
done
exit $status
