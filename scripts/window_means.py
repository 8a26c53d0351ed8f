#!/usr/bin/env python3
"""The segregation index of DEM runs over successive windows of sheared time
(docs/validation.md quotes these to show a plateau still rising or wandering):

    window_means.py [--from T0] [--width W] RUN.h5 ...

For each run (a `segmix dem -o` file), the mean of its `series/yR` over [T0 + k W,
T0 + (k+1) W) for every whole window the run holds, and the run's last sheared time. A mean is
the plain average of the samples in its window; the windows' scatter, not each mean's own error,
is what shows whether the plateau has settled (segmix compare gives the errors).
"""
import argparse
import sys
from pathlib import Path

import h5py
import numpy as np


def window_means(path, start, width):
    with h5py.File(path, "r") as f:
        if "series/t" not in f or "series/yR" not in f:
            raise ValueError(f"{path}: not a segmix DEM run (no series/t, series/yR)")
        t = f["series/t"][:]
        y = f["series/yR"][:]
    means = []
    a = start
    while a + width <= t[-1] + 1e-9:
        sel = (t >= a) & (t < a + width)
        if sel.any():
            means.append((a, float(np.mean(y[sel]))))
        a += width
    return float(t[-1]), means


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--from", dest="start", type=float, default=10.0,
                    help="sheared time of the first window's start (s; default 10)")
    ap.add_argument("--width", type=float, default=10.0, help="window width (s; default 10)")
    ap.add_argument("runs", nargs="+")
    args = ap.parse_args()
    if args.width <= 0:
        print("window_means.py: --width: must be positive", file=sys.stderr)
        return 2
    for path in args.runs:
        if not Path(path).is_file():
            print(f"window_means.py: {path}: no such file", file=sys.stderr)
            return 2
        try:
            t_end, means = window_means(path, args.start, args.width)
        except OSError as e:
            print(f"window_means.py: {path}: not an HDF5 file ({e})", file=sys.stderr)
            return 2
        except ValueError as e:
            print(f"window_means.py: {e}", file=sys.stderr)
            return 2
        values = ", ".join(f"{m:.3f}" for _, m in means)
        print(f"{path}: {t_end:g} s sheared; yR over successive {args.width:g} s from "
              f"{args.start:g} s: {values}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
