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
//! # Tolerances (`[compare]` in the case file, [`CompareConfig`])
//!
//! - `frequency_rel_tol` (default 0.05): for every identified mode, |RD4 - LL2|/|LL2|,
//!   |N-body - LL2|/|LL2| and |RD4 - N-body|/|N-body| must not exceed it.
//! - `obliquity_amplitude_tol_deg` (default 1): |amplitude(model) - amplitude(N-body)| for
//!   LL2 and RD4.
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
//! When `data/peers/rebound_<case-stem>_freqs.json` exists (looked up from the working
//! directory, then two levels above the case file's directory, i.e. the repository root for
//! a shipped case), its values are shown in a `rebound_arcsec_yr` column. Format:
//! `{"values": {"g4": 57.26, "s5": -22.88, ...}, "source": "..."}`, keys in **milank's mode
//! numbering** (mode i dominated by body i; README "Commands, `compare`").

use std::path::{Path, PathBuf};
use std::time::Instant;

use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;
use serde_json::{json, Value};

use crate::analysis::spectrum::{frequency_analysis, Peak};
use crate::config::{Case, CompareConfig, Model};
use crate::constants::{ARCSEC_PER_RAD, DEG_PER_RAD};
use crate::error::{Error, Result};
use crate::io::{fmt_f64, OutputDir};
use crate::orbit::ll2::LaplaceLagrange;
use crate::report::{Curve, Panel, VLine};
use crate::run::{run_orbits, RunResult};

/// One cycle in arcsec.
pub const ARCSEC_PER_CYCLE: f64 = 1_296_000.0;
/// The models compared, in report order.
pub const MODELS: [Model; 3] = [Model::Ll2, Model::Rd4, Model::Nbody];
/// Lines extracted by NAFF from each series.
pub const N_LINES: usize = 12;
/// Fewest periods a run must span for a frequency to count as resolved.
pub const MIN_CYCLES: f64 = 2.0;
/// Matching window: frequency resolutions ...
pub const WINDOW_RESOLUTIONS: f64 = 3.0;
/// ... plus this fraction of |f|.
pub const WINDOW_REL: f64 = 0.2;
/// Lines weaker than this fraction of the strongest line in the window are not matched.
pub const AMPLITUDE_FLOOR: f64 = 0.5;

/// Eccentricity (g) or inclination (s) mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeKind {
    G,
    S,
}

impl ModeKind {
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
    pub kind: ModeKind,
    /// 1-based mode number (mode i is dominated by body i).
    pub mode: usize,
    /// The dominant body, whose series is analysed.
    pub body: String,
    pub ll2_arcsec_yr: f64,
    pub rd4_arcsec_yr: Option<f64>,
    pub nbody_arcsec_yr: Option<f64>,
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
    pub fn rd4_rel_diff(&self) -> Option<f64> {
        rel_diff(self.rd4_arcsec_yr, Some(self.ll2_arcsec_yr))
    }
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
    pub body: String,
    pub model: Model,
    pub min_deg: f64,
    pub max_deg: f64,
    pub amplitude_deg: f64,
    /// Against N-body (absent for the N-body row).
    pub rms_diff_deg: Option<f64>,
    pub max_diff_deg: Option<f64>,
    /// Dominant frequency of zeta + i xi (for N-body: its own; else matched to N-body's).
    pub obliquity_freq: Drift,
    /// Dominant frequency of q + i p, likewise.
    pub inc_freq: Drift,
    /// Natural precession rate R(eps) at min and max over the run, arcsec/yr.
    pub precession_rate_min_arcsec_yr: f64,
    pub precession_rate_max_arcsec_yr: f64,
}

/// One tolerance check.
#[derive(Debug, Clone)]
pub struct Check {
    /// The `[compare]` key.
    pub tolerance: &'static str,
    /// What was measured, e.g. "g2: |N-body - LL2|/|LL2|".
    pub what: String,
    pub value: f64,
    pub limit: f64,
}

impl Check {
    pub fn passed(&self) -> bool {
        self.value.is_finite() && self.value <= self.limit
    }
}

/// A figure written with the report.
#[derive(Debug, Clone)]
pub struct Figure {
    pub file: String,
    pub caption: String,
    /// Legend labels of the data series (panels in order).
    pub series: Vec<String>,
    pub svg: String,
}

/// Everything `compare` measured.
#[derive(Debug, Clone)]
pub struct Comparison {
    pub case_name: String,
    pub case_file: PathBuf,
    pub bodies: Vec<String>,
    pub years: f64,
    pub output_years: f64,
    pub tolerances: CompareConfig,
    /// The three runs, in [`MODELS`] order.
    pub runs: Vec<RunResult>,
    pub modes: Vec<ModeRow>,
    pub obliquity: Vec<ObliquityRow>,
    pub checks: Vec<Check>,
    pub figures: Vec<Figure>,
    /// The peers file used, if any.
    pub peers_file: Option<PathBuf>,
    pub analysis_time_s: f64,
    /// Span of the uniformly sampled analysis window, yr, and its resolution, arcsec/yr.
    pub span_yr: f64,
    pub resolution_arcsec_yr: f64,
    pub warnings: Vec<String>,
}

impl Comparison {
    /// Checks that failed.
    pub fn failures(&self) -> Vec<&Check> {
        self.checks.iter().filter(|c| !c.passed()).collect()
    }

    fn run(&self, m: Model) -> &RunResult {
        let i = MODELS.iter().position(|x| *x == m).unwrap_or(0);
        &self.runs[i]
    }
}

/// Runs `case` under LL2, RD4 and N-body (N-body on its own thread, beside the two secular
/// models) and compares them. `case.run.model` is ignored.
pub fn compare_case(case: &Case, progress: bool) -> Result<Comparison> {
    let sys = case.prepare()?;
    let with = |m: Model| {
        let mut c = case.clone();
        c.run.model = m;
        c
    };
    let (c_ll2, c_rd4, c_nb) = (with(Model::Ll2), with(Model::Rd4), with(Model::Nbody));
    let (secular, nbody) = std::thread::scope(|s| {
        let h = s.spawn(|| run_orbits(&c_nb, &sys, progress));
        let sec =
            run_orbits(&c_ll2, &sys, false).and_then(|a| Ok((a, run_orbits(&c_rd4, &sys, false)?)));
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
    let ll = LaplaceLagrange::from_system(&sys)?;
    let mut cmp = analyse(case, &ll, vec![ll2, rd4, nbody])?;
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

fn kh(row: &crate::run::OrbitRow) -> Complex64 {
    Complex64::new(row.hkpq[1], row.hkpq[0])
}
fn qp(row: &crate::run::OrbitRow) -> Complex64 {
    Complex64::new(row.hkpq[3], row.hkpq[2])
}
fn zeta_xi(s: &crate::spin::SpinSample) -> Complex64 {
    let se = s.obliquity_rad.sin();
    Complex64::new(se * s.psi_rad.cos(), se * s.psi_rad.sin())
}

/// The analysis of three finished runs (in [`MODELS`] order) of `case`.
pub fn analyse(case: &Case, ll: &LaplaceLagrange, runs: Vec<RunResult>) -> Result<Comparison> {
    let tol = case.compare.clone().unwrap_or_default();
    let out_dt = case.run.output_years;
    let dir = case.run.years.signum();
    let nb_bodies = ll.input.a_au.len();
    let bodies: Vec<String> = runs[0].bodies.iter().map(|b| b.name.clone()).collect();
    // Common uniform sample count over the three runs (N-body may have stopped early).
    let n = runs
        .iter()
        .map(|r| {
            let t: Vec<f64> = r.bodies[0].orbit.iter().map(|o| o.t_yr).collect();
            uniform_len(&t, out_dt)
        })
        .min()
        .unwrap_or(0);
    let span = (n.max(1) - 1) as f64 * out_dt;
    let mut warnings = Vec::new();
    if n < 16 {
        return Err(Error::Usage(format!(
            "compare: only {n} uniformly spaced output rows are common to the three runs; \
             need at least 16 (lengthen --years or shorten --output-years)"
        )));
    }
    let res = ARCSEC_PER_CYCLE / span;
    // Frequencies.
    let (peers, peers_file) = read_peers(case, &mut warnings);
    let mut modes = Vec::new();
    for kind in [ModeKind::G, ModeKind::S] {
        let f_ll: Vec<f64> = match kind {
            ModeKind::G => &ll.ecc.freq_rad_yr,
            ModeKind::S => &ll.inc.freq_rad_yr,
        }
        .iter()
        .map(|w| w * ARCSEC_PER_RAD)
        .collect();
        let fmax = f_ll.iter().map(|f| f.abs()).fold(0.0, f64::max);
        let is_zero = |f: f64| kind == ModeKind::S && f.abs() <= 1e-8 * fmax.max(1e-300);
        for i in 0..nb_bodies {
            let target = f_ll[i];
            let label = format!("{}{}", kind.as_str(), i + 1);
            let mut row = ModeRow {
                kind,
                mode: i + 1,
                body: bodies[i].clone(),
                ll2_arcsec_yr: target,
                rd4_arcsec_yr: None,
                nbody_arcsec_yr: None,
                rebound_arcsec_yr: peers.as_ref().and_then(|p| p.get(&label).copied()),
                note: String::new(),
            };
            if is_zero(target) {
                row.note = "zero-frequency mode of the inclinations (the invariable plane; no \
                            amplitude in the invariable-plane frame): not identifiable"
                    .into();
                modes.push(row);
                continue;
            }
            let others: Vec<f64> = f_ll
                .iter()
                .enumerate()
                .filter(|&(k, &f)| k != i && !is_zero(f))
                .map(|(_, &f)| f)
                .collect();
            let mut notes = Vec::new();
            for (mi, m) in [(1usize, Model::Rd4), (2, Model::Nbody)] {
                let orbit = &runs[mi].bodies[i].orbit[..n];
                let z: Vec<Complex64> = orbit
                    .iter()
                    .map(|r| if kind == ModeKind::G { kh(r) } else { qp(r) })
                    .collect();
                let found = identify(&lines(&z, out_dt, dir), target, span, &others);
                match found {
                    Ok(p) => {
                        if m == Model::Rd4 {
                            row.rd4_arcsec_yr = Some(p.freq_arcsec_yr);
                        } else {
                            row.nbody_arcsec_yr = Some(p.freq_arcsec_yr);
                        }
                    }
                    Err(why) => notes.push((m, why)),
                }
            }
            row.note = if notes.len() == 2 && notes[0].1 == notes[1].1 {
                format!("not identifiable: {}", notes[0].1)
            } else {
                notes
                    .iter()
                    .map(|(m, w)| format!("{} not identifiable: {w}", model_name(*m)))
                    .collect::<Vec<_>>()
                    .join("; ")
            };
            if let Some(r) = row.rebound_arcsec_yr {
                if (r - target).abs() > 0.5 * target.abs() {
                    warnings.push(format!(
                        "peers: {label} = {r} arcsec/yr is more than 50% from the LL2 value \
                         {target:.4}: is the peers file in milank's mode numbering?"
                    ));
                }
            }
            modes.push(row);
        }
    }
    // Obliquity.
    let mut obliquity = Vec::new();
    for j in 0..nb_bodies {
        let Some(nb_spin) = runs[2].bodies[j].spin.as_ref() else {
            continue;
        };
        let nb_spin = &nb_spin[..n.min(nb_spin.len())];
        let obl_series =
            |sp: &[crate::spin::SpinSample]| -> Vec<Complex64> { sp.iter().map(zeta_xi).collect() };
        let inc_series =
            |m: usize| -> Vec<Complex64> { runs[m].bodies[j].orbit[..n].iter().map(qp).collect() };
        let nb_obl_lines = lines_n(&obl_series(nb_spin), out_dt, dir, 1);
        let nb_inc_lines = lines_n(&inc_series(2), out_dt, dir, 1);
        let nb_obl = dominant(&nb_obl_lines);
        let nb_inc = dominant(&nb_inc_lines);
        for (mi, m) in MODELS.iter().enumerate() {
            let Some(sp) = runs[mi].bodies[j].spin.as_ref() else {
                continue;
            };
            let sp = &sp[..n.min(sp.len())];
            let obl: Vec<f64> = sp.iter().map(|s| s.obliquity_rad * DEG_PER_RAD).collect();
            let (lo, hi) = minmax(&obl);
            let rate: Vec<f64> = sp
                .iter()
                .map(|s| s.precession_rate_rad_yr * ARCSEC_PER_RAD)
                .collect();
            let (rlo, rhi) = minmax(&rate);
            let mut row = ObliquityRow {
                body: bodies[j].clone(),
                model: *m,
                min_deg: lo,
                max_deg: hi,
                amplitude_deg: hi - lo,
                rms_diff_deg: None,
                max_diff_deg: None,
                obliquity_freq: Drift::default(),
                inc_freq: Drift::default(),
                precession_rate_min_arcsec_yr: rlo,
                precession_rate_max_arcsec_yr: rhi,
            };
            if *m == Model::Nbody {
                row.obliquity_freq = own(nb_obl);
                row.inc_freq = own(nb_inc);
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
                let ol = [lines_n(&zo, out_dt, dir, 1), lines(&zo, out_dt, dir)];
                let il = [lines_n(&zi, out_dt, dir, 1), lines(&zi, out_dt, dir)];
                row.obliquity_freq = drift(&ol, nb_obl, span, case.run.years);
                row.inc_freq = drift(&il, nb_inc, span, case.run.years);
            }
            obliquity.push(row);
        }
    }
    // Tolerance checks.
    for (label, _) in &tol.mode_frequency_rel_tol {
        if !modes.iter().any(|r| r.label() == *label) {
            return Err(Error::Config {
                file: case.path.clone(),
                key: format!("compare.mode_frequency_rel_tol.{label}"),
                message: format!(
                    "no such mode: this case has modes g1..g{n} and s1..s{n}",
                    n = nb_bodies
                ),
            });
        }
    }
    let mut checks = Vec::new();
    for r in &modes {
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
            if let Some(v) = v {
                checks.push(Check {
                    tolerance: tol_name,
                    what: format!("{l}: {what}"),
                    value: v.abs(),
                    limit,
                });
            }
        }
    }
    for body in obliquity.iter().filter(|r| r.model == Model::Nbody) {
        for r in obliquity
            .iter()
            .filter(|r| r.body == body.body && r.model != Model::Nbody)
        {
            let name = model_name(r.model);
            checks.push(Check {
                tolerance: "obliquity_amplitude_tol_deg",
                what: format!("{}: |obliquity amplitude {name} - N-body| (deg)", r.body),
                value: (r.amplitude_deg - body.amplitude_deg).abs(),
                limit: tol.obliquity_amplitude_tol_for(r.model),
            });
            let measurable = body
                .obliquity_freq
                .freq_arcsec_yr
                .is_some_and(|f| f.abs() * span / ARCSEC_PER_CYCLE >= MIN_CYCLES);
            if measurable {
                checks.push(Check {
                    tolerance: "max_drift_deg",
                    what: format!(
                        "{}: |drift of the dominant obliquity frequency, {name} vs N-body| (deg)",
                        r.body
                    ),
                    // No matched line: the model lacks N-body's dominant obliquity line.
                    value: r.obliquity_freq.drift_deg.map_or(f64::INFINITY, f64::abs),
                    limit: tol.max_drift_for(r.model),
                });
            }
        }
    }
    let mut cmp = Comparison {
        case_name: case.name.clone(),
        case_file: case.path.clone(),
        bodies,
        years: case.run.years,
        output_years: out_dt,
        tolerances: tol,
        runs,
        modes,
        obliquity,
        checks,
        figures: Vec::new(),
        peers_file,
        analysis_time_s: 0.0,
        span_yr: span,
        resolution_arcsec_yr: res,
        warnings,
    };
    cmp.figures = figures(&cmp, ll, n)?;
    Ok(cmp)
}

fn model_name(m: Model) -> &'static str {
    match m {
        Model::Ll2 => "LL2",
        Model::Rd4 => "RD4",
        Model::Nbody => "N-body",
    }
}

fn minmax(x: &[f64]) -> (f64, f64) {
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

fn own(p: Option<Peak>) -> Drift {
    match p {
        Some(p) => Drift {
            freq_arcsec_yr: Some(p.freq_arcsec_yr),
            diff_arcsec_yr: Some(0.0),
            drift_deg: Some(0.0),
            note: String::new(),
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

/// Reads `data/peers/rebound_<stem>_freqs.json` if present.
fn read_peers(
    case: &Case,
    warnings: &mut Vec<String>,
) -> (
    Option<std::collections::BTreeMap<String, f64>>,
    Option<PathBuf>,
) {
    let Some(stem) = case
        .path
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
    else {
        return (None, None);
    };
    let rel = format!("data/peers/rebound_{stem}_freqs.json");
    let mut places = vec![PathBuf::from(&rel)];
    if let Some(d) = case.path.parent() {
        places.push(d.join("../..").join(&rel));
    }
    let Some(path) = places.into_iter().find(|p| p.is_file()) else {
        return (None, None);
    };
    let parsed = std::fs::read_to_string(&path)
        .map_err(|e| e.to_string())
        .and_then(|t| serde_json::from_str::<Value>(&t).map_err(|e| e.to_string()));
    let v = match parsed {
        Ok(v) => v,
        Err(e) => {
            warnings.push(format!("peers file {} ignored: {e}", path.display()));
            return (None, None);
        }
    };
    let Some(obj) = v.get("values").and_then(|x| x.as_object()) else {
        warnings.push(format!(
            "peers file {} ignored: no \"values\" object",
            path.display()
        ));
        return (None, None);
    };
    let map = obj
        .iter()
        .filter_map(|(k, x)| x.as_f64().map(|f| (k.clone(), f)))
        .collect();
    (Some(map), Some(path))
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
                fmt_num(c.value),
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

fn fmt_num(x: f64) -> String {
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

fn opt_csv(x: Option<f64>) -> String {
    x.map(fmt_f64).unwrap_or_default()
}

fn csv_text(s: &str) -> String {
    if s.contains(',') || s.contains('"') {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Header of `frequencies.csv` (without the peers columns).
pub const FREQUENCIES_HEADER: &str =
    "mode,kind,ll2_arcsec_yr,rd4_arcsec_yr,nbody_arcsec_yr,rd4_rel_diff,nbody_rel_diff";
/// Header of `obliquity.csv`.
pub const OBLIQUITY_HEADER: &str = "body,model,obliquity_min_deg,obliquity_max_deg,\
obliquity_amplitude_deg,rms_diff_vs_nbody_deg,max_diff_vs_nbody_deg,\
obliquity_freq_arcsec_yr,obliquity_freq_diff_arcsec_yr,obliquity_drift_deg,\
inc_freq_arcsec_yr,inc_freq_diff_arcsec_yr,inc_drift_deg,note";

/// `frequencies.csv`.
pub fn frequencies_csv(cmp: &Comparison) -> String {
    let peers = cmp.peers_file.is_some();
    let mut s = String::from(FREQUENCIES_HEADER);
    s.push_str(",rd4_vs_nbody_rel_diff");
    if peers {
        s.push_str(",rebound_arcsec_yr,nbody_vs_rebound_rel_diff");
    }
    s.push_str(",body,note\n");
    for r in &cmp.modes {
        let mut cols = vec![
            r.mode.to_string(),
            r.kind.as_str().to_string(),
            fmt_f64(r.ll2_arcsec_yr),
            opt_csv(r.rd4_arcsec_yr),
            opt_csv(r.nbody_arcsec_yr),
            opt_csv(r.rd4_rel_diff()),
            opt_csv(r.nbody_rel_diff()),
            opt_csv(r.rd4_vs_nbody_rel_diff()),
        ];
        if peers {
            cols.push(opt_csv(r.rebound_arcsec_yr));
            cols.push(opt_csv(r.nbody_vs_rebound_rel_diff()));
        }
        cols.push(csv_text(&r.body));
        cols.push(csv_text(&r.note));
        s.push_str(&cols.join(","));
        s.push('\n');
    }
    s
}

/// `obliquity.csv`.
pub fn obliquity_csv(cmp: &Comparison) -> String {
    let mut s = String::from(OBLIQUITY_HEADER);
    s.push('\n');
    for r in &cmp.obliquity {
        let note = [&r.obliquity_freq.note, &r.inc_freq.note]
            .iter()
            .zip(["obliquity frequency", "inclination frequency"])
            .filter(|(n, _)| !n.is_empty())
            .map(|(n, w)| format!("{w}: {n}"))
            .collect::<Vec<_>>()
            .join("; ");
        let cols = [
            csv_text(&r.body),
            r.model.as_str().to_string(),
            fmt_f64(r.min_deg),
            fmt_f64(r.max_deg),
            fmt_f64(r.amplitude_deg),
            opt_csv(r.rms_diff_deg),
            opt_csv(r.max_diff_deg),
            opt_csv(r.obliquity_freq.freq_arcsec_yr),
            opt_csv(r.obliquity_freq.diff_arcsec_yr),
            opt_csv(r.obliquity_freq.drift_deg),
            opt_csv(r.inc_freq.freq_arcsec_yr),
            opt_csv(r.inc_freq.diff_arcsec_yr),
            opt_csv(r.inc_freq.drift_deg),
            csv_text(&note),
        ];
        s.push_str(&cols.join(","));
        s.push('\n');
    }
    s
}

/// Best-effort git commit of the source tree milank was built from.
fn git_commit() -> Option<String> {
    let out = std::process::Command::new("git")
        .args(["-C", env!("CARGO_MANIFEST_DIR"), "rev-parse", "HEAD"])
        .stderr(std::process::Stdio::null())
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    let s = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (!s.is_empty()).then_some(s)
}

/// `report.json`.
pub fn report_json(cmp: &Comparison) -> Value {
    let modes: Vec<Value> = cmp
        .modes
        .iter()
        .map(|r| {
            json!({
                "mode": r.label(), "kind": r.kind.as_str(), "body": r.body,
                "ll2_arcsec_yr": r.ll2_arcsec_yr,
                "rd4_arcsec_yr": r.rd4_arcsec_yr, "nbody_arcsec_yr": r.nbody_arcsec_yr,
                "rebound_arcsec_yr": r.rebound_arcsec_yr,
                "rd4_rel_diff": r.rd4_rel_diff(), "nbody_rel_diff": r.nbody_rel_diff(),
                "rd4_vs_nbody_rel_diff": r.rd4_vs_nbody_rel_diff(),
                "nbody_vs_rebound_rel_diff": r.nbody_vs_rebound_rel_diff(),
                "identified": r.rd4_arcsec_yr.is_some() && r.nbody_arcsec_yr.is_some(),
                "note": r.note,
            })
        })
        .collect();
    let drift_json = |d: &Drift| {
        json!({"freq_arcsec_yr": d.freq_arcsec_yr, "diff_arcsec_yr": d.diff_arcsec_yr,
               "drift_deg": d.drift_deg, "note": d.note})
    };
    let obl: Vec<Value> = cmp
        .obliquity
        .iter()
        .map(|r| {
            json!({
                "body": r.body, "model": r.model.as_str(),
                "obliquity_min_deg": r.min_deg, "obliquity_max_deg": r.max_deg,
                "obliquity_amplitude_deg": r.amplitude_deg,
                "rms_diff_vs_nbody_deg": r.rms_diff_deg, "max_diff_vs_nbody_deg": r.max_diff_deg,
                "obliquity_frequency": drift_json(&r.obliquity_freq),
                "inclination_frequency": drift_json(&r.inc_freq),
                "precession_rate_min_arcsec_yr": r.precession_rate_min_arcsec_yr,
                "precession_rate_max_arcsec_yr": r.precession_rate_max_arcsec_yr,
            })
        })
        .collect();
    let checks: Vec<Value> = cmp
        .checks
        .iter()
        .map(|c| {
            json!({"tolerance": c.tolerance, "what": c.what,
                   "value": if c.value.is_finite() { json!(c.value) } else { Value::Null },
                   "limit": c.limit, "passed": c.passed()})
        })
        .collect();
    let runs: Vec<Value> = cmp
        .runs
        .iter()
        .map(|r| {
            json!({"model": r.model.as_str(), "run_time_s": r.run_time_s, "complete": r.complete,
                   "stop_reason": r.stop_reason, "energy_rel_error_max": r.energy_rel_error_max,
                   "nbody_steps": r.nbody_steps, "nbody_filter_years": r.nbody_block_yr,
                   "warnings": r.warnings})
        })
        .collect();
    let figs: Vec<Value> = cmp
        .figures
        .iter()
        .map(|f| json!({"file": f.file, "caption": f.caption, "series": f.series}))
        .collect();
    json!({
        "case": cmp.case_name,
        "case_file": cmp.case_file.display().to_string(),
        "bodies": cmp.bodies,
        "years": cmp.years,
        "output_years": cmp.output_years,
        "analysis_span_yr": cmp.span_yr,
        "frequency_resolution_arcsec_yr": cmp.resolution_arcsec_yr,
        "milank_version": env!("CARGO_PKG_VERSION"),
        "git_commit": git_commit(),
        "tolerances": {
            "frequency_rel_tol": cmp.tolerances.frequency_rel_tol,
            "obliquity_amplitude_tol_deg": cmp.tolerances.obliquity_amplitude_tol_deg,
            "max_drift_deg": cmp.tolerances.max_drift_deg,
            "mode_frequency_rel_tol": cmp.tolerances.mode_frequency_rel_tol.iter().map(|(k, x)| (k.clone(), json!(x))).collect::<serde_json::Map<String, Value>>(),
            "ll2": {
                "obliquity_amplitude_tol_deg": cmp.tolerances.obliquity_amplitude_tol_for(Model::Ll2),
                "max_drift_deg": cmp.tolerances.max_drift_for(Model::Ll2),
            },
            "rd4": {
                "obliquity_amplitude_tol_deg": cmp.tolerances.obliquity_amplitude_tol_for(Model::Rd4),
                "max_drift_deg": cmp.tolerances.max_drift_for(Model::Rd4),
            },
        },
        "passed": cmp.failures().is_empty(),
        "failures": cmp.failures().iter().map(|c| format!("{}: {} = {} > {}", c.tolerance, c.what, fmt_num(c.value), c.limit)).collect::<Vec<_>>(),
        "runs": runs,
        "analysis_time_s": cmp.analysis_time_s,
        "frequencies": modes,
        "obliquity": obl,
        "checks": checks,
        "figures": figs,
        "peers_file": cmp.peers_file.as_ref().map(|p| p.display().to_string()),
        "warnings": cmp.warnings,
    })
}

fn md_opt(x: Option<f64>, digits: usize) -> String {
    match x {
        Some(v) => format!("{v:.digits$}"),
        None => "n/a".into(),
    }
}

fn md_pct(x: Option<f64>) -> String {
    match x {
        Some(v) => format!("{:+.3}%", 100.0 * v),
        None => "n/a".into(),
    }
}

/// `report.md`.
pub fn report_md(cmp: &Comparison) -> String {
    let mut s = String::new();
    let fails = cmp.failures();
    s.push_str(&format!("# Comparison: {}\n\n", cmp.case_name));
    s.push_str(&format!(
        "**{}** ({} of {} checks passed).\n\n",
        if fails.is_empty() { "PASS" } else { "FAIL" },
        cmp.checks.len() - fails.len(),
        cmp.checks.len()
    ));
    s.push_str(&format!(
        "- case file: `{}`\n- bodies: {}\n- run: {} yr, output every {} yr; analysis window {} yr \
         (frequency resolution 2 pi/T = {:.4} arcsec/yr)\n- milank {}{}\n",
        cmp.case_file.display(),
        cmp.bodies.join(", "),
        cmp.years,
        cmp.output_years,
        cmp.span_yr,
        cmp.resolution_arcsec_yr,
        env!("CARGO_PKG_VERSION"),
        git_commit()
            .map(|c| format!(", commit `{c}`"))
            .unwrap_or_default()
    ));
    s.push_str("- run times: ");
    let times: Vec<String> = cmp
        .runs
        .iter()
        .map(|r| format!("{} {:.2} s", model_name(r.model), r.run_time_s))
        .collect();
    s.push_str(&times.join(", "));
    s.push_str(&format!(
        ", analysis and figures {:.2} s\n",
        cmp.analysis_time_s
    ));
    let nb = cmp.run(Model::Nbody);
    if let Some(e) = nb.energy_rel_error_max {
        s.push_str(&format!(
            "- N-body: max relative energy error {e:.3e}, {} steps{}\n",
            nb.nbody_steps.unwrap_or(0),
            if nb.complete { "" } else { " (STOPPED EARLY)" }
        ));
    }
    s.push_str(&format!(
        "- tolerances: frequency_rel_tol = {}, obliquity_amplitude_tol_deg = {}, max_drift_deg = {}\n\n",
        cmp.tolerances.frequency_rel_tol,
        cmp.tolerances.obliquity_amplitude_tol_deg,
        cmp.tolerances.max_drift_deg
    ));
    for m in [Model::Ll2, Model::Rd4] {
        let (a, d) = (
            cmp.tolerances.obliquity_amplitude_tol_for(m),
            cmp.tolerances.max_drift_for(m),
        );
        if a != cmp.tolerances.obliquity_amplitude_tol_deg || d != cmp.tolerances.max_drift_deg {
            s.push_str(&format!(
                "- {} vs N-body (its own [compare.{}], see the case file for why): obliquity_amplitude_tol_deg = {a}, max_drift_deg = {d}\n\n",
                model_name(m),
                m.as_str()
            ));
        }
    }
    if !cmp.tolerances.mode_frequency_rel_tol.is_empty() {
        let m: Vec<String> = cmp
            .tolerances
            .mode_frequency_rel_tol
            .iter()
            .map(|(k, x)| format!("{k} = {x}"))
            .collect();
        s.pop();
        s.push_str(&format!(
            "- per-mode frequency tolerances (mode_frequency_rel_tol, see the case file for why): {}\n\n",
            m.join(", ")
        ));
    }
    if !fails.is_empty() {
        s.push_str("## Exceeded tolerances\n\n");
        for c in &fails {
            s.push_str(&format!(
                "- `{}`: {} = {} > {}\n",
                c.tolerance,
                c.what,
                fmt_num(c.value),
                c.limit
            ));
        }
        s.push('\n');
    }
    s.push_str("## Secular frequencies (arcsec/yr)\n\n");
    s.push_str(
        "Mode i is dominated by body i; RD4 and N-body values are NAFF lines of that body's \
         k + i h (g) or q + i p (s) matched to the LL2 mode (see `milank::compare`). \
         Differences are relative to |LL2|; n/a = not identifiable (reason given).\n\n",
    );
    let peers = cmp.peers_file.is_some();
    s.push_str("| mode | body | LL2 | RD4 | N-body | RD4 vs LL2 | N-body vs LL2 | RD4 vs N-body |");
    if peers {
        s.push_str(" REBOUND | N-body vs REBOUND |");
    }
    s.push_str(" note |\n|---|---|---|---|---|---|---|---|");
    if peers {
        s.push_str("---|---|");
    }
    s.push_str("---|\n");
    for r in &cmp.modes {
        s.push_str(&format!(
            "| {} | {} | {:.4} | {} | {} | {} | {} | {} |",
            r.label(),
            r.body,
            r.ll2_arcsec_yr,
            md_opt(r.rd4_arcsec_yr, 4),
            md_opt(r.nbody_arcsec_yr, 4),
            md_pct(r.rd4_rel_diff()),
            md_pct(r.nbody_rel_diff()),
            md_pct(r.rd4_vs_nbody_rel_diff()),
        ));
        if peers {
            s.push_str(&format!(
                " {} | {} |",
                md_opt(r.rebound_arcsec_yr, 4),
                md_pct(r.nbody_vs_rebound_rel_diff())
            ));
        }
        s.push_str(&format!(" {} |\n", r.note));
    }
    if let Some(p) = &cmp.peers_file {
        s.push_str(&format!("\nREBOUND values from `{}`.\n", p.display()));
    }
    if !cmp.obliquity.is_empty() {
        s.push_str("\n## Obliquity\n\n");
        s.push_str(
            "Differences against N-body over the common output times. Frequencies: the dominant \
             line of zeta + i xi (obliquity) and of q + i p (inclination), N-body's own and each \
             secular model's line matched to it; drift = frequency difference x |years| / 3600.\n\n",
        );
        s.push_str(
            "| body | model | min (deg) | max (deg) | amplitude (deg) | RMS diff (deg) | max diff (deg) \
             | obliquity freq (\"/yr) | diff (\"/yr) | drift (deg) | inclination freq (\"/yr) | diff (\"/yr) \
             | drift (deg) | R(eps) min..max (\"/yr) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        );
        for r in &cmp.obliquity {
            s.push_str(&format!(
                "| {} | {} | {:.4} | {:.4} | {:.4} | {} | {} | {} | {} | {} | {} | {} | {} | {:.3}..{:.3} |\n",
                r.body,
                model_name(r.model),
                r.min_deg,
                r.max_deg,
                r.amplitude_deg,
                md_opt(r.rms_diff_deg, 4),
                md_opt(r.max_diff_deg, 4),
                md_opt(r.obliquity_freq.freq_arcsec_yr, 4),
                md_opt(r.obliquity_freq.diff_arcsec_yr, 4),
                md_opt(r.obliquity_freq.drift_deg, 2),
                md_opt(r.inc_freq.freq_arcsec_yr, 4),
                md_opt(r.inc_freq.diff_arcsec_yr, 4),
                md_opt(r.inc_freq.drift_deg, 2),
                r.precession_rate_min_arcsec_yr,
                r.precession_rate_max_arcsec_yr,
            ));
        }
        for r in &cmp.obliquity {
            for (w, d) in [
                ("obliquity", &r.obliquity_freq),
                ("inclination", &r.inc_freq),
            ] {
                if !d.note.is_empty() {
                    s.push_str(&format!(
                        "\n- {} {} {w} frequency: {}",
                        r.body,
                        model_name(r.model),
                        d.note
                    ));
                }
            }
        }
        s.push('\n');
    }
    s.push_str(
        "\n## Checks\n\n| tolerance | what | value | limit | result |\n|---|---|---|---|---|\n",
    );
    for c in &cmp.checks {
        s.push_str(&format!(
            "| `{}` | {} | {} | {} | {} |\n",
            c.tolerance,
            c.what,
            fmt_num(c.value),
            c.limit,
            if c.passed() { "pass" } else { "**FAIL**" }
        ));
    }
    if !cmp.figures.is_empty() {
        s.push_str("\n## Figures\n\n");
        for f in &cmp.figures {
            s.push_str(&format!("![{}]({})\n\n*{}*\n\n", f.file, f.file, f.caption));
        }
    }
    let mut warns: Vec<String> = cmp.warnings.clone();
    for r in &cmp.runs {
        for w in &r.warnings {
            let w = format!("{}: {w}", model_name(r.model));
            if !warns.contains(&w) {
                warns.push(w);
            }
        }
    }
    if !warns.is_empty() {
        s.push_str("## Warnings\n\n");
        for w in warns {
            s.push_str(&format!("- {w}\n"));
        }
    }
    s
}

/// Zero-padded (8x, at least 2^15 points) Hann periodogram of a complex series, as
/// [`crate::analysis::spectrum::periodogram_hann`] (mean removed, periodic Hann window,
/// density scaling) evaluated on a grid 8 times finer: returns (frequency arcsec/yr sorted
/// ascending, log10 power).
fn padded_periodogram(z: &[Complex64], dt_yr: f64, dir: f64) -> Vec<(f64, f64)> {
    let n = z.len();
    if n < 2 {
        return Vec::new();
    }
    let mean = z.iter().sum::<Complex64>() / n as f64;
    let w: Vec<f64> = (0..n)
        .map(|i| 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / n as f64).cos())
        .collect();
    // At least 2^15 points, so that short runs still give smooth curves.
    let m = (8 * n).max(1 << 15).next_power_of_two();
    let mut buf = vec![Complex64::new(0.0, 0.0); m];
    for i in 0..n {
        buf[i] = (z[i] - mean) * w[i];
    }
    FftPlanner::new().plan_fft_forward(m).process(&mut buf);
    let s2: f64 = w.iter().map(|v| v * v).sum();
    let fs = 1.0 / dt_yr;
    let mut out: Vec<(f64, f64)> = buf
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let kk = if k < m / 2 {
                k as f64
            } else {
                k as f64 - m as f64
            };
            let f = dir * kk / (m as f64 * dt_yr) * ARCSEC_PER_CYCLE;
            (f, c.norm_sqr() / (fs * s2))
        })
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    let pmax = out.iter().map(|p| p.1).fold(0.0, f64::max);
    let floor = (pmax * 1e-14).max(f64::MIN_POSITIVE);
    out.into_iter()
        .map(|(f, p)| (f, p.max(floor).log10()))
        .collect()
}

fn figures(cmp: &Comparison, ll: &LaplaceLagrange, n: usize) -> Result<Vec<Figure>> {
    let mut figs = Vec::new();
    let dir = cmp.years.signum();
    let spin_bodies: Vec<usize> = (0..cmp.bodies.len())
        .filter(|&j| cmp.runs.iter().all(|r| r.bodies[j].spin.is_some()))
        .collect();
    let orbit_bodies = if spin_bodies.is_empty() {
        vec![cmp.bodies.len() - 1]
    } else {
        spin_bodies.clone()
    };
    let curve = |m: usize, pts: Vec<(f64, f64)>| Curve {
        label: model_name(MODELS[m]).to_string(),
        model: MODELS[m],
        points: pts,
    };
    let labels = |panels: &[Panel]| -> Vec<String> {
        panels
            .iter()
            .flat_map(|p| p.curves.iter().map(|c| c.label.clone()))
            .collect()
    };
    for &j in &spin_bodies {
        let name = &cmp.bodies[j];
        let curves: Vec<Curve> = (0..3)
            .map(|m| {
                let sp = cmp.runs[m].bodies[j]
                    .spin
                    .as_ref()
                    .map(|v| &v[..n.min(v.len())]);
                curve(
                    m,
                    sp.unwrap_or(&[])
                        .iter()
                        .map(|s| (s.t_yr / 1e3, s.obliquity_rad * DEG_PER_RAD))
                        .collect(),
                )
            })
            .collect();
        let panels = vec![Panel {
            x_label: "time (kyr)".into(),
            y_label: "obliquity (deg)".into(),
            curves,
            vlines: Vec::new(),
            x_range: None,
        }];
        let svg = crate::report::render(
            &format!("{}: obliquity of {name}", cmp.case_name),
            &panels,
            1100,
            520,
        )?;
        figs.push(Figure {
            file: format!("{name}_obliquity.svg"),
            caption: format!(
                "Obliquity of {name} under the three orbit models (N-body black, RD4 blue, LL2 orange dashed), same spin solver and initial conditions."
            ),
            series: labels(&panels),
            svg,
        });
    }
    for &j in &orbit_bodies {
        let name = &cmp.bodies[j];
        let mut panels = Vec::new();
        for (what, unit, f) in [
            ("eccentricity", "", 0usize),
            ("inclination", " (deg)", 1usize),
        ] {
            let curves = (0..3)
                .map(|m| {
                    curve(
                        m,
                        cmp.runs[m].bodies[j].orbit[..n]
                            .iter()
                            .map(|r| {
                                let (e, i, _, _) = r.elements();
                                (r.t_yr / 1e3, if f == 0 { e } else { i * DEG_PER_RAD })
                            })
                            .collect(),
                    )
                })
                .collect();
            panels.push(Panel {
                x_label: "time (kyr)".into(),
                y_label: format!("{what} of {name}{unit}"),
                curves,
                vlines: Vec::new(),
                x_range: None,
            });
        }
        let svg = crate::report::render(
            &format!("{}: orbit of {name} (invariable plane)", cmp.case_name),
            &panels,
            1100,
            420,
        )?;
        figs.push(Figure {
            file: format!("{name}_orbit.svg"),
            caption: format!(
                "Eccentricity and inclination of {name} (N-body: filtered mean elements) under the three models."
            ),
            series: labels(&panels),
            svg,
        });
    }
    for &j in &spin_bodies {
        let name = &cmp.bodies[j];
        let s_ll: Vec<f64> = ll
            .inc
            .freq_rad_yr
            .iter()
            .map(|w| w * ARCSEC_PER_RAD)
            .collect();
        let amp: Vec<f64> = (0..s_ll.len())
            .map(|i| ll.inc_amplitude_rad(j, i).abs())
            .collect();
        let amax = amp.iter().copied().fold(0.0, f64::max);
        let nb_row = cmp
            .obliquity
            .iter()
            .find(|r| r.body == *name && r.model == Model::Nbody);
        let (rlo, rhi) = nb_row
            .map(|r| {
                (
                    r.precession_rate_min_arcsec_yr,
                    r.precession_rate_max_arcsec_yr,
                )
            })
            .unwrap_or((f64::NAN, f64::NAN));
        // x range: the inclination modes that move this body (>= 1% of its largest amplitude)
        // and the precession rates, with margin.
        let mut xmax = s_ll
            .iter()
            .zip(&amp)
            .filter(|(_, a)| **a >= 0.01 * amax)
            .map(|(s, _)| s.abs())
            .fold(0.0, f64::max);
        for r in cmp.obliquity.iter().filter(|r| r.body == *name) {
            xmax = xmax.max(r.precession_rate_max_arcsec_yr.abs());
        }
        let nyquist = ARCSEC_PER_CYCLE / (2.0 * cmp.output_years);
        let xmax = if xmax > 0.0 {
            (1.8 * xmax).min(nyquist)
        } else {
            nyquist
        };
        let xr = (-0.1 * xmax, xmax);
        let mut vlines: Vec<VLine> = s_ll
            .iter()
            .enumerate()
            .filter(|(i, s)| s.abs() > 0.0 && amp[*i] >= 0.01 * amax)
            .map(|(i, s)| VLine {
                x: -s,
                label: format!("-s{}", i + 1),
                dotted: false,
            })
            .collect();
        for (r, l) in [(rlo, "R(eps max)"), (rhi, "R(eps min)")] {
            if r.is_finite() {
                vlines.push(VLine {
                    x: r,
                    label: l.to_string(),
                    dotted: true,
                });
            }
        }
        // R(eps) = alpha cos(eps) + ...: the larger rate belongs to the smaller obliquity.
        let inc_curves = (0..3)
            .map(|m| {
                let z: Vec<Complex64> = cmp.runs[m].bodies[j].orbit[..n].iter().map(qp).collect();
                let pts = padded_periodogram(&z, cmp.output_years, dir)
                    .into_iter()
                    .map(|(f, p)| (-f, p))
                    .collect();
                curve(m, pts)
            })
            .collect();
        let obl_curves = (0..3)
            .map(|m| {
                let sp = cmp.runs[m].bodies[j]
                    .spin
                    .as_ref()
                    .map(|v| &v[..n.min(v.len())]);
                let z: Vec<Complex64> = sp.unwrap_or(&[]).iter().map(zeta_xi).collect();
                curve(m, padded_periodogram(&z, cmp.output_years, dir))
            })
            .collect();
        let panels = vec![
            Panel {
                x_label: "minus frequency of q + i p (arcsec/yr)".into(),
                y_label: "log10 power, inclination".into(),
                curves: inc_curves,
                vlines: vlines.clone(),
                x_range: Some(xr),
            },
            Panel {
                x_label: "frequency of zeta + i xi (arcsec/yr)".into(),
                y_label: "log10 power, obliquity".into(),
                curves: obl_curves,
                vlines,
                x_range: Some(xr),
            },
        ];
        let svg = crate::report::render(
            &format!("{}: spectra of {name}", cmp.case_name),
            &panels,
            1100,
            440,
        )?;
        figs.push(Figure {
            file: format!("{name}_spectra.svg"),
            caption: format!(
                "Hann-window power spectra of {name}'s inclination variables q + i p (top; frequency axis negated, as in the seed paper's Figs. 8 and 12, so that a resonance R(eps) ~ -s_i lines up) and obliquity variables zeta + i xi (bottom). Dashed: LL2 eigenfrequencies -s_i of the modes that move {name} (amplitude >= 1% of its largest); dotted: N-body's natural precession rate R(eps) at the obliquity maximum and minimum."
            ),
            series: labels(&panels),
            svg,
        });
    }
    Ok(figs)
}

/// Writes `frequencies.csv`, `obliquity.csv`, `report.md`, `report.json` and the figures
/// into `dir`, atomically.
pub fn write_compare(dir: &Path, cmp: &Comparison) -> Result<PathBuf> {
    let out = OutputDir::create(dir)?;
    out.write("frequencies.csv", frequencies_csv(cmp).as_bytes())?;
    out.write("obliquity.csv", obliquity_csv(cmp).as_bytes())?;
    for f in &cmp.figures {
        out.write(&f.file, f.svg.as_bytes())?;
    }
    out.write("report.md", report_md(cmp).as_bytes())?;
    let json = serde_json::to_string_pretty(&report_json(cmp)).map_err(|e| Error::Io {
        path: dir.join("report.json"),
        source: std::io::Error::other(e.to_string()),
    })?;
    out.write("report.json", json.as_bytes())?;
    out.commit()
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
    fn peers_file_is_read_from_the_repository_root_of_the_case() {
        let root = tempfile::tempdir().unwrap();
        let cases = root.path().join("validation/cases");
        let peers = root.path().join("data/peers");
        std::fs::create_dir_all(&cases).unwrap();
        std::fs::create_dir_all(&peers).unwrap();
        let text = "name = \"x\"\n[star]\nmass_msun = 1.0\n[[body]]\nname = \"a\"\n\
                    mass_mearth = 1.0\na_au = 1.0\ne = 0.01\ninc_deg = 1.0\nlonga_deg = 0.0\n\
                    varpi_deg = 0.0\n[run]\nyears = 1000.0\noutput_years = 10.0\n";
        let path = cases.join("mycase.toml");
        let case = Case::from_str(text, &path, &crate::config::RunOverrides::default()).unwrap();
        let mut w = Vec::new();
        assert!(read_peers(&case, &mut w).0.is_none());
        std::fs::write(
            peers.join("rebound_mycase_freqs.json"),
            r#"{"values": {"g1": 12.5, "s1": -3.0}, "source": "test"}"#,
        )
        .unwrap();
        let (map, file) = read_peers(&case, &mut w);
        let map = map.unwrap();
        assert_eq!(map.get("g1"), Some(&12.5));
        assert_eq!(map.get("s1"), Some(&-3.0));
        assert!(file
            .unwrap()
            .ends_with("data/peers/rebound_mycase_freqs.json"));
        std::fs::write(peers.join("rebound_mycase_freqs.json"), "{\"g\": [1]}").unwrap();
        assert!(read_peers(&case, &mut w).0.is_none());
        assert!(
            w.iter().any(|m| m.contains("no \"values\" object")),
            "{w:?}"
        );
    }

    #[test]
    fn uniform_prefix() {
        assert_eq!(uniform_len(&[0.0, 10.0, 20.0, 25.0], 10.0), 3);
        assert_eq!(uniform_len(&[0.0, -10.0, -20.0], 10.0), 3);
    }
}
