//! `milank spectrum DIR --body NAME`: the leading spectral lines of a body's obliquity
//! variables and inclination in a `run` output.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::io::fmt_f64;
use crate::io::run_table::RunTable;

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
    crate::system::validate_name("--body", &a.body)?;
    let text = spectrum_text(&a.dir, &a.body, a.peaks)?;
    super::print_stdout(&text)
}

/// The `spectrum` command on a `run` output: the leading lines (NAFF, Hann window) of
/// zeta + i xi (obliquity variables, if the body has a spin) and q + i p (inclination), and the
/// natural precession rates R(eps) at the obliquity's min and max. CSV
/// `series,rank,freq_arcsec_yr,amplitude,period_yr`.
pub fn spectrum_text(dir: &Path, body: &str, n_peaks: usize) -> Result<String> {
    use crate::analysis::spectrum::frequency_analysis;
    use rustfft::num_complex::Complex64;
    let t = RunTable::read(dir, body)?;
    let path = dir.join(format!("{body}.csv"));
    let need = |n: &str| {
        t.col(n).ok_or_else(|| Error::Parse {
            file: path.clone(),
            message: format!("no column `{n}`"),
        })
    };
    let time = need("time_yr")?;
    if time.len() < 16 {
        return Err(Error::Argument(format!(
            "{}: {} rows are too few for a spectrum (at least 16)",
            path.display(),
            time.len()
        )));
    }
    // Each line needs about four samples of the series to be told from its neighbours;
    // more lines than that only split the strongest ones (and change their amplitudes).
    let max_peaks = time.len() / 4;
    let n_peaks = if n_peaks > max_peaks {
        eprintln!(
            "milank: --peaks {n_peaks} is more than {} rows can resolve; giving {max_peaks} \
             lines per series (a quarter of the rows)",
            time.len()
        );
        max_peaks
    } else {
        n_peaks
    };
    if n_peaks == 0 {
        return Err(Error::Usage("--peaks must be at least 1".into()));
    }
    let dt = time[1] - time[0];
    let uniform = time
        .windows(2)
        .all(|w| ((w[1] - w[0]) - dt).abs() <= 1e-6 * dt.abs());
    if !uniform {
        return Err(Error::Argument(format!(
            "{}: the time column is not uniformly sampled (the last row of a run whose length is \
             not a multiple of output_years breaks the grid; choose a multiple)",
            path.display()
        )));
    }
    let p = need("p")?;
    let q = need("q")?;
    let mut out = String::from("series,rank,freq_arcsec_yr,amplitude,period_yr\n");
    let mut emit = |name: &str, x: Vec<Complex64>| -> Result<()> {
        // Backward runs: time decreasing; reverse so that frequencies keep their sign.
        let (x, step) = if dt < 0.0 {
            (x.into_iter().rev().collect::<Vec<_>>(), -dt)
        } else {
            (x, dt)
        };
        for (k, pk) in frequency_analysis(&x, step, n_peaks)?.iter().enumerate() {
            let period = 1_296_000.0 / pk.freq_arcsec_yr;
            out.push_str(&format!(
                "{name},{},{},{},{}\n",
                k + 1,
                fmt_f64(pk.freq_arcsec_yr),
                fmt_f64(pk.amplitude),
                fmt_f64(period)
            ));
        }
        Ok(())
    };
    if let (Some(obl), Some(psi)) = (t.col("obliquity_deg"), t.col("precession_angle_deg")) {
        let z: Vec<Complex64> = obl
            .iter()
            .zip(&psi)
            .map(|(o, s)| {
                let (so, sp) = (o.to_radians().sin(), s.to_radians());
                Complex64::new(so * sp.cos(), so * sp.sin())
            })
            .collect();
        emit("zeta+i*xi", z)?;
    }
    emit(
        "q+i*p",
        q.iter()
            .zip(&p)
            .map(|(q, p)| Complex64::new(*q, *p))
            .collect(),
    )?;
    if let (Some(obl), Some(rate)) = (t.col("obliquity_deg"), t.col("precession_rate_arcsec_yr")) {
        let (imin, imax) = obl.iter().enumerate().fold((0, 0), |(a, b), (i, &o)| {
            (
                if o < obl[a] { i } else { a },
                if o > obl[b] { i } else { b },
            )
        });
        for (label, i) in [("R(obliquity_min)", imin), ("R(obliquity_max)", imax)] {
            out.push_str(&format!(
                "{label},,{},,{}\n",
                fmt_f64(rate[i]),
                fmt_f64(1_296_000.0 / rate[i])
            ));
        }
    }
    Ok(out)
}
