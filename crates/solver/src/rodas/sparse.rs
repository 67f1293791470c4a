//! Rodas4's stage matrix in the system's sparsity pattern: `W = I/(γh) − J`
//! stored column-compressed over the Jacobian's entries and the diagonal, and
//! factorised by faer's left-looking sparse LU with partial pivoting. The
//! column order is chosen once; each step only refills the values and
//! factorises them into the same buffers, so memory stays linear in the
//! entries for the graphs that bond graphs make (each state touches a few
//! others) instead of the `n²` of the dense matrices.
//!
//! The order is faer's COLAMD, except that states no other state depends on
//! (their column holds only the diagonal: integrals such as the energy
//! balance's works) come first. Such a column can only pivot on its own
//! diagonal, so its row, however dense, goes into `U` untouched and is never
//! a pivot candidate later. COLAMD alone sets those columns last, behind the
//! dense rows it ignores, where partial pivoting may pick a dense row and fill
//! the factors completely.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::perm::PermRef;
use faer::sparse::linalg::lu::simplicial::{self, SimplicialLu};
use faer::sparse::linalg::{LuError, colamd};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par};

use super::dense::perturbed_rhs;
use crate::system::all_finite;
use crate::{Error, Stats, System};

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
    /// The column order (forward, inverse) and the row pivots of the last
    /// factorisation (forward, inverse).
    columns: [Vec<usize>; 2],
    pivots: [Vec<usize>; 2],
    lu: SimplicialLu<usize, f64>,
    /// The entries of `L` and `U` after the last complete factorisation.
    lu_entries: usize,
    /// Scratch of the factorisation and of the solves.
    scratch: MemBuffer,
    /// Whether the system gives the values (else finite differences).
    analytic: bool,
}

impl std::fmt::Debug for SparseStage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SparseStage")
            .field("n", &self.n)
            .field("entries", &self.w.len())
            .field("analytic", &self.analytic)
            .finish_non_exhaustive()
    }
}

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
        let out_of_memory = |_| Error::OutOfMemory { states: n };
        let pattern = SymbolicSparseColMatRef::new_checked(n, n, &col_ptr, None, &row_idx);
        let columns = column_order(pattern)?;
        let scratch = MemBuffer::try_new(
            simplicial::factorize_simplicial_numeric_lu_scratch::<usize, f64>(n, n).or(
                simplicial::solve_in_place_scratch::<usize, f64>(n, 1, Par::Seq),
            ),
        )
        .map_err(out_of_memory)?;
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
            columns,
            pivots: [vec![0; n], vec![0; n]],
            lu: SimplicialLu::new(),
            lu_entries: 0,
            scratch,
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

    /// Factorises `W = I·diag − J`; `false` when it is singular.
    ///
    /// # Errors
    /// [`Error::OutOfMemory`] when the factors do not fit.
    pub(crate) fn factor(&mut self, diag: f64) -> Result<bool, Error> {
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
        let [forward, inverse] = &self.columns;
        let [pivots, pivots_inverse] = &mut self.pivots;
        match simplicial::factorize_simplicial_numeric_lu(
            pivots,
            pivots_inverse,
            &mut self.lu,
            SparseColMatRef::new(pattern, &self.w),
            PermRef::new_checked(forward, inverse, n),
            MemStack::new(&mut self.scratch),
        ) {
            Ok(()) => {
                let (l, u) = (self.lu.l_factor_unsorted(), self.lu.u_factor_unsorted());
                self.lu_entries = l.compute_nnz() + u.compute_nnz();
                // faer takes a zero pivot when the column has nothing better.
                Ok(self.pivots_are_nonzero())
            }
            Err(LuError::SymbolicSingular { .. }) => Ok(false),
            Err(LuError::Generic(_)) => Err(Error::OutOfMemory { states: n }),
        }
    }

    /// The entries of the last complete factorisation's `L` and `U`.
    pub(crate) fn factor_entries(&self) -> usize {
        self.lu_entries
    }

    /// Whether every pivot (the last entry of each column of `U`) is non-zero.
    fn pivots_are_nonzero(&self) -> bool {
        let u = self.lu.u_factor_unsorted();
        (0..self.n).all(|j| u.val_of_col(j).last().is_some_and(|&p| p != 0.0))
    }

    /// Solves `W·y = b` in place with the last factorisation.
    pub(crate) fn solve(&mut self, b: &mut [f64]) {
        let n = self.n;
        let [forward, inverse] = &self.columns;
        let [pivots, pivots_inverse] = &self.pivots;
        self.lu.solve_in_place_with_conj(
            PermRef::new_checked(pivots, pivots_inverse, n),
            PermRef::new_checked(forward, inverse, n),
            Conj::No,
            MatMut::from_column_major_slice_mut(b, n, 1),
            Par::Seq,
            MemStack::new(&mut self.scratch),
        );
    }
}

/// The column order of `W` (forward and inverse): the columns that hold only
/// their diagonal first, then the others in COLAMD's fill-reducing order.
fn column_order(pattern: SymbolicSparseColMatRef<'_, usize>) -> Result<[Vec<usize>; 2], Error> {
    let n = pattern.ncols();
    let out_of_memory = Error::OutOfMemory { states: n };
    let mut colamd_order = vec![0; n];
    let mut colamd_inverse = vec![0; n];
    let mut scratch =
        MemBuffer::try_new(colamd::order_scratch::<usize>(n, n, pattern.compute_nnz()))
            .map_err(|_| out_of_memory.clone())?;
    colamd::order(
        &mut colamd_order,
        &mut colamd_inverse,
        pattern,
        colamd::Control::default(),
        MemStack::new(&mut scratch),
    )
    .map_err(|_| out_of_memory)?;
    let diagonal_only = |j: usize| pattern.row_idx_of_col_raw(j) == [j];
    let (mut forward, rest): (Vec<usize>, Vec<usize>) =
        colamd_order.into_iter().partition(|&j| diagonal_only(j));
    forward.extend(rest);
    let mut inverse = vec![0; n];
    for (k, &j) in forward.iter().enumerate() {
        inverse[j] = k;
    }
    Ok([forward, inverse])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stage matrix of `J` given by its entries and values.
    fn stage(n: usize, entries: &[((usize, usize), f64)]) -> SparseStage {
        let pattern: Vec<(usize, usize)> = entries.iter().map(|&(e, _)| e).collect();
        let mut s = SparseStage::new(n, &pattern).expect("a valid pattern");
        s.jac = entries.iter().map(|&(_, v)| v).collect();
        s
    }

    #[test]
    fn solves_need_row_exchanges_and_match_the_matrix() {
        // W = I − J = [[1, 4, 0], [3, 1, −2], [0, 0, 0.5]]: the first column
        // pivots on row 1, and a repeated entry adds up (J₁₂ = 1 + 1).
        let mut s = stage(
            3,
            &[
                ((0, 1), -4.0),
                ((1, 0), -3.0),
                ((1, 2), 1.0),
                ((1, 2), 1.0),
                ((2, 2), 0.5),
            ],
        );
        assert!(s.factor(1.0).expect("fits"));
        let w = [[1.0, 4.0, 0.0], [3.0, 1.0, -2.0], [0.0, 0.0, 0.5]];
        let b = [1.0, -2.0, 3.0];
        let mut y = b;
        s.solve(&mut y);
        for (row, bi) in w.iter().zip(b) {
            let wy: f64 = row.iter().zip(&y).map(|(a, y)| a * y).sum();
            assert!((wy - bi).abs() < 1e-14, "{wy} against {bi}");
        }
    }

    #[test]
    fn a_zero_pivot_is_singular() {
        // W = diag(2, 2) − diag(1, 2) has a zero in its second pivot.
        let mut s = stage(2, &[((0, 0), 1.0), ((1, 1), 2.0)]);
        assert!(!s.factor(2.0).expect("fits"));
        assert!(s.factor(3.0).expect("fits"));
    }
}
