"""rooms() on a numpy array against the CLI doing the same work (docs/python.md, "Cost").

    python3 python/bench/rooms_numpy.py save SCANS_DIR points.npz   # the scans as numpy arrays
    python3 python/bench/rooms_numpy.py rooms points.npz            # from_numpy + rooms(), timed

Run `rooms` under /usr/bin/time -v for the peak memory; compare with `indoormap run SCANS --out DIR`'s
summary.json (its read, preprocess, walls and rooms stages: the work rooms() does).
"""
import pathlib
import sys
import time

import numpy as np

import indoormap


def save(scans_dir, npz):
    files = sorted(pathlib.Path(scans_dir).glob("scan_*.ply"))
    s = indoormap.read(files)
    np.savez(npz, points=s.points, scan_ids=s.fields["scan_id"], viewpoints=s.viewpoints)
    print(f"{len(s)} points, {len(s.scans)} scans -> {npz}")


def rooms(npz):
    d = np.load(npz)
    points, scan_ids, viewpoints = d["points"], d["scan_ids"], d["viewpoints"]
    assert points.flags.c_contiguous and points.dtype == np.float64
    t0 = time.perf_counter()
    s = indoormap.ScanSet.from_numpy(points, scan_ids=scan_ids, viewpoints=viewpoints)
    t1 = time.perf_counter()
    stages = []
    last = [t1]

    def lap(stage, done, total):
        now = time.perf_counter()
        stages.append((stage, now - last[0]))
        last[0] = now

    r = indoormap.rooms(s, progress=lap)
    t2 = time.perf_counter()
    print(f"{len(points)} points: from_numpy {t1 - t0:.2f} s, rooms() {t2 - t1:.2f} s "
          f"({', '.join(f'{k} {v:.2f} s' for k, v in stages)}); {len(r)} rooms")


if __name__ == "__main__":
    {"save": save, "rooms": rooms}[sys.argv[1]](*sys.argv[2:])
