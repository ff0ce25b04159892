#!/usr/bin/env python3
"""Reproduces the tables and figures of the seed paper (Deitrick et al. 2018, AJ 155, 60)
that milank can compute, and checks each of the paper's statements about them.

    python3 validation/paper/reproduce.py [--quick] [--out DIR] [--milank BIN] [--update-readme] [--resume]

Every item runs milank commands (run, eigen, cassini, spectrum, sweep, compare, insolation)
into DIR (default target/paper), then measures the statement's criterion on the outputs
(validation/paper/FIGURES.md gives the setups and criteria, with the paper's line numbers).
The table of statements vs measurements is written to DIR/results.md and, with
--update-readme, into validation/paper/README.md between its result markers: it is never
typed by hand. Figures (the sweeps' heatmaps, the runs' and comparisons' figures) are
collected in DIR/figures/. --quick runs coarse grids and short spans (minutes); the full run
states its cost at the end. Standard library only.
"""

import argparse
import csv
import hashlib
import inspect
import json
import math
import os
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "validation", "ensembles"))
from mars_ensemble import quantile  # noqa: E402  (type-7 sample quantile, one definition)
CASES = os.path.join(ROOT, "validation", "cases")


class Ctx:
    def __init__(self, args):
        self.quick = args.quick
        self.out = os.path.abspath(args.out)
        self.milank = args.milank
        self.rows = []
        self.cost = []
        self.resumed = False
        # The items' own wall times, resumed ones included, and the commits they ran at.
        self.item_seconds = 0.0
        self.commits = set()
        os.makedirs(os.path.join(self.out, "figures"), exist_ok=True)
        os.makedirs(os.path.join(self.out, "sweeps"), exist_ok=True)

    def run(self, *argv, capture=False):
        """Runs milank; returns stdout text (capture) or None. Failure raises."""
        cmd = [self.milank] + [str(a) for a in argv]
        t0 = time.time()
        p = subprocess.run(cmd, stdout=subprocess.PIPE if capture else subprocess.DEVNULL,
                           stderr=subprocess.PIPE, text=True)
        self.cost.append((" ".join(cmd[1:4]), time.time() - t0))
        if p.returncode != 0:
            raise RuntimeError(f"milank {' '.join(cmd[1:])}: exit {p.returncode}: {p.stderr.strip()[-400:]}")
        return p.stdout if capture else None

    def path(self, *parts):
        return os.path.join(self.out, *parts)

    def record(self, item, statement, measured, verdict, command):
        fails = FAILS.get(item, FAILS.get(item.split(" (")[0]))
        if fails is None:
            raise KeyError(f"no FAILS entry for {item!r}: every row says what would fail it")
        self.rows.append((item, statement, measured, verdict, command, fails))
        print(f"[{verdict:>12}] {item}: {measured}", flush=True)

    def figure(self, src_dir, name, new_name):
        """Copies src_dir/name.{svg,png} to figures/new_name.*; name None: every figure of
        src_dir (a sweep's), as figures/new_name_<stem>.*."""
        if name is None:
            for f in sorted(os.listdir(src_dir)):
                stem, ext = os.path.splitext(f)
                if ext in (".svg", ".png"):
                    shutil.copy(os.path.join(src_dir, f), self.path("figures", f"{new_name}_{stem}{ext}"))
            return
        for ext in (".svg", ".png"):
            s = os.path.join(src_dir, name + ext)
            if os.path.exists(s):
                shutil.copy(s, self.path("figures", new_name + ext))

    def sweep(self, name, text):
        """Writes a sweep file (base paths absolute) and runs it; returns the points table."""
        f = self.path("sweeps", name + ".toml")
        with open(f, "w") as fh:
            fh.write(text)
        out = self.path("sweep_" + name)
        self.run("sweep", f, "--out", out, "--quiet", "--restart")
        return Points(os.path.join(out, "points.csv")), out


class Points:
    """points.csv of a 2-axis sweep as a grid."""

    def __init__(self, path):
        with open(path) as fh:
            self.rows = list(csv.DictReader(fh))
        self.keys = [k for k in self.rows[0].keys() if k.startswith(("body.", "star.", "run."))]

    def axis(self, k):
        return sorted({float(r[self.keys[k]]) for r in self.rows})

    def value(self, r, col):
        v = r.get(col, "")
        return float(v) if v not in ("", None) else float("nan")

    def grid(self, col):
        """{(x, y): value} over the first two axes."""
        return {(float(r[self.keys[0]]), float(r[self.keys[1]])): self.value(r, col) for r in self.rows}

    def ridge(self, col, y):
        """The x of the largest value of col in the row y of the second axis."""
        g = self.grid(col)
        xs = self.axis(0)
        return max(xs, key=lambda x: g[(x, y)])

    def ridges(self, col, y):
        """x of the local maxima of col along the first axis at y, largest first."""
        g = self.grid(col)
        xs = self.axis(0)
        v = [g[(x, y)] for x in xs]
        peaks = [i for i in range(len(xs)) if (i == 0 or v[i] > v[i - 1]) and (i == len(xs) - 1 or v[i] >= v[i + 1])]
        peaks.sort(key=lambda i: -v[i])
        return [(xs[i], v[i]) for i in peaks]


# The title of each sweep's figures (the sweep's `name`), by its file stem.
SWEEP_TITLES = {
    "fig5_nbody": "Kepler-62 f: Prot x eps0, RD4 vs N-body (seed paper Fig. 5)",
    "fig11_hd40307": "HD 40307 g: Prot x eps0 (seed paper Fig. 11)",
    "fig13_tsys_e0_i0": "TSYS planet 2: e0 x i0 (seed paper Fig. 13 left)",
    "fig13_tsys_prot_eps": "TSYS planet 2: Prot x eps0 (seed paper Fig. 13 right)",
    "fig18_chaos": "TSYS planet 2: twin runs 0.01 deg apart (seed paper Fig. 18)",
}


def toml_sweep(name, base, body, models, records, sets, axes, extra=""):
    lines = [f'name = "{SWEEP_TITLES.get(name, name)}"', f'base = "{os.path.join(CASES, base)}"', f'body = "{body}"',
             "models = [" + ", ".join(f'"{m}"' for m in models) + "]",
             "record = [" + ", ".join(f'"{r}"' for r in records) + "]", "", "[set]"]
    lines += [f'"{k}" = {v}' for k, v in sets.items()]
    for key, kind, a, b, n in axes:
        lines += ["", "[[axis]]", f'key = "{key}"', f"{kind} = {{ from = {a}, to = {b}, n = {n} }}"]
    return "\n".join(lines) + "\n" + extra


def summary(d):
    with open(os.path.join(d, "summary.json")) as fh:
        return json.load(fh)


def spectrum(ctx, d, body, peaks=5):
    text = ctx.run("spectrum", d, "--body", body, "--peaks", peaks, capture=True)
    out = {"zeta": [], "qp": [], "R": []}
    for r in csv.DictReader(text.splitlines()):
        if r["series"] == "zeta+i*xi":
            out["zeta"].append((float(r["freq_arcsec_yr"]), float(r["amplitude"])))
        elif r["series"] == "q+i*p":
            out["qp"].append((float(r["freq_arcsec_yr"]), float(r["amplitude"])))
        else:
            out["R"].append(float(r["freq_arcsec_yr"]))
    return out


def verdict(ok):
    return "agrees" if ok else "disagrees"


def f3(x):
    return f"{x:.3g}"


# --- items -----------------------------------------------------------------------------

# What result would fail each row: its criterion turned round (the code of the item is the
# definition; this is its statement, kept beside it). An item without an entry cannot be
# recorded.
FAILS = {
    "Table 3": "any g_i or s_i more than 0.5% from the printed value, or the zero mode above 1e-3\"/yr",
    "Table 5": "I4 or I5 more than 0.5% off, or the three small amplitudes more than 5% off (partly)",
    "Fig. 2 (Earth, Moon)": "the obliquity leaving 22.0-24.6 deg or swinging outside 1.5-2.8 deg",
    "Fig. 2 (Earth, no Moon)": "a swing outside 13-25 deg over the Myr",
    "Fig. 2 (Mars, secular)": "the secular mean obliquity 5 deg or more higher before -6 Myr than after -4 Myr",
    "Fig. 2 (Mars, N-body)": "the N-body mean obliquity less than 5 deg higher in the older window than over [-4, 0] "
                             "Myr (La2004: +10), or an RMS above 3 deg against La2004 over [-4, 0] Myr",
    "Fig. 3": "RD4's obliquity amplitude more than 25% from N-body's, its dominant obliquity frequency or any resolved "
              "mode of planet 2 more than 5% off, or RD4 less than 100x faster than N-body",
    "Fig. 10 right": "as Fig. 10, on the psi + Omega = 180 maps (against Fig. 6)",
    "Fig. 11 right": "no island with psi + Omega = 0, any island with 180, or the 180 map's ridge above 2.2 d "
                     "(partly at best: the case is not the paper's)",
    "Fig. 12": "a's swing not below a quarter of b's or a not librating about 0; b's swing 10 deg or less or b not "
               "librating about 0; c librating with a half-width below 90 deg (partly at best: case not the paper's)",
    "Fig. 15": "obliquity not from below 5 deg to 70-90 deg, the obliquity's and e's dominant periods more than 15% "
               "apart, or psi + Omega librating in under half the 200-kyr windows or switching fewer than 2 times "
               "(partly if one or two of the three hold)",
    "Fig. 19 left": "the poles' peak-insolation range below 3x the equator's, or below the obliquity's own part "
                    "S0 (sin eps_max - sin eps_min)",
    "Figs. 13, 17 (islands e, f, g)": "no island with R0 within 15% of 31\"/yr, or fewer than two within 15% of 9\"/yr "
                                      "(partly if one)",
    "Fig. 13 right (psi0 + 180)": "an island with R0 within 15% of 31 or 9\"/yr on the psi0 = 101.78 map",
    "Fig. 4": "states 1 and 4 vanishing more than the printed precision (+-0.05 d, +-0.005 d) plus one scan step "
              "from 1.2 d (s4) or 0.35 d (s5) (then 'paper not reproduced' if milank's two periods keep the closed-form "
              "ratio of Ward & Hamilton 2004, which the paper's pair does not), or not vanishing at all",
    "Fig. 5": "a row whose two largest ridges are not both below 2 d, or the longer ridge's period "
              "ratio eps0 45 / eps0 0 outside 0.6-0.85 (cos 45 = 0.71)",
    "Fig. 6": "as Fig. 5, on the psi + Omega = 180 map",
    "Fig. 6 (locations)": "fewer than 70% of eps0 rows with each resonance's ridge within 10% in period (or one grid "
                          "step, if coarser) of Fig. 5's",
    "Figs. 5-6 (islands)": "no amplitude below 1.5 deg at 1.091 d with psi + Omega = 0, or the 180 map's "
                           "minimum less than 3x it",
    "Fig. 5 (N-body panel)": "fewer than 60% of eps0 rows with the RD4 and N-body ridges within one grid "
                             "step (not measured if either map's largest swing is below 5 deg)",
    "Fig. 7 (a)": "a swing of 2 deg or more, or psi + Omega librating",
    "Fig. 8 (b)": "a maximum outside 17-23 deg, or psi + Omega not librating about 0",
    "Fig. 8 (c)": "a swing of 1.5 deg or more, or a libration no tighter than b's",
    "Fig. 8 (d)": "a swing of 5 deg or less, or psi + Omega librating",
    "Fig. 9": "b's strongest q+ip line outside its precession-rate range (+-0.5\"/yr), or no line of "
              "d's s5 cluster (within 10% of 63.27\"/yr) inside d's range (+-2\"/yr)",
    "Fig. 10": "either resonance's ridge moved from set A's (median over the eps0 rows) by more than one grid "
               "step from the factor (alpha_B / alpha_A) |s_A| / |s_B|",
    "Fig. 11": "the largest swing above 2.2 d in any eps0 row, or not moving to shorter periods with eps0",
    "Fig. 13 left (arc)": "fewer than 3 points >= 70 deg with i0 <= 25 deg (the i0 = 35 edge, where RD4 "
                          "is not trusted, does not count), or all in one i0 row, in fewer than 3 e0 "
                          "columns, or with i0 not falling as e0 grows",
    "Fig. 13 left (point a)": "the i0 minimum in the e0 = 0.0417 column more than 1.5 steps from 10.71 deg, "
                              "or not below the column's values at 5 and 16 deg",
    "Fig. 13 left (psi0)": "a psi0 of 11.78, 101.78 or 191.78 deg whose largest swing in the arc's i0 rows is "
                           "below 70 deg or does not move to smaller e0 as i0 rises, or with the point-a minimum "
                           "(the rule of the point-a row)",
    "Fig. 13 right": "fewer than 20% of points above 60 deg, or swings above 60 deg missing from more than a fifth "
                     "of the eps0 rows or from more than half of the Prot columns",
    "Fig. 14": "a swing outside 7-13 deg, or psi + Omega not librating about 0 (centre within 15 deg)",
    "Fig. 16": "a strong q+ip line (>= 1% of the strongest) inside a's precession-rate range, or no "
               "8-12\"/yr line inside the middle half (25-75% quantiles) of b's precession rates",
    "Fig. 17": "either point's three leading obliquity lines missing 7-11\"/yr, or a swing of 60 deg or less",
    "Fig. 18": "no twin diverging within 1-4 Myr (a factor 2 of ~2 Myr) where the swing is >= 90 deg, or one "
               "diverging where the swing is 60 deg or less",
    "Fig. 19 right": "a pole's peak insolation below the equator's at any time, or the polar range "
                     "outside 25-60 W/m2 (partly if only the range misses)",
    "Table 4": "more than one resolved mode missing the paper's value by over 1% (the row then says "
               "whether milank agrees with REBOUND instead: 'paper not reproduced')",
    "Table 4 (three models)": "any [compare] tolerance of validation/cases/kepler62_A_gr_all.toml exceeded "
                              "(partly)",
}

def table3(ctx):
    paper = {"kepler62_A": ([4923.54, 659.46, 76.54, 53.24, 16.92], [-4932.41, -681.49, -21.71, -63.27]),
             "kepler62_B": ([2960.31, 409.23, 61.05, 38.16, 11.02], [-2966.71, -423.26, -14.07, -45.17])}
    for case, (gs, ss) in paper.items():
        text = ctx.run("eigen", os.path.join(CASES, case + ".toml"), capture=True)
        rows = list(csv.DictReader(text.splitlines()))
        g = [float(r["g_arcsec_yr"]) for r in rows]
        s = [float(r["s_arcsec_yr"]) for r in rows]
        worst = max([min(abs(x / p - 1) for x in g) for p in gs] + [min(abs(x / p - 1) for x in s) for p in ss])
        zero = min(abs(x) for x in s)
        ok = worst < 0.005 and zero < 1e-3
        ctx.record(f"Table 3 ({case[-1]})", "LL2 eigenfrequencies g_i, s_i (L344-348)",
                   f"largest difference {100 * worst:.2f}% (matched by value); zero mode {zero:.1e}\"/yr",
                   verdict(ok), f"milank eigen validation/cases/{case}.toml")


def table5(ctx):
    paper = {"kepler62_A": [2.785e-8, 1.023e-4, 2.698e-4, 0.1729, 0.08692],
             "kepler62_B": [4.551e-8, 1.025e-4, 2.838e-4, 0.1607, 0.07788]}
    for case, amps in paper.items():
        text = ctx.run("eigen", os.path.join(CASES, case + ".toml"), "--body", "f", capture=True)
        got = sorted(float(r["inc_amplitude_deg"]) for r in csv.DictReader(text.splitlines()))
        want = sorted(amps)
        diffs = [abs(g / w - 1) for g, w in zip(got, want)]
        big = max(diffs[-2:])
        small = max(diffs[:3])
        ok = big < 0.005 and small < 0.05
        worst = max(range(5), key=lambda i: diffs[i])
        ctx.record(f"Table 5 ({case[-1]})", "f's inclination amplitude per mode (L388-389)",
                   f"I4, I5 within {100 * big:.2f}%; small ones within {100 * small:.1f}% "
                   f"(worst {got[worst]:.4g} vs {want[worst]:.4g})",
                   verdict(ok) if ok else "partly", f"milank eigen validation/cases/{case}.toml --body f")


def fig2(ctx):
    d = ctx.path("fig2_earth_moon")
    ctx.run("run", os.path.join(CASES, "earth_forced_precession.toml"), "--out", d, "--quiet")
    b = summary(d)["bodies"]["Earth"]
    ok = 22.0 <= b["obliquity_min_deg"] and b["obliquity_max_deg"] <= 24.6 and 1.5 <= b["obliquity_amplitude_deg"] <= 2.8
    ctx.record("Fig. 2 (Earth, Moon)", "Earth with the Moon, next 1 Myr, compares well with Laskar 1993 (L307): 22.2-24.3 deg",
               f"{b['obliquity_min_deg']:.2f}..{b['obliquity_max_deg']:.2f} deg", verdict(ok),
               "milank run validation/cases/earth_forced_precession.toml")
    ctx.figure(d, "Earth", "fig2_earth_moon")
    d = ctx.path("fig2_earth_no_moon")
    ctx.run("run", os.path.join(CASES, "earth_no_moon.toml"), "--out", d, "--quiet")
    b = summary(d)["bodies"]["Earth"]
    ok = 13 <= b["obliquity_amplitude_deg"] <= 25
    ctx.record("Fig. 2 (Earth, no Moon)", "without the Moon the obliquity varies by ~20 deg over ~1 Myr (L62)",
               f"amplitude {b['obliquity_amplitude_deg']:.1f} deg", verdict(ok), "milank run validation/cases/earth_no_moon.toml")
    ctx.figure(d, "Earth", "fig2_earth_no_moon")
    d = ctx.path("fig2_mars_rd4")
    ctx.run("run", os.path.join(CASES, "mars_past.toml"), "--model", "rd4", "--out", d, "--quiet")
    t, eps = [], []
    with open(os.path.join(d, "Mars.csv")) as fh:
        for r in csv.DictReader(fh):
            t.append(float(r["time_yr"]))
            eps.append(float(r["obliquity_deg"]))
    old = [e for x, e in zip(t, eps) if x <= -6e6]
    new = [e for x, e in zip(t, eps) if x >= -4e6]
    shift = sum(old) / len(old) - sum(new) / len(new)
    ok = shift < 5
    ctx.record("Fig. 2 (Mars, secular)", "the secular model does not show the transition to higher obliquity ~5 Myr ago (L307)",
               f"mean obliquity [-10,-6] Myr minus [-4,0] Myr: {shift:+.1f} deg", verdict(ok),
               "milank run validation/cases/mars_past.toml --model rd4")
    ctx.figure(d, "Mars", "fig2_mars_rd4")


def fig4(ctx):
    text = ctx.run("cassini", os.path.join(CASES, "kepler62_A.toml"), "--body", "f", "--periods", "0.25:2:176", capture=True)
    by_mode = {}
    for r in csv.DictReader(text.splitlines()):
        by_mode.setdefault(int(r["mode"]), []).append((float(r["rot_period_days"]), r["theta1_deg"] != ""))
    crit = {}
    for m, rows in by_mode.items():
        gone = [p for p, has in rows if not has]
        crit[m] = min(gone) if gone else None
    # milank mode 5 = paper s4, mode 4 = paper s5 (FIGURES.md, mode numbering).
    c4, c5 = crit.get(5), crit.get(4)
    # The independent check: states 1 and 4 exist while alpha / |s| > (sin^2/3 I + cos^2/3 I)^3/2
    # (Ward & Hamilton 2004) and alpha goes as 1/P, so the two merge periods stand in the ratio
    # P_s4 / P_s5 = |s5| crit(I5) / (|s4| crit(I4)) whatever alpha is: 2.88 from the paper's own
    # Table 3 (s4, s5) and Table 5 (I4, I5). The paper's "~1.2" and "~0.35" give 3.43.
    def crit_ratio(i_deg):
        si, ci = math.sin(math.radians(i_deg)), math.cos(math.radians(i_deg))
        return (si ** (2 / 3) + ci ** (2 / 3)) ** 1.5
    closed = 63.27 * crit_ratio(0.08692) / (21.71 * crit_ratio(0.1729))
    step = (2.0 - 0.25) / 175  # the scan's grid
    found = c4 is not None and c5 is not None
    # The paper's values are read to two digits ("~1.2", "~0.35"): +-0.05 d and +-0.005 d, plus
    # one step of the scan.
    near = found and abs(c4 - 1.2) <= 0.05 + step and abs(c5 - 0.35) <= 0.005 + step
    consistent = found and abs((c4 / c5) / closed - 1) <= 2 * step / c5
    v = "agrees" if near else ("paper not reproduced" if consistent else "disagrees")
    ctx.record("Fig. 4", "Cassini states 1 and 4 merge and vanish at Prot ~1.2 d (s4) and ~0.35 d (s5) (L398)",
               (f"vanish from {c4:.3f} d (s4) and {c5:.3f} d (s5); their ratio {c4 / c5:.3f} against the closed form's "
                f"{closed:.3f} (Ward & Hamilton 2004, with the paper's s and I: any alpha); the paper's pair gives "
                f"{1.2 / 0.35:.2f}") if found else "states 1 and 4 do not vanish in 0.25-2 d",
               v, "milank cassini validation/cases/kepler62_A.toml --body f --periods 0.25:2:176")


def kepler_map(ctx, case, psi, name, periods=(0.3, 3.0)):
    n, years = ((16, 12), 3e5) if ctx.quick else ((50, 31), 1e6)
    text = toml_sweep(f"{name}", case + ".toml", "f", ["rd4"], ["obliquity", "libration"],
                      {"run.years": years, "run.output_years": 100.0, "body.f.spin.psi_plus_longa_deg": psi},
                      [("body.f.spin.rot_period_days", "log", periods[0], periods[1], n[0]),
                       ("body.f.spin.obliquity_deg", "linear", 0.0, 45.0, n[1])])
    pts, out = ctx.sweep(name, text)
    ctx.figure(out, None, name)
    return pts, out, f"milank sweep (rot_period_days {periods[0]}-{periods[1]} d log x obliquity_deg 0-45, {n[0]}x{n[1]}, "\
        f"RD4 {years:.0e} yr, psi_plus_longa_deg {psi})"


def side_ridges(pts, col, y, split):
    """The periods of the largest swing below and above `split` in the row y."""
    g = pts.grid(col)
    xs = pts.axis(0)
    lo = [x for x in xs if x < split] or xs[:1]
    hi = [x for x in xs if x >= split] or xs[-1:]
    return [max(lo, key=lambda x: g[(x, y)]), max(hi, key=lambda x: g[(x, y)])]


def fig5_6(ctx):
    col = "rd4_obliquity_amplitude_deg"
    res = {}
    for psi, fig in ((0.0, "Fig. 5"), (180.0, "Fig. 6")):
        pts, out, cmd = kepler_map(ctx, "kepler62_A", psi, f"fig{5 if psi == 0 else 6}_kepler62_A")
        ys = pts.axis(1)
        two_below_2d = all(all(x < 2.0 for x, _ in pts.ridges(col, y)[:2]) for y in ys)
        r0 = pts.ridges(col, ys[0])
        r45 = pts.ridges(col, ys[-1])
        long0 = max(x for x, _ in r0[:2])
        long45 = max(x for x, _ in r45[:2])
        factor = long45 / long0
        res[psi] = (pts, [pts.ridge(col, y) for y in ys])
        ok = two_below_2d and 0.6 <= factor <= 0.85
        ctx.record(fig, "two secular resonances, bright arcs ~cos(eps) at Prot <~ 2 d (L401, L405)",
                   f"the two largest ridges below 2 d in every eps0 row: {two_below_2d}; longer ridge at "
                   f"{long0:.2f} d (eps0 0) and {long45:.2f} d (eps0 45): factor {factor:.2f} (cos 45 = 0.71)",
                   verdict(ok), cmd)
    # Same locations, resonance by resonance: in each eps0 row, each resonance's ridge (the
    # largest swing on its side of P_split = sqrt(P_s5 P_s4) cos(eps0), P_s5 and P_s4 the two
    # ridges of Fig. 5's eps0 = 0 row: the arcs go as cos eps, L401) of Fig. 6 within 10% in
    # period of Fig. 5's, or within one grid step where the grid is coarser. (The "two largest
    # local maxima" of a row, used before, picked side lobes on the full grid.) 10% is the
    # statement's "same locations" read at the scale of the arcs (the two resonances lie a
    # factor ~3 apart) while "the structure is somewhat different" (L401): the psi+Omega = 0
    # and 180 ridges are the state-2 and state-4 sides of one resonance.
    pa, pb = res[0.0][0], res[180.0][0]
    xs = pa.axis(0)
    step = math.log(xs[1] / xs[0])
    tol = max(1.01 * step, math.log(1.10))
    r0 = sorted(x for x, _ in pa.ridges(col, 0.0)[:2])
    split0 = math.sqrt(r0[0] * r0[1])
    rows = pa.axis(1)
    same, worst = 0, 0.0
    for y in rows:
        split = split0 * math.cos(math.radians(y))
        shifts = [abs(math.log(a / b)) for a, b in zip(side_ridges(pa, col, y, split), side_ridges(pb, col, y, split))]
        same += all(v <= tol for v in shifts)
        worst = max([worst] + shifts)
    ctx.record("Fig. 6 (locations)", "the secular resonances appear in the same locations for psi+Omega = 180 (L401)",
               f"each resonance's ridge within {100 * (math.exp(tol) - 1):.0f}% in period of Fig. 5's in {same} of {len(rows)} "
               f"eps0 rows (largest shift {100 * (math.exp(worst) - 1):.1f}%; split at {split0:.2f} d x cos eps0)",
               verdict(same >= 0.7 * len(rows)), "the two sweeps above")
    # Islands near Cassini state 2 with psi+Omega = 0, none with 180 (L431): eps0 5-30 deg
    # at 1.091 d, 1-deg steps.
    years = 3e5 if ctx.quick else 1e6
    mins = {}
    for psi in (0.0, 180.0):
        text = toml_sweep(f"islands_{psi:.0f}", "kepler62_A.toml", "f", ["rd4"], ["obliquity"],
                          {"run.years": years, "run.output_years": 100.0, "body.f.spin.psi_plus_longa_deg": psi,
                           "body.f.spin.rot_period_days": 1.091},
                          [("body.f.spin.obliquity_deg", "linear", 5.0, 30.0, 26)])
        pts, _ = ctx.sweep(f"fig5_islands_{psi:.0f}", text)
        v = [(float(r[pts.keys[0]]), pts.value(r, col)) for r in pts.rows]
        mins[psi] = min(v, key=lambda t: t[1])
    (y0, v0), (y1, v1) = mins[0.0], mins[180.0]
    ok = v0 < 1.5 and v1 > 3 * v0
    ctx.record("Figs. 5-6 (islands)", "islands of small amplitude near Cassini state 2 with psi+Omega = 0, none with 180 (L431)",
               f"at 1.091 d, eps0 5-30: minimum {v0:.2f} deg at {y0:.0f} deg (psi+Omega 0) vs {v1:.2f} deg at {y1:.0f} (180)",
               verdict(ok), "milank sweep over obliquity_deg at rot_period_days 1.091, psi_plus_longa_deg 0 and 180")


def fig5_nbody(ctx):
    # Span: at least two periods of f's s4 mode (-21.7"/yr: 60 kyr) and of its precession,
    # so that the resonances exist to be compared (3e4 yr, half a period, left every
    # amplitude below 1 deg).
    n, years = (8, 1.2e5) if ctx.quick else (20, 2e5)
    text = toml_sweep("fig5_nbody", "kepler62_A.toml", "f", ["rd4", "nbody"], ["obliquity", "obliquity_frequency"],
                      {"run.years": years, "run.output_years": 50.0, "body.f.spin.psi_plus_longa_deg": 0.0},
                      [("body.f.spin.rot_period_days", "log", 0.3, 3.0, n),
                       ("body.f.spin.obliquity_deg", "linear", 0.0, 45.0, n)])
    pts, out = ctx.sweep("fig5_nbody", text)
    ctx.figure(out, None, "fig5_nbody")
    ys = pts.axis(1)
    shifts = []
    for y in ys:
        a = pts.ridge("rd4_obliquity_amplitude_deg", y)
        b = pts.ridge("nbody_obliquity_amplitude_deg", y)
        shifts.append(abs(math.log(a / b)))
    xs = pts.axis(0)
    step = math.log(xs[1] / xs[0])
    within = sum(s <= 1.01 * step for s in shifts) / len(shifts)
    ok = within >= 0.6
    # A ridge is a resonance only where the obliquity swings by degrees: below 5 deg in
    # either map there is no resonance to compare, and the row is not measured.
    peak = {m: max(v for v in pts.grid(f"{m}_obliquity_amplitude_deg").values() if v == v)
            for m in ("rd4", "nbody")}
    measured = min(peak.values()) >= 5.0
    ctx.record("Fig. 5 (N-body panel)", "the resonances are minutely shifted in the N-body solution (L405)",
               f"RD4 and N-body ridge periods within one grid step ({math.exp(step):.2f}x) in {100 * within:.0f}% of eps0 rows "
               f"({years:.0e} yr, one shared N-body orbit; largest amplitude RD4 {peak['rd4']:.1f}, N-body "
               f"{peak['nbody']:.1f} deg)" + ("" if measured else ": no resonance (< 5 deg), nothing to compare"),
               verdict(ok) if measured else "not measured",
               f"milank sweep, models rd4 + nbody, {n}x{n}; fails if fewer than 60% of rows agree")


def point_run(ctx, name, case, sets, years=None):
    d = ctx.path(name)
    argv = ["run", os.path.join(CASES, case), "--out", d, "--quiet"]
    for k, v in sets.items():
        argv += ["--set", f"{k}={v}"]
    if years:
        argv += ["--years", years]
    ctx.run(*argv)
    cmd = "milank run validation/cases/" + case + "".join(f" --set {k}={v}" for k, v in sets.items())
    return d, cmd


def lib_about_zero(p):
    return p.get("librates") and abs(p["center_deg"]) < p["half_width_deg"]


def fig7_9(ctx):
    pts = {"a": (0.595, 15.0), "b": (1.091, 7.5), "c": (1.091, 15.0), "d": (0.354, 22.5)}
    got = {}
    for k, (p, e) in pts.items():
        d, cmd = point_run(ctx, f"fig7_8_point_{k}", "kepler62_A.toml",
                           {"body.f.spin.rot_period_days": p, "body.f.spin.obliquity_deg": e,
                            "body.f.spin.psi_plus_longa_deg": 0.0})
        got[k] = (d, summary(d)["bodies"]["f"], cmd)
        ctx.figure(d, "f", f"fig7_8_point_{k}")
    d, b, cmd = got["a"]
    ctx.record("Fig. 7 (a)", "far from resonance: very small obliquity oscillation, psi+Omega circulates (L413, L419)",
               f"amplitude {b['obliquity_amplitude_deg']:.2f} deg; librates: {b['psi_plus_longa'].get('librates')}",
               verdict(b["obliquity_amplitude_deg"] < 2 and not b["psi_plus_longa"].get("librates")), cmd)
    d, b, cmd = got["b"]
    ok = 17 <= b["obliquity_max_deg"] <= 23 and lib_about_zero(b["psi_plus_longa"])
    ctx.record("Fig. 8 (b)", "resonance pumps the obliquity to ~20 deg; psi+Omega librates about 0 (L424)",
               f"max {b['obliquity_max_deg']:.1f} deg; psi+Omega {fmt_lib(b['psi_plus_longa'])}", verdict(ok), cmd)
    d, c, cmd = got["c"]
    hb = b["psi_plus_longa"].get("half_width_deg", 999)
    hc = c["psi_plus_longa"].get("half_width_deg", 999)
    ok = c["obliquity_amplitude_deg"] < 1.5 and hc < hb
    part = hc < hb and lib_about_zero(c["psi_plus_longa"])
    ctx.record("Fig. 8 (c)", "extremely close to Cassini state 2: obliquity oscillates by only ~0.7 deg, tighter libration (L413, L424)",
               f"amplitude {c['obliquity_amplitude_deg']:.2f} deg; libration half-width {hc:.1f} vs b's {hb:.1f} deg",
               "agrees" if ok else ("partly" if part else "disagrees"), cmd)
    d, b, cmd = got["d"]
    ok = b["obliquity_amplitude_deg"] > 5 and not b["psi_plus_longa"].get("librates")
    ctx.record("Fig. 8 (d)", "resonance with s5, large oscillation, not imprinted on psi+Omega (L415, L424)",
               f"amplitude {b['obliquity_amplitude_deg']:.1f} deg; librates: {b['psi_plus_longa'].get('librates')}", verdict(ok), cmd)
    sb = spectrum(ctx, got["b"][0], "f")
    f1 = sb["qp"][0][0]
    lo, hi = min(sb["R"]), max(sb["R"])
    ok_b = lo - 0.5 <= -f1 <= hi + 0.5
    sd = spectrum(ctx, got["d"][0], "f")
    lo_d, hi_d = min(sd["R"]), max(sd["R"])
    near = [f for f, _ in sd["qp"] if abs(-f / 63.27 - 1) < 0.1 and lo_d - 2 <= -f <= hi_d + 2]
    ctx.record("Fig. 9", "precession frequency near s4 at b, near the cluster at s5 at d (L429)",
               f"b: R {lo:.2f}..{hi:.2f}, strongest q+ip line {f1:.2f}\"/yr; d: R {lo_d:.1f}..{hi_d:.1f}, "
               f"s5-cluster lines inside: {', '.join(f'{f:.2f}' for f in near) or 'none'}",
               verdict(ok_b and bool(near)), "milank spectrum DIR --body f (points b, d)")


def fmt_lib(p):
    if not p.get("librates"):
        return "circulates"
    return f"librates, centre {p['center_deg']:.1f}, half-width {p['half_width_deg']:.1f} deg"


def precession_constant(ctx, case):
    """f's precession constant alpha, "/yr, at P = 1 d (the initial precession rate of a run at
    obliquity 0, R = alpha cos 0)."""
    d, _ = point_run(ctx, f"alpha_{case}", case + ".toml",
                     {"body.f.spin.rot_period_days": 1.0, "body.f.spin.obliquity_deg": 0.0}, years=1000)
    (r,) = read_series(os.path.join(d, "f.csv"), "precession_rate_arcsec_yr")
    return r[0]


def set_b_shift(ctx, pa, pb):
    """Set B's resonances against set A's (Fig. 10 against Figs. 5/6). The ridge of a mode lies
    where alpha(P) cos eps ~ |s| with alpha ~ 1/P, so set B's ridge moves by the factor
    (alpha_B / alpha_A) |s_A| / |s_B| at every eps0 (s from the paper's Table 3; milank's agree
    within 0.25%). Per eps0 row, each resonance's ridge (largest swing on its side of
    sqrt(P_s5 P_s4) cos eps0, from each map's eps0 = 0 row) is compared with that prediction,
    through the median over the eps0 rows of each resonance's measured factor, which must lie
    within one grid step of the coarser map of the prediction (a ridge is known to a step; at
    higher eps0 the state-2 structure moves single rows' ridges by a few steps, which the
    median does not follow).
    Returns (medians (s5, s4), predicted (s5, s4), measured factors at eps0 0, alpha_A,
    alpha_B, the grid step as a factor)."""
    col = "rd4_obliquity_amplitude_deg"
    alpha_a, alpha_b = precession_constant(ctx, "kepler62_A"), precession_constant(ctx, "kepler62_B")
    pred = [alpha_b / alpha_a * 63.27 / 45.17, alpha_b / alpha_a * 21.71 / 14.07]  # s5, s4
    step = max(math.log(p.axis(0)[1] / p.axis(0)[0]) for p in (pa, pb))
    splits = []
    for p in (pa, pb):
        r0 = sorted(x for x, _ in p.ridges(col, 0.0)[:2])
        splits.append(math.sqrt(r0[0] * r0[1]))
    per_row = []
    for y in pa.axis(1):
        c = math.cos(math.radians(y))
        ra, rb = side_ridges(pa, col, y, splits[0] * c), side_ridges(pb, col, y, splits[1] * c)
        per_row.append([b / a for a, b in zip(ra, rb)])
    medians = [quantile([f[k] for f in per_row], 0.5) for k in range(2)]
    return medians, pred, per_row[0], alpha_a, alpha_b, math.exp(step)


def fig10_row(ctx, name, pb, base, cmd):
    med, pred, f0, aa, ab, step = set_b_shift(ctx, Points(ctx.path(base, "points.csv")), pb)
    ok = all(abs(math.log(m / q)) <= 1.01 * math.log(step) for m, q in zip(med, pred))
    ctx.record(name, "set B: resonances pushed to longer rotation periods (L439, L443)",
               f"alpha(1 d) A {aa:.2f}, B {ab:.2f}\"/yr: predicted shifts s5 x{pred[0]:.2f}, s4 x{pred[1]:.2f}; measured "
               f"(median over eps0 rows) x{med[0]:.2f}, x{med[1]:.2f}, at eps0 0 x{f0[0]:.2f}, x{f0[1]:.2f} "
               f"(grid step x{step:.2f})", verdict(ok), cmd)


def fig10(ctx):
    pts_b, _, cmd = kepler_map(ctx, "kepler62_B", 0.0, "fig10_kepler62_B", periods=(0.3, 5.0))
    fig10_row(ctx, "Fig. 10", pts_b, "sweep_fig5_kepler62_A", cmd)


def fig10_right(ctx):
    pts_b, _, cmd = kepler_map(ctx, "kepler62_B", 180.0, "fig10_kepler62_B_180", periods=(0.3, 5.0))
    fig10_row(ctx, "Fig. 10 right", pts_b, "sweep_fig6_kepler62_A", cmd)


def tsys_arc(pts, col):
    """The arc of Fig. 13 left, judged below i0 = 25 deg: the i0 = 35 edge is where RD4 is not
    trusted (validation/cases/tsys_i35.toml is the shipped must-fail comparison), so points
    there do not count. An arc: >= 3 points >= 70 deg in >= 2 i0 rows and >= 3 e0 columns, its
    i0 falling as e0 grows (curved across the plane, not one row). (points, curved, ok)."""
    g = pts.grid(col)
    arc = sorted((e, i) for (e, i), v in g.items() if v >= 70 and i <= 25.0)
    arc_es = {e for e, _ in arc}
    arc_is = {i for _, i in arc}
    curved = bool(arc) and arc[0][1] > arc[-1][1]
    return arc, curved, len(arc) >= 3 and len(arc_is) >= 2 and len(arc_es) >= 3 and curved


def tsys_point_a(pts, col):
    """Point a of Fig. 13 left: the valley below the arc is flat along e0 (its minimum there
    moves with the grid), so the statement measured is the one about i0: in the e0 column
    nearest 0.0417, the amplitude's minimum over i0 in 5-16 deg lies within 1.5 grid steps of
    10.71 deg, and it is a minimum (below the column's values at 5 and 16 deg).
    (ok, e0 of the column, i0 of its minimum, the minimum, the i0 step, the column's ends)."""
    g = pts.grid(col)
    es, is_ = pts.axis(0), pts.axis(1)
    di = is_[1] - is_[0]
    e_a = min(es, key=lambda e: abs(e - 0.0417))
    column = {i: v for (e, i), v in g.items() if e == e_a and 5 <= i <= 16}
    im, vm = min(column.items(), key=lambda t: t[1])
    ends = (column[min(column)], column[max(column)])
    return abs(im - 10.71) <= 1.5 * di and vm < min(ends), e_a, im, vm, di, ends


def tsys_e0_i0(ctx, name, psi=None):
    """The e0 x i0 sweep of Fig. 13 left, at the shipped psi0 (281.78 deg) or another."""
    n, years = (12, 1e6) if ctx.quick else (20, 2e6)
    sets = {"run.years": years, "run.output_years": 100.0}
    if psi is not None:
        sets["body.planet2.spin.precession_angle_deg"] = psi
    text = toml_sweep(name, "tsys.toml", "planet2", ["rd4"], ["obliquity", "libration"], sets,
                      [("body.planet2.e", "linear", 0.001, 0.4, n), ("body.planet2.inc_deg", "linear", 0.001, 35.0, n)])
    pts, out = ctx.sweep(name, text)
    return pts, out, n, years


def ridge_rows(pts, col, rows):
    """(i0, e0 of the row's largest amplitude, that amplitude) for each i0 in rows."""
    g = pts.grid(col)
    return [(i, max(pts.axis(0), key=lambda e: g[(e, i)]), max(g[(e, i)] for e in pts.axis(0))) for i in rows]


def fig13_psi(ctx):
    """L501: "The secular resonance in this parameter space is insensitive to psi, and appears
    in all orientations of the equinox (psi = 11.78, 101.78, 191.78, 281.78 deg). However, the
    minimum ... (in which point a is located) disappears for psi != 281.78". The arc at another
    psi0 is judged as a ridge, since at those psi0 the whole band i0 >~ 22 deg also swings by
    >= 70 deg (the 70-deg rule of the arc row cannot isolate it there): in the arc's rows of the
    shipped map (i0 <= 25 with a swing >= 70 deg), each row's largest swing is >= 70 deg and its
    e0 falls as i0 rises (the curve)."""
    col = "rd4_obliquity_amplitude_deg"
    base = Points(ctx.path("sweep_fig13_tsys_e0_i0", "points.csv"))
    rows = [i for i, _, v in ridge_rows(base, col, base.axis(1)) if i <= 25.0 and v >= 70]
    res = []
    for psi in (11.78, 101.78, 191.78):
        pts, out, n, years = tsys_e0_i0(ctx, f"fig13_tsys_e0_i0_psi{psi:.0f}", psi)
        ctx.figure(out, None, f"fig13_left_psi{psi:.0f}")
        ridge = ridge_rows(pts, col, rows)
        arc_ok = len(ridge) >= 2 and all(v >= 70 for _, _, v in ridge) and ridge[-1][1] < ridge[0][1]
        a_ok, _, im, vm, _, ends = tsys_point_a(pts, col)
        res.append((psi, ridge, arc_ok, a_ok, im, vm))
    ok = bool(rows) and all(r[2] and not r[3] for r in res)
    fmt = lambda ridge: ", ".join(f"i0 {i:.1f}: {v:.0f} deg at e0 {e:.2f}" for i, e, v in ridge)
    ctx.record("Fig. 13 left (psi0)", "the arc appears for psi0 = 11.78, 101.78, 191.78 deg too; the point-a minimum "
               "only for 281.78 (L501)",
               "; ".join(f"psi0 {p}: ridge {fmt(r)} ({'an arc' if a else 'no arc'}), point-a minimum "
                         f"{'yes' if m else 'no'} (column minimum {v:.1f} deg at i0 {i:.1f})"
                         for p, r, a, m, i, v in res),
               verdict(ok), f"milank sweep (e0 x i0 {n}x{n}, RD4 {years:.0e} yr) at three more psi0")


def fig13(ctx):
    col = "rd4_obliquity_amplitude_deg"
    pts, out, n, years = tsys_e0_i0(ctx, "fig13_tsys_e0_i0")
    ctx.figure(out, None, "fig13_left")
    g = pts.grid(col)
    arc, curved, ok = tsys_arc(pts, col)
    ctx.record("Fig. 13 left (arc)", "a curved arc across e0 x i0 where the obliquity oscillates by ~70-110 deg (L474)",
               (f"{len(arc)} points >= 70 deg with i0 <= 25: " + ", ".join(f"({e:.2f}, {i:.1f})" for e, i in arc)
                + f"; i0 {'falls' if curved else 'does not fall'} as e0 grows (max {max(g.values()):.0f} deg)")
               if arc else f"no point >= 70 deg with i0 <= 25 (max {max(g.values()):.0f})",
               verdict(ok), f"milank sweep (e0 x i0 {n}x{n}, RD4 {years:.0e} yr)")
    ok, e_a, im, vm, di, ends = tsys_point_a(pts, col)
    ctx.record("Fig. 13 left (point a)", "a minimum below the arc at e0 = 0.0417, i0 = 10.71 deg (L471, L476)",
               f"in the e0 = {e_a:.3f} column: minimum {vm:.1f} deg at i0 {im:.2f} (step {di:.2f} deg; "
               f"{ends[0]:.1f} and {ends[1]:.1f} deg at the column's ends)", verdict(ok),
               "the sweep above; fails if the i0 minimum is more than 1.5 steps from 10.71 deg or not below the ends")
    n2 = (30, 25)  # the orbit is shared (spin keys only): 3 s at full resolution, in --quick too
    text = toml_sweep("fig13_tsys_prot_eps", "tsys.toml", "planet2", ["rd4"], ["obliquity", "libration"],
                      {"run.years": years, "run.output_years": 100.0},
                      [("body.planet2.spin.rot_period_days", "log", 0.1667, 10.0, n2[0]),
                       ("body.planet2.spin.obliquity_deg", "linear", 0.0, 90.0, n2[1])])
    pts2, out2 = ctx.sweep("fig13_tsys_prot_eps", text)
    ctx.figure(out2, None, "fig13_right")
    g2 = pts2.grid(col)
    v = list(g2.values())
    frac = sum(x > 60 for x in v) / len(v)
    # "throughout this space": swings above 60 deg in (nearly) every eps0 row and in at least
    # half of the Prot columns, besides a fifth of all points.
    xs2, ys2 = pts2.axis(0), pts2.axis(1)
    rows = sum(any(g2[(x, y)] > 60 for x in xs2) for y in ys2)
    cols = [x for x in xs2 if any(g2[(x, y)] > 60 for y in ys2)]
    ok = frac >= 0.2 and rows >= 0.8 * len(ys2) and len(cols) >= 0.5 * len(xs2)
    ctx.record("Fig. 13 right", "large obliquity oscillations throughout Prot x eps0 at e0 0.2, i0 20 deg (L471)",
               f"{100 * frac:.0f}% of points above 60 deg, in {rows} of {len(ys2)} eps0 rows and {len(cols)} of "
               f"{len(xs2)} Prot columns (up to {max(cols):.2f} d)" if cols else "no point above 60 deg", verdict(ok),
               f"milank sweep (Prot 0.1667-10 d x eps0 0-90, {n2[0]}x{n2[1]}, psi 281.78 fixed)")


def fig14_17(ctx):
    d, cmd = point_run(ctx, "fig14_point_a", "tsys.toml", {"body.planet2.e": 0.0417, "body.planet2.inc_deg": 10.71})
    b = summary(d)["bodies"]["planet2"]
    p = b["psi_plus_longa"]
    ok = 7 <= b["obliquity_amplitude_deg"] <= 13 and lib_about_zero(p) and abs(p["center_deg"]) < 15
    ctx.record("Fig. 14", "TSYS point a: psi+Omega librates about 0, obliquity still oscillates by ~10 deg (L476, L480)",
               f"amplitude {b['obliquity_amplitude_deg']:.1f} deg; {fmt_lib(p)}", verdict(ok), cmd)
    ctx.figure(d, "planet2", "fig14_point_a")
    s = spectrum(ctx, d, "planet2")
    lo, hi = min(s["R"]), max(s["R"])
    strong = s["qp"][0][1]
    inside = [f for f, a in s["qp"] if a >= 0.01 * strong and lo <= -f <= hi]
    db = ctx.path("fig15_point_b")
    ctx.run("run", os.path.join(CASES, "tsys.toml"), "--out", db, "--quiet")
    sb = spectrum(ctx, db, "planet2")
    lob, hib = min(sb["R"]), max(sb["R"])
    # "falls right on top of" (L499): the line inside the middle half of the precession rate's
    # values over the run (its 25-75% quantiles), not merely inside its whole range, which at
    # b spans 1.7-19"/yr as the obliquity swings.
    (rates,) = read_series(os.path.join(db, "planet2.csv"), "precession_rate_arcsec_yr")
    q25, q75 = quantile(rates, 0.25), quantile(rates, 0.75)
    on = [f for f, _ in sb["qp"] if 8 <= -f <= 12 and q25 <= -f <= q75]
    ctx.record("Fig. 16", "precession rate in a valley between inclination peaks at a; on the ~10\"/yr peak at b (L496, L499)",
               f"a: R {lo:.1f}..{hi:.1f}, strong q+ip lines inside: {len(inside)}; b (tsys.toml): line(s) "
               f"{', '.join(f'{f:.2f}' for f in on) or 'none'} inside R's middle half {q25:.1f}..{q75:.1f} "
               f"(range {lob:.1f}..{hib:.1f})",
               verdict(not inside and bool(on)), "milank spectrum (TSYS a; b = the shipped tsys.toml point)")
    res = {}
    for k, e in (("c", 18.35), ("d", 73.35)):
        dk, _ = point_run(ctx, f"fig17_point_{k}", "tsys.toml",
                          {"body.planet2.spin.rot_period_days": 1.027, "body.planet2.spin.obliquity_deg": e})
        res[k] = (summary(dk)["bodies"]["planet2"], spectrum(ctx, dk, "planet2"))
    lines = {k: [f for f, _ in v[1]["zeta"][:3]] for k, v in res.items()}
    near9 = all(any(7 <= abs(f) <= 11 for f in lines[k]) for k in lines)
    big = all(res[k][0]["obliquity_amplitude_deg"] > 60 for k in res)
    ctx.record("Fig. 17", "points c, d: nearly identical obliquity spectra crossing the ~9\"/yr peak; large oscillations (L511)",
               f"amplitudes {res['c'][0]['obliquity_amplitude_deg']:.0f}, {res['d'][0]['obliquity_amplitude_deg']:.0f} deg; "
               f"leading zeta lines c {', '.join(f'{f:.1f}' for f in lines['c'])}, d {', '.join(f'{f:.1f}' for f in lines['d'])}",
               verdict(near9 and big), "milank run tsys.toml --set planet2 Prot 1.027 d, eps0 18.35 / 73.35 (inferred points)")


def fig18(ctx):
    years = 4e6 if ctx.quick else 1e7  # twice the paper's ~2 Myr, in --quick too
    n = 4 if ctx.quick else 8
    text = toml_sweep("fig18_chaos", "tsys.toml", "planet2", ["rd4"], ["obliquity", "chaos"],
                      {"run.years": years, "run.output_years": 100.0, "body.planet2.spin.obliquity_deg": 36.72},
                      [("body.planet2.spin.rot_period_days", "log", 0.25, 0.49, n)],
                      extra="\n[chaos]\ndelta_obliquity_deg = 0.01\nthreshold_deg = 10.0\n")
    pts, out = ctx.sweep("fig18_chaos", text)
    ctx.figure(out, None, "fig18_chaos")
    rows = pts.rows
    div = [(float(r[pts.keys[0]]), pts.value(r, "rd4_divergence_time_yr"), pts.value(r, "rd4_obliquity_amplitude_deg"))
           for r in rows]
    diverged = [(p, t, a) for p, t, a in div if not math.isnan(t)]
    txt = "; ".join(f"{p:.2f} d: {('diverged at %.2g yr' % t) if not math.isnan(t) else 'no divergence'} (amplitude {a:.0f})"
                    for p, t, a in div)
    # "~2 Myr" read as within a factor 2 (1-4 Myr); ">~100 deg" as >= 90 deg.
    at_2myr = [(p, t, a) for p, t, a in diverged if 1e6 <= abs(t) <= 4e6 and a >= 90]
    ok = bool(at_2myr) and all(a > 60 for _, _, a in diverged)
    ctx.record("Fig. 18", "two runs differing by 0.01 deg in eps0 diverge at ~2 Myr where the amplitude is >~100 deg (L515-516)",
               txt + f"; diverging in 1-4 Myr with a swing >= 90 deg: {len(at_2myr)}", verdict(ok),
               f"milank sweep, record chaos (twin +0.01 deg, threshold 10 deg), eps0 36.72, {years:.0e} yr")


def fig19(ctx):
    d, cmd = point_run(ctx, "fig19_right", "kepler62_A.toml",
                       {"body.f.spin.rot_period_days": 0.6, "body.f.spin.obliquity_deg": 52.5,
                        "body.f.spin.psi_plus_longa_deg": 0.0}, years=(2e5 if ctx.quick else None))
    ins = ctx.path("fig19_insolation")
    ctx.run("insolation", d, "--body", "f", "--out", ins, "--quiet", "--latitudes", "-90:90:19")
    rows = list(csv.DictReader(open(os.path.join(ins, "insolation.csv"))))
    by = {}
    for r in rows:
        by.setdefault(float(r["latitude_deg"]), []).append(float(r["insolation_w_m2"]))
    spread = {lat: max(v) - min(v) for lat, v in by.items()}
    poles = max(spread[90.0], spread[-90.0])
    above = all(max(a, b) > c for a, b, c in zip(by[90.0], by[-90.0], by[0.0]))
    ok = above and 25 <= poles <= 60
    ctx.record("Fig. 19 right", "the poles receive more intense peak insolation than the equator; they vary by ~40 W/m2 (L542)",
               f"a pole above the equator at every time: {above}; polar peak range {poles:.0f} W/m2",
               "agrees" if ok else ("partly" if above else "disagrees"), cmd + "; milank insolation")
    ctx.figure(ins, "insolation", "fig19_right")


# --- rows added by the second edition (issue 21): Figs. 3, 12, 15, 19 left, the right
# panels of Figs. 10 and 11, Fig. 2 Mars N-body, TSYS islands e-g and the psi + 180 test.

def read_series(path, *cols):
    """Columns of a run's body CSV as lists of floats."""
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    return [[float(r[c]) for r in rows] for c in cols]


def mean(v):
    return sum(v) / len(v)


def fig2_mars_nbody(ctx):
    """Fig. 2 lower right: Mars's obliquity driven by an N-body orbit shows the ~5 Myr
    transition (L307). --quick integrates 7 Myr back (the transition is at 4-5 Myr: La2004's
    mean obliquity is 36.3 deg over [-7, -5.5] Myr, 26.1 over [-4, 0]); the full run 10 Myr."""
    years = -7e6 if ctx.quick else -1e7
    old = (-7e6, -5.5e6) if ctx.quick else (-1e7, -6e6)
    d = ctx.path("fig2_mars_nbody")
    ctx.run("run", os.path.join(CASES, "mars_past.toml"), "--out", d, "--quiet", f"--years={years}")
    t, eps = read_series(os.path.join(d, "Mars.csv"), "time_yr", "obliquity_deg")
    with open(os.path.join(ROOT, "data", "la2004_mars_past_10myr.csv")) as fh:
        la = {round(float(r["t_kyr"]) * 1e3): math.degrees(float(r["obliquity_rad"]))
              for r in csv.DictReader(l for l in fh if not l.startswith("#"))}
    win = lambda lo, hi: [e for x, e in zip(t, eps) if lo <= x <= hi]
    shift = mean(win(*old)) - mean(win(-4e6, 0.0))
    recent = [(x, e) for x, e in zip(t, eps) if -4e6 <= x <= 0 and round(x) in la]
    rms = math.sqrt(mean([(e - la[round(x)]) ** 2 for x, e in recent]))
    la_shift = mean([v for k, v in la.items() if old[0] <= k <= old[1]]) - mean([v for k, v in la.items() if -4e6 <= k <= 0])
    ok = shift >= 5 and rms <= 3
    ctx.record("Fig. 2 (Mars, N-body)", "with an N-body orbit the transition to higher obliquity ~5 Myr ago appears (L307)",
               f"mean obliquity [{old[0] / 1e6:.1f},{old[1] / 1e6:.1f}] Myr minus [-4,0] Myr: {shift:+.1f} deg "
               f"(La2004 {la_shift:+.1f}); RMS against La2004 over [-4,0] Myr {rms:.2f} deg",
               verdict(ok), f"milank run validation/cases/mars_past.toml --years {years:.0e}")
    ctx.figure(d, "Mars", "fig2_mars_nbody")


def fig3(ctx):
    """Fig. 3: TSYS, secular against N-body (L317-324): "some drift ... the secular model does an
    adequate job reproducing the general behavior"; "the amplitudes of the oscillations and
    approximate frequencies very well"; "millions of years in seconds, compared to hours"."""
    # 2e5 yr resolves planet 2's two leading modes (g2, s2: 1.6e5 yr resolution ~8"/yr).
    years = 2e5 if ctx.quick else 5e5
    d = ctx.path("fig3_tsys_compare")
    try:
        ctx.run("compare", os.path.join(CASES, "tsys.toml"), "--out", d, "--quiet", "--years", years,
                "--output-years", 100)
    except RuntimeError as e:
        if "exit 6" not in str(e):  # outside a [compare] tolerance: the report is written
            raise
    with open(os.path.join(d, "report.json")) as fh:
        rep = json.load(fh)
    obl = {o["model"]: o for o in rep["obliquity"] if o["body"] == "planet2"}
    rd, nb = obl["rd4"], obl["nbody"]
    amp = abs(rd["obliquity_amplitude_deg"] / nb["obliquity_amplitude_deg"] - 1)
    fr = abs(rd["obliquity_frequency"]["freq_arcsec_yr"] / nb["obliquity_frequency"]["freq_arcsec_yr"] - 1)
    modes = [(f["mode"], f["rd4_vs_nbody_rel_diff"]) for f in rep["frequencies"]
             if f["body"] == "planet2" and f.get("identified") and f.get("rd4_vs_nbody_rel_diff") is not None]
    worst_mode = max((abs(v) for _, v in modes), default=float("nan"))
    cost = {r["model"]: r["run_time_s"] for r in rep["runs"]}
    speed = cost["nbody"] / max(cost["rd4"], 1e-9)
    drift = rd["obliquity_frequency"]["drift_deg"]
    ok = amp <= 0.25 and fr <= 0.05 and bool(modes) and worst_mode <= 0.05 and speed >= 100
    ctx.record("Fig. 3", "secular vs N-body on TSYS: some drift, amplitudes and approximate frequencies reproduced, in a small "
               "fraction of the time (L321, L324)",
               f"planet 2 over {years:.0e} yr, RD4 vs N-body: obliquity amplitude {rd['obliquity_amplitude_deg']:.1f} vs "
               f"{nb['obliquity_amplitude_deg']:.1f} deg ({100 * amp:.0f}%), dominant obliquity frequency {100 * fr:.1f}% "
               f"(phase drift {drift:+.0f} deg), planet 2's modes {', '.join(f'{m} {100 * v:+.1f}%' for m, v in modes) or 'none resolved'}; "
               f"RD4 {cost['rd4']:.3f} s vs N-body {cost['nbody']:.0f} s ({speed:.0f}x)",
               verdict(ok), f"milank compare validation/cases/tsys.toml --years {years:.0e}")
    ctx.figure(d, "planet2_obliquity", "fig3_tsys_obliquity")


def row_islands(pts, col, y):
    """Islands along the first axis in the row y: interior local minima below a quarter of the
    nearest local maximum on each side (the ridges bounding them). [(x, value, ridge_x, ridge_value)],
    the ridge being the larger of the two."""
    g = pts.grid(col)
    xs = pts.axis(0)
    v = [g[(x, y)] for x in xs]
    out = []
    for i in range(1, len(xs) - 1):
        if not (v[i] <= v[i - 1] and v[i] <= v[i + 1]):
            continue
        lo = [j for j in range(i - 1, -1, -1) if (j == 0 or v[j] >= v[j - 1]) and v[j] >= v[j + 1]]
        hi = [j for j in range(i + 1, len(xs)) if (j == len(xs) - 1 or v[j] >= v[j + 1]) and v[j] >= v[j - 1]]
        if not lo or not hi:
            continue
        left, right = lo[0], hi[0]
        if v[i] < 0.25 * v[left] and v[i] < 0.25 * v[right]:
            r = left if v[left] >= v[right] else right
            out.append((xs[i], v[i], xs[r], v[r]))
    return out


def hd40307_map(ctx, psi):
    n, years = ((15, 7), 3e5) if ctx.quick else ((30, 13), 1e6)
    name = "fig11_hd40307" if psi == 0 else "fig11_hd40307_180"
    text = toml_sweep(name, "hd40307.toml", "g", ["rd4"], ["obliquity", "libration"],
                      {"run.years": years, "run.output_years": 100.0, "body.g.spin.psi_plus_longa_deg": psi},
                      [("body.g.spin.rot_period_days", "log", 0.5, 5.0, n[0]),
                       ("body.g.spin.obliquity_deg", "linear", 0.0, 60.0, n[1])])
    pts, out = ctx.sweep(name, text)
    ctx.figure(out, None, name)
    return pts, years


def fig11_12(ctx):
    """Fig. 11 both panels and Fig. 12's points a, b, c picked on milank's own maps by the rule
    of FIGURES.md (the paper gives no coordinates)."""
    col = "rd4_obliquity_amplitude_deg"
    maps = {psi: hd40307_map(ctx, psi) for psi in (0.0, 180.0)}
    pts0, years = maps[0.0]
    pts1, _ = maps[180.0]
    ridges = [pts0.ridge(col, y) for y in pts0.axis(1)]
    ok = all(r <= 2.2 for r in ridges) and ridges[-1] < ridges[0]
    ctx.record("Fig. 11", "HD 40307 g: a secular resonance at rotation periods <~ 2 d (L454); case NOT Brasser's Table 6",
               f"largest amplitude at {ridges[0]:.2f} d (eps0 0) .. {ridges[-1]:.2f} d (eps0 60)",
               "partly" if ok else "disagrees", "milank sweep validation/sweeps/hd40307_g.toml (coarser in --quick)")
    isl0 = [(y,) + t for y in pts0.axis(1) for t in row_islands(pts0, col, y)]
    isl1 = [(y,) + t for y in pts1.axis(1) for t in row_islands(pts1, col, y)]
    ridges1 = [pts1.ridge(col, y) for y in pts1.axis(1)]
    ok = bool(isl0) and not isl1 and all(r <= 2.2 for r in ridges1)
    ctx.record("Fig. 11 right", "psi+Omega = 180: the same resonance, near Cassini state 4, without the islands of "
               "state 2 (L454, L462)",
               f"ridge at {ridges1[0]:.2f} d (eps0 0) .. {ridges1[-1]:.2f} d (eps0 60); islands (below a quarter of both "
               f"bounding ridges): {len(isl0)} with psi+Omega 0 ("
               + ", ".join(f"{v:.1f} deg at ({x:.2f} d, {y:.0f})" for y, x, v, _, _ in isl0) + f"), {len(isl1)} with 180",
               "partly" if ok else "disagrees", "the two HD 40307 sweeps (psi+Omega 0 and 180)")
    if not isl0:
        ctx.record("Fig. 12", "a approaches Cassini state 2 (small swing); b librates about state 2 with a large swing; "
                   "c near state 4 (L459)", "no island on the psi+Omega = 0 map to place a", "not measured", "-")
        return
    y, xa, va, xb, vb = min(isl0, key=lambda t: t[2])
    xc = pts1.ridge(col, y)
    got = {}
    for k, (p, psi) in {"a": (xa, 0.0), "b": (xb, 0.0), "c": (xc, 180.0)}.items():
        d, _ = point_run(ctx, f"fig12_point_{k}", "hd40307.toml",
                         {"body.g.spin.rot_period_days": p, "body.g.spin.obliquity_deg": y,
                          "body.g.spin.psi_plus_longa_deg": psi}, years=years)
        got[k] = summary(d)["bodies"]["g"]
        ctx.figure(d, "g", f"fig12_point_{k}")
    a, b, c = got["a"], got["b"], got["c"]
    pa, pb, pc = a["psi_plus_longa"], b["psi_plus_longa"], c["psi_plus_longa"]
    ok_a = a["obliquity_amplitude_deg"] < 0.25 * b["obliquity_amplitude_deg"] and lib_about_zero(pa)
    ok_b = b["obliquity_amplitude_deg"] > 10 and lib_about_zero(pb)
    ok_c = not pc.get("librates") or pc.get("half_width_deg", 0) > 90
    ctx.record("Fig. 12", "a approaches Cassini state 2 (small swing); b librates about state 2 with a large swing; "
               "c near state 4 (L459)",
               f"eps0 {y:.0f} deg: a {xa:.2f} d amplitude {a['obliquity_amplitude_deg']:.1f} deg, psi+Omega {fmt_lib(pa)}; "
               f"b {xb:.2f} d amplitude {b['obliquity_amplitude_deg']:.1f} deg, {fmt_lib(pb)}; "
               f"c {xc:.2f} d (psi+Omega 180) {fmt_lib(pc)}",
               "partly" if (ok_a and ok_b and ok_c) else "disagrees",
               "milank run validation/cases/hd40307.toml at the points picked on the Fig. 11 maps")


def windows_librating(t, angle_deg, width_yr):
    """Per window of width_yr: True where the unwrapped angle spans less than 360 deg (it
    librates: it never completes a circuit), False where it circulates."""
    out, start, lo, hi, prev, acc = [], t[0], None, None, None, 0.0
    for x, a in zip(t, angle_deg):
        if prev is not None:
            acc += (a - prev + 180.0) % 360.0 - 180.0
        prev = a
        if x - start >= width_yr:
            out.append(hi - lo < 360.0)
            start, lo, hi = x, None, None
        lo = acc if lo is None else min(lo, acc)
        hi = acc if hi is None else max(hi, acc)
    return out


def dominant_period(t, v):
    """The period of the largest line of a real series (mean removed; a DFT on a log grid of
    400 periods from 4 samples to half the span: 1.6% apart over 2 Myr at 1-kyr samples)."""
    n = len(v)
    m = mean(v)
    span = t[-1] - t[0]
    dt = span / (n - 1)
    periods = [0.5 * span * (8 * dt / span) ** (k / 399) for k in range(400)]

    def power(p):
        w = 2 * math.pi / p
        c = sum((x - m) * math.cos(w * s) for s, x in zip(t, v))
        s_ = sum((x - m) * math.sin(w * s) for s, x in zip(t, v))
        return c * c + s_ * s_

    pw = [power(p) for p in periods]
    k = max(range(1, len(pw) - 1), key=lambda i: pw[i])
    return periods[k]


def fig15(ctx):
    """Fig. 15, TSYS point b (candidate: the shipped tsys.toml point, the one point the two
    panels of Fig. 13 share; the paper gives no coordinates): L485, L488, L499."""
    d = ctx.path("fig15_point_b")
    ctx.run("run", os.path.join(CASES, "tsys.toml"), "--out", d, "--quiet")
    t, eps, e, ang = read_series(os.path.join(d, "planet2.csv"), "time_yr", "obliquity_deg", "e", "psi_plus_longa_deg")
    win = windows_librating(t, ang, 2e5)
    frac = sum(win) / len(win)
    switches = sum(a != b for a, b in zip(win, win[1:]))
    step = max(1, len(t) // 2000)
    po = dominant_period(t[::step], eps[::step])
    pe = dominant_period(t[::step], e[::step])
    ok_range = min(eps) < 5 and 70 <= max(eps) <= 90
    ok_freq = abs(po / pe - 1) <= 0.15
    ok_lib = frac >= 0.5 and switches >= 2
    n_ok = ok_range + ok_freq + ok_lib
    ctx.record("Fig. 15", "within the resonance: obliquity from nearly zero to 80 deg; obliquity and e with nearly the same "
               "frequency; psi+Omega librates much of the time, periodically switching to circulation (L485, L488)",
               f"obliquity {min(eps):.1f}..{max(eps):.1f} deg; dominant period obliquity {po / 1e3:.0f} kyr, e {pe / 1e3:.0f} kyr "
               f"({100 * (po / pe - 1):+.0f}%); psi+Omega librates in {sum(win)} of {len(win)} 200-kyr windows, {switches} switches "
               "(point: the shipped tsys.toml, a candidate)",
               "agrees" if n_ok == 3 else ("partly" if n_ok >= 1 else "disagrees"), "milank run validation/cases/tsys.toml")


def fig19_left(ctx):
    """Fig. 19 left, point b (1.09 d, 7.5 deg): the peak insolation "changes dramatically ...
    especially for the poles, as the obliquity oscillates" (L542). At a pole the peak daily
    insolation is S0 sin(eps) / rho^2 at the summer solstice (Berger 1978; rho = r/a), so the
    obliquity's swing alone moves it by S0 (sin eps_max - sin eps_min) at rho = 1, while the
    equator's peak changes only through the distance and ~(1 - cos eps). Over the full 1 Myr in
    --quick too: the resonant swing takes ~1 Myr (2e5 yr moves eps only 7.5 -> 8.9 deg)."""
    d, cmd = point_run(ctx, "fig19_left", "kepler62_A.toml",
                       {"body.f.spin.rot_period_days": 1.09, "body.f.spin.obliquity_deg": 7.5,
                        "body.f.spin.psi_plus_longa_deg": 0.0})
    ins = ctx.path("fig19_left_insolation")
    ctx.run("insolation", d, "--body", "f", "--out", ins, "--quiet", "--latitudes", "-90:90:19")
    by = {}
    with open(os.path.join(ins, "insolation.csv")) as fh:
        for r in csv.DictReader(fh):
            by.setdefault(float(r["latitude_deg"]), []).append(float(r["insolation_w_m2"]))
    (eps,) = read_series(os.path.join(d, "f.csv"), "obliquity_deg")
    s0 = summary(d)["derived"]["illumination"]["f"]["flux_w_m2_at_a0"]  # 573.18 W/m2 (L542)
    rng = {lat: max(v) - min(v) for lat, v in by.items()}
    pole = max(rng[90.0], rng[-90.0])
    own = s0 * (math.sin(math.radians(max(eps))) - math.sin(math.radians(min(eps))))
    ok = pole >= 3 * rng[0.0] and pole >= own
    ctx.record("Fig. 19 left", "point b: the peak insolation changes dramatically, especially at the poles, as the obliquity "
               "oscillates (L542)",
               f"obliquity {min(eps):.1f}..{max(eps):.1f} deg; peak-insolation range: poles {pole:.0f} W/m2, equator "
               f"{rng[0.0]:.0f} W/m2; the obliquity's own part at a pole S0 (sin eps_max - sin eps_min) = {own:.0f} W/m2",
               verdict(ok), cmd + "; milank insolation")
    ctx.figure(ins, "insolation", "fig19_left")


def islands_2d(pts, col):
    """Islands of a 2-axis map: interior points (an edge point cannot be shown to be a minimum)
    no higher than any of their 8 neighbours and below half the highest amplitude within two
    grid steps."""
    g = pts.grid(col)
    xs, ys = pts.axis(0), pts.axis(1)
    out = []
    for i, x in enumerate(xs[1:-1], start=1):
        for j, y in enumerate(ys[1:-1], start=1):
            v = g[(x, y)]
            near = [g[(xs[a], ys[b])] for a in range(max(0, i - 1), min(len(xs), i + 2))
                    for b in range(max(0, j - 1), min(len(ys), j + 2)) if (a, b) != (i, j)]
            ring = [g[(xs[a], ys[b])] for a in range(max(0, i - 2), min(len(xs), i + 3))
                    for b in range(max(0, j - 2), min(len(ys), j + 3))]
            if all(v <= w for w in near) and v < 0.5 * max(ring):
                out.append((x, y, v))
    return out


def tsys_islands(ctx):
    """Islands e, f, g of Fig. 13 right (L513) and their absence with psi0 + 180 (L526): on the
    Prot x eps0 map (e0 0.2, i0 20 deg, psi0 281.78 deg), islands by the rule of islands_2d,
    each with its initial precession rate R0 from a run at that point; e: R0 within 15% of
    ~31"/yr, f and g: within 15% of ~9"/yr. The same map with psi0 = 101.78 must hold no island
    near those rates."""
    col = "rd4_obliquity_amplitude_deg"
    years = 2e6
    found = {}
    for psi in (281.78, 101.78):
        name = f"tsys_islands_{psi:.0f}"
        text = toml_sweep(name, "tsys.toml", "planet2", ["rd4"], ["obliquity"],
                          {"run.years": years, "run.output_years": 100.0, "body.planet2.spin.precession_angle_deg": psi},
                          [("body.planet2.spin.rot_period_days", "log", 0.1667, 10.0, 30),
                           ("body.planet2.spin.obliquity_deg", "linear", 0.0, 90.0, 25)])
        pts, out = ctx.sweep(name, text)
        ctx.figure(out, None, name)
        rows = []
        for x, y, v in islands_2d(pts, col):
            dk, _ = point_run(ctx, f"{name}_{x:.3f}_{y:.1f}", "tsys.toml",
                              {"body.planet2.spin.rot_period_days": x, "body.planet2.spin.obliquity_deg": y,
                               "body.planet2.spin.precession_angle_deg": psi}, years=1000)
            (r0,) = read_series(os.path.join(dk, "planet2.csv"), "precession_rate_arcsec_yr")
            rows.append((x, y, v, r0[0]))
        found[psi] = rows
    near = lambda rows, f0: [r for r in rows if abs(r[3] / f0 - 1) <= 0.15]
    e0, fg0 = near(found[281.78], 31.0), near(found[281.78], 9.0)
    e1, fg1 = near(found[101.78], 31.0), near(found[101.78], 9.0)
    fmt = lambda rows: ", ".join(f"{v:.0f} deg at ({x:.2f} d, {y:.0f}) R0 {r:.1f}" for x, y, v, r in rows) or "none"
    ok = bool(e0) and len(fg0) >= 2
    ctx.record("Figs. 13, 17 (islands e, f, g)", "islands of low amplitude where R0 is near the ~31\"/yr line (e) and the "
               "~9\"/yr line (f, g) (L513)",
               f"{len(found[281.78])} islands; near 31\"/yr: {fmt(e0)}; near 9\"/yr: {fmt(fg0)}",
               "agrees" if ok else ("partly" if e0 and fg0 else "disagrees"),
               "milank sweep tsys.toml planet2 Prot 0.1667-10 d x eps0 0-90, 30x25, 2 Myr")
    ok = (e0 or fg0) and not e1 and not fg1
    ctx.record("Fig. 13 right (psi0 + 180)", "with psi0 rotated by 180 deg the islands e, f, g do not appear (L526)",
               f"psi0 101.78: islands near 31 or 9\"/yr: {fmt(e1 + fg1)} (all islands: {fmt(found[101.78])})",
               verdict(ok) if (e0 or fg0) else "not measured", "the same map with precession_angle_deg = 101.78")


# The paper's Table 4 (N-body eigenfrequencies, mass set A, arcsec/yr, L362-372) in its
# mode order (1 = c, 2 = b, 3 = d, 4 = e, 5 = f for g; s3 is the invariable plane's zero).
PAPER_TABLE4_A = {"g": [4877.92, 630.38, 75.07, 53.21, 16.90], "s": [-4886.79, -681.71, None, -21.70, -63.28]}
# The same modes in the secular Table 3 (L344-348), to match the paper's modes to milank's.
PAPER_TABLE3_A = {"g": [4923.54, 659.46, 76.54, 53.24, 16.92], "s": [-4932.41, -681.49, None, -21.71, -63.27]}


def table4_fig3(ctx):
    """Table 4 against the paper's printed numbers and against REBOUND. milank's N-body run of
    Kepler-62 A with GR on every planet (the set-up of data/peers/rebound_kepler62_A_gr_all_freqs.json,
    REBOUND WHFast over 3.3e5 yr); each paper mode matched to milank's by its secular (Table 3)
    value; milank's N-body frequency of that mode held to the paper's printed N-body value and
    to REBOUND's, each within 1% (REBOUND's own two half-spans differ by up to 0.7% in e's g).
    Where milank agrees with REBOUND and both miss the paper, the paper's value is the one not
    reproduced, and the row says so instead of counting it as agreement."""
    d = ctx.path("table4_kepler62_A_gr_all")
    years = 1.6e5 if ctx.quick else 3.3e5
    argv = ["compare", os.path.join(CASES, "kepler62_A_gr_all.toml"), "--out", d, "--quiet"]
    if ctx.quick:
        argv += ["--years", years, "--output-years", 50]
    try:
        ctx.run(*argv)
        status = "passed its [compare] tolerances"
    except RuntimeError as e:
        if "exit 6" not in str(e):
            raise
        status = f"did not pass: {str(e)[-160:]}"
    with open(os.path.join(d, "report.json")) as fh:
        rep = json.load(fh)
    with open(os.path.join(ROOT, "data", "peers", "rebound_kepler62_A_gr_all_freqs.json")) as fh:
        rebound = dict(json.load(fh)["values"])
    paper_ok, rebound_ok, resolved, total, notes = 0, 0, 0, 0, []
    for kind in ("g", "s"):
        for k, (p4, p3) in enumerate(zip(PAPER_TABLE4_A[kind], PAPER_TABLE3_A[kind])):
            if p4 is None:
                continue
            total += 1
            cand = [r for r in rep["frequencies"] if r["kind"] == kind and r.get("ll2_arcsec_yr") is not None]
            m = min(cand, key=lambda r: abs(r["ll2_arcsec_yr"] / p3 - 1))
            nb = m.get("nbody_arcsec_yr") if m.get("identified") else None
            if nb is None:
                notes.append(f"{kind}{k + 1} ({m['body']}) not resolved")
                continue
            resolved += 1
            dp = nb / p4 - 1
            rb = rebound.get(m["mode"])
            dr = nb / rb - 1 if rb else None
            paper_ok += abs(dp) <= 0.01
            rebound_ok += dr is not None and abs(dr) <= 0.01
            notes.append(f"{kind}{k + 1} ({m['body']}) {nb:.2f}: paper {p4} ({100 * dp:+.1f}%), REBOUND "
                         + (f"{rb} ({100 * dr:+.2f}%)" if rb else "n/a"))
    if paper_ok >= resolved - 1:
        v = "agrees"
    elif rebound_ok >= resolved - 1:
        v = "paper not reproduced"
    else:
        v = "disagrees"
    ctx.record("Table 4", "N-body eigenfrequencies of set A, printed to 0.01\"/yr (L362-372)",
               f"{paper_ok} of {resolved} resolved modes (of {total}) within 1% of the paper, {rebound_ok} within 1% "
               f"of REBOUND ({years:.0e} yr, GR on every planet): " + "; ".join(notes),
               v, f"milank compare validation/cases/kepler62_A_gr_all.toml" + (f" --years {years:.0e}" if ctx.quick else ""))
    ctx.record("Table 4 (three models)", "N-body frequencies within a few % of the secular ones (L355-373)", status,
               "agrees" if status.startswith("passed") else "partly", "the compare above")


ITEMS = [table3, table5, fig2, fig2_mars_nbody, fig3, fig4, fig5_6, fig5_nbody, fig7_9, fig10, fig10_right, fig11_12,
         fig13, fig13_psi, tsys_islands, fig14_17, fig15, fig18, fig19_left, fig19, table4_fig3]


def git_commit():
    """HEAD's short hash, with "+changes" when the work tree differs from it."""
    try:
        head = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True).stdout.strip()
        return head + ("+changes" if dirty else "") if head else "unknown"
    except OSError:
        return "unknown"


def write_results(ctx, total_s):
    commits = ", ".join(sorted(ctx.commits)) or git_commit()
    lines = [f"Run: `validation/paper/reproduce.sh{' --quick' if ctx.quick else ''}`, "
             f"{time.strftime('%Y-%m-%d')}, commit {commits}, {ctx.item_seconds / 60:.1f} min wall on {os.cpu_count()} "
             "cores" + (f" (resumed: {total_s / 60:.1f} min in the last invocation)" if ctx.resumed else "") + ".", "",
             "| item | the paper states | milank measures | verdict | would fail if | command |",
             "| --- | --- | --- | --- | --- | --- |"]
    for item, st, me, ve, cmd, fails in ctx.rows:
        lines.append(f"| {item} | {st} | {me} | **{ve}** | {fails} | `{cmd}` |")
    counts = {}
    for r in ctx.rows:
        counts[r[3]] = counts.get(r[3], 0) + 1
    lines += ["", "Verdicts: " + ", ".join(f"{v} {k}" for k, v in sorted(counts.items())) + "."]
    text = "\n".join(lines) + "\n"
    with open(ctx.path("results.md"), "w") as fh:
        fh.write(text)
    return text


# The README's two result tables, each between its markers.
MARKERS = {True: ("<!-- results:start -->", "<!-- results:end -->"),
           False: ("<!-- results-full:start -->", "<!-- results-full:end -->")}


def table_verdicts(text):
    """{item: verdict} of a results table."""
    out = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.split("|")]
        if len(cells) > 5 and cells[4].startswith("**"):
            out[cells[1]] = cells[4].strip("*")
    return out


def update_readme(ctx, text):
    """Writes the run's table between its markers in README.md; a full run's table also lists
    the rows whose verdict differs from the quick table's."""
    readme = os.path.join(ROOT, "validation", "paper", "README.md")
    with open(readme) as fh:
        r = fh.read()
    if not ctx.quick:
        qa, qb = MARKERS[True]
        quick = table_verdicts(r[r.index(qa):r.index(qb)])
        full = table_verdicts(text)
        diff = [f"{k} ({quick[k]} -> {v})" for k, v in full.items() if k in quick and quick[k] != v]
        new = [k for k in full if k not in quick]
        text += "\nRows whose verdict differs from the quick table's: " + ("; ".join(diff) or "none") + "." + \
            (f" Rows only here: {', '.join(new)}." if new else "") + "\n"
    a, b = MARKERS[ctx.quick]
    i, j = r.index(a) + len(a), r.index(b)
    with open(readme, "w") as fh:
        fh.write(r[:i] + "\n" + text + r[j:])


def binary_sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        h.update(fh.read())
    return h.hexdigest()


def called_names(code):
    """The global names a function's code (and the lambdas and comprehensions inside it) uses."""
    names = set(code.co_names)
    for c in code.co_consts:
        if inspect.iscode(c):
            names |= called_names(c)
    return names


def item_identity(ctx, item, binary):
    """What a finished item's rows depend on: the milank binary, the mode, and the source of
    the item's function and of every function and class of this script it uses, transitively
    (an edit to one item, or to a helper it uses, re-runs that item only; the 'would fail
    if' texts are looked up again when rows are resumed)."""
    h = hashlib.sha256(f"{binary} quick={ctx.quick}".encode())
    seen, todo = set(), [item]
    while todo:
        f = todo.pop()
        if f.__name__ in seen:
            continue
        seen.add(f.__name__)
        h.update(inspect.getsource(f).encode())
        for name in sorted(called_names(f.__code__)):
            g = globals().get(name)
            if inspect.isfunction(g):
                todo.append(g)
            elif inspect.isclass(g) and g.__module__ == __name__ and name not in seen:
                seen.add(name)
                h.update(inspect.getsource(g).encode())
    return {"sha256": h.hexdigest(), "quick": ctx.quick}


def item_file(ctx, name):
    return ctx.path("rows", name + ".json")


def save_item(ctx, name, ident, rows, seconds):
    """Records a finished item's rows, its wall time and the commit it ran at (written to a
    temporary name, then renamed: a killed run never leaves half a record)."""
    os.makedirs(ctx.path("rows"), exist_ok=True)
    tmp = item_file(ctx, name) + ".tmp"
    with open(tmp, "w") as fh:
        json.dump(dict(ident, rows=rows, seconds=seconds, commit=git_commit()), fh)
    os.replace(tmp, item_file(ctx, name))


def resume_item(ctx, name, ident):
    """With --resume: the rows of an item finished earlier under the same identity, if any."""
    try:
        with open(item_file(ctx, name)) as fh:
            rec = json.load(fh)
    except (OSError, ValueError):
        return False
    if rec.get("sha256") != ident["sha256"] or rec.get("quick") != ident["quick"]:
        return False
    ctx.item_seconds += rec.get("seconds", 0.0)
    ctx.commits.add(rec.get("commit", "unknown"))
    for r in rec["rows"]:
        item = r[0]
        fails = FAILS.get(item, FAILS.get(item.split(" (")[0], r[5]))
        ctx.rows.append(tuple(r[:5]) + (fails,))
    ctx.resumed = True
    print(f"[     resumed] {name}: {len(rec['rows'])} row(s) from {item_file(ctx, name)}", flush=True)
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="coarse grids and short spans (minutes)")
    ap.add_argument("--out", default=os.path.join(ROOT, "target", "paper"))
    ap.add_argument("--milank", default=os.path.join(ROOT, "target", "release", "milank"))
    ap.add_argument("--update-readme", action="store_true", help="write the table into validation/paper/README.md")
    ap.add_argument("--only", help="comma-separated item function names (for debugging)")
    ap.add_argument("--resume", action="store_true",
                    help="reuse the rows of items an earlier run into the same --out finished with the same milank "
                         "binary, mode and item code (an interrupted full run continues where it stopped)")
    args = ap.parse_args()
    ctx = Ctx(args)
    t0 = time.time()
    failed = []
    binary = binary_sha256(ctx.milank)
    for item in ITEMS:
        if args.only and item.__name__ not in args.only.split(","):
            continue
        ident = item_identity(ctx, item, binary)
        if args.resume and resume_item(ctx, item.__name__, ident):
            continue
        try:
            n, t_item = len(ctx.rows), time.time()
            item(ctx)
            ctx.item_seconds += time.time() - t_item
            ctx.commits.add(git_commit())
            save_item(ctx, item.__name__, ident, ctx.rows[n:], time.time() - t_item)
        except Exception as e:  # a failed command is reported, never a pass
            failed.append(item.__name__)
            ctx.rows.append((item.__name__, "(see FIGURES.md)", f"could not be computed: {e}"[:300], "not measured", "-",
                             "(the item's commands did not run)"))
    total = time.time() - t0
    text = write_results(ctx, total)
    if args.update_readme:
        update_readme(ctx, text)
    print(f"\nreproduce: {len(ctx.rows)} statements in {total:.0f} s; results in {ctx.path('results.md')}; "
          f"figures in {ctx.path('figures')}")
    slow = sorted(ctx.cost, key=lambda c: -c[1])[:5]
    print("slowest commands: " + "; ".join(f"{c} {t:.0f} s" for c, t in slow))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
