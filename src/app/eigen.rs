//! `milank eigen CASE [--body NAME] [--json]`: the Laplace-Lagrange solution of a case.

use std::path::PathBuf;

use serde_json::json;

use milank::case::RunOverrides;
use milank::constants::DEG_PER_RAD;
use milank::error::Result;
use milank::io::fmt_f64;
use milank::orbit::ll2::LaplaceLagrange;
use milank::system::System;

/// Arguments of `eigen`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Case file (TOML).
    pub case: PathBuf,
    /// Add this body's eccentricity and inclination amplitudes per mode.
    #[arg(long)]
    pub body: Option<String>,
    /// JSON instead of CSV.
    #[arg(long)]
    pub json: bool,
}

/// Runs `eigen`.
pub fn execute(a: Args) -> Result<()> {
    let c = milank::case::Case::from_file(&a.case, &RunOverrides::default())?;
    super::print_warnings(&c.warnings);
    let sys = c.prepare()?;
    let text = eigen_text(&sys, a.body.as_deref(), a.json).map_err(super::body_error)?;
    super::print_stdout(&text)
}

/// The `eigen` command's output: CSV `mode,g_arcsec_yr,s_arcsec_yr[,ecc_amplitude,inc_amplitude_deg]`
/// (modes numbered from 1, mode i dominated by body i), or JSON.
pub fn eigen_text(sys: &System, body: Option<&str>, as_json: bool) -> Result<String> {
    let ll = LaplaceLagrange::from_system(sys)?;
    let bi = match body {
        None => None,
        Some(name) => Some(sys.body(name)?),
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
