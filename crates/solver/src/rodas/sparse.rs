//! Rodas4's stage matrix in the system's sparsity pattern: `W = I/(γh) − J`
//! stored column-compressed over the Jacobian's entries and the diagonal, and
//! factorised by faer's sparse LU. The pattern is analysed once (a
//! fill-reducing ordering and the symbolic factorisation); each step only
//! refills the values and factorises them, so memory stays linear in the
//! entries for the graphs that bond graphs make (each state touches a few
//! others) instead of the `n²` of the dense matrices.

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::LuError;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};

use super::dense::perturbed_rhs;
use crate::system::all_finite;
use crate::{Error, Stats, System};

#[derive(Debug)]
pub(crate) struct SparseStage {
    n: usize,
    /// The Jacobian's values in the system's entry order.
    jac: Vec<f64>,
    /// The entries' rows, and where each one's value goes in `w`.
    rows: Vec<usize>,
    slot: Vec<usize>,
    /// The entries of each column (indices into `jac`), for finite differences.
    by_column: Vec<usize>,
    column_start: Vec<usize>,
    /// `W`'s column pointers, row indices and values (pattern: entries ∪ diagonal).
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    w: Vec<f64>,
    /// Where each diagonal entry sits in `w`.
    diagonal: Vec<usize>,
    symbolic: SymbolicLu<usize>,
    /// Whether the system gives the values (else finite differences).
    analytic: bool,
}

/// The LU factors of a sparse `W`.
pub(crate) type SparseFactors = Lu<usize, f64>;

impl SparseStage {
    /// The stage matrix over `entries` (`(row, column)`, any order, repeats
    /// allowed) of an `n`-state system.
    pub(crate) fn new(n: usize, entries: &[(usize, usize)]) -> Result<Self, Error> {
        if let Some(&(i, j)) = entries.iter().find(|&&(i, j)| i >= n || j >= n) {
            return Err(Error::DimensionMismatch {
                what: "Jacobian pattern entry",
                expected: n,
                found: i.max(j),
            });
        }
        // W's pattern, column by column with rows ascending, as faer wants it.
        let mut cells: Vec<(usize, usize)> = entries
            .iter()
            .map(|&(i, j)| (j, i))
            .chain((0..n).map(|i| (i, i)))
            .collect();
        cells.sort_unstable();
        cells.dedup();
        let mut col_ptr = vec![0; n + 1];
        for &(j, _) in &cells {
            col_ptr[j + 1] += 1;
        }
        for j in 0..n {
            col_ptr[j + 1] += col_ptr[j];
        }
        let row_idx: Vec<usize> = cells.iter().map(|&(_, i)| i).collect();
        let find = |i: usize, j: usize| {
            let start = col_ptr[j];
            start
                + row_idx[start..col_ptr[j + 1]]
                    .binary_search(&i)
                    .expect("every entry and the diagonal are in the pattern")
        };
        let slot = entries.iter().map(|&(i, j)| find(i, j)).collect();
        let diagonal = (0..n).map(|i| find(i, i)).collect();
        let mut by_column: Vec<usize> = (0..entries.len()).collect();
        by_column.sort_by_key(|&k| entries[k].1);
        let mut column_start = vec![0; n + 1];
        for &(_, j) in entries {
            column_start[j + 1] += 1;
        }
        for j in 0..n {
            column_start[j + 1] += column_start[j];
        }
        let pattern = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
        let symbolic =
            SymbolicLu::try_new(pattern).map_err(|_| Error::OutOfMemory { states: n })?;
        Ok(Self {
            n,
            jac: vec![0.0; entries.len()],
            rows: entries.iter().map(|&(i, _)| i).collect(),
            slot,
            by_column,
            column_start,
            w: vec![0.0; row_idx.len()],
            col_ptr,
            row_idx,
            diagonal,
            symbolic,
            analytic: true,
        })
    }

    /// `J` at `(t, x)`, where `f(t, x) = f0`; `u` and `fu` are scratch.
    /// Returns whether every entry is finite.
    pub(crate) fn refresh<S: System + ?Sized>(
        &mut self,
        sys: &S,
        stats: &mut Stats,
        t: f64,
        x: &[f64],
        [f0, u, fu]: [&mut [f64]; 3],
    ) -> bool {
        self.analytic = self.analytic && sys.sparse_jacobian(t, x, &mut self.jac);
        if !self.analytic {
            u.copy_from_slice(x);
            for j in 0..self.n {
                let column = &self.by_column[self.column_start[j]..self.column_start[j + 1]];
                if column.is_empty() {
                    continue;
                }
                let delta = perturbed_rhs(sys, stats, t, u, j, fu);
                for &k in column {
                    let i = self.rows[k];
                    self.jac[k] = (fu[i] - f0[i]) / delta;
                }
            }
        }
        all_finite(&self.jac)
    }

    /// The factors of `W = I·diag − J`, or `None` when `W` is singular.
    ///
    /// # Errors
    /// [`Error::OutOfMemory`] when the factors do not fit.
    pub(crate) fn factor(&mut self, diag: f64) -> Result<Option<SparseFactors>, Error> {
        self.w.fill(0.0);
        // Repeated entries of the pattern add up, as their values do in J.
        for (&slot, &v) in self.slot.iter().zip(&self.jac) {
            self.w[slot] -= v;
        }
        for &slot in &self.diagonal {
            self.w[slot] += diag;
        }
        let n = self.n;
        let pattern =
            SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.row_idx);
        match Lu::try_new_with_symbolic(
            self.symbolic.clone(),
            SparseColMatRef::new(pattern, &self.w),
        ) {
            Ok(lu) => Ok(Some(lu)),
            Err(LuError::SymbolicSingular { .. }) => Ok(None),
            Err(LuError::Generic(_)) => Err(Error::OutOfMemory { states: n }),
        }
    }
}

/// Solves `W·y = b` in place.
pub(crate) fn solve(lu: &SparseFactors, b: &mut [f64]) {
    let n = b.len();
    lu.solve_in_place(faer::MatMut::from_column_major_slice_mut(b, n, 1));
}
