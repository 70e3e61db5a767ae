#!/bin/bash
# Room segmentation quality on synth scenes: `indoormap run` (or `indoormap rooms` with --rooms-only; add
# `-- --no-walls` for the seed's method without the walls stage), then
# `indoormap eval rooms`; a row per scene (seed 001's one-to-one > 85 % rule and the ipa_room_segmentation
# per-pixel measures) and the totals.
#   bench/bench_rooms.sh [--seeds "1 2"] [--rooms-only] [--keep DIR] [-- extra options for run/rooms]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${INDOORMAP:-$root/build/bin/indoormap}
seeds="1 2"; mode=run; keep=""
while [ $# -gt 0 ]; do
    case $1 in
        --seeds) seeds=$2; shift 2;;
        --rooms-only) mode=rooms; shift;;
        --keep) keep=$2; shift 2;;
        --) shift; break;;
        *) echo "bench_rooms.sh: unknown argument $1" >&2; exit 2;;
    esac
done
work=${keep:-$(mktemp -d)}
mkdir -p "$work"
[ -n "$keep" ] || trap 'rm -rf "$work"' EXIT
printf '%-12s %-6s %4s %5s %5s %7s %9s %7s %8s %8s\n' preset sensor seed truth found matched precision recall "pixel P" "pixel R"
for preset in apartment office house hall nonmanhattan; do
    for sensor in tls mobile; do
        for seed in $seeds; do
            d=$work/$preset-$sensor-$seed
            [ -f "$d/truth.json" ] || "$bin" synth --preset "$preset" --sensor "$sensor" --seed "$seed" --out "$d" --no-render --overwrite >/dev/null
            if [ "$sensor" = mobile ]; then in=("$d/scan.ply" --trajectory "$d/trajectory.txt")
            else in=("$d"/scan_*.ply --viewpoints "$d/viewpoints.json"); fi
            rm -rf "$d/out"
            "$bin" "$mode" "${in[@]}" --out "$d/out" "$@" >/dev/null 2>"$d/err.txt" || { echo "failed: $preset $sensor $seed" >&2; cat "$d/err.txt" >&2; exit 1; }
            "$bin" eval rooms --truth "$d/truth.json" "$d/out" --json > "$d/eval.json"
            python3 - "$d/eval.json" "$preset" "$sensor" "$seed" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print('%-12s %-6s %4s %5d %5d %7d %8.1f%% %6.1f%% %7.1f%% %7.1f%%' % (sys.argv[2], sys.argv[3], sys.argv[4], j['truth_rooms'], j['found_rooms'],
      j['matched'], 100 * j['precision'], 100 * j['recall'], 100 * j['pixel_precision'], 100 * j['pixel_recall']))
PY
        done
    done
done | tee "$work/table.txt"
awk '{t += $4; f += $5; m += $6; pp += $9; pr += $10; n++}
     END {printf "%-24s %5d %5d %7d %8.1f%% %6.1f%% %7.1f%% %7.1f%%\n", "total (pixel: mean)", t, f, m, 100 * m / f, 100 * m / t, pp / n, pr / n}' "$work/table.txt"
