//! One checker for every embedded Runge-Kutta pair of this module, in the style of RustFFT's
//! `check_fft_algorithm` (every algorithm through one shared checker against a naive oracle,
//! with fixed-seed inputs): [`check_pair`] runs a pair, named by its [`Method`], on problems
//! with closed-form solutions (random parameters from fixed seeds) and holds it to bounds
//! derived from the pair's order and the requested tolerance, never from what it returned.
//!
//! # The bound
//! Error-per-step control (Hairer, Nørsett & Wanner, *Solving ODEs I*, 2nd ed., Sect. II.4):
//! an accepted step has error norm `sqrt(mean_i (d_i / sk_i)^2) <= 1`, where `d` is the
//! step's local error estimate and `sk_i = atol + rtol max(|y_old_i|, |y_new_i|)` (both
//! pairs' norm, see [`super::dopri5`] and [`super::dop853`]). Both propagate the higher-order
//! solution (local extrapolation, Sect. II.4), whose local error is below the estimate for
//! small steps; so `sum_i (d_i / sk_i)^2 <= n` bounds each step's local error `d`. By Lady
//! Windermere's fan (Sect. II.3, Theorem 3.4) the global error is the sum of the local errors,
//! each carried to the end by the flow's sensitivity `Phi`, here known in closed form for each
//! problem: `|E_N| <= sum_k |Phi(t_N, t_k+1)| |d_k|`, accumulated step by step from the
//! actual step sequence. Each step adds its rounding, [`ROUNDING`] units of roundoff of the
//! state (the update `y + h sum_i b_i k_i`).
//!
//! The dense output between step ends ([`DenseSegment`]) is of order 4 (DOPRI5) and 7
//! (DOP853), so its local error is `O(h^5)` and `O(h^8)`: the order of each pair's error
//! estimate (Sect. II.6 and II.10). It is held to the propagated bound at the start of its
//! step plus [`DENSE_ALLOWANCE`] times that step's local tolerance.
//!
//! # Oracles
//! - `y' = (lambda + mu t) y`: `y = y0 exp(lambda t + mu t^2 / 2)`, forward and backward in
//!   time; `Phi(t, s) = y(t) / y(s)`.
//! - The harmonic oscillator `y'' = -w^2 y`: `y = A cos(w t + phi)`; the flow is a rotation in
//!   the norm `|(y, y'/w)|` (`|Phi| = 1`).
//! - The Kepler problem (GM = 1, a = 1, eccentricity e, from pericentre, where
//!   `v = sqrt((1 + e) / (1 - e))`): energy `-1/(2a)` and angular momentum
//!   `sqrt(a (1 - e^2))` are constant (e.g. Murray & Dermott 1999, Sect. 2.4-2.5), so their
//!   error after N steps is the sum of `grad I . d_k` over the steps (to first order in `d`).
//! - `y' = y^2`, `y(0) = 1`: `y = 1 / (1 - t)`, `Phi(t, s) = (y(t) / y(s))^2`; the blow-up at
//!   `t = 1` must be an error.
//! - The observed order (Hairer et al., Sect. II.3, Theorem 3.6: global error `C h^p +
//!   O(h^(p+1))`): fixed steps `h` and `h / 2` on the oscillator divide the error by `2^p`
//!   (to within `2^(+-1/2)` at `h w = 0.4`), and the dense output's error at mid-step by at
//!   least `2^q` (its local error is `O(h^(q+1))`).

use super::{integrate_to_outputs, DenseSegment, Integrator, Method, OdeSystem, Options};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A pair under test: its [`Method`], the order `p` of the propagated solution and the order
/// `q` of its dense output (Dormand & Prince 1980: 5 and 4; Prince & Dormand 1981 with the
/// extension of the code DOP853: 8 and 7).
struct PairUnderTest {
    method: Method,
    order: f64,
    dense_order: f64,
}

const PAIRS: [PairUnderTest; 2] = [
    PairUnderTest {
        method: Method::Dopri5,
        order: 5.0,
        dense_order: 4.0,
    },
    PairUnderTest {
        method: Method::Dop853,
        order: 8.0,
        dense_order: 7.0,
    },
];

/// Units of roundoff each step adds to the state (one product and two sums per component
/// in the update, each rounded to half an ulp, with margin).
const ROUNDING: f64 = 4.0 * f64::EPSILON;

/// The dense output's error beyond the propagated bound, in units of its step's local
/// tolerance (an interpolant of the estimate's order, see the module documentation).
const DENSE_ALLOWANCE: f64 = 1.0;

/// The requested tolerances (relative; the absolute one is 1e-3 of it).
const TOLERANCES: [f64; 3] = [1e-6, 1e-9, 1e-12];

/// Every pair through the one checker.
#[test]
fn every_pair_meets_the_closed_form_oracles() {
    for pair in &PAIRS {
        check_pair(pair);
    }
}

/// The checker: every oracle of the module documentation for one pair.
fn check_pair(pair: &PairUnderTest) {
    for &tol in &TOLERANCES {
        let opts = Options {
            rtol: tol,
            atol: 1e-3 * tol,
            method: pair.method,
            ..Default::default()
        };
        check_linear_scalar(opts);
        check_oscillator(opts);
        check_kepler_invariants(opts);
        check_quadratic(opts);
    }
    check_observed_order(pair);
    check_outputs_and_blow_up(pair.method);
}

/// One accepted step: the states at its ends and its dense output.
struct Step {
    y_old: Vec<f64>,
    y_new: Vec<f64>,
    seg: DenseSegment,
}

impl Step {
    /// `sk_i` of the pairs' error norm for this step.
    fn scale(&self, opts: &Options, i: usize) -> f64 {
        opts.atol + opts.rtol * self.y_old[i].abs().max(self.y_new[i].abs())
    }

    /// The largest component of the state at either end.
    fn magnitude(&self) -> f64 {
        self.y_old
            .iter()
            .chain(&self.y_new)
            .fold(0.0, |m, v| m.max(v.abs()))
    }
}

/// Integrates `sys` from `(t0, y0)` to `t_end` and returns every accepted step.
fn run<S: OdeSystem>(mut sys: S, t0: f64, y0: &[f64], t_end: f64, opts: Options) -> Vec<Step> {
    let dir = (t_end - t0).signum();
    let mut ig = Integrator::new(&mut sys, t0, y0, dir, opts).unwrap();
    let mut steps = Vec::new();
    let mut y_old = y0.to_vec();
    ig.step_until(&mut sys, t_end, |seg, y| {
        steps.push(Step {
            y_old: std::mem::replace(&mut y_old, y.to_vec()),
            y_new: y.to_vec(),
            seg: seg.clone(),
        });
        Ok(())
    })
    .unwrap();
    assert_eq!(
        steps.last().map(|s| s.seg.t1()),
        Some(t_end),
        "ends at t_end"
    );
    steps
}

/// A scalar problem with a closed form `exact(t)` and the sensitivity `growth(t_a, t_b) =
/// Phi(t_b, t_a)` of its flow: the error at every step end within the propagated sum of the
/// local tolerances.
fn check_scalar<S: OdeSystem>(
    opts: Options,
    problem: &str,
    sys: S,
    t_end: f64,
    exact: impl Fn(f64) -> f64,
    growth: impl Fn(f64, f64) -> f64,
) {
    let mut bound = 0.0;
    for s in run(sys, 0.0, &[exact(0.0)], t_end, opts) {
        let (t_a, t_b) = (s.seg.t0, s.seg.t1());
        bound = bound * growth(t_a, t_b) + s.scale(&opts, 0) + ROUNDING * s.magnitude();
        let err = (s.y_new[0] - exact(t_b)).abs();
        assert!(
            err <= bound,
            "{:?} tol {}: {problem}, t {t_b}: error {err:e} > bound {bound:e}",
            opts.method,
            opts.rtol
        );
    }
}

/// `y' = (lambda + mu t) y` from random `(lambda, mu, y0)`, forward and backward.
fn check_linear_scalar(opts: Options) {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..16 {
        let lambda: f64 = rng.gen_range(-2.0..2.0);
        let mu: f64 = rng.gen_range(-0.5..0.5);
        let y0: f64 = rng.gen_range(0.5..2.0);
        let t_end = rng.gen_range(1.0..4.0) * if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
        let exact = |t: f64| y0 * (lambda * t + 0.5 * mu * t * t).exp();
        let sys = move |t: f64, y: &[f64], d: &mut [f64]| d[0] = (lambda + mu * t) * y[0];
        let problem = format!("y' = ({lambda} + {mu} t) y");
        check_scalar(opts, &problem, sys, t_end, exact, |a, b| {
            exact(b) / exact(a)
        });
    }
}

/// The harmonic oscillator from random `(w, A, phi)` over ~10 periods: the error at every
/// step end, and of the dense output inside every step, in the norm `|(y, y'/w)|`.
fn check_oscillator(opts: Options) {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for _ in 0..8 {
        let w: f64 = rng.gen_range(0.5..3.0);
        let amp: f64 = rng.gen_range(0.5..2.0);
        let phi: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
        let exact = |t: f64| [amp * (w * t + phi).cos(), -amp * w * (w * t + phi).sin()];
        let err = |y: &[f64], t: f64| {
            let e = exact(t);
            (y[0] - e[0]).hypot((y[1] - e[1]) / w)
        };
        let sys = move |_t: f64, y: &[f64], d: &mut [f64]| {
            d[0] = y[1];
            d[1] = -w * w * y[0];
        };
        let t_end = 20.0 * std::f64::consts::PI / w;
        let mut bound = 0.0;
        let mut v = [0.0; 2];
        for s in run(sys, 0.0, &exact(0.0), t_end, opts) {
            // |d|_w <= sqrt(2) max(sk_0, sk_1 / w) when sum_i (d_i / sk_i)^2 <= 2.
            let local = 2f64.sqrt() * s.scale(&opts, 0).max(s.scale(&opts, 1) / w);
            let rounding = ROUNDING * s.magnitude().max(s.magnitude() / w);
            for theta in [0.25, 0.5, 0.75] {
                let t = s.seg.t0 + theta * s.seg.h;
                s.seg.eval(t, &mut v);
                let e = err(&v, t);
                let allowed = bound + DENSE_ALLOWANCE * local + rounding;
                assert!(
                    e <= allowed,
                    "{:?} tol {}: w {w}, dense output at {t}: {e:e} > {allowed:e}",
                    opts.method,
                    opts.rtol
                );
            }
            bound += local + rounding;
            let e = err(&s.y_new, s.seg.t1());
            assert!(
                e <= bound,
                "{:?} tol {}: w {w}, t {}: error {e:e} > bound {bound:e}",
                opts.method,
                opts.rtol,
                s.seg.t1()
            );
        }
    }
}

/// Kepler orbits of random eccentricity over 3 periods: energy and angular momentum at every
/// step end within the sum over the steps of `|grad I . d_k|` (Cauchy-Schwarz:
/// `<= sqrt(n sum_i (dI/dy_i sk_i)^2)` when `sum_i (d_i / sk_i)^2 <= n`).
fn check_kepler_invariants(opts: Options) {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..4 {
        let e: f64 = rng.gen_range(0.0..0.7);
        let sys = |_t: f64, y: &[f64], d: &mut [f64]| {
            let r3 = (y[0] * y[0] + y[1] * y[1]).powf(1.5);
            d[0] = y[2];
            d[1] = y[3];
            d[2] = -y[0] / r3;
            d[3] = -y[1] / r3;
        };
        let y0 = [1.0 - e, 0.0, 0.0, ((1.0 + e) / (1.0 - e)).sqrt()];
        let energy = |y: &[f64]| 0.5 * (y[2] * y[2] + y[3] * y[3]) - 1.0 / y[0].hypot(y[1]);
        let momentum = |y: &[f64]| y[0] * y[3] - y[1] * y[2];
        let (e0, l0) = (-0.5, (1.0 - e * e).sqrt());
        let (mut bound_e, mut bound_l) = (0.0, 0.0);
        for s in run(sys, 0.0, &y0, 3.0 * std::f64::consts::TAU, opts) {
            let y = &s.y_new;
            let r3 = y[0].hypot(y[1]).powi(3);
            let grad_e = [y[0] / r3, y[1] / r3, y[2], y[3]];
            let grad_l = [y[3], -y[2], -y[1], y[0]];
            let through = |g: &[f64; 4]| {
                let sum: f64 = (0..4).map(|i| (g[i] * s.scale(&opts, i)).powi(2)).sum();
                let size = |i: usize| s.y_old[i].abs().max(s.y_new[i].abs());
                (4.0 * sum).sqrt() + ROUNDING * (0..4).map(|i| g[i].abs() * size(i)).sum::<f64>()
            };
            bound_e += through(&grad_e);
            bound_l += through(&grad_l);
            let (de, dl) = ((energy(y) - e0).abs(), (momentum(y) - l0).abs());
            let rounding = ROUNDING * (e0.abs() + l0);
            assert!(
                de <= bound_e + rounding && dl <= bound_l + rounding,
                "{:?} tol {}: e {e}, t {}: energy error {de:e} (bound {bound_e:e}), \
                 angular momentum error {dl:e} (bound {bound_l:e})",
                opts.method,
                opts.rtol,
                s.seg.t1()
            );
        }
    }
}

/// `y' = y^2` from 1 to `t = 0.9` (y = 10).
fn check_quadratic(opts: Options) {
    let exact = |t: f64| 1.0 / (1.0 - t);
    let sys = |_t: f64, y: &[f64], d: &mut [f64]| d[0] = y[0] * y[0];
    let growth = |a: f64, b: f64| (exact(b) / exact(a)).powi(2);
    check_scalar(opts, "y' = y^2", sys, 0.9, exact, growth);
}

/// Fixed steps (`h_max = h_init`, tolerances so loose that every step is accepted) on the
/// oscillator `w = 1` over [0, 8]: the observed orders of the solution and the dense output.
fn check_observed_order(pair: &PairUnderTest) {
    let run_fixed = |h: f64| -> (f64, f64) {
        let mut sys = |_t: f64, y: &[f64], d: &mut [f64]| {
            d[0] = y[1];
            d[1] = -y[0];
        };
        let o = Options {
            rtol: 1e6,
            atol: 1e6,
            h_max: h,
            h_init: Some(h),
            method: pair.method,
            ..Default::default()
        };
        let mut ig = Integrator::new(&mut sys, 0.0, &[1.0, 0.0], 1.0, o).unwrap();
        // The error vector's norm: one component alone can pass through zero.
        let err = |y: &[f64], t: f64| (y[0] - t.cos()).hypot(y[1] + t.sin());
        let mut dense_err: f64 = 0.0;
        let mut v = [0.0; 2];
        ig.step_until(&mut sys, 8.0, |seg, _| {
            let tm = seg.t0 + 0.5 * seg.h;
            seg.eval(tm, &mut v);
            dense_err = dense_err.max(err(&v, tm));
            Ok(())
        })
        .unwrap();
        assert_eq!(
            ig.stats().1,
            0,
            "{:?}: a fixed step was rejected",
            pair.method
        );
        (err(ig.y(), 8.0), dense_err)
    };
    let (e1, d1) = run_fixed(0.4);
    let (e2, d2) = run_fixed(0.2);
    let p = (e1 / e2).log2();
    assert!(
        (p - pair.order).abs() <= 0.5,
        "{:?}: observed order {p} ({e1:e} -> {e2:e}), expected {}",
        pair.method,
        pair.order
    );
    let pd = (d1 / d2).log2();
    assert!(
        pd > pair.dense_order,
        "{:?}: dense-output order {pd} ({d1:e} -> {d2:e}), expected > {}",
        pair.method,
        pair.dense_order
    );
}

/// [`integrate_to_outputs`] with this pair: the start at `t0`, then (backward here) the
/// dense output of the steps of the same run, bit for bit; and the blow-up of `y' = y^2` at
/// `t = 1` as an error.
fn check_outputs_and_blow_up(method: Method) {
    let opts = Options {
        method,
        ..Default::default()
    };
    let grow = |_t: f64, y: &[f64], d: &mut [f64]| d[0] = y[0];
    let ts = [0.0, -0.3, -1.0, -2.0];
    let ys = integrate_to_outputs(&mut { grow }, 0.0, &[1.0], &ts, opts).unwrap();
    assert_eq!(ys.len(), ts.len());
    assert_eq!(ys[0], vec![1.0]);
    let steps = run(grow, 0.0, &[1.0], -2.0, opts);
    for (&t, y) in ts.iter().zip(&ys).skip(1) {
        let s = steps.iter().find(|s| s.seg.t1() <= t).unwrap();
        let mut v = [0.0];
        s.seg.eval(t, &mut v);
        assert_eq!(y[0].to_bits(), v[0].to_bits(), "{method:?}: t {t}");
    }
    let mut blow = |_t: f64, y: &[f64], d: &mut [f64]| d[0] = y[0] * y[0];
    let r = integrate_to_outputs(&mut blow, 0.0, &[1.0], &[2.0], opts);
    assert!(r.is_err(), "{method:?}: no error past the blow-up: {r:?}");
}
