//! Tests of [`super::evolve`]: GJ 581 d against VPLanet's own TideLock runs, a closed form
//! of CPL spin-down with the orbit it feeds, the conservation of angular momentum under
//! CTL, the spin of a locked body, and bad input.

use super::cpl::CplEquilibrium;
use super::evolve::{
    equilibrium_rotation_rate_rad_yr, evolve, LockRule, TideHistory, TideModel,
};
use super::tests::{gj581d, gj_tau_yr, GJ_Q};
use super::*;
use crate::constants::{DAYS_PER_YEAR, DEG_PER_RAD};
use std::f64::consts::TAU;

/// The integrator tolerance of the library's runs (its `simulate::DEFAULT_TOLERANCE`).
const RTOL: f64 = 1e-10;

/// One of VPLanet's TideLock runs as `validation/peers/vplanet_tidelock.py` stores it.
struct VplRun {
    /// `(dEta, LockTime yr)` of each run, the example's dEta = 0.01 first.
    lock_time_yr: Vec<(f64, f64)>,
    t_yr: Vec<f64>,
    /// Rotation period (days) and obliquity (deg) per dEta, in the order of `lock_time_yr`.
    rot_period_days: Vec<Vec<f64>>,
    obliquity_deg: Vec<Vec<f64>>,
}

fn read_vpl(model: &str) -> VplRun {
    let path = format!(
        "{}/../../data/peers/vplanet_tidelock_{model}.csv",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut lock_time_yr = Vec::new();
    for line in text.lines().filter(|l| l.starts_with("# dEta ")) {
        // "# dEta 0.01: LockTime_yr 91488019.89077367, run time ..."
        let eta: f64 = line[7..line.find(':').unwrap()].parse().unwrap();
        let rest = &line[line.find("LockTime_yr ").unwrap() + 12..];
        let t: f64 = rest[..rest.find(',').unwrap()].parse().unwrap();
        lock_time_yr.push((eta, t));
    }
    let mut rdr = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let n_runs = lock_time_yr.len();
    let mut run = VplRun {
        lock_time_yr,
        t_yr: Vec::new(),
        rot_period_days: vec![Vec::new(); n_runs],
        obliquity_deg: vec![Vec::new(); n_runs],
    };
    for rec in rdr.records() {
        let rec = rec.unwrap();
        let v: Vec<f64> = rec.iter().map(|x| x.parse().unwrap()).collect();
        assert_eq!(v.len(), 5 + 2 * (n_runs - 1));
        run.t_yr.push(v[0]);
        run.rot_period_days[0].push(v[1]);
        run.obliquity_deg[0].push(v[2]);
        for k in 1..n_runs {
            run.rot_period_days[k].push(v[5 + 2 * (k - 1)]);
            run.obliquity_deg[k].push(v[6 + 2 * (k - 1)]);
        }
    }
    run
}

/// EqTide's settings of the TideLock example: the planet locks at 1 %, the star (whose
/// file cannot hold `dMaxLockDiff`) never.
fn gj_lock() -> LockRule {
    LockRule {
        max_lock_diff: PerBody {
            star: None,
            planet: Some(0.01),
        },
        force_eq_spin: PerBody::default(),
    }
}

fn gj_model(cpl: bool) -> TideModel {
    if cpl {
        TideModel::Cpl {
            q: GJ_Q,
            equilibrium: CplEquilibrium::Discrete,
        }
    } else {
        TideModel::Ctl {
            tau_yr: gj_tau_yr(),
        }
    }
}

fn run_gj(cpl: bool, t: &[f64], rtol: f64) -> TideHistory {
    evolve(gj581d(), &gj_model(cpl), &gj_lock(), t, rtol).unwrap()
}

/// `(Omega - Omega_eq) / Omega_eq` of the planet at output `i` of `h`.
fn detuning(model: &TideModel, h: &TideHistory, i: usize) -> f64 {
    let s = state_at(h, i);
    let w_eq = equilibrium_rotation_rate_rad_yr(model, &s, true).unwrap();
    (s.planet.rot_rate_rad_yr - w_eq) / w_eq
}

/// GJ 581 d's pair at output `i` of `h` (the star's spin is not in the history: it stays
/// as it started, to the precision the quantities here need).
fn state_at(h: &TideHistory, i: usize) -> PairState {
    let mut s = gj581d();
    s.a_au = h.a_au[i];
    s.e = h.e[i];
    s.planet.obliquity_rad = h.obliquity_rad.planet[i];
    s.planet.rot_rate_rad_yr = TAU / h.rot_period_days.planet[i] * DAYS_PER_YEAR;
    s.star.obliquity_rad = h.obliquity_rad.star[i];
    s.star.rot_rate_rad_yr = TAU / h.rot_period_days.star[i] * DAYS_PER_YEAR;
    s
}

/// VPLanet's step (its `fdGetTimeStep` and `AssignDt`) at pair `s` with rates `r`:
/// `dEta` times the shortest `|x / (dx/dt)|` over its variables (the planet's `Xobl =
/// sin psi` and `Zobl = cos psi` at zero precession angle, rotation rates, `a`, and
/// `Kecc = e` at zero longitude of pericentre; a variable at exactly zero is skipped, as
/// it skips them), at most the output interval.
fn vplanet_step_yr(s: &PairState, r: &PairRates, eta: f64, dt_out: f64) -> f64 {
    let (sp, cp) = s.planet.obliquity_rad.sin_cos();
    let psi_dot = r.planet.dobliquity_dt_rad_yr;
    let scales = [
        sp / (cp * psi_dot),
        cp / (-sp * psi_dot),
        s.planet.rot_rate_rad_yr / r.planet.drot_rate_dt_rad_yr2,
        s.star.rot_rate_rad_yr / r.star.drot_rate_dt_rad_yr2,
        s.a_au / r.da_dt_au_yr(),
        s.e / r.de_dt_per_yr(),
    ];
    let min = scales
        .iter()
        .map(|x| x.abs())
        .filter(|x| x.is_finite())
        .fold(f64::INFINITY, f64::min);
    (eta * min).min(dt_out)
}

/// The largest relative difference of `x` and `y` over rows `rows`.
fn max_rel(x: &[f64], y: &[f64], rows: &[usize]) -> f64 {
    rows.iter()
        .map(|&i| (x[i] - y[i]).abs() / y[i].abs())
        .fold(0.0, f64::max)
}

/// Test (a): GJ 581 d from the TideLock inputs against VPLanet's runs.
///
/// Reference: VPLanet's finest run (dEta = 1e-5). Its error, for the series, is bounded
/// by its difference to the run at dEta = 1e-4 (the maximum relative difference over the
/// rows of a phase, before the lock and after it): the test first checks the premise,
/// that the successive differences (1e-3 vs 1e-4, 1e-4 vs 1e-5) fall by more than 2, so
/// that the error of the finest run, `diff / (ratio - 1)`, is below `diff`. Added: our own
/// error, measured as the difference to a run at a 100 times tighter tolerance, and the
/// printing of VPLanet's 15 decimals (5e-16 relative at most for these magnitudes).
///
/// Lock time: EqTide tests the lock after each of its steps and records the time at the
/// start of that step, so its lock time lies in `[t* - dt, t*]` with `t*` the entry into
/// the band and `dt` its step there ([`vplanet_step_yr`] at dEta = 1e-5, from our state
/// at the lock). Ours locates `t*`. Allowed on both sides besides: our error (rtol 1e-10
/// against 1e-12) and the shift of `t*` that VPLanet's state error causes (its relative
/// rotation-rate error, bounded as above at the last row before the lock, over the rate
/// of change of the detuning).
fn compare_with_vplanet(cpl: bool) {
    let model = gj_model(cpl);
    let vpl = read_vpl(if cpl { "cpl" } else { "ctl" });
    let k = vpl.lock_time_yr.len() - 1;
    let (eta, t_vpl) = vpl.lock_time_yr[k];
    assert_eq!(eta, 1e-5);
    let h = run_gj(cpl, &vpl.t_yr, RTOL);
    let h_fine = run_gj(cpl, &vpl.t_yr, RTOL * 1e-2);
    let t_ours = h.lock_time_yr.planet.expect("GJ 581 d locks");
    let t_fine = h_fine.lock_time_yr.planet.expect("GJ 581 d locks");
    assert_eq!(h.lock_time_yr.star, None);

    // Phases: rows before both lock times, rows after both.
    let (lo, hi) = (t_ours.min(t_vpl), t_ours.max(t_vpl));
    let before: Vec<usize> = (0..vpl.t_yr.len()).filter(|&i| vpl.t_yr[i] < lo).collect();
    let after: Vec<usize> = (0..vpl.t_yr.len()).filter(|&i| vpl.t_yr[i] > hi).collect();
    assert_eq!(before.len() + after.len(), vpl.t_yr.len(), "an output between the locks");
    let obl_ours: Vec<f64> = h.obliquity_rad.planet.iter().map(|x| x * DEG_PER_RAD).collect();
    let obl_fine: Vec<f64> = h_fine.obliquity_rad.planet.iter().map(|x| x * DEG_PER_RAD).collect();
    const PRINT: f64 = 5e-16;
    for (name, rows) in [("before the lock", &before), ("after the lock", &after)] {
        for (q, ours, fine, v) in [
            ("rotation period", &h.rot_period_days.planet, &h_fine.rot_period_days.planet, &vpl.rot_period_days),
            ("obliquity", &obl_ours, &obl_fine, &vpl.obliquity_deg),
        ] {
            let d34 = max_rel(&v[k - 2], &v[k - 1], rows);
            let d45 = max_rel(&v[k - 1], &v[k], rows);
            assert!(d34 > 2.0 * d45, "{q} {name}: VPLanet's differences {d34:e}, {d45:e} do not fall by 2");
            let ours_err = max_rel(ours, fine, rows);
            let tol = d45 + ours_err + PRINT;
            let got = max_rel(ours, &v[k], rows);
            eprintln!(
                "{} {q} {name}: max rel diff to VPLanet {got:.3e}, tol {tol:.3e} (VPLanet {d45:.3e}, ours {ours_err:.3e})",
                if cpl { "CPL" } else { "CTL" }
            );
            assert!(got <= tol, "{q} {name}: {got:e} > {tol:e}");
        }
    }

    // The lock time.
    let no_lock = LockRule::default();
    let around = evolve(gj581d(), &model, &no_lock, &[t_ours - 1.0, t_ours, t_ours + 1.0], RTOL).unwrap();
    let s = state_at(&around, 1);
    let r = super::evolve::locked_rates(&model, &s, PerBody::default()).unwrap();
    let dt_out = vpl.t_yr[1] - vpl.t_yr[0];
    let dt_vpl = vplanet_step_yr(&s, &r, eta, dt_out);
    let ddet_dt = (detuning(&model, &around, 2) - detuning(&model, &around, 0)).abs() / 2.0;
    let last_before = *before.last().unwrap();
    let vpl_rate_err = (vpl.rot_period_days[k - 1][last_before] - vpl.rot_period_days[k][last_before]).abs()
        / vpl.rot_period_days[k][last_before];
    let slack = (t_ours - t_fine).abs() + vpl_rate_err / ddet_dt;
    eprintln!(
        "{} lock: ours {t_ours:.3} yr, VPLanet (dEta 1e-5) {t_vpl:.3} yr, ours - VPLanet {:.3} yr; allowed [{:.3}, {:.3}] (VPLanet step {dt_vpl:.3} yr, slack {slack:.3e} yr); {} steps",
        if cpl { "CPL" } else { "CTL" },
        t_ours - t_vpl,
        -slack,
        dt_vpl + slack,
        h.steps
    );
    assert!(t_ours - t_vpl >= -slack && t_ours - t_vpl <= dt_vpl + slack);
}

#[test]
fn gj581d_cpl_matches_vplanet_tidelock() {
    compare_with_vplanet(true);
}

#[test]
fn gj581d_ctl_matches_vplanet_tidelock() {
    compare_with_vplanet(false);
}
