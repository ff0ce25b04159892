//! Coordinates of the Wisdom-Holman map: Jacobi (default) and democratic heliocentric, with
//! exact conversions to and from barycentric (inertial) and heliocentric coordinates.
//!
//! # When to use which
//! - **Jacobi** (Wisdom & Holman 1991; Rein & Tamayo 2015, Sect. 2.1): each planet is
//!   referred to the barycentre of the star and all planets inside it. The Kepler part then
//!   contains the dominant motion of every planet, the interaction part is small for
//!   hierarchical, well-separated systems, and the symplectic correctors apply. Default.
//! - **Democratic heliocentric** (Duncan, Levison & Lee 1998, AJ 116, 2067): heliocentric
//!   positions with barycentric velocities. Every planet is treated alike (no ordering), at
//!   the price of a third ("jump") operator; no correctors. Useful for non-hierarchical
//!   systems or as an independent cross-check of the Jacobi results.
//!
//! # Definitions (index 0 = star, masses `m_i`, `eta_i = m_0 + ... + m_i`)
//! Jacobi: `r'_i = r_i - R_{i-1}` with `R_{i-1} = (sum_{j<i} m_j r_j) / eta_{i-1}`, the same
//! for velocities and accelerations (the transform is linear); slot 0 holds the barycentre
//! `R_{N-1}` and its velocity. The inverse runs outwards-in:
//! `R_{i-1} = R_i - m_i r'_i / eta_i`, `r_i = R_{i-1} + r'_i`, `r_0 = R_0`.
//!
//! Democratic heliocentric: `x_i = r_i - r_0` (i >= 1), `u_i = v_i - V` (barycentric
//! velocity, V the barycentre velocity); slot 0 holds the barycentre and V. Inverse:
//! `r_0 = R - sum_i m_i x_i / M`, `r_i = r_0 + x_i`, `v_0 = V - sum_i m_i u_i / m_0`.
//!
//! All conversions are exact up to rounding (a round trip changes positions by a few ulp of
//! the largest coordinate). Slices must have equal length; the functions do not allocate.

use crate::elements::Vec3;

/// Which canonical coordinates the WH map works in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Coordinates {
    /// Jacobi coordinates (default; required for symplectic correctors).
    #[default]
    Jacobi,
    /// Democratic heliocentric coordinates (heliocentric positions, barycentric velocities).
    DemocraticHeliocentric,
}

#[inline]
fn axpy(y: &mut Vec3, a: f64, x: Vec3) {
    y[0] += a * x[0];
    y[1] += a * x[1];
    y[2] += a * x[2];
}

/// Inertial (barycentric or any inertial frame) vectors -> Jacobi vectors. Applies to
/// positions, velocities and accelerations alike. `out[0]` is the mass-weighted mean.
#[inline]
pub fn inertial_to_jacobi(masses: &[f64], x: &[Vec3], out: &mut [Vec3]) {
    let n = masses.len();
    let mut eta = masses[0];
    let mut s = [
        masses[0] * x[0][0],
        masses[0] * x[0][1],
        masses[0] * x[0][2],
    ];
    for i in 1..n {
        let inv = 1.0 / eta;
        let xi = x[i];
        out[i] = [xi[0] - s[0] * inv, xi[1] - s[1] * inv, xi[2] - s[2] * inv];
        axpy(&mut s, masses[i], xi);
        eta += masses[i];
    }
    out[0] = [s[0] / eta, s[1] / eta, s[2] / eta];
}

/// Jacobi vectors -> inertial vectors (the exact inverse of [`inertial_to_jacobi`]).
#[inline]
pub fn jacobi_to_inertial(masses: &[f64], xj: &[Vec3], out: &mut [Vec3]) {
    let n = masses.len();
    let mut eta: f64 = masses.iter().sum();
    let mut com = xj[0];
    for i in (1..n).rev() {
        let f = masses[i] / eta;
        // com is R_i here; step to R_{i-1}.
        axpy(&mut com, -f, xj[i]);
        let xi = xj[i];
        out[i] = [com[0] + xi[0], com[1] + xi[1], com[2] + xi[2]];
        eta -= masses[i];
    }
    out[0] = com;
}

/// Barycentric positions and velocities -> democratic heliocentric (`x`, `u`); slot 0 holds
/// the barycentre and its velocity.
pub fn inertial_to_democratic(
    masses: &[f64],
    pos: &[Vec3],
    vel: &[Vec3],
    x: &mut [Vec3],
    u: &mut [Vec3],
) {
    let n = masses.len();
    let mtot: f64 = masses.iter().sum();
    let mut com = [0.0; 3];
    let mut vcom = [0.0; 3];
    for i in 0..n {
        axpy(&mut com, masses[i] / mtot, pos[i]);
        axpy(&mut vcom, masses[i] / mtot, vel[i]);
    }
    for i in 1..n {
        for k in 0..3 {
            x[i][k] = pos[i][k] - pos[0][k];
            u[i][k] = vel[i][k] - vcom[k];
        }
    }
    x[0] = com;
    u[0] = vcom;
}

/// Democratic heliocentric -> barycentric (inertial) positions and velocities.
pub fn democratic_to_inertial(
    masses: &[f64],
    x: &[Vec3],
    u: &[Vec3],
    pos: &mut [Vec3],
    vel: &mut [Vec3],
) {
    democratic_to_inertial_pos(masses, x, pos);
    let n = masses.len();
    let mut p = [0.0; 3];
    for i in 1..n {
        axpy(&mut p, masses[i], u[i]);
    }
    let m0 = masses[0];
    vel[0] = [
        u[0][0] - p[0] / m0,
        u[0][1] - p[1] / m0,
        u[0][2] - p[2] / m0,
    ];
    for i in 1..n {
        vel[i] = [u[i][0] + u[0][0], u[i][1] + u[0][1], u[i][2] + u[0][2]];
    }
}

/// Democratic heliocentric positions -> barycentric positions.
#[inline]
pub fn democratic_to_inertial_pos(masses: &[f64], x: &[Vec3], pos: &mut [Vec3]) {
    let n = masses.len();
    let mtot: f64 = masses.iter().sum();
    let mut s = [0.0; 3];
    for i in 1..n {
        axpy(&mut s, masses[i] / mtot, x[i]);
    }
    let r0 = [x[0][0] - s[0], x[0][1] - s[1], x[0][2] - s[2]];
    pos[0] = r0;
    for i in 1..n {
        pos[i] = [r0[0] + x[i][0], r0[1] + x[i][1], r0[2] + x[i][2]];
    }
}

/// Barycentric -> heliocentric positions and velocities (`out[0]` is zero: the star).
pub fn inertial_to_heliocentric(pos: &[Vec3], vel: &[Vec3], hpos: &mut [Vec3], hvel: &mut [Vec3]) {
    let (r0, v0) = (pos[0], vel[0]);
    for i in 0..pos.len() {
        for k in 0..3 {
            hpos[i][k] = pos[i][k] - r0[k];
            hvel[i][k] = vel[i][k] - v0[k];
        }
    }
}

/// Heliocentric positions and velocities of the planets (slot 0 ignored) -> barycentric,
/// with the barycentre at rest at the origin.
pub fn heliocentric_to_barycentric(
    masses: &[f64],
    hpos: &[Vec3],
    hvel: &[Vec3],
    pos: &mut [Vec3],
    vel: &mut [Vec3],
) {
    let n = masses.len();
    let mtot: f64 = masses.iter().sum();
    let mut r0 = [0.0; 3];
    let mut v0 = [0.0; 3];
    for i in 1..n {
        axpy(&mut r0, -masses[i] / mtot, hpos[i]);
        axpy(&mut v0, -masses[i] / mtot, hvel[i]);
    }
    pos[0] = r0;
    vel[0] = v0;
    for i in 1..n {
        for k in 0..3 {
            pos[i][k] = r0[k] + hpos[i][k];
            vel[i][k] = v0[k] + hvel[i][k];
        }
    }
}

/// `m_i / eta_i` per slot (slot 0: 1): the weights of [`jacobi_to_heliocentric`].
pub fn jacobi_weights(masses: &[f64]) -> Vec<f64> {
    let eta = interior_masses(masses);
    masses.iter().zip(&eta).map(|(m, e)| m / e).collect()
}

/// Jacobi vectors -> heliocentric vectors of the planets (positions, velocities or
/// accelerations: the map is linear), `out[i - 1]` for body `i`, with `w` from
/// [`jacobi_weights`]. From `R_j = R_{j-1} + (m_j / eta_j) r'_j` and `R_0 = r_0`:
/// `r_i - r_0 = r'_i + sum_{j < i} (m_j / eta_j) r'_j`, a forward running sum with no
/// division (cheap enough for every step: the orbit filter of [`super::history`]).
#[inline]
pub fn jacobi_to_heliocentric(w: &[f64], xj: &[Vec3], out: &mut [Vec3]) {
    let mut s = [0.0; 3];
    for i in 1..xj.len() {
        let xi = xj[i];
        out[i - 1] = [xi[0] + s[0], xi[1] + s[1], xi[2] + s[2]];
        axpy(&mut s, w[i], xi);
    }
}

/// Cumulative interior masses `eta_i = m_0 + ... + m_i`.
pub fn interior_masses(masses: &[f64]) -> Vec<f64> {
    let mut eta = Vec::with_capacity(masses.len());
    let mut s = 0.0;
    for &m in masses {
        s += m;
        eta.push(s);
    }
    eta
}
