#![allow(unexpected_cfgs)] // pyo3 0.22 macros test a `gil-refs` feature this crate does not have
//! Python bindings of milank (`milank._milank`; the Python API is `python/milank/__init__.py`).
//!
//! Every function takes a case as TOML text plus the path it stands for (relative
//! `[states] file` paths resolve against it), runs with the GIL released on a worker thread,
//! and polls for Ctrl-C every 50 ms: on KeyboardInterrupt it asks the run to stop
//! ([`milank::interrupt`]), waits for it (within one N-body block or spin step), and raises.

use std::path::PathBuf;
use std::time::Duration;

use numpy::PyArray1;
use pyo3::exceptions::{PyException, PyKeyboardInterrupt, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use milank::case::{Case, RunOverrides};
use milank::error::ErrorKind;
use milank::simulate::Model;

pyo3::create_exception!(
    _milank,
    MilankError,
    PyException,
    "A milank failure (physics, integration)."
);
pyo3::create_exception!(_milank, RunStopped, MilankError, "A run that stopped early (close encounter, unbound planet); `args[1]` holds the partial result.");
pyo3::create_exception!(
    _milank,
    ToleranceExceeded,
    MilankError,
    "A comparison outside its tolerances; `args[1]` holds the report."
);

fn py_err(e: milank::Error) -> PyErr {
    let m = e.to_string();
    match e.kind() {
        ErrorKind::BadInput => PyValueError::new_err(m),
        ErrorKind::Io => PyOSError::new_err(m),
        ErrorKind::Interrupted => PyKeyboardInterrupt::new_err(m),
        ErrorKind::Stopped => RunStopped::new_err(m),
        ErrorKind::Tolerance => ToleranceExceeded::new_err(m),
        ErrorKind::Failure => MilankError::new_err(m),
    }
}

/// Runs `work` on a worker thread with the GIL released, polling for signals.
fn guarded<T: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce() -> milank::Result<T> + Send + 'static,
) -> PyResult<T> {
    milank::interrupt::clear();
    let handle = std::thread::spawn(work);
    loop {
        if handle.is_finished() {
            break;
        }
        py.allow_threads(|| std::thread::sleep(Duration::from_millis(50)));
        if let Err(e) = py.check_signals() {
            milank::interrupt::request();
            let _ = handle.join();
            milank::interrupt::clear();
            return Err(e);
        }
    }
    match handle.join() {
        Ok(r) => r.map_err(py_err),
        Err(_) => Err(MilankError::new_err("the computation panicked")),
    }
}

fn load(
    toml_text: &str,
    path: &str,
    model: Option<&str>,
    years: Option<f64>,
    output_years: Option<f64>,
) -> PyResult<Case> {
    let model = match model {
        None => None,
        Some(m) => Some(Model::parse(m).ok_or_else(|| {
            PyValueError::new_err(format!(
                "model = {m:?}: not one of \"ll2\", \"rd4\", \"nbody\""
            ))
        })?),
    };
    let o = RunOverrides {
        model,
        years,
        output_years,
    };
    Case::from_str(toml_text, &PathBuf::from(path), &o).map_err(py_err)
}

/// A JSON text (a case given as a dict, dumped by Python) as TOML text.
#[pyfunction]
fn json_to_toml(json: &str) -> PyResult<String> {
    let v: toml::Value =
        serde_json::from_str(json).map_err(|e| PyValueError::new_err(format!("case dict: {e}")))?;
    toml::to_string(&v).map_err(|e| PyValueError::new_err(format!("case dict: {e}")))
}

/// Runs a case: returns (summary JSON text, {body: {column: array}}, stop message or None).
#[pyfunction]
#[pyo3(signature = (toml_text, path, model=None, years=None, output_years=None, progress=false))]
fn run<'py>(
    py: Python<'py>,
    toml_text: &str,
    path: &str,
    model: Option<&str>,
    years: Option<f64>,
    output_years: Option<f64>,
    progress: bool,
) -> PyResult<(String, Bound<'py, PyDict>, Option<String>)> {
    let case = load(toml_text, path, model, years, output_years)?;
    let (case, res) = guarded(py, move || {
        let r = case.run(progress)?;
        Ok((case, r))
    })?;
    let summary = milank::io::run_output::summary_json(&case.name, &case.path, &res);
    let bodies = PyDict::new_bound(py);
    for b in &res.bodies {
        let names = milank::io::run_output::body_columns_names(b.spin.is_some());
        let mut cols: Vec<Vec<f64>> = vec![Vec::with_capacity(b.orbit.len()); names.len()];
        for i in 0..b.orbit.len() {
            for (c, x) in milank::io::run_output::body_row(b, i)
                .into_iter()
                .enumerate()
            {
                cols[c].push(x);
            }
        }
        let d = PyDict::new_bound(py);
        for (n, c) in names.iter().zip(cols) {
            d.set_item(*n, PyArray1::from_vec_bound(py, c))?;
        }
        bodies.set_item(&b.name, d)?;
    }
    let stop = res.stop.as_ref().map(|s| s.to_error().to_string());
    Ok((summary.to_string(), bodies, stop))
}

/// The Laplace-Lagrange solution: (g arcsec/yr, s arcsec/yr, body names, eccentricity
/// amplitudes [body * mode] flat, inclination amplitudes in deg [body * mode] flat).
#[pyfunction]
#[allow(clippy::type_complexity)]
fn eigen<'py>(
    py: Python<'py>,
    toml_text: &str,
    path: &str,
) -> PyResult<(
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Vec<String>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
)> {
    let case = load(toml_text, path, None, None, None)?;
    let sys = case.prepare().map_err(py_err)?;
    let ll = milank::orbit::ll2::LaplaceLagrange::from_system(&sys).map_err(py_err)?;
    let n = ll.len();
    let mut ea = Vec::with_capacity(n * n);
    let mut ia = Vec::with_capacity(n * n);
    for b in 0..n {
        for m in 0..n {
            ea.push(ll.ecc_amplitude(b, m));
            ia.push(ll.inc_amplitude_rad(b, m).to_degrees());
        }
    }
    Ok((
        PyArray1::from_vec_bound(py, ll.g_arcsec_yr()),
        PyArray1::from_vec_bound(py, ll.s_arcsec_yr()),
        sys.bodies.iter().map(|b| b.name.clone()).collect(),
        PyArray1::from_vec_bound(py, ea),
        PyArray1::from_vec_bound(py, ia),
    ))
}

/// The `cassini` command's CSV text for body `body` at rotation periods (days).
#[pyfunction]
#[pyo3(signature = (toml_text, path, body, periods_days, approx=false))]
fn cassini_csv(
    toml_text: &str,
    path: &str,
    body: &str,
    periods_days: Vec<f64>,
    approx: bool,
) -> PyResult<String> {
    let case = load(toml_text, path, None, None, None)?;
    let sys = case.prepare().map_err(py_err)?;
    milank::app::cassini::cassini_text(&sys, body, &periods_days, approx).map_err(py_err)
}

/// The `spectrum` command's CSV text on a run directory.
#[pyfunction]
fn spectrum_csv(dir: &str, body: &str, peaks: usize) -> PyResult<String> {
    milank::system::validate_name("body", body).map_err(py_err)?;
    milank::app::spectrum::spectrum_text(std::path::Path::new(dir), body, peaks).map_err(py_err)
}

/// An obliquity-amplitude map: (amplitude_deg flat array, obliquity min, max) in
/// obliquity-major order over (periods, obliquities).
#[pyfunction]
#[pyo3(signature = (toml_text, path, body, periods_days, obliquities_deg, psi_plus_longa_deg=0.0, model=None, years=None, output_years=None))]
#[allow(clippy::too_many_arguments)]
fn obliquity_map<'py>(
    py: Python<'py>,
    toml_text: &str,
    path: &str,
    body: String,
    periods_days: Vec<f64>,
    obliquities_deg: Vec<f64>,
    psi_plus_longa_deg: f64,
    model: Option<&str>,
    years: Option<f64>,
    output_years: Option<f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let case = load(toml_text, path, model, years, output_years)?;
    let grid = milank::analysis::obliquity_map::MapGrid {
        rot_periods_days: periods_days,
        obliquities_deg,
        psi_plus_longa_deg,
    };
    let map = guarded(py, move || {
        let sys = case.prepare()?;
        milank::analysis::obliquity_map::obliquity_map(&sys, &case.run, &body, &grid)
    })?;
    Ok(PyArray1::from_vec_bound(
        py,
        map.cells.iter().map(|c| c.amplitude_deg).collect(),
    ))
}

/// Compares a case under LL2, RD4 and N-body: the report.json of `milank compare` as text.
#[pyfunction]
#[pyo3(signature = (toml_text, path, years=None, output_years=None))]
fn compare(
    py: Python<'_>,
    toml_text: &str,
    path: &str,
    years: Option<f64>,
    output_years: Option<f64>,
) -> PyResult<String> {
    let case = load(toml_text, path, None, years, output_years)?;
    let cmp = guarded(py, move || milank::app::compare::compare_case(&case, false))?;
    let figures = milank::report::compare::figures(&cmp).map_err(py_err)?;
    Ok(milank::report::compare::report_json(&cmp, &figures).to_string())
}

/// Insolation of a spin body over a run of the case (the rules of `milank insolation`: the
/// body's `flux_w_m2` or the star's `luminosity_lsun`): (times, 2-D values [time, latitude]
/// flattened). `quantity`: daily | peak | annual | caloric_summer | caloric_winter |
/// summer_energy.
#[pyfunction]
#[pyo3(signature = (toml_text, path, body, quantity, latitudes_deg, solar_longitude_deg=None, threshold_w_m2=275.0, model=None, years=None, output_years=None))]
#[allow(clippy::too_many_arguments)]
fn insolation<'py>(
    py: Python<'py>,
    toml_text: &str,
    path: &str,
    body: String,
    quantity: &str,
    latitudes_deg: Vec<f64>,
    solar_longitude_deg: Option<f64>,
    threshold_w_m2: f64,
    model: Option<&str>,
    years: Option<f64>,
    output_years: Option<f64>,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
    use milank::analysis::insolation::{field, Geometry, Quantity};
    let case = load(toml_text, path, model, years, output_years)?;
    let q = match quantity {
        "daily" => Quantity::DailyAtLongitude(
            solar_longitude_deg
                .ok_or_else(|| PyValueError::new_err("quantity \"daily\" needs solar_longitude_deg"))?
                .to_radians(),
        ),
        "peak" => Quantity::Peak,
        "annual" => Quantity::Annual,
        "caloric_summer" => Quantity::CaloricSummer,
        "caloric_winter" => Quantity::CaloricWinter,
        "summer_energy" => Quantity::SummerEnergy {
            threshold_w_m2,
            year_s: f64::NAN,
        },
        other => return Err(PyValueError::new_err(format!("quantity {other:?}: not one of daily, peak, annual, caloric_summer, caloric_winter, summer_energy"))),
    };
    if latitudes_deg.iter().any(|l| !(-90.0..=90.0).contains(l)) {
        return Err(PyValueError::new_err("latitudes must lie in [-90, 90] deg"));
    }
    let (times, values) = guarded(py, move || {
        let sys = case.prepare()?;
        let j = sys.spin_body(&body)?;
        let res = case.run_prepared(&sys, false)?;
        let b = &res.bodies[j];
        let geoms = Geometry::of_series(b).expect("a spin body");
        let fluxes: Vec<f64> = b
            .orbit
            .iter()
            .map(|o| {
                sys.flux_at_w_m2(j, o.a_au).ok_or_else(|| milank::Error::Invalid {
                    key: "insolation".into(),
                    message: "the stellar flux is unknown: give the body's flux_w_m2 or [star] luminosity_lsun".into(),
                })
            })
            .collect::<milank::Result<_>>()?;
        let q = match q {
            Quantity::SummerEnergy { threshold_w_m2, .. } => Quantity::SummerEnergy {
                threshold_w_m2,
                year_s: sys.period_yr(j) * milank::constants::DAYS_PER_YEAR * 86400.0,
            },
            other => other,
        };
        let lats: Vec<f64> = latitudes_deg.iter().map(|l| l.to_radians()).collect();
        let v = field(q, &geoms, &fluxes, &lats);
        let times: Vec<f64> = b.orbit.iter().map(|o| o.t_yr).collect();
        Ok((
            times,
            v.into_iter().flatten().map(|x| x.0).collect::<Vec<f64>>(),
        ))
    })?;
    Ok((
        PyArray1::from_vec_bound(py, times),
        PyArray1::from_vec_bound(py, values),
    ))
}

/// The `_milank` extension module.
#[pymodule]
fn _milank(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(eigen, m)?)?;
    m.add_function(wrap_pyfunction!(obliquity_map, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(insolation, m)?)?;
    m.add_function(wrap_pyfunction!(cassini_csv, m)?)?;
    m.add_function(wrap_pyfunction!(spectrum_csv, m)?)?;
    m.add_function(wrap_pyfunction!(json_to_toml, m)?)?;
    m.add("MilankError", m.py().get_type_bound::<MilankError>())?;
    m.add("RunStopped", m.py().get_type_bound::<RunStopped>())?;
    m.add(
        "ToleranceExceeded",
        m.py().get_type_bound::<ToleranceExceeded>(),
    )?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
