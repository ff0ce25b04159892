//! Constant phase lag (CPL) tides: Ferraz-Mello, Rodriguez & Hussmann (2008, CeMDA 101,
//! 171), in the form of Heller, Leconte & Barnes (2011, A&A 528, A27, Sect. 2 and
//! Appendix) and Barnes (2017, CeMDA 129, 509).
//!
//! Method: the tidal potential of body `i` (raised by body `j`) is expanded to second
//! order in `e` and in `sin(psi_i)`; each wave lags by the same angle `1/Q_i`, with the
//! sign of its frequency. The signs (Heller et al. 2011, their `epsilon_{0..9}`; only six
//! enter) are those of the tidal frequencies
//! `2 Omega - 2n, 2 Omega - 3n, 2 Omega - n, n, Omega - 2n, Omega`
//! ([`PhaseSigns`]). With
//! `Z_i = 3 G^2 k2_i M_j^2 (M_i + M_j) R_i^5 / (n a^9 Q_i)` ([`z_factor`]),
//! `C_i = rg_i^2 M_i R_i^2`, `s = sin psi_i` and `X_i = rg_i^2 R_i^2 Omega_i a n / (G M_j)`:
//!
//! - `da/dt = a^2 / (4 G M_1 M_2) sum_i Z_i Gamma_orb,i`,
//!   `Gamma_orb = 4 e0 + e^2 (-20 e0 + 147/2 e1 + 1/2 e2 - 3 e5) - 4 s^2 (e0 - e8)`;
//! - `de/dt = -a e / (8 G M_1 M_2) sum_i Z_i (2 e0 - 49/2 e1 + 1/2 e2 + 3 e5)`;
//! - `dOmega_i/dt = -Z_i / (8 C_i n) Gamma_rot,i`,
//!   `Gamma_rot = 4 e0 + e^2 (-20 e0 + 49 e1 + e2) + 2 s^2 (-2 e0 + e8 + e9)`;
//! - `dpsi_i/dt = Z_i s / (4 C_i n Omega_i) [e0 (1 - X_i) + (e8 - e9) (1 + X_i)]`;
//! - heating `E_i = -Z_i Gamma_orb,i / 8 + Z_i Omega_i Gamma_rot,i / (8 n)` (Heller et al.
//!   2011 Eqs. 9-11 as EqTide cites them): the orbital and rotational energy the tide
//!   removes, so that heating balances [`super::mechanical_energy_rate`] exactly.
//!
//! Validity: small `e` and small obliquity (second order); the lag is the same for every
//! wave, and its sign flips discontinuously as a frequency crosses zero, so the rates are
//! piecewise constant in `Omega`. Angular momentum: exact for `e = 0`, `psi = 0`; the
//! truncation leaves a residual of fourth order. At `psi = 0` and `Omega > 2n` the
//! component along the normal changes at `(Z / 8n) (beta Gamma_orb + e^2 Gamma_e / beta -
//! Gamma_rot) = -(Z / 8n) (71/2 e^4 + 55/4 e^6 + ...)` (`beta = sqrt(1 - e^2)`,
//! `Gamma_e` the bracket of `de/dt`); at `e = 0` and `Omega > 2n`, without a star spin,
//! the magnitude changes at `(L_orb / |L|) (Z / 8n) 2 (1 - X) (1 - cos psi)^2` (with one,
//! add the term of [`super::angular_momentum_magnitude_rate`]). Both are measured by this
//! module's tests.
//!
//! Differences from VPLanet's EqTide (whose equations these are otherwise):
//! - a sign is zero when the frequency is within [`SIGN_ZERO_REL`] `n` of zero; EqTide
//!   uses an absolute 1e-10 rad/s (about 1e-4 n for a 60-day orbit), which is unit
//!   dependent;
//! - EqTide switches to a different `da/dt` when a body is tidally locked (Fleming et al.
//!   2018); that belongs to the locking logic, not here;
//! - `Z` is written with `k2/Q` (EqTide writes `-Im(k2)`, equal to `k2/Q` without its
//!   thermal-interior coupling).

use super::{check_per_body, PairRates, PairState, PerBody, Raised, TideRates};
use crate::error::Result;

/// A tidal frequency `x` counts as zero in [`PhaseSigns`] when `|x| <= SIGN_ZERO_REL n`:
/// some thousands of rounding units of `n`, so that a rotation rate set to `n` or `3n/2`
/// by arithmetic lands on the zero of its frequency, and no physical detuning is lost.
pub const SIGN_ZERO_REL: f64 = 1e-12;

/// The signs of the tidal frequencies (Heller et al. 2011's `epsilon_j`, VPLanet's
/// `iTidalEpsilon[j]`), each -1, 0 or 1, kept as `f64` for the equations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseSigns {
    /// `sgn(2 Omega - 2n)`.
    pub e0: f64,
    /// `sgn(2 Omega - 3n)`.
    pub e1: f64,
    /// `sgn(2 Omega - n)`.
    pub e2: f64,
    /// `sgn(n)`.
    pub e5: f64,
    /// `sgn(Omega - 2n)`.
    pub e8: f64,
    /// `sgn(Omega)`.
    pub e9: f64,
}

impl PhaseSigns {
    /// The signs for rotation rate `rot_rate_rad_yr` and mean motion `n_rad_yr`.
    pub fn new(rot_rate_rad_yr: f64, n_rad_yr: f64) -> Self {
        let (w, n) = (rot_rate_rad_yr, n_rad_yr);
        let zero = SIGN_ZERO_REL * n.abs();
        let sgn = |x: f64| {
            if x > zero {
                1.0
            } else if x < -zero {
                -1.0
            } else {
                0.0
            }
        };
        PhaseSigns {
            e0: sgn(2.0 * w - 2.0 * n),
            e1: sgn(2.0 * w - 3.0 * n),
            e2: sgn(2.0 * w - n),
            e5: sgn(n),
            e8: sgn(w - 2.0 * n),
            e9: sgn(w),
        }
    }

    /// `Gamma_orb` for `e^2` and `sin^2 psi` (the bracket of `da/dt`).
    pub fn gamma_orb(&self, e2: f64, sin2_psi: f64) -> f64 {
        4.0 * self.e0 + e2 * (-20.0 * self.e0 + 73.5 * self.e1 + 0.5 * self.e2 - 3.0 * self.e5)
            - 4.0 * sin2_psi * (self.e0 - self.e8)
    }

    /// `Gamma_rot` for `e^2` and `sin^2 psi` (the bracket of `dOmega/dt`).
    pub fn gamma_rot(&self, e2: f64, sin2_psi: f64) -> f64 {
        4.0 * self.e0
            + e2 * (-20.0 * self.e0 + 49.0 * self.e1 + self.e2)
            + 2.0 * sin2_psi * (-2.0 * self.e0 + self.e8 + self.e9)
    }

    /// The bracket of `de/dt`: `2 e0 - 49/2 e1 + 1/2 e2 + 3 e5`.
    pub fn gamma_ecc(&self) -> f64 {
        2.0 * self.e0 - 24.5 * self.e1 + 0.5 * self.e2 + 3.0 * self.e5
    }
}

/// `Z = 3 G^2 k2 M_j^2 (M_i + M_j) R_i^5 / (n a^9 Q)` of the tide raised on the planet
/// (`on_planet`) or on the star, Msun au^2 yr^-3. Validates `state` and `q`.
pub fn z_factor(state: &PairState, q: f64, on_planet: bool) -> Result<f64> {
    state.validate()?;
    if !(q.is_finite() && q > 0.0) {
        return Err(super::invalid(
            "tides.q",
            q,
            "tidal Q must be finite and > 0",
        ));
    }
    let r = state.raised(on_planet);
    Ok(r.z_core() / (r.n * q))
}

/// The rates of both tides for tidal quality factors `q` (> 0, finite). Errors for any
/// parameter out of range ([`PairState::validate`]).
pub fn rates(state: &PairState, q: PerBody<f64>) -> Result<PairRates> {
    state.validate()?;
    check_per_body("q", &q, true, "tidal Q ")?;
    Ok(PerBody {
        star: tide(&state.raised(false), q.star),
        planet: tide(&state.raised(true), q.planet),
    })
}

/// One tide, for validated inputs.
fn tide(r: &Raised, q: f64) -> TideRates {
    let n = r.n;
    let b = &r.body;
    let z = r.z_core() / (n * q);
    let eps = PhaseSigns::new(b.rot_rate_rad_yr, n);
    let e2 = r.e * r.e;
    let s2 = r.sin_psi * r.sin_psi;
    let g_orb = eps.gamma_orb(e2, s2);
    let g_rot = eps.gamma_rot(e2, s2);
    let c = b.moment_of_inertia();
    let x = r.chi();
    let obl_bracket = eps.e0 * (1.0 - x) + (eps.e8 - eps.e9) * (1.0 + x);
    TideRates {
        drot_rate_dt_rad_yr2: -z * g_rot / (8.0 * c * n),
        dobliquity_dt_rad_yr: z * r.sin_psi / (4.0 * c * n * b.rot_rate_rad_yr) * obl_bracket,
        da_dt_au_yr: r.a_au * r.a_au / (4.0 * r.gm1m2) * z * g_orb,
        de_dt_per_yr: -r.a_au * r.e / (8.0 * r.gm1m2) * z * eps.gamma_ecc(),
        heating_msun_au2_yr3: -z * g_orb / 8.0 + z * b.rot_rate_rad_yr * g_rot / (8.0 * n),
    }
}

/// How [`equilibrium_rotation_rate_rad_yr`] defines the CPL equilibrium rate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CplEquilibrium {
    /// `(1 + 19/2 e^2) n`: the rate at which the second-order torque of a smooth lag
    /// vanishes (Goldreich 1966, AJ 71, 1; EqTide's `EqRotRateCont`).
    Continuous,
    /// EqTide's discrete rule (`bDiscreteRot`, `EqRotRateDiscrete`): `n` for
    /// `e^2 <= 1/19`, else `3n/2`. The threshold is where the continuous rate reaches
    /// `3n/2`. The signs of these equations themselves switch elsewhere: for `psi = 0`,
    /// just above `n` the bracket `Gamma_rot` is `4 - 68 e^2` and just below it is
    /// `-4 - 28 e^2`, so `Omega = n` attracts only while `e^2 < 1/17`; above `3n/2` it is
    /// `4 + 30 e^2`, so `3n/2` attracts for `e^2 > 1/17`. Between `e^2 = 1/19` and
    /// `1/17` (e from 0.229 to 0.243) the rule and the equations disagree; the rule is
    /// kept as EqTide has it.
    Discrete,
}

/// The CPL equilibrium rotation rate, rad/yr, for mean motion `n_rad_yr` and eccentricity
/// `e` (in [0, 1)) by `rule`. Errors for `e` or `n` out of range.
pub fn equilibrium_rotation_rate_rad_yr(
    n_rad_yr: f64,
    e: f64,
    rule: CplEquilibrium,
) -> Result<f64> {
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
    let e2 = e * e;
    Ok(match rule {
        CplEquilibrium::Continuous => (1.0 + 9.5 * e2) * n_rad_yr,
        CplEquilibrium::Discrete if e2 <= 1.0 / 19.0 => n_rad_yr,
        CplEquilibrium::Discrete => 1.5 * n_rad_yr,
    })
}
