"""Regression over every shipped comparison: for each run of the reference campaign
(dem_reference/campaign/NAME.json, written by scripts/campaign.py), `segmix compare` is run
again, with the recorded command, on the stored DEM data, and its figures must be those
recorded, which are the figures docs/validation.md quotes:

  DEM side (a function of the stored series alone): yR_f, its error, tau, C_D, its error,
  phi, h, and where recorded the interior index and its error, to 1e-9 relative;
  continuum side (CVODE, whose round-off may differ between builds): yR_f, tau and (where
  recorded) the interior index of each curve to 1e-5 relative, the relative yR_f error to 1e-5 absolute (the report quotes it to
  0.1 %), and whether it is larger than 2 sigma of the DEM unchanged.

A fixed-length D_z run (the Table I conditions) has no comparison: its D_z and C_D as
`segmix calibrate --fit C_D --residuals D_z` reads them from the stored MSD_z series must be
those of its recorded summary, to 1e-9 relative.

The calibrated closures' predictions the report quotes (dem_reference/calibrated/
predictions.json: each a `segmix compare` of a calibrated case against a campaign run) are
run again too: their continuum yR_f and tau to 1e-5 relative, the relative yR_f error to 1e-5
absolute. And the tables of the prefactor each run asks for
(dem_reference/calibrated/{size,density}_effective_prefactors.json, scripts/effective_prefactor.py)
are recomputed from the stored runs: each A_eff to 1e-6 relative.

    check_campaign.py SEGMIX_EXE SOURCE_DIR
"""
import json
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path

exe, source = sys.argv[1], Path(sys.argv[2])
records = sorted((source / "dem_reference/campaign").glob("*.json"))
failures, checked = [], 0


def close(name, got, want, rel=0.0, abs_=0.0):
    if abs(got - want) > max(rel * abs(want), abs_):
        failures.append(f"{name}: {got!r}, recorded {want!r}")


def rerun(name, command):
    """segmix compare's JSON for the recorded command, or None (the failure noted)."""
    cmd = shlex.split(command)
    proc = subprocess.run([exe, *cmd[1:]], cwd=source, capture_output=True, text=True)
    if proc.returncode != 0:
        failures.append(f"{name}: {command}: exit {proc.returncode}: {proc.stderr.strip()}")
        return None
    return json.loads(proc.stdout)


def fixed_length_D_z(path, record):
    """A fixed-length D_z run (the Table I conditions: no plateau, no comparison): the D_z and
    C_D that segmix calibrate reads from its stored MSD_z series are its summary's (1e-9)."""
    proc = subprocess.run([exe, "calibrate", "--fit", "C_D", "--residuals", "D_z", "--window",
                           "1.5:3", "--json", "--dem", str(path.with_suffix(".h5"))],
                          cwd=source, capture_output=True, text=True)
    if proc.returncode != 0:
        failures.append(f"{path.name}: calibrate exit {proc.returncode}: {proc.stderr.strip()}")
        return
    run = json.loads(proc.stdout)["runs"][0]
    close(f"{path.name}: D_z", run["dem"]["D_z"], record["summary"]["D_z"], rel=1e-9)
    close(f"{path.name}: C_D", json.loads(proc.stdout)["constants"][0]["value"],
          record["summary"]["C_D"], rel=1e-9)


for path in records:
    record = json.loads(path.read_text())
    if record.get("fixed"):
        fixed_length_D_z(path, record)
        checked += 1
        continue
    if "compare" not in record:
        failures.append(f"{path.name}: no recorded comparison (scripts/campaign.py adds it)")
        continue
    got, want = rerun(path.name, record["compare_command"]), record["compare"]
    if got is None:
        continue
    for key in ("yR_final", "yR_final_error", "tau", "C_D", "C_D_error", "phi", "height"):
        close(f"{path.name}: dem.{key}", got["dem"][key], want["dem"][key], rel=1e-9)
    for curve in ("continuum_case_C_D", "continuum_measured_C_D"):
        g, w = got[curve], want[curve]
        close(f"{path.name}: {curve}.yR_final", g["yR_final"], w["yR_final"], rel=1e-5)
        close(f"{path.name}: {curve}.tau", g["tau"], w["tau"], rel=1e-5)
        close(f"{path.name}: {curve}.yR_final_relative_error", g["yR_final_relative_error"],
              w["yR_final_relative_error"], abs_=1e-5)
        if g["yR_final_significant"] != w["yR_final_significant"]:
            failures.append(f"{path.name}: {curve}.yR_final_significant changed")
        if "yR_final_interior" in w:  # recorded since compare reports the interior index
            close(f"{path.name}: {curve}.yR_final_interior", g["yR_final_interior"],
                  w["yR_final_interior"], rel=1e-5)
    if "yR_final_interior" in want["dem"]:
        for key in ("yR_final_interior", "yR_final_interior_error"):
            close(f"{path.name}: dem.{key}", got["dem"][key], want["dem"][key], rel=1e-9)
    checked += 1
    print(f"{path.name}: DEM yR_f {got['dem']['yR_final']:.4f}, continuum "
          f"{got['continuum_case_C_D']['yR_final']:.4f} "
          f"({100 * got['continuum_case_C_D']['yR_final_relative_error']:+.1f} %)")

predictions_file = source / "dem_reference/calibrated/predictions.json"
for pred in json.loads(predictions_file.read_text()) if predictions_file.exists() else []:
    result = rerun(pred["name"], pred["command"])
    if result is None:
        continue
    got = result["continuum_case_C_D"]
    close(f"{pred['name']}: yR_final", got["yR_final"], pred["yR_final"], rel=1e-5)
    close(f"{pred['name']}: tau", got["tau"], pred["tau"], rel=1e-5)
    close(f"{pred['name']}: yR_final_relative_error", got["yR_final_relative_error"],
          pred["yR_final_relative_error"], abs_=1e-5)
    if "yR_final_interior" in pred:
        close(f"{pred['name']}: yR_final_interior", got["yR_final_interior"],
              pred["yR_final_interior"], rel=1e-5)
    checked += 1
    print(f"{pred['name']}: predicted yR_f {got['yR_final']:.4f} "
          f"({100 * got['yR_final_relative_error']:+.1f} % of the DEM's)")

# The prefactor each size run asks for (scripts/effective_prefactor.py), as the report's table
# quotes it: recomputed from the stored runs, each A_eff to 1e-6 relative.
for recorded_aeff in sorted((source / "dem_reference/calibrated").glob("*_effective_prefactors.json")):
    want = json.loads(recorded_aeff.read_text())
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "aeff.json"
        proc = subprocess.run([sys.executable, str(source / "scripts/effective_prefactor.py"),
                               "--segmix", exe, "--C_D", str(want["C_D"]),
                               *[x for kv in want.get("set", []) for x in ("--set", kv)],
                               "--json", str(out),
                               want["case"], *[r["source"] for r in want["runs"]]],
                              cwd=source, capture_output=True, text=True)
        fresh = json.loads(out.read_text()) if proc.returncode == 0 else None
    if fresh is None:
        failures.append(f"effective_prefactor.py: exit {proc.returncode}: {proc.stderr.strip()}")
    else:
        got = {r["run"]: r for r in fresh["runs"]}
        for r in want["runs"]:
            close(f"{r['run']}: A_eff", got[r["run"]]["A_eff"], r["A_eff"], rel=1e-6)
        checked += 1
        print(f"effective prefactors ({recorded_aeff.name}): {len(want['runs'])} runs as "
              f"recorded")

for f in failures:
    print("FAIL:", f)
if checked == 0:
    failures.append("no campaign run checked")
sys.exit(1 if failures else 0)
