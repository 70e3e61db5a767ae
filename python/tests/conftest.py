"""Fixtures of the Python module's tests: the build (INDOORMAP_BUILD, default <repo>/build), the CLI beside
it, and the a1 apartment scans of the shared data set (../shared/data beside the repository), whose tests
skip with a message when it is absent."""
import json
import os
import pathlib
import subprocess
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("INDOORMAP_BUILD", REPO / "build"))
CLI = BUILD / "bin" / "indoormap"
A1 = REPO.parent / "shared" / "data" / "a1-apartment"

try:
    import indoormap  # noqa: F401  (installed with pip, or on PYTHONPATH)
except ImportError:
    sys.path.insert(0, str(BUILD / "python"))


def a1_files():
    files = sorted(A1.glob("scan*.pcd"))
    if not files:
        pytest.skip(f"the a1 apartment scans are absent ({A1}): shared data set not found")
    return files


def cli(*args, **kw):
    if not CLI.exists():
        pytest.skip(f"{CLI} not built")
    return subprocess.run([str(CLI), *map(str, args)], check=True, capture_output=True, text=True, **kw)


@pytest.fixture(scope="session")
def a1_scans():
    import indoormap
    return indoormap.read(a1_files())


@pytest.fixture(scope="session")
def a1_cli_run(tmp_path_factory):
    """indoormap run on the a1 scans: the files the Python results are compared with."""
    out = tmp_path_factory.mktemp("a1_cli") / "run"
    cli("-q", "run", *a1_files(), "--out", out)
    return out


def load(path):
    return json.loads(pathlib.Path(path).read_text())
