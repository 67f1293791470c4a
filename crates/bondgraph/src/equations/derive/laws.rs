//! Constitutive laws: the value of one bond variable or signal from the law of
//! the element that computes it, sources and storage to transformers and
//! junctions.

use super::{Deriver, Node};
use crate::causality::Var;
use crate::equations::Algebraic;
use crate::error::Result;
use crate::model::{CLaw, ElementId, ElementKind, End, ILaw, RLaw};
use symbolic::{ExprId, SymbolKind, linsolve};

impl Deriver<'_> {
    /// The value of one node from the values of the nodes it depends on.
    pub(super) fn formula(&mut self, node: Node) -> Result<ExprId> {
        let var = match node {
            Node::Signal(s) => {
                if let Some(ports) = &self.ports {
                    return Ok(ports.signals[&s]);
                }
                return Ok(match self.measured(s) {
                    Some(var) => self.get(var),
                    None => self.states[self.state_of[s.index()].expect("a state")].symbol,
                });
            }
            Node::Var(var) => var,
        };
        let model = self.model;
        let id = self.causality.computed_by(model, var);
        if let Some(symbol) = self.ports.as_ref().and_then(|p| p.outputs[id.index()]) {
            return Ok(symbol);
        }
        let kind = &model.element(id).kind;
        let a = &mut self.arena;
        let own_state = self.state_of[id.index()].map(|i| self.states[i].symbol);
        Ok(match kind {
            ElementKind::Se { .. } | ElementKind::MSe { .. } => self.expression(id, "effort"),
            ElementKind::Sf { .. } | ElementKind::MSf { .. } => self.expression(id, "flow"),
            ElementKind::EffortSensor
            | ElementKind::FlowSensor
            | ElementKind::DisplacementSensor
            | ElementKind::MomentumSensor => a.num(0.0),
            ElementKind::C(law) => match own_state {
                Some(q) => match law {
                    CLaw::Compliance(_) => {
                        let c = self.expression(id, "compliance");
                        self.arena.div(q, c)
                    }
                    CLaw::Stiffness(_) => {
                        let k = self.expression(id, "stiffness");
                        self.arena.mul(k, q)
                    }
                    CLaw::Effort(_) => self.expression(id, "effort"),
                },
                None => {
                    // Derivative causality: q = C·e, f = d/dt (C·e).
                    let e = self.get(Var::Effort(var.bond()));
                    let q = match law {
                        CLaw::Compliance(_) => {
                            let c = self.expression(id, "compliance");
                            self.arena.mul(c, e)
                        }
                        CLaw::Stiffness(_) => {
                            let k = self.expression(id, "stiffness");
                            self.arena.div(e, k)
                        }
                        CLaw::Effort(_) => {
                            let law = self.expression(id, "effort");
                            let local = self.local_q;
                            self.invert_storage_law(id, law, local, e)?
                        }
                    };
                    self.time_derivative(q, id)?
                }
            },
            ElementKind::I(law) => match own_state {
                Some(p) => match law {
                    ILaw::Inertance(_) => {
                        let m = self.expression(id, "inertance");
                        self.arena.div(p, m)
                    }
                    ILaw::Flow(_) => self.expression(id, "flow"),
                },
                None => {
                    // Derivative causality: p = I·f, e = d/dt (I·f).
                    let f = self.get(Var::Flow(var.bond()));
                    let p = match law {
                        ILaw::Inertance(_) => {
                            let m = self.expression(id, "inertance");
                            self.arena.mul(m, f)
                        }
                        ILaw::Flow(_) => {
                            let law = self.expression(id, "flow");
                            let local = self.local_p;
                            self.invert_storage_law(id, law, local, f)?
                        }
                    };
                    self.time_derivative(p, id)?
                }
            },
            ElementKind::R(law) => self.resistor(id, law, var)?,
            ElementKind::TF { .. } | ElementKind::MTF { .. } => {
                let m = self.expression(id, "modulus");
                let (p1, p2) = model.two_port_bonds(id);
                match var {
                    // e₁ = m·e₂, f₂ = m·f₁, or their inverses.
                    Var::Effort(b) if b == p1 => {
                        let e2 = self.get(Var::Effort(p2));
                        self.arena.mul(m, e2)
                    }
                    Var::Effort(_) => {
                        let e1 = self.get(Var::Effort(p1));
                        self.arena.div(e1, m)
                    }
                    Var::Flow(b) if b == p2 => {
                        let f1 = self.get(Var::Flow(p1));
                        self.arena.mul(m, f1)
                    }
                    Var::Flow(_) => {
                        let f2 = self.get(Var::Flow(p2));
                        self.arena.div(f2, m)
                    }
                }
            }
            ElementKind::GY { .. } | ElementKind::MGY { .. } => {
                let r = self.expression(id, "modulus");
                let (p1, p2) = model.two_port_bonds(id);
                match var {
                    // e₁ = r·f₂, e₂ = r·f₁, or their inverses.
                    Var::Effort(b) if b == p1 => {
                        let f2 = self.get(Var::Flow(p2));
                        self.arena.mul(r, f2)
                    }
                    Var::Effort(_) => {
                        let f1 = self.get(Var::Flow(p1));
                        self.arena.mul(r, f1)
                    }
                    Var::Flow(b) if b == p2 => {
                        let e1 = self.get(Var::Effort(p1));
                        self.arena.div(e1, r)
                    }
                    Var::Flow(_) => {
                        let e2 = self.get(Var::Effort(p2));
                        self.arena.div(e2, r)
                    }
                }
            }
            ElementKind::Zero | ElementKind::One => self.junction(id, var),
        })
    }

    /// The state a storage law `given = law(local)` implies, for an element in
    /// derivative causality: its effort (C) or flow (I) is imposed, and its
    /// displacement or momentum follows by inverting the law, which must be
    /// affine in it (`k*q`, `q/c + q0`) for the inverse to be exact.
    fn invert_storage_law(
        &mut self,
        id: ElementId,
        law: ExprId,
        local: ExprId,
        given: ExprId,
    ) -> Result<ExprId> {
        let residual = self.arena.sub(law, given);
        let Some((slope, offset)) = linsolve::linear_form(&mut self.arena, &[residual], &[local])?
        else {
            return Err(self.nonlinear_derivative(id));
        };
        // slope·x + offset = 0; a zero slope (the law ignores its state) has no inverse.
        if self.arena.as_num(slope[0][0]).is_some_and(|s| s == 0.0) {
            return Err(self.nonlinear_derivative(id));
        }
        let minus_offset = self.arena.neg(offset[0]);
        Ok(self.arena.div(minus_offset, slope[0][0]))
    }

    /// A junction's output: the common variable, or the signed sum on the strong bond.
    pub(super) fn junction(&mut self, id: ElementId, var: Var) -> ExprId {
        let model = self.model;
        let zero = matches!(model.element(id).kind, ElementKind::Zero);
        let bonds = model.bonds_at(id);
        // The strong bond imposes the common variable (effort at 0, flow at 1).
        // Found once per junction: every bond of it asks.
        let causality = &self.causality;
        let strong = *self.strong_bond.entry(id).or_insert_with(|| {
            bonds
                .iter()
                .copied()
                .find(|&(b, end)| (causality.effort_by(b) == end) != zero)
                .expect("a causal junction has a strong bond")
        });
        let common = |b| if zero { Var::Effort(b) } else { Var::Flow(b) };
        let summed = |b| if zero { Var::Flow(b) } else { Var::Effort(b) };
        if var != summed(strong.0) {
            return self.get(common(strong.0));
        }
        // Σ σ_b x_b = 0 with σ = +1 for bonds pointing in; solve for the strong one.
        let sign = |end: End| if end == End::To { 1.0 } else { -1.0 };
        let mut terms = Vec::with_capacity(bonds.len() - 1);
        for &(b, end) in bonds.iter().filter(|(b, _)| *b != strong.0) {
            let s = self.arena.num(-sign(strong.1) * sign(end));
            let x = self.get(summed(b));
            terms.push(self.arena.mul(s, x));
        }
        self.arena.sum(&terms)
    }

    /// A resistor's output in its causality; a law given only the other way round
    /// becomes an implicit equation.
    pub(super) fn resistor(&mut self, id: ElementId, law: &RLaw, var: Var) -> Result<ExprId> {
        let b = var.bond();
        let (explicit, implicit) = match var {
            Var::Effort(_) => (
                match law {
                    RLaw::Resistance(_) => None,
                    RLaw::Effort(_) | RLaw::Both { .. } => Some("effort"),
                    RLaw::Flow(_) => None,
                },
                matches!(law, RLaw::Flow(_)).then_some("flow"),
            ),
            Var::Flow(_) => (
                match law {
                    RLaw::Resistance(_) => None,
                    RLaw::Flow(_) | RLaw::Both { .. } => Some("flow"),
                    RLaw::Effort(_) => None,
                },
                matches!(law, RLaw::Effort(_)).then_some("effort"),
            ),
        };
        if let RLaw::Resistance(_) = law {
            let r = self.expression(id, "resistance");
            return Ok(match var {
                Var::Effort(_) => {
                    let f = self.get(Var::Flow(b));
                    self.arena.mul(r, f)
                }
                Var::Flow(_) => {
                    let e = self.get(Var::Effort(b));
                    self.arena.div(e, r)
                }
            });
        }
        let (input, local_in, local_out) = match var {
            Var::Effort(_) => (self.get(Var::Flow(b)), self.local_f, self.local_e),
            Var::Flow(_) => (self.get(Var::Effort(b)), self.local_e, self.local_f),
        };
        if let Some(field) = explicit {
            let law = self.expression(id, field);
            return Ok(self.with_local(law, local_in, input));
        }
        // Only the inverse law is known: the output is an unknown z with
        // 0 = input − law(z).
        let field = implicit.expect("a resistor law is one of the forms");
        let name = format!(
            "z_{}_{}",
            if matches!(var, Var::Effort(_)) {
                "e"
            } else {
                "f"
            },
            self.model.element(id).name
        );
        let z = self.arena.symbol(SymbolKind::Signal, &name);
        let law = self.expression(id, field);
        let law_at_z = self.with_local(law, local_out, z);
        let residual = self.arena.sub(input, law_at_z);
        self.algebraic.push(Algebraic {
            unknown: z,
            name,
            residual,
        });
        Ok(z)
    }
}
