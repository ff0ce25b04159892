//! `[insolation]`: the insolation `run` writes beside its tables
//! ([`crate::analysis::insolation::Request`]).
//!
//! ```toml
//! [insolation]
//! quantity = "peak"              # daily | peak | annual | caloric_summer | caloric_winter | summer_energy
//! latitudes_deg = [-90, 90, 19]  # LO, HI, N (linearly spaced); default [-90, 90, 181]
//! solar_longitude_deg = 90.0     # daily: true solar longitude from the vernal equinox
//! threshold_w_m2 = 275.0         # summer_energy (Huybers 2006), default 275
//! ```

use super::reader::{Ctx, Table};
use crate::analysis::insolation::{QuantityName, Request};
use crate::error::Result;
use crate::grid::{Grid, Spacing, MAX_POINTS};

pub(super) const KEYS: &str = "quantity, latitudes_deg, solar_longitude_deg, threshold_w_m2";

pub(crate) fn parse_insolation(ctx: &Ctx, it: &toml::Table) -> Result<Request> {
    let mut t = Table::new(ctx, "insolation", it);
    let lon = t.opt_f64("solar_longitude_deg")?;
    let threshold = t.opt_f64("threshold_w_m2")?.unwrap_or(275.0);
    let spelled = t.opt_str("quantity")?.unwrap_or("peak");
    let name = QuantityName::parse(spelled).ok_or_else(|| {
        t.err(
            "quantity",
            format!("\"{spelled}\" is not one of {}", QuantityName::choices()),
        )
    })?;
    if name == QuantityName::Daily && lon.is_none() {
        return Err(t.err(
            "solar_longitude_deg",
            "missing: quantity = \"daily\" needs the true solar longitude (deg)",
        ));
    }
    // The year is each body's, set when the run computes the field (app/run.rs): 1 s stands
    // in for it here.
    let quantity = name.quantity(lon, None, threshold, 1.0)?;
    let latitudes_deg = match t.get("latitudes_deg") {
        None => (0..181).map(|i| -90.0 + i as f64).collect(),
        Some(v) => {
            let bad = || {
                t.err(
                    "latitudes_deg",
                    format!(
                        "expected [LO, HI, N] with -90 <= LO <= HI <= 90 (deg) and 1 <= N <= \
                         {MAX_POINTS} (N = 1 only when LO = HI)"
                    ),
                )
            };
            let a = v.as_array().ok_or_else(bad)?;
            let num = |x: &toml::Value| x.as_float().or_else(|| x.as_integer().map(|i| i as f64));
            let (lo, hi, n) = match a.as_slice() {
                [lo, hi, n] => (
                    num(lo).ok_or_else(bad)?,
                    num(hi).ok_or_else(bad)?,
                    n.as_integer().ok_or_else(bad)?,
                ),
                _ => return Err(bad()),
            };
            let in_range = (-90.0..=90.0).contains(&lo) && (-90.0..=90.0).contains(&hi);
            match usize::try_from(n).map(|n| Grid::new(lo, hi, n)) {
                Ok(Ok(g)) if in_range => g.values(Spacing::Linear),
                _ => return Err(bad()),
            }
        }
    };
    t.finish(KEYS)?;
    Ok(Request {
        quantity,
        latitudes_deg,
    })
}
