//! Plain-data figures: a [`Heatmap`] (a quantity over a 2-D grid of parameters, with a
//! colour bar and optional overlay curves) and a [`LinePlot`] (one or more named series
//! y(x)), each rendered as an SVG document and a PNG of the same picture ([`Rendered`]).
//!
//! Every text is drawn in the bundled DejaVu Sans ([`super::font`]), so Greek letters and
//! subscripts (ε₀, (ψ + Ω)₀) can be written directly in titles, labels and legends. Axes are
//! linear or logarithmic with round ticks ([`super::ticks`]: 1-2-5 steps; 1-2-3-5 per decade
//! on log axes); a colour bar has at least five round ticks; every overlay curve or series
//! appears in the legend under the title (outside the plot, so it never hides data).
//!
//! Heatmap cells span the midpoints between grid values (geometric midpoints on a log
//! axis), extended by half a step at both ends; a NaN cell is grey. The colour ramp is
//! [`ramp`] (close to matplotlib's viridis: dark blue at the low end of the range, yellow at
//! the high end).
//!
//! Long series are thinned for drawing by [`decimate_columns`]: per pixel column the first,
//! lowest, highest and last points are kept, so extremes stay visible.
//! A solid curve that zig-zags through most of its columns is drawn as the band it fills
//! (`draw_curve`), which the PNG renderer fills several times faster than the zig-zags.
//!
//! ```
//! use milank_report::plot::{GridAxis, Heatmap, LineStyle, Overlay, Scale};
//!
//! let periods = vec![0.5, 1.0, 2.0];
//! let obliquities = vec![0.0, 20.0];
//! let map = Heatmap {
//!     title: "amplitude of ε".into(),
//!     x: GridAxis { label: "rotation period (days)".into(), scale: Scale::Log, values: periods },
//!     y: GridAxis { label: "ε₀ (°)".into(), scale: Scale::Linear, values: obliquities },
//!     // z[iy * nx + ix]; NaN = no value (grey).
//!     z: vec![1.0, 2.0, 3.0, 4.0, f64::NAN, 6.0],
//!     z_label: "amplitude (°)".into(),
//!     z_range: None,
//!     overlays: vec![Overlay {
//!         label: "Cassini 2 (s4)".into(),
//!         style: LineStyle::Solid,
//!         color: None,
//!         points: vec![(0.5, 5.0), (2.0, 15.0)],
//!     }],
//! };
//! let fig = map.render().unwrap();
//! assert!(fig.svg.contains("Cassini 2 (s4)") && fig.svg.contains("ε₀"));
//! assert_eq!(&fig.png[1..4], b"PNG");
//! ```

use super::font::{line_height_px, text_width_px, ASCENT};
use super::raster::{png_of_svg, PNG_SCALE};
use super::svg::{Anchor, Rgb, Stroke, Svg, BLACK, WHITE};
use super::ticks::{format_tick, linear_ticks, linear_ticks_at_least, log_minor_ticks, log_ticks};
use milank::error::{Error, Result};

/// Scale of an axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// Linear.
    Linear,
    /// Logarithmic (values > 0).
    Log,
}

/// Dashing of a curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineStyle {
    /// Solid.
    Solid,
    /// Dashed.
    Dashed,
    /// Dotted.
    Dotted,
    /// No line: the markers alone (a scatter plot).
    None,
}

impl LineStyle {
    /// The (dash, gap) pattern in px for a line of width `w`.
    pub(crate) fn dash(self, w: f64) -> Option<(f64, f64)> {
        match self {
            LineStyle::Solid => None,
            LineStyle::Dashed => Some((4.0 * w + 2.0, 2.5 * w + 1.0)),
            LineStyle::Dotted => Some((w, 1.6 * w + 1.0)),
            LineStyle::None => None,
        }
    }
}

/// An axis of a [`LinePlot`].
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Label (quantity and unit).
    pub label: String,
    /// Scale.
    pub scale: Scale,
    /// Fixed range; else the data's (padded by 4% on a linear axis).
    pub range: Option<(f64, f64)>,
}

/// An axis of a [`Heatmap`]: the grid values (cell centres), strictly increasing or
/// decreasing.
#[derive(Debug, Clone, PartialEq)]
pub struct GridAxis {
    /// Label (quantity and unit).
    pub label: String,
    /// Scale.
    pub scale: Scale,
    /// Cell centres.
    pub values: Vec<f64>,
}

/// A curve drawn over a heatmap; a point with a non-finite coordinate breaks the curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Overlay {
    /// Legend text.
    pub label: String,
    /// Dashing.
    pub style: LineStyle,
    /// Colour; else one of [`OVERLAY_COLORS`] by position.
    pub color: Option<Rgb>,
    /// (x, y) points in data coordinates.
    pub points: Vec<(f64, f64)>,
}

/// A quantity over a grid, with a colour bar (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// Title.
    pub title: String,
    /// The x axis (columns).
    pub x: GridAxis,
    /// The y axis (rows).
    pub y: GridAxis,
    /// Row-major values, `z[iy * nx + ix]`; NaN = no value (grey).
    pub z: Vec<f64>,
    /// Colour-bar label (quantity and unit).
    pub z_label: String,
    /// Colour range; else the finite values' (min, max).
    pub z_range: Option<(f64, f64)>,
    /// Curves drawn over the cells, each in the legend.
    pub overlays: Vec<Overlay>,
}

/// One series of a [`LinePlot`]; a point with a non-finite coordinate breaks the line.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Dashing of the line.
    pub style: LineStyle,
    /// A dot at every point (drawn when there are at most 2000 points).
    pub markers: bool,
    /// Colour; else one of [`SERIES_COLORS`] by position.
    pub color: Option<Rgb>,
}

/// Series y(x) on common axes, with a legend.
#[derive(Debug, Clone, PartialEq)]
pub struct LinePlot {
    /// Title.
    pub title: String,
    /// The x axis.
    pub x: Axis,
    /// The y axis.
    pub y: Axis,
    /// The series.
    pub series: Vec<Series>,
}

/// A rendered figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Rendered {
    /// The SVG document.
    pub svg: String,
    /// The PNG of the same picture ([`PNG_SCALE`] pixels per SVG px).
    pub png: Vec<u8>,
}

impl Rendered {
    /// Renders the PNG of an SVG document.
    pub fn of_svg(svg: String) -> Result<Rendered> {
        let png = png_of_svg(&svg, PNG_SCALE)?;
        Ok(Rendered { svg, png })
    }
}

/// Colours of overlays on a heatmap (light, to show on the dark and the bright ends of the
/// ramp): white, light red, light blue, amber.
pub const OVERLAY_COLORS: [Rgb; 4] = [
    WHITE,
    Rgb(255, 105, 105),
    Rgb(120, 215, 255),
    Rgb(255, 176, 0),
];

/// Colours of line-plot series (the "tab10" palette of matplotlib).
pub const SERIES_COLORS: [Rgb; 8] = [
    Rgb(31, 119, 180),
    Rgb(255, 127, 14),
    Rgb(44, 160, 44),
    Rgb(214, 39, 40),
    Rgb(148, 103, 189),
    Rgb(140, 86, 75),
    Rgb(227, 119, 194),
    Rgb(127, 127, 127),
];

/// Colour of a heatmap cell without a value.
pub const MISSING: Rgb = Rgb(190, 190, 190);

/// Heatmaps of more cells than this embed their cells as one PNG image instead of one
/// rectangle per cell (the map figures of the paper, up to 50 x 50 = 2500 cells, stay
/// rectangles).
pub const RASTER_CELLS: usize = 4096;

/// Anchors of the colour ramp (close to matplotlib's viridis), from 0 to 1.
const RAMP: [(u8, u8, u8); 5] = [
    (68, 1, 84),
    (59, 82, 139),
    (33, 145, 140),
    (94, 201, 98),
    (253, 231, 37),
];

/// Colour of a value in [0, 1] (clamped; NaN as 0) on the ramp.
pub fn ramp(v: f64) -> Rgb {
    let v = if v.is_finite() {
        v.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = v * (RAMP.len() - 1) as f64;
    let i = (x.floor() as usize).min(RAMP.len() - 2);
    let f = x - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (RAMP[i], RAMP[i + 1]);
    Rgb(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

// ---------------------------------------------------------------------------------------
// Layout shared by every figure (also the stacked panels of `super::panels`).

/// Font sizes, px.
pub(crate) const TITLE_PX: f64 = 20.0;
pub(crate) const LABEL_PX: f64 = 17.0;
pub(crate) const TICK_PX: f64 = 15.0;
pub(crate) const LEGEND_PX: f64 = 16.0;
/// Grey of axes and ticks.
pub(crate) const AXIS_GREY: Rgb = Rgb(70, 70, 70);
const GRID_GREY: Rgb = Rgb(228, 228, 228);
/// Height of one legend row, px.
const LEGEND_ROW: f64 = 26.0;

pub(crate) fn argument(m: String) -> Error {
    Error::Argument(m)
}

/// A value-to-pixel map of one axis.
#[derive(Debug, Clone, Copy)]
pub(crate) struct AxisMap {
    pub(crate) log: bool,
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    /// Pixel of `lo`.
    pub(crate) p0: f64,
    /// Pixel of `hi`.
    pub(crate) p1: f64,
}

impl AxisMap {
    pub(crate) fn px(&self, v: f64) -> f64 {
        let f = |x: f64| if self.log { x.ln() } else { x };
        let (a, b) = (f(self.lo), f(self.hi));
        self.p0 + (f(v) - a) / (b - a) * (self.p1 - self.p0)
    }
    pub(crate) fn contains(&self, v: f64) -> bool {
        let tol = 1e-9 * (self.hi - self.lo).abs();
        v >= self.lo.min(self.hi) - tol && v <= self.lo.max(self.hi) + tol
    }
}

/// The plot rectangle of a frame with its two axis maps and ticks.
#[derive(Debug, Clone)]
pub(crate) struct Frame {
    pub(crate) left: f64,
    pub(crate) top: f64,
    pub(crate) width: f64,
    pub(crate) height: f64,
    pub(crate) x: AxisMap,
    pub(crate) y: AxisMap,
    pub(crate) xticks: Vec<f64>,
    pub(crate) yticks: Vec<f64>,
}

impl Frame {
    /// The frame of the plot rectangle `(left, top, width, height)` (px) over the x axis
    /// `(log, lo, hi)` and the y axis likewise (y up), with the y ticks chosen for it and
    /// the x ticks as many as fit its width.
    pub(crate) fn new(
        (left, top, width, height): (f64, f64, f64, f64),
        (xl, x0, x1): (bool, f64, f64),
        (yl, y0, y1): (bool, f64, f64),
        yticks: Vec<f64>,
    ) -> Frame {
        Frame {
            left,
            top,
            width,
            height,
            x: AxisMap {
                log: xl,
                lo: x0,
                hi: x1,
                p0: left,
                p1: left + width,
            },
            y: AxisMap {
                log: yl,
                lo: y0,
                hi: y1,
                p0: top + height,
                p1: top,
            },
            xticks: choose_ticks(xl, x0, x1, width, true),
            yticks,
        }
    }
}

/// Ticks for an axis of `length_px`: as many as fit (horizontal: labels at least 14 px
/// apart; vertical: 2.6 font sizes apart).
pub(crate) fn choose_ticks(
    log: bool,
    lo: f64,
    hi: f64,
    length_px: f64,
    horizontal: bool,
) -> Vec<f64> {
    let ticks = |n: usize| {
        if log {
            log_ticks(lo, hi, n)
        } else {
            linear_ticks(lo, hi, n)
        }
    };
    if !horizontal {
        let n = ((length_px / (2.6 * TICK_PX)) as usize).clamp(2, 10);
        return ticks(n);
    }
    let mut n = ((length_px / 55.0) as usize).clamp(2, 12);
    loop {
        let t = ticks(n);
        let widest = t
            .iter()
            .map(|v| text_width_px(&format_tick(*v), TICK_PX))
            .fold(0.0, f64::max);
        if n <= 2 || (t.len() as f64) * (widest + 14.0) <= length_px {
            return t;
        }
        n -= 1;
    }
}

/// Widest y tick label, px.
pub(crate) fn widest_label(ticks: &[f64]) -> f64 {
    ticks
        .iter()
        .map(|v| text_width_px(&format_tick(*v), TICK_PX))
        .fold(0.0, f64::max)
}

/// Left margin for y tick labels of width `w` and a rotated axis label.
pub(crate) fn left_margin(w: f64) -> f64 {
    14.0 + line_height_px(LABEL_PX) + 10.0 + w + 8.0
}

/// Bottom margin: x tick labels and the axis label.
pub(crate) const BOTTOM_MARGIN: f64 = 8.0 + 1.2 * TICK_PX + 10.0 + 1.2 * LABEL_PX + 10.0;

/// Draws the frame's grid (if `grid`), box, ticks, tick labels and axis labels.
pub(crate) fn draw_axes(svg: &mut Svg, f: &Frame, x_label: &str, y_label: &str, grid: bool) {
    let xt = visible_ticks(&f.xticks, &f.x);
    let yt = visible_ticks(&f.yticks, &f.y);
    if grid {
        draw_grid(svg, f, &xt, &yt);
    }
    draw_ticks(svg, f, &xt, &yt);
    svg.frame(f.left, f.top, f.width, f.height, &AXIS_STROKE);
    draw_axis_labels(svg, f, x_label, y_label, widest_label(&yt));
}

/// The axes' stroke (box and ticks).
const AXIS_STROKE: Stroke = Stroke {
    color: AXIS_GREY,
    width: 1.2,
    dash: None,
};

/// The ticks inside the axis's range.
fn visible_ticks(ticks: &[f64], m: &AxisMap) -> Vec<f64> {
    ticks.iter().copied().filter(|v| m.contains(*v)).collect()
}

/// Grid lines at the major ticks.
fn draw_grid(svg: &mut Svg, f: &Frame, xt: &[f64], yt: &[f64]) {
    let grid_s = Stroke {
        color: GRID_GREY,
        width: 1.0,
        dash: None,
    };
    let (l, t, r, b) = (f.left, f.top, f.left + f.width, f.top + f.height);
    for v in xt {
        let x = f.x.px(*v);
        svg.line((x, t), (x, b), &grid_s);
    }
    for v in yt {
        let y = f.y.px(*v);
        svg.line((l, y), (r, y), &grid_s);
    }
}

/// Minor ticks (log axes: 2..9 of each decade), then major ticks with their labels.
fn draw_ticks(svg: &mut Svg, f: &Frame, xt: &[f64], yt: &[f64]) {
    let axis = AXIS_STROKE;
    let (l, b) = (f.left, f.top + f.height);
    let minor = |m: &AxisMap| {
        if m.log {
            log_minor_ticks(m.lo.min(m.hi), m.lo.max(m.hi))
        } else {
            Vec::new()
        }
    };
    for v in minor(&f.x) {
        let x = f.x.px(v);
        svg.line((x, b), (x, b + 3.5), &axis);
    }
    for v in minor(&f.y) {
        let y = f.y.px(v);
        svg.line((l - 3.5, y), (l, y), &axis);
    }
    for v in xt {
        let x = f.x.px(*v);
        svg.line((x, b), (x, b + 6.0), &axis);
        let y = b + 8.0 + ASCENT * TICK_PX;
        let label = format_tick(*v);
        svg.text(x, y, &label, TICK_PX, Anchor::Middle, BLACK, None, None);
    }
    for v in yt {
        let y = f.y.px(*v);
        svg.line((l - 6.0, y), (l, y), &axis);
        let label = format_tick(*v);
        svg.text(
            l - 9.0,
            y + 0.36 * TICK_PX,
            &label,
            TICK_PX,
            Anchor::End,
            BLACK,
            None,
            None,
        );
    }
}

/// The x label under the tick labels and the y label, rotated, left of the widest y tick
/// label (`y_tick_width` px).
fn draw_axis_labels(svg: &mut Svg, f: &Frame, x_label: &str, y_label: &str, y_tick_width: f64) {
    let (l, t, b) = (f.left, f.top, f.top + f.height);
    let xl_y = b + 8.0 + 1.2 * TICK_PX + 10.0 + ASCENT * LABEL_PX;
    if !x_label.is_empty() {
        let x = l + 0.5 * f.width;
        let id = Some("xlabel");
        svg.text(x, xl_y, x_label, LABEL_PX, Anchor::Middle, BLACK, None, id);
    }
    let yl_x = l - 8.0 - y_tick_width - 10.0 - 0.26 * LABEL_PX;
    let (y, id) = (t + 0.5 * f.height, Some("ylabel"));
    svg.text(
        yl_x,
        y,
        y_label,
        LABEL_PX,
        Anchor::Middle,
        BLACK,
        Some(-90.0),
        id,
    );
}

/// Draws the title at the top left, shrunk to fit `width`; returns the strip height.
pub(crate) fn draw_title(svg: &mut Svg, title: &str, width: f64) -> f64 {
    let w = text_width_px(title, TITLE_PX);
    let size = if w > width - 40.0 {
        TITLE_PX * (width - 40.0) / w
    } else {
        TITLE_PX
    };
    svg.text(
        20.0,
        14.0 + ASCENT * size,
        title,
        size,
        Anchor::Start,
        BLACK,
        None,
        Some("title"),
    );
    14.0 + line_height_px(TITLE_PX) + 8.0
}

/// One legend entry.
#[derive(Debug, Clone)]
pub(crate) struct LegendEntry {
    pub(crate) label: String,
    pub(crate) stroke: Stroke,
    pub(crate) marker: bool,
    /// Draw the sample on a dark swatch (light overlay colours).
    pub(crate) dark: bool,
}

const SAMPLE_W: f64 = 34.0;

fn entry_width(e: &LegendEntry) -> f64 {
    SAMPLE_W + 8.0 + text_width_px(&e.label, LEGEND_PX) + 26.0
}

/// Rows of the legend in `width` px (entries kept in order, wrapped).
fn legend_rows(entries: &[LegendEntry], width: f64) -> Vec<Vec<usize>> {
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut x = 0.0;
    for (i, e) in entries.iter().enumerate() {
        let w = entry_width(e);
        if rows.is_empty() || (x + w > width && !rows.last().is_some_and(|r| r.is_empty())) {
            rows.push(Vec::new());
            x = 0.0;
        }
        rows.last_mut().expect("a row").push(i);
        x += w;
    }
    rows
}

/// Height of the legend of `entries` in `width` px.
pub(crate) fn legend_height(entries: &[LegendEntry], width: f64) -> f64 {
    legend_rows(entries, width).len() as f64 * LEGEND_ROW
}

/// Draws the legend with its top left at (x, y), `width` px wide; returns its height.
pub(crate) fn draw_legend(
    svg: &mut Svg,
    entries: &[LegendEntry],
    x: f64,
    y: f64,
    width: f64,
) -> f64 {
    let rows = legend_rows(entries, width);
    for (r, row) in rows.iter().enumerate() {
        let cy = y + (r as f64 + 0.5) * LEGEND_ROW;
        let mut cx = x;
        for &i in row {
            let e = &entries[i];
            if e.dark {
                svg.rect(cx - 3.0, cy - 8.0, SAMPLE_W + 6.0, 16.0, ramp(0.12), "");
            }
            svg.polyline(&[(cx, cy), (cx + SAMPLE_W, cy)], &e.stroke);
            if e.marker {
                svg.circle((cx + 0.5 * SAMPLE_W, cy), 3.5, e.stroke.color);
            }
            svg.text(
                cx + SAMPLE_W + 8.0,
                cy + 0.36 * LEGEND_PX,
                &e.label,
                LEGEND_PX,
                Anchor::Start,
                BLACK,
                None,
                Some("legend"),
            );
            cx += entry_width(e);
        }
    }
    rows.len() as f64 * LEGEND_ROW
}

/// Thins a polyline in pixel coordinates to at most four points per pixel column (the first,
/// lowest, highest and last of each run of points in one column, in their order), so that
/// a long series draws fast and its extremes stay visible.
pub fn decimate_columns(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(points.len().min(4096));
    let mut i = 0;
    while i < points.len() {
        let col = points[i].0.floor();
        let mut j = i;
        let (mut lo, mut hi) = (i, i);
        while j < points.len() && points[j].0.floor() == col {
            if points[j].1 < points[lo].1 {
                lo = j;
            }
            if points[j].1 > points[hi].1 {
                hi = j;
            }
            j += 1;
        }
        let mut keep = [i, lo, hi, j - 1];
        keep.sort_unstable();
        let mut last = usize::MAX;
        for k in keep {
            if k != last {
                out.push(points[k]);
                last = k;
            }
        }
        i = j;
    }
    out
}

/// Draws a thinned run of pixel points ([`decimate_columns`]) with the stroke `s`.
///
/// A solid curve that zig-zags within most of its pixel columns (a series with many
/// oscillations per column, such as 10^4 samples of a secular eccentricity over 10^3
/// columns) is drawn as the band it fills on the page: the lowest and highest point of each
/// column joined left to right and back, filled and outlined at the stroke's width
/// ([`Svg::band`]). The picture is that of the polyline (each column's vertical extent and
/// the joins between columns lie inside the band; where the extent is below a pixel the
/// outline draws the line), but its outline has no vertical zig-zags, which the PNG
/// renderer would otherwise turn into thousands of round joins and long edges (the
/// stroked zig-zags were ~2/3 of the figures' CPU time). Dashed curves and curves smooth at
/// the pixel scale stay polylines.
pub(crate) fn draw_curve(svg: &mut Svg, run: &[(f64, f64)], s: &Stroke) {
    if s.dash.is_none() {
        if let Some((upper, lower)) = column_band(run) {
            svg.band(&upper, &lower, s);
            return;
        }
    }
    svg.polyline(run, s);
}

/// A pixel column zig-zags when a point inside it lies this many px beyond both of the
/// column's end points (three widths of the runs' 2-px strokes: below it the band's flat
/// column tops would show as a thicker, stepped line).
const ZIGZAG_EXTENT_PX: f64 = 6.0;
/// The band is drawn when at least this fraction of the columns zig-zag ...
const BAND_MIN_ZIGZAG_FRACTION: f64 = 0.5;
/// ... and the run spans at least this many columns.
const BAND_MIN_COLUMNS: usize = 20;

/// Points in pixels, in drawing order.
type Polyline = Vec<(f64, f64)>;

/// The upper (smallest pixel y) and lower edges of the band `run` fills, when enough columns
/// zig-zag for a band ([`draw_curve`]): each column's extent held flat from its first
/// point's x to its last point's x, so a spike stays as narrow as the column it is in.
fn column_band(run: &[(f64, f64)]) -> Option<(Polyline, Polyline)> {
    let (mut upper, mut lower) = (Vec::new(), Vec::new());
    let (mut columns, mut zigzag) = (0usize, 0usize);
    let mut i = 0;
    while i < run.len() {
        let col = run[i].0.floor();
        let (mut top, mut bottom) = (run[i].1, run[i].1);
        let mut j = i;
        while j < run.len() && run[j].0.floor() == col {
            top = top.min(run[j].1);
            bottom = bottom.max(run[j].1);
            j += 1;
        }
        let (x0, x1) = (run[i].0, run[j - 1].0);
        // A zig-zag: an extreme inside the column beyond both of its end points (a smooth
        // curve, however steep, has its extremes at the ends except at a turning point).
        let (ends_top, ends_bottom) = (run[i].1.min(run[j - 1].1), run[i].1.max(run[j - 1].1));
        if ends_top - top > ZIGZAG_EXTENT_PX || bottom - ends_bottom > ZIGZAG_EXTENT_PX {
            zigzag += 1;
        }
        upper.push((x0, top));
        lower.push((x0, bottom));
        if x1 > x0 {
            upper.push((x1, top));
            lower.push((x1, bottom));
        }
        columns += 1;
        i = j;
    }
    let dense =
        columns >= BAND_MIN_COLUMNS && zigzag as f64 >= BAND_MIN_ZIGZAG_FRACTION * columns as f64;
    dense.then_some((upper, lower))
}

/// The pieces of a curve between non-finite points (or points a log axis cannot show),
/// mapped to pixels and thinned.
pub(crate) fn pixel_runs(points: &[(f64, f64)], f: &Frame) -> Vec<Vec<(f64, f64)>> {
    let ok = |m: &AxisMap, v: f64| v.is_finite() && (!m.log || v > 0.0);
    let mut runs = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    for &(x, y) in points {
        if ok(&f.x, x) && ok(&f.y, y) {
            cur.push((f.x.px(x), f.y.px(y)));
        } else if !cur.is_empty() {
            runs.push(decimate_columns(&std::mem::take(&mut cur)));
        }
    }
    if !cur.is_empty() {
        runs.push(decimate_columns(&cur));
    }
    runs
}

/// Opens a group clipped to the frame's rectangle (close it with `close_group`).
pub(crate) fn open_clip(svg: &mut Svg, f: &Frame, id: &str) {
    svg.raw(&format!(
        "<defs><clipPath id=\"{id}\"><rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\"/></clipPath></defs>\n",
        f.left, f.top, f.width, f.height
    ));
    svg.open_group(&format!("clip-path=\"url(#{id})\""));
}

/// (min, max) of the finite values, or None.
pub(crate) fn range_of(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
}

/// Pads a range by a fraction of its width (linear) or of its log width; a flat range gets
/// +-5% of its magnitude (or +-1 at zero).
pub(crate) fn padded((lo, hi): (f64, f64), frac: f64, log: bool) -> (f64, f64) {
    if log {
        let (a, b) = (lo.ln(), hi.ln());
        let w = if b - a > 1e-12 { b - a } else { 0.1 };
        return ((a - frac * w).exp(), (b + frac * w).exp());
    }
    let w = hi - lo;
    if w > 1e-12 * lo.abs().max(hi.abs()) && w > 0.0 {
        (lo - frac * w, hi + frac * w)
    } else {
        let m = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        (lo - m, hi + m)
    }
}

// ---------------------------------------------------------------------------------------
// Heatmap.

/// Cell edges of a grid: midpoints between the values (geometric for `log`), extended by half
/// a step at both ends; one value gets +-0.5 (linear) or a factor e^+-0.05 (log).
pub(crate) fn edges(v: &[f64], log: bool) -> Vec<f64> {
    let f = |x: f64| if log { x.ln() } else { x };
    let g = |x: f64| if log { x.exp() } else { x };
    let n = v.len();
    if n == 1 {
        let w = if log { 0.05 } else { 0.5 };
        return vec![g(f(v[0]) - w), g(f(v[0]) + w)];
    }
    let mut e = Vec::with_capacity(n + 1);
    e.push(g(f(v[0]) - 0.5 * (f(v[1]) - f(v[0]))));
    for k in 1..n {
        e.push(g(0.5 * (f(v[k - 1]) + f(v[k]))));
    }
    e.push(g(f(v[n - 1]) + 0.5 * (f(v[n - 1]) - f(v[n - 2]))));
    e
}

fn check_grid(name: &str, a: &GridAxis) -> Result<()> {
    if a.values.is_empty() {
        return Err(argument(format!("heatmap: the {name} axis has no values")));
    }
    if let Some(v) = a
        .values
        .iter()
        .find(|v| !v.is_finite() || (a.scale == Scale::Log && **v <= 0.0))
    {
        return Err(argument(format!(
            "heatmap: {name} value {v} is not {} (axis \"{}\")",
            if a.scale == Scale::Log {
                "finite and > 0 on a log axis"
            } else {
                "finite"
            },
            a.label
        )));
    }
    let inc = a.values.windows(2).all(|w| w[1] > w[0]);
    let dec = a.values.windows(2).all(|w| w[1] < w[0]);
    if !(inc || dec) {
        return Err(argument(format!(
            "heatmap: the {name} values of \"{}\" must be strictly increasing or decreasing",
            a.label
        )));
    }
    Ok(())
}

/// Width of the colour bar block at the right of a heatmap for tick labels of width `w`.
fn bar_block(w: f64) -> f64 {
    24.0 + 22.0 + 8.0 + w + 12.0 + line_height_px(LABEL_PX) + 10.0
}

impl Heatmap {
    /// Width and height of the figure, px.
    pub const SIZE: (f64, f64) = (920.0, 640.0);

    fn check(&self) -> Result<()> {
        check_grid("x", &self.x)?;
        check_grid("y", &self.y)?;
        let (nx, ny) = (self.x.values.len(), self.y.values.len());
        if self.z.len() != nx * ny {
            return Err(argument(format!(
                "heatmap \"{}\": {} z values for a {nx} x {ny} grid (need {})",
                self.title,
                self.z.len(),
                nx * ny
            )));
        }
        if let Some((a, b)) = self.z_range {
            if !(a.is_finite() && b.is_finite() && b > a) {
                return Err(argument(format!(
                    "heatmap \"{}\": z range ({a}, {b}) is not an interval",
                    self.title
                )));
            }
        }
        Ok(())
    }

    /// The colour range.
    fn z_limits(&self) -> (f64, f64) {
        self.z_range
            .unwrap_or_else(|| match range_of(self.z.iter().copied()) {
                Some((a, b)) if b > a => (a, b),
                Some((a, _)) => (a - 0.5, a + 0.5),
                None => (0.0, 1.0),
            })
    }

    /// Legend entries of the overlays with a point inside the grid's range (a curve that
    /// is not drawn is not listed).
    fn legend(&self, x: (f64, f64), y: (f64, f64)) -> Vec<LegendEntry> {
        let inside = |o: &Overlay| {
            o.points
                .iter()
                .any(|p| p.0 >= x.0 && p.0 <= x.1 && p.1 >= y.0 && p.1 <= y.1)
        };
        self.overlays
            .iter()
            .enumerate()
            .filter(|(_, o)| inside(o))
            .map(|(i, o)| LegendEntry {
                label: o.label.clone(),
                stroke: overlay_stroke(o, i),
                marker: false,
                dark: true,
            })
            .collect()
    }

    /// The SVG document.
    pub fn svg(&self) -> Result<String> {
        self.check()?;
        let (w, h) = Self::SIZE;
        let mut svg = Svg::new(w, h);
        let mut top = draw_title(&mut svg, &self.title, w);
        let (xl, yl) = (self.x.scale == Scale::Log, self.y.scale == Scale::Log);
        let (xe, ye) = (edges(&self.x.values, xl), edges(&self.y.values, yl));
        let (x0, x1) = (xe[0].min(xe[xe.len() - 1]), xe[0].max(xe[xe.len() - 1]));
        let (y0, y1) = (ye[0].min(ye[ye.len() - 1]), ye[0].max(ye[ye.len() - 1]));
        let legend = self.legend((x0, x1), (y0, y1));
        if !legend.is_empty() {
            top += draw_legend(&mut svg, &legend, 20.0, top - 4.0, w - 40.0) + 2.0;
        }
        let (zlo, zhi) = self.z_limits();
        let zticks = linear_ticks_at_least(zlo, zhi, 5);
        let right = bar_block(widest_label(&zticks));
        let height = h - top - 8.0 - BOTTOM_MARGIN;
        let yticks = choose_ticks(yl, y0, y1, height, false);
        let left = left_margin(widest_label(&yticks));
        let width = w - left - right;
        let frame = Frame::new(
            (left, top + 8.0, width, height),
            (xl, x0, x1),
            (yl, y0, y1),
            yticks,
        );
        self.draw_cells(&mut svg, &frame, &xe, &ye, (zlo, zhi));
        open_clip(&mut svg, &frame, "plot");
        for (i, o) in self.overlays.iter().enumerate() {
            for run in pixel_runs(&o.points, &frame) {
                draw_curve(&mut svg, &run, &overlay_stroke(o, i));
            }
        }
        svg.close_group();
        draw_axes(&mut svg, &frame, &self.x.label, &self.y.label, false);
        let missing = self.z.iter().any(|v| !v.is_finite());
        draw_colour_bar(
            &mut svg,
            &frame,
            (zlo, zhi),
            &zticks,
            &self.z_label,
            missing,
        );
        Ok(svg.finish())
    }

    /// The colour of cell (ix, iy).
    fn cell_colour(&self, ix: usize, iy: usize, (zlo, zhi): (f64, f64)) -> Rgb {
        let z = self.z[iy * self.x.values.len() + ix];
        if z.is_finite() {
            ramp((z - zlo) / (zhi - zlo))
        } else {
            MISSING
        }
    }

    /// The cells: one `<rect class="cell">` each up to [`RASTER_CELLS`] cells (every cell
    /// an element one can read back), one embedded PNG above (the same cells drawn at the
    /// PNG's device pixels: an insolation field of 201 x 181 cells is ~0.2 MB instead of
    /// 3 MB of rectangles). Edges are snapped to the PNG's device pixels, so that a cell
    /// ends exactly where the next begins (no row of pixels left white between them).
    fn draw_cells(&self, svg: &mut Svg, f: &Frame, xe: &[f64], ye: &[f64], z: (f64, f64)) {
        let snap = |p: f64| (p * PNG_SCALE as f64).round() / PNG_SCALE as f64;
        let xp: Vec<f64> = xe.iter().map(|x| snap(f.x.px(*x))).collect();
        let yp: Vec<f64> = ye.iter().map(|y| snap(f.y.px(*y))).collect();
        if self.z.len() > RASTER_CELLS {
            if let Some(image) = self.cells_image(&xp, &yp, z) {
                svg.raw(&image);
                return;
            }
        }
        // crispEdges: neighbouring cells meet without anti-aliased seams.
        svg.open_group("shape-rendering=\"crispEdges\"");
        for iy in 0..self.y.values.len() {
            let (ya, yb) = (yp[iy], yp[iy + 1]);
            for ix in 0..self.x.values.len() {
                let (xa, xb) = (xp[ix], xp[ix + 1]);
                svg.rect(
                    xa.min(xb),
                    ya.min(yb),
                    (xb - xa).abs(),
                    (yb - ya).abs(),
                    self.cell_colour(ix, iy, z),
                    "class=\"cell\"",
                );
            }
        }
        svg.close_group();
    }

    /// The cells as one `<image class="cells">` over the cells' extent, drawn without
    /// smoothing: one image pixel per cell when the cells are evenly spaced in pixels
    /// (every linear or log grid of evenly spaced values), else the cells drawn at
    /// [`PNG_SCALE`] device pixels per SVG pixel (None if the pixmap cannot be made).
    fn cells_image(&self, xp: &[f64], yp: &[f64], z: (f64, f64)) -> Option<String> {
        use base64::Engine;
        use resvg::tiny_skia::{Color, Paint, Pixmap, Rect, Transform};
        let s = PNG_SCALE as f64;
        let (x0, x1) = range_of(xp.iter().copied())?;
        let (y0, y1) = range_of(yp.iter().copied())?;
        // Evenly spaced to the snapping of the edges (one device pixel).
        let even = |e: &[f64]| {
            let step = (e[e.len() - 1] - e[0]) / (e.len() - 1) as f64;
            e.windows(2)
                .all(|w| ((w[1] - w[0]) - step).abs() <= 1.01 / s)
        };
        let per_cell = even(xp) && even(yp);
        // Device coordinate of an edge: the cell index (per cell) or its pixel.
        let dev = |e: &[f64], k: usize, o: f64| -> f64 {
            if per_cell {
                let increasing = e[e.len() - 1] > e[0];
                if increasing {
                    k as f64
                } else {
                    (e.len() - 1 - k) as f64
                }
            } else {
                ((e[k] - o) * s).round()
            }
        };
        let (w, h) = if per_cell {
            (self.x.values.len() as u32, self.y.values.len() as u32)
        } else {
            (
                ((x1 - x0) * s).round() as u32,
                ((y1 - y0) * s).round() as u32,
            )
        };
        let mut pixmap = Pixmap::new(w, h)?;
        let mut paint = Paint {
            anti_alias: false,
            ..Paint::default()
        };
        for iy in 0..self.y.values.len() {
            let (ya, yb) = (dev(yp, iy, y0), dev(yp, iy + 1, y0));
            for ix in 0..self.x.values.len() {
                let (xa, xb) = (dev(xp, ix, x0), dev(xp, ix + 1, x0));
                let Rgb(r, g, b) = self.cell_colour(ix, iy, z);
                paint.set_color(Color::from_rgba8(r, g, b, 255));
                // A cell narrower than a device pixel is covered by its neighbours.
                let Some(cell) = Rect::from_ltrb(
                    xa.min(xb) as f32,
                    ya.min(yb) as f32,
                    xa.max(xb) as f32,
                    ya.max(yb) as f32,
                ) else {
                    continue;
                };
                pixmap.fill_rect(cell, &paint, Transform::identity(), None);
            }
        }
        let png = pixmap.encode_png().ok()?;
        Some(format!(
            "<image class=\"cells\" x=\"{x0:.2}\" y=\"{y0:.2}\" width=\"{:.2}\" height=\"{:.2}\" \
             preserveAspectRatio=\"none\" style=\"image-rendering:pixelated\" \
             href=\"data:image/png;base64,{}\"/>\n",
            x1 - x0,
            y1 - y0,
            base64::engine::general_purpose::STANDARD.encode(png)
        ))
    }

    /// The SVG and its PNG.
    pub fn render(&self) -> Result<Rendered> {
        Rendered::of_svg(self.svg()?)
    }
}

fn overlay_stroke(o: &Overlay, i: usize) -> Stroke {
    Stroke {
        color: o.color.unwrap_or(OVERLAY_COLORS[i % OVERLAY_COLORS.len()]),
        width: 2.2,
        dash: o.style.dash(2.2),
    }
}

/// The colour bar right of the frame: the ramp as a gradient, ticks at `ticks`, the label
/// rotated beside them, and a grey "no value" swatch when cells are missing.
fn draw_colour_bar(
    svg: &mut Svg,
    f: &Frame,
    (zlo, zhi): (f64, f64),
    ticks: &[f64],
    label: &str,
    missing: bool,
) {
    let x = f.left + f.width + 24.0;
    let (top, bottom) = (f.top, f.top + f.height - if missing { 34.0 } else { 0.0 });
    let mut stops = String::new();
    for k in 0..RAMP.len() {
        let v = k as f64 / (RAMP.len() - 1) as f64;
        stops.push_str(&format!(
            "<stop offset=\"{v:.2}\" stop-color=\"{}\"/>",
            ramp(v).hex()
        ));
    }
    // The ramp is linear in sRGB between its anchors, as SVG interpolates a gradient.
    svg.raw(&format!(
        "<defs><linearGradient id=\"ramp\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">{stops}</linearGradient></defs>\n"
    ));
    svg.raw(&format!(
        "<rect x=\"{x:.2}\" y=\"{top:.2}\" width=\"22\" height=\"{:.2}\" fill=\"url(#ramp)\" class=\"colour-bar\"/>\n",
        bottom - top
    ));
    let axis = Stroke {
        color: AXIS_GREY,
        width: 1.0,
        dash: None,
    };
    svg.frame(x, top, 22.0, bottom - top, &axis);
    let map = AxisMap {
        log: false,
        lo: zlo,
        hi: zhi,
        p0: bottom,
        p1: top,
    };
    for v in ticks {
        let y = map.px(*v);
        svg.line((x + 22.0, y), (x + 28.0, y), &axis);
        svg.text(
            x + 31.0,
            y + 0.36 * TICK_PX,
            &format_tick(*v),
            TICK_PX,
            Anchor::Start,
            BLACK,
            None,
            Some("ztick"),
        );
    }
    let lx = x + 31.0 + widest_label(ticks) + 12.0 + ASCENT * LABEL_PX;
    svg.text(
        lx,
        0.5 * (top + bottom),
        label,
        LABEL_PX,
        Anchor::Middle,
        BLACK,
        Some(90.0),
        Some("zlabel"),
    );
    if missing {
        svg.rect(x, f.top + f.height - 22.0, 22.0, 22.0, MISSING, "");
        svg.text(
            x + 28.0,
            f.top + f.height - 11.0 + 0.36 * TICK_PX,
            "no value",
            TICK_PX,
            Anchor::Start,
            BLACK,
            None,
            None,
        );
    }
}

// ---------------------------------------------------------------------------------------
// Line plot.

impl LinePlot {
    /// Width and height of the figure, px.
    pub const SIZE: (f64, f64) = (900.0, 560.0);

    fn stroke(&self, i: usize) -> Stroke {
        let s = &self.series[i];
        Stroke {
            color: s.color.unwrap_or(SERIES_COLORS[i % SERIES_COLORS.len()]),
            width: 2.0,
            dash: s.style.dash(2.0),
        }
    }

    fn limits(&self, axis: &Axis, pick: impl Fn(&(f64, f64)) -> f64) -> Result<(f64, f64)> {
        let log = axis.scale == Scale::Log;
        if let Some((a, b)) = axis.range {
            if !(a.is_finite() && b.is_finite() && b > a) || (log && a <= 0.0) {
                return Err(argument(format!(
                    "line plot \"{}\": range ({a}, {b}) of \"{}\" is not an interval{}",
                    self.title,
                    axis.label,
                    if log { " of positive values" } else { "" }
                )));
            }
            return Ok((a, b));
        }
        let vals = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(&pick))
            .filter(|v| !log || *v > 0.0);
        Ok(match range_of(vals) {
            Some(r) => padded(r, 0.04, log),
            None if log => (1.0, 10.0),
            None => (0.0, 1.0),
        })
    }

    /// The SVG document.
    pub fn svg(&self) -> Result<String> {
        let (w, h) = Self::SIZE;
        let (xl, yl) = (self.x.scale == Scale::Log, self.y.scale == Scale::Log);
        let (x0, x1) = self.limits(&self.x, |p| p.0)?;
        let (y0, y1) = self.limits(&self.y, |p| p.1)?;
        let mut svg = Svg::new(w, h);
        let mut top = draw_title(&mut svg, &self.title, w);
        // One series needs no legend: the title and the y label name it.
        let legend: Vec<LegendEntry> = (0..self.series.len())
            .filter(|_| self.series.len() > 1)
            .map(|i| LegendEntry {
                label: self.series[i].label.clone(),
                stroke: self.stroke(i),
                marker: self.series[i].markers,
                dark: false,
            })
            .collect();
        top += draw_legend(&mut svg, &legend, 20.0, top - 4.0, w - 40.0) + 2.0;
        let height = h - top - 8.0 - BOTTOM_MARGIN;
        let yticks = choose_ticks(yl, y0, y1, height, false);
        let left = left_margin(widest_label(&yticks));
        let width = w - left - 30.0;
        let frame = Frame::new(
            (left, top + 8.0, width, height),
            (xl, x0, x1),
            (yl, y0, y1),
            yticks,
        );
        draw_axes(&mut svg, &frame, &self.x.label, &self.y.label, true);
        open_clip(&mut svg, &frame, "plot");
        for (i, s) in self.series.iter().enumerate() {
            let st = self.stroke(i);
            if s.style != LineStyle::None {
                for run in pixel_runs(&s.points, &frame) {
                    draw_curve(&mut svg, &run, &st);
                }
            }
            if s.markers && s.points.len() <= 2000 {
                let ok = |m: &AxisMap, v: f64| v.is_finite() && (!m.log || v > 0.0);
                for &(x, y) in &s.points {
                    if ok(&frame.x, x) && ok(&frame.y, y) {
                        svg.circle((frame.x.px(x), frame.y.px(y)), 3.5, st.color);
                    }
                }
            }
        }
        svg.close_group();
        Ok(svg.finish())
    }

    /// The SVG and its PNG.
    pub fn render(&self) -> Result<Rendered> {
        Rendered::of_svg(self.svg()?)
    }
}

#[cfg(test)]
mod band_tests {
    use super::*;

    /// A curve with `per_col` samples per pixel column over 800 columns.
    fn curve(per_col: usize, y: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
        let n = 800 * per_col;
        (0..n)
            .map(|i| {
                let x = 10.0 + i as f64 / per_col as f64;
                (x, y(x))
            })
            .collect()
    }

    /// A smooth curve stays a polyline however steep it is (300 px per 10 columns): its
    /// extremes within a column are its end points, except at a turning point.
    #[test]
    fn smooth_steep_curves_are_not_bands() {
        let run = decimate_columns(&curve(20, |x| 300.0 + 300.0 * (x / 10.0).sin()));
        assert!(column_band(&run).is_none());
    }

    /// A dense oscillation (~3 cycles per column, 200 px) is a band; every point of the run
    /// lies inside its column's extent, and the band spans the run's first to last x.
    #[test]
    fn dense_oscillations_are_bands_that_hold_every_point() {
        let pts = curve(30, |x| {
            300.0 + 100.0 * (x * 20.0).sin() + 50.0 * (x / 40.0).sin()
        });
        let run = decimate_columns(&pts);
        let (upper, lower) = column_band(&run).expect("a band");
        assert_eq!(upper.len(), lower.len());
        assert_eq!(upper.first().unwrap().0, run.first().unwrap().0);
        assert_eq!(upper.last().unwrap().0, run.last().unwrap().0);
        for &(x, y) in &pts {
            // The band's flat top and bottom of the column holding x.
            let col = x.floor();
            let top = upper.iter().find(|p| p.0.floor() == col).unwrap().1;
            let bottom = lower.iter().find(|p| p.0.floor() == col).unwrap().1;
            assert!(
                top <= y && y <= bottom,
                "({x}, {y}) outside [{top}, {bottom}]"
            );
        }
        // Drawn as a filled path when solid, as a polyline when dashed.
        let solid = Stroke {
            color: BLACK,
            width: 2.0,
            dash: None,
        };
        let mut svg = Svg::new(900.0, 600.0);
        draw_curve(&mut svg, &run, &solid);
        let text = svg.finish();
        assert!(text.contains("<path d=\"M") && !text.contains("<polyline"));
        let mut svg = Svg::new(900.0, 600.0);
        draw_curve(
            &mut svg,
            &run,
            &Stroke {
                dash: Some((10.0, 6.0)),
                ..solid
            },
        );
        assert!(svg.finish().contains("<polyline"));
    }
}
