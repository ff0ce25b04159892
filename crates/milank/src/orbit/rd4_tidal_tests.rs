//! Tests of the tidal RD4 orbit against independent references: the two-body tidal
//! evolution ([`crate::tides::evolve`]), the conservation of angular momentum by the coupled
//! equations, and the closed form of the damped Laplace-Lagrange problem (apsidal locking).

use super::*;
use crate::constants::{DAYS_PER_YEAR, G_AU3_MSUN_YR2, MEARTH_MSUN, REARTH_AU};
use crate::integrate::Method;
use crate::orbit::ll2::{ll_matrices, LlInput};
use crate::tides::evolve::{evolve, LockRule};
use crate::tides::PairState;
use nalgebra::Complex;
use std::f64::consts::TAU;

const EPS: f64 = f64::EPSILON;
const RSUN_AU: f64 = 0.004_650_47;

fn rate(period_days: f64) -> f64 {
    TAU / period_days * DAYS_PER_YEAR
}

/// A CoRoT-7-like star (0.93 Msun, 0.87 Rsun, its tide as VPLanet's ApseLock example).
fn star_tide(lag: f64) -> TideParams {
    TideParams {
        radius_au: 0.87 * RSUN_AU,
        k2: 0.5,
        lag,
        rad_gyra: 0.45,
        rot_rate_rad_yr: rate(0.5),
        obliquity_rad: 0.0,
    }
}

fn planet_tide(radius_rearth: f64, lag: f64, period_days: f64) -> TideParams {
    TideParams {
        radius_au: radius_rearth * REARTH_AU,
        k2: 0.3,
        lag,
        rad_gyra: 0.4,
        rot_rate_rad_yr: rate(period_days),
        obliquity_rad: 0.0,
    }
}

fn options(rtol: f64) -> Options {
    Options {
        rtol,
        atol: 1e-3 * rtol,
        method: Method::Dop853,
        ..Default::default()
    }
}

/// (a) One planet and no other: the tidal RD4 orbit is the two-body tidal evolution
/// (`tides::evolve`, which integrates `(a, e)` directly) in `a` and `e`: here `e` is the
/// length of `(h, k)`, moved by `(de/dt) h/e`, `(de/dt) k/e`. Both tides act (the star's
/// and the planet's), with CTL on an unlocked planet and with CPL on a locked one
/// (`force_eq_spin`, Fleming et al.'s locked `da/dt`). Both codes integrate the same
/// rates with DOP853 at relative tolerance 1e-12, so they agree to the global error of
/// the integrations: a few hundred steps at 1e-12 each, bound 1e-9 relative in `a` and
/// `e` (measured: printed).
#[test]
fn one_planet_equals_the_two_body_tidal_evolution() {
    let m_star = 0.93;
    let m_p = 8.0 * MEARTH_MSUN;
    for (lag, cpl) in [
        (LagModel::Ctl, false),
        (LagModel::Cpl(CplEquilibrium::Discrete), true),
    ] {
        let (q_star, q_p) = if cpl {
            (1e6, 100.0)
        } else {
            (1.0 / (3.15576e7), 600.0 / 3.15576e7)
        };
        let star = star_tide(q_star);
        let planet = planet_tide(1.58, q_p, 0.6);
        let spec = TidalOrbitSpec {
            lag,
            planets: vec![PlanetTide {
                body: 0,
                params: planet,
                max_lock_diff: None,
                force_eq_spin: cpl,
            }],
            star: Some(star),
            alpha_rel_tol: 0.0,
        };
        let (a0, e0) = (0.0188, 0.1);
        let model = TidalRd4Model::new(m_star, &[m_p], &[a0], &[false], &spec).unwrap();
        let varpi: f64 = 1.1;
        let mut y0 = vec![e0 * varpi.sin(), e0 * varpi.cos(), 0.0, 0.0, a0];
        y0.extend([planet.rot_rate_rad_yr, 0.0, star.rot_rate_rad_yr, 0.0]);
        let years = if cpl { 2.0e6 } else { 2.0e5 };
        let mut hist = TidalRd4History::new(model, y0, years, options(1e-12)).unwrap();
        let body = |t: &TideParams, m: f64| TidalBody {
            mass_msun: m,
            radius_au: t.radius_au,
            k2: t.k2,
            rad_gyra: t.rad_gyra,
            rot_rate_rad_yr: t.rot_rate_rad_yr,
            obliquity_rad: t.obliquity_rad,
        };
        let pair = PairState {
            star: body(&star, m_star),
            planet: body(&planet, m_p),
            a_au: a0,
            e: e0,
        };
        let tide_model = hist.model().pair_model(0);
        let lock = LockRule {
            force_eq_spin: PerBody {
                star: false,
                planet: cpl,
            },
            ..Default::default()
        };
        let times: Vec<f64> = (0..=10).map(|i| years * i as f64 / 10.0).collect();
        let want = evolve(pair, &tide_model, &lock, &times, 1e-12).unwrap();
        let (mut worst_a, mut worst_e) = (0.0f64, 0.0f64);
        for (i, &t) in times.iter().enumerate() {
            let y = hist.state_at(t).unwrap().to_vec();
            let e = y[0].hypot(y[1]);
            worst_a = worst_a.max((y[4] / want.a_au[i] - 1.0).abs());
            worst_e = worst_e.max((e / want.e[i] - 1.0).abs());
            // The apse does not move (no other planet, no GR).
            assert!((y[0].atan2(y[1]) - varpi).abs() < 1e-12, "varpi at {t}");
        }
        let (a_end, e_end) = (want.a_au[10], want.e[10]);
        println!(
            "{lag:?}: a {a0} -> {a_end}, e {e0} -> {e_end}; worst relative a {worst_a:e}, e {worst_e:e}"
        );
        assert!(a_end / a0 < 0.999 && e_end / e0 < 0.9, "the tide acts");
        assert!(
            worst_a < 1e-9 && worst_e < 1e-9,
            "a {worst_a:e} e {worst_e:e}"
        );
    }
}

/// `m_j sqrt(G (M + m_j) a_j (1 - e_j^2))`: the orbital angular momentum the secular
/// equations conserve (module docs), and its rate from `da/dt` and `e de/dt = h dh/dt + k
/// dk/dt`.
fn orbit_momentum(m_star: f64, m: f64, a: f64, h: f64, k: f64) -> f64 {
    m * (G_AU3_MSUN_YR2 * (m_star + m) * a * (1.0 - h * h - k * k)).sqrt()
}

/// (b) Angular momentum. With coplanar orbits and aligned spins, CTL (exact in `e`, whose
/// rates conserve a pair's angular momentum to rounding: `crate::tides` tests), two planets
/// of equal mass with their tides and the star's: the coupled right-hand side conserves
/// `L = sum_j m_j sqrt(G (M + m_j) a_j (1 - e_j^2)) + kappa (sum_j C_j Omega_j + C_* Omega_*)`,
/// `kappa = 1 + m/M` (module docs) to rounding: `|dL/dt|` below 64 eps times the sum of the
/// magnitudes of its terms, at states along a run. Over the run (1e5 yr, rtol 1e-12) `L`
/// changes by the integration error only: below 1e-10 relative.
#[test]
fn coupled_equations_conserve_angular_momentum() {
    let m_star = 0.93;
    let m = 8.0 * MEARTH_MSUN;
    let yr_s = 3.15576e7;
    let planets = vec![
        PlanetTide {
            body: 0,
            params: planet_tide(1.58, 600.0 / yr_s, 0.7),
            max_lock_diff: None,
            force_eq_spin: false,
        },
        PlanetTide {
            body: 1,
            params: planet_tide(2.39, 300.0 / yr_s, 1.3),
            max_lock_diff: None,
            force_eq_spin: false,
        },
    ];
    let spec = TidalOrbitSpec {
        lag: LagModel::Ctl,
        planets,
        star: Some(star_tide(10.0 / yr_s)),
        alpha_rel_tol: DEFAULT_ALPHA_REL_TOL,
    };
    let a = [0.0188, 0.0462];
    let model = TidalRd4Model::new(m_star, &[m, m], &a, &[false, false], &spec).unwrap();
    let mut y0 = vec![0.02, 0.05, 0.0, 0.0, -0.15, 0.1, 0.0, 0.0, a[0], a[1]];
    for p in &spec.planets {
        y0.extend([p.params.rot_rate_rad_yr, 0.0]);
    }
    y0.extend([rate(0.5), 0.0]);
    let kappa = 1.0 + m / m_star;
    let moi = |t: &TideParams, mass: f64| t.rad_gyra * t.rad_gyra * mass * t.radius_au.powi(2);
    let c = [
        moi(&spec.planets[0].params, m),
        moi(&spec.planets[1].params, m),
        moi(spec.star.as_ref().unwrap(), m_star),
    ];
    let total = |y: &[f64]| {
        orbit_momentum(m_star, m, y[8], y[0], y[1])
            + orbit_momentum(m_star, m, y[9], y[4], y[5])
            + kappa * (c[0] * y[10] + c[1] * y[12] + c[2] * y[14])
    };
    let mut hist = TidalRd4History::new(model.clone(), y0.clone(), 1.0e5, options(1e-12)).unwrap();
    let l0 = total(&y0);
    let mut eval = model.clone();
    let mut worst = 0.0f64;
    for i in 0..=20 {
        let t = 5.0e3 * i as f64;
        let y = hist.state_at(t).unwrap().to_vec();
        let mut dy = vec![0.0; y.len()];
        eval.derivatives(&y, &mut dy).unwrap();
        let mut rate = 0.0;
        let mut terms = 0.0;
        for (j, ia) in [(0usize, 8usize), (1, 9)] {
            let (h, k, aj) = (y[4 * j], y[4 * j + 1], y[ia]);
            let lj = orbit_momentum(m_star, m, aj, h, k);
            let one_e2 = 1.0 - h * h - k * k;
            let parts = [
                lj * dy[ia] / (2.0 * aj),
                -lj * h * dy[4 * j] / one_e2,
                -lj * k * dy[4 * j + 1] / one_e2,
            ];
            rate += parts.iter().sum::<f64>();
            terms += parts.iter().map(|x| x.abs()).sum::<f64>();
        }
        for (ci, ir) in [(c[0], 10usize), (c[1], 12), (c[2], 14)] {
            rate += kappa * ci * dy[ir];
            terms += (kappa * ci * dy[ir]).abs();
        }
        worst = worst.max(rate.abs() / terms);
        assert!(
            rate.abs() < 64.0 * EPS * terms,
            "t {t}: dL/dt {rate:e}, terms {terms:e}"
        );
        let drift = (total(&y) / l0 - 1.0).abs();
        assert!(drift < 1e-10, "t {t}: L drifted by {drift:e}");
    }
    let y_end = hist.state_at(1.0e5).unwrap().to_vec();
    println!(
        "worst |dL/dt| / terms {worst:e}; a {:?} -> {:?}, L drift {:e}",
        a,
        [y_end[8], y_end[9]],
        total(&y_end) / l0 - 1.0
    );
    assert!(y_end[8] / a[0] < 1.0 - 1e-6, "the tide moved a");
}

/// (c) Apsidal locking: two planets, the inner one locked (CPL, `force_eq_spin`, no star
/// tide), at small `e` (1e-4). In `z = k + i h` the orbit is `dz/dt = (i A - D) z`, `A`
/// the Laplace-Lagrange matrix (Murray & Dermott 1999 Eqs. 7.25-7.26, [`ll_matrices`]) and
/// `D = diag(1/tau_e, 0)`, `-1/tau_e = (de/dt)/e` of the inner planet's tide
/// ([`crate::tides::cpl::rates`] of the pair). The two modes of this damped problem
/// (the eigenvalues of `i A - D`, solved here in closed form as the roots of the 2x2
/// characteristic polynomial: the problem of Mardling 2007, MNRAS 382, 1768, and Greenberg &
/// Van Laerhoven 2011, ApJ 733, 8) damp and precess at `Re lambda` and `Im lambda`: the
/// fast-damped mode dies and the slow one leaves the apses locked at the angle of its
/// eigenvector. The run's mode amplitudes (the left eigenvectors' projections of `z`) follow
/// `exp(lambda t)` to the neglected orders: RD4's fourth-order terms and CPL's `e^2`
/// corrections, relative `e^2 = 1e-8`, and the drift of `a` under the locked `da/dt`
/// (Fleming et al. 2018: `(da/dt)/a = 2 e^2 / tau_e`), `Delta a / a < 4e-7` over the run,
/// which moves the rates by a few times that; bound 1e-5 relative on each mode's `Re
/// lambda` and `Im lambda`. (At `e = 1e-3` the drift, 4e-5, showed as 1.4e-5 errors.)
#[test]
fn apsidal_locking_follows_the_damped_laplace_lagrange_modes() {
    let m_star = 0.93;
    let masses = [8.0 * MEARTH_MSUN, 13.6 * MEARTH_MSUN];
    let a = [0.0188, 0.0462];
    // Q = 1 and 2 Earth radii: a damping a tenth of the secular rates, where the exact
    // eigenvalues differ from their first-order (projection) values.
    let inner = planet_tide(2.0, 1.0, 1.0);
    let spec = TidalOrbitSpec {
        lag: LagModel::Cpl(CplEquilibrium::Discrete),
        planets: vec![PlanetTide {
            body: 0,
            params: inner,
            max_lock_diff: None,
            force_eq_spin: true,
        }],
        star: None,
        alpha_rel_tol: DEFAULT_ALPHA_REL_TOL,
    };
    let model = TidalRd4Model::new(m_star, &masses, &a, &[false, false], &spec).unwrap();
    // The closed form.
    let inp = LlInput {
        star_mass_msun: m_star,
        masses_msun: masses.to_vec(),
        a_au: a.to_vec(),
        hkpq: vec![[0.0; 4]; 2],
        gr: vec![false, false],
    };
    let (am, _) = ll_matrices(&inp);
    let e_small = 1e-4;
    let mut probe = vec![0.0, e_small, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, a[0], a[1]];
    probe.extend([inner.rot_rate_rad_yr, 0.0]);
    model.clone().hold_locked(&mut probe).unwrap();
    let r = model.pair_rates(&probe, 0, e_small).unwrap();
    let damp = -r.de_dt_per_yr() / e_small;
    let i = Complex::new(0.0, 1.0);
    let m = [
        [i * am[(0, 0)] - damp, i * am[(0, 1)]],
        [i * am[(1, 0)], i * am[(1, 1)] + 0.0],
    ];
    let tr = m[0][0] + m[1][1];
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let disc = (tr * tr - 4.0 * det).sqrt();
    let lambdas = [(tr + disc) / 2.0, (tr - disc) / 2.0];
    // Left eigenvectors w (w M = lambda w): w = (m10, lambda - m00).
    let left: Vec<[Complex<f64>; 2]> = lambdas.iter().map(|&l| [m[1][0], l - m[0][0]]).collect();
    let g_gap = (am[(0, 0)] - am[(1, 1)]).abs();
    println!("1/tau_e {damp:e} /yr, A diagonal gap {g_gap:e} rad/yr, lambdas {lambdas:?}");
    assert!(
        damp > 0.05 * g_gap && damp < 20.0 * g_gap,
        "damping comparable to the secular rates"
    );
    // The run.
    let mut y0 = vec![0.0, e_small, 0.0, 0.0, e_small, 0.0, 0.0, 0.0, a[0], a[1]];
    y0.extend([inner.rot_rate_rad_yr, 0.0]);
    let slow = if lambdas[0].re > lambdas[1].re { 0 } else { 1 };
    let years = 3.0 / lambdas[slow].re.abs().max(1e-30);
    let years = years.min(20.0 / lambdas[1 - slow].re.abs());
    let mut hist = TidalRd4History::new(model, y0.clone(), years, options(1e-12)).unwrap();
    let amp = |y: &[f64], w: &[Complex<f64>; 2]| {
        w[0] * Complex::new(y[1], y[0]) + w[1] * Complex::new(y[5], y[4])
    };
    let c0: Vec<Complex<f64>> = left.iter().map(|w| amp(&y0, w)).collect();
    // The slow mode over the run; the fast one while it holds more than 5% of its start
    // (later the slow mode's share of its projection, of the order of the errors below
    // times the amplitude ratio, dominates).
    let fast = 1 - slow;
    let mut checks: Vec<(usize, f64)> = (1..=6).map(|s| (slow, years * s as f64 / 6.0)).collect();
    checks.extend([0.5, 1.0, 2.0, 3.0].map(|x| (fast, x / lambdas[fast].re.abs())));
    checks.sort_by(|a, b| a.1.total_cmp(&b.1));
    for (mode, t) in checks {
        let y = hist.state_at(t).unwrap().to_vec();
        let got = (amp(&y, &left[mode]) / c0[mode]).ln() / t;
        let want = lambdas[mode];
        // The phase is unwrapped against the expected advance.
        let turns = ((want.im * t - got.im * t) / TAU).round();
        let got_im = got.im + turns * TAU / t;
        let err_re = (got.re - want.re).abs() / want.re.abs();
        let err_im = (got_im - want.im).abs() / want.im.abs();
        println!("mode {mode} t {t:.0}: lambda {want}, re err {err_re:e}, im err {err_im:e}");
        assert!(
            err_re < 1e-5 && err_im < 1e-5,
            "mode {mode} t {t}: {got} vs {want}"
        );
    }
    // Apses locked at the slow mode's eigenvector: z1/z2 = (lambda - m11) / m10 ... its
    // right eigenvector (m01, lambda - m00).
    let y = hist.state_at(years).unwrap().to_vec();
    let z1 = Complex::new(y[1], y[0]);
    let z2 = Complex::new(y[5], y[4]);
    let v = (lambdas[slow] - m[0][0]) / m[0][1];
    let want = (1.0 / v).arg();
    let got = (z1 / z2).arg();
    println!("apse difference {got} rad, slow-mode eigenvector {want} rad");
    // Measured 3e-7 rad; the same 1e-5 budget.
    assert!((got - want).abs() < 1e-5, "{got} vs {want}");
}

/// The cost and the error of holding the pair functions f1..f26 between recomputations
/// (VPLanet's `dDfcrit`, here a threshold on `alpha`). The run of test (b) (CTL, both
/// planets and the star, 1e5 yr: the inner `a` falls by 2.3%, `alpha` by 2.3%) with the
/// functions recomputed at every right-hand side, or when `alpha` moved by 1e-3 or 1e-1.
/// Holding them errs in the secular frequencies by about the threshold times `d ln A / d ln
/// alpha` (of order 3 here): the apse longitude of the outer planet then differs by less
/// than 5 times the threshold times the secular phase it advanced; the threshold 1e-6
/// needs a tenth of the recomputations or fewer. Times printed (the choice of
/// [`DEFAULT_ALPHA_REL_TOL`] rests on them).
#[test]
fn recomputing_every_rhs_costs_and_gains() {
    let m_star = 0.93;
    let m = 8.0 * MEARTH_MSUN;
    let yr_s = 3.15576e7;
    let run = |tol: f64| {
        let spec = TidalOrbitSpec {
            lag: LagModel::Ctl,
            planets: vec![
                PlanetTide {
                    body: 0,
                    params: planet_tide(1.58, 600.0 / yr_s, 0.7),
                    max_lock_diff: None,
                    force_eq_spin: false,
                },
                PlanetTide {
                    body: 1,
                    params: planet_tide(2.39, 300.0 / yr_s, 1.3),
                    max_lock_diff: None,
                    force_eq_spin: false,
                },
            ],
            star: Some(star_tide(10.0 / yr_s)),
            alpha_rel_tol: tol,
        };
        let a = [0.0188, 0.0462];
        let model = TidalRd4Model::new(m_star, &[m, m], &a, &[false, false], &spec).unwrap();
        let mut y0 = vec![0.02, 0.05, 0.0, 0.0, -0.15, 0.1, 0.0, 0.0, a[0], a[1]];
        for p in &spec.planets {
            y0.extend([p.params.rot_rate_rad_yr, 0.0]);
        }
        y0.extend([rate(0.5), 0.0]);
        let start = std::time::Instant::now();
        let mut hist = TidalRd4History::new(model, y0, 1.0e5, options(1e-10)).unwrap();
        let mut varpi = Vec::new();
        let mut last = 0.0;
        let mut unwrapped = 0.0;
        for i in 0..=1000 {
            let y = hist.state_at(100.0 * i as f64).unwrap().to_vec();
            let v = y[4].atan2(y[5]);
            let mut d = v - last;
            d -= TAU * (d / TAU).round();
            unwrapped += if i == 0 { v } else { d };
            last = v;
            varpi.push(unwrapped);
        }
        let s = start.elapsed().as_secs_f64();
        (varpi, s, hist.model().n_recomputed)
    };
    let (exact, t_exact, n_exact) = run(0.0);
    let phase = (exact[1000] - exact[0]).abs();
    for tol in [1e-6, 1e-4, 1e-3, 1e-1] {
        let (held, t_held, n_held) = run(tol);
        let err = exact
            .iter()
            .zip(&held)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!(
            "alpha_rel_tol {tol:e}: {t_held:.3} s ({n_held} recomputations) vs every RHS {t_exact:.3} s \
             ({n_exact}); varpi_c differs by up to {err:e} rad of {phase:.1} rad advanced"
        );
        assert!(err < 5.0 * tol * phase, "{err:e}");
        assert!(n_held * 10 < n_exact);
    }
}

/// (a, locking) One planet that locks during the run (CPL, `max_lock_diff` 0.01, CoRoT-7 b
/// alone with the star's tide: its 1-day spin is drawn to its 0.98-day orbit): the lock
/// time is `tides::evolve`'s (both locate the entry into the band by bisection on their
/// dense output, to the resolution of `f64`; the two integrations reach it with their
/// global errors, relative 1e-9 or less at tolerance 1e-12), and `a`, `e` after it agree as
/// in the test without a lock (bound 1e-9).
#[test]
fn one_planet_locks_when_the_two_body_evolution_does() {
    let (m_star, m_p) = (0.93, 8.0 * MEARTH_MSUN);
    let star = star_tide(1e6);
    let planet = planet_tide(1.58, 100.0, 1.0);
    let spec = TidalOrbitSpec {
        lag: LagModel::Cpl(CplEquilibrium::Discrete),
        planets: vec![PlanetTide {
            body: 0,
            params: planet,
            max_lock_diff: Some(0.01),
            force_eq_spin: false,
        }],
        star: Some(star),
        alpha_rel_tol: DEFAULT_ALPHA_REL_TOL,
    };
    let (a0, e0) = (0.0188, 0.05);
    let model = TidalRd4Model::new(m_star, &[m_p], &[a0], &[false], &spec).unwrap();
    let mut y0 = vec![0.0, e0, 0.0, 0.0, a0];
    y0.extend([planet.rot_rate_rad_yr, 0.0, star.rot_rate_rad_yr, 0.0]);
    let years = 1.0e5;
    let times: Vec<f64> = (0..=20).map(|i| years * i as f64 / 20.0).collect();
    let mut hist = TidalRd4History::new(model, y0, years, options(1e-12)).unwrap();
    hist.record_at(times.clone());
    let rows: Vec<Vec<f64>> = times
        .iter()
        .map(|&t| hist.state_at(t).unwrap().to_vec())
        .collect();
    hist.run_to_end().unwrap();
    let recorded = hist.take_recorded();
    let body = |t: &TideParams, m: f64| TidalBody {
        mass_msun: m,
        radius_au: t.radius_au,
        k2: t.k2,
        rad_gyra: t.rad_gyra,
        rot_rate_rad_yr: t.rot_rate_rad_yr,
        obliquity_rad: t.obliquity_rad,
    };
    let pair = PairState {
        star: body(&star, m_star),
        planet: body(&planet, m_p),
        a_au: a0,
        e: e0,
    };
    let lock = LockRule {
        max_lock_diff: PerBody {
            star: None,
            planet: Some(0.01),
        },
        ..Default::default()
    };
    let want = evolve(pair, &hist.model().pair_model(0), &lock, &times, 1e-12).unwrap();
    let (t_mine, t_want) = (
        hist.lock_time_yr()[0].unwrap(),
        want.lock_time_yr.planet.unwrap(),
    );
    println!("lock at {t_mine} yr vs tides::evolve {t_want} yr");
    assert!((t_mine / t_want - 1.0).abs() < 1e-9, "{t_mine} vs {t_want}");
    let mut worst: f64 = 0.0;
    for (i, y) in rows.iter().enumerate() {
        worst = worst
            .max((y[4] / want.a_au[i] - 1.0).abs())
            .max((y[0].hypot(y[1]) / want.e[i] - 1.0).abs());
        // The recorded rows (the run's output) are the sampled states.
        assert_eq!(recorded[i].0, times[i]);
        assert!((recorded[i].1[4] / y[4] - 1.0).abs() < 1e-13);
    }
    println!("worst relative a, e difference {worst:e}");
    assert!(want.a_au[20] != a0 && worst < 1e-9, "{worst:e}");
}
