//! Spin runs with tides (`[tides]` in a run case, `milank::spin::integrate_spin_tidal`):
//! tides off (`k2 = 0`) is bit-identical to the case without `[tides]`; the body table
//! gains the tidal columns; bad tide tables are refused naming the key; and a planet forced
//! by one Laplace-Lagrange inclination mode, under strong tides, ends librating in the
//! Cassini state whose obliquity solves seed paper Eq. 28 (Ward & Hamilton 2004).

use std::path::Path;

use milank::analysis::cassini::cassini_states;
use milank::case::{Case, RunOverrides};
use milank::io::run_output::{body_csv, summary_json};

/// A planet at 0.1 au with a Jupiter at 1 au: in the invariable plane its orbit pole
/// precesses in one LL2 inclination mode (the other is the invariable plane itself).
fn case_text(tides: &str, spin: &str, run: &str) -> String {
    format!(
        r#"name = "one mode"
[star]
mass_msun = 1.0
[[body]]
name = "b"
mass_mearth = 1.0
radius_rearth = 1.0
a_au = 0.1
e = 0.0
inc_deg = 5.0
longa_deg = 10.0
varpi_deg = 0.0
{spin}
{tides}
[[body]]
name = "jup"
mass_mjup = 1.0
a_au = 1.0
e = 0.0
inc_deg = 0.0
longa_deg = 0.0
varpi_deg = 0.0
[run]
{run}
"#
    )
}

const SPIN: &str = "[body.spin]\nobliquity_deg = 30.0\nrot_period_days = 3.0\npsi_plus_longa_deg = 0.0\nmoi = 0.33";
const RUN: &str = "model = \"ll2\"\nyears = 2.0e4\noutput_years = 10.0";

fn case(text: &str) -> milank::error::Result<Case> {
    Case::from_str(text, Path::new("one_mode.toml"), &RunOverrides::default())
}

/// (b) `k2 = 0` is no tide: the body tables are byte for byte those of the case without
/// `[tides]`.
#[test]
fn tides_off_is_bit_identical() {
    let tides = "[body.tides]\nk2 = 0.0\ntidal_q = 10.0\n";
    let with = case(&(case_text(tides, SPIN, RUN) + "[tides]\nmodel = \"cpl\"\n")).unwrap();
    let without = case(&case_text("", SPIN, RUN)).unwrap();
    let a = with.run().unwrap();
    let b = without.run().unwrap();
    for (x, y) in a.bodies.iter().zip(&b.bodies) {
        assert_eq!(body_csv(x), body_csv(y), "body {}", x.name);
    }
}

fn strong_tides(extra: &str) -> String {
    format!("[body.tides]\nk2 = 0.3\ntidal_q = 10.0\nmax_lock_diff = 0.01\n{extra}")
}

/// A coupled run writes the tidal columns and the summary's tidal block; the planet spins
/// down and locks at the CPL equilibrium `n` (e = 0).
#[test]
fn coupled_run_writes_the_tidal_columns() {
    let text = case_text(&strong_tides(""), SPIN, RUN) + "[tides]\nmodel = \"cpl\"\n";
    let c = case(&text).unwrap();
    let res = c.run().unwrap();
    let b = res.body("b").unwrap();
    let csv = body_csv(b);
    let head = csv.lines().next().unwrap();
    assert!(
        head.ends_with("precession_rate_arcsec_yr,rot_period_days,tidal_heating_w,tidally_locked")
    );
    let t = b.tides.as_ref().unwrap();
    assert_eq!(t.rot_period_days.len(), b.orbit.len());
    assert!(t.rot_period_days[0] == 3.0);
    let s = summary_json("one mode", Path::new("one_mode.toml"), &res);
    let tj = &s["bodies"]["b"]["tides"];
    assert!(tj["orbit_change_da_over_a"].as_f64().unwrap() < 1e-2);
    assert!(tj["cassini_capture"].is_object(), "{tj}");
}

/// Bad tide tables: the error names the key.
#[test]
fn bad_tide_tables_name_the_key() {
    let bad = |tides: &str, spin: &str, root: &str| -> String {
        let text = case_text(tides, spin, RUN) + root;
        match case(&text) {
            Err(e) => e.to_string(),
            Ok(c) => match c.run() {
                Err(e) => e.to_string(),
                Ok(_) => panic!("accepted: {text}"),
            },
        }
    };
    let cpl = "[tides]\nmodel = \"cpl\"\n";
    let e = bad(&strong_tides("rot_period_days = 1.0\n"), SPIN, cpl);
    assert!(
        e.contains("rot_period_days") && e.contains("[body.spin]"),
        "{e}"
    );
    let e = bad(&strong_tides(""), "", cpl);
    assert!(e.contains("body \"b\".tides") && e.contains("spin"), "{e}");
    let e = bad(&strong_tides(""), SPIN, "[tides]\nmodel = \"xyz\"\n");
    assert!(e.contains("tides.model"), "{e}");
    let e = bad(
        &strong_tides(""),
        SPIN,
        "[tides]\nmodel = \"cpl\"\nyears = 3.0\n",
    );
    assert!(e.contains("tides.years") && e.contains("[run]"), "{e}");
    let e = bad("[body.tides]\nk2 = 0.3\ntidal_tau_s = 10.0\n", SPIN, cpl);
    assert!(e.contains("tidal_tau_s"), "{e}");
    let e = bad("[body.tides]\nk2 = 3.0\ntidal_q = 10.0\n", SPIN, cpl);
    assert!(e.contains("k2"), "{e}");
    let forced = format!("{SPIN}\nforced_precession_arcsec_yr = 50.0");
    let e = bad(&strong_tides(""), &forced, cpl);
    assert!(e.contains("forced_precession_arcsec_yr"), "{e}");
}

/// Capture into a Cassini state: the planet, locked (`force_eq_spin`) on its circular
/// orbit, starts at 30 deg obliquity with `Psi = psi + Omega` circulating; the tide damps
/// its free precession about the state and it ends librating about Cassini state 1 (`Psi`
/// near 180 deg), at the obliquity of the state 1 root of seed paper Eq. 28,
/// `alpha cos(eps) sin(eps) + s sin(eps - I) = 0` ([`cassini_states`]), with `alpha` of the
/// locked spin (seed paper Eq. 29, `J2` fixed at its initial value) and `s`, `I` measured
/// from the LL2 orbit. Tolerance: the tidal torque displaces the damped equilibrium from
/// the dissipation-free state by of order (tidal rate / precession rate) of the obliquity.
/// Measured (LL2, 3e5 yr, 2.4 s on a 2-core EPYC): alpha = 0.108 rad/yr, s = -1.45e-4
/// rad/yr, I = 4.995 deg; state 1 at 0.00670841 deg, the run ends at 0.00670826 deg
/// (2.2e-5 relative; bound 1e-3), `Psi` librating about 179.63 deg with a half-width of
/// 1.5e-5 deg, captured in the second of 20 windows (15 000 yr).
#[test]
fn strong_tides_end_in_the_predicted_cassini_state() {
    let run = "model = \"ll2\"\nyears = 3.0e5\noutput_years = 25.0";
    let tides = "[body.tides]\nk2 = 0.3\ntidal_q = 10.0\nforce_eq_spin = true\n";
    let text = case_text(tides, SPIN, run) + "[tides]\nmodel = \"cpl\"\n";
    let c = case(&text).unwrap();
    let sys = c.prepare().unwrap();
    let res = c.run_prepared(&sys).unwrap();
    let b = res.body("b").unwrap();
    let t = b.tides.as_ref().unwrap();
    // alpha of the locked spin: J2 fixed at its value at the initial 3-day period.
    let (p0, _) = milank::simulate::spin_params(&sys, 0).unwrap();
    let mut p = p0;
    p.physics.j2 = Some(p0.j2_effective());
    p.physics.rot_period_days = *t.rot_period_days.last().unwrap();
    let o_end = b.orbit.last().unwrap();
    let alpha = p.precession_constant_rad_yr(o_end.a_au, o_end.elements().0);
    // s and I from the orbit rows: the node's mean rate and the (constant) inclination.
    let longa: Vec<f64> = b.orbit.iter().map(|r| r.elements().2).collect();
    let unwrapped = milank::analysis::libration::unwrap_angles(&longa);
    let s = (unwrapped.last().unwrap() - unwrapped[0]) / res.years();
    let inc = o_end.elements().1;
    let states = cassini_states(alpha, s, inc).unwrap();
    let summary = summary_json("one mode", Path::new("one_mode.toml"), &res);
    let cap = &summary["bodies"]["b"]["tides"]["cassini_capture"];
    let state1 = states
        .iter()
        .find(|st| st.label == 1)
        .expect("state 1 exists");
    let final_deg = cap["final_obliquity_deg"].as_f64().unwrap();
    let predicted_deg = state1.obliquity_rad.to_degrees();
    assert_eq!(cap["state"].as_u64(), Some(1), "{cap}");
    assert!(cap["capture_time_yr"].as_f64().is_some(), "{cap}");
    assert!(
        (final_deg / predicted_deg - 1.0).abs() < 1e-3,
        "{final_deg} vs {predicted_deg}"
    );
    assert!(cap["librates_at_start"] == false, "{cap}");
}

/// A CPL spin-down that reaches high obliquity meets `2 Omega = 3n` where the rate
/// `dOmega/dt` jumps and points towards the jump from both sides (Heller et al. 2011's
/// `Gamma_rot`: `4 - 68 e^2 - 4 sin^2 eps` below, `4 + 30 e^2 - 4 sin^2 eps` above, at small
/// `e` and high obliquity): the rate is held there (Filippov's sliding solution, tested
/// against chattering RK4 in `spin::tidal_tests`) until the obliquity has fallen enough that
/// the side below no longer points in, then spins down on to synchronism and locks
/// (Kepler-62 f, Q scaled to 0.001; measured: one hold at 1.5 n from 5.102e5 yr for 1.8 kyr,
/// locked at 5.1e5-5.2e5 yr, 0.1 s). Before holds existed this run ended with an error at
/// 5.1e5 yr.
#[test]
fn cpl_spin_down_is_held_at_a_rate_jump_then_locks() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/tides/kepler62f_tides.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("model = \"ctl\"", "model = \"cpl\"")
        .replace("tidal_tau_s = 6.4e5", "tidal_q = 0.001")
        .replace("years = 7.0e6", "years = 7.0e5");
    let c = Case::from_str(&text, &path, &RunOverrides::default()).unwrap();
    let res = c.run().unwrap();
    let s = summary_json("f", &path, &res);
    let t = &s["bodies"]["f"]["tides"];
    let holds = &t["rate_jump_holds"];
    assert!(
        holds["count"] == 1
            && holds["omega_over_n"] == serde_json::json!([1.5])
            && holds["held_at_end"] == false,
        "{holds}"
    );
    let start = holds["first_start_yr"].as_f64().unwrap();
    let held = holds["held_yr"].as_f64().unwrap();
    let lock = t["lock_time_yr"].as_f64().unwrap();
    assert!(
        (5.0e5..5.2e5).contains(&start) && held > 0.0 && lock >= start + held && lock < 6e5,
        "held from {start} yr for {held} yr, locked at {lock} yr"
    );
}

/// The commands that run spins without tides refuse a case with `[tides]` (exit 2, naming
/// the key): `compare` (library), `map` (its lockstep lanes have no rotation rate).
#[test]
fn commands_without_tides_refuse_a_tides_case() {
    let text = case_text(&strong_tides(""), SPIN, RUN) + "[tides]\nmodel = \"cpl\"\n";
    let e = case(&text)
        .unwrap()
        .compare(&mut |_| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("tides") && e.contains("comparison"), "{e}");
    let dir = std::env::temp_dir().join(format!("milank_spin_tides_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("one_mode.toml");
    std::fs::write(&path, &text).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_milank"))
        .args(["map", path.to_str().unwrap(), "--body", "b", "--out"])
        .arg(dir.join("map_out"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("tides") && stderr.contains("milank map"),
        "{stderr}"
    );
    assert!(!dir.join("map_out").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Capture into Cassini state 2: with a small explicit `J2` (3.2e-8) the locked planet's
/// `alpha` is 0.2 |s|, below the critical ratio, so only states 2 and 3 exist and state 2
/// is near the orbit's tilt (`Psi = 0`). Started at 60 deg, circulating, under a slow CTL
/// tide (tau = 60 s; locked at its obliquity-dependent equilibrium rate), the spin is damped
/// into state 2 at the obliquity of seed paper Eq. 28 with the final `alpha`. Measured (LL2,
/// 1e7 yr, 0.05 s): 6.22373 deg against 6.22534 (2.6e-4 relative; bound 1e-3), `Psi`
/// librating about 1.3 deg (the tidal torque's displacement of the equilibrium), captured
/// at 1e6 yr. With a tide ten times stronger relative to the precession (tau = 300 s,
/// `alpha ~ |s|`) the damped equilibrium moves off the Cassini plane (`Psi` about 37 deg,
/// obliquity 29.7 vs 31.7): `analysis::capture` then names no state.
#[test]
fn slow_tides_damp_into_cassini_state_2() {
    let run = "model = \"ll2\"\nyears = 1.0e7\noutput_years = 200.0";
    let spin = "[body.spin]\nobliquity_deg = 60.0\nrot_period_days = 11.55\npsi_plus_longa_deg = 0.0\nmoi = 0.33\nj2 = 3.2e-8";
    let tides = "[body.tides]\nk2 = 0.3\ntidal_tau_s = 60.0\nforce_eq_spin = true\n";
    let text = case_text(tides, spin, run) + "[tides]\nmodel = \"ctl\"\n";
    let c = case(&text).unwrap();
    let sys = c.prepare().unwrap();
    let res = c.run_prepared(&sys).unwrap();
    let b = res.body("b").unwrap();
    let t = b.tides.as_ref().unwrap();
    let (p0, _) = milank::simulate::spin_params(&sys, 0).unwrap();
    let mut p = p0;
    p.physics.rot_period_days = *t.rot_period_days.last().unwrap();
    let o_end = b.orbit.last().unwrap();
    let alpha = p.precession_constant_rad_yr(o_end.a_au, o_end.elements().0);
    let longa: Vec<f64> = b.orbit.iter().map(|r| r.elements().2).collect();
    let unwrapped = milank::analysis::libration::unwrap_angles(&longa);
    let s = (unwrapped.last().unwrap() - unwrapped[0]) / res.years();
    let inc = o_end.elements().1;
    let states = cassini_states(alpha, s, inc).unwrap();
    let summary = summary_json("one mode", Path::new("one_mode.toml"), &res);
    let cap = &summary["bodies"]["b"]["tides"]["cassini_capture"];
    let state2 = states
        .iter()
        .find(|st| st.label == 2)
        .expect("state 2 exists");
    let final_deg = cap["final_obliquity_deg"].as_f64().unwrap();
    let predicted_deg = state2.obliquity_rad.to_degrees();
    assert_eq!(cap["state"].as_u64(), Some(2), "{cap}");
    assert!(
        (final_deg / predicted_deg - 1.0).abs() < 1e-3,
        "{final_deg} vs {predicted_deg}"
    );
    assert!(cap["librates_at_start"] == false && cap["capture_time_yr"].as_f64().is_some());
}

/// `--set body.<name>.tides.<key>` edits `[body.tides]` as the case file would: the run with
/// `--set body.f.tides.tidal_tau_s=6.4e4` writes the same `f.csv`, byte for byte, as the
/// shipped case with that value written into its file; an unknown tides key names the
/// nearest one, and a body without `[body.tides]` is refused by name.
#[test]
fn set_edits_body_tides_as_the_case_file_would() {
    let case = Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/tides/kepler62f_tides.toml");
    let text = std::fs::read_to_string(&case).unwrap();
    assert!(
        text.contains("tidal_tau_s = 6.4e5"),
        "the shipped case changed"
    );
    let tmp = tempfile::tempdir().unwrap();
    let edited = tmp.path().join("edited.toml");
    std::fs::write(
        &edited,
        text.replace("tidal_tau_s = 6.4e5", "tidal_tau_s = 6.4e4"),
    )
    .unwrap();
    let bin = env!("CARGO_BIN_EXE_milank");
    let run = |case: &Path, out: &str, set: &[&str]| {
        let out = tmp.path().join(out);
        let mut args = vec![
            "run",
            case.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(["--years", "2e4", "--quiet", "--no-plots"]);
        args.extend(set);
        let o = std::process::Command::new(bin)
            .args(&args)
            .output()
            .unwrap();
        (o, out)
    };
    let (o1, d1) = run(&case, "set", &["--set", "body.f.tides.tidal_tau_s=6.4e4"]);
    assert!(
        o1.status.success(),
        "{}",
        String::from_utf8_lossy(&o1.stderr)
    );
    let (o2, d2) = run(&edited, "file", &[]);
    assert!(
        o2.status.success(),
        "{}",
        String::from_utf8_lossy(&o2.stderr)
    );
    let f1 = std::fs::read(d1.join("f.csv")).unwrap();
    assert_eq!(f1, std::fs::read(d2.join("f.csv")).unwrap());
    // And it is not the shipped value's run (the lag does change the spin).
    let (o3, d3) = run(&case, "shipped", &[]);
    assert!(o3.status.success());
    assert_ne!(f1, std::fs::read(d3.join("f.csv")).unwrap());
    let (bad, _) = run(&case, "bad", &["--set", "body.f.tides.tidal_tau=64"]);
    let err = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(2), "{err}");
    assert!(
        err.contains("did you mean `body.f.tides.tidal_tau_s`"),
        "{err}"
    );
    let plain = Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/cases/kepler62_A.toml");
    let (none, _) = run(&plain, "none", &["--set", "body.f.tides.k2=0.3"]);
    let err = String::from_utf8_lossy(&none.stderr);
    assert_eq!(none.status.code(), Some(2), "{err}");
    assert!(err.contains("has no [body.tides] table"), "{err}");
}
