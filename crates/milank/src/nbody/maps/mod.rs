//! # The Wisdom-Holman maps: one type per map, one file each, behind one trait
//!
//! [`crate::nbody::Simulation`] is the one interface; the map it runs, chosen by
//! [`crate::nbody::NbodyMap`], is one of four types, each in its own file with only the
//! state it needs and one step function (REBOUND keeps its integrators the same way):
//!
//! | map | file | coordinates | kernels | corrector |
//! |---|---|---|---|---|
//! | `JacobiLanes` (default) | [`jacobi_lanes`] | Jacobi | SIMD lanes, any N | 3-17 |
//! | `Jacobi` | [`jacobi`] | Jacobi | scalar (the lanes' oracle) | 3-17 |
//! | `Democratic` | [`democratic`] | democratic heliocentric | scalar | none |
//! | `DemocraticLanes` | [`democratic_lanes`] | democratic heliocentric | SIMD, N <= 8 | none |
//!
//! Each file says when to use its map, how to choose dt and which papers it implements;
//! [`corrector`] holds the symplectic correctors of the two Jacobi maps.
//!
//! What the four maps share lives here, once: the system's constants, the canonical state
//! `x`, `v` with its transforms to inertial and heliocentric vectors, the scalar Kepler
//! drift, the pair force, and the record of close encounters and Kepler-solver failures
//! that the kernels leave for [`crate::nbody::Simulation::check`]. The lazy
//! synchronisation (which drift a step starts with, when the corrector is applied) and the
//! checks are the interface's ([`crate::nbody::whfast`]); a map's `step` is handed the
//! step size and whether the state was synchronised, and does the rest.
//!
//! Dispatch is static: the simulation holds the map as an enum of the four types and
//! matches once per step, so each map's step is compiled, and inlined, on its own.

use crate::constants::G_AU3_MSUN_YR2;
use crate::elements::Vec3;
use crate::nbody::coords::{
    democratic_to_inertial, democratic_to_inertial_pos, inertial_to_democratic, inertial_to_jacobi,
    interior_masses, jacobi_to_heliocentric, jacobi_to_inertial, jacobi_weights, Coordinates,
};
use crate::nbody::gr::gr_acc_prefactor;
use crate::nbody::kepler::kepler_drift;
use crate::nbody::tides::TidalPairs;

pub mod corrector;
pub mod democratic;
pub mod democratic_lanes;
pub mod jacobi;
pub mod jacobi_lanes;

use democratic::Democratic;
use democratic_lanes::DemocraticLanes;
use jacobi::Jacobi;
use jacobi_lanes::JacobiLanes;

/// What every map shares: the system's constants, the canonical state, and what the
/// kernels report (encounters, Kepler failures) for the checks. Index 0 is the star (the
/// barycentre in the canonical state).
#[derive(Debug, Clone)]
pub(crate) struct Bodies {
    /// Masses, Msun.
    pub(crate) masses: Vec<f64>,
    /// `G m_i`.
    pub(crate) gm: Vec<f64>,
    /// `m_i / eta_i` ([`jacobi_weights`]; the heliocentric vectors of Jacobi coordinates).
    pub(crate) jacobi_w: Vec<f64>,
    /// Kepler parameter per slot (slot 0 unused): `G eta_i` (Jacobi) or `G m_0`
    /// (democratic heliocentric).
    pub(crate) mu_kep: Vec<f64>,
    /// GR acceleration prefactor per slot (0 = off).
    pub(crate) gr_k: Vec<f64>,
    /// The coordinates of `x`, `v`.
    pub(crate) coordinates: Coordinates,
    /// Canonical coordinates (Jacobi or democratic heliocentric); slot 0 = barycentre.
    pub(crate) x: Vec<Vec3>,
    pub(crate) v: Vec<Vec3>,
    /// `(factor R_H,ij)^2` for planet pairs, row-major n x n (0 = no test).
    pub(crate) thr2: Vec<f64>,
    /// Closest pair found below the threshold by a kick: (i, j, separation^2 au^2).
    pub(crate) encounter: Option<(usize, usize, f64)>,
    /// First body whose Kepler drift failed.
    pub(crate) kepler_failure: Option<usize>,
    /// The star-planet tides (`None`: no tide; only the scalar maps read it).
    pub(crate) tides: Option<TidalPairs>,
}

impl Bodies {
    /// The bodies of inertial positions `pos` and velocities `vel` (validated by the
    /// caller) in the canonical `coordinates`, with GR on the flagged planets.
    pub(crate) fn new(
        masses: &[f64],
        pos: &[Vec3],
        vel: &[Vec3],
        coordinates: Coordinates,
        gr_flags: &[bool],
    ) -> Bodies {
        let n = masses.len();
        let masses = masses.to_vec();
        let gm: Vec<f64> = masses.iter().map(|m| G_AU3_MSUN_YR2 * m).collect();
        let mu_kep: Vec<f64> = match coordinates {
            Coordinates::Jacobi => interior_masses(&masses)
                .iter()
                .map(|e| G_AU3_MSUN_YR2 * e)
                .collect(),
            Coordinates::DemocraticHeliocentric => vec![gm[0]; n],
        };
        let mut gr_k = vec![0.0; n];
        for i in 1..n {
            if gr_flags[i - 1] {
                gr_k[i] = gr_acc_prefactor(gm[0]);
            }
        }
        let mut x = vec![[0.0; 3]; n];
        let mut v = vec![[0.0; 3]; n];
        match coordinates {
            Coordinates::Jacobi => {
                inertial_to_jacobi(&masses, pos, &mut x);
                inertial_to_jacobi(&masses, vel, &mut v);
            }
            Coordinates::DemocraticHeliocentric => {
                inertial_to_democratic(&masses, pos, vel, &mut x, &mut v);
            }
        }
        Bodies {
            gm,
            jacobi_w: jacobi_weights(&masses),
            mu_kep,
            gr_k,
            coordinates,
            x,
            v,
            thr2: vec![0.0; n * n],
            encounter: None,
            kepler_failure: None,
            tides: None,
            masses,
        }
    }

    /// Number of bodies including the star.
    #[inline]
    pub(crate) fn n(&self) -> usize {
        self.masses.len()
    }

    /// Kepler drift of all bodies by `h` on the scalar solver (each planet about its
    /// `mu_kep`), and the barycentre's uniform motion.
    #[inline]
    pub(crate) fn drift_scalar(&mut self, h: f64) {
        for i in 1..self.masses.len() {
            let st = kepler_drift(self.mu_kep[i], &mut self.x[i], &mut self.v[i], h);
            if !st.is_ok() && self.kepler_failure.is_none() {
                self.kepler_failure = Some(i);
            }
        }
        self.drift_barycentre(h);
    }

    /// The barycentre's uniform motion by `h` (slot 0 of the canonical state).
    #[inline]
    pub(crate) fn drift_barycentre(&mut self, h: f64) {
        for k in 0..3 {
            self.x[0][k] += h * self.v[0][k];
        }
    }

    /// Records a pair below its encounter threshold (the worst, in units of each pair's
    /// threshold, is kept).
    #[inline]
    pub(crate) fn note_pair(&mut self, i: usize, j: usize, r2: f64) {
        let worse = match self.encounter {
            None => true,
            // Compare separations in units of each pair's threshold.
            Some((a, b, d2)) => {
                let n = self.x.len();
                r2 * self.thr2[a * n + b] < d2 * self.thr2[i * n + j]
            }
        };
        if worse {
            self.encounter = Some((i, j, r2));
        }
    }

    /// `sum_{i >= 1} m_i v_i` over the planets' stored velocities (Msun au/yr): with
    /// democratic heliocentric coordinates `-1/m_0` of it is the star's barycentric velocity
    /// less the barycentre's (the jump, heliocentric velocities, the unbound check).
    #[inline]
    pub(crate) fn planet_momentum(&self) -> Vec3 {
        let mut p = [0.0; 3];
        for i in 1..self.masses.len() {
            for k in 0..3 {
                p[k] += self.masses[i] * self.v[i][k];
            }
        }
        p
    }

    /// Inertial positions and velocities of the stored state.
    pub(crate) fn to_inertial(&self, pos: &mut [Vec3], vel: &mut [Vec3]) {
        match self.coordinates {
            Coordinates::Jacobi => {
                jacobi_to_inertial(&self.masses, &self.x, pos);
                jacobi_to_inertial(&self.masses, &self.v, vel);
            }
            Coordinates::DemocraticHeliocentric => {
                democratic_to_inertial(&self.masses, &self.x, &self.v, pos, vel)
            }
        }
    }

    /// Inertial positions of the stored state.
    pub(crate) fn positions_to_inertial(&self, pos: &mut [Vec3]) {
        match self.coordinates {
            Coordinates::Jacobi => jacobi_to_inertial(&self.masses, &self.x, pos),
            Coordinates::DemocraticHeliocentric => {
                democratic_to_inertial_pos(&self.masses, &self.x, pos)
            }
        }
    }

    /// Heliocentric positions and velocities of the planets of the stored state (`r[i - 1]`,
    /// `v[i - 1]` for body `i`; Jacobi: [`jacobi_to_heliocentric`], no barycentre, no
    /// division).
    pub(crate) fn to_heliocentric(&self, r: &mut [Vec3], v: &mut [Vec3]) {
        match self.coordinates {
            Coordinates::Jacobi => {
                jacobi_to_heliocentric(&self.jacobi_w, &self.x, r);
                jacobi_to_heliocentric(&self.jacobi_w, &self.v, v);
            }
            Coordinates::DemocraticHeliocentric => {
                // x_i is heliocentric; the star moves at V - sum_j m_j u_j / m_0, so the
                // heliocentric velocity is u_i + sum_j m_j u_j / m_0.
                let n = self.masses.len();
                let p = self.planet_momentum();
                let m0 = self.masses[0];
                let vs = [p[0] / m0, p[1] / m0, p[2] / m0];
                for i in 1..n {
                    r[i - 1] = self.x[i];
                    v[i - 1] = [
                        self.v[i][0] + vs[0],
                        self.v[i][1] + vs[1],
                        self.v[i][2] + vs[2],
                    ];
                }
            }
        }
    }
}

/// One Wisdom-Holman map: its own state (kernels, scratch, lanes) and one step. The shared
/// state is in [`Bodies`]; the interface ([`crate::nbody::Simulation`]) keeps the lazy
/// synchronisation and calls these.
pub(crate) trait WhMap {
    /// One step of length `dt` of the lazy state: when `first` (the state is synchronised)
    /// apply the corrector `C` and drift `dt/2`, else drift `dt` (the previous step's
    /// closing half drift and this step's opening one, combined); then the interaction.
    fn step(&mut self, b: &mut Bodies, dt: f64, first: bool);
    /// Completes the pending half drift `dt/2` and undoes the corrector (`C^-1`): the
    /// synchronised state. Called after [`WhMap::pull`] and [`WhMap::invalidate`].
    fn synchronize(&mut self, b: &mut Bodies, dt: f64);
    /// Makes `b.x`, `b.v` current: a lane map may hold a newer state on its lanes.
    #[inline]
    fn pull(&mut self, _b: &mut Bodies) {}
    /// `b.x`, `b.v` or `b.thr2` are about to change outside the map: reload them before the
    /// next step.
    #[inline]
    fn invalidate(&mut self) {}
    /// The periodic check's bound-orbit test and semi-major axes (`a[1..]`) computed on the
    /// map's own state, when it holds the newer state on lanes and can (the Jacobi lanes on
    /// AVX-512): `Some(true)` if every planet is finite and bound (no pull needed), else
    /// `None` (the caller pulls and checks the state itself).
    #[inline]
    fn lane_check(&mut self, _a: &mut [f64]) -> Option<bool> {
        None
    }
    /// Only `b.thr2` changed (the periodic check refreshed the encounter thresholds; the
    /// state is the map's own): reload them before the next step. By default as
    /// [`WhMap::invalidate`].
    #[inline]
    fn thresholds_changed(&mut self) {
        self.invalidate();
    }
}

/// The map of a simulation: one of the four types, dispatched statically.
#[derive(Debug, Clone)]
pub(crate) enum Map {
    /// [`jacobi::Jacobi`].
    Jacobi(Jacobi),
    /// [`jacobi_lanes::JacobiLanes`].
    JacobiLanes(JacobiLanes),
    /// [`democratic::Democratic`].
    Democratic(Democratic),
    /// [`democratic_lanes::DemocraticLanes`].
    DemocraticLanes(DemocraticLanes),
}

/// `$body` with `$m` bound to the map inside `$map`, whichever it is.
macro_rules! each_map {
    ($map:expr, $m:ident => $body:expr) => {
        match $map {
            Map::Jacobi($m) => $body,
            Map::JacobiLanes($m) => $body,
            Map::Democratic($m) => $body,
            Map::DemocraticLanes($m) => $body,
        }
    };
}

impl WhMap for Map {
    #[inline]
    fn step(&mut self, b: &mut Bodies, dt: f64, first: bool) {
        each_map!(self, m => m.step(b, dt, first))
    }

    fn synchronize(&mut self, b: &mut Bodies, dt: f64) {
        each_map!(self, m => m.synchronize(b, dt))
    }

    #[inline]
    fn pull(&mut self, b: &mut Bodies) {
        each_map!(self, m => m.pull(b))
    }

    #[inline]
    fn invalidate(&mut self) {
        each_map!(self, m => m.invalidate())
    }

    #[inline]
    fn thresholds_changed(&mut self) {
        each_map!(self, m => m.thresholds_changed())
    }

    #[inline]
    fn lane_check(&mut self, a: &mut [f64]) -> Option<bool> {
        each_map!(self, m => m.lane_check(a))
    }
}

/// Adds the Newtonian pull between bodies `i` and `j` (separation `d = x_j - x_i`,
/// `r2 = |d|^2`, `G m_j`, `G m_i`) to their accelerations: the one pair kernel of the
/// scalar kicks.
#[inline(always)]
pub(crate) fn pair_acceleration(
    acc: &mut [Vec3],
    i: usize,
    j: usize,
    d: Vec3,
    r2: f64,
    gmj: f64,
    gmi: f64,
) {
    let ir3 = 1.0 / (r2 * r2.sqrt());
    let fi = gmj * ir3;
    let fj = gmi * ir3;
    for k in 0..3 {
        acc[i][k] += fi * d[k];
        acc[j][k] -= fj * d[k];
    }
}

/// `a - b`.
#[inline(always)]
pub(crate) fn sub3(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
