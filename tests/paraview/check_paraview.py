"""ParaView opens every segmix output and sees what segmix wrote (run by pvpython, headless).

For each command the files are produced by the segmix executable, then read twice: by h5py
(the numbers segmix stored) and by ParaView's default reader for the file (XDMF3 for .xmf, the
VTK XML readers for .vtp/.pvd). Asserted, per file:
  * every HDF5 dataset has the unit docs/output.md gives it, and schema_version 1;
  * the reader is the default one (Xdmf3ReaderS / XML PolyData / PVD);
  * the cell array `c` (and u_x, pressure, phi for the DEM) is present on n_y (x n_x) cells,
    equal to the HDF5 row of that output time to 1e-12, so its range is the stored range;
  * the extent: nodes at the cell edges, x in [0, l] (2D) and y in [0, h] exactly;
  * the time values equal /profiles/t (XDMF) or the snapshot schedule (.pvd and the bare
    .vtp series, through the FieldData array TimeValue);
  * the DEM particles (binary appended data) have the particle count, radius within the
    mixture's radii, species in {0, 1}; the walls are two quads at y = 0 and y = /series/wall_y;
  * with rough walls the glued grains are points of species -1 (bottom) and -2 (top), as many
    as the run's wall_grains_bottom and wall_grains_top, the bottom ones below the top ones.

usage: pvpython --force-offscreen-rendering check_paraview.py SEGMIX_EXE SOURCE_DIR WORK_DIR
"""
import os
import subprocess
import sys

import h5py
import numpy as np
from paraview import servermanager as sm
from paraview.simple import OpenDataFile, PVDReader, XMLPolyDataReader
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

from output_checks import check, exe, finish, source


def segmix(*args):
    r = subprocess.run([exe, *args], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"segmix {' '.join(args)} exited {r.returncode}: {r.stderr}")


def cell_array(data, name):
    a = data.GetCellData().GetArray(name)
    return None if a is None else np.array([a.GetValue(i) for i in range(a.GetNumberOfTuples())])


def documented_units():
    """path -> unit from the dataset table of docs/output.md (checked against src/io/schema.cpp
    by OutputSchema.EveryFieldIsDocumented)."""
    units = {}
    with open(os.path.join(source, "docs", "output.md")) as f:
        for line in f:
            cols = [c.strip() for c in line.strip().strip("|").split("|")]
            if len(cols) == 4 and cols[0].startswith("`/"):
                units[cols[0].strip("`")] = cols[2]
    return units


UNITS = documented_units()


def check_units(h5):
    def visit(name, obj):
        if isinstance(obj, h5py.Dataset):
            unit = obj.attrs.get("units", b"<none>")
            unit = unit.decode() if isinstance(unit, bytes) else unit
            check(UNITS.get("/" + name) == unit, f"{h5.filename}: /{name} units {unit}")
    h5.visititems(visit)
    check(h5.attrs["schema_version"] == 1, f"{h5.filename}: schema_version")


def check_xdmf(xmf, h5name, timed, n_x=None, width=None):
    """Open xmf with ParaView's default reader and compare with the HDF5 file, time by time."""
    h5 = h5py.File(h5name, "r")
    check_units(h5)
    reader = OpenDataFile(os.path.abspath(xmf))  # XDMF3 resolves paths against an absolute name
    check(reader.GetXMLName() == "Xdmf3ReaderS", f"{xmf}: default reader {reader.GetXMLName()}")
    y_edges = h5["/grid/y_edges"][()]
    times = h5["/profiles/t"][()] if "/profiles/t" in h5 else None
    if times is not None:
        pv_times = np.atleast_1d(np.array(reader.TimestepValues, dtype=float))
        check(np.array_equal(pv_times, times), f"{xmf}: time values {pv_times} != {times}")
    rows = range(len(times)) if times is not None else [0]
    for k in rows:
        reader.UpdatePipeline(float(times[k]) if times is not None else 0.0)
        d = sm.Fetch(reader)
        b = d.GetBounds()
        check(abs(b[2]) < 1e-15 and abs(b[3] - y_edges[-1]) < 1e-12 * y_edges[-1],
              f"{xmf}: y extent {b[2:4]} != [0, {y_edges[-1]}]")
        if n_x:
            x_edges = h5["/grid/x_edges"][()]
            check(abs(b[0]) < 1e-15 and abs(b[1] - x_edges[-1]) < 1e-12 * x_edges[-1],
                  f"{xmf}: x extent {b[0:2]} != [0, {x_edges[-1]}]")
        elif width:
            check(abs(b[1] - width) < 1e-12 * width, f"{xmf}: column width {b[1]} != {width}")
        cells = (len(y_edges) - 1) * (n_x or 1)
        check(d.GetNumberOfCells() == cells, f"{xmf}: {d.GetNumberOfCells()} cells != {cells}")
        for path in timed:
            got = cell_array(d, path.rsplit("/", 1)[1])
            check(got is not None, f"{xmf}: no cell array for {path}")
            if got is None:
                continue
            want = h5[path][k].reshape(-1)
            check(got.shape == want.shape and np.max(np.abs(got - want)) <= 1e-12,
                  f"{xmf} t[{k}]: {path} differs from the HDF5 row")
    return h5


# steady and 1D run: the depth profile c(y) (steady) and c(y, t).
segmix("steady", "--set", "numerics.cells=50", "-o", "steady.h5")
h5 = check_xdmf("steady.xmf", "steady.h5", ["/profiles/c"], width=None)
check(h5["/profiles/c"].shape == (1, 50), "steady: /profiles/c shape")

case1d = os.path.join(source, "cases", "segregated_size_rising_top_P20.toml")
segmix("run", case1d, "--set", "numerics.cells=40", "--set", "run.t_end=2",
       "--set", "run.output_interval=0.5", "-o", "run1d.h5")
h5 = check_xdmf("run1d.xmf", "run1d.h5", ["/profiles/c"])
check(list(h5["/profiles/t"][()]) == [0.0, 0.5, 1.0, 1.5, 2.0], "run1d: /profiles/t")

# 2D run: c(x, y, t) on the nx x ny cells of [0, l] x [0, h].
case2d = os.path.join(source, "cases", "2d", "lateral_half.toml")
segmix("run", case2d, "--set", "numerics.cells=8", "--set", "numerics.cells_x=12",
       "--set", "run.t_end=0.5", "--set", "run.output_interval=0.25", "-o", "run2d.h5")
h5 = check_xdmf("run2d.xmf", "run2d.h5", ["/profiles/c"], n_x=12)
check(h5["/profiles/c"].shape == (3, 8, 12), f"run2d: /profiles/c shape {h5['/profiles/c'].shape}")

# DEM: profiles through XDMF, particles and walls through binary .vtp and the .pvd.
segmix("dem", os.path.join(source, "tests", "paraview", "tiny_dem.toml"), "--quiet",
       "--set", "dem.fit_end=0.02", "--set", "dem.snapshot_interval=0.01", "-o", "dem.h5")
dem = check_xdmf("dem.xmf", "dem.h5", ["/profiles/c", "/profiles/u_x", "/profiles/pressure",
                                     "/profiles/phi"], width=0.013)
snap_times = [0.0, 0.01, 0.02]
particles = int(dem.attrs["particles"])

pvd = PVDReader(FileName=os.path.abspath("dem_snap.pvd"))
check(np.allclose(pvd.TimestepValues, snap_times, atol=1e-12), f"pvd times {pvd.TimestepValues}")
files = [os.path.abspath(f"dem_snap_{k:06d}.vtp") for k in range(3)]
series = XMLPolyDataReader(FileName=files)
check(np.allclose(series.TimestepValues, snap_times, atol=1e-12),
      f"vtp series times (TimeValue) {series.TimestepValues}")
for k, t in enumerate(snap_times):
    series.UpdatePipeline(t)
    p = sm.Fetch(series)
    check(p.GetNumberOfPoints() == particles, f"snapshot {k}: {p.GetNumberOfPoints()} points")
    # radii d/2 (1 +- 0.2): the density mixture's default polydispersity (docs/dem.md)
    r = p.GetPointData().GetArray("radius").GetRange()
    check(0.0012 - 1e-12 <= r[0] < r[1] <= 0.0018 + 1e-12, f"snapshot {k}: radius {r}")
    s = p.GetPointData().GetArray("species").GetRange()
    check(s == (0.0, 1.0), f"snapshot {k}: species range {s}")
    check(p.GetPointData().GetArray("velocity").GetNumberOfComponents() == 3, "velocity vector")
    one = vtkXMLPolyDataReader()  # the bare file, as VTK reads it
    one.SetFileName(files[k])
    one.Update()
    tv = one.GetOutput().GetFieldData().GetArray("TimeValue").GetValue(0)
    check(abs(tv - t) < 1e-12, f"snapshot {k}: TimeValue {tv}")

walls = XMLPolyDataReader(FileName=[os.path.abspath("dem_snap-walls_000002.vtp")])
walls.UpdatePipeline()
w = sm.Fetch(walls)
check(w.GetNumberOfCells() == 2, f"walls: {w.GetNumberOfCells()} cells")
b = w.GetBounds()
top = dem["/series/wall_y"][-1]
check(abs(b[1] - 0.013) < 1e-12 and abs(b[5] - 0.013) < 1e-12, f"walls: extent {b}")
check(abs(b[2]) < 1e-15 and abs(b[3] - top) < 1e-12, f"walls: y {b[2:4]} != [0, {top}]")

# Rough walls: the glued grains are points too, species -1 (bottom) and -2 (top), as many as
# the run's summary counts, and a threshold on species >= 0 leaves the bed's particles.
segmix("dem", os.path.join(source, "tests", "paraview", "tiny_dem.toml"), "--quiet",
       "--set", "dem.wall_roughness=grains", "--set", "dem.fit_end=0.02",
       "--set", "dem.snapshot_interval=0.02", "--set", "dem.snapshot_prefix=rough_snap",
       "-o", "rough.h5")
with h5py.File("rough.h5", "r") as f:
    free = int(f.attrs["particles"])
    bottom, top = int(f.attrs["wall_grains_bottom"]), int(f.attrs["wall_grains_top"])
check(bottom > 0 and top > 0, f"rough walls: {bottom} bottom and {top} top grains")
rough = XMLPolyDataReader(FileName=[os.path.abspath("rough_snap_000001.vtp")])
rough.UpdatePipeline()
p = sm.Fetch(rough)
species = p.GetPointData().GetArray("species")
values = [int(species.GetValue(i)) for i in range(species.GetNumberOfTuples())]
check(p.GetNumberOfPoints() == free + bottom + top,
      f"rough snapshot: {p.GetNumberOfPoints()} points for {free} + {bottom} + {top}")
check(values.count(-1) == bottom and values.count(-2) == top,
      f"rough snapshot: {values.count(-1)} species -1, {values.count(-2)} species -2")
check(sum(1 for v in values if v >= 0) == free, "rough snapshot: the bed's particles")
ys = [p.GetPoint(i)[1] for i in range(p.GetNumberOfPoints())]
top_y = [y for y, v in zip(ys, values) if v == -2]
bottom_y = [y for y, v in zip(ys, values) if v == -1]
check(max(bottom_y) < min(top_y), "rough snapshot: the bottom grains lie below the top ones")

finish("ParaView")
