#!/usr/bin/env python3
"""REBOUND WHFast energy error of Kepler-62 A against the step and the initial phases.

The issue's bar for milank (max |dE/E| <= 2e-11 over 1e5 yr at dt = P_b/20, corrector 11)
is quoted as "WHFast reaches 1.9e-11". This script measures what WHFast reaches here, on
the elements of Deitrick et al. (2018) Table 1 (set A; the paper gives no mean anomalies):

  - dt = P_b/10, /20, /40 over 1e4 yr (Jacobi elements, M = 0): how the error scales;
  - 1e5 yr at P_b/20 for several initial phases: Jacobi M = 0 (milank's tests), heliocentric
    M = 0, all mean longitudes 0, and three sets of random mean anomalies (seeds 1-3);
  - 1e5 yr at P_b/40 (Jacobi, M = 0), the set-up of milank's kepler62_energy_1e5_yr_half_step.

Each run: corrector 11, lazy (safe_mode 0), no GR, |dE/E| at 400 synchronised outputs (200
for the 1e4-yr runs); max, median, last. Writes data/peers/rebound_kepler62_energy.json.

    python3 validation/peers/rebound_kepler62_energy.py      # ~12 min on one core

Needs `pip install rebound` (tested with 5.2.2).
"""
import datetime
import json
import math
import os
import random
import sys
import time

try:
    import rebound
except ImportError:  # pragma: no cover
    sys.exit("rebound is not installed: pip install rebound")

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from rebound_whfast_bench import (  # noqa: E402
    G, K62_A as A, K62_E as E, K62_INC as INC, K62_LONGA as LONGA, K62_M as M, K62_STAR,
    K62_VARPI as VARPI, MEARTH_MSUN, ROOT)


def kepler62(phases):
    """phases: 'jacobi_M0' | 'helio_M0' | 'lambda0' | 'random<seed>'."""
    sim = rebound.Simulation()
    sim.G = G
    sim.add(m=K62_STAR)
    d = math.pi / 180.0
    rng = random.Random(int(phases[6:]) if phases.startswith("random") else 0)
    for k in range(5):
        kw = dict(m=M[k] * MEARTH_MSUN, a=A[k], e=E[k], inc=INC[k] * d, Omega=LONGA[k] * d,
                  pomega=VARPI[k] * d)
        if phases == "helio_M0":
            kw.update(primary=sim.particles[0], M=0.0)
        elif phases == "lambda0":
            kw["l"] = 0.0
        elif phases.startswith("random"):
            kw["M"] = rng.uniform(0.0, 2.0 * math.pi)
        else:
            kw["M"] = 0.0
        sim.add(**kw)
    sim.move_to_com()
    return sim


def run(phases, steps_per_pb, years, n_out):
    sim = kepler62(phases)
    sim.dt = sim.particles[1].P / steps_per_pb
    sim.integrator = "whfast"
    sim.integrator.corrector = 11
    sim.integrator.safe_mode = 0
    e0 = sim.energy()
    errs = []
    t0 = time.process_time()
    for k in range(1, n_out + 1):
        sim.integrate(years * k / n_out, exact_finish_time=0)
        errs.append(abs((sim.energy() - e0) / e0))
    s = sorted(errs)
    r = {"phases": phases, "dt": f"P_b/{steps_per_pb:g}", "years": years, "outputs": n_out,
         "max": s[-1], "median": s[n_out // 2], "last": errs[-1],
         "cpu_seconds": round(time.process_time() - t0, 1)}
    print(f"{phases:10s} {r['dt']:8s} {years:8.0e} yr: max {r['max']:.3e} median {r['median']:.3e} "
          f"last {r['last']:.3e} ({r['cpu_seconds']} s)", flush=True)
    return r


def main():
    rows = [run("jacobi_M0", n, 1e4, 200) for n in (10, 20, 40)]
    for ph in ("jacobi_M0", "helio_M0", "lambda0", "random1", "random2", "random3"):
        rows.append(run(ph, 20, 1e5, 400))
    rows.append(run("jacobi_M0", 40, 1e5, 400))
    out = os.path.join(ROOT, "data", "peers", "rebound_kepler62_energy.json")
    with open(out, "w") as f:
        json.dump({
            "source": f"REBOUND {rebound.__version__} WHFast, corrector 11, safe_mode 0, no GR; "
                      "Kepler-62 A (Deitrick et al. 2018 Table 1)",
            "command": "python3 validation/peers/rebound_kepler62_energy.py",
            "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "rows": rows,
        }, f, indent=1)
        f.write("\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
