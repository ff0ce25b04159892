//! Spin parameters, the spin state and the right-hand side of DISTROT (seed paper Eqs. 12-25).

use crate::constants::{
    arcsec_yr_to_rad_yr, C_AU_YR, DAYS_PER_YEAR, G_AU3_MSUN_YR2, K_GAUSS, REARTH_AU,
};
use crate::error::{Error, Result};
use crate::orbit::OrbitSample;
use crate::system::SpinPhysics;
use std::f64::consts::TAU;

/// Largest precession constant over rotation rate (alpha / nu) the spin model accepts
/// ([`SpinParams::check_rotation`]): 1e-2, five orders of magnitude above Earth's 1e-7, so
/// that every planet the seed paper and La2004 consider passes and only rotation slow
/// enough to break the gyroscopic averaging is refused.
pub const MAX_ALPHA_OVER_SPIN: f64 = 1e-2;

/// Physical parameters of a spinning planet and its star.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinParams {
    /// Mass of the host star, Msun.
    pub star_mass_msun: f64,
    /// Mass of the planet, Msun.
    pub body_mass_msun: f64,
    /// Mean radius of the planet, au.
    pub radius_au: f64,
    /// The planet's spin physics as the case gave it (rotation period, C/MR^2, J2 rule,
    /// forced precession): the same struct from the case file to these equations.
    pub physics: SpinPhysics,
    /// The initial obliquity, rad: the reference `eps0` of a forced rate that scales as
    /// `F cos(eps) / cos(eps0)` ([`SpinPhysics::forced_precession_cos_scaling`], the
    /// obliquity dependence of any torque on the equatorial bulge, Laskar 1986), so that the
    /// rate is `F` at `eps0`. Unused otherwise.
    pub obliquity0_rad: f64,
    /// Include the relativistic (geodetic) spin precession `p_g = delta_R / 2`.
    pub gr: bool,
}

impl SpinParams {
    /// Checks that every parameter is finite and in range (the spin physics against
    /// [`crate::system::limits`]); the solver calls it first.
    pub fn validate(&self) -> Result<()> {
        let bad = |what: &str, v: f64| Error::Physics {
            context: "spin parameters".into(),
            message: format!("{what} = {v} is not allowed"),
        };
        let pos = |what: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(bad(what, v))
            }
        };
        pos("star mass (Msun)", self.star_mass_msun)?;
        pos("planet radius (au)", self.radius_au)?;
        self.physics.validate("spin")?;
        if !(self.body_mass_msun.is_finite() && self.body_mass_msun >= 0.0) {
            return Err(bad("planet mass (Msun)", self.body_mass_msun));
        }
        if self.physics.j2.is_none() && self.body_mass_msun <= 0.0 {
            return Err(bad(
                "planet mass (Msun) (the hydrostatic J2 scaling needs a mass > 0)",
                self.body_mass_msun,
            ));
        }
        if self.physics.forced_precession_cos_scaling {
            let e0 = self.obliquity0_rad;
            if !(e0.is_finite() && e0.cos().abs() > 1e-6) {
                return Err(bad(
                    "reference obliquity of the forced precession (rad; cos must not vanish)",
                    e0,
                ));
            }
        }
        Ok(())
    }

    /// The one check of a rotation period, made by every command before it integrates or
    /// tabulates a spin (`run`, `sweep`, `compare`, `map`, `cassini`, Python), with `body`
    /// naming it in the error:
    /// - not faster than break-up ([`crate::system::breakup_period_days`]): no rigid planet
    ///   spins that fast, and the hydrostatic J2 grows without bound;
    /// - a precession constant alpha at (`a_au`, `e`) at most [`MAX_ALPHA_OVER_SPIN`] of
    ///   the rotation rate: DISTROT's equations (seed paper Eqs. 12-15) average the torque
    ///   over the rotation, valid only while the axis precesses far more slowly than the
    ///   planet turns (the gyroscopic approximation; Earth: alpha / nu ~ 1e-7). Slower
    ///   rotation is outside the model, and the floored J2 makes alpha grow as the period
    ///   (1e12 days would need ~1e11 integration steps).
    pub fn check_rotation(&self, body: &str, a_au: f64, e: f64) -> Result<()> {
        let p = self.physics.rot_period_days;
        let shown = crate::error::fmt_number(p);
        let key = format!("body \"{body}\".spin.rot_period_days");
        let refuse = |message: String| {
            Err(Error::Invalid {
                key: key.clone(),
                message,
            })
        };
        if self.body_mass_msun > 0.0 {
            let breakup = crate::system::breakup_period_days(self.body_mass_msun, self.radius_au);
            if p < breakup {
                return refuse(format!(
                    "{shown} d is faster than break-up ({breakup:.4} d for this mass and radius): \
                     no rigid planet spins that fast"
                ));
            }
        }
        let alpha_rad_day = self.precession_constant_rad_yr(a_au, e) / DAYS_PER_YEAR;
        let ratio = alpha_rad_day / self.rotation_rate_rad_day();
        if ratio.is_nan() || ratio > MAX_ALPHA_OVER_SPIN {
            return refuse(format!(
                "{shown} d is too slow for the spin model: its precession constant ({:.3e} \
                 arcsec/yr) is {ratio:.1e} of the rotation rate, above {MAX_ALPHA_OVER_SPIN:e} \
                 (DISTROT averages the torque over the rotation: the axis must precess far \
                 more slowly than the planet turns)",
                self.precession_constant_rad_yr(a_au, e) * crate::constants::ARCSEC_PER_RAD
            ));
        }
        Ok(())
    }

    /// Rotation rate nu, rad/day.
    pub fn rotation_rate_rad_day(&self) -> f64 {
        TAU / self.physics.rot_period_days
    }

    /// J2 actually used: the explicit value, or the hydrostatic scaling (seed paper Eq. 25;
    /// Brasser et al. 2014) `J2_E (nu/nu_E)^2 (R/R_E)^3 (M/M_E)^-1` floored at Venus's J2
    /// (Yoder 1995), with the reference values of the spin's constants profile
    /// ([`crate::system::conventions`]).
    pub fn j2_effective(&self) -> f64 {
        if let Some(j2) = self.physics.j2 {
            return j2;
        }
        let r = self.physics.constants.hydrostatic_j2();
        let nu_rad_s = self.rotation_rate_rad_day() / 86_400.0;
        let hydro = r.j2_earth
            * (nu_rad_s / r.nu_earth_rad_s).powi(2)
            * (self.radius_au / REARTH_AU).powi(3)
            / (self.body_mass_msun / r.mearth_msun);
        hydro.max(r.j2_floor)
    }

    /// Precession constant `alpha = R(eps) / cos(eps)`, rad/yr (seed paper Eq. 29):
    /// `3 k^2 M* / (a^3 nu) * J2 / (C/MR^2) * S0` with `S0 = (1-e^2)^(-3/2)/2`. It is the
    /// physical constant of the bulge torque and ignores any forced precession rate.
    pub fn precession_constant_rad_yr(&self, a_au: f64, e: f64) -> f64 {
        let s0 = 0.5 / (1.0 - e * e).powf(1.5);
        // k^2 M*/a^3 in day^-2 over nu in rad/day: rad/day.
        let per_day = 3.0 * K_GAUSS * K_GAUSS * self.star_mass_msun
            / (a_au * a_au * a_au * self.rotation_rate_rad_day())
            * (self.j2_effective() / self.physics.moi)
            * s0;
        per_day * DAYS_PER_YEAR
    }

    /// The axial precession rate used in the equations, rad/yr: the forced rate when one is
    /// set, else `R(eps) = alpha cos(eps)` (seed paper Eq. 14).
    pub fn precession_rate_rad_yr(&self, a_au: f64, e: f64, obliquity_rad: f64) -> f64 {
        self.rate_from_cos(a_au, e, obliquity_rad.cos())
    }

    /// The precession-rate law with its constants evaluated once (for many right-hand
    /// sides; [`RateLaw::rate`] equals [`SpinParams::precession_rate_rad_yr`] to rounding).
    pub(crate) fn rate_law(&self) -> RateLaw {
        match self.physics.forced_precession_arcsec_yr {
            Some(f) if self.physics.forced_precession_cos_scaling => {
                RateLaw::ForcedCos(arcsec_yr_to_rad_yr(f) / self.obliquity0_rad.cos())
            }
            Some(f) => RateLaw::Forced(arcsec_yr_to_rad_yr(f)),
            // alpha at a = 1 au, e = 0 is the constant times S0(0) = 1/2.
            None => RateLaw::Natural(2.0 * self.precession_constant_rad_yr(1.0, 0.0)),
        }
    }

    fn rate_from_cos(&self, a_au: f64, e: f64, cos_eps: f64) -> f64 {
        match self.physics.forced_precession_arcsec_yr {
            Some(f) if self.physics.forced_precession_cos_scaling => {
                arcsec_yr_to_rad_yr(f) * cos_eps / self.obliquity0_rad.cos()
            }
            Some(f) => arcsec_yr_to_rad_yr(f),
            None => self.precession_constant_rad_yr(a_au, e) * cos_eps,
        }
    }

    /// Relativistic spin precession `p_g = delta_R / 2`, rad/yr (Barker & O'Connell 1970;
    /// seed paper Eq. 11: `delta_R = 3 n^3 a^2 / (c^2 (1 - e^2))`, `n = sqrt(G (M* + m)/a^3)`);
    /// zero when [`SpinParams::gr`] is false.
    pub fn gr_precession_rad_yr(&self, a_au: f64, e: f64) -> f64 {
        if !self.gr {
            return 0.0;
        }
        let n =
            (G_AU3_MSUN_YR2 * (self.star_mass_msun + self.body_mass_msun) / a_au.powi(3)).sqrt();
        0.5 * 3.0 * n.powi(3) * a_au * a_au / (C_AU_YR * C_AU_YR * (1.0 - e * e))
    }
}

/// [`SpinParams::precession_rate_rad_yr`] with its constants folded (see
/// [`SpinParams::rate_law`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum RateLaw {
    /// `R = K S0(e) / a^3 cos(eps)` with `K` in rad/yr au^3 (seed paper Eqs. 14-15).
    Natural(f64),
    /// A constant forced rate, rad/yr.
    Forced(f64),
    /// `F cos(eps) / cos(eps0)`: the factor `F / cos(eps0)`, rad/yr.
    ForcedCos(f64),
}

impl RateLaw {
    /// The rate, rad/yr, for `cos(eps)` and `S0(e) / a^3` (1/au^3).
    #[inline(always)]
    pub(crate) fn rate(&self, cos_eps: f64, s0_over_a3: f64) -> f64 {
        match *self {
            RateLaw::Natural(k) => k * s0_over_a3 * cos_eps,
            RateLaw::Forced(r) => r,
            RateLaw::ForcedCos(f) => f * cos_eps,
        }
    }
}

/// Spin-axis direction relative to the moving orbit: `xi = sin eps sin psi`,
/// `zeta = sin eps cos psi`, `chi = cos eps` (seed paper Eqs. 19-21).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpinState {
    /// sin(eps) sin(psi).
    pub xi: f64,
    /// sin(eps) cos(psi).
    pub zeta: f64,
    /// cos(eps).
    pub chi: f64,
}

impl SpinState {
    /// From obliquity `eps` and precession angle `psi` (radians; conventions of
    /// [`crate::elements`]).
    pub fn from_angles(obliquity_rad: f64, psi_rad: f64) -> Self {
        let (se, ce) = obliquity_rad.sin_cos();
        let (sp, cp) = psi_rad.sin_cos();
        SpinState {
            xi: se * sp,
            zeta: se * cp,
            chi: ce,
        }
    }

    /// From the integrated variables `y = (xi, zeta, chi)` (the first three of `y`).
    pub(crate) fn from_slice(y: &[f64]) -> Self {
        SpinState {
            xi: y[0],
            zeta: y[1],
            chi: y[2],
        }
    }

    /// The integrated variables `(xi, zeta, chi)`.
    pub(crate) fn to_array(self) -> [f64; 3] {
        [self.xi, self.zeta, self.chi]
    }

    /// Obliquity, rad in [0, pi]: `atan2(hypot(xi, zeta), chi)` (exact for any norm).
    pub fn obliquity_rad(&self) -> f64 {
        self.xi.hypot(self.zeta).atan2(self.chi)
    }

    /// Precession angle psi, rad in [0, 2 pi) (0 when the obliquity is 0 or 180 deg).
    pub fn psi_rad(&self) -> f64 {
        if self.xi == 0.0 && self.zeta == 0.0 {
            return 0.0;
        }
        crate::elements::wrap_2pi(self.xi.atan2(self.zeta))
    }

    /// `xi^2 + zeta^2 + chi^2`: 1 for a unit axis; conserved by the equations of motion.
    pub fn norm_sq(&self) -> f64 {
        self.xi * self.xi + self.zeta * self.zeta + self.chi * self.chi
    }
}

/// The orbit-plane rotation terms `(A, B, Gamma)` of seed paper Eqs. 16-18, 1/yr.
pub fn orbit_rotation_terms(orbit: &OrbitSample) -> (f64, f64, f64) {
    let (p, q) = (orbit.p, orbit.q);
    let (pd, qd) = (orbit.dpdt_per_yr, orbit.dqdt_per_yr);
    let gamma = q * pd - p * qd;
    let f = 2.0 / (1.0 - p * p - q * q).sqrt();
    (f * (qd + p * gamma), f * (pd - q * gamma), gamma)
}

/// d(xi, zeta, chi)/dt, rad/yr, for the spin state `s` on the orbit `orbit`:
/// `dxi = -B chi + zeta W`, `dzeta = A chi - xi W`, `dchi = B xi - A zeta`, with
/// `W = R(eps) - 2 Gamma - p_g` and `R(eps) = alpha chi` (or the forced rate). Derived from
/// seed paper Eqs. 12-13 by the chain rule; equal to its Eqs. 22-24 for `chi >= 0`.
/// Returns non-finite values for an orbit with `p^2 + q^2 >= 1` or `e >= 1`.
pub fn spin_derivatives(params: &SpinParams, orbit: &OrbitSample, s: &SpinState) -> [f64; 3] {
    let e = orbit.e();
    let (a, b, gamma) = orbit_rotation_terms(orbit);
    let r = params.rate_from_cos(orbit.a_au, e, s.chi);
    let w = r - 2.0 * gamma - params.gr_precession_rad_yr(orbit.a_au, e);
    [
        -b * s.chi + s.zeta * w,
        a * s.chi - s.xi * w,
        b * s.xi - a * s.zeta,
    ]
}
