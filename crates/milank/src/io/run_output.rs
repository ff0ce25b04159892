//! The outputs of a run: one CSV table per body and `summary.json` (docs/commands.md,
//! `milank run`).

use std::path::Path;

use serde_json::{json, Map, Value};

use crate::constants::{ARCSEC_PER_RAD, DEG_PER_RAD};
use crate::elements::wrap_pi;
use crate::error::{Error, Result};
use crate::simulate::{BodySeries, RunResult};
use crate::system::{Illumination, System};

fn minmax(it: impl Iterator<Item = f64>) -> (f64, f64) {
    it.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    })
}

/// Every quantity of the run the user did not give: per spin body the J2 used and the
/// precession constant alpha at the initial orbit (seed paper Eqs. 25, 29), the
/// integrator tolerance, and for N-body the step and the averaging block.
pub fn derived_json(sys: &System, res: &RunResult) -> Result<serde_json::Value> {
    use crate::constants::ARCSEC_PER_RAD;
    let mut spins = serde_json::Map::new();
    for (j, b) in sys.bodies.iter().enumerate() {
        if b.spin.is_none() {
            continue;
        }
        let (p, _) = crate::simulate::spin_params(sys, j)?;
        let el = &b.elements;
        spins.insert(
            b.name.clone(),
            serde_json::json!({
                "rot_period_days": p.physics.rot_period_days,
                "j2": p.j2_effective(),
                "j2_rule": if p.physics.j2.is_some() { "given" } else { "hydrostatic (seed paper Eq. 25, Venus floor)" },
                "moi": p.physics.moi,
                "constants": p.physics.constants.name(),
                "precession_constant_arcsec_yr": p.precession_constant_rad_yr(el.a_au, el.e) * ARCSEC_PER_RAD,
                "forced_precession_arcsec_yr": p.physics.forced_precession_arcsec_yr,
                "obliquity0_deg": p.obliquity0_rad.to_degrees(),
            }),
        );
    }
    let illumination: serde_json::Map<String, Value> = (0..sys.bodies.len())
        .map(|j| (sys.bodies[j].name.clone(), json!(sys.illumination(j))))
        .collect();
    let s = &res.settings;
    Ok(serde_json::json!({
        "spins": spins,
        "illumination": illumination,
        "tolerance": s.tolerance,
        "plane": s.plane.as_str(),
        "nbody_dt_days": res.nbody.as_ref().map(|d| d.dt_days),
        "nbody_filter_years": res.nbody.as_ref().map(|d| d.filter_years),
    }))
}

/// Body `body`'s [`Illumination`] as its run recorded it (`derived.illumination` of
/// `DIR/summary.json`, at most [`super::MAX_SUMMARY_BYTES`]): the run directory alone gives
/// the flux and year, whatever happened to the case file since, with the run's `--set`
/// values applied.
pub fn read_illumination(dir: &Path, body: &str) -> Result<Illumination> {
    let path = dir.join("summary.json");
    let text = super::read_text(&path, "run summary", super::MAX_SUMMARY_BYTES)?;
    let bad = |message: String| Error::Parse {
        file: path.clone(),
        message,
    };
    let v: Value = serde_json::from_str(&text).map_err(|e| bad(format!("not JSON: {e}")))?;
    illumination_of(&v, body).map_err(bad)
}

/// Body `body`'s [`Illumination`] from a run's summary (the value of its `summary.json`, or
/// the Python package's `Result.summary`), checked: a0_au and year_s finite and > 0, the
/// flux finite and > 0 or null.
pub fn illumination_of(summary: &Value, body: &str) -> std::result::Result<Illumination, String> {
    let all = summary["derived"]["illumination"]
        .as_object()
        .ok_or_else(|| {
            "no `derived.illumination` (written by an older milank, or not by `milank run`): run \
         the case again"
                .to_string()
        })?;
    let one = all.get(body).ok_or_else(|| {
        let names: Vec<&str> = all.keys().map(String::as_str).collect();
        format!(
            "no body `{body}` in `derived.illumination` (the run has {})",
            names.join(", ")
        )
    })?;
    let il: Illumination = serde_json::from_value(one.clone())
        .map_err(|e| format!("`derived.illumination.{body}`: {e}"))?;
    let plausible = il.a0_au.is_finite()
        && il.a0_au > 0.0
        && il.year_s.is_finite()
        && il.year_s > 0.0
        && il.flux_w_m2_at_a0.is_none_or(|f| f.is_finite() && f > 0.0);
    if !plausible {
        return Err(format!(
            "`derived.illumination.{body}`: a0_au and year_s must be finite and > 0, \
             flux_w_m2_at_a0 finite and > 0 or null (got {il:?})"
        ));
    }
    Ok(il)
}

/// Builds `summary.json` without its `provenance` and `derived` (a case adds them:
/// `Case::summary_json`).
pub fn summary_json(case_name: &str, case_file: &Path, res: &RunResult) -> Value {
    let nb = res.nbody.as_ref();
    let mut bodies = Map::new();
    for b in &res.bodies {
        let (e_min, e_max) = minmax(b.orbit.iter().map(|r| r.elements().0));
        let (i_min, i_max) = minmax(b.orbit.iter().map(|r| r.elements().1 * DEG_PER_RAD));
        let mut v = json!({
            "e_min": e_min, "e_max": e_max,
            "inc_min_deg": i_min, "inc_max_deg": i_max,
        });
        if let Some(sp) = &b.spin {
            let (o_min, o_max) = minmax(sp.iter().map(|s| s.obliquity_rad * DEG_PER_RAD));
            v["obliquity_min_deg"] = json!(o_min);
            v["obliquity_max_deg"] = json!(o_max);
            v["obliquity_amplitude_deg"] = json!(o_max - o_min);
            let (r_min, r_max) =
                minmax(sp.iter().map(|s| s.precession_rate_rad_yr * ARCSEC_PER_RAD));
            v["precession_rate_min_arcsec_yr"] = json!(r_min);
            v["precession_rate_max_arcsec_yr"] = json!(r_max);
            let angle: Vec<f64> = b
                .orbit
                .iter()
                .zip(sp)
                .map(|(o, s)| s.psi_rad + o.elements().2)
                .collect();
            v["psi_plus_longa"] = libration_json(&angle);
            if let Some(t) = &b.tides {
                v["tides"] = tides_json(t, sp, &angle);
            }
        }
        bodies.insert(b.name.clone(), v);
    }
    json!({
        "case": case_name,
        "case_file": case_file.display().to_string(),
        "model": res.model.as_str(),
        "years": res.settings.years,
        "output_years": res.settings.output_years,
        "complete": res.complete(),
        "stop_reason": res.stop.as_ref().map(|s| s.reason()),
        "run_time_s": res.run_time_s,
        "milank_version": super::provenance::VERSION,
        "warnings": res.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
        "bodies": bodies,
        "energy_rel_error_max": nb.map(|d| d.energy_rel_error_max),
        "nbody_filter_years": nb.map(|d| d.filter_years),
        "nbody_steps": nb.map(|d| d.steps),
        "nbody_map": nb.map(|d| d.map.as_str()),
        // Which compiled kernels ran the lanes: runs on different instruction sets agree to
        // rounding, which chaos amplifies over Myr.
        "nbody_lane_kernels": nb.and_then(|d| d.lane_kernels).map(|k| format!("{k:?}")),
        "stopped_at_yr": res.stop.as_ref().map(|s| s.t_yr),
    })
}

/// CSV text of one body's table.
pub fn body_csv(b: &BodySeries) -> String {
    let mut out = Vec::with_capacity(b.orbit.len() * 240);
    write_body_csv(&mut out, b).expect("writing to memory");
    String::from_utf8(out).expect("ASCII")
}

/// The column names of a body's table (with the spin columns for a spin body).
pub fn body_columns_names(spin: bool) -> Vec<&'static str> {
    let mut v = vec![
        "time_yr",
        "a_au",
        "e",
        "inc_deg",
        "longa_deg",
        "varpi_deg",
        "h",
        "k",
        "p",
        "q",
    ];
    if spin {
        v.extend([
            "obliquity_deg",
            "precession_angle_deg",
            "psi_plus_longa_deg",
            "precession_rate_arcsec_yr",
        ]);
    }
    v
}

/// The columns a spin run with tides adds after the spin columns
/// ([`crate::simulate::BodySeries::tides`]): the rotation period (days), the tidal power
/// dissipated in the planet (W) and whether it is locked (1 or 0).
pub const TIDAL_COLUMNS: [&str; 3] = ["rot_period_days", "tidal_heating_w", "tidally_locked"];

/// The column names of body `b`'s table: [`body_columns_names`], and [`TIDAL_COLUMNS`] for
/// a spin run with tides.
pub fn body_columns(b: &BodySeries) -> Vec<&'static str> {
    let mut v = body_columns_names(b.spin.is_some());
    if b.tides.is_some() {
        v.extend(TIDAL_COLUMNS);
    }
    v
}

/// The values of row `i` of a body's table, in [`body_columns`] order: the numbers
/// the CSV holds (and the Python bindings' arrays), computed in one place.
pub fn body_row(b: &BodySeries, i: usize) -> Vec<f64> {
    let r = &b.orbit[i];
    let (e, inc, longa, varpi) = r.elements();
    let mut v = vec![
        r.t_yr,
        r.a_au,
        e,
        inc * DEG_PER_RAD,
        longa * DEG_PER_RAD,
        varpi * DEG_PER_RAD,
        r.hkpq[0],
        r.hkpq[1],
        r.hkpq[2],
        r.hkpq[3],
    ];
    if let Some(sp) = &b.spin {
        let x = &sp[i];
        v.extend([
            x.obliquity_rad * DEG_PER_RAD,
            x.psi_rad * DEG_PER_RAD,
            wrap_pi(x.psi_rad + longa) * DEG_PER_RAD,
            x.precession_rate_rad_yr * ARCSEC_PER_RAD,
        ]);
    }
    if let Some(t) = &b.tides {
        v.extend([
            t.rot_period_days[i],
            t.heating_w[i],
            if t.locked[i] { 1.0 } else { 0.0 },
        ]);
    }
    v
}

/// Writes one body's table to `w` row by row (a run's output is never held twice in memory).
pub fn write_body_csv(w: &mut dyn std::io::Write, b: &BodySeries) -> std::io::Result<()> {
    write_body_csv_extra(w, b, &[], &[])
}

/// [`write_body_csv`] with more columns after the standard ones: `names` and, per row, the
/// values (`extra[i]`; rows without values get empty cells).
pub fn write_body_csv_extra(
    w: &mut dyn std::io::Write,
    b: &BodySeries,
    names: &[&str],
    extra: &[Vec<f64>],
) -> std::io::Result<()> {
    let mut cols = body_columns(b);
    cols.extend(names);
    let mut head = cols.join(",");
    head.push('\n');
    w.write_all(head.as_bytes())?;
    let mut line = String::with_capacity(320);
    for i in 0..b.orbit.len() {
        line.clear();
        for (k, x) in body_row(b, i).iter().enumerate() {
            if k > 0 {
                line.push(',');
            }
            crate::error::push_number(&mut line, *x);
        }
        if !names.is_empty() {
            let row = extra.get(i);
            for k in 0..names.len() {
                line.push(',');
                if let Some(x) = row.and_then(|r| r.get(k)) {
                    crate::error::push_number(&mut line, *x);
                }
            }
        }
        line.push('\n');
        w.write_all(line.as_bytes())?;
    }
    Ok(())
}

/// The tidal part of a spin body's summary: the final rotation period, the lock, the
/// orbital change the tide would have made, and the capture into a Cassini state
/// ([`crate::analysis::capture`]).
fn tides_json(
    t: &crate::spin::TidalSpinRun,
    sp: &[crate::spin::SpinSample],
    angle: &[f64],
) -> Value {
    let times: Vec<f64> = sp.iter().map(|s| s.t_yr).collect();
    let obliquity: Vec<f64> = sp.iter().map(|s| s.obliquity_rad).collect();
    let capture = match crate::analysis::capture::detect_capture(&times, &obliquity, angle) {
        Ok(c) => json!({
            "state": c.state,
            "capture_time_yr": c.capture_time_yr,
            "librates_at_start": c.librates_at_start,
            "librates_at_end": c.librates_at_end,
            "centre_deg": c.centre_deg,
            "half_width_deg": c.half_width_deg,
            "final_obliquity_deg": c.final_obliquity_deg,
            "window_yr": c.window_yr,
        }),
        Err(e) => json!({ "error": e.to_string() }),
    };
    json!({
        "rot_period_initial_days": t.rot_period_days.first(),
        "rot_period_final_days": t.rot_period_days.last(),
        "lock_time_yr": t.lock_time_yr,
        "heating_final_w": t.heating_w.last(),
        "orbit_change_da_over_a": t.orbit_change.0,
        "orbit_change_de": t.orbit_change.1,
        "orbit_includes_tides": t.orbit_includes_tides,
        "cassini_capture": capture,
        "rate_jump_holds": jump_holds_json(t),
    })
}

/// The spin's holds at CPL rate jumps (`spin::JumpHold`): how many, the time held, the
/// first start, and the jumps (`Omega / n`) held at, each once.
fn jump_holds_json(t: &crate::spin::TidalSpinRun) -> Value {
    let end = t.samples.last().map_or(0.0, |s| s.t_yr);
    // A fold from +0 (an empty `sum` of f64 is -0).
    let held_yr = t
        .jump_holds
        .iter()
        .fold(0.0, |acc, h| acc + (h.end_yr.unwrap_or(end) - h.start_yr));
    let mut ratios: Vec<f64> = t.jump_holds.iter().map(|h| h.ratio).collect();
    ratios.sort_by(f64::total_cmp);
    ratios.dedup();
    json!({
        "count": t.jump_holds.len(),
        "held_yr": held_yr,
        "first_start_yr": t.jump_holds.first().map(|h| h.start_yr),
        "held_at_end": t.jump_holds.last().is_some_and(|h| h.end_yr.is_none()),
        "omega_over_n": ratios,
    })
}

/// Libration of an angle series (rad) as JSON: librates about a centre with a half-width, or
/// circulates.
fn libration_json(angle: &[f64]) -> Value {
    use crate::analysis::libration::{classify_libration, Libration};
    match classify_libration(angle) {
        Ok(Libration::Librates {
            center_rad,
            half_width_rad,
        }) => json!({
            "librates": true,
            "center_deg": wrap_pi(center_rad) * DEG_PER_RAD,
            "half_width_deg": half_width_rad * DEG_PER_RAD,
        }),
        Ok(Libration::Circulates) => json!({ "librates": false }),
        Err(_) => Value::Null,
    }
}
