//! The assembly: state derivatives, outputs, bond variables and energy terms
//! collected into [`Equations`].

use super::{Deriver, Node};
use crate::causality::Var;
use crate::equations::energy::{EnergyTerm, StorageLaw};
use crate::equations::{Equations, Output, StateKind};
use crate::error::Result;
use crate::model::{CLaw, ElementKind, ILaw};
use symbolic::ExprId;

impl Deriver<'_> {
    /// State derivatives, derivative causality solved, outputs collected.
    pub(super) fn finish(mut self) -> Result<Equations> {
        let model = self.model;
        let mut rhs: Vec<ExprId> = self
            .states
            .iter()
            .map(|s| {
                let (b, _) = model.bonds_at(s.element)[0];
                match s.kind {
                    StateKind::Q => self.get(Var::Flow(b)),
                    StateKind::P => self.get(Var::Effort(b)),
                }
            })
            .collect();
        let (mass, solved) = self.eliminate_state_derivatives(&mut rhs)?;
        // Where derivative causality was solved, bond variables and signals lose
        // their ẋ placeholders too.
        let resolved = |d: &mut Self, e: ExprId| match &solved {
            Some(map) => d.arena.substitute(e, map),
            None => e,
        };
        let mut outputs = Vec::new();
        for (id, el) in model.elements() {
            if el.kind.is_sensor() {
                let signal = self
                    .value
                    .get(Node::Signal(id))
                    .expect("every signal is computed");
                let value = resolved(&mut self, signal);
                outputs.push(Output {
                    name: el.name.clone(),
                    value,
                });
            }
        }
        let mut efforts = Vec::with_capacity(model.bond_count());
        let mut flows = Vec::with_capacity(model.bond_count());
        for (b, _) in model.bonds() {
            let e = self.get(Var::Effort(b));
            efforts.push(resolved(&mut self, e));
            let f = self.get(Var::Flow(b));
            flows.push(resolved(&mut self, f));
        }
        let energy_terms = self.energy_terms();
        Ok(Equations {
            name: model.name().to_string(),
            element_names: model.elements().map(|(_, e)| e.name.as_str()).collect(),
            bond_names: model.bonds().map(|(_, b)| b.name.as_str()).collect(),
            arena: self.arena,
            causality: self.causality,
            states: self.states,
            inputs: self.inputs,
            parameters: self.parameters,
            rhs,
            mass,
            algebraic: self.algebraic,
            outputs,
            efforts,
            flows,
            energy_terms,
            energy: None,
        })
    }

    /// What the energy bookkeeping needs of each element: its bond, and for
    /// linear storage its parameter and own state. The expressions are built
    /// only when asked for ([`Equations::energy`]).
    pub(super) fn energy_terms(&mut self) -> Vec<EnergyTerm> {
        let model = self.model;
        let mut terms = Vec::new();
        for (id, el) in model.elements() {
            let Some(&(b, _)) = model.bonds_at(id).first() else {
                continue;
            };
            let bond = b.index();
            let own = self.state_of[id.index()].map(|i| self.states[i].symbol);
            let (law, field) = match &el.kind {
                ElementKind::C(CLaw::Compliance(_)) => (StorageLaw::Compliance, "compliance"),
                ElementKind::C(CLaw::Stiffness(_)) => (StorageLaw::Stiffness, "stiffness"),
                ElementKind::I(ILaw::Inertance(_)) => (StorageLaw::Inertance, "inertance"),
                ElementKind::C(CLaw::Effort(_)) | ElementKind::I(ILaw::Flow(_)) => {
                    // Nonlinear laws have no derivative causality: `own` is set.
                    if let Some(own) = own {
                        let field = if let ElementKind::C(_) = el.kind {
                            "effort"
                        } else {
                            "flow"
                        };
                        let law = self.expression(id, field);
                        terms.push(EnergyTerm::NonlinearStorage {
                            element: id.index(),
                            law,
                            own,
                        });
                    }
                    continue;
                }
                ElementKind::R(_) => {
                    terms.push(EnergyTerm::Resistor {
                        element: id.index(),
                        bond,
                    });
                    continue;
                }
                kind if kind.is_source() => {
                    terms.push(EnergyTerm::Source {
                        element: id.index(),
                        bond,
                    });
                    continue;
                }
                _ => continue,
            };
            let parameter = self.expression(id, field);
            terms.push(EnergyTerm::Storage {
                element: id.index(),
                law,
                parameter,
                own,
                bond,
            });
        }
        terms
    }
}
