//! Orbit models.
//!
//! - [`laplace`]: Laplace coefficients b_s^(j)(alpha) and their derivatives.
//! - [`disturbing`]: the 4th-order secular disturbing function R_D (seed paper Appendix,
//!   terms D0.1-D0.16; f1..f26 of Murray & Dermott 1999 Table B.3) and its gradient.
//! - [`ll2`]: the 2nd-order Laplace-Lagrange eigen-solution, explicit in time.
//! - [`rd4`]: Lagrange's equations (seed paper Eqs. 5-8) with R_D, GR (Eqs. 9-11),
//!   integrated by the adaptive DOP853 pair (Hairer, Norsett & Wanner) with dense output.
//! - [`rd4_tidal`]: RD4 with the equilibrium tides of every tidal planet and of the star
//!   (EqTide's da/dt, de/dt, spins and locking), the semi-major axes evolving.
//! - [`history`]: the [`history::OrbitHistory`] trait that drives the spin solver.

pub mod disturbing;
pub mod history;
pub mod laplace;
pub mod ll2;
pub mod rd4;
mod rd4_bodies;
pub mod rd4_tidal;
pub mod sampled;

pub use history::{OrbitHistory, OrbitSample};
