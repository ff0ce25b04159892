//! The allowed range of every number a user gives, in one place. The case reader checks each
//! key against its limit as it reads it; [`super::SystemSpec::validate`] and the run
//! settings' `validate` apply the same limits to values set in code. An error names the key
//! and the range: `body "f".spin.rot_period_days: 0 is out of range: allowed > 0 days`.

use crate::error::{Error, Result};

/// An allowed range: a test and the words that describe it.
#[derive(Clone, Copy)]
pub struct Limit {
    /// The range as written in messages and in docs/case-file.md, e.g. `"[0, 1)"`.
    pub allowed: &'static str,
    test: fn(f64) -> bool,
}

impl std::fmt::Debug for Limit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Limit({})", self.allowed)
    }
}

/// `prefix.key` (or `key` alone when `prefix` is empty).
pub fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

impl Limit {
    /// Whether `x` is allowed (NaN never is).
    pub fn contains(&self, x: f64) -> bool {
        x.is_finite() && (self.test)(x)
    }

    /// `Ok(x)` if allowed, else [`Error::Invalid`] naming `prefix.key`.
    pub fn check(&self, prefix: &str, key: &str, x: f64) -> Result<f64> {
        if self.contains(x) {
            Ok(x)
        } else {
            Err(Error::Invalid {
                key: join(prefix, key),
                message: self.message(x),
            })
        }
    }

    /// The message for a refused value.
    pub fn message(&self, x: f64) -> String {
        if x.is_finite() {
            let x = crate::error::fmt_number(x);
            format!("{x} is out of range: allowed {}", self.allowed)
        } else {
            format!("{x} is not a finite number")
        }
    }
}

macro_rules! limit {
    ($(#[$doc:meta])* $name:ident, $allowed:expr, |$x:ident| $test:expr) => {
        $(#[$doc])*
        pub const $name: Limit = Limit { allowed: $allowed, test: { fn t($x: f64) -> bool { $test } t } };
    };
}

limit!(
    /// Any finite number (angles, rates).
    FINITE, "finite", |_x| true);
limit!(
    /// Star mass, Msun.
    STAR_MASS_MSUN, "> 0 solar masses", |x| x > 0.0);
limit!(
    /// Body mass (in the unit of its key).
    MASS, "> 0", |x| x > 0.0);
limit!(
    /// Semi-major axis, au: at most 1e6 au (5 pc), beyond which the Galaxy's tide and
    /// passing stars, not the star, rule the orbit (the Oort cloud reaches ~1e5 au).
    A_AU, "(0, 1e6] au (farther, the Galactic tide rules the orbit)", |x| x > 0.0 && x <= 1e6);
limit!(
    /// Eccentricity.
    E, "[0, 1)", |x| (0.0..1.0).contains(&x));
limit!(
    /// Inclination, deg.
    INC_DEG, "[0, 180] deg", |x| (0.0..=180.0).contains(&x));
limit!(
    /// Radius, Earth radii: at most 2200 (20 solar radii, a giant star's size; the largest
    /// planets are about 25).
    RADIUS_REARTH, "(0, 2200] Earth radii", |x| x > 0.0 && x <= 2200.0);
limit!(
    /// Obliquity, deg.
    OBLIQUITY_DEG, "[0, 180] deg", |x| (0.0..=180.0).contains(&x));
limit!(
    /// Sidereal rotation period, days.
    ROT_PERIOD_DAYS, "> 0 days", |x| x > 0.0);
limit!(
    /// C/(M R^2).
    MOI, "(0, 1]", |x| x > 0.0 && x <= 1.0);
limit!(
    /// An explicit J2.
    J2, "(0, 1)", |x| x > 0.0 && x < 1.0);
limit!(
    /// Pole right ascension, deg.
    POLE_RA_DEG, "[0, 360] deg", |x| (0.0..=360.0).contains(&x));
limit!(
    /// Pole declination, deg.
    POLE_DEC_DEG, "[-90, 90] deg", |x| (-90.0..=90.0).contains(&x));
limit!(
    /// Relative tolerance of the RD4 and spin integrators.
    TOLERANCE, "[1e-15, 1e-3]", |x| (1e-15..=1e-3).contains(&x));
limit!(
    /// N-body step, days.
    DT_DAYS, "> 0 days", |x| x > 0.0);
limit!(
    /// N-body averaging block, years.
    FILTER_YEARS, "> 0 years", |x| x > 0.0);
limit!(
    /// Output cadence, years.
    OUTPUT_YEARS, "> 0", |x| x > 0.0);
limit!(
    /// Length of a run, years (negative: into the past).
    YEARS, "finite and non-zero", |x| x != 0.0);
limit!(
    /// A comparison tolerance.
    POSITIVE, "> 0", |x| x > 0.0);

limit!(
    /// Stellar luminosity, solar units.
    LUMINOSITY_LSUN, "> 0 solar luminosities", |x| x > 0.0);
limit!(
    /// Stellar flux, W/m^2.
    FLUX_W_M2, "> 0 W/m^2", |x| x > 0.0);

/// Most output rows per body a run may write.
pub const MAX_OUTPUT_ROWS: f64 = 5.0e7;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_refuse_nan_and_name_the_key() {
        assert!(!E.contains(f64::NAN));
        assert!(E.contains(0.0) && !E.contains(1.0));
        let e = ROT_PERIOD_DAYS.check("body \"f\".spin", "rot_period_days", 0.0);
        let msg = e.unwrap_err().to_string();
        assert_eq!(
            msg,
            "body \"f\".spin.rot_period_days: 0 is out of range: allowed > 0 days"
        );
    }
}
limit!(
    /// A sweep's chaos twin: initial obliquity offset, deg.
    SWEEP_DELTA_OBLIQUITY_DEG, "(0, 1] deg", |x| x > 0.0 && x <= 1.0);
limit!(
    /// A sweep's chaos twin: separation counted as divergence, deg.
    SWEEP_THRESHOLD_DEG, "(0, 180] deg", |x| x > 0.0 && x <= 180.0);

// Tides ([`crate::tides::spec::TideSpec`], a case's `[tides]`, `[star.tides]`,
// `[body.tides]`).
limit!(
    /// Love number of degree 2: a homogeneous fluid body has 3/2, the most a body can have.
    K2, "[0, 1.5] (0: no tide on this body; 1.5, a homogeneous fluid body, is the most)",
    |x| (0.0..=1.5).contains(&x));
limit!(
    /// Tidal quality factor (CPL).
    TIDAL_Q, "> 0", |x| x > 0.0);
limit!(
    /// Tidal time lag (CTL), seconds.
    TIDAL_TAU_S, ">= 0 s", |x| x >= 0.0);
limit!(
    /// Radius of gyration (`C = rg^2 M R^2`).
    RAD_GYRA, "(0, 1]", |x| x > 0.0 && x <= 1.0);
limit!(
    /// Lock threshold: locked when `|Omega - Omega_eq| / Omega_eq` is below it (0: never
    /// locks by itself; 1 or more would lock any prograde spin below twice the equilibrium).
    MAX_LOCK_DIFF, "[0, 1)", |x| (0.0..1.0).contains(&x));
limit!(
    /// The relative change of a pair's `a / a'` before the tidal RD4 orbit recomputes its
    /// Laplace-coefficient functions (`crate::orbit::rd4_tidal`; 0: always; 1: in effect
    /// never in a run that keeps its planets).
    ALPHA_REL_TOL, "[0, 1]", |x| (0.0..=1.0).contains(&x));
limit!(
    /// Star radius, solar radii (the largest stars are ~1500).
    STAR_RADIUS_RSUN, "(0, 2000] solar radii", |x| x > 0.0 && x <= 2000.0);
limit!(
    /// Star radius, au (2000 solar radii is 9.3 au).
    STAR_RADIUS_AU, "(0, 9.3] au", |x| x > 0.0 && x <= 9.3);
limit!(
    /// Length of a tides run, years (forward from t = 0).
    TIDE_YEARS, "> 0 years (tides run forward from t = 0)", |x| x > 0.0);
