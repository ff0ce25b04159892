#!/usr/bin/env python3
"""VPLanet's CassiniMulti/RD4 example (TGb and TGc: EqTide CPL + DistOrb RD4 + DistRot on both,
around a 0.08 Msun star with stellar and eqtide) over its first 1e3 yr, as peer data for
milank's two tidal spins on the tidal RD4 orbit.

    python3 validation/peers/vplanet_cassini_multi.py [--vplanet vplanet]
        [--out data/peers/vplanet_cassini_multi_rd4.csv]

The example's inputs (`data/vplanet/examples/CassiniMulti/RD4`) are copied into a temporary
directory and run there with `vplanet vpl.in`, with three edits to the copies: `iDigits`
6 -> 15 (output only), `dStopTime` 1e4 -> 1e3 yr and `dOutputTime` 100 -> 10 yr (a shorter
run, sampled more often; the integration to 1e3 yr is the example's).

Writes the CSV: header lines starting with `#` (VPLanet's version, the command, the date, the
edits, the run time), then `time_yr` and, for TGb then TGc, `rot_period_days, longp_deg, a_au,
e, obliquity_deg, prec_a_deg` from the `.forward` files (saOutputOrder Time -RotPer LongP
SemimajorAxis Eccentricity -SurfEnFluxTot Obli PrecA CassiniOne CassiniTwo PrecFNat DynEllip
DeltaT), every row.
"""

import argparse
import datetime
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
EXAMPLE = os.path.join(HERE, "..", "..", "data", "vplanet", "examples", "CassiniMulti", "RD4")
COLS = {"rot_period_days": 1, "longp_deg": 2, "a_au": 3, "e": 4, "obliquity_deg": 6,
        "prec_a_deg": 7}
EDITS = [(r"(?m)^iDigits\s+\S+.*$", "iDigits\t\t15"),
         (r"(?m)^dStopTime\s+\S+.*$", "dStopTime\t1.0e3"),
         (r"(?m)^dOutputTime\s+\S+.*$", "dOutputTime\t10.0")]


def run(vplanet):
    with tempfile.TemporaryDirectory(prefix="vpl_cassini_multi_") as d:
        for name in ("vpl.in", "TGstar.in", "TGb.in", "TGc.in"):
            shutil.copy(os.path.join(EXAMPLE, name), d)
        path = os.path.join(d, "vpl.in")
        with open(path) as f:
            text = f.read()
        for pat, rep in EDITS:
            text, n = re.subn(pat, rep, text)
            assert n == 1, f"vpl.in: {pat} not found"
        with open(path, "w") as f:
            f.write(text)
        t0 = time.time()
        subprocess.run([vplanet, "vpl.in"], cwd=d, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        secs = time.time() - t0
        rows = {}
        for body in ("TGb", "TGc"):
            with open(os.path.join(d, f"TGard.{body}.forward")) as f:
                rows[body] = [[float(x) for x in line.split()] for line in f if line.strip()]
    assert len(rows["TGb"]) == len(rows["TGc"])
    return rows, secs


def version(vplanet):
    try:
        import importlib.metadata as md
        return md.version("vplanet")
    except Exception:  # noqa: BLE001 - the version line only
        out = subprocess.run([vplanet, "-v"], capture_output=True, text=True)
        return (out.stdout + out.stderr).strip().splitlines()[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vplanet", default=shutil.which("vplanet") or "vplanet")
    ap.add_argument("--out", default="data/peers/vplanet_cassini_multi_rd4.csv")
    args = ap.parse_args()
    cmd = "python3 " + " ".join([os.path.relpath(sys.argv[0])] + sys.argv[1:])
    rows, secs = run(args.vplanet)
    with open(args.out, "w") as f:
        f.write(f"# VPLanet {version(args.vplanet)}, examples/CassiniMulti/RD4 (TGb, TGc: EqTide "
                f"CPL + DistOrb RD4 + DistRot), run by: {cmd}\n")
        f.write(f"# date: {datetime.datetime.now(datetime.timezone.utc).isoformat()}\n")
        f.write("# edits to the copied inputs: iDigits 6 -> 15, dStopTime 1e4 -> 1e3, "
                "dOutputTime 100 -> 10\n")
        f.write(f"# run time {secs:.1f} s, {len(rows['TGb'])} forward rows (all)\n")
        f.write(",".join(["time_yr"] + [f"{b}_{c}" for b in ("TGb", "TGc") for c in COLS]) + "\n")
        for rb, rc in zip(rows["TGb"], rows["TGc"]):
            assert rb[0] == rc[0]
            vals = [rb[0]] + [rb[i] for i in COLS.values()] + [rc[i] for i in COLS.values()]
            f.write(",".join(repr(x) for x in vals) + "\n")
    print(f"wrote {args.out}: {len(rows['TGb'])} rows, VPLanet ran {secs:.1f} s")


if __name__ == "__main__":
    main()
