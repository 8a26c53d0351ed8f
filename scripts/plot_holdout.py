#!/usr/bin/python3
"""The calibrated closures held out of their own fit, condition by condition (docs/validation.md,
"The calibrated closures"): for each closure the figures draw (scripts/calibrated_closures.py),
its fit is run again from the stored DEM data with the command recorded in its case file's
header (`# command: segmix calibrate ...`, without its `-o`, with `--json`), and the figure
draws each condition's held-out relative error

    e_k = yR_f,k(theta_-k) / yR_f,k^DEM - 1   (theta_-k: the constants fitted without run k)

with its error bar (the DEM's error and the prediction's, propagated), against the goal of
docs/validation.md (|e| under 3 % for size, 10 % for density, on average) and the mean |e|.

    scripts/plot_holdout.py OUTDIR [SEGMIX]

Writes holdout_errors.png and holdout_errors.json (per closure: the file, the command run, the
fitted constants, chi^2 and dof, and the hold-out as `segmix calibrate --json` gives it), which
tests/compare/check_figures.py holds to the constants and the held-out figures the case files
and their .txt record. Needs Debian's python3-matplotlib.
"""
import json
import shlex
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from calibrated_closures import CLOSURES  # noqa: E402  (scripts/, this script's folder)

ROOT = Path(__file__).resolve().parent.parent
GOALS = {"size": 0.03, "density": 0.10}  # mean |yR_f error| held out (docs/validation.md)


def recorded_command(case_file):
    """The `segmix calibrate` arguments in the case file's header, without `-o FILE`."""
    for line in case_file.read_text().splitlines():
        if line.startswith("# command: segmix "):
            words = shlex.split(line[len("# command: segmix "):])
            break
    else:
        sys.exit(f"plot_holdout.py: {case_file}: no '# command: segmix calibrate' line")
    if words[:1] != ["calibrate"] or "--holdout" not in words:
        sys.exit(f"plot_holdout.py: {case_file}: the recorded command is no calibrate with "
                 "--holdout")
    for flag in ("-o", "--output"):  # the fit's own output file, which exists: not rewritten
        if flag in words:
            k = words.index(flag)
            del words[k:k + 2]
    return words


def label(source):
    """A condition's label: the first fill's stem, and how many fills are pooled."""
    fills = source.split("+")
    stem = Path(fills[0]).stem.replace("_seed1", "")
    if stem.startswith("standard_size_P1"):  # the manuscript's Fig. 4 condition, 60 s
        stem = f"size_X1_g5 ({stem})"
    return stem + (f" ({len(fills)} fills)" if len(fills) > 1 else "")


def main():
    out = Path(sys.argv[1])
    segmix = sys.argv[2] if len(sys.argv) > 2 else str(ROOT / "build/bin/segmix")
    out.mkdir(parents=True, exist_ok=True)
    drawn = {}
    fig, axes = plt.subplots(1, len(CLOSURES), figsize=(12, 5.5))
    for ax, (mixture, (path, title)) in zip(axes, CLOSURES.items()):
        args = recorded_command(ROOT / path)
        proc = subprocess.run([segmix, *args, "--json"], cwd=ROOT, capture_output=True,
                              text=True)
        if proc.returncode != 0:
            sys.exit(f"plot_holdout.py: {path}: segmix exit {proc.returncode}: "
                     f"{proc.stderr.strip()}")
        fit = json.loads(proc.stdout)
        hold = fit["holdout"]
        drawn[mixture] = {"file": path, "command": "segmix " + shlex.join(args),
                          "constants": fit["constants"], "chi2": fit["chi2"],
                          "dof": fit["dof"], "holdout": hold}
        runs = hold["runs"]
        e = [100.0 * r["relative_error"] for r in runs]
        s = [100.0 * r["relative_error_error"] for r in runs]
        y = range(len(runs))
        goal = 100.0 * GOALS[mixture]
        ax.axvspan(-goal, goal, color="0.9", label=f"+-{goal:.0f} % (the goal, on average)")
        ax.axvline(0.0, color="0.5", lw=0.8)
        ax.errorbar(e, y, xerr=[2.0 * v for v in s], fmt="o", color="C0" if mixture == "size"
                    else "C3", capsize=3, label="held out (2 standard errors)")
        ax.set_yticks(list(y), [label(r["source"]) for r in runs], fontsize=8)
        ax.invert_yaxis()
        m, me = (100.0 * hold["mean_absolute_relative_error"],
                 100.0 * hold["mean_absolute_relative_error_error"])
        ax.set_title(f"{mixture}: {title}\nmean |error| held out {m:.2f} +- {me:.2f} %",
                     fontsize=9)
        ax.set_xlabel("yR_f, calibrated model / DEM - 1 (%)")
        ax.legend(fontsize=7, loc="upper left")  # (the conditions listed last sit low right)
    fig.tight_layout()
    fig.savefig(out / "holdout_errors.png", dpi=120)
    (out / "holdout_errors.json").write_text(json.dumps(drawn, indent=1) + "\n")
    print(f"wrote {out}/holdout_errors.{{png,json}}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
