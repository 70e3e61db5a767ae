"""The Python stages on the a1 apartment scans give what the CLI gives: rooms.json, walls.geojson,
navgraph.json, route's output and the run folder."""
import filecmp
import re
import threading
import time

import numpy as np
import pytest

import indoormap
from conftest import a1_files, cli, load


@pytest.fixture(scope="session")
def a1_rooms(a1_scans):
    """rooms() in a thread, counting how far the main thread gets meanwhile: the GIL is released."""
    out, calls = {}, []
    worker = threading.Thread(target=lambda: out.update(rooms=indoormap.rooms(a1_scans, progress=lambda *a: calls.append(a))))
    ticks = 0
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    return out["rooms"], calls, ticks


@pytest.fixture(scope="session")
def a1_graph(a1_scans):
    return indoormap.navgraph(a1_scans)


def test_read_gives_the_scans(a1_scans):
    assert len(a1_scans.scans) == 16
    assert a1_scans.viewpoints.shape == (16, 3)
    assert a1_scans.points.shape == (len(a1_scans), 3)


def test_rooms_equal_the_cli_rooms_json(a1_rooms, a1_cli_run):
    rooms, _, _ = a1_rooms
    ref = load(a1_cli_run / "rooms.json")
    assert rooms.to_json() == ref
    assert rooms.rooms == ref["rooms"] and rooms.doors == ref["doors"]
    assert len(rooms.rooms) == 5
    assert rooms.to_geojson() == load(a1_cli_run / "rooms.geojson")


def test_room_labels_equal_rooms_ply(a1_rooms, a1_cli_run, a1_scans):
    rooms, _, _ = a1_rooms
    ply = indoormap.read(a1_cli_run / "rooms.ply")
    assert rooms.labels.shape == (len(a1_scans),) and rooms.labels.dtype == np.int32
    assert np.array_equal(rooms.labels, ply.fields["room"].astype(np.int32))


def test_progress_and_the_gil(a1_rooms):
    _, calls, ticks = a1_rooms
    assert calls == [("preprocess", 1, 3), ("walls", 2, 3), ("rooms", 3, 3)]
    assert ticks > 100, "the main thread did not run while rooms() worked: the GIL was held"


def test_walls_equal_the_cli_walls_geojson(a1_scans, a1_cli_run):
    w = indoormap.walls(a1_scans)
    ref = load(a1_cli_run / "walls.geojson")
    assert w.to_geojson() == ref
    assert w.faces_geojson() == load(a1_cli_run / "rooms_from_walls.geojson")
    assert w.segments.shape == (len(ref["features"]), 2, 2)
    ends = np.array([f["geometry"]["coordinates"] for f in ref["features"]])
    assert np.abs(w.segments - ends).max() < 1e-3  # the GeoJSON is rounded to the millimetre


def test_navgraph_equals_the_cli_navgraph_json(a1_graph, a1_cli_run):
    assert a1_graph.to_json() == load(a1_cli_run / "navgraph.json")


def test_route_equals_indoormap_route(a1_graph, a1_cli_run):
    a, b = (-14.9, -8.4, -1.2), (-3.1, 0.2, -1.2)
    routes = indoormap.route(a1_graph, a, b, alternatives=2)
    import json
    ref = json.loads(cli("route", "--graph", a1_cli_run, "--from=%g,%g,%g" % a, "--to=%g,%g,%g" % b, "--alternatives", 2).stdout)
    got = routes.to_geojson()
    assert len(routes) == len(ref["features"]) >= 1
    for g, r in zip(got["features"], ref["features"]):
        # route reads navgraph.json, whose positions are rounded to the millimetre: the same nodes and links,
        # lengths and points within a few millimetres.
        assert g["properties"]["nodes"] == r["properties"]["nodes"]
        assert g["properties"]["links"] == r["properties"]["links"]
        assert g["properties"]["length_m"] == pytest.approx(r["properties"]["length_m"], abs=0.01)
        assert np.abs(np.array(g["geometry"]["coordinates"]) - np.array(r["geometry"]["coordinates"])).max() < 0.005
    assert routes[0].length_m == pytest.approx(ref["features"][0]["properties"]["length_m"], abs=0.01)
    assert routes[0].polyline.shape[1] == 3


def test_run_writes_the_cli_run_folder(a1_scans, a1_cli_run, tmp_path):
    out = tmp_path / "run"
    summary = indoormap.run(a1_scans, out, title="a1-apartment")
    assert summary["rooms"] == 5
    timed = {"summary.json", "report.html"}  # they carry times
    names = sorted(p.name for p in a1_cli_run.iterdir())
    assert names == sorted(p.name for p in out.iterdir())
    _, mismatch, errors = filecmp.cmpfiles(a1_cli_run, out, [n for n in names if n not in timed], shallow=False)
    assert mismatch == [] and errors == []
    strip = lambda s: re.sub(r'"seconds_before_report":[0-9.e+-]+', "", s)
    assert strip((out / "report.html").read_text()) == strip((a1_cli_run / "report.html").read_text())
    with pytest.raises(indoormap.UsageError, match="folder is not empty"):
        indoormap.run(a1_scans, out)


def test_a_failing_progress_callback_stops_the_stage(a1_scans):
    def stop(stage, done, total):
        raise RuntimeError("stop at " + stage)
    with pytest.raises(RuntimeError, match="stop at preprocess"):
        indoormap.walls(a1_scans, progress=stop)


def test_from_numpy_gives_the_rooms_of_the_files(a1_scans, a1_rooms):
    s = indoormap.ScanSet.from_numpy(a1_scans.points, scan_ids=a1_scans.fields["scan_id"], viewpoints=a1_scans.viewpoints,
                                     rgb=a1_scans.fields["rgb"])
    assert len(indoormap.rooms(s)) == len(a1_rooms[0])
