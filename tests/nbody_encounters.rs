//! Stopping conditions: close encounters (separation below a multiple of the mutual Hill
//! radius, Chambers et al. 1996) and unbound (e >= 1) orbits stop the run with
//! `Error::Stopped` naming the time and the bodies.

use milank::elements::Elements;
use milank::error::StopReason;
use milank::nbody::{ElementFrame, Simulation, WhOptions};
use milank::Error;

fn el(a: f64, e: f64, varpi: f64, m: f64) -> Elements {
    Elements {
        a_au: a,
        e,
        inc: 0.01,
        longa: 0.0,
        varpi,
        mean_anomaly: m,
    }
}

/// Two Jupiter-mass planets on crossing orbits (pericentre of the outer inside the
/// apocentre of the inner) meet within a few hundred years.
#[test]
fn crossing_orbits_stop_at_close_encounter() {
    let planets = [
        (1e-3, el(1.0, 0.2, 0.0, 0.0)),
        (1e-3, el(1.15, 0.2, 3.1, 2.0)),
    ];
    let mut sim = Simulation::from_elements(
        1.0,
        &planets,
        ElementFrame::Heliocentric,
        WhOptions::new(0.01),
    )
    .unwrap();
    sim.set_names(&["Star", "b", "c"]).unwrap();
    let err = sim.integrate_to(1000.0).unwrap_err();
    println!("{err}");
    match &err {
        Error::Stopped { t_yr, reason } => {
            assert!(
                matches!(reason, StopReason::CloseEncounter { a, b, .. } if a == "body 1 (b)" && b == "body 2 (c)"),
                "{reason:?}"
            );
            let message = reason.to_string();
            assert!(*t_yr > 0.0 && *t_yr < 1000.0);
            assert!(
                (sim.t_yr() - t_yr).abs() < 1e-12,
                "stopped at the detection time"
            );
            assert!(
                message.contains("close encounter between body 1 (b) and body 2 (c)"),
                "{message}"
            );
            assert!(message.contains("mutual Hill radii"), "{message}");
        }
        other => panic!("expected Stopped, got {other}"),
    }
    // The state at the stop is kept: the separation is indeed below one mutual Hill radius.
    let s = sim.synchronized();
    let d = milank::elements::norm(milank::elements::sub(s.pos_au[1], s.pos_au[2]));
    let rh = (2e-3f64 / 3.0).cbrt() * 1.075;
    assert!(d < 1.3 * rh, "separation {d} vs R_H {rh}");
}

/// The same system with the encounter test disabled (factor 0) scatters; with a
/// stellar-mass companion the inner planet is soon ejected, which is reported as unbound.
#[test]
fn ejection_stops_as_unbound() {
    let planets = [
        (1e-6, el(2.0, 0.1, 0.0, 0.0)),
        (0.5, el(3.0, 0.1, 2.0, 1.0)),
    ];
    let mut o = WhOptions::new(0.002);
    o.encounter_hill_factor = 0.0;
    o.check_interval_steps = 1;
    let mut sim = Simulation::from_elements(1.0, &planets, ElementFrame::Jacobi, o).unwrap();
    let err = sim.integrate_to(2000.0).unwrap_err();
    println!("{err}");
    match &err {
        Error::Stopped { t_yr, reason } => {
            assert!(
                matches!(reason, StopReason::Unbound { e, .. } if *e >= 1.0),
                "{reason:?}"
            );
            let message = reason.to_string();
            assert!(*t_yr > 0.0);
            assert!(
                message.contains("body 1 is unbound") && message.contains(">= 1"),
                "{message}"
            );
        }
        other => panic!("expected Stopped, got {other}"),
    }
}

/// An unbound orbit at the start is refused when the simulation is built.
#[test]
fn unbound_initial_state_is_refused() {
    let m = [1.0, 1e-6];
    let x = [[0.0; 3], [1.0, 0.0, 0.0]];
    let v = [[0.0; 3], [0.0, 9.0, 0.0]]; // escape speed at 1 au is 8.9 au/yr
    let err = Simulation::from_barycentric(&m, &x, &v, WhOptions::new(0.01))
        .map(|_| ())
        .unwrap_err();
    println!("{err}");
    assert!(matches!(err, Error::Physics { .. }));
    assert!(
        err.to_string().contains("initial state: body 1 is unbound"),
        "{err}"
    );
}

/// Well-separated planets are not flagged (no false alarms) over many orbits.
#[test]
fn no_false_alarm_for_separated_planets() {
    let planets = [
        (1e-3, el(1.0, 0.05, 0.0, 0.0)),
        (1e-3, el(2.0, 0.05, 3.1, 2.0)),
    ];
    let mut sim =
        Simulation::from_elements(1.0, &planets, ElementFrame::Jacobi, WhOptions::new(0.02))
            .unwrap();
    sim.integrate_to(500.0).unwrap();
}
