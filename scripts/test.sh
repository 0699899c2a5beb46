#!/usr/bin/env bash
# Quick start, part 2: install, build, and run the whole test suite (unit
# tests, command-line tests, glTF validation of every written file).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/scripts/build.sh"
# Small systems: OpenBLAS's thread pool only costs time here.
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
ctest --test-dir "$here/build" --output-on-failure -j"$(nproc)" --timeout 600
