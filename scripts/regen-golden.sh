#!/usr/bin/env bash
# Regenerates the golden outputs under tests/golden/: the textured keyframes
# (tests/golden/make_textured_box.py) and one animation per line of
# tests/golden/cases.txt, each checked by the glTF-Validator. Run it after a
# change that is meant to change the output, look at what changed
# (`shellmorph compare OLD NEW` names it), and commit the new files.
#
#   scripts/regen-golden.sh [PATH_TO_shellmorph]     # default: build/shellmorph
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
shellmorph=${1:-$here/build/shellmorph}
golden=$here/tests/golden
export OPENBLAS_NUM_THREADS=1 LC_ALL=C

python3 "$golden/make_textured_box.py" "$golden"
while IFS='|' read -r output source target pins frames fps; do
  output=$(echo "$output" | xargs)
  [[ -z $output || $output == \#* ]] && continue
  source=$(echo "$source" | xargs) target=$(echo "$target" | xargs)
  pins=$(echo "$pins" | xargs) frames=$(echo "$frames" | xargs) fps=$(echo "$fps" | xargs)
  args=(interpolate "$here/$source" "$here/$target" -o "$golden/$output" --frames "$frames" --fps "$fps")
  [[ $pins != - ]] && args+=(--pins "$here/$pins")
  "$shellmorph" "${args[@]}"
  node "$here/tests/validate_gltf.js" "$golden/$output"
done <"$golden/cases.txt"
