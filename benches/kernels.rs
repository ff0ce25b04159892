//! Criterion benchmarks of the kernels and of the reference runs.
//!
//! `cargo bench --bench kernels` (all), or e.g. `cargo bench --bench kernels -- rd4_rhs`.
//! The whole-run benchmark (RD4 on Kepler-62 A for 1 Myr) is the one compared with VPLanet
//! by `validation/peers/bench_vplanet.py`; the `kepler_drift/*` and `wh_step/*` results
//! (`target/criterion/wh_step/<id>/new/estimates.json`, time per ONE step) are read by
//! `validation/peers/bench_rebound.py` and set beside REBOUND WHFast on the same systems.
//!
//! The `kepler_drift` and `wh_step` groups measure the benchmarking thread's CPU time
//! (`ThreadCpu`, `clock_gettime(CLOCK_THREAD_CPUTIME_ID)`), not wall time: on the shared 2-core
//! machine other jobs otherwise inflate the per-step numbers by up to 2x. The other groups
//! measure wall time (criterion's default).
//!
//! `wh_step` ids: `<system>_corr<order>_<mode>` with system `sun8_dt8d` (Sun + 8 planets from
//! the DE421 states, dt = 8 d), `kepler62A` (dt = P_b/20), `tsys` (dt = P_1/20), no GR unless
//! the id says `gr`; mode `lazy` = [`Simulation::step`] only (the corrector is applied only
//! at synchronisation, so corr11 and corr0 cost the same there), `sync` = step +
//! [`Simulation::synchronize`] every step (what REBOUND's `safe_mode = 1` does: the corrector
//! is paid every step), `checked` = [`Simulation::integrate_to`] one step at a time (lazy, with
//! the encounter / unbound checks of a production run).

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

use milank::case::{Case, RunOverrides};
use milank::constants::G_AU3_MSUN_YR2;
use milank::elements::{to_state, Elements};
use milank::nbody::{kepler_drift, Corrector, ElementFrame, NbodyMap, Simulation, WhOptions};
use milank::orbit::disturbing::{rd_gradient, Hkpq, SemiMajorAxisFunctions};
use milank::orbit::rd4::{Rd4History, Rd4Model};
use milank::orbit::OrbitSample;
use milank::spin::{spin_derivatives, SpinParams, SpinState};
use milank::system::System;

/// CPU time of the benchmarking thread (ns): `clock_gettime(CLOCK_THREAD_CPUTIME_ID)` (Linux,
/// declared here against the C library std already links, so no new dependency). On a shared
/// machine wall time counts the time this thread waits for a core; CPU time does not (it
/// still grows somewhat with load: shared caches, frequency). Other targets: wall time.
struct ThreadCpu;

#[cfg(all(target_os = "linux", target_pointer_width = "64"))]
fn thread_cpu_ns() -> u64 {
    #[repr(C)]
    struct Timespec {
        tv_sec: i64,
        tv_nsec: i64,
    }
    extern "C" {
        fn clock_gettime(clk: i32, tp: *mut Timespec) -> i32;
    }
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut ts = Timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid pointer to a timespec-layout struct; the call only writes to it.
    let rc = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

#[cfg(not(all(target_os = "linux", target_pointer_width = "64")))]
fn thread_cpu_ns() -> u64 {
    static EPOCH: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    EPOCH
        .get_or_init(std::time::Instant::now)
        .elapsed()
        .as_nanos() as u64
}

struct NsFormatter;

impl ValueFormatter for NsFormatter {
    fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
        let (div, unit) = if typical < 1e3 {
            (1.0, "ns (cpu)")
        } else if typical < 1e6 {
            (1e3, "us (cpu)")
        } else if typical < 1e9 {
            (1e6, "ms (cpu)")
        } else {
            (1e9, "s (cpu)")
        };
        values.iter_mut().for_each(|v| *v /= div);
        unit
    }

    fn scale_throughputs(&self, _typical: f64, t: &Throughput, values: &mut [f64]) -> &'static str {
        let n = match *t {
            Throughput::Bytes(n) | Throughput::BytesDecimal(n) | Throughput::Elements(n) => {
                n as f64
            }
        };
        values.iter_mut().for_each(|v| *v = n * 1e9 / *v);
        "per cpu-s"
    }

    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns"
    }
}

impl Measurement for ThreadCpu {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, i: u64) -> u64 {
        thread_cpu_ns().saturating_sub(i)
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &NsFormatter
    }
}

fn case(name: &str) -> Case {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("validation/cases")
        .join(name);
    Case::from_file(&p, &RunOverrides::default()).unwrap()
}

fn system(name: &str) -> System {
    case(name).prepare().unwrap()
}

/// Orbital period of body `i` about the star alone, yr (REBOUND's `particles[1].P` for the
/// innermost planet added by elements).
fn period_yr(sys: &System, i: usize) -> f64 {
    let a = sys.bodies[i].elements.a_au;
    std::f64::consts::TAU * (a * a * a / sys.mu(i)).sqrt()
}

/// WH options of the REBOUND comparison: Jacobi, the given corrector, no GR (unless `gr`).
fn wh_options(sys: &System, dt_yr: f64, corrector: u32, gr: bool) -> WhOptions {
    let mut o = WhOptions::new(dt_yr);
    o.map = NbodyMap::Jacobi {
        corrector: Corrector::of_order(corrector).unwrap(),
    };
    if gr {
        o.gr = vec![true; sys.bodies.len()];
    }
    o
}

/// A state-vector system (Sun + 8) from its barycentric states.
fn sim_from_states(sys: &System, opts: WhOptions) -> Simulation {
    let (rs, vs) = sys.star_state.expect("state-vector case");
    let mut m = vec![sys.star_mass_msun];
    let mut pos = vec![rs];
    let mut vel = vec![vs];
    for b in &sys.bodies {
        let (r, v) = b.state.expect("state-vector case");
        m.push(b.mass_msun);
        pos.push(r);
        vel.push(v);
    }
    Simulation::from_barycentric(&m, &pos, &vel, opts).unwrap()
}

/// An element system (Kepler-62, TSYS) from its elements read as Jacobi elements (REBOUND's
/// default, and milank's `[run] elements = "jacobi"`).
fn sim_from_elements(sys: &System, opts: WhOptions) -> Simulation {
    let planets: Vec<(f64, Elements)> = sys
        .bodies
        .iter()
        .map(|b| (b.mass_msun, b.elements))
        .collect();
    Simulation::from_elements(sys.star_mass_msun, &planets, ElementFrame::Jacobi, opts).unwrap()
}

fn kernels(c: &mut Criterion) {
    let f = SemiMajorAxisFunctions::new(0.6);
    let a = Hkpq {
        h: 0.05,
        k: -0.03,
        p: 0.01,
        q: 0.02,
    };
    let b = Hkpq {
        h: -0.02,
        k: 0.04,
        p: -0.015,
        q: 0.005,
    };
    c.bench_function("rd_gradient (one pair)", |bch| {
        bch.iter(|| rd_gradient(black_box(&f), black_box(a), black_box(b)))
    });

    let sys = system("kepler62_A.toml");
    let model = Rd4Model::from_system(&sys);
    let y: Vec<f64> = sys.bodies.iter().flat_map(|b| b.elements.hkpq()).collect();
    let mut dy = vec![0.0; y.len()];
    c.bench_function("rd4_rhs kepler62_A (5 bodies)", |bch| {
        bch.iter(|| model.derivatives(black_box(&y), &mut dy))
    });

    let params = SpinParams {
        star_mass_msun: 0.69,
        body_mass_msun: 3.648 * milank::constants::MEARTH_MSUN,
        radius_au: 1.41 * milank::constants::REARTH_AU,
        physics: milank::system::SpinPhysics::new(1.091),
        obliquity0_rad: 0.0,
        gr: false,
    };
    let orbit = OrbitSample {
        a_au: 0.718,
        h: 0.01,
        k: 0.09,
        p: 7.5e-4,
        q: 1e-5,
        dpdt_per_yr: 1e-8,
        dqdt_per_yr: -7e-8,
    };
    let s = SpinState::from_angles(0.26, 4.7);
    c.bench_function("spin_rhs", |bch| {
        bch.iter(|| spin_derivatives(black_box(&params), black_box(&orbit), black_box(&s)))
    });
}

/// A 20000-row body figure (three panels, SVG and PNG; a curve that zig-zags across every
/// pixel column, drawn as a band): what `milank run` spends per body on its figure. Was
/// the timed test `tests/figures.rs::a_20000_row_figure_is_fast` (0.17 s on the 2-core CI
/// machine before bands).
fn figure(c: &mut Criterion) {
    use milank::simulate::Model;
    use milank_report::{render_both, Curve, Panel};
    let pts: Vec<(f64, f64)> = (0..20000)
        .map(|i| {
            let x = i as f64;
            (x * 0.05, (x * 0.013).sin() + 0.1 * (x * 0.9).sin())
        })
        .collect();
    let panel = |y: &str| Panel {
        x_label: "time (kyr)".into(),
        y_label: y.into(),
        curves: vec![Curve {
            label: "RD4".into(),
            model: Model::Rd4,
            points: pts.clone(),
        }],
        vlines: Vec::new(),
        x_range: None,
    };
    let panels = [panel("obliquity (deg)"), panel("e"), panel("i (deg)")];
    let mut g = c.benchmark_group("figures");
    g.sample_size(10);
    g.bench_function("body figure, 20000 rows, 3 panels, SVG + PNG", |bch| {
        bch.iter(|| render_both("timing", black_box(&panels), 1000, 300).unwrap())
    });
    g.finish();
}

fn runs(c: &mut Criterion) {
    let mut g = c.benchmark_group("runs");
    g.sample_size(10).measurement_time(Duration::from_secs(40));
    let sys = system("kepler62_A.toml");
    g.bench_function("rd4 kepler62_A orbits 1 Myr (tol 1e-10)", |bch| {
        bch.iter(|| {
            let mut h = Rd4History::from_system(&sys, 1.0e6, 1e-10).unwrap();
            h.run_to_end().unwrap();
            h.stats()
        })
    });
    g.finish();
}

/// The universal-variable Kepler solve on one orbit (mu = G Msun, a = 1 au) from pericentre.
fn kepler(c: &mut Criterion<ThreadCpu>) {
    let mut g = c.benchmark_group("kepler_drift");
    g.warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    let mu = G_AU3_MSUN_YR2;
    let period = std::f64::consts::TAU / mu.sqrt();
    for e in [0.05, 0.5, 0.9] {
        let el = Elements {
            a_au: 1.0,
            e,
            inc: 0.1,
            longa: 0.4,
            varpi: 1.3,
            mean_anomaly: 0.0,
        };
        let (r0, v0) = to_state(mu, &el);
        // 3P reduces to (round-off of) zero by the whole-period removal: it times that path;
        // 3.3P leaves 0.3 P, a long step that starts Newton from an eccentric-anomaly guess.
        for (label, dt) in [
            ("P_over_20", period / 20.0),
            ("3P", 3.0 * period),
            ("3.3P", 3.3 * period),
        ] {
            g.bench_function(format!("e{e}_dt_{label}"), |bch| {
                bch.iter(|| {
                    let mut r = r0;
                    let mut v = v0;
                    let st = kepler_drift(black_box(mu), &mut r, &mut v, black_box(dt));
                    (r, v, st)
                })
            });
        }
    }
    g.finish();
}

/// One Wisdom-Holman step on the systems of `validation/peers/bench_rebound.py`.
fn wh_step(c: &mut Criterion<ThreadCpu>) {
    let mut g = c.benchmark_group("wh_step");
    g.warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));

    let sun8 = system("solar_system.toml");
    let k62 = system("kepler62_A.toml");
    let tsys = system("tsys.toml");
    type Make = Box<dyn Fn(u32) -> Simulation>;
    let systems: Vec<(&str, Make)> = vec![
        (
            "sun8_dt8d",
            Box::new(move |corr| {
                sim_from_states(&sun8, wh_options(&sun8, 8.0 / 365.25, corr, false))
            }),
        ),
        (
            "kepler62A",
            Box::new({
                let s = k62.clone();
                move |corr| {
                    sim_from_elements(&s, wh_options(&s, period_yr(&s, 0) / 20.0, corr, false))
                }
            }),
        ),
        (
            "kepler62A_gr_all",
            Box::new({
                let s = k62.clone();
                move |corr| {
                    sim_from_elements(&s, wh_options(&s, period_yr(&s, 0) / 20.0, corr, true))
                }
            }),
        ),
        (
            "tsys",
            Box::new(move |corr| {
                sim_from_elements(
                    &tsys,
                    wh_options(&tsys, period_yr(&tsys, 0) / 20.0, corr, false),
                )
            }),
        ),
    ];
    for (name, make) in &systems {
        let gr = name.contains("gr");
        for corr in [11u32, 0] {
            let mut sim = make(corr);
            g.bench_function(format!("{name}_corr{corr}_lazy"), |bch| {
                bch.iter(|| sim.step())
            });
            if gr {
                continue;
            }
            let mut sim = make(corr);
            g.bench_function(format!("{name}_corr{corr}_sync"), |bch| {
                bch.iter(|| {
                    sim.step();
                    sim.synchronize();
                })
            });
        }
        if !gr {
            let mut sim = make(11);
            g.bench_function(format!("{name}_corr11_checked"), |bch| {
                bch.iter(|| {
                    let t = sim.t_yr() + 1.5 * sim.dt_yr();
                    sim.integrate_to(t).unwrap()
                })
            });
        }
    }

    // Democratic heliocentric, no corrector: the scalar kernels against the SIMD lanes
    // (WhOptions::vectorized), one public step and 100 steps through integrate_to (checks
    // every 10 steps, as in a run; divide by 100 for ns/step).
    for (name, make) in &systems {
        if name.contains("gr") {
            continue;
        }
        for vectorized in [false, true] {
            let tag = if vectorized { "lanes" } else { "scalar" };
            let dh = |corr: u32| {
                let mut s = make(corr);
                let st = s.synchronized();
                let mut o = WhOptions::new(s.dt_yr());
                o.map = if vectorized {
                    NbodyMap::DemocraticLanes
                } else {
                    NbodyMap::Democratic
                };
                s = Simulation::from_barycentric(&st.masses_msun, &st.pos_au, &st.vel_au_yr, o)
                    .unwrap();
                s
            };
            let mut sim = dh(0);
            g.bench_function(format!("{name}_dh_{tag}_step"), |bch| {
                bch.iter(|| sim.step())
            });
            let mut sim = dh(0);
            g.bench_function(format!("{name}_dh_{tag}_x100"), |bch| {
                bch.iter(|| {
                    let t = sim.t_yr() + 100.5 * sim.dt_yr();
                    sim.integrate_to(t).unwrap()
                })
            });
        }
    }

    // The shipped case as `milank run --model nbody` builds it (GR on b only, dt = P_b/20,
    // corrector 11), lazy step.
    let kc = case("kepler62_A.toml");
    let mut sim = milank::simulate::build_simulation(&k62, &kc.run).unwrap();
    g.bench_function("kepler62A_case_build_simulation_lazy", |bch| {
        bch.iter(|| sim.step())
    });
    g.finish();
}

criterion_group!(benches, kernels, figure, runs);
criterion_group! {
    name = cpu_benches;
    config = Criterion::default().with_measurement(ThreadCpu);
    targets = kepler, wh_step
}
criterion_main!(benches, cpu_benches);
