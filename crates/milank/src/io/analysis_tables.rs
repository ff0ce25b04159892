//! The CSV texts of the analysis tables the `cassini` and `spectrum` commands print: one
//! writer each, over the library's typed rows ([`crate::analysis::cassini::CassiniRow`],
//! [`crate::analysis::spectrum::SpectrumLine`]).

use crate::analysis::cassini::CassiniRow;
use crate::analysis::spectrum::SpectrumLine;
use crate::constants::DEG_PER_RAD;

use super::fmt_f64;

/// Columns of a Cassini table (then the four `approx_` columns when they were computed).
pub const CASSINI_COLUMNS: [&str; 6] = [
    "rot_period_days",
    "mode",
    "theta1_deg",
    "theta2_deg",
    "theta3_deg",
    "theta4_deg",
];

/// The extra columns of a Cassini table with the Ward & Hamilton approximations.
pub const CASSINI_APPROX_COLUMNS: [&str; 4] = [
    "approx_theta1_deg",
    "approx_theta2_deg",
    "approx_theta3_deg",
    "approx_theta4_deg",
];

/// Columns of a spectrum table.
pub const SPECTRUM_COLUMNS: [&str; 5] =
    ["series", "rank", "freq_arcsec_yr", "amplitude", "period_yr"];

fn deg_cells(t: &[Option<f64>; 4]) -> String {
    let cell = |x: &Option<f64>| x.map(|v| fmt_f64(v * DEG_PER_RAD)).unwrap_or_default();
    t.iter().map(cell).collect::<Vec<_>>().join(",")
}

/// CSV of a Cassini table: a state that does not exist is an empty cell; the approximation
/// columns are written when `approx` is true.
pub fn cassini_csv(rows: &[CassiniRow], approx: bool) -> String {
    let mut out = CASSINI_COLUMNS.join(",");
    if approx {
        out.push(',');
        out.push_str(&CASSINI_APPROX_COLUMNS.join(","));
    }
    out.push('\n');
    for r in rows {
        out.push_str(&format!(
            "{},{},{}",
            fmt_f64(r.rot_period_days),
            r.mode,
            deg_cells(&r.theta_rad)
        ));
        if let (true, Some(a)) = (approx, &r.approx_theta_rad) {
            out.push(',');
            out.push_str(&deg_cells(a));
        }
        out.push('\n');
    }
    out
}

/// CSV of a spectrum: the R(eps) rows have no rank and no amplitude.
pub fn spectrum_csv(lines: &[SpectrumLine]) -> String {
    let mut out = SPECTRUM_COLUMNS.join(",");
    out.push('\n');
    for l in lines {
        out.push_str(&format!(
            "{},{},{},{},{}\n",
            l.series,
            l.rank.map(|r| r.to_string()).unwrap_or_default(),
            fmt_f64(l.freq_arcsec_yr),
            l.amplitude.map(fmt_f64).unwrap_or_default(),
            fmt_f64(l.period_yr)
        ));
    }
    out
}
