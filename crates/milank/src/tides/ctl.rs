//! Constant time lag (CTL) tides: Hut (1981, A&A 99, 126) for the eccentricity functions,
//! Leconte et al. (2010, A&A 516, A64) for the obliquity terms, in the form of Heller,
//! Leconte & Barnes (2011, A&A 528, A27, Sect. 2).
//!
//! Method: the bulge of body `i` lags the perturber by a fixed time `tau_i`, so each
//! wave's phase lag is proportional to its frequency (weak friction). The orbit average is
//! exact in `e` through Hut's polynomials in `e^2` ([`f1`] .. [`f5`]) and
//! `beta = sqrt(1 - e^2)`; the obliquity enters exactly. With
//! `Z_i = 3 G^2 k2_i M_j^2 (M_i + M_j) R_i^5 tau_i / a^9` ([`z_factor`]),
//! `C_i = rg_i^2 M_i R_i^2`, `w = Omega_i / n`, `c = cos psi_i`, `s = sin psi_i` and
//! `X_i = rg_i^2 R_i^2 Omega_i a n / (G M_j)`:
//!
//! - `da/dt = 2 a^2 / (G M_1 M_2) sum_i Z_i (c f2 w / beta^12 - f1 / beta^15)`;
//! - `de/dt = 11 a e / (2 G M_1 M_2) sum_i Z_i (c f4 w / beta^10 - 18 f3 / (11 beta^13))`;
//! - `dOmega_i/dt = Z_i / (2 C_i n) (2 c f2 / beta^12 - (1 + c^2) f5 w / beta^9)`;
//! - `dpsi_i/dt = Z_i s / (2 C_i n Omega_i) ((c - X_i / beta) f5 w / beta^9 - 2 f2 /
//!   beta^12)`;
//! - heating `E_i = Z_i (f1 / beta^15 - 2 c f2 w / beta^12 + (1 + c^2) / 2 f5 w^2 /
//!   beta^9)`, which is exactly the orbital plus rotational energy the tide removes.
//!
//! The rotation equation vanishes at `Omega = n f2 / (beta^3 f5) 2c / (1 + c^2)`
//! ([`equilibrium_rotation_rate_rad_yr`]), Hut's (1981) pseudo-synchronous rate (his Eq.
//! 42) at zero obliquity. Near it `dOmega/dt` is linear in `Omega`: a spin relaxes
//! exponentially with time constant `C n^2 beta^9 / (Z f5 (1 + c^2) / 2)` at fixed orbit.
//!
//! Validity: weak friction (the lag `tau` much shorter than the tidal periods), any `e`
//! below 1 and any obliquity, two bodies. The total angular momentum (with the reduced-mass
//! orbital momentum, [`super::PairState::orbital_angular_momentum`]) is conserved exactly
//! when the spins are aligned, or with one tilted spin and no other spin; a tilted planet
//! with a spinning star leaves the small term of the star's obliquity not following the
//! orbit's tilt ([`super::angular_momentum_magnitude_rate`]). The tests measure both.
//!
//! Parameters: EqTide's CTL model takes `tau` (`dTidalTau`) and refuses a `Q`
//! (`dTidalQ`) alone; it does not convert. [`time_lag_matching_cpl_yr`] gives the lag for
//! which the CTL spin and semi-major-axis rates equal the CPL ones of a given `Q` at
//! `e = 0`, `psi = 0`: `tau = 1 / (Q chi)` at the semidiurnal frequency
//! `chi = 2 |Omega - n|`.

use super::{check_per_body, PairRates, PairState, PerBody, Raised, TideRates};
use crate::error::Result;

/// Hut's `f1(e^2) = 1 + 31/2 e^2 + 255/8 e^4 + 185/16 e^6 + 25/64 e^8`.
pub fn f1(e: f64) -> f64 {
    let x = e * e;
    1.0 + x * (15.5 + x * (255.0 / 8.0 + x * (185.0 / 16.0 + x * (25.0 / 64.0))))
}

/// Hut's `f2(e^2) = 1 + 15/2 e^2 + 45/8 e^4 + 5/16 e^6`.
pub fn f2(e: f64) -> f64 {
    let x = e * e;
    1.0 + x * (7.5 + x * (45.0 / 8.0 + x * (5.0 / 16.0)))
}

/// Hut's `f3(e^2) = 1 + 15/4 e^2 + 15/8 e^4 + 5/64 e^6`.
pub fn f3(e: f64) -> f64 {
    let x = e * e;
    1.0 + x * (3.75 + x * (15.0 / 8.0 + x * (5.0 / 64.0)))
}

/// Hut's `f4(e^2) = 1 + 3/2 e^2 + 1/8 e^4`.
pub fn f4(e: f64) -> f64 {
    let x = e * e;
    1.0 + x * (1.5 + x * 0.125)
}

/// Hut's `f5(e^2) = 1 + 3 e^2 + 3/8 e^4`.
pub fn f5(e: f64) -> f64 {
    let x = e * e;
    1.0 + x * (3.0 + x * 0.375)
}

/// `Z = 3 G^2 k2 M_j^2 (M_i + M_j) R_i^5 tau / a^9` of the tide raised on the planet
/// (`on_planet`) or on the star, with `tau_yr` in years; Msun au^2 yr^-1. Validates.
pub fn z_factor(state: &PairState, tau_yr: f64, on_planet: bool) -> Result<f64> {
    state.validate()?;
    if !(tau_yr.is_finite() && tau_yr >= 0.0) {
        return Err(super::invalid(
            "tides.tau_yr",
            tau_yr,
            "time lag must be finite and >= 0",
        ));
    }
    Ok(state.raised(on_planet).z_core() * tau_yr)
}

/// The rates of both tides for time lags `tau_yr` (years, >= 0, finite). Errors for any
/// parameter out of range ([`PairState::validate`]).
pub fn rates(state: &PairState, tau_yr: PerBody<f64>) -> Result<PairRates> {
    state.validate()?;
    check_per_body("tau_yr", &tau_yr, false, "time lag ")?;
    Ok(PerBody {
        star: tide(&state.raised(false), tau_yr.star),
        planet: tide(&state.raised(true), tau_yr.planet),
    })
}

/// One tide, for validated inputs.
fn tide(r: &Raised, tau_yr: f64) -> TideRates {
    let n = r.n;
    let b = &r.body;
    let z = r.z_core() * tau_yr;
    let e = r.e;
    let beta = (1.0 - e * e).sqrt();
    let b3 = beta * beta * beta;
    let b9 = b3 * b3 * b3;
    let b10 = b9 * beta;
    let b12 = b9 * b3;
    let b13 = b12 * beta;
    let b15 = b12 * b3;
    let (f1, f2, f3, f4, f5) = (f1(e), f2(e), f3(e), f4(e), f5(e));
    let w = b.rot_rate_rad_yr / n;
    let (s, c) = (r.sin_psi, r.cos_psi);
    let cm = b.moment_of_inertia();
    let x = r.chi();
    TideRates {
        drot_rate_dt_rad_yr2: z / (2.0 * cm * n)
            * (2.0 * c * f2 / b12 - (1.0 + c * c) * f5 * w / b9),
        dobliquity_dt_rad_yr: z * s / (2.0 * cm * n * b.rot_rate_rad_yr)
            * ((c - x / beta) * f5 * w / b9 - 2.0 * f2 / b12),
        da_dt_au_yr: 2.0 * r.a_au * r.a_au / r.gm1m2 * z * (c * f2 * w / b12 - f1 / b15),
        de_dt_per_yr: 11.0 * r.a_au * e / (2.0 * r.gm1m2)
            * z
            * (c * f4 * w / b10 - 18.0 * f3 / (11.0 * b13)),
        heating_msun_au2_yr3: z
            * (f1 / b15 - 2.0 * c * f2 * w / b12 + 0.5 * (1.0 + c * c) * f5 * w * w / b9),
    }
}

/// The CTL equilibrium rotation rate, rad/yr: `n f2 / (beta^3 f5) * 2 cos psi / (1 +
/// cos^2 psi)`, where `dOmega/dt = 0` at obliquity `obliquity_rad` (Leconte et al. 2010;
/// as EqTide's `fdCTLEqRotRate`); at zero obliquity Hut's (1981) Eq. 42,
/// `n (1 + 6 e^2 + 3/8 e^4 + ...)`. Errors for `n`, `e` or the obliquity out of range.
pub fn equilibrium_rotation_rate_rad_yr(n_rad_yr: f64, e: f64, obliquity_rad: f64) -> Result<f64> {
    if !(n_rad_yr.is_finite() && n_rad_yr > 0.0) {
        return Err(super::invalid(
            "tides.n_rad_yr",
            n_rad_yr,
            "must be finite and > 0",
        ));
    }
    if !(e.is_finite() && (0.0..1.0).contains(&e)) {
        return Err(super::invalid("tides.e", e, "must be finite and in [0, 1)"));
    }
    if !(obliquity_rad.is_finite() && (0.0..=std::f64::consts::PI).contains(&obliquity_rad)) {
        return Err(super::invalid(
            "tides.obliquity_rad",
            obliquity_rad,
            "must be in [0, pi]",
        ));
    }
    let beta = (1.0 - e * e).sqrt();
    let c = obliquity_rad.cos();
    Ok(n_rad_yr * f2(e) / (beta * beta * beta * f5(e)) * 2.0 * c / (1.0 + c * c))
}

/// The time lag, yr, for which this model's `dOmega/dt` and `da/dt` at `e = 0`,
/// `psi = 0` equal those of the constant-phase-lag model with quality factor `q`:
/// `tau = 1 / (2 q |Omega - n|)`, the lag `1/Q` at the semidiurnal tidal frequency
/// `2 |Omega - n|`. It depends on the spin, so one `tau` matches one `Q` at one `Omega`
/// only. Errors for `q <= 0`, non-finite inputs or `Omega = n` (no semidiurnal wave).
pub fn time_lag_matching_cpl_yr(q: f64, rot_rate_rad_yr: f64, n_rad_yr: f64) -> Result<f64> {
    if !(q.is_finite() && q > 0.0) {
        return Err(super::invalid(
            "tides.q",
            q,
            "tidal Q must be finite and > 0",
        ));
    }
    let chi = 2.0 * (rot_rate_rad_yr - n_rad_yr).abs();
    if !(chi.is_finite() && chi > 0.0) {
        return Err(super::invalid(
            "tides.rot_rate_rad_yr",
            rot_rate_rad_yr,
            "must be finite and differ from the mean motion (no semidiurnal tide at synchronism)",
        ));
    }
    Ok(1.0 / (q * chi))
}
