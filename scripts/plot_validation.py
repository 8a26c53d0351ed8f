#!/usr/bin/python3
"""Validation figures, regenerated from the built binary: scripts/plot_validation.py
(Debian's python3 with python3-matplotlib, installed by scripts/bootstrap.sh)

docs/figures/steady_vs_E1.png     numerical steady profiles vs E1 (computed here, independently)
docs/figures/steady_convergence.png  max error vs N, mean mode c0 = 0.3 (E1), with slope 2
docs/figures/segregated_P20.png   yR(t) for the four initially segregated beds at 20 rho_B g h
"""
import json
import math
import pathlib
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

root = pathlib.Path(__file__).resolve().parent.parent
exe = str(root / "build/bin/segmix")
out = root / "docs/figures"
out.mkdir(parents=True, exist_ok=True)


def segmix(*args):
    r = subprocess.run([exe, *args, "--json"], capture_output=True, text=True, cwd=root)
    if r.returncode != 0:
        sys.exit(r.stderr)
    return json.loads(r.stdout)


def e1(yt, lam, c0):
    """E1 in log form (docs/model.md section 3)."""
    log_a = (1 / lam + math.log1p(-math.exp((c0 - 1) / lam))) - (
        c0 / lam + math.log1p(-math.exp(-c0 / lam)))
    x = yt / lam - log_a
    return 1 / (1 + math.exp(-x)) if x >= 0 else math.exp(x) / (1 + math.exp(x))


def lam_of(j):
    c = j["case"]
    m, f = c["mixture"], c["flow"]
    d_bar = 0.5 * (m["d_S"] + m["d_L"])
    p_bar = j["overburden"] + 0.5 * j["lithostatic"]
    s = 0.26 * m["d_S"] * math.log(m["d_L"] / m["d_S"]) * math.sqrt(m["rho"] * f["gravity"] * d_bar / p_bar)
    return c["model"]["C_D"] * d_bar ** 2 / (s * f["height"])


fig, ax = plt.subplots(figsize=(5, 4))
for k in (0.2, 1, 10):
    j = segmix("steady", "--set", f"flow.overburden_lithostatic={k}", "--set", "numerics.cells=40")
    h = j["case"]["flow"]["height"]
    lam = lam_of(j)
    yt = [i / 200 for i in range(201)]
    ax.plot([e1(y, lam, 0.5) for y in yt], yt, "k-", lw=0.8)
    ax.plot(j["c"], [y / h for y in j["y"]], "o", ms=3, label=f"P = {k} rho_B g h, yR_f = {j['yR_final']:.3f}")
ax.set_xlabel("c (large grains)")
ax.set_ylabel("y / h")
ax.legend(fontsize=7)
ax.set_title("steady profiles (40 cells) vs E1 (lines)", fontsize=9)
fig.tight_layout()
fig.savefig(out / "steady_vs_E1.png", dpi=120)

fig, ax = plt.subplots(figsize=(5, 4))
ns, errs = [25, 50, 100, 200, 400], []
for n in ns:
    j = segmix("steady", "--set", f"numerics.cells={n}", "--set", "initial.c0=0.3")
    h, lam = j["case"]["flow"]["height"], lam_of(j)
    errs.append(max(abs(c - e1(y / h, lam, 0.3)) for y, c in zip(j["y"], j["c"])))
ax.loglog(ns, errs, "o-", label="max |c - E1|, c0 = 0.3")
ax.loglog(ns, [errs[0] * (ns[0] / n) ** 2 for n in ns], "k--", label="slope 2")
ax.set_xlabel("cells N")
ax.set_ylabel("max error")
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(out / "steady_convergence.png", dpi=120)

fig, ax = plt.subplots(figsize=(5, 4))
for name in sorted((root / "cases").glob("segregated_*.toml")):
    j = segmix("run", str(name.relative_to(root)))
    ax.plot(j["t"], j["yR"], label=name.stem.replace("segregated_", "").replace("_P20", ""))
ax.axhline(0, color="k", lw=0.5)
ax.set_xlabel("t [s]")
ax.set_ylabel("yR")
ax.set_title("initially segregated beds, P = 20 rho_B g h, gdot = 25 1/s", fontsize=9)
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(out / "segregated_P20.png", dpi=120)
print("wrote", ", ".join(p.name for p in sorted(out.glob("*.png"))))
