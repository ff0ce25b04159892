//! The Wisdom-Holman map in Jacobi coordinates with a symplectic corrector, on scalar
//! kernels ([`crate::nbody::NbodyMap::Jacobi`], `"jacobi"` in a case).
//!
//! # When to use it
//! Long (1e3-1e9 yr) integrations of planetary systems that stay hierarchical and
//! well-separated (no close encounters, no orbit crossing), where a secular model's
//! truncation (Laplace-Lagrange, 4th order) is in doubt: near resonances, for large e or i,
//! or to validate the secular models. It is not for close encounters (the run stops, see
//! [`crate::nbody::WhOptions::encounter_hill_factor`]) nor for e -> 1. The same map runs
//! faster on SIMD lanes ([`super::jacobi_lanes`], the default); this scalar version is its
//! oracle in the tests (tests/nbody_lanes.rs) and the reference for any other kernel.
//!
//! # Choosing dt
//! The error is `O(eps dt^2)` (`eps` ~ planet/star mass ratio) without correctors and
//! `O(eps dt^2 (eps + dt^p))` with a corrector of order p. Use `dt` <= 1/20 of the innermost
//! orbital period (a common choice: Rein & Tamayo 2015 use P/20 or less), and smaller for
//! eccentric orbits: a pericentre passage should span several steps
//! (`dt <~ P (1-e)^{3/2} / 20`; Wisdom 2015, AJ 150, 127; Hernandez 2019). dt must not be
//! commensurate with any orbital period (step-size resonances, Rauch & Holman 1999). The
//! Kepler solver itself is exact for any dt.
//!
//! # Method
//! Wisdom & Holman 1991 (AJ 102, 1528), as implemented in WHFast (Rein & Tamayo 2015,
//! MNRAS 452, 376). In Jacobi coordinates (`r'_i`, `v'_i`, interior masses
//! `eta_i = m_0 + ... + m_i`, see [`crate::nbody::coords`]) the Hamiltonian splits into
//!
//! ```text
//! H_K = sum_i [ m'_i v'_i^2 / 2 - G m_i eta_{i-1} / r'_i ]   (m'_i = m_i eta_{i-1} / eta_i)
//! H_I = sum_{i>=2} G m_i eta_{i-1} / r'_i - sum_{i<j, (i,j) != (0,1)} G m_i m_j / r_ij
//!       + sum_i U_GR,i                                         (GR, crate::nbody::gr)
//!       + sum_i U_tide,i                                   (tides, crate::nbody::tides)
//! ```
//!
//! `H_K` is a sum of Kepler problems with `mu_i = G eta_i`, solved exactly by
//! [`crate::nbody::kepler::kepler_drift`] (drift D). `H_I` depends on positions only (kick
//! K): `dv'_i = dt [ J(a)_i + [i>=2] G eta_i r'_i / r'_i^3 ]` where `a` are the inertial
//! accelerations from the pair forces (without the star-planet-1 pair, which cancels exactly
//! against the i = 1 Jacobi term), the GR forces and the tidal forces (their dissipative
//! part, which depends on the velocities, makes the kick non-Hamiltonian:
//! [`crate::nbody::tides`]), and `J` is the Jacobi transform. One
//! step is the symmetric map `D(dt/2) K(dt) D(dt/2)` (second order, symplectic,
//! time-reversible; `M(-dt) = M(dt)^-1`), run lazily: consecutive half drifts are combined
//! ([`crate::nbody::whfast`]).
//!
//! The symplectic corrector (Wisdom, Holman & Touma 1996; Wisdom 2006; Rein, Tamayo &
//! Brown 2019; [`super::corrector`]) is applied before the first step after a
//! synchronisation and undone at each synchronisation; with order 11 the energy error of
//! the Sun + 8 planets at dt = 8 d is ~1e-11.

use crate::constants::G_AU3_MSUN_YR2;
use crate::elements::Vec3;
use crate::nbody::coords::{inertial_to_jacobi, interior_masses, jacobi_to_inertial};

use super::corrector::{
    corrected_step, corrected_synchronize, corrector_stages, Corrector, DriftKick,
};
use super::{pair_acceleration, sub3, Bodies, WhMap};

/// The Jacobi map on scalar kernels: the corrector and the kick's scratch.
#[derive(Debug, Clone)]
pub(crate) struct Jacobi {
    /// Interior masses `eta_i` (the kick's Jacobi term).
    eta: Vec<f64>,
    /// The corrector's stages ([`corrector_stages`]).
    corrector: Vec<(f64, f64)>,
    /// Scratch: inertial positions, velocities (tides only) and accelerations, Jacobi
    /// accelerations.
    pos: Vec<Vec3>,
    vel: Vec<Vec3>,
    acc: Vec<Vec3>,
    accj: Vec<Vec3>,
}

impl Jacobi {
    /// The map for the bodies `b` (in Jacobi coordinates) with corrector `c`.
    pub(crate) fn new(b: &Bodies, c: Corrector) -> Self {
        let n = b.n();
        Jacobi {
            eta: interior_masses(&b.masses),
            corrector: corrector_stages(c.order()),
            pos: vec![[0.0; 3]; n],
            vel: vec![[0.0; 3]; n],
            acc: vec![[0.0; 3]; n],
            accj: vec![[0.0; 3]; n],
        }
    }
}

impl WhMap for Jacobi {
    #[inline]
    fn step(&mut self, b: &mut Bodies, dt: f64, first: bool) {
        corrected_step(self, b, dt, first);
    }

    fn synchronize(&mut self, b: &mut Bodies, dt: f64) {
        corrected_synchronize(self, b, dt);
    }
}

impl DriftKick for Jacobi {
    fn corrector_stages(&self) -> &[(f64, f64)] {
        &self.corrector
    }

    /// Kepler drift of every planet about `G eta_i` (the scalar solver).
    #[inline]
    fn drift(&mut self, b: &mut Bodies, h: f64) {
        b.drift_scalar(h);
    }

    /// The interaction kick by `h` in Jacobi coordinates.
    fn kick(&mut self, b: &mut Bodies, h: f64) {
        let n = b.n();
        jacobi_to_inertial(&b.masses, &b.x, &mut self.pos);
        for a in self.acc.iter_mut() {
            *a = [0.0; 3];
        }
        inertial_pair_accelerations(b, &self.pos, &mut self.acc, true);
        add_gr_inertial(b, &self.pos, &mut self.acc);
        if let Some(t) = &b.tides {
            // The velocities the kick is handed (crate::nbody::tides: the splitting).
            jacobi_to_inertial(&b.masses, &b.v, &mut self.vel);
            t.add_inertial(&self.pos, &self.vel, &mut self.acc);
        }
        inertial_to_jacobi(&b.masses, &self.acc, &mut self.accj);
        for i in 1..n {
            let a = self.accj[i];
            if i >= 2 {
                let xi = b.x[i];
                let r2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2];
                let f = G_AU3_MSUN_YR2 * self.eta[i] / (r2 * r2.sqrt());
                for k in 0..3 {
                    b.v[i][k] += h * (a[k] + f * xi[k]);
                }
            } else {
                for k in 0..3 {
                    b.v[i][k] += h * a[k];
                }
            }
        }
    }
}

/// The pair accelerations of the Jacobi kick (all pairs but star-planet 1) at the inertial
/// positions `pos` into `acc`, scalar, noting the pairs below their encounter thresholds;
/// without the star's pairs when `with_star` is false (they are then on lanes,
/// [`crate::nbody::jacobi_lanes::JacobiKickLanes::add_star_terms`]).
pub(crate) fn inertial_pair_accelerations(
    b: &mut Bodies,
    pos: &[Vec3],
    acc: &mut [Vec3],
    with_star: bool,
) {
    let n = b.n();
    for i in usize::from(!with_star)..n {
        let pi = pos[i];
        let gmi = b.gm[i];
        let j0 = if i == 0 { 2 } else { i + 1 };
        for j in j0..n {
            let d = sub3(pos[j], pi);
            let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            if i > 0 && r2 < b.thr2[i * n + j] {
                b.note_pair(i, j, r2);
            }
            pair_acceleration(acc, i, j, d, r2, b.gm[j], gmi);
        }
    }
}

/// GR forces (inertial accelerations, the star's reaction included) at the inertial
/// positions `pos`, added to `acc`.
#[inline]
fn add_gr_inertial(b: &Bodies, pos: &[Vec3], acc: &mut [Vec3]) {
    let m0 = b.masses[0];
    for i in 1..b.n() {
        let kgr = b.gr_k[i];
        if kgr == 0.0 {
            continue;
        }
        let d = [
            pos[i][0] - pos[0][0],
            pos[i][1] - pos[0][1],
            pos[i][2] - pos[0][2],
        ];
        let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        let f = kgr / (r2 * r2);
        let fs = f * b.masses[i] / m0;
        for k in 0..3 {
            acc[i][k] -= f * d[k];
            acc[0][k] += fs * d[k];
        }
    }
}
