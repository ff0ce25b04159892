//! Cancelling a long computation from outside (Ctrl-C in a Python session): a process-wide
//! request flag that the integrators poll (every N-body averaging block, every spin step), so
//! a run stops within a fraction of a second with [`Error::Interrupted`] and no state of its
//! own left behind.

use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::{Error, Result};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Asks every running computation to stop.
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Clears a request (before starting new work).
pub fn clear() {
    REQUESTED.store(false, Ordering::SeqCst);
}

/// Whether a stop was requested.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// `Err(Error::Interrupted)` at time `t_yr` when a stop was requested.
pub fn check(t_yr: f64) -> Result<()> {
    if requested() {
        Err(Error::Interrupted { t_yr })
    } else {
        Ok(())
    }
}
