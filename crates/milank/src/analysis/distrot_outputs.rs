//! The spin diagnostics VPLanet's DistRot users read (its output names `CassiniOne`,
//! `CassiniTwo`, `DynEllip`, `PrecFNat`, `COPP`), computed from a run's rows.
//!
//! - Cassini alignment. In a Cassini state the spin axis `s`, the orbit normal `n` and the
//!   normal of the invariable plane `L` (the total orbital angular momentum) are coplanar
//!   (Colombo 1966; Ward & Hamilton 2004; seed paper Sect. 2.3). With the unit vectors
//!   `u = s x n / |s x n|` (the equinox direction) and `v = L x n / |L x n|` (the direction of
//!   the orbit's node on the invariable plane), `cassini_one = |u x v|` (the sine of the angle
//!   between them: 0 in a Cassini state) and `cassini_two = u . v` (its cosine: +1 or -1).
//!   `L` is the sum over the bodies of `m sqrt(G (M* + m) a (1 - e^2)) n_j` at the same row
//!   (heliocentric two-body angular momenta), as VPLanet sums it.
//! - `dyn_ellip`: J2 / (C/MR^2), the dynamical ellipticity of the precession constant
//!   (seed paper Eq. 29).
//! - `prec_f_nat`: the natural precession rate `R(eps) = alpha(a, e) cos(eps)` (seed paper
//!   Eq. 14) at the row's orbit and obliquity, also when a forced rate drives the spin.
//! - `copp`: the climate obliquity-precession parameter `e sin(varpi + psi) sin(eps)` (the
//!   insolation forcing of Berger 1978 times sin(eps)), with the row's psi. (VPLanet 2.5.36
//!   uses the initial precession angle in it; `validation/peers/README.md`.)
//!
//! Validity: as the run's rows; `cassini_one`/`cassini_two` are undefined (NaN) when the
//! obliquity or the orbit's inclination to `L` vanishes.

use crate::constants::G_AU3_MSUN_YR2;
use crate::elements::{cross, dot, norm, orbit_normal, scale, spin_vector, Vec3};
use crate::error::Result;
use crate::simulate::{spin_params, RunResult};
use crate::system::System;

/// The names of the columns, in [`columns`] order, with their units.
pub const NAMES: [&str; 5] = [
    "cassini_one",
    "cassini_two",
    "dyn_ellip",
    "prec_f_nat_arcsec_yr",
    "copp",
];

/// One row of the diagnostics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// |u x v| (0 in a Cassini state).
    pub cassini_one: f64,
    /// u . v (+-1 in a Cassini state).
    pub cassini_two: f64,
    /// J2 / (C/MR^2).
    pub dyn_ellip: f64,
    /// Natural precession rate R(eps), rad/yr.
    pub prec_f_nat_rad_yr: f64,
    /// e sin(varpi + psi) sin(eps).
    pub copp: f64,
}

impl Row {
    /// The values in [`NAMES`] order (the rate in arcsec/yr).
    pub fn values(&self) -> [f64; 5] {
        [
            self.cassini_one,
            self.cassini_two,
            self.dyn_ellip,
            self.prec_f_nat_rad_yr * crate::constants::ARCSEC_PER_RAD,
            self.copp,
        ]
    }
}

fn unit(v: Vec3) -> Option<Vec3> {
    let n = norm(v);
    (n > 1e-300).then(|| scale(v, 1.0 / n))
}

/// The total orbital angular momentum direction at row `i` (heliocentric two-body momenta).
fn total_l(sys: &System, res: &RunResult, i: usize) -> Vec3 {
    let mut l = [0.0; 3];
    for (j, b) in res.bodies.iter().enumerate() {
        let r = &b.orbit[i];
        let (e, inc, longa, _) = r.elements();
        let m = sys.bodies[j].mass_msun;
        let h = m * (G_AU3_MSUN_YR2 * (sys.star_mass_msun + m) * r.a_au * (1.0 - e * e)).sqrt();
        let n = orbit_normal(inc, longa);
        for (k, x) in l.iter_mut().enumerate() {
            *x += h * n[k];
        }
    }
    l
}

/// The diagnostics of spin body `j` at every row of `res` (a run of `sys`); empty for a
/// body without a spin.
pub fn columns(sys: &System, res: &RunResult, j: usize) -> Result<Vec<Row>> {
    let b = &res.bodies[j];
    let Some(spin) = &b.spin else {
        return Ok(Vec::new());
    };
    let (p, _) = spin_params(sys, j)?;
    let dyn_ellip = p.j2_effective() / p.physics.moi;
    let natural = crate::spin::SpinParams {
        physics: p.physics.natural(),
        ..p
    };
    let mut out = Vec::with_capacity(spin.len());
    for (i, (o, s)) in b.orbit.iter().zip(spin).enumerate() {
        let (e, inc, longa, varpi) = o.elements();
        let n = orbit_normal(inc, longa);
        let sv = spin_vector(s.obliquity_rad, s.psi_rad, inc, longa);
        let l = total_l(sys, res, i);
        let (c1, c2) = match (unit(cross(sv, n)), unit(cross(l, n))) {
            (Some(u), Some(v)) => (norm(cross(u, v)), dot(u, v)),
            _ => (f64::NAN, f64::NAN),
        };
        out.push(Row {
            cassini_one: c1,
            cassini_two: c2,
            dyn_ellip,
            prec_f_nat_rad_yr: natural.precession_rate_rad_yr(o.a_au, e, s.obliquity_rad),
            copp: e * (varpi + s.psi_rad).sin() * s.obliquity_rad.sin(),
        });
    }
    Ok(out)
}
