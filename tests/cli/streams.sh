#!/usr/bin/env bash
# End-to-end: interpolate in pipelines. '-' as SOURCE or TARGET reads standard
# input (--input-format), '-o -' writes GLB to standard output and nothing
# else; the combinations that cannot work are usage errors.
#
#   bash streams.sh PATH_TO_shellmorph PROJECT_SOURCE_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.bash"
cli_setup "$@"

BOX=$SAMPLES/box.obj
PULLED=$SAMPLES/box_pulled.obj
PINS=$SAMPLES/box_pins.txt
FILES=()

"$SHELLMORPH" interpolate "$BOX" "$PULLED" --pins "$PINS" --frames 5 -o "$WORK/file.glb"

RC=0
"$SHELLMORPH" interpolate - "$PULLED" --input-format obj --pins "$PINS" --frames 5 -o - \
  <"$BOX" >"$WORK/piped.glb" 2>"$ERR_FILE" || RC=$?
check "stdin -> stdout: exit 0, stderr empty" -- test "$RC" -eq 0 -a ! -s "$ERR_FILE"
check "  ... stdout is one GLB (magic glTF), nothing else" \
  -- bash -c "head -c 4 '$WORK/piped.glb' | grep -q glTF"
# The mesh and node are named after the source file: '-' instead of 'box'; all else is equal.
"$SHELLMORPH" compare "$WORK/file.glb" "$WORK/piped.glb" >"$WORK/compare.txt" || true
check "  ... the same animation as from files (compare: only the names differ)" \
  -- bash -c "grep -q 'differ in 2 places (2 in the JSON, 0 in the data' '$WORK/compare.txt' && grep -q '/nodes/0/name: \"box\" vs \"-\"' '$WORK/compare.txt'"
FILES+=("$WORK/piped.glb")

RC=0
"$SHELLMORPH" interpolate "$BOX" - --input-format off --frames 4 -o "$WORK/off.glb" \
  < <(printf 'OFF\n8 6 0\n'; grep '^v ' "$PULLED" | cut -c3-; grep '^f ' "$PULLED" | awk '{print 4, $2-1, $3-1, $4-1, $5-1}') \
  2>"$ERR_FILE" || RC=$?
check "TARGET '-' as OFF: exit 0" -- test "$RC" -eq 0
FILES+=("$WORK/off.glb")

expect_failure 1 "both be '-'" -- "$SHELLMORPH" interpolate - - --input-format obj -o "$WORK/x.glb"
expect_failure 1 "--input-format" -- "$SHELLMORPH" interpolate - "$PULLED" -o "$WORK/x.glb"
expect_failure 1 "--input-format" "gltf" \
  -- "$SHELLMORPH" interpolate - "$PULLED" --input-format gltf -o "$WORK/x.glb"
expect_failure 1 "--input-format" "only" \
  -- "$SHELLMORPH" interpolate "$BOX" "$PULLED" --input-format obj -o "$WORK/x.glb"
expect_failure 1 "--split-every" -- "$SHELLMORPH" interpolate "$BOX" "$PULLED" -o - --split-every 2
RC=0
printf 'v 0 0\n' | "$SHELLMORPH" interpolate - "$PULLED" --input-format obj -o "$WORK/x.glb" \
  >"$OUT_FILE" 2>"$ERR_FILE" || RC=$?
check "a bad mesh on stdin: exit 2, the message names '-', not the temporary file" \
  -- bash -c "test $RC -eq 2 && grep -q '^error: -:' '$ERR_FILE' && ! grep -q shellmorph- '$ERR_FILE'"
RC=0
"$SHELLMORPH" interpolate - "$PULLED" --input-format obj -o "$WORK/x.glb" </dev/null \
  >"$OUT_FILE" 2>"$ERR_FILE" || RC=$?
check "empty stdin: exit 2, 'standard input is empty'" \
  -- bash -c "test $RC -eq 2 && grep -q 'standard input is empty' '$ERR_FILE'"
# Signals: the spooled output ('-o -' is written to a temporary file, then
# copied out) does not outlive the process. A reader that goes away early
# ends it by SIGPIPE, as it would any pipeline stage; a farm's SIGTERM while
# the output waits for a reader that is slow ends it by SIGTERM.
TUBE=$SAMPLES/tube.obj
BENT=$SAMPLES/tube_bent90.obj
TUBE_PINS=$SAMPLES/tube_pins.txt
mkdir "$WORK/tmp-pipe" "$WORK/tmp-term"
RC=$(TMPDIR=$WORK/tmp-pipe bash -c '"$@" 2>/dev/null | head -c 4 >/dev/null; echo "${PIPESTATUS[0]}"' \
  _ "$SHELLMORPH" interpolate "$TUBE" "$BENT" --pins "$TUBE_PINS" -o -)
check "'-o -' into a reader that stops after 4 bytes: ended by SIGPIPE (141), its TMPDIR empty" \
  -- test "$RC" -eq 141 -a -z "$(ls -A "$WORK/tmp-pipe")"
mkfifo "$WORK/slow"
exec 3<>"$WORK/slow"  # a reader that never reads: the copy blocks once the pipe is full
TMPDIR=$WORK/tmp-term "$SHELLMORPH" interpolate "$TUBE" "$BENT" --pins "$TUBE_PINS" -o - \
  >"$WORK/slow" 2>/dev/null &
PID=$!
for _ in $(seq 600); do
  compgen -G "$WORK/tmp-term/shellmorph-*.glb" >/dev/null && break
  sleep 0.1
done
SPOOLED=$(ls -A "$WORK/tmp-term")
sleep 0.5
kill -TERM "$PID"
RC=0
wait "$PID" || RC=$?
exec 3>&-
check "'-o -' blocked on a full pipe, then SIGTERM: ended by it (143), '$SPOOLED' removed" \
  -- test "$RC" -eq 143 -a -n "$SPOOLED" -a -z "$(ls -A "$WORK/tmp-term")"
check "no temporary files left in \$TMPDIR" -- test -z "$(find "${TMPDIR:-/tmp}" -maxdepth 1 -name 'shellmorph-??????.*' -newer "$WORK/file.glb" 2>/dev/null)"

for file in "${FILES[@]}"; do
  if report=$(node "$PROJECT/tests/validate_gltf.js" "$file" 2>&1); then
    pass "glTF-Validator: $(head -n 1 <<<"$report" | sed "s#$WORK/##")"
  else
    fail "glTF-Validator: ${report//$WORK\//}"
  fi
done

cli_finish
