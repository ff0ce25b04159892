//! Tests of the equilibrium-tide models against closed forms, conservation laws and
//! VPLanet's logged initial rates for GJ 581 d.
//!
//! The realistic case is the GJ 581 d tidal-locking example of VPLanet (after Heller et
//! al. 2011, Fig. 6): star 0.31 Msun, 0.00131 au, k2 0.5, rg 0.5, P = 94.2 d, Q = 1e6 or
//! tau = 1 s; planet 5.6 Earth masses with the Sotin et al. (2007) radius `5.6^0.272 R_E`,
//! k2 0.3, rg 0.5, P = 1 d, obliquity 23.5 deg, Q = 100 or tau = 638 s; a = 0.21847 au,
//! e = 0.38.

// VPLanet's logs print 17 significant digits; the values are kept as it prints them.
#![allow(clippy::excessive_precision)]

use super::cpl::{self, CplEquilibrium, PhaseSigns};
use super::ctl;
use super::*;
use crate::constants::{AU_M, G_AU3_MSUN_YR2, K_GAUSS};
use std::f64::consts::TAU;

const EPS: f64 = f64::EPSILON;

// VPLanet's SI constants (its vplanet.h), for reading its logs.
const VPL_BIGG: f64 = 6.67428e-11;
const VPL_MSUN: f64 = 1.988416e30;
const VPL_MEARTH: f64 = 5.972186e24;
const VPL_REARTH: f64 = 6.3781e6;
const VPL_YEARSEC: f64 = 3.15576e7;
const DAY_S: f64 = 86_400.0;

/// The mass unit of the library in VPLanet's kilograms: the mass `m` for which our
/// `G_AU3_MSUN_YR2 m` equals VPLanet's `BIGG m_kg`. Every rate depends on masses through
/// `G M` only, so with masses converted by this unit the two codes evaluate the same
/// numbers, and the comparison is free of the difference of their constants (2.2e-5 in
/// `G Msun`).
fn vpl_mass_unit_kg() -> f64 {
    let gm_k_si = K_GAUSS * K_GAUSS * AU_M.powi(3) / (DAY_S * DAY_S);
    gm_k_si / VPL_BIGG
}

fn kg(m_kg: f64) -> f64 {
    m_kg / vpl_mass_unit_kg()
}

/// A rotation period in days as a rate in rad/yr (VPLanet's year and day).
fn rate_from_period_days(p_days: f64) -> f64 {
    TAU / (p_days * DAY_S) * VPL_YEARSEC
}

/// GJ 581 d and its star, as VPLanet's TideLock example sets them.
pub(super) fn gj581d() -> PairState {
    PairState {
        star: TidalBody {
            mass_msun: kg(0.31 * VPL_MSUN),
            radius_au: 0.00131,
            k2: 0.5,
            rad_gyra: 0.5,
            rot_rate_rad_yr: rate_from_period_days(94.2),
            obliquity_rad: 0.0,
        },
        planet: TidalBody {
            mass_msun: kg(5.6 * VPL_MEARTH),
            radius_au: 5.6f64.powf(0.272) * VPL_REARTH / AU_M,
            k2: 0.3,
            rad_gyra: 0.5,
            rot_rate_rad_yr: rate_from_period_days(1.0),
            // VPLanet's logged initial obliquity (its rates use this value): 23.5 deg less
            // 1.2e-11 rad, from its conversion through (Xobl, Zobl).
            obliquity_rad: 0.4101523742069444,
        },
        a_au: 0.21847,
        e: 0.38,
    }
}

pub(super) const GJ_Q: PerBody<f64> = PerBody {
    star: 1e6,
    planet: 100.0,
};

pub(super) fn gj_tau_yr() -> PerBody<f64> {
    PerBody {
        star: 1.0 / VPL_YEARSEC,
        planet: 638.0 / VPL_YEARSEC,
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Rates in SI as VPLanet logs them.
fn per_s(x_per_yr: f64) -> f64 {
    x_per_yr / VPL_YEARSEC
}
fn per_s2(x_per_yr2: f64) -> f64 {
    x_per_yr2 / (VPL_YEARSEC * VPL_YEARSEC)
}
fn m_per_s(x_au_yr: f64) -> f64 {
    x_au_yr * AU_M / VPL_YEARSEC
}
fn watts(p: f64) -> f64 {
    p * vpl_mass_unit_kg() * AU_M * AU_M / VPL_YEARSEC.powi(3)
}

// Tolerance of the comparisons with VPLanet's logs: the logs print 17 significant digits
// (rounding 5e-17); the two codes evaluate the same formulas in different orders, with at
// most ~60 floating-point operations per rate (a^9, R^5, the brackets), so their results
// differ by at most ~60 roundings, 60 x 1.1e-16 = 7e-15; a sum of two tides of opposite
// sign (de/dt) can lose a factor |a|+|b| / |a+b| more, accounted for where it applies.
const VPL_TOL: f64 = 1e-14;

#[test]
fn cpl_matches_vplanet_initial_rates_of_gj581d() {
    // VPLanet regression test tests/Eqtide/TideLockCPL (test_TideLockCPL.py, log.initial).
    let s = gj581d();
    let r = cpl::rates(&s, GJ_Q).unwrap();
    let n_si = per_s(s.mean_motion_rad_yr());
    assert!(rel(n_si, 1.0856069946311043e-06) < VPL_TOL, "n {n_si:e}");
    let checks = [
        (
            "d DRotRateDt",
            per_s2(r.planet.drot_rate_dt_rad_yr2),
            -2.4687369034259980e-20,
        ),
        (
            "d DOblDt",
            per_s(r.planet.dobliquity_dt_rad_yr),
            3.2492893897661149e-17,
        ),
        (
            "gl581 DRotRateDt",
            per_s2(r.star.drot_rate_dt_rad_yr2),
            4.5118547874778187e-33,
        ),
        ("DsemiDt", m_per_s(r.da_dt_au_yr()), 4.9280160268511033e-11),
        ("DeccDt", per_s(r.de_dt_per_yr()), 4.7897782814794205e-22),
        (
            "d Power",
            watts(r.planet.heating_msun_au2_yr3),
            1.5270919937050272e15,
        ),
        (
            "gl581 Power",
            watts(r.star.heating_msun_au2_yr3),
            2.2946541715868674e07,
        ),
    ];
    for (what, ours, vpl) in checks {
        assert!(
            rel(ours, vpl) < VPL_TOL,
            "{what}: {ours:.16e} vs VPLanet {vpl:.16e} ({:.2e})",
            rel(ours, vpl)
        );
    }
    // The star's obliquity is zero: no obliquity rate (VPLanet logs 0).
    assert_eq!(r.star.dobliquity_dt_rad_yr, 0.0);
    let n = s.mean_motion_rad_yr();
    let disc = cpl::equilibrium_rotation_rate_rad_yr(n, s.e, CplEquilibrium::Discrete).unwrap();
    let cont = cpl::equilibrium_rotation_rate_rad_yr(n, s.e, CplEquilibrium::Continuous).unwrap();
    assert!(rel(per_s(disc), 1.6284104919466565e-06) < VPL_TOL);
    assert!(rel(per_s(cont), 2.5748426698660531e-06) < VPL_TOL);
}

#[test]
fn ctl_matches_vplanet_initial_rates_of_gj581d() {
    // VPLanet regression test tests/Eqtide/TideLockCTL (test_TideLockCTL.py, log.initial).
    let s = gj581d();
    let r = ctl::rates(&s, gj_tau_yr()).unwrap();
    // de/dt sums two tides; the loss of relative precision is |a|+|b| over |a+b|.
    let de_amp = (r.star.de_dt_per_yr.abs() + r.planet.de_dt_per_yr.abs()) / r.de_dt_per_yr().abs();
    let checks = [
        (
            "d DRotRateDt",
            per_s2(r.planet.drot_rate_dt_rad_yr2),
            -2.8584329796460852e-19,
            1.0,
        ),
        (
            "d DOblDt",
            per_s(r.planet.dobliquity_dt_rad_yr),
            7.5330070168015116e-16,
            1.0,
        ),
        (
            "gl581 DRotRateDt",
            per_s2(r.star.drot_rate_dt_rad_yr2),
            1.7264426625618740e-32,
            1.0,
        ),
        (
            "DsemiDt",
            m_per_s(r.da_dt_au_yr()),
            7.9773718971814107e-10,
            1.0,
        ),
        (
            "DeccDt",
            per_s(r.de_dt_per_yr()),
            1.2001735209303161e-20,
            de_amp,
        ),
        (
            "d Power",
            watts(r.planet.heating_msun_au2_yr3),
            1.7535174955124218e16,
            1.0,
        ),
        (
            "gl581 Power",
            watts(r.star.heating_msun_au2_yr3),
            1.9322249549148974e08,
            1.0,
        ),
    ];
    for (what, ours, vpl, amp) in checks {
        assert!(
            rel(ours, vpl) < VPL_TOL * amp,
            "{what}: {ours:.16e} vs VPLanet {vpl:.16e} ({:.2e})",
            rel(ours, vpl)
        );
    }
    // Equilibrium periods (EqRotPer, s) at each body's obliquity (VPLanet's
    // fdCTLEqRotRate carries the obliquity factor).
    let n = s.mean_motion_rad_yr();
    for (body, p_vpl) in [
        (&s.planet, 3.0098413956196341e06),
        (&s.star, 2.9985948979170434e06),
    ] {
        let w = ctl::equilibrium_rotation_rate_rad_yr(n, s.e, body.obliquity_rad).unwrap();
        let p_s = TAU / per_s(w);
        assert!(
            rel(p_s, p_vpl) < VPL_TOL,
            "EqRotPer {p_s:.16e} vs {p_vpl:.16e}"
        );
    }
}

/// Lock time of GJ 581 d in the CPL model against VPLanet's logged LockTime
/// (tests/Eqtide/TideLockCPL, log.final.d.LockTime = 2.8873488943231490e15 s).
///
/// At fixed a, e the CPL `dOmega/dt` is constant inside each band of `Omega` where the
/// signs are fixed; from P = 1 d (`Omega = 67 n`) the spin falls through `Omega > 2n` at
/// `Z (4 + 30 e^2) / (8 C n)` (checked below: the obliquity term vanishes there), while
/// the obliquity grows (`dpsi/dt ~ (1 - X) > 0`: `tan(psi/2) ~ Omega^(-2/Gamma)`, to about
/// 51 deg at 2n), then through `3n/2 < Omega < 2n` at `Z (4 + 30 e^2 - 4 sin^2 psi) / (8 C
/// n)` while the obliquity falls. VPLanet declares the lock at `|Omega - 3n/2| < 0.01
/// (3n/2)` (`dMaxLockDiff`; its discrete equilibrium `3n/2` since `e^2 > 1/19`). Here
/// (Omega, psi) are integrated together by fixed-step RK4 at fixed a and e.
///
/// Bound, each term from VPLanet's log or the integration, none fitted: (i) our RK4 error,
/// estimated by halving the step; (ii) one VPLanet step at the lock (dEta = 0.01 of the
/// rotation time scale `Omega / |dOmega/dt|` there) over t; (iii) the drift of a
/// (4.2e-6 over the run, log final) through `dOmega/dt ~ a^-6`, and of e (1.35e-6) through
/// `30 e^2`.
#[test]
fn cpl_lock_time_of_gj581d_against_vplanet() {
    let s = gj581d();
    let n = s.mean_motion_rad_yr();
    let z = cpl::z_factor(&s, GJ_Q.planet, true).unwrap();
    let c = s.planet.moment_of_inertia();
    let e2 = s.e * s.e;
    // The band rates.
    let r1 = z * (4.0 + 30.0 * e2) / (8.0 * c * n);
    let r2 = |psi: f64| z * (4.0 + 30.0 * e2 - 4.0 * psi.sin().powi(2)) / (8.0 * c * n);
    for (w, psi, expect) in [
        (10.0 * n, 0.3, -r1),
        (10.0 * n, 1.0, -r1),
        (1.75 * n, 0.8, -r2(0.8)),
    ] {
        let mut st = s;
        st.planet.rot_rate_rad_yr = w;
        st.planet.obliquity_rad = psi;
        let got = cpl::rates(&st, GJ_Q).unwrap().planet.drot_rate_dt_rad_yr2;
        assert!(rel(got, expect) < 1e-14, "band rate {got:e} vs {expect:e}");
    }
    let w_lock = 1.5 * n * 1.01;
    let rhs = |y: [f64; 2]| {
        let mut st = s;
        st.planet.rot_rate_rad_yr = y[0];
        st.planet.obliquity_rad = y[1];
        let r = cpl::rates(&st, GJ_Q).unwrap().planet;
        [r.drot_rate_dt_rad_yr2, r.dobliquity_dt_rad_yr]
    };
    let t_scale = (s.planet.rot_rate_rad_yr - 1.5 * n) / r1;
    let lock = |steps: usize| -> (f64, f64) {
        let h = 1.05 * t_scale / steps as f64;
        let mut y = [s.planet.rot_rate_rad_yr, s.planet.obliquity_rad];
        let mut psi_max: f64 = 0.0;
        for k in 0..steps {
            let add = |y: [f64; 2], d: [f64; 2], f: f64| [y[0] + f * d[0], y[1] + f * d[1]];
            let k1 = rhs(y);
            let k2 = rhs(add(y, k1, 0.5 * h));
            let k3 = rhs(add(y, k2, 0.5 * h));
            let k4 = rhs(add(y, k3, h));
            let next = [
                y[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
                y[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
            ];
            psi_max = psi_max.max(next[1]);
            if next[0] < w_lock {
                let frac = (y[0] - w_lock) / (y[0] - next[0]);
                return ((k as f64 + frac) * h, psi_max);
            }
            y = next;
        }
        panic!("no lock within {} yr", 1.05 * t_scale);
    };
    let (t_a, psi_max) = lock(20_000);
    let (t_b, _) = lock(40_000);
    let ours_s = t_b * VPL_YEARSEC;
    let vpl_lock_s = 2.8873488943231490e15;
    let b_rk4 = rel(t_a, t_b);
    let b_step = 0.01 * (w_lock / r2(psi_max)) / t_b;
    let da = rel(3.2682782555766388e10, 3.2682646811828999e10);
    let de_term = 30.0 * 2.0 * s.e * (0.3800013463013139 - 0.38) / (4.0 + 30.0 * e2);
    let bound = b_rk4 + b_step + 6.0 * da + de_term;
    let got = rel(ours_s, vpl_lock_s);
    assert!(
        got < bound,
        "lock time {ours_s:.6e} s vs VPLanet {vpl_lock_s:.6e} s: {got:.2e} > bound {bound:.2e} \
         (rk4 {b_rk4:.1e}, step {b_step:.1e}, a {da:.1e}, e {de_term:.1e}; psi max {psi_max:.3})"
    );
    assert!(
        bound < 2e-3,
        "the bound itself ({bound:.2e}) must stay a test"
    );
    // The obliquity pumping of band 1 happened (tan(psi/2) ~ Omega^(-2/Gamma)).
    let pumped = 2.0
        * ((s.planet.obliquity_rad / 2.0).tan() * (67.0f64 / 2.0).powf(2.0 / (4.0 + 30.0 * e2)))
            .atan();
    assert!(rel(psi_max, pumped) < 0.02, "psi max {psi_max} vs {pumped}");
}

/// Fixed-step classical Runge-Kutta for one variable.
fn rk4(
    y0: f64,
    h: f64,
    steps: usize,
    f: impl Fn(f64) -> f64,
    mut each: impl FnMut(usize, f64),
) -> f64 {
    let mut y = y0;
    for k in 0..steps {
        let k1 = f(y);
        let k2 = f(y + 0.5 * h * k1);
        let k3 = f(y + 0.5 * h * k2);
        let k4 = f(y + h * k3);
        y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        each(k + 1, y);
    }
    y
}

/// CPL at e = 0, psi = 0: `dOmega/dt = -Z sgn(Omega - n) / (2 C n)` is constant until
/// the spin reaches n (Heller et al. 2011; Barnes 2017), so `Omega(t)` is a line and the
/// lock time is `2 C n (Omega_0 - n) / Z`, with `Z` written out here from its definition.
#[test]
fn cpl_spin_down_is_linear_and_locks_at_the_closed_form_time() {
    let mut s = gj581d();
    s.e = 0.0;
    s.planet.obliquity_rad = 0.0;
    let n = s.mean_motion_rad_yr();
    let p = s.planet;
    let q = GJ_Q.planet;
    let g = G_AU3_MSUN_YR2;
    let z = 3.0
        * g
        * g
        * p.k2
        * s.star.mass_msun.powi(2)
        * (s.star.mass_msun + p.mass_msun)
        * p.radius_au.powi(5)
        / (n * s.a_au.powi(9) * q);
    let c = p.rad_gyra.powi(2) * p.mass_msun * p.radius_au.powi(2);
    let slope = -z / (2.0 * c * n);
    let t_lock = (p.rot_rate_rad_yr - n) / -slope;
    let steps = 1000;
    let h = 1.5 * t_lock / steps as f64;
    let f = |w: f64| {
        let mut st = s;
        st.planet.rot_rate_rad_yr = w;
        cpl::rates(&st, GJ_Q).unwrap().planet.drot_rate_dt_rad_yr2
    };
    let w0 = p.rot_rate_rad_yr;
    let mut last_above: Option<(usize, f64)> = None;
    let mut after_max_dev: f64 = 0.0;
    rk4(w0, h, steps, f, |k, w| {
        let t = k as f64 * h;
        if w > n && t < t_lock {
            // On the line to rounding: each step adds ~ulp(w0); 4 ulps per step.
            let line = w0 + slope * t;
            assert!(
                (w - line).abs() <= 4.0 * EPS * w0 * k as f64,
                "off the line at step {k}"
            );
            last_above = Some((k, w));
        }
        if t > t_lock + h {
            after_max_dev = after_max_dev.max((w - n).abs());
        }
    });
    let (k, w) = last_above.unwrap();
    let t_cross = k as f64 * h + (w - n) / -f(w);
    // The line's rounding (4 ulps of w0 per step) over the slope, relative to t_lock.
    let bound = 8.0 * EPS * k as f64 * w0 / (w0 - n);
    assert!(
        rel(t_cross, t_lock) < bound,
        "t_cross {t_cross:e} vs {t_lock:e}"
    );
    // Once locked it stays within one step's change of n (the sign chatters about n).
    assert!(
        after_max_dev <= -slope * h * (1.0 + 1e-12),
        "left the lock by {after_max_dev:e}"
    );
}

/// CTL pseudo-synchronous rate (Hut 1981, Eq. 42) and the zero of `dOmega/dt` there.
#[test]
fn ctl_pseudo_synchronous_rate_zeroes_the_spin_torque() {
    let base = gj581d();
    let n = base.mean_motion_rad_yr();
    for e in [0.0, 0.01, 0.1, 0.38, 0.7, 0.9] {
        for obl_deg in [0.0, 23.5, 60.0] {
            let obl: f64 = f64::to_radians(obl_deg);
            let w_eq = ctl::equilibrium_rotation_rate_rad_yr(n, e, obl).unwrap();
            let mut s = base;
            s.e = e;
            s.planet.obliquity_rad = obl;
            s.planet.rot_rate_rad_yr = w_eq;
            let r = ctl::rates(&s, gj_tau_yr()).unwrap();
            // Scale: one of the two equal and opposite terms of the bracket.
            let z = ctl::z_factor(&s, gj_tau_yr().planet, true).unwrap();
            let beta = (1.0 - e * e).sqrt();
            let term =
                z / (2.0 * s.planet.moment_of_inertia() * n) * 2.0 * ctl::f2(e) / beta.powi(12);
            // ~20 roundings on each side: 64 ulps.
            assert!(
                r.planet.drot_rate_dt_rad_yr2.abs() <= 64.0 * EPS * term,
                "e {e} psi {obl_deg}: {:e} vs term {term:e}",
                r.planet.drot_rate_dt_rad_yr2
            );
            // Faster than equilibrium spins down, slower spins up.
            for (factor, sign) in [(1.1, -1.0), (0.9, 1.0)] {
                s.planet.rot_rate_rad_yr = w_eq * factor;
                let d = ctl::rates(&s, gj_tau_yr())
                    .unwrap()
                    .planet
                    .drot_rate_dt_rad_yr2;
                assert!(d * sign > 0.0, "e {e}: factor {factor} gives {d:e}");
            }
        }
    }
    // Hut's expansion: f2 / ((1-e^2)^(3/2) f5) = 1 + 6 e^2 + 3/8 e^4 + 173/8 e^6 + O(e^8)
    // (series checked with a computer algebra system); at e = 0.05 the e^6 term is
    // 3.4e-7 and the e^8 one below 1e-9: the truncation after e^4 is within 2 x 173/8 e^6.
    let e: f64 = 0.05;
    let x = e * e;
    let w = ctl::equilibrium_rotation_rate_rad_yr(1.0, e, 0.0).unwrap();
    assert!((w - (1.0 + 6.0 * x + 0.375 * x * x)).abs() <= 2.0 * 173.0 / 8.0 * x.powi(3));
    assert!((w - (1.0 + 6.0 * x + 0.375 * x * x)).abs() >= 0.5 * 173.0 / 8.0 * x.powi(3));
}

/// CTL at e = 0, both spins synchronous, zero obliquities: no tide acts.
#[test]
fn ctl_circular_synchronous_aligned_pair_is_a_fixed_point() {
    let mut s = gj581d();
    s.e = 0.0;
    s.planet.obliquity_rad = 0.0;
    let n = s.mean_motion_rad_yr();
    s.planet.rot_rate_rad_yr = n;
    s.star.rot_rate_rad_yr = n;
    let r = ctl::rates(&s, gj_tau_yr()).unwrap();
    for t in [r.star, r.planet] {
        // The brackets are 1 - 1, 2 - 2 and 1 - 2 + 1 with w = n/n = 1 exactly.
        assert_eq!(t.da_dt_au_yr, 0.0);
        assert_eq!(t.de_dt_per_yr, 0.0);
        assert_eq!(t.drot_rate_dt_rad_yr2, 0.0);
        assert_eq!(t.dobliquity_dt_rad_yr, 0.0);
        assert_eq!(t.heating_msun_au2_yr3, 0.0);
    }
}

/// CTL spin relaxation at fixed orbit: `dOmega/dt = (Omega_eq - Omega) / T` with
/// `T = C n^2 beta^9 / (Z f5)` at zero obliquity (linear in Omega, so the relaxation is an
/// exact exponential). A fixed-step RK4 integration of the code's rate gives the e-folding
/// time, compared with T.
#[test]
fn ctl_spin_relaxation_time_matches_its_closed_form() {
    let mut s = gj581d();
    s.e = 0.01;
    s.planet.obliquity_rad = 0.0;
    let n = s.mean_motion_rad_yr();
    let tau = gj_tau_yr();
    let z = ctl::z_factor(&s, tau.planet, true).unwrap();
    let beta = (1.0 - s.e * s.e).sqrt();
    let t_c = s.planet.moment_of_inertia() * n * n * beta.powi(9) / (z * ctl::f5(s.e));
    let w_eq = ctl::equilibrium_rotation_rate_rad_yr(n, s.e, 0.0).unwrap();
    let w0 = s.planet.rot_rate_rad_yr;
    let steps = 1000;
    let h = 5.0 * t_c / steps as f64;
    let f = |w: f64| {
        let mut st = s;
        st.planet.rot_rate_rad_yr = w;
        ctl::rates(&st, tau).unwrap().planet.drot_rate_dt_rad_yr2
    };
    let w_end = rk4(w0, h, steps, f, |_, _| {});
    let t_end = steps as f64 * h;
    let t_num = t_end / ((w0 - w_eq) / (w_end - w_eq)).ln();
    // Bound: RK4's error in exp(-h/T) per step is (h/T)^5/120, over N steps a relative
    // (h/T)^4/120 * t/T in Delta, i.e. (h/T)^4/120 in T; rounding of Omega (~w0 * eps
    // per step, N steps) relative to Delta_end, divided by ln(Delta0/Delta_end) = 5.
    let ht = h / t_c;
    let bound = ht.powi(4) / 120.0 + steps as f64 * 4.0 * EPS * w0 / (w_end - w_eq) / 5.0;
    assert!(
        rel(t_num, t_c) < bound,
        "T {t_num:e} vs {t_c:e}: {:.2e} > {bound:.2e}",
        rel(t_num, t_c)
    );
}

/// Eccentricity damping of a synchronous planet, the classic
/// `de/dt = -(21/2) (k2/Q) (M*/Mp) (R/a)^5 n e` (Goldreich & Soter 1966; Hut 1981 in the
/// small-e limit with `1/Q = n tau`). Only the planet's tide acts (star k2 = 0).
#[test]
fn eccentricity_damping_of_a_synchronous_planet() {
    let mut s = gj581d();
    s.star.k2 = 0.0;
    s.planet.obliquity_rad = 0.0;
    s.e = 1e-3;
    let n = s.mean_motion_rad_yr();
    s.planet.rot_rate_rad_yr = n;
    let (ms, mp) = (s.star.mass_msun, s.planet.mass_msun);
    let ra5 = (s.planet.radius_au / s.a_au).powi(5);
    let k2 = s.planet.k2;
    // CPL: linear in e, so the classic form is exact (with the signs at Omega = n:
    // e0 = 0, e1 = -1, e2 = e5 = 1, bracket 28).
    let q = GJ_Q.planet;
    let classic = -10.5 * k2 / q * ms / mp * ra5 * n * s.e;
    let got = cpl::rates(&s, GJ_Q).unwrap().de_dt_per_yr();
    assert!(rel(got, classic) < 32.0 * EPS, "CPL {got:e} vs {classic:e}");
    // CTL: the bracket c f4 / beta^10 - 18 f3 / (11 beta^13) = -7/11 - 113/11 e^2 + O(e^4),
    // so the rate is the classic one times 1 + 113/7 e^2 + O(e^4): within 20 e^2.
    let tau = gj_tau_yr();
    let classic = -10.5 * k2 * ms / mp * ra5 * n * n * tau.planet * s.e;
    let got = ctl::rates(&s, tau).unwrap().de_dt_per_yr();
    assert!(
        rel(got, classic) < 20.0 * s.e * s.e,
        "CTL {got:e} vs {classic:e}"
    );
    assert!(
        rel(got, classic) > 10.0 * s.e * s.e,
        "the e^2 correction is there"
    );
}

/// Obliquity: psi = 0 is a fixed point, and the sign of `dpsi/dt` follows the conditions
/// the equations imply. CPL (e = 0): `dpsi/dt ~ sin psi [e0 (1 - X) + (e8 - e9)(1 + X)]`:
/// negative (`-1 - 3X`) for `n < Omega < 2n`, positive (`1 - X`, X << 1) for
/// `Omega > 2n`. CTL (e = 0): `dpsi/dt < 0` iff `(Omega/n)(cos psi - X) < 2`. A planet
/// spinning faster than n damps its obliquity only below about 2n: above, both models
/// raise it (the classic tidal pumping of the obliquity of a fast rotator).
#[test]
fn obliquity_damping_and_growth_conditions() {
    let mut s = gj581d();
    s.e = 0.0;
    let n = s.mean_motion_rad_yr();
    let tau = gj_tau_yr();
    for w_over_n in [1.2, 1.5, 1.9, 3.0, 67.0] {
        s.planet.rot_rate_rad_yr = w_over_n * n;
        s.planet.obliquity_rad = 0.0;
        assert_eq!(
            cpl::rates(&s, GJ_Q).unwrap().planet.dobliquity_dt_rad_yr,
            0.0
        );
        assert_eq!(
            ctl::rates(&s, tau).unwrap().planet.dobliquity_dt_rad_yr,
            0.0
        );
        for deg in 1..90 {
            let psi = f64::from(deg).to_radians();
            s.planet.obliquity_rad = psi;
            let cp = cpl::rates(&s, GJ_Q).unwrap().planet.dobliquity_dt_rad_yr;
            let ct = ctl::rates(&s, tau).unwrap().planet.dobliquity_dt_rad_yr;
            let x = s.raised(true).chi();
            let cpl_down = w_over_n < 2.0 || x > 1.0;
            assert_eq!(cp < 0.0, cpl_down, "CPL w/n {w_over_n} psi {deg}: {cp:e}");
            let ctl_down = w_over_n * (psi.cos() - x) < 2.0;
            assert_eq!(ct < 0.0, ctl_down, "CTL w/n {w_over_n} psi {deg}: {ct:e}");
            if w_over_n < 2.0 {
                assert!(cp < 0.0 && ct < 0.0);
            }
        }
    }
}

/// The individual terms of `d/dt (L_orb + sum S_i cos psi_i)`, for the scale of a
/// rounding-level check.
fn along_normal_terms(s: &PairState, r: &PairRates) -> f64 {
    let lo = s.orbital_angular_momentum();
    let mut sum = lo * (r.da_dt_au_yr() / (2.0 * s.a_au)).abs()
        + lo * (s.e * r.de_dt_per_yr() / (1.0 - s.e * s.e)).abs();
    for (b, t) in [(&s.star, &r.star), (&s.planet, &r.planet)] {
        sum += (b.moment_of_inertia() * t.drot_rate_dt_rad_yr2).abs()
            + (b.spin_angular_momentum() * t.dobliquity_dt_rad_yr).abs();
    }
    sum
}

/// CTL angular momentum. (a) Both spins aligned, e = 0.38, both tides: the component along
/// the orbit normal (then the whole vector) is conserved at rounding level. (b) Planet
/// tilted: the orbit normal turns, and along it the rate is `(Z/2n) s^2 (X/beta) F`
/// (`F = f5 w / beta^9`, derived from the equations). (c) The magnitude: each body's
/// obliquity equation sees only its own tide, so the star's obliquity does not follow the
/// tilt of the orbit the planet's tide causes; `|L| d|L|/dt = (Z/2n) s^2 F S_p S_* / L_orb`,
/// zero (to rounding) when the star's spin is negligible, and this closed form with the
/// real star.
#[test]
fn ctl_angular_momentum_conservation_and_its_one_missing_term() {
    let s = gj581d();
    let tau = gj_tau_yr();
    // (a)
    let mut a = s;
    a.planet.obliquity_rad = 0.0;
    let ra = ctl::rates(&a, tau).unwrap();
    let got = angular_momentum_rate_along_normal(&a, &ra);
    let terms = along_normal_terms(&a, &ra);
    assert!(
        got.abs() < 64.0 * EPS * terms,
        "aligned: {got:e} vs terms {terms:e}"
    );
    // (b)
    let r = ctl::rates(&s, tau).unwrap();
    let terms = along_normal_terms(&s, &r);
    let n = s.mean_motion_rad_yr();
    let z = ctl::z_factor(&s, tau.planet, true).unwrap();
    let beta = (1.0 - s.e * s.e).sqrt();
    let w = s.planet.rot_rate_rad_yr / n;
    let x = s.raised(true).chi();
    let s2 = s.planet.obliquity_rad.sin().powi(2);
    let big_f = ctl::f5(s.e) * w / beta.powi(9);
    let expect = z / (2.0 * n) * s2 * (x / beta) * big_f;
    let got = angular_momentum_rate_along_normal(&s, &r);
    assert!(
        (got - expect).abs() < 64.0 * EPS * terms,
        "along normal {got:e} vs {expect:e}"
    );
    // (c) real star
    let lo = s.orbital_angular_momentum();
    let (sp, ss) = (
        s.planet.spin_angular_momentum(),
        s.star.spin_angular_momentum(),
    );
    let expect = z / (2.0 * n) * s2 * big_f * sp * ss / lo / s.angular_momentum_magnitude();
    let got = angular_momentum_magnitude_rate(&s, &r);
    assert!(
        (got - expect).abs() < 64.0 * EPS * terms,
        "d|L|/dt {got:e} vs {expect:e}"
    );
    assert!(expect > 1e6 * EPS * terms, "the missing term is resolved");
    // (c) negligible star spin (rg 1e-6: S_* scaled by 1e-12)
    let mut t = s;
    t.star.rad_gyra = 1e-6;
    let rt = ctl::rates(&t, tau).unwrap();
    let got = angular_momentum_magnitude_rate(&t, &rt);
    let terms = along_normal_terms(&t, &rt);
    assert!(
        got.abs() < 64.0 * EPS * terms,
        "d|L|/dt {got:e} vs terms {terms:e}"
    );
}

/// CPL: angular momentum is exact for e = 0, psi = 0 (each tide conserves it), and the
/// second-order truncation leaves fourth-order residuals, measured against their closed
/// forms: at psi = 0 and Omega > 2n, `-(Z/8n)(71/2 e^4 + 55/4 e^6 + ...)`; at e = 0 and
/// Omega > 2n, `|L| d|L|/dt = (Z/8n) 2 L_orb (1 - X)(1 - cos psi)^2` without a star spin
/// (fourth order in psi), plus, with the star's spin `S_*`, the term of the star's
/// obliquity not following the orbit's tilt (as in CTL).
#[test]
fn cpl_angular_momentum_exact_at_second_order_only() {
    let mut s = gj581d();
    s.e = 0.0;
    s.planet.obliquity_rad = 0.0;
    let r = cpl::rates(&s, GJ_Q).unwrap();
    let got = angular_momentum_rate_along_normal(&s, &r);
    assert!(
        got.abs() < 1e-13 * along_normal_terms(&s, &r),
        "e = 0 psi = 0: {got:e}"
    );

    // psi = 0, eccentric, planet tide only (Omega = 67 n > 2n).
    let mut p = s;
    p.star.k2 = 0.0;
    let n = p.mean_motion_rad_yr();
    for e in [0.01, 0.02] {
        p.e = e;
        let r = cpl::rates(&p, GJ_Q).unwrap();
        let z = cpl::z_factor(&p, GJ_Q.planet, true).unwrap();
        let coef = angular_momentum_rate_along_normal(&p, &r) / (z / (8.0 * n) * e.powi(4));
        // Leading -71/2, next -55/4 e^2; rounding: terms ~ 4 Z/8n at 1e-16 over e^4 Z/8n.
        let bound = 2.0 * 55.0 / 4.0 * e * e + 64.0 * EPS * 8.0 / e.powi(4);
        assert!(
            (coef + 35.5).abs() < bound,
            "e {e}: coefficient {coef} vs -71/2"
        );
        assert!(
            (coef + 35.5).abs() > 0.5 * 55.0 / 4.0 * e * e,
            "e {e}: the e^6 term is there"
        );
    }

    // e = 0, planet tilted, planet tide only.
    p.e = 0.0;
    for deg in [5.0, 23.5, 60.0] {
        p.planet.obliquity_rad = f64::to_radians(deg);
        let r = cpl::rates(&p, GJ_Q).unwrap();
        let z = cpl::z_factor(&p, GJ_Q.planet, true).unwrap();
        let x = p.raised(true).chi();
        let c = p.planet.obliquity_rad.cos();
        // |L| d|L|/dt = (Z/8n) [2 L' (1-c)^2 + 2 S (1-c) ((1+c) L'/L_orb - 2)], L' = L_orb +
        // S_* (aligned star, its tide off); for S_* = 0 it is 2 L_orb (1 - X)(1 - c)^2.
        let lo = p.orbital_angular_momentum();
        let lp = lo + p.star.spin_angular_momentum();
        let sp = p.planet.spin_angular_momentum();
        let bracket =
            2.0 * lp * (1.0 - c).powi(2) + 2.0 * sp * (1.0 - c) * ((1.0 + c) * lp / lo - 2.0);
        let expect = z / (8.0 * n) * bracket / p.angular_momentum_magnitude();
        let no_star = z / (8.0 * n) * 2.0 * lo * (1.0 - x) * (1.0 - c).powi(2);
        assert!(
            rel(
                no_star,
                2.0 * lo * (1.0 - sp / lo) * (1.0 - c).powi(2) * z / (8.0 * n)
            ) < 1e-14
        );
        let got = angular_momentum_magnitude_rate(&p, &r);
        let terms = along_normal_terms(&p, &r);
        assert!(
            (got - expect).abs() < 64.0 * EPS * terms,
            "psi {deg}: d|L|/dt {got:e} vs {expect:e}"
        );
    }
}

/// Both models: the heating equals the mechanical energy the rates remove, per tide and in
/// total, for the general GJ 581 d state (e = 0.38, tilted planet, both tides).
#[test]
fn heating_balances_the_mechanical_energy_loss() {
    let s = gj581d();
    let cpl_r = cpl::rates(&s, GJ_Q).unwrap();
    let ctl_r = ctl::rates(&s, gj_tau_yr()).unwrap();
    for (name, r) in [("CPL", cpl_r), ("CTL", ctl_r)] {
        let de = mechanical_energy_rate(&s, &r);
        let heat = r.heating_msun_au2_yr3();
        // Scale: the orbital and spin energy rates; ~10 roundings each.
        let scale = (-s.orbital_energy() / s.a_au * r.da_dt_au_yr()).abs()
            + (s.planet.moment_of_inertia()
                * s.planet.rot_rate_rad_yr
                * r.planet.drot_rate_dt_rad_yr2)
                .abs()
            + (s.star.moment_of_inertia() * s.star.rot_rate_rad_yr * r.star.drot_rate_dt_rad_yr2)
                .abs();
        assert!(
            (de + heat).abs() < 64.0 * EPS * scale,
            "{name}: {de:e} + {heat:e}"
        );
        assert!(heat > 0.0);
    }
}

/// With `tau = 1 / (2 Q |Omega - n|)` the CTL spin and semi-major-axis rates equal the CPL
/// ones at e = 0, psi = 0 (both are then the single semidiurnal wave).
#[test]
fn ctl_time_lag_matching_cpl_reproduces_cpl_rates() {
    let mut s = gj581d();
    s.e = 0.0;
    s.planet.obliquity_rad = 0.0;
    let n = s.mean_motion_rad_yr();
    let tau = PerBody {
        star: ctl::time_lag_matching_cpl_yr(GJ_Q.star, s.star.rot_rate_rad_yr, n).unwrap(),
        planet: ctl::time_lag_matching_cpl_yr(GJ_Q.planet, s.planet.rot_rate_rad_yr, n).unwrap(),
    };
    let a = cpl::rates(&s, GJ_Q).unwrap();
    let b = ctl::rates(&s, tau).unwrap();
    for (x, y) in [
        (a.planet.drot_rate_dt_rad_yr2, b.planet.drot_rate_dt_rad_yr2),
        (a.star.drot_rate_dt_rad_yr2, b.star.drot_rate_dt_rad_yr2),
        (a.planet.da_dt_au_yr, b.planet.da_dt_au_yr),
        (a.star.da_dt_au_yr, b.star.da_dt_au_yr),
    ] {
        assert!(rel(y, x) < 64.0 * EPS, "{x:e} vs {y:e}");
    }
    assert!(ctl::time_lag_matching_cpl_yr(100.0, n, n).is_err());
}

/// The CPL equilibrium rules and where the discrete signs actually attract (psi = 0).
#[test]
fn cpl_equilibrium_rules_and_the_discrete_attractors() {
    let n = 1.0;
    let cont = cpl::equilibrium_rotation_rate_rad_yr(n, 0.2, CplEquilibrium::Continuous).unwrap();
    assert!(rel(cont, 1.0 + 9.5 * 0.04) < 4.0 * EPS);
    let lo = cpl::equilibrium_rotation_rate_rad_yr(
        n,
        (1.0f64 / 19.0).sqrt() * 0.999,
        CplEquilibrium::Discrete,
    );
    let hi = cpl::equilibrium_rotation_rate_rad_yr(
        n,
        (1.0f64 / 19.0).sqrt() * 1.001,
        CplEquilibrium::Discrete,
    );
    assert_eq!((lo.unwrap(), hi.unwrap()), (1.0, 1.5));
    // Gamma_rot just above and below n and 3n/2: spin-down (> 0) above, spin-up (< 0) below
    // means an attractor.
    let g = |w: f64, e: f64| PhaseSigns::new(w, n).gamma_rot(e * e, 0.0);
    let attracts = |w: f64, e: f64| g(w * (1.0 + 1e-6), e) > 0.0 && g(w * (1.0 - 1e-6), e) < 0.0;
    // e^2 = 0.04 < 1/19: n attracts, as the rule says.
    assert!(attracts(1.0, 0.2) && !attracts(1.5, 0.2));
    // e^2 = 0.09 > 1/17: 3n/2 attracts, as the rule says.
    assert!(attracts(1.5, 0.3) && !attracts(1.0, 0.3));
    // 1/19 < e^2 = 0.0552 < 1/17: the rule says 3n/2, the equations' signs attract n.
    let e = 0.235;
    assert_eq!(
        cpl::equilibrium_rotation_rate_rad_yr(n, e, CplEquilibrium::Discrete).unwrap(),
        1.5
    );
    assert!(attracts(1.0, e) && !attracts(1.5, e));
    // Exactly at a frequency's zero its sign is 0 (3n/2 computed as 1.5 n).
    assert_eq!(PhaseSigns::new(1.5 * 0.1234, 0.1234).e1, 0.0);
    assert_eq!(PhaseSigns::new(0.1234, 0.1234).e0, 0.0);
}

#[test]
fn invalid_parameters_are_errors_not_nan() {
    let good = gj581d();
    let mut states: Vec<(&str, PairState)> = Vec::new();
    let mut push = |what, f: &dyn Fn(&mut PairState)| {
        let mut s = good;
        f(&mut s);
        states.push((what, s));
    };
    push("e = 1", &|s| s.e = 1.0);
    push("e < 0", &|s| s.e = -0.1);
    push("e NaN", &|s| s.e = f64::NAN);
    push("a = 0", &|s| s.a_au = 0.0);
    push("a inf", &|s| s.a_au = f64::INFINITY);
    push("k2 < 0", &|s| s.planet.k2 = -0.3);
    push("k2 NaN", &|s| s.star.k2 = f64::NAN);
    push("mass 0", &|s| s.planet.mass_msun = 0.0);
    push("radius < 0", &|s| s.star.radius_au = -1.0);
    push("rg 0", &|s| s.planet.rad_gyra = 0.0);
    push("rg > 1", &|s| s.planet.rad_gyra = 1.5);
    push("spin 0", &|s| s.planet.rot_rate_rad_yr = 0.0);
    push("spin NaN", &|s| s.star.rot_rate_rad_yr = f64::NAN);
    push("obliquity > pi", &|s| s.planet.obliquity_rad = 4.0);
    push("obliquity < 0", &|s| s.planet.obliquity_rad = -0.1);
    for (what, s) in &states {
        assert!(cpl::rates(s, GJ_Q).is_err(), "CPL accepted {what}");
        assert!(ctl::rates(s, gj_tau_yr()).is_err(), "CTL accepted {what}");
        let e = cpl::rates(s, GJ_Q).unwrap_err();
        assert_eq!(e.kind(), crate::error::ErrorKind::BadInput, "{what}: {e}");
    }
    for q in [-100.0, 0.0, f64::NAN, f64::INFINITY] {
        assert!(
            cpl::rates(
                &good,
                PerBody {
                    star: 1e6,
                    planet: q
                }
            )
            .is_err(),
            "Q {q}"
        );
        assert!(cpl::z_factor(&good, q, true).is_err());
    }
    for tau in [-1.0, f64::NAN, f64::INFINITY] {
        assert!(
            ctl::rates(
                &good,
                PerBody {
                    star: tau,
                    planet: 1e-5
                }
            )
            .is_err(),
            "tau {tau}"
        );
        assert!(ctl::z_factor(&good, tau, false).is_err());
    }
    assert!(cpl::equilibrium_rotation_rate_rad_yr(1.0, 1.0, CplEquilibrium::Discrete).is_err());
    assert!(ctl::equilibrium_rotation_rate_rad_yr(-1.0, 0.1, 0.0).is_err());
    assert!(ctl::equilibrium_rotation_rate_rad_yr(1.0, 0.1, f64::NAN).is_err());
    // Zero k2 and zero tau are allowed: no tide, all rates zero, finite.
    let mut none = good;
    none.star.k2 = 0.0;
    let r = ctl::rates(
        &none,
        PerBody {
            star: 1.0,
            planet: 0.0,
        },
    )
    .unwrap();
    assert_eq!((r.star, r.planet), (zero_rates(), zero_rates()));
}

fn zero_rates() -> TideRates {
    TideRates {
        drot_rate_dt_rad_yr2: 0.0,
        dobliquity_dt_rad_yr: 0.0,
        da_dt_au_yr: 0.0,
        de_dt_per_yr: 0.0,
        heating_msun_au2_yr3: 0.0,
    }
}
