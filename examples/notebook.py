# %% [markdown]
# # The a1 apartment's rooms from Python
#
# Reads the 16 scans of the a1 apartment (`../shared/data/a1-apartment/`, beside the repository), finds
# the rooms and plots them over the points, as a notebook (the `# %%` cells open in Jupyter or VS Code) or as
# a script:
#
#     PYTHONPATH=build/python python3 examples/notebook.py [a1-rooms.png]

# %%
import pathlib
import sys

import matplotlib

if __name__ == "__main__" and "ipykernel" not in sys.modules:
    matplotlib.use("Agg")  # run as a script: draw into a file
import matplotlib.pyplot as plt
import numpy as np

import indoormap

repo = pathlib.Path(__file__).resolve().parents[1] if "__file__" in globals() else pathlib.Path.cwd()
scans = indoormap.read(sorted((repo.parent / "shared" / "data" / "a1-apartment").glob("scan*.pcd")))
print(scans, "viewpoints:", scans.viewpoints.shape)

# %% [markdown]
# The rooms stage as `indoormap run` does it (preprocessing, walls, rooms), with the defaults of
# `indoormap config --defaults`; any of its `rooms` keys can be given, e.g. `door_width_m=0.8`.

# %%
rooms = indoormap.rooms(scans, progress=lambda stage, done, total: print(f"{stage} ({done}/{total})"))
for r in rooms.rooms:
    print(f"room {r['id']}: {r['floor_area_m2']:.1f} m² floor, {r['volume_m3']:.1f} m³, doors {r['doors']}")

# %% [markdown]
# Every input point carries its room (`rooms.labels`, 0 for none); the footprints are `rooms.to_geojson()`
# (what `rooms.geojson` holds), the doors `rooms.doors`.

# %%
xyz = scans.points
floor = min(s["floor_z"] for s in rooms.storeys)
band = (xyz[:, 2] > floor + 0.3) & (xyz[:, 2] < floor + 2.0)  # walls and furniture, no floor or ceiling
fig, ax = plt.subplots(figsize=(9, 7))
ax.scatter(xyz[band, 0][::7], xyz[band, 1][::7], s=0.05, c="0.6")
cmap = plt.get_cmap("tab10")
for feature in rooms.to_geojson()["features"]:
    rid = feature["properties"]["id"]
    for polygon in feature["geometry"]["coordinates"]:
        outer = np.array(polygon[0])
        ax.fill(outer[:, 0], outer[:, 1], color=cmap(rid % 10), alpha=0.35, lw=0)
        ax.plot(outer[:, 0], outer[:, 1], color=cmap(rid % 10), lw=1)
for r in rooms.rooms:
    ax.text(r["centroid"][0], r["centroid"][1], f"{r['id']}\n{r['floor_area_m2']:.0f} m²", ha="center", va="center")
for d in rooms.doors:
    ax.plot(d["centre"][0], d["centre"][1], "o", color="crimson", ms=6)
ax.set_aspect("equal")
ax.set_xlabel("x [m]")
ax.set_ylabel("y [m]")
ax.set_title(f"a1 apartment: {len(rooms.rooms)} rooms, {len(rooms.doors)} doors (indoormap {indoormap.__version__})")

# %%
if __name__ == "__main__" and "ipykernel" not in sys.modules:
    out = sys.argv[1] if len(sys.argv) > 1 else "a1-rooms.png"
    fig.savefig(out, dpi=110, bbox_inches="tight")
    print("wrote", out)
