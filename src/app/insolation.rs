//! `milank insolation RUN_DIR --body NAME --out DIR`: the insolation of a body over a `run`
//! output (Berger 1978; [`milank::analysis::insolation`]), at each output time and latitude.
//!
//! The orbit (a, e, varpi) and spin (obliquity, psi) come from `RUN_DIR/<body>.csv`; the
//! longitude of perihelion from the moving equinox is `varpi + psi`. The stellar flux at the
//! semi-major axis is `--flux`, else the body's `flux_w_m2`, else the solar constant times
//! the star's `luminosity_lsun` over a^2, from the run's case (the file named in
//! `summary.json`, else the copy `RUN_DIR/case.toml`).

use std::path::{Path, PathBuf};

use milank::analysis::insolation::{field, Geometry, Quantity, QuantityName};
use milank::case::{Case, RunOverrides};
use milank::constants::{DAYS_PER_YEAR, G_AU3_MSUN_YR2};
use milank::error::{Error, Result};
use milank::io::fmt_f64;
use milank::io::run_table::RunTable;
use milank_report::insolation::{render, Field};

use super::spelled;

/// Arguments of `insolation`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A directory written by `milank run`.
    pub dir: PathBuf,
    /// The body (it must have a spin in the run).
    #[arg(long)]
    pub body: String,
    #[command(flatten)]
    /// Output directory.
    pub out: super::OutArgs,
    /// Latitudes LO:HI:N in degrees, linearly spaced.
    #[arg(long, default_value = "-90:90:181", allow_hyphen_values = true)]
    pub latitudes: String,
    /// The quantity.
    #[arg(long, value_parser = spelled::parser::<QuantityName>(), default_value = "peak")]
    pub quantity: QuantityName,
    /// For `daily`: true solar longitude from the vernal equinox, deg.
    #[arg(long, allow_hyphen_values = true)]
    pub solar_longitude: Option<f64>,
    /// For `daily`: days after the vernal equinox (of the body's year of 86400-s days).
    #[arg(long)]
    pub day: Option<f64>,
    /// For `summer_energy`: the threshold, W/m^2 (Huybers 2006 uses 275 at 65 N).
    #[arg(long, default_value_t = 275.0)]
    pub threshold: f64,
    /// Stellar flux at the semi-major axis, W/m^2 (overrides the case).
    #[arg(long)]
    pub flux: Option<f64>,
    /// No summary line.
    #[arg(long)]
    pub quiet: bool,
}

/// The run's case: the file `summary.json` names if it still exists, else the copy.
fn run_case(dir: &Path) -> Option<Case> {
    let summary: Option<serde_json::Value> = std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    let named = summary
        .as_ref()
        .and_then(|s| s["provenance"]["case_file"].as_str().map(PathBuf::from))
        .filter(|p| p.is_file());
    let path = named.unwrap_or_else(|| dir.join(milank::io::provenance::CASE_COPY));
    Case::from_file(&path, &RunOverrides::default()).ok()
}

/// The body's columns a field is made of: times, semi-major axes and the geometry at each
/// row (from `RUN_DIR/<body>.csv`).
struct BodyColumns {
    time: Vec<f64>,
    a_au: Vec<f64>,
    geoms: Vec<Geometry>,
}

/// Reads the body's table of the run directory.
fn body_columns(a: &Args) -> Result<BodyColumns> {
    let t = RunTable::read(&a.dir, &a.body)?;
    let path = a.dir.join(format!("{}.csv", a.body));
    let col = |n: &str| {
        t.col(n).ok_or_else(|| Error::Parse {
            file: path.clone(),
            message: format!(
                "no column `{n}`: insolation needs the body's orbit and spin (a body with a \
                 [body.spin] in the run)"
            ),
        })
    };
    let (varpi, obl, psi) = (
        col("varpi_deg")?,
        col("obliquity_deg")?,
        col("precession_angle_deg")?,
    );
    Ok(BodyColumns {
        time: col("time_yr")?,
        a_au: col("a_au")?,
        geoms: Geometry::of_columns(&col("e")?, &varpi, &obl, &psi),
    })
}

/// The stellar flux at each row's semi-major axis (`--flux` scaled as 1/a^2, else from the
/// run's case) and the length of the body's year (s; Kepler's third law around a
/// solar-mass star when the case is unknown).
fn flux_and_year(a: &Args, a_au: &[f64]) -> Result<(Vec<f64>, f64)> {
    let case = run_case(&a.dir);
    let sys = case.as_ref().and_then(|c| c.prepare().ok());
    let j = sys.as_ref().and_then(|s| s.index_of(&a.body));
    if let Some(f) = a.flux {
        milank::system::limits::FLUX_W_M2.check("", "--flux", f)?;
    }
    let flux_at = |k: usize| -> Result<f64> {
        if let Some(f) = a.flux {
            return Ok(f * (a_au[0] / a_au[k]).powi(2));
        }
        match (&sys, j) {
            (Some(s), Some(j)) => s.flux_at_w_m2(j, a_au[k]).ok_or_else(|| {
                Error::Usage(
                    "the stellar flux is unknown: give --flux W/m^2, or [star] \
                     luminosity_lsun or the body's flux_w_m2 in the case"
                        .into(),
                )
            }),
            _ => Err(Error::Usage(format!(
                "{}: the run's case could not be read; give --flux W/m^2",
                a.dir.display()
            ))),
        }
    };
    let fluxes: Vec<f64> = (0..a_au.len()).map(flux_at).collect::<Result<_>>()?;
    let year_s = match (&sys, j) {
        (Some(s), Some(j)) => s.period_yr(j) * DAYS_PER_YEAR * 86400.0,
        _ => {
            std::f64::consts::TAU
                * (a_au[0].powi(3) / G_AU3_MSUN_YR2).sqrt()
                * DAYS_PER_YEAR
                * 86400.0
        }
    };
    Ok((fluxes, year_s))
}

/// Runs `insolation`.
pub fn execute(a: Args) -> Result<()> {
    milank::system::validate_name("--body", &a.body)?;
    let lats_deg = super::parse_linear("--latitudes", &a.latitudes)?;
    if lats_deg.iter().any(|l| !(-90.0..=90.0).contains(l)) {
        return Err(Error::Usage(format!(
            "--latitudes {}: latitudes must lie in [-90, 90] deg",
            a.latitudes
        )));
    }
    let b = body_columns(&a)?;
    let (fluxes, year_s) = flux_and_year(&a, &b.a_au)?;
    let quantity = a
        .quantity
        .quantity(a.solar_longitude, a.day, a.threshold, year_s)
        .map_err(|_| {
            Error::Usage(
                "--quantity daily needs exactly one of --solar-longitude DEG and --day D".into(),
            )
        })?;
    let out = super::open_output(&a.out, &a.dir.join(format!("{}.csv", a.body)))?;
    let start = std::time::Instant::now();
    let lats: Vec<f64> = lats_deg.iter().map(|l| l.to_radians()).collect();
    let values = field(quantity, &b.geoms, &fluxes, &lats);
    let compute_s = start.elapsed().as_secs_f64();
    let files = output_files(
        &a, quantity, &b.time, &lats_deg, &b.geoms, &fluxes, &values, compute_s,
    )?;
    let dir = super::write_output(out, &files)?;
    if !a.quiet {
        eprintln!(
            "milank: insolation of {} ({}, {} times x {} latitudes) written to {} in {:.2} s",
            a.body,
            a.quantity.as_str(),
            b.time.len(),
            lats_deg.len(),
            dir.display(),
            compute_s
        );
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn output_files(
    a: &Args,
    q: Quantity,
    time: &[f64],
    lats_deg: &[f64],
    geoms: &[Geometry],
    fluxes: &[f64],
    values: &[Vec<(f64, Option<f64>)>],
    compute_s: f64,
) -> Result<Vec<(String, Vec<u8>)>> {
    let energy = matches!(q, Quantity::SummerEnergy { .. });
    let csv = milank::analysis::insolation::field_csv(q, time, lats_deg, values, fmt_f64);
    let mut climate = String::from(
        "time_yr,e,obliquity_deg,varpi_from_equinox_deg,climatic_precession,flux_w_m2\n",
    );
    for (k, g) in geoms.iter().enumerate() {
        climate.push_str(&format!(
            "{},{},{},{},{},{}\n",
            fmt_f64(time[k]),
            fmt_f64(g.e),
            fmt_f64(g.obliquity_rad.to_degrees()),
            fmt_f64(g.varpi_rad.to_degrees().rem_euclid(360.0)),
            fmt_f64(g.climatic_precession()),
            fmt_f64(fluxes[k])
        ));
    }
    let plain: Vec<Vec<f64>> = values
        .iter()
        .map(|r| r.iter().map(|x| x.0).collect())
        .collect();
    let name = a.quantity.description();
    let title = format!("{}: {name}", a.body);
    let unit = if energy { "GJ/m²" } else { "W/m²" };
    let field = Field {
        title: &title,
        label: &format!("{name} ({unit})"),
        times_yr: time,
        latitudes_deg: lats_deg,
        values: &plain,
    };
    let summary = serde_json::json!({
        "body": a.body,
        "run_dir": a.dir.display().to_string(),
        "quantity": a.quantity.as_str(),
        "solar_longitude_deg": a.solar_longitude,
        "day": a.day,
        "threshold_w_m2": (energy).then_some(a.threshold),
        "latitudes_deg": lats_deg,
        "times": time.len(),
        "flux_w_m2_first": fluxes.first(),
        "flux_source": if a.flux.is_some() { "--flux" } else { "the run's case" },
        "method": "Berger (1978) daily mean; time averages by Kepler's second law; src/analysis/insolation.rs",
        "compute_s": compute_s,
        "milank_version": milank::io::provenance::VERSION,
        "git_commit": milank::io::provenance::git_commit(),
    });
    let fig = render(&field)?;
    Ok(vec![
        ("insolation.csv".into(), csv.into_bytes()),
        ("climate.csv".into(), climate.into_bytes()),
        ("insolation.svg".into(), fig.svg.into_bytes()),
        ("insolation.png".into(), fig.png),
        (
            "insolation.json".into(),
            (serde_json::to_string_pretty(&summary).expect("json") + "\n").into_bytes(),
        ),
    ])
}
