//! `milank run CASE --out DIR`: runs a case and writes `DIR/<body>.csv`, the figure of each
//! body `DIR/<body>.svg` and `.png` (unless `--no-plots`; [`milank_report::run`]) and
//! `DIR/summary.json` (docs/commands.md, `milank run`).

use std::path::PathBuf;

use milank::analysis::distrot_outputs;
use milank::error::Result;
use milank::io::run_output::write_body_csv_extra;
use milank::simulate::Model;
use milank::simulate::RunResult;

use super::{spelled, SpanArgs};

/// Arguments of `run`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Case file (TOML).
    pub case: PathBuf,
    #[command(flatten)]
    /// Output directory.
    pub out: super::OutArgs,
    /// Orbit model (overrides the case's run.model).
    #[arg(long, value_parser = spelled::parser::<Model>())]
    pub model: Option<Model>,
    #[command(flatten)]
    /// Span overrides.
    pub span: SpanArgs,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// No figures (`<body>.svg`, `<body>.png`).
    #[arg(long)]
    pub no_plots: bool,
    /// Also write DistRot's diagnostics for spin bodies: cassini_one, cassini_two,
    /// dyn_ellip, prec_f_nat_arcsec_yr, copp (docs/commands.md, milank run).
    #[arg(long)]
    pub distrot_columns: bool,
    /// Output format: `csv` (default) or `vplanet`, which also writes VPLanet's
    /// `<system>.<body>.forward` files and `<system>.log` (docs/commands.md, milank run).
    #[arg(long, default_value = "csv")]
    pub format: String,
}

/// Runs `run`.
pub fn execute(a: Args) -> Result<()> {
    let model = a.model;
    let vplanet_format = match a.format.as_str() {
        "csv" => false,
        "vplanet" => true,
        f => {
            return Err(milank::Error::Usage(format!(
                "--format {f}: not one of csv, vplanet"
            )))
        }
    };
    let c = super::load_case(&a.case, model, &a.span)?;
    let sys = c.prepare()?;
    milank::simulate::check_output_size(&sys, &c.run).map_err(|e| e.in_file(&c.path))?;
    let out = super::open_output(&a.out, &c.path)?;
    if c.insolation.is_some() {
        check_flux(&c, &sys)?;
    }
    let before = c.preflight_warnings(&sys);
    super::print_warnings(&before);
    let res =
        c.run_prepared_with_progress(&sys, &mut crate::progress::bar(!a.quiet, c.run.years))?;
    super::print_warnings(&super::new_warnings(&res.warnings, &before));
    for (j, b) in res.bodies.iter().enumerate() {
        let extra = match (a.distrot_columns, &b.spin) {
            (true, Some(_)) => distrot_outputs::columns(&sys, &res, j)?
                .iter()
                .map(|r| r.values().to_vec())
                .collect(),
            _ => Vec::new(),
        };
        let names: &[&str] = if extra.is_empty() {
            &[]
        } else {
            &distrot_outputs::NAMES
        };
        out.write_with(&format!("{}.csv", b.name), |w| {
            write_body_csv_extra(w, b, names, &extra)
        })?;
    }
    if let Some(req) = &c.insolation {
        for (name, csv) in insolation_tables(&sys, &res, req) {
            out.write(&name, csv.as_bytes())?;
        }
    }
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    if !a.no_plots {
        files.extend(milank_report::run::run_figures(&c.name, &res)?);
    }
    if vplanet_format {
        files.extend(vplanet_files(&c, &sys, &res)?);
    }
    let summary = c.summary_json(&sys, &res)?;
    let summary = serde_json::to_string_pretty(&summary)
        .expect("summary.json holds only strings and numbers");
    files.push(("summary.json".into(), summary.into_bytes()));
    files.push(c.copy_file()?);
    let dir = super::write_output(out, &files)?;
    if let Some(e) = res.stop_error(&format!(
        "the output up to then is in {} (summary.json has \"complete\": false)",
        dir.display()
    )) {
        return Err(e);
    }
    if !a.quiet {
        eprintln!(
            "milank: {} ({} model, {} yr) written to {} in {:.2} s",
            c.name,
            res.model.as_str(),
            res.years(),
            dir.display(),
            res.run_time_s
        );
    }
    Ok(())
}

/// The run in VPLanet's layout (`--format vplanet`): the case's `[vplanet]` table, or the
/// default one (system named after the case, years, au, degrees); columns milank does not
/// compute are named on standard error.
fn vplanet_files(
    c: &milank::case::Case,
    sys: &milank::system::System,
    res: &RunResult,
) -> Result<Vec<(String, Vec<u8>)>> {
    use milank::io::vplanet_forward::{forward_files, ForwardLayout};
    let layout = c.vplanet.clone().unwrap_or_else(|| ForwardLayout {
        system_name: c.name.replace(|ch: char| !ch.is_ascii_alphanumeric(), "_"),
        ..Default::default()
    });
    let mut diag = Vec::new();
    let mut periods = Vec::new();
    for (j, b) in sys.bodies.iter().enumerate() {
        diag.push(match b.spin {
            Some(_) => distrot_outputs::columns(sys, res, j)?,
            None => Vec::new(),
        });
        periods.push(b.spin.as_ref().map(|s| s.physics.rot_period_days));
    }
    let (files, skipped) = forward_files(&layout, res, &diag, &periods)?;
    if !skipped.is_empty() {
        eprintln!(
            "milank: --format vplanet: columns milank does not compute, left out: {}",
            skipped.join(", ")
        );
    }
    Ok(files)
}

/// `[insolation]` needs the stellar flux of every spin body: refused before the run when
/// neither the body's `flux_w_m2` nor the star's `luminosity_lsun` is given.
fn check_flux(c: &milank::case::Case, sys: &milank::system::System) -> Result<()> {
    for (j, b) in sys.bodies.iter().enumerate() {
        if b.spin.is_some() && sys.flux_at_w_m2(j, b.elements.a_au).is_none() {
            return Err(milank::Error::Config {
                file: c.path.clone(),
                key: "insolation".into(),
                message: format!(
                    "needs the stellar flux of \"{}\": give its flux_w_m2 or [star] \
                     luminosity_lsun",
                    b.name
                ),
            });
        }
    }
    Ok(())
}

/// `<body>_insolation.csv` of every spin body for a case's `[insolation]`.
fn insolation_tables(
    sys: &milank::system::System,
    res: &RunResult,
    req: &milank::analysis::insolation::Request,
) -> Vec<(String, String)> {
    use milank::analysis::insolation::{field, field_csv, Geometry, Quantity};
    let mut out = Vec::new();
    for (j, b) in res.bodies.iter().enumerate() {
        let Some(geoms) = Geometry::of_series(b) else {
            continue;
        };
        let q = match req.quantity {
            Quantity::SummerEnergy { threshold_w_m2, .. } => Quantity::SummerEnergy {
                threshold_w_m2,
                year_s: sys.period_s(j),
            },
            other => other,
        };
        let fluxes: Vec<f64> = b
            .orbit
            .iter()
            .map(|o| sys.flux_at_w_m2(j, o.a_au).unwrap_or(f64::NAN))
            .collect();
        let lats: Vec<f64> = req.latitudes_deg.iter().map(|l| l.to_radians()).collect();
        let values = field(q, &geoms, &fluxes, &lats);
        let times: Vec<f64> = b.orbit.iter().map(|o| o.t_yr).collect();
        out.push((
            format!("{}_insolation.csv", b.name),
            field_csv(q, &times, &req.latitudes_deg, &values, milank::io::fmt_f64),
        ));
    }
    out
}
