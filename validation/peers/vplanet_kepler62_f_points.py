#!/usr/bin/env python3
"""Regenerates data/peers/vplanet_kepler62_f_points.json: VPLanet's runs of the seed paper's
Kepler-62 f points b (eps0 7.5 deg) and c (eps0 15 deg) at P_rot = 1.091 d, set up as the
paper's figures were made.

    python3 validation/peers/vplanet_kepler62_f_points.py [--workdir DIR] [--out FILE]

Needs `vplanet` on PATH (`pip install vplanet`). Each point: validation/cases/kepler62_A.toml
copied with GR on every planet (bGRCorr 1), the input frame (bInvPlane 0), RD4, 1 Myr every
500 yr, f's obliquity set to the point's, and f's J2 from VPLanet's own hydrostatic dynamical
ellipticity (bCalcDynEllip 1), written by vplanet_case.py; VPLanet then runs with dEta 0.01.
The JSON holds f's obliquity extremes of <system>.f.forward (rounded to 1e-4 deg, the
precision tests/peers_vplanet.rs uses) and f's dynamical ellipticity from VPLanet's log.
VPLanet 2.5.36 takes ~400 CPU-s per point (data/peers/bench_vplanet_kepler62_A.json).
"""

import argparse
import datetime
import json
import os
import re
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import vplanet_case as vc  # noqa: E402

REPO = os.path.dirname(os.path.dirname(HERE))
POINTS = {"b": 7.5, "c": 15.0}
ROT_PERIOD_DAYS = 1.091


def run_point(work, name, obliquity_deg):
    case = os.path.join(REPO, "validation", "cases", "kepler62_A.toml")
    copy = os.path.join(work, f"k62_{name}.toml")
    vc.modified_case_copy(case, copy, gr_override="all", plane="input", years=1e6,
                          output_years=500.0, model="rd4")
    with open(copy) as fh:
        text = fh.read()
    text, n = re.subn(r"obliquity_deg = [0-9.]+", f"obliquity_deg = {obliquity_deg!r}", text)
    if n != 1 or f"rot_period_days = {ROT_PERIOD_DAYS}" not in text:
        sys.exit(f"{copy}: expected one obliquity_deg and rot_period_days = {ROT_PERIOD_DAYS}")
    with open(copy, "w") as fh:
        fh.write(text)
    out = os.path.join(work, f"k62_rd4_obl{obliquity_deg:g}_prot{ROT_PERIOD_DAYS}")
    vc.write_case(copy, out, model="rd4", eta=0.01, dynellip="calc")
    vc.run_vplanet(out)
    obl = vc.read_forward(out, "f", spin=True)["Obliquity"]
    with open(os.path.join(out, f"{vc.SYSTEM_NAME}.log")) as fh:
        log = fh.read()
    # The log's final body block for f: "----- BODY: f ----" ... "(DynEllip) ...: value".
    block = log[log.rindex("BODY: f"):]
    m = re.search(r"\(DynEllip\)[^:]*:\s*([-+0-9.eE]+)", block)
    dyn = float(m.group(1)) if m else None
    return {"obliquity0_deg": obliquity_deg, "rot_period_days": ROT_PERIOD_DAYS,
            "obliquity_min_deg": round(min(obl), 4), "obliquity_max_deg": round(max(obl), 4),
            "obliquity_amplitude_deg": round(max(obl) - min(obl), 4), "rows": len(obl)}, dyn


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workdir", help="where VPLanet runs (default: a temporary directory)")
    ap.add_argument("--out", default=os.path.join(REPO, "data", "peers", "vplanet_kepler62_f_points.json"))
    args = ap.parse_args()
    vc.need_vplanet()
    work = args.workdir or tempfile.mkdtemp(prefix="vpl_k62_points_")
    os.makedirs(work, exist_ok=True)
    points, dyn = {}, None
    for name, eps in POINTS.items():
        points[name], d = run_point(work, name, eps)
        dyn = dyn or d
        print(f"point {name}: {points[name]}", flush=True)
    doc = {
        "source": "VPLanet (DistOrb RD4 + DistRot, dEta 0.01, bVarDt 1), runs of the seed paper's "
                  "Kepler-62 A points b and c as its figures were made: bInvPlane 0 (input frame), "
                  "bGRCorr 1 on every planet, bCalcDynEllip 1 (VPLanet's hydrostatic dynamical "
                  "ellipticity for f), dRotPeriod -1.091, psi + Omega = 0, dStopTime 1e6, dOutputTime "
                  "500. Numbers are the obliquity extremes of the f.forward file.",
        "command": "python3 validation/peers/vplanet_kepler62_f_points.py",
        "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "vplanet_version": vc.vplanet_version(),
        "f_dyn_ellip": dyn,
        "points": points,
    }
    with open(args.out, "w") as fh:
        json.dump(doc, fh, indent=2)
        fh.write("\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
