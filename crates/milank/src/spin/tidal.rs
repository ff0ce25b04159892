//! DISTROT with the star's equilibrium tide on the planet: the spin axis precesses under
//! the orbit model's forcing (as in [`super::integrate_spin`]) while the tide raised on the
//! planet by its star changes its obliquity and rotation rate ([`crate::tides::cpl`] or
//! [`crate::tides::ctl`], the planet's tide only), as VPLanet couples EqTide to DistRot.
//!
//! # Method
//!
//! The state is `(xi, zeta, chi, Omega)`: the spin-axis components of seed paper Eqs. 19-21
//! and the rotation rate, rad/yr. At each evaluation the orbit model gives `a`, `e`, `p`,
//! `q` and their rates; the tide's rates are those of a star-planet pair with that `a` and
//! `e`, the planet's obliquity `eps` and rotation rate `Omega`:
//! `deps/dt|_tide` and `dOmega/dt` ([`crate::tides::TideRates`]).
//!
//! The tidal obliquity change turns the axis toward (or away from) the orbit normal at a
//! fixed precession angle `psi`. With `xi = sin eps sin psi`, `zeta = sin eps cos psi`,
//! `chi = cos eps` and `psi` held, `d/dt = deps/dt d/deps`:
//!
//! ```text
//! dxi/dt|_tide   =  cos eps sin psi deps/dt =  chi xi   G
//! dzeta/dt|_tide =  cos eps cos psi deps/dt =  chi zeta G
//! dchi/dt|_tide  = -sin eps         deps/dt = -(xi^2 + zeta^2) G
//! ```
//!
//! with `G = (deps/dt|_tide) / sin eps`, finite at `eps = 0` because both models' obliquity
//! rate is `sin eps` times a smooth function of `cos eps` (Heller, Leconte & Barnes 2011,
//! A&A 528, A27, their Eqs. for `dpsi/dt`). These are VPLanet's `fdCPLDXoblDt`, ... of
//! EqTide (`dX/dt = deps/dt cos eps cos psi_A`, `dZ/dt = -deps/dt sin eps`) in the seed
//! paper's variables. They add `G (chi xi, chi zeta, -(xi^2 + zeta^2))`, which is
//! orthogonal to the state (its dot product with `(xi, zeta, chi)` is 0), so the unit norm
//! stays a conserved quantity of the coupled flow. Within `eps < 1e-6` rad, `G` is
//! evaluated at `eps = 1e-6` rad (its relative change from there to 0 is `O(eps^2)`, 1e-12).
//!
//! The precession constant follows the rotation rate: `alpha = 3 k^2 M* / (a^3 Omega) J2 /
//! (C/MR^2) S0` (seed paper Eq. 29) with
//! - `J2` fixed at its initial value ([`SpinTide::dynamic_j2`] false, VPLanet's default),
//!   so `alpha` scales as `1 / Omega`;
//! - or `J2` following the rotation as a fluid body's does (`dynamic_j2`, VPLanet's
//!   `bCalcDynEllip`: the dynamical ellipticity recomputed from the rotation rate with the
//!   hydrostatic law of seed paper Eq. 25, `J2 = J2_E (Omega/Omega_E)^2 (R/R_E)^3
//!   (M/M_E)^-1`, Brasser et al. 2014, floored at Venus's J2 as VPLanet's
//!   `CalcDynEllipEq` floors it). Above the floor `J2 = J2_0 (Omega/Omega_0)^2` and
//!   `alpha` scales as `Omega`. An explicit `j2` follows the same `Omega^2` law from its
//!   given value.
//!
//! Tidal locking, as [`crate::tides::evolve`] does it (VPLanet EqTide's `dMaxLockDiff`):
//! when `|Omega - Omega_eq| / Omega_eq` falls below [`SpinTide::max_lock_diff`] and the
//! spin rate points towards `Omega_eq` on both sides (at `(1 +- 2d) Omega_eq`), the planet
//! locks: from then on `Omega` is the equilibrium rate of the current orbit (`n` and `e`
//! of the orbit model at each evaluation; CTL's also follows the obliquity), not
//! integrated; it never unlocks. The entry into the band is located by bisection on the
//! dense output of the step in which it happens, and the integration restarts there.
//! [`SpinTide::force_eq_spin`] (EqTide's `bForceEqSpin`) locks from the start.
//!
//! # Held at a rate jump
//!
//! The CPL rates are piecewise constant in `Omega`: they jump where a tidal frequency
//! changes sign, at `Omega = r n` for `r` in [`CPL_JUMPS`] ([`crate::tides::cpl::PhaseSigns`]).
//! Where `dOmega/dt` points towards such a jump from both sides (below it `> 0`, above it `<
//! 0`; CPL at high obliquity, for instance `2 Omega = 3n` with `Gamma_rot = 4 - 68 e^2 - 4
//! sin^2 eps` below and `4 + 30 e^2 - 4 sin^2 eps` above), no solution leaves the jump and
//! an integrator steps ever shorter across it; VPLanet's fixed-step RK4 chatters across it.
//! milank follows the solution of such a discontinuous system in Filippov's sense
//! (Filippov 1988, *Differential Equations with Discontinuous Righthand Sides*, Kluwer, Ch.
//! 2): the rotation rate is held at `r n` (following `n` of the current orbit, as a locked
//! rate follows its equilibrium) and every tidal rate is the convex combination `w f_above +
//! (1 - w) f_below` of the two one-sided limits (evaluated at `(1 +- 1e-9) r n`) with the
//! weight `w = f_below / (f_below - f_above)` of `dOmega/dt`, which makes `dOmega/dt = 0`:
//! the limit of the chattering as its step goes to zero (`tidal_tests.rs`: fixed-step RK4
//! converges to it at first order; at `Omega = n`, `e = 0` it is the locked planet's
//! closed-form damping). The hold starts where `Omega - r n` changes sign within a step and
//! both sides point in (located by bisection on the dense output), and ends, by bisection
//! too, where a side stops pointing in; the run records each hold
//! ([`TidalSpinRun::jump_holds`]). A lock (when `max_lock_diff` is set) takes precedence.
//! The `Stall` guard still ends a run whose steps shrink without end for another reason.
//!
//! # Validity and what is not coupled
//!
//! That of DISTROT and of the tidal model (secular; CPL to second order in `e` and `sin
//! eps`). Only the tide raised on the planet acts on its spin; the star's own tide and
//! spin do not enter. The tidal `da/dt` and `de/dt` act on the orbit only when the history
//! is the tidal RD4 orbit ([`crate::orbit::rd4_tidal`], a run case under RD4 with tides),
//! which evolves `a` and `e` (and its own copy of each planet's rotation under EqTide, from
//! which the orbital rates are computed); LL2's eigen-solution and the N-body run do not
//! feel them: the run reports the orbital change the tide would have made
//! ([`TidalSpinRun::orbit_change`]) and the run engine refuses a LL2 or N-body result in
//! which it is above a small fraction (`crate::simulate`). The forced-precession option is refused
//! with tides (a forced rate does not follow the rotation). Forward runs only.

use super::driver::{check_inputs, SpinEquations, SpinSystem};
use super::equations::{orbit_rotation_terms, SpinParams, SpinState};
use super::solver::SpinSample;
use crate::constants::DAYS_PER_YEAR;
use crate::error::{Error, Result};
use crate::integrate::{DenseSegment, Integrator, Options};
use crate::orbit::{OrbitHistory, OrbitSample};
use crate::tides::evolve::{equilibrium_rotation_rate_rad_yr, locked_rates, TideModel};
use crate::tides::{PairState, PerBody, TidalBody, TideRates};
use std::f64::consts::TAU;

/// Below this obliquity (rad) the tidal factor `G = (deps/dt) / sin eps` is evaluated at
/// it (module docs).
const SMALL_OBLIQUITY_RAD: f64 = 1e-6;

/// The rotation rates, in units of the mean motion, at which a CPL rate jumps: the zeros of
/// the tidal frequencies `2 Omega - n`, `2 Omega - 2n`, `2 Omega - 3n`, `Omega - 2n`
/// ([`crate::tides::cpl::PhaseSigns`]).
pub const CPL_JUMPS: [f64; 4] = [0.5, 1.0, 1.5, 2.0];
/// The one-sided limits of the rates at a jump are evaluated this far (relative) to either
/// side of it: far above the width of the sign's zero ([`crate::tides::cpl::SIGN_ZERO_REL`],
/// 1e-12 of `n`) and far below any change of the smooth parts of the rates.
const JUMP_SIDE_REL: f64 = 1e-9;
/// A rate within this (relative) of a jump at the end of a step counts as on it (the
/// integrator's rounding; a crossing within the step is found by the sign change).
const JUMP_CAPTURE_REL: f64 = 1e-12;

/// Filippov's weight of the side above a rate jump: `w` with `w f_above + (1 - w) f_below =
/// 0` for `f = dOmega/dt`, when the spin rate points towards the jump from both sides
/// (`f_below > 0 > f_above`); `None` otherwise.
fn sliding_weight(below: &TideRates, above: &TideRates) -> Option<f64> {
    let (fb, fa) = (below.drot_rate_dt_rad_yr2, above.drot_rate_dt_rad_yr2);
    (fb > 0.0 && fa < 0.0).then(|| fb / (fb - fa))
}

/// `w above + (1 - w) below`, field by field.
fn combine(below: &TideRates, above: &TideRates, w: f64) -> TideRates {
    let mix = |b: f64, a: f64| w * a + (1.0 - w) * b;
    TideRates {
        drot_rate_dt_rad_yr2: mix(below.drot_rate_dt_rad_yr2, above.drot_rate_dt_rad_yr2),
        dobliquity_dt_rad_yr: mix(below.dobliquity_dt_rad_yr, above.dobliquity_dt_rad_yr),
        da_dt_au_yr: mix(below.da_dt_au_yr, above.da_dt_au_yr),
        de_dt_per_yr: mix(below.de_dt_per_yr, above.de_dt_per_yr),
        heating_msun_au2_yr3: mix(below.heating_msun_au2_yr3, above.heating_msun_au2_yr3),
    }
}

/// A time interval over which the rotation rate was held at a CPL rate jump.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JumpHold {
    /// The jump: `Omega = ratio n`.
    pub ratio: f64,
    /// Start of the hold, yr.
    pub start_yr: f64,
    /// End of the hold, yr (`None`: held at the end of the run).
    pub end_yr: Option<f64>,
}

/// The planet's tide and its locking, for a spin run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinTide {
    /// The tidal model; only the planet's parameter (`q.planet` or `tau_yr.planet`) acts.
    pub model: TideModel,
    /// The planet's Love number `k2` (> 0; a run with `k2 = 0` has no tide and is run
    /// without this module).
    pub k2: f64,
    /// EqTide's `dMaxLockDiff` (`None` or 0: never locks by itself).
    pub max_lock_diff: Option<f64>,
    /// EqTide's `bForceEqSpin`: locked from the start.
    pub force_eq_spin: bool,
    /// `J2` follows the rotation rate (VPLanet's `bCalcDynEllip`; module docs).
    pub dynamic_j2: bool,
}

/// A coupled run at its output times.
#[derive(Debug, Clone)]
pub struct TidalSpinRun {
    /// The spin samples (the precession rate is that of the rotation rate at the time).
    pub samples: Vec<SpinSample>,
    /// Rotation period at each output, days.
    pub rot_period_days: Vec<f64>,
    /// Tidal power dissipated in the planet at each output, W.
    pub heating_w: Vec<f64>,
    /// Whether the planet is locked at each output.
    pub locked: Vec<bool>,
    /// When the planet locked, yr (`Some(t0)` with [`SpinTide::force_eq_spin`]).
    pub lock_time_yr: Option<f64>,
    /// The intervals over which the rotation rate was held at a CPL rate jump (module
    /// docs, "Held at a rate jump"), in time order.
    pub jump_holds: Vec<JumpHold>,
    /// `(|Delta a| / a, |Delta e|)`: the change of the orbit the planet's tide would have
    /// made over the run (the trapezoid sum of `|da/dt| / a` and `|de/dt|` over the
    /// outputs), which the orbit model does not include; on an orbit that includes the
    /// tides, the orbit's own change ([`TidalSpinRun::orbit_includes_tides`]).
    pub orbit_change: (f64, f64),
    /// Whether the orbit the spin ran on includes the tides (the tidal RD4 orbit): then the
    /// run engine replaces [`TidalSpinRun::orbit_change`] by the orbit's own change over
    /// the run, `(|a_end - a_0| / a_0, |e_end - e_0|)` (`crate::simulate`).
    pub orbit_includes_tides: bool,
    /// The first output at which the spin left the gyroscopic regime DISTROT assumes
    /// (`alpha / Omega` above [`super::MAX_ALPHA_OVER_SPIN`], the start's limit), as the tide
    /// slowed it: `(t_yr, rotation period in days, alpha / Omega)`; the run goes on and the
    /// run engine reports it as a warning (`Warning::SpinLeftGyroscopicRegime`).
    pub left_gyroscopic: Option<(f64, f64, f64)>,
}

/// The coupled equations (module docs).
pub(super) struct TidalEquations {
    params: SpinParams,
    tide: SpinTide,
    omega0_rad_yr: f64,
    j2_0: f64,
    locked: bool,
    /// `Some(r)` while the rotation rate is held at the CPL rate jump `Omega = r n`
    /// ([`CPL_JUMPS`]; module docs, "Held at a rate jump").
    held: Option<f64>,
}

impl TidalEquations {
    pub(super) fn new(params: &SpinParams, tide: &SpinTide) -> Self {
        TidalEquations {
            params: *params,
            tide: *tide,
            omega0_rad_yr: params.rotation_rate_rad_day() * DAYS_PER_YEAR,
            j2_0: params.j2_effective(),
            locked: false,
            held: None,
        }
    }

    /// The spin parameters at rotation rate `omega_rad_yr`: the period, and `J2` fixed or
    /// following the rotation (module docs).
    fn params_at(&self, omega_rad_yr: f64) -> SpinParams {
        let mut p = self.params;
        p.physics.rot_period_days = TAU / omega_rad_yr * DAYS_PER_YEAR;
        p.physics.j2 = match (self.tide.dynamic_j2, self.params.physics.j2) {
            (false, _) => Some(self.j2_0),
            (true, None) => None,
            (true, Some(j2)) => Some(j2 * (omega_rad_yr / self.omega0_rad_yr).powi(2)),
        };
        p
    }

    /// The star-planet pair of the planet's tide on `orbit` at obliquity `eps` and rotation
    /// rate `omega`. The star's radius, spin and `k2` do not enter the planet's tide; it is
    /// given `k2 = 0` and the planet's radius.
    fn pair(&self, orbit: &OrbitSample, eps: f64, omega: f64) -> PairState {
        let p = &self.params;
        let mut s = PairState {
            star: TidalBody {
                mass_msun: p.star_mass_msun,
                radius_au: p.radius_au,
                k2: 0.0,
                rad_gyra: 1.0,
                rot_rate_rad_yr: 1.0,
                obliquity_rad: 0.0,
            },
            planet: TidalBody {
                mass_msun: p.body_mass_msun,
                radius_au: p.radius_au,
                k2: self.tide.k2,
                rad_gyra: p.physics.moi.sqrt(),
                rot_rate_rad_yr: omega,
                obliquity_rad: eps,
            },
            a_au: orbit.a_au,
            e: orbit.e(),
        };
        s.star.rot_rate_rad_yr = s.mean_motion_rad_yr();
        s
    }

    /// The rotation rate at state `y`: the integrated one, or the equilibrium rate once
    /// locked.
    fn rotation_rate(&self, orbit: &OrbitSample, y: &[f64]) -> Result<f64> {
        if let (false, Some(r)) = (self.locked, self.held) {
            return Ok(r * self.mean_motion(orbit));
        }
        if !self.locked {
            return Ok(y[3]);
        }
        let eps = SpinState::from_slice(y).obliquity_rad();
        equilibrium_rotation_rate_rad_yr(&self.tide.model, &self.pair(orbit, eps, y[3]), true)
    }

    /// The planet's tide at obliquity `eps` and rotation rate `omega` on `orbit`; while
    /// held at a rate jump, the sliding combination of its two sides ([`Self::sliding`]).
    fn tide_rates(&self, orbit: &OrbitSample, eps: f64, omega: f64) -> Result<TideRates> {
        match (self.locked, self.held) {
            (false, Some(r)) => {
                let (below, above) = self.sides(orbit, eps, r)?;
                // Outside [0, 1] only between the checks of a step: clamped (the step's end
                // releases the hold, `release_time`).
                let fallback = if below.drot_rate_dt_rad_yr2 <= 0.0 {
                    0.0
                } else {
                    1.0
                };
                let w = sliding_weight(&below, &above).unwrap_or(fallback);
                Ok(combine(&below, &above, w))
            }
            _ => self.plain_rates(orbit, eps, omega),
        }
    }

    /// The planet's tide at `eps` and `omega`, locked or free, never the sliding one.
    fn plain_rates(&self, orbit: &OrbitSample, eps: f64, omega: f64) -> Result<TideRates> {
        let pair = self.pair(orbit, eps, omega);
        let locked = PerBody {
            star: false,
            planet: self.locked,
        };
        Ok(locked_rates(&self.tide.model, &pair, locked)?.planet)
    }

    /// The orbit's mean motion, rad/yr.
    fn mean_motion(&self, orbit: &OrbitSample) -> f64 {
        self.pair(orbit, 0.0, 1.0).mean_motion_rad_yr()
    }

    /// The free planet's rates just below and just above the jump `Omega = r n`
    /// (at `(1 -+ JUMP_SIDE_REL) r n`): the two one-sided limits of the CPL rates there.
    fn sides(&self, orbit: &OrbitSample, eps: f64, r: f64) -> Result<(TideRates, TideRates)> {
        let w = r * self.mean_motion(orbit);
        Ok((
            self.plain_rates(orbit, eps, w * (1.0 - JUMP_SIDE_REL))?,
            self.plain_rates(orbit, eps, w * (1.0 + JUMP_SIDE_REL))?,
        ))
    }

    /// The CPL jump `r` ([`CPL_JUMPS`]) that holds the free planet at state `y` on `orbit`:
    /// one whose rate `r n` lies within [`JUMP_CAPTURE_REL`] of `y[3]` and towards which the
    /// rotation rate points from both sides.
    fn holding_jump(&self, orbit: &OrbitSample, y: &[f64]) -> Result<Option<f64>> {
        if self.locked || !matches!(self.tide.model, TideModel::Cpl { .. }) {
            return Ok(None);
        }
        let n = self.mean_motion(orbit);
        let eps = SpinState::from_slice(y).obliquity_rad();
        for r in CPL_JUMPS {
            if (y[3] / (r * n) - 1.0).abs() < JUMP_CAPTURE_REL {
                let (below, above) = self.sides(orbit, eps, r)?;
                if sliding_weight(&below, &above).is_some() {
                    return Ok(Some(r));
                }
            }
        }
        Ok(None)
    }

    /// Whether the hold at jump `r` still holds at `y` (both sides still point in).
    fn still_held(&self, orbit: &OrbitSample, y: &[f64], r: f64) -> Result<bool> {
        let eps = SpinState::from_slice(y).obliquity_rad();
        let (below, above) = self.sides(orbit, eps, r)?;
        Ok(sliding_weight(&below, &above).is_some())
    }

    /// `(G, dOmega/dt)` of the module docs at state `y`.
    fn tidal_terms(&self, orbit: &OrbitSample, y: &[f64], omega: f64) -> Result<(f64, f64)> {
        let s = SpinState::from_slice(y);
        let eps = s.obliquity_rad();
        let eps_g = if eps.sin().abs() < SMALL_OBLIQUITY_RAD {
            if eps < 1.0 {
                SMALL_OBLIQUITY_RAD
            } else {
                std::f64::consts::PI - SMALL_OBLIQUITY_RAD
            }
        } else {
            eps
        };
        let at_g = self.tide_rates(orbit, eps_g, omega)?;
        let g = at_g.dobliquity_dt_rad_yr / eps_g.sin();
        let domega = if self.locked || self.held.is_some() {
            0.0
        } else if eps_g == eps {
            at_g.drot_rate_dt_rad_yr2
        } else {
            self.tide_rates(orbit, eps, omega)?.drot_rate_dt_rad_yr2
        };
        Ok((g, domega))
    }

    pub(super) fn try_derivatives(
        &self,
        orbit: &OrbitSample,
        y: &[f64],
        dydt: &mut [f64],
    ) -> Result<()> {
        let omega = self.rotation_rate(orbit, y)?;
        let p = self.params_at(omega);
        let e = orbit.e();
        let (a, b, gamma) = orbit_rotation_terms(orbit);
        let (xi, zeta, chi) = (y[0], y[1], y[2]);
        let w = p.precession_constant_rad_yr(orbit.a_au, e) * chi
            - 2.0 * gamma
            - p.gr_precession_rad_yr(orbit.a_au, e);
        let (g, domega) = self.tidal_terms(orbit, y, omega)?;
        dydt[0] = -b * chi + zeta * w + chi * xi * g;
        dydt[1] = a * chi - xi * w + chi * zeta * g;
        dydt[2] = b * xi - a * zeta - (xi * xi + zeta * zeta) * g;
        dydt[3] = domega;
        Ok(())
    }

    /// `(Omega - Omega_eq) / Omega_eq` at `y` on `orbit` (unlocked).
    fn detuning(&self, orbit: &OrbitSample, y: &[f64]) -> Result<f64> {
        let eps = SpinState::from_slice(y).obliquity_rad();
        let w_eq =
            equilibrium_rotation_rate_rad_yr(&self.tide.model, &self.pair(orbit, eps, y[3]), true)?;
        Ok((y[3] - w_eq) / w_eq)
    }

    /// EqTide's lock test: `dOmega/dt < 0` at `(1 + 2d) Omega_eq`, `> 0` at `(1 - 2d)
    /// Omega_eq`.
    fn attracts(&self, orbit: &OrbitSample, y: &[f64], d: f64) -> Result<bool> {
        let eps = SpinState::from_slice(y).obliquity_rad();
        let w_eq =
            equilibrium_rotation_rate_rad_yr(&self.tide.model, &self.pair(orbit, eps, y[3]), true)?;
        let rate =
            |w: f64| -> Result<f64> { Ok(self.tide_rates(orbit, eps, w)?.drot_rate_dt_rad_yr2) };
        Ok(rate((1.0 + 2.0 * d) * w_eq)? < 0.0 && rate((1.0 - 2.0 * d) * w_eq)? > 0.0)
    }
}

impl SpinEquations for TidalEquations {
    fn derivatives(&self, orbit: &OrbitSample, y: &[f64], dydt: &mut [f64]) {
        let ok = y[3] > 0.0 && self.try_derivatives(orbit, y, dydt).is_ok();
        if !ok {
            dydt.fill(f64::NAN);
        }
    }
}

/// The checks of a coupled run beyond those of [`super::integrate_spin`].
fn check_tide(params: &SpinParams, tide: &SpinTide, t0_yr: f64, t_out_yr: &[f64]) -> Result<()> {
    let bad = |key: &str, message: &str| Error::Invalid {
        key: key.into(),
        message: message.into(),
    };
    if params.physics.forced_precession_arcsec_yr.is_some() {
        return Err(bad(
            "spin.forced_precession_arcsec_yr",
            "a forced precession rate cannot be combined with tides (it does not follow the \
             rotation rate the tide changes): remove one",
        ));
    }
    if !(tide.k2.is_finite() && tide.k2 > 0.0) {
        return Err(bad(
            "tides.k2",
            "must be finite and > 0 for a tidal spin run",
        ));
    }
    if t_out_yr.last().is_some_and(|&t| t < t0_yr) {
        return Err(bad(
            "run.years",
            "a spin run with tides goes forward in time only (years > 0)",
        ));
    }
    if let Some(d) = tide.max_lock_diff {
        if !(d.is_finite() && d >= 0.0) {
            return Err(bad("tides.max_lock_diff", "must be finite and >= 0"));
        }
    }
    Ok(())
}

/// The start of a coupled run: the planet's spin parameters (with its initial rotation
/// period), its tide and its initial spin axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TidalStart {
    /// Spin parameters; `physics.rot_period_days` is the initial rotation period.
    pub params: SpinParams,
    /// The planet's tide.
    pub tide: SpinTide,
    /// Initial spin axis (unit vector).
    pub init: SpinState,
}

/// Integrates body `body`'s spin axis and rotation rate under the orbit of `history` and
/// the planet's tide from `t0_yr` (module docs), sampling at `t_out_yr` (increasing from
/// `t0_yr`).
///
/// Errors: those of [`super::integrate_spin`]; a forced precession rate, `k2 <= 0`, a
/// backward run, a bad lock threshold; the tide's parameter errors; an integration that
/// leaves the domain of the equations (a rotation rate through zero).
pub fn integrate_spin_tidal(
    history: &mut dyn OrbitHistory,
    body: usize,
    start: &TidalStart,
    t0_yr: f64,
    t_out_yr: &[f64],
    opts: Options,
) -> Result<TidalSpinRun> {
    let TidalStart { params, tide, init } = start;
    let (params, tide, init) = (params, tide, *init);
    check_inputs(
        history.n_bodies(),
        body,
        params,
        init,
        t0_yr,
        t_out_yr,
        &opts,
    )?;
    check_tide(params, tide, t0_yr, t_out_yr)?;
    let eqs = TidalEquations::new(params, tide);
    let mut sys = SpinSystem::new(history, body, eqs);
    let [xi, zeta, chi] = init.to_array();
    let mut y = vec![xi, zeta, chi, sys.equations.omega0_rad_yr];
    // The model's parameters are checked by one evaluation of the rates.
    let orbit0 = sys.orbit(t0_yr)?;
    sys.equations.try_derivatives(&orbit0, &y, &mut [0.0; 4])?;
    let mut rec = TidalRecorder::new(t_out_yr.len());
    let mut lock_time = None;
    if tide.force_eq_spin {
        lock_at(&mut sys, t0_yr, &mut y, &mut lock_time)?;
    }
    drive_tidal(
        &mut sys,
        &mut y,
        t0_yr,
        t_out_yr,
        opts,
        &mut rec,
        &mut lock_time,
    )?;
    Ok(rec.finish(lock_time))
}

/// Locks the planet at `t` (state `y`): the equilibrium rate into `y[3]`.
fn lock_at(
    sys: &mut SpinSystem<'_, TidalEquations>,
    t: f64,
    y: &mut [f64],
    lock_time: &mut Option<f64>,
) -> Result<()> {
    let orbit = sys.orbit(t)?;
    sys.equations.held = None;
    sys.equations.locked = true;
    y[3] = sys.equations.rotation_rate(&orbit, y)?;
    *lock_time = Some(t);
    Ok(())
}

/// The step loop with restarts at a lock (module docs).
fn drive_tidal(
    sys: &mut SpinSystem<'_, TidalEquations>,
    y: &mut Vec<f64>,
    t0_yr: f64,
    t_out_yr: &[f64],
    opts: Options,
    rec: &mut TidalRecorder,
    lock_time: &mut Option<f64>,
) -> Result<()> {
    let Some(&t_end) = t_out_yr.last() else {
        return Ok(());
    };
    let mut opts = opts;
    opts.h_max = opts.h_max.min(t_end - t0_yr);
    let mut t = t0_yr;
    let mut steps: u64 = 0;
    let mut stall = Stall::new(t_end - t0_yr);
    loop {
        try_lock_inside(sys, t, y, lock_time)?;
        rec.record_until(sys, t_out_yr, t, |_, out| out.copy_from_slice(y))?;
        if t >= t_end {
            return Ok(());
        }
        let mut ig = sys.checked(|s| Integrator::new(s, t, y, 1.0, opts))?;
        let mut y_prev = y.clone();
        let restart = loop {
            let t_now = sys.checked(|s| ig.step(s, t_end))?;
            crate::interrupt::check(t_now)?;
            stall.check(&ig, sys)?;
            steps += 1;
            if steps > opts.max_steps {
                return Err(Error::Integration {
                    t_yr: t_now,
                    message: format!("more than {} steps", opts.max_steps),
                });
            }
            let seg = ig.last_segment().expect("a step was taken").clone();
            let y_end = ig.y().to_vec();
            let event = first_event(sys, &seg, &y_prev, &y_end)?;
            let t_rec = event.map_or(seg.t1(), |(te, _)| te);
            rec.record_until(sys, t_out_yr, t_rec, |tt, out| seg.eval(tt, out))?;
            if let Some((te, ev)) = event {
                let mut ye = vec![0.0; 4];
                seg.eval(te, &mut ye);
                break Some((te, ye, seg.t1() - seg.t0, ev));
            }
            sys.release_before(t_now);
            if t_now >= t_end {
                rec.close_hold(None);
                return Ok(());
            }
            y_prev = y_end;
        };
        if let Some((te, ye, h, ev)) = restart {
            t = te;
            *y = ye;
            opts.h_init = Some(h);
            apply_event(sys, rec, t, y, ev)?;
        }
    }
}

/// What ends a stretch of the coupled integration before the end of the run.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Event {
    /// The planet entered its lock band and is attracted there (it locks at the restart).
    Lock,
    /// The rotation rate reached the CPL jump `Omega = r n` and is held there.
    Hold(f64),
    /// The held rate is released (a side of the jump no longer points towards it).
    Release,
}

/// The earliest event within the step `seg` from `y0` to `y1`, with its time.
fn first_event(
    sys: &mut SpinSystem<'_, TidalEquations>,
    seg: &DenseSegment,
    y0: &[f64],
    y1: &[f64],
) -> Result<Option<(f64, Event)>> {
    if let Some(r) = sys.equations.held {
        return Ok(release_time(sys, seg, r)?.map(|t| (t, Event::Release)));
    }
    let lock = band_entry(sys, seg, y0, y1)?.map(|t| (t, Event::Lock));
    let hold = jump_entry(sys, seg, y0, y1)?.map(|(t, r)| (t, Event::Hold(r)));
    Ok(match (lock, hold) {
        (Some(l), Some(h)) => Some(if h.0 < l.0 { h } else { l }),
        (l, h) => l.or(h),
    })
}

/// Applies `ev` at the restart time `t` and state `y`.
fn apply_event(
    sys: &mut SpinSystem<'_, TidalEquations>,
    rec: &mut TidalRecorder,
    t: f64,
    y: &mut [f64],
    ev: Event,
) -> Result<()> {
    match ev {
        // The loop's `try_lock_inside` locks at the restart.
        Event::Lock => {}
        Event::Hold(r) => {
            let orbit = sys.orbit(t)?;
            y[3] = r * sys.equations.mean_motion(&orbit);
            sys.equations.held = Some(r);
            rec.run.jump_holds.push(JumpHold {
                ratio: r,
                start_yr: t,
                end_yr: None,
            });
        }
        Event::Release => {
            let orbit = sys.orbit(t)?;
            y[3] = sys.equations.rotation_rate(&orbit, y)?;
            sys.equations.held = None;
            rec.close_hold(Some(t));
        }
    }
    Ok(())
}

/// The first time in the step `seg` at which the free planet's rotation rate reaches a CPL
/// jump that holds it ([`TidalEquations::holding_jump`]), with the jump: the sign change of
/// `Omega - r n` within the step, located by bisection on the dense output. A rate that
/// crosses a jump that does not hold it goes on (the rates jump and the integrator's error
/// control takes the step across).
fn jump_entry(
    sys: &mut SpinSystem<'_, TidalEquations>,
    seg: &DenseSegment,
    y0: &[f64],
    y1: &[f64],
) -> Result<Option<(f64, f64)>> {
    if sys.equations.locked || !matches!(sys.equations.tide.model, TideModel::Cpl { .. }) {
        return Ok(None);
    }
    let n_at = |sys: &mut SpinSystem<'_, TidalEquations>, t: f64| -> Result<f64> {
        let orbit = sys.orbit(t)?;
        Ok(sys.equations.mean_motion(&orbit))
    };
    let (n0, n1) = (n_at(sys, seg.t0)?, n_at(sys, seg.t1())?);
    let mut best: Option<(f64, f64)> = None;
    let mut y = vec![0.0; 4];
    for r in CPL_JUMPS {
        let (x0, x1) = (y0[3] - r * n0, y1[3] - r * n1);
        let on_end = (x1 / (r * n1)).abs() < JUMP_CAPTURE_REL;
        if x0.signum() == x1.signum() && !on_end {
            continue;
        }
        let (mut a, mut b) = (seg.t0, seg.t1());
        while !on_end && bisect_continues(a, b) {
            let m = 0.5 * (a + b);
            seg.eval(m, &mut y);
            let x = y[3] - r * n_at(sys, m)?;
            if x.signum() == x0.signum() {
                a = m;
            } else {
                b = m;
            }
        }
        if best.is_some_and(|(tb, _)| tb <= b) {
            continue;
        }
        seg.eval(b, &mut y);
        let orbit = sys.orbit(b)?;
        y[3] = r * sys.equations.mean_motion(&orbit);
        if sys.equations.holding_jump(&orbit, &y)? == Some(r) {
            best = Some((b, r));
        }
    }
    Ok(best)
}

/// The first time in the step `seg` at which the hold at jump `r` ends (a side no longer
/// points towards it), or `None`: tested at the step's end, located by bisection.
fn release_time(
    sys: &mut SpinSystem<'_, TidalEquations>,
    seg: &DenseSegment,
    r: f64,
) -> Result<Option<f64>> {
    let mut y = vec![0.0; 4];
    let mut held_at = |sys: &mut SpinSystem<'_, TidalEquations>, t: f64| -> Result<bool> {
        seg.eval(t, &mut y);
        let orbit = sys.orbit(t)?;
        sys.equations.still_held(&orbit, &y, r)
    };
    if held_at(sys, seg.t1())? {
        return Ok(None);
    }
    let (mut a, mut b) = (seg.t0, seg.t1());
    while bisect_continues(a, b) {
        let m = 0.5 * (a + b);
        if held_at(sys, m)? {
            a = m;
        } else {
            b = m;
        }
    }
    Ok(Some(b))
}

/// The guard against a run whose steps shrink without end: [`STALL_STEPS`] consecutive
/// steps shorter than [`STALL_FRACTION`] of the span end it with an error that says so.
/// A rotation rate held at a CPL rate jump is not such a run (module docs, "Held at a rate
/// jump"); a stiff stretch of the rates may be.
struct Stall {
    h_min: f64,
    count: u64,
}

/// See [`Stall`].
const STALL_STEPS: u64 = 10_000;
/// See [`Stall`].
const STALL_FRACTION: f64 = 1e-9;

impl Stall {
    fn new(span_yr: f64) -> Self {
        Stall {
            h_min: STALL_FRACTION * span_yr,
            count: 0,
        }
    }

    fn check(&mut self, ig: &Integrator, sys: &SpinSystem<'_, TidalEquations>) -> Result<()> {
        let h = ig.last_segment().map_or(f64::INFINITY, |s| s.t1() - s.t0);
        self.count = if h < self.h_min { self.count + 1 } else { 0 };
        if self.count < STALL_STEPS {
            return Ok(());
        }
        let model = match sys.equations.tide.model {
            TideModel::Cpl { .. } => {
                "the CPL rates jump where a tidal frequency changes sign; \
                                      model = \"ctl\" is smooth and valid at any obliquity"
            }
            TideModel::Ctl { .. } => "the tidal rates are stiff here",
        };
        Err(Error::Integration {
            t_yr: ig.t(),
            message: format!(
                "{STALL_STEPS} consecutive steps shorter than {:.1e} yr: the rotation rate is \
                 held where the equations are not smooth ({model})",
                self.h_min
            ),
        })
    }
}

/// Locks at `(t, y)` when the planet is inside its band and attracted there.
fn try_lock_inside(
    sys: &mut SpinSystem<'_, TidalEquations>,
    t: f64,
    y: &mut [f64],
    lock_time: &mut Option<f64>,
) -> Result<()> {
    let Some(d) = sys.equations.tide.max_lock_diff else {
        return Ok(());
    };
    if sys.equations.locked || d <= 0.0 {
        return Ok(());
    }
    let orbit = sys.orbit(t)?;
    let inside = sys.equations.detuning(&orbit, y)?.abs() < d;
    if inside && sys.equations.attracts(&orbit, y, d)? {
        lock_at(sys, t, y, lock_time)?;
    }
    Ok(())
}

/// The first time in the step `seg` at which the unlocked planet enters its lock band and
/// is attracted there (EqTide's test), or `None`. Bracketed by the step's end when it is
/// inside, or by the zero of the detuning when it changed sign within the step, and located
/// by bisection on the dense output.
fn band_entry(
    sys: &mut SpinSystem<'_, TidalEquations>,
    seg: &DenseSegment,
    y0: &[f64],
    y1: &[f64],
) -> Result<Option<f64>> {
    let Some(d) = sys.equations.tide.max_lock_diff else {
        return Ok(None);
    };
    if sys.equations.locked || d <= 0.0 {
        return Ok(None);
    }
    let mut y = vec![0.0; 4];
    let mut detuning_at = |sys: &mut SpinSystem<'_, TidalEquations>, t: f64| -> Result<f64> {
        seg.eval(t, &mut y);
        let orbit = sys.orbit(t)?;
        sys.equations.detuning(&orbit, &y)
    };
    let orbit0 = sys.orbit(seg.t0)?;
    let x0 = sys.equations.detuning(&orbit0, y0)?;
    let orbit1 = sys.orbit(seg.t1())?;
    let x1 = sys.equations.detuning(&orbit1, y1)?;
    let (mut lo, mut hi) = (seg.t0, seg.t1());
    if x0.abs() < d {
        lo = hi; // inside at the start (not attracted there): test at the end only.
    } else if x1.abs() >= d {
        if x0.signum() == x1.signum() {
            return Ok(None);
        }
        let (mut a, mut b) = (seg.t0, seg.t1());
        while bisect_continues(a, b) {
            let m = 0.5 * (a + b);
            if detuning_at(sys, m)?.signum() == x0.signum() {
                a = m;
            } else {
                b = m;
            }
        }
        hi = b;
    }
    while bisect_continues(lo, hi) {
        let m = 0.5 * (lo + hi);
        if detuning_at(sys, m)?.abs() < d {
            hi = m;
        } else {
            lo = m;
        }
    }
    seg.eval(hi, &mut y);
    let orbit = sys.orbit(hi)?;
    let inside = sys.equations.detuning(&orbit, &y)?.abs() < d;
    Ok((inside && sys.equations.attracts(&orbit, &y, d)?).then_some(hi))
}

/// Whether a bisection on `[lo, hi]` can still halve the interval in `f64`.
fn bisect_continues(lo: f64, hi: f64) -> bool {
    let mid = 0.5 * (lo + hi);
    mid > lo && mid < hi
}

/// The start's check of the spin model's validity ([`SpinParams::check_rotation`]: the
/// precession constant at most [`super::MAX_ALPHA_OVER_SPIN`] of the rotation rate), made
/// again at every output as the tide changes the rotation: `(alpha / Omega, period in days)`
/// when a spin slowed (or, with a fixed `J2`, its `alpha ~ 1/Omega` grown) past it.
fn gyroscopic_excess(p: &SpinParams, orbit: &OrbitSample, omega: f64) -> Option<(f64, f64)> {
    let ratio = p.precession_constant_rad_yr(orbit.a_au, orbit.e()) / omega;
    (ratio.is_nan() || ratio > super::MAX_ALPHA_OVER_SPIN)
        .then_some((ratio, p.physics.rot_period_days))
}

/// The outputs of a coupled run as they are reached.
struct TidalRecorder {
    next: usize,
    run: TidalSpinRun,
    /// `(t, |da/dt| / a, |de/dt|)` of the previous output.
    last_rates: Option<(f64, f64, f64)>,
}

impl TidalRecorder {
    fn new(n: usize) -> Self {
        TidalRecorder {
            next: 0,
            run: TidalSpinRun {
                samples: Vec::with_capacity(n),
                rot_period_days: Vec::with_capacity(n),
                heating_w: Vec::with_capacity(n),
                locked: Vec::with_capacity(n),
                lock_time_yr: None,
                jump_holds: Vec::new(),
                orbit_change: (0.0, 0.0),
                orbit_includes_tides: false,
                left_gyroscopic: None,
            },
            last_rates: None,
        }
    }

    /// Records the outputs at times `<= t_until` from `eval` (the state at a time).
    fn record_until(
        &mut self,
        sys: &mut SpinSystem<'_, TidalEquations>,
        t_out: &[f64],
        t_until: f64,
        mut eval: impl FnMut(f64, &mut [f64]),
    ) -> Result<()> {
        let mut y = [0.0; 4];
        while self.next < t_out.len() && t_out[self.next] <= t_until {
            let t = t_out[self.next];
            eval(t, &mut y);
            let orbit = sys.orbit(t)?;
            let eq = &sys.equations;
            let omega = eq.rotation_rate(&orbit, &y)?;
            let p = eq.params_at(omega);
            if self.run.left_gyroscopic.is_none() {
                self.run.left_gyroscopic =
                    gyroscopic_excess(&p, &orbit, omega).map(|(r, days)| (t, days, r));
            }
            let sample = SpinSample::at(t, &y, &p, orbit.a_au, orbit.e());
            let r = eq.tide_rates(&orbit, sample.obliquity_rad, omega)?;
            let run = &mut self.run;
            run.samples.push(sample);
            run.rot_period_days.push(TAU / omega * DAYS_PER_YEAR);
            run.heating_w
                .push(crate::tides::power_w(r.heating_msun_au2_yr3));
            run.locked.push(eq.locked);
            let now = (t, r.da_dt_au_yr.abs() / orbit.a_au, r.de_dt_per_yr.abs());
            if let Some((t_prev, da, de)) = self.last_rates {
                run.orbit_change.0 += 0.5 * (da + now.1) * (t - t_prev);
                run.orbit_change.1 += 0.5 * (de + now.2) * (t - t_prev);
            }
            self.last_rates = Some(now);
            self.next += 1;
        }
        Ok(())
    }

    /// Ends the open hold at `t` (`None`: still held at the end of the run).
    fn close_hold(&mut self, t: Option<f64>) {
        if let Some(h) = self.run.jump_holds.last_mut() {
            if h.end_yr.is_none() && t.is_some() {
                h.end_yr = t;
            }
        }
    }

    fn finish(mut self, lock_time: Option<f64>) -> TidalSpinRun {
        self.run.lock_time_yr = lock_time;
        self.run
    }
}
