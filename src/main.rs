//! `milank`: the command-line face of the milank library.
//!
//! Exit status: 0 success; 2 bad input (case file, arguments); 3 physics or integration
//! failure; 4 I/O failure; 5 a run stopped early (partial output kept); 6 a comparison
//! outside its tolerance (`compare`; its report is written). Errors are one paragraph on
//! standard error.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use milank::config::{Case, Model, RunOverrides};
use milank::error::{Error, Result};

#[derive(Parser)]
#[command(name = "milank", version, about = "Exo-Milankovitch cycles: secular and N-body orbits driving one obliquity solver", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The Laplace-Lagrange eigen-solution of a case: g_i, s_i (arcsec/yr), and with --body
    /// that body's amplitude in each mode. CSV on standard output.
    Eigen {
        /// Case file (TOML).
        case: PathBuf,
        /// Add this body's eccentricity and inclination amplitudes per mode.
        #[arg(long)]
        body: Option<String>,
        /// JSON instead of CSV.
        #[arg(long)]
        json: bool,
    },
    /// Runs a case and writes DIR/<body>.csv and DIR/summary.json.
    Run {
        /// Case file (TOML).
        case: PathBuf,
        /// Output directory (written atomically: created or replaced when complete).
        #[arg(long)]
        out: PathBuf,
        /// Orbit model: ll2 | rd4 | nbody (overrides [run] model).
        #[arg(long)]
        model: Option<String>,
        /// Length of the run in years, negative into the past (overrides [run] years).
        #[arg(long, allow_hyphen_values = true)]
        years: Option<f64>,
        /// Output cadence in years (overrides [run] output_years).
        #[arg(long)]
        output_years: Option<f64>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Cassini states of a body's spin axis for each inclination mode, over a range of
    /// rotation periods. CSV rot_period_days,mode,theta1_deg..theta4_deg on standard output.
    Cassini {
        /// Case file (TOML).
        case: PathBuf,
        /// The body (needs a [body.spin] for its radius, mass and C/MR^2).
        #[arg(long)]
        body: String,
        /// Rotation periods LO:HI:N in days, log-spaced.
        #[arg(long, default_value = "0.25:20:200")]
        periods: String,
        /// Add the Ward & Hamilton (2004) approximations as four more columns.
        #[arg(long)]
        approx: bool,
    },
    /// Runs a case under LL2, RD4 and N-body and compares them: frequencies, obliquity
    /// amplitudes and drift, figures; checks the case's [compare] tolerances (exit 6 if
    /// exceeded, after writing DIR).
    Compare {
        /// Case file (TOML).
        case: PathBuf,
        /// Output directory (written atomically: created or replaced when complete).
        #[arg(long)]
        out: PathBuf,
        /// Length of the runs in years, negative into the past (overrides [run] years).
        #[arg(long, allow_hyphen_values = true)]
        years: Option<f64>,
        /// Output cadence in years (overrides [run] output_years).
        #[arg(long)]
        output_years: Option<f64>,
        /// No progress bar, no summary line.
        #[arg(long)]
        quiet: bool,
    },
    /// Obliquity-amplitude map of a body over rotation periods and initial obliquities
    /// (seed paper Figs. 5, 6, 10): DIR/map.csv, cassini.csv, map.svg, map.json.
    Map {
        /// Case file (TOML).
        case: PathBuf,
        /// The body (needs a [body.spin]).
        #[arg(long)]
        body: String,
        /// Output directory (written atomically: created or replaced when complete).
        #[arg(long)]
        out: PathBuf,
        /// Rotation periods LO:HI:N in days, log-spaced.
        #[arg(long, default_value = "0.3:3:40")]
        periods: String,
        /// Initial obliquities LO:HI:N in degrees, linearly spaced.
        #[arg(long, default_value = "0:45:19")]
        obliquities: String,
        /// Initial psi + Omega, deg (0: near Cassini state 2; 180: near state 4).
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        psi_plus_longa: f64,
        /// Orbit model: ll2 | rd4 (overrides [run] model; nbody is refused).
        #[arg(long)]
        model: Option<String>,
        /// Length of each run in years, negative into the past (overrides [run] years).
        #[arg(long, allow_hyphen_values = true)]
        years: Option<f64>,
        /// Obliquity sampling in years (overrides [run] output_years).
        #[arg(long)]
        output_years: Option<f64>,
        /// No summary line.
        #[arg(long)]
        quiet: bool,
    },
    /// Leading spectral lines of zeta + i xi and q + i p of a body in a `run` output
    /// directory, and R(eps) at the obliquity's min and max. CSV on standard output.
    Spectrum {
        /// A directory written by `milank run`.
        dir: PathBuf,
        /// The body.
        #[arg(long)]
        body: String,
        /// Number of lines per series.
        #[arg(long, default_value_t = 5)]
        peaks: usize,
    },
}

fn overrides(
    model: Option<String>,
    years: Option<f64>,
    output_years: Option<f64>,
) -> Result<RunOverrides> {
    let model = match model {
        None => None,
        Some(m) => Some(
            Model::parse(&m)
                .ok_or_else(|| Error::Usage(format!("--model {m}: not one of ll2, rd4, nbody")))?,
        ),
    };
    Ok(RunOverrides {
        model,
        years,
        output_years,
    })
}

fn real_main() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Eigen { case, body, json } => {
            let c = Case::from_file(&case, &RunOverrides::default())?;
            for w in &c.warnings {
                eprintln!("warning: {w}");
            }
            let sys = c.prepare()?;
            let text = milank::cli::eigen_text(&sys, body.as_deref(), json, &case)?;
            print!("{text}");
        }
        Command::Run {
            case,
            out,
            model,
            years,
            output_years,
            quiet,
        } => {
            let c = Case::from_file(&case, &overrides(model, years, output_years)?)?;
            let sys = c.prepare()?;
            let res = milank::run::run_orbits(&c, &sys, !quiet)?;
            for w in &res.warnings {
                eprintln!("warning: {w}");
            }
            let dir = milank::run::write_run(&out, &c, &res)?;
            if let Some(e) = res.stop_error(&format!(
                "the output up to then is in {} (summary.json has \"complete\": false)",
                dir.display()
            )) {
                return Err(e);
            }
            if !quiet {
                eprintln!(
                    "milank: {} ({} model, {} yr) written to {} in {:.2} s",
                    c.name,
                    res.model.as_str(),
                    res.years,
                    dir.display(),
                    res.run_time_s
                );
            }
        }
        Command::Cassini {
            case,
            body,
            periods,
            approx,
        } => {
            let c = Case::from_file(&case, &RunOverrides::default())?;
            let sys = c.prepare()?;
            let p = milank::cli::parse_periods(&periods)?;
            print!("{}", milank::cli::cassini_text(&sys, &body, &p, approx)?);
        }
        Command::Compare {
            case,
            out,
            years,
            output_years,
            quiet,
        } => {
            let c = Case::from_file(&case, &overrides(None, years, output_years)?)?;
            let cmp = milank::compare::compare_case(&c, !quiet)?;
            for w in &cmp.warnings {
                eprintln!("warning: {w}");
            }
            let dir = milank::compare::write_compare(&out, &cmp)?;
            let partial = format!(
                "the comparison of the output up to then is in {}",
                dir.display()
            );
            if let Some(e) = cmp.runs.iter().find_map(|r| r.stop_error(&partial)) {
                return Err(e);
            }
            if !quiet {
                let times: Vec<String> = cmp
                    .runs
                    .iter()
                    .map(|r| format!("{} {:.1} s", r.model.as_str(), r.run_time_s))
                    .collect();
                eprintln!(
                    "milank: compare {} ({} yr; {}) written to {}: {}",
                    c.name,
                    c.run.years,
                    times.join(", "),
                    dir.display(),
                    if cmp.failures().is_empty() {
                        "PASS"
                    } else {
                        "FAIL"
                    }
                );
            }
            if let Some(e) = milank::compare::tolerance_error(&cmp) {
                return Err(e);
            }
        }
        Command::Map {
            case,
            body,
            out,
            periods,
            obliquities,
            psi_plus_longa,
            model,
            years,
            output_years,
            quiet,
        } => {
            let c = Case::from_file(&case, &overrides(model, years, output_years)?)?;
            let sys = c.prepare()?;
            let grid = milank::analysis::obliquity_map::MapGrid {
                rot_periods_days: milank::cli::parse_periods(&periods)?,
                obliquities_deg: milank::cli::parse_linear("--obliquities", &obliquities)?,
                psi_plus_longa_deg: psi_plus_longa,
            };
            let map = milank::analysis::obliquity_map::obliquity_map(&c, &sys, &body, &grid)?;
            for w in &map.warnings {
                eprintln!("warning: {w}");
            }
            let dir = milank::analysis::obliquity_map::write_map(&out, &c, &map)?;
            if !quiet {
                eprintln!(
                    "milank: map of {} ({} points, {} model, {} yr) written to {} in {:.1} s",
                    body,
                    map.cells.len(),
                    map.model.as_str(),
                    map.years,
                    dir.display(),
                    map.run_time_s
                );
            }
        }
        Command::Spectrum { dir, body, peaks } => {
            print!("{}", milank::cli::spectrum_text(&dir, &body, peaks)?);
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match real_main() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("milank: error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}
