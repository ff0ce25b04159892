//! `milank compare CASE --out DIR`: the case under LL2, RD4 and N-body, compared
//! ([`crate::analysis::compare`]), the report written ([`crate::report::compare`]); exit 6
//! when a tolerance of the case's `[compare]` is exceeded.

use std::path::PathBuf;

use crate::analysis::compare::{compare_system, tolerance_error, Comparison};
use crate::case::Case;
use crate::error::Result;
use crate::io::peers::read_rebound_freqs;

use super::SpanArgs;

/// Arguments of `compare`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Case file (TOML).
    pub case: PathBuf,
    #[command(flatten)]
    /// Output directory.
    pub out: super::OutArgs,
    #[command(flatten)]
    /// Span overrides.
    pub span: SpanArgs,
    /// No progress bar, no summary line.
    #[arg(long)]
    pub quiet: bool,
}

/// The comparison of a case: its system under the three models with its `[compare]`
/// tolerances and the REBOUND peers file of the case, if one exists
/// ([`crate::io::peers`]).
pub fn compare_case(c: &Case, progress: bool) -> Result<Comparison> {
    let sys = c.prepare()?;
    let mut peer_warnings = Vec::new();
    let peers = read_rebound_freqs(&c.path, &mut peer_warnings);
    let mut cmp = compare_system(
        &sys,
        &c.run,
        c.compare.clone().unwrap_or_default(),
        peers.as_ref(),
        &c.warnings,
        progress,
    )
    .map_err(|e| e.in_file(&c.path))?;
    peer_warnings.append(&mut cmp.warnings);
    cmp.warnings = peer_warnings;
    cmp.case_name = c.name.clone();
    cmp.case_file = c.path.clone();
    Ok(cmp)
}

/// Runs `compare`.
pub fn execute(a: Args) -> Result<()> {
    let c = super::load_case(&a.case, None, &a.span)?;
    let out = super::open_output(&a.out, &c.path)?;
    let mut cmp = compare_case(&c, !a.quiet)?;
    super::print_warnings(&cmp.warnings);
    let mut files = crate::report::compare::render(&mut cmp)?;
    files.push(super::case_copy(&c)?);
    let dir = super::write_output(out, &files)?;
    let partial = format!(
        "the comparison of the output up to then is in {}",
        dir.display()
    );
    if let Some(e) = cmp.runs.iter().find_map(|r| r.stop_error(&partial)) {
        return Err(e);
    }
    if !a.quiet {
        let times: Vec<String> = cmp
            .runs
            .iter()
            .map(|r| format!("{} {:.1} s", r.model.as_str(), r.run_time_s))
            .collect();
        eprintln!(
            "milank: compare {} ({} yr; {}) written to {}: {}",
            c.name,
            c.run.years,
            times.join(", "),
            dir.display(),
            if cmp.failures().is_empty() {
                "PASS"
            } else {
                "FAIL"
            }
        );
    }
    if let Some(e) = tolerance_error(&cmp) {
        return Err(e);
    }
    Ok(())
}
