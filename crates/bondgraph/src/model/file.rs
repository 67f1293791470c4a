//! RON model files: reading with 1-based line and column in every error, writing
//! back. The format is documented in `docs/model-format.md`.
//!
//! ```ron
//! Model(
//!     name: "mass-spring-damper",
//!     parameters: { "m": 2.0, "k": 50.0, "b": 3.0 },
//!     inputs: { "F": "sin(t)" },
//!     elements: [
//!         (name: "force", kind: Se(effort: "F")),
//!         (name: "v", kind: One),
//!         (name: "mass", kind: I(Inertance("m"))),
//!         (name: "spring", kind: C(Stiffness("k"))),
//!         (name: "damper", kind: R(Resistance("b"))),
//!     ],
//!     bonds: [
//!         (from: "force", to: "v"),
//!         (from: "v", to: "mass"),
//!         (from: "v", to: "spring"),
//!         (from: "v", to: "damper"),
//!     ],
//!     initial: { "q_spring": 0.1 },
//! )
//! ```

use std::fmt;
use std::marker::PhantomData;

use serde::de::{MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::{BondGraph, Element, End, Law};
use crate::error::{Error, Result};
use symbolic::{Arena, ExprId, SymbolKind};

/// A bond as written in a file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BondSpec {
    /// The element power leaves.
    pub from: String,
    /// The element power enters.
    pub to: String,
    /// Optional name (`b1`, `b2`, … by default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Optional fixed causality: the end that sets the effort.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub effort_by: Option<End>,
}

/// The content of a model file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Model", deny_unknown_fields)]
pub struct ModelFile {
    /// The model's name.
    pub name: String,
    /// Parameter values, in the order written.
    #[serde(default, with = "ordered_map")]
    pub parameters: Vec<(String, f64)>,
    /// Inputs, each optionally with an expression of `t`.
    #[serde(default, with = "ordered_map")]
    pub inputs: Vec<(String, Option<String>)>,
    /// The elements.
    pub elements: Vec<Element>,
    /// The bonds.
    pub bonds: Vec<BondSpec>,
    /// Initial values of states.
    #[serde(default, with = "ordered_map")]
    pub initial: Vec<(String, f64)>,
}

fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

impl ModelFile {
    /// Parses RON text.
    ///
    /// # Errors
    /// [`Error::Ron`] with line and column when the text is not valid RON or does
    /// not fit the format.
    pub fn parse(text: &str) -> Result<ModelFile> {
        ron_options().from_str(text).map_err(|e| Error::Ron {
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        })
    }

    /// Builds the model.
    ///
    /// # Errors
    /// The builder's errors ([`BondGraph::add`], [`BondGraph::bond`], …).
    pub fn build(&self) -> Result<BondGraph> {
        let mut g = BondGraph::new(&self.name);
        for (name, value) in &self.parameters {
            g.parameter(name, *value)?;
        }
        for (name, value) in &self.inputs {
            g.input(name, value.as_deref())?;
        }
        for el in &self.elements {
            g.add(&el.name, el.kind.clone())?;
        }
        for b in &self.bonds {
            let id = match &b.name {
                Some(name) => g.bond_named(name, &b.from, &b.to)?,
                None => g.bond(&b.from, &b.to)?,
            };
            if let Some(end) = b.effort_by {
                g.fix_causality(id, end)?;
            }
        }
        for (state, value) in &self.initial {
            g.initial(state, *value)?;
        }
        Ok(g)
    }

    /// The file content of a model; expression laws are written as text.
    pub fn from_model(g: &BondGraph) -> ModelFile {
        let mut arena = None;
        let mut elements: Vec<Element> = g.elements().map(|(_, e)| e.clone()).collect();
        for law in elements.iter_mut().flat_map(|e| e.kind.laws_mut()) {
            if let Law::Expr(e) = *law {
                let arena = arena.get_or_insert_with(|| g.arena().clone());
                *law = Law::Text(law_text(arena, e));
            }
        }
        ModelFile {
            name: g.name().to_string(),
            parameters: g.parameters().to_vec(),
            inputs: g.inputs().to_vec(),
            elements,
            bonds: g
                .bonds()
                .map(|(id, b)| {
                    let (from, to) = g.bond_ends(id);
                    BondSpec {
                        from: g.element(from).name.clone(),
                        to: g.element(to).name.clone(),
                        name: Some(b.name.clone()),
                        effort_by: b.effort_by,
                    }
                })
                .collect(),
            initial: g.initial_values().to_vec(),
        }
    }

    /// Pretty RON text that [`ModelFile::parse`] reads back.
    pub fn to_ron(&self) -> String {
        let pretty = ron::ser::PrettyConfig::new().struct_names(true);
        ron_options()
            .to_string_pretty(self, pretty)
            .expect("a model file always serialises")
    }
}

impl BondGraph {
    /// Reads a model from RON text. Errors carry the line and column of the text
    /// they come from ([`Error::At`]) wherever it can be found.
    ///
    /// # Errors
    /// [`Error::Ron`] for malformed RON, [`Error::At`] around model errors.
    pub fn from_ron(text: &str) -> Result<BondGraph> {
        ModelFile::parse(text)?.build().map_err(|e| locate(text, e))
    }

    /// The model as RON text.
    pub fn to_ron(&self) -> String {
        ModelFile::from_model(self).to_ron()
    }
}

/// The text of an expression law, with the element's locals (placeholders in
/// the arena) written as the plain names text laws use.
fn law_text(arena: &mut Arena, e: ExprId) -> String {
    let locals: std::collections::HashMap<ExprId, ExprId> = ["q", "p", "e", "f"]
        .into_iter()
        .filter_map(|n| {
            let placeholder = arena.lookup_placeholder(n)?;
            Some((placeholder, arena.symbol(SymbolKind::Signal, n)))
        })
        .collect();
    let e = arena.substitute(e, &locals);
    arena.to_text(e)
}

/// Wraps an error with the line and column of the file text it refers to, when
/// that text can be found; returns it unchanged otherwise.
pub fn locate(text: &str, error: Error) -> Error {
    let offset = match &error {
        Error::InExpression {
            element,
            text: expr,
            error: inner,
            ..
        } => {
            let after = find_quoted(text, element, 0).unwrap_or(0);
            find_quoted(text, expr, after)
                .or_else(|| find_quoted(text, expr, 0))
                .map(|at| {
                    let within = match inner.as_ref() {
                        symbolic::Error::Syntax { span, .. } => span.start,
                        _ => 0,
                    };
                    at + 1 + within
                })
        }
        Error::DuplicateName { name, .. } => {
            find_quoted(text, name, 0).and_then(|first| find_quoted(text, name, first + 1))
        }
        Error::UnknownElement { name }
        | Error::InvalidName { name }
        | Error::UnknownName { name, .. }
        | Error::NonFinite { name } => find_quoted(text, name, 0),
        Error::SelfBond { element }
        | Error::PortCount { element, .. }
        | Error::BondDirection { element, .. }
        | Error::NonlinearDerivative { element }
        | Error::NoInputDerivative { element, .. } => find_quoted(text, element, 0),
        Error::CausalConflict { conflicts } => {
            conflicts.first().and_then(|c| find_quoted(text, &c.at, 0))
        }
        _ => None,
    };
    match offset {
        Some(at) => {
            let (line, column) = line_column(text, at);
            Error::At {
                line,
                column,
                error: Box::new(error),
            }
        }
        None => error,
    }
}

/// Byte offset of the first `"needle"` at or after `from`.
pub fn find_quoted(text: &str, needle: &str, from: usize) -> Option<usize> {
    let quoted = format!("\"{needle}\"");
    text.get(from..)?.find(&quoted).map(|i| i + from)
}

/// 1-based line and column (in characters) of a byte offset.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// A RON map read into a vector of pairs, in the order written, so that nothing
/// is reordered and a key written twice is reported instead of silently dropped.
mod ordered_map {
    use super::*;

    pub fn serialize<S: Serializer, V: Serialize>(
        pairs: &[(String, V)],
        s: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(pairs.len()))?;
        for (k, v) in pairs {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }

    pub fn deserialize<'de, D: Deserializer<'de>, V: Deserialize<'de>>(
        d: D,
    ) -> std::result::Result<Vec<(String, V)>, D::Error> {
        struct Pairs<V>(PhantomData<V>);
        impl<'de, V: Deserialize<'de>> Visitor<'de> for Pairs<V> {
            type Value = Vec<(String, V)>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a map of names to values")
            }
            fn visit_map<A: MapAccess<'de>>(
                self,
                mut map: A,
            ) -> std::result::Result<Self::Value, A::Error> {
                let mut out: Vec<(String, V)> = Vec::new();
                while let Some((k, v)) = map.next_entry::<String, V>()? {
                    if out.iter().any(|(seen, _)| *seen == k) {
                        return Err(serde::de::Error::custom(format!("`{k}` is given twice")));
                    }
                    out.push((k, v));
                }
                Ok(out)
            }
        }
        d.deserialize_map(Pairs(PhantomData))
    }
}
