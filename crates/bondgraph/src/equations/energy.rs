//! Stored energy and power, so that every derived model can be checked against its
//! own power balance dH/dt = P_sources − P_dissipated.

use std::collections::HashMap;

use super::Equations;
use crate::error::Result;
use symbolic::ExprId;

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

/// The linear storage laws whose energy has a closed form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum StorageLaw {
    /// e = q / C: H = q²/2C.
    Compliance,
    /// e = k·q: H = k·q²/2.
    Stiffness,
    /// f = p / I: H = p²/2I.
    Inertance,
}

/// One element's share of the energy bookkeeping (bonds by index).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum EnergyTerm {
    /// Linear storage with its parameter and, in integral causality, its own
    /// state (otherwise the state comes from its bond variable).
    Storage {
        law: StorageLaw,
        parameter: ExprId,
        own: Option<ExprId>,
        bond: usize,
    },
    /// Storage with a nonlinear law: the stored energy is unknown.
    NonlinearStorage,
    Source {
        bond: usize,
    },
    Resistor {
        bond: usize,
    },
}

impl Equations {
    /// Stored energy of the linear storage (q²/2C, k·q²/2, p²/2I; storage in
    /// derivative causality through the q or p its bond variable gives it) and
    /// the power of the sources and resistors.
    ///
    /// Built the first time it is asked for, since a large model's sums cost a
    /// good part of its derivation and most uses of the equations never read
    /// them; later calls return the same expressions.
    pub fn energy(&mut self) -> Energy {
        if let Some(energy) = self.energy {
            return energy;
        }
        let a = &mut self.arena;
        let half = a.num(0.5);
        let mut stored = Some(Vec::new());
        let (mut sources, mut dissipated) = (Vec::new(), Vec::new());
        for term in &self.energy_terms {
            match *term {
                EnergyTerm::Storage {
                    law,
                    parameter,
                    own,
                    bond,
                } => {
                    let (e, f) = (self.efforts[bond], self.flows[bond]);
                    let h = match law {
                        StorageLaw::Compliance => {
                            let q = own.unwrap_or_else(|| a.mul(parameter, e));
                            let q2 = a.mul(q, q);
                            let q2 = a.div(q2, parameter);
                            a.mul(half, q2)
                        }
                        StorageLaw::Stiffness => {
                            let q = own.unwrap_or_else(|| a.div(e, parameter));
                            let q2 = a.mul(q, q);
                            a.product(&[half, parameter, q2])
                        }
                        StorageLaw::Inertance => {
                            let p = own.unwrap_or_else(|| a.mul(parameter, f));
                            let p2 = a.mul(p, p);
                            let p2 = a.div(p2, parameter);
                            a.mul(half, p2)
                        }
                    };
                    if let Some(v) = stored.as_mut() {
                        v.push(h);
                    }
                }
                EnergyTerm::NonlinearStorage => stored = None,
                EnergyTerm::Source { bond } => {
                    sources.push(a.mul(self.efforts[bond], self.flows[bond]));
                }
                EnergyTerm::Resistor { bond } => {
                    dissipated.push(a.mul(self.efforts[bond], self.flows[bond]));
                }
            }
        }
        let energy = Energy {
            stored: stored.map(|terms| a.sum(&terms)),
            sources: a.sum(&sources),
            dissipated: a.sum(&dissipated),
        };
        self.energy = Some(energy);
        energy
    }

    /// dH/dt along the solutions, Σ ∂H/∂xᵢ·ẋᵢ + ∂H/∂t (inputs replaced by their
    /// expressions of `t` where the model gives them). `None` when the stored
    /// energy is unknown or the equations are not explicit.
    ///
    /// # Errors
    /// When an expression cannot be differentiated (an external function without
    /// its partials).
    pub fn energy_rate(&mut self) -> Result<Option<ExprId>> {
        let Some(h) = self.energy().stored else {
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
