//! Constant-time-lag tides in the Wisdom-Holman map (crates/milank/src/nbody/tides.rs),
//! held to independent references:
//!
//! - the orbit-averaged decay of a close-in planet: the N-body a(t), e(t) (means over
//!   windows of ~100 orbits) against Hut's (1981, A&A 99, 126) secular da/dt, de/dt
//!   integrated with the same spins held fixed (crates/milank/src/tides/ctl.rs, a separate
//!   derivation: the orbit average of the same force);
//! - the conservative limit tau = 0: the energy with the tidal potential is conserved, and
//!   the apsidal precession is the classical 15/2 k2 (m_s/m_t) (R/a)^5 n f(e) (Sterne 1939,
//!   MNRAS 99, 451, apsidal constant k2/2; Ragozzine & Wolf 2009, ApJ 698, 1778);
//! - REBOUNDx 5.1.0 `tides_constant_time_lag` (Baronett et al. 2022) on the same system with
//!   IAS15 and WHFast (data/peers/rebound_tides_ctl.csv, validation/peers/rebound_tides_ctl.py);
//! - a tide-free run keeps the bits it had before the tides existed;
//! - bad parameters are refused, a planet reaching the star stops the run.

use milank::constants::G_AU3_MSUN_YR2;
use milank::elements::{from_state, wrap_pi, Elements};
use milank::error::{Error, StopReason};
use milank::nbody::diagnostics::linear_trend;
use milank::nbody::{Corrector, CtlTide, ElementFrame, NbodyMap, Simulation, WhOptions};
use milank::tides::{ctl, PairState, PerBody, TidalBody};

// The hot Jupiter of the tests (and of validation/peers/rebound_tides_ctl.py): a Sun-like
// star, a Jupiter at 0.025 au (P = 1.44 d), e = 0.1 in the x-y plane, spins along +z.
const M_STAR: f64 = 1.0;
const R_STAR_AU: f64 = 0.004_65;
const K2_STAR: f64 = 0.03;
const TAU_STAR_YR: f64 = 1e-4;
/// The star's rotation period, 10 d.
const P_STAR_YR: f64 = 10.0 / 365.25;
const M_PLANET: f64 = 1e-3;
const R_PLANET_AU: f64 = 4.779e-4;
const K2_PLANET: f64 = 0.3;
/// About 1e3 times a hot Jupiter's (Hansen 2010), so that a decays by ~4% in 100 yr.
const TAU_PLANET_YR: f64 = 3e-5;
/// The planet spins at half the initial mean motion.
const SPIN_OVER_N: f64 = 0.5;
const A0_AU: f64 = 0.025;
const E0: f64 = 0.1;
/// Steps per initial orbit (not an integer: no step-size resonance).
const STEPS_PER_ORBIT: f64 = 20.3;

fn n0() -> f64 {
    (G_AU3_MSUN_YR2 * (M_STAR + M_PLANET) / A0_AU.powi(3)).sqrt()
}

fn period0_yr() -> f64 {
    std::f64::consts::TAU / n0()
}

fn star_tide() -> CtlTide {
    CtlTide::new(
        R_STAR_AU,
        K2_STAR,
        TAU_STAR_YR,
        [0.0, 0.0, std::f64::consts::TAU / P_STAR_YR],
    )
}

fn planet_tide() -> CtlTide {
    CtlTide::new(
        R_PLANET_AU,
        K2_PLANET,
        TAU_PLANET_YR,
        [0.0, 0.0, SPIN_OVER_N * n0()],
    )
}

fn elements(e: f64) -> Elements {
    Elements {
        a_au: A0_AU,
        e,
        inc: 0.0,
        longa: 0.0,
        varpi: 0.0,
        mean_anomaly: 0.0,
    }
}

fn hot_jupiter(map: NbodyMap, tides: &[(usize, CtlTide)], e: f64) -> Simulation {
    let mut o = WhOptions::new(period0_yr() / STEPS_PER_ORBIT).with_map(map);
    for &(body, t) in tides {
        o = o.with_tide(body, t);
    }
    Simulation::from_elements(M_STAR, &[(M_PLANET, elements(e))], ElementFrame::Jacobi, o).unwrap()
}

fn jacobi() -> NbodyMap {
    NbodyMap::Jacobi {
        corrector: Corrector::Order11,
    }
}

/// Heliocentric osculating elements of the planet in the stored (lazy) state: a and e are
/// those of the synchronised state up to the corrector's O(eps) periodic terms (a Kepler
/// drift leaves them unchanged).
fn raw_elements(sim: &mut Simulation) -> Elements {
    let (mut r, mut v) = ([[0.0; 3]; 1], [[0.0; 3]; 1]);
    sim.raw_heliocentric(&mut r, &mut v);
    from_state(G_AU3_MSUN_YR2 * (M_STAR + M_PLANET), r[0], v[0]).unwrap()
}

/// Means of a and e over `windows` consecutive windows of `steps` steps each: (centre time
/// yr, mean a, mean e).
fn window_means(sim: &mut Simulation, windows: usize, steps: usize) -> Vec<(f64, f64, f64)> {
    let mut out = Vec::with_capacity(windows);
    for _ in 0..windows {
        let (mut st, mut sa, mut se) = (0.0, 0.0, 0.0);
        for _ in 0..steps {
            sim.step();
            let el = raw_elements(sim);
            st += sim.t_yr();
            sa += el.a_au;
            se += el.e;
        }
        let k = steps as f64;
        out.push((st / k, sa / k, se / k));
    }
    sim.check().unwrap();
    out
}

/// Hut's secular (a, e) under both tides with the spins fixed, from `(t0, a0, e0)` to each
/// time of `times` (RK4, 200 steps per interval).
fn hut_secular(t0: f64, a0: f64, e0: f64, times: &[f64], star_tau: f64) -> Vec<(f64, f64)> {
    let body = |m: f64, r: f64, k2: f64, spin: f64| TidalBody {
        mass_msun: m,
        radius_au: r,
        k2,
        // Irrelevant to da/dt and de/dt (it sets the spins' rates, not used here).
        rad_gyra: 0.5,
        rot_rate_rad_yr: spin,
        obliquity_rad: 0.0,
    };
    let rates = |a: f64, e: f64| -> (f64, f64) {
        let s = PairState {
            star: body(
                M_STAR,
                R_STAR_AU,
                K2_STAR,
                std::f64::consts::TAU / P_STAR_YR,
            ),
            planet: body(M_PLANET, R_PLANET_AU, K2_PLANET, SPIN_OVER_N * n0()),
            a_au: a,
            e,
        };
        let r = ctl::rates(
            &s,
            PerBody {
                star: star_tau,
                planet: TAU_PLANET_YR,
            },
        )
        .unwrap();
        (r.da_dt_au_yr(), r.de_dt_per_yr())
    };
    let (mut t, mut a, mut e) = (t0, a0, e0);
    let mut out = Vec::new();
    for &tk in times {
        let n = 200;
        let h = (tk - t) / n as f64;
        for _ in 0..n {
            let k1 = rates(a, e);
            let k2 = rates(a + 0.5 * h * k1.0, e + 0.5 * h * k1.1);
            let k3 = rates(a + 0.5 * h * k2.0, e + 0.5 * h * k2.1);
            let k4 = rates(a + h * k3.0, e + h * k3.1);
            a += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            e += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        }
        t = tk;
        out.push((a, e));
    }
    out
}

/// Largest relative difference of the changes (x_k - x_0) between the N-body window means
/// and Hut's equations, for a and for e.
fn decay_against_hut(map: NbodyMap, star_tau: f64) -> (f64, f64, f64, f64) {
    let mut star = star_tide();
    star.tau_yr = star_tau;
    let mut sim = hot_jupiter(map, &[(0, star), (1, planet_tide())], E0);
    // 50 windows of ~500 orbits: ~100 yr, ~5e5 steps.
    let steps = (500.0 * STEPS_PER_ORBIT).round() as usize;
    let w = window_means(&mut sim, 50, steps);
    let times: Vec<f64> = w[1..].iter().map(|x| x.0).collect();
    let hut = hut_secular(w[0].0, w[0].1, w[0].2, &times, star_tau);
    let (mut worst_a, mut worst_e) = (0.0_f64, 0.0_f64);
    for (k, &(a_s, e_s)) in hut.iter().enumerate() {
        let (_, a_n, e_n) = w[k + 1];
        let da_n = a_n - w[0].1;
        let de_n = e_n - w[0].2;
        let da_s = a_s - w[0].1;
        let de_s = e_s - w[0].2;
        worst_a = worst_a.max(((da_n - da_s) / da_s).abs());
        worst_e = worst_e.max(((de_n - de_s) / de_s).abs());
    }
    let last = w.last().unwrap();
    (
        worst_a,
        worst_e,
        (last.1 - w[0].1) / w[0].1,
        (last.2 - w[0].2) / w[0].2,
    )
}

/// The N-body decay of a and e against Hut's orbit-averaged equations. Expected agreement:
/// the averaged equations are first order in the tide, so their error is O(eps) of the
/// rates, eps = 3 k2 (m_0/m_p) (R_p/a)^5 = 2.3e-6; the osculating-minus-mean offset of a
/// (also O(eps) of a) changes with a as a^-5 and so adds O(5 eps) of the change; the
/// splitting error of the dissipative kick is ~0.16 eps (crates/milank/src/nbody/tides.rs);
/// the windows hold ~500 orbits each, their mean of the short-period terms (amplitude
/// ~eps e a) is smaller still. All of it is below 1e-4 of the changes (Delta a/a = -4%,
/// Delta e/e = -22% here); the tolerance 1e-3 leaves room for the mean e over a window,
/// whose decay inside the window is not linear. Dropping the star's tide (5% of da/dt) or
/// the factor 2 of the radial dissipative term fails it.
#[test]
fn decay_matches_hut_ctl_orbit_average() {
    for map in [jacobi(), NbodyMap::Democratic] {
        let (ea, ee, da, de) = decay_against_hut(map, TAU_STAR_YR);
        println!(
            "{}: worst rel. error of Delta a {ea:.3e}, of Delta e {ee:.3e}; Delta a/a {da:.4}, Delta e/e {de:.4}",
            map.as_str()
        );
        assert!(
            da < -0.02 && de < -0.1,
            "decay too small to test: {da} {de}"
        );
        assert!(ea < 1e-3, "{}: Delta a off Hut's by {ea:.3e}", map.as_str());
        assert!(ee < 1e-3, "{}: Delta e off Hut's by {ee:.3e}", map.as_str());
    }
}

/// FNV-1a over the bits of the synchronised barycentric state after 3 yr of a 3-planet
/// system (GR on two of them) on `map`.
fn tide_free_state_fnv(map: NbodyMap) -> u64 {
    let el = |a: f64, e: f64, m: f64| Elements {
        a_au: a,
        e,
        inc: 0.02,
        longa: 0.4,
        varpi: 1.1 + a,
        mean_anomaly: m,
    };
    let planets = [
        (3e-6, el(0.05, 0.1, 0.3)),
        (1e-3, el(0.3, 0.05, 2.0)),
        (5e-5, el(1.1, 0.02, 4.0)),
    ];
    let mut o = WhOptions::new(0.000_51).with_map(map);
    o.gr = vec![true, false, true];
    let mut sim = Simulation::from_elements(1.0, &planets, ElementFrame::Jacobi, o).unwrap();
    assert!(!sim.has_tides());
    sim.integrate_to(3.0).unwrap();
    let s = sim.synchronized();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for v in s.pos_au.iter().chain(s.vel_au_yr.iter()) {
        for c in v {
            for b in c.to_bits().to_le_bytes() {
                h ^= u64::from(b);
                h = h.wrapping_mul(0x0100_0000_01b3);
            }
        }
    }
    h
}

/// Runs without tides are bit-identical to those before the tides existed: the hashes
/// below were printed by this same function on commit 73a359c (before
/// crates/milank/src/nbody/tides.rs), and reprinted unchanged after it. The lane maps' bits
/// depend on the CPU's kernels (AVX-512 differs from AVX2 at rounding,
/// src/nbody/lanes.rs), so theirs are pinned for AVX-512 only, and were re-pinned when the
/// AVX-512 lane drift (sixth-order step) and the fused Jacobi kick changed their rounding
/// (tests/nbody_lanes.rs holds them to the scalar maps); on other CPUs the check is reported
/// as not made.
#[test]
fn tide_free_runs_keep_their_bits() {
    let scalar = [
        (jacobi(), 0xb4f4_a368_1839_0055_u64),
        (NbodyMap::Democratic, 0xd4d9_d707_68f1_40d8),
    ];
    for (map, h) in scalar {
        assert_eq!(tide_free_state_fnv(map), h, "{}", map.as_str());
    }
    let lanes = [
        (
            NbodyMap::JacobiLanes {
                corrector: Corrector::Order11,
            },
            JACOBI_LANES_AVX512,
        ),
        (NbodyMap::DemocraticLanes, DEMOCRATIC_LANES_AVX512),
    ];
    if milank::nbody::lanes::kernels_for_cpu() != milank::nbody::lanes::LaneIsa::Avx512 {
        println!("lane maps' pinned bits: NOT CHECKED (they are pinned for AVX-512 kernels only)");
        return;
    }
    for (map, h) in lanes {
        let got = tide_free_state_fnv(map);
        println!("{}: {got:#018x}", map.as_str());
        assert_eq!(got, h, "{}", map.as_str());
    }
}

/// The lane maps' pinned hashes on AVX-512 ([`tide_free_runs_keep_their_bits`]).
const JACOBI_LANES_AVX512: u64 = 0x89bc_c9b9_0244_3bbc;
const DEMOCRATIC_LANES_AVX512: u64 = 0xe762_dc55_e936_43f0;

/// The peer file's rows: (t, a_ias15, e_ias15, a_whfast, e_whfast).
fn rebound_rows() -> Vec<[f64; 5]> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/peers/rebound_tides_ctl.csv"
    );
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("time_yr"))
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3], v[4]]
        })
        .collect()
}

/// milank against REBOUNDx 5.1.0 `tides_constant_time_lag` (REBOUND 5.2.5) on the same
/// system, both tides, from the same initial elements, at the same times (multiples of the
/// step): osculating a and e of milank's default map (run on its scalar kernels) against
/// IAS15 (adaptive, ~1e-15 per step: the reference trajectory). The force is the same
/// expression, so the difference is milank's integration error: the step's periodic terms,
/// O(eps (h n)^2 / 12) ~ 2e-8 of a and e with the corrector (eps = 2.3e-6, h n = 2 pi /
/// 20.3), ~1e-6 of the changes, and the splitting error of the dissipative kick, ~0.16 eps
/// = 4e-7 of the decay rate (crates/milank/src/nbody/tides.rs). The changes Delta a (-2.6%)
/// and Delta e (-13%) must agree to 1e-5 of themselves (measured: 3.1e-7 and 5.0e-7).
/// REBOUND's own WHFast at the same dt (corrector 11) misses IAS15 by 0.45% in Delta a and
/// 0.36% in Delta e (printed; REBOUNDx warns that velocity-dependent forces in WHFast
/// accumulate errors): the file keeps it as a record, the test does not hold milank to it.
#[test]
fn decay_matches_reboundx_ias15() {
    let rows = rebound_rows();
    assert_eq!(rows.len(), 51);
    let mut sim = hot_jupiter(
        NbodyMap::default(),
        &[(0, star_tide()), (1, planet_tide())],
        E0,
    );
    assert_eq!(
        sim.map(),
        jacobi(),
        "a tidal run goes on the scalar kernels"
    );
    let (a0, e0) = (rows[0][1], rows[0][2]);
    let (mut worst_a, mut worst_e, mut whf_a, mut whf_e) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    for r in &rows[1..] {
        sim.integrate_to(r[0]).unwrap();
        assert!(
            (sim.t_yr() - r[0]).abs() < 1e-9 * r[0],
            "{} vs {}",
            sim.t_yr(),
            r[0]
        );
        let el = sim.heliocentric_elements().unwrap()[0];
        let (da, de) = (r[1] - a0, r[2] - e0);
        worst_a = worst_a.max(((el.a_au - r[1]) / da).abs());
        worst_e = worst_e.max(((el.e - r[2]) / de).abs());
        whf_a = whf_a.max(((r[3] - r[1]) / da).abs());
        whf_e = whf_e.max(((r[4] - r[2]) / de).abs());
    }
    println!(
        "milank vs IAS15: Delta a {worst_a:.3e}, Delta e {worst_e:.3e} (relative); REBOUND WHFast vs IAS15: {whf_a:.3e}, {whf_e:.3e}"
    );
    assert!(
        worst_a < 1e-5,
        "Delta a off REBOUNDx IAS15 by {worst_a:.3e} of itself"
    );
    assert!(
        worst_e < 1e-5,
        "Delta e off REBOUNDx IAS15 by {worst_e:.3e} of itself"
    );
}

/// The classical apsidal rate of a tide raised on a body of radius `r_au` and Love number
/// `k2`, mass `m_t`, by a mass `m_s`: 15/2 k2 (m_s/m_t) (R/a)^5 n (1 + 3/2 e^2 + 1/8 e^4) /
/// (1 - e^2)^5, rad/yr (Sterne 1939 with his apsidal constant k2/2; Ragozzine & Wolf 2009).
fn tidal_apsidal_rate(k2: f64, m_s: f64, m_t: f64, r_au: f64, a_au: f64, e: f64) -> f64 {
    let n = (G_AU3_MSUN_YR2 * (m_s + m_t) / a_au.powi(3)).sqrt();
    let e2 = e * e;
    7.5 * k2 * (m_s / m_t) * (r_au / a_au).powi(5) * n * (1.0 + 1.5 * e2 + 0.125 * e2 * e2)
        / (1.0 - e2).powi(5)
}

/// The conservative tides (tau = 0) of an inflated star (R = 0.01 au) and planet (2 R_J).
fn conservative_tides() -> [(usize, CtlTide); 2] {
    [
        (0, CtlTide::conservative(0.01, K2_STAR)),
        (1, CtlTide::conservative(2.0 * R_PLANET_AU, K2_PLANET)),
    ]
}

/// tau = 0: the pericentre precesses at the classical tidal rate, the sum of both tides'
/// (the star's is 1.3% of it), evaluated at the run's mean a and e (means of the osculating
/// values at every step: the osculating a differs from the mean one by O(eps), and the rate
/// goes as a^-6.5). varpi is that of the mean eccentricity vector of each window of 10
/// orbits (sampled at one phase, the osculating varpi's short-period terms, ~eps/e ~ 1e-3
/// rad, would bias the slope as the pericentre turns under the sampling phase); a linear
/// fit over 200 windows. Returns the relative error of the rate.
fn precession_error(map: NbodyMap, planet_radius_au: f64) -> f64 {
    let tides = [
        (0, CtlTide::conservative(0.01, K2_STAR)),
        (1, CtlTide::conservative(planet_radius_au, K2_PLANET)),
    ];
    let mut sim = hot_jupiter(map, &tides, E0);
    let steps = (10.0 * STEPS_PER_ORBIT).round() as usize;
    let (mut t, mut w) = (Vec::new(), Vec::new());
    let (mut sum_a, mut sum_e, mut count) = (0.0, 0.0, 0.0);
    let (mut unwrapped, mut last) = (0.0, 0.0);
    for _ in 0..200 {
        // The window's mean eccentricity vector and time.
        let (mut h, mut k, mut tw) = (0.0, 0.0, 0.0);
        for _ in 0..steps {
            sim.step();
            let el = raw_elements(&mut sim);
            sum_a += el.a_au;
            sum_e += el.e;
            count += 1.0;
            h += el.e * el.varpi.sin();
            k += el.e * el.varpi.cos();
            tw += sim.t_yr();
        }
        let varpi = h.atan2(k);
        unwrapped += wrap_pi(varpi - last);
        last = varpi;
        t.push(tw / steps as f64);
        w.push(unwrapped);
    }
    sim.check().unwrap();
    let (a, e) = (sum_a / count, sum_e / count);
    let (rate, _) = linear_trend(&t, &w).unwrap();
    let expected = tidal_apsidal_rate(K2_PLANET, M_STAR, M_PLANET, planet_radius_au, a, e)
        + tidal_apsidal_rate(K2_STAR, M_PLANET, M_STAR, 0.01, a, e);
    let rel = (rate - expected) / expected;
    println!(
            "{} R_p {planet_radius_au:.4e}: dvarpi/dt {rate:.6e} rad/yr, classical {expected:.6e} at mean a {a:.8} e {e:.6} (rel. {rel:.2e})",
            map.as_str()
        );
    rel
}

/// The classical rate is first order in eps (7.4e-5 here, 1.9e-5 at the smaller radius):
/// the N-body rate differs from it by O(eps) of itself (measured 5.8e-4 and 1.5e-4 on the
/// Jacobi map: ratio 3.9 for eps ratio 4). Held: below 1e-3, scaling with eps (ratio in [3,
/// 5]), and the Richardson extrapolation to eps -> 0, (4 small - big) / 3, below 5e-5
/// (measured 6e-6): the first-order coefficient 15/2 is right to that. A 1% error in the
/// star's term (1.3e-4 of the rate) fails it. The democratic map (no corrector: its own
/// O((m_p/m_0) (h n)^2) precession, ~2e-4 of the rate) is held to 1e-3.
#[test]
fn conservative_tide_precesses_at_the_classical_rate() {
    // eps and eps / 4 (the planet's radius times 4^(-1/5)).
    let big = precession_error(jacobi(), 2.0 * R_PLANET_AU);
    let small = precession_error(jacobi(), 2.0 * R_PLANET_AU * 0.25_f64.powf(0.2));
    let first_order = (4.0 * small - big) / 3.0;
    println!(
        "Jacobi: second-order ratio {:.3}, first-order residual {first_order:.2e}",
        big / small
    );
    assert!(
        big.abs() < 1e-3 && (3.0..5.0).contains(&(big / small)),
        "{big:.3e} {small:.3e}"
    );
    assert!(
        first_order.abs() < 5e-5,
        "first-order rate off by {first_order:.3e}"
    );
    let dh = precession_error(NbodyMap::Democratic, 2.0 * R_PLANET_AU);
    assert!(dh.abs() < 1e-3, "democratic: precession off by {dh:.3e}");
}

/// tau = 0: the map conserves the energy that includes the tidal potential U = -A/(6 r^6)
/// (Simulation::energy) to a bounded error: the corrector removes the O(eps (h n)^2) term,
/// what is left scales as dt^2 and does not grow (planet's tide, eps = 7e-5: 1.8e-10 at
/// P/20.3, 4.4e-11 at P/40.3, 1.1e-11 at P/80.3, each flat over 1e4 orbits; without the
/// corrector 1.9e-7). Tolerance 1e-9, and no growth between the first and second halves of
/// the run beyond 10%; the point-mass energy alone (State::energy) swings by the
/// potential's variation over the eccentric orbit (3e-5, 4e-7 for the star's), which fails
/// it. Each tide on its own, so that each one's potential is tested.
#[test]
fn conservative_tide_conserves_energy_with_its_potential() {
    for tide in conservative_tides() {
        let mut sim = hot_jupiter(jacobi(), &[tide], E0);
        let e0 = sim.energy();
        let e0_point = sim.synchronized().energy(&[false]);
        let (mut worst, mut worst_point, mut first_half) = (0.0_f64, 0.0_f64, 0.0_f64);
        for k in 1..=400 {
            sim.integrate_to(k as f64 * 2.5 * period0_yr() + 0.37 * period0_yr())
                .unwrap();
            worst = worst.max(((sim.energy() - e0) / e0).abs());
            if k == 200 {
                first_half = worst;
            }
            let ep = sim.synchronized().energy(&[false]);
            worst_point = worst_point.max(((ep - e0_point) / e0_point).abs());
        }
        println!(
            "tide on body {}: |dE/E| {worst:.2e} with U, {worst_point:.2e} without",
            tide.0
        );
        assert!(worst < 1e-9, "body {}: |dE/E| = {worst:.3e}", tide.0);
        assert!(
            worst <= 1.1 * first_half,
            "body {}: grows {first_half:.3e} -> {worst:.3e}",
            tide.0
        );
        assert!(
            worst_point > 1e-8,
            "body {}: the potential is too small to test",
            tide.0
        );
    }
}

/// Bad tidal parameters are refused with the body and the key named; a tide on a massless
/// planet, on a body that does not exist, or a planet starting inside the sum of the radii
/// too.
#[test]
fn bad_tides_are_refused() {
    let planets = [(M_PLANET, elements(E0))];
    let build = |o: WhOptions, m: f64| {
        Simulation::from_elements(M_STAR, &[(m, planets[0].1)], ElementFrame::Jacobi, o)
    };
    let good = planet_tide();
    let cases: [(usize, CtlTide, f64, &str); 8] = [
        (
            1,
            CtlTide {
                radius_au: 0.0,
                ..good
            },
            M_PLANET,
            "radius_au = 0",
        ),
        (
            1,
            CtlTide {
                radius_au: -1e-4,
                ..good
            },
            M_PLANET,
            "radius_au",
        ),
        (1, CtlTide { k2: -0.1, ..good }, M_PLANET, "k2 = -0.1"),
        (
            0,
            CtlTide {
                tau_yr: -1e-5,
                ..good
            },
            M_PLANET,
            "tau_yr = -0.00001",
        ),
        (
            1,
            CtlTide {
                spin_rad_yr: [0.0, f64::NAN, 0.0],
                ..good
            },
            M_PLANET,
            "spin_rad_yr[1]",
        ),
        (1, good, 0.0, "needs its mass > 0"),
        (2, good, M_PLANET, "there is no body 2"),
        (
            0,
            CtlTide {
                radius_au: 0.03,
                ..good
            },
            M_PLANET,
            "reached the star",
        ),
    ];
    for (body, tide, m, what) in cases {
        let o = WhOptions::new(1e-4).with_tide(body, tide);
        let err = build(o, m).unwrap_err().to_string();
        assert!(err.contains(what), "{what}: {err}");
        // The contact names the planet that reaches the star.
        let named = if what == "reached the star" { 1 } else { body };
        assert!(err.contains(&format!("body {named}")), "{err}");
    }
}

/// A planet that dives below the sum of the radii stops the run with
/// `StopReason::TidalContact` (e = 0.5 from apocentre, the star's radius above the
/// pericentre distance, checks every step).
#[test]
fn a_planet_reaching_the_star_stops_the_run() {
    let mut o =
        WhOptions::new(period0_yr() / 200.3).with_tide(0, CtlTide::conservative(0.013, K2_STAR));
    o.check_interval_steps = 1;
    let el = Elements {
        mean_anomaly: std::f64::consts::PI,
        ..elements(0.5)
    };
    let mut sim =
        Simulation::from_elements(M_STAR, &[(M_PLANET, el)], ElementFrame::Jacobi, o).unwrap();
    match sim.integrate_to(period0_yr()) {
        Err(Error::Stopped {
            reason:
                StopReason::TidalContact {
                    separation_au,
                    contact_au,
                    ..
                },
            ..
        }) => assert!(separation_au <= contact_au && (contact_au - 0.013).abs() < 1e-15),
        other => panic!("expected a tidal contact, got {other:?}"),
    }
}

/// The hot Jupiter as a tides case, `model = "nbody"` or `"ctl"`.
fn hot_jupiter_case(model: &str, extra_planet_key: &str) -> String {
    let rot_planet_days = std::f64::consts::TAU / (SPIN_OVER_N * n0()) * 365.25;
    format!(
        r#"name = "hot Jupiter"
[tides]
model = "{model}"
years = 97.31395939042392
output_years = 1.9462791878084782
[star]
mass_msun = {M_STAR}
radius_au = {R_STAR_AU}
[star.tides]
k2 = {K2_STAR}
tidal_tau_s = {tau_star_s}
rad_gyra = 0.5
rot_period_days = 10.0
[[body]]
name = "b"
mass_msun = {M_PLANET}
radius_rearth = {r_planet_rearth}
a_au = {A0_AU}
e = {E0}
[body.tides]
k2 = {K2_PLANET}
tidal_tau_s = {tau_planet_s}
rad_gyra = 0.5
rot_period_days = {rot_planet_days}
{extra_planet_key}
"#,
        tau_star_s = TAU_STAR_YR * milank::constants::SECONDS_PER_YEAR,
        tau_planet_s = TAU_PLANET_YR * milank::constants::SECONDS_PER_YEAR,
        r_planet_rearth = R_PLANET_AU / milank::constants::REARTH_AU,
    )
}

/// `[tides] model = "nbody"`: the tides case runs the pair in the N-body map; its a and e
/// at the outputs (every 1e4 steps of the peer's step; here the state of the last step of
/// P0/40.3 not after each time) are REBOUNDx IAS15's to the tide's short-period terms and
/// the time offset (< P0/40.3: |da/dt| dt / Delta a ~ 1e-6): the osculating a and e of the
/// two runs differ by the step error only, 1e-4 of the changes allowed (measured 4.0e-6 in
/// a, 3.4e-5 in e: the output a fraction of an orbit early moves e by ~eps e). The spins stay
/// fixed, the obliquities 0, the dissipation positive; locking keys are refused.
#[test]
fn tides_case_with_model_nbody_runs_the_pair_in_the_nbody_map() {
    use milank::case::tides::{TideCase, TideOverrides};
    let path = std::path::Path::new("hot_jupiter.toml");
    let c = TideCase::from_str(
        &hot_jupiter_case("nbody", ""),
        path,
        &TideOverrides::default(),
    )
    .unwrap();
    assert_eq!(c.model_name, "nbody");
    let h = c.run().unwrap();
    let rows = rebound_rows();
    // k output_years and the peer's k 1e4 dt agree to rounding; `years` may add a last row
    // a rounding away from the 50th.
    assert!((51..=52).contains(&h.t_yr.len()), "{} rows", h.t_yr.len());
    let (da, de) = (rows[50][1] - rows[0][1], rows[50][2] - rows[0][2]);
    let (mut worst_a, mut worst_e) = (0.0_f64, 0.0_f64);
    for (k, r) in rows.iter().enumerate() {
        assert!(
            (h.t_yr[k] - r[0]).abs() < 1e-9 * r[0].max(1.0),
            "{} vs {}",
            h.t_yr[k],
            r[0]
        );
        worst_a = worst_a.max(((h.a_au[k] - r[1]) / da).abs());
        worst_e = worst_e.max(((h.e[k] - r[2]) / de).abs());
        assert!(h.obliquity_rad.planet[k].abs() < 1e-12 && h.obliquity_rad.star[k].abs() < 1e-12);
        assert!(h.heating_msun_au2_yr3.planet[k] > 0.0 && h.heating_msun_au2_yr3.star[k] > 0.0);
        assert!(!h.locked.planet[k] && !h.locked.star[k]);
    }
    println!("tides case vs IAS15: a {worst_a:.2e}, e {worst_e:.2e} of the changes");
    assert!(
        worst_a < 1e-4 && worst_e < 1e-4,
        "a {worst_a:.3e}, e {worst_e:.3e}"
    );
    assert_eq!(h.rot_period_days.star[0], h.rot_period_days.star[50]);
    let err = TideCase::from_str(
        &hot_jupiter_case("nbody", "max_lock_diff = 0.01"),
        path,
        &TideOverrides::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("spins fixed") && err.contains("hot_jupiter.toml"),
        "{err}"
    );
    let err = TideCase::from_str(
        &hot_jupiter_case("nbody", ""),
        path,
        &TideOverrides {
            years: Some(1e9),
            output_years: Some(1e7),
        },
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("steps of the N-body map"), "{err}");
}

/// The instantaneous dissipated power (CtlTide::dissipated_power) averaged over a Kepler
/// orbit (4000 points evenly in mean anomaly) is Hut's orbit-averaged dissipation
/// (crates/milank/src/tides/ctl.rs, heating_msun_au2_yr3, spin fixed and aligned), for the
/// planet's tide (spin 0.5 n) and the star's (spin 10 d), at e = 0.1 and 0.4: the average of
/// a smooth periodic function by the rectangle rule converges faster than any power, so
/// 1e-10 relative.
#[test]
fn dissipated_power_averages_to_huts_heating() {
    for e in [0.1, 0.4] {
        let mu = G_AU3_MSUN_YR2 * (M_STAR + M_PLANET);
        let n = 4000;
        let (mut p_planet, mut p_star) = (0.0, 0.0);
        for k in 0..n {
            let el = Elements {
                mean_anomaly: std::f64::consts::TAU * k as f64 / n as f64,
                ..elements(e)
            };
            let (d, v) = milank::elements::to_state(mu, &el);
            p_planet += planet_tide().dissipated_power(M_STAR, d, v) / n as f64;
            let (nd, nv) = ([-d[0], -d[1], -d[2]], [-v[0], -v[1], -v[2]]);
            p_star += star_tide().dissipated_power(M_PLANET, nd, nv) / n as f64;
        }
        let body = |m: f64, r: f64, k2: f64, spin: f64| TidalBody {
            mass_msun: m,
            radius_au: r,
            k2,
            rad_gyra: 0.5,
            rot_rate_rad_yr: spin,
            obliquity_rad: 0.0,
        };
        let s = PairState {
            star: body(
                M_STAR,
                R_STAR_AU,
                K2_STAR,
                std::f64::consts::TAU / P_STAR_YR,
            ),
            planet: body(M_PLANET, R_PLANET_AU, K2_PLANET, SPIN_OVER_N * n0()),
            a_au: A0_AU,
            e,
        };
        let r = ctl::rates(
            &s,
            PerBody {
                star: TAU_STAR_YR,
                planet: TAU_PLANET_YR,
            },
        )
        .unwrap();
        let rp = (p_planet - r.planet.heating_msun_au2_yr3) / r.planet.heating_msun_au2_yr3;
        let rs = (p_star - r.star.heating_msun_au2_yr3) / r.star.heating_msun_au2_yr3;
        println!("e {e}: planet heating rel. {rp:.2e}, star {rs:.2e}");
        assert!(
            rp.abs() < 1e-10 && rs.abs() < 1e-10,
            "e {e}: {rp:.3e} {rs:.3e}"
        );
    }
}

/// With a second planet (a Saturn at 0.1 au, e = 0.05, inclined 0.1 rad) the two maps,
/// Jacobi (the tide's reaction on the star goes through the Jacobi transform of every
/// planet) and democratic heliocentric (it is implicit in the barycentric velocities), are
/// two independent splittings of the same forces: over 40 yr the hot Jupiter's decay of a
/// (-1%; means over the last and first 200 orbits) must agree to 5e-4 of itself (measured
/// 1.2e-4), the democratic map's own splitting error being O((m/M) (h n)^2) ~ 1e-4 of the
/// orbit. Dropping the star's reaction in the Jacobi kick (a 1e-3 effect, m_p/m_0) fails
/// it (1.2e-3).
#[test]
fn jacobi_and_democratic_maps_agree_with_a_companion() {
    let mean_a = |map: NbodyMap| {
        let companion = Elements {
            a_au: 0.1,
            e: 0.05,
            inc: 0.1,
            longa: 0.5,
            varpi: 2.0,
            mean_anomaly: 1.0,
        };
        let o = WhOptions::new(period0_yr() / STEPS_PER_ORBIT)
            .with_map(map)
            .with_tide(0, star_tide())
            .with_tide(1, planet_tide());
        let planets = [(M_PLANET, elements(E0)), (3e-4, companion)];
        let mut sim = Simulation::from_elements(M_STAR, &planets, ElementFrame::Jacobi, o).unwrap();
        let window = (200.0 * STEPS_PER_ORBIT).round() as usize;
        let total = (40.0 / sim.dt_yr()).round() as usize;
        let (mut r, mut v) = ([[0.0; 3]; 2], [[0.0; 3]; 2]);
        let (mut first, mut last) = (0.0, 0.0);
        for k in 0..total {
            sim.step();
            sim.raw_heliocentric(&mut r, &mut v);
            let a = from_state(G_AU3_MSUN_YR2 * (M_STAR + M_PLANET), r[0], v[0])
                .unwrap()
                .a_au;
            if k < window {
                first += a / window as f64;
            } else if k >= total - window {
                last += a / window as f64;
            }
        }
        sim.check().unwrap();
        (first, last)
    };
    let (j0, j1) = mean_a(jacobi());
    let (d0, d1) = mean_a(NbodyMap::Democratic);
    let rel = ((j1 - j0) - (d1 - d0)) / (j1 - j0);
    println!(
        "Delta a: Jacobi {:.6e}, democratic {:.6e} (rel. {rel:.2e})",
        j1 - j0,
        d1 - d0
    );
    assert!((j1 - j0) / j0 < -0.005, "decay too small to test");
    assert!(rel.abs() < 5e-4, "the maps' decays differ by {rel:.3e}");
}

/// A tidal run of a lane map runs on its scalar twin (the tide is in the scalar kicks
/// only), whose limits then apply: nine planets on `democratic_lanes` (at most eight
/// lanes) are refused without a tide and run on `democratic` with one.
#[test]
fn tidal_runs_of_lane_maps_go_on_the_scalar_kernels() {
    let planets: Vec<(f64, Elements)> = (0..9)
        .map(|k| {
            let el = Elements {
                a_au: 0.05 * 1.6_f64.powi(k),
                ..elements(0.01)
            };
            (1e-6, el)
        })
        .collect();
    let build = |o: WhOptions| Simulation::from_elements(M_STAR, &planets, ElementFrame::Jacobi, o);
    let lanes = WhOptions::new(1e-3).with_map(NbodyMap::DemocraticLanes);
    let err = build(lanes.clone()).unwrap_err().to_string();
    assert!(err.contains("at most 8 planets"), "{err}");
    let sim = build(lanes.with_tide(1, CtlTide::conservative(1e-4, 0.3))).unwrap();
    assert_eq!(sim.map(), NbodyMap::Democratic);
    assert!(sim.has_tides());
    let default = build(WhOptions::new(1e-3)).unwrap();
    assert_eq!(default.map(), NbodyMap::default());
    assert!(!default.has_tides());
    // k2 = 0 on every body: no pair feels a tide, the run stays on its lanes.
    let none = build(WhOptions::new(1e-3).with_tide(0, CtlTide::conservative(0.005, 0.0))).unwrap();
    assert_eq!((none.map(), none.has_tides()), (NbodyMap::default(), false));
}
