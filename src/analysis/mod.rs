//! Analysis tools for orbit and spin histories.
//!
//! - [`cassini`]: Cassini states of a spin axis forced by one inclination mode (seed paper
//!   Section 2.3): exact roots, Ward & Hamilton (2004) approximations, merging of states 1 and 4.
//! - [`spectrum`]: Hann-window periodograms and frequency analysis (NAFF) of complex series.
//! - [`libration`]: libration or circulation of an angle such as `psi + Omega`.

pub mod cassini;
pub mod compare;
pub mod libration;
pub mod obliquity_map;
pub mod spectrum;
