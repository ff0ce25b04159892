//! The command layer of the `milank` program: one module per command ([`app`]), the progress
//! bar of a terminal ([`progress`]) and the signal handler that removes a run's temporary
//! output ([`signals`]).
//!
//! Everything a run computes is in the `milank` library (`crates/milank`) and every figure
//! and report in `milank-report` (`crates/milank-report`); this crate adds only the words of
//! the command line (`--out`, `--body`), the terminal and the process. It is a library only
//! so that the integration tests under `tests/` can call the commands' parsers; programs
//! depend on `milank`.

#![warn(missing_docs)]

pub mod app;
pub mod progress;
pub mod signals;
