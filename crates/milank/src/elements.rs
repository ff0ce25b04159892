//! Orbital elements, state vectors, the Poincaré-like variables h, k, p, q, reference-plane
//! rotations (invariable plane) and the spin-axis angles (obliquity, precession angle).
//!
//! Conventions (seed paper, Deitrick et al. 2018, Eqs. 1-4 and Fig. 1):
//! - `h = e sin(varpi)`, `k = e cos(varpi)`, `p = sin(i/2) sin(Omega)`, `q = sin(i/2) cos(Omega)`.
//! - `varpi = omega + Omega` is a dog-leg angle; it stays defined at i = 0 and i = 180 deg.
//! - The orbit normal is `n = (sin i sin Omega, -sin i cos Omega, cos i)`.
//! - Spin axis: obliquity `eps` is the angle between spin `s` and orbit normal `n`. The vernal
//!   point (equinox) is along `s x n`. The precession angle `psi = Lambda - Omega`, with
//!   `Lambda` the angle from the equinox to the ascending node measured prograde in the orbit
//!   plane (seed paper Fig. 1), so that `varpi + psi` is the longitude of pericentre from the
//!   moving equinox (La2004's `varpi_from_moving_equinox`). Under the stellar torque `psi`
//!   increases (`dpsi/dt = R(eps) > 0`): the equinox regresses.
//!
//! All angles here are radians; `mu` is G (M + m) in whatever units the positions and
//! velocities use (au and au/yr in the library).

use std::f64::consts::{PI, TAU};

/// A 3-vector of f64 (position, velocity, angular momentum...).
pub type Vec3 = [f64; 3];

/// Dot product.
#[inline]
pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Cross product a x b.
#[inline]
pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Euclidean norm.
#[inline]
pub fn norm(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}

/// a s.
#[inline]
pub fn scale(a: Vec3, s: f64) -> Vec3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// a + b.
#[inline]
pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// a - b.
#[inline]
pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Wraps an angle to [0, 2 pi).
#[inline]
pub fn wrap_2pi(x: f64) -> f64 {
    let y = x.rem_euclid(TAU);
    if y >= TAU {
        0.0
    } else {
        y
    }
}

/// Wraps an angle to (-pi, pi].
#[inline]
pub fn wrap_pi(x: f64) -> f64 {
    let y = wrap_2pi(x);
    if y > PI {
        y - TAU
    } else {
        y
    }
}

/// Keplerian elements of one orbit (radians, au).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Elements {
    /// Semi-major axis, au.
    pub a_au: f64,
    /// Eccentricity, [0, 1).
    pub e: f64,
    /// Inclination to the reference plane, rad, [0, pi].
    pub inc: f64,
    /// Longitude of the ascending node Omega, rad.
    pub longa: f64,
    /// Longitude of pericentre varpi = omega + Omega, rad.
    pub varpi: f64,
    /// Mean anomaly, rad.
    pub mean_anomaly: f64,
}

impl Elements {
    /// (h, k, p, q) of the seed paper's Eqs. 1-4.
    pub fn hkpq(&self) -> [f64; 4] {
        let s = (0.5 * self.inc).sin();
        [
            self.e * self.varpi.sin(),
            self.e * self.varpi.cos(),
            s * self.longa.sin(),
            s * self.longa.cos(),
        ]
    }

    /// Unit orbit normal in the reference frame.
    pub fn normal(&self) -> Vec3 {
        orbit_normal(self.inc, self.longa)
    }
}

/// e, inc, Omega, varpi from (h, k, p, q). `p^2 + q^2 <= 1` is required (clamped).
pub fn from_hkpq(hkpq: [f64; 4]) -> (f64, f64, f64, f64) {
    let [h, k, p, q] = hkpq;
    let e = h.hypot(k);
    let s = p.hypot(q).min(1.0);
    let inc = 2.0 * s.asin();
    let longa = if s > 0.0 { wrap_2pi(p.atan2(q)) } else { 0.0 };
    let varpi = if e > 0.0 { wrap_2pi(h.atan2(k)) } else { 0.0 };
    (e, inc, longa, varpi)
}

/// Unit orbit normal `(sin i sin Omega, -sin i cos Omega, cos i)`.
pub fn orbit_normal(inc: f64, longa: f64) -> Vec3 {
    [inc.sin() * longa.sin(), -inc.sin() * longa.cos(), inc.cos()]
}

/// Inclination and node of a (not necessarily unit) orbit normal. At i = 0 or pi, Omega = 0.
pub fn inc_longa_of_normal(n: Vec3) -> (f64, f64) {
    let hxy = n[0].hypot(n[1]);
    let inc = hxy.atan2(n[2]);
    let longa = if hxy > 0.0 {
        wrap_2pi(n[0].atan2(-n[1]))
    } else {
        0.0
    };
    (inc, longa)
}

/// Rotation matrix (rows) from the orbit frame (x to the node, z along the normal) to the
/// reference frame: `R = Rz(Omega) Rx(i)`; returns the columns N, M, n.
fn orbit_axes(inc: f64, longa: f64) -> (Vec3, Vec3, Vec3) {
    let (si, ci) = inc.sin_cos();
    let (so, co) = longa.sin_cos();
    let node = [co, so, 0.0];
    let m = [-so * ci, co * ci, si];
    let n = [so * si, -co * si, ci];
    (node, m, n)
}

/// Eccentric anomaly from mean anomaly for an ellipse (Newton with a bisection fallback;
/// converged to a few ulp).
pub fn eccentric_anomaly(mean_anomaly: f64, e: f64) -> f64 {
    const MAX_NEWTON: usize = 50;
    let m = wrap_pi(mean_anomaly);
    let mut x = if e < 0.8 { m } else { PI.copysign(m) };
    // f(E) = E - e sin E - M, monotone increasing on [-pi, pi].
    let (mut lo, mut hi) = (-PI, PI);
    for _ in 0..MAX_NEWTON {
        let f = x - e * x.sin() - m;
        if f > 0.0 {
            hi = hi.min(x);
        } else {
            lo = lo.max(x);
        }
        let fp = 1.0 - e * x.cos();
        let mut nx = x - f / fp;
        if !(nx > lo && nx < hi && nx.is_finite()) {
            nx = 0.5 * (lo + hi);
        }
        if (nx - x).abs() <= 4.0 * f64::EPSILON * (1.0 + x.abs()) {
            x = nx;
            break;
        }
        x = nx;
    }
    x + (mean_anomaly - m)
}

/// Position and velocity from elements; `mu = G (M + m)` in units of the result.
pub fn to_state(mu: f64, el: &Elements) -> (Vec3, Vec3) {
    let (node, mvec, _n) = orbit_axes(el.inc, el.longa);
    let omega = el.varpi - el.longa;
    let (sw, cw) = omega.sin_cos();
    // Perifocal axes P (to pericentre), Q.
    let pv = add(scale(node, cw), scale(mvec, sw));
    let qv = add(scale(node, -sw), scale(mvec, cw));
    let a = el.a_au;
    let e = el.e;
    let big_e = eccentric_anomaly(el.mean_anomaly, e);
    let (se, ce) = big_e.sin_cos();
    let b = a * (1.0 - e * e).sqrt();
    let x = a * (ce - e);
    let y = b * se;
    let n = (mu / (a * a * a)).sqrt();
    let rdot = n * a / (1.0 - e * ce);
    let vx = -a * se * rdot / a;
    let vy = b * ce * rdot / a;
    let r = add(scale(pv, x), scale(qv, y));
    let v = add(scale(pv, vx), scale(qv, vy));
    (r, v)
}

/// Elements from position and velocity (`mu = G (M + m)`). Works for every e < 1 and any
/// inclination, including i = 0 and i = pi (then Omega = 0 and varpi is still meaningful).
/// Returns `None` for an unbound or degenerate (radial) orbit.
pub fn from_state(mu: f64, r: Vec3, v: Vec3) -> Option<Elements> {
    let rn = norm(r);
    let hvec = cross(r, v);
    let hn = norm(hvec);
    if rn.is_nan() || rn <= 0.0 || hn.is_nan() || hn <= 0.0 || !mu.is_finite() {
        return None;
    }
    let v2 = dot(v, v);
    let inv_a = 2.0 / rn - v2 / mu;
    if inv_a.is_nan() || inv_a <= 0.0 {
        return None;
    }
    let a = 1.0 / inv_a;
    let evec = sub(scale(cross(v, hvec), 1.0 / mu), scale(r, 1.0 / rn));
    let e = norm(evec);
    if e >= 1.0 {
        return None;
    }
    let (inc, longa) = inc_longa_of_normal(hvec);
    let (node, mvec, _n) = orbit_axes(inc, longa);
    // Argument of the position (true longitude from the node, in the orbit plane).
    let u = dot(r, mvec).atan2(dot(r, node));
    let (omega, f) = if e > 1e-14 {
        let w = dot(evec, mvec).atan2(dot(evec, node));
        (w, u - w)
    } else {
        (0.0, u)
    };
    let big_e = ((1.0 - e * e).sqrt() * f.sin()).atan2(e + f.cos());
    let mean_anomaly = wrap_2pi(big_e - e * big_e.sin());
    Some(Elements {
        a_au: a,
        e,
        inc,
        longa,
        varpi: wrap_2pi(longa + omega),
        mean_anomaly,
    })
}

/// A proper rotation, stored as rows: `new = R old`.
/// A rotation matrix (row-major), applied as `R x`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotation(pub [[f64; 3]; 3]);

impl Rotation {
    /// No rotation.
    pub const IDENTITY: Rotation = Rotation([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);

    /// Applies the rotation to a vector.
    pub fn apply(&self, x: Vec3) -> Vec3 {
        let m = &self.0;
        [dot(m[0], x), dot(m[1], x), dot(m[2], x)]
    }

    /// The smallest rotation that turns `l` onto the new z axis (Rodrigues' formula about
    /// `l x z`). For a small tilt the new x axis stays close to the old one, so longitudes
    /// (Omega, varpi) keep their meaning; this takes elements into the invariable plane
    /// when `l` is the total orbital angular momentum. Identity when `l` is along +z.
    pub fn to_plane_normal(l: Vec3) -> Rotation {
        let ln = norm(l);
        let lh = scale(l, 1.0 / ln);
        let axis = cross(lh, [0.0, 0.0, 1.0]);
        let s = norm(axis);
        let c = lh[2];
        if s < 1e-300 {
            if c > 0.0 {
                return Rotation::IDENTITY;
            }
            return Rotation([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]);
        }
        let u = scale(axis, 1.0 / s);
        let k = 1.0 - c;
        // R = c I + s [u]x + (1 - c) u u^T
        Rotation([
            [
                c + k * u[0] * u[0],
                k * u[0] * u[1] - s * u[2],
                k * u[0] * u[2] + s * u[1],
            ],
            [
                k * u[1] * u[0] + s * u[2],
                c + k * u[1] * u[1],
                k * u[1] * u[2] - s * u[0],
            ],
            [
                k * u[2] * u[0] - s * u[1],
                k * u[2] * u[1] + s * u[0],
                c + k * u[2] * u[2],
            ],
        ])
    }

    /// Rotation about the x axis by `angle` (a frame rotation: coordinates of a fixed vector
    /// in a frame turned by +angle about x). Used for equatorial -> ecliptic with the obliquity.
    pub fn frame_about_x(angle: f64) -> Rotation {
        let (s, c) = angle.sin_cos();
        Rotation([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])
    }
}

/// Spin unit vector from obliquity and precession angle relative to an orbit (radians).
pub fn spin_vector(obliquity: f64, psi: f64, inc: f64, longa: f64) -> Vec3 {
    let (node, mvec, n) = orbit_axes(inc, longa);
    let lam = -psi - longa; // angle node -> equinox, prograde in the orbit plane
    let gamma = add(scale(node, lam.cos()), scale(mvec, lam.sin()));
    let ng = cross(n, gamma);
    add(scale(n, obliquity.cos()), scale(ng, obliquity.sin()))
}

/// Obliquity and precession angle (radians, psi in [0, 2 pi)) of spin vector `s` relative to
/// the orbit (inc, longa). At zero obliquity psi is undefined and returned as 0.
pub fn spin_angles(s: Vec3, inc: f64, longa: f64) -> (f64, f64) {
    let (node, mvec, n) = orbit_axes(inc, longa);
    let sn = norm(s);
    let s = scale(s, 1.0 / sn);
    let gamma = cross(s, n);
    let sin_eps = norm(gamma);
    let obliquity = sin_eps.atan2(dot(s, n));
    if sin_eps < 1e-300 {
        return (obliquity, 0.0);
    }
    let lam = dot(gamma, mvec).atan2(dot(gamma, node));
    (obliquity, wrap_2pi(-lam - longa))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (h, k, p, q) of the seed paper's Eqs. 1-4 and back: the closed forms h = e sin varpi,
    /// k = e cos varpi, p = sin(i/2) sin Omega, q = sin(i/2) cos Omega, and from_hkpq their
    /// inverse, to rounding, over e in [0, 0.9], i in [0, 170] deg and every angle.
    #[test]
    fn hkpq_closed_forms_and_inverse() {
        for n in 0..200 {
            let x = n as f64;
            let el = Elements {
                a_au: 1.0,
                e: 0.9 * ((x * 0.37).sin() * 0.5 + 0.5),
                inc: (170.0 * ((x * 0.53).cos() * 0.5 + 0.5)).to_radians(),
                longa: wrap_2pi(x * 1.3),
                varpi: wrap_2pi(x * 2.1 + 0.2),
                mean_anomaly: 0.0,
            };
            let [h, k, p, q] = el.hkpq();
            let s = (0.5 * el.inc).sin();
            assert!((h - el.e * el.varpi.sin()).abs() < 1e-15);
            assert!((k - el.e * el.varpi.cos()).abs() < 1e-15);
            assert!((p - s * el.longa.sin()).abs() < 1e-15);
            assert!((q - s * el.longa.cos()).abs() < 1e-15);
            let (e, inc, longa, varpi) = from_hkpq([h, k, p, q]);
            assert!((e - el.e).abs() < 1e-14, "e {e} vs {}", el.e);
            assert!((inc - el.inc).abs() < 1e-9, "inc {inc} vs {}", el.inc);
            if el.e > 1e-3 {
                assert!(wrap_pi(varpi - el.varpi).abs() < 1e-12, "varpi");
            }
            if el.inc > 1e-3 {
                assert!(wrap_pi(longa - el.longa).abs() < 1e-12, "longa");
            }
        }
        assert_eq!(from_hkpq([0.0; 4]), (0.0, 0.0, 0.0, 0.0));
    }

    #[test]
    fn state_round_trip() {
        let mu = 39.47;
        for &(e, inc) in &[
            (0.0, 0.0),
            (0.3, 0.0),
            (0.1, 1.0),
            (0.9, PI),
            (0.5, 3.0),
            (0.2, 1e-9),
        ] {
            let el = Elements {
                a_au: 1.3,
                e,
                inc,
                longa: if inc > 0.0 && inc < PI { 1.1 } else { 0.0 },
                varpi: 2.3,
                mean_anomaly: 0.7,
            };
            let (r, v) = to_state(mu, &el);
            let b = from_state(mu, r, v).unwrap();
            assert!((b.a_au - el.a_au).abs() < 1e-12);
            assert!((b.e - e).abs() < 1e-12);
            assert!((b.inc - inc).abs() < 1e-12);
            if e > 0.0 {
                assert!(
                    wrap_pi(b.varpi - el.varpi).abs() < 1e-9,
                    "{e} {inc} {}",
                    b.varpi
                );
            }
            let (r2, v2) = to_state(mu, &b);
            assert!(norm(sub(r, r2)) < 1e-12 && norm(sub(v, v2)) < 1e-12);
        }
    }

    #[test]
    fn plane_rotation_takes_l_to_z() {
        for l in [
            [0.1, -0.2, 1.0],
            [1.0, 2.0, -0.5],
            [0.0, 0.0, 3.0],
            [1e-9, 0.0, 1.0],
        ] {
            let r = Rotation::to_plane_normal(l);
            let z = r.apply(l);
            assert!(z[0].abs() < 1e-12 * norm(l) && z[1].abs() < 1e-12 * norm(l) && z[2] > 0.0);
            // Proper rotation: orthonormal rows.
            for i in 0..3 {
                for j in 0..3 {
                    let d = dot(r.0[i], r.0[j]);
                    assert!((d - if i == j { 1.0 } else { 0.0 }).abs() < 1e-14);
                }
            }
        }
    }

    #[test]
    fn earth_spin_convention() {
        // J2000: ecliptic frame, the celestial pole is at ecliptic longitude 90 deg, latitude
        // 90 - eps, and the equinox is the x axis: psi must be 0 for an orbit in the ecliptic.
        let eps: f64 = 0.409_092_8;
        let s = [0.0, eps.sin(), eps.cos()];
        let (o, psi) = spin_angles(s, 0.0, 0.0);
        assert!((o - eps).abs() < 1e-15);
        assert!(wrap_pi(psi).abs() < 1e-15);
        let s2 = spin_vector(0.3, 1.2, 0.2, 0.4);
        let (o2, p2) = spin_angles(s2, 0.2, 0.4);
        assert!((o2 - 0.3).abs() < 1e-14 && (p2 - 1.2).abs() < 1e-14);
    }
}
