#!/usr/bin/env bash
# End-to-end: shellmorph preview draws a contact sheet of the requested size
# from an animation interpolate wrote; bad requests fail with the documented
# exit codes.
#
#   bash preview.sh PATH_TO_shellmorph PROJECT_SOURCE_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.bash"
cli_setup "$@"

#! The width and height in a PNG's IHDR chunk, as "WxH".
png_size() {
  python3 -c 'import struct,sys; d=open(sys.argv[1],"rb").read(24); assert d[:8]==b"\x89PNG\r\n\x1a\n" and d[12:16]==b"IHDR"; print("%dx%d" % struct.unpack(">II", d[16:24]))' "$1"
}

"$SHELLMORPH" interpolate "$SAMPLES/tube.obj" "$SAMPLES/tube_bent90.obj" --pins "$SAMPLES/tube_pins.txt" \
  --frames 6 -o "$WORK/tube.glb" --quiet
expect_success "preview --frames 4 --size 400x120 --compare-linear: exit 0" \
  -- "$SHELLMORPH" preview "$WORK/tube.glb" -o "$WORK/sheet.png" --frames 4 --size 400x120 \
  --compare-linear || true
check "  ... a 400x120 PNG" -- test "$(png_size "$WORK/sheet.png")" = 400x120
expect_success "preview with the defaults" -- "$SHELLMORPH" preview "$WORK/tube.glb" -o "$WORK/default.png" || true
run_command "$SHELLMORPH" preview "$WORK/tube.glb" -o "$WORK/all.png" --frames 8
check "--frames 8 of a 6-frame animation: exit 0 and a warning" \
  -- bash -c "test $RC -eq 0 && grep -q '^warning: .*6 frames' '$ERR_FILE'"
check "  ... the default size 1600x240" -- test "$(png_size "$WORK/all.png")" = 1600x240

expect_failure 1 "-o" -- "$SHELLMORPH" preview "$WORK/tube.glb"
expect_failure 1 "--size" -- "$SHELLMORPH" preview "$WORK/tube.glb" -o "$WORK/x.png" --size 100
expect_failure 1 "--frames" -- "$SHELLMORPH" preview "$WORK/tube.glb" -o "$WORK/x.png" --frames 0
expect_failure 2 "missing.glb" -- "$SHELLMORPH" preview "$WORK/missing.glb" -o "$WORK/x.png"
expect_failure 2 "tube.obj" "expected .glb or .gltf" -- "$SHELLMORPH" preview "$SAMPLES/tube.obj" -o "$WORK/x.png"
expect_failure 4 "cannot write" -- "$SHELLMORPH" preview "$WORK/tube.glb" -o "$WORK/no/x.png"

if report=$(node "$PROJECT/tests/validate_gltf.js" "$WORK/tube.glb" 2>&1); then
  pass "glTF-Validator: $(head -n 1 <<<"$report" | sed "s#$WORK/##")"
else
  fail "glTF-Validator: ${report//$WORK\//}"
fi
cli_finish
