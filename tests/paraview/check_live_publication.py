"""Long runs publish what they have (docs/output.md, "Live publication").

A transient run (1D `run`, 2D `run`) and a DEM run are started with an end time far away; the
output file is read with h5py while the run goes (it must already hold complete output times),
then the run is killed with SIGKILL and the file read again. Asserted:
  * mid-run: the file opens, has >= 2 output times, /series/t and /profiles/t agree, every
    row of /profiles/c is complete; its status is not "complete";
  * after the kill: the file is still a valid HDF5 file with at least the rows seen mid-run,
    the times are the output schedule k * output_interval (to 1e-12 s), and every row is
    consistent: the continuum conserves the integral of c (row means equal the initial mean to
    1e-9: the scheme is conservative to round-off, docs/numerics.md), c in [0, 1]; the DEM's
    profile c is in [0, 1] and its windows end at k * output_interval;
  * the XDMF beside the file lists the rows the file holds (or all but the last, when the kill
    fell between the two publications).

usage: python3 check_live_publication.py SEGMIX_EXE SOURCE_DIR WORK_DIR
"""
import os
import re
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

from output_checks import check, exe, finish, source


def rows_in(path, dataset):
    """Rows of `dataset` in `path`, or 0 while the file is not there yet."""
    try:
        with h5py.File(path, "r") as f:
            return f[dataset].shape[0] if dataset in f else 0
    except OSError:
        return 0


def start_and_kill(args, path, dataset, rows_wanted, timeout=60.0):
    """Start segmix, wait until `path` has `rows_wanted` rows, check it mid-run, SIGKILL it."""
    if os.path.exists(path):
        os.remove(path)
    proc = subprocess.Popen([exe, *args], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + timeout
    while rows_in(path, dataset) < rows_wanted:
        if proc.poll() is not None:
            sys.exit(f"segmix {' '.join(args)} ended ({proc.returncode}) before {rows_wanted} rows")
        if time.monotonic() > deadline:
            proc.kill()
            sys.exit(f"no {rows_wanted} rows in {path} after {timeout} s")
        time.sleep(0.05)
    with h5py.File(path, "r") as f:  # read while the run goes on
        seen = f[dataset].shape[0]
        check(text(f.attrs.get("status", "running")) != "complete", f"{path}: complete mid-run")
        check(f["/profiles/c"].shape[0] == f["/profiles/t"].shape[0],
              f"{path}: mid-run rows of c and t differ")
    os.kill(proc.pid, signal.SIGKILL)  # the process this script started, by its pid
    proc.wait()
    check(proc.returncode == -signal.SIGKILL, f"{path}: run ended by itself ({proc.returncode})")
    return seen


def text(value):
    """An HDF5 string attribute (segmix writes fixed-length UTF-8: h5py returns bytes)."""
    return value.decode() if isinstance(value, bytes) else str(value)


def check_xdmf_rows(h5path, t, dem=False):
    """The XDMF is re-published just after the HDF5 file: a kill between the two leaves it one
    publication behind, never ahead (every time it lists is in the file). A DEM run publishes
    every output window, so it is at most one window behind; a continuum run publishes when the
    rows since its last copy hold 10 % of that copy's bytes (io/transient_file.hpp), so at most
    that many rows plus one behind."""
    listed = xdmf_times(h5path)
    behind = len(t) - len(listed)
    if dem:
        allowed = 1
    else:
        with h5py.File(h5path, "r") as f:
            row_bytes = 8 * (f["/profiles/c"][0].size + 3)
        allowed = 2 + int(0.1 * os.path.getsize(h5path) / row_bytes)
    check(listed == list(t[: len(listed)]) and 0 <= behind <= allowed,
          f"{h5path}: XDMF times {listed[-3:]} vs the file's {list(t[-3:])} "
          f"({behind} behind, at most {allowed})")


def xdmf_times(h5path):
    with open(os.path.splitext(h5path)[0] + ".xmf") as f:
        return [float(v) for v in re.findall(r'<Time Value="([^"]+)"', f.read())]


def check_continuum(path, interval, seen, c0):
    with h5py.File(path, "r") as f:
        t = f["/profiles/t"][()]
        c = f["/profiles/c"][()]
        check(np.array_equal(t, f["/series/t"][()]), f"{path}: /series/t != /profiles/t")
        check(len(t) >= seen, f"{path}: {len(t)} rows after the kill < {seen} seen mid-run")
        check(np.max(np.abs(t - interval * np.arange(len(t)))) < 1e-12, f"{path}: times {t}")
        check(c.shape[0] == len(t), f"{path}: c has {c.shape[0]} rows for {len(t)} times")
        means = c.reshape(len(t), -1).mean(axis=1)
        check(np.max(np.abs(means - c0)) < 1e-9, f"{path}: mean c drifts {means - c0}")
        check(c.min() >= -1e-12 and c.max() <= 1 + 1e-12, f"{path}: c outside [0, 1]")
        check("status" not in f.attrs, f"{path}: a killed run has no final status")
        check_xdmf_rows(path, t)


# 1D: a fully segregated start (mean c = 1/2), output every 0.01 s up to a far end time (1e5
# output times, 0.3 GB of file: a run whose file would outgrow the disk is refused up front).
seen = start_and_kill(["run", "--set", "initial.kind=rising_bottom", "--set", "run.t_end=1e3",
                       "--set", "run.output_interval=0.01", "--set", "numerics.cells=400",
                       "-o", "live1d.h5"], "live1d.h5", "/profiles/t", 5)
check_continuum("live1d.h5", 0.01, seen, 0.5)

# 2D: the shipped lateral_half case at a coarse resolution.
seen = start_and_kill(["run", os.path.join(source, "cases", "2d", "lateral_half.toml"),
                       "--set", "numerics.cells=8", "--set", "numerics.cells_x=12",
                       "--set", "run.t_end=1e4", "--set", "run.output_interval=0.05",
                       "-o", "live2d.h5"], "live2d.h5", "/profiles/t", 3)
with h5py.File("live2d.h5", "r") as f:
    c0 = float(f["/profiles/c"][0].mean())
check_continuum("live2d.h5", 0.05, seen, c0)

# DEM: a tiny cell; the results file is re-published at the end of every output window.
seen = start_and_kill(["dem", os.path.join(source, "tests", "paraview", "tiny_dem.toml"),
                       "--quiet", "--set", "run.t_end=100", "-o", "live_dem.h5"],
                      "live_dem.h5", "/profiles/t", 2)
with h5py.File("live_dem.h5", "r") as f:
    t = f["/profiles/t"][()]
    c = f["/profiles/c"][()]
    check(len(t) >= seen, f"DEM: {len(t)} windows after the kill < {seen} seen mid-run")
    check(np.max(np.abs(t - 0.01 * np.arange(1, len(t) + 1))) < 1e-9, f"DEM: window ends {t}")
    check(c.shape == (len(t), f["/grid/y"].shape[0]), f"DEM: c shape {c.shape}")
    check(c.min() >= 0.0 and c.max() <= 1.0, "DEM: c outside [0, 1]")
    check(text(f.attrs["status"]) == "running", f"DEM: status {f.attrs['status']}")
    check(f["/series/t"][-1] >= t[-1] - 1e-9, "DEM: series shorter than the profiles")
    check_xdmf_rows("live_dem.h5", t, dem=True)

finish("live-publication")
