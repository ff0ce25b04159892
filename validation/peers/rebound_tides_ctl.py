#!/usr/bin/env python3
"""REBOUNDx `tides_constant_time_lag` on a close-in hot Jupiter, as peer data for milank's
N-body tides (crates/milank/src/nbody/tides.rs; held to it by tests/nbody_tides.rs).

    python3 validation/peers/rebound_tides_ctl.py [--out data/peers/rebound_tides_ctl.csv]

The system is the one of tests/nbody_tides.rs: a Sun-like star (1 Msun, R = 0.00465 au,
k2 = 0.03, tau = 1e-4 yr, spin period 10 d along +z) and a Jupiter (1e-3 Msun, R = 4.779e-4
au, k2 = 0.3, tau = 3e-5 yr, spin 0.5 n0 along +z) at a = 0.025 au, e = 0.1, in the x-y
plane, M = 0 (REBOUND's default Jacobi elements; for one planet those are heliocentric
with mu = G (m0 + m1)), barycentre at rest. Units au, Msun, Julian yr with milank's
G = (k 365.25)^2, k Gauss's constant (REBOUND's own units would give a slightly different G).

Both tides are REBOUNDx's (`tctl_k2`, `tctl_tau`, `OmegaMag` on each particle, `r` its
radius). Two integrations over 50 x 10000 steps of dt = P0/20.3 (~97 yr, a decays by ~2.5%):

  - IAS15 (adaptive, default epsilon), outputs at exactly t_k = k 10000 dt;
  - WHFast (dt, corrector 11, the map milank's default Jacobi map mirrors), outputs at the
    same t_k (multiples of dt, so no partial step).

Writes a CSV: header lines starting with `#` (command, versions, date, parameters, run
times), then `time_yr,a_ias15_au,e_ias15,a_whfast_au,e_whfast` with the planet's
heliocentric osculating a and e (`orbit(primary=star)`), printed with repr (17 digits).

Needs `pip install rebound reboundx` (run with REBOUND 5.2.5, REBOUNDx 5.1.0).
"""
import argparse
import datetime
import math
import os
import sys
import time

try:
    import rebound
    import reboundx
except ImportError:  # pragma: no cover
    sys.exit("rebound / reboundx are not installed: pip install rebound reboundx")

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
G = (0.01720209895 * 365.25) ** 2
M_STAR, R_STAR, K2_STAR, TAU_STAR, P_STAR = 1.0, 0.00465, 0.03, 1e-4, 10.0 / 365.25
M_P, R_P, K2_P, TAU_P, SPIN_OVER_N = 1e-3, 4.779e-4, 0.3, 3e-5, 0.5
A0, E0 = 0.025, 0.1
STEPS_PER_ORBIT = 20.3
STEPS_PER_OUTPUT = 10000
OUTPUTS = 50


def n0():
    return math.sqrt(G * (M_STAR + M_P) / A0 ** 3)


def dt():
    return 2.0 * math.pi / n0() / STEPS_PER_ORBIT


def system(integrator):
    sim = rebound.Simulation()
    sim.G = G
    sim.add(m=M_STAR, r=R_STAR)
    sim.add(m=M_P, r=R_P, a=A0, e=E0, inc=0.0, Omega=0.0, omega=0.0, M=0.0)
    sim.move_to_com()
    rebx = reboundx.Extras(sim)
    tides = rebx.load_force("tides_constant_time_lag")
    rebx.add_force(tides)
    ps = sim.particles
    ps[0].params["tctl_k2"] = K2_STAR
    ps[0].params["tctl_tau"] = TAU_STAR
    ps[0].params["OmegaMag"] = 2.0 * math.pi / P_STAR
    ps[1].params["tctl_k2"] = K2_P
    ps[1].params["tctl_tau"] = TAU_P
    ps[1].params["OmegaMag"] = SPIN_OVER_N * n0()
    sim.integrator = integrator
    if integrator == "whfast":
        sim.dt = dt()
        sim.integrator.corrector = 11
    return sim, rebx


def run(integrator):
    sim, rebx = system(integrator)
    rows = []
    t0 = time.process_time()
    for k in range(OUTPUTS + 1):
        t = k * STEPS_PER_OUTPUT * dt()
        if integrator == "ias15":
            sim.integrate(t, exact_finish_time=1)
        elif k > 0:
            # Without exact finish WHFast stops on the first step at or after the target.
            sim.integrate(t - 0.5 * dt(), exact_finish_time=0)
        o = sim.particles[1].orbit(primary=sim.particles[0])
        rows.append((sim.t, o.a, o.e))
    cpu = time.process_time() - t0
    print(f"{integrator}: a {rows[0][1]:.9f} -> {rows[-1][1]:.9f} au, "
          f"e {rows[0][2]:.7f} -> {rows[-1][2]:.7f} ({cpu:.1f} CPU s)", flush=True)
    return rows, cpu, rebx


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "data", "peers", "rebound_tides_ctl.csv"))
    args = ap.parse_args()
    ias, cpu_ias, _ = run("ias15")
    whf, cpu_whf, _ = run("whfast")
    for (ti, _, _), (tw, _, _) in zip(ias, whf):
        if abs(ti - tw) > 1e-9 * max(1.0, abs(ti)):
            sys.exit(f"output times differ: IAS15 {ti!r}, WHFast {tw!r}")
    with open(args.out, "w") as f:
        f.write(f"# REBOUND {rebound.__version__}, REBOUNDx {reboundx.__version__}: "
                "tides_constant_time_lag, run by: python3 validation/peers/rebound_tides_ctl.py\n")
        f.write(f"# date: {datetime.datetime.now(datetime.timezone.utc).isoformat()}\n")
        f.write(f"# G = {G!r} au^3 Msun^-1 yr^-2; star m = {M_STAR}, r = {R_STAR} au, "
                f"tctl_k2 = {K2_STAR}, tctl_tau = {TAU_STAR} yr, OmegaMag = 2 pi / ({P_STAR!r} yr)\n")
        f.write(f"# planet m = {M_P}, r = {R_P} au, tctl_k2 = {K2_P}, tctl_tau = {TAU_P} yr, "
                f"OmegaMag = {SPIN_OVER_N} n0 = {SPIN_OVER_N * n0()!r} rad/yr; a = {A0} au, "
                f"e = {E0}, inc = Omega = omega = M = 0 (Jacobi elements), move_to_com\n")
        f.write(f"# IAS15 default epsilon, exact_finish_time=1 ({cpu_ias:.1f} CPU s); WHFast dt = "
                f"P0/{STEPS_PER_ORBIT} = {dt()!r} yr, corrector 11 ({cpu_whf:.1f} CPU s); "
                f"outputs every {STEPS_PER_OUTPUT} dt; heliocentric osculating elements\n")
        f.write("time_yr,a_ias15_au,e_ias15,a_whfast_au,e_whfast\n")
        for (t, a, e), (_, aw, ew) in zip(ias, whf):
            f.write(f"{t!r},{a!r},{e!r},{aw!r},{ew!r}\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
