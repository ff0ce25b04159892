//! The N-body model of a run: the simulation built from a prepared system, integrated and
//! filtered into mean orbits ([`crate::nbody::NBodyHistory`]), with its diagnostics.
//!
//! The step comes from [`NbodySettings::dt_yr`](super::NbodySettings::dt_yr) (the one place
//! its default is made), the map from [`NbodySettings::map`](super::NbodySettings::map), the
//! averaging block from `filter_years` or [`default_block_yr`].

use crate::constants::DAYS_PER_YEAR;
use crate::elements::{spin_angles, spin_vector, Elements};
use crate::error::{Error, Result};
use crate::nbody::lanes::LaneIsa;
use crate::nbody::{default_block_yr, NBodyHistory, NbodyMap, Simulation, WhOptions};
use crate::orbit::ll2::LaplaceLagrange;
use crate::spin::{SpinParams, SpinState};
use crate::system::System;
use crate::warning::Warning;

use super::settings::{NbodyOutput, RunSettings};
use super::{OrbitRow, Stop};

/// What an N-body run measured about itself (recorded in `summary.json`).
#[derive(Debug, Clone, PartialEq)]
pub struct NbodyDiagnostics {
    /// Largest relative energy error over the run (GR potential included).
    pub energy_rel_error_max: f64,
    /// The averaging block, yr.
    pub filter_years: f64,
    /// Steps taken (forward and backward).
    pub steps: u64,
    /// The step, days.
    pub dt_days: f64,
    /// The map that ran.
    pub map: NbodyMap,
    /// The instruction set of the SIMD lanes, for [`NbodyMap::DemocraticLanes`].
    pub lane_kernels: Option<LaneIsa>,
}

/// A finished N-body run.
pub struct NbodyRun {
    /// The filtered mean orbits (time from the start, invariable plane of the simulation).
    pub history: NBodyHistory,
    /// Orbit rows per body at the usable output times (filtered or osculating).
    pub orbit: Vec<Vec<OrbitRow>>,
    /// Diagnostics.
    pub diagnostics: NbodyDiagnostics,
    /// Why it stopped early, if it did.
    pub stop: Option<Stop>,
    /// Rotation from the run's frame to the simulation's invariable plane.
    pub rotation: crate::elements::Rotation,
    /// Warnings about the set-up (a step too large for the innermost orbit).
    pub warnings: Vec<Warning>,
    t_last_yr: f64,
    direction: f64,
}

/// Builds the N-body simulation of a prepared system: from its barycentric states when it
/// has them, else from its elements read as `settings.nbody.elements` says.
pub fn build_simulation(sys: &System, settings: &RunSettings) -> Result<Simulation> {
    build_simulation_with_star_tide(sys, settings, None)
}

/// [`build_simulation`] with the constant-time-lag tide raised on the star by every planet
/// (`crate::nbody::tides`, REBOUNDx's `tides_constant_time_lag`, the star's spin held
/// fixed), when `star_tide` is given.
pub fn build_simulation_with_star_tide(
    sys: &System,
    settings: &RunSettings,
    star_tide: Option<crate::nbody::tides::CtlTide>,
) -> Result<Simulation> {
    let nb = &settings.nbody;
    if let Some(max) = nb.map.max_planets() {
        if sys.bodies.len() > max {
            return Err(Error::Invalid {
                key: "run.nbody_map".into(),
                message: format!(
                    "\"{}\" holds at most {max} planets; this case has {} (use \"democratic\" or \"jacobi\")",
                    nb.map.as_str(),
                    sys.bodies.len()
                ),
            });
        }
    }
    let mut opts = WhOptions::new(nb.dt_yr(sys)).with_map(nb.map);
    opts.gr = sys.bodies.iter().map(|b| b.gr).collect();
    if let Some(t) = star_tide {
        opts = opts.with_tide(0, t);
    }
    let names: Vec<&str> = std::iter::once("star")
        .chain(sys.bodies.iter().map(|b| b.name.as_str()))
        .collect();
    let mut sim = match (sys.star_state, sys.bodies.iter().all(|b| b.state.is_some())) {
        (Some((rs, vs)), true) => {
            let mut m = vec![sys.star_mass_msun];
            let mut pos = vec![rs];
            let mut vel = vec![vs];
            for b in &sys.bodies {
                let (r, v) = b.state.expect("checked above");
                m.push(b.mass_msun);
                pos.push(r);
                vel.push(v);
            }
            Simulation::from_barycentric(&m, &pos, &vel, opts)?
        }
        _ => {
            let planets: Vec<(f64, Elements)> = sys
                .bodies
                .iter()
                .map(|b| (b.mass_msun, b.elements))
                .collect();
            Simulation::from_elements(sys.star_mass_msun, &planets, nb.elements, opts)?
        }
    };
    sim.set_names(&names)?;
    Ok(sim)
}

impl NbodyRun {
    /// Runs the N-body model of `sys` for `settings.years`, recording at `times`.
    pub fn run(
        sys: &System,
        settings: &RunSettings,
        times: &[f64],
        progress: &mut dyn FnMut(f64),
    ) -> Result<NbodyRun> {
        NbodyRun::run_with_star_tide(sys, settings, times, None, progress)
    }

    /// [`NbodyRun::run`] with the star's tide as a force ([`build_simulation_with_star_tide`]).
    pub fn run_with_star_tide(
        sys: &System,
        settings: &RunSettings,
        times: &[f64],
        star_tide: Option<crate::nbody::tides::CtlTide>,
        progress: &mut dyn FnMut(f64),
    ) -> Result<NbodyRun> {
        let sim = build_simulation_with_star_tide(sys, settings, star_tide)?;
        let dt = sim.dt_yr();
        let periods: Vec<f64> = (0..sys.bodies.len()).map(|i| period_yr(sys, i)).collect();
        let warnings = step_warning(sys, settings).into_iter().collect();
        let block = match settings.nbody.filter_years {
            Some(b) => b,
            None => {
                let fastest = LaplaceLagrange::from_system(sys)?.fastest_rate_rad_yr();
                default_block_yr(&periods, std::f64::consts::TAU / fastest)
            }
        };
        let (hist, info) = NBodyHistory::run(sim, settings.years, block, times, true, progress)?;
        let direction = settings.years.signum();
        let stop = match info.stop {
            None => None,
            Some(e) => Some(Stop::from_error(e)?),
        };
        let usable = if hist.len() < MIN_NODES {
            Vec::new()
        } else {
            usable_times(times, direction, info.t_last_yr)
        };
        let orbit = filtered_or_osculating(&hist, &info.osculating, &usable, settings, sys)?;
        Ok(NbodyRun {
            orbit,
            diagnostics: NbodyDiagnostics {
                energy_rel_error_max: info.energy_rel_error_max,
                filter_years: hist.block_yr(),
                steps: info.steps,
                dt_days: dt * DAYS_PER_YEAR,
                map: settings.nbody.map,
                lane_kernels: settings
                    .nbody
                    .map
                    .vectorized()
                    .then(crate::nbody::lanes::kernels_for_cpu),
            },
            stop,
            rotation: info.rotation,
            warnings,
            t_last_yr: info.t_last_yr,
            direction,
            history: hist,
        })
    }

    /// The output times up to the last filtered time (all of them unless the run stopped).
    pub fn usable_times(&self, times: &[f64]) -> Vec<f64> {
        if self.history.len() < MIN_NODES {
            return Vec::new();
        }
        usable_times(times, self.direction, self.t_last_yr)
    }

    /// Spin parameters and state of body `j` in the simulation's frame: the spin axis is
    /// fixed in space, so it is taken from the run's frame into the simulation's invariable
    /// plane and measured against the mean orbit at t = 0 (a forced rate that scales with
    /// cos(eps) takes that obliquity as its reference).
    pub fn spin_start(
        &self,
        sys: &System,
        j: usize,
        mut p: SpinParams,
    ) -> Result<(SpinParams, SpinState)> {
        let sp = sys.bodies[j].spin.as_ref().ok_or_else(|| Error::NoSpin {
            name: sys.bodies[j].name.clone(),
        })?;
        let el = &sys.bodies[j].elements;
        let s_vec = spin_vector(sp.obliquity, sp.psi, el.inc, el.longa);
        let s_new = self.rotation.apply(s_vec);
        let o0 = self.history.sample_at(j, 0.0)?;
        let (obl, psi) = spin_angles(s_new, o0.inc(), o0.longa());
        p.obliquity0_rad = obl;
        Ok((p, SpinState::from_angles(obl, psi)))
    }
}

/// [`Warning::LargeTimeStep`] when the step of `settings` exceeds a tenth of the innermost
/// orbital period of `sys`.
pub fn step_warning(sys: &System, settings: &RunSettings) -> Option<Warning> {
    let dt = settings.nbody.dt_yr(sys);
    let p0 = period_yr(sys, 0);
    (dt.abs() > p0 / 10.0).then(|| Warning::LargeTimeStep {
        dt_days: dt * DAYS_PER_YEAR,
        period_days: p0 * DAYS_PER_YEAR,
        body: sys.bodies[0].name.clone(),
    })
}

fn period_yr(sys: &System, i: usize) -> f64 {
    let b = &sys.bodies[i];
    std::f64::consts::TAU
        / crate::orbit::ll2::mean_motion_rad_yr(sys.star_mass_msun, b.mass_msun, b.elements.a_au)
}

/// Fewest filtered nodes that can be interpolated (a run that stopped before has no rows).
const MIN_NODES: usize = 6;

fn usable_times(times: &[f64], dir: f64, t_last: f64) -> Vec<f64> {
    times
        .iter()
        .copied()
        .filter(|t| (t - t_last) * dir <= 1e-9 * t_last.abs().max(1.0))
        .collect()
}

/// The rows of every body at `usable` times: filtered mean elements interpolated there, or
/// the osculating elements recorded at the step nearest each.
fn filtered_or_osculating(
    hist: &NBodyHistory,
    osculating: &[(f64, Vec<[f64; 5]>)],
    usable: &[f64],
    settings: &RunSettings,
    sys: &System,
) -> Result<Vec<Vec<OrbitRow>>> {
    let nb = sys.bodies.len();
    if settings.nbody.output == NbodyOutput::Filtered {
        return super::sample_rows(nb, usable, |j, t| hist.sample_at(j, t));
    }
    let mut orbit: Vec<Vec<OrbitRow>> = crate::memory::reserved_series(nb, usable.len())?;
    for (t, els) in osculating.iter().take(usable.len()) {
        for (j, o) in orbit.iter_mut().enumerate() {
            let el = els[j];
            o.push(OrbitRow {
                t_yr: *t,
                a_au: el[0],
                hkpq: [el[1], el[2], el[3], el[4]],
            });
        }
    }
    Ok(orbit)
}
