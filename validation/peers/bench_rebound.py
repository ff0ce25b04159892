#!/usr/bin/env python3
"""Wisdom-Holman step: milank beside REBOUND WHFast (and WHFast512), same systems, same dt.

    python3 validation/peers/bench_rebound.py [--cargo-bench] [--repeats 5] [--seconds 1.0]
        [--milank target/release/milank] [--criterion target/criterion]
        [--out data/peers/bench_rebound.json] [--no-cli]

Systems (Jacobi coordinates, no GR unless named):
  sun8_dt8d         Sun + 8 planets, data/solar_system_j2000_de421.csv states, dt = 8 d;
  kepler62A         Kepler-62 A (Deitrick et al. 2018 Table 1; Jacobi elements, M = 0), dt = P_b/20;
  kepler62A_gr_all  the same with the star's GR potential on every planet (REBOUNDx
                    `gr_potential` for REBOUND, `WhOptions.gr` for milank);
  tsys              TSYS (Table 2), dt = P_1/20.
Modes: `lazy` = REBOUND `safe_mode = 0` (`sim.steps(N)`) vs milank `Simulation::step`
(both apply the corrector only when synchronising, so corrector 11 and 0 cost the same per
step); `sync` = REBOUND `safe_mode = 1` (synchronised, corrector applied and removed, every
step) vs milank step + synchronize every step.

milank's per-step numbers are criterion's (`benches/kernels.rs`, groups `wh_step`, read from
`target/criterion/wh_step/<id>/new/estimates.json`: median of the per-iteration CPU time of
the benchmarking thread). `--cargo-bench` runs `cargo bench --bench kernels -- wh_step` first;
otherwise the last results on disk are used (their file date is recorded). REBOUND is timed
here, in this process: best and median of --repeats timings of ~--seconds each, CPU time of
this thread (time.thread_time) and wall time. milank end-to-end: the release binary on an
N-body run (`milank run CASE --model nbody --years Y --quiet`; includes the block-averaging of
the orbits and the spin solve of the case's spin body; CPU time of the child / nbody_steps).
WHFast512 (AVX512, at most 8 planets, needs G = 1: the systems are rescaled to au, Msun and
time unit 1/k day) is timed if `sim.integrator = "whfast512"` runs here; its steps are counted
from sim.t (it concatenates steps). Beside it: milank's same map (democratic heliocentric, no
corrector) on SIMD lanes (`WhOptions.vectorized`, criterion ids `<system>_dh_lanes_x100`, 100
steps per iteration) and on the scalar kernels (`<system>_dh_scalar_x100`). And the default
map (`jacobi_lanes`, corrector 11) against WHFast512 side by side: --side-rounds interleaved
rounds, each one WHFast512 timing and one milank timing (`examples/nbody_maps.rs`) of about
--side-seconds, the least of each code's rounds compared, and how many rounds milank won.

Writes the JSON (--out) with the command, date, machine (nproc, CPU model, AVX512 flags, load
averages before/after) and prints a markdown table. Needs rebound (5.2.2), reboundx (5.1.0).
"""

import argparse
import datetime
import json
import math
import os
import platform
import resource
import shlex
import subprocess
import sys
import tempfile
import time

import rebound

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rebound_whfast_bench as _rwb  # noqa: E402  (the one copy of the units and Kepler-62 A)
from rebound_whfast_bench import C_AU_YR, DAYS_PER_YEAR, MEARTH_MSUN  # noqa: E402

G_YR = _rwb.G
REPO = _rwb.ROOT
DEG = math.pi / 180.0

K62 = dict(star=_rwb.K62_STAR, m=_rwb.K62_M, a=_rwb.K62_A, e=_rwb.K62_E, inc=_rwb.K62_INC,
           varpi=_rwb.K62_VARPI, longa=_rwb.K62_LONGA)
TSYS = dict(star=1.0, m=[18.75, 1.0, 487.81], a=[0.1292, 1.0031, 3.973], e=[0.237, 0.2, 0.313],
            inc=[1.9894, 20.0, 0.02126], varpi=[353.23, 100.22, 181.13],
            longa=[347.70, 88.22, 227.95])


# ------------------------------------------------------------------ systems (yr units)

def sun8():
    return _rwb.solar_system()


def from_table(t):
    sim = rebound.Simulation()
    sim.G = G_YR
    sim.add(m=t["star"])
    for k in range(len(t["m"])):
        # no primary: Jacobi elements (REBOUND's default; milank's ElementFrame::Jacobi)
        sim.add(m=t["m"][k] * MEARTH_MSUN, a=t["a"][k], e=t["e"][k], inc=t["inc"][k] * DEG,
                Omega=t["longa"][k] * DEG, pomega=t["varpi"][k] * DEG, M=0.0)
    sim.move_to_com()
    a = t["a"][0]
    # P_b about the star alone, as benches/kernels.rs (period_yr)
    sim.dt = 2 * math.pi * math.sqrt(a ** 3 / (G_YR * (t["star"] + t["m"][0] * MEARTH_MSUN))) / 20.0
    return sim


SYSTEMS = {
    "sun8_dt8d": (sun8, False, "Sun + 8 planets (DE421), dt = 8 d"),
    "kepler62A": (lambda: from_table(K62), False, "Kepler-62 A, dt = P_b/20"),
    "kepler62A_gr_all": (lambda: from_table(K62), True, "Kepler-62 A, GR on every planet, dt = P_b/20"),
    "tsys": (lambda: from_table(TSYS), False, "TSYS, dt = P_1/20"),
}


def to_g1(sim):
    """The same system in G = 1 units (au, Msun, time unit 1/sqrt(G_yr) yr = 1/k day)."""
    s = math.sqrt(sim.G)
    out = rebound.Simulation()
    out.G = 1.0
    for p in sim.particles:
        out.add(m=p.m, x=p.x, y=p.y, z=p.z, vx=p.vx / s, vy=p.vy / s, vz=p.vz / s)
    out.dt = sim.dt * s
    return out


# ------------------------------------------------------------------ REBOUND timing

def configure(sim, gr, corrector, safe_mode):
    sim.integrator = "whfast"
    sim.integrator.coordinates = "jacobi"
    sim.integrator.corrector = corrector
    sim.integrator.safe_mode = safe_mode
    keep = None
    if gr:
        import reboundx
        rebx = reboundx.Extras(sim)
        f = rebx.load_force("gr_potential")
        rebx.add_force(f)
        f.params["c"] = C_AU_YR
        sim.particles[0].params["gr_source"] = 1
        keep = (rebx, f)
    return keep


def summarize(cpu_ns, wall_ns):
    cs = sorted(cpu_ns)
    ws = sorted(wall_ns)
    return {"cpu_ns_per_step_best": round(cs[0], 2), "cpu_ns_per_step_median": round(cs[len(cs) // 2], 2),
            "wall_ns_per_step_best": round(ws[0], 2), "wall_ns_per_step_median": round(ws[len(ws) // 2], 2),
            "timings": len(cs)}


def time_whfast(make, gr, corrector, safe_mode, repeats, seconds):
    sim = make()
    keep = configure(sim, gr, corrector, safe_mode)  # noqa: F841
    sim.steps(100)
    c0 = time.thread_time()
    sim.steps(2000)
    per = max(time.thread_time() - c0, 1e-6) / 2000
    n = max(1000, int(seconds / per))
    cpu, wall = [], []
    for _ in range(repeats):
        c0, w0 = time.thread_time_ns(), time.perf_counter_ns()
        sim.steps(n)
        c1, w1 = time.thread_time_ns(), time.perf_counter_ns()
        cpu.append((c1 - c0) / n)
        wall.append((w1 - w0) / n)
    r = summarize(cpu, wall)
    r["steps_per_timing"] = n
    return r


def time_whfast512(make, corrector, repeats, seconds):
    """WHFast512 in G = 1 units; steps counted from sim.t. Returns (result | None, note)."""
    try:
        sim = to_g1(make())
        sim.integrator = "whfast512"
        sim.integrator.corrector = corrector
        sim.exact_finish_time = 0
        sim.integrator.concatenate_steps = 1000
        dt = sim.dt
        t0 = sim.t
        sim.steps(1)
        if sim.t <= t0:
            return None, "whfast512 did not advance"
        # calibrate
        c0 = time.thread_time()
        ts = sim.t
        sim.steps(10)
        nst = round((sim.t - ts) / dt)
        per = max(time.thread_time() - c0, 1e-6) / max(nst, 1)
        chunks = max(1, int(seconds / per / 1000))
        cpu, wall = [], []
        for _ in range(repeats):
            ts = sim.t
            c0, w0 = time.thread_time_ns(), time.perf_counter_ns()
            sim.steps(chunks)
            c1, w1 = time.thread_time_ns(), time.perf_counter_ns()
            nst = round((sim.t - ts) / dt)
            cpu.append((c1 - c0) / nst)
            wall.append((w1 - w0) / nst)
        r = summarize(cpu, wall)
        r["steps_per_timing"] = nst
        return r, "ran (AVX512 detected by REBOUND)"
    except Exception as exc:  # unavailability is a result, not a failure
        return None, f"unavailable: {type(exc).__name__}: {exc}"


def whfast512_energy_error(make, years, samples=200):
    """max |E - E0| / |E0| of WHFast512 (no corrector) sampled `samples` times over `years`
    (yr; the G = 1 copy runs in its own time unit), or None if it does not run here."""
    try:
        base = make()
        sim = to_g1(base)
        scale = sim.dt / base.dt  # G = 1 time units per yr
        sim.integrator = "whfast512"
        sim.integrator.corrector = 0
        e0 = sim.energy()
        worst = 0.0
        for k in range(1, samples + 1):
            sim.integrate(years * scale * k / samples, exact_finish_time=0)
            worst = max(worst, abs((sim.energy() - e0) / e0))
        return worst
    except Exception:  # unavailability is a result, not a failure
        return None


# ------------------------------------------------------------------ milank

def criterion_estimate(cdir, bench_id):
    p = os.path.join(cdir, "wh_step", bench_id, "new", "estimates.json")
    if not os.path.exists(p):
        return None
    with open(p) as f:
        e = json.load(f)
    return {"cpu_ns_per_step_median": round(e["median"]["point_estimate"], 2),
            "cpu_ns_per_step_mean": round(e["mean"]["point_estimate"], 2),
            "mean_ci95": [round(e["mean"]["confidence_interval"]["lower_bound"], 2),
                          round(e["mean"]["confidence_interval"]["upper_bound"], 2)],
            "file": os.path.relpath(p, REPO),
            "file_mtime_utc": datetime.datetime.fromtimestamp(
                os.path.getmtime(p), datetime.timezone.utc).isoformat(timespec="seconds")}


def criterion_per_step(cdir, bench_id, steps):
    """A criterion estimate of `steps` steps per iteration, as ns per step."""
    e = criterion_estimate(cdir, bench_id)
    if e is None:
        return None
    for k in ("cpu_ns_per_step_median", "cpu_ns_per_step_mean"):
        e[k] = round(e[k] / steps, 2)
    e["mean_ci95"] = [round(v / steps, 2) for v in e["mean_ci95"]]
    e["steps_per_iteration"] = steps
    return e


def case_copy(src, dst, drop_gr, run_extra):
    """Copy a case: absolute [states] file path, optional gr removal, extra [run] keys."""
    with open(src) as f:
        lines = f.read().splitlines()
    out = []
    for ln in lines:
        s = ln.strip()
        if drop_gr and s.startswith("gr ="):
            continue
        if s.startswith("file =") and "../" in s:
            rel = s.split("=", 1)[1].split("#")[0].strip().strip('"')
            ln = f'file = "{os.path.normpath(os.path.join(os.path.dirname(src), rel))}"'
        out.append(ln)
        if s == "[run]":
            out.extend(run_extra)
    with open(dst, "w") as f:
        f.write("\n".join(out) + "\n")
    return dst


CLI = {
    # id: (case file, drop gr, extra [run] lines, years)
    "sun8_dt8d": ("solar_system.toml", True, ["dt_days = 8.0"], 2.0e4),
    "kepler62A": ("kepler62_A.toml", True, [], 2.0e3),
    "tsys": ("tsys.toml", True, [], 5.0e3),
}


def milank_cli(milank, work, sid, repeats):
    name, drop, extra, years = CLI[sid]
    case = case_copy(os.path.join(REPO, "validation/cases", name),
                     os.path.join(work, f"{sid}.toml"), drop, extra)
    cpu, wall = [], []
    steps = None
    for k in range(repeats):
        out = os.path.join(work, f"{sid}_out")
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        w0 = time.perf_counter()
        p = subprocess.run([milank, "run", case, "--out", out, "--model", "nbody", "--years",
                            repr(years), "--output-years", "100", "--quiet"],
                           capture_output=True, text=True)
        w = time.perf_counter() - w0
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        if p.returncode != 0:
            return {"error": p.stderr[-2000:]}
        with open(os.path.join(out, "summary.json")) as f:
            steps = json.load(f)["nbody_steps"]
        cpu.append(((r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)) * 1e9 / steps)
        wall.append(w * 1e9 / steps)
    r = summarize(cpu, wall)
    r.update({"years": years, "nbody_steps": steps,
              "command": shlex.join([os.path.relpath(milank, REPO), "run", f"<{name} copy>", "--out",
                                     "DIR", "--model", "nbody", "--years", repr(years),
                                     "--output-years", "100", "--quiet"]),
              "case_changes": (["gr removed"] if drop else []) + extra})
    return r


# ------------------------------------------------------------------ machine

def machine(load_before):
    model, flags = "unknown", []
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name") and model == "unknown":
                    model = line.split(":", 1)[1].strip()
                if line.startswith("flags") and not flags:
                    flags = sorted({w for w in line.split() if w.startswith("avx512")})
    except OSError:
        pass
    return {"nproc": os.cpu_count(), "cpu_model": model, "avx512_flags": flags,
            "platform": platform.platform(), "loadavg_before": [round(x, 2) for x in load_before],
            "loadavg_after": [round(x, 2) for x in os.getloadavg()]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cargo-bench", action="store_true",
                    help="run `cargo bench --bench kernels -- wh_step` first")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--seconds", type=float, default=1.0, help="length of one REBOUND timing")
    ap.add_argument("--milank", default=os.path.join(REPO, "target/release/milank"))
    ap.add_argument("--criterion", default=os.path.join(REPO, "target/criterion"))
    ap.add_argument("--out", default=os.path.join(REPO, "data/peers/bench_rebound.json"))
    ap.add_argument("--no-cli", action="store_true", help="skip the milank end-to-end runs")
    ap.add_argument("--maps-example", default=os.path.join(REPO, "target/release/examples/nbody_maps"),
                    help="examples/nbody_maps.rs binary (cargo build --release --example nbody_maps)")
    ap.add_argument("--side-rounds", type=int, default=8,
                    help="side by side: interleaved rounds of WHFast512 and the default map")
    ap.add_argument("--side-seconds", type=float, default=0.4,
                    help="side by side: length of each code's timing in a round")
    ap.add_argument("--maps-years", default="sun8_dt8d=1e5,kepler62A=1e3,tsys=1e3",
                    help="energy-error span per system for the milank maps table")
    a = ap.parse_args()

    load_before = os.getloadavg()
    if a.cargo_bench:
        subprocess.run(["cargo", "bench", "--bench", "kernels", "--", "wh_step"], cwd=REPO, check=True)

    rows = []
    for sid, (make, gr, label) in SYSTEMS.items():
        dt_d = make().dt * DAYS_PER_YEAR
        modes = [("lazy", 0)] if gr else [("lazy", 0), ("sync", 1)]
        for corr in (11, 0):
            for mode, safe in modes:
                print(f"REBOUND {sid} corr {corr} {mode} ...", file=sys.stderr, flush=True)
                reb = time_whfast(make, gr, corr, safe, a.repeats, a.seconds)
                mil = criterion_estimate(a.criterion, f"{sid}_corr{corr}_{mode}")
                ratio = (round(mil["cpu_ns_per_step_median"] / reb["cpu_ns_per_step_median"], 3)
                         if mil else None)
                rows.append({"system": sid, "label": label, "dt_days": round(dt_d, 6),
                             "corrector": corr, "mode": mode, "rebound_whfast": reb,
                             "milank_criterion": mil, "ratio_milank_over_rebound_cpu_median": ratio})

    w512 = {}
    for sid, (make, gr, label) in SYSTEMS.items():
        if gr:
            continue
        print(f"REBOUND WHFast512 {sid} ...", file=sys.stderr, flush=True)
        res, note = time_whfast512(make, 0, a.repeats, a.seconds)
        # milank's counterpart: the same democratic-heliocentric map without corrector on
        # SIMD lanes (WhOptions.vectorized), 100 steps per criterion iteration through
        # integrate_to (checks every 10 steps), and the scalar DH kernels for reference.
        lanes = criterion_per_step(a.criterion, f"{sid}_dh_lanes_x100", 100)
        scalar = criterion_per_step(a.criterion, f"{sid}_dh_scalar_x100", 100)
        ratio = (round(lanes["cpu_ns_per_step_median"] / res["cpu_ns_per_step_median"], 3)
                 if lanes and res else None)
        w512[sid] = {"corrector": 0, "result": res, "status": note, "milank_lanes": lanes,
                     "milank_dh_scalar": scalar, "ratio_milank_lanes_over_whfast512_cpu_median": ratio}

    # milank's four maps side by side (jacobi = scalar kernels, jacobi_lanes = the default:
    # Jacobi + corrector 11 on lanes, democratic, democratic_lanes): thread CPU ns/step, min of
    # --repeats x 1e5 steps through integrate_to, and |dE/E| max over the span (200 samples).
    maps = []
    if os.path.exists(a.maps_example):
        for item in a.maps_years.split(","):
            sid, yrs = item.split("=")
            print(f"milank maps {sid} ({yrs} yr) ...", file=sys.stderr, flush=True)
            out = subprocess.run([a.maps_example, "--systems", sid, "--years", yrs,
                                  "--repeats", str(a.repeats), "--timing-steps", "100000"],
                                 capture_output=True, text=True, check=True).stdout
            maps += [json.loads(line) for line in out.splitlines() if line.strip()]
    else:
        print(f"not made: milank maps table ({a.maps_example} missing)", file=sys.stderr)

    # The default map (jacobi_lanes, corrector 11) against WHFast512 (democratic heliocentric,
    # no corrector: REBOUND 5.2 has none for it) in one run, interleaved per system: --side-rounds
    # rounds of one WHFast512 timing and one milank timing of about --side-seconds each (the
    # same exposure to the shared machine's load, which changed the speed of both by up to 1.5x
    # within minutes), the least of each code's rounds kept; each code's energy error over the
    # maps' span from a separate, untimed run.
    side = {}
    if os.path.exists(a.maps_example):
        for item in a.maps_years.split(","):
            sid, yrs = item.split("=")
            make = SYSTEMS[sid][0]
            print(f"side by side {sid}: {a.side_rounds} rounds of WHFast512 and milank "
                  "jacobi_lanes ...", file=sys.stderr, flush=True)
            w_rounds, m_rounds, note = [], [], None
            for _ in range(a.side_rounds):
                res, note = time_whfast512(make, 0, 1, a.side_seconds)
                if res is None:
                    break
                w_rounds.append(res["cpu_ns_per_step_best"])
                # About --side-seconds of milank steps at WHFast512's speed.
                steps = max(10000, int(a.side_seconds / (res["cpu_ns_per_step_best"] * 1e-9)))
                out = subprocess.run([a.maps_example, "--systems", sid, "--years", "0", "--maps",
                                      "jacobi_lanes", "--repeats", "1", "--timing-steps",
                                      str(steps)], capture_output=True, text=True,
                                     check=True).stdout
                m_rounds.append(json.loads(out.splitlines()[0])["ns_per_step"])
            out = subprocess.run([a.maps_example, "--systems", sid, "--years", yrs, "--maps",
                                  "jacobi_lanes", "--repeats", "1", "--timing-steps", "1000"],
                                 capture_output=True, text=True, check=True).stdout
            mil = json.loads(out.splitlines()[0])
            if not w_rounds:
                side[sid] = {"status": note, "milank_jacobi_lanes": mil}
                continue
            mil["ns_per_step"] = min(m_rounds)
            mil["timing"] = "least of the rounds (milank_rounds_ns); energy from an untimed run"
            best = min(w_rounds)
            side[sid] = {
                "status": note,
                "rounds": a.side_rounds,
                "seconds_per_timing": a.side_seconds,
                "whfast512_rounds_ns": w_rounds,
                "milank_rounds_ns": m_rounds,
                "whfast512_best_ns": best,
                "whfast512_energy_rel_error_max": whfast512_energy_error(make, float(yrs)),
                "milank_jacobi_lanes": mil,
                "ratio_milank_over_whfast512": round(mil["ns_per_step"] / best, 3),
                "rounds_milank_faster": sum(m < w for m, w in zip(m_rounds, w_rounds)),
            }

    # Each Jacobi map against REBOUND WHFast (Jacobi, corrector 11, lazy) on the same system,
    # fastest against fastest (milank: min of --repeats; REBOUND: best of --repeats).
    reb_best = {r["system"]: r["rebound_whfast"]["cpu_ns_per_step_best"] for r in rows
                if r["corrector"] == 11 and r["mode"] == "lazy"}
    for mp in maps:
        rb = reb_best.get(mp["system"]) if mp["map"].startswith("jacobi") else None
        mp["rebound_whfast_corr11_lazy_best_ns"] = rb
        mp["ratio_over_rebound_whfast"] = round(mp["ns_per_step"] / rb, 3) if rb else None

    cli = {}
    if not a.no_cli and os.path.exists(a.milank):
        work = tempfile.mkdtemp(prefix="milank_bench_rebound_")
        for sid in CLI:
            print(f"milank CLI {sid} ...", file=sys.stderr, flush=True)
            cli[sid] = milank_cli(a.milank, work, sid, max(1, a.repeats // 2))

    result = {
        "command": shlex.join([sys.executable] + sys.argv),
        "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "machine": machine(load_before),
        "rebound_version": rebound.__version__,
        "milank_commit": subprocess.run(["git", "rev-parse", "HEAD"], cwd=REPO, capture_output=True,
                                        text=True).stdout.strip(),
        "units": "ns per step; CPU = time on a CPU of the timing thread (REBOUND: "
                 "time.thread_time; milank criterion: clock_gettime(CLOCK_THREAD_CPUTIME_ID)); wall includes "
                 "waiting for a core on the shared machine",
        "rows": rows,
        "whfast512": w512,
        "milank_maps": maps,
        "default_map_vs_whfast512": side,
        "milank_cli_end_to_end": cli,
        "notes": [
            "milank criterion ids: wh_step/<system>_corr<order>_<mode>; corrector in lazy mode "
            "costs only at synchronisation, in both codes",
            "milank's Simulation::step also tests close encounters in the kick (mutual Hill "
            "radii); REBOUND safe_mode 0 tests nothing",
            "CLI end-to-end includes case setup, block-averaged mean orbits, the spin solve of "
            "the case's spin body (kepler62 f, tsys planet2) and CSV output; nothing subtracted",
        ],
    }
    with open(a.out, "w") as f:
        json.dump(result, f, indent=2)
        f.write("\n")

    m = result["machine"]
    print(f"\n# WH step, milank vs REBOUND {rebound.__version__} ({result['date_utc']}, "
          f"{m['nproc']} cpu {m['cpu_model']}, load {m['loadavg_before'][0]:.1f} -> "
          f"{m['loadavg_after'][0]:.1f})\n")
    print("| system | dt (d) | corr | mode | REBOUND CPU ns/step (best / median) | milank CPU ns/step (criterion median) | milank / REBOUND |")
    print("|---|---:|---:|---|---:|---:|---:|")
    for r in rows:
        reb = r["rebound_whfast"]
        mil = r["milank_criterion"]
        print(f"| {r['system']} | {r['dt_days']:.4f} | {r['corrector']} | {r['mode']} | "
              f"{reb['cpu_ns_per_step_best']:.0f} / {reb['cpu_ns_per_step_median']:.0f} | "
              f"{mil['cpu_ns_per_step_median']:.0f} | {r['ratio_milank_over_rebound_cpu_median']:.2f} |"
              if mil else
              f"| {r['system']} | {r['dt_days']:.4f} | {r['corrector']} | {r['mode']} | "
              f"{reb['cpu_ns_per_step_best']:.0f} / {reb['cpu_ns_per_step_median']:.0f} | - | - |")
    print("\n| system | WHFast512 CPU ns/step (best / median) | milank lanes (vectorized DH) | milank scalar DH | lanes / WHFast512 | status |")
    print("|---|---:|---:|---:|---:|---|")
    for sid, w in w512.items():
        r = w["result"]
        val = f"{r['cpu_ns_per_step_best']:.0f} / {r['cpu_ns_per_step_median']:.0f}" if r else "-"
        ln = f"{w['milank_lanes']['cpu_ns_per_step_median']:.0f}" if w["milank_lanes"] else "-"
        sc = f"{w['milank_dh_scalar']['cpu_ns_per_step_median']:.0f}" if w["milank_dh_scalar"] else "-"
        ra = w["ratio_milank_lanes_over_whfast512_cpu_median"]
        print(f"| {sid} | {val} | {ln} | {sc} | {ra if ra is not None else '-'} | {w['status']} |")
    if maps:
        print("\n| system | milank map | CPU ns/step (min) | max \\|dE/E\\| (span yr) | REBOUND WHFast corr 11 lazy (best) | milank / REBOUND |")
        print("|---|---|---:|---:|---:|---:|")
        for mp in maps:
            rb = mp["rebound_whfast_corr11_lazy_best_ns"]
            ra = mp["ratio_over_rebound_whfast"]
            print(f"| {mp['system']} | {mp['map']} | {mp['ns_per_step']:.0f} | "
                  f"{mp['energy_rel_error_max']:.1e} ({mp['years']:g}) | "
                  f"{f'{rb:.0f}' if rb else '-'} | {ra if ra is not None else '-'} |")
    if side:
        print("\n| system | WHFast512 CPU ns/step (least of the rounds) | its max \\|dE/E\\| | milank jacobi_lanes (default, corr 11) CPU ns/step (least of the rounds) | its max \\|dE/E\\| | span yr | milank / WHFast512 | rounds milank faster |")
        print("|---|---:|---:|---:|---:|---:|---:|---:|")
        for sid, w in side.items():
            mil = w["milank_jacobi_lanes"]
            if "whfast512_best_ns" not in w:
                print(f"| {sid} | not made: {w['status']} | | {mil['ns_per_step']:.0f} | "
                      f"{mil['energy_rel_error_max']:.1e} | {mil['years']:g} | - |")
                continue
            ew = w["whfast512_energy_rel_error_max"]
            print(f"| {sid} | {w['whfast512_best_ns']:.0f} | {f'{ew:.1e}' if ew is not None else '-'} | "
                  f"{mil['ns_per_step']:.0f} | {mil['energy_rel_error_max']:.1e} | {mil['years']:g} | "
                  f"{w['ratio_milank_over_whfast512']:.3f} | "
                  f"{w['rounds_milank_faster']} of {w['rounds']} |")
    if cli:
        print("\n| system | milank run --model nbody: CPU ns/step (best / median) | wall ns/step (median) | steps |")
        print("|---|---:|---:|---:|")
        for sid, r in cli.items():
            if "error" in r:
                print(f"| {sid} | error | | |")
                continue
            print(f"| {sid} | {r['cpu_ns_per_step_best']:.0f} / {r['cpu_ns_per_step_median']:.0f} | "
                  f"{r['wall_ns_per_step_median']:.0f} | {r['nbody_steps']} |")
    print(f"\nwrote {a.out}")


if __name__ == "__main__":
    main()
