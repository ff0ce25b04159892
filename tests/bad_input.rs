//! Bad input: every malformed or unphysical case file is refused with a non-zero exit and
//! one message naming the file, the key (with the body) and the allowed range; never a
//! panic, never a half-written output directory.

use std::path::{Path, PathBuf};
use std::process::Command;

fn base_case() -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/cases/kepler62_A.toml"),
    )
    .unwrap()
}

struct Outcome {
    code: i32,
    stderr: String,
    out_dir: PathBuf,
    _tmp: tempfile::TempDir,
}

fn run_case(text: &str) -> Outcome {
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("case.toml");
    std::fs::write(&case, text).unwrap();
    let out_dir = tmp.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_milank"))
        .args([
            "run",
            case.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
            "--quiet",
        ])
        .args(["--years", "1000", "--output-years", "100"])
        .output()
        .unwrap();
    Outcome {
        code: o.status.code().unwrap_or(-1),
        stderr: String::from_utf8_lossy(&o.stderr).to_string(),
        out_dir,
        _tmp: tmp,
    }
}

/// Asserts a clean refusal: exit 2, no panic, the message names what it should, no output.
fn assert_refused(text: &str, needles: &[&str]) {
    let o = run_case(text);
    assert_eq!(o.code, 2, "expected exit 2, got {}: {}", o.code, o.stderr);
    assert!(!o.stderr.contains("panicked"), "{}", o.stderr);
    assert!(
        o.stderr.contains("case.toml"),
        "no file name in: {}",
        o.stderr
    );
    for n in needles {
        assert!(o.stderr.contains(n), "message lacks {n:?}: {}", o.stderr);
    }
    // One message (a TOML syntax error adds the parser's caret lines to it).
    assert_eq!(
        o.stderr
            .lines()
            .filter(|l| l.starts_with("milank:"))
            .count(),
        1,
        "one message: {}",
        o.stderr
    );
    assert!(o.stderr.starts_with("milank: error:"), "{}", o.stderr);
    assert!(!o.out_dir.exists(), "an output directory was left behind");
    let leftovers: Vec<_> = std::fs::read_dir(o.out_dir.parent().unwrap())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn good_case_runs() {
    let o = run_case(&base_case());
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert!(o.out_dir.join("summary.json").exists());
    assert!(o.out_dir.join("f.csv").exists());
}

#[test]
fn unknown_key() {
    let t = base_case().replace("varpi_deg = 6.277", "varpi_deg = 6.277\nvarpy_deg = 1.0");
    assert_refused(&t, &["body \"f\".varpy_deg", "unknown key"]);
}

#[test]
fn missing_key() {
    let t = base_case().replace("a_au = 0.0929\n", "");
    assert_refused(&t, &["body \"c\".a_au", "missing"]);
}

#[test]
fn wrong_type() {
    let t = base_case().replace("e = 0.187", "e = \"small\"");
    assert_refused(&t, &["body \"c\".e", "expected a number"]);
}

#[test]
fn mass_not_positive() {
    let t = base_case().replace("mass_mearth = 14", "mass_mearth = -14");
    assert_refused(&t, &["body \"d\".mass_mearth", "> 0"]);
}

#[test]
fn two_masses() {
    let t = base_case().replace("mass_mearth = 14", "mass_mearth = 14\nmass_msun = 1e-5");
    assert_refused(&t, &["body \"d\"", "exactly one of"]);
}

#[test]
fn semi_major_axis_not_positive() {
    let t = base_case().replace("a_au = 0.0553", "a_au = 0.0");
    assert_refused(&t, &["body \"b\".a_au", "(0, 1e6] au"]);
}

#[test]
fn eccentricity_out_of_range() {
    for bad in ["1.0", "1.5", "-0.1"] {
        let t = base_case().replace("e = 0.13", &format!("e = {bad}"));
        assert_refused(&t, &["body \"e\".e", "[0, 1)"]);
    }
}

#[test]
fn inclination_out_of_range() {
    let t = base_case().replace("inc_deg = 0.1662", "inc_deg = 190");
    assert_refused(&t, &["body \"e\".inc_deg", "[0, 180]"]);
}

#[test]
fn non_finite_numbers() {
    let t = base_case().replace("inc_deg = 0.1662", "inc_deg = nan");
    assert_refused(&t, &["body \"e\".inc_deg", "finite"]);
    let t = base_case().replace("longa_deg = 89.992", "longa_deg = inf");
    assert_refused(&t, &["body \"e\".longa_deg", "finite"]);
}

#[test]
fn crossing_orbits() {
    // e of planet e raised to 0.8: its pericentre (0.085 au) falls inside c's orbit.
    let t = base_case().replace("e = 0.13", "e = 0.8");
    assert_refused(&t, &["cross", "body \"e\".e", "\"c\""]);
    // f's eccentricity raised so that its pericentre dips inside e's orbit.
    let t = base_case().replace("e = 0.094", "e = 0.5");
    assert_refused(&t, &["cross", "body \"f\".e", "\"e\""]);
}

#[test]
fn zero_bodies() {
    let t = base_case();
    let head = t.split("[[body]]").next().unwrap().to_string();
    let run = &t[t.find("[run]").unwrap()..];
    assert_refused(&format!("{head}{run}"), &["body", "at least one"]);
}

#[test]
fn bodies_out_of_order() {
    let t = base_case().replace("a_au = 0.427", "a_au = 0.1");
    assert_refused(&t, &["body \"e\".a_au", "innermost first"]);
}

#[test]
fn spin_without_radius() {
    let t = base_case().replace("radius_rearth = 1.41\n", "");
    assert_refused(&t, &["body \"f\".spin", "radius_rearth"]);
}

#[test]
fn spin_values_out_of_range() {
    let t = base_case().replace("obliquity_deg = 15.0", "obliquity_deg = 200");
    assert_refused(&t, &["body \"f\".spin.obliquity_deg", "[0, 180]"]);
    let t = base_case().replace("rot_period_days = 1.091", "rot_period_days = 0");
    assert_refused(&t, &["body \"f\".spin.rot_period_days", "> 0"]);
    let t = base_case().replace(
        "psi_plus_longa_deg = 0.0",
        "psi_plus_longa_deg = 0.0\nmoi = 1.5",
    );
    assert_refused(&t, &["body \"f\".spin.moi", "(0, 1]"]);
    let t = base_case().replace(
        "psi_plus_longa_deg = 0.0",
        "psi_plus_longa_deg = 0.0\nforced_precession_arcsec_yr = nan",
    );
    assert_refused(
        &t,
        &["body \"f\".spin.forced_precession_arcsec_yr", "finite"],
    );
}

#[test]
fn spin_orientation_exactly_one() {
    let t = base_case().replace(
        "psi_plus_longa_deg = 0.0",
        "psi_plus_longa_deg = 0.0\nprecession_angle_deg = 3.0",
    );
    assert_refused(
        &t,
        &["exactly one of psi_plus_longa_deg and precession_angle_deg"],
    );
    let t = base_case().replace("psi_plus_longa_deg = 0.0\n", "");
    assert_refused(&t, &["body \"f\".spin", "missing"]);
}

#[test]
fn bad_run_section() {
    let t = base_case().replace("model = \"rd4\"", "model = \"rk4\"");
    assert_refused(&t, &["run.model", "\"ll2\""]);
    let t = base_case().replace("output_years = 100.0", "output_years = -1");
    // The command line overrides output_years here, so test the file value directly:
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("case.toml");
    std::fs::write(&case, &t).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_milank"))
        .args(["run", case.to_str().unwrap(), "--out"])
        .arg(tmp.path().join("o"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("run.output_years") && e.contains("> 0"), "{e}");
}

#[test]
fn toml_syntax_error() {
    assert_refused("name = \"x\"\n[star\nmass_msun = 1\n", &["cannot parse"]);
}

/// `[run] nbody_map`: an unknown map is refused naming the allowed ones; more planets than
/// the SIMD lanes hold is refused naming the limit and the alternatives (9 planets).
#[test]
fn bad_nbody_map() {
    let t = base_case().replace(
        "model = \"rd4\"",
        "model = \"nbody\"\nnbody_map = \"wh512\"",
    );
    assert_refused(&t, &["run.nbody_map", "\"democratic_lanes\""]);
    let mut nine = base_case().replace(
        "model = \"rd4\"",
        "model = \"nbody\"\nnbody_map = \"democratic_lanes\"",
    );
    for (k, a) in [1.2, 1.6, 2.1, 2.8].iter().enumerate() {
        nine.push_str(&format!(
            "\n[[body]]\nname = \"x{k}\"\nmass_mearth = 1.0\na_au = {a}\ne = 0.01\ninc_deg = 0.1\nlonga_deg = 0.0\nvarpi_deg = 0.0\n"
        ));
    }
    let o = run_case(&nine);
    assert_eq!(o.code, 2, "{}", o.stderr);
    assert!(
        o.stderr.contains("run.nbody_map") && o.stderr.contains("at most 8 planets"),
        "{}",
        o.stderr
    );
    assert!(!o.out_dir.exists());
}

/// `[compare.ll2]` / `[compare.rd4]`: unknown keys and non-positive limits are refused with
/// the table's path.
#[test]
fn bad_per_model_compare_tolerances() {
    let t = base_case() + "\n[compare]\n[compare.ll2]\nobliquity_amplitude_tol_deg = -1\n";
    assert_refused(&t, &["compare.ll2", "obliquity_amplitude_tol_deg", "> 0"]);
    let t = base_case() + "\n[compare]\n[compare.rd4]\nfrequency_rel_tol = 0.1\n";
    assert_refused(&t, &["compare.rd4", "frequency_rel_tol", "max_drift_deg"]);
}
