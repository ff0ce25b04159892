//! Input and output files: the CSV of the analysis tables ([`analysis_tables`]), run directories written atomically ([`OutputDir`]), the number
//! format of every CSV ([`fmt_f64`]), a run's tables and summary ([`run_output`]), a map's
//! files ([`map_output`]), a tides run's ([`tides_output`]), reading a run's tables back ([`run_table`]), peers files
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
pub mod tides_output;
pub mod vplanet_forward;

use std::path::Path;

use crate::error::Result;

pub use output_dir::{is_milank_dir, remove_live_temporaries, OutputDir, Replace, MARKER};

/// Largest case file read (case, sweep file, VPLanet input file), bytes.
pub const MAX_CASE_BYTES: u64 = 1 << 20;
/// Largest state-vector CSV read, bytes.
pub const MAX_CSV_BYTES: u64 = 64 << 20;
/// Largest run table (`DIR/<body>.csv`), sweep journal or shard `points.csv` read back,
/// bytes: read whole into memory, so bounded well below the machine (24 GiB).
pub const MAX_TABLE_BYTES: u64 = 1 << 30;
/// Largest `summary.json` read back, bytes.
pub const MAX_SUMMARY_BYTES: u64 = 64 << 20;

/// `1 MiB`, `64 MiB`, `1 GiB`: a bound as README.md's "Resource bounds" writes it.
fn size_text(bytes: u64) -> String {
    if bytes >= 1 << 30 {
        format!(
            "{} GiB",
            crate::error::fmt_number(bytes as f64 / (1u64 << 30) as f64)
        )
    } else {
        format!(
            "{} MiB",
            crate::error::fmt_number(bytes as f64 / (1u64 << 20) as f64)
        )
    }
}

/// Reads a text file of at most `max_bytes`: a missing file, a file too large (or endless,
/// such as /dev/zero) and text that is not UTF-8 are input errors naming the file.
pub fn read_text(path: &Path, what: &str, max_bytes: u64) -> Result<String> {
    use crate::error::Error;
    use std::io::Read;
    let bad = |m: String| Error::Parse {
        file: path.to_path_buf(),
        message: m,
    };
    let f = std::fs::File::open(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => bad(format!("no such {what}")),
        _ => Error::Io {
            path: path.to_path_buf(),
            source: e,
        },
    })?;
    let too_large = || {
        bad(format!(
            "larger than {}: not a {what}",
            size_text(max_bytes)
        ))
    };
    if let Ok(m) = f.metadata() {
        if m.is_dir() {
            return Err(bad(format!("is a directory, not a {what}")));
        }
        // A regular file's size is known: refuse it before reading a byte (a device or a
        // pipe is bounded by the read below).
        if m.is_file() && m.len() > max_bytes {
            return Err(too_large());
        }
    }
    let mut bytes = Vec::new();
    f.take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_large());
    }
    String::from_utf8(bytes).map_err(|e| {
        bad(format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ))
    })
}

/// Formats a float for CSV output: shortest round-trip representation.
pub fn fmt_f64(x: f64) -> String {
    crate::error::fmt_number(x)
}
