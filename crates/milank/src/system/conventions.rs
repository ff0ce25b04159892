//! Constants profiles: which reference values turn a case's numbers into physics.
//!
//! Two codes given the same case can differ only because they use different reference
//! constants. milank's own profile, [`Constants::Paper`], is the seed paper's text (Deitrick
//! et al. 2018, Sect. 2.2 and Eq. 25) with the IAU 2015 nominal masses
//! ([`crate::constants`]). [`Constants::Vplanet`] is VPLanet's (Barnes et al. 2020, PASP 132,
//! 024502; the values of its source files `src/vplanet.h` and `src/body.c`, function
//! `CalcDynEllipEq`, version 2.5, MIT licence), with which the seed paper's figures were
//! made. They differ in four numbers that change results (everything else VPLanet's DistOrb
//! and DistRot use is the same: Gaussian k = 0.01720209895, the Julian year 3.15576e7 s,
//! the day 86400 s, au = 1.495978707e11 m, c, Earth's radius 6.3781e6 m, Jupiter's
//! 7.1492e7 m):
//!
//! | quantity | paper / milank | VPLanet |
//! | --- | --- | --- |
//! | J2 of Earth in the hydrostatic scaling (Eq. 25) | 1.08265e-3 | 1.08262668e-3 |
//! | Earth's rotation rate nu_E in Eq. 25 | 7.292115e-5 rad/s (sidereal) | 2 pi / 86400 s = 7.2722052e-5 rad/s (solar day) |
//! | J2 floor (Venus) | 4.458e-6 (Yoder 1995) | 4.56e-6 |
//! | Earth mass / solar mass | 3.0034893e-6 (GM ratio, IAU 2015 B3) | 5.972186e24 kg / 1.988416e30 kg = 3.0034892e-6 |
//! | Jupiter mass / solar mass | 9.545942e-4 (GM ratio) | 1.898130e27 kg / 1.988416e30 kg = 9.545940e-4 |
//!
//! The scaling `J2 = J2_E (nu/nu_E)^2 (R/R_E)^3 (M_E/M)` with VPLanet's nu_E and J2_E is
//! `(7.292115/7.2722052)^2 x 1.08262668/1.08265 = 1.005461` times milank's for the same
//! planet: +0.546 %. On Kepler-62 f at the seed paper's point c, on Cassini state 2, that
//! moves the obliquity amplitude from 2.08 deg to 0.40 deg (VPLanet: 0.382 deg,
//! `tests/peers_vplanet.rs`).
//!
//! A profile is chosen per case (`[run] constants = "vplanet"`), and reaches the equations
//! in [`crate::system::SpinPhysics::constants`] (J2) and in the case reader (masses given in
//! Earth or Jupiter masses).

use crate::constants::{J2_EARTH, J2_VENUS, MEARTH_MSUN, MJUP_MSUN, NU_EARTH_RAD_S};

/// VPLanet's solar mass, kg (`MSUN` of its `src/vplanet.h`; Prsa et al. 2016).
pub const VPLANET_MSUN_KG: f64 = 1.988_416e30;
/// VPLanet's gravitational constant, m^3 kg^-1 s^-2 (`BIGG` of its `src/vplanet.h`): its
/// EqTide computes `G M` from it and masses in kg, where DistOrb uses the Gaussian `k`.
pub const VPLANET_BIGG: f64 = 6.67428e-11;
/// VPLanet's Earth mass, kg (`MEARTH`; Prsa et al. 2016).
pub const VPLANET_MEARTH_KG: f64 = 5.972_186e24;
/// VPLanet's Jupiter mass, kg (`MJUP`; Prsa et al. 2016).
pub const VPLANET_MJUP_KG: f64 = 1.898_130e27;
/// VPLanet's Neptune mass, kg (`MNEP`).
pub const VPLANET_MNEP_KG: f64 = 1.0244e26;
/// VPLanet's Sun radius, m (`RSUN`; Prsa et al. 2016).
pub const VPLANET_RSUN_M: f64 = 6.957e8;
/// VPLanet's Jupiter radius, m (`RJUP`; Prsa et al. 2016).
pub const VPLANET_RJUP_M: f64 = 7.1492e7;
/// Earth's J2 in VPLanet's hydrostatic scaling (`CalcDynEllipEq`, `src/body.c`).
pub const VPLANET_J2_EARTH: f64 = 1.082_626_68e-3;
/// Venus's J2, the floor of VPLanet's hydrostatic scaling (`CalcDynEllipEq`).
pub const VPLANET_J2_VENUS: f64 = 4.56e-6;
/// Earth's rotation rate in VPLanet's hydrostatic scaling, rad/s: 2 pi per 86400 s, the
/// solar day (`CalcDynEllipEq`).
pub const VPLANET_NU_EARTH_RAD_S: f64 = std::f64::consts::TAU / 86_400.0;

/// A constants profile (see the module documentation for every difference).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Constants {
    /// The seed paper's values and IAU 2015 nominal masses (milank's default).
    #[default]
    Paper,
    /// VPLanet's values (`[run] constants = "vplanet"`).
    Vplanet,
}

/// The reference values of the hydrostatic J2 scaling (seed paper Eq. 25).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HydrostaticJ2Reference {
    /// Earth's J2.
    pub j2_earth: f64,
    /// Earth's rotation rate, rad/s.
    pub nu_earth_rad_s: f64,
    /// The floor (Venus's J2).
    pub j2_floor: f64,
    /// Earth's mass, Msun (the planet mass is divided by it).
    pub mearth_msun: f64,
}

impl Constants {
    /// Every profile ([`Constants::name`] spells each).
    pub const ALL: [Constants; 2] = [Constants::Paper, Constants::Vplanet];

    /// The case-file spelling (`[run] constants`).
    pub fn name(self) -> &'static str {
        match self {
            Constants::Paper => "paper",
            Constants::Vplanet => "vplanet",
        }
    }

    /// Earth mass in solar masses (`mass_mearth`).
    pub fn mearth_msun(self) -> f64 {
        match self {
            Constants::Paper => MEARTH_MSUN,
            Constants::Vplanet => VPLANET_MEARTH_KG / VPLANET_MSUN_KG,
        }
    }

    /// Jupiter mass in solar masses (`mass_mjup`).
    pub fn mjup_msun(self) -> f64 {
        match self {
            Constants::Paper => MJUP_MSUN,
            Constants::Vplanet => VPLANET_MJUP_KG / VPLANET_MSUN_KG,
        }
    }

    /// The factor on a mass in solar masses (read with [`Constants::mearth_msun`] or
    /// [`Constants::mjup_msun`] when given in Earth or Jupiter masses) that gives the mass
    /// the tidal equations ([`crate::tides`]) see: 1 for [`Constants::Paper`]; for
    /// [`Constants::Vplanet`], VPLanet's `G M` for EqTide, `BIGG x MSUN` (6.67428e-11 x
    /// 1.988416e30 kg), over milank's `k^2 au^3 / day^2`: 1 + 8.6e-8. DistOrb and DistRot
    /// use the Gaussian `k` as milank does, so only the tides see it.
    pub fn eqtide_mass_scale(self) -> f64 {
        match self {
            Constants::Paper => 1.0,
            Constants::Vplanet => {
                let gm_k = crate::constants::G_AU3_MSUN_YR2 * crate::constants::AU_M.powi(3)
                    / (crate::constants::SECONDS_PER_YEAR * crate::constants::SECONDS_PER_YEAR);
                VPLANET_BIGG * VPLANET_MSUN_KG / gm_k
            }
        }
    }

    /// The reference values of the hydrostatic J2 scaling.
    pub fn hydrostatic_j2(self) -> HydrostaticJ2Reference {
        match self {
            Constants::Paper => HydrostaticJ2Reference {
                j2_earth: J2_EARTH,
                nu_earth_rad_s: NU_EARTH_RAD_S,
                j2_floor: J2_VENUS,
                mearth_msun: MEARTH_MSUN,
            },
            Constants::Vplanet => HydrostaticJ2Reference {
                j2_earth: VPLANET_J2_EARTH,
                nu_earth_rad_s: VPLANET_NU_EARTH_RAD_S,
                j2_floor: VPLANET_J2_VENUS,
                mearth_msun: VPLANET_MEARTH_KG / VPLANET_MSUN_KG,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vplanet_j2_scaling_is_0_546_percent_above_the_papers() {
        // The ratio quoted in the issue and in validation/peers/README.md: (7.292115e-5 /
        // (2 pi/86400))^2 x 1.08262668/1.08265 = 1.005461 (to 7 digits, by hand).
        let p = Constants::Paper.hydrostatic_j2();
        let v = Constants::Vplanet.hydrostatic_j2();
        let ratio =
            (v.j2_earth / v.nu_earth_rad_s.powi(2)) / (p.j2_earth / p.nu_earth_rad_s.powi(2));
        assert!((ratio - 1.005_461).abs() < 1e-6, "{ratio}");
    }

    #[test]
    fn vplanet_masses_are_its_kilogram_ratios() {
        // 5.972186 / 1.988416 = 3.0034892e-6 and 1.898130 / 1.988416 = 0.9545940e-3.
        assert!((Constants::Vplanet.mearth_msun() / 3.003_489_2e-6 - 1.0).abs() < 1e-7);
        assert!((Constants::Vplanet.mjup_msun() / 9.545_940e-4 - 1.0).abs() < 1e-6);
        // Against milank's GM ratios: 3e-8 and 2.4e-7 relative apart.
        assert!((Constants::Vplanet.mearth_msun() / MEARTH_MSUN - 1.0).abs() < 1e-6);
    }
}
