//! Laplace-Lagrange secular theory (2nd order in e and sin(i/2)), explicit in time.
//!
//! Method (Murray & Dermott 1999, Sect. 7.2-7.4, Eqs. 7.128-7.131; seed paper Sect. 2.1):
//! the secular disturbing function truncated at 2nd order gives the linear system
//! `dh_j/dt = sum_k A_jk k_k`, `dk_j/dt = -sum_k A_jk h_k`,
//! `dp_j/dt = sum_k B_jk q_k`, `dq_j/dt = -sum_k B_jk p_k`, with
//! - `A_jj = n_j/4 sum_{k != j} m_k/(M* + m_j) alpha_jk abar_jk b_{3/2}^(1)(alpha_jk) + delta_R,j`,
//! - `A_jk = -n_j/4 m_k/(M* + m_j) alpha_jk abar_jk b_{3/2}^(2)(alpha_jk)`,
//! - `B_jj = -n_j/4 sum_{k != j} m_k/(M* + m_j) alpha_jk abar_jk b_{3/2}^(1)(alpha_jk)`,
//! - `B_jk = +n_j/4 m_k/(M* + m_j) alpha_jk abar_jk b_{3/2}^(1)(alpha_jk)`,
//!
//! where `alpha_jk = min(a_j, a_k)/max(a_j, a_k)`, `abar_jk = alpha_jk` for an outer perturber
//! and 1 for an inner one, `n_j = sqrt(G (M* + m_j)/a_j^3)`, and
//! `delta_R = 3 n^3 a^2 / (c^2 (1 - e^2))` (seed paper Eq. 11, Laskar 1986) for each body with
//! `gr = true` (e at the start). The solution is
//! `h_j = sum_i e_ji sin(g_i t + beta_i)`, `k_j = sum_i e_ji cos(g_i t + beta_i)` (and p, q
//! with `s_i`, `gamma_i`), where `g_i`, `s_i` are the eigenvalues of A and B and the
//! eigenvectors are scaled to the initial h, k, p, q.
//!
//! Validity: small e and i (the error of the frequencies is O(e^2, i^2)), no mean-motion
//! resonance; no great-inequality terms (Jupiter-Saturn's g5, g6, s6 in the solar system).
//!
//! Modes are numbered so that mode i is the eigenvector dominated by body i (innermost
//! first): an assignment maximising the product of the normalised components |v_ji| over
//! all bodies (exhaustive for up to 8 bodies, greedy beyond).

use nalgebra::{DMatrix, DVector};

use super::history::{OrbitHistory, OrbitSample};
use super::laplace::laplace_coefficient;
use crate::constants::{C_AU_YR, G_AU3_MSUN_YR2};
use crate::error::{Error, Result};
use crate::system::System;

/// Inputs of the Laplace-Lagrange solution (innermost first).
#[derive(Debug, Clone)]
pub struct LlInput {
    /// Mass of the star, Msun.
    pub star_mass_msun: f64,
    /// Masses of the bodies, Msun.
    pub masses_msun: Vec<f64>,
    /// Semi-major axes, au.
    pub a_au: Vec<f64>,
    /// Initial (h, k, p, q) per body.
    pub hkpq: Vec<[f64; 4]>,
    /// Per body: add the GR apsidal term to A's diagonal.
    pub gr: Vec<bool>,
}

impl LlInput {
    /// From a prepared system (its frame, its semi-major axes).
    pub fn from_system(sys: &System) -> LlInput {
        LlInput {
            star_mass_msun: sys.star_mass_msun,
            masses_msun: sys.bodies.iter().map(|b| b.mass_msun).collect(),
            a_au: sys.bodies.iter().map(|b| b.elements.a_au).collect(),
            hkpq: sys.bodies.iter().map(|b| b.elements.hkpq()).collect(),
            gr: sys.bodies.iter().map(|b| b.gr).collect(),
        }
    }
}

/// Mean motion sqrt(G (M* + m)/a^3), rad/yr.
pub fn mean_motion_rad_yr(star_mass_msun: f64, mass_msun: f64, a_au: f64) -> f64 {
    (G_AU3_MSUN_YR2 * (star_mass_msun + mass_msun) / (a_au * a_au * a_au)).sqrt()
}

/// GR apsidal precession rate delta_R = 3 n^3 a^2 / (c^2 (1 - e^2)), rad/yr (seed paper Eq. 11).
pub fn gr_apsidal_rate_rad_yr(n_rad_yr: f64, a_au: f64, e: f64) -> f64 {
    3.0 * n_rad_yr.powi(3) * a_au * a_au / (C_AU_YR * C_AU_YR * (1.0 - e * e))
}

/// The Laplace-Lagrange A and B matrices (rad/yr), Murray & Dermott 7.128-7.131.
pub fn ll_matrices(inp: &LlInput) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = inp.a_au.len();
    let mut a = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, n);
    for j in 0..n {
        let nj = mean_motion_rad_yr(inp.star_mass_msun, inp.masses_msun[j], inp.a_au[j]);
        for k in 0..n {
            if k == j {
                continue;
            }
            let (alpha, abar) = if inp.a_au[j] < inp.a_au[k] {
                let al = inp.a_au[j] / inp.a_au[k];
                (al, al)
            } else {
                (inp.a_au[k] / inp.a_au[j], 1.0)
            };
            let c = 0.25 * nj * inp.masses_msun[k] / (inp.star_mass_msun + inp.masses_msun[j])
                * alpha
                * abar;
            let b1 = laplace_coefficient(1.5, 1, alpha);
            let b2 = laplace_coefficient(1.5, 2, alpha);
            a[(j, j)] += c * b1;
            a[(j, k)] = -c * b2;
            b[(j, j)] -= c * b1;
            b[(j, k)] = c * b1;
        }
        if inp.gr[j] {
            let [h, k, _, _] = inp.hkpq[j];
            a[(j, j)] += gr_apsidal_rate_rad_yr(nj, inp.a_au[j], h.hypot(k));
        }
    }
    (a, b)
}

/// One eigen-problem's solution: frequencies, unit eigenvectors, amplitudes, phases.
#[derive(Debug, Clone)]
pub struct Modes {
    /// Eigenfrequencies, rad/yr; mode i is dominated by body i.
    pub freq_rad_yr: Vec<f64>,
    /// Scaled eigenvectors: column i, row j = body j's signed amplitude in mode i.
    pub vectors: DMatrix<f64>,
    /// Phases beta_i (or gamma_i), rad.
    pub phase: Vec<f64>,
}

impl Modes {
    fn value(&self, body: usize, t: f64) -> (f64, f64, f64, f64) {
        // Returns (sin-part, cos-part, d sin/dt, d cos/dt).
        let mut s = 0.0;
        let mut c = 0.0;
        let mut ds = 0.0;
        let mut dc = 0.0;
        for i in 0..self.freq_rad_yr.len() {
            let amp = self.vectors[(body, i)];
            let w = self.freq_rad_yr[i];
            let (sn, cs) = (w * t + self.phase[i]).sin_cos();
            s += amp * sn;
            c += amp * cs;
            ds += amp * w * cs;
            dc -= amp * w * sn;
        }
        (s, c, ds, dc)
    }
}

/// The Laplace-Lagrange solution of a system.
#[derive(Debug, Clone)]
pub struct LaplaceLagrange {
    /// The inputs.
    pub input: LlInput,
    /// A matrix, rad/yr.
    pub a_matrix: DMatrix<f64>,
    /// B matrix, rad/yr.
    pub b_matrix: DMatrix<f64>,
    /// Eccentricity modes (g_i).
    pub ecc: Modes,
    /// Inclination modes (s_i).
    pub inc: Modes,
}

/// The eigen-decomposition of a Laplace-Lagrange matrix by the general solver (eigenvalues)
/// and a polished null vector of `M - lambda I` per eigenvalue (no symmetry assumed).
pub fn eigen_decompose(m: &DMatrix<f64>, what: &str) -> Result<(Vec<f64>, DMatrix<f64>)> {
    let n = m.nrows();
    let vals = m.clone().eigenvalues().ok_or_else(|| Error::Physics {
        context: "Laplace-Lagrange".into(),
        message: format!("the {what} matrix has complex eigenvalues (not a valid secular system)"),
    })?;
    let scale = m.amax().max(f64::MIN_POSITIVE);
    let mut vecs = DMatrix::zeros(n, n);
    for (i, &lam) in vals.iter().enumerate() {
        // Null vector of (M - lambda I): right singular vector of the smallest singular value,
        // then two steps of inverse iteration to polish it.
        let shifted = m - DMatrix::identity(n, n) * lam;
        let svd = shifted.clone().svd(false, true);
        let vt = svd.v_t.ok_or_else(|| Error::Physics {
            context: "Laplace-Lagrange".into(),
            message: "SVD failed".into(),
        })?;
        let (imin, _) =
            svd.singular_values
                .iter()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |acc, (k, &s)| if s < acc.1 { (k, s) } else { acc },
                );
        let mut v: DVector<f64> = vt.row(imin).transpose();
        let pert = DMatrix::identity(n, n) * (scale * 1e-13 + lam.abs() * 1e-13);
        if let Some(lu) = (shifted + pert).lu().try_inverse() {
            for _ in 0..2 {
                let w = &lu * &v;
                let nw = w.norm();
                if nw.is_finite() && nw > 0.0 {
                    v = w / nw;
                }
            }
        }
        let nv = v.norm();
        vecs.set_column(i, &(v / nv));
    }
    Ok((vals.iter().copied().collect(), vecs))
}

/// Assigns modes to bodies: returns `order[body] = mode index`.
fn assign_modes(vecs: &DMatrix<f64>) -> Vec<usize> {
    let n = vecs.nrows();
    // score[(body, mode)] = log of |v| normalised by the column's largest |v|.
    let mut score = DMatrix::zeros(n, n);
    for i in 0..n {
        let col = vecs.column(i);
        let mx = col.amax().max(f64::MIN_POSITIVE);
        for j in 0..n {
            score[(j, i)] = (col[j].abs() / mx).max(1e-300).ln();
        }
    }
    if n <= 8 {
        let mut best = (f64::NEG_INFINITY, (0..n).collect::<Vec<_>>());
        let mut perm: Vec<usize> = (0..n).collect();
        permute(&mut perm, 0, &score, &mut best);
        best.1
    } else {
        let mut order = vec![usize::MAX; n];
        let mut used = vec![false; n];
        let mut cells: Vec<(f64, usize, usize)> = Vec::new();
        for j in 0..n {
            for i in 0..n {
                cells.push((score[(j, i)], j, i));
            }
        }
        cells.sort_by(|a, b| b.0.total_cmp(&a.0));
        for (_, j, i) in cells {
            if order[j] == usize::MAX && !used[i] {
                order[j] = i;
                used[i] = true;
            }
        }
        order
    }
}

fn permute(perm: &mut Vec<usize>, k: usize, score: &DMatrix<f64>, best: &mut (f64, Vec<usize>)) {
    let n = perm.len();
    if k == n {
        let s: f64 = (0..n).map(|j| score[(j, perm[j])]).sum();
        if s > best.0 {
            *best = (s, perm.clone());
        }
        return;
    }
    for i in k..n {
        perm.swap(k, i);
        permute(perm, k + 1, score, best);
        perm.swap(k, i);
    }
}

/// Systems above this many bodies are solved through the symmetric form of the matrices
/// ([`eigen_decompose_symmetric`], O(N^3) once); smaller ones by the general eigen-solver
/// with a null-vector per eigenvalue ([`eigen_decompose`], O(N^4): 300 bodies took 27 s).
pub const SYMMETRIC_SOLVER_ABOVE: usize = 16;

/// The eigen-decomposition of a Laplace-Lagrange matrix `M` through its symmetric form:
/// with `d_j = m_j (M* + m_j) / (n_j a_j)`, `d_j M_jk = d_k M_kj` (Murray & Dermott 7.128-7.131:
/// the off-diagonal factor `n_j m_k / (M* + m_j) alpha alpha-bar` obeys it), so
/// `S = D^(1/2) M D^(-1/2)` is symmetric with the eigenvalues of `M`, and the eigenvectors of
/// `M` are `D^(-1/2)` times those of `S` (normalised). The GR terms are diagonal and keep the
/// symmetry.
pub fn eigen_decompose_symmetric(m: &DMatrix<f64>, d: &[f64]) -> Result<(Vec<f64>, DMatrix<f64>)> {
    let n = m.nrows();
    let sq: Vec<f64> = d.iter().map(|x| x.sqrt()).collect();
    let mut s = DMatrix::zeros(n, n);
    for j in 0..n {
        for k in 0..n {
            s[(j, k)] = sq[j] / sq[k] * m[(j, k)];
        }
    }
    let s = (&s + s.transpose()) * 0.5;
    let eig = nalgebra::SymmetricEigen::new(s);
    let mut vecs = DMatrix::zeros(n, n);
    for i in 0..n {
        let mut v: DVector<f64> = eig.eigenvectors.column(i).clone_owned();
        for j in 0..n {
            v[j] /= sq[j];
        }
        let nv = v.norm();
        if !(nv.is_finite() && nv > 0.0) {
            return Err(Error::Physics {
                context: "Laplace-Lagrange".into(),
                message: "a degenerate eigenvector".into(),
            });
        }
        vecs.set_column(i, &(v / nv));
    }
    Ok((eig.eigenvalues.iter().copied().collect(), vecs))
}

fn build_modes(
    m: &DMatrix<f64>,
    weights: &[f64],
    x0: &[f64],
    y0: &[f64],
    what: &str,
) -> Result<Modes> {
    let n = m.nrows();
    let (vals, vecs) = if n > SYMMETRIC_SOLVER_ABOVE {
        eigen_decompose_symmetric(m, weights)?
    } else {
        eigen_decompose(m, what)?
    };
    let order = assign_modes(&vecs);
    let mut freq = vec![0.0; n];
    let mut v = DMatrix::zeros(n, n);
    for (body, &mode) in order.iter().enumerate() {
        freq[body] = vals[mode];
        let mut col = vecs.column(mode).clone_owned();
        // Sign convention: the dominant body's component positive.
        if col[body] < 0.0 {
            col = -col;
        }
        v.set_column(body, &col);
    }
    // Scale to initial conditions: x0 = V (S sin phase), y0 = V (S cos phase).
    let lu = v.clone().lu();
    let xs = lu
        .solve(&DVector::from_column_slice(x0))
        .ok_or_else(|| Error::Physics {
            context: "Laplace-Lagrange".into(),
            message: format!("the {what} eigenvectors are degenerate"),
        })?;
    let ys = lu
        .solve(&DVector::from_column_slice(y0))
        .unwrap_or_else(|| xs.clone());
    let mut phase = vec![0.0; n];
    for i in 0..n {
        let s = xs[i].hypot(ys[i]);
        phase[i] = xs[i].atan2(ys[i]);
        for j in 0..n {
            v[(j, i)] *= s;
        }
    }
    Ok(Modes {
        freq_rad_yr: freq,
        vectors: v,
        phase,
    })
}

impl LaplaceLagrange {
    /// Solves the Laplace-Lagrange problem for `inp`.
    pub fn new(inp: LlInput) -> Result<Self> {
        let n = inp.a_au.len();
        if n == 0 {
            return Err(Error::Physics {
                context: "Laplace-Lagrange".into(),
                message: "no bodies".into(),
            });
        }
        let (a, b) = ll_matrices(&inp);
        let h: Vec<f64> = inp.hkpq.iter().map(|x| x[0]).collect();
        let k: Vec<f64> = inp.hkpq.iter().map(|x| x[1]).collect();
        let p: Vec<f64> = inp.hkpq.iter().map(|x| x[2]).collect();
        let q: Vec<f64> = inp.hkpq.iter().map(|x| x[3]).collect();
        let d: Vec<f64> = (0..n)
            .map(|j| {
                let m = inp.masses_msun[j];
                let nj = mean_motion_rad_yr(inp.star_mass_msun, m, inp.a_au[j]);
                m * (inp.star_mass_msun + m) / (nj * inp.a_au[j])
            })
            .collect();
        let ecc = build_modes(&a, &d, &h, &k, "A")?;
        let inc = build_modes(&b, &d, &p, &q, "B")?;
        Ok(LaplaceLagrange {
            input: inp,
            a_matrix: a,
            b_matrix: b,
            ecc,
            inc,
        })
    }

    /// From a prepared system.
    pub fn from_system(sys: &System) -> Result<Self> {
        Self::new(LlInput::from_system(sys))
    }

    /// Number of bodies.
    pub fn len(&self) -> usize {
        self.input.a_au.len()
    }

    /// True for an empty system (never, once built).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The fastest secular rate, max over the modes of |g_i| and |s_i| (rad/yr): it sets the
    /// shortest secular period (N-body averaging blocks, stored-orbit nodes).
    pub fn fastest_rate_rad_yr(&self) -> f64 {
        self.ecc
            .freq_rad_yr
            .iter()
            .chain(&self.inc.freq_rad_yr)
            .fold(0.0f64, |m, w| m.max(w.abs()))
    }

    /// g_i in arcsec/yr.
    pub fn g_arcsec_yr(&self) -> Vec<f64> {
        self.ecc
            .freq_rad_yr
            .iter()
            .map(|x| crate::constants::rad_yr_to_arcsec_yr(*x))
            .collect()
    }

    /// s_i in arcsec/yr.
    pub fn s_arcsec_yr(&self) -> Vec<f64> {
        self.inc
            .freq_rad_yr
            .iter()
            .map(|x| crate::constants::rad_yr_to_arcsec_yr(*x))
            .collect()
    }

    /// Body `body`'s eccentricity amplitude in mode `mode` (|e_ji|).
    pub fn ecc_amplitude(&self, body: usize, mode: usize) -> f64 {
        self.ecc.vectors[(body, mode)].abs()
    }

    /// Body `body`'s inclination amplitude in mode `mode`, rad: the amplitude of
    /// sin(i/2) converted to an angle, 2 asin(|I_ji|).
    pub fn inc_amplitude_rad(&self, body: usize, mode: usize) -> f64 {
        2.0 * self.inc.vectors[(body, mode)].abs().min(1.0).asin()
    }

    /// (h, k, p, q) of `body` at `t_yr`.
    pub fn hkpq(&self, body: usize, t_yr: f64) -> [f64; 4] {
        let (h, k, _, _) = self.ecc.value(body, t_yr);
        let (p, q, _, _) = self.inc.value(body, t_yr);
        [h, k, p, q]
    }

    /// d(h, k, p, q)/dt of `body` at `t_yr`, 1/yr.
    pub fn hkpq_dot(&self, body: usize, t_yr: f64) -> [f64; 4] {
        let (_, _, dh, dk) = self.ecc.value(body, t_yr);
        let (_, _, dp, dq) = self.inc.value(body, t_yr);
        [dh, dk, dp, dq]
    }

    /// Weights m_j n_j a_j^2 that make A and B symmetric (Msun au^2/yr).
    pub fn amd_weights(&self) -> Vec<f64> {
        let inp = &self.input;
        (0..self.len())
            .map(|j| {
                inp.masses_msun[j]
                    * mean_motion_rad_yr(inp.star_mass_msun, inp.masses_msun[j], inp.a_au[j])
                    * inp.a_au[j]
                    * inp.a_au[j]
            })
            .collect()
    }

    /// The quadratic angular momentum deficit that LL2 conserves exactly:
    /// sum_j w_j (h^2 + k^2)/2 + 2 w_j (p^2 + q^2), with w_j = m_j n_j a_j^2
    /// (the 2nd-order expansion of sum_j Lambda_j (1 - sqrt(1 - e^2) cos i)).
    pub fn quadratic_amd(&self, t_yr: f64) -> f64 {
        let w = self.amd_weights();
        (0..self.len())
            .map(|j| {
                let [h, k, p, q] = self.hkpq(j, t_yr);
                w[j] * (0.5 * (h * h + k * k) + 2.0 * (p * p + q * q))
            })
            .sum()
    }
}

impl OrbitHistory for LaplaceLagrange {
    fn n_bodies(&self) -> usize {
        self.len()
    }

    fn sample(&mut self, body: usize, t_yr: f64) -> Result<OrbitSample> {
        let [h, k, p, q] = self.hkpq(body, t_yr);
        let [_, _, dp, dq] = self.hkpq_dot(body, t_yr);
        Ok(OrbitSample {
            a_au: self.input.a_au[body],
            h,
            k,
            p,
            q,
            dpdt_per_yr: dp,
            dqdt_per_yr: dq,
        })
    }
}
