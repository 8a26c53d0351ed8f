"""The validation figures (docs/validation.md) come from one command on the shipped data:
`scripts/validation_figures.sh OUTDIR BUILD` is run into a fresh folder, and

  - every shipped comparison (the standard 60 s run, every campaign run with a recorded
    comparison) has its compare_NAME.png, which matplotlib reads back as an image of at least
    400 x 300 pixels, and its compare_NAME.json, whose DEM yR_f is the recorded one (1e-9);
  - campaign_yR_f.png reads back likewise, and campaign_yR_f.json holds one point per campaign
    run with a comparison, each with the recorded DEM yR_f, the pooled plateau of every
    condition with several fills (the mean of its fills' yR(t) means over the pooled window,
    1e-9), and every curve the figure draws;
    the manuscript's size curve (mean pressure) equals `segmix steady` of the size case at three
    of its overburdens (1e-9), and the power law's curve (size) and the smooth cut-off's
    (density) at gdot 25 equal `segmix steady` of the calibrated cases there;
  - stiffness_yR_f.png reads back, and stiffness_yR_f.json holds every condition run at more
    than one dem.collision_time, each point at its run's recorded yR_f or, for several fills,
    the pooled plateau campaign_yR_f.json draws, and the rigid-grain limit is the intercept of
    the weighted straight line through the points (numpy.polyfit, 1e-9);
  - diffusion_tableI.png reads back likewise (when Table I runs are finished), and
    diffusion_tableI.json holds one point per run, whose C_D is the run's own summary figure
    (1e-9), and the fitted C_D is the weighted mean of the points (1e-7);
  - closures_profiles.png, fig4_profiles.png and segregated_dem.png (when their runs are
    finished) read back, and
    the RMS difference each draws for the manuscript's closures is the run's recorded one;
  - holdout_errors.png reads back, and each calibrated closure of the figures, its fit run
    again from the command its case file records, gives that file's constants (1e-9), one
    held-out run per run of the fit, and the held-out mean |error| its .txt states.

    check_figures.py SEGMIX_EXE SOURCE_DIR
"""
import json
import re
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

import h5py
import matplotlib
import numpy

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402

exe, source = Path(sys.argv[1]), Path(sys.argv[2])
sys.path.insert(0, str(source / "scripts"))
from campaign_records import condition_of  # noqa: E402  (the figure scripts' pooling key)
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)


def steady_yR(case, *sets):
    args = [str(exe), "steady", str(source / case), "--json"]
    for s in sets:
        args += ["--set", s]
    return json.loads(subprocess.run(args, capture_output=True, text=True, check=True).stdout)[
        "yR_final"]


def image_ok(path):
    try:
        img = mpimg.imread(path)
    except Exception as e:  # noqa: BLE001 (any reader failure is the finding)
        return f"{path.name}: unreadable ({e})"
    return None if img.shape[0] >= 300 and img.shape[1] >= 400 else f"{path.name}: {img.shape}"


with tempfile.TemporaryDirectory() as tmp:
    out = Path(tmp) / "figures"
    proc = subprocess.run(["bash", str(source / "scripts/validation_figures.sh"), str(out),
                           str(exe.parent.parent)], capture_output=True, text=True)
    if proc.returncode != 0:
        print(proc.stdout, proc.stderr)
        sys.exit(f"validation_figures.sh exit {proc.returncode}")
    records = {}
    for path in sorted((source / "dem_reference/campaign").glob("*.json")):
        r = json.loads(path.read_text())
        if "compare" in r:
            records[r["name"]] = r
    for name in ["standard_size_P1_60s", *records]:
        err = image_ok(out / f"compare_{name}.png")
        check(err is None, err)
        j = json.loads((out / f"compare_{name}.json").read_text())
        if name in records:
            want = records[name]["compare"]["dem"]["yR_final"]
            check(abs(j["dem"]["yR_final"] - want) <= 1e-9 * abs(want),
                  f"{name}: yR_f {j['dem']['yR_final']} against recorded {want}")
    err = image_ok(out / "campaign_yR_f.png")
    check(err is None, err)
    drawn = json.loads((out / "campaign_yR_f.json").read_text())
    check(len(drawn["points"]) == len(records),
          f"{len(drawn['points'])} points for {len(records)} campaign runs")
    for p in drawn["points"]:
        want = records[p["run"]]["compare"]["dem"]["yR_final"]
        check(p["dem_yR_f"] == want, f"point {p['run']}: {p['dem_yR_f']} against {want}")
    # the fills of one condition (runs differing only in dem.seed) are pooled: every such group
    # of campaign runs is drawn, each fill at its recorded plateau, and the pooled plateau is the
    # mean of the fills' yR(t) means over the pooled window (its start to each fill's end; a
    # fill's own recorded plateau may start later, where its own yR(t) has settled)
    groups = {}
    for p in drawn["points"]:
        groups.setdefault(p["condition"], []).append(p["dem_yR_f"])
    pooled = {q["condition"]: q for q in drawn["conditions"]}
    for key, fills in groups.items():
        if len(fills) < 2:
            continue
        q = pooled.get(key)
        check(q is not None, f"the {len(fills)} fills of {key} are not pooled")
        if q is not None:
            means = []  # each fill's yR(t) over the pooled window
            # (fill_yR_f also holds the fills kept outside the campaign folder)
            for h5, value, end in zip(q["fills"], q["fill_yR_f"], q["window_ends"]):
                run = Path(h5).stem
                if h5.startswith("dem_reference/campaign/"):
                    want = records[run]["compare"]["dem"]["yR_final"]
                    check(value == want, f"{key}: fill {run} drawn at {value}, recorded {want}")
                with h5py.File(source / h5, "r") as f:
                    t, yR = f["series/t"][:], f["series/yR"][:]
                inside = (t >= q["window_start"]) & (t <= end)
                means.append(float(yR[inside].mean()))
            pooled_mean = sum(means) / len(means)
            check(abs(q["dem_yR_f"] - pooled_mean) <= 1e-9 * pooled_mean and
                  q["dem_yR_f_error"] > 0.0,
                  f"{key}: pooled {q['dem_yR_f']} +- {q['dem_yR_f_error']}, the mean of its "
                  f"fills over the pooled window {pooled_mean} ({means})")
    # the plateau against the contact stiffness: every condition with runs at more than one
    # collision time, its points the recorded plateaus, its rigid limit the fit's intercept
    stiffness_levels = {}
    for r in records.values():
        rest = condition_of(r, also_ignore=("dem.collision_time",))
        stiffness_levels.setdefault(rest, set()).add(
            next((s for s in r["set"] if s.startswith("dem.collision_time=")), "default"))
    varied = sum(1 for levels in stiffness_levels.values() if len(levels) > 1)
    err = image_ok(out / "stiffness_yR_f.png")
    check(err is None, err)
    stiff = json.loads((out / "stiffness_yR_f.json").read_text())
    check(len(stiff) == varied, f"{len(stiff)} stiffness conditions for {varied} in the campaign")
    for label, d in stiff.items():
        for p in d["points"]:
            want = (records[p["runs"][0]]["compare"]["dem"]["yR_final"] if len(p["runs"]) == 1
                    else pooled[condition_of(records[p["runs"][0]])]["dem_yR_f"])
            check(p["yR_f"] == want, f"stiffness {label}: {p['runs']} at {p['yR_f']}, {want}")
        xs = [p["mean_relative_overlap"] for p in d["points"]]
        ys = [p["yR_f"] for p in d["points"]]
        ws = [1.0 / p["yR_f_error"] for p in d["points"]]
        intercept = float(numpy.polyfit(xs, ys, 1, w=ws)[1])
        got = d["fit"]["rigid_yR_f"]
        check(abs(got - intercept) <= 1e-9 * abs(intercept),
              f"stiffness {label}: rigid limit {got} against the weighted line's {intercept}")
    curves = drawn["curves"]
    for key in ("size: manuscript, mean P", "size: manuscript, local P",
                "size: manuscript, P_crit = 20", "density: manuscript, mean P",
                "density: manuscript, local P", "density: manuscript, P_crit = 20",
                "size: calibrated, gdot 25", "size: calibrated, gdot 10",
                "density: calibrated, gdot 25"):
        check(key in curves and len(curves[key]["X"]) == 25, f"curve {key!r} missing or short")
    for k in (0, 12, 24):
        X = curves["size: manuscript, mean P"]["X"][k]
        got = curves["size: manuscript, mean P"]["yR_f"][k]
        want = steady_yR("cases/dem/standard_size_P1.toml", f"flow.overburden_lithostatic={X!r}")
        check(abs(got - want) <= 1e-9, f"manuscript curve at X = {X}: {got} against {want}")
        for mixture in ("size", "density"):  # the calibrated closures the figure names
            got = curves[f"{mixture}: calibrated, gdot 25"]["yR_f"][k]
            want = steady_yR(drawn["closures"][mixture], "flow.shear_rate=25",
                             f"flow.overburden_lithostatic={X!r}")
            check(abs(got - want) <= 1e-9,
                  f"calibrated {mixture} curve at X = {X}: {got} against {want}")
    # D_z of the Table I runs: one point per finished run, its C_D the DEM's own summary
    # figure, and the fitted C_D the weighted mean of the points (weights 1 / sigma_i^2)
    table = sorted((source / "dem_reference/campaign").glob("tableI_*.h5"))
    if table:
        err = image_ok(out / "diffusion_tableI.png")
        check(err is None, err)
        drawn = json.loads((out / "diffusion_tableI.json").read_text())
        check(len(drawn["points"]) == len(table),
              f"{len(drawn['points'])} D_z points for {len(table)} Table I runs")
        sw = swc = 0.0
        for p in drawn["points"]:
            summary = json.loads((source / "dem_reference/campaign" / f"{p['run']}.json")
                                 .read_text())["summary"]
            check(abs(p["C_D"] - summary["C_D"]) <= 1e-9 * summary["C_D"],
                  f"{p['run']}: C_D {p['C_D']} against the run's {summary['C_D']}")
            w = p["C_D_error"] ** -2
            sw, swc = sw + w, swc + w * p["C_D"]
        fit = drawn["fit_all"]["C_D"]
        check(abs(fit - swc / sw) <= 1e-7 * fit, f"fitted C_D {fit} against {swc / sw}")
    # The closures' figures: each RMS difference from the DEM of the manuscript's closures is
    # the one the run's recorded comparison gives (profile_rms, yR_t_rms)
    # (the standard run is no campaign run: its comparison is the one this script just wrote)
    for figure, rms_key, record_key in (("closures_profiles", "manuscript_rms", "profile_rms"),
                                        ("fig4_profiles", "manuscript_rms", "profile_rms"),
                                        ("segregated_dem", "manuscript_rms", "yR_t_rms")):
        path = out / f"{figure}.json"
        if not path.exists():
            continue
        err = image_ok(out / f"{figure}.png")
        check(err is None, err)
        for name, d in json.loads(path.read_text()).items():
            compared = records[name]["compare"] if name in records else json.loads(
                (out / f"compare_{name}.json").read_text())
            want = compared["continuum_case_C_D"][record_key]
            check(abs(d[rms_key] - want) <= 1e-9 * abs(want),
                  f"{figure} {name}: RMS {d[rms_key]} against the recorded {want}")
    # The calibrated closures held out: each fit, run again from the command its case file
    # records, gives the constants of that file (1e-9) and the held-out mean |error| its .txt
    # states (to the 0.01 % printed), with one held-out run per '# run:' of its header.
    err = image_ok(out / "holdout_errors.png")
    check(err is None, err)
    for mixture, d in json.loads((out / "holdout_errors.json").read_text()).items():
        case_file = source / d["file"]
        text = case_file.read_text()
        model = tomllib.loads(text)["model"]
        for c in d["constants"]:
            want = model[c["key"].split(".", 1)[1]]
            check(abs(c["value"] - want) <= 1e-9 * abs(want),
                  f"{mixture}: {c['key']} {c['value']} refitted, {want} in {d['file']}")
        runs = sum(1 for line in text.splitlines() if line.startswith("#   run: "))
        check(len(d["holdout"]["runs"]) == runs,
              f"{mixture}: {len(d['holdout']['runs'])} held out of {runs} runs")
        stated = re.search(r"mean \|error\| ([0-9.]+) \+- ([0-9.]+) %",
                           case_file.with_suffix(".txt").read_text())
        check(stated is not None, f"{mixture}: no held-out mean |error| in its .txt")
        if stated:
            got = 100.0 * d["holdout"]["mean_absolute_relative_error"]
            check(abs(got - float(stated.group(1))) <= 0.005 + 1e-9,
                  f"{mixture}: held out {got:.4f} %, its .txt states {stated.group(1)} %")
    print(f"{len(records) + 1} comparison figures, the campaign figure, {len(table)} D_z "
          "points, the closures' figures and their held-out errors checked")

for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
