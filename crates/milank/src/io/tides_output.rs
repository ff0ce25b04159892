//! The files of a tides run ([`crate::tides::spec::TideSpec::run`]): `tides.csv`, one row
//! per output time, and the body of `summary.json` (the case reader adds its provenance,
//! `crate::case::tides::TideCase::summary_json`).

use serde_json::{json, Value};

use super::fmt_f64;
use crate::constants::DEG_PER_RAD;
use crate::tides::evolve::TideHistory;
use crate::tides::power_w;

/// The columns of `tides.csv`.
pub const COLUMNS: [&str; 11] = [
    "t_yr",
    "a_au",
    "e",
    "star_rot_period_days",
    "planet_rot_period_days",
    "star_obliquity_deg",
    "planet_obliquity_deg",
    "star_heating_w",
    "planet_heating_w",
    "star_locked",
    "planet_locked",
];

/// `tides.csv`: [`COLUMNS`]; heating is the tidal power dissipated in each body, W; the
/// locked flags are 0 or 1.
pub fn csv(h: &TideHistory) -> String {
    let mut s = COLUMNS.join(",");
    s.push('\n');
    for i in 0..h.t_yr.len() {
        let row = [
            fmt_f64(h.t_yr[i]),
            fmt_f64(h.a_au[i]),
            fmt_f64(h.e[i]),
            fmt_f64(h.rot_period_days.star[i]),
            fmt_f64(h.rot_period_days.planet[i]),
            fmt_f64(h.obliquity_rad.star[i] * DEG_PER_RAD),
            fmt_f64(h.obliquity_rad.planet[i] * DEG_PER_RAD),
            fmt_f64(power_w(h.heating_msun_au2_yr3.star[i])),
            fmt_f64(power_w(h.heating_msun_au2_yr3.planet[i])),
            u8::from(h.locked.star[i]).to_string(),
            u8::from(h.locked.planet[i]).to_string(),
        ];
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

/// The run's summary: the lock time of each body (`null`: it did not lock in the run; 0:
/// `force_eq_spin`), the state at the last output, the accepted integrator steps and the
/// run time.
pub fn summary_json(h: &TideHistory, run_time_s: f64) -> Value {
    let last = h.t_yr.len().saturating_sub(1);
    let final_state = if h.t_yr.is_empty() {
        Value::Null
    } else {
        json!({
            "t_yr": h.t_yr[last],
            "a_au": h.a_au[last],
            "e": h.e[last],
            "star_rot_period_days": h.rot_period_days.star[last],
            "planet_rot_period_days": h.rot_period_days.planet[last],
            "star_obliquity_deg": h.obliquity_rad.star[last] * DEG_PER_RAD,
            "planet_obliquity_deg": h.obliquity_rad.planet[last] * DEG_PER_RAD,
            "star_heating_w": power_w(h.heating_msun_au2_yr3.star[last]),
            "planet_heating_w": power_w(h.heating_msun_au2_yr3.planet[last]),
            "star_locked": h.locked.star[last],
            "planet_locked": h.locked.planet[last],
        })
    };
    json!({
        "lock_time_yr": {
            "star": h.lock_time_yr.star,
            "planet": h.lock_time_yr.planet,
        },
        "final": final_state,
        "rows": h.t_yr.len(),
        "steps": h.steps,
        "run_time_s": run_time_s,
        "milank_version": super::provenance::VERSION,
    })
}
