#!/usr/bin/python3
"""yR_f against P / (rho_B g h) for the reference campaign (docs/validation.md): the DEM's
plateau yR_f of every finished run (dem_reference/campaign/NAME.json, with its standard
error), the continuum's steady yR_f on each run's bed (the comparison recorded with it), and
the continuum curves of the manuscript's closures over the overburden range (`segmix sweep` of
each mixture's case: yR_f does not depend on gdot in that model).

    scripts/plot_campaign.py OUTDIR [SEGMIX]

Writes OUTDIR/campaign_yR_f.png and OUTDIR/campaign_yR_f.json (the numbers drawn). Needs
Debian's python3-matplotlib.
"""
import json
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
out = Path(sys.argv[1])
segmix = sys.argv[2] if len(sys.argv) > 2 else str(ROOT / "build/bin/segmix")
out.mkdir(parents=True, exist_ok=True)

MIXTURES = {"size": "cases/dem/standard_size_P1.toml", "density": "cases/dem/density_P1.toml"}
COLOURS = {"size": "tab:blue", "density": "tab:red"}


def setting(record, key, default=None):
    for s in record["set"]:
        k, _, v = s.partition("=")
        if k == key:
            return float(v)
    return default


points = []
for path in sorted((ROOT / "dem_reference/campaign").glob("*.json")):
    record = json.loads(path.read_text())
    if "compare" not in record:
        continue
    c = record["compare"]
    points.append({
        "run": record["name"],
        "mixture": "size" if "size" in record["case"] else "density",
        "X": setting(record, "flow.overburden_lithostatic"),
        "gdot": setting(record, "flow.shear_rate"),
        "dem_yR_f": c["dem"]["yR_final"], "dem_yR_f_error": c["dem"]["yR_final_error"],
        "continuum_yR_f": c["continuum_case_C_D"]["yR_final"],
    })

curves = {}
for mixture, case in MIXTURES.items():
    proc = subprocess.run([segmix, "sweep", str(ROOT / case), "--key",
                           "flow.overburden_lithostatic", "--range", "0.5:20:25", "--log",
                           "--json"], capture_output=True, text=True, check=True)
    j = json.loads(proc.stdout)
    curves[mixture] = {"X": j["values"], "yR_f": j["yR_final"]}

fig, ax = plt.subplots(figsize=(6.4, 4.4))
for mixture, curve in curves.items():
    ax.plot(curve["X"], curve["yR_f"], color=COLOURS[mixture],
            label=f"continuum, manuscript closures ({mixture})")
for p in points:
    ax.errorbar(p["X"], p["dem_yR_f"], yerr=2 * p["dem_yR_f_error"], fmt="o",
                color=COLOURS[p["mixture"]], capsize=3)
    ax.plot(p["X"], p["continuum_yR_f"], "x", color=COLOURS[p["mixture"]])
    ax.annotate(f"gdot {p['gdot']:g}", (p["X"], p["dem_yR_f"]), textcoords="offset points",
                xytext=(6, -4), fontsize=8)
ax.plot([], [], "ko", label="DEM plateau (2 sigma)")
ax.plot([], [], "kx", label="continuum on the DEM's bed")
ax.set_xscale("log")
ax.set_xlabel("P / (rho_B g h)")
ax.set_ylabel("yR_f")
ax.set_ylim(0, 1)
ax.legend(fontsize=8, loc="lower left")
fig.tight_layout()
fig.savefig(out / "campaign_yR_f.png", dpi=130)
(out / "campaign_yR_f.json").write_text(json.dumps({"points": points, "curves": curves},
                                                   indent=1) + "\n")
print(f"wrote {out / 'campaign_yR_f.png'} ({len(points)} runs)")
