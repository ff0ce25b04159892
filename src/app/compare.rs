//! `milank compare CASE --out DIR`: the case under LL2, RD4 and N-body, compared
//! ([`milank::analysis::compare`]), the report written ([`milank_report::compare`]); exit 6
//! when a tolerance of the case's `[compare]` is exceeded.

use std::path::PathBuf;

use milank::analysis::compare::tolerance_error;
use milank::error::Result;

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

/// Runs `compare`.
pub fn execute(a: Args) -> Result<()> {
    let c = super::load_case(&a.case, None, &a.span)?;
    let out = super::open_output(&a.out, &c.path)?;
    let mut cmp = c.compare(&mut crate::progress::bar(!a.quiet, c.run.years))?;
    super::print_warnings(&cmp.warnings);
    let mut files = milank_report::compare::render(&mut cmp)?;
    files.push(c.copy_file()?);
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
