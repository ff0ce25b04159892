#!/usr/bin/env python3
"""The error of one sixth-order lane step (src/nbody/lanes.rs, `reversion`) against the exact
root of the universal Kepler equation, in 40-digit arithmetic (mpmath): the measurement behind
`LANE_ACCEPT` = 4e-3.

    python3 validation/kepler/lane_step_error.py [--trials 3000] [--seed 3]

Random bound orbits (a 0.05-30 au, e 0-0.95, any phase, steps up to half a period, G Msun =
4 pi^2 au^3/yr^2), each from the lanes' fourth-order series guess and from the exact root
perturbed by up to 1e-2 (a later pass); only steps inside the lanes' series range
(|beta s^2| <= 1) are kept. Prints, for each acceptance threshold on |dn / s|, the largest
relative error of s after the step; and the Sun + 8 case (Mercury at dt = 8 d), whose guesses
must pass the threshold for the drift to take one pass.
Needs mpmath (pip install mpmath). Measured on 2026-12-24: 2138 steps; |dn/s| <= 4e-3: max
error 6.2e-18 of s; Mercury at 8 d: |dn/s| <= 2.0e-3, error after one step 1.7e-23.
"""
import argparse
import random

import mpmath as mp

mp.mp.dps = 40
MU = 4 * mp.pi ** 2


def g_functions(beta, s):
    """G0..G3 by their series (Stumpff functions), to far below double precision."""
    z = beta * s * s
    c = [mp.mpf(0)] * 4
    for k in range(40):
        f = (-z) ** k
        for n in range(4):
            c[n] += f / mp.factorial(2 * k + n)
    return c[0], s * c[1], s * s * c[2], s ** 3 * c[3]


def exact_root(h, r0, eta, zeta, beta, s):
    for _ in range(60):
        _, g1, g2, g3 = g_functions(beta, s)
        f = r0 * s + eta * g2 + zeta * g3 - h
        s -= f / (r0 + eta * g1 + zeta * g2)
    return s


def sixth_order_step(h, r0, eta, zeta, beta, s):
    """One lane pass: Newton change dn and the series-reversion step (as in lanes.rs)."""
    g0, g1, g2, g3 = g_functions(beta, s)
    t1 = r0 + eta * g1 + zeta * g2
    dn = (h - (r0 * s + eta * g2 + zeta * g3)) / t1
    a2 = (eta * g0 + zeta * g1) / t1 / 2
    a3 = (zeta * g0 - beta * eta * g1) / t1 / 6
    a4, a5, a6 = -beta * a2 / 12, -beta * a3 / 20, beta ** 2 * a2 / 360
    b = [0, 1, -a2, 2 * a2 ** 2 - a3, -5 * a2 ** 3 + 5 * a2 * a3 - a4,
         14 * a2 ** 4 - 21 * a2 ** 2 * a3 + 6 * a2 * a4 + 3 * a3 ** 2 - a5,
         -42 * a2 ** 5 + 84 * a2 ** 3 * a3 - 28 * a2 ** 2 * a4 - 28 * a2 * a3 ** 2
         + 7 * a2 * a5 + 7 * a3 * a4 - a6]
    return s + sum(b[k] * dn ** k for k in range(1, 7)), dn


def orbit(a, e, mean_anomaly):
    ecc_anom = mean_anomaly
    for _ in range(100):
        ecc_anom = mean_anomaly + e * mp.sin(ecc_anom)
    r0 = a * (1 - e * mp.cos(ecc_anom))
    eta = mp.sqrt(MU * a) * e * mp.sin(ecc_anom)
    beta = 2 * MU / r0 - MU * (2 / r0 - 1 / a)
    return r0, eta, MU - beta * r0, beta


def series_guess(h, r0, eta, zeta, beta):
    """The lanes' fourth-order guess (lanes.rs drift_setup), rounded to double."""
    uu = h / r0
    k2, k3, k4 = eta / r0 / 2, zeta / r0 / 6, -beta * eta / r0 / 24
    a3 = 2 * k2 * k2 - k3
    a4 = 5 * k2 * (k3 - k2 * k2) - k4
    return mp.mpf(float(uu * (1 + uu * (-k2 + uu * (a3 + uu * a4)))))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=3000)
    ap.add_argument("--seed", type=int, default=3)
    args = ap.parse_args()
    rng = random.Random(args.seed)
    rows = []
    for _ in range(args.trials):
        a, e = mp.mpf(rng.uniform(0.05, 30)), mp.mpf(rng.uniform(0, 0.95))
        h = 2 * mp.pi * mp.sqrt(a ** 3 / MU) * mp.mpf(rng.uniform(-0.5, 0.5))
        r0, eta, zeta, beta = orbit(a, e, mp.mpf(rng.uniform(0, 6.283)))
        sg = series_guess(h, r0, eta, zeta, beta)
        se = exact_root(h, r0, eta, zeta, beta, sg)
        if abs(beta * se * se) > 1:
            continue
        for s0 in (sg, se * (1 + mp.mpf(rng.uniform(-1e-2, 1e-2)))):
            s1, dn = sixth_order_step(h, r0, eta, zeta, beta, s0)
            rows.append((float(abs(dn / s0)), float(abs((s1 - se) / se))))
    print(f"{len(rows)} steps inside |beta s^2| <= 1")
    for t in (4e-3, 2e-3, 1e-3):
        sel = [err for q, err in rows if q <= t]
        print(f"|dn/s| <= {t:.0e}: {len(sel)} steps, max relative error of s {max(sel):.2e}")
    worst_q = worst_err = 0.0
    for i in range(64):
        r0, eta, zeta, beta = orbit(mp.mpf("0.387"), mp.mpf("0.2056"), 2 * mp.pi * i / 64)
        h = mp.mpf(8) / mp.mpf("365.25")
        sg = series_guess(h, r0, eta, zeta, beta)
        se = exact_root(h, r0, eta, zeta, beta, sg)
        s1, dn = sixth_order_step(h, r0, eta, zeta, beta, sg)
        worst_q = max(worst_q, float(abs(dn / sg)))
        worst_err = max(worst_err, float(abs((s1 - se) / se)))
    print(f"Mercury at 8 d from the series guess: |dn/s| <= {worst_q:.2e}, error after one step {worst_err:.2e}")


if __name__ == "__main__":
    main()
