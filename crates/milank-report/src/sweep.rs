//! Figures of a sweep (`milank sweep`): for two axes a heatmap per plotted quantity (the
//! first axis across, the second up; log axes where the axis was made log-spaced), with the
//! Cassini state 2 and 4 curves of the body's main inclination modes over it when the axes
//! are the body's rotation period and initial obliquity (as `milank map`, seed paper Figs. 5,
//! 6, 10, 11); for one axis a line plot with a marker per point. Three-axis sweeps get no
//! figure (`points.csv` holds them).
//!
//! Plotted: each model's obliquity amplitude; with several models the differences from the
//! reference model (the secular-validity atlas); with `chaos`, the Lyapunov estimate.

use super::plot::{Axis, GridAxis, Heatmap, LinePlot, LineStyle, Overlay, Rendered, Scale, Series};
use milank::analysis::obliquity_map::CassiniCurve;
use milank::analysis::sweep::{Grid, Scale as AxisScale};
use milank::error::Result;

/// A quantity to plot: its column in `points.csv`, its values in point order (NaN = none),
/// a title and a unit label.
pub struct Plotted {
    /// File stem of the figure (e.g. `rd4_obliquity_amplitude`).
    pub stem: String,
    /// Title.
    pub title: String,
    /// Colour-bar or y-axis label.
    pub label: String,
    /// One value per point of the grid, canonical order.
    pub values: Vec<f64>,
}

/// Axis label of a sweep key: the key's last word with its unit, in the paper's symbols.
pub fn axis_label(key: &str) -> String {
    let last = key.rsplit('.').next().unwrap_or(key);
    let body = key
        .strip_prefix("body.")
        .and_then(|r| r.rsplit_once('.'))
        .map(|(b, _)| b.trim_end_matches(".spin"))
        .unwrap_or("");
    let of = if body.is_empty() {
        String::new()
    } else {
        format!(" of {body}")
    };
    match last {
        "rot_period_days" => format!("rotation period{of} (days)"),
        "obliquity_deg" => format!("initial obliquity ε₀{of} (°)"),
        "psi_plus_longa_deg" => format!("(ψ + Ω)₀{of} (°)"),
        "precession_angle_deg" => format!("ψ₀{of} (°)"),
        "e" => format!("e₀{of}"),
        "inc_deg" => format!("i₀{of} (°)"),
        "a_au" => format!("a{of} (au)"),
        "mass_mearth" => format!("mass{of} (M⊕)"),
        "mass_mjup" => format!("mass{of} (M♃)"),
        "mass_msun" => format!("mass{of} (M☉)"),
        other => format!("{other}{of}"),
    }
}

fn scale(s: AxisScale) -> Scale {
    match s {
        AxisScale::Log => Scale::Log,
        AxisScale::Linear | AxisScale::List => Scale::Linear,
    }
}

/// The figures of a sweep: (file stem, rendered) per plotted quantity: a line plot over
/// one axis, a heatmap over two (none over three).
/// `cassini`: curves over the first axis (rotation periods) drawn at |theta| where theta has
/// the sign `side` (+1: the side of (psi + Omega)_0 = 0, -1: of 180 deg).
pub fn sweep_figures(
    name: &str,
    grid: &Grid,
    plotted: &[Plotted],
    cassini: &[CassiniCurve],
    side: f64,
) -> Result<Vec<(String, Rendered)>> {
    let mut out = Vec::new();
    for p in plotted {
        let fig = match grid.axes.len() {
            1 => line_figure(name, grid, p)?,
            2 => heatmap_figure(name, grid, p, cassini, side)?,
            _ => continue,
        };
        out.push((p.stem.clone(), fig));
    }
    Ok(out)
}

/// A quantity over a one-axis sweep.
fn line_figure(name: &str, grid: &Grid, p: &Plotted) -> Result<Rendered> {
    let a = &grid.axes[0];
    let points: Vec<(f64, f64)> = a
        .values
        .iter()
        .copied()
        .zip(p.values.iter().copied())
        .collect();
    LinePlot {
        title: format!("{name}: {}", p.title),
        x: Axis {
            label: axis_label(&a.key),
            scale: scale(a.scale),
            range: None,
        },
        y: Axis {
            label: p.label.clone(),
            scale: Scale::Linear,
            range: None,
        },
        series: vec![Series {
            label: p.title.clone(),
            points,
            style: LineStyle::Solid,
            markers: true,
            color: None,
        }],
    }
    .render()
}

/// A quantity over a two-axis sweep, with the Cassini states over it.
fn heatmap_figure(
    name: &str,
    grid: &Grid,
    p: &Plotted,
    cassini: &[CassiniCurve],
    side: f64,
) -> Result<Rendered> {
    let (ax, ay) = (&grid.axes[0], &grid.axes[1]);
    let (nx, ny) = (ax.values.len(), ay.values.len());
    // points.csv: first axis slowest; the heatmap: z[iy * nx + ix].
    let mut z = vec![f64::NAN; nx * ny];
    for ix in 0..nx {
        for iy in 0..ny {
            z[iy * nx + ix] = p.values[ix * ny + iy];
        }
    }
    let overlays = cassini
        .iter()
        .map(|c| Overlay {
            label: format!(
                "Cassini {} (s{} = {:.2}″/yr)",
                c.state, c.mode, c.s_arcsec_yr
            ),
            style: if c.state == 2 {
                LineStyle::Solid
            } else {
                LineStyle::Dashed
            },
            color: None,
            points: ax
                .values
                .iter()
                .zip(&c.theta_deg)
                .map(|(&x, t)| match t {
                    Some(t) if t * side > 0.0 => (x, t.abs()),
                    _ => (x, f64::NAN),
                })
                .collect(),
        })
        .collect();
    Heatmap {
        title: format!("{name}: {}", p.title),
        x: GridAxis {
            label: axis_label(&ax.key),
            scale: scale(ax.scale),
            values: ax.values.clone(),
        },
        y: GridAxis {
            label: axis_label(&ay.key),
            scale: scale(ay.scale),
            values: ay.values.clone(),
        },
        z,
        z_label: p.label.clone(),
        z_range: None,
        overlays,
    }
    .render()
}
