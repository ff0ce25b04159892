//! Evenly spaced grids of values, the one definition behind every `LO:HI:N` of the command
//! line (`--periods`, `--obliquities`, `--latitudes`), the case file's `latitudes_deg = [LO,
//! HI, N]` and a sweep's `linear = {..}` / `log = {..}` axes: one bound on the number of
//! points ([`MAX_POINTS`]) and one formula per spacing, with both ends exact.

use crate::error::{Error, Result};

/// Most points of one grid.
pub const MAX_POINTS: usize = 100_000;

/// How the points of a grid are spaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spacing {
    /// Evenly in value: `lo + (hi - lo) i / (n - 1)`.
    Linear,
    /// Evenly in log: `lo (hi / lo)^(i / (n - 1))`, both ends > 0.
    Log,
}

/// A grid `LO:HI:N`: `n` points from `lo` to `hi` inclusive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// First point.
    pub lo: f64,
    /// Last point.
    pub hi: f64,
    /// Number of points, 1 to [`MAX_POINTS`] (1 only when `lo == hi`).
    pub n: usize,
}

impl Grid {
    /// The grid `lo:hi:n`, checked: finite ends, `1 <= n <=` [`MAX_POINTS`], `lo < hi` for
    /// `n >= 2` and `lo == hi` for `n = 1`; the error says what is expected.
    pub fn new(lo: f64, hi: f64, n: usize) -> std::result::Result<Grid, String> {
        let ok = lo.is_finite()
            && hi.is_finite()
            && (1..=MAX_POINTS).contains(&n)
            && if n == 1 { lo == hi } else { lo < hi };
        if ok {
            Ok(Grid { lo, hi, n })
        } else {
            Err(format!(
                "expected LO:HI:N with LO < HI and 2 <= N <= {MAX_POINTS}, or LO = HI and N = 1"
            ))
        }
    }

    /// Parses `LO:HI:N`; `what` names it in the error (a flag, a key).
    pub fn parse(what: &str, spec: &str) -> Result<Grid> {
        let parts: Vec<&str> = spec.split(':').map(str::trim).collect();
        let bad = |m: String| Error::Usage(format!("{what} {spec}: {m}"));
        let [lo, hi, n] = parts.as_slice() else {
            return Err(bad("expected LO:HI:N".into()));
        };
        let num = |s: &str| {
            s.parse::<f64>()
                .map_err(|_| bad(format!("{s:?} is not a number")))
        };
        let n = n
            .parse::<usize>()
            .map_err(|_| bad(format!("N = {n:?} is not a whole number")))?;
        Grid::new(num(lo)?, num(hi)?, n).map_err(bad)
    }

    /// The points, spaced as `spacing` says (the ends exactly `lo` and `hi`).
    pub fn values(&self, spacing: Spacing) -> Vec<f64> {
        match spacing {
            Spacing::Linear => linear(self.lo, self.hi, self.n),
            Spacing::Log => log(self.lo, self.hi, self.n),
        }
    }
}

/// `n` values from `lo` to `hi` inclusive, evenly spaced (n = 1: `lo`); both ends exact.
pub fn linear(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| match i {
            0 => lo,
            _ if i == n - 1 => hi,
            _ => lo + (hi - lo) * i as f64 / (n - 1) as f64,
        })
        .collect()
}

/// `n` values from `lo` to `hi` inclusive (both > 0), evenly spaced in log: `lo (hi /
/// lo)^(i / (n - 1))` (n = 1: `lo`); both ends exact.
pub fn log(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| match i {
            0 => lo,
            _ if i == n - 1 => hi,
            _ => lo * (hi / lo).powf(i as f64 / (n - 1) as f64),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_are_exact_and_steps_even() {
        // Closed forms: linear steps (hi - lo) / (n - 1); log ratios (hi / lo)^(1 / (n - 1)).
        let v = linear(-90.0, 90.0, 181);
        assert_eq!((v[0], v[180], v[90]), (-90.0, 90.0, 0.0));
        assert!(v.windows(2).all(|w| (w[1] - w[0] - 1.0).abs() < 1e-12));
        let p = log(0.3, 3.0, 30);
        assert_eq!((p[0], p[29]), (0.3, 3.0));
        let r = 10f64.powf(1.0 / 29.0);
        assert!(p.windows(2).all(|w| (w[1] / w[0] - r).abs() < 1e-13));
        assert_eq!(linear(5.0, 5.0, 1), vec![5.0]);
    }

    #[test]
    fn malformed_specs_are_refused_with_what_is_expected() {
        for bad in [
            "1:2",
            "a:2:3",
            "1:2:x",
            "2:1:3",
            "1:2:1",
            "1:1:2",
            "0:1:100001",
            "nan:1:3",
        ] {
            let e = Grid::parse("--x", bad).unwrap_err().to_string();
            assert!(e.starts_with(&format!("--x {bad}: ")), "{e}");
        }
        assert_eq!(
            Grid::parse("--x", "0:10:3")
                .unwrap()
                .values(Spacing::Linear),
            [0.0, 5.0, 10.0]
        );
        assert_eq!(Grid::parse("--x", "3:3:1").unwrap().n, 1);
    }
}
