#!/bin/bash
# Real floor plans (the ipa_room_segmentation maps in ../shared/data/ipa-plans, or --plans DIR with the same
# file names): each map extruded by `indoormap synth --plan` (bare and furnished; tls: a station per room,
# mobile: a walk through the doors), `indoormap run`, then
#   rooms       eval rooms: per-pixel recall / precision (ipa's measure) and seed 001's strict one
#   wall faces  eval rooms --file rooms_from_walls.geojson: the walls stage's closed faces as rooms, per pixel
#   navigation  eval navgraph --plan: room pairs a truth door joins, found (recall / precision), and the
#               links that pass an occupied pixel of the plan
# a row per map, the means, and ipa's own Voronoi segmentation on the same maps (from the data's README).
# Runs use the defaults; options after -- are passed to indoormap run (e.g. --set rooms.passage_ratio=0.9).
#   bench/bench_plans.sh [--plans DIR] [--sensors "tls mobile"] [--variants "bare furnished"] [--points N]
#                        [--lintel H] [--maps "office_e NLB"] [--keep DIR] [-- extra options for run]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${INDOORMAP:-$root/build/bin/indoormap}
plans=$root/../shared/data/ipa-plans
sensors=tls; variants="bare furnished"; points=2000000; lintel=0; maps=""; keep=""
while [ $# -gt 0 ]; do
    case $1 in
        --plans) plans=$2; shift 2;;
        --sensors) sensors=$2; shift 2;;
        --variants) variants=$2; shift 2;;
        --points) points=$2; shift 2;;
        --lintel) lintel=$2; shift 2;;
        --maps) maps=$2; shift 2;;
        --keep) keep=$2; shift 2;;
        --) shift; break;;
        *) echo "bench_plans.sh: unknown argument $1" >&2; exit 2;;
    esac
done
[ -d "$plans" ] || { echo "bench_plans.sh: no plans at $plans (--plans DIR)" >&2; exit 2; }
if [ -z "$maps" ]; then
    for f in "$plans"/*_gt_segmentation.png; do maps="$maps $(basename "$f" _gt_segmentation.png)"; done
fi
work=${keep:-$(mktemp -d)}
mkdir -p "$work"
[ -n "$keep" ] || trap 'rm -rf "$work"' EXIT
printf '%-16s %-9s %-6s %5s %5s | %6s %6s %6s %6s | %6s %6s | %6s %6s %5s | %6s\n' map variant sensor truth found \
    "pix R" "pix P" "str R" "str P" "face R" "face P" "nav R" "nav P" cross "run s"
for map in $maps; do
    for variant in $variants; do
        for sensor in $sensors; do
            d=$work/$map-$variant-$sensor
            furn=()
            if [ "$variant" = furnished ]; then
                [ -f "$plans/${map}_furnitures.png" ] || continue
                furn=(--furniture "$plans/${map}_furnitures.png")
            fi
            [ -f "$d/truth.json" ] || "$bin" -q synth --plan "$plans/$map.png" --plan-truth "$plans/${map}_gt_segmentation.png" "${furn[@]}" \
                --lintel "$lintel" --sensor "$sensor" --points "$points" --out "$d" --overwrite >/dev/null
            if [ "$sensor" = mobile ]; then in=("$d/scan.ply" --trajectory "$d/trajectory.txt")
            else in=("$d"/scan_*.ply --viewpoints "$d/viewpoints.json"); fi
            rm -rf "$d/out"
            t0=$(date +%s.%N)
            "$bin" -q run "${in[@]}" --out "$d/out" "$@" >/dev/null 2>"$d/err.txt" || { echo "failed: $map $variant $sensor" >&2; cat "$d/err.txt" >&2; exit 1; }
            t1=$(date +%s.%N)
            "$bin" eval rooms --truth "$d/truth.json" "$d/out" --json > "$d/rooms.json"
            "$bin" eval rooms --truth "$d/truth.json" "$d/out" --file rooms_from_walls.geojson --json > "$d/faces.json"
            "$bin" eval navgraph --truth "$d/truth.json" "$d/out" --plan "$plans/$map.png" --route-pairs 0 --json > "$d/nav.json"
            python3 - "$d" "$map" "$variant" "$sensor" "$t0" "$t1" <<'PY'
import json, sys
d = sys.argv[1]
r, f, n = (json.load(open(f'{d}/{k}.json')) for k in ('rooms', 'faces', 'nav'))
print('%-16s %-9s %-6s %5d %5d | %6.3f %6.3f %6.3f %6.3f | %6.3f %6.3f | %6.3f %6.3f %5d | %6.1f' % (
    sys.argv[2], sys.argv[3], sys.argv[4], r['truth_rooms'], r['found_rooms'], r['pixel_recall'], r['pixel_precision'],
    r['recall'], r['precision'], f['pixel_recall'], f['pixel_precision'], n['recall'], n['precision'],
    n['links_crossing_plan'], float(sys.argv[6]) - float(sys.argv[5])))
PY
        done
    done
done | tee "$work/table.txt"
python3 - "$work/table.txt" "$plans/README.md" <<'PY'
import re, sys
rows = [l.split() for l in open(sys.argv[1]) if l.strip()]
def mean(col, sel): 
    v = [float(r[col]) for r in rows if sel(r)]
    return sum(v) / len(v) if v else float('nan')
groups = sorted({(r[1], r[2]) for r in rows})
for variant, sensor in groups:
    sel = lambda r: r[1] == variant and r[2] == sensor
    print('%-16s %-9s %-6s %5s %5s | %6.3f %6.3f %6.3f %6.3f | %6.3f %6.3f | %6.3f %6.3f %5d |' % (
        'mean', variant, sensor, '', '', mean(6, sel), mean(7, sel), mean(8, sel), mean(9, sel), mean(11, sel), mean(12, sel),
        mean(14, sel), mean(15, sel), sum(int(r[16]) for r in rows if sel(r))))
    print('%-16s %-9s %-6s %5s %5s | %6.3f %6.3f' % ('worst map', variant, sensor, '', '', min(float(r[6]) for r in rows if sel(r)),
                                                       min(float(r[7]) for r in rows if sel(r))))
# ipa's Voronoi segmentation on the same maps, as the data's README gives it (per-pixel recall / precision).
try:
    text = open(sys.argv[2]).read()
except OSError:
    sys.exit(0)
maps = {r[0] for r in rows}
for title, key in (('bare', '| bare map |'), ('furnished', '| furnished map |')):
    if key not in text: continue
    table = text[text.index(key):].split('\n\n')[0].splitlines()
    cols = [c.strip() for c in table[0].strip('|').split('|')]
    vi = cols.index('Voronoi')
    vals = []
    for line in table[2:]:
        c = [x.strip() for x in line.strip('|').split('|')]
        if c[0] in maps:
            rr, pp = (float(x) for x in c[vi].split('/'))
            vals.append((rr, pp))
    if vals:
        print('%-16s %-9s %-6s %5s %5s | %6.3f %6.3f   (ipa Voronoi, same maps)' % ('ipa Voronoi', title, '2D', '', '',
              sum(v[0] for v in vals) / len(vals), sum(v[1] for v in vals) / len(vals)))
PY
