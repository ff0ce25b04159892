//! Text outputs of the commands (kept in the library so tests and scripts can call them).

use std::path::Path;

use serde_json::json;

use crate::config::System;
use crate::constants::DEG_PER_RAD;
use crate::error::{Error, Result};
use crate::io::fmt_f64;
use crate::orbit::ll2::LaplaceLagrange;

/// The `eigen` command's output: CSV `mode,g_arcsec_yr,s_arcsec_yr[,ecc_amplitude,inc_amplitude_deg]`
/// (modes numbered from 1, mode i dominated by body i), or JSON.
pub fn eigen_text(sys: &System, body: Option<&str>, as_json: bool, case: &Path) -> Result<String> {
    let ll = LaplaceLagrange::from_system(sys)?;
    let bi = match body {
        None => None,
        Some(name) => Some(sys.index_of(name).ok_or_else(|| {
            Error::Usage(format!(
                "--body {name}: no such body in {} (bodies: {})",
                case.display(),
                sys.bodies
                    .iter()
                    .map(|b| b.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })?),
    };
    let g = ll.g_arcsec_yr();
    let s = ll.s_arcsec_yr();
    if as_json {
        let modes: Vec<_> = (0..g.len())
            .map(|i| {
                let mut m = json!({
                    "mode": i + 1,
                    "dominant_body": sys.bodies[i].name,
                    "g_arcsec_yr": g[i],
                    "s_arcsec_yr": s[i],
                });
                if let Some(b) = bi {
                    m["ecc_amplitude"] = json!(ll.ecc_amplitude(b, i));
                    m["inc_amplitude_deg"] = json!(ll.inc_amplitude_rad(b, i) * DEG_PER_RAD);
                }
                m
            })
            .collect();
        let v = json!({ "body": body, "modes": modes });
        return Ok(serde_json::to_string_pretty(&v).expect("json") + "\n");
    }
    let mut out = String::from("mode,g_arcsec_yr,s_arcsec_yr");
    if bi.is_some() {
        out.push_str(",ecc_amplitude,inc_amplitude_deg");
    }
    out.push('\n');
    for i in 0..g.len() {
        out.push_str(&format!("{},{},{}", i + 1, fmt_f64(g[i]), fmt_f64(s[i])));
        if let Some(b) = bi {
            out.push_str(&format!(
                ",{},{}",
                fmt_f64(ll.ecc_amplitude(b, i)),
                fmt_f64(ll.inc_amplitude_rad(b, i) * DEG_PER_RAD)
            ));
        }
        out.push('\n');
    }
    Ok(out)
}

/// `LO:HI:N` as numbers (None when malformed).
fn parse_range(spec: &str) -> Option<(f64, f64, usize)> {
    let parts: Vec<&str> = spec.split(':').collect();
    if parts.len() != 3 {
        return None;
    }
    let lo: f64 = parts[0].trim().parse().ok()?;
    let hi: f64 = parts[1].trim().parse().ok()?;
    let n: usize = parts[2].trim().parse().ok()?;
    (lo.is_finite() && hi.is_finite() && (1..=100_000).contains(&n)).then_some((lo, hi, n))
}

/// Parses `LO:HI:N` (log-spaced periods in days).
pub fn parse_periods(spec: &str) -> Result<Vec<f64>> {
    match parse_range(spec) {
        Some((lo, hi, n)) if lo > 0.0 && hi > lo && n >= 2 => Ok((0..n)
            .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
            .collect()),
        _ => Err(Error::Usage(format!(
            "--periods {spec}: expected LO:HI:N with 0 < LO < HI (days) and 2 <= N <= 100000"
        ))),
    }
}

/// Parses `LO:HI:N` (linearly spaced values, e.g. initial obliquities in degrees) for the
/// option `flag`; `LO == HI` needs `N = 1`.
pub fn parse_linear(flag: &str, spec: &str) -> Result<Vec<f64>> {
    match parse_range(spec) {
        Some((lo, hi, 1)) if lo == hi => Ok(vec![lo]),
        Some((lo, hi, n)) if lo < hi && n >= 2 => Ok((0..n)
            .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
            .collect()),
        _ => Err(Error::Usage(format!(
            "{flag} {spec}: expected LO:HI:N with LO <= HI and 1 <= N <= 100000 (N = 1 only when LO = HI)"
        ))),
    }
}

/// The `cassini` command: CSV `rot_period_days,mode,theta1_deg,theta2_deg,theta3_deg,theta4_deg`
/// (exact states of seed paper Eq. 28; empty where a state does not exist) for body `name`
/// of the case, for each inclination mode of its Laplace-Lagrange solution with s != 0, at
/// each rotation period. The precession constant uses the body's spin settings (radius, mass,
/// C/MR^2, J2 rule) at its initial a and e. With `approx`, four more columns with the Ward &
/// Hamilton (2004) approximations (Eqs. 30-31).
pub fn cassini_text(sys: &System, name: &str, periods: &[f64], approx: bool) -> Result<String> {
    use crate::analysis::cassini::{cassini_states, cassini_states_approx};
    let j = sys.spin_body(name)?;
    let (base, _) = crate::run::spin_setup(sys, j)?;
    let ll = LaplaceLagrange::from_system(sys)?;
    let el = &sys.bodies[j].elements;
    let mut out = String::from("rot_period_days,mode,theta1_deg,theta2_deg,theta3_deg,theta4_deg");
    if approx {
        out.push_str(",approx_theta1_deg,approx_theta2_deg,approx_theta3_deg,approx_theta4_deg");
    }
    out.push('\n');
    let deg = |x: f64| fmt_f64(x * DEG_PER_RAD);
    for &p in periods {
        let mut par = base;
        par.rot_period_days = p;
        par.forced_precession_arcsec_yr = None;
        let alpha = par.precession_constant_rad_yr(el.a_au, el.e);
        for m in 0..ll.len() {
            let s = ll.inc.freq_rad_yr[m];
            let inc = ll.inc_amplitude_rad(j, m);
            if crate::constants::rad_yr_to_arcsec_yr(s).abs() < 1e-6 || inc <= 0.0 {
                continue;
            }
            let mut cols = vec![String::new(); 4];
            for c in cassini_states(alpha, s, inc)? {
                cols[(c.label - 1) as usize] = deg(c.theta_rad);
            }
            out.push_str(&format!("{},{},{}", fmt_f64(p), m + 1, cols.join(",")));
            if approx {
                let mut a = vec![String::new(); 4];
                for c in cassini_states_approx(alpha, s, inc)? {
                    a[(c.label - 1) as usize] = deg(c.theta_rad);
                }
                out.push(',');
                out.push_str(&a.join(","));
            }
            out.push('\n');
        }
    }
    Ok(out)
}

/// One body's output table of a `run` directory, as columns by name.
pub struct RunTable {
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl RunTable {
    /// Reads `DIR/<body>.csv`.
    pub fn read(dir: &Path, body: &str) -> Result<RunTable> {
        let path = dir.join(format!("{body}.csv"));
        let text = std::fs::read_to_string(&path).map_err(|e| Error::Io {
            path: path.clone(),
            source: e,
        })?;
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .unwrap_or("")
            .split(',')
            .map(|s| s.to_string())
            .collect();
        let mut rows = Vec::new();
        for (i, l) in lines.enumerate() {
            let r: std::result::Result<Vec<f64>, _> = l.split(',').map(|x| x.parse()).collect();
            rows.push(r.map_err(|_| Error::Parse {
                file: path.clone(),
                message: format!("row {}: not a row of numbers", i + 2),
            })?);
        }
        Ok(RunTable { header, rows })
    }

    /// A column by name.
    pub fn col(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.header.iter().position(|h| h == name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }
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
        return Err(Error::Usage(format!(
            "{}: {} rows are too few for a spectrum (at least 16)",
            path.display(),
            time.len()
        )));
    }
    let dt = time[1] - time[0];
    let uniform = time
        .windows(2)
        .all(|w| ((w[1] - w[0]) - dt).abs() <= 1e-6 * dt.abs());
    if !uniform {
        return Err(Error::Usage(format!(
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
