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
    let res = case.run_prepared(&sys, false).unwrap();
    let (r200, rall, maxd, (lo, hi), re) = common::compare_earth(&res);
    eprintln!(
        "Earth N-body vs La2004: obliquity RMS {r200:.4} (200 kyr), {rall:.4} (1 Myr), max \
         {maxd:.4} deg, range {lo:.3}-{hi:.3}; e RMS {re:.5}; energy error {:.2e}",
        res.nbody.as_ref().unwrap().energy_rel_error_max
    );
    assert!(rall <= 0.05, "obliquity RMS {rall}");
    assert!(re <= 0.002, "eccentricity RMS {re}");
    assert!(res.nbody.as_ref().unwrap().energy_rel_error_max < 1e-9);
}
