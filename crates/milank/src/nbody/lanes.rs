//! Eight planets at once: the democratic-heliocentric Wisdom-Holman kernels written across
//! bodies, one planet per SIMD lane (AVX-512: all 8 in one register).
//!
//! # The maps that use them
//! - [`super::NbodyMap::JacobiLanes`] (the default; [`super::maps::jacobi_lanes`]) uses
//!   [`Lanes8::drift_group`]s: each lane drifts about its own Kepler parameter `G eta_i`
//!   (Jacobi coordinates), groups of [`LANES`] planets cover any number of planets, and for
//!   one group [`Lanes8::pair_accelerations`] gives the kick's planet-pair forces from the
//!   inertial positions (the same four lane shifts; the star-planet terms are in
//!   [`super::jacobi_lanes`], the Jacobi transforms and the corrector stay scalar in the
//!   map). Same map and corrector as the scalar Jacobi kernels, so the orbits agree to
//!   rounding and the energy error is the corrected one (tests/nbody_lanes.rs).
//! - [`super::NbodyMap::DemocraticLanes`] ([`super::maps::democratic_lanes`], which says
//!   when to use it) runs the whole democratic-heliocentric step on one [`Lanes8`]
//!   ([`Lanes8::drift`], [`Lanes8::interaction`]): the map of the scalar kernels
//!   [`super::maps::democratic`] (`D(dt/2) J(dt/2) K(dt) J(dt/2) D(dt/2)`, Duncan, Levison &
//!   Lee 1998, AJ 116, 2067), so the two agree to rounding (tests/nbody_lanes.rs). Choose
//!   dt as for the map ([`super::maps::democratic`]).
//!
//! # Method (the idea of WHFast512, Javaheri, Rein & Tamayo 2023, MNRAS 523, 2519; written
//! here from the equations, not from its code)
//! - Layout: structure of arrays, `x[k][lane]`, lane `l` = planet `l + 1`. Unused lanes hold
//!   massless dummies on wide circular orbits (10^4 au apart), so every lane always computes
//!   and nothing is masked.
//! - Drift: each lane solves its own universal Kepler equation (equations in
//!   [`super::kepler`]) from a fourth-order series guess, by lock-step passes of a
//!   sixth-order step (the Newton change, from the rearranged, cancellation-free form, put
//!   through the reversion of Kepler's equation's Taylor series, `reversion`; error
//!   O(dn^7)), until every lane's Newton change is below [`LANE_ACCEPT`] of s (at most
//!   [`LANE_NEWTON_MAX_ITER`] passes; one for the Sun + 8 planets at 8 d, whose series
//!   guesses are within 2.0e-3); the accepted lane's G functions are carried to the final s
//!   by the addition theorems (`short_g`) and its radius by the Taylor series of `t'`
//!   (`radius_after`). Stumpff functions by their series (Estrin's scheme; valid
//!   for `|beta s^2| <= 1`, i.e. steps up to about a sixth of an orbit). A lane that does not
//!   converge, leaves the series range, or is not finite is redone by the scalar staged
//!   solver [`super::kepler::kepler_drift`], so robustness is the scalar solver's.
//! - Kick: `a_i = sum_{j != i} G m_j (x_j - x_i) / |x_j - x_i|^3` (plus the GR term). The 28
//!   pairs of 8 lanes are four lane shifts `j = i + k (mod 8)`, `k = 1..4`: shifts 1-3 give
//!   each pair once and add the reaction to lane `i + k` (Newton's third law, rotated back to
//!   its lane); shift 4 pairs each lane with its opposite, each pair seen from both ends, so
//!   no reaction is added. 32 pair evaluations instead of 56, in 4 vector passes.
//! - Jump: `x_i += h sum_j G m_j u_j / (G m_0)` (a horizontal sum).
//! - Close encounters: each pass keeps the largest `threshold^2 / r^2`; only when it
//!   reaches 1 is the pair found by a scalar scan.
//!
//! # Code paths
//! [`kernels_for_cpu`] picks, at run time, the AVX-512 kernels (module `avx512`: intrinsics,
//! fused multiply-adds, and AVX-512's 14-bit inverse square root refined by two Newton steps
//! to about an ulp) or the portable kernels (`drift_body`, `interaction_body`: plain
//! arrays and loops the compiler vectorises, built for AVX2+FMA or the baseline target).
//! The portable kernels are the oracle of the AVX-512 ones in the tests.

use super::kepler::kepler_drift;

/// Planets per lane group (the width of an AVX-512 register of f64).
pub const LANES: usize = 8;
/// Newton iterations before a lane is handed to the scalar solver.
pub const LANE_NEWTON_MAX_ITER: usize = 8;
/// Radius (au) of the first dummy lane's circular orbit; dummy `l` sits at `(l + 1)` times it.
const DUMMY_RADIUS_AU: f64 = 1.0e4;
/// A lane is accepted when its Newton change is below this fraction of `s`: the
/// sixth-order reversion step (`reversion`) then leaves an error below about
/// 3e-3 (4e-3)^7 = 5e-20 of `s` (the constant 3e-3 measured on orbits with e <= 0.5 and
/// `|beta s^2| <= 1`), below rounding. The series guess is this close for the Sun + 8 at 8 d
/// (Mercury: 2.0e-3), so one pass suffices there.
pub const LANE_ACCEPT: f64 = 4.0e-3;

/// 1/n! for the series coefficients.
const fn inv_fact(n: usize) -> f64 {
    let mut f = 1.0;
    let mut k = 2;
    while k <= n {
        f *= k as f64;
        k += 1;
    }
    1.0 / f
}
/// Series terms for `c2`, `c3` at `|z| <= 1` (the last, z^9/21!, is below 2e-20).
const TERMS: usize = 10;
const fn coeffs(n: usize) -> [f64; TERMS] {
    let mut c = [0.0; TERMS];
    let mut k = 0;
    while k < TERMS {
        c[k] = inv_fact(2 * k + n);
        k += 1;
    }
    c
}
const C2: [f64; TERMS] = coeffs(2);
const C3: [f64; TERMS] = coeffs(3);

/// `(c2(z), c3(z))`: `sum_k c[k] w^k` with `w = -z`, by Estrin's scheme (depth 4 instead of
/// Horner's 10: the lanes' Newton passes are latency-bound).
#[inline(always)]
fn c2c3(z: f64) -> (f64, f64) {
    let w = -z;
    let w2 = w * w;
    let w4 = w2 * w2;
    let w8 = w4 * w4;
    #[inline(always)]
    fn estrin(c: &[f64; TERMS], w: f64, w2: f64, w4: f64, w8: f64) -> f64 {
        let b0 = c[0] + c[1] * w;
        let b1 = c[2] + c[3] * w;
        let b2 = c[4] + c[5] * w;
        let b3 = c[6] + c[7] * w;
        let b4 = c[8] + c[9] * w;
        let d0 = b0 + b1 * w2;
        let d1 = b2 + b3 * w2;
        (d0 + d1 * w4) + b4 * w8
    }
    (estrin(&C2, w, w2, w4, w8), estrin(&C3, w, w2, w4, w8))
}

/// The factor `d / dn` of the root step `d` solving `t(s + d) = h` from the Newton step
/// `dn = (h - t(s)) / t'(s)`: the reversion of `t(s + d) - t(s) = t' (d + A2 d^2 + ... +
/// A6 d^6)` to sixth order, `d = dn (1 + b2 dn + ... + b6 dn^5)` (the coefficients of the
/// reversion of a power series, Abramowitz & Stegun 1964, 3.6.25; checked in this file's
/// tests and end to end in tests/nbody_lanes.rs), with `A_k = t^(k) / (k! t')` and the derivatives of Kepler's
/// equation `t'' = eta G0 + zeta G1`, `t''' = zeta G0 - beta eta G1`,
/// `t^(k+2) = -beta t^(k)`. Here `t2 = t''/t'`, `t3 = t'''/t'`. The step's error is
/// O(dn^7): at `|dn| <= LANE_ACCEPT |s|` below 1e-19 of `s` for `|beta s^2| <= 1`.
#[inline(always)]
fn reversion(beta: f64, t2: f64, t3: f64, dn: f64) -> f64 {
    // In the variables p = A2 dn, q = A3 dn^2, r = beta dn^2 (A4 dn^3 = -p r / 12,
    // A5 dn^4 = -q r / 20, A6 dn^5 = p r^2 / 360) the series is a polynomial of degree 5 in
    // p whose coefficients need only q and r: a short dependency chain after dn.
    let dn2 = dn * dn;
    let p = 0.5 * t2 * dn;
    let q = (1.0 / 6.0) * t3 * dn2;
    let r = beta * dn2;
    let c0 = 1.0 + q * (-1.0 + 3.0 * q + r * (1.0 / 20.0));
    let c1 = -1.0 + r * (1.0 / 12.0 - r * (1.0 / 360.0)) + q * (5.0 - 28.0 * q - (14.0 / 15.0) * r);
    let c2 = 2.0 - 21.0 * q - 0.5 * r;
    let c3 = -5.0 + 84.0 * q + (7.0 / 3.0) * r;
    let p2 = p * p;
    // Estrin's scheme in p (latency, as in c2c3).
    (c0 + c1 * p) + p2 * ((c2 + c3 * p) + p2 * (14.0 - 42.0 * p))
}

/// `(G0(d), G1(d), G2(d))` of a short step `d` (`|beta d^2| <= 1e-4`), by their series to
/// `(beta d^2)^3`: the G functions at `s + d` follow from those at `s` by the addition
/// theorems `G1(s + d) = G1(s) G0(d) + G0(s) G1(d)`, `G2(s + d) = G2(s) + G1(s) G1(d) +
/// G0(s) G2(d)` (they follow from `G_k' = G_{k-1}`, `G0' = -beta G1`; Stumpff 1959).
#[inline(always)]
fn short_g(beta: f64, d: f64) -> (f64, f64, f64) {
    let z = beta * d * d;
    let g0 = 1.0 - z * (0.5 - z * (1.0 / 24.0 - z * (1.0 / 720.0)));
    let g1 = d * (1.0 - z * (1.0 / 6.0 - z * (1.0 / 120.0)));
    let g2 = d * d * (0.5 - z * (1.0 / 24.0 - z * (1.0 / 720.0)));
    (g0, g1, g2)
}

/// The radius `r(s + d) = t'(s + d)` after a short step `d` from `s`, by the Taylor series of
/// `t'` to `d^5` (`t1, t2, t3` = `t', t'', t'''` at `s`; `t^(k+2) = -beta t^(k)`; the first
/// neglected term is below 1e-20 of r for `|d| <= LANE_ACCEPT |s|`, `|beta s^2| <= 1`).
/// Equal to `r0 G0 + eta G1 + mu G2` at `s + d` to rounding.
#[inline(always)]
fn radius_after(beta: f64, t1: f64, t2: f64, t3: f64, d: f64) -> f64 {
    let c2 = 0.5 * t3;
    let c3 = -(1.0 / 6.0) * beta * t2;
    let c4 = -(1.0 / 24.0) * beta * t3;
    let c5 = (1.0 / 120.0) * beta * beta * t2;
    let d2 = d * d;
    (t1 + t2 * d) + d2 * ((c2 + c3 * d) + d2 * (c4 + c5 * d))
}

/// One f64 per lane, aligned for a 512-bit load.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
pub struct Lane(pub [f64; LANES]);

impl Default for Lane {
    fn default() -> Self {
        Lane([0.0; LANES])
    }
}

/// Eight planets in structure-of-arrays form (democratic heliocentric coordinates: `x`
/// heliocentric positions in au, `u` barycentric velocities in au/yr).
#[derive(Debug, Clone)]
pub struct Lanes8 {
    /// Active planets (lanes `0..n` are planets `1..=n`).
    n: usize,
    /// `G m_0`, au^3/yr^2 (the jump, the dummy lanes).
    mu: f64,
    /// Kepler parameter of each lane's drift, au^3/yr^2: `G m_0` for the democratic map,
    /// `G eta_i` (interior masses) for Jacobi coordinates ([`Lanes8::drift_group`]).
    mu_k: Lane,
    x: [Lane; 3],
    u: [Lane; 3],
    /// `G m_i` per lane, twice over (index `l + k` reads lane `(l + k) mod 8`).
    gm2: [f64; 2 * LANES],
    /// GR acceleration prefactor per lane (0 = off).
    kgr: Lane,
    /// Encounter threshold^2 (au^2) of the pair (lane, lane + shift), shifts 1..=4 (0 = none).
    thr2: [Lane; 4],
    /// For the body count `.0` of the last [`Lanes8::load_thresholds`], where each entry of
    /// `thr2` is in its table (built once: the reload runs after every check).
    thr_src: (usize, [[Option<u32>; LANES]; 4]),
    /// The kernels in use (supported by this CPU: checked when set).
    isa: LaneIsa,
}

/// The planets `(i, j)`, `i < j` (body indices), of lane `l`'s pair in shift `s` (0..4,
/// partner lane `l + s + 1` mod 8), if both lanes hold planets (`n` of them).
#[inline]
fn pair_of_shift(s: usize, l: usize, n: usize) -> Option<(usize, usize)> {
    let j = (l + s + 1) % LANES;
    let (a, b) = (l.min(j), l.max(j));
    (b < n).then_some((a + 1, b + 1))
}

/// Which compiled version of the kernels runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LaneIsa {
    /// AVX-512F: eight lanes per register.
    Avx512,
    /// AVX2 with FMA: four lanes per register.
    Avx2,
    /// Whatever the build target has (SSE2 on x86-64): two lanes per register.
    Baseline,
}

/// Whether this CPU can run the kernels built for `isa` (checked at run time).
pub fn is_supported(isa: LaneIsa) -> bool {
    match isa {
        LaneIsa::Baseline => true,
        #[cfg(target_arch = "x86_64")]
        LaneIsa::Avx512 => std::is_x86_feature_detected!("avx512f"),
        #[cfg(target_arch = "x86_64")]
        LaneIsa::Avx2 => {
            std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
        }
        #[cfg(not(target_arch = "x86_64"))]
        _ => false,
    }
}

/// The best instruction set of this CPU for the lane kernels (checked at run time).
pub fn kernels_for_cpu() -> LaneIsa {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx512f") {
            return LaneIsa::Avx512;
        }
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            return LaneIsa::Avx2;
        }
    }
    LaneIsa::Baseline
}

/// Outcome of a drift: the first planet (1-based body index) whose drift failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DriftReport {
    /// Lanes redone by the scalar solver.
    pub scalar_lanes: u32,
    /// First planet whose scalar drift failed (non-finite), as a body index.
    pub failed_body: Option<usize>,
}

/// What the lanes' Newton passes give at the new `s`: G1, G2, the radius, and which lanes
/// converged.
struct NewtonLanes {
    g1: [f64; LANES],
    g2: [f64; LANES],
    rn: [f64; LANES],
    done: [bool; LANES],
}

/// The invariants of each lane's orbit at the start of a drift and its universal anomaly
/// `s` (the series guess, then Newton's).
struct LaneOrbits {
    r0: [f64; LANES],
    inv_r0: [f64; LANES],
    eta0: [f64; LANES],
    zeta0: [f64; LANES],
    beta: [f64; LANES],
    s: [f64; LANES],
}

impl LaneOrbits {
    /// Newton in lock-step with a sixth-order step: from the Newton change dn (the
    /// rearranged, cancellation-free form) the root step is `d = dn reversion(..)`
    /// (`reversion`, error O(dn^7)). A lane whose Newton change is below [`LANE_ACCEPT`]
    /// of s takes this step and is done: its G1, G2 are carried to the new s by the
    /// addition theorems (`short_g`) and its new radius `r = t'(s + d)` is the Taylor
    /// series of `t'` (`radius_after`), which saves the pass that would only confirm
    /// convergence. Returns G1, G2 and r at the new `s` and which lanes converged.
    #[inline(always)]
    fn newton(&mut self, h: f64) -> NewtonLanes {
        let (r0, eta0, zeta0, beta) = (&self.r0, &self.eta0, &self.zeta0, &self.beta);
        let s = &mut self.s;
        let mut g1 = [0.0; LANES];
        let mut g2 = [0.0; LANES];
        let mut rn = [0.0; LANES];
        let mut done = [false; LANES];
        for _ in 0..LANE_NEWTON_MAX_ITER {
            let mut all = true;
            for l in 0..LANES {
                let sl = s[l];
                let s2 = sl * sl;
                let b = beta[l];
                let (c2, c3) = c2c3(b * s2);
                let gg2 = c2 * s2;
                let gg3 = c3 * s2 * sl;
                let gg1 = sl - b * gg3;
                let gg0 = 1.0 - b * gg2;
                let q = eta0[l] * gg1 + zeta0[l] * gg2;
                let t1 = r0[l] + q;
                let inv_t1 = 1.0 / t1;
                let dn = (sl * q - eta0[l] * gg2 - zeta0[l] * gg3 + h) * inv_t1 - sl;
                let t2 = eta0[l] * gg0 + zeta0[l] * gg1;
                let t3 = zeta0[l] * gg0 - b * eta0[l] * gg1;
                let d = dn * reversion(b, t2 * inv_t1, t3 * inv_t1, dn);
                let accept = dn.abs() <= LANE_ACCEPT * sl.abs();
                let (g0d, g1d, g2d) = short_g(b, d);
                let g1n = gg1 * g0d + gg0 * g1d;
                let g2n = gg2 + gg1 * g1d + gg0 * g2d;
                let rnn = radius_after(b, t1, t2, t3, d);
                let was = done[l];
                g1[l] = if was { g1[l] } else { g1n };
                g2[l] = if was { g2[l] } else { g2n };
                rn[l] = if was { rn[l] } else { rnn };
                s[l] = if was { sl } else { sl + d };
                let now = was | accept;
                done[l] = now;
                all &= now;
            }
            if all {
                break;
            }
        }
        NewtonLanes { g1, g2, rn, done }
    }
}

impl Lanes8 {
    /// Lanes for planets `1..n_bodies` of the democratic-heliocentric arrays `x`, `u`
    /// (slot 0, the barycentre, is not held here), `gm[i] = G m_i`, GR prefactors `gr_k`,
    /// and pair thresholds `thr2` (row-major `n_bodies^2`, entry `i * n + j`, `i < j`).
    /// Panics if there are more than [`LANES`] planets (the caller checks).
    pub fn new(x: &[[f64; 3]], u: &[[f64; 3]], gm: &[f64], gr_k: &[f64], thr2: &[f64]) -> Self {
        let nb = gm.len();
        let n = nb - 1;
        let mut l8 = Lanes8::empty(n, gm[0]);
        for l in 0..n {
            l8.gm2[l] = gm[l + 1];
            l8.kgr.0[l] = gr_k[l + 1];
            l8.gm2[l + LANES] = l8.gm2[l];
        }
        l8.load_state(x, u);
        l8.load_thresholds(thr2, nb);
        l8
    }

    /// `n` planets about `G m_0 = mu`, every planet's lane at rest at the origin, no masses,
    /// no GR, no thresholds (the constructors fill them in). The dummy lanes `n..LANES` are
    /// massless, on circular orbits far from everything and from each other (their radii
    /// differ by [`DUMMY_RADIUS_AU`]). Panics if `n > LANES` (the callers check) or `mu` is
    /// not > 0.
    fn empty(n: usize, mu: f64) -> Self {
        assert!(
            n <= LANES,
            "a lane group holds at most {LANES} planets, got {n}"
        );
        assert!(
            mu > 0.0 && mu.is_finite(),
            "Lanes8 needs G m_0 > 0 (the dummy lanes orbit it), got {mu}"
        );
        let mut l8 = Lanes8 {
            n,
            mu,
            mu_k: Lane([mu; LANES]),
            x: [Lane::default(); 3],
            u: [Lane::default(); 3],
            gm2: [0.0; 2 * LANES],
            kgr: Lane::default(),
            thr2: [Lane::default(); 4],
            thr_src: (0, [[None; LANES]; 4]),
            isa: kernels_for_cpu(),
        };
        for l in n..LANES {
            let r = DUMMY_RADIUS_AU * (l + 1) as f64;
            l8.x[0].0[l] = r;
            l8.u[1].0[l] = (mu / r).sqrt();
        }
        l8
    }

    /// A lane group for the Jacobi map: planets `1..=mu_kep.len()` of the arrays later given
    /// to [`Lanes8::load_state`], each drifting about its own Kepler parameter `mu_kep[l]`
    /// (`G eta_i`), with masses `gm[l] = G m_i` for [`Lanes8::pair_accelerations`]. Dummy
    /// lanes (massless) orbit `mu0`. At most [`LANES`] planets per group (the caller splits
    /// larger systems into groups).
    pub fn drift_group(mu0: f64, mu_kep: &[f64], gm: &[f64]) -> Self {
        let n = mu_kep.len();
        let mut l8 = Lanes8::empty(n, mu0);
        l8.mu_k.0[..n].copy_from_slice(mu_kep);
        l8.gm2[..n].copy_from_slice(&gm[..n]);
        l8.gm2[LANES..LANES + n].copy_from_slice(&gm[..n]);
        l8
    }

    /// The lanes' positions and (mutable) velocities with the pair constants (`G m` per
    /// lane, twice over, and the thresholds per shift): what the fused Jacobi kick of
    /// [`super::jacobi_lanes`] works on in place.
    pub(crate) fn kick_view(
        &mut self,
    ) -> (&[Lane; 3], &mut [Lane; 3], &[f64; 2 * LANES], &[Lane; 4]) {
        (&self.x, &mut self.u, &self.gm2, &self.thr2)
    }

    /// The periodic check of the lanes' orbits on AVX-512 (`None` on other kernels): for the
    /// planets' lanes, whether every state is finite and bound about its Kepler parameter,
    /// and their semi-major axes `a = -mu / (2 E)` into `a[1..=n]` (bit for bit what the
    /// scalar check computes from the same state).
    pub(crate) fn bound_orbits(&self, a: &mut [f64]) -> Option<bool> {
        if self.isa != LaneIsa::Avx512 {
            return None;
        }
        #[cfg(target_arch = "x86_64")]
        {
            // SAFETY: `isa` is only ever set to a supported instruction set (new, set_isa).
            let (ok, al) = unsafe { avx512::bound_orbits(self) };
            // (A loop: n <= 8 values, cheaper than the call of a copy.)
            for (dst, &v) in a[1..=self.n].iter_mut().zip(&al[..self.n]) {
                *dst = v;
            }
            let planets = ((1u32 << self.n) - 1) as u8;
            Some(ok & planets == planets)
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            unreachable!("AVX-512 kernels off x86-64: {}", a.len())
        }
    }

    /// The kernels in use (by default [`kernels_for_cpu`]).
    pub fn isa(&self) -> LaneIsa {
        self.isa
    }

    /// Selects the kernels (e.g. the portable ones, to compare); refused (false, nothing
    /// changed) when this CPU cannot run them.
    pub fn set_isa(&mut self, isa: LaneIsa) -> bool {
        let ok = is_supported(isa);
        if ok {
            self.isa = isa;
        }
        ok
    }

    /// Copies planets `1..=n` of `x`, `u` into the lanes.
    pub fn load_state(&mut self, x: &[[f64; 3]], u: &[[f64; 3]]) {
        for l in 0..self.n {
            for k in 0..3 {
                self.x[k].0[l] = x[l + 1][k];
                self.u[k].0[l] = u[l + 1][k];
            }
        }
    }

    /// Copies the lanes back into planets `1..=n` of `x`, `u`.
    pub fn store_state(&self, x: &mut [[f64; 3]], u: &mut [[f64; 3]]) {
        for l in 0..self.n {
            for k in 0..3 {
                x[l + 1][k] = self.x[k].0[l];
                u[l + 1][k] = self.u[k].0[l];
            }
        }
    }

    /// Copies the pair thresholds (row-major `nb x nb`, upper triangle) into the shifts.
    pub fn load_thresholds(&mut self, thr2: &[f64], nb: usize) {
        if self.thr_src.0 != nb {
            self.thr_src = (nb, Self::threshold_sources(self.n, nb));
        }
        let src = &self.thr_src.1;
        for s in 0..4 {
            for l in 0..LANES {
                // The sources were built for `nb` bodies: in `thr2` (`nb^2` entries) or 0.
                self.thr2[s].0[l] = src[s][l].map_or(0.0, |k| thr2[k as usize]);
            }
        }
    }

    /// Where each lane's threshold of each shift is in a row-major `nb x nb` table (the
    /// pair of [`pair_of_shift`]; `None` for a lane without a pair).
    fn threshold_sources(n: usize, nb: usize) -> [[Option<u32>; LANES]; 4] {
        let mut src = [[None; LANES]; 4];
        for (s, row) in src.iter_mut().enumerate() {
            for (l, k) in row.iter_mut().enumerate() {
                *k = pair_of_shift(s, l, n).map(|(i, j)| (i * nb + j) as u32);
            }
        }
        src
    }

    /// Kepler drift of every lane by `h` (yr) about `G m_0`.
    pub fn drift(&mut self, h: f64) -> DriftReport {
        match self.isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `isa` is only ever set to a supported instruction set (new, set_isa).
            LaneIsa::Avx512 => unsafe { self.drift_avx512(h) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above.
            LaneIsa::Avx2 => unsafe { self.drift_avx2(h) },
            _ => self.drift_generic(h),
        }
    }

    /// The interaction part of the step: jump by `h_jump`, kick by `h_kick` (planet-planet
    /// forces and the GR term), jump by `h_jump` again. Returns the largest
    /// `threshold^2 / r^2` over the pairs (> 1: a pair is inside its threshold).
    pub fn interaction(&mut self, h_jump: f64, h_kick: f64) -> f64 {
        match self.isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `isa` is only ever set to a supported instruction set (new, set_isa).
            LaneIsa::Avx512 => unsafe { self.interaction_avx512(h_jump, h_kick) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above.
            LaneIsa::Avx2 => unsafe { self.interaction_avx2(h_jump, h_kick) },
            _ => self.interaction_body(h_jump, h_kick),
        }
    }

    /// Adds the planet-planet accelerations `sum_{j != i} G m_j (x_j - x_i) / |x_j - x_i|^3`
    /// of planets `1..=n` at positions `pos` (any frame: only differences enter) to `acc`
    /// (same indexing, slot 0 untouched). The lanes' own state is not changed (the dummy
    /// lanes are massless and far away). Returns the largest `threshold^2 / r^2` over the
    /// pairs (thresholds from [`Lanes8::load_thresholds`]).
    pub fn pair_accelerations(&self, pos: &[[f64; 3]], acc: &mut [[f64; 3]]) -> f64 {
        let mut x = [self.x[0].0, self.x[1].0, self.x[2].0];
        for l in 0..self.n {
            for c in 0..3 {
                x[c][l] = pos[l + 1][c];
            }
        }
        let (a, worst) = match self.isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `isa` is only ever set to a supported instruction set (new, set_isa).
            LaneIsa::Avx512 => unsafe { self.pair_acc_avx512(&x) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as above.
            LaneIsa::Avx2 => unsafe { self.pair_acc_avx2(&x) },
            _ => self.pair_acc_body(&x),
        };
        for l in 0..self.n {
            for c in 0..3 {
                acc[l + 1][c] += a[c][l];
            }
        }
        worst
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn pair_acc_avx512(&self, x: &[[f64; LANES]; 3]) -> ([[f64; LANES]; 3], f64) {
        self.pair_acc_body(x)
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn pair_acc_avx2(&self, x: &[[f64; LANES]; 3]) -> ([[f64; LANES]; 3], f64) {
        self.pair_acc_body(x)
    }

    /// The four lane shifts of the kick (as in `kick_body`) on the positions `x`.
    #[inline(always)]
    fn pair_acc_body(&self, x: &[[f64; LANES]; 3]) -> ([[f64; LANES]; 3], f64) {
        let mut gm = [0.0; LANES];
        gm.copy_from_slice(&self.gm2[..LANES]);
        let mut a = [[0.0; LANES]; 3];
        let mut worst = [0.0f64; LANES];
        shift_pass::<1>(x, &gm, &self.thr2[0].0, &mut a, &mut worst);
        shift_pass::<2>(x, &gm, &self.thr2[1].0, &mut a, &mut worst);
        shift_pass::<3>(x, &gm, &self.thr2[2].0, &mut a, &mut worst);
        shift_pass::<4>(x, &gm, &self.thr2[3].0, &mut a, &mut worst);
        (a, worst.iter().fold(0.0, |m, &w| m.max(w)))
    }

    /// The jump `x_i += h sum_j G m_j u_j / (G m_0)`.
    #[inline(always)]
    fn jump(&mut self, h: f64) {
        let f = h / self.mu;
        for k in 0..3 {
            // Pairwise sum: a short dependency chain, in a fixed order (reproducible).
            let mut w = [0.0; LANES];
            for l in 0..LANES {
                w[l] = self.gm2[l] * self.u[k].0[l];
            }
            let p = ((w[0] + w[1]) + (w[2] + w[3])) + ((w[4] + w[5]) + (w[6] + w[7]));
            let dx = f * p;
            for l in 0..LANES {
                self.x[k].0[l] += dx;
            }
        }
    }

    #[inline(always)]
    fn interaction_body(&mut self, h_jump: f64, h_kick: f64) -> f64 {
        self.jump(h_jump);
        let worst = self.kick_body(h_kick);
        self.jump(h_jump);
        worst
    }

    /// The pair (body indices, `r^2`) with the largest `threshold^2 / r^2`, if any pair has
    /// a threshold: the scalar scan run when [`Lanes8::interaction`] reports an encounter.
    pub fn closest_pair(&self) -> Option<(usize, usize, f64)> {
        let mut best: Option<(usize, usize, f64, f64)> = None;
        for s in 0..4 {
            for l in 0..LANES {
                let t2 = self.thr2[s].0[l];
                let Some((i, j)) = pair_of_shift(s, l, self.n).filter(|_| t2 != 0.0) else {
                    continue;
                };
                let mut r2 = 0.0;
                for k in 0..3 {
                    let d = self.x[k].0[j - 1] - self.x[k].0[i - 1];
                    r2 += d * d;
                }
                let ratio = t2 / r2;
                if best.is_none_or(|b| ratio > b.3) {
                    best = Some((i, j, r2, ratio));
                }
            }
        }
        best.map(|(i, j, r2, _)| (i, j, r2))
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn drift_avx512(&mut self, h: f64) -> DriftReport {
        let good = avx512::drift(self, h);
        if good == 0xff {
            return DriftReport::default();
        }
        self.scalar_fallback(&core::array::from_fn(|l| good & (1 << l) != 0), h)
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn drift_avx2(&mut self, h: f64) -> DriftReport {
        self.drift_body(h)
    }
    fn drift_generic(&mut self, h: f64) -> DriftReport {
        self.drift_body(h)
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn interaction_avx512(&mut self, h_jump: f64, h_kick: f64) -> f64 {
        avx512::interaction(self, h_jump, h_kick)
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn interaction_avx2(&mut self, h_jump: f64, h_kick: f64) -> f64 {
        self.interaction_body(h_jump, h_kick)
    }

    /// The drift, written lane by lane without branches (compiled per instruction set).
    #[inline(always)]
    fn drift_body(&mut self, h: f64) -> DriftReport {
        let mut st = self.drift_setup(h);
        let NewtonLanes { g1, g2, rn, done } = st.newton(h);
        // Update the converged lanes in place; the others are redone below.
        let muk = self.mu_k.0;
        let mut ok = [false; LANES];
        for l in 0..LANES {
            let mu = muk[l];
            let sl = st.s[l];
            let z = st.beta[l] * sl * sl;
            let rn = rn[l];
            let fm1 = -mu * g2[l] * st.inv_r0[l];
            let g = st.r0[l] * g1[l] + st.eta0[l] * g2[l];
            // gdot - 1 as in the scalar solver (from the Lagrange identity while f > 0.5),
            // without a branch, and with the two divisions independent of each other.
            let f = 1.0 + fm1;
            let inv_rn = 1.0 / rn;
            let inv_f = 1.0 / f;
            let fdot = -mu * g1[l] * st.inv_r0[l] * inv_rn;
            let gdm1 = if f > 0.5 {
                (fdot * g - fm1) * inv_f
            } else {
                -mu * g2[l] * inv_rn
            };
            let good = done[l] & (z.abs() <= 1.0) & (fm1 + g + fdot + gdm1).is_finite();
            ok[l] = good;
            let (fm1, g, fdot, gdm1) = if good {
                (fm1, g, fdot, gdm1)
            } else {
                (0.0, 0.0, 0.0, 0.0)
            };
            let (x0, x1, x2) = (self.x[0].0[l], self.x[1].0[l], self.x[2].0[l]);
            let (v0, v1, v2) = (self.u[0].0[l], self.u[1].0[l], self.u[2].0[l]);
            self.x[0].0[l] = x0 + (fm1 * x0 + g * v0);
            self.x[1].0[l] = x1 + (fm1 * x1 + g * v1);
            self.x[2].0[l] = x2 + (fm1 * x2 + g * v2);
            self.u[0].0[l] = v0 + (fdot * x0 + gdm1 * v0);
            self.u[1].0[l] = v1 + (fdot * x1 + gdm1 * v1);
            self.u[2].0[l] = v2 + (fdot * x2 + gdm1 * v2);
        }
        self.scalar_fallback(&ok, h)
    }

    /// Setup and the fourth-order series guess: the reversion of
    /// t(s) / r0 = s + c2 s^2 + c3 s^3 + c4 s^4 + ..., c2 = eta0 / (2 r0), c3 = zeta0 / (6 r0),
    /// c4 = -beta eta0 / (24 r0), is u - c2 u^2 + (2 c2^2 - c3) u^3
    /// + (5 c2 c3 - 5 c2^3 - c4) u^4 with u = dt / r0 (kepler::drift_staged stops at u^3).
    #[inline(always)]
    fn drift_setup(&self, h: f64) -> LaneOrbits {
        let muk = self.mu_k.0;
        let mut st = LaneOrbits {
            r0: [0.0; LANES],
            inv_r0: [0.0; LANES],
            eta0: [0.0; LANES],
            zeta0: [0.0; LANES],
            beta: [0.0; LANES],
            s: [0.0; LANES],
        };
        for l in 0..LANES {
            let mu = muk[l];
            let (x0, x1, x2) = (self.x[0].0[l], self.x[1].0[l], self.x[2].0[l]);
            let (v0, v1, v2) = (self.u[0].0[l], self.u[1].0[l], self.u[2].0[l]);
            let r = (x0 * x0 + x1 * x1 + x2 * x2).sqrt();
            let inv_r = 1.0 / r;
            let vv = v0 * v0 + v1 * v1 + v2 * v2;
            let eta = x0 * v0 + x1 * v1 + x2 * v2;
            let b = 2.0 * mu * inv_r - vv;
            let z0 = mu - b * r;
            let uu = h * inv_r;
            let k2 = 0.5 * eta * inv_r;
            let k3 = z0 * inv_r * (1.0 / 6.0);
            let k4 = -b * eta * inv_r * (1.0 / 24.0);
            let a3 = 2.0 * k2 * k2 - k3;
            let a4 = 5.0 * k2 * (k3 - k2 * k2) - k4;
            st.r0[l] = r;
            st.inv_r0[l] = inv_r;
            st.eta0[l] = eta;
            st.zeta0[l] = z0;
            st.beta[l] = b;
            st.s[l] = uu * (1.0 + uu * (-k2 + uu * (a3 + uu * a4)));
        }
        st
    }

    /// Redoes the lanes not marked `ok` (left unchanged by the vector drift) with the scalar
    /// staged solver.
    fn scalar_fallback(&mut self, ok: &[bool; LANES], h: f64) -> DriftReport {
        let mut rep = DriftReport::default();
        if ok.iter().all(|&o| o) {
            return rep;
        }
        for (l, &good) in ok.iter().enumerate() {
            if good {
                continue;
            }
            rep.scalar_lanes += 1;
            let mut r = [self.x[0].0[l], self.x[1].0[l], self.x[2].0[l]];
            let mut v = [self.u[0].0[l], self.u[1].0[l], self.u[2].0[l]];
            let st = kepler_drift(self.mu_k.0[l], &mut r, &mut v, h);
            if !st.is_ok() && rep.failed_body.is_none() && l < self.n {
                rep.failed_body = Some(l + 1);
            }
            for k in 0..3 {
                self.x[k].0[l] = r[k];
                self.u[k].0[l] = v[k];
            }
        }
        rep
    }

    /// The kick, four lane shifts (see the module docs), compiled per instruction set.
    #[inline(always)]
    fn kick_body(&mut self, h: f64) -> f64 {
        let x = [self.x[0].0, self.x[1].0, self.x[2].0];
        let mut gm = [0.0; LANES];
        gm.copy_from_slice(&self.gm2[..LANES]);
        let mut a = [[0.0; LANES]; 3];
        let mut worst = [0.0f64; LANES];
        shift_pass::<1>(&x, &gm, &self.thr2[0].0, &mut a, &mut worst);
        shift_pass::<2>(&x, &gm, &self.thr2[1].0, &mut a, &mut worst);
        shift_pass::<3>(&x, &gm, &self.thr2[2].0, &mut a, &mut worst);
        shift_pass::<4>(&x, &gm, &self.thr2[3].0, &mut a, &mut worst);
        let any_gr = self.kgr.0.iter().any(|&k| k != 0.0);
        for l in 0..LANES {
            let (x0, x1, x2) = (x[0][l], x[1][l], x[2][l]);
            let fgr = if any_gr {
                let r2 = x0 * x0 + x1 * x1 + x2 * x2;
                self.kgr.0[l] / (r2 * r2)
            } else {
                0.0
            };
            self.u[0].0[l] += h * (a[0][l] - fgr * x0);
            self.u[1].0[l] += h * (a[1][l] - fgr * x1);
            self.u[2].0[l] += h * (a[2][l] - fgr * x2);
        }
        worst.iter().fold(0.0, |m, &w| m.max(w))
    }
}

/// `v` rotated so that lane `l` holds lane `l + K (mod 8)` (a register permutation once
/// `K` is a constant).
#[inline(always)]
fn rot_from_ahead<const K: usize>(v: &[f64; LANES]) -> [f64; LANES] {
    core::array::from_fn(|l| v[(l + K) % LANES])
}

/// `v` rotated so that lane `l` holds lane `l - K (mod 8)`.
#[inline(always)]
fn rot_from_behind<const K: usize>(v: &[f64; LANES]) -> [f64; LANES] {
    core::array::from_fn(|l| v[(l + LANES - K) % LANES])
}

/// Pairs `(l, l + K mod 8)` of one lane shift: the pull of `l + K` on `l`, and for K < 4 the
/// reaction on `l + K`, rotated back to its own lane (K = 4 sees each pair from both ends).
#[inline(always)]
fn shift_pass<const K: usize>(
    x: &[[f64; LANES]; 3],
    gm: &[f64; LANES],
    thr2: &[f64; LANES],
    a: &mut [[f64; LANES]; 3],
    worst: &mut [f64; LANES],
) {
    let xr = [
        rot_from_ahead::<K>(&x[0]),
        rot_from_ahead::<K>(&x[1]),
        rot_from_ahead::<K>(&x[2]),
    ];
    let gmr = rot_from_ahead::<K>(gm);
    let mut d = [[0.0; LANES]; 3];
    let mut r2 = [0.0; LANES];
    for l in 0..LANES {
        for c in 0..3 {
            d[c][l] = xr[c][l] - x[c][l];
        }
        r2[l] = d[0][l] * d[0][l] + d[1][l] * d[1][l] + d[2][l] * d[2][l];
    }
    let y: [f64; LANES] = core::array::from_fn(|l| 1.0 / r2[l].sqrt());
    let mut t = [[0.0; LANES]; 3];
    for l in 0..LANES {
        let (d0, d1, d2) = (d[0][l], d[1][l], d[2][l]);
        let ir2 = y[l] * y[l];
        let ir3 = ir2 * y[l];
        let fi = gmr[l] * ir3;
        a[0][l] += fi * d0;
        a[1][l] += fi * d1;
        a[2][l] += fi * d2;
        worst[l] = worst[l].max(thr2[l] * ir2);
        let fj = gm[l] * ir3;
        t[0][l] = fj * d0;
        t[1][l] = fj * d1;
        t[2][l] = fj * d2;
    }
    if K < 4 {
        for c in 0..3 {
            let back = rot_from_behind::<K>(&t[c]);
            for l in 0..LANES {
                a[c][l] -= back[l];
            }
        }
    }
}

/// The drift and the interaction step written with AVX-512 intrinsics: the whole lane group
/// in one register per coordinate, the lane shifts as register permutations. Same equations
/// and steps as [`Lanes8::drift_body`] and [`Lanes8::interaction_body`] (the portable
/// versions used on other CPUs and as the oracle in the tests), with fused multiply-adds,
/// and with one change in the kick and in the drift's `1/r`: the inverse square root is
/// AVX-512's 14-bit estimate refined by two Newton steps `y <- y (3 - x y^2) / 2`
/// (relative error 2^-14 -> 1.5 e^2 = 5.4e-9 -> 4.4e-17, then the rounding of the last
/// multiply: about an ulp, like sqrt and division), which
/// replaces a square root and a division, the two slowest instructions of the kick.
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx512 {
    use super::{Lane, Lanes8, C2, C3, LANES, LANE_ACCEPT, LANE_NEWTON_MAX_ITER};
    use std::arch::x86_64::*;

    /// Lane indices `(l + k) mod 8` for k = 0..8.
    const fn ahead(k: usize) -> [i64; LANES] {
        let mut t = [0i64; LANES];
        let mut l = 0;
        while l < LANES {
            t[l] = ((l + k) % LANES) as i64;
            l += 1;
        }
        t
    }
    const AHEAD: [[i64; LANES]; 5] = [ahead(0), ahead(1), ahead(2), ahead(3), ahead(4)];
    /// `(l - k) mod 8`, i.e. `(l + 8 - k) mod 8`.
    const BEHIND: [[i64; LANES]; 4] = [ahead(0), ahead(7), ahead(6), ahead(5)];

    #[inline]
    #[target_feature(enable = "avx512f")]
    fn idx(t: &[i64; LANES]) -> __m512i {
        // SAFETY: 8 i64 = 64 bytes; unaligned load.
        unsafe { _mm512_loadu_si512(t.as_ptr().cast()) }
    }

    /// The three coordinates of a lane group into registers.
    #[inline]
    #[target_feature(enable = "avx512f")]
    pub(crate) fn load3(v: &[Lane; 3]) -> [__m512d; 3] {
        // SAFETY: `Lane` is 64-byte aligned and holds 8 f64.
        unsafe { [0, 1, 2].map(|c| _mm512_load_pd(v[c].0.as_ptr())) }
    }

    /// Registers back into a lane group.
    #[inline]
    #[target_feature(enable = "avx512f")]
    pub(crate) fn store3(v: &mut [Lane; 3], r: &[__m512d; 3]) {
        for c in 0..3 {
            // SAFETY: as in load3.
            unsafe { _mm512_store_pd(v[c].0.as_mut_ptr(), r[c]) }
        }
    }

    /// `a . b` lane by lane.
    #[inline]
    #[target_feature(enable = "avx512f")]
    pub(crate) fn dot3(a: &[__m512d; 3], b: &[__m512d; 3]) -> __m512d {
        _mm512_fmadd_pd(
            a[2],
            b[2],
            _mm512_fmadd_pd(a[1], b[1], _mm512_mul_pd(a[0], b[0])),
        )
    }

    #[inline]
    #[target_feature(enable = "avx512f")]
    pub(crate) fn inv_sqrt(x: __m512d) -> __m512d {
        let half_x = _mm512_mul_pd(_mm512_set1_pd(0.5), x);
        let three_halves = _mm512_set1_pd(1.5);
        let mut y = _mm512_rsqrt14_pd(x);
        for _ in 0..2 {
            let hy = _mm512_mul_pd(half_x, y);
            y = _mm512_mul_pd(y, _mm512_fnmadd_pd(hy, y, three_halves));
        }
        y
    }

    /// `x += h / (G m_0) * sum_l G m_l u_l` for the three coordinates.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn jump(x: &mut [__m512d; 3], u: &[__m512d; 3], gm: __m512d, f: f64) {
        for c in 0..3 {
            let p = _mm512_reduce_add_pd(_mm512_mul_pd(gm, u[c]));
            x[c] = _mm512_add_pd(x[c], _mm512_set1_pd(f * p));
        }
    }

    #[inline]
    #[target_feature(enable = "avx512f")]
    fn estrin(
        c: &[f64; super::TERMS],
        w: __m512d,
        w2: __m512d,
        w4: __m512d,
        w8: __m512d,
    ) -> __m512d {
        let s = |v: f64| _mm512_set1_pd(v);
        let b0 = _mm512_fmadd_pd(s(c[1]), w, s(c[0]));
        let b1 = _mm512_fmadd_pd(s(c[3]), w, s(c[2]));
        let b2 = _mm512_fmadd_pd(s(c[5]), w, s(c[4]));
        let b3 = _mm512_fmadd_pd(s(c[7]), w, s(c[6]));
        let b4 = _mm512_fmadd_pd(s(c[9]), w, s(c[8]));
        let d0 = _mm512_fmadd_pd(b1, w2, b0);
        let d1 = _mm512_fmadd_pd(b3, w2, b2);
        _mm512_fmadd_pd(b4, w8, _mm512_fmadd_pd(d1, w4, d0))
    }

    /// [`super::reversion`] lane by lane.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn reversion(beta: __m512d, t2: __m512d, t3: __m512d, dn: __m512d) -> __m512d {
        let s = |v: f64| _mm512_set1_pd(v);
        let (mul, fma) = (_mm512_mul_pd, _mm512_fmadd_pd);
        let dn2 = mul(dn, dn);
        let p = mul(mul(s(0.5), t2), dn);
        let q = mul(mul(s(1.0 / 6.0), t3), dn2);
        let r = mul(beta, dn2);
        let c0 = fma(q, fma(s(3.0), q, fma(r, s(1.0 / 20.0), s(-1.0))), s(1.0));
        let c1 = fma(
            q,
            fma(s(-28.0), q, fma(s(-14.0 / 15.0), r, s(5.0))),
            fma(r, fma(r, s(-1.0 / 360.0), s(1.0 / 12.0)), s(-1.0)),
        );
        let c2 = fma(s(-21.0), q, fma(s(-0.5), r, s(2.0)));
        let c3 = fma(s(84.0), q, fma(s(7.0 / 3.0), r, s(-5.0)));
        let p2 = mul(p, p);
        let e45 = fma(s(-42.0), p, s(14.0));
        let e23 = fma(c3, p, c2);
        let e01 = fma(c1, p, c0);
        fma(p2, fma(p2, e45, e23), e01)
    }

    /// [`super::radius_after`] lane by lane.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn radius_after(beta: __m512d, t1: __m512d, t2: __m512d, t3: __m512d, d: __m512d) -> __m512d {
        let s = |v: f64| _mm512_set1_pd(v);
        let (mul, fma) = (_mm512_mul_pd, _mm512_fmadd_pd);
        let c2 = mul(s(0.5), t3);
        let c3 = mul(mul(s(-1.0 / 6.0), beta), t2);
        let c4 = mul(mul(s(-1.0 / 24.0), beta), t3);
        let c5 = mul(mul(s(1.0 / 120.0), mul(beta, beta)), t2);
        let d2 = mul(d, d);
        fma(d2, fma(d2, fma(c5, d, c4), fma(c3, d, c2)), fma(t2, d, t1))
    }

    /// [`super::short_g`] lane by lane.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn short_g(beta: __m512d, d: __m512d) -> (__m512d, __m512d, __m512d) {
        let s = |v: f64| _mm512_set1_pd(v);
        let (mul, fnm) = (_mm512_mul_pd, _mm512_fnmadd_pd);
        let dd = mul(d, d);
        let z = mul(beta, dd);
        let g0 = fnm(
            z,
            fnm(z, fnm(z, s(1.0 / 720.0), s(1.0 / 24.0)), s(0.5)),
            s(1.0),
        );
        let g1 = mul(d, fnm(z, fnm(z, s(1.0 / 120.0), s(1.0 / 6.0)), s(1.0)));
        let g2 = mul(dd, fnm(z, fnm(z, s(1.0 / 720.0), s(1.0 / 24.0)), s(0.5)));
        (g0, g1, g2)
    }

    /// The invariants of each lane's orbit and the first guess of its universal anomaly.
    struct Setup {
        r0: __m512d,
        inv_r: __m512d,
        eta: __m512d,
        beta: __m512d,
        zeta: __m512d,
        s: __m512d,
    }

    /// Setup and the fourth-order series guess (as in drift_body).
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn setup(x: &[__m512d; 3], u: &[__m512d; 3], mu: __m512d, hv: __m512d) -> Setup {
        let s1 = |v: f64| _mm512_set1_pd(v);
        let one = s1(1.0);
        let r2 = dot3(x, x);
        let inv_r = inv_sqrt(r2);
        let r0 = _mm512_mul_pd(r2, inv_r);
        let vv = dot3(u, u);
        let eta = dot3(x, u);
        let beta = _mm512_fmsub_pd(_mm512_add_pd(mu, mu), inv_r, vv);
        let zeta = _mm512_fnmadd_pd(beta, r0, mu);
        let uu = _mm512_mul_pd(hv, inv_r);
        let k2 = _mm512_mul_pd(_mm512_mul_pd(s1(0.5), eta), inv_r);
        let k3 = _mm512_mul_pd(_mm512_mul_pd(zeta, inv_r), s1(1.0 / 6.0));
        let k4 = _mm512_mul_pd(
            _mm512_mul_pd(_mm512_mul_pd(beta, eta), inv_r),
            s1(-1.0 / 24.0),
        );
        let k22 = _mm512_mul_pd(k2, k2);
        let a3 = _mm512_fmsub_pd(s1(2.0), k22, k3);
        let a4 = _mm512_fmsub_pd(_mm512_mul_pd(s1(5.0), k2), _mm512_sub_pd(k3, k22), k4);
        let poly = _mm512_fmadd_pd(uu, a4, a3);
        let poly = _mm512_fmsub_pd(uu, poly, k2);
        let poly = _mm512_fmadd_pd(uu, poly, one);
        let s = _mm512_mul_pd(uu, poly);
        Setup {
            r0,
            inv_r,
            eta,
            beta,
            zeta,
            s,
        }
    }

    /// The solved anomaly of each lane with G1 and G2 there, and the lanes that converged.
    struct Solved {
        s: __m512d,
        g1: __m512d,
        g2: __m512d,
        rn: __m512d,
        done: __mmask8,
    }

    /// Lock-step Newton with the sixth-order reversion step and acceptance (as in
    /// drift_body).
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn newton(st: &Setup, hv: __m512d) -> Solved {
        let s1 = |v: f64| _mm512_set1_pd(v);
        let one = s1(1.0);
        let (r0, eta, beta, zeta) = (st.r0, st.eta, st.beta, st.zeta);
        let mut s = st.s;
        let mut g1 = _mm512_setzero_pd();
        let mut g2 = _mm512_setzero_pd();
        let mut rn = _mm512_setzero_pd();
        let mut done: __mmask8 = 0;
        let neg_beta = _mm512_sub_pd(_mm512_setzero_pd(), beta);
        for _ in 0..LANE_NEWTON_MAX_ITER {
            let s2 = _mm512_mul_pd(s, s);
            let s3 = _mm512_mul_pd(s2, s);
            let w = _mm512_mul_pd(neg_beta, s2);
            let w2 = _mm512_mul_pd(w, w);
            let w4 = _mm512_mul_pd(w2, w2);
            let w8 = _mm512_mul_pd(w4, w4);
            let c2 = estrin(&C2, w, w2, w4, w8);
            let c3 = estrin(&C3, w, w2, w4, w8);
            let gg2 = _mm512_mul_pd(c2, s2);
            let gg3 = _mm512_mul_pd(c3, s3);
            let gg1 = _mm512_fnmadd_pd(beta, gg3, s);
            let gg0 = _mm512_fnmadd_pd(beta, gg2, one);
            let q = _mm512_fmadd_pd(zeta, gg2, _mm512_mul_pd(eta, gg1));
            let t1 = _mm512_add_pd(r0, q);
            let inv_t1 = _mm512_div_pd(one, t1);
            let num = _mm512_sub_pd(
                _mm512_fmsub_pd(s, q, _mm512_fmadd_pd(zeta, gg3, _mm512_mul_pd(eta, gg2))),
                _mm512_sub_pd(_mm512_setzero_pd(), hv),
            );
            let dn = _mm512_fmsub_pd(num, inv_t1, s);
            let t2 = _mm512_fmadd_pd(zeta, gg1, _mm512_mul_pd(eta, gg0));
            let t3 = _mm512_fmsub_pd(zeta, gg0, _mm512_mul_pd(_mm512_mul_pd(beta, eta), gg1));
            let f = reversion(
                beta,
                _mm512_mul_pd(t2, inv_t1),
                _mm512_mul_pd(t3, inv_t1),
                dn,
            );
            let d = _mm512_mul_pd(dn, f);
            let accept = _mm512_cmp_pd_mask::<_CMP_LE_OQ>(
                _mm512_abs_pd(dn),
                _mm512_mul_pd(s1(LANE_ACCEPT), _mm512_abs_pd(s)),
            );
            let (g0d, g1d, g2d) = short_g(beta, d);
            let g1n = _mm512_fmadd_pd(gg0, g1d, _mm512_mul_pd(gg1, g0d));
            let g2n = _mm512_fmadd_pd(gg0, g2d, _mm512_fmadd_pd(gg1, g1d, gg2));
            let todo = !done;
            g1 = _mm512_mask_mov_pd(g1, todo, g1n);
            g2 = _mm512_mask_mov_pd(g2, todo, g2n);
            rn = _mm512_mask_mov_pd(rn, todo, radius_after(beta, t1, t2, t3, d));
            s = _mm512_mask_add_pd(s, todo, s, d);
            done |= accept;
            if done == 0xff {
                break;
            }
        }
        Solved {
            s,
            g1,
            g2,
            rn,
            done,
        }
    }

    /// The vector part of [`Lanes8::drift`]: returns which lanes were advanced; the others
    /// are left unchanged for the scalar fallback.
    #[target_feature(enable = "avx512f")]
    pub(super) fn drift(l8: &mut Lanes8, h: f64) -> u8 {
        let s1 = |v: f64| _mm512_set1_pd(v);
        let (x, u) = (load3(&l8.x), load3(&l8.u));
        // SAFETY: `Lane` is 64-byte aligned and holds 8 f64.
        let mu = unsafe { _mm512_load_pd(l8.mu_k.0.as_ptr()) };
        let hv = s1(h);
        let one = s1(1.0);
        let st = setup(&x, &u, mu, hv);
        let Solved {
            s,
            g1,
            g2,
            rn,
            done,
        } = newton(&st, hv);
        let (r0, inv_r, eta, beta) = (st.r0, st.inv_r, st.eta, st.beta);
        // Final update (as in drift_body), computed on every lane; the lanes that are not
        // good keep their state (blended at the end, off the critical path).
        let z = _mm512_mul_pd(beta, _mm512_mul_pd(s, s));
        let neg_mu_inv_r = _mm512_sub_pd(_mm512_setzero_pd(), _mm512_mul_pd(mu, inv_r));
        let neg_mu = _mm512_sub_pd(_mm512_setzero_pd(), mu);
        let fm1 = _mm512_mul_pd(neg_mu_inv_r, g2);
        let g = _mm512_fmadd_pd(eta, g2, _mm512_mul_pd(r0, g1));
        let f = _mm512_add_pd(one, fm1);
        let inv_rn = _mm512_div_pd(one, rn);
        let inv_f = _mm512_div_pd(one, f);
        let fdot = _mm512_mul_pd(_mm512_mul_pd(neg_mu_inv_r, g1), inv_rn);
        let gd_identity = _mm512_mul_pd(_mm512_fmsub_pd(fdot, g, fm1), inv_f);
        let gd_direct = _mm512_mul_pd(_mm512_mul_pd(neg_mu, g2), inv_rn);
        let use_f = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(f, s1(0.5));
        let gdm1 = _mm512_mask_mov_pd(gd_direct, use_f, gd_identity);
        let sum = _mm512_add_pd(_mm512_add_pd(fm1, g), _mm512_add_pd(fdot, gdm1));
        // Finite: sum - sum == 0 fails for inf and NaN.
        let finite = _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(_mm512_sub_pd(sum, sum), _mm512_setzero_pd());
        let in_range = _mm512_cmp_pd_mask::<_CMP_LE_OQ>(_mm512_abs_pd(z), one);
        // The positions (all the kick that follows needs first) are written on the lanes
        // that converged in range without waiting for the velocities' two divisions and
        // the finiteness test that needs them; a lane that then fails it gets its old
        // position back below. The same values as blending both with `good`.
        let advanced = done & in_range;
        let mut xn = x;
        for c in 0..3 {
            let xc = _mm512_add_pd(x[c], _mm512_fmadd_pd(fm1, x[c], _mm512_mul_pd(g, u[c])));
            xn[c] = _mm512_mask_mov_pd(x[c], advanced, xc);
        }
        store3(&mut l8.x, &xn);
        let good = advanced & finite;
        let mut un = u;
        for c in 0..3 {
            let uc = _mm512_add_pd(u[c], _mm512_fmadd_pd(fdot, x[c], _mm512_mul_pd(gdm1, u[c])));
            un[c] = _mm512_mask_mov_pd(u[c], good, uc);
        }
        store3(&mut l8.u, &un);
        if good != advanced {
            for c in 0..3 {
                xn[c] = _mm512_mask_mov_pd(xn[c], advanced & !good, x[c]);
            }
            store3(&mut l8.x, &xn);
        }
        good
    }

    /// The planet-pair accelerations `sum_{j != i} G m_j (x_j - x_i) / |x_j - x_i|^3` of the
    /// lanes at positions `x` (any frame: only differences enter), `gm` = `G m` per lane, by
    /// the four lane shifts (module docs), and the largest `threshold^2 / r^2` per lane
    /// (`thr2` per shift, [`Lanes8::load_thresholds`]).
    #[inline]
    #[target_feature(enable = "avx512f")]
    pub(crate) fn pair_pass(
        x: &[__m512d; 3],
        gm: __m512d,
        thr2: &[Lane; 4],
    ) -> ([__m512d; 3], __m512d) {
        let zero = _mm512_setzero_pd();
        let mut a = [zero; 3];
        let mut worst = zero;
        for k in 1..=4usize {
            let ia = idx(&AHEAD[k]);
            // SAFETY: `Lane` is 64-byte aligned and holds 8 f64.
            let thr2 = unsafe { _mm512_load_pd(thr2[k - 1].0.as_ptr()) };
            let d = [
                _mm512_sub_pd(_mm512_permutexvar_pd(ia, x[0]), x[0]),
                _mm512_sub_pd(_mm512_permutexvar_pd(ia, x[1]), x[1]),
                _mm512_sub_pd(_mm512_permutexvar_pd(ia, x[2]), x[2]),
            ];
            let r2 = dot3(&d, &d);
            // r^2 = 0 (a degenerate state): 1/r = inf, as the portable sqrt and division
            // give, so the pair is flagged (rsqrt14 would lead to NaN via 0 * inf).
            let coincident = _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(r2, _mm512_setzero_pd());
            let y = _mm512_mask_mov_pd(inv_sqrt(r2), coincident, _mm512_set1_pd(f64::INFINITY));
            let ir2 = _mm512_mul_pd(y, y);
            let ir3 = _mm512_mul_pd(ir2, y);
            let fi = _mm512_mul_pd(_mm512_permutexvar_pd(ia, gm), ir3);
            for c in 0..3 {
                a[c] = _mm512_fmadd_pd(fi, d[c], a[c]);
            }
            // max(new, old): a NaN ratio (0 * inf, dummy pairs) returns old, never hides it.
            worst = _mm512_max_pd(_mm512_mul_pd(thr2, ir2), worst);
            if k < 4 {
                let ib = idx(&BEHIND[k]);
                let fj = _mm512_mul_pd(gm, ir3);
                for c in 0..3 {
                    let t = _mm512_mul_pd(fj, d[c]);
                    a[c] = _mm512_sub_pd(a[c], _mm512_permutexvar_pd(ib, t));
                }
            }
        }
        (a, worst)
    }

    /// Per lane: whether the state is finite and bound about the lane's Kepler parameter,
    /// and the semi-major axis `a = -mu / (2 E)`, `E = v^2 / 2 - mu / r`, by the operations
    /// of the scalar check (`Simulation::check`: products summed left to right, no fused
    /// multiply-add, correctly rounded square root and division), so the same bits.
    #[target_feature(enable = "avx512f")]
    pub(super) fn bound_orbits(l8: &Lanes8) -> (u8, [f64; LANES]) {
        let (x, u) = (load3(&l8.x), load3(&l8.u));
        // SAFETY: `Lane` is 64-byte aligned and holds 8 f64.
        let mu = unsafe { _mm512_load_pd(l8.mu_k.0.as_ptr()) };
        let dot = |a: &[__m512d; 3]| {
            let s = _mm512_add_pd(_mm512_mul_pd(a[0], a[0]), _mm512_mul_pd(a[1], a[1]));
            _mm512_add_pd(s, _mm512_mul_pd(a[2], a[2]))
        };
        let r = _mm512_sqrt_pd(dot(&x));
        let energy = _mm512_sub_pd(
            _mm512_mul_pd(_mm512_set1_pd(0.5), dot(&u)),
            _mm512_div_pd(mu, r),
        );
        let a = _mm512_div_pd(_mm512_mul_pd(_mm512_set1_pd(-0.5), mu), energy);
        // Bound: E < 0 (false for NaN); a finite then follows unless E underflows.
        let bound = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(energy, _mm512_setzero_pd());
        let finite = _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(_mm512_sub_pd(a, a), _mm512_setzero_pd());
        let mut out = Lane::default();
        // SAFETY: as above.
        unsafe { _mm512_store_pd(out.0.as_mut_ptr(), a) };
        (bound & finite, out.0)
    }

    /// Jump, kick, jump on the lanes (see [`Lanes8::interaction`]).
    #[target_feature(enable = "avx512f")]
    pub(super) fn interaction(l8: &mut Lanes8, h_jump: f64, h_kick: f64) -> f64 {
        let (mut x, mut u) = (load3(&l8.x), load3(&l8.u));
        // SAFETY: gm2 holds 16 f64; unaligned load of the first 8.
        let gm = unsafe { _mm512_loadu_pd(l8.gm2.as_ptr()) };
        let f = h_jump / l8.mu;
        jump(&mut x, &u, gm, f);

        let (mut a, worst) = pair_pass(&x, gm, &l8.thr2);
        // SAFETY: `Lane` is 64-byte aligned and holds 8 f64.
        let kgr = unsafe { _mm512_load_pd(l8.kgr.0.as_ptr()) };
        if l8.kgr.0.iter().any(|&k| k != 0.0) {
            let r2 = dot3(&x, &x);
            let fgr = _mm512_div_pd(kgr, _mm512_mul_pd(r2, r2));
            for c in 0..3 {
                a[c] = _mm512_fnmadd_pd(fgr, x[c], a[c]);
            }
        }
        let hk = _mm512_set1_pd(h_kick);
        for c in 0..3 {
            u[c] = _mm512_fmadd_pd(hk, a[c], u[c]);
        }
        jump(&mut x, &u, gm, f);
        store3(&mut l8.x, &x);
        store3(&mut l8.u, &u);
        _mm512_reduce_max_pd(worst)
    }
}

#[cfg(test)]
mod tests {
    use super::{c2c3, radius_after, reversion, short_g};

    /// `t(s + d) - t(s)` over `t'(s)` for Kepler's equation from the derivatives at `s`
    /// (`t2 = t''/t'`, `t3 = t'''/t'`, `t^(k+2) = -beta t^(k)`), summed to `d^12`.
    fn forward(beta: f64, t2: f64, t3: f64, d: f64) -> f64 {
        let mut der = [1.0, t2, t3];
        let (mut sum, mut dk, mut fact) = (0.0, 1.0, 1.0);
        for k in 1..=12 {
            dk *= d;
            fact *= k as f64;
            sum += der[0] * dk / fact;
            der = [der[1], der[2], -beta * der[1]];
        }
        sum
    }

    /// The sixth-order step inverts the series: from `dn` = the Newton step of a root at
    /// `d0`, `dn reversion(..)` returns `d0` with an error of order `d0^7` (halving `d0`
    /// divides it by ~2^7 = 128), the coefficients of series reversion (Abramowitz &
    /// Stegun 1964, 3.6.25). Orbit-like derivatives of either sign.
    #[test]
    fn reversion_is_of_seventh_order() {
        for &(beta, t2, t3) in &[(1.0, 0.8, -0.6), (0.3, -1.5, 0.9), (-0.5, 2.0, 1.2)] {
            let err = |d0: f64| {
                let dn = forward(beta, t2, t3, d0);
                (dn * reversion(beta, t2, t3, dn) - d0).abs()
            };
            let (e1, e2) = (err(0.04), err(0.02));
            let ratio = e1 / e2;
            println!("beta {beta} t2 {t2} t3 {t3}: error {e1:.3e} at 0.04, {e2:.3e} at 0.02, ratio {ratio:.1}");
            assert!((90.0..180.0).contains(&ratio), "order: ratio {ratio}");
            // With these O(1) derivatives (larger than an orbit's in units of s, see
            // validation/kepler/lane_step_error.py) the step is exact to rounding at 1e-3.
            assert!(err(1e-3) <= 4e-16 * 1e-3, "{:.3e}", err(1e-3));
        }
    }

    /// `short_g` and the addition theorems give the G functions at `s + d` as the full
    /// Stumpff series there does, and `radius_after` the radius `r0 G0 + eta G1 + mu G2`.
    #[test]
    fn short_step_g_functions_and_radius_match_the_full_series() {
        let g = |beta: f64, s: f64| {
            let (c2, c3) = c2c3(beta * s * s);
            let g2 = c2 * s * s;
            let g3 = c3 * s * s * s;
            (1.0 - beta * g2, s - beta * g3, g2)
        };
        let (beta, r0, eta, mu) = (39.0, 0.35, 0.4, 39.5);
        let zeta = mu - beta * r0;
        for s in [0.01, 0.05, 0.12] {
            let d = 3e-3 * s;
            let (g0, g1, g2) = g(beta, s);
            let (g0e, g1e, g2e) = g(beta, s + d);
            let (a0, a1, a2) = short_g(beta, d);
            let g1n = g1 * a0 + g0 * a1;
            let g2n = g2 + g1 * a1 + g0 * a2;
            let t1 = r0 + eta * g1 + zeta * g2;
            let t2 = eta * g0 + zeta * g1;
            let t3 = zeta * g0 - beta * eta * g1;
            let rn = radius_after(beta, t1, t2, t3, d);
            let rn_exact = r0 * g0e + eta * g1e + mu * g2e;
            let e = [
                (g1n - g1e).abs() / g1e.abs(),
                (g2n - g2e).abs() / g2e.abs(),
                (rn - rn_exact).abs() / rn_exact,
            ];
            println!(
                "s {s}: relative errors G1 {:.2e} G2 {:.2e} r {:.2e}",
                e[0], e[1], e[2]
            );
            assert!(e.iter().all(|&x| x < 1e-15), "{e:?}");
        }
    }

    /// Every term of the short-step series counts: where the last kept term of `short_g` is at
    /// least 1000 times the first omitted one (|beta d^2| = 0.02), `short_g` equals the full
    /// Stumpff series to twice that omitted term (z^4/8!, z^3 d/7!, z^3 d^2/8!); and
    /// `radius_after`'s error falls as d^6 (ratio 64 when d halves: a wrong d^5 or d^4
    /// coefficient would give 32 or 16), against `r0 G0 + eta G1 + mu G2` at `s + d`.
    #[test]
    fn short_step_series_keep_every_term() {
        let full = |beta: f64, s: f64| {
            let (c2, c3) = c2c3(beta * s * s);
            let (g2, g3) = (c2 * s * s, c3 * s * s * s);
            (1.0 - beta * g2, s - beta * g3, g2)
        };
        for beta in [39.0, -20.0, 1.5] {
            let d = (0.02 / f64::abs(beta)).sqrt();
            let z: f64 = beta * d * d;
            let (a0, a1, a2) = short_g(beta, d);
            let (e0, e1, e2) = full(beta, d);
            let omitted = [
                z.powi(4) / 40320.0,
                z.abs().powi(3) * d / 5040.0,
                z.abs().powi(3) * d * d / 40320.0,
            ];
            let kept = [
                z.abs().powi(3) / 720.0,
                z * z * d / 120.0,
                z * z * d * d / 720.0,
            ];
            let err = [(a0 - e0).abs(), (a1 - e1).abs(), (a2 - e2).abs()];
            println!("beta {beta}: errors {err:?}, omitted {omitted:?}, last kept {kept:?}");
            for k in 0..3 {
                assert!(kept[k] >= 1000.0 * omitted[k], "test too weak at term {k}");
                assert!(
                    err[k] <= 2.0 * omitted[k],
                    "G{k}: {:.3e} > 2 x {:.3e}",
                    err[k],
                    omitted[k]
                );
            }
        }
        let (beta, r0, eta, mu) = (39.0, 0.35, 0.4, 39.5);
        let zeta = mu - beta * r0;
        let s = 0.05;
        let (g0, g1, g2) = full(beta, s);
        let t1 = r0 + eta * g1 + zeta * g2;
        let t2 = eta * g0 + zeta * g1;
        let t3 = zeta * g0 - beta * eta * g1;
        let err = |d: f64| {
            let (ge0, ge1, ge2) = full(beta, s + d);
            (radius_after(beta, t1, t2, t3, d) - (r0 * ge0 + eta * ge1 + mu * ge2)).abs()
        };
        let (e1, e2) = (err(0.04), err(0.02));
        println!(
            "radius_after: error {e1:.3e} at d = 0.04, {e2:.3e} at 0.02, ratio {:.1}",
            e1 / e2
        );
        assert!(
            (45.0..90.0).contains(&(e1 / e2)),
            "order: ratio {}",
            e1 / e2
        );
    }
}
