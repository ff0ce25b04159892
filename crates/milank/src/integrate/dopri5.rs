//! Dormand-Prince 5(4) with error control and dense output.
//!
//! When to use: smooth, non-stiff problems where the right-hand side is cheap and a few
//! digits to ~1e-12 relative accuracy are wanted (secular orbits, spin axes). The 5th-order
//! solution is propagated (local extrapolation); the embedded 4th-order solution gives the
//! error estimate. Step size: a PI controller (Gustafsson 1991; Hairer et al. 1993, II.4,
//! Eq. 4.13 with beta = 0.04), with the error measured per component against
//! `atol + rtol * max(|y_old|, |y_new|)` in the RMS norm.
//!
//! Dense output between the ends of the last accepted step is the 4th-order continuous
//! extension of Hairer et al. (code DOPRI5, coefficients d1..d7), so outputs at any cadence
//! cost no extra right-hand-side evaluations.
//!
//! Failure modes are errors, never silent: a step size below `1e-14 |t|`, more than
//! `max_steps` steps in one call, and a non-finite state that halving cannot cure.
//!
//! This module holds the pair ([`Dopri5Pair`]: tableau, error norm, controller, dense
//! output); the step loop, starting step size (Hairer et al. II.4 with `q = 5`) and failure
//! handling are the driver [`super::adaptive::Adaptive`] shared with [`super::dop853`].

use super::adaptive::{Adaptive, Core, EmbeddedPair, Trial};
use super::dense::hermite_table;
pub use super::dense::DenseSegment;
pub use super::{OdeSystem, Options};

// Butcher tableau (Dormand & Prince 1980).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error coefficients: 5th-order weights minus 4th-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Hairer et al., DOPRI5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Step-size controller constants.
const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;
const BETA: f64 = 0.04;
/// Floor of the remembered error norm of the PI controller (also its initial value).
const ERR_OLD_FLOOR: f64 = 1e-4;

/// Adaptive Dormand-Prince 5(4) integrator holding its state between calls.
pub type Dopri5 = Adaptive<Dopri5Pair>;

/// The Dormand-Prince 5(4) pair for the [`Adaptive`] driver: stages k2..k7 and the PI
/// controller's previous error norm.
#[derive(Debug, Clone)]
pub struct Dopri5Pair {
    k: [Vec<f64>; 6],
    err_old: f64,
}

impl Dopri5Pair {
    /// Stages 2..7 of a step of size `h` from the current point (k7 = f at the new point),
    /// the 5th-order solution in `core.ynew`.
    fn stages<S: OdeSystem + ?Sized>(&mut self, core: &mut Core, sys: &mut S, h: f64, t_new: f64) {
        let n = core.n;
        let t = core.t;
        let y = &core.y;
        let k1 = &core.k1;
        let [k2, k3, k4, k5, k6, k7] = &mut self.k;
        let ytmp = &mut core.ytmp;
        for i in 0..n {
            ytmp[i] = y[i] + h * A21 * k1[i];
        }
        sys.rhs(t + C2 * h, ytmp, k2);
        for i in 0..n {
            ytmp[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        sys.rhs(t + C3 * h, ytmp, k3);
        for i in 0..n {
            ytmp[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        sys.rhs(t + C4 * h, ytmp, k4);
        for i in 0..n {
            ytmp[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        sys.rhs(t + C5 * h, ytmp, k5);
        for i in 0..n {
            ytmp[i] =
                y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        sys.rhs(t_new, ytmp, k6);
        let ynew = &mut core.ynew;
        for i in 0..n {
            ynew[i] =
                y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        sys.rhs(t_new, ynew, k7);
        core.n_rhs += 6;
    }

    /// The squared error norm of the step of size `h`: the largest mean square over the
    /// lanes (one lane by default), NaN-propagating.
    fn error_norm_squared(&self, core: &Core, h: f64) -> f64 {
        let n = core.n;
        let y = &core.y;
        let ynew = &core.ynew;
        let k1 = &core.k1;
        let [_, k3, k4, k5, k6, k7] = &self.k;
        let lane = core.lane;
        let (atol, rtol) = (core.opts.atol, core.opts.rtol);
        // The slices cut to n up front, so that the loop below indexes without bounds checks
        // (the same operations in the same order as one index loop: the same bits).
        let (y, ynew, k1) = (&y[..n], &ynew[..n], &k1[..n]);
        let (k3, k4, k5, k6, k7) = (&k3[..n], &k4[..n], &k5[..n], &k6[..n], &k7[..n]);
        let mut err: f64 = 0.0;
        for l0 in (0..n).step_by(lane) {
            let mut acc = 0.0;
            for i in l0..(l0 + lane).min(n) {
                let ei = h
                    * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
                let sk = atol + rtol * y[i].abs().max(ynew[i].abs());
                acc += (ei / sk).powi(2);
            }
            let e = acc / lane as f64;
            // (NaN-propagating maximum: a non-finite lane must be seen.)
            if e.is_nan() || e > err {
                err = e;
            }
        }
        err
    }
}

impl EmbeddedPair for Dopri5Pair {
    /// The 4th-order embedded solution's local error is O(h^5) (IORD = 5 of DOPRI5).
    const ORDER: u32 = 5;

    fn with_dim(n: usize) -> Self {
        Dopri5Pair {
            k: std::array::from_fn(|_| vec![0.0; n]),
            err_old: ERR_OLD_FLOOR,
        }
    }

    fn attempt<S: OdeSystem + ?Sized>(&mut self, trial: Trial<'_, S>) -> f64 {
        let core = trial.core;
        self.stages(core, trial.sys, trial.h, trial.t_new);
        let err = self.error_norm_squared(core, trial.h);
        if !err.is_finite() || core.ynew.iter().any(|v| !v.is_finite()) {
            return f64::NAN;
        }
        err.sqrt()
    }

    /// PI controller (Hairer et al. 1993, II.4, Eq. 4.13).
    fn accept_factor(&self, err: f64) -> f64 {
        if err == 0.0 {
            FAC_MAX
        } else {
            (SAFETY * err.powf(-0.2 + 0.75 * BETA) * self.err_old.powf(BETA))
                .clamp(FAC_MIN, FAC_MAX)
        }
    }

    fn reject_factor(&self, err: f64) -> f64 {
        (SAFETY * err.powf(-0.2)).max(FAC_MIN)
    }

    fn record_accepted(&mut self, err: f64) {
        self.err_old = err.max(ERR_OLD_FLOOR);
    }

    /// The 4th-order continuous extension (coefficients d1..d7 of DOPRI5); k7 is already
    /// known, so this costs no right-hand side and never fails.
    fn dense_output<S: OdeSystem + ?Sized>(&mut self, trial: Trial<'_, S>) -> Option<DenseSegment> {
        let Trial { core, h, .. } = trial;
        let n = core.n;
        let y = &core.y;
        let ynew = &core.ynew;
        let k1 = &core.k1;
        let [_, k3, k4, k5, k6, k7] = &self.k;
        let mut rc = hermite_table(
            5,
            &y[..n],
            &ynew[..n],
            h,
            &k1[..n],
            &k7[..n],
            std::mem::take(&mut core.spare),
        );
        for i in 0..n {
            rc[4 * n + i] =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
        Some(DenseSegment::order4(core.t, h, n, rc))
    }

    fn swap_fsal(&mut self, core: &mut Core) {
        std::mem::swap(&mut core.k1, &mut self.k[5]);
    }
}
