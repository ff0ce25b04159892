//! The commands end to end: output formats of the contract, exit codes, help.

mod common;
use common::*;

use std::process::Command;

fn milank(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_milank"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).to_string(),
        String::from_utf8_lossy(&o.stderr).to_string(),
    )
}

#[test]
fn every_command_has_help() {
    // Every subcommand `milank --help` lists (not a hand-kept list), each with its usage line
    // naming it and at least one line of description.
    let (code, top, _) = milank(&["--help"]);
    assert_eq!(code, 0);
    let commands: Vec<String> = top
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next().map(String::from))
        .filter(|c| c != "help")
        .collect();
    assert!(commands.len() >= 10, "{top}");
    for c in &commands {
        let (code, out, _) = milank(&[c, "--help"]);
        assert_eq!(code, 0, "{c}");
        assert!(out.contains(&format!("Usage: milank {c}")), "{c}: {out}");
        assert!(
            out.lines().next().is_some_and(|l| l.len() > 20),
            "{c}: {out}"
        );
    }
}

#[test]
fn eigen_csv_and_json() {
    let (code, out, _) = milank(&["eigen", "validation/cases/kepler62_A.toml", "--body", "f"]);
    assert_eq!(code, 0);
    let mut lines = out.lines();
    assert_eq!(
        lines.next().unwrap(),
        "mode,g_arcsec_yr,s_arcsec_yr,ecc_amplitude,inc_amplitude_deg"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 5);
    // Table 3 value of the mode dominated by f (s = -21.71"/yr, I = 0.1729 deg, Table 5).
    let f_mode = &rows[4];
    assert!(
        rel(f_mode[2], -21.71) < 5e-4 && rel(f_mode[4], 0.1729) < 1e-3,
        "{f_mode:?}"
    );
    let (code, out, _) = milank(&["eigen", "validation/cases/tsys.toml", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["modes"].as_array().unwrap().len(), 3);
    let (code, _, err) = milank(&["eigen", "validation/cases/tsys.toml", "--body", "nope"]);
    assert_eq!(code, 2);
    assert!(err.contains("nope") && err.contains("planet2"), "{err}");
}

#[test]
fn run_writes_the_contract_columns() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("o");
    let (code, _, err) = milank(&[
        "run",
        "validation/cases/tsys.toml",
        "--out",
        out.to_str().unwrap(),
        "--model",
        "ll2",
        "--years",
        "-2e4",
        "--output-years",
        "1000",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let t = std::fs::read_to_string(out.join("planet2.csv")).unwrap();
    assert_eq!(
        t.lines().next().unwrap(),
        "time_yr,a_au,e,inc_deg,longa_deg,varpi_deg,h,k,p,q,obliquity_deg,precession_angle_deg,psi_plus_longa_deg,precession_rate_arcsec_yr"
    );
    assert_eq!(t.lines().count(), 22);
    assert!(t.lines().last().unwrap().starts_with("-20000,"));
    let p1 = std::fs::read_to_string(out.join("planet1.csv")).unwrap();
    assert_eq!(
        p1.lines().next().unwrap(),
        "time_yr,a_au,e,inc_deg,longa_deg,varpi_deg,h,k,p,q"
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["model"], "ll2");
    assert_eq!(s["years"], -2.0e4);
    let b = &s["bodies"]["planet2"];
    for k in [
        "e_min",
        "e_max",
        "inc_min_deg",
        "inc_max_deg",
        "obliquity_min_deg",
        "obliquity_max_deg",
        "obliquity_amplitude_deg",
    ] {
        assert!(b[k].is_number(), "{k} missing in {b}");
    }
    let amp = b["obliquity_amplitude_deg"].as_f64().unwrap();
    let d = b["obliquity_max_deg"].as_f64().unwrap() - b["obliquity_min_deg"].as_f64().unwrap();
    assert!((amp - d).abs() < 1e-12);
    assert!(b["psi_plus_longa"]["librates"].is_boolean());
    assert!(s["bodies"]["planet1"]["obliquity_min_deg"].is_null());
}

#[test]
fn cassini_command() {
    let (code, out, _) = milank(&[
        "cassini",
        "validation/cases/kepler62_A.toml",
        "--body",
        "f",
        "--periods",
        "0.25:20:40",
    ]);
    assert_eq!(code, 0);
    let mut lines = out.lines();
    assert_eq!(
        lines.next().unwrap(),
        "rot_period_days,mode,theta1_deg,theta2_deg,theta3_deg,theta4_deg"
    );
    // The f-dominated mode (s = -21.7"/yr): states 1 and 4 exist below ~1.13 d only.
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    for r in rows.iter().filter(|r| r[1] == "5") {
        let p: f64 = r[0].parse().unwrap();
        let has14 = !r[2].is_empty() && !r[5].is_empty();
        if p < 1.05 {
            assert!(has14, "P = {p}: {r:?}");
        }
        if p > 1.2 {
            assert!(!has14, "P = {p}: {r:?}");
        }
    }
    let (code, _, err) = milank(&["cassini", "validation/cases/kepler62_A.toml", "--body", "e"]);
    assert_eq!(code, 2);
    assert!(err.contains("no [body.spin]"), "{err}");
    let (code, _, err) = milank(&[
        "cassini",
        "validation/cases/kepler62_A.toml",
        "--body",
        "f",
        "--periods",
        "3:1:10",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("LO:HI:N"), "{err}");
}

#[test]
fn spectrum_command_finds_the_forcing_mode() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("o");
    let (code, _, err) = milank(&[
        "run",
        "validation/cases/kepler62_A.toml",
        "--out",
        out.to_str().unwrap(),
        "--model",
        "ll2",
        "--years",
        "6e5",
        "--output-years",
        "50",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, text, err) = milank(&[
        "spectrum",
        out.to_str().unwrap(),
        "--body",
        "f",
        "--peaks",
        "3",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(text.starts_with("series,rank,freq_arcsec_yr,amplitude,period_yr\n"));
    // Under LL2 the leading inclination line of f is its dominant mode, the paper's s4 =
    // -21.71"/yr (Table 3, quoted to 4 digits: +-0.005). The line comes from frequency
    // analysis of the written series, whose precision here is far finer than that.
    let line = text.lines().find(|l| l.starts_with("q+i*p,1,")).unwrap();
    let f: f64 = line.split(',').nth(2).unwrap().parse().unwrap();
    assert!((f - -21.71).abs() <= 0.005, "{f}");
    assert!(text.contains("R(obliquity_min)") && text.contains("zeta+i*xi,1,"));
}

#[test]
fn nbody_close_encounter_stops_with_partial_output() {
    // Two Jupiters 2.4 mutual Hill radii apart (Hill-unstable: < 2 sqrt(3), Gladman 1993):
    // the N-body run must stop at the first close encounter with exit status 5, name the
    // time and the bodies, and keep the output so far, marked incomplete.
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("unstable.toml");
    std::fs::write(
        &case,
        r#"name = "two Jupiters"
[star]
mass_msun = 1.0
[[body]]
name = "inner"
mass_mjup = 1.0
a_au = 1.0
e = 0.0
inc_deg = 0.0
longa_deg = 0.0
varpi_deg = 0.0
[[body]]
name = "outer"
mass_mjup = 1.0
a_au = 1.25
e = 0.0
inc_deg = 0.5
longa_deg = 0.0
varpi_deg = 0.0
mean_anomaly_deg = 180.0
[run]
model = "nbody"
years = 1.0e4
output_years = 1.0
"#,
    )
    .unwrap();
    let out = tmp.path().join("o");
    let (code, _, err) = milank(&[
        "run",
        case.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 5, "{err}");
    assert!(
        err.contains("close encounter") && err.contains("inner") && err.contains("outer"),
        "{err}"
    );
    assert!(err.contains("t = "), "{err}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["complete"], false);
    let t_stop = s["stopped_at_yr"].as_f64().unwrap();
    assert!(t_stop > 0.0 && t_stop < 1.0e4);
    let rows = std::fs::read_to_string(out.join("inner.csv")).unwrap();
    let last: f64 = rows
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(last <= t_stop, "rows beyond the stop: {last} > {t_stop}");
}
