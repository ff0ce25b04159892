//! The Wisdom-Holman map in democratic heliocentric coordinates, on scalar kernels
//! ([`crate::nbody::NbodyMap::Democratic`], `"democratic"` in a case).
//!
//! # When to use it
//! When every planet should be treated alike (no ordering of the planets; Jacobi
//! coordinates nest each planet about the bodies inside it, [`crate::nbody::coords`]):
//! non-hierarchical systems, or an independent cross-check of the Jacobi maps
//! ([`super::jacobi`]) with another splitting. Like them it is not for close encounters (the
//! run stops) nor for e -> 1. It has no symplectic corrector, so its energy error is the
//! uncorrected `O(eps dt^2)`: ~1e-7 for the Sun + 8 planets at dt = 8 d, against ~1e-11 for
//! Jacobi with corrector 11. Frequencies and obliquity histories barely notice the
//! difference; energy bookkeeping does. The same map runs on SIMD lanes for at most eight
//! planets ([`super::democratic_lanes`]); this scalar version is its oracle in the tests
//! (tests/nbody_lanes.rs) and holds any number of planets.
//!
//! # Choosing dt
//! As for the Jacobi maps: `dt` <= 1/20 of the innermost orbital period (Rein & Tamayo 2015
//! use P/20 or less), smaller for eccentric orbits (`dt <~ P (1-e)^{3/2} / 20`; Wisdom 2015;
//! Hernandez 2019), and not commensurate with any orbital period (Rauch & Holman 1999).
//! Without a corrector the energy error scales as `dt^2`: halving dt quarters it.
//!
//! # Method
//! Duncan, Levison & Lee 1998 (AJ 116, 2067), the Wisdom & Holman 1991 (AJ 102, 1528)
//! splitting in democratic heliocentric coordinates ([`crate::nbody::coords`]: heliocentric
//! positions `x_i`, barycentric velocities `u_i`): `H = H_K + H_I + H_J` with Kepler
//! problems about the star (`mu = G m_0`, drift D by
//! [`crate::nbody::kepler::kepler_drift`]), planet-planet interactions and the GR terms
//! only in `H_I` (kick K: `du_i = dt sum_{j != i} G m_j (x_j - x_i) / |x_j - x_i|^3` plus
//! GR and the tides of [`crate::nbody::tides`]), and the "jump" `H_J = |sum p_i|^2 / (2 m_0)` (J: `x_i += dt sum_j m_j u_j / m_0`).
//! One step is `D(dt/2) J(dt/2) K(dt) J(dt/2) D(dt/2)`, run lazily: consecutive half drifts
//! are combined ([`crate::nbody::whfast`]).

use crate::elements::Vec3;

use super::{pair_acceleration, Bodies, WhMap};

/// The democratic heliocentric map on scalar kernels: the kick's scratch.
#[derive(Debug, Clone)]
pub(crate) struct Democratic {
    /// Scratch: the planets' accelerations.
    acc: Vec<Vec3>,
    /// Scratch: the planets' heliocentric velocities (tides only).
    hvel: Vec<Vec3>,
}

impl Democratic {
    /// The map for the bodies `b` (in democratic heliocentric coordinates).
    pub(crate) fn new(b: &Bodies) -> Self {
        Democratic {
            acc: vec![[0.0; 3]; b.n()],
            hvel: vec![[0.0; 3]; b.n()],
        }
    }

    /// The jump `x_i += h sum_j m_j u_j / m_0`.
    fn jump(b: &mut Bodies, h: f64) {
        let n = b.n();
        let p = b.planet_momentum();
        let f = h / b.masses[0];
        for i in 1..n {
            for k in 0..3 {
                b.x[i][k] += f * p[k];
            }
        }
    }

    /// The interaction kick by `h` (planet pairs + GR), noting the pairs below their
    /// encounter thresholds.
    fn kick(&mut self, b: &mut Bodies, h: f64) {
        let n = b.n();
        for a in self.acc.iter_mut() {
            *a = [0.0; 3];
        }
        for i in 1..n {
            let pi = b.x[i];
            let gmi = b.gm[i];
            for j in (i + 1)..n {
                let pj = b.x[j];
                let d = [pj[0] - pi[0], pj[1] - pi[1], pj[2] - pi[2]];
                let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                if r2 < b.thr2[i * n + j] {
                    b.note_pair(i, j, r2);
                }
                pair_acceleration(&mut self.acc, i, j, d, r2, b.gm[j], gmi);
            }
            let kgr = b.gr_k[i];
            if kgr != 0.0 {
                let r2 = pi[0] * pi[0] + pi[1] * pi[1] + pi[2] * pi[2];
                let f = kgr / (r2 * r2);
                for k in 0..3 {
                    self.acc[i][k] -= f * pi[k];
                }
            }
        }
        if let Some(t) = &b.tides {
            // Heliocentric velocities u_i + sum_j m_j u_j / m_0 as the kick is handed them
            // (crate::nbody::tides: the splitting).
            let p = b.planet_momentum();
            let m0 = b.masses[0];
            for i in 1..n {
                for k in 0..3 {
                    self.hvel[i][k] = b.v[i][k] + p[k] / m0;
                }
            }
            t.add_heliocentric(&b.x, &self.hvel, &mut self.acc);
        }
        for i in 1..n {
            for k in 0..3 {
                b.v[i][k] += h * self.acc[i][k];
            }
        }
    }
}

impl WhMap for Democratic {
    #[inline]
    fn step(&mut self, b: &mut Bodies, dt: f64, first: bool) {
        b.drift_scalar(if first { 0.5 * dt } else { dt });
        Democratic::jump(b, 0.5 * dt);
        self.kick(b, dt);
        Democratic::jump(b, 0.5 * dt);
    }

    fn synchronize(&mut self, b: &mut Bodies, dt: f64) {
        b.drift_scalar(0.5 * dt);
    }
}
