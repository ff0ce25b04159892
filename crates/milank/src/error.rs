//! Library errors: concrete, with the context a user needs to fix the input.
//!
//! Every variant's `Display` is written for the person running the program: it names the
//! file, the key (with the body) and the allowed range where that applies. No variant names
//! a command-line flag: the command layer (the `milank-cli` crate's `app` module) adds those
//! words. The process exit status of each kind is [`Error::exit_code`] (documented in
//! docs/commands.md).

use std::fmt;
use std::path::PathBuf;

/// Why an N-body run stopped early on purpose (its output up to then is kept).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum StopReason {
    /// Two planets came closer than `hill_factor` mutual Hill radii.
    CloseEncounter {
        /// First body.
        a: String,
        /// Second body.
        b: String,
        /// Their separation, au.
        separation_au: f64,
        /// The threshold in mutual Hill radii.
        hill_factor: f64,
        /// The threshold, au.
        threshold_au: f64,
    },
    /// A planet's orbit became unbound (e >= 1).
    Unbound {
        /// The body.
        body: String,
        /// "Jacobi" or "heliocentric".
        frame: &'static str,
        /// Its eccentricity.
        e: f64,
        /// Its distance, au.
        r_au: f64,
    },
    /// A planet under a tide came closer to the star than the sum of the radii given
    /// (`crate::nbody::tides`).
    TidalContact {
        /// The planet.
        body: String,
        /// Its distance from the star, au.
        separation_au: f64,
        /// The sum of the radii, au.
        contact_au: f64,
    },
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StopReason::CloseEncounter {
                a,
                b,
                separation_au,
                hill_factor,
                threshold_au,
            } => write!(
                f,
                "close encounter between {a} and {b}: separation {separation_au:.6e} au < \
                 {hill_factor} mutual Hill radii ({threshold_au:.6e} au)"
            ),
            StopReason::Unbound {
                body,
                frame,
                e,
                r_au,
            } => write!(
                f,
                "{body} is unbound: {frame} orbit has e = {e:.6} >= 1 (r = {r_au:.6e} au)"
            ),
            StopReason::TidalContact {
                body,
                separation_au,
                contact_au,
            } => write!(
                f,
                "{body} reached the star: separation {separation_au:.6e} au <= the sum of the \
                 radii {contact_au:.6e} au (the tidal model does not hold there)"
            ),
        }
    }
}

/// Errors of the milank library.
#[derive(Debug)]
#[non_exhaustive]
pub enum Error {
    /// A case file (or a file it names) could not be parsed as TOML / CSV.
    Parse {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A key in a case file is unknown, missing, of the wrong type, or out of range.
    Config {
        /// The case file.
        file: PathBuf,
        /// Dotted key path, e.g. `body "f".spin.obliquity_deg`.
        key: String,
        /// What is wrong, with the allowed range.
        message: String,
    },
    /// A value set in code (not from a file) is out of range; `key` is the case-file key
    /// it corresponds to. The case reader turns it into [`Error::Config`] with the file.
    Invalid {
        /// Dotted key path, e.g. `body "f".spin.rot_period_days`.
        key: String,
        /// What is wrong, with the allowed range.
        message: String,
    },
    /// A named body does not exist.
    NoSuchBody {
        /// The name asked for.
        name: String,
        /// The bodies there are, comma separated.
        known: String,
        /// The body was asked for as one with a spin.
        need_spin: bool,
    },
    /// A body has no spin where one is needed.
    NoSpin {
        /// The body.
        name: String,
    },
    /// An argument of an analysis is out of range (an empty grid, too few samples, ...).
    Argument(String),
    /// A physically invalid setup found after parsing (crossing orbits, unbound orbit, ...).
    Physics {
        /// Where (body, model).
        context: String,
        /// What.
        message: String,
    },
    /// The integrator could not continue (step size underflow, non-finite state, ...).
    Integration {
        /// Time of the failure, yr.
        t_yr: f64,
        /// What failed.
        message: String,
    },
    /// An N-body run stopped early (close encounter, ejection); output so far is kept.
    Stopped {
        /// Time of the stop, yr.
        t_yr: f64,
        /// Why.
        reason: StopReason,
    },
    /// Reading or writing a file failed.
    Io {
        /// The file.
        path: PathBuf,
        /// The system's error.
        source: std::io::Error,
    },
    /// A command-line argument is invalid (used by the command layer only).
    Usage(String),
    /// A comparison (`compare`) exceeded a tolerance of its case: `name` is the tolerance
    /// key(s) of `[compare]`, `message` the values and limits.
    Tolerance {
        /// The tolerance keys.
        name: String,
        /// Values and limits.
        message: String,
    },
    /// A computation was interrupted on request ([`crate::interrupt`]).
    Interrupted {
        /// The time reached, yr.
        t_yr: f64,
    },
    /// A run stopped early or failed after its partial output was written (`where_` says
    /// where); the exit status is that of `cause`.
    Partial {
        /// The stop or failure.
        cause: Box<Error>,
        /// Where the output up to then is.
        where_: String,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Parse { file, message } => {
                write!(f, "{}: cannot parse: {}", file.display(), message)
            }
            Error::Config { file, key, message } => {
                write!(f, "{}: {}: {}", file.display(), key, message)
            }
            Error::Invalid { key, message } => write!(f, "{key}: {message}"),
            Error::NoSuchBody {
                name,
                known,
                need_spin,
            } => {
                write!(f, "no such body \"{name}\" (bodies: {known})")?;
                if *need_spin {
                    write!(f, "; the body needs a [body.spin]")?;
                }
                Ok(())
            }
            Error::NoSpin { name } => write!(
                f,
                "body \"{name}\" has no [body.spin] (its radius, mass and C/MR^2 set the \
                 precession constant)"
            ),
            Error::Argument(m) => write!(f, "{m}"),
            Error::Physics { context, message } => write!(f, "{context}: {message}"),
            Error::Integration { t_yr, message } => {
                write!(f, "integration failed at t = {t_yr:.6e} yr: {message}")
            }
            Error::Stopped { t_yr, reason } => {
                write!(f, "run stopped at t = {t_yr:.6e} yr: {reason}")
            }
            Error::Io { path, source } => write!(f, "{}: {}", path.display(), source),
            Error::Usage(m) => write!(f, "{m}"),
            Error::Tolerance { name, message } => {
                write!(f, "comparison outside its tolerance ({name}): {message}")
            }
            Error::Partial { cause, where_ } => write!(f, "{cause}; {where_}"),
            Error::Interrupted { t_yr } => write!(f, "interrupted at t = {t_yr:.6e} yr"),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Io { source, .. } => Some(source),
            Error::Partial { cause, .. } => Some(cause.as_ref()),
            _ => None,
        }
    }
}

/// The kinds of error, each with its exit status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// Bad input: a case file, an argument, a value out of range (exit 2).
    BadInput,
    /// Physics or integration failure (exit 3).
    Failure,
    /// I/O failure (exit 4).
    Io,
    /// A run stopped early on purpose; partial output kept (exit 5).
    Stopped,
    /// A comparison outside its tolerances; report written (exit 6).
    Tolerance,
    /// Interrupted on request (exit 130, as for SIGINT).
    Interrupted,
}

impl ErrorKind {
    /// Process exit status (docs/commands.md, "Exit status, errors and warnings").
    pub fn exit_code(self) -> u8 {
        match self {
            ErrorKind::BadInput => 2,
            ErrorKind::Failure => 3,
            ErrorKind::Io => 4,
            ErrorKind::Stopped => 5,
            ErrorKind::Tolerance => 6,
            ErrorKind::Interrupted => 130,
        }
    }
}

impl Error {
    /// The kind of this error.
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::Parse { .. }
            | Error::Config { .. }
            | Error::Invalid { .. }
            | Error::NoSuchBody { .. }
            | Error::NoSpin { .. }
            | Error::Argument(_)
            | Error::Usage(_) => ErrorKind::BadInput,
            Error::Physics { .. } | Error::Integration { .. } => ErrorKind::Failure,
            Error::Io { .. } => ErrorKind::Io,
            Error::Stopped { .. } => ErrorKind::Stopped,
            Error::Tolerance { .. } => ErrorKind::Tolerance,
            Error::Partial { cause, .. } => cause.kind(),
            Error::Interrupted { .. } => ErrorKind::Interrupted,
        }
    }

    /// Process exit status for this error (documented in docs/commands.md):
    /// 2 bad input (case file, arguments), 3 physics or integration failure,
    /// 4 I/O failure, 5 a run stopped early (its partial output is kept), 6 a comparison
    /// outside its tolerance (its report is written).
    pub fn exit_code(&self) -> i32 {
        self.kind().exit_code() as i32
    }

    /// An [`Error::Invalid`] (a value set in code) as an [`Error::Config`] of `file`; other
    /// errors unchanged.
    pub fn in_file(self, file: &std::path::Path) -> Error {
        match self {
            Error::Invalid { key, message } => Error::Config {
                file: file.to_path_buf(),
                key,
                message,
            },
            other => other,
        }
    }

    /// The time of a stop or an integration failure, yr.
    pub fn time_yr(&self) -> Option<f64> {
        match self {
            Error::Stopped { t_yr, .. } | Error::Integration { t_yr, .. } => Some(*t_yr),
            Error::Partial { cause, .. } => cause.time_yr(),
            _ => None,
        }
    }

    /// The reason of a stop or failure without its time (as `summary.json` records it).
    pub fn reason_text(&self) -> String {
        match self {
            Error::Stopped { reason, .. } => reason.to_string(),
            Error::Integration { message, .. } => message.clone(),
            other => other.to_string(),
        }
    }
}

/// Result alias of the library.
pub type Result<T> = std::result::Result<T, Error>;

/// A number as milank writes it, in CSV files and in messages: the shortest decimal that
/// reads back to the same `f64`, with an exponent outside [1e-4, 1e15) (so `1e300` is not
/// printed as 301 digits), and `0` for negative zero.
pub fn fmt_number(x: f64) -> String {
    let mut s = String::with_capacity(24);
    push_number(&mut s, x);
    s
}

/// Appends [`fmt_number`]`(x)` to `out` (no allocation of its own: the CSV writers format
/// millions of numbers into one line buffer).
pub fn push_number(out: &mut String, x: f64) {
    use std::fmt::Write;
    if x == 0.0 {
        out.push('0');
        return;
    }
    // Rust's Display for f64 is the shortest representation that round-trips. Writing
    // into a String cannot fail.
    let _ = if (1e-4..1e15).contains(&x.abs()) {
        write!(out, "{x}")
    } else {
        write!(out, "{x:e}")
    };
}
