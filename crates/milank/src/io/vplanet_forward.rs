//! A run written as VPLanet writes one: `<system>.<body>.forward` (or `.backward` for a run
//! into the past) per body, columns in the body's `saOutputOrder` and the units of its
//! `vpl.in`, and a `<system>.log` holding what readers of these files need (the body files
//! and each body's output order with units, as VPLanet's log has them), so that scripts
//! written for VPLanet (`vplanet.get_output`, vplot, bigplanet) read milank's runs.
//!
//! Columns milank computes (VPLanet's output names; a name may be shortened to an unambiguous
//! prefix, in any case, as in VPLanet): `Time`, `SemiMajorAxis`, `Eccentricity`, `Inc`,
//! `LongA`, `LongP`, `ArgP`, `HEcc`, `KEcc`, `Pinc`, `Qinc`, and for a spin body
//! `Obliquity`, `PrecA`, `Xobl` (sin eps cos psi), `Yobl` (sin eps sin psi), `Zobl` (cos eps),
//! `RotPer` (`-RotPer`: days), `CassiniOne`, `CassiniTwo`, `DynEllip`, `PrecFNat`, `COPP`
//! ([`crate::analysis::distrot_outputs`]). Any other name (energies, tides, `DeltaT`, ...) is
//! left out of the file and returned by [`forward_files`] so the caller can say so.

use crate::analysis::distrot_outputs::Row as DistRotRow;
use crate::constants::{AU_M, DAYS_PER_YEAR, DEG_PER_RAD};
use crate::error::{Error, Result};
use crate::simulate::RunResult;

/// The layout of VPLanet's output: names, units and column orders (`[vplanet]` of a case).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ForwardLayout {
    /// `sSystemName`: the files' prefix.
    pub system_name: String,
    /// (`sName`, file) of every body file of `saBodyFiles`, the central body's first (named
    /// in the log).
    pub body_files: Vec<(String, String)>,
    /// Seconds per time unit (`sUnitTime`; default a year).
    pub time_s: Option<f64>,
    /// Metres per length unit (`sUnitLength`; default the au).
    pub length_m: Option<f64>,
    /// Angles in degrees (`sUnitAngle`; default true).
    pub degrees: Option<bool>,
    /// Per body name, its `saOutputOrder` (bodies not listed get the default order).
    pub output_order: Vec<(String, Vec<String>)>,
}

/// Every column name milank can write.
const KNOWN: &[&str] = &[
    "Time",
    "SemiMajorAxis",
    "Eccentricity",
    "Inc",
    "LongA",
    "LongP",
    "ArgP",
    "HEcc",
    "KEcc",
    "Pinc",
    "Qinc",
    "Obliquity",
    "PrecA",
    "Xobl",
    "Yobl",
    "Zobl",
    "RotPer",
    "CassiniOne",
    "CassiniTwo",
    "DynEllip",
    "PrecFNat",
    "COPP",
];

/// The full name a (possibly shortened) VPLanet output name stands for.
fn resolve(name: &str) -> Option<&'static str> {
    let n = name.to_ascii_lowercase();
    if let Some(k) = KNOWN.iter().find(|k| k.to_ascii_lowercase() == n) {
        return Some(k);
    }
    let hits: Vec<&&str> = KNOWN
        .iter()
        .filter(|k| k.to_ascii_lowercase().starts_with(&n))
        .collect();
    (hits.len() == 1).then(|| *hits[0])
}

struct Units {
    time_s: f64,
    length_m: f64,
    degrees: bool,
}

impl Units {
    fn time_name(&self) -> String {
        let y = DAYS_PER_YEAR * 86_400.0;
        let names = [
            (y, "year"),
            (86_400.0, "day"),
            (1.0, "s"),
            (1e6 * y, "Myr"),
            (1e9 * y, "Gyr"),
        ];
        named(self.time_s, &names, "s")
    }
    fn length_name(&self) -> String {
        let names = [(AU_M, "AU"), (1.0, "m"), (1e3, "km"), (0.01, "cm")];
        named(self.length_m, &names, "m")
    }
    fn angle(&self, rad: f64) -> f64 {
        if self.degrees {
            rad * DEG_PER_RAD
        } else {
            rad
        }
    }
    fn angle_name(&self) -> &'static str {
        if self.degrees {
            "deg"
        } else {
            "rad"
        }
    }
}

/// The name of a unit of `factor` SI units, or `"<factor> <si>"`.
fn named(factor: f64, names: &[(f64, &str)], si: &str) -> String {
    names
        .iter()
        .find(|(f, _)| *f == factor)
        .map(|(_, n)| n.to_string())
        .unwrap_or_else(|| format!("{factor} {si}"))
}

/// A column's unit (as VPLanet's log writes it) and its value at row `i`.
fn column(
    name: &str,
    negative: bool,
    u: &Units,
    b: &crate::simulate::BodySeries,
    rot_period_days: Option<f64>,
    d: Option<&DistRotRow>,
    i: usize,
) -> Option<(String, f64)> {
    let r = &b.orbit[i];
    let (e, inc, longa, varpi) = r.elements();
    let sp = b.spin.as_ref().map(|s| &s[i]);
    let yr_s = DAYS_PER_YEAR * 86_400.0;
    let wrap = |x: f64| x.rem_euclid(std::f64::consts::TAU);
    Some(match name {
        "Time" => (u.time_name(), r.t_yr * yr_s / u.time_s),
        "SemiMajorAxis" => (u.length_name(), r.a_au * AU_M / u.length_m),
        "Eccentricity" => (String::new(), e),
        "Inc" => (u.angle_name().into(), u.angle(inc)),
        "LongA" => (u.angle_name().into(), u.angle(longa)),
        "LongP" => (u.angle_name().into(), u.angle(varpi)),
        "ArgP" => (u.angle_name().into(), u.angle(wrap(varpi - longa))),
        "HEcc" => (String::new(), r.hkpq[0]),
        "KEcc" => (String::new(), r.hkpq[1]),
        "Pinc" => (String::new(), r.hkpq[2]),
        "Qinc" => (String::new(), r.hkpq[3]),
        "Obliquity" => (u.angle_name().into(), u.angle(sp?.obliquity_rad)),
        "PrecA" => (u.angle_name().into(), u.angle(sp?.psi_rad)),
        "Xobl" => (String::new(), sp?.obliquity_rad.sin() * sp?.psi_rad.cos()),
        "Yobl" => (String::new(), sp?.obliquity_rad.sin() * sp?.psi_rad.sin()),
        "Zobl" => (String::new(), sp?.obliquity_rad.cos()),
        "RotPer" if negative => ("day".into(), rot_period_days?),
        "RotPer" => (u.time_name(), rot_period_days? * 86_400.0 / u.time_s),
        "CassiniOne" => (String::new(), d?.cassini_one),
        "CassiniTwo" => (String::new(), d?.cassini_two),
        "DynEllip" => (String::new(), d?.dyn_ellip),
        "PrecFNat" => (
            format!("{}/{}", u.angle_name(), u.time_name()),
            u.angle(d?.prec_f_nat_rad_yr) * u.time_s / yr_s,
        ),
        "COPP" => (String::new(), d?.copp),
        _ => return None,
    })
}

/// One body's order: its `saOutputOrder`, or the default (orbit columns, and obliquity and
/// precession angle for a spin body).
fn order_of(layout: &ForwardLayout, b: &crate::simulate::BodySeries) -> Vec<String> {
    if let Some((_, o)) = layout.output_order.iter().find(|(n, _)| *n == b.name) {
        return o.clone();
    }
    // The default orbit columns: the first ones of KNOWN, Time to LongP.
    let mut v: Vec<String> = KNOWN[..6].iter().map(|s| s.to_string()).collect();
    if b.spin.is_some() {
        v.extend(["Obliquity".to_string(), "PrecA".to_string()]);
    }
    v
}

/// A file's name and contents.
pub type NamedFile = (String, Vec<u8>);

/// The files of a run in VPLanet's layout: `(name, bytes)` for every body's `.forward`
/// (`.backward`) file and the `.log`, and the columns left out (`body: name`).
/// `distrot[j]` holds body `j`'s DistRot diagnostics (empty for a body without a spin) and
/// `rot_period_days[j]` its rotation period.
pub fn forward_files(
    layout: &ForwardLayout,
    res: &RunResult,
    distrot: &[Vec<DistRotRow>],
    rot_period_days: &[Option<f64>],
) -> Result<(Vec<NamedFile>, Vec<String>)> {
    let u = Units {
        time_s: layout.time_s.unwrap_or(DAYS_PER_YEAR * 86_400.0),
        length_m: layout.length_m.unwrap_or(AU_M),
        degrees: layout.degrees.unwrap_or(true),
    };
    let sys = &layout.system_name;
    if sys.is_empty() || sys.contains(['/', '\\']) {
        return Err(Error::Invalid {
            key: "vplanet.system_name".into(),
            message: format!("\"{sys}\" cannot name files"),
        });
    }
    let ext = if res.settings.years < 0.0 {
        "backward"
    } else {
        "forward"
    };
    let mut files = Vec::new();
    let mut skipped = Vec::new();
    let mut log_bodies = Vec::new();
    for (j, b) in res.bodies.iter().enumerate() {
        let order = order_of(layout, b);
        let d = distrot.get(j).filter(|v| !v.is_empty());
        let mut cols: Vec<(&'static str, bool)> = Vec::new();
        for name in &order {
            let neg = name.starts_with('-');
            let full = resolve(name.trim_start_matches('-'));
            let ok = full.and_then(|f| {
                (!b.orbit.is_empty())
                    .then(|| column(f, neg, &u, b, rot_period_days[j], d.map(|v| &v[0]), 0))
                    .flatten()
                    .map(|_| f)
            });
            match ok {
                Some(f) => cols.push((f, neg)),
                None => skipped.push(format!("{}: {name}", b.name)),
            }
        }
        let mut text = String::new();
        for i in 0..b.orbit.len() {
            let row: Vec<String> = cols
                .iter()
                .map(|(f, neg)| {
                    let dr = d.map(|v| &v[i]);
                    let (_, x) = column(f, *neg, &u, b, rot_period_days[j], dr, i)
                        .expect("checked on the first row");
                    super::fmt_f64(x)
                })
                .collect();
            text.push_str(&row.join(" "));
            text.push_str(" \n");
        }
        let head: Vec<String> = cols
            .iter()
            .map(|(f, neg)| {
                let (unit, _) = column(f, *neg, &u, b, rot_period_days[j], d.map(|v| &v[0]), 0)
                    .expect("checked");
                format!("{}{f}[{unit}]", if *neg { "-" } else { "" })
            })
            .collect();
        log_bodies.push((b.name.clone(), head.join(" ")));
        files.push((format!("{sys}.{}.{ext}", b.name), text.into_bytes()));
    }
    files.push((
        format!("{sys}.log"),
        log_text(layout, &log_bodies).into_bytes(),
    ));
    Ok((files, skipped))
}

/// The log: the header lines naming the files and, per body, its output order (the
/// structure of VPLanet's log, the other lines left out).
fn log_text(layout: &ForwardLayout, bodies: &[(String, String)]) -> String {
    let sys = &layout.system_name;
    let mut l = vec![
        format!("-------- Log file {sys}.log -------"),
        String::new(),
        "Executable: milank".into(),
        format!("Version: milank {}", super::provenance::VERSION),
        format!("System Name: {sys}"),
        "Primary Input File: vpl.in".into(),
    ];
    let (star, star_file) = layout
        .body_files
        .first()
        .cloned()
        .unwrap_or_else(|| ("star".into(), "star.in".into()));
    l.push(format!("Body File #1: {star_file}"));
    for (k, (name, _)) in bodies.iter().enumerate() {
        let f = layout
            .body_files
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, f)| f.clone())
            .unwrap_or_else(|| format!("{name}.in"));
        l.push(format!("Body File #{}: {f}", k + 2));
    }
    l.push(String::new());
    l.push("---- INITIAL SYSTEM PROPERTIES ----".into());
    l.push(format!("----- BODY: {star} ----"));
    l.push("Output Order:".into());
    for (name, order) in bodies {
        l.push(format!("----- BODY: {name} ----"));
        l.push(format!("Output Order: {order}"));
    }
    l.push(String::new());
    l.push("---- FINAL SYSTEM PROPERTIES ----".into());
    l.join("\n") + "\n"
}
