#!/usr/bin/env bash
# End-to-end: interpolate --log (one JSON line per frame and a summary, every
# field documented), --quiet, and the progress bar only on a terminal.
#
#   bash log.sh PATH_TO_shellmorph PROJECT_SOURCE_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.bash"
cli_setup "$@"

BOX=$SAMPLES/box.obj
PULLED=$SAMPLES/box_pulled.obj
PINS=$SAMPLES/box_pins.txt

expect_success "interpolate --log FILE: exit 0, stderr empty (not a terminal: no progress)" \
  -- "$SHELLMORPH" interpolate "$BOX" "$PULLED" --pins "$PINS" --frames 6 -o "$WORK/box.glb" \
  --log "$WORK/box.log" || true
check "  ... no progress bar or carriage return on stderr (a file)" \
  -- bash -c "! grep -q \$'\r' '$ERR_FILE' && ! grep -q 'frame' '$ERR_FILE'"
check "  ... 4 frame lines and 1 summary line" \
  -- test "$(grep -c '"type":"frame"' "$WORK/box.log")-$(grep -c '"type":"summary"' "$WORK/box.log")-$(wc -l <"$WORK/box.log")" = "4-1-5"

# Every line is a JSON object with the documented fields, frames in order.
check_log() {
  python3 - "$1" "$PROJECT/man/shellmorph.1" <<'PY'
import json, re, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
frame_keys = ["type", "frame", "segment", "t", "solves", "continuations", "damped_restarts",
              "iterations", "factorizations", "subspace_steps", "quasi_newton_steps", "stretch",
              "bend", "volume", "energy",
              "edge_length_error", "dihedral_error", "volume_error", "folded_edges", "seconds",
              "converged"]
summary_keys = ["type", "frames", "solved_frames", "converged_frames", "solves", "continuations",
                "damped_restarts", "iterations", "factorizations", "subspace_steps",
                "quasi_newton_steps", "max_edge_length_error",
                "max_dihedral_error", "max_volume_error", "max_folded_edges", "solve_seconds",
                "seconds", "converged"]
frames = [l for l in lines if l["type"] == "frame"]
assert [f["frame"] for f in frames] == list(range(1, len(frames) + 1)), "frames out of order"
for f in frames:
    assert list(f) == frame_keys, list(f)
    assert abs(f["energy"] - (f["stretch"] + f["bend"] + f["volume"])) <= 1e-12 + 1e-9 * f["energy"]
    assert 0 < f["t"] < 1 and f["converged"] is True
s = lines[-1]
assert list(s) == summary_keys, list(s)
assert s["solved_frames"] == len(frames) and s["iterations"] == sum(f["iterations"] for f in frames)
for key in ("solves", "continuations", "damped_restarts", "factorizations", "subspace_steps",
            "quasi_newton_steps"):
    assert s[key] == sum(f[key] for f in frames), key
assert s["max_folded_edges"] == max(f["folded_edges"] for f in frames)
manual = open(sys.argv[2]).read()
section = manual[manual.index(".SH LOG FORMAT"):]
section = section[:section.index("\n.SH", 1)]
for key in set(frame_keys + summary_keys):
    assert re.search(r"^\.BR? (.* )?\"?" + key + r"\b", section, re.M), "undocumented: " + key
PY
}
check "  ... every line parses, fields in order, energy = stretch + bend + volume, documented" \
  -- check_log "$WORK/box.log"

run_command "$SHELLMORPH" interpolate "$BOX" "$PULLED" --pins "$PINS" --frames 6 -o "$WORK/box2.glb" --log -
check "--log -: stdout holds the 5 JSON lines" -- test "$RC-$(wc -l <"$OUT_FILE")" = "0-5"
cp "$OUT_FILE" "$WORK/stdout.log"
check "  ... which parse" -- check_log "$WORK/stdout.log"

expect_failure 4 "nowhere/box.log" "cannot write" \
  -- "$SHELLMORPH" interpolate "$BOX" "$PULLED" -o "$WORK/no.glb" --log "$WORK/nowhere/box.log"
check "  ... and nothing solved or written" -- test ! -e "$WORK/no.glb"
expect_failure 1 "--log -" -- "$SHELLMORPH" interpolate "$BOX" "$PULLED" -o - --log -

# --quiet: a run that warns (no volume term on an open surface is a note; a
# frame cap of 1 iteration makes frames miss convergence) prints nothing.
head -n 13 "$BOX" >"$WORK/open.obj"
head -n 13 "$PULLED" >"$WORK/open_pulled.obj"
run_command "$SHELLMORPH" interpolate "$WORK/open.obj" "$WORK/open_pulled.obj" --volume 1 \
  --max-iterations 1 --frames 5 -o "$WORK/open.glb"
check "without --quiet the same run prints warnings or notes (stderr not empty)" -- test -s "$ERR_FILE"
expect_success "--quiet: exit 0 and stderr empty" \
  -- "$SHELLMORPH" interpolate "$WORK/open.obj" "$WORK/open_pulled.obj" --volume 1 \
  --max-iterations 1 --frames 5 -o "$WORK/open_quiet.glb" --quiet || true
expect_failure 1 "--quiet" "--verbose" -- "$SHELLMORPH" interpolate "$BOX" "$PULLED" -o "$WORK/q.glb" -q -v

# On a terminal (a pseudo-terminal from script(1)) the progress bar shows.
if command -v script >/dev/null 2>&1; then
  script -q -e -c "'$SHELLMORPH' interpolate '$BOX' '$PULLED' --frames 6 -o '$WORK/tty.glb'" \
    "$WORK/tty.txt" >/dev/null </dev/null || true
  check "on a terminal: 'frame 4 of 4' with elapsed and ETA" \
    -- bash -c "grep -q 'frame 4 of 4 .*elapsed .*ETA' '$WORK/tty.txt'"
  script -q -e -c "'$SHELLMORPH' interpolate '$BOX' '$PULLED' --frames 6 -o '$WORK/tty.glb' -q" \
    "$WORK/tty_quiet.txt" >/dev/null </dev/null || true
  check "on a terminal with --quiet: no progress" -- bash -c "! grep -q 'frame [0-9]* of' '$WORK/tty_quiet.txt'"
fi

for file in "$WORK/box.glb" "$WORK/box2.glb" "$WORK/open_quiet.glb"; do
  if report=$(node "$PROJECT/tests/validate_gltf.js" "$file" 2>&1); then
    pass "glTF-Validator: $(head -n 1 <<<"$report" | sed "s#$WORK/##")"
  else
    fail "glTF-Validator: ${report//$WORK\//}"
  fi
done

cli_finish
