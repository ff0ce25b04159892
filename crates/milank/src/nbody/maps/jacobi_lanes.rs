//! The Jacobi map with its corrector on SIMD lanes, one planet per lane
//! ([`crate::nbody::NbodyMap::JacobiLanes`], `"jacobi_lanes"` in a case): the default map.
//!
//! # When to use it
//! Whenever the Jacobi map is the right one ([`super::jacobi`]: long integrations of
//! hierarchical, well-separated systems, with the symplectic corrector), which is the
//! default: it is the same map at close to the cost of the democratic lanes (Sun + 8 at 8 d,
//! AVX2: 552 ns/step against 1704 for the scalar kernels and 424 for the democratic lanes,
//! |dE/E| 5.8e-11 over 1e4 yr; `examples/nbody_maps.rs`). Any number of planets: they are
//! drifted in groups of [`crate::nbody::lanes::LANES`]; for at most that many the kick's
//! planet pairs are on lanes too, beyond it they are scalar. Its orbits equal those of the
//! scalar kernels ([`super::jacobi`], the oracle) to rounding, Lyapunov-amplified
//! (tests/nbody_lanes.rs).
//!
//! # Choosing dt
//! As for [`super::jacobi`] (<= P/20 of the innermost orbit, smaller for eccentric orbits,
//! no commensurability). The lane Kepler solver's series cover steps up to about a sixth of
//! an orbit; a longer step, or a lane that does not converge, is redone by the scalar solver
//! ([`crate::nbody::lanes`]), so any dt is still exact, only slower.
//!
//! # Method
//! Wisdom & Holman 1991 (AJ 102, 1528) in Jacobi coordinates as in WHFast (Rein & Tamayo
//! 2015, MNRAS 452, 376), the equations of [`super::jacobi`], with the symplectic corrector
//! of Wisdom, Holman & Touma 1996, Wisdom 2006 and Rein, Tamayo & Brown 2019
//! ([`super::corrector`]). On lanes: the Kepler drifts ([`crate::nbody::lanes::Lanes8`]
//! drift groups, each lane about its own `G eta_i`), the kick's star-planet, GR and Jacobi
//! terms ([`crate::nbody::jacobi_lanes`]) and, for one group, the planet-pair forces
//! ([`crate::nbody::lanes::Lanes8::pair_accelerations`], the four lane shifts of WHFast512,
//! Javaheri, Rein & Tamayo 2023). For one group on AVX-512 the whole kick is one fused
//! kernel (`JacobiKickLanes::fused_kick` in [`crate::nbody::jacobi_lanes`]: the Jacobi transforms as prefix sums across the
//! lanes, no scalar pass), and the steps between synchronisations keep the state on the
//! lanes (`JacobiLanes::resident_step`, as the democratic lanes do), and so is the periodic
//! check (`Lanes8::bound_orbits`): Sun + 8 at 8 d, AVX-512, 0.947 of the cost per step of
//! REBOUND's WHFast512 (democratic heliocentric, no corrector) in interleaved rounds of one
//! run, at an energy error of 5.9e-11 over 1e5 yr against its 2.8e-9
//! (`data/peers/bench_rebound_avx512.json`, `docs/performance.md`). Otherwise
//! the Jacobi transforms are scalar and shared with [`super::jacobi`]. The corrector's
//! bookkeeping is shared with [`super::jacobi`]; only the order of the sums differs.

use crate::elements::Vec3;
use crate::nbody::coords::{inertial_to_jacobi, jacobi_to_inertial};
use crate::nbody::jacobi_lanes::JacobiKickLanes;
use crate::nbody::lanes::{Lane, Lanes8, LANES};

use super::corrector::{
    corrected_step, corrected_synchronize, corrector_stages, Corrector, DriftKick,
};
use super::jacobi::inertial_pair_accelerations;
use super::{sub3, Bodies, WhMap};

/// The Jacobi map on lanes: the corrector, the lane groups, the kick's lane kernels and
/// scratch.
#[derive(Debug, Clone)]
pub(crate) struct JacobiLanes {
    /// The corrector's stages ([`corrector_stages`]).
    corrector: Vec<(f64, f64)>,
    /// Drift-only lane groups of [`LANES`] planets: group `g` holds planets
    /// `g LANES + 1 ..`; `b.x`, `b.v` stay the state (loaded and stored per drift). For one
    /// group, it also computes the kick's planet pairs.
    groups: Vec<Lanes8>,
    /// The kick's star, GR and Jacobi terms on lanes.
    kick: JacobiKickLanes,
    /// The encounter thresholds changed: reload them into the group before the next kick.
    thresholds_stale: bool,
    /// The one lane group holds a newer state than `b.x`, `b.v` (planets 1..): the
    /// resident steps ([`JacobiLanes::resident_step`]); store it before they are read.
    ahead: bool,
    /// `b.x`, `b.v` changed outside the lanes: reload them before the next resident step.
    stale: bool,
    /// Scratch: inertial positions and accelerations, Jacobi accelerations.
    pos: Vec<Vec3>,
    acc: Vec<Vec3>,
    accj: Vec<Vec3>,
    /// Scratch of the fused kick: the heliocentric separations of the planets.
    sep: Box<[Lane; 3]>,
}

impl JacobiLanes {
    /// The map for the bodies `b` (in Jacobi coordinates) with corrector `c`.
    pub(crate) fn new(b: &Bodies, c: Corrector) -> Self {
        let n = b.n();
        let groups = b.mu_kep[1..]
            .chunks(LANES)
            .zip(b.gm[1..].chunks(LANES))
            .map(|(mu, gm)| Lanes8::drift_group(b.gm[0], mu, gm))
            .collect();
        JacobiLanes {
            corrector: corrector_stages(c.order()),
            groups,
            kick: JacobiKickLanes::new(&b.masses, &b.gm, &b.gr_k, &b.mu_kep),
            thresholds_stale: true,
            ahead: false,
            stale: true,
            pos: vec![[0.0; 3]; n],
            acc: vec![[0.0; 3]; n],
            accj: vec![[0.0; 3]; n],
            sep: Box::new([Lane::default(); 3]),
        }
    }

    /// The planet-pair accelerations of the kick on the one lane group (at most [`LANES`]
    /// planets): the sums of [`inertial_pair_accelerations`] in another order (the star's
    /// pairs are in [`JacobiKickLanes::add_star_terms`]).
    fn pair_accelerations_on_lanes(&mut self, b: &mut Bodies) {
        self.reload_stale_thresholds(b);
        let worst = self.groups[0].pair_accelerations(&self.pos, &mut self.acc);
        if worst >= 1.0 {
            let pos = &self.pos;
            note_encounters(b, |i| pos[i]);
        }
    }

    /// One lane group whose kick is fused ([`JacobiKickLanes::fuses`]: at most
    /// [`LANES`] planets, AVX-512 kernels).
    fn fuses(&self) -> bool {
        self.groups.len() == 1 && self.kick.fuses(&self.groups[0])
    }

    /// Copies `b.thr2` into the first lane group if the thresholds changed since.
    fn reload_stale_thresholds(&mut self, b: &Bodies) {
        if self.thresholds_stale {
            self.groups[0].load_thresholds(&b.thr2, b.n());
            self.thresholds_stale = false;
        }
    }

    /// The fused kick (`JacobiKickLanes::fused_kick` in [`crate::nbody::jacobi_lanes`]: one lane group on AVX-512 kernels)
    /// of the state in `b` by `h`; false (nothing done) when it does not apply.
    fn fused_kick(&mut self, b: &mut Bodies, h: f64) -> bool {
        if !self.fuses() {
            return false;
        }
        self.reload_stale_thresholds(b);
        self.groups[0].load_state(&b.x, &b.v);
        self.kick_resident(b, h);
        self.groups[0].store_state(&mut b.x, &mut b.v);
        true
    }

    /// The fused kick of the state on the lane group (which it must hold), with the
    /// encounter scan when a pair is inside its threshold.
    fn kick_resident(&mut self, b: &mut Bodies, h: f64) {
        let worst = self.kick.fused_kick(&mut self.groups[0], h, &mut self.sep);
        if worst >= 1.0 {
            let sep = &self.sep;
            note_encounters(b, |i| [sep[0].0[i - 1], sep[1].0[i - 1], sep[2].0[i - 1]]);
        }
    }

    /// A lazy step `D(dt) K(dt)` on the lane group's own state (one group, fused kick): the
    /// state stays on the lanes between steps (loaded after [`WhMap::invalidate`], stored
    /// by [`WhMap::pull`]), as in [`super::democratic_lanes`]; the barycentre (slot 0) moves
    /// in `b`.
    fn resident_step(&mut self, b: &mut Bodies, dt: f64) {
        if self.stale {
            self.groups[0].load_state(&b.x, &b.v);
            self.stale = false;
        }
        self.reload_stale_thresholds(b);
        let rep = self.groups[0].drift(dt);
        if let Some(i) = rep.failed_body {
            b.kepler_failure.get_or_insert(i);
        }
        b.drift_barycentre(dt);
        self.kick_resident(b, dt);
        self.ahead = true;
    }
}

/// Some pair is inside its threshold: find it by a scalar scan of the planets' positions
/// `pos(i)` (any frame: only differences enter; rare, the run stops).
fn note_encounters(b: &mut Bodies, pos: impl Fn(usize) -> Vec3) {
    let n = b.n();
    for i in 1..n {
        for j in (i + 1)..n {
            let d = sub3(pos(j), pos(i));
            let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            if r2 < b.thr2[i * n + j] {
                b.note_pair(i, j, r2);
            }
        }
    }
}

impl WhMap for JacobiLanes {
    /// A step between synchronisations runs on the lanes' own state when the fused kick
    /// applies ([`JacobiLanes::resident_step`]); the first step (with the corrector) and
    /// every other case run on `b.x`, `b.v`.
    #[inline]
    fn step(&mut self, b: &mut Bodies, dt: f64, first: bool) {
        if !first && self.fuses() {
            self.resident_step(b, dt);
            return;
        }
        self.pull(b);
        self.stale = true;
        corrected_step(self, b, dt, first);
    }

    fn synchronize(&mut self, b: &mut Bodies, dt: f64) {
        corrected_synchronize(self, b, dt);
    }

    #[inline]
    fn pull(&mut self, b: &mut Bodies) {
        if self.ahead {
            self.groups[0].store_state(&mut b.x, &mut b.v);
            self.ahead = false;
        }
    }

    #[inline]
    fn invalidate(&mut self) {
        self.thresholds_stale = true;
        self.stale = true;
    }

    #[inline]
    fn thresholds_changed(&mut self) {
        self.thresholds_stale = true;
    }

    /// On the resident state only (one group, fused kick, `ahead`).
    #[inline]
    fn lane_check(&mut self, a: &mut [f64]) -> Option<bool> {
        if !self.ahead {
            return None;
        }
        self.groups[0].bound_orbits(a).filter(|&ok| ok)
    }
}

impl DriftKick for JacobiLanes {
    fn corrector_stages(&self) -> &[(f64, f64)] {
        &self.corrector
    }

    /// Kepler drift of every planet about `G eta_i` on the lane groups (the lane Kepler
    /// solver), and the barycentre's motion.
    fn drift(&mut self, b: &mut Bodies, h: f64) {
        for (g, l8) in self.groups.iter_mut().enumerate() {
            let off = g * LANES;
            l8.load_state(&b.x[off..], &b.v[off..]);
            let rep = l8.drift(h);
            l8.store_state(&mut b.x[off..], &mut b.v[off..]);
            if let Some(i) = rep.failed_body {
                b.kepler_failure.get_or_insert(off + i);
            }
        }
        b.drift_barycentre(h);
    }

    /// The interaction kick by `h`: star terms, GR and the Jacobi term on lanes; the planet
    /// pairs on lanes too for one lane group (at most [`LANES`] planets), else scalar.
    fn kick(&mut self, b: &mut Bodies, h: f64) {
        if self.fused_kick(b, h) {
            return;
        }
        jacobi_to_inertial(&b.masses, &b.x, &mut self.pos);
        for a in self.acc.iter_mut() {
            *a = [0.0; 3];
        }
        self.kick.add_star_terms(&self.pos, &mut self.acc);
        if self.groups.len() == 1 {
            self.pair_accelerations_on_lanes(b);
        } else {
            inertial_pair_accelerations(b, &self.pos, &mut self.acc, false);
        }
        inertial_to_jacobi(&b.masses, &self.acc, &mut self.accj);
        self.kick.kick(h, &b.x, &self.accj, &mut b.v);
    }
}
