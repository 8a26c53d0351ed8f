#!/usr/bin/env python3
"""Screen candidate forms of the size closure's S(P, gdot) in seconds, before any is written
into segmix (docs/validation.md, "Screening closure forms on the prefactors").

Input: a table of effective prefactors (scripts/effective_prefactor.py --json), each run's A of
S = A P^(-1/2) that reproduces its plateau yR_f on its own bed. In mean-pressure mode a closure
S(P_mean, gdot) = K P^(-1/2) f(P_mean, gdot) reproduces a run exactly when
ln f = ln A_eff - ln K, so a form is judged by how well a + ln f fits ln A_eff over the
conditions. With

    p = ln(P_mean / P_ref),  P_ref = rho_bar g d_bar,
    gs = gdot sqrt(d_bar / g),  I = gs / sqrt(P_mean / P_ref)  (the inertial number),

the forms are (the first is segmix's four-constant closure of docs/model.md section 7.2:
`model.S_pressure_exponent` n, `_slope` c, `model.S_shear_exponent_growth` beta):

    sloped:            ln A = a + (1/2 - n - c ln gs) p - beta gs
    power law:         ln A = a + (1/2 - n) p - alpha ln gs
    inertial:          ln A = a + (1/2 - n - c ln I) p - beta gs
    inertial, bent:    ln A = a + (1/2 - n - c ln I - q ln^2 I) p - beta gs
    sloped, bent:      ln A = a + (1/2 - n - c ln gs - q ln^2 gs) p - beta gs
    sloped, curved in p:  ln A = a + (1/2 - n - c ln gs) p - (q + s ln gs) p^2 - beta gs
    n saturating in I:    ln A = a + (1/2 - n + dn / (1 + exp(2 (ln I - ln I_0)))) p - beta gs
    two regimes added:    A = e^a1 gs^-alpha1 + e^a2 e^((1/2 - n) p) gs^-alpha2 e^(-beta gs)
        (a slow-shear regime of the manuscript's P^(-1/2), whose S ~ 1/gdot is a segregation
        velocity S gdot independent of gdot, beside a fast one; also without e^(-beta gs), and
        with the slow regime's pressure exponent n1 free)
    sloped, exponential in gdot p:  ln A = a + (1/2 - n - c ln gs) p - beta gs - gamma gs p
    power, exponential in gdot p:   ln A = a + (1/2 - n) p - alpha ln gs - gamma gs p

The fills of one condition (same X, gdot and mean pressure: a deeper bed at the same X is
another condition) are one point: the mean of their ln A_eff, its
error the larger of their standard error and their mean fit error, floored at 1 %. Each form
is fitted by weighted least squares and held out by leave-one-out over the conditions; printed
per form are chi^2, the mean |held-out error| in A_eff (percent) and each condition's. This is a
screen, not the calibration: A_eff errors are not yR_f errors (near yR_f = 0.7 the index is
insensitive to S), so a form that screens well is then fitted with `segmix calibrate` on the
runs themselves.

    screen_closures.py PREFACTORS.json [--d_bar 0.003] [--rho_bar 2500] [--g 9.8]
"""
import argparse
import json
import math
import sys

import numpy as np
from scipy.optimize import least_squares


def conditions(table):
    """One point per (X, gdot, P_mean): mean ln A_eff of its fills and its error."""
    by_condition = {}
    for r in table["runs"]:
        by_condition.setdefault((r["X"], r["gdot"], round(r["P_mean"])), []).append(r)
    points = []
    for (x, gdot, _), runs in sorted(by_condition.items()):
        logs = [math.log(r["A_eff"]) for r in runs]
        spread = np.std(logs, ddof=1) / math.sqrt(len(logs)) if len(logs) > 1 else 0.0
        fit_error = np.mean([r["A_eff_error"] / r["A_eff"] for r in runs])
        points.append({"X": x, "gdot": gdot, "P_mean": runs[0]["P_mean"],
                       "ln_A": float(np.mean(logs)),
                       "sigma": max(spread, fit_error, 0.01)})
    return points


def forms(p, gs, ln_i):
    """name -> (model of ln A in the parameters, start values)."""
    ln_gs = np.log(gs)
    return {
        "sloped (segmix's four constants)":
            (lambda k: k[0] + (0.5 - k[1] - k[2] * ln_gs) * p - k[3] * gs, [0, 0.9, 0.1, 0.8]),
        "power law":
            (lambda k: k[0] + (0.5 - k[1]) * p - k[2] * ln_gs, [0, 0.9, 0.5]),
        "inertial":
            (lambda k: k[0] + (0.5 - k[1] - k[2] * ln_i) * p - k[3] * gs, [0, 0.9, 0.1, 0.8]),
        "inertial, bent":
            (lambda k: k[0] + (0.5 - k[1] - k[2] * ln_i - k[4] * ln_i**2) * p - k[3] * gs,
             [0, 0.9, 0.1, 0.8, 0]),
        "sloped, exponential in gdot p":
            (lambda k: k[0] + (0.5 - k[1] - k[2] * ln_gs) * p - k[3] * gs - k[4] * gs * p,
             [0, 0.9, 0.1, 0.8, 0]),
        "power, exponential in gdot p":
            (lambda k: k[0] + (0.5 - k[1]) * p - k[2] * ln_gs - k[3] * gs * p, [0, 0.9, 0.3, 0]),
        "sloped, bent":
            (lambda k: k[0] + (0.5 - k[1] - k[2] * ln_gs - k[4] * ln_gs**2) * p - k[3] * gs,
             [0, 0.9, 0.1, 0.8, 0]),
        "sloped, curved in p":
            (lambda k: k[0] + (0.5 - k[1] - k[2] * ln_gs) * p - (k[4] + k[5] * ln_gs) * p**2
             - k[3] * gs, [0, 0.9, 0.1, 0.8, 0, 0]),
        "two regimes added":
            (lambda k: np.log(np.exp(k[0] - k[1] * ln_gs)
                              + np.exp(k[2] + (0.5 - k[3]) * p - k[4] * ln_gs - k[5] * gs)),
             [-2.5, 1.0, 0.0, 0.9, 0.3, 0.5]),
        "two regimes added, power laws":
            (lambda k: np.log(np.exp(k[0] - k[1] * ln_gs)
                              + np.exp(k[2] + (0.5 - k[3]) * p - k[4] * ln_gs)),
             [-2.5, 1.0, 0.0, 0.9, 0.3]),
        "two regimes added, n1 free":
            (lambda k: np.log(np.exp(k[0] + (0.5 - k[6]) * p - k[1] * ln_gs)
                              + np.exp(k[2] + (0.5 - k[3]) * p - k[4] * ln_gs - k[5] * gs)),
             [-2.5, 1.0, 0.0, 0.9, 0.3, 0.5, 0.5]),
        "n saturating in I":
            (lambda k: k[0] + (0.5 - k[1] + k[2] / (1 + np.exp((ln_i - k[4]) / 0.5))) * p
             - k[3] * gs, [0, 0.9, 0.3, 0.8, -3.5]),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("prefactors")
    ap.add_argument("--d_bar", type=float, default=0.003)
    ap.add_argument("--rho_bar", type=float, default=2500.0)
    ap.add_argument("--g", type=float, default=9.8)
    args = ap.parse_args()
    points = conditions(json.load(open(args.prefactors)))
    ln_a = np.array([c["ln_A"] for c in points])
    weight = 1.0 / np.array([c["sigma"] for c in points])
    p_ref = args.rho_bar * args.g * args.d_bar
    p = np.log(np.array([c["P_mean"] for c in points]) / p_ref)
    gs = np.array([c["gdot"] for c in points]) * math.sqrt(args.d_bar / args.g)
    ln_i = np.log(gs) - 0.5 * p
    labels = [f"X{c['X']:g}/{c['gdot']:g}/{c['P_mean']:.0f}Pa" for c in points]
    print(f"{len(points)} conditions from {args.prefactors}; held-out error of A_eff, percent")
    for name, (model, start) in forms(p, gs, ln_i).items():
        def residuals(k, keep):
            return ((model(k) - ln_a) * weight)[keep]
        every = np.ones(len(points), bool)
        full = least_squares(residuals, start, args=(every,))
        held_out = []
        for i in range(len(points)):
            keep = every.copy()
            keep[i] = False
            k = least_squares(residuals, full.x, args=(keep,)).x
            held_out.append(math.expm1(model(k)[i] - ln_a[i]))
        held_out = np.array(held_out)
        print(f"{name}: {len(start)} constants, chi^2 {2 * full.cost:.1f}, held out mean "
              f"|error| {100 * np.mean(np.abs(held_out)):.1f} %, constants "
              + " ".join(f"{v:.3f}" for v in full.x))
        print("   " + " ".join(f"{lab} {100 * e:+.0f}" for lab, e in zip(labels, held_out)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
