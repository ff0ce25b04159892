//! The Wisdom-Holman map (Wisdom & Holman 1991; WHFast, Rein & Tamayo 2015): energy error
//! bounded without secular growth (Sun + 8 planets, Kepler-62), time reversibility, lazy
//! outputs, coordinates, and input validation.
//!
//! The 1e5-yr runs are `#[ignore]`d: run by the validation suite:
//! `cargo test --release -- --ignored`. The default tests run the same set-ups for shorter
//! spans with the same bounds: the WH energy error is bounded and oscillatory (the map
//! conserves a shadow Hamiltonian), so the bound does not depend on the length of the run.

mod nbody_common;

use milank::constants::{DAYS_PER_YEAR, G_AU3_MSUN_YR2};
use milank::elements::{norm, sub, wrap_pi, Elements, Vec3};
use milank::nbody::coords::{
    democratic_to_inertial, heliocentric_to_barycentric, inertial_to_democratic,
    inertial_to_heliocentric, inertial_to_jacobi, jacobi_to_heliocentric, jacobi_to_inertial,
};
use milank::nbody::diagnostics::linear_trend;
use milank::nbody::{Corrector, ElementFrame, NbodyMap, Simulation, WhOptions};
use milank::Error;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Energy-error statistics of a run sampled at `n_out` synchronised outputs.
struct EnergyRun {
    max: f64,
    median: f64,
    last: f64,
    /// Fitted slope of |dE/E| times the length of the run, and its (naive) standard error.
    drift: f64,
    drift_se: f64,
    max_first_half: f64,
    max_second_half: f64,
}

fn energy_run(sim: &mut Simulation, t_end_yr: f64, n_out: usize) -> EnergyRun {
    let e0 = sim.energy();
    let (mut ts, mut es) = (Vec::with_capacity(n_out), Vec::with_capacity(n_out));
    for k in 1..=n_out {
        sim.integrate_to(t_end_yr * k as f64 / n_out as f64)
            .unwrap();
        ts.push(sim.t_yr());
        es.push(((sim.energy() - e0) / e0).abs());
    }
    let (slope, se) = linear_trend(&ts, &es).unwrap();
    let mut sorted = es.clone();
    sorted.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let half = n_out / 2;
    let mx = |s: &[f64]| s.iter().cloned().fold(0.0, f64::max);
    EnergyRun {
        max: mx(&es),
        median: sorted[n_out / 2],
        last: *es.last().unwrap(),
        drift: slope * t_end_yr,
        drift_se: se * t_end_yr,
        max_first_half: mx(&es[..half]),
        max_second_half: mx(&es[half..]),
    }
}

fn report(name: &str, r: &EnergyRun) {
    println!(
        "{name}: |dE/E| max {:.3e} median {:.3e} last {:.3e}; fitted drift over the run {:.3e} +- {:.3e}; max 1st/2nd half {:.3e} / {:.3e}",
        r.max, r.median, r.last, r.drift, r.drift_se, r.max_first_half, r.max_second_half
    );
}

/// No secular growth: the linear trend fitted to |dE/E| (growth only: a falling trend is
/// not growth) accounts for less than a quarter of the error bound over the run, and the
/// second half of the run is not worse than the first by more than a factor 2 (a linear
/// drift from zero would make it about 2x, a random walk sqrt(3)x, a bounded error ~1x).
fn assert_no_secular_growth(r: &EnergyRun, bound: f64) {
    assert!(
        r.drift < 0.25 * bound,
        "trend {:.3e} vs bound {bound:.1e}",
        r.drift
    );
    assert!(
        r.max_second_half < 2.0 * r.max_first_half,
        "{:.3e} vs {:.3e}",
        r.max_second_half,
        r.max_first_half
    );
}

fn solar_system_sim(corrector: u32) -> Simulation {
    let (names, m, x, v) = nbody_common::solar_system();
    let mut o = WhOptions::new(8.0 / DAYS_PER_YEAR);
    o.map = NbodyMap::Jacobi {
        corrector: Corrector::of_order(corrector).unwrap(),
    };
    let mut sim = Simulation::from_barycentric(&m, &x, &v, o).unwrap();
    sim.set_names(&names).unwrap();
    sim
}

fn kepler62_sim(corrector: u32) -> Simulation {
    kepler62_sim_dt(corrector, 20.0)
}

/// Kepler-62 A at dt = P_b / `steps_per_pb`.
fn kepler62_sim_dt(corrector: u32, steps_per_pb: f64) -> Simulation {
    let (ms, planets) = nbody_common::kepler62();
    let pb = std::f64::consts::TAU
        * (planets[0].1.a_au.powi(3) / (G_AU3_MSUN_YR2 * (ms + planets[0].0))).sqrt();
    let mut o = WhOptions::new(pb / steps_per_pb);
    o.map = NbodyMap::Jacobi {
        corrector: Corrector::of_order(corrector).unwrap(),
    };
    Simulation::from_elements(ms, &planets, ElementFrame::Jacobi, o).unwrap()
}

/// Sun + 8 planets (DE421), dt = 8 d, corrector 11, 1e4 yr: |dE/E| <= 1e-10, no trend.
#[test]
fn solar_system_energy_1e4_yr() {
    let mut sim = solar_system_sim(11);
    let r = energy_run(&mut sim, 1e4, 1000);
    report("Sun+8, 1e4 yr", &r);
    assert!(r.max <= 1e-10);
    assert_no_secular_growth(&r, 1e-10);
}

/// Run by the validation suite: cargo test --release -- --ignored
#[test]
#[ignore]
fn solar_system_energy_1e5_yr() {
    let mut sim = solar_system_sim(11);
    let r = energy_run(&mut sim, 1e5, 2000);
    report("Sun+8, 1e5 yr", &r);
    assert!(r.max <= 1e-10);
    assert_no_secular_growth(&r, 1e-10);
}

/// Kepler-62, dt = P_b/20, corrector 11, 1e3 yr: median |dE/E| <= 2e-11, max <= 1e-10
/// (measured 5.3e-12 and 4.0e-11). REBOUND 5.2.2 WHFast in the same set-up
/// (validation/peers/rebound_whfast_bench.py) gives max 6.4e-11, median 2.9e-12 over 1e4
/// outputs in 100 yr. Unlike the Sun + 8 planets, the error envelope of this compact system
/// changes on secular time scales, so the 1e5-yr run below has its own, larger bound.
#[test]
fn kepler62_energy_1e3_yr() {
    let mut sim = kepler62_sim(11);
    let r = energy_run(&mut sim, 1e3, 1000);
    report("Kepler-62, 1e3 yr", &r);
    assert!(r.median <= 2e-11 && r.max <= 1e-10);
    assert_no_secular_growth(&r, 1e-10);
}

/// Run by the validation suite: cargo test --release -- --ignored
///
/// Measured (2000 outputs): max 6.4e-10, median 3.0e-10, last 1.9e-10, trend -3.1e-10
/// (falling); REBOUND 5.2.2 WHFast, same set-up (200 outputs): max 1.38e-9, median
/// 2.9e-10, last 1.3e-9. The target 2e-11 of the issue is not reached by either code at
/// dt = P_b/20; the bound here is parity with the peer: max <= 1e-9, median <= 5e-10.
///
/// Why: the error is not round-off but the map's, and it scales steeply with dt (REBOUND
/// over 1e4 yr: max 3.4e-7 at P_b/10, 5.2e-10 at P_b/20, 6.4e-12 at P_b/40), as when the
/// interaction term varies fast: planets c and d sit 2.1% from 3:2 with orbits 0.015-0.02 au
/// apart at their closest (MOID, 5-6 Hill radii of d), and the error jumps at their
/// conjunctions. It depends on the initial phases, which the paper does not give: REBOUND
/// over 1e5 yr with the same elements gives max 9.5e-10 (heliocentric elements), 1.7e-10
/// (all mean longitudes 0), 2.1e-10, 5.1e-10, 3.5e-10 (three random mean anomalies), never
/// 2e-11. Its other kernels (corrector 17 + corrector2, lazy/modified-kick/composition) give
/// 1.1e-10 to 2.9e-10 over 1e4 yr. The bar is met at dt = P_b/40: see the next test.
#[test]
#[ignore]
fn kepler62_energy_1e5_yr() {
    let mut sim = kepler62_sim(11);
    let r = energy_run(&mut sim, 1e5, 2000);
    report("Kepler-62, 1e5 yr", &r);
    assert!(r.median <= 5e-10 && r.max <= 1e-9);
    assert_no_secular_growth(&r, 1e-9);
}

/// The Kepler-62 bar (max |dE/E| <= 2e-11 over 1e5 yr, corrector 11) at half the
/// step, dt = P_b/40 (twice the cost): measured max 7.3e-12, median 2.3e-13 (400 outputs);
/// REBOUND 5.2.2 WHFast in the same set-up: see validation/peers/README.md.
#[test]
#[ignore]
fn kepler62_energy_1e5_yr_half_step() {
    let mut sim = kepler62_sim_dt(11, 40.0);
    let r = energy_run(&mut sim, 1e5, 400);
    report("Kepler-62, dt = P_b/40, 1e5 yr", &r);
    assert!(r.max <= 2e-11, "{:.3e}", r.max);
    assert_no_secular_growth(&r, 2e-11);
}

/// The correctors do what they claim: at dt = 8 d the error falls with the order (the
/// uncorrected map has the O(eps dt^2) error, ~1e-8 for the Sun + 8 planets).
#[test]
fn correctors_reduce_the_energy_error() {
    let mut maxima = Vec::new();
    for order in [0, 3, 5, 7, 11, 17] {
        let mut sim = solar_system_sim(order);
        let r = energy_run(&mut sim, 200.0, 200);
        maxima.push((order, r.max));
    }
    println!("corrector order -> max |dE/E| over 200 yr: {maxima:?}");
    assert!(
        maxima[0].1 > 1e-9,
        "uncorrected map should show O(eps dt^2)"
    );
    assert!(maxima[1].1 < 0.2 * maxima[0].1);
    assert!(maxima[4].1 < 1e-10 && maxima[5].1 < 1e-10);
}

fn max_rel_diff(a: &[Vec3], b: &[Vec3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| norm(sub(*x, *y)) / norm(*y).max(1e-300))
        .fold(0.0, f64::max)
}

/// Step +dt N times, then -dt N times: back to the start to ~1e-12 (uncorrected map:
/// exactly reversible up to rounding). Round-off in the semi-major axes is sheared into
/// phase, so the return error grows like N^1.5 (measured 2.6e-11 at N = 2000); N = 250 here.
/// With corrector 11 the approximate corrector is even in dt only up to its truncation
/// error, which here is below round-off (measured 2.3e-13).
#[test]
fn reversibility_of_the_map() {
    const N: usize = 250;
    for (order, tol) in [(0, 1e-12), (11, 1e-12)] {
        let mut sim = solar_system_sim(order);
        let s0 = sim.synchronized();
        for _ in 0..N {
            sim.step();
        }
        sim.set_dt_yr(-sim.dt_yr()).unwrap();
        for _ in 0..N {
            sim.step();
        }
        sim.synchronize();
        let s1 = sim.synchronized();
        let ex = max_rel_diff(&s1.pos_au[1..], &s0.pos_au[1..]);
        let ev = max_rel_diff(&s1.vel_au_yr[1..], &s0.vel_au_yr[1..]);
        println!("reversibility (corrector {order}, {N} steps each way): position {ex:.3e}, velocity {ev:.3e}; t = {}", s1.t_yr);
        assert!(ex < tol && ev < tol, "corrector {order}: {ex:.3e} {ev:.3e}");
        assert!(s1.t_yr.abs() < 1e-12);
    }
}

/// Integrating into the past conserves energy the same way (negative dt).
#[test]
fn negative_dt_integrates_into_the_past() {
    let (m, x, v) = {
        let (_, m, x, v) = nbody_common::solar_system();
        (m, x, v)
    };
    let mut o = WhOptions::new(-8.0 / DAYS_PER_YEAR);
    o.map = NbodyMap::Jacobi {
        corrector: Corrector::of_order(11).unwrap(),
    };
    let mut sim = Simulation::from_barycentric(&m, &x, &v, o).unwrap();
    let e0 = sim.energy();
    sim.integrate_to(-1000.0).unwrap();
    assert!(
        sim.t_yr() <= -999.97 && sim.t_yr() > -1000.0,
        "t = {}",
        sim.t_yr()
    );
    let de = ((sim.energy() - e0) / e0).abs();
    println!("backwards 1000 yr: |dE/E| = {de:.3e}");
    assert!(de < 1e-10);
    // The other direction is refused with a clear message.
    let err = sim.integrate_to(0.0).unwrap_err();
    assert!(err.to_string().contains("behind the current time"), "{err}");
}

/// Outputs (synchronised copies) do not disturb the lazy state: identical bits.
#[test]
fn outputs_do_not_disturb_the_run() {
    let mut a = kepler62_sim(11);
    let mut b = kepler62_sim(11);
    for k in 0..300 {
        a.step();
        b.step();
        if k % 7 == 0 {
            let _ = a.synchronized();
            let _ = a.energy();
        }
    }
    let (sa, sb) = (a.synchronized(), b.synchronized());
    for i in 0..sa.pos_au.len() {
        assert_eq!(sa.pos_au[i], sb.pos_au[i]);
        assert_eq!(sa.vel_au_yr[i], sb.vel_au_yr[i]);
    }
    // One lazy step equals one synchronised-by-hand step sequence in time.
    assert!((a.t_yr() - 300.0 * a.dt_yr()).abs() < 1e-15);
}

/// Total angular momentum is conserved to rounding (every operator of the map is
/// rotation-invariant and conserves it exactly).
#[test]
fn angular_momentum_conserved() {
    let mut sim = solar_system_sim(11);
    let l0 = sim.angular_momentum();
    sim.integrate_to(2000.0).unwrap();
    let dl = norm(sub(sim.angular_momentum(), l0)) / norm(l0);
    println!("Sun+8 2000 yr: |dL|/|L| = {dl:.3e}");
    assert!(dl < 1e-12);
}

/// Democratic heliocentric coordinates (no corrector) give the same orbits as Jacobi: an
/// independent splitting of the same Hamiltonian. Orbital phases differ by the uncorrected
/// DH map's O(eps dt^2) mean-motion error (Mercury: ~6e-4 rad in 100 yr at dt = 2 d), so the
/// comparison is on the shapes of the orbits (a, e, i) and, loosely, positions.
#[test]
fn democratic_heliocentric_agrees_with_jacobi() {
    let (_, m, x, v) = nbody_common::solar_system();
    let mut oj = WhOptions::new(2.0 / DAYS_PER_YEAR);
    oj.map = NbodyMap::Jacobi {
        corrector: Corrector::of_order(11).unwrap(),
    };
    let mut od = WhOptions::new(2.0 / DAYS_PER_YEAR);
    od.map = NbodyMap::Democratic;
    let mut sj = Simulation::from_barycentric(&m, &x, &v, oj).unwrap();
    let mut sd = Simulation::from_barycentric(&m, &x, &v, od).unwrap();
    let e0 = sd.energy();
    sj.integrate_to(100.0).unwrap();
    sd.integrate_to(100.0).unwrap();
    let (a, b) = (sj.synchronized(), sd.synchronized());
    let dx = max_rel_diff(&b.pos_au[1..], &a.pos_au[1..]);
    let (ea, eb) = (
        a.heliocentric_elements().unwrap(),
        b.heliocentric_elements().unwrap(),
    );
    let mut worst = [0.0f64; 3];
    for (p, q) in ea.iter().zip(&eb) {
        worst[0] = worst[0].max((p.a_au - q.a_au).abs() / p.a_au);
        worst[1] = worst[1].max((p.e - q.e).abs());
        worst[2] = worst[2].max((p.inc - q.inc).abs());
    }
    let de = ((sd.energy() - e0) / e0).abs();
    println!("DH vs Jacobi after 100 yr: max |da/a| {:.3e}, |de| {:.3e}, |di| {:.3e} rad; max relative position difference {dx:.3e}; DH |dE/E| {de:.3e}", worst[0], worst[1], worst[2]);
    assert!(
        worst[0] < 1e-6 && worst[1] < 1e-6 && worst[2] < 1e-7,
        "{worst:?}"
    );
    assert!(dx < 2e-3, "{dx:.3e}");
    assert!(de < 1e-9, "{de:.3e}");
}

/// Coordinate conversions are exact inverses (random systems, masses spanning 1e-9..1e-2).
#[test]
fn coordinate_round_trips() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..200 {
        let n = rng.gen_range(2..10);
        let mut m = vec![rng.gen_range(0.5..2.0)];
        for _ in 1..n {
            m.push(10f64.powf(rng.gen_range(-9.0..-2.0)));
        }
        let rv = |rng: &mut ChaCha8Rng, s: f64| -> Vec3 {
            [
                rng.gen_range(-s..s),
                rng.gen_range(-s..s),
                rng.gen_range(-s..s),
            ]
        };
        let x: Vec<Vec3> = (0..n).map(|_| rv(&mut rng, 30.0)).collect();
        let v: Vec<Vec3> = (0..n).map(|_| rv(&mut rng, 10.0)).collect();
        let mut xj = vec![[0.0; 3]; n];
        let mut back = vec![[0.0; 3]; n];
        inertial_to_jacobi(&m, &x, &mut xj);
        jacobi_to_inertial(&m, &xj, &mut back);
        assert!(
            max_rel_diff(&back, &x) < 1e-13,
            "jacobi {:.2e}",
            max_rel_diff(&back, &x)
        );
        // Jacobi -> heliocentric by the running sum, against r_i - r_0 of the inertial
        // vectors (weights m_j / eta_j written out here, not taken from the library).
        let w: Vec<f64> = (0..n).map(|j| m[j] / m[..=j].iter().sum::<f64>()).collect();
        let mut hel = vec![[0.0; 3]; n - 1];
        jacobi_to_heliocentric(&w, &xj, &mut hel);
        let want: Vec<Vec3> = (1..n).map(|i| sub(x[i], x[0])).collect();
        assert!(
            max_rel_diff(&hel, &want) < 1e-13,
            "jacobi -> heliocentric {:.2e}",
            max_rel_diff(&hel, &want)
        );
        let (mut dx, mut du) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
        let (mut bx, mut bv) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
        inertial_to_democratic(&m, &x, &v, &mut dx, &mut du);
        democratic_to_inertial(&m, &dx, &du, &mut bx, &mut bv);
        assert!(max_rel_diff(&bx, &x) < 1e-13 && max_rel_diff(&bv, &v) < 1e-12);
        // Heliocentric -> barycentric puts the barycentre at the origin: compare after
        // removing it from the original.
        let mt: f64 = m.iter().sum();
        let mut c = [0.0; 3];
        let mut cv = [0.0; 3];
        for i in 0..n {
            for k in 0..3 {
                c[k] += m[i] * x[i][k] / mt;
                cv[k] += m[i] * v[i][k] / mt;
            }
        }
        let xc: Vec<Vec3> = x.iter().map(|p| sub(*p, c)).collect();
        let vc: Vec<Vec3> = v.iter().map(|p| sub(*p, cv)).collect();
        let (mut hx, mut hv) = (vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
        inertial_to_heliocentric(&x, &v, &mut hx, &mut hv);
        heliocentric_to_barycentric(&m, &hx, &hv, &mut bx, &mut bv);
        let scale = 30.0;
        let err = bx
            .iter()
            .zip(&xc)
            .map(|(a, b)| norm(sub(*a, *b)) / scale)
            .fold(0.0, f64::max);
        let errv = bv
            .iter()
            .zip(&vc)
            .map(|(a, b)| norm(sub(*a, *b)) / 10.0)
            .fold(0.0, f64::max);
        assert!(err < 1e-14 && errv < 1e-14, "{err:.2e} {errv:.2e}");
    }
}

/// Elements in -> the same elements out (Jacobi and heliocentric frames).
#[test]
fn elements_round_trip() {
    let (ms, planets) = nbody_common::kepler62();
    for frame in [ElementFrame::Jacobi, ElementFrame::Heliocentric] {
        let sim = Simulation::from_elements(ms, &planets, frame, WhOptions::new(1e-3)).unwrap();
        let got = match frame {
            ElementFrame::Jacobi => sim.jacobi_elements().unwrap(),
            ElementFrame::Heliocentric => sim.heliocentric_elements().unwrap(),
        };
        for (g, (_, w)) in got.iter().zip(&planets) {
            assert!((g.a_au - w.a_au).abs() < 1e-13 * w.a_au);
            assert!((g.e - w.e).abs() < 1e-12);
            assert!((g.inc - w.inc).abs() < 1e-12);
            assert!(wrap_pi(g.longa - w.longa).abs() < 1e-10);
            assert!(wrap_pi(g.varpi - w.varpi).abs() < 1e-10);
            assert!(wrap_pi(g.mean_anomaly - w.mean_anomaly).abs() < 1e-10);
        }
    }
}

/// Bad input is refused with messages naming the quantity and the allowed range.
#[test]
fn invalid_input_is_refused() {
    let (_, m, x, v) = nbody_common::solar_system();
    let try_opts = |f: &dyn Fn(&mut WhOptions)| {
        let mut o = WhOptions::new(0.01);
        f(&mut o);
        Simulation::from_barycentric(&m, &x, &v, o)
            .map(|_| ())
            .unwrap_err()
            .to_string()
    };
    assert!(try_opts(&|o| o.dt_yr = 0.0).contains("dt_yr"));
    assert!(try_opts(&|o| o.dt_yr = f64::NAN).contains("dt_yr"));
    // Corrector orders other than 0, 3, 5, 7, 11, 17 and correctors outside Jacobi
    // coordinates cannot be built (NbodyMap, Corrector).
    assert_eq!(Corrector::of_order(4), None);
    assert_eq!(Corrector::of_order(17).map(Corrector::order), Some(17));
    assert!(try_opts(&|o| o.gr = vec![true; 3]).contains("one per planet"));
    assert!(try_opts(&|o| o.encounter_hill_factor = -1.0).contains("encounter_hill_factor"));
    let mut bad_m = m.clone();
    bad_m[3] = -1e-6;
    let e = Simulation::from_barycentric(&bad_m, &x, &v, WhOptions::new(0.01)).unwrap_err();
    assert!(e.to_string().contains("body 3: mass_msun"), "{e}");
    let e = Simulation::from_barycentric(&m[..3], &x, &v, WhOptions::new(0.01)).unwrap_err();
    assert!(e.to_string().contains("positions"), "{e}");
    let el = Elements {
        a_au: 1.0,
        e: 1.2,
        inc: 0.0,
        longa: 0.0,
        varpi: 0.0,
        mean_anomaly: 0.0,
    };
    let e = Simulation::from_elements(
        1.0,
        &[(1e-6, el)],
        ElementFrame::Jacobi,
        WhOptions::new(0.01),
    )
    .unwrap_err();
    assert!(e.to_string().contains("e = 1.2 must be in [0, 1)"), "{e}");
    assert!(matches!(e, Error::Physics { .. }));
}

/// `raw_heliocentric` (the orbit filter's per-step input) is `raw_state` less the star, in
/// both coordinate systems, after some lazy (unsynchronised) steps.
#[test]
fn raw_heliocentric_is_raw_state_less_the_star() {
    let el = |a: f64, e: f64| Elements {
        a_au: a,
        e,
        inc: 0.02 * a,
        longa: 0.3 * a,
        varpi: 1.0 + a,
        mean_anomaly: 2.0 * a,
    };
    let planets = [
        (1.7e-7, el(0.39, 0.2)),
        (3e-6, el(1.0, 0.017)),
        (9.5e-4, el(5.2, 0.05)),
        (2.9e-4, el(9.5, 0.06)),
    ];
    let maps = [
        NbodyMap::Jacobi {
            corrector: Corrector::default(),
        },
        NbodyMap::default(),
        NbodyMap::Democratic,
        NbodyMap::DemocraticLanes,
    ];
    for map in maps {
        let o = WhOptions::new(0.01).with_map(map);
        let mut sim = Simulation::from_elements(1.0, &planets, ElementFrame::Jacobi, o).unwrap();
        for _ in 0..37 {
            sim.step();
        }
        let (mut r, mut v) = (vec![[0.0; 3]; 4], vec![[0.0; 3]; 4]);
        sim.raw_heliocentric(&mut r, &mut v);
        let (pos, vel) = sim.raw_state();
        let want_r: Vec<Vec3> = (1..5).map(|i| sub(pos[i], pos[0])).collect();
        let want_v: Vec<Vec3> = (1..5).map(|i| sub(vel[i], vel[0])).collect();
        // Both are sums of the same few terms in another order: rounding only.
        assert!(
            max_rel_diff(&r, &want_r) < 1e-14,
            "{map:?} r {:.2e}",
            max_rel_diff(&r, &want_r)
        );
        assert!(
            max_rel_diff(&v, &want_v) < 1e-14,
            "{map:?} v {:.2e}",
            max_rel_diff(&v, &want_v)
        );
    }
}
