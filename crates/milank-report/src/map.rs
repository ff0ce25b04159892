//! The figure of an obliquity-amplitude map (`milank map`): a [`Heatmap`] of the amplitude
//! over rotation period (log axis) and initial obliquity ε₀, with the Cassini state 2
//! (solid) and state 4 (dashed) curves of each main inclination mode, one colour per mode,
//! each in the legend as "Cassini 2 (s4)", on the side of the map's (ψ + Ω)₀ (|θ| of the
//! states with that sign), as the seed paper's Figs. 5, 6 and 10. Colour scale from 0 to the
//! map's largest amplitude ([`super::plot::ramp`]).

use super::plot::{GridAxis, Heatmap, LineStyle, Overlay, Rendered, Scale, OVERLAY_COLORS};
use milank::analysis::obliquity_map::ObliquityMap;
use milank::error::Result;

/// The Cassini curves of a map as overlays: contiguous runs where the state exists on the
/// side of (ψ + Ω)₀ (a NaN point breaks the curve).
fn cassini_overlays(map: &ObliquityMap) -> Vec<Overlay> {
    // Cassini obliquities are signed (positive toward the mode's pole, ψ + Ω = 0; negative
    // on the far side, ψ + Ω = 180°): draw the states on the side of the map's (ψ + Ω)₀,
    // at |θ|.
    let side = if map.grid.psi_plus_longa_deg.to_radians().cos() >= 0.0 {
        1.0
    } else {
        -1.0
    };
    let mut modes: Vec<usize> = map.cassini.iter().map(|c| c.mode).collect();
    modes.sort_unstable();
    modes.dedup();
    let mut curves: Vec<&milank::analysis::obliquity_map::CassiniCurve> =
        map.cassini.iter().collect();
    curves.sort_by_key(|c| (c.mode, c.state));
    curves
        .into_iter()
        .map(|c| {
            let k = modes.iter().position(|m| *m == c.mode).unwrap_or(0);
            let points = map
                .grid
                .rot_periods_days
                .iter()
                .zip(&c.theta_deg)
                .map(|(p, t)| match t {
                    Some(t) if t * side > 0.0 => (*p, t.abs()),
                    _ => (*p, f64::NAN),
                })
                .collect();
            Overlay {
                label: format!("Cassini {} (s{})", c.state, c.mode),
                style: if c.state == 2 {
                    LineStyle::Solid
                } else {
                    LineStyle::Dashed
                },
                color: Some(OVERLAY_COLORS[k % OVERLAY_COLORS.len()]),
                points,
            }
        })
        .collect()
}

/// The map as a heatmap.
pub fn map_heatmap(map: &ObliquityMap) -> Heatmap {
    let amax = map
        .cells
        .iter()
        .map(|c| c.amplitude_deg)
        .filter(|a| a.is_finite())
        .fold(0.0f64, f64::max)
        .max(1e-12);
    Heatmap {
        title: format!(
            "{}: obliquity amplitude ({}, {} yr, (ψ + Ω)₀ = {}°)",
            map.body,
            map.model.label(),
            super::ticks::format_tick(map.years),
            map.grid.psi_plus_longa_deg
        ),
        x: GridAxis {
            label: "rotation period (days)".into(),
            scale: Scale::Log,
            values: map.grid.rot_periods_days.clone(),
        },
        y: GridAxis {
            label: "initial obliquity ε₀ (°)".into(),
            scale: Scale::Linear,
            values: map.grid.obliquities_deg.clone(),
        },
        // Row-major, obliquity outer, period inner: the heatmap's z[iy * nx + ix].
        z: map.cells.iter().map(|c| c.amplitude_deg).collect(),
        z_label: "obliquity amplitude Δε (°)".into(),
        z_range: Some((0.0, amax)),
        overlays: cassini_overlays(map),
    }
}

/// The map's figure: SVG and PNG.
pub fn render_map(map: &ObliquityMap) -> Result<Rendered> {
    map_heatmap(map).render()
}
