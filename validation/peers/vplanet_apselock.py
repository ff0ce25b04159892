#!/usr/bin/env python3
"""VPLanet's ApseLock example (CoRoT-7 b and c: EqTide CPL on both planets and on the star,
DistOrb RD4) as peer data for milank's tidal RD4 orbit.

    python3 validation/peers/vplanet_apselock.py [--vplanet vplanet] [--out-dir data/peers]

Two runs, each from the inputs copied into a temporary directory and run there with
`vplanet vpl.in` (10 Myr, dEta 0.001, output every 1e4 yr), with one edit to the copies that
does not change the integration: `iDigits` (digits printed after the point) 6 -> 15.

- `data/vplanet/runs/apselock_fixed_star/` (the like-for-like run): the example with the
  star's `stellar` module removed and its radius fixed at the Baraffe radius of the example's
  start (milank has no stellar evolution); writes `vplanet_apselock.csv`.
- `data/vplanet/examples/ApseLock/` (the example as shipped, the star's radius and spin
  evolving under stellar's Baraffe model and magnetic braking); writes
  `vplanet_apselock_stellar.csv`, for reference (milank cannot model it).

Each CSV: header lines starting with `#` (VPLanet's version, the command, the date, the edit,
the run time, VPLanet's lock times from its log), then
`time_yr,b_rot_period_days,b_longp_deg,b_a_au,b_e,c_rot_period_days,c_longp_deg,c_a_au,c_e,star_radius_rearth,star_rot_period_days`
from the three `.forward` files (b.in: Time -TotEn -TotAngMom -RotPer LongP SemimajorAxis
Eccentricity -SurfEnFluxTot; c.in: Time -RotPer LongP SemimajorAxis Eccentricity
-SurfEnFluxTot; star.in: Time -Radius -RotPer [-Luminosity]), every row.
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
REPO = os.path.join(HERE, "..", "..")
RUNS = {
    "vplanet_apselock.csv": ("data/vplanet/runs/apselock_fixed_star",
                             "ApseLock with the star's radius fixed (stellar removed)"),
    "vplanet_apselock_stellar.csv": ("data/vplanet/examples/ApseLock",
                                     "ApseLock as shipped (star: stellar Baraffe + eqtide)"),
}
COLUMNS = ["time_yr", "b_rot_period_days", "b_longp_deg", "b_a_au", "b_e",
           "c_rot_period_days", "c_longp_deg", "c_a_au", "c_e",
           "star_radius_rearth", "star_rot_period_days"]


def read_forward(path):
    with open(path) as f:
        return [[float(x) for x in line.split()] for line in f if line.strip()]


def run(example, vplanet):
    """Runs one example; returns (rows, seconds, lock lines of VPLanet's output)."""
    with tempfile.TemporaryDirectory(prefix="vpl_apselock_") as d:
        for name in ("vpl.in", "star.in", "b.in", "c.in"):
            shutil.copy(os.path.join(example, name), d)
        path = os.path.join(d, "vpl.in")
        with open(path) as f:
            text = f.read()
        text, n = re.subn(r"(?m)^iDigits\s+\S+.*$", "iDigits\t\t15", text)
        assert n == 1, "vpl.in: iDigits not found"
        with open(path, "w") as f:
            f.write(text)
        t0 = time.time()
        out = subprocess.run([vplanet, "vpl.in"], cwd=d, check=True,
                             capture_output=True, text=True)
        secs = time.time() - t0
        locks = [line.strip() for line in (out.stdout + out.stderr).splitlines()
                 if "locked" in line]
        b = read_forward(os.path.join(d, "corot7.b.forward"))
        c = read_forward(os.path.join(d, "corot7.c.forward"))
        s = read_forward(os.path.join(d, "corot7.star.forward"))
    assert len(b) == len(c) == len(s), "forward files of different lengths"
    rows = []
    for rb, rc, rs in zip(b, c, s):
        assert rb[0] == rc[0] == rs[0], "forward rows at different times"
        rows.append([rb[0], rb[3], rb[4], rb[5], rb[6], rc[1], rc[2], rc[3], rc[4], rs[1], rs[2]])
    return rows, secs, locks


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
    ap.add_argument("--out-dir", default=os.path.join(REPO, "data", "peers"))
    args = ap.parse_args()
    cmd = "python3 " + " ".join([os.path.relpath(sys.argv[0])] + sys.argv[1:])
    for out_name, (rel, what) in RUNS.items():
        rows, secs, locks = run(os.path.join(REPO, rel), args.vplanet)
        out = os.path.join(args.out_dir, out_name)
        with open(out, "w") as f:
            f.write(f"# VPLanet {version(args.vplanet)}, {what}: inputs {rel}, run by: {cmd}\n")
            f.write(f"# date: {datetime.datetime.now(datetime.timezone.utc).isoformat()}\n")
            f.write("# edit to the copied inputs (output only): iDigits 6 -> 15\n")
            f.write(f"# run time {secs:.1f} s, {len(rows)} forward rows (all)\n")
            for line in locks:
                f.write(f"# VPLanet: {line}\n")
            f.write(",".join(COLUMNS) + "\n")
            for r in rows:
                f.write(",".join(repr(x) for x in r) + "\n")
        print(f"wrote {out}: {len(rows)} rows, VPLanet ran {secs:.1f} s")


if __name__ == "__main__":
    main()
