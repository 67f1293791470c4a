//! Stored energy and power, so that every derived model can be checked against its
//! own power balance dH/dt = P_sources − P_dissipated.

use std::collections::HashMap;

use super::Equations;
use crate::error::Result;
use crate::expr::ExprId;

/// Energy bookkeeping of a model, as expressions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// Stored energy H of every storage element (those in derivative causality
    /// too, through the states they depend on); `None` when some storage law is
    /// nonlinear (its energy would need the integral of the law).
    pub stored: Option<ExprId>,
    /// Power delivered by the sources, Σ e·f over their bonds.
    pub sources: ExprId,
    /// Power taken by the resistors, Σ e·f over their bonds.
    pub dissipated: ExprId,
}

impl Equations {
    /// dH/dt along the solutions, Σ ∂H/∂xᵢ·ẋᵢ + ∂H/∂t (inputs replaced by their
    /// expressions of `t` where the model gives them). `None` when the stored
    /// energy is unknown or the equations are not explicit.
    ///
    /// # Errors
    /// When an expression cannot be differentiated (an external function without
    /// its partials).
    pub fn energy_rate(&mut self) -> Result<Option<ExprId>> {
        let Some(h) = self.energy.stored else {
            return Ok(None);
        };
        if !self.is_explicit() {
            return Ok(None);
        }
        let inputs: HashMap<ExprId, ExprId> = self
            .inputs
            .iter()
            .filter_map(|u| u.value.map(|v| (u.symbol, v)))
            .collect();
        let h = self.arena.substitute(h, &inputs);
        let t = self.arena.time();
        let mut terms = vec![self.arena.diff(h, t)?];
        for i in 0..self.states.len() {
            let dh = self.arena.diff(h, self.states[i].symbol)?;
            let rate = self.arena.substitute(self.rhs[i], &inputs);
            terms.push(self.arena.mul(dh, rate));
        }
        Ok(Some(self.arena.sum(&terms)))
    }
}
