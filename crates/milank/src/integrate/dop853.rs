//! Dormand-Prince 8(5,3) with error control and 7th-order dense output (code DOP853).
//!
//! When to use: smooth, non-stiff problems at tight tolerances (relative 1e-9 and below),
//! where its 8th-order solution takes far fewer steps than Dormand-Prince 5(4)
//! ([`super::dopri5`]) for 12 right-hand sides per step (+3 for the dense output, computed
//! on every accepted step here).
//!
//! # Method
//! The explicit 12-stage Runge-Kutta method of order 8 of Prince & Dormand (1981, J. Comp.
//! Appl. Math. 7, 67), propagated at order 8 (local extrapolation), in the form of the code
//! DOP853 of Hairer, Nørsett & Wanner, *Solving Ordinary Differential Equations I*, 2nd ed.
//! (Springer 1993), Sect. II.10 (the coefficients of the published code, written out below
//! in decimal as the code gives them; `tests` checks them against the order conditions of
//! Sect. II.2). Error estimate
//! (Hairer et al., Sect. II.10, "an 8(5,3) pair"): a 5th-order estimate `err5 = sum_i er_i k_i`
//! and a 3rd-order one `err3 = sum_i (b_i - bhh_i) k_i`, combined as
//!
//! ```text
//! err = |h| E5 / sqrt(n (E5 + 0.01 E3)),   E5 = sum_j (err5_j / sk_j)^2,  E3 likewise,
//! sk_j = atol + rtol max(|y_j|, |y_new_j|),
//! ```
//!
//! which behaves like the 8th-order error for small h. Step size: `h_new = h * clamp(0.9 *
//! err^(-1/8), 1/3, 6)` (DOP853's defaults, no PI term), and never larger than the rejected
//! step right after a rejection. Starting step: Hairer et al. II.4 with order 8.
//!
//! Dense output: the 7th-order continuous extension of DOP853 (three extra stages at
//! `c = 0.1, 0.2, 7/9` and the coefficients d4..d7), [`DenseSegment`] of order 7.
//!
//! Failure modes are errors, never silent: a step size below `1e-14 |t|` and a non-finite
//! state that halving cannot cure, as in [`super::dopri5`].
//!
//! This module holds the pair ([`Dop853Pair`]: tableau, error norm, controller, dense
//! output); the step loop, starting step size and failure handling are the driver
//! [`super::adaptive::Adaptive`] shared with [`super::dopri5`].
//!
//! On a CPU with AVX-512F the stage combinations, the solution, the error norm and the
//! dense-output coefficients are compiled for it (chosen at run time, [`Dop853Pair`]):
//! each component's operations are the same IEEE operations in the same order (no fused
//! multiply-add, the error sums still component after component), so the results have the
//! same bits on every CPU.

// The coefficients keep the published digits (the compiler rounds them to f64).
#![allow(clippy::excessive_precision)]

use super::adaptive::{Adaptive, Core, EmbeddedPair, Trial};
use super::dense::hermite_table;
pub use super::dense::DenseSegment;
use super::OdeSystem;

// The tableau of DOP853 (Hairer, Nørsett & Wanner 1993, Sect. II.10, code DOP853), stages
// numbered 1..16 (13 = f at the new point, 14-16 for the dense output only).
// Nodes c_i.
const C2: f64 = 0.526001519587677318785587544488e-01;
const C3: f64 = 0.789002279381515978178381316732e-01;
const C4: f64 = 0.118350341907227396726757197510;
const C5: f64 = 0.281649658092772603273242802490;
const C6: f64 = 0.333333333333333333333333333333;
const C7: f64 = 0.25;
const C8: f64 = 0.307692307692307692307692307692;
const C9: f64 = 0.651282051282051282051282051282;
const C10: f64 = 0.6;
const C11: f64 = 0.857142857142857142857142857142;
const C14: f64 = 0.1;
const C15: f64 = 0.2;
const C16: f64 = 0.777777777777777777777777777778;
// Weights of the 8th-order solution.
const B1: f64 = 5.42937341165687622380535766363e-2;
const B6: f64 = 4.45031289275240888144113950566;
const B7: f64 = 1.89151789931450038304281599044;
const B8: f64 = -5.8012039600105847814672114227;
const B9: f64 = 3.1116436695781989440891606237e-1;
const B10: f64 = -1.52160949662516078556178806805e-1;
const B11: f64 = 2.01365400804030348374776537501e-1;
const B12: f64 = 4.47106157277725905176885569043e-2;
// Weights of the 3rd-order embedded solution (stages 1, 9, 12).
const BHH1: f64 = 0.244094488188976377952755905512;
const BHH2: f64 = 0.733846688281611857341361741547;
const BHH3: f64 = 0.220588235294117647058823529412e-01;
// 5th-order error estimator: b minus the embedded 5th-order weights.
const ER1: f64 = 0.1312004499419488073250102996e-01;
const ER6: f64 = -0.1225156446376204440720569753e+01;
const ER7: f64 = -0.4957589496572501915214079952;
const ER8: f64 = 0.1664377182454986536961530415e+01;
const ER9: f64 = -0.3503288487499736816886487290;
const ER10: f64 = 0.3341791187130174790297318841;
const ER11: f64 = 0.8192320648511571246570742613e-01;
const ER12: f64 = -0.2235530786388629525884427845e-01;
// Coupling coefficients a_ij.
const A21: f64 = 5.26001519587677318785587544488e-2;
const A31: f64 = 1.97250569845378994544595329183e-2;
const A32: f64 = 5.91751709536136983633785987549e-2;
const A41: f64 = 2.95875854768068491816892993775e-2;
const A43: f64 = 8.87627564304205475450678981324e-2;
const A51: f64 = 2.41365134159266685502369798665e-1;
const A53: f64 = -8.84549479328286085344864962717e-1;
const A54: f64 = 9.24834003261792003115737966543e-1;
const A61: f64 = 3.7037037037037037037037037037e-2;
const A64: f64 = 1.70828608729473871279604482173e-1;
const A65: f64 = 1.25467687566822425016691814123e-1;
const A71: f64 = 3.7109375e-2;
const A74: f64 = 1.70252211019544039314978060272e-1;
const A75: f64 = 6.02165389804559606850219397283e-2;
const A76: f64 = -1.7578125e-2;
const A81: f64 = 3.70920001185047927108779319836e-2;
const A84: f64 = 1.70383925712239993810214054705e-1;
const A85: f64 = 1.07262030446373284651809199168e-1;
const A86: f64 = -1.53194377486244017527936158236e-2;
const A87: f64 = 8.27378916381402288758473766002e-3;
const A91: f64 = 6.24110958716075717114429577812e-1;
const A94: f64 = -3.36089262944694129406857109825;
const A95: f64 = -8.68219346841726006818189891453e-1;
const A96: f64 = 2.75920996994467083049415600797e1;
const A97: f64 = 2.01540675504778934086186788979e1;
const A98: f64 = -4.34898841810699588477366255144e1;
const A101: f64 = 4.77662536438264365890433908527e-1;
const A104: f64 = -2.48811461997166764192642586468;
const A105: f64 = -5.90290826836842996371446475743e-1;
const A106: f64 = 2.12300514481811942347288949897e1;
const A107: f64 = 1.52792336328824235832596922938e1;
const A108: f64 = -3.32882109689848629194453265587e1;
const A109: f64 = -2.03312017085086261358222928593e-2;
const A111: f64 = -9.3714243008598732571704021658e-1;
const A114: f64 = 5.18637242884406370830023853209;
const A115: f64 = 1.09143734899672957818500254654;
const A116: f64 = -8.14978701074692612513997267357;
const A117: f64 = -1.85200656599969598641566180701e1;
const A118: f64 = 2.27394870993505042818970056734e1;
const A119: f64 = 2.49360555267965238987089396762;
const A1110: f64 = -3.0467644718982195003823669022;
const A121: f64 = 2.27331014751653820792359768449;
const A124: f64 = -1.05344954667372501984066689879e1;
const A125: f64 = -2.00087205822486249909675718444;
const A126: f64 = -1.79589318631187989172765950534e1;
const A127: f64 = 2.79488845294199600508499808837e1;
const A128: f64 = -2.85899827713502369474065508674;
const A129: f64 = -8.87285693353062954433549289258;
const A1210: f64 = 1.23605671757943030647266201528e1;
const A1211: f64 = 6.43392746015763530355970484046e-1;
// Extra stages 14-16 of the dense output.
const A141: f64 = 5.61675022830479523392909219681e-2;
const A147: f64 = 2.53500210216624811088794765333e-1;
const A148: f64 = -2.46239037470802489917441475441e-1;
const A149: f64 = -1.24191423263816360469010140626e-1;
const A1410: f64 = 1.5329179827876569731206322685e-1;
const A1411: f64 = 8.20105229563468988491666602057e-3;
const A1412: f64 = 7.56789766054569976138603589584e-3;
const A1413: f64 = -8.298e-3;
const A151: f64 = 3.18346481635021405060768473261e-2;
const A156: f64 = 2.83009096723667755288322961402e-2;
const A157: f64 = 5.35419883074385676223797384372e-2;
const A158: f64 = -5.49237485713909884646569340306e-2;
const A1511: f64 = -1.08347328697249322858509316994e-4;
const A1512: f64 = 3.82571090835658412954920192323e-4;
const A1513: f64 = -3.40465008687404560802977114492e-4;
const A1514: f64 = 1.41312443674632500278074618366e-1;
const A161: f64 = -4.28896301583791923408573538692e-1;
const A166: f64 = -4.69762141536116384314449447206;
const A167: f64 = 7.68342119606259904184240953878;
const A168: f64 = 4.06898981839711007970213554331;
const A169: f64 = 3.56727187455281109270669543021e-1;
const A1613: f64 = -1.39902416515901462129418009734e-3;
const A1614: f64 = 2.9475147891527723389556272149;
const A1615: f64 = -9.15095847217987001081870187138;
// Dense-output coefficients d_ij (rows 4-7 of the continuous extension).
const D41: f64 = -0.84289382761090128651353491142e+01;
const D46: f64 = 0.56671495351937776962531783590e+00;
const D47: f64 = -0.30689499459498916912797304727e+01;
const D48: f64 = 0.23846676565120698287728149680e+01;
const D49: f64 = 0.21170345824450282767155149946e+01;
const D410: f64 = -0.87139158377797299206789907490e+00;
const D411: f64 = 0.22404374302607882758541771650e+01;
const D412: f64 = 0.63157877876946881815570249290e+00;
const D413: f64 = -0.88990336451333310820698117400e-01;
const D414: f64 = 0.18148505520854727256656404962e+02;
const D415: f64 = -0.91946323924783554000451984436e+01;
const D416: f64 = -0.44360363875948939664310572000e+01;
const D51: f64 = 0.10427508642579134603413151009e+02;
const D56: f64 = 0.24228349177525818288430175319e+03;
const D57: f64 = 0.16520045171727028198505394887e+03;
const D58: f64 = -0.37454675472269020279518312152e+03;
const D59: f64 = -0.22113666853125306036270938578e+02;
const D510: f64 = 0.77334326684722638389603898808e+01;
const D511: f64 = -0.30674084731089398182061213626e+02;
const D512: f64 = -0.93321305264302278729567221706e+01;
const D513: f64 = 0.15697238121770843886131091075e+02;
const D514: f64 = -0.31139403219565177677282850411e+02;
const D515: f64 = -0.93529243588444783865713862664e+01;
const D516: f64 = 0.35816841486394083752465898540e+02;
const D61: f64 = 0.19985053242002433820987653617e+02;
const D66: f64 = -0.38703730874935176555105901742e+03;
const D67: f64 = -0.18917813819516756882830838328e+03;
const D68: f64 = 0.52780815920542364900561016686e+03;
const D69: f64 = -0.11573902539959630126141871134e+02;
const D610: f64 = 0.68812326946963000169666922661e+01;
const D611: f64 = -0.10006050966910838403183860980e+01;
const D612: f64 = 0.77771377980534432092869265740e+00;
const D613: f64 = -0.27782057523535084065932004339e+01;
const D614: f64 = -0.60196695231264120758267380846e+02;
const D615: f64 = 0.84320405506677161018159903784e+02;
const D616: f64 = 0.11992291136182789328035130030e+02;
const D71: f64 = -0.25693933462703749003312586129e+02;
const D76: f64 = -0.15418974869023643374053993627e+03;
const D77: f64 = -0.23152937917604549567536039109e+03;
const D78: f64 = 0.35763911791061412378285349910e+03;
const D79: f64 = 0.93405324183624310003907691704e+02;
const D710: f64 = -0.37458323136451633156875139351e+02;
const D711: f64 = 0.10409964950896230045147246184e+03;
const D712: f64 = 0.29840293426660503123344363579e+02;
const D713: f64 = -0.43533456590011143754432175058e+02;
const D714: f64 = 0.96324553959188282948394950600e+02;
const D715: f64 = -0.39177261675615439165231486172e+02;
const D716: f64 = -0.14972683625798562581422125276e+03;

/// Step-size controller constants (DOP853's defaults).
const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 1.0 / 3.0;
const FAC_MAX: f64 = 6.0;

/// Adaptive Dormand-Prince 8(5,3) integrator holding its state between calls.
pub type Dop853 = Adaptive<Dop853Pair>;

/// The Dormand-Prince 8(5,3) pair for the [`Adaptive`] driver: stage vectors k2..k16 (k1
/// is the derivative at the current point, held by the driver). The controller keeps no
/// memory.
#[derive(Debug, Clone)]
pub struct Dop853Pair {
    k: [Vec<f64>; 15],
    /// Whether the CPU has AVX-512F: the step's vector loops are then compiled for it
    /// (the same IEEE operations in the same order, so the same bits; only faster).
    avx512: bool,
}

/// `out = y + h * sum_j a_j k_j` over the given (coefficient, stage) pairs.
#[inline(always)]
fn combine<const M: usize>(out: &mut [f64], y: &[f64], h: f64, terms: [(f64, &[f64]); M]) {
    for i in 0..out.len() {
        let mut s = 0.0;
        for (a, k) in terms.iter() {
            s += a * k[i];
        }
        out[i] = y[i] + h * s;
    }
}

impl Dop853Pair {
    /// Stages 2..12 of a step of size `h` from the current point to `t_new`.
    #[inline(always)]
    fn stages<S: OdeSystem + ?Sized>(&mut self, core: &mut Core, sys: &mut S, h: f64, t_new: f64) {
        let t = core.t;
        let y = &core.y;
        let k1 = &core.k1[..];
        let [k2, k3, k4, k5, k6, k7, k8, k9, k10, k11, k12, ..] = &mut self.k;
        let yt = &mut core.ytmp;
        combine(yt, y, h, [(A21, k1)]);
        sys.rhs(t + C2 * h, yt, k2);
        combine(yt, y, h, [(A31, k1), (A32, k2)]);
        sys.rhs(t + C3 * h, yt, k3);
        combine(yt, y, h, [(A41, k1), (A43, k3)]);
        sys.rhs(t + C4 * h, yt, k4);
        combine(yt, y, h, [(A51, k1), (A53, k3), (A54, k4)]);
        sys.rhs(t + C5 * h, yt, k5);
        combine(yt, y, h, [(A61, k1), (A64, k4), (A65, k5)]);
        sys.rhs(t + C6 * h, yt, k6);
        combine(yt, y, h, [(A71, k1), (A74, k4), (A75, k5), (A76, k6)]);
        sys.rhs(t + C7 * h, yt, k7);
        combine(
            yt,
            y,
            h,
            [(A81, k1), (A84, k4), (A85, k5), (A86, k6), (A87, k7)],
        );
        sys.rhs(t + C8 * h, yt, k8);
        combine(
            yt,
            y,
            h,
            [
                (A91, k1),
                (A94, k4),
                (A95, k5),
                (A96, k6),
                (A97, k7),
                (A98, k8),
            ],
        );
        sys.rhs(t + C9 * h, yt, k9);
        combine(
            yt,
            y,
            h,
            [
                (A101, k1),
                (A104, k4),
                (A105, k5),
                (A106, k6),
                (A107, k7),
                (A108, k8),
                (A109, k9),
            ],
        );
        sys.rhs(t + C10 * h, yt, k10);
        combine(
            yt,
            y,
            h,
            [
                (A111, k1),
                (A114, k4),
                (A115, k5),
                (A116, k6),
                (A117, k7),
                (A118, k8),
                (A119, k9),
                (A1110, k10),
            ],
        );
        sys.rhs(t + C11 * h, yt, k11);
        combine(
            yt,
            y,
            h,
            [
                (A121, k1),
                (A124, k4),
                (A125, k5),
                (A126, k6),
                (A127, k7),
                (A128, k8),
                (A129, k9),
                (A1210, k10),
                (A1211, k11),
            ],
        );
        sys.rhs(t_new, yt, k12);
        core.n_rhs += 11;
    }

    /// The 8th-order solution of the step of size `h` in `core.ynew` and the error norm
    /// (Hairer et al. II.10; non-finite when a stage or the solution is).
    #[inline(always)]
    fn solution_and_error(&self, core: &mut Core, h: f64) -> f64 {
        let y = &core.y;
        let k1 = &core.k1[..];
        let [_, _, _, _, k6, k7, k8, k9, k10, k11, k12, ..] = &self.k;
        let ynew = &mut core.ynew;
        let lane = core.lane;
        let mut err: f64 = 0.0;
        for l0 in (0..core.n).step_by(lane) {
            let (mut e5, mut e3) = (0.0, 0.0);
            for i in l0..l0 + lane {
                let bk = B1 * k1[i]
                    + B6 * k6[i]
                    + B7 * k7[i]
                    + B8 * k8[i]
                    + B9 * k9[i]
                    + B10 * k10[i]
                    + B11 * k11[i]
                    + B12 * k12[i];
                ynew[i] = y[i] + h * bk;
                let sk = core.opts.atol + core.opts.rtol * y[i].abs().max(ynew[i].abs());
                let err3 = bk - BHH1 * k1[i] - BHH2 * k9[i] - BHH3 * k12[i];
                let err5 = ER1 * k1[i]
                    + ER6 * k6[i]
                    + ER7 * k7[i]
                    + ER8 * k8[i]
                    + ER9 * k9[i]
                    + ER10 * k10[i]
                    + ER11 * k11[i]
                    + ER12 * k12[i];
                e3 += (err3 / sk).powi(2);
                e5 += (err5 / sk).powi(2);
            }
            let deno = e5 + 0.01 * e3;
            let deno = if deno > 0.0 { deno } else { 1.0 };
            let e = h.abs() * e5 * (1.0 / (lane as f64 * deno)).sqrt();
            // (NaN-propagating maximum: a non-finite lane must be seen.)
            if e.is_nan() || e > err {
                err = e;
            }
        }
        if !err.is_finite() || ynew.iter().any(|v| !v.is_finite()) {
            return f64::NAN;
        }
        err
    }

    /// After an accepted step to `t_new`: f at the new point (stage 13), the three extra
    /// stages and the dense-output coefficients of the step.
    #[inline(always)]
    fn dense<S: OdeSystem + ?Sized>(&mut self, trial: Trial<'_, S>) -> DenseSegment {
        let Trial {
            core,
            sys,
            h,
            t_new,
        } = trial;
        let n = core.n;
        let t = core.t;
        let y = &core.y;
        let ynew = &core.ynew;
        let k1 = &core.k1[..];
        let [_, _, _, _, k6, k7, k8, k9, k10, k11, k12, k13, k14, k15, k16] = &mut self.k;
        sys.rhs(t_new, ynew, k13);
        let yt = &mut core.ytmp;
        combine(
            yt,
            y,
            h,
            [
                (A141, k1),
                (A147, k7),
                (A148, k8),
                (A149, k9),
                (A1410, k10),
                (A1411, k11),
                (A1412, k12),
                (A1413, k13),
            ],
        );
        sys.rhs(t + C14 * h, yt, k14);
        combine(
            yt,
            y,
            h,
            [
                (A151, k1),
                (A156, k6),
                (A157, k7),
                (A158, k8),
                (A1511, k11),
                (A1512, k12),
                (A1513, k13),
                (A1514, k14),
            ],
        );
        sys.rhs(t + C15 * h, yt, k15);
        combine(
            yt,
            y,
            h,
            [
                (A161, k1),
                (A166, k6),
                (A167, k7),
                (A168, k8),
                (A169, k9),
                (A1613, k13),
                (A1614, k14),
                (A1615, k15),
            ],
        );
        sys.rhs(t + C16 * h, yt, k16);
        core.n_rhs += 4;
        let mut rc = hermite_table(
            8,
            &y[..n],
            &ynew[..n],
            h,
            &k1[..n],
            &k13[..n],
            std::mem::take(&mut core.spare),
        );
        let ks: [&[f64]; 12] = [
            &k1[..n],
            &k6[..n],
            &k7[..n],
            &k8[..n],
            &k9[..n],
            &k10[..n],
            &k11[..n],
            &k12[..n],
            &k13[..n],
            &k14[..n],
            &k15[..n],
            &k16[..n],
        ];
        // Row by row, component after component (the sum over the stages in the order of
        // `DENSE` for each component).
        for (row, d) in DENSE.iter().enumerate() {
            let out = &mut rc[(4 + row) * n..(5 + row) * n];
            for (i, o) in out.iter_mut().enumerate() {
                let mut s = 0.0;
                for (dj, kj) in d.iter().zip(&ks) {
                    s += dj * kj[i];
                }
                *o = h * s;
            }
        }
        DenseSegment::order7(t, h, n, rc)
    }
}

impl Dop853Pair {
    /// The stages and the error norm of a trial step (the driver's `attempt`).
    #[inline(always)]
    fn attempt_body<S: OdeSystem + ?Sized>(&mut self, trial: Trial<'_, S>) -> f64 {
        let core = trial.core;
        self.stages(core, trial.sys, trial.h, trial.t_new);
        self.solution_and_error(core, trial.h)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn attempt_avx512<S: OdeSystem + ?Sized>(&mut self, trial: Trial<'_, S>) -> f64 {
        self.attempt_body(trial)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn dense_avx512<S: OdeSystem + ?Sized>(&mut self, trial: Trial<'_, S>) -> DenseSegment {
        self.dense(trial)
    }

    fn has_avx512() -> bool {
        #[cfg(target_arch = "x86_64")]
        {
            std::is_x86_feature_detected!("avx512f")
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    }
}

impl EmbeddedPair for Dop853Pair {
    /// The combined error estimate behaves like h^8 (IORD = 8 of DOP853).
    const ORDER: u32 = 8;

    fn with_dim(n: usize) -> Self {
        Dop853Pair {
            k: std::array::from_fn(|_| vec![0.0; n]),
            avx512: Self::has_avx512(),
        }
    }

    fn attempt<S: OdeSystem + ?Sized>(&mut self, trial: Trial<'_, S>) -> f64 {
        #[cfg(target_arch = "x86_64")]
        if self.avx512 {
            // SAFETY: `avx512` was set after detecting AVX-512F.
            return unsafe { self.attempt_avx512(trial) };
        }
        self.attempt_body(trial)
    }

    /// `clamp(0.9 err^(-1/8), 1/3, 6)` (DOP853's defaults, no PI term).
    fn accept_factor(&self, err: f64) -> f64 {
        if err == 0.0 {
            FAC_MAX
        } else {
            (SAFETY * err.powf(-1.0 / 8.0)).clamp(FAC_MIN, FAC_MAX)
        }
    }

    fn reject_factor(&self, err: f64) -> f64 {
        (SAFETY * err.powf(-1.0 / 8.0)).max(FAC_MIN)
    }

    /// Stage 13 (f at the new point), the three extra stages and the 7th-order dense
    /// output; `None` when stage 13 is not finite.
    fn dense_output<S: OdeSystem + ?Sized>(&mut self, trial: Trial<'_, S>) -> Option<DenseSegment> {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `avx512` was set after detecting AVX-512F.
        let seg = if self.avx512 {
            unsafe { self.dense_avx512(trial) }
        } else {
            self.dense(trial)
        };
        #[cfg(not(target_arch = "x86_64"))]
        let seg = self.dense(trial);
        if self.k[11].iter().any(|v| !v.is_finite()) {
            return None;
        }
        Some(seg)
    }

    fn swap_fsal(&mut self, core: &mut Core) {
        std::mem::swap(&mut core.k1, &mut self.k[11]);
    }
}

/// Rows d4..d7 of the dense output over stages (1, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16).
const DENSE: [[f64; 12]; 4] = [
    [
        D41, D46, D47, D48, D49, D410, D411, D412, D413, D414, D415, D416,
    ],
    [
        D51, D56, D57, D58, D59, D510, D511, D512, D513, D514, D515, D516,
    ],
    [
        D61, D66, D67, D68, D69, D610, D611, D612, D613, D614, D615, D616,
    ],
    [
        D71, D76, D77, D78, D79, D710, D711, D712, D713, D714, D715, D716,
    ],
];

#[cfg(test)]
mod tests {
    use super::*;

    /// The tableau satisfies the order conditions it must (Hairer et al. 1993, Sect. II.2):
    /// row sums `c_i = sum_j a_ij` (all 16 stages), the quadrature conditions
    /// `sum_i b_i c_i^(q-1) = 1/q` for q = 1..8 (order 8), the same for q = 1..3 of the
    /// 3rd-order weights bhh, and `sum_i er_i c_i^(q-1) = 0` for q = 1..5 (er = b minus
    /// 5th-order weights), plus `sum_i b_i a_ij = b_j (1 - c_j)` (simplifying assumption D(1)
    /// of the 8th-order method, which holds for this pair at j = 1, 6..12).
    #[test]
    fn tableau_meets_order_conditions() {
        let mut a = [[0.0f64; 16]; 16];
        let set = |a: &mut [[f64; 16]; 16], i: usize, j: usize, v: f64| a[i - 1][j - 1] = v;
        for (i, j, v) in [
            (2, 1, A21),
            (3, 1, A31),
            (3, 2, A32),
            (4, 1, A41),
            (4, 3, A43),
            (5, 1, A51),
            (5, 3, A53),
            (5, 4, A54),
            (6, 1, A61),
            (6, 4, A64),
            (6, 5, A65),
            (7, 1, A71),
            (7, 4, A74),
            (7, 5, A75),
            (7, 6, A76),
            (8, 1, A81),
            (8, 4, A84),
            (8, 5, A85),
            (8, 6, A86),
            (8, 7, A87),
            (9, 1, A91),
            (9, 4, A94),
            (9, 5, A95),
            (9, 6, A96),
            (9, 7, A97),
            (9, 8, A98),
            (10, 1, A101),
            (10, 4, A104),
            (10, 5, A105),
            (10, 6, A106),
            (10, 7, A107),
            (10, 8, A108),
            (10, 9, A109),
            (11, 1, A111),
            (11, 4, A114),
            (11, 5, A115),
            (11, 6, A116),
            (11, 7, A117),
            (11, 8, A118),
            (11, 9, A119),
            (11, 10, A1110),
            (12, 1, A121),
            (12, 4, A124),
            (12, 5, A125),
            (12, 6, A126),
            (12, 7, A127),
            (12, 8, A128),
            (12, 9, A129),
            (12, 10, A1210),
            (12, 11, A1211),
            (14, 1, A141),
            (14, 7, A147),
            (14, 8, A148),
            (14, 9, A149),
            (14, 10, A1410),
            (14, 11, A1411),
            (14, 12, A1412),
            (14, 13, A1413),
            (15, 1, A151),
            (15, 6, A156),
            (15, 7, A157),
            (15, 8, A158),
            (15, 11, A1511),
            (15, 12, A1512),
            (15, 13, A1513),
            (15, 14, A1514),
            (16, 1, A161),
            (16, 6, A166),
            (16, 7, A167),
            (16, 8, A168),
            (16, 9, A169),
            (16, 13, A1613),
            (16, 14, A1614),
            (16, 15, A1615),
        ] {
            set(&mut a, i, j, v);
        }
        let b = [B1, 0.0, 0.0, 0.0, 0.0, B6, B7, B8, B9, B10, B11, B12];
        a[12][..12].copy_from_slice(&b); // stage 13 is the new point
        let c = [
            0.0, C2, C3, C4, C5, C6, C7, C8, C9, C10, C11, 1.0, 1.0, C14, C15, C16,
        ];
        for i in 0..16 {
            let row: f64 = a[i].iter().sum();
            assert!(
                (row - c[i]).abs() < 1e-14,
                "row {}: {row} vs c {}",
                i + 1,
                c[i]
            );
        }
        let quad = |w: &[f64], q: i32| -> f64 {
            w.iter()
                .zip(&c)
                .map(|(wi, ci)| wi * ci.powi(q - 1))
                .sum::<f64>()
        };
        for q in 1..=8 {
            let s = quad(&b, q);
            assert!((s - 1.0 / q as f64).abs() < 1e-14, "b, q = {q}: {s}");
        }
        let mut bhh = [0.0; 12];
        bhh[0] = BHH1;
        bhh[8] = BHH2;
        bhh[11] = BHH3;
        for q in 1..=3 {
            let s = quad(&bhh, q);
            assert!((s - 1.0 / q as f64).abs() < 1e-14, "bhh, q = {q}: {s}");
        }
        let er = [
            ER1, 0.0, 0.0, 0.0, 0.0, ER6, ER7, ER8, ER9, ER10, ER11, ER12,
        ];
        for q in 1..=5 {
            let s = quad(&er, q);
            assert!(s.abs() < 1e-13, "er, q = {q}: {s}");
        }
        for j in [0usize, 5, 6, 7, 8, 9, 10, 11] {
            let s: f64 = (0..12).map(|i| b[i] * a[i][j]).sum();
            assert!(
                (s - b[j] * (1.0 - c[j])).abs() < 1e-13,
                "D(1) at stage {}: {s} vs {}",
                j + 1,
                b[j] * (1.0 - c[j])
            );
        }
    }
}
