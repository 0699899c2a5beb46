#!/usr/bin/env bash
# Jobs side by side against one job on all cores: the wall time of one
# `shellmorph batch` over a manifest of K copies of one job (each on every
# core, the default), against as many `batch --shard I/N --threads 1` as there
# are cores, side by side over the same manifest, and against one `batch
# --jobs CORES` (one job a core, each a process of its own), and whether all
# three wrote the same bytes.
#
#   bench/batch.sh [JOBS]   JOBS: copies of each job (default 4)
#
# The jobs: the 10k-vertex tube bent by 180 degrees (made here) and, when
# Debian's libcgal-demo is installed, its camel twisted by 90 degrees; 24
# frames each. Needs shellmorph built (BUILD=dir, default build/) and
# python3. OPENBLAS_NUM_THREADS defaults to 1 (as in bench/scale.sh).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
tool=${BUILD:-$root/build}/shellmorph
copies=${1:-4}
[ -x "$tool" ] || { echo "batch.sh: $tool not built (./scripts/build.sh)" >&2; exit 1; }
[[ "$copies" =~ ^[1-9][0-9]*$ ]] || { echo "usage: bench/batch.sh [JOBS]" >&2; exit 2; }
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
cores=$(nproc)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"

pairs=(tube)
python3 "$root/samples/make_samples.py" --tube 160 64 0 tube-0.obj
python3 "$root/samples/make_samples.py" --tube 160 64 180 tube-1.obj
echo "0-63 10240" >tube-pins.txt
archive=$(dpkg -L libcgal-demo 2>/dev/null | grep -m1 '/data\.tar\.gz$' || true)
if [ -n "$archive" ]; then
  tar -xzf "$archive" data/meshes/camel.off
  python3 "$here/pose_mesh.py" data/meshes/camel.off camel-0.obj camel-1.obj camel-pins.txt --twist 90
  pairs+=(camel)
else
  echo "# the camel skipped: libcgal-demo is not installed"
fi

seconds() {  # seconds COMMAND...: its wall time
  local start end
  start=$(date +%s.%N)
  "$@"
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" 'BEGIN { printf "%.2f", b - a }'
}

side_by_side() {  # side_by_side MANIFEST: one shard a core at --threads 1
  local i pids=()
  for ((i = 0; i < cores; ++i)); do
    "$tool" batch "$1" --shard "$i/$cores" --threads 1 --quiet 2>>shards.err &
    pids+=($!)
  done
  for pid in "${pids[@]}"; do wait "$pid"; done
}

echo "# bench/batch.sh, $(date -u '+%Y-%m-%d %H:%M UTC'), $cores cores, OPENBLAS_NUM_THREADS=$OPENBLAS_NUM_THREADS"
printf '%-8s %5s %12s %14s %8s %7s %8s %6s\n' pair jobs "one_batch_s" "side_by_side_s" speedup jobs_s speedup bytes
for pair in "${pairs[@]}"; do
  for run in one side jobs; do  # a manifest for each way, writing RUN-PAIR-K.glb
    for ((k = 0; k < copies; ++k)); do
      printf '{"source":"%s-0.obj","target":"%s-1.obj","pins":"%s-pins.txt","frames":24,"output":"%s-%s-%d.glb"}\n' \
        "$pair" "$pair" "$pair" "$run" "$pair" "$k"
    done >"$run.jsonl"
  done
  one=$(seconds "$tool" batch one.jsonl --quiet 2>>one.err)
  side=$(seconds side_by_side side.jsonl)
  at_once=$(seconds "$tool" batch jobs.jsonl --jobs "$cores" --quiet 2>>jobs.err)
  same=yes
  for ((k = 0; k < copies; ++k)); do
    cmp -s "one-$pair-$k.glb" "side-$pair-$k.glb" || same=no
    cmp -s "one-$pair-$k.glb" "jobs-$pair-$k.glb" || same=no
  done
  printf '%-8s %5d %12s %14s %7.2fx %7s %7.2fx %6s\n' "$pair" "$copies" "$one" "$side" \
    "$(awk -v a="$one" -v b="$side" 'BEGIN { print a / b }')" "$at_once" \
    "$(awk -v a="$one" -v b="$at_once" 'BEGIN { print a / b }')" "$same"
done
echo "# one_batch_s: one batch, every job on all $cores cores; side_by_side_s: $cores shards side by side,"
echo "# --threads 1 each; jobs_s: one batch --jobs $cores; speedups over one_batch_s; bytes: whether all"
echo "# three wrote the same files; load at the end: $(uptime | sed 's/.*load average: //')"
