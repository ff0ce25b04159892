//! The comparison harness: one case under the three orbit models (LL2, RD4, N-body), the
//! same initial conditions and the same obliquity solver, compared mode by mode.
//!
//! # What is compared
//!
//! - **Secular frequencies.** For every Laplace-Lagrange mode (g_i of the eccentricities,
//!   s_i of the inclinations; mode i is the eigenvector dominated by body i, see
//!   [`crate::orbit::ll2`]) the RD4 and N-body values are measured by frequency analysis
//!   (NAFF, [`crate::analysis::spectrum::frequency_analysis`]) of body i's `k + i h`
//!   (= e exp(i varpi)) and `q + i p` (= sin(i/2) exp(i Omega)), the series of the body that
//!   dominates the mode, so its line is among the strongest there.
//! - **Obliquity.** For every body with a spin: obliquity min, max and amplitude (max - min)
//!   per model; the RMS and max difference of the LL2 and RD4 obliquity against N-body over
//!   the common output times; and the phase drift, against N-body, of the dominant frequency
//!   of the obliquity variables `zeta + i xi` (= sin(eps) exp(i psi)) and of the dominant
//!   inclination frequency (`q + i p`): the frequency difference (arcsec/yr) and the phase it
//!   accumulates over the run, `diff * |years| / 3600` degrees. This is the drift between the
//!   secular and N-body solutions that the seed paper shows for TSYS (Deitrick et al. 2018,
//!   Fig. 2 and Sect. 3: "the largest source of error ... comes from a slight offset in the
//!   frequencies").
//!
//! # How a line is matched to a mode
//!
//! NAFF returns the [`N_LINES`] strongest lines of the series. With `T` the span of the run
//! and `res = 2 pi / T` the frequency resolution (1 296 000 / T arcsec/yr), a mode with LL2
//! frequency `f` is **identified** by the line nearest `f` within the window
//! `|w - f| <= 3 res + 0.2 |f|`, capped at half the distance to the nearest other LL2 mode of
//! the same kind (so a line is never taken from a neighbouring mode), among the lines in the
//! window with at least half the largest in-window amplitude (the window holds one mode; a
//! weaker line there is a combination tone, or a side-lobe or split of the true line when
//! the run spans few periods, and must not be preferred to it). The 3 resolutions cover the
//! NAFF uncertainty of a short run plus the leakage of neighbouring lines; the 20% covers the
//! physical secular-vs-N-body offsets (2-12% for Kepler-62 at nominal e and i, the seed
//! paper's Tables 3 and 4) with margin. A mode is reported **not identifiable**, with the
//! reason, and never forced, when:
//! - it is the zero-frequency mode of the inclinations (the invariable plane itself: its
//!   amplitude vanishes in the invariable-plane frame the models run in),
//! - the run is too short to resolve it: fewer than [`MIN_CYCLES`] = 2 periods (`|f| T`),
//! - another mode of the same kind lies within 2 resolutions (the run cannot separate them),
//! - no line lies in the window.
//!
//! The *dominant* frequency of a series (for the obliquity drift) is NAFF's first line alone
//! (the refined peak of the windowed spectrum): a many-line least-squares fit of a short
//! series can give two close lines large, opposite amplitudes. A secular model's line is
//! matched to N-body's dominant one by the same window (no neighbouring modes), first its
//! own dominant line, else the nearest of its [`N_LINES`] lines.
//!
//! Relative differences are `(model - ll2) / |ll2|`; RD4 is also compared with N-body,
//! `(rd4 - nbody) / |nbody|`.
//!
//! # Tolerances (`[compare]` in the case file, [`Tolerances`])
//!
//! - `frequency_rel_tol` (default 0.05): for every identified mode, |RD4 - LL2|/|LL2|,
//!   |N-body - LL2|/|LL2| and |RD4 - N-body|/|N-body| must not exceed it.
//! - `obliquity_amplitude_rel_tol` (default 0.5): |amplitude(model) - amplitude(N-body)|
//!   for LL2 and RD4 must not exceed this fraction of N-body's amplitude, or N-body's own
//!   amplitude resolution if that is larger ([`amplitude_resolution_deg`]: the noise the
//!   filtered N-body obliquity carries from sample to sample, and what the output cadence
//!   can miss of an extreme). The limit follows the size of the swing: 0.5 deg for a 1-deg
//!   swing, 10 deg for a 20-deg one, and no flat number passes a wrong model at small
//!   amplitudes.
//! - `obliquity_amplitude_tol_deg` (default none): an absolute limit in degrees as well, for
//!   a case file that states why.
//! - The dominant obliquity frequency of LL2 and RD4 is held to `frequency_rel_tol` against
//!   N-body's, |model - N-body|/|N-body|, when N-body's line is resolved (a wrong precession
//!   constant fails it at any span; the drift below is absolute and loosens with the span).
//! - `max_drift_deg` (default 360): the accumulated phase drift of the dominant obliquity
//!   frequency, LL2 and RD4 against N-body (when the run resolves that frequency; a secular
//!   model whose spectrum has no line near N-body's dominant one fails this check).
//! - `[compare.ll2]`, `[compare.rd4]`: that model's own `obliquity_amplitude_tol_deg` and
//!   `max_drift_deg` (each optional), for a model whose known limits the case file explains
//!   (e.g. LL2's few-% frequency error moving a spin-orbit resonance).
//!
//! [`Comparison::failures`] lists every exceeded tolerance; [`tolerance_error`] turns them
//! into one [`Error::Tolerance`] (exit status 6) after the report is written.
//!
//! # Peers
//!
//! Reference frequencies of another code ([`Peers`], read from
//! `data/peers/rebound_<case-stem>_freqs.json` by [`crate::io::peers`]) are shown beside
//! milank's in a `rebound_arcsec_yr` column. Format:
//! `{"values": {"g4": 57.26, "s5": -22.88, ...}, "source": "..."}`, keys in **milank's mode
//! numbering** (mode i dominated by body i; docs/commands.md, `milank compare`).

pub mod tolerances;

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use rustfft::num_complex::Complex64;

use crate::analysis::spectrum::{frequency_analysis, Peak};
use crate::constants::{ARCSEC_PER_RAD, DEG_PER_RAD};
use crate::error::{Error, Result};
use crate::orbit::ll2::LaplaceLagrange;
use crate::simulate::{self, Model, OrbitRow, RunResult, RunSettings};
use crate::spin::SpinSample;
use crate::system::System;
use crate::warning::Warning;

pub use tolerances::{ModelTolerances, Tolerances};

/// Reference frequencies of another code (arcsec/yr) keyed by milank's mode labels ("g4",
/// "s5"), and the file they came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Peers {
    /// Values by mode label.
    pub values: BTreeMap<String, f64>,
    /// The file read.
    pub file: PathBuf,
}

/// One cycle in arcsec (re-exported from [`crate::constants`]).
pub use crate::constants::ARCSEC_PER_CYCLE;
/// The models compared, in report order.
pub const MODELS: [Model; 3] = Model::ALL;
/// Lines extracted by NAFF from each series.
pub const N_LINES: usize = 12;
/// Fewest periods a run must span for a frequency to count as resolved.
pub const MIN_CYCLES: f64 = 2.0;
/// Matching window: frequency resolutions ...
pub const WINDOW_RESOLUTIONS: f64 = 3.0;
/// ... plus this fraction of |f|.
pub const WINDOW_REL: f64 = 0.2;
/// Smallest amplitude limit (deg): below N-body's measured resolution when that is smaller
/// still (rounding of the spin solver's 1e-10 tolerance over a run is ~1e-8 deg).
pub const MIN_AMPLITUDE_DEG: f64 = 1e-6;

/// The resolution (deg) of an amplitude `max - min` measured on the obliquity samples
/// `obl_deg` taken every `out_dt_yr`, whose dominant line has period `period_yr` (if
/// resolved): the sample-to-sample noise, `sigma` from the median absolute second
/// difference (a white noise of rms `sigma` gives second differences of rms `sqrt(6) sigma`;
/// a smooth swing of period P contributes `A (2 pi dt / P)^2`, negligible at the cadences
/// used), moves each extreme by up to `3 sigma`; and a cadence `dt` can miss the top of a
/// sinusoid of half-amplitude `A/2` by `A/2 (1 - cos(pi dt / P))` at each end, so a
/// measured swing `m` misses at most `m (1 / cos(pi dt / P) - 1)` (all of it once
/// `dt > P / 3`). Never below
/// [`MIN_AMPLITUDE_DEG`].
pub fn amplitude_resolution_deg(obl_deg: &[f64], out_dt_yr: f64, period_yr: Option<f64>) -> f64 {
    let mut d2: Vec<f64> = obl_deg
        .windows(3)
        .map(|w| (w[0] - 2.0 * w[1] + w[2]).abs())
        .collect();
    let noise = if d2.is_empty() {
        0.0
    } else {
        let mid = d2.len() / 2;
        let (_, median, _) = d2.select_nth_unstable_by(mid, f64::total_cmp);
        // MAD of a normal variate to its rms: 1.4826.
        let sigma = 1.4826 * *median / 6f64.sqrt();
        6.0 * sigma
    };
    let (lo, hi) = minmax(obl_deg);
    // The nearest sample to a crest is at most dt/2 from it: a measured swing `m` of a
    // sinusoid is at least `A cos(pi dt / P)`, so it misses at most `m (1/c - 1)`; a cadence
    // of half a period or more does not resolve the swing (the whole of it is uncertain).
    let cadence = match period_yr {
        Some(p) if p.is_finite() && p > 0.0 => {
            let c = (std::f64::consts::PI * out_dt_yr / p).cos();
            if c > 0.5 {
                (hi - lo) * (1.0 / c - 1.0)
            } else {
                hi - lo
            }
        }
        _ => 0.0,
    };
    (noise + cadence).max(MIN_AMPLITUDE_DEG)
}
/// Lines weaker than this fraction of the strongest line in the window are not matched.
pub const AMPLITUDE_FLOOR: f64 = 0.5;

/// Eccentricity (g) or inclination (s) mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeKind {
    /// Eccentricity mode g_i (of `k + i h`).
    G,
    /// Inclination mode s_i (of `q + i p`).
    S,
}

impl ModeKind {
    /// "g" or "s".
    pub fn as_str(&self) -> &'static str {
        match self {
            ModeKind::G => "g",
            ModeKind::S => "s",
        }
    }
}

/// One row of `frequencies.csv`.
#[derive(Debug, Clone)]
pub struct ModeRow {
    /// g or s.
    pub kind: ModeKind,
    /// 1-based mode number (mode i is dominated by body i).
    pub mode: usize,
    /// The dominant body, whose series is analysed.
    pub body: String,
    /// The Laplace-Lagrange eigenfrequency, arcsec/yr.
    pub ll2_arcsec_yr: f64,
    /// RD4's line matched to it, arcsec/yr (None: not identifiable, see `note`).
    pub rd4_arcsec_yr: Option<f64>,
    /// N-body's line matched to it, arcsec/yr.
    pub nbody_arcsec_yr: Option<f64>,
    /// The peers file's value (REBOUND), arcsec/yr.
    pub rebound_arcsec_yr: Option<f64>,
    /// Why a value is missing (empty when both are found).
    pub note: String,
}

fn rel_diff(model: Option<f64>, reference: Option<f64>) -> Option<f64> {
    match (model, reference) {
        (Some(m), Some(r)) if r != 0.0 => Some((m - r) / r.abs()),
        _ => None,
    }
}

impl ModeRow {
    /// "g4", "s5".
    pub fn label(&self) -> String {
        format!("{}{}", self.kind.as_str(), self.mode)
    }
    /// (RD4 - LL2) / |LL2|.
    pub fn rd4_rel_diff(&self) -> Option<f64> {
        rel_diff(self.rd4_arcsec_yr, Some(self.ll2_arcsec_yr))
    }
    /// (N-body - LL2) / |LL2|.
    pub fn nbody_rel_diff(&self) -> Option<f64> {
        rel_diff(self.nbody_arcsec_yr, Some(self.ll2_arcsec_yr))
    }
    /// (RD4 - N-body) / |N-body|.
    pub fn rd4_vs_nbody_rel_diff(&self) -> Option<f64> {
        rel_diff(self.rd4_arcsec_yr, self.nbody_arcsec_yr)
    }
    /// (N-body - REBOUND) / |REBOUND|.
    pub fn nbody_vs_rebound_rel_diff(&self) -> Option<f64> {
        rel_diff(self.nbody_arcsec_yr, self.rebound_arcsec_yr)
    }
}

/// A dominant frequency of a model matched against N-body's.
#[derive(Debug, Clone, Default)]
pub struct Drift {
    /// The model's matched line, arcsec/yr.
    pub freq_arcsec_yr: Option<f64>,
    /// model - N-body, arcsec/yr.
    pub diff_arcsec_yr: Option<f64>,
    /// diff * |years| / 3600, deg.
    pub drift_deg: Option<f64>,
    /// Why it is missing.
    pub note: String,
}

/// One row of `obliquity.csv`: a spin body under one model.
#[derive(Debug, Clone)]
pub struct ObliquityRow {
    /// The spin body.
    pub body: String,
    /// The orbit model.
    pub model: Model,
    /// Smallest obliquity over the analysis window, deg.
    pub min_deg: f64,
    /// Largest obliquity, deg.
    pub max_deg: f64,
    /// `max - min`, deg.
    pub amplitude_deg: f64,
    /// The resolution of `amplitude_deg`, deg ([`amplitude_resolution_deg`], with the
    /// period of N-body's dominant obliquity line).
    pub amplitude_resolution_deg: f64,
    /// Against N-body (absent for the N-body row).
    pub rms_diff_deg: Option<f64>,
    /// Largest |difference| against N-body, deg.
    pub max_diff_deg: Option<f64>,
    /// Dominant frequency of zeta + i xi (for N-body: its own; else matched to N-body's).
    pub obliquity_freq: Drift,
    /// Dominant frequency of q + i p, likewise.
    pub inc_freq: Drift,
    /// Natural precession rate R(eps) at min and max over the run, arcsec/yr.
    pub precession_rate_min_arcsec_yr: f64,
    /// Largest R(eps), arcsec/yr.
    pub precession_rate_max_arcsec_yr: f64,
}

/// One tolerance check: made (a value against its limit) or not made (and why).
#[derive(Debug, Clone)]
pub struct Check {
    /// The `[compare]` key.
    pub tolerance: &'static str,
    /// What was measured, e.g. "g2: |N-body - LL2|/|LL2|".
    pub what: String,
    /// The measured value; `None`: the check could not be made (see `note`).
    pub value: Option<f64>,
    /// The tolerance.
    pub limit: f64,
    /// Why the check was not made (empty when it was).
    pub note: String,
}

/// The outcome of a [`Check`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CheckStatus {
    /// Made and within its limit.
    Passed,
    /// Made and outside its limit (a non-finite value fails).
    Failed,
    /// Not made: the quantity could not be measured (a run too short, a mode not
    /// identifiable); never counted as passed.
    NotChecked,
}

impl Check {
    fn made(tolerance: &'static str, what: String, value: f64, limit: f64) -> Check {
        Check {
            tolerance,
            what,
            value: Some(value),
            limit,
            note: String::new(),
        }
    }

    fn not_made(tolerance: &'static str, what: String, limit: f64, why: &str) -> Check {
        Check {
            tolerance,
            what,
            value: None,
            limit,
            note: why.to_string(),
        }
    }

    /// The outcome.
    pub fn status(&self) -> CheckStatus {
        match self.value {
            None => CheckStatus::NotChecked,
            Some(v) if v.is_finite() && v <= self.limit => CheckStatus::Passed,
            Some(_) => CheckStatus::Failed,
        }
    }

    /// Whether the check was made and passed.
    pub fn passed(&self) -> bool {
        self.status() == CheckStatus::Passed
    }
}

/// Everything `compare` measured.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// The case's name (set by the caller; empty for a system built in code).
    pub case_name: String,
    /// The case file (set by the caller).
    pub case_file: PathBuf,
    /// Body names, innermost first.
    pub bodies: Vec<String>,
    /// Length of the runs, yr.
    pub years: f64,
    /// Output cadence, yr.
    pub output_years: f64,
    /// The tolerances checked.
    pub tolerances: Tolerances,
    /// The three runs, in [`MODELS`] order.
    pub runs: Vec<RunResult>,
    /// One row per mode (g modes, then s modes).
    pub modes: Vec<ModeRow>,
    /// One row per spin body and model.
    pub obliquity: Vec<ObliquityRow>,
    /// Every tolerance check made.
    pub checks: Vec<Check>,
    /// The Laplace-Lagrange solution the modes are numbered by.
    pub ll: LaplaceLagrange,
    /// Output rows common to the three runs on the uniform grid (the analysis window).
    pub n_common: usize,
    /// The peers file used, if any.
    pub peers_file: Option<PathBuf>,
    /// Seconds spent on the analysis (and the figures, once rendered).
    pub analysis_time_s: f64,
    /// Span of the uniformly sampled analysis window, yr, and its resolution, arcsec/yr.
    pub span_yr: f64,
    /// The frequency resolution 2 pi / T, arcsec/yr.
    pub resolution_arcsec_yr: f64,
    /// Warnings of the comparison (peers file).
    pub warnings: Vec<Warning>,
}

impl Comparison {
    /// Checks that were made and failed.
    pub fn failures(&self) -> Vec<&Check> {
        self.checks
            .iter()
            .filter(|c| c.status() == CheckStatus::Failed)
            .collect()
    }

    /// (passed, failed, not checked) counts.
    pub fn counts(&self) -> (usize, usize, usize) {
        let n = |s: CheckStatus| self.checks.iter().filter(|c| c.status() == s).count();
        (
            n(CheckStatus::Passed),
            n(CheckStatus::Failed),
            n(CheckStatus::NotChecked),
        )
    }

    /// The run of model `m`.
    pub fn run(&self, m: Model) -> &RunResult {
        let i = MODELS.iter().position(|x| *x == m).unwrap_or(0);
        &self.runs[i]
    }
}

/// Runs `sys` under LL2, RD4 and N-body with `settings` (its model ignored; N-body on its own
/// thread, beside the two secular models) and compares them. `prior_warnings` (a case's
/// own) are put first in each run's warnings; `progress` hears the N-body run's fraction
/// done (the longest of the three).
pub fn compare_system(
    sys: &System,
    settings: &RunSettings,
    tolerances: Tolerances,
    peers: Option<&Peers>,
    prior_warnings: &[Warning],
    progress: &mut (dyn FnMut(f64) + Send),
) -> Result<Comparison> {
    let run_model = |m: Model, progress: &mut dyn FnMut(f64)| {
        simulate::run_with_progress(sys, &settings.with_model(m), progress).map(|mut r| {
            let mut w = prior_warnings.to_vec();
            w.append(&mut r.warnings);
            r.warnings = w;
            r
        })
    };
    let (secular, nbody) = std::thread::scope(|s| {
        let h = s.spawn(|| run_model(Model::Nbody, progress));
        let sec = run_model(Model::Ll2, &mut |_| {})
            .and_then(|a| Ok((a, run_model(Model::Rd4, &mut |_| {})?)));
        let nb = h.join().unwrap_or_else(|_| {
            Err(Error::Physics {
                context: "compare".into(),
                message: "the N-body run panicked".into(),
            })
        });
        (sec, nb)
    });
    let (ll2, rd4) = secular?;
    let nbody = nbody?;
    let start = Instant::now();
    let ll = LaplaceLagrange::from_system(sys)?;
    let mut cmp = analyse(&ll, vec![ll2, rd4, nbody], tolerances, peers)?;
    cmp.analysis_time_s = start.elapsed().as_secs_f64();
    Ok(cmp)
}

/// The uniformly sampled prefix of a run's rows: (number of samples, dt in yr, sign of time).
fn uniform_len(times: &[f64], output_years: f64) -> usize {
    let dir = times.get(1).map(|t| t.signum()).unwrap_or(1.0);
    times
        .iter()
        .enumerate()
        .take_while(|(i, t)| {
            let want = dir * *i as f64 * output_years;
            (*t - want).abs() <= 1e-6 * output_years
        })
        .count()
}

/// NAFF lines of a series sampled at `dt` (signed: a negative-time run reverses frequencies);
/// frequencies in arcsec/yr with the sign of forward time.
fn lines(z: &[Complex64], dt_yr: f64, dir: f64) -> Vec<Peak> {
    lines_n(z, dt_yr, dir, N_LINES)
}

/// As [`lines`] with `n` lines. With `n = 1` the line is the refined peak of the windowed
/// spectrum, the robust choice for a *dominant* frequency: a many-line least-squares fit of
/// a short series can give two close lines large, opposite amplitudes.
fn lines_n(z: &[Complex64], dt_yr: f64, dir: f64, n: usize) -> Vec<Peak> {
    match frequency_analysis(z, dt_yr, n) {
        Ok(mut p) => {
            for x in &mut p {
                x.freq_arcsec_yr *= dir;
            }
            p
        }
        Err(_) => Vec::new(),
    }
}

/// Matches a line to `target` (arcsec/yr) as the module documentation says; `others` are the
/// other LL2 modes of the same kind. Err: why the mode is not identifiable.
pub fn identify(
    peaks: &[Peak],
    target: f64,
    span_yr: f64,
    others: &[f64],
) -> std::result::Result<Peak, String> {
    let res = ARCSEC_PER_CYCLE / span_yr;
    let cycles = target.abs() * span_yr / ARCSEC_PER_CYCLE;
    if cycles < MIN_CYCLES {
        return Err(format!(
            "run too short: it spans {cycles:.2} periods of this mode (|f| T), fewer than {MIN_CYCLES}"
        ));
    }
    let sep = others
        .iter()
        .map(|o| (o - target).abs())
        .fold(f64::INFINITY, f64::min);
    if sep < 2.0 * res {
        return Err(format!(
            "not separable: another mode lies {sep:.3} arcsec/yr away, within 2 frequency resolutions ({:.3} arcsec/yr) of this run",
            2.0 * res
        ));
    }
    let half = (WINDOW_RESOLUTIONS * res + WINDOW_REL * target.abs()).min(0.5 * sep);
    let cands: Vec<&Peak> = peaks
        .iter()
        .filter(|p| (p.freq_arcsec_yr - target).abs() <= half)
        .collect();
    let amax = cands.iter().map(|p| p.amplitude).fold(0.0, f64::max);
    cands
        .into_iter()
        .filter(|p| p.amplitude >= AMPLITUDE_FLOOR * amax && amax > 0.0)
        .min_by(|a, b| {
            (a.freq_arcsec_yr - target)
                .abs()
                .total_cmp(&(b.freq_arcsec_yr - target).abs())
        })
        .copied()
        .ok_or_else(|| {
            let nearest = peaks
                .iter()
                .filter(|p| p.amplitude > 0.0)
                .min_by(|a, b| {
                    (a.freq_arcsec_yr - target)
                        .abs()
                        .total_cmp(&(b.freq_arcsec_yr - target).abs())
                })
                .map(|p| format!(" (nearest line: {:.3} arcsec/yr)", p.freq_arcsec_yr))
                .unwrap_or_default();
            format!("no spectral line within +-{half:.3} arcsec/yr of the LL2 value{nearest}")
        })
}

fn kh(row: &OrbitRow) -> Complex64 {
    Complex64::new(row.hkpq[1], row.hkpq[0])
}
/// q + i p of an orbit row (seed paper Eqs. 3-4).
pub fn qp(row: &OrbitRow) -> Complex64 {
    Complex64::new(row.hkpq[3], row.hkpq[2])
}
/// zeta + i xi = sin(eps) exp(i psi) of a spin sample (seed paper Eqs. 19-20).
pub fn zeta_xi(s: &SpinSample) -> Complex64 {
    let se = s.obliquity_rad.sin();
    Complex64::new(se * s.psi_rad.cos(), se * s.psi_rad.sin())
}

/// How the three runs are sampled for the analysis: the common uniform rows and what
/// follows from them.
#[derive(Debug, Clone, Copy)]
struct Sampling {
    /// Rows common to the three runs (N-body may have stopped early).
    n: usize,
    /// Output cadence (yr).
    out_dt: f64,
    /// +1 forward, -1 backward in time.
    dir: f64,
    /// Span of the common rows (yr).
    span: f64,
    /// The run's length (yr, signed).
    years: f64,
}

/// The rows common to the three runs, refused below 16 (an N-body run that stopped early is
/// the outcome then: exit 5).
fn common_sampling(runs: &[RunResult]) -> Result<Sampling> {
    let out_dt = runs[0].settings.output_years;
    let years = runs[0].settings.years;
    let n = runs
        .iter()
        .map(|r| {
            let t: Vec<f64> = r.bodies[0].orbit.iter().map(|o| o.t_yr).collect();
            uniform_len(&t, out_dt)
        })
        .min()
        .unwrap_or(0);
    if n < 16 {
        if let Some(stop) = runs.iter().find_map(|r| r.stop.as_ref()) {
            return Err(Error::Partial {
                cause: Box::new(stop.to_error()),
                where_: format!(
                    "only {n} output rows are common to the three runs, too few to compare \
                     (at least 16)"
                ),
            });
        }
        return Err(Error::Argument(format!(
            "compare: only {n} uniformly spaced output rows are common to the three runs; \
             need at least 16 (lengthen the run or shorten its output cadence)"
        )));
    }
    Ok(Sampling {
        n,
        out_dt,
        dir: years.signum(),
        span: (n.max(1) - 1) as f64 * out_dt,
        years,
    })
}

/// The analysis of three finished runs (in [`MODELS`] order) of one system whose
/// Laplace-Lagrange solution is `ll`, against the tolerances `tol`, with the reference
/// values of another code `peers` shown beside milank's: the frequency rows, the obliquity
/// rows, then the checks.
pub fn analyse(
    ll: &LaplaceLagrange,
    runs: Vec<RunResult>,
    tol: Tolerances,
    peers: Option<&Peers>,
) -> Result<Comparison> {
    let bodies: Vec<String> = runs[0].bodies.iter().map(|b| b.name.clone()).collect();
    let smp = common_sampling(&runs)?;
    let mut warnings = Vec::new();
    let mut modes = Vec::new();
    for kind in [ModeKind::G, ModeKind::S] {
        modes.extend(frequency_rows(
            ll,
            kind,
            &runs,
            &bodies,
            smp,
            peers,
            &mut warnings,
        ));
    }
    let obliquity = obliquity_rows(&runs, &bodies, smp);
    check_tolerance_keys(&tol, &modes, bodies.len())?;
    let mut checks = frequency_checks(&modes, &tol);
    checks.extend(obliquity_checks(&obliquity, &tol, smp.span));
    Ok(Comparison {
        case_name: String::new(),
        case_file: PathBuf::new(),
        bodies,
        years: smp.years,
        output_years: smp.out_dt,
        tolerances: tol,
        runs,
        modes,
        obliquity,
        checks,
        ll: ll.clone(),
        n_common: smp.n,
        peers_file: peers.map(|p| p.file.clone()),
        analysis_time_s: 0.0,
        span_yr: smp.span,
        resolution_arcsec_yr: ARCSEC_PER_CYCLE / smp.span,
        warnings,
    })
}

/// One row per mode of `kind` (g or s): LL2's frequency, the line RD4 and N-body show
/// nearest it ([`identify`]), the peers' value, and why a model's line was not identified.
fn frequency_rows(
    ll: &LaplaceLagrange,
    kind: ModeKind,
    runs: &[RunResult],
    bodies: &[String],
    smp: Sampling,
    peers: Option<&Peers>,
    warnings: &mut Vec<Warning>,
) -> Vec<ModeRow> {
    let f_ll: Vec<f64> = match kind {
        ModeKind::G => &ll.ecc.freq_rad_yr,
        ModeKind::S => &ll.inc.freq_rad_yr,
    }
    .iter()
    .map(|w| w * ARCSEC_PER_RAD)
    .collect();
    let fmax = f_ll.iter().map(|f| f.abs()).fold(0.0, f64::max);
    let is_zero = |f: f64| kind == ModeKind::S && f.abs() <= 1e-8 * fmax.max(1e-300);
    let mut rows = Vec::new();
    for i in 0..bodies.len() {
        let target = f_ll[i];
        let label = format!("{}{}", kind.as_str(), i + 1);
        let mut row = ModeRow {
            kind,
            mode: i + 1,
            body: bodies[i].clone(),
            ll2_arcsec_yr: target,
            rd4_arcsec_yr: None,
            nbody_arcsec_yr: None,
            rebound_arcsec_yr: peers.and_then(|p| p.values.get(&label).copied()),
            note: String::new(),
        };
        if is_zero(target) {
            row.note = "zero-frequency mode of the inclinations (the invariable plane; no \
                        amplitude in the invariable-plane frame): not identifiable"
                .into();
            rows.push(row);
            continue;
        }
        let others: Vec<f64> = f_ll
            .iter()
            .enumerate()
            .filter(|&(k, &f)| k != i && !is_zero(f))
            .map(|(_, &f)| f)
            .collect();
        identify_in_models(&mut row, runs, i, smp, &others);
        if let Some(w) = peers_numbering_warning(&row, &f_ll, i) {
            warnings.push(w);
        }
        rows.push(row);
    }
    rows
}

/// Fills `row`'s RD4 and N-body frequencies from body `i`'s orbit in each run, or its note
/// with why they were not identified.
fn identify_in_models(
    row: &mut ModeRow,
    runs: &[RunResult],
    i: usize,
    smp: Sampling,
    others: &[f64],
) {
    let mut notes = Vec::new();
    for (mi, m) in [(1usize, Model::Rd4), (2, Model::Nbody)] {
        let orbit = &runs[mi].bodies[i].orbit[..smp.n];
        let z: Vec<Complex64> = orbit
            .iter()
            .map(|r| {
                if row.kind == ModeKind::G {
                    kh(r)
                } else {
                    qp(r)
                }
            })
            .collect();
        let found = identify(
            &lines(&z, smp.out_dt, smp.dir),
            row.ll2_arcsec_yr,
            smp.span,
            others,
        );
        match (found, m) {
            (Ok(p), Model::Rd4) => row.rd4_arcsec_yr = Some(p.freq_arcsec_yr),
            (Ok(p), _) => row.nbody_arcsec_yr = Some(p.freq_arcsec_yr),
            (Err(why), _) => notes.push((m, why)),
        }
    }
    row.note = if notes.len() == 2 && notes[0].1 == notes[1].1 {
        format!("not identifiable: {}", notes[0].1)
    } else {
        notes
            .iter()
            .map(|(m, w)| format!("{} not identifiable: {w}", m.label()))
            .collect::<Vec<_>>()
            .join("; ")
    };
}

/// A warning when the peers' value of mode `i` is nearer another LL2 mode of its kind than
/// its own: a numbering mix-up (a value far from its own mode alone can be physics: c's g2
/// near the 3:2 with d is 59% above LL2 in REBOUND and in milank's N-body run alike).
fn peers_numbering_warning(row: &ModeRow, f_ll: &[f64], i: usize) -> Option<Warning> {
    let r = row.rebound_arcsec_yr?;
    let target = f_ll[i];
    let nearer_other = f_ll
        .iter()
        .enumerate()
        .any(|(k, f)| k != i && (r - f).abs() < (r - target).abs());
    nearer_other.then(|| {
        Warning::Peers(format!(
            "peers: {} = {r} arcsec/yr is nearer another LL2 mode than its own \
             ({target:.4}): is the peers file in milank's mode numbering?",
            row.label()
        ))
    })
}

/// One row per spin body and model: the obliquity's range and amplitude, its difference
/// from N-body's, and the drift of the dominant obliquity and inclination lines against
/// N-body's.
fn obliquity_rows(runs: &[RunResult], bodies: &[String], smp: Sampling) -> Vec<ObliquityRow> {
    let mut rows = Vec::new();
    for j in 0..bodies.len() {
        let Some(nb_spin) = runs[2].bodies[j].spin.as_ref() else {
            continue;
        };
        let nb_spin = &nb_spin[..smp.n.min(nb_spin.len())];
        let inc_series = |m: usize| -> Vec<Complex64> {
            runs[m].bodies[j].orbit[..smp.n].iter().map(qp).collect()
        };
        let nb_obl = dominant(&lines_n(&obl_series(nb_spin), smp.out_dt, smp.dir, 1));
        let nb_inc = dominant(&lines_n(&inc_series(2), smp.out_dt, smp.dir, 1));
        for (mi, m) in MODELS.iter().enumerate() {
            let Some(sp) = runs[mi].bodies[j].spin.as_ref() else {
                continue;
            };
            let sp = &sp[..smp.n.min(sp.len())];
            let mut row = obliquity_range_row(&bodies[j], *m, sp);
            let obl_deg: Vec<f64> = sp.iter().map(|s| s.obliquity_rad * DEG_PER_RAD).collect();
            let period = nb_obl.map(|p| ARCSEC_PER_CYCLE / p.freq_arcsec_yr.abs());
            row.amplitude_resolution_deg = amplitude_resolution_deg(&obl_deg, smp.out_dt, period);
            if *m == Model::Nbody {
                row.obliquity_freq = own(nb_obl, smp.span);
                row.inc_freq = own(nb_inc, smp.span);
            } else {
                let d: Vec<f64> = sp
                    .iter()
                    .zip(nb_spin)
                    .map(|(a, b)| (a.obliquity_rad - b.obliquity_rad) * DEG_PER_RAD)
                    .collect();
                if !d.is_empty() {
                    row.rms_diff_deg =
                        Some((d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt());
                    row.max_diff_deg = Some(d.iter().map(|x| x.abs()).fold(0.0, f64::max));
                }
                let (zo, zi) = (obl_series(sp), inc_series(mi));
                let (dt, dir) = (smp.out_dt, smp.dir);
                let ol = [lines_n(&zo, dt, dir, 1), lines(&zo, dt, dir)];
                let il = [lines_n(&zi, dt, dir, 1), lines(&zi, dt, dir)];
                row.obliquity_freq = drift(&ol, nb_obl, smp.span, smp.years);
                row.inc_freq = drift(&il, nb_inc, smp.span, smp.years);
            }
            rows.push(row);
        }
    }
    rows
}

/// zeta + i xi of a spin series.
fn obl_series(sp: &[SpinSample]) -> Vec<Complex64> {
    sp.iter().map(zeta_xi).collect()
}

/// The row of one body and model with its obliquity and precession-rate ranges (the
/// differences and drifts still empty).
fn obliquity_range_row(body: &str, model: Model, sp: &[SpinSample]) -> ObliquityRow {
    let obl: Vec<f64> = sp.iter().map(|s| s.obliquity_rad * DEG_PER_RAD).collect();
    let (lo, hi) = minmax(&obl);
    let rate: Vec<f64> = sp
        .iter()
        .map(|s| s.precession_rate_rad_yr * ARCSEC_PER_RAD)
        .collect();
    let (rlo, rhi) = minmax(&rate);
    ObliquityRow {
        body: body.to_string(),
        model,
        min_deg: lo,
        max_deg: hi,
        amplitude_deg: hi - lo,
        amplitude_resolution_deg: MIN_AMPLITUDE_DEG,
        rms_diff_deg: None,
        max_diff_deg: None,
        obliquity_freq: Drift::default(),
        inc_freq: Drift::default(),
        precession_rate_min_arcsec_yr: rlo,
        precession_rate_max_arcsec_yr: rhi,
    }
}

/// The `[compare]` keys that name modes must name modes the case has.
fn check_tolerance_keys(tol: &Tolerances, modes: &[ModeRow], nb_bodies: usize) -> Result<()> {
    let has = |l: &str| modes.iter().any(|r| r.label() == l);
    for (label, _) in &tol.mode_frequency_rel_tol {
        if !has(label) {
            return Err(Error::Invalid {
                key: format!("compare.mode_frequency_rel_tol.{label}"),
                message: format!(
                    "no such mode: this case has modes g1..g{n} and s1..s{n}",
                    n = nb_bodies
                ),
            });
        }
    }
    for l in &tol.require_modes {
        if !has(l) {
            return Err(Error::Invalid {
                key: "compare.require_modes".into(),
                message: format!(
                    "no mode {l}: this case has modes g1..g{n} and s1..s{n}",
                    n = nb_bodies
                ),
            });
        }
    }
    Ok(())
}

/// The frequency checks of every mode: the three relative differences against the mode's
/// tolerance, and for a required mode that both models identified it.
fn frequency_checks(modes: &[ModeRow], tol: &Tolerances) -> Vec<Check> {
    let mut checks = Vec::new();
    for r in modes {
        let l = r.label();
        let (tol_name, limit) = match tol.mode_frequency_rel_tol.iter().find(|(k, _)| *k == l) {
            Some((_, x)) => ("mode_frequency_rel_tol", *x),
            None => ("frequency_rel_tol", tol.frequency_rel_tol),
        };
        for (what, v) in [
            ("|RD4 - LL2|/|LL2|", r.rd4_rel_diff()),
            ("|N-body - LL2|/|LL2|", r.nbody_rel_diff()),
            ("|RD4 - N-body|/|N-body|", r.rd4_vs_nbody_rel_diff()),
        ] {
            let what = format!("{l}: {what}");
            checks.push(match v {
                Some(v) => Check::made(tol_name, what, v.abs(), limit),
                None => Check::not_made(tol_name, what, limit, &r.note),
            });
        }
        if tol.require_modes.contains(&l) {
            let missing = [r.rd4_arcsec_yr, r.nbody_arcsec_yr]
                .iter()
                .filter(|x| x.is_none())
                .count();
            checks.push(Check::made(
                "require_modes",
                format!("{l}: models (RD4, N-body) that did not identify this required mode"),
                missing as f64,
                0.0,
            ));
        }
    }
    checks
}

/// The obliquity checks of each secular model against N-body: the amplitude (absolute and
/// relative) and the drift of the dominant obliquity line; a check that cannot be made
/// says why.
fn obliquity_checks(obliquity: &[ObliquityRow], tol: &Tolerances, span: f64) -> Vec<Check> {
    let mut checks = Vec::new();
    for nb in obliquity.iter().filter(|r| r.model == Model::Nbody) {
        for r in obliquity
            .iter()
            .filter(|r| r.body == nb.body && r.model != Model::Nbody)
        {
            checks.extend(amplitude_checks(r, nb, tol));
            checks.push(drift_check(r, nb, tol, span));
            checks.push(obliquity_frequency_check(r, nb, tol, span));
        }
    }
    checks
}

/// |amplitude - N-body's| against the relative tolerance of `r`'s model times N-body's
/// amplitude, floored at N-body's amplitude resolution; and against the absolute tolerance,
/// when the case sets one.
fn amplitude_checks(r: &ObliquityRow, nb: &ObliquityRow, tol: &Tolerances) -> Vec<Check> {
    let name = r.model.label();
    let diff = (r.amplitude_deg - nb.amplitude_deg).abs();
    let rel = tol.obliquity_amplitude_rel_tol_for(r.model);
    let mut checks = vec![Check::made(
        "obliquity_amplitude_rel_tol",
        format!(
            "{}: |obliquity amplitude {name} - N-body| (deg) against {rel} x N-body's \
             {:.4} deg (floor: its resolution, {:.2e} deg)",
            r.body, nb.amplitude_deg, nb.amplitude_resolution_deg
        ),
        diff,
        (rel * nb.amplitude_deg).max(nb.amplitude_resolution_deg),
    )];
    if let Some(limit) = tol.obliquity_amplitude_tol_for(r.model) {
        checks.push(Check::made(
            "obliquity_amplitude_tol_deg",
            format!("{}: |obliquity amplitude {name} - N-body| (deg)", r.body),
            diff,
            limit,
        ));
    }
    checks
}

/// The drift of `r`'s dominant obliquity line against N-body's, made when N-body's line is
/// resolved (at least [`MIN_CYCLES`] periods in the run).
fn drift_check(r: &ObliquityRow, nb: &ObliquityRow, tol: &Tolerances, span: f64) -> Check {
    let measurable = nb
        .obliquity_freq
        .freq_arcsec_yr
        .is_some_and(|f| f.abs() * span / ARCSEC_PER_CYCLE >= MIN_CYCLES);
    let what = format!(
        "{}: |drift of the dominant obliquity frequency, {} vs N-body| (deg)",
        r.body,
        r.model.label()
    );
    let limit = tol.max_drift_for(r.model);
    if measurable {
        // No matched line: the model lacks N-body's dominant obliquity line.
        Check::made(
            "max_drift_deg",
            what,
            r.obliquity_freq.drift_deg.map_or(f64::INFINITY, f64::abs),
            limit,
        )
    } else {
        Check::not_made(
            "max_drift_deg",
            what,
            limit,
            "N-body's dominant obliquity frequency is not resolved (fewer than 2 periods in \
             the run)",
        )
    }
}

/// |dominant obliquity frequency of `r` - N-body's| / |N-body's| against
/// `frequency_rel_tol`, made when N-body's line is resolved (as [`drift_check`]). The drift
/// limit is absolute (360 deg by default) and grows loose with the span; this check holds
/// the spin axis's precession to the same relative precision as the orbit's modes, so a
/// precession constant off by a few percent (a wrong J2 or C/MR^2) fails at any span.
fn obliquity_frequency_check(
    r: &ObliquityRow,
    nb: &ObliquityRow,
    tol: &Tolerances,
    span: f64,
) -> Check {
    let what = format!(
        "{}: |dominant obliquity frequency {} - N-body| / |N-body|",
        r.body,
        r.model.label()
    );
    let limit = tol.frequency_rel_tol;
    let nb_f = nb
        .obliquity_freq
        .freq_arcsec_yr
        .filter(|f| f.abs() * span / ARCSEC_PER_CYCLE >= MIN_CYCLES);
    match (nb_f, r.obliquity_freq.diff_arcsec_yr) {
        (Some(f), Some(d)) => Check::made("frequency_rel_tol", what, (d / f).abs(), limit),
        // No matched line: the model lacks N-body's dominant obliquity line.
        (Some(_), None) => Check::made("frequency_rel_tol", what, f64::INFINITY, limit),
        (None, _) => Check::not_made(
            "frequency_rel_tol",
            what,
            limit,
            "N-body's dominant obliquity frequency is not resolved (fewer than 2 periods in \
             the run)",
        ),
    }
}

pub(crate) fn minmax(x: &[f64]) -> (f64, f64) {
    x.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        })
}

fn dominant(p: &[Peak]) -> Option<Peak> {
    p.iter()
        .copied()
        .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
}

/// N-body's own dominant line; flagged when the run spans fewer than [`MIN_CYCLES`] of its
/// periods (the same caveat the matched secular lines carry).
fn own(p: Option<Peak>, span: f64) -> Drift {
    match p {
        Some(p) => Drift {
            freq_arcsec_yr: Some(p.freq_arcsec_yr),
            diff_arcsec_yr: Some(0.0),
            drift_deg: Some(0.0),
            note: if p.freq_arcsec_yr.abs() * span / ARCSEC_PER_CYCLE < MIN_CYCLES {
                format!(
                    "below the frequency resolution: the run spans {:.2} periods of this line, \
                     fewer than {MIN_CYCLES}",
                    p.freq_arcsec_yr.abs() * span / ARCSEC_PER_CYCLE
                )
            } else {
                String::new()
            },
        },
        None => Drift {
            note: "no spectral line".into(),
            ..Drift::default()
        },
    }
}

/// Matches a model's line to N-body's dominant line `nb`: the model's own dominant line
/// (`model_lines[0]`, one NAFF line) when it lies in the window, else the nearest of its
/// [`N_LINES`] lines (`model_lines[1]`) by [`identify`].
fn drift(model_lines: &[Vec<Peak>; 2], nb: Option<Peak>, span: f64, years: f64) -> Drift {
    let Some(nb) = nb else {
        return Drift {
            note: "N-body series has no spectral line".into(),
            ..Drift::default()
        };
    };
    let found = identify(&model_lines[0], nb.freq_arcsec_yr, span, &[])
        .or_else(|_| identify(&model_lines[1], nb.freq_arcsec_yr, span, &[]));
    match found {
        Ok(p) => {
            let d = p.freq_arcsec_yr - nb.freq_arcsec_yr;
            Drift {
                freq_arcsec_yr: Some(p.freq_arcsec_yr),
                diff_arcsec_yr: Some(d),
                drift_deg: Some(d * years.abs() / 3600.0),
                note: String::new(),
            }
        }
        Err(why) => Drift {
            note: why.replace("the LL2 value", "the N-body line"),
            ..Drift::default()
        },
    }
}

/// The error `compare` returns after writing the report when checks failed.
pub fn tolerance_error(cmp: &Comparison) -> Option<Error> {
    let f = cmp.failures();
    if f.is_empty() {
        return None;
    }
    let mut names: Vec<&str> = f.iter().map(|c| c.tolerance).collect();
    names.dedup();
    names.sort_unstable();
    names.dedup();
    let message = f
        .iter()
        .map(|c| {
            format!(
                "{} = {} > {} = {}",
                c.what,
                fmt_num(c.value.unwrap_or(f64::NAN)),
                c.tolerance,
                c.limit
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    Some(Error::Tolerance {
        name: names.join(", "),
        message,
    })
}

/// A number as the comparison's tables print it.
pub fn fmt_num(x: f64) -> String {
    if !x.is_finite() {
        return "inf (no matching line)".into();
    }
    let a = x.abs();
    if a != 0.0 && !(1e-3..1e6).contains(&a) {
        format!("{x:.4e}")
    } else {
        format!("{x:.4}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn peak(f: f64, a: f64) -> Peak {
        Peak {
            freq_arcsec_yr: f,
            amplitude: a,
            phase_rad: 0.0,
        }
    }

    /// The amplitude resolution against its two closed forms: a clean sinusoid sampled at
    /// its extremes has none (the floor); one sampled 1/8 period off its top misses
    /// `A/2 (1 - cos(pi dt/P))` at each end, which the bound covers; Gaussian noise of rms
    /// sigma (seeded) is estimated from the median second difference to within its sampling
    /// error (2000 samples: the median's relative error ~ 1.25 / sqrt(2000) = 3%, bound 10%).
    #[test]
    fn amplitude_resolution_follows_the_noise_and_the_cadence() {
        use rand::{Rng, SeedableRng};
        use std::f64::consts::{PI, TAU};
        // Box-Muller: a standard normal variate from two uniform ones.
        let normal = |rng: &mut rand_chacha::ChaCha8Rng| {
            let (u1, u2): (f64, f64) = (rng.gen::<f64>().max(1e-300), rng.gen());
            (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
        };
        let p = 100.0;
        // A clean swing of amplitude 2 sampled 100 times a period.
        let clean: Vec<f64> = (0..2000).map(|k| (TAU * k as f64 / 100.0).cos()).collect();
        let r = amplitude_resolution_deg(&clean, 1.0, Some(p));
        // The smooth swing's own second differences, at most (2 pi / 100)^2 = 3.9e-3, read
        // as noise: 6 x 1.4826 / sqrt(6) x that; the cadence term 2 (1 / cos(pi / 100) - 1)
        // = 9.9e-4. Under 1% of the amplitude of 2.
        let smooth_d2 = (TAU / 100.0f64).powi(2);
        let c = (PI / 100.0).cos();
        let bound = 6.0 * 1.4826 * smooth_d2 / 6f64.sqrt() + 2.0 * (1.0 / c - 1.0);
        assert!(r <= bound + 1e-12 && r < 0.02, "{r} vs {bound}");
        // Cadence: dt = P/4 with the samples 1/8 period off the crests.
        let off: Vec<f64> = (0..400)
            .map(|k| (TAU * (k as f64 + 0.5) / 4.0).cos())
            .collect();
        let (lo, hi) = minmax(&off);
        let missed = 2.0 - (hi - lo); // the true amplitude is 2
                                      // dt = P/4 > P/3? No: cos(pi/4) = 0.71 > 0.5, so the bound is m (1/c - 1), reached
                                      // here exactly (the samples as far from the crests as the cadence allows).
        let bound = amplitude_resolution_deg(&off, 1.0, Some(4.0));
        let c = (PI / 4.0).cos();
        assert!(
            (missed - (hi - lo) * (1.0 / c - 1.0)).abs() < 1e-12,
            "missed {missed}"
        );
        assert!(missed <= bound, "missed {missed}, bound {bound}");
        // Noise: sigma = 0.01 on a constant.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let noisy: Vec<f64> = (0..2000).map(|_| 0.01 * normal(&mut rng)).collect();
        let got = amplitude_resolution_deg(&noisy, 1.0, None) / 6.0;
        assert!((got / 0.01 - 1.0).abs() < 0.1, "sigma estimated {got}");
    }

    #[test]
    fn identify_takes_nearest_strong_line_in_window() {
        let span = 1.296e5; // resolution 10 arcsec/yr
        let p = [peak(100.0, 1.0), peak(108.0, 0.05), peak(300.0, 2.0)];
        // Nearest in-window line above the amplitude floor: 100, not the weak 108.
        let got = identify(&p, 107.0, span, &[300.0]).unwrap();
        assert_eq!(got.freq_arcsec_yr, 100.0);
        // Too short: 5 arcsec/yr over 1.296e5 yr is 0.5 periods.
        assert!(identify(&p, 5.0, span, &[])
            .unwrap_err()
            .contains("too short"));
        // Not separable from a mode 15 arcsec/yr away (2 resolutions = 20).
        assert!(identify(&p, 100.0, span, &[115.0])
            .unwrap_err()
            .contains("not separable"));
        // No line in the window (3 res + 20% = 30 + 40, capped at half the distance 150).
        assert!(identify(&p, 200.0, span, &[500.0])
            .unwrap_err()
            .contains("no spectral line"));
    }

    #[test]
    fn uniform_prefix() {
        assert_eq!(uniform_len(&[0.0, 10.0, 20.0, 25.0], 10.0), 3);
        assert_eq!(uniform_len(&[0.0, -10.0, -20.0], 10.0), 3);
    }
}
