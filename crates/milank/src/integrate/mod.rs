//! Ordinary differential equation integrators shared by the secular orbit model (RD4) and the
//! spin solver.
//!
//! - [`dopri5`]: the Dormand-Prince 5(4) embedded Runge-Kutta pair with adaptive step-size
//!   control and 4th-order continuous (dense) output (Dormand & Prince 1980, J. Comp. Appl.
//!   Math. 6, 19; dense output of Shampine 1986 as in Hairer, Nørsett & Wanner, *Solving ODEs
//!   I*, 2nd ed., Sect. II.5-6, code DOPRI5).
//! - [`dop853`]: the Dormand-Prince 8(5,3) pair (Prince & Dormand 1981, J. Comp. Appl. Math.
//!   7, 67; Hairer, Nørsett & Wanner, Sect. II.10, code DOP853) with 7th-order dense output.
//!   Fewer steps at tight tolerances (12 stages per step, 3 more for dense output).
//!
//! [`Integrator`] holds either, chosen by [`Options::method`], behind one interface, and is
//! how both are built ([`Integrator::new`]); both produce [`DenseSegment`]s, and
//! [`integrate_to_outputs`] samples either at given times through them. Both are one driver,
//! [`adaptive::Adaptive`] (step loop, starting step size of Hairer et al. II.4, failure
//! handling), over the pair's stages, error norm, controller and dense output.
//!
//! Both pairs go through one test, the checker of this module's `tests` (closed-form
//! oracles: exponential growth and decay, the harmonic oscillator, the first integrals of a
//! Kepler orbit, the observed order of convergence; bounds from each pair's order and the
//! requested tolerance).

pub mod adaptive;
pub mod dense;
pub mod dop853;
pub mod dopri5;

pub use dense::DenseSegment;
pub use dop853::Dop853;
pub use dopri5::Dopri5;

use crate::error::Result;
use adaptive::Adaptive;

/// A first-order system `dy/dt = f(t, y)`.
pub trait OdeSystem {
    /// Writes `f(t, y)` into `dydt`.
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]);
}

impl<F: FnMut(f64, &[f64], &mut [f64])> OdeSystem for F {
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        self(t, y, dydt)
    }
}

/// The embedded Runge-Kutta pair of an [`Integrator`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Dormand-Prince 5(4), 6 right-hand sides per step, 4th-order dense output.
    Dopri5,
    /// Dormand-Prince 8(5,3), 12 right-hand sides per step (+3 for dense output),
    /// 7th-order dense output.
    Dop853,
}

/// Integrator settings.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Relative tolerance per step (default 1e-10).
    pub rtol: f64,
    /// Absolute tolerance per step (default 1e-14).
    pub atol: f64,
    /// Largest step size magnitude (default: unlimited).
    pub h_max: f64,
    /// First step size magnitude (default: chosen automatically, Hairer et al. II.4).
    pub h_init: Option<f64>,
    /// Most steps allowed in one `step_until` call (default 1e8).
    pub max_steps: u64,
    /// The pair used by [`Integrator`] (default Dormand-Prince 5(4)).
    pub method: Method,
    /// Lanes: 0 (default) measures the error in one RMS norm over the whole state; `w > 0`
    /// splits the state into consecutive groups of `w` components (independent problems
    /// advanced in lockstep) and takes the largest of the groups' RMS norms, so every lane
    /// meets the tolerance as if it ran alone. The state length must be a multiple of `w`.
    pub lane_width: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            rtol: 1e-10,
            atol: 1e-14,
            h_max: f64::INFINITY,
            h_init: None,
            max_steps: 100_000_000,
            method: Method::Dopri5,
            lane_width: 0,
        }
    }
}

/// Either integrator, chosen by [`Options::method`], with their common interface.
#[derive(Debug, Clone)]
pub enum Integrator {
    /// Dormand-Prince 5(4).
    Dopri5(Box<Dopri5>),
    /// Dormand-Prince 8(5,3).
    Dop853(Box<Dop853>),
}

impl Integrator {
    /// Starts at `(t0, y0)`, integrating in the direction of `direction` (its sign).
    pub fn new<S: OdeSystem + ?Sized>(
        sys: &mut S,
        t0: f64,
        y0: &[f64],
        direction: f64,
        opts: Options,
    ) -> Result<Self> {
        let core = adaptive::Core::new(t0, y0, direction, opts)?;
        Ok(match opts.method {
            Method::Dopri5 => Integrator::Dopri5(Box::new(Adaptive::start(sys, core)?)),
            Method::Dop853 => Integrator::Dop853(Box::new(Adaptive::start(sys, core)?)),
        })
    }

    /// Takes one accepted step, never past `t_end`. Returns the new time.
    pub fn step<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t_end: f64) -> Result<f64> {
        match self {
            Integrator::Dopri5(i) => i.step(sys, t_end),
            Integrator::Dop853(i) => i.step(sys, t_end),
        }
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        match self {
            Integrator::Dopri5(i) => i.t(),
            Integrator::Dop853(i) => i.t(),
        }
    }

    /// Current state.
    pub fn y(&self) -> &[f64] {
        match self {
            Integrator::Dopri5(i) => i.y(),
            Integrator::Dop853(i) => i.y(),
        }
    }

    /// The dense output of the last accepted step.
    pub fn last_segment(&self) -> Option<&DenseSegment> {
        match self {
            Integrator::Dopri5(i) => i.last_segment(),
            Integrator::Dop853(i) => i.last_segment(),
        }
    }

    /// Moves the dense output of the last accepted step out (see
    /// [`Adaptive::take_last_segment`]).
    pub fn take_last_segment(&mut self) -> Option<DenseSegment> {
        match self {
            Integrator::Dopri5(i) => i.take_last_segment(),
            Integrator::Dop853(i) => i.take_last_segment(),
        }
    }

    /// Hands back a segment no longer needed, to build a later one in (see
    /// [`Adaptive::recycle`]).
    pub fn recycle(&mut self, seg: DenseSegment) {
        match self {
            Integrator::Dopri5(i) => i.recycle(seg),
            Integrator::Dop853(i) => i.recycle(seg),
        }
    }

    /// Statistics: (accepted steps, rejected steps, right-hand-side evaluations).
    pub fn stats(&self) -> (u64, u64, u64) {
        match self {
            Integrator::Dopri5(i) => (i.n_accepted(), i.n_rejected(), i.n_rhs()),
            Integrator::Dop853(i) => (i.n_accepted(), i.n_rejected(), i.n_rhs()),
        }
    }

    /// Integrates to `t_end` exactly, calling `on_step` with each accepted step's dense
    /// segment and new state (in order); see [`Adaptive::step_until`].
    pub fn step_until<S, F>(&mut self, sys: &mut S, t_end: f64, on_step: F) -> Result<()>
    where
        S: OdeSystem + ?Sized,
        F: FnMut(&DenseSegment, &[f64]) -> Result<()>,
    {
        match self {
            Integrator::Dopri5(i) => i.step_until(sys, t_end, on_step),
            Integrator::Dop853(i) => i.step_until(sys, t_end, on_step),
        }
    }
}

/// Integrates `sys` from `(t0, y0)` with the pair of `opts.method` and returns the state at
/// each of `t_out` (monotone in the direction of integration, all on the same side of `t0`;
/// those at `t0` are `y0`), through dense output.
pub fn integrate_to_outputs<S: OdeSystem + ?Sized>(
    sys: &mut S,
    t0: f64,
    y0: &[f64],
    t_out: &[f64],
    opts: Options,
) -> Result<Vec<Vec<f64>>> {
    let n = y0.len();
    let Some(&t_last) = t_out.last() else {
        return Ok(Vec::new());
    };
    let dir = if t_last < t0 { -1.0 } else { 1.0 };
    let mut out = Vec::with_capacity(t_out.len());
    let mut idx = 0;
    while idx < t_out.len() && (t_out[idx] - t0) * dir <= 0.0 {
        out.push(y0.to_vec());
        idx += 1;
    }
    if idx == t_out.len() {
        return Ok(out);
    }
    let mut ig = Integrator::new(sys, t0, y0, dir, opts)?;
    ig.step_until(sys, t_last, |seg, _y| {
        while idx < t_out.len() && (t_out[idx] - seg.t1()) * dir <= 0.0 {
            let mut v = vec![0.0; n];
            seg.eval(t_out[idx], &mut v);
            out.push(v);
            idx += 1;
        }
        Ok(())
    })?;
    Ok(out)
}

/// The lane width of `opts` for a state of `n` components (see [`Options::lane_width`]).
pub(crate) fn lane_width(opts: &Options, n: usize) -> Result<usize> {
    match opts.lane_width {
        0 => Ok(n.max(1)),
        w if n.is_multiple_of(w) => Ok(w),
        w => Err(crate::error::Error::Usage(format!(
            "integrator: the state length {n} is not a multiple of the lane width {w}"
        ))),
    }
}

#[cfg(test)]
mod tests;
