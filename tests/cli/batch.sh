#!/usr/bin/env bash
# End-to-end: shellmorph batch runs a manifest's jobs in order, goes on past
# failed jobs and bad lines, ends with a summary, exits with the first
# failure's code; --shard I/N splits the manifest without overlap; --threads
# N reaches every job; --jobs N runs N at a time with the same results.
#
#   bash batch.sh PATH_TO_shellmorph PROJECT_SOURCE_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.bash"
cli_setup "$@"

SHELLMORPH=$(cd "$(dirname "$SHELLMORPH")" && pwd)/$(basename "$SHELLMORPH")  # before cd
cd "$WORK"
cp "$SAMPLES/box.obj" "$SAMPLES/box_pulled.obj" "$SAMPLES/box_pins.txt" .
cat >jobs.jsonl <<'JSON'
{"source":"box.obj","target":"box_pulled.obj","output":"a.glb","pins":["box_pins.txt"],"frames":4}
{"source":"box.obj","target":"box_pulled.obj","output":"b.gltf","pins":"box_pins.txt","frames":3,"fps":30,"stretch":2,"bend":0.01,"volume":100}
{"source":"box.obj","target":"missing.obj","output":"c.glb"}

{"source":"box.obj","target":"box_pulled.obj","output":"e.glb","frames":"many"}
{"source":"box.obj","target":"box_pulled.obj","output":"f.glb","frames":1}
{"source":"box.obj","target":"box_pulled.obj","output":"g.glb","frames":3,"colour":"red"}
not json
{"source":"box.obj","target":"box_pulled.obj","output":"i.glb","frames":3,"log":"i.jsonl"}
JSON

run_command "$SHELLMORPH" batch jobs.jsonl
check "a manifest with failing jobs: exit 2 (the first failure: missing.obj)" -- test "$RC" -eq 2
check "  ... the good jobs ran, before and after the failures" -- test -s a.glb -a -s b.gltf -a -s i.glb
check "  ... job 9's log: 1 frame line and the summary" -- test "$(wc -l <i.jsonl)" -eq 2
check "  ... no output for the failed jobs" -- test ! -e c.glb -a ! -e e.glb -a ! -e f.glb -a ! -e g.glb
check "  ... each failure printed with its line number" -- bash -c "
  grep -q '^error: jobs.jsonl:3: .*missing.obj' '$ERR_FILE' &&
  grep -q '^error: jobs.jsonl:5: \"frames\" must be a whole number' '$ERR_FILE' &&
  grep -q '^error: jobs.jsonl:6: --frames: 1 is out of range' '$ERR_FILE' &&
  grep -q '^error: jobs.jsonl:7: unknown key \"colour\"' '$ERR_FILE' &&
  grep -q '^error: jobs.jsonl:8: not JSON' '$ERR_FILE'"
check "  ... the summary is the last line" -- bash -c "tail -n 1 '$ERR_FILE' | grep -q -x \
  'batch: 8 jobs, 3 succeeded, 5 failed (line 3: exit 2; line 5: exit 2; line 6: exit 1; line 7: exit 2; line 8: exit 2)'"
check "  ... nothing on stdout" -- test ! -s "$OUT_FILE"
if [[ $(tail -n 1 "$ERR_FILE") != batch:* ]]; then show_output; fi
check "  ... job 2's options arrived (fps 30: 3 frames end at 2/30 s)" -- grep -q '0.0666666' b.gltf

# --jobs 3: the same jobs three at a time, each a process of its own: the
# same errors (in the order the jobs end), summary, exit code and bytes.
mkdir one_at_a_time
cp a.glb b.gltf i.glb one_at_a_time/
rm a.glb b.gltf i.glb
cp "$ERR_FILE" one_at_a_time.err
run_command "$SHELLMORPH" batch jobs.jsonl --jobs 3
check "--jobs 3: exit 2, the summary of the run one job at a time" -- bash -c "
  test $RC = 2 && test \"\$(tail -n 1 '$ERR_FILE')\" = \"\$(tail -n 1 one_at_a_time.err)\""
check "  ... the same error lines, each naming its manifest line" -- bash -c "
  diff <(sort one_at_a_time.err) <(sort '$ERR_FILE')"
check "  ... the same bytes" -- bash -c "
  cmp a.glb one_at_a_time/a.glb && cmp b.gltf one_at_a_time/b.gltf && cmp i.glb one_at_a_time/i.glb"
check "  ... job 9's log: 1 frame line and the summary" -- test "$(wc -l <i.jsonl)" -eq 2
expect_failure 1 "--jobs" "out of range" -- "$SHELLMORPH" batch jobs.jsonl --jobs 0
expect_failure 1 "--jobs" -- "$SHELLMORPH" batch jobs.jsonl --jobs two

head -n 2 jobs.jsonl >good.jsonl
run_command "$SHELLMORPH" batch good.jsonl --quiet
check "all jobs succeed, --quiet: exit 0, stderr only the summary" \
  -- test "$RC-$(wc -l <"$ERR_FILE")" = "0-1"
run_command "$SHELLMORPH" batch good.jsonl
check "  ... summary 'batch: 2 jobs, 2 succeeded, 0 failed'" \
  -- bash -c "tail -n 1 '$ERR_FILE' | grep -q -x 'batch: 2 jobs, 2 succeeded, 0 failed'"

# --threads N goes to every job: the same bytes for any N (interpolate's
# contract), also with the jobs split over two shards side by side.
cp a.glb a_default.glb
cp b.gltf b_default.gltf
for threads in 1 3; do
  run_command "$SHELLMORPH" batch good.jsonl --threads "$threads" --quiet
  check "--threads $threads: exit 0, the same bytes as the default" \
    -- bash -c "test $RC = 0 && cmp a.glb a_default.glb && cmp b.gltf b_default.gltf"
done
rm a.glb b.gltf
"$SHELLMORPH" batch good.jsonl --shard 0/2 --threads 1 --quiet 2>side0.txt &
side0=$!
"$SHELLMORPH" batch good.jsonl --shard 1/2 --threads 1 --quiet 2>side1.txt || side1_rc=$?
wait "$side0" || side0_rc=$?
check "two shards side by side at --threads 1: both exit 0, the same bytes" -- bash -c "
  test '${side0_rc:-0}-${side1_rc:-0}' = 0-0 && cmp a.glb a_default.glb && cmp b.gltf b_default.gltf"
# That the jobs get it: the most threads a job's process holds at once (the
# pool keeps its threads), with --threads 1 fewer than with --threads 3.
python3 "$PROJECT/samples/make_samples.py" --tube 60 48 0 tube.obj
python3 "$PROJECT/samples/make_samples.py" --tube 60 48 60 bent.obj
printf '0-47 2880\n' >tube_pins.txt
printf '{"source":"tube.obj","target":"bent.obj","pins":"tube_pins.txt","frames":6,"output":"t.glb"}\n' >tube.jsonl
no_leak_check=$(no_leak_check)  # LeakSanitizer's thread at exit would count
one=$(most_threads env "$no_leak_check" "$SHELLMORPH" batch tube.jsonl --threads 1 --quiet)
three=$(most_threads env "$no_leak_check" "$SHELLMORPH" batch tube.jsonl --threads 3 --quiet)
check "--threads reaches the job: at most $one threads with 1, $three with 3" -- test "$one" -lt "$three"
# --jobs 2 runs two jobs at once, each a process of its own; --jobs 1 runs
# them in its own process.
sed 's/"t.glb"/"t1.glb"/' tube.jsonl >tubes.jsonl
sed 's/"t.glb"/"t2.glb"/' tube.jsonl >>tubes.jsonl
two=$(most_children env "$no_leak_check" "$SHELLMORPH" batch tubes.jsonl --jobs 2 --quiet)
one=$(most_children env "$no_leak_check" "$SHELLMORPH" batch tubes.jsonl --jobs 1 --quiet)
check "--jobs 2: two job processes at once ($two; $one with --jobs 1)" -- test "$two-$one" = 2-0
check "  ... both written, the same bytes" -- bash -c "cmp t1.glb t.glb && cmp t2.glb t.glb"
# A batch stopped by a signal (a farm's scheduler stopping the task) takes
# its running jobs with it: two jobs of some seconds each (a 10k-vertex tube,
# 24 frames), stopped as soon as both have started, are gone within 2 s.
python3 "$PROJECT/samples/make_samples.py" --tube 160 64 0 long.obj
python3 "$PROJECT/samples/make_samples.py" --tube 160 64 180 long_bent.obj
printf '0-63 10240\n' >long_pins.txt
for k in 1 2; do
  printf '{"source":"long.obj","target":"long_bent.obj","pins":"long_pins.txt","frames":24,"output":"long%d.glb"}\n' "$k"
done >long.jsonl
"$SHELLMORPH" batch long.jsonl --jobs 2 --quiet 2>/dev/null &
batch_pid=$!
children=""
for _ in $(seq 200); do
  children=$(cat "/proc/$batch_pid/task/$batch_pid/children" 2>/dev/null || true)
  [[ $(wc -w <<<"$children") -eq 2 ]] && break
  sleep 0.01
done
kill -TERM "$batch_pid"
wait "$batch_pid" 2>/dev/null || true
left=""
for _ in $(seq 100); do
  left=""
  for child in $children; do kill -0 "$child" 2>/dev/null && left+=" $child"; done
  [[ -z $left ]] && break
  sleep 0.02
done
check "a batch killed by SIGTERM: its 2 running jobs end too (left:${left:- none})" \
  -- test "$(wc -w <<<"$children")-$left" = 2-
# Where no process can be started (a process limit; as in threads.sh, the
# run is nobody's, limited to 1 process), the jobs run in the batch's own.
if can_limit_processes; then
  limited=$(limited_folder tube.obj bent.obj tube_pins.txt tubes.jsonl)
  run_command limited bash -c "cd '$limited' && '$SHELLMORPH' batch tubes.jsonl --jobs 2 --threads 1"
  check "--jobs 2 with no process to be had: exit 0, both jobs here, a note each" -- bash -c "
    test $RC = 0 && test \$(grep -c '^note: tubes.jsonl:[12]: cannot start a process' '$ERR_FILE') = 2"
  check "  ... the same bytes" -- bash -c "cmp '$limited/t1.glb' t.glb && cmp '$limited/t2.glb' t.glb"
else
  echo "# not run: the process-limit check needs root, runuser and prlimit"
fi
expect_failure 1 "--threads" "out of range" -- "$SHELLMORPH" batch good.jsonl --threads -1
expect_failure 1 "--threads" -- "$SHELLMORPH" batch good.jsonl --threads many

# Shards: 3 tasks together run each line once.
for i in 0 1 2; do
  "$SHELLMORPH" batch jobs.jsonl --shard "$i/3" 2>"shard$i.txt" || true
done
check "--shard I/3: 8 jobs in all (2 + 3 + 3 non-blank lines)" -- bash -c "
  grep -q '^batch: 2 jobs.*(shard 0/3)' shard0.txt && grep -q '^batch: 3 jobs.*(shard 1/3)' shard1.txt &&
  grep -q '^batch: 3 jobs.*(shard 2/3)' shard2.txt"
check "  ... shard 1/3 runs lines 2, 5, 8" -- bash -c "
  grep -q 'jobs.jsonl:5:' shard1.txt && grep -q 'jobs.jsonl:8:' shard1.txt && ! grep -q 'jobs.jsonl:[1367]:' shard1.txt"

expect_failure 1 "--shard" -- "$SHELLMORPH" batch jobs.jsonl --shard 3/3
expect_failure 1 "--shard" -- "$SHELLMORPH" batch jobs.jsonl --shard 1
expect_failure 2 "nothing.jsonl" -- "$SHELLMORPH" batch nothing.jsonl
expect_failure 1 "batch takes one manifest" -- "$SHELLMORPH" batch

for file in a.glb b.gltf i.glb; do
  if report=$(node "$PROJECT/tests/validate_gltf.js" "$file" 2>&1); then
    pass "glTF-Validator: $(head -n 1 <<<"$report")"
  else
    fail "glTF-Validator: $report"
  fi
done

cli_finish
