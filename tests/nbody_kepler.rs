//! Kepler drift (universal variables) against an independent solution: elements -> advance
//! the mean anomaly -> state, through `milank::elements::to_state`, which solves Kepler's
//! equation for the eccentric anomaly by Newton/bisection (no universal variables, no
//! Stumpff functions). Reference for the method: Danby 1988, ch. 6; Wisdom & Hernandez 2015.

use milank::constants::G_AU3_MSUN_YR2;
use milank::elements::{cross, dot, norm, sub, to_state, Elements, Vec3};
use milank::nbody::kepler::{kepler_drift, stumpff, KeplerStatus};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{PI, TAU};

fn random_elements(rng: &mut ChaCha8Rng, e_max: f64) -> Elements {
    Elements {
        a_au: 10f64.powf(rng.gen_range(-1.5..1.5)),
        e: rng.gen_range(0.0..e_max),
        inc: rng.gen_range(0.0..PI),
        longa: rng.gen_range(0.0..TAU),
        varpi: rng.gen_range(0.0..TAU),
        mean_anomaly: rng.gen_range(0.0..TAU),
    }
}

fn rel_err(a: Vec3, b: Vec3) -> f64 {
    norm(sub(a, b)) / norm(b)
}

/// 5000 random orbits, e in [0, 0.99], dt up to +-5 periods: position and velocity agree with
/// the mean-anomaly solution. Measured maxima (this seed): see the printed table.
#[test]
fn random_orbits_match_mean_anomaly_solution() {
    let mut rng = ChaCha8Rng::seed_from_u64(20_240_601);
    // Bins by eccentricity: [0, 0.5), [0.5, 0.9), [0.9, 0.99).
    let mut worst = [0.0f64; 3];
    let mut count = [0usize; 3];
    let mut stages = [0usize; 4];
    for _ in 0..5000 {
        let el = random_elements(&mut rng, 0.99);
        let mu = G_AU3_MSUN_YR2 * rng.gen_range(0.1..2.0);
        let n = (mu / el.a_au.powi(3)).sqrt();
        let period = TAU / n;
        let dt = rng.gen_range(-5.0..5.0) * period;
        let (mut r, mut v) = to_state(mu, &el);
        let st = kepler_drift(mu, &mut r, &mut v, dt);
        match st {
            KeplerStatus::Newton => stages[0] += 1,
            KeplerStatus::LaguerreConway => stages[1] += 1,
            KeplerStatus::Bisection => stages[2] += 1,
            _ => stages[3] += 1,
        }
        assert!(st.is_ok(), "solver failed for {el:?}, dt = {dt}");
        let el1 = Elements {
            mean_anomaly: el.mean_anomaly + n * dt,
            ..el
        };
        let (r_ref, v_ref) = to_state(mu, &el1);
        // Velocity is compared relative to the circular speed scale sqrt(mu / a).
        let ev = norm(sub(v, v_ref)) / (mu / el.a_au).sqrt();
        let er = rel_err(r, r_ref).max(ev * (1.0 - el.e));
        let bin = if el.e < 0.5 {
            0
        } else if el.e < 0.9 {
            1
        } else {
            2
        };
        worst[bin] = worst[bin].max(er);
        count[bin] += 1;
    }
    println!("orbits per e bin {count:?}; worst relative error {worst:?}; stages N/LC/B/other {stages:?}");
    // Measured (seed 20240601): 1.8e-13, 5.8e-12, 1.2e-11. The differences are dominated by
    // the oracle: for the worst 0.5 <= e < 0.9 case a 40-digit mpmath solution (Kepler's
    // equation + f and g) puts the universal-variable result at 4.4e-14 and the
    // elements path at 5.7e-12 (its eccentric-anomaly stopping rule and the conditioning
    // near pericentre, ~(1-e)^-3/2, with M + n dt spanning several periods).
    assert!(worst[0] < 1e-12, "e < 0.5: {:.3e}", worst[0]);
    assert!(worst[1] < 2e-11, "0.5 <= e < 0.9: {:.3e}", worst[1]);
    assert!(worst[2] < 1e-10, "0.9 <= e < 0.99: {:.3e}", worst[2]);
    // Newton must converge in the normal case; the fallbacks are for pathological input.
    assert_eq!(stages[0], 5000, "stages {stages:?}");
}

/// Short steps (the WH regime, dt = P/20 and below). Measured worst 5.2e-14, again the
/// oracle's: for that case the drift equals a 40-digit mpmath solution to the last bit.
#[test]
fn short_steps_at_machine_precision() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut worst = 0.0f64;
    for _ in 0..2000 {
        let el = random_elements(&mut rng, 0.7);
        let mu = G_AU3_MSUN_YR2;
        let n = (mu / el.a_au.powi(3)).sqrt();
        let dt = rng.gen_range(-0.05..0.05) * TAU / n;
        let (mut r, mut v) = to_state(mu, &el);
        assert_eq!(kepler_drift(mu, &mut r, &mut v, dt), KeplerStatus::Newton);
        let (r_ref, _) = to_state(
            mu,
            &Elements {
                mean_anomaly: el.mean_anomaly + n * dt,
                ..el
            },
        );
        worst = worst.max(rel_err(r, r_ref));
    }
    println!("short steps: worst relative position error {worst:.3e}");
    assert!(worst < 1e-13, "{worst:.3e}");
}

/// Drift by +dt then -dt returns to the start (time reversibility of the flow).
#[test]
fn time_reversible() {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut worst = 0.0f64;
    for _ in 0..2000 {
        let el = random_elements(&mut rng, 0.95);
        let mu = G_AU3_MSUN_YR2;
        let period = TAU / (mu / el.a_au.powi(3)).sqrt();
        let dt = rng.gen_range(-3.0..3.0) * period;
        let (r0, v0) = to_state(mu, &el);
        let (mut r, mut v) = (r0, v0);
        kepler_drift(mu, &mut r, &mut v, dt);
        kepler_drift(mu, &mut r, &mut v, -dt);
        worst = worst.max(rel_err(r, r0) * (1.0 - el.e));
    }
    println!("reversibility: worst relative error x (1-e) {worst:.3e}");
    assert!(worst < 1e-13, "{worst:.3e}");
}

/// Hyperbolic and parabolic-like orbits: energy and angular momentum are conserved and the
/// drift is reversible (no closed-form oracle is needed for this check).
#[test]
fn hyperbolic_orbits_conserve_invariants() {
    let mu = G_AU3_MSUN_YR2;
    for &(vfac, dt) in &[(1.5, 3.0), (1.0 + 1e-9, 2.0), (3.0, -10.0), (1.2, 0.01)] {
        let r0: Vec3 = [1.0, 0.2, -0.1];
        let vesc = (2.0 * mu / norm(r0)).sqrt();
        let v0: Vec3 = [0.1 * vesc * vfac, vesc * vfac * 0.99, 0.05 * vesc];
        let en = |r: Vec3, v: Vec3| 0.5 * dot(v, v) - mu / norm(r);
        let (mut r, mut v) = (r0, v0);
        let st = kepler_drift(mu, &mut r, &mut v, dt);
        assert!(st.is_ok());
        let de = (en(r, v) - en(r0, v0)).abs() / (mu / norm(r0));
        let dh = norm(sub(cross(r, v), cross(r0, v0))) / norm(cross(r0, v0));
        assert!(
            de < 1e-12 && dh < 1e-12,
            "vfac {vfac}: dE {de:.2e} dh {dh:.2e}"
        );
        kepler_drift(mu, &mut r, &mut v, -dt);
        assert!(
            rel_err(r, r0) < 1e-11,
            "vfac {vfac}: {:.2e}",
            rel_err(r, r0)
        );
    }
}

/// Steps of 1000 periods: whole periods are removed exactly, the result equals a short drift.
#[test]
fn very_long_steps() {
    let mu = G_AU3_MSUN_YR2;
    let el = Elements {
        a_au: 0.7,
        e: 0.6,
        inc: 0.3,
        longa: 1.0,
        varpi: 2.0,
        mean_anomaly: 0.5,
    };
    let n = (mu / el.a_au.powi(3)).sqrt();
    let dt = 1000.37 * TAU / n;
    let (mut r, mut v) = to_state(mu, &el);
    assert!(kepler_drift(mu, &mut r, &mut v, dt).is_ok());
    let (r_ref, _) = to_state(
        mu,
        &Elements {
            mean_anomaly: el.mean_anomaly + n * dt,
            ..el
        },
    );
    assert!(rel_err(r, r_ref) < 1e-11, "{:.3e}", rel_err(r, r_ref));
}

/// Stumpff functions against closed forms, on both sides of the series/closed-form switch.
#[test]
fn stumpff_functions() {
    for &z in &[
        -30.0, -1.0001, -1.0, -0.3, -1e-8, 0.0, 1e-8, 0.2, 0.9999, 1.0, 1.0001, 7.0, 40.0,
    ] {
        let c = stumpff(z);
        let (c0, c1, c2, c3) = if z > 0.0 {
            let x: f64 = z.sqrt();
            (
                x.cos(),
                x.sin() / x,
                (1.0 - x.cos()) / z,
                (x - x.sin()) / (z * x),
            )
        } else if z < 0.0 {
            let x: f64 = (-z).sqrt();
            (
                x.cosh(),
                x.sinh() / x,
                (x.cosh() - 1.0) / -z,
                (x.sinh() - x) / (-z * x),
            )
        } else {
            (1.0, 1.0, 0.5, 1.0 / 6.0)
        };
        // Closed forms lose digits to cancellation at small |z|: tolerance relative to that.
        let tol = if z.abs() < 1e-3 { 1e-7 } else { 1e-13 };
        for (got, want) in c.iter().zip([c0, c1, c2, c3]) {
            assert!(
                (got - want).abs() <= tol * want.abs().max(1.0),
                "z = {z}: {got} vs {want}"
            );
        }
        // Identity c0 + z c2 = 1 and c1 + z c3 = 1 hold to rounding everywhere.
        assert!((c[0] + z * c[2] - 1.0).abs() < 1e-14 * (1.0 + (z * c[2]).abs()));
        assert!((c[1] + z * c[3] - 1.0).abs() < 1e-14 * (1.0 + (z * c[3]).abs()));
    }
}

/// NaN guard: non-finite input or mu <= 0 leaves the state untouched.
#[test]
fn nan_guard() {
    let mu = G_AU3_MSUN_YR2;
    let (r0, v0): (Vec3, Vec3) = ([1.0, 0.0, 0.0], [0.0, 6.0, 0.0]);
    for (m, r, v, dt) in [
        (mu, [f64::NAN, 0.0, 0.0], v0, 0.1),
        (mu, r0, [0.0, f64::INFINITY, 0.0], 0.1),
        (-1.0, r0, v0, 0.1),
        (mu, [0.0; 3], v0, 0.1),
        (mu, r0, v0, f64::NAN),
    ] {
        let (mut rr, mut vv) = (r, v);
        let st = kepler_drift(m, &mut rr, &mut vv, dt);
        assert_eq!(st, KeplerStatus::NonFinite);
        assert!(!st.is_ok(), "a refused drift must not read as ok");
        assert_eq!(rr.map(f64::to_bits), r.map(f64::to_bits));
        assert_eq!(vv.map(f64::to_bits), v.map(f64::to_bits));
    }
    let (mut r, mut v) = (r0, v0);
    let st = kepler_drift(mu, &mut r, &mut v, 0.0);
    assert_eq!(st, KeplerStatus::Zero);
    assert!(st.is_ok());
    assert_eq!((r, v), (r0, v0));
}

/// No systematic round-off drift: 4e6 drifts of dt = P/20 (e = 0.187, a Kepler-62 c-like
/// orbit) keep the Kepler energy to a random walk (~sqrt(N) eps = 2e-13; measured 1.8e-13
/// after 2e6). Before `gdot` was derived from the Lagrange identity the same run drifted
/// linearly to 1.3e-12 (3e-19 per drift), enough to dominate a 1e5-yr WH run.
#[test]
fn no_round_off_bias_in_energy() {
    let mu = G_AU3_MSUN_YR2 * 0.69;
    let el = Elements {
        a_au: 0.0553,
        e: 0.187,
        inc: 0.01,
        longa: 1.0,
        varpi: 4.0,
        mean_anomaly: 0.0,
    };
    let (mut r, mut v) = to_state(mu, &el);
    let en = |r: Vec3, v: Vec3| 0.5 * dot(v, v) - mu / norm(r);
    let e0 = en(r, v);
    let dt = TAU * (el.a_au.powi(3) / mu).sqrt() / 20.0 * 1.0137;
    for _ in 0..4_000_000 {
        kepler_drift(mu, &mut r, &mut v, dt);
    }
    let de = ((en(r, v) - e0) / e0).abs();
    println!("4e6 drifts: |dE/E| = {de:.3e}");
    assert!(de < 6e-13, "{de:.3e}");
}
