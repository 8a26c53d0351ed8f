#!/usr/bin/env python3
"""Benchmark of the 2D solver: a 400 x 100 grid, 0-10 s, on 1 and 2 MPI ranks,
with the PETSc-preconditioned SPGMR and without a preconditioner.

    dc/dt + div(u c) + d/dy[S gdot c (1 - c)] = div(D grad c),   u = (gdot y, 0)
    (cases/2d/patch_low_overburden.toml: a sharp patch of large grains, sheared and segregating)

Each configuration runs `mpirun -n N segmix run CASE --json`, and the whole process's wall time
(mpirun start to exit: MPI start-up, setup, integration, output), the summary's integration wall
time (max over ranks), CVODE/Krylov counts and peak memory (getrusage max RSS, max and sum over
ranks) are tabulated, with the speed-up S = T1/T2, the parallel efficiency S/2 and the
preconditioning factor T(no PC)/T(PC). With --repeat R the configurations run R times,
interleaved (1 rank, 2 ranks, 1 rank, ...), and the medians are compared: on a shared or
virtualised machine single timings vary by 10-20 %. The load average before each run is printed
too: timings are only meaningful next to it.

Usage: bench/numerics2d/bench_2d.py [build/bin/segmix] [--ranks 1,2] [--pc 1,0] [--repeat 5]
                                    [--extra "-pc_type ilu"]
"""
import argparse
import json
import os
import pathlib
import shutil
import statistics
import subprocess
import time

root = pathlib.Path(__file__).resolve().parent.parent.parent
ap = argparse.ArgumentParser()
ap.add_argument("exe", nargs="?", default=str(root / "build/bin/segmix"))
ap.add_argument("--case", default=str(root / "cases/2d/patch_low_overburden.toml"))
ap.add_argument("--nx", type=int, default=400)
ap.add_argument("--ny", type=int, default=100)
ap.add_argument("--t-end", type=float, default=10.0)
ap.add_argument("--ranks", default="1,2")
ap.add_argument("--pc", default="1,0", help="solver.precondition values to run (1 = PETSc PC, 0 = none)")
ap.add_argument("--extra", default="", help="more PETSc options for every run")
ap.add_argument("--repeat", type=int, default=1, help="runs of each configuration (medians)")
ap.add_argument("--mpirun-options", default="--bind-to none --mca mpi_yield_when_idle 1",
                help="passed to mpirun; the default suits a shared machine (no pinning, waiting "
                     "ranks yield the core instead of spinning)")
args = ap.parse_args()

mpirun = shutil.which("mpirun") or "mpirun"
env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
results = {}  # (ranks, pc) -> list of summaries, one per repetition
configs = [(int(r), int(p)) for p in args.pc.split(",") for r in args.ranks.split(",")]
for rep in range(args.repeat):
    for ranks, pc in configs:
        cmd = [mpirun, "-n", str(ranks)] + args.mpirun_options.split() + [args.exe, "run", args.case,
               "--set", f"numerics.cells_x={args.nx}", "--set", f"numerics.cells={args.ny}",
               "--set", f"run.t_end={args.t_end}", "--json", "--set", f"solver.precondition={'true' if str(pc) == '1' else 'false'}"]
        cmd += args.extra.split()
        load = os.getloadavg()[0]
        start = time.perf_counter()
        out = subprocess.run(cmd, capture_output=True, text=True, check=True, env=env).stdout
        whole = time.perf_counter() - start
        j = json.loads(out.strip().splitlines()[-1])
        j["whole_time"] = whole
        results.setdefault((ranks, pc), []).append(j)
        c = j["cvode"]
        # One work unit = one grid-wide right-hand side, J v product or preconditioner solve.
        j["work_units"] = c["rhs_evals"] + c["lin_rhs_evals"] + c["prec_solves"]
        print(f"ranks={ranks} pc={pc}: whole {whole:.2f} s, integration {j['wall_time']:.2f} s, "
              f"steps {c['steps']}, rhs {c['rhs_evals']}, newton {c['nonlin_iters']}, "
              f"krylov {c['lin_iters']}, prec setups {c['prec_evals']}, "
              f"prec solves {c['prec_solves']}, "
              f"rss max {j['max_rss_mb']:.1f} MB sum {j['sum_rss_mb']:.1f} MB, "
              f"work units {j['work_units']} ({1e3 * j['wall_time'] / j['work_units']:.3f} ms each), "
              f"yR_final {j['yR_final']:.8f}, mass drift {j['mass_drift']:.1e}, "
              f"load average before {load:.2f}", flush=True)
        if rep == 0:
            print("   ", " ".join(cmd), flush=True)


def median(key, ranks, pc):
    return statistics.median(j[key] for j in results[(ranks, pc)])


for pc in [int(p) for p in args.pc.split(",")]:
    if (1, pc) in results and (2, pc) in results:
        for key, name in (("whole_time", "whole process"), ("wall_time", "integration")):
            t1, t2 = median(key, 1, pc), median(key, 2, pc)
            print(f"pc={pc}, {name}: median 1 rank {t1:.2f} s, 2 ranks {t2:.2f} s "
                  f"({args.repeat} runs each): 2-rank speed-up {t1 / t2:.2f}, parallel "
                  f"efficiency {t1 / t2 / 2:.2f}")
        a, b = results[(1, pc)][-1], results[(2, pc)][-1]
        su = (a["wall_time"] / a["work_units"]) / (b["wall_time"] / b["work_units"])
        print(f"pc={pc}: per work unit (last runs; the two take different step sequences) "
              f"{su:.2f}, efficiency {su / 2:.2f}")
for ranks in [int(r) for r in args.ranks.split(",")]:
    if (ranks, 1) in results and (ranks, 0) in results:
        a, b = results[(ranks, 1)][-1], results[(ranks, 0)][-1]
        print(f"ranks={ranks}: unpreconditioned / preconditioned wall time "
              f"{median('wall_time', ranks, 0) / median('wall_time', ranks, 1):.2f}, "
              f"Krylov iterations {b['cvode']['lin_iters'] / a['cvode']['lin_iters']:.2f}")
