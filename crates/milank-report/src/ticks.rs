//! Tick positions and labels of the figures' axes.
//!
//! Linear axes: multiples of a "nice" step m x 10^k with m in {1, 2, 5}; [`linear_ticks`]
//! takes the smallest such step giving at most `max_n` ticks (as many as fit), and
//! [`linear_ticks_at_least`] the largest giving at least `min_n` (a colour bar's >= 5 ticks).
//! Each tick is the double nearest to its decimal value (k m x 10^e is computed as an integer
//! divided or multiplied by an exact power of ten), so the labels are exact decimals.
//!
//! Log axes ([`log_ticks`]): the mantissas {1, 2, 3, 5}, {1, 2, 5} or {1} of each decade (the
//! densest set with at most `max_n` ticks; decades are skipped two, three, five or ten at a
//! time when even {1} has too many), so a 0.3-3 day axis reads 0.3, 0.5, 1, 2, 3. A range
//! too narrow for two such ticks gets linear ticks instead (placed on the log axis).

/// The mantissas of nice linear steps.
const STEP_MANTISSAS: [i64; 3] = [1, 2, 5];

/// m x 10^e as the nearest double (exact integer / exact power of ten, correctly rounded for
/// |e| <= 22).
fn decimal(m: i64, e: i32) -> f64 {
    if e >= 0 {
        m as f64 * 10f64.powi(e)
    } else {
        m as f64 / 10f64.powi(-e)
    }
}

/// The range of multiples k of step (m, e) inside [lo, hi] (with a relative tolerance of
/// 1e-9 of the step at both ends); None for more than a million.
fn multiples(lo: f64, hi: f64, m: i64, e: i32) -> Option<(i64, i64)> {
    let step = decimal(m, e);
    let eps = 1e-9;
    let k0 = (lo / step - eps).ceil();
    let k1 = (hi / step + eps).floor();
    if !(k0.is_finite() && k1.is_finite()) || k1 - k0 > 1e6 {
        return None;
    }
    Some((k0 as i64, k1 as i64))
}

fn count((k0, k1): (i64, i64)) -> usize {
    (k1 - k0 + 1).max(0) as usize
}

fn values((m, e): (i64, i32), (k0, k1): (i64, i64)) -> Vec<f64> {
    (k0..=k1).map(|k| decimal(k * m, e)).collect()
}

/// Candidate nice steps (m, e) with their multiples in [lo, hi], from small to large,
/// around the range's width.
fn steps(lo: f64, hi: f64) -> Vec<((i64, i32), (i64, i64))> {
    let w = (hi - lo).abs().max(f64::MIN_POSITIVE);
    let e0 = w.log10().floor() as i32;
    ((e0 - 8).max(-300)..=(e0 + 2).min(300))
        .flat_map(|e| STEP_MANTISSAS.iter().map(move |&m| (m, e)))
        .filter_map(|(m, e)| Some(((m, e), multiples(lo, hi, m, e)?)))
        .collect()
}

/// Ticks of a linear axis over [lo, hi]: multiples of the smallest nice step with at most
/// `max_n` (>= 2) ticks in the range, but at least two ticks: where that step leaves one,
/// the largest step that gives two or more.
pub fn linear_ticks(lo: f64, hi: f64, max_n: usize) -> Vec<f64> {
    let (lo, hi) = (lo.min(hi), lo.max(hi));
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return if lo.is_finite() { vec![lo] } else { Vec::new() };
    }
    let max_n = max_n.max(2);
    let all = steps(lo, hi);
    let k = match all.iter().position(|(_, r)| count(*r) <= max_n) {
        Some(k) if count(all[k].1) < 2 && k > 0 => k - 1,
        Some(k) => k,
        None => return Vec::new(),
    };
    values(all[k].0, all[k].1)
}

/// Ticks of a linear axis over [lo, hi]: multiples of the largest nice step with at least
/// `min_n` ticks in the range (a colour bar).
pub fn linear_ticks_at_least(lo: f64, hi: f64, min_n: usize) -> Vec<f64> {
    let (lo, hi) = (lo.min(hi), lo.max(hi));
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return if lo.is_finite() { vec![lo] } else { Vec::new() };
    }
    steps(lo, hi)
        .into_iter()
        .rev()
        .find(|(_, r)| count(*r) >= min_n)
        .map(|(s, r)| values(s, r))
        .unwrap_or_default()
}

/// The values m x 10^e in [lo, hi] for the given mantissas, decades e with e % stride == 0.
fn decade_ticks(lo: f64, hi: f64, mantissas: &[i64], stride: i32) -> Vec<f64> {
    let e0 = lo.log10().floor() as i32 - 1;
    let e1 = hi.log10().ceil() as i32 + 1;
    let mut out = Vec::new();
    for e in e0..=e1 {
        if e.rem_euclid(stride) != 0 {
            continue;
        }
        for &m in mantissas {
            let v = decimal(m, e);
            if v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9) {
                out.push(v);
            }
        }
    }
    out
}

/// Ticks of a log axis over [lo, hi] (both > 0), at most `max_n` (the linear ticks of a
/// short range follow [`linear_ticks`]' rule of at least two).
pub fn log_ticks(lo: f64, hi: f64, max_n: usize) -> Vec<f64> {
    let (lo, hi) = (lo.min(hi), lo.max(hi));
    if !(lo > 0.0 && hi.is_finite()) || hi <= lo {
        return if lo > 0.0 && lo.is_finite() {
            vec![lo]
        } else {
            Vec::new()
        };
    }
    let max_n = max_n.max(2);
    let sets: [&[i64]; 3] = [&[1, 2, 3, 5], &[1, 2, 5], &[1]];
    for set in sets {
        let t = decade_ticks(lo, hi, set, 1);
        if t.len() <= max_n {
            if t.len() >= 2 {
                return t;
            }
            break;
        }
    }
    for stride in [2, 3, 5, 10, 20, 50, 100] {
        let t = decade_ticks(lo, hi, &[1], stride);
        if t.len() <= max_n && t.len() >= 2 {
            return t;
        }
    }
    // Less than a decade with fewer than two round log ticks: linear ticks.
    linear_ticks(lo, hi, max_n.min(6))
        .into_iter()
        .filter(|v| *v > 0.0)
        .collect()
}

/// Minor ticks of a log axis: 1..9 x 10^e in [lo, hi] (not drawn when the axis spans more
/// than 6 decades).
pub fn log_minor_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo > 0.0 && hi > lo) || (hi / lo).log10() > 6.0 {
        return Vec::new();
    }
    decade_ticks(lo, hi, &[1, 2, 3, 4, 5, 6, 7, 8, 9], 1)
}

const SUPERSCRIPTS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];

/// A tick label: the shortest decimal of the value for 1e-4 <= |v| < 1e6, else
/// m×10ⁿ with a superscript exponent (10ⁿ when m = 1); minus signs as U+2212.
pub fn format_tick(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v.is_nan() { "NaN".into() } else { "0".into() };
    }
    let a = v.abs();
    let s = if (1e-4..1e6).contains(&a) {
        // The shortest representation that reads back as v (ticks are nearest doubles of
        // short decimals, so this is the decimal).
        format!("{a}")
    } else {
        let e = a.log10().floor() as i32;
        let m = a / 10f64.powi(e);
        let (m, e) = if m >= 9.9999995 { (1.0, e + 1) } else { (m, e) };
        let mut exp = String::new();
        if e < 0 {
            exp.push('⁻');
        }
        for d in e.unsigned_abs().to_string().chars() {
            exp.push(SUPERSCRIPTS[d.to_digit(10).unwrap_or(0) as usize]);
        }
        let mant = format!("{:.6}", m);
        let mant = mant.trim_end_matches('0').trim_end_matches('.');
        if mant == "1" {
            format!("10{exp}")
        } else {
            format!("{mant}×10{exp}")
        }
    };
    if v < 0.0 {
        format!("−{s}")
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Parses a label back (U+2212 minus, m×10ⁿ, 10ⁿ).
    fn parse(label: &str) -> f64 {
        let s = label.replace('−', "-");
        let (sign, s) = match s.strip_prefix('-') {
            Some(r) => (-1.0, r.to_string()),
            None => (1.0, s),
        };
        let (mant, pow) = match s.split_once('×') {
            Some((m, p)) => (m.parse::<f64>().unwrap(), Some(p.to_string())),
            None if s.starts_with("10") && s.chars().nth(2).is_some_and(|c| !c.is_ascii()) => {
                (1.0, Some(s.clone()))
            }
            None => (s.parse::<f64>().unwrap(), None),
        };
        let Some(p) = pow else {
            return sign * mant;
        };
        let digits = p.strip_prefix("10").unwrap();
        let mut e: i32 = 0;
        let mut neg = false;
        for c in digits.chars() {
            if c == '⁻' {
                neg = true;
            } else {
                e = 10 * e + SUPERSCRIPTS.iter().position(|d| *d == c).unwrap() as i32;
            }
        }
        sign * mant * 10f64.powi(if neg { -e } else { e })
    }

    /// Number of multiples of `step` in [lo, hi], counted one by one (the naive oracle).
    fn naive_count(lo: f64, hi: f64, step: f64) -> usize {
        let mut k = (lo / step).floor() - 1.0;
        let mut n = 0;
        while k * step <= hi * (1.0 + 1e-12) + 1e-300 {
            if k * step >= lo - 1e-9 * step {
                n += 1;
            }
            k += 1.0;
        }
        n
    }

    /// The significant digits of a decimal label ("0.05" -> "5", "120" -> "12").
    fn significant(label: &str) -> String {
        let digits: String = label
            .split('×')
            .next()
            .unwrap()
            .chars()
            .filter(|c| c.is_ascii_digit())
            .collect();
        digits
            .trim_start_matches('0')
            .trim_end_matches('0')
            .to_string()
    }

    #[test]
    fn linear_ticks_are_round_minimal_and_in_range() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for _ in 0..2000 {
            let scale = 10f64.powf(rng.gen_range(-6.0..6.0));
            let lo = rng.gen_range(-1.0..1.0) * scale;
            let hi = lo + rng.gen_range(0.01..3.0) * scale;
            let max_n = rng.gen_range(3..12);
            let t = linear_ticks(lo, hi, max_n);
            assert!(t.len() >= 2, "{lo} {hi} {max_n}: {t:?}");
            let step = t[1] - t[0];
            // Equal spacing, inside the range.
            for w in t.windows(2) {
                assert!(((w[1] - w[0]) - step).abs() < 1e-6 * step, "{t:?}");
            }
            assert!(t[0] >= lo - 1e-9 * step && *t.last().unwrap() <= hi + 1e-9 * step);
            // The step is m x 10^e with m in {1, 2, 5}.
            let e = step.log10().floor();
            let m = step / 10f64.powf(e);
            assert!(
                [1.0, 2.0, 5.0, 10.0].iter().any(|c| (m - c).abs() < 1e-6),
                "step {step}"
            );
            let is5 = (m - 5.0).abs() < 1e-6;
            let is2 = (m - 2.0).abs() < 1e-6;
            // Counted naively: the next smaller nice step gives more than max_n ticks; or,
            // where this one gives more than max_n, the next larger gives fewer than two.
            let smaller = step * if is5 { 0.4 } else { 0.5 };
            let larger = step * if is2 { 2.5 } else { 2.0 };
            if t.len() <= max_n {
                assert_eq!(naive_count(lo, hi, step), t.len());
                assert!(
                    naive_count(lo, hi, smaller) > max_n,
                    "{lo} {hi} {max_n} {t:?}"
                );
            } else {
                assert!(naive_count(lo, hi, larger) < 2, "{lo} {hi} {max_n} {t:?}");
            }
            // Every label is an exact short decimal reading back as the tick.
            for v in &t {
                let l = format_tick(*v);
                let back = parse(&l);
                assert!((back - v).abs() <= 1e-12 * step, "{v} -> {l}");
                // A multiple of a nice step: at most the digits of the range plus one.
                assert!(significant(&l).len() <= 7, "{l}");
            }
        }
    }

    #[test]
    fn colour_bar_ticks_at_least_five() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for _ in 0..1000 {
            let scale = 10f64.powf(rng.gen_range(-4.0..4.0));
            let lo = rng.gen_range(-1.0..1.0) * scale;
            let hi = lo + rng.gen_range(0.05..2.0) * scale;
            let t = linear_ticks_at_least(lo, hi, 5);
            // >= 5 and, the step being the largest, fewer than 2.5 x 5 + 2.
            assert!(t.len() >= 5 && t.len() <= 14, "{lo} {hi}: {t:?}");
            for v in &t {
                assert!(significant(&format_tick(*v)).len() <= 7);
            }
        }
        assert_eq!(
            linear_ticks_at_least(0.0, 23.7, 5),
            vec![0.0, 5.0, 10.0, 15.0, 20.0]
        );
    }

    #[test]
    fn log_ticks_read_like_a_paper() {
        assert_eq!(log_ticks(0.27, 3.3, 10), vec![0.3, 0.5, 1.0, 2.0, 3.0]);
        // Five are too many for 4: {1, 2, 5}.
        assert_eq!(log_ticks(0.27, 3.3, 4), vec![0.5, 1.0, 2.0]);
        // Twelve decades in at most 5 ticks: every third decade.
        assert_eq!(log_ticks(1e-6, 1e6, 5), vec![1e-6, 1e-3, 1.0, 1e3, 1e6]);
        // Less than a decade without two round log ticks: linear ones.
        assert_eq!(log_ticks(1.2, 1.8, 8), vec![1.2, 1.4, 1.6, 1.8]);
    }

    #[test]
    fn log_ticks_random_ranges() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for _ in 0..2000 {
            let lo = 10f64.powf(rng.gen_range(-5.0..5.0));
            let hi = lo * 10f64.powf(rng.gen_range(0.05..12.0));
            let max_n = rng.gen_range(4..12);
            let t = log_ticks(lo, hi, max_n);
            // At most max_n, except a sub-decade range's linear ticks (at least two).
            assert!(t.len() >= 2, "{lo} {hi} {max_n}: {t:?}");
            assert!(
                t.len() <= max_n || hi / lo < 10.0,
                "{lo} {hi} {max_n}: {t:?}"
            );
            for w in t.windows(2) {
                assert!(w[1] > w[0]);
            }
            for v in &t {
                assert!(*v >= lo * (1.0 - 1e-9) && *v <= hi * (1.0 + 1e-9));
                let l = format_tick(*v);
                assert!((parse(&l) - v).abs() <= 1e-9 * v, "{v} -> {l}");
                // Round: one significant digit on a decade axis ...
                if (hi / lo) > 10.0 {
                    assert_eq!(significant(&l).len(), 1, "{lo} {hi}: {l}");
                    assert!("1235".contains(&significant(&l)), "{l}");
                }
            }
        }
    }

    #[test]
    fn labels() {
        assert_eq!(format_tick(2.5), "2.5");
        assert_eq!(format_tick(0.3), "0.3");
        assert_eq!(format_tick(100.0), "100");
        assert_eq!(format_tick(-0.00001), "−10⁻⁵");
        assert_eq!(format_tick(2e7), "2×10⁷");
        assert_eq!(format_tick(0.0), "0");
    }
}
