#!/usr/bin/env bash
# Installs what shellmorph needs to build and test on Debian 12 (bookworm):
# the compilers, CMake, the four libraries of the design card, GoogleTest,
# and the Khronos glTF-Validator (npm) for the test suite. Safe to re-run:
# it installs only what is missing.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libceres-dev libsuitesparse-dev libopenblas-dev
  libcgal-dev libtinygltf-dev libopenmesh-dev libpng-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev
  python3 nodejs npm clang-format
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# nodejs/npm may come from elsewhere than Debian: a working node+npm is enough.
if command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1; then
  missing=("${missing[@]/nodejs/}")
  missing=("${missing[@]/npm/}")
fi
read -r -a missing <<<"${missing[*]:-}"

if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "install-deps: installing ${missing[*]}" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >&2
fi

# The glTF validator lives in the project's own tool folder, not globally.
tools="$here/.tools"
if [ ! -f "$tools/node_modules/gltf-validator/package.json" ]; then
  echo "install-deps: installing gltf-validator into .tools" >&2
  mkdir -p "$tools"
  (cd "$tools" && npm install --no-audit --no-fund --prefix "$tools" gltf-validator@2.0.0-dev.3.10 >&2)
fi
