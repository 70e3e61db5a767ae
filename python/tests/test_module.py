"""The module without the shared data: import, parameters, arguments, errors."""
import re

import numpy as np
import pytest

import indoormap
from conftest import cli


def test_version():
    assert re.fullmatch(r"\d+\.\d+\.\d+", indoormap.__version__)


def test_parameter_names_are_those_of_config_defaults():
    text = cli("config", "--defaults").stdout
    lines = [l for l in text.splitlines() if not l.strip().startswith("//")]
    import json
    assert indoormap.defaults() == json.loads("\n".join(lines))


def grid_points(n=1000, seed=0):
    return np.random.default_rng(seed).uniform(-5, 5, size=(n, 3))


def test_from_numpy_keeps_world_coordinates_and_fields():
    p = grid_points() + [512000.0, 5400000.0, 100.0]  # georeferenced: a non-zero origin
    s = indoormap.ScanSet.from_numpy(p, intensity=np.arange(len(p), dtype=np.float32), rgb=np.full((len(p), 3), 7, np.uint8),
                                     return_number=np.ones(len(p)))
    assert len(s) == len(p)
    assert s.origin != (0.0, 0.0, 0.0)
    assert np.abs(s.points - p).max() < 1e-5
    assert np.array_equal(s.fields["intensity"], np.arange(len(p)))
    assert s.fields["rgb"].shape == (len(p), 3) and (s.fields["rgb"] == 7).all()
    assert (s.fields["return_number"] == 1).all()
    assert s.x.dtype == np.float32 and not s.x.flags.writeable


def test_scans_and_viewpoints():
    p = grid_points(10)
    s = indoormap.ScanSet.from_numpy(p, scan_ids=[0] * 4 + [1] * 6, viewpoints=[[0, 0, 1], [1, 1, 1]])
    assert [(d["begin"], d["end"]) for d in s.scans] == [(0, 4), (4, 10)]
    assert s.viewpoints.tolist() == [[0, 0, 1], [1, 1, 1]]
    with pytest.raises(ValueError, match="must not decrease"):
        indoormap.ScanSet.from_numpy(p, scan_ids=[1] * 4 + [0] * 6)
    with pytest.raises(ValueError, match="viewpoints for 2 scans"):
        indoormap.ScanSet.from_numpy(p, scan_ids=[0] * 4 + [1] * 6, viewpoints=[[0, 0, 1]])


@pytest.mark.parametrize("bad, error, message", [
    (np.zeros((5, 2)), ValueError, r"shape \(N, 3\), got \(5, 2\)"),
    (np.zeros((5, 3, 1)), ValueError, r"shape \(N, 3\)"),
    (np.zeros(3), ValueError, r"shape \(N, 3\)"),
    (np.zeros((5, 3), dtype=np.int64), TypeError, "float64"),
    (np.zeros((5, 3), dtype=object), TypeError, "float64"),
    ([[0.0, 0.0, 0.0]], TypeError, "numpy array"),
    ("points.ply", TypeError, "numpy array"),
])
def test_bad_points_raise(bad, error, message):
    with pytest.raises(error, match=message):
        indoormap.ScanSet.from_numpy(bad)


def test_nan_points_are_an_input_error_unless_dropped():
    p = grid_points(100)
    p[17, 1] = np.nan
    p[50, 2] = np.inf
    with pytest.raises(indoormap.InputError, match=r"points: point 17 has a non-finite coordinate.*2 such points.*\(drop_invalid=True skips them\)"):
        indoormap.ScanSet.from_numpy(p)
    s = indoormap.ScanSet.from_numpy(p, scan_ids=[0] * 40 + [1] * 60, drop_invalid=True)
    assert len(s) == 98 and [d["points"] for d in s.scans] == [39, 59]


def test_a_file_with_nan_points_names_the_keyword_that_skips_them(tmp_path):
    f = tmp_path / "nan.xyz"
    f.write_text("0 0 0\n1 nan 0\n2 0 0\n")
    with pytest.raises(indoormap.InputError, match=r"nan\.xyz: point 1 has a non-finite coordinate.*\(drop_invalid=True skips them\)"):
        indoormap.read(f)
    assert len(indoormap.read(f, drop_invalid=True)) == 2


def test_strided_and_float32_points_are_converted():
    p = grid_points(50)
    wide = np.hstack([p, p])
    assert np.abs(indoormap.ScanSet.from_numpy(wide[:, :3]).points - p).max() < 1e-5
    assert np.abs(indoormap.ScanSet.from_numpy(p.astype(np.float32)).points - p).max() < 1e-5


def test_bad_fields_raise():
    p = grid_points(10)
    with pytest.raises(ValueError, match=r"field 'intensity' must have shape \(10,\)"):
        indoormap.ScanSet.from_numpy(p, intensity=np.zeros(9))
    with pytest.raises(ValueError, match=r"field 'rgb' must have shape \(10, 3\)"):
        indoormap.ScanSet.from_numpy(p, rgb=np.zeros(10))


def test_unknown_and_bad_parameters_raise_usage_errors():
    s = indoormap.ScanSet.from_numpy(grid_points())
    with pytest.raises(indoormap.UsageError, match=r"^indoormap.rooms\(\): unknown parameter rooms.door_width \(see indoormap config --defaults\)$"):
        indoormap.rooms(s, door_width=0.8)
    with pytest.raises(indoormap.UsageError, match="unknown parameter walls.nonsense_m"):
        indoormap.rooms(s, **{"walls.nonsense_m": 1})
    with pytest.raises(indoormap.UsageError, match="rooms.door_width_m must be a number"):
        indoormap.rooms(s, door_width_m="wide")
    with pytest.raises(indoormap.UsageError, match="rooms.door_width_m must be a finite number"):
        indoormap.rooms(s, door_width_m=float("nan"))
    with pytest.raises(indoormap.UsageError, match="rooms.use_walls must be true or false"):
        indoormap.rooms(s, use_walls=1)
    with pytest.raises(indoormap.UsageError, match="needs its section"):
        indoormap.run(s, "/nonexistent/out", door_width_m=0.8)
    with pytest.raises(TypeError):
        indoormap.rooms(np.zeros((5, 3)))
    with pytest.raises(TypeError, match="progress must be callable"):
        indoormap.rooms(s, progress=3)


def test_errors_are_the_cli_messages(tmp_path):
    missing = tmp_path / "missing.ply"
    with pytest.raises(indoormap.InputError) as e:
        indoormap.read([missing])
    cli_error = None
    try:
        cli("info", missing)
    except Exception as x:  # noqa: BLE001
        cli_error = x.stderr.strip()
    assert cli_error == "error: " + str(e.value)
    bad = tmp_path / "bad.ply"
    bad.write_text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n")
    with pytest.raises(indoormap.InputError, match="bad.ply"):
        indoormap.read(bad)
    with pytest.raises(indoormap.InputError):
        indoormap.read(tmp_path / "cloud.unknown")
    with pytest.raises(indoormap.UsageError, match="no input files"):
        indoormap.read([])


def test_a_scene_without_floor_is_an_input_error():
    wall = grid_points(20000) * [1, 0.001, 0.3] + [0, 0, 1.5]  # one vertical sheet: nothing horizontal
    s = indoormap.ScanSet.from_numpy(wall, viewpoints=[0, 2, 1.5])
    with pytest.raises(indoormap.InputError, match="^points: no storey found"):
        indoormap.rooms(s)


def test_write_and_read_back(tmp_path):
    p = grid_points(200) + [0, 0, 1]
    s = indoormap.ScanSet.from_numpy(p, viewpoints=[0, 0, 1.5], intensity=np.linspace(0, 1, 200, dtype=np.float32))
    for name in ("cloud.ply", "cloud.pcd", "cloud.las", "cloud.e57"):
        indoormap.write(s, tmp_path / name)
        r = indoormap.read(tmp_path / name)
        assert len(r) == 200
        assert np.abs(r.points - p).max() < 2e-3
        assert r.viewpoints is None or np.allclose(r.viewpoints, [[0, 0, 1.5]])
