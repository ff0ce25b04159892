//! General relativity from the central star as a potential that keeps the map symplectic.
//!
//! # When to use it
//! For planets close to their star, where the relativistic apsidal precession competes with
//! the planetary secular frequencies (Mercury: 43 arcsec/century, about 8% of its total
//! precession; close-in exoplanets: often the dominant term). Enable it per planet
//! ([`super::whfast::WhOptions::gr`]). It changes the pericentre precession only; it does not
//! model the (much smaller) relativistic corrections to the mean motion or to planet-planet
//! interactions.
//!
//! # Method (Nobili & Roxburgh 1986, IAU Symp. 114, 105; REBOUNDx `gr_potential`,
//! Tamayo et al. 2020, MNRAS 491, 2885)
//! Each flagged planet i feels the potential energy
//!
//! ```text
//! U_i = -3 (G m_0)^2 m_i / (c^2 |r_i - r_0|^2)
//! ```
//!
//! which reproduces the orbit-averaged GR pericentre precession exactly,
//! `dvarpi/dt = 3 n G m_0 / (c^2 a (1 - e^2))`
//! (from Lagrange's equation with `<1/r^2> = 1/(a^2 sqrt(1-e^2))`). Being a function of
//! positions only, `U_i` is added to the interaction Hamiltonian: the kick gets the force
//! `F_i = -6 (G m_0)^2 m_i (r_i - r_0) / (c^2 |r_i - r_0|^4)` on the planet and `-F_i` on the
//! star (momentum is conserved), and the energy of [`super::diagnostics`] includes `U_i`.
//! The map stays symplectic and time-reversible.
//!
//! # Validity
//! First post-Newtonian order, test-particle limit (`m_i << m_0`), `G m_0 / (c^2 r) << 1`.

use crate::constants::C_AU_YR;

/// `6 (G m_0)^2 / c^2` in au^4/yr^2 for a star of gravitational parameter `mu_star`
/// (au^3/yr^2): the acceleration of a planet is `-prefactor * d / |d|^4`, d = r_i - r_0.
#[inline]
pub fn gr_acc_prefactor(mu_star_au3_yr2: f64) -> f64 {
    6.0 * mu_star_au3_yr2 * mu_star_au3_yr2 / (C_AU_YR * C_AU_YR)
}

/// Potential energy `-3 (G m_0)^2 m / (c^2 d^2)` (Msun au^2/yr^2) of a planet of mass
/// `m_msun` at heliocentric distance `d_au`.
#[inline]
pub fn gr_potential_energy(mu_star_au3_yr2: f64, m_msun: f64, d_au: f64) -> f64 {
    -0.5 * gr_acc_prefactor(mu_star_au3_yr2) * m_msun / (d_au * d_au)
}

/// The orbit-averaged GR pericentre precession rate, rad/yr:
/// `3 n mu / (c^2 a (1 - e^2))`, `n = sqrt(mu / a^3)`.
pub fn gr_precession_rate_rad_yr(mu_au3_yr2: f64, a_au: f64, e: f64) -> f64 {
    let n = (mu_au3_yr2 / (a_au * a_au * a_au)).sqrt();
    3.0 * n * mu_au3_yr2 / (C_AU_YR * C_AU_YR * a_au * (1.0 - e * e))
}
