//! Tests of `milank::orbit::laplace` against evaluations that share no code with it.
//!
//! The library sums the power series of Murray & Dermott (1999, eq. 6.68) term by term.
//! The references here are:
//! - trapezoid-rule quadrature of the defining integral (M&D eq. 6.67) and of its analytic
//!   alpha-derivatives (differentiation under the integral sign), `tests/common/secular_oracle.rs`;
//! - the closed form b_{1/2}^(0) = (4/pi) K(alpha) through the arithmetic-geometric mean;
//! - the derivative recurrences of M&D eqs. 6.70-6.71;
//! - the recurrences in j (M&D eq. 6.69) and in s (Brouwer & Clemence 1961, ch. 15);
//! - Richardson-extrapolated central differences.
//!
//! Error criterion (documented in `src/orbit/laplace.rs`): `|lib - ref| <= 1e-12 |ref| + floor`
//! where `floor` is the rounding floor of the *reference* (e.g. 1e-14 times the L1 norm of
//! the quadrature integrand, or of the terms of a recurrence). The floor matters only where
//! the reference itself cancels (small alpha with j > 0, where b ~ alpha^j).

#[path = "common/secular_oracle.rs"]
mod secular_oracle;

use milank::orbit::laplace::{laplace_coefficient, laplace_coefficient_derivs};
use secular_oracle::{b_half_0_agm, integrand_derivs, laplace_quadrature, richardson_derivative};
use std::f64::consts::PI;

const S_VALUES: [f64; 5] = [0.5, 1.5, 2.5, 3.5, 4.5];
const ALPHAS: [f64; 9] = [0.0, 0.01, 0.1, 0.3, 0.5, 0.7, 0.85, 0.9, 0.95];

/// L1 norm scale of the quadrature: (2/N) sum' |cos(j psi) D^m Delta^-s| (same weights as
/// the trapezoid rule), for the rounding floor of the reference.
fn quadrature_l1(s: f64, j: u32, alpha: f64, n_half: usize) -> [f64; 5] {
    let mut acc = [0.0; 5];
    for k in 0..=n_half {
        let psi = PI * k as f64 / n_half as f64;
        let w = if k == 0 || k == n_half { 0.5 } else { 1.0 };
        let g = integrand_derivs(s, alpha, psi.cos());
        for m in 0..5 {
            acc[m] += w * ((f64::from(j) * psi).cos() * g[m]).abs();
        }
    }
    acc.map(|v| 2.0 * v / n_half as f64)
}

/// M&D eq. 6.67 by quadrature (4096 points on the circle) vs the library series: values and
/// the first four derivatives, s = 1/2 ... 9/2, j = 0 ... 4, alpha up to 0.95.
/// The oracle's own convergence is checked against 2048 points first.
#[test]
fn values_and_derivatives_match_quadrature() {
    let mut worst_rel: f64 = 0.0;
    for &s in &S_VALUES {
        for j in 0..=4u32 {
            for &alpha in &ALPHAS {
                let q = laplace_quadrature(s, j, alpha, 2048);
                let q_coarse = laplace_quadrature(s, j, alpha, 1024);
                let l1 = quadrature_l1(s, j, alpha, 2048);
                let lib = laplace_coefficient_derivs(s, j, alpha);
                for m in 0..5 {
                    let floor = 1e-14 * l1[m];
                    // The reference has converged (spectral convergence: the pole of the
                    // integrand is at |e^{i psi}| = 1/alpha, error ~ alpha^N).
                    assert!(
                        (q[m] - q_coarse[m]).abs() <= 1e-13 * q[m].abs() + floor,
                        "oracle not converged s={s} j={j} alpha={alpha} m={m}"
                    );
                    let err = (lib[m] - q[m]).abs();
                    assert!(
                        err <= 1e-12 * q[m].abs() + floor,
                        "s={s} j={j} alpha={alpha} m={m}: lib {} quad {} err {err:e}",
                        lib[m],
                        q[m]
                    );
                    if alpha >= 0.1 {
                        let rel = err / q[m].abs();
                        if rel > worst_rel {
                            worst_rel = rel;
                            println!("new worst {rel:e} at s={s} j={j} alpha={alpha} m={m}");
                        }
                    }
                }
                assert_eq!(lib[0], laplace_coefficient(s, j, alpha));
            }
        }
    }
    println!("worst relative error vs quadrature (away from the rounding floor): {worst_rel:e}");
}

/// b_{1/2}^(0)(alpha) = (4/pi) K(alpha) = 2 / AGM(1, sqrt(1 - alpha^2)): a closed form with
/// no quadrature and no series, checked up to alpha = 0.99.
#[test]
fn b_half_zero_matches_elliptic_k() {
    for &alpha in &[0.0, 0.05, 0.2, 0.5, 0.8, 0.9, 0.95, 0.98, 0.99] {
        let lib = laplace_coefficient(0.5, 0, alpha);
        let agm = b_half_0_agm(alpha);
        assert!(
            (lib - agm).abs() <= 1e-13 * agm,
            "alpha={alpha}: lib {lib} agm {agm}"
        );
    }
}

/// Known values: M&D eq. 6.67 and its alpha-derivatives (differentiated under the integral
/// sign) integrated with mpmath 1.3 (`quad` of `diff`, 40 significant digits; run outside
/// this crate, not by any code in it) and quoted to 20 digits: (s, j, alpha, m, D^m b).
/// Includes small-alpha, j > 0 cases where the f64 quadrature oracle cancels.
#[test]
#[allow(clippy::excessive_precision)] // quoted to the digits mpmath gave
fn known_values_from_high_precision_quadrature() {
    let known: [(f64, u32, f64, usize, f64); 11] = [
        (0.5, 0, 0.5, 0, 2.146_364_014_298_728_750_1),
        (1.5, 1, 0.5, 0, 2.580_500_030_027_337_698_7),
        (0.5, 1, 0.95, 0, 1.993_343_064_278_808_719_9),
        (2.5, 2, 0.95, 0, 69_499.129_768_551_204_269),
        (1.5, 2, 0.7, 0, 6.117_930_422_666_837_174_6),
        (0.5, 4, 0.01, 0, 5.468_996_110_670_255_079_4e-9),
        (1.5, 3, 0.1, 0, 0.004_449_856_248_397_053_206),
        (0.5, 0, 0.95, 4, 606_208.735_928_083_750_62),
        (0.5, 2, 0.9, 3, 1_251.298_024_524_427_637_5),
        (1.5, 1, 0.7, 2, 492.555_326_117_321_118_76),
        (0.5, 1, 0.01, 4, 0.281_393_595_394_049_155_97),
    ];
    for (s, j, alpha, m, v) in known {
        let lib = laplace_coefficient_derivs(s, j, alpha)[m];
        assert!(
            (lib - v).abs() <= 1e-14 * v.abs(),
            "s={s} j={j} alpha={alpha} m={m}: {lib} vs {v}, rel {:e}",
            (lib - v).abs() / v.abs()
        );
    }
}

/// M&D eqs. 6.70-6.71 (notes): D b_s^(j) = s [b_{s+1}^(j-1) - 2 alpha b_{s+1}^(j) + b_{s+1}^(j+1)],
/// D^n b_s^(j) = s [D^{n-1} b_{s+1}^(j-1) - 2 alpha D^{n-1} b_{s+1}^(j) + D^{n-1} b_{s+1}^(j+1)
///               - 2 (n-1) D^{n-2} b_{s+1}^(j)], with b^(-j) = b^(j).
/// Links the derivative of one series to values of three others: an error in the
/// term-by-term differentiation cannot hide here.
#[test]
fn derivative_recurrence_md_6_70() {
    for &s in &[0.5, 1.5, 2.5, 3.5] {
        for j in 0..=4u32 {
            for &alpha in &ALPHAS {
                let lhs = laplace_coefficient_derivs(s, j, alpha);
                let lo = laplace_coefficient_derivs(s + 1.0, j.abs_diff(1), alpha);
                let mid = laplace_coefficient_derivs(s + 1.0, j, alpha);
                let hi = laplace_coefficient_derivs(s + 1.0, j + 1, alpha);
                for n in 1..5usize {
                    let t = [
                        lo[n - 1],
                        -2.0 * alpha * mid[n - 1],
                        hi[n - 1],
                        if n >= 2 {
                            -2.0 * (n as f64 - 1.0) * mid[n - 2]
                        } else {
                            0.0
                        },
                    ];
                    let rhs = s * t.iter().sum::<f64>();
                    let scale = s * t.iter().map(|x| x.abs()).sum::<f64>();
                    assert!(
                        (lhs[n] - rhs).abs() <= 1e-13 * scale,
                        "s={s} j={j} alpha={alpha} n={n}: {} vs {rhs}",
                        lhs[n]
                    );
                }
            }
        }
    }
}

/// Recurrence in j (M&D 1999 eq. 6.69; Brouwer & Clemence 1961 ch. 15):
/// b_s^(j) = (j-1)/(j-s) (alpha + 1/alpha) b_s^(j-1) - (j+s-2)/(j-s) b_s^(j-2).
#[test]
fn recurrence_in_j() {
    for &s in &S_VALUES {
        for j in 2..=6u32 {
            for &alpha in &ALPHAS[1..] {
                let jf = f64::from(j);
                let t1 = (jf - 1.0) / (jf - s)
                    * (alpha + 1.0 / alpha)
                    * laplace_coefficient(s, j - 1, alpha);
                let t2 = -(jf + s - 2.0) / (jf - s) * laplace_coefficient(s, j - 2, alpha);
                let lhs = laplace_coefficient(s, j, alpha);
                let scale = t1.abs() + t2.abs();
                assert!(
                    (lhs - (t1 + t2)).abs() <= 1e-13 * scale,
                    "s={s} j={j} alpha={alpha}: {lhs} vs {}",
                    t1 + t2
                );
            }
        }
    }
}

/// Recurrence in s (Brouwer & Clemence 1961 ch. 15):
/// b_{s+1}^(j) = [ (s+j)/s (1+alpha^2) b_s^(j) - 2 (j-s+1)/s alpha b_s^(j+1) ] / (1-alpha^2)^2.
#[test]
fn recurrence_in_s() {
    for &s in &[0.5, 1.5, 2.5, 3.5] {
        for j in 0..=4u32 {
            for &alpha in &ALPHAS {
                let jf = f64::from(j);
                let t1 = (s + jf) / s * (1.0 + alpha * alpha) * laplace_coefficient(s, j, alpha);
                let t2 = -2.0 * (jf - s + 1.0) / s * alpha * laplace_coefficient(s, j + 1, alpha);
                let d = (1.0 - alpha * alpha).powi(2);
                let rhs = (t1 + t2) / d;
                let scale = (t1.abs() + t2.abs()) / d;
                let lhs = laplace_coefficient(s + 1.0, j, alpha);
                assert!(
                    (lhs - rhs).abs() <= 1e-13 * scale,
                    "s={s} j={j} alpha={alpha}: {lhs} vs {rhs}"
                );
            }
        }
    }
}

/// Each returned derivative against a Richardson-extrapolated central difference of the
/// previous one (O(h^6)); relative 1e-9 (limited by rounding in the differences).
#[test]
fn derivatives_match_richardson_differences() {
    for &s in &[0.5, 1.5, 2.5] {
        for j in 0..=3u32 {
            for &alpha in &[0.05, 0.3, 0.5, 0.7, 0.9, 0.95] {
                let lib = laplace_coefficient_derivs(s, j, alpha);
                let h = 0.02 * (1.0 - alpha).min(alpha);
                for m in 1..5 {
                    let f = |x: f64| laplace_coefficient_derivs(s, j, x)[m - 1];
                    let fd = richardson_derivative(&f, alpha, h);
                    assert!(
                        (fd - lib[m]).abs() <= 1e-9 * lib[m].abs() + 1e-12 * lib[m - 1].abs(),
                        "s={s} j={j} alpha={alpha} m={m}: fd {fd} lib {}",
                        lib[m]
                    );
                }
            }
        }
    }
}

/// Exact values at alpha = 0 from the integral: b_s^(0)(0) = 2, b_s^(1)(0) = 0,
/// D b_s^(1)(0) = 2s, D^2 b_s^(0)(0) = 4 s^2, D^2 b_s^(2)(0) = 2 s (s+1)
/// (the alpha^j and alpha^(j+2) Taylor coefficients of M&D eq. 6.68's integral,
/// i.e. of (1 - 2 alpha cos psi + alpha^2)^-s expanded in alpha).
#[test]
fn values_at_alpha_zero() {
    for &s in &S_VALUES {
        let b0 = laplace_coefficient_derivs(s, 0, 0.0);
        let b1 = laplace_coefficient_derivs(s, 1, 0.0);
        let b2 = laplace_coefficient_derivs(s, 2, 0.0);
        assert!((b0[0] - 2.0).abs() < 1e-15);
        assert_eq!(b0[1], 0.0);
        assert!((b0[2] - 4.0 * s * s).abs() < 1e-13 * s * s);
        assert_eq!(b1[0], 0.0);
        assert!((b1[1] - 2.0 * s).abs() < 1e-14);
        assert!((b2[2] - 2.0 * s * (s + 1.0)).abs() < 1e-13 * s * s);
    }
}

/// Outside the documented domain (alpha >= 1): a debug assertion in debug builds.
#[cfg(debug_assertions)]
#[test]
#[should_panic(expected = "outside its domain")]
fn out_of_domain_asserts_in_debug() {
    let _ = laplace_coefficient(0.5, 0, 1.0);
}

/// Outside the documented domain: NaN (no panic, no endless loop) in release builds.
#[cfg(not(debug_assertions))]
#[test]
fn out_of_domain_is_nan_in_release() {
    assert!(laplace_coefficient(0.5, 0, 1.0).is_nan());
    assert!(laplace_coefficient(0.5, 0, -0.1).is_nan());
    assert!(laplace_coefficient_derivs(1.5, 2, f64::NAN)[3].is_nan());
}
