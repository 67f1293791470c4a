//! [`ModelSystem`]: compiled equations as a [`solver::System`], with the
//! symbolic Jacobian (dense, or as its pattern and values for the sparse
//! stiff solver) and time derivative and, for derivative causality left implicit, the mass
//! matrix `E(x)`.

use std::cell::RefCell;

use nalgebra::DMatrix;
use solver::{Mass, System};

use crate::equations::Compiled;
use crate::error::{Error, Result};

/// A bond graph's equations as a system for the integrators.
#[derive(Debug)]
pub struct ModelSystem {
    compiled: RefCell<Compiled>,
    /// Dense row-major n × n buffer for the Jacobian and the mass matrix,
    /// allocated when a stiff method first asks: explicit methods never need
    /// it, and for a large model it would be most of the memory.
    scratch: RefCell<Vec<f64>>,
    n: usize,
    /// The first evaluation error, kept because the solver's interface only sees
    /// the non-finite values it is turned into.
    failure: RefCell<Option<Error>>,
}

impl ModelSystem {
    /// The system of compiled equations ([`crate::equations::Equations::compile`]).
    /// Stiff methods use the symbolic Jacobian when it was compiled, else
    /// finite differences.
    pub fn new(compiled: Compiled) -> ModelSystem {
        ModelSystem {
            n: compiled.dim(),
            compiled: RefCell::new(compiled),
            scratch: RefCell::new(Vec::new()),
            failure: RefCell::new(None),
        }
    }

    /// The first evaluation error met, if any (Newton failing on an algebraic
    /// loop); the solver reports it as a non-finite state at that time.
    pub fn take_failure(&self) -> Option<Error> {
        self.failure.borrow_mut().take()
    }

    /// The compiled equations.
    pub fn compiled(&self) -> std::cell::RefMut<'_, Compiled> {
        self.compiled.borrow_mut()
    }

    fn record(&self, result: Result<()>, out: &mut [f64]) {
        if let Err(e) = result {
            self.failure.borrow_mut().get_or_insert(e);
            out.fill(f64::NAN);
        }
    }

    /// The dense buffer, sized n × n on first use.
    fn dense_scratch(&self) -> std::cell::RefMut<'_, Vec<f64>> {
        let mut scratch = self.scratch.borrow_mut();
        scratch.resize(self.n * self.n, 0.0);
        scratch
    }

    /// Scatters a dense row-major buffer into a matrix.
    fn fill(&self, target: &mut DMatrix<f64>) {
        let scratch = self.scratch.borrow();
        let n = target.nrows();
        for i in 0..n {
            for j in 0..n {
                target[(i, j)] = scratch[i * n + j];
            }
        }
    }
}

impl System for ModelSystem {
    fn dim(&self) -> usize {
        self.compiled.borrow().dim()
    }

    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        let result = self.compiled.borrow_mut().rhs(t, x, dx);
        self.record(result, dx);
    }

    fn in_halves(&self, half: &(dyn Fn(usize) + Sync)) {
        self.compiled.borrow().halves().run(half);
    }

    fn jacobian(&self, t: f64, x: &[f64], jac: &mut DMatrix<f64>) -> bool {
        let result = self
            .compiled
            .borrow_mut()
            .jacobian(t, x, &mut self.dense_scratch());
        match result {
            Ok(true) => {
                self.fill(jac);
                true
            }
            Ok(false) => false,
            Err(e) => {
                self.failure.borrow_mut().get_or_insert(e);
                jac.fill(f64::NAN);
                true
            }
        }
    }

    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        self.compiled.borrow().jacobian_pattern().map(<[_]>::to_vec)
    }

    fn sparse_jacobian(&self, t: f64, x: &[f64], values: &mut [f64]) -> bool {
        match self.compiled.borrow_mut().sparse_jacobian(t, x, values) {
            Ok(available) => available,
            Err(e) => {
                self.failure.borrow_mut().get_or_insert(e);
                values.fill(f64::NAN);
                true
            }
        }
    }

    fn time_derivative(&self, t: f64, x: &[f64], dfdt: &mut [f64]) -> bool {
        match self.compiled.borrow_mut().time_derivative(t, x, dfdt) {
            Ok(available) => available,
            Err(e) => {
                self.failure.borrow_mut().get_or_insert(e);
                dfdt.fill(f64::NAN);
                true
            }
        }
    }

    fn mass(&self) -> Mass {
        let c = self.compiled.borrow();
        match (c.has_mass_matrix(), c.mass_is_constant()) {
            (false, _) => Mass::Identity,
            (true, true) => Mass::Constant,
            (true, false) => Mass::StateDependent,
        }
    }

    fn mass_matrix(&self, t: f64, x: &[f64], m: &mut DMatrix<f64>) {
        let result = self
            .compiled
            .borrow_mut()
            .mass_matrix(t, x, &mut self.dense_scratch());
        match result {
            Ok(()) => self.fill(m),
            Err(e) => {
                self.failure.borrow_mut().get_or_insert(e);
                m.fill(f64::NAN);
            }
        }
    }
}
