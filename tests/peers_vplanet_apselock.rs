//! milank's tidal RD4 orbit against VPLanet 2.5.36 on its ApseLock example (issue 22):
//! CoRoT-7 b and c, each with EqTide CPL (Q 100, k2 0.3, dMaxLockDiff 0.01), the star's
//! EqTide (Q 1e6, k2 0.5, raised by both), DistOrb RD4, 10 Myr. milank has no stellar
//! evolution, so the comparison is on the example with the star's `stellar` removed and its
//! radius fixed at the Baraffe radius of the start (`data/vplanet/runs/apselock_fixed_star`,
//! imported by `milank import` with nothing dropped; VPLanet's run:
//! `data/peers/vplanet_apselock.csv`, `validation/peers/vplanet_apselock.py`; the example as
//! shipped, with stellar, is stored beside it for reference and not compared).
//!
//! What differs between the two codes, and so what the tolerances hold:
//! - VPLanet's RD4 has alpha^4 where the f4 term has alpha^3 (validation/peers/README.md,
//!   defect 1; on ApseLock without tides it alone gives 0.011 in e and 13 deg in varpi over
//!   1e4 yr). While the eccentricities are large (e_b up to 0.23 in the first Myr) the two
//!   e histories differ by that much, so the tidal migration (the locked planet's `da/dt` is
//!   `~ 7 e^2`, Fleming et al. 2018) differs; once the eccentricities have damped (e < 0.025
//!   after 6 Myr) the defect's term, fourth order in e, is ~e^2 < 6e-4 of the secular rates.
//! - VPLanet recomputes its Laplace coefficients only when they have changed by `dDfcrit`
//!   (default 0.1, `vplanet -H`): over this run, whose alpha moves by 3%, it holds them at
//!   their start, which milank reproduces with `[tides] alpha_rel_tol = 1`; milank's default
//!   (1e-6) follows alpha, and the locked mode's `e_b / e_c` then matches the Laplace-Lagrange
//!   eigenvector at the final semi-major axes instead (checked below).
//! - VPLanet records a lock at the start of the step in which its test passes; milank at the
//!   crossing of the band (bisection on the dense output).

mod common;

use std::collections::BTreeMap;

use milank::case::vplanet::import;
use milank::case::{Case, RunOverrides};
use milank::orbit::ll2::{ll_matrices, LlInput};
use milank::simulate::RunResult;

/// VPLanet's rows by time: b (rot, longp, a, e), c (rot, longp, a, e).
fn vplanet_rows() -> BTreeMap<i64, [f64; 8]> {
    let text = std::fs::read_to_string(common::repo("data/peers/vplanet_apselock.csv")).unwrap();
    let mut rows = BTreeMap::new();
    for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let x: Vec<f64> = line.split(',').map(|s| s.parse().unwrap()).collect();
        rows.insert(
            x[0].round() as i64,
            [x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8]],
        );
    }
    rows
}

/// VPLanet's lock times from the CSV's header, (b, c), yr.
fn vplanet_lock_times() -> (f64, f64) {
    let text = std::fs::read_to_string(common::repo("data/peers/vplanet_apselock.csv")).unwrap();
    let at = |name: &str| -> f64 {
        let key = format!("# VPLanet: {name} spin locked at ");
        let line = text.lines().find(|l| l.starts_with(&key)).unwrap();
        line[key.len()..]
            .split_whitespace()
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    (at("b"), at("c"))
}

fn run(alpha_rel_tol: Option<f64>) -> (Case, RunResult) {
    let imp = import(
        &common::repo("data/vplanet/runs/apselock_fixed_star/vpl.in"),
        false,
    )
    .unwrap();
    let mut toml = imp.toml.clone();
    if let Some(x) = alpha_rel_tol {
        let at = "dynamic_j2 = false    # bCalcDynEllip";
        assert!(toml.contains(at));
        toml = toml.replace(at, &format!("{at}\nalpha_rel_tol = {x:?}"));
    }
    let case = Case::from_str(
        &toml,
        std::path::Path::new("apselock.toml"),
        &RunOverrides::default(),
    )
    .unwrap();
    let res = case.run().unwrap();
    (case, res)
}

/// `(a, e, varpi_deg)` of `body` at every output, by time.
fn orbit(res: &RunResult, body: &str) -> BTreeMap<i64, (f64, f64, f64)> {
    res.body(body)
        .unwrap()
        .orbit
        .iter()
        .map(|r| {
            let (e, _, _, varpi) = r.elements();
            (r.t_yr.round() as i64, (r.a_au, e, varpi.to_degrees()))
        })
        .collect()
}

/// The slow mode's damping rate `ln(e_c(6 Myr) / e_c(10 Myr)) / 4 Myr` and `e_b / e_c` at 6,
/// 8 and 10 Myr.
fn late_state(eb: impl Fn(i64) -> f64, ec: impl Fn(i64) -> f64) -> (f64, [f64; 3]) {
    let rate = (ec(6_000_000) / ec(10_000_000)).ln() / 4.0e6;
    let ratio = [6_000_000, 8_000_000, 10_000_000].map(|t| eb(t) / ec(t));
    (rate, ratio)
}

fn wrap180(x: f64) -> f64 {
    (x + 180.0).rem_euclid(360.0) - 180.0
}

/// The tidal migration, the apsidal lock and the locked mode against VPLanet, with its
/// coefficients held as VPLanet held them (`alpha_rel_tol = 1`), and milank's own default
/// against the Laplace-Lagrange eigenvector of the final orbits.
///
/// Tolerances (module docs): `a` of both planets at every output within 10% of b's tidal
/// migration (a_b falls by 6.3%): 6e-3 relative, the e-history difference of the f4 defect;
/// after 6 Myr the slow mode's damping rate and `e_b / e_c` within 3e-3 relative (the
/// defect's ~e^2 < 6e-4, and the `a` difference, < 3e-4, times the `a^(13/2)` of the tidal
/// damping) and the locked apse difference within 0.05 deg; the lock times within 1%
/// (VPLanet's step). Measured: printed.
#[test]
fn apselock_against_vplanet() {
    let v = vplanet_rows();
    let (_, held) = run(Some(1.0));
    let (case, exact) = run(None);
    for (label, res) in [("held", &held), ("default", &exact)] {
        let (b, c) = (orbit(res, "b"), orbit(res, "c"));
        assert_eq!(b.len(), v.len(), "{label}: rows");
        let mut worst: f64 = 0.0;
        for (t, row) in &v {
            worst = worst
                .max((b[t].0 / row[2] - 1.0).abs())
                .max((c[t].0 / row[6] - 1.0).abs());
        }
        println!("{label}: worst relative a difference {worst:e}");
        assert!(worst < 6e-3, "{label}: a differs by {worst:e}");
        let a_min = b.values().map(|x| x.0).fold(f64::INFINITY, f64::min);
        assert!(a_min < 0.0188 * 0.95, "b migrates: {a_min}");
        // The apses are locked, aligned, in both codes.
        for t in [6_000_000, 8_000_000, 10_000_000] {
            let mine = wrap180(b[&t].2 - c[&t].2);
            let theirs = wrap180(v[&t][1] - v[&t][5]);
            assert!(
                (mine - theirs).abs() < 0.05,
                "{label} t {t}: {mine} vs {theirs}"
            );
            assert!(
                mine.abs() < 0.1,
                "{label} t {t}: apses locked aligned ({mine} deg)"
            );
        }
    }
    let (b, c) = (orbit(&held, "b"), orbit(&held, "c"));
    let (rate, ratio) = late_state(|t| b[&t].1, |t| c[&t].1);
    let (v_rate, v_ratio) = late_state(|t| v[&t][3], |t| v[&t][7]);
    println!("held: rate {rate:e} vs VPLanet {v_rate:e}; e_b/e_c {ratio:?} vs {v_ratio:?}");
    assert!((rate / v_rate - 1.0).abs() < 3e-3, "{rate:e} vs {v_rate:e}");
    for (m, w) in ratio.iter().zip(v_ratio) {
        assert!((m / w - 1.0).abs() < 3e-3, "{m} vs {w}");
    }
    // milank's default follows alpha: its locked ratio is the Laplace-Lagrange eigenvector
    // of the orbits at 10 Myr (the damping shifts it by (rate/g)^2 ~ 1e-7, the
    // eccentricities, 0.007, by e^2 ~ 5e-5): within 1e-3. VPLanet's differs by more.
    let (b, c) = (orbit(&exact, "b"), orbit(&exact, "c"));
    let (_, ratio) = late_state(|t| b[&t].1, |t| c[&t].1);
    let sys = case.prepare().unwrap();
    let t_end = 10_000_000;
    let inp = LlInput {
        star_mass_msun: sys.star_mass_msun,
        masses_msun: sys.bodies.iter().map(|x| x.mass_msun).collect(),
        a_au: vec![b[&t_end].0, c[&t_end].0],
        hkpq: vec![[0.0; 4]; 2],
        gr: vec![false, false],
    };
    let (am, _) = ll_matrices(&inp);
    // The aligned mode's eigenvector of [[A00, A01], [A10, A11]]: v_b / v_c = A01 / (g - A00).
    let tr = am[(0, 0)] + am[(1, 1)];
    let det = am[(0, 0)] * am[(1, 1)] - am[(0, 1)] * am[(1, 0)];
    let ll = [
        (tr + (tr * tr - 4.0 * det).sqrt()) / 2.0,
        (tr - (tr * tr - 4.0 * det).sqrt()) / 2.0,
    ]
    .map(|g| am[(0, 1)] / (g - am[(0, 0)]));
    let aligned = ll.into_iter().find(|r| *r > 0.0).unwrap();
    println!("default: e_b/e_c {ratio:?}; LL2 aligned eigenvector at 10 Myr {aligned}; VPLanet {v_ratio:?}");
    assert!(
        (ratio[2] / aligned - 1.0).abs() < 1e-3,
        "{} vs {aligned}",
        ratio[2]
    );
    assert!(
        (v_ratio[2] / aligned - 1.0).abs() > 3e-3,
        "VPLanet's held coefficients show"
    );
    // Lock times (the spin runs of b and c).
    let (vb, vc) = vplanet_lock_times();
    let lock = |name: &str| {
        exact
            .body(name)
            .unwrap()
            .tides
            .as_ref()
            .unwrap()
            .lock_time_yr
            .unwrap()
    };
    println!(
        "lock times: b {} vs {vb}, c {} vs {vc}",
        lock("b"),
        lock("c")
    );
    assert!((lock("b") / vb - 1.0).abs() < 1e-2);
    assert!((lock("c") / vc - 1.0).abs() < 1e-2);
}
