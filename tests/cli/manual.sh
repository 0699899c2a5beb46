#!/usr/bin/env bash
# The manual page covers the tool: every option that any subcommand's --help
# lists appears in man/shellmorph.1, every subcommand has its entry, and the
# page formats without warnings (groff -ww; mandoc -T lint when installed).
#
#   bash manual.sh PATH_TO_shellmorph PROJECT_SOURCE_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.bash"
cli_setup "$@"

MAN=$PROJECT/man/shellmorph.1
COMMANDS=$("$SHELLMORPH" --help | awk '/^commands:/ {on = 1; next} on && /^  [a-z]/ {print $1} on && /^$/ {on = 0}')
check "the top-level --help lists commands ($(echo $COMMANDS))" -- test -n "$COMMANDS"

for command in $COMMANDS; do
  check "COMMANDS has an entry '.B $command'" -- grep -q -x "\.B $command" "$MAN"
  "$SHELLMORPH" "$command" --help >"$WORK/help.txt"
  check "$command --help lists its exit codes" -- grep -q '^exit codes:' "$WORK/help.txt"
  # Options are the words starting with - at the start of an option line,
  # e.g. "  -o, --output OUT" gives -o and --output.
  options=$(grep -E '^  +-' "$WORK/help.txt" | sed -E 's/^ +//; s/ [^-,].*$//; s/,/ /g; s/=.*//' |
    tr ' ' '\n' | grep -E '^--?[a-zA-Z]' | sort -u)
  for option in $options; do
    escaped=${option//-/\\-}
    check "  $command $option is in the manual" -- grep -q -F -- "$escaped" "$MAN"
  done
done

if command -v groff >/dev/null 2>&1; then
  groff -ww -man -z "$MAN" 2>"$WORK/groff.txt" || true
  check "groff -ww -man -z: no warnings$(sed 's/^/; /' "$WORK/groff.txt" | head -c 300)" -- test ! -s "$WORK/groff.txt"
fi
if command -v mandoc >/dev/null 2>&1; then
  # STYLE notes (long source lines) are not warnings.
  mandoc -T lint -W warning "$MAN" >"$WORK/mandoc.txt" 2>&1 || true
  check "mandoc -T lint -W warning: clean$(sed 's/^/; /' "$WORK/mandoc.txt" | head -c 300)" -- test ! -s "$WORK/mandoc.txt"
fi

cli_finish
