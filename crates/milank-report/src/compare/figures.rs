//! The figures of a comparison: `<body>_obliquity.svg`, `<body>_orbit.svg`,
//! `<body>_spectra.svg` (seed paper Figs. 8 and 12 for the spectra).

use super::Figure;
use milank::analysis::compare::{qp, zeta_xi, Comparison, ARCSEC_PER_CYCLE, MODELS};
use milank::analysis::spectrum::Complex64;
use milank::analysis::spectrum::padded_periodogram;
use milank::constants::{ARCSEC_PER_RAD, DEG_PER_RAD};
use milank::error::Result;
use crate::{Curve, Panel, VLine};
use milank::simulate::Model;

/// `n` in subscript digits (s₁₂ for mode 12).
fn subscript(n: usize) -> String {
    n.to_string()
        .chars()
        .map(|c| char::from_u32(0x2080 + c.to_digit(10).unwrap_or(0)).unwrap_or(c))
        .collect()
}

/// The figures of a comparison (SVG): obliquity, orbit and spectra of every spin body.
pub fn figures(cmp: &Comparison) -> Result<Vec<Figure>> {
    let (ll, n) = (&cmp.ll, cmp.n_common);
    let mut figs = Vec::new();
    let dir = cmp.years.signum();
    let spin_bodies: Vec<usize> = (0..cmp.bodies.len())
        .filter(|&j| cmp.runs.iter().all(|r| r.bodies[j].spin.is_some()))
        .collect();
    let orbit_bodies = if spin_bodies.is_empty() {
        vec![cmp.bodies.len() - 1]
    } else {
        spin_bodies.clone()
    };
    let curve = |m: usize, pts: Vec<(f64, f64)>| Curve {
        label: MODELS[m].label().to_string(),
        model: MODELS[m],
        points: pts,
    };
    let labels = |panels: &[Panel]| -> Vec<String> {
        panels
            .iter()
            .flat_map(|p| p.curves.iter().map(|c| c.label.clone()))
            .collect()
    };
    for &j in &spin_bodies {
        let name = &cmp.bodies[j];
        let curves: Vec<Curve> = (0..3)
            .map(|m| {
                let sp = cmp.runs[m].bodies[j]
                    .spin
                    .as_ref()
                    .map(|v| &v[..n.min(v.len())]);
                curve(
                    m,
                    sp.unwrap_or(&[])
                        .iter()
                        .map(|s| (s.t_yr / 1e3, s.obliquity_rad * DEG_PER_RAD))
                        .collect(),
                )
            })
            .collect();
        let panels = vec![Panel {
            x_label: "time (kyr)".into(),
            y_label: "obliquity ε (°)".into(),
            curves,
            vlines: Vec::new(),
            x_range: None,
        }];
        let svg = crate::render(
            &format!("{}: obliquity of {name}", cmp.case_name),
            &panels,
            1100,
            520,
        )?;
        figs.push(Figure {
            file: format!("{name}_obliquity.svg"),
            caption: format!(
                "Obliquity of {name} under the three orbit models (N-body black, RD4 blue, LL2 orange dashed), same spin solver and initial conditions."
            ),
            series: labels(&panels),
            svg,
        });
    }
    for &j in &orbit_bodies {
        let name = &cmp.bodies[j];
        let mut panels = Vec::new();
        for (what, unit, f) in [
            ("eccentricity e", "", 0usize),
            ("inclination i", " (°)", 1usize),
        ] {
            let curves = (0..3)
                .map(|m| {
                    curve(
                        m,
                        cmp.runs[m].bodies[j].orbit[..n]
                            .iter()
                            .map(|r| {
                                let (e, i, _, _) = r.elements();
                                (r.t_yr / 1e3, if f == 0 { e } else { i * DEG_PER_RAD })
                            })
                            .collect(),
                    )
                })
                .collect();
            panels.push(Panel {
                x_label: "time (kyr)".into(),
                y_label: format!("{what} of {name}{unit}"),
                curves,
                vlines: Vec::new(),
                x_range: None,
            });
        }
        let svg = crate::render(
            &format!("{}: orbit of {name} (invariable plane)", cmp.case_name),
            &panels,
            1100,
            420,
        )?;
        figs.push(Figure {
            file: format!("{name}_orbit.svg"),
            caption: format!(
                "Eccentricity and inclination of {name} (N-body: filtered mean elements) under the three models."
            ),
            series: labels(&panels),
            svg,
        });
    }
    for &j in &spin_bodies {
        let name = &cmp.bodies[j];
        let s_ll: Vec<f64> = ll
            .inc
            .freq_rad_yr
            .iter()
            .map(|w| w * ARCSEC_PER_RAD)
            .collect();
        let amp: Vec<f64> = (0..s_ll.len())
            .map(|i| ll.inc_amplitude_rad(j, i).abs())
            .collect();
        let amax = amp.iter().copied().fold(0.0, f64::max);
        let nb_row = cmp
            .obliquity
            .iter()
            .find(|r| r.body == *name && r.model == Model::Nbody);
        let (rlo, rhi) = nb_row
            .map(|r| {
                (
                    r.precession_rate_min_arcsec_yr,
                    r.precession_rate_max_arcsec_yr,
                )
            })
            .unwrap_or((f64::NAN, f64::NAN));
        // x range: the inclination modes that move this body (>= 1% of its largest amplitude)
        // and the precession rates, with margin.
        let mut xmax = s_ll
            .iter()
            .zip(&amp)
            .filter(|(_, a)| **a >= 0.01 * amax)
            .map(|(s, _)| s.abs())
            .fold(0.0, f64::max);
        for r in cmp.obliquity.iter().filter(|r| r.body == *name) {
            xmax = xmax.max(r.precession_rate_max_arcsec_yr.abs());
        }
        let nyquist = ARCSEC_PER_CYCLE / (2.0 * cmp.output_years);
        let xmax = if xmax > 0.0 {
            (1.8 * xmax).min(nyquist)
        } else {
            nyquist
        };
        let xr = (-0.1 * xmax, xmax);
        let mut vlines: Vec<VLine> = s_ll
            .iter()
            .enumerate()
            .filter(|(i, s)| s.abs() > 0.0 && amp[*i] >= 0.01 * amax)
            .map(|(i, s)| VLine {
                x: -s,
                label: format!("−s{}", subscript(i + 1)),
                dotted: false,
            })
            .collect();
        for (r, l) in [(rlo, "R(ε max)"), (rhi, "R(ε min)")] {
            if r.is_finite() {
                vlines.push(VLine {
                    x: r,
                    label: l.to_string(),
                    dotted: true,
                });
            }
        }
        // R(ε) = α cos ε + ...: the larger rate belongs to the smaller obliquity.
        let inc_curves = (0..3)
            .map(|m| {
                let z: Vec<Complex64> = cmp.runs[m].bodies[j].orbit[..n].iter().map(qp).collect();
                let pts = padded_periodogram(&z, cmp.output_years, dir)
                    .into_iter()
                    .map(|(f, p)| (-f, p))
                    .collect();
                curve(m, pts)
            })
            .collect();
        let obl_curves = (0..3)
            .map(|m| {
                let sp = cmp.runs[m].bodies[j]
                    .spin
                    .as_ref()
                    .map(|v| &v[..n.min(v.len())]);
                let z: Vec<Complex64> = sp.unwrap_or(&[]).iter().map(zeta_xi).collect();
                curve(m, padded_periodogram(&z, cmp.output_years, dir))
            })
            .collect();
        let panels = vec![
            Panel {
                x_label: "−(frequency of q + ip) (″/yr)".into(),
                y_label: "log₁₀ power, inclination".into(),
                curves: inc_curves,
                vlines: vlines.clone(),
                x_range: Some(xr),
            },
            Panel {
                x_label: "frequency of ζ + iξ (″/yr)".into(),
                y_label: "log₁₀ power, obliquity".into(),
                curves: obl_curves,
                vlines,
                x_range: Some(xr),
            },
        ];
        let svg = crate::render(
            &format!("{}: spectra of {name}", cmp.case_name),
            &panels,
            1100,
            440,
        )?;
        figs.push(Figure {
            file: format!("{name}_spectra.svg"),
            caption: format!(
                "Hann-window power spectra of {name}'s inclination variables q + i p (top; frequency axis negated, as in the seed paper's Figs. 8 and 12, so that a resonance R(eps) ~ -s_i lines up) and obliquity variables zeta + i xi (bottom). Dashed: LL2 eigenfrequencies -s_i of the modes that move {name} (amplitude >= 1% of its largest); dotted: N-body's natural precession rate R(eps) at the obliquity maximum and minimum."
            ),
            series: labels(&panels),
            svg,
        });
    }
    Ok(figs)
}
