//! The Wisdom-Holman N-body integrator (WHFast class): [`Simulation`], the one interface to
//! the four maps of [`NbodyMap`], with lazy synchronisation, symplectic correctors, a GR
//! potential and close-encounter and unbound detection. Its orbits drive the obliquity
//! solver.
//!
//! # Which map
//! Each map is its own type in its own file under [`super::maps`], which says when to use
//! it, how to choose dt and which papers it implements:
//! - [`NbodyMap::JacobiLanes`] (the default; [`super::maps::jacobi_lanes`]): Jacobi
//!   coordinates (Wisdom & Holman 1991, AJ 102, 1528; WHFast, Rein & Tamayo 2015, MNRAS
//!   452, 376) with a symplectic corrector (Wisdom, Holman & Touma 1996; Wisdom 2006; Rein,
//!   Tamayo & Brown 2019; [`super::maps::corrector`]), its kernels on SIMD lanes;
//! - [`NbodyMap::Jacobi`] ([`super::maps::jacobi`]): the same map on scalar kernels, the
//!   oracle of the lanes in the tests; the choice of dt is discussed there;
//! - [`NbodyMap::Democratic`] ([`super::maps::democratic`]): democratic heliocentric
//!   coordinates (Duncan, Levison & Lee 1998, AJ 116, 2067), no corrector;
//! - [`NbodyMap::DemocraticLanes`] ([`super::maps::democratic_lanes`]): the same on SIMD
//!   lanes, at most eight planets.
//!
//! In short: long integrations of hierarchical, well-separated planetary systems (no close
//! encounters, no orbit crossing, e well below 1); `dt` <= 1/20 of the innermost orbital
//! period, smaller for eccentric orbits, never commensurate with an orbital period.
//!
//! # Lazy synchronisation
//! Consecutive half drifts are combined, so a step between outputs costs one drift (N
//! Kepler solves) and one kick (N(N-1)/2 pairs). The stored state is then "half a drift
//! short" of the time [`Simulation::t_yr`] (and, with a corrector, still in the corrected
//! variables); [`Simulation::synchronized`] completes it on a copy, so outputs do not
//! disturb the sequence of steps, and [`Simulation::synchronize`] completes it in place (the
//! next step re-applies the corrector). This bookkeeping is the interface's, the same for
//! every map: a map's step is told the step size and whether the state was synchronised.
//!
//! # Diagnostics and stopping
//! Every kick compares each planet pair's separation with `encounter_hill_factor` mutual Hill
//! radii (the radii are refreshed from the current semi-major axes every
//! `check_interval_steps`); every `check_interval_steps` the state is checked for unbound
//! (e >= 1) orbits and non-finite values. [`Simulation::integrate_to`] then stops with
//! [`Error::Stopped`] naming the time and the bodies.
//!
//! # Validity
//! Newtonian point masses plus the GR potential of the star (optional per planet). Energy is
//! conserved to a bounded, oscillating error (Sun + 8 planets, dt = 8 d, corrector 11:
//! ~1e-11), with no secular drift beyond round-off.

use crate::constants::G_AU3_MSUN_YR2;
use crate::elements::{from_state, to_state, Elements, Vec3};
use crate::error::{Error, Result, StopReason};

use super::coords::{
    heliocentric_to_barycentric, inertial_to_jacobi, interior_masses, jacobi_to_inertial,
    Coordinates,
};
use super::diagnostics::{angular_momentum, mutual_hill_radius, total_energy};
use super::lanes::LANES;
use super::maps::democratic::Democratic;
use super::maps::democratic_lanes::DemocraticLanes;
use super::maps::jacobi::Jacobi;
use super::maps::jacobi_lanes::JacobiLanes;
use super::maps::{Bodies, Map, WhMap};
use super::tides::{CtlTide, TidalPairs};

pub use super::maps::corrector::{
    Corrector, CORRECTOR_ALPHA, CORRECTOR_B_11, CORRECTOR_B_17, CORRECTOR_B_3, CORRECTOR_B_5,
    CORRECTOR_B_7,
};

/// The Wisdom-Holman map of a run: every valid combination of coordinates, corrector and
/// kernels, and no invalid one (correctors need Jacobi coordinates). `[run] nbody_map` in a
/// case file. Each variant is its own type in [`super::maps`] (one file each).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NbodyMap {
    /// Jacobi coordinates (Wisdom & Holman 1991) with a symplectic corrector
    /// (`"jacobi"`: corrector 11, energy error ~1e-11 for the Sun + 8 planets at 8 d), on
    /// scalar kernels ([`super::maps::jacobi`]).
    Jacobi {
        /// The corrector.
        corrector: Corrector,
    },
    /// Democratic heliocentric coordinates (Duncan, Levison & Lee 1998), no corrector
    /// (`"democratic"`: energy error ~1e-7 for the Sun + 8 planets at 8 d), on scalar
    /// kernels ([`super::maps::democratic`]).
    Democratic,
    /// The democratic map on SIMD lanes, one planet per lane, at most [`LANES`] planets
    /// ([`super::maps::democratic_lanes`], kernels [`super::lanes`]; `"democratic_lanes"`):
    /// the same orbits as `Democratic` to rounding.
    DemocraticLanes,
    /// The Jacobi map with its corrector, its Kepler drifts and the kick's star terms on SIMD
    /// lanes (groups of [`LANES`] planets, any number of groups) and, for at most [`LANES`]
    /// planets, its planet-pair forces too (`"jacobi_lanes"` in a case). The same orbits as
    /// `Jacobi` (the scalar kernels) to rounding ([`super::maps::jacobi_lanes`]).
    JacobiLanes {
        /// The corrector.
        corrector: Corrector,
    },
}

/// The default: Jacobi with corrector 11 on SIMD lanes ([`NbodyMap::JacobiLanes`]), the
/// same map as the scalar kernels ([`NbodyMap::Jacobi`]) at close to the democratic lanes'
/// cost (Sun + 8 at 8 d, AVX2: 552 ns/step against 1704 for the scalar kernels and 424 for
/// `DemocraticLanes`, |dE/E| 5.8e-11 over 1e4 yr; `examples/nbody_maps.rs`).
impl Default for NbodyMap {
    /// Jacobi with corrector 11 on lanes. The validations were rerun on it before it became
    /// the default: Mars over the past 10 Myr (tests/validation_mars.rs: mean obliquity 35.16
    /// and 26.36 deg, RMS 0.76 deg against La2004, every outer frequency to the digits of the
    /// scalar map, energy error 1.07e-10, in 368 s) and Earth over 1 Myr
    /// (tests/nbody_earth.rs: obliquity RMS 0.0037 deg, e RMS 0.00092), the same numbers as
    /// on the scalar kernels.
    fn default() -> Self {
        NbodyMap::JacobiLanes {
            corrector: Corrector::default(),
        }
    }
}

impl NbodyMap {
    /// The same map on scalar kernels (the lane maps' oracles; the others unchanged): what a
    /// run with tides uses ([`super::tides`]).
    pub fn scalar(self) -> NbodyMap {
        match self {
            NbodyMap::JacobiLanes { corrector } => NbodyMap::Jacobi { corrector },
            NbodyMap::DemocraticLanes => NbodyMap::Democratic,
            other => other,
        }
    }

    /// Every map a case can name, each with its default corrector (one per spelling).
    pub const ALL: [NbodyMap; 4] = [
        NbodyMap::Jacobi {
            corrector: Corrector::Order11,
        },
        NbodyMap::JacobiLanes {
            corrector: Corrector::Order11,
        },
        NbodyMap::Democratic,
        NbodyMap::DemocraticLanes,
    ];

    /// The case-file spelling (`"jacobi"` for any corrector; `"jacobi_lanes"` for the same
    /// map on SIMD lanes).
    pub fn as_str(self) -> &'static str {
        match self {
            NbodyMap::Jacobi { .. } => "jacobi",
            NbodyMap::JacobiLanes { .. } => "jacobi_lanes",
            NbodyMap::Democratic => "democratic",
            NbodyMap::DemocraticLanes => "democratic_lanes",
        }
    }

    /// The canonical coordinates of the map.
    pub fn coordinates(self) -> Coordinates {
        match self {
            NbodyMap::Jacobi { .. } | NbodyMap::JacobiLanes { .. } => Coordinates::Jacobi,
            NbodyMap::Democratic | NbodyMap::DemocraticLanes => Coordinates::DemocraticHeliocentric,
        }
    }

    /// The corrector order (0 for the democratic maps).
    pub fn corrector_order(self) -> u32 {
        match self {
            NbodyMap::Jacobi { corrector } | NbodyMap::JacobiLanes { corrector } => {
                corrector.order()
            }
            _ => 0,
        }
    }

    /// Whether the map runs (some of) its kernels on SIMD lanes.
    pub fn vectorized(self) -> bool {
        matches!(
            self,
            NbodyMap::DemocraticLanes | NbodyMap::JacobiLanes { .. }
        )
    }

    /// Most planets the map holds (`None`: any number).
    pub fn max_planets(self) -> Option<usize> {
        (self == NbodyMap::DemocraticLanes).then_some(LANES)
    }
}

/// Options of a WH run.
#[derive(Debug, Clone, PartialEq)]
pub struct WhOptions {
    /// Time step, yr (negative integrates into the past). See the module docs for the choice.
    pub dt_yr: f64,
    /// The map: coordinates, corrector, kernels ([`NbodyMap`]; default Jacobi + corrector 11).
    pub map: NbodyMap,
    /// GR potential of the star, per planet (index 0 = first planet); empty = none.
    pub gr: Vec<bool>,
    /// Stop when two planets come closer than this many mutual Hill radii (0 disables).
    pub encounter_hill_factor: f64,
    /// Steps between checks for unbound orbits / non-finite values and refreshes of the Hill
    /// radii (>= 1).
    pub check_interval_steps: u32,
    /// Constant-time-lag tides per body (index 0 = the star, then the planets; missing or
    /// `None` = no tide on that body; empty = no tides: the run is exactly the tide-free
    /// one). A tidal run goes on the scalar kernels of its map ([`super::tides`]).
    pub tides: Vec<Option<CtlTide>>,
}

impl WhOptions {
    /// Jacobi coordinates, corrector 11, no GR, encounter at 1 mutual Hill radius, checks
    /// every 10 steps.
    pub fn new(dt_yr: f64) -> Self {
        WhOptions {
            dt_yr,
            map: NbodyMap::default(),
            gr: Vec::new(),
            encounter_hill_factor: 1.0,
            check_interval_steps: 10,
            tides: Vec::new(),
        }
    }

    /// The same options with the constant-time-lag tide `tide` raised on body `body` (0 =
    /// the star, `i` = planet `i`; [`super::tides`]). Checked when the simulation is built.
    pub fn with_tide(mut self, body: usize, tide: CtlTide) -> Self {
        if self.tides.len() <= body {
            self.tides.resize(body + 1, None);
        }
        self.tides[body] = Some(tide);
        self
    }

    /// The same options with another map.
    pub fn with_map(mut self, map: NbodyMap) -> Self {
        self.map = map;
        self
    }
}

/// Frame of the orbital elements given to [`Simulation::from_elements`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ElementFrame {
    /// Each planet about the barycentre of the star and the planets inside it, with
    /// `mu = G eta_i` (REBOUND's default for `sim.add(primary=None)`).
    #[default]
    Jacobi,
    /// Each planet about the star, with `mu = G (m_0 + m_i)`.
    Heliocentric,
}

impl ElementFrame {
    /// Every frame.
    pub const ALL: [ElementFrame; 2] = [ElementFrame::Jacobi, ElementFrame::Heliocentric];

    /// The case-file spelling (`[run] elements`).
    pub fn as_str(self) -> &'static str {
        match self {
            ElementFrame::Jacobi => "jacobi",
            ElementFrame::Heliocentric => "heliocentric",
        }
    }
}

/// A synchronised snapshot: barycentric positions (au) and velocities (au/yr).
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Time, yr.
    pub t_yr: f64,
    /// Masses, Msun (index 0 = star).
    pub masses_msun: Vec<f64>,
    /// Barycentric positions, au.
    pub pos_au: Vec<Vec3>,
    /// Barycentric velocities, au/yr.
    pub vel_au_yr: Vec<Vec3>,
}

impl State {
    /// Heliocentric positions (au) and velocities (au/yr); entry 0 (the star) is zero.
    pub fn heliocentric(&self) -> (Vec<Vec3>, Vec<Vec3>) {
        let n = self.pos_au.len();
        let mut hp = vec![[0.0; 3]; n];
        let mut hv = vec![[0.0; 3]; n];
        super::coords::inertial_to_heliocentric(&self.pos_au, &self.vel_au_yr, &mut hp, &mut hv);
        (hp, hv)
    }

    /// Heliocentric osculating elements of the planets (`mu = G (m_0 + m_i)`).
    pub fn heliocentric_elements(&self) -> Result<Vec<Elements>> {
        let (hp, hv) = self.heliocentric();
        let m0 = self.masses_msun[0];
        (1..hp.len())
            .map(|i| {
                let mu = G_AU3_MSUN_YR2 * (m0 + self.masses_msun[i]);
                from_state(mu, hp[i], hv[i])
                    .ok_or_else(|| unbound_error(i, self.t_yr, "heliocentric"))
            })
            .collect()
    }

    /// Jacobi osculating elements of the planets (`mu = G eta_i`).
    pub fn jacobi_elements(&self) -> Result<Vec<Elements>> {
        let n = self.pos_au.len();
        let mut xj = vec![[0.0; 3]; n];
        let mut vj = vec![[0.0; 3]; n];
        inertial_to_jacobi(&self.masses_msun, &self.pos_au, &mut xj);
        inertial_to_jacobi(&self.masses_msun, &self.vel_au_yr, &mut vj);
        let eta = interior_masses(&self.masses_msun);
        (1..n)
            .map(|i| {
                from_state(G_AU3_MSUN_YR2 * eta[i], xj[i], vj[i])
                    .ok_or_else(|| unbound_error(i, self.t_yr, "Jacobi"))
            })
            .collect()
    }

    /// Total energy (Msun au^2/yr^2) including the GR potential of the flagged planets.
    pub fn energy(&self, gr: &[bool]) -> f64 {
        total_energy(&self.masses_msun, &self.pos_au, &self.vel_au_yr, gr)
    }

    /// Total angular momentum (Msun au^2/yr) about the barycentre.
    pub fn angular_momentum(&self) -> Vec3 {
        angular_momentum(&self.masses_msun, &self.pos_au, &self.vel_au_yr)
    }
}

fn unbound_error(i: usize, t_yr: f64, frame: &str) -> Error {
    Error::Physics {
        context: format!("body {i} at t = {t_yr:.6e} yr"),
        message: format!("{frame} orbit is unbound or degenerate (e >= 1): no elements"),
    }
}

/// A WH N-body simulation (index 0 = star). See the module docs.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The system and its canonical state, shared by the maps.
    bodies: Bodies,
    /// The map ([`NbodyMap`]) with its own state.
    map: Map,
    /// GR flags per planet.
    gr_flags: Vec<bool>,
    /// The map run (a tidal run's lane map is replaced by its scalar twin).
    map_kind: NbodyMap,
    corrector_order: u32,
    /// Scratch: inertial positions and velocities ([`Simulation::raw_state`]).
    pos: Vec<Vec3>,
    vel: Vec<Vec3>,
    /// `((m_i + m_j) / (3 m_0))^(1/3)` for planet pairs, row-major n x n.
    hill_mass: Vec<f64>,
    /// Scratch: semi-major axes found by the last check.
    a_scratch: Vec<f64>,
    hill_factor: f64,
    check_interval: u32,
    steps_since_check: u32,
    dt: f64,
    t_base: f64,
    n_steps: u64,
    synchronized: bool,
    names: Vec<String>,
}

fn check_vec(v: &Vec3, what: &str, i: usize) -> Result<()> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(Error::Physics {
            context: format!("body {i}"),
            message: format!("{what} {v:?} is not finite"),
        })
    }
}

fn setup_error(message: String) -> Error {
    Error::Physics {
        context: "N-body setup".into(),
        message,
    }
}

/// The bodies of a simulation: a star and planets, finite states, no planet on the star.
fn validate_bodies(masses_msun: &[f64], pos_au: &[Vec3], vel_au_yr: &[Vec3]) -> Result<()> {
    let n = masses_msun.len();
    if n < 2 {
        return Err(setup_error(format!(
            "need a star and at least one planet, got {n} bodies"
        )));
    }
    if pos_au.len() != n || vel_au_yr.len() != n {
        return Err(setup_error(format!(
            "{n} masses but {} positions and {} velocities",
            pos_au.len(),
            vel_au_yr.len()
        )));
    }
    if !(masses_msun[0] > 0.0 && masses_msun[0].is_finite()) {
        return Err(setup_error(format!(
            "star mass_msun = {} must be finite and > 0",
            masses_msun[0]
        )));
    }
    for (i, &m) in masses_msun.iter().enumerate().skip(1) {
        if !(m >= 0.0 && m.is_finite()) {
            return Err(setup_error(format!(
                "body {i}: mass_msun = {m} must be finite and >= 0"
            )));
        }
    }
    for i in 0..n {
        check_vec(&pos_au[i], "position (au)", i)?;
        check_vec(&vel_au_yr[i], "velocity (au/yr)", i)?;
    }
    for i in 1..n {
        if pos_au[i] == pos_au[0] {
            return Err(setup_error(format!("body {i} sits on the star")));
        }
    }
    Ok(())
}

/// The options of a run of `n` bodies (star included).
fn validate_options(opts: &WhOptions, n: usize) -> Result<()> {
    validate_dt(opts.dt_yr)?;
    if let Some(max) = opts.map.max_planets() {
        if n - 1 > max {
            return Err(setup_error(format!(
                "the \"{}\" map holds at most {max} planets, got {}",
                opts.map.as_str(),
                n - 1
            )));
        }
    }
    if !opts.gr.is_empty() && opts.gr.len() != n - 1 {
        return Err(setup_error(format!(
            "gr has {} flags; need none or one per planet ({})",
            opts.gr.len(),
            n - 1
        )));
    }
    if !(opts.encounter_hill_factor >= 0.0 && opts.encounter_hill_factor.is_finite()) {
        return Err(setup_error(format!(
            "encounter_hill_factor = {} must be finite and >= 0",
            opts.encounter_hill_factor
        )));
    }
    if opts.check_interval_steps == 0 {
        return Err(setup_error("check_interval_steps must be >= 1".into()));
    }
    Ok(())
}

/// The map type of `map` for the bodies `b` (already in the map's coordinates).
fn build_map(map: NbodyMap, b: &Bodies) -> Map {
    match map {
        NbodyMap::Jacobi { corrector } => Map::Jacobi(Jacobi::new(b, corrector)),
        NbodyMap::JacobiLanes { corrector } => Map::JacobiLanes(JacobiLanes::new(b, corrector)),
        NbodyMap::Democratic => Map::Democratic(Democratic::new(b)),
        NbodyMap::DemocraticLanes => Map::DemocraticLanes(DemocraticLanes::new(b)),
    }
}

/// `((m_i + m_j) / (3 m_0))^(1/3)` for the planet pairs `i < j`, row-major n x n (0 elsewhere).
fn hill_masses(masses_msun: &[f64]) -> Vec<f64> {
    let n = masses_msun.len();
    (0..n * n)
        .map(|ij| {
            let (i, j) = (ij / n, ij % n);
            if i >= 1 && j > i {
                // R_H = this factor x (a_i + a_j) / 2 (diagnostics::mutual_hill_radius).
                mutual_hill_radius(masses_msun[0], masses_msun[i], masses_msun[j], 1.0, 1.0)
            } else {
                0.0
            }
        })
        .collect()
}

impl Simulation {
    /// A simulation from barycentric (or any inertial) positions (au) and velocities (au/yr);
    /// index 0 is the star. Masses: star > 0, planets >= 0 (test particles allowed).
    pub fn from_barycentric(
        masses_msun: &[f64],
        pos_au: &[Vec3],
        vel_au_yr: &[Vec3],
        opts: WhOptions,
    ) -> Result<Self> {
        validate_bodies(masses_msun, pos_au, vel_au_yr)?;
        let n = masses_msun.len();
        let tides = TidalPairs::new(masses_msun, &opts.tides)?;
        // A tidal run goes on the scalar kernels (crate::nbody::tides), whose limits apply.
        let map_kind = if tides.is_some() {
            opts.map.scalar()
        } else {
            opts.map
        };
        validate_options(
            &WhOptions {
                map: map_kind,
                ..opts.clone()
            },
            n,
        )?;
        let gr_flags = if opts.gr.is_empty() {
            vec![false; n - 1]
        } else {
            opts.gr.clone()
        };
        let coordinates = opts.map.coordinates();
        let mut bodies = Bodies::new(masses_msun, pos_au, vel_au_yr, coordinates, &gr_flags);
        bodies.tides = tides;
        let mut sim = Simulation {
            map: build_map(map_kind, &bodies),
            bodies,
            gr_flags,
            map_kind,
            corrector_order: opts.map.corrector_order(),
            pos: vec![[0.0; 3]; n],
            vel: vec![[0.0; 3]; n],
            hill_mass: hill_masses(masses_msun),
            a_scratch: vec![0.0; n],
            hill_factor: opts.encounter_hill_factor,
            check_interval: opts.check_interval_steps,
            steps_since_check: 0,
            dt: opts.dt_yr,
            t_base: 0.0,
            n_steps: 0,
            synchronized: true,
            names: Vec::new(),
        };
        sim.check().map_err(|e| match e {
            Error::Stopped { reason, .. } => setup_error(format!("initial state: {reason}")),
            other => other,
        })?;
        Ok(sim)
    }

    /// A simulation from osculating elements (REBOUND style: Jacobi elements by default),
    /// the barycentre at rest at the origin. `planets` = (mass in Msun, elements), innermost
    /// first.
    pub fn from_elements(
        star_mass_msun: f64,
        planets: &[(f64, Elements)],
        frame: ElementFrame,
        opts: WhOptions,
    ) -> Result<Self> {
        let n = planets.len() + 1;
        let mut masses = Vec::with_capacity(n);
        masses.push(star_mass_msun);
        for (i, (m, el)) in planets.iter().enumerate() {
            let bad = |what: String| Error::Physics {
                context: format!("planet {} (body {})", i + 1, i + 1),
                message: what,
            };
            if !(el.a_au > 0.0 && el.a_au.is_finite()) {
                return Err(bad(format!("a_au = {} must be finite and > 0", el.a_au)));
            }
            if !(el.e >= 0.0 && el.e < 1.0) {
                return Err(bad(format!("e = {} must be in [0, 1)", el.e)));
            }
            if ![el.inc, el.longa, el.varpi, el.mean_anomaly]
                .iter()
                .all(|a| a.is_finite())
            {
                return Err(bad("angles must be finite".into()));
            }
            masses.push(*m);
        }
        if !(star_mass_msun > 0.0 && star_mass_msun.is_finite()) {
            return Err(Error::Physics {
                context: "N-body setup".into(),
                message: format!("star mass_msun = {star_mass_msun} must be finite and > 0"),
            });
        }
        let mut pos = vec![[0.0; 3]; n];
        let mut vel = vec![[0.0; 3]; n];
        match frame {
            ElementFrame::Jacobi => {
                let eta = interior_masses(&masses);
                let mut xj = vec![[0.0; 3]; n];
                let mut vj = vec![[0.0; 3]; n];
                for (i, (_, el)) in planets.iter().enumerate() {
                    let (r, v) = to_state(G_AU3_MSUN_YR2 * eta[i + 1], el);
                    xj[i + 1] = r;
                    vj[i + 1] = v;
                }
                jacobi_to_inertial(&masses, &xj, &mut pos);
                jacobi_to_inertial(&masses, &vj, &mut vel);
            }
            ElementFrame::Heliocentric => {
                let mut hp = vec![[0.0; 3]; n];
                let mut hv = vec![[0.0; 3]; n];
                for (i, (m, el)) in planets.iter().enumerate() {
                    let (r, v) = to_state(G_AU3_MSUN_YR2 * (star_mass_msun + m), el);
                    hp[i + 1] = r;
                    hv[i + 1] = v;
                }
                heliocentric_to_barycentric(&masses, &hp, &hv, &mut pos, &mut vel);
            }
        }
        Simulation::from_barycentric(&masses, &pos, &vel, opts)
    }

    /// Names used in messages (one per body, star first).
    pub fn set_names<S: AsRef<str>>(&mut self, names: &[S]) -> Result<()> {
        if names.len() != self.bodies.masses.len() {
            return Err(Error::Physics {
                context: "N-body names".into(),
                message: format!(
                    "{} names for {} bodies",
                    names.len(),
                    self.bodies.masses.len()
                ),
            });
        }
        self.names = names.iter().map(|s| s.as_ref().to_string()).collect();
        Ok(())
    }

    fn body(&self, i: usize) -> String {
        match self.names.get(i) {
            Some(n) => format!("body {i} ({n})"),
            None => format!("body {i}"),
        }
    }

    /// Number of bodies including the star.
    pub fn n_bodies(&self) -> usize {
        self.bodies.masses.len()
    }

    /// Masses, Msun (index 0 = star).
    pub fn masses_msun(&self) -> &[f64] {
        &self.bodies.masses
    }

    /// GR flags per planet.
    pub fn gr_flags(&self) -> &[bool] {
        &self.gr_flags
    }

    /// Time step, yr.
    pub fn dt_yr(&self) -> f64 {
        self.dt
    }

    /// The map run: the one asked for, except that a run with tides runs a lane map on its
    /// scalar kernels ([`NbodyMap::scalar`]).
    pub fn map(&self) -> NbodyMap {
        self.map_kind
    }

    /// Whether any star-planet pair feels a tide ([`WhOptions::tides`]).
    pub fn has_tides(&self) -> bool {
        self.bodies.tides.is_some()
    }

    /// Corrector order in use.
    pub fn corrector_order(&self) -> u32 {
        self.corrector_order
    }

    /// Time of the state (after completing the pending half drift), yr.
    pub fn t_yr(&self) -> f64 {
        self.t_base + self.n_steps as f64 * self.dt
    }

    /// True when the stored state is synchronised (no pending half drift, corrector undone).
    pub fn is_synchronized(&self) -> bool {
        self.synchronized
    }

    /// Changes the time step (synchronising first). Negative integrates into the past.
    pub fn set_dt_yr(&mut self, dt_yr: f64) -> Result<()> {
        validate_dt(dt_yr)?;
        self.synchronize();
        self.t_base = self.t_yr();
        self.n_steps = 0;
        self.dt = dt_yr;
        Ok(())
    }

    // ------------------------------------------------------------------ the lazy steps

    /// One step of the map, leaving the state lazy (a lane map may keep it on its lanes).
    #[inline]
    fn advance(&mut self) {
        let first = self.synchronized;
        self.map.step(&mut self.bodies, self.dt, first);
        self.synchronized = false;
        self.n_steps += 1;
    }

    /// One (lazy) step of length [`Simulation::dt_yr`]: a half drift (after the corrector)
    /// if the state was synchronised, else a full drift, then the kick. Does not allocate.
    /// Problems found (encounters, solver failures) are reported by [`Simulation::check`]
    /// and [`Simulation::integrate_to`].
    pub fn step(&mut self) {
        self.advance();
        self.map.pull(&mut self.bodies);
    }

    /// Completes the pending half drift and undoes the corrector in place (no-op when
    /// already synchronised). The next [`Simulation::step`] re-applies the corrector.
    pub fn synchronize(&mut self) {
        if self.synchronized {
            return;
        }
        self.map.pull(&mut self.bodies);
        self.map.invalidate();
        self.map.synchronize(&mut self.bodies, self.dt);
        self.synchronized = true;
    }

    /// Steps up to the last step not after `t_yr` (within 1e-9 of a step; in the direction
    /// of dt), checking for close encounters after every step and for unbound orbits and
    /// non-finite values every `check_interval_steps`. Does not synchronise. On a problem
    /// returns [`Error::Stopped`] (encounter, unbound) or [`Error::Integration`] (non-finite,
    /// solver failure) and leaves the simulation at the time of detection.
    pub fn integrate_to(&mut self, t_yr: f64) -> Result<()> {
        if !t_yr.is_finite() {
            return Err(Error::Integration {
                t_yr: self.t_yr(),
                message: format!("target time t_yr = {t_yr} is not finite"),
            });
        }
        let k = (t_yr - self.t_yr()) / self.dt;
        if k < -1e-9 {
            return Err(Error::Integration {
                t_yr: self.t_yr(),
                message: format!(
                    "target time {t_yr} yr lies behind the current time {} yr for dt_yr = {} (change the sign of dt to go the other way)",
                    self.t_yr(),
                    self.dt
                ),
            });
        }
        let n = (k + 1e-9).floor().max(0.0) as u64;
        for _ in 0..n {
            self.advance();
            if self.bodies.encounter.is_some() || self.bodies.kepler_failure.is_some() {
                return self.check();
            }
            self.steps_since_check += 1;
            if self.steps_since_check >= self.check_interval {
                self.check()?;
            }
        }
        self.map.pull(&mut self.bodies);
        Ok(())
    }

    // ------------------------------------------------------------------ checks

    /// Reports pending problems (close encounter found by a kick, Kepler solver failure,
    /// non-finite state, unbound orbit) and refreshes the encounter thresholds. Called by
    /// [`Simulation::integrate_to`]; call it yourself when driving [`Simulation::step`].
    pub fn check(&mut self) -> Result<()> {
        self.steps_since_check = 0;
        if !self.lanes_are_sound() {
            self.map.pull(&mut self.bodies);
            self.check_failures()?;
            self.check_tidal_contact()?;
            self.check_encounter()?;
            self.check_bound_orbits()?;
        }
        self.refresh_thresholds();
        // The lanes reload them before the next step.
        self.map.thresholds_changed();
        Ok(())
    }

    /// The check on a lane map's resident state (`WhMap::lane_check`: the same bound-orbit
    /// test and semi-major axes into `a_scratch`, bit for bit, without storing the state
    /// back): true when nothing is pending and every planet is finite and bound; false
    /// otherwise, and the full check runs and reports.
    fn lanes_are_sound(&mut self) -> bool {
        let b = &self.bodies;
        if b.encounter.is_some() || b.kepler_failure.is_some() || b.tides.is_some() {
            return false;
        }
        self.map.lane_check(&mut self.a_scratch) == Some(true)
    }

    /// A Kepler solver failure or a non-finite state.
    fn check_failures(&self) -> Result<()> {
        let t = self.t_yr();
        let b = &self.bodies;
        if let Some(i) = b.kepler_failure {
            return Err(Error::Integration {
                t_yr: t,
                message: format!("Kepler drift of {} failed (non-finite state)", self.body(i)),
            });
        }
        for i in 0..b.n() {
            if !(b.x[i].iter().chain(b.v[i].iter()).all(|c| c.is_finite())) {
                return Err(Error::Integration {
                    t_yr: t,
                    message: format!("state of {} is not finite", self.body(i)),
                });
            }
        }
        Ok(())
    }

    /// A tidal planet closer to the star than the sum of the radii given (the tide's model
    /// does not hold there: [`super::tides`]).
    fn check_tidal_contact(&mut self) -> Result<()> {
        let Some(t) = &self.bodies.tides else {
            return Ok(());
        };
        self.bodies.positions_to_inertial(&mut self.pos);
        let Some((i, r, contact)) = t.contact(&self.pos) else {
            return Ok(());
        };
        Err(Error::Stopped {
            t_yr: self.t_yr(),
            reason: StopReason::TidalContact {
                body: self.body(i),
                separation_au: r,
                contact_au: contact,
            },
        })
    }

    /// The close encounter found by a kick, if any.
    fn check_encounter(&self) -> Result<()> {
        let Some((i, j, r2)) = self.bodies.encounter else {
            return Ok(());
        };
        let thr = self.bodies.thr2[i * self.bodies.n() + j].sqrt();
        Err(Error::Stopped {
            t_yr: self.t_yr(),
            reason: StopReason::CloseEncounter {
                a: self.body(i),
                b: self.body(j),
                separation_au: r2.sqrt(),
                hill_factor: self.hill_factor,
                threshold_au: thr,
            },
        })
    }

    /// Unbound orbits (Jacobi orbits about `G eta_i`, or heliocentric orbits about
    /// `G (m_0 + m_i)`), and the semi-major axes of the bound ones for the Hill radii (no
    /// allocation).
    fn check_bound_orbits(&mut self) -> Result<()> {
        let b = &self.bodies;
        let (frame, vstar) = match b.coordinates {
            Coordinates::Jacobi => ("Jacobi", [0.0; 3]),
            Coordinates::DemocraticHeliocentric => {
                // Heliocentric velocity u_i - u_0 with u_0 = V - sum m_i u_i / m_0.
                let p = b.planet_momentum();
                (
                    "heliocentric",
                    [
                        -p[0] / b.masses[0],
                        -p[1] / b.masses[0],
                        -p[2] / b.masses[0],
                    ],
                )
            }
        };
        for i in 1..b.n() {
            let (xi, mu) = match b.coordinates {
                Coordinates::Jacobi => (b.x[i], b.mu_kep[i]),
                Coordinates::DemocraticHeliocentric => (b.x[i], b.gm[0] + b.gm[i]),
            };
            let vi = [
                b.v[i][0] - vstar[0],
                b.v[i][1] - vstar[1],
                b.v[i][2] - vstar[2],
            ];
            let r = crate::elements::norm(xi);
            let v2 = crate::elements::dot(vi, vi);
            let energy = 0.5 * v2 - mu / r;
            if energy.is_nan() || energy >= 0.0 {
                let h = crate::elements::cross(xi, vi);
                let h2 = crate::elements::dot(h, h);
                let e = (1.0 + 2.0 * energy * h2 / (mu * mu)).max(0.0).sqrt();
                return Err(Error::Stopped {
                    t_yr: self.t_yr(),
                    reason: StopReason::Unbound {
                        body: self.body(i),
                        frame,
                        e,
                        r_au: r,
                    },
                });
            }
            self.a_scratch[i] = -0.5 * mu / energy;
        }
        Ok(())
    }

    /// The encounter thresholds `(factor R_H,ij)^2` from the semi-major axes of the last
    /// check.
    fn refresh_thresholds(&mut self) {
        let n = self.bodies.n();
        let a = &self.a_scratch[..n];
        // Row by row, without an index check per pair (it runs at every check).
        for i in 1..n {
            let hill = &self.hill_mass[i * n + i + 1..(i + 1) * n];
            let thr2 = &mut self.bodies.thr2[i * n + i + 1..(i + 1) * n];
            for ((t, &m), &aj) in thr2.iter_mut().zip(hill).zip(&a[i + 1..]) {
                let rh = self.hill_factor * m * 0.5 * (a[i] + aj);
                *t = rh * rh;
            }
        }
    }

    // ------------------------------------------------------------------ outputs

    /// The synchronised state at [`Simulation::t_yr`] (correctors applied), computed on a
    /// copy: the lazy state and the sequence of steps are not disturbed.
    pub fn synchronized(&self) -> State {
        let mut c = self.clone();
        c.synchronize();
        c.inertial_state()
    }

    /// Inertial state of the stored coordinates (synchronised or not).
    fn inertial_state(&self) -> State {
        let n = self.bodies.n();
        let mut pos = vec![[0.0; 3]; n];
        let mut vel = vec![[0.0; 3]; n];
        self.bodies.to_inertial(&mut pos, &mut vel);
        State {
            t_yr: self.t_yr(),
            masses_msun: self.bodies.masses.clone(),
            pos_au: pos,
            vel_au_yr: vel,
        }
    }

    /// Total energy (Msun au^2/yr^2) of the synchronised state, GR potential and the
    /// conservative tidal potential ([`super::tides`]) included.
    pub fn energy(&self) -> f64 {
        let s = self.synchronized();
        match &self.bodies.tides {
            None => s.energy(&self.gr_flags),
            Some(t) => s.energy(&self.gr_flags) + t.potential_energy(&s.pos_au),
        }
    }

    /// Total angular momentum (Msun au^2/yr) of the synchronised state.
    pub fn angular_momentum(&self) -> Vec3 {
        self.synchronized().angular_momentum()
    }

    /// Heliocentric osculating elements of the synchronised state.
    pub fn heliocentric_elements(&self) -> Result<Vec<Elements>> {
        self.synchronized().heliocentric_elements()
    }

    /// Jacobi osculating elements of the synchronised state.
    pub fn jacobi_elements(&self) -> Result<Vec<Elements>> {
        self.synchronized().jacobi_elements()
    }

    /// Inertial positions (au) and velocities (au/yr) of the stored, possibly unsynchronised
    /// state, without allocating: cheap enough to call every step (used to average orbits
    /// over short periods; off by half a drift and the corrector, which are periodic terms
    /// of the step size that such averages remove).
    pub fn raw_state(&mut self) -> (&[Vec3], &[Vec3]) {
        self.map.pull(&mut self.bodies);
        self.bodies.to_inertial(&mut self.pos, &mut self.vel);
        (&self.pos, &self.vel)
    }

    /// Heliocentric positions (au) and velocities (au/yr) of the planets of the stored,
    /// possibly unsynchronised state (`r[i - 1]`, `v[i - 1]` for body `i`), without
    /// allocating: what [`Simulation::raw_state`] gives less the star's, computed directly
    /// (Jacobi: [`super::coords::jacobi_to_heliocentric`]; no barycentre, no division). For
    /// the orbit filter, every step.
    pub fn raw_heliocentric(&mut self, r: &mut [Vec3], v: &mut [Vec3]) {
        self.map.pull(&mut self.bodies);
        self.bodies.to_heliocentric(r, v);
    }

    /// Inertial positions (au) of the stored, possibly unsynchronised state: cheap, for
    /// monitoring only (off by half a drift and the corrector).
    pub fn raw_positions(&mut self) -> &[Vec3] {
        self.map.pull(&mut self.bodies);
        self.bodies.positions_to_inertial(&mut self.pos);
        &self.pos
    }
}

fn validate_dt(dt_yr: f64) -> Result<()> {
    if dt_yr.is_finite() && dt_yr != 0.0 {
        Ok(())
    } else {
        Err(Error::Physics {
            context: "WhOptions.dt_yr".into(),
            message: format!("dt_yr = {dt_yr} must be finite and non-zero"),
        })
    }
}
