//! Stacked line panels under one title and one legend (the `compare` and `run` figures).
//!
//! One style per orbit model, the same in every figure (as the seed paper's Fig. 2 for TSYS:
//! N-body black, secular blue): N-body black solid, RD4 blue solid, LL2 orange dashed (drawn
//! last, so the dashes show the curves beneath them where the models agree). Vertical
//! markers: dashed grey for eigenfrequencies, dotted green for precession rates, each
//! labelled at the top of the panel; the labels are set in rows ([`place_labels`]) so that
//! no two overlap.
//!
//! One legend per figure, under the title (it never hides a curve), from the first panel's
//! series. Every curve is one SVG `<polyline>` in its model's colour per panel (plus one for
//! its legend sample), so the number of series can be read back from the SVG
//! (`tests/compare.rs` does); axes and grid are grey.

use super::font::{line_height_px, text_width_px, ASCENT};
use super::plot::{
    choose_ticks, draw_axes, draw_curve, draw_legend, draw_title, left_margin, legend_height,
    padded, pixel_runs, range_of, widest_label, Frame, LegendEntry, Rendered, BOTTOM_MARGIN,
};
use super::svg::{Anchor, Rgb, Stroke, Svg, WHITE};
use milank::error::Result;
use milank::simulate::Model;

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
fn style(model: Model) -> Stroke {
    let (color, dash) = match model {
        Model::Nbody => (Rgb(0, 0, 0), None),
        Model::Rd4 => (Rgb(31, 90, 200), None),
        Model::Ll2 => (Rgb(240, 130, 0), Some((10.0, 6.0))),
    };
    Stroke {
        color,
        width: 2.0,
        dash,
    }
}

/// Drawing (and legend) order: N-body first, LL2's dashes last, on top.
fn draw_rank(m: Model) -> u8 {
    match m {
        Model::Nbody => 0,
        Model::Rd4 => 1,
        Model::Ll2 => 2,
    }
}

/// Font size of the marker labels, px.
pub const VLABEL_PX: f64 = 15.0;

/// A label's box in pixels (top left, width, height) and its text anchor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabelBox {
    /// Left edge.
    pub x: f64,
    /// Top edge.
    pub y: f64,
    /// Width.
    pub w: f64,
    /// Height.
    pub h: f64,
}

impl LabelBox {
    /// Whether two boxes share any interior point.
    pub fn overlaps(&self, o: &LabelBox) -> bool {
        self.x < o.x + o.w && o.x < self.x + self.w && self.y < o.y + o.h && o.y < self.y + self.h
    }
}

/// Boxes of the labels of vertical lines at pixel positions `xs` (in any order) with text
/// widths `widths`, inside [left, right] below `top`: each label right of its line (left of
/// it where it would leave the plot), in the first row from the top where it meets no label
/// already placed (lines taken from left to right; rows 3 px apart, boxes 6 px apart).
pub fn place_labels(
    xs: &[f64],
    widths: &[f64],
    h: f64,
    left: f64,
    right: f64,
    top: f64,
) -> Vec<LabelBox> {
    let mut order: Vec<usize> = (0..xs.len()).collect();
    order.sort_by(|a, b| xs[*a].total_cmp(&xs[*b]));
    let mut rows: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut out = vec![
        LabelBox {
            x: 0.0,
            y: 0.0,
            w: 0.0,
            h
        };
        xs.len()
    ];
    for i in order {
        let w = widths[i];
        let x = if xs[i] + 4.0 + w <= right {
            xs[i] + 4.0
        } else {
            (xs[i] - 4.0 - w).max(left)
        };
        let free =
            |row: &Vec<(f64, f64)>| row.iter().all(|&(a, b)| x + w + 6.0 <= a || b + 6.0 <= x);
        let r = match rows.iter().position(free) {
            Some(r) => r,
            None => {
                rows.push(Vec::new());
                rows.len() - 1
            }
        };
        rows[r].push((x, x + w));
        out[i] = LabelBox {
            x,
            y: top + 4.0 + r as f64 * (h + 3.0),
            w,
            h,
        };
    }
    out
}

/// Draws `panels` stacked vertically under a title and a legend; returns the SVG text.
pub fn render(title: &str, panels: &[Panel], width: u32, panel_height: u32) -> Result<String> {
    let w = width as f64;
    let mut first: Vec<&Curve> = panels
        .first()
        .map(|p| p.curves.iter().collect())
        .unwrap_or_default();
    first.sort_by_key(|c| draw_rank(c.model));
    // A one-series figure needs no legend: its title names the model.
    let legend: Vec<LegendEntry> = first
        .iter()
        .filter(|_| first.len() > 1)
        .map(|c| LegendEntry {
            label: c.label.clone(),
            stroke: Stroke {
                width: 3.0,
                ..style(c.model)
            },
            marker: false,
            dark: false,
        })
        .collect();
    // The header: title strip and legend rows.
    let title_h = 14.0 + line_height_px(super::plot::TITLE_PX) + 8.0;
    let header = title_h + legend_height(&legend, w - 40.0) + 4.0;
    let height = header + panel_height as f64 * panels.len().max(1) as f64;
    let mut svg = Svg::new(w, height);
    draw_title(&mut svg, title, w);
    draw_legend(&mut svg, &legend, 20.0, title_h - 4.0, w - 40.0);
    let frames: Vec<Frame> = layout(panels, w, header, panel_height as f64);
    // Panels that share their x axis (label and range) name it once, under the last.
    let shared_x = panels.windows(2).all(|p| p[0].x_label == p[1].x_label)
        && frames
            .windows(2)
            .all(|f| (f[0].x.lo, f[0].x.hi) == (f[1].x.lo, f[1].x.hi));
    for (k, (panel, f)) in panels.iter().zip(&frames).enumerate() {
        let last = k + 1 == panels.len();
        let x_label = if shared_x && !last {
            ""
        } else {
            &panel.x_label
        };
        draw_axes(&mut svg, f, x_label, &panel.y_label, true);
        // No clip path (a clipped group costs the PNG renderer a canvas-sized layer): the
        // curves are cut to the x range here and the y range holds every point inside it.
        draw_vlines(&mut svg, f, panel);
        let mut order: Vec<&Curve> = panel.curves.iter().collect();
        order.sort_by_key(|c| draw_rank(c.model));
        for c in order {
            // One polyline per curve: the points outside the x range are left out.
            let inside: Vec<(f64, f64)> = c
                .points
                .iter()
                .copied()
                .filter(|p| f.x.contains(p.0))
                .collect();
            let runs = pixel_runs(&inside, f);
            let joined: Vec<(f64, f64)> = runs.into_iter().flatten().collect();
            draw_curve(&mut svg, &joined, &style(c.model));
        }
        draw_vline_labels(&mut svg, f, panel);
    }
    Ok(svg.finish())
}

/// The figure as SVG and PNG.
pub fn render_both(
    title: &str,
    panels: &[Panel],
    width: u32,
    panel_height: u32,
) -> Result<Rendered> {
    Rendered::of_svg(render(title, panels, width, panel_height)?)
}

/// Frames of the panels, one left margin for all (the widest y tick labels).
fn layout(panels: &[Panel], w: f64, header: f64, ph: f64) -> Vec<Frame> {
    let height = ph - 10.0 - BOTTOM_MARGIN;
    let mut ranges = Vec::new();
    for p in panels {
        let xr = p
            .x_range
            .or_else(|| range_of(p.curves.iter().flat_map(|c| c.points.iter().map(|q| q.0))))
            .map(|(a, b)| {
                if b > a {
                    (a, b)
                } else {
                    padded((a, b), 0.05, false)
                }
            })
            .unwrap_or((0.0, 1.0));
        let in_x = |x: f64| x >= xr.0 && x <= xr.1;
        let yr = range_of(
            p.curves
                .iter()
                .flat_map(|c| c.points.iter().filter(|q| in_x(q.0)).map(|q| q.1)),
        )
        .map(|r| padded(r, 0.06, false))
        .unwrap_or((0.0, 1.0));
        let yticks = choose_ticks(false, yr.0, yr.1, height, false);
        ranges.push((xr, yr, yticks));
    }
    let left = ranges
        .iter()
        .map(|r| left_margin(widest_label(&r.2)))
        .fold(0.0, f64::max);
    let width = w - left - 30.0;
    ranges
        .into_iter()
        .enumerate()
        .map(|(k, (xr, yr, yticks))| {
            let top = header + k as f64 * ph + 10.0;
            Frame::new(
                (left, top, width, height),
                (false, xr.0, xr.1),
                (false, yr.0, yr.1),
                yticks,
            )
        })
        .collect()
}

fn vline_stroke(v: &VLine) -> Stroke {
    if v.dotted {
        Stroke {
            color: Rgb(0, 150, 60),
            width: 2.0,
            dash: Some((2.0, 5.0)),
        }
    } else {
        Stroke {
            color: Rgb(110, 110, 110),
            width: 2.0,
            dash: Some((9.0, 6.0)),
        }
    }
}

fn visible(f: &Frame, p: &Panel) -> Vec<VLine> {
    p.vlines
        .iter()
        .filter(|v| f.x.contains(v.x))
        .cloned()
        .collect()
}

fn draw_vlines(svg: &mut Svg, f: &Frame, p: &Panel) {
    for v in visible(f, p) {
        let x = f.x.px(v.x);
        svg.line((x, f.top), (x, f.top + f.height), &vline_stroke(&v));
    }
}

/// The label boxes of a panel's visible vertical lines (in the order of [`visible`]).
fn label_boxes(f: &Frame, vl: &[VLine]) -> Vec<LabelBox> {
    let xs: Vec<f64> = vl.iter().map(|v| f.x.px(v.x)).collect();
    let ws: Vec<f64> = vl
        .iter()
        .map(|v| text_width_px(&v.label, VLABEL_PX) + 4.0)
        .collect();
    place_labels(
        &xs,
        &ws,
        line_height_px(VLABEL_PX),
        f.left,
        f.left + f.width,
        f.top,
    )
}

fn draw_vline_labels(svg: &mut Svg, f: &Frame, p: &Panel) {
    let vl = visible(f, p);
    for (v, b) in vl.iter().zip(label_boxes(f, &vl)) {
        // A light box under the text, so curves do not run through it.
        svg.rect(
            b.x,
            b.y,
            b.w,
            b.h,
            WHITE,
            "fill-opacity=\"0.85\" class=\"vlabel-box\"",
        );
        svg.text(
            b.x + 2.0,
            b.y + ASCENT * VLABEL_PX,
            &v.label,
            VLABEL_PX,
            Anchor::Start,
            vline_stroke(v).color,
            None,
            Some("vlabel"),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn labels_never_overlap() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for _ in 0..500 {
            let n = rng.gen_range(1..9);
            let xs: Vec<f64> = (0..n).map(|_| rng.gen_range(100.0..900.0)).collect();
            let ws: Vec<f64> = (0..n).map(|_| rng.gen_range(15.0..90.0)).collect();
            let b = place_labels(&xs, &ws, 17.0, 100.0, 900.0, 50.0);
            for i in 0..n {
                assert!(
                    b[i].x >= 100.0 && b[i].x + b[i].w <= 900.0 + 1e-9,
                    "{:?}",
                    b[i]
                );
                assert!(b[i].w == ws[i]);
                // Beside its line.
                assert!(
                    (b[i].x - xs[i] - 4.0).abs() < 1e-9
                        || (b[i].x + b[i].w + 4.0 - xs[i]).abs() < 1e-9
                        || b[i].x == 100.0
                );
                for j in 0..i {
                    assert!(!b[i].overlaps(&b[j]), "{:?} {:?}", b[i], b[j]);
                }
            }
        }
        // Three lines within a few px (the spectra's R(ε max), −s5, R(ε min)): three rows.
        let b = place_labels(
            &[500.0, 503.0, 507.0],
            &[70.0, 25.0, 70.0],
            17.0,
            100.0,
            900.0,
            50.0,
        );
        let mut ys: Vec<f64> = b.iter().map(|b| b.y).collect();
        ys.sort_by(f64::total_cmp);
        assert_eq!(ys, vec![54.0, 74.0, 94.0]);
    }

    #[test]
    fn renders_svg_with_legend() {
        let p = Panel {
            x_label: "t (kyr)".into(),
            y_label: "ε (°)".into(),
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
        for want in ["N-body", "LL2", "s1", "test", "ε (°)"] {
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
