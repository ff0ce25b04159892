//! The 4th-order secular model (DISTORB "RD4"): Lagrange's equations with the 4th-order
//! secular disturbing function, integrated by an adaptive embedded Runge-Kutta.
//!
//! Equations: seed paper Eqs. 5-8 (Lagrange's equations in h, k, p, q, secular part only)
//! with `R = (mu'/a') R_D` on the inner body and `R' = (mu/a') R_D` on the outer body of every
//! pair, `R_D = D0.1 + ... + D0.16` (seed paper Appendix; [`super::disturbing`]); GR apsidal
//! terms `dh/dt += delta_R k`, `dk/dt -= delta_R h` (Eqs. 9-11) for each body with `gr`.
//! Semi-major axes are constant (secular theory).
//!
//! Integrator: Dormand-Prince 8(5,3) with dense output ([`crate::integrate::dop853`];
//! [`RD4_METHOD`]); relative tolerance `[run] tolerance` (default 1e-10) and absolute
//! tolerance `1e-3 * tolerance` (h, k, p, q are O(0.01-0.3)). Unlike the fixed-step RK4 of
//! the reference code, the step follows the fastest secular frequency automatically. At
//! tolerance 1e-10 on Kepler-62 A it takes 7.7x fewer steps than Dormand-Prince 5(4)
//! (95 000 vs 735 000 per Myr), 3x fewer right-hand sides, and is 27x more accurate
//! (`examples/bench_secular.rs`).
//!
//! Right-hand side: the pairs' gradients are evaluated eight at a time (`PairBlock`: the
//! f1..f26 and the elements of eight pairs lane by lane, one AVX-512 register of `f64`),
//! compiled for AVX-512F, AVX2 or the baseline and chosen at run time; each lane performs
//! the scalar gradient's operations in the same order, and the pairs are added to the
//! bodies in the scalar order, so every version gives the same bits (test
//! `blocked_pairs_equal_the_pair_by_pair_sum_in_every_kernel`). On Kepler-62 A (10 pairs)
//! this made a 1-Myr `milank run` 1.8x cheaper (0.61 -> 0.34 CPU-s, `docs/performance.md`).
//! With AVX-512F and at most 8 bodies, the bodies are on the lanes as well
//! (`orbit::rd4_bodies`: permutes instead of gathers, the bodies' sums and Lagrange's
//! equations in registers), the same bits again: a further 0.31 -> 0.25 CPU-s with the spin.
//!
//! Validity: 4th order in e and sin(i/2) (truncation error O(e^6)); use for e <~ 0.3 and
//! mutual inclinations <~ 20-30 deg, away from mean-motion resonances. [`crate::system::secular_validity_warnings`]
//! says when a case leaves this range.
//!
//! [`Rd4History`] exposes the run as an [`OrbitHistory`]: it advances the integrator lazily
//! as the spin solver asks for later times and keeps only the dense-output segments that may
//! still be asked for, so memory stays bounded on long runs.

use std::collections::VecDeque;

use super::disturbing::{
    rd_gradient, rd_gradient_lanes, Hkpq, PairLanes, SemiMajorAxisFunctions, LANES,
};
use super::history::{OrbitHistory, OrbitSample};
use super::ll2::{gr_apsidal_rate_rad_yr, mean_motion_rad_yr};
use super::rd4_bodies::{BodyPlan, PairBlock};
use crate::constants::G_AU3_MSUN_YR2;
use crate::error::{Error, Result};
use crate::integrate::{DenseSegment, Integrator, Method, OdeSystem, Options};
use crate::system::System;

/// The embedded pair that integrates the 4th-order model.
pub const RD4_METHOD: Method = Method::Dop853;

#[derive(Debug, Clone)]
struct Pair {
    inner: usize,
    outer: usize,
    f: SemiMajorAxisFunctions,
    /// `a_inner / a_outer` at which `f` was computed.
    alpha: f64,
    /// mu_outer / a_outer: R on the inner body = c_inner R_D (au^2/yr^2).
    c_inner: f64,
    /// mu_inner / a_outer.
    c_outer: f64,
}

/// The RD4 equations of motion of a system (state: h, k, p, q per body, innermost first).
#[derive(Debug, Clone)]
pub struct Rd4Model {
    n: usize,
    a_au: Vec<f64>,
    /// n a^2 per body, au^2/yr.
    na2: Vec<f64>,
    /// n^3 a^2 / c^2 factor (times 3) of the GR term per body (0 without GR), rad/yr.
    gr_coeff: Vec<f64>,
    pairs: Vec<Pair>,
    /// The pairs in blocks of [`LANES`], in the order of `pairs` (their f1..f26 copied from
    /// `pairs`: rebuilt when [`Rd4Model::set_semi_major_axes`] recomputes any).
    blocks: Vec<PairBlock>,
    /// Which compiled version of [`Rd4Model::derivatives`] runs.
    kernels: Kernels,
    /// The bodies' side of the [`Kernels::Avx512Bodies`] version (`None` above
    /// [`super::rd4_bodies::MAX_BODIES`] bodies).
    bodies: Option<BodyPlan>,
    /// The star's mass and each body's mass, Msun, and GR flags (kept so that
    /// [`Rd4Model::set_semi_major_axes`] can rebuild the a-dependent factors).
    star_mass_msun: f64,
    masses_msun: Vec<f64>,
    gr: Vec<bool>,
    /// Right-hand-side evaluations so far.
    pub n_rhs: u64,
}

impl PairBlock {
    /// The pairs in blocks of [`LANES`], in their order.
    fn blocks_of(pairs: &[Pair]) -> Vec<PairBlock> {
        pairs
            .chunks(LANES)
            .enumerate()
            .map(|(first, chunk)| {
                let mut b = PairBlock {
                    f: [PairLanes([0.0; LANES]); 27],
                    pair: [0; LANES],
                    inner: [0; LANES],
                    outer: [0; LANES],
                    at_inner: [[0; LANES]; 4],
                    at_outer: [[0; LANES]; 4],
                    c_inner: PairLanes([0.0; LANES]),
                    c_outer: PairLanes([0.0; LANES]),
                    len: chunk.len(),
                };
                for (l, pr) in chunk.iter().enumerate() {
                    for m in 0..27 {
                        b.f[m].0[l] = pr.f.f[m];
                    }
                    b.pair[l] = first * LANES + l;
                    b.inner[l] = pr.inner;
                    b.outer[l] = pr.outer;
                    for c in 0..4 {
                        b.at_inner[c][l] = 4 * pr.inner + c;
                        b.at_outer[c][l] = 4 * pr.outer + c;
                    }
                    b.c_inner.0[l] = pr.c_inner;
                    b.c_outer.0[l] = pr.c_outer;
                }
                b
            })
            .collect()
    }

    /// Copies the pairs' mass factors into the blocks (they change without the functions).
    fn refresh_mass_factors(blocks: &mut [PairBlock], pairs: &[Pair]) {
        for b in blocks {
            for l in 0..b.len {
                b.c_inner.0[l] = pairs[b.pair[l]].c_inner;
                b.c_outer.0[l] = pairs[b.pair[l]].c_outer;
            }
        }
    }

    /// The elements `[h, k, p, q]` of the bodies at `at`, lane by lane, from the state `y`
    /// of the block's model (`y.len() == 4 n`).
    #[inline(always)]
    fn gather(y: &[f64], at: &[[usize; LANES]; 4]) -> [PairLanes; 4] {
        let mut el = [PairLanes([0.0; LANES]); 4];
        for c in 0..4 {
            for l in 0..LANES {
                // SAFETY: `blocks_of` wrote every index as `4 b + c` with `b` a body of the
                // model (or 0), so below `4 n`, and the caller passes `4 n` elements.
                el[c].0[l] = unsafe { *y.get_unchecked(at[c][l]) };
            }
        }
        el
    }
}

/// The instruction set [`Rd4Model::derivatives`] is compiled for, chosen once per model from
/// the CPU (run time). Every version performs the same IEEE operations in the same order, so
/// the results have the same bits on every machine; only the speed differs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kernels {
    /// AVX-512F with the bodies on the lanes as well ([`super::rd4_bodies`]; at most
    /// [`super::rd4_bodies::MAX_BODIES`] bodies).
    Avx512Bodies,
    Avx512,
    Avx2,
    Baseline,
}

impl Kernels {
    /// The fastest version for this CPU and a model with a body plan (`bodies`) or not.
    fn for_cpu(bodies: bool) -> Kernels {
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx512f") {
                return if bodies {
                    Kernels::Avx512Bodies
                } else {
                    Kernels::Avx512
                };
            }
            if std::is_x86_feature_detected!("avx2") {
                return Kernels::Avx2;
            }
        }
        Kernels::Baseline
    }
}

impl Rd4Model {
    /// Builds the model: masses (Msun), semi-major axes (au, strictly increasing), GR flags.
    pub fn new(star_mass_msun: f64, masses_msun: &[f64], a_au: &[f64], gr: &[bool]) -> Self {
        let n = a_au.len();
        let mut na2 = Vec::with_capacity(n);
        let mut gr_coeff = Vec::with_capacity(n);
        for j in 0..n {
            let nj = mean_motion_rad_yr(star_mass_msun, masses_msun[j], a_au[j]);
            na2.push(nj * a_au[j] * a_au[j]);
            gr_coeff.push(if gr[j] {
                gr_apsidal_rate_rad_yr(nj, a_au[j], 0.0)
            } else {
                0.0
            });
        }
        let mut pairs = Vec::new();
        for i in 0..n {
            for j in (i + 1)..n {
                let (inner, outer) = if a_au[i] < a_au[j] { (i, j) } else { (j, i) };
                let alpha = a_au[inner] / a_au[outer];
                pairs.push(Pair {
                    inner,
                    outer,
                    f: SemiMajorAxisFunctions::new(alpha),
                    alpha,
                    c_inner: G_AU3_MSUN_YR2 * masses_msun[outer] / a_au[outer],
                    c_outer: G_AU3_MSUN_YR2 * masses_msun[inner] / a_au[outer],
                });
            }
        }
        let ends: Vec<(usize, usize)> = pairs.iter().map(|p| (p.inner, p.outer)).collect();
        let bodies = BodyPlan::new(n, &ends, &na2, &gr_coeff);
        Rd4Model {
            n,
            a_au: a_au.to_vec(),
            kernels: Kernels::for_cpu(bodies.is_some()),
            bodies,
            na2,
            gr_coeff,
            blocks: PairBlock::blocks_of(&pairs),
            pairs,
            star_mass_msun,
            masses_msun: masses_msun.to_vec(),
            gr: gr.to_vec(),
            n_rhs: 0,
        }
    }

    /// Moves the bodies to the semi-major axes `a_au` (au, in the order of [`Rd4Model::new`],
    /// the same radial order): `n a^2`, the GR coefficients and each pair's mass factors
    /// `mu / a'` follow exactly; a pair's functions f1..f26 are recomputed only when its
    /// `alpha` has moved by `alpha_rel_tol` or more (relative) from the `alpha` they were
    /// computed at (`0`: at every call in which `alpha` changed at all). Returns the number
    /// of pairs whose functions were recomputed. Used by the tidal RD4 orbit
    /// ([`super::rd4_tidal`]); a tide-free run never calls it.
    pub fn set_semi_major_axes(&mut self, a_au: &[f64], alpha_rel_tol: f64) -> usize {
        for j in 0..self.n {
            let nj = mean_motion_rad_yr(self.star_mass_msun, self.masses_msun[j], a_au[j]);
            self.na2[j] = nj * a_au[j] * a_au[j];
            self.gr_coeff[j] = if self.gr[j] {
                gr_apsidal_rate_rad_yr(nj, a_au[j], 0.0)
            } else {
                0.0
            };
        }
        self.a_au.copy_from_slice(a_au);
        if let Some(b) = &mut self.bodies {
            b.set_body_constants(&self.na2, &self.gr_coeff);
        }
        let mut recomputed = 0;
        for pr in &mut self.pairs {
            let (i, o) = (pr.inner, pr.outer);
            pr.c_inner = G_AU3_MSUN_YR2 * self.masses_msun[o] / a_au[o];
            pr.c_outer = G_AU3_MSUN_YR2 * self.masses_msun[i] / a_au[o];
            let alpha = a_au[i] / a_au[o];
            if alpha != pr.alpha && (alpha / pr.alpha - 1.0).abs() >= alpha_rel_tol {
                pr.f = SemiMajorAxisFunctions::new(alpha);
                pr.alpha = alpha;
                recomputed += 1;
            }
        }
        if recomputed > 0 {
            // The blocks hold copies of the pairs' functions...
            self.blocks = PairBlock::blocks_of(&self.pairs);
        } else {
            // ...and of their mass factors, which follow every call.
            PairBlock::refresh_mass_factors(&mut self.blocks, &self.pairs);
        }
        recomputed
    }

    /// From a prepared system.
    pub fn from_system(sys: &System) -> Self {
        let m: Vec<f64> = sys.bodies.iter().map(|b| b.mass_msun).collect();
        let a: Vec<f64> = sys.bodies.iter().map(|b| b.elements.a_au).collect();
        let g: Vec<bool> = sys.bodies.iter().map(|b| b.gr).collect();
        Rd4Model::new(sys.star_mass_msun, &m, &a, &g)
    }

    /// Number of bodies.
    pub fn n_bodies(&self) -> usize {
        self.n
    }

    /// Semi-major axes, au.
    pub fn a_au(&self) -> &[f64] {
        &self.a_au
    }

    /// The right-hand side d(h,k,p,q)/dt, 1/yr, for the state `y` (4 per body).
    ///
    /// The pairs' gradients are evaluated eight at a time (`rd_gradient_lanes`) and
    /// added to each body in the order of the pairs, so the result has the bits of the
    /// pair-by-pair sum of [`rd_gradient`] ([`Rd4Model::body_derivatives`]).
    pub fn derivatives(&self, y: &[f64], dy: &mut [f64]) {
        assert!(
            y.len() >= 4 * self.n && dy.len() >= 4 * self.n,
            "RD4 state of {} bodies",
            self.n
        );
        match (self.kernels, &self.bodies) {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Kernels::for_cpu` chose this version after detecting AVX-512F, for a
            // model whose plan was built from its pairs and blocks.
            (Kernels::Avx512Bodies, Some(plan)) => unsafe {
                super::rd4_bodies::derivatives(plan, &self.blocks, y, dy)
            },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Kernels::for_cpu` chose this version after detecting AVX-512F.
            (Kernels::Avx512, _) => unsafe { self.derivatives_avx512(y, dy) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Kernels::for_cpu` chose this version after detecting AVX2.
            (Kernels::Avx2, _) => unsafe { self.derivatives_avx2(y, dy) },
            _ => self.derivatives_body(y, dy),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn derivatives_avx512(&self, y: &[f64], dy: &mut [f64]) {
        self.derivatives_body(y, dy)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn derivatives_avx2(&self, y: &[f64], dy: &mut [f64]) {
        self.derivatives_body(y, dy)
    }

    #[inline(always)]
    fn derivatives_body(&self, y: &[f64], dy: &mut [f64]) {
        let n = self.n;
        let y = &y[..4 * n];
        // Accumulate dR/d(h,k,p,q) per body in dy first, pair after pair.
        let grad = &mut dy[..4 * n];
        grad.iter_mut().for_each(|g| *g = 0.0);
        for block in &self.blocks {
            let inner = PairBlock::gather(y, &block.at_inner);
            let outer = PairBlock::gather(y, &block.at_outer);
            let (gi, go) = rd_gradient_lanes(&block.f, inner, outer);
            // R = c R_D on each body: the same products as pair by pair, lane by lane.
            let gi = gi.map(|g| block.c_inner * g);
            let go = go.map(|g| block.c_outer * g);
            for l in 0..block.len {
                let (i, o) = (block.inner[l], block.outer[l]);
                for c in 0..4 {
                    grad[4 * i + c] += gi[c].0[l];
                    grad[4 * o + c] += go[c].0[l];
                }
            }
        }
        // Lagrange's equations (seed paper Eqs. 5-8) + GR (Eqs. 9-10).
        for j in 0..n {
            let g = [
                grad[4 * j],
                grad[4 * j + 1],
                grad[4 * j + 2],
                grad[4 * j + 3],
            ];
            let d = self.lagrange(j, &y[4 * j..4 * j + 4], g);
            grad[4 * j..4 * j + 4].copy_from_slice(&d);
        }
    }

    /// d(h,k,p,q)/dt of body `j` alone, 1/yr: the pairs that involve `j` only, summed in the
    /// same order as [`Rd4Model::derivatives`] (so equal to its values bit for bit).
    pub fn body_derivatives(&self, y: &[f64], j: usize) -> [f64; 4] {
        let mut g = [0.0; 4];
        for pr in self.pairs.iter().filter(|p| p.inner == j || p.outer == j) {
            let (i, o) = (pr.inner, pr.outer);
            let el = |b: usize| Hkpq {
                h: y[4 * b],
                k: y[4 * b + 1],
                p: y[4 * b + 2],
                q: y[4 * b + 3],
            };
            let (gi, go) = rd_gradient(&pr.f, el(i), el(o));
            for c in 0..4 {
                if i == j {
                    g[c] += pr.c_inner * gi[c];
                } else {
                    g[c] += pr.c_outer * go[c];
                }
            }
        }
        self.lagrange(j, &y[4 * j..4 * j + 4], g)
    }

    /// Lagrange's equations (seed paper Eqs. 5-8) + GR (Eqs. 9-10) of body `j` from its
    /// elements `hkpq` and the gradient `[dR/dh, dR/dk, dR/dp, dR/dq]`.
    #[inline]
    fn lagrange(&self, j: usize, hkpq: &[f64], grad: [f64; 4]) -> [f64; 4] {
        let (h, k, p, q) = (hkpq[0], hkpq[1], hkpq[2], hkpq[3]);
        let [rh, rk, rp, rq] = grad;
        let e2 = (h * h + k * k).min(0.999_999);
        let sq = (1.0 - e2).sqrt();
        let a1 = sq / self.na2[j];
        let a2 = 1.0 / (2.0 * self.na2[j] * sq);
        let a4 = 0.5 * a2;
        let pq_term = p * rp + q * rq;
        let mut dh = a1 * rk + k * a2 * pq_term;
        let mut dk = -a1 * rh - h * a2 * pq_term;
        let hk_term = h * rk - k * rh;
        let dp = p * a2 * hk_term + a4 * rq;
        let dq = q * a2 * hk_term - a4 * rp;
        if self.gr_coeff[j] != 0.0 {
            let d = self.gr_coeff[j] / (1.0 - e2);
            dh += d * k;
            dk -= d * h;
        }
        [dh, dk, dp, dq]
    }

    /// Integrator options for a relative tolerance (the pair: [`RD4_METHOD`]).
    pub fn options(tolerance: f64) -> Options {
        Options {
            rtol: tolerance,
            atol: tolerance * 1e-3,
            method: RD4_METHOD,
            ..Default::default()
        }
    }
}

impl OdeSystem for Rd4Model {
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        self.n_rhs += 1;
        self.derivatives(y, dydt);
    }
}

/// Relative distance past the end of the run that counts as rounding (a few ulps).
const END_ROUNDING: f64 = 1e-12;

/// The RD4 run as a lazily advanced orbit history (time in years from the start).
pub struct Rd4History {
    model: Rd4Model,
    ig: Integrator,
    dir: f64,
    t_end: f64,
    segs: VecDeque<DenseSegment>,
    y0: Vec<f64>,
    cache_t: f64,
    cache_y: Vec<f64>,
    /// Time at which `cache_dy` holds the full derivative.
    cache_dy_t: f64,
    cache_dy: Vec<f64>,
    /// Output times to record as the integrator passes them, and the recorded states.
    record_times: Vec<f64>,
    record_next: usize,
    recorded: Vec<(f64, Vec<f64>)>,
}

impl Rd4History {
    /// Starts a run of `model` from the state `y0` (h, k, p, q per body) towards `t_end_yr`.
    pub fn new(model: Rd4Model, y0: &[f64], t_end_yr: f64, tolerance: f64) -> Result<Self> {
        Self::with_options(model, y0, t_end_yr, Rd4Model::options(tolerance))
    }

    /// As [`Rd4History::new`] with explicit integrator options (pair, tolerances).
    pub fn with_options(
        mut model: Rd4Model,
        y0: &[f64],
        t_end_yr: f64,
        opts: Options,
    ) -> Result<Self> {
        let dir = if t_end_yr < 0.0 { -1.0 } else { 1.0 };
        let ig = Integrator::new(&mut model, 0.0, y0, dir, opts)?;
        let n = y0.len();
        Ok(Rd4History {
            model,
            ig,
            dir,
            t_end: t_end_yr,
            segs: VecDeque::new(),
            y0: y0.to_vec(),
            cache_t: f64::NAN,
            cache_dy_t: f64::NAN,
            cache_y: vec![0.0; n],
            cache_dy: vec![0.0; n],
            record_times: Vec::new(),
            record_next: 0,
            recorded: Vec::new(),
        })
    }

    /// From a prepared system.
    pub fn from_system(sys: &System, t_end_yr: f64, tolerance: f64) -> Result<Self> {
        let y0: Vec<f64> = sys.bodies.iter().flat_map(|b| b.elements.hkpq()).collect();
        Self::new(Rd4Model::from_system(sys), &y0, t_end_yr, tolerance)
    }

    /// Records the full state at these times (monotone in the run's direction) as the
    /// integrator passes them; see [`Rd4History::take_recorded`].
    pub fn record_at(&mut self, times: Vec<f64>) {
        self.record_times = times;
        self.record_next = 0;
        self.flush_records_at_start();
    }

    fn flush_records_at_start(&mut self) {
        while self.record_next < self.record_times.len()
            && (self.record_times[self.record_next] * self.dir) <= 0.0
        {
            let t = self.record_times[self.record_next];
            self.recorded.push((t, self.y0.clone()));
            self.record_next += 1;
        }
    }

    /// The states recorded so far (and clears them).
    pub fn take_recorded(&mut self) -> Vec<(f64, Vec<f64>)> {
        std::mem::take(&mut self.recorded)
    }

    /// Drives the integrator to the end of the run (recording outputs on the way).
    pub fn run_to_end(&mut self) -> Result<()> {
        let t_end = self.t_end;
        // No time before the end can be asked for afterwards: no step is kept.
        self.advance(t_end, false)?;
        self.segs.clear();
        Ok(())
    }

    /// Current integrator time.
    pub fn t_yr(&self) -> f64 {
        self.ig.t()
    }

    /// Integrator statistics: (accepted steps, rejected steps, RHS evaluations).
    pub fn stats(&self) -> (u64, u64, u64) {
        self.ig.stats()
    }

    /// The model.
    pub fn model(&self) -> &Rd4Model {
        &self.model
    }

    /// `t`, or the end of the run when `t` lies past it by rounding only (a stage time
    /// `t + h` of a step that ends exactly at the end can fall an ulp beyond it).
    fn clamp_to_end(&self, t: f64) -> f64 {
        let over = (t - self.t_end) * self.dir;
        if over > 0.0 && over <= END_ROUNDING * self.t_end.abs().max(1.0) {
            self.t_end
        } else {
            t
        }
    }

    fn advance_to(&mut self, t: f64) -> Result<()> {
        self.advance(t, true)
    }

    /// Steps past `t`, recording the outputs on the way; keeps the steps' dense output for
    /// [`Rd4History::state_y_at`] when `keep` (else hands it back to the integrator).
    fn advance(&mut self, t: f64, keep: bool) -> Result<()> {
        while (t - self.ig.t()) * self.dir > 0.0 {
            if (self.ig.t() - self.t_end) * self.dir >= 0.0 {
                return Err(Error::Integration {
                    t_yr: t,
                    message: format!(
                        "time {t} yr is beyond the end of the run ({} yr)",
                        self.t_end
                    ),
                });
            }
            self.ig.step(&mut self.model, self.t_end)?;
            let seg = self.ig.take_last_segment().expect("a step was taken");
            while self.record_next < self.record_times.len()
                && ((self.record_times[self.record_next] - seg.t1()) * self.dir) <= 0.0
            {
                let tr = self.record_times[self.record_next];
                let mut v = vec![0.0; seg.dim()];
                seg.eval(tr, &mut v);
                self.recorded.push((tr, v));
                self.record_next += 1;
            }
            if keep {
                self.segs.push_back(seg);
            } else {
                self.ig.recycle(seg);
            }
        }
        Ok(())
    }

    /// The full state (h, k, p, q per body) at `t`, interpolated in the step that covers it.
    fn state_y_at(&mut self, t: f64) -> Result<f64> {
        let t = self.clamp_to_end(t);
        if t != self.cache_t {
            if t * self.dir <= 0.0 {
                self.cache_y.copy_from_slice(&self.y0);
            } else {
                self.advance_to(t)?;
                eval_kept(&self.segs, t, &mut self.cache_y)?;
            }
            self.cache_t = t;
        }
        Ok(t)
    }

    /// The full state (h, k, p, q per body) and its derivative at `t`.
    pub fn state_at(&mut self, t: f64) -> Result<(&[f64], &[f64])> {
        let t = self.state_y_at(t)?;
        if t != self.cache_dy_t {
            self.model.derivatives(&self.cache_y, &mut self.cache_dy);
            self.cache_dy_t = t;
        }
        Ok((&self.cache_y, &self.cache_dy))
    }
}

/// The state at `t` from the kept dense-output segments `segs` (the latest that covers `t`)
/// into `out`: an error when none does (`t` was released). Shared by the RD4 histories.
pub(super) fn eval_kept(segs: &VecDeque<DenseSegment>, t: f64, out: &mut [f64]) -> Result<()> {
    let seg = segs
        .iter()
        .rev()
        .find(|s| s.contains(t))
        .ok_or_else(|| Error::Integration {
            t_yr: t,
            message: "orbit history asked for a time already released".into(),
        })?;
    seg.eval(t, out);
    Ok(())
}

impl OrbitHistory for Rd4History {
    fn n_bodies(&self) -> usize {
        self.model.n
    }

    fn sample(&mut self, body: usize, t_yr: f64) -> Result<OrbitSample> {
        let a = self.model.a_au[body];
        let t = self.state_y_at(t_yr)?;
        // Only this body's derivative (the pairs that involve it), unless all are at hand.
        let y = &self.cache_y;
        let d = if t == self.cache_dy_t {
            let dy = &self.cache_dy;
            [
                dy[4 * body],
                dy[4 * body + 1],
                dy[4 * body + 2],
                dy[4 * body + 3],
            ]
        } else {
            self.model.body_derivatives(y, body)
        };
        Ok(OrbitSample {
            a_au: a,
            h: y[4 * body],
            k: y[4 * body + 1],
            p: y[4 * body + 2],
            q: y[4 * body + 3],
            dpdt_per_yr: d[2],
            dqdt_per_yr: d[3],
        })
    }

    fn release_before(&mut self, t_yr: f64) {
        while let Some(s) = self.segs.front() {
            if (s.t1() - t_yr) * self.dir < 0.0 && self.segs.len() > 1 {
                if let Some(old) = self.segs.pop_front() {
                    self.ig.recycle(old);
                }
            } else {
                break;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one-body right-hand side used by the spin solver equals the full one (the same
    /// sums in the same order).
    #[test]
    fn body_derivatives_equal_the_full_right_hand_side() {
        // A Kepler-62-like 5-planet system with GR on the innermost.
        let m = [8.2e-6, 4.1e-7, 4.2e-5, 1.9e-5, 1.1e-5];
        let a = [0.0553, 0.0929, 0.12, 0.427, 0.718];
        let model = Rd4Model::new(0.69, &m, &a, &[true, false, false, false, false]);
        let y: Vec<f64> = (0..20)
            .map(|i| 0.01 * ((i * 7 % 11) as f64 - 5.0))
            .collect();
        let mut dy = vec![0.0; 20];
        model.derivatives(&y, &mut dy);
        for j in 0..5 {
            assert_eq!(model.body_derivatives(&y, j), dy[4 * j..4 * j + 4]);
        }
    }

    /// Every compiled version of the blocked right-hand side this CPU can run (with the
    /// bodies on the lanes too, `rd4_bodies`, up to 8 bodies) gives, bit for bit (signed
    /// zeros included), the pair-by-pair scalar sum ([`Rd4Model::body_derivatives`], one
    /// `rd_gradient` per pair): 1 to 9 bodies (0 to 36 pairs: no block, one partial block,
    /// full blocks and a partial last block), seeded states with e and sin(i/2) up to 0.3 and
    /// one with signed zeros; after moved semi-major axes with the functions recomputed, and
    /// with only the mass factors changed.
    #[test]
    fn blocked_pairs_equal_the_pair_by_pair_sum_in_every_kernel() {
        let mut seed = 0x5eed_u64;
        let mut draw = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.6
        };
        let mut kernels = vec![Kernels::Baseline];
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx2") {
                kernels.push(Kernels::Avx2);
            }
            if std::is_x86_feature_detected!("avx512f") {
                kernels.push(Kernels::Avx512);
                kernels.push(Kernels::Avx512Bodies);
            }
        }
        for n in 1..=9 {
            let m: Vec<f64> = (0..n).map(|j| 1e-6 * (1.0 + j as f64)).collect();
            let a: Vec<f64> = (0..n).map(|j| 0.1 * 1.6f64.powi(j as i32)).collect();
            let gr: Vec<bool> = (0..n).map(|j| j == 0).collect();
            let mut model = Rd4Model::new(1.0, &m, &a, &gr);
            for round in 0..20 {
                if round == 10 {
                    // Moved semi-major axes (the tidal orbit's): the blocks follow the pairs.
                    let moved: Vec<f64> = a.iter().map(|x| x * (1.0 + 0.01 * x)).collect();
                    assert_eq!(model.set_semi_major_axes(&moved, 0.0), n * (n - 1) / 2);
                }
                if round == 15 {
                    // Moved by less than the tolerance: new mass factors, same functions.
                    let moved: Vec<f64> = a.iter().map(|x| x * (1.0 + 0.02 * x)).collect();
                    assert_eq!(model.set_semi_major_axes(&moved, 1.0), 0);
                }
                let mut y: Vec<f64> = (0..4 * n).map(|_| draw()).collect();
                if round == 19 {
                    // Signed zeros and circular, flat orbits (the zeros' signs must follow).
                    y.iter_mut().enumerate().for_each(|(i, v)| {
                        *v = if i % 3 == 0 {
                            -0.0
                        } else if i % 3 == 1 {
                            0.0
                        } else {
                            *v
                        }
                    });
                }
                for &k in &kernels {
                    if k == Kernels::Avx512Bodies && model.bodies.is_none() {
                        assert!(n > super::super::rd4_bodies::MAX_BODIES);
                        continue;
                    }
                    model.kernels = k;
                    let mut dy = vec![0.0; 4 * n];
                    model.derivatives(&y, &mut dy);
                    for j in 0..n {
                        let want = model.body_derivatives(&y, j).map(f64::to_bits);
                        let got: Vec<u64> =
                            dy[4 * j..4 * j + 4].iter().map(|v| v.to_bits()).collect();
                        assert_eq!(
                            want[..],
                            got[..],
                            "{k:?}, {n} bodies, body {j}, round {round}"
                        );
                    }
                }
            }
        }
    }

    /// GR alone (one planet, no pairs: seed paper Eqs. 9-10): the perihelion advance of
    /// Mercury, 42.98"/century (Clemence 1947, Rev. Mod. Phys. 19, 361; Will 2014, Living
    /// Rev. Relativ. 17, 4), within 0.1%, from d(varpi)/dt = (k dh/dt - h dk/dt) / e^2;
    /// and its 1 / (1 - e^2) law.
    #[test]
    fn gr_alone_advances_mercurys_perihelion_by_43_arcsec_per_century() {
        let model = Rd4Model::new(1.0, &[1.66e-7], &[0.387_098], &[true]);
        let rate = |e: f64| {
            let (h, k) = (e * 0.3f64.sin(), e * 0.3f64.cos());
            let mut dy = [0.0; 4];
            model.derivatives(&[h, k, 0.0, 0.0], &mut dy);
            (k * dy[0] - h * dy[1]) / (e * e) * crate::constants::ARCSEC_PER_RAD * 100.0
        };
        let mercury = rate(0.205_630);
        assert!((mercury / 42.98 - 1.0).abs() < 1e-3, "{mercury}\"/century");
        let law = rate(0.6) / rate(0.1);
        assert!((law - (1.0 - 0.01) / (1.0 - 0.36)).abs() < 1e-12, "{law}");
    }

    /// The history's samples (h, k, p, q of each body and its dp/dt, dq/dt, from the dense
    /// output of the recorded steps) against an independent integration of the same
    /// equations with the other embedded pair (Dormand-Prince 5(4), tolerance 1e-13,
    /// stopping at each time): measured 4.7e-13 in h, k, p, q, bound 5e-12 (10x), in
    /// both of `sample`'s branches (derivative cached by `state_at` or not).
    #[test]
    fn history_samples_match_an_independent_integration() {
        use crate::integrate::{integrate_to_outputs, Method};
        let m = [8.2e-6, 4.1e-7, 4.2e-5, 1.9e-5, 1.1e-5];
        let a = [0.0553, 0.0929, 0.12, 0.427, 0.718];
        let model = Rd4Model::new(0.69, &m, &a, &[true, false, false, false, false]);
        let y0: Vec<f64> = (0..20)
            .map(|i| {
                let scale = if i % 4 < 2 { 0.04 } else { 0.008 };
                scale * ((i * 7 % 11) as f64 / 5.0 - 1.0)
            })
            .collect();
        let times = [1234.5, 5000.0, 9876.0];
        let opts = Options {
            rtol: 1e-13,
            atol: 1e-16,
            method: Method::Dopri5,
            ..Default::default()
        };
        let want = integrate_to_outputs(&mut model.clone(), 0.0, &y0, &times, opts).unwrap();
        let mut hist = Rd4History::new(model.clone(), &y0, 1.0e4, 1e-12).unwrap();
        let mut worst: f64 = 0.0;
        for (t, w) in times.iter().zip(&want) {
            let mut dw = vec![0.0; 20];
            model.derivatives(w, &mut dw);
            let check = |s: crate::orbit::OrbitSample, j: usize, worst: &mut f64| {
                let got = [s.h, s.k, s.p, s.q];
                for c in 0..4 {
                    *worst = worst.max((got[c] - w[4 * j + c]).abs());
                }
                let scale = dw[4 * j + 2].abs().max(dw[4 * j + 3].abs());
                assert!(
                    (s.dpdt_per_yr - dw[4 * j + 2]).abs() <= 1e-6 * scale,
                    "t {t} body {j}"
                );
                assert!(
                    (s.dqdt_per_yr - dw[4 * j + 3]).abs() <= 1e-6 * scale,
                    "t {t} body {j}"
                );
                assert_eq!(s.a_au, a[j]);
            };
            for j in 0..5 {
                let s = hist.sample(j, *t).unwrap();
                check(s, j, &mut worst);
            }
            let _ = hist.state_at(*t).unwrap();
            for j in (0..5).rev() {
                let s = hist.sample(j, *t).unwrap();
                check(s, j, &mut worst);
            }
            assert!(
                (hist.t_yr() - t).abs() <= 1e4,
                "integrator time {}",
                hist.t_yr()
            );
            assert!(hist.t_yr() >= *t, "the integrator is behind the sample");
        }
        println!("history vs independent integration: {worst:e}");
        assert!(
            worst < 5e-12,
            "history vs independent integration: {worst:e}"
        );
    }
}
