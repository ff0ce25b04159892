//! Build a planetary system in code (no case file), run it under the 4th-order secular model
//! and the N-body integrator, and compare a secular frequency: the nodal regression of the
//! outer planet (its `q + i p`), against the Laplace-Lagrange eigenfrequency.
//!
//! `cargo run --release --example build_in_code`

use milank::analysis::spectrum::frequency_analysis;
use milank::analysis::spectrum::Complex64;
use milank::constants::MJUP_MSUN;
use milank::elements::Elements;
use milank::orbit::ll2::LaplaceLagrange;
use milank::simulate::{run, Model, RunSettings};
use milank::system::{BodySpec, Plane, SystemSpec};

fn main() -> Result<(), milank::Error> {
    // A star of 1 Msun with two Saturn-mass planets at 1 and 2.2 au (period ratio 3.26, far
    // from low-order resonances), small e and i: the regime where all three models agree.
    let el = |a_au: f64, e: f64, inc_deg: f64, longa_deg: f64, varpi_deg: f64| Elements {
        a_au,
        e,
        inc: inc_deg.to_radians(),
        longa: longa_deg.to_radians(),
        varpi: varpi_deg.to_radians(),
        mean_anomaly: 0.0,
    };
    let mut spec = SystemSpec::new(1.0);
    spec.add_body(BodySpec::new(
        "b",
        0.3 * MJUP_MSUN,
        el(1.0, 0.02, 1.0, 10.0, 30.0),
    ));
    spec.add_body(BodySpec::new(
        "c",
        0.3 * MJUP_MSUN,
        el(2.2, 0.03, 2.0, 200.0, 250.0),
    ));
    let sys = spec.prepare(Plane::Invariable)?;

    let ll = LaplaceLagrange::from_system(&sys)?;
    let s_ll: Vec<f64> = ll.s_arcsec_yr();
    // The non-zero inclination mode (the other is the invariable plane itself).
    let s_mode = s_ll
        .iter()
        .copied()
        .fold(0.0f64, |m, s| if s.abs() > m.abs() { s } else { m });
    let years = 6.0e4;
    let settings = RunSettings::new(years, 20.0);
    println!(
        "Laplace-Lagrange s = {s_mode:.4} arcsec/yr (period {:.0} yr)",
        1.296e6 / s_mode.abs()
    );
    for model in [Model::Rd4, Model::Nbody] {
        let res = run(&sys, &settings.with_model(model))?;
        let c = res.body("c").expect("planet c");
        let z: Vec<Complex64> = c
            .orbit
            .iter()
            .map(|r| Complex64::new(r.hkpq[3], r.hkpq[2]))
            .collect();
        let lines = frequency_analysis(&z, settings.output_years, 1)?;
        let f = lines[0].freq_arcsec_yr;
        println!(
            "{:>6}: s = {f:.4} arcsec/yr ({:+.2}% from LL2), run {:.2} s{}",
            model.label(),
            100.0 * (f - s_mode) / s_mode.abs(),
            res.run_time_s,
            res.nbody
                .map(|d| format!(", energy error {:.1e}", d.energy_rel_error_max))
                .unwrap_or_default()
        );
    }
    Ok(())
}
