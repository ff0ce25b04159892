//! The continuous extension (dense output) of one accepted Runge-Kutta step.
//!
//! Two forms, one per integrator of [`crate::integrate`]:
//! - 4th order (Dormand-Prince 5(4), Shampine's extension as in the code DOPRI5 of Hairer,
//!   Nørsett & Wanner, *Solving ODEs I*, 2nd ed., Sect. II.6): with `th = (t - t0) / h`,
//!   `y(t) = r1 + th (r2 + (1-th) (r3 + th (r4 + (1-th) r5)))`;
//! - 7th order (Dormand-Prince 8(5,3), the code DOP853 of the same book, Sect. II.10; three
//!   extra stages per step): the same nesting continued to eight coefficient vectors,
//!   `... r5 + th (r6 + (1-th) (r7 + th r8))`.
//!
//! The coefficient vectors are built by the integrators; a segment only evaluates them.

/// The first four coefficients of one component, common to both forms: with `th = (t -
/// t0) / h`, `r1 + th (r2 + (1-th) (r3 + th r4))` is the cubic Hermite interpolant of the
/// step's ends `y`, `y_new` and slopes `f_old`, `f_new` (the `rcont1..4` of the codes DOPRI5
/// and DOP853, Hairer et al. Sect. II.6 and II.10).
/// A dense-output table of `rows` rows of `n` (row-major: row `j` is `rc[j n .. (j + 1) n]`)
/// with rows 0..4 the cubic Hermite coefficients of every component
/// ([`hermite_coefficients`]); the method fills the rest. The table is built in `storage`
/// (a released segment's, [`DenseSegment::into_storage`], or empty), so that a long run
/// does not allocate one per step.
pub(crate) fn hermite_table(
    rows: usize,
    y: &[f64],
    y_new: &[f64],
    h: f64,
    f_old: &[f64],
    f_new: &[f64],
    storage: Vec<f64>,
) -> Vec<f64> {
    let n = y.len();
    let mut rc = storage;
    rc.clear();
    rc.resize(rows * n, 0.0);
    for i in 0..n {
        for (j, c) in hermite_coefficients(y[i], y_new[i], h, f_old[i], f_new[i])
            .into_iter()
            .enumerate()
        {
            rc[j * n + i] = c;
        }
    }
    rc
}

#[inline(always)]
pub(crate) fn hermite_coefficients(y: f64, y_new: f64, h: f64, f_old: f64, f_new: f64) -> [f64; 4] {
    let ydiff = y_new - y;
    let bspl = h * f_old - ydiff;
    [y, ydiff, bspl, ydiff - h * f_new - bspl]
}

/// Which continuous extension a segment holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Form {
    /// Five coefficient vectors (DOPRI5).
    Order4,
    /// Eight coefficient vectors (DOP853).
    Order7,
}

/// The continuous extension over one accepted step `[t0, t0 + h]`.
#[derive(Debug, Clone)]
pub struct DenseSegment {
    /// Start of the step.
    pub t0: f64,
    /// Signed step size.
    pub h: f64,
    n: usize,
    form: Form,
    /// The coefficient vectors, each of length n, stored consecutively.
    rc: Vec<f64>,
}

impl DenseSegment {
    /// A 4th-order segment from its five coefficient vectors (`rc.len() == 5 n`).
    pub(crate) fn order4(t0: f64, h: f64, n: usize, rc: Vec<f64>) -> Self {
        debug_assert_eq!(rc.len(), 5 * n);
        DenseSegment {
            t0,
            h,
            n,
            form: Form::Order4,
            rc,
        }
    }

    /// A 7th-order segment from its eight coefficient vectors (`rc.len() == 8 n`).
    pub(crate) fn order7(t0: f64, h: f64, n: usize, rc: Vec<f64>) -> Self {
        debug_assert_eq!(rc.len(), 8 * n);
        DenseSegment {
            t0,
            h,
            n,
            form: Form::Order7,
            rc,
        }
    }

    /// The segment's coefficient storage, for the integrator to build a later segment in.
    pub(crate) fn into_storage(self) -> Vec<f64> {
        self.rc
    }

    /// Dimension of the state.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Order of the interpolant (4 or 7).
    pub fn order(&self) -> u32 {
        match self.form {
            Form::Order4 => 4,
            Form::Order7 => 7,
        }
    }

    /// End time of the segment.
    pub fn t1(&self) -> f64 {
        self.t0 + self.h
    }

    /// True when `t` lies in the closed segment (with a tiny relative slack).
    pub fn contains(&self, t: f64) -> bool {
        let th = (t - self.t0) / self.h;
        (-1e-12..=1.0 + 1e-12).contains(&th)
    }

    /// Evaluates the interpolant at `t` into `out` (length `dim`).
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        let n = self.n;
        let th = (t - self.t0) / self.h;
        let th1 = 1.0 - th;
        let r = &self.rc;
        match self.form {
            Form::Order4 => {
                for i in 0..n {
                    out[i] = r[i]
                        + th * (r[n + i]
                            + th1 * (r[2 * n + i] + th * (r[3 * n + i] + th1 * r[4 * n + i])));
                }
            }
            Form::Order7 => {
                for i in 0..n {
                    let inner = r[4 * n + i]
                        + th * (r[5 * n + i] + th1 * (r[6 * n + i] + th * r[7 * n + i]));
                    out[i] = r[i]
                        + th * (r[n + i]
                            + th1 * (r[2 * n + i] + th * (r[3 * n + i] + th1 * inner)));
                }
            }
        }
    }

    /// Evaluates a single component of the interpolant.
    pub fn eval_component(&self, t: f64, i: usize) -> f64 {
        let n = self.n;
        let th = (t - self.t0) / self.h;
        let th1 = 1.0 - th;
        let r = |j: usize| self.rc[j * n + i];
        match self.form {
            Form::Order4 => r(0) + th * (r(1) + th1 * (r(2) + th * (r(3) + th1 * r(4)))),
            Form::Order7 => {
                let inner = r(4) + th * (r(5) + th1 * (r(6) + th * r(7)));
                r(0) + th * (r(1) + th1 * (r(2) + th * (r(3) + th1 * inner)))
            }
        }
    }
}
