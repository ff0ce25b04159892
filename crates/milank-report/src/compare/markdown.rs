//! `report.md` of a comparison.

use super::Figure;
use milank::analysis::compare::{fmt_num, CheckStatus, Comparison};
use milank::simulate::Model;

fn md_opt(x: Option<f64>, digits: usize) -> String {
    match x {
        Some(v) => format!("{v:.digits$}"),
        None => "n/a".into(),
    }
}

fn md_pct(x: Option<f64>) -> String {
    match x {
        Some(v) => format!("{:+.3}%", 100.0 * v),
        None => "n/a".into(),
    }
}

/// `report.md`.
/// `report.md`: the verdict and the run, the exceeded tolerances, the frequency and
/// obliquity tables, every check, the figures and the warnings.
pub fn report_md(cmp: &Comparison, figures: &[Figure]) -> String {
    let mut s = String::new();
    let fails = cmp.failures();
    header_md(&mut s, cmp, fails.is_empty());
    if !fails.is_empty() {
        s.push_str("## Exceeded tolerances\n\n");
        for c in &fails {
            s.push_str(&format!(
                "- `{}`: {} = {} > {}\n",
                c.tolerance,
                c.what,
                fmt_num(c.value.unwrap_or(f64::NAN)),
                c.limit
            ));
        }
        s.push('\n');
    }
    frequencies_md(&mut s, cmp);
    if !cmp.obliquity.is_empty() {
        obliquity_md(&mut s, cmp);
    }
    checks_md(&mut s, cmp);
    if !figures.is_empty() {
        s.push_str("\n## Figures\n\n");
        for f in figures {
            s.push_str(&format!("![{}]({})\n\n*{}*\n\n", f.file, f.file, f.caption));
        }
    }
    warnings_md(&mut s, cmp);
    s
}

/// The title, the verdict, the run and the tolerances.
fn header_md(s: &mut String, cmp: &Comparison, passed: bool) {
    s.push_str(&format!("# Comparison: {}\n\n", cmp.case_name));
    s.push_str(&format!(
        "**{}** ({} checks passed, {} failed, {} not checked: a check that could not be made \
         is listed, never counted as passed).\n\n",
        if passed { "PASS" } else { "FAIL" },
        cmp.counts().0,
        cmp.counts().1,
        cmp.counts().2
    ));
    s.push_str(&format!(
        "- case file: `{}`\n- bodies: {}\n- run: {} yr, output every {} yr; analysis window {} yr \
         (frequency resolution 2 pi/T = {:.4} arcsec/yr)\n- milank {}{}\n",
        cmp.case_file.display(),
        cmp.bodies.join(", "),
        cmp.years,
        cmp.output_years,
        cmp.span_yr,
        cmp.resolution_arcsec_yr,
        env!("CARGO_PKG_VERSION"),
        milank::io::provenance::git_commit()
            .map(|c| format!(", commit `{c}`"))
            .unwrap_or_default()
    ));
    s.push_str("- run times: ");
    let times: Vec<String> = cmp
        .runs
        .iter()
        .map(|r| format!("{} {:.2} s", r.model.label(), r.run_time_s))
        .collect();
    s.push_str(&times.join(", "));
    s.push_str(&format!(
        ", analysis and figures {:.2} s\n",
        cmp.analysis_time_s
    ));
    let nb = cmp.run(Model::Nbody);
    if let Some(d) = &nb.nbody {
        s.push_str(&format!(
            "- N-body: max relative energy error {:.3e}, {} steps{}\n",
            d.energy_rel_error_max,
            d.steps,
            if nb.complete() {
                ""
            } else {
                " (STOPPED EARLY)"
            }
        ));
    }
    tolerances_md(s, cmp);
}

/// The tolerances of the checks, per model and per mode where the case sets them.
fn tolerances_md(s: &mut String, cmp: &Comparison) {
    let t = &cmp.tolerances;
    let abs = |a: Option<f64>| a.map_or("none".to_string(), |x| x.to_string());
    s.push_str(&format!(
        "- tolerances: frequency_rel_tol = {}, obliquity_amplitude_rel_tol = {} (floor: \
         N-body's amplitude resolution), obliquity_amplitude_tol_deg = {}, max_drift_deg = {}\n\n",
        t.frequency_rel_tol,
        t.obliquity_amplitude_rel_tol,
        abs(t.obliquity_amplitude_tol_deg),
        t.max_drift_deg
    ));
    for m in [Model::Ll2, Model::Rd4] {
        let (a, r, d) = (
            t.obliquity_amplitude_tol_for(m),
            t.obliquity_amplitude_rel_tol_for(m),
            t.max_drift_for(m),
        );
        if a != t.obliquity_amplitude_tol_deg
            || r != t.obliquity_amplitude_rel_tol
            || d != t.max_drift_deg
        {
            s.push_str(&format!(
                "- {} vs N-body (its own [compare.{}], see the case file for why): \
                 obliquity_amplitude_rel_tol = {r}, obliquity_amplitude_tol_deg = {}, \
                 max_drift_deg = {d}\n\n",
                m.label(),
                m.as_str(),
                abs(a)
            ));
        }
    }
    if !cmp.tolerances.mode_frequency_rel_tol.is_empty() {
        let m: Vec<String> = cmp
            .tolerances
            .mode_frequency_rel_tol
            .iter()
            .map(|(k, x)| format!("{k} = {x}"))
            .collect();
        s.pop();
        s.push_str(&format!(
            "- per-mode frequency tolerances (mode_frequency_rel_tol, see the case file for why): {}\n\n",
            m.join(", ")
        ));
    }
}

/// The secular-frequency table.
fn frequencies_md(s: &mut String, cmp: &Comparison) {
    s.push_str("## Secular frequencies (arcsec/yr)\n\n");
    s.push_str(
        "Mode i is dominated by body i; RD4 and N-body values are NAFF lines of that body's \
         k + i h (g) or q + i p (s) matched to the LL2 mode (see `milank::compare`). \
         Differences are relative to |LL2|; n/a = not identifiable (reason given).\n\n",
    );
    let peers = cmp.peers_file.is_some();
    s.push_str("| mode | body | LL2 | RD4 | N-body | RD4 vs LL2 | N-body vs LL2 | RD4 vs N-body |");
    if peers {
        s.push_str(" REBOUND | N-body vs REBOUND |");
    }
    s.push_str(" note |\n|---|---|---|---|---|---|---|---|");
    if peers {
        s.push_str("---|---|");
    }
    s.push_str("---|\n");
    for r in &cmp.modes {
        s.push_str(&format!(
            "| {} | {} | {:.4} | {} | {} | {} | {} | {} |",
            r.label(),
            r.body,
            r.ll2_arcsec_yr,
            md_opt(r.rd4_arcsec_yr, 4),
            md_opt(r.nbody_arcsec_yr, 4),
            md_pct(r.rd4_rel_diff()),
            md_pct(r.nbody_rel_diff()),
            md_pct(r.rd4_vs_nbody_rel_diff()),
        ));
        if peers {
            s.push_str(&format!(
                " {} | {} |",
                md_opt(r.rebound_arcsec_yr, 4),
                md_pct(r.nbody_vs_rebound_rel_diff())
            ));
        }
        s.push_str(&format!(" {} |\n", r.note));
    }
    if let Some(p) = &cmp.peers_file {
        s.push_str(&format!("\nREBOUND values from `{}`.\n", p.display()));
    }
}

/// The obliquity table and its notes.
fn obliquity_md(s: &mut String, cmp: &Comparison) {
    s.push_str("\n## Obliquity\n\n");
    s.push_str(
        "Differences against N-body over the common output times. Frequencies: the dominant \
         line of zeta + i xi (obliquity) and of q + i p (inclination), N-body's own and each \
         secular model's line matched to it; drift = frequency difference x |years| / 3600.\n\n",
    );
    s.push_str(
        "| body | model | min (deg) | max (deg) | amplitude (deg) | RMS diff (deg) | max diff (deg) \
         | obliquity freq (\"/yr) | diff (\"/yr) | drift (deg) | inclination freq (\"/yr) | diff (\"/yr) \
         | drift (deg) | R(eps) min..max (\"/yr) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in &cmp.obliquity {
        s.push_str(&format!(
            "| {} | {} | {:.4} | {:.4} | {:.4} | {} | {} | {} | {} | {} | {} | {} | {} | {:.3}..{:.3} |\n",
            r.body,
            r.model.label(),
            r.min_deg,
            r.max_deg,
            r.amplitude_deg,
            md_opt(r.rms_diff_deg, 4),
            md_opt(r.max_diff_deg, 4),
            md_opt(r.obliquity_freq.freq_arcsec_yr, 4),
            md_opt(r.obliquity_freq.diff_arcsec_yr, 4),
            md_opt(r.obliquity_freq.drift_deg, 2),
            md_opt(r.inc_freq.freq_arcsec_yr, 4),
            md_opt(r.inc_freq.diff_arcsec_yr, 4),
            md_opt(r.inc_freq.drift_deg, 2),
            r.precession_rate_min_arcsec_yr,
            r.precession_rate_max_arcsec_yr,
        ));
    }
    for r in &cmp.obliquity {
        for (w, d) in [
            ("obliquity", &r.obliquity_freq),
            ("inclination", &r.inc_freq),
        ] {
            if !d.note.is_empty() {
                s.push_str(&format!(
                    "\n- {} {} {w} frequency: {}",
                    r.body,
                    r.model.label(),
                    d.note
                ));
            }
        }
    }
    s.push('\n');
}

/// Every check, made or not.
fn checks_md(s: &mut String, cmp: &Comparison) {
    s.push_str(
        "\n## Checks\n\n| tolerance | what | value | limit | result |\n|---|---|---|---|---|\n",
    );
    for c in &cmp.checks {
        let (value, result) = match c.status() {
            CheckStatus::Passed => (fmt_num(c.value.unwrap_or(f64::NAN)), "pass".to_string()),
            CheckStatus::Failed => (fmt_num(c.value.unwrap_or(f64::NAN)), "**FAIL**".to_string()),
            CheckStatus::NotChecked => ("n/a".to_string(), format!("not checked: {}", c.note)),
        };
        s.push_str(&format!(
            "| `{}` | {} | {} | {} | {} |\n",
            c.tolerance, c.what, value, c.limit, result
        ));
    }
}

/// The warnings of the comparison and of each run, once each.
fn warnings_md(s: &mut String, cmp: &Comparison) {
    let mut warns: Vec<String> = cmp.warnings.iter().map(|w| w.to_string()).collect();
    for r in &cmp.runs {
        for w in &r.warnings {
            let w = format!("{}: {w}", r.model.label());
            if !warns.contains(&w) {
                warns.push(w);
            }
        }
    }
    if !warns.is_empty() {
        s.push_str("## Warnings\n\n");
        for w in warns {
            s.push_str(&format!("- {w}\n"));
        }
    }
}
