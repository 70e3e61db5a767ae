#!/usr/bin/env bash
# The batch row of docs/batch.md: 6 synth buildings by `indoormap batch` on a local cluster of 2 workers
# against the same 6 by `indoormap run` one after another (each run then has every core), median of REPS.
# Usage: bash batch/bench_batch.sh [POINTS=300000] [REPS=3] [PRESET=apartment]   (after scripts/build.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${INDOORMAP_BIN:-build/bin/indoormap}
POINTS=${1:-300000}
REPS=${2:-3}
PRESET=${3:-apartment}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

echo "buildings:" > "$WORK/buildings.yaml"
for i in 1 2 3 4 5 6; do
  "$BIN" -q synth --preset "$PRESET" --points "$POINTS" --seed "$i" --no-render --out "$WORK/scenes/b$i"
  printf '  - name: b%s\n    scans: scenes/b%s/*.ply\n' "$i" "$i" >> "$WORK/buildings.yaml"
done

seconds() { local t0 t1; t0=$(date +%s.%N); "$@" > /dev/null; t1=$(date +%s.%N); awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }'; }
median() { sort -n | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
one_after_another() {
  for i in 1 2 3 4 5 6; do "$BIN" -q run "$WORK"/scenes/b$i/*.ply --out "$WORK/seq/b$i" --overwrite; done
}

seq_times=() batch_times=()
for r in $(seq "$REPS"); do
  rm -rf "$WORK/seq" "$WORK/batch"
  seq_times+=("$(seconds one_after_another)")
  batch_times+=("$(seconds "$BIN" batch "$WORK/buildings.yaml" --out "$WORK/batch" --workers 2)")
done
s=$(printf '%s\n' "${seq_times[@]}" | median)
b=$(printf '%s\n' "${batch_times[@]}" | median)
echo "one after another: ${seq_times[*]} s; batch on 2 workers: ${batch_times[*]} s"
awk -v k="$PRESET" -v p="$POINTS" -v s="$s" -v b="$b" 'BEGIN { printf "| 6 x %s tls, %d points | %.1f s | %.1f s | x%.2f |\n", k, p, s, b, s / b }'
