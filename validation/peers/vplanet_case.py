#!/usr/bin/env python3
"""Write VPLanet (DistOrb + DistRot) input files equivalent to a milank case TOML.

Usage:
    python3 validation/peers/vplanet_case.py CASE.toml OUTDIR [--model ll2|rd4]
        [--years Y] [--output-years T] [--no-spin] [--eta ETA]
        [--dynellip explicit|calc] [--gr all|none]

Writes OUTDIR/vpl.in, OUTDIR/star.in and OUTDIR/<body>.in (one per [[body]]), ready for
`cd OUTDIR && vplanet vpl.in`. VPLanet then writes OUTDIR/<system>.<body>.forward with the
columns listed in `saOutputOrder` (see COLUMNS / SPIN_COLUMNS below). Python 3.11+ (tomllib),
standard library only. It does not need vplanet to write the files; run_vplanet() does.

Mapping, milank case key -> VPLanet option (VPLanet 2.5.x, checked against its `vplanet -H`
and src/distorb.c, src/distrot.c, src/body.c):

Units (vpl.in): sUnitMass solar, sUnitLength AU, sUnitTime YEARS, sUnitAngle d. VPLanet
  propagates the primary file's units into the body files.
[star] mass_msun            -> star.in dMass (solar masses). The star gets NO saModules and
                               no saOutputOrder: with saModules distorb on the star VPLanet
                               halts at t=0 ("e[0] = 1 > max e"), and an output list on a
                               module-less star made 2.5.36 segfault while writing the log.
[[body]] name               -> sName (VPLanet output file <system>.<name>.forward).
  mass_mearth|mass_mjup|mass_msun -> dMass in SOLAR masses, converted with milank's own
                               constants (MEARTH_MSUN = 3.0034893e-6, MJUP_MSUN =
                               1.2668653e17/1.3271244e20), so both codes see the same GM ratio.
                               (A negative dMass would mean Earth masses in VPLanet; not used.)
  a_au                      -> dSemi (au).
  e                         -> dEcc.
  inc_deg                   -> dInc (deg).
  longa_deg                 -> dLongA (deg).
  varpi_deg                 -> dLongP (deg); VPLanet accepts dLongA + dLongP (no dArgP).
  mean_anomaly_deg          -> ignored (secular models do not use it).
  gr = true                 -> bGRCorr 1 (apsidal GR term of DistOrb; on a DistRot body VPLanet
                               also adds the axial geodetic term delta_R/2 = p_g of the paper).
  radius_rearth             -> dRadius = -radius_rearth (negative = Earth radii, VPLanet
                               convention); only written for bodies with a spin.
[run] model                 -> sOrbitModel rd4|ll2 (written once, in the first body file;
                               VPLanet refuses it in vpl.in and more than once). --model overrides.
  years                     -> dStopTime (years); negative -> bDoBackward 1 and |years|.
                               --years overrides.
  output_years              -> dOutputTime (years). --output-years overrides.
  plane = "invariable" (default) -> bInvPlane 0: the case's elements are ASSUMED to be given
                               in the invariable plane already (true for Kepler-62 Table 1 of
                               Deitrick et al. 2018; milank still rotates into its own
                               invariable plane, which moves the elements by a tiny amount for
                               such cases -- compare_vplanet.py reports the t=0 difference).
  plane = "input"           -> bInvPlane 0 as well (elements used as given).
  tolerance                 -> no VPLanet equivalent. VPLanet integrates with fixed-order RK4
                               and a variable step dt = dEta * min(x / (dx/dt)); --eta sets
                               dEta (default 0.01; VPLanet's own default is 1).
  dt_days, elements         -> N-body only; ignored.
[body.spin] (adds distrot to saModules; --no-spin drops every spin table):
  obliquity_deg             -> dObliquity (deg).
  psi_plus_longa_deg        -> dPrecA = psi_plus_longa_deg - longa_deg (mod 360).
                               VPLanet's dPrecA is the paper's precession angle psi
                               (Xobl = sin(eps) cos(psi), Yobl = sin(eps) sin(psi); its
                               Cassini-state output uses equinox node = 2 pi - psi - Omega),
                               the same convention as milank's spin_vector/spin_angles.
  precession_angle_deg      -> dPrecA directly.
  pole_ra_deg/pole_dec_deg  -> not supported (error).
  rot_period_days           -> dRotPeriod = -rot_period_days (negative = days; VPLanet's
                               "Custom unit: Days").
  moi (default 0.33)        -> dSpecMomInertia = moi (C/(M R^2); DistRot divides J2 by it).
  j2                        -> dDynEllip = j2 / moi, bCalcDynEllip 0.
  (no j2, default)          -> --dynellip explicit (default): dDynEllip = J2/moi with J2 from
                               the paper's Eq. (20), i.e. milank's hydrostatic scaling:
                               J2 = 1.08265e-3 (nu/7.292115e-5 rad/s)^2 (R/R_E)^3 (M/M_E)^-1,
                               floored at Venus's 4.458e-6, and bCalcDynEllip 0.
                               --dynellip calc writes bCalcDynEllip 1 instead: VPLanet's
                               CalcDynEllipEq uses J2_E = 1.08262668e-3, nu_E = 2 pi/86400 s
                               (a SOLAR day, not the sidereal 7.292115e-5 rad/s) and a Venus
                               floor of 4.56e-6, so its E_d is ~0.55 % larger than the
                               paper's Eq. (20) for the same rotation period.
  forced_precession_arcsec_yr -> bForcePrecRate 1, dPrecRate in rad/s (VPLanet reads dPrecRate
                               without unit conversion; default 7.7261e-12 rad/s = 50.29"/yr).
                               NOTE: VPLanet honours bForcePrecRate only with sOrbitModel rd4;
                               the LL2 DistRot derivatives (fndDistRotLL2DxDt/DyDt) always use
                               the stellar torque R(eps). A warning is printed for ll2.
Other vpl.in settings: bVarDt 1, iDigits 15 (output precision), dMinValue 1e-10,
  bOverwrite 1, bDoLog 1, iVerbose 0. (VPLanet 2.5.36 no longer knows bOutputEigen --
  "Unrecognized option" -- so VPLanet's LL2 eigenfrequencies cannot be printed.)
LL2 and GR: VPLanet's LL2 refuses bGRCorr differing between planets ("bGRCorr must be the
  same for all planets in DistOrb LL2 model"), so a case with gr on some bodies only (e.g.
  kepler62_A: gr on b) cannot run under ll2 as is; write_case() exits with that message
  unless gr_override is given ('all' or 'none'), which the compare script applies to the
  milank run too (modified_case_copy()).

Cases given as state vectors ([states] table) are not supported (VPLanet's DistOrb takes
elements); the script stops with a message.
"""

import argparse
import math
import os
import shutil
import subprocess
import sys

try:
    import tomllib
except ImportError:  # pragma: no cover
    sys.exit("vplanet_case.py needs Python 3.11+ (tomllib)")

# milank's constants (src/constants.rs), so the two codes see identical inputs.
MEARTH_MSUN = 3.0034893e-6
MJUP_MSUN = 1.2668653e17 / 1.3271244e20
J2_EARTH = 1.08265e-3
NU_EARTH_RAD_S = 7.292115e-5
J2_VENUS = 4.458e-6
MOI_DEFAULT = 0.33
ARCSEC_PER_RAD = 180.0 / math.pi * 3600.0
YEAR_S = 365.25 * 86400.0

SYSTEM_NAME = "peer"
# Orbit columns written for every body (VPLanet output names; units follow vpl.in).
COLUMNS = ["Time", "SemiMajorAxis", "Eccentricity", "Inc", "LongA", "LongP"]
# Extra columns for a body with a spin (DistRot).
SPIN_COLUMNS = ["Obliquity", "PrecA"]


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    raise TypeError(f"cannot write {v!r} as TOML")


def modified_case_copy(case_path, out_path, drop_spin=False, gr_override=None, plane=None,
                       years=None, output_years=None, model=None):
    """Write a copy of a milank case with a few changes (for running milank like VPLanet).

    drop_spin removes every [body.spin]; gr_override 'all'/'none' sets gr on every body;
    plane sets run.plane; years/output_years/model set the [run] keys. Only the element-case
    layout (name, [star], [[body]] with optional [body.spin], [run]) is supported."""
    case = load_case(case_path)
    out = [f"name = {_toml_value(case['name'])}", "", "[star]"]
    out += [f"{k} = {_toml_value(v)}" for k, v in case["star"].items()]
    for b in case["body"]:
        out += ["", "[[body]]"]
        for k, v in b.items():
            if k == "spin":
                continue
            if k == "gr" and gr_override is not None:
                continue
            out.append(f"{k} = {_toml_value(v)}")
        if gr_override is not None:
            out.append(f"gr = {_toml_value(gr_override == 'all')}")
        if "spin" in b and not drop_spin:
            out += ["", "[body.spin]"]
            out += [f"{k} = {_toml_value(v)}" for k, v in b["spin"].items()]
    run = dict(case.get("run", {}))
    for k, v in (("plane", plane), ("years", years), ("output_years", output_years),
                 ("model", model)):
        if v is not None:
            run[k] = v
    out += ["", "[run]"] + [f"{k} = {_toml_value(v)}" for k, v in run.items()]
    with open(out_path, "w") as f:
        f.write("\n".join(out) + "\n")
    return out_path


def need_vplanet():
    """Path of the vplanet executable, or exit with a clear message."""
    exe = shutil.which("vplanet")
    if exe is None:
        sys.exit(
            "vplanet is not installed or not on PATH: `pip install vplanet` (these peer "
            "scripts compare milank with VPLanet and cannot run without it)"
        )
    return exe


def vplanet_version():
    try:
        import importlib.metadata as md

        return md.version("vplanet")
    except Exception:
        return "unknown"


def load_case(path):
    with open(path, "rb") as f:
        case = tomllib.load(f)
    if "states" in case:
        sys.exit(f"{path}: state-vector cases ([states]) are not supported by vplanet_case.py")
    if "body" not in case or "star" not in case:
        sys.exit(f"{path}: needs [star] and [[body]] tables")
    return case


def body_mass_msun(b):
    if "mass_mearth" in b:
        return b["mass_mearth"] * MEARTH_MSUN
    if "mass_mjup" in b:
        return b["mass_mjup"] * MJUP_MSUN
    return b["mass_msun"]


def hydrostatic_j2(rot_period_days, radius_rearth, mass_mearth):
    """Paper Eq. (20) with milank's constants, Venus floor."""
    nu = 2.0 * math.pi / (rot_period_days * 86400.0)
    j2 = J2_EARTH * (nu / NU_EARTH_RAD_S) ** 2 * radius_rearth**3 / mass_mearth
    return max(j2, J2_VENUS)


def spin_options(b, model, dynellip_mode):
    """DistRot lines for body table b (with b['spin']), and a list of notes."""
    s = b["spin"]
    notes = []
    if "pole_ra_deg" in s or "pole_dec_deg" in s:
        sys.exit(f"body {b['name']}: pole_ra_deg/pole_dec_deg spins are not supported here")
    if "psi_plus_longa_deg" in s:
        psi = (s["psi_plus_longa_deg"] - b["longa_deg"]) % 360.0
        notes.append(
            f"{b['name']}: dPrecA = psi = (psi+Omega) - Omega = {s['psi_plus_longa_deg']} - "
            f"{b['longa_deg']} = {psi:.6f} deg"
        )
    else:
        psi = s["precession_angle_deg"] % 360.0
    moi = s.get("moi", MOI_DEFAULT)
    lines = [
        f"dObliquity {s['obliquity_deg']!r}",
        f"dPrecA {psi!r}",
        f"dRotPeriod {-s['rot_period_days']!r}    # negative -> days",
        f"dRadius {-b['radius_rearth']!r}    # negative -> Earth radii",
        f"dSpecMomInertia {moi!r}",
    ]
    mass_mearth = body_mass_msun(b) / MEARTH_MSUN
    if "j2" in s:
        lines += ["bCalcDynEllip 0", f"dDynEllip {s['j2'] / moi!r}"]
    elif dynellip_mode == "calc":
        lines += ["bCalcDynEllip 1    # VPLanet's CalcDynEllipEq (solar-day nu_E)"]
    else:
        j2 = hydrostatic_j2(s["rot_period_days"], b["radius_rearth"], mass_mearth)
        lines += ["bCalcDynEllip 0", f"dDynEllip {j2 / moi!r}    # paper Eq. 25: J2={j2!r}"]
        notes.append(f"{b['name']}: J2 = {j2:.6e}, dDynEllip = J2/moi = {j2 / moi:.6e}")
    if "forced_precession_arcsec_yr" in s:
        rate = s["forced_precession_arcsec_yr"] / ARCSEC_PER_RAD / YEAR_S
        lines += ["bForcePrecRate 1", f"dPrecRate {rate!r}    # rad/s"]
        if model == "ll2":
            notes.append(
                f"WARNING {b['name']}: VPLanet ignores bForcePrecRate with sOrbitModel ll2 "
                "(its LL2 DistRot always uses the stellar torque)"
            )
    return lines, notes


def write_case(case_path, outdir, model=None, years=None, output_years=None, spin=True,
               eta=0.01, dynellip="explicit", gr_override=None):
    """Write the VPLanet input files; returns a dict describing the run."""
    case = load_case(case_path)
    run = case.get("run", {})
    model = (model or run.get("model", "rd4")).lower()
    if model not in ("rd4", "ll2"):
        sys.exit(f"model {model!r}: VPLanet DistOrb has only rd4 and ll2")
    years = run["years"] if years is None else years
    output_years = run["output_years"] if output_years is None else output_years
    os.makedirs(outdir, exist_ok=True)
    notes = []
    bodies = case["body"]
    names = [b["name"] for b in bodies]

    vpl = [
        "# Written by milank validation/peers/vplanet_case.py from " + os.path.abspath(case_path),
        f"sSystemName {SYSTEM_NAME}",
        "iVerbose 0",
        "bOverwrite 1",
        "saBodyFiles star.in " + " ".join(f"{n}.in" for n in names),
        "sUnitMass solar",
        "sUnitLength AU",
        "sUnitTime YEARS",
        "sUnitAngle d",
        "bDoLog 1",
        "iDigits 15",
        "dMinValue 1e-10",
        f"bDoForward {1 if years > 0 else 0}",
        f"bDoBackward {1 if years < 0 else 0}",
        "bVarDt 1",
        f"dEta {eta!r}",
        f"dStopTime {abs(years)!r}",
        f"dOutputTime {output_years!r}",
    ]
    grs = {bool(b.get("gr", False)) for b in case["body"]}
    if gr_override is not None:
        grs = {gr_override == "all"}
    if model == "ll2" and len(grs) > 1:
        sys.exit(
            f"{case_path}: VPLanet's LL2 needs bGRCorr equal for all planets, but this case has "
            "gr on some bodies only; pass --gr all or --gr none (and run milank the same way)"
        )
    star = [
        "sName star",
        f"dMass {case['star']['mass_msun']!r}",
    ]
    files = {"vpl.in": vpl, "star.in": star}
    spin_bodies = []
    for i, b in enumerate(bodies):
        has_spin = spin and "spin" in b
        mods = "distorb distrot" if has_spin else "distorb"
        lines = [
            f"sName {b['name']}",
            f"saModules {mods}",
            f"dMass {body_mass_msun(b)!r}    # solar masses",
            f"dSemi {b['a_au']!r}",
            f"dEcc {b['e']!r}",
            f"dInc {b['inc_deg']!r}",
            f"dLongA {b['longa_deg']!r}",
            f"dLongP {b['varpi_deg']!r}",
            f"bGRCorr {int(b.get('gr', False)) if gr_override is None else int(gr_override == 'all')}",
        ]
        if i == 0:
            lines.append(f"sOrbitModel {model}")
            lines.append("bInvPlane 0    # case assumed to be in the invariable plane already")
        cols = list(COLUMNS)
        if has_spin:
            sl, sn = spin_options(b, model, dynellip)
            lines += sl
            notes += sn
            cols += SPIN_COLUMNS
            spin_bodies.append(b["name"])
        lines.append("saOutputOrder " + " ".join(cols))
        files[f"{b['name']}.in"] = lines
    for fname, lines in files.items():
        with open(os.path.join(outdir, fname), "w") as f:
            f.write("\n".join(lines) + "\n")
    return {
        "case": os.path.abspath(case_path),
        "dir": os.path.abspath(outdir),
        "model": model,
        "years": years,
        "output_years": output_years,
        "eta": eta,
        "bodies": names,
        "spin_bodies": spin_bodies,
        "notes": notes,
    }


def run_vplanet(outdir, quiet=True):
    """Run `vplanet vpl.in` in outdir; returns the CompletedProcess (raises on failure)."""
    exe = need_vplanet()
    p = subprocess.run([exe, "vpl.in"], cwd=outdir, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(
            f"vplanet failed in {outdir} (exit {p.returncode}):\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}"
        )
    return p


def read_forward(outdir, body, spin=False):
    """Columns of <system>.<body>.forward as a dict of lists (floats)."""
    path = os.path.join(outdir, f"{SYSTEM_NAME}.{body}.forward")
    if not os.path.exists(path):
        path = os.path.join(outdir, f"{SYSTEM_NAME}.{body}.backward")
    cols = COLUMNS + (SPIN_COLUMNS if spin else [])
    data = {c: [] for c in cols}
    with open(path) as f:
        for line in f:
            parts = line.split()
            if len(parts) != len(cols):
                continue
            for c, v in zip(cols, parts):
                data[c].append(float(v))
    return data


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("case")
    ap.add_argument("outdir")
    ap.add_argument("--model", choices=["ll2", "rd4"])
    ap.add_argument("--years", type=float)
    ap.add_argument("--output-years", type=float)
    ap.add_argument("--no-spin", action="store_true", help="drop every [body.spin] (orbits only)")
    ap.add_argument("--eta", type=float, default=0.01, help="VPLanet dEta (default 0.01)")
    ap.add_argument("--dynellip", choices=["explicit", "calc"], default="explicit")
    ap.add_argument("--gr", choices=["all", "none"], help="override every body's gr")
    ap.add_argument("--run", action="store_true", help="also run vplanet in OUTDIR")
    a = ap.parse_args()
    info = write_case(a.case, a.outdir, a.model, a.years, a.output_years, not a.no_spin,
                      a.eta, a.dynellip, a.gr)
    for n in info["notes"]:
        print(n)
    print(f"wrote VPLanet inputs for {len(info['bodies'])} bodies ({info['model']}) in {info['dir']}")
    if a.run:
        run_vplanet(a.outdir)
        print(f"vplanet done: {info['dir']}/{SYSTEM_NAME}.<body>.forward")


if __name__ == "__main__":
    main()
