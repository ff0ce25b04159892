//! Run a shipped case file and read a body's obliquity series.
//!
//! `cargo run --release --example run_case [CASE] [BODY]` (default: Kepler-62 A, planet f,
//! shortened to 1e5 yr). Prints the obliquity range and the first rows.

use std::path::PathBuf;

use milank::case::{Case, RunOverrides};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let case_path = args.next().map(PathBuf::from).unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("validation/cases/kepler62_A.toml")
    });
    let body = args.next().unwrap_or_else(|| "f".into());
    // Overrides of [run], as the command line's --years / --output-years.
    let overrides = RunOverrides {
        years: Some(1.0e5),
        ..Default::default()
    };
    let case = Case::from_file(&case_path, &overrides)?;
    for w in &case.warnings {
        eprintln!("warning: {w}");
    }
    let result = case.run()?;
    let series = result
        .body(&body)
        .ok_or_else(|| format!("no body {body} in {}", case_path.display()))?;
    let spin = series
        .spin
        .as_ref()
        .ok_or_else(|| format!("body {body} has no [body.spin]"))?;
    let obliquity_deg: Vec<f64> = spin.iter().map(|s| s.obliquity_rad.to_degrees()).collect();
    let (lo, hi) = obliquity_deg
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    println!(
        "{}: {} model, {} yr, {} samples; obliquity of {body} {lo:.4}..{hi:.4} deg (amplitude {:.4})",
        case.name,
        result.model.as_str(),
        result.years(),
        spin.len(),
        hi - lo
    );
    println!("time_yr,obliquity_deg,e,inc_deg");
    for (row, eps) in series.orbit.iter().zip(&obliquity_deg).take(5) {
        let (e, inc, _, _) = row.elements();
        println!("{},{eps:.6},{e:.6},{:.6}", row.t_yr, inc.to_degrees());
    }
    Ok(())
}
