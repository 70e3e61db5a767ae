#!/usr/bin/env bash
# report.html in headless Chromium: `indoormap run` on a synthetic apartment (and on the shared apartment
# scans when they are present), then tests/web/report_test.mjs checks the page: no console error, the
# truth's number of rooms (5 for the real apartment), a scripted route drawn. Screenshots in $OUT.
# usage: run_report_test.sh BIN_DIR OUT_DIR [SHARED_DATA_DIR]    (exit 77 = skipped)
set -euo pipefail
bin="$1"; out="$2"; shared="${3:-}"
here="$(cd "$(dirname "$0")" && pwd)"
if [ ! -x /usr/bin/chromium ] || ! command -v node >/dev/null; then
  echo "skipped: needs /usr/bin/chromium and node (scripts/install-deps.sh installs them)"; exit 77
fi
rm -rf "$out"; mkdir -p "$out"
"$bin/indoormap" -q synth --preset apartment --sensor tls --seed 1 --no-render --out "$out/synth"
"$bin/indoormap" -q run "$out"/synth/scan_*.ply --out "$out/synth-run" --title "synthetic apartment"
rooms=$(node -e "console.log(require('$out/synth/truth.json').rooms.length)")
node "$here/report_test.mjs" "$out/synth-run/report.html" "$rooms" "$out/synth-report.png"
if [ -n "$shared" ] && [ -d "$shared/a1-apartment" ]; then
  "$bin/indoormap" -q run "$shared"/a1-apartment/scan*.pcd --out "$out/a1-run" --title "a1 apartment"
  node "$here/report_test.mjs" "$out/a1-run/report.html" 5 "$out/a1-report.png"
else
  echo "a1 apartment: shared data not present, skipped"
fi
