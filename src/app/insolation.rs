//! `milank insolation RUN_DIR --body NAME --out DIR`: the insolation of a body over a `run`
//! output (Berger 1978; [`milank::analysis::insolation`]), at each output time and latitude.
//!
//! The orbit (a, e, varpi) and spin (obliquity, psi) come from `RUN_DIR/<body>.csv`; the
//! longitude of perihelion from the moving equinox is `varpi + psi`. The stellar flux at the
//! initial semi-major axis is `--flux`, else what the run recorded in `RUN_DIR/summary.json`
//! (the body's `flux_w_m2`, else the solar constant times the star's `luminosity_lsun` over
//! a^2, with the run's `--set` values applied); the year is the run's too. Nothing outside
//! `RUN_DIR` is read.

use std::path::{Path, PathBuf};

use milank::analysis::insolation::{check_field, field, Geometry, Quantity, QuantityName};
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
    #[arg(long, allow_hyphen_values = true)]
    pub day: Option<f64>,
    /// For `summer_energy`: the threshold, W/m^2 (Huybers 2006 uses 275 at 65 N).
    #[arg(long, default_value_t = 275.0, allow_hyphen_values = true)]
    pub threshold: f64,
    /// Stellar flux at the semi-major axis, W/m^2 (overrides the case).
    #[arg(long, allow_hyphen_values = true)]
    pub flux: Option<f64>,
    /// No summary line.
    #[arg(long)]
    pub quiet: bool,
}

/// The body's columns a field is made of: times, semi-major axes and the geometry at each
/// row (from `RUN_DIR/<body>.csv`).
struct BodyColumns {
    time: Vec<f64>,
    a_au: Vec<f64>,
    geoms: Vec<Geometry>,
}

/// An error of the library's checks of the inputs, named in the command's terms: a row of
/// the table by its file, an argument by its flag.
fn in_table(path: &Path, e: Error) -> Error {
    match e {
        Error::Invalid { key, message } => match key.as_str() {
            "solar_longitude_deg" => Error::Usage(format!("--solar-longitude: {message}")),
            "day" => Error::Usage(format!("--day: {message}")),
            "threshold_w_m2" => Error::Usage(format!("--threshold: {message}")),
            "latitudes" => Error::Usage(format!("--latitudes: {message}")),
            _ => Error::Parse {
                file: path.to_path_buf(),
                message: format!("{key}: {message}"),
            },
        },
        other => other,
    }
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
        geoms: Geometry::of_columns(&col("e")?, &varpi, &obl, &psi)
            .map_err(|e| in_table(&path, e))?,
    })
}

/// The stellar flux at each row's semi-major axis (`--flux` at the initial axis, else the
/// run's own record, both scaled as 1/a^2) and the length of the body's year (s), both from
/// `RUN_DIR/summary.json` ([`milank::io::run_output::read_illumination`]): nothing outside
/// the run directory is read.
fn flux_and_year(a: &Args, a_au: &[f64]) -> Result<(Vec<f64>, f64)> {
    let mut il = milank::io::run_output::read_illumination(&a.dir, &a.body)?;
    if let Some(f) = a.flux {
        milank::system::limits::FLUX_W_M2.check("", "--flux", f)?;
        il.flux_w_m2_at_a0 = Some(f);
        il.a0_au = a_au[0];
    }
    let fluxes = a_au
        .iter()
        .map(|&x| {
            il.flux_at_w_m2(x).ok_or_else(|| {
                Error::Usage(format!(
                    "{}: the stellar flux is unknown (the case gave neither [star] \
                     luminosity_lsun nor the body's flux_w_m2): give --flux W/m^2",
                    a.dir.display()
                ))
            })
        })
        .collect::<Result<Vec<f64>>>()?;
    Ok((fluxes, il.year_s))
}

/// Runs `insolation`.
pub fn execute(a: Args) -> Result<()> {
    milank::system::validate_name("--body", &a.body)?;
    let lats_deg = super::parse_linear("--latitudes", &a.latitudes)?;
    let table = a.dir.join(format!("{}.csv", a.body));
    let b = body_columns(&a)?;
    if b.a_au.is_empty() {
        return Err(in_table(&table, check_field(&[], &[], &[0.0]).unwrap_err()));
    }
    let (fluxes, year_s) = flux_and_year(&a, &b.a_au)?;
    let quantity = a
        .quantity
        .quantity(a.solar_longitude, a.day, a.threshold, year_s)
        .map_err(|e| match e {
            Error::Usage(_) => Error::Usage(
                "--quantity daily needs exactly one of --solar-longitude DEG and --day D".into(),
            ),
            other => in_table(&table, other),
        })?;
    check_field(&b.a_au, &fluxes, &lats_deg).map_err(|e| in_table(&table, e))?;
    let out = super::open_output(&a.out, &table)?;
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
        "flux_source": if a.flux.is_some() { "--flux" } else { "summary.json derived.illumination" },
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
