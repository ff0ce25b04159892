//! Earth's obliquity against La2004 (Laskar et al. 2004, A&A 428, 261), driven by the secular
//! RD4 orbit; and without the Moon (Laskar, Joutel & Robutel 1993, Nature 361, 615).

mod common;
use common::*;

#[test]
fn earth_with_forced_precession_follows_la2004() {
    let case = common::case("earth_forced_precession.toml");
    let sys = case.prepare().unwrap();
    let res = case.run_prepared(&sys).unwrap();
    let earth = res.bodies.iter().find(|b| b.name == "Earth").unwrap();
    let spin = earth.spin.as_ref().unwrap();
    let la = la2004("data/la2004_earth_future_1myr.csv");
    // Initial state: obliquity 23.4392 from the DE421 orbit and the J2000 pole (La2004:
    // 23.4393); varpi + psi = 102.92 deg (La2004's longitude of perihelion from the moving
    // equinox at J2000, 1.796257 rad).
    let obl0 = spin[0].obliquity_rad.to_degrees();
    assert!((obl0 - 23.4392).abs() < 1e-4, "{obl0}");
    assert!((obl0 - la[0].2).abs() < 2e-4);
    let (_, _, _, varpi0) = earth.orbit[0].elements();
    let vp = (varpi0 + spin[0].psi_rad).to_degrees().rem_euclid(360.0);
    assert!(
        (vp - la[0].3).abs() < 0.01,
        "varpi + psi = {vp} vs {}",
        la[0].3
    );
    assert!((earth.orbit[0].elements().0 - la[0].1).abs() < 1e-6);

    let (r200, rall, maxd, (lo, hi), re) = compare_earth(&res);
    eprintln!(
        "Earth RD4 vs La2004: obliquity RMS {r200:.4} deg (0-200 kyr), {rall:.4} deg (1 Myr), \
         max {maxd:.3} deg, range {lo:.3}-{hi:.3} deg; eccentricity RMS {re:.4}"
    );
    // Range: within 0.1 deg of La2004's 22.26-24.32 deg over the Myr.
    assert!(
        (lo - 22.256).abs() < 0.1 && (hi - 24.315).abs() < 0.1,
        "{lo} {hi}"
    );
    // The bar: <= 0.03 deg over 200 kyr and <= 0.15 deg over 1 Myr (the reference code,
    // VPLanet RD4 with the paper's constant 50.290966"/yr, reaches 0.028 / 0.163, max 0.60).
    // Measured here: 0.016 / 0.094, max 0.32. What remains is the secular orbit: its nodal
    // frequencies s3 = -18.747, s4 = -17.637"/yr (LL2; RD4 within 0.1%) against La2004's
    // -18.850, -17.755 (0.5-0.7% off), and no Jupiter-Saturn great inequality (g5 = 3.73 vs
    // 4.2575"/yr), which is also why Earth's eccentricity drifts (0.012 RMS). The N-body orbit
    // (tests/nbody_earth.rs) removes both.
    assert!(r200 <= 0.03, "obliquity RMS over 200 kyr: {r200}");
    assert!(rall <= 0.15, "obliquity RMS over 1 Myr: {rall}");
}

#[test]
fn the_papers_general_precession_rate_drifts_out_of_phase() {
    // The seed paper forces R = 50.290966"/yr, the general precession, which already contains
    // the planetary terms that the spin equations add: the mean d psi/dt then falls ~0.19"/yr
    // below La2004's, and the obliquity drifts out of phase (0.05 deg RMS over 200 kyr,
    // 0.24 over 1 Myr). This records that the shipped case's lunisolar rate is the fix.
    let text = std::fs::read_to_string(repo("validation/cases/earth_forced_precession.toml"))
        .unwrap()
        .replace(
            "forced_precession_arcsec_yr = 50.407073",
            "forced_precession_arcsec_yr = 50.290966",
        )
        .replace(
            "forced_precession_scaling = \"cos_obliquity\"",
            "forced_precession_scaling = \"constant\"",
        );
    let case = milank::case::Case::from_str(
        &text,
        &repo("validation/cases/earth_forced_precession.toml"),
        &Default::default(),
    )
    .unwrap();
    let sys = case.prepare().unwrap();
    let res = case.run_prepared(&sys).unwrap();
    let (r200, rall, ..) = compare_earth(&res);
    eprintln!("paper's constant 50.290966\"/yr: RMS {r200:.4} / {rall:.4} deg");
    let shipped = {
        let case = common::case("earth_forced_precession.toml");
        let sys = case.prepare().unwrap();
        compare_earth(&case.run_prepared(&sys).unwrap())
    };
    assert!(
        r200 > 2.0 * shipped.0 && rall > 2.0 * shipped.1,
        "{r200} {rall} vs {shipped:?}"
    );
}

#[test]
fn earth_without_the_moon_swings_by_15_to_20_degrees() {
    // Laskar et al. (1993): without the Moon, Earth's precession (~16"/yr from the Sun alone)
    // meets the nodal frequencies and the obliquity varies by ~15-20 deg within 1 Myr.
    let case = common::case("earth_no_moon.toml");
    let sys = case.prepare().unwrap();
    let res = case.run_prepared(&sys).unwrap();
    let earth = res.bodies.iter().find(|b| b.name == "Earth").unwrap();
    let spin = earth.spin.as_ref().unwrap();
    let (lo, hi) = spin
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
            let o = s.obliquity_rad.to_degrees();
            (a.min(o), b.max(o))
        });
    eprintln!("Earth without the Moon: obliquity {lo:.2}-{hi:.2} deg");
    assert!((13.0..=22.0).contains(&(hi - lo)), "swing {}", hi - lo);
    // The solar-only precession rate: 3 k^2/(2 nu) J2/C S0 ~ 15-17"/yr.
    let r = spin[0].precession_rate_rad_yr * milank::constants::ARCSEC_PER_RAD;
    assert!((14.0..=17.5).contains(&r), "{r}");
}

#[test]
fn forced_precession_is_honoured_under_ll2() {
    // The reference code silently ignores a forced precession rate under Laplace-Lagrange;
    // milank must not: the reported rate and the psi drift follow the forced value.
    let mut case = common::case("earth_forced_precession.toml");
    case.run.model = milank::simulate::Model::Ll2;
    case.run.years = 2.0e4;
    let sys = case.prepare().unwrap();
    let res = case.run_prepared(&sys).unwrap();
    let earth = res.bodies.iter().find(|b| b.name == "Earth").unwrap();
    let spin = earth.spin.as_ref().unwrap();
    let r0 = spin[0].precession_rate_rad_yr * milank::constants::ARCSEC_PER_RAD;
    assert!((r0 - 50.407073).abs() < 1e-9, "{r0}");
    let dpsi =
        milank::elements::wrap_pi(spin[1].psi_rad - spin[0].psi_rad).to_degrees() * 3600.0 / 1000.0;
    assert!(
        (dpsi - 50.29).abs() < 0.5,
        "mean dpsi/dt over the first kyr: {dpsi}"
    );
}
