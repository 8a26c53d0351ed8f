#!/usr/bin/env python3
"""Regenerate cases/<name>.expected.json: the summary each shipped case must reproduce.

Regression data with provenance (STYLE.md): the command, the commit, the date and the tolerance
are stored with the numbers; tests/cli/test_cases.cpp runs every case and compares. Regenerate
only after a deliberate change of the numerics, and say why in the commit message.

Usage: scripts/regen_case_expectations.py [build/bin/segmix]
"""
import datetime
import json
import pathlib
import subprocess
import sys

root = pathlib.Path(__file__).resolve().parent.parent
exe = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else root / "build/bin/segmix").resolve()
commit = subprocess.run(["git", "-C", str(root), "describe", "--always", "--dirty"],
                        capture_output=True, text=True, check=True).stdout.strip()
today = datetime.date.today().isoformat()

# Keys compared for each command, with the absolute tolerance (well above run-to-run round-off,
# well below any physically meaningful change).
KEYS = {"steady": (["yR_final", "yR_final_analytic", "lithostatic", "rho_B"], 1e-9),
        "run": (["yR_final", "t_steady"], 1e-6)}

for case in sorted(root.glob("cases/*.toml")):
    command = "run" if case.name.startswith("segregated_") else "steady"
    args = [str(exe), command, str(case.relative_to(root)), "--json"]
    out = subprocess.run(args, cwd=root, capture_output=True, text=True, check=True).stdout
    summary = json.loads(out)
    keys, tol = KEYS[command]
    expected = {
        "command": command,
        "generated_by": " ".join(["segmix"] + args[1:]),
        "commit": commit,
        "date": today,
        "tolerance_abs": tol,
        "summary": {k: summary[k] for k in keys},
    }
    target = case.with_suffix(".expected.json")
    target.write_text(json.dumps(expected, indent=2) + "\n")
    print(f"{target.relative_to(root)}: {expected['summary']}")
