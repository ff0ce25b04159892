//! The one interface between orbit models and the spin solver.
//!
//! An [`OrbitHistory`] gives, for any body and time, the orbit quantities the obliquity
//! equations (seed paper Eqs. 12-19) need: a, e, p, q and dp/dt, dq/dt. Laplace-Lagrange
//! (closed form), the 4th-order secular model (dense output of its integrator) and the
//! N-body model (filtered, interpolated) all implement it; the spin solver knows nothing of
//! which one drives it.
//!
//! Frame: the history's reference plane (the invariable plane for cases run with
//! `plane = "invariable"`). Time: years from the start of the run (negative into the past).

use crate::error::Result;

/// One body's orbit at one time.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OrbitSample {
    /// Semi-major axis, au.
    pub a_au: f64,
    /// `e sin(varpi)`.
    pub h: f64,
    /// `e cos(varpi)`.
    pub k: f64,
    /// `sin(i/2) sin(Omega)`.
    pub p: f64,
    /// `sin(i/2) cos(Omega)`.
    pub q: f64,
    /// dp/dt, 1/yr.
    pub dpdt_per_yr: f64,
    /// dq/dt, 1/yr.
    pub dqdt_per_yr: f64,
}

impl OrbitSample {
    /// Eccentricity.
    pub fn e(&self) -> f64 {
        self.h.hypot(self.k)
    }
    /// Inclination, rad.
    pub fn inc(&self) -> f64 {
        2.0 * self.p.hypot(self.q).min(1.0).asin()
    }
    /// Longitude of the ascending node Omega, rad in [0, 2 pi).
    pub fn longa(&self) -> f64 {
        crate::elements::wrap_2pi(self.p.atan2(self.q))
    }
    /// Longitude of pericentre varpi, rad in [0, 2 pi).
    pub fn varpi(&self) -> f64 {
        crate::elements::wrap_2pi(self.h.atan2(self.k))
    }
}

/// An orbit history that can drive a spin axis.
pub trait OrbitHistory {
    /// Number of bodies (indices 0..n, innermost first).
    fn n_bodies(&self) -> usize;

    /// The orbit of `body` at `t_yr` (years from the start). Implementations backed by an
    /// integrator may advance it; requests should move mostly in one direction, going back
    /// at most to the time last passed to [`OrbitHistory::release_before`].
    fn sample(&mut self, body: usize, t_yr: f64) -> Result<OrbitSample>;

    /// Promise that no time before `t_yr` (in the direction of the run) will be requested
    /// again, so stored data older than it may be dropped. Default: no-op.
    fn release_before(&mut self, _t_yr: f64) {}
}

/// A borrowed history is a history (the run engine lends its recording integration to the
/// first spin).
impl<H: OrbitHistory + ?Sized> OrbitHistory for &mut H {
    fn n_bodies(&self) -> usize {
        (**self).n_bodies()
    }
    fn sample(&mut self, body: usize, t_yr: f64) -> Result<OrbitSample> {
        (**self).sample(body, t_yr)
    }
    fn release_before(&mut self, t_yr: f64) {
        (**self).release_before(t_yr)
    }
}
