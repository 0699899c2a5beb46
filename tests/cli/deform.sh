#!/usr/bin/env bash
# End-to-end: `shellmorph deform` drags handles, solves the example weights,
# writes the mesh in the format of its extension (or an animation with
# --steps), prints its JSON report, agrees with `energy` on the same state,
# and refuses bad input without writing anything.
#
#   bash deform.sh PATH_TO_shellmorph PROJECT_SOURCE_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.bash"
cli_setup "$@"

BOX=$SAMPLES/box.obj
PULLED=$SAMPLES/box_pulled.obj
TUBE=$SAMPLES/tube.obj
BENT=$SAMPLES/tube_bent90.obj
HALF=$SAMPLES/tube_bent45.obj

#! handles_from MESH OUT VERTEX...: a handle file holding each VERTEX at its
#! position in MESH (an OBJ).
handles_from() {
  python3 - "$@" <<'PY'
import sys
mesh, out, wanted = sys.argv[1], sys.argv[2], [int(v) for v in sys.argv[3:]]
points = [l.split()[1:4] for l in open(mesh) if l.startswith("v ")]
with open(out, "w") as f:
    f.write("# handles from %s\n" % mesh)
    for v in wanted:
        f.write("%d %s %s %s\n" % (v, *points[v]))
PY
}

#! json_field FILE EXPRESSION: evaluates EXPRESSION on the JSON line in FILE (as r).
json_field() {
  python3 -c 'import json, sys; r = json.loads(open(sys.argv[1]).read()); print(eval(sys.argv[2]))' "$1" "$2"
}

#! The tube's free end: the vertices farthest along its axis (y, as made by
#! make_samples.py), which tube_pins.txt does not hold.
FREE_END=$(python3 - "$TUBE" "$SAMPLES/tube_pins.txt" <<'PY'
import sys
points = [list(map(float, l.split()[1:4])) for l in open(sys.argv[1]) if l.startswith("v ")]
axis = max(range(3), key=lambda d: max(p[d] for p in points) - min(p[d] for p in points))
top = max(p[axis] for p in points)
print(" ".join(str(v) for v, p in enumerate(points) if abs(p[axis] - top) < 1e-9))
PY
)
# shellcheck disable=SC2086
handles_from "$PULLED" "$WORK/box_handles.txt" 0 1 2 3 4 5 6 7
# shellcheck disable=SC2086
handles_from "$HALF" "$WORK/tube_half.txt" $FREE_END
# shellcheck disable=SC2086
handles_from "$BENT" "$WORK/tube_full.txt" $FREE_END

# The box with every vertex on its example: alpha = 1, E = 0.
expect_success "deform box --example box_pulled, every vertex a handle" \
  -- "$SHELLMORPH" deform "$BOX" --example "$PULLED" --handles "$WORK/box_handles.txt" \
  -o "$WORK/box.obj" || true
cp "$OUT_FILE" "$WORK/box.json"
check "  ... alpha is 1 and the energy 0: $(cat "$WORK/box.json")" \
  -- test "$(json_field "$WORK/box.json" 'abs(r["alpha"][0] - 1) < 1e-9 and r["energy"]["total"] < 1e-20 and r["converged"]')" = True
check "  ... the report has alpha, energy, iterations, converged" \
  -- test "$(json_field "$WORK/box.json" 'list(r) == ["alpha", "energy", "iterations", "converged"] and list(r["energy"]) == ["stretch", "bend", "volume", "total"]')" = True

# The tube's free end dragged to where the 45-degree bend puts it: an
# in-between weight (the 45 degree pose is near alpha = 0.5 of the 90 one).
expect_success "deform tube --example tube_bent90, free end at the 45-degree pose" \
  -- "$SHELLMORPH" deform "$TUBE" --example "$BENT" --handles "$WORK/tube_half.txt" \
  --pins "$SAMPLES/tube_pins.txt" -o "$WORK/tube_half.obj" || true
cp "$OUT_FILE" "$WORK/tube_half.json"
ALPHA=$(json_field "$WORK/tube_half.json" 'repr(r["alpha"][0])')
check "  ... alpha $ALPHA is between 0.4 and 0.6, converged" \
  -- test "$(json_field "$WORK/tube_half.json" '0.4 < r["alpha"][0] < 0.6 and r["converged"]')" = True
run_command "$SHELLMORPH" energy "$TUBE" "$BENT" "$WORK/tube_half.obj" --t "$ALPHA"
cp "$OUT_FILE" "$WORK/energy.json"
check "  ... energy TUBE BENT RESULT --t ALPHA prints the same terms as deform (within 1e-4)" \
  -- python3 -c '
import json, sys
a = json.load(open(sys.argv[1]))["energy"]; b = json.load(open(sys.argv[2]))
# 1e-4: the mesh readers hold coordinates as floats (about 1e-7 relative).
sys.exit(0 if all(abs(a[k] - b[k]) <= 1e-4 * max(b["total"], 1e-300) for k in b) else "%r vs %r" % (a, b))' \
  "$WORK/tube_half.json" "$WORK/energy.json"

# Handles on the full bend: alpha near 1.
expect_success "deform tube, free end at the 90-degree pose" \
  -- "$SHELLMORPH" deform "$TUBE" --example "$BENT" --handles "$WORK/tube_full.txt" \
  --pins "$SAMPLES/tube_pins.txt" -o "$WORK/tube_full.ply" || true
check "  ... alpha $(json_field "$OUT_FILE" 'r["alpha"][0]') is within 0.02 of 1" \
  -- test "$(json_field "$OUT_FILE" 'abs(r["alpha"][0] - 1) < 0.02')" = True

# --alpha fixes the weights.
expect_success "deform tube --alpha 0.45" \
  -- "$SHELLMORPH" deform "$TUBE" --example "$BENT" --handles "$WORK/tube_half.txt" \
  --pins "$SAMPLES/tube_pins.txt" --alpha 0.45 -o "$WORK/tube_fixed.off" || true
check "  ... reports alpha [0.45] and a higher energy than the solved weight" \
  -- test "$(python3 -c '
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
print(a["alpha"] == [0.45] and a["energy"]["total"] > b["energy"]["total"])' "$OUT_FILE" "$WORK/tube_half.json")" = True

# Every output format reads back as a usable mesh; glTF passes the validator.
for out in box.obj tube_full.ply tube_fixed.off; do
  expect_success "check $out (the written mesh reads back)" -- "$SHELLMORPH" check "$WORK/$out" || true
done
for out in still.gltf still.glb; do
  expect_success "deform -o $out" \
    -- "$SHELLMORPH" deform "$TUBE" --example "$BENT" --handles "$WORK/tube_half.txt" \
    --pins "$SAMPLES/tube_pins.txt" -o "$WORK/$out" || true
  if report=$(node "$PROJECT/tests/validate_gltf.js" "$WORK/$out" 2>&1); then
    pass "  ... glTF-Validator: $(head -n 1 <<<"$report" | sed "s#$WORK/##")"
  else
    fail "  ... glTF-Validator: ${report//$WORK\//}"
  fi
done

# --steps K: an animation of K + 1 frames, the last the deformed mesh.
expect_success "deform --steps 4 -o drag.glb" \
  -- "$SHELLMORPH" deform "$BOX" --example "$PULLED" --handles "$WORK/box_handles.txt" \
  --steps 4 -o "$WORK/drag.glb" || true
if report=$(node "$PROJECT/tests/validate_gltf.js" "$WORK/drag.glb" 2>&1); then
  pass "  ... glTF-Validator: $(head -n 1 <<<"$report" | sed "s#$WORK/##")"
else
  fail "  ... glTF-Validator: ${report//$WORK\//}"
fi
check "  ... 4 morph targets, one per step" -- python3 -c '
import json, struct, sys
data = open(sys.argv[1], "rb").read()
length = struct.unpack("<I", data[12:16])[0]
gltf = json.loads(data[20:20 + length])
targets = gltf["meshes"][0]["primitives"][0]["targets"]
sys.exit(0 if len(targets) == 4 else "%d targets" % len(targets))' "$WORK/drag.glb"

# Self-intersections: the tube's free end dragged back to its middle, beside
# the wall, the bend example's weight free: the warning names the steps whose
# shape `shellmorph check` finds self-intersecting (each step read back from
# the animation), and one step is "the deformed surface".
python3 - "$TUBE" "$FREE_END" "$WORK/tube_back.txt" <<'PY'
import sys
points = [list(map(float, l.split()[1:4])) for l in open(sys.argv[1]) if l.startswith("v ")]
free = [int(v) for v in sys.argv[2].split()]
axis = max(range(3), key=lambda d: max(p[d] for p in points) - min(p[d] for p in points))
side = (axis + 1) % 3
with open(sys.argv[3], "w") as f:
    for v in free:
        p = list(points[v])
        p[axis] /= 4  # a quarter of the way from the pinned end
        p[side] += 0.5  # its centre on the wall
        f.write("%d %.9g %.9g %.9g\n" % (v, *p))
PY
run_command "$SHELLMORPH" deform "$TUBE" --example "$BENT" --pins "$SAMPLES/tube_pins.txt" \
  --handles "$WORK/tube_back.txt" --steps 4 -o "$WORK/back.glb"
check "the free end dragged into the tube's middle in 4 steps: exit 0" -- test "$RC" = 0
crossing_warning=$(grep 'self-intersect' "$ERR_FILE" || true)
python3 - "$WORK/back.glb" "$WORK/back_step" <<'PY'
import json, struct, sys
data = open(sys.argv[1], "rb").read()
length = struct.unpack_from("<I", data, 12)[0]
gltf = json.loads(data[20:20 + length])
binary = data[20 + length + 8:]
def view(index, offset, count, fmt):
    v = gltf["bufferViews"][index]
    return struct.unpack_from("<%d%s" % (count, fmt), binary, v.get("byteOffset", 0) + offset)
def read(i):
    a = gltf["accessors"][i]
    width = {"SCALAR": 1, "VEC3": 3}[a["type"]]
    fmt = {5126: "f", 5125: "I", 5123: "H", 5121: "B"}[a["componentType"]]
    n = a["count"] * width
    values = list(view(a["bufferView"], a.get("byteOffset", 0), n, fmt)) if "bufferView" in a else [0.0] * n
    if "sparse" in a:
        s = a["sparse"]
        ifmt = {5125: "I", 5123: "H", 5121: "B"}[s["indices"]["componentType"]]
        idx = view(s["indices"]["bufferView"], s["indices"].get("byteOffset", 0), s["count"], ifmt)
        val = view(s["values"]["bufferView"], s["values"].get("byteOffset", 0), s["count"] * 3, "f")
        for k, j in enumerate(idx):
            values[3 * j:3 * j + 3] = val[3 * k:3 * k + 3]
    return values
primitive = gltf["meshes"][0]["primitives"][0]
base = read(primitive["attributes"]["POSITION"])
faces = read(primitive["indices"])
for step, target in enumerate(primitive["targets"], 1):
    delta = read(target["POSITION"])
    with open("%s%d.obj" % (sys.argv[2], step), "w") as out:
        for j in range(0, len(base), 3):
            out.write("v %.9g %.9g %.9g\n" % tuple(base[j + d] + delta[j + d] for d in range(3)))
        for j in range(0, len(faces), 3):
            out.write("f %d %d %d\n" % tuple(faces[j + d] + 1 for d in range(3)))
PY
checked=""
for step in 1 2 3 4; do
  if "$SHELLMORPH" check "$WORK/back_step$step.obj" 2>&1 | grep -q 'self-intersections: [0-9]'; then
    checked="$checked $step"
  fi
done
check "  ... check finds self-intersecting steps ($checked)" -- test -n "$checked"
check "  ... and the warning names them: 'warning: steps 1-4 self-intersect' or as many" -- python3 - "$checked" "$crossing_warning" <<'PY'
import re, sys
steps = [int(s) for s in sys.argv[1].split()]
runs = []
for s in steps:
    if runs and runs[-1][1] == s - 1:
        runs[-1][1] = s
    else:
        runs.append([s, s])
listed = ", ".join("%d" % a if a == b else "%d-%d" % (a, b) for a, b in runs)
one = len(steps) == 1
want = "warning: %s %s %s (the surface passes through itself)" % (
    "step" if one else "steps", listed, "self-intersects" if one else "self-intersect")
sys.exit(0 if sys.argv[2] == want else "%r, expected %r" % (sys.argv[2], want))
PY
run_command "$SHELLMORPH" deform "$TUBE" --example "$BENT" --pins "$SAMPLES/tube_pins.txt" \
  --handles "$WORK/tube_back.txt" -o "$WORK/back.obj"
check "  ... in one step: 'warning: the deformed surface self-intersects' (check agrees)" -- \
  sh -c "grep -q '^warning: the deformed surface self-intersects (it passes through itself)\$' '$ERR_FILE' &&
    '$SHELLMORPH' check '$WORK/back.obj' 2>&1 | grep -q 'self-intersections: [0-9]'"

# Bad input: the documented exit code, a message naming file and element,
# and an existing output untouched.
make_sentinel "$WORK/keep.obj"
cp "$WORK/keep.obj" "$WORK/keep.expected"
printf '3 0.5 0.5\n' >"$WORK/short.txt"
printf '# ok\n2 0 1 0\n9 1 1 1\n' >"$WORK/range.txt"
printf '2 0 nan 0\n' >"$WORK/nan.txt"
printf '2 0 1 0\n2 0 1 0\n' >"$WORK/twice.txt"
printf '0 0 0 0\n' >"$WORK/pinned.txt"
expect_failure 1 "--example" -- "$SHELLMORPH" deform "$BOX" --handles "$WORK/box_handles.txt" -o "$WORK/keep.obj"
expect_failure 1 "--handles" -- "$SHELLMORPH" deform "$BOX" --example "$PULLED" -o "$WORK/keep.obj"
expect_failure 2 "short.txt:1" "expected INDEX X Y Z (got 3 fields)" \
  -- "$SHELLMORPH" deform "$BOX" --example "$PULLED" --handles "$WORK/short.txt" -o "$WORK/keep.obj"
expect_failure 2 "range.txt:3" "vertex 9 out of range (mesh has 8 vertices)" \
  -- "$SHELLMORPH" deform "$BOX" --example "$PULLED" --handles "$WORK/range.txt" -o "$WORK/keep.obj"
expect_failure 2 "nan.txt:1" "'nan' is not a coordinate" \
  -- "$SHELLMORPH" deform "$BOX" --example "$PULLED" --handles "$WORK/nan.txt" -o "$WORK/keep.obj"
expect_failure 2 "twice.txt:2" "vertex 2 is given twice (first on line 1)" \
  -- "$SHELLMORPH" deform "$BOX" --example "$PULLED" --handles "$WORK/twice.txt" -o "$WORK/keep.obj"
expect_failure 2 "tube_bent90.obj" "vertices" \
  -- "$SHELLMORPH" deform "$BOX" --example "$BENT" --handles "$WORK/box_handles.txt" -o "$WORK/keep.obj"
expect_failure 1 "pinned.txt" "vertex 0" "also pinned" \
  -- "$SHELLMORPH" deform "$BOX" --example "$PULLED" --handles "$WORK/pinned.txt" \
  --pins "$SAMPLES/box_pins.txt" -o "$WORK/keep.obj"
expect_failure 1 "--alpha" "2 weights for 1" \
  -- "$SHELLMORPH" deform "$BOX" --example "$PULLED" --handles "$WORK/box_handles.txt" --alpha 0.5,0.5 -o "$WORK/keep.obj"
expect_failure 1 "--steps 3" ".gltf or .glb" \
  -- "$SHELLMORPH" deform "$BOX" --example "$PULLED" --handles "$WORK/box_handles.txt" --steps 3 -o "$WORK/keep.obj"
expect_failure 1 "unknown output format '.stl'" \
  -- "$SHELLMORPH" deform "$BOX" --example "$PULLED" --handles "$WORK/box_handles.txt" -o "$WORK/out.stl"
expect_failure 1 "output is the input file" \
  -- "$SHELLMORPH" deform "$BOX" --example "$PULLED" --handles "$WORK/box_handles.txt" -o "$BOX"
expect_failure 4 "does not exist" \
  -- "$SHELLMORPH" deform "$BOX" --example "$PULLED" --handles "$WORK/box_handles.txt" -o "$WORK/missing/out.obj"
expect_failure 1 "-o -" \
  -- "$SHELLMORPH" deform "$BOX" --example "$PULLED" --handles "$WORK/box_handles.txt" -o -
check "the existing output keeps its bytes after every failure" -- cmp -s "$WORK/keep.obj" "$WORK/keep.expected"
check "no other output was written" -- test ! -e "$WORK/out.stl" -a ! -e "$WORK/missing"
stray=$(stray_temporaries "$WORK")
check "no temporary files (*.tmp-*) left${stray:+: $stray}" -- test -z "$stray"

cli_finish
