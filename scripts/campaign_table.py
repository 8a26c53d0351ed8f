#!/usr/bin/python3
"""The reference campaign's finished runs as a markdown table, from their provenance records
(dem_reference/campaign/NAME.json, written by scripts/campaign.py): case and overrides, the
commit(s) of the segmix that ran them, seed, threads, wall time, particle-steps per second,
the sheared time, the DEM's relaxation time and how many of them the run covers, and the
DEM's yR_f with its error (segmix compare's, as recorded).

    scripts/campaign_table.py            # print the table
    scripts/campaign_table.py --write    # replace the table in dem_reference/README.md

The README's table sits between the lines BEGIN and END below; --write changes nothing else.
"""
import json
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CAMPAIGN = ROOT / "dem_reference/campaign"
README = ROOT / "dem_reference/README.md"
BEGIN = "<!-- campaign table (scripts/campaign_table.py --write) -->"
END = "<!-- end of campaign table -->"


def seed_of(record):
    """dem.seed of the run: an override, else the case file's, else segmix's default 1."""
    for s in record["set"]:
        key, _, value = s.partition("=")
        if key == "dem.seed":
            return int(value)
    case = tomllib.loads((ROOT / record["case"]).read_text())
    return int(case.get("dem", {}).get("seed", 1))


def row(record):
    segments = record["segments"]
    commits = sorted({s["commit"] for s in segments if "commit" in s})
    rates = [s["particle_steps_per_s"] for s in segments if s.get("particle_steps_per_s")]
    sets = [s for s in record["set"] if not s.startswith("dem.checkpoint_interval")]
    dem = record.get("compare", {}).get("dem", {})
    y = (f"{dem['yR_final']:.3f} +- {dem['yR_final_error']:.3f}" if "yR_final" in dem else "-")
    t_sheared = float("nan")  # the last completed segment's run.t_end
    for s in reversed(segments):
        if "run.t_end=" in s["command"] and not s.get("interrupted"):
            t_sheared = float(s["command"].split("run.t_end=")[1].split()[0])
            break
    capped = " (capped)" if record.get("capped") else ""
    if record.get("fixed"):
        summary = record["summary"]
        relax = "fixed length"
        y = f"C_D {summary['C_D']:.4f} (D_z {summary['D_z']:.3g} m^2/s)"
    else:
        relax = f"{record['tau']:.2f} s, {record['relaxation_times_run']:.1f}"
    return (f"| `{record['name']}` | `{record['case']}` | {', '.join(f'`{s}`' for s in sets)} "
            f"| {', '.join(commits)} | {seed_of(record)} | {record['threads']} "
            f"| {record['wall_s']:,.0f} s | "
            f"{(sum(rates) / len(rates) / 1e6 if rates else float('nan')):.1f} M "
            f"| {t_sheared:g} s{capped} | {relax} | {y} |")


def table():
    lines = ["| run | case | overrides | commit | seed | threads | wall time | particle-steps/s "
             "(mean of segments) | sheared | tau, tau covered | DEM yR_f |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for path in sorted(CAMPAIGN.glob("*.json")):
        lines.append(row(json.loads(path.read_text())))
    return "\n".join(lines)


def main(argv):
    text = table()
    if "--write" not in argv:
        print(text)
        return 0
    readme = README.read_text()
    if BEGIN not in readme or END not in readme:
        print(f"{README}: no campaign table markers ({BEGIN} ... {END})", file=sys.stderr)
        return 2
    head, rest = readme.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    README.write_text(head + BEGIN + "\n" + text + "\n" + END + tail)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
