#!/usr/bin/env bash
# End-to-end: `shellmorph interpolate` on the samples writes valid, complete,
# deterministic glTF files, and nothing else.
#
#   bash interpolate_samples.sh PATH_TO_shellmorph PROJECT_SOURCE_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.bash"
cli_setup "$@"

FIRST=$WORK/first
SECOND=$WORK/second
mkdir -p "$FIRST" "$SECOND"

# name | source | target | pins | frames | fps ("" = default 24). The frame
# counts are ones at which every frame converges (no warning expected).
CASES=(
  "box_5.glb|box.obj|box_pulled.obj|box_pins.txt|5|24"
  "box_3.gltf|box.obj|box_pulled.obj|box_pins.txt|3|12.5"
  "bent90_5.glb|tube.obj|tube_bent90.obj|tube_pins.txt|5|30"
  "bent90_7.gltf|tube.obj|tube_bent90.obj|tube_pins.txt|7|"
  "bent180_9.glb|tube.obj|tube_bent180.obj|tube_pins.txt|9|60"
  "bent180_9.gltf|tube.obj|tube_bent180.obj|tube_pins.txt|9|0.5"
)

#! The glTF JSON of FILE (.gltf or the JSON chunk of a .glb) checked against
#! the animation layout: FRAMES-1 morph targets, FRAMES key times k/FPS.
check_layout() {
  local file=$1 frames=$2 fps=$3
  python3 - "$file" "$frames" "$fps" <<'EOF'
import json, struct, sys
path, frames, fps = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
data = open(path, "rb").read()
if path.endswith(".glb"):
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF" and version == 2, "bad GLB header"
    assert length == len(data), "GLB length %d, file has %d bytes" % (length, len(data))
    chunk_length, chunk_type = struct.unpack_from("<I4s", data, 12)
    assert chunk_type == b"JSON", "first chunk is not JSON"
    gltf = json.loads(data[20:20 + chunk_length])
else:
    gltf = json.loads(data)
primitive = gltf["meshes"][0]["primitives"][0]
targets = len(primitive.get("targets", []))
assert targets == frames - 1, "%d morph targets, expected %d" % (targets, frames - 1)
animation = gltf["animations"][0]
sampler = animation["samplers"][animation["channels"][0]["sampler"]]
times = gltf["accessors"][sampler["input"]]
assert times["count"] == frames, "%d key times, expected %d" % (times["count"], frames)
end = (frames - 1) / fps
assert abs(times["max"][0] - end) <= 1e-6 * end, "last key time %r, expected %r" % (times["max"][0], end)
assert animation["channels"][0]["target"]["path"] == "weights"
EOF
}

FILES=()
for entry in "${CASES[@]}"; do
  IFS='|' read -r name source target pins frames fps <<<"$entry"
  args=("$SAMPLES/$source" "$SAMPLES/$target" --pins "$SAMPLES/$pins" --frames "$frames")
  [[ -n $fps ]] && args+=(--fps "$fps")
  for dir in "$FIRST" "$SECOND"; do
    expect_success "interpolate $source -> $target --frames $frames${fps:+ --fps $fps} -o $(basename "$dir")/$name: exit 0, no warning" \
      -- "$SHELLMORPH" interpolate "${args[@]}" -o "$dir/$name" || true
    check "  ... nothing on stdout" -- test ! -s "$OUT_FILE"
  done
  check "  ... $name written" -- test -s "$FIRST/$name"
  if cmp -s "$FIRST/$name" "$SECOND/$name"; then
    pass "  ... two runs give byte-identical $name"
  else
    fail "  ... two runs give different $name: $(cmp "$FIRST/$name" "$SECOND/$name" 2>&1 || true)"
  fi
  if layout=$(check_layout "$FIRST/$name" "$frames" "${fps:-24}" 2>&1); then
    pass "  ... $name has $((frames - 1)) morph targets and key times k/${fps:-24}"
  else
    fail "  ... $name layout: $(tail -n 1 <<<"$layout")"
  fi
  FILES+=("$FIRST/$name")
done

# --verbose: one line per solved frame (the in-betweens 1..N-2; the keyframes
# are not solved) on stderr, still nothing on stdout.
run_command "$SHELLMORPH" interpolate "$SAMPLES/box.obj" "$SAMPLES/box_pulled.obj" \
  --pins "$SAMPLES/box_pins.txt" --frames 4 -v -o "$FIRST/verbose.glb"
lines=$(grep -c '^frame [0-9]*/3 ' "$ERR_FILE" || true)
if [[ $RC -eq 0 && ! -s $OUT_FILE && $lines -eq 2 ]]; then
  pass "interpolate -v --frames 4: exit 0, 2 'frame k/3' lines on stderr, empty stdout"
else
  fail "interpolate -v --frames 4: exit $RC, $lines frame lines, stdout $(wc -c <"$OUT_FILE") bytes"
  show_output
fi
FILES+=("$FIRST/verbose.glb")

# An existing output is replaced by the new animation (same bytes as a fresh
# write), with the --output=FILE and --frames=N spellings.
make_sentinel "$FIRST/replaced.glb"
cp "$FIRST/box_5.glb" "$WORK/expected.glb" || : >"$WORK/expected.glb"
expect_success "interpolate --output=EXISTING.glb --frames=5 --fps=24: exit 0" \
  -- "$SHELLMORPH" interpolate "$SAMPLES/box.obj" "$SAMPLES/box_pulled.obj" \
  --pins="$SAMPLES/box_pins.txt" --frames=5 --fps=24 --output="$FIRST/replaced.glb" || true
check "  ... the existing file now holds the same bytes as a fresh write" \
  -- cmp -s "$FIRST/replaced.glb" "$WORK/expected.glb"
FILES+=("$FIRST/replaced.glb")

# Every written file passes the Khronos glTF-Validator with zero errors.
for file in "${FILES[@]}"; do
  if report=$(node "$PROJECT/tests/validate_gltf.js" "$file" 2>&1); then
    pass "glTF-Validator: $(head -n 1 <<<"$report" | sed "s#$WORK/##")"
  else
    fail "glTF-Validator: ${report//$WORK\//}"
  fi
done

for dir in "$FIRST" "$SECOND"; do
  stray=$(stray_temporaries "$dir")
  check "no temporary files (*.tmp-*) left in $(basename "$dir")/${stray:+: $stray}" -- test -z "$stray"
done

cli_finish
