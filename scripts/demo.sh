#!/usr/bin/env bash
# The main job on a built-in example: builds indoormap, generates a synthetic apartment scanned by a static
# laser scanner (with its truth), runs the whole pipeline on it and scores the result against the truth.
# Output folder: build/demo (or $1); open build/demo/run/report.html in a browser.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
out="${1:-build/demo}"
echo
echo "== indoormap synth --preset apartment --sensor tls --seed 1 --out $out/scans"
build/bin/indoormap synth --preset apartment --sensor tls --seed 1 --out "$out/scans" --overwrite
echo
echo "== indoormap run $out/scans/scan_*.ply --out $out/run"
build/bin/indoormap run "$out"/scans/scan_*.ply --out "$out/run" --overwrite --title "synthetic apartment"
echo
echo "== indoormap eval walls / rooms against the truth"
build/bin/indoormap eval walls --truth "$out/scans/truth.json" "$out/run"
build/bin/indoormap eval rooms --truth "$out/scans/truth.json" "$out/run"
echo
echo "Report: $out/run/report.html (open it in a browser); plan with the truth: $out/scans/plan_0.png"
