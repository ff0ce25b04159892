//! Time integration of DISTROT for one spin axis with an adaptive embedded Runge-Kutta pair
//! and dense output ([`SPIN_METHOD`]: Dormand-Prince 8(5,3) for single runs), by the driver
//! shared with the lockstep solver ([`super::driver`]).

use super::driver::{check_inputs, drive, SpinSystem};
use super::equations::{SpinParams, SpinState};
use crate::error::Result;
use crate::integrate::Options;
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

impl SpinSample {
    /// The sample at `t_yr` of the spin state `y = (xi, zeta, chi)` with the parameters
    /// `params` on an orbit of semi-major axis `a_au` and eccentricity `e`.
    pub(super) fn at(t_yr: f64, y: &[f64], params: &SpinParams, a_au: f64, e: f64) -> Self {
        let state = SpinState::from_slice(y);
        let obliquity = state.obliquity_rad();
        SpinSample {
            t_yr,
            obliquity_rad: obliquity,
            psi_rad: state.psi_rad(),
            precession_rate_rad_yr: params.precession_rate_rad_yr(a_au, e, obliquity),
            state,
        }
    }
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
    let mut out = Vec::with_capacity(t_out_yr.len());
    let sys = SpinSystem::new(history, body, *params);
    drive(sys, &init.to_array(), t0_yr, t_out_yr, opts, |sys, t, y| {
        let orbit = sys.orbit(t)?;
        out.push(SpinSample::at(t, y, &sys.equations, orbit.a_au, orbit.e()));
        Ok(())
    })?;
    Ok(out)
}
