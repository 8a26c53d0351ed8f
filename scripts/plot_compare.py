#!/usr/bin/python3
"""Draw a `segmix compare` result: the steady profiles c(y) and yR(t), DEM against continuum.

    plot_compare.py COMPARE.h5 OUT.png

COMPARE.h5 is the file `segmix compare ... -o` writes (docs/output.md, docs/validation.md). Left: the DEM's
plateau profile (with its standard error) and its initial profile against the continuum's
steady profiles with the case's and the measured C_D, over the bins inside the bed, with the
interior slab of the interior index (a largest diameter from either wall) marked. Right:
yR(t) of the DEM against the two continuum transients, with the plateau window shaded.
Needs Debian's python3-h5py and python3-matplotlib.
"""
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(path, out):
    with h5py.File(path, "r") as f:
        y = f["grid/y"][()] * 1e3
        g = f["compare"]
        inside = g["inside_bed"][()] > 0
        c_dem, c_err, c0 = g["dem_c"][()], g["dem_c_error"][()], g["dem_c_initial"][()]
        t, yR = f["series/t"][()], f["series/yR"][()]
        curves = []
        for k, label in enumerate(("case", "measured")):
            curves.append((f"continuum, {label} C_D = {g['continuum_C_D'][k]:.4f}",
                           g["continuum_c_steady"][k], g["continuum_yR"][k]))
        t0, t1 = f.attrs["window_start"], f.attrs["window_end"]
        yR_f, yR_f_err = f.attrs["yR_final"], f.attrs["yR_final_error"]
        interior = ((f.attrs["interior_low"] * 1e3, f.attrs["interior_high"] * 1e3,
                     f.attrs["yR_final_interior"]) if "interior_low" in f.attrs else None)
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    a.errorbar(c_dem[inside], y[inside], xerr=np.nan_to_num(c_err[inside]), fmt="o", ms=4,
               label="DEM, plateau mean")
    a.plot(c0[inside], y[inside], ":", color="grey", label="DEM, first window (initial)")
    for label, c, _ in curves:
        a.plot(c[inside], y[inside], "-", label=label)
    if interior is not None:
        for edge in interior[:2]:
            a.axhline(edge, color="grey", linewidth=0.6, linestyle="--")
        a.plot([], [], "--", color="grey", linewidth=0.6,
               label=f"interior slab (DEM interior yR_f = {interior[2]:.3f})")
    a.set_xlabel("c (rising species)")
    a.set_ylabel("y [mm]")
    a.set_xlim(-0.02, 1.02)
    a.legend(fontsize=8)
    b.plot(t, yR, ".", ms=2, color="C0", label=f"DEM (yR_f = {yR_f:.3f} +- {yR_f_err:.3f})")
    for k, (label, _, curve) in enumerate(curves):
        b.plot(t, curve, "-", color=f"C{k + 1}", label=label)
    b.axvspan(t0, t1, color="grey", alpha=0.15, label="plateau window")
    b.set_xlabel("sheared time t [s]")
    b.set_ylabel("yR")
    b.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: plot_compare.py COMPARE.h5 OUT.png")
    main(sys.argv[1], sys.argv[2])
