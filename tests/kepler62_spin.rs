//! Kepler-62 f's obliquity at the paper's points a, b, c (Deitrick et al. 2018, Figs. 4-6;
//! mass set A, psi + Omega = 0 in the invariable plane), with the RD4 orbit.

mod common;
use common::*;

use milank::simulate::RunResult;

fn run_point(obliquity_deg: f64, rot_period_days: f64, years: f64) -> RunResult {
    let case = kepler62_f_case(obliquity_deg, rot_period_days, years, None, false);
    let sys = case.prepare().unwrap();
    case.run_prepared(&sys).unwrap()
}

fn obliquity_range(r: &RunResult) -> (f64, f64) {
    obliquity_range_deg(r, "f")
}

fn libration(r: &RunResult) -> milank::analysis::libration::Libration {
    let f = r.bodies.iter().find(|b| b.name == "f").unwrap();
    let angle: Vec<f64> = f
        .orbit
        .iter()
        .zip(f.spin.as_ref().unwrap())
        .map(|(o, s)| s.psi_rad + o.elements().2)
        .collect();
    milank::analysis::libration::classify_libration(&angle).unwrap()
}

#[test]
fn point_b_is_pumped_to_about_20_degrees_and_librates() {
    // Paper point b (Prot 1.091 d, eps0 7.5 deg): "a secular spin-orbit resonance that pumps its
    // obliquity to ~20 deg, and psi + Omega librates about 0". The paper's "~20" has one
    // significant figure, and its figures were made with VPLanet's constants (J2 0.55% above
    // the paper's text, which milank uses here): the window is the wording's. The precise
    // comparison, with VPLanet's set-up reproduced, is tests/peers_vplanet.rs (0.013 deg).
    let r = run_point(7.5, 1.091, 1.0e6);
    let (lo, hi) = obliquity_range(&r);
    eprintln!(
        "point b: obliquity {lo:.2}-{hi:.2} deg, psi+Omega {:?}",
        libration(&r)
    );
    assert!((17.0..=23.0).contains(&hi), "max obliquity {hi}");
    match libration(&r) {
        milank::analysis::libration::Libration::Librates {
            center_rad,
            half_width_rad,
        } => {
            // Librating: the angle stays in a window that contains 0.
            assert!(
                center_rad.abs() < half_width_rad,
                "{center_rad} {half_width_rad}"
            );
            assert!(half_width_rad < 1.5, "{half_width_rad}");
        }
        other => panic!("point b: psi + Omega must librate, got {other:?}"),
    }
}

#[test]
fn point_c_stays_near_its_start() {
    // Paper point c (Prot 1.091 d, eps0 15 deg): near Cassini state 2, psi + Omega librates
    // closely about 0 and the obliquity stays near its start. Its swing is measured 2.08 deg
    // here (13.17-15.25 deg over 1 Myr) against the paper's ~0.7: on state 2, 0.5% in the
    // precession constant moves the swing by ~1 deg (tests/peers_vplanet.rs, where
    // VPLanet's J2, 0.55% higher, reproduces VPLanet's swing to 0.05 deg), so the paper's
    // figure is not a test of it. The bound is the swing's sensitivity to the printed
    // precision of the constants (~1e-3 relative in alpha: ~0.2 deg), so that a change of
    // the spin or orbit physics at the 0.1% level fails.
    let r = run_point(15.0, 1.091, 1.0e6);
    let (lo, hi) = obliquity_range(&r);
    eprintln!(
        "point c: obliquity {lo:.2}-{hi:.2} deg, psi+Omega {:?}",
        libration(&r)
    );
    assert!(((hi - lo) - 2.08).abs() < 0.2, "swing {lo}-{hi}");
    assert!(lo < 15.0 && hi > 15.0, "{lo}-{hi}");
    match libration(&r) {
        milank::analysis::libration::Libration::Librates {
            center_rad,
            half_width_rad,
        } => {
            assert!(
                center_rad.abs() < 0.3 && half_width_rad < 1.0,
                "{center_rad} {half_width_rad}"
            );
        }
        other => panic!("point c: psi + Omega must librate, got {other:?}"),
    }
}

#[test]
fn point_a_barely_moves_and_circulates() {
    // Paper point a (Prot 0.595 d, eps0 15 deg): far from resonance, the obliquity barely
    // moves and psi + Omega circulates.
    let r = run_point(15.0, 0.595, 5.0e5);
    let (lo, hi) = obliquity_range(&r);
    eprintln!("point a: obliquity {lo:.2}-{hi:.2} deg");
    assert!(hi - lo < 1.5, "{lo}-{hi}");
    assert_eq!(
        libration(&r),
        milank::analysis::libration::Libration::Circulates
    );
}
