#!/usr/bin/python3
"""The reference DEM campaign (docs/validation.md section 3): run every entry of a manifest
with segmix's DEM until its own yR(t) has relaxed for at least five relaxation times, with
checkpoints, resumable after any interruption.

    scripts/campaign.py [--manifest dem_reference/campaign/runs.toml] [--segmix build/bin/segmix]
                        [--only NAME,...] [--threads 1] [--dry-run] [--recompare]

`--only` runs the named runs, in the order given (a name the manifest lacks: exit 2); without
it, every run in the manifest's order. For each run not yet complete:
  1. `segmix dem CASE --set ... --set run.t_end=T -o WIP/NAME.h5 --checkpoint WIP/NAME.ckpt`
     (with `--restart WIP/NAME.ckpt` when a checkpoint exists); the first T is the manifest's
     `t_first`;
  2. `segmix compare CASE --set ... --dem WIP/NAME.h5 --window T/2:T --json` gives the DEM's
     fitted relaxation time tau of yR(t) = a + (b - a) exp(-t/tau);
  3. while T < 5 tau, or yR(t) still drifts over the second half of the run (its least-squares
     slope times T/2 above twice the drift's standard error, sqrt(12) times compare's standard
     error of yR_f over that half: the shipped runs showed a slow second stage after the
     fitted tau) and the run has not yet covered 15 tau,
     T = min(max(1.25 T, 6 tau), 2 T, t_max) rounded up to the output interval, and the run
     continues from its checkpoint; at most doubled per segment, since a yR(t) that rises
     almost linearly fits a tau far beyond the run (density_X20_g25: tau = 2.9e4 s at 21 s);
  3a. a finished run shorter than its manifest's `t_min` (raised after the run, when the
     evidence showed it stopped early) is moved back to WIP from its kept NAME.ckpt and
     extended to t_min and on by the rule (its record keeps "extended_from");
  3b. a run that reaches t_max (manifest, default 150 s of shear) without meeting the rule
     stops there, recorded with "capped": true, and its comparison takes the second half of
     the run as the window (`--window T/2:T`): yR_f is then the level reached, not a plateau;
     so does a run whose yR(t) rises within one sample (its fitted tau shorter than the
     series' spacing: 4 tau means nothing there, and the settled window would chase the
     level's wander), recorded with its "window_rule";
  4. the finished HDF5 moves to dem_reference/campaign/NAME.h5, its last checkpoint to
     NAME.ckpt (so that a run found too short later can be extended), with NAME.json beside it: the
     case, the overrides, every command run, the commit, the seed, the wall time, the
     particle-steps per second, tau and the relaxation times covered;
  5. `segmix compare CASE --set ... --dem dem_reference/campaign/NAME.h5 --json` (the plateau
     detected and settled) goes into NAME.json as "compare", with its command as
     "compare_command": the figures docs/validation.md quotes, which
     tests/compare/check_campaign.py recomputes. A finished run without them (an older
     driver's) gets them at the driver's next start.
`--recompare` runs no DEM: it records step 5 again, with the given segmix, for every finished
run (or those of --only), when compare's rules have changed (the settled plateau window became
the default after the first runs were recorded with the window as detected).
A run with `fixed = true` (the short D_z runs of the Table I conditions) shears for its t_first
only: no relaxation rule, no comparison (its figures are the summary's D_z and C_D, measured
over dem.fit_start .. dem.fit_end).
WIP (dem_reference/wip/NAME/) keeps the checkpoint and the partial output of an unfinished
run; commit it before a session ends so that the next one resumes from it.
SIGTERM or SIGINT: forwarded to segmix, which checkpoints and exits 143; the driver then stops.
"""
import argparse
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import h5py

ROOT = Path(__file__).resolve().parent.parent
stop_requested = False
child = None


def on_signal(signum, _frame):
    global stop_requested
    stop_requested = True
    if child is not None and child.poll() is None:
        child.send_signal(signum)


def segmix_commit(segmix):
    """The commit segmix was built from, as its --version says (the binary may be older than
    the working tree: copy it aside for a long campaign)."""
    out = subprocess.run([str(segmix), "--version"], capture_output=True, text=True).stdout
    m = re.search(r"\(commit ([0-9a-f]+(?:-dirty)?)\)", out)
    return m.group(1) if m else "unknown"


def run_logged(cmd, log):
    """Run cmd with stdout captured, stderr appended to log; returns (status, stdout)."""
    global child
    with open(log, "a") as err:
        err.write(f"\n$ {' '.join(cmd)}\n")
        err.flush()
        child = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=err, text=True,
                                 preexec_fn=lambda: os.nice(19))
        out, _ = child.communicate()
        status = child.returncode
        child = None
    return status, out


def round_up(t, step):
    return math.ceil(t / step - 1e-9) * step


def drift_over(h5, t0, t1):
    """The least-squares slope of yR(t) over [t0, t1] times (t1 - t0): how far yR still
    moves across the window."""
    import h5py
    import numpy as np
    with h5py.File(h5, "r") as f:
        t, y = f["/series/t"][()], f["/series/yR"][()]
    m = (t >= t0) & (t <= t1)
    return float(np.polyfit(t[m], y[m], 1)[0] * (t1 - t0)) if m.sum() >= 3 else float("inf")


def overrides(spec, defaults):
    sets = [f"{k}={v}" for k, v in {**defaults.get("set", {}), **spec.get("set", {})}.items()]
    return sets, [a for s in sets for a in ("--set", s)]


def campaign_seed(spec, defaults):
    """dem.seed of a run: its override, else its case file's, else segmix's default 1."""
    for s in overrides(spec, defaults)[0]:
        key, _, value = s.partition("=")
        if key == "dem.seed":
            return int(value)
    return int(tomllib.loads((ROOT / spec["case"]).read_text()).get("dem", {}).get("seed", 1))


def add_comparison(name, spec, defaults, args, out_dir):
    """Record segmix compare's figures of a finished run in its NAME.json."""
    record_file = out_dir / f"{name}.json"
    record = json.loads(record_file.read_text())
    _, set_args = overrides(spec, defaults)
    ccmd = [args.segmix_name, "compare", spec["case"], *set_args, "--dem",
            str((out_dir / f"{name}.h5").relative_to(ROOT)), "--json"]
    t_end = record.get("t_end")  # (absent in records of drivers before the cap)
    if record.get("capped"):
        ccmd[-1:-1] = ["--window", f"{t_end / 2:g}:{t_end:g}"]
    proc = subprocess.run([str(args.segmix)] + ccmd[1:], capture_output=True, text=True)
    if proc.returncode != 0 and "does not fit this run" in proc.stderr and t_end:
        # the relaxation fit did not converge (density_X20_g25: a slow, near-linear start):
        # the second half of the run is the window, as for a capped run
        record["window_rule"] = "second half (the relaxation fit did not converge)"
        ccmd[-1:-1] = ["--window", f"{t_end / 2:g}:{t_end:g}"]
        proc = subprocess.run([str(args.segmix)] + ccmd[1:], capture_output=True, text=True)
    if proc.returncode == 0 and "--window" not in ccmd and t_end:
        # a yR(t) that rises within one sample (size_X20_g40: tau 5.5 ms, samples 10 ms apart)
        # leaves 4 tau no meaning, and its settled window chases the wander of the level:
        # the second half of the run is the window, as for a capped run
        tau = json.loads(proc.stdout)["dem"]["tau"]
        with h5py.File(out_dir / f"{name}.h5", "r") as f:
            spacing = float(f["series/t"][1] - f["series/t"][0])
        if tau < spacing:
            record["window_rule"] = (f"second half (yR rises within one sample: tau {tau:.2g} s, "
                                     f"the series {spacing:g} s apart)")
            ccmd[-1:-1] = ["--window", f"{t_end / 2:g}:{t_end:g}"]
            proc = subprocess.run([str(args.segmix)] + ccmd[1:], capture_output=True, text=True)
    if proc.returncode != 0:
        print(f"{name}: segmix compare exit {proc.returncode}: {proc.stderr.strip()}", flush=True)
        return
    record["compare_command"] = " ".join(ccmd)
    record["compare_commit"] = segmix_commit(args.segmix)
    record["compare"] = json.loads(proc.stdout)
    record_file.write_text(json.dumps(record, indent=1) + "\n")
    print(f"{name}: comparison recorded", flush=True)


def campaign_run(name, spec, defaults, args, out_dir, wip_root):
    case = ROOT / spec["case"]
    sets, set_args = overrides(spec, defaults)
    interval = float(spec.get("output_interval", defaults.get("output_interval", 0.5)))
    wip = wip_root / name
    if not args.dry_run:  # (a dry run leaves no folder behind)
        wip.mkdir(parents=True, exist_ok=True)
    h5, ckpt, log, state_file = wip / f"{name}.h5", wip / f"{name}.ckpt", wip / "log.txt", wip / "state.json"
    state = json.loads(state_file.read_text()) if state_file.exists() else {
        "t_end": float(spec.get("t_first", defaults.get("t_first", 10.0))), "segments": []}
    t_max = float(spec.get("t_max", defaults.get("t_max", 150.0)))
    # (a state written before the cap may ask for more)
    state["t_end"] = min(state["t_end"], t_max)
    capped = False
    while not stop_requested:
        t_end = state["t_end"]
        cmd = [args.segmix_name, "dem", str(case.relative_to(ROOT)), *set_args,
               "--set", f"run.t_end={t_end:g}", "--set", f"run.output_interval={interval:g}",
               "-o", str(h5.relative_to(ROOT)), "--checkpoint", str(ckpt.relative_to(ROOT)),
               "--threads", str(args.threads), "--json", "--quiet"]
        if ckpt.exists():
            # a restart takes its case and overrides from the checkpoint: only the run's length
            # and output interval are given again
            cmd = [args.segmix_name, "dem", "--restart", str(ckpt.relative_to(ROOT)),
                   "--set", f"run.t_end={t_end:g}", "--set", f"run.output_interval={interval:g}",
                   "-o", str(h5.relative_to(ROOT)), "--checkpoint", str(ckpt.relative_to(ROOT)),
                   "--threads", str(args.threads), "--json", "--quiet"]
        if args.dry_run:
            print(" ".join(cmd))
            return
        print(f"[{time.strftime('%H:%M:%S')}] {name}: shearing to t = {t_end:g} s", flush=True)
        t0 = time.time()
        status, out = run_logged([str(args.segmix)] + cmd[1:], log)
        wall = time.time() - t0
        if status != 0:
            print(f"{name}: segmix dem exit {status} after {wall:.0f} s (log {log})", flush=True)
            if status in (130, 143):
                state["segments"].append({"command": " ".join(cmd), "wall_s": wall,
                                          "interrupted": True, "commit": segmix_commit(args.segmix)})
                state_file.write_text(json.dumps(state, indent=1))
            return
        summary = json.loads(out)
        state["segments"].append({"command": " ".join(cmd), "wall_s": wall, "commit": segmix_commit(args.segmix),
                                  "particle_steps_per_s": summary.get("particle_steps_per_s"),
                                  "particles": summary.get("particles")})
        state["summary"] = summary
        state_file.write_text(json.dumps(state, indent=1))
        if spec.get("fixed", False):
            state["tau"], state["relaxation_times_run"] = None, None
            break
        # The DEM's own relaxation time, fitted by segmix compare over the whole series.
        ccmd = [args.segmix_name, "compare", str(case.relative_to(ROOT)), *set_args, "--dem",
                str(h5.relative_to(ROOT)), "--window", f"{t_end / 2:g}:{t_end:g}", "--json"]
        status, out = run_logged([str(args.segmix)] + ccmd[1:], log)
        if status != 0:
            print(f"{name}: segmix compare exit {status} (log {log})", flush=True)
            return
        dem = json.loads(out)["dem"]
        tau, covered = dem["tau"], dem["relaxation_times_run"]
        drift = drift_over(h5, t_end / 2, t_end)
        state["tau"], state["relaxation_times_run"] = tau, covered
        state["drift_second_half"] = drift
        print(f"  tau = {tau:.3g} s, the run covers {covered:.2f} tau; yR drifts by {drift:+.4f} "
              f"over its second half (yR_f error {dem['yR_final_error']:.4f})", flush=True)
        # A plateau that wanders (size_X4_g25: +0.005, then -0.012 over the second halves of
        # 18 and 23 s) never meets the drift rule: past 15 tau the run stops, with its drift
        # recorded, and the wandering is part of yR_f's uncertainty (docs/validation.md).
        # The drift is held to its own standard error, sqrt(12) times the window mean's (the
        # rule of segmix compare's settled window, docs/validation.md section 1); runs before
        # 2026-12-24 were extended while it exceeded twice the mean's error alone.
        settled = abs(drift) <= 2.0 * math.sqrt(12.0) * dem["yR_final_error"] or covered >= 15.0
        if covered >= 5.0 and settled and t_end >= float(spec.get("t_min", 0.0)):
            break
        if t_end >= t_max:
            capped = True
            print(f"  {name}: stopped at t_max = {t_max:g} s without meeting the rule", flush=True)
            break
        state["t_end"] = min(round_up(min(max(1.25 * t_end, 6.0 * tau), 2.0 * t_end), interval),
                             t_max)
        state_file.write_text(json.dumps(state, indent=1))
    if stop_requested:
        return
    out_dir.mkdir(parents=True, exist_ok=True)
    shutil.copy2(h5, out_dir / f"{name}.h5")
    shutil.copy2(ckpt, out_dir / f"{name}.ckpt")
    record = {"name": name, "case": spec["case"], "set": sets, "output_interval": interval,
              "note": spec.get("note", ""), "seed": campaign_seed(spec, defaults),
              "threads": args.threads, "segments": state["segments"],
              "wall_s": sum(s["wall_s"] for s in state["segments"]),
              "tau": state["tau"], "relaxation_times_run": state["relaxation_times_run"],
              "drift_second_half": state.get("drift_second_half"),
              "t_end": state["t_end"], "capped": capped,
              "summary": state["summary"]}
    if "extended_from" in state:
        record["extended_from"] = state["extended_from"]
    if spec.get("fixed", False):
        record["fixed"] = True
    (out_dir / f"{name}.json").write_text(json.dumps(record, indent=1) + "\n")
    if not spec.get("fixed", False):
        add_comparison(name, spec, defaults, args, out_dir)
    subprocess.run([sys.executable, str(ROOT / "scripts/campaign_table.py"), "--write"])
    shutil.rmtree(wip)
    print(f"{name}: complete ({record['wall_s']:.0f} s wall)", flush=True)


def too_short(done, spec):
    """A finished run shorter than its manifest's t_min (raised after it finished: the older
    rule of five relaxation times stopped some density runs in their slow second stage)."""
    t_end = done.get("t_end") or done.get("summary", {}).get("t_end", 0.0)
    return float(t_end or 0.0) < float(spec.get("t_min", 0.0))


def reopen(name, spec, done, out_dir, wip_root):
    """Move a finished run that is too short back to WIP, from its kept checkpoint, so that
    campaign_run extends it to t_min (and on by the rule); its earlier segments stay in the
    record, with the length it had as "extended_from"."""
    ckpt = out_dir / f"{name}.ckpt"
    if not ckpt.exists():
        print(f"{name}: shorter than t_min = {spec['t_min']} s, but no checkpoint "
              f"({ckpt.relative_to(ROOT)}) to extend it from: run it again under another name",
              flush=True)
        return False
    wip = wip_root / name
    wip.mkdir(parents=True, exist_ok=True)
    shutil.copy2(out_dir / f"{name}.h5", wip / f"{name}.h5")
    shutil.copy2(ckpt, wip / f"{name}.ckpt")
    t_end = done.get("t_end") or done["summary"]["t_end"]
    state = {"t_end": float(spec["t_min"]), "segments": done["segments"],
             "summary": done["summary"], "extended_from": t_end}
    (wip / "state.json").write_text(json.dumps(state, indent=1))
    print(f"{name}: {t_end:g} s is shorter than t_min = {spec['t_min']} s: extended from its "
          f"checkpoint", flush=True)
    return True


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--manifest", type=Path, default=ROOT / "dem_reference/campaign/runs.toml")
    p.add_argument("--segmix", type=Path, default=ROOT / "build/bin/segmix")
    p.add_argument("--only", default="")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--dry-run", action="store_true")
    p.add_argument("--recompare", action="store_true",
                   help="record the comparisons of finished runs again; run no DEM")
    args = p.parse_args()
    args.segmix = args.segmix.resolve()
    args.segmix_name = "segmix"  # as the commands are recorded
    os.chdir(ROOT)
    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    manifest = tomllib.loads(args.manifest.read_text())
    defaults = manifest.get("defaults", {})
    out_dir = args.manifest.parent
    wip_root = ROOT / "dem_reference/wip"
    # --only runs the named runs in the order given (the manifest's order otherwise)
    only = list(filter(None, args.only.split(",")))
    unknown = [n for n in only if n not in manifest["run"]]
    if unknown:
        print(f"campaign.py: {args.manifest}: --only: no run named {', '.join(unknown)}",
              file=sys.stderr)
        return 2
    if args.recompare:
        for name in only or list(manifest["run"]):
            record = out_dir / f"{name}.json"
            if record.exists() and not json.loads(record.read_text()).get("fixed"):
                add_comparison(name, manifest["run"][name], defaults, args, out_dir)
        subprocess.run([sys.executable, str(ROOT / "scripts/campaign_table.py"), "--write"])
        return 0
    for name in only or list(manifest["run"]):
        spec = manifest["run"][name]
        if stop_requested:
            break
        if (out_dir / f"{name}.json").exists():
            done = json.loads((out_dir / f"{name}.json").read_text())
            if not done.get("fixed") and too_short(done, spec) and not args.dry_run:
                if not reopen(name, spec, done, out_dir, wip_root):
                    continue
            else:
                if not args.dry_run and "compare" not in done and not done.get("fixed"):
                    add_comparison(name, spec, defaults, args, out_dir)
                continue
        campaign_run(name, spec, defaults, args, out_dir, wip_root)
    return 143 if stop_requested else 0


if __name__ == "__main__":
    sys.exit(main())
