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

/// Where [`push_number`] writes a number without an exponent (by magnitude).
const POSITIONAL: std::ops::Range<f64> = 1e-4..1e15;

/// Appends [`fmt_number`]`(x)` to `out` (no allocation of its own: the CSV writers format
/// millions of numbers into one line buffer).
///
/// The digits are the shortest that read back to `x`, the closest to `x` among those (Ryu,
/// Adams 2018, PLDI, doi:10.1145/3192366.3192369, from the `ryu` crate), laid out as Rust's
/// `Display` (`{x}`) inside [1e-4, 1e15) and as its `LowerExp` (`{x:e}`) outside: the same
/// characters as `std`'s own formatting (which finds the same shortest closest digits by Grisu
/// with a Dragon4 fallback, but breaks exact ties upwards where Ryu takes the even digit:
/// `round_ties_up`), 29 vs 70 ns a number on the AMD EPYC (Zen 5) of `docs/performance.md`.
/// Test `numbers_are_laid_out_as_std_formats_them` compares the two on 10^6 random bit
/// patterns, 3 10^5 numbers where ties happen, and the edge cases.
pub fn push_number(out: &mut String, x: f64) {
    if x == 0.0 {
        out.push('0');
        return;
    }
    if !x.is_finite() {
        out.push_str(if x.is_nan() {
            "NaN"
        } else if x > 0.0 {
            "inf"
        } else {
            "-inf"
        });
        return;
    }
    let a = x.abs();
    let mut buf = ryu::Buffer::new();
    let ryu = buf.format_finite(x);
    // Ryu's own layout is `std`'s apart from a trailing ".0" on whole numbers: positional in
    // [1e-5, 1e16), `d.ddde-X` outside.
    if !may_tie(a) {
        if POSITIONAL.contains(&a) {
            out.push_str(ryu.strip_suffix(".0").unwrap_or(ryu));
            return;
        }
        if !(1e-5..1e16).contains(&a) {
            out.push_str(ryu);
            return;
        }
    }
    let (digits, exp10) = shortest_digits(ryu.trim_start_matches('-'));
    let (digits, exp10) = round_ties_up(a, digits, exp10);
    if x < 0.0 {
        out.push('-');
    }
    if POSITIONAL.contains(&a) {
        push_positional(out, digits, exp10);
    } else {
        push_scientific(out, digits, exp10);
    }
}

/// `x = m 2^-k` with `m` odd and `0 < k <= 25`: only then can two shortest candidates tie
/// (see [`round_ties_up`]).
fn may_tie(x: f64) -> bool {
    odd_mantissa_and_power(x).1.is_some()
}

/// `(m, k)` with `x = m 2^-k`, `m` odd, when `0 < k <= 25` (else `k` is `None`).
fn odd_mantissa_and_power(x: f64) -> (u64, Option<u32>) {
    let bits = x.to_bits();
    let (biased, frac) = ((bits >> 52) as i32 & 0x7ff, bits & ((1u64 << 52) - 1));
    let (mut m, mut exp2) = if biased == 0 {
        (frac, -1074)
    } else {
        (frac | (1u64 << 52), biased - 1075)
    };
    if m == 0 {
        return (0, None);
    }
    let tz = m.trailing_zeros();
    m >>= tz;
    exp2 += tz as i32;
    (m, (-25..0).contains(&exp2).then_some((-exp2) as u32))
}

/// The shortest digits of a positive finite number as Ryu writes it (`"1.0"`, `"0.001"`,
/// `"1.5e-7"`, `"1e16"`): `(d, e)` with the value `0.d * 10^e`, `d` an ASCII digit string
/// without leading or trailing zeros, at most 17 digits.
fn shortest_digits(ryu: &str) -> (DigitString, i32) {
    let (mantissa, exp) = match ryu.split_once('e') {
        Some((m, e)) => (m, e.parse::<i32>().unwrap_or(0)),
        None => (ryu, 0),
    };
    let (int_part, frac_part) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let mut d = DigitString::default();
    let mut point = int_part.len() as i32 + exp;
    for b in int_part.bytes().chain(frac_part.bytes()) {
        if d.len == 0 && b == b'0' {
            point -= 1;
        } else {
            d.push(b);
        }
    }
    while d.len > 1 && d.bytes[d.len - 1] == b'0' {
        d.len -= 1;
    }
    (d, point)
}

/// Ryu breaks an exact tie between two shortest candidates to the even one, `std` upwards
/// (e.g. 258707053516051.625 -> `...51.62` vs `...51.63`; both read back to `x`): returns the
/// digits `std` writes. A tie needs the exact decimal of `x` to have one digit more than the
/// candidates, ending in 5: `x = m 2^-k` (m odd) is `m 5^k / 10^k`, whose digits are those of
/// the integer `N = m 5^k`, at most 18 only when `k <= 25`.
fn round_ties_up(x: f64, d: DigitString, e: i32) -> (DigitString, i32) {
    let (m, Some(k)) = odd_mantissa_and_power(x) else {
        return (d, e);
    };
    let n = u128::from(m) * 5u128.pow(k);
    let n_digits = n.ilog10() as usize + 1;
    let shortest: u128 = d.as_str().parse().unwrap_or(0);
    if n_digits != d.len + 1 || shortest != n / 10 {
        return (d, e);
    }
    let up = (n / 10 + 1).to_string();
    let mut out = DigitString::default();
    up.bytes().for_each(|b| out.push(b));
    let grown = up.len() as i32 - d.len as i32;
    while out.len > 1 && out.bytes[out.len - 1] == b'0' {
        out.len -= 1;
    }
    (out, e + grown)
}

/// Up to 17 significant digits (an `f64`'s shortest form has at most 17), ASCII.
#[derive(Default, Clone, Copy)]
struct DigitString {
    bytes: [u8; 24],
    len: usize,
}

impl DigitString {
    fn push(&mut self, b: u8) {
        if self.len < self.bytes.len() {
            self.bytes[self.len] = b;
            self.len += 1;
        }
    }

    fn as_str(&self) -> &str {
        // Only ASCII digits are pushed.
        std::str::from_utf8(&self.bytes[..self.len]).unwrap_or("")
    }
}

/// `0.d * 10^e` as `Display` writes an `f64`: no exponent, no trailing `.0`.
fn push_positional(out: &mut String, d: DigitString, e: i32) {
    let digits = d.as_str();
    let n = digits.len() as i32;
    if e <= 0 {
        out.push_str("0.");
        (0..-e).for_each(|_| out.push('0'));
        out.push_str(digits);
    } else if e < n {
        out.push_str(&digits[..e as usize]);
        out.push('.');
        out.push_str(&digits[e as usize..]);
    } else {
        out.push_str(digits);
        (0..e - n).for_each(|_| out.push('0'));
    }
}

/// `0.d * 10^e` as `LowerExp` writes an `f64`: `d1[.d2...]e<e-1>`.
fn push_scientific(out: &mut String, d: DigitString, e: i32) {
    let digits = d.as_str();
    out.push_str(&digits[..1]);
    if digits.len() > 1 {
        out.push('.');
        out.push_str(&digits[1..]);
    }
    out.push('e');
    let exp = e - 1;
    if exp < 0 {
        out.push('-');
    }
    let mut mag = exp.unsigned_abs();
    let mut rev = [0u8; 10];
    let mut len = 0;
    loop {
        rev[len] = b'0' + (mag % 10) as u8;
        len += 1;
        mag /= 10;
        if mag == 0 {
            break;
        }
    }
    rev[..len].iter().rev().for_each(|&b| out.push(b as char));
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The layout `push_number` promises, written with `std`'s formatting (the oracle).
    fn std_layout(x: f64) -> String {
        if x == 0.0 {
            "0".into()
        } else if (1e-4..1e15).contains(&x.abs()) {
            format!("{x}")
        } else {
            format!("{x:e}")
        }
    }

    /// Numbers with few fractional bits drawn by the test (3 10^7 passed once, 11 s).
    const NEAR_TIES: usize = 300_000;

    /// Ryu's digits laid out by `push_number` are the characters `std` writes (Display inside
    /// [1e-4, 1e15), LowerExp outside): on 10^6 random bit patterns (every exponent and
    /// mantissa; 2 10^7 passed once), 10^5 random numbers of the magnitudes the CSV files
    /// hold, the numbers where ties happen, and the edges.
    #[test]
    fn numbers_are_laid_out_as_std_formats_them() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5eed_2024);
        let check = |x: f64| assert_eq!(fmt_number(x), std_layout(x), "bits {:#x}", x.to_bits());
        for _ in 0..1_000_000 {
            check(f64::from_bits(rng.gen::<u64>()));
        }
        for _ in 0..100_000 {
            let mag = 10f64.powf(rng.gen_range(-8.0..8.0));
            check(if rng.gen::<bool>() { mag } else { -mag });
        }
        // Where ties between two shortest candidates happen: m 2^-k with few fractional bits
        // (see `round_ties_up`), 53-bit and shorter m.
        for _ in 0..NEAR_TIES {
            let m = rng.gen::<u64>() >> rng.gen_range(11..40);
            check(m as f64 * 2f64.powi(-rng.gen_range(1..=30)));
        }
        let edges = [
            1e-4,
            1e-4 - 1e-20,
            1e15,
            1e15 - 0.125,
            9.999_999_999_999_999e14,
            1.0,
            -1.0,
            0.1,
            0.5,
            100.0,
            123_456.0,
            1e-5,
            1e16,
            1e22,
            1e23,
            5e-324,
            -5e-324,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            2f64.powi(53),
            0.3,
            2.0 / 3.0,
            1e-300,
            1e300,
            -0.0,
            0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        edges.iter().for_each(|&x| check(x));
    }
}
