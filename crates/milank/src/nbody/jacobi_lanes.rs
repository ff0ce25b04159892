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

use super::coords::{interior_masses, jacobi_weights};
use super::lanes::{kernels_for_cpu, Lane, LaneIsa, Lanes8, LANES};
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
    /// `m_i / eta_i` (Jacobi positions to heliocentric separations; 0 on unused lanes).
    c: [f64; LANES],
    /// `m_i` in Msun (inertial to Jacobi accelerations; 0 on unused lanes).
    m: [f64; LANES],
    /// `1 / eta_{i-1}` (inertial to Jacobi accelerations; 0 on unused lanes).
    inv_eta_prev: [f64; LANES],
}

/// The star terms of the Jacobi kick for any number of planets, in groups of [`LANES`].
#[derive(Debug, Clone)]
pub struct JacobiKickLanes {
    groups: Vec<Group>,
    /// The star's mass, Msun.
    m0: f64,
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
        let (eta, w) = (interior_masses(masses), jacobi_weights(masses));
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
                    c: [0.0; LANES],
                    m: [0.0; LANES],
                    inv_eta_prev: [0.0; LANES],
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
                    c.c[l] = w[i];
                    c.m[l] = masses[i];
                    c.inv_eta_prev[l] = 1.0 / eta[i - 1];
                }
                c
            })
            .collect();
        JacobiKickLanes {
            groups,
            m0: masses[0],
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

impl JacobiKickLanes {
    /// The whole Jacobi kick by `h` on the lanes of `l8`, which hold the Jacobi positions
    /// and velocities of all the planets (one group: at most [`LANES`]): the heliocentric
    /// separations, the planet pairs, the star terms, the transform to Jacobi accelerations
    /// and the Jacobi term, in registers, with no scalar transform (module `avx512` below).
    /// The velocities of `l8` are kicked in place; `sep` receives the heliocentric
    /// separations `r_i - r_0` (for the encounter scan). Returns the largest
    /// `threshold^2 / r^2` over the pairs. Only for one group
    /// on AVX-512 kernels ([`JacobiKickLanes::fuses`]; panics otherwise).
    pub(crate) fn fused_kick(&self, l8: &mut Lanes8, h: f64, sep: &mut [Lane; 3]) -> f64 {
        assert!(self.fuses(l8), "fused_kick called where it does not apply");
        #[cfg(target_arch = "x86_64")]
        {
            // SAFETY: `fuses` checked that both use the AVX-512 kernels, which
            // kernels_for_cpu and Lanes8::set_isa only choose on a CPU that has them.
            unsafe { avx512::fused_kick(&self.groups[0], self.m0, l8, h, sep) }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            unreachable!(
                "fuses() is false off x86-64: {:?} {h} {:?}",
                l8.isa(),
                sep[0]
            )
        }
    }

    /// Whether [`JacobiKickLanes::fused_kick`] applies to the lane group `l8`: one group
    /// (at most [`LANES`] planets), AVX-512 kernels in both.
    pub(crate) fn fuses(&self, l8: &Lanes8) -> bool {
        self.groups.len() == 1 && self.isa == LaneIsa::Avx512 && l8.isa() == LaneIsa::Avx512
    }
}

/// The fused Jacobi kick in AVX-512 registers (one planet per lane). Equations as in the
/// module docs and [`super::coords`]:
/// - heliocentric separations from the Jacobi positions, `d_i = x'_i + sum_{j<i} c_j x'_j`
///   with `c_j = m_j / eta_j` ([`super::coords::jacobi_to_heliocentric`]): an exclusive
///   prefix sum across the lanes, three shift-and-add passes (Hillis & Steele 1986);
/// - the planet pairs by the four lane shifts ([`super::lanes::avx512::pair_pass`]), the
///   star-planet pulls of planets 2.. and the GR terms with the star's reaction `a_0`;
/// - Jacobi accelerations `a'_i = a_i - (m_0 a_0 + sum_{1<=j<i} m_j a_j) / eta_{i-1}`
///   ([`super::coords::inertial_to_jacobi`]): another exclusive prefix sum;
/// - `v'_i += h (a'_i + G eta_i x'_i / |x'_i|^3)` on the planets' lanes only.
///
/// The inverse square roots are those of the lane kick (AVX-512's estimate refined by two
/// Newton steps, about an ulp). Only the order of the sums differs from the scalar kernels,
/// so the orbits agree to rounding (tests/nbody_lanes.rs).
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::super::lanes::avx512::{dot3, inv_sqrt, load3, pair_pass, store3};
    use super::{Group, Lane, Lanes8, LANES};
    use std::arch::x86_64::*;

    /// `[0, v_0, v_0 + v_1, ..., v_0 + ... + v_6]`: the exclusive prefix sum across lanes.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn exclusive_prefix(v: __m512d) -> __m512d {
        // Lane l takes lane l - k (lanes below k are zeroed by the mask).
        let shift = |k: i64, mask: __mmask8, a: __m512d| {
            let idx = _mm512_set_epi64(7 - k, 6 - k, 5 - k, 4 - k, 3 - k, 2 - k, 1 - k, -k);
            _mm512_maskz_permutexvar_pd(mask, _mm512_and_si512(idx, _mm512_set1_epi64(7)), a)
        };
        let e = shift(1, 0xFE, v);
        let e = _mm512_add_pd(e, shift(1, 0xFE, e));
        let e = _mm512_add_pd(e, shift(2, 0xFC, e));
        _mm512_add_pd(e, shift(4, 0xF0, e))
    }

    /// 8 f64 from an array (unaligned load).
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn lanes(a: &[f64; LANES]) -> __m512d {
        // SAFETY: 8 f64 = 64 bytes.
        unsafe { _mm512_loadu_pd(a.as_ptr()) }
    }

    /// See [`super::JacobiKickLanes::fused_kick`].
    #[target_feature(enable = "avx512f")]
    pub(super) fn fused_kick(
        g: &Group,
        m0: f64,
        l8: &mut Lanes8,
        h: f64,
        sep: &mut [Lane; 3],
    ) -> f64 {
        let (xl, ul, gm2, thr2) = l8.kick_view();
        let xj = load3(xl);
        let cw = lanes(&g.c);
        let d: [__m512d; 3] = core::array::from_fn(|k| {
            _mm512_add_pd(xj[k], exclusive_prefix(_mm512_mul_pd(cw, xj[k])))
        });
        store3(sep, &d);
        // SAFETY: gm2 holds 16 f64; the first 8 are the lanes' G m.
        let gm = unsafe { _mm512_loadu_pd(gm2.as_ptr()) };
        let (mut a, worst) = pair_pass(&d, gm, thr2);

        // Star-planet pulls (planets 2..), GR, and the star's reaction.
        let y = inv_sqrt(dot3(&d, &d));
        let ir2 = _mm512_mul_pd(y, y);
        let ir3 = _mm512_mul_pd(ir2, y);
        let fgr = _mm512_mul_pd(lanes(&g.kgr), _mm512_mul_pd(ir2, ir2));
        let fp = _mm512_fmadd_pd(lanes(&g.gm0), ir3, fgr);
        let fs = _mm512_fmadd_pd(lanes(&g.gmi), ir3, _mm512_mul_pd(fgr, lanes(&g.m_ratio)));
        let m = lanes(&g.m);
        let inv_eta = lanes(&g.inv_eta_prev);
        for k in 0..3 {
            a[k] = _mm512_fnmadd_pd(fp, d[k], a[k]);
            let m0a0 = m0 * _mm512_reduce_add_pd(_mm512_mul_pd(fs, d[k]));
            let s = _mm512_add_pd(
                exclusive_prefix(_mm512_mul_pd(m, a[k])),
                _mm512_set1_pd(m0a0),
            );
            a[k] = _mm512_fnmadd_pd(s, inv_eta, a[k]);
        }

        let yj = inv_sqrt(dot3(&xj, &xj));
        let f = _mm512_mul_pd(lanes(&g.geta), _mm512_mul_pd(_mm512_mul_pd(yj, yj), yj));
        let hv = _mm512_set1_pd(h);
        let planets: __mmask8 = ((1u32 << g.n) - 1) as __mmask8;
        let mut u = load3(ul);
        for k in 0..3 {
            let acc = _mm512_fmadd_pd(f, xj[k], a[k]);
            // u + h acc on the planets' lanes; the unused lanes keep their velocities.
            u[k] = _mm512_mask3_fmadd_pd(hv, acc, u[k], planets);
        }
        store3(ul, &u);
        _mm512_reduce_max_pd(worst)
    }
}
