//! Cassini states of a spin axis forced by one inclination mode (seed paper Section 2.3).
//!
//! # Problem
//!
//! An orbit whose pole precesses uniformly at rate `s` (rad/yr) on a cone of half-angle `I`
//! about a fixed pole `k` (one Laplace-Lagrange inclination mode), and a spin axis with
//! precession constant `alpha > 0` (rad/yr, seed paper Eq. 29,
//! [`SpinParams::precession_constant_rad_yr`](crate::spin::SpinParams::precession_constant_rad_yr)).
//! In the frame turning with the node, the spin has fixed points,
//! the Cassini states (Colombo 1966; Peale 1969; Ward & Hamilton 2004), at angles `theta` from
//! the orbit normal `n`, in the plane of `k` and `n`, that solve (seed paper Eq. 28)
//!
//! ```text
//! (alpha/s) cos(theta) sin(theta) + sin(theta - I) = 0 .
//! ```
//!
//! `theta > 0` means the spin lies on the same side of `n` as `k` (`theta = I` is the spin along
//! `k`), i.e. `Psi = psi + Omega = 0`; `theta < 0` means the opposite side, `Psi = 180 deg`;
//! the obliquity is `|theta|`. This follows from the one-mode form of seed paper Eqs. 12-13:
//! `deps/dt = -s sin(I) sin(Psi)`, `dPsi/dt = alpha cos(eps) + s cos(I) - s sin(I) cot(eps)
//! cos(Psi)` (derived and checked in `tests/spin.rs`), whose fixed points at `Psi = 0, pi` are
//! the roots above with `theta = +eps, -eps`.
//!
//! # Roots and labels
//!
//! All roots in (-pi, pi] are found exactly (to rounding): the extrema of
//! `g(theta) = alpha sin(theta) cos(theta) + s sin(theta - I)` are bracketed on a fine grid and
//! refined by bisection; `g` is monotone between consecutive extrema, so each sign change there
//! is one root, refined by bisection. This counts correctly even when two roots are about to
//! merge (where a grid on `g` itself would miss them). There are 2 or 4 roots.
//!
//! Labels, for `s < 0` (nodal regression, the usual case) and `0 < I < 90 deg`, as in
//! Ward & Hamilton (2004, Fig. 3) and the seed paper: state 2 is the one root with
//! `theta > 0` (`Psi = 0`; the stable state that becomes `theta ~ acos(-s cos I / alpha)` for
//! fast precession, and `theta ~ I` for slow precession); the negative roots sorted by `|theta|`
//! are states 1 (near 0), 4 (the saddle, same `|theta|` as state 2 for `alpha >> |s|`) and 3
//! (near -180 deg, retrograde spin). When only two roots exist (`|alpha/s|` below the critical
//! value, where states 1 and 4 have merged and vanished) they are states 2 and 3.
//!
//! For `s > 0` the equation maps onto the `s < 0` one by `theta -> theta + pi` (spin reversed)
//! and `s -> -s`, a map that keeps the stability of each fixed point; labels are carried over
//! by this mirror, so for `s > 0` state 2 has `theta < 0`, obliquity `acos(-s cos I / alpha)`
//! above 90 deg. `s = 0` has no Cassini states and is an error.
//!
//! # Approximations
//!
//! Ward & Hamilton (2004), seed paper Eqs. 30-31, for `s < 0`:
//! `theta_{1,3} ~ atan(sin I / (1 +- alpha/s))` (state 3 on the branch near -180 deg) and
//! `theta_{2,4} ~ +-acos(-s cos I / alpha)`. They are expansions away from resonance and fail
//! near `alpha ~ |s|` (there the exact state 2 is at `theta ~ (2 I)^(1/3)` while the `acos`
//! form gives `~ I`): see [`cassini_states_approx`] for the branches used.
//!
//! # Merging of states 1 and 4
//!
//! States 1 and 4 exist when `|alpha/s| > (sin^(2/3) I + cos^(2/3) I)^(3/2)`
//! ([`critical_ratio`]; Ward & Hamilton 2004). [`critical_ratio_numeric`] finds it by
//! bisection on the root count, and [`merge_rotation_period_days`] the rotation period at which
//! the merging happens for a given `alpha(P_rot)`.

use crate::error::{Error, Result};
use std::f64::consts::{FRAC_PI_2, PI};

/// One Cassini state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CassiniState {
    /// 1..=4 (labels in the module documentation).
    pub label: u8,
    /// Signed angle from the orbit normal, rad in (-pi, pi] (positive toward the mode's pole).
    pub theta_rad: f64,
    /// Obliquity `|theta|`, rad.
    pub obliquity_rad: f64,
    /// `Psi = psi + Omega` of the state: 0 for `theta > 0`, pi for `theta < 0`.
    pub psi_plus_node_rad: f64,
}

fn state(label: u8, theta: f64) -> CassiniState {
    CassiniState {
        label,
        theta_rad: theta,
        obliquity_rad: theta.abs(),
        psi_plus_node_rad: if theta > 0.0 { 0.0 } else { PI },
    }
}

fn bad(message: String) -> Error {
    Error::Physics {
        context: "Cassini states".into(),
        message,
    }
}

fn check(alpha: f64, s: f64, inc: f64) -> Result<()> {
    if !(alpha.is_finite() && alpha > 0.0) {
        return Err(bad(format!(
            "precession constant alpha = {alpha} rad/yr must be > 0"
        )));
    }
    if !(s.is_finite() && s != 0.0) {
        return Err(bad(format!(
            "mode frequency s = {s} rad/yr must be finite and non-zero"
        )));
    }
    if !(inc.is_finite() && inc > 0.0 && inc < FRAC_PI_2) {
        return Err(bad(format!(
            "mode amplitude I = {inc} rad must be in (0, pi/2)"
        )));
    }
    Ok(())
}

/// Wraps to (-pi, pi].
fn wrap(x: f64) -> f64 {
    crate::elements::wrap_pi(x)
}

/// Bisection for a sign change of `f` on [a, b] (f(a), f(b) of opposite signs or zero).
fn bisect(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let mut fa = f(a);
    if fa == 0.0 {
        return a;
    }
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a.min(b) || m >= a.max(b) {
            break;
        }
        let fm = f(m);
        if fm == 0.0 {
            return m;
        }
        if (fm > 0.0) == (fa > 0.0) {
            a = m;
            fa = fm;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// All roots in (-pi, pi] of `alpha sin(t) cos(t) + s sin(t - inc)`, ascending. A double root
/// (exact tangency) counts once.
fn roots(alpha: f64, s: f64, inc: f64) -> Vec<f64> {
    const N: usize = 8192;
    let g = |t: f64| alpha * t.sin() * t.cos() + s * (t - inc).sin();
    let dg = |t: f64| alpha * (2.0 * t).cos() + s * (t - inc).cos();
    // Extrema of g over one period starting at -pi.
    let t0 = -PI;
    let h = 2.0 * PI / N as f64;
    let mut ext = Vec::new();
    let mut prev = dg(t0);
    for i in 1..=N {
        let t = t0 + h * i as f64;
        let cur = dg(t);
        if cur == 0.0 {
            ext.push(t);
        } else if prev != 0.0 && (cur > 0.0) != (prev > 0.0) {
            ext.push(bisect(&dg, t - h, t));
        }
        prev = cur;
    }
    ext.dedup_by(|a, b| (*a - *b).abs() < 1e-15);
    let mut out = Vec::new();
    if ext.is_empty() {
        return out;
    }
    let m = ext.len();
    for j in 0..m {
        let a = ext[j];
        let b = if j + 1 < m {
            ext[j + 1]
        } else {
            ext[0] + 2.0 * PI
        };
        let (ga, gb) = (g(a), g(b));
        if ga == 0.0 {
            out.push(wrap(a));
        } else if gb != 0.0 && (ga > 0.0) != (gb > 0.0) {
            out.push(wrap(bisect(&g, a, b)));
        }
    }
    out.sort_by(|a, b| a.total_cmp(b));
    out.dedup_by(|a, b| (*a - *b).abs() < 1e-13);
    out
}

/// Number of Cassini states (2 or 4) for `alpha`, `s` (rad/yr) and mode amplitude `inc` (rad).
pub fn count_states(alpha_rad_yr: f64, s_rad_yr: f64, inc_rad: f64) -> Result<usize> {
    check(alpha_rad_yr, s_rad_yr, inc_rad)?;
    Ok(roots(alpha_rad_yr, s_rad_yr, inc_rad).len())
}

/// Labels sorted roots of the `s < 0` problem.
fn label_negative_s(r: &[f64]) -> Result<Vec<CassiniState>> {
    let pos: Vec<f64> = r.iter().cloned().filter(|&t| t > 0.0).collect();
    let mut neg: Vec<f64> = r.iter().cloned().filter(|&t| t <= 0.0).collect();
    if pos.len() != 1 || !(neg.len() == 1 || neg.len() == 3) {
        return Err(bad(format!(
            "unexpected root configuration {r:?} (expected one root with theta > 0)"
        )));
    }
    neg.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
    let mut out = vec![state(2, pos[0])];
    if neg.len() == 3 {
        out.push(state(1, neg[0]));
        out.push(state(4, neg[1]));
        out.push(state(3, neg[2]));
    } else {
        out.push(state(3, neg[0]));
    }
    out.sort_by_key(|c| c.label);
    Ok(out)
}

fn mirror(states: Vec<CassiniState>) -> Vec<CassiniState> {
    states
        .into_iter()
        .map(|c| state(c.label, wrap(c.theta_rad + PI)))
        .collect()
}

/// The exact Cassini states (2 or 4), sorted by label, for precession constant `alpha`
/// (rad/yr, > 0), mode frequency `s` (rad/yr, non-zero) and mode amplitude `inc` (rad, in
/// (0, pi/2)). Labels in the module documentation.
pub fn cassini_states(alpha_rad_yr: f64, s_rad_yr: f64, inc_rad: f64) -> Result<Vec<CassiniState>> {
    check(alpha_rad_yr, s_rad_yr, inc_rad)?;
    if s_rad_yr > 0.0 {
        return Ok(mirror(cassini_states(alpha_rad_yr, -s_rad_yr, inc_rad)?));
    }
    label_negative_s(&roots(alpha_rad_yr, s_rad_yr, inc_rad))
}

/// Ward & Hamilton (2004) approximations (seed paper Eqs. 30-31), sorted by label. For
/// `s < 0` and `x = alpha/|s|`:
/// - state 2: `+acos(|s| cos I / alpha)` when `x >= 1`; for `x < 1` (no state 1) the positive
///   root of the `theta_{1,3}` form, `atan(sin I / (1 - x))`;
/// - states 1 and 4 (only when `x > 1`): `atan(sin I / (1 - x))` (negative) and
///   `-acos(|s| cos I / alpha)`;
/// - state 3: `atan(sin I / (1 + x)) - pi`.
///
/// For `s > 0` the mirror of the module documentation applies. Not accurate near `x ~ 1`.
pub fn cassini_states_approx(
    alpha_rad_yr: f64,
    s_rad_yr: f64,
    inc_rad: f64,
) -> Result<Vec<CassiniState>> {
    check(alpha_rad_yr, s_rad_yr, inc_rad)?;
    if s_rad_yr > 0.0 {
        return Ok(mirror(cassini_states_approx(
            alpha_rad_yr,
            -s_rad_yr,
            inc_rad,
        )?));
    }
    let x = alpha_rad_yr / s_rad_yr.abs();
    let (si, ci) = inc_rad.sin_cos();
    let mut out = Vec::new();
    if x >= 1.0 {
        let th = (ci / x).acos();
        out.push(state(2, th));
        if x > 1.0 {
            out.push(state(1, (si / (1.0 - x)).atan()));
            out.push(state(4, -th));
        }
    } else {
        out.push(state(2, (si / (1.0 - x)).atan()));
    }
    out.push(state(3, (si / (1.0 + x)).atan() - PI));
    out.sort_by_key(|c| c.label);
    Ok(out)
}

/// Critical `|alpha/s|` below which states 1 and 4 do not exist (Ward & Hamilton 2004):
/// `(sin^(2/3) I + cos^(2/3) I)^(3/2)`.
pub fn critical_ratio(inc_rad: f64) -> f64 {
    let (s, c) = inc_rad.sin_cos();
    (s.abs().powf(2.0 / 3.0) + c.abs().powf(2.0 / 3.0)).powf(1.5)
}

/// The critical `|alpha/s|` found numerically: bisection on the number of exact roots
/// (4 above, 2 below), to relative 1e-13. `inc` in (0, pi/2).
pub fn critical_ratio_numeric(inc_rad: f64) -> Result<f64> {
    check(1.0, -1.0, inc_rad)?;
    let n = |x: f64| roots(x, -1.0, inc_rad).len();
    let (mut lo, mut hi) = (1e-3, 4.0);
    if n(lo) != 2 || n(hi) != 4 {
        return Err(bad(format!(
            "root count does not change between |alpha/s| = {lo} and {hi} for I = {inc_rad}"
        )));
    }
    while hi - lo > 1e-13 * hi {
        let m = 0.5 * (lo + hi);
        if n(m) == 4 {
            hi = m;
        } else {
            lo = m;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// Rotation period (days) at which Cassini states 1 and 4 merge, for a precession constant
/// `alpha_of_period(P_rot_days)` (rad/yr; e.g. `|p| SpinParams { physics: x.physics.with_rot_period(p), ..x }
/// .precession_constant_rad_yr(a, e)`), mode `s` (rad/yr) and amplitude `inc` (rad).
/// Bisection in log P on the exact root count inside `[p_lo_days, p_hi_days]`, which must
/// contain exactly one change of the count (an error otherwise), to relative 1e-12.
pub fn merge_rotation_period_days(
    alpha_of_period: &dyn Fn(f64) -> f64,
    s_rad_yr: f64,
    inc_rad: f64,
    p_lo_days: f64,
    p_hi_days: f64,
) -> Result<f64> {
    if !(p_lo_days > 0.0 && p_hi_days > p_lo_days && p_hi_days.is_finite()) {
        return Err(bad(format!(
            "invalid rotation-period bracket [{p_lo_days}, {p_hi_days}] days"
        )));
    }
    let n = |p: f64| count_states(alpha_of_period(p), s_rad_yr, inc_rad);
    let (mut lo, mut hi) = (p_lo_days.ln(), p_hi_days.ln());
    let n_lo = n(p_lo_days)?;
    let n_hi = n(p_hi_days)?;
    if n_lo == n_hi {
        return Err(bad(format!(
            "the number of Cassini states is {n_lo} at both {p_lo_days} and {p_hi_days} days: \
             no merging of states 1 and 4 in this bracket"
        )));
    }
    while hi - lo > 1e-12 {
        let m = 0.5 * (lo + hi);
        if n(m.exp())? == n_lo {
            lo = m;
        } else {
            hi = m;
        }
    }
    Ok((0.5 * (lo + hi)).exp())
}

/// An inclination mode that forces a body's spin axis: Laplace-Lagrange mode `mode`
/// (0-based, milank's numbering) with frequency `s_rad_yr` and the body's amplitude
/// `inc_rad` in it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForcingMode {
    /// Mode index (0-based; mode i is dominated by body i).
    pub mode: usize,
    /// s_i, rad/yr.
    pub s_rad_yr: f64,
    /// The body's inclination amplitude in the mode, rad (`2 asin` of its sin(i/2) amplitude).
    pub inc_rad: f64,
}

/// The inclination modes of `ll` that force body `j`: every mode with s_i != 0 (more than
/// 1e-6 arcsec/yr: the zero mode is the invariable plane) in which the body's amplitude is
/// positive and at least `min_fraction` of its largest amplitude over the modes
/// (0 keeps every mode with an amplitude).
pub fn forcing_modes(
    ll: &crate::orbit::ll2::LaplaceLagrange,
    j: usize,
    min_fraction: f64,
) -> Vec<ForcingMode> {
    let amps: Vec<f64> = (0..ll.len()).map(|m| ll.inc_amplitude_rad(j, m)).collect();
    let amax = amps.iter().cloned().fold(0.0, f64::max);
    (0..ll.len())
        .filter_map(|m| {
            let s = ll.inc.freq_rad_yr[m];
            let keep = crate::constants::rad_yr_to_arcsec_yr(s).abs() >= 1e-6
                && amps[m] > 0.0
                && amps[m] >= min_fraction * amax;
            keep.then_some(ForcingMode {
                mode: m,
                s_rad_yr: s,
                inc_rad: amps[m],
            })
        })
        .collect()
}

/// One row of a Cassini-state table ([`cassini_table`]): the states of one body's spin axis
/// at one rotation period under one forcing inclination mode.
#[derive(Debug, Clone, PartialEq)]
pub struct CassiniRow {
    /// Rotation period (days).
    pub rot_period_days: f64,
    /// The forcing mode, 1-based (mode i dominated by body i of the Laplace-Lagrange
    /// solution).
    pub mode: usize,
    /// Obliquity of states 1-4 (rad); `None` where a state does not exist (seed paper Eq. 28).
    pub theta_rad: [Option<f64>; 4],
    /// The Ward & Hamilton (2004) approximations of the same states (Eqs. 30-31), when asked
    /// for.
    pub approx_theta_rad: Option<[Option<f64>; 4]>,
}

/// Every rotation period of a grid through the spin model's one check
/// ([`crate::spin::SpinParams::check_rotation`]: break-up, gyroscopic limit) with body `j`'s
/// spin settings at its initial orbit, before any orbit is integrated; an error's key is
/// `periods_days`.
pub(crate) fn check_grid_periods(
    sys: &crate::system::System,
    j: usize,
    periods_days: &[f64],
) -> Result<()> {
    let (base, _) = crate::simulate::spin_params(sys, j)?;
    let b = &sys.bodies[j];
    for &p in periods_days {
        crate::system::limits::ROT_PERIOD_DAYS.check("", "periods_days", p)?;
        let mut par = base;
        par.physics = par.physics.with_rot_period(p);
        par.check_rotation(&b.name, b.elements.a_au, b.elements.e)
            .map_err(|e| match e {
                Error::Invalid { message, .. } => Error::Invalid {
                    key: "periods_days".into(),
                    message,
                },
                other => other,
            })?;
    }
    Ok(())
}

/// The Cassini states of spin body `name` of `sys` for each inclination mode of its
/// Laplace-Lagrange solution with s != 0 (seed paper Sect. 2.3), at each rotation period
/// (days; the body's forced precession, if any, dropped: the natural rate of each period).
/// The precession constant uses the body's spin settings (radius, mass, C/MR^2, J2 rule) at
/// its initial a and e. With `approx`, the Ward & Hamilton approximations too.
pub fn cassini_table(
    sys: &crate::system::System,
    name: &str,
    periods_days: &[f64],
    approx: bool,
) -> Result<Vec<CassiniRow>> {
    let j = sys.spin_body(name)?;
    check_grid_periods(sys, j, periods_days)?;
    let (base, _) = crate::simulate::spin_params(sys, j)?;
    let ll = crate::orbit::ll2::LaplaceLagrange::from_system(sys)?;
    let el = &sys.bodies[j].elements;
    let modes = forcing_modes(&ll, j, 0.0);
    let by_label = |states: Vec<CassiniState>| {
        let mut t = [None; 4];
        for c in states {
            t[(c.label - 1) as usize] = Some(c.theta_rad);
        }
        t
    };
    let mut rows = Vec::with_capacity(periods_days.len() * modes.len());
    for &p in periods_days {
        // A long table stops when asked (Ctrl-C in the CLI or in Python).
        crate::interrupt::check(0.0)?;
        let mut par = base;
        par.physics = par.physics.with_rot_period(p).natural();
        let alpha = par.precession_constant_rad_yr(el.a_au, el.e);
        for fm in &modes {
            let (s, inc) = (fm.s_rad_yr, fm.inc_rad);
            rows.push(CassiniRow {
                rot_period_days: p,
                mode: fm.mode + 1,
                theta_rad: by_label(cassini_states(alpha, s, inc)?),
                approx_theta_rad: if approx {
                    Some(by_label(cassini_states_approx(alpha, s, inc)?))
                } else {
                    None
                },
            });
        }
    }
    Ok(rows)
}
