#!/usr/bin/env bash
# Configure (once) and build. Usage: scripts/build.sh [--asan] [extra cmake -D options...]
#   default: Release build in build/ (CLI at build/bin/indoormap, tests, benchmarks)
#   --asan : core + io and their tests under AddressSanitizer + UBSan, in build-asan/
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh

dir=build
args=(-G Ninja -DCMAKE_BUILD_TYPE=Release)
if [ "${1:-}" = "--asan" ]; then
  shift
  dir=build-asan
  args=(-G Ninja -DCMAKE_BUILD_TYPE=Debug -DINDOORMAP_SANITIZE=ON -DINDOORMAP_IO_ONLY=ON)
fi
if [ ! -f "$dir/build.ninja" ] || [ $# -gt 0 ]; then
  cmake -S . -B "$dir" "${args[@]}" "$@" > "$dir.configure.log" 2>&1 || { cat "$dir.configure.log"; exit 1; }
fi
cmake --build "$dir" --parallel "$(nproc)"
