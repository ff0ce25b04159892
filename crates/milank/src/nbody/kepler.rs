//! Kepler drift by universal variables: the exact two-body flow used by the Wisdom-Holman map.
//!
//! # When to use it
//! Whenever a position/velocity pair must be advanced along a Keplerian orbit of gravitational
//! parameter `mu` for a time `dt` of either sign: the drift step of the maps
//! ([`super::maps`]), and any test needing an exact two-body propagator. It works for
//! elliptic, parabolic and hyperbolic orbits; it is robust (converged to machine precision)
//! for every e < 1 and for steps much longer than the orbital period (whole periods are
//! removed first).
//!
//! # Method (Danby 1988, "Fundamentals of Celestial Mechanics", ch. 6.9; Stumpff 1959;
//! Wisdom & Hernandez 2015, MNRAS 453, 3015; Rein & Tamayo 2015, MNRAS 452, 376, Sect. 2.3)
//! With `r0 = |r|`, `eta0 = r.v`, `beta = 2 mu / r0 - v^2` (= mu / a) and
//! `zeta0 = mu - beta r0`, the Stumpff functions `c_n(z)` and the Stiefel functions
//! `G_n(beta, s) = s^n c_n(beta s^2)` give, for the universal anomaly `s`,
//!
//! ```text
//! t(s) = r0 G1 + eta0 G2 + mu G3            (universal Kepler equation, t(s) = dt)
//! r(s) = r0 G0 + eta0 G1 + mu G2 = dt/ds    (> 0, so t(s) is monotone)
//! f - 1 = -mu G2 / r0,   g = r0 G1 + eta0 G2,
//! fdot = -mu G1 / (r0 r),   gdot - 1 = -mu G2 / r,
//! r' = r + (f - 1) r + g v,   v' = v + fdot r + (gdot - 1) v.
//! ```
//!
//! The equation `t(s) = dt` is solved in stages:
//! 1. bound orbits: `dt` is reduced modulo the period to `|dt| <= P/2` (exact for the flow);
//! 2. Newton's method from a second-order series guess (short steps) or from an
//!    eccentric-anomaly guess (steps longer than [`LONG_STEP_FRACTION`] of a period), at most
//!    [`NEWTON_MAX_ITER`] iterations, stopping when an iterate repeats (converged to the last
//!    bit, including 2-cycles);
//! 3. if Newton has not converged: Laguerre-Conway (Conway 1986, Celest. Mech. 39, 199, with
//!    n = 5), at most [`LAGUERRE_MAX_ITER`] iterations;
//! 4. if that fails too: bisection on a guaranteed bracket (from `r_min <= r <= r_max`, or
//!    `|dE| <= |dM| + 2 e` for ellipses), at most [`BISECTION_MAX_ITER`] halvings.
//!
//! A NaN guard leaves the state untouched and reports [`KeplerStatus::NonFinite`] when the
//! input or the result is not finite.
//!
//! # Stumpff functions
//! `c0 = cos x`, `c1 = sin x / x`, `c2 = (1 - cos x)/x^2`, `c3 = (x - sin x)/x^3` with
//! `x = sqrt(z)` (hyperbolic functions for z < 0). For `|z| <= 1` they are summed as series
//! to 1e-17 (no cancellation); beyond, the closed forms are used (there `1 - cos x` and
//! `x - sin x` are no longer small, so no precision is lost).
//!
//! # Validity
//! Exact two-body motion up to rounding. Accuracy is limited only by the conditioning of the
//! orbit: for e -> 1 near pericentre the relative error grows like eps / (1 - e).

use crate::elements::{dot, Vec3};
use std::f64::consts::TAU;

/// Maximum Newton iterations before falling back to Laguerre-Conway.
pub const NEWTON_MAX_ITER: usize = 24;
/// Maximum Laguerre-Conway iterations before falling back to bisection.
pub const LAGUERRE_MAX_ITER: usize = 48;
/// Maximum bisection halvings (a bracket of relative width 1 needs about 53).
pub const BISECTION_MAX_ITER: usize = 200;
/// Steps longer than this fraction of the period start Newton from an eccentric-anomaly
/// guess instead of the short-step series.
pub const LONG_STEP_FRACTION: f64 = 0.125;

/// Which stage of the solver produced the result.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeplerStatus {
    /// `dt == 0`: nothing to do.
    Zero,
    /// Newton's method converged.
    Newton,
    /// Newton failed; Laguerre-Conway converged.
    LaguerreConway,
    /// Both iterations failed; bisection on a bracket converged.
    Bisection,
    /// The input or the result was not finite (or `mu <= 0`, `r = 0`): state left untouched.
    NonFinite,
}

impl KeplerStatus {
    /// True unless the drift was refused ([`KeplerStatus::NonFinite`]).
    pub fn is_ok(self) -> bool {
        self != KeplerStatus::NonFinite
    }
}

/// 1/n! for n = 0..=24.
const INV_FACT: [f64; 25] = {
    let mut t = [1.0f64; 25];
    let mut n = 1;
    while n < 25 {
        t[n] = t[n - 1] / n as f64;
        n += 1;
    }
    t
};

/// Number of series terms for `c2`, `c3` at `|z| <= 1`: the last one is z^9/21! < 2e-20.
const SERIES_TERMS: usize = 10;
/// Below this |z| the series needs only [`SMALL_Z_TERMS`] terms: 0.1^6 / 15! < 1e-18.
const SMALL_Z: f64 = 0.1;
const SMALL_Z_TERMS: usize = 7;

/// Series coefficients `(+-1)^k / (2k + n)!` with the sign of `(-z)^k` folded into Horner.
const fn series(n: usize) -> [f64; SERIES_TERMS] {
    let mut c = [0.0; SERIES_TERMS];
    let mut k = 0;
    while k < SERIES_TERMS {
        c[k] = INV_FACT[2 * k + n];
        k += 1;
    }
    c
}
const fn truncate(c: [f64; SERIES_TERMS]) -> [f64; SMALL_Z_TERMS] {
    let mut t = [0.0; SMALL_Z_TERMS];
    let mut k = 0;
    while k < SMALL_Z_TERMS {
        t[k] = c[k];
        k += 1;
    }
    t
}
const C2_FULL: [f64; SERIES_TERMS] = series(2);
const C3_FULL: [f64; SERIES_TERMS] = series(3);
const C2_SMALL: [f64; SMALL_Z_TERMS] = truncate(C2_FULL);
const C3_SMALL: [f64; SMALL_Z_TERMS] = truncate(C3_FULL);

/// `sum_k c[k] (-z)^k` by Horner (fixed length: unrolled by the compiler).
#[inline(always)]
fn horner<const K: usize>(z: f64, c: &[f64; K]) -> f64 {
    let mut acc = c[K - 1];
    let mut k = K - 1;
    while k > 0 {
        k -= 1;
        acc = c[k] - z * acc;
    }
    acc
}

/// Stumpff functions `[c0, c1, c2, c3]` of `z`.
#[inline]
pub fn stumpff(z: f64) -> [f64; 4] {
    let az = z.abs();
    if az <= 1.0 {
        // c2 = sum_k (-z)^k / (2k+2)!, c3 = sum_k (-z)^k / (2k+3)! by Horner, with fewer
        // terms for the small |z| of ordinary WH steps (z = (n dt)^2 ~ 0.1).
        let (c2, c3) = if az <= SMALL_Z {
            (horner(z, &C2_SMALL), horner(z, &C3_SMALL))
        } else {
            (horner(z, &C2_FULL), horner(z, &C3_FULL))
        };
        let c1 = 1.0 - z * c3;
        let c0 = 1.0 - z * c2;
        [c0, c1, c2, c3]
    } else if z > 0.0 {
        let x = z.sqrt();
        let (s, c) = x.sin_cos();
        [c, s / x, (1.0 - c) / z, (x - s) / (z * x)]
    } else {
        let x = (-z).sqrt();
        let ex = x.exp();
        let sh = 0.5 * (ex - 1.0 / ex);
        let ch = 0.5 * (ex + 1.0 / ex);
        [ch, sh / x, (ch - 1.0) / (-z), (sh - x) / (-z * x)]
    }
}

/// Stiefel functions `[G0, G1, G2, G3]` of `(beta, s)`: `G_n = s^n c_n(beta s^2)`.
#[inline]
pub fn stiefel(beta: f64, s: f64) -> [f64; 4] {
    let s2 = s * s;
    let c = stumpff(beta * s2);
    [c[0], c[1] * s, c[2] * s2, c[3] * s2 * s]
}

/// Invariants of the orbit needed by the universal Kepler equation.
struct Orbit0 {
    mu: f64,
    r0: f64,
    eta0: f64,
    zeta0: f64,
    beta: f64,
}

impl Orbit0 {
    /// `t(s) - dt` and its first two derivatives, and the G functions at `s`. Written with
    /// `G1 = s - beta G3`, `G0 = 1 - beta G2` so that `t(s) = r0 s + eta0 G2 + zeta0 G3`
    /// avoids cancelling large terms.
    #[inline]
    fn eval(&self, s: f64, dt: f64) -> (f64, f64, f64, [f64; 4]) {
        let g = stiefel(self.beta, s);
        let f = self.r0 * s + self.eta0 * g[2] + self.zeta0 * g[3] - dt;
        let fp = self.r0 + self.eta0 * g[1] + self.zeta0 * g[2];
        let fpp = self.eta0 * g[0] + self.zeta0 * g[1];
        (f, fp, fpp, g)
    }

    /// One Newton step in the rearranged form
    /// `s' = (s (eta0 G1 + zeta0 G2) - eta0 G2 - zeta0 G3 + dt) / (r0 + eta0 G1 + zeta0 G2)`,
    /// algebraically `s - t(s)/t'(s)` but free of the `r0 s - r0 s` cancellation, so the
    /// iteration settles on a fixed point (or a 2-cycle) at the last bit.
    #[inline]
    fn newton(&self, s: f64, dt: f64) -> (f64, [f64; 4]) {
        let g = stiefel(self.beta, s);
        let q = self.eta0 * g[1] + self.zeta0 * g[2];
        let s_new = (s * q - self.eta0 * g[2] - self.zeta0 * g[3] + dt) / (self.r0 + q);
        (s_new, g)
    }
}

/// Relative change of `s` below which an iteration is taken as converged even if it keeps
/// hopping between neighbouring floating-point values.
const S_TOL: f64 = 4.0 * f64::EPSILON;

/// Advances `(r, v)` along the Keplerian orbit of gravitational parameter `mu` (au^3/yr^2
/// in the library, any consistent units work) by `dt` (either sign). Returns which solver
/// stage converged; on [`KeplerStatus::NonFinite`] `(r, v)` are unchanged.
#[inline]
pub fn kepler_drift(mu: f64, r: &mut Vec3, v: &mut Vec3, dt: f64) -> KeplerStatus {
    drift_staged(mu, r, v, dt, KeplerStatus::Newton)
}

/// [`kepler_drift`] starting at solver stage `first` (Newton, LaguerreConway or Bisection):
/// lets the tests exercise each fallback on its own.
fn drift_staged(mu: f64, r: &mut Vec3, v: &mut Vec3, dt: f64, first: KeplerStatus) -> KeplerStatus {
    if dt == 0.0 {
        return KeplerStatus::Zero;
    }
    let r0 = dot(*r, *r).sqrt();
    let v2 = dot(*v, *v);
    let eta0 = dot(*r, *v);
    let finite = mu.is_finite() && r0.is_finite() && v2.is_finite() && dt.is_finite();
    if !finite || mu <= 0.0 || r0 <= 0.0 {
        return KeplerStatus::NonFinite;
    }
    let beta = 2.0 * mu / r0 - v2;
    let orb = Orbit0 {
        mu,
        r0,
        eta0,
        zeta0: mu - beta * r0,
        beta,
    };
    let red = orb.reduced(dt);
    // Stage 2: Newton, then the fallbacks (each from its own start).
    let mut solved = None;
    if first == KeplerStatus::Newton {
        solved = orb.solve_newton(red.initial_guess(&orb), red.dt_yr);
    }
    if solved.is_none() && first != KeplerStatus::Bisection {
        solved = orb.solve_laguerre_conway(&red);
    }
    if solved.is_none() {
        solved = orb.solve_bisection(&red, v2);
    }
    let Some((s, status, g_at_s)) = solved else {
        return KeplerStatus::NonFinite;
    };
    let gfun = g_at_s.unwrap_or_else(|| stiefel(beta, s));
    if orb.apply_f_and_g(gfun, r, v) {
        status
    } else {
        KeplerStatus::NonFinite
    }
}

/// The drift time with whole periods of a bound orbit removed (stage 1), with what the
/// guesses need.
struct ReducedStep {
    /// The drift time less whole periods, yr.
    dt_yr: f64,
    /// More than [`LONG_STEP_FRACTION`] of a period is left: the elliptic guess serves.
    long_step: bool,
    /// `sqrt(beta)` (0 for an unbound orbit).
    sqrt_beta: f64,
    /// `beta^(3/2) / mu` (0 for an unbound orbit).
    mean_motion: f64,
}

impl ReducedStep {
    /// The first guess of `s`: the elliptic one for long steps, else the third-order series
    /// inversion of `t(s) = r0 s + eta0 s^2/2 + zeta0 s^3/6 + ...`. The series is only
    /// meaningful while its correction is small (long hyperbolic steps can flip its sign);
    /// otherwise it starts from the first-order `dt / r0`.
    #[inline(always)]
    fn initial_guess(&self, orb: &Orbit0) -> f64 {
        if self.long_step {
            return elliptic_guess(orb, self.sqrt_beta, self.mean_motion, self.dt_yr);
        }
        let (r0, eta0) = (orb.r0, orb.eta0);
        let u = self.dt_yr / r0;
        let w = u / r0;
        let m = 1.0 - 0.5 * w * (eta0 - u * (eta0 * eta0 / r0 - orb.zeta0 / 3.0));
        if (0.5..=1.5).contains(&m) {
            u * m
        } else {
            u
        }
    }
}

/// A solved universal anomaly: `s`, the stage that found it and, when that stage had them,
/// the G functions at `s`.
type Solved = (f64, KeplerStatus, Option<[f64; 4]>);

impl Orbit0 {
    /// Stage 1: removes whole periods of a bound orbit from `dt`.
    #[inline(always)]
    fn reduced(&self, dt: f64) -> ReducedStep {
        let mut red = ReducedStep {
            dt_yr: dt,
            long_step: false,
            sqrt_beta: 0.0,
            mean_motion: 0.0,
        };
        if self.beta > 0.0 {
            red.sqrt_beta = self.beta.sqrt();
            red.mean_motion = self.beta * red.sqrt_beta / self.mu;
            let period = TAU / red.mean_motion;
            if dt.abs() > 0.5 * period {
                red.dt_yr = dt - (dt / period).round() * period;
            }
            red.long_step = red.dt_yr.abs() > LONG_STEP_FRACTION * period;
        }
        red
    }

    /// Stage 2: Newton from `s`, at most [`NEWTON_MAX_ITER`] steps; a 2-cycle between
    /// neighbouring values counts as converged.
    #[inline(always)]
    fn solve_newton(&self, mut s: f64, dt: f64) -> Option<Solved> {
        let mut s_prev = f64::NAN;
        for _ in 0..NEWTON_MAX_ITER {
            let (s_new, g) = self.newton(s, dt);
            if !s_new.is_finite() {
                return None;
            }
            if s_new == s || (s_new - s).abs() <= S_TOL * s.abs() {
                // Converged: keep s (a change below 4 ulp) and the G functions at s.
                return Some((s, KeplerStatus::Newton, Some(g)));
            }
            if s_new == s_prev {
                return Some((s_new, KeplerStatus::Newton, None));
            }
            s_prev = s;
            s = s_new;
        }
        None
    }

    /// Stage 3: Laguerre-Conway (n = 5) from the elliptic guess (bound) or `dt / r0`.
    #[inline(never)]
    fn solve_laguerre_conway(&self, red: &ReducedStep) -> Option<Solved> {
        const N: f64 = 5.0;
        let dt = red.dt_yr;
        let mut s = if self.beta > 0.0 {
            elliptic_guess(self, red.sqrt_beta, red.mean_motion, dt)
        } else {
            dt / self.r0
        };
        let mut s_prev = f64::NAN;
        for _ in 0..LAGUERRE_MAX_ITER {
            let (f, fp, fpp, _) = self.eval(s, dt);
            let disc = ((N - 1.0) * (N - 1.0) * fp * fp - N * (N - 1.0) * f * fpp)
                .abs()
                .sqrt();
            let den = fp + disc.copysign(fp);
            let s_new = s - N * f / den;
            if !s_new.is_finite() {
                return None;
            }
            if s_new == s || s_new == s_prev || (s_new - s).abs() <= S_TOL * s.abs() {
                return Some((s_new, KeplerStatus::LaguerreConway, None));
            }
            s_prev = s;
            s = s_new;
        }
        None
    }

    /// Stage 4: bisection on a guaranteed bracket (t(s) is increasing since r > 0).
    #[inline(never)]
    fn solve_bisection(&self, red: &ReducedStep, v2: f64) -> Option<Solved> {
        let dt = red.dt_yr;
        let (mut lo, mut hi) = bracket(self, red.sqrt_beta, red.mean_motion, dt, v2)?;
        for _ in 0..BISECTION_MAX_ITER {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            let (f, _, _, _) = self.eval(mid, dt);
            if f.is_nan() {
                break;
            }
            if f > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let s = 0.5 * (lo + hi);
        s.is_finite().then_some((s, KeplerStatus::Bisection, None))
    }

    /// Moves `(r, v)` by the f and g functions of the G functions at the solved `s`; false
    /// (and `(r, v)` unchanged) when a coefficient is not finite.
    #[inline(always)]
    fn apply_f_and_g(&self, gfun: [f64; 4], r: &mut Vec3, v: &mut Vec3) -> bool {
        let (mu, r0, eta0) = (self.mu, self.r0, self.eta0);
        let [g0, g1, g2, _g3] = gfun;
        let rn = r0 * g0 + eta0 * g1 + mu * g2;
        let fm1 = -mu * g2 / r0;
        let g = r0 * g1 + eta0 * g2;
        let fdot = -mu * g1 / (r0 * rn);
        // gdot - 1 from the Lagrange identity f gdot - fdot g = 1 when f is not small: keeps
        // the rounding of the four coefficients consistent (angular momentum and, to first
        // order, energy), instead of rounding each independently.
        let f = 1.0 + fm1;
        let gdm1 = if f > 0.5 {
            (fdot * g - fm1) / f
        } else {
            -mu * g2 / rn
        };
        if !(fm1.is_finite() && g.is_finite() && fdot.is_finite() && gdm1.is_finite()) {
            return false;
        }
        let (r_old, v_old) = (*r, *v);
        for k in 0..3 {
            r[k] += fm1 * r_old[k] + g * v_old[k];
            v[k] += fdot * r_old[k] + gdm1 * v_old[k];
        }
        true
    }
}

/// Universal-anomaly guess for an ellipse from the eccentric anomaly: solves the Kepler
/// equation in differences, `dM = x + e sinE0 (1 - cos x) - e cosE0 sin x`, for `x = dE` by a
/// few safeguarded Newton steps, and returns `s = x / sqrt(beta)`.
fn elliptic_guess(orb: &Orbit0, sqrt_beta: f64, mean_motion: f64, dt: f64) -> f64 {
    const GUESS_ITER: usize = 6;
    let ec0 = 1.0 - orb.r0 * orb.beta / orb.mu; // e cos E0
    let es0 = orb.eta0 * sqrt_beta / orb.mu; // e sin E0
    let dm = mean_motion * dt;
    let mut x = dm;
    for _ in 0..GUESS_ITER {
        let (sx, cx) = x.sin_cos();
        let f = x + es0 * (1.0 - cx) - ec0 * sx - dm;
        let fp = 1.0 - ec0 * cx + es0 * sx; // = r / a > 0
        let step = f / fp.max(1e-3);
        x -= step.clamp(-1.0, 1.0);
    }
    x / sqrt_beta
}

/// A bracket `[lo, hi]` of the root of `t(s) = dt`.
fn bracket(orb: &Orbit0, sqrt_beta: f64, mean_motion: f64, dt: f64, v2: f64) -> Option<(f64, f64)> {
    let h2 = (orb.r0 * orb.r0 * v2 - orb.eta0 * orb.eta0).max(0.0);
    let (a, b) = if orb.beta > 0.0 {
        // |dE| <= |dM| + 2e with e <= 1, and s = dE / sqrt(beta).
        let smax = (mean_motion * dt.abs() + 2.0) / sqrt_beta;
        (0.0, smax)
    } else {
        // r >= q (pericentre distance) so |s| <= |dt| / q.
        let p = h2 / orb.mu;
        let e = (1.0 - p * orb.beta / orb.mu).max(0.0).sqrt();
        let q = p / (1.0 + e);
        if q.is_nan() || q <= 0.0 {
            return None;
        }
        (0.0, dt.abs() / q)
    };
    let (lo, hi) = if dt >= 0.0 { (a, b) } else { (-b, -a) };
    if lo.is_finite() && hi.is_finite() {
        Some((lo, hi))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::{norm, sub};

    /// Each fallback stage alone reaches the Newton result (to rounding).
    #[test]
    fn fallback_stages_agree_with_newton() {
        let mu = 39.476_926_421_373;
        let cases: [(Vec3, Vec3, f64); 5] = [
            ([1.0, 0.1, 0.0], [0.5, 6.3, 0.2], 0.03),
            ([0.3, -0.2, 0.1], [3.0, 9.0, -1.0], 0.7),
            ([2.0, 0.0, 0.0], [0.0, 1.0, 0.3], -5.0),
            ([1.0, 0.0, 0.0], [0.0, 10.0, 0.0], 2.0), // hyperbolic
            ([0.05, 0.0, 0.0], [0.0, 39.0, 0.0], 0.4), // e ~ 0.93 ellipse, long step
        ];
        for (r0, v0, dt) in cases {
            let (mut rn, mut vn) = (r0, v0);
            let st0 = drift_staged(mu, &mut rn, &mut vn, dt, KeplerStatus::Newton);
            assert_eq!(st0, KeplerStatus::Newton, "{r0:?} {v0:?} {dt}");
            for stage in [KeplerStatus::LaguerreConway, KeplerStatus::Bisection] {
                let (mut r, mut v) = (r0, v0);
                let st = drift_staged(mu, &mut r, &mut v, dt, stage);
                assert_eq!(st, stage, "{r0:?} {v0:?} {dt}");
                let er = norm(sub(r, rn)) / norm(rn);
                let ev = norm(sub(v, vn)) / norm(vn);
                assert!(er < 1e-12 && ev < 1e-12, "{stage:?}: {er:.2e} {ev:.2e}");
            }
        }
    }
}
