//! Figures of the `compare` report: stacked line panels drawn as SVG with `plotters`.
//!
//! One style per orbit model, the same in every figure (as the seed paper's Fig. 2 for TSYS:
//! N-body black, secular blue): N-body black solid, RD4 blue solid, LL2 orange dashed (drawn
//! last, so the dashes show the curves beneath them where the models agree). Vertical
//! markers: dashed grey for eigenfrequencies, dotted green for precession rates.
//!
//! One legend per figure, under the title (it never hides a curve), from the first panel's
//! series. Every solid curve is one SVG `<polyline>` in its model's colour (plus one for its
//! legend sample), so the number of series can be read back from the SVG
//! (`tests/compare.rs` does); axes and grid are grey.

pub mod compare;
pub mod insolation;
pub mod map;

use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::simulate::Model;

/// One curve of a panel.
#[derive(Debug, Clone)]
pub struct Curve {
    /// Legend text.
    pub label: String,
    /// Selects the style.
    pub model: Model,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
}

/// A vertical marker line.
#[derive(Debug, Clone)]
pub struct VLine {
    /// Position on the x axis.
    pub x: f64,
    /// Short text drawn near the top of the panel.
    pub label: String,
    /// Dotted (a precession rate) instead of dashed (an eigenfrequency).
    pub dotted: bool,
}

/// One panel (sub-plot) of a figure.
#[derive(Debug, Clone)]
pub struct Panel {
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// The curves.
    pub curves: Vec<Curve>,
    /// Vertical marker lines.
    pub vlines: Vec<VLine>,
    /// Fixed x range; else the curves' range.
    pub x_range: Option<(f64, f64)>,
}

/// Colour and dashing of a model's curves.
fn style(model: Model) -> (RGBColor, bool) {
    match model {
        Model::Nbody => (RGBColor(0, 0, 0), false),
        Model::Rd4 => (RGBColor(31, 90, 200), false),
        Model::Ll2 => (RGBColor(240, 130, 0), true),
    }
}

pub(crate) const FONT: &str = "sans-serif";

/// Drawing (and legend) order: N-body first, LL2's dashes last, on top.
fn draw_rank(m: Model) -> u8 {
    match m {
        Model::Nbody => 0,
        Model::Rd4 => 1,
        Model::Ll2 => 2,
    }
}
/// Height of the title and legend bar, px.
const HEADER: u32 = 80;

pub(crate) fn plot_err(what: &str, e: impl std::fmt::Display) -> Error {
    Error::Io {
        path: std::path::PathBuf::from(what),
        source: std::io::Error::other(format!("drawing the figure failed: {e}")),
    }
}

fn range_of(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo.is_finite() && hi.is_finite() {
        Some((lo, hi))
    } else {
        None
    }
}

/// Pads a range by a fraction of its width (or of its magnitude for a flat range).
fn padded((lo, hi): (f64, f64), frac: f64) -> (f64, f64) {
    let w = hi - lo;
    let pad = if w > 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        frac * w
    } else {
        0.05 * lo.abs().max(1e-9)
    };
    (lo - pad, hi + pad)
}

/// Reduces a long curve to at most `max` points by taking every k-th point (keeping the
/// last), enough for an SVG of this width.
fn decimate(points: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
    if points.len() <= max {
        return points.to_vec();
    }
    let k = points.len().div_ceil(max);
    let mut out: Vec<(f64, f64)> = points.iter().copied().step_by(k).collect();
    if let Some(&last) = points.last() {
        if out.last() != Some(&last) {
            out.push(last);
        }
    }
    out
}

/// Draws `panels` stacked vertically under a title; returns the SVG text.
pub fn render(title: &str, panels: &[Panel], width: u32, panel_height: u32) -> Result<String> {
    let mut svg = String::new();
    let height = HEADER + panel_height * panels.len().max(1) as u32;
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(title, e))?;
        let (top, body) = root.split_vertically(HEADER);
        top.draw(&Text::new(
            title.to_string(),
            (20, 14),
            (FONT, 24).into_font().color(&BLACK),
        ))
        .map_err(|e| plot_err(title, e))?;
        // One legend for the figure, under the title (the models keep one style throughout),
        // so it never hides a curve: a line sample and the label of each series of the first
        // panel.
        let mut x = 110;
        let y = 58;
        let mut first: Vec<&Curve> = panels
            .first()
            .map(|p| p.curves.iter().collect())
            .unwrap_or_default();
        first.sort_by_key(|c| draw_rank(c.model));
        for c in first {
            let (color, dashed) = style(c.model);
            let seg =
                |a: i32, b: i32| PathElement::new(vec![(a, y), (b, y)], color.stroke_width(3));
            if dashed {
                top.draw(&seg(x, x + 13)).map_err(|e| plot_err(title, e))?;
                top.draw(&seg(x + 20, x + 33))
                    .map_err(|e| plot_err(title, e))?;
            } else {
                top.draw(&seg(x, x + 33)).map_err(|e| plot_err(title, e))?;
            }
            x += 42;
            top.draw(&Text::new(
                c.label.clone(),
                (x, y - 10),
                (FONT, 18).into_font().color(&BLACK),
            ))
            .map_err(|e| plot_err(title, e))?;
            x += 11 * c.label.chars().count() as i32 + 30;
        }
        let areas = body.split_evenly((panels.len().max(1), 1));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            draw_panel(area, panel).map_err(|e| plot_err(title, e))?;
        }
        root.present().map_err(|e| plot_err(title, e))?;
    }
    Ok(svg)
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

fn draw_panel(
    area: &Area<'_>,
    panel: &Panel,
) -> std::result::Result<(), DrawingAreaErrorKind<std::io::Error>> {
    let xr = panel
        .x_range
        .or_else(|| {
            range_of(
                panel
                    .curves
                    .iter()
                    .flat_map(|c| c.points.iter().map(|p| p.0)),
            )
        })
        .unwrap_or((0.0, 1.0));
    let in_x = |x: f64| x >= xr.0 && x <= xr.1;
    let yr = range_of(
        panel
            .curves
            .iter()
            .flat_map(|c| c.points.iter().filter(|p| in_x(p.0)).map(|p| p.1)),
    )
    .map(|r| padded(r, 0.06))
    .unwrap_or((0.0, 1.0));
    let mut chart = ChartBuilder::on(area)
        .margin_left(10)
        .margin_right(30)
        .margin_top(12)
        .margin_bottom(6)
        .x_label_area_size(52)
        .y_label_area_size(90)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style((FONT, 17))
        .axis_desc_style((FONT, 19))
        .axis_style(RGBColor(70, 70, 70))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .x_labels(10)
        .y_labels(7)
        .y_label_formatter(&|v| format_tick(*v))
        .x_label_formatter(&|v| format_tick(*v))
        .draw()?;
    // Markers first, so the curves lie on top.
    for (k, v) in panel.vlines.iter().enumerate() {
        if !in_x(v.x) {
            continue;
        }
        let pts = vec![(v.x, yr.0), (v.x, yr.1)];
        let (color, size, gap) = if v.dotted {
            (RGBColor(0, 150, 60), 2, 5)
        } else {
            (RGBColor(110, 110, 110), 9, 6)
        };
        chart.draw_series(DashedLineSeries::new(pts, size, gap, color.stroke_width(2)))?;
        // Staggered, so labels of neighbouring lines do not overlap.
        let y_text = yr.1 - (0.02 + 0.07 * (k % 3) as f64) * (yr.1 - yr.0);
        let x_text = v.x + 0.006 * (xr.1 - xr.0);
        chart.draw_series(std::iter::once(Text::new(
            v.label.clone(),
            (x_text, y_text),
            (FONT, 16).into_font().color(&color),
        )))?;
    }
    let mut order: Vec<&Curve> = panel.curves.iter().collect();
    order.sort_by_key(|c| draw_rank(c.model));
    for c in order {
        let (color, dashed) = style(c.model);
        // Only the points inside the x range (a fixed range clips the curve; points outside
        // it would be drawn on the frame).
        let inside: Vec<(f64, f64)> = c.points.iter().copied().filter(|p| in_x(p.0)).collect();
        let pts = decimate(&inside, 6000);
        if dashed {
            chart.draw_series(DashedLineSeries::new(pts, 10, 6, color.stroke_width(2)))?;
        } else {
            chart.draw_series(LineSeries::new(pts, color.stroke_width(2)))?;
        }
    }
    Ok(())
}

/// A tick label: few digits, no trailing zeros.
fn format_tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".into()
        } else {
            s.to_string()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_and_decimation() {
        assert_eq!(format_tick(2.5), "2.5");
        assert_eq!(format_tick(100.0), "100");
        assert_eq!(format_tick(-0.00001), "-1.0e-5");
        let pts: Vec<(f64, f64)> = (0..10001).map(|i| (i as f64, 0.0)).collect();
        let d = decimate(&pts, 1000);
        assert!(d.len() <= 1001 && d.len() > 900);
        assert_eq!(d.last(), pts.last());
    }

    #[test]
    fn renders_svg_with_legend() {
        let p = Panel {
            x_label: "t (kyr)".into(),
            y_label: "y".into(),
            curves: vec![
                Curve {
                    label: "N-body".into(),
                    model: Model::Nbody,
                    points: vec![(0.0, 1.0), (1.0, 2.0)],
                },
                Curve {
                    label: "LL2".into(),
                    model: Model::Ll2,
                    points: vec![(0.0, 1.5), (1.0, 2.5)],
                },
            ],
            vlines: vec![VLine {
                x: 0.5,
                label: "s1".into(),
                dotted: false,
            }],
            x_range: None,
        };
        let svg = render("test", &[p], 600, 300).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        let texts: Vec<String> = svg
            .split("<text")
            .skip(1)
            .filter_map(|t| {
                Some(
                    t.split_once('>')?
                        .1
                        .split("</text>")
                        .next()?
                        .trim()
                        .to_string(),
                )
            })
            .collect();
        for want in ["N-body", "LL2", "s1", "test"] {
            assert_eq!(
                texts.iter().filter(|t| *t == want).count(),
                1,
                "{want}: {texts:?}"
            );
        }
        // One solid polyline per N-body curve plus its legend sample.
        let black = svg
            .split("<polyline")
            .skip(1)
            .filter(|p| p.contains("stroke=\"#000000\""))
            .count();
        assert_eq!(black, 2);
    }
}
