//! Fuzzing the case reader and the state-vector reader: mutated shipped cases and CSVs
//! (byte edits, deleted / repeated / swapped lines, numbers replaced by extreme values, keys
//! renamed) must give `Ok` or a clean `Err` (with a message naming the file), never a panic,
//! from reading through preparing the system and solving its Laplace-Lagrange modes.
//!
//! - `cargo test --release --test fuzz`: a fixed-seed sample (seconds; part of CI);
//! - `MILANK_FUZZ_SECONDS=600 cargo test --release --test fuzz -- --ignored --nocapture`: a
//!   time-bounded run (docs/testing.md, "Fuzzing"); a crasher is written to `target/fuzz-crashers/`
//!   and should be added to `tests/fuzz_crashers/`, whose files every run replays.

use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};

use milank::case::{read_state_csv, Case, RunOverrides};
use milank::orbit::ll2::LaplaceLagrange;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

const CASES: &[&str] = &[
    "kepler62_A.toml",
    "kepler62_A_gr_all.toml",
    "tsys.toml",
    "solar_system.toml",
    "earth_forced_precession.toml",
];

const EXTREMES: &[&str] = &[
    "0",
    "-0",
    "1",
    "-1",
    "1e-300",
    "1e300",
    "-1e300",
    "nan",
    "inf",
    "-inf",
    "0.5",
    "180",
    "360",
    "1e-15",
    "9007199254740993",
    "-9223372036854775808",
    "\"text\"",
    "[]",
    "{}",
    "true",
    "1.0e-3",
    "0.99999999",
    "1e7",
];

const KEYS: &[&str] = &[
    "name",
    "mass_mearth",
    "mass_mjup",
    "mass_msun",
    "a_au",
    "e",
    "inc_deg",
    "longa_deg",
    "varpi_deg",
    "mean_anomaly_deg",
    "gr",
    "radius_rearth",
    "obliquity_deg",
    "rot_period_days",
    "psi_plus_longa_deg",
    "precession_angle_deg",
    "pole_ra_deg",
    "pole_dec_deg",
    "moi",
    "j2",
    "forced_precession_arcsec_yr",
    "forced_precession_scaling",
    "model",
    "years",
    "output_years",
    "plane",
    "tolerance",
    "dt_days",
    "elements",
    "filter_years",
    "nbody_output",
    "nbody_map",
    "file",
    "central",
    "row",
    "frequency_rel_tol",
    "require_modes",
    "[run]",
    "[star]",
    "[[body]]",
    "[body.spin]",
    "[states]",
    "[compare]",
    "[compare.ll2]",
];

/// One mutation of `text`.
fn mutate(text: &str, rng: &mut ChaCha8Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    if lines.is_empty() {
        return text.to_string();
    }
    let i = rng.gen_range(0..lines.len());
    match rng.gen_range(0..9) {
        0 => {
            lines.remove(i);
        }
        1 => {
            let l = lines[i].clone();
            lines.insert(i, l);
        }
        2 => {
            let j = rng.gen_range(0..lines.len());
            lines.swap(i, j);
        }
        3 | 4 => {
            // A value replaced by an extreme one.
            if let Some(eq) = lines[i].find('=') {
                let v = EXTREMES[rng.gen_range(0..EXTREMES.len())];
                lines[i] = format!("{}= {v}", &lines[i][..eq]);
            }
        }
        5 => {
            // A key renamed (to another key, or misspelt).
            if let Some(eq) = lines[i].find('=') {
                let k = KEYS[rng.gen_range(0..KEYS.len())];
                let k = if rng.gen_bool(0.3) {
                    k.to_uppercase()
                } else {
                    k.to_string()
                };
                lines[i] = format!("{k} {}", &lines[i][eq..]);
            }
        }
        6 => {
            // A line of keys and tables from nowhere.
            let k = KEYS[rng.gen_range(0..KEYS.len())];
            let line = if k.starts_with('[') {
                k.to_string()
            } else {
                format!("{k} = {}", EXTREMES[rng.gen_range(0..EXTREMES.len())])
            };
            lines.insert(i, line);
        }
        7 => {
            // Byte-level edit inside the line.
            let mut b = lines[i].clone().into_bytes();
            if !b.is_empty() {
                let p = rng.gen_range(0..b.len());
                match rng.gen_range(0..3) {
                    0 => b[p] = rng.gen_range(32..127),
                    1 => {
                        b.remove(p);
                    }
                    _ => b.insert(p, b"[]=\",.#'\\"[rng.gen_range(0..9)]),
                }
            }
            lines[i] = String::from_utf8_lossy(&b).to_string();
        }
        _ => {
            // Truncation.
            lines.truncate(i);
        }
    }
    lines.join("\n") + "\n"
}

/// Reads, prepares and solves a case text; Err(panic message) on a panic.
fn exercise_case(text: &str, path: &Path) -> Result<(), String> {
    std::panic::catch_unwind(AssertUnwindSafe(|| {
        let overrides = RunOverrides::default();
        if let Ok(case) = Case::from_str(text, path, &overrides) {
            if case.system.bodies.len() <= 20 {
                if let Ok(sys) = case.prepare() {
                    let _ = LaplaceLagrange::from_system(&sys);
                    let _ = milank::simulate::preflight_warnings(&sys, &case.run);
                }
            }
        }
    }))
    .map_err(|p| {
        p.downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "panic".into())
    })
}

fn exercise_csv(text: &str, dir: &Path) -> Result<(), String> {
    let p = dir.join("states.csv");
    std::fs::write(&p, text).unwrap();
    std::panic::catch_unwind(AssertUnwindSafe(|| {
        let _ = read_state_csv(&p);
    }))
    .map_err(|_| "panic".to_string())
}

/// Runs mutations until `done(iterations)`; returns the number run, panics on a crasher
/// (after saving it).
fn fuzz(seed: u64, mut done: impl FnMut(u64) -> bool) -> u64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let tmp = tempfile::tempdir().unwrap();
    let texts: Vec<(PathBuf, String)> = CASES
        .iter()
        .map(|c| {
            let p = repo(&format!("validation/cases/{c}"));
            let t = std::fs::read_to_string(&p).unwrap();
            (p, t)
        })
        .collect();
    let csv = std::fs::read_to_string(repo("data/solar_system_j2000_de421.csv")).unwrap();
    let mut n = 0u64;
    while !done(n) {
        let (path, base) = &texts[rng.gen_range(0..texts.len())];
        let mut t = base.clone();
        for _ in 0..rng.gen_range(1..5) {
            t = mutate(&t, &mut rng);
        }
        if let Err(m) = exercise_case(&t, path) {
            save_crasher("case", &t);
            panic!(
                "case reader panicked ({m}) on a mutation of {}",
                path.display()
            );
        }
        let mut c = csv.clone();
        for _ in 0..rng.gen_range(1..4) {
            c = mutate(&c.replace(',', " = "), &mut rng).replace(" = ", ",");
        }
        if let Err(m) = exercise_csv(&c, tmp.path()) {
            save_crasher("csv", &c);
            panic!("state-vector reader panicked ({m})");
        }
        n += 1;
    }
    n
}

fn save_crasher(kind: &str, text: &str) {
    let dir = repo("target/fuzz-crashers");
    let _ = std::fs::create_dir_all(&dir);
    let h = milank::io::provenance::sha256_hex(text.as_bytes());
    let _ = std::fs::write(dir.join(format!("{kind}-{}.txt", &h[..12])), text);
}

#[test]
fn mutated_cases_and_csvs_never_panic() {
    let n = fuzz(20261215, |i| i >= 3000);
    assert_eq!(n, 3000);
}

#[test]
fn saved_crashers_are_handled() {
    let dir = repo("tests/fuzz_crashers");
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    for e in entries.flatten() {
        if e.path().extension().is_none_or(|x| x != "txt") {
            continue;
        }
        let text = std::fs::read_to_string(e.path()).unwrap();
        let name = e.file_name().to_string_lossy().to_string();
        let r = if name.starts_with("csv") {
            exercise_csv(&text, tmp.path())
        } else {
            exercise_case(&text, &repo("validation/cases/kepler62_A.toml"))
        };
        assert!(r.is_ok(), "{name}: {r:?}");
    }
}

#[test]
#[ignore = "time-bounded fuzzing: MILANK_FUZZ_SECONDS (default 600)"]
fn fuzz_for_a_while() {
    let secs: u64 = std::env::var("MILANK_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(600);
    let seed: u64 = std::env::var("MILANK_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .unwrap()
                .as_secs()
        });
    let t0 = std::time::Instant::now();
    let n = fuzz(seed, |_| t0.elapsed().as_secs() >= secs);
    eprintln!("fuzz: seed {seed}, {n} mutated cases and CSVs in {secs} s, no panic");
}
