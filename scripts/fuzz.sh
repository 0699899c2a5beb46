#!/usr/bin/env bash
# Builds the libFuzzer entry points under fuzz/ with clang (ASan + UBSan)
# into ./build-fuzz and runs each for a bounded time, starting from the
# committed seeds in fuzz/corpus/. Installs clang and its runtime if missing.
#
#   ./scripts/fuzz.sh [SECONDS_PER_FUZZER]     (default 60)
#
# FUZZ_SEED=N fixes libFuzzer's random seed (CI uses 1, so a run can be
# repeated); unset or 0, every run mutates differently.
#
# Exits 1 if any fuzzer finds a crash, a leak, a hang (> 10 s per input) or
# an input that needs more than 2 GB; the input is in build-fuzz/artifacts/.
# New interesting inputs collect in build-fuzz/corpus/ (not in the repo);
# add the ones that found a bug to fuzz/corpus/ after fixing it.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=${1:-60}
[[ $seconds =~ ^[0-9]+$ && $seconds -gt 0 ]] || { echo "usage: $0 [SECONDS_PER_FUZZER]" >&2; exit 1; }

"$here/scripts/install-deps.sh"
clang=clang++-14
if ! command -v "$clang" >/dev/null 2>&1 || ! dpkg-query -W -f='${Status}' libclang-rt-14-dev 2>/dev/null | grep -q "install ok installed"; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "fuzz: installing clang-14 libclang-rt-14-dev" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq clang-14 libclang-rt-14-dev >&2
fi

build=$here/build-fuzz
CXX=$clang cmake -S "$here/fuzz" -B "$build" -G Ninja >&2
cmake --build "$build" -j"$(nproc)" --target fuzz_pin_list fuzz_handle_list fuzz_mesh_reader >&2

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export OPENBLAS_NUM_THREADS=1
mkdir -p "$build/artifacts"
status=0
for name in pin_list handle_list mesh_reader; do
  case $name in
    pin_list) seeds=$here/fuzz/corpus/pins dict=() ;;
    handle_list) seeds=$here/fuzz/corpus/handles dict=() ;;
    mesh_reader) seeds=$here/fuzz/corpus/mesh dict=(-dict="$here/fuzz/mesh.dict") ;;
  esac
  work=$build/corpus/$name
  mkdir -p "$work"
  echo "fuzz: $name for ${seconds}s" >&2
  if ! "$build/fuzz_$name" "$work" "$seeds" "${dict[@]}" -max_total_time="$seconds" \
    -seed="${FUZZ_SEED:-0}" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$build/artifacts/$name-" 2>"$build/$name.log"; then
    echo "fuzz: $name FAILED; see $build/$name.log and $build/artifacts/" >&2
    tail -n 40 "$build/$name.log" >&2
    status=1
  fi
  grep -E '^stat::number_of_executed_units|^#[0-9]+ +DONE' "$build/$name.log" | sed "s/^/fuzz: $name: /" >&2 || true
done
exit $status
