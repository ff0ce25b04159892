//! Tests of `milank::analysis::cassini` (seed paper Section 2.3; Ward & Hamilton 2004).

mod common;
use common::k62f;

use milank::analysis::cassini::{
    cassini_states, cassini_states_approx, count_states, critical_ratio, critical_ratio_numeric,
    merge_rotation_period_days,
};
use milank::constants::arcsec_yr_to_rad_yr;
use std::f64::consts::PI;

fn alpha_k62f(p: f64) -> f64 {
    k62f(p).precession_constant_rad_yr(0.718, 0.094)
}

/// (s, I) of the two dominant inclination modes of Kepler-62 f (seed paper Tables 3 and 5).
fn modes() -> [(&'static str, f64, f64); 2] {
    [
        ("s4", arcsec_yr_to_rad_yr(-21.71), 0.1729f64.to_radians()),
        ("s5", arcsec_yr_to_rad_yr(-63.27), 0.08692f64.to_radians()),
    ]
}

fn residual(alpha: f64, s: f64, inc: f64, th: f64) -> f64 {
    (alpha / s) * th.cos() * th.sin() + (th - inc).sin()
}

#[test]
fn roots_solve_the_equation_and_labels_are_consistent() {
    for &inc in &[0.003, 0.05, 0.3, 1.0] {
        for i in 0..400 {
            let x = 10f64.powf(-2.0 + 4.0 * i as f64 / 399.0);
            let s: f64 = -1.0e-4;
            let alpha = x * s.abs();
            let st = cassini_states(alpha, s, inc).unwrap();
            let crit = critical_ratio(inc);
            // Away from the merge itself the count follows the critical ratio.
            if (x / crit - 1.0).abs() > 1e-9 {
                assert_eq!(st.len(), if x > crit { 4 } else { 2 }, "I {inc} x {x}");
            }
            for c in &st {
                assert!(residual(alpha, s, inc, c.theta_rad).abs() < 1e-12 * (1.0 + x));
            }
            let th = |l: u8| st.iter().find(|c| c.label == l).map(|c| c.theta_rad);
            assert!(th(2).unwrap() > 0.0 && th(3).unwrap() < -PI / 2.0);
            if st.len() == 4 {
                let (t1, t4, t3) = (th(1).unwrap(), th(4).unwrap(), th(3).unwrap());
                assert!(t3 < t4 && t4 < t1 && t1 <= 0.0);
                assert!(st
                    .iter()
                    .filter(|c| c.label == 4)
                    .all(|c| c.psi_plus_node_rad == PI));
            }
            // s > 0 mirrors s < 0: theta -> theta + pi, same labels.
            let m = cassini_states(alpha, -s, inc).unwrap();
            assert_eq!(m.len(), st.len());
            for (a, b) in st.iter().zip(&m) {
                assert_eq!(a.label, b.label);
                let d = milank::elements::wrap_pi(b.theta_rad - a.theta_rad - PI);
                assert!(d.abs() < 1e-12);
                assert!(residual(alpha, -s, inc, b.theta_rad).abs() < 1e-12 * (1.0 + x));
            }
        }
    }
    // Slow precession: the spin sits on the mode's pole (state 2 at theta = I).
    let st = cassini_states(1e-12, -1e-4, 0.2).unwrap();
    assert!((st[0].theta_rad - 0.2).abs() < 1e-7);
    // Bad input is an error.
    assert!(cassini_states(-1.0, -1.0, 0.1).is_err());
    assert!(cassini_states(1.0, 0.0, 0.1).is_err());
    assert!(cassini_states(1.0, -1.0, f64::NAN).is_err());
}

#[test]
fn critical_ratio_closed_form_matches_root_count() {
    for &inc in &[
        0.1729f64.to_radians(),
        0.08692f64.to_radians(),
        0.01,
        0.1,
        0.5,
        1.2,
    ] {
        let num = critical_ratio_numeric(inc).unwrap();
        let cf = critical_ratio(inc);
        println!("I = {inc:.6} rad: critical |alpha/s| numeric {num:.12}, closed form {cf:.12}, rel {:.1e}", num / cf - 1.0);
        assert!((num / cf - 1.0).abs() < 1e-9, "I {inc}: {num} vs {cf}");
    }
}

#[test]
fn kepler62f_merge_periods() {
    // Seed paper Fig. 3 caption: states 1 and 4 merge at P_rot ~ 1.2 d (s4) and ~ 0.35 d (s5),
    // values read off its figure to one decimal (so +-0.1 d and +-0.05 d). The paper's own
    // tables fix them more precisely: with its s4 = -21.71"/yr (Table 3), I4 = 0.1729 deg
    // (Table 5) and alpha from its Eq. 25 J2, the critical ratio of Eq. 30 gives 1.1257 d
    // (0.3907 d for s5) — the closed form below, independent of the bisection. milank follows
    // the tables; the caption's 1.2 is the rounded figure reading (VPLanet's reference
    // constants, 0.55% more alpha, would give 1.132 d: no closer to 1.2).
    let caption = [(1.2, 0.1), (0.35, 0.05)];
    for ((name, s, inc), (paper, reading)) in modes().into_iter().zip(caption) {
        let p = merge_rotation_period_days(&alpha_k62f, s, inc, 0.25, 5.0).unwrap();
        // Independent check: alpha ~ 1/P here, so P_merge = P * alpha(P) / (crit |s|).
        let p_cf = 1.0 * alpha_k62f(1.0) / (critical_ratio(inc) * s.abs());
        println!(
            "{name}: merge at P_rot = {p:.6} d (closed form {p_cf:.6} d); alpha(1 d) = {:.4}\"/yr",
            alpha_k62f(1.0).to_degrees() * 3600.0
        );
        assert!(
            (p - paper).abs() <= reading,
            "{name}: {p} vs the caption's ~{paper}"
        );
        assert!((p / p_cf - 1.0).abs() < 1e-8);
        assert_eq!(count_states(alpha_k62f(p * 0.999), s, inc).unwrap(), 4);
        assert_eq!(count_states(alpha_k62f(p * 1.001), s, inc).unwrap(), 2);
    }
    // A bracket without a merge is an error, not a guess.
    assert!(merge_rotation_period_days(&alpha_k62f, modes()[0].1, modes()[0].2, 2.0, 5.0).is_err());
}

#[test]
fn kepler62f_exact_vs_approximate_states() {
    // Over 0.25-20 d (log-spaced), exact roots vs the Ward & Hamilton (2004) approximations
    // (seed paper Eqs. 30-31). Linearising the exact equation about theta0 = acos(cos I / x),
    // x = alpha/|s|, gives the first-order error of the acos form for states 2 and 4:
    // theta_exact - theta0 = sin I cos^2(theta0) / (cos I sin^2(theta0)) ~ I cot^2(theta0),
    // which grows without bound as x -> 1 (resonance). So the approximations agree to < 0.1 deg
    // only where that estimate is small (here < 0.05 deg) or x < 0.9; the test checks both the
    // agreement there and the error law itself elsewhere.
    for (name, s, inc) in modes() {
        let mut worst_valid: f64 = 0.0;
        let mut worst_all: f64 = 0.0;
        let mut worst_law: f64 = 0.0;
        let (mut n_valid, mut n_all) = (0, 0);
        let mut p_valid_gap = (f64::MAX, f64::MIN);
        for i in 0..400 {
            let p = 0.25 * (20.0f64 / 0.25).powf(i as f64 / 399.0);
            let alpha = alpha_k62f(p);
            let x = alpha / s.abs();
            let ex = cassini_states(alpha, s, inc).unwrap();
            let ap = cassini_states_approx(alpha, s, inc).unwrap();
            let th0 = if x >= 1.0 {
                (inc.cos() / x).acos()
            } else {
                0.0
            };
            let est = if x >= 1.0 {
                inc.sin() * th0.cos().powi(2) / (inc.cos() * th0.sin().powi(2))
            } else {
                0.0
            };
            let valid = x < 0.9 || (x > 1.0 && est.to_degrees() < 0.05);
            if !valid {
                p_valid_gap = (p_valid_gap.0.min(p), p_valid_gap.1.max(p));
            }
            for e in &ex {
                let Some(a) = ap.iter().find(|a| a.label == e.label) else {
                    continue;
                };
                let d = (e.obliquity_rad - a.obliquity_rad).abs().to_degrees();
                n_all += 1;
                worst_all = worst_all.max(d);
                if valid {
                    n_valid += 1;
                    worst_valid = worst_valid.max(d);
                }
                if (e.label == 2 || e.label == 4) && x > 1.2 {
                    let shift = e.theta_rad - a.theta_rad;
                    worst_law = worst_law.max((shift / est - 1.0).abs());
                }
            }
        }
        println!(
            "{name}: exact vs approximate obliquity: worst {worst_valid:.4} deg over {n_valid} \
             state-points where valid; excluded P = {:.3}..{:.3} d, worst over all {n_all}: \
             {worst_all:.2} deg; error law I cot^2 for states 2, 4 (x > 1.2) within {:.1}%",
            p_valid_gap.0,
            p_valid_gap.1,
            100.0 * worst_law
        );
        assert!(worst_valid < 0.1, "{name}: {worst_valid}");
        assert!(worst_law < 0.1, "{name}: {worst_law}");
        assert!(n_valid > 600);
    }
}

mod libration {
    use milank::analysis::libration::{classify_libration, unwrap_angles, Libration};
    use milank::elements::wrap_2pi;
    use std::f64::consts::PI;

    fn series(f: impl Fn(f64) -> f64, n: usize) -> Vec<f64> {
        // Angles reported in [0, 2 pi), as the solver reports psi.
        (0..n).map(|i| wrap_2pi(f(i as f64 / n as f64))).collect()
    }

    fn librates(l: Libration) -> (f64, f64) {
        match l {
            Libration::Librates {
                center_rad,
                half_width_rad,
            } => (center_rad, half_width_rad),
            Libration::Circulates => panic!("expected libration"),
        }
    }

    #[test]
    fn libration_about_zero_and_pi_and_circulation() {
        // Libration about 0 with 40 deg half-width (crosses the 0/2 pi seam).
        let a = 40f64.to_radians();
        let (c, w) = librates(classify_libration(&series(|t| a * (40.0 * t).sin(), 4000)).unwrap());
        assert!(c.abs() < 1e-3 && (w - a).abs() < 1e-3, "{c} {w}");
        // About pi with 170 deg half-width (a 'horseshoe' short of 360 deg): still libration.
        let b = 170f64.to_radians();
        let (c, w) =
            librates(classify_libration(&series(|t| PI + b * (25.0 * t).cos(), 20000)).unwrap());
        assert!(
            (c.abs() - PI).abs() < 1e-3 && (w - b).abs() < 1e-3,
            "{c} {w}"
        );
        // Off-centre libration about 1 rad.
        let (c, w) =
            librates(classify_libration(&series(|t| 1.0 + 0.2 * (30.0 * t).sin(), 4000)).unwrap());
        assert!((c - 1.0).abs() < 1e-3 && (w - 0.2).abs() < 1e-3);
        // Circulation, prograde and retrograde, with a superposed wobble.
        for dir in [1.0, -1.0] {
            let s = series(|t| dir * 30.0 * t + 0.5 * (200.0 * t).sin(), 20000);
            assert_eq!(classify_libration(&s).unwrap(), Libration::Circulates);
            let u = unwrap_angles(&s);
            assert!((u[u.len() - 1] - u[0] - dir * 30.0 * (1.0 - 1.0 / 20000.0)).abs() < 0.6);
        }
        // Less than one full turn reads as libration (documented limitation).
        let partial = series(|t| 6.0 * t, 1000);
        assert!(matches!(
            classify_libration(&partial).unwrap(),
            Libration::Librates { .. }
        ));
        // Bad input.
        assert!(classify_libration(&[]).is_err());
        assert!(classify_libration(&[0.0, f64::NAN]).is_err());
    }
}

mod with_solver {
    //! The exact Cassini states are fixed points of DISTROT driven by one inclination mode
    //! (p + i q on a circle of radius sin(I/2) turning at s): a cross-check of the root finder,
    //! the labels (theta > 0 <-> psi + Omega = 0) and the spin solver.
    use super::{alpha_k62f, k62f, modes};
    use milank::analysis::cassini::cassini_states;
    use milank::analysis::libration::{classify_libration, Libration};
    use milank::integrate::Options;
    use milank::orbit::{OrbitHistory, OrbitSample};
    use milank::spin::{integrate_spin, SpinState};
    use milank::Result;

    struct OneMode {
        amp: f64,
        s: f64,
    }
    impl OrbitHistory for OneMode {
        fn n_bodies(&self) -> usize {
            1
        }
        fn sample(&mut self, _b: usize, t: f64) -> Result<OrbitSample> {
            let (sn, cs) = (self.s * t).sin_cos();
            Ok(OrbitSample {
                a_au: 0.718,
                h: 0.0,
                k: 0.094,
                p: self.amp * sn,
                q: self.amp * cs,
                dpdt_per_yr: self.amp * self.s * cs,
                dqdt_per_yr: -self.amp * self.s * sn,
            })
        }
    }

    /// (max |eps - eps0|, libration of psi + Omega) over `t_end` years.
    fn run(p_rot: f64, eps0: f64, cap_psi0: f64, t_end: f64) -> (f64, Libration) {
        let (_, s, inc) = modes()[0];
        let mut h = OneMode {
            amp: (inc / 2.0).sin(),
            s,
        };
        let ts: Vec<f64> = (0..=4000).map(|i| t_end * i as f64 / 4000.0).collect();
        let o = Options {
            rtol: 1e-12,
            atol: 1e-15,
            ..Default::default()
        };
        // Omega = s t, so psi = Psi - s t; at t = 0, psi = Psi.
        let out = integrate_spin(
            &mut h,
            0,
            &k62f(p_rot),
            SpinState::from_angles(eps0, cap_psi0),
            0.0,
            &ts,
            o,
        )
        .unwrap();
        let dev = out
            .iter()
            .map(|x| (x.obliquity_rad - eps0).abs())
            .fold(0.0, f64::max);
        let cap: Vec<f64> = out.iter().map(|x| x.psi_rad + s * x.t_yr).collect();
        (dev, classify_libration(&cap).unwrap())
    }

    #[test]
    fn cassini_states_are_fixed_points_of_distrot() {
        let (_, s, inc) = modes()[0];
        for &p_rot in &[0.8, 1.091, 3.0] {
            let st = cassini_states(alpha_k62f(p_rot), s, inc).unwrap();
            for c in st.iter().filter(|c| c.label != 4) {
                let (dev, lib) = run(p_rot, c.obliquity_rad, c.psi_plus_node_rad, 2.0e6);
                println!(
                    "P = {p_rot} d, state {}: obliquity {:.6} deg held to {dev:.1e} rad over 2 Myr; {lib:?}",
                    c.label,
                    c.obliquity_rad.to_degrees()
                );
                assert!(dev < 1e-8, "state {} at P {p_rot}: {dev}", c.label);
                match lib {
                    Libration::Librates {
                        center_rad,
                        half_width_rad,
                    } => {
                        let d = milank::elements::wrap_pi(center_rad - c.psi_plus_node_rad);
                        assert!(d.abs() < 1e-6 && half_width_rad < 1e-5);
                    }
                    Libration::Circulates => panic!("a Cassini state must not circulate"),
                }
            }
        }
        // Seed paper point a (P = 0.595 d, eps0 = 15 deg, psi + Omega = 0): far from the
        // resonance, psi + Omega circulates and the obliquity barely moves.
        let (dev, lib) = run(0.595, 15f64.to_radians(), 0.0, 2.0e6);
        println!("point a: obliquity moves {dev:.2e} rad, {lib:?}");
        assert_eq!(lib, Libration::Circulates);
        // Linear theory (tests/spin.rs): the obliquity swings by 2 |s sin I / (alpha cos eps + s)|
        // from its start when started at psi + Omega = 0.
        let (_, s4, i4) = modes()[0];
        let lin = 2.0 * (s4 * i4.sin() / (alpha_k62f(0.595) * 15f64.to_radians().cos() + s4)).abs();
        println!("point a: linear theory {lin:.2e} rad");
        assert!((dev / lin - 1.0).abs() < 0.05);
        // Point c (P = 1.091 d, eps0 = 15 deg, psi + Omega = 0): near Cassini state 2,
        // psi + Omega librates about 0.
        let (dev, lib) = run(1.091, 15f64.to_radians(), 0.0, 2.0e6);
        println!(
            "point c (one mode only): obliquity moves {:.3} deg, {lib:?}",
            dev.to_degrees()
        );
        assert!(matches!(lib, Libration::Librates { center_rad, .. } if center_rad.abs() < 0.1));
    }
}

/// The modes that force Kepler-62 f (`forcing_modes`): at 10% of the largest amplitude, s4
/// and s5 alone, with the seed paper's Table 5 amplitudes I4 = 0.1729 and I5 = 0.08692 deg
/// (within 0.1%), largest first in amplitude; with no threshold, every mode but the
/// invariable plane's (4 of 5). (A `>=` -> `<` on the threshold survived the mutation sample,
/// shard 14/26, before this test.)
#[test]
fn kepler62f_is_forced_by_s4_and_s5() {
    use milank::analysis::cassini::forcing_modes;
    use milank::orbit::ll2::LaplaceLagrange;
    let sys = common::system("kepler62_A.toml");
    let ll = LaplaceLagrange::from_system(&sys).unwrap();
    let f = sys.index_of("f").unwrap();
    let mut strong = forcing_modes(&ll, f, 0.1);
    strong.sort_by(|a, b| b.inc_rad.total_cmp(&a.inc_rad));
    let got: Vec<(f64, f64)> = strong
        .iter()
        .map(|m| (m.s_rad_yr.to_degrees() * 3600.0, m.inc_rad.to_degrees()))
        .collect();
    assert_eq!(got.len(), 2, "{got:?}");
    let want = [(-21.71, 0.1729), (-63.27, 0.08692)];
    for ((s, i), (ws, wi)) in got.iter().zip(want) {
        assert!((s / ws - 1.0).abs() < 1e-3, "s {s} vs {ws}");
        assert!((i / wi - 1.0).abs() < 1e-3, "I {i} vs {wi}");
    }
    assert_eq!(forcing_modes(&ll, f, 0.0).len(), 4);
}
