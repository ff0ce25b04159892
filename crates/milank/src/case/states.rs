//! State-vector cases: `[states]` names a barycentric CSV (au, au/day) whose rows are the
//! star and its bodies; optional `[[body]]` tables add per-body settings by row.

use std::collections::BTreeSet;
use std::path::Path;

use super::reader::{Ctx, Table};
use crate::constants::{DAYS_PER_YEAR, G_AU3_MSUN_YR2};
use crate::elements::{self, scale, Vec3};
use crate::error::{Error, Result};
use crate::system::{limits, validate_name, BodySpec, Spin};

/// A row of a state-vector CSV.
#[derive(Debug, Clone)]
pub struct StateRow {
    /// Row name.
    pub name: String,
    /// Mass, Msun.
    pub mass_msun: f64,
    /// Position, au.
    pub r_au: Vec3,
    /// Velocity, au/day.
    pub v_au_day: Vec3,
}

/// Reads a barycentric state-vector CSV (columns `name,gm_au3_day2,mass_msun,x_au,y_au,z_au,
/// vx_au_day,vy_au_day,vz_au_day`; lines starting with `#` are comments).
pub fn read_state_csv(path: &Path) -> Result<Vec<StateRow>> {
    let text = super::reader::read_text(path, "state-vector CSV", super::reader::MAX_CSV_BYTES)?;
    let perr = |m: String| Error::Parse {
        file: path.to_path_buf(),
        message: m,
    };
    let mut rdr = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers = rdr.headers().map_err(|e| perr(e.to_string()))?.clone();
    let col = |n: &str| {
        headers
            .iter()
            .position(|h| h == n)
            .ok_or_else(|| perr(format!("missing column `{n}`")))
    };
    let ci = [
        col("name")?,
        col("mass_msun")?,
        col("x_au")?,
        col("y_au")?,
        col("z_au")?,
        col("vx_au_day")?,
        col("vy_au_day")?,
        col("vz_au_day")?,
    ];
    let mut rows: Vec<StateRow> = Vec::new();
    let mut seen = BTreeSet::new();
    for (line, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| perr(e.to_string()))?;
        let name = rec.get(ci[0]).unwrap_or("").to_string();
        if name.is_empty() {
            return Err(perr(format!("row {}: empty name", line + 1)));
        }
        if !seen.insert(name.to_lowercase()) {
            let first = rows
                .iter()
                .position(|r| r.name.eq_ignore_ascii_case(&name))
                .map_or(0, |i| i + 1);
            return Err(perr(format!(
                "row {} (\"{name}\") repeats the name of row {first}: every row must name a \
                 different body (names that differ only in case collide as file names)",
                line + 1
            )));
        }
        let mut x = [0.0; 7];
        for (j, c) in ci[1..].iter().enumerate() {
            let s = rec.get(*c).unwrap_or("");
            x[j] = s
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    perr(format!(
                        "row {} (\"{name}\"), column `{}`: \"{s}\" is not a finite number",
                        line + 1,
                        &headers[*c]
                    ))
                })?;
        }
        if x[0] <= 0.0 {
            return Err(perr(format!("row \"{name}\": mass_msun must be > 0")));
        }
        rows.push(StateRow {
            name,
            mass_msun: x[0],
            r_au: [x[1], x[2], x[3]],
            v_au_day: [x[4], x[5], x[6]],
        });
    }
    Ok(rows)
}

/// Largest relative difference between an `a_au` override and the osculating semi-major axis
/// of its row (mean and osculating a of the planets differ by < 1e-3).
pub const MAX_A_OVERRIDE_OFFSET: f64 = 0.05;

/// Keys of `[states]`.
pub(super) const STATES_KEYS: &str = "file, central";

/// Per-body settings a `[[body]]` table gives a row of the state CSV.
struct RowSettings {
    name: String,
    row: String,
    gr: bool,
    a: Option<f64>,
    radius: Option<f64>,
    flux: Option<f64>,
    spin: Option<Spin>,
}

/// The rows of the state CSV a case names and the index of its central body.
struct StateRows {
    path: std::path::PathBuf,
    rows: Vec<StateRow>,
    central: usize,
}

impl StateRows {
    fn names(&self) -> String {
        self.rows
            .iter()
            .map(|r| r.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }
}

pub(crate) fn read_states_case(
    ctx: &Ctx,
    st: &toml::Table,
    body_arr: Option<&Vec<toml::Value>>,
    constants: crate::system::Constants,
) -> Result<(f64, (Vec3, Vec3), Vec<BodySpec>)> {
    let rows = read_rows(ctx, st)?;
    let star = &rows.rows[rows.central];
    let star_state = (star.r_au, scale(star.v_au_day, DAYS_PER_YEAR));
    let mut settings: Vec<RowSettings> = Vec::new();
    for (i, v) in body_arr.into_iter().flatten().enumerate() {
        let s = row_settings(ctx, i, v, &rows, constants)?;
        if settings.iter().any(|e| e.row == s.row) {
            return Err(ctx.err(
                &format!("body \"{}\".row", s.name),
                format!("row \"{}\" is already used by another [[body]]", s.row),
            ));
        }
        settings.push(s);
    }
    let mut bodies = Vec::new();
    for (i, r) in rows.rows.iter().enumerate() {
        if i != rows.central {
            let s = settings.iter().find(|e| e.row == r.name);
            bodies.push(body_of_row(ctx, &rows, star_state, r, s)?);
        }
    }
    Ok((star.mass_msun, star_state, bodies))
}

/// Reads `[states]`: the CSV it names (relative to the case file) and its central row.
fn read_rows(ctx: &Ctx, st: &toml::Table) -> Result<StateRows> {
    let mut t = Table::new(ctx, "states", st);
    let file = t.req_str("file")?;
    let central = t.opt_str("central")?;
    t.finish(STATES_KEYS)?;
    let base = ctx.file.parent().unwrap_or(Path::new("."));
    let path = base.join(file);
    let rows = read_state_csv(&path).map_err(|e| match e {
        Error::Io { source, .. } => ctx.err(
            "states.file",
            format!("cannot read {}: {source}", path.display()),
        ),
        other => other,
    })?;
    let central = match central {
        None => 0,
        Some(c) => rows.iter().position(|r| r.name == c).ok_or_else(|| {
            ctx.err(
                "states.central",
                format!("no row named \"{c}\" in {}", path.display()),
            )
        })?,
    };
    if rows.is_empty() {
        return Err(ctx.err("states.file", "the CSV has no rows"));
    }
    Ok(StateRows {
        path,
        rows,
        central,
    })
}

/// Reads the `i`-th `[[body]]` of a state-vector case: the row it names and its settings.
fn row_settings(
    ctx: &Ctx,
    i: usize,
    v: &toml::Value,
    rows: &StateRows,
    constants: crate::system::Constants,
) -> Result<RowSettings> {
    let toml::Value::Table(bt) = v else {
        return Err(ctx.err(&format!("body[{i}]"), "expected a table"));
    };
    let label = match bt.get("name") {
        Some(toml::Value::String(s)) => format!("body \"{s}\""),
        _ => format!("body[{i}]"),
    };
    let mut b = Table::new(ctx, label, bt);
    let name = b.req_str("name")?.to_string();
    validate_name(&b.key("name"), &name).map_err(|e| e.in_file(ctx.file))?;
    let row = b.opt_str("row")?.unwrap_or(&name).to_string();
    let star = &rows.rows[rows.central].name;
    if !rows.rows.iter().any(|r| r.name == row) || &row == star {
        return Err(b.err(
            "row",
            format!(
                "no body row \"{row}\" in {} (rows: {})",
                rows.path.display(),
                rows.names()
            ),
        ));
    }
    let gr = b.opt_bool("gr")?.unwrap_or(false);
    let a = b.opt_f64("a_au")?;
    if let Some(x) = a {
        b.check("a_au", x, &limits::A_AU)?;
    }
    let radius = b.opt_f64("radius_rearth")?;
    if let Some(r) = radius {
        b.check("radius_rearth", r, &limits::RADIUS_REARTH)?;
    }
    let flux = super::body::parse_flux(&mut b)?;
    let spin = super::body::parse_spin(&mut b, radius.is_some(), constants)?;
    b.finish(super::body::STATE_BODY_KEYS)?;
    Ok(RowSettings {
        name,
        row,
        gr,
        a,
        radius,
        flux,
        spin,
    })
}

/// The body of one non-central row: its elements about the central body and the settings
/// its `[[body]]` gives, if any.
fn body_of_row(
    ctx: &Ctx,
    rows: &StateRows,
    star_state: (Vec3, Vec3),
    r: &StateRow,
    settings: Option<&RowSettings>,
) -> Result<BodySpec> {
    let star = &rows.rows[rows.central];
    let name = match settings {
        Some(e) => e.name.clone(),
        None => {
            // A row name becomes a file name: it must pass the body-name rules.
            validate_name("", &r.name).map_err(|_| {
                ctx.err(
                    "states.file",
                    format!(
                        "row \"{}\" of {}: not a valid body name (1-64 characters from \
                         A-Z a-z 0-9 - _ . +; it names the output file): add a [[body]] \
                         with name = \"...\" and row = \"{}\"",
                        r.name,
                        rows.path.display(),
                        r.name
                    ),
                )
            })?;
            r.name.clone()
        }
    };
    let v = scale(r.v_au_day, DAYS_PER_YEAR);
    let rel_r = elements::sub(r.r_au, star_state.0);
    let rel_v = elements::sub(v, star_state.1);
    let mu = G_AU3_MSUN_YR2 * (star.mass_msun + r.mass_msun);
    let el = elements::from_state(mu, rel_r, rel_v).ok_or_else(|| {
        ctx.err(
            "states.file",
            format!(
                "row \"{}\": not on a bound orbit about \"{}\" (e >= 1)",
                r.name, star.name
            ),
        )
    })?;
    if let Some(a) = settings.and_then(|e| e.a) {
        check_a_override(ctx, &name, &r.name, a, el.a_au)?;
    }
    Ok(BodySpec {
        name,
        mass_msun: r.mass_msun,
        elements: el,
        state: Some((r.r_au, v)),
        secular_a_au: settings.and_then(|e| e.a),
        gr: settings.map(|e| e.gr).unwrap_or(false),
        radius_rearth: settings.and_then(|e| e.radius),
        flux_w_m2: settings.and_then(|e| e.flux),
        spin: settings.and_then(|e| e.spin.clone()),
    })
}

/// Refuses an `a_au` override more than [`MAX_A_OVERRIDE_OFFSET`] from the osculating
/// semi-major axis of its row: a mean a differs from the osculating one by far less.
fn check_a_override(ctx: &Ctx, name: &str, row: &str, a: f64, osculating_au: f64) -> Result<()> {
    let off = (a - osculating_au).abs() / osculating_au;
    if off > MAX_A_OVERRIDE_OFFSET {
        return Err(ctx.err(
            &format!("body \"{name}\".a_au"),
            format!(
                "{a} au is {:.1}% from the osculating semi-major axis of row \"{row}\" \
                 ({osculating_au:.6} au); allowed within {}% (a mean a differs from the \
                 osculating one by far less)",
                100.0 * off,
                100.0 * MAX_A_OVERRIDE_OFFSET
            ),
        ));
    }
    Ok(())
}
