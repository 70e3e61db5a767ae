"""indoormap: indoor point clouds to walls, rooms and a navigation graph.

    import indoormap
    scans = indoormap.read(["scan1.pcd", "scan2.pcd"])       # or indoormap.ScanSet.from_numpy(points, ...)
    rooms = indoormap.rooms(scans, door_width_m=0.8)          # parameter names of `indoormap config --defaults`
    rooms.labels, rooms.rooms, rooms.to_geojson()

See docs/python.md.
"""
from ._indoormap import (  # noqa: F401
    __version__,
    InputError,
    UsageError,
    ScanSet,
    Preprocessed,
    Walls,
    Rooms,
    NavGraph,
    Route,
    Routes,
    read,
    write,
    preprocess,
    walls,
    rooms,
    navgraph,
    route,
    run,
    defaults,
)

__all__ = [
    "__version__", "InputError", "UsageError", "ScanSet", "Preprocessed", "Walls", "Rooms", "NavGraph", "Route",
    "Routes", "read", "write", "preprocess", "walls", "rooms", "navgraph", "route", "run", "defaults",
]
