//! The comparison harness (`milank compare`), through the binary: exit codes, report files,
//! figures, and the physics of two cases.
//!
//! - Kepler-62 A with e and sin(i/2) scaled by 0.1 (`kepler62_A_small.toml`), 30 kyr: the
//!   fast modes g1, s1 (b) and s2 (c) are resolved; LL2, RD4 and N-body agree within 1% in
//!   every identified mode except s2, where planet c's near 3:2 commensurability with d
//!   (period ratio 1.468) shifts the N-body node rate by ~3% (documented in the case file,
//!   with its own tolerance). The slow modes (|g| T < 2 periods) are "not identifiable".
//! - TSYS with planet 2 at i = 35 deg (`tsys_i35.toml`), 120 kyr: the secular theory breaks
//!   down and the comparison must fail with exit status 6 naming the tolerance.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use milank::case::RunOverrides;

struct Outcome {
    code: Option<i32>,
    stderr: String,
    dir: PathBuf,
}

fn run_compare(case: &str, years: &str, output_years: &str, tag: &str) -> Outcome {
    // Under target/ (cargo's scratch directory for integration tests): replaced on each
    // run, kept for a look at the report after a failure.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("compare-{tag}"));
    let out = Command::new(env!("CARGO_BIN_EXE_milank"))
        .args(["compare"])
        .arg(common::repo(&format!("validation/cases/{case}")))
        .arg("--out")
        .arg(&dir)
        .args(["--years", years, "--output-years", output_years, "--quiet"])
        .output()
        .expect("run milank");
    Outcome {
        code: out.status.code(),
        stderr: String::from_utf8_lossy(&out.stderr).to_string(),
        dir,
    }
}

fn small() -> &'static Outcome {
    static S: OnceLock<Outcome> = OnceLock::new();
    S.get_or_init(|| run_compare("kepler62_A_small.toml", "30000", "50", "small"))
}

fn read(dir: &Path, f: &str) -> String {
    std::fs::read_to_string(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"))
}

/// frequencies.csv as (header, rows of fields); handles the quoted note column.
fn csv(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let h = r.headers().unwrap().iter().map(|s| s.to_string()).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(|s| s.to_string()).collect())
        .collect();
    (h, rows)
}

fn col(h: &[String], name: &str) -> usize {
    h.iter()
        .position(|x| x == name)
        .unwrap_or_else(|| panic!("no column {name} in {h:?}"))
}

fn num(s: &str) -> Option<f64> {
    if s.is_empty() {
        None
    } else {
        Some(s.parse().unwrap())
    }
}

#[test]
fn small_e_i_kepler62_agrees_within_one_percent() {
    let o = small();
    assert_eq!(o.code, Some(0), "stderr: {}", o.stderr);
    let case = milank::case::Case::from_file(
        &common::repo("validation/cases/kepler62_A_small.toml"),
        &RunOverrides::default(),
    )
    .unwrap();
    let tol = case.compare.clone().expect("[compare]");
    assert_eq!(tol.frequency_rel_tol, 0.01);
    let (h, rows) = csv(&read(&o.dir, "frequencies.csv"));
    let (im, ik) = (col(&h, "mode"), col(&h, "kind"));
    let (ir, inb) = (col(&h, "rd4_arcsec_yr"), col(&h, "nbody_arcsec_yr"));
    let il = col(&h, "ll2_arcsec_yr");
    let mut identified = Vec::new();
    for r in &rows {
        let label = format!("{}{}", r[ik], r[im]);
        let (Some(rd4), Some(nb)) = (num(&r[ir]), num(&r[inb])) else {
            continue;
        };
        let ll2: f64 = r[il].parse().unwrap();
        let limit = tol
            .mode_frequency_rel_tol
            .iter()
            .find(|(k, _)| *k == label)
            .map_or(0.01, |(_, x)| *x);
        for (what, d) in [
            ("rd4 vs ll2", (rd4 - ll2) / ll2.abs()),
            ("nbody vs ll2", (nb - ll2) / ll2.abs()),
            ("rd4 vs nbody", (rd4 - nb) / nb.abs()),
        ] {
            assert!(d.abs() <= limit, "{label} {what}: {d} > {limit}");
        }
        identified.push(label);
    }
    // The fast b-dominated modes are resolved and within the 1% of the case; only c's g2
    // and s2 and d's g3 (1.1% at the case's full 330 kyr) have their own (documented)
    // tolerances.
    for m in ["g1", "s1", "s2"] {
        assert!(
            identified.iter().any(|x| x == m),
            "{m} not identified: {identified:?}"
        );
    }
    assert!(tol
        .mode_frequency_rel_tol
        .iter()
        .all(|(k, _)| k == "s2" || k == "g2" || k == "g3"));
    let report: serde_json::Value = serde_json::from_str(&read(&o.dir, "report.json")).unwrap();
    assert_eq!(report["passed"], serde_json::json!(true));
    // f's obliquity under the three models. Bounds from the physics of this case: the
    // forcing (f's inclination modes) agrees to the case's 1% in frequency and to O(e^2, i^2)
    // ~ 1% in amplitude at e, i / 10; f's obliquity oscillates at ~22"/yr (N-body's line,
    // checked below), half a cycle in 30 kyr. A 1% amplitude error moves the swing A by at
    // most 0.01 A; a 1% frequency error accumulates a phase of at most 2 pi 0.01 (f T) =
    // 0.031 rad, i.e. (A/2) 0.031 in obliquity. So |amplitude - N-body's| <= 0.02 A and
    // every |obliquity - N-body's| <= 0.01 A + (A/2) 0.031 ~ 0.026 A (measured: amplitudes
    // within 0.1% of A, max differences 4.4e-5 and 7.2e-5 deg = 0.2-0.3% of A).
    let (h, rows) = csv(&read(&o.dir, "obliquity.csv"));
    let (ia, imax, imodel) = (
        col(&h, "obliquity_amplitude_deg"),
        col(&h, "max_diff_vs_nbody_deg"),
        col(&h, "model"),
    );
    let amps: Vec<f64> = rows.iter().map(|r| r[ia].parse().unwrap()).collect();
    assert_eq!(amps.len(), 3);
    let a_nb = amps[2];
    assert_eq!(rows[2][imodel], "nbody");
    assert!(a_nb > 0.02, "f's swing {a_nb} deg is non-trivial");
    let f_obl: f64 = rows[2][col(&h, "obliquity_freq_arcsec_yr")]
        .parse()
        .unwrap();
    let cycles = f_obl.abs() * 30_000.0 / 1.296e6;
    assert!(
        (0.3..0.7).contains(&cycles),
        "{cycles} cycles of f's obliquity"
    );
    let phase = std::f64::consts::TAU * 0.01 * cycles;
    for r in &rows[..2] {
        let a: f64 = r[ia].parse().unwrap();
        let dmax: f64 = r[imax].parse().unwrap();
        assert!(
            (a - a_nb).abs() <= 0.02 * a_nb,
            "{}: amplitude {a} vs {a_nb}",
            r[imodel]
        );
        assert!(
            dmax <= 0.01 * a_nb + 0.5 * a_nb * phase,
            "{}: max |d obliquity| {dmax} deg",
            r[imodel]
        );
    }
}

#[test]
fn unresolved_modes_are_reported_not_identifiable() {
    let o = small();
    let (h, rows) = csv(&read(&o.dir, "frequencies.csv"));
    let (im, ik, inote) = (col(&h, "mode"), col(&h, "kind"), col(&h, "note"));
    let (ir, inb) = (col(&h, "rd4_arcsec_yr"), col(&h, "nbody_arcsec_yr"));
    let row = |label: &str| {
        rows.iter()
            .find(|r| format!("{}{}", r[ik], r[im]) == label)
            .unwrap_or_else(|| panic!("no row {label}"))
    };
    // g5 ~ 17 arcsec/yr: 0.39 periods in 30 kyr.
    let g5 = row("g5");
    assert!(g5[ir].is_empty() && g5[inb].is_empty(), "{g5:?}");
    assert!(g5[inote].contains("not identifiable") && g5[inote].contains("too short"));
    // s3: the zero-frequency invariable-plane mode.
    let s3 = row("s3");
    assert!(s3[ir].is_empty() && s3[inb].is_empty());
    assert!(s3[inote].contains("zero-frequency"));
    // Every row without both values says why.
    for r in &rows {
        if r[ir].is_empty() || r[inb].is_empty() {
            assert!(r[inote].contains("not identifiable"), "{r:?}");
        }
    }
    let report: serde_json::Value = serde_json::from_str(&read(&o.dir, "report.json")).unwrap();
    let g5j = report["frequencies"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["mode"] == "g5")
        .unwrap();
    assert_eq!(g5j["identified"], serde_json::json!(false));
    assert!(g5j["nbody_arcsec_yr"].is_null());
    // A comparison that could not be made is reported as not checked, never as passed: g5's
    // three frequency checks are there, with the reason, and counted apart.
    let g5_checks: Vec<&serde_json::Value> = report["checks"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["what"].as_str().unwrap().starts_with("g5:"))
        .collect();
    assert_eq!(g5_checks.len(), 3, "{g5_checks:?}");
    for c in &g5_checks {
        assert_eq!(c["status"], "not checked");
        assert_eq!(c["checked"], false);
        assert!(c["note"].as_str().unwrap().contains("too short"), "{c}");
    }
    let n = |k: &str| report[k].as_u64().unwrap();
    assert_eq!(
        (n("checks_passed") + n("checks_failed") + n("checks_not_checked")) as usize,
        report["checks"].as_array().unwrap().len()
    );
    assert!(n("checks_not_checked") >= 3);
    let md = read(&o.dir, "report.md");
    assert!(
        md.contains(&format!("{} not checked", n("checks_not_checked"))),
        "{md}"
    );
}

/// A case may require modes: g1 (b's, 660"/yr) is resolved; one the run cannot resolve (s5, f's nodal mode at -22"/yr, 0.5
/// periods in 30 kyr) fails the comparison (exit 6) by name.
#[test]
fn a_required_mode_that_is_not_identified_fails() {
    let text = std::fs::read_to_string(common::repo("validation/cases/kepler62_A_small.toml"))
        .unwrap()
        .replace(
            "[compare]\n",
            "[compare]\nrequire_modes = [\"g1\", \"s5\"]\n",
        );
    assert!(
        text.contains("require_modes"),
        "the case has a [compare] table"
    );
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("compare-require");
    std::fs::create_dir_all(&dir).unwrap();
    let case = dir.join("kepler62_A_small_require.toml");
    std::fs::write(
        &case,
        text.replace(
            "../../data/",
            &format!("{}/", common::repo("data").display()),
        ),
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_milank"))
        .args(["compare", case.to_str().unwrap(), "--out"])
        .arg(dir.join("out"))
        .args([
            "--years",
            "30000",
            "--output-years",
            "50",
            "--quiet",
            "--force",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(6), "{err}");
    assert!(err.contains("require_modes") && err.contains("s5"), "{err}");
    assert!(
        !err.contains("g1: models"),
        "g1 (b's mode, 660\"/yr) is identified: {err}"
    );
}

/// Checks that `text` is well-formed XML as the SVG writer produces it (elements, attributes
/// in quotes, text, an optional `<?xml ...?>` prolog): every tag closed in order.
fn well_formed(text: &str) -> Result<usize, String> {
    let mut stack: Vec<String> = Vec::new();
    let mut rest = text.trim();
    let mut elements = 0;
    if rest.starts_with("<?xml") {
        let e = rest.find("?>").ok_or("unterminated prolog")?;
        rest = &rest[e + 2..];
    }
    while let Some(lt) = rest.find('<') {
        let after = &rest[lt + 1..];
        // Attribute values may contain '>' only inside quotes: scan for the closing '>'.
        let mut in_q: Option<char> = None;
        let mut end = None;
        for (i, c) in after.char_indices() {
            match (in_q, c) {
                (Some(q), c) if c == q => in_q = None,
                (None, '"') | (None, '\'') => in_q = Some(c),
                (None, '>') => {
                    end = Some(i);
                    break;
                }
                _ => {}
            }
        }
        let end = end.ok_or("unterminated tag")?;
        let tag = &after[..end];
        if let Some(name) = tag.strip_prefix('/') {
            let open = stack.pop().ok_or(format!("close </{name}> without open"))?;
            if open != name.trim() {
                return Err(format!("</{name}> closes <{open}>"));
            }
        } else if !tag.starts_with('!') {
            elements += 1;
            if !tag.ends_with('/') {
                let name = tag.split_whitespace().next().ok_or("empty tag")?;
                stack.push(name.to_string());
            }
        }
        rest = &after[end + 1..];
    }
    if stack.is_empty() {
        Ok(elements)
    } else {
        Err(format!("unclosed {stack:?}"))
    }
}

#[test]
fn report_files_headers_and_figures() {
    let o = small();
    let d = &o.dir;
    let freq = read(d, "frequencies.csv");
    assert!(
        freq.starts_with(milank_report::compare::FREQUENCIES_HEADER),
        "{freq}"
    );
    assert!(freq.lines().next().unwrap().ends_with(",note"));
    // 5 bodies: g1..g5, s1..s5.
    assert_eq!(freq.lines().count(), 1 + 10);
    let obl = read(d, "obliquity.csv");
    assert_eq!(
        obl.lines().next().unwrap(),
        milank_report::compare::OBLIQUITY_HEADER
    );
    assert_eq!(obl.lines().count(), 1 + 3);
    let md = read(d, "report.md");
    for s in [
        "# Comparison",
        "## Secular frequencies",
        "## Obliquity",
        "## Checks",
        "f_spectra.svg",
    ] {
        assert!(md.contains(s), "report.md lacks {s}");
    }
    let report: serde_json::Value = serde_json::from_str(&read(d, "report.json")).unwrap();
    assert_eq!(report["milank_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(report["runs"].as_array().unwrap().len(), 3);
    assert_eq!(report["bodies"].as_array().unwrap().len(), 5);
    let figs = report["figures"].as_array().unwrap();
    // Obliquity (1 panel), orbit (e and i), spectra (q + i p and zeta + i xi): 3 models each.
    let want = [
        ("f_obliquity.svg", 3),
        ("f_orbit.svg", 6),
        ("f_spectra.svg", 6),
    ];
    assert_eq!(figs.len(), want.len());
    for (file, n) in want {
        let fig = figs.iter().find(|f| f["file"] == file).unwrap();
        assert_eq!(fig["series"].as_array().unwrap().len(), n, "{file}");
        let svg = read(d, file);
        let elements = well_formed(&svg).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(elements > 50, "{file}: {elements} elements");
        // One legend entry per series: the legend texts.
        let texts: Vec<&str> = svg
            .split("<text")
            .skip(1)
            .filter_map(|t| Some(t.split_once('>')?.1.split("</text>").next()?.trim()))
            .collect();
        // One legend per figure (in the title bar).
        for label in ["N-body", "RD4", "LL2"] {
            let count = texts.iter().filter(|t| **t == label).count();
            assert_eq!(count, 1, "{file}: legend {label} x{count}");
        }
        // Solid curves are one polyline (or one band, for a curve that zig-zags through its
        // pixel columns) each in the model's colour, plus the legend sample: N-body black,
        // RD4 blue, one per panel (axes and grid are grey).
        let panels = n / 3;
        for color in ["#000000", "#1F5AC8"] {
            let stroked = |tag: &str| {
                svg.split(tag)
                    .skip(1)
                    .filter(|p| {
                        let element = p.split('>').next().unwrap_or("");
                        element.contains(&format!("stroke=\"{color}\""))
                    })
                    .count()
            };
            let c = stroked("<polyline") + stroked("<path d=\"M");
            assert_eq!(c, panels + 1, "{file}: {color} polylines");
        }
        // The dashed LL2 curve: many short polylines in orange.
        assert!(svg.matches("stroke=\"#F08200\"").count() > panels, "{file}");
    }
    assert!(read(d, "f_spectra.svg").contains(">−s₅</text>"));
    // A PNG beside every SVG, twice the SVG's size, with text in the title strip.
    for (file, _) in want {
        let png = std::fs::read(d.join(file.replace(".svg", ".png"))).unwrap();
        let mut r = png::Decoder::new(png.as_slice()).read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size()];
        let info = r.next_frame(&mut buf).unwrap();
        let svg = read(d, file);
        let width: u32 = svg
            .split("width=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(info.width, 2 * width, "{file}");
        let ch = info.color_type.samples();
        let dark = (0..40 * info.width as usize)
            .filter(|i| buf[ch * i..ch * i + 3].iter().all(|c| *c < 100))
            .count();
        assert!(dark > 300, "{file}: {dark} dark pixels in the title strip");
    }
}

/// Attribute `name` of an SVG element's text.
fn attr(el: &str, name: &str) -> f64 {
    let k = format!(" {name}=\"");
    let i = el.find(&k).unwrap_or_else(|| panic!("{name} in {el}")) + k.len();
    el[i..].split('"').next().unwrap().parse().unwrap()
}

/// The labels of the spectra's vertical lines (eigenfrequencies -s_i and the precession
/// rates R(ε min), R(ε max), which lie within a few arcsec/yr of -s5 here) never overlap:
/// their boxes, read from the SVG, are pairwise disjoint and each holds its text, measured
/// with the bundled font's advances.
#[test]
fn spectrum_labels_do_not_overlap() {
    let svg = read(&small().dir, "f_spectra.svg");
    let boxes: Vec<(f64, f64, f64, f64)> = svg
        .split("<rect")
        .skip(1)
        .map(|r| r.split("/>").next().unwrap())
        .filter(|r| r.contains("class=\"vlabel-box\""))
        .map(|r| {
            (
                attr(r, "x"),
                attr(r, "y"),
                attr(r, "width"),
                attr(r, "height"),
            )
        })
        .collect();
    let labels: Vec<(f64, f64, String)> = svg
        .split("<text")
        .skip(1)
        .filter(|t| t.contains("class=\"vlabel\""))
        .map(|t| {
            let (head, rest) = t.split_once('>').unwrap();
            let text = rest.split("</text>").next().unwrap().to_string();
            (attr(head, "x"), attr(head, "y"), text)
        })
        .collect();
    // Two panels, each with the labels of -s4, -s5, R(ε max), R(ε min).
    assert_eq!(labels.len(), 8, "{labels:?}");
    assert_eq!(boxes.len(), labels.len());
    for want in ["−s₅", "R(ε max)", "R(ε min)"] {
        assert_eq!(labels.iter().filter(|l| l.2 == want).count(), 2, "{want}");
    }
    for (i, a) in boxes.iter().enumerate() {
        let (x, y, text) = &labels[i];
        let w = milank_report::font::text_width_px(text, milank_report::panels::VLABEL_PX);
        assert!(*x >= a.0 && x + w <= a.0 + a.2 + 1e-6, "{text}: {a:?}");
        assert!(*y > a.1 && *y < a.1 + a.3, "{text} baseline in its box");
        for b in &boxes[..i] {
            let apart =
                a.0 + a.2 <= b.0 || b.0 + b.2 <= a.0 || a.1 + a.3 <= b.1 || b.1 + b.3 <= a.1;
            assert!(apart, "{a:?} and {b:?} overlap");
        }
    }
}

#[test]
fn well_formed_rejects_broken_xml() {
    assert!(well_formed("<svg><g></svg>").is_err());
    assert!(well_formed("<svg><text x=\"1\">a</text></svg>").is_ok());
    assert!(well_formed("<svg>").is_err());
}

#[test]
fn tsys_at_35_degrees_fails_its_tolerance() {
    let o = run_compare("tsys_i35.toml", "120000", "100", "tsys");
    assert_eq!(o.code, Some(6), "stderr: {}", o.stderr);
    assert!(
        o.stderr.contains("comparison outside its tolerance"),
        "{}",
        o.stderr
    );
    // The report is written and names the failed tolerance(s).
    let report: serde_json::Value = serde_json::from_str(&read(&o.dir, "report.json")).unwrap();
    assert_eq!(report["passed"], serde_json::json!(false));
    let failures = report["failures"].as_array().unwrap();
    assert!(!failures.is_empty());
    for f in failures {
        let name = f.as_str().unwrap().split(':').next().unwrap().to_string();
        assert!(
            o.stderr.contains(&name),
            "stderr does not name {name}: {}",
            o.stderr
        );
    }
    // LL2 (2nd order in sin(i/2)) misses N-body's obliquity amplitude by several degrees.
    assert!(
        o.stderr.contains("obliquity_amplitude_tol_deg"),
        "{}",
        o.stderr
    );
    // Which checks fail, and by how much. Planet 2 at i = 35 deg (sin(i/2) = 0.30): the
    // 4th-order terms, relative size ~ sin^2(i/2) times coefficients of a few, move its modes
    // g2 and s2 by well over the 5% limit (measured: RD4 vs LL2 33% and 17%), while RD4,
    // which has them, stays nearer N-body in obliquity than LL2 does.
    let checks = report["checks"].as_array().unwrap();
    let value = |what: &str| {
        checks
            .iter()
            .find(|c| c["what"].as_str().unwrap() == what)
            .and_then(|c| c["value"].as_f64())
            .unwrap_or_else(|| panic!("no checked {what}"))
    };
    assert!(value("g2: |RD4 - LL2|/|LL2|") > 0.15);
    assert!(value("s2: |RD4 - LL2|/|LL2|") > 0.10);
    let amp_ll2 = value("planet2: |obliquity amplitude LL2 - N-body| (deg)");
    let amp_rd4 = value("planet2: |obliquity amplitude RD4 - N-body| (deg)");
    assert!(amp_ll2 > 5.0, "LL2 off by {amp_ll2} deg");
    assert!(amp_rd4 < amp_ll2, "RD4 {amp_rd4} vs LL2 {amp_ll2}");
    let md = read(&o.dir, "report.md");
    assert!(md.contains("**FAIL**") && md.contains("## Exceeded tolerances"));
}

#[test]
fn compare_rejects_unknown_compare_key() {
    let dir = tempfile::tempdir().unwrap();
    let src = std::fs::read_to_string(common::repo("validation/cases/tsys_i35.toml")).unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        src.replace("max_drift_deg = 360.0", "max_drift = 360.0"),
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_milank"))
        .arg("compare")
        .arg(&bad)
        .arg("--out")
        .arg(dir.path().join("o"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("compare.max_drift") && e.contains("unknown key"),
        "{e}"
    );
}

#[test]
#[ignore = "validation suite: ~10 min (4.2e8 N-body steps)"]
fn kepler62_gr_all_nbody_matches_rebound_within_half_a_percent() {
    // The bar: on Kepler-62 A (nominal e and i, GR on every planet, mean anomalies 0,
    // Jacobi elements, 330 kyr) the N-body column lands within 0.5% of an independent REBOUND
    // WHFast + reboundx gr_potential run (data/peers/rebound_kepler62_A_gr_all_freqs.json,
    // validation/peers/rebound_kepler62_freqs.py) for the e- and f-dominated modes g4, g5, s4,
    // s5 (milank's numbering; the paper's s4/s5 labels are swapped). Measured: -0.006%,
    // -0.01%, +0.03%, +0.07%. The report also states the secular offsets (N-body vs LL2
    // +2.2 to +7.1%; RD4 vs N-body within 1.6%).
    let case = milank::case::Case::from_file(
        &common::repo("validation/cases/kepler62_A_gr_all.toml"),
        &Default::default(),
    )
    .unwrap();
    let cmp = case.compare(&mut |_| {}).unwrap();
    for label in ["g4", "g5", "s4", "s5"] {
        let row = cmp.modes.iter().find(|m| m.label() == label).unwrap();
        let d = row
            .nbody_vs_rebound_rel_diff()
            .unwrap_or_else(|| panic!("{label}: {row:?}"));
        eprintln!(
            "{label}: N-body {:?} vs REBOUND {:?}: {d:+.2e}",
            row.nbody_arcsec_yr, row.rebound_arcsec_yr
        );
        assert!(d.abs() < 5e-3, "{label}: {d}");
        let off = row.nbody_rel_diff().unwrap();
        assert!(
            (0.01..0.15).contains(&off.abs()),
            "{label}: N-body vs LL2 {off}"
        );
    }
}

/// `[compare.ll2]` replaces the obliquity limits for LL2 alone: the small-e,i Kepler-62 case
/// with LL2's amplitude limit set to 1e-9 deg fails on that check only (exit 6), RD4 keeps
/// the case's limit, and the report lists both models' limits.
#[test]
fn per_model_obliquity_tolerance() {
    let src = common::repo("validation/cases/kepler62_A_small.toml");
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("k62_small_ll2_tol.toml");
    let text = std::fs::read_to_string(&src).unwrap()
        + "\n[compare.ll2]\nobliquity_amplitude_tol_deg = 1e-9\n";
    std::fs::write(&case, text).unwrap();
    let dir = tmp.path().join("out");
    let out = Command::new(env!("CARGO_BIN_EXE_milank"))
        .arg("compare")
        .arg(&case)
        .arg("--out")
        .arg(&dir)
        .args(["--years", "30000", "--output-years", "50", "--quiet"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(6), "{stderr}");
    let report: serde_json::Value = serde_json::from_str(&read(&dir, "report.json")).unwrap();
    let tol = &report["tolerances"];
    assert_eq!(
        tol["ll2"]["obliquity_amplitude_tol_deg"],
        serde_json::json!(1e-9)
    );
    assert_eq!(
        tol["rd4"]["obliquity_amplitude_tol_deg"],
        tol["obliquity_amplitude_tol_deg"]
    );
    let failures: Vec<String> = report["failures"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap().to_string())
        .collect();
    assert!(!failures.is_empty());
    assert!(
        failures
            .iter()
            .all(|f| f.starts_with("obliquity_amplitude_tol_deg") && f.contains("LL2")),
        "{failures:?}"
    );
}

/// Issue 21, item 3: `compare` at the shipped case's nominal elements (Kepler-62 A, e and i
/// as published, not scaled down) passes RD4 against N-body, and fails when RD4 is made
/// wrong through the library: a J2 10% high on f (its precession constant, seed paper
/// Eq. 25, 10% high), GR dropped on b (its perihelion advance is most of g1), and the
/// fourth-order terms dropped (the LL2 run standing in for RD4). One N-body run serves all
/// four analyses; 1.5e5 yr resolves 2.7 periods of f's obliquity line (23"/yr).
#[test]
fn nominal_kepler62_catches_injected_model_errors() {
    use milank::analysis::compare::{analyse, Comparison, Tolerances};
    use milank::case::Case;
    use milank::orbit::ll2::LaplaceLagrange;
    use milank::simulate::{self, Model};
    let ov = RunOverrides {
        years: Some(1.5e5),
        output_years: Some(100.0),
        ..Default::default()
    };
    let case = Case::from_file(&common::repo("validation/cases/kepler62_A.toml"), &ov).unwrap();
    let sys = case.prepare().unwrap();
    let run = |sys: &milank::system::System, m: Model| {
        simulate::run(sys, &case.run.with_model(m)).unwrap()
    };
    let nbody = run(&sys, Model::Nbody);
    let ll2 = run(&sys, Model::Ll2);
    let ll = LaplaceLagrange::from_system(&sys).unwrap();
    // The default tolerances (5% in frequency, 50% in amplitude with N-body's resolution as
    // the floor, 360 deg of drift),
    // but g1 held to 1%: GR on b adds 30.76"/yr to the diagonal of A (the case file's
    // comment), 4.7% of g1 = 659"/yr, inside the default 5%; 1% is 5x RD4's measured error
    // on g1 (1.8e-3 against N-body).
    let tol = Tolerances {
        mode_frequency_rel_tol: vec![("g1".into(), 0.01)],
        ..Tolerances::default()
    };
    let compare = |rd4: milank::simulate::RunResult| -> Comparison {
        analyse(
            &ll,
            vec![ll2.clone(), rd4, nbody.clone()],
            tol.clone(),
            None,
        )
        .unwrap()
    };
    // The checks of RD4 against N-body, and which of them failed.
    let rd4_checks = |c: &Comparison| -> (usize, Vec<String>) {
        let mine: Vec<_> = c
            .checks
            .iter()
            .filter(|k| k.what.contains("RD4") && k.what.contains("N-body"))
            .collect();
        let made = mine.iter().filter(|k| k.value.is_some()).count();
        let failed = mine
            .iter()
            .filter(|k| k.value.is_some() && !k.passed())
            .map(|k| {
                format!(
                    "{} = {:.4} > {} ({})",
                    k.what,
                    k.value.unwrap(),
                    k.limit,
                    k.tolerance
                )
            })
            .collect();
        (made, failed)
    };

    let real = compare(run(&sys, Model::Rd4));
    let (made, failed) = rd4_checks(&real);
    for k in real
        .checks
        .iter()
        .filter(|k| k.what.contains("RD4") && k.what.contains("N-body"))
    {
        println!("real RD4: {} = {:?} (limit {})", k.what, k.value, k.limit);
    }
    // Made (measured over 1.5e5 yr): g1 1.8e-3, g3 1.7e-2, g4 1.3e-2, s1 8.7e-4, s4 4.2e-3,
    // s5 2.3e-3 relative; f's amplitude 0.059 deg (12%), drift 0.12 deg, dominant obliquity
    // frequency 1.3e-4 relative. g2 and g5 are not resolved in this span (reported so).
    assert!(made >= 9, "only {made} RD4-vs-N-body checks made");
    assert!(failed.is_empty(), "the real RD4 fails: {failed:?}");
    let drift = real
        .obliquity
        .iter()
        .find(|r| r.body == "f" && r.model == Model::Rd4)
        .unwrap()
        .obliquity_freq
        .clone();
    // The drift is the frequency difference over the span: diff * T / 3600 deg.
    let (d, diff) = (drift.drift_deg.unwrap(), drift.diff_arcsec_yr.unwrap());
    assert!(
        (d - diff * 1.5e5 / 3600.0).abs() < 1e-9 * d.abs().max(1.0),
        "{d} vs {diff}"
    );
    // Measured: 0.12 deg (RD4 and N-body differ by 1.3e-4 in the line); bound 10x.
    assert!(d.abs() < 1.2, "RD4 drifts {d} deg from N-body");

    let mut wrong_j2 = sys.clone();
    let j = wrong_j2.index_of("f").unwrap();
    let (par, _) = simulate::spin_params(&wrong_j2, j).unwrap();
    wrong_j2.bodies[j].spin.as_mut().unwrap().physics.j2 = Some(1.1 * par.j2_effective());
    let no_gr = {
        let mut s = sys.clone();
        assert!(s.bodies[0].gr, "GR is on b in kepler62_A.toml");
        s.bodies[0].gr = false;
        s
    };
    let mut no_fourth_order = ll2.clone();
    no_fourth_order.model = Model::Rd4;
    for (name, rd4, must) in [
        (
            "J2 10% high",
            run(&wrong_j2, Model::Rd4),
            "dominant obliquity frequency",
        ),
        (
            "GR dropped on b",
            run(&no_gr, Model::Rd4),
            "g1: |RD4 - N-body|",
        ),
        (
            "no fourth-order terms",
            no_fourth_order,
            "obliquity amplitude RD4 - N-body| (deg) against 0.5 x N-body's",
        ),
    ] {
        let (_, failed) = rd4_checks(&compare(rd4));
        println!("{name}: {failed:?}");
        assert!(
            failed.iter().any(|f| f.contains(must)),
            "{name}: no failed check on {must:?}: {failed:?}"
        );
    }
}

/// Issue 21, item 3: compare's exit 5. Two Jupiters 2.6 mutual Hill radii apart (warned
/// Hill-unstable): the N-body run stops at a close encounter after 3 output rows, too few
/// to compare; compare says so (the encounter and the count), exits 5, and writes nothing.
#[test]
fn a_comparison_whose_nbody_run_stops_early_exits_5_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("unstable.toml");
    std::fs::write(
        &case,
        "name = \"two Jupiters\"\n[star]\nmass_msun = 1.0\n\
         [[body]]\nname = \"inner\"\nmass_mjup = 1.0\na_au = 1.0\ne = 0.0\ninc_deg = 0.0\n\
         longa_deg = 0.0\nvarpi_deg = 0.0\n\
         [[body]]\nname = \"outer\"\nmass_mjup = 1.0\na_au = 1.25\ne = 0.0\ninc_deg = 0.5\n\
         longa_deg = 0.0\nvarpi_deg = 0.0\nmean_anomaly_deg = 180.0\n\
         [run]\nyears = 1.0e4\noutput_years = 1.0\n",
    )
    .unwrap();
    let out = tmp.path().join("c");
    let o = Command::new(env!("CARGO_BIN_EXE_milank"))
        .args([
            "compare",
            case.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(5), "{err}");
    assert!(
        err.contains("close encounter") && err.contains("too few to compare"),
        "{err}"
    );
    assert!(!out.exists(), "compare left a directory");
}
