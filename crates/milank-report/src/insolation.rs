//! The figure of an insolation history (`milank insolation`): the quantity over time (x)
//! and latitude (y) in colour, as the seed paper's Fig. 19: a [`Heatmap`] (axes, title,
//! colour bar) as SVG and PNG, the values averaged into at most 400 x 181 cells.

use super::plot::{GridAxis, Heatmap, Rendered, Scale};
use milank::error::Result;

/// Most cells drawn along time and latitude (values are averaged into the cells).
const MAX_COLUMNS: usize = 400;
const MAX_ROWS: usize = 181;

/// A latitude-time field: `values[time][latitude]`.
pub struct Field<'a> {
    /// Title.
    pub title: &'a str,
    /// Colour-bar label (quantity and unit).
    pub label: &'a str,
    /// Times, yr (uniformly spaced or not; cells span midpoints).
    pub times_yr: &'a [f64],
    /// Latitudes, deg, increasing.
    pub latitudes_deg: &'a [f64],
    /// Values.
    pub values: &'a [Vec<f64>],
}

/// Averages into at most `MAX_COLUMNS` x `MAX_ROWS` cells: (x edges, y edges, cells[col][row]).
fn binned(f: &Field) -> (Vec<f64>, Vec<f64>, Vec<Vec<f64>>) {
    let nt = f.times_yr.len();
    let nl = f.latitudes_deg.len();
    let cols = nt.min(MAX_COLUMNS);
    let rows = nl.min(MAX_ROWS);
    let t_edges = |k: usize| {
        let i = k * nt / cols;
        i.min(nt)
    };
    let l_edges = |k: usize| (k * nl / rows).min(nl);
    let mut cells = vec![vec![0.0; rows]; cols];
    for (c, col) in cells.iter_mut().enumerate() {
        for (r, v) in col.iter_mut().enumerate() {
            let (t0, t1) = (t_edges(c), t_edges(c + 1).max(t_edges(c) + 1));
            let (l0, l1) = (l_edges(r), l_edges(r + 1).max(l_edges(r) + 1));
            let mut sum = 0.0;
            let mut n = 0.0f64;
            for row in &f.values[t0..t1.min(nt)] {
                for x in &row[l0..l1.min(nl)] {
                    sum += x;
                    n += 1.0;
                }
            }
            *v = sum / n.max(1.0);
        }
    }
    let edge = |v: &[f64], idx: usize| -> f64 {
        let n = v.len();
        if n == 1 {
            return v[0] + if idx == 0 { -0.5 } else { 0.5 };
        }
        if idx == 0 {
            v[0] - 0.5 * (v[1] - v[0])
        } else if idx >= n {
            v[n - 1] + 0.5 * (v[n - 1] - v[n - 2])
        } else {
            0.5 * (v[idx - 1] + v[idx])
        }
    };
    let xe: Vec<f64> = (0..=cols).map(|c| edge(f.times_yr, t_edges(c))).collect();
    let ye: Vec<f64> = (0..=rows)
        .map(|r| edge(f.latitudes_deg, l_edges(r)))
        .collect();
    (xe, ye, cells)
}

/// The field as a heatmap (time in kyr when the span exceeds 1e4 yr, Myr beyond 1e7 yr).
pub fn field_heatmap(f: &Field) -> Heatmap {
    let (xe, ye, cells) = binned(f);
    let span = (xe[xe.len() - 1] - xe[0]).abs();
    let (scale, unit) = if span > 1e7 {
        (1e-6, "Myr")
    } else if span > 1e4 {
        (1e-3, "kyr")
    } else {
        (1.0, "yr")
    };
    let centres =
        |e: &[f64], s: f64| -> Vec<f64> { e.windows(2).map(|w| 0.5 * (w[0] + w[1]) * s).collect() };
    let (nx, ny) = (cells.len(), cells.first().map_or(0, |c| c.len()));
    let mut z = vec![f64::NAN; nx * ny];
    for (ix, col) in cells.iter().enumerate() {
        for (iy, v) in col.iter().enumerate() {
            z[iy * nx + ix] = *v;
        }
    }
    Heatmap {
        title: f.title.to_string(),
        x: GridAxis {
            label: format!("time ({unit})"),
            scale: Scale::Linear,
            values: centres(&xe, scale),
        },
        y: GridAxis {
            label: "latitude (°)".into(),
            scale: Scale::Linear,
            values: centres(&ye, 1.0),
        },
        z,
        z_label: f.label.to_string(),
        z_range: None,
        overlays: Vec::new(),
    }
}

/// The figure: SVG and its PNG.
pub fn render(f: &Field) -> Result<Rendered> {
    let (nt, nl) = (f.times_yr.len(), f.latitudes_deg.len());
    let shaped = f.values.len() == nt && f.values.iter().all(|r| r.len() == nl);
    if nt == 0 || nl == 0 || !shaped {
        return Err(milank::Error::Argument(format!(
            "insolation figure: {nt} times x {nl} latitudes with {} rows of values: nothing \
             to draw, or values of another shape",
            f.values.len()
        )));
    }
    field_heatmap(f).render()
}
