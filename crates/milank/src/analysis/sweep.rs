//! Parameter sweeps: one body's obliquity, orbit and spin diagnostics over a grid of any
//! system or run parameters, under one or several orbit models, with the differences
//! between models (secular minus N-body) per point: the seed paper's maps over rotation
//! period and initial obliquity (Figs. 5, 6, 10, 11), over the orbit (Fig. 13 left: e0 x i0),
//! and the secular-validity atlas (where RD4 and N-body disagree).
//!
//! # Method
//! A sweep is a [`Grid`] of 1-3 [`Axis`] values over case keys (the case layer turns each
//! point into a prepared [`System`] and [`RunSettings`]; this module never sees a file). Each
//! point is run under each model of the sweep, and the [`Record`] groups asked for are
//! measured on the recorded body's series ([`measure_series`]):
//!
//! - **obliquity**: min, max and `max - min` of the obliquity sampled every `output_years`;
//! - **e**, **inc**: min and max of the body's eccentricity and inclination (the run's frame);
//! - **libration**: the Cassini angle `psi + Omega` classified as librating (centre,
//!   half-width) or circulating ([`crate::analysis::libration`], seed paper Sect. 2.3);
//! - **obliquity_frequency**: the leading line of the obliquity's spectrum (NAFF,
//!   [`crate::analysis::spectrum::frequency_analysis`]) as |frequency| and period;
//! - **chaos**: a twin spin run on the same orbit with the initial obliquity raised by
//!   [`ChaosSettings::delta_obliquity_deg`]: the largest separation `|eps' - eps|`, the first
//!   time it exceeds [`ChaosSettings::threshold_deg`], and a finite-time Lyapunov estimate
//!   `max over t <= T of ln(d(t) / d0)`, divided by the span T (per Myr): the fast
//!   Lyapunov indicator of Froeschle, Lega & Gonczi (1997) normalised by time. A regular
//!   (quasi-periodic) motion separates linearly in t, so its estimate falls as ln(T)/T; a
//!   chaotic one separates exponentially, giving its Lyapunov exponent until the
//!   separation saturates (Laskar 1990; the paper's Fig. 18 judges chaos from a broad
//!   spectral peak instead).
//!
//! When only spin keys vary ([`SharedOrbit`]), the orbit of each model is computed once
//! ([`Reuse::Shared`]: LL2 explicit, RD4 stored and Hermite-interpolated, N-body filtered)
//! and the points integrate only the recorded body's spin on it, [`SWEEP_LANES`] at a time
//! in lockstep ([`evaluate_block`]), as `milank map` does;
//! otherwise each point runs its own orbit exactly as `milank run` would
//! ([`crate::simulate::run_on`]). Points are independent, so results do not depend on the
//! order or the number of threads they run on.
//!
//! # Differences between models
//! With several models, the reference is N-body when it is among them, else the last model
//! listed; each other model `m` gets `m_minus_ref_obliquity_amplitude_deg` (difference of
//! the amplitudes, deg) and `m_minus_ref_obliquity_freq_rel` (relative difference of the
//! leading obliquity frequencies, when both were measured).

use rustfft::num_complex::Complex64;

use crate::analysis::libration::{classify_libration, Libration};
use crate::analysis::spectrum::frequency_analysis;
use crate::constants::DEG_PER_RAD;
use crate::error::{Error, Result};
use crate::simulate::{
    run_on, spin_options, Model, OrbitRow, OrbitSource, Reuse, RunSettings, Stop, StopCause,
};
use crate::spin::{
    integrate_spin, integrate_spin_lanes, LaneRun, SpinLane, SpinSample, SpinState, LANE_METHOD,
};
use crate::system::System;

/// How an axis's values were made (recorded in `sweep.json`, chooses the figure's axis).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// `n` values evenly spaced from `from` to `to`.
    Linear,
    /// `n` values evenly spaced in log from `from` to `to` (both > 0).
    Log,
    /// An explicit list.
    List,
}

impl Scale {
    /// "linear" | "log" | "list".
    pub fn as_str(self) -> &'static str {
        match self {
            Scale::Linear => "linear",
            Scale::Log => "log",
            Scale::List => "list",
        }
    }
}

/// One axis of a sweep: a case key and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The case key, e.g. `body.f.spin.rot_period_days` (a column name of `points.csv`).
    pub key: String,
    /// The values, in sweep order.
    pub values: Vec<f64>,
    /// How they were made.
    pub scale: Scale,
}

/// Most points on one axis.
pub const MAX_AXIS_POINTS: usize = crate::grid::MAX_POINTS;
/// Most points in a sweep.
pub const MAX_POINTS: usize = 10_000_000;

impl Axis {
    /// `n` values from `from` to `to` inclusive, evenly spaced (n = 1: `from`).
    pub fn linear(key: &str, from: f64, to: f64, n: usize) -> Result<Axis> {
        check_count(key, n)?;
        if !(from.is_finite() && to.is_finite()) {
            return Err(axis_err(key, "from and to must be finite numbers"));
        }
        let values = crate::grid::linear(from, to, n);
        Ok(Axis {
            key: key.to_string(),
            values,
            scale: Scale::Linear,
        })
    }

    /// `n` values from `from` to `to` inclusive, evenly spaced in log (both > 0).
    pub fn log(key: &str, from: f64, to: f64, n: usize) -> Result<Axis> {
        check_count(key, n)?;
        if !(from.is_finite() && to.is_finite() && from > 0.0 && to > 0.0) {
            return Err(axis_err(key, "a log axis needs from > 0 and to > 0"));
        }
        let values = crate::grid::log(from, to, n);
        Ok(Axis {
            key: key.to_string(),
            values,
            scale: Scale::Log,
        })
    }

    /// An explicit list of finite values, without repeats.
    pub fn list(key: &str, values: Vec<f64>) -> Result<Axis> {
        check_count(key, values.len())?;
        if values.iter().any(|v| !v.is_finite()) {
            return Err(axis_err(key, "every value must be a finite number"));
        }
        for (i, a) in values.iter().enumerate() {
            if values[..i].contains(a) {
                return Err(axis_err(key, format!("the value {a} is listed twice")));
            }
        }
        Ok(Axis {
            key: key.to_string(),
            values,
            scale: Scale::List,
        })
    }
}

fn axis_err(key: &str, m: impl Into<String>) -> Error {
    Error::Invalid {
        key: format!("axis {key}"),
        message: m.into(),
    }
}

fn check_count(key: &str, n: usize) -> Result<()> {
    if n == 0 || n > MAX_AXIS_POINTS {
        return Err(axis_err(
            key,
            format!("n = {n}: must be in [1, {MAX_AXIS_POINTS}]"),
        ));
    }
    Ok(())
}

/// The points of a sweep: every combination of the axes' values, the first axis varying
/// slowest (the canonical order of `points.csv`).
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// 1-3 axes with distinct keys.
    pub axes: Vec<Axis>,
}

impl Grid {
    /// A grid of 1-3 axes with distinct keys and at most [`MAX_POINTS`] points.
    pub fn new(axes: Vec<Axis>) -> Result<Grid> {
        if axes.is_empty() || axes.len() > 3 {
            return Err(Error::Invalid {
                key: "axis".into(),
                message: format!("a sweep has 1 to 3 axes, not {}", axes.len()),
            });
        }
        for (i, a) in axes.iter().enumerate() {
            if axes[..i].iter().any(|b| b.key == a.key) {
                return Err(axis_err(&a.key, "the key has two axes"));
            }
        }
        let n = axes
            .iter()
            .try_fold(1usize, |acc, a| acc.checked_mul(a.values.len()));
        if n.is_none_or(|n| n > MAX_POINTS) {
            return Err(Error::Invalid {
                key: "axis".into(),
                message: format!("more than {MAX_POINTS} points"),
            });
        }
        Ok(Grid { axes })
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// Never true (a grid has at least one point).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The axis indices of point `i` (first axis slowest).
    pub fn indices(&self, mut i: usize) -> Vec<usize> {
        let mut idx = vec![0; self.axes.len()];
        for (k, a) in self.axes.iter().enumerate().rev() {
            idx[k] = i % a.values.len();
            i /= a.values.len();
        }
        idx
    }

    /// The axis values of point `i`.
    pub fn coords(&self, i: usize) -> Vec<f64> {
        self.indices(i)
            .iter()
            .zip(&self.axes)
            .map(|(&k, a)| a.values[k])
            .collect()
    }
}

/// A deterministic slice of a sweep for one process of a cluster job. Points are grouped in
/// consecutive blocks of `batch` (the lockstep batches of a spin-only sweep, 1 otherwise);
/// block `k` belongs to shard `index` of `count` when `k % count == index - 1` (round robin,
/// so every shard gets points from every part of the grid and similar cost). A point's
/// result depends on its block only, so shards, threads and resumptions give the same
/// numbers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based index.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
    /// Points per block (>= 1).
    pub batch: usize,
}

impl Shard {
    /// The whole sweep, one point per block.
    pub const ALL: Shard = Shard {
        index: 1,
        count: 1,
        batch: 1,
    };

    /// Shard `index` of `count` (1 <= index <= count), one point per block.
    pub fn new(index: usize, count: usize) -> Result<Shard> {
        if count == 0 || index == 0 || index > count {
            return Err(Error::Argument(format!(
                "shard {index}/{count}: I/N needs 1 <= I <= N"
            )));
        }
        Ok(Shard {
            index,
            count,
            batch: 1,
        })
    }

    /// The same shard with blocks of `batch` points (at least 1).
    pub fn with_batch(self, batch: usize) -> Shard {
        Shard {
            batch: batch.max(1),
            ..self
        }
    }

    /// Whether point `i` is in the shard.
    pub fn contains(&self, i: usize) -> bool {
        (i / self.batch) % self.count == self.index - 1
    }

    /// The shard's points of a grid of `n`, in canonical order.
    pub fn points(&self, n: usize) -> Vec<usize> {
        (0..n).filter(|&i| self.contains(i)).collect()
    }

    /// The shard's blocks of a grid of `n`: the point indices of each, in canonical order.
    pub fn blocks(&self, n: usize) -> Vec<Vec<usize>> {
        let nb = n.div_ceil(self.batch);
        (self.index - 1..nb)
            .step_by(self.count)
            .map(|k| (k * self.batch..((k + 1) * self.batch).min(n)).collect())
            .collect()
    }
}

/// Points integrated in lockstep per block in a spin-only sweep (as `milank map`,
/// [`crate::analysis::obliquity_map::MAP_LANES`]).
pub const SWEEP_LANES: usize = crate::analysis::obliquity_map::MAP_LANES;

/// A group of quantities measured at each point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Record {
    /// Obliquity min, max, amplitude.
    Obliquity,
    /// Eccentricity min, max.
    Eccentricity,
    /// Inclination min, max.
    Inclination,
    /// `psi + Omega`: libration centre and half-width, or circulation.
    Libration,
    /// The obliquity's leading frequency.
    ObliquityFrequency,
    /// Divergence of a twin run (finite-time Lyapunov estimate).
    Chaos,
}

impl Record {
    /// Every group, in column order.
    pub const ALL: [Record; 6] = [
        Record::Obliquity,
        Record::Eccentricity,
        Record::Inclination,
        Record::Libration,
        Record::ObliquityFrequency,
        Record::Chaos,
    ];

    /// The sweep-file spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Record::Obliquity => "obliquity",
            Record::Eccentricity => "e",
            Record::Inclination => "inc",
            Record::Libration => "libration",
            Record::ObliquityFrequency => "obliquity_frequency",
            Record::Chaos => "chaos",
        }
    }

    /// Parses the sweep-file spelling.
    pub fn parse(s: &str) -> Option<Record> {
        Record::ALL.into_iter().find(|r| r.as_str() == s)
    }

    /// The quantities (column names without the model prefix).
    pub fn columns(self) -> &'static [&'static str] {
        match self {
            Record::Obliquity => &[
                "obliquity_min_deg",
                "obliquity_max_deg",
                "obliquity_amplitude_deg",
            ],
            Record::Eccentricity => &["e_min", "e_max"],
            Record::Inclination => &["inc_min_deg", "inc_max_deg"],
            Record::Libration => &[
                "psi_plus_longa_circulates",
                "psi_plus_longa_center_deg",
                "psi_plus_longa_half_width_deg",
            ],
            Record::ObliquityFrequency => &["obliquity_freq_arcsec_yr", "obliquity_period_yr"],
            Record::Chaos => &[
                "divergence_max_deg",
                "divergence_time_yr",
                "lyapunov_per_myr",
            ],
        }
    }
}

/// The twin run of [`Record::Chaos`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChaosSettings {
    /// The twin's initial obliquity minus the point's, deg (> 0; far above the integrator's
    /// tolerance, far below any physical scale).
    pub delta_obliquity_deg: f64,
    /// Separation that counts as divergence, deg.
    pub threshold_deg: f64,
}

impl Default for ChaosSettings {
    fn default() -> Self {
        ChaosSettings {
            delta_obliquity_deg: 1e-4,
            threshold_deg: 1.0,
        }
    }
}

/// What a sweep measures, and under which models.
#[derive(Debug, Clone, PartialEq)]
pub struct Measure {
    /// Index of the recorded body (it has a spin).
    pub body: usize,
    /// The models, in column order (distinct).
    pub models: Vec<Model>,
    /// The groups, in column order (distinct).
    pub records: Vec<Record>,
    /// The twin run of [`Record::Chaos`].
    pub chaos: ChaosSettings,
}

/// Quantities compared between models (column suffixes).
pub const DIFF_COLUMNS: [&str; 2] = ["obliquity_amplitude_deg", "obliquity_freq_rel"];

impl Measure {
    /// The reference model of the differences: N-body if present, else the last model.
    pub fn reference(&self) -> Option<Model> {
        if self.models.len() < 2 {
            return None;
        }
        if self.models.contains(&Model::Nbody) {
            Some(Model::Nbody)
        } else {
            self.models.last().copied()
        }
    }

    /// Quantity columns of one model (without prefix).
    pub fn quantity_columns(&self) -> Vec<&'static str> {
        self.records
            .iter()
            .flat_map(|r| r.columns())
            .copied()
            .collect()
    }

    /// Every result column after the axes: per model `<m>_status`, `<m>_<quantity>`...,
    /// then the differences `<m>_minus_<ref>_<quantity>`.
    pub fn columns(&self) -> Vec<String> {
        let mut c = Vec::new();
        for m in &self.models {
            c.push(format!("{}_status", m.as_str()));
            for q in self.quantity_columns() {
                c.push(format!("{}_{q}", m.as_str()));
            }
        }
        if let Some(r) = self.reference() {
            for m in self.models.iter().filter(|m| **m != r) {
                for d in DIFF_COLUMNS {
                    c.push(format!("{}_minus_{}_{d}", m.as_str(), r.as_str()));
                }
            }
        }
        c
    }
}

/// How a point's run under one model ended.
#[derive(Debug, Clone, PartialEq)]
pub enum PointStatus {
    /// Reached the end; every quantity measured.
    Ok,
    /// Ended early ([`crate::simulate::Stop`]): no quantities (a partial span would mislead).
    Stopped(Stop),
}

impl PointStatus {
    /// `ok`, `stopped at <t> yr: <reason>` or `failed at <t> yr: <message>` (the CSV cell).
    pub fn cell(&self) -> String {
        match self {
            PointStatus::Ok => "ok".into(),
            PointStatus::Stopped(s) => {
                let kind = match s.cause {
                    StopCause::Stopped(_) => "stopped",
                    StopCause::Failed(_) => "failed",
                };
                format!("{kind} at {} yr: {}", s.t_yr, s.reason())
            }
        }
    }
}

/// One model's outcome at a point: status and quantities (None: not measurable, such as the
/// centre of a circulating angle or a divergence that never reached the threshold).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelOutcome {
    /// How the run ended.
    pub status: PointStatus,
    /// Values in [`Measure::quantity_columns`] order.
    pub values: Vec<Option<f64>>,
}

/// The orbit of one model shared by every point of a spin-only sweep, with the recorded
/// body's orbit rows at the output times.
pub struct SharedOrbit {
    /// None when the orbit stopped before its first output.
    source: Option<OrbitSource>,
    times: Vec<f64>,
    rows: Vec<OrbitRow>,
    stop: Option<Stop>,
}

impl SharedOrbit {
    /// The orbit of `sys` under `settings.model`, once.
    pub fn new(sys: &System, settings: &RunSettings, body: usize) -> Result<SharedOrbit> {
        let mut source = match OrbitSource::new(sys, settings, Reuse::Shared, &mut |_| {}) {
            Ok(s) => s,
            Err(e @ (Error::Stopped { .. } | Error::Integration { .. })) => {
                return Ok(SharedOrbit::stopped(Stop::from_error(e)?))
            }
            Err(e) => return Err(e),
        };
        let stop = match &source {
            OrbitSource::Nbody(nb) => nb.stop.clone(),
            _ => None,
        };
        let times = source.usable_times(&settings.output_times());
        let mut rows = source.rows(&times, true, &mut |_| {})?;
        Ok(SharedOrbit {
            source: Some(source),
            times,
            rows: std::mem::take(&mut rows[body]),
            stop,
        })
    }

    fn stopped(stop: Stop) -> SharedOrbit {
        SharedOrbit {
            source: None,
            times: Vec::new(),
            rows: Vec::new(),
            stop: Some(stop),
        }
    }

    /// Why the shared orbit ended early, if it did.
    pub fn stop(&self) -> Option<&Stop> {
        self.stop.as_ref()
    }
}

/// The value of `$r` (a `Result`), or, when it is a stop or an integration failure, an
/// early `return Ok` of the point's outcome with that stop (`$none` makes the outcome).
macro_rules! or_stopped {
    ($r:expr, $none:expr) => {
        match catch_stop($r)? {
            Ok(v) => v,
            Err(stop) => return Ok($none(PointStatus::Stopped(stop))),
        }
    };
}

/// Runs point `sys` under `settings` (its model) and measures the recorded body. With
/// `shared`, only the body's spin is integrated, on that orbit; otherwise the point runs its
/// own orbit as `milank run` does. Stops and integration failures become
/// [`PointStatus::Stopped`]; any other error is returned.
pub fn evaluate(
    sys: &System,
    settings: &RunSettings,
    measure: &Measure,
    shared: Option<&SharedOrbit>,
) -> Result<ModelOutcome> {
    match shared {
        Some(sh) => evaluate_on_shared(sys, settings, measure, sh),
        None => evaluate_own_orbit(sys, settings, measure),
    }
}

/// The outcome of a point with no values.
fn no_values(measure: &Measure, status: PointStatus) -> ModelOutcome {
    ModelOutcome {
        status,
        values: vec![None; measure.quantity_columns().len()],
    }
}

/// [`evaluate`] on a shared orbit: the body's spin (and its twin) only.
fn evaluate_on_shared(
    sys: &System,
    settings: &RunSettings,
    measure: &Measure,
    sh: &SharedOrbit,
) -> Result<ModelOutcome> {
    let j = measure.body;
    let none = |status| no_values(measure, status);
    let src = match (&sh.stop, &sh.source) {
        (None, Some(src)) => src,
        (Some(stop), _) => return Ok(none(PointStatus::Stopped(stop.clone()))),
        (None, None) => return Err(Error::Argument("sweep: no shared orbit".into())),
    };
    let opts = spin_options(settings.tolerance);
    let (p, init) = src.spin_start(sys, j)?;
    let run = |init: SpinState| -> Result<Vec<SpinSample>> {
        let mut h = src.shared_history()?;
        integrate_spin(h.as_mut(), j, &p, init, 0.0, &sh.times, opts)
    };
    let spin = or_stopped!(run(init), none);
    let twin = if measure.records.contains(&Record::Chaos) {
        Some(or_stopped!(run(twin_state(init, &measure.chaos)), none))
    } else {
        None
    };
    Ok(ModelOutcome {
        status: PointStatus::Ok,
        values: measure_series(measure, settings, &sh.rows, &spin, twin.as_deref()),
    })
}

/// [`evaluate`] of a point that runs its own orbit, as `milank run` does (and the twin's
/// spin on the same orbit).
fn evaluate_own_orbit(
    sys: &System,
    settings: &RunSettings,
    measure: &Measure,
) -> Result<ModelOutcome> {
    let j = measure.body;
    let none = |status| no_values(measure, status);
    let mut source = or_stopped!(
        OrbitSource::new(sys, settings, Reuse::Once, &mut |_| {}),
        none
    );
    let res = or_stopped!(run_on(sys, settings, &mut source, &mut |_| {}), none);
    if let Some(stop) = res.stop {
        return Ok(none(PointStatus::Stopped(stop)));
    }
    let series = &res.bodies[j];
    let spin = series.spin.as_deref().unwrap_or(&[]);
    let twin = if measure.records.contains(&Record::Chaos) {
        let (p, init) = source.spin_start(sys, j)?;
        let times: Vec<f64> = spin.iter().map(|s| s.t_yr).collect();
        let mut h = source.history(false)?;
        let twin0 = twin_state(init, &measure.chaos);
        let opts = spin_options(settings.tolerance);
        let r = integrate_spin(h.as_mut(), j, &p, twin0, 0.0, &times, opts);
        Some(or_stopped!(r, none))
    } else {
        None
    };
    Ok(ModelOutcome {
        status: PointStatus::Ok,
        values: measure_series(measure, settings, &series.orbit, spin, twin.as_deref()),
    })
}

/// Runs the points `systems` of one block of a spin-only sweep in lockstep on the shared
/// orbit ([`crate::spin::integrate_spin_lanes`]: the orbit sampled once per stage for all,
/// the step chosen by the worst lane, Dormand-Prince 5(4)), one outcome per point: each
/// equal to its one-point run to the integrator's tolerance.
pub fn evaluate_block(
    systems: &[&System],
    settings: &RunSettings,
    measure: &Measure,
    shared: &SharedOrbit,
) -> Result<Vec<ModelOutcome>> {
    let j = measure.body;
    let none = |status: PointStatus| ModelOutcome {
        status,
        values: vec![None; measure.quantity_columns().len()],
    };
    let all = |status: PointStatus| Ok(vec![none(status); systems.len()]);
    let src = match (&shared.stop, &shared.source) {
        (None, Some(src)) => src,
        (Some(stop), _) => return all(PointStatus::Stopped(stop.clone())),
        (None, None) => return Err(Error::Argument("sweep: no shared orbit".into())),
    };
    let mut lanes = Vec::with_capacity(systems.len());
    for sys in systems {
        let (params, init) = src.spin_start(sys, j)?;
        lanes.push(SpinLane { params, init });
    }
    let opts = crate::integrate::Options {
        method: LANE_METHOD,
        ..spin_options(settings.tolerance)
    };
    let run = |lanes: &[SpinLane]| -> Result<Vec<Vec<SpinSample>>> {
        let mut h = src.shared_history()?;
        let run = LaneRun {
            body: j,
            lanes,
            t0_yr: 0.0,
            t_out_yr: &shared.times,
            opts,
        };
        integrate_spin_lanes(h.as_mut(), run)
    };
    let spins = match catch_stop(run(&lanes))? {
        Ok(s) => s,
        Err(stop) => return all(PointStatus::Stopped(stop)),
    };
    let twins = if measure.records.contains(&Record::Chaos) {
        let tl: Vec<SpinLane> = lanes
            .iter()
            .map(|l| SpinLane {
                params: l.params,
                init: twin_state(l.init, &measure.chaos),
            })
            .collect();
        match catch_stop(run(&tl))? {
            Ok(s) => Some(s),
            Err(stop) => return all(PointStatus::Stopped(stop)),
        }
    } else {
        None
    };
    Ok(spins
        .iter()
        .enumerate()
        .map(|(k, spin)| ModelOutcome {
            status: PointStatus::Ok,
            values: measure_series(
                measure,
                settings,
                &shared.rows,
                spin,
                twins.as_ref().map(|t| t[k].as_slice()),
            ),
        })
        .collect())
}

/// `Ok(Ok(x))` for a value, `Ok(Err(stop))` for a stop or an integration failure, `Err` for
/// any other error (bad input, an interrupt).
fn catch_stop<T>(r: Result<T>) -> Result<std::result::Result<T, Stop>> {
    match r {
        Ok(x) => Ok(Ok(x)),
        Err(e @ (Error::Stopped { .. } | Error::Integration { .. })) => {
            Ok(Err(Stop::from_error(e)?))
        }
        Err(e) => Err(e),
    }
}

fn twin_state(init: SpinState, chaos: &ChaosSettings) -> SpinState {
    let eps = init.obliquity_rad() + chaos.delta_obliquity_deg / DEG_PER_RAD;
    SpinState::from_angles(eps, init.psi_rad())
}

/// The quantities of [`Measure::quantity_columns`] from a body's orbit rows and spin samples
/// (one per output time), and the twin's spin for [`Record::Chaos`].
pub fn measure_series(
    measure: &Measure,
    settings: &RunSettings,
    orbit: &[OrbitRow],
    spin: &[SpinSample],
    twin: Option<&[SpinSample]>,
) -> Vec<Option<f64>> {
    let mut v = Vec::new();
    for r in &measure.records {
        match r {
            Record::Obliquity => {
                let (lo, hi) = min_max(spin.iter().map(|s| s.obliquity_rad * DEG_PER_RAD));
                v.extend([lo, hi, lo.zip(hi).map(|(l, h)| h - l)]);
            }
            Record::Eccentricity => {
                let (lo, hi) = min_max(orbit.iter().map(|o| o.elements().0));
                v.extend([lo, hi]);
            }
            Record::Inclination => {
                let (lo, hi) = min_max(orbit.iter().map(|o| o.elements().1 * DEG_PER_RAD));
                v.extend([lo, hi]);
            }
            Record::Libration => v.extend(libration(orbit, spin)),
            Record::ObliquityFrequency => {
                let w = leading_frequency(spin, settings.output_years);
                v.extend([w, w.map(|w| 360.0 * 3600.0 / w)]);
            }
            Record::Chaos => v.extend(divergence(spin, twin.unwrap_or(&[]), &measure.chaos)),
        }
    }
    v
}

fn min_max(x: impl Iterator<Item = f64>) -> (Option<f64>, Option<f64>) {
    let mut lo: Option<f64> = None;
    let mut hi: Option<f64> = None;
    for v in x {
        lo = Some(lo.map_or(v, |l| l.min(v)));
        hi = Some(hi.map_or(v, |h| h.max(v)));
    }
    (lo, hi)
}

/// [circulates (0 or 1), centre deg, half-width deg] of `psi + Omega`.
fn libration(orbit: &[OrbitRow], spin: &[SpinSample]) -> [Option<f64>; 3] {
    let angles: Vec<f64> = spin
        .iter()
        .zip(orbit)
        .map(|(s, o)| s.psi_rad + o.elements().2)
        .collect();
    match classify_libration(&angles) {
        Ok(Libration::Circulates) => [Some(1.0), None, None],
        Ok(Libration::Librates {
            center_rad,
            half_width_rad,
        }) => [
            Some(0.0),
            Some(center_rad * DEG_PER_RAD),
            Some(half_width_rad * DEG_PER_RAD),
        ],
        Err(_) => [None, None, None],
    }
}

/// |frequency| of the obliquity's leading spectral line, arcsec/yr, from the uniformly
/// sampled part of the series (a final sample at the run's end off the cadence is left out).
fn leading_frequency(spin: &[SpinSample], dt_yr: f64) -> Option<f64> {
    let n = spin
        .windows(2)
        .position(|w| ((w[1].t_yr - w[0].t_yr).abs() - dt_yr).abs() > 1e-9 * dt_yr)
        .map_or(spin.len(), |k| k + 1);
    let x = &spin[..n];
    if x.len() < 16 {
        return None;
    }
    let mean = x.iter().map(|s| s.obliquity_rad).sum::<f64>() / x.len() as f64;
    let z: Vec<Complex64> = x
        .iter()
        .map(|s| Complex64::new(s.obliquity_rad - mean, 0.0))
        .collect();
    let peaks = frequency_analysis(&z, dt_yr, 1).ok()?;
    let w = peaks.first()?.freq_arcsec_yr.abs();
    // A zero frequency is a constant: no line.
    (w > 0.0 && w.is_finite()).then_some(w)
}

/// [max separation deg, first time above the threshold yr, Lyapunov estimate per Myr].
fn divergence(spin: &[SpinSample], twin: &[SpinSample], chaos: &ChaosSettings) -> [Option<f64>; 3] {
    if spin.len() < 2 || twin.len() != spin.len() {
        return [None, None, None];
    }
    let d0 = chaos.delta_obliquity_deg;
    let sep: Vec<(f64, f64)> = spin
        .iter()
        .zip(twin)
        .map(|(a, b)| {
            (
                a.t_yr.abs(),
                ((b.obliquity_rad - a.obliquity_rad) * DEG_PER_RAD).abs(),
            )
        })
        .collect();
    let max = sep.iter().map(|s| s.1).fold(0.0, f64::max);
    let time = sep
        .iter()
        .find(|s| s.1 > chaos.threshold_deg)
        .map(|s| s.0 * spin[1].t_yr.signum());
    let span = sep.last().map_or(0.0, |s| s.0);
    // Fast Lyapunov indicator over the span (largest ln(d/d0) reached), per unit time.
    let fli = sep
        .iter()
        .filter(|s| s.1 > 0.0)
        .map(|s| (s.1 / d0).ln())
        .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))));
    let lyap = fli.filter(|_| span > 0.0).map(|f| f / span * 1e6);
    [Some(max), time, lyap]
}

/// The differences between each model and the reference ([`Measure::reference`]), in
/// column order: per other model [amplitude difference deg, relative frequency difference].
pub fn differences(measure: &Measure, outcomes: &[ModelOutcome]) -> Vec<Option<f64>> {
    let Some(r) = measure.reference() else {
        return Vec::new();
    };
    let cols = measure.quantity_columns();
    let get = |k: usize, name: &str| -> Option<f64> {
        let o = &outcomes[k];
        if o.status != PointStatus::Ok {
            return None;
        }
        cols.iter()
            .position(|c| *c == name)
            .and_then(|i| o.values[i])
    };
    let kr = measure.models.iter().position(|m| *m == r).unwrap_or(0);
    let mut v = Vec::new();
    for (k, _) in measure.models.iter().enumerate().filter(|(_, m)| **m != r) {
        let amp = get(k, "obliquity_amplitude_deg")
            .zip(get(kr, "obliquity_amplitude_deg"))
            .map(|(a, b)| a - b);
        let freq = get(k, "obliquity_freq_arcsec_yr")
            .zip(get(kr, "obliquity_freq_arcsec_yr"))
            .map(|(a, b)| (a - b) / b);
        v.extend([amp, freq]);
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t_yr: f64, obliquity_rad: f64) -> SpinSample {
        SpinSample {
            t_yr,
            obliquity_rad,
            psi_rad: 0.0,
            precession_rate_rad_yr: 0.0,
            state: SpinState::from_angles(obliquity_rad, 0.0),
        }
    }

    #[test]
    fn grid_order_is_first_axis_slowest_and_shards_partition_it() {
        let g = Grid::new(vec![
            Axis::list("a", vec![1.0, 2.0]).unwrap(),
            Axis::linear("b", 0.0, 1.0, 3).unwrap(),
        ])
        .unwrap();
        let pts: Vec<Vec<f64>> = (0..g.len()).map(|i| g.coords(i)).collect();
        assert_eq!(pts[0], vec![1.0, 0.0]);
        assert_eq!(pts[1], vec![1.0, 0.5]);
        assert_eq!(pts[3], vec![2.0, 0.0]);
        let mut all: Vec<usize> = (1..=4)
            .flat_map(|k| Shard::new(k, 4).unwrap().points(g.len()))
            .collect();
        all.sort();
        assert_eq!(all, (0..g.len()).collect::<Vec<_>>());
        assert!(Shard::new(0, 3).is_err() && Shard::new(4, 3).is_err());
    }

    #[test]
    fn log_axis_ends_exactly_and_is_geometric() {
        let a = Axis::log("p", 0.3, 3.0, 5).unwrap();
        assert_eq!(a.values[0], 0.3);
        assert_eq!(a.values[4], 3.0);
        let r = 10f64.powf(0.25);
        for w in a.values.windows(2) {
            assert!((w[1] / w[0] - r).abs() < 1e-12);
        }
        assert!(Axis::log("p", 0.0, 3.0, 5).is_err());
        assert!(Axis::list("p", vec![1.0, 1.0]).is_err());
    }

    #[test]
    fn divergence_recovers_an_exponential_rate_and_a_threshold_time() {
        // Oracle: d(t) = d0 exp(lambda t), so ln(d/d0)/t = lambda at every t.
        let chaos = ChaosSettings::default();
        let lambda_per_yr = 2.0e-5; // 20 per Myr
        let d0 = chaos.delta_obliquity_deg / DEG_PER_RAD;
        let n = 1001;
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for k in 0..n {
            let t = 500.0 * k as f64;
            a.push(sample(t, 0.4));
            b.push(sample(t, 0.4 + d0 * (lambda_per_yr * t).exp()));
        }
        let [max, time, lyap] = divergence(&a, &b, &chaos);
        let lyap = lyap.unwrap();
        assert!((lyap - 20.0).abs() < 1e-6, "{lyap}");
        // First time above 1 deg: ln(1 / 1e-4) / lambda = 460517 yr, on the 500-yr grid.
        let t_cross = (1.0 / chaos.delta_obliquity_deg).ln() / lambda_per_yr;
        let time = time.unwrap();
        assert!(time >= t_cross && time - t_cross <= 500.0, "{time}");
        assert!(max.unwrap() > 1.0);
    }

    #[test]
    fn a_linear_separation_gives_a_small_estimate_that_falls_with_the_span() {
        // Regular motion: d = d0 (1 + c t); the estimate is ln(1 + c T) / T.
        let chaos = ChaosSettings::default();
        let d0 = chaos.delta_obliquity_deg / DEG_PER_RAD;
        let est = |span: f64| {
            let (mut a, mut b) = (Vec::new(), Vec::new());
            for k in 0..=1000 {
                let t = span * k as f64 / 1000.0;
                a.push(sample(t, 0.4));
                b.push(sample(t, 0.4 + d0 * (1.0 + 1e-4 * t)));
            }
            divergence(&a, &b, &chaos)[2].unwrap()
        };
        let (short, long) = (est(1e5), est(1e6));
        let expect = (1.0f64 + 1e-4 * 1e6).ln() / 1e6 * 1e6;
        assert!((long - expect).abs() < 1e-9, "{long} vs {expect}");
        assert!(long < short);
    }

    #[test]
    fn leading_frequency_of_a_sinusoid() {
        // Oracle: eps(t) = 0.4 + 0.01 sin(w t) with w = 30 arcsec/yr.
        let w_arcsec = 30.0;
        let w = w_arcsec / crate::constants::ARCSEC_PER_RAD;
        let s: Vec<SpinSample> = (0..4000)
            .map(|k| {
                let t = 100.0 * k as f64;
                sample(t, 0.4 + 0.01 * (w * t).sin())
            })
            .collect();
        let got = leading_frequency(&s, 100.0).unwrap();
        // NAFF finds a line to a small fraction of the resolution 2 pi / T (here 3.24
        // arcsec/yr); 1e-4 of it is 3.2e-4 arcsec/yr.
        let resolution = 1_296_000.0 / (100.0 * 3999.0);
        assert!((got - w_arcsec).abs() < 1e-4 * resolution, "{got}");
        // A constant has no line.
        let c: Vec<SpinSample> = (0..100).map(|k| sample(k as f64, 0.4)).collect();
        assert!(leading_frequency(&c, 1.0).is_none());
    }
}
