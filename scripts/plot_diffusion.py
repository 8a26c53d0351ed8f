#!/usr/bin/python3
"""D_z of the manuscript's Table I conditions (docs/validation.md), from the campaign's short
fixed-length runs (dem_reference/campaign/tableI_*.h5), two panels:

  D_z against gdot d_bar^2, every run with 2 standard errors, coloured by its overburden, with
  the line C_D gdot d_bar^2 for the C_D fitted to all of them and for the manuscript's 0.042;
  C_D = D_z / (gdot d_bar^2) of each run against its overburden P, with the C_D fitted to the
  runs at each overburden (its error scaled by sqrt(chi^2/dof) when the runs scatter more than
  their errors) and to all of them.

The model: D_z = C_D gdot d_bar^2 with one C_D, independent of P (docs/model.md). Every fit is
`segmix calibrate --fit C_D --residuals D_z` (compare/calibration.hpp: the weighted mean of
D_i / (gdot_i d_bar,i^2) with weights (gdot_i d_bar,i^2 / sigma_i)^2); D_z and its error come
from each run's MSD_z over [dem.fit_start, dem.fit_end] as `segmix compare` measures them. A
calibrate run needs a plateau window: these runs do not reach one and the fit of D_z does not
use it, so every run is given 1.5-3 s (--window).

    scripts/plot_diffusion.py OUTDIR [SEGMIX]

Writes OUTDIR/diffusion_tableI.png and OUTDIR/diffusion_tableI.json (the numbers drawn). Needs
Debian's python3-matplotlib. Prints nothing and writes nothing when no Table I run is finished.
"""
import json
import re
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
MANUSCRIPT_C_D = 0.042
out = Path(sys.argv[1])
segmix = sys.argv[2] if len(sys.argv) > 2 else str(ROOT / "build/bin/segmix")

runs = sorted((ROOT / "dem_reference/campaign").glob("tableI_*.h5"))
if not runs:
    sys.exit(0)
out.mkdir(parents=True, exist_ok=True)
NAME = re.compile(r"tableI_d(?P<d>[\d.]+)_r(?P<rho>\d+)_g(?P<gdot>[\d.]+)(_G(?P<g>[\d.]+))?"
                  r"_P(?P<P>\d+)")


def calibrate(files):
    args = [segmix, "calibrate", "--fit", "C_D", "--residuals", "D_z", "--window", "1.5:3",
            "--json", "--dem"] + [str(f) for f in files]
    j = json.loads(subprocess.run(args, capture_output=True, text=True, check=True).stdout)
    k = j["constants"][0]
    return j, {"C_D": k["value"], "C_D_error": k["error_scaled"], "runs": len(files),
               "chi2": j["chi2"], "dof": j["dof"]}


everything, fit_all = calibrate(runs)
points = []
for run in everything["runs"]:
    m = NAME.fullmatch(run["name"])
    scale = run["model"]["D_z"] / fit_all["C_D"]  # gdot d_bar^2 of the run (m^2/s)
    points.append({
        "run": run["name"], "d_bar_mm": float(m["d"]), "rho": float(m["rho"]),
        "gdot": float(m["gdot"]), "g": float(m["g"] or 9.8), "P": float(m["P"]),
        "gdot_d_bar2": scale, "D_z": run["dem"]["D_z"], "D_z_error": run["dem"]["D_z_error"],
        "C_D": run["dem"]["D_z"] / scale, "C_D_error": run["dem"]["D_z_error"] / scale,
    })
pressures = sorted({p["P"] for p in points})
by_pressure = {}
for P in pressures:
    files = [f for f in runs if NAME.fullmatch(f.stem)["P"] == f"{P:g}"]
    by_pressure[f"{P:g}"] = calibrate(files)[1]

COLOURS = {100.0: "tab:green", 1000.0: "tab:blue", 10000.0: "tab:red"}
fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11.5, 4.6))
for k, p in enumerate(points):
    colour = COLOURS.get(p["P"], "k")
    ax.errorbar(p["gdot_d_bar2"], p["D_z"], yerr=2 * p["D_z_error"], fmt="o", color=colour,
                capsize=3, mfc="none" if p["g"] != 9.8 else None)
    ax2.errorbar(p["P"] * (1.0 + 0.04 * (k % 8 - 3.5)), p["C_D"],
                 yerr=2 * p["C_D_error"], fmt="o", color=colour, capsize=2)
xs = sorted(p["gdot_d_bar2"] for p in points)
span = [0.8 * xs[0], 1.25 * xs[-1]]
ax.plot(span, [fit_all["C_D"] * x for x in span], "k-", linewidth=1,
        label=f"C_D = {fit_all['C_D']:.4f} +- {fit_all['C_D_error']:.4f} (all {len(points)} runs)")
ax.plot(span, [MANUSCRIPT_C_D * x for x in span], "k:", linewidth=1,
        label=f"manuscript C_D = {MANUSCRIPT_C_D}")
for P in pressures:
    ax.plot([], [], "o", color=COLOURS.get(P, "k"), label=f"P = {P:g} Pa")
ax.plot([], [], "ko", mfc="none", label="g = 19.6 m/s^2")
ax.set_xscale("log")
ax.set_yscale("log")
ax.set_xlabel("gdot d_bar^2 (m^2/s)")
ax.set_ylabel("D_z (m^2/s), 2 sigma")
ax.set_title("Table I conditions: D_z over 0.1 s to dem.fit_end", fontsize=9)
ax.legend(fontsize=7, loc="upper left")
for P in pressures:
    f = by_pressure[f"{P:g}"]
    ax2.hlines(f["C_D"], P / 1.5, P * 1.5, color=COLOURS.get(P, "k"), linewidth=2)
    ax2.fill_between([P / 1.5, P * 1.5], f["C_D"] - f["C_D_error"], f["C_D"] + f["C_D_error"],
                     color=COLOURS.get(P, "k"), alpha=0.2)
ax2.axhline(fit_all["C_D"], color="k", linewidth=1, label="fitted to all runs")
ax2.axhline(MANUSCRIPT_C_D, color="k", linestyle=":", linewidth=1,
            label=f"manuscript {MANUSCRIPT_C_D}")
ax2.plot([], [], "-", color="grey", linewidth=2, label="fitted at each P (+- 1 sigma, scaled)")
ax2.set_xscale("log")
ax2.set_xlabel("P (Pa)")
ax2.set_ylabel("C_D = D_z / (gdot d_bar^2), 2 sigma")
ax2.set_ylim(0, 0.08)
ax2.legend(fontsize=7, loc="lower left")
fig.tight_layout()
fig.savefig(out / "diffusion_tableI.png", dpi=130)
(out / "diffusion_tableI.json").write_text(json.dumps(
    {"points": points, "fit_all": fit_all, "fit_by_pressure": by_pressure,
     "manuscript_C_D": MANUSCRIPT_C_D}, indent=1) + "\n")
print(f"wrote {out / 'diffusion_tableI.png'} ({len(points)} runs)")
