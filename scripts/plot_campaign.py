#!/usr/bin/python3
"""The reference campaign against the continuum (docs/validation.md), two panels:

  yR_f against P / (rho_B g h): the DEM's plateau yR_f of every finished run
  (dem_reference/campaign/NAME.json, with 2 standard errors; the fills of one condition, runs
  that differ only in dem.seed, as small dots, with their pooled plateau from `segmix compare
  --dem FILL.h5 ...`: its error the larger of the fills' scatter and their own; a fill run
  twice, the longer run), the
  continuum's steady yR_f on
  each run's bed (the comparison recorded with it), and continuum curves over the overburden
  range (`segmix sweep` of each mixture's case): the manuscript's closures with the mean
  pressure, with the local pressure, and with its cut-off P_crit = 20 rho_B g h (mean
  pressure); for the size mixture the calibrated power law (SIZE_CLOSURE below) at
  gdot = 25 and 10 1/s (the manuscript's model does not depend on gdot; the power law does);
  for the density mixture the calibrated smooth cut-off (DENSITY_CLOSURE) at gdot = 25;
  C_D against P / (rho_B g h): each run's C_D from D_z (spanwise, the manuscript's) and C_D_y
  from D_y (across the flow), with the manuscript's 0.042 and the power law's fitted C_D.

    scripts/plot_campaign.py OUTDIR [SEGMIX]

Writes OUTDIR/campaign_yR_f.png, OUTDIR/campaign_yR_f.json (the numbers drawn) and
OUTDIR/campaign_yR_f.md (the summary table of docs/validation.md: the manuscript's model against
the DEM at gdot = 25). Needs Debian's python3-matplotlib.
"""
import json
import re
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from calibrated_closures import CLOSURES  # noqa: E402  (scripts/, this script's folder)
from campaign_records import compared_records, condition_of, setting  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
out = Path(sys.argv[1])
segmix = sys.argv[2] if len(sys.argv) > 2 else str(ROOT / "build/bin/segmix")
out.mkdir(parents=True, exist_ok=True)

MIXTURES = {"size": "cases/dem/standard_size_P1.toml", "density": "cases/dem/density_P1.toml"}
# the calibrated closures drawn (dem_reference/calibrated/README.md)
SIZE_CLOSURE, SIZE_LABEL = CLOSURES["size"]
DENSITY_CLOSURE, DENSITY_LABEL = CLOSURES["density"]
COLOURS = {"size": "tab:blue", "density": "tab:red"}


# Fills kept outside the campaign folder (dem_reference/seeds/README.md), by the campaign run
# whose condition they share.
EXTRA_FILLS = {"size_X1_g25": ["dem_reference/seeds/size_X1_g25_seed2.h5"]}

points = []
for record in compared_records().values():
    c = record["compare"]
    points.append({
        "run": record["name"],
        "mixture": "size" if "size" in record["case"] else "density",
        "X": setting(record, "flow.overburden_lithostatic"),
        "gdot": setting(record, "flow.shear_rate"),
        "variant": any(s.startswith(("flow.height", "flow.length", "dem.", "initial."))
                       and not s.startswith(("dem.checkpoint", "dem.max_overlap", "dem.seed"))
                       for s in record["set"]),
        "condition": condition_of(record), "seed": record.get("seed") or 1,
        "t_end": record.get("t_end") or record["summary"].get("t_end", 0.0),
        "h5": f"dem_reference/campaign/{record['name']}.h5", "case": record["case"],
        "set": record["set"],
        # a window the campaign recorded for the run (a capped run's second half, or one
        # whose yR rises within one sample): its pooled condition takes it too
        "window": next(iter(re.findall(r"--window (\S+)", record.get("compare_command", ""))),
                       None),
        "dem_yR_f": c["dem"]["yR_final"], "dem_yR_f_error": c["dem"]["yR_final_error"],
        "continuum_yR_f": c["continuum_case_C_D"]["yR_final"],
        "relative_error": c["continuum_case_C_D"]["yR_final_relative_error"],
        "tau_ratio": c["continuum_case_C_D"]["tau_ratio_dem_over_continuum"],
        "C_D": c["dem"]["C_D"], "C_D_error": c["dem"]["C_D_error"],
        "C_D_y": c["dem"].get("C_D_y"), "C_D_y_error": c["dem"].get("C_D_y_error"),
    })


# The conditions with several fills: their pooled plateau (segmix compare, seeds pooled).
conditions = []
for key in sorted({p["condition"] for p in points}):
    # one fill run twice (seed 1 of X = 1, rerun longer): the longer run stands for it
    fills = {}
    for p in sorted((p for p in points if p["condition"] == key), key=lambda p: p["t_end"]):
        fills[p["seed"]] = p
    fills = sorted(fills.values(), key=lambda p: p["seed"])
    files = [p["h5"] for p in fills]
    for p in points:
        if p["condition"] == key:
            files += EXTRA_FILLS.get(p["run"], [])
    if len(files) < 2:
        continue
    first = fills[0]
    args = [segmix, "compare", first["case"]]
    for item in first["set"]:
        args += ["--set", item]
    windows = {p["window"] for p in fills if p["window"]}
    if windows:
        args += ["--window", windows.pop()]

    def compared(*dem):
        return json.loads(subprocess.run(args + ["--dem", *dem, "--json"], cwd=ROOT,
                                         capture_output=True, text=True, check=True).stdout)
    whole = compared(*files)
    j = whole["dem"]
    each = ([p["dem_yR_f"] for p in fills] +
            [compared(f)["dem"]["yR_final"] for f in files[len(fills):]])
    conditions.append({"condition": key, "mixture": first["mixture"], "X": first["X"],
                       "gdot": first["gdot"], "fills": files, "fill_yR_f": each,
                       "dem_yR_f": j["yR_final"], "dem_yR_f_error": j["yR_final_error"],
                       "window_start": j["window"][0],
                       # (compare gives the ends for fills of unequal length only)
                       "window_ends": whole.get("window_ends", [j["window"][1]] * len(files)),
                       "continuum_yR_f": whole["continuum_case_C_D"]["yR_final"],
                       "relative_error": whole["continuum_case_C_D"]["yR_final_relative_error"],
                       "tau_ratio": whole["continuum_case_C_D"]["tau_ratio_dem_over_continuum"]})
    for p in points:
        if p["condition"] == key:
            p["pooled"] = True


def sweep(case, *sets):
    args = [segmix, "sweep", str(ROOT / case), "--key", "flow.overburden_lithostatic",
            "--range", "0.5:20:25", "--log", "--json"]
    for s in sets:
        args += ["--set", s]
    j = json.loads(subprocess.run(args, capture_output=True, text=True, check=True).stdout)
    return {"X": j["values"], "yR_f": j["yR_final"]}


# (label, mixture, case, --set overrides, line style)
CURVES = [
    ("manuscript, mean P", "size", MIXTURES["size"], [], "-"),
    ("manuscript, local P", "size", MIXTURES["size"], ["model.pressure=local"], "--"),
    ("manuscript, P_crit = 20", "size", MIXTURES["size"], ["model.p_crit_lithostatic=20"], ":"),
    ("manuscript, mean P", "density", MIXTURES["density"], [], "-"),
    ("manuscript, local P", "density", MIXTURES["density"], ["model.pressure=local"], "--"),
    ("manuscript, P_crit = 20", "density", MIXTURES["density"],
     ["model.p_crit_lithostatic=20"], ":"),
    ("calibrated, gdot 25", "size", SIZE_CLOSURE, ["flow.shear_rate=25"], "-."),
    ("calibrated, gdot 10", "size", SIZE_CLOSURE, ["flow.shear_rate=10"], (0, (1, 3))),
    ("calibrated, gdot 25", "density", DENSITY_CLOSURE, ["flow.shear_rate=25"], "-."),
]
curves = {}
for label, mixture, case, sets, _ in CURVES:
    curves[f"{mixture}: {label}"] = sweep(case, *sets)

# (the yR_f legend in a row of its own below the axes: inside, it hid the high-pressure points)
fig = plt.figure(figsize=(11.5, 6.4))
grid = fig.add_gridspec(2, 2, height_ratios=[4.6, 1.4])
ax, ax2 = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])
legend_ax = fig.add_subplot(grid[1, :])
for label, mixture, _, _, style in CURVES:
    curve = curves[f"{mixture}: {label}"]
    name = {"size": SIZE_LABEL, "density": DENSITY_LABEL}[mixture] if "calibrated" in label else ""
    ax.plot(curve["X"], curve["yR_f"], color=COLOURS[mixture], linestyle=style, linewidth=1.2,
            label=f"{mixture}: {label}" + (f" ({name})" if name else ""))
for p in points:
    if p.get("pooled"):  # one fill of several: a dot; the condition is drawn below
        ax.plot(p["X"], p["dem_yR_f"], ".", color=COLOURS[p["mixture"]], markersize=4)
    else:
        ax.errorbar(p["X"], p["dem_yR_f"], yerr=2 * p["dem_yR_f_error"],
                    fmt="s" if p["variant"] else "o", mfc="none" if p["variant"] else None,
                    color=COLOURS[p["mixture"]], capsize=3)
        ax.annotate(f"gdot {p['gdot']:g}", (p["X"], p["dem_yR_f"]), textcoords="offset points",
                    xytext=(6, -4), fontsize=8)
    ax.plot(p["X"], p["continuum_yR_f"], "x", color=COLOURS[p["mixture"]])
for q in conditions:
    ax.errorbar(q["X"], q["dem_yR_f"], yerr=2 * q["dem_yR_f_error"], fmt="D",
                color=COLOURS[q["mixture"]], capsize=3, markersize=5)
    ax.annotate(f"gdot {q['gdot']:g}, {len(q['fills'])} fills", (q["X"], q["dem_yR_f"]),
                textcoords="offset points", xytext=(6, -4), fontsize=8)
ax.plot([], [], "ko", label="DEM plateau (2 sigma)")
ax.plot([], [], "kD", label="DEM, fills of one condition pooled (2 sigma)")
ax.plot([], [], "k.", label="DEM, one of those fills")
ax.plot([], [], "ks", mfc="none", label="DEM, a control (other bed, walls or gain)")
ax.plot([], [], "kx", label="manuscript's continuum on the DEM's bed")
ax.set_xscale("log")
ax.set_xlabel("P / (rho_B g h)")
ax.set_ylabel("yR_f")
ax.set_ylim(0, 1)
legend_ax.axis("off")
legend_ax.legend(*ax.get_legend_handles_labels(), fontsize=6.5, loc="upper center", ncol=2)
# C_D from D_z and D_y
for p in points:
    colour = COLOURS[p["mixture"]]
    ax2.errorbar(p["X"], p["C_D"], yerr=2 * p["C_D_error"], fmt="o", color=colour, capsize=3)
    if p["C_D_y"] is not None:
        ax2.errorbar(p["X"], p["C_D_y"], yerr=2 * p["C_D_y_error"], fmt="^", color=colour,
                     capsize=3)
ax2.axhline(0.042, color="k", linewidth=1, label="manuscript C_D = 0.042")
fitted = [line for line in (ROOT / SIZE_CLOSURE).read_text().splitlines()
          if line.startswith("C_D = ")]
if fitted:
    ax2.axhline(float(fitted[0].split("=")[1]), color=COLOURS["size"], linestyle="-.",
                linewidth=1, label="the calibrated size closure's C_D")
ax2.plot([], [], "ko", label="C_D = D_z / (gdot d_bar^2), spanwise (2 sigma)")
ax2.plot([], [], "k^", label="C_D_y = D_y / (gdot d_bar^2), across the flow")
ax2.set_xscale("log")
ax2.set_xlabel("P / (rho_B g h)")
ax2.set_ylabel("C_D")
ax2.set_ylim(0, 0.1)
ax2.legend(fontsize=6.5, loc="upper left")
fig.tight_layout()
fig.savefig(out / "campaign_yR_f.png", dpi=130)
(out / "campaign_yR_f.json").write_text(json.dumps(
    {"points": points, "conditions": conditions, "curves": curves,
     "closures": {"size": SIZE_CLOSURE, "density": DENSITY_CLOSURE}}, indent=1) + "\n")


def summary_table():
    """The manuscript's model against the DEM at gdot = 25 on the standard bed (no control),
    a column per overburden: a condition with several fills by its pooled plateau."""
    rows = {}
    for p in points:
        if p["gdot"] == 25.0 and not p["variant"] and not p.get("pooled"):
            rows[(p["mixture"], p["X"])] = (p, 1)
    for q in conditions:
        if q["gdot"] == 25.0:
            rows[(q["mixture"], q["X"])] = (q, len(q["fills"]))
    xs = sorted({x for (_, x) in rows})
    lines = ["| `P / (rho_B g h)` | " + " | ".join(f"{x:g}" for x in xs) + " |",
             "|---|" + "---|" * len(xs)]
    for mixture in ("size", "density"):
        def cell(x, f):
            if (mixture, x) not in rows:
                return ""
            r, n = rows[(mixture, x)]
            return f(r, n)
        lines.append(f"| {mixture}: DEM `yR_f` | " + " | ".join(cell(x, lambda r, n: (
            f"{r['dem_yR_f']:.3f} +- {r['dem_yR_f_error']:.3f}" + (f" ({n} fills)" if n > 1 else "")))
            for x in xs) + " |")
        lines.append(f"| {mixture}: manuscript's model | " + " | ".join(cell(x, lambda r, n: (
            f"{100 * r['relative_error']:+.1f} %")) for x in xs) + " |")
        lines.append(f"| {mixture}: `tau_DEM / tau_continuum` | " + " | ".join(cell(x, lambda r, n: (
            f"{r['tau_ratio']:.2f}")) for x in xs) + " |")
    return "\n".join(lines) + "\n"


(out / "campaign_yR_f.md").write_text(
    "The manuscript's model (the case's closures, mean pressure, on each DEM bed) against the\n"
    "DEM at gdot = 25 1/s, written by scripts/plot_campaign.py from the recorded comparisons\n"
    "(a condition with several fills: `segmix compare --dem` over them).\n\n" + summary_table())
print(f"wrote {out / 'campaign_yR_f.png'} ({len(points)} runs)")
