//! The figure of an obliquity-amplitude map (`milank map`): the amplitude as coloured cells
//! over rotation period (log axis) and initial obliquity, with the Cassini state 2 (solid)
//! and state 4 (dashed) curves of each main inclination mode in white, on the side of the
//! map's (psi + Omega)_0 (|theta| of the states with that sign), as the seed paper's
//! Figs. 5, 6 and 10. Colour scale: a perceptually ordered ramp (dark blue = 0 to yellow =
//! the map's largest amplitude), with its bar and numbers at the right.

use plotters::prelude::*;

use super::{plot_err, FONT};
use crate::analysis::obliquity_map::ObliquityMap;
use crate::error::Result;

/// Anchors of the colour ramp (close to matplotlib's viridis), from 0 to 1.
const RAMP: [(u8, u8, u8); 5] = [
    (68, 1, 84),
    (59, 82, 139),
    (33, 145, 140),
    (94, 201, 98),
    (253, 231, 37),
];

/// Colour of a value in [0, 1] (clamped) on the ramp.
pub fn ramp(v: f64) -> RGBColor {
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
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Cell edges of a grid: midpoints between the values (geometric for `log`), extended by half
/// a step at both ends.
fn edges(v: &[f64], log: bool) -> Vec<f64> {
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

/// The map as an SVG document.
pub fn render_map(map: &ObliquityMap) -> Result<String> {
    let title = format!(
        "{}: obliquity amplitude ({}, {:.3e} yr, (psi + Omega)0 = {} deg)",
        map.body,
        map.model.as_str(),
        map.years,
        map.grid.psi_plus_longa_deg
    );
    let periods = &map.grid.rot_periods_days;
    let obl = &map.grid.obliquities_deg;
    let (pe, oe) = (edges(periods, true), edges(obl, false));
    let amax = map
        .cells
        .iter()
        .map(|c| c.amplitude_deg)
        .fold(0.0f64, f64::max)
        .max(1e-12);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 620)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(&title, e))?;
        let (plot, bar) = root.split_horizontally(800);
        // A linear axis in ln P (labelled with P), so that the ticks are spread evenly.
        let pe: Vec<f64> = pe.iter().map(|p| p.ln()).collect();
        let x_range = pe[0]..pe[pe.len() - 1];
        let mut chart = ChartBuilder::on(&plot)
            .caption(&title, (FONT, 18))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(55)
            .build_cartesian_2d(x_range, oe[0]..oe[oe.len() - 1])
            .map_err(|e| plot_err(&title, e))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(10)
            .x_label_formatter(&|x| format!("{:.2}", x.exp()))
            .x_desc("rotation period (days)")
            .y_desc("initial obliquity (deg)")
            .label_style((FONT, 14))
            .draw()
            .map_err(|e| plot_err(&title, e))?;
        for (io, _) in obl.iter().enumerate() {
            for (ip, _) in periods.iter().enumerate() {
                let c = map.cell(ip, io);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(pe[ip], oe[io]), (pe[ip + 1], oe[io + 1])],
                        ramp(c.amplitude_deg / amax).filled(),
                    )))
                    .map_err(|e| plot_err(&title, e))?;
            }
        }
        // Cassini obliquities are signed (positive toward the mode's pole, psi + Omega = 0;
        // negative on the far side, psi + Omega = 180 deg): draw the states on the side of
        // the map's (psi + Omega)_0, at |theta|.
        let side = if map.grid.psi_plus_longa_deg.to_radians().cos() >= 0.0 {
            1.0
        } else {
            -1.0
        };
        for curve in &map.cassini {
            // Contiguous runs where the state exists on this side.
            let mut run: Vec<(f64, f64)> = Vec::new();
            let mut runs = Vec::new();
            for (p, t) in periods.iter().zip(&curve.theta_deg) {
                match t {
                    Some(t) if t * side > 0.0 && (oe[0]..=oe[oe.len() - 1]).contains(&t.abs()) => {
                        run.push((p.ln(), t.abs()))
                    }
                    _ => {
                        if run.len() > 1 {
                            runs.push(std::mem::take(&mut run));
                        }
                        run.clear();
                    }
                }
            }
            if run.len() > 1 {
                runs.push(run);
            }
            for r in runs {
                let style = WHITE.stroke_width(2);
                if curve.state == 2 {
                    chart
                        .draw_series(LineSeries::new(r, style))
                        .map_err(|e| plot_err(&title, e))?;
                } else {
                    chart
                        .draw_series(DashedLineSeries::new(r, 6, 4, style))
                        .map_err(|e| plot_err(&title, e))?;
                }
            }
        }
        // Colour bar.
        let n = 64;
        let (_, h) = bar.dim_in_pixel();
        let (top, bottom) = (60i32, h as i32 - 60);
        for k in 0..n {
            let y0 = bottom - (bottom - top) * k / n;
            let y1 = bottom - (bottom - top) * (k + 1) / n;
            bar.draw(&Rectangle::new(
                [(10, y1), (35, y0)],
                ramp((k as f64 + 0.5) / n as f64).filled(),
            ))
            .map_err(|e| plot_err(&title, e))?;
        }
        for (frac, y) in [(0.0, bottom), (0.5, (top + bottom) / 2), (1.0, top)] {
            bar.draw(&Text::new(
                format!("{:.2}", frac * amax),
                (40, y - 7),
                (FONT, 13).into_font().color(&BLACK),
            ))
            .map_err(|e| plot_err(&title, e))?;
        }
        bar.draw(&Text::new(
            "deg".to_string(),
            (10, top - 25),
            (FONT, 13).into_font().color(&BLACK),
        ))
        .map_err(|e| plot_err(&title, e))?;
        root.present().map_err(|e| plot_err(&title, e))?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_ends_and_edges() {
        assert_eq!(ramp(0.0), RGBColor(68, 1, 84));
        assert_eq!(ramp(1.0), RGBColor(253, 231, 37));
        assert_eq!(ramp(f64::NAN), ramp(0.0));
        let e = edges(&[1.0, 4.0, 16.0], true);
        assert!((e[1] - 2.0).abs() < 1e-12 && (e[2] - 8.0).abs() < 1e-12);
        assert!((e[0] - 0.5).abs() < 1e-12 && (e[3] - 32.0).abs() < 1e-12);
        let e = edges(&[0.0, 10.0], false);
        assert_eq!(e, vec![-5.0, 5.0, 15.0]);
    }
}
