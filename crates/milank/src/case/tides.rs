//! Tides cases: a top-level `[tides]` table makes a case a star and one planet under
//! equilibrium tides alone ([`crate::tides`]), read into a [`TideCase`] (its
//! [`TideSpec`]). The keys are in docs/case-file.md ("Tides cases"); each is checked as it
//! is read against its range in [`crate::system::limits`].
//!
//! `[tides]` holds the model (`"cpl"` or `"ctl"`), the span (`years`, `output_years`:
//! a tides case has no `[run]`), the tolerance and the constants profile; `[star]` the
//! star's mass and radius; the one `[[body]]` the planet's mass, radius, `a` and `e`;
//! `[star.tides]` and `[body.tides]` each body's tidal parameters and spin.

use std::path::{Path, PathBuf};

use super::reader::{self, type_name, Ctx, Table};
use crate::constants::{AU_M, DAYS_PER_YEAR, REARTH_AU, SECONDS_PER_YEAR};
use crate::error::{Error, Result};
use crate::system::conventions::VPLANET_RSUN_M;
use crate::system::{limits, validate_name, Constants};
use crate::tides::cpl::CplEquilibrium;
use crate::tides::evolve::{LockRule, TideModel};
use crate::tides::spec::{TideSpec, DEFAULT_TOLERANCE};
use crate::tides::{PairState, PerBody, TidalBody};

/// The top-level keys of a tides case.
pub(crate) const ROOT_KEYS: &str = "name, star, body, tides";
/// Keys of `[tides]`.
pub(crate) const TIDES_KEYS: &str = "model, years, output_years, tolerance, constants";
/// Keys of `[star]` in a tides case.
pub(crate) const STAR_KEYS: &str = "mass_msun, radius_rsun | radius_au, tides";
/// Keys of the `[[body]]` of a tides case.
pub(crate) const BODY_KEYS: &str =
    "name, mass_mearth | mass_mjup | mass_msun, a_au, e, radius_rearth, tides";
/// Keys of `[star.tides]` and `[body.tides]`.
pub(crate) const BODY_TIDE_KEYS: &str = "k2, tidal_q | tidal_tau_s, rad_gyra, rot_period_days, \
obliquity_deg, max_lock_diff, force_eq_spin";

/// Overrides of `[tides]` values (the command line's `--years`, `--output-years`).
#[derive(Debug, Clone, Default)]
pub struct TideOverrides {
    /// Replaces `[tides] years`.
    pub years: Option<f64>,
    /// Replaces `[tides] output_years`.
    pub output_years: Option<f64>,
}

/// A parsed tides case.
#[derive(Debug, Clone, PartialEq)]
pub struct TideCase {
    /// `name`.
    pub name: String,
    /// The file it came from.
    pub path: PathBuf,
    /// The planet's `name`.
    pub planet_name: String,
    /// `[tides] model`: `"cpl"`, `"ctl"` or `"nbody"` (the CTL pair in the N-body map,
    /// [`crate::tides::nbody_pair`]).
    pub model_name: &'static str,
    /// `[tides] constants`: the profile the masses were read with.
    pub constants: Constants,
    /// The pair, model, locking and span.
    pub spec: TideSpec,
}

/// Whether a parsed case table is a tides case (it has `[tides]`).
pub fn is_tides_case(root: &toml::Table) -> bool {
    root.contains_key("tides")
}

impl TideCase {
    /// Reads and checks a tides case file.
    pub fn from_file(path: &Path, overrides: &TideOverrides) -> Result<TideCase> {
        let text = reader::read_text(path, "case file", reader::MAX_CASE_BYTES)?;
        TideCase::from_str(&text, path, overrides)
    }

    /// Parses tides case text; `path` names the file in messages.
    pub fn from_str(text: &str, path: &Path, overrides: &TideOverrides) -> Result<TideCase> {
        let root = super::parse_toml(text, path)?;
        TideCase::from_table(&root, path, overrides)
    }

    /// Reads a tides case from its parsed TOML table.
    pub fn from_table(
        root: &toml::Table,
        path: &Path,
        overrides: &TideOverrides,
    ) -> Result<TideCase> {
        let ctx = Ctx { file: path };
        if !is_tides_case(root) {
            return Err(ctx.err(
                "tides",
                "missing table [tides] (model, years, output_years): not a tides case",
            ));
        }
        if root.contains_key("run") {
            return Err(ctx.err(
                "run",
                "a tides case takes years, output_years and tolerance in [tides]; remove [run]",
            ));
        }
        let mut r = Table::new(&ctx, "", root);
        let name = r.req_str("name")?.to_string();
        let Some(tt) = r.opt_table("tides")? else {
            unreachable!("checked above")
        };
        let st = r.opt_table("star")?;
        let body_arr = match r.get("body") {
            None => None,
            Some(toml::Value::Array(a)) => Some(a),
            Some(v) => {
                return Err(ctx.err(
                    "body",
                    format!("expected one [[body]] table, found {}", type_name(v)),
                ))
            }
        };
        r.finish(ROOT_KEYS)?;

        let run = read_tides_table(&ctx, tt, overrides)?;
        let (m_star, r_star_au, star_t) = read_star(&ctx, st, run.cpl)?;
        let planet = read_planet(&ctx, body_arr, run.cpl, run.constants)?;
        let spec = build_spec(&run, (m_star, r_star_au, &star_t), &planet);
        if run.nbody {
            crate::tides::nbody_pair::check(&spec).map_err(|e| e.in_file(path))?;
        }
        spec.validate().map_err(|e| match e {
            Error::Invalid { key, message } if key == "tides.a_au" => Error::Config {
                file: path.to_path_buf(),
                key: format!("body \"{}\".a_au", planet.name),
                message,
            },
            other => other.in_file(path),
        })?;
        Ok(TideCase {
            name,
            path: path.to_path_buf(),
            planet_name: planet.name,
            model_name: match (run.cpl, run.nbody) {
                (true, _) => "cpl",
                (false, false) => "ctl",
                (false, true) => "nbody",
            },
            constants: run.constants,
            spec,
        })
    }

    /// Runs the pair: the secular model ([`TideSpec::run`]) or, for `model = "nbody"`, the
    /// N-body map ([`crate::tides::nbody_pair::evolve_nbody`]).
    pub fn run(&self) -> Result<crate::tides::evolve::TideHistory> {
        if self.model_name == "nbody" {
            crate::tides::nbody_pair::evolve_nbody(&self.spec)
        } else {
            self.spec.run()
        }
    }

    /// Where an output of this case came from (as [`super::Case::provenance_json`]).
    pub fn provenance_json(&self) -> serde_json::Value {
        super::provenance_json(&self.path, &[])
    }

    /// The `summary.json` of a run of this case: the run's summary
    /// ([`crate::io::tides_output::summary_json`]) with the case, its model, span and
    /// tolerance, and its `provenance` ([`TideCase::provenance_json`]).
    pub fn summary_json(
        &self,
        h: &crate::tides::evolve::TideHistory,
        run_time_s: f64,
    ) -> serde_json::Value {
        let mut v = crate::io::tides_output::summary_json(h, run_time_s);
        v["case"] = self.name.clone().into();
        v["case_file"] = self.path.display().to_string().into();
        v["planet"] = self.planet_name.clone().into();
        v["model"] = self.model_name.into();
        v["constants"] = self.constants.name().into();
        v["years"] = self.spec.years.into();
        v["output_years"] = self.spec.output_years.into();
        v["tolerance"] = self.spec.rel_tol.into();
        v["provenance"] = self.provenance_json();
        v
    }

    /// The case file's bytes under the name of its copy beside the outputs.
    pub fn copy_file(&self) -> Result<(String, Vec<u8>)> {
        super::copy_case_file(&self.path)
    }
}

/// A span value of `[tides]` with its override: the error names the key, with
/// "(override)" when the value came from the caller.
fn span_value(
    ctx: &Ctx,
    k: &str,
    file: f64,
    over: Option<f64>,
    limit: &limits::Limit,
) -> Result<f64> {
    let x = over.unwrap_or(file);
    if limit.contains(x) {
        Ok(x)
    } else {
        let key = if over.is_some() {
            format!("tides.{k} (override)")
        } else {
            format!("tides.{k}")
        };
        Err(ctx.err(&key, limit.message(x)))
    }
}

/// `[tides]`: the model, the span (with the overrides), the tolerance, the constants.
struct TidesRun {
    cpl: bool,
    /// `model = "nbody"` (read as `"ctl"`: time lags).
    nbody: bool,
    years: f64,
    output_years: f64,
    rel_tol: f64,
    constants: Constants,
}

fn read_tides_table(ctx: &Ctx, tt: &toml::Table, overrides: &TideOverrides) -> Result<TidesRun> {
    let mut t = Table::new(ctx, "tides", tt);
    let (cpl, nbody) = match t.req_str("model")? {
        "cpl" => (true, false),
        "ctl" => (false, false),
        "nbody" => (false, true),
        s => {
            return Err(t.err(
                "model",
                format!(
                "\"{s}\" is not one of \"cpl\" (constant phase lag), \"ctl\" (constant time lag), \
                 \"nbody\" (constant time lag as a force in the N-body map)"
            ),
            ))
        }
    };
    let years = t.req_f64("years", "years, > 0")?;
    let output_years = t.req_f64("output_years", "years, > 0")?;
    let rel_tol = match t.opt_f64("tolerance")? {
        Some(x) => t.check("tolerance", x, &limits::TOLERANCE)?,
        None => DEFAULT_TOLERANCE,
    };
    let constants = match t.opt_str("constants")? {
        Some(s) => super::run::choice(&t, "constants", s, &Constants::ALL, Constants::name)?,
        None => Constants::default(),
    };
    t.finish(TIDES_KEYS)?;
    let years = span_value(ctx, "years", years, overrides.years, &limits::TIDE_YEARS)?;
    let output_years = span_value(
        ctx,
        "output_years",
        output_years,
        overrides.output_years,
        &limits::OUTPUT_YEARS,
    )?;
    Ok(TidesRun {
        cpl,
        nbody,
        years,
        output_years,
        rel_tol,
        constants,
    })
}

/// `[star]` of a tides case: its mass (Msun), its radius (au) and its `[star.tides]`.
fn read_star(ctx: &Ctx, st: Option<&toml::Table>, cpl: bool) -> Result<(f64, f64, Parsed)> {
    let Some(st) = st else {
        return Err(ctx.err(
            "star",
            "missing table [star] with mass_msun, radius_rsun or radius_au, and [star.tides]",
        ));
    };
    let mut s = Table::new(ctx, "star", st);
    let m_star = s.req_f64("mass_msun", "> 0, solar masses")?;
    s.check("mass_msun", m_star, &limits::STAR_MASS_MSUN)?;
    let r_star_au = star_radius_au(&mut s)?;
    let star_t = body_tides(&mut s, cpl)?;
    s.finish(STAR_KEYS)?;
    Ok((m_star, r_star_au, star_t))
}

/// The one `[[body]]` of a tides case.
struct Planet {
    name: String,
    mass_msun: f64,
    a_au: f64,
    e: f64,
    radius_rearth: f64,
    tides: Parsed,
}

fn read_planet(
    ctx: &Ctx,
    body_arr: Option<&Vec<toml::Value>>,
    cpl: bool,
    constants: Constants,
) -> Result<Planet> {
    let Some(arr) = body_arr else {
        return Err(ctx.err("body", "missing: give the planet as one [[body]] table"));
    };
    if arr.len() != 1 {
        return Err(ctx.err(
            "body",
            format!(
                "{} [[body]] tables: tides act between the star and one planet; N-planet \
                 tidal systems are not modelled",
                arr.len()
            ),
        ));
    }
    let toml::Value::Table(bt) = &arr[0] else {
        return Err(ctx.err("body[0]", "expected a table"));
    };
    let label = match bt.get("name") {
        Some(toml::Value::String(n)) => format!("body \"{n}\""),
        _ => "body[0]".to_string(),
    };
    let mut b = Table::new(ctx, label, bt);
    let name = b.req_str("name")?.to_string();
    validate_name(&b.key("name"), &name).map_err(|e| e.in_file(ctx.file))?;
    let mass_msun = super::body::parse_mass(&mut b, constants)?;
    let a_au = b.req_f64("a_au", "au, > 0")?;
    b.check("a_au", a_au, &limits::A_AU)?;
    let e = b.req_f64("e", "[0, 1)")?;
    b.check("e", e, &limits::E)?;
    let radius_rearth = b.req_f64("radius_rearth", "Earth radii, > 0")?;
    b.check("radius_rearth", radius_rearth, &limits::RADIUS_REARTH)?;
    let tides = body_tides(&mut b, cpl)?;
    b.finish(BODY_KEYS)?;
    Ok(Planet {
        name,
        mass_msun,
        a_au,
        e,
        radius_rearth,
        tides,
    })
}

/// The spec of a read case: the pair (masses scaled to the constants profile's EqTide G M),
/// the model with its lags, the lock rule, the span.
fn build_spec(
    run: &TidesRun,
    (m_star, r_star_au, star_t): (f64, f64, &Parsed),
    p: &Planet,
) -> TideSpec {
    let scale = run.constants.eqtide_mass_scale();
    let body = |m: f64, r_au: f64, t: &Parsed| TidalBody {
        mass_msun: m * scale,
        radius_au: r_au,
        k2: t.k2,
        rad_gyra: t.rad_gyra,
        rot_rate_rad_yr: std::f64::consts::TAU / t.rot_period_days * DAYS_PER_YEAR,
        obliquity_rad: t.obliquity_deg.to_radians(),
    };
    let planet_t = &p.tides;
    let state = PairState {
        star: body(m_star, r_star_au, star_t),
        planet: body(p.mass_msun, p.radius_rearth * REARTH_AU, planet_t),
        a_au: p.a_au,
        e: p.e,
    };
    let model = if run.cpl {
        TideModel::Cpl {
            q: PerBody {
                star: star_t.lag,
                planet: planet_t.lag,
            },
            equilibrium: CplEquilibrium::Discrete,
        }
    } else {
        TideModel::Ctl {
            tau_yr: PerBody {
                star: star_t.lag / SECONDS_PER_YEAR,
                planet: planet_t.lag / SECONDS_PER_YEAR,
            },
        }
    };
    let lock = LockRule {
        max_lock_diff: PerBody {
            star: star_t.max_lock_diff,
            planet: planet_t.max_lock_diff,
        },
        force_eq_spin: PerBody {
            star: star_t.force_eq_spin,
            planet: planet_t.force_eq_spin,
        },
    };
    TideSpec {
        state,
        model,
        lock,
        years: run.years,
        output_years: run.output_years,
        rel_tol: run.rel_tol,
    }
}

/// The star's radius, au, from exactly one of `radius_rsun` (solar radii, VPLanet's
/// `RSUN`) and `radius_au` in the table `t` ([star] or [star.tides]).
fn star_radius_au(t: &mut Table) -> Result<f64> {
    match (t.opt_f64("radius_rsun")?, t.opt_f64("radius_au")?) {
        (Some(r), None) => {
            Ok(t.check("radius_rsun", r, &limits::STAR_RADIUS_RSUN)? * VPLANET_RSUN_M / AU_M)
        }
        (None, Some(r)) => t.check("radius_au", r, &limits::STAR_RADIUS_AU),
        (Some(_), Some(_)) => Err(t.err(
            "radius_au",
            "give one of radius_rsun and radius_au, not both",
        )),
        (None, None) => Err(t.err(
            "radius_rsun",
            "missing: give radius_rsun (solar radii) or radius_au (the radius of the \
             star's tidal bulge)",
        )),
    }
}

/// `k2` and the lag of a tides table: `tidal_q` (CPL) or `tidal_tau_s` (CTL, seconds); the
/// other model's lag is refused by name.
fn love_and_lag(t: &mut Table, cpl: bool) -> Result<(f64, f64)> {
    let k2 = t.req_f64("k2", limits::K2.allowed)?;
    t.check("k2", k2, &limits::K2)?;
    let (want, other, limit) = if cpl {
        ("tidal_q", "tidal_tau_s", &limits::TIDAL_Q)
    } else {
        ("tidal_tau_s", "tidal_q", &limits::TIDAL_TAU_S)
    };
    if t.has(other) {
        return Err(t.err(
            other,
            format!(
                "belongs to the {} model; [tides] model = \"{}\" takes {want}",
                if cpl {
                    "CTL (time lag)"
                } else {
                    "CPL (phase lag)"
                },
                if cpl { "cpl" } else { "ctl" }
            ),
        ));
    }
    let lag = t.req_f64(want, limit.allowed)?;
    t.check(want, lag, limit)?;
    Ok((k2, lag))
}

/// `max_lock_diff` (optional) and `force_eq_spin` (default false) of a tides table.
fn lock_options(t: &mut Table) -> Result<(Option<f64>, bool)> {
    let max_lock_diff = match t.opt_f64("max_lock_diff")? {
        Some(d) => Some(t.check("max_lock_diff", d, &limits::MAX_LOCK_DIFF)?),
        None => None,
    };
    let force_eq_spin = t.opt_bool("force_eq_spin")?.unwrap_or(false);
    Ok((max_lock_diff, force_eq_spin))
}

/// One body's `[... .tides]`.
struct Parsed {
    k2: f64,
    /// Q (CPL) or tau in seconds (CTL).
    lag: f64,
    rad_gyra: f64,
    rot_period_days: f64,
    obliquity_deg: f64,
    max_lock_diff: Option<f64>,
    force_eq_spin: bool,
}

/// The `tides` sub-table of `parent` (`[star.tides]`, `[body.tides]`; required).
fn body_tides(parent: &mut Table, cpl: bool) -> Result<Parsed> {
    let Some(tt) = parent.opt_table("tides")? else {
        return Err(parent.err(
            "tides",
            format!(
                "missing table (required: k2, {}, rad_gyra, rot_period_days)",
                if cpl { "tidal_q" } else { "tidal_tau_s" }
            ),
        ));
    };
    let mut t = Table::new(parent.ctx, parent.key("tides"), tt);
    let (k2, lag) = love_and_lag(&mut t, cpl)?;
    let rad_gyra = t.req_f64("rad_gyra", limits::RAD_GYRA.allowed)?;
    t.check("rad_gyra", rad_gyra, &limits::RAD_GYRA)?;
    let rot = t.req_f64("rot_period_days", "days, > 0")?;
    t.check("rot_period_days", rot, &limits::ROT_PERIOD_DAYS)?;
    let obl = t.opt_f64("obliquity_deg")?.unwrap_or(0.0);
    t.check("obliquity_deg", obl, &limits::OBLIQUITY_DEG)?;
    let (max_lock_diff, force_eq_spin) = lock_options(&mut t)?;
    t.finish(BODY_TIDE_KEYS)?;
    Ok(Parsed {
        k2,
        lag,
        rad_gyra,
        rot_period_days: rot,
        obliquity_deg: obl,
        max_lock_diff,
        force_eq_spin,
    })
}

/// Keys of `[tides]` in a run case (a case with `[run]`).
pub(crate) const RUN_TIDES_KEYS: &str = "model, dynamic_j2, alpha_rel_tol";
/// Keys of `[body.tides]` in a run case.
pub(crate) const RUN_BODY_TIDE_KEYS: &str =
    "k2, tidal_q | tidal_tau_s, max_lock_diff, force_eq_spin";
/// Keys of `[star.tides]` in a run case (the star's tide, acting on the orbits through the
/// tidal RD4 orbit).
pub(crate) const RUN_STAR_TIDE_KEYS: &str =
    "k2, tidal_q | tidal_tau_s, rad_gyra, rot_period_days, obliquity_deg, radius_rsun | radius_au";

/// The tides of a run case: a `[tides]` table beside `[run]`, a `[body.tides]` in one or
/// more spin bodies and optionally `[star.tides]` (docs/case-file.md, "Spin runs with
/// tides").
#[derive(Debug, Clone, PartialEq)]
pub struct RunTides {
    /// The bodies with `[body.tides]`, in file order: name and tide (`k2 = 0` is no tide
    /// on that body).
    pub bodies: Vec<(String, crate::spin::SpinTide)>,
    /// `[star.tides]`: the star's tide, its lag in the model's unit (`Q`, or the time lag
    /// in years), its spin and radius.
    pub star: Option<crate::orbit::rd4_tidal::TideParams>,
    /// `[tides] alpha_rel_tol`: when the tidal RD4 orbit recomputes its pair functions
    /// (default [`crate::orbit::rd4_tidal::DEFAULT_ALPHA_REL_TOL`]).
    pub alpha_rel_tol: f64,
}

/// Whether a case with `[tides]` is a run case with a tide (it has `[run]` too).
pub fn is_run_with_tides(root: &toml::Table) -> bool {
    is_tides_case(root) && root.contains_key("run")
}

/// `[tides]` of a run case: `(cpl, dynamic_j2, alpha_rel_tol)`.
fn read_run_tides_table(ctx: &Ctx, tt: &toml::Table) -> Result<(bool, bool, f64)> {
    let mut t = Table::new(ctx, "tides", tt);
    let cpl = match t.req_str("model")? {
        "cpl" => true,
        "ctl" => false,
        s => {
            return Err(t.err(
                "model",
                format!(
                "\"{s}\" is not one of \"cpl\" (constant phase lag), \"ctl\" (constant time lag)"
            ),
            ))
        }
    };
    let dynamic_j2 = t.opt_bool("dynamic_j2")?.unwrap_or(false);
    let alpha_rel_tol = match t.opt_f64("alpha_rel_tol")? {
        Some(x) => t.check("alpha_rel_tol", x, &limits::ALPHA_REL_TOL)?,
        None => crate::orbit::rd4_tidal::DEFAULT_ALPHA_REL_TOL,
    };
    for k in ["years", "output_years", "tolerance", "constants"] {
        if t.has(k) {
            return Err(t.err(k, "a run case takes it from [run]; remove it from [tides]"));
        }
    }
    t.finish(RUN_TIDES_KEYS)?;
    Ok((cpl, dynamic_j2, alpha_rel_tol))
}

/// Splits a run case with `[tides]` into the case without its tide tables (read as any run
/// case) and its [`RunTides`].
pub(crate) fn split_run_tides(ctx: &Ctx, root: &toml::Table) -> Result<(toml::Table, RunTides)> {
    let mut rest = root.clone();
    let Some(toml::Value::Table(tt)) = rest.remove("tides") else {
        return Err(ctx.err("tides", "expected a table [tides] (model, dynamic_j2)"));
    };
    let (cpl, dynamic_j2, alpha_rel_tol) = read_run_tides_table(ctx, &tt)?;
    let mut star = None;
    if let Some(toml::Value::Table(st)) = rest.get_mut("star") {
        if let Some(v) = st.remove("tides") {
            let toml::Value::Table(stt) = v else {
                return Err(ctx.err("star.tides", "expected a table"));
            };
            star = Some(run_star_tide(ctx, &stt, cpl)?);
        }
    }
    let mut bodies_found = Vec::new();
    if let Some(toml::Value::Array(bodies)) = rest.get_mut("body") {
        for (i, b) in bodies.iter_mut().enumerate() {
            let toml::Value::Table(bt) = b else { continue };
            let Some(bt_tides) = bt.remove("tides") else {
                continue;
            };
            let name = match bt.get("name") {
                Some(toml::Value::String(n)) => n.clone(),
                _ => format!("body[{i}]"),
            };
            let label = format!("body \"{name}\"");
            if !bt.contains_key("spin") {
                return Err(ctx.err(
                    &format!("{label}.tides"),
                    "the tide acts on a spin: give this body a [body.spin] table",
                ));
            }
            let toml::Value::Table(bt_tides) = bt_tides else {
                return Err(ctx.err(&format!("{label}.tides"), "expected a table"));
            };
            let tide = run_body_tide(ctx, &format!("{label}.tides"), &bt_tides, cpl, dynamic_j2)?;
            bodies_found.push((name, tide));
        }
    }
    if bodies_found.is_empty() {
        return Err(ctx.err(
            "tides",
            "[tides] in a run case needs a spin body with a [body.tides] table (k2, tidal_q or \
             tidal_tau_s)",
        ));
    }
    Ok((
        rest,
        RunTides {
            bodies: bodies_found,
            star,
            alpha_rel_tol,
        },
    ))
}

/// `[star.tides]` of a run case.
fn run_star_tide(
    ctx: &Ctx,
    tt: &toml::Table,
    cpl: bool,
) -> Result<crate::orbit::rd4_tidal::TideParams> {
    let mut t = Table::new(ctx, "star.tides", tt);
    let (k2, lag) = love_and_lag(&mut t, cpl)?;
    let rad_gyra = t.req_f64("rad_gyra", limits::RAD_GYRA.allowed)?;
    t.check("rad_gyra", rad_gyra, &limits::RAD_GYRA)?;
    let rot = t.req_f64("rot_period_days", "days, > 0")?;
    t.check("rot_period_days", rot, &limits::ROT_PERIOD_DAYS)?;
    let obl = t.opt_f64("obliquity_deg")?.unwrap_or(0.0);
    t.check("obliquity_deg", obl, &limits::OBLIQUITY_DEG)?;
    let radius_au = star_radius_au(&mut t)?;
    t.finish(RUN_STAR_TIDE_KEYS)?;
    Ok(crate::orbit::rd4_tidal::TideParams {
        radius_au,
        k2,
        lag: if cpl { lag } else { lag / SECONDS_PER_YEAR },
        rad_gyra,
        rot_rate_rad_yr: std::f64::consts::TAU / rot * DAYS_PER_YEAR,
        obliquity_rad: obl.to_radians(),
    })
}

/// One `[body.tides]` of a run case.
fn run_body_tide(
    ctx: &Ctx,
    label: &str,
    tt: &toml::Table,
    cpl: bool,
    dynamic_j2: bool,
) -> Result<crate::spin::SpinTide> {
    let mut t = Table::new(ctx, label, tt);
    for (k, from) in [
        ("rad_gyra", "[body.spin] moi (= rad_gyra^2)"),
        ("rot_period_days", "[body.spin] rot_period_days"),
        ("obliquity_deg", "[body.spin] obliquity_deg"),
    ] {
        if t.has(k) {
            return Err(t.err(
                k,
                format!("a spin run takes it from {from}; remove it here"),
            ));
        }
    }
    let (k2, lag) = love_and_lag(&mut t, cpl)?;
    let (max_lock_diff, force_eq_spin) = lock_options(&mut t)?;
    t.finish(RUN_BODY_TIDE_KEYS)?;
    let model = if cpl {
        TideModel::Cpl {
            q: PerBody {
                star: lag,
                planet: lag,
            },
            equilibrium: CplEquilibrium::Discrete,
        }
    } else {
        let tau = lag / SECONDS_PER_YEAR;
        TideModel::Ctl {
            tau_yr: PerBody {
                star: tau,
                planet: tau,
            },
        }
    };
    Ok(crate::spin::SpinTide {
        model,
        k2,
        max_lock_diff,
        force_eq_spin,
        dynamic_j2,
    })
}
