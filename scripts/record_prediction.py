#!/usr/bin/env python3
"""Record a calibrated closure's prediction of a campaign run in
dem_reference/calibrated/predictions.json (docs/validation.md, "Summary"): runs

    segmix compare CASE [--set ...] --dem dem_reference/campaign/RUN.h5 [--window T0:T1] --json

and appends {name, note, command, yR_final, yR_final_relative_error, tau, and the interior
index and its error where compare gives them} from its continuum curve with the case's C_D,
the fields the CTest campaign_comparisons_keep_their_recorded_figures checks
(tests/compare/check_campaign.py). A name already recorded is refused (exit 2): a prediction
is recorded once, not overwritten.

    record_prediction.py [--segmix EXE] NAME NOTE -- compare CASE --set ... --dem RUN.h5 --json
"""
import argparse
import json
import shlex
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
STORE = ROOT / "dem_reference/calibrated/predictions.json"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--segmix", default=str(ROOT / "build/bin/segmix"))
    ap.add_argument("name")
    ap.add_argument("note")
    ap.add_argument("command", nargs=argparse.REMAINDER,
                    help="-- then the segmix arguments, starting with compare")
    args = ap.parse_args()
    cmd = args.command[1:] if args.command[:1] == ["--"] else args.command
    if cmd[:1] != ["compare"] or "--json" not in cmd or "--dem" not in cmd:
        print("record_prediction.py: the command must be `compare CASE ... --dem RUN.h5 ... --json`",
              file=sys.stderr)
        return 2
    records = json.loads(STORE.read_text())
    if any(r["name"] == args.name for r in records):
        print(f"record_prediction.py: {STORE}: '{args.name}' is already recorded", file=sys.stderr)
        return 2
    proc = subprocess.run([args.segmix, *cmd], cwd=ROOT, capture_output=True, text=True)
    if proc.returncode != 0:
        print(f"record_prediction.py: segmix exit {proc.returncode}: {proc.stderr.strip()}",
              file=sys.stderr)
        return proc.returncode
    curve = json.loads(proc.stdout)["continuum_case_C_D"]
    entry = {"name": args.name, "note": args.note,
             "command": "segmix " + " ".join(shlex.quote(c) for c in cmd),
             "yR_final": curve["yR_final"],
             "yR_final_relative_error": curve["yR_final_relative_error"],
             "tau": curve["tau"]}
    for key in ("yR_final_interior", "yR_final_interior_relative_error"):
        if key in curve:
            entry[key] = curve[key]
    records.append(entry)
    STORE.write_text(json.dumps(records, indent=1) + "\n")
    print(json.dumps(entry, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
