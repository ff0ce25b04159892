//! Opt-in validation (validation/validate.sh; ~6-8 min: 368 s on 2 idle cores): one 10-Myr
//! N-body run of the Sun and eight planets into the past (DE421, GR) gives
//! - Mars's obliquity history, driven by the N-body orbit, against La2004 Mars (Laskar et al.
//!   2004, Icarus 170, 343), with the RD4-driven history side by side (the seed paper: the
//!   secular orbit misses the ~5 Myr transition);
//! - the solar system's outer fundamental frequencies against La2004 (Laskar et al. 2004,
//!   A&A 428, 261, Table 3; Laskar et al. 2011).

mod common;
use common::*;

use milank::analysis::spectrum::frequency_analysis;

use milank::analysis::spectrum::Complex64;

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

#[test]
#[ignore = "validation suite: ~6-8 min"]
fn mars_past_10_myr_and_outer_solar_system_frequencies() {
    let case = common::case("mars_past.toml");
    let sys = case.prepare().unwrap();
    let t0 = std::time::Instant::now();
    let (res, nb) = common::nbody_run(&case, &sys);
    let secs = t0.elapsed().as_secs_f64();
    assert!(nb.stop.is_none());
    let mars = sys.index_of("Mars").unwrap();
    let la = la2004("data/la2004_mars_past_10myr.csv");
    let obl_la = |t_yr: f64| {
        let k = (-t_yr / 1000.0).round() as usize;
        assert!((la[k].0 * 1000.0 - t_yr).abs() < 1e-6);
        la[k].2
    };
    let spin = res.bodies[mars].spin.as_ref().unwrap();
    // RD4 on the same case, side by side.
    let mut rd4_case = case.clone();
    rd4_case.run.model = milank::simulate::Model::Rd4;
    let rd4 = rd4_case.run_prepared(&sys).unwrap();
    let rd4_spin = rd4.bodies[mars].spin.as_ref().unwrap();
    let window = |s: &[milank::spin::SpinSample], lo: f64, hi: f64| -> Vec<(f64, f64)> {
        s.iter()
            .filter(|x| x.t_yr >= lo && x.t_yr <= hi)
            .map(|x| (x.t_yr, x.obliquity_rad.to_degrees()))
            .collect()
    };
    let report = |label: &str, s: &[milank::spin::SpinSample]| {
        let old = window(s, -1.0e7, -6.0e6);
        let recent = window(s, -4.0e6, 0.0);
        let m_old = mean(&old.iter().map(|x| x.1).collect::<Vec<_>>());
        let m_recent = mean(&recent.iter().map(|x| x.1).collect::<Vec<_>>());
        let d: Vec<f64> = recent.iter().map(|(t, o)| o - obl_la(*t)).collect();
        let r = rms(&d);
        eprintln!(
            "Mars {label}: mean obliquity {m_old:.2} deg over -10..-6 Myr, {m_recent:.2} over -4..0 \
             (La2004 36.5, 26.1); RMS vs La2004 over -4..0 Myr {r:.2} deg"
        );
        (m_old, m_recent, r)
    };
    let (nb_old, nb_recent, nb_rms) = report("N-body", spin);
    let (rd_old, _, rd_rms) = report("RD4", rd4_spin);
    eprintln!(
        "N-body run: {secs:.0} s, {} steps, energy error {:.2e}",
        nb.diagnostics.steps, nb.diagnostics.energy_rel_error_max
    );
    // The bars: the N-body-driven obliquity has the transition. Measured (10 Myr,
    // 4.6e8 steps, energy error 1.0e-10 on the scalar Jacobi map, 1.07e-10 and the same
    // obliquities on the lane map, the default since 2026-12-17): N-body 35.16 deg over -10..-6 Myr and 26.36 over
    // -4..0 Myr, RMS 0.76 deg against La2004 over -4..0 Myr; RD4 25.39 and 26.54, RMS 4.78.
    assert!(nb_old > 32.0, "{nb_old}");
    assert!(nb_recent < 28.0, "{nb_recent}");
    // Goal (reported, asserted loosely): RMS over -4..0 Myr <= 3 deg.
    assert!(nb_rms < 3.0, "{nb_rms}");
    // The secular orbit misses it (seed paper Sect. 3).
    assert!(
        rd_old < 30.0,
        "RD4 unexpectedly reproduces the transition: {rd_old}"
    );
    eprintln!("RD4 RMS over -4..0 Myr: {rd_rms:.2} deg");

    // Fundamental frequencies (arcsec/yr) from the filtered N-body orbits, bar 1e-3 of
    // La2004. Measured here: g5-g7, s6, s7 within 2e-4 of La2004; g8 = 0.67172 and
    // s8 = -0.69192 are 1.9e-3 and 2.7e-4 off. REBOUND WHFast on the same states and span
    // (validation/peers/rebound_solar_freqs.py) gives g8 = 0.67173 as well: the limit is the
    // span, not the integrator. Neptune's k + i h has a second line at 0.7865 arcsec/yr
    // (1.7% of g8's amplitude), 0.11 arcsec/yr from g8, closer than the resolution
    // 2 pi / T = 0.13 arcsec/yr of 10 Myr; depending on where a 10-Myr window sits, it pulls
    // g8 by up to 2e-3 (0.6719 to 0.6742 for windows of a 40-Myr run), and 20 Myr resolves
    // it (see outer_solar_system_frequencies_20_myr below, which holds every frequency to
    // 1e-3). So here Neptune is held to 3e-3, and every frequency to 1e-3 of REBOUND's 10-Myr
    // values (the analyses differ: filtered here, osculating there).
    let rebound = rebound_values("data/peers/rebound_solar_10myr_freqs.json");
    for (label, name, want, got) in outer_frequencies(&case, &sys, &nb) {
        let tol = if name == "Neptune" { 3e-3 } else { 1e-3 };
        assert!(
            rel(got, want) < tol,
            "{label} ({name}): {got} vs La2004 {want}"
        );
        let rb = rebound[label];
        assert!(
            rel(got, rb) < 1e-3,
            "{label} ({name}): {got} vs REBOUND {rb}"
        );
    }
}

/// The seven outer fundamental frequencies of an N-body run, from the filtered orbits:
/// (label, body, La2004 value, measured), arcsec/yr.
fn outer_frequencies(
    case: &milank::case::Case,
    sys: &milank::system::System,
    nb: &milank::simulate::NbodyRun,
) -> Vec<(&'static str, &'static str, f64, f64)> {
    // La2004 (Laskar et al. 2004, A&A 428, 261, Table 3).
    let expect: [(&str, bool, f64, &str); 7] = [
        ("Jupiter", true, 4.2575, "g5"),
        ("Saturn", true, 28.2450, "g6"),
        ("Uranus", true, 3.0879, "g7"),
        ("Neptune", true, 0.6730, "g8"),
        ("Saturn", false, -26.348, "s6"),
        ("Uranus", false, -2.9925, "s7"),
        ("Neptune", false, -0.6917, "s8"),
    ];
    let mut out = Vec::new();
    for (name, is_g, want, label) in expect {
        let j = sys.index_of(name).unwrap();
        let mut nodes = nb.history.nodes(j);
        nodes.retain(|(t, _)| *t <= 0.0 && *t >= case.run.years);
        nodes.reverse(); // increasing time
        let dt = nodes[1].0 - nodes[0].0;
        let x: Vec<Complex64> = nodes
            .iter()
            .map(|(_, v)| {
                if is_g {
                    Complex64::new(v[2], v[1])
                } else {
                    Complex64::new(v[4], v[3])
                }
            })
            .collect();
        let lines = frequency_analysis(&x, dt, 6).unwrap();
        let f: Vec<f64> = lines.iter().map(|p| p.freq_arcsec_yr).collect();
        let (_, got) = nearest(&f, want);
        eprintln!(
            "{label} of {name}: {got:.5} vs La2004 {want} ({:+.2e})",
            (got - want) / want.abs()
        );
        out.push((label, name, want, got));
    }
    out
}

/// The `values_arcsec_yr` of a REBOUND reference file in data/peers.
fn rebound_values(path: &str) -> std::collections::HashMap<&'static str, f64> {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(repo(path)).unwrap()).unwrap();
    ["g5", "g6", "g7", "g8", "s6", "s7", "s8"]
        .into_iter()
        .map(|k| (k, v["values_arcsec_yr"][k].as_f64().unwrap()))
        .collect()
}

/// The bar on the fundamental frequencies, on a span that resolves Neptune's pair of
/// lines: Sun + 8 planets (DE421, GR), 20 Myr into the past on the SIMD-lane democratic map
/// (`nbody_map = "democratic_lanes"`, dt = 8 d: ~6 min here, against ~18 min for the Jacobi
/// map), all seven frequencies within 1e-3 of La2004 and of REBOUND WHFast over the same
/// 20 Myr (validation/peers/rebound_solar_freqs.py --myr 20).
///
/// Measured (359 s, 9.13e8 steps, energy error 8.9e-8): g5 4.25744, g6 28.24512, g7 3.08800,
/// g8 0.67301, s6 -26.34784, s7 -2.99242, s8 -0.69177: all within 1.1e-4 of La2004 (g8
/// +7.8e-6); against REBOUND's 20-Myr values within 4e-4 (g8 -3.9e-4, s8 -2.1e-4: the two
/// analyses differ, filtered here, osculating every kyr there).
#[test]
#[ignore = "validation suite: ~6 min"]
fn outer_solar_system_frequencies_20_myr() {
    let mut case = common::case("mars_past.toml");
    case.run.years = -2.0e7;
    case.run.output_years = 1.0e5;
    case.run.nbody.map = milank::nbody::NbodyMap::DemocraticLanes;
    let sys = case.prepare().unwrap();
    let t0 = std::time::Instant::now();
    let (_res, nb) = common::nbody_run(&case, &sys);
    eprintln!(
        "20-Myr N-body run (democratic_lanes): {:.0} s, {} steps, energy error {:.2e}",
        t0.elapsed().as_secs_f64(),
        nb.diagnostics.steps,
        nb.diagnostics.energy_rel_error_max
    );
    assert!(nb.stop.is_none());
    let rebound = rebound_values("data/peers/rebound_solar_20myr_freqs.json");
    for (label, name, want, got) in outer_frequencies(&case, &sys, &nb) {
        assert!(
            rel(got, want) < 1e-3,
            "{label} ({name}): {got} vs La2004 {want}"
        );
        let rb = rebound[label];
        eprintln!(
            "  {label}: REBOUND 20 Myr {rb} ({:+.2e})",
            (got - rb) / rb.abs()
        );
        assert!(
            rel(got, rb) < 1e-3,
            "{label} ({name}): {got} vs REBOUND {rb}"
        );
    }
}
