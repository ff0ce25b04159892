//! Reading a `run` output table back (`DIR/<body>.csv`), by column name.

use std::path::Path;

use crate::error::{Error, Result};

/// One body's output table of a `run` directory, as columns by name.
pub struct RunTable {
    /// Column names.
    pub header: Vec<String>,
    /// Rows of numbers.
    pub rows: Vec<Vec<f64>>,
}

impl RunTable {
    /// Reads `DIR/<body>.csv` (at most [`super::MAX_TABLE_BYTES`]).
    pub fn read(dir: &Path, body: &str) -> Result<RunTable> {
        let path = dir.join(format!("{body}.csv"));
        let text = super::read_text(&path, "run table", super::MAX_TABLE_BYTES)?;
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .unwrap_or("")
            .split(',')
            .map(|s| s.to_string())
            .collect();
        let mut rows = Vec::new();
        for (i, l) in lines.enumerate() {
            let r: std::result::Result<Vec<f64>, _> = l.split(',').map(|x| x.parse()).collect();
            let r = r.map_err(|_| Error::Parse {
                file: path.clone(),
                message: format!("line {}: not a row of numbers", i + 2),
            })?;
            if r.len() != header.len() {
                return Err(Error::Parse {
                    file: path.clone(),
                    message: format!(
                        "line {}: {} fields where the header has {} (a truncated file?)",
                        i + 2,
                        r.len(),
                        header.len()
                    ),
                });
            }
            rows.push(r);
        }
        Ok(RunTable { header, rows })
    }

    /// The column names.
    pub fn columns(&self) -> impl Iterator<Item = &str> {
        self.header.iter().map(String::as_str)
    }

    /// A column by name.
    pub fn col(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.header.iter().position(|h| h == name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }
}
