//! Constant-time-lag tides between the star and its planets as a force in the N-body map:
//! the model of REBOUNDx's `tides_constant_time_lag` (Baronett et al. 2022, MNRAS 510,
//! 6001), which is Hut's (1981, A&A 99, 126) weak-friction tide with the spin held fixed.
//!
//! # Model
//! A body of radius `R`, potential Love number `k2`, time lag `tau` and spin vector `Omega`
//! (held constant) is deformed by a point mass `m_s` at `d = r_t - r_s` (target minus
//! source), `v = v_t - v_s`, `r = |d|`. Its bulge is the equilibrium bulge of the position
//! the source had, in the body's rotating frame, a time `tau` earlier; to first order in
//! `tau` (Hut 1981, Sect. 2; Eggleton, Kiseleva & Hut 1998, ApJ 499, 853; Bolmont et al.
//! 2015, A&A 583, A116, Eqs. 5-7) the force on the deformed body is
//!
//! ```text
//! F = -K/r^8 [ (1 + 3 tau (d.v)/r^2) d - tau (Omega x d - thetadot x d) ],
//!     K = 3 G m_s^2 k2 R^5,   thetadot = (d x v) / r^2,
//! ```
//!
//! and `-F` acts on the source (momentum is conserved). Since `thetadot x d = v - d (d.v) /
//! r^2`, this is `F = -K/r^8 [ d + 2 tau (d.v)/r^2 d + tau v - tau Omega x d ]`. The tide
//! raised on a planet by the star (`m_s = m_0`, the planet's `R`, `k2`, `tau`, `Omega`) and
//! the tide raised on the star by each planet (`m_s = m_i`, the star's parameters) act on
//! the same pair along the same line, so per planet `i`, with `d = r_i - r_0`, the force on
//! the planet is
//!
//! ```text
//! F_i = -1/r^8 [ A d + 2 B (d.v)/r^2 d + B v - W x d ],
//!   A = 3 G (m_0^2 k2_p R_p^5 + m_i^2 k2_0 R_0^5),
//!   B = 3 G (m_0^2 k2_p R_p^5 tau_p + m_i^2 k2_0 R_0^5 tau_0),
//!   W = 3 G (m_0^2 k2_p R_p^5 tau_p Omega_p + m_i^2 k2_0 R_0^5 tau_0 Omega_0),
//! ```
//!
//! the sum of REBOUNDx's two calls (its spin is `OmegaMag` along z; here any constant
//! vector). The `A` term is conservative, `F = -grad U` with
//!
//! ```text
//! U_i = -A / (6 r^6)
//! ```
//!
//! (REBOUNDx's `tides_constant_time_lag_potential`), which gives the classical apsidal
//! motion of a tidally distorted body, `dvarpi/dt = 15/2 k2 (m_s/m_t) (R/a)^5 n (1 + 3/2 e^2
//! + 1/8 e^4) / (1 - e^2)^5` (Sterne 1939, MNRAS 99, 451, with his apsidal constant `k2/2`;
//! Ragozzine & Wolf 2009, ApJ 698, 1778). Orbit-averaged, the `B` and `W` terms give Hut's
//! da/dt and de/dt ([`crate::tides::ctl`] at zero obliquity, spin fixed).
//!
//! # How it enters the Wisdom-Holman step
//! As the GR potential does ([`super::gr`]): the forces are added to the inertial
//! accelerations of the kick (Jacobi maps: planet and star, then the Jacobi transform;
//! democratic heliocentric: the planet's barycentric velocity, the star's reaction being
//! implicit in those coordinates). The conservative part belongs to `H_I`: with `tau = 0`
//! the map stays symplectic and time-reversible, and [`super::Simulation::energy`] includes
//! `U_i`. The dissipative part depends on the velocities; the kick `v' = v + h a(x, v)`
//! evaluates it with the velocities the kick is handed (those the drift left at the kick's
//! time, before the kick). The velocity at the middle of the kick is `v + h a / 2`, so the
//! dissipative force is off by `(h/2) |a_kick| / |v|` of its scale `B |v| / r^8`: for a
//! lone planet `a_kick` is the tide itself and the error is `(h n / 2) A / (m_i G m_0 r^3)`,
//! ~`0.16 eps` at `h = P/20` with `eps = A/(m_i G m_0 r^3)` ~ `3 k2 (m_0/m_i) (R/r)^5`
//! (2e-6 for a hot Jupiter; the error is then along `d`, a function of the position that
//! changes no mean `a`); with other planets `a_kick` also holds their (oscillating) pull.
//! The step is thus second order in `h` for the conservative forces and first order in `h`
//! times `eps` for the dissipative one. The corrector's kicks carry the tide too (their
//! dissipation cancels to the same small order at synchronisation). Measured
//! (tests/nbody_tides.rs): a hot Jupiter's decay over 97 yr is REBOUNDx IAS15's to 3e-7 of
//! `Delta a` and 5e-7 of `Delta e` at `h = P/20.3` (REBOUND's own WHFast at that step misses
//! IAS15 by 4.5e-3; REBOUNDx warns that velocity-dependent forces in WHFast accumulate
//! errors).
//!
//! The lane maps do not carry the tide: [`super::Simulation`] runs a tidal system on the
//! scalar kernels of the same map (`jacobi_lanes` on `jacobi`, `democratic_lanes` on
//! `democratic`: the same orbits to rounding) and says so in [`super::Simulation::map`].
//!
//! # Validity
//! Weak friction (`tau` much shorter than the tidal periods: `tau |Omega - n| << 1`,
//! `tau n << 1`), equilibrium tides of degree 2, spins fixed (the angular momentum the
//! orbit exchanges with the spins is not followed: the spins must hold much more than the
//! orbit loses), star-planet tides only (no planet-planet tides, no cross terms between the
//! star's bulges raised by different planets, as REBOUNDx), separations above the sum of the
//! radii (a run stops with [`crate::error::StopReason::TidalContact`] below it).

use crate::constants::G_AU3_MSUN_YR2;
use crate::elements::{cross, dot, Vec3};
use crate::error::{Error, Result};

/// The constant-time-lag tide raised on one body (the star or a planet): its radius, Love
/// number, time lag and (fixed) spin. Attach with [`super::WhOptions::with_tide`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CtlTide {
    /// Physical radius `R`, au (> 0).
    pub radius_au: f64,
    /// Potential Love number of degree 2 (>= 0).
    pub k2: f64,
    /// Constant time lag `tau`, yr (>= 0; 0 keeps only the conservative tide).
    pub tau_yr: f64,
    /// Spin vector `Omega`, rad/yr, in the simulation's frame, held fixed (REBOUNDx: along
    /// z).
    pub spin_rad_yr: Vec3,
}

impl CtlTide {
    /// A tide with a lag and a spin.
    pub fn new(radius_au: f64, k2: f64, tau_yr: f64, spin_rad_yr: Vec3) -> Self {
        CtlTide {
            radius_au,
            k2,
            tau_yr,
            spin_rad_yr,
        }
    }

    /// The conservative tide alone (`tau = 0`; the spin then does not matter).
    pub fn conservative(radius_au: f64, k2: f64) -> Self {
        CtlTide::new(radius_au, k2, 0.0, [0.0; 3])
    }

    /// `R > 0`, `k2 >= 0`, `tau >= 0`, everything finite; `body` names the body (0 = the
    /// star) in the error.
    pub fn validate(&self, body: usize) -> Result<()> {
        let bad = |key: &str, v: f64, range: &str| Error::Physics {
            context: format!("N-body tide of body {body}"),
            message: format!("{key} = {v} must be finite and {range}"),
        };
        if !(self.radius_au.is_finite() && self.radius_au > 0.0) {
            return Err(bad("radius_au", self.radius_au, "> 0"));
        }
        if !(self.k2.is_finite() && self.k2 >= 0.0) {
            return Err(bad("k2", self.k2, ">= 0"));
        }
        if !(self.tau_yr.is_finite() && self.tau_yr >= 0.0) {
            return Err(bad("tau_yr", self.tau_yr, ">= 0"));
        }
        for (k, &c) in self.spin_rad_yr.iter().enumerate() {
            if !c.is_finite() {
                return Err(bad(&format!("spin_rad_yr[{k}]"), c, "(any sign)"));
            }
        }
        Ok(())
    }

    /// The dissipative part of the force on this body (the lag terms, `tau` in the module
    /// docs' `F`), Msun au/yr^2, raised by a point mass `m_source_msun` at `d_au` = this
    /// body minus the source, `v_au_yr` the relative velocity likewise.
    pub fn dissipative_force(&self, m_source_msun: f64, d_au: Vec3, v_au_yr: Vec3) -> Vec3 {
        let k = self.k_factor(m_source_msun) * self.tau_yr;
        let r2 = dot(d_au, d_au);
        let ir8 = 1.0 / (r2 * r2 * r2 * r2);
        let radial = 2.0 * dot(d_au, v_au_yr) / r2;
        let oxd = cross(self.spin_rad_yr, d_au);
        let mut f = [0.0; 3];
        for c in 0..3 {
            f[c] = -k * ir8 * (radial * d_au[c] + v_au_yr[c] - oxd[c]);
        }
        f
    }

    /// The power dissipated in this body by its tide, Msun au^2/yr^3 (arguments as
    /// [`CtlTide::dissipative_force`]): what the orbit and the spin lose together,
    /// `-F_d . v + Omega . (d x F_d)` (the orbit gains `F_d . v`, the spin `-d x F_d` of
    /// torque, angular momentum being conserved). With the spin held fixed the spin's share
    /// is not taken from it; orbit-averaged this is Hut's (1981) dissipation
    /// ([`crate::tides::ctl`], `heating_msun_au2_yr3`).
    pub fn dissipated_power(&self, m_source_msun: f64, d_au: Vec3, v_au_yr: Vec3) -> f64 {
        let f = self.dissipative_force(m_source_msun, d_au, v_au_yr);
        -dot(f, v_au_yr) + dot(self.spin_rad_yr, cross(d_au, f))
    }

    /// `3 G m_s^2 k2 R^5` for a source of mass `m_source_msun`.
    fn k_factor(&self, m_source_msun: f64) -> f64 {
        let r2 = self.radius_au * self.radius_au;
        3.0 * G_AU3_MSUN_YR2 * m_source_msun * m_source_msun * self.k2 * r2 * r2 * self.radius_au
    }
}

/// The tidal coefficients of every star-planet pair of a run (slot `i` = planet `i`; slot
/// 0 unused): `A`, `B`, `W` of the module docs, the pair's contact distance and the inverse
/// masses.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TidalPairs {
    a: Vec<f64>,
    b: Vec<f64>,
    w: Vec<Vec3>,
    /// Sum of the radii given (the planet's and the star's), au.
    contact_au: Vec<f64>,
    inv_m: Vec<f64>,
}

impl TidalPairs {
    /// The pairs of `masses_msun` (validated) with `tides[k]` on body `k` (`tides` may be
    /// shorter than the bodies: the rest have none). Errors for a bad tide, a tide on a
    /// massless planet or a tide on a body that does not exist; `None` when no pair feels
    /// any tide.
    pub(crate) fn new(masses_msun: &[f64], tides: &[Option<CtlTide>]) -> Result<Option<Self>> {
        let n = masses_msun.len();
        if let Some(k) = (n..tides.len()).find(|&k| tides[k].is_some()) {
            return Err(Error::Physics {
                context: format!("N-body tide of body {k}"),
                message: format!(
                    "there is no body {k}: the run has {n} bodies (0 = the star, 1 to {} the \
                     planets)",
                    n - 1
                ),
            });
        }
        for (k, t) in tides.iter().enumerate().take(n) {
            let Some(t) = t else { continue };
            t.validate(k)?;
            if k > 0 && masses_msun[k] <= 0.0 {
                return Err(Error::Physics {
                    context: format!("N-body tide of body {k}"),
                    message: "a tide raised on a planet needs its mass > 0 (its acceleration \
                              is the tidal force over its mass)"
                        .into(),
                });
            }
        }
        let star = tides.first().copied().flatten();
        let m0 = masses_msun[0];
        let mut p = TidalPairs {
            a: vec![0.0; n],
            b: vec![0.0; n],
            w: vec![[0.0; 3]; n],
            contact_au: vec![0.0; n],
            inv_m: masses_msun
                .iter()
                .map(|&m| if m > 0.0 { 1.0 / m } else { 0.0 })
                .collect(),
        };
        for i in 1..n {
            let planet = tides.get(i).copied().flatten();
            for (tide, m_source) in [(planet, m0), (star, masses_msun[i])] {
                let Some(t) = tide else { continue };
                let k = t.k_factor(m_source);
                p.a[i] += k;
                p.b[i] += k * t.tau_yr;
                for c in 0..3 {
                    p.w[i][c] += k * t.tau_yr * t.spin_rad_yr[c];
                }
                p.contact_au[i] += t.radius_au;
            }
        }
        let any = (1..n).any(|i| p.a[i] != 0.0 || p.b[i] != 0.0);
        Ok(any.then_some(p))
    }

    /// The tidal force on planet `i` at `d = r_i - r_0`, `v = v_i - v_0` (the star feels
    /// minus it), Msun au/yr^2.
    #[inline]
    fn force(&self, i: usize, d: Vec3, v: Vec3) -> Vec3 {
        let r2 = dot(d, d);
        let ir2 = 1.0 / r2;
        let ir4 = ir2 * ir2;
        let ir8 = ir4 * ir4;
        let radial = self.a[i] + 2.0 * self.b[i] * dot(d, v) * ir2;
        let wxd = cross(self.w[i], d);
        let mut f = [0.0; 3];
        for k in 0..3 {
            f[k] = -ir8 * (radial * d[k] + self.b[i] * v[k] - wxd[k]);
        }
        f
    }

    /// Whether planet `i` feels a tide.
    #[inline]
    fn active(&self, i: usize) -> bool {
        self.a[i] != 0.0 || self.b[i] != 0.0
    }

    /// Adds the tidal accelerations at inertial positions `pos` and velocities `vel` to the
    /// inertial accelerations `acc` (planet and star).
    pub(crate) fn add_inertial(&self, pos: &[Vec3], vel: &[Vec3], acc: &mut [Vec3]) {
        for i in 1..pos.len() {
            if !self.active(i) {
                continue;
            }
            let d = sub(pos[i], pos[0]);
            let v = sub(vel[i], vel[0]);
            let f = self.force(i, d, v);
            for k in 0..3 {
                acc[i][k] += f[k] * self.inv_m[i];
                acc[0][k] -= f[k] * self.inv_m[0];
            }
        }
    }

    /// Adds the planets' tidal accelerations at heliocentric positions `hpos` and velocities
    /// `hvel` (slot `i` = planet `i`) to `acc` (democratic heliocentric coordinates: the
    /// star's reaction is implicit in the barycentric velocities).
    pub(crate) fn add_heliocentric(&self, hpos: &[Vec3], hvel: &[Vec3], acc: &mut [Vec3]) {
        for i in 1..hpos.len() {
            if !self.active(i) {
                continue;
            }
            let f = self.force(i, hpos[i], hvel[i]);
            for k in 0..3 {
                acc[i][k] += f[k] * self.inv_m[i];
            }
        }
    }

    /// The conservative tidal potential `sum_i -A_i / (6 r_i^6)` of inertial positions
    /// `pos`, Msun au^2/yr^2.
    pub(crate) fn potential_energy(&self, pos: &[Vec3]) -> f64 {
        (1..pos.len())
            .filter(|&i| self.a[i] != 0.0)
            .map(|i| {
                let d = sub(pos[i], pos[0]);
                let r2 = dot(d, d);
                -self.a[i] / (6.0 * r2 * r2 * r2)
            })
            .sum()
    }

    /// The first planet closer to the star than the sum of the radii given, with its
    /// separation and that sum (au); non-finite separations count.
    pub(crate) fn contact(&self, pos: &[Vec3]) -> Option<(usize, f64, f64)> {
        (1..pos.len()).filter(|&i| self.active(i)).find_map(|i| {
            let r = dot(sub(pos[i], pos[0]), sub(pos[i], pos[0])).sqrt();
            let clear = r.is_finite() && r > self.contact_au[i];
            (!clear).then_some((i, r, self.contact_au[i]))
        })
    }
}

#[inline(always)]
fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
