//! Input and output files: run directories written atomically ([`OutputDir`]), the number
//! format of every CSV ([`fmt_f64`]), a run's tables and summary ([`run_output`]), a map's
//! files ([`map_output`]), reading a run's tables back ([`run_table`]), peers files
//! ([`peers`]) and provenance ([`provenance`]).
//!
//! A run writes into a temporary sibling directory and renames it onto `DIR` only when
//! every file is complete, so an interrupted or failed run never leaves a half-written `DIR`.
//! A run that stops early on purpose (an N-body close encounter) commits what it has with
//! `"complete": false` in `summary.json`.

pub mod map_output;
pub mod peers;
pub mod provenance;
pub mod run_output;
pub mod run_table;

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

fn io_err(path: &Path, e: std::io::Error) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source: e,
    }
}

/// A directory being written; renamed onto its final name by [`OutputDir::commit`].
#[derive(Debug)]
pub struct OutputDir {
    final_path: PathBuf,
    tmp_path: PathBuf,
    committed: bool,
}

impl OutputDir {
    /// Starts writing `dir` (created or replaced on commit).
    pub fn create(dir: &Path) -> Result<OutputDir> {
        let name = dir
            .file_name()
            .ok_or_else(|| {
                Error::Argument(format!(
                    "output directory {}: not a directory name",
                    dir.display()
                ))
            })?
            .to_string_lossy()
            .to_string();
        let parent = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if !parent.is_dir() {
            fs::create_dir_all(&parent).map_err(|e| io_err(&parent, e))?;
        }
        if dir.exists() && !dir.is_dir() {
            return Err(Error::Argument(format!(
                "output directory {}: exists and is not a directory",
                dir.display()
            )));
        }
        let tmp_path = parent.join(format!(".{name}.tmp-{}", std::process::id()));
        if tmp_path.exists() {
            fs::remove_dir_all(&tmp_path).map_err(|e| io_err(&tmp_path, e))?;
        }
        fs::create_dir(&tmp_path).map_err(|e| io_err(&tmp_path, e))?;
        Ok(OutputDir {
            final_path: dir.to_path_buf(),
            tmp_path,
            committed: false,
        })
    }

    /// Path of a file inside the directory being written.
    pub fn file(&self, name: &str) -> PathBuf {
        self.tmp_path.join(name)
    }

    /// Writes a whole file.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<()> {
        let p = self.file(name);
        let mut f = fs::File::create(&p).map_err(|e| io_err(&p, e))?;
        f.write_all(bytes).map_err(|e| io_err(&p, e))?;
        f.sync_all().map_err(|e| io_err(&p, e))
    }

    /// Moves the finished directory onto its final name (replacing an older one).
    pub fn commit(mut self) -> Result<PathBuf> {
        if self.final_path.exists() {
            let old = self.final_path.with_file_name(format!(
                ".{}.old-{}",
                self.final_path.file_name().unwrap().to_string_lossy(),
                std::process::id()
            ));
            fs::rename(&self.final_path, &old).map_err(|e| io_err(&self.final_path, e))?;
            fs::rename(&self.tmp_path, &self.final_path)
                .map_err(|e| io_err(&self.final_path, e))?;
            fs::remove_dir_all(&old).map_err(|e| io_err(&old, e))?;
        } else {
            fs::rename(&self.tmp_path, &self.final_path)
                .map_err(|e| io_err(&self.final_path, e))?;
        }
        self.committed = true;
        Ok(self.final_path.clone())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.tmp_path);
        }
    }
}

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
