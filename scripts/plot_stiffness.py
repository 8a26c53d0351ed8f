#!/usr/bin/python3
"""The DEM's plateau yR_f against the contact stiffness, and its rigid-grain limit.

The linear spring of the manuscript's contact law has stiffness k_n = m_eff [(pi/t_c)^2 +
gamma_n^2] with gamma_n = -ln(e)/t_c (docs/dem.md section 1), so at a given pressure the mean
overlap delta ~ P d / k_n scales as t_c^2 (the step dt = t_c / 40 follows t_c). A closure in P and gdot alone describes rigid grains; the DEM answers for
grains as soft as its t_c. For every condition of the campaign run at more than one
`dem.collision_time` (runs that differ only in it and in dem.seed), this script draws yR_f
against the mean relative overlap <delta / min(r_i, r_j)> of the contacts in each run's last
checkpoint and fits, weighted by 1 / sigma^2,

    yR_f = a + b <delta/r>,

whose intercept a (at delta -> 0) is the rigid-grain plateau, with its standard error from the
fit's covariance; with three or more stiffnesses the fit's chi^2 says whether the trend is
linear in the overlap. A condition with several fills at one stiffness enters at its pooled
plateau (campaign_yR_f.json, written by scripts/plot_campaign.py, which must run first) and at
the mean overlap of its fills; a stiffness run with one fill enters with the larger of its own
error and the standard deviation s between the fills of a level that has several (the largest
such, if several levels have several; a fill's own block error leaves out where another fill's
plateau would lie), a level of n fills with the larger of its pooled error and s / sqrt(n).

    scripts/plot_stiffness.py OUTDIR

Writes OUTDIR/stiffness_yR_f.{png,json}. Needs Debian's python3-matplotlib, -h5py, -numpy.
"""
import json
import sys
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))
from campaign_records import CAMPAIGN, compared_records, condition_of, setting  # noqa: E402
from contact_overlaps import relative_overlaps  # noqa: E402

DEFAULT_COLLISION_TIME = 1.25e-4  # s, dem.collision_time's default (docs/cases.md)


def fit_line(x, y, sigma):
    """Weighted least squares y = a + b x; (a, b), their covariance and chi^2."""
    w = 1.0 / np.asarray(sigma) ** 2
    design = np.column_stack([np.ones_like(x), x])
    cov = np.linalg.inv(design.T @ (w[:, None] * design))
    a, b = cov @ (design.T @ (w * y))
    chi2 = float(np.sum(w * (y - a - b * x) ** 2))
    return float(a), float(b), cov, chi2


def main(out):
    drawn = json.loads((out / "campaign_yR_f.json").read_text())
    records = compared_records()
    pooled = {q["condition"]: q for q in drawn["conditions"]}
    # group the runs: the condition without its stiffness and fill
    groups = {}
    for name, r in records.items():
        key = condition_of(r, also_ignore=("dem.collision_time",))
        t_c = setting(r, "dem.collision_time", DEFAULT_COLLISION_TIME)
        groups.setdefault(key, {}).setdefault(t_c, []).append(name)
    result = {}
    for key, levels in sorted(groups.items()):
        if len(levels) < 2:
            continue
        first = records[next(iter(levels.values()))[0]]
        label = (f"X = {setting(first, 'flow.overburden_lithostatic'):g}, "
                 f"gdot = {setting(first, 'flow.shear_rate', 25.0):g} 1/s")
        # the scatter between fills of one stiffness, where a level has several: one fill's
        # own block error (a few 0.001) leaves out how far another fill's plateau would lie
        fill_sd = max((float(np.std(pooled[condition_of(records[n[0]])]["fill_yR_f"], ddof=1))
                       for n in levels.values() if len(n) > 1), default=None)  # None: no level has several
        points = []
        for t_c, names in sorted(levels.items(), reverse=True):
            overlaps = [float(relative_overlaps(CAMPAIGN / f"{n}.ckpt").mean()) for n in names]
            if len(names) == 1:
                c = records[names[0]]["compare"]["dem"]
                yR, own = c["yR_final"], c["yR_final_error"]
                err = own if fill_sd is None else max(own, fill_sd)
            else:  # several fills: their pooled plateau (plot_campaign.py), whose error is at
                # least the fill scatter over sqrt(fills): two fills that happen to agree (X =
                # 20, twice the stiffness: 0.243, 0.245) say little of where a third would lie
                q = pooled[condition_of(records[names[0]])]
                yR, own = q["dem_yR_f"], q["dem_yR_f_error"]
                err = max(own, fill_sd / np.sqrt(len(names)))
            points.append({"collision_time": t_c,
                           "stiffness_ratio": (DEFAULT_COLLISION_TIME / t_c) ** 2, "runs": names,
                           "mean_relative_overlap": float(np.mean(overlaps)), "yR_f": yR,
                           "yR_f_error_own": own, "yR_f_error": err})
        x = np.array([p["mean_relative_overlap"] for p in points])
        y = np.array([p["yR_f"] for p in points])
        s = np.array([p["yR_f_error"] for p in points])
        a, b, cov, chi2 = fit_line(x, y, s)
        nominal = next((p for p in points if p["collision_time"] == DEFAULT_COLLISION_TIME), None)
        result[label] = {
            "condition": key, "points": points, "fill_scatter": fill_sd,
            "fit": {"rigid_yR_f": a, "rigid_yR_f_error": float(np.sqrt(cov[0, 0])),
                    "slope": b, "slope_error": float(np.sqrt(cov[1, 1])), "chi2": chi2,
                    "dof": len(points) - 2,
                    "nominal_over_rigid": nominal["yR_f"] / a if nominal and a != 0 else None}}
    (out / "stiffness_yR_f.json").write_text(json.dumps(result, indent=1) + "\n")

    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for k, (label, d) in enumerate(result.items()):
        colour = f"C{k}"
        x = [p["mean_relative_overlap"] for p in d["points"]]
        ax.errorbar(x, [p["yR_f"] for p in d["points"]],
                    yerr=[2 * p["yR_f_error"] for p in d["points"]], fmt="o", color=colour,
                    capsize=3, label=f"DEM, {label}")
        f = d["fit"]
        xs = np.linspace(0.0, 1.05 * max(x), 50)
        ax.plot(xs, f["rigid_yR_f"] + f["slope"] * xs, "--", color=colour,
                label=f"fit, rigid limit {f['rigid_yR_f']:.3f} +- {f['rigid_yR_f_error']:.3f}")
        for p in d["points"]:
            ax.annotate(f"k x {p['stiffness_ratio']:.2g}", (p["mean_relative_overlap"], p["yR_f"]),
                        textcoords="offset points", xytext=(6, 4), fontsize=8)
    ax.set_xlim(left=0.0)
    ax.set_xlabel("mean overlap of the contacts, <delta / min(r_i, r_j)>")
    ax.set_ylabel("DEM plateau yR_f (2 sigma)")
    ax.set_title("The DEM's plateau against the contact stiffness (size mixture)", fontsize=10)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(out / "stiffness_yR_f.png", dpi=120)
    print(f"wrote {out / 'stiffness_yR_f.png'} and .json ({len(result)} conditions)")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(Path(sys.argv[1])))
