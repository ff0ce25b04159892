//! A star and one planet under tides alone, as a case gives it ([`TideSpec`]): the pair,
//! the model, the locking, the span and the tolerance, checked against
//! [`crate::system::limits`] and run by [`TideSpec::run`] ([`super::evolve::evolve`]).
//! The case reader builds one from a `[tides]` case (`crate::case::tides`); code can build
//! one directly.

use super::evolve::{evolve, LockRule, TideHistory, TideModel};
use super::PairState;
use crate::error::{Error, Result};
use crate::system::limits;

/// The relative tolerance of a tides run unless the case sets one (the library's default
/// elsewhere, `simulate::DEFAULT_TOLERANCE`, and that of the GJ 581 d tests of
/// [`super::evolve`]).
pub const DEFAULT_TOLERANCE: f64 = 1e-10;

/// A star-planet system under tides alone and how to run it.
#[derive(Debug, Clone, PartialEq)]
pub struct TideSpec {
    /// The pair at `t = 0`.
    pub state: PairState,
    /// The tidal model and its parameters.
    pub model: TideModel,
    /// When each body locks.
    pub lock: LockRule,
    /// Length of the run, years ([`limits::TIDE_YEARS`]).
    pub years: f64,
    /// Output interval, years ([`limits::OUTPUT_YEARS`]).
    pub output_years: f64,
    /// Relative tolerance of the integrator ([`limits::TOLERANCE`]).
    pub rel_tol: f64,
}

impl TideSpec {
    /// Checks the span, the tolerance and the geometry (the state and the model's
    /// parameters are checked by [`evolve`] too): the periastron must lie outside both
    /// bodies, `a (1 - e) > R_star + R_planet`.
    pub fn validate(&self) -> Result<()> {
        limits::TIDE_YEARS.check("tides", "years", self.years)?;
        limits::OUTPUT_YEARS.check("tides", "output_years", self.output_years)?;
        limits::TOLERANCE.check("tides", "tolerance", self.rel_tol)?;
        self.state.validate()?;
        let s = &self.state;
        let touch = s.star.radius_au + s.planet.radius_au;
        if s.a_au * (1.0 - s.e) <= touch {
            return Err(Error::Invalid {
                key: "tides.a_au".into(),
                message: format!(
                    "the periastron a (1 - e) = {} au is inside the bodies (R_star + R_planet \
                     = {} au): the pair would touch",
                    crate::error::fmt_number(s.a_au * (1.0 - s.e)),
                    crate::error::fmt_number(touch)
                ),
            });
        }
        self.output_times().map(|_| ())
    }

    /// The output times: `0, dt, 2 dt, ...` up to `years`, and `years` itself when it is
    /// not a multiple of `dt = output_years` (at most [`limits::MAX_OUTPUT_ROWS`] rows).
    pub fn output_times(&self) -> Result<Vec<f64>> {
        let n = (self.years / self.output_years).floor();
        if n.is_nan() || n + 2.0 > limits::MAX_OUTPUT_ROWS {
            return Err(Error::Invalid {
                key: "tides.output_years".into(),
                message: format!(
                    "{} rows (years / output_years) is more than the {} a run may write",
                    crate::error::fmt_number(n + 1.0),
                    crate::error::fmt_number(limits::MAX_OUTPUT_ROWS)
                ),
            });
        }
        let n = n as usize;
        let mut t: Vec<f64> = (0..=n).map(|i| i as f64 * self.output_years).collect();
        // The last multiple may exceed `years` by rounding; the end is `years` exactly.
        while t.last().is_some_and(|&x| x > self.years) {
            t.pop();
        }
        if t.last().is_some_and(|&x| x < self.years) {
            t.push(self.years);
        }
        Ok(t)
    }

    /// Checks and runs the pair to [`TideSpec::output_times`].
    pub fn run(&self) -> Result<TideHistory> {
        self.validate()?;
        let t = self.output_times()?;
        evolve(self.state, &self.model, &self.lock, &t, self.rel_tol)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tides::tests::{gj581d, GJ_Q};

    fn spec(years: f64, output_years: f64) -> TideSpec {
        TideSpec {
            state: gj581d(),
            model: TideModel::Cpl {
                q: GJ_Q,
                equilibrium: crate::tides::cpl::CplEquilibrium::Discrete,
            },
            lock: LockRule::default(),
            years,
            output_years,
            rel_tol: DEFAULT_TOLERANCE,
        }
    }

    #[test]
    fn output_times_end_at_years() {
        assert_eq!(spec(3.0, 1.0).output_times().unwrap(), [0.0, 1.0, 2.0, 3.0]);
        assert_eq!(spec(2.5, 1.0).output_times().unwrap(), [0.0, 1.0, 2.0, 2.5]);
        assert_eq!(spec(0.5, 1.0).output_times().unwrap(), [0.0, 0.5]);
        let t = spec(1e9, 1e5).output_times().unwrap();
        assert_eq!((t.len(), t[10_000]), (10_001, 1e9));
    }

    #[test]
    fn bad_specs_are_refused_by_key() {
        let key = |s: TideSpec| match s.validate() {
            Err(Error::Invalid { key, .. }) => key,
            other => panic!("{other:?}"),
        };
        assert_eq!(key(spec(0.0, 1.0)), "tides.years");
        assert_eq!(key(spec(1.0, -1.0)), "tides.output_years");
        assert_eq!(key(spec(1e12, 1e-3)), "tides.output_years");
        let mut s = spec(1.0, 1.0);
        s.rel_tol = 0.1;
        assert_eq!(key(s), "tides.tolerance");
        let mut s = spec(1.0, 1.0);
        s.state.a_au = 0.0013;
        assert_eq!(key(s), "tides.a_au");
    }
}
