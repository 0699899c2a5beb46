#!/usr/bin/env bash
# The output is byte for byte the same for every --threads: on a tube large
# enough (2.9k vertices) that the evaluation really is split among threads.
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
cli_finish
