//! `report.json` of a comparison.

use serde_json::{json, Value};

use super::Figure;
use milank::analysis::compare::{CheckStatus, Comparison, Drift};
use milank::simulate::Model;

/// `report.json`: tables, checks, runs, tolerances, figures, provenance.
pub fn report_json(cmp: &Comparison, figures: &[Figure]) -> Value {
    let figs: Vec<Value> = figures
        .iter()
        .map(|f| json!({"file": f.file, "caption": f.caption, "series": f.series}))
        .collect();
    json!({
        "case": cmp.case_name,
        "case_file": cmp.case_file.display().to_string(),
        "bodies": cmp.bodies,
        "years": cmp.years,
        "output_years": cmp.output_years,
        "analysis_span_yr": cmp.span_yr,
        "frequency_resolution_arcsec_yr": cmp.resolution_arcsec_yr,
        "milank_version": env!("CARGO_PKG_VERSION"),
        "git_commit": milank::io::provenance::git_commit(),
        "tolerances": tolerances_json(cmp),
        "passed": cmp.failures().is_empty(),
        "checks_passed": cmp.counts().0,
        "checks_failed": cmp.counts().1,
        "checks_not_checked": cmp.counts().2,
        "failures": cmp.failures().iter().map(|c| format!("{}: {} = {} > {}", c.tolerance, c.what, milank::analysis::compare::fmt_num(c.value.unwrap_or(f64::NAN)), c.limit)).collect::<Vec<_>>(),
        "runs": runs_json(cmp),
        "analysis_time_s": cmp.analysis_time_s,
        "frequencies": modes_json(cmp),
        "obliquity": obliquity_json(cmp),
        "checks": checks_json(cmp),
        "figures": figs,
        "peers_file": cmp.peers_file.as_ref().map(|p| p.display().to_string()),
        "warnings": cmp.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
    })
}

/// The frequency rows.
fn modes_json(cmp: &Comparison) -> Vec<Value> {
    cmp.modes
        .iter()
        .map(|r| {
            json!({
                "mode": r.label(), "kind": r.kind.as_str(), "body": r.body,
                "ll2_arcsec_yr": r.ll2_arcsec_yr,
                "rd4_arcsec_yr": r.rd4_arcsec_yr, "nbody_arcsec_yr": r.nbody_arcsec_yr,
                "rebound_arcsec_yr": r.rebound_arcsec_yr,
                "rd4_rel_diff": r.rd4_rel_diff(), "nbody_rel_diff": r.nbody_rel_diff(),
                "rd4_vs_nbody_rel_diff": r.rd4_vs_nbody_rel_diff(),
                "nbody_vs_rebound_rel_diff": r.nbody_vs_rebound_rel_diff(),
                "identified": r.rd4_arcsec_yr.is_some() && r.nbody_arcsec_yr.is_some(),
                "note": r.note,
            })
        })
        .collect()
}

/// The obliquity rows.
fn obliquity_json(cmp: &Comparison) -> Vec<Value> {
    let drift_json = |d: &Drift| {
        json!({"freq_arcsec_yr": d.freq_arcsec_yr, "diff_arcsec_yr": d.diff_arcsec_yr,
               "drift_deg": d.drift_deg, "note": d.note})
    };
    cmp.obliquity
        .iter()
        .map(|r| {
            json!({
                "body": r.body, "model": r.model.as_str(),
                "obliquity_min_deg": r.min_deg, "obliquity_max_deg": r.max_deg,
                "obliquity_amplitude_deg": r.amplitude_deg,
                "obliquity_amplitude_resolution_deg": r.amplitude_resolution_deg,
                "rms_diff_vs_nbody_deg": r.rms_diff_deg, "max_diff_vs_nbody_deg": r.max_diff_deg,
                "obliquity_frequency": drift_json(&r.obliquity_freq),
                "inclination_frequency": drift_json(&r.inc_freq),
                "precession_rate_min_arcsec_yr": r.precession_rate_min_arcsec_yr,
                "precession_rate_max_arcsec_yr": r.precession_rate_max_arcsec_yr,
            })
        })
        .collect()
}

/// Every check, with its status.
fn checks_json(cmp: &Comparison) -> Vec<Value> {
    cmp.checks
        .iter()
        .map(|c| {
            let status = match c.status() {
                CheckStatus::Passed => "passed",
                CheckStatus::Failed => "failed",
                CheckStatus::NotChecked => "not checked",
            };
            json!({"tolerance": c.tolerance, "what": c.what,
                   "value": c.value.filter(|v| v.is_finite()),
                   "limit": c.limit, "checked": c.value.is_some(), "passed": c.passed(),
                   "status": status, "note": c.note})
        })
        .collect()
}

/// The three runs: time, completeness, N-body diagnostics, warnings.
fn runs_json(cmp: &Comparison) -> Vec<Value> {
    cmp
        .runs
        .iter()
        .map(|r| {
            let nb = r.nbody.as_ref();
            json!({"model": r.model.as_str(), "run_time_s": r.run_time_s, "complete": r.complete(),
                   "stop_reason": r.stop.as_ref().map(|s| s.reason()),
                   "energy_rel_error_max": nb.map(|d| d.energy_rel_error_max),
                   "nbody_steps": nb.map(|d| d.steps), "nbody_filter_years": nb.map(|d| d.filter_years),
                   "warnings": r.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>()})
        })
        .collect()
}

/// The tolerances the checks used, per model where a model has its own.
fn tolerances_json(cmp: &Comparison) -> Value {
    json!({
        "frequency_rel_tol": cmp.tolerances.frequency_rel_tol,
        "obliquity_amplitude_tol_deg": cmp.tolerances.obliquity_amplitude_tol_deg,
        "obliquity_amplitude_rel_tol": cmp.tolerances.obliquity_amplitude_rel_tol,
        "max_drift_deg": cmp.tolerances.max_drift_deg,
        "mode_frequency_rel_tol": cmp.tolerances.mode_frequency_rel_tol.iter().map(|(k, x)| (k.clone(), json!(x))).collect::<serde_json::Map<String, Value>>(),
        "ll2": {
            "obliquity_amplitude_tol_deg": cmp.tolerances.obliquity_amplitude_tol_for(Model::Ll2),
            "obliquity_amplitude_rel_tol": cmp.tolerances.obliquity_amplitude_rel_tol_for(Model::Ll2),
            "max_drift_deg": cmp.tolerances.max_drift_for(Model::Ll2),
        },
        "rd4": {
            "obliquity_amplitude_tol_deg": cmp.tolerances.obliquity_amplitude_tol_for(Model::Rd4),
            "obliquity_amplitude_rel_tol": cmp.tolerances.obliquity_amplitude_rel_tol_for(Model::Rd4),
            "max_drift_deg": cmp.tolerances.max_drift_for(Model::Rd4),
        },
    })
}
