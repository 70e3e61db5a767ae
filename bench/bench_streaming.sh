#!/bin/bash
# Time and peak memory of `indoormap run` from 20 M to 500 M points of the 3-storey 'large' synth scene (mobile
# mapper, seed 1), one run each in its own process, with the quality of walls, rooms and navigation against the
# truth: the rows of docs/streaming.md and the scaling plot docs/streaming-scaling.png.
#   bench/bench_streaming.sh [--points "20 50 200 500"] [--keep DIR] [--laz] [--plot PNG]
# synth makes at most 200 M points: 500 M is the 200 M walk's file twice and the 100 M walk's file (the same
# building and trajectory) as three inputs of one run. Each run writes ~100 bytes a point (classes.las, .ply,
# rooms.ply; ~70 with --laz) and is deleted after it is measured: 500 M points need ~50 GB free (35 GB --laz).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${INDOORMAP:-$root/build/bin/indoormap}
series="20 50 200 500"; keep=""; laz=""; plot=""
while [ $# -gt 0 ]; do
    case $1 in
        --points) series=$2; shift 2;;
        --keep) keep=$2; shift 2;;
        --laz) laz=--laz; shift;;
        --plot) plot=$2; shift 2;;
        *) echo "bench_streaming.sh: unknown argument $1" >&2; exit 2;;
    esac
done
work=${keep:-$(mktemp -d)}
mkdir -p "$work"
[ -n "$keep" ] || trap 'rm -rf "$work"' EXIT
scene() {  # the dataset folder of M million points (synth, kept between runs with --keep)
    local dir=$work/large-$1M
    [ -f "$dir/truth.json" ] || "$bin" -q synth --preset large --sensor mobile --seed 1 --points "$(($1 * 1000000))" --out "$dir" --no-render --overwrite >/dev/null
    echo "$dir"
}
rows=$work/rows.jsonl
: > "$rows"
printf '%11s %12s %8s %8s %8s %8s %8s %11s  %-14s %-10s %-12s\n' points stage_points "read s" "stages s" "exports s" "total s" "wall s" "peak RSS MB" "walls C/C/RMS" "rooms P/R" "nav P/R/cov"
for m in $series; do
    if [ "$m" -le 200 ]; then
        d=$(scene "$m"); inputs="$d/scan.ply"
    else
        [ "$m" -eq 500 ] || { echo "bench_streaming.sh: above 200 M only 500 is made (200 + 200 + 100)" >&2; exit 2; }
        d=$(scene 200); d100=$(scene 100); inputs="$d/scan.ply $d/scan.ply $d100/scan.ply"
    fi
    out=$work/run-$m
    rm -rf "$out"
    /usr/bin/python3 - "$bin" "$d" "$out" "$laz" "$rows" $inputs <<'PY'
import json, resource, subprocess, sys, time
bin, scene, out, laz, rows = sys.argv[1:6]
inputs = sys.argv[6:]
cmd = [bin, '-q', 'run', *inputs, '--trajectory', scene + '/trajectory.txt', '--out', out] + ([laz] if laz else [])
t = time.monotonic()
p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
wall = time.monotonic() - t
if p.returncode != 0:
    sys.exit('indoormap run failed:\n' + p.stdout[-2000:])
rss_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
s = json.load(open(out + '/summary.json'))
lap = {x['stage']: x['seconds'] for x in s['stages']}
ev = lambda what: json.loads(subprocess.run([bin, 'eval', what, out, '--truth', scene + '/truth.json', '--json'], check=True,
                                            stdout=subprocess.PIPE, text=True).stdout)
w, r, n = ev('walls'), ev('rooms'), ev('navgraph')
row = {'points': s['points'], 'stage_points': s['stage_points'], 'read_s': lap['read'],
       'stages_s': sum(lap[k] for k in ('preprocess', 'walls', 'rooms', 'navigation') if k in lap), 'exports_s': lap['exports'],
       'seconds': s['seconds'], 'wall_s': wall, 'peak_rss_mb': rss_mb,
       'walls': '{:.0f}/{:.0f}/{:.1f}cm'.format(100 * w['completeness'], 100 * w['correctness'], 100 * w['rms_m']),
       'rooms': '{:.0f}/{:.0f}%'.format(100 * r['precision'], 100 * r['recall']),
       'navigation': '{:.0f}/{:.0f}/{:.0f}%'.format(100 * n['precision'], 100 * n['recall'], 100 * n['coverage'])}
open(rows, 'a').write(json.dumps(row) + '\n')
print('{points:>11} {stage_points:>12} {read_s:8.1f} {stages_s:8.1f} {exports_s:8.1f} {seconds:8.1f} {wall_s:8.1f} {peak_rss_mb:11.0f}  '
      '{walls:<14} {rooms:<10} {navigation:<12}'.format(**row))
PY
    rm -rf "$out"
done
if [ -n "$plot" ]; then
    /usr/bin/python3 - "$rows" "$plot" <<'PY'
import json, sys
import matplotlib
matplotlib.use('Agg')
import matplotlib.pyplot as plt
rows = [json.loads(l) for l in open(sys.argv[1])]
m = [r['points'] / 1e6 for r in rows]
fig, ax = plt.subplots(figsize=(7.2, 4.4), dpi=100)
ax.plot(m, [r['wall_s'] for r in rows], 'o-', color='tab:blue', label='time [s]')
ax.set_xlabel('input points [M]'); ax.set_ylabel('seconds', color='tab:blue')
b = ax.twinx()
b.plot(m, [r['peak_rss_mb'] / 1024 for r in rows], 's--', color='tab:red', label='peak RSS [GiB]')
b.set_ylabel('peak RSS [GiB]', color='tab:red'); b.set_ylim(bottom=0)
ax.set_ylim(bottom=0); ax.set_xlim(left=0)
ax.set_title("indoormap run, 'large' scene (3 storeys, mobile): time and peak memory vs points")
fig.tight_layout(); fig.savefig(sys.argv[2])
PY
fi
