//! Obliquity-amplitude maps: the amplitude (max - min) of a body's obliquity oscillation over a
//! grid of rotation periods and initial obliquities, at a fixed initial `psi + Omega`: the
//! seed paper's Figs. 5, 6 and 10 (Kepler-62 f), with the Cassini state 2 (and 4) curves of
//! each inclination mode for comparison (paper Sect. 5.2, Eq. 28).
//!
//! # Method
//! The orbit is computed once and shared by every grid point: Laplace-Lagrange (explicit in
//! time; each point clones it) or the 4th-order model, run once and stored as nodes every
//! 1/[`NODES_PER_PERIOD`] of the fastest inclination or eccentricity mode of the body's
//! Laplace-Lagrange solution and interpolated by cubic Hermite polynomials with the model's
//! own derivatives ([`crate::orbit::sampled`]; relative error ~ (2 pi / n)^4 / 384 = 6.5e-7
//! of the orbit variables at n = 50). Each grid point integrates the spin equations
//! (paper Eqs. 13-15) from the body's spin settings with `rot_period_days` and the initial
//! obliquity replaced, and `psi = (psi + Omega)_0 - Omega_0` with Omega the body's node in
//! the run's frame; the points run in parallel (rayon). An explicit `j2` in the case stays
//! fixed over the grid (otherwise J2 follows the rotation, paper Eq. 17); a forced precession
//! rate makes the map independent of the period.
//!
//! Amplitude: `max - min` of the obliquity sampled every `output_years` over the run (so
//! oscillations faster than that are under-sampled: choose output_years well below the
//! shortest precession period of interest).

use rayon::prelude::*;

use crate::analysis::cassini::cassini_states;
use crate::config::{Case, Model, System};
use crate::constants::DEG_PER_RAD;
use crate::error::{Error, Result};
use crate::orbit::history::OrbitHistory;
use crate::orbit::ll2::LaplaceLagrange;
use crate::orbit::sampled::SampledHistory;
use crate::run::{output_times, spin_options, spin_setup};
use crate::spin::{integrate_spin, SpinState};

/// Stored 4th-order orbit: nodes per period of the fastest mode of the body.
pub const NODES_PER_PERIOD: f64 = 50.0;

/// The grid of a map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapGrid {
    /// Rotation periods, days (> 0).
    pub rot_periods_days: Vec<f64>,
    /// Initial obliquities, deg, in [0, 180].
    pub obliquities_deg: Vec<f64>,
    /// Initial `psi + Omega`, deg, with Omega the body's node in the run's frame (the
    /// invariable plane by default, as the paper: its Figs. 5 and 10 use 0, Fig. 6 uses 180).
    /// A case's `psi_plus_longa_deg` is measured in the input frame instead; the two agree
    /// when `plane = "input"`.
    pub psi_plus_longa_deg: f64,
}

/// One grid point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapCell {
    pub rot_period_days: f64,
    pub obliquity0_deg: f64,
    pub obliquity_min_deg: f64,
    pub obliquity_max_deg: f64,
    /// `max - min`, deg.
    pub amplitude_deg: f64,
}

/// A Cassini-state curve: the state's obliquity at each rotation period of the grid (None
/// where the state does not exist), for one inclination mode.
#[derive(Debug, Clone, PartialEq)]
pub struct CassiniCurve {
    /// Mode number (milank's numbering: mode i dominated by body i).
    pub mode: usize,
    pub s_arcsec_yr: f64,
    /// Cassini state label (2 or 4).
    pub state: u8,
    pub theta_deg: Vec<Option<f64>>,
}

/// A computed map.
#[derive(Debug, Clone, PartialEq)]
pub struct ObliquityMap {
    pub body: String,
    pub model: Model,
    pub years: f64,
    pub output_years: f64,
    pub grid: MapGrid,
    /// Row-major: obliquity index outer, period index inner.
    pub cells: Vec<MapCell>,
    /// Cassini states 2 and 4 of the modes in which the body's inclination amplitude is at
    /// least 10% of its largest.
    pub cassini: Vec<CassiniCurve>,
    /// The case's warnings and the orbit model's validity warnings (as `run` gives them).
    pub warnings: Vec<String>,
    pub run_time_s: f64,
}

fn usage(m: String) -> Error {
    Error::Usage(m)
}

/// Computes the map of body `name` of a prepared case under `case.run.model` (ll2 or rd4),
/// over `case.run.years` with samples every `case.run.output_years`.
pub fn obliquity_map(
    case: &Case,
    sys: &System,
    name: &str,
    grid: &MapGrid,
) -> Result<ObliquityMap> {
    let start = std::time::Instant::now();
    let j = sys.spin_body(name)?;
    if grid.rot_periods_days.is_empty() || grid.obliquities_deg.is_empty() {
        return Err(usage("the map grid is empty".into()));
    }
    if let Some(p) = grid
        .rot_periods_days
        .iter()
        .find(|p| !(p.is_finite() && **p > 0.0))
    {
        return Err(usage(format!("rotation period {p} d: must be > 0")));
    }
    if let Some(o) = grid
        .obliquities_deg
        .iter()
        .find(|o| !(o.is_finite() && (0.0..=180.0).contains(*o)))
    {
        return Err(usage(format!(
            "initial obliquity {o} deg: must be in [0, 180]"
        )));
    }
    if !grid.psi_plus_longa_deg.is_finite() {
        return Err(usage("--psi-plus-longa must be finite".into()));
    }
    let (base, _) = spin_setup(sys, j)?;
    let ll = LaplaceLagrange::from_system(sys)?;
    let times = output_times(case.run.years, case.run.output_years);
    let opts = spin_options(case.run.tolerance);
    let longa0 = sys.bodies[j].elements.longa;
    enum Orbit {
        Ll2(Box<LaplaceLagrange>),
        Sampled(SampledHistory),
    }
    let mut warnings = case.warnings.clone();
    let validity = crate::orbit::rd4::validity_warnings(sys);
    match case.run.model {
        Model::Ll2 => warnings.extend(
            validity
                .into_iter()
                .filter(|w| w.contains("mean-motion resonance")),
        ),
        _ => warnings.extend(validity),
    }
    let orbit = match case.run.model {
        Model::Ll2 => Orbit::Ll2(Box::new(ll.clone())),
        Model::Rd4 => {
            let fastest = ll
                .ecc
                .freq_rad_yr
                .iter()
                .chain(&ll.inc.freq_rad_yr)
                .fold(0.0f64, |m, w| m.max(w.abs()));
            let period = std::f64::consts::TAU / fastest.max(1e-30);
            let dt = (period / NODES_PER_PERIOD).min(case.run.output_years);
            Orbit::Sampled(SampledHistory::from_rd4(
                sys,
                case.run.years,
                dt,
                case.run.tolerance,
            )?)
        }
        Model::Nbody => {
            return Err(usage(
                "map: the orbit model must be ll2 or rd4 (an N-body run per map is `milank \
                 run` per point; use --model rd4 or ll2)"
                    .into(),
            ))
        }
    };
    let points: Vec<(f64, f64)> = grid
        .obliquities_deg
        .iter()
        .flat_map(|&o| grid.rot_periods_days.iter().map(move |&p| (p, o)))
        .collect();
    let psi_plus = grid.psi_plus_longa_deg / DEG_PER_RAD;
    let cells: Vec<Result<MapCell>> = points
        .par_iter()
        .map(|&(p, o)| {
            let mut par = base;
            par.rot_period_days = p;
            let eps0 = o / DEG_PER_RAD;
            if par.forced_precession_ref_obliquity_rad.is_some() {
                par.forced_precession_ref_obliquity_rad = Some(eps0);
            }
            let init = SpinState::from_angles(eps0, psi_plus - longa0);
            let mut hist: Box<dyn OrbitHistory> = match &orbit {
                Orbit::Ll2(l) => Box::new(l.as_ref().clone()),
                Orbit::Sampled(s) => Box::new(s.clone()),
            };
            let s = integrate_spin(hist.as_mut(), j, &par, init, 0.0, &times, opts)?;
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for x in &s {
                lo = lo.min(x.obliquity_rad);
                hi = hi.max(x.obliquity_rad);
            }
            Ok(MapCell {
                rot_period_days: p,
                obliquity0_deg: o,
                obliquity_min_deg: lo * DEG_PER_RAD,
                obliquity_max_deg: hi * DEG_PER_RAD,
                amplitude_deg: (hi - lo) * DEG_PER_RAD,
            })
        })
        .collect();
    let cells = cells.into_iter().collect::<Result<Vec<_>>>()?;

    // Cassini states 2 and 4 of the body's main inclination modes.
    let el = &sys.bodies[j].elements;
    let amps: Vec<f64> = (0..ll.len()).map(|m| ll.inc_amplitude_rad(j, m)).collect();
    let amax = amps.iter().cloned().fold(0.0, f64::max);
    let mut cassini = Vec::new();
    for m in 0..ll.len() {
        let s = ll.inc.freq_rad_yr[m];
        if amps[m] < 0.1 * amax || crate::constants::rad_yr_to_arcsec_yr(s).abs() < 1e-6 {
            continue;
        }
        for state in [2u8, 4] {
            let mut theta = Vec::with_capacity(grid.rot_periods_days.len());
            for &p in &grid.rot_periods_days {
                let mut par = base;
                par.rot_period_days = p;
                par.forced_precession_arcsec_yr = None;
                let alpha = par.precession_constant_rad_yr(el.a_au, el.e);
                let st = cassini_states(alpha, s, amps[m])?;
                theta.push(
                    st.iter()
                        .find(|c| c.label == state)
                        .map(|c| c.theta_rad * DEG_PER_RAD),
                );
            }
            cassini.push(CassiniCurve {
                mode: m + 1,
                s_arcsec_yr: crate::constants::rad_yr_to_arcsec_yr(s),
                state,
                theta_deg: theta,
            });
        }
    }
    Ok(ObliquityMap {
        body: name.to_string(),
        model: case.run.model,
        years: case.run.years,
        output_years: case.run.output_years,
        grid: grid.clone(),
        cells,
        cassini,
        warnings,
        run_time_s: start.elapsed().as_secs_f64(),
    })
}

impl ObliquityMap {
    /// The cell at period index `ip`, obliquity index `io`.
    pub fn cell(&self, ip: usize, io: usize) -> &MapCell {
        &self.cells[io * self.grid.rot_periods_days.len() + ip]
    }

    /// CSV `rot_period_days,obliquity0_deg,obliquity_min_deg,obliquity_max_deg,amplitude_deg`.
    pub fn csv(&self) -> String {
        use crate::io::fmt_f64;
        let mut s = String::from(
            "rot_period_days,obliquity0_deg,obliquity_min_deg,obliquity_max_deg,amplitude_deg\n",
        );
        for c in &self.cells {
            s.push_str(&format!(
                "{},{},{},{},{}\n",
                fmt_f64(c.rot_period_days),
                fmt_f64(c.obliquity0_deg),
                fmt_f64(c.obliquity_min_deg),
                fmt_f64(c.obliquity_max_deg),
                fmt_f64(c.amplitude_deg)
            ));
        }
        s
    }

    /// The CSV of the Cassini curves: `rot_period_days,mode,s_arcsec_yr,state,theta_deg`.
    pub fn cassini_csv(&self) -> String {
        use crate::io::fmt_f64;
        let mut s = String::from("rot_period_days,mode,s_arcsec_yr,state,theta_deg\n");
        for c in &self.cassini {
            for (p, t) in self.grid.rot_periods_days.iter().zip(&c.theta_deg) {
                if let Some(t) = t {
                    s.push_str(&format!(
                        "{},{},{},{},{}\n",
                        fmt_f64(*p),
                        c.mode,
                        fmt_f64(c.s_arcsec_yr),
                        c.state,
                        fmt_f64(*t)
                    ));
                }
            }
        }
        s
    }
}

/// Writes `dir/map.csv`, `dir/cassini.csv`, `dir/map.svg` and `dir/map.json` (atomically:
/// the directory appears complete or not at all). Returns the directory.
pub fn write_map(
    dir: &std::path::Path,
    case: &Case,
    map: &ObliquityMap,
) -> Result<std::path::PathBuf> {
    let out = crate::io::OutputDir::create(dir)?;
    out.write("map.csv", map.csv().as_bytes())?;
    out.write("cassini.csv", map.cassini_csv().as_bytes())?;
    out.write("map.svg", crate::report::map::render_map(map)?.as_bytes())?;
    let (mut best, mut worst) = (map.cells[0], map.cells[0]);
    for c in &map.cells {
        if c.amplitude_deg > best.amplitude_deg {
            best = *c;
        }
        if c.amplitude_deg < worst.amplitude_deg {
            worst = *c;
        }
    }
    let cell = |c: &MapCell| {
        serde_json::json!({
            "rot_period_days": c.rot_period_days,
            "obliquity0_deg": c.obliquity0_deg,
            "amplitude_deg": c.amplitude_deg,
            "obliquity_min_deg": c.obliquity_min_deg,
            "obliquity_max_deg": c.obliquity_max_deg,
        })
    };
    let v = serde_json::json!({
        "case": case.name,
        "case_file": case.path.display().to_string(),
        "body": map.body,
        "model": map.model.as_str(),
        "years": map.years,
        "output_years": map.output_years,
        "psi_plus_longa_deg": map.grid.psi_plus_longa_deg,
        "rot_periods_days": map.grid.rot_periods_days,
        "obliquities_deg": map.grid.obliquities_deg,
        "points": map.cells.len(),
        "largest_amplitude": cell(&best),
        "smallest_amplitude": cell(&worst),
        "cassini_modes": map.cassini.iter().map(|c| serde_json::json!({
            "mode": c.mode, "s_arcsec_yr": c.s_arcsec_yr, "state": c.state,
        })).collect::<Vec<_>>(),
        "warnings": map.warnings,
        "run_time_s": map.run_time_s,
        "milank_version": env!("CARGO_PKG_VERSION"),
    });
    out.write(
        "map.json",
        (serde_json::to_string_pretty(&v).expect("json") + "\n").as_bytes(),
    )?;
    out.commit()
}
