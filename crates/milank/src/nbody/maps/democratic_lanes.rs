//! The democratic heliocentric map on SIMD lanes, one planet per lane, at most
//! [`crate::nbody::lanes::LANES`] planets ([`crate::nbody::NbodyMap::DemocraticLanes`],
//! `"democratic_lanes"` in a case).
//!
//! # When to use it
//! For systems of at most eight planets, when the cost per step matters more than the
//! energy error (runs of 10-100 Myr, parameter grids): faster than the scalar kernels (an
//! earlier session recorded 0.26 us/step on AVX-512 for the Sun + 8 planets at dt = 8 d; a
//! side-by-side comparison with REBOUND's WHFast512 has not been made on the AVX2 machine
//! here: `validation/peers/bench_rebound.py`, data/peers/bench_rebound.json). It
//! integrates the same map as the scalar democratic kernels ([`super::democratic`], its
//! oracle), so the two agree to rounding (tests/nbody_lanes.rs). No correctors (those need
//! Jacobi coordinates): its energy error is the uncorrected O(eps dt^2), 8e-8 at most over
//! 2e5 yr for the Sun + 8 planets at dt = 8 d, against 5e-11 for Jacobi with corrector 11
//! (the mars_past case over 2e5 yr: Mars's obliquity differs by 1.3e-3 deg, e by 4e-6,
//! between the two maps). For frequencies and obliquity histories that is far below what
//! matters; for energy bookkeeping use a Jacobi map ([`super::jacobi_lanes`], the default,
//! costs little more).
//!
//! # Choosing dt
//! As for [`super::democratic`] (<= P/20 of the innermost orbit, smaller for eccentric
//! orbits, no commensurability; the error scales as `dt^2`). The lane Kepler solver's
//! series cover steps up to about a sixth of an orbit; a longer step, or a lane that does
//! not converge, is redone by the scalar solver ([`crate::nbody::lanes`]), so any dt is
//! still exact, only slower.
//!
//! # Method
//! Duncan, Levison & Lee 1998 (AJ 116, 2067): the step
//! `D(dt/2) J(dt/2) K(dt) J(dt/2) D(dt/2)` of [`super::democratic`], the Wisdom & Holman
//! 1991 splitting in democratic heliocentric coordinates, written across the planets
//! ([`crate::nbody::lanes::Lanes8`], the idea of WHFast512, Javaheri, Rein & Tamayo 2023,
//! MNRAS 523, 2519): the whole step (drift, jump, kick, jump) runs on the lanes, which hold
//! the state between steps; `b.x`, `b.v` are brought up to date only when read (outputs,
//! checks). The closing half drift of a synchronisation runs on the scalar solver, as in
//! [`super::democratic`]; the lanes are then reloaded before the next step.

use crate::nbody::lanes::Lanes8;

use super::{Bodies, WhMap};

/// The democratic heliocentric map on lanes: the lanes, which hold the state between steps.
#[derive(Debug, Clone)]
pub(crate) struct DemocraticLanes {
    /// The planets on lanes.
    lanes: Box<Lanes8>,
    /// The lanes hold a newer state than `b.x`, `b.v` (planets 1..): store it before they
    /// are read.
    ahead: bool,
    /// `b.x`, `b.v` or the thresholds changed outside the lanes: reload before the next step.
    stale: bool,
}

impl DemocraticLanes {
    /// The map for the bodies `b` (in democratic heliocentric coordinates, at most
    /// [`crate::nbody::lanes::LANES`] planets: the caller checks).
    pub(crate) fn new(b: &Bodies) -> Self {
        DemocraticLanes {
            lanes: Box::new(Lanes8::new(&b.x, &b.v, &b.gm, &b.gr_k, &b.thr2)),
            ahead: false,
            // The thresholds are not known yet (the first check computes them).
            stale: true,
        }
    }
}

impl WhMap for DemocraticLanes {
    /// The whole step on the lanes; leaves `b.x`, `b.v` behind the lanes (see
    /// [`WhMap::pull`]).
    #[inline]
    fn step(&mut self, b: &mut Bodies, dt: f64, first: bool) {
        let h = if first { 0.5 * dt } else { dt };
        let l8 = &mut *self.lanes;
        if self.stale {
            l8.load_state(&b.x, &b.v);
            l8.load_thresholds(&b.thr2, b.n());
            self.stale = false;
        }
        let rep = l8.drift(h);
        let worst = l8.interaction(0.5 * dt, dt);
        let pair = if worst > 1.0 { l8.closest_pair() } else { None };
        b.drift_barycentre(h);
        if let Some(i) = rep.failed_body {
            b.kepler_failure.get_or_insert(i);
        }
        if let Some((i, j, r2)) = pair {
            b.note_pair(i, j, r2);
        }
        self.ahead = true;
    }

    /// The closing half drift on the scalar solver (the lanes were pulled and invalidated
    /// first: they reload the synchronised state before the next step).
    fn synchronize(&mut self, b: &mut Bodies, dt: f64) {
        b.drift_scalar(0.5 * dt);
    }

    #[inline]
    fn pull(&mut self, b: &mut Bodies) {
        if self.ahead {
            self.lanes.store_state(&mut b.x, &mut b.v);
            self.ahead = false;
        }
    }

    #[inline]
    fn invalidate(&mut self) {
        self.stale = true;
    }
}
