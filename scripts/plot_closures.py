#!/usr/bin/python3
"""The DEM against the manuscript's closures and the calibrated ones (docs/validation.md), two
figures from the campaign's finished runs, each continuum curve by `segmix compare` with the
run's recorded command (for the calibrated closure, with the calibrated case, CALIBRATED below,
in place of the run's case), so that every curve starts from the DEM's own first profile on the
DEM's bed:

  closures_profiles.png  the DEM's plateau profile c(y) (2 standard errors) of the runs in
      PROFILE_RUNS (both mixtures at P = rho_B g h and 4 rho_B g h, gdot = 25 1/s) against the
      steady profiles of the manuscript's closures (the case's C_D) and of the calibrated ones,
      over the bins entirely inside the bed;
  fig4_profiles.png  the same for FIG4_RUNS, the manuscript's Fig. 4 condition (P = rho_B g h,
      gdot = 5 1/s): the 60 s standard size run and density_X1_g5;
  segregated_dem.png  mixing from segregated starts (SEGREGATED_RUNS: P = 20 rho_B g h,
      gdot = 25 1/s, the rising species on top or at the bottom): the DEM's yR(t) against the
      two continuum transients.

    scripts/plot_closures.py OUTDIR [SEGMIX]

Writes each figure with a JSON of the numbers drawn beside it (the profiles and their RMS
differences from the DEM's inside the bed; t, the DEM's yR and each continuum's yR at the DEM's
sample times, and their RMS differences). A figure whose runs are not finished yet is not
written. Needs Debian's python3-matplotlib and python3-h5py.
"""
import json
import shlex
import subprocess
import sys
from pathlib import Path

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from calibrated_closures import CLOSURES  # noqa: E402  (scripts/, this script's folder)

ROOT = Path(__file__).resolve().parent.parent
# (at X = 1 the first fills rerun at full length: the first runs stopped while still rising)
PROFILE_RUNS = ["size_X1_g25_seed1", "density_X1_g25_seed1", "size_X4_g25", "density_X4_g25"]
FIG4_RUNS = ["standard_size_P1_60s", "density_X1_g5"]
# The runs outside the campaign (no NAME.json): their comparison command, as
# scripts/validation_figures.sh runs it.
COMMANDS = {"standard_size_P1_60s": "segmix compare cases/dem/standard_size_P1.toml --dem "
                                    "dem_reference/standard_size_P1_60s_2691dd9.h5"}
SEGREGATED_RUNS = ["size_X20_g25_rising_top", "size_X20_g25_rising_bottom",
                   "density_X20_g25_rising_top", "density_X20_g25_rising_bottom"]
CALIBRATED = {mixture: path for mixture, (path, _) in CLOSURES.items()}
out = Path(sys.argv[1])
segmix = sys.argv[2] if len(sys.argv) > 2 else str(ROOT / "build/bin/segmix")


def finished(names):
    return [n for n in names
            if n in COMMANDS or (ROOT / f"dem_reference/campaign/{n}.json").exists()]


def compared(name):
    """(mixture, manuscript's comparison, calibrated comparison), each the HDF5 datasets read."""
    command = COMMANDS.get(name) or json.loads(
        (ROOT / f"dem_reference/campaign/{name}.json").read_text())["compare_command"]
    words = shlex.split(command)[1:]
    with h5py.File(ROOT / words[words.index("--dem") + 1], "r") as f:
        kind = f.attrs["case"]
    mixture = "size" if "kind = 'size'" in (kind.decode() if isinstance(kind, bytes) else kind) \
        else "density"
    result = []
    for label, case in (("manuscript", words[1]), ("calibrated", CALIBRATED[mixture])):
        h5 = out / f"closures_{name}_{label}.h5"
        subprocess.run([segmix, words[0], case, *words[2:], "-o", str(h5)], cwd=ROOT,
                       capture_output=True, text=True, check=True)
        with h5py.File(h5, "r") as f:
            result.append({k: f[k][()] for k in ("/grid/y", "/series/t", "/series/yR",
                                                   "/compare/dem_c", "/compare/dem_c_error",
                                                   "/compare/inside_bed",
                                                   "/compare/continuum_c_steady",
                                                   "/compare/continuum_yR")})
    return mixture, result[0], result[1]


def rms(a, b, where=None):
    d = (np.asarray(a) - np.asarray(b)) if where is None else (np.asarray(a) - b)[where]
    return float(np.sqrt(np.mean(d ** 2)))


out.mkdir(parents=True, exist_ok=True)


def profile_figure(names, stem, note):
    """The DEM's plateau profiles of the finished runs among names against both closures'
    steady profiles: OUTDIR/stem.png and stem.json."""
    runs = finished(names)
    if not runs:
        return
    fig, axes = plt.subplots(1, len(runs), figsize=(3.2 * len(runs), 4.4), sharey=True)
    axes = np.atleast_1d(axes)
    drawn = {}
    for ax, name in zip(axes, runs):
        mixture, m, c = compared(name)
        y, inside = m["/grid/y"], m["/compare/inside_bed"] == 1
        dem = m["/compare/dem_c"]
        ax.errorbar(dem[inside], 1e3 * y[inside], xerr=2 * m["/compare/dem_c_error"][inside],
                    fmt="o", ms=3, color="k", label="DEM plateau")
        curves = {"manuscript": m["/compare/continuum_c_steady"][0],
                  "calibrated": c["/compare/continuum_c_steady"][0]}
        for (label, curve), style in zip(curves.items(), ("--", "-")):
            ax.plot(curve[inside], 1e3 * y[inside], style,
                    label=f"{label} (RMS {rms(curve, dem, inside):.3f})")
        drawn[name] = {"y": y.tolist(), "inside_bed": inside.tolist(), "dem_c": dem.tolist(),
                       **{f"{k}_c": v.tolist() for k, v in curves.items()},
                       **{f"{k}_rms": rms(v, dem, inside) for k, v in curves.items()},
                       "calibrated_case": CALIBRATED[mixture]}
        ax.set_title(f"{name}{note}", fontsize=9)
        ax.set_xlabel("c (rising species)")
        ax.set_xlim(0, 1)
        ax.legend(fontsize=6.5, loc="lower right")
    axes[0].set_ylabel("y (mm)")
    fig.tight_layout()
    fig.savefig(out / f"{stem}.png", dpi=130)
    (out / f"{stem}.json").write_text(json.dumps(drawn, indent=1) + "\n")
    print(f"wrote {out / f'{stem}.png'} ({len(runs)} runs)")
    plt.close(fig)


profile_figure(PROFILE_RUNS, "closures_profiles", "")
profile_figure(FIG4_RUNS, "fig4_profiles", " (Fig. 4: gdot 5)")

runs = finished(SEGREGATED_RUNS)
if runs:
    fig, axes = plt.subplots(1, 2, figsize=(11.5, 4.4), sharey=True)
    drawn = {}
    for name in runs:
        mixture, m, c = compared(name)
        t, dem = m["/series/t"], m["/series/yR"]
        curves = {"manuscript": m["/compare/continuum_yR"][0],
                  "calibrated": c["/compare/continuum_yR"][0]}
        ax = axes[0 if mixture == "size" else 1]
        line, = ax.plot(t, dem, linewidth=1.0,
                        label=f"DEM, rising species at the {name.rsplit('_', 1)[-1]}")
        for (label, curve), style in zip(curves.items(), ("--", ":")):
            ax.plot(t, curve, style, color=line.get_color(), linewidth=1.2,
                    label=f"{label} closures (RMS {rms(curve, dem):.3f})")
        drawn[name] = {"t": t.tolist(), "dem_yR": dem.tolist(),
                       **{f"{k}_yR": v.tolist() for k, v in curves.items()},
                       **{f"{k}_rms": rms(v, dem) for k, v in curves.items()},
                       "calibrated_case": CALIBRATED[mixture]}
    for ax, mixture in zip(axes, ("size", "density")):
        ax.axhline(0.0, color="k", linewidth=0.5)
        ax.set_xlabel("sheared time (s)")
        ax.set_title(f"{mixture}: segregated starts, P = 20 rho_B g h, gdot = 25 1/s", fontsize=9)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
        else:
            ax.text(0.5, 0.5, "not run yet", transform=ax.transAxes, ha="center")
    axes[0].set_ylabel("yR")
    fig.tight_layout()
    fig.savefig(out / "segregated_dem.png", dpi=130)
    (out / "segregated_dem.json").write_text(json.dumps(drawn, indent=1) + "\n")
    print(f"wrote {out / 'segregated_dem.png'} ({len(runs)} runs)")
