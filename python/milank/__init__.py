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
import math
import os
import sys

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
    "MODELS",
    "INSOLATION_QUANTITIES",
]
__version__ = _milank.__version__

#: The orbit models, spelled as the library spells them (one definition, in Rust).
MODELS = tuple(_milank.spellings()["models"])
#: The insolation quantities, spelled as the library spells them.
INSOLATION_QUANTITIES = tuple(_milank.spellings()["insolation_quantities"])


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



def _case_arg(case):
    """(case, the path it stands for, whether it is a file) of any accepted case form: a
    dict goes to the library's case reader table by table, with no text in between."""
    if isinstance(case, System):
        return case.tables, os.path.join(os.getcwd(), "<code>.toml"), False
    if isinstance(case, dict):
        return case, os.path.join(os.getcwd(), "<dict>.toml"), False
    if isinstance(case, os.PathLike) or (isinstance(case, str) and "\n" not in case
                                          and os.path.isfile(case)):
        return os.fspath(case), os.path.abspath(os.fspath(case)), True
    if isinstance(case, str):
        if "=" not in case:
            raise ValueError(f"{case}: no such case file")
        return case, os.path.join(os.getcwd(), "<string>.toml"), False
    raise ValueError(f"a case is a path, a TOML string, a dict or a milank.System, not {type(case).__name__}")


def _real(name, x):
    """``x`` as a float, or ``None`` for ``None``; a value no float can hold (an int of
    400 digits, a string) is a ``ValueError`` naming the argument, never an
    ``OverflowError`` or ``TypeError``. Finiteness and range are the library's to check."""
    if x is None:
        return None
    try:
        return float(x)
    except OverflowError:
        raise ValueError(f"{name}: {str(x)[:20]}... is too large for a float") from None
    except (TypeError, ValueError):
        raise ValueError(f"{name}: {x!r} is not a number") from None


def _reals(name, xs):
    """A list of floats from a number or any array-like (``_real`` on each element)."""
    try:
        arr = np.atleast_1d(np.asarray(xs, dtype=object))
    except Exception:
        raise ValueError(f"{name}: not a list of numbers") from None
    if arr.ndim != 1:
        raise ValueError(f"{name}: a flat list of numbers (got {arr.ndim} dimensions)")
    return [_real(f"{name}[{i}]", x) for i, x in enumerate(arr)]


def _count(name, x, lo, hi):
    """``x`` as an int in [lo, hi] (a ``ValueError`` naming the argument otherwise)."""
    try:
        n = int(x)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{name}: {x!r} is not a whole number") from None
    if n != x or not lo <= n <= hi:
        raise ValueError(f"{name}: {str(x)[:20]} is out of range: allowed whole numbers in [{lo}, {hi}]")
    return n


def _body_of(result, body):
    """The columns of ``body`` in a Result (a ``ValueError`` listing the bodies otherwise)."""
    if body not in result.bodies:
        raise ValueError(f"no body {body!r} in the result (bodies: {', '.join(result.bodies)})")
    return result.bodies[body]


class _Progress:
    """The progress of a run, called with the fraction done (0 to 1): a tqdm bar when tqdm
    is installed (``tqdm.auto``: a widget in Jupyter, text on a terminal), else a text bar
    on standard error redrawn in place."""

    STEPS = 200

    def __init__(self, label):
        self.label = label
        self.bar = None
        self.shown = -1
        try:
            from tqdm.auto import tqdm
            self.bar = tqdm(total=self.STEPS, desc=label, leave=False)
        except ImportError:
            pass

    def __call__(self, fraction):
        step = int(min(max(fraction, 0.0), 1.0) * self.STEPS)
        if step <= self.shown:
            return
        if self.bar is not None:
            self.bar.update(step - max(self.shown, 0))
        else:
            filled = step * 40 // self.STEPS
            sys.stderr.write(f"\r{self.label} [{'#' * filled}{'.' * (40 - filled)}] "
                             f"{100 * step // self.STEPS:3d}%")
            sys.stderr.flush()
        self.shown = step

    def close(self):
        if self.bar is not None:
            self.bar.close()
        elif self.shown >= 0:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _with_progress(show, label, work):
    """``work(callback)`` with a progress bar when ``show`` is true."""
    if not show:
        return work(None)
    bar = _Progress(label)
    try:
        return work(bar)
    finally:
        bar.close()


class Result:
    """A run's result: ``summary`` (the dict of the CLI's summary.json) and ``bodies``
    (``{name: {column: numpy array}}``, the columns of the CLI's <body>.csv)."""

    def __init__(self, summary, bodies, case=None):
        self.summary = summary
        self.bodies = bodies
        self._case = case

    def to_pandas(self, body):
        """The body's table as a pandas DataFrame (needs pandas)."""
        columns = _body_of(self, body)
        import pandas as pd
        return pd.DataFrame(columns)

    def __repr__(self):
        return f"<milank.Result {self.summary.get('case')!r}, model {self.summary.get('model')}, bodies {list(self.bodies)}>"


def run(case, model=None, years=None, output_years=None, progress=False):
    """Runs a case under ``model`` (one of ``MODELS``; default the case's) for ``years``
    with outputs every ``output_years`` (defaults: the case's ``[run]``). Returns a
    :class:`Result`; raises :class:`RunStopped` (``e.args[1]`` is the partial Result) when
    an N-body run stops early. ``progress=True`` shows a progress bar (tqdm's in Jupyter
    when tqdm is installed, else a text bar on standard error)."""
    c, path, is_file = _case_arg(case)
    summary, bodies, stop = _with_progress(
        progress, "milank run",
        lambda cb: _milank.run(c, path, is_file, model, _real("years", years),
                               _real("output_years", output_years), cb))
    res = Result(summary, bodies, (c, path, is_file))
    if stop is not None:
        raise RunStopped(stop, res)
    return res


def eigen(case):
    """The Laplace-Lagrange solution: ``{"g_arcsec_yr", "s_arcsec_yr": arrays by mode,
    "bodies": names, "ecc_amplitude", "inc_amplitude_deg": [body, mode] arrays}`` (mode i
    dominated by body i; the paper's Table 5 for the inclination amplitudes)."""
    c, path, is_file = _case_arg(case)
    g, s, names, ea, ia = _milank.eigen(c, path, is_file)
    n = len(names)
    return {"g_arcsec_yr": g, "s_arcsec_yr": s, "bodies": names,
            "ecc_amplitude": ea.reshape(n, n), "inc_amplitude_deg": ia.reshape(n, n)}


def cassini(case, body, periods_days, approx=False):
    """Cassini states of ``body``'s spin axis (seed paper Sect. 2.3) at rotation periods
    (days), for every forcing inclination mode: ``{column: array}`` with the columns of
    ``milank cassini`` (theta1_deg..theta4_deg NaN where a state does not exist)."""
    c, path, is_file = _case_arg(case)
    p = _reals("periods_days", periods_days)
    return _milank.cassini(c, path, body, p, bool(approx), is_file)


def _columns(run, body):
    """``{column: array}`` of ``body`` in a :class:`Result` or a run directory."""
    if isinstance(run, Result):
        return _body_of(run, body)
    return _milank.read_run_table(os.fspath(run), body)


def spectrum(run, body, peaks=5):
    """The leading spectral lines of ``body``'s obliquity variables and inclination (as
    ``milank spectrum``): ``{column: array}`` (``series`` a list of names; ``rank`` and
    ``amplitude`` NaN on the R(eps) rows). ``run`` is a :class:`Result` or a directory
    written by ``milank run``; the arrays go to the library's one implementation."""
    return _milank.spectrum(_columns(run, body), _count("peaks", peaks, 1, 2**31 - 1))


def obliquity_map(case, body, periods_days, obliquities_deg, psi_plus_longa_deg=0.0,
                  model=None, years=None, output_years=None):
    """Obliquity amplitude (deg) over rotation periods x initial obliquities, as a 2-D array
    ``[obliquity, period]`` (the seed paper's Figs. 5, 6, 10; the orbit computed once)."""
    c, path, is_file = _case_arg(case)
    p = _reals("periods_days", periods_days)
    o = _reals("obliquities_deg", obliquities_deg)
    flat = _milank.obliquity_map(c, path, body, p, o, _real("psi_plus_longa_deg", psi_plus_longa_deg),
                                 model, _real("years", years), _real("output_years", output_years),
                                 is_file)
    return flat.reshape(len(o), len(p))


def compare(case, years=None, output_years=None, progress=False):
    """Runs LL2, RD4 and N-body and compares them: the dict of ``milank compare``'s
    report.json (``report["passed"]``, ``report["frequencies"]``, ``report["checks"]``).
    ``progress=True`` shows the N-body run's progress."""
    c, path, is_file = _case_arg(case)
    return _with_progress(
        progress, "milank compare",
        lambda cb: _milank.compare(c, path, _real("years", years), _real("output_years", output_years),
                                   is_file, cb))


def insolation(run, body, quantity="peak", latitudes_deg=None, solar_longitude_deg=None,
               threshold_w_m2=275.0, flux_w_m2=None):
    """The insolation of spin body ``body`` over a run (Berger 1978), as ``milank
    insolation`` computes it: ``(times_yr, latitudes_deg, values[time, latitude])`` in W/m^2
    (GJ/m^2 for ``"summer_energy"``). ``run`` is a :class:`Result` or a directory written by
    ``milank run`` (the flux and the year are those the run recorded in its summary, so
    nothing outside the directory is read). ``quantity``: one of
    ``INSOLATION_QUANTITIES`` ("daily" needs ``solar_longitude_deg``; "summer_energy" counts
    the days at or above ``threshold_w_m2``). The flux at the initial semi-major axis is
    ``flux_w_m2`` when given (scaled as 1/a^2), else the body's ``flux_w_m2`` or the star's
    ``luminosity_lsun`` from the case."""
    cols = _columns(run, body)
    if isinstance(run, Result):
        flux0, a0, year_s = _milank.illumination(body, summary_json=json.dumps(run.summary))
    else:
        flux0, a0, year_s = _milank.illumination(body, run_dir=os.fspath(run))
    a = [float(x) for x in cols["a_au"]]
    if flux_w_m2 is not None:
        flux0, a0 = _real("flux_w_m2", flux_w_m2), (a[0] if a else a0)
        if not (math.isfinite(flux0) and flux0 > 0.0):
            raise ValueError(f"flux_w_m2: must be finite and > 0 W/m^2 (got {flux_w_m2})")
    elif flux0 is None:
        raise ValueError("the stellar flux is unknown (the run's case gave neither the body's "
                         "flux_w_m2 nor [star] luminosity_lsun): give flux_w_m2=W/m^2")
    flux = [flux0 * (a0 / x) ** 2 if x > 0.0 else float("nan") for x in a]
    lats = np.linspace(-90.0, 90.0, 181) if latitudes_deg is None else np.atleast_1d(latitudes_deg)
    lats = _reals("latitudes_deg", lats)
    flat = _milank.insolation(cols, quantity, lats, flux, year_s,
                              _real("solar_longitude_deg", solar_longitude_deg),
                              _real("threshold_w_m2", threshold_w_m2))
    t = np.asarray(cols["time_yr"])
    return t, np.array(lats), flat.reshape(len(t), len(lats))
