//! Case files (TOML): the contract between users, scripts and the library.
//!
//! A case names a star and its bodies, either by orbital elements (`[[body]]` tables) or
//! from a state-vector CSV (`[states]`), an optional spin per body, and how to run it
//! (`[run]`). The format is documented field by field in README.md ("Case files"); this
//! module parses it into a [`Case`] with every value checked, and [`Case::prepare`] turns it
//! into a [`System`] in the frame the models use (the invariable plane by default).
//!
//! Every problem is an [`Error::Config`] naming the file, the key (with the body's name)
//! and the allowed range; unknown keys are errors too, so a typo never passes silently.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use crate::constants::{
    DAYS_PER_YEAR, G_AU3_MSUN_YR2, MEARTH_MSUN, MJUP_MSUN, MOI_DEFAULT, OBLIQUITY_J2000_ARCSEC,
    REARTH_AU,
};
use crate::elements::{self, cross, scale, spin_angles, spin_vector, Elements, Rotation, Vec3};
use crate::error::{Error, Result};

/// Which orbit model runs the case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    /// 2nd-order Laplace-Lagrange, explicit in time.
    Ll2,
    /// 4th-order secular disturbing function, integrated.
    Rd4,
    /// Wisdom-Holman N-body.
    Nbody,
}

impl Model {
    pub fn as_str(&self) -> &'static str {
        match self {
            Model::Ll2 => "ll2",
            Model::Rd4 => "rd4",
            Model::Nbody => "nbody",
        }
    }

    /// Parses "ll2" | "rd4" | "nbody".
    pub fn parse(s: &str) -> Option<Model> {
        match s {
            "ll2" => Some(Model::Ll2),
            "rd4" => Some(Model::Rd4),
            "nbody" => Some(Model::Nbody),
            _ => None,
        }
    }
}

/// The reference plane of the run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plane {
    /// Rotate everything into the invariable plane (total orbital angular momentum).
    Invariable,
    /// Use the elements as given.
    Input,
}

/// How the N-body model reads the `[[body]]` elements.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ElementFrame {
    /// Jacobi elements (each body about the centre of mass of those inside it), as REBOUND adds particles.
    Jacobi,
    /// Heliocentric elements.
    Heliocentric,
}

/// How the spin axis is oriented initially.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpinOrientation {
    /// Obliquity (deg) and psi + Omega (deg), in the case's input frame.
    PsiPlusLonga {
        obliquity_deg: f64,
        psi_plus_longa_deg: f64,
    },
    /// Obliquity (deg) and precession angle psi (deg), in the case's input frame.
    Psi { obliquity_deg: f64, psi_deg: f64 },
    /// Spin axis as a J2000 equatorial direction (an IAU pole); the case's reference frame
    /// must be the J2000 ecliptic (true for state-vector CSVs such as the DE421 file).
    Pole { ra_deg: f64, dec_deg: f64 },
}

/// `[body.spin]`: a body whose obliquity evolves.
#[derive(Debug, Clone, PartialEq)]
pub struct SpinConfig {
    pub orientation: SpinOrientation,
    pub physics: SpinPhysics,
}

/// The physical settings of a spin (everything but its initial orientation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinPhysics {
    /// Rotation period, days (> 0).
    pub rot_period_days: f64,
    /// C/(M R^2), (0, 1], default 0.33.
    pub moi: f64,
    /// Explicit J2; default: hydrostatic scaling with rotation (seed paper Eq. 20), Venus floor.
    pub j2: Option<f64>,
    /// Fixed axial precession rate replacing R(eps), arcsec/yr (Earth's Moon: 50.290966).
    pub forced_precession_arcsec_yr: Option<f64>,
    /// `forced_precession_scaling = "cos_obliquity"`: the forced rate scales as
    /// cos(eps)/cos(eps0) (default "constant", the seed paper's choice).
    pub forced_precession_cos_scaling: bool,
}

/// One `[[body]]` after parsing.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyConfig {
    pub name: String,
    pub mass_msun: f64,
    /// Elements in the case's input frame (heliocentric osculating ones for a state-vector case).
    pub elements: Elements,
    /// Barycentric position (au) and velocity (au/yr) when the case comes from state vectors.
    pub state: Option<(Vec3, Vec3)>,
    /// Semi-major axis override for the secular models (e.g. mean instead of osculating), au.
    pub secular_a_au: Option<f64>,
    pub gr: bool,
    pub radius_rearth: Option<f64>,
    pub spin: Option<SpinConfig>,
}

/// `[run]`.
#[derive(Debug, Clone, PartialEq)]
pub struct RunConfig {
    pub model: Model,
    /// Length of the run, years; negative integrates into the past.
    pub years: f64,
    /// Output cadence, years (> 0).
    pub output_years: f64,
    pub plane: Plane,
    /// Relative tolerance of the RD4 and spin integrators (default 1e-10).
    pub tolerance: f64,
    /// N-body step, days (default 1/20 of the innermost orbital period).
    pub dt_days: Option<f64>,
    /// How the N-body model reads the elements.
    pub elements: ElementFrame,
    /// N-body: length of the averaging blocks that remove short-period terms, yr (default:
    /// [`crate::nbody::default_block_yr`]).
    pub filter_years: Option<f64>,
    /// N-body: write filtered (mean, default) or osculating elements.
    pub nbody_output: NbodyOutput,
    /// N-body: which Wisdom-Holman map (`[run] nbody_map`, default `"jacobi"`).
    pub nbody_map: NbodyMap,
}

/// `[run] nbody_map`: the Wisdom-Holman map of an N-body run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NbodyMap {
    /// `"jacobi"` (default): Jacobi coordinates with symplectic corrector 11 (energy error
    /// ~1e-11 for the Sun + 8 planets at dt = 8 d).
    #[default]
    Jacobi,
    /// `"democratic"`: democratic heliocentric coordinates, no corrector (energy error
    /// ~1e-7 for the Sun + 8 planets at dt = 8 d).
    Democratic,
    /// `"democratic_lanes"`: the democratic map on SIMD lanes, at most 8 planets
    /// (`milank::nbody::lanes`): the same orbits as `"democratic"` to rounding, ~3x faster
    /// on AVX-512 CPUs.
    DemocraticLanes,
}

impl NbodyMap {
    /// The case-file spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            NbodyMap::Jacobi => "jacobi",
            NbodyMap::Democratic => "democratic",
            NbodyMap::DemocraticLanes => "democratic_lanes",
        }
    }
}

/// Which elements an N-body run writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NbodyOutput {
    /// Block-averaged mean elements, interpolated at the output times (what drives the spin).
    Filtered,
    /// Osculating heliocentric elements at the step nearest each output time.
    Osculating,
}

/// A parsed case file.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub name: String,
    /// The file it came from (for messages and relative paths).
    pub path: PathBuf,
    pub star_mass_msun: f64,
    /// Barycentric state of the star (au, au/yr) for a state-vector case.
    pub star_state: Option<(Vec3, Vec3)>,
    /// Bodies, innermost first.
    pub bodies: Vec<BodyConfig>,
    pub run: RunConfig,
    /// Warnings found while reading (validity of the 4th-order model, ...).
    pub warnings: Vec<String>,
    /// `[compare]`: tolerances of the `compare` command (absent: its defaults).
    pub compare: Option<CompareConfig>,
}

/// `[compare]`: tolerances of the `compare` command (see `milank::compare`).
#[derive(Debug, Clone, PartialEq)]
pub struct CompareConfig {
    /// Per-mode max |relative difference| of RD4 and N-body frequencies vs LL2, and of RD4
    /// vs N-body (default 0.05).
    pub frequency_rel_tol: f64,
    /// Max |obliquity amplitude(model) - amplitude(N-body)|, deg, for LL2 and RD4 (default 1).
    pub obliquity_amplitude_tol_deg: f64,
    /// Max accumulated phase drift of the dominant obliquity frequency, LL2 and RD4 vs
    /// N-body, deg (default 360).
    pub max_drift_deg: f64,
    /// `[compare.mode_frequency_rel_tol]`: per-mode replacements of `frequency_rel_tol`,
    /// keyed "g2", "s5" (milank's mode numbering), for modes whose physics the case file
    /// documents (e.g. a near mean-motion resonance the secular models lack).
    pub mode_frequency_rel_tol: Vec<(String, f64)>,
    /// `[compare.ll2]`: replacements of the obliquity tolerances for LL2 alone (e.g. a
    /// second-order model whose few-% frequency error moves a spin-orbit resonance).
    pub ll2: ModelTolerances,
    /// `[compare.rd4]`: the same for RD4.
    pub rd4: ModelTolerances,
}

/// Per-model replacements of the obliquity tolerances (`None`: the `[compare]` value).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ModelTolerances {
    pub obliquity_amplitude_tol_deg: Option<f64>,
    pub max_drift_deg: Option<f64>,
}

impl Default for CompareConfig {
    fn default() -> Self {
        CompareConfig {
            frequency_rel_tol: 0.05,
            obliquity_amplitude_tol_deg: 1.0,
            max_drift_deg: 360.0,
            mode_frequency_rel_tol: Vec::new(),
            ll2: ModelTolerances::default(),
            rd4: ModelTolerances::default(),
        }
    }
}

impl CompareConfig {
    fn model(&self, m: Model) -> ModelTolerances {
        match m {
            Model::Ll2 => self.ll2,
            Model::Rd4 => self.rd4,
            Model::Nbody => ModelTolerances::default(),
        }
    }

    /// The obliquity-amplitude limit (deg) for model `m` against N-body.
    pub fn obliquity_amplitude_tol_for(&self, m: Model) -> f64 {
        self.model(m)
            .obliquity_amplitude_tol_deg
            .unwrap_or(self.obliquity_amplitude_tol_deg)
    }

    /// The phase-drift limit (deg) for model `m` against N-body.
    pub fn max_drift_for(&self, m: Model) -> f64 {
        self.model(m).max_drift_deg.unwrap_or(self.max_drift_deg)
    }
}

const COMPARE_KEYS: &str =
    "frequency_rel_tol, obliquity_amplitude_tol_deg, max_drift_deg, mode_frequency_rel_tol, ll2, rd4";

fn parse_compare(ctx: &Ctx, ct: &toml::Table) -> Result<CompareConfig> {
    let mut t = Table::new(ctx, "compare", ct);
    let mut c = CompareConfig::default();
    for (k, slot) in [
        ("frequency_rel_tol", &mut c.frequency_rel_tol),
        (
            "obliquity_amplitude_tol_deg",
            &mut c.obliquity_amplitude_tol_deg,
        ),
        ("max_drift_deg", &mut c.max_drift_deg),
    ] {
        if let Some(x) = t.opt_f64(k)? {
            *slot = check_range(&t, k, x, x > 0.0, "> 0")?;
        }
    }
    if let Some(mt) = t.opt_table("mode_frequency_rel_tol")? {
        let mut m = Table::new(ctx, "compare.mode_frequency_rel_tol", mt);
        for k in mt.keys() {
            let ok = k.len() >= 2
                && (k.starts_with('g') || k.starts_with('s'))
                && k[1..].parse::<usize>().is_ok_and(|i| i >= 1);
            if !ok {
                return Err(m.err(
                    k,
                    "not a mode label: \"g\" or \"s\" and a mode number >= 1, e.g. g2",
                ));
            }
            let x = m.req_f64(k, "> 0")?;
            check_range(&m, k, x, x > 0.0, "> 0")?;
            c.mode_frequency_rel_tol.push((k.clone(), x));
        }
        m.finish("g1, s1, g2, ... (mode labels)")?;
    }
    for (name, slot) in [("ll2", &mut c.ll2), ("rd4", &mut c.rd4)] {
        if let Some(mt) = t.opt_table(name)? {
            let path = format!("compare.{name}");
            let mut m = Table::new(ctx, &path, mt);
            for (k, v) in [
                (
                    "obliquity_amplitude_tol_deg",
                    &mut slot.obliquity_amplitude_tol_deg,
                ),
                ("max_drift_deg", &mut slot.max_drift_deg),
            ] {
                if let Some(x) = m.opt_f64(k)? {
                    *v = Some(check_range(&m, k, x, x > 0.0, "> 0")?);
                }
            }
            m.finish("obliquity_amplitude_tol_deg, max_drift_deg")?;
        }
    }
    t.finish(COMPARE_KEYS)?;
    Ok(c)
}

/// A spin ready for the models: angles in the run's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinInit {
    /// Obliquity, rad.
    pub obliquity: f64,
    /// Precession angle psi, rad.
    pub psi: f64,
    pub physics: SpinPhysics,
}

/// A body in the run's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    pub name: String,
    pub mass_msun: f64,
    /// Elements in the run's frame (the secular models use these; `a_au` includes any
    /// `a_au` override of a state-vector case).
    pub elements: Elements,
    /// Barycentric state (au, au/yr) in the run's frame, for a state-vector case.
    pub state: Option<(Vec3, Vec3)>,
    pub gr: bool,
    /// Radius, au.
    pub radius_au: Option<f64>,
    pub spin: Option<SpinInit>,
}

/// The system the models run, in the frame chosen by `[run] plane`.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    pub star_mass_msun: f64,
    pub star_state: Option<(Vec3, Vec3)>,
    pub bodies: Vec<Body>,
    /// Rotation from the case's input frame to the run's frame.
    pub rotation: Rotation,
}

impl System {
    /// G (M* + m) of body `i`, au^3/yr^2.
    pub fn mu(&self, i: usize) -> f64 {
        G_AU3_MSUN_YR2 * (self.star_mass_msun + self.bodies[i].mass_msun)
    }

    /// Index of a body by name.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// The index of body `name`, which must have a `[body.spin]` (its radius, mass and
    /// C/MR^2 set the precession constant): for the commands' `--body`.
    pub fn spin_body(&self, name: &str) -> Result<usize> {
        let j = self.index_of(name).ok_or_else(|| {
            Error::Usage(format!(
                "--body {name}: no such body (bodies: {})",
                self.bodies
                    .iter()
                    .map(|b| b.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })?;
        if self.bodies[j].spin.is_none() {
            return Err(Error::Usage(format!(
                "--body {name}: this body has no [body.spin] (its radius, mass and C/MR^2 set \
                 the precession constant)"
            )));
        }
        Ok(j)
    }
}

// ---------------------------------------------------------------------------------------
// A small checked reader over toml tables that knows the key path and reports unknown keys.

struct Ctx<'a> {
    file: &'a Path,
}

impl Ctx<'_> {
    fn err(&self, key: &str, message: impl Into<String>) -> Error {
        Error::Config {
            file: self.file.to_path_buf(),
            key: key.to_string(),
            message: message.into(),
        }
    }
}

struct Table<'a, 'c> {
    ctx: &'c Ctx<'c>,
    prefix: String,
    t: &'a toml::Table,
    used: BTreeSet<&'a str>,
}

fn type_name(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

impl<'a, 'c> Table<'a, 'c> {
    fn new(ctx: &'c Ctx<'c>, prefix: impl Into<String>, t: &'a toml::Table) -> Self {
        Table {
            ctx,
            prefix: prefix.into(),
            t,
            used: BTreeSet::new(),
        }
    }

    fn key(&self, k: &str) -> String {
        if self.prefix.is_empty() {
            k.to_string()
        } else {
            format!("{}.{}", self.prefix, k)
        }
    }

    fn err(&self, k: &str, m: impl Into<String>) -> Error {
        self.ctx.err(&self.key(k), m)
    }

    fn get(&mut self, k: &'a str) -> Option<&'a toml::Value> {
        let v = self.t.get(k);
        if v.is_some() {
            self.used.insert(k);
        }
        v
    }

    fn has(&self, k: &str) -> bool {
        self.t.contains_key(k)
    }

    fn opt_f64(&mut self, k: &'a str) -> Result<Option<f64>> {
        match self.get(k) {
            None => Ok(None),
            Some(toml::Value::Float(x)) => {
                if x.is_finite() {
                    Ok(Some(*x))
                } else {
                    Err(self.err(k, format!("{x} is not a finite number")))
                }
            }
            Some(toml::Value::Integer(i)) => Ok(Some(*i as f64)),
            Some(v) => Err(self.err(k, format!("expected a number, found {}", type_name(v)))),
        }
    }

    fn req_f64(&mut self, k: &'a str, range: &str) -> Result<f64> {
        self.opt_f64(k)?
            .ok_or_else(|| self.err(k, format!("missing (required; a number, {range})")))
    }

    fn opt_str(&mut self, k: &'a str) -> Result<Option<&'a str>> {
        match self.get(k) {
            None => Ok(None),
            Some(toml::Value::String(s)) => Ok(Some(s.as_str())),
            Some(v) => Err(self.err(k, format!("expected a string, found {}", type_name(v)))),
        }
    }

    fn req_str(&mut self, k: &'a str) -> Result<&'a str> {
        self.opt_str(k)?
            .ok_or_else(|| self.err(k, "missing (required; a string)"))
    }

    fn opt_bool(&mut self, k: &'a str) -> Result<Option<bool>> {
        match self.get(k) {
            None => Ok(None),
            Some(toml::Value::Boolean(b)) => Ok(Some(*b)),
            Some(v) => Err(self.err(k, format!("expected true or false, found {}", type_name(v)))),
        }
    }

    fn opt_table(&mut self, k: &'a str) -> Result<Option<&'a toml::Table>> {
        match self.get(k) {
            None => Ok(None),
            Some(toml::Value::Table(t)) => Ok(Some(t)),
            Some(v) => Err(self.err(k, format!("expected a table, found {}", type_name(v)))),
        }
    }

    /// Errors on any key not read.
    fn finish(self, allowed_hint: &str) -> Result<()> {
        for k in self.t.keys() {
            if !self.used.contains(k.as_str()) {
                return Err(self.err(k, format!("unknown key (allowed here: {allowed_hint})")));
            }
        }
        Ok(())
    }
}

fn check_range(t: &Table, k: &str, x: f64, ok: bool, range: &str) -> Result<f64> {
    if ok {
        Ok(x)
    } else {
        Err(t.err(k, format!("{x} is out of range: allowed {range}")))
    }
}

const BODY_KEYS: &str = "name, mass_mearth | mass_mjup | mass_msun, a_au, e, inc_deg, longa_deg, \
varpi_deg, mean_anomaly_deg, gr, radius_rearth, spin";
const STATE_BODY_KEYS: &str = "name, row, gr, a_au, radius_rearth, spin";
const SPIN_KEYS: &str =
    "obliquity_deg, rot_period_days, psi_plus_longa_deg | precession_angle_deg | \
pole_ra_deg + pole_dec_deg, moi, j2, forced_precession_arcsec_yr, forced_precession_scaling";
const RUN_KEYS: &str =
    "model, years, output_years, plane, tolerance, dt_days, elements, filter_years, nbody_output, nbody_map";

fn parse_spin(t: &mut Table, body_has_radius: bool) -> Result<Option<SpinConfig>> {
    let Some(st) = t.opt_table("spin")? else {
        return Ok(None);
    };
    if !body_has_radius {
        return Err(t.err(
            "spin",
            "a body with a spin needs radius_rearth (> 0, Earth radii) for its J2",
        ));
    }
    let mut s = Table::new(t.ctx, t.key("spin"), st);
    let has_pole = s.has("pole_ra_deg") || s.has("pole_dec_deg");
    let orientation = if has_pole {
        if s.has("obliquity_deg") || s.has("psi_plus_longa_deg") || s.has("precession_angle_deg") {
            return Err(s.err(
                "pole_ra_deg",
                "give either pole_ra_deg + pole_dec_deg, or obliquity_deg with one of \
                 psi_plus_longa_deg / precession_angle_deg, not both",
            ));
        }
        let ra = s.req_f64("pole_ra_deg", "degrees, [0, 360]")?;
        check_range(
            &s,
            "pole_ra_deg",
            ra,
            (0.0..=360.0).contains(&ra),
            "[0, 360] deg",
        )?;
        let dec = s.req_f64("pole_dec_deg", "degrees, [-90, 90]")?;
        check_range(
            &s,
            "pole_dec_deg",
            dec,
            (-90.0..=90.0).contains(&dec),
            "[-90, 90] deg",
        )?;
        SpinOrientation::Pole {
            ra_deg: ra,
            dec_deg: dec,
        }
    } else {
        let obl = s.req_f64("obliquity_deg", "degrees, [0, 180]")?;
        check_range(
            &s,
            "obliquity_deg",
            obl,
            (0.0..=180.0).contains(&obl),
            "[0, 180] deg",
        )?;
        let a = s.opt_f64("psi_plus_longa_deg")?;
        let b = s.opt_f64("precession_angle_deg")?;
        match (a, b) {
            (Some(x), None) => SpinOrientation::PsiPlusLonga {
                obliquity_deg: obl,
                psi_plus_longa_deg: x,
            },
            (None, Some(x)) => SpinOrientation::Psi {
                obliquity_deg: obl,
                psi_deg: x,
            },
            (Some(_), Some(_)) => {
                return Err(s.err(
                    "psi_plus_longa_deg",
                    "give exactly one of psi_plus_longa_deg and precession_angle_deg, not both",
                ))
            }
            (None, None) => {
                return Err(s.err(
                    "psi_plus_longa_deg",
                    "missing: give exactly one of psi_plus_longa_deg and precession_angle_deg \
                     (degrees), or pole_ra_deg + pole_dec_deg",
                ))
            }
        }
    };
    let rot = s.req_f64("rot_period_days", "days, > 0")?;
    check_range(&s, "rot_period_days", rot, rot > 0.0, "> 0 days")?;
    let moi = s.opt_f64("moi")?.unwrap_or(MOI_DEFAULT);
    check_range(&s, "moi", moi, moi > 0.0 && moi <= 1.0, "(0, 1]")?;
    let j2 = s.opt_f64("j2")?;
    if let Some(j) = j2 {
        check_range(&s, "j2", j, j > 0.0 && j < 1.0, "(0, 1)")?;
    }
    let forced = s.opt_f64("forced_precession_arcsec_yr")?;
    let cos_scaling = match s.opt_str("forced_precession_scaling")? {
        None | Some("constant") => false,
        Some("cos_obliquity") => true,
        Some(x) => {
            return Err(s.err(
                "forced_precession_scaling",
                format!("\"{x}\" is not one of \"constant\", \"cos_obliquity\""),
            ))
        }
    };
    if cos_scaling && forced.is_none() {
        return Err(s.err(
            "forced_precession_scaling",
            "needs forced_precession_arcsec_yr",
        ));
    }
    s.finish(SPIN_KEYS)?;
    Ok(Some(SpinConfig {
        orientation,
        physics: SpinPhysics {
            rot_period_days: rot,
            moi,
            j2,
            forced_precession_arcsec_yr: forced,
            forced_precession_cos_scaling: cos_scaling,
        },
    }))
}

fn parse_mass(t: &mut Table) -> Result<f64> {
    let opts = [
        ("mass_mearth", MEARTH_MSUN),
        ("mass_mjup", MJUP_MSUN),
        ("mass_msun", 1.0),
    ];
    let given: Vec<_> = opts.iter().filter(|(k, _)| t.has(k)).collect();
    match given.len() {
        0 => Err(t.err(
            "mass_mearth",
            "missing: give exactly one of mass_mearth, mass_mjup, mass_msun (> 0)",
        )),
        1 => {
            let (k, f) = *given[0];
            let m = t.req_f64(k, "> 0")?;
            check_range(t, k, m, m > 0.0, "> 0")?;
            Ok(m * f)
        }
        _ => Err(t.err(
            given[1].0,
            "give exactly one of mass_mearth, mass_mjup, mass_msun",
        )),
    }
}

fn parse_run(ctx: &Ctx, root: &mut Table, overrides: &RunOverrides) -> Result<RunConfig> {
    let Some(rt) = root.opt_table("run")? else {
        return Err(ctx.err("run", "missing table [run] (needs years and output_years)"));
    };
    let mut t = Table::new(ctx, "run", rt);
    let model = match t.opt_str("model")? {
        None => Model::Rd4,
        Some(s) => Model::parse(s).ok_or_else(|| {
            t.err(
                "model",
                format!("\"{s}\" is not one of \"ll2\", \"rd4\", \"nbody\""),
            )
        })?,
    };
    let years = t.req_f64("years", "years, non-zero; negative runs into the past")?;
    let output_years = t.req_f64("output_years", "years, > 0")?;
    let plane = match t.opt_str("plane")? {
        None | Some("invariable") => Plane::Invariable,
        Some("input") => Plane::Input,
        Some(s) => {
            return Err(t.err(
                "plane",
                format!("\"{s}\" is not one of \"invariable\", \"input\""),
            ))
        }
    };
    let tolerance = t.opt_f64("tolerance")?.unwrap_or(1e-10);
    check_range(
        &t,
        "tolerance",
        tolerance,
        (1e-15..=1e-3).contains(&tolerance),
        "[1e-15, 1e-3]",
    )?;
    let dt_days = t.opt_f64("dt_days")?;
    if let Some(d) = dt_days {
        check_range(&t, "dt_days", d, d > 0.0, "> 0 days")?;
    }
    let elements = match t.opt_str("elements")? {
        None | Some("jacobi") => ElementFrame::Jacobi,
        Some("heliocentric") => ElementFrame::Heliocentric,
        Some(s) => {
            return Err(t.err(
                "elements",
                format!("\"{s}\" is not one of \"jacobi\", \"heliocentric\""),
            ))
        }
    };
    let filter_years = t.opt_f64("filter_years")?;
    if let Some(f) = filter_years {
        check_range(&t, "filter_years", f, f > 0.0, "> 0 years")?;
    }
    let nbody_output = match t.opt_str("nbody_output")? {
        None | Some("filtered") => NbodyOutput::Filtered,
        Some("osculating") => NbodyOutput::Osculating,
        Some(s) => {
            return Err(t.err(
                "nbody_output",
                format!("\"{s}\" is not one of \"filtered\", \"osculating\""),
            ))
        }
    };
    let nbody_map = match t.opt_str("nbody_map")? {
        None | Some("jacobi") => NbodyMap::Jacobi,
        Some("democratic") => NbodyMap::Democratic,
        Some("democratic_lanes") => NbodyMap::DemocraticLanes,
        Some(s) => {
            return Err(t.err(
                "nbody_map",
                format!("\"{s}\" is not one of \"jacobi\", \"democratic\", \"democratic_lanes\""),
            ))
        }
    };
    t.finish(RUN_KEYS)?;
    let mut run = RunConfig {
        model,
        years,
        output_years,
        plane,
        tolerance,
        dt_days,
        elements,
        filter_years,
        nbody_output,
        nbody_map,
    };
    if let Some(m) = overrides.model {
        run.model = m;
    }
    if let Some(y) = overrides.years {
        run.years = y;
    }
    if let Some(o) = overrides.output_years {
        run.output_years = o;
    }
    let src = |flag: bool, key: &str| {
        if flag {
            format!("--{}", key.replace('_', "-"))
        } else {
            format!("run.{key}")
        }
    };
    if !(run.years.is_finite() && run.years != 0.0) {
        return Err(ctx.err(
            &src(overrides.years.is_some(), "years"),
            format!("{} is out of range: allowed finite and non-zero", run.years),
        ));
    }
    if !(run.output_years.is_finite() && run.output_years > 0.0) {
        return Err(ctx.err(
            &src(overrides.output_years.is_some(), "output_years"),
            format!("{} is out of range: allowed > 0", run.output_years),
        ));
    }
    if run.output_years > run.years.abs() {
        return Err(ctx.err(
            &src(overrides.output_years.is_some(), "output_years"),
            format!(
                "{} is larger than the run length |years| = {}",
                run.output_years,
                run.years.abs()
            ),
        ));
    }
    if run.years.abs() / run.output_years > 5.0e7 {
        return Err(ctx.err(
            &src(overrides.output_years.is_some(), "output_years"),
            "more than 5e7 output rows per body: choose a longer cadence",
        ));
    }
    Ok(run)
}

/// Command-line overrides of `[run]`.
#[derive(Debug, Clone, Default)]
pub struct RunOverrides {
    pub model: Option<Model>,
    pub years: Option<f64>,
    pub output_years: Option<f64>,
}

fn validate_name(t: &Table, name: &str) -> Result<()> {
    if name.is_empty()
        || name.len() > 64
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.' | '+'))
        || name.starts_with('.')
    {
        return Err(t.err(
            "name",
            format!(
                "\"{name}\" is not a valid body name: 1-64 characters from A-Z a-z 0-9 - _ . + \
                 (it names the output file), not starting with '.'"
            ),
        ));
    }
    Ok(())
}

impl Case {
    /// Reads and checks a case file.
    pub fn from_file(path: &Path, overrides: &RunOverrides) -> Result<Case> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        Case::from_str(&text, path, overrides)
    }

    /// Parses case text; `path` is used for messages and to resolve a `[states] file`.
    pub fn from_str(text: &str, path: &Path, overrides: &RunOverrides) -> Result<Case> {
        let root: toml::Table = toml::from_str(text).map_err(|e| Error::Parse {
            file: path.to_path_buf(),
            message: e.to_string().trim_end().replace('\n', " "),
        })?;
        let ctx = Ctx { file: path };
        let mut r = Table::new(&ctx, "", &root);
        let name = r.req_str("name")?.to_string();
        let run = parse_run(&ctx, &mut r, overrides)?;
        let mut warnings = Vec::new();
        let states = r.opt_table("states")?;
        let star_t = r.opt_table("star")?;
        let body_arr = match r.get("body") {
            None => None,
            Some(toml::Value::Array(a)) => Some(a),
            Some(v) => {
                return Err(ctx.err(
                    "body",
                    format!("expected [[body]] tables, found {}", type_name(v)),
                ))
            }
        };
        let compare = match r.opt_table("compare")? {
            Some(ct) => Some(parse_compare(&ctx, ct)?),
            None => None,
        };
        r.finish("name, star, body, states, run, compare")?;
        let mut star_state = None;
        let (star_mass_msun, mut bodies) = if let Some(st) = states {
            if star_t.is_some() {
                return Err(ctx.err(
                    "star",
                    "a state-vector case takes the star from [states] (central row); remove [star]",
                ));
            }
            let (m, ss, b) = read_states_case(&ctx, st, body_arr)?;
            star_state = Some(ss);
            (m, b)
        } else {
            let Some(st) = star_t else {
                return Err(ctx.err("star", "missing table [star] with mass_msun (> 0)"));
            };
            let mut s = Table::new(&ctx, "star", st);
            let m = s.req_f64("mass_msun", "> 0, solar masses")?;
            check_range(&s, "mass_msun", m, m > 0.0, "> 0 solar masses")?;
            s.finish("mass_msun")?;
            let Some(arr) = body_arr else {
                return Err(ctx.err("body", "no bodies: give at least one [[body]] table"));
            };
            let mut bodies = Vec::new();
            for (i, v) in arr.iter().enumerate() {
                let toml::Value::Table(bt) = v else {
                    return Err(ctx.err(&format!("body[{i}]"), "expected a table"));
                };
                bodies.push(read_element_body(&ctx, i, bt)?);
            }
            (m, bodies)
        };
        if bodies.is_empty() {
            return Err(ctx.err("body", "no bodies: give at least one [[body]] table"));
        }
        // Unique names.
        for i in 0..bodies.len() {
            for j in 0..i {
                if bodies[i].name == bodies[j].name {
                    return Err(ctx.err(
                        &format!("body \"{}\".name", bodies[i].name),
                        "two bodies have this name; names must be unique",
                    ));
                }
            }
        }
        if states.is_some() {
            bodies.sort_by(|a, b| a.elements.a_au.total_cmp(&b.elements.a_au));
        } else {
            for w in bodies.windows(2) {
                if w[1].elements.a_au <= w[0].elements.a_au {
                    return Err(ctx.err(
                        &format!("body \"{}\".a_au", w[1].name),
                        format!(
                            "bodies must be listed innermost first: a = {} au is not beyond the \
                             previous body \"{}\" (a = {} au)",
                            w[1].elements.a_au, w[0].name, w[0].elements.a_au
                        ),
                    ));
                }
            }
        }
        check_crossing(&ctx, &bodies, &mut warnings)?;
        Ok(Case {
            name,
            path: path.to_path_buf(),
            star_mass_msun,
            star_state,
            bodies,
            run,
            warnings,
            compare,
        })
    }

    /// The system in the frame the run uses, spins converted to (obliquity, psi) there.
    pub fn prepare(&self) -> Result<System> {
        let ms = self.star_mass_msun;
        let mu = |m: f64| G_AU3_MSUN_YR2 * (ms + m);
        // Total orbital angular momentum in the input frame.
        let l_total: Vec3 = if let (Some((rs, vs)), true) = (
            self.star_state,
            self.bodies.iter().all(|b| b.state.is_some()),
        ) {
            let mut l = scale(cross(rs, vs), ms);
            for b in &self.bodies {
                let (r, v) = b.state.unwrap();
                l = elements::add(l, scale(cross(r, v), b.mass_msun));
            }
            l
        } else {
            let mut l = [0.0; 3];
            for b in &self.bodies {
                let el = &b.elements;
                let g = b.mass_msun * (mu(b.mass_msun) * el.a_au * (1.0 - el.e * el.e)).sqrt();
                l = elements::add(l, scale(el.normal(), g));
            }
            l
        };
        let rotation = match self.run.plane {
            Plane::Invariable => Rotation::to_plane_normal(l_total),
            Plane::Input => Rotation::IDENTITY,
        };
        let eq_to_ecl =
            Rotation::frame_about_x(OBLIQUITY_J2000_ARCSEC / crate::constants::ARCSEC_PER_RAD);
        let mut bodies = Vec::with_capacity(self.bodies.len());
        for b in &self.bodies {
            let m = mu(b.mass_msun);
            let (r, v) = elements::to_state(m, &b.elements);
            let (r2, v2) = (rotation.apply(r), rotation.apply(v));
            let mut el = elements::from_state(m, r2, v2).ok_or_else(|| Error::Physics {
                context: format!("{}: body \"{}\"", self.path.display(), b.name),
                message: "the orbit is not a bound ellipse after rotation".into(),
            })?;
            if let Some(a) = b.secular_a_au {
                el.a_au = a;
            }
            let spin = b.spin.as_ref().map(|s| {
                let s_in = match s.orientation {
                    SpinOrientation::PsiPlusLonga {
                        obliquity_deg,
                        psi_plus_longa_deg,
                    } => spin_vector(
                        obliquity_deg.to_radians(),
                        psi_plus_longa_deg.to_radians() - b.elements.longa,
                        b.elements.inc,
                        b.elements.longa,
                    ),
                    SpinOrientation::Psi {
                        obliquity_deg,
                        psi_deg,
                    } => spin_vector(
                        obliquity_deg.to_radians(),
                        psi_deg.to_radians(),
                        b.elements.inc,
                        b.elements.longa,
                    ),
                    SpinOrientation::Pole { ra_deg, dec_deg } => {
                        let (ra, dec) = (ra_deg.to_radians(), dec_deg.to_radians());
                        let eq = [dec.cos() * ra.cos(), dec.cos() * ra.sin(), dec.sin()];
                        eq_to_ecl.apply(eq)
                    }
                };
                let s_out = rotation.apply(s_in);
                let (obliquity, psi) = spin_angles(s_out, el.inc, el.longa);
                SpinInit {
                    obliquity,
                    psi,
                    physics: s.physics,
                }
            });
            bodies.push(Body {
                name: b.name.clone(),
                mass_msun: b.mass_msun,
                elements: el,
                state: b.state.map(|(r, v)| (rotation.apply(r), rotation.apply(v))),
                gr: b.gr,
                radius_au: b.radius_rearth.map(|r| r * REARTH_AU),
                spin,
            });
        }
        Ok(System {
            star_mass_msun: ms,
            star_state: self
                .star_state
                .map(|(r, v)| (rotation.apply(r), rotation.apply(v))),
            bodies,
            rotation,
        })
    }
}

fn read_element_body(ctx: &Ctx, i: usize, bt: &toml::Table) -> Result<BodyConfig> {
    let label = match bt.get("name") {
        Some(toml::Value::String(s)) => format!("body \"{s}\""),
        _ => format!("body[{i}]"),
    };
    let mut t = Table::new(ctx, label, bt);
    let name = t.req_str("name")?.to_string();
    validate_name(&t, &name)?;
    let mass_msun = parse_mass(&mut t)?;
    let a = t.req_f64("a_au", "au, > 0")?;
    check_range(&t, "a_au", a, a > 0.0, "> 0 au")?;
    let e = t.req_f64("e", "[0, 1)")?;
    check_range(&t, "e", e, (0.0..1.0).contains(&e), "[0, 1)")?;
    let inc = t.req_f64("inc_deg", "degrees, [0, 180]")?;
    check_range(
        &t,
        "inc_deg",
        inc,
        (0.0..=180.0).contains(&inc),
        "[0, 180] deg",
    )?;
    let longa = t.req_f64("longa_deg", "degrees")?;
    let varpi = t.req_f64("varpi_deg", "degrees")?;
    let ma = t.opt_f64("mean_anomaly_deg")?.unwrap_or(0.0);
    let gr = t.opt_bool("gr")?.unwrap_or(false);
    let radius = t.opt_f64("radius_rearth")?;
    if let Some(r) = radius {
        check_range(&t, "radius_rearth", r, r > 0.0, "> 0 Earth radii")?;
    }
    let spin = parse_spin(&mut t, radius.is_some())?;
    t.finish(BODY_KEYS)?;
    Ok(BodyConfig {
        name,
        mass_msun,
        elements: Elements {
            a_au: a,
            e,
            inc: inc.to_radians(),
            longa: longa.to_radians(),
            varpi: varpi.to_radians(),
            mean_anomaly: ma.to_radians(),
        },
        state: None,
        secular_a_au: None,
        gr,
        radius_rearth: radius,
        spin,
    })
}

/// A row of a state-vector CSV.
#[derive(Debug, Clone)]
pub struct StateRow {
    pub name: String,
    pub mass_msun: f64,
    /// Position, au.
    pub r_au: Vec3,
    /// Velocity, au/day.
    pub v_au_day: Vec3,
}

/// Reads a barycentric state-vector CSV (columns `name,gm_au3_day2,mass_msun,x_au,y_au,z_au,
/// vx_au_day,vy_au_day,vz_au_day`; lines starting with `#` are comments).
pub fn read_state_csv(path: &Path) -> Result<Vec<StateRow>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let perr = |m: String| Error::Parse {
        file: path.to_path_buf(),
        message: m,
    };
    let mut rdr = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers = rdr.headers().map_err(|e| perr(e.to_string()))?.clone();
    let col = |n: &str| {
        headers
            .iter()
            .position(|h| h == n)
            .ok_or_else(|| perr(format!("missing column `{n}`")))
    };
    let ci = [
        col("name")?,
        col("mass_msun")?,
        col("x_au")?,
        col("y_au")?,
        col("z_au")?,
        col("vx_au_day")?,
        col("vy_au_day")?,
        col("vz_au_day")?,
    ];
    let mut rows = Vec::new();
    let mut seen = BTreeSet::new();
    for (line, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| perr(e.to_string()))?;
        let name = rec.get(ci[0]).unwrap_or("").to_string();
        if !seen.insert(name.clone()) {
            // Files may repeat a header block; skip exact repeats of a body.
            continue;
        }
        let mut x = [0.0; 7];
        for (j, c) in ci[1..].iter().enumerate() {
            let s = rec.get(*c).unwrap_or("");
            x[j] = s
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    perr(format!(
                        "row {} (\"{name}\"), column `{}`: \"{s}\" is not a finite number",
                        line + 1,
                        &headers[*c]
                    ))
                })?;
        }
        if x[0] <= 0.0 {
            return Err(perr(format!("row \"{name}\": mass_msun must be > 0")));
        }
        rows.push(StateRow {
            name,
            mass_msun: x[0],
            r_au: [x[1], x[2], x[3]],
            v_au_day: [x[4], x[5], x[6]],
        });
    }
    Ok(rows)
}

fn read_states_case(
    ctx: &Ctx,
    st: &toml::Table,
    body_arr: Option<&Vec<toml::Value>>,
) -> Result<(f64, (Vec3, Vec3), Vec<BodyConfig>)> {
    let mut t = Table::new(ctx, "states", st);
    let file = t.req_str("file")?;
    let central = t.opt_str("central")?;
    t.finish("file, central")?;
    let base = ctx.file.parent().unwrap_or(Path::new("."));
    let csv_path = base.join(file);
    let rows = read_state_csv(&csv_path).map_err(|e| match e {
        Error::Io { source, .. } => ctx.err(
            "states.file",
            format!("cannot read {}: {source}", csv_path.display()),
        ),
        other => other,
    })?;
    let ci = match central {
        None => 0,
        Some(c) => rows.iter().position(|r| r.name == c).ok_or_else(|| {
            ctx.err(
                "states.central",
                format!("no row named \"{c}\" in {}", csv_path.display()),
            )
        })?,
    };
    if rows.is_empty() {
        return Err(ctx.err("states.file", "the CSV has no rows"));
    }
    let star = &rows[ci];
    let ms = star.mass_msun;
    let yr = DAYS_PER_YEAR;
    let star_state = (star.r_au, scale(star.v_au_day, yr));
    // Per-body settings by row name.
    struct Extra {
        name: String,
        row: String,
        gr: bool,
        a: Option<f64>,
        radius: Option<f64>,
        spin: Option<SpinConfig>,
    }
    let mut extras: Vec<Extra> = Vec::new();
    for (i, v) in body_arr.into_iter().flatten().enumerate() {
        let toml::Value::Table(bt) = v else {
            return Err(ctx.err(&format!("body[{i}]"), "expected a table"));
        };
        let label = match bt.get("name") {
            Some(toml::Value::String(s)) => format!("body \"{s}\""),
            _ => format!("body[{i}]"),
        };
        let mut b = Table::new(ctx, label, bt);
        let name = b.req_str("name")?.to_string();
        validate_name(&b, &name)?;
        let row = b.opt_str("row")?.unwrap_or(&name).to_string();
        if !rows.iter().any(|r| r.name == row) || row == star.name {
            return Err(b.err(
                "row",
                format!(
                    "no body row \"{row}\" in {} (rows: {})",
                    csv_path.display(),
                    rows.iter()
                        .map(|r| r.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
        let gr = b.opt_bool("gr")?.unwrap_or(false);
        let a = b.opt_f64("a_au")?;
        if let Some(x) = a {
            check_range(&b, "a_au", x, x > 0.0, "> 0 au")?;
        }
        let radius = b.opt_f64("radius_rearth")?;
        if let Some(r) = radius {
            check_range(&b, "radius_rearth", r, r > 0.0, "> 0 Earth radii")?;
        }
        let spin = parse_spin(&mut b, radius.is_some())?;
        if extras.iter().any(|e| e.row == row) {
            return Err(b.err(
                "row",
                format!("row \"{row}\" is already used by another [[body]]"),
            ));
        }
        b.finish(STATE_BODY_KEYS)?;
        extras.push(Extra {
            name,
            row,
            gr,
            a,
            radius,
            spin,
        });
    }
    let mut bodies = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        if i == ci {
            continue;
        }
        let ex = extras.iter().find(|e| e.row == r.name);
        let name = ex.map(|e| e.name.clone()).unwrap_or_else(|| r.name.clone());
        let v = scale(r.v_au_day, yr);
        let rel_r = elements::sub(r.r_au, star_state.0);
        let rel_v = elements::sub(v, star_state.1);
        let mu = G_AU3_MSUN_YR2 * (ms + r.mass_msun);
        let el = elements::from_state(mu, rel_r, rel_v).ok_or_else(|| {
            ctx.err(
                "states.file",
                format!(
                    "row \"{}\": not on a bound orbit about \"{}\" (e >= 1)",
                    r.name, star.name
                ),
            )
        })?;
        bodies.push(BodyConfig {
            name,
            mass_msun: r.mass_msun,
            elements: el,
            state: Some((r.r_au, v)),
            secular_a_au: ex.and_then(|e| e.a),
            gr: ex.map(|e| e.gr).unwrap_or(false),
            radius_rearth: ex.and_then(|e| e.radius),
            spin: ex.and_then(|e| e.spin.clone()),
        });
    }
    Ok((ms, star_state, bodies))
}

/// Refuses orbits that cross in projection onto the reference plane (the radius of the
/// outer orbit falls below the inner one's at some longitude), and warns where the secular
/// expansions lose validity (apocentre of one beyond the pericentre of the next; e > 0.3).
fn check_crossing(ctx: &Ctx, bodies: &[BodyConfig], warnings: &mut Vec<String>) -> Result<()> {
    const N_LON: usize = 3600;
    let radius = |el: &Elements, lon: f64| {
        let f = lon - el.varpi;
        el.a_au * (1.0 - el.e * el.e) / (1.0 + el.e * f.cos())
    };
    for i in 0..bodies.len() {
        for j in (i + 1)..bodies.len() {
            let (bi, bj) = (&bodies[i], &bodies[j]);
            let (ei, ej) = (&bi.elements, &bj.elements);
            let (inner, outer, ni, no) = if ei.a_au < ej.a_au {
                (ei, ej, &bi.name, &bj.name)
            } else {
                (ej, ei, &bj.name, &bi.name)
            };
            let mut min_gap = f64::INFINITY;
            for s in 0..N_LON {
                let lon = s as f64 * std::f64::consts::TAU / N_LON as f64;
                min_gap = min_gap.min(radius(outer, lon) - radius(inner, lon));
            }
            if min_gap <= 0.0 {
                return Err(ctx.err(
                    &format!("body \"{no}\".e"),
                    format!(
                        "the orbits of \"{ni}\" (a = {} au, e = {}) and \"{no}\" (a = {} au, e = {}) \
                         cross: reduce the eccentricities so that the outer orbit stays outside \
                         the inner one at every longitude",
                        inner.a_au, inner.e, outer.a_au, outer.e
                    ),
                ));
            }
            if j == i + 1 && inner.a_au * (1.0 + inner.e) >= outer.a_au * (1.0 - outer.e) {
                warnings.push(format!(
                    "the apocentre of \"{ni}\" ({:.5} au) lies beyond the pericentre of \"{no}\" \
                     ({:.5} au): the secular expansion in e converges slowly here",
                    inner.a_au * (1.0 + inner.e),
                    outer.a_au * (1.0 - outer.e)
                ));
            }
        }
    }
    Ok(())
}
