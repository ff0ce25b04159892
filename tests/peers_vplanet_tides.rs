//! milank against VPLanet 2.5.36 on VPLanet's CassiniStates example (issue 22): planet b
//! (EqTide CPL, Q 100, k2 0.3; DistOrb RD4; DistRot with bCalcDynEllip; obliquity 45 deg,
//! 1-day spin, dMaxLockDiff 0.1) perturbed by c (18 Earth masses), as imported by
//! `milank import` (`data/vplanet/examples/CassiniStates`) and as VPLanet ran it
//! (`data/peers/vplanet_cassini_states.csv`, `validation/peers/vplanet_cassini_states.py`:
//! 1 Myr, dEta 0.001, every row of the first 20 kyr, then every 1 kyr).
//!
//! What differs between the two models, and so what the tolerances hold:
//! - EqTide puts `C/MR^2 = dRadGyra^2 = 0.25` in the spin's angular momentum and DistRot
//!   `dSpecMomInertia = 0.33` in the precession constant; milank's spin has one `moi`
//!   (imported as 0.33), so its tidal rates (`dOmega/dt`, the tidal `deps/dt`, both
//!   `~ k2 / (Q C)`) are 0.25/0.33 = 0.7576 times VPLanet's. The import lists `dRadGyra` as
//!   not modelled. With `k2` scaled by 0.33/0.25 the rates are VPLanet's: that case is the
//!   like-for-like comparison.
//! - VPLanet's RD4 has alpha^4 where the f4 term has alpha^3 (validation/peers/README.md,
//!   defect 1): on this example without tides it alone gives VPLanet - milank 0.089 deg in
//!   obliquity and 0.016 in e over 20 kyr (0.6e-6 deg with the term fixed).
//! - The tides' change of the orbit (b's tide and the star's: VPLanet's a moves by at most
//!   8.9e-7 relative over 1 Myr) is in milank's run too (RD4: the tidal RD4 orbit, with the
//!   star's tide imported as `[star.tides]`); it is negligible here.
//! - VPLanet steps with RK4 at `dEta` 0.001 of the fastest timescale; milank's integrators
//!   have their own error control.

mod common;

use std::path::Path;

use milank::case::vplanet::import;
use milank::case::{Case, RunOverrides};
use milank::io::run_output::{body_csv, summary_json};

/// C/MR^2 of EqTide (`dRadGyra^2`) and of DistRot (`dSpecMomInertia`, VPLanet's default).
const RG2: f64 = 0.25;
const MOI: f64 = 0.33;

fn vpl_in() -> std::path::PathBuf {
    common::repo("data/vplanet/examples/CassiniStates/vpl.in")
}

/// The imported case (dropping the star's eqtide and b's dRadGyra), over `years`, with
/// b's `k2` as given.
fn imported_case(years: f64, k2: f64) -> Case {
    let text = import(&vpl_in(), true).unwrap().toml;
    let text = text
        .replace(
            "years = 1000000.0    # dStopTime",
            &format!("years = {years:?}    # dStopTime"),
        )
        .replace("k2 = 0.3    # dK2", &format!("k2 = {k2:?}    # dK2"));
    assert!(text.contains(&format!("years = {years:?}")) && text.contains(&format!("k2 = {k2:?}")));
    Case::from_str(
        &text,
        Path::new("cassini_states.toml"),
        &RunOverrides::default(),
    )
    .unwrap()
}

/// Columns `names` of a CSV text (lines starting with `#` skipped), as rows of numbers.
fn columns(text: &str, names: &[&str]) -> Vec<Vec<f64>> {
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let idx: Vec<usize> = names
        .iter()
        .map(|n| {
            head.iter()
                .position(|h| h == n)
                .unwrap_or_else(|| panic!("{n}"))
        })
        .collect();
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            idx.iter().map(|&i| f[i].parse().unwrap()).collect()
        })
        .collect()
}

/// VPLanet's rows: time, rotation period (d), obliquity (deg), CassiniOne, CassiniTwo,
/// PrecFNat (deg/yr).
fn vplanet() -> Vec<Vec<f64>> {
    let path = common::repo("data/peers/vplanet_cassini_states.csv");
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.starts_with("# VPLanet 2.5.36, examples/CassiniStates"));
    let cols = [
        "time_yr",
        "rot_period_days",
        "obliquity_deg",
        "cassini_one",
        "cassini_two",
        "prec_f_nat_deg_yr",
    ];
    columns(&text, &cols)
}

/// milank's rows of b: time, rotation period (d), obliquity (deg), precession rate ("/yr),
/// and the summary's `cassini_capture`.
fn milank_run(years: f64, k2: f64) -> (Vec<Vec<f64>>, serde_json::Value) {
    let res = imported_case(years, k2).run().unwrap();
    let cols = [
        "time_yr",
        "rot_period_days",
        "obliquity_deg",
        "precession_rate_arcsec_yr",
    ];
    let rows = columns(&body_csv(res.body("b").unwrap()), &cols);
    let s = summary_json("cassini", Path::new("cassini_states.toml"), &res);
    (rows, s["bodies"]["b"]["tides"].clone())
}

/// Max over the common output times up to `span` of |obliquity difference| (deg) and of
/// |rotation period difference| / (VPLanet's period - 1 day), the spin-down.
fn max_differences(v: &[Vec<f64>], m: &[Vec<f64>], span: f64) -> (f64, f64) {
    let (mut d_obl, mut d_spin) = (0.0f64, 0.0f64);
    let mut n = 0;
    for r in v.iter().filter(|r| r[0] > 0.0 && r[0] <= span) {
        let Some(q) = m.iter().find(|q| (q[0] - r[0]).abs() < 1e-6) else {
            continue;
        };
        n += 1;
        d_obl = d_obl.max((q[2] - r[2]).abs());
        d_spin = d_spin.max((q[1] - r[1]).abs() / (r[1] - 1.0));
    }
    assert!(n >= 100, "{n} common rows");
    (d_obl, d_spin)
}

/// The import maps b's eqtide onto `[tides]`/`[body.tides]` and the star's onto
/// `[star.tides]` (the run is RD4: the tidal RD4 orbit takes the star's tide, and the star
/// has `dRadius` and no `stellar`), and lists what it cannot map: b's dRadGyra (0.25 against
/// the moi 0.33).
#[test]
fn cassini_states_imports_as_a_spin_run_with_tides() {
    let e = import(&vpl_in(), false).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    let msg = e.to_string();
    assert!(!msg.contains("saModules eqtide"), "{msg}");
    assert!(
        msg.contains("b.in: dRadGyra") && msg.contains("0.7576"),
        "{msg}"
    );
    let imp = import(&vpl_in(), true).unwrap();
    let mut dropped: Vec<String> = imp
        .dropped
        .iter()
        .map(|d| {
            format!(
                "{} {}",
                d.file.file_name().unwrap().to_string_lossy(),
                d.item
            )
        })
        .collect();
    dropped.sort();
    assert_eq!(dropped, ["b.in dRadGyra"]);
    for line in [
        "[star.tides]",
        "tidal_q = 1000000.0    # dTidalQ",
        "k2 = 0.299    # dK2",
        "rad_gyra = 0.5    # dRadGyra",
    ] {
        assert!(imp.toml.contains(line), "{line}\n{}", imp.toml);
    }
    for line in [
        "[body.tides]",
        "k2 = 0.3    # dK2",
        "tidal_q = 100.0    # dTidalQ",
        "max_lock_diff = 0.1    # dMaxLockDiff",
        "model = \"cpl\"    # sTideModel",
        "dynamic_j2 = true    # bCalcDynEllip",
        "moi = 0.33",
    ] {
        assert!(imp.toml.contains(line), "{line}\n{}", imp.toml);
    }
    assert!(imported_case(1e3, 0.3)
        .run()
        .unwrap()
        .body("b")
        .unwrap()
        .tides
        .is_some());
}

/// Bad tidal input is refused naming the file and option: b's perturber must be the star.
#[test]
fn cassini_states_bad_tide_perturber_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let src = vpl_in().parent().unwrap().to_path_buf();
    for f in ["vpl.in", "star.in", "b.in", "c.in"] {
        std::fs::copy(src.join(f), tmp.path().join(f)).unwrap();
    }
    let b = std::fs::read_to_string(src.join("b.in")).unwrap();
    let bad = b.replace("saTidePerts\tstar", "saTidePerts\tc");
    assert_ne!(bad, b);
    std::fs::write(tmp.path().join("b.in"), bad).unwrap();
    let e = import(&tmp.path().join("vpl.in"), true).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    let m = e.to_string();
    assert!(
        m.contains("b.in") && m.contains("saTidePerts") && m.contains("\"star\""),
        "{m}"
    );
}

/// Obliquity and rotation period against VPLanet over 20 kyr and 200 kyr.
///
/// Measured (milank - VPLanet):
/// - the precession constant at t = 0: 6417.36274 "/yr both (VPLanet's PrecFNat 1.7826008
///   deg/yr), relative difference 5e-11 (bCalcDynEllip's J2 under `constants = "vplanet"`);
/// - as imported (moi 0.33 in the tidal rates): the spin-down P - 1 d at 1 kyr is 0.7569 x
///   VPLanet's (0.7575 at 100 yr; rg^2/moi = 0.7576), drifting to 0.70 at 100 kyr as the
///   slower tidal obliquity change leaves b's obliquity lower (48.7 against 51.2 deg);
/// - k2 x moi / rg^2 (VPLanet's tidal rates): max |d obliquity| 0.0814 deg over 20 kyr (the
///   f4 term alone gives 0.089 without tides), 0.156 deg over 50 kyr, 0.703 over 200 kyr;
///   the spin-down within 0.175% of VPLanet's over 20 kyr (largest in the first rows, where
///   P - 1 d is smallest), 0.245% over 200 kyr, 0.36% at 300 kyr (at 300 kyr VPLanet's obliquity
///   reaches 89.5 deg, milank's 67.7: b passes near the separatrix where the orbit
///   difference of the f4 term decides the path; the series are not compared there).
#[test]
fn cassini_states_spin_matches_vplanet() {
    let v = vplanet();
    let (m, _) = milank_run(2e4, 0.3);
    let alpha_v = v[0][5] * 3600.0;
    assert!(
        (m[0][3] / alpha_v - 1.0).abs() < 1e-9,
        "{} vs {alpha_v}",
        m[0][3]
    );
    let at = |rows: &[Vec<f64>], t: f64| rows.iter().find(|r| r[0] == t).unwrap().clone();
    let ratio = (at(&m, 1e3)[1] - 1.0) / (at(&v, 1e3)[1] - 1.0);
    assert!(
        (ratio - RG2 / MOI).abs() < 1.5e-3,
        "spin-down ratio {ratio}"
    );
    let k2_eq = 0.3 * MOI / RG2;
    let (m, _) = milank_run(2e5, k2_eq);
    let (d_obl, d_spin) = max_differences(&v, &m, 2e4);
    assert!(d_obl < 0.12, "obliquity {d_obl} deg over 20 kyr");
    assert!(d_spin < 3e-3, "spin-down {d_spin} over 20 kyr");
    let (d_obl, d_spin) = max_differences(&v, &m, 2e5);
    assert!(d_obl < D_OBL_200KYR, "obliquity {d_obl} deg over 200 kyr");
    assert!(d_spin < 4e-3, "spin-down {d_spin} over 200 kyr");
}

/// Max |d obliquity| over 200 kyr (k2 scaled): measured 0.703 deg (at 189 kyr), growing with
/// the RD4 orbit difference (0.29 deg over 100 kyr, 0.34 over 150 kyr).
const D_OBL_200KYR: f64 = 1.0;

/// Max |CassiniOne| and min CassiniTwo of VPLanet's rows in `[t0, t1)`.
fn cassini_window(v: &[Vec<f64>], t0: f64, t1: f64) -> (f64, f64) {
    let w: Vec<&Vec<f64>> = v.iter().filter(|r| r[0] >= t0 && r[0] < t1).collect();
    assert!(w.len() >= 40, "{} rows in [{t0}, {t1})", w.len());
    let c1 = w.iter().map(|r| r[3].abs()).fold(0.0, f64::max);
    let c2 = w.iter().map(|r| r[4]).fold(f64::INFINITY, f64::min);
    (c1, c2)
}

/// The Cassini state, and where the two runs part.
///
/// VPLanet (measured on its stored rows): `CassiniOne` (the sine of the angle between the
/// plane of spin and orbit normal and the plane of orbit normal and total angular momentum;
/// 0 when the three are coplanar, in a Cassini state) reaches 0.994-1.000 in every 50 kyr
/// window up to 250 kyr (the spin circulates, not in a state); from ~400 kyr it damps, and over
/// 850 kyr - 1 Myr it stays below 0.112 with `CassiniTwo` above 0.994: b ends near a Cassini
/// state at obliquity 58.8-59.7 deg (VPLanet's README: after Winn & Holman 2005, whose
/// high-obliquity state is state 2). Its rotation period from 550 kyr on is held at
/// 10.7615-10.8166 d, i.e. at 2 Omega = 3n (P_orb / 1.5 = 10.7613 d; 1.00002-1.0051 x),
/// where a CPL rate jumps (sign(2 Omega - 3 n)): VPLanet's RK4 step chatters across it. b is
/// never locked there (its final log, rerun 2026-12-24: `LockTime` -1, `EqRotPer` 1.394686e6 s
/// = 16.14 d, the discrete CPL equilibrium n, 50% away, beyond dMaxLockDiff 0.1).
///
/// milank (k2 scaled as above, VPLanet's tidal rates) over the same 1 Myr: its period reaches
/// the same 2 Omega = 3n at 436.8 kyr, where the rate points towards the jump from both sides;
/// `spin::tidal` holds it there (Filippov's sliding solution, the limit VPLanet's chattering
/// RK4 approximates: `tests/spin_tides.rs` checks it against fixed-step RK4 chattering) and
/// releases it when a side stops pointing in (128 holds, 109 kyr held in all, as e varies).
/// Measured: captured into state 2 at 450 kyr (`cassini_capture`, 50-kyr windows; VPLanet's
/// `CassiniOne` damps from ~400 kyr), obliquity 58.32-60.03 deg over 850 kyr - 1 Myr (VPLanet
/// 58.8-59.7: centres 59.17 and 59.25), period 10.7615-10.8104 d from 550 kyr (VPLanet
/// 10.7615-10.8166; the held value P_orb / 1.5 itself). Bounds: the centre within 0.5 deg and
/// the range within 1 deg of VPLanet's (the RD4 f4 defect moves the orbit, and so the
/// libration, by tenths of a degree: `cassini_states_spin_matches_vplanet`); the period
/// within VPLanet's range widened by 0.1%.
#[test]
fn cassini_state_capture_against_vplanet() {
    let v = vplanet();
    for k in 0..5 {
        let t0 = 5e4 * k as f64;
        let (c1, _) = cassini_window(&v, t0, t0 + 5e4);
        assert!(
            c1 > 0.99,
            "VPLanet circulates in [{t0}, +50 kyr): max |CassiniOne| {c1}"
        );
    }
    let (c1, c2) = cassini_window(&v, 8.5e5, 1.0e6 + 1.0);
    assert!(
        c1 < 0.12 && c2 > 0.99,
        "VPLanet's end: |CassiniOne| <= {c1}, CassiniTwo >= {c2}"
    );
    // P_orb / 1.5 of b (1 Msun + 1 Earth mass at 0.125 au), days.
    let m = 1.0
        + milank::system::conventions::VPLANET_MEARTH_KG
            / milank::system::conventions::VPLANET_MSUN_KG;
    let n = (milank::constants::G_AU3_MSUN_YR2 * m / 0.125f64.powi(3)).sqrt();
    let p_jump = std::f64::consts::TAU / n * milank::constants::DAYS_PER_YEAR / 1.5;
    let held: Vec<f64> = v.iter().filter(|r| r[0] >= 5.5e5).map(|r| r[1]).collect();
    let lo = held.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = held.iter().cloned().fold(0.0, f64::max);
    assert!(
        lo / p_jump - 1.0 > -1e-4 && hi / p_jump - 1.0 < 6e-3,
        "{lo}-{hi} vs {p_jump}"
    );
    let k2_eq = 0.3 * MOI / RG2;
    let (rows, tides) = milank_run(1e6, k2_eq);
    let cap = &tides["cassini_capture"];
    assert!(cap["state"] == 2 && cap["librates_at_end"] == true, "{cap}");
    let t_cap = cap["capture_time_yr"].as_f64().unwrap();
    assert!((4e5..=8.5e5).contains(&t_cap), "captured at {t_cap} yr");
    let holds = &tides["rate_jump_holds"];
    let first = holds["first_start_yr"].as_f64().unwrap();
    assert!(
        holds["omega_over_n"] == serde_json::json!([1.5]) && (4.36e5..4.5e5).contains(&first),
        "{holds}"
    );
    let range = |rows: &[Vec<f64>], col: usize, t0: f64| {
        let w: Vec<f64> = rows.iter().filter(|r| r[0] >= t0).map(|r| r[col]).collect();
        let lo = w.iter().cloned().fold(f64::INFINITY, f64::min);
        (lo, w.iter().cloned().fold(f64::NEG_INFINITY, f64::max))
    };
    let (vo_lo, vo_hi) = range(&v, 2, 8.5e5);
    let (mo_lo, mo_hi) = range(&rows, 2, 8.5e5);
    let centre = |lo: f64, hi: f64| 0.5 * (lo + hi);
    assert!(
        (centre(mo_lo, mo_hi) - centre(vo_lo, vo_hi)).abs() < 0.5
            && (mo_lo - vo_lo).abs() < 1.0
            && (mo_hi - vo_hi).abs() < 1.0,
        "obliquity over 850 kyr - 1 Myr: milank {mo_lo}-{mo_hi}, VPLanet {vo_lo}-{vo_hi}"
    );
    let (mp_lo, mp_hi) = range(&rows, 1, 8.5e5);
    assert!(
        (mp_lo / p_jump - 1.0).abs() < 1e-4 && mp_hi < hi * 1.001,
        "period {mp_lo}-{mp_hi} vs held {p_jump}, VPLanet up to {hi}"
    );
}
