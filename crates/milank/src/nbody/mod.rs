//! # N-body: a Wisdom-Holman symplectic integrator (WHFast class) with GR
//!
//! An independent check of the secular orbit models: the full Newtonian N-body problem
//! (plus the star's GR potential), integrated by the Wisdom-Holman map, whose orbits drive the
//! same obliquity solver as the secular models.
//!
//! - [`coords`]: Jacobi and democratic heliocentric coordinates, exact conversions;
//! - [`kepler`]: the exact Kepler drift (universal variables, staged solver);
//! - [`whfast`]: [`Simulation`], the one interface to the maps: lazy synchronisation,
//!   close-encounter and unbound detection, outputs; [`NbodyMap`], [`WhOptions`];
//! - [`maps`]: the four Wisdom-Holman maps, one type and one file each behind one trait
//!   ([`maps::jacobi`], [`maps::jacobi_lanes`] (the default), [`maps::democratic`],
//!   [`maps::democratic_lanes`]), and the symplectic correctors (orders 3-17,
//!   [`maps::corrector`]);
//! - [`lanes`]: kernels: the Kepler drifts and pair forces eight planets at a time (SIMD
//!   lanes);
//! - [`jacobi_lanes`]: kernels: the Jacobi kick's star, GR and Jacobi terms on the same
//!   lanes;
//! - [`gr`]: the GR potential (Nobili & Roxburgh 1986, REBOUNDx `gr_potential`);
//! - [`tides`]: constant-time-lag tides between the star and its planets (Hut 1981,
//!   REBOUNDx `tides_constant_time_lag`), [`CtlTide`], on the scalar maps;
//! - [`ensemble`]: many independent systems in parallel (sweeps, chaos ensembles);
//! - [`diagnostics`]: energy, angular momentum, Hill radii, trends;
//! - [`history`]: the run filtered into mean orbits, an [`crate::orbit::OrbitHistory`].
//!
//! Units: au, Msun, Julian years, radians; index 0 is the star.
//!
//! ```
//! use milank::nbody::{Simulation, WhOptions, ElementFrame};
//! use milank::elements::Elements;
//! let el = |a: f64| Elements { a_au: a, e: 0.05, inc: 0.01, longa: 0.3, varpi: 1.0, mean_anomaly: 0.0 };
//! let planets = [(3e-6, el(1.0)), (1e-3, el(5.2))];
//! let mut sim = Simulation::from_elements(1.0, &planets, ElementFrame::Jacobi, WhOptions::new(0.05)).unwrap();
//! let e0 = sim.energy();
//! sim.integrate_to(100.0).unwrap();
//! assert!(((sim.energy() - e0) / e0).abs() < 1e-9);
//! ```

pub mod coords;
pub mod diagnostics;
pub mod ensemble;
pub mod gr;
pub mod history;
pub mod jacobi_lanes;
pub mod kepler;
pub mod lanes;
pub mod maps;
pub mod tides;
pub mod whfast;

pub use coords::Coordinates;
pub use history::{default_block_yr, NBodyHistory, NBodyRunInfo};
pub use kepler::{kepler_drift, KeplerStatus};
pub use tides::CtlTide;
pub use whfast::{Corrector, ElementFrame, NbodyMap, Simulation, State, WhOptions};
