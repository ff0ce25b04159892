//! Power spectra and frequency analysis of complex, uniformly sampled series such as
//! `k + i h`, `q + i p` (orbits) and `zeta + i xi` (spin axis), as in the seed paper's power
//! spectra (Section 2.2, last paragraph; Figs. 7, 11, 12).
//!
//! Frequencies are *angular* frequencies in arcsec/yr (one cycle = 1 296 000 arcsec), signed:
//! a component `exp(+i w t)` has `w > 0` (prograde, counter-clockwise in the complex plane);
//! nodal regression (`q + i p` turning clockwise) gives `w < 0`.
//!
//! - [`periodogram_hann`]: the two-sided periodogram of `scipy.signal.periodogram(x, fs,
//!   window='hann', return_onesided=False)` with its defaults (constant detrend, periodic
//!   Hann window `w_n = 0.5 - 0.5 cos(2 pi n / N)`, density scaling
//!   `P_k = |sum_n w_n (x_n - mean) e^{-2 pi i k n / N}|^2 / (fs sum_n w_n^2)`), frequencies in
//!   the FFT order of `numpy.fft.fftfreq` (0, positive, then negative).
//! - [`frequency_analysis`]: leading spectral lines refined beyond the FFT bin by Laskar's
//!   frequency analysis (NAFF; Laskar 1988, 1990, 1993 "Frequency analysis for multi-dimensional
//!   systems", Physica D 67, 257): maximise `|<y, e^{i w t}>_chi|` with the Hann window
//!   `chi(t) = 1 - cos(2 pi t / T)` over the span `T`, starting from the peak of a zero-padded
//!   FFT and solving `d|phi|^2/dw = 0` by a safeguarded secant/bisection; subtract the fitted
//!   lines and repeat; then re-refine every frequency with all the others subtracted
//!   (a few passes) and fit amplitudes and phases by least squares on the found frequencies.
//!
//! Precision: for a noise-free sum of lines, the refined frequencies are limited by rounding and
//! by the leakage of lines not fitted; `tests/spectrum.rs` reports the achieved accuracy.

use crate::constants::ARCSEC_PER_RAD;
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};
/// The complex number type of every series here (re-exported from `rustfft`).
pub use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;
use std::f64::consts::PI;

/// One spectral line `amplitude * exp(i (w t + phase))`, `t` in years from the first sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// Signed angular frequency w, arcsec/yr.
    pub freq_arcsec_yr: f64,
    /// Amplitude (same unit as the series).
    pub amplitude: f64,
    /// Phase at the first sample, rad.
    pub phase_rad: f64,
}

fn bad(message: String) -> Error {
    Error::Usage(format!("spectrum: {message}"))
}

fn check(x: &[Complex64], dt_yr: f64, min_len: usize) -> Result<()> {
    if x.len() < min_len {
        return Err(bad(format!(
            "series of {} samples is too short (at least {min_len})",
            x.len()
        )));
    }
    if !(dt_yr.is_finite() && dt_yr > 0.0) {
        return Err(bad(format!("sampling interval {dt_yr} yr must be > 0")));
    }
    if x.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
        return Err(bad("series contains non-finite values".into()));
    }
    Ok(())
}

/// Frequencies of the FFT bins in `numpy.fft.fftfreq` order, cycles per unit of `dt`.
fn fftfreq(n: usize, dt: f64) -> Vec<f64> {
    let half = n.div_ceil(2);
    (0..n)
        .map(|k| {
            let kk = if k < half {
                k as f64
            } else {
                k as f64 - n as f64
            };
            kk / (n as f64 * dt)
        })
        .collect()
}

/// Two-sided Hann-window periodogram of `x` sampled every `dt_yr` years, as
/// `scipy.signal.periodogram(x, fs=1/dt, window='hann', return_onesided=False)`.
/// Returns (angular frequency, arcsec/yr; power spectral density, |x|^2 yr per cycle/yr), in
/// FFT order (index 0 is zero frequency, then positive, then negative frequencies).
pub fn periodogram_hann(x: &[Complex64], dt_yr: f64) -> Result<(Vec<f64>, Vec<f64>)> {
    check(x, dt_yr, 2)?;
    let n = x.len();
    let mean = x.iter().sum::<Complex64>() / n as f64;
    let w: Vec<f64> = (0..n)
        .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / n as f64).cos())
        .collect();
    let mut buf: Vec<Complex64> = x.iter().zip(&w).map(|(z, wi)| (z - mean) * *wi).collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let fs = 1.0 / dt_yr;
    let s2: f64 = w.iter().map(|v| v * v).sum();
    let power = buf.iter().map(|z| z.norm_sqr() / (fs * s2)).collect();
    let freq = fftfreq(n, dt_yr)
        .into_iter()
        .map(|f| f * 2.0 * PI * ARCSEC_PER_RAD)
        .collect();
    Ok((freq, power))
}

/// Windowed projection `phi(w) = sum y_n chi_n e^{-i w t_n} / sum chi_n` and its derivative
/// in `w`.
struct Projector<'a> {
    t: &'a [f64],
    chi: &'a [f64],
    norm: f64,
}

impl Projector<'_> {
    fn phi_and_deriv(&self, y: &[Complex64], w: f64) -> (Complex64, Complex64) {
        let mut s = Complex64::new(0.0, 0.0);
        let mut d = Complex64::new(0.0, 0.0);
        for ((yn, &tn), &cn) in y.iter().zip(self.t).zip(self.chi) {
            let (sn, cs) = (w * tn).sin_cos();
            let term = yn * Complex64::new(cs, -sn) * cn;
            s += term;
            d += term * Complex64::new(0.0, -tn);
        }
        (s / self.norm, d / self.norm)
    }

    /// d|phi|^2/dw.
    fn slope(&self, y: &[Complex64], w: f64) -> f64 {
        let (p, dp) = self.phi_and_deriv(y, w);
        2.0 * (p.conj() * dp).re
    }

    fn power(&self, y: &[Complex64], w: f64) -> f64 {
        self.phi_and_deriv(y, w).0.norm_sqr()
    }

    /// The local maximum of |phi(w)|^2 in [lo, hi]: root of the slope when it changes sign
    /// from + to - (Illinois-safeguarded secant), else golden-section search.
    fn maximise(&self, y: &[Complex64], lo: f64, hi: f64) -> f64 {
        let (mut a, mut b) = (lo, hi);
        let (mut fa, mut fb) = (self.slope(y, a), self.slope(y, b));
        if fa > 0.0 && fb < 0.0 {
            let mut side = 0i32;
            for _ in 0..200 {
                let mut c = (a * fb - b * fa) / (fb - fa);
                if !(c > a && c < b) {
                    c = 0.5 * (a + b);
                }
                let fc = self.slope(y, c);
                if fc == 0.0 || (b - a) <= 4.0 * f64::EPSILON * c.abs().max(1e-300) {
                    return c;
                }
                if fc > 0.0 {
                    a = c;
                    fa = fc;
                    if side == 1 {
                        fb *= 0.5;
                    }
                    side = 1;
                } else {
                    b = c;
                    fb = fc;
                    if side == -1 {
                        fa *= 0.5;
                    }
                    side = -1;
                }
                if (b - a) <= 4.0 * f64::EPSILON * a.abs().max(b.abs()) {
                    break;
                }
            }
            return 0.5 * (a + b);
        }
        // Golden section on the power.
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut a, mut b) = (lo, hi);
        let mut c = b - g * (b - a);
        let mut d = a + g * (b - a);
        let (mut pc, mut pd) = (self.power(y, c), self.power(y, d));
        for _ in 0..200 {
            if (b - a).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs()) {
                break;
            }
            if pc > pd {
                b = d;
                d = c;
                pd = pc;
                c = b - g * (b - a);
                pc = self.power(y, c);
            } else {
                a = c;
                c = d;
                pc = pd;
                d = a + g * (b - a);
                pd = self.power(y, d);
            }
        }
        0.5 * (a + b)
    }
}

/// Complex exponentials `e^{i w t_n}` for each frequency.
fn basis(t: &[f64], freqs: &[f64]) -> Vec<Vec<Complex64>> {
    freqs
        .iter()
        .map(|&w| {
            t.iter()
                .map(|&tn| {
                    let (s, c) = (w * tn).sin_cos();
                    Complex64::new(c, s)
                })
                .collect()
        })
        .collect()
}

/// Least-squares complex amplitudes of lines at `freqs` (rad/yr) fitted to `x`; `None` when
/// the normal equations are singular (frequencies too close to be separated).
fn fit_amplitudes(x: &[Complex64], t: &[f64], freqs: &[f64]) -> Option<Vec<Complex64>> {
    let m = freqs.len();
    if m == 0 {
        return Some(Vec::new());
    }
    let e = basis(t, freqs);
    // Normal equations G c = b, G_jk = <e_j, e_k>, b_j = <e_j, x>, as a real 2m x 2m system.
    let mut g = DMatrix::<f64>::zeros(2 * m, 2 * m);
    let mut rhs = DVector::<f64>::zeros(2 * m);
    for j in 0..m {
        for k in 0..m {
            let gjk: Complex64 = e[j].iter().zip(&e[k]).map(|(a, b)| a.conj() * b).sum();
            g[(j, k)] = gjk.re;
            g[(j, m + k)] = -gjk.im;
            g[(m + j, k)] = gjk.im;
            g[(m + j, m + k)] = gjk.re;
        }
        let bj: Complex64 = e[j].iter().zip(x).map(|(a, b)| a.conj() * b).sum();
        rhs[j] = bj.re;
        rhs[m + j] = bj.im;
    }
    let sol = g.lu().solve(&rhs)?;
    if sol.iter().any(|v| !v.is_finite()) {
        return None;
    }
    Some((0..m).map(|j| Complex64::new(sol[j], sol[m + j])).collect())
}

fn subtract(
    x: &[Complex64],
    t: &[f64],
    freqs: &[f64],
    amps: &[Complex64],
    skip: Option<usize>,
) -> Vec<Complex64> {
    let mut y = x.to_vec();
    for (j, (&w, &c)) in freqs.iter().zip(amps).enumerate() {
        if Some(j) == skip {
            continue;
        }
        for (yn, &tn) in y.iter_mut().zip(t) {
            let (s, co) = (w * tn).sin_cos();
            *yn -= c * Complex64::new(co, s);
        }
    }
    y
}

/// Refinement passes over all lines after the search.
const REFINE_PASSES: usize = 4;
/// Zero-padding factor of the coarse FFT.
const PAD: usize = 4;
/// The least separation of two lines, in units of the resolution `2 pi / T` of the span `T`:
/// the half-width of the main lobe of the window `1 - cos(2 pi t / T)` (its transform's first
/// zeros lie at +-2 resolutions). Two lines closer than that are not resolved (Laskar 1993,
/// Physica D 67, 257, Sect. 3): the feature found there is mostly the leakage of the line
/// already fitted, and fitting it as a line makes the fit ill-conditioned and moves the
/// leading line with the number of lines asked for. The search skips that neighbourhood and
/// goes on to the next resolved line.
pub const MIN_LINE_SEPARATION_RESOLUTIONS: f64 = 2.0;

/// Candidate peaks tried per line before the search gives up ([`next_line`]).
const MAX_CANDIDATES: usize = 8;

/// The next line of the search: the highest local maxima of the padded power `buf` (FFT
/// order, bin width `dw_grid`) lying at least `min_sep` from every line in `freqs`, tried in
/// decreasing power with `refine` (which maximises the projection near a bin and fits the
/// amplitudes); the first refined frequency that stays resolved wins. Leakage skirts of the
/// lines already fitted are monotonic and so never local maxima.
fn next_line(
    buf: &[Complex64],
    dw_grid: f64,
    min_sep: f64,
    freqs: &[f64],
    mut refine: impl FnMut(f64) -> Option<(f64, Vec<Complex64>)>,
) -> Option<(f64, Vec<Complex64>)> {
    let m = buf.len();
    let bin_w = |k: usize| {
        let kk = if k < m / 2 {
            k as f64
        } else {
            k as f64 - m as f64
        };
        kk * dw_grid
    };
    let unresolved = |w: f64| freqs.iter().any(|&f| (f - w).abs() < min_sep);
    let p = |k: usize| buf[k % m].norm_sqr();
    let mut cand: Vec<(usize, f64)> = (0..m)
        .filter(|&k| p(k) >= p(k + m - 1) && p(k) >= p(k + 1) && p(k) > 0.0)
        .filter(|&k| !unresolved(bin_w(k)))
        .map(|k| (k, p(k)))
        .collect();
    cand.sort_by(|a, b| b.1.total_cmp(&a.1));
    cand.into_iter()
        .take(MAX_CANDIDATES)
        .filter_map(|(k, _)| refine(bin_w(k)))
        .find(|(w, _)| !unresolved(*w))
}

/// The `n_peaks` leading spectral lines of `x` (sampled every `dt_yr` years), found by NAFF
/// (module documentation), sorted by decreasing amplitude. The search skips features within
/// two resolutions `2 pi / T` of a line already found ([`MIN_LINE_SEPARATION_RESOLUTIONS`]), so
/// asking for more lines does not move the leading ones beyond the leakage of the lines
/// added; fewer lines are returned when the residual vanishes or no resolved line is left.
/// Needs at least 8 samples.
pub fn frequency_analysis(x: &[Complex64], dt_yr: f64, n_peaks: usize) -> Result<Vec<Peak>> {
    check(x, dt_yr, 8)?;
    let n = x.len();
    let t: Vec<f64> = (0..n).map(|i| i as f64 * dt_yr).collect();
    let span = (n - 1) as f64 * dt_yr;
    let chi: Vec<f64> = t
        .iter()
        .map(|&tn| 1.0 - (2.0 * PI * tn / span).cos())
        .collect();
    let proj = Projector {
        t: &t,
        chi: &chi,
        norm: chi.iter().sum(),
    };
    let m_fft = (PAD * n).next_power_of_two();
    let dw_grid = 2.0 * PI / (m_fft as f64 * dt_yr);
    let min_sep = MIN_LINE_SEPARATION_RESOLUTIONS * 2.0 * PI / span;
    let fft = FftPlanner::new().plan_fft_forward(m_fft);
    let scale0 = x.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let mut freqs: Vec<f64> = Vec::new();
    let mut amps: Vec<Complex64> = Vec::new();
    let mut resid = x.to_vec();
    while freqs.len() < n_peaks {
        // Coarse peak of the windowed residual.
        let mut buf = vec![Complex64::new(0.0, 0.0); m_fft];
        for i in 0..n {
            buf[i] = resid[i] * chi[i];
        }
        fft.process(&mut buf);
        let Some((w, c)) = next_line(&buf, dw_grid, min_sep, &freqs, |w| {
            let w = proj.maximise(&resid, w - dw_grid, w + dw_grid);
            let mut trial = freqs.clone();
            trial.push(w);
            fit_amplitudes(x, &t, &trial).map(|c| (w, c))
        }) else {
            break;
        };
        if c.last().is_none_or(|z| z.norm() <= 1e-14 * scale0) {
            break;
        }
        freqs.push(w);
        amps = c;
        resid = subtract(x, &t, &freqs, &amps, None);
    }
    if freqs.is_empty() {
        return Ok(Vec::new());
    }
    // Re-refine each frequency with the other lines removed. A pass whose fit turns singular
    // (two lines drifting onto each other) is undone and refinement stops there.
    for _ in 0..REFINE_PASSES {
        let saved = freqs.clone();
        for j in 0..freqs.len() {
            let y = subtract(x, &t, &freqs, &amps, Some(j));
            let half = 0.5 * dw_grid;
            freqs[j] = proj.maximise(&y, freqs[j] - half, freqs[j] + half);
        }
        match fit_amplitudes(x, &t, &freqs) {
            Some(c) => amps = c,
            None => {
                freqs = saved;
                break;
            }
        }
    }
    let mut peaks: Vec<Peak> = freqs
        .iter()
        .zip(&amps)
        .map(|(&w, c)| Peak {
            freq_arcsec_yr: w * ARCSEC_PER_RAD,
            amplitude: c.norm(),
            phase_rad: c.arg(),
        })
        .collect();
    peaks.sort_by(|a, b| b.amplitude.total_cmp(&a.amplitude));
    Ok(peaks)
}

/// The series of one body a spectrum is taken of ([`body_spectrum`]): the columns of a run's
/// `<body>.csv` (or of a run held in memory) by name.
#[derive(Debug, Clone, Copy)]
pub struct BodySeriesColumns<'a> {
    /// Output times (yr), uniformly spaced, increasing or (a backward run) decreasing.
    pub time_yr: &'a [f64],
    /// p = sin(i/2) sin(Omega) (seed paper Eq. 3).
    pub p: &'a [f64],
    /// q = sin(i/2) cos(Omega) (seed paper Eq. 4).
    pub q: &'a [f64],
    /// Obliquity (deg), for a spin body.
    pub obliquity_deg: Option<&'a [f64]>,
    /// Precession angle psi (deg), for a spin body.
    pub precession_angle_deg: Option<&'a [f64]>,
    /// Precession rate R(eps) (arcsec/yr), for a spin body.
    pub precession_rate_arcsec_yr: Option<&'a [f64]>,
}

/// One line of a body's spectrum ([`body_spectrum`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SpectrumLine {
    /// `"zeta+i*xi"` (obliquity variables), `"q+i*p"` (inclination), or
    /// `"R(obliquity_min)"` / `"R(obliquity_max)"` (the precession rate at the obliquity's
    /// extremes; no rank, no amplitude).
    pub series: &'static str,
    /// Rank of the line in its series, 1 = strongest.
    pub rank: Option<usize>,
    /// Signed frequency (arcsec/yr).
    pub freq_arcsec_yr: f64,
    /// Amplitude (of sin(eps) for zeta + i xi, of sin(i/2) for q + i p).
    pub amplitude: Option<f64>,
    /// Period 1296000 / frequency (yr).
    pub period_yr: f64,
}

/// Minimum number of rows for a spectrum.
pub const SPECTRUM_MIN_ROWS: usize = 16;

/// The leading `n_peaks` lines (NAFF, Hann window; [`frequency_analysis`]) of zeta + i xi =
/// sin(eps) exp(i psi) (if the body has a spin) and q + i p, then R(eps) at the obliquity's
/// minimum and maximum. Each line needs about four samples to be told from its
/// neighbours: `n_peaks` above a quarter of the rows is lowered to that; the second value
/// returned is the number of lines per series used. `label` names the series in errors
/// (a file, "the run").
pub fn body_spectrum(
    s: &BodySeriesColumns,
    n_peaks: usize,
    label: &str,
) -> Result<(Vec<SpectrumLine>, usize)> {
    let n = s.time_yr.len();
    if n < SPECTRUM_MIN_ROWS {
        return Err(Error::Argument(format!(
            "{label}: {n} rows are too few for a spectrum (at least {SPECTRUM_MIN_ROWS})"
        )));
    }
    let n_peaks = n_peaks.min(n / 4);
    if n_peaks == 0 {
        return Err(Error::Usage(
            "the number of lines must be at least 1".into(),
        ));
    }
    let dt = s.time_yr[1] - s.time_yr[0];
    let uniform = s
        .time_yr
        .windows(2)
        .all(|w| ((w[1] - w[0]) - dt).abs() <= 1e-6 * dt.abs());
    if !uniform {
        return Err(Error::Argument(format!(
            "{label}: the time column is not uniformly sampled (the last row of a run whose \
             length is not a multiple of output_years breaks the grid; choose a multiple)"
        )));
    }
    let mut out = Vec::new();
    let mut emit = |series: &'static str, x: Vec<Complex64>| -> Result<()> {
        // Backward runs: time decreasing; reverse so that frequencies keep their sign.
        let (x, step) = if dt < 0.0 {
            (x.into_iter().rev().collect::<Vec<_>>(), -dt)
        } else {
            (x, dt)
        };
        for (k, pk) in frequency_analysis(&x, step, n_peaks)?.iter().enumerate() {
            out.push(SpectrumLine {
                series,
                rank: Some(k + 1),
                freq_arcsec_yr: pk.freq_arcsec_yr,
                amplitude: Some(pk.amplitude),
                period_yr: 1_296_000.0 / pk.freq_arcsec_yr,
            });
        }
        Ok(())
    };
    if let (Some(obl), Some(psi)) = (s.obliquity_deg, s.precession_angle_deg) {
        let z = obl.iter().zip(psi).map(|(o, p)| {
            let (so, sp) = (o.to_radians().sin(), p.to_radians());
            Complex64::new(so * sp.cos(), so * sp.sin())
        });
        emit("zeta+i*xi", z.collect())?;
    }
    let qp = s.q.iter().zip(s.p).map(|(q, p)| Complex64::new(*q, *p));
    emit("q+i*p", qp.collect())?;
    if let (Some(obl), Some(rate)) = (s.obliquity_deg, s.precession_rate_arcsec_yr) {
        let (imin, imax) = obl.iter().enumerate().fold((0, 0), |(a, b), (i, &o)| {
            (
                if o < obl[a] { i } else { a },
                if o > obl[b] { i } else { b },
            )
        });
        for (series, i) in [("R(obliquity_min)", imin), ("R(obliquity_max)", imax)] {
            out.push(SpectrumLine {
                series,
                rank: None,
                freq_arcsec_yr: rate[i],
                amplitude: None,
                period_yr: 1_296_000.0 / rate[i],
            });
        }
    }
    Ok((out, n_peaks))
}

/// Zero-padded (8x, at least 2^15 points) Hann periodogram of a complex series, as
/// [`periodogram_hann`] (mean removed, periodic Hann window,
/// density scaling) evaluated on a grid 8 times finer: returns (frequency arcsec/yr sorted
/// ascending, log10 power; `dir` = -1 for a backward run turns the frequencies' sign back).
/// The comparison's spectra figures draw it.
pub fn padded_periodogram(z: &[Complex64], dt_yr: f64, dir: f64) -> Vec<(f64, f64)> {
    let n = z.len();
    if n < 2 {
        return Vec::new();
    }
    let mean = z.iter().sum::<Complex64>() / n as f64;
    let w: Vec<f64> = (0..n)
        .map(|i| 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / n as f64).cos())
        .collect();
    // At least 2^15 points, so that short runs still give smooth curves.
    let m = (8 * n).max(1usize << 15).next_power_of_two();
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
            let f = dir * kk / (m as f64 * dt_yr) * crate::constants::ARCSEC_PER_CYCLE;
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
