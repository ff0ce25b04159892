//! `milank cassini CASE --body NAME`: Cassini states of a body's spin axis (seed paper
//! Sect. 2.3) for every forcing inclination mode, over rotation periods.

use std::path::PathBuf;

use milank::analysis::cassini::cassini_table;
use milank::case::RunOverrides;
use milank::error::Result;
use milank::io::analysis_tables::cassini_csv;

/// Arguments of `cassini`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Case file (TOML).
    pub case: PathBuf,
    /// The body (needs a [body.spin] for its radius, mass and C/MR^2).
    #[arg(long)]
    pub body: String,
    /// Rotation periods LO:HI:N in days, log-spaced.
    #[arg(long, default_value = "0.25:20:200")]
    pub periods: String,
    /// Add the Ward & Hamilton (2004) approximations as four more columns.
    #[arg(long)]
    pub approx: bool,
}

/// Runs `cassini`.
pub fn execute(a: Args) -> Result<()> {
    let c = milank::case::Case::from_file(&a.case, &RunOverrides::default())?;
    let sys = c.prepare()?;
    let p = super::parse_periods(&a.periods)?;
    let rows = cassini_table(&sys, &a.body, &p, a.approx).map_err(super::body_error)?;
    let text = cassini_csv(&rows, a.approx);
    super::print_stdout(&text)
}
