//! Insolation: the top-of-atmosphere stellar flux that an orbit and spin history deliver to
//! each latitude (Berger 1978, J. Atmos. Sci. 35, 2362; the seed paper's Fig. 19).
//!
//! # Geometry
//! With obliquity `eps`, eccentricity `e` and the longitude of perihelion `varpi` measured
//! from the moving vernal equinox (La2004's convention: in milank's variables
//! `varpi + psi`, see docs/case-file.md, "Conventions"), a planet at true solar longitude `lambda`
//! (the longitude of the star seen from the planet, from the vernal equinox) has
//! - declination of the star `sin(delta) = sin(eps) sin(lambda)`;
//! - distance `a / r = (1 - e cos(lambda - varpi)) / (1 - e^2)` (the star's perihelion
//!   longitude seen from the planet is `varpi + 180 deg`);
//! - daily-mean insolation at latitude `phi` (Berger 1978, Eq. 11):
//!   `Q = (S / pi) (a/r)^2 [H0 sin(phi) sin(delta) + cos(phi) cos(delta) sin(H0)]` with the
//!   sunset hour angle `cos(H0) = -tan(phi) tan(delta)`, `H0 = pi` in polar day and `0` in
//!   polar night; `S` the stellar flux at the semi-major axis.
//!
//! # Averages over the year
//! Time and longitude are related by Kepler's second law, `dM = (r/a)^2 / sqrt(1 - e^2)
//! dlambda` (M the mean anomaly), so the `(a/r)^2` of `Q` cancels in every time average:
//! `<Q>_t = S / (pi sqrt(1 - e^2)) <B(lambda)>` with `B` the bracket above, averaged over the
//! longitudes of the interval and divided by its length in mean anomaly. The integrals over
//! `lambda` are done by Gauss-Legendre quadrature on the pieces between the polar day / night
//! transitions (where `B` has a kink), so they converge to rounding. Closed forms that check
//! it (tests/insolation.rs): the global annual mean `S / (4 sqrt(1 - e^2))`, the annual mean
//! at a pole `S sin(eps) / (pi sqrt(1 - e^2))`.
//!
//! - [`daily_mean_w_m2`]: at a solar longitude;
//! - [`solar_longitude_at`]: the longitude a given time after the vernal equinox;
//! - [`annual_mean_w_m2`], [`caloric_half_year_w_m2`] (Milankovitch's caloric summer and
//!   winter: the half year centred on the solstice, in time), [`peak_daily_w_m2`] (the largest
//!   daily mean of the year, the seed paper's Fig. 19), [`summer_energy_gj_m2`] (Huybers 2006,
//!   Science 313, 508: the energy of the days above a threshold).

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use crate::error::{fmt_number, Error, Result};

pub use crate::constants::SOLAR_CONSTANT_W_M2;

/// The orbit and spin that set a planet's insolation at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Eccentricity, [0, 1).
    pub e: f64,
    /// Obliquity, rad.
    pub obliquity_rad: f64,
    /// Longitude of perihelion from the moving vernal equinox (La2004's convention; milank's
    /// `varpi + psi`), rad.
    pub varpi_rad: f64,
}

impl Geometry {
    /// The geometry of every sample of a run's body series (None for a body without a
    /// spin): e and varpi from the orbit rows, obliquity and psi from the spin, the
    /// perihelion from the moving equinox `varpi + psi`.
    pub fn of_series(series: &crate::simulate::BodySeries) -> Option<Vec<Geometry>> {
        let spin = series.spin.as_ref()?;
        Some(
            series
                .orbit
                .iter()
                .zip(spin)
                .map(|(o, s)| {
                    let (e, _, _, varpi) = o.elements();
                    Geometry {
                        e,
                        obliquity_rad: s.obliquity_rad,
                        varpi_rad: varpi + s.psi_rad,
                    }
                })
                .collect(),
        )
    }

    /// The geometry at each row of a body's table columns: e, varpi (deg), obliquity (deg)
    /// and psi (deg); the perihelion from the moving equinox is varpi + psi.
    ///
    /// A row outside the domain of the formulas (e outside [0, 1), an obliquity outside
    /// [0, 180] deg, an angle that is not finite) is an [`Error::Invalid`] naming the row
    /// (1-based, after the header) and the column: a table edited or damaged by hand never
    /// gives silent garbage.
    pub fn of_columns(
        e: &[f64],
        varpi_deg: &[f64],
        obliquity_deg: &[f64],
        psi_deg: &[f64],
    ) -> Result<Vec<Geometry>> {
        let bad = |k: usize, col: &str, why: &str, x: f64| Error::Invalid {
            key: format!("row {} column {col}", k + 1),
            message: format!("{why} (got {})", crate::error::fmt_number(x)),
        };
        (0..e.len())
            .map(|k| {
                if !(0.0..1.0).contains(&e[k]) {
                    return Err(bad(k, "e", "the eccentricity must lie in [0, 1)", e[k]));
                }
                if !(0.0..=180.0).contains(&obliquity_deg[k]) {
                    let why = "the obliquity must lie in [0, 180] deg";
                    return Err(bad(k, "obliquity_deg", why, obliquity_deg[k]));
                }
                for (col, x) in [
                    ("varpi_deg", varpi_deg[k]),
                    ("precession_angle_deg", psi_deg[k]),
                ] {
                    if !x.is_finite() {
                        return Err(bad(k, col, "an angle must be finite", x));
                    }
                }
                Ok(Geometry {
                    e: e[k],
                    obliquity_rad: obliquity_deg[k].to_radians(),
                    varpi_rad: (varpi_deg[k] + psi_deg[k]).to_radians(),
                })
            })
            .collect()
    }

    /// The climatic precession `e sin(varpi)`.
    pub fn climatic_precession(&self) -> f64 {
        self.e * self.varpi_rad.sin()
    }
}

/// The bracket `H0 sin(phi) sin(delta) + cos(phi) cos(delta) sin(H0)` of Berger's daily
/// insolation, for `sin(delta)`.
fn bracket(lat_rad: f64, sin_delta: f64) -> f64 {
    let cos_delta = (1.0 - sin_delta * sin_delta).max(0.0).sqrt();
    let (sp, cp) = lat_rad.sin_cos();
    // cos(H0) = -tan(phi) tan(delta), written without tangents (poles, delta = 0).
    let num = -sp * sin_delta;
    let den = cp * cos_delta;
    let h0 = if num >= den {
        0.0 // polar night: cos(H0) >= 1
    } else if num <= -den {
        PI // polar day: cos(H0) <= -1
    } else {
        (num / den).acos()
    };
    h0 * sp * sin_delta + cp * cos_delta * h0.sin()
}

/// Daily-mean insolation, W/m^2, at latitude `lat_rad` and true solar longitude `lambda_rad`,
/// for a stellar flux `s_w_m2` at the semi-major axis (Berger 1978, Eq. 11).
pub fn daily_mean_w_m2(s_w_m2: f64, g: &Geometry, lat_rad: f64, lambda_rad: f64) -> f64 {
    let sin_delta = g.obliquity_rad.sin() * lambda_rad.sin();
    let a_over_r = (1.0 - g.e * (lambda_rad - g.varpi_rad).cos()) / (1.0 - g.e * g.e);
    s_w_m2 / PI * a_over_r * a_over_r * bracket(lat_rad, sin_delta)
}

/// Mean anomaly at true solar longitude `lambda` (rad): the true anomaly is
/// `lambda - varpi - pi` (the star's perihelion is at `varpi + pi`).
fn mean_anomaly_at(g: &Geometry, lambda: f64) -> f64 {
    let nu = lambda - g.varpi_rad - PI;
    let e = g.e;
    let ea = 2.0 * (((1.0 - e) / (1.0 + e)).sqrt() * (0.5 * nu).tan()).atan();
    // Keep the branch continuous with nu (atan folds to (-pi, pi)).
    let turns = ((nu - ea) / TAU).round();
    let ea = ea + turns * TAU;
    ea - e * ea.sin()
}

/// The true solar longitude (rad) a fraction `f` of the year after the vernal equinox
/// (`f = days after the equinox / days in the year`), by Kepler's equation.
pub fn solar_longitude_at(g: &Geometry, f: f64) -> f64 {
    let m0 = mean_anomaly_at(g, 0.0);
    let m = m0 + TAU * f;
    let e = g.e;
    // Kepler's equation by Newton from a starting value good to O(e^3).
    let mut ea = m + e * m.sin() + 0.5 * e * e * (2.0 * m).sin();
    for _ in 0..KEPLER_ITERATIONS {
        let d = (ea - e * ea.sin() - m) / (1.0 - e * ea.cos());
        ea -= d;
        if d.abs() < 1e-15 {
            break;
        }
    }
    let nu = 2.0 * (((1.0 + e) / (1.0 - e)).sqrt() * (0.5 * ea).tan()).atan();
    let nu = nu + ((ea - nu) / TAU).round() * TAU;
    nu + g.varpi_rad + PI
}

/// Newton iterations at most in [`solar_longitude_at`] (quadratic convergence from an
/// O(e^3) start: 4 suffice for e < 0.9 to 1e-15).
const KEPLER_ITERATIONS: usize = 30;

/// Gauss-Legendre nodes and weights on [-1, 1], 20 points.
fn gauss20() -> &'static [(f64, f64); 20] {
    use std::sync::OnceLock;
    static G: OnceLock<[(f64, f64); 20]> = OnceLock::new();
    G.get_or_init(|| {
        let n = 20;
        let mut out = [(0.0, 0.0); 20];
        for (i, slot) in out.iter_mut().enumerate() {
            // Newton on P_n from the Chebyshev-like guess.
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            *slot = (x, 2.0 / ((1.0 - x * x) * dp * dp));
        }
        out
    })
}

/// Longitudes in (l0, l1) where latitude `lat` passes a polar day / night transition
/// (`|sin(phi) sin(delta)| = cos(phi) cos(delta)`, i.e. `|delta| = 90 deg - |phi|`).
fn kinks(lat: f64, sin_eps: f64, l0: f64, l1: f64) -> Vec<f64> {
    let sd = lat.cos().abs(); // |sin delta| at the transition
    let mut out = Vec::new();
    if sin_eps <= 0.0 || sd >= sin_eps.abs() {
        return out;
    }
    let base = (sd / sin_eps).clamp(-1.0, 1.0).asin();
    let k0 = ((l0 - PI) / TAU).floor() as i64 - 1;
    for k in k0..k0 + 4 {
        let off = k as f64 * TAU;
        for l in [base, PI - base, PI + base, TAU - base] {
            let x = l + off;
            if x > l0 && x < l1 {
                out.push(x);
            }
        }
    }
    out.sort_by(f64::total_cmp);
    out
}

/// Integral of the bracket over solar longitudes [l0, l1] (rad), to rounding.
fn bracket_integral(lat: f64, sin_eps: f64, l0: f64, l1: f64) -> f64 {
    let mut edges = vec![l0];
    edges.extend(kinks(lat, sin_eps, l0, l1));
    edges.push(l1);
    let mut sum = 0.0;
    for w in edges.windows(2) {
        // Smooth between kinks; a few panels keep 20-point Gauss-Legendre exact to rounding.
        let panels = (((w[1] - w[0]) / (PI / 4.0)).ceil() as usize).max(1);
        let h = (w[1] - w[0]) / panels as f64;
        for p in 0..panels {
            let (a, b) = (w[0] + p as f64 * h, w[0] + (p + 1) as f64 * h);
            let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
            for &(x, wt) in gauss20() {
                let l = mid + half * x;
                sum += wt * half * bracket(lat, sin_eps * l.sin());
            }
        }
    }
    sum
}

/// Annual-mean insolation at latitude `lat_rad`, W/m^2 (time average over one orbit).
/// The bracket depends on `lambda` through `sin(lambda)` alone, and `B(phi, -x) =
/// B(-phi, x)`, so the year's integral is `2 int_0^(pi/2) [B(phi, s sin u) + B(-phi, s sin u)]
/// du`: one quarter of the longitudes, at most one kink per latitude.
pub fn annual_mean_w_m2(s_w_m2: f64, g: &Geometry, lat_rad: f64) -> f64 {
    let s = g.obliquity_rad.sin();
    let b = 2.0
        * (bracket_integral(lat_rad, s, 0.0, FRAC_PI_2)
            + bracket_integral(-lat_rad, s, 0.0, FRAC_PI_2));
    s_w_m2 / (PI * (1.0 - g.e * g.e).sqrt()) * b / TAU
}

/// Which caloric half-year.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Season {
    /// The half year centred on the local summer solstice (lambda = 90 deg north of the
    /// equator, 270 deg south of it).
    Summer,
    /// The half year centred on the local winter solstice.
    Winter,
}

/// Mean insolation over Milankovitch's caloric half-year at `lat_rad`, W/m^2: the half of
/// the year (in time) centred on the local solstice, as Berger (1978) and the `inso` package
/// define it (`inso_caloric_summer_NH`).
pub fn caloric_half_year_w_m2(s_w_m2: f64, g: &Geometry, lat_rad: f64, season: Season) -> f64 {
    let north = lat_rad >= 0.0;
    let solstice = match (season, north) {
        (Season::Summer, true) | (Season::Winter, false) => FRAC_PI_2,
        _ => 1.5 * PI,
    };
    // Mean anomaly of the solstice, then +- a quarter year.
    let m_sol = mean_anomaly_at(g, solstice);
    let m0 = mean_anomaly_at(g, 0.0);
    let f_sol = (m_sol - m0).rem_euclid(TAU) / TAU;
    let l0 = solar_longitude_at(g, f_sol - 0.25);
    let mut l1 = solar_longitude_at(g, f_sol + 0.25);
    while l1 <= l0 {
        l1 += TAU;
    }
    let b = bracket_integral(lat_rad, g.obliquity_rad.sin(), l0, l1);
    // Mean over half a year of time: divide by pi (half of 2 pi in mean anomaly).
    s_w_m2 / (PI * (1.0 - g.e * g.e).sqrt()) * b / PI
}

/// Coarse samples of the year searched for the peak before the refinement.
const PEAK_SAMPLES: usize = 96;

/// The largest daily-mean insolation of the year at `lat_rad`, W/m^2, and the solar
/// longitude (rad) where it occurs: a coarse scan of the year, then golden-section
/// refinement of the best bracket (to [`PEAK_TOLERANCE_RAD`]).
pub fn peak_daily_w_m2(s_w_m2: f64, g: &Geometry, lat_rad: f64) -> (f64, f64) {
    peak_on(s_w_m2, g, lat_rad, &CoarseYear::new(g))
}

/// The declination and distance factor of the coarse scan of [`peak_daily_w_m2`], shared by
/// every latitude at one time.
struct CoarseYear {
    sin_delta: [f64; PEAK_SAMPLES],
    ar2: [f64; PEAK_SAMPLES],
}

impl CoarseYear {
    fn new(g: &Geometry) -> Self {
        let h = TAU / PEAK_SAMPLES as f64;
        let mut c = CoarseYear {
            sin_delta: [0.0; PEAK_SAMPLES],
            ar2: [0.0; PEAK_SAMPLES],
        };
        for i in 0..PEAK_SAMPLES {
            let l = i as f64 * h;
            c.sin_delta[i] = g.obliquity_rad.sin() * l.sin();
            let ar = (1.0 - g.e * (l - g.varpi_rad).cos()) / (1.0 - g.e * g.e);
            c.ar2[i] = ar * ar;
        }
        c
    }
}

/// Golden-section tolerance of the peak's solar longitude, rad (the value is stationary
/// there: its error is ~ Q'' tol^2, below 1e-12 relative).
pub const PEAK_TOLERANCE_RAD: f64 = 1e-7;

fn peak_on(s_w_m2: f64, g: &Geometry, lat_rad: f64, coarse: &CoarseYear) -> (f64, f64) {
    let q = |l: f64| daily_mean_w_m2(s_w_m2, g, lat_rad, l);
    let mut best = (f64::NEG_INFINITY, 0.0);
    let h = TAU / PEAK_SAMPLES as f64;
    let mut best_i = 0;
    for i in 0..PEAK_SAMPLES {
        let v = s_w_m2 / PI * coarse.ar2[i] * bracket(lat_rad, coarse.sin_delta[i]);
        if v > best.0 {
            best = (v, i as f64 * h);
            best_i = i;
        }
    }
    let (mut a, mut b) = ((best_i as f64 - 1.0) * h, (best_i as f64 + 1.0) * h);
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (q(c), q(d));
    while b - a > PEAK_TOLERANCE_RAD {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = q(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = q(d);
        }
    }
    let l = 0.5 * (a + b);
    let v = q(l);
    if v >= best.0 {
        (v, l.rem_euclid(TAU))
    } else {
        best
    }
}

/// Times sampled per year by [`summer_energy_gj_m2`]: one per day of a 365-day year, as
/// Huybers (2006) sums daily means.
pub const ENERGY_SAMPLES: usize = 365;

/// Integrated summer energy (Huybers 2006): the sum of the daily-mean insolation over the
/// times of the year when it is at least `threshold_w_m2`, for a year of `year_s` seconds,
/// GJ/m^2 (midpoint rule on [`ENERGY_SAMPLES`] times uniform in mean anomaly).
pub fn summer_energy_gj_m2(
    s_w_m2: f64,
    g: &Geometry,
    lat_rad: f64,
    threshold_w_m2: f64,
    year_s: f64,
) -> f64 {
    let longitudes: Vec<f64> = (0..ENERGY_SAMPLES)
        .map(|i| solar_longitude_at(g, (i as f64 + 0.5) / ENERGY_SAMPLES as f64))
        .collect();
    energy_over(s_w_m2, g, lat_rad, threshold_w_m2, year_s, &longitudes)
}

/// The summer energy over the year's sampled `longitudes` (uniform in time), GJ/m^2.
fn energy_over(
    s_w_m2: f64,
    g: &Geometry,
    lat_rad: f64,
    threshold_w_m2: f64,
    year_s: f64,
    longitudes: &[f64],
) -> f64 {
    let dt = year_s / longitudes.len() as f64;
    let mut sum = 0.0;
    for &l in longitudes {
        let q = daily_mean_w_m2(s_w_m2, g, lat_rad, l);
        if q >= threshold_w_m2 {
            sum += q * dt;
        }
    }
    sum * 1e-9
}

/// What to compute at each time and latitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Quantity {
    /// Daily mean at a true solar longitude (rad, from the vernal equinox).
    DailyAtLongitude(f64),
    /// Daily mean at a fraction of the year after the vernal equinox (a calendar day).
    DailyAtFraction(f64),
    /// The largest daily mean of the year.
    Peak,
    /// The annual mean.
    Annual,
    /// The caloric summer half-year mean.
    CaloricSummer,
    /// The caloric winter half-year mean.
    CaloricWinter,
    /// The energy of the days above a threshold (W/m^2), for a year of `year_s` seconds, GJ/m^2.
    SummerEnergy {
        /// Threshold, W/m^2.
        threshold_w_m2: f64,
        /// Length of the planet's year, s.
        year_s: f64,
    },
}

/// The name of a [`Quantity`]: the one spelling used by the case file's `[insolation]
/// quantity`, the `milank insolation --quantity` flag and the Python package.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QuantityName {
    /// Daily mean at a solar longitude or a day of the year.
    Daily,
    /// The largest daily mean of the year.
    Peak,
    /// The annual mean.
    Annual,
    /// The caloric summer half-year mean.
    CaloricSummer,
    /// The caloric winter half-year mean.
    CaloricWinter,
    /// The energy of the days above a threshold (Huybers 2006).
    SummerEnergy,
}

impl QuantityName {
    /// Every quantity, in the order the help lists them.
    pub const ALL: [QuantityName; 6] = [
        QuantityName::Daily,
        QuantityName::Peak,
        QuantityName::Annual,
        QuantityName::CaloricSummer,
        QuantityName::CaloricWinter,
        QuantityName::SummerEnergy,
    ];

    /// The spelling: "daily" | "peak" | "annual" | "caloric_summer" | "caloric_winter" |
    /// "summer_energy".
    pub fn as_str(&self) -> &'static str {
        match self {
            QuantityName::Daily => "daily",
            QuantityName::Peak => "peak",
            QuantityName::Annual => "annual",
            QuantityName::CaloricSummer => "caloric_summer",
            QuantityName::CaloricWinter => "caloric_winter",
            QuantityName::SummerEnergy => "summer_energy",
        }
    }

    /// What it is, in words (figure titles, help).
    pub fn description(&self) -> &'static str {
        match self {
            QuantityName::Daily => "daily-mean insolation",
            QuantityName::Peak => "peak daily insolation",
            QuantityName::Annual => "annual-mean insolation",
            QuantityName::CaloricSummer => "caloric summer insolation",
            QuantityName::CaloricWinter => "caloric winter insolation",
            QuantityName::SummerEnergy => "summer energy",
        }
    }

    /// Parses a spelling of [`QuantityName::as_str`].
    pub fn parse(s: &str) -> Option<QuantityName> {
        QuantityName::ALL.into_iter().find(|q| q.as_str() == s)
    }

    /// The spellings, quoted and comma-separated, for messages.
    pub fn choices() -> String {
        let q: Vec<String> = QuantityName::ALL
            .iter()
            .map(|q| format!("\"{}\"", q.as_str()))
            .collect();
        q.join(", ")
    }

    /// The [`Quantity`] this name stands for: `daily` needs exactly one of a true solar
    /// longitude (deg) and a day after the vernal equinox (days, of a year of `year_s`
    /// seconds); `summer_energy` takes the threshold (W/m^2) and the year (s).
    pub fn quantity(
        &self,
        solar_longitude_deg: Option<f64>,
        day: Option<f64>,
        threshold_w_m2: f64,
        year_s: f64,
    ) -> crate::error::Result<Quantity> {
        let finite = |key: &str, x: f64| {
            if x.is_finite() {
                Ok(())
            } else {
                Err(Error::Invalid {
                    key: key.into(),
                    message: format!("must be a finite number (got {x})"),
                })
            }
        };
        if let Some(l) = solar_longitude_deg {
            finite("solar_longitude_deg", l)?;
        }
        if let Some(d) = day {
            finite("day", d)?;
        }
        if matches!(self, QuantityName::SummerEnergy) {
            finite("threshold_w_m2", threshold_w_m2)?;
            if threshold_w_m2 < 0.0 {
                return Err(Error::Invalid {
                    key: "threshold_w_m2".into(),
                    message: format!("must be >= 0 W/m^2 (got {threshold_w_m2})"),
                });
            }
        }
        if !(year_s.is_finite() && year_s > 0.0) {
            return Err(Error::Invalid {
                key: "year_s".into(),
                message: format!("the year must be finite and > 0 s (got {year_s})"),
            });
        }
        Ok(match self {
            QuantityName::Daily => match (solar_longitude_deg, day) {
                (Some(l), None) => Quantity::DailyAtLongitude(l.to_radians()),
                (None, Some(d)) => Quantity::DailyAtFraction(d * 86400.0 / year_s),
                _ => {
                    return Err(crate::error::Error::Usage(
                        "quantity \"daily\" needs exactly one of a solar longitude (deg) and \
                         a day of the year"
                            .into(),
                    ))
                }
            },
            QuantityName::Peak => Quantity::Peak,
            QuantityName::Annual => Quantity::Annual,
            QuantityName::CaloricSummer => Quantity::CaloricSummer,
            QuantityName::CaloricWinter => Quantity::CaloricWinter,
            QuantityName::SummerEnergy => Quantity::SummerEnergy {
                threshold_w_m2,
                year_s,
            },
        })
    }
}

/// The quantity at one time and latitude: the value (W/m^2, or GJ/m^2 for the summer
/// energy) and the solar longitude it refers to (daily means and the peak), rad.
pub fn evaluate(q: Quantity, s_w_m2: f64, g: &Geometry, lat_rad: f64) -> (f64, Option<f64>) {
    match q {
        Quantity::DailyAtLongitude(l) => (daily_mean_w_m2(s_w_m2, g, lat_rad, l), Some(l)),
        Quantity::DailyAtFraction(f) => {
            let l = solar_longitude_at(g, f);
            (
                daily_mean_w_m2(s_w_m2, g, lat_rad, l),
                Some(l.rem_euclid(TAU)),
            )
        }
        Quantity::Peak => {
            let (v, l) = peak_daily_w_m2(s_w_m2, g, lat_rad);
            (v, Some(l))
        }
        Quantity::Annual => (annual_mean_w_m2(s_w_m2, g, lat_rad), None),
        Quantity::CaloricSummer => (
            caloric_half_year_w_m2(s_w_m2, g, lat_rad, Season::Summer),
            None,
        ),
        Quantity::CaloricWinter => (
            caloric_half_year_w_m2(s_w_m2, g, lat_rad, Season::Winter),
            None,
        ),
        Quantity::SummerEnergy {
            threshold_w_m2,
            year_s,
        } => (
            summer_energy_gj_m2(s_w_m2, g, lat_rad, threshold_w_m2, year_s),
            None,
        ),
    }
}

/// Most values one insolation field may hold (times x latitudes): 2e7, about 0.5 GB in
/// memory and 0.8 GB of CSV (a 1e5-row run at 181 latitudes is 1.8e7).
pub const MAX_FIELD_VALUES: usize = 20_000_000;

/// Checks the inputs of [`field`] and its figure before any work: at least one time; one or
/// more latitudes in [-90, 90] deg, strictly increasing or decreasing (the figure's axis); a
/// flux per time; every semi-major axis and flux finite and > 0; and at most
/// [`MAX_FIELD_VALUES`] values.
pub fn check_field(a_au: &[f64], fluxes_w_m2: &[f64], latitudes_deg: &[f64]) -> Result<()> {
    let invalid = |key: String, message: String| Err(Error::Invalid { key, message });
    let n_latitudes = latitudes_deg.len();
    if a_au.is_empty() {
        return invalid(
            "rows".into(),
            "the table has no rows (an N-body run that stopped during its backward \
             padding writes none): there is no history to compute the insolation of"
                .into(),
        );
    }
    if n_latitudes == 0 {
        return invalid("latitudes".into(), "no latitudes: give at least one".into());
    }
    if let Some(l) = latitudes_deg.iter().find(|l| !(-90.0..=90.0).contains(*l)) {
        let m = format!(
            "{} deg: latitudes must lie in [-90, 90] deg",
            fmt_number(*l)
        );
        return invalid("latitudes".into(), m);
    }
    let rising = latitudes_deg.windows(2).all(|w| w[1] > w[0]);
    let falling = latitudes_deg.windows(2).all(|w| w[1] < w[0]);
    if !(rising || falling) {
        let m = "latitudes must be strictly increasing or decreasing (no repeats)".to_string();
        return invalid("latitudes".into(), m);
    }
    if fluxes_w_m2.len() != a_au.len() {
        let m = format!("{} fluxes for {} times", fluxes_w_m2.len(), a_au.len());
        return invalid("flux_w_m2".into(), m);
    }
    for (k, (&a, &f)) in a_au.iter().zip(fluxes_w_m2).enumerate() {
        if !(a.is_finite() && a > 0.0) {
            let m = format!(
                "a semi-major axis must be finite and > 0 (got {})",
                fmt_number(a)
            );
            return invalid(format!("row {} column a_au", k + 1), m);
        }
        if !(f.is_finite() && f > 0.0) {
            let m = format!(
                "the stellar flux must be finite and > 0 (got {})",
                fmt_number(f)
            );
            return invalid(format!("row {} flux_w_m2", k + 1), m);
        }
    }
    let n = a_au.len().saturating_mul(n_latitudes);
    if n > MAX_FIELD_VALUES {
        return invalid(
            "latitudes".into(),
            format!(
                "{} times x {n_latitudes} latitudes is {n} values, more than {MAX_FIELD_VALUES}: \
                 use fewer latitudes or a run with a longer output cadence",
                a_au.len()
            ),
        );
    }
    Ok(())
}

/// The quantity over a history: `geometries[t]` with stellar flux `fluxes_w_m2[t]` at the
/// semi-major axis, at every latitude (rad); `result[t][latitude]`. Times run in parallel.
pub fn field(
    q: Quantity,
    geometries: &[Geometry],
    fluxes_w_m2: &[f64],
    latitudes_rad: &[f64],
) -> Vec<Vec<(f64, Option<f64>)>> {
    use rayon::prelude::*;
    geometries
        .par_iter()
        .zip(fluxes_w_m2)
        .map(|(g, &s)| match q {
            // The year's longitudes are the same at every latitude: solve Kepler once.
            Quantity::SummerEnergy {
                threshold_w_m2,
                year_s,
            } => {
                let longitudes: Vec<f64> = (0..ENERGY_SAMPLES)
                    .map(|i| solar_longitude_at(g, (i as f64 + 0.5) / ENERGY_SAMPLES as f64))
                    .collect();
                latitudes_rad
                    .iter()
                    .map(|&lat| {
                        (
                            energy_over(s, g, lat, threshold_w_m2, year_s, &longitudes),
                            None,
                        )
                    })
                    .collect()
            }
            Quantity::Peak => {
                let coarse = CoarseYear::new(g);
                latitudes_rad
                    .iter()
                    .map(|&lat| {
                        let (v, l) = peak_on(s, g, lat, &coarse);
                        (v, Some(l))
                    })
                    .collect()
            }
            _ => latitudes_rad
                .iter()
                .map(|&lat| evaluate(q, s, g, lat))
                .collect(),
        })
        .collect()
}

/// What a case's `[insolation]` table asks `run` to write for each spin body.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// The quantity (`SummerEnergy`'s `year_s` is replaced by the body's own year).
    pub quantity: Quantity,
    /// Latitudes, deg.
    pub latitudes_deg: Vec<f64>,
}

/// The long-form CSV of a field: `time_yr,latitude_deg,insolation_w_m2` (`energy_gj_m2` for
/// the summer energy), plus `solar_longitude_deg` for daily means and the peak.
pub fn field_csv(
    q: Quantity,
    times_yr: &[f64],
    latitudes_deg: &[f64],
    values: &[Vec<(f64, Option<f64>)>],
    fmt: impl Fn(f64) -> String,
) -> String {
    let energy = matches!(q, Quantity::SummerEnergy { .. });
    let with_lon = matches!(
        q,
        Quantity::DailyAtLongitude(_) | Quantity::DailyAtFraction(_) | Quantity::Peak
    );
    let mut csv = String::from("time_yr,latitude_deg,");
    csv.push_str(if energy {
        "energy_gj_m2"
    } else {
        "insolation_w_m2"
    });
    if with_lon {
        csv.push_str(",solar_longitude_deg");
    }
    csv.push('\n');
    for (k, row) in values.iter().enumerate() {
        for (lat, (v, l)) in latitudes_deg.iter().zip(row) {
            csv.push_str(&fmt(times_yr[k]));
            csv.push(',');
            csv.push_str(&fmt(*lat));
            csv.push(',');
            csv.push_str(&fmt(*v));
            if with_lon {
                csv.push(',');
                if let Some(x) = l {
                    csv.push_str(&fmt(x.to_degrees()));
                }
            }
            csv.push('\n');
        }
    }
    csv
}
