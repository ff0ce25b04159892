#!/usr/bin/env python3
"""Time milank against VPLanet (DistOrb RD4, and DistRot) on one case, side by side.

    python3 validation/peers/bench_vplanet.py [--case validation/cases/kepler62_A.toml]
        [--milank target/release/milank] [--years 1e6] [--vplanet-years 1e5]
        [--out data/peers/bench_vplanet_kepler62_A.json] [--workdir DIR] [--no-spin]

Runs, one after the other in this invocation:
  (a) milank RD4, orbits only (a temporary copy of the case without any [body.spin] table),
      for --years (default 1 Myr, the issue's benchmark);
  (b) VPLanet DistOrb RD4 on the same orbits-only case for --vplanet-years (default 0.1 Myr:
      the paper's reference code needs ~640 CPU-s per simulated Myr, so VPLanet's 1 Myr is
      EXTRAPOLATED linearly from this span unless --vplanet-years equals --years; the JSON
      and the table say which);
  (c) the same with the case's spins: VPLanet DistOrb RD4 + DistRot always, and milank with
      the spin only if milank supports it (detected by a short milank run: does the spin
      body's CSV have an `obliquity_deg` column?).
  (d) accuracy of milank at that speed (with spins, unless --no-spin / --no-tolerance-check):
      milank RD4 + spin for --years with `tolerance` = 1e-9, 1e-10 (the default, the one
      timed in (c)), 1e-11 in the [run] table of temp copies; the max |obliquity difference|
      of the spin body between successive tolerances (same output grid), and the CPU time of
      each; and, for scale, the max |obliquity difference| between milank (tolerance 1e-11)
      and VPLanet DistOrb+DistRot (dEta --eta) over VPLanet's span, milank interpolated
      linearly to VPLanet's output times (includes the codes' small model differences, e.g.
      VPLanet's variable-step output times, so it bounds VPLanet's error only loosely);
      and VPLanet's own accuracy at lower cost: DistOrb+DistRot with each dEta of --eta-scan
      (default 1 (VPLanet's default), 0.1) over --vplanet-years, CPU-s per Myr and the max
      |obliquity difference| to the dEta --eta run of (c); milank's successive-tolerance
      differences are also given over that span, for an equal-accuracy comparison.
Each run of (a)-(c), milank's and VPLanet's alike, is repeated --repeats times (default 3) and
its least CPU time kept (every repeat's is in the JSON): single runs on a shared 2-core machine
vary by up to ~1.5x with the other core's load. Each milank run is timed twice: as `milank run`
writes it (with its figures, ~0.2 CPU-s for Kepler-62's five bodies) and with --no-plots (code
"milank --no-plots"; VPLanet draws no figures), and the ratio is given for both ("<pair>" and "<pair>, no figures").
Wall time (time.perf_counter) and CPU time (user+sys of the child, from
resource.getrusage(RUSAGE_CHILDREN) deltas) of each run; CPU-s per simulated Myr; the ratio
VPLanet/milank of CPU-s per Myr. Prints a markdown table and writes the JSON with the command
line, date, machine (nproc, CPU model from /proc/cpuinfo, load averages before and after:
other jobs on a shared machine inflate wall time, much less CPU time).

The VPLanet input mapping is vplanet_case.py's (output cadence: the case's output_years; dEta
0.01, --eta to change). Standard library only. Not used by cargo test.
"""

import argparse
import csv
import datetime
import json
import os
import platform
import resource
import shlex
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vplanet_case as vc  # noqa: E402

# The code label of milank timed with --no-plots.
NO_FIGURES = "milank --no-plots"
REPO = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))


def timed(cmd, cwd=None):
    """Run cmd; return (wall_s, cpu_s, CompletedProcess). Raises on failure."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    if p.returncode != 0:
        raise RuntimeError(f"{shlex.join(cmd)} failed ({p.returncode}):\n{p.stderr[-3000:]}")
    return wall, cpu, p


def timed_best(cmd, cwd=None, repeats=1):
    """timed() `repeats` times: (min wall_s, min cpu_s, every cpu_s). The same for both codes:
    on a shared machine the load of the other core inflates single runs by up to ~1.5x."""
    walls, cpus = [], []
    for _ in range(max(1, repeats)):
        wall, cpu, _ = timed(cmd, cwd=cwd)
        walls.append(wall)
        cpus.append(cpu)
    return min(walls), min(cpus), cpus


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def nproc():
    try:
        return int(subprocess.run(["nproc"], capture_output=True, text=True).stdout.strip())
    except Exception:
        return os.cpu_count()


def git_commit():
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], cwd=REPO, capture_output=True,
                              text=True).stdout.strip()
    except Exception:
        return None


def milank_has_spin(milank, case_path, workdir):
    """Short milank run with the spins: True if the spin body's CSV has obliquity_deg."""
    case = vc.load_case(case_path)
    spin_bodies = [b["name"] for b in case["body"] if "spin" in b]
    if not spin_bodies:
        return False, []
    short = vc.modified_case_copy(case_path, os.path.join(workdir, "spin_probe.toml"),
                                  years=1000.0, output_years=100.0)
    out = os.path.join(workdir, "spin_probe_out")
    subprocess.run([milank, "run", short, "--out", out, "--quiet"], capture_output=True,
                   check=True)
    with open(os.path.join(out, f"{spin_bodies[0]}.csv")) as f:
        header = f.readline().strip().split(",")
    return "obliquity_deg" in header, spin_bodies


def with_tolerance(case_copy, tol, out_path):
    """Copy of a case written by vc.modified_case_copy ([run] last) with run.tolerance = tol."""
    with open(case_copy) as f:
        lines = [ln for ln in f.read().splitlines() if not ln.strip().startswith("tolerance")]
    with open(out_path, "w") as f:
        f.write("\n".join(lines + [f"tolerance = {tol!r}"]) + "\n")
    return out_path


def read_column(outdir, body, col):
    with open(os.path.join(outdir, f"{body}.csv")) as f:
        r = csv.DictReader(f)
        rows = [(float(x["time_yr"]), float(x[col])) for x in r]
    return [t for t, _ in rows], [v for _, v in rows]


def interp(x, xs, ys):
    """Linear interpolation of (xs, ys) (xs increasing) at x, clamped."""
    import bisect
    if x <= xs[0]:
        return ys[0]
    if x >= xs[-1]:
        return ys[-1]
    i = bisect.bisect_right(xs, x)
    w = (x - xs[i - 1]) / (xs[i] - xs[i - 1])
    return ys[i - 1] * (1 - w) + ys[i] * w


def tolerance_check(a, work, stem, body, vpl_dir):
    """(d): milank with tolerance 1e-9, 1e-10, 1e-11; successive max |d obliquity|; milank
    1e-11 vs VPLanet over VPLanet's span."""
    base = vc.modified_case_copy(a.case, os.path.join(work, f"{stem}_spin_tolbase.toml"),
                                 model="rd4", years=a.years)
    runs = []
    series = {}
    for tol in (1e-9, 1e-10, 1e-11):
        c = with_tolerance(base, tol, os.path.join(work, f"{stem}_spin_tol{tol:g}.toml"))
        out = os.path.join(work, f"milank_rd4_spin_tol{tol:g}")
        wall, cpu, _ = timed([a.milank, "run", c, "--out", out, "--model", "rd4", "--years",
                              repr(a.years), "--quiet"])
        series[tol] = read_column(out, body, "obliquity_deg")
        runs.append({"tolerance": tol, "wall_s": round(wall, 3), "cpu_s": round(cpu, 3),
                     "cpu_s_per_myr": round(cpu / (abs(a.years) / 1e6), 3)})
    diffs = []
    tols = sorted(series, reverse=True)
    span = abs(a.vplanet_years)
    for t1, t2 in zip(tols, tols[1:]):
        (x1, y1), (x2, y2) = series[t1], series[t2]
        if x1 != x2:
            raise RuntimeError("milank output grids differ between tolerances")
        dd = [abs(p - q) for p, q in zip(y1, y2)]
        ds = [d for x, d in zip(x1, dd) if abs(x) <= span]
        diffs.append({"tolerances": [t1, t2],
                      "max_abs_obliquity_diff_deg": float(f"{max(dd):.3e}"),
                      "max_abs_obliquity_diff_deg_vplanet_span": float(f"{max(ds):.3e}")})
    res = {"body": body, "years": a.years, "runs": runs, "successive": diffs}
    if vpl_dir is not None:
        v = vc.read_forward(vpl_dir, body, spin=True)
        xs, ys = series[1e-11]
        d = [abs(o - interp(t, xs, ys)) for t, o in zip(v["Time"], v["Obliquity"]) if t <= xs[-1]]
        res["milank_1e-11_vs_vplanet"] = {
            "span_yr": max(v["Time"]), "vplanet_eta": a.eta, "points": len(d),
            "max_abs_obliquity_diff_deg": float(f"{max(d):.3e}"),
            "final_abs_obliquity_diff_deg": float(f"{d[-1]:.3e}")}
        scan = []
        for eta in a.eta_scan:
            d2 = os.path.join(work, f"vplanet_rd4_spin_eta{eta:g}")
            vc.write_case(a.case, d2, model="rd4", years=a.vplanet_years,
                          output_years=vc.load_case(a.case)["run"]["output_years"], spin=True,
                          eta=eta)
            wall, cpu, _ = timed([vc.need_vplanet(), "vpl.in"], cwd=d2)
            w = vc.read_forward(d2, body, spin=True)
            dd = [abs(o - interp(t, v["Time"], v["Obliquity"])) for t, o in zip(w["Time"], w["Obliquity"])]
            scan.append({"eta": eta, "years": a.vplanet_years, "cpu_s": round(cpu, 3),
                         "cpu_s_per_myr": round(cpu / (abs(a.vplanet_years) / 1e6), 3),
                         "max_abs_obliquity_diff_deg_vs_eta_ref": float(f"{max(dd):.3e}"),
                         "eta_ref": a.eta})
        res["vplanet_eta_scan"] = scan
    return res


def row(label, code, years, wall, cpu, extrapolated, cpus=None):
    """One timed run; `cpus`: the CPU-s of each repeat when it was repeated (cpu is their min)."""
    per_myr = cpu / (abs(years) / 1e6)
    r = {
        "run": label,
        "pair": label.split(") ", 1)[-1],
        "code": code,
        "simulated_years": years,
        "wall_s": round(wall, 3),
        "cpu_s": round(cpu, 3),
        "cpu_s_per_myr": round(per_myr, 3),
        "wall_s_per_myr": round(wall / (abs(years) / 1e6), 3),
        "per_myr_extrapolated": extrapolated,
    }
    if cpus:
        r["cpu_s_each_run"] = [round(c, 3) for c in cpus]
    return r


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--case", default=os.path.join(REPO, "validation/cases/kepler62_A.toml"))
    ap.add_argument("--milank", default=os.path.join(REPO, "target/release/milank"))
    ap.add_argument("--years", type=float, default=1e6, help="milank span (default 1 Myr)")
    ap.add_argument("--vplanet-years", type=float, default=1e5,
                    help="VPLanet span (default 0.1 Myr, scaled linearly to 1 Myr)")
    ap.add_argument("--eta", type=float, default=0.01, help="VPLanet dEta")
    ap.add_argument("--out", default=None, help="JSON path (default data/peers/bench_vplanet_<case>.json)")
    ap.add_argument("--workdir", default=None, help="keep run directories here (default: temp)")
    ap.add_argument("--repeats", type=int, default=3,
                    help="(a)-(c): run each code this many times and keep its least CPU time")
    ap.add_argument("--no-spin", action="store_true", help="skip (c) and (d)")
    ap.add_argument("--no-tolerance-check", action="store_true", help="skip (d)")
    ap.add_argument("--eta-scan", type=lambda x: [float(v) for v in x.split(",") if v],
                    default=[1.0, 0.1], help="(d): VPLanet dEta values checked against --eta")
    a = ap.parse_args()

    vc.need_vplanet()
    if not os.path.exists(a.milank):
        sys.exit(f"{a.milank} not found: build milank first (cargo build --release)")
    stem = os.path.splitext(os.path.basename(a.case))[0]
    out_json = a.out or os.path.join(REPO, "data", "peers", f"bench_vplanet_{stem}.json")
    work = a.workdir or tempfile.mkdtemp(prefix="milank_bench_")
    os.makedirs(work, exist_ok=True)
    case = vc.load_case(a.case)
    out_years = case["run"]["output_years"]
    load_before = os.getloadavg()
    rows = []
    notes = []
    vpl_extrap = a.vplanet_years != a.years

    # (a) milank RD4 orbits only
    orbit_case = vc.modified_case_copy(a.case, os.path.join(work, f"{stem}_orbits.toml"),
                                       drop_spin=True, model="rd4", years=a.years)
    wall, cpu, cpus = timed_best([a.milank, "run", orbit_case, "--out",
                                  os.path.join(work, "milank_rd4"), "--model", "rd4", "--years",
                                  repr(a.years), "--quiet"], repeats=a.repeats)
    rows.append(row("(a) orbits RD4", "milank", a.years, wall, cpu, False, cpus))
    # The same without the figures (VPLanet draws none): the integration's own cost.
    wall, cpu, cpus = timed_best([a.milank, "run", orbit_case, "--out",
                                  os.path.join(work, "milank_rd4_np"), "--model", "rd4", "--years",
                                  repr(a.years), "--quiet", "--no-plots"], repeats=a.repeats)
    rows.append(row("(a) orbits RD4", NO_FIGURES, a.years, wall, cpu, False, cpus))

    # (b) VPLanet RD4 orbits only
    d = os.path.join(work, "vplanet_rd4")
    info = vc.write_case(orbit_case, d, model="rd4", years=a.vplanet_years,
                         output_years=out_years, spin=False, eta=a.eta)
    wall, cpu, cpus = timed_best([vc.need_vplanet(), "vpl.in"], cwd=d, repeats=a.repeats)
    rows.append(row("(b) orbits RD4", "VPLanet DistOrb", a.vplanet_years, wall, cpu, vpl_extrap, cpus))
    notes += info["notes"]

    # (c) with spins
    spin_supported, spin_bodies = (False, [])
    tol_check = None
    vpl_spin_dir = None
    if not a.no_spin:
        spin_supported, spin_bodies = milank_has_spin(a.milank, a.case, work)
        if spin_bodies:
            if spin_supported:
                full = vc.modified_case_copy(a.case, os.path.join(work, f"{stem}_spin.toml"),
                                             model="rd4", years=a.years)
                wall, cpu, cpus = timed_best([a.milank, "run", full, "--out",
                                              os.path.join(work, "milank_rd4_spin"), "--model",
                                              "rd4", "--years", repr(a.years), "--quiet"],
                                             repeats=a.repeats)
                rows.append(row("(c) orbits RD4 + spin", "milank", a.years, wall, cpu, False, cpus))
                wall, cpu, cpus = timed_best([a.milank, "run", full, "--out",
                                              os.path.join(work, "milank_rd4_spin_np"), "--model",
                                              "rd4", "--years", repr(a.years), "--quiet",
                                              "--no-plots"], repeats=a.repeats)
                rows.append(row("(c) orbits RD4 + spin", NO_FIGURES, a.years, wall, cpu, False, cpus))
            else:
                notes.append("milank does not write obliquity_deg yet: (c) has VPLanet only")
            d = os.path.join(work, "vplanet_rd4_spin")
            info = vc.write_case(a.case, d, model="rd4", years=a.vplanet_years,
                                 output_years=out_years, spin=True, eta=a.eta)
            wall, cpu, cpus = timed_best([vc.need_vplanet(), "vpl.in"], cwd=d, repeats=a.repeats)
            rows.append(row("(c) orbits RD4 + spin", "VPLanet DistOrb+DistRot", a.vplanet_years,
                            wall, cpu, vpl_extrap, cpus))
            notes += info["notes"]
            vpl_spin_dir = d
        if spin_supported and not a.no_tolerance_check:
            tol_check = tolerance_check(a, work, stem, spin_bodies[0], vpl_spin_dir)

    # ratios (VPLanet CPU-s per Myr over milank CPU-s per Myr, same run label)
    # (milank with its figures, and milank --no-plots as "<pair>, no figures").
    by = {}
    for r in rows:
        kind = {"milank": "milank", NO_FIGURES: "milank_np"}.get(r["code"], "vplanet")
        by.setdefault(r["pair"], {})[kind] = r
    ratios = {}
    for label, pair in by.items():
        for kind, suffix in (("milank", ""), ("milank_np", ", no figures")):
            if kind in pair and "vplanet" in pair and pair[kind]["cpu_s_per_myr"] > 0:
                ratios[label + suffix] = round(pair["vplanet"]["cpu_s_per_myr"] / pair[kind]["cpu_s_per_myr"], 1)

    result = {
        "command": shlex.join([sys.executable] + sys.argv),
        "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "machine": {
            "nproc": nproc(),
            "cpu_model": cpu_model(),
            "platform": platform.platform(),
            "loadavg_before": [round(x, 2) for x in load_before],
            "loadavg_after": [round(x, 2) for x in os.getloadavg()],
        },
        "case": os.path.relpath(a.case, REPO),
        "milank_commit": git_commit(),
        "vplanet_version": vc.vplanet_version(),
        "vplanet_eta": a.eta,
        "repeats": a.repeats,
        "output_years": out_years,
        "milank_spin_supported": spin_supported,
        "spin_bodies": spin_bodies,
        "runs": rows,
        "ratio_vplanet_over_milank_cpu_per_myr": ratios,
        "milank_tolerance_check": tol_check,
        "notes": notes + ([
            f"VPLanet ran {a.vplanet_years:g} yr; its per-Myr figures are extrapolated linearly "
            f"to 1 Myr (cpu_s * 1e6 / {a.vplanet_years:g})"] if vpl_extrap else []),
        "workdir": work,
    }
    os.makedirs(os.path.dirname(out_json), exist_ok=True)
    with open(out_json, "w") as f:
        json.dump(result, f, indent=2)
        f.write("\n")

    print(f"# milank vs VPLanet, {result['case']} ({result['date_utc']}, {result['machine']['nproc']} "
          f"cpu, {result['machine']['cpu_model']}, load {load_before[0]:.1f})\n")
    print("| run | code | simulated yr | wall s | CPU s | CPU s / Myr | VPLanet/milank (CPU/Myr; with / without milank's figures) |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for r in rows:
        per = f"{r['cpu_s_per_myr']:.1f}" + (" (extrapolated)" if r["per_myr_extrapolated"] else "")
        ratio = "" if r["code"] in ("milank", NO_FIGURES) else " / ".join(
            str(ratios[k]) for k in (r["pair"], r["pair"] + ", no figures") if k in ratios)
        print(f"| {r['run']} | {r['code']} | {r['simulated_years']:g} | {r['wall_s']:.2f} | "
              f"{r['cpu_s']:.2f} | {per} | {ratio} |")
    if tol_check:
        print(f"\n(d) milank tolerance convergence, {tol_check['body']} obliquity, "
              f"{tol_check['years']:g} yr\n")
        print("| tolerance | CPU s | CPU s / Myr |")
        print("|---:|---:|---:|")
        for r in tol_check["runs"]:
            print(f"| {r['tolerance']:g} | {r['cpu_s']:.2f} | {r['cpu_s_per_myr']:.2f} |")
        print("\n| tolerances | max abs obliquity difference (deg), whole run | over VPLanet's span |")
        print("|---|---:|---:|")
        for d in tol_check["successive"]:
            print(f"| {d['tolerances'][0]:g} vs {d['tolerances'][1]:g} | "
                  f"{d['max_abs_obliquity_diff_deg']:.3e} | "
                  f"{d['max_abs_obliquity_diff_deg_vplanet_span']:.3e} |")
        mv = tol_check.get("milank_1e-11_vs_vplanet")
        if mv:
            print(f"| milank 1e-11 vs VPLanet (dEta {mv['vplanet_eta']:g}) | | "
                  f"{mv['max_abs_obliquity_diff_deg']:.3e} |")
        if tol_check.get("vplanet_eta_scan"):
            print("\n| VPLanet dEta | CPU s / Myr (extrapolated) | max abs obliquity difference to dEta "
                  f"{a.eta:g} (deg) |")
            print("|---:|---:|---:|")
            for r in tol_check["vplanet_eta_scan"]:
                print(f"| {r['eta']:g} | {r['cpu_s_per_myr']:.1f} | "
                      f"{r['max_abs_obliquity_diff_deg_vs_eta_ref']:.3e} |")
    for n in result["notes"]:
        print(f"\n- {n}", end="")
    print(f"\n\nwrote {out_json}")


if __name__ == "__main__":
    main()
