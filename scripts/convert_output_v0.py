#!/usr/bin/env python3
"""Convert an HDF5 file written by segmix before output schema 1 to schema 1 (docs/output.md).

    python3 scripts/convert_output_v0.py OLD.h5 NEW.h5      (NEW.h5 must not exist)

Renames: /time -> /series/t and /profiles/t, /c -> /profiles/c ([n_y] -> [1, n_y] for steady),
/yR -> /series/yR, /mass -> /series/mass, /profiles/y -> /grid/y, /sweep/yR_f(_analytic) ->
/sweep/yR_final(_analytic), root yR_f(_analytic) -> yR_final(_analytic), lithostatic_Pa ->
lithostatic, overburden_Pa -> overburden. Adds /grid/*_edges (the grids are uniform), the
`units` and `description` of every dataset (from the table in docs/output.md) and the schema
attributes; the software versions of the old file are unknown and say so. NaN in
/profiles/u_x_mean (bins no particle visited) becomes 0, as segmix writes it now.
"""
import os
import re
import sys

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def schema_table():
    """path -> (unit, description) from the dataset table of docs/output.md."""
    rows = {}
    with open(os.path.join(ROOT, "docs", "output.md")) as f:
        for line in f:
            m = re.match(r"\| `(/[^`]+)` \| ([^|]+) \| ([^|]+) \| ([^|]+) \|$", line.strip())
            if m:
                rows[m.group(1)] = (m.group(3).strip(), m.group(4).strip())
    return rows


RENAMED_ATTRS = {"yR_f": "yR_final", "yR_f_analytic": "yR_final_analytic",
                 "lithostatic_Pa": "lithostatic", "overburden_Pa": "overburden"}


def edges_of(centres):
    """Edges of a uniform grid on [0, L] from its centres (i + 1/2) h: 0, h, ..., n h."""
    return np.arange(len(centres) + 1) * (2.0 * centres[0])


def main(src, dst):
    if os.path.exists(dst):
        sys.exit(f"{dst} exists; give a new file name")
    table = schema_table()
    old = h5py.File(src, "r")
    datasets = {}
    for path in ("/series/t", "/series/yR", "/series/wall_y", "/series/wall_pressure",
                 "/series/bottom_pressure", "/series/phi", "/series/kinetic_energy",
                 "/series/msd_z", "/profiles/t", "/profiles/c", "/profiles/u_x",
                 "/profiles/pressure", "/profiles/phi", "/profiles/u_x_mean",
                 "/profiles/y_particles", "/grid/y", "/grid/x", "/sweep/values",
                 "/sweep/overburden_lithostatic"):
        if path in old:
            datasets[path] = old[path][()]
    moves = {"/time": ["/series/t", "/profiles/t"], "/yR": ["/series/yR"],
             "/mass": ["/series/mass"], "/profiles/y": ["/grid/y"],
             "/sweep/yR_f": ["/sweep/yR_final"], "/sweep/yR_f_analytic": ["/sweep/yR_final_analytic"]}
    for old_path, new_paths in moves.items():
        if old_path in old:
            for p in new_paths:
                datasets[p] = old[old_path][()]
    if "/c" in old:
        c = old["/c"][()]
        datasets["/profiles/c"] = c.reshape(1, -1) if c.ndim == 1 else c
    if "/profiles/u_x_mean" in datasets:
        datasets["/profiles/u_x_mean"] = np.nan_to_num(datasets["/profiles/u_x_mean"], nan=0.0)
    for axis in ("y", "x"):
        if f"/grid/{axis}" in datasets:
            datasets[f"/grid/{axis}_edges"] = edges_of(datasets[f"/grid/{axis}"])

    with h5py.File(dst, "w-") as new:
        for key, value in old.attrs.items():
            if key != "software":
                new.attrs[RENAMED_ATTRS.get(key, key)] = value
        if "kind" not in new.attrs:
            new.attrs["kind"] = "dem" if "/series/wall_y" in datasets else "unknown"
        new.attrs["schema"] = "segmix-output"
        new.attrs["schema_version"] = 1.0
        new.attrs["converted_from"] = "schema 0, by scripts/convert_output_v0.py"
        for key in ("segmix_version", "segmix_commit", "segmix_commit_full", "sundials_version",
                    "petsc_version", "hdf5_version"):
            new.attrs[key] = "unknown (written before schema 1)"
        for path, data in datasets.items():
            unit, description = table[path]
            d = new.create_dataset(path, data=data)
            d.attrs["units"] = unit
            d.attrs["description"] = description
        if "/sweep/values" in datasets and "key" in old["/sweep/values"].attrs:
            new["/sweep/values"].attrs["key"] = old["/sweep/values"].attrs["key"]


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
