//! The 4th-order secular disturbing function R_D of a planet pair and its analytic gradient.
//!
//! # Method
//! The literal expansion of the direct part of the disturbing function in powers of the
//! eccentricities e, e' and of s = sin(i/2), s' = sin(i'/2), averaged over both mean
//! longitudes (secular part) and truncated at total degree 4 (Ellis & Murray 2000;
//! Murray & Dermott 1999, App. B, Table B.3/B.4), rewritten in the Poincare-like variables
//! of the seed paper (Deitrick et al. 2018, Eqs. 1-4):
//!
//! ```text
//! h = e sin(varpi),  k = e cos(varpi),  p = sin(i/2) sin(Omega),  q = sin(i/2) cos(Omega).
//! ```
//!
//! Unprimed quantities belong to the inner body, primed ones to the outer body,
//! `alpha = a / a' < 1`. The disturbing function on the inner body is `R = (mu'/a') R_D`,
//! on the outer body `R' = (mu/a') R_D`, with `mu = k^2 m` (seed paper, Appendix). The
//! indirect part has no secular average and does not appear.
//!
//! `R_D = D0.1 + ... + D0.16` (seed paper Appendix, table "Disturbing function"). With
//! `z = k + i h`, `w = q + i p` (and `Z`, `W` for the outer body) every angular factor of
//! the table is the real part of a product of these, e.g. D0.5 = Re(z^2 conj(w)^2) f18 =
//! e^2 s^2 cos(2 varpi - 2 Omega) f18 and D0.9 = Re(z conj(Z) conj(w) W) f22 =
//! e e' s s' cos(varpi - varpi' - Omega + Omega') f22. The code evaluates the table through
//! these shared products (u + iv = z^2, x + iy = w^2, m1 + i m2 = z Z, n1 + i n2 = w W,
//! g = Im(z conj(Z)), t = Im(conj(w) W); see [`rd`]), which is algebraically identical to the table line by line.
//!
//! The semi-major-axis functions f1..f26 (Murray & Dermott 1999, Table B.3; the seed paper
//! does not restate them) are built in [`SemiMajorAxisFunctions::new`] from Laplace
//! coefficients b_{1/2}^(0,1,2), b_{3/2}^(0,1,2), b_{5/2}^(0,2) and their alpha-derivatives
//! ([`crate::orbit::laplace`]), as Murray & Dermott (1999) Appendix B gives them.
//!
//! # Validity
//! 4th order in e and sin(i/2): the neglected terms are O(6) in (e, e', s, s') (odd orders
//! vanish in the secular part), so R_D is meant for small e and i, say e <~ 0.3 and mutual
//! inclinations <~ 20-35 deg, well inside the radius of convergence of the expansion (which
//! shrinks as alpha -> 1), and for pairs far from mean-motion resonances (the resonant
//! terms are dropped). `tests/disturbing.rs` checks the truncation error against a direct
//! numerical double average of a'/|r - r'|: it falls like the 6th power of (e, s).
//!
//! # Sources
//! - Deitrick, R. et al. 2018, AJ 155, 60 ("Exo-Milankovitch Cycles I"), Appendix, table of
//!   terms D0.1-D0.16; Eqs. 1-4 for h, k, p, q.
//! - Ellis, K. M. & Murray, C. D. 2000, Icarus 147, 129 (the 4th-order literal expansion).
//! - Murray, C. D. & Dermott, S. F. 1999, *Solar System Dynamics*, App. B and Table B.3.

use crate::orbit::laplace::laplace_coefficient_derivs;

/// The semi-major-axis functions f1..f26 of the secular 4th-order disturbing function at
/// one `alpha = a_inner / a_outer` (Murray & Dermott 1999, Table B.3; project notes).
///
/// `f[0]` is unused (0); `f[1]..f[26]` are dimensionless. Compute once per pair: in secular
/// theory the semi-major axes are constant.
#[derive(Debug, Clone, Copy)]
pub struct SemiMajorAxisFunctions {
    /// `f[m]` = f_m(alpha), m = 1..=26; `f[0] = 0`.
    pub f: [f64; 27],
}

impl SemiMajorAxisFunctions {
    /// f1..f26 at `alpha` (`0 <= alpha < 1`, see [`crate::orbit::laplace`] for the domain),
    /// from the Laplace coefficients and their derivatives D = d/dalpha:
    /// b = b_{1/2}^(0), c = b_{1/2}^(1), d = b_{1/2}^(2), u = b_{3/2}^(0), v = b_{3/2}^(1),
    /// w = b_{3/2}^(2), P = b_{5/2}^(0), Q = b_{5/2}^(2) (formulas of the project notes,
    /// transcribed from Murray & Dermott 1999 Table B.3 / Ellis & Murray 2000).
    pub fn new(alpha: f64) -> Self {
        let b = laplace_coefficient_derivs(0.5, 0, alpha);
        let c = laplace_coefficient_derivs(0.5, 1, alpha);
        let d = laplace_coefficient_derivs(0.5, 2, alpha);
        let u = laplace_coefficient_derivs(1.5, 0, alpha);
        let v = laplace_coefficient_derivs(1.5, 1, alpha);
        let w = laplace_coefficient_derivs(1.5, 2, alpha);
        let p0 = laplace_coefficient_derivs(2.5, 0, alpha)[0];
        let q2 = laplace_coefficient_derivs(2.5, 2, alpha)[0];

        let a1 = alpha;
        let a2 = alpha * alpha;
        let a3 = a2 * alpha;
        let a4 = a2 * a2;

        let mut f = [0.0_f64; 27];
        f[1] = 0.5 * b[0];
        f[2] = (2.0 * a1 * b[1] + a2 * b[2]) / 8.0;
        f[3] = -0.5 * a1 * v[0];
        f[4] = (4.0 * a3 * b[3] + a4 * b[4]) / 128.0;
        f[5] = (4.0 * a1 * b[1] + 14.0 * a2 * b[2] + 8.0 * a3 * b[3] + a4 * b[4]) / 32.0;
        f[6] = (24.0 * a1 * b[1] + 36.0 * a2 * b[2] + 12.0 * a3 * b[3] + a4 * b[4]) / 128.0;
        f[7] = (-2.0 * a1 * v[0] - 4.0 * a2 * v[1] - a3 * v[2]) / 8.0;
        f[8] = 3.0 / 16.0 * a2 * (4.0 * p0 + 2.0 * q2);
        f[9] = 0.5 * a1 * v[0] + 3.0 / 8.0 * a2 * (10.0 * p0 + 2.0 * q2);
        f[10] = (2.0 * c[0] - 2.0 * a1 * c[1] - a2 * c[2]) / 4.0;
        f[11] = (-4.0 * a2 * c[2] - 6.0 * a3 * c[3] - a4 * c[4]) / 32.0;
        f[12] =
            (4.0 * c[0] - 4.0 * a1 * c[1] - 22.0 * a2 * c[2] - 10.0 * a3 * c[3] - a4 * c[4]) / 32.0;
        f[13] = (4.0 * a2 * (u[1] + w[1]) + a3 * (u[2] + w[2])) / 8.0;
        f[14] = a1 * v[0];
        f[15] = (2.0 * a1 * v[0] + 4.0 * a2 * v[1] + a3 * v[2]) / 4.0;
        f[16] = -0.5 * a1 * v[0] - 3.0 * a2 * p0 - 1.5 * a2 * q2;
        f[17] =
            (12.0 * d[0] - 12.0 * a1 * d[1] + 6.0 * a2 * d[2] + 8.0 * a3 * d[3] + a4 * d[4]) / 64.0;
        f[18] = (12.0 * a1 * v[0] + 8.0 * a2 * v[1] + a3 * v[2]) / 16.0;
        f[19] = (-4.0 * a2 * u[1] - a3 * u[2]) / 8.0;
        f[20] = a3 * v[2] / 16.0;
        f[21] = -2.0 * f[18];
        f[22] = -(4.0 * a2 * u[1] + a3 * u[2]) / 4.0;
        f[23] = -(4.0 * a2 * w[1] + a3 * w[2]) / 4.0;
        f[24] = -f[22];
        f[25] = -a3 * v[2] / 8.0;
        f[26] = 0.5 * a1 * v[0] + 0.75 * a2 * p0 + 1.5 * a2 * q2;
        Self { f }
    }
}

/// The Poincare-like elements of one body (seed paper Eqs. 1-4), dimensionless:
/// `h = e sin(varpi)`, `k = e cos(varpi)`, `p = sin(i/2) sin(Omega)`,
/// `q = sin(i/2) cos(Omega)`; angles in the common reference frame of the pair.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Hkpq {
    /// e sin(varpi)
    pub h: f64,
    /// e cos(varpi)
    pub k: f64,
    /// sin(i/2) sin(Omega)
    pub p: f64,
    /// sin(i/2) cos(Omega)
    pub q: f64,
}

/// The arithmetic the gradient is written in: `f64` for one pair, [`PairLanes`] for
/// [`LANES`] pairs at once. Each operation of a lane is the same IEEE operation as the scalar
/// one (no fused multiply-add, no reassociation), so a pair's gradient has the same bits in
/// either form.
pub(crate) trait Arith:
    Copy + std::ops::Add<Output = Self> + std::ops::Sub<Output = Self> + std::ops::Mul<Output = Self>
{
    /// The constant `x` in every lane.
    fn splat(x: f64) -> Self;
}

impl Arith for f64 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
}

/// Pairs evaluated at once by [`rd_gradient_lanes`]: eight, one AVX-512 register of f64.
pub(crate) const LANES: usize = 8;

/// One value per pair of a block of [`LANES`] pairs.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
pub(crate) struct PairLanes(pub [f64; LANES]);

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl std::ops::$tr for PairLanes {
            type Output = PairLanes;
            #[inline(always)]
            fn $f(self, o: PairLanes) -> PairLanes {
                let mut r = [0.0; LANES];
                for l in 0..LANES {
                    r[l] = self.0[l] $op o.0[l];
                }
                PairLanes(r)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);

impl Arith for PairLanes {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        PairLanes([x; LANES])
    }
}

impl Hkpq {
    /// `[h, k, p, q]`.
    #[inline(always)]
    pub fn to_array(self) -> [f64; 4] {
        [self.h, self.k, self.p, self.q]
    }
}

/// Shared products of the two bodies' elements (see the module docs).
struct Products<T> {
    /// e^2, e'^2, s^2, s'^2
    e1: T,
    e2: T,
    s1: T,
    s2: T,
    /// hh' + kk' = e e' cos(varpi - varpi'); pp' + qq' = s s' cos(Omega - Omega')
    ce: T,
    cs: T,
    /// z^2 = u + i v, Z^2 = uu + i vv (z = k + i h)
    u: T,
    v: T,
    uu: T,
    vv: T,
    /// w^2 = x + i y (w = q + i p): x = q^2 - p^2, y = 2 p q; xx + i yy = W^2
    x: T,
    y: T,
    xx: T,
    yy: T,
    /// z Z = m1 + i m2
    m1: T,
    m2: T,
    /// w W = n1 + i n2
    n1: T,
    n2: T,
    /// Im(z conj(Z)) = h k' - k h'; Im(conj(w) W) = q p' - p q'
    g: T,
    t: T,
}

#[inline(always)]
fn products<T: Arith>(a: [T; 4], b: [T; 4]) -> Products<T> {
    let [h, k, p, q] = a;
    let [hp, kp, pp, qp] = b;
    let two = T::splat(2.0);
    Products {
        e1: h * h + k * k,
        e2: hp * hp + kp * kp,
        s1: p * p + q * q,
        s2: pp * pp + qp * qp,
        ce: h * hp + k * kp,
        cs: p * pp + q * qp,
        u: k * k - h * h,
        v: two * h * k,
        uu: kp * kp - hp * hp,
        vv: two * hp * kp,
        x: q * q - p * p,
        y: two * p * q,
        xx: qp * qp - pp * pp,
        yy: two * pp * qp,
        m1: k * kp - h * hp,
        m2: h * kp + k * hp,
        n1: q * qp - p * pp,
        n2: p * qp + q * pp,
        g: h * kp - k * hp,
        t: q * pp - p * qp,
    }
}

/// R_D, the dimensionless secular 4th-order disturbing function of a pair
/// (seed paper Appendix, D0.1 + ... + D0.16). `inner` is the body with the smaller
/// semi-major axis; `f` must be built at `alpha = a_inner / a_outer`.
/// Multiply by `mu_outer / a_outer` for R on the inner body, by `mu_inner / a_outer` for R'
/// on the outer body.
pub fn rd(f: &SemiMajorAxisFunctions, inner: Hkpq, outer: Hkpq) -> f64 {
    let f = &f.f;
    let c = products(inner.to_array(), outer.to_array());
    let esum = c.e1 + c.e2;
    let ssum = c.s1 + c.s2;
    let xs = c.x + c.xx;
    let ys = c.y + c.yy;
    // D0.1
    let d01 = f[1]
        + esum * f[2]
        + ssum * f[3]
        + c.e1 * c.e1 * f[4]
        + c.e1 * c.e2 * f[5]
        + c.e2 * c.e2 * f[6]
        + esum * ssum * f[7]
        + (c.s1 * c.s1 + c.s2 * c.s2) * f[8]
        + c.s1 * c.s2 * f[9];
    // D0.2, D0.3
    let d02 = c.ce * (f[10] + c.e1 * f[11] + c.e2 * f[12] + ssum * f[13]);
    let d03 = c.cs * (f[14] + esum * f[15] + ssum * f[16]);
    // D0.4 .. D0.16
    let d04 = (c.u * c.uu + c.v * c.vv) * f[17];
    let d05_13 = (c.u * xs + c.v * ys) * f[18];
    let d06_14 = (c.m1 * xs + c.m2 * ys) * f[19];
    let d07_15 = (c.uu * xs + c.vv * ys) * f[20];
    let d08 = (c.u * c.n1 + c.v * c.n2) * f[21];
    let d09 = (c.ce * c.cs - c.g * c.t) * f[22];
    let d10 = (c.ce * c.cs + c.g * c.t) * f[23];
    let d11 = (c.m1 * c.n1 + c.m2 * c.n2) * f[24];
    let d12 = (c.uu * c.n1 + c.vv * c.n2) * f[25];
    let d16 = (c.x * c.xx + c.y * c.yy) * f[26];
    d01 + d02 + d03 + d04 + d05_13 + d06_14 + d07_15 + d08 + d09 + d10 + d11 + d12 + d16
}

/// Analytic gradient of [`rd`]: `([dR_D/dh, dR_D/dk, dR_D/dp, dR_D/dq] of inner,
/// [dR_D/dh', dR_D/dk', dR_D/dp', dR_D/dq'] of outer)`, dimensionless.
///
/// Chain rule through the shared products of the module docs: first the partials of R_D
/// with respect to those products, then their (linear) partials in h, k, p, q. No
/// allocation; about 150 flops. `rd_gradient_lanes` evaluates the same operations for
/// eight pairs at once, with the same bits per pair.
#[inline]
pub fn rd_gradient(f: &SemiMajorAxisFunctions, inner: Hkpq, outer: Hkpq) -> ([f64; 4], [f64; 4]) {
    gradient(&f.f, inner.to_array(), outer.to_array())
}

/// [`rd_gradient`] of [`LANES`] pairs at once: `f[m]` holds f_m of each pair, `inner` and
/// `outer` the elements `[h, k, p, q]` of each pair's bodies, lane by lane. Written for the
/// compiler to keep each value of the eight pairs in one vector register; a lane left unused
/// should hold zeros (its gradient is then zero).
#[inline(always)]
pub(crate) fn rd_gradient_lanes(
    f: &[PairLanes; 27],
    inner: [PairLanes; 4],
    outer: [PairLanes; 4],
) -> ([PairLanes; 4], [PairLanes; 4]) {
    gradient(f, inner, outer)
}

/// The gradient in either arithmetic ([`Arith`]).
#[inline(always)]
fn gradient<T: Arith>(f: &[T; 27], inner: [T; 4], outer: [T; 4]) -> ([T; 4], [T; 4]) {
    let [h, k, p, q] = inner;
    let [hp, kp, pp, qp] = outer;
    let two = T::splat(2.0);
    let c = products(inner, outer);
    let esum = c.e1 + c.e2;
    let ssum = c.s1 + c.s2;
    let xs = c.x + c.xx;
    let ys = c.y + c.yy;
    let f2223 = f[22] + f[23];
    let f23m22 = f[23] - f[22];

    // Partials of R_D with respect to the products.
    let common_e = f[2] + ssum * f[7] + c.cs * f[15];
    let r_e1 = common_e + two * c.e1 * f[4] + c.e2 * f[5] + c.ce * f[11];
    let r_e2 = common_e + c.e1 * f[5] + two * c.e2 * f[6] + c.ce * f[12];
    let common_s = f[3] + esum * f[7] + c.ce * f[13] + c.cs * f[16];
    let r_s1 = common_s + two * c.s1 * f[8] + c.s2 * f[9];
    let r_s2 = common_s + two * c.s2 * f[8] + c.s1 * f[9];
    let r_ce = f[10] + c.e1 * f[11] + c.e2 * f[12] + ssum * f[13] + c.cs * f2223;
    let r_cs = f[14] + esum * f[15] + ssum * f[16] + c.ce * f2223;
    let r_u = f[17] * c.uu + f[18] * xs + f[21] * c.n1;
    let r_v = f[17] * c.vv + f[18] * ys + f[21] * c.n2;
    let r_uu = f[17] * c.u + f[20] * xs + f[25] * c.n1;
    let r_vv = f[17] * c.v + f[20] * ys + f[25] * c.n2;
    let r_xs = f[18] * c.u + f[19] * c.m1 + f[20] * c.uu;
    let r_ys = f[18] * c.v + f[19] * c.m2 + f[20] * c.vv;
    let r_x = r_xs + f[26] * c.xx;
    let r_y = r_ys + f[26] * c.yy;
    let r_xx = r_xs + f[26] * c.x;
    let r_yy = r_ys + f[26] * c.y;
    let r_m1 = f[19] * xs + f[24] * c.n1;
    let r_m2 = f[19] * ys + f[24] * c.n2;
    let r_n1 = f[21] * c.u + f[24] * c.m1 + f[25] * c.uu;
    let r_n2 = f[21] * c.v + f[24] * c.m2 + f[25] * c.vv;
    let r_g = f23m22 * c.t;
    let r_t = f23m22 * c.g;

    // Chain rule (the products are quadratic forms in h, k, p, q).
    let dh = two * h * (r_e1 - r_u) + two * k * r_v + hp * (r_ce - r_m1) + kp * (r_m2 + r_g);
    let dk = two * k * (r_e1 + r_u) + two * h * r_v + kp * (r_ce + r_m1) + hp * (r_m2 - r_g);
    let dp = two * p * (r_s1 - r_x) + two * q * r_y + pp * (r_cs - r_n1) + qp * (r_n2 - r_t);
    let dq = two * q * (r_s1 + r_x) + two * p * r_y + qp * (r_cs + r_n1) + pp * (r_n2 + r_t);
    let dhp = two * hp * (r_e2 - r_uu) + two * kp * r_vv + h * (r_ce - r_m1) + k * (r_m2 - r_g);
    let dkp = two * kp * (r_e2 + r_uu) + two * hp * r_vv + k * (r_ce + r_m1) + h * (r_m2 + r_g);
    let dpp = two * pp * (r_s2 - r_xx) + two * qp * r_yy + p * (r_cs - r_n1) + q * (r_n2 + r_t);
    let dqp = two * qp * (r_s2 + r_xx) + two * pp * r_yy + q * (r_cs + r_n1) + p * (r_n2 - r_t);
    ([dh, dk, dp, dq], [dhp, dkp, dpp, dqp])
}
