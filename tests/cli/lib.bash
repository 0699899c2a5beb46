# Shared helpers of the tests/cli/*.sh end-to-end checks. Sourced, not run:
# the name does not end in .sh, so tests/CMakeLists.txt does not make it a test.
#
#   source "$(dirname "$0")/lib.bash"
#   cli_setup "$@"          # SHELLMORPH, PROJECT, WORK (a temporary folder)
#   expect_failure 2 "box.obj" "vertices" -- "$SHELLMORPH" interpolate ...
#   cli_finish              # prints the summary; exits 1 if any check failed
#
# Every check prints one line, "ok N - what" or "FAIL N - what" (with the
# evidence), and counting continues after a failure so that one run shows
# every problem.

cli_setup() {
  if [[ $# -lt 2 ]]; then
    echo "usage: bash $0 PATH_TO_shellmorph PROJECT_SOURCE_DIR" >&2
    exit 2
  fi
  SHELLMORPH=$1
  PROJECT=$2
  SAMPLES=$PROJECT/samples
  if [[ ! -x $SHELLMORPH ]]; then
    echo "FAIL - $SHELLMORPH is not an executable" >&2
    exit 1
  fi
  export OPENBLAS_NUM_THREADS=1
  export LC_ALL=C
  WORK=$(mktemp -d "${TMPDIR:-/tmp}/shellmorph-cli.XXXXXX")
  trap 'rm -rf "$WORK"' EXIT
  CHECKS=0
  FAILURES=0
  START_SECONDS=$SECONDS
  # The last command run by run_command: its exit code, stdout and stderr.
  RC=0
  OUT_FILE=$WORK/.stdout
  ERR_FILE=$WORK/.stderr
}

pass() {
  CHECKS=$((CHECKS + 1))
  echo "ok $CHECKS - $*"
}

fail() {
  CHECKS=$((CHECKS + 1))
  FAILURES=$((FAILURES + 1))
  echo "FAIL $CHECKS - $*"
}

#! check DESCRIPTION -- COMMAND...: one check that passes if COMMAND succeeds.
check() {
  local what=$1
  shift
  [[ ${1-} == -- ]] && shift
  if "$@"; then pass "$what"; else fail "$what"; fi
}

#! Shows the captured output of the last command, indented, after a failure.
show_output() {
  if [[ -s $OUT_FILE ]]; then
    echo "    stdout:"
    head -c 2000 "$OUT_FILE" | sed 's/^/      /'
  fi
  if [[ -s $ERR_FILE ]]; then
    echo "    stderr:"
    head -c 2000 "$ERR_FILE" | sed 's/^/      /'
  fi
}

#! run_command COMMAND...: runs it with stdin closed; sets RC, OUT_FILE, ERR_FILE.
run_command() {
  RC=0
  "$@" >"$OUT_FILE" 2>"$ERR_FILE" </dev/null || RC=$?
}

#! A printable form of a command line, for the check descriptions.
describe_command() {
  local word text=""
  for word in "$@"; do
    word=${word//"$WORK"/WORK}
    word=${word//"$SAMPLES"/samples}
    word=${word//"$SHELLMORPH"/shellmorph}
    text+="${text:+ }$word"
  done
  printf '%s' "$text"
}

#! expect_failure CODE FRAGMENT... -- COMMAND...
#! Runs COMMAND; checks that it exits with CODE, that stderr holds every
#! FRAGMENT (fixed strings) on a line starting "error: ", that it is no
#! internal error, and that stdout is empty. Counts as one check.
expect_failure() {
  local code=$1
  shift
  local fragments=()
  while [[ $# -gt 0 && $1 != -- ]]; do
    fragments+=("$1")
    shift
  done
  shift  # the --
  local what
  what="$(describe_command "$@") -> exit $code"
  run_command "$@"
  local problems=()
  [[ $RC -eq $code ]] || problems+=("exit code $RC, expected $code")
  [[ -s $OUT_FILE ]] && problems+=("stdout is not empty")
  grep -q '^error: ' "$ERR_FILE" || problems+=("no 'error: ' line on stderr")
  grep -q 'internal error' "$ERR_FILE" && problems+=("an internal error")
  local fragment
  for fragment in "${fragments[@]}"; do
    grep -F -q -- "$fragment" "$ERR_FILE" || problems+=("stderr lacks '$fragment'")
  done
  if [[ ${#problems[@]} -eq 0 ]]; then
    pass "$what: $(describe_command "$(head -n 1 "$ERR_FILE")")"
  else
    fail "$what: $(IFS=';'; echo "${problems[*]}")"
    show_output
  fi
}

#! expect_success DESCRIPTION -- COMMAND...
#! Runs COMMAND; checks exit 0 and nothing on stderr. Returns 1 on failure.
expect_success() {
  local what=$1
  shift
  [[ ${1-} == -- ]] && shift
  run_command "$@"
  if [[ $RC -eq 0 && ! -s $ERR_FILE ]]; then
    pass "$what"
    return 0
  fi
  fail "$what: exit code $RC$([[ -s $ERR_FILE ]] && echo ', stderr not empty')"
  show_output
  return 1
}

#! A file of known bytes that a failing command must leave alone.
make_sentinel() {
  printf 'sentinel: must survive a failed run\n\000\001\002\n' >"$1"
}

#! Files named like the atomic writer's temporaries (OUT.tmp-XXXXXX) in DIR.
stray_temporaries() {
  find "$1" -name '*.tmp-*' -print
}

#! An environment setting for `env` that turns LeakSanitizer off (in the
#! sanitized build): its thread at exit would count among a process's
#! threads, and where no thread can be started it cannot run.
no_leak_check() { echo "ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"; }

#! True where a run can be limited to one process: the limit holds for users
#! other than root, so the run is nobody's (root, runuser and prlimit needed).
can_limit_processes() {
  [[ $(id -u) -eq 0 ]] && command -v runuser >/dev/null && command -v prlimit >/dev/null
}

#! limited_folder FILE...: makes $WORK/limited, writable by nobody, with
#! copies of FILEs, and prints its path.
limited_folder() {
  local folder=$WORK/limited
  mkdir "$folder"
  cp "$@" "$folder/"
  chmod 755 "$WORK"
  chmod 777 "$folder"
  echo "$folder"
}

#! limited COMMAND...: COMMAND as nobody, limited to one process (no thread
#! or child can be started), OpenBLAS on one thread, no leak check.
limited() {
  runuser -u nobody -- env "$(no_leak_check)" OPENBLAS_NUM_THREADS=1 prlimit --nproc=1 "$@"
}

#! most_during COUNT COMMAND...: runs COMMAND (its output discarded) and
#! prints the largest number `COUNT PID` printed while it ran, sampled every
#! 10 ms.
most_during() {
  local count=$1 pid most=0 now
  shift
  "$@" >/dev/null 2>&1 &
  pid=$!
  while kill -0 "$pid" 2>/dev/null; do
    now=$("$count" "$pid")
    ((now > most)) && most=$now
    sleep 0.01
  done
  wait "$pid" || true
  echo "$most"
}
thread_count() { ls "/proc/$1/task" 2>/dev/null | wc -l; }
child_count() { cat "/proc/$1/task/$1/children" 2>/dev/null | wc -w; }
#! The most threads COMMAND's process held at once (shellmorph's pool keeps
#! the threads it starts, so a sample catches them).
most_threads() { most_during thread_count "$@"; }
#! The most child processes COMMAND's process had at once.
most_children() { most_during child_count "$@"; }

cli_finish() {
  local seconds=$((SECONDS - START_SECONDS))
  if [[ $FAILURES -eq 0 ]]; then
    echo "PASS: $CHECKS checks in ${seconds}s"
    exit 0
  fi
  echo "FAILED: $FAILURES of $CHECKS checks (${seconds}s)"
  exit 1
}
