"""REBOUND WHFast reference for the outer solar-system fundamental frequencies.

Integrates the Sun and eight planets from data/solar_system_j2000_de421.csv (DE421 J2000
barycentric states) 10 Myr (or --myr) into the past with WHFast (dt = -8 d, corrector 11, Jacobi, no GR),
samples heliocentric osculating h, k, p, q every kyr, and finds the leading lines of k + i h
and q + i p by a frequency analysis (Hann window, FFT peak refined by maximising the windowed
projection, joint least squares). Writes data/peers/rebound_solar_<N>myr_freqs.json.

    python3 validation/peers/rebound_solar_freqs.py             # 10 Myr, ~11 min on one core
    python3 validation/peers/rebound_solar_freqs.py --myr 20    # 20 Myr, ~22 min

Why 20 Myr: Neptune's k + i h has a line at 0.7865 arcsec/yr, 1.7% of g8's amplitude and
0.11 arcsec/yr from g8 (less than the 0.13 arcsec/yr resolution of 10 Myr), so a 10-Myr
window moves g8 by up to 2e-3 depending on where it sits; 20 Myr resolves the pair.

Needs `pip install rebound numpy scipy`.
"""
import csv, json, sys, time, datetime, os
try:
    import rebound
    import numpy as np
    from scipy.optimize import minimize_scalar
except ImportError as e:
    sys.exit(f"rebound_solar_freqs.py: needs rebound, numpy, scipy ({e})")

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
ARCSEC = 206264.80624709636


def load():
    rows = [r for r in csv.reader(l for l in open(os.path.join(ROOT, "data/solar_system_j2000_de421.csv")) if not l.startswith("#"))]
    return rows[1:]


def naff(x, dt, n=6):
    t = np.arange(len(x)) * dt
    w = 0.5 * (1 - np.cos(2 * np.pi * t / t[-1]))
    res = x.astype(complex).copy()
    fs = []
    for _ in range(n):
        F = np.fft.fft(res * w, 8 * len(x))
        fr = np.fft.fftfreq(8 * len(x), dt) * 2 * np.pi
        k = np.argmax(np.abs(F))
        f0, df = fr[k], fr[1] - fr[0]
        g = lambda f: -abs(np.sum(res * w * np.exp(-1j * f * t)))
        fs.append(minimize_scalar(g, bounds=(f0 - df, f0 + df), method="bounded", options={"xatol": 1e-16}).x)
        E = np.array([np.exp(1j * ff * t) for ff in fs]).T
        c, *_ = np.linalg.lstsq(E * w[:, None], x * w, rcond=None)
        res = x - E @ c
    return [f * ARCSEC for f in fs]


def main():
    import argparse
    ap = argparse.ArgumentParser()
    ap.add_argument("--myr", type=int, default=10, help="span into the past, Myr (default 10)")
    myr = ap.parse_args().myr
    sim = rebound.Simulation()
    sim.G = 0.01720209895 ** 2  # au^3 / (Msun day^2)
    for r in load():
        sim.add(m=float(r[2]), x=float(r[3]), y=float(r[4]), z=float(r[5]), vx=float(r[6]), vy=float(r[7]), vz=float(r[8]))
    sim.integrator = "whfast"
    sim.dt = -8.0
    sim.integrator.corrector = 11
    sim.integrator.safe_mode = 0
    sim.move_to_com()
    n, span = 1000 * myr + 1, -myr * 1e6 * 365.25
    out = np.zeros((n, 8, 4))
    t0 = time.time()
    for i in range(n):
        sim.integrate(i * span / (n - 1), exact_finish_time=0)
        for j in range(1, 9):
            o = sim.particles[j].orbit(primary=sim.particles[0])
            out[i, j - 1] = [o.e * np.sin(o.pomega), o.e * np.cos(o.pomega), np.sin(o.inc / 2) * np.sin(o.Omega), np.sin(o.inc / 2) * np.cos(o.Omega)]
    secs = time.time() - t0
    out = out[::-1]
    names = ["Mercury", "Venus", "Earth", "Mars", "Jupiter", "Saturn", "Uranus", "Neptune"]
    want = {"g5": (4, "g", 4.2575), "g6": (5, "g", 28.2450), "g7": (6, "g", 3.0879), "g8": (7, "g", 0.6730),
            "s6": (5, "s", -26.348), "s7": (6, "s", -2.9925), "s8": (7, "s", -0.6917)}
    values = {}
    for label, (j, kind, la) in want.items():
        h, k, p, q = out[:, j, 0], out[:, j, 1], out[:, j, 2], out[:, j, 3]
        lines = naff(k + 1j * h if kind == "g" else q + 1j * p, 1000.0)
        values[label] = min(lines, key=lambda f: abs(f - la))
        print(f"{label} ({names[j]}): {values[label]:.5f} arcsec/yr, La2004 {la} ({(values[label] - la) / abs(la):+.1e})")
    json.dump({
        "source": f"REBOUND {rebound.__version__} WHFast, dt = -8 d, corrector 11, DE421 J2000 states, {myr} Myr into the past, heliocentric elements every kyr",
        "command": "python3 validation/peers/rebound_solar_freqs.py" + ("" if myr == 10 else f" --myr {myr}"),
        "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "run_seconds": round(secs, 1),
        "values_arcsec_yr": values,
    }, open(os.path.join(ROOT, f"data/peers/rebound_solar_{myr}myr_freqs.json"), "w"), indent=1)


if __name__ == "__main__":
    main()
