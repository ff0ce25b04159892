//! [`OrbitSource`]: the one place that dispatches on the orbit model. `run`, `map` and
//! `compare` (and any later command) obtain their orbits here, whatever the model:
//!
//! | variant | model | what it holds | cost |
//! | --- | --- | --- | --- |
//! | [`OrbitSource::Ll2`] | 2nd-order Laplace-Lagrange | the eigen-solution, explicit in t | none |
//! | [`OrbitSource::Rd4`] | 4th-order secular, live | a Dormand-Prince run advanced on demand | one integration per history |
//! | [`OrbitSource::StoredRd4`] | 4th-order secular, stored | Hermite nodes every 1/50 of the fastest mode | one integration, shared by threads |
//! | [`OrbitSource::Nbody`] | Wisdom-Holman N-body | the filtered mean orbits of a finished run | one N-body run |
//! | [`OrbitSource::TidalRd4`] | 4th-order secular with tides, live | the tidal RD4 run ([`crate::orbit::rd4_tidal`]) advanced on demand | one integration per history |
//!
//! Every variant hands out fresh [`OrbitHistory`] values for the spin solver
//! ([`OrbitSource::history`]), the initial spin state of a body in its own frame
//! ([`OrbitSource::spin_start`]), and the orbit rows of the run ([`OrbitSource::rows`]).

use crate::error::{Error, Result};
use crate::orbit::ll2::LaplaceLagrange;
use crate::orbit::rd4::Rd4History;
use crate::orbit::rd4_tidal::{LagModel, PlanetTide, TidalOrbitSpec, TidalRd4History, TideParams};
use crate::orbit::sampled::SampledHistory;
use crate::orbit::OrbitHistory;
use crate::spin::{SpinParams, SpinState};
use crate::system::{secular_validity_warnings, System};
use crate::warning::{Concerns, Warning};

use super::nbody::NbodyRun;
use super::settings::{Model, RunSettings};
use super::{spin_params, OrbitRow, SystemTides};
use crate::constants::DAYS_PER_YEAR;
use crate::tides::evolve::TideModel;

/// Nodes per period of the fastest secular mode for a stored RD4 orbit (Hermite error
/// `(2 pi / n)^4 / 384` = 6.5e-7 relative at n = 50, [`crate::orbit::sampled`]).
pub const NODES_PER_PERIOD: f64 = 50.0;

/// The orbits of a run, under one model.
pub enum OrbitSource {
    /// The Laplace-Lagrange solution.
    Ll2(Box<LaplaceLagrange>),
    /// The 4th-order model integrated on demand; one recording integration drives the first
    /// spin and yields the orbit rows (further histories re-run the deterministic model).
    Rd4(Box<Rd4Source>),
    /// The 4th-order model run once and stored (for many spin runs on one orbit).
    StoredRd4(SampledHistory),
    /// A finished N-body run.
    Nbody(Box<NbodyRun>),
    /// The 4th-order model with the tides of a run ([`OrbitSource::tidal_rd4`]), integrated
    /// on demand as [`OrbitSource::Rd4`] is.
    TidalRd4(Box<TidalRd4Source>),
}

/// The live tidal RD4 orbit of a run.
pub struct TidalRd4Source {
    system: System,
    spec: TidalOrbitSpec,
    years: f64,
    tolerance: f64,
    /// The integration that records the orbit rows at the output times.
    recorder: TidalRd4History,
}

/// The checks of a run's tides: each planet a spin body; several planets, or the star's
/// tide, only under RD4 (the tidal RD4 orbit).
pub(super) fn check_tides(sys: &System, settings: &RunSettings, t: &SystemTides) -> Result<()> {
    for p in &t.planets {
        if sys.bodies.get(p.body).is_none_or(|b| b.spin.is_none()) {
            return Err(Error::Usage(format!(
                "run_with_tides: body index {} has no spin (the tide acts on a spin)",
                p.body
            )));
        }
    }
    if settings.model == Model::Nbody && t.star.is_some() {
        // The star's tide acts on the N-body orbit as a force (`nbody_star_tide`).
        nbody_star_tide(t)?;
    }
    let star_refused = t.star.is_some() && settings.model != Model::Nbody;
    if settings.model != Model::Rd4
        && (t.planets.iter().filter(|p| p.tide.k2 > 0.0).count() > 1 || star_refused)
    {
        let what = if star_refused {
            "the star's tide ([star.tides])"
        } else {
            "tides on several planets"
        };
        return Err(Error::Invalid {
            key: "run.model".into(),
            message: format!(
                "{what} act on the orbits, which only model = \"rd4\" evolves under tides \
                 (the tidal RD4 orbit); under \"{}\" one planet's tide acts on its spin only",
                settings.model.as_str()
            ),
        });
    }
    Ok(())
}

/// The star's tide of an N-body run as the N-body force (`crate::nbody::tides::CtlTide`,
/// REBOUNDx's `tides_constant_time_lag`): constant time lag only (the force is Hut's), the
/// star's spin held fixed at its initial rate along the pole of the run's reference plane
/// (`[star.tides] obliquity_deg` must be 0). The star's angular momentum is large, so its
/// spin changes little while it drains the orbit's; the planets' own tides still act on
/// their spins only (their orbital effect is held to `MAX_TIDAL_ORBIT_CHANGE`).
pub(super) fn nbody_star_tide(t: &SystemTides) -> Result<crate::nbody::tides::CtlTide> {
    let star = t.star.ok_or_else(|| Error::Usage("no star tide".into()))?;
    let refuse = |key: &str, message: &str| Error::Invalid {
        key: key.into(),
        message: message.into(),
    };
    let ctl = t
        .planets
        .first()
        .is_some_and(|p| matches!(p.tide.model, TideModel::Ctl { .. }));
    if !ctl {
        return Err(refuse(
            "tides.model",
            "under model = \"nbody\" the star's tide is the constant-time-lag force \
             (REBOUNDx's tides_constant_time_lag): use model = \"ctl\", or run = \"rd4\"",
        ));
    }
    if star.obliquity_rad != 0.0 {
        return Err(refuse(
            "star.tides.obliquity_deg",
            "under model = \"nbody\" the star's spin is along the reference plane's pole: \
             must be 0",
        ));
    }
    Ok(crate::nbody::tides::CtlTide::new(
        star.radius_au,
        star.k2,
        star.lag,
        [0.0, 0.0, star.rot_rate_rad_yr],
    ))
}

/// The tidal orbit of `sys` under `tides`: each planet's tide with its spin from
/// `[body.spin]` (rotation period, obliquity, `C/MR^2 = rad_gyra^2`) and its radius; the
/// lag model from the planets' (one model for all). Errors: a planet without a radius or a
/// spin, mixed models.
pub fn tidal_orbit_spec(sys: &System, tides: &SystemTides) -> Result<TidalOrbitSpec> {
    let mut lag = None;
    let mut planets = Vec::with_capacity(tides.planets.len());
    for t in &tides.planets {
        let b = &sys.bodies[t.body];
        let (p, _) = spin_params(sys, t.body)?;
        let (this, planet_lag) = match t.tide.model {
            TideModel::Cpl { q, equilibrium } => (LagModel::Cpl(equilibrium), q.planet),
            TideModel::Ctl { tau_yr } => (LagModel::Ctl, tau_yr.planet),
        };
        if lag.is_some_and(|l| l != this) {
            return Err(Error::Usage(format!(
                "tides of body \"{}\": every tide of a run has the same model",
                b.name
            )));
        }
        lag = Some(this);
        planets.push(PlanetTide {
            body: t.body,
            params: TideParams {
                radius_au: p.radius_au,
                k2: t.tide.k2,
                lag: planet_lag,
                rad_gyra: p.physics.moi.sqrt(),
                rot_rate_rad_yr: std::f64::consts::TAU / p.physics.rot_period_days * DAYS_PER_YEAR,
                obliquity_rad: p.obliquity0_rad,
            },
            max_lock_diff: t.tide.max_lock_diff,
            force_eq_spin: t.tide.force_eq_spin,
        });
    }
    let lag = lag.ok_or_else(|| Error::Usage("the tidal orbit needs a planet's tide".into()))?;
    Ok(TidalOrbitSpec {
        lag,
        planets,
        star: tides.star,
        alpha_rel_tol: tides.alpha_rel_tol,
    })
}

/// The live RD4 orbit of a run.
pub struct Rd4Source {
    system: System,
    years: f64,
    tolerance: f64,
    /// The integration that records the orbit rows at the output times.
    recorder: Rd4History,
}

/// Whether the orbits will feed one run or many spin runs on one stored orbit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reuse {
    /// One run: RD4 is integrated live, recording its output rows.
    Once,
    /// Many spin runs (a map's grid): RD4 is stored once and interpolated.
    Shared,
}

/// Chunks of a live RD4 run advanced when no spin drove it (see [`advance_in_chunks`]).
const RECORD_CHUNKS: u32 = 200;

/// Advances a live RD4 run that no spin drove to `years` in [`RECORD_CHUNKS`] chunks,
/// `advance(t)` at each chunk's end (which should release the dense output behind it, so
/// memory stays bounded), reporting the fraction done to `progress`.
fn advance_in_chunks(
    years: f64,
    progress: &mut dyn FnMut(f64),
    mut advance: impl FnMut(f64) -> Result<()>,
) -> Result<()> {
    let chunk = years / f64::from(RECORD_CHUNKS);
    for c in 1..=RECORD_CHUNKS {
        let t = if c == RECORD_CHUNKS {
            years
        } else {
            chunk * f64::from(c)
        };
        advance(t)?;
        progress(f64::from(c) / f64::from(RECORD_CHUNKS));
    }
    Ok(())
}

impl OrbitSource {
    /// The orbits of `sys` under `settings.model` over `settings.years`. The N-body model
    /// runs its whole integration here (`progress` moves a bar through `tick(fraction)`).
    pub fn new(
        sys: &System,
        settings: &RunSettings,
        reuse: Reuse,
        progress: &mut dyn FnMut(f64),
    ) -> Result<OrbitSource> {
        match settings.model {
            Model::Ll2 => Ok(OrbitSource::Ll2(Box::new(LaplaceLagrange::from_system(
                sys,
            )?))),
            Model::Rd4 => match reuse {
                Reuse::Once => {
                    let mut recorder =
                        Rd4History::from_system(sys, settings.years, settings.tolerance)?;
                    recorder.record_at(settings.output_times());
                    Ok(OrbitSource::Rd4(Box::new(Rd4Source {
                        system: sys.clone(),
                        years: settings.years,
                        tolerance: settings.tolerance,
                        recorder,
                    })))
                }
                Reuse::Shared => {
                    let fastest = LaplaceLagrange::from_system(sys)?.fastest_rate_rad_yr();
                    let period = std::f64::consts::TAU / fastest.max(1e-30);
                    let dt = (period / NODES_PER_PERIOD).min(settings.output_years);
                    Ok(OrbitSource::StoredRd4(SampledHistory::from_rd4(
                        sys,
                        settings.years,
                        dt,
                        settings.tolerance,
                    )?))
                }
            },
            Model::Nbody => Ok(OrbitSource::Nbody(Box::new(NbodyRun::run(
                sys,
                settings,
                &settings.output_times(),
                progress,
            )?))),
        }
    }

    /// The orbits of a run with `tides` ([`super::run_with_tides`]): under RD4 with tides the
    /// tidal RD4 orbit ([`OrbitSource::tidal_rd4`]), else [`OrbitSource::new`] with
    /// [`Reuse::Once`] (LL2 and N-body do not feel tides).
    pub fn with_tides(
        sys: &System,
        settings: &RunSettings,
        tides: Option<&SystemTides>,
        progress: &mut dyn FnMut(f64),
    ) -> Result<OrbitSource> {
        match (tides, settings.model) {
            (Some(t), Model::Rd4) => {
                OrbitSource::tidal_rd4(sys, settings, &tidal_orbit_spec(sys, t)?)
            }
            (Some(t), Model::Nbody) if t.star.is_some() => {
                let star = nbody_star_tide(t)?;
                Ok(OrbitSource::Nbody(Box::new(NbodyRun::run_with_star_tide(
                    sys,
                    settings,
                    &settings.output_times(),
                    Some(star),
                    progress,
                )?)))
            }
            _ => OrbitSource::new(sys, settings, Reuse::Once, progress),
        }
    }

    /// The tidal RD4 orbit of `sys` under the tides `spec` over `settings.years` (forward
    /// only), recording the output rows.
    pub fn tidal_rd4(
        sys: &System,
        settings: &RunSettings,
        spec: &TidalOrbitSpec,
    ) -> Result<OrbitSource> {
        let mut recorder =
            TidalRd4History::from_system(sys, spec, settings.years, settings.tolerance)?;
        recorder.record_at(settings.output_times());
        Ok(OrbitSource::TidalRd4(Box::new(TidalRd4Source {
            system: sys.clone(),
            spec: spec.clone(),
            years: settings.years,
            tolerance: settings.tolerance,
            recorder,
        })))
    }

    /// The model of the source.
    pub fn model(&self) -> Model {
        match self {
            OrbitSource::Ll2(_) => Model::Ll2,
            OrbitSource::Rd4(_) | OrbitSource::StoredRd4(_) | OrbitSource::TidalRd4(_) => {
                Model::Rd4
            }
            OrbitSource::Nbody(_) => Model::Nbody,
        }
    }

    /// The validity warnings of `sys` that concern `model` (LL2: near resonances; RD4: also
    /// large e and mutual inclination; N-body: none of these).
    pub fn validity_warnings(model: Model, sys: &System) -> Vec<Warning> {
        let concerns = |c: Concerns| match model {
            Model::Ll2 => c == Concerns::Secular,
            Model::Rd4 => matches!(c, Concerns::Secular | Concerns::Rd4),
            Model::Nbody => false,
        };
        secular_validity_warnings(sys)
            .into_iter()
            .filter(|w| concerns(w.affects()))
            .collect()
    }

    /// The output times the source covers: all of `times`, or for an N-body run that stopped
    /// early those up to its last filtered time.
    pub fn usable_times(&self, times: &[f64]) -> Vec<f64> {
        match self {
            OrbitSource::Nbody(nb) => nb.usable_times(times),
            _ => times.to_vec(),
        }
    }

    /// A fresh orbit history for one spin run. For the live RD4 source the first call (with
    /// `first = true`) returns the recording integration itself.
    pub fn history(&mut self, first: bool) -> Result<Box<dyn OrbitHistory + Send + '_>> {
        match self {
            OrbitSource::Rd4(r) => {
                if first {
                    Ok(Box::new(&mut r.recorder))
                } else {
                    Ok(Box::new(Rd4History::from_system(
                        &r.system,
                        r.years,
                        r.tolerance,
                    )?))
                }
            }
            OrbitSource::TidalRd4(r) => {
                if first {
                    Ok(Box::new(&mut r.recorder))
                } else {
                    Ok(Box::new(TidalRd4History::from_system(
                        &r.system,
                        &r.spec,
                        r.years,
                        r.tolerance,
                    )?))
                }
            }
            other => other.shared_history(),
        }
    }

    /// A history for a spin run on a shared source (LL2, stored RD4, N-body): cheap copies
    /// that many threads can use at once.
    pub fn shared_history(&self) -> Result<Box<dyn OrbitHistory + Send + '_>> {
        match self {
            OrbitSource::Ll2(l) => Ok(Box::new(l.as_ref().clone())),
            OrbitSource::StoredRd4(s) => Ok(Box::new(s.clone())),
            OrbitSource::Nbody(nb) => Ok(Box::new(nb.history.clone())),
            OrbitSource::Rd4(_) => Err(Error::Argument(
                "a live RD4 orbit cannot be shared: build the source with Reuse::Shared".into(),
            )),
            OrbitSource::TidalRd4(_) => Err(Error::Argument(
                "a tidal RD4 orbit cannot be shared (it has no stored form)".into(),
            )),
        }
    }

    /// Spin parameters and initial state of body `j` in the source's frame. The secular
    /// models run in the frame of `sys`; the N-body orbits in the invariable plane of the
    /// simulation, where the spin axis (fixed in space) is measured against the mean orbit at
    /// t = 0.
    pub fn spin_start(&self, sys: &System, j: usize) -> Result<(SpinParams, SpinState)> {
        let (p, init) = spin_params(sys, j)?;
        match self {
            OrbitSource::Nbody(nb) => nb.spin_start(sys, j, p),
            _ => Ok((p, init)),
        }
    }

    /// The node longitude Omega of body `j` at t = 0 in the source's frame, rad: the input
    /// of the secular models (the frame of `sys`), or the N-body run's mean orbit in the
    /// simulation's invariable plane.
    pub fn initial_longa(&self, sys: &System, j: usize) -> Result<f64> {
        match self {
            OrbitSource::Nbody(nb) => Ok(nb.history.sample_at(j, 0.0)?.longa()),
            _ => Ok(sys.bodies[j].elements.longa),
        }
    }

    /// The orbit rows of every body at `times` (after the spins ran: the live RD4 source
    /// finishes its recording integration here).
    pub fn rows(
        &mut self,
        times: &[f64],
        spins_ran: bool,
        progress: &mut dyn FnMut(f64),
    ) -> Result<Vec<Vec<OrbitRow>>> {
        let nb = match self {
            OrbitSource::Ll2(l) => l.len(),
            OrbitSource::Rd4(r) => r.system.bodies.len(),
            OrbitSource::TidalRd4(r) => r.system.bodies.len(),
            OrbitSource::StoredRd4(s) => s.n_bodies(),
            OrbitSource::Nbody(n) => n.orbit.len(),
        };
        let mut rows: Vec<Vec<OrbitRow>> = crate::memory::reserved_series(nb, times.len())?;
        match self {
            OrbitSource::Ll2(ll) => {
                for &t in times {
                    for (j, r) in rows.iter_mut().enumerate() {
                        r.push(OrbitRow {
                            t_yr: t,
                            a_au: ll.input.a_au[j],
                            hkpq: ll.hkpq(j, t),
                        });
                    }
                }
            }
            OrbitSource::Rd4(src) => {
                let hist = &mut src.recorder;
                if spins_ran {
                    hist.run_to_end()?;
                } else {
                    advance_in_chunks(src.years, progress, |t| {
                        hist.state_at(t)?;
                        hist.release_before(t);
                        Ok(())
                    })?;
                }
                let a = hist.model().a_au().to_vec();
                for (t, y) in hist.take_recorded() {
                    for (j, r) in rows.iter_mut().enumerate() {
                        r.push(OrbitRow {
                            t_yr: t,
                            a_au: a[j],
                            hkpq: [y[4 * j], y[4 * j + 1], y[4 * j + 2], y[4 * j + 3]],
                        });
                    }
                }
            }
            OrbitSource::TidalRd4(src) => {
                let hist = &mut src.recorder;
                if spins_ran {
                    hist.run_to_end()?;
                } else {
                    advance_in_chunks(src.years, progress, |t| {
                        hist.state_at(t)?;
                        hist.release_before(t);
                        Ok(())
                    })?;
                }
                let n = nb;
                for (t, y) in hist.take_recorded() {
                    for (j, r) in rows.iter_mut().enumerate() {
                        r.push(OrbitRow {
                            t_yr: t,
                            a_au: y[4 * n + j],
                            hkpq: [y[4 * j], y[4 * j + 1], y[4 * j + 2], y[4 * j + 3]],
                        });
                    }
                }
            }
            OrbitSource::StoredRd4(s) => {
                let mut h = s.clone();
                rows = super::sample_rows(nb, times, |j, t| h.sample(j, t))?;
            }
            OrbitSource::Nbody(n) => rows = std::mem::take(&mut n.orbit),
        }
        Ok(rows)
    }
}
