//! `[run]`: how the case is run ([`RunSettings`]), with overrides from the caller (the
//! command line's `--model`, `--years`, `--output-years`).

use super::reader::{Ctx, Table};
use crate::error::{Error, Result};
use crate::nbody::{ElementFrame, NbodyMap};
use crate::simulate::{Model, NbodyOutput, RunSettings};
use crate::system::{limits, Constants, Plane};

/// Overrides of `[run]` values (from the command line or a script).
#[derive(Debug, Clone, Default)]
pub struct RunOverrides {
    /// Replaces `[run] model`.
    pub model: Option<Model>,
    /// Replaces `[run] years`.
    pub years: Option<f64>,
    /// Replaces `[run] output_years`.
    pub output_years: Option<f64>,
}

/// The one of `options` that `spell` spells `s`, or an error listing every spelling.
pub(crate) fn choice<T: Copy>(
    t: &Table,
    key: &str,
    s: &str,
    options: &[T],
    spell: impl Fn(T) -> &'static str,
) -> Result<T> {
    options
        .iter()
        .copied()
        .find(|o| spell(*o) == s)
        .ok_or_else(|| {
            let list: Vec<String> = options
                .iter()
                .map(|o| format!("\"{}\"", spell(*o)))
                .collect();
            t.err(key, format!("\"{s}\" is not one of {}", list.join(", ")))
        })
}

/// `[run]`: the settings and the constants profile (`constants`, default the paper's).
pub(crate) fn parse_run(
    ctx: &Ctx,
    root: &mut Table,
    overrides: &RunOverrides,
) -> Result<(RunSettings, Constants)> {
    let Some(rt) = root.opt_table("run")? else {
        return Err(ctx.err("run", "missing table [run] (needs years and output_years)"));
    };
    let mut t = Table::new(ctx, "run", rt);
    let years = t.req_f64("years", "years, non-zero; negative runs into the past")?;
    let output_years = t.req_f64("output_years", "years, > 0")?;
    let mut run = RunSettings::new(years, output_years);
    if let Some(s) = t.opt_str("model")? {
        run.model = choice(&t, "model", s, &Model::ALL, |m| m.as_str())?;
    }
    if let Some(s) = t.opt_str("plane")? {
        run.plane = choice(&t, "plane", s, &Plane::ALL, Plane::as_str)?;
    }
    let constants = match t.opt_str("constants")? {
        Some(s) => choice(&t, "constants", s, &Constants::ALL, Constants::name)?,
        None => Constants::default(),
    };
    if let Some(x) = t.opt_f64("tolerance")? {
        run.tolerance = t.check("tolerance", x, &limits::TOLERANCE)?;
    }
    if let Some(d) = t.opt_f64("dt_days")? {
        run.nbody.dt_days = Some(t.check("dt_days", d, &limits::DT_DAYS)?);
    }
    if let Some(s) = t.opt_str("elements")? {
        run.nbody.elements = choice(&t, "elements", s, &ElementFrame::ALL, ElementFrame::as_str)?;
    }
    if let Some(f) = t.opt_f64("filter_years")? {
        run.nbody.filter_years = Some(t.check("filter_years", f, &limits::FILTER_YEARS)?);
    }
    if let Some(s) = t.opt_str("nbody_output")? {
        run.nbody.output = choice(
            &t,
            "nbody_output",
            s,
            &NbodyOutput::ALL,
            NbodyOutput::as_str,
        )?;
    }
    if let Some(s) = t.opt_str("nbody_map")? {
        run.nbody.map = choice(&t, "nbody_map", s, &NbodyMap::ALL, NbodyMap::as_str)?;
    }
    t.finish(super::body::RUN_KEYS)?;
    Ok((apply_overrides(ctx, run, overrides)?, constants))
}

/// Applies `overrides` and checks the span and cadence (once, after the overrides): an
/// error names the key, with "(override)" when the value came from `overrides`.
fn apply_overrides(ctx: &Ctx, mut run: RunSettings, o: &RunOverrides) -> Result<RunSettings> {
    if let Some(m) = o.model {
        run.model = m;
    }
    if let Some(y) = o.years {
        run.years = y;
    }
    if let Some(x) = o.output_years {
        run.output_years = x;
    }
    let key = |overridden: bool, k: &str| {
        if overridden {
            format!("run.{k} (override)")
        } else {
            format!("run.{k}")
        }
    };
    let named = |e: Error, overridden: bool, k: &str| match e {
        Error::Invalid { message, .. } => ctx.err(&key(overridden, k), message),
        other => other,
    };
    limits::YEARS
        .check("run", "years", run.years)
        .map_err(|e| named(e, o.years.is_some(), "years"))?;
    limits::OUTPUT_YEARS
        .check("run", "output_years", run.output_years)
        .map_err(|e| named(e, o.output_years.is_some(), "output_years"))?;
    run.check_span()
        .map_err(|e| named(e, o.output_years.is_some(), "output_years"))?;
    if let Some(f) = run.nbody.filter_years {
        if f > run.years.abs() {
            return Err(ctx.err(
                "run.filter_years",
                format!(
                    "{f} yr is longer than the run (|years| = {} yr): the averaging blocks \
                     must fit in it (the default is 10 orbital periods, far shorter)",
                    run.years.abs()
                ),
            ));
        }
    }
    Ok(run)
}
