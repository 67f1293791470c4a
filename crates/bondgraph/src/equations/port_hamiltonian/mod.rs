//! The input–state–output port-Hamiltonian form of derived equations,
//!
//! ```text
//! ẋ = (J(x) − R(x))·∇H(x) + G(x)·u,    y = G_y(x)ᵀ·∇H(x) + D(x)·u,
//! ```
//!
//! with H the total stored energy, J skew-symmetric (the power-conserving
//! junction structure: junctions, TF, GY and their modulated forms), R
//! symmetric (the resistors; positive semi-definite when each resistance is
//! non-negative), `u` the values the sources impose (one port per source: an
//! Se's effort, an Sf's flow) and `y` the conjugate variables they receive, so
//! that `uᵀy` is the power they supply. `G_y = G` for most models; they differ
//! when a source reaches the storage through a resistor (an RC charged through
//! its resistor), the form with feedthrough of the general theory.
//!
//! How it is read off the bond graph: the model is derived a second time with
//! the output of every storage element replaced by a symbol standing for its
//! co-energy (∂H/∂x, the effort of a C, the flow of an I) and the value of
//! every source by a port symbol. The junction structure and the resistors
//! being linear in those, the derived `ẋ` is `M·∂H + G·u`, and `M` and `G` are
//! its coefficients (derivatives). `J` and `R` are the skew and symmetric parts
//! of `M`. The modulations (MTF, MGY, modulated laws) keep their values as
//! functions of the state, so `J(x)`, `R(x)` and `G(x)` come out with them.
//!
//! - **Nonlinear resistors**: `M` then depends on the co-energies. The model is
//!   derived a third time with the resistor outputs as symbols `v` too, giving
//!   `ẋ = J·∇H + G_R·v + G·u` with `v = r(w)` the resistors' laws at their
//!   inputs `w` ([`Dissipation::Map`]).
//! - **Derivative causality**, once eliminated symbolically: the storage
//!   energy couples states (two rigidly joined masses), so ∇H is not one
//!   element's co-energy. For linear models `M = A·Q⁻¹` with `Q` the Hessian
//!   of H, solved symbolically for up to [`MAX_SYMBOLIC`] states.
//! - **Integrating sensors** store no energy (their entry of ∇H is zero); their
//!   column of `J` is chosen as minus their row, which keeps `J` skew and
//!   changes nothing in `ẋ`.

mod print;

use rustc_hash::FxHashMap as HashMap;

use super::Equations;
use super::derive::{PortDerivation, PortSymbols, derive_ports};
use crate::causality::Var;
use crate::error::{Error, Result};
use crate::model::{BondGraph, ElementKind};
use symbolic::linsolve::{self, MAX_SYMBOLIC};
use symbolic::{Arena, ExprId};

/// Which variable a source imposes on its bond.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PortVariable {
    /// An effort (Se, MSe).
    Effort,
    /// A flow (Sf, MSf).
    Flow,
}

/// One input port: a source.
#[derive(Debug, Clone, PartialEq)]
pub struct SourcePort {
    /// `u_ELEMENT`.
    pub name: String,
    /// The source element.
    pub element: String,
    /// What it imposes.
    pub imposes: PortVariable,
    /// The port's symbol in the matrices' expressions (a placeholder).
    pub symbol: ExprId,
    /// The value the source imposes, an expression of inputs, `t`, states.
    pub value: ExprId,
    /// The conjugate variable, `y`, along the model (an expression of the
    /// states, inputs and `t`): the source supplies `u·y`.
    pub output: ExprId,
}

/// A nonlinear resistor as a port closed by its law.
#[derive(Debug, Clone, PartialEq)]
pub struct ResistivePort {
    /// The resistor.
    pub element: String,
    /// The symbol of its output `v` in the columns of `G_R`.
    pub symbol: ExprId,
    /// Its input `w` (the variable causality gives it), as an expression of
    /// the states, inputs and `t`.
    pub input: ExprId,
    /// Its output `v = r(w)` along the model, an expression of the states,
    /// inputs and `t`.
    pub output: ExprId,
}

/// How the resistors appear in the form.
#[derive(Debug, Clone, PartialEq)]
pub enum Dissipation {
    /// Linear resistors: the matrix `R(x)`, symmetric.
    Matrix(Vec<Vec<ExprId>>),
    /// Nonlinear resistors: `ẋ = J·∇H + G_R·v + G·u`, `v = r(w)`.
    Map {
        /// `G_R`, one column per resistor.
        g_r: Vec<Vec<ExprId>>,
        /// The resistors, in the order of the columns.
        resistors: Vec<ResistivePort>,
    },
}

/// `(G_y, D)` of `y = G_yᵀ∇H + D·u`: states × ports and ports × ports.
pub type OutputMap = (Vec<Vec<ExprId>>, Vec<Vec<ExprId>>);

/// The port-Hamiltonian form of a model (expressions in its equations' arena,
/// of the states, parameters, `t` and, for `u`, the ports' symbols).
#[derive(Debug, Clone, PartialEq)]
pub struct PortHamiltonian {
    /// H(x), the total stored energy.
    pub hamiltonian: ExprId,
    /// ∂H/∂xᵢ, in the order of the states.
    pub grad: Vec<ExprId>,
    /// The sources, in element order: the entries of `u` and `y`.
    pub ports: Vec<SourcePort>,
    /// J(x), skew-symmetric, states × states.
    pub j: Vec<Vec<ExprId>>,
    /// R(x), or the map of nonlinear resistors.
    pub dissipation: Dissipation,
    /// G(x), states × ports.
    pub g: Vec<Vec<ExprId>>,
    /// `G_y` and `D` of `y = G_yᵀ∇H + D·u` (states × ports, ports × ports);
    /// `None` with nonlinear resistors, where `y` is given only as
    /// [`SourcePort::output`].
    pub output_map: Option<OutputMap>,
    /// The Hessian of H, when it is constant (H quadratic): `Q` of `∇H = Q·x`.
    pub hessian: Option<Vec<Vec<ExprId>>>,
}

/// What the two ways of reading the structure give.
struct Structure {
    j: Vec<Vec<ExprId>>,
    dissipation: Dissipation,
    g: Vec<Vec<ExprId>>,
    output_map: Option<OutputMap>,
}

impl Equations {
    /// The port-Hamiltonian form of these equations; `model` must be the bond
    /// graph they were derived from.
    ///
    /// # Errors
    /// [`Error::PortHamiltonianMassMatrix`], [`Error::PortHamiltonianImplicitLoop`]
    /// for implicit equations; [`Error::StorageEnergy`] for a storage law with
    /// no supported integral; [`Error::PortHamiltonianModulatedStorage`] for
    /// an energy that depends on more than its element's state;
    /// [`Error::PortHamiltonianDerivativeSource`],
    /// [`Error::PortHamiltonianDerivative`] where derivative causality rules
    /// it out; [`Error::PortHamiltonianNonlinear`] for equations not affine in
    /// the co-energies, sources and resistor outputs.
    pub fn port_hamiltonian(&mut self, model: &BondGraph) -> Result<PortHamiltonian> {
        if self.mass.is_some() {
            return Err(Error::PortHamiltonianMassMatrix {
                elements: self.owned(self.derivative_elements()),
            });
        }
        if !self.algebraic.is_empty() {
            return Err(self.implicit());
        }
        let hamiltonian = self.hamiltonian()?;
        let xs: Vec<ExprId> = self.states.iter().map(|s| s.symbol).collect();
        let grad = xs
            .iter()
            .map(|&x| self.arena.diff(hamiltonian, x))
            .collect::<std::result::Result<Vec<_>, _>>()?;
        let ports = self.source_ports(model);
        let structure = if self.causality.derivative.is_empty() {
            self.integral_form(model, &ports, &grad)?
        } else {
            self.derivative_form(model, &ports, &grad)?
        };
        let q = self.arena.jacobian(&grad, &xs)?;
        let quadratic = q
            .iter()
            .flatten()
            .all(|&e| !depends_on_any(&self.arena, e, &xs));
        Ok(PortHamiltonian {
            hamiltonian,
            grad,
            ports,
            j: structure.j,
            dissipation: structure.dissipation,
            g: structure.g,
            output_map: structure.output_map,
            hessian: quadratic.then_some(q),
        })
    }

    /// The error of implicit algebraic equations: the elements of their loops,
    /// or (a resistor whose law is given only the other way round, in no
    /// loop) the unknowns, which are named after their element or bond.
    fn implicit(&self) -> Error {
        let mut elements = self.owned(self.algebraic_loop_elements().concat());
        if elements.is_empty() {
            elements = self.algebraic.iter().map(|z| z.name.clone()).collect();
        }
        Error::PortHamiltonianImplicitLoop { elements }
    }

    fn owned(&self, names: Vec<&str>) -> Vec<String> {
        names.into_iter().map(str::to_string).collect()
    }

    /// H = Σ Hᵢ, each storage element's energy a function of its own state
    /// (integral causality) or of the states its bond variable follows.
    fn hamiltonian(&mut self) -> Result<ExprId> {
        let energies = self.storage_energies()?;
        let parameters: Vec<ExprId> = self.parameters.iter().map(|(p, _)| p.symbol).collect();
        let mut terms = Vec::with_capacity(energies.len());
        for (id, h) in energies {
            let own = self
                .states
                .iter()
                .find(|s| s.element == id)
                .map(|s| s.symbol);
            if let Some(own) = own {
                let foreign: Vec<String> = self
                    .arena
                    .free_symbols(h)
                    .into_iter()
                    .filter(|s| *s != own && !parameters.contains(s))
                    .map(|s| match self.arena.as_symbol(s) {
                        Some((_, name)) => format!("`{name}`"),
                        None => "the time t".to_string(),
                    })
                    .collect();
                if !foreign.is_empty() {
                    return Err(Error::PortHamiltonianModulatedStorage {
                        element: self.element_names[id.index()].to_string(),
                        depends: foreign.join(", "),
                    });
                }
            }
            terms.push(h);
        }
        Ok(self.arena.sum(&terms))
    }

    /// One port per source, its value and conjugate variable from these
    /// equations.
    fn source_ports(&mut self, model: &BondGraph) -> Vec<SourcePort> {
        let mut ports = Vec::new();
        for (id, el) in model.elements() {
            if !el.kind.is_source() {
                continue;
            }
            let (b, _) = model.bonds_at(id)[0];
            let (e, f) = (self.efforts[b.index()], self.flows[b.index()]);
            let imposes = match el.kind {
                ElementKind::Se { .. } | ElementKind::MSe { .. } => PortVariable::Effort,
                _ => PortVariable::Flow,
            };
            let (value, output) = match imposes {
                PortVariable::Effort => (e, f),
                PortVariable::Flow => (f, e),
            };
            let name = format!("u_{}", el.name);
            ports.push(SourcePort {
                symbol: self.arena.placeholder(&name),
                name,
                element: el.name.clone(),
                imposes,
                value,
                output,
            });
        }
        ports
    }

    /// Derives the model again with the outputs of the elements in `outputs`
    /// (by element index) replaced by the given symbols.
    fn derive_with(
        &mut self,
        model: &BondGraph,
        outputs: Vec<Option<ExprId>>,
    ) -> Result<PortDerivation> {
        let signals = model
            .elements()
            .filter(|(_, el)| el.kind.is_sensor())
            .map(|(id, _)| id)
            .zip(self.outputs.iter().map(|o| o.value))
            .collect();
        // A clone, so that these equations keep their arena whatever happens;
        // the derivation's grows it by the port expressions.
        let ports = PortSymbols { outputs, signals };
        let mut derived = derive_ports(model, self.causality.clone(), self.arena.clone(), ports)?;
        self.arena = std::mem::take(&mut derived.arena);
        if derived.mass || !derived.algebraic.is_empty() {
            return Err(self.implicit());
        }
        Ok(derived)
    }

    /// Integral causality: storage outputs become co-energy symbols.
    fn integral_form(
        &mut self,
        model: &BondGraph,
        ports: &[SourcePort],
        grad: &[ExprId],
    ) -> Result<Structure> {
        let mut outputs = vec![None; model.element_count()];
        let mut zs = Vec::with_capacity(self.states.len());
        let mut storage = Vec::with_capacity(self.states.len());
        for s in &self.states {
            let is_storage = matches!(
                model.element(s.element).kind,
                ElementKind::C(_) | ElementKind::I(_)
            );
            let z = self.arena.placeholder(&format!("dH_{}", s.name));
            if is_storage {
                outputs[s.element.index()] = Some(z);
            }
            zs.push(z);
            storage.push(is_storage);
        }
        let element_index = |name: &str| model.element_id(name).map(|id| id.index());
        for p in ports {
            outputs[element_index(&p.element)?] = Some(p.symbol);
        }
        let us: Vec<ExprId> = ports.iter().map(|p| p.symbol).collect();
        let derived = self.derive_with(model, outputs.clone())?;
        let symbols: Vec<ExprId> = zs.iter().chain(&us).copied().collect();
        let m = self.arena.jacobian(&derived.rhs, &zs)?;
        let g = self.arena.jacobian(&derived.rhs, &us)?;
        let linear = self.affine_in(&derived.rhs, &[&m, &g], &symbols);
        if linear {
            let y: Vec<ExprId> = ports
                .iter()
                .map(|p| conjugate(model, p, &derived))
                .collect();
            let gy = transpose(&self.arena.jacobian(&y, &zs)?, zs.len());
            let d = self.arena.jacobian(&y, &us)?;
            let (j, r) = self.split(m, &storage);
            return Ok(Structure {
                j,
                dissipation: Dissipation::Matrix(r),
                g,
                output_map: Some((gy, d)),
            });
        }
        // Nonlinear resistors: their outputs become symbols as well.
        let resistors: Vec<_> = model
            .elements()
            .filter(|(_, el)| matches!(el.kind, ElementKind::R(_)))
            .map(|(id, el)| (id, el.name.clone()))
            .collect();
        let nonlinear = |why| Error::PortHamiltonianNonlinear {
            why,
            elements: resistors.iter().map(|(_, n)| n.clone()).collect(),
        };
        let vs: Vec<ExprId> = resistors
            .iter()
            .map(|(_, n)| self.arena.placeholder(&format!("v_{n}")))
            .collect();
        for ((id, _), &v) in resistors.iter().zip(&vs) {
            outputs[id.index()] = Some(v);
        }
        let derived = self.derive_with(model, outputs)?;
        let all: Vec<ExprId> = symbols.iter().chain(&vs).copied().collect();
        let m = self.arena.jacobian(&derived.rhs, &zs)?;
        let g_r = self.arena.jacobian(&derived.rhs, &vs)?;
        let g = self.arena.jacobian(&derived.rhs, &us)?;
        if !self.affine_in(&derived.rhs, &[&m, &g_r, &g], &all) {
            return Err(nonlinear(
                "the equations are not affine in the co-energies, the sources and the resistor outputs",
            ));
        }
        let mut ports_r = Vec::with_capacity(resistors.len());
        // The inputs as the model has them: co-energies as ∇H, ports as values.
        let to_model: HashMap<ExprId, ExprId> = zs
            .iter()
            .copied()
            .zip(grad.iter().copied())
            .chain(ports.iter().map(|p| (p.symbol, p.value)))
            .collect();
        for ((id, name), &v) in resistors.iter().zip(&vs) {
            let (b, _) = model.bonds_at(*id)[0];
            let computed_by_resistor = self.causality.computed_by(model, Var::Effort(b)) == *id;
            let (input, output) = if computed_by_resistor {
                (derived.flows[b.index()], self.efforts[b.index()])
            } else {
                (derived.efforts[b.index()], self.flows[b.index()])
            };
            if depends_on_any(&self.arena, input, &vs) {
                return Err(nonlinear(
                    "the inputs of nonlinear resistors depend on each other's outputs",
                ));
            }
            ports_r.push(ResistivePort {
                element: name.clone(),
                symbol: v,
                input: self.arena.substitute(input, &to_model),
                output,
            });
        }
        let (j, _) = self.split(m, &storage);
        Ok(Structure {
            j,
            dissipation: Dissipation::Map {
                g_r,
                resistors: ports_r,
            },
            g,
            output_map: None,
        })
    }

    /// Derivative causality, eliminated: a linear model, `M = A·Q⁻¹`.
    fn derivative_form(
        &mut self,
        model: &BondGraph,
        ports: &[SourcePort],
        grad: &[ExprId],
    ) -> Result<Structure> {
        let elements = self.owned(self.derivative_elements());
        let refused = || Error::PortHamiltonianDerivative {
            elements: elements.clone(),
            limit: MAX_SYMBOLIC,
        };
        let mut outputs = vec![None; model.element_count()];
        for p in ports {
            outputs[model.element_id(&p.element)?.index()] = Some(p.symbol);
        }
        let us: Vec<ExprId> = ports.iter().map(|p| p.symbol).collect();
        let derived = self.derive_with(model, outputs)?;
        // The elimination took the sources' values as constants: right only
        // when no element in derivative causality follows a source.
        for (id, var) in self
            .causality
            .derivative
            .iter()
            .zip(&self.causality.derivative_inputs)
        {
            let value = match *var {
                Var::Effort(b) => derived.efforts[b.index()],
                Var::Flow(b) => derived.flows[b.index()],
            };
            if let Some(p) = ports
                .iter()
                .find(|p| self.arena.depends_on(value, p.symbol))
            {
                return Err(Error::PortHamiltonianDerivativeSource {
                    element: self.element_names[id.index()].to_string(),
                    supply: p.element.clone(),
                });
            }
        }
        let xs: Vec<ExprId> = self.states.iter().map(|s| s.symbol).collect();
        if xs.len() > MAX_SYMBOLIC {
            return Err(refused());
        }
        let symbols: Vec<ExprId> = xs.iter().chain(&us).copied().collect();
        let a = self.arena.jacobian(&derived.rhs, &xs)?;
        let g = self.arena.jacobian(&derived.rhs, &us)?;
        let q = self.arena.jacobian(grad, &xs)?;
        let y: Vec<ExprId> = ports
            .iter()
            .map(|p| conjugate(model, p, &derived))
            .collect();
        let c = self.arena.jacobian(&y, &xs)?;
        let d = self.arena.jacobian(&y, &us)?;
        if !self.affine_in(&derived.rhs, &[&a, &g, &q], &symbols)
            || !self.affine_in(&y, &[&c, &d], &symbols)
        {
            return Err(refused());
        }
        // Rows of A·Q⁻¹ (Q symmetric): Q·mᵢ = aᵢ.
        let right_divide = |rows: &[Vec<ExprId>], arena: &mut Arena| {
            rows.iter()
                .map(|row| linsolve::solve(arena, q.clone(), row.clone()))
                .collect::<Option<Vec<_>>>()
        };
        let m = right_divide(&a, &mut self.arena).ok_or_else(refused)?;
        let gy_t = right_divide(&c, &mut self.arena).ok_or_else(refused)?;
        let storage = vec![true; xs.len()];
        let (j, r) = self.split(m, &storage);
        Ok(Structure {
            j,
            dissipation: Dissipation::Matrix(r),
            g,
            output_map: Some((transpose(&gy_t, xs.len()), d)),
        })
    }

    /// True when `exprs` are linear in `symbols`: their coefficient matrices
    /// are free of them and nothing is left at `symbols = 0`.
    fn affine_in(
        &mut self,
        exprs: &[ExprId],
        coefficients: &[&Vec<Vec<ExprId>>],
        symbols: &[ExprId],
    ) -> bool {
        let free = coefficients
            .iter()
            .flat_map(|m| m.iter().flatten())
            .all(|&e| !depends_on_any(&self.arena, e, symbols));
        if !free || self.arena.jumps_in(exprs, symbols) {
            return false;
        }
        let zero = self.arena.num(0.0);
        let at_zero: HashMap<ExprId, ExprId> = symbols.iter().map(|&s| (s, zero)).collect();
        exprs.iter().all(|&e| {
            let rest = self.arena.substitute(e, &at_zero);
            self.arena.as_num(rest).is_some_and(|v| v == 0.0)
        })
    }

    /// J and R from M = J − R. A column of a state that stores no energy (an
    /// integrating sensor) multiplies a zero entry of ∇H: it is set to minus
    /// that state's row, so that J is skew and R has nothing there.
    fn split(
        &mut self,
        mut m: Vec<Vec<ExprId>>,
        storage: &[bool],
    ) -> (Vec<Vec<ExprId>>, Vec<Vec<ExprId>>) {
        let n = m.len();
        let a = &mut self.arena;
        for s in (0..n).filter(|&s| !storage[s]) {
            for i in 0..n {
                m[i][s] = if storage[i] {
                    a.neg(m[s][i])
                } else {
                    a.num(0.0)
                };
            }
        }
        let (half, neg_half) = (a.num(0.5), a.num(-0.5));
        let mut j = vec![Vec::with_capacity(n); n];
        let mut r = vec![Vec::with_capacity(n); n];
        for (row, (j_row, r_row)) in j.iter_mut().zip(r.iter_mut()).enumerate() {
            for (col, m_col) in m.iter().enumerate() {
                let (mij, mji) = (m[row][col], m_col[row]);
                let diff = a.sub(mij, mji);
                j_row.push(a.mul(half, diff));
                let sum = a.add(mij, mji);
                r_row.push(a.mul(neg_half, sum));
            }
        }
        (j, r)
    }
}

/// The variable a source receives (its `y`), in a port derivation.
fn conjugate(model: &BondGraph, port: &SourcePort, derived: &PortDerivation) -> ExprId {
    let id = model
        .element_id(&port.element)
        .expect("a port is an element");
    let (b, _) = model.bonds_at(id)[0];
    match port.imposes {
        PortVariable::Effort => derived.flows[b.index()],
        PortVariable::Flow => derived.efforts[b.index()],
    }
}

fn depends_on_any(arena: &Arena, e: ExprId, symbols: &[ExprId]) -> bool {
    symbols.iter().any(|&s| arena.depends_on(e, s))
}

/// The transpose of `m`, whose rows have `cols` entries (given, since `m` may
/// have no rows).
fn transpose(m: &[Vec<ExprId>], cols: usize) -> Vec<Vec<ExprId>> {
    (0..cols)
        .map(|c| m.iter().map(|row| row[c]).collect())
        .collect()
}
