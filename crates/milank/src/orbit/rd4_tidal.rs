//! The tidal RD4 orbit: the 4th-order secular model ([`super::rd4`]) with the equilibrium
//! tides of VPLanet's EqTide ([`crate::tides`]) acting on every planet that has one, so that
//! the semi-major axes and eccentricities evolve under the tides while the secular coupling
//! exchanges eccentricity and inclination between the planets (VPLanet's DistOrb + EqTide).
//!
//! # State and equations
//!
//! The state is `(h, k, p, q)` of every body (innermost first), then every body's `a`
//! (au), then the rotation rate `Omega` (rad/yr) and obliquity `psi` (rad) of every planet
//! with a tide, in the order the caller lists them, then the star's `Omega` and `psi` when
//! the star has a tide. The derivatives are
//!
//! - `dh/dt, dk/dt, dp/dt, dq/dt`: RD4's secular equations (seed paper Eqs. 5-11) at the
//!   current semi-major axes: `n a^2`, the GR rates and each pair's mass factors `mu/a'`
//!   follow `a` exactly; each pair's Laplace-coefficient functions f1..f26 are recomputed
//!   when its ratio `alpha = a/a'` has moved by more than [`TidalOrbitSpec::alpha_rel_tol`]
//!   relative to the `alpha` they were last computed at ([`Rd4Model::set_semi_major_axes`]);
//! - for every tidal planet `j` and its star (one pair, [`crate::tides::cpl::rates`] or
//!   [`crate::tides::ctl::rates`] with EqTide's locking, [`locked_rates`]): `da_j/dt` is
//!   the sum of the planet's tide and of the tide it raises on the star; `de_j/dt`, of
//!   both tides too, enters as `dh_j/dt += (de_j/dt) h_j / e_j`, `dk_j/dt += (de_j/dt) k_j /
//!   e_j` (the tide changes the size of the eccentricity vector, not its direction; at `e <
//!   `[`E_FLOOR`] the ratio `(de/dt)/e`, which is finite at `e -> 0` in both models, is
//!   taken at `e = E_FLOOR`); the planet's `dOmega/dt` and `dpsi/dt` are those of its own
//!   tide; the star's are the sums over the planets of the tides they raise on it (the
//!   star's tide is raised by every planet). `p` and `q` feel no tide (EqTide does not
//!   change inclinations).
//!
//! The obliquity is extended oddly through zero as in [`crate::tides::evolve`]; the star's
//! obliquity is measured from each planet's orbit alike (one value for the star: the
//! orbits are taken as nearly coplanar for the star's tide).
//!
//! # Recomputing the Laplace coefficients
//!
//! VPLanet (DistOrb with a module that changes `a`) recomputes its Laplace coefficients
//! when they have changed by more than `dDfcrit` relative (default 0.1, `vplanet -H`),
//! and holds them in between. Here the threshold is on `alpha`, default
//! [`DEFAULT_ALPHA_REL_TOL`] = 1e-6 (0 recomputes at every right-hand side in which `alpha`
//! changed). Recomputing always was measured to cost 9x the 1e-6 threshold, whose error
//! in the secular frequencies is ~1e-6 relative (the constant's documentation has the
//! numbers; VPLanet's default 0.1 errs by ~0.1). A threshold makes the right-hand side a
//! step function of `alpha`, with steps of ~1e-6 relative in the secular rates; the mass
//! factors `mu/a'` and `n a^2` follow `a` exactly at every right-hand side.
//! Over VPLanet's ApseLock example (alpha moves by 3%) VPLanet's `dDfcrit` never triggered:
//! it held the coefficients at their start, which `alpha_rel_tol = 1` reproduces (the
//! locked mode's `e_b / e_c` then agrees with VPLanet's to 6.5e-5, and with the default it
//! is the Laplace-Lagrange eigenvector of the current orbits instead:
//! `tests/peers_vplanet_apselock.rs`).
//!
//! # The spins
//!
//! The rotation rates and obliquities in this state are EqTide's (no precession of the
//! axis), used for the tidal rates of the orbit. A run's spin outputs are the spin
//! solver's ([`crate::spin::integrate_spin_tidal`] on this orbit as its history: DISTROT
//! with the planet's tide), which integrates its own copy of the planet's spin; the two
//! share the tidal equations and the locking rule, and differ where the spin axis's
//! precession moves the obliquity (the orbit's copy does not follow it).
//!
//! # Locking
//!
//! As EqTide: a planet with a lock threshold `d` (`dMaxLockDiff`) locks when `|Omega -
//! Omega_eq| / Omega_eq < d` and the spin rate points towards `Omega_eq` on both sides
//! (`(1 +- 2d) Omega_eq`); from then on its rotation rate is the equilibrium rate of its
//! current orbit ([`equilibrium_rotation_rate_rad_yr`]) and, under CPL, its tide's `da/dt`
//! is Fleming et al.'s (2018) locked form ([`locked_rates`]). As in
//! [`crate::tides::evolve`], the entry into the band is located by bisection on the dense
//! output of the step in which it happens (EqTide tests after each of its steps and records
//! the time at the start of that step), the lock test is made there, and the integration
//! restarts from that time with the spin at equilibrium. `force_eq_spin` locks from the
//! start. The star does not lock.
//!
//! # Angular momentum
//!
//! The tidal terms of a pair conserve `mu sqrt(G (M + m) a (1 - e^2))` plus the spin
//! momenta `C_star Omega_star` and `C Omega` (aligned spins,
//! [`crate::tides::PairState::orbital_angular_momentum`]); the secular equations conserve
//! `sum_j m_j sqrt(G (M + m_j) a_j (1 - e_j^2))` for coplanar orbits (the `R_D` of a pair is
//! invariant under a common rotation of the apses, and Lagrange's equations are used
//! exactly in `h, k`). The two orbital momenta differ by the factor `kappa_j = 1 + m_j / M`;
//! the sum of `sum_j m_j sqrt(G (M + m_j) a_j (1 - e_j^2))` and of `kappa_j C_j Omega_j`
//! over the planets (and `kappa C_star Omega_star`) is conserved exactly by the coupled
//! equations when the star has no tide, or when it has one and every `kappa_j` is the same
//! `kappa` (otherwise the star's spin change from each planet carries that planet's
//! `kappa_j`, and no one such sum is exact); module tests:
//! `coupled_equations_conserve_angular_momentum`.
//!
//! # Validity
//!
//! That of RD4 (e <~ 0.3, mutual inclinations <~ 20-30 deg, away from resonances) and of
//! the tidal models (secular, two bodies each; CPL to second order in `e` and `sin psi`);
//! the planets must keep their radial order (a crossing is an error). Forward runs only.
//!
//! [`TidalRd4History`] exposes the run as an [`OrbitHistory`] (a changing `a`), so the spin
//! solver runs on it unchanged.

use std::collections::VecDeque;

use super::history::{OrbitHistory, OrbitSample};
use super::rd4::{eval_kept, Rd4Model};
use crate::error::{Error, Result};
use crate::integrate::{DenseSegment, Integrator, OdeSystem, Options};
use crate::system::System;
use crate::tides::cpl::CplEquilibrium;
use crate::tides::evolve::{equilibrium_rotation_rate_rad_yr, locked_rates, TideModel};
use crate::tides::{PairRates, PairState, PerBody, TidalBody};

/// Below this eccentricity the ratio `(de/dt)/e` that moves `h` and `k` is evaluated at it
/// (module docs; both models' `de/dt` is `e` times a function of `e^2`, so the relative
/// change of the ratio from here to 0 is of order 1e-16).
pub const E_FLOOR: f64 = 1e-8;

/// The default relative change of a pair's `alpha` before its f1..f26 are recomputed.
/// Measured by `recomputing_every_rhs_costs_and_gains` (module tests: two CoRoT-7-like
/// planets, CTL, 1e5 yr, the inner `a` falling by 2.3%, 1.2e6 right-hand sides on a
/// 2-core EPYC): recomputing at every right-hand side took 11.7 s, 17x the 0.7 s of the
/// tide-free cost (one recomputation, ~10 us per pair, outweighs the rest of a right-hand
/// side); a threshold of 1e-6 took 1.3 s (24 000 recomputations) and moved the outer
/// planet's apse by 8.7e-5 rad of the 166 rad it advanced (5e-7 relative); 1e-4: 0.72 s,
/// 2.8e-2 rad; 1e-3: 0.71 s, 0.29 rad; a VPLanet-like 0.1 (its `dDfcrit` default, on the
/// coefficients rather than on `alpha`): 4.5 rad. 1e-6 keeps the secular frequencies to
/// about 1e-6 relative, far inside RD4's own fourth-order truncation, at a ninth of the
/// cost of recomputing always; 0 (every right-hand side) remains available.
pub const DEFAULT_ALPHA_REL_TOL: f64 = 1e-6;

/// The lag model shared by every tide of the system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LagModel {
    /// Constant phase lag; the rule of a locked body's equilibrium rate.
    Cpl(CplEquilibrium),
    /// Constant time lag.
    Ctl,
}

/// One body's tide and spin at the start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TideParams {
    /// Radius of the tidal bulge, au (> 0).
    pub radius_au: f64,
    /// Love number `k2` (>= 0).
    pub k2: f64,
    /// `Q` (CPL, > 0) or the time lag in years (CTL, >= 0).
    pub lag: f64,
    /// Radius of gyration, in (0, 1].
    pub rad_gyra: f64,
    /// Initial rotation rate, rad/yr (> 0).
    pub rot_rate_rad_yr: f64,
    /// Initial obliquity from the orbit normal, rad.
    pub obliquity_rad: f64,
}

/// A planet's tide in the tidal orbit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanetTide {
    /// Index of the body (innermost first).
    pub body: usize,
    /// Its tide and initial spin.
    pub params: TideParams,
    /// EqTide's `dMaxLockDiff` (`None` or 0: never locks by itself).
    pub max_lock_diff: Option<f64>,
    /// EqTide's `bForceEqSpin`: locked from the start.
    pub force_eq_spin: bool,
}

/// The tides of a system: the model, the planets' tides, the star's.
#[derive(Debug, Clone, PartialEq)]
pub struct TidalOrbitSpec {
    /// The lag model of every tide.
    pub lag: LagModel,
    /// The planets with a tide (at least one; each body at most once).
    pub planets: Vec<PlanetTide>,
    /// The star's tide, raised by every planet (`None`: no tide on the star).
    pub star: Option<TideParams>,
    /// The relative change of a pair's `alpha` before its functions are recomputed
    /// ([`DEFAULT_ALPHA_REL_TOL`]).
    pub alpha_rel_tol: f64,
}

/// The equations of the tidal RD4 orbit (module docs).
#[derive(Debug, Clone)]
pub struct TidalRd4Model {
    rd4: Rd4Model,
    n: usize,
    star_mass_msun: f64,
    masses_msun: Vec<f64>,
    spec: TidalOrbitSpec,
    /// Which planets (in `spec.planets` order) are locked.
    locked: Vec<bool>,
    /// Right-hand-side evaluations so far.
    pub n_rhs: u64,
    /// Pair-function recomputations so far.
    pub n_recomputed: u64,
    /// The last failure of a right-hand side (its message).
    last_error: Option<String>,
}

impl TidalRd4Model {
    /// The model of `sys` with the tides of `spec` (checked: at least one planet, each a body
    /// once, lock thresholds and `alpha_rel_tol` finite and >= 0).
    pub fn from_system(sys: &System, spec: &TidalOrbitSpec) -> Result<Self> {
        let m: Vec<f64> = sys.bodies.iter().map(|b| b.mass_msun).collect();
        let a: Vec<f64> = sys.bodies.iter().map(|b| b.elements.a_au).collect();
        let g: Vec<bool> = sys.bodies.iter().map(|b| b.gr).collect();
        Self::new(sys.star_mass_msun, &m, &a, &g, spec)
    }

    /// The model: masses (Msun), initial semi-major axes (au, increasing), GR flags, tides.
    pub fn new(
        star_mass_msun: f64,
        masses_msun: &[f64],
        a_au: &[f64],
        gr: &[bool],
        spec: &TidalOrbitSpec,
    ) -> Result<Self> {
        let m = TidalRd4Model {
            rd4: Rd4Model::new(star_mass_msun, masses_msun, a_au, gr),
            n: a_au.len(),
            star_mass_msun,
            masses_msun: masses_msun.to_vec(),
            spec: spec.clone(),
            locked: spec.planets.iter().map(|p| p.force_eq_spin).collect(),
            n_rhs: 0,
            n_recomputed: 0,
            last_error: None,
        };
        m.check()?;
        Ok(m)
    }

    /// Checks the tides: at least one planet, each a body of the system once, lock
    /// thresholds finite and >= 0, the threshold of `alpha` finite and >= 0.
    fn check(&self) -> Result<()> {
        let bad = |key: &str, message: String| Error::Invalid {
            key: key.into(),
            message,
        };
        if self.spec.planets.is_empty() {
            return Err(bad(
                "tides",
                "the tidal orbit needs a planet with a tide".into(),
            ));
        }
        for (i, p) in self.spec.planets.iter().enumerate() {
            if p.body >= self.n || self.spec.planets[..i].iter().any(|q| q.body == p.body) {
                return Err(bad(
                    "tides",
                    format!("planet index {} is not a body, or is given twice", p.body),
                ));
            }
            if p.max_lock_diff
                .is_some_and(|d| !(d.is_finite() && d >= 0.0))
            {
                return Err(bad("tides.max_lock_diff", "must be finite and >= 0".into()));
            }
        }
        let t = self.spec.alpha_rel_tol;
        if !(t.is_finite() && t >= 0.0) {
            return Err(bad(
                "tides.alpha_rel_tol",
                format!("{t}: must be finite and >= 0"),
            ));
        }
        Ok(())
    }

    /// Length of the state vector.
    pub fn dim(&self) -> usize {
        5 * self.n + 2 * self.spec.planets.len() + if self.spec.star.is_some() { 2 } else { 0 }
    }

    /// Number of bodies.
    pub fn n_bodies(&self) -> usize {
        self.n
    }

    /// The tides.
    pub fn spec(&self) -> &TidalOrbitSpec {
        &self.spec
    }

    /// Index of body `j`'s `a` in the state.
    pub fn a_index(&self, j: usize) -> usize {
        4 * self.n + j
    }

    /// Index of tidal planet `k`'s rotation rate (its obliquity follows).
    pub fn rot_index(&self, k: usize) -> usize {
        5 * self.n + 2 * k
    }

    /// Index of the star's rotation rate (its obliquity follows), if it has a tide.
    pub fn star_rot_index(&self) -> Option<usize> {
        self.spec
            .star
            .map(|_| 5 * self.n + 2 * self.spec.planets.len())
    }

    /// Whether each tidal planet is locked now.
    pub fn locked(&self) -> &[bool] {
        &self.locked
    }

    /// The initial state of `sys` (its h, k, p, q and a; the tides' spins).
    pub fn initial_state(&self, sys: &System) -> Vec<f64> {
        let mut y: Vec<f64> = sys.bodies.iter().flat_map(|b| b.elements.hkpq()).collect();
        y.extend(sys.bodies.iter().map(|b| b.elements.a_au));
        for p in &self.spec.planets {
            y.extend([p.params.rot_rate_rad_yr, p.params.obliquity_rad]);
        }
        if let Some(s) = &self.spec.star {
            y.extend([s.rot_rate_rad_yr, s.obliquity_rad]);
        }
        y
    }

    /// The pair model of tidal planet `k` (its lag and the star's).
    fn pair_model(&self, k: usize) -> TideModel {
        let planet = self.spec.planets[k].params.lag;
        match self.spec.lag {
            LagModel::Cpl(equilibrium) => TideModel::Cpl {
                q: PerBody {
                    star: self.spec.star.map_or(1.0, |s| s.lag),
                    planet,
                },
                equilibrium,
            },
            LagModel::Ctl => TideModel::Ctl {
                tau_yr: PerBody {
                    star: self.spec.star.map_or(0.0, |s| s.lag),
                    planet,
                },
            },
        }
    }

    /// The star-planet pair of tidal planet `k` at state `y`, at eccentricity `e` (a locked
    /// planet at its equilibrium rate). Without a star tide the star is given `k2 = 0` and
    /// a rotation at the mean motion (they do not enter the planet's tide).
    fn pair_state(&self, y: &[f64], k: usize, e: f64) -> Result<PairState> {
        let p = &self.spec.planets[k];
        let j = p.body;
        let r = self.rot_index(k);
        let body = |t: &TideParams, m: f64, rot: f64, obl: f64| TidalBody {
            mass_msun: m,
            radius_au: t.radius_au,
            k2: t.k2,
            rad_gyra: t.rad_gyra,
            rot_rate_rad_yr: rot,
            obliquity_rad: obl.abs(),
        };
        let planet = body(&p.params, self.masses_msun[j], y[r], y[r + 1]);
        let star = match (self.spec.star, self.star_rot_index()) {
            (Some(s), Some(i)) => body(&s, self.star_mass_msun, y[i], y[i + 1]),
            _ => TidalBody {
                k2: 0.0,
                rad_gyra: 1.0,
                obliquity_rad: 0.0,
                mass_msun: self.star_mass_msun,
                ..planet
            },
        };
        let mut s = PairState {
            star,
            planet,
            a_au: y[self.a_index(j)],
            e,
        };
        if self.spec.star.is_none() {
            s.star.rot_rate_rad_yr = s.mean_motion_rad_yr();
        }
        s.validate()?;
        if self.locked[k] {
            s.planet.rot_rate_rad_yr =
                equilibrium_rotation_rate_rad_yr(&self.pair_model(k), &s, true)?;
        }
        Ok(s)
    }

    /// The tidal rates of planet `k`'s pair at `y` (eccentricity `e`).
    fn pair_rates(&self, y: &[f64], k: usize, e: f64) -> Result<PairRates> {
        let s = self.pair_state(y, k, e)?;
        let lock = PerBody {
            star: false,
            planet: self.locked[k],
        };
        locked_rates(&self.pair_model(k), &s, lock)
    }

    /// Checks that the semi-major axes are finite, positive and in radial order.
    fn check_axes(&self, a: &[f64]) -> Result<()> {
        for j in 0..self.n {
            let ok = a[j].is_finite() && a[j] > 0.0 && (j == 0 || a[j] > a[j - 1]);
            if !ok {
                return Err(Error::Invalid {
                    key: "tides".into(),
                    message: format!(
                        "semi-major axis of body {j} is {} au: the tidal orbit needs finite, \
                         positive axes in the bodies' radial order (orbits crossed or fell in)",
                        a[j]
                    ),
                });
            }
        }
        Ok(())
    }

    /// The right-hand side (module docs).
    pub fn derivatives(&mut self, y: &[f64], dy: &mut [f64]) -> Result<()> {
        let n = self.n;
        self.check_axes(&y[4 * n..5 * n])?;
        self.n_recomputed +=
            self.rd4
                .set_semi_major_axes(&y[4 * n..5 * n], self.spec.alpha_rel_tol) as u64;
        self.rd4.derivatives(&y[..4 * n], &mut dy[..4 * n]);
        dy[4 * n..].iter_mut().for_each(|d| *d = 0.0);
        let odd = |x: f64| if x < 0.0 { -1.0 } else { 1.0 };
        for k in 0..self.spec.planets.len() {
            let j = self.spec.planets[k].body;
            let (h, kk) = (y[4 * j], y[4 * j + 1]);
            let e = h.hypot(kk);
            let r = self.pair_rates(y, k, e)?;
            let de_over_e = if e >= E_FLOOR {
                r.de_dt_per_yr() / e
            } else {
                self.pair_rates(y, k, E_FLOOR)?.de_dt_per_yr() / E_FLOOR
            };
            dy[4 * j] += de_over_e * h;
            dy[4 * j + 1] += de_over_e * kk;
            dy[4 * n + j] += r.da_dt_au_yr();
            let ir = self.rot_index(k);
            dy[ir] = r.planet.drot_rate_dt_rad_yr2;
            dy[ir + 1] = r.planet.dobliquity_dt_rad_yr * odd(y[ir + 1]);
            if let Some(is) = self.star_rot_index() {
                dy[is] += r.star.drot_rate_dt_rad_yr2;
                dy[is + 1] += r.star.dobliquity_dt_rad_yr * odd(y[is + 1]);
            }
        }
        Ok(())
    }

    /// The lock threshold of tidal planet `k` when it can still lock (unlocked, `d > 0`).
    fn open_threshold(&self, k: usize) -> Option<f64> {
        let d = self.spec.planets[k].max_lock_diff.filter(|&d| d > 0.0)?;
        (!self.locked[k]).then_some(d)
    }

    /// `(Omega - Omega_eq) / Omega_eq` of unlocked tidal planet `k` at `y`, with the pair
    /// there and `Omega_eq`.
    fn detuning(&self, y: &[f64], k: usize) -> Result<(f64, PairState, f64)> {
        let j = self.spec.planets[k].body;
        let e = y[4 * j].hypot(y[4 * j + 1]);
        let s = self.pair_state(y, k, e)?;
        let w_eq = equilibrium_rotation_rate_rad_yr(&self.pair_model(k), &s, true)?;
        Ok(((s.planet.rot_rate_rad_yr - w_eq) / w_eq, s, w_eq))
    }

    /// Whether unlocked tidal planet `k` passes EqTide's lock test at `y` (inside its band
    /// and attracted there), and its equilibrium rate there.
    fn lock_test(&self, y: &[f64], k: usize) -> Result<Option<f64>> {
        let Some(d) = self.open_threshold(k) else {
            return Ok(None);
        };
        let (x, s, w_eq) = self.detuning(y, k)?;
        if x.abs() >= d {
            return Ok(None);
        }
        let model = self.pair_model(k);
        let rate_at = |w: f64| -> Result<f64> {
            let mut t = s;
            t.planet.rot_rate_rad_yr = w;
            Ok(locked_rates(&model, &t, PerBody::default())?
                .planet
                .drot_rate_dt_rad_yr2)
        };
        let attracted =
            rate_at((1.0 + 2.0 * d) * w_eq)? < 0.0 && rate_at((1.0 - 2.0 * d) * w_eq)? > 0.0;
        Ok(attracted.then_some(w_eq))
    }

    /// The first time in the step `seg` (start state `y0`, end state `y1`) at which an
    /// unlocked planet with a threshold enters its band, with that planet (as
    /// [`crate::tides::evolve`] finds it): bracketed by the step's end when it is inside, or
    /// by the zero of the detuning when it changed sign within the step, and located by
    /// bisection on the dense output. A planet already inside at the start is tested at the
    /// end.
    fn band_entry(
        &self,
        seg: &DenseSegment,
        y0: &[f64],
        y1: &[f64],
    ) -> Result<Option<(f64, usize)>> {
        let mut best: Option<(f64, usize)> = None;
        let mut y = vec![0.0; y0.len()];
        for k in 0..self.spec.planets.len() {
            let Some(d) = self.open_threshold(k) else {
                continue;
            };
            let x0 = self.detuning(y0, k)?.0;
            let x1 = self.detuning(y1, k)?.0;
            if x0.abs() < d {
                if x1.abs() < d && best.is_none_or(|(t, _)| seg.t1() < t) {
                    best = Some((seg.t1(), k));
                }
                continue;
            }
            let mut detuning_at = |t: f64| -> Result<f64> {
                seg.eval(t, &mut y);
                Ok(self.detuning(&y, k)?.0)
            };
            let mut hi = seg.t1();
            if x1.abs() >= d {
                if x0.signum() == x1.signum() {
                    continue;
                }
                let (mut a, mut b) = (seg.t0, seg.t1());
                while bisect_continues(a, b) {
                    let m = 0.5 * (a + b);
                    if detuning_at(m)?.signum() == x0.signum() {
                        a = m;
                    } else {
                        b = m;
                    }
                }
                hi = b;
            }
            let mut lo = seg.t0;
            while bisect_continues(lo, hi) {
                let m = 0.5 * (lo + hi);
                if detuning_at(m)?.abs() < d {
                    hi = m;
                } else {
                    lo = m;
                }
            }
            if best.is_none_or(|(t, _)| hi < t) {
                best = Some((hi, k));
            }
        }
        Ok(best)
    }

    /// Locks, at state `y`, every planet that passes the lock test (its rate set to the
    /// equilibrium); returns the planets locked.
    fn lock_where_attracted(&mut self, y: &mut [f64]) -> Result<Vec<usize>> {
        let mut done = Vec::new();
        for k in 0..self.spec.planets.len() {
            if let Some(w) = self.lock_test(y, k)? {
                self.locked[k] = true;
                y[self.rot_index(k)] = w;
                done.push(k);
            }
        }
        Ok(done)
    }

    /// Sets the rotation rate of every locked planet in `y` to its equilibrium rate.
    fn hold_locked(&self, y: &mut [f64]) -> Result<()> {
        for k in 0..self.spec.planets.len() {
            if self.locked[k] {
                let j = self.spec.planets[k].body;
                let e = y[4 * j].hypot(y[4 * j + 1]);
                let w = self.pair_state(y, k, e)?.planet.rot_rate_rad_yr;
                y[self.rot_index(k)] = w;
            }
        }
        Ok(())
    }

    /// d(h, k, p, q)/dt of body `j` from the secular equations alone (the tides do not move
    /// `p`, `q`), at the semi-major axes of `y`.
    pub fn secular_body_derivatives(&mut self, y: &[f64], j: usize) -> [f64; 4] {
        let n = self.n;
        self.n_recomputed +=
            self.rd4
                .set_semi_major_axes(&y[4 * n..5 * n], self.spec.alpha_rel_tol) as u64;
        self.rd4.body_derivatives(&y[..4 * n], j)
    }

    /// Integrator options at a relative tolerance (those of RD4; the spins and `a` are
    /// under the same relative control).
    pub fn options(tolerance: f64) -> Options {
        Rd4Model::options(tolerance)
    }
}

impl OdeSystem for TidalRd4Model {
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        self.n_rhs += 1;
        if let Err(e) = self.derivatives(y, dydt) {
            self.last_error = Some(e.to_string());
            dydt.fill(f64::NAN);
        }
    }
}

/// The tidal RD4 run as a lazily advanced orbit history (forward in time, years from the
/// start), restarting its integration where a planet locks.
pub struct TidalRd4History {
    model: TidalRd4Model,
    /// A copy of the model for the derivatives of a sample (its own functions cache).
    sampler: TidalRd4Model,
    ig: Integrator,
    opts: Options,
    t_end: f64,
    segs: VecDeque<DenseSegment>,
    y0: Vec<f64>,
    cache_t: f64,
    cache_y: Vec<f64>,
    record_times: Vec<f64>,
    record_next: usize,
    recorded: Vec<(f64, Vec<f64>)>,
    lock_time_yr: Vec<Option<f64>>,
}

impl TidalRd4History {
    /// The run of `sys` under the tides of `spec` to `t_end_yr` (> 0) at `tolerance`.
    pub fn from_system(
        sys: &System,
        spec: &TidalOrbitSpec,
        t_end_yr: f64,
        tolerance: f64,
    ) -> Result<Self> {
        let model = TidalRd4Model::from_system(sys, spec)?;
        let y0 = model.initial_state(sys);
        Self::new(model, y0, t_end_yr, TidalRd4Model::options(tolerance))
    }

    /// The run of `model` from `y0` to `t_end_yr` (> 0) with integrator options `opts`.
    pub fn new(
        mut model: TidalRd4Model,
        mut y0: Vec<f64>,
        t_end_yr: f64,
        opts: Options,
    ) -> Result<Self> {
        if !(t_end_yr.is_finite() && t_end_yr > 0.0) {
            return Err(Error::Invalid {
                key: "run.years".into(),
                message: format!(
                    "{t_end_yr}: the tidal RD4 orbit goes forward in time only (years > 0)"
                ),
            });
        }
        if y0.len() != model.dim() {
            return Err(Error::Argument(format!(
                "tidal RD4 state of length {}, expected {}",
                y0.len(),
                model.dim()
            )));
        }
        let lock_time_yr = model.locked.iter().map(|&l| l.then_some(0.0)).collect();
        model.hold_locked(&mut y0)?;
        model.lock_where_attracted(&mut y0)?;
        let mut dy = vec![0.0; y0.len()];
        model.derivatives(&y0, &mut dy)?;
        let ig = Integrator::new(&mut model, 0.0, &y0, 1.0, opts)
            .map_err(|e| with_cause(&mut model, e))?;
        let n = y0.len();
        let mut h = TidalRd4History {
            sampler: model.clone(),
            model,
            ig,
            opts,
            t_end: t_end_yr,
            segs: VecDeque::new(),
            y0,
            cache_t: f64::NAN,
            cache_y: vec![0.0; n],
            record_times: Vec::new(),
            record_next: 0,
            recorded: Vec::new(),
            lock_time_yr,
        };
        let locked_at_start: Vec<usize> = (0..h.model.locked.len())
            .filter(|&k| h.model.locked[k] && h.lock_time_yr[k].is_none())
            .collect();
        for k in locked_at_start {
            h.lock_time_yr[k] = Some(0.0);
        }
        Ok(h)
    }

    /// Records the full state at these times (increasing) as the integrator passes them.
    pub fn record_at(&mut self, times: Vec<f64>) {
        self.record_times = times;
        self.record_next = 0;
        while self.record_next < self.record_times.len()
            && self.record_times[self.record_next] <= 0.0
        {
            let t = self.record_times[self.record_next];
            self.recorded.push((t, self.y0.clone()));
            self.record_next += 1;
        }
    }

    /// The states recorded so far (and clears them).
    pub fn take_recorded(&mut self) -> Vec<(f64, Vec<f64>)> {
        std::mem::take(&mut self.recorded)
    }

    /// The model.
    pub fn model(&self) -> &TidalRd4Model {
        &self.model
    }

    /// When each tidal planet locked, yr (in the order of the spec's planets).
    pub fn lock_time_yr(&self) -> &[Option<f64>] {
        &self.lock_time_yr
    }

    /// Integrator statistics of the current integration: (accepted, rejected, RHS).
    pub fn stats(&self) -> (u64, u64, u64) {
        self.ig.stats()
    }

    /// Drives the integration to the end of the run (recording on the way).
    pub fn run_to_end(&mut self) -> Result<()> {
        let t = self.t_end;
        self.advance_to(t)?;
        self.segs.clear();
        Ok(())
    }

    /// The full state at `t` (cached), interpolated in the step that covers it.
    pub fn state_at(&mut self, t: f64) -> Result<&[f64]> {
        let t = if t > self.t_end && t - self.t_end <= 1e-12 * self.t_end.max(1.0) {
            self.t_end
        } else {
            t
        };
        if t != self.cache_t {
            if t <= 0.0 {
                self.cache_y.copy_from_slice(&self.y0);
            } else {
                self.advance_to(t)?;
                eval_kept(&self.segs, t, &mut self.cache_y)?;
            }
            self.cache_t = t;
        }
        Ok(&self.cache_y)
    }

    fn advance_to(&mut self, t: f64) -> Result<()> {
        while t > self.ig.t() {
            if self.ig.t() >= self.t_end {
                return Err(Error::Integration {
                    t_yr: t,
                    message: format!(
                        "time {t} yr is beyond the end of the run ({} yr)",
                        self.t_end
                    ),
                });
            }
            let y_prev = self.ig.y().to_vec();
            self.ig
                .step(&mut self.model, self.t_end)
                .map_err(|e| with_cause(&mut self.model, e))?;
            crate::interrupt::check(self.ig.t())?;
            let seg = self.ig.last_segment().expect("a step was taken").clone();
            while self.record_next < self.record_times.len()
                && self.record_times[self.record_next] <= seg.t1()
            {
                let tr = self.record_times[self.record_next];
                let mut v = vec![0.0; seg.dim()];
                seg.eval(tr, &mut v);
                self.recorded.push((tr, v));
                self.record_next += 1;
            }
            self.lock_in_step(&seg, &y_prev)?;
            self.segs.push_back(seg);
        }
        Ok(())
    }

    /// EqTide's lock in the last step `seg` (start state `y_prev`): where a planet enters
    /// its band and is attracted there, it locks; the outputs recorded past that time are
    /// dropped and the integration restarts there with the spin at equilibrium (module
    /// docs).
    fn lock_in_step(&mut self, seg: &DenseSegment, y_prev: &[f64]) -> Result<()> {
        let y_end = self.ig.y().to_vec();
        let Some((te, k)) = self.model.band_entry(seg, y_prev, &y_end)? else {
            return Ok(());
        };
        let mut y = vec![0.0; y_end.len()];
        seg.eval(te, &mut y);
        let Some(w) = self.model.lock_test(&y, k)? else {
            return Ok(());
        };
        self.model.locked[k] = true;
        self.sampler.locked[k] = true;
        self.lock_time_yr[k] = Some(te);
        y[self.model.rot_index(k)] = w;
        while self.recorded.last().is_some_and(|(t, _)| *t > te) {
            self.recorded.pop();
            self.record_next -= 1;
        }
        if te >= self.t_end {
            return Ok(());
        }
        let opts = Options {
            h_init: Some(seg.t1() - seg.t0),
            ..self.opts
        };
        self.ig = Integrator::new(&mut self.model, te, &y, 1.0, opts)
            .map_err(|e| with_cause(&mut self.model, e))?;
        Ok(())
    }
}

/// Whether a bisection on `[lo, hi]` can still halve the interval in `f64`.
fn bisect_continues(lo: f64, hi: f64) -> bool {
    let mid = 0.5 * (lo + hi);
    mid > lo && mid < hi
}

/// An integration error with the cause the right-hand side recorded.
fn with_cause(model: &mut TidalRd4Model, e: Error) -> Error {
    match (e, model.last_error.take()) {
        (Error::Integration { t_yr, message }, Some(cause)) => Error::Integration {
            t_yr,
            message: format!("{message} (the tidal RD4 equations failed: {cause})"),
        },
        (e, _) => e,
    }
}

impl OrbitHistory for TidalRd4History {
    fn n_bodies(&self) -> usize {
        self.model.n
    }

    fn sample(&mut self, body: usize, t_yr: f64) -> Result<OrbitSample> {
        self.state_at(t_yr)?;
        let y = &self.cache_y;
        let d = self.sampler.secular_body_derivatives(y, body);
        Ok(OrbitSample {
            a_au: y[self.model.a_index(body)],
            h: y[4 * body],
            k: y[4 * body + 1],
            p: y[4 * body + 2],
            q: y[4 * body + 3],
            dpdt_per_yr: d[2],
            dqdt_per_yr: d[3],
        })
    }

    fn release_before(&mut self, t_yr: f64) {
        while let Some(s) = self.segs.front() {
            if s.t1() < t_yr && self.segs.len() > 1 {
                self.segs.pop_front();
            } else {
                break;
            }
        }
    }
}

#[cfg(test)]
#[path = "rd4_tidal_tests.rs"]
mod tests;
