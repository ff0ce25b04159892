//! The figure of an insolation history (`milank insolation`): the quantity over time (x)
//! and latitude (y) in colour, as the seed paper's Fig. 19, as SVG (axes, title, colour
//! bar) and as a PNG raster of the same image (one pixel block per cell, no text).

use plotters::prelude::*;

use super::map::ramp;
use super::{plot_err, FONT};
use crate::error::{Error, Result};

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

fn range(cells: &[Vec<f64>]) -> (f64, f64) {
    let (lo, hi) = cells
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    if hi > lo {
        (lo, hi)
    } else {
        (lo, lo + 1.0)
    }
}

/// The field as an SVG document (time in kyr when the span exceeds 1e4 yr).
pub fn render_svg(f: &Field) -> Result<String> {
    let (xe, ye, cells) = binned(f);
    let (lo, hi) = range(&cells);
    let span = (xe[xe.len() - 1] - xe[0]).abs();
    let (scale, unit) = if span > 1e4 {
        (1e-3, "kyr")
    } else {
        (1.0, "yr")
    };
    let xe: Vec<f64> = xe.iter().map(|x| x * scale).collect();
    let (x0, x1) = (xe[0].min(xe[xe.len() - 1]), xe[0].max(xe[xe.len() - 1]));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (960, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(f.title, e))?;
        let (plot, bar) = root.split_horizontally(840);
        let mut chart = ChartBuilder::on(&plot)
            .caption(f.title, (FONT, 18))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(55)
            .build_cartesian_2d(x0..x1, ye[0]..ye[ye.len() - 1])
            .map_err(|e| plot_err(f.title, e))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(format!("time ({unit})"))
            .y_desc("latitude (deg)")
            .label_style((FONT, 14))
            .draw()
            .map_err(|e| plot_err(f.title, e))?;
        for (c, col) in cells.iter().enumerate() {
            for (r, v) in col.iter().enumerate() {
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(xe[c], ye[r]), (xe[c + 1], ye[r + 1])],
                        ramp((v - lo) / (hi - lo)).filled(),
                    )))
                    .map_err(|e| plot_err(f.title, e))?;
            }
        }
        // Colour bar with five ticks.
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(40)
            .margin_bottom(57)
            .margin_right(8)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .map_err(|e| plot_err(f.title, e))?;
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_labels(5)
            .y_desc(f.label)
            .label_style((FONT, 12))
            .draw()
            .map_err(|e| plot_err(f.title, e))?;
        let n = 100;
        for k in 0..n {
            let (a, b) = (
                lo + (hi - lo) * k as f64 / n as f64,
                lo + (hi - lo) * (k + 1) as f64 / n as f64,
            );
            cb.draw_series(std::iter::once(Rectangle::new(
                [(0.0, a), (1.0, b)],
                ramp((k as f64 + 0.5) / n as f64).filled(),
            )))
            .map_err(|e| plot_err(f.title, e))?;
        }
        root.present().map_err(|e| plot_err(f.title, e))?;
    }
    Ok(svg)
}

/// The same image as a PNG raster (time to the right, north up, `px` pixels per cell).
pub fn render_png(f: &Field) -> Result<Vec<u8>> {
    let (_, _, cells) = binned(f);
    let (lo, hi) = range(&cells);
    let px = (1200 / cells.len().max(1)).clamp(1, 8);
    let py = (540 / cells[0].len().max(1)).clamp(1, 8);
    let (w, h) = (cells.len() * px, cells[0].len() * py);
    let mut data = vec![0u8; w * h * 3];
    for (c, col) in cells.iter().enumerate() {
        for (r, v) in col.iter().enumerate() {
            let RGBColor(cr, cg, cbl) = ramp((v - lo) / (hi - lo));
            for dy in 0..py {
                // Row 0 of the image is the top: the northernmost latitude.
                let y = (col.len() - 1 - r) * py + dy;
                for dx in 0..px {
                    let i = 3 * (y * w + c * px + dx);
                    data[i..i + 3].copy_from_slice(&[cr, cg, cbl]);
                }
            }
        }
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w as u32, h as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc
            .write_header()
            .map_err(|e| Error::Argument(format!("PNG: {e}")))?;
        wr.write_image_data(&data)
            .map_err(|e| Error::Argument(format!("PNG: {e}")))?;
    }
    Ok(out)
}
