//! Stored energy and power, so that every derived model can be checked against its
//! own power balance dH/dt = P_sources − P_dissipated.

use std::collections::HashMap;

use super::{Equations, integrate};
use crate::error::{Error, Result};
use crate::model::ElementId;
use symbolic::ExprId;

/// Energy bookkeeping of a model, as expressions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// Stored energy H of every storage element (those in derivative causality
    /// too, through the states they depend on); `None` when the law of some
    /// storage element has no integral of a form bondkit integrates
    /// ([`Equations::storage_energies`] says which).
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
    /// Linear storage (element by index) with its parameter and, in integral
    /// causality, its own state (otherwise the state comes from its bond
    /// variable).
    Storage {
        element: usize,
        law: StorageLaw,
        parameter: ExprId,
        own: Option<ExprId>,
        bond: usize,
    },
    /// Storage with a nonlinear law Φ of its own state (element by index):
    /// H = ∫₀ˣ Φ, when that integral has a supported form.
    NonlinearStorage {
        element: usize,
        law: ExprId,
        own: ExprId,
    },
    Source {
        element: usize,
        bond: usize,
    },
    Resistor {
        element: usize,
        bond: usize,
    },
}

/// What one element brings to the power balance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Share {
    /// The energy it stores (as [`Equations::storage_energies`] has it).
    Stored(ExprId),
    /// The power a source delivers, e·f on its bond.
    Supplied(ExprId),
    /// The power a resistor takes, e·f on its bond.
    Dissipated(ExprId),
}

impl Equations {
    /// The stored energy of every storage element, element by element (those in
    /// derivative causality too, through the states their bond variable
    /// depends on): q²/2C, k·q²/2, p²/2I for linear laws, and `∫₀ˣ Φ` for a
    /// nonlinear law Φ of the element's own state (see [`integrate::SUPPORTED`]).
    ///
    /// # Errors
    /// [`Error::StorageEnergy`] naming the first element whose law has no
    /// supported integral; as [`symbolic::Arena::diff`].
    pub fn storage_energies(&mut self) -> Result<Vec<(ElementId, ExprId)>> {
        let mut energies = Vec::new();
        for i in 0..self.energy_terms.len() {
            if let Some(h) = self.storage_energy(i)? {
                energies.push(h);
            }
        }
        Ok(energies)
    }

    /// The energy of term `i` when it is a storage element.
    fn storage_energy(&mut self, i: usize) -> Result<Option<(ElementId, ExprId)>> {
        let a = &mut self.arena;
        let half = a.num(0.5);
        Ok(Some(match self.energy_terms[i] {
            EnergyTerm::Storage {
                element,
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
                (ElementId::new(element), h)
            }
            EnergyTerm::NonlinearStorage { element, law, own } => {
                match integrate::integral(a, law, own)? {
                    Some(h) => (ElementId::new(element), h),
                    None => {
                        return Err(Error::StorageEnergy {
                            element: self.element_names[element].to_string(),
                            law: a.to_text(law),
                        });
                    }
                }
            }
            _ => return Ok(None),
        }))
    }

    /// The share of element `name` in the power balance, so that a caller can
    /// group the balance by what the elements stand for; `None` for an element
    /// without one (junctions, transformers, sensors).
    ///
    /// # Errors
    /// [`Error::UnknownName`] when the model has no element `name`; as
    /// [`Equations::storage_energies`] for a storage law without a supported
    /// integral.
    pub fn energy_share(&mut self, name: &str) -> Result<Option<Share>> {
        let element = self
            .element_names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| Error::UnknownName {
                what: "element",
                name: name.to_string(),
            })?;
        let term = self.energy_terms.iter().position(|term| match *term {
            EnergyTerm::Storage { element: e, .. }
            | EnergyTerm::NonlinearStorage { element: e, .. }
            | EnergyTerm::Source { element: e, .. }
            | EnergyTerm::Resistor { element: e, .. } => e == element,
        });
        let Some(i) = term else { return Ok(None) };
        if let Some((_, h)) = self.storage_energy(i)? {
            return Ok(Some(Share::Stored(h)));
        }
        let a = &mut self.arena;
        Ok(match self.energy_terms[i] {
            EnergyTerm::Source { bond, .. } => {
                Some(Share::Supplied(a.mul(self.efforts[bond], self.flows[bond])))
            }
            EnergyTerm::Resistor { bond, .. } => Some(Share::Dissipated(
                a.mul(self.efforts[bond], self.flows[bond]),
            )),
            _ => None,
        })
    }

    /// Stored energy (see [`Equations::storage_energies`]) and the power of
    /// the sources and resistors.
    ///
    /// Built the first time it is asked for, since a large model's sums cost a
    /// good part of its derivation and most uses of the equations never read
    /// them; later calls return the same expressions.
    pub fn energy(&mut self) -> Energy {
        if let Some(energy) = self.energy {
            return energy;
        }
        let stored = self
            .storage_energies()
            .ok()
            .map(|terms| terms.into_iter().map(|(_, h)| h).collect::<Vec<_>>());
        let (mut sources, mut dissipated) = (Vec::new(), Vec::new());
        let a = &mut self.arena;
        for term in &self.energy_terms {
            match *term {
                EnergyTerm::Source { bond, .. } => {
                    sources.push(a.mul(self.efforts[bond], self.flows[bond]));
                }
                EnergyTerm::Resistor { bond, .. } => {
                    dissipated.push(a.mul(self.efforts[bond], self.flows[bond]));
                }
                _ => {}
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
