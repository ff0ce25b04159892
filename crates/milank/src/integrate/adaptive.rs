//! The adaptive step loop shared by the embedded Runge-Kutta pairs of this module
//! ([`super::dopri5`], [`super::dop853`]).
//!
//! # Method
//! One driver, generic over an [`EmbeddedPair`] (its stages, error norm, step-size
//! controller and dense output), advances `dy/dt = f(t, y)` in steps of signed size `h`:
//!
//! 1. Trial step: `h` is clamped to `h_max`, and stretched or shortened to land exactly on
//!    `t_end` when it would reach within a relative `1e-12` of it. A trial step below
//!    `1e-14 max(|t|, 1)` is an error (the problem may be stiff or singular).
//! 2. The pair attempts the step and returns its error norm `err` (scaled so that
//!    `err <= 1` meets the tolerances `atol + rtol max(|y_old|, |y_new|)`). A non-finite
//!    stage or solution quarters `h` and retries, at most 60 times in a row.
//! 3. `err <= 1` accepts: the pair builds the dense output of the step (it may still find
//!    f at the new point non-finite, which retries as in 2), the new point and its
//!    derivative (first-same-as-last) become current, and the next step is `h * fac` with
//!    the pair's controller factor `fac` (at most 1 right after a rejection). A step that
//!    was only shortened to hit `t_end` keeps the controller's previous, longer step.
//!    `err > 1` rejects and retries with the pair's (smaller) rejection factor.
//!
//! The starting step size, unless given, is the rule of Hairer, Nørsett & Wanner, *Solving
//! Ordinary Differential Equations I*, 2nd ed. (Springer 1993), Sect. II.4 ("starting step
//! size"): with `sk_i = atol + rtol |y0_i|` and RMS norms,
//! `d0 = ||y0 / sk||`, `d1 = ||f(t0, y0) / sk||`, `h0 = 0.01 d0 / d1` (1e-6 when either is
//! below 1e-10), one explicit Euler step of `h0` for `d2 = ||(f(t0 + h0, y0 + h0 f0) - f0) /
//! sk|| / h0`, then `h1 = (0.01 / max(d1, d2))^(1/q)` (or `max(1e-6, 1e-3 h0)` when both
//! are below 1e-15) and `h = min(100 h0, h1, h_max)`, where `q` is
//! [`EmbeddedPair::ORDER`], the power of `h` in the pair's error estimate (the `IORD` of the
//! codes DOPRI5 and DOP853: 5 and 8).
//!
//! Validity: as for the pairs, smooth non-stiff problems. The loop is the one of the codes
//! DOPRI5 and DOP853 (Hairer et al., Sect. II.4-II.10) apart from the non-finite retries
//! and the `t_end` handling described above.

use super::dense::DenseSegment;
use super::{OdeSystem, Options};
use crate::error::{Error, Result};

/// Quarterings tried on a non-finite stage before giving up.
const MAX_NONFINITE_RETRIES: u32 = 60;
/// Step-size factor after a non-finite attempt.
const NONFINITE_SHRINK: f64 = 0.25;
/// A trial step within this relative slack of the remaining interval lands on `t_end`.
const LAST_STEP_SLACK: f64 = 1e-12;
/// Smallest step size relative to `max(|t|, 1)`.
const H_MIN_REL: f64 = 1e-14;
/// Starting step (Hairer et al. II.4): norms below this count as zero for `h0`...
const START_NORM_TINY: f64 = 1e-10;
/// ...which then takes this value.
const START_H0_DEFAULT: f64 = 1e-6;
/// Fraction of the natural scale `d0 / d1` (and of `1 / max(d1, d2)`) taken as the step.
const START_FRACTION: f64 = 0.01;
/// Derivative norms below this count as zero for `h1`...
const START_DERIV_TINY: f64 = 1e-15;
/// ...which then is this fraction of `h0`...
const START_H1_FRACTION: f64 = 1e-3;
/// ...and at least this.
const START_H1_MIN: f64 = 1e-6;
/// The starting step is at most this multiple of `h0`.
const START_GROWTH_MAX: f64 = 100.0;
/// Fallback starting step when the rule yields no positive finite value.
const START_FALLBACK: f64 = 1e-6;

/// One embedded Runge-Kutta pair as seen by the [`Adaptive`] driver: its stage storage and
/// step-size controller state, its attempted step, controller, dense output and
/// first-same-as-last stage. Implemented by [`super::dopri5::Dopri5Pair`] and
/// [`super::dop853::Dop853Pair`].
pub trait EmbeddedPair {
    /// The power of `h` in the error estimate (`q` of the starting-step rule, see the module
    /// documentation).
    const ORDER: u32;

    /// Stage storage for a state of `n` components.
    fn with_dim(n: usize) -> Self;

    /// Attempts the trial step: all stages, the propagated solution in `core.ynew`, the
    /// right-hand-side count in `core.n_rhs`. Returns the error norm, non-finite when a stage
    /// or the solution is.
    fn attempt<S: OdeSystem + ?Sized>(&mut self, trial: Trial<'_, S>) -> f64;

    /// Step-size factor after accepting a step with error norm `err <= 1`.
    fn accept_factor(&self, err: f64) -> f64;

    /// Step-size factor after rejecting a step with error norm `err > 1`.
    fn reject_factor(&self, err: f64) -> f64;

    /// Records an accepted step's error norm in the controller's memory (if it has one).
    fn record_accepted(&mut self, _err: f64) {}

    /// The dense output of the trial step once accepted (extra stages counted in
    /// `core.n_rhs`); `None` when f at the new point is not finite.
    fn dense_output<S: OdeSystem + ?Sized>(&mut self, trial: Trial<'_, S>) -> Option<DenseSegment>;

    /// Swaps f at the new point (first-same-as-last stage) into `core.k1`.
    fn swap_fsal(&mut self, core: &mut Core);
}

/// One trial step as the driver hands it to its pair: from the current point `(core.t,
/// core.y)` of signed size `h`, ending at `t_new` (`t_end` itself on the step that lands
/// there, else `core.t + h`), of the system `sys`.
pub struct Trial<'a, S: ?Sized> {
    pub(crate) core: &'a mut Core,
    pub(crate) sys: &'a mut S,
    pub(crate) h: f64,
    pub(crate) t_new: f64,
}

/// The state the driver shares with its pair: the current point, work vectors, step size,
/// settings, last dense segment and counters.
#[derive(Debug, Clone)]
pub struct Core {
    pub(crate) n: usize,
    pub(crate) t: f64,
    pub(crate) y: Vec<f64>,
    /// f(t, y) at the current point (first-same-as-last).
    pub(crate) k1: Vec<f64>,
    pub(crate) ytmp: Vec<f64>,
    pub(crate) ynew: Vec<f64>,
    pub(crate) h: f64,
    pub(crate) dir: f64,
    pub(crate) opts: Options,
    /// Components per lane of the error norm.
    pub(crate) lane: usize,
    pub(crate) last: Option<DenseSegment>,
    /// Storage of a released segment for the next one (empty when there is none).
    pub(crate) spare: Vec<f64>,
    pub(crate) n_rhs: u64,
    pub(crate) n_accepted: u64,
    pub(crate) n_rejected: u64,
}

impl Core {
    /// Checks the initial state and sets up the work vectors, integrating in the direction
    /// of `direction` (its sign); f at the start is not yet evaluated (`k1` and `h` are 0).
    pub(crate) fn new(t0: f64, y0: &[f64], direction: f64, opts: Options) -> Result<Self> {
        let n = y0.len();
        if y0.iter().any(|v| !v.is_finite()) || !t0.is_finite() {
            return Err(Error::Integration {
                t_yr: t0,
                message: "non-finite initial state".into(),
            });
        }
        let dir = if direction < 0.0 { -1.0 } else { 1.0 };
        let lane = super::lane_width(&opts, n)?;
        Ok(Core {
            n,
            t: t0,
            y: y0.to_vec(),
            k1: vec![0.0; n],
            ytmp: vec![0.0; n],
            ynew: vec![0.0; n],
            h: 0.0,
            dir,
            opts,
            lane,
            last: None,
            spare: Vec::new(),
            n_rhs: 0,
            n_accepted: 0,
            n_rejected: 0,
        })
    }

    /// Evaluates f at the start into `k1`: an error when it is not finite.
    fn evaluate_start<S: OdeSystem + ?Sized>(&mut self, sys: &mut S) -> Result<()> {
        sys.rhs(self.t, &self.y, &mut self.k1);
        self.n_rhs += 1;
        if self.k1.iter().any(|v| !v.is_finite()) {
            return Err(Error::Integration {
                t_yr: self.t,
                message: "non-finite derivative at the initial state".into(),
            });
        }
        Ok(())
    }

    /// The trial step of size `h` to `t_new` of `sys` from the current point.
    fn trial<'a, S: ?Sized>(&'a mut self, sys: &'a mut S, h: f64, t_new: f64) -> Trial<'a, S> {
        Trial {
            core: self,
            sys,
            h,
            t_new,
        }
    }

    /// Initial step size (Hairer et al. 1993, II.4, "starting step size") for an error
    /// estimate of order `order` in h.
    fn initial_step<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, order: u32) -> f64 {
        let n = self.n as f64;
        let (mut d0, mut d1) = (0.0, 0.0);
        for i in 0..self.n {
            let sk = self.opts.atol + self.opts.rtol * self.y[i].abs();
            d0 += (self.y[i] / sk).powi(2);
            d1 += (self.k1[i] / sk).powi(2);
        }
        d0 = (d0 / n).sqrt();
        d1 = (d1 / n).sqrt();
        let mut h0 = if d0 < START_NORM_TINY || d1 < START_NORM_TINY {
            START_H0_DEFAULT
        } else {
            START_FRACTION * d0 / d1
        };
        h0 = h0.min(self.opts.h_max);
        for i in 0..self.n {
            self.ytmp[i] = self.y[i] + self.dir * h0 * self.k1[i];
        }
        let mut f1 = vec![0.0; self.n];
        sys.rhs(self.t + self.dir * h0, &self.ytmp, &mut f1);
        self.n_rhs += 1;
        let mut d2 = 0.0;
        for i in 0..self.n {
            let sk = self.opts.atol + self.opts.rtol * self.y[i].abs();
            d2 += ((f1[i] - self.k1[i]) / sk).powi(2);
        }
        d2 = (d2 / n).sqrt() / h0;
        let h1 = if d1.max(d2) <= START_DERIV_TINY {
            (h0 * START_H1_FRACTION).max(START_H1_MIN)
        } else {
            (START_FRACTION / d1.max(d2)).powf(1.0 / f64::from(order))
        };
        let h = (START_GROWTH_MAX * h0).min(h1).min(self.opts.h_max);
        if h.is_finite() && h > 0.0 {
            self.dir * h
        } else {
            self.dir * START_FALLBACK
        }
    }

    /// The next trial step toward `t_end` and whether it lands there; `None` when `t_end`
    /// is reached (or behind); an error when the step underflows.
    fn trial_step(&self, t_end: f64) -> Result<Option<(f64, bool)>> {
        let remaining = t_end - self.t;
        if remaining * self.dir <= 0.0 {
            return Ok(None);
        }
        let mut h = self.h;
        if h.abs() > self.opts.h_max {
            h = self.opts.h_max * self.dir;
        }
        let mut last_step = false;
        if h.abs() >= remaining.abs() * (1.0 - LAST_STEP_SLACK) {
            h = remaining;
            last_step = true;
        }
        if h.abs() < H_MIN_REL * self.t.abs().max(1.0) {
            return Err(Error::Integration {
                t_yr: self.t,
                message: format!(
                    "step size {h:e} underflow (the problem may be stiff or singular)"
                ),
            });
        }
        Ok(Some((h, last_step)))
    }

    /// After a non-finite attempt of size `h`: counts it (an error after
    /// [`MAX_NONFINITE_RETRIES`] in a row) and shrinks the step.
    fn retry_nonfinite(&mut self, h: f64, nonfinite: &mut u32) -> Result<()> {
        *nonfinite += 1;
        if *nonfinite > MAX_NONFINITE_RETRIES {
            return Err(Error::Integration {
                t_yr: self.t,
                message: "the state became non-finite".into(),
            });
        }
        self.h = h * NONFINITE_SHRINK;
        self.n_rejected += 1;
        Ok(())
    }

    /// The step size after accepting a step of size `h` with controller factor `fac`.
    fn update_step_size(&mut self, h: f64, fac: f64, last_step: bool) {
        // Keep the controller's step when we only shortened it to hit t_end.
        if !last_step {
            self.h = h * fac;
        } else {
            self.h = (self.h.abs().max(h.abs() * fac.min(1.0))).min(self.opts.h_max) * self.dir;
        }
    }
}

/// An adaptive integrator of an [`EmbeddedPair`], holding its state between calls.
#[derive(Debug, Clone)]
pub struct Adaptive<P> {
    core: Core,
    pair: P,
}

impl<P: EmbeddedPair> Adaptive<P> {
    /// Starts from the point of `core` ([`Core::new`]): f there, the starting step size
    /// (`opts.h_init`, or the rule of the module documentation) and the pair's storage.
    /// [`super::Integrator::new`] is the constructor for users.
    pub(crate) fn start<S: OdeSystem + ?Sized>(sys: &mut S, mut core: Core) -> Result<Self> {
        core.evaluate_start(sys)?;
        let opts = core.opts;
        core.h = match opts.h_init {
            Some(h) => h.abs().min(opts.h_max) * core.dir,
            None => core.initial_step(sys, P::ORDER),
        };
        Ok(Adaptive {
            pair: P::with_dim(core.n),
            core,
        })
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.core.t
    }

    /// Current state.
    pub fn y(&self) -> &[f64] {
        &self.core.y
    }

    /// Derivative at the current state.
    pub fn dydt(&self) -> &[f64] {
        &self.core.k1
    }

    /// Step size that the next step will try.
    pub fn next_step_size(&self) -> f64 {
        self.core.h
    }

    /// The dense output of the last accepted step.
    pub fn last_segment(&self) -> Option<&DenseSegment> {
        self.core.last.as_ref()
    }

    /// Moves the dense output of the last accepted step out ([`Adaptive::last_segment`] is
    /// then `None` until the next step).
    pub fn take_last_segment(&mut self) -> Option<DenseSegment> {
        self.core.last.take()
    }

    /// Hands back a segment no longer needed: the next step builds its dense output in
    /// the segment's storage instead of allocating.
    pub fn recycle(&mut self, seg: DenseSegment) {
        self.core.spare = seg.into_storage();
    }

    /// Right-hand-side evaluations so far.
    pub fn n_rhs(&self) -> u64 {
        self.core.n_rhs
    }

    /// Accepted steps so far.
    pub fn n_accepted(&self) -> u64 {
        self.core.n_accepted
    }

    /// Rejected steps so far (error too large or a non-finite attempt).
    pub fn n_rejected(&self) -> u64 {
        self.core.n_rejected
    }

    /// Takes one accepted step, never past `t_end` (which must lie ahead in the direction
    /// of integration). Returns the new time.
    pub fn step<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t_end: f64) -> Result<f64> {
        let mut nonfinite = 0u32;
        let mut rejected_last = false;
        loop {
            let Some((h, last_step)) = self.core.trial_step(t_end)? else {
                return Ok(self.core.t);
            };
            let t_new = if last_step { t_end } else { self.core.t + h };
            let err = self.pair.attempt(self.core.trial(sys, h, t_new));
            if !err.is_finite() {
                self.core.retry_nonfinite(h, &mut nonfinite)?;
                rejected_last = true;
                continue;
            }
            if err <= 1.0 {
                let fac = self.pair.accept_factor(err);
                let fac = if rejected_last { fac.min(1.0) } else { fac };
                let Some(seg) = self.pair.dense_output(self.core.trial(sys, h, t_new)) else {
                    // f at the new point is not finite: retry shorter.
                    self.core.retry_nonfinite(h, &mut nonfinite)?;
                    rejected_last = true;
                    continue;
                };
                self.pair.record_accepted(err);
                self.accept(seg, h, t_new, fac, last_step);
                return Ok(self.core.t);
            }
            self.core.h = h * self.pair.reject_factor(err);
            self.core.n_rejected += 1;
            rejected_last = true;
        }
    }

    /// Moves to the new point of an accepted step of size `h` with dense output `seg`.
    fn accept(&mut self, seg: DenseSegment, h: f64, t_new: f64, fac: f64, last_step: bool) {
        let core = &mut self.core;
        if let Some(old) = core.last.replace(seg) {
            core.spare = old.into_storage();
        }
        std::mem::swap(&mut core.y, &mut core.ynew);
        self.pair.swap_fsal(core);
        core.t = t_new;
        core.update_step_size(h, fac, last_step);
        core.n_accepted += 1;
    }

    /// Integrates to `t_end` exactly, calling `on_step` with each accepted step's dense
    /// segment (in order). Stops with an error after `max_steps` steps.
    pub fn step_until<S, F>(&mut self, sys: &mut S, t_end: f64, mut on_step: F) -> Result<()>
    where
        S: OdeSystem + ?Sized,
        F: FnMut(&DenseSegment, &[f64]) -> Result<()>,
    {
        let mut count = 0u64;
        while (t_end - self.core.t) * self.core.dir > 0.0 {
            self.step(sys, t_end)?;
            count += 1;
            if let Some(seg) = &self.core.last {
                on_step(seg, &self.core.y)?;
            }
            if count > self.core.opts.max_steps {
                return Err(Error::Integration {
                    t_yr: self.core.t,
                    message: format!("more than {} steps", self.core.opts.max_steps),
                });
            }
        }
        Ok(())
    }
}
