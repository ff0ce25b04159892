//! GR as a potential (Nobili & Roxburgh 1986; REBOUNDx `gr_potential`, Tamayo et al. 2020):
//! the perihelion precession of a Mercury-like planet matches
//! `3 n G M / (c^2 a (1 - e^2))` (Einstein 1915: 42.98 arcsec/century for Mercury), and the
//! map with GR still conserves the energy that includes the GR potential.

use milank::constants::{ARCSEC_PER_RAD, G_AU3_MSUN_YR2};
use milank::elements::{wrap_pi, Elements};
use milank::nbody::diagnostics::linear_trend;
use milank::nbody::gr::gr_precession_rate_rad_yr;
use milank::nbody::{Coordinates, ElementFrame, NbodyMap, Simulation, WhOptions};

const A_AU: f64 = 0.387;
const E: f64 = 0.2056;
const M_PLANET: f64 = 1.66e-7;

fn mercury(coords: Coordinates, gr: bool) -> Simulation {
    let el = Elements {
        a_au: A_AU,
        e: E,
        inc: 0.12,
        longa: 0.84,
        varpi: 1.35,
        mean_anomaly: 3.05,
    };
    let period = std::f64::consts::TAU * (A_AU.powi(3) / G_AU3_MSUN_YR2).sqrt();
    let mut o = WhOptions::new(period / 50.0);
    o.gr = vec![gr];
    o.map = if coords == Coordinates::Jacobi {
        NbodyMap::Jacobi {
            corrector: milank::nbody::Corrector::default(),
        }
    } else {
        NbodyMap::Democratic
    };
    Simulation::from_elements(1.0, &[(M_PLANET, el)], ElementFrame::Heliocentric, o).unwrap()
}

/// Perihelion precession rate over 2000 yr (8300 orbits), fitted to 200 outputs.
fn precession_arcsec_per_century(sim: &mut Simulation) -> f64 {
    let t_end = 2000.0;
    let (mut ts, mut ws) = (vec![], vec![]);
    let mut last = sim.heliocentric_elements().unwrap()[0].varpi;
    let mut unwrapped = last;
    for k in 1..=200 {
        sim.integrate_to(t_end * k as f64 / 200.0).unwrap();
        let w = sim.heliocentric_elements().unwrap()[0].varpi;
        unwrapped += wrap_pi(w - last);
        last = w;
        ts.push(sim.t_yr());
        ws.push(unwrapped);
    }
    let (slope, _) = linear_trend(&ts, &ws).unwrap();
    slope * ARCSEC_PER_RAD * 100.0
}

#[test]
fn mercury_perihelion_precession() {
    let expected = gr_precession_rate_rad_yr(G_AU3_MSUN_YR2, A_AU, E) * ARCSEC_PER_RAD * 100.0;
    // Einstein's value for Mercury's elements is 42.98"/cy (a = 0.387 au, e = 0.2056).
    assert!((expected - 42.98).abs() < 0.1, "formula gives {expected}");
    for coords in [Coordinates::Jacobi, Coordinates::DemocraticHeliocentric] {
        let got = precession_arcsec_per_century(&mut mercury(coords, true));
        println!("{coords:?}: GR precession {got:.4} arcsec/century, expected {expected:.4} ({:+.3e} relative)", got / expected - 1.0);
        assert!((got / expected - 1.0).abs() < 0.01, "{got} vs {expected}");
    }
    // Without GR a lone planet does not precess (|rate| well below 1% of the GR rate).
    let none = precession_arcsec_per_century(&mut mercury(Coordinates::Jacobi, false));
    println!("without GR: {none:.3e} arcsec/century");
    assert!(none.abs() < 0.01 * expected);
}

/// The energy including the GR potential is conserved by the map with GR (the GR term is part
/// of the Hamiltonian, not an ad-hoc force); leaving the GR term out of the energy shows its
/// oscillation, so the check is not vacuous.
#[test]
fn energy_with_gr_potential_is_conserved() {
    let mut sim = mercury(Coordinates::Jacobi, true);
    let e0 = sim.energy();
    let s0 = sim.synchronized();
    let e0_newton = s0.energy(&[]);
    let (mut worst, mut worst_newton) = (0.0f64, 0.0f64);
    for k in 1..=100 {
        sim.integrate_to(k as f64 * 0.5).unwrap();
        worst = worst.max(((sim.energy() - e0) / e0).abs());
        let s = sim.synchronized();
        worst_newton = worst_newton.max(((s.energy(&[]) - e0_newton) / e0_newton).abs());
    }
    println!(
        "GR run: |dE/E| with GR potential {worst:.3e}, Newtonian energy only {worst_newton:.3e}"
    );
    assert!(worst < 1e-13);
    assert!(worst_newton > 100.0 * worst);
}
