#!/usr/bin/env python3
"""The segregation prefactor each DEM run asks for, one run at a time (docs/validation.md,
"Summary"): with the manuscript's form of the closure,

    S = A P^(-1/2) times the mixture's factor (docs/model.md: A = A_s or A_d),
    D = C_D gdot d_bar^2, C_D fixed (default 0.040, the Table I runs' fit),

`segmix calibrate CASE --dem RUN.h5 --set model.C_D=C_D --fit S_prefactor --residuals yR_f`
finds the A whose steady profile on the run's own bed gives the run's plateau yR_f. If the
manuscript's closure held, every run would ask for the same A (its A_s = 0.26 for size, A_d =
0.081 for density, within the fit's error). How A_eff moves with the overburden X = P_top /
(rho_B g h) at one shear rate, and with gdot at one X, is what a closure has to reproduce; the
local exponents between neighbouring conditions (the fills of one condition pooled),

    n_eff = 1/2 - d ln A_eff / d ln P_mean   (at one gdot),
    alpha_eff = -d ln A_eff / d ln gdot      (at one X),

are printed under the table (P_mean = P_top + rho_B g h / 2, the model's mean pressure).

    effective_prefactor.py [--segmix EXE] [--C_D 0.040] [--set KEY=VALUE ...] [--json OUT.json]
                           CASE RUN.h5 [RUN.h5 ...]

`--set` passes a case key to every fit, e.g. the walls' damping of D that the calibrated size
closures carry (`--set model.D_wall_ratio=0.1 --set model.D_wall_length=0.004`), so that A_eff
is the prefactor in the same frame as those closures; the JSON records the keys, and the CTest
that recomputes a recorded table passes them again.

Each RUN.h5 is a `segmix dem` output; a run whose plateau is not detected takes its window
from dem_reference/campaign/NAME.json when that records one (`--window` of its compare command).
"""
import argparse
import json
import math
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import h5py

ROOT = Path(__file__).resolve().parent.parent


def run_conditions(path):
    """X, gdot, the mean pressure, the inertial number and the mixture of a run, from the case
    text and the measured bed stored in its HDF5 file."""
    with h5py.File(path, "r") as f:
        case = tomllib.loads(f.attrs["case"].decode() if isinstance(f.attrs["case"], bytes)
                             else f.attrs["case"])
        h, rho_b = float(f.attrs["height"]), float(f.attrs["rho_B"])
    flow, mix = case["flow"], case["mixture"]
    g = flow["gravity"]
    x = flow.get("overburden_lithostatic", 0.0)
    p_top = x * rho_b * g * h if x > 0 else flow.get("overburden", 0.0)
    p_mean = p_top + 0.5 * rho_b * g * h
    if mix["kind"] == "size":
        d_bar, rho = 0.5 * (mix["d_S"] + mix["d_L"]), mix["rho"]
    else:
        d_bar, rho = mix["d"], 0.5 * (mix["rho_L"] + mix["rho_H"])
    gdot = flow["shear_rate"]
    return {"X": x, "gdot": gdot, "P_mean": p_mean, "mixture": mix["kind"],
            "I": gdot * d_bar / math.sqrt(p_mean / rho)}


def recorded_window(path):
    record = ROOT / "dem_reference/campaign" / (Path(path).stem + ".json")
    if not record.exists():
        return None
    m = re.search(r"--window (\S+)", json.loads(record.read_text()).get("compare_command", ""))
    return m.group(1) if m else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--segmix", default=str(ROOT / "build/bin/segmix"))
    ap.add_argument("--C_D", type=float, default=0.040)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a case key for every fit (repeatable)")
    ap.add_argument("--json")
    ap.add_argument("case")
    ap.add_argument("runs", nargs="+")
    args = ap.parse_args()
    rows = []
    for run in args.runs:
        cond = run_conditions(run)
        cmd = [args.segmix, "calibrate", args.case, "--set", f"model.C_D={args.C_D}",
               *[x for kv in args.set for x in ("--set", kv)], "--dem", run,
               "--fit", "S_prefactor", "--residuals", "yR_f", "--json"]
        window = recorded_window(run)
        if window:
            cmd += ["--window", window]
        proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        if proc.returncode != 0:
            print(f"effective_prefactor.py: {run}: segmix calibrate exit {proc.returncode}: "
                  f"{proc.stderr.strip()}", file=sys.stderr)
            return proc.returncode
        out = json.loads(proc.stdout)
        const, dem = out["constants"][0], out["runs"][0]["dem"]
        rows.append({"run": Path(run).stem, "source": run, **cond, "yR_f": dem["yR_final"],
                     "yR_f_error": dem["yR_final_error"], "A_eff": const["value"],
                     "A_eff_error": const["error"], "key": const["key"]})
    rows.sort(key=lambda r: (r["gdot"], r["X"]))
    print(f"A_eff: the prefactor of S = A P^(-1/2) that gives each run's yR_f with C_D = {args.C_D}"
          + "".join(f", {kv}" for kv in args.set))
    print("| run | X | gdot (1/s) | I | DEM yR_f | A_eff |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| `{r['run']}` | {r['X']:g} | {r['gdot']:g} | {r['I']:.3f} | "
              f"{r['yR_f']:.3f} +- {r['yR_f_error']:.3f} | {r['A_eff']:.4f} +- {r['A_eff_error']:.4f} |")
    # the fills of one condition (same X and gdot) enter the exponents as one: the geometric
    # mean of their A_eff, so that the result does not depend on which fill is listed first
    conditions = {}
    for r in rows:
        conditions.setdefault((r["gdot"], r["X"]), []).append(r)
    cond = [{"gdot": g, "X": x,
             "A_eff": math.exp(sum(math.log(r["A_eff"]) for r in rs) / len(rs)),
             "P_mean": sum(r["P_mean"] for r in rs) / len(rs)}
            for (g, x), rs in sorted(conditions.items())]
    print("local exponents between neighbouring conditions (fills pooled: geometric mean of A_eff):")
    for a, b in zip(cond, cond[1:]):
        if a["gdot"] == b["gdot"]:
            n = 0.5 - math.log(b["A_eff"] / a["A_eff"]) / math.log(b["P_mean"] / a["P_mean"])
            print(f"  gdot {a['gdot']:g}, X {a['X']:g} -> {b['X']:g}: n_eff = {n:.2f}")
    by_x = {}
    for c in cond:
        by_x.setdefault(c["X"], []).append(c)
    for x, cs in sorted(by_x.items()):
        for a, b in zip(cs, cs[1:]):  # sorted by gdot above
            alpha = -math.log(b["A_eff"] / a["A_eff"]) / math.log(b["gdot"] / a["gdot"])
            print(f"  X {x:g}, gdot {a['gdot']:g} -> {b['gdot']:g}: alpha_eff = {alpha:.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps({"C_D": args.C_D, "case": args.case, "set": args.set,
                                               "runs": rows},
                                              indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
