//! The symplectic correctors of the Jacobi maps ([`super::jacobi`], [`super::jacobi_lanes`]):
//! their coefficients, their stages and their application, written once for both maps.
//!
//! # When to use them
//! Always with Jacobi coordinates, unless a run must be exactly time-reversible: order 11
//! (the default, [`Corrector::Order11`]) brings the energy error of the Sun + 8 planets at
//! dt = 8 d from ~1e-7 to ~1e-11 for the price of one application of `C` at the start of a
//! stretch of steps and one of `C^-1` at each output (no cost per step between outputs).
//! The democratic maps have none (the corrector needs the Jacobi splitting).
//!
//! # Choosing dt
//! As for the map ([`super::jacobi`]): the corrector removes the `O(eps dt^2)` error up to
//! `O(eps dt^p)`, so it helps most when `dt` is already small enough for the map itself; it
//! does not extend the range of usable steps.
//!
//! # Method (Wisdom, Holman & Touma 1996, Fields Inst. Commun. 10, 217; Wisdom 2006, AJ 131,
//! 2294; Rein, Tamayo & Brown 2019, MNRAS 489, 4632)
//! The map is conjugate, `M = C^-1 exp(dt H~) C`, to the flow of a Hamiltonian `H~` that
//! differs from H by `O(eps^2 dt^2)` only. Applying `C` once at the start and `C^-1` at
//! every output removes the `O(eps dt^2)` error up to `O(eps dt^p)`, p = 3, 5, 7, 11, 17. `C`
//! is a product of `Z(a, b) = D(a) K(-b) D(-2a) K(b) D(a)` with `a = k alpha dt`,
//! `alpha = sqrt(7/40)` and the coefficients `b` of Wisdom et al. 1996 (orders 3-7), Wisdom
//! 2006 (order 11) and Rein, Tamayo & Brown 2019 (order 17), in the order used by REBOUND's
//! WHFast (the literature values are reproduced in [`CORRECTOR_B_3`] etc.). Correctors need
//! Jacobi coordinates ([`crate::nbody::NbodyMap`] allows no other pairing). The approximate
//! corrector is not exactly even in dt, so reversing a corrected run returns to the start
//! only to the corrector's truncation error (the uncorrected map is exact).

// Literature digits of the corrector coefficients are kept as published.
#![allow(clippy::excessive_precision)]

use super::Bodies;

/// `alpha = sqrt(7/40)`: the corrector drifts are multiples `k alpha dt` (Wisdom et al. 1996).
pub const CORRECTOR_ALPHA: f64 =
    0.418_330_013_267_037_773_989_086_012_892_593_744_696_407_684_649_34;
/// Third-order corrector coefficient (Wisdom, Holman & Touma 1996).
pub const CORRECTOR_B_3: [f64; 1] =
    [-0.024_900_596_027_799_867_499_350_357_910_273_437_184_309_981_229_127];
/// Fifth-order corrector coefficients (Wisdom, Holman & Touma 1996).
pub const CORRECTOR_B_5: [f64; 2] = [
    -0.008_300_198_675_933_289_166_450_119_303_424_479_061_436_660_409_709_0,
    0.041_500_993_379_666_445_832_250_596_517_122_395_307_183_302_048_545,
];
/// Seventh-order corrector coefficients (Wisdom, Holman & Touma 1996).
pub const CORRECTOR_B_7: [f64; 3] = [
    0.002_492_681_142_692_210_577_903_059_395_277_696_445_053_900_858_221_9,
    -0.018_270_923_246_702_131_478_062_356_884_535_264_841_652_263_842_597,
    0.053_964_399_093_127_498_721_765_893_493_510_877_532_452_806_339_655,
];
/// Eleventh-order corrector coefficients (Wisdom 2006; Rein & Tamayo 2015, Table 1).
pub const CORRECTOR_B_11: [f64; 5] = [
    0.000_203_615_796_478_546_513_016_328_187_746_337_164_736_965_374_368_47,
    -0.002_348_721_529_229_535_418_830_732_885_105_548_987_625_509_741_975_4,
    0.012_309_078_592_019_946_317_544_564_763_237_909_911_330_686_448_336,
    -0.038_121_613_681_288_650_508_647_613_260_247_372_125_243_616_270_670,
    0.072_593_394_748_842_738_674_253_180_742_744_961_827_622_366_521_517,
];
/// Seventeenth-order corrector coefficients (Rein, Tamayo & Brown 2019).
pub const CORRECTOR_B_17: [f64; 8] = [
    -0.000_004_334_741_547_337_358_019_065_022_349_812_494_489_678_984_143_224_1,
    0.000_076_436_355_227_935_738_363_241_846_979_413_475_106_795_392_377_415,
    -0.000_635_999_830_758_176_589_831_668_816_250_785_458_641_408_485_602_59,
    0.003_313_257_706_938_065_565_549_019_683_345_199_408_006_680_161_145_9,
    -0.012_071_760_822_342_291_062_449_751_726_959_664_253_913_904_872_527,
    0.032_422_198_864_713_580_293_681_523_029_577_130_832_258_806_467_604,
    -0.065_192_863_576_377_893_658_290_760_803_725_762_027_864_651_086_787,
    0.093_056_103_771_425_958_591_541_059_067_553_547_100_903_397_724_386,
];

/// The symplectic corrector of the Jacobi map: its order p removes the `O(eps dt^2)` error
/// up to `O(eps dt^p)` (Wisdom et al. 1996; Wisdom 2006; Rein, Tamayo & Brown 2019).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Corrector {
    /// No corrector.
    None,
    /// Third order.
    Order3,
    /// Fifth order.
    Order5,
    /// Seventh order.
    Order7,
    /// Eleventh order (default: energy error ~1e-11 for the Sun + 8 planets at dt = 8 d).
    #[default]
    Order11,
    /// Seventeenth order.
    Order17,
}

impl Corrector {
    /// The order p (0 for none).
    pub fn order(self) -> u32 {
        match self {
            Corrector::None => 0,
            Corrector::Order3 => 3,
            Corrector::Order5 => 5,
            Corrector::Order7 => 7,
            Corrector::Order11 => 11,
            Corrector::Order17 => 17,
        }
    }

    /// The corrector of order `p` (0, 3, 5, 7, 11 or 17).
    pub fn of_order(p: u32) -> Option<Corrector> {
        [
            Corrector::None,
            Corrector::Order3,
            Corrector::Order5,
            Corrector::Order7,
            Corrector::Order11,
            Corrector::Order17,
        ]
        .into_iter()
        .find(|c| c.order() == p)
    }
}

/// The sequence of `Z(a, b)` stages of the corrector `C` of a given order, as
/// `(a / dt, b / dt)`; the inverse `C^-1` is the same sequence with `b -> -b`. Empty for
/// order 0 (no corrector).
pub(crate) fn corrector_stages(order: u32) -> Vec<(f64, f64)> {
    let b: &[f64] = match order {
        3 => {
            let b = CORRECTOR_B_3[0];
            return vec![(CORRECTOR_ALPHA, -b), (-CORRECTOR_ALPHA, b)];
        }
        5 => &CORRECTOR_B_5,
        7 => &CORRECTOR_B_7,
        11 => &CORRECTOR_B_11,
        17 => &CORRECTOR_B_17,
        _ => return Vec::new(),
    };
    let m = b.len();
    let mut st = Vec::with_capacity(2 * m);
    for (j, &bj) in b.iter().enumerate() {
        st.push((-((m - j) as f64) * CORRECTOR_ALPHA, -bj));
    }
    for (j, &bj) in b.iter().enumerate().rev() {
        st.push((((m - j) as f64) * CORRECTOR_ALPHA, bj));
    }
    st
}

/// What a corrector is built from: a map split into a drift `D` (the Kepler part `H_K`) and
/// a kick `K` (the interaction part `H_I`), and the stages of its corrector.
pub(crate) trait DriftKick {
    /// The stages `(a / dt, b / dt)` of the map's corrector ([`corrector_stages`]; empty:
    /// none).
    fn corrector_stages(&self) -> &[(f64, f64)];
    /// The drift `D(h)` of every body.
    fn drift(&mut self, b: &mut Bodies, h: f64);
    /// The kick `K(h)` of every body.
    fn kick(&mut self, b: &mut Bodies, h: f64);
}

/// Applies the corrector `C` (`sign = 1`) or its inverse `C^-1` (`sign = -1`) of a map with
/// time step `dt` to the state in `b` (nothing when the map has no corrector).
pub(crate) fn apply_corrector<M: DriftKick>(map: &mut M, b: &mut Bodies, dt: f64, sign: f64) {
    for s in 0..map.corrector_stages().len() {
        let (a, bs) = map.corrector_stages()[s];
        corrector_z(map, b, a * dt, sign * bs * dt);
    }
}

/// Corrector stage `Z(a, b) = D(a) K(-b) D(-2a) K(b) D(a)`.
fn corrector_z<M: DriftKick>(map: &mut M, bodies: &mut Bodies, a: f64, b: f64) {
    map.drift(bodies, a);
    map.kick(bodies, -b);
    map.drift(bodies, -2.0 * a);
    map.kick(bodies, b);
    map.drift(bodies, a);
}

/// One step of a corrected Jacobi map (`WhMap::step` of both Jacobi maps): the corrector
/// `C` before the first step, then the lazily synchronised drift and the kick.
#[inline]
pub(crate) fn corrected_step<M: DriftKick>(map: &mut M, b: &mut Bodies, dt: f64, first: bool) {
    if first {
        apply_corrector(map, b, dt, 1.0);
    }
    map.drift(b, if first { 0.5 * dt } else { dt });
    map.kick(b, dt);
}

/// The synchronisation of a corrected Jacobi map: the half drift the stored state is short
/// of, then the inverse corrector `C^-1`.
pub(crate) fn corrected_synchronize<M: DriftKick>(map: &mut M, b: &mut Bodies, dt: f64) {
    map.drift(b, 0.5 * dt);
    apply_corrector(map, b, dt, -1.0);
}
