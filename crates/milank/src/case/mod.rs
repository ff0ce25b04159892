//! Case files (TOML): the contract between users, scripts and the library.
//!
//! A case names a star and its bodies, either by orbital elements (`[[body]]` tables,
//! [`body`]) or from a state-vector CSV (`[states]`, [`states`]), an optional spin per
//! body, and how to run it (`[run]`, [`run`]); `[compare]` holds the tolerances of the
//! `compare` command ([`compare`]). The format is documented key by key in
//! `docs/case-file.md` ([`case_tables`] lists the keys the reader accepts). This module
//! reads it into a [`Case`]: the domain types of [`crate::system`] and
//! [`crate::simulate::RunSettings`], each key checked once, as it is read, against its range
//! in [`crate::system::limits`]; defaults come from the domain types' `Default` impls.
//!
//! Every problem is an [`Error::Config`] naming the file, the key (with the body's name)
//! and the allowed range; unknown keys are errors too, so a typo never passes silently.

pub mod body;
pub mod compare;
pub mod insolation;
mod keys;
mod reader;
pub mod run;
pub mod states;
pub mod sweep;
pub mod sweep_sample;
pub mod tides;
pub mod vplanet;

use std::path::{Path, PathBuf};

use crate::analysis::compare::Tolerances;
use crate::error::{Error, Result};
use crate::simulate::{RunResult, RunSettings};
use crate::system::{limits, Constants, System, SystemSpec};
use crate::warning::Warning;

pub use keys::case_tables;
use reader::{type_name, Ctx, Table};
pub use run::RunOverrides;
pub use states::{read_state_csv, StateRow};

/// A parsed case file.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// `name`.
    pub name: String,
    /// The file it came from (for messages and relative paths).
    pub path: PathBuf,
    /// The star and bodies as given (input frame).
    pub system: SystemSpec,
    /// `[run]`, with any overrides applied.
    pub run: RunSettings,
    /// `[run] constants`: the constants profile the masses and spins were read with.
    pub constants: Constants,
    /// Warnings found while reading (the layout of the orbits).
    pub warnings: Vec<Warning>,
    /// `[compare]`: tolerances of the `compare` command (absent: its defaults).
    pub compare: Option<Tolerances>,
    /// `[insolation]`: what `run` writes as `<body>_insolation.csv` for each spin body.
    pub insolation: Option<crate::analysis::insolation::Request>,
    /// `[vplanet]`: VPLanet's output layout (`run --format vplanet`).
    pub vplanet: Option<crate::io::vplanet_forward::ForwardLayout>,
    /// The `(key, value)` pairs set on top of the file ([`Case::from_file_with_sets`]), in
    /// order; `summary.json` records them (`provenance.sets`).
    pub sets: Vec<(String, String)>,
    /// `[tides]` with `[body.tides]`: the planet's tide on its spin (absent: no tide).
    pub tides: Option<tides::RunTides>,
}

/// Parses TOML text; a syntax error names the file, line and column.
pub(crate) fn parse_toml(text: &str, path: &Path) -> Result<toml::Table> {
    toml::from_str(text).map_err(|e| Error::Parse {
        file: path.to_path_buf(),
        // The parser's own message: line, column and a caret under the error.
        message: e.to_string().trim_end().to_string(),
    })
}

/// A reader's error about a key that a `--set` gave is the `--set`'s, not the file's: the
/// reader names `body "f".spin.obliquity_deg` where the set says `body.f.spin.obliquity_deg`.
fn blame_set(e: Error, sets: &[(String, String)]) -> Error {
    match e {
        Error::Config { file, key, message } => {
            let dotted = key.replace(" \"", ".").replace('"', "");
            match sets.iter().rev().find(|(k, _)| *k == dotted) {
                Some((k, v)) => Error::Usage(format!("--set {k}={v}: {message}")),
                None => Error::Config { file, key, message },
            }
        }
        other => other,
    }
}

/// The top-level keys of a case.
///
/// `tides` makes the file a tides case, read by [`tides::TideCase`] and refused here.
const ROOT_KEYS: &str = "name, star, body, states, run, compare, insolation, vplanet, tides";

impl Case {
    /// Reads and checks a case file.
    pub fn from_file(path: &Path, overrides: &RunOverrides) -> Result<Case> {
        let text = reader::read_text(path, "case file", reader::MAX_CASE_BYTES)?;
        Case::from_str(&text, path, overrides)
    }

    /// Reads a case file with `sets` applied on top: `(key, value)` pairs such as
    /// `("body.f.spin.obliquity_deg", "7.5")` (keys as in [`crate::case::sweep`]; a value
    /// that parses as a number is a number, `true`/`false` a boolean, anything else a string).
    /// The result is read and checked like the file itself.
    pub fn from_file_with_sets(
        path: &Path,
        overrides: &RunOverrides,
        sets: &[(String, String)],
    ) -> Result<Case> {
        if sets.is_empty() {
            return Case::from_file(path, overrides);
        }
        let text = reader::read_text(path, "case file", reader::MAX_CASE_BYTES)?;
        let mut root = parse_toml(&text, path)?;
        for (k, v) in sets {
            let value = if let Ok(x) = v.trim().parse::<f64>() {
                toml::Value::Float(x)
            } else if let Ok(b) = v.trim().parse::<bool>() {
                toml::Value::Boolean(b)
            } else {
                toml::Value::String(v.trim().trim_matches('"').to_string())
            };
            keys::apply(&mut root, k, value, false)
                .map_err(|m| Error::Usage(format!("--set {k}={v}: {m}")))?;
        }
        let mut case = Case::from_table(&root, path, overrides).map_err(|e| blame_set(e, sets))?;
        case.sets = sets.to_vec();
        Ok(case)
    }

    /// Parses case text; `path` is used for messages and to resolve a `[states] file`.
    pub fn from_str(text: &str, path: &Path, overrides: &RunOverrides) -> Result<Case> {
        let root = parse_toml(text, path)?;
        Case::from_table(&root, path, overrides)
    }

    /// Reads a case from its parsed TOML table (a sweep edits one table per point);
    /// `path` is used for messages and to resolve a `[states] file`.
    pub fn from_table(root: &toml::Table, path: &Path, overrides: &RunOverrides) -> Result<Case> {
        let ctx = Ctx { file: path };
        check_top_level_case(&ctx, root)?;
        if tides::is_run_with_tides(root) {
            let (rest, run_tides) = tides::split_run_tides(&ctx, root)?;
            let mut case = Case::from_table(&rest, path, overrides)?;
            for (name, _) in &run_tides.bodies {
                if !case.system.bodies.iter().any(|b| &b.name == name) {
                    return Err(ctx.err("body", format!("no body named \"{name}\"")));
                }
            }
            case.tides = Some(run_tides);
            return Ok(case);
        }
        let mut r = Table::new(&ctx, "", root);
        if tides::is_tides_case(root) {
            return Err(ctx.err(
                "tides",
                "this is a tides case (a star and one planet under tides alone): run it with \
                 `milank tides`, which reads [tides]; the orbit models read cases without it",
            ));
        }
        let name = r.req_str("name")?.to_string();
        let (run, constants) = run::parse_run(&ctx, &mut r, overrides)?;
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
            Some(ct) => Some(compare::parse_compare(&ctx, ct)?),
            None => None,
        };
        let insolation = match r.opt_table("insolation")? {
            Some(it) => Some(insolation::parse_insolation(&ctx, it)?),
            None => None,
        };
        let vplanet = match r.opt_table("vplanet")? {
            Some(vt) => Some(vplanet::parse_layout(&ctx, vt)?),
            None => None,
        };
        r.finish(ROOT_KEYS)?;
        let system = if let Some(st) = states {
            if star_t.is_some() {
                return Err(ctx.err(
                    "star",
                    "a state-vector case takes the star from [states] (central row); remove [star]",
                ));
            }
            let (m, ss, mut bodies) = states::read_states_case(&ctx, st, body_arr, constants)?;
            bodies.sort_by(|a, b| a.elements.a_au.total_cmp(&b.elements.a_au));
            SystemSpec {
                star_mass_msun: m,
                star_state: Some(ss),
                star_luminosity_lsun: None,
                bodies,
            }
        } else {
            read_element_system(&ctx, star_t, body_arr, constants)?
        };
        let warnings = system.check_layout().map_err(|e| e.in_file(path))?;
        Ok(Case {
            name,
            path: path.to_path_buf(),
            system,
            run,
            constants,
            warnings,
            compare,
            insolation,
            vplanet,
            sets: Vec::new(),
            tides: None,
        })
    }

    /// The system in the frame the run uses (`[run] plane`), spins converted to
    /// (obliquity, psi) there.
    pub fn prepare(&self) -> Result<System> {
        self.system
            .prepare_unchecked(self.run.plane)
            .map_err(|e| match e {
                Error::Physics { context, message } => Error::Physics {
                    context: format!("{}: {context}", self.path.display()),
                    message,
                },
                other => other.in_file(&self.path),
            })
    }

    /// Prepares and runs the case as `[run]` says; the case's own warnings come first in
    /// [`RunResult::warnings`].
    pub fn run(&self) -> Result<RunResult> {
        let sys = self.prepare()?;
        self.run_prepared(&sys)
    }

    /// Runs the prepared system `sys` of this case (see [`Case::run`]).
    pub fn run_prepared(&self, sys: &System) -> Result<RunResult> {
        self.run_prepared_with_progress(sys, &mut |_| {})
    }

    /// [`Case::run_prepared`], reporting the fraction done to `progress`
    /// ([`crate::simulate::run_with_progress`]).
    pub fn run_prepared_with_progress(
        &self,
        sys: &System,
        progress: &mut dyn FnMut(f64),
    ) -> Result<RunResult> {
        crate::simulate::check_output_size(sys, &self.run).map_err(|e| e.in_file(&self.path))?;
        let tides = self.system_tides(sys)?;
        let mut res = crate::simulate::run_with_tides(sys, &self.run, tides.as_ref(), progress)
            .map_err(|e| e.in_file(&self.path))?;
        let mut w = self.warnings.clone();
        w.append(&mut res.warnings);
        res.warnings = w;
        Ok(res)
    }

    /// The tides for a run of the prepared `sys` (`None` without `[tides]`, or when no
    /// body's `k2` and not the star's is above 0: no tide, and the run is exactly the run
    /// without `[tides]`). Bodies with `k2 = 0` are kept (as raisers of the star's tide)
    /// when the star has one.
    pub fn system_tides(&self, sys: &System) -> Result<Option<crate::simulate::SystemTides>> {
        let Some(t) = &self.tides else {
            return Ok(None);
        };
        let star = t.star.filter(|s| s.k2 > 0.0);
        let mut planets = Vec::new();
        for (name, tide) in &t.bodies {
            if tide.k2 == 0.0 && star.is_none() {
                continue;
            }
            let body = sys
                .bodies
                .iter()
                .position(|b| &b.name == name)
                .ok_or_else(|| {
                    Error::Usage(format!("the prepared system has no body \"{name}\""))
                })?;
            planets.push(crate::simulate::BodyTide { body, tide: *tide });
        }
        if planets.iter().all(|p| p.tide.k2 == 0.0) && star.is_none() {
            return Ok(None);
        }
        Ok(Some(crate::simulate::SystemTides {
            planets,
            star,
            alpha_rel_tol: t.alpha_rel_tol,
        }))
    }

    /// Runs the case under LL2, RD4 and N-body and compares them
    /// ([`crate::analysis::compare::compare_system`]) with its `[compare]` tolerances and the
    /// REBOUND peers file of the case, if one exists ([`crate::io::peers`]); `progress` hears
    /// the N-body run's fraction done.
    pub fn compare(
        &self,
        progress: &mut (dyn FnMut(f64) + Send),
    ) -> Result<crate::analysis::compare::Comparison> {
        if self.tides.is_some() {
            return Err(Error::Config {
                file: self.path.clone(),
                key: "tides".into(),
                message: "the three-model comparison runs without tides: remove [tides] (the \
                          tide acts in `run` only)"
                    .into(),
            });
        }
        let sys = self.prepare()?;
        let mut peer_warnings = Vec::new();
        let peers = crate::io::peers::read_rebound_freqs(&self.path, &mut peer_warnings);
        let mut cmp = crate::analysis::compare::compare_system(
            &sys,
            &self.run,
            self.compare.clone().unwrap_or_default(),
            peers.as_ref(),
            &self.warnings,
            progress,
        )
        .map_err(|e| e.in_file(&self.path))?;
        peer_warnings.append(&mut cmp.warnings);
        cmp.warnings = peer_warnings;
        cmp.case_name = self.name.clone();
        cmp.case_file = self.path.clone();
        Ok(cmp)
    }

    /// Where an output of this case came from: milank's version and commit, the case file
    /// and its SHA-256, the process's command line, and the name of the case's copy
    /// ([`crate::io::provenance::CASE_COPY`]).
    pub fn provenance_json(&self) -> serde_json::Value {
        provenance_json(&self.path, &self.sets)
    }

    /// The `summary.json` of a run of this case: the run's summary
    /// ([`crate::io::run_output::summary_json`]), its `provenance`
    /// ([`Case::provenance_json`]) and its `derived` values
    /// ([`crate::io::run_output::derived_json`]). The `milank run` command writes it; the
    /// Python package returns it as `Result.summary`.
    pub fn summary_json(&self, sys: &System, res: &RunResult) -> Result<serde_json::Value> {
        let mut summary = crate::io::run_output::summary_json(&self.name, &self.path, res);
        summary["provenance"] = self.provenance_json();
        summary["derived"] = crate::io::run_output::derived_json(sys, res)?;
        Ok(summary)
    }

    /// The case file's bytes under the name of its copy beside the outputs
    /// ([`crate::io::provenance::CASE_COPY`]).
    pub fn copy_file(&self) -> Result<(String, Vec<u8>)> {
        copy_case_file(&self.path)
    }

    /// The warnings of a run of this case known before it starts: the case's own, then
    /// [`crate::simulate::preflight_warnings`].
    pub fn preflight_warnings(&self, sys: &System) -> Vec<Warning> {
        let mut w = self.warnings.clone();
        w.extend(crate::simulate::preflight_warnings(sys, &self.run));
        w
    }

    /// The file name of the case without its extension (names peers files).
    pub fn stem(&self) -> Option<String> {
        self.path
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
    }
}

/// `[Run]` for `[run]`: names the fix, not a missing table.
fn check_top_level_case(ctx: &Ctx, root: &toml::Table) -> Result<()> {
    const TOP: [&str; 9] = [
        "name",
        "star",
        "body",
        "states",
        "run",
        "compare",
        "insolation",
        "vplanet",
        "tides",
    ];
    for k in root.keys() {
        if let Some(want) = TOP.iter().find(|t| **t != k && t.eq_ignore_ascii_case(k)) {
            return Err(ctx.err(
                k,
                format!("unknown key: keys are case-sensitive; did you mean `{want}`?"),
            ));
        }
    }
    Ok(())
}

/// The system of an element case: `[star]` and its `[[body]]` tables.
fn read_element_system(
    ctx: &Ctx,
    star_t: Option<&toml::Table>,
    body_arr: Option<&Vec<toml::Value>>,
    constants: crate::system::Constants,
) -> Result<SystemSpec> {
    let Some(st) = star_t else {
        return Err(ctx.err("star", "missing table [star] with mass_msun (> 0)"));
    };
    let mut s = Table::new(ctx, "star", st);
    let m = s.req_f64("mass_msun", "> 0, solar masses")?;
    s.check("mass_msun", m, &limits::STAR_MASS_MSUN)?;
    let lum = s.opt_f64("luminosity_lsun")?;
    if let Some(l) = lum {
        s.check("luminosity_lsun", l, &limits::LUMINOSITY_LSUN)?;
    }
    s.finish(keys::STAR_KEYS)?;
    let Some(arr) = body_arr else {
        return Err(ctx.err("body", "no bodies: give at least one [[body]] table"));
    };
    let mut bodies = Vec::new();
    for (i, v) in arr.iter().enumerate() {
        let toml::Value::Table(bt) = v else {
            return Err(ctx.err(&format!("body[{i}]"), "expected a table"));
        };
        bodies.push(body::read_element_body(ctx, i, bt, constants)?);
    }
    Ok(SystemSpec {
        star_mass_msun: m,
        star_state: None,
        star_luminosity_lsun: lum,
        bodies,
    })
}

/// The provenance of an output of the case file `path` with `sets` applied: milank's
/// version and commit, the case file and its SHA-256, the process's command line, and the
/// name of the case's copy ([`crate::io::provenance::CASE_COPY`]).
pub(crate) fn provenance_json(path: &Path, sets: &[(String, String)]) -> serde_json::Value {
    use crate::io::provenance::{file_sha256, git_commit, CASE_COPY, VERSION};
    serde_json::json!({
        "milank_version": VERSION,
        "git_commit": git_commit(),
        "case_file": path.display().to_string(),
        "case_sha256": file_sha256(path),
        "command_line": std::env::args().collect::<Vec<_>>(),
        "copied_case": CASE_COPY,
        "sets": sets.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>(),
        "note": "the copied case is the file as given; the `sets` (--set KEY=VALUE) were \
                 applied on top of it",
    })
}

/// The bytes of the case file `path` under the name of its copy beside the outputs
/// ([`crate::io::provenance::CASE_COPY`]).
pub(crate) fn copy_case_file(path: &Path) -> Result<(String, Vec<u8>)> {
    let bytes = std::fs::read(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    Ok((crate::io::provenance::CASE_COPY.to_string(), bytes))
}
