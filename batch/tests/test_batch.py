"""`indoormap batch` end to end: six small synth buildings on a local Dask cluster of two workers.

Run by scripts/test.sh (python3 -m pytest batch/tests). The binary is build/bin/indoormap, or $INDOORMAP_BIN.
Every test skips, saying why, when this python3 cannot import distributed (Debian: python3-distributed).
"""

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("INDOORMAP_BIN", REPO / "build" / "bin" / "indoormap"))
SLURM = REPO / "batch" / "slurm_array.sh"

try:
    import distributed  # noqa: F401
    NO_DASK = ""
except ImportError as e:
    NO_DASK = f"{sys.executable} cannot import distributed ({e}): apt-get install python3-distributed"

pytestmark = [pytest.mark.skipif(bool(NO_DASK), reason=NO_DASK),
              pytest.mark.filterwarnings("ignore::DeprecationWarning")]  # tornado's, inside distributed

NAMES = [f"b{i}" for i in range(1, 7)]


def indoormap(*args, env=None, timeout=240):
    assert BIN.exists(), f"{BIN}: not built (bash scripts/build.sh)"
    e = dict(os.environ, INDOORMAP_PYTHON=sys.executable, **(env or {}))
    return subprocess.run([str(BIN), *map(str, args)], capture_output=True, text=True, env=e, timeout=timeout)


@pytest.fixture(scope="session")
def scenes(tmp_path_factory):
    """Six small synth buildings (about 20,000 points, 1-2 s of `run` each), made once for every test."""
    root = tmp_path_factory.mktemp("scenes")
    for i, name in enumerate(NAMES):
        r = indoormap("-q", "synth", "--preset", "apartment", "--points", 20000, "--seed", i + 1, "--no-render",
                      "--out", root / name)
        assert r.returncode == 0, r.stderr
    return root


def write_manifest(folder, scenes, names=NAMES, extra=None):
    """A YAML manifest in `folder` whose scans are globs relative to it."""
    lines = ["buildings:"]
    for n in names:
        rel = os.path.relpath(scenes / n, folder)
        lines += [f"  - name: {n}", f"    scans: {rel}/*.ply"]
        lines += [f"    {k}" for k in (extra or {}).get(n, [])]
    path = Path(folder) / "buildings.yaml"
    path.write_text("\n".join(lines) + "\n")
    return path


def assert_reports(out, names=NAMES):
    for n in names:
        d = out / n
        assert (d / "report.html").stat().st_size > 0, n
        assert json.loads((d / "summary.json").read_text())["rooms"] > 0, n
        marker = json.loads((d / "batch.json").read_text())
        assert marker["status"] == "done", n
    index = (out / "index.html").read_text()
    for n in names:
        assert f'href="{n}/report.html"' in index, n
    assert index.count('class="done"') == len(names)
    assert not any((out / ".batch" / "attempts").glob("*")), "attempt folders left behind"


def test_six_buildings_then_a_rerun_does_nothing(scenes, tmp_path):
    manifest, out = write_manifest(tmp_path, scenes), tmp_path / "out"
    r = indoormap("batch", manifest, "--out", out, "--workers", 2)
    assert r.returncode == 0, r.stdout + r.stderr
    assert_reports(out)
    progress = re.findall(r"^\[(\d)/6\] (b\d): done in", r.stdout, re.M)
    assert sorted(n for _, n in progress) == NAMES, r.stdout
    assert "2 workers" in r.stdout

    markers = {n: (out / n / "batch.json").stat().st_mtime_ns for n in NAMES}
    t0 = time.monotonic()
    again = indoormap("batch", manifest, "--out", out, "--workers", 2)
    assert again.returncode == 0, again.stdout + again.stderr
    assert "nothing to do" in again.stdout, again.stdout
    assert time.monotonic() - t0 < 10  # no cluster was started
    assert markers == {n: (out / n / "batch.json").stat().st_mtime_ns for n in NAMES}

    # A building whose options changed runs again; the others do not.
    write_manifest(tmp_path, scenes, extra={"b2": ["set: {rooms.door_width_m: 0.8}"]})
    changed = indoormap("batch", manifest, "--out", out, "--workers", 1)
    assert changed.returncode == 0, changed.stdout + changed.stderr
    assert re.findall(r"^\[\d/\d\] (b\d): done", changed.stdout, re.M) == ["b2"], changed.stdout
    assert json.loads((out / "b2" / "summary.json").read_text())["config"]["rooms"]["door_width_m"] == 0.8
    assert_reports(out)


def test_a_worker_killing_itself_mid_run_still_gives_six_reports(scenes, tmp_path):
    manifest, out = write_manifest(tmp_path, scenes), tmp_path / "out"
    r = indoormap("batch", manifest, "--out", out, "--workers", 2, env={"INDOORMAP_BATCH_TEST_KILL_WORKER": "b3"})
    assert r.returncode == 0, r.stdout + r.stderr
    token = out / ".batch" / "test-killed-b3"
    assert token.exists(), "the test hook did not kill a worker"
    worker_pid, run_pid = map(int, token.read_text().split())
    assert not Path(f"/proc/{run_pid}").exists() or "indoormap" not in Path(f"/proc/{run_pid}/cmdline").read_text()
    assert_reports(out)


def children(pid):
    """The processes whose parent is `pid`, with their command lines."""
    found = {}
    for status in Path("/proc").glob("[0-9]*/status"):
        try:
            if f"\nPPid:\t{pid}\n" in status.read_text():
                found[int(status.parent.name)] = (status.parent / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except OSError:
            pass
    return found


def worker_in_a_run(out, deadline):
    """A worker process (its pid) with an `indoormap run` under way, and that run's pid."""
    while time.monotonic() < deadline:
        pids = read_json_or_none(out / ".batch" / "workers.json") or {}
        for pid in sorted(pids.values()):
            runs = [c for c, cmd in children(pid).items() if " run " in cmd]
            if runs:
                return pid, runs[0]
        time.sleep(0.05)
    raise AssertionError("no worker was running a building")


def descendants(pid):
    out = []
    for c in children(pid):
        out += [c, *descendants(c)]
    return out


def listening_hosts(pids):
    """The local addresses of the TCP sockets these processes listen on (hex, as /proc/net/tcp has them)."""
    inodes = set()
    for pid in pids:
        for fd in Path(f"/proc/{pid}/fd").glob("*"):
            try:
                target = os.readlink(fd)
            except OSError:
                continue
            if target.startswith("socket:["):
                inodes.add(target[8:-1])
    hosts = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            f = line.split()
            if f[3] == "0A" and f[9] in inodes:  # LISTEN
                hosts.add(f[1].split(":")[0])
    return hosts


def read_json_or_none(path):
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def test_a_worker_killed_by_pid_still_gives_six_reports(scenes, tmp_path):
    manifest, out = write_manifest(tmp_path, scenes), tmp_path / "out"
    env = dict(os.environ, INDOORMAP_PYTHON=sys.executable)
    proc = subprocess.Popen([str(BIN), "batch", str(manifest), "--out", str(out), "--workers", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    lines = []
    try:
        for line in proc.stdout:  # wait for the first building to finish: the others are under way or queued
            lines.append(line)
            if line.startswith("[1/6]"):
                break
        worker, run = worker_in_a_run(out, time.monotonic() + 30)
        # The scheduler (in the driver), nannies, workers and their dashboards: loopback only.
        assert listening_hosts([proc.pid, *descendants(proc.pid)]) == {"0100007F"}
        os.kill(worker, signal.SIGKILL)
        lines += proc.stdout.readlines()
        assert proc.wait(timeout=240) == 0, "".join(lines)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert_reports(out)
    assert len(re.findall(r"^\[\d/6\] b\d: done", "".join(lines), re.M)) == 6, "".join(lines)
    assert run not in children(worker), "the killed worker's run went on"
    assert not Path(f"/proc/{run}").exists() or " run " not in Path(f"/proc/{run}/cmdline").read_text().replace("\0", " ")


def test_a_failing_building_is_retried_once_and_reported(scenes, tmp_path):
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "scan.ply").write_text("ply\nformat ascii 1.0\nelement vertex 10\nend_header\n1 2\n")
    (tmp_path / "buildings.yaml").write_text(
        f"buildings:\n  - name: good\n    scans: {scenes / 'b1'}/*.ply\n  - name: broken\n    scans: broken/scan.ply\n")
    out = tmp_path / "out"
    r = indoormap("batch", tmp_path / "buildings.yaml", "--out", out, "--workers", 2)
    assert r.returncode == 1, r.stdout + r.stderr
    assert re.search(r"^broken: failed \(error: .*scan\.ply.*\); retrying$", r.stdout, re.M), r.stdout
    assert re.search(r"^\[\d/2\] broken: FAILED twice: error: .*scan\.ply", r.stdout, re.M), r.stdout
    assert "1 done, 1 failed" in r.stdout
    assert not (out / "broken").exists()
    assert (out / ".batch" / "logs" / "broken.log").exists()
    index = (out / "index.html").read_text()
    assert 'class="failed"' in index and 'href="good/report.html"' in index


def test_slurm_array_tasks_run_one_building_each(scenes, tmp_path):
    manifest, out = write_manifest(tmp_path, scenes, names=NAMES[:2]), tmp_path / "out"
    r = indoormap("batch", manifest, "--out", out, "--prepare")
    assert r.returncode == 0 and "2 buildings checked" in r.stdout, r.stdout + r.stderr
    env = dict(os.environ, INDOORMAP_PYTHON=sys.executable)
    for task in ("0", "1"):
        t = subprocess.run(["bash", str(SLURM), str(out)], capture_output=True, text=True,
                           env=dict(env, SLURM_ARRAY_TASK_ID=task, SLURM_CPUS_PER_TASK="1"), timeout=120)
        assert t.returncode == 0, t.stdout + t.stderr
        assert f"{NAMES[int(task)]}: done in" in t.stdout
    again = subprocess.run(["bash", str(SLURM), str(out)], capture_output=True, text=True,
                           env=dict(env, SLURM_ARRAY_TASK_ID="0"), timeout=60)
    assert "b1: done before" in again.stdout, again.stdout + again.stderr
    assert_reports(out, NAMES[:2])
    r = indoormap("batch", manifest, "--out", out)
    assert "nothing to do" in r.stdout, r.stdout + r.stderr


def test_an_existing_scheduler_runs_the_batch(scenes, tmp_path):
    from distributed import LocalCluster
    manifest, out = write_manifest(tmp_path, scenes, names=NAMES[:2]), tmp_path / "out"
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1", memory_limit=0,
                      dashboard_address="127.0.0.1:0", worker_dashboard_address="127.0.0.1:0") as cluster:
        r = indoormap("batch", manifest, "--out", out, "--scheduler", cluster.scheduler_address)
    assert r.returncode == 0, r.stdout + r.stderr
    assert f"scheduler {cluster.scheduler_address}" in r.stdout
    assert_reports(out, NAMES[:2])
