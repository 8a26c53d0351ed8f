#!/usr/bin/python3
"""Overlap statistics of the pair contacts in segmix DEM checkpoints: delta / min(r_i, r_j)
over the contacts of the stored neighbour list, delta = r_i + r_j - |x_i - x_j| (minimum
image in x and z, the box of the run's case with its --set overrides; docs/dem.md section 1).

    scripts/contact_overlaps.py RUN.ckpt [RUN2.ckpt ...]

Prints, per checkpoint, the number of contacts and the mean, median, 99th and 99.9th
percentiles and maximum of the relative overlap: how close a run is to dem.max_overlap.
"""
import sys
import tomllib

import h5py
import numpy as np


def box_of(case_text, overrides):
    """(l, w) of the run: the case's flow.length/width (DEM default 0.035 m), then overrides."""
    flow = tomllib.loads(case_text).get("flow", {})
    box = {"flow.length": flow.get("length", 0.035), "flow.width": flow.get("width", 0.035)}
    for o in overrides:
        key, _, value = o.partition("=")
        if key in box:
            box[key] = float(value)
    return box["flow.length"], box["flow.width"]


def relative_overlaps(path):
    with h5py.File(path, "r") as f:
        x, y, z, r = (f["particles/" + k][()] for k in ("x", "y", "z", "radius"))
        offset, j = f["neighbours/offset"][()], f["neighbours/neighbour"][()]
        length, width = box_of(f["run/case"][0].decode(), [o.decode() for o in f["run/overrides"][()]])
    i = np.repeat(np.arange(len(offset) - 1), np.diff(offset))
    dx = x[i] - x[j]
    dx -= length * np.round(dx / length)
    dz = z[i] - z[j]
    dz -= width * np.round(dz / width)
    delta = r[i] + r[j] - np.sqrt(dx * dx + (y[i] - y[j]) ** 2 + dz * dz)
    touching = delta > 0
    return delta[touching] / np.minimum(r[i], r[j])[touching]


def main(paths):
    if not paths:
        print(__doc__, file=sys.stderr)
        return 2
    for path in paths:
        rel = relative_overlaps(path)
        print(f"{path}: {rel.size} contacts, delta/r_min mean {rel.mean():.4f}, median "
              f"{np.median(rel):.4f}, p99 {np.percentile(rel, 99):.4f}, p99.9 "
              f"{np.percentile(rel, 99.9):.4f}, max {rel.max():.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
