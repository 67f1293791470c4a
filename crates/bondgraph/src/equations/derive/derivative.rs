//! Derivative causality: the time derivative of a storage element's state
//! (with the ẋ symbols it brings), and their elimination once every state
//! derivative is known.

use rustc_hash::FxHashMap as HashMap;

use super::Deriver;
use crate::error::{Error, Result};
use crate::model::ElementId;
use symbolic::linsolve::{self, MAX_SYMBOLIC};
use symbolic::{Arena, ExprId};

impl Deriver<'_> {
    pub(super) fn nonlinear_derivative(&self, id: ElementId) -> Error {
        Error::NonlinearDerivative {
            element: self.model.element(id).name.clone(),
        }
    }

    /// d/dt of an expression of states, inputs and `t`: Σ ∂e/∂xⱼ·ẋⱼ + ∂e/∂t +
    /// Σ ∂e/∂u·u̇, with ẋⱼ as symbols to be solved for later.
    pub(super) fn time_derivative(&mut self, e: ExprId, element: ElementId) -> Result<ExprId> {
        if self.state_derivative.is_empty() {
            let syms: Vec<ExprId> = self
                .states
                .iter()
                .map(|s| format!("d_{}", s.name))
                .collect::<Vec<_>>()
                .iter()
                .map(|n| self.arena.placeholder(n))
                .collect();
            self.state_derivative = syms;
        }
        let mut terms = Vec::new();
        let free = self.arena.free_symbols(e);
        for j in 0..self.states.len() {
            let x = self.states[j].symbol;
            if free.binary_search(&x).is_ok() {
                let d = self.arena.diff(e, x)?;
                terms.push(self.arena.mul(d, self.state_derivative[j]));
            }
        }
        let t = self.arena.time();
        terms.push(self.arena.diff(e, t)?);
        for k in 0..self.inputs.len() {
            let u = self.inputs[k].symbol;
            if free.binary_search(&u).is_err() {
                continue;
            }
            let Some(value) = self.inputs[k].value else {
                return Err(Error::NoInputDerivative {
                    input: self.inputs[k].name.clone(),
                    element: self.model.element(element).name.clone(),
                });
            };
            let du = self.arena.diff(value, t)?;
            let d = self.arena.diff(e, u)?;
            terms.push(self.arena.mul(d, du));
        }
        if let Some(z) = self
            .algebraic
            .iter()
            .find(|z| free.binary_search(&z.unknown).is_ok())
        {
            return Err(Error::NonlinearDerivative {
                element: format!("{} (through {})", self.model.element(element).name, z.name),
            });
        }
        Ok(self.arena.sum(&terms))
    }

    /// `ẋ = F(x, ẋ)` is linear in the ẋ symbols: `(1 − ∂F/∂ẋ)·ẋ = F(x, 0)`.
    /// Solved symbolically when the coupled block is small (then the map from
    /// each ẋ symbol to its solution is returned); otherwise `E` is returned.
    #[allow(clippy::type_complexity)]
    pub(super) fn eliminate_state_derivatives(
        &mut self,
        rhs: &mut [ExprId],
    ) -> Result<(
        Option<Vec<(usize, usize, ExprId)>>,
        Option<HashMap<ExprId, ExprId>>,
    )> {
        let dx = self.state_derivative.clone();
        if dx.is_empty() {
            return Ok((None, None));
        }
        let n = rhs.len();
        let zero = self.arena.num(0.0);
        let at_zero: HashMap<ExprId, ExprId> = dx.iter().map(|&d| (d, zero)).collect();
        // Coupled block: rows with ẋ terms and the states they name.
        let dx_index: HashMap<ExprId, usize> =
            dx.iter().enumerate().map(|(j, &d)| (d, j)).collect();
        let mut block: Vec<usize> = Vec::new();
        let mut coupling: HashMap<(usize, usize), ExprId> = HashMap::default();
        for (i, &f) in rhs.iter().enumerate() {
            let free = self.arena.free_symbols(f);
            for j in free.iter().filter_map(|s| dx_index.get(s).copied()) {
                let c = self.arena.diff(f, dx[j])?;
                coupling.insert((i, j), c);
                block.extend([i, j]);
            }
        }
        block.sort_unstable();
        block.dedup();
        for r in rhs.iter_mut() {
            *r = self.arena.substitute(*r, &at_zero);
        }
        // E = 1 − ∂F/∂ẋ, entry by entry.
        let one = self.arena.num(1.0);
        let entry = |arena: &mut Arena, i: usize, j: usize| {
            let diagonal = if i == j { one } else { zero };
            match coupling.get(&(i, j)) {
                Some(&c) => arena.sub(diagonal, c),
                None => diagonal,
            }
        };
        if block.len() <= MAX_SYMBOLIC {
            let a: Vec<Vec<ExprId>> = block
                .iter()
                .map(|&i| {
                    block
                        .iter()
                        .map(|&j| entry(&mut self.arena, i, j))
                        .collect()
                })
                .collect();
            let b: Vec<ExprId> = block.iter().map(|&i| rhs[i]).collect();
            if let Some(x) = linsolve::solve(&mut self.arena, a, b) {
                for (k, &i) in block.iter().enumerate() {
                    rhs[i] = x[k];
                }
                let solved = dx.iter().copied().zip(rhs.iter().copied()).collect();
                return Ok((None, Some(solved)));
            }
        }
        let mut positions: Vec<(usize, usize)> = (0..n)
            .map(|i| (i, i))
            .chain(coupling.keys().copied())
            .collect();
        positions.sort_unstable();
        positions.dedup();
        let entries = positions
            .into_iter()
            .map(|(i, j)| (i, j, entry(&mut self.arena, i, j)))
            .collect();
        Ok((Some(entries), None))
    }
}
