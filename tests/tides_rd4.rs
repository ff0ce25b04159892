//! Run cases with tides under RD4 (the tidal RD4 orbit, `milank::orbit::rd4_tidal`): a
//! one-planet run case writes the `a` and `e` of the tides case of the same star and planet
//! (`milank tides`, `milank::tides::evolve`, which integrates `a` and `e` directly); several
//! tidal planets and the star's tide run under RD4 and move `a`; LL2 refuses them, and a
//! strong tide under LL2 is refused with a message that names RD4.

use std::path::Path;

use milank::case::tides::{TideCase, TideOverrides};
use milank::case::{Case, RunOverrides};

const STAR_TIDE: &str = "[star.tides]\nk2 = 0.5\ntidal_tau_s = 10.0\nrad_gyra = 0.45\n\
rot_period_days = 0.5\nradius_rsun = 0.87\n";

fn planet(name: &str, mass: f64, radius: f64, a: f64, e: f64, varpi: f64, tides: &str) -> String {
    format!(
        "[[body]]\nname = \"{name}\"\nmass_mearth = {mass}\nradius_rearth = {radius}\n\
         a_au = {a}\ne = {e}\ninc_deg = 0.0\nlonga_deg = 0.0\nvarpi_deg = {varpi}\n\
         mean_anomaly_deg = 0.0\ngr = false\n\
         [body.spin]\nobliquity_deg = 0.0\nrot_period_days = 0.7\npsi_plus_longa_deg = 0.0\n\
         moi = 0.16\n{tides}"
    )
}

fn run_case(bodies: &str, star_tides: &str, model: &str, years: f64) -> String {
    format!(
        "name = \"tidal rd4\"\n[star]\nmass_msun = 0.93\n{star_tides}{bodies}\
         [run]\nmodel = \"{model}\"\nyears = {years}\noutput_years = {}\ntolerance = 1e-12\n\
         plane = \"input\"\n[tides]\nmodel = \"ctl\"\n",
        years / 20.0
    )
}

fn case(text: &str) -> milank::error::Result<Case> {
    Case::from_str(text, Path::new("tidal_rd4.toml"), &RunOverrides::default())
}

/// One planet, no other: the run case's orbit rows (RD4 with the star's and the planet's
/// CTL tides) against the tides case of the same pair (`milank tides`). Both integrate the
/// same rates at relative tolerance 1e-12 (the run case's `e` is the length of `(h, k)`),
/// so they agree to the integrations' global error: bound 1e-9 relative in `a` and `e`.
#[test]
fn one_planet_run_case_equals_the_tides_case() {
    let tides = "[body.tides]\nk2 = 0.3\ntidal_tau_s = 600.0\n";
    let years = 2.0e5;
    let text = run_case(
        &planet("b", 8.0, 1.58, 0.0188, 0.1, 30.0, tides),
        STAR_TIDE,
        "rd4",
        years,
    );
    let res = case(&text).unwrap().run().unwrap();
    let b = res.body("b").unwrap();
    // Its spin (0.7 d, J2 fixed) slows to ~0.97 d, past the gyroscopic limit alpha / Omega =
    // 1e-2 near synchronism: reported as a warning of the run, which goes on.
    assert!(
        res.warnings.iter().any(|w| matches!(
            w,
            milank::warning::Warning::SpinLeftGyroscopicRegime { body, .. } if body == "b"
        )),
        "{:?}",
        res.warnings
    );
    let tides_case = format!(
        "name = \"pair\"\n[tides]\nmodel = \"ctl\"\nyears = {years}\noutput_years = {}\n\
         tolerance = 1e-12\n[star]\nmass_msun = 0.93\nradius_rsun = 0.87\n[star.tides]\n\
         k2 = 0.5\ntidal_tau_s = 10.0\nrad_gyra = 0.45\nrot_period_days = 0.5\n\
         [[body]]\nname = \"b\"\nmass_mearth = 8.0\nradius_rearth = 1.58\na_au = 0.0188\n\
         e = 0.1\n[body.tides]\nk2 = 0.3\ntidal_tau_s = 600.0\nrad_gyra = 0.4\n\
         rot_period_days = 0.7\n",
        years / 20.0
    );
    let tc = TideCase::from_str(
        &tides_case,
        Path::new("pair.toml"),
        &TideOverrides::default(),
    )
    .unwrap();
    let h = tc.spec.run().unwrap();
    assert_eq!(h.t_yr.len(), b.orbit.len());
    let mut worst = 0.0f64;
    for (i, row) in b.orbit.iter().enumerate() {
        assert_eq!(row.t_yr, h.t_yr[i]);
        let e = row.elements().0;
        worst = worst
            .max((row.a_au / h.a_au[i] - 1.0).abs())
            .max((e / h.e[i] - 1.0).abs());
    }
    let last = b.orbit.last().unwrap();
    println!(
        "a {} -> {}, e 0.1 -> {}; worst relative difference {worst:e}",
        b.orbit[0].a_au,
        last.a_au,
        last.elements().0
    );
    assert!((last.a_au / 0.0188 - 1.0).abs() > 1e-3, "a moved");
    assert!(worst < 1e-9, "{worst:e}");
    // The tidal columns are written, and the body CSV shows the changing a.
    let csv = milank::io::run_output::body_csv(b);
    let first = csv.lines().nth(1).unwrap();
    let end = csv.lines().last().unwrap();
    assert_ne!(
        first.split(',').nth(1),
        end.split(',').nth(1),
        "a_au column moves"
    );
    // The summary's orbital change is the orbit's own (the tidal RD4 orbit feels the tide),
    // not the spin run's estimate of it.
    let t = b.tides.as_ref().unwrap();
    let (da, de) = t.orbit_change;
    let e0 = b.orbit[0].elements().0;
    assert!(t.orbit_includes_tides);
    assert_eq!(da, (last.a_au - b.orbit[0].a_au).abs() / b.orbit[0].a_au);
    assert_eq!(de, (last.elements().0 - e0).abs());
}

/// Two tidal planets and the star's tide under RD4 (planets spinning faster than they
/// orbit, a star slower): both semi-major axes fall; under LL2 the same case is refused, naming `model = "rd4"`.
#[test]
fn two_tidal_planets_and_the_star_run_under_rd4_only() {
    let tides = "[body.tides]\nk2 = 0.3\ntidal_tau_s = 600.0\n";
    let bodies = planet("b", 8.0, 1.58, 0.0188, 0.05, 0.0, tides)
        + &planet("c", 13.6, 2.39, 0.0462, 0.2, 270.0, tides);
    let res = case(&run_case(&bodies, STAR_TIDE, "rd4", 1.0e5))
        .unwrap()
        .run()
        .unwrap();
    for name in ["b", "c"] {
        let o = &res.body(name).unwrap().orbit;
        let (a0, a1) = (o[0].a_au, o.last().unwrap().a_au);
        println!(
            "{name}: a {a0} -> {a1}, e {} -> {}",
            o[0].elements().0,
            o.last().unwrap().elements().0
        );
        assert!(a1 < a0, "{name}: a {a0} -> {a1}");
        assert!(res.body(name).unwrap().tides.is_some());
    }
    let e = case(&run_case(&bodies, STAR_TIDE, "ll2", 1.0e5))
        .unwrap()
        .run()
        .unwrap_err()
        .to_string();
    assert!(e.contains("model = \"rd4\"") && e.contains("star"), "{e}");
    let e = case(&run_case(&bodies, "", "ll2", 1.0e5))
        .unwrap()
        .run()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("model = \"rd4\"") && e.contains("several planets"),
        "{e}"
    );
}

/// LL2 keeps the refusal of a tide that would move the orbit (its eigen-solution is fixed),
/// and its message points to RD4; the same case runs under RD4.
#[test]
fn a_strong_tide_under_ll2_is_refused_naming_rd4() {
    let tides = "[body.tides]\nk2 = 0.3\ntidal_tau_s = 600.0\n";
    let body = planet("b", 8.0, 1.58, 0.0188, 0.1, 0.0, tides);
    let e = case(&run_case(&body, "", "ll2", 2.0e5))
        .unwrap()
        .run()
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("|Delta e|") && e.contains("model = \"rd4\""),
        "{e}"
    );
    assert!(case(&run_case(&body, "", "rd4", 2.0e5))
        .unwrap()
        .run()
        .is_ok());
}

/// `[star.tides]` of a run case: a missing radius and a key of the other model are refused
/// naming the key.
#[test]
fn bad_star_tides_name_the_key() {
    let tides = "[body.tides]\nk2 = 0.3\ntidal_tau_s = 600.0\n";
    let body = planet("b", 8.0, 1.58, 0.0188, 0.1, 0.0, tides);
    let no_radius =
        "[star.tides]\nk2 = 0.5\ntidal_tau_s = 10.0\nrad_gyra = 0.45\nrot_period_days = 0.5\n";
    let e = case(&run_case(&body, no_radius, "rd4", 1.0e3))
        .unwrap_err()
        .to_string();
    assert!(e.contains("star.tides.radius_rsun"), "{e}");
    let q_in_ctl = STAR_TIDE.replace("tidal_tau_s = 10.0", "tidal_q = 1e6");
    let e = case(&run_case(&body, &q_in_ctl, "rd4", 1.0e3))
        .unwrap_err()
        .to_string();
    assert!(e.contains("star.tides.tidal_q") && e.contains("CPL"), "{e}");
    let e = case(&run_case(
        &body,
        &(STAR_TIDE.to_string() + "max_lock_diff = 0.1\n"),
        "rd4",
        1.0e3,
    ))
    .unwrap_err()
    .to_string();
    assert!(e.contains("max_lock_diff"), "{e}");
}

/// `--set star.tides.KEY=VALUE` edits `[star.tides]` as the case file would: the same
/// orbit rows bit for bit; a case without `[star.tides]` refuses the key, naming the table.
#[test]
fn set_edits_star_tides_as_the_case_file_would() {
    let tides = "[body.tides]\nk2 = 0.3\ntidal_tau_s = 600.0\n";
    let text = run_case(
        &planet("b", 8.0, 1.58, 0.0188, 0.1, 30.0, tides),
        STAR_TIDE,
        "rd4",
        2.0e4,
    );
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("case.toml");
    std::fs::write(&file, &text).unwrap();
    let edited = tmp.path().join("edited.toml");
    assert!(text.contains("tidal_tau_s = 10.0"));
    std::fs::write(
        &edited,
        text.replace("tidal_tau_s = 10.0", "tidal_tau_s = 40.0"),
    )
    .unwrap();
    let sets = vec![("star.tides.tidal_tau_s".to_string(), "40.0".to_string())];
    let a = Case::from_file_with_sets(&file, &RunOverrides::default(), &sets)
        .unwrap()
        .run()
        .unwrap();
    let b = Case::from_file(&edited, &RunOverrides::default())
        .unwrap()
        .run()
        .unwrap();
    let c = Case::from_file(&file, &RunOverrides::default())
        .unwrap()
        .run()
        .unwrap();
    let rows =
        |r: &milank::simulate::RunResult| milank::io::run_output::body_csv(r.body("b").unwrap());
    assert_eq!(rows(&a), rows(&b));
    assert_ne!(rows(&a), rows(&c), "the star's lag changes the orbit");
    let no_star = run_case(
        &planet("b", 8.0, 1.58, 0.0188, 0.1, 30.0, tides),
        "",
        "rd4",
        2.0e4,
    );
    std::fs::write(&file, no_star).unwrap();
    let e = Case::from_file_with_sets(&file, &RunOverrides::default(), &sets)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("star.tides.tidal_tau_s") && e.contains("[star.tides]"),
        "{e}"
    );
}

/// The star's tide under N-body: REBOUNDx's constant-time-lag force on the N-body orbit
/// (`simulate::source::nbody_star_tide`, the star's spin held fixed), against the tidal RD4
/// orbit of the same case (Hut's orbit-averaged rates, the star's spin evolving): a planet
/// at 0.0188 au raising the tide on a 0.93-Msun star with a 1e4-s lag (scaled up so that a
/// falls measurably in 1e3 yr). The N-body orbit rows are block means (the filter), the RD4
/// rows secular (and RD4 lets the star's spin evolve, N-body holds it): measured, a falls by
/// 7.8041e-2 (RD4) and 7.8046e-2 (N-body), 6.5e-5 apart relative (bound 1e-3); without the
/// star's tide the N-body a moves by 1.8e-15: the two-body problem keeps a, and rounding over
/// the run's ~7.5e6 steps (dt = P / 20, P ~ 0.98 d), 1.1e-16 a step even if it grew linearly,
/// stays below 1e-9 (the bound).
#[test]
fn the_stars_tide_acts_on_the_nbody_orbit() {
    let star = "[star.tides]\nk2 = 0.5\ntidal_tau_s = 1.0e4\nrad_gyra = 0.45\n\
rot_period_days = 20.0\nradius_rsun = 0.87\n";
    let tides = "[body.tides]\nk2 = 0.0\ntidal_tau_s = 0.0\n";
    let body = planet("b", 8.0, 1.58, 0.0188, 0.0, 0.0, tides);
    let fall = |model: &str, star: &str| {
        let text = run_case(&body, star, model, 1.0e3);
        let res = case(&text).unwrap().run().unwrap();
        let o = &res.body("b").unwrap().orbit;
        (o[0].a_au - o.last().unwrap().a_au) / o[0].a_au
    };
    let rd4 = fall("rd4", star);
    let nbody = fall("nbody", star);
    let nbody_free = fall("nbody", "");
    println!("a falls by {rd4:e} (RD4), {nbody:e} (N-body), {nbody_free:e} (N-body, no tide)");
    assert!(rd4 > 1e-4, "{rd4}");
    assert!((nbody / rd4 - 1.0).abs() < 1e-3, "{nbody} vs {rd4}");
    assert!(nbody_free.abs() < 1e-9, "{nbody_free}");
}

/// The star's tide under N-body is refused, naming the key, where the force cannot carry
/// it: a CPL tide (the force is Hut's constant time lag), a star spin off the pole.
#[test]
fn the_stars_tide_under_nbody_refuses_cpl_and_a_tilted_star() {
    let tides = "[body.tides]\nk2 = 0.0\ntidal_tau_s = 0.0\n";
    let body = planet("b", 8.0, 1.58, 0.0188, 0.0, 0.0, tides);
    let tilted = STAR_TIDE.to_string() + "obliquity_deg = 5.0\n";
    let e = case(&run_case(&body, &tilted, "nbody", 10.0))
        .unwrap()
        .run()
        .unwrap_err()
        .to_string();
    assert!(e.contains("star.tides.obliquity_deg"), "{e}");
    let cpl = run_case(
        &planet(
            "b",
            8.0,
            1.58,
            0.0188,
            0.0,
            0.0,
            "[body.tides]\nk2 = 0.0\ntidal_q = 100.0\n",
        ),
        &STAR_TIDE.replace("tidal_tau_s = 10.0", "tidal_q = 1.0e6"),
        "nbody",
        10.0,
    )
    .replace("model = \"ctl\"", "model = \"cpl\"");
    let e = case(&cpl).unwrap().run().unwrap_err().to_string();
    assert!(e.contains("tides.model") && e.contains("ctl"), "{e}");
}
