//! The files of an obliquity map (`milank map`): `map.csv`, `cassini.csv`, `map.json`.

use std::path::Path;

use super::fmt_f64;
use crate::analysis::obliquity_map::{MapCell, ObliquityMap};

/// `map.csv`: `rot_period_days,obliquity0_deg,obliquity_min_deg,obliquity_max_deg,amplitude_deg`.
pub fn map_csv(map: &ObliquityMap) -> String {
    let mut s = String::from(
        "rot_period_days,obliquity0_deg,obliquity_min_deg,obliquity_max_deg,amplitude_deg\n",
    );
    for c in &map.cells {
        s.push_str(&format!(
            "{},{},{},{},{}\n",
            fmt_f64(c.rot_period_days),
            fmt_f64(c.obliquity0_deg),
            fmt_f64(c.obliquity_min_deg),
            fmt_f64(c.obliquity_max_deg),
            fmt_f64(c.amplitude_deg)
        ));
    }
    s
}

/// `cassini.csv`: `rot_period_days,mode,s_arcsec_yr,state,theta_deg`.
pub fn cassini_csv(map: &ObliquityMap) -> String {
    let mut s = String::from("rot_period_days,mode,s_arcsec_yr,state,theta_deg\n");
    for c in &map.cassini {
        for (p, t) in map.grid.rot_periods_days.iter().zip(&c.theta_deg) {
            if let Some(t) = t {
                s.push_str(&format!(
                    "{},{},{},{},{}\n",
                    fmt_f64(*p),
                    c.mode,
                    fmt_f64(c.s_arcsec_yr),
                    c.state,
                    fmt_f64(*t)
                ));
            }
        }
    }
    s
}

/// `map.json`: grid, extremes, Cassini modes, warnings, run time, provenance.
pub fn map_json(
    case_name: &str,
    case_file: &Path,
    map: &ObliquityMap,
    provenance: serde_json::Value,
) -> String {
    let (mut best, mut worst) = (map.cells[0], map.cells[0]);
    for c in &map.cells {
        if c.amplitude_deg > best.amplitude_deg {
            best = *c;
        }
        if c.amplitude_deg < worst.amplitude_deg {
            worst = *c;
        }
    }
    let cell = |c: &MapCell| {
        serde_json::json!({
            "rot_period_days": c.rot_period_days,
            "obliquity0_deg": c.obliquity0_deg,
            "amplitude_deg": c.amplitude_deg,
            "obliquity_min_deg": c.obliquity_min_deg,
            "obliquity_max_deg": c.obliquity_max_deg,
        })
    };
    let v = serde_json::json!({
        "case": case_name,
        "case_file": case_file.display().to_string(),
        "body": map.body,
        "model": map.model.as_str(),
        "years": map.years,
        "output_years": map.output_years,
        "psi_plus_longa_deg": map.grid.psi_plus_longa_deg,
        "rot_periods_days": map.grid.rot_periods_days,
        "obliquities_deg": map.grid.obliquities_deg,
        "points": map.cells.len(),
        "largest_amplitude": cell(&best),
        "smallest_amplitude": cell(&worst),
        "cassini_modes": map.cassini.iter().map(|c| serde_json::json!({
            "mode": c.mode, "s_arcsec_yr": c.s_arcsec_yr, "state": c.state,
        })).collect::<Vec<_>>(),
        "warnings": map.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
        "run_time_s": map.run_time_s,
        "milank_version": super::provenance::VERSION,
        "provenance": provenance,
    });
    serde_json::to_string_pretty(&v).expect("map.json holds only strings and numbers") + "\n"
}
