#!/bin/bash
# Memory and time of the rooms stage on the 3-storey 'large' synth scene (mobile mapper), at the default
# voxel and at 0.05 m: `indoormap rooms` in its own process, peak RSS of that process, the stage's per-step
# times, and the rooms' quality against the truth (`indoormap eval rooms`).
#   bench/bench_rooms_memory.sh [--points N] [--seed S] [--voxels "0.08 0.05"] [--keep DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${INDOORMAP:-$root/build/bin/indoormap}
points=5000000; seed=1; voxels="0.08 0.05"; keep=""
while [ $# -gt 0 ]; do
    case $1 in
        --points) points=$2; shift 2;;
        --seed) seed=$2; shift 2;;
        --voxels) voxels=$2; shift 2;;
        --keep) keep=$2; shift 2;;
        *) echo "bench_rooms_memory.sh: unknown argument $1" >&2; exit 2;;
    esac
done
work=${keep:-$(mktemp -d)}
mkdir -p "$work"
[ -n "$keep" ] || trap 'rm -rf "$work"' EXIT
scene=$work/large-mobile-$seed-$points
[ -f "$scene/truth.json" ] || "$bin" synth --preset large --sensor mobile --seed "$seed" --points "$points" --out "$scene" --no-render --overwrite >/dev/null
printf '%-6s %10s %12s %12s %8s %9s %8s %8s %8s %8s %8s %6s %6s\n' voxel "bbox Mvox" "stored Mvox" "peak RSS MB" "wall s" "occupancy" EDT packing growth precision recall found truth
for v in $voxels; do
    out=$work/rooms-$v
    rm -rf "$out"
    python3 - "$bin" "$scene" "$out" "$v" <<'PY'
import json, re, resource, subprocess, sys, time
bin, scene, out, v = sys.argv[1:5]
t = time.monotonic()
p = subprocess.run([bin, 'rooms', scene + '/scan.ply', '--trajectory', scene + '/trajectory.txt', '--voxel', v, '--out', out, '--quiet'],
                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
wall = time.monotonic() - t
if p.returncode != 0:
    sys.exit('indoormap rooms failed:\n' + p.stdout)
rss_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
steps = re.search(r'occupancy ([\d.]+) s, EDT ([\d.]+) s, packing ([\d.]+) s, growth ([\d.]+) s', p.stdout)
grid = re.search(r'(\d+) of (\d+) voxels of the bounding box stored', p.stdout)
e = json.loads(subprocess.run([bin, 'eval', 'rooms', '--truth', scene + '/truth.json', out, '--json'], check=True,
                              stdout=subprocess.PIPE, text=True).stdout)
print('%-6s %10.1f %12.1f %12.0f %8.1f %9s %8s %8s %8s %7.1f%% %7.1f%% %6d %6d' % (
    v, int(grid.group(2)) / 1e6, int(grid.group(1)) / 1e6, rss_mb, wall, *steps.groups(),
    100 * e['precision'], 100 * e['recall'], e['found_rooms'], e['truth_rooms']))
PY
done
