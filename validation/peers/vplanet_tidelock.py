#!/usr/bin/env python3
"""VPLanet's TideLock example (GJ 581 d, EqTide alone), CPL and CTL, as peer data for milank.

    python3 validation/peers/vplanet_tidelock.py [--examples data/vplanet/examples/TideLock]
        [--vplanet vplanet] [--out-dir data/peers] [--etas 0.01,0.001,0.0001,0.00001]

For each model (CPL, CTL) and each dEta of --etas, the example's three input files are copied
into a temporary directory and run there with `vplanet vpl.in`. Two edits are made to the
copies, neither of which changes the integration: the planet's `saOutputOrder` also asks for
`SemiMajorAxis Eccentricity`, and `iDigits` (digits printed after the point) is raised from 6
to 15; for the runs at a dEta other than the example's 0.01, `dEta` is replaced. VPLanet's
steps are synchronised with the output times (dOutputTime = 1e5 yr), so the output interval
is left as the example has it.

Writes data/peers/vplanet_tidelock_cpl.csv and _ctl.csv: header lines starting with `#`
(command, VPLanet version, date, edits, lock times of every dEta run, run times, the
subsampling), then `time_yr,rot_period_days,obliquity_deg,a_au,e` from the planet's
`.forward` file of the dEta = 0.01 run (the example's), and one column per other dEta,
`rot_period_days_eta<eta>` and `obliquity_deg_eta<eta>`, at the same times (the output
times are the same). Subsampled: every 20th row (2 Myr), the last, and every row within 10
output intervals (1 Myr) of a lock time of any run; the forward files have 10001 rows.

LockTime is read from the planet's block of the final log (`(LockTime) Lock Time [sec]`),
converted with VPLanet's year (3.15576e7 s).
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

YEARSEC = 3.15576e7  # VPLanet's year, s


def edit_inputs(d, eta):
    """The two output edits, and dEta, in the copied files of directory d."""
    path = os.path.join(d, "d.in")
    with open(path) as f:
        text = f.read()
    text, n = re.subn(r"(?m)^saOutputOrder.*$",
                      "saOutputOrder Time -RotPer Obliq SemiMajorAxis Eccentricity", text)
    assert n == 1, "d.in: saOutputOrder not found"
    with open(path, "w") as f:
        f.write(text)
    path = os.path.join(d, "vpl.in")
    with open(path) as f:
        text = f.read()
    text, n = re.subn(r"(?m)^iDigits\s+\S+", "iDigits                   15", text)
    assert n == 1, "vpl.in: iDigits not found"
    text, n = re.subn(r"(?m)^dEta\s+\S+", f"dEta                      {eta}", text)
    assert n == 1, "vpl.in: dEta not found"
    with open(path, "w") as f:
        f.write(text)


def lock_time_yr(log_text):
    """The planet's LockTime from the final section of the log, yr (-1: never locked)."""
    final = log_text.split("FINAL SYSTEM PROPERTIES")[1]
    block = final.split("BODY: d")[1]
    m = re.search(r"\(LockTime\)[^:]*:\s*(\S+)", block)
    assert m, "LockTime not in the log"
    t = float(m.group(1))
    return t / YEARSEC if t >= 0 else -1.0


def run(examples, model, eta, vplanet):
    """Runs one model at one dEta; returns (rows, lock_time_yr, seconds)."""
    with tempfile.TemporaryDirectory(prefix=f"vpl_tidelock_{model}_") as d:
        for name in ("vpl.in", "gl581.in", "d.in"):
            shutil.copy(os.path.join(examples, model, name), d)
        edit_inputs(d, eta)
        t0 = time.time()
        subprocess.run([vplanet, "vpl.in"], cwd=d, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        secs = time.time() - t0
        with open(os.path.join(d, "gl581.d.forward")) as f:
            rows = [[float(x) for x in line.split()] for line in f if line.strip()]
        with open(os.path.join(d, "gl581.log")) as f:
            lock = lock_time_yr(f.read())
    return rows, lock, secs


def version(vplanet):
    try:
        import importlib.metadata as md
        return md.version("vplanet")
    except Exception:  # noqa: BLE001 - the version line only
        out = subprocess.run([vplanet, "-v"], capture_output=True, text=True)
        return (out.stdout + out.stderr).strip().splitlines()[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--examples",
        default=os.path.join(
            os.path.dirname(os.path.abspath(__file__)),
            "..", "..", "data", "vplanet", "examples", "TideLock",
        ),
        help="VPLanet's TideLock example (default: the copy in data/vplanet/examples/TideLock)",
    )
    ap.add_argument("--vplanet", default=shutil.which("vplanet") or "vplanet")
    ap.add_argument("--out-dir", default="data/peers")
    ap.add_argument("--etas", default="0.01,0.001,0.0001,0.00001")
    args = ap.parse_args()
    etas = [float(x) for x in args.etas.split(",")]
    assert etas[0] == 0.01, "the first dEta is the example's, 0.01"
    cmd = "python3 " + " ".join([os.path.relpath(sys.argv[0])] + sys.argv[1:])
    for model in ("CPL", "CTL"):
        runs = [run(args.examples, model, eta, args.vplanet) for eta in etas]
        base = runs[0][0]
        for rows, _, _ in runs[1:]:
            assert len(rows) == len(base) and all(
                abs(r[0] - b[0]) <= 1e-9 * max(1.0, b[0]) for r, b in zip(rows, base)
            ), "output times differ between dEta runs"
        dt_out = base[1][0] - base[0][0]
        locks = [r[1] for r in runs if r[1] >= 0]
        keep = [i for i, row in enumerate(base)
                if i % 20 == 0 or i == len(base) - 1
                or any(abs(row[0] - t) <= 10 * dt_out for t in locks)]
        out = os.path.join(args.out_dir, f"vplanet_tidelock_{model.lower()}.csv")
        with open(out, "w") as f:
            f.write(f"# VPLanet {version(args.vplanet)}, examples/TideLock/{model} (GJ 581 d, "
                    f"EqTide), run by: {cmd}\n")
            f.write(f"# date: {datetime.datetime.now(datetime.timezone.utc).isoformat()}\n")
            f.write("# edits to the copied inputs (output only): planet saOutputOrder + "
                    "SemiMajorAxis Eccentricity; iDigits 6 -> 15; dEta per run\n")
            for eta, (rows, lock, secs) in zip(etas, runs):
                f.write(f"# dEta {eta}: LockTime_yr {lock!r}, run time {secs:.1f} s, "
                        f"{len(rows)} forward rows\n")
            f.write(f"# rows: every 20th (2 Myr), the last, and all within 10 output intervals "
                    f"of a lock time ({len(keep)} of {len(base)})\n")
            cols = ["time_yr", "rot_period_days", "obliquity_deg", "a_au", "e"]
            for eta in etas[1:]:
                cols += [f"rot_period_days_eta{eta}", f"obliquity_deg_eta{eta}"]
            f.write(",".join(cols) + "\n")
            for i in keep:
                vals = list(base[i][:5])
                for rows, _, _ in runs[1:]:
                    vals += rows[i][1:3]
                f.write(",".join(repr(v) for v in vals) + "\n")
        print(f"{model}: wrote {out}; lock times " +
              ", ".join(f"dEta {e}: {r[1]:.6g} yr ({r[2]:.1f} s)" for e, r in zip(etas, runs)))


if __name__ == "__main__":
    main()
