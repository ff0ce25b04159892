//! Tests of [`super::evolve`]: GJ 581 d against VPLanet's own TideLock runs, a closed form
//! of CPL spin-down with the orbit it feeds, the conservation of angular momentum under
//! CTL, the spin of a locked body, and bad input.

use super::cpl::CplEquilibrium;
use super::evolve::{equilibrium_rotation_rate_rad_yr, evolve, LockRule, TideHistory, TideModel};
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
/// file sets no `dMaxLockDiff`: EqTide's default 0, never) never.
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

/// GJ 581 d's pair (its fixed parameters) with the state at output `i` of `h`.
fn state_at(h: &TideHistory, i: usize) -> PairState {
    h.state_at(&gj581d(), i)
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
    assert_eq!(
        before.len() + after.len(),
        vpl.t_yr.len(),
        "an output between the locks"
    );
    let obl_ours: Vec<f64> = h
        .obliquity_rad
        .planet
        .iter()
        .map(|x| x * DEG_PER_RAD)
        .collect();
    let obl_fine: Vec<f64> = h_fine
        .obliquity_rad
        .planet
        .iter()
        .map(|x| x * DEG_PER_RAD)
        .collect();
    const PRINT: f64 = 5e-16;
    for (name, rows) in [("before the lock", &before), ("after the lock", &after)] {
        for (q, ours, fine, v) in [
            (
                "rotation period",
                &h.rot_period_days.planet,
                &h_fine.rot_period_days.planet,
                &vpl.rot_period_days,
            ),
            ("obliquity", &obl_ours, &obl_fine, &vpl.obliquity_deg),
        ] {
            let d34 = max_rel(&v[k - 2], &v[k - 1], rows);
            let d45 = max_rel(&v[k - 1], &v[k], rows);
            assert!(
                d34 > 2.0 * d45,
                "{q} {name}: VPLanet's differences {d34:e}, {d45:e} do not fall by 2"
            );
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
    let around = evolve(
        gj581d(),
        &model,
        &no_lock,
        &[t_ours - 1.0, t_ours, t_ours + 1.0],
        RTOL,
    )
    .unwrap();
    let s = state_at(&around, 1);
    let r = super::evolve::locked_rates(&model, &s, PerBody::default()).unwrap();
    let dt_out = vpl.t_yr[1] - vpl.t_yr[0];
    let dt_vpl = vplanet_step_yr(&s, &r, eta, dt_out);
    let ddet_dt = (detuning(&model, &around, 2) - detuning(&model, &around, 0)).abs() / 2.0;
    let last_before = *before.last().unwrap();
    let vpl_rate_err =
        (vpl.rot_period_days[k - 1][last_before] - vpl.rot_period_days[k][last_before]).abs()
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

/// The bound of the global relative error of a smooth component after `steps` steps of
/// DOP853 at relative tolerance `rtol`: each accepted step's error estimate is at most the
/// tolerance in the RMS norm over the 6 components, so at most `sqrt(6) rtol |y|` in one
/// component; the errors of the steps add (no amplification over these monotone
/// evolutions); one more step's worth for the dense output.
fn global_bound(steps: u64, rtol: f64) -> f64 {
    (steps as f64 + 1.0) * 6f64.sqrt() * rtol
}

/// Test (b): CPL at e = 0 and zero obliquities, with no tide on the star (k2 = 0): the
/// spin-down and the orbit it feeds in closed form. With `Omega > n` the planet's
/// `Gamma_orb = Gamma_rot = 4`, `Z = A a^(-15/2)` (`A = 3 G^2 k2 M_s^2 M R^5 / (Q
/// sqrt(G M))`), so `da/dt = A / (G M_s M_p) a^(-11/2)`: `a^(13/2) = a0^(13/2) + 13/2 A /
/// (G M_s M_p) t`; the rates conserve angular momentum exactly here, so `C Omega(t) = C
/// Omega0 - (L_orb(a) - L_orb(a0))`. The lock is where `(Omega - n) / n = d` (found on the
/// closed form by bisection); after it Fleming's `da/dt` vanishes (`7 e^2 + sin^2 psi =
/// 0`), so `a` and `Omega = n` stay at their values at the lock.
#[test]
fn cpl_circular_spin_down_and_lock_follow_the_closed_form() {
    let mut s = gj581d();
    s.e = 0.0;
    s.planet.obliquity_rad = 0.0;
    s.star.k2 = 0.0;
    let q = GJ_Q.planet;
    let model = TideModel::Cpl {
        q: GJ_Q,
        equilibrium: CplEquilibrium::Discrete,
    };
    let d = 0.01;
    let lock = LockRule {
        max_lock_diff: PerBody {
            star: None,
            planet: Some(d),
        },
        force_eq_spin: PerBody::default(),
    };
    let (ms, mp) = (s.star.mass_msun, s.planet.mass_msun);
    let m = ms + mp;
    let g = crate::constants::G_AU3_MSUN_YR2;
    let p = &s.planet;
    let a_coef = 3.0 * g * g * p.k2 * ms * ms * m * p.radius_au.powi(5) / (q * (g * m).sqrt());
    let k = a_coef / (g * ms * mp);
    let a0 = s.a_au;
    let c = p.moment_of_inertia();
    let l_orb = |a: f64| ms * mp / m * (g * m * a).sqrt();
    let a_of = |t: f64| (a0.powf(6.5) + 6.5 * k * t).powf(1.0 / 6.5);
    let w_of = |t: f64| p.rot_rate_rad_yr - (l_orb(a_of(t)) - l_orb(a0)) / c;
    let n_of = |a: f64| (g * m / (a * a * a)).sqrt();
    let det = |t: f64| (w_of(t) - n_of(a_of(t))) / n_of(a_of(t));
    // The closed-form lock time.
    let (mut lo, mut hi) = (0.0, 1e10);
    assert!(det(hi) < d);
    while hi - lo > 1e-9 * hi {
        let mid = 0.5 * (lo + hi);
        if det(mid) < d {
            hi = mid
        } else {
            lo = mid
        }
    }
    let t_lock = 0.5 * (lo + hi);
    let t_out: Vec<f64> = (0..=40)
        .map(|i| i as f64 * 2.0 * t_lock / 40.0 + 1.0)
        .collect();
    let h = evolve(s, &model, &lock, &t_out, RTOL).unwrap();
    let bound = global_bound(h.steps, RTOL);
    let got_lock = h.lock_time_yr.planet.expect("locks");
    // The lock time error caused by a relative error `bound` of Omega and of n (1.5 bound
    // from a): over the rate of change of the detuning.
    let ddet = (det(t_lock + 1.0) - det(t_lock - 1.0)).abs() / 2.0;
    let tol_lock = 2.5 * bound / ddet + 1e-9 * t_lock;
    eprintln!(
        "closed form: lock {t_lock:.4} yr, evolve {got_lock:.4} yr (diff {:.3e} yr, tol {tol_lock:.3e}); {} steps, bound {bound:.2e}",
        got_lock - t_lock,
        h.steps
    );
    assert!((got_lock - t_lock).abs() <= tol_lock);
    let (mut worst_w, mut worst_a) = (0.0f64, 0.0f64);
    for (i, &t) in t_out.iter().enumerate() {
        let te = t.min(got_lock);
        let (a_ref, w_ref) = if t < got_lock {
            (a_of(t), w_of(t))
        } else {
            (a_of(te), n_of(a_of(te)))
        };
        let w = TAU / h.rot_period_days.planet[i] * DAYS_PER_YEAR;
        // After the lock the spin is n at the lock: the closed-form state there has the
        // error of the lock time times the rate of n (through a) before it.
        let rel_w = (w - w_ref).abs() / w_ref;
        let rel_a = (h.a_au[i] - a_ref).abs() / a_ref;
        worst_w = worst_w.max(rel_w);
        worst_a = worst_a.max(rel_a);
        assert_eq!(h.locked.planet[i], t >= got_lock);
        assert_eq!(h.e[i], 0.0);
        assert_eq!(h.obliquity_rad.planet[i], 0.0);
        let tol_after = if t >= got_lock {
            // n(a) changes at 1.5 (da/dt)/a relative per year before the lock.
            1.5 * k * a_ref.powf(-6.5) * tol_lock
        } else {
            0.0
        };
        assert!(rel_w <= bound + tol_after, "t {t}: Omega {rel_w:e}");
        assert!(rel_a <= bound + tol_after, "t {t}: a {rel_a:e}");
    }
    eprintln!("closed form: worst relative error of Omega {worst_w:.2e}, of a {worst_a:.2e}");
    // The spin changed by far more than the bound (from 1 day to the orbital period), so
    // the test is not vacuous; the orbit moved little (its momentum is much the larger),
    // so Omega falls almost linearly in time.
    assert!(1.0 - w_of(t_lock) / p.rot_rate_rad_yr > 1e3 * bound);
    eprintln!(
        "closed form: a grew by {:.2e} before the lock",
        a_of(t_lock) / a0 - 1.0
    );
}

/// Test (c): CTL with aligned spins (both obliquities zero), e = 0.38, no locking: the
/// total angular momentum `L_orb + C_s Omega_s + C_p Omega_p` is conserved exactly by the
/// equations, so its drift is the integration error: at most [`global_bound`] times
/// `sum_i |dL/dy_i| |y_i|` (`L_orb / 2` through `a`, `L_orb e^2 / (1 - e^2)` through `e`,
/// the spins through their rates), over `L`.
#[test]
fn ctl_aligned_spins_conserve_angular_momentum() {
    let mut s = gj581d();
    s.planet.obliquity_rad = 0.0;
    let model = TideModel::Ctl {
        tau_yr: gj_tau_yr(),
    };
    let t_out: Vec<f64> = (0..=20).map(|i| i as f64 * 1e7).collect();
    let h = evolve(s, &model, &LockRule::default(), &t_out, RTOL).unwrap();
    let l_of = |i: usize| -> (f64, f64, f64) {
        let st = state_at(&h, i);
        let l_orb = st.orbital_angular_momentum();
        let spins = st.star.spin_angular_momentum() + st.planet.spin_angular_momentum();
        let sens = l_orb / 2.0 + l_orb * st.e * st.e / (1.0 - st.e * st.e) + spins;
        (l_orb + spins, sens, st.planet.spin_angular_momentum())
    };
    let (l0, _, s0) = l_of(0);
    let bound = global_bound(h.steps, RTOL);
    let mut worst = 0.0f64;
    for i in 0..t_out.len() {
        let (l, sens, _) = l_of(i);
        // The star's spin rate is read back from a period: a few roundings of it.
        let tol = bound * sens / l0 + 8.0 * f64::EPSILON;
        let drift = (l - l0).abs() / l0;
        worst = worst.max(drift);
        assert!(drift <= tol, "t {}: drift {drift:e} > {tol:e}", t_out[i]);
    }
    let (_, _, s_end) = l_of(t_out.len() - 1);
    eprintln!(
        "CTL angular momentum: worst drift {worst:.2e} of L over {} steps (bound {:.2e}); the planet's spin momentum changed by {:.2e} of L",
        h.steps,
        bound,
        (s_end - s0).abs() / l0
    );
    // The exchange being conserved is larger than the bound (a code that dropped the
    // orbit's share of the torque would fail by that much).
    assert!((s_end - s0).abs() / l0 > 10.0 * bound);
}

/// Test (d): after a lock the rotation period is the equilibrium period of the orbit at
/// every output (the same arithmetic: `2 pi / Omega_eq` in days, two roundings, so 4
/// ulps), and that period follows the orbit (it changes as `a` and `e` do); with
/// `force_eq_spin` the body is locked from t = 0.
#[test]
fn a_locked_spin_is_the_equilibrium_spin_at_every_output() {
    let t_out: Vec<f64> = (0..=50).map(|i| i as f64 * 2e7).collect();
    for cpl in [true, false] {
        let model = gj_model(cpl);
        let h = run_gj(cpl, &t_out, RTOL);
        let t_lock = h.lock_time_yr.planet.unwrap();
        let mut periods = Vec::new();
        for i in 0..t_out.len() {
            assert_eq!(h.locked.planet[i], t_out[i] > t_lock);
            if !h.locked.planet[i] {
                continue;
            }
            let s = state_at(&h, i);
            let w_eq = equilibrium_rotation_rate_rad_yr(&model, &s, true).unwrap();
            let p_eq = TAU / w_eq * DAYS_PER_YEAR;
            let p = h.rot_period_days.planet[i];
            assert!(
                (p - p_eq).abs() <= 4.0 * f64::EPSILON * p_eq,
                "t {}: {p} vs {p_eq}",
                t_out[i]
            );
            periods.push(p);
        }
        let change = (periods[periods.len() - 1] - periods[0]).abs() / periods[0];
        eprintln!(
            "{} locked outputs: {}, equilibrium period changed by {change:.2e}",
            if cpl { "CPL" } else { "CTL" },
            periods.len()
        );
        assert!(periods.len() > 40 && change > 1e-6);
    }
    let lock = LockRule {
        max_lock_diff: PerBody::default(),
        force_eq_spin: PerBody {
            star: false,
            planet: true,
        },
    };
    let model = gj_model(true);
    let h = evolve(gj581d(), &model, &lock, &[0.0, 1e8], RTOL).unwrap();
    assert_eq!(h.lock_time_yr.planet, Some(0.0));
    for i in 0..2 {
        let w_eq = equilibrium_rotation_rate_rad_yr(&model, &state_at(&h, i), true).unwrap();
        let p_eq = TAU / w_eq * DAYS_PER_YEAR;
        assert!((h.rot_period_days.planet[i] - p_eq).abs() <= 4.0 * f64::EPSILON * p_eq);
    }
}

/// Test (e): bad input is an error, not a run.
#[test]
fn bad_input_is_an_error() {
    let model = gj_model(true);
    let lock = gj_lock();
    let ok = [0.0, 1.0, 2.0];
    assert!(evolve(gj581d(), &model, &lock, &ok, RTOL).is_ok());
    for tol in [-1e-10, 0.0, f64::NAN, f64::INFINITY, 1.0] {
        let r = evolve(gj581d(), &model, &lock, &ok, tol);
        assert!(
            matches!(r, Err(crate::error::Error::Invalid { .. })),
            "rel_tol {tol}: {r:?}"
        );
    }
    for t in [
        vec![0.0, 2.0, 1.0],
        vec![0.0, f64::NAN],
        vec![0.0, f64::INFINITY],
        vec![-1.0, 0.0],
    ] {
        let r = evolve(gj581d(), &model, &lock, &t, RTOL);
        assert!(
            matches!(r, Err(crate::error::Error::Invalid { .. })),
            "t_out {t:?}: {r:?}"
        );
    }
    let bad_lock = LockRule {
        max_lock_diff: PerBody {
            star: None,
            planet: Some(-0.01),
        },
        force_eq_spin: PerBody::default(),
    };
    assert!(evolve(gj581d(), &model, &bad_lock, &ok, RTOL).is_err());
    let bad_q = TideModel::Cpl {
        q: PerBody {
            star: 1e6,
            planet: 0.0,
        },
        equilibrium: CplEquilibrium::Discrete,
    };
    assert!(evolve(gj581d(), &bad_q, &lock, &ok, RTOL).is_err());
    let mut bad_state = gj581d();
    bad_state.e = 1.0;
    assert!(evolve(bad_state, &model, &lock, &ok, RTOL).is_err());
}
