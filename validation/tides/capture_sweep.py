#!/usr/bin/env python3
"""Kepler-62 f under its star's tide over the star's age: does it synchronise, does it end in
a Cassini state, and when (validation/tides/README.md).

Runs `milank run` on validation/tides/kepler62f_tides.toml (LL2 orbit, CTL tide, hydrostatic
J2 following the rotation) over a grid of initial rotation period x initial obliquity x
tidal time lag, each run time-scaled by a factor F (the lag multiplied by F, the span
divided by it; the README says why that is valid and checks it by running some points at
two F), and writes

  capture_sweep.csv  one row per run: P0, eps0, tau, F, the end state (Cassini state 1, 2,
                     or none), the capture time in unscaled years, whether Psi librates at
                     the start, the final period and obliquity, the lock time, the run time;
  capture_sweep.svg  the end state over (P0, eps0), one panel per lag.

Usage: python3 validation/tides/capture_sweep.py [--milank target/release/milank]
       [--out validation/tides] [--factor 1000] [--check-factor 100] [--model ctl|cpl]
       [--fixed-j2]
--model cpl runs the constant-phase-lag tide instead (Q = 100 and 10 in place of the lags
64 s and 640 s; Q divided by F), writing capture_sweep_cpl.csv/.svg; --fixed-j2 holds J2 at
its initial value (VPLanet's default, alpha ~ 1/Omega) instead of the hydrostatic law, adding
_fixedj2 to the file names.
Never overwrites a directory it did not write: each run writes to a fresh temporary
directory, deleted after its summary is read.
"""

import argparse
import csv
import json
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
CASE = HERE / "kepler62f_tides.toml"
AGE_YR = 7.0e9  # Kepler-62: 7 +- 4 Gyr (Borucki et al. 2013, Science 340, 587)
PERIODS_DAYS = [0.5, 1.091, 2.0, 4.0]
OBLIQUITIES_DEG = [5.0, 15.0, 30.0, 60.0]
# Earth's present lag, 640 s (Neron de Surgy & Laskar 1997), ocean-dominated: Q ~ 10 at a
# 1-day spin; a tenth of it, Q ~ 100, the solid-body end of the rocky range.
TAUS_S = [64.0, 640.0]
# CPL: Q ~ 100 (solid rocky bodies; Goldreich & Soter 1966) and Q ~ 10 (Earth's present,
# ocean-dominated Q ~ 12; Ray et al. 2001), the counterparts of the two lags.
QS = [100.0, 10.0]
# The lag parameter of each model: its case key, its values, how time scaling F changes it
# (every tidal rate is proportional to tau and to 1/Q), the label of the figure's panels.
MODELS = {
    "ctl": ("tau_s", TAUS_S, lambda v, f: ("tidal_tau_s", v * f), "tau = {:g} s"),
    "cpl": ("tidal_q", QS, lambda v, f: ("tidal_q", v / f), "Q = {:g}"),
}


def case_text(base, p0, eps0, lag, factor, model="ctl", fixed_j2=False):
    """The case with this point's spin, scaled lag (tau in s, or Q) and scaled span."""
    years = AGE_YR / factor
    # Output cadence: resolves Psi (f's node moves mostly with s4, a 2.0e4-yr period, and
    # its precession period is >~ 3e4 yr); 2000 yr for the longest (F <= 30) runs, which
    # would otherwise write over a million rows per body.
    out = 500.0 if factor >= 100 else 2000.0
    subs = [
        (r"(?m)^obliquity_deg = .*$", f"obliquity_deg = {eps0}"),
        (r"(?m)^rot_period_days = .*$", f"rot_period_days = {p0}"),
        (r"(?m)^tidal_tau_s = .*$", "{} = {:.6e}".format(*MODELS[model][2](lag, factor))),
        (r'(?m)^model = "ctl"$', f'model = "{model}"'),
        (r"(?m)^dynamic_j2 = true$", f"dynamic_j2 = {'false' if fixed_j2 else 'true'}"),
        (r"(?m)^years = .*$", f"years = {years:.6e}"),
        (r"(?m)^output_years = .*$", f"output_years = {out}"),
    ]
    for pat, rep in subs:
        base, n = re.subn(pat, rep, base)
        if n != 1:
            raise SystemExit(f"{CASE}: expected one line matching {pat}, found {n}")
    return base


def run_point(milank, base, p0, eps0, lag, factor, model="ctl", fixed_j2=False):
    """One run: its summary's tidal block for f, with the wall time."""
    with tempfile.TemporaryDirectory() as tmp:
        case = Path(tmp) / "case.toml"
        case.write_text(case_text(base, p0, eps0, lag, factor, model, fixed_j2))
        out = Path(tmp) / "out"
        t0 = time.time()
        r = subprocess.run([milank, "run", str(case), "--out", str(out), "--quiet", "--no-plots"],
                           capture_output=True, text=True)
        wall = time.time() - t0
        if r.returncode != 0:
            return {"error": r.stderr.strip().splitlines()[-1]}, wall
        s = json.loads((out / "summary.json").read_text())
        shutil.rmtree(out)
    return s["bodies"]["f"]["tides"], wall


def row(p0, eps0, tau_s, factor, tides, wall, lag_key="tau_s"):
    if "error" in tides:
        return {"p0_days": p0, "obliquity0_deg": eps0, lag_key: tau_s, "factor": factor,
                "end_state": "error", "error": tides["error"], "run_time_s": round(wall, 2)}
    holds = tides.get("rate_jump_holds") or {}
    cap = tides["cassini_capture"]
    state = cap.get("state")
    cap_t = cap.get("capture_time_yr")
    lock = tides.get("lock_time_yr")
    return {
        "p0_days": p0, "obliquity0_deg": eps0, lag_key: tau_s, "factor": factor,
        "end_state": "none" if state is None else str(state),
        "librates_at_start": cap.get("librates_at_start"),
        "librates_at_end": cap.get("librates_at_end"),
        "capture_time_gyr": None if cap_t is None else cap_t * factor / 1e9,
        "centre_deg": cap.get("centre_deg"),
        "final_obliquity_deg": cap.get("final_obliquity_deg"),
        "rot_period_final_days": tides.get("rot_period_final_days"),
        "lock_time_gyr": None if lock is None else lock * factor / 1e9,
        "orbit_change_da_over_a": tides.get("orbit_change_da_over_a"),
        "rate_jump_holds": holds.get("count", 0),
        "held_gyr": holds.get("held_yr", 0.0) * factor / 1e9 + 0.0,  # + 0.0: no "-0.0"
        "run_time_s": round(wall, 2),
        "error": "",
    }


COLOURS = {"1": "#1f77b4", "2": "#d62728", "none": "#cccccc", "error": "#000000"}


def svg(rows, path, lag_key="tau_s", lags=TAUS_S, label="tau = {:g} s"):
    """The end state over (P0, eps0), one panel per lag (main factor only)."""
    cell, pad, left, top = 56, 30, 70, 40
    nx, ny = len(PERIODS_DAYS), len(OBLIQUITIES_DEG)
    width = left + len(lags) * (nx * cell + pad) + 160
    height = top + ny * cell + 60
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
           'font-family="DejaVu Sans" font-size="11">',
           f'<rect width="{width}" height="{height}" fill="white"/>']
    for k, tau in enumerate(lags):
        x0 = left + k * (nx * cell + pad)
        out.append(f'<text x="{x0}" y="{top - 12}">{label.format(tau)}</text>')
        for i, p0 in enumerate(PERIODS_DAYS):
            out.append(f'<text x="{x0 + i * cell + 8}" y="{top + ny * cell + 16}">{p0:g}</text>')
            for j, eps0 in enumerate(OBLIQUITIES_DEG):
                r = next(r for r in rows if r["p0_days"] == p0 and r["obliquity0_deg"] == eps0
                         and r[lag_key] == tau)
                y = top + (ny - 1 - j) * cell
                c = COLOURS.get(r["end_state"], "#000000")
                out.append(f'<rect x="{x0 + i * cell}" y="{y}" width="{cell - 2}" '
                           f'height="{cell - 2}" fill="{c}"/>')
                if r["end_state"] != "error":
                    start = "*" if str(r.get("librates_at_start")) == "True" else ""
                    cap = r.get("capture_time_gyr")
                    top_label = f"{float(cap):.1f} Gyr" if cap not in (None, "") else start
                    out.append(f'<text x="{x0 + i * cell + 4}" y="{y + 12}">{top_label}</text>')
                    out.append(f'<text x="{x0 + i * cell + 4}" y="{y + 26}">'
                               f'{float(r["final_obliquity_deg"]):.0f} deg</text>')
                    out.append(f'<text x="{x0 + i * cell + 4}" y="{y + 40}">'
                               f'{float(r["rot_period_final_days"]):.1f} d</text>')
        out.append(f'<text x="{x0}" y="{top + ny * cell + 34}">initial period, days</text>')
    for j, eps0 in enumerate(OBLIQUITIES_DEG):
        out.append(f'<text x="{left - 30}" y="{top + (ny - 1 - j) * cell + 26}">{eps0:g}</text>')
    out.append(f'<text x="4" y="{top + ny * cell / 2}">eps0, deg</text>')
    lx = width - 150
    for n, (name, c) in enumerate([("state 1", COLOURS["1"]), ("state 2", COLOURS["2"]),
                                   ("none", COLOURS["none"])]):
        out.append(f'<rect x="{lx}" y="{top + n * 20}" width="14" height="14" fill="{c}"/>')
        out.append(f'<text x="{lx + 20}" y="{top + n * 20 + 11}">{name}</text>')
    for n, line in enumerate(["cells: end state after", "7 Gyr; final obliquity", "and period; * = Psi",
                              "librates from the start", "(no capture)"]):
        out.append(f'<text x="{lx}" y="{top + 74 + 14 * n}">{line}</text>')
    out.append("</svg>")
    path.write_text("\n".join(out) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--milank", default=str(HERE.parents[1] / "target/release/milank"))
    ap.add_argument("--out", default=str(HERE))
    ap.add_argument("--factor", type=float, default=1000.0)
    ap.add_argument("--check-factor", type=float, default=100.0,
                    help="rerun the 1.091-day points at this factor to check the scaling")
    ap.add_argument("--replot", action="store_true",
                    help="redraw capture_sweep.svg from capture_sweep.csv without running")
    ap.add_argument("--unscaled", action="store_true",
                    help="only the point (1.091 d, 15 deg, 640 s) without time scaling (F = 1, "
                         "7 Gyr), appended to capture_scaling.csv")
    ap.add_argument("--scaling", action="store_true",
                    help="only the scaling check: three points at F = 1000, 300, 100, 30, 10, "
                         "written to capture_scaling.csv")
    ap.add_argument("--model", choices=sorted(MODELS), default="ctl",
                    help="tide model of the sweep (ctl: the lags 64, 640 s; cpl: Q = 100, 10)")
    ap.add_argument("--fixed-j2", action="store_true",
                    help="J2 held at its initial value instead of following the rotation")
    a = ap.parse_args()
    base = CASE.read_text()
    lag_key, lags, _, label = MODELS[a.model]
    stem = "capture_sweep" + ("" if a.model == "ctl" else f"_{a.model}") + \
        ("_fixedj2" if a.fixed_j2 else "")
    if (a.scaling or a.unscaled) and (a.model != "ctl" or a.fixed_j2):
        ap.error("--scaling and --unscaled check the CTL sweep's time scaling only")
    if a.scaling:
        scaling(a, base)
        return
    if a.unscaled:
        tides, wall = run_point(a.milank, base, 1.091, 15.0, 640.0, 1.0)
        r = row(1.091, 15.0, 640.0, 1.0, tides, wall)
        print(r, flush=True)
        path = Path(a.out) / "capture_scaling.csv"
        with open(path, newline="") as fh:
            reader = csv.DictReader(fh)
            fields = list(reader.fieldnames)
        with open(path, "a", newline="") as fh:
            csv.DictWriter(fh, fieldnames=fields, extrasaction="ignore").writerow(r)
        return
    if a.replot:
        rows = list(csv.DictReader(open(Path(a.out) / f"{stem}.csv")))
        for r in rows:
            for k in ("p0_days", "obliquity0_deg", lag_key, "factor"):
                r[k] = float(r[k])
        svg([r for r in rows if r["factor"] == a.factor], Path(a.out) / f"{stem}.svg",
            lag_key, lags, label)
        return
    rows = []
    points = [(p, e, t, a.factor) for t in lags for p in PERIODS_DAYS for e in OBLIQUITIES_DEG]
    points += [(1.091, e, t, a.check_factor) for t in lags for e in OBLIQUITIES_DEG]
    for p0, eps0, lag, f in points:
        tides, wall = run_point(a.milank, base, p0, eps0, lag, f, a.model, a.fixed_j2)
        rows.append(row(p0, eps0, lag, f, tides, wall, lag_key))
        print(rows[-1], flush=True)
    out = Path(a.out)
    fields = list(rows[0].keys())
    for r in rows:
        fields += [k for k in r if k not in fields]
    with open(out / f"{stem}.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    svg([r for r in rows if r["factor"] == a.factor], out / f"{stem}.svg", lag_key, lags, label)


def scaling(a, base):
    """The same points at several time-scaling factors: the end state must not depend on F
    where the scaling is valid (tidal time scale >> precession and nodal periods)."""
    rows = []
    for p0, eps0 in [(2.0, 15.0), (0.5, 30.0), (1.091, 15.0)]:
        for f in [1000.0, 300.0, 100.0, 30.0, 10.0]:
            tides, wall = run_point(a.milank, base, p0, eps0, 640.0, f)
            rows.append(row(p0, eps0, 640.0, f, tides, wall))
            print(rows[-1], flush=True)
    fields = list(rows[0].keys())
    for r in rows:
        fields += [k for k in r if k not in fields]
    with open(Path(a.out) / "capture_scaling.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)


if __name__ == "__main__":
    main()
