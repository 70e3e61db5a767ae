#!/usr/bin/env bash
# The main job on a built-in example: builds indoormap, then describes the example scan.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
echo
echo "== indoormap info examples/box_room.xyz"
build/bin/indoormap info examples/box_room.xyz
