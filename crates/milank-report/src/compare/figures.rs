//! The figures of a comparison: `<body>_obliquity.svg`, `<body>_orbit.svg`,
//! `<body>_spectra.svg` (seed paper Figs. 8 and 12 for the spectra).

use super::Figure;
use crate::{Curve, Panel, VLine};
use milank::analysis::compare::{qp, zeta_xi, Comparison, ARCSEC_PER_CYCLE, MODELS};
use milank::analysis::spectrum::padded_periodogram;
use milank::analysis::spectrum::Complex64;
use milank::constants::{ARCSEC_PER_RAD, DEG_PER_RAD};
use milank::error::Result;
use milank::simulate::Model;

/// `n` in subscript digits (s₁₂ for mode 12).
fn subscript(n: usize) -> String {
    n.to_string()
        .chars()
        .map(|c| char::from_u32(0x2080 + c.to_digit(10).unwrap_or(0)).unwrap_or(c))
        .collect()
}

/// The figures of a comparison (SVG): obliquity, orbit and spectra of every spin body (the
/// orbit of the outermost body when none has a spin).
pub fn figures(cmp: &Comparison) -> Result<Vec<Figure>> {
    let spin_bodies: Vec<usize> = (0..cmp.bodies.len())
        .filter(|&j| cmp.runs.iter().all(|r| r.bodies[j].spin.is_some()))
        .collect();
    let orbit_bodies = if spin_bodies.is_empty() {
        vec![cmp.bodies.len() - 1]
    } else {
        spin_bodies.clone()
    };
    let mut figs = Vec::new();
    for &j in &spin_bodies {
        figs.push(obliquity_figure(cmp, j)?);
    }
    for &j in &orbit_bodies {
        figs.push(orbit_figure(cmp, j)?);
    }
    for &j in &spin_bodies {
        figs.push(spectra_figure(cmp, j)?);
    }
    Ok(figs)
}

/// The curve of model `m` (index in [`MODELS`]).
fn curve(m: usize, points: Vec<(f64, f64)>) -> Curve {
    Curve {
        label: MODELS[m].label().to_string(),
        model: MODELS[m],
        points,
    }
}

/// The labels of every curve of `panels`, in order.
fn labels(panels: &[Panel]) -> Vec<String> {
    panels
        .iter()
        .flat_map(|p| p.curves.iter().map(|c| c.label.clone()))
        .collect()
}

/// Body `j`'s spin samples of model `m` over the common rows.
fn spin_rows(cmp: &Comparison, m: usize, j: usize) -> &[milank::spin::SpinSample] {
    let sp = cmp.runs[m].bodies[j].spin.as_ref();
    sp.map(|v| &v[..cmp.n_common.min(v.len())]).unwrap_or(&[])
}

/// `<body>_obliquity.svg`: the obliquity under the three models.
fn obliquity_figure(cmp: &Comparison, j: usize) -> Result<Figure> {
    let name = &cmp.bodies[j];
    let curves: Vec<Curve> = (0..3)
        .map(|m| {
            let pts = spin_rows(cmp, m, j)
                .iter()
                .map(|s| (s.t_yr / 1e3, s.obliquity_rad * DEG_PER_RAD))
                .collect();
            curve(m, pts)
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
    Ok(Figure {
        file: format!("{name}_obliquity.svg"),
        caption: format!(
            "Obliquity of {name} under the three orbit models (N-body black, RD4 blue, LL2 orange dashed), same spin solver and initial conditions."
        ),
        series: labels(&panels),
        svg,
    })
}

/// `<body>_orbit.svg`: eccentricity and inclination under the three models.
fn orbit_figure(cmp: &Comparison, j: usize) -> Result<Figure> {
    let (name, n) = (&cmp.bodies[j], cmp.n_common);
    let mut panels = Vec::new();
    for (what, unit, f) in [
        ("eccentricity e", "", 0usize),
        ("inclination i", " (°)", 1usize),
    ] {
        let curves = (0..3)
            .map(|m| {
                let pts = cmp.runs[m].bodies[j].orbit[..n]
                    .iter()
                    .map(|r| {
                        let (e, i, _, _) = r.elements();
                        (r.t_yr / 1e3, if f == 0 { e } else { i * DEG_PER_RAD })
                    })
                    .collect();
                curve(m, pts)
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
    Ok(Figure {
        file: format!("{name}_orbit.svg"),
        caption: format!(
            "Eccentricity and inclination of {name} (N-body: filtered mean elements) under the three models."
        ),
        series: labels(&panels),
        svg,
    })
}

/// The marks of body `j`'s spectra: LL2's -s_i of the modes that move it (>= 1% of its
/// largest amplitude), N-body's precession rates at the obliquity's extremes, and the x
/// range that holds them (with margin, at most the Nyquist frequency).
fn spectra_marks(cmp: &Comparison, j: usize) -> (Vec<VLine>, (f64, f64)) {
    let (ll, name) = (&cmp.ll, &cmp.bodies[j]);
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
    let (rlo, rhi) = cmp
        .obliquity
        .iter()
        .find(|r| r.body == *name && r.model == Model::Nbody)
        .map(|r| {
            (
                r.precession_rate_min_arcsec_yr,
                r.precession_rate_max_arcsec_yr,
            )
        })
        .unwrap_or((f64::NAN, f64::NAN));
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
    // R(ε) = α cos ε + ...: the larger rate belongs to the smaller obliquity.
    for (r, l) in [(rlo, "R(ε max)"), (rhi, "R(ε min)")] {
        if r.is_finite() {
            vlines.push(VLine {
                x: r,
                label: l.to_string(),
                dotted: true,
            });
        }
    }
    (vlines, (-0.1 * xmax, xmax))
}

/// `<body>_spectra.svg`: the power spectra of q + i p and zeta + i xi under the three
/// models (seed paper Figs. 8 and 12).
fn spectra_figure(cmp: &Comparison, j: usize) -> Result<Figure> {
    let (name, n, dir) = (&cmp.bodies[j], cmp.n_common, cmp.years.signum());
    let (vlines, xr) = spectra_marks(cmp, j);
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
            let z: Vec<Complex64> = spin_rows(cmp, m, j).iter().map(zeta_xi).collect();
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
    Ok(Figure {
        file: format!("{name}_spectra.svg"),
        caption: format!(
            "Hann-window power spectra of {name}'s inclination variables q + i p (top; frequency axis negated, as in the seed paper's Figs. 8 and 12, so that a resonance R(eps) ~ -s_i lines up) and obliquity variables zeta + i xi (bottom). Dashed: LL2 eigenfrequencies -s_i of the modes that move {name} (amplitude >= 1% of its largest); dotted: N-body's natural precession rate R(eps) at the obliquity maximum and minimum."
        ),
        series: labels(&panels),
        svg,
    })
}
