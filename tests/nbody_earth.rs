//! Earth's obliquity driven by the N-body orbit (the same spin solver as the secular runs),
//! against La2004 (Laskar et al. 2004, A&A 428, 261) over +1 Myr.

mod common;

#[test]
fn earth_nbody_driven_follows_la2004() {
    // The bar: obliquity RMS <= 0.05 deg and eccentricity RMS <= 0.002 over 1 Myr
    // (the secular RD4 goal is 0.10; VPLanet's RD4 reaches 0.163 deg and 0.0098 in e).
    // Measured: 0.0019 deg over 200 kyr, 0.0037 deg over 1 Myr (max 0.014 deg), e RMS 0.0009:
    // with the N-body orbit and the lunisolar precession of La2004's model the obliquity is
    // La2004's to a few thousandths of a degree. The eccentricity residual is the osculating
    // (La2004) vs block-averaged (here) difference of Earth's e and the outer planets'
    // initial conditions. About 55 s (4.6e7 Wisdom-Holman steps of 8 d).
    let case = common::case("earth_forced_precession_nbody.toml");
    let sys = case.prepare().unwrap();
    let res = case.run_prepared(&sys).unwrap();
    let (r200, rall, maxd, (lo, hi), re) = common::compare_earth(&res);
    eprintln!(
        "Earth N-body vs La2004: obliquity RMS {r200:.4} (200 kyr), {rall:.4} (1 Myr), max \
         {maxd:.4} deg, range {lo:.3}-{hi:.3}; e RMS {re:.5}; energy error {:.2e}",
        res.nbody.as_ref().unwrap().energy_rel_error_max
    );
    assert!(rall <= 0.05, "obliquity RMS {rall}");
    assert!(re <= 0.002, "eccentricity RMS {re}");
    assert!(res.nbody.as_ref().unwrap().energy_rel_error_max < 1e-9);
    // The climate forcing of that history: 65 N insolation at the June solstice (Berger 1978,
    // src/analysis/insolation.rs, checked against the inso package in tests/insolation.rs),
    // from the run's orbit and spin (varpi + psi from the moving equinox) against the same
    // from La2004's elements. Bound from the measured element errors above: at 65 N in June,
    // dQ/d(obliquity) ~ 7 W/m^2 per degree and dQ/d(e sin varpi) ~ 2 S0 (1 + ...) ~ 2800
    // W/m^2, so 0.05 deg and 0.002 in e sin varpi allow ~6 W/m^2 RMS.
    use milank::analysis::insolation::{daily_mean_w_m2, Geometry};
    let earth = res.body("Earth").unwrap();
    let spin = earth.spin.as_ref().unwrap();
    let la = common::la2004("data/la2004_earth_future_1myr.csv");
    let lat = 65f64.to_radians();
    let june = std::f64::consts::FRAC_PI_2;
    let mut d = Vec::new();
    for (row, sp) in earth.orbit.iter().zip(spin) {
        let k = (row.t_yr / 1000.0).round() as usize;
        let (e, _, _, varpi) = row.elements();
        let g = Geometry {
            e,
            obliquity_rad: sp.obliquity_rad,
            varpi_rad: varpi + sp.psi_rad,
        };
        let (_, e_la, obl_la, varpi_la) = la[k];
        let g_la = Geometry {
            e: e_la,
            obliquity_rad: obl_la.to_radians(),
            varpi_rad: varpi_la.to_radians(),
        };
        d.push(daily_mean_w_m2(1361.0, &g, lat, june) - daily_mean_w_m2(1361.0, &g_la, lat, june));
    }
    let q_rms = common::rms(&d);
    let q_max = d.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    eprintln!("65 N June insolation, N-body run vs La2004: RMS {q_rms:.3} W/m^2, max {q_max:.3}");
    assert!(q_rms < 6.0, "65 N June insolation RMS {q_rms} W/m^2");
}
