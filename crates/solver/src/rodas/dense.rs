//! Rodas4's stage matrix kept dense: the Jacobian as an `n × n` matrix
//! (analytic or by forward differences), the mass matrix beside it, and
//! nalgebra's LU with partial pivoting.

use nalgebra::{DMatrix, DVectorView, DVectorViewMut, Dyn, linalg::LU};

use crate::system::{Mass, all_finite, eval_rhs};
use crate::{Stats, System};

#[derive(Debug)]
pub(crate) struct DenseStage {
    jac: DMatrix<f64>,
    /// `None` for the identity; evaluated once if constant.
    mass: Option<DMatrix<f64>>,
    /// The factors of the last `W`.
    lu: Option<LU<f64, Dyn, Dyn>>,
}

impl DenseStage {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            jac: DMatrix::zeros(n, n),
            mass: None,
            lu: None,
        }
    }

    /// `J` and `M` at `(t, x)`, where `f(t, x) = f0`; `u` and `fu` are scratch.
    /// Returns whether every entry is finite.
    pub(crate) fn refresh<S: System + ?Sized>(
        &mut self,
        sys: &S,
        stats: &mut Stats,
        t: f64,
        x: &[f64],
        [f0, u, fu]: [&mut [f64]; 3],
    ) -> bool {
        let n = x.len();
        self.jac.fill(0.0);
        if !sys.jacobian(t, x, &mut self.jac) {
            u.copy_from_slice(x);
            for j in 0..n {
                let delta = perturbed_rhs(sys, stats, t, u, j, fu);
                for (i, (fu, f0)) in fu.iter().zip(f0.iter()).enumerate() {
                    self.jac[(i, j)] = (fu - f0) / delta;
                }
            }
        }
        let kind = sys.mass();
        if kind == Mass::StateDependent || (kind == Mass::Constant && self.mass.is_none()) {
            let m = self.mass.get_or_insert_with(|| DMatrix::zeros(n, n));
            m.fill(0.0);
            sys.mass_matrix(t, x, m);
        }
        all_finite(self.jac.as_slice())
            && self.mass.as_ref().is_none_or(|m| all_finite(m.as_slice()))
    }

    /// Factorises `W = M·diag − J`; `false` when it is singular.
    pub(crate) fn factor(&mut self, diag: f64) -> bool {
        let mut w = -&self.jac;
        match &self.mass {
            None => (0..w.nrows()).for_each(|i| w[(i, i)] += diag),
            Some(m) => w += m * diag,
        }
        let lu = LU::new(w);
        let invertible = lu.is_invertible();
        self.lu = Some(lu);
        invertible
    }

    /// The entries of the factors: `n²`, `L` and `U` sharing one matrix.
    pub(crate) fn factor_entries(&self) -> usize {
        self.jac.len()
    }

    /// Solves `W·y = b` in place with the last factorisation.
    pub(crate) fn solve(&self, b: &mut [f64]) {
        let n = b.len();
        let lu = self
            .lu
            .as_ref()
            .expect("Rodas4 factorises before it solves");
        lu.solve_mut(&mut DVectorViewMut::from_slice(b, n));
    }

    /// `out = M·v` (a copy of `v` for the identity).
    pub(crate) fn apply_mass(&self, v: &[f64], out: &mut [f64]) {
        match &self.mass {
            None => out.copy_from_slice(v),
            Some(m) => {
                let n = v.len();
                DVectorViewMut::from_slice(out, n).gemv(
                    1.0,
                    m,
                    &DVectorView::from_slice(v, n),
                    0.0,
                );
            }
        }
    }
}

/// Hairer's forward-difference increment `sqrt(eps · max(1e-5, |x_j|))`.
pub(crate) fn increment(xj: f64) -> f64 {
    (f64::EPSILON * xj.abs().max(1e-5)).sqrt()
}

/// `fu = f(t, u)` with state `j` of `u` moved by its [`increment`] (and put
/// back after); returns the increment. One column of a forward-difference
/// Jacobian is `(fu − f0) / increment`.
pub(crate) fn perturbed_rhs<S: System + ?Sized>(
    sys: &S,
    stats: &mut Stats,
    t: f64,
    u: &mut [f64],
    j: usize,
    fu: &mut [f64],
) -> f64 {
    let uj = u[j];
    let delta = increment(uj);
    u[j] = uj + delta;
    eval_rhs(sys, stats, t, u, fu);
    u[j] = uj;
    delta
}
