//! The 4th-order secular model (RD4): invariants, tolerance convergence, agreement with
//! LL2 in the small-e, small-i limit.

mod common;
use common::*;

use milank::constants::G_AU3_MSUN_YR2;
use milank::elements::from_hkpq;
use milank::orbit::rd4::Rd4History;
use milank::system::System;

/// Total orbital angular momentum (z component, invariable frame) and the angular momentum
/// deficit: L_z = sum Lambda_j sqrt(1 - e^2) cos i, AMD = sum Lambda_j (1 - sqrt(1-e^2) cos i),
/// Lambda_j = m_j sqrt(G (M* + m_j) a_j) (Laskar 1997).
fn lz_amd(sys: &System, y: &[f64]) -> (f64, f64) {
    let mut lz = 0.0;
    let mut amd = 0.0;
    for (j, b) in sys.bodies.iter().enumerate() {
        let lam = b.mass_msun
            * (G_AU3_MSUN_YR2 * (sys.star_mass_msun + b.mass_msun) * b.elements.a_au).sqrt();
        let (e, inc, _, _) = from_hkpq([y[4 * j], y[4 * j + 1], y[4 * j + 2], y[4 * j + 3]]);
        let g = lam * (1.0 - e * e).sqrt() * inc.cos();
        lz += g;
        amd += lam - g;
    }
    (lz, amd)
}

fn run(sys: &System, years: f64, step: f64, tol: f64) -> Vec<(f64, Vec<f64>)> {
    run_counting(sys, years, step, tol).0
}

/// Largest relative-to-scale difference between two runs' states.
fn max_diff(a: &[(f64, Vec<f64>)], b: &[(f64, Vec<f64>)]) -> f64 {
    a.iter()
        .zip(b)
        .map(|((_, x), (_, y))| {
            x.iter()
                .zip(y)
                .map(|(u, v)| (u - v).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

fn run_counting(sys: &System, years: f64, step: f64, tol: f64) -> (Vec<(f64, Vec<f64>)>, u64) {
    let mut h = Rd4History::from_system(sys, years, tol).unwrap();
    let n = (years / step).round() as usize;
    h.record_at((0..=n).map(|i| i as f64 * step).collect());
    h.run_to_end().unwrap();
    let steps = h.stats().0;
    (h.take_recorded(), steps)
}

#[test]
fn angular_momentum_and_amd_drift_within_the_integrator_bound() {
    // The bound the truncated theory allows. Along Lagrange's equations 5-8,
    // d/dt [Lambda sqrt(1-e^2) (1 - 2 (p^2+q^2))] = -m [(h dR/dk - k dR/dh) + (p dR/dq - q dR/dp)]
    // (Lambda / (n a^2) = m), and 1 - 2 (p^2 + q^2) = cos i. Summed over a pair, with
    // m R = m' R' = G m m'/a' R_D, the bracket is the generator of a common rotation of all
    // longitudes applied to R_D, which vanishes term by term (each D0.x is invariant under
    // varpi, Omega -> varpi + c, Omega + c: d'Alembert). So the truncated system conserves
    // L_z = sum Lambda sqrt(1-e^2) cos i, hence AMD = sum Lambda - L_z, EXACTLY: whatever
    // drift remains is the integrator's, bounded by the accumulated local error,
    // |dAMD| <= N_steps * tol * max_j Lambda_j (a generous form: each step may move any
    // Lambda_j sqrt(1-e^2) cos i by at most ~tol of its size).
    for (name, years) in [("kepler62_A.toml", 1.0e6), ("tsys.toml", 1.0e6)] {
        let sys = system(name);
        let tol = 1e-10;
        let (out, steps) = run_counting(&sys, years, 500.0, tol);
        let (lz0, amd0) = lz_amd(&sys, &out[0].1);
        let lam_max = sys
            .bodies
            .iter()
            .map(|b| {
                b.mass_msun
                    * (G_AU3_MSUN_YR2 * (sys.star_mass_msun + b.mass_msun) * b.elements.a_au).sqrt()
            })
            .fold(0.0, f64::max);
        let mut dlz: f64 = 0.0;
        let mut damd: f64 = 0.0;
        for (_, y) in &out {
            let (lz, amd) = lz_amd(&sys, y);
            dlz = dlz.max((lz - lz0).abs());
            damd = damd.max((amd - amd0).abs());
        }
        let bound = steps as f64 * tol * lam_max;
        eprintln!(
            "{name}: 1 Myr, {steps} steps: |dLz|/Lz = {:.2e}, |dAMD|/AMD = {:.2e}, bound/AMD = {:.2e}",
            dlz / lz0.abs(),
            damd / amd0,
            bound / amd0
        );
        assert!(dlz <= bound, "{name}: dLz {dlz:e} > bound {bound:e}");
        assert!(damd <= bound, "{name}: dAMD {damd:e} > bound {bound:e}");
        // The AMD itself moves between planets by orders of magnitude more than it drifts.
        assert!(damd < 1e-6 * amd0, "{name}: AMD drift {:.2e}", damd / amd0);
    }
}

#[test]
fn tolerance_convergence() {
    // Tightening the tolerance 10x must change the outputs by less than the looser run
    // promises: error-per-step control at relative tolerance tol accumulates at most about
    // N_steps * tol * max|y| over N_steps steps (the estimator bounds the 4th-order
    // solution's error while the 5th-order one is propagated; factor 5 for the RMS norm).
    // The change must also shrink ~10x when tightening again: convergence, not noise.
    for name in ["kepler62_A.toml", "tsys.toml"] {
        let sys = system(name);
        let (loose, n_loose) = run_counting(&sys, 2.0e5, 1000.0, 1e-9);
        let (tight, _) = run_counting(&sys, 2.0e5, 1000.0, 1e-10);
        let (tighter, _) = run_counting(&sys, 2.0e5, 1000.0, 1e-11);
        let scale = tight
            .iter()
            .flat_map(|(_, y)| y.iter().map(|v| v.abs()))
            .fold(0.0, f64::max);
        let d = max_diff(&loose, &tight);
        let d2 = max_diff(&tight, &tighter);
        let promise = 5.0 * n_loose as f64 * 1e-9 * scale;
        eprintln!("{name}: |y(1e-9)-y(1e-10)| = {d:.2e}, |y(1e-10)-y(1e-11)| = {d2:.2e}, promise {promise:.2e}");
        assert!(d < promise, "{name}: {d:e} >= {promise:e}");
        assert!(d2 < 0.3 * d, "{name}: {d2:e} !< 0.3 x {d:e}");
    }
}

#[test]
fn backward_run_returns_to_start() {
    let sys = system("tsys.toml");
    let fwd = run(&sys, 1.0e5, 1.0e5, 1e-11);
    let end = &fwd.last().unwrap().1;
    let model = milank::orbit::rd4::Rd4Model::from_system(&sys);
    let mut h = Rd4History::new(model, end, -1.0e5, 1e-11).unwrap();
    h.record_at(vec![-1.0e5]);
    h.run_to_end().unwrap();
    let back = h.take_recorded();
    let y0: Vec<f64> = sys.bodies.iter().flat_map(|b| b.elements.hkpq()).collect();
    let d = back[0]
        .1
        .iter()
        .zip(&y0)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(d < 1e-7, "{d:e}");
}

/// Dominant line of a complex series (NAFF), arcsec/yr.
fn dominant(x: &[milank::analysis::spectrum::Complex64], dt: f64) -> f64 {
    milank::analysis::spectrum::frequency_analysis(x, dt, 1).unwrap()[0].freq_arcsec_yr
}

/// For every body: the dominant frequency of k + ih and of q + ip in an RD4 run, and the
/// LL2 eigenfrequency nearest to it.
fn rd4_vs_ll2(sys: &System, years: f64, dt: f64) -> Vec<(String, f64, f64, f64, f64)> {
    use milank::analysis::spectrum::Complex64;
    let ll = milank::orbit::ll2::LaplaceLagrange::from_system(sys).unwrap();
    let g = ll.g_arcsec_yr();
    let s = ll.s_arcsec_yr();
    let out = run(sys, years, dt, 1e-11);
    let mut res = Vec::new();
    for (j, b) in sys.bodies.iter().enumerate() {
        let z: Vec<Complex64> = out
            .iter()
            .map(|(_, y)| Complex64::new(y[4 * j + 1], y[4 * j]))
            .collect();
        let w: Vec<Complex64> = out
            .iter()
            .map(|(_, y)| Complex64::new(y[4 * j + 3], y[4 * j + 2]))
            .collect();
        let fg = dominant(&z, dt);
        let fs = dominant(&w, dt);
        res.push((b.name.clone(), fg, nearest(&g, fg).1, fs, nearest(&s, fs).1));
    }
    res
}

#[test]
fn rd4_frequencies_converge_to_ll2_at_small_e_and_i() {
    // At e and i scaled down by 10 the 4th-order terms are 100x smaller relative to the
    // 2nd-order ones: the dominant frequencies of k + ih and q + ip must agree with the LL2
    // eigenfrequencies within 0.5% (the bar). At nominal e and i the shift is printed
    // (the 4th-order correction, up to a few % for Kepler-62's b-c-d, e ~ 0.1-0.2).
    let mut sys = system("kepler62_A.toml");
    let nominal = rd4_vs_ll2(&sys, 6.0e5, 20.0);
    for b in &mut sys.bodies {
        let el = &mut b.elements;
        let s = (0.5 * el.inc).sin() * 0.1;
        el.e *= 0.1;
        el.inc = 2.0 * s.asin();
    }
    let small = rd4_vs_ll2(&sys, 6.0e5, 20.0);
    for ((name, fg, g, fs, s), nom) in small.iter().zip(&nominal) {
        eprintln!(
            "{name}: k+ih {fg:.4} vs LL2 {g:.4} ({:+.3}%; nominal e,i: {:+.3}%)   q+ip {fs:.4} vs LL2 {s:.4} ({:+.3}%; nominal: {:+.3}%)",
            100.0 * (fg - g) / g,
            100.0 * (nom.1 - nom.2) / nom.2,
            100.0 * (fs - s) / s.abs().max(1e-300),
            100.0 * (nom.3 - nom.4) / nom.4.abs().max(1e-300),
        );
        assert!(rel(*fg, *g) < 5e-3, "{name}: g {fg} vs {g}");
        if s.abs() > 1.0 {
            assert!(rel(*fs, *s) < 5e-3, "{name}: s {fs} vs {s}");
        }
    }
}

#[test]
fn validity_warnings_name_near_resonances_and_large_e_i() {
    use milank::system::secular_validity_warnings;
    use milank::warning::{Concerns, Warning};
    // Kepler-62 c and d: P_d/P_c = (0.12/0.0929)^1.5 = 1.468, 2.1% from 3:2 (j = 2).
    let w = secular_validity_warnings(&system("kepler62_A.toml"));
    assert_eq!(w.len(), 1, "{w:?}");
    match &w[0] {
        Warning::NearMeanMotionResonance {
            inner,
            outer,
            period_ratio,
            j,
            offset,
        } => {
            assert_eq!((inner.as_str(), outer.as_str(), *j), ("c", "d", 2));
            assert!((period_ratio - 1.468).abs() < 1e-3, "{period_ratio}");
            assert!((offset - 0.0213).abs() < 1e-3, "{offset}");
        }
        other => panic!("expected a near-resonance warning, got {other:?}"),
    }
    assert_eq!(w[0].affects(), Concerns::Secular);
    assert!(w[0].to_string().contains("3:2"), "{}", w[0]);
    // TSYS: e = 0.313 for planet3 and 20 deg mutual inclinations; no commensurability.
    let w = secular_validity_warnings(&system("tsys.toml"));
    assert!(
        w.iter()
            .any(|m| matches!(m, Warning::HighEccentricity { body, e, .. }
        if body == "planet3" && (e - 0.313).abs() < 1e-3)),
        "{w:?}"
    );
    assert!(
        w.iter()
            .any(|m| matches!(m, Warning::HighMutualInclination { .. })),
        "{w:?}"
    );
    assert!(w.iter().all(|m| m.affects() == Concerns::Rd4), "{w:?}");
}

/// The two embedded pairs on the RD4 problem (Kepler-62 A, 2e4 yr, ~80 periods of its
/// fastest secular mode): DOP853 at the default tolerance 1e-10 and Dormand-Prince 5(4) at
/// 1e-12 give the same h, k, p, q to 1e-7 (the pairs share nothing but the equations; the
/// difference is their global errors: measured 2.1e-9), and DOP853 takes 7.8x fewer steps
/// (1896 vs 14770 at equal tolerance).
#[test]
fn dop853_and_dopri5_agree_on_kepler62() {
    use milank::integrate::{Method, Options};
    use milank::orbit::rd4::{Rd4History, Rd4Model};
    let sys = system("kepler62_A.toml");
    let y0: Vec<f64> = sys.bodies.iter().flat_map(|b| b.elements.hkpq()).collect();
    let times: Vec<f64> = (0..=200).map(|k| 100.0 * k as f64).collect();
    let run = |method: Method, tol: f64| {
        let o = Options {
            method,
            ..Rd4Model::options(tol)
        };
        let mut h = Rd4History::with_options(Rd4Model::from_system(&sys), &y0, 2e4, o).unwrap();
        h.record_at(times.clone());
        h.run_to_end().unwrap();
        (h.take_recorded(), h.stats().0)
    };
    let (a, steps_853) = run(Method::Dop853, 1e-10);
    let (b, steps_5) = run(Method::Dopri5, 1e-12);
    let (_, steps_5_same_tol) = run(Method::Dopri5, 1e-10);
    assert_eq!(a.len(), times.len());
    let worst = a
        .iter()
        .zip(&b)
        .flat_map(|((_, x), (_, y))| x.iter().zip(y).map(|(u, v)| (u - v).abs()))
        .fold(0.0f64, f64::max);
    println!("max |d(h,k,p,q)| {worst:.2e}; steps {steps_853} (DOP853 1e-10), {steps_5_same_tol} (DOPRI5 1e-10), {steps_5} (DOPRI5 1e-12)");
    assert!(worst < 1e-7, "{worst:e}");
    assert!(steps_853 < steps_5_same_tol / 3);
}
