#!/usr/bin/env python3
"""Regenerate cases/2d/<name>.expected.json: the summary each 2D case must reproduce.

Regression data with provenance (STYLE.md): the command, the commit, the date and the tolerance
are stored with the numbers, together with the physics bounds (hand-set, independent of the
stored numbers: they say what the case demonstrates). tests/numerics2d/test_cases_2d.cpp runs
every case and checks both. Regenerate only after a deliberate change of the numerics.

Usage: cases/2d/regen_expected.py [build/bin/segmix]
"""
import datetime
import json
import pathlib
import subprocess
import sys

here = pathlib.Path(__file__).resolve().parent
root = here.parent.parent
exe = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else root / "build/bin/segmix").resolve()
commit = subprocess.run(["git", "-C", str(root), "describe", "--always", "--dirty"],
                        capture_output=True, text=True, check=True).stdout.strip()
today = datetime.date.today().isoformat()

KEYS = ["yR_final", "c_min_final", "c_max_final", "x_contrast_final"]
TOLERANCE = 1e-5  # abs; rtol = 1e-6 runs differ by ~1e-8 between 1 and 2 ranks

# What each case must show, [lower, upper] bounds on summary keys.
PHYSICS = {
    # segregates: the large grains rise, yR well above 0 (1D E1 for the bed's mean c: ~0.8)
    "patch_low_overburden": {"yR_final": [0.6, 1.0], "x_contrast_final": [0.0, 1e-3]},
    # mixes: S = 0 above P_crit, the bed becomes uniform, yR stays 0 (symmetric patch)
    "patch_high_overburden": {"yR_final": [-1e-3, 1e-3], "c_max_final": [0.0, 0.53],
                              "c_min_final": [0.51, 1.0]},
    # lateral fill: shear removes the lateral contrast, segregation lifts the large grains
    "lateral_half": {"yR_final": [0.6, 1.0], "x_contrast_final": [0.0, 1e-3]},
}

for case in sorted(here.glob("*.toml")):
    args = [str(exe), "run", str(case.relative_to(root)), "--json"]
    out = subprocess.run(args, cwd=root, capture_output=True, text=True, check=True).stdout
    summary = json.loads(out)
    expected = {
        "command": "run",
        "generated_by": " ".join(["segmix"] + args[1:]),
        "commit": commit,
        "date": today,
        "tolerance_abs": TOLERANCE,
        "summary": {k: summary[k] for k in KEYS},
        "physics": PHYSICS[case.stem],
    }
    target = case.with_suffix(".expected.json")
    target.write_text(json.dumps(expected, indent=2) + "\n")
    print(f"{target.relative_to(root)}: {expected['summary']}")
