#!/usr/bin/env bash
# End-to-end: `shellmorph energy` prints one JSON line whose terms vanish on
# the keyframes, grow away from them, and scale with the stiffness options.
#
#   bash energy.sh PATH_TO_shellmorph PROJECT_SOURCE_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.bash"
cli_setup "$@"

BOX=$SAMPLES/box.obj
PULLED=$SAMPLES/box_pulled.obj
TUBE=$SAMPLES/tube.obj
BENT=$SAMPLES/tube_bent90.obj

#! energy_json NAME ARG...: runs `energy ARG...`; on exit 0 with one JSON
#! object holding the four finite terms (and nothing on stderr), stores the
#! line in JSON_NAME and passes; otherwise fails. One check.
energy_json() {
  local name=$1
  shift
  local what="energy $(describe_command "$@")"
  run_command "$SHELLMORPH" energy "$@"
  local problem=""
  if [[ $RC -ne 0 ]]; then
    problem="exit code $RC"
  elif [[ -s $ERR_FILE ]]; then
    problem="stderr is not empty"
  elif ! problem=$(python3 - "$OUT_FILE" 2>&1 <<'PY'
import json, math, sys
text = open(sys.argv[1]).read()
lines = text.splitlines()
if len(lines) != 1 or not text.endswith("\n"):
    sys.exit("expected one line, got %r" % text)
value = json.loads(lines[0])
keys = ["stretch", "bend", "volume", "total"]
if list(value) != keys:
    sys.exit("keys %r, expected %r" % (list(value), keys))
for key in keys:
    if not isinstance(value[key], (int, float)) or not math.isfinite(value[key]) or value[key] < 0:
        sys.exit("%s is %r, expected a finite number >= 0" % (key, value[key]))
total = value["stretch"] + value["bend"] + value["volume"]
if abs(value["total"] - total) > 1e-12 * max(1.0, total):
    sys.exit("total %r is not the sum %r" % (value["total"], total))
PY
  ); then
    problem=${problem:-"stdout is not the expected JSON line"}
  else
    problem=""
  fi
  if [[ -z $problem ]]; then
    printf -v "JSON_$name" '%s' "$(cat "$OUT_FILE")"
    pass "$what: $(cat "$OUT_FILE")"
  else
    fail "$what: $problem"
    show_output
    printf -v "JSON_$name" '%s' '{"stretch":null,"bend":null,"volume":null,"total":null}'
  fi
}

#! json_test DESCRIPTION PYTHON_EXPRESSION: evaluates the expression with the
#! stored results bound as dicts (e.g. src1["stretch"]). One check.
json_test() {
  local what=$1 expression=$2
  local bindings=() var
  for var in ${!JSON_*}; do bindings+=("${var#JSON_}=${!var}"); done
  local result
  if result=$(python3 - "$expression" "${bindings[@]}" <<'PY' 2>&1
import json, sys
env = {"__builtins__": __builtins__}
for binding in sys.argv[2:]:
    name, _, text = binding.partition("=")
    env[name] = json.loads(text)
try:
    ok = eval(sys.argv[1], env)
except Exception as error:  # a null term from a failed run
    sys.exit("cannot evaluate: %s" % error)
sys.exit(0 if ok else "false")
PY
  ); then
    pass "$what"
  else
    fail "$what ($expression: $result)"
  fi
}

echo "# the keyframes themselves"
energy_json src0 "$BOX" "$PULLED" "$BOX" --t 0
check "energy of the source at --t 0 is exactly {\"stretch\":0,\"bend\":0,\"volume\":0,\"total\":0}" \
  -- test "$JSON_src0" = '{"stretch":0,"bend":0,"volume":0,"total":0}'
energy_json default "$BOX" "$PULLED" "$BOX"
check "--t defaults to 0" -- test "$JSON_default" = "$JSON_src0"
energy_json tgt1 "$BOX" "$PULLED" "$PULLED" --t 1
json_test "energy of the target at --t 1 is ~0 (total < 1e-20)" 'tgt1["total"] < 1e-20'
energy_json tube_src0 "$TUBE" "$BENT" "$TUBE" --t=0
check "tube: energy of the source at --t=0 is exactly 0" \
  -- test "$JSON_tube_src0" = '{"stretch":0,"bend":0,"volume":0,"total":0}'
energy_json tube_tgt1 "$TUBE" "$BENT" "$BENT" --t=1
json_test "tube: energy of the target at --t 1 is ~0 (total < 1e-20)" 'tube_tgt1["total"] < 1e-20'

echo "# away from the keyframes"
energy_json src1 "$BOX" "$PULLED" "$BOX" --t 1
json_test "energy of the source at --t 1 is > 0" 'src1["total"] > 0 and src1["stretch"] > 0'
energy_json src_half "$BOX" "$PULLED" "$BOX" --t 0.5
json_test "energy of the source at --t 0.5 is between 0 and that at --t 1" \
  '0 < src_half["total"] < src1["total"]'
energy_json tgt0 "$BOX" "$PULLED" "$PULLED" --t 0
json_test "energy of the target at --t 0 is > 0" 'tgt0["total"] > 0'
energy_json tube_src1 "$TUBE" "$BENT" "$TUBE" --t 1
json_test "tube: energy of the straight tube against the bent targets has all three terms > 0" \
  'tube_src1["stretch"] > 0 and tube_src1["bend"] > 0 and tube_src1["volume"] > 0'

echo "# stiffness options scale their terms"
close='lambda a, b: abs(a - b) <= 1e-12 * abs(b)'
energy_json stretch2 "$BOX" "$PULLED" "$BOX" --t 1 --stretch 2
json_test "--stretch 2 doubles \"stretch\" and leaves \"volume\"" \
  "($close)(stretch2['stretch'], 2 * src1['stretch']) and stretch2['volume'] == src1['volume']"
energy_json volume2 "$BOX" "$PULLED" "$BOX" --t 1 --volume 2000
json_test "--volume 2000 (twice the default) doubles \"volume\" and leaves \"stretch\"" \
  "($close)(volume2['volume'], 2 * src1['volume']) and volume2['stretch'] == src1['stretch']"
energy_json volume0 "$BOX" "$PULLED" "$BOX" --t 1 --volume 0
json_test "--volume 0 removes \"volume\"" "volume0['volume'] == 0 and volume0['stretch'] == src1['stretch']"
energy_json bend2 "$TUBE" "$BENT" "$TUBE" --t 1 --bend 0.002
json_test "--bend 0.002 (twice the default) doubles \"bend\" and leaves the others" \
  "($close)(bend2['bend'], 2 * tube_src1['bend']) and bend2['stretch'] == tube_src1['stretch'] and bend2['volume'] == tube_src1['volume']"
energy_json all3 "$TUBE" "$BENT" "$TUBE" --t 1 --stretch 3 --bend 0.003 --volume 3000
json_test "tripling all three stiffnesses triples every term" \
  "all(($close)(all3[k], 3 * tube_src1[k]) for k in ('stretch', 'bend', 'volume', 'total'))"

echo "# errors"
expect_failure 2 "tube.obj: has 658 vertices" "box.obj has 8" -- "$SHELLMORPH" energy "$BOX" "$PULLED" "$TUBE"
expect_failure 2 "box.obj: has 8 vertices" "tube.obj has 658" -- "$SHELLMORPH" energy "$TUBE" "$BENT" "$BOX"
expect_failure 2 "missing.obj: cannot open" -- "$SHELLMORPH" energy "$BOX" "$PULLED" "$WORK/missing.obj"
expect_failure 1 "got 2 files" -- "$SHELLMORPH" energy "$BOX" "$PULLED"
expect_failure 1 "got 4 files" -- "$SHELLMORPH" energy "$BOX" "$PULLED" "$BOX" "$BOX"
expect_failure 1 "got 0 files" -- "$SHELLMORPH" energy
for t in -0.5 1.5; do
  expect_failure 1 "--t: $t is out of range (expected 0 to 1)" -- "$SHELLMORPH" energy "$BOX" "$PULLED" "$BOX" --t "$t"
done
for t in nan abc; do
  expect_failure 1 "--t: '$t' is not a number" -- "$SHELLMORPH" energy "$BOX" "$PULLED" "$BOX" --t "$t"
done
expect_failure 1 "--t: missing value" -- "$SHELLMORPH" energy "$BOX" "$PULLED" "$BOX" --t
expect_failure 1 "--stretch: 0 is out of range" -- "$SHELLMORPH" energy "$BOX" "$PULLED" "$BOX" --stretch 0
expect_failure 1 "unknown option '--frames'" -- "$SHELLMORPH" energy "$BOX" "$PULLED" "$BOX" --frames 3

echo "# help"
for spelling in --help -h; do
  run_command "$SHELLMORPH" energy "$spelling"
  if [[ $RC -eq 0 && ! -s $ERR_FILE ]] && grep -q '^usage: shellmorph energy SOURCE TARGET MESH' "$OUT_FILE" &&
     grep -q -- '--stretch L' "$OUT_FILE" && grep -q -- '--t T' "$OUT_FILE"; then
    pass "energy $spelling: exit 0, usage with --t and the stiffness options on stdout"
  else
    fail "energy $spelling: exit $RC"
    show_output
  fi
done

cli_finish
