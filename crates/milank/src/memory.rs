//! Fallible allocation of a run's output series.
//!
//! Rust aborts the process when an allocation fails, so a run under a memory limit (`ulimit
//! -v`, a Slurm `--mem`) whose rows do not fit would end with SIGABRT and no message. The
//! series a run fills are therefore reserved whole, at their known length, before they are
//! filled: a reservation that fails is an [`Error::Invalid`] naming the cadence, and a
//! reservation that succeeds never grows (no doubling, no copy).

use crate::error::{Error, Result};

/// `n_series` empty vectors, each with room for exactly `len` items, or an error saying how
/// much memory was asked for.
pub fn reserved_series<T>(n_series: usize, len: usize) -> Result<Vec<Vec<T>>> {
    let refuse = || {
        let bytes = n_series as f64 * len as f64 * std::mem::size_of::<T>() as f64;
        Error::Invalid {
            key: "run.output_years".into(),
            message: format!(
                "{n_series} series of {len} outputs need {:.2} GiB, which this process cannot \
                 allocate (a memory limit: ulimit -v, or a Slurm --mem): choose a longer \
                 cadence or a shorter span",
                bytes / 1024f64.powi(3)
            ),
        }
    };
    let mut out: Vec<Vec<T>> = Vec::new();
    out.try_reserve_exact(n_series).map_err(|_| refuse())?;
    for _ in 0..n_series {
        let mut v = Vec::new();
        v.try_reserve_exact(len).map_err(|_| refuse())?;
        out.push(v);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reserves_exactly_and_refuses_the_impossible() {
        let v: Vec<Vec<f64>> = reserved_series(3, 1000).unwrap();
        assert_eq!(v.len(), 3);
        assert!(v.iter().all(|s| s.is_empty() && s.capacity() == 1000));
        // 2^61 f64 = 16 EiB: more than any address space; an error, not an abort.
        let e = reserved_series::<f64>(2, 1 << 61).unwrap_err();
        assert!(e.to_string().contains("cannot allocate"), "{e}");
    }
}
