#!/usr/bin/env bash
# Installs what is missing, then configures and builds shellmorph (Release)
# into ./build. Extra arguments go to the CMake configure step.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$here/scripts/install-deps.sh"
cmake -S "$here" -B "$here/build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >&2
cmake --build "$here/build" -j"$(nproc)" >&2
