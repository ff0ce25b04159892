//! Physical and astronomical constants, each with its source.
//!
//! Internal units of the library: lengths in au, masses in solar masses, time in
//! Julian years (365.25 d) unless a name says otherwise (`_day`, `_s`), angles in
//! radians unless a name ends in `_deg` or `_arcsec`.

use std::f64::consts::PI;

/// Gaussian gravitational constant k, rad/day (IAU 1976 System of Astronomical Constants).
/// k^2 is G in au^3 Msun^-1 day^-2.
pub const K_GAUSS: f64 = 0.017_202_098_95;

/// Days in a Julian year (IAU).
pub const DAYS_PER_YEAR: f64 = 365.25;

/// G in au^3 Msun^-1 yr^-1^2 (from [`K_GAUSS`] and the Julian year).
pub const G_AU3_MSUN_YR2: f64 = (K_GAUSS * DAYS_PER_YEAR) * (K_GAUSS * DAYS_PER_YEAR);

/// Astronomical unit in metres (IAU 2012 Resolution B2, exact).
pub const AU_M: f64 = 149_597_870_700.0;

/// Speed of light, m/s (SI, exact).
pub const C_M_S: f64 = 299_792_458.0;

/// Speed of light in au/day.
pub const C_AU_DAY: f64 = C_M_S * 86_400.0 / AU_M;

/// Speed of light in au/yr (Julian year).
pub const C_AU_YR: f64 = C_AU_DAY * DAYS_PER_YEAR;

/// Earth mass in solar masses: the ratio of the nominal GM_earth = 3.986004e14 m^3/s^2 and
/// GM_sun = 1.3271244e20 m^3/s^2 of IAU 2015 Resolution B3 (Prsa et al. 2016, AJ 152, 41).
pub const MEARTH_MSUN: f64 = 3.003_489_3e-6;

/// Jupiter mass in solar masses: IAU 2015 Resolution B3 nominal
/// GM_J = 1.266_865_3e17 m^3 s^-2 over GM_sun = 1.327_124_4e20 m^3 s^-2.
pub const MJUP_MSUN: f64 = 1.266_865_3e17 / 1.327_124_4e20;

/// Earth's equatorial radius used by the seed paper, m (Prsa et al. 2016, IAU 2015 B3 nominal).
pub const REARTH_M: f64 = 6.378_1e6;

/// Earth radius in au.
pub const REARTH_AU: f64 = REARTH_M / AU_M;

/// Earth mass, kg (Prsa et al. 2016, as in the seed paper, Section 2.2).
pub const MEARTH_KG: f64 = 5.972_186e24;

/// Seconds in a Julian year (365.25 d of 86 400 s; IAU).
pub const SECONDS_PER_YEAR: f64 = DAYS_PER_YEAR * 86_400.0;

/// Nominal solar mass parameter GM_sun, m^3 s^-2 (IAU 2015 Resolution B3; Prsa et al. 2016,
/// AJ 152, 41).
pub const GM_SUN_M3_S2: f64 = 1.327_124_4e20;

/// Newtonian constant of gravitation, m^3 kg^-1 s^-2 (CODATA 2018; Tiesinga et al. 2021,
/// Rev. Mod. Phys. 93, 025010).
pub const G_SI: f64 = 6.674_30e-11;

/// Solar mass in kg: [`GM_SUN_M3_S2`] over [`G_SI`] (the quotient carries the 2.2e-5
/// uncertainty of G). Used only to express a power or an energy in SI units; every rate
/// of the library depends on masses through G M alone.
pub const MSUN_KG: f64 = GM_SUN_M3_S2 / G_SI;

/// Earth's J2 used as the reference of the hydrostatic scaling (Cook 1980, seed paper Eq. 25).
pub const J2_EARTH: f64 = 1.082_65e-3;

/// Earth's rotation rate, rad/s (seed paper, Section 2.2).
pub const NU_EARTH_RAD_S: f64 = 7.292_115e-5;

/// Venus's J2, the floor of the hydrostatic J2 scaling (Yoder 1995, "Astrometric and geodetic
/// properties of Earth and the Solar System", AGU Reference Shelf 1, Table 4: J2 = 4.458e-6).
pub const J2_VENUS: f64 = 4.458e-6;

/// Default specific polar moment of inertia C/(M R^2): Earth's value (Cook 1980; seed paper).
pub const MOI_DEFAULT: f64 = 0.33;

/// Mean obliquity of the ecliptic at J2000, arcsec (IAU 1976; the value used to rotate DE421
/// from ICRF to the J2000 ecliptic in `data/solar_system_j2000_de421.csv`).
pub const OBLIQUITY_J2000_ARCSEC: f64 = 84_381.448;

/// Arcseconds per cycle (360 x 3600): a frequency in cycles/yr times this is arcsec/yr.
pub const ARCSEC_PER_CYCLE: f64 = 1_296_000.0;

/// Arcseconds per radian.
pub const ARCSEC_PER_RAD: f64 = 180.0 * 3600.0 / PI;

/// Degrees per radian.
pub const DEG_PER_RAD: f64 = 180.0 / PI;

/// Converts a rate in rad/yr to arcsec/yr.
#[inline]
pub fn rad_yr_to_arcsec_yr(x: f64) -> f64 {
    x * ARCSEC_PER_RAD
}

/// Converts a rate in arcsec/yr to rad/yr.
#[inline]
pub fn arcsec_yr_to_rad_yr(x: f64) -> f64 {
    x / ARCSEC_PER_RAD
}

/// The mean total solar irradiance at 1 au, W/m^2: IAU 2015 Resolution B3 nominal value
/// (Prsa et al. 2016, AJ 152, 41; Kopp & Lean 2011, GRL 38, L01706).
pub const SOLAR_CONSTANT_W_M2: f64 = 1361.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_of_light_in_au_per_day() {
        // 173.144632674... au/day (IAU 2012 au, exact c).
        assert!((C_AU_DAY - 173.144_632_674_240_3).abs() < 1e-9);
    }

    #[test]
    fn jupiter_mass_ratio() {
        // IAU 2015 B3: GM_J/GM_sun = 1/1047.565 approximately.
        assert!((1.0 / MJUP_MSUN - 1047.565).abs() < 0.01);
    }
}
