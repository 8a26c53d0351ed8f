"""No NaN leaves segmix as a result: h5py (the client a user's analysis script uses) opens the
HDF5 output of every command that writes one and finds every floating-point dataset and
attribute finite. Where a profile is undefined (DEM bins above the bed) the file holds 0 and
says so with the attributes fill_value and fill_where (docs/output.md); the check reads those
too on the profiles of `segmix compare`: 0 in the bins above the bed, fractions in [0, 1].

    check_no_nan.py SEGMIX_EXE SOURCE_DIR WORK_DIR
"""
import subprocess

import h5py
import numpy as np

from output_checks import check, exe, finish, source

RUNS = {
    "steady.h5": ["steady", "-o", "steady.h5"],
    "run.h5": ["run", "--set", "run.t_end=2", "-o", "run.h5"],
    "sweep.h5": ["sweep", "--key", "flow.overburden_lithostatic", "--range", "0.5:4:4",
                 "-o", "sweep.h5"],
    "dem.h5": ["dem", f"{source}/tests/paraview/tiny_dem.toml", "-o", "dem.h5"],
    # the shipped 60 s run of the standard cell, whose top bins hold no grain
    "compare.h5": ["compare", f"{source}/cases/dem/standard_size_P1.toml", "--dem",
                   f"{source}/dem_reference/standard_size_P1_60s_2691dd9.h5", "-o",
                   "compare.h5"],
}


def non_finite(value):
    a = np.asarray(value)
    return np.issubdtype(a.dtype, np.floating) and not np.all(np.isfinite(a))


for name, args in RUNS.items():
    proc = subprocess.run([exe, *args], capture_output=True, text=True)
    check(proc.returncode == 0, f"{' '.join(args)}: exit {proc.returncode}: {proc.stderr}")
    if proc.returncode != 0:
        continue
    datasets = 0
    with h5py.File(name, "r") as f:
        def visit(path, obj):
            global datasets
            for key, value in obj.attrs.items():
                check(not non_finite(value), f"{name}:{path} attribute {key} is not finite")
            if isinstance(obj, h5py.Dataset) and obj.dtype.kind == "f":
                datasets += 1
                check(np.all(np.isfinite(obj[()])), f"{name}:{path} holds a non-finite value")
        for key, value in f.attrs.items():
            check(not non_finite(value), f"{name}: root attribute {key} is not finite")
        f.visititems(visit)
        check(datasets > 0, f"{name}: no floating-point dataset read")
        if name == "dem.h5":  # the contacts' overlaps at the end of the run, read back
            mean, top = f.attrs["contact_overlap_mean"], f.attrs["contact_overlap_max"]
            check(f.attrs["contacts"] > 0 and 0.0 < mean < top < 0.2,
                  f"dem.h5: contact overlaps mean {mean}, max {top}")
        if name == "compare.h5":
            inside = f["/compare/inside_bed"][()]
            check(np.any(inside == 0), "compare.h5: the shipped run has bins above its bed")
            for path in ("dem_c", "dem_c_error", "dem_c_initial", "continuum_c_steady"):
                d = f["/compare/" + path]
                where = d.attrs.get("fill_where", b"")
                where = where.decode() if isinstance(where, bytes) else where
                check(d.attrs.get("fill_value") == 0.0, f"compare.h5:{path} fill_value")
                check(where.endswith("(only where /compare/inside_bed == 0)"),
                      f"compare.h5:{path} fill_where = {where!r}")
                # the bins at the top hold no grain at all: filled with 0
                check(np.all(d[()][..., -1] == 0.0), f"compare.h5:{path}: 0 in the top bin")
                # c and its error are fractions: in [0, 1] everywhere
                check(np.all((d[()] >= 0.0) & (d[()] <= 1.0)), f"compare.h5:{path} in [0, 1]")

finish("no-NaN")
