#!/usr/bin/env python3
"""Reference insolation from an independent implementation: the `inso` package (PyPI,
D. Paillard, LSCE; Berger 1978 formulae, its own Kepler solver and elliptic integrals).

Writes data/peers/inso_reference.json with
- `earth_daily`: daily-mean insolation (S0 = 1361 W/m^2) for Earth's J2000 orbit and
  obliquity (La2004 at t = 0) at 20 latitudes x 24 true solar longitudes;
- `june_65n_past` / `june_65n_future`: 65 N daily insolation at the summer solstice (true
  solar longitude 90 deg, "mid-June") every kyr over 0..-1 Myr and 0..+1 Myr from La2004's
  eccentricity, obliquity and longitude of perihelion (data/la2004_earth_*_1myr.csv);
- `caloric_summer_65n_past`: inso's caloric summer half-year mean at 65 N over 0..-1 Myr.

    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install inso numpy scipy matplotlib
    /tmp/venv/bin/python validation/peers/insolation_inso.py

tests/insolation.rs reads the JSON (no Python needed for cargo test).
"""
import datetime
import json
import os
import sys

import numpy as np
import inso

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
S0 = 1361.0


def la2004(name):
    rows = []
    with open(os.path.join(ROOT, "data", name)) as f:
        for line in f:
            if line.startswith("#") or line.startswith("t_kyr"):
                continue
            t, e, obl, varpi = (float(x) for x in line.split(","))
            rows.append((t, e, obl, varpi))
    return rows


def daily(lon, lat, obl, e, varpi):
    return S0 * float(inso.inso.inso_dayly_radians(lon, lat, obl, e, varpi))


def main():
    past = la2004("la2004_earth_past_1myr.csv")
    future = la2004("la2004_earth_future_1myr.csv")
    t0, e0, obl0, varpi0 = past[0]
    lats = [float(x) for x in np.linspace(-85.5, 85.5, 20)]
    lons = [float(x) for x in np.linspace(0.0, 345.0, 24)]
    earth_daily = [
        {"lat_deg": la, "lon_deg": lo, "q_w_m2": daily(np.radians(lo), np.radians(la), obl0, e0, varpi0)}
        for la in lats
        for lo in lons
    ]
    june = lambda rows: [
        {"t_kyr": t, "q_w_m2": daily(np.pi / 2, np.radians(65.0), obl, e, varpi)} for (t, e, obl, varpi) in rows
    ]
    caloric = [
        {"t_kyr": t, "q_w_m2": S0 * float(inso.inso.inso_caloric_summer_NH(np.radians(65.0), obl, e, varpi))}
        for (t, e, obl, varpi) in past
    ]
    out = {
        "source": "inso %s (PyPI; Paillard, LSCE), inso.inso.inso_dayly_radians and inso_caloric_summer_NH, "
        "S0 = %g W/m^2, La2004 elements from data/" % (getattr(inso, "__version__", "1.2.0"), S0),
        "command": "python3 validation/peers/insolation_inso.py",
        "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "python": sys.version.split()[0],
        "solar_constant_w_m2": S0,
        "earth_j2000": {"e": e0, "obliquity_rad": obl0, "varpi_rad": varpi0},
        "earth_daily": earth_daily,
        "june_65n_past": june(past),
        "june_65n_future": june(future),
        "caloric_summer_65n_past": caloric,
    }
    path = os.path.join(ROOT, "data", "peers", "inso_reference.json")
    with open(path, "w") as f:
        json.dump(out, f, indent=1)
    print("wrote", path, len(earth_daily), "daily values,", len(out["june_65n_past"]), "+", len(out["june_65n_future"]), "65N values")


if __name__ == "__main__":
    main()
