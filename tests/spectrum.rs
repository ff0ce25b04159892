//! Tests of `milank::analysis::spectrum`.

use milank::analysis::spectrum::Complex64;
use milank::analysis::spectrum::{frequency_analysis, periodogram_hann};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

const ARCSEC_PER_CYCLE: f64 = 1_296_000.0;

/// Naive O(N^2) oracle of scipy.signal.periodogram(x, fs, window='hann',
/// return_onesided=False, detrend='constant', scaling='density'): periodic Hann window
/// 0.5 - 0.5 cos(2 pi n / N), DFT with e^{-2 pi i k n / N}, |X_k|^2 / (fs sum w^2), bins in
/// numpy.fft.fftfreq order.
fn naive_periodogram(x: &[Complex64], dt: f64) -> (Vec<f64>, Vec<f64>) {
    let n = x.len();
    let mean = x.iter().sum::<Complex64>() / n as f64;
    let w: Vec<f64> = (0..n)
        .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / n as f64).cos())
        .collect();
    let s2: f64 = w.iter().map(|v| v * v).sum();
    let mut freq = Vec::with_capacity(n);
    let mut pw = Vec::with_capacity(n);
    for k in 0..n {
        let mut acc = Complex64::new(0.0, 0.0);
        for j in 0..n {
            let ang = -2.0 * PI * ((k * j) % n) as f64 / n as f64;
            acc += (x[j] - mean) * w[j] * Complex64::new(ang.cos(), ang.sin());
        }
        pw.push(acc.norm_sqr() * dt / s2);
        let kk = if k < n.div_ceil(2) {
            k as f64
        } else {
            k as f64 - n as f64
        };
        freq.push(kk / (n as f64 * dt) * ARCSEC_PER_CYCLE);
    }
    (freq, pw)
}

fn random_series(rng: &mut ChaCha8Rng, n: usize) -> Vec<Complex64> {
    (0..n)
        .map(|_| Complex64::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)))
        .collect()
}

#[test]
fn periodogram_matches_naive_dft() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for &n in &[2usize, 3, 16, 63, 64, 101, 360] {
        let x = random_series(&mut rng, n);
        let dt = rng.gen_range(1.0..500.0);
        let (f, p) = periodogram_hann(&x, dt).unwrap();
        let (f0, p0) = naive_periodogram(&x, dt);
        let pmax = p0.iter().cloned().fold(0.0, f64::max);
        let mut worst: f64 = 0.0;
        for k in 0..n {
            assert!(
                (f[k] - f0[k]).abs() <= 1e-12 * f0[k].abs().max(1.0),
                "n {n} k {k}"
            );
            worst = worst.max((p[k] - p0[k]).abs() / pmax.max(1e-300));
        }
        println!("n = {n}: periodogram vs naive DFT, worst |dP|/max P = {worst:.2e}");
        assert!(worst < 1e-12 || pmax == 0.0, "n {n}: {worst}");
    }
    // Sign convention: exp(+i w t) peaks at +w.
    let n = 256;
    let dt = 100.0;
    let w_bin = 10.0 / (n as f64 * dt) * 2.0 * PI; // rad/yr, bin 10
    let x: Vec<Complex64> = (0..n)
        .map(|i| Complex64::from_polar(1.0, w_bin * i as f64 * dt))
        .collect();
    let (f, p) = periodogram_hann(&x, dt).unwrap();
    let kmax = (0..n).max_by(|&a, &b| p[a].total_cmp(&p[b])).unwrap();
    assert_eq!(kmax, 10);
    assert!((f[kmax] - 10.0 / (n as f64 * dt) * ARCSEC_PER_CYCLE).abs() < 1e-9);
    // Bad input is an error.
    assert!(periodogram_hann(&x, 0.0).is_err());
    assert!(periodogram_hann(&x[..1], 1.0).is_err());
}

#[test]
fn naff_recovers_synthetic_lines() {
    // Sums of 3-5 complex lines with random frequencies, amplitudes and phases, one pair
    // 3-6 frequency bins apart; N = 8192 samples every 50 yr (bin = 2 pi / T ~ 3.16"/yr).
    let mut rng = ChaCha8Rng::seed_from_u64(2018);
    let n = 8192;
    let dt = 50.0;
    let span = (n - 1) as f64 * dt;
    let bin = ARCSEC_PER_CYCLE / span; // arcsec/yr
    let mut worst_close: f64 = 0.0;
    let mut worst_sep: f64 = 0.0;
    let mut worst_amp: f64 = 0.0;
    let mut worst_phase: f64 = 0.0;
    for trial in 0..8 {
        let m = 3 + trial % 3;
        let mut lines: Vec<(f64, f64, f64)> = Vec::new(); // (arcsec/yr, amplitude, phase)
        while lines.len() < m - 1 {
            let f = rng.gen_range(-5000.0..5000.0);
            if f64::abs(f) < 20.0 * bin || lines.iter().any(|l| (l.0 - f).abs() < 30.0 * bin) {
                continue;
            }
            lines.push((f, rng.gen_range(0.1..1.0), rng.gen_range(-PI..PI)));
        }
        // A close neighbour of the first line.
        let sep = rng.gen_range(3.0..6.0) * bin * if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
        lines.push((
            lines[0].0 + sep,
            rng.gen_range(0.1..1.0),
            rng.gen_range(-PI..PI),
        ));
        let x: Vec<Complex64> = (0..n)
            .map(|i| {
                let t = i as f64 * dt;
                lines
                    .iter()
                    .map(|&(f, a, ph)| {
                        Complex64::from_polar(a, f / 206_264.806_247_096_36 * t + ph)
                    })
                    .sum()
            })
            .collect();
        let peaks = frequency_analysis(&x, dt, m).unwrap();
        assert_eq!(peaks.len(), m);
        for (j, &(f, a, ph)) in lines.iter().enumerate() {
            let pk = peaks
                .iter()
                .min_by(|p, q| {
                    (p.freq_arcsec_yr - f)
                        .abs()
                        .total_cmp(&(q.freq_arcsec_yr - f).abs())
                })
                .unwrap();
            let rel = ((pk.freq_arcsec_yr - f) / f).abs();
            let close = j == 0 || j == m - 1;
            if close {
                worst_close = worst_close.max(rel);
            } else {
                worst_sep = worst_sep.max(rel);
            }
            worst_amp = worst_amp.max((pk.amplitude - a).abs() / a);
            worst_phase = worst_phase.max(milank::elements::wrap_pi(pk.phase_rad - ph).abs());
            assert!(
                rel < 1e-4,
                "trial {trial} line {j}: {f} found {}",
                pk.freq_arcsec_yr
            );
        }
    }
    println!(
        "NAFF: worst relative frequency error {worst_close:.2e} (pairs 3-6 bins apart), \
         {worst_sep:.2e} (separated lines); amplitude rel {worst_amp:.2e}, phase {worst_phase:.2e} rad; \
         bin = {bin:.3}\"/yr"
    );
    assert!(worst_close < 1e-8 && worst_sep < 1e-8);
    assert!(worst_amp < 1e-6 && worst_phase < 1e-6);
}

#[test]
fn naff_beats_the_fft_bin_with_noise_and_errors_on_bad_input() {
    // One line off-bin with white noise of 1% amplitude: NAFF frequency error far below a bin.
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let n = 4096;
    let dt = 100.0;
    let f_true = -21.71 * 7.3; // arcsec/yr, retrograde
    let w = f_true / 206_264.806_247_096_36;
    let x: Vec<Complex64> = (0..n)
        .map(|i| {
            Complex64::from_polar(0.003, w * i as f64 * dt + 0.4)
                + Complex64::new(rng.gen_range(-3e-5..3e-5), rng.gen_range(-3e-5..3e-5))
        })
        .collect();
    let pk = frequency_analysis(&x, dt, 1).unwrap();
    let bin = ARCSEC_PER_CYCLE / ((n - 1) as f64 * dt);
    let err = (pk[0].freq_arcsec_yr - f_true).abs();
    println!("noisy line: error {err:.2e}\"/yr = {:.2e} bins", err / bin);
    assert!(err < 1e-3 * bin);
    assert!(pk[0].freq_arcsec_yr < 0.0);
    assert!(frequency_analysis(&x[..4], dt, 1).is_err());
    assert!(frequency_analysis(&x, -1.0, 1).is_err());
    let mut y = x.clone();
    y[5] = Complex64::new(f64::NAN, 0.0);
    assert!(frequency_analysis(&y, dt, 1).is_err());
    // A pure zero series has no lines.
    let z = vec![Complex64::new(0.0, 0.0); 64];
    assert!(frequency_analysis(&z, dt, 3).unwrap().is_empty());
}

#[test]
fn leading_line_does_not_move_with_the_number_of_lines_asked_for() {
    // A dominant line, a weak neighbour 0.8 resolutions away (unresolved: the window's main
    // lobe is +-2 resolutions wide) and four resolved lines; N = 4096 samples every 100 yr.
    // Asking for 1..8 lines must not move the leading line beyond the leakage of the lines
    // added (Hann sidelobes of lines >= 10 resolutions away: ~1e-4 resolution). The old
    // search fitted the neighbour as a line and moved the leading one by ~5% of a
    // resolution (issue 23, item 14: `spectrum`'s leading line shifted with --peaks).
    let n = 4096;
    let dt = 100.0;
    let span = (n - 1) as f64 * dt;
    let res = ARCSEC_PER_CYCLE / span; // arcsec/yr
    let lines = [
        (22.9, 0.25, 0.3),
        (22.9 - 0.8 * res, 0.02, 1.1),
        (22.9 + 14.0 * res, 0.006, -0.4),
        (22.9 - 25.0 * res, 0.004, 2.0),
        (-67.0, 0.002, 0.7),
        (120.0, 0.001, -2.5),
    ];
    let x: Vec<Complex64> = (0..n)
        .map(|i| {
            let t = i as f64 * dt;
            lines
                .iter()
                .map(|&(f, a, ph)| Complex64::from_polar(a, f / 206_264.806_247_096_36 * t + ph))
                .sum()
        })
        .collect();
    let lead: Vec<f64> = (1..=8)
        .map(|k| frequency_analysis(&x, dt, k).unwrap()[0].freq_arcsec_yr)
        .collect();
    let spread = lead.iter().cloned().fold(f64::MIN, f64::max)
        - lead.iter().cloned().fold(f64::MAX, f64::min);
    println!(
        "leading line over 1..8 lines: spread {:.2e} resolutions",
        spread / res
    );
    // Measured 2.6e-5 resolutions (4.6e-3 with the old search).
    assert!(
        spread < 1e-3 * res,
        "leading line moved {:.2e} resolutions",
        spread / res
    );
    // The resolved lines are all found once asked for, the unresolved one never.
    let all = frequency_analysis(&x, dt, 8).unwrap();
    for &(f, _, _) in &lines[2..] {
        assert!(
            all.iter().any(|p| (p.freq_arcsec_yr - f).abs() < 0.1 * res),
            "line {f} not found: {all:?}"
        );
    }
    assert!(all
        .iter()
        .skip(1)
        .all(|p| (p.freq_arcsec_yr - lines[0].0).abs() >= 2.0 * res));
}
