#!/usr/bin/env python3
"""REBOUND reference secular frequencies of Kepler-62 (mass set A) with GR on every planet.

    python3 validation/peers/rebound_kepler62_freqs.py [--years 330000] [--sample-years 20]
        [--samples FILE.npz] [--analyze-only] [--milank target/release/milank]
        [--out data/peers/rebound_kepler62_A_gr_all_freqs.json]

1. Integrates Kepler-62 A (Deitrick et al. 2018, Table 1: star 0.69 Msun; b..f as Jacobi
   elements, REBOUND's default for sim.add without primary; mean anomalies 0) with REBOUND
   WHFast (Jacobi, corrector 11, safe_mode 0) and REBOUNDx `gr_potential` with the star as
   gr_source (the potential acts on every planet), dt = P_b/20, for --years (default 330 kyr,
   ~4.2e8 steps: ~5-10 min on one core), sampling every --sample-years (default 20 yr) the
   heliocentric osculating elements rotated into the invariable plane (normal to the initial
   total angular momentum). The samples go to --samples (npz) so that --analyze-only can redo
   the analysis without integrating.
2. Frequency analysis (NAFF, Laskar 1988, written here with numpy + scipy.optimize) of
   k + i h = e exp(i varpi) and q + i p = sin(i/2) exp(i Omega) per planet: Hann window, the
   FFT peak refined by maximising |sum x w exp(-i 2 pi f t)|, the line subtracted, repeated.
3. Mode labels as milank's (`milank eigen`: mode i is the eigenvector dominated by body i).
   Each candidate line (the leading lines of every body, merged) is projected onto every
   body's series, giving its per-body amplitude vector (its mode shape). Lines are assigned
   one-to-one to milank's Laplace-Lagrange modes of the same case with GR on every planet
   (`milank eigen --body X --json` on a temp copy: frequencies and per-body amplitudes) by a
   linear assignment on shape (cosine), frequency (|ln f/f_LL2|, same sign) and strength.
   Without milank, per body the strongest line it dominates (also written as
   `by_dominance_only`: the light planet c then claims d's mode too). s = 0 (the invariable
   plane, d's mode in milank's numbering) has no line: null. Also the relative energy error
   of the samples (kinetic + Newtonian + GR potential, computed here).

Units: au, Msun, yr, G = (k * 365.25)^2 with k the Gaussian constant (as milank), c in au/yr.
Frequencies in arcsec/yr, signed (apsidal precession > 0, nodal regression < 0).
Needs rebound (tested 5.2.2), reboundx (5.1.0), numpy, scipy. Not used by cargo test.
"""

import argparse
import datetime
import json
import os
import platform
import shlex
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.optimize import minimize_scalar

ARCSEC_PER_CYCLE = 1296000.0
NAMES = ["b", "c", "d", "e", "f"]

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
# Units and Kepler-62 A's elements: the one copy, in rebound_whfast_bench.py (importable
# without rebound, so --analyze-only still needs only numpy and scipy).
from rebound_whfast_bench import (  # noqa: E402
    C_AU_YR, DAYS_PER_YEAR, G, K62_A as A_AU, K62_E as ECC, K62_INC as INC_DEG,
    K62_LONGA as LONGA_DEG, K62_M as MASS_ME, K62_STAR as STAR, K62_VARPI as VARPI_DEG,
    MEARTH_MSUN, ROOT as REPO)


# ---------------------------------------------------------------- integration

def make_sim():
    import rebound
    import reboundx
    sim = rebound.Simulation()
    sim.G = G
    sim.add(m=STAR)
    d = np.pi / 180.0
    for k in range(5):
        sim.add(m=MASS_ME[k] * MEARTH_MSUN, a=A_AU[k], e=ECC[k], inc=INC_DEG[k] * d,
                Omega=LONGA_DEG[k] * d, pomega=VARPI_DEG[k] * d, M=0.0)
    sim.move_to_com()
    sim.integrator = "whfast"
    sim.integrator.coordinates = "jacobi"
    sim.integrator.corrector = 11
    sim.integrator.safe_mode = 0
    sim.dt = sim.particles[1].P / 20.0
    rebx = reboundx.Extras(sim)
    gr = rebx.load_force("gr_potential")
    rebx.add_force(gr)
    gr.params["c"] = C_AU_YR
    sim.particles[0].params["gr_source"] = 1
    return sim, rebx, gr


def invariable_rotation(m, x, v):
    """Smallest rotation taking the total angular momentum to +z (Rodrigues)."""
    L = np.sum(m[:, None] * np.cross(x, v), axis=0)
    n = L / np.linalg.norm(L)
    z = np.array([0.0, 0.0, 1.0])
    ax = np.cross(n, z)
    s = np.linalg.norm(ax)
    c = float(np.dot(n, z))
    if s < 1e-15:
        return np.eye(3)
    ax /= s
    K = np.array([[0, -ax[2], ax[1]], [ax[2], 0, -ax[0]], [-ax[1], ax[0], 0]])
    return np.eye(3) + s * K + (1 - c) * (K @ K)


def state(sim):
    n = sim.N
    x = np.zeros((n, 3))
    v = np.zeros((n, 3))
    sim.serialize_particle_data(xyz=x, vxvyvz=v)
    m = np.array([sim.particles[i].m for i in range(n)])
    return m, x, v


def integrate(years, sample_years, path):
    sim, rebx, gr = make_sim()  # noqa: F841 (rebx must stay alive)
    m, x, v = state(sim)
    R = invariable_rotation(m, x, v)
    nsamp = int(round(years / sample_years)) + 1
    t = np.zeros(nsamp)
    X = np.zeros((nsamp, sim.N, 3))
    V = np.zeros((nsamp, sim.N, 3))
    load0 = os.getloadavg()
    t0 = time.perf_counter()
    c0 = time.process_time()
    for k in range(nsamp):
        if k:
            sim.integrate(k * sample_years, exact_finish_time=0)
            sim.synchronize()
        m, x, v = state(sim)
        t[k] = sim.t
        X[k] = x @ R.T
        V[k] = v @ R.T
        if k % 2000 == 0 and k:
            el = time.perf_counter() - t0
            print(f"  t = {sim.t:.0f} yr, {el:.0f} s wall, eta {el * (nsamp - k) / k:.0f} s",
                  file=sys.stderr, flush=True)
    info = {
        "wall_s": time.perf_counter() - t0,
        "cpu_s": time.process_time() - c0,
        "steps": int(round(sim.t / sim.dt)),
        "loadavg_before": [round(x, 2) for x in load0],
        "loadavg_after": [round(x, 2) for x in os.getloadavg()],
        "dt_yr": sim.dt,
        "rotation": R.tolist(),
    }
    np.savez_compressed(path, t=t, x=X, v=V, m=m, info=json.dumps(info))
    return path


def energy(m, X, V):
    """Total energy per sample: kinetic + Newtonian + the GR potential of the star on every
    planet, U = -3 (G M*)^2 m / (c^2 r^2) (REBOUNDx gr_potential), Msun au^2/yr^2."""
    ke = 0.5 * np.sum(m[None, :] * np.sum(V * V, axis=-1), axis=1)
    pe = np.zeros(X.shape[0])
    n = m.size
    for i in range(n):
        for j in range(i + 1, n):
            pe -= G * m[i] * m[j] / np.linalg.norm(X[:, i] - X[:, j], axis=-1)
    r2 = np.sum((X[:, 1:] - X[:, :1]) ** 2, axis=-1)
    pe -= np.sum(3.0 * (G * m[0]) ** 2 * m[None, 1:] / (C_AU_YR ** 2 * r2), axis=1)
    return ke + pe


# ---------------------------------------------------------------- elements

def hkpq(t, m, X, V, frame="heliocentric"):
    """k + i h and q + i p per planet, shape (nplanets, nsamples)."""
    n = m.size
    if frame == "heliocentric":
        r = X[:, 1:, :] - X[:, :1, :]
        u = V[:, 1:, :] - V[:, :1, :]
        mu = G * (m[0] + m[1:])
    else:  # Jacobi
        r = np.zeros_like(X[:, 1:, :])
        u = np.zeros_like(r)
        cm_x = m[0] * X[:, 0, :]
        cm_v = m[0] * V[:, 0, :]
        mint = m[0]
        for i in range(1, n):
            r[:, i - 1] = X[:, i] - cm_x / mint
            u[:, i - 1] = V[:, i] - cm_v / mint
            cm_x = cm_x + m[i] * X[:, i]
            cm_v = cm_v + m[i] * V[:, i]
            mint += m[i]
        mu = G * np.cumsum(m)[1:]
    mu = mu[None, :, None]
    h = np.cross(r, u)
    hn = np.linalg.norm(h, axis=-1, keepdims=True)
    nvec = h / hn
    evec = np.cross(u, h) / mu - r / np.linalg.norm(r, axis=-1, keepdims=True)
    # node line and inclination
    sin_i = np.hypot(nvec[..., 0], nvec[..., 1])
    cos_i = nvec[..., 2]
    inc = np.arctan2(sin_i, cos_i)
    longa = np.arctan2(nvec[..., 0], -nvec[..., 1])
    N = np.stack([np.cos(longa), np.sin(longa), np.zeros_like(longa)], axis=-1)
    ecc = np.linalg.norm(evec, axis=-1)
    omega = np.arctan2(np.sum(evec * np.cross(nvec, N), axis=-1), np.sum(evec * N, axis=-1))
    varpi = longa + omega
    z = ecc * np.exp(1j * varpi)
    zeta = np.sin(inc / 2) * np.exp(1j * longa)
    return z.T, zeta.T


# ---------------------------------------------------------------- NAFF

def naff(t, x, nlines=8, pad=8):
    """Leading lines of the complex series x(t): list of (freq cycles/yr, complex amplitude)."""
    t = np.asarray(t, float)
    x = np.array(x, complex)
    T = t[-1] - t[0]
    tt = t - t[0]
    w = 0.5 * (1.0 - np.cos(2 * np.pi * tt / T))
    sw = w.sum()
    dt = T / (t.size - 1)
    nfft = 1 << int(np.ceil(np.log2(t.size * pad)))
    freqs = np.fft.fftfreq(nfft, d=dt)
    df = freqs[1]
    lines = []
    for _ in range(nlines):
        spec = np.abs(np.fft.fft(x * w, nfft))
        f0 = freqs[int(np.argmax(spec))]

        def neg(f):
            return -abs(np.sum(x * w * np.exp(-2j * np.pi * f * tt)))

        res = minimize_scalar(neg, bounds=(f0 - 2 * df, f0 + 2 * df), method="bounded",
                              options={"xatol": 1e-14})
        f = res.x
        amp = np.sum(x * w * np.exp(-2j * np.pi * f * tt)) / sw
        lines.append((f, amp))
        x = x - amp * np.exp(2j * np.pi * f * tt)
    return lines


def project(t, x, f):
    tt = t - t[0]
    T = tt[-1]
    w = 0.5 * (1.0 - np.cos(2 * np.pi * tt / T))
    return abs(np.sum(x * w * np.exp(-2j * np.pi * f * tt)) / w.sum())


def candidate_lines(t, series, nlines, tol_asec):
    """Lines of every body's series merged (closer than tol_asec), each projected onto every
    body's series: list of (freq arcsec/yr, amplitude per body)."""
    nb = len(series)
    cands = []
    for j in range(nb):
        for f, a in naff(t, series[j], nlines):
            fa = f * ARCSEC_PER_CYCLE
            if not any(abs(fa - c) < tol_asec for c in cands):
                cands.append(fa)
    return [(fa, [project(t, series[j], fa / ARCSEC_PER_CYCLE) for j in range(nb)]) for fa in cands]


def match_ll2(lines, ll2_freq, ll2_amp):
    """Assign one line to each Laplace-Lagrange mode (milank's numbering) by mode SHAPE (cosine
    of the per-body amplitude vectors), frequency (|ln f/f_LL2|, same sign) and strength: a
    linear assignment (scipy) over all lines. Mode with f_LL2 ~ 0 (invariable plane): None."""
    from scipy.optimize import linear_sum_assignment
    amps = np.array([a for _, a in lines])
    freqs = np.array([f for f, _ in lines])
    strongest = amps.max()
    modes = [m for m in range(len(ll2_freq)) if abs(ll2_freq[m]) > 1e-6]
    cost = np.full((len(modes), len(lines)), 1e6)
    for r, m in enumerate(modes):
        shape = np.abs(np.asarray(ll2_amp)[:, m])
        for c in range(len(lines)):
            if np.sign(freqs[c]) != np.sign(ll2_freq[m]):
                continue
            cosv = np.dot(shape, amps[c]) / (np.linalg.norm(shape) * np.linalg.norm(amps[c]))
            cost[r, c] = ((1 - cosv) + 0.5 * abs(np.log(abs(freqs[c] / ll2_freq[m])))
                          + 0.1 * np.log10(strongest / amps[c].max()))
    rows, cols = linear_sum_assignment(cost)
    out = [None] * len(ll2_freq)
    for r, c in zip(rows, cols):
        if cost[r, c] < 1e5:
            out[modes[r]] = float(freqs[c])
    return out


def dominance(lines, nb):
    """Per body, the strongest line whose amplitude is largest in that body's series."""
    out = [None] * nb
    for i in range(nb):
        mine = [(a[i], f) for f, a in lines if int(np.argmax(a)) == i]
        out[i] = max(mine)[1] if mine else None
    return out


# ---------------------------------------------------------------- milank LL2

def milank_ll2(milank):
    """milank eigen on a temp copy of kepler62_A.toml with gr = true on every planet."""
    src = os.path.join(REPO, "validation/cases/kepler62_A.toml")
    if not os.path.exists(milank):
        return None
    with open(src) as f:
        lines = f.read().splitlines()
    out = []
    for ln in lines:
        if ln.strip().startswith("gr ="):
            continue
        out.append(ln)
        if ln.strip().startswith("varpi_deg"):
            out.append("gr = true")
    d = tempfile.mkdtemp(prefix="k62gr_")
    p = os.path.join(d, "kepler62_A_gr_all.toml")
    with open(p, "w") as f:
        f.write("\n".join(out) + "\n")
    g = s = None
    ea = np.zeros((5, 5))
    ia = np.zeros((5, 5))
    for j, nm in enumerate(NAMES):
        r = subprocess.run([milank, "eigen", p, "--body", nm, "--json"], capture_output=True,
                           text=True)
        if r.returncode != 0:
            print(f"milank eigen failed: {r.stderr}", file=sys.stderr)
            return None
        md = sorted(json.loads(r.stdout)["modes"], key=lambda x: x["mode"])
        g = [x["g_arcsec_yr"] for x in md]
        s = [x["s_arcsec_yr"] for x in md]
        ea[j] = [x["ecc_amplitude"] for x in md]
        ia[j] = [np.sin(np.radians(x["inc_amplitude_deg"]) / 2) for x in md]
    return g, s, ea, ia


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--years", type=float, default=330000.0)
    ap.add_argument("--sample-years", type=float, default=20.0)
    ap.add_argument("--samples", default="/tmp/rebound_kepler62_A_gr_all.npz")
    ap.add_argument("--analyze-only", action="store_true")
    ap.add_argument("--lines", type=int, default=8, help="NAFF lines per body and series")
    ap.add_argument("--tol", type=float, default=1.0, help="arcsec/yr: lines this close merge")
    ap.add_argument("--milank", default=os.path.join(REPO, "target/release/milank"))
    ap.add_argument("--out", default=os.path.join(REPO, "data/peers/rebound_kepler62_A_gr_all_freqs.json"))
    a = ap.parse_args()

    load_before = os.getloadavg()
    if not a.analyze_only:
        print(f"integrating {a.years:g} yr, sampling every {a.sample_years:g} yr ...", file=sys.stderr)
        integrate(a.years, a.sample_years, a.samples)
    d = np.load(a.samples)
    t, X, V, m = d["t"], d["x"], d["v"], d["m"]
    info = json.loads(str(d["info"]))

    en = energy(m, X, V)
    info["energy_rel_error_max"] = float(np.max(np.abs((en - en[0]) / en[0])))

    ll2 = milank_ll2(a.milank)
    ll2_g = ll2_s = None
    if ll2:
        ll2_g, ll2_s, ll2_ea, ll2_ia = ll2
    nb = len(NAMES)
    result_frames = {}
    for frame in ("heliocentric", "jacobi"):
        z, zeta = hkpq(t, m, X, V, frame)
        gl = candidate_lines(t, z, a.lines, a.tol)
        sl = candidate_lines(t, zeta, a.lines, a.tol)
        if ll2:
            g = match_ll2(gl, ll2_g, ll2_ea)
            s = match_ll2(sl, ll2_s, ll2_ia)
        else:
            g, s = dominance(gl, nb), dominance(sl, nb)
        result_frames[frame] = {"g": g, "s": s, "g_lines": gl, "s_lines": sl,
                                "g_dominance": dominance(gl, nb), "s_dominance": dominance(sl, nb)}

    # stability: the same analysis on each half of the span (heliocentric)
    halves = []
    if ll2:
        z, zeta = hkpq(t, m, X, V, "heliocentric")
        nh = t.size // 2
        for sl_ in (slice(0, nh + 1), slice(nh, t.size)):
            th = t[sl_]
            gl = candidate_lines(th, [x[sl_] for x in z], a.lines, a.tol)
            sl = candidate_lines(th, [x[sl_] for x in zeta], a.lines, a.tol)
            halves.append({"span_yr": [round(float(th[0])), round(float(th[-1]))],
                           "g": match_ll2(gl, ll2_g, ll2_ea), "s": match_ll2(sl, ll2_s, ll2_ia)})

    helio = result_frames["heliocentric"]
    s_out = helio["s"]
    rnd = lambda xs: [None if v is None else round(v, 3) for v in xs]  # noqa: E731
    issue = {"g_e": 57.26, "g_f": 17.94, "s_e": -22.88, "s_f": -67.15}
    res = {
        "source": (f"REBOUND WHFast (rebound, reboundx gr_potential on every planet, star as "
                   f"gr_source, c = {C_AU_YR:.4f} au/yr), corrector 11, Jacobi, dt = P_b/20 = "
                   f"{info['dt_yr'] * DAYS_PER_YEAR:.6f} d, {t[-1] - t[0]:.0f} yr, heliocentric "
                   f"osculating elements in the invariable plane every {a.sample_years:g} yr; NAFF "
                   f"(Hann window) of k+ih and q+ip"),
        "command": shlex.join([sys.executable] + sys.argv),
        "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "rebound_version": __import__("rebound").__version__,
        "reboundx_version": __import__("reboundx").__version__,
        "machine": {"nproc": os.cpu_count(), "platform": platform.platform(),
                    "loadavg_at_analysis": [round(x, 2) for x in load_before]},
        # (energy_rel_error_max_sampled: a key of early sample files, computed wrongly; the
        # energy error is recomputed from the samples as energy_rel_error_max)
        "integration": {k: v for k, v in info.items()
                        if k not in ("rotation", "energy_rel_error_max_sampled")},
        "bodies": NAMES,
        "g": rnd(helio["g"]),
        "s": rnd(s_out),
        "jacobi_elements_check": {"g": rnd(result_frames["jacobi"]["g"]),
                                  "s": rnd(result_frames["jacobi"]["s"])},
        "by_dominance_only": {"g": rnd(helio["g_dominance"]), "s": rnd(helio["s_dominance"]),
                              "note": "per body the strongest line whose amplitude is largest in "
                                      "that body (no LL2 guide): c, the lightest planet, also "
                                      "dominates d's mode line"},
        "halves_check": [{"span_yr": h["span_yr"], "g": rnd(h["g"]), "s": rnd(h["s"])}
                         for h in halves],
        "milank_ll2_gr_all": {"g": ll2_g, "s": ll2_s},
        "issue_values": issue,
        "frequency_resolution_arcsec_yr": round(ARCSEC_PER_CYCLE / (t[-1] - t[0]), 3),
        "lines": {
            "g": [{"freq": round(fa, 4), "amp_by_body": [float(f"{x:.3e}") for x in amps],
                   "dominant": NAMES[int(np.argmax(amps))]} for fa, amps in helio["g_lines"]],
            "s": [{"freq": round(fa, 4), "amp_by_body": [float(f"{x:.3e}") for x in amps],
                   "dominant": NAMES[int(np.argmax(amps))]} for fa, amps in helio["s_lines"]],
        },
        "notes": (
            "g, s in arcsec/yr in milank's mode order (mode i dominated by body i: b, c, d, e, f), "
            "each line matched to milank's LL2 mode (GR on every planet) by its per-body amplitude "
            "vector (mode shape), frequency and strength (linear assignment). null: d's s is the "
            "invariable plane's s = 0 (no line). The issue's paper-labelled g4 = 57.26, g5 = 17.94 "
            "are the e- and f-dominated g; its s4 = -22.88 is the f-dominated and s5 = -67.15 the "
            "e-dominated s (the paper's Table 3 order). The c-dominated g line is split into a "
            "cluster 7830-7955 arcsec/yr (c-d near 3:2: not a clean secular line); the value is "
            "the strongest."
        ),
    }
    # The same numbers keyed by milank's mode labels, the form `milank compare` reads.
    res["values"] = {
        f"{kind}{i + 1}": v for kind in ("g", "s") for i, v in enumerate(res[kind]) if v is not None
    }
    with open(a.out, "w") as f:
        json.dump(res, f, indent=2)
        f.write("\n")

    print(f"\nREBOUND Kepler-62 A, GR on every planet, {t[-1] - t[0]:.0f} yr "
          f"(resolution {res['frequency_resolution_arcsec_yr']} \"/yr); "
          f"integration {info['cpu_s']:.0f} CPU-s, {info['steps']} steps, "
          f"max |dE/E| {info['energy_rel_error_max']:.2e}\n")
    print("| mode (dominant body) | g REBOUND | g (Jacobi el.) | g milank LL2 | s REBOUND | s (Jacobi el.) | s milank LL2 |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    fm = lambda v: "null" if v is None else f"{v:.3f}"  # noqa: E731
    for i, nm in enumerate(NAMES):
        print(f"| {i + 1} ({nm}) | {fm(res['g'][i])} | {fm(res['jacobi_elements_check']['g'][i])} | "
              f"{fm(ll2_g[i]) if ll2_g else '-'} | {fm(res['s'][i])} | "
              f"{fm(res['jacobi_elements_check']['s'][i])} | {fm(ll2_s[i]) if ll2_s else '-'} |")
    for h in res["halves_check"]:
        print(f"half {h['span_yr']}: g = {h['g']}, s = {h['s']}")
    print(f"\nissue (paper labels): g4 = 57.26, g5 = 17.94, s4 = -22.88, s5 = -67.15 \"/yr")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
