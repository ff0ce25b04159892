//! `frequencies.csv` and `obliquity.csv` of a comparison.

use milank::analysis::compare::Comparison;
use milank::io::fmt_f64;

pub(crate) fn opt_csv(x: Option<f64>) -> String {
    x.map(fmt_f64).unwrap_or_default()
}

pub(crate) fn csv_text(s: &str) -> String {
    if s.contains(',') || s.contains('"') {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Header of `frequencies.csv` (without the peers columns).
pub const FREQUENCIES_HEADER: &str =
    "mode,kind,ll2_arcsec_yr,rd4_arcsec_yr,nbody_arcsec_yr,rd4_rel_diff,nbody_rel_diff";
/// Header of `obliquity.csv`.
pub const OBLIQUITY_HEADER: &str = "body,model,obliquity_min_deg,obliquity_max_deg,\
obliquity_amplitude_deg,rms_diff_vs_nbody_deg,max_diff_vs_nbody_deg,\
obliquity_freq_arcsec_yr,obliquity_freq_diff_arcsec_yr,obliquity_drift_deg,\
inc_freq_arcsec_yr,inc_freq_diff_arcsec_yr,inc_drift_deg,note";

/// `frequencies.csv`.
pub fn frequencies_csv(cmp: &Comparison) -> String {
    let peers = cmp.peers_file.is_some();
    let mut s = String::from(FREQUENCIES_HEADER);
    s.push_str(",rd4_vs_nbody_rel_diff");
    if peers {
        s.push_str(",rebound_arcsec_yr,nbody_vs_rebound_rel_diff");
    }
    s.push_str(",body,note\n");
    for r in &cmp.modes {
        let mut cols = vec![
            r.mode.to_string(),
            r.kind.as_str().to_string(),
            fmt_f64(r.ll2_arcsec_yr),
            opt_csv(r.rd4_arcsec_yr),
            opt_csv(r.nbody_arcsec_yr),
            opt_csv(r.rd4_rel_diff()),
            opt_csv(r.nbody_rel_diff()),
            opt_csv(r.rd4_vs_nbody_rel_diff()),
        ];
        if peers {
            cols.push(opt_csv(r.rebound_arcsec_yr));
            cols.push(opt_csv(r.nbody_vs_rebound_rel_diff()));
        }
        cols.push(csv_text(&r.body));
        cols.push(csv_text(&r.note));
        s.push_str(&cols.join(","));
        s.push('\n');
    }
    s
}

/// `obliquity.csv`.
pub fn obliquity_csv(cmp: &Comparison) -> String {
    let mut s = String::from(OBLIQUITY_HEADER);
    s.push('\n');
    for r in &cmp.obliquity {
        let note = [&r.obliquity_freq.note, &r.inc_freq.note]
            .iter()
            .zip(["obliquity frequency", "inclination frequency"])
            .filter(|(n, _)| !n.is_empty())
            .map(|(n, w)| format!("{w}: {n}"))
            .collect::<Vec<_>>()
            .join("; ");
        let cols = [
            csv_text(&r.body),
            r.model.as_str().to_string(),
            fmt_f64(r.min_deg),
            fmt_f64(r.max_deg),
            fmt_f64(r.amplitude_deg),
            opt_csv(r.rms_diff_deg),
            opt_csv(r.max_diff_deg),
            opt_csv(r.obliquity_freq.freq_arcsec_yr),
            opt_csv(r.obliquity_freq.diff_arcsec_yr),
            opt_csv(r.obliquity_freq.drift_deg),
            opt_csv(r.inc_freq.freq_arcsec_yr),
            opt_csv(r.inc_freq.diff_arcsec_yr),
            opt_csv(r.inc_freq.drift_deg),
            csv_text(&note),
        ];
        s.push_str(&cols.join(","));
        s.push('\n');
    }
    s
}
