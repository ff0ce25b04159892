//! `milank spectrum DIR --body NAME`: the leading spectral lines of a body's obliquity
//! variables and inclination in a `run` output.

use std::path::{Path, PathBuf};

use milank::error::{Error, Result};
use milank::io::analysis_tables::spectrum_csv;
use milank::io::run_table::RunTable;

/// Arguments of `spectrum`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A directory written by `milank run`.
    pub dir: PathBuf,
    /// The body.
    #[arg(long)]
    pub body: String,
    /// Number of lines per series.
    #[arg(long, default_value_t = 5)]
    pub peaks: usize,
}

/// Runs `spectrum`.
pub fn execute(a: Args) -> Result<()> {
    milank::system::validate_name("--body", &a.body)?;
    let text = spectrum_text(&a.dir, &a.body, a.peaks)?;
    super::print_stdout(&text)
}

/// The `spectrum` command on a `run` output: the lines of
/// [`milank::analysis::spectrum::body_spectrum`] of the columns of `DIR/<body>.csv`, as CSV
/// `series,rank,freq_arcsec_yr,amplitude,period_yr`.
pub fn spectrum_text(dir: &Path, body: &str, n_peaks: usize) -> Result<String> {
    use milank::analysis::spectrum::{body_spectrum, BodySeriesColumns};
    if n_peaks == 0 {
        return Err(Error::Usage("--peaks must be at least 1".into()));
    }
    let t = RunTable::read(dir, body)?;
    let path = dir.join(format!("{body}.csv"));
    let need = |n: &str| {
        t.col(n).ok_or_else(|| Error::Parse {
            file: path.clone(),
            message: format!("no column `{n}`"),
        })
    };
    let (time, p, q) = (need("time_yr")?, need("p")?, need("q")?);
    let (obl, psi, rate) = (
        t.col("obliquity_deg"),
        t.col("precession_angle_deg"),
        t.col("precession_rate_arcsec_yr"),
    );
    let cols = BodySeriesColumns {
        time_yr: &time,
        p: &p,
        q: &q,
        obliquity_deg: obl.as_deref(),
        precession_angle_deg: psi.as_deref(),
        precession_rate_arcsec_yr: rate.as_deref(),
    };
    let (lines, used) = body_spectrum(&cols, n_peaks, &path.display().to_string())?;
    if used < n_peaks {
        eprintln!(
            "milank: --peaks {n_peaks} is more than {} rows can resolve; giving {used} \
             lines per series (a quarter of the rows)",
            time.len()
        );
    }
    Ok(spectrum_csv(&lines))
}
