//! N-body secular frequencies: at small e and i the filtered N-body orbits must precess at
//! the Laplace-Lagrange eigenfrequencies (with GR), the limit in which LL2 is exact.

mod common;
use common::*;

use milank::analysis::spectrum::frequency_analysis;
use milank::analysis::spectrum::Complex64;
use milank::orbit::ll2::LaplaceLagrange;

/// Kepler-62 A with e and sin(i/2) scaled by 0.1 and GR on every planet.
fn small_kepler62() -> (milank::case::Case, milank::system::System) {
    let mut case = common::case("kepler62_A.toml");
    for b in &mut case.system.bodies {
        b.gr = true;
        b.spin = None;
        let el = &mut b.elements;
        let s = (0.5 * el.inc).sin() * 0.1;
        el.e *= 0.1;
        el.inc = 2.0 * s.asin();
    }
    case.run.model = milank::simulate::Model::Nbody;
    let sys = case.prepare().unwrap();
    (case, sys)
}

/// The leading NAFF lines of each body's k + i h and q + i p in the filtered N-body history
/// (dt = P_b/10: the map's frequency error is far below 1e-4 there).
/// Per body: the leading lines of k + i h and of q + i p, arcsec/yr.
type Lines = Vec<(Vec<f64>, Vec<f64>)>;

fn nbody_lines(years: f64) -> (Lines, LaplaceLagrange, f64) {
    let (mut case, sys) = small_kepler62();
    case.run.years = years;
    case.run.output_years = years / 10.0;
    let p_b_days = 2.0 * std::f64::consts::PI
        / milank::orbit::ll2::mean_motion_rad_yr(
            0.69,
            sys.bodies[0].mass_msun,
            sys.bodies[0].elements.a_au,
        )
        * 365.25;
    case.run.nbody.dt_days = Some(p_b_days / 10.0);
    let (_, out) = common::nbody_run(&case, &sys);
    let ll = LaplaceLagrange::from_system(&sys).unwrap();
    let mut lines = Vec::new();
    for j in 0..sys.bodies.len() {
        let nodes: Vec<_> = out
            .history
            .nodes(j)
            .into_iter()
            .filter(|(t, _)| *t >= 0.0 && *t <= years)
            .collect();
        let dt = nodes[1].0 - nodes[0].0;
        let z: Vec<Complex64> = nodes
            .iter()
            .map(|(_, x)| Complex64::new(x[2], x[1]))
            .collect();
        let v: Vec<Complex64> = nodes
            .iter()
            .map(|(_, x)| Complex64::new(x[4], x[3]))
            .collect();
        let f = |x: &[Complex64]| -> Vec<f64> {
            frequency_analysis(x, dt, 5)
                .unwrap()
                .iter()
                .map(|p| p.freq_arcsec_yr)
                .collect()
        };
        lines.push((f(&z), f(&v)));
    }
    (lines, ll, out.diagnostics.energy_rel_error_max)
}

/// Mode i is dominated by body i: its N-body frequency is the line of body i's series nearest
/// the LL2 value, if that line lies within the window (2 resolution widths 2 pi/T plus 3%).
/// Checked when the run spans >= 3 periods of the mode and the mode is at least three
/// resolution widths (3 x 2 pi/T) from every other LL2 mode of its kind, so that the Hann
/// window separates the lines. Planets c and d (bodies 1, 2) are left out:
/// they sit 2.1% from the 3:2 mean-motion resonance (the case's validity warning), whose
/// first-order terms act on the apses and nodes like 1/e (not e): at e/10 they dominate c's
/// precession (N-body 6554"/yr for c's k + i h against LL2's 4932) and shift d's by +1.1%
/// (81.57 vs 80.66"/yr over 25 periods), which no secular theory contains.
fn check(years: f64, min_checked: usize) {
    let (lines, ll, de) = nbody_lines(years);
    let g = ll.g_arcsec_yr();
    let s = ll.s_arcsec_yr();
    let resolution = 2.0 * 1_296_000.0 / years;
    let mut checked = 0;
    for (i, (lg, ls)) in lines.iter().enumerate() {
        for (ll_f, found, kind) in [(g[i], lg, "g"), (s[i], ls, "s")] {
            let periods = ll_f.abs() * years / 1_296_000.0;
            let (_, f) = nearest(found, ll_f);
            let in_window = (f - ll_f).abs() < resolution + 0.03 * ll_f.abs();
            eprintln!(
                "mode {} {kind}: LL2 {ll_f:.4}, N-body {f:.4} ({:+.3}%), {periods:.1} periods, window {in_window}",
                i + 1,
                100.0 * (f - ll_f) / ll_f.abs().max(1e-300)
            );
            let table = if kind == "g" { &g } else { &s };
            let separated = table
                .iter()
                .enumerate()
                .all(|(k, o)| k == i || (o - ll_f).abs() > 1.5 * resolution);
            if i == 1 || i == 2 || periods < 3.0 || ll_f.abs() < 1.0 || !separated {
                continue;
            }
            assert!(
                in_window,
                "mode {} {kind}: no N-body line near {ll_f}",
                i + 1
            );
            assert!(rel(f, ll_f) < 0.01, "mode {} {kind}: {f} vs {ll_f}", i + 1);
            checked += 1;
        }
    }
    assert!(checked >= min_checked, "too few resolved modes ({checked})");
    // dt = P_b/10 costs accuracy in energy (3e-8 here, 5e-10 at P_b/20), not in frequency.
    assert!(de < 1e-7, "energy error {de}");
}

#[test]
fn kepler62_small_e_i_fast_modes_match_ll2_within_1_percent() {
    // 3e4 yr (~20 s): resolves b's modes g1 = 659 and s1 = -681"/yr.
    check(3.0e4, 2);
}

#[test]
#[ignore = "validation suite (validation/validate.sh): ~4 min"]
fn kepler62_small_e_i_all_modes_match_ll2_within_1_percent() {
    // 4e5 yr: every mode of b, e, f (the slowest, g5 ~ 17"/yr, has 5 periods).
    check(4.0e5, 6);
}
