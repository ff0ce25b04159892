//! The RD4 right-hand side with the bodies on the lanes as well as the pairs: the AVX-512
//! version of `Rd4Model::derivatives` (`orbit::rd4`) for systems of up to [`MAX_BODIES`]
//! bodies, bit for bit equal to the pair-by-pair sum.
//!
//! # Method
//! The state `y` (h, k, p, q per body) is read into four registers `H, K, P, Q` whose lane
//! `j` is body `j` (two-source permutes of the state's registers). Each block of eight pairs
//! takes its inner and outer bodies' elements from them by one permute per element (the
//! block's body indices as the permute's index), so no gather is needed. The gradients of
//! the pairs (`rd_gradient_lanes`, unchanged) times their mass factors are added to the
//! bodies in rounds: round `r` adds, to each body at once, the `r`-th of its pair terms in
//! the order of the pairs, taken from the blocks' inner and outer gradients by permutes and
//! masked moves ([`BodyPlan`]). Every body's sum is thus `((0 + t_1) + t_2) + ...` in the
//! pair order, the sum of the scalar code. Lagrange's equations (seed paper Eqs. 5-8) and
//! the GR term (Eqs. 9-10) then run on the four registers, operation by operation as
//! `Rd4Model::body_derivatives` writes them (square root and division are
//! correctly rounded in both), and the result is permuted back into the state's order.
//!
//! The pair loop replaces 16 gathers, 80 scalar additions and 5 scalar Lagrange evaluations
//! per right-hand side of Kepler-62 (five bodies, ten pairs in two blocks) by permutes and
//! masked vector additions (`docs/performance.md`). Validity: any system of up to
//! [`MAX_BODIES`] bodies; more take the gathering kernels of `orbit::rd4`.
//! Test: `blocked_pairs_equal_the_pair_by_pair_sum_in_every_kernel` (`orbit::rd4`).

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

use super::disturbing::{PairLanes, LANES};

/// The most bodies this kernel takes: one register of `f64` holds an element of every body.
pub(super) const MAX_BODIES: usize = LANES;

/// The pairs' side of both kernels, built and refreshed by `Rd4Model` (`orbit::rd4`):
/// up to [`LANES`] pairs whose gradients are evaluated together: each pair's f1..f26 lane
/// by lane, the body index of its inner and outer body, where in the state each lane's
/// elements are, and the pair's mass factors. Unused lanes have zero f and read the first
/// body's elements, so their gradient is zero, and it is never added.
#[derive(Debug, Clone)]
pub(super) struct PairBlock {
    pub(super) f: [PairLanes; 27],
    /// Each lane's pair (index into the pairs of `Rd4Model`).
    pub(super) pair: [usize; LANES],
    pub(super) inner: [usize; LANES],
    pub(super) outer: [usize; LANES],
    /// `4 inner + c` and `4 outer + c`: the state index of component c (h, k, p, q) of
    /// each lane's inner and outer body (0 in unused lanes).
    pub(super) at_inner: [[usize; LANES]; 4],
    pub(super) at_outer: [[usize; LANES]; 4],
    /// The pairs' mass factors `mu_outer / a_outer` and `mu_inner / a_outer` lane by lane (0 in unused lanes).
    pub(super) c_inner: PairLanes,
    pub(super) c_outer: PairLanes,
    /// Lanes in use (1..=LANES).
    pub(super) len: usize,
}

/// The most pair blocks of a system of [`MAX_BODIES`] bodies (28 pairs).
const MAX_BLOCKS: usize = (MAX_BODIES * (MAX_BODIES - 1) / 2).div_ceil(LANES);

/// Where the bodies' pair terms of one round come from in one block.
#[derive(Debug, Clone, Copy)]
struct Source {
    block: usize,
    /// Lane `j`: the lane of body `j`'s term among (inner gradient, outer gradient) of the
    /// block, `l` or `LANES + l` (a two-source permute's index).
    idx: [i64; LANES],
    /// The bodies whose term of this round is in this block.
    bodies: u8,
}

/// One round of the bodies' sums: the bodies that receive a term, and where the terms are.
#[derive(Debug, Clone)]
struct Round {
    bodies: u8,
    sources: Vec<Source>,
}

/// The bodies' side of the kernel: the rounds of the sums and the per-body constants of
/// Lagrange's equations lane by lane.
#[derive(Debug, Clone)]
pub(super) struct BodyPlan {
    n: usize,
    rounds: Vec<Round>,
    /// `n a^2` per body, au^2/yr (1 in unused lanes).
    na2: [f64; LANES],
    /// The GR coefficient per body (0 in unused lanes and without GR), rad/yr.
    gr_coeff: [f64; LANES],
}

impl BodyPlan {
    /// The plan of `n <= MAX_BODIES` bodies whose pairs, in their order, are
    /// `(inner, outer)` = `pairs[p]`, evaluated in blocks of [`LANES`] (pair `p` in lane
    /// `p % LANES` of block `p / LANES`); `None` for more bodies.
    pub(super) fn new(
        n: usize,
        pairs: &[(usize, usize)],
        na2: &[f64],
        gr_coeff: &[f64],
    ) -> Option<Self> {
        if n > MAX_BODIES || pairs.len().div_ceil(LANES) > MAX_BLOCKS {
            return None;
        }
        // Each body's terms in the order of the pairs: (block, two-source lane).
        let mut terms: Vec<Vec<(usize, i64)>> = vec![Vec::new(); n];
        for (p, &(inner, outer)) in pairs.iter().enumerate() {
            let (block, lane) = (p / LANES, (p % LANES) as i64);
            terms[inner].push((block, lane));
            terms[outer].push((block, LANES as i64 + lane));
        }
        let n_rounds = terms.iter().map(Vec::len).max().unwrap_or(0);
        let rounds = (0..n_rounds)
            .map(|r| {
                let mut round = Round {
                    bodies: 0,
                    sources: Vec::new(),
                };
                for (j, t) in terms.iter().enumerate() {
                    let Some(&(block, lane)) = t.get(r) else {
                        continue;
                    };
                    round.bodies |= 1 << j;
                    let at = match round.sources.iter().position(|s| s.block == block) {
                        Some(at) => at,
                        None => {
                            round.sources.push(Source {
                                block,
                                idx: [0; LANES],
                                bodies: 0,
                            });
                            round.sources.len() - 1
                        }
                    };
                    round.sources[at].idx[j] = lane;
                    round.sources[at].bodies |= 1 << j;
                }
                round
            })
            .collect();
        let mut plan = BodyPlan {
            n,
            rounds,
            na2: [1.0; LANES],
            gr_coeff: [0.0; LANES],
        };
        plan.set_body_constants(na2, gr_coeff);
        Some(plan)
    }

    /// Copies `n a^2` and the GR coefficients of the bodies (they follow the semi-major axes).
    pub(super) fn set_body_constants(&mut self, na2: &[f64], gr_coeff: &[f64]) {
        self.na2[..self.n].copy_from_slice(&na2[..self.n]);
        self.gr_coeff[..self.n].copy_from_slice(&gr_coeff[..self.n]);
    }

    /// The lanes of the bodies.
    fn body_mask(&self) -> u8 {
        ((1u16 << self.n) - 1) as u8
    }
}

/// d(h,k,p,q)/dt of every body (see the module documentation) into `dy[..4 n]`.
///
/// # Safety
/// The CPU must have AVX-512F; `blocks` are the blocks the plan was built for, and `y`,
/// `dy` hold at least `4 n` values.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn derivatives(plan: &BodyPlan, blocks: &[PairBlock], y: &[f64], dy: &mut [f64]) {
    let n = plan.n;
    debug_assert!(y.len() >= 4 * n && dy.len() >= 4 * n && blocks.len() <= MAX_BLOCKS);
    let el = load_bodies(y, n);
    let zero = _mm512_setzero_pd();
    let mut grad_in = [[zero; 4]; MAX_BLOCKS];
    let mut grad_out = [[zero; 4]; MAX_BLOCKS];
    for (b, block) in blocks.iter().enumerate() {
        let ii = _mm512_loadu_si512(block.inner.as_ptr().cast());
        let io = _mm512_loadu_si512(block.outer.as_ptr().cast());
        // (No closures here: they would not inherit this function's target feature.)
        let mut inner = [PairLanes([0.0; LANES]); 4];
        let mut outer = [PairLanes([0.0; LANES]); 4];
        for c in 0..4 {
            inner[c] = to_lanes(_mm512_permutexvar_pd(ii, el[c]));
            outer[c] = to_lanes(_mm512_permutexvar_pd(io, el[c]));
        }
        let (gi, go) = super::disturbing::rd_gradient_lanes(&block.f, inner, outer);
        // R = c R_D on each body: the products of the pair-by-pair sum.
        for c in 0..4 {
            grad_in[b][c] = from_lanes(block.c_inner * gi[c]);
            grad_out[b][c] = from_lanes(block.c_outer * go[c]);
        }
    }
    let mut grad = [zero; 4];
    for round in &plan.rounds {
        for c in 0..4 {
            let mut term = zero;
            for s in &round.sources {
                let idx = _mm512_loadu_si512(s.idx.as_ptr().cast());
                let t = _mm512_permutex2var_pd(grad_in[s.block][c], idx, grad_out[s.block][c]);
                term = _mm512_mask_mov_pd(term, s.bodies, t);
            }
            grad[c] = _mm512_mask_add_pd(grad[c], round.bodies, grad[c], term);
        }
    }
    let d = lagrange(plan, el, grad);
    store_bodies(d, dy, n);
}

/// `PairLanes` and a register hold the same eight `f64`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn to_lanes(v: __m512d) -> PairLanes {
    // SAFETY: both are 64 bytes of eight f64, any bits valid.
    unsafe { std::mem::transmute::<__m512d, PairLanes>(v) }
}

#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn from_lanes(v: PairLanes) -> __m512d {
    // SAFETY: as `to_lanes`.
    unsafe { std::mem::transmute::<PairLanes, __m512d>(v) }
}

/// The mask of the first `len` of eight lanes.
#[inline(always)]
fn first_lanes(len: usize) -> u8 {
    if len >= 8 {
        0xff
    } else {
        ((1u16 << len) - 1) as u8
    }
}

/// `[H, K, P, Q]`: lane `j` of element `c` is `y[4 j + c]` (0 past the bodies).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn load_bodies(y: &[f64], n: usize) -> [__m512d; 4] {
    let len = 4 * n;
    let mut regs = [_mm512_setzero_pd(); 4];
    for (r, reg) in regs.iter_mut().enumerate().take(len.div_ceil(8)) {
        *reg = _mm512_maskz_loadu_pd(first_lanes(len - 8 * r), y.as_ptr().add(8 * r));
    }
    let mut el = [_mm512_setzero_pd(); 4];
    for (c, e) in el.iter_mut().enumerate() {
        let c = c as i64;
        // Bodies 0-3 from the first two registers, 4-7 from the last two.
        let idx = _mm512_setr_epi64(c, 4 + c, 8 + c, 12 + c, c, 4 + c, 8 + c, 12 + c);
        let low = _mm512_permutex2var_pd(regs[0], idx, regs[1]);
        let high = _mm512_permutex2var_pd(regs[2], idx, regs[3]);
        *e = _mm512_mask_blend_pd(0xf0, low, high);
    }
    el
}

/// Writes `d[c]` lane `j` to `dy[4 j + c]` for the `n` bodies (the inverse of `load_bodies`).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn store_bodies(d: [__m512d; 4], dy: &mut [f64], n: usize) {
    // (dh_j, dk_j) and (dp_j, dq_j) side by side, bodies 0-3 and 4-7...
    let pair_low = _mm512_setr_epi64(0, 8, 1, 9, 2, 10, 3, 11);
    let pair_high = _mm512_setr_epi64(4, 12, 5, 13, 6, 14, 7, 15);
    let hk = [
        _mm512_permutex2var_pd(d[0], pair_low, d[1]),
        _mm512_permutex2var_pd(d[0], pair_high, d[1]),
    ];
    let pq = [
        _mm512_permutex2var_pd(d[2], pair_low, d[3]),
        _mm512_permutex2var_pd(d[2], pair_high, d[3]),
    ];
    // ...then (dh, dk, dp, dq) body after body: two bodies per register.
    let first = _mm512_setr_epi64(0, 1, 8, 9, 2, 3, 10, 11);
    let second = _mm512_setr_epi64(4, 5, 12, 13, 6, 7, 14, 15);
    let out = [
        _mm512_permutex2var_pd(hk[0], first, pq[0]),
        _mm512_permutex2var_pd(hk[0], second, pq[0]),
        _mm512_permutex2var_pd(hk[1], first, pq[1]),
        _mm512_permutex2var_pd(hk[1], second, pq[1]),
    ];
    let len = 4 * n;
    for (r, reg) in out.iter().enumerate().take(len.div_ceil(8)) {
        _mm512_mask_storeu_pd(dy.as_mut_ptr().add(8 * r), first_lanes(len - 8 * r), *reg);
    }
}

/// Lagrange's equations (seed paper Eqs. 5-8) + GR (Eqs. 9-10) of every body, the
/// operations of `Rd4Model::lagrange` in its order, lane by lane.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn lagrange(plan: &BodyPlan, el: [__m512d; 4], grad: [__m512d; 4]) -> [__m512d; 4] {
    let [h, k, p, q] = el;
    let [rh, rk, rp, rq] = grad;
    let one = _mm512_set1_pd(1.0);
    let na2 = _mm512_loadu_pd(plan.na2.as_ptr());
    let gr = _mm512_loadu_pd(plan.gr_coeff.as_ptr());
    // f64::min returns the other operand for a NaN, as vminpd does for a NaN first operand.
    let e2 = _mm512_min_pd(
        _mm512_add_pd(_mm512_mul_pd(h, h), _mm512_mul_pd(k, k)),
        _mm512_set1_pd(0.999_999),
    );
    let one_m_e2 = _mm512_sub_pd(one, e2);
    let sq = _mm512_sqrt_pd(one_m_e2);
    let a1 = _mm512_div_pd(sq, na2);
    let a2 = _mm512_div_pd(
        one,
        _mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(2.0), na2), sq),
    );
    let a4 = _mm512_mul_pd(_mm512_set1_pd(0.5), a2);
    let pq_term = _mm512_add_pd(_mm512_mul_pd(p, rp), _mm512_mul_pd(q, rq));
    let neg_a1 = _mm512_castsi512_pd(_mm512_xor_si512(
        _mm512_castpd_si512(a1),
        _mm512_set1_epi64(i64::MIN),
    ));
    let mut dh = _mm512_add_pd(
        _mm512_mul_pd(a1, rk),
        _mm512_mul_pd(_mm512_mul_pd(k, a2), pq_term),
    );
    let mut dk = _mm512_sub_pd(
        _mm512_mul_pd(neg_a1, rh),
        _mm512_mul_pd(_mm512_mul_pd(h, a2), pq_term),
    );
    let hk_term = _mm512_sub_pd(_mm512_mul_pd(h, rk), _mm512_mul_pd(k, rh));
    let dp = _mm512_add_pd(
        _mm512_mul_pd(_mm512_mul_pd(p, a2), hk_term),
        _mm512_mul_pd(a4, rq),
    );
    let dq = _mm512_sub_pd(
        _mm512_mul_pd(_mm512_mul_pd(q, a2), hk_term),
        _mm512_mul_pd(a4, rp),
    );
    let with_gr = _mm512_cmp_pd_mask::<_CMP_NEQ_UQ>(gr, _mm512_setzero_pd()) & plan.body_mask();
    if with_gr != 0 {
        let d = _mm512_div_pd(gr, one_m_e2);
        dh = _mm512_mask_add_pd(dh, with_gr, dh, _mm512_mul_pd(d, k));
        dk = _mm512_mask_sub_pd(dk, with_gr, dk, _mm512_mul_pd(d, h));
    }
    [dh, dk, dp, dq]
}
