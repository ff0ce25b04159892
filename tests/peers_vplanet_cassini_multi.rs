//! milank's two tidal spins on the tidal RD4 orbit against VPLanet 2.5.36 on its
//! CassiniMulti/RD4 example (issue 22): TGb and TGc (EqTide CPL, Q 100 and 12, k2 0.3,
//! dMaxLockDiff 0.01; DistOrb RD4; DistRot with bCalcDynEllip; TGb at 30 deg obliquity),
//! as imported by `milank import --drop-unsupported` (the star's stellar and eqtide are
//! dropped: it has no dRadius) and as VPLanet ran it over the first 1e3 yr
//! (`data/peers/vplanet_cassini_multi_rd4.csv`, `validation/peers/vplanet_cassini_multi.py`).
//!
//! What differs, and so what the tolerances hold:
//! - EqTide's `C/MR^2 = dRadGyra^2 = 0.16` against DistRot's `dSpecMomInertia = 0.33`
//!   (milank's one `moi`): with `k2` scaled by 0.33/0.16 milank's tidal spin rates are
//!   VPLanet's (as in `tests/peers_vplanet_tides.rs`), and its planets' tidal `da/dt`, which
//!   goes with `k2` alone, is 0.33/0.16 = 2.0625 times VPLanet's: checked.
//! - The star's tide (dropped here) is in VPLanet's run only; the a-change ratio says it is
//!   below the tolerance.
//! - VPLanet's RD4 f4 defect (validation/peers/README.md, defect 1): on this example without
//!   tides, over 1e3 yr, 0.0015 in e, 2 deg in varpi, 0.023 deg in obliquity. The tidal rates
//!   depend on e (CPL's e^2 terms, ~20 e^2), so a 0.0015 shift of e = 0.16 moves them by
//!   ~1%: the spin-downs and the a changes within 2%, the obliquities (the tide moves TGb's by
//!   12 deg) within 0.15 deg, e within 3e-3, varpi within 4 deg (twice the defect alone).

mod common;

use milank::case::vplanet::import;
use milank::case::{Case, RunOverrides};

const RG2: f64 = 0.16;
const MOI: f64 = 0.33;

/// VPLanet's rows: time, then per body rot, longp, a, e, obliquity, prec_a.
fn vplanet_rows() -> Vec<Vec<f64>> {
    let text =
        std::fs::read_to_string(common::repo("data/peers/vplanet_cassini_multi_rd4.csv")).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').map(|s| s.parse().unwrap()).collect())
        .collect()
}

#[test]
fn two_tidal_spins_on_the_tidal_orbit_against_vplanet() {
    let imp = import(
        &common::repo("data/vplanet/examples/CassiniMulti/RD4/vpl.in"),
        true,
    )
    .unwrap();
    assert_eq!(imp.toml.matches("\n[body.tides]\n").count(), 2);
    let k2 = "k2 = 0.3    # dK2";
    assert_eq!(imp.toml.matches(k2).count(), 2);
    let toml = imp
        .toml
        .replace(k2, &format!("k2 = {:?}", 0.3 * MOI / RG2))
        .replace("years = 10000.0", "years = 1000.0")
        .replace("output_years = 100.0", "output_years = 10.0");
    let case = Case::from_str(
        &toml,
        std::path::Path::new("cassini_multi.toml"),
        &RunOverrides::default(),
    )
    .unwrap();
    let res = case.run().unwrap();
    let v = vplanet_rows();
    for (k, name) in ["TGb", "TGc"].iter().enumerate() {
        let b = res.body(name).unwrap();
        let spin = b.spin.as_ref().unwrap();
        let tides = b.tides.as_ref().unwrap();
        assert_eq!(b.orbit.len(), v.len());
        let col = |row: &[f64], c: usize| row[1 + 6 * k + c];
        let (p0, a0) = (col(&v[0], 0), col(&v[0], 2));
        let (mut d_p, mut d_obl, mut d_e, mut d_varpi): (f64, f64, f64, f64) = (0.0, 0.0, 0.0, 0.0);
        for (i, row) in v.iter().enumerate().skip(1) {
            assert_eq!(b.orbit[i].t_yr, row[0]);
            let (e, _, _, varpi) = b.orbit[i].elements();
            d_p = d_p.max(((tides.rot_period_days[i] - p0) / (col(row, 0) - p0) - 1.0).abs());
            d_obl = d_obl.max((spin[i].obliquity_rad.to_degrees() - col(row, 4)).abs());
            d_e = d_e.max((e - col(row, 3)).abs());
            let dv = (varpi.to_degrees() - col(row, 1) + 180.0).rem_euclid(360.0) - 180.0;
            d_varpi = d_varpi.max(dv.abs());
        }
        let last = v.last().unwrap();
        let da_ratio = (b.orbit.last().unwrap().a_au - a0) / (col(last, 2) - a0);
        println!(
            "{name}: spin-down {d_p:e} relative, obliquity {d_obl:e} deg, e {d_e:e}, varpi \
             {d_varpi:e} deg; a change {da_ratio} x VPLanet's (expected {})",
            MOI / RG2
        );
        assert!(d_p < 2e-2, "{name}: spin-down {d_p:e}");
        assert!(d_obl < 0.15, "{name}: obliquity {d_obl}");
        assert!(d_e < 3e-3, "{name}: e {d_e}");
        assert!(d_varpi < 4.0, "{name}: varpi {d_varpi}");
        assert!(
            (da_ratio / (MOI / RG2) - 1.0).abs() < 2e-2,
            "{name}: {da_ratio}"
        );
    }
}
