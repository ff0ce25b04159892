//! Many spin axes of one body on one orbit, integrated in lockstep ("lanes").
//!
//! # Method
//! The spin equations of [`super`] (seed paper Eqs. 12-24, in `xi, zeta, chi`) for `L`
//! points that differ only in their spin physics (rotation period, C/MR^2, J2, forced rate)
//! and initial state are one system of `3 L` equations: the orbit of the body is sampled
//! once per stage time for all lanes, and the orbit terms `A, B, Gamma` (Eqs. 16-18),
//! `S0(e) / a^3` (Eq. 15) and the geodetic rate `p_g` are computed once; each lane adds only
//! its rate `R = alpha chi` and the rotation `w x (xi, zeta, chi)`. One adaptive embedded
//! Runge-Kutta pair ([`LANE_METHOD`]) advances all lanes with one step size, the error
//! measured per lane and the step chosen by the worst lane ([`Options::lane_width`] = 3), so
//! every lane meets the tolerance it would meet alone; lanes differ from one-at-a-time runs
//! only through the different step sequence, at the level of the integrator's tolerance
//! (`tests/obliquity_map.rs` checks this on a map).
//!
//! # Validity
//! As [`super::integrate_spin`]; the lanes must belong to one body (same star and planet
//! mass, radius and GR flag), which is what makes the orbit terms shared.

use super::equations::{orbit_rotation_terms, RateLaw, SpinParams, SpinState};
use super::solver::{check_inputs, SpinSample};
use crate::error::{Error, Result};
use crate::integrate::{Integrator, Method, OdeSystem, Options};
use crate::orbit::OrbitHistory;

/// The pair of lockstep runs: Dormand-Prince 5(4). On a stored RD4 orbit (Kepler-62 f, 2
/// Myr, tolerance 1e-10) DOP853 needs 2.6x more right-hand sides per point (350 000 vs
/// 137 000): the step is set by resolving the orbit's fastest forcing (a ~260-yr mode), not
/// by the order.
pub const LANE_METHOD: Method = Method::Dopri5;

/// One point of a lockstep run: its spin parameters and initial state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinLane {
    /// Spin parameters (the body's, with this point's spin physics).
    pub params: SpinParams,
    /// Initial spin state (unit vector).
    pub init: SpinState,
}

/// The lockstep system (see the module docs). The first history error is kept and the
/// derivative made non-finite, as in the one-point solver.
struct LaneSystem<'a> {
    history: &'a mut dyn OrbitHistory,
    body: usize,
    /// The body's parameters (of lane 0) for the shared geodetic rate.
    shared: SpinParams,
    laws: Vec<RateLaw>,
    err: Option<Error>,
}

impl OdeSystem for LaneSystem<'_> {
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        if self.err.is_some() {
            dydt.fill(f64::NAN);
            return;
        }
        let orbit = match self.history.sample(self.body, t) {
            Ok(o) => o,
            Err(e) => {
                self.err = Some(e);
                dydt.fill(f64::NAN);
                return;
            }
        };
        let e = orbit.e();
        let (a, b, gamma) = orbit_rotation_terms(&orbit);
        let one_e2 = 1.0 - e * e;
        let s0_over_a3 = 0.5 / (one_e2 * one_e2.sqrt()) / orbit.a_au.powi(3);
        let shared_w = 2.0 * gamma + self.shared.gr_precession_rad_yr(orbit.a_au, e);
        for (l, law) in self.laws.iter().enumerate() {
            let (xi, zeta, chi) = (y[3 * l], y[3 * l + 1], y[3 * l + 2]);
            let w = law.rate(chi, s0_over_a3) - shared_w;
            dydt[3 * l] = -b * chi + zeta * w;
            dydt[3 * l + 1] = a * chi - xi * w;
            dydt[3 * l + 2] = b * xi - a * zeta;
        }
    }
}

fn usage(message: String) -> Error {
    Error::Usage(format!("integrate_spin_lanes: {message}"))
}

/// Integrates the spins of `lanes` (points of one body `body`) in lockstep from `t0_yr`,
/// sampling each at `t_out_yr`: the samples of lane `l` are element `l` of the result, as
/// [`super::integrate_spin`] would return them for that lane alone, to the integrator's
/// tolerance. `opts.lane_width` is set to 3 here; `opts.max_steps` bounds the steps.
///
/// Errors: those of [`super::integrate_spin`] for any lane, and lanes that do not share
/// the body (star and planet mass, radius, GR flag).
pub fn integrate_spin_lanes(
    history: &mut dyn OrbitHistory,
    body: usize,
    lanes: &[SpinLane],
    t0_yr: f64,
    t_out_yr: &[f64],
    opts: Options,
) -> Result<Vec<Vec<SpinSample>>> {
    let mut out: Vec<Vec<SpinSample>> = vec![Vec::with_capacity(t_out_yr.len()); lanes.len()];
    drive(history, body, lanes, t0_yr, t_out_yr, opts, |sys, t, y| {
        push_outputs(sys, lanes, &mut out, t, y)
    })?;
    Ok(out)
}

/// The smallest and largest obliquity (rad) of each lane over the output times `t_out_yr`:
/// the same runs as [`integrate_spin_lanes`], and the same values as the extremes of its
/// samples' `obliquity_rad`, without storing the samples or computing what a map does not
/// use (psi, the precession rate, the orbit at the output times).
pub fn spin_lanes_obliquity_range(
    history: &mut dyn OrbitHistory,
    body: usize,
    lanes: &[SpinLane],
    t0_yr: f64,
    t_out_yr: &[f64],
    opts: Options,
) -> Result<Vec<(f64, f64)>> {
    let mut range = vec![(f64::INFINITY, f64::NEG_INFINITY); lanes.len()];
    drive(history, body, lanes, t0_yr, t_out_yr, opts, |_, _, y| {
        for (l, r) in range.iter_mut().enumerate() {
            let obliquity = SpinState {
                xi: y[3 * l],
                zeta: y[3 * l + 1],
                chi: y[3 * l + 2],
            }
            .obliquity_rad();
            r.0 = r.0.min(obliquity);
            r.1 = r.1.max(obliquity);
        }
        Ok(())
    })?;
    Ok(range)
}

/// Checks that every lane is valid and belongs to the first lane's body.
fn check_lanes(
    n_bodies: usize,
    body: usize,
    lanes: &[SpinLane],
    t0_yr: f64,
    t_out_yr: &[f64],
    opts: &Options,
) -> Result<()> {
    let Some(first) = lanes.first() else {
        return Ok(());
    };
    for ln in lanes {
        check_inputs(n_bodies, body, &ln.params, ln.init, t0_yr, t_out_yr, opts)?;
        let (p, q) = (&ln.params, &first.params);
        if p.star_mass_msun != q.star_mass_msun
            || p.body_mass_msun != q.body_mass_msun
            || p.radius_au != q.radius_au
            || p.gr != q.gr
        {
            return Err(usage(
                "the lanes must share the body (star and planet mass, radius, GR flag)".into(),
            ));
        }
    }
    Ok(())
}

/// The lockstep integration, calling `record(sys, t, y)` with the state of every lane at
/// each output time (dense output between steps), in order.
fn drive<F>(
    history: &mut dyn OrbitHistory,
    body: usize,
    lanes: &[SpinLane],
    t0_yr: f64,
    t_out_yr: &[f64],
    opts: Options,
    mut record: F,
) -> Result<()>
where
    F: FnMut(&mut LaneSystem<'_>, f64, &[f64]) -> Result<()>,
{
    check_lanes(history.n_bodies(), body, lanes, t0_yr, t_out_yr, &opts)?;
    let (Some(first), Some(&t_end)) = (lanes.first(), t_out_yr.last()) else {
        return Ok(());
    };
    let n_out = t_out_yr.len();
    let dir = if t_end < t0_yr { -1.0 } else { 1.0 };
    let mut opts = opts;
    opts.h_max = opts.h_max.min((t_end - t0_yr).abs());
    opts.lane_width = 3;
    let mut sys = LaneSystem {
        history,
        body,
        shared: first.params,
        laws: lanes.iter().map(|l| l.params.rate_law()).collect(),
        err: None,
    };
    let y0: Vec<f64> = lanes
        .iter()
        .flat_map(|l| [l.init.xi, l.init.zeta, l.init.chi])
        .collect();
    let mut idx = 0;
    while idx < n_out && t_out_yr[idx] == t0_yr {
        record(&mut sys, t0_yr, &y0)?;
        idx += 1;
    }
    if idx == n_out {
        return Ok(());
    }
    let ig = Integrator::new(&mut sys, t0_yr, &y0, dir, opts);
    if let Some(e) = sys.err.take() {
        return Err(e);
    }
    let mut ig = ig?;
    sys.history.release_before(t0_yr);
    let mut steps: u64 = 0;
    let mut yv = vec![0.0; y0.len()];
    while idx < n_out {
        let r = ig.step(&mut sys, t_end);
        if let Some(e) = sys.err.take() {
            return Err(e);
        }
        let t_now = r?;
        crate::interrupt::check(t_now)?;
        steps += 1;
        if steps > opts.max_steps {
            return Err(Error::Integration {
                t_yr: t_now,
                message: format!("more than {} steps", opts.max_steps),
            });
        }
        let Some(seg) = ig.last_segment() else {
            return Err(Error::Integration {
                t_yr: t_now,
                message: "integrator returned no step".into(),
            });
        };
        while idx < n_out && (t_out_yr[idx] - seg.t1()) * dir <= 0.0 {
            seg.eval(t_out_yr[idx], &mut yv);
            record(&mut sys, t_out_yr[idx], &yv)?;
            idx += 1;
        }
        if idx < n_out && (t_end - t_now) * dir <= 0.0 {
            return Err(Error::Integration {
                t_yr: t_now,
                message: "output times not covered by the integration".into(),
            });
        }
        sys.history.release_before(t_now);
    }
    Ok(())
}

/// The samples of every lane at `t` from the lockstep state `y` (one orbit sample).
fn push_outputs(
    sys: &mut LaneSystem<'_>,
    lanes: &[SpinLane],
    out: &mut [Vec<SpinSample>],
    t: f64,
    y: &[f64],
) -> Result<()> {
    let orbit = sys.history.sample(sys.body, t)?;
    let e = orbit.e();
    for (l, ln) in lanes.iter().enumerate() {
        let state = SpinState {
            xi: y[3 * l],
            zeta: y[3 * l + 1],
            chi: y[3 * l + 2],
        };
        let obliquity = state.obliquity_rad();
        out[l].push(SpinSample {
            t_yr: t,
            obliquity_rad: obliquity,
            psi_rad: state.psi_rad(),
            precession_rate_rad_yr: ln.params.precession_rate_rad_yr(orbit.a_au, e, obliquity),
            state,
        });
    }
    Ok(())
}
