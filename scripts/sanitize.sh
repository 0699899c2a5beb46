#!/usr/bin/env bash
# Builds the test suite with AddressSanitizer and UndefinedBehaviorSanitizer
# (GCC) into ./build-asan and runs all of it there: the unit tests and the
# command-line tests, which then run an instrumented shellmorph. Any finding
# fails the test that triggers it. Extra arguments go to ctest.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/scripts/install-deps.sh"
build=$here/build-asan
# Eigen stops trusting malloc's alignment under ASan and then frees with its
# own scheme what the (uninstrumented) Ceres library malloc'ed: a false
# heap-buffer-overflow. Ceres was built trusting glibc's 16-byte alignment, so
# this build does too.
flags="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
flags+=" -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" \
  -DSHELLMORPH_BUILD_BENCH=OFF >&2
cmake --build "$build" -j"$(nproc)" >&2
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1:check_initialization_order=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" --timeout 1800 "$@"
