//! VPLanet input files (`vpl.in` and its body files) read into a milank case file.
//!
//! VPLanet (Barnes et al. 2020, PASP 132, 024502) is the code of the seed paper: its DistOrb
//! module is the secular orbit model (`sOrbitModel rd4 | ll2`) and DistRot the obliquity
//! model. A run is a primary file (`vpl.in`: system name, units, span, output cadence,
//! `saBodyFiles`) and one file per body, the central body first. [`import`] reads them, maps
//! every DistOrb and DistRot option and the system options they depend on onto the keys of
//! a milank case (`docs/case-file.md`), and writes a commented case a person can edit,
//! with `[run] constants = "vplanet"` ([`crate::system::conventions`]) so that the same
//! numbers mean the same physics.
//!
//! # The file format (VPLanet's `src/options.c`)
//! A line is an option name and its values, separated by white space; `#` starts a
//! comment; an array option (`sa...`) continues on the next line when its last value is
//! `$`. Unit words are matched on their first letter, in any case (`sUnitMass`: g(ram),
//! k(g), s(olar), E(arth), J(upiter), N(eptune); `sUnitLength`: c(m), m, k(m), s(olar
//! radius), E(arth radius), J(upiter radius), A(U); `sUnitTime`: s(ec), d(ay), y(ear),
//! M(yr), G(yr); `sUnitAngle`: r(ad), d(eg)). Units set in `vpl.in` apply to every body
//! file unless the body file sets its own. VPLanet's defaults (no unit given) are grams,
//! cm, seconds and radians.
//!
//! # Negative values
//! For some options VPLanet reads a negative number as "this many of the option's own
//! unit" (`cNeg` / `dNeg` of the option in `src/options.c`), whatever the unit words say:
//!
//! | option | negative value means |
//! | --- | --- |
//! | `dMass` | Earth masses |
//! | `dRadius` | Earth radii |
//! | `dSemi` | au |
//! | `dRotPeriod` | days |
//!
//! For every other option read here a negative value is an error in VPLanet, and here:
//! `dRotRate`, `dStopTime`, `dOutputTime` must be non-negative; the angles `dObliquity`,
//! `dInc` must lie in [0, 180] deg (or [0, pi] rad) and `dLongA`, `dLongP`, `dArgP`,
//! `dPrecA` in [0, 360] deg (or [0, 2 pi]); `dEcc` and `dDynEllip` in [0, 1).
//!
//! # Mapping (option -> case key)
//! - `sSystemName` -> `name`; the central body's `dMass` -> `[star] mass_msun`.
//! - `dMass` (default 1 Earth mass) -> `mass_mearth`, `mass_mjup` or `mass_msun` in the unit
//!   the file used (kg, g and Neptune masses are converted to `mass_msun` with VPLanet's
//!   solar mass); `dSemi` -> `a_au`; `dEcc` -> `e`; `dInc` -> `inc_deg`; `dLongA` ->
//!   `longa_deg`; `dLongP`, or `dArgP` + `dLongA`, -> `varpi_deg`; `dMeanA` ->
//!   `mean_anomaly_deg`; `bGRCorr` -> `gr`.
//! - `sOrbitModel` (any body file; default rd4) -> `[run] model`; `bInvPlane 1` ->
//!   `plane = "invariable"`, else `"input"` (VPLanet's default 0). VPLanet's own invariable
//!   plane rotation (`inv_plane`) is not milank's smallest rotation; longitudes may differ
//!   by a constant.
//! - `dStopTime` with `bDoForward` -> `years`; with `bDoBackward` -> `-years`;
//!   `dOutputTime` -> `output_years`.
//! - A body with `distrot` gets `[body.spin]`: `dObliquity` (default 0) ->
//!   `obliquity_deg`; `dPrecA` (default 0) -> `precession_angle_deg` (VPLanet's precession
//!   angle has milank's origin: `Xobl = sin(eps) cos(pA)`, `Yobl = sin(eps) sin(pA)` are
//!   milank's zeta, xi, and both advance as +R(eps)); `dRotPeriod` (default 1 day) or
//!   `dRotRate` -> `rot_period_days`; `dRadius` (default 1 Earth radius) ->
//!   `radius_rearth`; `dSpecMomInertia` (default 0.33) -> `moi`; `bCalcDynEllip 1` -> no
//!   `j2` (VPLanet's hydrostatic scaling, the `vplanet` profile), else `dDynEllip` (default
//!   0.00328) -> `j2 = dDynEllip x moi` (DistRot's torque uses J2 / (C/MR^2));
//!   `bForcePrecRate 1` -> `forced_precession_arcsec_yr` from `dPrecRate` (rad/s, read
//!   without unit conversion; default 7.7261e-12).
//! - Options with no effect on DistOrb/DistRot results (output and log settings, VPLanet's
//!   step control `dEta` / `bVarDt` / `dTimeStep`: milank's integrators have their own
//!   error control) are listed in the case's header as not needed.
//! - Any other module in `saModules` (EqTide, POISE, stellar, ...) and any option this
//!   reader does not know are [`Unsupported`]: [`import`] fails unless they are dropped.
//!
//! # EqTide with DistOrb (and DistRot): a run with tides
//! Under RD4 (`sOrbitModel rd4`) every body with `eqtide` gets `[body.tides]` and the run
//! runs on the tidal RD4 orbit (`docs/case-file.md`, "Spin runs with tides"; VPLanet's
//! ApseLock, CassiniMulti/RD4); under LL2 only the one body with `eqtide`, `distorb` and
//! `distrot` does (VPLanet's CassiniStates is RD4), its tide acting on its spin alone.
//! `sTideModel` (any file, once; default `p2`) -> `[tides] model`; `bCalcDynEllip` ->
//! `dynamic_j2`; `dK2`, `dTidalQ` / `dTidalTau`, `dMaxLockDiff`, `bForceEqSpin` as for
//! EqTide alone (below); `saTidePerts` must name the star alone. A body with `distrot` keeps
//! its rotation and obliquity in `[body.spin]`; a body with `eqtide` and no `distrot` gets a
//! `[body.spin]` of EqTide's spin (`dRotPeriod`, `dObliquity`, `moi = dRadGyra^2`; milank
//! also precesses that axis, which VPLanet does not). The star's `eqtide` becomes
//! `[star.tides]` (`dK2`, the lag, `dRadGyra`, `dRotPeriod`, `dObliquity`, `dRadius`, held
//! fixed; its `saTidePerts` must name the tidal bodies) under RD4 when the star gives
//! `dRadius` and has no `stellar` (milank has no stellar evolution). These are
//! [`Unsupported`] (listed; the import needs dropping allowed):
//! - the star's `eqtide` and its options otherwise (`stellar` on the star, no `dRadius`,
//!   or LL2): the tide the planets raise on the star;
//! - a distrot body's `dRadGyra` when `dRadGyra^2` is not `dSpecMomInertia`: VPLanet's EqTide
//!   puts `C/MR^2 = dRadGyra^2` in the spin's angular momentum and DistRot
//!   `dSpecMomInertia` in the precession constant; milank's spin has one `moi` (imported
//!   from `dSpecMomInertia`), so its tidal rates are `dRadGyra^2 / moi` times VPLanet's
//!   (scaling `k2` by `moi / dRadGyra^2` gives VPLanet's rates: `tests/peers_vplanet_tides.rs`).
//!
//! Under LL2, eqtide on a body without distrot, or on two distrot bodies, stays an
//! unsupported module.
//!
//! # EqTide alone: a tides case
//! A system whose body files use `eqtide` and neither `distorb` nor `distrot` (VPLanet's
//! TideLock example) is a star and one planet under tides alone: it is read into a tides
//! case (`[tides]`, [`super::tides`], for `milank tides`), with `constants = "vplanet"`
//! (EqTide's `G M`: [`crate::system::Constants::eqtide_mass_scale`]). Exactly two body
//! files, both with `eqtide`, each naming the other in `saTidePerts`; forward runs only.
//!
//! | option | case key | rule (VPLanet's `src/eqtide.c`, `src/body.c`) |
//! | --- | --- | --- |
//! | `sTideModel` (either body file, once; default `p2`) | `[tides] model` | `p2` -> `"cpl"`, `t8` -> `"ctl"`; `DB15` refused |
//! | `dStopTime`, `dOutputTime` | `years`, `output_years` | as above |
//! | star `dMass` | `[star] mass_msun` | negative = Earth masses |
//! | star `dRadius` (required) | `[star] radius_au` | negative = Earth radii, else the file's length unit |
//! | planet `dMass`, `dSemi`, `dEcc` | `mass_*`, `a_au`, `e` | as above |
//! | planet `dRadius` or `sMassRad sotin07` | `radius_rearth` | negative = Earth radii; `sotin07`: `(M/M_E)^0.272` (Sotin et al. 2007, Icarus 191, 337; `fdMassToRad_Sotin07`); other relations refused |
//! | `dK2` (default 1) | `k2` | non-negative |
//! | `dTidalQ` (default 1e6) | `tidal_q` (CPL) | non-negative (milank: > 0) |
//! | `dTidalTau` (default 1 s) | `tidal_tau_s` (CTL) | negative = seconds; positive = the file's time unit (`ReadTidalTau`) |
//! | `dRadGyra` (required here) | `rad_gyra` | |
//! | `dRotPeriod` / `dRotRate`, `dObliquity` | `rot_period_days`, `obliquity_deg` | as for DistRot; defaults 1 day, 0 |
//! | `dMaxLockDiff` (default 0: never locks) | `max_lock_diff` | any body file, not `vpl.in` (`ReadMaxLockDiff`) |
//! | `bForceEqSpin` | `force_eq_spin` | |
//! | `saTidePerts` | (checked) | must name the other body alone |
//!
//! The lag of the other model (`dTidalTau` under CPL, `dTidalQ` under CTL) is named in the
//! case as not used; other EqTide options (ocean and envelope tides, `bFixOrbit`, ...) are
//! [`Unsupported`].

use std::path::{Path, PathBuf};

use super::reader::{Ctx, Table};
use crate::constants::{ARCSEC_PER_RAD, AU_M, DAYS_PER_YEAR, REARTH_M};
use crate::error::{Error, Result};
use crate::io::vplanet_forward::ForwardLayout;
use crate::system::conventions::{
    VPLANET_MEARTH_KG, VPLANET_MJUP_KG, VPLANET_MNEP_KG, VPLANET_MSUN_KG, VPLANET_RJUP_M,
    VPLANET_RSUN_M,
};

/// Seconds per (Julian) year, VPLanet's `YEARSEC`.
const YEAR_S: f64 = DAYS_PER_YEAR * 86_400.0;

/// The first line of every case this module writes (the mark that milank wrote the file).
pub const HEADER: &str = "# milank case imported from VPLanet input files by `milank import`";

/// One option line of a VPLanet input file.
#[derive(Debug, Clone, PartialEq)]
struct Opt {
    name: String,
    values: Vec<String>,
    line: usize,
}

/// A VPLanet input file, its options in file order.
#[derive(Debug, Clone)]
struct InFile {
    path: PathBuf,
    opts: Vec<Opt>,
    /// Indices of the options read (the rest are reported).
    used: std::cell::RefCell<Vec<bool>>,
}

/// Something of the input milank does not model.
#[derive(Debug, Clone, PartialEq)]
pub struct Unsupported {
    /// The file.
    pub file: PathBuf,
    /// The option (or `saModules <module>`).
    pub item: String,
    /// What a milank run loses without it.
    pub lost: String,
}

/// The result of an import.
#[derive(Debug, Clone)]
pub struct Import {
    /// The case file's text.
    pub toml: String,
    /// What was dropped (empty unless dropping was allowed).
    pub dropped: Vec<Unsupported>,
    /// The system name (`sSystemName`), which names VPLanet's output files.
    pub system_name: String,
    /// Every file read: the primary input and the body files of `saBodyFiles` (an output
    /// must be none of them).
    pub inputs: Vec<std::path::PathBuf>,
}

/// What each module that milank does not have would have done.
fn module_loss(m: &str) -> String {
    let what = match m {
        "eqtide" => "tidal evolution of rotation, semi-major axis and eccentricity (tidal locking, tidal heating): imported under RD4 for every body with eqtide (`[tides]`, `[body.tides]`; the tidal RD4 orbit), under LL2 only as the tide of the star on the spin of the one body with eqtide and distrot, or as an EqTide system of a star and one planet alone (a tides case, for `milank tides`); under LL2 the tides on several bodies and on a body without distrot, and every tide's change of the orbit, are not modelled",
        "stellar" => "stellar evolution (radius, luminosity, rotation of the star)",
        "poise" => "the energy-balance climate and ice sheets",
        "atmesc" => "atmospheric escape",
        "radheat" | "thermint" | "magmoc" => "interior heating and thermal evolution",
        "binary" => "circumbinary orbits",
        "galhabit" => "galactic tides and stellar encounters",
        "spinbody" => "the N-body orbit integration of VPLanet (use milank's model = \"nbody\" instead)",
        "flare" => "stellar flares",
        _ => "a VPLanet module unknown to this importer",
    };
    format!("module {m}: {what}")
}

/// Options that change nothing in a DistOrb/DistRot run (output, logging, step control,
/// settings of quantities DistOrb/DistRot never read); listed as not needed.
const INERT: &[&str] = &[
    "iVerbose",
    "bOverwrite",
    "bDoLog",
    "iDigits",
    "dMinValue",
    "sUnitTemp",
    "sColor",
    "iSciNot",
    "saOutputOrder",
    "saGridOutput",
    "bOutputLapl",
    "bOutputEigen",
    "dEta",
    "bVarDt",
    "dTimeStep",
    "dDfcrit",
    "dRadGyra",
    "dAge",
    "bHaltHillStab",
    "bHaltCloseEnc",
    "bOverrideMaxEcc",
    "dHaltMaxEcc",
];

/// Options of a body without DistRot that VPLanet reads but DistOrb never uses (DistRot's
/// own options on a body without DistRot are ignored by VPLanet too).
const NOT_DISTROT_BODY_INERT: &[&str] = &[
    "dRadius",
    "dRotPeriod",
    "dRotRate",
    "dObliquity",
    "dPrecA",
    "bCalcDynEllip",
    "dDynEllip",
    "bForcePrecRate",
    "dPrecRate",
    "dSpecMomInertia",
];

impl InFile {
    fn read(path: &Path) -> Result<InFile> {
        let text = crate::io::read_text(path, "VPLanet input file", crate::io::MAX_CASE_BYTES)?;
        let mut opts: Vec<Opt> = Vec::new();
        let mut continuing = false;
        for (i, raw) in text.lines().enumerate() {
            let code = raw.split('#').next().unwrap_or("");
            let mut toks: Vec<String> = code.split_whitespace().map(String::from).collect();
            let more = match toks.last_mut() {
                Some(t) if t.ends_with('$') => {
                    t.pop();
                    if t.is_empty() {
                        toks.pop();
                    }
                    true
                }
                _ => false,
            };
            if continuing {
                if let Some(o) = opts.last_mut() {
                    o.values.extend(toks);
                }
            } else if let Some((name, vals)) = toks.split_first() {
                opts.push(Opt {
                    name: name.clone(),
                    values: vals.to_vec(),
                    line: i + 1,
                });
            }
            continuing = more;
        }
        let n = opts.len();
        Ok(InFile {
            path: path.to_path_buf(),
            opts,
            used: std::cell::RefCell::new(vec![false; n]),
        })
    }

    fn err(&self, o: &Opt, message: impl Into<String>) -> Error {
        Error::Config {
            file: self.path.clone(),
            key: format!("{} (line {})", o.name, o.line),
            message: message.into(),
        }
    }

    /// The option `name` (marked as read); a repeated option is an error, as in VPLanet.
    fn get(&self, name: &str) -> Result<Option<&Opt>> {
        let mut found: Option<(usize, &Opt)> = None;
        for (i, o) in self.opts.iter().enumerate() {
            if o.name == name {
                if found.is_some() {
                    return Err(self.err(o, "given twice in this file"));
                }
                found = Some((i, o));
            }
        }
        if let Some((i, _)) = found {
            self.used.borrow_mut()[i] = true;
        }
        Ok(found.map(|(_, o)| o))
    }

    fn one<'a>(&self, o: &'a Opt) -> Result<&'a str> {
        match o.values.as_slice() {
            [v] => Ok(v),
            _ => Err(self.err(o, format!("expected one value, found {}", o.values.len()))),
        }
    }

    fn num(&self, name: &str) -> Result<Option<(f64, &Opt)>> {
        let Some(o) = self.get(name)? else {
            return Ok(None);
        };
        let v = self.one(o)?;
        match v.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(Some((x, o))),
            _ => Err(self.err(o, format!("\"{v}\" is not a finite number"))),
        }
    }

    fn flag(&self, name: &str) -> Result<Option<bool>> {
        let Some(o) = self.get(name)? else {
            return Ok(None);
        };
        match self.one(o)? {
            "1" => Ok(Some(true)),
            "0" => Ok(Some(false)),
            v => Err(self.err(o, format!("\"{v}\" is not a boolean (0 or 1)"))),
        }
    }

    fn string(&self, name: &str) -> Result<Option<(String, &Opt)>> {
        match self.get(name)? {
            None => Ok(None),
            Some(o) => Ok(Some((self.one(o)?.to_string(), o))),
        }
    }

    /// Options never read, in file order.
    fn unread(&self) -> Vec<&Opt> {
        let used = self.used.borrow();
        self.opts
            .iter()
            .zip(used.iter())
            .filter(|(_, u)| !**u)
            .map(|(o, _)| o)
            .collect()
    }
}

/// Units of one file (VPLanet's `CONTROL.Units`), as factors to SI.
#[derive(Debug, Clone, Copy)]
struct Units {
    /// (factor to kg, the word's first letter).
    mass: (f64, char),
    length_m: f64,
    time_s: f64,
    /// Angles in degrees (else radians).
    degrees: bool,
}

impl Default for Units {
    fn default() -> Self {
        // VPLanet's defaults: grams, cm, seconds, radians.
        Units {
            mass: (1e-3, 'g'),
            length_m: 0.01,
            time_s: 1.0,
            degrees: false,
        }
    }
}

fn first_letter(f: &InFile, o: &Opt) -> Result<char> {
    f.one(o)?
        .chars()
        .next()
        .map(|c| c.to_ascii_lowercase())
        .ok_or_else(|| f.err(o, "empty unit"))
}

impl Units {
    /// `base` with the unit options of `f` applied.
    fn read(f: &InFile, base: Units) -> Result<Units> {
        let mut u = base;
        if let Some(o) = f.get("sUnitMass")? {
            u.mass = match first_letter(f, o)? {
                'g' => (1e-3, 'g'),
                'k' => (1.0, 'k'),
                's' => (VPLANET_MSUN_KG, 's'),
                'e' => (VPLANET_MEARTH_KG, 'e'),
                'j' => (VPLANET_MJUP_KG, 'j'),
                'n' => (VPLANET_MNEP_KG, 'n'),
                _ => return Err(f.err(o, "not one of gram, kg, solar, Earth, Jupiter, Neptune")),
            };
        }
        if let Some(o) = f.get("sUnitLength")? {
            u.length_m = match first_letter(f, o)? {
                'c' => 0.01,
                'm' => 1.0,
                'k' => 1e3,
                's' => VPLANET_RSUN_M,
                'e' => REARTH_M,
                'j' => VPLANET_RJUP_M,
                'a' => AU_M,
                _ => return Err(f.err(o, "not one of cm, m, km, solar, Earth, Jupiter, AU")),
            };
        }
        if let Some(o) = f.get("sUnitTime")? {
            u.time_s = match first_letter(f, o)? {
                's' => 1.0,
                'd' => 86_400.0,
                'y' => YEAR_S,
                'm' => 1e6 * YEAR_S,
                'g' => 1e9 * YEAR_S,
                _ => return Err(f.err(o, "not one of seconds, days, years, Myr, Gyr")),
            };
        }
        if let Some(o) = f.get("sUnitAngle")? {
            u.degrees = match first_letter(f, o)? {
                'r' => false,
                'd' => true,
                _ => return Err(f.err(o, "not one of radians, degrees")),
            };
        }
        Ok(u)
    }
}

/// An angle option in degrees, checked against [0, max_deg] in the file's unit.
fn angle_deg(f: &InFile, u: &Units, name: &str, max_deg: f64) -> Result<Option<f64>> {
    let Some((v, o)) = f.num(name)? else {
        return Ok(None);
    };
    let deg = if u.degrees { v } else { v.to_degrees() };
    if !(0.0..=max_deg * (1.0 + 1e-12)).contains(&deg) {
        return Err(f.err(
            o,
            format!("{v} is outside [0, {max_deg}] deg in the file's angle unit"),
        ));
    }
    Ok(Some(deg))
}

/// A non-negative option (negative is an error in VPLanet).
fn non_negative(f: &InFile, name: &str) -> Result<Option<f64>> {
    match f.num(name)? {
        Some((v, o)) if v < 0.0 => Err(f.err(o, format!("{v}: must be non-negative"))),
        other => Ok(other.map(|(v, _)| v)),
    }
}

/// A mass as a case key and value, in the unit the file used.
fn mass_key(f: &InFile, u: &Units) -> Result<(&'static str, f64, String)> {
    let Some((v, _)) = f.num("dMass")? else {
        return Ok((
            "mass_mearth",
            1.0,
            "dMass absent: VPLanet's default, 1 Earth mass".into(),
        ));
    };
    if v < 0.0 {
        return Ok((
            "mass_mearth",
            -v,
            format!("dMass {}: negative = Earth masses", fv(v)),
        ));
    }
    let note = format!("dMass {}", fv(v));
    Ok(match u.mass.1 {
        's' => ("mass_msun", v, note + " (solar masses)"),
        'e' => ("mass_mearth", v, note + " (Earth masses)"),
        'j' => ("mass_mjup", v, note + " (Jupiter masses)"),
        _ => (
            "mass_msun",
            v * u.mass.0 / VPLANET_MSUN_KG,
            note + " in the file's mass unit, over VPLanet's solar mass",
        ),
    })
}

/// A length option in au (negative = au) or Earth radii (negative = Earth radii).
fn length(f: &InFile, u: &Units, name: &str, neg_m: f64, out_m: f64) -> Result<Option<f64>> {
    Ok(f.num(name)?.map(|(v, _)| {
        if v < 0.0 {
            -v * neg_m / out_m
        } else {
            v * u.length_m / out_m
        }
    }))
}

/// TOML float (always with a point or an exponent).
fn fv(x: f64) -> String {
    format!("{x:?}")
}

/// One imported body.
struct Body {
    name: String,
    a_au: f64,
    lines: Vec<String>,
    /// Its `saOutputOrder`.
    output_order: Option<Vec<String>>,
    /// `[tides]` of its tide on its spin: the model and `dynamic_j2`.
    tides: Option<(&'static str, bool)>,
}

/// The central body of a run whose eqtide bodies get `[body.tides]`: its file and name,
/// the tidal bodies' names and the tide model of the run.
struct TideStar<'a> {
    file: &'a InFile,
    name: String,
    bodies: Vec<String>,
    model: &'static str,
}

/// What the body files say about the run as a whole.
#[derive(Default)]
struct RunBits {
    model: Option<(String, PathBuf)>,
    inv_plane: Option<bool>,
}

fn read_body(
    f: &InFile,
    u: &Units,
    run: &mut RunBits,
    tide: Option<&TideStar>,
    out: &mut Vec<Unsupported>,
) -> Result<Body> {
    let name = match f.string("sName")? {
        Some((n, _)) => n,
        None => {
            return Err(Error::Config {
                file: f.path.clone(),
                key: "sName".into(),
                message: "missing: every body file needs a name".into(),
            })
        }
    };
    let has_rot = read_modules(f, &name, tide.is_some(), out)?;
    let mut tides = None;
    let output_order = f.get("saOutputOrder")?.map(|o| o.values.clone());
    let mut l = vec![
        String::new(),
        "[[body]]".to_string(),
        format!("name = {name:?}"),
    ];
    let a = orbit_lines(f, u, &mut l)?;
    read_run_bits(f, run)?;
    let radius = length(f, u, "dRadius", REARTH_M, REARTH_M)?;
    let period = rot_period_days(f, u)?;
    let obliquity = angle_deg(f, u, "dObliquity", 180.0)?;
    if has_rot || tide.is_some() {
        let r = radius.unwrap_or(1.0);
        l.push(format!(
            "radius_rearth = {}{}",
            fv(r),
            if radius.is_none() {
                "    # dRadius absent: VPLanet's default, 1 Earth radius"
            } else {
                ""
            }
        ));
        if has_rot {
            l.extend(spin_lines(f, u, obliquity, period)?);
        } else {
            l.extend(eqtide_spin_lines(f, obliquity, period)?);
        }
        if let Some(ts) = tide {
            let (lines, model) = spin_tide_lines(f, u, ts, out)?;
            l.extend(lines);
            tides = Some((model, f.flag("bCalcDynEllip")?.unwrap_or(false)));
        }
    }
    Ok(Body {
        name,
        a_au: a,
        lines: l,
        output_order,
        tides,
    })
}

/// A body file's `saModules`: every module other than distorb and distrot (and eqtide, when
/// `tidal`: the body's tide on its spin is imported) is listed as not modelled; a body
/// without distorb is refused. Returns whether it has distrot.
fn read_modules(f: &InFile, name: &str, tidal: bool, out: &mut Vec<Unsupported>) -> Result<bool> {
    let modules: Vec<String> = match f.get("saModules")? {
        Some(o) => o.values.iter().map(|m| m.to_ascii_lowercase()).collect(),
        None => Vec::new(),
    };
    for m in &modules {
        if m != "distorb" && m != "distrot" && !(tidal && m == "eqtide") {
            out.push(Unsupported {
                file: f.path.clone(),
                item: format!("saModules {m}"),
                lost: module_loss(m),
            });
        }
    }
    if !modules.iter().any(|m| m == "distorb") {
        return Err(Error::Config {
            file: f.path.clone(),
            key: "saModules".into(),
            message: format!(
                "body \"{name}\" has no distorb: milank evolves every body's orbit \
                 (DistOrb), so a body VPLanet keeps fixed cannot be imported"
            ),
        });
    }
    Ok(modules.iter().any(|m| m == "distrot"))
}

/// The case lines of a body's mass and orbital elements (and its GR flag); returns its
/// semi-major axis, au.
fn orbit_lines(f: &InFile, u: &Units, l: &mut Vec<String>) -> Result<f64> {
    let (mk, mv, mnote) = mass_key(f, u)?;
    l.push(format!("{mk} = {}    # {mnote}", fv(mv)));
    let a = length(f, u, "dSemi", AU_M, AU_M)?.ok_or_else(|| Error::Config {
        file: f.path.clone(),
        key: "dSemi".into(),
        message: "missing: the semi-major axis (negative = au)".into(),
    })?;
    l.push(format!("a_au = {}", fv(a)));
    let e = match f.num("dEcc")? {
        Some((e, o)) if !(0.0..1.0).contains(&e) => {
            return Err(f.err(o, format!("{e} is outside [0, 1)")))
        }
        Some((e, _)) => e,
        None => 0.0,
    };
    l.push(format!("e = {}", fv(e)));
    let inc = angle_deg(f, u, "dInc", 180.0)?.unwrap_or(0.0);
    l.push(format!("inc_deg = {}", fv(inc)));
    let longa = angle_deg(f, u, "dLongA", 360.0)?.unwrap_or(0.0);
    l.push(format!("longa_deg = {}", fv(longa)));
    l.push(varpi_line(f, u, longa)?);
    if let Some(m) = angle_deg(f, u, "dMeanA", 360.0)? {
        l.push(format!(
            "mean_anomaly_deg = {}    # not used by the secular models",
            fv(m)
        ));
    }
    let gr = f.flag("bGRCorr")?.unwrap_or(false);
    l.push(format!("gr = {gr}"));
    Ok(a)
}

/// The `varpi_deg` line: `dLongP`, or `dArgP + dLongA` (not both).
fn varpi_line(f: &InFile, u: &Units, longa: f64) -> Result<String> {
    let longp = angle_deg(f, u, "dLongP", 360.0)?;
    let argp = angle_deg(f, u, "dArgP", 360.0)?;
    match (longp, argp) {
        (Some(_), Some(_)) => {
            let o = f.get("dArgP")?.expect("read above");
            Err(f.err(o, "give dLongP or dArgP, not both"))
        }
        (Some(p), None) => Ok(format!("varpi_deg = {}", fv(p))),
        (None, w) => {
            let w = w.unwrap_or(0.0);
            let p = (w + longa).rem_euclid(360.0);
            Ok(format!(
                "varpi_deg = {}    # dArgP {} + dLongA {}",
                fv(p),
                fv(w),
                fv(longa)
            ))
        }
    }
}

/// What a body file says of the whole run: `sOrbitModel` (one per run) and `bInvPlane`.
fn read_run_bits(f: &InFile, run: &mut RunBits) -> Result<()> {
    if let Some((m, o)) = f.string("sOrbitModel")? {
        let m = m.to_ascii_lowercase();
        let m = if m.starts_with("ll2") {
            "ll2"
        } else if m.starts_with("rd4") {
            "rd4"
        } else {
            return Err(f.err(o, format!("\"{m}\" is not one of ll2, rd4")));
        };
        match &run.model {
            Some((prev, pf)) if prev != m => {
                return Err(f.err(
                    o,
                    format!(
                        "{m}, but {} says {prev}: one orbit model per run",
                        pf.display()
                    ),
                ))
            }
            _ => run.model = Some((m.to_string(), f.path.clone())),
        }
    }
    if let Some(b) = f.flag("bInvPlane")? {
        run.inv_plane = Some(run.inv_plane.unwrap_or(false) || b);
    }
    Ok(())
}

/// `dRotPeriod` (negative = days) or `dRotRate` (per the file's time unit) in days;
/// VPLanet's default is 1 day.
fn rot_period_days(f: &InFile, u: &Units) -> Result<(f64, String)> {
    let per = f.num("dRotPeriod")?;
    let rate = non_negative(f, "dRotRate")?;
    match (per, rate) {
        (Some(_), Some(_)) => {
            let o = f.get("dRotRate")?.expect("read above");
            Err(f.err(o, "give dRotPeriod or dRotRate, not both"))
        }
        (Some((p, o)), None) => {
            let d = if p < 0.0 { -p } else { p * u.time_s / 86_400.0 };
            if d <= 0.0 {
                return Err(f.err(o, "the rotation period must not be 0"));
            }
            let how = if p < 0.0 {
                "negative = days"
            } else {
                "in the file's time unit"
            };
            Ok((d, format!("dRotPeriod {}: {how}", fv(p))))
        }
        (None, Some(w)) => {
            if w == 0.0 {
                let o = f.get("dRotRate")?.expect("read above");
                return Err(f.err(o, "the rotation rate must not be 0"));
            }
            let rad_s = w / u.time_s;
            Ok((
                std::f64::consts::TAU / rad_s / 86_400.0,
                format!("dRotRate {w} rad per the file's time unit: 2 pi / rate"),
            ))
        }
        (None, None) => Ok((1.0, "dRotPeriod absent: VPLanet's default, 1 day".into())),
    }
}

/// The `[body.spin]` table of a body with eqtide and without distrot (its tide needs a
/// spin): EqTide's rotation period and obliquity, `moi = dRadGyra^2` (EqTide's `C/MR^2`),
/// `J2` hydrostatic. milank's spin solver also precesses this axis (DistRot), which VPLanet
/// does not; at zero obliquity on coplanar orbits the axis stays on the orbit normal.
fn eqtide_spin_lines(
    f: &InFile,
    obliquity: Option<f64>,
    (period, period_note): (f64, String),
) -> Result<Vec<String>> {
    let Some((rg, o)) = f.num("dRadGyra")? else {
        return Err(file_err(
            f,
            "dRadGyra",
            "missing: the radius of gyration of a tidal body (the import does not assume a \
             default)",
        ));
    };
    if !(rg > 0.0 && rg <= 1.0) {
        return Err(f.err(o, format!("{rg} is outside (0, 1]")));
    }
    Ok(vec![
        String::new(),
        "[body.spin]    # EqTide's spin (no distrot in VPLanet: milank also precesses the axis)"
            .to_string(),
        format!(
            "obliquity_deg = {}    # dObliquity",
            fv(obliquity.unwrap_or(0.0))
        ),
        "precession_angle_deg = 0.0".to_string(),
        format!("rot_period_days = {}    # {period_note}", fv(period)),
        format!("moi = {}    # dRadGyra^2 (EqTide's C/MR^2)", fv(rg * rg)),
    ])
}

/// The `[body.spin]` table of a DistRot body.
fn spin_lines(
    f: &InFile,
    u: &Units,
    obliquity: Option<f64>,
    (period, period_note): (f64, String),
) -> Result<Vec<String>> {
    let mut l = vec![String::new(), "[body.spin]".to_string()];
    l.push(format!("obliquity_deg = {}", fv(obliquity.unwrap_or(0.0))));
    let psi = angle_deg(f, u, "dPrecA", 360.0)?.unwrap_or(0.0);
    l.push(format!(
        "precession_angle_deg = {}    # dPrecA: VPLanet's precession angle, milank's psi",
        fv(psi)
    ));
    l.push(format!(
        "rot_period_days = {}    # {period_note}",
        fv(period)
    ));
    let moi = match f.num("dSpecMomInertia")? {
        Some((m, o)) if !(m > 0.0 && m <= 1.0) => {
            return Err(f.err(o, format!("{m} is outside (0, 1]")))
        }
        Some((m, _)) => m,
        None => 0.33,
    };
    l.push(format!(
        "moi = {}    # dSpecMomInertia (VPLanet's default 0.33)",
        fv(moi)
    ));
    let calc = f.flag("bCalcDynEllip")?.unwrap_or(false);
    let dyn_ellip = match f.num("dDynEllip")? {
        Some((d, o)) if !(0.0..1.0).contains(&d) => {
            return Err(f.err(o, format!("{d} is outside [0, 1)")))
        }
        other => other.map(|(d, _)| d),
    };
    if calc {
        l.push(
            "# j2: hydrostatic (bCalcDynEllip 1), with VPLanet's reference values \
             ([run] constants = \"vplanet\")"
                .to_string(),
        );
    } else {
        let d = dyn_ellip.unwrap_or(0.00328);
        let src = if dyn_ellip.is_some() {
            "dDynEllip"
        } else {
            "VPLanet's default dDynEllip"
        };
        l.push(format!("j2 = {}    # {src} {} x moi", fv(d * moi), fv(d)));
    }
    if f.flag("bForcePrecRate")?.unwrap_or(false) {
        let rate = f.num("dPrecRate")?.map(|(r, _)| r).unwrap_or(7.7261e-12);
        l.push(format!(
            "forced_precession_arcsec_yr = {}    # dPrecRate {} rad/s",
            fv(rate * ARCSEC_PER_RAD * YEAR_S),
            fv(rate)
        ));
    } else {
        // Read (and so not reported) even when unused, as VPLanet does.
        f.num("dPrecRate")?;
    }
    Ok(l)
}

/// The span of the run in years (negative backwards) and the cadence, from `vpl.in`.
fn span(f: &InFile, u: &Units, out: &mut Vec<Unsupported>) -> Result<(f64, f64)> {
    let fwd = f.flag("bDoForward")?.unwrap_or(false);
    let back = f.flag("bDoBackward")?.unwrap_or(false);
    let stop =
        non_negative(f, "dStopTime")?.unwrap_or(10.0 * YEAR_S / u.time_s) * u.time_s / YEAR_S;
    let every = non_negative(f, "dOutputTime")?.unwrap_or(YEAR_S / u.time_s) * u.time_s / YEAR_S;
    let years = match (fwd, back) {
        (true, false) => stop,
        (false, true) => -stop,
        (true, true) => {
            out.push(Unsupported {
                file: f.path.clone(),
                item: "bDoBackward".into(),
                lost: "the backward half of a run in both directions (milank runs one way; \
                       the import keeps the forward run)"
                    .into(),
            });
            stop
        }
        (false, false) => {
            return Err(Error::Config {
                file: f.path.clone(),
                key: "bDoForward".into(),
                message: "neither bDoForward nor bDoBackward is 1: VPLanet would not evolve \
                          this system"
                    .into(),
            })
        }
    };
    Ok((years, every))
}

/// Reads `vpl_in` and its body files into a case. Unsupported modules and options make it
/// fail (an [`Error::Config`] listing them all) unless `drop_unsupported`, when they are
/// returned in [`Import::dropped`] and named in the case's header.
pub fn import(vpl_in: &Path, drop_unsupported: bool) -> Result<Import> {
    let primary = InFile::read(vpl_in)?;
    let units = Units::read(&primary, Units::default())?;
    let name = primary
        .string("sSystemName")?
        .map(|(s, _)| s)
        .unwrap_or_else(|| "system".to_string());
    let files = match primary.get("saBodyFiles")? {
        Some(o) if o.values.len() >= 2 => o.values.clone(),
        _ => {
            return Err(Error::Config {
                file: vpl_in.to_path_buf(),
                key: "saBodyFiles".into(),
                message: "needs the central body's file and at least one body file".into(),
            })
        }
    };
    let mut unsupported = Vec::new();
    let (years, output_years) = span(&primary, &units, &mut unsupported)?;
    let dir = vpl_in.parent().unwrap_or(Path::new("."));
    let all = files
        .iter()
        .map(|f| InFile::read(&dir.join(f)))
        .collect::<Result<Vec<_>>>()?;
    // EqTide alone (no DistOrb/DistRot anywhere) is a tides case; mixed with them, the
    // coupling is not modelled and EqTide is an unsupported module (`module_loss`).
    let has = |m: &str| all.iter().any(|f| modules_of(f).iter().any(|x| x == m));
    if has("eqtide") && !has("distorb") && !has("distrot") {
        return import_eqtide(
            vpl_in,
            &primary,
            units,
            &name,
            &files,
            &all,
            (years, output_years),
            unsupported,
            drop_unsupported,
        );
    }
    let rd4 = all[1..].iter().any(orbit_model_is_rd4);
    let tidal = tidal_bodies(&all[1..], rd4);
    let star = read_star(&dir.join(&files[0]), units, &tidal, &mut unsupported)?;
    let body_refs: Vec<&InFile> = all[1..]
        .iter()
        .filter(|f| tidal.contains(&body_name(f)))
        .collect();
    let model = if tidal.is_empty() {
        "cpl"
    } else {
        tide_model_of(
            &std::iter::once(&star.file)
                .chain(body_refs)
                .collect::<Vec<_>>(),
        )?
    };
    let ts = (!tidal.is_empty()).then(|| TideStar {
        file: &star.file,
        name: star.name.clone(),
        bodies: tidal.clone(),
        model,
    });
    let star_tide = match &ts {
        Some(ts) if rd4 => star_tide_lines(ts, units, &mut unsupported)?,
        _ => None,
    };
    let first = (star.name.clone(), files[0].clone());
    let (run, mut bodies, body_files, names) =
        read_bodies(vpl_in, &files, units, first, ts.as_ref(), &mut unsupported)?;
    let inert = sort_unread(&primary, &star.file, &body_files, &mut unsupported);
    if !unsupported.is_empty() && !drop_unsupported {
        return Err(unsupported_error(vpl_in, &unsupported));
    }
    bodies.sort_by(|a, b| a.a_au.total_cmp(&b.a_au));
    let mut t = header_lines(vpl_in, &inert, &unsupported);
    t.push(String::new());
    t.push(format!("name = {name:?}"));
    t.push(String::new());
    t.push("[star]".into());
    t.push(format!("mass_msun = {}", fv(star.mass_msun)));
    t.extend(star_tide.unwrap_or_default());
    for b in &bodies {
        t.extend(b.lines.iter().cloned());
    }
    t.extend(run_lines(&run, years, output_years));
    t.extend(tides_table_lines(&bodies));
    t.extend(layout_lines(&name, &units, &names, &bodies));
    let toml = t.join("\n") + "\n";
    // The text must be a valid case: read it back before anyone writes it.
    crate::case::Case::from_str(&toml, Path::new("imported case"), &Default::default())?;
    let mut inputs = vec![vpl_in.to_path_buf()];
    inputs.extend(files.iter().map(|f| dir.join(f)));
    Ok(Import {
        toml,
        dropped: unsupported,
        system_name: name,
        inputs,
    })
}

/// The central body's file: its mass and name; its modules are all listed as not modelled.
struct StarFile {
    file: InFile,
    name: String,
    mass_msun: f64,
}

/// The body files after the central body's, read in `saBodyFiles` order (`first`: the
/// central body's name and file); the one with eqtide and distrot gets `ts`'s tide. Returns
/// what they say of the run, the bodies, their files and every (name, file).
#[allow(clippy::type_complexity)]
fn read_bodies(
    vpl_in: &Path,
    files: &[String],
    units: Units,
    first: (String, String),
    ts: Option<&TideStar>,
    unsupported: &mut Vec<Unsupported>,
) -> Result<(RunBits, Vec<Body>, Vec<InFile>, Vec<(String, String)>)> {
    let dir = vpl_in.parent().unwrap_or(Path::new("."));
    let mut run = RunBits::default();
    let (mut bodies, mut body_files, mut names) = (Vec::new(), Vec::new(), vec![first]);
    for fname in &files[1..] {
        let f = InFile::read(&dir.join(fname))?;
        let u = Units::read(&f, units)?;
        let tide = ts.filter(|t| t.bodies.contains(&body_name(&f)));
        let b = read_body(&f, &u, &mut run, tide, unsupported)?;
        check_new_body(vpl_in, &names, fname, &b.name)?;
        names.push((b.name.clone(), fname.clone()));
        bodies.push(b);
        body_files.push(f);
    }
    Ok((run, bodies, body_files, names))
}

/// `[tides]` of a case whose body has `[body.tides]` (none otherwise).
fn tides_table_lines(bodies: &[Body]) -> Vec<String> {
    let Some((model, dynamic)) = bodies.iter().find_map(|b| b.tides) else {
        return Vec::new();
    };
    vec![
        String::new(),
        "[tides]    # the tides of the bodies with [body.tides] (and [star.tides])".into(),
        format!("model = {model:?}    # sTideModel"),
        format!("dynamic_j2 = {dynamic}    # bCalcDynEllip"),
    ]
}

/// Whether a body file has eqtide and distrot (its tide acts on its spin).
fn is_tidal_spin(f: &InFile) -> bool {
    let m = modules_of(f);
    m.iter().any(|x| x == "eqtide") && m.iter().any(|x| x == "distrot")
}

/// The bodies whose tides are imported: under RD4 every body with eqtide (the tidal RD4
/// orbit takes several tidal planets, with or without distrot); under LL2 the one body
/// with eqtide and distrot (none if zero or several: LL2 takes one planet's tide on its
/// spin).
fn tidal_bodies(bodies: &[InFile], rd4: bool) -> Vec<String> {
    if rd4 {
        return bodies
            .iter()
            .filter(|f| modules_of(f).iter().any(|x| x == "eqtide"))
            .map(body_name)
            .collect();
    }
    let tidal: Vec<&InFile> = bodies.iter().filter(|f| is_tidal_spin(f)).collect();
    match tidal.as_slice() {
        [f] => vec![body_name(f)],
        _ => Vec::new(),
    }
}

/// A body file's `sName` (empty if absent; [`read_body`] refuses that), without marking it
/// read.
fn body_name(f: &InFile) -> String {
    f.opts
        .iter()
        .find(|o| o.name == "sName")
        .and_then(|o| o.values.first().cloned())
        .unwrap_or_default()
}

/// Whether a body file's `sOrbitModel` is `rd4` (peeked, not marked read).
fn orbit_model_is_rd4(f: &InFile) -> bool {
    f.opts
        .iter()
        .find(|o| o.name == "sOrbitModel")
        .and_then(|o| o.values.first())
        .is_some_and(|m| m.to_ascii_lowercase().starts_with("rd4"))
}

/// `[star.tides]` of a run under RD4 whose planets' tides are imported: the star's eqtide
/// (`dK2`, `dTidalQ` / `dTidalTau`, `dRadGyra`, `dRotPeriod`, `dObliquity`, `dRadius`) when
/// the star carries eqtide, gives `dRadius` and has no `stellar` (milank holds the star's
/// radius and has no stellar evolution); its `saTidePerts` must name the tidal bodies.
/// `None` (and the star's eqtide stays unsupported, [`read_star`]) otherwise.
fn star_tide_lines(
    ts: &TideStar,
    units: Units,
    unsupported: &mut Vec<Unsupported>,
) -> Result<Option<Vec<String>>> {
    let sf = ts.file;
    let mods = modules_of(sf);
    let has_radius = sf.opts.iter().any(|o| o.name == "dRadius");
    if !mods.iter().any(|m| m == "eqtide") || mods.iter().any(|m| m == "stellar") || !has_radius {
        return Ok(None);
    }
    let su = Units::read(sf, units)?;
    let mut l = vec![
        String::new(),
        "[star.tides]    # the star's eqtide: the tide every planet raises on it".to_string(),
    ];
    l.extend(tide_strength_lines(sf, &su, ts.model == "cpl")?);
    let Some((rg, _)) = sf.num("dRadGyra")? else {
        return Err(file_err(
            sf,
            "dRadGyra",
            "missing: the radius of gyration of a tidal star (the import does not assume a \
             default)",
        ));
    };
    l.push(format!("rad_gyra = {}    # dRadGyra", fv(rg)));
    let (period, note) = rot_period_days(sf, &su)?;
    l.push(format!("rot_period_days = {}    # {note}", fv(period)));
    let obl = angle_deg(sf, &su, "dObliquity", 180.0)?.unwrap_or(0.0);
    l.push(format!("obliquity_deg = {}    # dObliquity", fv(obl)));
    let r = length(sf, &su, "dRadius", REARTH_M, AU_M)?.expect("checked above");
    l.push(format!("radius_au = {}    # dRadius (held fixed)", fv(r)));
    match sf.get("saTidePerts")? {
        Some(o) => {
            let mut named = o.values.clone();
            let mut want = ts.bodies.clone();
            named.sort();
            want.sort();
            if named != want {
                return Err(sf.err(
                    o,
                    format!(
                        "{}: must name the bodies with eqtide ({}), each once",
                        o.values.join(" "),
                        ts.bodies.join(" ")
                    ),
                ));
            }
        }
        None => {
            return Err(file_err(
                sf,
                "saTidePerts",
                format!(
                    "missing: the star's tide needs its perturbers ({})",
                    ts.bodies.join(" ")
                ),
            ))
        }
    }
    // The star's eqtide is imported: it is no longer an unsupported module.
    unsupported.retain(|u| !(u.file == sf.path && u.item == "saModules eqtide"));
    Ok(Some(l))
}

/// The star's eqtide when a body's tide on its spin is imported (`tidal`, that body).
fn star_eqtide_loss(tidal: &str) -> String {
    format!(
        "module eqtide on the star: the tide the planets raise on the star, and so the star's \
         spin and that tide's change of {tidal}'s orbit (a, e), are imported only under RD4 \
         for a star with dRadius and without stellar (milank holds the star's radius); here \
         {tidal}'s own tide acts on its spin ([tides]) and, under RD4, on its orbit"
    )
}

/// Options of the star's eqtide (listed with it, not as unknown options).
const STAR_EQTIDE_OPTS: &[&str] = &[
    "dTidalQ",
    "dK2",
    "dTidalTau",
    "saTidePerts",
    "dMaxLockDiff",
    "bForceEqSpin",
    "sTideModel",
];

fn read_star(
    path: &Path,
    units: Units,
    tidal: &[String],
    unsupported: &mut Vec<Unsupported>,
) -> Result<StarFile> {
    let file = InFile::read(path)?;
    let su = Units::read(&file, units)?;
    let mass_msun = match file.num("dMass")? {
        Some((m, _)) if m < 0.0 => -m * VPLANET_MEARTH_KG / VPLANET_MSUN_KG,
        Some((m, _)) if m > 0.0 => m * su.mass.0 / VPLANET_MSUN_KG,
        _ => {
            return Err(Error::Config {
                file: file.path.clone(),
                key: "dMass".into(),
                message: "the central body needs a mass > 0 (negative = Earth masses)".into(),
            })
        }
    };
    let name = file
        .string("sName")?
        .map(|(s, _)| s)
        .unwrap_or_else(|| "star".into());
    if let Some(o) = file.get("saModules")? {
        for m in &o.values {
            if !tidal.is_empty() && m.eq_ignore_ascii_case("eqtide") {
                unsupported.push(Unsupported {
                    file: file.path.clone(),
                    item: "saModules eqtide".into(),
                    lost: star_eqtide_loss(&tidal.join(", ")),
                })
            } else {
                out_module(&file, m, unsupported)
            }
        }
    }
    Ok(StarFile {
        file,
        name,
        mass_msun,
    })
}

/// Each body once, by file and by name (ignoring case, as the case reader does: the names
/// become file names).
fn check_new_body(
    vpl_in: &Path,
    names: &[(String, String)],
    fname: &str,
    name: &str,
) -> Result<()> {
    let Some((other, other_file)) = names
        .iter()
        .find(|(n, file)| file == fname || n.eq_ignore_ascii_case(name))
    else {
        return Ok(());
    };
    let message = if other_file == fname {
        format!("{fname} is listed twice")
    } else {
        format!(
            "{fname} names its body \"{name}\", as {other_file} does (\"{other}\"): every \
             body needs its own name (compared ignoring case)"
        )
    };
    Err(Error::Config {
        file: vpl_in.to_path_buf(),
        key: "saBodyFiles".into(),
        message,
    })
}

/// Sorts the options no reader asked for: inert ones (output, logging, step control,
/// quantities DistOrb/DistRot do not use) are returned as `file option`; the rest are added to
/// `unsupported`.
fn sort_unread(
    primary: &InFile,
    star_file: &InFile,
    body_files: &[InFile],
    unsupported: &mut Vec<Unsupported>,
) -> Vec<String> {
    let mut inert = Vec::new();
    for f in std::iter::once(primary)
        .chain([star_file])
        .chain(body_files.iter())
    {
        let star = std::ptr::eq(f, star_file);
        for o in f.unread() {
            if INERT.contains(&o.name.as_str())
                || (star
                    && ["dRadius", "dRotPeriod", "dObliquity", "dSemi", "dEcc"]
                        .contains(&o.name.as_str()))
                || (!star && NOT_DISTROT_BODY_INERT.contains(&o.name.as_str()))
            {
                inert.push(format!("{} {}", file_name(&f.path), o.name));
            } else if star && STAR_EQTIDE_OPTS.contains(&o.name.as_str()) {
                unsupported.push(Unsupported {
                    file: f.path.clone(),
                    item: o.name.clone(),
                    lost: "an option of the star's eqtide, which is not imported (its \
                           saModules eqtide entry says why)"
                        .into(),
                });
            } else {
                unsupported.push(Unsupported {
                    file: f.path.clone(),
                    item: o.name.clone(),
                    lost: "not a DistOrb/DistRot option (another module's, or unknown here): \
                           its effect is not in the run"
                        .into(),
                });
            }
        }
    }
    inert
}

/// The imported case's header comment: where it came from, the options it did not need and
/// those it dropped.
fn header_lines(vpl_in: &Path, inert: &[String], unsupported: &[Unsupported]) -> Vec<String> {
    let mut t = vec![
        HEADER.to_string(),
        format!("# from {} (VPLanet DistOrb/DistRot); edit freely.", vpl_in.display()),
        "# Option rules: crates/milank/src/case/vplanet.rs (negative dMass = Earth masses, dRadius = Earth radii,".into(),
        "# dSemi = au, dRotPeriod = days).".into(),
    ];
    if !inert.is_empty() {
        t.push(
            "# Not needed (output, logging, VPLanet's step control, quantities DistOrb/DistRot \
             do not use):"
                .into(),
        );
        let mut line = String::from("#  ");
        for (i, x) in inert.iter().enumerate() {
            if line.len() + x.len() > 92 {
                t.push(std::mem::replace(&mut line, String::from("#  ")));
            }
            line.push(' ');
            line.push_str(x);
            if i + 1 < inert.len() {
                line.push(',');
            }
        }
        t.push(line);
    }
    for d in unsupported {
        t.push(format!(
            "# DROPPED {} {}: {}",
            file_name(&d.file),
            d.item,
            d.lost
        ));
    }
    t
}

/// `[run]`: the model, span, output step and plane the files give.
fn run_lines(run: &RunBits, years: f64, output_years: f64) -> Vec<String> {
    let model = run.model.as_ref().map(|(m, _)| m.as_str()).unwrap_or("rd4");
    let plane = if run.inv_plane.unwrap_or(false) {
        "invariable"
    } else {
        "input"
    };
    vec![
        String::new(),
        "[run]".into(),
        format!("model = {model:?}    # sOrbitModel"),
        format!(
            "years = {}    # dStopTime, bDoForward / bDoBackward",
            fv(years)
        ),
        format!("output_years = {}    # dOutputTime", fv(output_years)),
        format!("plane = {plane:?}    # bInvPlane"),
        "constants = \"vplanet\"    # VPLanet's J2 scaling and masses (docs/constants.md)".into(),
    ]
}

/// `[vplanet]`: VPLanet's output layout (for `run --format vplanet`).
fn layout_lines(name: &str, u: &Units, files: &[(String, String)], bodies: &[Body]) -> Vec<String> {
    let q = |v: &[String]| {
        v.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut l = vec![
        String::new(),
        "[vplanet]    # VPLanet's output layout, for `milank run --format vplanet`".into(),
        format!("system_name = {name:?}"),
        format!("time_unit_s = {}    # sUnitTime", fv(u.time_s)),
        format!("length_unit_m = {}    # sUnitLength", fv(u.length_m)),
        format!(
            "angle_unit = {:?}    # sUnitAngle",
            if u.degrees { "deg" } else { "rad" }
        ),
        format!(
            "body_files = [{}]",
            files
                .iter()
                .map(|(n, f)| format!("[{n:?}, {f:?}]"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        String::new(),
        "[vplanet.output_order]    # saOutputOrder".into(),
    ];
    for b in bodies {
        if let Some(o) = &b.output_order {
            l.push(format!("{:?} = [{}]", b.name, q(o)));
        }
    }
    l
}

fn out_module(f: &InFile, m: &str, out: &mut Vec<Unsupported>) {
    let m = m.to_ascii_lowercase();
    out.push(Unsupported {
        file: f.path.clone(),
        item: format!("saModules {m}"),
        lost: module_loss(&m),
    });
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| p.display().to_string())
}

fn unsupported_error(vpl_in: &Path, list: &[Unsupported]) -> Error {
    let lines: Vec<String> = list
        .iter()
        .map(|d| format!("  {}: {} ({})", file_name(&d.file), d.item, d.lost))
        .collect();
    Error::Config {
        file: vpl_in.to_path_buf(),
        key: "saModules / options".into(),
        message: format!(
            "{} item(s) milank does not model:\n{}\n(import with dropping allowed to run \
             without them)",
            list.len(),
            lines.join("\n")
        ),
    }
}

/// Keys of `[vplanet]`.
pub(super) const LAYOUT_KEYS: &str =
    "system_name, time_unit_s, length_unit_m, angle_unit, body_files, output_order";

/// `[vplanet]` of a case: VPLanet's output layout for `run --format vplanet`
/// ([`crate::io::vplanet_forward::ForwardLayout`]), written by [`import`]:
/// `system_name`, `time_unit_s`, `length_unit_m`, `angle_unit` (`"deg"` | `"rad"`),
/// `body_files` (`[[sName, file], ...]`, the central body first) and `[vplanet.output_order]`
/// (body name = `[column, ...]`).
pub(crate) fn parse_layout(ctx: &Ctx, t: &toml::Table) -> Result<ForwardLayout> {
    let mut r = Table::new(ctx, "vplanet", t);
    let system_name = r.req_str("system_name")?.to_string();
    let mut l = ForwardLayout {
        system_name,
        ..Default::default()
    };
    if let Some(x) = r.opt_f64("time_unit_s")? {
        l.time_s = Some(r.check("time_unit_s", x, &crate::system::limits::MASS)?);
    }
    if let Some(x) = r.opt_f64("length_unit_m")? {
        l.length_m = Some(r.check("length_unit_m", x, &crate::system::limits::MASS)?);
    }
    l.degrees = match r.opt_str("angle_unit")? {
        None => None,
        Some("deg") => Some(true),
        Some("rad") => Some(false),
        Some(x) => {
            return Err(r.err(
                "angle_unit",
                format!("\"{x}\" is not one of \"deg\", \"rad\""),
            ))
        }
    };
    let strings = |v: &toml::Value, key: &str| -> Result<Vec<String>> {
        v.as_array()
            .and_then(|a| a.iter().map(|x| x.as_str().map(String::from)).collect())
            .ok_or_else(|| ctx.err(&format!("vplanet.{key}"), "expected an array of strings"))
    };
    if let Some(v) = r.get("body_files") {
        let arr = v
            .as_array()
            .ok_or_else(|| ctx.err("vplanet.body_files", "expected an array"))?;
        for x in arr {
            match strings(x, "body_files")?.as_slice() {
                [n, f] => l.body_files.push((n.clone(), f.clone())),
                _ => return Err(ctx.err("vplanet.body_files", "expected [name, file] pairs")),
            }
        }
    }
    if let Some(o) = r.opt_table("output_order")? {
        for (name, v) in o {
            l.output_order
                .push((name.clone(), strings(v, &format!("output_order.{name}"))?));
        }
    }
    r.finish(LAYOUT_KEYS)?;
    Ok(l)
}

/// The modules `saModules` of a file names, lower case (without marking it read).
fn modules_of(f: &InFile) -> Vec<String> {
    f.opts
        .iter()
        .filter(|o| o.name == "saModules")
        .flat_map(|o| o.values.iter().map(|m| m.to_ascii_lowercase()))
        .collect()
}

/// A refusal about an option of file `f` that may be absent (`key` names it).
fn file_err(f: &InFile, key: &str, message: impl Into<String>) -> Error {
    Error::Config {
        file: f.path.clone(),
        key: key.into(),
        message: message.into(),
    }
}

/// `[star.tides]` / `[body.tides]` of an EqTide body: `dK2` (VPLanet's default 1),
/// `dTidalQ` (default 1e6) under CPL or `dTidalTau` (negative = seconds, positive = the
/// file's time unit; default 1 s) under CTL (the other read and named as not used),
/// `dRadGyra` (required here), `dRotPeriod` / `dRotRate`, `dObliquity`, `dMaxLockDiff`,
/// `bForceEqSpin`; `saTidePerts` must name `other`, the other body.
fn tide_lines(f: &InFile, u: &Units, cpl: bool, other: &str, table: &str) -> Result<Vec<String>> {
    let mut l = vec![String::new(), format!("[{table}]")];
    l.extend(tide_strength_lines(f, u, cpl)?);
    let Some((rg, _)) = f.num("dRadGyra")? else {
        return Err(file_err(
            f,
            "dRadGyra",
            "missing: the radius of gyration of a tidal body (the import does not assume a \
             default)",
        ));
    };
    l.push(format!("rad_gyra = {}    # dRadGyra", fv(rg)));
    let (period, note) = rot_period_days(f, u)?;
    l.push(format!("rot_period_days = {}    # {note}", fv(period)));
    let obl = angle_deg(f, u, "dObliquity", 180.0)?.unwrap_or(0.0);
    l.push(format!("obliquity_deg = {}    # dObliquity", fv(obl)));
    l.extend(lock_lines(f)?);
    check_tide_perts(f, other)?;
    Ok(l)
}

/// `k2` (`dK2`, VPLanet's default 1) and `tidal_q` (CPL; `dTidalQ`, default 1e6) or
/// `tidal_tau_s` (CTL; `dTidalTau`, negative = seconds, positive = the file's time unit;
/// default 1 s); the other model's lag is named as not used.
fn tide_strength_lines(f: &InFile, u: &Units, cpl: bool) -> Result<Vec<String>> {
    let mut l = Vec::new();
    let k2 = match non_negative(f, "dK2")? {
        Some(k) => format!("k2 = {}    # dK2", fv(k)),
        None => "k2 = 1.0    # dK2 absent: VPLanet's default, 1".into(),
    };
    l.push(k2);
    let q = non_negative(f, "dTidalQ")?;
    let tau = match f.num("dTidalTau")? {
        Some((t, _)) if t < 0.0 => Some((-t, format!("dTidalTau {}: negative = seconds", fv(t)))),
        Some((t, _)) => Some((
            t * u.time_s,
            format!("dTidalTau {} in the file's time unit", fv(t)),
        )),
        None => None,
    };
    if cpl {
        l.push(match q {
            Some(q) => format!("tidal_q = {}    # dTidalQ", fv(q)),
            None => "tidal_q = 1e6    # dTidalQ absent: VPLanet's default, 1e6".into(),
        });
        if let Some((_, note)) = tau {
            l.push(format!(
                "# {note}: not used by the CPL model (sTideModel p2)"
            ));
        }
    } else {
        l.push(match &tau {
            Some((t, note)) => format!("tidal_tau_s = {}    # {note}", fv(*t)),
            None => "tidal_tau_s = 1.0    # dTidalTau absent: VPLanet's default, 1 s".into(),
        });
        if let Some(q) = q {
            l.push(format!(
                "# dTidalQ {}: not used by the CTL model (sTideModel t8)",
                fv(q)
            ));
        }
    }
    Ok(l)
}

/// `max_lock_diff` (`dMaxLockDiff`) and `force_eq_spin` (`bForceEqSpin`), when given.
fn lock_lines(f: &InFile) -> Result<Vec<String>> {
    let mut l = Vec::new();
    if let Some(d) = non_negative(f, "dMaxLockDiff")? {
        l.push(format!("max_lock_diff = {}    # dMaxLockDiff", fv(d)));
    }
    if let Some(b) = f.flag("bForceEqSpin")? {
        l.push(format!("force_eq_spin = {b}    # bForceEqSpin"));
    }
    Ok(l)
}

/// `saTidePerts` must name `other` alone.
fn check_tide_perts(f: &InFile, other: &str) -> Result<()> {
    match f.get("saTidePerts")? {
        Some(o) if o.values.len() == 1 && o.values[0] == other => Ok(()),
        Some(o) => Err(f.err(
            o,
            format!(
                "{}: must name the other body, \"{other}\", alone (tides act between the \
                 star and one planet)",
                o.values.join(" ")
            ),
        )),
        None => Err(file_err(
            f,
            "saTidePerts",
            format!("missing: EqTide needs the tidal perturber (\"{other}\")"),
        )),
    }
}

/// `[body.tides]` of the one body with eqtide and distrot (its spin is `[body.spin]`):
/// the tidal strength and locking ([`tide_strength_lines`], [`lock_lines`]); `sTideModel`
/// from the body's or the star's file; `saTidePerts` must name the star. EqTide's `dRadGyra`
/// (`C/MR^2 = rad_gyra^2` in the spin's angular momentum) differing from DistRot's
/// `dSpecMomInertia` (milank's one `moi`) is [`Unsupported`]. Returns the lines and the model.
fn spin_tide_lines(
    f: &InFile,
    u: &Units,
    ts: &TideStar,
    out: &mut Vec<Unsupported>,
) -> Result<(Vec<String>, &'static str)> {
    let model = ts.model;
    // Read for the run's model above (`tide_model_of`, on another reading of this file).
    f.string("sTideModel")?;
    let mut l = vec![String::new(), "[body.tides]".to_string()];
    l.extend(tide_strength_lines(f, u, model == "cpl")?);
    l.extend(lock_lines(f)?);
    check_tide_perts(f, &ts.name)?;
    if !modules_of(f).iter().any(|m| m == "distrot") {
        // Its [body.spin] is EqTide's spin, moi = dRadGyra^2 (eqtide_spin_lines).
        return Ok((l, model));
    }
    let moi = f.num("dSpecMomInertia")?.map(|(m, _)| m).unwrap_or(0.33);
    if let Some((rg, _)) = f.num("dRadGyra")? {
        if (rg * rg - moi).abs() > 1e-12 {
            out.push(Unsupported {
                file: f.path.clone(),
                item: "dRadGyra".into(),
                lost: format!(
                    "EqTide's C/MR^2 = dRadGyra^2 = {} in the spin's angular momentum: milank's \
                     spin has one C/MR^2, moi = {} (DistRot's dSpecMomInertia), so its tidal \
                     spin-down and obliquity change are {:.4} x VPLanet's",
                    fv(rg * rg),
                    fv(moi),
                    rg * rg / moi
                ),
            });
        }
    }
    Ok((l, model))
}

/// Both files of an EqTide pair carry eqtide; their other modules are listed as not
/// modelled.
fn eqtide_modules(sf: &InFile, pf: &InFile, unsupported: &mut Vec<Unsupported>) -> Result<()> {
    for f in [sf, pf] {
        let mods = f
            .get("saModules")?
            .map(|o| o.values.clone())
            .unwrap_or_default();
        if !mods.iter().any(|m| m.eq_ignore_ascii_case("eqtide")) {
            return Err(file_err(
                f,
                "saModules",
                "no eqtide: in an EqTide system both the star and the planet carry it",
            ));
        }
        for m in mods.iter().filter(|m| !m.eq_ignore_ascii_case("eqtide")) {
            out_module(f, &m.to_ascii_lowercase(), unsupported);
        }
    }
    Ok(())
}

/// `sTideModel` (once, in either body file): "cpl" (p2, VPLanet's default) or "ctl" (t8).
fn tide_model(sf: &InFile, pf: &InFile) -> Result<&'static str> {
    tide_model_of(&[sf, pf])
}

/// `sTideModel` (once, in any of `files`): "cpl" (p2, VPLanet's default) or "ctl" (t8).
fn tide_model_of(files: &[&InFile]) -> Result<&'static str> {
    let mut model: Option<(&'static str, &InFile)> = None;
    for &f in files {
        if let Some((m, o)) = f.string("sTideModel")? {
            if let Some((_, prev)) = model {
                return Err(f.err(
                    o,
                    format!("also in {}: give sTideModel once", file_name(&prev.path)),
                ));
            }
            let m = m.to_ascii_lowercase();
            let m = if m.starts_with("p2") {
                "cpl"
            } else if m.starts_with("t8") {
                "ctl"
            } else {
                return Err(f.err(
                    o,
                    format!("\"{m}\": milank has p2 (CPL) and t8 (CTL), not DB15 or others"),
                ));
            };
            model = Some((m, f));
        }
    }
    Ok(model.map(|(m, _)| m).unwrap_or("cpl"))
}

/// The star's mass (Msun; negative dMass = Earth masses) and radius (au; negative dRadius =
/// Earth radii) of an EqTide pair.
fn eqtide_star(sf: &InFile, su: &Units) -> Result<(f64, f64)> {
    let star_mass = match sf.num("dMass")? {
        Some((m, _)) if m < 0.0 => -m * VPLANET_MEARTH_KG / VPLANET_MSUN_KG,
        Some((m, _)) if m > 0.0 => m * su.mass.0 / VPLANET_MSUN_KG,
        _ => {
            return Err(file_err(
                sf,
                "dMass",
                "the central body needs a mass > 0 (negative = Earth masses)",
            ))
        }
    };
    let Some(r_star_au) = length(sf, su, "dRadius", REARTH_M, AU_M)? else {
        return Err(file_err(
            sf,
            "dRadius",
            "missing: the star's radius (its tidal bulge); negative = Earth radii",
        ));
    };
    Ok((star_mass, r_star_au))
}

/// The planet's `radius_rearth` line: dRadius, or sotin07's (M/M_E)^0.272 from its mass
/// (`mk` = `mv`, the mass key and value the import writes).
fn planet_radius_line(pf: &InFile, pu: &Units, mk: &str, mv: f64) -> Result<String> {
    let m_earths = mv
        * match mk {
            "mass_mearth" => 1.0,
            "mass_mjup" => VPLANET_MJUP_KG / VPLANET_MEARTH_KG,
            _ => VPLANET_MSUN_KG / VPLANET_MEARTH_KG,
        };
    let radius = length(pf, pu, "dRadius", REARTH_M, REARTH_M)?;
    let mass_rad = pf.string("sMassRad")?;
    let radius_line = match (radius, mass_rad) {
        (Some(_), Some((_, o))) => {
            return Err(pf.err(o, "give dRadius or sMassRad, not both"));
        }
        (Some(r), None) => format!("radius_rearth = {}    # dRadius", fv(r)),
        (None, Some((rel, o))) => {
            if !rel.eq_ignore_ascii_case("sotin07") {
                return Err(pf.err(
                    o,
                    format!("\"{rel}\": the import has sotin07 (give dRadius for any other)"),
                ));
            }
            format!(
                "radius_rearth = {}    # sMassRad sotin07: (M/M_E)^0.272 (Sotin et al. 2007)",
                fv(m_earths.powf(0.272))
            )
        }
        (None, None) => {
            return Err(file_err(
                pf,
                "dRadius",
                "missing: the planet's radius (dRadius, negative = Earth radii, or sMassRad \
                 sotin07)",
            ))
        }
    };
    Ok(radius_line)
}

/// The planet's `a_au` and `e` lines (dSemi, dEcc).
fn planet_orbit_lines(pf: &InFile, pu: &Units) -> Result<Vec<String>> {
    let mut body = Vec::new();
    let Some(a) = length(pf, pu, "dSemi", AU_M, AU_M)? else {
        return Err(file_err(
            pf,
            "dSemi",
            "missing: the semi-major axis (negative = au)",
        ));
    };
    body.push(format!("a_au = {}    # dSemi", fv(a)));
    let e = match pf.num("dEcc")? {
        Some((e, o)) if !(0.0..1.0).contains(&e) => {
            return Err(pf.err(o, format!("{e} is outside [0, 1)")))
        }
        Some((e, _)) => e,
        None => 0.0,
    };
    body.push(format!("e = {}    # dEcc", fv(e)));
    Ok(body)
}

/// An EqTide import is of a star and one planet, run forward.
fn check_eqtide_run(primary: &InFile, files: &[String], years: f64) -> Result<()> {
    if files.len() != 2 {
        return Err(file_err(
            primary,
            "saBodyFiles",
            format!(
                "{} body files with eqtide: tides act between the star and one planet; \
                 N-planet tidal systems are not modelled",
                files.len()
            ),
        ));
    }
    if years < 0.0 {
        return Err(file_err(
            primary,
            "bDoBackward",
            "a tides run goes forward from t = 0: give bDoForward 1",
        ));
    }
    Ok(())
}

/// The first lines of an imported tides case: where it came from and the option rules.
fn eqtide_header(vpl_in: &Path) -> Vec<String> {
    let mut t = header_lines(vpl_in, &[], &[]);
    t.truncate(1);
    t.push(format!(
        "# from {} (VPLanet EqTide: a star and one planet under tides alone, run with \
         `milank tides`); edit freely.",
        vpl_in.display()
    ));
    t.push(
        "# Option rules: crates/milank/src/case/vplanet.rs (negative dMass = Earth masses, \
         dRadius = Earth radii, dSemi = au,"
            .into(),
    );
    t.push("# dRotPeriod = days, dTidalTau = seconds).".into());
    t
}

/// The `[[body]]` lines of the planet of an EqTide pair (`planet` its name, `star_name` its
/// perturber's).
fn eqtide_planet_lines(
    pf: &InFile,
    pu: &Units,
    cpl: bool,
    planet: &str,
    star_name: &str,
) -> Result<Vec<String>> {
    let mut body = Vec::new();
    body.extend([
        String::new(),
        "[[body]]".into(),
        format!("name = {planet:?}"),
    ]);
    let (mk, mv, mnote) = mass_key(pf, pu)?;
    body.push(format!("{mk} = {}    # {mnote}", fv(mv)));
    let radius_line = planet_radius_line(pf, pu, mk, mv)?;
    body.push(radius_line);
    body.extend(planet_orbit_lines(pf, pu)?);
    body.extend(tide_lines(pf, pu, cpl, star_name, "body.tides")?);

    Ok(body)
}

/// Reads an EqTide system (the star and one planet, every body with eqtide and neither
/// with distorb nor distrot: VPLanet's TideLock) into a tides case (`[tides]`,
/// [`super::tides`]). `sTideModel` (either body file, once; VPLanet's default p2): `p2` ->
/// `model = "cpl"`, `t8` -> `"ctl"`; the star's `dRadius` (required; negative = Earth
/// radii, else the file's length unit) -> `radius_au`; the planet's `dRadius` or `sMassRad
/// sotin07` -> `radius_rearth` (Sotin et al. 2007, Icarus 191, 337, as VPLanet's
/// `fdMassToRad_Sotin07`: `(M / M_E)^0.272` Earth radii); the tidal options per
/// [`tide_lines`].
#[allow(clippy::too_many_arguments)]
fn import_eqtide(
    vpl_in: &Path,
    primary: &InFile,
    units: Units,
    name: &str,
    files: &[String],
    all: &[InFile],
    (years, output_years): (f64, f64),
    mut unsupported: Vec<Unsupported>,
    drop_unsupported: bool,
) -> Result<Import> {
    check_eqtide_run(primary, files, years)?;
    let (sf, pf) = (&all[0], &all[1]);
    let su = Units::read(sf, units)?;
    let pu = Units::read(pf, units)?;
    eqtide_modules(sf, pf, &mut unsupported)?;
    let star_name = sf
        .string("sName")?
        .map(|(s, _)| s)
        .unwrap_or_else(|| "star".into());
    let Some((planet, _)) = pf.string("sName")? else {
        return Err(file_err(
            pf,
            "sName",
            "missing: every body file needs a name",
        ));
    };
    check_new_body(
        vpl_in,
        &[(star_name.clone(), files[0].clone())],
        &files[1],
        &planet,
    )?;
    let model = tide_model(sf, pf)?;
    let cpl = model == "cpl";

    // The star.
    let (star_mass, r_star_au) = eqtide_star(sf, &su)?;
    let mut t = eqtide_header(vpl_in);
    let mut body = vec![
        String::new(),
        format!("name = {name:?}"),
        String::new(),
        "[tides]".into(),
        format!("model = {model:?}    # sTideModel"),
        format!("years = {}    # dStopTime", fv(years)),
        format!("output_years = {}    # dOutputTime", fv(output_years)),
        "constants = \"vplanet\"    # VPLanet's masses and G, as EqTide sees them".into(),
        String::new(),
        format!("[star]    # {star_name}"),
        format!("mass_msun = {}    # dMass", fv(star_mass)),
        format!("radius_au = {}    # dRadius", fv(r_star_au)),
    ];
    body.extend(tide_lines(sf, &su, cpl, &planet, "star.tides")?);

    body.extend(eqtide_planet_lines(pf, &pu, cpl, &planet, &star_name)?);

    let inert = sort_unread(primary, sf, std::slice::from_ref(pf), &mut unsupported);
    if !unsupported.is_empty() && !drop_unsupported {
        return Err(unsupported_error(vpl_in, &unsupported));
    }
    let header = header_lines(vpl_in, &inert, &unsupported);
    t.extend(header.into_iter().skip(4).map(|l| {
        l.replace(
            "quantities DistOrb/DistRot do not use",
            "quantities EqTide does not use",
        )
    }));
    t.extend(body);
    let toml = t.join("\n") + "\n";
    // The text must be a valid tides case: read it back before anyone writes it.
    super::tides::TideCase::from_str(&toml, Path::new("imported case"), &Default::default())?;
    let mut inputs = vec![vpl_in.to_path_buf()];
    let dir = vpl_in.parent().unwrap_or(Path::new("."));
    inputs.extend(files.iter().map(|f| dir.join(f)));
    Ok(Import {
        toml,
        dropped: unsupported,
        system_name: name.to_string(),
        inputs,
    })
}
