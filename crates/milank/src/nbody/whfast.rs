//! The Wisdom-Holman map (WHFast class) with symplectic correctors, lazy synchronisation and
//! a GR potential: the N-body integrator whose orbits drive the obliquity solver.
//!
//! # When to use it
//! Long (1e3-1e9 yr) integrations of planetary systems that stay hierarchical and
//! well-separated (no close encounters, no orbit crossing), where a secular model's
//! truncation (Laplace-Lagrange, 4th order) is in doubt: near resonances, for large e or i,
//! or to validate the secular models. It is not for close encounters (the run stops, see
//! [`WhOptions::encounter_hill_factor`]) nor for e -> 1.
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
//! `eta_i = m_0 + ... + m_i`, see [`super::coords`]) the Hamiltonian splits into
//!
//! ```text
//! H_K = sum_i [ m'_i v'_i^2 / 2 - G m_i eta_{i-1} / r'_i ]   (m'_i = m_i eta_{i-1} / eta_i)
//! H_I = sum_{i>=2} G m_i eta_{i-1} / r'_i - sum_{i<j, (i,j) != (0,1)} G m_i m_j / r_ij
//!       + sum_i U_GR,i                                         (GR, super::gr)
//! ```
//!
//! `H_K` is a sum of Kepler problems with `mu_i = G eta_i`, solved exactly by
//! [`super::kepler::kepler_drift`] (drift D). `H_I` depends on positions only (kick K):
//! `dv'_i = dt [ J(a)_i + [i>=2] G eta_i r'_i / r'_i^3 ]` where `a` are the inertial
//! accelerations from the pair forces (without the star-planet-1 pair, which cancels exactly
//! against the i = 1 Jacobi term) and the GR forces, and `J` is the Jacobi transform. One
//! step is the symmetric map `D(dt/2) K(dt) D(dt/2)` (second order, symplectic,
//! time-reversible; `M(-dt) = M(dt)^-1`).
//!
//! *Lazy synchronisation*: consecutive half drifts are combined, so a step between outputs
//! costs one drift (N Kepler solves) and one kick (N(N-1)/2 pairs). The stored state is then
//! "half a drift short" of the time [`Simulation::t_yr`]; [`Simulation::synchronized`]
//! completes it on a copy, so outputs do not disturb the sequence of steps.
//!
//! *Symplectic correctors* (Wisdom, Holman & Touma 1996, Fields Inst. Commun. 10, 217;
//! Wisdom 2006, AJ 131, 2294; Rein, Tamayo & Brown 2019, MNRAS 489, 4632): the map is
//! conjugate, `M = C^-1 exp(dt H~) C`, to the flow of a Hamiltonian `H~` that differs from H
//! by `O(eps^2 dt^2)` only. Applying `C` once at the start and `C^-1` at every output
//! removes the `O(eps dt^2)` error up to `O(eps dt^p)`, p = 3, 5, 7, 11, 17. `C` is a product
//! of `Z(a, b) = D(a) K(-b) D(-2a) K(b) D(a)` with `a = k alpha dt`, `alpha = sqrt(7/40)`
//! and the coefficients `b` of Wisdom et al. 1996 (orders 3-7), Wisdom 2006 (order 11) and
//! Rein, Tamayo & Brown 2019 (order 17), in the order used by REBOUND's WHFast (the literature
//! values are reproduced in [`CORRECTOR_B_3`] etc.). Correctors need Jacobi coordinates ([`NbodyMap`] allows no other pairing). The
//! approximate corrector is not exactly even in dt, so reversing a corrected run returns
//! to the start only to the corrector's truncation error (the uncorrected map is exact).
//!
//! *Democratic heliocentric* (Duncan, Levison & Lee 1998): `H = H_K + H_I + H_J` with Kepler
//! problems about the star (`mu = G m_0`), planet-planet interactions only in `H_I`, and the
//! "jump" `H_J = |sum p_i|^2 / (2 m_0)`; step `D(dt/2) J(dt/2) K(dt) J(dt/2) D(dt/2)`.
//!
//! *Kernels*: the default map ([`NbodyMap::JacobiLanes`]) runs the Jacobi map above with its
//! Kepler drifts and the kick's star, GR and Jacobi terms ([`super::jacobi_lanes`]) on SIMD
//! lanes (groups of eight planets, any number of groups) and, for at most eight planets, the
//! kick's planet-pair forces ([`super::lanes`]) too; the transforms and the corrector's
//! bookkeeping stay here. [`NbodyMap::Jacobi`] is the same map on scalar kernels, its oracle in the tests.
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

// Literature digits of the corrector coefficients are kept as published; index loops over
// the three components of a vector read best in the numeric kernels.
#![allow(clippy::excessive_precision, clippy::needless_range_loop)]

use crate::constants::G_AU3_MSUN_YR2;
use crate::elements::{from_state, to_state, Elements, Vec3};
use crate::error::{Error, Result, StopReason};

use super::coords::{
    democratic_to_inertial, democratic_to_inertial_pos, heliocentric_to_barycentric,
    inertial_to_democratic, inertial_to_jacobi, interior_masses, jacobi_to_heliocentric,
    jacobi_to_inertial, jacobi_weights, Coordinates,
};
use super::diagnostics::{angular_momentum, mutual_hill_radius, total_energy};
use super::gr::gr_acc_prefactor;
use super::jacobi_lanes::JacobiKickLanes;
use super::kepler::kepler_drift;
use super::lanes::{Lanes8, LANES};

/// `alpha = sqrt(7/40)`: the corrector drifts are multiples `k alpha dt` (Wisdom et al. 1996).
pub const CORRECTOR_ALPHA: f64 =
    0.418_330_013_267_037_773_989_086_012_892_593_744_696_407_684_649_34;
/// Third-order corrector coefficient (Wisdom, Holman & Touma 1996).
pub const CORRECTOR_B_3: [f64; 1] =
    [-0.024_900_596_027_799_867_499_350_357_910_273_437_184_309_981_229_127];
/// Fifth-order corrector coefficients (Wisdom, Holman & Touma 1996).
pub const CORRECTOR_B_5: [f64; 2] = [
    -0.008_300_198_675_933_289_166_450_119_303_424_479_061_436_660_409_709_0,
    0.041_500_993_379_666_445_832_250_596_517_122_395_307_183_302_048_545,
];
/// Seventh-order corrector coefficients (Wisdom, Holman & Touma 1996).
pub const CORRECTOR_B_7: [f64; 3] = [
    0.002_492_681_142_692_210_577_903_059_395_277_696_445_053_900_858_221_9,
    -0.018_270_923_246_702_131_478_062_356_884_535_264_841_652_263_842_597,
    0.053_964_399_093_127_498_721_765_893_493_510_877_532_452_806_339_655,
];
/// Eleventh-order corrector coefficients (Wisdom 2006; Rein & Tamayo 2015, Table 1).
pub const CORRECTOR_B_11: [f64; 5] = [
    0.000_203_615_796_478_546_513_016_328_187_746_337_164_736_965_374_368_47,
    -0.002_348_721_529_229_535_418_830_732_885_105_548_987_625_509_741_975_4,
    0.012_309_078_592_019_946_317_544_564_763_237_909_911_330_686_448_336,
    -0.038_121_613_681_288_650_508_647_613_260_247_372_125_243_616_270_670,
    0.072_593_394_748_842_738_674_253_180_742_744_961_827_622_366_521_517,
];
/// Seventeenth-order corrector coefficients (Rein, Tamayo & Brown 2019).
pub const CORRECTOR_B_17: [f64; 8] = [
    -0.000_004_334_741_547_337_358_019_065_022_349_812_494_489_678_984_143_224_1,
    0.000_076_436_355_227_935_738_363_241_846_979_413_475_106_795_392_377_415,
    -0.000_635_999_830_758_176_589_831_668_816_250_785_458_641_408_485_602_59,
    0.003_313_257_706_938_065_565_549_019_683_345_199_408_006_680_161_145_9,
    -0.012_071_760_822_342_291_062_449_751_726_959_664_253_913_904_872_527,
    0.032_422_198_864_713_580_293_681_523_029_577_130_832_258_806_467_604,
    -0.065_192_863_576_377_893_658_290_760_803_725_762_027_864_651_086_787,
    0.093_056_103_771_425_958_591_541_059_067_553_547_100_903_397_724_386,
];

/// The symplectic corrector of the Jacobi map: its order p removes the `O(eps dt^2)` error
/// up to `O(eps dt^p)` (Wisdom et al. 1996; Wisdom 2006; Rein, Tamayo & Brown 2019).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Corrector {
    /// No corrector.
    None,
    /// Third order.
    Order3,
    /// Fifth order.
    Order5,
    /// Seventh order.
    Order7,
    /// Eleventh order (default: energy error ~1e-11 for the Sun + 8 planets at dt = 8 d).
    #[default]
    Order11,
    /// Seventeenth order.
    Order17,
}

impl Corrector {
    /// The order p (0 for none).
    pub fn order(self) -> u32 {
        match self {
            Corrector::None => 0,
            Corrector::Order3 => 3,
            Corrector::Order5 => 5,
            Corrector::Order7 => 7,
            Corrector::Order11 => 11,
            Corrector::Order17 => 17,
        }
    }

    /// The corrector of order `p` (0, 3, 5, 7, 11 or 17).
    pub fn of_order(p: u32) -> Option<Corrector> {
        [
            Corrector::None,
            Corrector::Order3,
            Corrector::Order5,
            Corrector::Order7,
            Corrector::Order11,
            Corrector::Order17,
        ]
        .into_iter()
        .find(|c| c.order() == p)
    }
}

/// The Wisdom-Holman map of a run: every valid combination of coordinates, corrector and
/// kernels, and no invalid one (correctors need Jacobi coordinates; the SIMD lanes run the
/// democratic map). `[run] nbody_map` in a case file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NbodyMap {
    /// Jacobi coordinates (Wisdom & Holman 1991) with a symplectic corrector
    /// (`"jacobi"`: corrector 11, energy error ~1e-11 for the Sun + 8 planets at 8 d).
    Jacobi {
        /// The corrector.
        corrector: Corrector,
    },
    /// Democratic heliocentric coordinates (Duncan, Levison & Lee 1998), no corrector
    /// (`"democratic"`: energy error ~1e-7 for the Sun + 8 planets at 8 d).
    Democratic,
    /// The democratic map on SIMD lanes, one planet per lane, at most [`LANES`] planets
    /// ([`super::lanes`]; `"democratic_lanes"`): the same orbits as `Democratic` to rounding.
    DemocraticLanes,
    /// The Jacobi map with its corrector, its Kepler drifts and the kick's star terms on SIMD
    /// lanes (groups of [`LANES`] planets, any number of groups) and, for at most [`LANES`]
    /// planets, its planet-pair forces too (`"jacobi_lanes"` in a case). The same orbits as
    /// `Jacobi` (the scalar kernels) to rounding.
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

/// The sequence of `Z(a, b)` stages of the corrector `C` of a given order, as
/// `(a / dt, b / dt)`; the inverse `C^-1` is the same sequence with `b -> -b`.
fn corrector_stages(order: u32) -> Vec<(f64, f64)> {
    let b: &[f64] = match order {
        3 => {
            let b = CORRECTOR_B_3[0];
            return vec![(CORRECTOR_ALPHA, -b), (-CORRECTOR_ALPHA, b)];
        }
        5 => &CORRECTOR_B_5,
        7 => &CORRECTOR_B_7,
        11 => &CORRECTOR_B_11,
        17 => &CORRECTOR_B_17,
        _ => return Vec::new(),
    };
    let m = b.len();
    let mut st = Vec::with_capacity(2 * m);
    for (j, &bj) in b.iter().enumerate() {
        st.push((-((m - j) as f64) * CORRECTOR_ALPHA, -bj));
    }
    for (j, &bj) in b.iter().enumerate().rev() {
        st.push((((m - j) as f64) * CORRECTOR_ALPHA, bj));
    }
    st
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
        }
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
    masses: Vec<f64>,
    /// `G m_i`.
    gm: Vec<f64>,
    /// Interior masses `eta_i`.
    eta: Vec<f64>,
    /// `m_i / eta_i` ([`super::coords::jacobi_weights`]).
    jacobi_w: Vec<f64>,
    /// Kepler parameter per slot (slot 0 unused).
    mu_kep: Vec<f64>,
    /// GR flags per planet, and the acceleration prefactor per slot (0 = off).
    gr_flags: Vec<bool>,
    gr_k: Vec<f64>,
    coordinates: Coordinates,
    corrector_order: u32,
    corrector: Vec<(f64, f64)>,
    /// Canonical coordinates (Jacobi or democratic heliocentric); slot 0 = barycentre.
    x: Vec<Vec3>,
    v: Vec<Vec3>,
    /// Scratch: inertial positions and accelerations, Jacobi accelerations.
    pos: Vec<Vec3>,
    vel: Vec<Vec3>,
    acc: Vec<Vec3>,
    accj: Vec<Vec3>,
    /// `(factor R_H,ij)^2` for planet pairs, row-major n x n (0 = no test).
    thr2: Vec<f64>,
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
    /// Closest pair found below the threshold by a kick: (i, j, separation^2 au^2).
    encounter: Option<(usize, usize, f64)>,
    /// First body whose Kepler drift failed.
    kepler_failure: Option<usize>,
    names: Vec<String>,
    /// The Jacobi kick's star terms on lanes ([`NbodyMap::JacobiLanes`]).
    jacobi_kick: Option<JacobiKickLanes>,
    /// The SIMD lanes ([`NbodyMap::DemocraticLanes`]).
    lanes: Option<Box<Lanes8>>,
    /// Drift-only lane groups of [`LANES`] planets ([`NbodyMap::JacobiLanes`]): group `g`
    /// holds planets `g LANES + 1 ..`; `x`, `v` stay the state (loaded and stored per drift).
    drift_groups: Vec<Lanes8>,
    /// The lanes hold a newer state than `x`, `v` (planets 1..): copy back before reading.
    aos_stale: bool,
    /// `x`, `v` (or the thresholds) changed outside the lanes: reload before the next step.
    lanes_stale: bool,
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

impl Simulation {
    /// A simulation from barycentric (or any inertial) positions (au) and velocities (au/yr);
    /// index 0 is the star. Masses: star > 0, planets >= 0 (test particles allowed).
    pub fn from_barycentric(
        masses_msun: &[f64],
        pos_au: &[Vec3],
        vel_au_yr: &[Vec3],
        opts: WhOptions,
    ) -> Result<Self> {
        let n = masses_msun.len();
        let ctx = |m: String| Error::Physics {
            context: "N-body setup".into(),
            message: m,
        };
        if n < 2 {
            return Err(ctx(format!(
                "need a star and at least one planet, got {n} bodies"
            )));
        }
        if pos_au.len() != n || vel_au_yr.len() != n {
            return Err(ctx(format!(
                "{n} masses but {} positions and {} velocities",
                pos_au.len(),
                vel_au_yr.len()
            )));
        }
        if !(masses_msun[0] > 0.0 && masses_msun[0].is_finite()) {
            return Err(ctx(format!(
                "star mass_msun = {} must be finite and > 0",
                masses_msun[0]
            )));
        }
        for (i, &m) in masses_msun.iter().enumerate().skip(1) {
            if !(m >= 0.0 && m.is_finite()) {
                return Err(ctx(format!(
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
                return Err(ctx(format!("body {i} sits on the star")));
            }
        }
        validate_dt(opts.dt_yr)?;
        if let Some(max) = opts.map.max_planets() {
            if n - 1 > max {
                return Err(ctx(format!(
                    "the \"{}\" map holds at most {max} planets, got {}",
                    opts.map.as_str(),
                    n - 1
                )));
            }
        }
        if !opts.gr.is_empty() && opts.gr.len() != n - 1 {
            return Err(ctx(format!(
                "gr has {} flags; need none or one per planet ({})",
                opts.gr.len(),
                n - 1
            )));
        }
        if !(opts.encounter_hill_factor >= 0.0 && opts.encounter_hill_factor.is_finite()) {
            return Err(ctx(format!(
                "encounter_hill_factor = {} must be finite and >= 0",
                opts.encounter_hill_factor
            )));
        }
        if opts.check_interval_steps == 0 {
            return Err(ctx("check_interval_steps must be >= 1".into()));
        }

        let masses = masses_msun.to_vec();
        let eta = interior_masses(&masses);
        let gm: Vec<f64> = masses.iter().map(|m| G_AU3_MSUN_YR2 * m).collect();
        let mu_kep: Vec<f64> = match opts.map.coordinates() {
            Coordinates::Jacobi => eta.iter().map(|e| G_AU3_MSUN_YR2 * e).collect(),
            Coordinates::DemocraticHeliocentric => vec![gm[0]; n],
        };
        let gr_flags = if opts.gr.is_empty() {
            vec![false; n - 1]
        } else {
            opts.gr.clone()
        };
        let mut gr_k = vec![0.0; n];
        for i in 1..n {
            if gr_flags[i - 1] {
                gr_k[i] = gr_acc_prefactor(gm[0]);
            }
        }
        let mut x = vec![[0.0; 3]; n];
        let mut v = vec![[0.0; 3]; n];
        match opts.map.coordinates() {
            Coordinates::Jacobi => {
                inertial_to_jacobi(&masses, pos_au, &mut x);
                inertial_to_jacobi(&masses, vel_au_yr, &mut v);
            }
            Coordinates::DemocraticHeliocentric => {
                inertial_to_democratic(&masses, pos_au, vel_au_yr, &mut x, &mut v);
            }
        }
        let mut sim = Simulation {
            gm,
            jacobi_w: jacobi_weights(&masses),
            eta,
            mu_kep,
            gr_flags,
            gr_k,
            coordinates: opts.map.coordinates(),
            corrector_order: opts.map.corrector_order(),
            corrector: corrector_stages(opts.map.corrector_order()),
            x,
            v,
            pos: vec![[0.0; 3]; n],
            vel: vec![[0.0; 3]; n],
            acc: vec![[0.0; 3]; n],
            accj: vec![[0.0; 3]; n],
            thr2: vec![0.0; n * n],
            hill_mass: (0..n * n)
                .map(|ij| {
                    let (i, j) = (ij / n, ij % n);
                    if i >= 1 && j > i {
                        // R_H = this factor x (a_i + a_j) / 2 (diagnostics::mutual_hill_radius).
                        mutual_hill_radius(masses_msun[0], masses_msun[i], masses_msun[j], 1.0, 1.0)
                    } else {
                        0.0
                    }
                })
                .collect(),
            a_scratch: vec![0.0; n],
            hill_factor: opts.encounter_hill_factor,
            check_interval: opts.check_interval_steps,
            steps_since_check: 0,
            dt: opts.dt_yr,
            t_base: 0.0,
            n_steps: 0,
            synchronized: true,
            encounter: None,
            kepler_failure: None,
            names: Vec::new(),
            masses,
            lanes: None,
            jacobi_kick: None,
            drift_groups: Vec::new(),
            aos_stale: false,
            lanes_stale: true,
        };
        sim.check().map_err(|e| match e {
            Error::Stopped { reason, .. } => ctx(format!("initial state: {reason}")),
            other => other,
        })?;
        if let NbodyMap::JacobiLanes { .. } = opts.map {
            sim.drift_groups = sim.mu_kep[1..]
                .chunks(LANES)
                .zip(sim.gm[1..].chunks(LANES))
                .map(|(mu, gm)| Lanes8::drift_group(sim.gm[0], mu, gm))
                .collect();
            sim.jacobi_kick = Some(JacobiKickLanes::new(
                &sim.masses,
                &sim.gm,
                &sim.gr_k,
                &sim.mu_kep,
            ));
        }
        if opts.map == NbodyMap::DemocraticLanes {
            sim.lanes = Some(Box::new(Lanes8::new(
                &sim.x, &sim.v, &sim.gm, &sim.gr_k, &sim.thr2,
            )));
            sim.lanes_stale = false;
        }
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
        if names.len() != self.masses.len() {
            return Err(Error::Physics {
                context: "N-body names".into(),
                message: format!("{} names for {} bodies", names.len(), self.masses.len()),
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
        self.masses.len()
    }

    /// Masses, Msun (index 0 = star).
    pub fn masses_msun(&self) -> &[f64] {
        &self.masses
    }

    /// GR flags per planet.
    pub fn gr_flags(&self) -> &[bool] {
        &self.gr_flags
    }

    /// Time step, yr.
    pub fn dt_yr(&self) -> f64 {
        self.dt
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

    // ------------------------------------------------------------------ kernels

    /// Kepler drift of all bodies by `h` (and the barycentre's uniform motion).
    #[inline]
    fn drift(&mut self, h: f64) {
        if !self.drift_groups.is_empty() {
            self.drift_on_lanes(h);
            return;
        }
        for i in 1..self.masses.len() {
            let st = kepler_drift(self.mu_kep[i], &mut self.x[i], &mut self.v[i], h);
            if !st.is_ok() && self.kepler_failure.is_none() {
                self.kepler_failure = Some(i);
            }
        }
        for k in 0..3 {
            self.x[0][k] += h * self.v[0][k];
        }
    }

    /// [`Simulation::drift`] on the lane groups (same equations, the lane Kepler solver).
    fn drift_on_lanes(&mut self, h: f64) {
        for (g, l8) in self.drift_groups.iter_mut().enumerate() {
            let off = g * LANES;
            l8.load_state(&self.x[off..], &self.v[off..]);
            let rep = l8.drift(h);
            l8.store_state(&mut self.x[off..], &mut self.v[off..]);
            if let Some(i) = rep.failed_body {
                self.kepler_failure.get_or_insert(off + i);
            }
        }
        for k in 0..3 {
            self.x[0][k] += h * self.v[0][k];
        }
    }

    /// Records a pair below its encounter threshold.
    #[inline]
    fn note_pair(&mut self, i: usize, j: usize, r2: f64) {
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

    /// Interaction kick by `h` in Jacobi coordinates.
    fn kick_jacobi(&mut self, h: f64) {
        let n = self.masses.len();
        jacobi_to_inertial(&self.masses, &self.x, &mut self.pos);
        for a in self.acc.iter_mut() {
            *a = [0.0; 3];
        }
        if let Some(kl) = &self.jacobi_kick {
            // Star terms, GR and the Jacobi term on lanes; the planet pairs too for one lane
            // group (at most LANES planets), else scalar.
            kl.add_star_terms(&self.pos, &mut self.acc);
            if self.drift_groups.len() == 1 {
                self.inertial_acc_lanes();
            } else {
                self.inertial_acc_scalar(false);
            }
            inertial_to_jacobi(&self.masses, &self.acc, &mut self.accj);
            if let Some(kl) = &self.jacobi_kick {
                kl.kick(h, &self.x, &self.accj, &mut self.v);
            }
            return;
        }
        self.inertial_acc_scalar(true);
        self.add_gr_inertial();
        inertial_to_jacobi(&self.masses, &self.acc, &mut self.accj);
        for i in 1..n {
            let a = self.accj[i];
            if i >= 2 {
                let xi = self.x[i];
                let r2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2];
                let f = G_AU3_MSUN_YR2 * self.eta[i] / (r2 * r2.sqrt());
                for k in 0..3 {
                    self.v[i][k] += h * (a[k] + f * xi[k]);
                }
            } else {
                for k in 0..3 {
                    self.v[i][k] += h * a[k];
                }
            }
        }
    }

    /// The pair accelerations of the Jacobi kick (all pairs but star-planet 1) from
    /// `self.pos` into `self.acc`, scalar; without the star's pairs when `with_star` is
    /// false (they are then on lanes, [`JacobiKickLanes::add_star_terms`]).
    fn inertial_acc_scalar(&mut self, with_star: bool) {
        let n = self.masses.len();
        for i in usize::from(!with_star)..n {
            let pi = self.pos[i];
            let gmi = self.gm[i];
            let j0 = if i == 0 { 2 } else { i + 1 };
            for j in j0..n {
                let d = sub3(self.pos[j], pi);
                let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                if i > 0 && r2 < self.thr2[i * n + j] {
                    self.note_pair(i, j, r2);
                }
                pair_acceleration(&mut self.acc, i, j, d, r2, self.gm[j], gmi);
            }
        }
    }

    /// The planet-pair part of [`Simulation::inertial_acc_scalar`] on the one lane group (at
    /// most [`LANES`] planets): the same sums in another order (the star's pairs are in
    /// [`JacobiKickLanes::add_star_terms`]).
    fn inertial_acc_lanes(&mut self) {
        let n = self.masses.len();
        if self.lanes_stale {
            self.drift_groups[0].load_thresholds(&self.thr2, n);
            self.lanes_stale = false;
        }
        let worst = self.drift_groups[0].pair_accelerations(&self.pos, &mut self.acc);
        if worst >= 1.0 {
            // Some pair is inside its threshold: find it (rare; the run stops).
            for i in 1..n {
                for j in (i + 1)..n {
                    let d = sub3(self.pos[j], self.pos[i]);
                    let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    if r2 < self.thr2[i * n + j] {
                        self.note_pair(i, j, r2);
                    }
                }
            }
        }
    }

    /// GR forces (inertial accelerations, star reaction included) from `self.pos`.
    #[inline]
    fn add_gr_inertial(&mut self) {
        let m0 = self.masses[0];
        for i in 1..self.masses.len() {
            let kgr = self.gr_k[i];
            if kgr == 0.0 {
                continue;
            }
            let d = [
                self.pos[i][0] - self.pos[0][0],
                self.pos[i][1] - self.pos[0][1],
                self.pos[i][2] - self.pos[0][2],
            ];
            let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            let f = kgr / (r2 * r2);
            let fs = f * self.masses[i] / m0;
            for k in 0..3 {
                self.acc[i][k] -= f * d[k];
                self.acc[0][k] += fs * d[k];
            }
        }
    }

    /// Interaction kick by `h` in democratic heliocentric coordinates (planet pairs + GR).
    fn kick_democratic(&mut self, h: f64) {
        let n = self.masses.len();
        for a in self.acc.iter_mut() {
            *a = [0.0; 3];
        }
        for i in 1..n {
            let pi = self.x[i];
            let gmi = self.gm[i];
            for j in (i + 1)..n {
                let pj = self.x[j];
                let d = [pj[0] - pi[0], pj[1] - pi[1], pj[2] - pi[2]];
                let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                if r2 < self.thr2[i * n + j] {
                    self.note_pair(i, j, r2);
                }
                pair_acceleration(&mut self.acc, i, j, d, r2, self.gm[j], gmi);
            }
            let kgr = self.gr_k[i];
            if kgr != 0.0 {
                let r2 = pi[0] * pi[0] + pi[1] * pi[1] + pi[2] * pi[2];
                let f = kgr / (r2 * r2);
                for k in 0..3 {
                    self.acc[i][k] -= f * pi[k];
                }
            }
        }
        for i in 1..n {
            for k in 0..3 {
                self.v[i][k] += h * self.acc[i][k];
            }
        }
    }

    /// `sum_{i >= 1} m_i v_i` over the planets' stored velocities (Msun au/yr): with
    /// democratic heliocentric coordinates `-1/m_0` of it is the star's barycentric velocity
    /// less the barycentre's (the jump, heliocentric velocities, the unbound check).
    #[inline]
    fn planet_momentum(&self) -> Vec3 {
        let mut p = [0.0; 3];
        for i in 1..self.masses.len() {
            for k in 0..3 {
                p[k] += self.masses[i] * self.v[i][k];
            }
        }
        p
    }

    /// The "jump" of democratic heliocentric coordinates: `x_i += h sum_j m_j u_j / m_0`.
    fn jump(&mut self, h: f64) {
        let n = self.masses.len();
        let p = self.planet_momentum();
        let f = h / self.masses[0];
        for i in 1..n {
            for k in 0..3 {
                self.x[i][k] += f * p[k];
            }
        }
    }

    /// Corrector stage `Z(a, b) = D(a) K(-b) D(-2a) K(b) D(a)`.
    fn corrector_z(&mut self, a: f64, b: f64) {
        self.drift(a);
        self.kick_jacobi(-b);
        self.drift(-2.0 * a);
        self.kick_jacobi(b);
        self.drift(a);
    }

    /// Applies `C` (`sign = 1`) or `C^-1` (`sign = -1`).
    fn apply_corrector(&mut self, sign: f64) {
        let dt = self.dt;
        for s in 0..self.corrector.len() {
            let (a, b) = self.corrector[s];
            self.corrector_z(a * dt, sign * b * dt);
        }
    }

    /// One (lazy) step of length [`Simulation::dt_yr`]: a half drift (after the corrector)
    /// if the state was synchronised, else a full drift, then the kick. Does not allocate.
    /// Problems found (encounters, solver failures) are reported by [`Simulation::check`]
    /// and [`Simulation::integrate_to`].
    pub fn step(&mut self) {
        if self.lanes.is_some() {
            self.step_lanes();
            self.pull_lanes();
            return;
        }
        let dt = self.dt;
        let first = self.synchronized;
        if first && !self.corrector.is_empty() {
            self.apply_corrector(1.0);
        }
        self.drift(if first { 0.5 * dt } else { dt });
        self.synchronized = false;
        match self.coordinates {
            Coordinates::Jacobi => self.kick_jacobi(dt),
            Coordinates::DemocraticHeliocentric => {
                self.jump(0.5 * dt);
                self.kick_democratic(dt);
                self.jump(0.5 * dt);
            }
        }
        self.n_steps += 1;
    }

    /// One step on the SIMD lanes (same map as the democratic branch of
    /// [`Simulation::step`]); leaves `x`, `v` stale (see [`Simulation::pull_lanes`]).
    fn step_lanes(&mut self) {
        let dt = self.dt;
        let first = self.synchronized;
        let h = if first { 0.5 * dt } else { dt };
        let Some(l8) = self.lanes.as_deref_mut() else {
            return;
        };
        if self.lanes_stale {
            l8.load_state(&self.x, &self.v);
            l8.load_thresholds(&self.thr2, self.masses.len());
            self.lanes_stale = false;
        }
        let rep = l8.drift(h);
        let worst = l8.interaction(0.5 * dt, dt);
        let pair = if worst > 1.0 { l8.closest_pair() } else { None };
        for k in 0..3 {
            self.x[0][k] += h * self.v[0][k];
        }
        if let Some(i) = rep.failed_body {
            self.kepler_failure.get_or_insert(i);
        }
        if let Some((i, j, r2)) = pair {
            self.note_pair(i, j, r2);
        }
        self.aos_stale = true;
        self.synchronized = false;
        self.n_steps += 1;
    }

    /// Copies the lanes' state back into `x`, `v` if it is newer.
    #[inline]
    fn pull_lanes(&mut self) {
        if self.aos_stale {
            if let Some(l8) = self.lanes.as_deref() {
                l8.store_state(&mut self.x, &mut self.v);
            }
            self.aos_stale = false;
        }
    }

    /// Completes the pending half drift and undoes the corrector in place (no-op when
    /// already synchronised). The next [`Simulation::step`] re-applies the corrector.
    pub fn synchronize(&mut self) {
        if self.synchronized {
            return;
        }
        self.pull_lanes();
        self.lanes_stale = true;
        self.drift(0.5 * self.dt);
        if !self.corrector.is_empty() {
            self.apply_corrector(-1.0);
        }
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
        let lanes = self.lanes.is_some();
        for _ in 0..n {
            if lanes {
                self.step_lanes();
            } else {
                self.step();
            }
            if self.encounter.is_some() || self.kepler_failure.is_some() {
                return self.check();
            }
            self.steps_since_check += 1;
            if self.steps_since_check >= self.check_interval {
                self.check()?;
            }
        }
        self.pull_lanes();
        Ok(())
    }

    /// Reports pending problems (close encounter found by a kick, Kepler solver failure,
    /// non-finite state, unbound orbit) and refreshes the encounter thresholds. Called by
    /// [`Simulation::integrate_to`]; call it yourself when driving [`Simulation::step`].
    pub fn check(&mut self) -> Result<()> {
        self.pull_lanes();
        // The thresholds are refreshed below: the lanes reload them before the next step.
        self.lanes_stale = true;
        self.steps_since_check = 0;
        let t = self.t_yr();
        let n = self.masses.len();
        if let Some(i) = self.kepler_failure {
            return Err(Error::Integration {
                t_yr: t,
                message: format!("Kepler drift of {} failed (non-finite state)", self.body(i)),
            });
        }
        for i in 0..n {
            if !(self.x[i]
                .iter()
                .chain(self.v[i].iter())
                .all(|c| c.is_finite()))
            {
                return Err(Error::Integration {
                    t_yr: t,
                    message: format!("state of {} is not finite", self.body(i)),
                });
            }
        }
        if let Some((i, j, r2)) = self.encounter {
            let thr = self.thr2[i * n + j].sqrt();
            return Err(Error::Stopped {
                t_yr: t,
                reason: StopReason::CloseEncounter {
                    a: self.body(i),
                    b: self.body(j),
                    separation_au: r2.sqrt(),
                    hill_factor: self.hill_factor,
                    threshold_au: thr,
                },
            });
        }
        // Unbound orbits and semi-major axes for the Hill radii (no allocation).
        let (frame, vstar) = match self.coordinates {
            Coordinates::Jacobi => ("Jacobi", [0.0; 3]),
            Coordinates::DemocraticHeliocentric => {
                // Heliocentric velocity u_i - u_0 with u_0 = V - sum m_i u_i / m_0.
                let p = self.planet_momentum();
                (
                    "heliocentric",
                    [
                        -p[0] / self.masses[0],
                        -p[1] / self.masses[0],
                        -p[2] / self.masses[0],
                    ],
                )
            }
        };
        for i in 1..n {
            let (xi, mu) = match self.coordinates {
                Coordinates::Jacobi => (self.x[i], self.mu_kep[i]),
                Coordinates::DemocraticHeliocentric => (self.x[i], self.gm[0] + self.gm[i]),
            };
            let vi = [
                self.v[i][0] - vstar[0],
                self.v[i][1] - vstar[1],
                self.v[i][2] - vstar[2],
            ];
            let r = crate::elements::norm(xi);
            let v2 = crate::elements::dot(vi, vi);
            let energy = 0.5 * v2 - mu / r;
            if energy.is_nan() || energy >= 0.0 {
                let h = crate::elements::cross(xi, vi);
                let h2 = crate::elements::dot(h, h);
                let e = (1.0 + 2.0 * energy * h2 / (mu * mu)).max(0.0).sqrt();
                return Err(Error::Stopped {
                    t_yr: t,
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
        for i in 1..n {
            for j in (i + 1)..n {
                let rh = self.hill_factor
                    * self.hill_mass[i * n + j]
                    * 0.5
                    * (self.a_scratch[i] + self.a_scratch[j]);
                self.thr2[i * n + j] = rh * rh;
            }
        }
        Ok(())
    }

    /// The synchronised state at [`Simulation::t_yr`] (correctors applied), computed on a
    /// copy: the lazy state and the sequence of steps are not disturbed.
    pub fn synchronized(&self) -> State {
        let mut c = self.clone();
        c.synchronize();
        c.inertial_state()
    }

    /// Inertial state of the stored coordinates (synchronised or not).
    fn inertial_state(&self) -> State {
        let n = self.masses.len();
        let mut pos = vec![[0.0; 3]; n];
        let mut vel = vec![[0.0; 3]; n];
        match self.coordinates {
            Coordinates::Jacobi => {
                jacobi_to_inertial(&self.masses, &self.x, &mut pos);
                jacobi_to_inertial(&self.masses, &self.v, &mut vel);
            }
            Coordinates::DemocraticHeliocentric => {
                democratic_to_inertial(&self.masses, &self.x, &self.v, &mut pos, &mut vel);
            }
        }
        State {
            t_yr: self.t_yr(),
            masses_msun: self.masses.clone(),
            pos_au: pos,
            vel_au_yr: vel,
        }
    }

    /// Total energy (Msun au^2/yr^2) of the synchronised state, GR potential included.
    pub fn energy(&self) -> f64 {
        self.synchronized().energy(&self.gr_flags)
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
        self.pull_lanes();
        match self.coordinates {
            Coordinates::Jacobi => {
                jacobi_to_inertial(&self.masses, &self.x, &mut self.pos);
                jacobi_to_inertial(&self.masses, &self.v, &mut self.vel);
            }
            Coordinates::DemocraticHeliocentric => {
                democratic_to_inertial(&self.masses, &self.x, &self.v, &mut self.pos, &mut self.vel)
            }
        }
        (&self.pos, &self.vel)
    }

    /// Heliocentric positions (au) and velocities (au/yr) of the planets of the stored,
    /// possibly unsynchronised state (`r[i - 1]`, `v[i - 1]` for body `i`), without
    /// allocating: what [`Simulation::raw_state`] gives less the star's, computed directly
    /// (Jacobi: [`jacobi_to_heliocentric`]; no barycentre, no division). For the orbit
    /// filter, every step.
    pub fn raw_heliocentric(&mut self, r: &mut [Vec3], v: &mut [Vec3]) {
        self.pull_lanes();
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

    /// Inertial positions (au) of the stored, possibly unsynchronised state: cheap, for
    /// monitoring only (off by half a drift and the corrector).
    pub fn raw_positions(&mut self) -> &[Vec3] {
        self.pull_lanes();
        match self.coordinates {
            Coordinates::Jacobi => jacobi_to_inertial(&self.masses, &self.x, &mut self.pos),
            Coordinates::DemocraticHeliocentric => {
                democratic_to_inertial_pos(&self.masses, &self.x, &mut self.pos)
            }
        }
        &self.pos
    }
}

/// Adds the Newtonian pull between bodies `i` and `j` (separation `d = x_j - x_i`,
/// `r2 = |d|^2`, `G m_j`, `G m_i`) to their accelerations: the one pair kernel of both kicks.
#[inline(always)]
fn pair_acceleration(acc: &mut [Vec3], i: usize, j: usize, d: Vec3, r2: f64, gmj: f64, gmi: f64) {
    let ir3 = 1.0 / (r2 * r2.sqrt());
    let fi = gmj * ir3;
    let fj = gmi * ir3;
    for k in 0..3 {
        acc[i][k] += fi * d[k];
        acc[j][k] -= fj * d[k];
    }
}

#[inline(always)]
fn sub3(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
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
