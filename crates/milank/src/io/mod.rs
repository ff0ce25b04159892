//! Input and output files: the CSV of the analysis tables ([`analysis_tables`]), run directories written atomically ([`OutputDir`]), the number
//! format of every CSV ([`fmt_f64`]), a run's tables and summary ([`run_output`]), a map's
//! files ([`map_output`]), reading a run's tables back ([`run_table`]), peers files
//! ([`peers`]) and provenance ([`provenance`]).
//!
//! A run writes into a temporary sibling directory and renames it onto `DIR` only when
//! every file is complete, so an interrupted or failed run never leaves a half-written `DIR`;
//! an existing `DIR` is replaced only when milank wrote it ([`OutputDir`] says the rules).
//! A run that stops early on purpose (an N-body close encounter) commits what it has with
//! `"complete": false` in `summary.json`.

pub mod analysis_tables;
pub mod map_output;
mod output_dir;
pub mod peers;
pub mod provenance;
pub mod run_output;
pub mod run_table;
pub mod sweep_output;
pub mod vplanet_forward;

pub use output_dir::{is_milank_dir, remove_live_temporaries, OutputDir, Replace, MARKER};

/// Formats a float for CSV output: shortest round-trip representation.
pub fn fmt_f64(x: f64) -> String {
    let mut b = ryu_like(x);
    if b == "-0" {
        b = "0".into();
    }
    b
}

fn ryu_like(x: f64) -> String {
    // Rust's Display for f64 is the shortest representation that round-trips.
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-4..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}
