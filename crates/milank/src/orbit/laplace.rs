//! Laplace coefficients b_s^(j)(alpha) and their first four alpha-derivatives.
//!
//! # Definition
//! Murray & Dermott (1999, *Solar System Dynamics*, eq. 6.67):
//!
//! ```text
//! b_s^(j)(alpha) = (1/pi) Int_0^{2 pi} cos(j psi) / (1 - 2 alpha cos psi + alpha^2)^s dpsi
//! ```
//!
//! # Method
//! The hypergeometric power series of Murray & Dermott (1999, eq. 6.68),
//!
//! ```text
//! b_s^(j)(alpha) = 2 [prod_{k=1..j} (s+k-1)/k] alpha^j  sum_{n>=0} c_n alpha^(2n),
//! c_0 = 1,  c_n = c_{n-1} (s+n-1)(s+j+n-1) / (n (j+n)),
//! ```
//!
//! differentiated term by term: the m-th derivative is
//! `2 [prod] sum_n c_n (j+2n)(j+2n-1)...(j+2n-m+1) alpha^(j+2n-m)`.
//! For `s > 0` and `0 <= alpha < 1` every term of every one of these five series is
//! non-negative, so the sums suffer no cancellation: rounding error stays at a few ulps
//! (relative) whatever the number of terms. The series is slow near alpha = 1 (about 600
//! terms at alpha = 0.95 for s = 9/2), but each term costs a handful of flops and the
//! coefficients are needed once per planet pair (alpha is constant in secular theory), so
//! the cost (microseconds) is irrelevant.
//!
//! Summation stops when a rigorous bound on the remaining tail of *each* of the five series
//! is below `1e-17` of its partial sum. The bound is geometric: from term n on, the ratio of
//! successive terms of series m is at most
//! `alpha^2 * max(1, (s+n)(s+j+n)/((n+1)(j+n+1))) * prod_{i<m} (j+2n+2-i)/(j+2n-i)`,
//! because each of the two hypergeometric factors tends to 1 monotonically (from above for
//! s >= 1, from below for s < 1) and the falling-factorial ratio decreases with n.
//!
//! # Accuracy
//! Relative error of a few 1e-16 for every returned quantity (all are positive for
//! alpha > 0; at alpha = 0 the exact zeros are returned as 0). `tests/laplace.rs` checks
//! the values and derivatives against an independent trapezoid-rule quadrature of the
//! integral (and of its analytic alpha-derivatives), the closed form in terms of the
//! complete elliptic integral K, the Murray & Dermott derivative recurrences (eqs.
//! 6.70-6.71) and the Brouwer & Clemence / Murray & Dermott recurrences in j and s,
//! with the criterion `|err| <= 1e-12 * |value|` for alpha <= 0.95.
//!
//! # Domain
//! `s > 0` (the code uses half-integers 1/2 ... 9/2), integer `j >= 0`, `0 <= alpha < 1`.
//! Outside it (alpha < 0, alpha >= 1, NaN, s <= 0) debug builds fail a `debug_assert!`;
//! release builds return NaN (never panic, never loop forever). The number of terms grows
//! like `1/(1 - alpha)`: about 6e3 at alpha = 0.995.
//!
//! # Sources
//! - Murray, C. D. & Dermott, S. F. 1999, *Solar System Dynamics* (CUP), Sect. 6.4,
//!   eqs. 6.67-6.71.
//! - Brouwer, D. & Clemence, G. M. 1961, *Methods of Celestial Mechanics*, ch. 15.

/// Tail tolerance: stop when the bounded remainder is below this fraction of the sum.
const TAIL_TOL: f64 = 1e-17;

/// Hard cap on the number of series terms (reached only for alpha extremely close to 1,
/// about 1 - 1e-5; the result is then still returned, with a truncation error that grows
/// as alpha -> 1).
const MAX_TERMS: usize = 2_000_000;

/// Laplace coefficient b_s^(j)(alpha) (Murray & Dermott 1999, eq. 6.67), dimensionless.
///
/// `s > 0` (half-integer in this crate), `j >= 0`, `0 <= alpha < 1` (alpha = ratio of the
/// smaller to the larger semi-major axis). Relative error a few 1e-16 (see module docs).
/// Outside the domain: `debug_assert!` in debug builds, NaN in release builds.
#[inline]
pub fn laplace_coefficient(s: f64, j: u32, alpha: f64) -> f64 {
    series::<1>(s, j, alpha)[0]
}

/// `[b, db/dalpha, d2b/dalpha2, d3b/dalpha3, d4b/dalpha4]` of b_s^(j)(alpha)
/// (Murray & Dermott 1999, eqs. 6.67-6.68, differentiated term by term).
///
/// Same domain and accuracy as [`laplace_coefficient`].
pub fn laplace_coefficient_derivs(s: f64, j: u32, alpha: f64) -> [f64; 5] {
    series::<5>(s, j, alpha)
}

/// Falling factorial e (e-1) ... (e-m+1) as f64 (1 for m = 0); zero when e < m.
#[inline]
fn falling(e: u64, m: usize) -> f64 {
    let mut r = 1.0;
    for i in 0..m as u64 {
        if e < i {
            return 0.0;
        }
        r *= (e - i) as f64;
    }
    r
}

/// The first `M` (1..=5) series of the module docs: derivatives 0..M-1 of b_s^(j)(alpha).
fn series<const M: usize>(s: f64, j: u32, alpha: f64) -> [f64; M] {
    let in_domain = s > 0.0 && s.is_finite() && (0.0..1.0).contains(&alpha);
    debug_assert!(
        in_domain,
        "laplace coefficient outside its domain: s = {s}, j = {j}, alpha = {alpha}"
    );
    if !in_domain {
        return [f64::NAN; M];
    }

    // Prefactor 2 prod_{k=1..j} (s+k-1)/k (M&D 6.68).
    let mut pre = 2.0;
    for k in 1..=j {
        pre *= (s + f64::from(k) - 1.0) / f64::from(k);
    }
    if alpha == 0.0 {
        return series_at_zero(pre, s, j);
    }
    let j64 = u64::from(j);
    let jf = f64::from(j);
    let a2 = alpha * alpha;
    let mut sum = [0.0_f64; M];
    // pw[m] = alpha^(j + 2n - m) once j + 2n >= m (set lazily, then multiplied by alpha^2).
    let mut pw = [0.0_f64; M];
    let mut have_pw = [false; M];
    let mut c = 1.0_f64;
    let mut n: u64 = 0;
    loop {
        let e = j64 + 2 * n;
        for m in 0..M {
            if e < m as u64 {
                continue;
            }
            if have_pw[m] {
                pw[m] *= a2;
            } else {
                pw[m] = alpha.powi((e - m as u64) as i32);
                have_pw[m] = true;
            }
            sum[m] += c * falling(e, m) * pw[m];
        }
        // Next coefficient and the tail bound for every series (module docs).
        n += 1;
        let nf = n as f64;
        let cr = (s + nf - 1.0) * (s + jf + nf - 1.0) / (nf * (jf + nf));
        c *= cr;
        let next = NextTerm {
            e: j64 + 2 * n,
            c,
            cr,
            alpha,
        };
        if next.every_tail_below_tolerance(&sum, &pw, &have_pw) || n as usize >= MAX_TERMS {
            break;
        }
    }
    for v in sum.iter_mut() {
        *v *= pre;
    }
    sum
}

/// The series at alpha = 0: only the term with exponent j + 2n = m survives in the m-th
/// derivative (D^m alpha^m = m!).
fn series_at_zero<const M: usize>(pre: f64, s: f64, j: u32) -> [f64; M] {
    let j64 = u64::from(j);
    let jf = f64::from(j);
    let mut sum = [0.0_f64; M];
    let mut c = 1.0;
    let mut n = 0u64;
    for (m, out) in sum.iter_mut().enumerate() {
        let m = m as u64;
        if m < j64 || !(m - j64).is_multiple_of(2) {
            continue;
        }
        let target = (m - j64) / 2;
        while n < target {
            n += 1;
            let nf = n as f64;
            c *= (s + nf - 1.0) * (s + jf + nf - 1.0) / (nf * (jf + nf));
        }
        *out = pre * c * falling(m, m as usize);
    }
    sum
}

/// The next term of the series: its exponent `e = j + 2n`, coefficient `c` and the ratio
/// `cr` of `c` to the previous one.
struct NextTerm {
    e: u64,
    c: f64,
    cr: f64,
    alpha: f64,
}

impl NextTerm {
    /// Whether every series has started and has a geometric tail bound (module docs) below
    /// [`TAIL_TOL`] of its sum; `pw[m]` is the last power of alpha series `m` used.
    fn every_tail_below_tolerance<const M: usize>(
        &self,
        sum: &[f64; M],
        pw: &[f64; M],
        have_pw: &[bool; M],
    ) -> bool {
        let a2 = self.alpha * self.alpha;
        let e_next = self.e;
        let mut done = true;
        for m in 0..M {
            if e_next < m as u64 {
                // Series m has not started yet.
                done = false;
                continue;
            }
            // Bound on every later ratio term(n'+1)/term(n'), n' >= n.
            let mut ffr = 1.0;
            for i in 0..m as u64 {
                ffr *= (e_next + 2 - i) as f64 / (e_next - i) as f64;
            }
            let rho = a2 * self.cr.max(1.0) * ffr;
            if rho >= 1.0 {
                done = false;
                continue;
            }
            let pw_next = if have_pw[m] {
                pw[m] * a2
            } else {
                self.alpha.powi((e_next - m as u64) as i32)
            };
            let next = self.c * falling(e_next, m) * pw_next;
            if next > TAIL_TOL * (1.0 - rho) * sum[m] {
                done = false;
            }
        }
        done
    }
}
