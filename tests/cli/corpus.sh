#!/usr/bin/env bash
# End-to-end: the bad-input corpus (tests/corpus/). Every case of
# tests/corpus/cases.tsv exits with its documented code and prints its message
# on an "error: " line, leaves no output file, leaves an existing output file
# byte-identical, and leaves every file of the folder as it was. Then the
# same for an output folder without write permission.
#
#   bash corpus.sh PATH_TO_shellmorph PROJECT_SOURCE_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.bash"
cli_setup "$@"
# The cases run inside the corpus folder: absolute paths for what comes from outside.
SHELLMORPH=$(cd "$(dirname "$SHELLMORPH")" && pwd)/$(basename "$SHELLMORPH")
PROJECT=$(cd "$PROJECT" && pwd)

CORPUS=$PROJECT/tests/corpus
RUN=$WORK/corpus
mkdir -p "$RUN/out"
cp -R "$CORPUS/files/." "$RUN/"

# The committed files are what make_corpus.py writes (skipped without python3).
if command -v python3 >/dev/null 2>&1; then
  python3 "$CORPUS/make_corpus.py" "$WORK/fresh" >/dev/null
  if diff -r -q "$WORK/fresh" "$CORPUS/files" >"$WORK/diff" 2>&1; then
    pass "tests/corpus/files is what make_corpus.py writes"
  else
    fail "tests/corpus/files differs from make_corpus.py's output (re-run it): $(head -n 3 "$WORK/diff")"
  fi
fi

#! Every file under the run folder with its checksum (the outputs' folder too).
snapshot() {
  (cd "$RUN" && find . -type f -print0 | sort -z | xargs -0 sha256sum)
}

#! run_case NAME EXIT MESSAGE OUT_PATH ARG...: one check.
run_case() {
  local name=$1 code=$2 message=$3 out=$4
  shift 4
  local before after problems=()
  before=$(snapshot)
  cd "$RUN"
  run_command ${AS_USER[@]+"${AS_USER[@]}"} "$SHELLMORPH" "$@"
  cd - >/dev/null
  after=$(snapshot)
  [[ $RC -eq $code ]] || problems+=("exit code $RC, expected $code")
  if [[ $message == - ]]; then
    grep -q '^error: ' "$ERR_FILE" && problems+=("an 'error: ' line")
  elif ! grep '^error: ' "$ERR_FILE" | grep -F -q -- "$message"; then
    problems+=("no 'error: ' line with '$message'")
  fi
  grep -q 'internal error' "$ERR_FILE" && problems+=("an internal error")
  [[ $1 == interpolate && -s $OUT_FILE ]] && problems+=("stdout is not empty")
  if [[ $before != "$after" ]]; then
    problems+=("files changed: $(diff <(echo "$before") <(echo "$after") | grep '^[<>]' | head -n 3 | tr '\n' ' ' || true)")
  fi
  [[ -n $out && -e $RUN/$out && $out != *existing* ]] && problems+=("$out was created")
  local what="$name: shellmorph $(describe_command "$@") -> exit $code"
  what=${what//"$RUN/"/}
  if [[ ${#problems[@]} -eq 0 ]]; then
    pass "$what${message:+ ($(grep -m 1 '^error: ' "$ERR_FILE" || echo 'no error'))}"
  else
    fail "$what: $(IFS=';'; echo "${problems[*]}")"
    show_output
  fi
}

AS_USER=()  # a command prefix that runs shellmorph as another user
cases=0
while IFS=$'\t' read -r name args code message; do
  [[ -z $name || $name == \#* || $name == case ]] && continue
  cases=$((cases + 1))
  read -r -a words <<<"$args"
  if [[ " ${words[*]} " == *" OUT "* ]]; then
    # Once with a new output path, once over an existing file.
    for out in "out/$name.glb" "out/$name-existing.glb"; do
      [[ $out == *existing* ]] && make_sentinel "$RUN/$out"
      run_case "$name" "$code" "$message" "$out" "${words[@]/#OUT/$out}"
    done
  else
    run_case "$name" "$code" "$message" "" "${words[@]}"
  fi
done <"$CORPUS/cases.tsv"

# An output folder without write permission (exit 4). Root writes anywhere,
# so as root the case runs as nobody (setpriv); output_in_proc above is a
# folder that even root cannot write.
mkdir "$RUN/read_only"
make_sentinel "$RUN/read_only/out-existing.glb"
chmod 555 "$RUN/read_only"
if [[ $(id -u) -eq 0 ]] && command -v setpriv >/dev/null 2>&1; then
  chmod o+rx "$WORK"
  AS_USER=(setpriv --reuid=65534 --regid=65534 --clear-groups)
fi
if [[ $(id -u) -ne 0 || ${#AS_USER[@]} -gt 0 ]] && ${AS_USER[@]+"${AS_USER[@]}"} "$SHELLMORPH" --version >/dev/null 2>&1; then
  for out in read_only/out.glb read_only/out-existing.glb; do
    run_case output_read_only_dir 4 "$out: cannot write (Permission denied)" "$out" \
      interpolate box.obj box_pulled.obj --frames 3 -o "$out"
  done
else
  pass "output_read_only_dir: skipped (root without setpriv, or shellmorph cannot run as nobody)"
fi
AS_USER=()
chmod 755 "$RUN/read_only"

check "at least 30 cases in cases.tsv (found $cases)" -- test "$cases" -ge 30
check "no temporaries (*.tmp-*) left" -- test -z "$(stray_temporaries "$RUN")"
cli_finish
