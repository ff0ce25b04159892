//! `milank run CASE --out DIR`: runs a case and writes `DIR/<body>.csv` and
//! `DIR/summary.json` (README.md, "Commands").

use std::path::PathBuf;

use crate::error::Result;
use crate::io::run_output::{body_csv, summary_json};

use super::SpanArgs;

/// Arguments of `run`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Case file (TOML).
    pub case: PathBuf,
    /// Output directory (written atomically: created or replaced when complete).
    #[arg(long)]
    pub out: PathBuf,
    /// Orbit model (overrides the case's `[run] model`).
    #[arg(long, help = "Orbit model: ll2 | rd4 | nbody (overrides [run] model).")]
    pub model: Option<String>,
    #[command(flatten)]
    /// Span overrides.
    pub span: SpanArgs,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `run`.
pub fn execute(a: Args) -> Result<()> {
    let model = super::parse_model(a.model.as_deref())?;
    let c = super::load_case(&a.case, model, &a.span)?;
    let sys = c.prepare()?;
    let res = c.run_prepared(&sys, !a.quiet)?;
    super::print_warnings(&res.warnings);
    let mut files: Vec<(String, Vec<u8>)> = res
        .bodies
        .iter()
        .map(|b| (format!("{}.csv", b.name), body_csv(b).into_bytes()))
        .collect();
    let summary = serde_json::to_string_pretty(&summary_json(&c.name, &c.path, &res))
        .expect("summary.json holds only strings and numbers");
    files.push(("summary.json".into(), summary.into_bytes()));
    let dir = super::write_dir(&a.out, &files)?;
    if let Some(e) = res.stop_error(&format!(
        "the output up to then is in {} (summary.json has \"complete\": false)",
        dir.display()
    )) {
        return Err(e);
    }
    if !a.quiet {
        eprintln!(
            "milank: {} ({} model, {} yr) written to {} in {:.2} s",
            c.name,
            res.model.as_str(),
            res.years(),
            dir.display(),
            res.run_time_s
        );
    }
    Ok(())
}
