//! `milank import`: VPLanet input files (`data/vplanet/`, MIT, copied from VPLanet's
//! repository and from VPLanet 2.5.36 runs of the seed paper) read into milank cases.
//!
//! References: VPLanet's own outputs on the same inputs. (1) `summary.txt` of the Kepler-62
//! runs: f's obliquity extremes at the seed paper's points b and c (VPLanet 2.5.36, RD4,
//! 1 Myr). With the case read from VPLanet's files (`constants = "vplanet"` set by the
//! importer, nothing given by hand), milank must give VPLanet's amplitudes within the bounds
//! of `tests/peers_vplanet.rs` (0.3 deg at b, on a secular resonance; 0.05 deg at c, on
//! Cassini state 2, where 0.5 % in the precession constant moves the amplitude by ~1 deg,
//! so these bounds test the profile). (2) VPLanet's printed `DynEllip` of f, 0.00211796
//! (its `.forward` file, 6 significant digits), for the hydrostatic J2 of the profile.

mod common;

use milank::case::vplanet::import;
use milank::case::{Case, RunOverrides};
use std::path::{Path, PathBuf};

fn vpl(rel: &str) -> PathBuf {
    common::repo(&format!("data/vplanet/{rel}/vpl.in"))
}

fn imported(rel: &str, drop: bool) -> Case {
    let imp = import(&vpl(rel), drop).unwrap_or_else(|e| panic!("{rel}: {e}"));
    Case::from_str(&imp.toml, Path::new(rel), &RunOverrides::default()).unwrap()
}

/// VPLanet's obliquity extremes from a run's summary.txt: (min, max, amplitude).
fn vplanet_summary(run: &str) -> (f64, f64, f64) {
    let t = std::fs::read_to_string(common::repo(&format!(
        "data/vplanet/runs/{run}/summary.txt"
    )))
    .unwrap();
    let get = |k: &str| -> f64 {
        let i = t.find(k).unwrap() + k.len();
        t[i..].split_whitespace().next().unwrap().parse().unwrap()
    };
    (get("obl_min="), get("obl_max="), get("amplitude(max-min)="))
}

#[test]
fn every_shipped_example_imports() {
    for rel in [
        "examples/SSDistOrbDistRot/LL2",
        "examples/SSDistOrbDistRot/RD4",
        "examples/SSDistOrbDistRot/womoon",
        "examples/SSDistOrbDistRot/marsvpl",
        "runs/k62_rd4_obl15_prot1.091",
        "runs/k62_rd4_obl7.5_prot1.091",
        "runs/k62_ll2_obl7.5_prot1.091",
        "runs/tsys_rd4_e0.2_i20_prot1_obl23.5",
    ] {
        let c = imported(rel, false);
        assert_eq!(c.constants, milank::system::Constants::Vplanet, "{rel}");
        assert_eq!(c.run.plane, milank::system::Plane::Input, "{rel}");
    }
    let ss = imported("examples/SSDistOrbDistRot/LL2", false);
    assert_eq!(ss.system.bodies.len(), 8);
    assert_eq!(ss.run.model, milank::simulate::Model::Ll2);
    assert_eq!((ss.run.years, ss.run.output_years), (5e6, 1000.0));
    let earth = ss.system.bodies.iter().find(|b| b.name == "Earth").unwrap();
    let sp = earth.spin.as_ref().unwrap().physics;
    // dDynEllip 3.28e-3 x the default C/MR^2 0.33; bForcePrecRate 1 with the default
    // dPrecRate 7.7261e-12 rad/s = 50.2909 "/yr (x 206264.806 x 3.15576e7, by hand).
    assert!((sp.j2.unwrap() - 3.28e-3 * 0.33).abs() < 1e-15);
    assert!((sp.forced_precession_arcsec_yr.unwrap() - 50.290_902).abs() < 1e-5);
    let mars = imported("examples/SSDistOrbDistRot/marsvpl", false);
    assert!(mars.run.years == -1e7, "bDoBackward 1: into the past");
}

#[test]
fn examples_with_other_modules_fail_unless_dropped() {
    // (CassiniStates: its star's eqtide is imported under RD4, `tests/peers_vplanet_tides.rs`.)
    for rel in [
        "examples/CassiniMulti/LL2",
        "examples/CassiniMulti/RD4",
        "examples/ApseLock",
    ] {
        let e = import(&vpl(rel), false).unwrap_err();
        assert_eq!(e.exit_code(), 2, "{rel}");
        let msg = e.to_string();
        assert!(
            msg.contains("saModules eqtide") && msg.contains("dTidalQ"),
            "{rel}: {msg}"
        );
        let imp = import(&vpl(rel), true).unwrap();
        assert!(imp.dropped.iter().any(|d| d.item == "saModules eqtide"));
        // Output settings are not needed, not unsupported (the star's saOutputOrder too).
        assert!(
            !imp.dropped
                .iter()
                .any(|d| d.item == "saOutputOrder" || d.item == "iVerbose"),
            "{rel}: {:?}",
            imp.dropped
        );
        assert!(
            imp.toml.contains("# DROPPED"),
            "the case names what was dropped"
        );
        Case::from_str(&imp.toml, Path::new(rel), &RunOverrides::default()).unwrap();
    }
    // dArgP + dLongA -> varpi (CassiniStates b: 248.870768 + 20.677483).
    let c = imported("examples/CassiniStates", true);
    let b = &c.system.bodies[0];
    assert!((b.elements.varpi.to_degrees() - 269.548_251).abs() < 1e-9);
    assert_eq!(b.spin.as_ref().unwrap().physics.j2, None, "bCalcDynEllip 1");
}

#[test]
fn vplanet_profile_gives_vplanets_dynamical_ellipticity() {
    let c = imported("runs/k62_rd4_obl15_prot1.091", false);
    let sys = c.prepare().unwrap();
    let j = sys.bodies.iter().position(|b| b.name == "f").unwrap();
    let (p, _) = milank::simulate::spin_params(&sys, j).unwrap();
    let dyn_ellip = p.j2_effective() / p.physics.moi;
    assert!((dyn_ellip - 0.002_117_96).abs() < 0.5e-8, "{dyn_ellip}");
}

fn amplitude(run: &str) -> f64 {
    let c = imported(run, false);
    let res = c.run().unwrap();
    let (lo, hi) = common::obliquity_range_deg(&res, "f");
    hi - lo
}

#[test]
fn kepler62_point_c_from_vplanets_files() {
    let (_, _, amp) = vplanet_summary("k62_rd4_obl15_prot1.091");
    let got = amplitude("runs/k62_rd4_obl15_prot1.091");
    assert!((got - amp).abs() < 0.05, "milank {got} vs VPLanet {amp}");
}

#[test]
fn kepler62_point_b_from_vplanets_files() {
    let (_, _, amp) = vplanet_summary("k62_rd4_obl7.5_prot1.091");
    let got = amplitude("runs/k62_rd4_obl7.5_prot1.091");
    assert!((got - amp).abs() < 0.3, "milank {got} vs VPLanet {amp}");
}

/// A scratch directory with the given files.
fn scratch(name: &str, files: &[(&str, &str)]) -> PathBuf {
    let d = std::env::temp_dir().join(format!("milank_vpl_{name}_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    for (f, t) in files {
        std::fs::write(d.join(f), t).unwrap();
    }
    d.join("vpl.in")
}

const STAR: &str = "sName s\ndMass 1\n";

#[test]
fn negative_values_and_units_follow_vplanets_rules() {
    // Negative dMass = Earth masses, dSemi = au, dRadius = Earth radii, dRotPeriod = days;
    // otherwise the unit words (here kg, km, days, radians; "$" continues a line).
    let vpl = "sSystemName t\nsUnitMass kg\nsUnitLength km\nsUnitTime day\nsUnitAngle rad\n\
               saBodyFiles s.in $\n  a.in b.in # comment\nbDoForward 1\ndStopTime 3652.5\n\
               dOutputTime 365.25\n";
    let a = "sName a\nsaModules distorb distrot\ndMass -2\ndSemi -0.5\ndRadius -1.5\n\
             dRotPeriod -2\ndObliquity 0.5\ndPrecA 1\ndInc 0.01\nsOrbitModel LL2\n";
    let b = "sName b\nsaModules distorb distrot\ndMass 5.972186e24\ndSemi 149597870.7\n\
             dRadius 6378.1\ndRotRate 3.14159265358979\nbCalcDynEllip 1\n";
    let p = scratch(
        "units",
        &[
            ("vpl.in", vpl),
            ("s.in", "sName s\ndMass 1.988416e30\n"),
            ("a.in", a),
            ("b.in", b),
        ],
    );
    let c = Case::from_str(
        &import(&p, false).unwrap().toml,
        &p,
        &RunOverrides::default(),
    )
    .unwrap();
    assert_eq!(c.run.model, milank::simulate::Model::Ll2);
    assert!((c.run.years - 10.0).abs() < 1e-12 && (c.run.output_years - 1.0).abs() < 1e-12);
    assert!((c.system.star_mass_msun - 1.0).abs() < 1e-15);
    let (a, b) = (&c.system.bodies[0], &c.system.bodies[1]);
    let me = milank::system::Constants::Vplanet.mearth_msun();
    assert!((a.mass_msun / me - 2.0).abs() < 1e-12 && (b.mass_msun / me - 1.0).abs() < 1e-12);
    assert!((a.elements.a_au - 0.5).abs() < 1e-15 && (b.elements.a_au - 1.0).abs() < 1e-12);
    assert!((a.radius_rearth.unwrap() - 1.5).abs() < 1e-15);
    assert!((b.radius_rearth.unwrap() - 1.0).abs() < 1e-12);
    assert!((a.elements.inc - 0.01).abs() < 1e-15);
    let sa = a.spin.as_ref().unwrap();
    assert_eq!(sa.physics.rot_period_days, 2.0);
    match sa.orientation {
        milank::system::SpinOrientation::Psi {
            obliquity_deg,
            psi_deg,
        } => {
            assert!((obliquity_deg - 0.5f64.to_degrees()).abs() < 1e-12);
            assert!((psi_deg - 1f64.to_degrees()).abs() < 1e-12);
        }
        o => panic!("{o:?}"),
    }
    // dRotRate pi per day: a 2-day period.
    let pb = b.spin.as_ref().unwrap().physics.rot_period_days;
    assert!((pb - 2.0).abs() < 1e-12, "{pb}");
    // The default dDynEllip 0.00328 x 0.33 for a DistRot body without bCalcDynEllip.
    assert!((sa.physics.j2.unwrap() - 0.00328 * 0.33).abs() < 1e-15);
}

#[test]
fn bad_vplanet_input_is_named() {
    let cases: [(&str, &str, &str); 4] = [
        (
            "sName a\nsaModules distorb\ndSemi 1\ndInc -3\n",
            "dInc (line 4)",
            "outside [0, 180]",
        ),
        (
            "sName a\nsaModules distorb\ndSemi 1\ndEcc 1.2\n",
            "dEcc (line 4)",
            "outside [0, 1)",
        ),
        (
            "sName a\nsaModules distorb\ndSemi 1\ndLongP 3\ndArgP 4\n",
            "dArgP",
            "not both",
        ),
        ("sName a\nsaModules distorb\n", "dSemi", "missing"),
    ];
    for (i, (a, key, msg)) in cases.iter().enumerate() {
        let vpl = "sUnitMass solar\nsUnitLength au\nsUnitAngle d\nsUnitTime y\n\
                   saBodyFiles s.in a.in\nbDoForward 1\ndStopTime 100\ndOutputTime 10\n";
        let p = scratch(
            &format!("bad{i}"),
            &[("vpl.in", vpl), ("s.in", STAR), ("a.in", a)],
        );
        let e = import(&p, false).unwrap_err();
        let s = e.to_string();
        assert_eq!(e.exit_code(), 2, "{s}");
        assert!(
            s.contains(key) && s.contains(msg) && s.contains("a.in"),
            "{s}"
        );
    }
}

/// The shipped case `name` as `vplanet_case.py` exported it: plane = "input" (the script
/// writes `bInvPlane 0`, taking the case to be in its invariable plane already), the
/// exported model and span.
fn original_as_exported(name: &str, model: &str) -> Case {
    let text = std::fs::read_to_string(common::repo(&format!("validation/cases/{name}.toml")))
        .unwrap()
        .replace("[run]\n", "[run]\nplane = \"input\"\n");
    let o = RunOverrides {
        model: milank::simulate::Model::parse(model),
        years: Some(20_000.0),
        output_years: Some(100.0),
    };
    Case::from_str(&text, Path::new(name), &o).unwrap()
}

#[test]
fn export_then_import_gives_the_same_outputs() {
    // Exported by validation/peers/vplanet_case.py (data/vplanet/README.md): masses written
    // in Msun, J2 as dDynEllip = J2 / moi, psi + Omega as dPrecA = psi. Reading them back
    // changes numbers only by rounding (1e-16 relative), so the orbits agree to rounding and
    // the spins to the spin integrator's own error at tolerance 1e-10 (its adaptive steps
    // follow rounding-level differences: measured 4.9e-11 rad, bound 5e-10).
    for (name, model) in [("kepler62_A", "rd4"), ("tsys", "ll2")] {
        let back = imported(&format!("roundtrip/{name}"), false);
        let orig = original_as_exported(name, model);
        assert_eq!(back.run.model, orig.run.model);
        let (rb, ro) = (back.run().unwrap(), orig.run().unwrap());
        for (b, o) in rb.bodies.iter().zip(&ro.bodies) {
            assert_eq!(b.name, o.name);
            assert_eq!(b.orbit.len(), o.orbit.len());
            for (x, y) in b.orbit.iter().zip(&o.orbit) {
                for k in 0..4 {
                    assert!((x.hkpq[k] - y.hkpq[k]).abs() < 1e-12, "{name} {}", b.name);
                }
            }
            if let (Some(sb), Some(so)) = (&b.spin, &o.spin) {
                let mut worst: f64 = 0.0;
                for (x, y) in sb.iter().zip(so) {
                    let deps = (x.obliquity_rad - y.obliquity_rad).abs();
                    let dpsi = (x.psi_rad - y.psi_rad + 3.0 * std::f64::consts::PI)
                        % std::f64::consts::TAU
                        - std::f64::consts::PI;
                    worst = worst.max(deps).max(dpsi.abs());
                }
                println!(
                    "{name} {}: spin round trip differs by {worst:.2e} rad",
                    b.name
                );
                // Measured 4.9e-11 rad (Kepler-62 f, RD4) and 0 (TSYS, LL2): 10x that.
                assert!(worst < 5e-10, "{name}: {worst:e} rad");
            } else {
                assert!(b.spin.is_none() && o.spin.is_none());
            }
        }
    }
}

#[test]
fn distrot_diagnostics_match_vplanets_output() {
    // VPLanet 2.5.36's k62.f.forward (rows kept in data/vplanet/runs/.../k62.f.forward.rows;
    // columns as in f.in: Time Obliquity PrecA Eccentricity Inc LongA LongP HEcc KEcc Pinc
    // Qinc Xobl Yobl Zobl CassiniOne CassiniTwo DynEllip PrecFNat; deg, yr). At t = 0 both
    // codes hold the same state (only printing, 1e-8, separates them); at 500 and 1000 yr
    // their orbits differ by ~1e-5 deg (VPLanet's RK4 at dEta 0.01), which moves the
    // Cassini columns by ~2e-7: within 1e-6.
    let rows: Vec<Vec<f64>> = std::fs::read_to_string(common::repo(
        "data/vplanet/runs/k62_rd4_obl15_prot1.091/k62.f.forward.rows",
    ))
    .unwrap()
    .lines()
    .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
    .collect();
    let mut c = imported("runs/k62_rd4_obl15_prot1.091", false);
    c.run.years = 1000.0;
    let sys = c.prepare().unwrap();
    let res = c.run_prepared(&sys).unwrap();
    let j = res.bodies.iter().position(|b| b.name == "f").unwrap();
    let d = milank::analysis::distrot_outputs::columns(&sys, &res, j).unwrap();
    let spin = res.bodies[j].spin.as_ref().unwrap();
    for (i, vp) in rows.iter().take(3).enumerate() {
        assert_eq!(res.bodies[j].orbit[i].t_yr, vp[0]);
        let tol = if i == 0 { 1e-8 } else { 1e-6 };
        let r = d[i];
        assert!(
            (r.cassini_one - vp[14]).abs() < tol,
            "t {} {} vs {}",
            vp[0],
            r.cassini_one,
            vp[14]
        );
        assert!((r.cassini_two - vp[15]).abs() < tol, "t {}", vp[0]);
        assert!((r.dyn_ellip - vp[16]).abs() < 0.5e-8);
        let prec_deg_yr = r.prec_f_nat_rad_yr.to_degrees();
        assert!(
            (prec_deg_yr - vp[17]).abs() < 1e-8,
            "{prec_deg_yr} vs {}",
            vp[17]
        );
        // COPP = e sin(varpi + psi) sin(eps) from the row's own values.
        let (e, _, _, varpi) = res.bodies[j].orbit[i].elements();
        let s = spin[i];
        assert_eq!(
            r.copp,
            e * (varpi + s.psi_rad).sin() * s.obliquity_rad.sin()
        );
    }
}

#[test]
fn vplanet_format_has_vplanets_columns_and_values() {
    // `run --format vplanet` of the imported Kepler-62 point-c case: f's file has the
    // columns of f.in's saOutputOrder, and its first row (t = 0, where both codes hold the
    // same state) equals VPLanet's own row to its printed precision (8 decimals).
    use milank::io::vplanet_forward::forward_files;
    let mut c = imported("runs/k62_rd4_obl15_prot1.091", false);
    c.run.years = 500.0;
    c.run.output_years = 500.0;
    let sys = c.prepare().unwrap();
    let res = c.run_prepared(&sys).unwrap();
    let diag: Vec<_> = (0..sys.bodies.len())
        .map(|j| milank::analysis::distrot_outputs::columns(&sys, &res, j).unwrap())
        .collect();
    let periods: Vec<_> = sys
        .bodies
        .iter()
        .map(|b| b.spin.as_ref().map(|s| s.physics.rot_period_days))
        .collect();
    let layout = c.vplanet.as_ref().expect("the importer writes [vplanet]");
    let (files, skipped) = forward_files(layout, &res, &diag, &periods).unwrap();
    assert!(skipped.is_empty(), "{skipped:?}");
    let f = files.iter().find(|(n, _)| n == "k62.f.forward").unwrap();
    let ours: Vec<f64> = std::str::from_utf8(&f.1)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    let theirs: Vec<f64> = std::fs::read_to_string(common::repo(
        "data/vplanet/runs/k62_rd4_obl15_prot1.091/k62.f.forward.rows",
    ))
    .unwrap()
    .lines()
    .next()
    .unwrap()
    .split_whitespace()
    .map(|x| x.parse().unwrap())
    .collect();
    assert_eq!(ours.len(), theirs.len());
    for (k, (a, b)) in ours.iter().zip(&theirs).enumerate() {
        assert!((a - b).abs() <= 0.5e-8 + 1e-12, "column {k}: {a} vs {b}");
    }
    let log = files.iter().find(|(n, _)| n == "k62.log").unwrap();
    let log = std::str::from_utf8(&log.1).unwrap();
    assert!(
        log.contains("----- BODY: f ----")
            && log.contains("Output Order: Time[year] Obliquity[deg]")
    );
}

#[test]
fn import_command_exit_codes_and_messages() {
    let exe = env!("CARGO_BIN_EXE_milank");
    let dir = std::env::temp_dir().join(format!("milank_vpl_cli_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("case.toml");
    // ApseLock: its star has stellar, so the star's eqtide is not imported.
    let vpl_in = vpl("examples/ApseLock");
    let run = |extra: &[&str]| {
        let mut c = std::process::Command::new(exe);
        c.arg("import")
            .arg(&vpl_in)
            .arg("--out")
            .arg(&out)
            .args(extra);
        c.output().unwrap()
    };
    // Other modules: the list, exit 2, nothing written.
    let o = run(&[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("saModules eqtide") && err.contains("--drop-unsupported"),
        "{err}"
    );
    assert!(!out.exists());
    // Dropped: written, and what was dropped is said.
    let o = run(&["--drop-unsupported"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("dropped star.in: saModules eqtide"), "{err}");
    assert!(std::fs::read_to_string(&out)
        .unwrap()
        .starts_with(milank::case::vplanet::HEADER));
    // A file milank did not write is not replaced.
    std::fs::write(&out, "mine\n").unwrap();
    let o = run(&["--drop-unsupported"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "mine\n");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Issue 23, item 13: two body files naming one body (or one file listed twice) were
/// reported as an internal TOML error ("duplicate key") after the whole import. The import
/// refuses them first (exit 2), naming the files.
#[test]
fn duplicate_bodies_are_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let src = common::repo("data/vplanet/examples/CassiniMulti/RD4");
    for f in std::fs::read_dir(&src).unwrap() {
        let f = f.unwrap().path();
        std::fs::copy(&f, tmp.path().join(f.file_name().unwrap())).unwrap();
    }
    let vpl = tmp.path().join("vpl.in");
    let text = std::fs::read_to_string(&vpl).unwrap();
    let twice = text.replace("TGb.in TGc.in", "TGb.in TGc.in TGc.in");
    assert_ne!(twice, text);
    std::fs::write(&vpl, &twice).unwrap();
    let e = import(&vpl, true).unwrap_err();
    assert_eq!(e.exit_code(), 2, "{e}");
    assert!(e.to_string().contains("TGc.in is listed twice"), "{e}");
    // A copy of c's file under another name: the same body name, in another case.
    let c = std::fs::read_to_string(tmp.path().join("TGc.in")).unwrap();
    std::fs::write(tmp.path().join("TGd.in"), c.replace("TGc", "tgc")).unwrap();
    std::fs::write(&vpl, text.replace("TGb.in TGc.in", "TGb.in TGc.in TGd.in")).unwrap();
    let e = import(&vpl, true).unwrap_err();
    assert_eq!(e.exit_code(), 2, "{e}");
    let m = e.to_string();
    assert!(m.contains("\"tgc\"") && m.contains("TGc.in"), "{m}");
    assert!(!m.contains("duplicate key"), "{m}");
}
