#!/usr/bin/env bash
# The output is byte for byte the same for every --threads: on a tube large
# enough (2.9k vertices) that the evaluation really is split among threads;
# the default follows the CPUs the process may run on.
set -euo pipefail
source "$(dirname "$0")/lib.bash"
cli_setup "$@"

python3 "$PROJECT/samples/make_samples.py" --tube 60 48 0 "$WORK/tube.obj"
python3 "$PROJECT/samples/make_samples.py" --tube 60 48 60 "$WORK/bent.obj"
seq 0 47 > "$WORK/pins.txt"
echo $((60 * 48)) >> "$WORK/pins.txt"

for threads in 1 2 3; do
  expect_success "interpolate with --threads $threads" -- "$SHELLMORPH" interpolate "$WORK/tube.obj" "$WORK/bent.obj" \
    --pins "$WORK/pins.txt" --frames 5 --threads "$threads" -o "$WORK/t$threads.glb"
done
check "--threads 2 writes the same bytes as --threads 1" -- cmp "$WORK/t1.glb" "$WORK/t2.glb"
check "--threads 3 writes the same bytes as --threads 1" -- cmp "$WORK/t1.glb" "$WORK/t3.glb"
expect_failure 1 "--threads" -- "$SHELLMORPH" interpolate "$WORK/tube.obj" "$WORK/bent.obj" \
  --threads -1 -o "$WORK/x.glb"

# The default (--threads 0) is one thread per CPU the process may run on: a
# process bound to one CPU (taskset, a farm task's cpuset) holds fewer
# threads than the same run at --threads 2, and writes the same bytes.
if command -v taskset >/dev/null && taskset -c 0 true 2>/dev/null; then
  bound=$(most_threads env "$(no_leak_check)" taskset -c 0 "$SHELLMORPH" interpolate "$WORK/tube.obj" "$WORK/bent.obj" \
    --pins "$WORK/pins.txt" --frames 5 -o "$WORK/bound.glb")
  two=$(most_threads env "$(no_leak_check)" taskset -c 0 "$SHELLMORPH" interpolate "$WORK/tube.obj" "$WORK/bent.obj" \
    --pins "$WORK/pins.txt" --frames 5 --threads 2 -o "$WORK/bound2.glb")
  check "bound to one CPU, the default holds fewer threads ($bound) than --threads 2 ($two)" \
    -- test "$bound" -lt "$two"
  check "... and writes the same bytes as --threads 1" -- cmp "$WORK/t1.glb" "$WORK/bound.glb"
else
  echo "# not run: the one-CPU check needs taskset and the right to bind a process"
fi

# Where no thread can be started (a container's process limit), the work
# runs on the calling thread: the same bytes, not an error. The limit holds
# for users other than root, so the run is nobody's, limited to 1 process.
# (No leak check there: LeakSanitizer needs a thread of its own.)
if can_limit_processes; then
  limited=$(limited_folder "$WORK/tube.obj" "$WORK/bent.obj" "$WORK/pins.txt")
  expect_success "--threads 2 with no thread to be had" -- limited \
    "$SHELLMORPH" interpolate "$limited/tube.obj" "$limited/bent.obj" --pins "$limited/pins.txt" \
    --frames 5 --threads 2 -o "$limited/t2.glb"
  check "... writes the same bytes as --threads 1" -- cmp "$WORK/t1.glb" "$limited/t2.glb"
else
  echo "# not run: the process-limit check needs root, runuser and prlimit"
fi
cli_finish
