//! Tests of the coupled spin + tides solver ([`super::tidal`]) against independent
//! references: [`crate::tides::evolve::evolve_fixed_orbit`] (the tides alone on the same
//! fixed orbit), the closed-form obliquity damping of a locked planet (Heller, Leconte &
//! Barnes 2011, A&A 528, A27, their CPL `dpsi/dt`), and the precession-constant laws of
//! seed paper Eq. 29 with fixed or hydrostatic `J2`.

use super::tidal::{integrate_spin_tidal, SpinTide, TidalEquations, TidalStart};
use super::{SpinParams, SpinState};
use crate::constants::{DAYS_PER_YEAR, G_AU3_MSUN_YR2, MEARTH_MSUN, REARTH_AU};
use crate::error::Result;
use crate::integrate::Options;
use crate::orbit::{OrbitHistory, OrbitSample};
use crate::system::SpinPhysics;
use crate::tides::cpl::CplEquilibrium;
use crate::tides::evolve::{evolve_fixed_orbit, LockRule, TideModel};
use crate::tides::{PairState, PerBody, TidalBody};
use std::f64::consts::TAU;

/// A circular orbit in the reference plane, fixed in time: no inclination forcing
/// (`A = B = Gamma = 0`), so only the tide changes the obliquity.
struct FixedOrbit {
    a_au: f64,
}

impl OrbitHistory for FixedOrbit {
    fn n_bodies(&self) -> usize {
        1
    }
    fn sample(&mut self, _body: usize, _t_yr: f64) -> Result<OrbitSample> {
        Ok(OrbitSample {
            a_au: self.a_au,
            ..OrbitSample::default()
        })
    }
}

const STAR_MSUN: f64 = 0.3;
const A_AU: f64 = 0.05;
const Q: f64 = 100.0;
const K2: f64 = 0.3;
const MOI: f64 = 0.33;

fn params(rot_period_days: f64) -> SpinParams {
    let mut physics = SpinPhysics::new(rot_period_days);
    physics.moi = MOI;
    SpinParams {
        star_mass_msun: STAR_MSUN,
        body_mass_msun: MEARTH_MSUN,
        radius_au: REARTH_AU,
        physics,
        obliquity0_rad: 0.0,
        gr: false,
    }
}

fn cpl_model() -> TideModel {
    TideModel::Cpl {
        q: PerBody { star: Q, planet: Q },
        equilibrium: CplEquilibrium::Discrete,
    }
}

fn tide(max_lock_diff: Option<f64>, force: bool, dynamic_j2: bool) -> SpinTide {
    SpinTide {
        model: cpl_model(),
        k2: K2,
        max_lock_diff,
        force_eq_spin: force,
        dynamic_j2,
    }
}

/// The spin runs' options (as the run engine sets them: DOP853, atol = rtol / 100).
fn opts(rtol: f64) -> Options {
    Options {
        rtol,
        atol: rtol * 1e-2,
        method: super::SPIN_METHOD,
        ..Default::default()
    }
}

/// The same pair for [`evolve_fixed_orbit`]: the star without a tide.
fn pair(rot_period_days: f64, obliquity_rad: f64) -> PairState {
    let n = (G_AU3_MSUN_YR2 * (STAR_MSUN + MEARTH_MSUN) / A_AU.powi(3)).sqrt();
    PairState {
        star: TidalBody {
            mass_msun: STAR_MSUN,
            radius_au: REARTH_AU,
            k2: 0.0,
            rad_gyra: 1.0,
            rot_rate_rad_yr: n,
            obliquity_rad: 0.0,
        },
        planet: TidalBody {
            mass_msun: MEARTH_MSUN,
            radius_au: REARTH_AU,
            k2: K2,
            rad_gyra: MOI.sqrt(),
            rot_rate_rad_yr: TAU / rot_period_days * DAYS_PER_YEAR,
            obliquity_rad,
        },
        a_au: A_AU,
        e: 0.0,
    }
}

/// The fixed orbit's mean motion, rad/yr.
fn mean_motion_rad_yr() -> f64 {
    (G_AU3_MSUN_YR2 * (STAR_MSUN + MEARTH_MSUN) / A_AU.powi(3)).sqrt()
}

/// The CPL obliquity damping rate of a planet held at `Omega = n` on the fixed circular
/// orbit, 1/yr: `Z (1 + X) / (2 C n^2)` with `Z = 3 G^2 k2 M*^2 (M* + m) R^5 / (n a^9 Q)`,
/// `X = rg^2 R^2 n a n / (G M*)` (Heller et al. 2011's `dpsi/dt` with `eps_0 = 0`, `eps_8 =
/// -1`, `eps_9 = 1`), written out from the paper, not from the module.
fn locked_damping_rate_per_yr() -> f64 {
    let n = mean_motion_rad_yr();
    let z = 3.0
        * G_AU3_MSUN_YR2.powi(2)
        * K2
        * STAR_MSUN.powi(2)
        * (STAR_MSUN + MEARTH_MSUN)
        * REARTH_AU.powi(5)
        / (n * A_AU.powi(9) * Q);
    let c = MOI * MEARTH_MSUN * REARTH_AU * REARTH_AU;
    let x = MOI * REARTH_AU * REARTH_AU * n * A_AU * n / (G_AU3_MSUN_YR2 * STAR_MSUN);
    z * (1.0 + x) / (2.0 * c * n * n)
}

fn times(years: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|i| years * i as f64 / n as f64).collect()
}

/// (a) With no inclination forcing on a fixed orbit, the coupled run's obliquity, rotation
/// period and lock time are those of the tides alone on that orbit (a second integration,
/// by another integrator loop, of the same tidal equations in `(Omega, psi)` instead of
/// the spin-axis vector, at rtol 1e-11), under CPL and CTL. Measured at rtol 1e-10 over
/// 2e5 yr (~1e4 precession periods): CPL (lock at 2.82e4 yr) obliquity within 7.4e-9 rad,
/// period within 9.2e-9 relative, lock time within 1.8e-9 relative; CTL (tau = 790 s, lock
/// at 1.78e4 yr) 2.1e-9 rad, 2.8e-10, 3.0e-10. Bounds 2e-8 (rad, relative) and 1e-7 (lock).
#[test]
fn matches_tides_alone_on_a_fixed_orbit() {
    let ctl = TideModel::Ctl {
        tau_yr: PerBody {
            star: 0.0,
            planet: 790.0 / crate::constants::SECONDS_PER_YEAR,
        },
    };
    for model in [cpl_model(), ctl] {
        check_against_tides_alone(model);
    }
}

fn check_against_tides_alone(model: TideModel) {
    let (p0, eps0) = (1.0, 30f64.to_radians());
    let t = times(2.0e5, 200);
    let lock = LockRule {
        max_lock_diff: PerBody {
            star: None,
            planet: Some(0.01),
        },
        force_eq_spin: PerBody::default(),
    };
    let reference = evolve_fixed_orbit(pair(p0, eps0), &model, &lock, &t, 1e-11).unwrap();
    let mut tide = tide(Some(0.01), false, false);
    tide.model = model;
    let start = TidalStart {
        params: params(p0),
        tide,
        init: SpinState::from_angles(eps0, 1.0),
    };
    let run = integrate_spin_tidal(
        &mut FixedOrbit { a_au: A_AU },
        0,
        &start,
        0.0,
        &t,
        opts(1e-10),
    )
    .unwrap();
    let lock_ref = reference.lock_time_yr.planet.expect("the reference locks");
    let lock_run = run.lock_time_yr.expect("the coupled run locks");
    assert!(lock_ref > 1e3 && lock_ref < 1.9e5, "lock at {lock_ref} yr");
    assert!(
        (lock_run - lock_ref).abs() < 1e-7 * lock_ref,
        "{lock_run} vs {lock_ref}"
    );
    for i in 0..t.len() {
        let d_eps = (run.samples[i].obliquity_rad - reference.obliquity_rad.planet[i]).abs();
        let p_ref = reference.rot_period_days.planet[i];
        let d_p = (run.rot_period_days[i] - p_ref).abs() / p_ref;
        assert!(
            d_eps < 2e-8 && d_p < 2e-8,
            "t {}: {d_eps:e} rad, {d_p:e}",
            t[i]
        );
        assert_eq!(run.locked[i], reference.locked.planet[i], "t {}", t[i]);
    }
}

/// (c) A locked planet on a circular orbit at small obliquity: CPL with `Omega = n` has
/// `eps_0 = 0`, `eps_8 = -1`, `eps_9 = 1` (Heller et al. 2011), so `dpsi/dt = Z sin psi /
/// (4 C n Omega) (-2) (1 + X)` and the obliquity decays as `exp(-t / tau)` with
/// `1 / tau = Z (1 + X) / (2 C n^2)`, `Z = 3 G^2 k2 M*^2 (M* + m) R^5 / (n a^9 Q)`,
/// `X = rg^2 R^2 n a n / (G M*)`, written out here from the paper, not from the module. The
/// axis precesses meanwhile (alpha ~ 2e4 arcsec/yr) without changing the decay. Measured:
/// the fitted rate within 2.7e-8 of the closed form (bound 2e-6: the neglected `cos psi`
/// factor, `1 - psi^2/2` at psi <= 1e-3 rad, is 5e-7).
#[test]
fn obliquity_damping_rate_of_a_locked_planet() {
    let eps0 = 1e-3;
    let n = mean_motion_rad_yr();
    let p_sync = TAU / n * DAYS_PER_YEAR;
    let rate = locked_damping_rate_per_yr();
    let tau = 1.0 / rate;
    let t = times(3.0 * tau, 30);
    let start = TidalStart {
        params: params(p_sync),
        tide: tide(None, true, false),
        init: SpinState::from_angles(eps0, 0.5),
    };
    let run = integrate_spin_tidal(
        &mut FixedOrbit { a_au: A_AU },
        0,
        &start,
        0.0,
        &t,
        opts(1e-11),
    )
    .unwrap();
    let last = run.samples.last().unwrap();
    let fitted = (eps0 / last.obliquity_rad).ln() / t.last().unwrap();
    assert!(
        (fitted / rate - 1.0).abs() < 2e-6,
        "{fitted:e} vs {rate:e} per yr"
    );
    // The period is held at synchronism throughout.
    assert!(run
        .rot_period_days
        .iter()
        .all(|&p| (p / p_sync - 1.0).abs() < 1e-12));
    // The axis precessed many times meanwhile.
    let turns = last.precession_rate_rad_yr * t.last().unwrap() / TAU;
    assert!(turns > 20.0, "{turns} precession turns");
}

/// The precession rate `dpsi/dt` measured between two close outputs (no orbit motion, so
/// `dpsi/dt = alpha cos eps`), rad/yr.
fn measured_psi_rate(s0: &super::SpinSample, s1: &super::SpinSample) -> f64 {
    let d = (s1.psi_rad - s0.psi_rad).rem_euclid(TAU);
    d / (s1.t_yr - s0.t_yr)
}

/// (d) alpha following the rotation (seed paper Eq. 29, `alpha ~ J2 / Omega`): with `J2`
/// fixed, `alpha Omega` is constant; with the hydrostatic `J2 ~ Omega^2` (seed paper Eq.
/// 25, VPLanet `bCalcDynEllip`), `alpha / Omega` is. A planet spinning down from 0.5 to
/// ~2 days (no locking) is sampled in short pairs of outputs, and the precession rate
/// measured from psi follows the law. Measured: the laws hold to 4e-16 in the reported
/// rate, and the `dpsi/dt` measured over 1e-3 yr matches it to 3.3e-8 (bound 1e-6, the
/// integrator's 1e-12 on psi over the 1e-5 rad it turns).
#[test]
fn precession_constant_follows_the_rotation() {
    let p0 = 0.5;
    let span = 4.0e4;
    let dt = 1e-3;
    let mut t = Vec::new();
    for i in 0..=4 {
        let t0 = span * i as f64 / 4.0;
        t.push(t0);
        t.push(t0 + dt);
    }
    t.sort_by(f64::total_cmp);
    t.dedup();
    for dynamic in [false, true] {
        let start = TidalStart {
            params: params(p0),
            tide: tide(None, false, dynamic),
            init: SpinState::from_angles(0.3, 0.0),
        };
        let run = integrate_spin_tidal(
            &mut FixedOrbit { a_au: A_AU },
            0,
            &start,
            0.0,
            &t,
            opts(1e-12),
        )
        .unwrap();
        let s = &run.samples;
        let omega = |i: usize| TAU / run.rot_period_days[i];
        let alpha = |i: usize| s[i].precession_rate_rad_yr / s[i].obliquity_rad.cos();
        let last = s.len() - 2;
        assert!(run.rot_period_days[last] > 1.5 * p0, "the planet spun down");
        for i in (0..s.len()).step_by(2) {
            let law = if dynamic {
                (alpha(i) / omega(i)) / (alpha(0) / omega(0))
            } else {
                (alpha(i) * omega(i)) / (alpha(0) * omega(0))
            };
            assert!(
                (law - 1.0).abs() < 1e-12,
                "dynamic {dynamic}, row {i}: {law}"
            );
            let measured = measured_psi_rate(&s[i], &s[i + 1]);
            let expect = s[i].precession_rate_rad_yr;
            assert!(
                (measured / expect - 1.0).abs() < 1e-6,
                "{measured} vs {expect}"
            );
        }
    }
}

/// The unit norm of the spin axis is conserved by the coupled flow (the tidal terms are
/// orthogonal to the state): after a spin-down and lock, within the integrator's error.
/// Measured: 1.8e-9 after 2e5 yr (~1e4 precession turns) at rtol 1e-10.
#[test]
fn coupled_flow_keeps_the_unit_norm() {
    let t = times(2.0e5, 20);
    let start = TidalStart {
        params: params(1.0),
        tide: tide(Some(0.01), false, true),
        init: SpinState::from_angles(1.2, 2.0),
    };
    let run = integrate_spin_tidal(
        &mut FixedOrbit { a_au: A_AU },
        0,
        &start,
        0.0,
        &t,
        opts(1e-10),
    )
    .unwrap();
    for s in &run.samples {
        assert!(
            (s.state.norm_sq() - 1.0).abs() < 1e-8,
            "{}",
            s.state.norm_sq()
        );
    }
}

/// Bad input: a forced precession rate, `k2 = 0`, a backward run are refused by key.
#[test]
fn refuses_what_it_cannot_couple() {
    let key = |start: TidalStart, t: &[f64]| match integrate_spin_tidal(
        &mut FixedOrbit { a_au: A_AU },
        0,
        &start,
        0.0,
        t,
        opts(1e-10),
    ) {
        Err(crate::error::Error::Invalid { key, .. }) => key,
        other => panic!("{other:?}"),
    };
    let good = TidalStart {
        params: params(1.0),
        tide: tide(None, false, false),
        init: SpinState::from_angles(0.3, 0.0),
    };
    let mut s = good;
    s.params.physics.forced_precession_arcsec_yr = Some(50.0);
    assert_eq!(key(s, &[0.0, 1.0]), "spin.forced_precession_arcsec_yr");
    let mut s = good;
    s.tide.k2 = 0.0;
    assert_eq!(key(s, &[0.0, 1.0]), "tides.k2");
    assert_eq!(key(good, &[0.0, -1.0]), "run.years");
}

/// (e) Held at a CPL rate jump (Filippov's sliding solution, module docs of
/// [`super::tidal`]). A planet without a lock rule spun down to `Omega = n` on a circular
/// orbit: the rate `dOmega/dt = -/+ Z cos^2(eps) / (2 C n)` points towards `n` from both
/// sides with equal size, so the sliding weight is 1/2 and the obliquity rate is the mean
/// of the two sides, `-Z sin eps (1 + X) / (2 C n^2)`: the closed form of a locked planet
/// (Heller et al. 2011's CPL `dpsi/dt` with `eps_0 = 0`; test (b)). And the same run as a
/// fixed-step classical RK4 of the unheld, discontinuous equations (whose rotation rate
/// chatters across `n`, as VPLanet's does) converges to the held run as its step shrinks.
/// Measured: the fitted damping rate within 2.6e-8 of the closed form (bound 1e-6); RK4 at
/// 4000 and 8000 steps per damping time differs from the held run by 2.0e-8 and 1.0e-8 rad
/// at the end (of 5e-5; first order in the step, as the chattering's is; bounds: the halving
/// within 0.4-0.6 and 1e-6 rad). The weight 1/2 is special to `n` at `e = 0`:
/// [`held_at_the_3n_over_2_jump_as_chattering_rk4`] checks a weight of ~0.44.
#[test]
fn held_at_a_rate_jump_damps_as_the_closed_form_and_as_chattering_rk4() {
    let eps0 = 1e-3;
    let n = mean_motion_rad_yr();
    let p_sync = TAU / n * DAYS_PER_YEAR;
    let rate = locked_damping_rate_per_yr();
    let tau = 1.0 / rate;
    let t = times(3.0 * tau, 300);
    let start = TidalStart {
        params: params(p_sync / 1.001),
        tide: tide(None, false, false),
        init: SpinState::from_angles(eps0, 0.5),
    };
    let run = integrate_spin_tidal(
        &mut FixedOrbit { a_au: A_AU },
        0,
        &start,
        0.0,
        &t,
        opts(1e-11),
    )
    .unwrap();
    let hold = run.jump_holds.first().expect("held at Omega = n");
    assert!(
        run.jump_holds.len() == 1 && hold.ratio == 1.0 && hold.end_yr.is_none(),
        "{:?}",
        run.jump_holds
    );
    assert!(hold.start_yr < 0.01 * tau, "held from {} yr", hold.start_yr);
    let (i0, s0) = run
        .samples
        .iter()
        .enumerate()
        .find(|(_, s)| s.t_yr > hold.start_yr)
        .unwrap();
    assert!(run.rot_period_days[i0..]
        .iter()
        .all(|&p| (p / p_sync - 1.0).abs() < 1e-12));
    let last = run.samples.last().unwrap();
    let fitted = (s0.obliquity_rad / last.obliquity_rad).ln() / (last.t_yr - s0.t_yr);
    assert!(
        (fitted / rate - 1.0).abs() < 1e-6,
        "{fitted:e} vs {rate:e} per yr"
    );

    // Classical RK4 of the unheld equations, fixed step.
    let eqs = TidalEquations::new(&start.params, &start.tide);
    let orbit = OrbitSample {
        a_au: A_AU,
        ..OrbitSample::default()
    };
    let y0 = {
        let [xi, zeta, chi] = start.init.to_array();
        [xi, zeta, chi, TAU / (p_sync / 1.001) * DAYS_PER_YEAR]
    };
    let t_end = *t.last().unwrap();
    let rk4_end = |steps_per_tau: f64| {
        let steps = (steps_per_tau * t_end / tau).round() as usize;
        rk4_obliquity(&eqs, &orbit, y0, t_end, steps)
    };
    let d1 = (rk4_end(4000.0) - last.obliquity_rad).abs();
    let d2 = (rk4_end(8000.0) - last.obliquity_rad).abs();
    eprintln!("held vs chattering RK4: {d1:e}, {d2:e} rad; fitted {fitted:e} vs {rate:e}");
    assert!(
        d2 < 1e-6 && (0.4..0.6).contains(&(d2 / d1)),
        "{d1:e}, {d2:e}"
    );
}

/// The obliquity after `steps` classical RK4 steps over `span` yr of the unheld coupled
/// equations `eqs` on the fixed `orbit` from `y0` (their rate jumps make it chatter).
fn rk4_obliquity(
    eqs: &TidalEquations,
    orbit: &OrbitSample,
    y0: [f64; 4],
    span: f64,
    steps: usize,
) -> f64 {
    let h = span / steps as f64;
    let f = |y: &[f64; 4]| {
        let mut d = [0.0; 4];
        eqs.try_derivatives(orbit, y, &mut d).unwrap();
        d
    };
    let add = |y: &[f64; 4], k: &[f64; 4], s: f64| std::array::from_fn(|i| y[i] + s * k[i]);
    let mut y = y0;
    for _ in 0..steps {
        let k1 = f(&y);
        let k2 = f(&add(&y, &k1, 0.5 * h));
        let k3 = f(&add(&y, &k2, 0.5 * h));
        let k4 = f(&add(&y, &k3, h));
        y = std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    SpinState::from_slice(&y).obliquity_rad()
}

/// A fixed orbit with eccentricity `e` (varpi 0) in the reference plane.
struct EccentricOrbit {
    a_au: f64,
    e: f64,
}

impl OrbitHistory for EccentricOrbit {
    fn n_bodies(&self) -> usize {
        1
    }
    fn sample(&mut self, _body: usize, _t_yr: f64) -> Result<OrbitSample> {
        Ok(OrbitSample {
            a_au: self.a_au,
            k: self.e,
            ..OrbitSample::default()
        })
    }
}

/// (f) The hold at `2 Omega = 3n` (the CassiniStates example's, e = 0.2, obliquity 60 deg),
/// where the two sides' `dOmega/dt` differ (Heller et al. 2011's `Gamma_rot`: `4 - 68 e^2 -
/// 4 sin^2 eps` below, `4 + 30 e^2 - 4 sin^2 eps` above: weight ~0.44 on the side above):
/// fixed-step RK4 of the unheld equations, chattering across the jump, converges to the
/// held run at first order in its step. Measured over the span in which the initial rate
/// would remove 0.3 of the obliquity (60 -> 43.8 deg): 2400 and 4800 steps differ from the
/// held run by 7.5e-6 and 3.6e-6 rad (ratio 0.49; 1200 steps 1.7e-5; bounds: the halving
/// within 0.4-0.6, and 1e-5 rad); the hold lasts the whole span.
#[test]
fn held_at_the_3n_over_2_jump_as_chattering_rk4() {
    let e = 0.2;
    let n = mean_motion_rad_yr();
    let p_jump = TAU / (1.5 * n) * DAYS_PER_YEAR;
    let start = TidalStart {
        params: params(p_jump / 1.001),
        tide: tide(None, false, false),
        init: SpinState::from_angles(60f64.to_radians(), 0.5),
    };
    let orbit = OrbitSample {
        a_au: A_AU,
        k: e,
        ..OrbitSample::default()
    };
    // The damping time of the obliquity at the start (the held rate's size).
    let eqs = TidalEquations::new(&start.params, &start.tide);
    let [xi, zeta, chi] = start.init.to_array();
    let y0 = [xi, zeta, chi, 1.5 * n];
    let mut d = [0.0; 4];
    eqs.try_derivatives(&orbit, &y0, &mut d).unwrap();
    let deps = -d[2] / 60f64.to_radians().sin();
    let span = 0.3 * 60f64.to_radians() / deps.abs();
    let t = times(span, 30);
    let run = integrate_spin_tidal(
        &mut EccentricOrbit { a_au: A_AU, e },
        0,
        &start,
        0.0,
        &t,
        opts(1e-11),
    )
    .unwrap();
    let hold = run.jump_holds.first().expect("held at 2 Omega = 3n");
    assert!(
        run.jump_holds.len() == 1 && hold.ratio == 1.5 && hold.end_yr.is_none(),
        "{:?}",
        run.jump_holds
    );
    let last = run.samples.last().unwrap();
    let y_start = [xi, zeta, chi, TAU / (p_jump / 1.001) * DAYS_PER_YEAR];
    let rk4_end = |steps: usize| rk4_obliquity(&eqs, &orbit, y_start, span, steps);
    let d1 = (rk4_end(2400) - last.obliquity_rad).abs();
    let d2 = (rk4_end(4800) - last.obliquity_rad).abs();
    eprintln!(
        "3n/2 hold vs chattering RK4: {d1:e}, {d2:e} rad; obliquity {} -> {} deg",
        60.0,
        last.obliquity_rad.to_degrees()
    );
    assert!(
        d2 < 1e-5 && (0.4..0.6).contains(&(d2 / d1)),
        "{d1:e}, {d2:e}"
    );
}

/// (g) The spin model's validity is checked as the tide slows the spin, not only at the
/// start: a planet spun from 0.3 d with `J2` fixed at its hydrostatic value there (~0.012;
/// `alpha ~ 1/Omega` as it slows) reaches `alpha / Omega = 1.5 (n/Omega)^2 J2 / C` = 1e-2
/// (`MAX_ALPHA_OVER_SPIN`) at `Omega ~ 2.3 n`, a period of ~3.2 d, before it synchronises
/// (7.4 d): the run records the first output past it (measured: 3.2006 d at 86.65 kyr
/// against the predicted 3.1972 d, outputs every 50 yr; bound: above it by at most one
/// output's spin-down, measured on the run) and goes on to lock (at 93.3 kyr). With `J2` following the rotation (`alpha ~ Omega`) it stays inside.
#[test]
fn a_spin_slowed_out_of_the_gyroscopic_regime_is_recorded() {
    let start = |dynamic_j2: bool| TidalStart {
        params: params(0.3),
        tide: tide(Some(0.01), false, dynamic_j2),
        init: SpinState::from_angles(0.2, 0.5),
    };
    let run = |dynamic_j2: bool| {
        integrate_spin_tidal(
            &mut FixedOrbit { a_au: A_AU },
            0,
            &start(dynamic_j2),
            0.0,
            &times(1.0e5, 2000),
            opts(1e-10),
        )
        .unwrap()
    };
    let fixed = run(false);
    let (t, period, ratio) = fixed.left_gyroscopic.expect("left the regime");
    let p = start(false).params;
    let n = mean_motion_rad_yr();
    // alpha / Omega = 1.5 (n / Omega)^2 J2 / C at e = 0 (seed paper Eq. 29 with S0 = 1).
    let omega_at_limit = n * (1.5 * p.j2_effective() / MOI / 1e-2).sqrt();
    let p_limit = TAU / omega_at_limit * DAYS_PER_YEAR;
    // The record is the first output past the limit: its period lies within one output's
    // spin-down (the period's rise from the output before, measured on this run) above it.
    let i = fixed
        .samples
        .iter()
        .position(|sm| sm.t_yr == t)
        .expect("the record is an output");
    let one_output = fixed.rot_period_days[i] - fixed.rot_period_days[i - 1];
    eprintln!(
        "left at {t} yr, {period} d (predicted {p_limit} d; one output's spin-down \
         {one_output:.3e} d), alpha/Omega {ratio}"
    );
    assert!(
        period >= p_limit && period - p_limit <= one_output,
        "{period} d vs {p_limit} d (+ {one_output} d)"
    );
    assert!((1e-2..1.05e-2).contains(&ratio), "{ratio}");
    assert!(fixed.lock_time_yr.is_some_and(|tl| tl > t));
    let dynamic = run(true);
    assert!(dynamic.left_gyroscopic.is_none() && dynamic.lock_time_yr.is_some());
}
