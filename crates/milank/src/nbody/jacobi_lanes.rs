//! The star terms of the Jacobi kick on SIMD lanes, one planet per lane, in groups of
//! [`LANES`] planets (any number of groups): what [`super::NbodyMap::JacobiLanes`] adds to
//! the lane drifts of [`super::lanes`] and, for at most [`LANES`] planets, to its lane pair
//! forces (more planets: the pairs are scalar); the map is [`super::maps::jacobi_lanes`].
//!
//! # Equations (Wisdom & Holman 1991; Rein & Tamayo 2015, MNRAS 452, 376, Sect. 2)
//! In Jacobi coordinates the interaction part of the Hamiltonian gives, per planet `i`, the
//! inertial accelerations of every pair except star-planet 1 (that pull is inside planet 1's
//! Kepler motion), transformed to Jacobi vectors, plus `G eta_i x'_i / |x'_i|^3` for
//! `i >= 2` (the Kepler part's pull about the interior mass, taken back out). Here, lane by
//! lane, from the heliocentric separations `d_i = r_i - r_0`:
//! - the star-planet pulls `a_i -= G m_0 d_i / |d_i|^3` and `a_0 += G m_i d_i / |d_i|^3`,
//!   `i >= 2`;
//! - the GR term (REBOUNDx `gr_potential`, [`super::gr`]) `a_i -= k d_i / |d_i|^4`,
//!   `a_0 += (m_i / m_0) k d_i / |d_i|^4`;
//!
//! and after the transform to Jacobi accelerations `a'_i`, the velocity update
//! `v'_i += h (a'_i + G eta_i x'_i / |x'_i|^3)`. These are the scalar kernels' expressions
//! ([`super::maps::jacobi`]); only the order of the sums differs, so the orbits agree to rounding
//! (tests/nbody_lanes.rs). Unused lanes hold a unit vector and zero constants: they compute,
//! finitely, and add nothing.

use super::lanes::{kernels_for_cpu, LaneIsa, LANES};
use crate::elements::Vec3;

/// Per-lane constants of the star terms for one group of at most [`LANES`] planets.
#[derive(Debug, Clone)]
struct Group {
    /// Body index before the group's first planet (the group holds bodies `off + 1 ..`).
    off: usize,
    /// Planets in the group (lanes `0..n` are bodies `off + 1 ..= off + n`).
    n: usize,
    /// `G m_0` on the lanes of planets 2.. (0 on planet 1 and unused lanes).
    gm0: [f64; LANES],
    /// `G m_i` on the lanes of planets 2.. (the star's reaction).
    gmi: [f64; LANES],
    /// GR prefactor `k` per lane (0 = off).
    kgr: [f64; LANES],
    /// `m_i / m_0` (the star's GR reaction).
    m_ratio: [f64; LANES],
    /// `G eta_i` on the lanes of planets 2.. (the Jacobi term).
    geta: [f64; LANES],
}

/// The star terms of the Jacobi kick for any number of planets, in groups of [`LANES`].
#[derive(Debug, Clone)]
pub struct JacobiKickLanes {
    groups: Vec<Group>,
    isa: LaneIsa,
}

/// Structure-of-arrays copy of bodies `1..=n` of `v` minus `origin`, unused lanes the unit
/// vector `(1, 0, 0)`.
#[inline(always)]
fn gather(v: &[Vec3], n: usize, origin: Vec3) -> [[f64; LANES]; 3] {
    let mut out = [[0.0; LANES]; 3];
    out[0] = [1.0; LANES];
    for l in 0..n {
        for k in 0..3 {
            out[k][l] = v[l + 1][k] - origin[k];
        }
    }
    out
}

impl JacobiKickLanes {
    /// From the masses (Msun), `G m_i`, the GR prefactors and `G eta_i` per slot (slot 0
    /// the star).
    pub fn new(masses: &[f64], gm: &[f64], gr_k: &[f64], g_eta: &[f64]) -> Self {
        let planets = masses.len() - 1;
        let groups = (0..planets.div_ceil(LANES))
            .map(|g| {
                let off = g * LANES;
                let mut c = Group {
                    off,
                    n: LANES.min(planets - off),
                    gm0: [0.0; LANES],
                    gmi: [0.0; LANES],
                    kgr: [0.0; LANES],
                    m_ratio: [0.0; LANES],
                    geta: [0.0; LANES],
                };
                for l in 0..c.n {
                    let i = off + l + 1;
                    if i >= 2 {
                        c.gm0[l] = gm[0];
                        c.gmi[l] = gm[i];
                        c.geta[l] = g_eta[i];
                    }
                    c.kgr[l] = gr_k[i];
                    c.m_ratio[l] = masses[i] / masses[0];
                }
                c
            })
            .collect();
        JacobiKickLanes {
            groups,
            isa: kernels_for_cpu(),
        }
    }

    /// Adds the star-planet pulls (planets 2..) and the GR terms at the inertial positions
    /// `pos` to the inertial accelerations `acc` (slot 0 the star).
    pub fn add_star_terms(&self, pos: &[Vec3], acc: &mut [Vec3]) {
        let mut star = [0.0; 3];
        for c in &self.groups {
            let d = gather(&pos[c.off..], c.n, pos[0]);
            let (a, a0) = match self.isa {
                #[cfg(target_arch = "x86_64")]
                // SAFETY: `isa` comes from `kernels_for_cpu`, which checked this CPU.
                LaneIsa::Avx512 => unsafe { star_avx512(c, &d) },
                #[cfg(target_arch = "x86_64")]
                // SAFETY: as above.
                LaneIsa::Avx2 => unsafe { star_avx2(c, &d) },
                _ => star_body(c, &d),
            };
            for l in 0..c.n {
                for k in 0..3 {
                    acc[c.off + l + 1][k] += a[k][l];
                }
            }
            for k in 0..3 {
                star[k] += a0[k];
            }
        }
        for k in 0..3 {
            acc[0][k] += star[k];
        }
    }

    /// The kick of the Jacobi velocities `v` by `h` from the Jacobi accelerations `accj` and
    /// the Jacobi term at the Jacobi positions `x` (slot 0, the barycentre, untouched).
    pub fn kick(&self, h: f64, x: &[Vec3], accj: &[Vec3], v: &mut [Vec3]) {
        for c in &self.groups {
            let xs = gather(&x[c.off..], c.n, [0.0; 3]);
            let f = match self.isa {
                #[cfg(target_arch = "x86_64")]
                // SAFETY: `isa` comes from `kernels_for_cpu`, which checked this CPU.
                LaneIsa::Avx512 => unsafe { jacobi_term_avx512(c, &xs) },
                #[cfg(target_arch = "x86_64")]
                // SAFETY: as above.
                LaneIsa::Avx2 => unsafe { jacobi_term_avx2(c, &xs) },
                _ => jacobi_term_body(c, &xs),
            };
            for l in 0..c.n {
                let i = c.off + l + 1;
                for k in 0..3 {
                    v[i][k] += h * (accj[i][k] + f[l] * xs[k][l]);
                }
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn star_avx512(c: &Group, d: &[[f64; LANES]; 3]) -> ([[f64; LANES]; 3], Vec3) {
    star_body(c, d)
}
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn star_avx2(c: &Group, d: &[[f64; LANES]; 3]) -> ([[f64; LANES]; 3], Vec3) {
    star_body(c, d)
}

/// Lane by lane: the planet's acceleration and the star's reaction (summed over the
/// lanes in a fixed pairwise order: reproducible).
#[inline(always)]
fn star_body(c: &Group, d: &[[f64; LANES]; 3]) -> ([[f64; LANES]; 3], Vec3) {
    let mut a = [[0.0; LANES]; 3];
    let mut r = [[0.0; LANES]; 3];
    for l in 0..LANES {
        let (dx, dy, dz) = (d[0][l], d[1][l], d[2][l]);
        let r2 = dx * dx + dy * dy + dz * dz;
        let ir3 = 1.0 / (r2 * r2.sqrt());
        let fgr = c.kgr[l] / (r2 * r2);
        let fp = c.gm0[l] * ir3 + fgr;
        let fs = c.gmi[l] * ir3 + fgr * c.m_ratio[l];
        a[0][l] = -fp * dx;
        a[1][l] = -fp * dy;
        a[2][l] = -fp * dz;
        r[0][l] = fs * dx;
        r[1][l] = fs * dy;
        r[2][l] = fs * dz;
    }
    let sum = |w: &[f64; LANES]| ((w[0] + w[1]) + (w[2] + w[3])) + ((w[4] + w[5]) + (w[6] + w[7]));
    (a, [sum(&r[0]), sum(&r[1]), sum(&r[2])])
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn jacobi_term_avx512(c: &Group, x: &[[f64; LANES]; 3]) -> [f64; LANES] {
    jacobi_term_body(c, x)
}
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn jacobi_term_avx2(c: &Group, x: &[[f64; LANES]; 3]) -> [f64; LANES] {
    jacobi_term_body(c, x)
}

/// `G eta_i / |x'_i|^3` per lane (0 on planet 1's lane).
#[inline(always)]
fn jacobi_term_body(c: &Group, x: &[[f64; LANES]; 3]) -> [f64; LANES] {
    let mut f = [0.0; LANES];
    for l in 0..LANES {
        let r2 = x[0][l] * x[0][l] + x[1][l] * x[1][l] + x[2][l] * x[2][l];
        f[l] = c.geta[l] / (r2 * r2.sqrt());
    }
    f
}
