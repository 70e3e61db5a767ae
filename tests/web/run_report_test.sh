#!/usr/bin/env bash
# report.html in headless Chromium: `indoormap run` on a synthetic apartment (again with a small point budget),
# a synthetic house (three storeys) and the shared apartment scans when they are present; then
# tests/web/report_test.mjs clicks through each page and checks what it draws against the run's files (the
# truth's number of rooms; 5 for the real apartment). Screenshots in $OUT.
# usage: run_report_test.sh BIN_DIR OUT_DIR [SHARED_DATA_DIR]    (exit 77 = skipped)
set -euo pipefail
bin="$1"; out="$2"; shared="${3:-}"
here="$(cd "$(dirname "$0")" && pwd)"
if [ ! -x /usr/bin/chromium ] || ! command -v node >/dev/null; then
  echo "skipped: needs /usr/bin/chromium and node (scripts/install-deps.sh installs them)"; exit 77
fi
rm -rf "$out"; mkdir -p "$out"
truth_rooms() { node -e "console.log(require('$1/truth.json').rooms.length)"; }
"$bin/indoormap" -q synth --preset apartment --sensor tls --seed 1 --no-render --out "$out/synth"
"$bin/indoormap" -q run "$out"/synth/scan_*.ply --out "$out/synth-run" --title "synthetic apartment"
node "$here/report_test.mjs" "$out/synth-run" "$(truth_rooms "$out/synth")" "$out/synth-report.png"
echo "--- the same with a budget of 20000 points drawn"
"$bin/indoormap" -q run "$out"/synth/scan_*.ply --out "$out/synth-budget" --title "synthetic apartment" --set report.max_points=20000
node "$here/report_test.mjs" "$out/synth-budget" "$(truth_rooms "$out/synth")" "$out/synth-budget.png" 20000
echo "--- synthetic house"
"$bin/indoormap" -q synth --preset house --sensor tls --seed 1 --no-render --out "$out/house"
"$bin/indoormap" -q run "$out"/house/scan_*.ply --out "$out/house-run" --title "synthetic house"
node "$here/report_test.mjs" "$out/house-run" "$(node -e "console.log(require('$out/house-run/rooms.json').rooms.length)")" "$out/house-report.png"
if [ -n "$shared" ] && [ -d "$shared/a1-apartment" ]; then
  echo "--- a1 apartment"
  "$bin/indoormap" -q run "$shared"/a1-apartment/scan*.pcd --out "$out/a1-run" --title "a1 apartment"
  node "$here/report_test.mjs" "$out/a1-run" 5 "$out/a1-report.png"
else
  echo "a1 apartment: shared data not present, skipped"
fi
