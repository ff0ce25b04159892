//! Tests of `milank::orbit::disturbing` (seed paper Appendix, R_D = D0.1 + ... + D0.16 with
//! f1..f26 of Murray & Dermott 1999 Table B.3 as transcribed in the project notes).
//!
//! The decisive test is the double-average oracle (notes, last section): the secular part
//! of the direct disturbing function is its average over both mean anomalies, computed
//! here by brute-force quadrature of a'/|r - r'| from Keplerian positions
//! (`tests/common/secular_oracle.rs`, no library code). R_D is its Taylor polynomial of
//! total degree 4 in (e, e', sin(i/2), sin(i'/2)); odd degrees vanish (d'Alembert rules), so
//! the difference must fall like scale^6 when all four are multiplied by `scale`.

#[path = "common/secular_oracle.rs"]
mod secular_oracle;

use milank::orbit::disturbing::{rd, rd_gradient, Hkpq, SemiMajorAxisFunctions};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use secular_oracle::{double_average, laplace_quadrature, Elements};

/// One pair: alpha, e, e', i, i' (deg), varpi, Omega, varpi', Omega' (rad).
#[derive(Debug, Clone, Copy)]
struct Pair {
    alpha: f64,
    e: f64,
    ep: f64,
    i_deg: f64,
    ip_deg: f64,
    varpi: f64,
    node: f64,
    varpi_p: f64,
    node_p: f64,
}

/// Three pairs spanning alpha = 0.3-0.7, eccentricities 0.08-0.2, inclinations of a few
/// degrees, generic angles. Orbits stay well apart: a(1+e) < a'(1-e') with margin, so the
/// quadrature converges quickly and the expansion converges.
const PAIRS: [Pair; 3] = [
    Pair {
        alpha: 0.3,
        e: 0.2,
        ep: 0.15,
        i_deg: 10.0,
        ip_deg: 6.0,
        varpi: 0.4,
        node: 1.9,
        varpi_p: 2.7,
        node_p: -0.8,
    },
    Pair {
        alpha: 0.5,
        e: 0.15,
        ep: 0.12,
        i_deg: 8.0,
        ip_deg: 12.0,
        varpi: -1.2,
        node: 0.3,
        varpi_p: 0.9,
        node_p: 2.2,
    },
    Pair {
        alpha: 0.7,
        e: 0.1,
        ep: 0.08,
        i_deg: 7.0,
        ip_deg: 4.0,
        varpi: 2.1,
        node: -2.5,
        varpi_p: 0.6,
        node_p: 1.1,
    },
];

/// Scales applied to e, e', sin(i/2), sin(i'/2).
const SCALES: [f64; 5] = [1.0, 0.5, 0.25, 0.125, 0.0625];
const NS: usize = SCALES.len();

/// Quadrature points per angle (convergence checked in `oracle_quadrature_converged`).
const N_QUAD: usize = 384;

/// The pair scaled: e -> scale e, sin(i/2) -> scale sin(i/2). Returns the oracle's
/// elements (a' = 1, a = alpha) and the paper's h, k, p, q (Eqs. 1-4), computed here
/// from their definitions.
fn scaled(pair: &Pair, scale: f64) -> (Elements, Elements, Hkpq, Hkpq) {
    let s = scale * (pair.i_deg.to_radians() / 2.0).sin();
    let sp = scale * (pair.ip_deg.to_radians() / 2.0).sin();
    let e = scale * pair.e;
    let ep = scale * pair.ep;
    let inner = Elements {
        a: pair.alpha,
        e,
        inc: 2.0 * s.asin(),
        varpi: pair.varpi,
        node: pair.node,
    };
    let outer = Elements {
        a: 1.0,
        e: ep,
        inc: 2.0 * sp.asin(),
        varpi: pair.varpi_p,
        node: pair.node_p,
    };
    let hk = |e: f64, varpi: f64, s: f64, node: f64| Hkpq {
        h: e * varpi.sin(),
        k: e * varpi.cos(),
        p: s * node.sin(),
        q: s * node.cos(),
    };
    (
        inner,
        outer,
        hk(e, pair.varpi, s, pair.node),
        hk(ep, pair.varpi_p, sp, pair.node_p),
    )
}

/// The f's that multiply 4th-order terms in the paper's table (all except f1, f2, f3, f10,
/// f14).
const FOURTH_ORDER_F: [usize; 21] = [
    4, 5, 6, 7, 8, 9, 11, 12, 13, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26,
];

/// f with every 4th-order function set to zero: the 2nd-order (Laplace-Lagrange) R_D.
fn second_order_only(f: &SemiMajorAxisFunctions) -> SemiMajorAxisFunctions {
    let mut g = *f;
    for &m in &FOURTH_ORDER_F {
        g.f[m] = 0.0;
    }
    g
}

/// oracle - R_D at each scale, for the given f's.
fn residuals(pair: &Pair, oracle: &[f64; NS], f: &SemiMajorAxisFunctions) -> [f64; NS] {
    let mut out = [0.0; NS];
    for (i, &scale) in SCALES.iter().enumerate() {
        let (_, _, a, b) = scaled(pair, scale);
        out[i] = oracle[i] - rd(f, a, b);
    }
    out
}

fn oracle_values(pair: &Pair, n: usize) -> [f64; NS] {
    let mut out = [0.0; NS];
    for (i, &scale) in SCALES.iter().enumerate() {
        let (a, b, _, _) = scaled(pair, scale);
        out[i] = double_average(&a, &b, n);
    }
    out
}

fn ratios(r: &[f64; NS]) -> [f64; NS - 1] {
    std::array::from_fn(|i| r[i] / r[i + 1])
}

/// Oracle noise: quadrature with 384 vs 512 points per angle agree far below the residual
/// (at scale 1, the hardest case for the quadrature, and at the smallest scale).
#[test]
fn oracle_quadrature_converged() {
    for pair in &PAIRS {
        let f = SemiMajorAxisFunctions::new(pair.alpha);
        for &scale in &[SCALES[0], SCALES[NS - 1]] {
            let (a, b, ha, hb) = scaled(pair, scale);
            let v1 = double_average(&a, &b, N_QUAD);
            let v2 = double_average(&a, &b, 512);
            let resid = (v2 - rd(&f, ha, hb)).abs();
            println!(
                "alpha={} scale={scale}: |Q384-Q512| = {:e}, residual = {resid:e}",
                pair.alpha,
                (v1 - v2).abs()
            );
            assert!((v1 - v2).abs() < 1e-3 * resid, "oracle not converged");
        }
    }
}

/// The decisive test (notes, last section; Ellis & Murray 2000): residual of the 4th-order
/// R_D against the numerical double average falls like scale^6 (ratios near 2^6 = 64);
/// the 2nd-order R_D's residual falls like scale^4 (ratios near 16). Tolerances: the
/// ratio of successive residuals is 64 (1 + O(scale^2 e^2/(1-alpha)^2)) from the 8th-order
/// terms; [40, 90] allows for that at scale 1 and excludes 16 and 256.
#[test]
fn double_average_residual_is_sixth_order() {
    for pair in &PAIRS {
        let f = SemiMajorAxisFunctions::new(pair.alpha);
        let oracle = oracle_values(pair, N_QUAD);
        let r4 = residuals(pair, &oracle, &f);
        let r2 = residuals(pair, &oracle, &second_order_only(&f));
        let q4 = ratios(&r4);
        let q2 = ratios(&r2);
        println!(
            "alpha={}: 4th-order residuals {r4:?}, ratios {q4:.2?}; 2nd-order residuals {r2:?}, ratios {q2:.2?}",
            pair.alpha
        );
        // Residuals well above the oracle's noise even at the smallest scale: noise =
        // quadrature change 384 -> 512 points plus a few ulps of the value. A factor 100
        // keeps the last ratio good to ~2%, far inside the [40, 90] window.
        let (a, b, _, _) = scaled(pair, SCALES[NS - 1]);
        let fine = double_average(&a, &b, 512);
        let noise = (fine - oracle[NS - 1]).abs() + 8.0 * f64::EPSILON * fine;
        println!("  noise at the smallest scale {noise:e}");
        assert!(
            r4[NS - 1].abs() > 100.0 * noise,
            "residual {} too close to oracle noise {noise}",
            r4[NS - 1]
        );
        for &q in &q4 {
            assert!((40.0..=90.0).contains(&q), "4th order: ratio {q} not ~64");
        }
        for &q in &q2 {
            assert!((12.0..=20.0).contains(&q), "2nd order: ratio {q} not ~16");
        }
    }
}

/// The oracle has teeth: multiplying any single 4th-order f_m by 1.1 breaks the 6th-power
/// scaling (some ratio leaves [40, 90]) for at least one of the pairs.
#[test]
fn perturbing_any_fourth_order_f_breaks_scaling() {
    let data: Vec<_> = PAIRS
        .iter()
        .map(|pair| {
            (
                pair,
                SemiMajorAxisFunctions::new(pair.alpha),
                oracle_values(pair, N_QUAD),
            )
        })
        .collect();
    for &m in &FOURTH_ORDER_F {
        let mut broken = Vec::new();
        for (pair, f, oracle) in &data {
            let mut g = *f;
            g.f[m] *= 1.1;
            let q = ratios(&residuals(pair, oracle, &g));
            if q.iter().any(|q| !(40.0..=90.0).contains(q)) {
                broken.push((pair.alpha, q));
            }
        }
        println!("f{m} * 1.1: broken at {broken:.1?}");
        assert!(
            !broken.is_empty(),
            "perturbing f{m} by 10% is not detected by the scaling test"
        );
    }
}

/// Richardson-extrapolated central difference of rd along one coordinate.
fn fd_component(
    f: &SemiMajorAxisFunctions,
    a: Hkpq,
    b: Hkpq,
    which_body: usize,
    comp: usize,
) -> f64 {
    let eval = |x: f64| {
        let mut a2 = a;
        let mut b2 = b;
        let target = if which_body == 0 { &mut a2 } else { &mut b2 };
        match comp {
            0 => target.h = x,
            1 => target.k = x,
            2 => target.p = x,
            _ => target.q = x,
        }
        rd(f, a2, b2)
    };
    let body = if which_body == 0 { a } else { b };
    let x0 = [body.h, body.k, body.p, body.q][comp];
    secular_oracle::richardson_derivative(&eval, x0, 1e-3)
}

/// `rd_gradient` vs Richardson-extrapolated central differences of `rd` (R_D is a
/// polynomial of degree 4 in the elements, so the O(h^6) extrapolation is exact up to
/// rounding), 200 random states (fixed seed), alpha in [0.1, 0.9], e < 0.3, sin(i/2) < 0.2;
/// relative 1e-8 of the gradient's scale.
#[test]
fn gradient_matches_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(20_180_060);
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let alpha = rng.gen_range(0.1..0.9);
        let f = SemiMajorAxisFunctions::new(alpha);
        let mut body = || Hkpq {
            h: rng.gen_range(-0.2..0.2),
            k: rng.gen_range(-0.2..0.2),
            p: rng.gen_range(-0.14..0.14),
            q: rng.gen_range(-0.14..0.14),
        };
        let a = body();
        let b = body();
        let (ga, gb) = rd_gradient(&f, a, b);
        let scale = ga
            .iter()
            .chain(gb.iter())
            .map(|x| x.abs())
            .fold(0.0, f64::max);
        for comp in 0..4 {
            for (which, g) in [(0usize, ga[comp]), (1usize, gb[comp])] {
                let fd = fd_component(&f, a, b, which, comp);
                let err = (fd - g).abs();
                worst = worst.max(err / scale);
                assert!(
                    err <= 1e-8 * scale.max(g.abs()),
                    "alpha={alpha} body={which} comp={comp}: analytic {g}, fd {fd}"
                );
            }
        }
    }
    println!("worst |grad - fd| / |grad|_inf = {worst:e}");
}

/// Symmetry checks from the table itself: R_D is invariant under a common rotation of all
/// longitudes (varpi, Omega -> +phi), which rotates (k, h) and (q, p) of both bodies; and
/// the gradient is zero at the circular, coplanar state.
#[test]
fn rotation_invariance_and_zero_gradient_at_origin() {
    let f = SemiMajorAxisFunctions::new(0.6);
    let a = Hkpq {
        h: 0.05,
        k: -0.12,
        p: 0.03,
        q: 0.07,
    };
    let b = Hkpq {
        h: -0.09,
        k: 0.04,
        p: -0.06,
        q: 0.02,
    };
    let rot = |x: Hkpq, phi: f64| {
        let (s, c) = phi.sin_cos();
        Hkpq {
            h: x.h * c + x.k * s,
            k: x.k * c - x.h * s,
            p: x.p * c + x.q * s,
            q: x.q * c - x.p * s,
        }
    };
    let r0 = rd(&f, a, b);
    for &phi in &[0.3, 1.7, -2.9] {
        let r1 = rd(&f, rot(a, phi), rot(b, phi));
        assert!((r1 - r0).abs() < 1e-14 * r0.abs(), "{r0} vs {r1}");
    }
    let (ga, gb) = rd_gradient(&f, Hkpq::default(), Hkpq::default());
    assert!(ga.iter().chain(gb.iter()).all(|&x| x == 0.0));
    assert_eq!(rd(&f, Hkpq::default(), Hkpq::default()), f.f[1]);
}

/// Laplace-Lagrange identities (M&D 1999 eqs. 7.7-7.9 and 7.128-7.131; notes): the
/// 2nd-order f's equal the LL matrix coefficients,
///   f1 = b_{1/2}^(0)/2,
///   f2 = (1/8) alpha b_{3/2}^(1)        (A_jj),
///   f3 = -(1/2) alpha b_{3/2}^(1)        (B_jj, in sin(i/2) variables),
///   f10 = -(1/4) alpha b_{3/2}^(2)       (A_jk),
///   f14 = alpha b_{3/2}^(1)              (B_jk).
/// The library builds f2 and f10 from *derivatives of b_{1/2}*; the right-hand sides here
/// use values of b_{3/2} from the independent quadrature oracle. Relative 1e-12.
#[test]
fn laplace_lagrange_identities() {
    for &alpha in &[0.1, 0.3, 0.5, 0.7, 0.9] {
        let f = SemiMajorAxisFunctions::new(alpha).f;
        let b0 = laplace_quadrature(0.5, 0, alpha, 2048)[0];
        let v = laplace_quadrature(1.5, 1, alpha, 2048)[0];
        let w = laplace_quadrature(1.5, 2, alpha, 2048)[0];
        let checks = [
            ("f1", f[1], 0.5 * b0),
            ("f2", f[2], alpha * v / 8.0),
            ("f3", f[3], -alpha * v / 2.0),
            ("f10", f[10], -alpha * w / 4.0),
            ("f14", f[14], alpha * v),
        ];
        for (name, lib, reference) in checks {
            assert!(
                (lib - reference).abs() <= 1e-12 * reference.abs(),
                "alpha={alpha}: {name} = {lib}, LL value {reference}"
            );
        }
    }
}

/// Spot check of two 4th-order f's from an independent evaluation of their Laplace
/// coefficients (quadrature oracle, derivatives under the integral sign), so the
/// assembly in `SemiMajorAxisFunctions::new` is checked term by term for one f built from
/// b_{1/2} derivatives up to D^4 (f4) and one from b_{3/2}, b_{5/2} (f16).
#[test]
fn fourth_order_f_from_quadrature() {
    for &alpha in &[0.3, 0.7] {
        let f = SemiMajorAxisFunctions::new(alpha).f;
        let b = laplace_quadrature(0.5, 0, alpha, 2048);
        let v = laplace_quadrature(1.5, 1, alpha, 2048)[0];
        let p0 = laplace_quadrature(2.5, 0, alpha, 2048)[0];
        let q2 = laplace_quadrature(2.5, 2, alpha, 2048)[0];
        let a2 = alpha * alpha;
        let f4 = (4.0 * a2 * alpha * b[3] + a2 * a2 * b[4]) / 128.0;
        let f16 = -alpha * v / 2.0 - 3.0 * a2 * p0 - 1.5 * a2 * q2;
        assert!((f[4] - f4).abs() <= 1e-12 * f4.abs(), "{} vs {f4}", f[4]);
        assert!(
            (f[16] - f16).abs() <= 1e-12 * f16.abs(),
            "{} vs {f16}",
            f[16]
        );
    }
}
