//! `[compare]`: the tolerances of the `compare` command
//! ([`crate::analysis::compare::Tolerances`]).

use super::reader::{Ctx, Table};
use crate::analysis::compare::Tolerances;
use crate::error::Result;
use crate::system::limits;

pub(super) const COMPARE_KEYS: &str = "frequency_rel_tol, obliquity_amplitude_tol_deg, \
obliquity_amplitude_rel_tol, max_drift_deg, require_modes, mode_frequency_rel_tol, ll2, rd4";
/// Keys of `[compare.ll2]` and `[compare.rd4]`.
pub(super) const MODEL_KEYS: &str =
    "obliquity_amplitude_tol_deg, obliquity_amplitude_rel_tol, max_drift_deg";

/// A mode label: "g" or "s" and a mode number >= 1.
fn is_mode_label(k: &str) -> bool {
    k.len() >= 2
        && (k.starts_with('g') || k.starts_with('s'))
        && k[1..].parse::<usize>().is_ok_and(|i| i >= 1)
}

pub(crate) fn parse_compare(ctx: &Ctx, ct: &toml::Table) -> Result<Tolerances> {
    let mut t = Table::new(ctx, "compare", ct);
    let mut c = Tolerances::default();
    for (k, slot) in [
        ("frequency_rel_tol", &mut c.frequency_rel_tol),
        ("max_drift_deg", &mut c.max_drift_deg),
        (
            "obliquity_amplitude_rel_tol",
            &mut c.obliquity_amplitude_rel_tol,
        ),
    ] {
        if let Some(x) = t.opt_f64(k)? {
            *slot = t.check(k, x, &limits::POSITIVE)?;
        }
    }
    if let Some(x) = t.opt_f64("obliquity_amplitude_tol_deg")? {
        let x = t.check("obliquity_amplitude_tol_deg", x, &limits::POSITIVE)?;
        c.obliquity_amplitude_tol_deg = Some(x);
    }
    if let Some(v) = t.get("require_modes") {
        let bad = || {
            t.err(
                "require_modes",
                "expected a list of mode labels, e.g. [\"g4\", \"s5\"]",
            )
        };
        let toml::Value::Array(a) = v else {
            return Err(bad());
        };
        for x in a {
            match x.as_str() {
                Some(l) if is_mode_label(l) => c.require_modes.push(l.to_string()),
                _ => return Err(bad()),
            }
        }
    }
    if let Some(mt) = t.opt_table("mode_frequency_rel_tol")? {
        let mut m = Table::new(ctx, "compare.mode_frequency_rel_tol", mt);
        for k in mt.keys() {
            if !is_mode_label(k) {
                return Err(m.err(
                    k,
                    "not a mode label: \"g\" or \"s\" and a mode number >= 1, e.g. g2",
                ));
            }
            let x = m.req_f64(k, "> 0")?;
            m.check(k, x, &limits::POSITIVE)?;
            c.mode_frequency_rel_tol.push((k.clone(), x));
        }
        m.finish("g1, s1, g2, ... (mode labels)")?;
    }
    for (name, slot) in [("ll2", &mut c.ll2), ("rd4", &mut c.rd4)] {
        if let Some(mt) = t.opt_table(name)? {
            let path = format!("compare.{name}");
            let mut m = Table::new(ctx, &path, mt);
            for (k, v) in [
                (
                    "obliquity_amplitude_tol_deg",
                    &mut slot.obliquity_amplitude_tol_deg,
                ),
                ("max_drift_deg", &mut slot.max_drift_deg),
                (
                    "obliquity_amplitude_rel_tol",
                    &mut slot.obliquity_amplitude_rel_tol,
                ),
            ] {
                if let Some(x) = m.opt_f64(k)? {
                    *v = Some(m.check(k, x, &limits::POSITIVE)?);
                }
            }
            m.finish(MODEL_KEYS)?;
        }
    }
    t.finish(COMPARE_KEYS)?;
    Ok(c)
}
