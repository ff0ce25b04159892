//! `milank tides CASE --out DIR`: a star and one planet under equilibrium tides alone (a
//! case with `[tides]`); writes `DIR/tides.csv` and `DIR/summary.json` and prints each
//! body's lock time (docs/commands.md, `milank tides`).

use std::path::PathBuf;
use std::time::Instant;

use milank::case::tides::{TideCase, TideOverrides};
use milank::error::{Error, Result};

/// Arguments of `tides`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Tides case file (TOML, with a `[tides]` table).
    pub case: PathBuf,
    #[command(flatten)]
    /// Output directory.
    pub out: super::OutArgs,
    /// Length of the run, years (overrides the case's tides.years).
    #[arg(long, allow_hyphen_values = true)]
    pub years: Option<f64>,
    /// Output interval, years (overrides the case's tides.output_years).
    #[arg(long, allow_hyphen_values = true)]
    pub output_years: Option<f64>,
    /// Print nothing on success.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `tides`.
pub fn execute(a: Args) -> Result<()> {
    let overrides = TideOverrides {
        years: a.years,
        output_years: a.output_years,
    };
    let c = TideCase::from_file(&a.case, &overrides).map_err(|e| match e {
        Error::Config { key, message, .. } if key.ends_with(" (override)") => {
            let flag = key
                .trim_end_matches(" (override)")
                .trim_start_matches("tides.")
                .replace('_', "-");
            Error::Usage(format!("--{flag}: {message}"))
        }
        other => other,
    })?;
    let out = super::open_output(&a.out, &c.path)?;
    let start = Instant::now();
    let h = c.run().map_err(|e| e.in_file(&c.path))?;
    let run_time_s = start.elapsed().as_secs_f64();
    let summary = serde_json::to_string_pretty(&c.summary_json(&h, run_time_s))
        .expect("summary.json holds only strings, numbers and booleans");
    let files = vec![
        (
            "tides.csv".to_string(),
            milank::io::tides_output::csv(&h).into_bytes(),
        ),
        ("summary.json".to_string(), summary.into_bytes()),
        c.copy_file()?,
    ];
    let dir = super::write_output(out, &files)?;
    if !a.quiet {
        let lock = |t: Option<f64>| match t {
            Some(t) => format!("locked at {} yr", milank::io::fmt_f64(t)),
            None => "not locked".to_string(),
        };
        println!(
            "{}: {} {}, star {} ({} yr, {} steps)",
            c.name,
            c.planet_name,
            lock(h.lock_time_yr.planet),
            lock(h.lock_time_yr.star),
            milank::io::fmt_f64(c.spec.years),
            h.steps
        );
        eprintln!(
            "milank: {} ({} tides, {} yr) written to {} in {:.2} s",
            c.name,
            c.model_name.to_uppercase(),
            milank::io::fmt_f64(c.spec.years),
            dir.display(),
            run_time_s
        );
    }
    Ok(())
}
