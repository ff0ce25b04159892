#!/usr/bin/env python3
"""Peer benchmark: REBOUND WHFast (Rein & Tamayo 2015) on the set-ups of milank's N-body tests.

Times ns per step and measures the relative energy error for
  - Sun + 8 planets from data/solar_system_j2000_de421.csv (DE421, barycentric J2000
    ecliptic), dt = 8 d;
  - Kepler-62 (star 0.69 Msun, planets b..f as Jacobi elements, mean anomalies 0),
    dt = P_b / 20;
each without a corrector and with corrector 11, in REBOUND's lazy mode (safe_mode = 0), the
same scheme as milank::nbody::Simulation::step. Units: au, Msun, yr with
G = (k * 365.25)^2, k the Gaussian constant (as milank::constants::G_AU3_MSUN_YR2).

Usage: python3 validation/peers/rebound_whfast_bench.py [--steps N] [--energy-years T]
Needs the pip package `rebound` (tested with 5.2.2). Prints a table.
"""
import argparse
import math
import os
import sys
import time

try:
    import rebound
except ImportError:  # pragma: no cover
    rebound = None  # the other peer scripts import the constants below without it

# Shared by the peer scripts (the one copy): units au, Msun, yr with G = (k * 365.25)^2, k the
# Gaussian constant (as milank::constants::G_AU3_MSUN_YR2).
K_GAUSS = 0.01720209895
DAYS_PER_YEAR = 365.25
G = (K_GAUSS * DAYS_PER_YEAR) ** 2
MEARTH_MSUN = 3.0034893e-6
AU_M = 1.495978707e11
C_AU_YR = 299792458.0 * DAYS_PER_YEAR * 86400.0 / AU_M
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def solar_system():
    sim = rebound.Simulation()
    sim.G = G
    path = os.path.join(ROOT, "data", "solar_system_j2000_de421.csv")
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith("#") or line.startswith("name,"):
                continue
            c = line.split(",")
            m, x, y, z, vx, vy, vz = (float(v) for v in c[2:9])
            sim.add(m=m, x=x, y=y, z=z, vx=vx * DAYS_PER_YEAR, vy=vy * DAYS_PER_YEAR, vz=vz * DAYS_PER_YEAR)
    sim.dt = 8.0 / DAYS_PER_YEAR
    return sim


# Kepler-62 A, Deitrick et al. (2018) Table 1: masses (Earth masses), a (au), e, i, varpi,
# Omega (deg); star 0.69 Msun.
K62_STAR = 0.69
K62_M = [2.72, 0.136, 14.0, 6.324, 3.648]
K62_A = [0.0553, 0.0929, 0.12, 0.427, 0.718]
K62_E = [0.071, 0.187, 0.095, 0.13, 0.094]
K62_INC = [0.6138, 0.1138, 0.1138, 0.1662, 0.08615]
K62_VARPI = [268.175, 228.074, 241.127, 42.615, 6.277]
K62_LONGA = [270.002, 270.011, 270.012, 89.992, 89.984]


def kepler62():
    sim = rebound.Simulation()
    sim.G = G
    sim.add(m=K62_STAR)
    d = math.pi / 180.0
    for k in range(5):
        # primary=None: Jacobi elements (about the centre of mass of the interior bodies).
        sim.add(m=K62_M[k] * MEARTH_MSUN, a=K62_A[k], e=K62_E[k], inc=K62_INC[k] * d,
                Omega=K62_LONGA[k] * d, pomega=K62_VARPI[k] * d, M=0.0)
    sim.move_to_com()
    sim.dt = sim.particles[1].P / 20.0
    return sim


def configure(sim, corrector):
    sim.integrator = "whfast"
    sim.integrator.corrector = corrector
    sim.integrator.safe_mode = 0


def ns_per_step(make, corrector, steps, repeats=3):
    best = float("inf")
    for _ in range(repeats):
        sim = make()
        configure(sim, corrector)
        sim.steps(10)
        t0 = time.perf_counter()
        sim.steps(steps)
        best = min(best, (time.perf_counter() - t0) / steps * 1e9)
    return best


def energy_error(make, corrector, years, n_out=1000):
    sim = make()
    configure(sim, corrector)
    e0 = sim.energy()
    errs = []
    for k in range(1, n_out + 1):
        sim.integrate(years * k / n_out, exact_finish_time=0)
        errs.append(abs((sim.energy() - e0) / e0))
    errs.sort()
    return errs[-1], errs[len(errs) // 2]


def main():
    if rebound is None:
        sys.exit("rebound is not installed: pip install rebound")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=200000, help="steps per timing (default 200000)")
    ap.add_argument("--energy-years", type=float, default=100.0,
                    help="length of the energy-error runs, yr (default 100; 0 skips them)")
    args = ap.parse_args()
    print(f"REBOUND {rebound.__version__}, WHFast lazy (safe_mode=0), best of 3 timings of {args.steps} steps")
    print(f"{'system':<14} {'dt':>12} {'corrector':>9} {'ns/step':>9} {'max|dE/E|':>11} {'median':>10}")
    for name, make in (("Sun+8", solar_system), ("Kepler-62", kepler62)):
        dt = make().dt
        for corr in (0, 11):
            ns = ns_per_step(make, corr, args.steps)
            if args.energy_years > 0:
                mx, med = energy_error(make, corr, args.energy_years)
                es = f"{mx:11.3e} {med:10.3e}"
            else:
                es = f"{'-':>11} {'-':>10}"
            print(f"{name:<14} {dt * DAYS_PER_YEAR:9.4f} d {corr:>9} {ns:9.1f} {es}")
    if args.energy_years > 0:
        print(f"(energy errors over {args.energy_years:g} yr, 1000 outputs)")


if __name__ == "__main__":
    main()
