"""milank from Python: exo-Milankovitch cycles (secular and N-body orbits driving one
obliquity solver), with numpy arrays in and out.

    import milank
    res = milank.run("validation/cases/kepler62_A.toml", model="rd4", years=1e5)
    res.summary["bodies"]["f"]["obliquity_amplitude_deg"]
    res.bodies["f"]["obliquity_deg"]          # numpy array, as the CLI's f.csv column

A case is a path to a case file, a TOML string, a dict (the case file's tables), or a
:class:`System` built in code. Bad input raises ``ValueError`` with the CLI's message (file,
key, allowed range); a run that stops early raises :class:`RunStopped` holding the partial
:class:`Result`; Ctrl-C raises ``KeyboardInterrupt`` within a fraction of a second.
"""

import json
import os

import numpy as np

from . import _milank
from ._milank import MilankError, RunStopped, ToleranceExceeded

__all__ = [
    "run",
    "eigen",
    "obliquity_map",
    "compare",
    "insolation",
    "cassini",
    "spectrum",
    "Result",
    "System",
    "MilankError",
    "RunStopped",
    "ToleranceExceeded",
]
__version__ = _milank.__version__


class System:
    """A case built in code (the same keys as a case file).

    >>> s = milank.System("two planets", star_mass_msun=1.0)
    >>> s.add_body(name="b", mass_mearth=10, a_au=0.5, e=0.02, inc_deg=1, longa_deg=0, varpi_deg=0)
    >>> s.add_body(name="c", mass_mearth=1, a_au=1.0, e=0.01, inc_deg=2, longa_deg=90,
    ...            varpi_deg=30, radius_rearth=1.0)
    >>> s.add_spin("c", obliquity_deg=23.5, rot_period_days=1.0, psi_plus_longa_deg=0.0)
    >>> res = milank.run(s, years=1e4, output_years=100)
    """

    def __init__(self, name, star_mass_msun, **star):
        self.tables = {"name": name, "star": {"mass_msun": star_mass_msun, **star},
                       "body": [], "run": {"years": 1.0e5, "output_years": 100.0}}

    def add_body(self, **keys):
        """Adds a ``[[body]]`` (innermost first): name, mass_mearth | mass_mjup | mass_msun,
        a_au, e, inc_deg, longa_deg, varpi_deg, and optionally mean_anomaly_deg, gr,
        radius_rearth, flux_w_m2."""
        self.tables["body"].append(dict(keys))
        return self

    def add_spin(self, body, **keys):
        """Gives body ``body`` a ``[body.spin]``: obliquity_deg, rot_period_days, and one of
        psi_plus_longa_deg / precession_angle_deg; optionally moi, j2,
        forced_precession_arcsec_yr."""
        for b in self.tables["body"]:
            if b.get("name") == body:
                b["spin"] = dict(keys)
                return self
        raise ValueError(f"add_spin: no body named {body!r}")

    def set_run(self, **keys):
        """Sets ``[run]`` keys: model, years, output_years, plane, tolerance, dt_days, ..."""
        self.tables["run"].update(keys)
        return self

    def to_toml(self):
        """The case as TOML text."""
        return _milank.json_to_toml(json.dumps(self.tables))


def _case_text(case):
    """(TOML text, the path it stands for) of any accepted case form."""
    if isinstance(case, System):
        return case.to_toml(), os.path.join(os.getcwd(), "<code>.toml")
    if isinstance(case, dict):
        try:
            text = _milank.json_to_toml(json.dumps(case))
        except TypeError as e:
            raise ValueError(f"case dict: {e}") from None
        return text, os.path.join(os.getcwd(), "<dict>.toml")
    if isinstance(case, os.PathLike) or (isinstance(case, str) and "\n" not in case
                                          and os.path.isfile(case)):
        path = os.fspath(case)
        with open(path, encoding="utf-8") as f:
            return f.read(), os.path.abspath(path)
    if isinstance(case, str):
        if "=" not in case:
            raise ValueError(f"{case}: no such case file")
        return case, os.path.join(os.getcwd(), "<string>.toml")
    raise ValueError(f"a case is a path, a TOML string, a dict or a milank.System, not {type(case).__name__}")


class Result:
    """A run's result: ``summary`` (the dict of the CLI's summary.json) and ``bodies``
    (``{name: {column: numpy array}}``, the columns of the CLI's <body>.csv)."""

    def __init__(self, summary, bodies):
        self.summary = summary
        self.bodies = bodies

    def to_pandas(self, body):
        """The body's table as a pandas DataFrame (needs pandas)."""
        import pandas as pd
        return pd.DataFrame(self.bodies[body])

    def __repr__(self):
        return f"<milank.Result {self.summary.get('case')!r}, model {self.summary.get('model')}, bodies {list(self.bodies)}>"


def run(case, model=None, years=None, output_years=None, progress=False):
    """Runs a case under ``model`` ("ll2", "rd4", "nbody"; default the case's) for ``years``
    with outputs every ``output_years`` (defaults: the case's ``[run]``). Returns a
    :class:`Result`; raises :class:`RunStopped` (``e.args[1]`` is the partial Result) when
    an N-body run stops early. ``progress=True`` shows a progress bar on a terminal's
    standard error."""
    text, path = _case_text(case)
    summary, bodies, stop = _milank.run(text, path, model, years, output_years, bool(progress))
    res = Result(json.loads(summary), bodies)
    if stop is not None:
        raise RunStopped(stop, res)
    return res


def eigen(case):
    """The Laplace-Lagrange solution: ``{"g_arcsec_yr", "s_arcsec_yr": arrays by mode,
    "bodies": names, "ecc_amplitude", "inc_amplitude_deg": [body, mode] arrays}`` (mode i
    dominated by body i; the paper's Table 5 for the inclination amplitudes)."""
    text, path = _case_text(case)
    g, s, names, ea, ia = _milank.eigen(text, path)
    n = len(names)
    return {"g_arcsec_yr": g, "s_arcsec_yr": s, "bodies": names,
            "ecc_amplitude": ea.reshape(n, n), "inc_amplitude_deg": ia.reshape(n, n)}


def _parse_csv(text):
    """A CSV text as {column: numpy array} (empty cells become NaN)."""
    lines = text.strip().splitlines()
    head = lines[0].split(",")
    cols = {h: [] for h in head}
    for line in lines[1:]:
        for h, x in zip(head, line.split(",")):
            cols[h].append(x)
    out = {}
    for h, v in cols.items():
        try:
            out[h] = np.array([float(x) if x != "" else np.nan for x in v])
        except ValueError:
            out[h] = np.array(v)
    return out


def cassini(case, body, periods_days, approx=False):
    """Cassini states of ``body``'s spin axis (seed paper Sect. 2.3) at rotation periods
    (days), for every forcing inclination mode: ``{column: array}`` with the columns of
    ``milank cassini`` (theta1_deg..theta4_deg NaN where a state does not exist)."""
    text, path = _case_text(case)
    p = [float(x) for x in np.atleast_1d(periods_days)]
    return _parse_csv(_milank.cassini_csv(text, path, body, p, bool(approx)))


def spectrum(run, body, peaks=5):
    """The leading spectral lines of ``body``'s obliquity variables and inclination (as
    ``milank spectrum``): ``{column: array}``. ``run`` is a :class:`Result` or a directory
    written by ``milank run``."""
    import tempfile
    if isinstance(run, Result):
        with tempfile.TemporaryDirectory() as d:
            cols = run.bodies[body]
            names = list(cols)
            with open(os.path.join(d, f"{body}.csv"), "w") as f:
                f.write(",".join(names) + "\n")
                for i in range(len(cols[names[0]])):
                    f.write(",".join(repr(float(cols[n][i])) for n in names) + "\n")
            return _parse_csv(_milank.spectrum_csv(d, body, int(peaks)))
    return _parse_csv(_milank.spectrum_csv(os.fspath(run), body, int(peaks)))


def obliquity_map(case, body, periods_days, obliquities_deg, psi_plus_longa_deg=0.0,
                  model=None, years=None, output_years=None):
    """Obliquity amplitude (deg) over rotation periods x initial obliquities, as a 2-D array
    ``[obliquity, period]`` (the seed paper's Figs. 5, 6, 10; the orbit computed once)."""
    text, path = _case_text(case)
    p = [float(x) for x in np.atleast_1d(periods_days)]
    o = [float(x) for x in np.atleast_1d(obliquities_deg)]
    flat = _milank.obliquity_map(text, path, body, p, o, float(psi_plus_longa_deg), model,
                                 years, output_years)
    return flat.reshape(len(o), len(p))


def compare(case, years=None, output_years=None):
    """Runs LL2, RD4 and N-body and compares them: the dict of ``milank compare``'s
    report.json (``report["passed"]``, ``report["frequencies"]``, ``report["checks"]``)."""
    text, path = _case_text(case)
    return json.loads(_milank.compare(text, path, years, output_years))


def insolation(case, body, quantity="peak", latitudes_deg=None, solar_longitude_deg=None,
               threshold_w_m2=275.0, model=None, years=None, output_years=None):
    """Runs the case and returns the insolation of spin body ``body`` (Berger 1978) as
    ``(times_yr, latitudes_deg, values[time, latitude])``: W/m^2 (GJ/m^2 for
    ``"summer_energy"``). ``quantity``: "daily" (at ``solar_longitude_deg``), "peak",
    "annual", "caloric_summer", "caloric_winter", "summer_energy" (days at or above
    ``threshold_w_m2``). The flux: the body's ``flux_w_m2`` or the star's
    ``luminosity_lsun``."""
    text, path = _case_text(case)
    lats = np.linspace(-90.0, 90.0, 181) if latitudes_deg is None else np.atleast_1d(latitudes_deg)
    lats = [float(x) for x in lats]
    t, flat = _milank.insolation(text, path, body, quantity, lats, solar_longitude_deg,
                                 float(threshold_w_m2), model, years, output_years)
    return t, np.array(lats), flat.reshape(len(t), len(lats))
