//! Ensembles: many independent N-body systems integrated in one process, in parallel
//! across cores.
//!
//! # When to use it
//! Points of a parameter sweep, or a chaos ensemble: copies of one system whose initial
//! conditions differ by tiny offsets, integrated side by side to measure how fast they part
//! (Laskar 2004, A&A 428, 261, ran such an ensemble for Mars's orbit and obliquity). The
//! measure of throughput is systems x steps per core-second.
//!
//! # Method
//! Each system is a [`Simulation`] integrated by [`Simulation::integrate_to`], exactly as
//! alone: the systems share nothing (each has its own state, scratch and lanes), and each
//! step is a fixed sequence of floating-point operations, so a system's result does not
//! depend on the thread that ran it nor on the others: the ensemble is bit-for-bit the
//! one-by-one runs (tests/nbody_ensemble.rs). The systems are spread over rayon's thread
//! pool (one system per task; run inside `rayon::ThreadPool::install` to choose the
//! number of threads). Results come back in the order of the input.

use rayon::prelude::*;

use crate::error::Result;

use super::whfast::Simulation;

/// Integrates every simulation of `sims` to `t_yr` (as [`Simulation::integrate_to`]), in
/// parallel; returns each simulation with its outcome, in input order. A system that stops
/// (encounter, unbound orbit) keeps its state at the stop and its error; the others go on.
pub fn integrate_all(sims: Vec<Simulation>, t_yr: f64) -> Vec<(Simulation, Result<()>)> {
    sims.into_par_iter()
        .map(|mut s| {
            let r = s.integrate_to(t_yr);
            (s, r)
        })
        .collect()
}

/// Runs `f` on every item of `items` in parallel (one task per item) and returns the results
/// in input order: for whole runs per system (e.g. an N-body history and its spin solve per
/// sweep point), with the same bit-for-bit guarantee as [`integrate_all`] when `f` is
/// deterministic and shares no mutable state.
pub fn map_systems<T, R, F>(items: Vec<T>, f: F) -> Vec<R>
where
    T: Send,
    R: Send,
    F: Fn(T) -> R + Sync + Send,
{
    items.into_par_iter().map(f).collect()
}
