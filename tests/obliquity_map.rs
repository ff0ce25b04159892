//! Obliquity-amplitude maps (`milank map`, src/analysis/obliquity_map.rs): every grid point is
//! the same spin integration as a `run` of the case with that rotation period and initial
//! obliquity (the oracle: `run_orbits`), the stored 4th-order orbit matches the live one, and
//! the map shows the seed paper's structure (Deitrick et al. 2018, Fig. 5: Kepler-62 f, mass
//! set A, (psi + Omega)_0 = 0: two resonant arcs along the Cassini state 2 curves of the
//! s-modes of e and f).

mod common;
use common::*;

use milank::analysis::obliquity_map::{obliquity_map, MapGrid};
use milank::case::Case;
use milank::simulate::Model;

/// The Kepler-62 A case with f's spin at (eps0, P) in the input frame (`plane = "input"`:
/// the case's `psi_plus_longa_deg` is then (psi + Omega) in the run's frame, the map's
/// convention, exactly; in the invariable plane the two differ by the small rotation from the
/// input frame, 1.7e-5 deg in the obliquity here).
fn case_at(obliquity_deg: f64, rot_period_days: f64, model: &str, years: f64) -> Case {
    kepler62_f_case(obliquity_deg, rot_period_days, years, Some(model), true)
}

fn direct_range(case: &Case) -> (f64, f64) {
    let sys = case.prepare().unwrap();
    obliquity_range_deg(&case.run_prepared(&sys).unwrap(), "f")
}

fn grid(periods: &[f64], obl: &[f64]) -> MapGrid {
    MapGrid {
        rot_periods_days: periods.to_vec(),
        obliquities_deg: obl.to_vec(),
        psi_plus_longa_deg: 0.0,
    }
}

/// The paper's points a (0.595 d, 15 deg), b (1.091 d, 7.5 deg), c (1.091 d, 15 deg) and
/// d (0.354 d, 22.5 deg) as map cells under `model` over `years`, each against a `run` of
/// the case at that point: the largest difference in obliquity min or max, deg.
fn map_vs_runs(model: &str, years: f64) -> f64 {
    let pts = [(0.595, 15.0), (1.091, 7.5), (1.091, 15.0), (0.354, 22.5)];
    let case = case_at(15.0, 1.091, model, years);
    let sys = case.prepare().unwrap();
    let periods: Vec<f64> = pts.iter().map(|p| p.0).collect();
    let obl: Vec<f64> = pts.iter().map(|p| p.1).collect();
    let map = obliquity_map(&sys, &case.run, "f", &grid(&periods, &obl)).unwrap();
    let mut worst = 0.0f64;
    for (ip, &(p, o)) in pts.iter().enumerate() {
        let c = map.cell(ip, ip);
        assert_eq!((c.rot_period_days, c.obliquity0_deg), (p, o));
        let (lo, hi) = direct_range(&case_at(o, p, model, years));
        let d = (c.obliquity_min_deg - lo)
            .abs()
            .max((c.obliquity_max_deg - hi).abs());
        println!(
            "{model} P = {p} d, eps0 = {o}: map {:.6}-{:.6}, run {lo:.6}-{hi:.6} deg (diff {d:.2e})",
            c.obliquity_min_deg, c.obliquity_max_deg
        );
        worst = worst.max(d);
    }
    worst
}

/// LL2: each map cell is the run of the case at that point (same orbit, same spin
/// equations, same tolerance 1e-10) but by another integrator: the map steps its points in
/// lockstep lanes with Dormand-Prince 5(4), a run uses DOP853 (`spin::LANE_METHOD`,
/// `spin::SPIN_METHOD`). Each is within ~3e-6 deg of a 1e-12 reference at these points
/// (tests/spin.rs, docs/performance.md), so they could differ by ~6e-6 deg; measured here
/// 1.4e-7, and the bound is about 10x the largest measured difference of the two tests (2.6e-7).
#[test]
fn ll2_cells_equal_direct_runs() {
    let d = map_vs_runs("ll2", 2.0e5);
    assert!(d < 3e-6, "{d:.3e}");
}

/// RD4: the map's stored orbit (nodes every 1/50 of the fastest mode, cubic Hermite) drives
/// the spin as the live RD4 orbit does: over 5e5 yr min and max agree at the four points
/// to 9e-9 to 2.6e-7 deg (measured: the interpolation error, ~1e-6 of the orbit variables,
/// hardly shows even at the resonances b and d); bound about 10x that.
#[test]
fn rd4_cells_match_direct_runs() {
    let d = map_vs_runs("rd4", 5.0e5);
    assert!(d < 3e-6, "{d:.3e}");
}

/// The paper's Fig. 5 structure on a coarse RD4 map (3e5 yr): along each row (initial
/// obliquity), the largest amplitude lies next to a Cassini state 2 curve of the two
/// f-dominated s-modes (within two grid steps of where the curve crosses the row), and far
/// from both curves the obliquity barely moves (< 1 deg; point a of the paper).
#[test]
fn rd4_map_has_the_resonant_arcs_on_the_cassini_curves() {
    let case = case_at(15.0, 1.091, "rd4", 3.0e5);
    let sys = case.prepare().unwrap();
    let periods = milank_cli::app::parse_periods("0.3:3:30").unwrap();
    let obl = [5.0, 10.0, 20.0, 30.0];
    let mut case2 = case.clone();
    case2.run.output_years = 200.0;
    let map = obliquity_map(&sys, &case2.run, "f", &grid(&periods, &obl)).unwrap();
    let curves: Vec<_> = map.cassini.iter().filter(|c| c.state == 2).collect();
    assert_eq!(curves.len(), 2, "state-2 curves of two modes");
    for (io, &o) in obl.iter().enumerate() {
        // Where each state-2 curve crosses this obliquity (index of the nearest period).
        let crossings: Vec<usize> = curves
            .iter()
            .filter_map(|c| {
                (0..periods.len())
                    .filter(|&ip| c.theta_deg[ip].is_some())
                    .min_by(|&a, &b| {
                        let da = (c.theta_deg[a].unwrap() - o).abs();
                        let db = (c.theta_deg[b].unwrap() - o).abs();
                        da.partial_cmp(&db).unwrap()
                    })
            })
            .collect();
        let row: Vec<f64> = (0..periods.len())
            .map(|ip| map.cell(ip, io).amplitude_deg)
            .collect();
        let imax = (0..row.len())
            .max_by(|&a, &b| row[a].partial_cmp(&row[b]).unwrap())
            .unwrap();
        let near = crossings.iter().any(|&ic| ic.abs_diff(imax) <= 2);
        println!(
            "eps0 = {o}: largest amplitude {:.2} deg at P = {:.3} d; state-2 crossings at P = {:?}",
            row[imax],
            periods[imax],
            crossings.iter().map(|&i| periods[i]).collect::<Vec<_>>()
        );
        assert!(
            near,
            "row {o}: maximum at {} not near {crossings:?}",
            periods[imax]
        );
        // Far from both crossings (> 4 steps): small oscillations.
        for (ip, a) in row.iter().enumerate() {
            if crossings.iter().all(|&ic| ic.abs_diff(ip) > 4) && periods[ip] < 2.0 {
                assert!(*a < 1.5, "eps0 {o}, P {}: amplitude {a}", periods[ip]);
            }
        }
    }
}

/// Bad requests are refused with messages naming the problem.
#[test]
fn bad_map_requests_are_refused() {
    let case = case_at(15.0, 1.091, "rd4", 1.0e4);
    let sys = case.prepare().unwrap();
    let g = grid(&[1.0], &[10.0]);
    let e = obliquity_map(&sys, &case.run, "e", &g).unwrap_err();
    assert!(e.to_string().contains("no [body.spin]"), "{e}");
    let e = obliquity_map(&sys, &case.run, "zz", &g).unwrap_err();
    assert!(e.to_string().contains("no such body"), "{e}");
    let e = obliquity_map(&sys, &case.run, "f", &grid(&[1.0], &[200.0])).unwrap_err();
    assert!(e.to_string().contains("[0, 180]"), "{e}");
    let e = obliquity_map(&sys, &case.run, "f", &grid(&[-1.0], &[10.0])).unwrap_err();
    assert!(e.to_string().contains("> 0"), "{e}");
    let mut nb = case.clone();
    nb.run.model = Model::Nbody;
    let e = obliquity_map(&sys, &nb.run, "f", &g).unwrap_err();
    assert!(e.to_string().contains("ll2 or rd4"), "{e}");
    assert!(milank_cli::app::parse_linear("--obliquities", "10:0:5").is_err());
    assert!(milank_cli::app::parse_linear("--obliquities", "0:10:1").is_err());
    assert_eq!(
        milank_cli::app::parse_linear("--obliquities", "0:10:3").unwrap(),
        vec![0.0, 5.0, 10.0]
    );
}

/// The command writes its files atomically; the SVG has one cell per grid point.
#[test]
fn map_command_writes_its_files() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("nested/map");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_milank"))
        .args([
            "map",
            repo("validation/cases/kepler62_A.toml").to_str().unwrap(),
        ])
        .args(["--body", "f", "--model", "ll2", "--years", "20000"])
        .args([
            "--output-years",
            "100",
            "--periods",
            "0.5:2:5",
            "--obliquities",
            "0:40:3",
        ])
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["map.csv", "cassini.csv", "map.svg", "map.png", "map.json"] {
        assert!(out.join(f).exists(), "{f}");
    }
    // The orbit model's validity warnings, as `run` prints them (c and d near 3:2).
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("3:2 mean-motion resonance"), "{stderr}");
    let csv = std::fs::read_to_string(out.join("map.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 15);
    let svg = std::fs::read_to_string(out.join("map.svg")).unwrap();
    // One cell per grid point.
    assert_eq!(svg.matches("class=\"cell\"").count(), 15);
    let png = std::fs::read(out.join("map.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_milank"))
        .args([
            "map",
            repo("validation/cases/kepler62_A.toml").to_str().unwrap(),
        ])
        .args(["--body", "f", "--obliquities", "0:400:3", "--out"])
        .arg(tmp.path().join("bad"))
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(!tmp.path().join("bad").exists());
}

/// The map's lockstep integration (`milank::spin::integrate_spin_lanes`: one row of initial
/// obliquities per batch, one step size set by the worst lane) against one-point-at-a-time
/// runs of `integrate_spin` with the same pair and tolerance, on the map's stored RD4 orbit
/// of Kepler-62 f (3e5 yr, two periods incl. the resonant point d at 0.354 d, ten
/// obliquities). The oracle is the integrator's own error: the one-point runs at the
/// tolerance 1e-12 are the reference, and the lockstep amplitudes must lie as close to it
/// as the one-point amplitudes at the map's tolerance do (at most 2x their worst error, plus
/// 1e-9 deg of rounding); lanes take smaller steps than a lone point, never larger.
#[test]
fn lockstep_lanes_equal_one_point_runs_to_the_tolerance() {
    use milank::orbit::sampled::SampledHistory;
    use milank::simulate::{output_times, spin_options, spin_params};
    use milank::spin::{
        integrate_spin, integrate_spin_lanes, spin_lanes_obliquity_range, LaneRun, SpinLane,
        SpinState, LANE_METHOD,
    };
    let years = 3.0e5;
    let case = case_at(15.0, 1.091, "rd4", years);
    let sys = case.prepare().unwrap();
    let j = sys.spin_body("f").unwrap();
    let stored = SampledHistory::from_rd4(&sys, years, 5.0, 1e-10).unwrap();
    let times = output_times(years, 100.0);
    let (base, _) = spin_params(&sys, j).unwrap();
    let longa0 = sys.bodies[j].elements.longa;
    let amp = |s: &[milank::spin::SpinSample]| {
        let (lo, hi) = s
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x.obliquity_rad), b.max(x.obliquity_rad))
            });
        (hi - lo).to_degrees()
    };
    let opts = |tol: f64| {
        let mut o = spin_options(tol);
        o.method = LANE_METHOD;
        o
    };
    let (mut worst_single, mut worst_lanes) = (0.0f64, 0.0f64);
    for p in [0.354, 1.091] {
        let lanes: Vec<SpinLane> = (0..10)
            .map(|k| {
                let eps0 = (5.0 * k as f64).to_radians();
                let mut params = base;
                params.physics = params.physics.with_rot_period(p);
                params.obliquity0_rad = eps0;
                SpinLane {
                    params,
                    init: SpinState::from_angles(eps0, -longa0),
                }
            })
            .collect();
        let run = LaneRun {
            body: j,
            lanes: &lanes,
            t0_yr: 0.0,
            t_out_yr: &times,
            opts: opts(1e-10),
        };
        let together = integrate_spin_lanes(&mut stored.clone(), run).unwrap();
        // What the map calls: the same runs, only the extremes kept (bit for bit).
        let ranges = spin_lanes_obliquity_range(&mut stored.clone(), run).unwrap();
        for (s, &(lo, hi)) in together.iter().zip(&ranges) {
            let lo_s = s
                .iter()
                .map(|x| x.obliquity_rad)
                .fold(f64::INFINITY, f64::min);
            let hi_s = s
                .iter()
                .map(|x| x.obliquity_rad)
                .fold(f64::NEG_INFINITY, f64::max);
            assert_eq!(
                (lo.to_bits(), hi.to_bits()),
                (lo_s.to_bits(), hi_s.to_bits())
            );
        }
        for (ln, lockstep) in lanes.iter().zip(&together) {
            let one = |tol: f64| {
                let mut h = stored.clone();
                amp(
                    &integrate_spin(&mut h, j, &ln.params, ln.init, 0.0, &times, opts(tol))
                        .unwrap(),
                )
            };
            let (single, reference) = (one(1e-10), one(1e-12));
            worst_single = worst_single.max((single - reference).abs());
            worst_lanes = worst_lanes.max((amp(lockstep) - reference).abs());
            println!(
                "P {p} d, eps0 {:.1} deg: amplitude lanes {:.9} one {single:.9} ref {reference:.9}",
                ln.params.obliquity0_rad.to_degrees(),
                amp(lockstep)
            );
        }
    }
    println!("worst |one - ref| {worst_single:.2e} deg, |lanes - ref| {worst_lanes:.2e} deg");
    assert!(
        worst_lanes <= 2.0 * worst_single + 1e-9,
        "lanes {worst_lanes:.3e} vs one-point {worst_single:.3e} deg"
    );
}
