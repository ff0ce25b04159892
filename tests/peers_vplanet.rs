//! Against a peer program in CI: VPLanet 2.5.36's runs of the seed paper's Kepler-62 f points
//! b and c (`data/peers/vplanet_kepler62_f_points.json`, its source and settings named there),
//! with VPLanet's set-up reproduced: the input frame, GR on every planet, and f's J2 as
//! VPLanet computes it (0.33 x its dynamical ellipticity 0.00211796 = 6.98927e-4, 0.55%
//! above the paper's constants, which milank uses by default). RD4, 1 Myr each (~2 s).
//!
//! Bounds. Point b is pumped by a secular spin-orbit resonance to ~20 deg: its swing (12.86
//! deg) is set by the resonance width, and the two codes' secular frequencies differ by
//! < 1e-3 relative (VPLanet's RD4 differs from milank's in one 4th-order term; README of
//! validation/peers), which moves the swing by a few hundredths of a degree: measured 0.0136
//! deg in the swing and in the maximum (12.8701 vs 12.8565, 20.3701 vs 20.3565), bound 0.15
//! deg (11x).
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
        (amp - (whi - wlo)).abs() < 0.15,
        "amplitude {amp} vs {}",
        whi - wlo
    );
    assert!((hi - whi).abs() < 0.15, "max {hi} vs {whi}");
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

/// VPLanet 2.5.36's DistOrb runs (`data/peers/vplanet_<case>_<model>.csv`, every 1000 yr,
/// the input frame; made by `validation/peers/compare_vplanet.py`, whose command, VPLanet
/// version and measured differences are in `data/peers/compare_vplanet_<case>_<model>.json`)
/// against milank's run of the same set-up, at every stored time. The bounds hold milank to
/// the differences the script measured (1.25 x each, per body, plus 1e-6 for the stored
/// digits): a change of milank's secular model that moves it away from VPLanet fails, in e
/// and in (p, q). `gr_all`: GR on every planet (VPLanet's LL2 needs bGRCorr equal on all).
fn orbits_match_vplanets_stored_series(
    case: &str,
    model: milank::simulate::Model,
    years: f64,
    gr_all: bool,
) {
    let stem = format!("{case}_{}", model.as_str());
    let path = common::repo(&format!("validation/cases/{case}.toml"));
    let text = std::fs::read_to_string(&path).unwrap();
    let mut t = text.replace("[run]\n", "[run]\nplane = \"input\"\n");
    if gr_all {
        t = t
            .replace("\ngr = true\n", "\n")
            .replace("[[body]]\n", "[[body]]\ngr = true\n");
    }
    let ov = milank::case::RunOverrides {
        model: Some(model),
        years: Some(years),
        output_years: Some(1000.0),
    };
    let case = milank::case::Case::from_str(&t, &path, &ov).unwrap();
    let r = case.run().unwrap();
    let measured: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(common::repo(&format!(
            "data/peers/compare_vplanet_{stem}.json"
        )))
        .unwrap(),
    )
    .unwrap();
    let csv =
        std::fs::read_to_string(common::repo(&format!("data/peers/vplanet_{stem}.csv"))).unwrap();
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
    assert_eq!(worst.len(), r.bodies.len(), "{stem}: every body stored");
    for (b, (de, dpq, n)) in &worst {
        let m = &measured["result"]["bodies"][b.as_str()];
        let (me, mpq) = (
            m["max_abs_de"].as_f64().unwrap(),
            m["max_abs_dpq"].as_f64().unwrap(),
        );
        println!("{stem} {b}: max |de| {de:.3e} (stored {me:.3e}), max |dpq| {dpq:.3e} (stored {mpq:.3e}), {n} times");
        assert_eq!(*n as u64, m["n_times"].as_u64().unwrap(), "{stem} {b}");
        assert!(
            *de <= 1.25 * me + 1e-6,
            "{stem} {b}: |de| {de} vs VPLanet, stored {me}"
        );
        assert!(
            *dpq <= 1.25 * mpq + 1e-6,
            "{stem} {b}: |dpq| {dpq} vs VPLanet, stored {mpq}"
        );
    }
}

/// Kepler-62 A under LL2 (1 Myr, GR on every planet). Both codes solve the same linear
/// secular equations, milank in closed form (eigen-solution) and VPLanet by integrating them
/// (eta = 0.01), so the differences are VPLanet's integration error, which accumulates as a
/// phase error of the fastest mode (g2 = 4932"/yr, 263-yr period, most of c's forced
/// eccentricity: c's |d(h,k)| reaches 0.075 over the Myr).
#[test]
fn ll2_orbits_match_vplanets_stored_series() {
    orbits_match_vplanets_stored_series("kepler62_A", milank::simulate::Model::Ll2, 1e6, true);
}

/// TSYS under LL2 (5e5 yr) and RD4 (5e4 yr), GR as the case has it. Planet 2 (e 0.2, i 20
/// deg) carries the differences: under LL2 the integration error of VPLanet's scheme
/// (|de| 1.6e-3), under RD4 also VPLanet's one differing fourth-order term (validation/peers
/// README): |de| 3.5e-3 over 5e4 yr.
#[test]
fn tsys_orbits_match_vplanets_stored_series() {
    use milank::simulate::Model;
    orbits_match_vplanets_stored_series("tsys", Model::Ll2, 5e5, false);
    orbits_match_vplanets_stored_series("tsys", Model::Rd4, 5e4, false);
}

/// Kepler-62 A under RD4 as VPLanet 2.5.36 ran it (GR on b only, its stored series ends at
/// 3.84e5 yr). VPLanet's RD4 differs from milank's in one fourth-order term (the f4 term of
/// validation/peers' README), and near the 3:2 commensurability of c and d that term moves
/// the apsides far apart (|de| up to 0.19 on c): the stored differences are VPLanet's term,
/// and the test holds milank to them.
#[test]
fn kepler62_rd4_orbits_match_vplanets_stored_series() {
    orbits_match_vplanets_stored_series("kepler62_A", milank::simulate::Model::Rd4, 3.84e5, false);
}
