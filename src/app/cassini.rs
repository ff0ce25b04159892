//! `milank cassini CASE --body NAME`: Cassini states of a body's spin axis (seed paper
//! Sect. 2.3) for every forcing inclination mode, over rotation periods.

use std::path::PathBuf;

use crate::case::RunOverrides;
use crate::constants::DEG_PER_RAD;
use crate::error::Result;
use crate::io::fmt_f64;
use crate::orbit::ll2::LaplaceLagrange;
use crate::system::System;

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
    let c = crate::case::Case::from_file(&a.case, &RunOverrides::default())?;
    let sys = c.prepare()?;
    let p = super::parse_periods(&a.periods)?;
    let text = cassini_text(&sys, &a.body, &p, a.approx).map_err(super::body_error)?;
    super::print_stdout(&text)
}

/// The `cassini` command: CSV `rot_period_days,mode,theta1_deg,theta2_deg,theta3_deg,theta4_deg`
/// (exact states of seed paper Eq. 28; empty where a state does not exist) for body `name`
/// of the case, for each inclination mode of its Laplace-Lagrange solution with s != 0, at
/// each rotation period. The precession constant uses the body's spin settings (radius, mass,
/// C/MR^2, J2 rule) at its initial a and e. With `approx`, four more columns with the Ward &
/// Hamilton (2004) approximations (Eqs. 30-31).
pub fn cassini_text(sys: &System, name: &str, periods: &[f64], approx: bool) -> Result<String> {
    use crate::analysis::cassini::{cassini_states, cassini_states_approx, forcing_modes};
    let j = sys.spin_body(name)?;
    let (base, _) = crate::simulate::spin_params(sys, j)?;
    let ll = LaplaceLagrange::from_system(sys)?;
    let el = &sys.bodies[j].elements;
    let modes = forcing_modes(&ll, j, 0.0);
    let mut out = String::from("rot_period_days,mode,theta1_deg,theta2_deg,theta3_deg,theta4_deg");
    if approx {
        out.push_str(",approx_theta1_deg,approx_theta2_deg,approx_theta3_deg,approx_theta4_deg");
    }
    out.push('\n');
    let deg = |x: f64| fmt_f64(x * DEG_PER_RAD);
    for &p in periods {
        let mut par = base;
        par.physics = par.physics.with_rot_period(p).natural();
        let alpha = par.precession_constant_rad_yr(el.a_au, el.e);
        for fm in &modes {
            let (m, s, inc) = (fm.mode, fm.s_rad_yr, fm.inc_rad);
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
