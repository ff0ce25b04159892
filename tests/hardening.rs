//! Hardening: a user's files are never lost, problems are found before a run starts, bad
//! input never panics, short runs work. Each test runs the `milank` binary on temporary
//! directories, as a user would.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// The binary under test: this build's, or `MILANK_TEST_BIN` (docs/testing.md: how each
/// test below was shown to fail on the code before its fix).
fn bin() -> String {
    std::env::var("MILANK_TEST_BIN")
        .ok()
        .filter(|b| !b.is_empty())
        .unwrap_or_else(|| env!("CARGO_BIN_EXE_milank").into())
}

fn milank(args: &[&str]) -> Output {
    Command::new(bin()).args(args).output().unwrap()
}

fn code(o: &Output) -> i32 {
    o.status.code().unwrap_or(-1)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn kepler62_text() -> String {
    std::fs::read_to_string(repo("validation/cases/kepler62_A.toml")).unwrap()
}

/// A short Kepler-62 A run into `out`, with extra arguments.
fn short_run(case: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "run",
        s(case),
        "--out",
        s(out),
        "--quiet",
        "--years",
        "1000",
        "--output-years",
        "100",
    ];
    args.extend_from_slice(extra);
    milank(&args)
}

// ---------------------------------------------------------------------------------------
// Data safety

#[test]
fn a_directory_milank_did_not_write_is_never_replaced() {
    let tmp = tempfile::tempdir().unwrap();
    let project = tmp.path().join("project");
    std::fs::create_dir(&project).unwrap();
    let case = project.join("case.toml");
    std::fs::write(&case, kepler62_text()).unwrap();
    std::fs::write(project.join("notes.txt"), "my notes").unwrap();
    // --out onto the directory holding the case file and the notes: refused, both intact,
    // even with --force (the case file would go with it).
    for force in [false, true] {
        let extra: &[&str] = if force { &["--force"] } else { &[] };
        let o = short_run(&case, &project, extra);
        assert_eq!(code(&o), 2, "{}", stderr(&o));
        assert!(stderr(&o).contains("--out"), "{}", stderr(&o));
        assert!(case.is_file() && project.join("notes.txt").is_file());
    }
    // A directory of the user's elsewhere: refused without --force, replaced with it.
    let data = tmp.path().join("data");
    std::fs::create_dir(&data).unwrap();
    std::fs::write(data.join("mine.csv"), "1,2,3").unwrap();
    let o = short_run(&case, &data, &[]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("not written by milank"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_to_string(data.join("mine.csv")).unwrap(),
        "1,2,3"
    );
    let o = short_run(&case, &data, &["--force"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(data.join("summary.json").is_file() && !data.join("mine.csv").exists());
    // milank's own directory is replaced without --force; the working directory never.
    let o = short_run(&case, &data, &[]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let o = Command::new(bin())
        .current_dir(&data)
        .args(["run", s(&case), "--out", ".", "--quiet", "--years", "1000"])
        .output()
        .unwrap();
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    let o = Command::new(bin())
        .current_dir(&data)
        .args([
            "run",
            s(&case),
            "--out",
            "..",
            "--quiet",
            "--years",
            "1000",
            "--force",
        ])
        .output()
        .unwrap();
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(case.is_file());
}

/// A sweep directory as `milank sweep` leaves it: the output marker, the sweep's identity
/// (which it locks while it writes) and its journal of finished points.
fn fake_sweep_dir(dir: &Path) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join(".milank-output"), "written by milank\n").unwrap();
    std::fs::write(dir.join(".milank-sweep"), "milank-sweep 1\n").unwrap();
    std::fs::write(dir.join("points.journal"), "0,1,2\n").unwrap();
}

/// Issue 23, item 1: `run`, `map`, `insolation` and `merge` replaced a sweep's directory
/// without --force, even while the sweep held its lock (the old code replaced it and exited
/// 0). A sweep directory is replaced only with --force, and never while its lock is held.
#[test]
fn a_sweep_directory_is_replaced_only_with_force_and_never_while_locked() {
    let tmp = tempfile::tempdir().unwrap();
    let case = repo("validation/cases/kepler62_A.toml");
    let sweep = tmp.path().join("sweep");
    fake_sweep_dir(&sweep);
    let journal = || std::fs::read_to_string(sweep.join("points.journal")).ok();
    let o = short_run(&case, &sweep, &[]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("is a sweep directory"),
        "{}",
        stderr(&o)
    );
    let o = milank(&[
        "map",
        s(&case),
        "--body",
        "f",
        "--out",
        s(&sweep),
        "--periods",
        "1:2:2",
        "--obliquities",
        "0:10:2",
        "--years",
        "1000",
        "--quiet",
    ]);
    assert_eq!(code(&o), 2, "map: {}", stderr(&o));
    assert_eq!(
        journal().as_deref(),
        Some("0,1,2\n"),
        "the journal survives"
    );
    // Locked by a running sweep: refused even with --force.
    let lock = std::fs::File::open(sweep.join(".milank-sweep")).unwrap();
    lock.try_lock().unwrap();
    let o = short_run(&case, &sweep, &["--force"]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("holds the sweep's lock"),
        "{}",
        stderr(&o)
    );
    assert_eq!(journal().as_deref(), Some("0,1,2\n"));
    drop(lock);
    // Finished (unlocked): --force replaces it.
    let o = short_run(&case, &sweep, &["--force"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(journal().is_none() && sweep.join("summary.json").is_file());
}

/// Issue 23, item 3: `import vpl.in --out vpl.in --force` overwrote the VPLanet input it
/// read (the old code wrote the case over it, exit 0). An output that is one of the inputs
/// (the primary file or a body file) is refused, even with --force.
#[test]
fn import_never_writes_over_one_of_its_inputs() {
    let tmp = tempfile::tempdir().unwrap();
    let src = repo("data/vplanet/examples/CassiniStates");
    for f in ["vpl.in", "star.in", "b.in", "c.in"] {
        std::fs::copy(src.join(f), tmp.path().join(f)).unwrap();
    }
    for target in ["vpl.in", "b.in"] {
        let out = tmp.path().join(target);
        let before = std::fs::read(&out).unwrap();
        let o = milank(&[
            "import",
            s(&tmp.path().join("vpl.in")),
            "--out",
            s(&out),
            "--force",
            "--drop-unsupported",
        ]);
        assert_eq!(code(&o), 2, "{target}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("an input of the import"),
            "{}",
            stderr(&o)
        );
        assert_eq!(std::fs::read(&out).unwrap(), before, "{target} unchanged");
    }
    let o = milank(&[
        "import",
        s(&tmp.path().join("vpl.in")),
        "--out",
        s(&tmp.path().join("case.toml")),
        "--drop-unsupported",
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
}

#[test]
fn row_names_that_are_not_file_names_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = std::fs::read_to_string(repo("data/solar_system_j2000_de421.csv")).unwrap();
    let write_case = |csv_text: &str| {
        std::fs::write(tmp.path().join("states.csv"), csv_text).unwrap();
        let case = tmp.path().join("case.toml");
        std::fs::write(
            &case,
            "name = \"x\"\n[states]\nfile = \"states.csv\"\n[run]\nmodel = \"ll2\"\nyears = 1000.0\noutput_years = 100.0\n",
        )
        .unwrap();
        case
    };
    // "Earth-Moon barycentre" has a space: refused with the fix named.
    let case = write_case(&csv);
    let o = milank(&[
        "run",
        s(&case),
        "--out",
        s(&tmp.path().join("o")),
        "--quiet",
    ]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("row = \"Earth-Moon barycentre\""),
        "{}",
        stderr(&o)
    );
    // A path as a row name: refused, nothing written outside --out.
    let evil = csv.replace("Earth-Moon barycentre", "../escaped");
    let case = write_case(&evil);
    let o = milank(&[
        "run",
        s(&case),
        "--out",
        s(&tmp.path().join("o")),
        "--quiet",
    ]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(!tmp.path().join("escaped.csv").exists());
    // A repeated row (even in another case) is refused, not skipped.
    let dup = csv.replace("Earth-Moon barycentre", "mars");
    let case = write_case(&dup);
    let o = milank(&[
        "run",
        s(&case),
        "--out",
        s(&tmp.path().join("o")),
        "--quiet",
    ]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("repeats the name of row"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn stale_temporaries_of_dead_processes_are_removed() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    // PIDs above the kernel's pid_max (4194304 at most) never run.
    let stale = tmp.path().join(".out.tmp-4999999");
    let old = tmp.path().join(".out.old-4999998-0");
    std::fs::create_dir(&stale).unwrap();
    std::fs::create_dir(&old).unwrap();
    std::fs::write(stale.join("big.csv"), "x").unwrap();
    let o = short_run(&repo("validation/cases/kepler62_A.toml"), &out, &[]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(!stale.exists() && !old.exists());
    let left: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert_eq!(left, vec!["out".to_string()]);
}

#[test]
fn a_read_only_output_directory_is_left_alone() {
    // Issue 23, item 14: replacing a write-protected DIR left a hidden `.DIR.old-PID` (its
    // files could not be removed); as root it was replaced despite the protection. Now it is
    // refused before the run, whoever runs it, and nothing beside DIR is created.
    use std::os::unix::fs::PermissionsExt;
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let case = repo("validation/cases/kepler62_A.toml");
    assert_eq!(code(&short_run(&case, &out, &[])), 0);
    let before = std::fs::read(out.join("summary.json")).unwrap();
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o555)).unwrap();
    let o = short_run(&case, &out, &["--force"]);
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o755)).unwrap();
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("read-only"), "{}", stderr(&o));
    assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), before);
    let left: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert_eq!(left, vec!["out".to_string()]);
}

#[test]
fn concurrent_runs_to_one_directory_both_succeed() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let case = repo("validation/cases/kepler62_A.toml");
    let spawn = || {
        Command::new(bin())
            .args([
                "run",
                s(&case),
                "--out",
                s(&out),
                "--quiet",
                "--years",
                "2000",
            ])
            .output()
    };
    for _ in 0..3 {
        let (a, b) = std::thread::scope(|sc| {
            let ha = sc.spawn(spawn);
            let hb = sc.spawn(spawn);
            (ha.join().unwrap().unwrap(), hb.join().unwrap().unwrap())
        });
        assert_eq!(
            (code(&a), code(&b)),
            (0, 0),
            "{} {}",
            stderr(&a),
            stderr(&b)
        );
        assert!(out.join("summary.json").is_file() && out.join("f.csv").is_file());
    }
    let left: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert_eq!(left, vec!["out".to_string()], "no temporaries left");
}

#[test]
fn an_unwritable_output_fails_before_the_run() {
    // The N-body run of this case takes minutes; the refusal comes first (exit 4).
    let t0 = std::time::Instant::now();
    let o = milank(&[
        "run",
        s(&repo("validation/cases/kepler62_A.toml")),
        "--out",
        "/proc/nope/x",
        "--model",
        "nbody",
        "--years",
        "1e6",
        "--quiet",
    ]);
    assert_eq!(code(&o), 4, "{}", stderr(&o));
    assert!(
        t0.elapsed().as_secs() < 30,
        "refused only after integrating"
    );
}

// ---------------------------------------------------------------------------------------
// Implausible physics

fn refused(text: &str, needles: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("case.toml");
    std::fs::write(&case, text).unwrap();
    let o = short_run(&case, &tmp.path().join("o"), &[]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    for n in needles {
        assert!(stderr(&o).contains(n), "no {n:?} in {}", stderr(&o));
    }
}

fn warned(text: &str, needles: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("case.toml");
    std::fs::write(&case, text).unwrap();
    let o = short_run(&case, &tmp.path().join("o"), &["--model", "ll2"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    for n in needles {
        assert!(stderr(&o).contains(n), "no {n:?} in {}", stderr(&o));
    }
}

#[test]
fn implausible_physics_is_refused_or_warned_about() {
    let k = kepler62_text();
    // Planet d (14 M_E in the README's anecdote) typed in Jupiter masses.
    warned(
        &k.replace("mass_mearth = 14\n", "mass_mjup = 14.0\n"),
        &["body \"d\"", "13 Jupiter masses"],
    );
    // A body heavier than its star, and a 1e-10 Msun star.
    refused(
        &k.replace("mass_mearth = 14\n", "mass_msun = 10.0\n"),
        &["body \"d\".mass", "star"],
    );
    refused(
        &k.replace("mass_msun = 0.69", "mass_msun = 1e-10"),
        &["star"],
    );
    // Rotation faster than break-up (Prot = 1e-4 d would give J2 ~ 1e5).
    refused(
        &k.replace("rot_period_days = 1.091", "rot_period_days = 1e-4"),
        &["body \"f\".spin.rot_period_days", "break-up"],
    );
    // An averaging block longer than the run.
    refused(
        &k.replace("[run]\n", "[run]\nfilter_years = 1e9\n"),
        &["run.filter_years", "longer than the run"],
    );
}

#[test]
fn neighbours_inside_a_hill_radius_are_refused_and_close_ones_warned() {
    let two = |da: f64| {
        format!(
            "name = \"two\"\n[star]\nmass_msun = 1.0\n\
             [[body]]\nname = \"a\"\nmass_mjup = 1.0\na_au = 1.0\ne = 0.0\ninc_deg = 0.0\nlonga_deg = 0.0\nvarpi_deg = 0.0\n\
             [[body]]\nname = \"b\"\nmass_mjup = 1.0\na_au = {}\ne = 0.0\ninc_deg = 0.1\nlonga_deg = 0.0\nvarpi_deg = 0.0\n\
             [run]\nyears = 1000.0\noutput_years = 100.0\n",
            1.0 + da
        )
    };
    // Mutual Hill radius of two Jupiters at ~1 au: (2e-3/3)^(1/3) ~ 0.087 au.
    refused(&two(0.001), &["mutual Hill radii", "close encounter"]);
    warned(&two(0.2), &["Hill-unstable", "Gladman"]);
}

#[test]
fn state_vector_a_au_overrides_are_checked() {
    let tmp = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo("validation/cases/solar_system.toml"))
        .unwrap()
        .replace("../../data/", &format!("{}/", repo("data").display()));
    let mars = text.find("name = \"Mars\"").unwrap();
    let a = mars + text[mars..].find("a_au").unwrap();
    let end = a + text[a..].find('\n').unwrap();
    let bad = format!("{}a_au = 0.5{}", &text[..a], &text[end..]);
    let case = tmp.path().join("case.toml");
    std::fs::write(&case, bad).unwrap();
    let o = short_run(&case, &tmp.path().join("o"), &["--model", "ll2"]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("body \"Mars\".a_au"), "{}", stderr(&o));
}

// ---------------------------------------------------------------------------------------
// Short runs (the spin integrator's first trial step once sampled the orbit past its end)

#[test]
fn short_runs_complete() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("o");
    let case = |n: &str| repo(&format!("validation/cases/{n}"));
    let runs: Vec<Vec<String>> = vec![
        vec![
            "run",
            s(&case("tsys.toml")),
            "--years",
            "10",
            "--output-years",
            "1",
        ],
        vec![
            "run",
            s(&case("kepler62_A.toml")),
            "--years",
            "2",
            "--output-years",
            "0.5",
        ],
        vec!["run", s(&case("kepler62_A.toml")), "--years", "-1000"],
        vec!["run", s(&case("kepler62_A.toml")), "--years", "2000"],
        vec!["run", s(&case("kepler62_A.toml")), "--years", "5000"],
        vec![
            "map",
            s(&case("kepler62_A_small.toml")),
            "--body",
            "f",
            "--years",
            "1000",
            "--periods",
            "0.5:2:3",
            "--obliquities",
            "10:20:2",
        ],
        vec![
            "map",
            s(&case("kepler62_A_small.toml")),
            "--body",
            "f",
            "--years",
            "2000",
            "--periods",
            "0.5:2:3",
            "--obliquities",
            "10:20:2",
        ],
    ]
    .into_iter()
    .map(|v| v.into_iter().map(String::from).collect())
    .collect();
    for r in runs {
        let mut args: Vec<&str> = r.iter().map(String::as_str).collect();
        args.extend(["--out", s(&out), "--quiet"]);
        let o = milank(&args);
        assert_eq!(code(&o), 0, "{args:?}: {}", stderr(&o));
    }
    // Obliquity exactly 90 deg, and a small explicit J2, over 1e4 / 1e3 yr.
    for (from, to, years) in [
        ("obliquity_deg = 15.0", "obliquity_deg = 90.0", "10000"),
        (
            "rot_period_days = 1.091",
            "rot_period_days = 1.091\nj2 = 1e-5",
            "1000",
        ),
    ] {
        let c = tmp.path().join("c.toml");
        std::fs::write(&c, kepler62_text().replace(from, to)).unwrap();
        let o = milank(&["run", s(&c), "--out", s(&out), "--quiet", "--years", years]);
        assert_eq!(code(&o), 0, "{to}: {}", stderr(&o));
    }
}

// ---------------------------------------------------------------------------------------
// Messages and exit codes

#[test]
fn misspelt_keys_name_the_fix() {
    let k = kepler62_text();
    let tmp = tempfile::tempdir().unwrap();
    let try_case = |text: &str| {
        let c = tmp.path().join("case.toml");
        std::fs::write(&c, text).unwrap();
        let o = short_run(&c, &tmp.path().join("o"), &[]);
        (code(&o), stderr(&o))
    };
    let (c, e) = try_case(&k.replace("obliquity_deg = 15.0", "obliquty_deg = 15.0"));
    assert_eq!(c, 2);
    assert!(
        e.contains("obliquty_deg") && e.contains("did you mean `obliquity_deg`"),
        "{e}"
    );
    let (c, e) = try_case(&k.replacen("a_au", "a_AU", 1));
    assert_eq!(c, 2);
    assert!(e.contains("a_AU") && e.contains("a_au"), "{e}");
    let (c, e) = try_case(&k.replace("[run]", "[Run]"));
    assert_eq!(c, 2);
    assert!(e.contains("did you mean `run`"), "{e}");
    // A TOML syntax error keeps the parser's line, column and caret.
    let (c, e) = try_case(&k.replace("[star]", "[star"));
    assert_eq!(c, 2);
    assert!(e.contains("line") && e.contains('^'), "{e}");
}

#[test]
fn unreadable_case_files_are_input_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("o");
    let o = short_run(&tmp.path().join("missing.toml"), &out, &[]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("no such case file"), "{}", stderr(&o));
    let bad = tmp.path().join("latin1.toml");
    std::fs::write(&bad, b"name = \"caf\xe9\"\n").unwrap();
    let o = short_run(&bad, &out, &[]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("UTF-8"), "{}", stderr(&o));
    let o = short_run(Path::new("/dev/zero"), &out, &[]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(!out.exists());
}

#[test]
fn negative_output_years_reach_the_validation() {
    let tmp = tempfile::tempdir().unwrap();
    let o = milank(&[
        "run",
        s(&repo("validation/cases/kepler62_A.toml")),
        "--out",
        s(&tmp.path().join("o")),
        "--years",
        "-1000",
        "--output-years",
        "-10",
    ]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--output-years") && stderr(&o).contains("> 0"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn spectrum_survives_truncated_tables_and_caps_its_lines() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("o");
    let o = milank(&[
        "run",
        s(&repo("validation/cases/kepler62_A.toml")),
        "--out",
        s(&out),
        "--quiet",
        "--years",
        "4000",
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    // 41 rows: at most 10 lines per series.
    let o = milank(&["spectrum", s(&out), "--body", "f", "--peaks", "1000"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.lines().filter(|l| l.starts_with("q+i*p,")).count() <= 10,
        "{text}"
    );
    assert!(stderr(&o).contains("--peaks"), "{}", stderr(&o));
    // A truncated last row: an input error naming the line, not a panic.
    let f = out.join("f.csv");
    let t = std::fs::read_to_string(&f).unwrap();
    std::fs::write(&f, &t[..t.len() - 40]).unwrap();
    let o = milank(&["spectrum", s(&out), "--body", "f"]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("line"), "{}", stderr(&o));
    let o = milank(&["spectrum", s(&out), "--body", "../f"]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
}

#[test]
fn a_missing_run_directory_is_an_input_error() {
    // Issue 23, item 14: `spectrum` on a directory that does not exist was exit 4 (an I/O
    // failure) with the OS's words; it is the user's argument, exit 2, naming the file.
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("no-such-run");
    for args in [
        vec!["spectrum", "--body", "f", s(&dir)],
        vec![
            "insolation",
            s(&dir),
            "--body",
            "f",
            "--out",
            s(&tmp.path().join("i")),
        ],
    ] {
        let o = milank(&args);
        assert_eq!(code(&o), 2, "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("no such run table"), "{}", stderr(&o));
    }
}

#[test]
fn oversized_inputs_and_requests_are_refused_with_their_bound() {
    // Issue 23, item 12: run tables, case files and journals were read whole with no size
    // limit; insolation took 1e9 values; `--threads 100000` spawned thousands of threads.
    // Each is refused at once (exit 2) with the bound of README.md "Resource bounds".
    let tmp = tempfile::tempdir().unwrap();
    let k62 = repo("validation/cases/kepler62_A.toml");
    let run_dir = tmp.path().join("run");
    let o = milank(&[
        "run",
        s(&k62),
        "--out",
        s(&run_dir),
        "--quiet",
        "--years",
        "30000",
        "--output-years",
        "100",
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    // 301 output times x 100000 latitudes = 3e7 values > 2e7.
    let o = within(
        10,
        &[
            "insolation",
            s(&run_dir),
            "--body",
            "f",
            "--out",
            s(&tmp.path().join("i")),
            "--latitudes",
            "-90:90:100000",
        ],
    );
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("20000000"), "{}", stderr(&o));
    // A run table of 1 GiB + 1 byte (sparse: no disk used), refused before it is read.
    let big = std::fs::OpenOptions::new()
        .write(true)
        .open(run_dir.join("f.csv"))
        .unwrap();
    big.set_len((1 << 30) + 1).unwrap();
    let o = within(10, &["spectrum", "--body", "f", s(&run_dir)]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("larger than 1 GiB"), "{}", stderr(&o));
    // A case file of 2 MiB.
    let case = tmp.path().join("big.toml");
    std::fs::write(&case, kepler62_text()).unwrap();
    let f = std::fs::OpenOptions::new().write(true).open(&case).unwrap();
    f.set_len(2 << 20).unwrap();
    let o = within(10, &["eigen", s(&case)]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("larger than 1 MiB"), "{}", stderr(&o));
    // Threads beyond 4 per core.
    let sw = tmp.path().join("sw.toml");
    std::fs::write(
        &sw,
        format!(
            "name = \"t\"\nbase = \"{}\"\nbody = \"f\"\nmodels = [\"rd4\"]\n\
             record = [\"obliquity\"]\n[[axis]]\nkey = \"body.f.spin.obliquity_deg\"\n\
             linear = {{ from = 0.0, to = 10.0, n = 2 }}\n",
            k62.display()
        ),
    )
    .unwrap();
    let o = within(
        10,
        &[
            "sweep",
            s(&sw),
            "--out",
            s(&tmp.path().join("sw")),
            "--threads",
            "100000",
        ],
    );
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--threads 100000: at most"),
        "{}",
        stderr(&o)
    );
    assert!(!tmp.path().join("sw").exists());
}

#[test]
fn closed_or_full_standard_output_does_not_panic() {
    let case = repo("validation/cases/kepler62_A.toml");
    // A closed pipe: quiet exit.
    let mut child = Command::new(bin())
        .args([
            "cassini",
            s(&case),
            "--body",
            "f",
            "--periods",
            "0.3:3:5000",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    // A full device: exit 4.
    if Path::new("/dev/full").exists() {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let o = Command::new(bin())
            .args(["eigen", s(&case)])
            .stdout(full)
            .output()
            .unwrap();
        assert_eq!(code(&o), 4, "{}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    }
}

#[test]
fn runs_too_large_for_memory_are_refused_before_they_start() {
    // 8 bodies every year for 4e7 yr: 14 GiB of rows, refused at once with the estimate.
    let tmp = tempfile::tempdir().unwrap();
    let o = milank(&[
        "run",
        s(&repo("validation/cases/solar_system.toml")),
        "--out",
        s(&tmp.path().join("o")),
        "--model",
        "ll2",
        "--years",
        "4e7",
        "--output-years",
        "1",
    ]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("GiB"), "{}", stderr(&o));
    assert!(!tmp.path().join("o").exists());
}

#[test]
fn runs_that_do_not_fit_a_memory_limit_are_refused_not_aborted() {
    // Issue 23, item 14: 8 bodies every year for 1e7 yr is 3.6 GiB of rows, under the 4 GiB
    // cap; under a 2.9 GB address-space limit the old code aborted (SIGABRT, exit 134) after
    // ~8 s of work. Now the rows are reserved before the run and the refusal is exit 2.
    let tmp = tempfile::tempdir().unwrap();
    let script = format!(
        "ulimit -v 3000000 && exec {} run {} --out {} --model ll2 --years 1e7 --output-years 1 --quiet",
        bin(),
        s(&repo("validation/cases/solar_system.toml")),
        s(&tmp.path().join("o"))
    );
    let o = Command::new("sh").args(["-c", &script]).output().unwrap();
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("cannot allocate"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    assert!(!tmp.path().join("o").exists());
}

#[test]
fn eigen_on_hundreds_of_bodies_is_quick() {
    // 300 bodies: the general eigen-solver's O(N^4) once took 27 s; the symmetric form is
    // O(N^3) (tests/laplace_lagrange.rs checks that both agree).
    let mut text = String::from("name = \"many\"\n[star]\nmass_msun = 1.0\n");
    for i in 0..300 {
        text.push_str(&format!(
            "[[body]]\nname = \"p{i}\"\nmass_mearth = 0.01\na_au = {}\ne = 0.001\ninc_deg = 0.5\nlonga_deg = {}\nvarpi_deg = {}\n",
            1.03f64.powi(i),
            (37 * i) % 360,
            (53 * i) % 360
        ));
    }
    text.push_str("[run]\nyears = 1000.0\noutput_years = 100.0\n");
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("many.toml");
    std::fs::write(&case, text).unwrap();
    let t0 = std::time::Instant::now();
    let o = milank(&["eigen", s(&case)]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 301);
    assert!(t0.elapsed().as_secs() < 20, "eigen took {:?}", t0.elapsed());
}

#[test]
fn systems_of_thousands_of_bodies_are_refused_at_once() {
    // Issue 23, item 14: `eigen` on 10,000 bodies took over 2 min and 3.2 GB (N^3); 5000
    // bodies (inline tables, under the 1 MiB case-file bound; 7 mutual Hill radii apart) are
    // now refused before any matrix is built. The old code was still computing after the deadline.
    let mut text = String::from("name = \"disc\"\nbody = [\n");
    for i in 0..5000 {
        text.push_str(&format!(
            "{{name=\"p{i}\",mass_mearth=1e-5,a_au={},e=0.001,inc_deg=0.5,longa_deg=0,varpi_deg=0}},\n",
            1.002f64.powi(i)
        ));
    }
    text.push_str("]\n[star]\nmass_msun = 1.0\n[run]\nyears = 1000.0\noutput_years = 100.0\n");
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("disc.toml");
    std::fs::write(&case, text).unwrap();
    let o = within(15, &["eigen", s(&case)]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("at most 2000"), "{}", stderr(&o));
}

#[test]
fn outputs_record_how_they_were_made() {
    // summary.json: version, commit, the case's SHA-256 and command line; derived quantities
    // the user did not give; a copy of the case beside the outputs.
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("o");
    let case = repo("validation/cases/kepler62_A.toml");
    let o = short_run(&case, &out, &[]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let p = &v["provenance"];
    assert_eq!(p["milank_version"], env!("CARGO_PKG_VERSION"));
    let sha = milank::io::provenance::sha256_hex(&std::fs::read(&case).unwrap());
    assert_eq!(p["case_sha256"], serde_json::json!(sha));
    assert!(p["command_line"]
        .as_array()
        .unwrap()
        .iter()
        .any(|a| a == "--years"));
    let f = &v["derived"]["spins"]["f"];
    // Hydrostatic J2 of f (seed paper Eq. 25 with the paper's constants): 6.9513e-4.
    assert!(
        (f["j2"].as_f64().unwrap() / 6.951305e-4 - 1.0).abs() < 1e-5,
        "{f}"
    );
    assert!(f["precession_constant_arcsec_yr"].as_f64().unwrap() > 0.0);
    assert_eq!(v["derived"]["tolerance"], serde_json::json!(1e-10));
    assert_eq!(
        std::fs::read(out.join("case.toml")).unwrap(),
        std::fs::read(&case).unwrap()
    );
    assert!(out.join(milank::io::MARKER).is_file());
}

#[test]
fn sigint_and_sigterm_remove_the_temporary_output() {
    for sig in ["-INT", "-TERM"] {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("out");
        let mut child = Command::new(bin())
            .args([
                "run",
                s(&repo("validation/cases/kepler62_A.toml")),
                "--out",
                s(&out),
                "--model",
                "nbody",
                "--years",
                "1e6",
                "--quiet",
            ])
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        // Wait for the temporary directory (the run has started), then signal.
        let t0 = std::time::Instant::now();
        let has_tmp = || {
            std::fs::read_dir(tmp.path())
                .unwrap()
                .any(|e| e.unwrap().file_name().to_string_lossy().contains(".tmp-"))
        };
        while !has_tmp() && t0.elapsed().as_secs() < 30 {
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        assert!(has_tmp(), "the run never started");
        let st = Command::new("kill")
            .args([sig, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(st.success());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(130), "{sig}");
        assert!(!has_tmp() && !out.exists(), "{sig}: temporaries left");
    }
}

// ---------------------------------------------------------------------------------------
// Wrong silent results (issue 23, items 4-8)

/// The value of column `col` in row `row` (0-based, after the header) of a CSV file.
fn csv_value(path: &Path, col: &str, row: usize) -> f64 {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|h| *h == col).unwrap();
    lines
        .nth(row)
        .unwrap()
        .split(',')
        .nth(i)
        .unwrap()
        .parse()
        .unwrap()
}

/// Issue 23, item 4: `insolation RUN_DIR` took the flux from the case file at its original
/// path (resolved against the working directory), so an edit of the case after the run, or a
/// `run --set`, silently changed it. The run directory is self-contained: the flux is the one
/// the run used (here set to 1000 W/m^2 by `--set`), whatever the case file says since.
#[test]
fn insolation_reads_the_flux_the_run_used_not_the_case_file() {
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("k62.toml");
    std::fs::write(&case, kepler62_text()).unwrap();
    let run = tmp.path().join("run");
    let o = short_run(&case, &run, &["--set", "body.f.flux_w_m2=1000"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    // The case is edited after the run (the flux halved) and the command runs elsewhere.
    let edited = kepler62_text().replace("flux_w_m2 = 573.18", "flux_w_m2 = 286.59");
    assert_ne!(edited, kepler62_text());
    std::fs::write(&case, edited).unwrap();
    let elsewhere = tmp.path().join("elsewhere");
    std::fs::create_dir(&elsewhere).unwrap();
    let out = tmp.path().join("ins");
    let o = Command::new(bin())
        .current_dir(&elsewhere)
        .args([
            "insolation",
            s(&run),
            "--body",
            "f",
            "--out",
            s(&out),
            "--quiet",
        ])
        .args(["--quantity", "annual", "--latitudes", "-90:90:7"])
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let flux = csv_value(&out.join("climate.csv"), "flux_w_m2", 0);
    // Row 0 is the initial orbit, where the flux is the one set: 1000 W/m^2 to rounding.
    assert!(
        (flux - 1000.0).abs() < 1e-9,
        "flux {flux}, not the run's 1000"
    );
    // The run records what was set on top of its case.
    let summary = std::fs::read_to_string(run.join("summary.json")).unwrap();
    assert!(summary.contains("body.f.flux_w_m2=1000"), "{summary}");
}

/// Issue 23, item 6: `insolation` accepted NaN and infinity for its numbers (an all-NaN
/// output, exit 0) and trusted the run table's values (e = 1.5, a < 0). Each is an input
/// error (exit 2) naming the flag, or the file, row and column.
#[test]
fn insolation_refuses_non_finite_arguments_and_impossible_rows() {
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("k62.toml");
    std::fs::write(&case, kepler62_text()).unwrap();
    let run = tmp.path().join("run");
    let o = short_run(&case, &run, &[]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let out = tmp.path().join("ins");
    let ins = |dir: &Path, extra: &[&str]| {
        let mut args = vec![
            "insolation",
            s(dir),
            "--body",
            "f",
            "--out",
            s(&out),
            "--quiet",
        ];
        args.extend_from_slice(extra);
        milank(&args)
    };
    for (extra, flag) in [
        (
            &["--quantity", "daily", "--solar-longitude", "NaN"][..],
            "--solar-longitude",
        ),
        (
            &["--quantity", "daily", "--solar-longitude", "inf"][..],
            "--solar-longitude",
        ),
        (&["--quantity", "daily", "--day", "nan"][..], "--day"),
        (
            &["--quantity", "summer_energy", "--threshold", "NaN"][..],
            "--threshold",
        ),
        (
            &["--quantity", "summer_energy", "--threshold", "-5"][..],
            "--threshold",
        ),
    ] {
        let o = ins(&run, extra);
        assert_eq!(code(&o), 2, "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(flag), "{extra:?}: {}", stderr(&o));
        assert!(!out.exists(), "{extra:?} wrote an output");
    }
    // A damaged table: row 3's e and then its a made impossible.
    let table = std::fs::read_to_string(run.join("f.csv")).unwrap();
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    for (col, value) in [("e", "1.5"), ("a_au", "-1"), ("obliquity_deg", "inf")] {
        let i = header.iter().position(|h| *h == col).unwrap();
        let mut lines: Vec<String> = table.lines().map(String::from).collect();
        let mut fields: Vec<String> = lines[3].split(',').map(String::from).collect();
        fields[i] = value.into();
        lines[3] = fields.join(",");
        let bad = tmp.path().join(format!("bad_{col}"));
        std::fs::create_dir(&bad).unwrap();
        for f in ["summary.json", ".milank-output"] {
            std::fs::copy(run.join(f), bad.join(f)).unwrap();
        }
        std::fs::write(bad.join("f.csv"), lines.join("\n") + "\n").unwrap();
        let o = ins(&bad, &[]);
        assert_eq!(code(&o), 2, "{col}={value}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains("f.csv") && e.contains("row 3") && e.contains(col),
            "{e}"
        );
        assert!(!out.exists());
    }
}

/// Issue 23, item 10: the header-only table that an N-body run stopped during its backward
/// padding writes made `insolation` divide by zero (panic, exit 101). It is an input error
/// that says why the table is empty.
#[test]
fn insolation_on_a_table_without_rows_is_an_input_error() {
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("k62.toml");
    std::fs::write(&case, kepler62_text()).unwrap();
    let run = tmp.path().join("run");
    let o = short_run(&case, &run, &[]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let table = std::fs::read_to_string(run.join("f.csv")).unwrap();
    std::fs::write(
        run.join("f.csv"),
        table.lines().next().unwrap().to_string() + "\n",
    )
    .unwrap();
    let out = tmp.path().join("ins");
    let o = milank(&[
        "insolation",
        s(&run),
        "--body",
        "f",
        "--out",
        s(&out),
        "--quiet",
    ]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("no rows"), "{}", stderr(&o));
    assert!(!out.exists());
}

/// Runs `args` with a deadline: a command that has not finished in `limit_s` is killed and
/// the test fails (the old code spun for ever on some of these inputs).
fn within(limit_s: u64, args: &[&str]) -> Output {
    use std::process::Stdio;
    let mut child = Command::new(bin())
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed().as_secs() > limit_s {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{args:?} still running after {limit_s} s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// Issue 23, items 8 and 9: `map` and `cassini` skipped the break-up check that `run`
/// applies, and `rot_period_days = 1e12` never finished (1e9 d gave a precession constant of
/// 1.4e8 "/yr silently). One check of a rotation period (break-up, and the gyroscopic limit
/// alpha / nu <= 1e-2 of DISTROT's averaging) refuses each, in every command, at once.
#[test]
fn every_command_checks_a_rotation_period_the_same_way() {
    let tmp = tempfile::tempdir().unwrap();
    let case = repo("validation/cases/kepler62_A.toml");
    let slow_case = tmp.path().join("slow.toml");
    let slow = kepler62_text().replace("rot_period_days = 1.091", "rot_period_days = 1e12");
    std::fs::write(&slow_case, slow).unwrap();
    let out = tmp.path().join("o");
    let o = within(
        60,
        &[
            "run",
            s(&slow_case),
            "--out",
            s(&out),
            "--quiet",
            "--years",
            "1e4",
        ],
    );
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("rot_period_days") && stderr(&o).contains("too slow"));
    for (periods, why) in [("1e-4:1:3", "break-up"), ("1:1e12:3", "too slow")] {
        let c = within(
            60,
            &["cassini", s(&case), "--body", "f", "--periods", periods],
        );
        assert_eq!(code(&c), 2, "cassini {periods}: {}", stderr(&c));
        assert!(stderr(&c).contains("--periods") && stderr(&c).contains(why));
        let m = within(
            60,
            &[
                "map",
                s(&case),
                "--body",
                "f",
                "--out",
                s(&out),
                "--quiet",
                "--periods",
                periods,
            ]
            .iter()
            .chain(&["--obliquities", "0:40:3", "--years", "1e4"])
            .copied()
            .collect::<Vec<_>>(),
        );
        assert_eq!(code(&m), 2, "map {periods}: {}", stderr(&m));
        assert!(stderr(&m).contains("--periods") && stderr(&m).contains(why));
        assert!(!out.exists());
    }
}

/// Issue 23, item 7: bodies whose names differ only in case (`b`, `B`) were accepted, though
/// their files `b.csv` and `B.csv` are one file on case-insensitive file systems.
#[test]
fn body_names_differing_only_in_case_are_refused() {
    let k = kepler62_text();
    let i = k.find("name = \"c\"").unwrap();
    let twin = format!("{}name = \"B\"{}", &k[..i], &k[i + "name = \"c\"".len()..]);
    refused(&twin, &["\"b\" and \"B\" differ only in case"]);
}

// ---------------------------------------------------------------------------------------
// Messages (issue 23, item 13)

/// Issue 23, item 13: a bad `--set` value was blamed on the case file, and numbers were
/// printed as 300-digit decimals. The error names the `--set` as typed, and numbers as
/// milank writes them (shortest round trip, with an exponent).
#[test]
fn set_errors_name_the_set_and_numbers_are_short() {
    let tmp = tempfile::tempdir().unwrap();
    let case = repo("validation/cases/kepler62_A.toml");
    let out = tmp.path().join("o");
    let o = milank(&[
        "run",
        s(&case),
        "--out",
        s(&out),
        "--quiet",
        "--set",
        "body.f.spin.obliquity_deg=500",
    ]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("--set body.f.spin.obliquity_deg=500"), "{e}");
    assert!(
        !e.contains("kepler62_A.toml"),
        "blamed on the case file: {e}"
    );
    let o = milank(&[
        "run",
        s(&case),
        "--out",
        s(&out),
        "--quiet",
        "--set",
        "body.f.a_au=1e300",
    ]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("1e300"), "{e}");
    assert!(!e.contains("0000000000"), "a long decimal: {e}");
}
