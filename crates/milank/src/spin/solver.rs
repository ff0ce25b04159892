//! Time integration of DISTROT with an adaptive embedded Runge-Kutta pair and dense output
//! ([`SPIN_METHOD`]: Dormand-Prince 8(5,3) for single runs).

use super::equations::{spin_derivatives, SpinParams, SpinState};
use crate::error::{Error, Result};
use crate::integrate::{Integrator, OdeSystem, Options};
use crate::orbit::OrbitHistory;

/// The embedded pair of the spin runs of the library (`simulate::spin_options`).
pub const SPIN_METHOD: crate::integrate::Method = crate::integrate::Method::Dop853;

/// The spin state at one output time.
#[derive(Clone, Copy, Debug)]
pub struct SpinSample {
    /// Time, years from the start of the run.
    pub t_yr: f64,
    /// Obliquity, rad in [0, pi].
    pub obliquity_rad: f64,
    /// Precession angle psi, rad in [0, 2 pi).
    pub psi_rad: f64,
    /// The natural axial precession rate at this time, rad/yr: `R(eps)` of seed paper Eq. 14
    /// at the current obliquity and orbit, or the forced rate (not the total `dpsi/dt`).
    pub precession_rate_rad_yr: f64,
    /// The integrated variables (not re-normalised).
    pub state: SpinState,
}

/// The ODE system: the orbit history sampled inside the right-hand side. The first history
/// error is kept and the derivative made non-finite, so the integrator stops and the error is
/// reported as it was.
struct SpinSystem<'a> {
    history: &'a mut dyn OrbitHistory,
    body: usize,
    params: SpinParams,
    err: Option<Error>,
}

impl OdeSystem for SpinSystem<'_> {
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        if self.err.is_some() {
            dydt.fill(f64::NAN);
            return;
        }
        match self.history.sample(self.body, t) {
            Ok(orbit) => {
                let s = SpinState {
                    xi: y[0],
                    zeta: y[1],
                    chi: y[2],
                };
                dydt.copy_from_slice(&spin_derivatives(&self.params, &orbit, &s));
            }
            Err(e) => {
                self.err = Some(e);
                dydt.fill(f64::NAN);
            }
        }
    }
}

impl SpinSystem<'_> {
    fn output(&mut self, t: f64, y: &[f64]) -> Result<SpinSample> {
        let state = SpinState {
            xi: y[0],
            zeta: y[1],
            chi: y[2],
        };
        let orbit = self.history.sample(self.body, t)?;
        let obliquity = state.obliquity_rad();
        Ok(SpinSample {
            t_yr: t,
            obliquity_rad: obliquity,
            psi_rad: state.psi_rad(),
            precession_rate_rad_yr: self.params.precession_rate_rad_yr(
                orbit.a_au,
                orbit.e(),
                obliquity,
            ),
            state,
        })
    }
}

fn usage(message: String) -> Error {
    Error::Usage(format!("integrate_spin: {message}"))
}

/// The checks of [`integrate_spin`] on its inputs (one spin).
pub(super) fn check_inputs(
    n_bodies: usize,
    body: usize,
    params: &SpinParams,
    init: SpinState,
    t0_yr: f64,
    t_out_yr: &[f64],
    opts: &Options,
) -> Result<()> {
    params.validate()?;
    if body >= n_bodies {
        return Err(usage(format!(
            "body index {body} out of range (the orbit history has {n_bodies} bodies)"
        )));
    }
    let y0 = [init.xi, init.zeta, init.chi];
    if y0.iter().any(|v| !v.is_finite()) || (init.norm_sq() - 1.0).abs() > 1e-9 {
        return Err(usage(format!(
            "initial spin state {init:?} is not a unit vector (xi^2 + zeta^2 + chi^2 = {})",
            init.norm_sq()
        )));
    }
    if !t0_yr.is_finite() {
        return Err(usage(format!("start time {t0_yr} is not finite")));
    }
    let Some(&t_end) = t_out_yr.last() else {
        return Ok(());
    };
    let dir = if t_end < t0_yr { -1.0 } else { 1.0 };
    let mut prev = t0_yr;
    for &t in t_out_yr {
        if !t.is_finite() || (t - prev) * dir < 0.0 {
            return Err(usage(format!(
                "output times must be finite, monotone and on one side of t0 = {t0_yr} yr \
                 (found {t} after {prev})"
            )));
        }
        prev = t;
    }
    if !(opts.rtol > 0.0 && opts.atol >= 0.0 && opts.h_max > 0.0) {
        return Err(usage(format!("invalid integrator options {opts:?}")));
    }
    Ok(())
}

/// Integrates body `body`'s spin from `t0_yr` with the adaptive RK (error control),
/// sampling at `t_out_yr` (monotone, same side of `t0`; `t_out[0]` may equal `t0`).
///
/// Forward (`t_out` increasing from `t0`) or backward (decreasing) in time. The orbit comes
/// from `history`; after each accepted step `history.release_before(t)` is called with the
/// step's end. The unit norm of `init` is checked (to 1e-9) but never re-imposed later.
/// `opts.max_steps` bounds the accepted steps of the whole call.
///
/// Errors: invalid parameters, body index, initial state or output times; any error of the
/// orbit history (returned unchanged); integration failure (step-size underflow, non-finite
/// state, too many steps).
pub fn integrate_spin(
    history: &mut dyn OrbitHistory,
    body: usize,
    params: &SpinParams,
    init: SpinState,
    t0_yr: f64,
    t_out_yr: &[f64],
    opts: Options,
) -> Result<Vec<SpinSample>> {
    check_inputs(
        history.n_bodies(),
        body,
        params,
        init,
        t0_yr,
        t_out_yr,
        &opts,
    )?;
    let Some(&t_end) = t_out_yr.last() else {
        return Ok(Vec::new());
    };
    let dir = if t_end < t0_yr { -1.0 } else { 1.0 };
    let y0 = [init.xi, init.zeta, init.chi];

    // Every step and the starting-step probe stay inside [t0, t_end]: the orbit history
    // of a run ends at t_end (Hairer et al.'s starting step can be far longer than a short
    // run).
    let mut opts = opts;
    opts.h_max = opts.h_max.min((t_end - t0_yr).abs());
    let mut sys = SpinSystem {
        history,
        body,
        params: *params,
        err: None,
    };
    let n = t_out_yr.len();
    let mut out = Vec::with_capacity(n);
    let mut idx = 0;
    while idx < n && t_out_yr[idx] == t0_yr {
        out.push(sys.output(t0_yr, &y0)?);
        idx += 1;
    }
    if idx == n {
        return Ok(out);
    }
    let ig = Integrator::new(&mut sys, t0_yr, &y0, dir, opts);
    if let Some(e) = sys.err.take() {
        return Err(e);
    }
    let mut ig = ig?;
    sys.history.release_before(t0_yr);
    let mut steps: u64 = 0;
    let mut yv = [0.0; 3];
    while idx < n {
        let r = ig.step(&mut sys, t_end);
        if let Some(e) = sys.err.take() {
            return Err(e);
        }
        let t_now = r?;
        crate::interrupt::check(t_now)?;
        steps += 1;
        if steps > opts.max_steps {
            return Err(Error::Integration {
                t_yr: t_now,
                message: format!("more than {} steps", opts.max_steps),
            });
        }
        let Some(seg) = ig.last_segment() else {
            return Err(Error::Integration {
                t_yr: t_now,
                message: "integrator returned no step".into(),
            });
        };
        while idx < n && (t_out_yr[idx] - seg.t1()) * dir <= 0.0 {
            seg.eval(t_out_yr[idx], &mut yv);
            out.push(sys.output(t_out_yr[idx], &yv)?);
            idx += 1;
        }
        if idx < n && (t_end - t_now) * dir <= 0.0 {
            // Reached the end without covering an output (cannot happen for monotone
            // outputs; kept as an error rather than a silent gap).
            return Err(Error::Integration {
                t_yr: t_now,
                message: "output times not covered by the integration".into(),
            });
        }
        sys.history.release_before(t_now);
    }
    Ok(out)
}
