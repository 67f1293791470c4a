//! Elements: what sits at the ends of bonds, and their constitutive laws.
//!
//! A law is a [`Law`]: expression text (see [`symbolic::Arena::parse`]),
//! resolved when the model is analysed, so a model can name parameters, inputs
//! and signals in any order; or an expression built in the model's own arena
//! ([`crate::model::BondGraph::arena_mut`]), for programs that compose laws
//! rather than write them.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use symbolic::ExprId;

/// A constitutive law, a source's value or a modulus.
#[derive(Debug, Clone, PartialEq)]
pub enum Law {
    /// Expression text, parsed when the model is derived.
    Text(String),
    /// An expression of the model's arena. Its symbols are those the model
    /// declares ([`crate::model::BondGraph::symbol`]), `t`, and the element's
    /// locals ([`crate::model::BondGraph::local`]).
    Expr(ExprId),
}

impl From<&str> for Law {
    fn from(text: &str) -> Self {
        Law::Text(text.to_string())
    }
}

impl From<String> for Law {
    fn from(text: String) -> Self {
        Law::Text(text)
    }
}

impl From<&String> for Law {
    fn from(text: &String) -> Self {
        Law::Text(text.clone())
    }
}

impl From<ExprId> for Law {
    fn from(e: ExprId) -> Self {
        Law::Expr(e)
    }
}

/// In files a law is its text; an expression law is written out as text first
/// ([`crate::model::file::ModelFile::from_model`] does).
impl Serialize for Law {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Law::Text(text) => s.serialize_str(text),
            Law::Expr(_) => Err(serde::ser::Error::custom(
                "an expression law must be turned into text with its model's arena first",
            )),
        }
    }
}

impl<'de> Deserialize<'de> for Law {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        String::deserialize(d).map(Law::Text)
    }
}

/// A named element of a bond graph.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Element {
    /// Unique name; states and signals are named after it (`p_mass`, `q_spring`).
    pub name: String,
    /// What the element is.
    pub kind: ElementKind,
}

impl Element {
    /// Its label in a diagram: `C:spring`, `Dq:x`, and a junction's `0` or `1`
    /// alone.
    pub fn diagram_label(&self) -> String {
        match self.kind {
            ElementKind::Zero | ElementKind::One => self.kind.symbol().to_string(),
            _ => format!("{}:{}", self.kind.symbol(), self.name),
        }
    }
}

/// The law of a C element: effort as a function of its displacement `q`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum CLaw {
    /// Linear, e = q / C with this compliance C.
    Compliance(Law),
    /// Linear, e = k · q with this stiffness k.
    Stiffness(Law),
    /// Any law e = Φ(q), written in terms of `q`.
    Effort(Law),
}

/// The law of an I element: flow as a function of its momentum `p`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ILaw {
    /// Linear, f = p / I with this inertance I.
    Inertance(Law),
    /// Any law f = Φ(p), written in terms of `p`.
    Flow(Law),
}

/// The law of an R element.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum RLaw {
    /// Linear, e = R · f with this resistance R.
    Resistance(Law),
    /// e = Φ(f), written in terms of `f`. When causality asks for the flow, the law
    /// is solved numerically.
    Effort(Law),
    /// f = Φ⁻¹(e), written in terms of `e`. When causality asks for the effort, the
    /// law is solved numerically.
    Flow(Law),
    /// Both forms, so that either causality is explicit.
    Both {
        /// e = Φ(f), in terms of `f`.
        effort: Law,
        /// f = Φ⁻¹(e), in terms of `e`.
        flow: Law,
    },
}

/// Every kind of element.
///
/// The modulated forms (`MSe`, `MSf`, `MTF`, `MGY`) behave like their plain forms;
/// they exist so that a model says what it means: their expression depends on
/// signals, states or time. Plain R, C and I laws may depend on signals too.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ElementKind {
    /// Effort source: imposes `effort` on its bond.
    Se {
        /// The effort, an expression.
        effort: Law,
    },
    /// Modulated effort source.
    MSe {
        /// The effort, an expression of signals, states, inputs or `t`.
        effort: Law,
    },
    /// Flow source: imposes `flow` on its bond.
    Sf {
        /// The flow, an expression.
        flow: Law,
    },
    /// Modulated flow source.
    MSf {
        /// The flow, an expression of signals, states, inputs or `t`.
        flow: Law,
    },
    /// Capacitive storage: q̇ = f, e = Φ(q).
    C(CLaw),
    /// Inertial storage: ṗ = e, f = Φ(p).
    I(ILaw),
    /// Resistor: e = Φ(f) or f = Φ⁻¹(e).
    R(RLaw),
    /// Transformer: e₁ = m·e₂, f₂ = m·f₁. Port 1 is the bond pointing in.
    TF {
        /// The modulus m.
        modulus: Law,
    },
    /// Modulated transformer.
    MTF {
        /// The modulus m, an expression of signals, states or `t`.
        modulus: Law,
    },
    /// Gyrator: e₁ = r·f₂, e₂ = r·f₁. Port 1 is the bond pointing in.
    GY {
        /// The modulus r.
        modulus: Law,
    },
    /// Modulated gyrator.
    MGY {
        /// The modulus r, an expression of signals, states or `t`.
        modulus: Law,
    },
    /// 0-junction: one effort; signed flows sum to zero.
    Zero,
    /// 1-junction: one flow; signed efforts sum to zero.
    One,
    /// Reads the effort of its bond as a signal named after the sensor (takes no flow).
    EffortSensor,
    /// Reads the flow of its bond as a signal named after the sensor (takes no effort).
    FlowSensor,
    /// Integrates the flow of its bond into a state `q_NAME`; the signal is that state.
    DisplacementSensor,
    /// Integrates the effort of its bond into a state `p_NAME`; the signal is that state.
    MomentumSensor,
}

/// How an element fixes, prefers or leaves free the causality of its bonds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum CausalRole {
    /// Sets the effort of its bond (Se, flow sensors).
    SetsEffort,
    /// Sets the flow of its bond (Sf, effort sensors).
    SetsFlow,
    /// Prefers to set effort (C, integral causality).
    PrefersEffort,
    /// Prefers to set flow (I, integral causality).
    PrefersFlow,
    /// Indifferent one-port (R).
    Free,
    /// Two-port transformer.
    Transformer,
    /// Two-port gyrator.
    Gyrator,
    /// 0-junction.
    ZeroJunction,
    /// 1-junction.
    OneJunction,
}

impl ElementKind {
    /// The name used in files and messages (`Se`, `MTF`, `0`,
    /// `DisplacementSensor`, …).
    pub fn type_name(&self) -> &'static str {
        match self {
            ElementKind::Se { .. } => "Se",
            ElementKind::MSe { .. } => "MSe",
            ElementKind::Sf { .. } => "Sf",
            ElementKind::MSf { .. } => "MSf",
            ElementKind::C(_) => "C",
            ElementKind::I(_) => "I",
            ElementKind::R(_) => "R",
            ElementKind::TF { .. } => "TF",
            ElementKind::MTF { .. } => "MTF",
            ElementKind::GY { .. } => "GY",
            ElementKind::MGY { .. } => "MGY",
            ElementKind::Zero => "0",
            ElementKind::One => "1",
            ElementKind::EffortSensor => "EffortSensor",
            ElementKind::FlowSensor => "FlowSensor",
            ElementKind::DisplacementSensor => "DisplacementSensor",
            ElementKind::MomentumSensor => "MomentumSensor",
        }
    }

    /// The symbol a diagram draws: the type name, with the bond-graph
    /// literature's short forms of the sensors (`De`, `Df`, `Dq`, `Dp`).
    pub fn symbol(&self) -> &'static str {
        match self {
            ElementKind::EffortSensor => "De",
            ElementKind::FlowSensor => "Df",
            ElementKind::DisplacementSensor => "Dq",
            ElementKind::MomentumSensor => "Dp",
            other => other.type_name(),
        }
    }

    pub(crate) fn causal_role(&self) -> CausalRole {
        match self {
            ElementKind::Se { .. } | ElementKind::MSe { .. } => CausalRole::SetsEffort,
            ElementKind::Sf { .. } | ElementKind::MSf { .. } => CausalRole::SetsFlow,
            // A sensor takes no power: an effort sensor imposes zero flow, a flow
            // sensor zero effort, exactly like a null source.
            ElementKind::EffortSensor | ElementKind::MomentumSensor => CausalRole::SetsFlow,
            ElementKind::FlowSensor | ElementKind::DisplacementSensor => CausalRole::SetsEffort,
            ElementKind::C(_) => CausalRole::PrefersEffort,
            ElementKind::I(_) => CausalRole::PrefersFlow,
            ElementKind::R(_) => CausalRole::Free,
            ElementKind::TF { .. } | ElementKind::MTF { .. } => CausalRole::Transformer,
            ElementKind::GY { .. } | ElementKind::MGY { .. } => CausalRole::Gyrator,
            ElementKind::Zero => CausalRole::ZeroJunction,
            ElementKind::One => CausalRole::OneJunction,
        }
    }

    /// Number of bonds the element takes: `Some(n)` for one- and two-ports, `None`
    /// for junctions (two or more).
    pub fn ports(&self) -> Option<usize> {
        match self.causal_role() {
            CausalRole::Transformer | CausalRole::Gyrator => Some(2),
            CausalRole::ZeroJunction | CausalRole::OneJunction => None,
            _ => Some(1),
        }
    }

    /// True for elements that deliver power through their bond (sources); their bond
    /// must point away from them. Every other one-port's bond points into it.
    pub fn is_source(&self) -> bool {
        matches!(
            self,
            ElementKind::Se { .. }
                | ElementKind::MSe { .. }
                | ElementKind::Sf { .. }
                | ElementKind::MSf { .. }
        )
    }

    /// True for sensors, which turn a bond variable into a signal.
    pub fn is_sensor(&self) -> bool {
        matches!(
            self,
            ElementKind::EffortSensor
                | ElementKind::FlowSensor
                | ElementKind::DisplacementSensor
                | ElementKind::MomentumSensor
        )
    }

    /// The laws of the element, each with the field it comes from (so that
    /// errors can point at the right text).
    pub fn expressions(&self) -> Vec<(&'static str, &Law)> {
        match self {
            ElementKind::Se { effort } | ElementKind::MSe { effort } => vec![("effort", effort)],
            ElementKind::Sf { flow } | ElementKind::MSf { flow } => vec![("flow", flow)],
            ElementKind::C(CLaw::Compliance(s)) => vec![("compliance", s)],
            ElementKind::C(CLaw::Stiffness(s)) => vec![("stiffness", s)],
            ElementKind::C(CLaw::Effort(s)) => vec![("effort", s)],
            ElementKind::I(ILaw::Inertance(s)) => vec![("inertance", s)],
            ElementKind::I(ILaw::Flow(s)) => vec![("flow", s)],
            ElementKind::R(RLaw::Resistance(s)) => vec![("resistance", s)],
            ElementKind::R(RLaw::Effort(s)) => vec![("effort", s)],
            ElementKind::R(RLaw::Flow(s)) => vec![("flow", s)],
            ElementKind::R(RLaw::Both { effort, flow }) => {
                vec![("effort", effort), ("flow", flow)]
            }
            ElementKind::TF { modulus }
            | ElementKind::MTF { modulus }
            | ElementKind::GY { modulus }
            | ElementKind::MGY { modulus } => vec![("modulus", modulus)],
            ElementKind::Zero
            | ElementKind::One
            | ElementKind::EffortSensor
            | ElementKind::FlowSensor
            | ElementKind::DisplacementSensor
            | ElementKind::MomentumSensor => vec![],
        }
    }

    /// The laws of the element, to rewrite in place.
    pub(crate) fn laws_mut(&mut self) -> Vec<&mut Law> {
        match self {
            ElementKind::R(RLaw::Both { effort, flow }) => vec![effort, flow],
            ElementKind::Se { effort: law }
            | ElementKind::MSe { effort: law }
            | ElementKind::Sf { flow: law }
            | ElementKind::MSf { flow: law }
            | ElementKind::C(CLaw::Compliance(law) | CLaw::Stiffness(law) | CLaw::Effort(law))
            | ElementKind::I(ILaw::Inertance(law) | ILaw::Flow(law))
            | ElementKind::R(RLaw::Resistance(law) | RLaw::Effort(law) | RLaw::Flow(law))
            | ElementKind::TF { modulus: law }
            | ElementKind::MTF { modulus: law }
            | ElementKind::GY { modulus: law }
            | ElementKind::MGY { modulus: law } => vec![law],
            _ => vec![],
        }
    }

    /// How the laws of a kind whose law is a variant (`R`, `C`, `I`) are
    /// written inside its brackets, `…` standing for an expression; `None`
    /// for the other kinds.
    pub(crate) fn law_forms(type_name: &str) -> Option<&'static [&'static str]> {
        match type_name {
            "R" => Some(&[
                "Resistance(\"…\")",
                "Effort(\"…\")",
                "Flow(\"…\")",
                "Both(effort: \"…\", flow: \"…\")",
            ]),
            "C" => Some(&["Compliance(\"…\")", "Stiffness(\"…\")", "Effort(\"…\")"]),
            "I" => Some(&["Inertance(\"…\")", "Flow(\"…\")"]),
            _ => None,
        }
    }

    /// The state this element adds, as (prefix, kind): `q` for C and displacement
    /// sensors, `p` for I and momentum sensors. Storage in derivative causality
    /// loses its state; that is decided later, by causality.
    pub fn state_prefix(&self) -> Option<&'static str> {
        match self {
            ElementKind::C(_) | ElementKind::DisplacementSensor => Some("q"),
            ElementKind::I(_) | ElementKind::MomentumSensor => Some("p"),
            _ => None,
        }
    }
}

/// Which end of a bond.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum End {
    /// The element the bond starts at (power leaves it).
    From,
    /// The element the bond points to (power enters it).
    To,
}

impl End {
    /// The other end.
    pub fn other(self) -> End {
        match self {
            End::From => End::To,
            End::To => End::From,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The place of a law among its kind's forms; a new law does not compile
    /// here until it is placed (and listed in [`ElementKind::law_forms`]).
    fn place(kind: &ElementKind) -> Option<usize> {
        Some(match kind {
            ElementKind::R(law) => match law {
                RLaw::Resistance(_) => 0,
                RLaw::Effort(_) => 1,
                RLaw::Flow(_) => 2,
                RLaw::Both { .. } => 3,
            },
            ElementKind::C(law) => match law {
                CLaw::Compliance(_) => 0,
                CLaw::Stiffness(_) => 1,
                CLaw::Effort(_) => 2,
            },
            ElementKind::I(law) => match law {
                ILaw::Inertance(_) => 0,
                ILaw::Flow(_) => 1,
            },
            _ => return None,
        })
    }

    #[test]
    fn the_law_forms_are_every_law_of_their_kind_in_order() {
        for (kind, count) in [("R", 4), ("C", 3), ("I", 2)] {
            let forms = ElementKind::law_forms(kind).unwrap();
            assert_eq!(forms.len(), count, "{kind}");
            for (i, form) in forms.iter().enumerate() {
                let text = format!("{kind}({})", form.replace('…', "x"));
                let parsed: ElementKind = ron::from_str(&text).unwrap();
                assert_eq!(place(&parsed), Some(i), "{text}");
            }
        }
        assert!(ElementKind::law_forms("Se").is_none());
    }
}
