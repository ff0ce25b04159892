//! Against a peer program in CI: VPLanet 2.5.36's runs of the seed paper's Kepler-62 f points
//! b and c (`data/peers/vplanet_kepler62_f_points.json`, its source and settings named there),
//! with VPLanet's set-up reproduced: the input frame, GR on every planet, and f's J2 as
//! VPLanet computes it (0.33 x its dynamical ellipticity 0.00211796 = 6.98927e-4, 0.55%
//! above the paper's constants, which milank uses by default). RD4, 1 Myr each (~2 s).
//!
//! Bounds. Point b is pumped by a secular spin-orbit resonance to ~20 deg: its swing (12.86
//! deg) is set by the resonance width, and the two codes' secular frequencies differ by
//! < 1e-3 relative (VPLanet's RD4 differs from milank's in one 4th-order term; README of
//! validation/peers), which moves the swing by a few hundredths of a degree: within 0.3 deg.
//! Point c sits on Cassini state 2, where 0.5% in the precession constant moves the swing by
//! ~1 deg; 1e-3 in the frequencies is ~0.04 deg there: within 0.05 deg. With the paper's
//! constants instead (milank's default), point c swings 2.3 deg: the 0.55% matters, as the
//! last check shows.

mod common;

fn peers() -> serde_json::Value {
    serde_json::from_str(
        &std::fs::read_to_string(common::repo("data/peers/vplanet_kepler62_f_points.json"))
            .unwrap(),
    )
    .unwrap()
}

/// Kepler-62 A as VPLanet ran it, f at (eps0, 1.091 d); `vplanet_j2`: f's J2 as VPLanet's.
fn vplanet_case(obliquity_deg: f64, vplanet_j2: bool) -> milank::case::Case {
    let path = common::repo("validation/cases/kepler62_A.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut t = text
        .replace("\ngr = true\n", "\n")
        .replace("[[body]]\n", "[[body]]\ngr = true\n")
        .replace("[run]\n", "[run]\nplane = \"input\"\n")
        .replace(
            "obliquity_deg = 15.0",
            &format!("obliquity_deg = {obliquity_deg}"),
        );
    if vplanet_j2 {
        let j2 = 0.33 * peers()["f_dyn_ellip"].as_f64().unwrap();
        t = t.replace(
            "rot_period_days = 1.091",
            &format!("rot_period_days = 1.091\nj2 = {j2}"),
        );
    }
    assert_eq!(t.matches("gr = true").count(), 5, "GR on every planet");
    milank::case::Case::from_str(&t, &path, &Default::default()).unwrap()
}

fn amplitude(case: &milank::case::Case) -> (f64, f64, f64) {
    let r = case.run().unwrap();
    let (lo, hi) = common::obliquity_range_deg(&r, "f");
    (lo, hi, hi - lo)
}

#[test]
fn point_b_matches_vplanet() {
    let want = &peers()["points"]["b"];
    let (lo, hi, amp) = amplitude(&vplanet_case(7.5, true));
    let (wlo, whi) = (
        want["obliquity_min_deg"].as_f64().unwrap(),
        want["obliquity_max_deg"].as_f64().unwrap(),
    );
    eprintln!("point b: milank {lo:.4}-{hi:.4} deg, VPLanet {wlo}-{whi}");
    assert!(
        (amp - (whi - wlo)).abs() < 0.3,
        "amplitude {amp} vs {}",
        whi - wlo
    );
    assert!((hi - whi).abs() < 0.3, "max {hi} vs {whi}");
}

#[test]
fn point_c_matches_vplanet_and_needs_its_j2() {
    let want = &peers()["points"]["c"];
    let w = want["obliquity_amplitude_deg"].as_f64().unwrap();
    let (lo, hi, amp) = amplitude(&vplanet_case(15.0, true));
    eprintln!("point c: milank {lo:.4}-{hi:.4} deg (amplitude {amp:.4}), VPLanet amplitude {w}");
    assert!((amp - w).abs() < 0.05, "amplitude {amp} vs {w}");
    // The paper's constants (J2 0.55% lower) put f elsewhere on the state-2 curve.
    let (_, _, amp_paper) = amplitude(&vplanet_case(15.0, false));
    eprintln!("point c with the paper's constants: amplitude {amp_paper:.4} deg");
    assert!(amp_paper > 1.0, "{amp_paper}");
}

/// VPLanet 2.5.36's DistOrb LL2 run of Kepler-62 A (`data/peers/vplanet_kepler62_A_ll2.csv`,
/// 1 Myr every 1000 yr, GR on every planet, the input frame; made by
/// `validation/peers/compare_vplanet.py --models ll2`, recorded in
/// `data/peers/compare_vplanet_kepler62_A_ll2.json` with its measured differences) against
/// milank's LL2 on the same set-up, at every stored time. Both solve the same linear secular
/// equations, milank in closed form (eigen-solution) and VPLanet by integrating them
/// (eta = 0.01), so the differences are VPLanet's integration error, which accumulates as a
/// phase error of the fastest mode (g2 = 4932"/yr, 263-yr period, most of c's forced
/// eccentricity: c's |d(h,k)| reaches 0.075 over the Myr). The bounds hold milank to the
/// differences the script measured (1.25 x each, per body): a change of milank's LL2 that
/// moves it away from VPLanet fails, in e and in (p, q).
#[test]
fn ll2_orbits_match_vplanets_stored_series() {
    let path = common::repo("validation/cases/kepler62_A.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let t = text
        .replace("\ngr = true\n", "\n")
        .replace("[[body]]\n", "[[body]]\ngr = true\n")
        .replace("[run]\n", "[run]\nplane = \"input\"\n");
    let ov = milank::case::RunOverrides {
        model: Some(milank::simulate::Model::Ll2),
        years: Some(1e6),
        output_years: Some(1000.0),
    };
    let case = milank::case::Case::from_str(&t, &path, &ov).unwrap();
    let r = case.run().unwrap();
    let measured: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(common::repo(
            "data/peers/compare_vplanet_kepler62_A_ll2.json",
        ))
        .unwrap(),
    )
    .unwrap();
    let csv =
        std::fs::read_to_string(common::repo("data/peers/vplanet_kepler62_A_ll2.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (ct, cb, ch, ck, cp, cq) = (
        col("time_yr"),
        col("body"),
        col("h"),
        col("k"),
        col("p"),
        col("q"),
    );
    let mut worst: std::collections::BTreeMap<String, (f64, f64, usize)> = Default::default();
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        let num = |c: usize| f[c].parse::<f64>().unwrap();
        let t_yr = num(ct);
        let j = r.bodies.iter().position(|b| b.name == f[cb]).unwrap();
        let i = (t_yr / 1000.0).round() as usize;
        let row = &r.bodies[j].orbit[i];
        assert!((row.t_yr - t_yr).abs() < 1e-6, "{} vs {t_yr}", row.t_yr);
        let [h, k, p, q] = row.hkpq;
        let de = ((h * h + k * k).sqrt() - (num(ch).powi(2) + num(ck).powi(2)).sqrt()).abs();
        let dpq = ((p - num(cp)).powi(2) + (q - num(cq)).powi(2)).sqrt();
        let w = worst.entry(f[cb].to_string()).or_default();
        *w = (w.0.max(de), w.1.max(dpq), w.2 + 1);
    }
    assert_eq!(worst.len(), 5);
    for (b, (de, dpq, n)) in &worst {
        let m = &measured["result"]["bodies"][b.as_str()];
        let (me, mpq) = (
            m["max_abs_de"].as_f64().unwrap(),
            m["max_abs_dpq"].as_f64().unwrap(),
        );
        println!("{b}: max |de| {de:.3e} (stored {me:.3e}), max |dpq| {dpq:.3e} (stored {mpq:.3e}), {n} times");
        assert_eq!(*n, 1001, "{b}");
        assert!(
            *de <= 1.25 * me + 1e-6,
            "{b}: |de| {de} vs VPLanet, stored {me}"
        );
        assert!(
            *dpq <= 1.25 * mpq + 1e-6,
            "{b}: |dpq| {dpq} vs VPLanet, stored {mpq}"
        );
    }
}
