//! The SIMD-lane kernels (`WhOptions::vectorized`, src/nbody/lanes.rs) against the scalar
//! democratic-heliocentric map they re-implement (the oracle: same equations, independent
//! loops), and against physics: energy conservation, reversibility, encounters, fallbacks.
//!
//! The two paths evaluate the same map in a different order of floating-point operations,
//! so their states part by rounding amplified by the Lyapunov growth of the N-body problem;
//! over 100 yr of the Sun + 8 planets this stays at the 1e-11 level (measured below).

mod nbody_common;

use milank::constants::{DAYS_PER_YEAR, G_AU3_MSUN_YR2};
use milank::elements::{norm, sub, Elements, Vec3};
use milank::nbody::lanes::{is_supported, kernels_for_cpu, LaneIsa, Lanes8};
use milank::nbody::{kepler_drift, Coordinates, ElementFrame, NbodyMap, Simulation, WhOptions};
use milank::Error;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn dh_options(dt_yr: f64, vectorized: bool) -> WhOptions {
    WhOptions::new(dt_yr).with_map(if vectorized {
        NbodyMap::DemocraticLanes
    } else {
        NbodyMap::Democratic
    })
}

fn max_rel_diff(a: &[Vec3], b: &[Vec3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| norm(sub(*p, *q)) / norm(*q))
        .fold(0.0, f64::max)
}

/// Sun + 8 planets (DE421), dt = 8 d, 100 yr: lanes and scalar DH agree to 1e-9 in
/// positions and velocities (rounding, Lyapunov-amplified), and both conserve energy
/// alike (the DH map without correctors: |dE/E| ~ 1e-7 at 8 d, bounded).
#[test]
fn lanes_match_the_scalar_democratic_map_solar_system() {
    println!("lane kernels run on {:?}", kernels_for_cpu());
    let (names, m, x, v) = nbody_common::solar_system();
    let dt = 8.0 / DAYS_PER_YEAR;
    let mut a = Simulation::from_barycentric(&m, &x, &v, dh_options(dt, false)).unwrap();
    let mut b = Simulation::from_barycentric(&m, &x, &v, dh_options(dt, true)).unwrap();
    a.set_names(&names).unwrap();
    b.set_names(&names).unwrap();
    let e0 = a.energy();
    let mut worst = 0.0f64;
    for k in 1..=10 {
        let t = 10.0 * k as f64;
        a.integrate_to(t).unwrap();
        b.integrate_to(t).unwrap();
        let (sa, sb) = (a.synchronized(), b.synchronized());
        worst = worst
            .max(max_rel_diff(&sb.pos_au[1..], &sa.pos_au[1..]))
            .max(max_rel_diff(&sb.vel_au_yr[1..], &sa.vel_au_yr[1..]));
    }
    let (ea, eb) = (
        ((a.energy() - e0) / e0).abs(),
        ((b.energy() - e0) / e0).abs(),
    );
    println!("lanes vs scalar DH over 100 yr: max relative state difference {worst:.3e}; |dE/E| scalar {ea:.3e}, lanes {eb:.3e}");
    assert!(worst < 1e-9, "{worst:.3e}");
    assert!((ea - eb).abs() <= 1e-3 * ea + 1e-14, "{ea:.3e} vs {eb:.3e}");
    assert_eq!(a.t_yr(), b.t_yr());
}

/// Fewer than 8 planets (dummy lanes), GR on some, Kepler-62-like compact system: the lanes
/// still follow the scalar map, the dummies never touch the real planets.
#[test]
fn lanes_match_with_dummy_lanes_and_gr() {
    let (ms, planets) = nbody_common::kepler62();
    let pb = std::f64::consts::TAU
        * (planets[0].1.a_au.powi(3) / (G_AU3_MSUN_YR2 * (ms + planets[0].0))).sqrt();
    let mk = |vec: bool| {
        let mut o = dh_options(pb / 20.0, vec);
        o.gr = vec![true, false, true, false, true];
        Simulation::from_elements(ms, &planets, ElementFrame::Jacobi, o).unwrap()
    };
    let (mut a, mut b) = (mk(false), mk(true));
    let e0 = a.energy();
    a.integrate_to(20.0).unwrap();
    b.integrate_to(20.0).unwrap();
    let (sa, sb) = (a.synchronized(), b.synchronized());
    let d = max_rel_diff(&sb.pos_au, &sa.pos_au).max(max_rel_diff(&sb.vel_au_yr, &sa.vel_au_yr));
    let eb = ((b.energy() - e0) / e0).abs();
    println!("Kepler-62 (5 planets, 3 dummies), 20 yr: max relative difference {d:.3e}, lanes |dE/E| {eb:.3e}");
    assert!(d < 1e-9, "{d:.3e}");
    assert!(eb < 1e-6, "{eb:.3e}");
}

/// The map is time-reversible: 2000 steps forward then back returns to the start within
/// rounding (the scalar solver fallback is exercised too when the step is long).
#[test]
fn lanes_map_is_reversible() {
    let (_, m, x, v) = nbody_common::solar_system();
    let mut s =
        Simulation::from_barycentric(&m, &x, &v, dh_options(8.0 / DAYS_PER_YEAR, true)).unwrap();
    let start = s.synchronized();
    for _ in 0..2000 {
        s.step();
    }
    s.synchronize();
    s.set_dt_yr(-8.0 / DAYS_PER_YEAR).unwrap();
    for _ in 0..2000 {
        s.step();
    }
    s.synchronize();
    let end = s.synchronized();
    let d = max_rel_diff(&end.pos_au[1..], &start.pos_au[1..]);
    println!("lanes: forward/back 2000 steps: max relative position difference {d:.3e}");
    assert!(d < 1e-11, "{d:.3e}");
}

/// The lane drift alone against the scalar solver on random orbits (e up to 0.95, steps up to
/// half a period, so the lanes' series range is left and the scalar fallback is taken):
/// each lane equals `kepler_drift` to a few ulps of the orbit size.
#[test]
fn lane_drift_matches_scalar_kepler_on_random_orbits() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mu = G_AU3_MSUN_YR2;
    let mut worst = 0.0f64;
    let mut fallbacks = 0;
    for _ in 0..500 {
        let nb = 9;
        let mut x = vec![[0.0; 3]; nb];
        let mut u = vec![[0.0; 3]; nb];
        let mut gm = vec![mu; nb];
        let mut periods = Vec::new();
        for i in 1..nb {
            let el = Elements {
                a_au: rng.gen_range(0.05..30.0),
                e: rng.gen_range(0.0..0.95),
                inc: rng.gen_range(0.0..3.1),
                longa: rng.gen_range(0.0..std::f64::consts::TAU),
                varpi: rng.gen_range(0.0..std::f64::consts::TAU),
                mean_anomaly: rng.gen_range(0.0..std::f64::consts::TAU),
            };
            let (r, vv) = milank::elements::to_state(mu, &el);
            x[i] = r;
            u[i] = vv;
            gm[i] = 0.0;
            periods.push(std::f64::consts::TAU * (el.a_au.powi(3) / mu).sqrt());
        }
        let pmin = periods.iter().cloned().fold(f64::INFINITY, f64::min);
        let h = pmin * rng.gen_range(-0.5..0.5);
        let mut l8 = Lanes8::new(&x, &u, &gm, &vec![0.0; nb], &vec![0.0; nb * nb]);
        let rep = l8.drift(h);
        assert!(rep.failed_body.is_none());
        fallbacks += rep.scalar_lanes;
        let (mut xl, mut ul) = (x.clone(), u.clone());
        l8.store_state(&mut xl, &mut ul);
        for i in 1..nb {
            let (mut r, mut vv) = (x[i], u[i]);
            assert!(kepler_drift(mu, &mut r, &mut vv, h).is_ok());
            let a = mu / (2.0 * mu / norm(x[i]) - norm(u[i]).powi(2));
            let er = norm(sub(xl[i], r)) / a;
            let ev = norm(sub(ul[i], vv)) / (mu / a).sqrt();
            worst = worst.max(er).max(ev);
        }
    }
    println!("lane drift vs scalar Kepler: worst {worst:.3e} (orbit-size units); {fallbacks} lanes of 4000 took the scalar fallback");
    assert!(worst < 1e-12, "{worst:.3e}");
    assert!(fallbacks > 0, "the random set should exercise the fallback");
}

/// Every instruction-set version of the kernels computes the same thing to rounding (the
/// CPU's best against the baseline build of the same source; on AVX-512 the kick's inverse
/// square root is the refined 14-bit estimate instead of sqrt and division).
#[test]
fn instruction_set_versions_agree() {
    let (_, m, x, v) = nbody_common::solar_system();
    let nb = m.len();
    let gm: Vec<f64> = m.iter().map(|mi| G_AU3_MSUN_YR2 * mi).collect();
    let mut xh = vec![[0.0; 3]; nb];
    let mut uh = vec![[0.0; 3]; nb];
    milank::nbody::coords::inertial_to_democratic(&m, &x, &v, &mut xh, &mut uh);
    let h = 8.0 / DAYS_PER_YEAR;
    let run = |isa: LaneIsa| {
        let mut l8 = Lanes8::new(&xh, &uh, &gm, &vec![0.0; nb], &vec![0.0; nb * nb]);
        assert!(l8.set_isa(isa));
        for _ in 0..100 {
            l8.drift(h);
            l8.interaction(0.5 * h, h);
        }
        let (mut xs, mut us) = (xh.clone(), uh.clone());
        l8.store_state(&mut xs, &mut us);
        (xs, us)
    };
    let (xb, ub) = run(LaneIsa::Baseline);
    let mut tested = 0;
    for isa in [LaneIsa::Avx2, LaneIsa::Avx512] {
        if !is_supported(isa) {
            println!("{isa:?}: not on this CPU");
            continue;
        }
        let (xa, ua) = run(isa);
        let d = max_rel_diff(&xa[1..], &xb[1..]).max(max_rel_diff(&ua[1..], &ub[1..]));
        println!("{isa:?} vs baseline after 100 steps: {d:.3e}");
        assert!(d < 1e-12, "{isa:?}: {d:.3e}");
        tested += 1;
    }
    // A CPU without the instruction set refuses it instead of faulting.
    let mut l8 = Lanes8::new(&xh, &uh, &gm, &vec![0.0; nb], &vec![0.0; nb * nb]);
    for isa in [LaneIsa::Avx2, LaneIsa::Avx512] {
        assert_eq!(l8.set_isa(isa), is_supported(isa));
    }
    println!("{tested} instruction-set versions compared with the baseline");
}

/// A close encounter is found by the lanes as by the scalar kick: same error, same time.
#[test]
fn lanes_detect_close_encounters() {
    let el = |a: f64, e: f64, varpi: f64| Elements {
        a_au: a,
        e,
        inc: 0.0,
        longa: 0.0,
        varpi,
        mean_anomaly: 0.0,
    };
    // Crossing orbits: 1 au circular and a 0.4-eccentric orbit reaching 1.3 au.
    let planets = [
        (3e-6, el(0.5, 0.0, 0.0)),
        (1e-4, el(1.0, 0.0, 0.0)),
        (1e-4, el(0.93, 0.4, 2.0)),
    ];
    let run = |vec: bool| {
        let mut s = Simulation::from_elements(
            1.0,
            &planets,
            ElementFrame::Heliocentric,
            dh_options(0.002, vec),
        )
        .unwrap();
        let r = s.integrate_to(200.0);
        (r, s.t_yr())
    };
    let (ra, ta) = run(false);
    let (rb, tb) = run(true);
    match (&ra, &rb) {
        (Err(Error::Stopped { reason: ma, .. }), Err(Error::Stopped { reason: mb, .. })) => {
            let (ma, mb) = (ma.to_string(), mb.to_string());
            println!("scalar: t = {ta} yr: {ma}\nlanes:  t = {tb} yr: {mb}");
            assert_eq!(ta, tb);
            assert!(
                mb.contains("close encounter between body 2 and body 3"),
                "{mb}"
            );
        }
        other => panic!("expected two encounter stops, got {other:?}"),
    }
}

/// The lanes run the democratic map only (the type allows no other pairing: no corrector,
/// democratic heliocentric coordinates) and hold at most 8 planets (refused with a message
/// naming the map).
#[test]
fn lanes_are_the_democratic_map_and_hold_at_most_8_planets() {
    let lanes = NbodyMap::DemocraticLanes;
    assert_eq!(lanes.coordinates(), Coordinates::DemocraticHeliocentric);
    assert_eq!(lanes.corrector_order(), 0);
    assert!(lanes.vectorized());
    assert_eq!(lanes.max_planets(), Some(8));
    let planets: Vec<(f64, Elements)> = (0..9)
        .map(|k| {
            (
                1e-6,
                Elements {
                    a_au: 1.0 + 0.5 * k as f64,
                    e: 0.01,
                    inc: 0.01,
                    longa: 0.0,
                    varpi: 0.0,
                    mean_anomaly: k as f64,
                },
            )
        })
        .collect();
    let e = Simulation::from_elements(1.0, &planets, ElementFrame::Jacobi, dh_options(0.02, true))
        .unwrap_err();
    assert!(e.to_string().contains("at most 8 planets"), "{e}");
}

/// The scalar fallback inside the lanes and random inputs: no panics for tiny/huge steps.
#[test]
fn lanes_survive_extreme_steps() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (_, m, x, v) = nbody_common::solar_system();
    for _ in 0..20 {
        let dt = 10f64.powf(rng.gen_range(-6.0..1.5));
        let mut s = Simulation::from_barycentric(&m, &x, &v, dh_options(dt, true)).unwrap();
        for _ in 0..5 {
            s.step();
        }
        let st = s.synchronized();
        assert!(st.pos_au.iter().flatten().all(|c| c.is_finite()), "dt {dt}");
    }
}

/// `[run] nbody_map = "democratic_lanes"` drives the spin solver with the same orbits as
/// `"democratic"` (Kepler-62 A, planet f's spin, 300 yr): e agrees to 1e-9 (the orbits differ
/// by rounding); the obliquity to 1e-8 rad, the spin integrator's own error at tolerance
/// 1e-10 (its adaptive steps follow the rounding-level orbit differences; DOP853 and
/// Dormand-Prince 5(4) runs of f differ by 1.6e-8 rad, README "Performance"). Measured
/// 1.2e-9 rad.
#[test]
fn case_nbody_map_lanes_matches_democratic() {
    let run = |map: NbodyMap| {
        let mut case = milank::case::Case::from_file(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("validation/cases/kepler62_A.toml"),
            &Default::default(),
        )
        .unwrap();
        case.run.model = milank::simulate::Model::Nbody;
        case.run.years = 300.0;
        case.run.output_years = 50.0;
        case.run.nbody.map = map;
        case.run().unwrap()
    };
    let a = run(NbodyMap::Democratic);
    let b = run(NbodyMap::DemocraticLanes);
    let f = a.bodies.iter().position(|s| s.spin.is_some()).unwrap();
    let (sa, sb) = (
        a.bodies[f].spin.as_ref().unwrap(),
        b.bodies[f].spin.as_ref().unwrap(),
    );
    let d_obl = sa
        .iter()
        .zip(sb)
        .map(|(p, q)| (p.obliquity_rad - q.obliquity_rad).abs())
        .fold(0.0, f64::max);
    let d_e = a.bodies[f]
        .orbit
        .iter()
        .zip(&b.bodies[f].orbit)
        .map(|(p, q)| (p.elements().0 - q.elements().0).abs())
        .fold(0.0, f64::max);
    println!("democratic vs democratic_lanes, 300 yr: |d obliquity| {d_obl:.2e} rad, |d e| {d_e:.2e}; steps {} / {}", a.nbody.as_ref().unwrap().steps, b.nbody.as_ref().unwrap().steps);
    assert_eq!(a.nbody.unwrap().steps, b.nbody.unwrap().steps);
    assert!(d_obl < 1e-8 && d_e < 1e-9, "{d_obl:.2e} {d_e:.2e}");
}

/// The Jacobi map with its drifts (and, for at most 8 planets, its planet-pair forces) on
/// lanes follows the scalar Jacobi map (the oracle: same map and corrector, scalar Kepler
/// solver and pair loop) to rounding, Lyapunov-amplified, over 100 yr of the Sun + 8 planets
/// at 8 d; both conserve energy alike (corrector 11: |dE/E| ~ 1e-11, Rein & Tamayo 2015).
#[test]
fn jacobi_lanes_match_the_scalar_jacobi_map_solar_system() {
    // Without and with GR on every planet (the lane kick carries the GR term and the star's
    // reaction: src/nbody/jacobi_lanes.rs).
    for gr in [false, true] {
        jacobi_lanes_vs_scalar(gr);
    }
}

fn jacobi_lanes_vs_scalar(gr: bool) {
    let (names, m, x, v) = nbody_common::solar_system();
    let dt = 8.0 / DAYS_PER_YEAR;
    let c = milank::nbody::Corrector::Order11;
    let mk = |map| {
        let mut o = WhOptions::new(dt).with_map(map);
        o.gr = vec![gr; m.len() - 1];
        let mut s = Simulation::from_barycentric(&m, &x, &v, o).unwrap();
        s.set_names(&names).unwrap();
        s
    };
    let mut a = mk(NbodyMap::Jacobi { corrector: c });
    let mut b = mk(NbodyMap::JacobiLanes { corrector: c });
    let e0 = a.energy();
    let mut worst = 0.0f64;
    for k in 1..=10 {
        let t = 10.0 * k as f64;
        a.integrate_to(t).unwrap();
        b.integrate_to(t).unwrap();
        let (sa, sb) = (a.synchronized(), b.synchronized());
        worst = worst
            .max(max_rel_diff(&sb.pos_au[1..], &sa.pos_au[1..]))
            .max(max_rel_diff(&sb.vel_au_yr[1..], &sa.vel_au_yr[1..]));
    }
    let ea = ((a.energy() - e0) / e0).abs();
    let eb = ((b.energy() - e0) / e0).abs();
    println!("jacobi lanes vs scalar over 100 yr (GR {gr}): max relative state difference {worst:.3e}; |dE/E| scalar {ea:.3e}, lanes {eb:.3e}");
    assert!(worst < 1e-9, "GR {gr}: {worst:.3e}");
    assert!(eb < 1e-10, "GR {gr}: {eb:.3e}");
}

/// More than 8 planets: the Sun + 8 planets + 4 massive test bodies beyond Neptune (12
/// planets, two lane groups, the kick scalar) on the Jacobi lane map follow the scalar
/// Jacobi map to rounding, and energy is conserved at the corrected level.
#[test]
fn jacobi_lanes_hold_more_than_eight_planets() {
    let (_, mut m, mut x, mut v) = nbody_common::solar_system();
    let gm0 = G_AU3_MSUN_YR2 * m[0];
    for (k, a) in [39.5f64, 45.0, 52.0, 60.0].iter().enumerate() {
        let ph = 0.7 * k as f64 + 0.3;
        let vc = (gm0 / a).sqrt();
        m.push(1e-8);
        x.push([a * ph.cos(), a * ph.sin(), 0.02 * a * (k as f64 - 1.5)]);
        v.push([-vc * ph.sin(), vc * ph.cos(), 0.0]);
    }
    let dt = 8.0 / DAYS_PER_YEAR;
    let c = milank::nbody::Corrector::Order11;
    // Without and with GR on every planet (the star terms run on both lane groups).
    for gr in [false, true] {
        let mk = |map| {
            let mut o = WhOptions::new(dt).with_map(map);
            o.gr = vec![gr; m.len() - 1];
            Simulation::from_barycentric(&m, &x, &v, o)
        };
        let mut a = mk(NbodyMap::Jacobi { corrector: c }).unwrap();
        let mut b = mk(NbodyMap::JacobiLanes { corrector: c }).unwrap();
        assert_eq!(b.n_bodies(), 13);
        let e0 = a.energy();
        a.integrate_to(50.0).unwrap();
        b.integrate_to(50.0).unwrap();
        let (sa, sb) = (a.synchronized(), b.synchronized());
        let d = max_rel_diff(&sb.pos_au[1..], &sa.pos_au[1..])
            .max(max_rel_diff(&sb.vel_au_yr[1..], &sa.vel_au_yr[1..]));
        let eb = ((b.energy() - e0) / e0).abs();
        println!(
            "12 planets (GR {gr}), jacobi lanes vs scalar over 50 yr: {d:.3e}; lanes |dE/E| {eb:.3e}"
        );
        assert!(d < 1e-9, "GR {gr}: {d:.3e}");
        assert!(eb < 1e-10, "GR {gr}: {eb:.3e}");
    }
}

/// Fewer than 8 planets (dummy lanes), GR on some, Kepler-62-like compact system: the Jacobi
/// lane map follows its scalar oracle to rounding, with every corrector order (the corrector
/// is shared by the two map types, src/nbody/maps/corrector.rs), and conserves energy alike.
/// Measured over 20 yr: state differences 0.9e-10 .. 2.9e-10.
#[test]
fn jacobi_lanes_match_with_dummy_lanes_and_gr() {
    let (ms, planets) = nbody_common::kepler62();
    let pb = std::f64::consts::TAU
        * (planets[0].1.a_au.powi(3) / (G_AU3_MSUN_YR2 * (ms + planets[0].0))).sqrt();
    for order in [0, 3, 5, 7, 11, 17] {
        let corrector = milank::nbody::Corrector::of_order(order).unwrap();
        let mk = |map| {
            let mut o = WhOptions::new(pb / 20.0).with_map(map);
            o.gr = vec![true, false, true, false, true];
            Simulation::from_elements(ms, &planets, ElementFrame::Jacobi, o).unwrap()
        };
        let mut a = mk(NbodyMap::Jacobi { corrector });
        let mut b = mk(NbodyMap::JacobiLanes { corrector });
        let e0 = a.energy();
        a.integrate_to(20.0).unwrap();
        b.integrate_to(20.0).unwrap();
        let (sa, sb) = (a.synchronized(), b.synchronized());
        let d =
            max_rel_diff(&sb.pos_au, &sa.pos_au).max(max_rel_diff(&sb.vel_au_yr, &sa.vel_au_yr));
        let ea = ((a.energy() - e0) / e0).abs();
        let eb = ((b.energy() - e0) / e0).abs();
        println!("Kepler-62 (5 planets, 3 dummies), corrector {order}, 20 yr: jacobi lanes vs scalar {d:.3e}; |dE/E| scalar {ea:.3e}, lanes {eb:.3e}");
        assert!(d < 1e-9, "corrector {order}: {d:.3e}");
        // Measured: the errors agree to 0.1% up to order 11 (2.8e-8 .. 3.3e-12); at order 17
        // (1.6e-12) the rounding-level state difference moves them by 2%.
        assert!(
            (ea - eb).abs() <= 0.05 * ea + 1e-13,
            "corrector {order}: {ea:.3e} vs {eb:.3e}"
        );
    }
}

/// A close encounter is found by the Jacobi lanes as by the scalar Jacobi kick: same time,
/// same pair (the lanes' pair pass flags it, the scalar scan names it).
#[test]
fn jacobi_lanes_detect_close_encounters() {
    let el = |a: f64, e: f64, varpi: f64| Elements {
        a_au: a,
        e,
        inc: 0.0,
        longa: 0.0,
        varpi,
        mean_anomaly: 0.0,
    };
    let planets = [
        (3e-6, el(0.5, 0.0, 0.0)),
        (1e-4, el(1.0, 0.0, 0.0)),
        (1e-4, el(0.93, 0.4, 2.0)),
    ];
    let c = milank::nbody::Corrector::Order11;
    let run = |map| {
        let o = WhOptions::new(0.002).with_map(map);
        let mut s =
            Simulation::from_elements(1.0, &planets, ElementFrame::Heliocentric, o).unwrap();
        let r = s.integrate_to(200.0);
        (r, s.t_yr())
    };
    let (ra, ta) = run(NbodyMap::Jacobi { corrector: c });
    let (rb, tb) = run(NbodyMap::JacobiLanes { corrector: c });
    match (&ra, &rb) {
        (Err(Error::Stopped { reason: ma, .. }), Err(Error::Stopped { reason: mb, .. })) => {
            let (ma, mb) = (ma.to_string(), mb.to_string());
            println!("scalar: t = {ta} yr: {ma}\nlanes:  t = {tb} yr: {mb}");
            assert_eq!(ta, tb);
            for m in [&ma, &mb] {
                assert!(
                    m.contains("close encounter between body 2 and body 3"),
                    "{m}"
                );
            }
        }
        other => panic!("expected two encounter stops, got {other:?}"),
    }
}

/// The lane maps against their scalar oracles when driven step by step with every output in
/// between (what the orbit filter and the run loop do): raw heliocentric and inertial
/// states every step, an in-place synchronisation, a reversal of dt. The lazy bookkeeping
/// (the lanes holding a newer state, reloading after a synchronisation or a check) is the
/// interface's, the same for every map, so the pairs stay together to rounding (measured:
/// 6.7e-12 for the Jacobi pair, 1.3e-11 for the democratic pair).
#[test]
fn lane_maps_match_their_oracles_through_outputs_and_reversal() {
    let (_, m, x, v) = nbody_common::solar_system();
    let dt = 8.0 / DAYS_PER_YEAR;
    let c = milank::nbody::Corrector::Order11;
    let pairs = [
        (
            NbodyMap::Jacobi { corrector: c },
            NbodyMap::JacobiLanes { corrector: c },
        ),
        (NbodyMap::Democratic, NbodyMap::DemocraticLanes),
    ];
    let n = m.len();
    for (scalar, lanes) in pairs {
        let mk = |map| Simulation::from_barycentric(&m, &x, &v, WhOptions::new(dt).with_map(map));
        let (mut a, mut b) = (mk(scalar).unwrap(), mk(lanes).unwrap());
        let (mut ra, mut va) = (vec![[0.0; 3]; n - 1], vec![[0.0; 3]; n - 1]);
        let (mut rb, mut vb) = (vec![[0.0; 3]; n - 1], vec![[0.0; 3]; n - 1]);
        let mut worst = 0.0f64;
        for k in 0..2000 {
            if k == 1000 {
                a.synchronize();
                b.synchronize();
                a.set_dt_yr(-dt).unwrap();
                b.set_dt_yr(-dt).unwrap();
            }
            a.step();
            b.step();
            if k % 10 == 9 {
                a.check().unwrap();
                b.check().unwrap();
            }
            a.raw_heliocentric(&mut ra, &mut va);
            b.raw_heliocentric(&mut rb, &mut vb);
            worst = worst
                .max(max_rel_diff(&rb, &ra))
                .max(max_rel_diff(&vb, &va));
            let pa = a.raw_positions().to_vec();
            let pb = b.raw_positions().to_vec();
            worst = worst.max(max_rel_diff(&pb[1..], &pa[1..]));
        }
        let (sa, sb) = (a.synchronized(), b.synchronized());
        worst = worst
            .max(max_rel_diff(&sb.pos_au[1..], &sa.pos_au[1..]))
            .max(max_rel_diff(&sb.vel_au_yr[1..], &sa.vel_au_yr[1..]));
        println!(
            "{} vs {}: 1000 steps forward, 1000 back, outputs every step: {worst:.3e}",
            lanes.as_str(),
            scalar.as_str()
        );
        assert_eq!(a.t_yr(), b.t_yr());
        assert!(worst < 1e-9, "{}: {worst:.3e}", lanes.as_str());
    }
}
