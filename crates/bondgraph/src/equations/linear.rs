//! Jacobians, linear state-space matrices and linearisation.

use std::collections::HashMap;

use nalgebra::DMatrix;

use super::Equations;
use crate::error::{Error, Result};
use symbolic::ExprId;

/// `ẋ = A·x + B·u`, `y = C·x + D·u` with numbers (parameter values substituted).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel {
    /// ∂f/∂x.
    pub a: DMatrix<f64>,
    /// ∂f/∂u.
    pub b: DMatrix<f64>,
    /// ∂y/∂x.
    pub c: DMatrix<f64>,
    /// ∂y/∂u.
    pub d: DMatrix<f64>,
}

impl Equations {
    /// The state and input symbols, in order.
    fn state_and_input_symbols(&self) -> (Vec<ExprId>, Vec<ExprId>) {
        (
            self.states.iter().map(|s| s.symbol).collect(),
            self.inputs.iter().map(|u| u.symbol).collect(),
        )
    }

    /// A, B, C, D when the model is linear and explicit: every Jacobian entry is a
    /// constant once the parameters have their values, and f(0, 0, t) = 0.
    /// `None` otherwise (nonlinear, affine, time-varying or implicit).
    ///
    /// # Errors
    /// When an expression cannot be differentiated.
    pub fn linear_model(&mut self) -> Result<Option<LinearModel>> {
        if !self.is_explicit() {
            return Ok(None);
        }
        let params = self.parameter_values();
        let (xs, us) = self.state_and_input_symbols();
        let zero = self.arena.num(0.0);
        let origin: HashMap<ExprId, ExprId> = xs.iter().chain(&us).map(|&s| (s, zero)).collect();
        let outputs: Vec<ExprId> = self.outputs.iter().map(|o| o.value).collect();
        let rhs = self.rhs.clone();
        for &e in rhs.iter().chain(&outputs) {
            let e = self.arena.substitute(e, &params);
            let at_origin = self.arena.substitute(e, &origin);
            if self.arena.as_num(at_origin).is_none_or(|v| v != 0.0) {
                return Ok(None);
            }
        }
        self.jacobian_blocks(&params, &mut |arena, e| Ok(arena.as_num(e)))
    }

    /// Linearisation at an operating point: the Jacobians evaluated at states
    /// `x0`, inputs `u0` and time `t0`.
    ///
    /// # Errors
    /// [`Error::WrongLength`] when `x0` or `u0` has the wrong length, an error for
    /// implicit models ([`Error::NotExplicit`]), or when evaluation fails.
    pub fn linearize(&mut self, x0: &[f64], u0: &[f64], t0: f64) -> Result<LinearModel> {
        if !self.is_explicit() {
            return Err(Error::NotExplicit);
        }
        for (what, given, expected) in [
            ("states", x0.len(), self.states.len()),
            ("inputs", u0.len(), self.inputs.len()),
        ] {
            if given != expected {
                return Err(Error::WrongLength {
                    what: what.to_string(),
                    expected,
                    found: given,
                });
            }
        }
        let params = self.parameter_values();
        let (xs, us) = self.state_and_input_symbols();
        let values: HashMap<ExprId, f64> = xs
            .iter()
            .copied()
            .zip(x0.iter().copied())
            .chain(us.iter().copied().zip(u0.iter().copied()))
            .collect();
        let t = self.arena.time();
        let at = |s: ExprId| {
            if s == t {
                Some(t0)
            } else {
                values.get(&s).copied()
            }
        };
        let model =
            self.jacobian_blocks(&params, &mut |arena, e| Ok(arena.eval(e, &at).map(Some)?))?;
        Ok(model.expect("evaluation gives every entry a value"))
    }

    /// The four Jacobian blocks with parameter values substituted and each entry
    /// turned into a number by `value` (`None` from it: not a number, no model).
    fn jacobian_blocks(
        &mut self,
        params: &HashMap<ExprId, ExprId>,
        value: &mut dyn FnMut(&mut symbolic::Arena, ExprId) -> Result<Option<f64>>,
    ) -> Result<Option<LinearModel>> {
        let (xs, us) = self.state_and_input_symbols();
        let outputs: Vec<ExprId> = self.outputs.iter().map(|o| o.value).collect();
        let rhs = self.rhs.clone();
        let mut blocks = Vec::new();
        for (exprs, wrt) in [(&rhs, &xs), (&rhs, &us), (&outputs, &xs), (&outputs, &us)] {
            let jac = self.arena.jacobian(exprs, wrt)?;
            let mut m = DMatrix::zeros(exprs.len(), wrt.len());
            for (i, row) in jac.iter().enumerate() {
                for (j, &entry) in row.iter().enumerate() {
                    let entry = self.arena.substitute(entry, params);
                    match value(&mut self.arena, entry)? {
                        Some(v) => m[(i, j)] = v,
                        None => return Ok(None),
                    }
                }
            }
            blocks.push(m);
        }
        let d = blocks.pop().expect("four blocks");
        let c = blocks.pop().expect("four blocks");
        let b = blocks.pop().expect("four blocks");
        let a = blocks.pop().expect("four blocks");
        Ok(Some(LinearModel { a, b, c, d }))
    }
}
