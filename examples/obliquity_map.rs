//! Compute an obliquity-amplitude map (the seed paper's Fig. 5 in miniature): Kepler-62 f's
//! obliquity amplitude over rotation period and initial obliquity, on the 4th-order orbit
//! computed once and shared by every grid point.
//!
//! `cargo run --release --example obliquity_map`

use std::path::PathBuf;

use milank::analysis::obliquity_map::{obliquity_map, MapGrid};
use milank::case::{Case, RunOverrides};

fn main() -> Result<(), milank::Error> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("validation/cases/kepler62_A.toml");
    let overrides = RunOverrides {
        years: Some(3.0e5),
        ..Default::default()
    };
    let case = Case::from_file(&path, &overrides)?;
    let sys = case.prepare()?;
    let n = 8;
    let grid = MapGrid {
        // Log-spaced periods 0.5-2 d, obliquities 0-40 deg, psi + Omega = 0 (near state 2).
        rot_periods_days: (0..n)
            .map(|i| 0.5 * 4f64.powf(i as f64 / (n - 1) as f64))
            .collect(),
        obliquities_deg: (0..5).map(|i| 10.0 * i as f64).collect(),
        psi_plus_longa_deg: 0.0,
    };
    let map = obliquity_map(&sys, &case.run, "f", &grid)?;
    println!(
        "Kepler-62 f, {} model, {} yr: {} points in {:.1} s",
        map.model.as_str(),
        map.years,
        map.cells.len(),
        map.run_time_s
    );
    print!("eps0 \\ P_rot:");
    for p in &grid.rot_periods_days {
        print!(" {p:6.3}");
    }
    println!();
    for (io, o) in grid.obliquities_deg.iter().enumerate() {
        print!("{o:>12.1}:");
        for ip in 0..grid.rot_periods_days.len() {
            print!(" {:6.2}", map.cell(ip, io).amplitude_deg);
        }
        println!();
    }
    let best = map
        .cells
        .iter()
        .max_by(|a, b| a.amplitude_deg.total_cmp(&b.amplitude_deg))
        .expect("a non-empty grid");
    println!(
        "largest amplitude {:.2} deg at P = {:.3} d, eps0 = {} deg",
        best.amplitude_deg, best.rot_period_days, best.obliquity0_deg
    );
    Ok(())
}
