#!/usr/bin/env python3
"""The batch driver of `indoormap batch`: each building's `indoormap run` as one Dask task.

`indoormap batch MANIFEST --out DIR` checks the manifest, writes the resolved jobs to DIR/.batch/jobs.json and
starts this script (docs/batch.md). Commands:

  run DIR [--workers N | --scheduler tcp://host:port] [--quiet]
      every building not yet done, on a local cluster (loopback only, one process per worker) or an
      existing scheduler; a failed building is retried once; DIR/index.html lists them all.
  run-one DIR --index I     the I-th building alone, without Dask (one task of a Slurm array job)
  index DIR                 write DIR/index.html from what is in DIR

A building is done when DIR/NAME/batch.json exists and was written for the same `run` arguments. Each
attempt runs in a fresh folder under DIR/.batch/attempts/; only after `run` succeeded is batch.json written
there (to a temporary, then renamed) and the folder renamed to DIR/NAME, so a killed attempt never leaves a
half-written building that counts as done.
"""

import argparse
import ctypes
import datetime
import fcntl
import hashlib
import html
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.parse
import uuid
from pathlib import Path

MARKER = "batch.json"
# Test hook: the first attempt of this building kills its own worker process mid-run (tests only).
KILL_HOOK_ENV = "INDOORMAP_BATCH_TEST_KILL_WORKER"


# ---- jobs and their state on disk ---------------------------------------------------------------------

def batch_dir(out):
    return Path(out) / ".batch"


def load_jobs(out):
    path = batch_dir(out) / "jobs.json"
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        raise SystemExit(f"error: {path}: cannot read the jobs ({e}); run indoormap batch MANIFEST --out {out} first")


def job_key(job):
    """The identity of a building's run: its arguments. A building whose arguments changed runs again."""
    return hashlib.sha256(json.dumps(job["args"]).encode()).hexdigest()


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def write_json_atomic(path, value):
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
    with open(tmp, "w") as f:
        json.dump(value, f, indent=2)
        f.write("\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def done_marker(out, job):
    marker = read_json(Path(out) / job["name"] / MARKER)
    if marker and marker.get("status") == "done" and marker.get("key") == job_key(job):
        return marker
    return None


def failure_path(out, name):
    return batch_dir(out) / "failed" / f"{name}.json"


def record_failure(out, result):
    path = failure_path(out, result["name"])
    path.parent.mkdir(parents=True, exist_ok=True)
    write_json_atomic(path, result)


def clear_failure(out, name):
    try:
        failure_path(out, name).unlink()
    except FileNotFoundError:
        pass


# ---- one building: runs on a worker ------------------------------------------------------------------

def die_with_parent():
    """A child process that the kernel kills when the thread that started it dies (a killed worker)."""
    if not sys.platform.startswith("linux"):
        return None
    prctl = ctypes.CDLL(None, use_errno=True).prctl
    return lambda: prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


def error_line(log_path, code):
    try:
        lines = [l.strip() for l in Path(log_path).read_text(errors="replace").splitlines() if l.strip()]
    except OSError:
        lines = []
    for l in reversed(lines):
        if l.startswith(("error:", "internal error:", "interrupted")):
            return l
    if code < 0:
        return f"killed by signal {-code}"
    return lines[-1] if lines else f"exit {code}"


def maybe_kill_own_worker(proc, run_dir, out, name, hook):
    """The test hook: once per batch, kill this worker process while its building's run is under way."""
    if hook != name:
        return
    deadline = time.monotonic() + 5
    while proc.poll() is None and not run_dir.exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    try:
        fd = os.open(batch_dir(out) / f"test-killed-{name}", os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return
    os.write(fd, f"{os.getpid()} {proc.pid}\n".encode())
    os.close(fd)
    os.kill(os.getpid(), signal.SIGKILL)


def publish(out, name, run_dir):
    """Moves a finished attempt to DIR/NAME. A folder there already (a run with other arguments) goes first."""
    final = Path(out) / name
    if final.exists():
        aside = batch_dir(out) / "attempts" / f"old-{name}-{uuid.uuid4().hex[:8]}"
        os.rename(final, aside)
        shutil.rmtree(aside, ignore_errors=True)
    os.rename(run_dir, final)


def summary_of(run_dir):
    s = read_json(Path(run_dir) / "summary.json") or {}
    keys = ("points", "scans", "storeys", "walls", "rooms", "doors", "nodes", "links", "seconds", "peak_rss_mb")
    return {k: s[k] for k in keys if k in s}


def run_building(job, meta, attempt):
    """Runs `indoormap run` for one building in a fresh attempt folder; publishes it when it succeeded."""
    out, name = meta["out"], job["name"]
    marker = done_marker(out, job)
    if marker:  # done before this task started (run again after its worker was lost, or a Slurm task resubmitted)
        return {**marker, "skipped": True}
    attempts = batch_dir(out) / "attempts"
    attempts.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f"{name}.", dir=attempts))
    run_dir, log = tmp / "run", tmp / "run.log"
    cmd = [meta["indoormap"], *meta["run_global_args"], "run", *job["args"], "--out", str(run_dir)]
    t0 = time.monotonic()
    with open(log, "w") as logf:
        logf.write(" ".join(cmd) + "\n")
        logf.flush()
        proc = subprocess.Popen(cmd, stdout=logf, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                preexec_fn=die_with_parent())
        if attempt == 1:
            maybe_kill_own_worker(proc, run_dir, out, name, meta.get("test_kill_worker"))
        code = proc.wait()
    seconds = time.monotonic() - t0
    worker = f"{os.uname().nodename}:{os.getpid()}"
    result = {"name": name, "attempt": attempt, "seconds": round(seconds, 3), "worker": worker, "code": code}
    if code != 0 or not (run_dir / "report.html").exists():
        failed_log = batch_dir(out) / "logs" / f"{name}.log"
        failed_log.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(log, failed_log)
        shutil.rmtree(tmp, ignore_errors=True)
        return {**result, "status": "failed", "error": error_line(failed_log, code), "log": str(failed_log)}
    os.rename(log, run_dir / "run.log")
    result.update(status="done", key=job_key(job), summary=summary_of(run_dir),
                  finished=datetime.datetime.now().astimezone().isoformat(sep=" ", timespec="seconds"))
    write_json_atomic(run_dir / MARKER, result)
    if done_marker(out, job):  # another attempt of this building finished first (a task run twice)
        shutil.rmtree(tmp, ignore_errors=True)
        return {**result, "skipped": True}
    publish(out, name, run_dir)
    shutil.rmtree(tmp, ignore_errors=True)
    return result


# ---- index.html ----------------------------------------------------------------------------------------

def index_row(out, job):
    name = job["name"]
    marker = done_marker(out, job)
    failure = read_json(failure_path(out, name))
    esc = html.escape
    link = urllib.parse.quote(name)
    if marker:
        s = marker.get("summary", {})
        cells = [f'<a href="{link}/report.html">{esc(name)}</a>', '<span class="done">done</span>',
                 s.get("storeys", ""), s.get("rooms", ""), s.get("walls", ""), s.get("doors", ""), s.get("points", ""),
                 f'{marker.get("seconds", 0):.1f}', esc(marker.get("finished", "")), ""]
    elif failure:
        note = esc(failure.get("error", ""))
        if failure.get("log"):
            note += f' (<a href="{urllib.parse.quote(os.path.relpath(failure["log"], out))}">log</a>)'
        cells = [esc(name), '<span class="failed">failed</span>', "", "", "", "", "", f'{failure.get("seconds", 0):.1f}', "", note]
    else:
        cells = [esc(name), "not run", "", "", "", "", "", "", "", ""]
    return "<tr>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>"


def write_index(out, jobs):
    done = sum(1 for j in jobs["buildings"] if done_marker(out, j))
    n = len(jobs["buildings"])
    rows = "\n".join(index_row(out, j) for j in jobs["buildings"])
    heads = ["building", "status", "storeys", "rooms", "walls", "doors", "points", "time [s]", "finished", "note"]
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>indoormap batch: {html.escape(Path(jobs["manifest"]).name)}</title>
<style>
body {{ font-family: system-ui, sans-serif; margin: 2em; }}
table {{ border-collapse: collapse; }}
th, td {{ border-bottom: 1px solid #ddd; padding: 0.3em 0.8em; text-align: left; }}
td:nth-child(n+3):nth-child(-n+8) {{ text-align: right; }}
.done {{ color: #080; }} .failed {{ color: #b00; font-weight: bold; }}
</style></head><body>
<h1>indoormap batch</h1>
<p>{html.escape(jobs["manifest"])}: {done} of {n} buildings done.</p>
<table>
<tr>{"".join(f"<th>{h}</th>" for h in heads)}</tr>
{rows}
</table>
<p>Each building's name opens its report. Written {datetime.datetime.now().astimezone().isoformat(sep=" ", timespec="seconds")}.</p>
</body></html>
"""
    tmp = Path(out) / f".index.html.{os.getpid()}.tmp"
    tmp.write_text(page)
    os.replace(tmp, Path(out) / "index.html")


# ---- the batch: scheduling, retries, progress -----------------------------------------------------------

class Batch:
    """Submits the pending buildings, retries a failure once, prints a line as each building ends."""

    def __init__(self, client, jobs, pending, meta, quiet):
        from distributed import as_completed
        self.client, self.jobs, self.pending, self.meta, self.quiet = client, jobs, pending, meta, quiet
        self.by_name = {j["name"]: j for j in jobs["buildings"]}
        self.finished, self.failed = 0, []
        self.futures = as_completed()

    def submit(self, job, attempt):
        key = f"indoormap-run-{job['name']}-{attempt}-{uuid.uuid4().hex[:8]}"
        future = self.client.submit(run_building, job, self.meta, attempt, key=key, pure=False)
        future.building, future.attempt = job["name"], attempt
        self.futures.add(future)

    def say(self, line, always=False):
        if always or not self.quiet:
            print(line, flush=True)

    def result_of(self, future):
        try:
            return future.result()
        except Exception as e:  # a task that raised, or whose workers kept dying (KilledWorker)
            return {"name": future.building, "attempt": future.attempt, "status": "failed",
                    "error": f"{type(e).__name__}: {e}", "seconds": 0}

    def ended(self, future):
        r = self.result_of(future)
        name, n = future.building, len(self.pending)
        if r["status"] == "done":
            self.finished += 1
            clear_failure(self.meta["out"], name)
            self.say(f"[{self.finished + len(self.failed)}/{n}] {name}: done in {r.get('seconds', 0):.1f} s{describe(r)}")
        elif future.attempt == 1:
            self.say(f"{name}: failed ({r['error']}); retrying", always=True)
            self.submit(self.by_name[name], 2)
            return
        else:
            self.failed.append(r)
            record_failure(self.meta["out"], r)
            self.say(f"[{self.finished + len(self.failed)}/{n}] {name}: FAILED twice: {r['error']} (log: {r.get('log', '-')})", always=True)
        write_index(self.meta["out"], self.jobs)

    def run(self):
        for job in self.pending:
            self.submit(job, 1)
        for future in self.futures:
            self.ended(future)


def describe(r):
    s = r.get("summary", {})
    if not s:
        return ""
    return f": {s.get('storeys', '?')} storeys, {s.get('rooms', '?')} rooms, {s.get('walls', '?')} walls"


def start_client(args, out):
    """A local cluster on the loopback interface (every port, the dashboards' too), or the given scheduler."""
    import logging
    from distributed import Client, LocalCluster
    if args.scheduler:
        return Client(args.scheduler, timeout="30s"), None
    cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address="127.0.0.1:0", worker_dashboard_address="127.0.0.1:0",
                           memory_limit=0, silence_logs=logging.CRITICAL,
                           local_directory=str(batch_dir(out) / "dask"))
    return Client(cluster), cluster


def write_worker_pids(client, out):
    """DIR/.batch/workers.json: the worker processes' ids (to watch, or for a test to kill one)."""
    pids = client.run(os.getpid)
    write_json_atomic(batch_dir(out) / "workers.json", pids)


def lock_folder(out):
    f = open(batch_dir(out) / "lock", "w")
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        print(f"error: {out}: another batch is running in this folder", file=sys.stderr)
        sys.exit(2)
    return f


def clean_attempts(out):
    """Attempt folders a killed batch left behind (never counted as done: they were never renamed)."""
    shutil.rmtree(batch_dir(out) / "attempts", ignore_errors=True)
    shutil.rmtree(batch_dir(out) / "dask", ignore_errors=True)


def where_it_runs(args):
    return f"scheduler {args.scheduler}" if args.scheduler else f"a local cluster of {args.workers} workers"


def cmd_run(args):
    out = str(Path(args.out).resolve())
    jobs = load_jobs(out)
    _lock = lock_folder(out)
    clean_attempts(out)
    meta = {"out": out, "indoormap": jobs["indoormap"], "run_global_args": jobs.get("run_global_args", []),
            "test_kill_worker": os.environ.get(KILL_HOOK_ENV)}
    n = len(jobs["buildings"])
    pending = [j for j in jobs["buildings"] if not done_marker(out, j)]
    if not pending:
        write_index(out, jobs)
        print(f"batch: nothing to do: all {n} buildings are done ({Path(out) / 'index.html'})", flush=True)
        return 0
    try:
        import distributed  # noqa: F401
    except ImportError:
        print(f"error: {sys.executable} cannot import distributed (Debian: apt-get install python3-distributed; "
              "or set INDOORMAP_PYTHON to a python3 that has it)", file=sys.stderr)
        return 3
    if not args.quiet:
        print(f"batch: {n} buildings in {jobs['manifest']}, {n - len(pending)} done before; "
              f"running {len(pending)} on {where_it_runs(args)}", flush=True)
    t0 = time.monotonic()
    try:
        client, cluster = start_client(args, out)
    except (OSError, TimeoutError) as e:
        print(f"error: cannot start or reach the cluster ({where_it_runs(args)}): {e}", file=sys.stderr)
        return 1
    try:
        write_worker_pids(client, out)
        batch = Batch(client, jobs, pending, meta, args.quiet)
        batch.run()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    clean_attempts(out)
    write_index(out, jobs)
    print(f"batch: {batch.finished} done, {len(batch.failed)} failed in {time.monotonic() - t0:.1f} s; "
          f"{Path(out) / 'index.html'}", flush=True)
    return 1 if batch.failed else 0


def with_threads(global_args, threads):
    """The runs' global options with --threads replaced (a Slurm task's own cores); None keeps them."""
    if threads is None:
        return list(global_args)
    out, skip = [], False
    for a in global_args:
        if skip:
            skip = False
        elif a == "--threads":
            skip = True
        else:
            out.append(a)
    return out + ["--threads", str(threads)]


def cmd_run_one(args):
    out = str(Path(args.out).resolve())
    jobs = load_jobs(out)
    if not 0 <= args.index < len(jobs["buildings"]):
        print(f"error: --index {args.index}: the batch has buildings 0 to {len(jobs['buildings']) - 1}", file=sys.stderr)
        return 2
    job = jobs["buildings"][args.index]
    meta = {"out": out, "indoormap": jobs["indoormap"],
            "run_global_args": with_threads(jobs.get("run_global_args", []), args.threads)}
    for attempt in (1, 2):
        r = run_building(job, meta, attempt)
        if r["status"] == "done":
            clear_failure(out, job["name"])
            print(f"{job['name']}: " + ("done before" if r.get("skipped") else f"done in {r['seconds']:.1f} s{describe(r)}"), flush=True)
            write_index(out, jobs)
            return 0
        print(f"{job['name']}: failed ({r['error']})" + ("; retrying" if attempt == 1 else ""), flush=True)
    record_failure(out, r)
    write_index(out, jobs)
    return 1


def cmd_index(args):
    out = str(Path(args.out).resolve())
    jobs = load_jobs(out)
    write_index(out, jobs)
    done = sum(1 for j in jobs["buildings"] if done_marker(out, j))
    print(f"{Path(out) / 'index.html'}: {done} of {len(jobs['buildings'])} buildings done", flush=True)
    return 0


def parse_args(argv):
    p = argparse.ArgumentParser(prog="indoormap_batch.py", description="The batch driver of indoormap batch (docs/batch.md)")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="every building not yet done, on Dask")
    r.add_argument("out")
    where = r.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="local cluster: worker processes")
    where.add_argument("--scheduler", help="an existing scheduler, tcp://host:port")
    r.add_argument("--quiet", action="store_true", help="only failures and the last line")
    o = sub.add_parser("run-one", help="one building without Dask (a Slurm array task)")
    o.add_argument("out")
    o.add_argument("--index", type=int, required=True, help="the building's place in the manifest, from 0")
    o.add_argument("--threads", type=int, help="threads of the run (0: all cores), instead of the batch's")
    i = sub.add_parser("index", help="write DIR/index.html")
    i.add_argument("out")
    return p.parse_args(argv)


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        return {"run": cmd_run, "run-one": cmd_run_one, "index": cmd_index}[args.command](args)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
