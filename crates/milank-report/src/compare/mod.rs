//! The report of a comparison ([`milank::analysis::compare::Comparison`]): tables
//! (`frequencies.csv`, `obliquity.csv`), `report.md`, `report.json` and the figures (SVG and
//! PNG),
//! rendered as files for the command layer to write.

mod figures;
mod json;
mod markdown;
mod tables;

pub use figures::figures;
pub use json::report_json;
pub use markdown::report_md;
pub use tables::{frequencies_csv, obliquity_csv, FREQUENCIES_HEADER, OBLIQUITY_HEADER};

use milank::analysis::compare::Comparison;
use milank::error::Result;

/// A figure written with the report.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File name, e.g. `f_obliquity.svg`.
    pub file: String,
    /// Caption (in `report.md`).
    pub caption: String,
    /// Legend labels of the data series (panels in order).
    pub series: Vec<String>,
    /// The SVG text.
    pub svg: String,
}

/// `f_obliquity.svg` -> `f_obliquity.png`.
pub fn png_name(svg_file: &str) -> String {
    format!("{}.png", svg_file.strip_suffix(".svg").unwrap_or(svg_file))
}

/// Every file of the report, (name, contents), in the order they are written. The time
/// spent on the figures is added to `cmp.analysis_time_s`.
pub fn render(cmp: &mut Comparison) -> Result<Vec<(String, Vec<u8>)>> {
    let start = std::time::Instant::now();
    let figs = figures(cmp)?;
    cmp.analysis_time_s += start.elapsed().as_secs_f64();
    let mut files = vec![
        (
            "frequencies.csv".to_string(),
            frequencies_csv(cmp).into_bytes(),
        ),
        ("obliquity.csv".to_string(), obliquity_csv(cmp).into_bytes()),
    ];
    for f in &figs {
        files.push((f.file.clone(), f.svg.clone().into_bytes()));
        // The PNG of the same picture beside it.
        let png = crate::raster::png_of_svg(&f.svg, crate::raster::PNG_SCALE)?;
        files.push((png_name(&f.file), png));
    }
    files.push(("report.md".into(), report_md(cmp, &figs).into_bytes()));
    let json = serde_json::to_string_pretty(&report_json(cmp, &figs))
        .expect("report.json holds only strings and numbers");
    files.push(("report.json".into(), json.into_bytes()));
    Ok(files)
}
