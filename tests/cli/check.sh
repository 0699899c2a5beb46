#!/usr/bin/env bash
# End-to-end: `shellmorph check` (text and JSON, exit codes) and what
# `interpolate` says about keyframes that are usable but unusual: open,
# inward, several components, vertices on no face, self-intersecting keyframes
# and frames.
#
#   bash check.sh PATH_TO_shellmorph PROJECT_SOURCE_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.bash"
cli_setup "$@"

IN=$WORK/in
OUT=$WORK/out
mkdir -p "$IN" "$OUT"
BOX=$SAMPLES/box.obj
PULLED=$SAMPLES/box_pulled.obj

# Unusual keyframe pairs, written as OBJ: the unit box (outward quads) in
# several variations.
python3 - "$IN" <<'EOF'
import os, sys
out = sys.argv[1]
V = [(v & 1, (v >> 1) & 1, (v >> 2) & 1) for v in range(8)]
Q = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
def write(name, verts, faces):
    with open(os.path.join(out, name), "w") as f:
        f.writelines("v %g %g %g\n" % p for p in verts)
        f.writelines("f %s\n" % " ".join(str(i + 1) for i in q) for q in faces)
def moved(verts, d):
    return [(x + d[0], y + d[1], z + d[2]) for x, y, z in verts]
two = Q + [tuple(i + 8 for i in q) for q in Q]
write("open.obj", V, Q[:5])
write("open_moved.obj", moved(V, (0, 0, 0.5)), Q[:5])
write("inward.obj", V, [q[::-1] for q in Q])
write("inward_moved.obj", moved(V, (1, 0, 0)), [q[::-1] for q in Q])
write("apart.obj", V + moved(V, (3, 0.2, 0.2)), two)
write("apart_moved.obj", moved(V, (0, 1, 0)) + moved(V, (3, 1.2, 0.2)), two)
write("closing.obj", V + moved(V, (0.5, 0.2, 0.2)), two)  # the second box inside the first
write("loose.obj", V + [(5, 5, 5)], Q)
write("loose_moved.obj", moved(V, (0, 0, 1)) + [(5, 5, 6)], Q)
EOF

echo "# check: text"
expect_success "check box.obj box_pulled.obj: exit 0" -- "$SHELLMORPH" check "$BOX" "$PULLED" || true
for pattern in "box.obj: usable$" "box_pulled.obj: usable; same connectivity as .*box.obj" \
  "closed \(0 boundary loops\); 1 connected component, 1 closed" \
  "manifold; consistently oriented, outward" "self-intersections: none"; do
  check "  ... stdout has /$pattern/" -- grep -E -q "$pattern" "$OUT_FILE"
done
: >"$WORK/reports"
for mesh in open inward closing loose; do
  run_command "$SHELLMORPH" check "$IN/$mesh.obj"
  check "check $mesh.obj (unusual but usable): exit 0 (exit $RC)" -- test "$RC" -eq 0
  cat "$OUT_FILE" >>"$WORK/reports"
done
cp "$WORK/reports" "$OUT_FILE"
for pattern in "open.obj: usable" "open \(1 boundary loop\)" "consistently oriented, inward" \
  "self-intersections: [0-9]+ pairs of faces, first faces [0-9]+ and [0-9]+" \
  "unreferenced vertices: 1, first vertex 8"; do
  check "  ... stdout has /$pattern/" -- grep -E -q "$pattern" "$OUT_FILE"
done

echo "# check: JSON and failures"
run_command "$SHELLMORPH" check --json "$BOX" "$IN/missing.obj" "$SAMPLES/tube.obj" "$IN/loose.obj"
check "check --json with a missing file and a mismatch: exit 2 (exit $RC)" -- test "$RC" -eq 2
check "  ... stderr names the missing file" -- grep -q "^error: .*missing.obj: cannot open" "$ERR_FILE"
check "  ... stderr names the mismatch" -- grep -q "^error: .*tube.obj: has 658 vertices" "$ERR_FILE"
if python3 - "$OUT_FILE" <<'EOF'; then
import json, sys
doc = json.load(open(sys.argv[1]))
files = doc["files"]
assert doc["usable"] is False and len(files) == 4, doc
box, missing, tube, loose = files
assert box["usable"] and box["closed"] and box["orientation"] == "outward", box
assert box["self_intersections"] == {"count": 0, "first": None}, box
assert not missing["loaded"] and "cannot open" in missing["problem"], missing
assert tube["loaded"] and tube["same_connectivity_as_first"] is False, tube
assert loose["unreferenced_vertices"] == {"count": 1, "first": 8}, loose
EOF
  pass "  ... stdout is one JSON document with the per-file findings"
else
  fail "  ... stdout is not the expected JSON"
  show_output
fi
expect_failure 1 "check takes at least one FILE" -- "$SHELLMORPH" check
expect_failure 1 "unknown option '--bogus'" -- "$SHELLMORPH" check --bogus "$BOX"

echo "# interpolate: notes and warnings, each once"
#! expect_notes NAME SOURCE TARGET LINE_REGEX...: exit 0, an output file, and
#! stderr holding exactly one line matching each LINE_REGEX.
expect_notes() {
  local name=$1 source=$2 target=$3
  shift 3
  run_command "$SHELLMORPH" interpolate "$IN/$source" "$IN/$target" --frames 5 -o "$OUT/$name.glb"
  local problems=()
  [[ $RC -eq 0 ]] || problems+=("exit code $RC")
  [[ -s $OUT/$name.glb ]] || problems+=("no output")
  local pattern count
  for pattern in "$@"; do
    count=$(grep -E -c -- "$pattern" "$ERR_FILE" || true)
    [[ $count -eq 1 ]] || problems+=("$count lines match /$pattern/")
  done
  if [[ ${#problems[@]} -eq 0 ]]; then
    pass "interpolate $source -> $target: $(tr '\n' '|' <"$ERR_FILE")"
  else
    fail "interpolate $source -> $target: $(IFS=';'; echo "${problems[*]}")"
    show_output
  fi
}
expect_notes open open.obj open_moved.obj \
  "^note: .*open.obj: open surface \(1 boundary loop\): no volume term, no bending across boundary edges$"
expect_notes inward inward.obj inward_moved.obj "^note: .*inward.obj: closed surface is oriented inward"
expect_notes apart apart.obj apart_moved.obj \
  "^note: .*apart.obj: 2 connected components \(2 closed\): one volume term per closed component$"
expect_notes loose loose.obj loose_moved.obj \
  "^warning: .*loose.obj: 1 vertex is on no face \(first: vertex 8\): left out of the solve"
expect_notes closing apart.obj closing.obj \
  "^warning: .*closing.obj: surface intersects itself \([0-9]+ pairs of faces, first faces [0-9]+ and [0-9]+\)" \
  "^warning: frames? [0-9, -]+ self-intersects? \(the surface passes through itself\)$"
run_command "$SHELLMORPH" interpolate "$IN/open.obj" "$IN/open_moved.obj" --volume 10 --frames 3 -o "$OUT/v.glb"
check "open surface with --volume: a warning naming --volume" \
  -- grep -q "^warning: .*open.obj: open surface.*--volume applies to closed components only" "$ERR_FILE"
check "the samples need no note (nothing on stderr)" \
  -- "$SHELLMORPH" interpolate "$BOX" "$PULLED" --frames 3 -o "$OUT/plain.glb"
run_command "$SHELLMORPH" interpolate "$BOX" "$PULLED" --frames 3 -o "$OUT/plain.glb"
check "  ... stderr empty" -- test ! -s "$ERR_FILE"
# One iteration a solve and no continuations: only substeps and a damped
# restart get frame 1 through, and the note says so.
run_command "$SHELLMORPH" interpolate "$BOX" "$PULLED" --pins "$SAMPLES/box_pins.txt" --frames 3 \
  --max-iterations 1 --continuations 0 -o "$OUT/restarted.glb"
check "a damped restart: exit 0 and the substeps note counts it ($(head -c 160 "$ERR_FILE"))" -- \
  bash -c "[[ $RC -eq 0 ]] && grep -q '^note: frame 1 was solved in substeps .*; 1 damped restart in frame 1)' '$ERR_FILE'"

cli_finish
