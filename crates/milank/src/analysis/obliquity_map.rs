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
//! the run's frame. The points of one rotation period run in lockstep, [`MAP_LANES`] per
//! batch ([`crate::spin::integrate_spin_lanes`]: the orbit sampled once per stage for all
//! of them, the step chosen by the worst lane), and the batches in parallel (rayon). An explicit `j2` in the case stays
//! fixed over the grid (otherwise J2 follows the rotation, paper Eq. 17); a forced precession
//! rate makes the map independent of the period.
//!
//! Amplitude: `max - min` of the obliquity sampled every `output_years` over the run (so
//! oscillations faster than that are under-sampled: choose output_years well below the
//! shortest precession period of interest).

use rayon::prelude::*;

use crate::analysis::cassini::{cassini_states, forcing_modes};
use crate::constants::DEG_PER_RAD;
use crate::error::{Error, Result};
use crate::integrate::Options;
use crate::orbit::ll2::LaplaceLagrange;
use crate::simulate::{spin_options, Model, OrbitSource, Reuse, RunSettings};
use crate::spin::{spin_lanes_obliquity_range, LaneRun, SpinLane, SpinState, LANE_METHOD};
use crate::system::System;
use crate::warning::Warning;

pub use crate::simulate::source::NODES_PER_PERIOD;

/// Grid points (initial obliquities at one rotation period) integrated in lockstep per
/// batch ([`crate::spin::integrate_spin_lanes`]). Kepler-62 f, 2 Myr, 10 x 50 points:
/// 20.8 CPU-s one point per batch, 6.7 with 10 lanes, 6.4 with 25, 6.2 with 50 (the step
/// set by the worst lane costs little: the points of a row share the orbit's forcing).
pub const MAP_LANES: usize = 25;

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
    /// Rotation period, days.
    pub rot_period_days: f64,
    /// Initial obliquity, deg.
    pub obliquity0_deg: f64,
    /// Smallest obliquity over the run, deg.
    pub obliquity_min_deg: f64,
    /// Largest obliquity over the run, deg.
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
    /// The mode's frequency s, arcsec/yr.
    pub s_arcsec_yr: f64,
    /// Cassini state label (2 or 4).
    pub state: u8,
    /// The state's obliquity at each period of the grid, deg (signed as in
    /// [`crate::analysis::cassini`]).
    pub theta_deg: Vec<Option<f64>>,
}

/// A computed map.
#[derive(Debug, Clone, PartialEq)]
pub struct ObliquityMap {
    /// The body mapped.
    pub body: String,
    /// The orbit model.
    pub model: Model,
    /// Length of each run, yr.
    pub years: f64,
    /// Obliquity sampling, yr.
    pub output_years: f64,
    /// The grid.
    pub grid: MapGrid,
    /// Row-major: obliquity index outer, period index inner.
    pub cells: Vec<MapCell>,
    /// Cassini states 2 and 4 of the modes in which the body's inclination amplitude is at
    /// least 10% of its largest.
    pub cassini: Vec<CassiniCurve>,
    /// The orbit model's validity warnings (the command puts the case's first).
    pub warnings: Vec<Warning>,
    /// Wall-clock seconds.
    pub run_time_s: f64,
}

fn argument(m: String) -> Error {
    Error::Argument(m)
}

/// Computes the map of body `name` of a prepared system under `settings.model` (LL2 or RD4;
/// the orbit is computed once, [`Reuse::Shared`]), over `settings.years` with samples every
/// `settings.output_years`.
pub fn obliquity_map(
    sys: &System,
    settings: &RunSettings,
    name: &str,
    grid: &MapGrid,
) -> Result<ObliquityMap> {
    let start = std::time::Instant::now();
    let j = sys.spin_body(name)?;
    check_grid(grid)?;
    crate::analysis::cassini::check_grid_periods(sys, j, &grid.rot_periods_days)?;
    if settings.model == Model::Nbody {
        return Err(argument(
            "map: the orbit model must be ll2 or rd4 (an N-body map is one N-body `run` per \
             point)"
                .into(),
        ));
    }
    let ll = LaplaceLagrange::from_system(sys)?;
    let times = settings.output_times();
    let opts = spin_options(settings.tolerance);
    let warnings = OrbitSource::validity_warnings(settings.model, sys);
    let source = OrbitSource::new(sys, settings, Reuse::Shared, &mut |_| {})?;
    if let Some(stop) = match &source {
        OrbitSource::Nbody(nb) => nb.stop.as_ref(),
        _ => None,
    } {
        return Err(stop.to_error());
    }
    let (base, _) = source.spin_start(sys, j)?;
    let job = MapJob {
        body: j,
        base,
        grid,
        // (psi + Omega)_0 is given in the orbit's frame: Omega of the body at t = 0 there.
        psi_minus_longa0_rad: grid.psi_plus_longa_deg / DEG_PER_RAD
            - source.initial_longa(sys, j)?,
        source: &source,
        times: &times,
        opts: Options {
            method: LANE_METHOD,
            ..opts
        },
    };
    let np = grid.rot_periods_days.len();
    // Batches of up to MAP_LANES initial obliquities at one rotation period.
    let batches: Vec<(usize, Vec<usize>)> = (0..np)
        .flat_map(|ip| {
            let ios: Vec<usize> = (0..grid.obliquities_deg.len()).collect();
            ios.chunks(MAP_LANES)
                .map(|c| (ip, c.to_vec()))
                .collect::<Vec<_>>()
        })
        .collect();
    let done: Vec<Result<Vec<(usize, MapCell)>>> = batches
        .par_iter()
        .map(|(ip, ios)| job.batch(*ip, ios))
        .collect();
    let mut cells: Vec<Option<MapCell>> = vec![None; np * grid.obliquities_deg.len()];
    for batch in done {
        for (k, c) in batch? {
            cells[k] = Some(c);
        }
    }
    let cells: Vec<MapCell> = cells
        .into_iter()
        .map(|c| c.expect("every grid point is in one batch"))
        .collect();
    let cassini = cassini_curves(sys, j, &ll, &base, &grid.rot_periods_days)?;
    Ok(ObliquityMap {
        body: name.to_string(),
        model: settings.model,
        years: settings.years,
        output_years: settings.output_years,
        grid: grid.clone(),
        cells,
        cassini,
        warnings,
        run_time_s: start.elapsed().as_secs_f64(),
    })
}

/// What every batch of a map shares: the body, its spin parameters, the grid, the orbit
/// and the output times.
struct MapJob<'a> {
    body: usize,
    base: crate::spin::SpinParams,
    grid: &'a MapGrid,
    psi_minus_longa0_rad: f64,
    source: &'a OrbitSource,
    times: &'a [f64],
    opts: Options,
}

impl MapJob<'_> {
    /// The cells (with their row-major index) of the initial obliquities `ios` at rotation
    /// period index `ip`, run as lanes of one solver.
    fn batch(&self, ip: usize, ios: &[usize]) -> Result<Vec<(usize, MapCell)>> {
        let grid = self.grid;
        let np = grid.rot_periods_days.len();
        let p = grid.rot_periods_days[ip];
        let lanes: Vec<SpinLane> = ios
            .iter()
            .map(|&io| {
                let mut par = self.base;
                par.physics = par.physics.with_rot_period(p);
                let eps0 = grid.obliquities_deg[io] / DEG_PER_RAD;
                par.obliquity0_rad = eps0;
                SpinLane {
                    params: par,
                    init: SpinState::from_angles(eps0, self.psi_minus_longa0_rad),
                }
            })
            .collect();
        let mut hist = self.source.shared_history()?;
        let run = LaneRun {
            body: self.body,
            lanes: &lanes,
            t0_yr: 0.0,
            t_out_yr: self.times,
            opts: self.opts,
        };
        let ranges = spin_lanes_obliquity_range(hist.as_mut(), run)?;
        Ok(ios
            .iter()
            .zip(&ranges)
            .map(|(&io, &r)| (io * np + ip, cell(p, grid.obliquities_deg[io], r)))
            .collect())
    }
}

/// The cell of one point from its smallest and largest obliquity (rad).
fn cell(rot_period_days: f64, obliquity0_deg: f64, (lo, hi): (f64, f64)) -> MapCell {
    MapCell {
        rot_period_days,
        obliquity0_deg,
        obliquity_min_deg: lo * DEG_PER_RAD,
        obliquity_max_deg: hi * DEG_PER_RAD,
        amplitude_deg: (hi - lo) * DEG_PER_RAD,
    }
}

fn check_grid(grid: &MapGrid) -> Result<()> {
    if grid.rot_periods_days.is_empty() || grid.obliquities_deg.is_empty() {
        return Err(argument("the map grid is empty".into()));
    }
    if let Some(p) = grid
        .rot_periods_days
        .iter()
        .find(|p| !(p.is_finite() && **p > 0.0))
    {
        return Err(argument(format!("rotation period {p} d: must be > 0")));
    }
    if let Some(o) = grid
        .obliquities_deg
        .iter()
        .find(|o| !(o.is_finite() && (0.0..=180.0).contains(*o)))
    {
        return Err(argument(format!(
            "initial obliquity {o} deg: must be in [0, 180]"
        )));
    }
    if !grid.psi_plus_longa_deg.is_finite() {
        return Err(argument("the initial psi + Omega must be finite".into()));
    }
    Ok(())
}

/// Cassini states 2 and 4 of body `j`'s main inclination modes (amplitude at least 10% of its
/// largest) at each period, from the natural precession constant at the body's initial a, e
/// with `base`'s spin physics at that period.
pub fn cassini_curves(
    sys: &System,
    j: usize,
    ll: &LaplaceLagrange,
    base: &crate::spin::SpinParams,
    periods: &[f64],
) -> Result<Vec<CassiniCurve>> {
    let el = &sys.bodies[j].elements;
    let mut cassini = Vec::new();
    for fm in forcing_modes(ll, j, 0.1) {
        for state in [2u8, 4] {
            let mut theta = Vec::with_capacity(periods.len());
            for &p in periods {
                let mut par = *base;
                par.physics = par.physics.with_rot_period(p).natural();
                let alpha = par.precession_constant_rad_yr(el.a_au, el.e);
                let st = cassini_states(alpha, fm.s_rad_yr, fm.inc_rad)?;
                theta.push(
                    st.iter()
                        .find(|c| c.label == state)
                        .map(|c| c.theta_rad * DEG_PER_RAD),
                );
            }
            cassini.push(CassiniCurve {
                mode: fm.mode + 1,
                s_arcsec_yr: crate::constants::rad_yr_to_arcsec_yr(fm.s_rad_yr),
                state,
                theta_deg: theta,
            });
        }
    }
    Ok(cassini)
}

impl ObliquityMap {
    /// The cell at period index `ip`, obliquity index `io`.
    pub fn cell(&self, ip: usize, io: usize) -> &MapCell {
        &self.cells[io * self.grid.rot_periods_days.len() + ip]
    }
}
