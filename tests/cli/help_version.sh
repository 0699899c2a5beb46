#!/usr/bin/env bash
# End-to-end: --help and --version of shellmorph and its commands, and the
# usage errors of a missing or unknown command.
#
#   bash help_version.sh PATH_TO_shellmorph PROJECT_SOURCE_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.bash"
cli_setup "$@"

#! expect_usage_text DESCRIPTION PATTERN... -- COMMAND...: exit 0, empty
#! stderr, and stdout holding every PATTERN (extended regular expressions).
expect_usage_text() {
  local what=$1
  shift
  local patterns=()
  while [[ $1 != -- ]]; do
    patterns+=("$1")
    shift
  done
  shift
  run_command "$@"
  local problems=()
  [[ $RC -eq 0 ]] || problems+=("exit code $RC")
  [[ -s $ERR_FILE ]] && problems+=("stderr is not empty")
  local pattern
  for pattern in "${patterns[@]}"; do
    grep -E -q -- "$pattern" "$OUT_FILE" || problems+=("stdout lacks /$pattern/")
  done
  if [[ ${#problems[@]} -eq 0 ]]; then
    pass "$what: exit 0, $(wc -l <"$OUT_FILE") lines of usage on stdout"
  else
    fail "$what: $(IFS=';'; echo "${problems[*]}")"
    show_output
  fi
}

echo "# shellmorph --help"
for spelling in --help -h help; do
  expect_usage_text "shellmorph $spelling" '^usage: shellmorph interpolate SOURCE TARGET' \
    '^       shellmorph energy SOURCE TARGET MESH' 'exit codes: 0 success, 1 usage, 2 bad input' \
    -- "$SHELLMORPH" "$spelling"
done

echo "# shellmorph interpolate --help"
for spelling in --help -h; do
  expect_usage_text "shellmorph interpolate $spelling" \
    '^usage: shellmorph interpolate SOURCE TARGET \[KEYFRAME\.\.\.\] -o OUT\.\{gltf,glb\}' \
    '--pins FILE' '--frames N +frames including both keyframes, 2 to 257' '--fps F' \
    '--stretch L' '--bend M' '--volume N' '--max-iterations K' '--continuations C' '--no-extrapolate' \
    '-v, --verbose' 'exit codes: 0 success, 1 usage, 2 bad input, 3 solver failure, 4 cannot write' \
    -- "$SHELLMORPH" interpolate "$spelling"
done
# --help ends the parsing: what follows it, and missing files, do not matter.
expect_usage_text "shellmorph interpolate MISSING.obj --help --frames 1" '^usage: shellmorph interpolate' \
  -- "$SHELLMORPH" interpolate "$WORK/missing.obj" --help --frames 1

echo "# shellmorph energy --help"
for spelling in --help -h; do
  expect_usage_text "shellmorph energy $spelling" '^usage: shellmorph energy SOURCE TARGET MESH \[--t T\]' \
    '--t T' '--stretch L' '--bend M' '--volume N' -- "$SHELLMORPH" energy "$spelling"
done

echo "# every help text fits 80 columns, its option texts in one column"
#! description_column TEXT_FILE PATTERN: the column (1-based) where the text
#! of the option line matching PATTERN starts, after its name and argument.
description_column() {
  grep -E -m1 -- "$2" "$1" | awk '{ match($0, /^  -[^ ]*( [A-Z]+)?( |, -[^ ]*)? +/); print RLENGTH + 1 }'
}
for command in "" interpolate deform energy check compare batch preview; do
  run_command "$SHELLMORPH" $command --help
  widest=$(awk '{ if (length($0) > w) w = length($0) } END { print w + 0 }' "$OUT_FILE")
  check "shellmorph ${command:+$command }--help: widest line $widest columns (at most 80)" \
    -- test "$widest" -le 80
done
for command in interpolate deform energy; do
  run_command "$SHELLMORPH" $command --help
  help_column=$(description_column "$OUT_FILE" '^  -h, --help')
  for option in --stretch --bend --volume; do
    column=$(description_column "$OUT_FILE" "^  $option ")
    check "shellmorph $command --help: $option's text in column $column, as --help's ($help_column)" \
      -- test "$column" = "$help_column"
  done
done

echo "# shellmorph --version"
version=$(sed -n 's/^project(shellmorph VERSION \([0-9.]*\).*/\1/p' "$PROJECT/CMakeLists.txt")
run_command "$SHELLMORPH" --version
if [[ $RC -eq 0 && ! -s $ERR_FILE ]] && grep -E -q '^shellmorph [0-9]+\.[0-9]+\.[0-9]+$' "$OUT_FILE" &&
   [[ $(wc -l <"$OUT_FILE") -eq 1 ]]; then
  pass "shellmorph --version: exit 0, prints '$(cat "$OUT_FILE")'"
else
  fail "shellmorph --version: exit $RC"
  show_output
fi
check "  ... the version is CMakeLists.txt's project VERSION ($version)" \
  -- test "$(cat "$OUT_FILE")" = "shellmorph $version"

echo "# usage errors"
expect_failure 1 "missing command (see 'shellmorph --help')" -- "$SHELLMORPH"
expect_failure 1 "unknown command 'frobnicate' (expected interpolate, deform, energy, check, compare, batch or preview" -- "$SHELLMORPH" frobnicate
expect_failure 1 "unknown command '--bogus'" -- "$SHELLMORPH" --bogus
expect_failure 1 "unknown command 'INTERPOLATE'" -- "$SHELLMORPH" INTERPOLATE
expect_failure 1 "unknown option '--version' (see 'shellmorph interpolate --help')" \
  -- "$SHELLMORPH" interpolate --version

cli_finish
