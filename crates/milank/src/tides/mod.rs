//! Equilibrium tides between a star and one planet: the two models of VPLanet's EqTide
//! module, written from the papers.
//!
//! Method: each body carries a tidal bulge raised by the other; the bulge lags the line of
//! centres, and the resulting torque and dissipation change the orbit (`a`, `e`) and each
//! body's spin (rotation rate `Omega`, obliquity `psi`, measured from the orbit normal).
//! Both tides act on the orbit: the orbital rates of a pair are the sums of the
//! contributions of the tide raised on the planet by the star and of the tide raised on the
//! star by the planet ([`PairRates::da_dt_au_yr`], [`PairRates::de_dt_per_yr`]). Two
//! models of the lag:
//!
//! - [`cpl`], constant phase lag (Ferraz-Mello, Rodriguez & Hussmann 2008, CeMDA 101, 171;
//!   in the form of Heller, Leconte & Barnes 2011, A&A 528, A27 and Barnes 2017, CeMDA 129,
//!   509): each tidal wave lags by the same angle `1/Q`, whatever its frequency; an
//!   expansion to second order in `e` and in `sin(psi)`;
//! - [`ctl`], constant time lag (Hut 1981, A&A 99, 126; Leconte et al. 2010, A&A 516, A64;
//!   Heller et al. 2011): the bulge lags by a fixed time `tau`; exact in `e` (Hut's
//!   functions `f1..f5`), valid for any obliquity.
//!
//! Both are secular (orbit-averaged), for two bodies only, with the bodies' shapes given
//! by the Love number `k2` alone (no permanent figure, no spin-orbit resonance capture,
//! no precession of the spin axis: the azimuth of a spin about the orbit normal is not a
//! variable). The orbit plane is the reference plane; the `X` terms of the obliquity
//! equations account for its tilt as the spins exchange angular momentum with it.
//!
//! Units: au, solar masses, Julian years, radians ([`crate::constants`]); an energy is in
//! Msun au^2 yr^-2 and a power in Msun au^2 yr^-3 ([`power_w`] converts to watts). `G` is
//! [`G_AU3_MSUN_YR2`].
//!
//! Bookkeeping shared by the models: the mean motion `n = sqrt(G (M1 + M2) / a^3)`, the
//! orbital angular momentum with the reduced mass (`mu sqrt(G M a (1 - e^2))`, the form
//! the equations conserve: see [`PairState::orbital_angular_momentum`]), spin angular
//! momenta `C Omega` with `C = rg^2 M R^2`, and the time derivatives of the total angular
//! momentum and of the mechanical energy implied by a set of rates
//! ([`angular_momentum_rate_along_normal`], [`angular_momentum_magnitude_rate`],
//! [`mechanical_energy_rate`]).
//!
//! [`evolve`] integrates the pair in time under either model, with EqTide's tidal locking
//! (its `dMaxLockDiff` and `bForceEqSpin`: the rotation held at the equilibrium rate, with
//! the CPL `da/dt` of a locked body of Fleming et al. 2018).
//!
//! [`spec::TideSpec`] is a pair with its model, locking and span, as a `[tides]` case gives
//! it (the case reader, `crate::case::tides`, builds one).
//!
//! [`nbody_pair`] runs such a pair instead as an N-body problem with the constant-time-lag
//! force of [`crate::nbody::tides`] (REBOUNDx's `tides_constant_time_lag`; spins held
//! fixed): `[tides] model = "nbody"`.
//!
//! The planet's tide acting on a spin driven by an orbit model is
//! [`crate::spin::integrate_spin_tidal`] (run by `crate::simulate::run_with_tides`). The
//! tides' `da/dt` and `de/dt` act on the secular orbit in the tidal RD4 orbit
//! ([`crate::orbit::rd4_tidal`]: several tidal planets and the star's tide, each planet-star
//! pair by these rates); LL2 and N-body orbits do not feel them.

pub mod cpl;
pub mod ctl;
pub mod evolve;
pub mod nbody_pair;
pub mod spec;

#[cfg(test)]
mod evolve_tests;
#[cfg(test)]
mod tests;

use crate::constants::{AU_M, G_AU3_MSUN_YR2, MSUN_KG, SECONDS_PER_YEAR};
use crate::error::{Error, Result};

/// One body of the pair, as the tidal equations see it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TidalBody {
    /// Mass, Msun (> 0).
    pub mass_msun: f64,
    /// Radius, au (> 0): the radius of the tidal bulge.
    pub radius_au: f64,
    /// Love number of degree 2 (>= 0; 0 means no tide raised on this body).
    pub k2: f64,
    /// Radius of gyration `rg` (VPLanet's `dRadGyra`), in (0, 1]: `C = rg^2 M R^2`, so
    /// `rg^2` is `C/MR^2`.
    pub rad_gyra: f64,
    /// Rotation rate `Omega`, rad/yr (> 0; a retrograde spin is an obliquity above 90
    /// degrees).
    pub rot_rate_rad_yr: f64,
    /// Obliquity `psi`, rad in [0, pi]: the angle between the spin axis and the orbit
    /// normal.
    pub obliquity_rad: f64,
}

impl TidalBody {
    /// Polar moment of inertia `C = rg^2 M R^2`, Msun au^2.
    pub fn moment_of_inertia(&self) -> f64 {
        self.rad_gyra * self.rad_gyra * self.mass_msun * self.radius_au * self.radius_au
    }

    /// Spin angular momentum `C Omega`, Msun au^2 yr^-1.
    pub fn spin_angular_momentum(&self) -> f64 {
        self.moment_of_inertia() * self.rot_rate_rad_yr
    }

    /// Rotational kinetic energy `C Omega^2 / 2`, Msun au^2 yr^-2.
    pub fn spin_energy(&self) -> f64 {
        0.5 * self.moment_of_inertia() * self.rot_rate_rad_yr * self.rot_rate_rad_yr
    }

    /// Checks every field (finite and in the range its doc states); `which` names the body
    /// in the error (`"star"`, `"planet"`).
    pub fn validate(&self, which: &str) -> Result<()> {
        let check = |name: &str, v: f64, ok: bool, range: &str| {
            if v.is_finite() && ok {
                Ok(())
            } else {
                Err(invalid(
                    &format!("tides.{which}.{name}"),
                    v,
                    &format!("must be finite and {range}"),
                ))
            }
        };
        check("mass_msun", self.mass_msun, self.mass_msun > 0.0, "> 0")?;
        check("radius_au", self.radius_au, self.radius_au > 0.0, "> 0")?;
        check("k2", self.k2, self.k2 >= 0.0, ">= 0")?;
        check(
            "rad_gyra",
            self.rad_gyra,
            self.rad_gyra > 0.0 && self.rad_gyra <= 1.0,
            "in (0, 1]",
        )?;
        check(
            "rot_rate_rad_yr",
            self.rot_rate_rad_yr,
            self.rot_rate_rad_yr > 0.0,
            "> 0 (a retrograde spin is an obliquity above 90 deg)",
        )?;
        check(
            "obliquity_rad",
            self.obliquity_rad,
            (0.0..=std::f64::consts::PI).contains(&self.obliquity_rad),
            "in [0, pi]",
        )
    }
}

/// The error of an out-of-range tidal parameter.
pub(crate) fn invalid(key: &str, v: f64, what: &str) -> Error {
    Error::Invalid {
        key: key.to_string(),
        message: format!("{} {what}", crate::error::fmt_number(v)),
    }
}

/// A value per body of the pair: a parameter of the model (Q, tau) or a result
/// ([`TideRates`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PerBody<T> {
    /// For (or of the tide raised on) the star.
    pub star: T,
    /// For (or of the tide raised on) the planet.
    pub planet: T,
}

/// The state of the pair: both bodies and their relative orbit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairState {
    /// The star (the central body).
    pub star: TidalBody,
    /// The planet.
    pub planet: TidalBody,
    /// Semi-major axis of the relative orbit, au (> 0).
    pub a_au: f64,
    /// Eccentricity, in [0, 1).
    pub e: f64,
}

impl PairState {
    /// Checks both bodies and the orbit; every rate function calls it first.
    pub fn validate(&self) -> Result<()> {
        self.star.validate("star")?;
        self.planet.validate("planet")?;
        if !(self.a_au.is_finite() && self.a_au > 0.0) {
            return Err(invalid("tides.a_au", self.a_au, "must be finite and > 0"));
        }
        if !(self.e.is_finite() && (0.0..1.0).contains(&self.e)) {
            return Err(invalid("tides.e", self.e, "must be finite and in [0, 1)"));
        }
        Ok(())
    }

    /// `G (M1 + M2)`, au^3 yr^-2.
    pub fn gm_total(&self) -> f64 {
        G_AU3_MSUN_YR2 * (self.star.mass_msun + self.planet.mass_msun)
    }

    /// Mean motion `n = sqrt(G (M1 + M2) / a^3)`, rad/yr (the Keplerian rate of the
    /// relative orbit, as EqTide computes it).
    pub fn mean_motion_rad_yr(&self) -> f64 {
        (self.gm_total() / (self.a_au * self.a_au * self.a_au)).sqrt()
    }

    /// Reduced mass `mu = M1 M2 / (M1 + M2)`, Msun.
    pub fn reduced_mass_msun(&self) -> f64 {
        self.star.mass_msun * self.planet.mass_msun / (self.star.mass_msun + self.planet.mass_msun)
    }

    /// Orbital angular momentum of the relative orbit `mu sqrt(G (M1 + M2) a (1 - e^2))`,
    /// Msun au^2 yr^-1: the two-body value about the barycentre. With it, the CTL rates
    /// conserve the total angular momentum exactly (the identities `f2 - 11/2 e^2 f4 =
    /// (1 - e^2) f5` and `f1 - 9 e^2 f3 = (1 - e^2) f2` of Hut's functions close the
    /// balance), and the `X` of both models' obliquity equations is the ratio of a spin to
    /// this momentum (times `sqrt(1 - e^2)`).
    pub fn orbital_angular_momentum(&self) -> f64 {
        self.reduced_mass_msun() * (self.gm_total() * self.a_au * (1.0 - self.e * self.e)).sqrt()
    }

    /// Orbital energy `-G M1 M2 / (2 a)`, Msun au^2 yr^-2.
    pub fn orbital_energy(&self) -> f64 {
        -G_AU3_MSUN_YR2 * self.star.mass_msun * self.planet.mass_msun / (2.0 * self.a_au)
    }

    /// The component of the total angular momentum along the orbit normal,
    /// `L_orb + sum C_i Omega_i cos(psi_i)`, Msun au^2 yr^-1.
    pub fn angular_momentum_along_normal(&self) -> f64 {
        self.orbital_angular_momentum()
            + self.star.spin_angular_momentum() * self.star.obliquity_rad.cos()
            + self.planet.spin_angular_momentum() * self.planet.obliquity_rad.cos()
    }

    /// The magnitude of the total angular momentum, Msun au^2 yr^-1, for spins that lie in
    /// one plane with the orbit normal and lean the same way (equal azimuths about the
    /// normal): `sqrt((L_orb + sum S_i cos psi_i)^2 + (sum S_i sin psi_i)^2)`. The model
    /// does not follow azimuths; with at most one tilted spin this is the exact magnitude.
    pub fn angular_momentum_magnitude(&self) -> f64 {
        let (z, p) = self.spin_sums();
        let z = self.orbital_angular_momentum() + z;
        z.hypot(p)
    }

    /// `(sum S_i cos psi_i, sum S_i sin psi_i)`.
    fn spin_sums(&self) -> (f64, f64) {
        let mut z = 0.0;
        let mut p = 0.0;
        for b in [&self.star, &self.planet] {
            let (s, c) = b.obliquity_rad.sin_cos();
            z += b.spin_angular_momentum() * c;
            p += b.spin_angular_momentum() * s;
        }
        (z, p)
    }

    /// The tide raised on the star (`on_planet = false`) or on the planet, with the mass of
    /// the body that raises it.
    pub(crate) fn raised(&self, on_planet: bool) -> Raised {
        let (body, other) = if on_planet {
            (self.planet, self.star)
        } else {
            (self.star, self.planet)
        };
        let n = self.mean_motion_rad_yr();
        let (sin_psi, cos_psi) = body.obliquity_rad.sin_cos();
        Raised {
            body,
            perturber_mass_msun: other.mass_msun,
            a_au: self.a_au,
            e: self.e,
            n,
            sin_psi,
            cos_psi,
            gm1m2: G_AU3_MSUN_YR2 * self.star.mass_msun * self.planet.mass_msun,
        }
    }
}

/// One tide: the body it is raised on, the perturber's mass and the orbit, with the
/// quantities both models use.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Raised {
    pub(crate) body: TidalBody,
    pub(crate) perturber_mass_msun: f64,
    pub(crate) a_au: f64,
    pub(crate) e: f64,
    pub(crate) n: f64,
    pub(crate) sin_psi: f64,
    pub(crate) cos_psi: f64,
    /// `G M1 M2`, au^3 yr^-2 Msun.
    pub(crate) gm1m2: f64,
}

impl Raised {
    /// `3 G^2 k2 M_j^2 (M_i + M_j) R_i^5 / a^9`: the common factor of both models' `Z`
    /// (CPL divides it by `n Q`, CTL multiplies it by `tau`), Msun au^2 yr^-2.
    pub(crate) fn z_core(&self) -> f64 {
        let mj = self.perturber_mass_msun;
        let r = self.body.radius_au;
        let r5 = r * r * r * r * r;
        let a9 = self.a_au.powi(9);
        3.0 * G_AU3_MSUN_YR2
            * G_AU3_MSUN_YR2
            * self.body.k2
            * mj
            * mj
            * (self.body.mass_msun + mj)
            * r5
            / a9
    }

    /// `X = rg^2 R^2 Omega a n / (G M_j)` (Heller et al. 2011; VPLanet's `dTidalChi`): the
    /// spin angular momentum of the body over the orbital one at `e = 0`.
    pub(crate) fn chi(&self) -> f64 {
        let b = &self.body;
        b.rad_gyra * b.rad_gyra * b.radius_au * b.radius_au * b.rot_rate_rad_yr * self.a_au * self.n
            / (G_AU3_MSUN_YR2 * self.perturber_mass_msun)
    }
}

/// The rates due to one tide (raised on one body by the other).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TideRates {
    /// `dOmega/dt` of the body the tide is raised on, rad yr^-2.
    pub drot_rate_dt_rad_yr2: f64,
    /// `dpsi/dt` of that body, rad/yr.
    pub dobliquity_dt_rad_yr: f64,
    /// This tide's contribution to `da/dt`, au/yr.
    pub da_dt_au_yr: f64,
    /// This tide's contribution to `de/dt`, 1/yr.
    pub de_dt_per_yr: f64,
    /// Power dissipated in the body, Msun au^2 yr^-3 ([`power_w`] for watts): the loss
    /// of orbital plus rotational energy this tide causes.
    pub heating_msun_au2_yr3: f64,
}

/// The rates of the pair: both tides.
pub type PairRates = PerBody<TideRates>;

impl PairRates {
    /// `da/dt` of the orbit, au/yr: both tides' contributions.
    pub fn da_dt_au_yr(&self) -> f64 {
        self.star.da_dt_au_yr + self.planet.da_dt_au_yr
    }

    /// `de/dt` of the orbit, 1/yr: both tides' contributions.
    pub fn de_dt_per_yr(&self) -> f64 {
        self.star.de_dt_per_yr + self.planet.de_dt_per_yr
    }

    /// Total power dissipated in both bodies, Msun au^2 yr^-3.
    pub fn heating_msun_au2_yr3(&self) -> f64 {
        self.star.heating_msun_au2_yr3 + self.planet.heating_msun_au2_yr3
    }
}

/// A power in Msun au^2 yr^-3 in watts (with [`MSUN_KG`], [`AU_M`], [`SECONDS_PER_YEAR`]).
pub fn power_w(p_msun_au2_yr3: f64) -> f64 {
    p_msun_au2_yr3 * MSUN_KG * AU_M * AU_M
        / (SECONDS_PER_YEAR * SECONDS_PER_YEAR * SECONDS_PER_YEAR)
}

/// `dL_orb/dt` implied by the orbital rates: `L_orb (da/dt / (2a) - e de/dt / (1 - e^2))`.
fn orbital_angular_momentum_rate(state: &PairState, rates: &PairRates) -> f64 {
    let e = state.e;
    state.orbital_angular_momentum()
        * (rates.da_dt_au_yr() / (2.0 * state.a_au) - e * rates.de_dt_per_yr() / (1.0 - e * e))
}

/// `(d/dt sum S_i cos psi_i, d/dt sum S_i sin psi_i)` with `dS_i/dt = C_i dOmega_i/dt`.
fn spin_sum_rates(state: &PairState, rates: &PairRates) -> (f64, f64) {
    let mut z = 0.0;
    let mut p = 0.0;
    for (b, r) in [(&state.star, &rates.star), (&state.planet, &rates.planet)] {
        let (s, c) = b.obliquity_rad.sin_cos();
        let ds = b.moment_of_inertia() * r.drot_rate_dt_rad_yr2;
        let spin = b.spin_angular_momentum();
        z += ds * c - spin * s * r.dobliquity_dt_rad_yr;
        p += ds * s + spin * c * r.dobliquity_dt_rad_yr;
    }
    (z, p)
}

/// `d/dt` of [`PairState::angular_momentum_along_normal`] implied by `rates`, Msun au^2
/// yr^-2. Zero when both obliquities are zero and the rates conserve angular momentum; with
/// a tilted spin the orbit normal itself turns (the `X` terms), so this component is not
/// conserved even when the total is: see [`angular_momentum_magnitude_rate`].
pub fn angular_momentum_rate_along_normal(state: &PairState, rates: &PairRates) -> f64 {
    orbital_angular_momentum_rate(state, rates) + spin_sum_rates(state, rates).0
}

/// `d/dt` of [`PairState::angular_momentum_magnitude`] implied by `rates`, Msun au^2
/// yr^-2 (spins in one plane with the orbit normal, as that function assumes).
///
/// Zero to rounding for the CTL rates when both spins are aligned, or when one is tilted
/// and the other spin is negligible. With a tilted planet and a spinning star it is not
/// zero: each body's obliquity equation contains only its own tide (the `X` term turns
/// the orbit normal by the planet's torque), so the star's obliquity, measured from that
/// normal, should follow the tilt and does not. The CTL residual is
/// `|L| d|L|/dt = (Z/2n) sin^2 psi (f5 w / beta^9) S_planet S_star / L_orb`, of order
/// `X S_star / L_orb` relative to the terms (3e-8 for GJ 581 d). The CPL rates, truncated
/// at second order in `e` and `sin(psi)`, add residuals of fourth order ([`cpl`]).
pub fn angular_momentum_magnitude_rate(state: &PairState, rates: &PairRates) -> f64 {
    let (z, p) = state.spin_sums();
    let z = state.orbital_angular_momentum() + z;
    let (dz, dp) = spin_sum_rates(state, rates);
    let dz = orbital_angular_momentum_rate(state, rates) + dz;
    (z * dz + p * dp) / z.hypot(p)
}

/// `d/dt` of the mechanical energy `-G M1 M2 / (2a) + sum C_i Omega_i^2 / 2` implied by
/// `rates`, Msun au^2 yr^-3. Both models dissipate exactly what this loses:
/// `mechanical_energy_rate + heating = 0` to rounding.
pub fn mechanical_energy_rate(state: &PairState, rates: &PairRates) -> f64 {
    let orbit = -state.orbital_energy() / state.a_au * rates.da_dt_au_yr();
    let spin = |b: &TidalBody, r: &TideRates| {
        b.moment_of_inertia() * b.rot_rate_rad_yr * r.drot_rate_dt_rad_yr2
    };
    orbit + spin(&state.star, &rates.star) + spin(&state.planet, &rates.planet)
}

/// Checks a per-body model parameter (`Q`, `tau`): finite, `> 0` (`strict`) or `>= 0`.
pub(crate) fn check_per_body(name: &str, v: &PerBody<f64>, strict: bool, unit: &str) -> Result<()> {
    for (which, x) in [("star", v.star), ("planet", v.planet)] {
        let ok = x.is_finite() && if strict { x > 0.0 } else { x >= 0.0 };
        if !ok {
            let range = if strict { "> 0" } else { ">= 0" };
            return Err(invalid(
                &format!("tides.{which}.{name}"),
                x,
                &format!("{unit}must be finite and {range}"),
            ));
        }
    }
    Ok(())
}
