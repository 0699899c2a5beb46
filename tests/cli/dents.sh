#!/usr/bin/env bash
# End-to-end: interpolate's warning for frames that dent (interior edges that
# bend the other way than in both keyframes) and the log's folded_edges, on a
# 162-vertex ball squashed at constant volume (which buckles at the default
# --volume) and on shapes that do not dent.
#
#   bash dents.sh PATH_TO_shellmorph PROJECT_SOURCE_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.bash"
cli_setup "$@"

python3 "$PROJECT/bench/make_sphere.py" 2 "$WORK/ball.obj" "$WORK/squashed.obj" >/dev/null

# The warnings' checks: their one line and the numbers it lists.
cat >"$WORK/dent_lines.py" <<'PY'
import re


def one_line(path, pattern):
    """The match of `pattern` on the one line of `path` that says " dent"."""
    lines = [l for l in open(path) if " dent" in l]
    assert len(lines) == 1, lines
    m = re.match(pattern, lines[0])
    assert m, lines[0]
    return m


def numbers(listed):
    """[3, 4, 5, 7] from "3-5, 7"."""
    out = []
    for part in listed.split(", "):
        a, _, b = part.partition("-")
        out += range(int(a), int(b or a) + 1)
    return out
PY
export PYTHONPATH="$WORK"

# The warning's frames and largest count are the log's: frames with at least 4
# folded edges (0.1 % of 480 is less), the largest of them and its frame.
check_warning() {  # check_warning LOG STDERR: at least 10 dented frames, in every segment
  python3 - "$1" "$2" <<'PY'
import json, sys
from dent_lines import numbers, one_line
frames = [l for l in map(json.loads, open(sys.argv[1])) if l["type"] == "frame"]
summary = [l for l in map(json.loads, open(sys.argv[1])) if l["type"] == "summary"][0]
m = one_line(sys.argv[2], r"warning: frames ([0-9, -]+) dent: up to ([0-9]+) of the ([0-9]+) interior edges "
             r"\(frame ([0-9]+)\) bend the other way than in both keyframes; .*"
             r"A lower --volume \(now 1000\) lets the volume give, a higher --bend \(now 0.001\)")
listed = numbers(m.group(1))
dented = [f["frame"] for f in frames if f["folded_edges"] >= 4]
assert listed == dented, (listed, dented)
most = max(frames, key=lambda f: f["folded_edges"])
assert int(m.group(2)) == most["folded_edges"] == summary["max_folded_edges"]
assert int(m.group(4)) == most["frame"] and m.group(3) == "480"
assert len(dented) >= 10, dented  # most in-between frames
segments = {f["segment"] for f in frames}
assert segments == {f["segment"] for f in frames if f["frame"] in dented}, segments
PY
}

run_command "$SHELLMORPH" interpolate "$WORK/ball.obj" "$WORK/squashed.obj" -o "$WORK/ball.glb" \
  --log "$WORK/ball.log"
check "a ball squashed at constant volume: exit 0, one warning naming the dented frames" \
  -- test "$RC-$(grep -c '^warning: frames .* dent: ' "$ERR_FILE")" = "0-1"
cp "$ERR_FILE" "$WORK/ball.err"
check "  ... its frames, count and frame are the log's (folded_edges >= 4)" \
  -- check_warning "$WORK/ball.log" "$WORK/ball.err"

expect_success "  ... with --quiet: nothing on stderr" \
  -- "$SHELLMORPH" interpolate "$WORK/ball.obj" "$WORK/squashed.obj" -o "$WORK/q.glb" -q || true

# Squashed and back, two segments: each measured against its own keyframes.
run_command "$SHELLMORPH" interpolate "$WORK/ball.obj" "$WORK/squashed.obj" "$WORK/ball.obj" \
  -o "$WORK/back.glb" --frames 12 --log "$WORK/back.log"
cp "$ERR_FILE" "$WORK/back.err"
check "squashed and back (3 keyframes): the warning's frames are the log's, in both segments" \
  -- check_warning "$WORK/back.log" "$WORK/back.err"

run_command "$SHELLMORPH" interpolate "$WORK/ball.obj" "$WORK/squashed.obj" -o "$WORK/three.glb" \
  --frames 3
check "one in-between frame that dents: 'warning: frame 1 dents: N of the 480 interior edges bend'" \
  -- grep -E -q '^warning: frame 1 dents: [0-9]+ of the 480 interior edges bend the other way' \
  "$ERR_FILE"

# Its volume free to give (--volume 1), the same squash stays smooth.
expect_success "the same with --volume 1: no warning" \
  -- "$SHELLMORPH" interpolate "$WORK/ball.obj" "$WORK/squashed.obj" -o "$WORK/v1.glb" \
  --volume 1 --log "$WORK/v1.log" || true
check "  ... and no edge folds in any frame" \
  -- grep -q '"max_folded_edges":0,' "$WORK/v1.log"

# A bend does not dent: the sample tube bent by 180 degrees.
expect_success "the tube bent by 180 degrees: no warning" \
  -- "$SHELLMORPH" interpolate "$SAMPLES/tube.obj" "$SAMPLES/tube_bent180.obj" \
  --pins "$SAMPLES/tube_pins.txt" -o "$WORK/tube.glb" --log "$WORK/tube.log" || true
check "  ... and no edge folds in any frame" \
  -- grep -q '"max_folded_edges":0,' "$WORK/tube.log"

# deform: the ball's poles held where the linear blend has them at half the
# squash, the example weight fixed at 0.5, dents like that frame; with the
# weight free, the shape follows the example and does not.
python3 - "$WORK/ball.obj" "$WORK/squashed.obj" "$WORK/poles.txt" <<'PY'
import sys
a = [list(map(float, l.split()[1:4])) for l in open(sys.argv[1]) if l.startswith("v ")]
b = [list(map(float, l.split()[1:4])) for l in open(sys.argv[2]) if l.startswith("v ")]
poles = (max(range(len(a)), key=lambda i: a[i][2]), min(range(len(a)), key=lambda i: a[i][2]))
with open(sys.argv[3], "w") as out:
    for i in poles:
        out.write("%d %.9g %.9g %.9g\n" % (i, *[(p + q) / 2 for p, q in zip(a[i], b[i])]))
PY
run_command "$SHELLMORPH" deform "$WORK/ball.obj" --example "$WORK/squashed.obj" \
  --handles "$WORK/poles.txt" --alpha 0.5 -o "$WORK/half.obj"
check "deform --alpha 0.5, poles held halfway: exit 0" -- test "$RC" = 0
check "  ... and 'warning: the deformed surface dents: N of the 480 interior edges bend'" \
  -- grep -E -q '^warning: the deformed surface dents: [0-9]+ of the 480 interior edges bend the other way than in the rest shape and every example; the shell buckles' "$ERR_FILE"
expect_success "deform with the weight free: no warning" \
  -- "$SHELLMORPH" deform "$WORK/ball.obj" --example "$WORK/squashed.obj" \
  --handles "$WORK/poles.txt" -o "$WORK/free.obj" || true

# deform --steps: every step is checked, the warning names the dented steps.
run_command "$SHELLMORPH" deform "$WORK/ball.obj" --example "$WORK/squashed.obj" \
  --handles "$WORK/poles.txt" --alpha 0.5 --steps 4 -o "$WORK/half.glb"
check "deform --alpha 0.5 --steps 4: 'warning: steps ... dent: up to N of the 480 interior edges (step M)', M and the last step listed" \
  -- python3 - "$ERR_FILE" <<'PY'
import sys
from dent_lines import numbers, one_line
m = one_line(sys.argv[1], r"warning: steps ([0-9, -]+) dent: up to [0-9]+ of the 480 interior edges \(step ([0-9])\) "
             r"bend the other way than in the rest shape and every example; the shell buckles, as a closed")
listed = numbers(m.group(1))
assert int(m.group(2)) in listed and 4 in listed and set(listed) <= {1, 2, 3, 4}, m.group(0)
PY

# An open surface has no volume term: the advice is --bend's alone. The ball's
# upper half, its rim pinned, its pole pushed down through it (the example the
# same cap flattened), turns inside out.
python3 - "$WORK/ball.obj" "$WORK/cap" <<'PY'
import sys
points = [list(map(float, l.split()[1:4])) for l in open(sys.argv[1]) if l.startswith("v ")]
faces = [[int(t.split("/")[0]) - 1 for t in l.split()[1:]] for l in open(sys.argv[1]) if l.startswith("f ")]
faces = [f for f in faces if all(points[v][2] > -1e-9 for v in f)]
used = sorted({v for f in faces for v in f})
number = {v: k for k, v in enumerate(used)}
for name, squash in (("", 1.0), ("_flat", 0.7)):
    with open(sys.argv[2] + name + ".obj", "w") as out:
        for v in used:
            out.write("v %.9g %.9g %.9g\n" % (points[v][0], points[v][1], points[v][2] * squash))
        for f in faces:
            out.write("f %d %d %d\n" % tuple(number[v] + 1 for v in f))
with open(sys.argv[2] + "_rim.txt", "w") as out:
    out.write(" ".join(str(number[v]) for v in used if abs(points[v][2]) < 1e-9) + "\n")
pole = max(used, key=lambda v: points[v][2])
with open(sys.argv[2] + "_pole.txt", "w") as out:
    out.write("%d 0 0 %.9g\n" % (number[pole], -0.5 * points[pole][2]))
PY
run_command "$SHELLMORPH" deform "$WORK/cap.obj" --example "$WORK/cap_flat.obj" \
  --pins "$WORK/cap_rim.txt" --handles "$WORK/cap_pole.txt" -o "$WORK/inside_out.obj"
check "deform an open cap inside out: exit 0" -- test "$RC" = 0
check "  ... 'warning: the deformed surface dents: ... the shell buckles; a higher --bend (now 0.001) resists dents'" \
  -- grep -E -q '^warning: the deformed surface dents: [0-9]+ of the [0-9]+ interior edges bend the other way than in the rest shape and every example; the shell buckles; a higher --bend \(now 0.001\) resists dents; THE ENERGY' "$ERR_FILE"
check "  ... and no --volume advice" -- sh -c "! grep -q 'dents.*--volume' '$ERR_FILE'"

cli_finish
