#!/usr/bin/env bash
# The main job on a built-in example: builds indoormap, generates a synthetic apartment scanned by a static
# laser scanner (with its truth), and describes the scans. Output folder: build/demo (or $1).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
out="${1:-build/demo}"
echo
echo "== indoormap synth --preset apartment --sensor tls --seed 1 --out $out"
build/bin/indoormap synth --preset apartment --sensor tls --seed 1 --out "$out" --overwrite
echo
echo "== indoormap info $out/scan_*.ply"
build/bin/indoormap info "$out"/scan_*.ply
echo
echo "Plan with the truth: $out/plan_0.png; truth: $out/truth.json"
