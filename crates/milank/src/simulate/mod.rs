//! Running a system: the orbits under one model ([`OrbitSource`], the one dispatch on the
//! orbit model), the spin of every body that has one (the same solver, [`crate::spin`], for
//! every model), and the time series that come out ([`RunResult`]).
//!
//! ```
//! use milank::simulate::{run, Model, RunSettings};
//! # use milank::elements::Elements;
//! # use milank::system::{BodySpec, Plane, Spin, SpinOrientation, SpinPhysics, SystemSpec};
//! # use milank::constants::{MEARTH_MSUN, MJUP_MSUN};
//! # let el = |a_au: f64, e: f64, inc_deg: f64| Elements {
//! #     a_au, e, inc: inc_deg.to_radians(), longa: 0.3, varpi: 1.0, mean_anomaly: 0.0 };
//! # let mut spec = SystemSpec::new(1.0);
//! # spec.add_body(BodySpec::new("earth", MEARTH_MSUN, el(1.0, 0.02, 1.0))
//! #     .with_radius_rearth(1.0)
//! #     .with_spin(Spin { orientation: SpinOrientation::PsiPlusLonga {
//! #         obliquity_deg: 23.5, psi_plus_longa_deg: 0.0 }, physics: SpinPhysics::new(1.0) }));
//! # spec.add_body(BodySpec::new("jupiter", MJUP_MSUN, el(5.2, 0.05, 1.5)));
//! let sys = spec.prepare(Plane::Invariable).unwrap();
//! let settings = RunSettings::new(2.0e4, 100.0).with_model(Model::Ll2);
//! let res = run(&sys, &settings).unwrap();
//! let earth = &res.bodies[0];
//! let obliquity_deg: Vec<f64> =
//!     earth.spin.as_ref().unwrap().iter().map(|s| s.obliquity_rad.to_degrees()).collect();
//! assert_eq!(obliquity_deg.len(), 201);
//! assert!((obliquity_deg[0] - 23.5).abs() < 2.0); // measured from the invariable plane
//! ```

pub mod nbody;
pub mod settings;
pub mod source;

use std::time::Instant;

use crate::elements::from_hkpq;
use crate::error::{Error, Result, StopReason};
use crate::orbit::OrbitHistory;
use crate::spin::{
    integrate_spin, integrate_spin_tidal, SpinParams, SpinSample, SpinState, SpinTide,
    TidalSpinRun, TidalStart,
};
use crate::system::System;
use crate::warning::Warning;

pub use nbody::{build_simulation, NbodyDiagnostics, NbodyRun};
pub use settings::{Model, NbodyOutput, NbodySettings, RunSettings, DEFAULT_TOLERANCE};
pub use source::{OrbitSource, Reuse};

/// One output row of a body's orbit (frame of the run).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitRow {
    /// Time, yr from the start.
    pub t_yr: f64,
    /// Semi-major axis, au.
    pub a_au: f64,
    /// (h, k, p, q) = (e sin varpi, e cos varpi, sin(i/2) sin Omega, sin(i/2) cos Omega).
    pub hkpq: [f64; 4],
}

impl OrbitRow {
    /// (e, inc, longa, varpi), radians.
    pub fn elements(&self) -> (f64, f64, f64, f64) {
        from_hkpq(self.hkpq)
    }
}

/// The time series of one body; `spin` is present for a body with a spin, one sample per
/// orbit row.
#[derive(Debug, Clone)]
pub struct BodySeries {
    /// The body's name.
    pub name: String,
    /// Orbit rows.
    pub orbit: Vec<OrbitRow>,
    /// Spin samples (bodies with a spin).
    pub spin: Option<Vec<SpinSample>>,
    /// The tidal part of a spin run with tides ([`BodyTide`]): rotation period, heating,
    /// locking at the same outputs as `spin`.
    pub tides: Option<TidalSpinRun>,
}

/// The planet's tide of a run ([`run_with_tides`]): which body, and its tide.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyTide {
    /// Index of the body in the prepared system (it must have a spin).
    pub body: usize,
    /// Its tide ([`crate::spin::integrate_spin_tidal`]).
    pub tide: SpinTide,
}

/// The tides of a run ([`run_with_tides`]): each tidal planet's tide and the star's.
///
/// Under RD4 the orbits evolve under all of them (the tidal RD4 orbit,
/// [`crate::orbit::rd4_tidal`]) and each planet with `k2 > 0` has its spin integrated with
/// its tide on that orbit; under LL2 and N-body, whose orbits do not feel tides, one planet's
/// tide acts on its spin only (and [`MAX_TIDAL_ORBIT_CHANGE`] applies).
#[derive(Debug, Clone, PartialEq)]
pub struct SystemTides {
    /// The planets with a tide (each a spin body; `k2 = 0` only as a raiser of the star's
    /// tide).
    pub planets: Vec<BodyTide>,
    /// The star's tide (RD4 only), its lag in the planets' model (`Q`, or the time lag in
    /// years).
    pub star: Option<crate::orbit::rd4_tidal::TideParams>,
    /// The relative change of a pair's `alpha` before the tidal RD4 orbit recomputes its
    /// functions ([`crate::orbit::rd4_tidal::DEFAULT_ALPHA_REL_TOL`]).
    pub alpha_rel_tol: f64,
}

impl SystemTides {
    /// One planet's tide on its spin, no star tide.
    pub fn one(tide: BodyTide) -> Self {
        SystemTides {
            planets: vec![tide],
            star: None,
            alpha_rel_tol: crate::orbit::rd4_tidal::DEFAULT_ALPHA_REL_TOL,
        }
    }
}

/// The largest change of the orbit the tide may make over a coupled run under LL2 or
/// N-body, whose orbits do not include it (`crate::spin::integrate_spin_tidal`):
/// `|Delta a| / a` and `|Delta e|`, each at most 1e-2. Beyond it the fixed orbit (LL2's
/// eigen-solution, N-body's tide-free integration) no longer stands for the tidally
/// evolving one. RD4 runs with tides use the tidal RD4 orbit, which evolves `a` and `e`, and
/// are not limited.
pub const MAX_TIDAL_ORBIT_CHANGE: f64 = 1e-2;

/// Why a run ended before its end time.
#[derive(Debug, Clone, PartialEq)]
pub enum StopCause {
    /// Stopped on purpose (close encounter, unbound planet): exit status 5.
    Stopped(StopReason),
    /// The integration failed (non-finite state, Kepler solver): exit status 3.
    Failed(String),
}

/// An early end of a run: when and why. The rows up to then are kept.
#[derive(Debug, Clone, PartialEq)]
pub struct Stop {
    /// Time, yr.
    pub t_yr: f64,
    /// Cause.
    pub cause: StopCause,
}

impl Stop {
    /// A stop from the integrator's error (a stop or an integration failure); any other
    /// error is returned as it is.
    pub fn from_error(e: Error) -> Result<Stop> {
        match e {
            Error::Stopped { t_yr, reason } => Ok(Stop {
                t_yr,
                cause: StopCause::Stopped(reason),
            }),
            Error::Integration { t_yr, message } => Ok(Stop {
                t_yr,
                cause: StopCause::Failed(message),
            }),
            other => Err(other),
        }
    }

    /// The error this stop is (exit status 5 for a stop, 3 for a failure).
    pub fn to_error(&self) -> Error {
        match &self.cause {
            StopCause::Stopped(reason) => Error::Stopped {
                t_yr: self.t_yr,
                reason: reason.clone(),
            },
            StopCause::Failed(message) => Error::Integration {
                t_yr: self.t_yr,
                message: message.clone(),
            },
        }
    }

    /// The reason in words (as `summary.json` records it).
    pub fn reason(&self) -> String {
        match &self.cause {
            StopCause::Stopped(r) => r.to_string(),
            StopCause::Failed(m) => m.clone(),
        }
    }
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The orbit model.
    pub model: Model,
    /// The settings it ran with.
    pub settings: RunSettings,
    /// Per-body series, innermost first.
    pub bodies: Vec<BodySeries>,
    /// Warnings (of the case, of the model's validity, of the set-up).
    pub warnings: Vec<Warning>,
    /// Wall-clock seconds.
    pub run_time_s: f64,
    /// Why the run ended early, if it did.
    pub stop: Option<Stop>,
    /// N-body diagnostics (N-body runs only).
    pub nbody: Option<NbodyDiagnostics>,
}

impl RunResult {
    /// True when the run reached its end time.
    pub fn complete(&self) -> bool {
        self.stop.is_none()
    }

    /// Length of the run asked for, yr.
    pub fn years(&self) -> f64 {
        self.settings.years
    }

    /// For a run that ended early: the error to report after its partial output was
    /// written, `where_` saying where that output is.
    pub fn stop_error(&self, where_: &str) -> Option<Error> {
        self.stop.as_ref().map(|s| Error::Partial {
            cause: Box::new(s.to_error()),
            where_: where_.to_string(),
        })
    }

    /// The series of body `name`.
    pub fn body(&self, name: &str) -> Option<&BodySeries> {
        self.bodies.iter().find(|b| b.name == name)
    }
}

/// The warnings a run of `sys` with `settings` will carry, known before it starts: the
/// validity warnings that concern its model and, for N-body, a step too large for the
/// innermost orbit. Print them before integrating.
pub fn preflight_warnings(sys: &System, settings: &RunSettings) -> Vec<Warning> {
    let mut w = OrbitSource::validity_warnings(settings.model, sys);
    if settings.model == Model::Nbody {
        w.extend(nbody::step_warning(sys, settings));
    }
    w
}

/// Bytes a run holds for its output rows: per body and output time an orbit row (48 B), and
/// a spin sample (64 B) for a spin body.
pub fn output_bytes(sys: &System, settings: &RunSettings) -> f64 {
    let rows = (settings.years.abs() / settings.output_years).floor() + 2.0;
    let spins = sys.bodies.iter().filter(|b| b.spin.is_some()).count() as f64;
    rows * (48.0 * sys.bodies.len() as f64 + 64.0 * spins)
}

/// Most output memory a run may hold, bytes (a fifth of this machine class's 24 GiB; the
/// CSV is streamed to disk, so this is the whole output cost).
pub const MAX_OUTPUT_BYTES: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;

/// Refuses a run whose outputs would not fit in [`MAX_OUTPUT_BYTES`], before it starts.
pub fn check_output_size(sys: &System, settings: &RunSettings) -> Result<()> {
    let b = output_bytes(sys, settings);
    if b > MAX_OUTPUT_BYTES {
        return Err(Error::Invalid {
            key: "run.output_years".into(),
            message: format!(
                "{} yr over {} yr for {} bodies is {:.1} GiB of output rows, more than {:.0} \
                 GiB: choose a longer cadence",
                settings.output_years,
                settings.years.abs(),
                sys.bodies.len(),
                b / 1024f64.powi(3),
                MAX_OUTPUT_BYTES / 1024f64.powi(3)
            ),
        });
    }
    let want = b * OUTPUT_MEMORY_MARGIN;
    if Vec::<u8>::new().try_reserve_exact(want as usize).is_err() {
        return Err(Error::Invalid {
            key: "run.output_years".into(),
            message: format!(
                "{} yr over {} yr for {} bodies needs about {:.1} GiB for its output rows, and \
                 this process cannot allocate that much (a memory limit: ulimit -v, or a \
                 Slurm --mem): choose a longer cadence or a shorter span",
                settings.output_years,
                settings.years.abs(),
                sys.bodies.len(),
                want / 1024f64.powi(3),
            ),
        });
    }
    Ok(())
}

/// The output memory tried for at the start of a run, as a multiple of [`output_bytes`]: the
/// rows, the output times, and the allocator's growth. An allocation that fails later aborts
/// the process (Rust's default), so a run that could not hold its rows is refused first,
/// by reserving (not touching) that much address space and releasing it at once.
const OUTPUT_MEMORY_MARGIN: f64 = 1.5;

/// Orbit rows of `n_bodies` bodies at `times` from `sample(body, t)` (a stored or filtered
/// history), rows per body.
pub fn sample_rows(
    n_bodies: usize,
    times: &[f64],
    mut sample: impl FnMut(usize, f64) -> Result<crate::orbit::OrbitSample>,
) -> Result<Vec<Vec<OrbitRow>>> {
    let mut rows: Vec<Vec<OrbitRow>> = crate::memory::reserved_series(n_bodies, times.len())?;
    for &t in times {
        for (j, r) in rows.iter_mut().enumerate() {
            let o = sample(j, t)?;
            r.push(OrbitRow {
                t_yr: t,
                a_au: o.a_au,
                hkpq: [o.h, o.k, o.p, o.q],
            });
        }
    }
    Ok(rows)
}

/// Output times 0, T, 2T, ... up to and including `years` (sign of `years`).
pub fn output_times(years: f64, output_years: f64) -> Vec<f64> {
    let n = (years.abs() / output_years + 1e-9).floor() as usize;
    let dir = years.signum();
    let mut t: Vec<f64> = (0..=n).map(|i| dir * i as f64 * output_years).collect();
    if (t[n] - years).abs() > 1e-9 * years.abs() {
        t.push(years);
    }
    t
}

/// Spin integrator options for a case tolerance (relative; the spin vector is a unit vector,
/// so the absolute floor is a small multiple of it).
pub fn spin_options(tolerance: f64) -> crate::integrate::Options {
    crate::integrate::Options {
        rtol: tolerance,
        atol: tolerance * 1e-2,
        method: crate::spin::SPIN_METHOD,
        ..Default::default()
    }
}

/// Spin parameters and initial state of body `j` of a prepared system (in its frame).
pub fn spin_params(sys: &System, j: usize) -> Result<(SpinParams, SpinState)> {
    let b = &sys.bodies[j];
    let s = b.spin.as_ref().ok_or_else(|| Error::NoSpin {
        name: b.name.clone(),
    })?;
    let p = SpinParams {
        star_mass_msun: sys.star_mass_msun,
        body_mass_msun: b.mass_msun,
        radius_au: b.radius_au.ok_or_else(|| Error::Invalid {
            key: format!("body \"{}\".radius_rearth", b.name),
            message: "a spin needs radius_rearth".into(),
        })?,
        physics: s.physics,
        obliquity0_rad: s.obliquity,
        gr: b.gr,
    };
    p.check_rotation(&b.name, b.elements.a_au, b.elements.e)?;
    Ok((p, SpinState::from_angles(s.obliquity, s.psi)))
}

/// Runs `sys` as `settings` say: the orbits under `settings.model` and every spin on them.
/// A run that stops early (N-body) returns the rows up to then, with [`RunResult::stop`]
/// set.
pub fn run(sys: &System, settings: &RunSettings) -> Result<RunResult> {
    run_with_progress(sys, settings, &mut |_| {})
}

/// [`run`], reporting the fraction done (0 to 1, never decreasing) to `progress` as it goes:
/// a program draws its progress bar from it (the `milank` command on a terminal, the Python
/// package in a notebook).
pub fn run_with_progress(
    sys: &System,
    settings: &RunSettings,
    progress: &mut dyn FnMut(f64),
) -> Result<RunResult> {
    run_with_tides(sys, settings, None, progress)
}

/// [`run_with_progress`] with tides ([`SystemTides`]); `None` is [`run_with_progress`]
/// exactly. Under RD4 the orbits are the tidal RD4 orbit ([`OrbitSource::tidal_rd4`]);
/// under LL2 and N-body one planet's tide acts on its spin only, and the run is refused
/// after the fact when the tide would have changed the orbit by more than
/// [`MAX_TIDAL_ORBIT_CHANGE`].
pub fn run_with_tides(
    sys: &System,
    settings: &RunSettings,
    tides: Option<&SystemTides>,
    progress: &mut dyn FnMut(f64),
) -> Result<RunResult> {
    // Settings built in code get the checks the case reader applies as it reads.
    settings.validate()?;
    if let Some(t) = tides {
        source::check_tides(sys, settings, t)?;
    }
    // Every spin's checks before the orbits run (an N-body orbit may take hours).
    for j in 0..sys.bodies.len() {
        if sys.bodies[j].spin.is_some() {
            spin_params(sys, j)?;
        }
    }
    let start = Instant::now();
    let mut source = match OrbitSource::with_tides(sys, settings, tides, &mut *progress) {
        Ok(s) => s,
        // An N-body run that stops before its first block (during the backward padding of
        // the filter): no rows, but a result that says why.
        Err(e @ Error::Stopped { .. }) => {
            return Ok(RunResult {
                model: settings.model,
                settings: *settings,
                bodies: empty_series(sys),
                warnings: preflight_warnings(sys, settings),
                run_time_s: start.elapsed().as_secs_f64(),
                stop: Some(Stop::from_error(e)?),
                nbody: None,
            })
        }
        Err(e) => return Err(e),
    };
    let mut res = run_on_with_tides(sys, settings, &mut source, tides, progress)?;
    res.run_time_s = start.elapsed().as_secs_f64();
    Ok(res)
}

/// [`run`] on orbits already made by [`OrbitSource::new`] (with [`Reuse::Once`]), reporting
/// progress (the fraction done, 0-1) to `progress`; the source can be inspected afterwards
/// (an N-body run's filtered history, for instance).
pub fn run_on(
    sys: &System,
    settings: &RunSettings,
    source: &mut OrbitSource,
    progress: &mut dyn FnMut(f64),
) -> Result<RunResult> {
    run_on_with_tides(sys, settings, source, None, progress)
}

/// [`run_on`] with tides ([`run_with_tides`]): each planet of `tides` with `k2 > 0` has its
/// spin integrated with its tide on the source's orbits.
pub fn run_on_with_tides(
    sys: &System,
    settings: &RunSettings,
    source: &mut OrbitSource,
    tides: Option<&SystemTides>,
    progress: &mut dyn FnMut(f64),
) -> Result<RunResult> {
    let start = Instant::now();
    let times = settings.output_times();
    let mut warnings = preflight_warnings(sys, settings);
    let times = source.usable_times(&times);
    let mut series = empty_series(sys);
    let spin_bodies: Vec<usize> = (0..sys.bodies.len())
        .filter(|&j| sys.bodies[j].spin.is_some())
        .collect();
    let opts = spin_options(settings.tolerance);
    let track = settings.model == Model::Rd4;
    let tidal_orbit = matches!(source, OrbitSource::TidalRd4(_));
    for (k, &j) in spin_bodies.iter().enumerate() {
        if times.is_empty() {
            series[j].spin = Some(Vec::new());
            continue;
        }
        let (p, init) = source.spin_start(sys, j)?;
        let mut hist = source.history(k == 0)?;
        let tide = tides.and_then(|t| t.planets.iter().find(|p| p.body == j && p.tide.k2 > 0.0));
        if let Some(t) = tide {
            let start = TidalStart {
                params: p,
                tide: t.tide,
                init,
            };
            let run = if k == 0 && track {
                let mut tracked = Tracked {
                    inner: hist.as_mut(),
                    progress: &mut *progress,
                    years: settings.years,
                };
                integrate_spin_tidal(&mut tracked, j, &start, 0.0, &times, opts)?
            } else {
                integrate_spin_tidal(hist.as_mut(), j, &start, 0.0, &times, opts)?
            };
            if !tidal_orbit {
                check_tidal_orbit_change(&sys.bodies[j].name, &run)?;
            }
            if let Some((t_yr, rot_period_days, ratio)) = run.left_gyroscopic {
                warnings.push(Warning::SpinLeftGyroscopicRegime {
                    body: sys.bodies[j].name.clone(),
                    t_yr,
                    rot_period_days,
                    ratio,
                    limit: crate::spin::MAX_ALPHA_OVER_SPIN,
                });
            }
            series[j].spin = Some(run.samples.clone());
            series[j].tides = Some(run);
            continue;
        }
        let samples = if k == 0 && track {
            let mut tracked = Tracked {
                inner: hist.as_mut(),
                progress: &mut *progress,
                years: settings.years,
            };
            integrate_spin(&mut tracked, j, &p, init, 0.0, &times, opts)?
        } else {
            integrate_spin(hist.as_mut(), j, &p, init, 0.0, &times, opts)?
        };
        series[j].spin = Some(samples);
    }
    let rows = source.rows(&times, !spin_bodies.is_empty(), progress)?;
    for (s, r) in series.iter_mut().zip(rows) {
        s.orbit = r;
        if let (true, Some(t), Some(first), Some(last)) = (
            tidal_orbit,
            s.tides.as_mut(),
            s.orbit.first(),
            s.orbit.last(),
        ) {
            // The orbit feels the tides: its own change, not the spin run's estimate.
            let (e0, e1) = (first.elements().0, last.elements().0);
            t.orbit_change = ((last.a_au - first.a_au).abs() / first.a_au, (e1 - e0).abs());
            t.orbit_includes_tides = true;
        }
    }
    let (stop, nbody) = match &*source {
        OrbitSource::Nbody(nb) => (nb.stop.clone(), Some(nb.diagnostics.clone())),
        _ => (None, None),
    };
    Ok(RunResult {
        model: settings.model,
        settings: *settings,
        bodies: series,
        warnings,
        run_time_s: start.elapsed().as_secs_f64(),
        stop,
        nbody,
    })
}

/// Refuses a coupled run whose tide would have moved the orbit by more than
/// [`MAX_TIDAL_ORBIT_CHANGE`] (the orbit models do not include it).
fn check_tidal_orbit_change(name: &str, run: &TidalSpinRun) -> Result<()> {
    let (da, de) = run.orbit_change;
    if da > MAX_TIDAL_ORBIT_CHANGE || de > MAX_TIDAL_ORBIT_CHANGE {
        return Err(Error::Invalid {
            key: format!("body \"{name}\".tides"),
            message: format!(
                "over the run the planet's tide would change its orbit by |Delta a|/a = {da:.2e} \
                 and |Delta e| = {de:.2e}, above {MAX_TIDAL_ORBIT_CHANGE:e}: this orbit model \
                 does not evolve a and e under tides (LL2's eigen-solution is fixed, the \
                 N-body run has no tidal force), so this run is outside the coupling; use \
                 [run] model = \"rd4\" (the tidal RD4 orbit evolves a and e under the tides), \
                 shorten [run] years or weaken the tide"
            ),
        });
    }
    Ok(())
}

/// One empty series per body (a spin body gets an empty spin series).
fn empty_series(sys: &System) -> Vec<BodySeries> {
    sys.bodies
        .iter()
        .map(|b| BodySeries {
            name: b.name.clone(),
            orbit: Vec::new(),
            spin: b.spin.as_ref().map(|_| Vec::new()),
            tides: None,
        })
        .collect()
}

/// An orbit history that reports progress as the spin solver asks for later times.
struct Tracked<'a> {
    inner: &'a mut dyn OrbitHistory,
    progress: &'a mut dyn FnMut(f64),
    years: f64,
}

impl OrbitHistory for Tracked<'_> {
    fn n_bodies(&self) -> usize {
        self.inner.n_bodies()
    }
    fn sample(&mut self, body: usize, t_yr: f64) -> Result<crate::orbit::OrbitSample> {
        (self.progress)((t_yr / self.years).clamp(0.0, 1.0));
        self.inner.sample(body, t_yr)
    }
    fn release_before(&mut self, t_yr: f64) {
        self.inner.release_before(t_yr)
    }
}
