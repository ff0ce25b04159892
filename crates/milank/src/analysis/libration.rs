//! Libration or circulation of an angle, such as the Cassini angle `Psi = psi + Omega` (seed
//! paper Section 2.3: near Cassini state 2 it librates about 0; near state 4 it circulates or
//! librates with an amplitude approaching 360 deg).
//!
//! Criterion: the series is unwrapped (each step taken as the difference wrapped to
//! (-pi, pi], so the sampling must resolve the motion: true steps below pi); the angle
//! circulates when the total excursion `max - min` of the unwrapped angle reaches `2 pi`
//! (it has then taken every value), and librates otherwise, about the midpoint of its range
//! with half-width `(max - min) / 2`. A series shorter than one circulation period therefore
//! reads as libration: judge over several periods of the slowest motion.

use crate::elements::wrap_pi;
use crate::error::{Error, Result};
use std::f64::consts::TAU;

/// Outcome of [`classify_libration`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Libration {
    /// The angle stays within `center +- half_width` (rad; `center` in (-pi, pi]).
    Librates {
        /// Centre of the libration, rad in (-pi, pi].
        center_rad: f64,
        /// Half of the peak-to-peak excursion, rad.
        half_width_rad: f64,
    },
    /// The angle takes every value (unwrapped excursion >= 2 pi).
    Circulates,
}

/// Unwraps a series of angles (rad): each step is the wrapped difference, in (-pi, pi].
pub fn unwrap_angles(angles_rad: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(angles_rad.len());
    for &a in angles_rad {
        let next = match out.last() {
            None => a,
            Some(&prev) => prev + wrap_pi(a - prev),
        };
        out.push(next);
    }
    out
}

/// Libration (centre, half-width) or circulation of an angle series (rad), by the criterion
/// of the module documentation. Errors on an empty or non-finite series.
pub fn classify_libration(angles_rad: &[f64]) -> Result<Libration> {
    if angles_rad.is_empty() || angles_rad.iter().any(|a| !a.is_finite()) {
        return Err(Error::Usage(
            "libration: the angle series must be non-empty and finite".into(),
        ));
    }
    let u = unwrap_angles(angles_rad);
    let (lo, hi) = u
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    if hi - lo >= TAU {
        return Ok(Libration::Circulates);
    }
    Ok(Libration::Librates {
        center_rad: wrap_pi(0.5 * (lo + hi)),
        half_width_rad: 0.5 * (hi - lo),
    })
}
