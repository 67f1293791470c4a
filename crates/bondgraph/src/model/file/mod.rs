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

mod compose;
mod layout;
mod text;

pub use text::text_from_bytes;

use layout::{Entry, Layout, Str};

use super::compose::Power;
use super::{BondGraph, Element, ElementKind, End, Law};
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

/// The content of a model file. A model with `ports` is a component other
/// models can instantiate; its file may start with `Component(` instead of
/// `Model(`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Model", deny_unknown_fields)]
pub struct ModelFile {
    /// The model's name.
    pub name: String,
    /// Parameter values, in the order written.
    #[serde(default, with = "ordered_map")]
    pub parameters: Vec<(String, f64)>,
    /// Inputs, each optionally with an expression of `t`; in a component,
    /// its signal ports.
    #[serde(default, with = "ordered_map")]
    pub inputs: Vec<(String, Option<String>)>,
    /// Components defined in the file, for its instances.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub components: Vec<ModelFile>,
    /// Component files, relative to the file's folder.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub include: Vec<String>,
    /// Instances of components.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub instances: Vec<InstanceSpec>,
    /// The elements.
    #[serde(default)]
    pub elements: Vec<Element>,
    /// The bonds; an end written `instance.port` is a port of an instance.
    #[serde(default)]
    pub bonds: Vec<BondSpec>,
    /// The power ports, when the model is a component.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ports: Vec<PortSpec>,
    /// Initial values of states.
    #[serde(default, with = "ordered_map")]
    pub initial: Vec<(String, f64)>,
}

/// An instance as written in a file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstanceSpec {
    /// The instance's name, the prefix of its names.
    pub name: String,
    /// The component: one defined in the file, in an included file, or in
    /// the library.
    pub component: String,
    /// Parameter values (numbers) or expressions of the model's names.
    #[serde(default, with = "ordered_map", skip_serializing_if = "Vec::is_empty")]
    pub parameters: Vec<(String, OverrideSpec)>,
    /// Signal ports bound to expressions of the model's names.
    #[serde(default, with = "ordered_map", skip_serializing_if = "Vec::is_empty")]
    pub signals: Vec<(String, String)>,
}

/// A parameter's value for an instance: a number or an expression.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum OverrideSpec {
    /// A value of the instance's own parameter.
    Number(f64),
    /// An expression of the enclosing model's names, in place of the parameter.
    Expr(String),
}

/// A power port as written in a file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PortSpec {
    /// The port's name.
    pub name: String,
    /// The element it attaches to, or a port of an instance (`part.port`).
    pub element: String,
    /// Which way power crosses it.
    pub power: Power,
}

fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

impl ModelFile {
    /// Parses RON text.
    ///
    /// # Errors
    /// [`Error::Ron`] with line and column when the text is not valid RON or does
    /// not fit the format; where the reader's words would puzzle (a number
    /// where a law or an expression's string belongs), the message says what
    /// to write instead.
    pub fn parse(text: &str) -> Result<ModelFile> {
        ron_options().from_str(text).or_else(|e| match &e.code {
            // A component file opens with `Component(`: read it as the unnamed
            // struct it is, blanked out so that every position stays.
            ron::Error::ExpectedDifferentStructName { found, .. } if found == "Component" => {
                let at = offset(text, e.span.start.line, e.span.start.col);
                match text.get(at..at + found.len()) {
                    Some("Component") => {
                        let blanked = format!(
                            "{}{}{}",
                            &text[..at],
                            " ".repeat(found.len()),
                            &text[at + found.len()..]
                        );
                        ron_options()
                            .from_str(&blanked)
                            .map_err(|e| reader_error(&blanked, e))
                    }
                    _ => Err(reader_error(text, e)),
                }
            }
            _ => Err(reader_error(text, e)),
        })
    }

    /// Builds the model, its instances flattened ([`crate::model::compose`]).
    /// Included component files cannot be found from text alone: use
    /// [`ModelFile::build_in`].
    ///
    /// # Errors
    /// The builder's errors ([`BondGraph::add`], [`BondGraph::bond`], …) and
    /// the components' ([`crate::model::compose::Component::flatten`]).
    pub fn build(&self) -> Result<BondGraph> {
        compose::build(self, None)
    }

    /// As [`ModelFile::build`], with included files found relative to `folder`
    /// (the model file's).
    ///
    /// # Errors
    /// As [`ModelFile::build`], and [`Error::ComponentFile`] for an included
    /// file that cannot be read, [`Error::InFile`] around errors inside one.
    pub fn build_in(&self, folder: &std::path::Path) -> Result<BondGraph> {
        compose::build(self, Some(folder))
    }

    /// The body of the file: its own parameters, inputs, elements and the
    /// bonds between them, with bonds reaching ports left to `connect`.
    fn body(&self, connect: &mut dyn FnMut(&BondSpec, String) -> Result<()>) -> Result<BondGraph> {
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
        for (i, b) in self.bonds.iter().enumerate() {
            if b.from.contains('.') || b.to.contains('.') {
                // Named by its place, as bonds between elements are.
                connect(b, b.name.clone().unwrap_or_else(|| format!("b{}", i + 1)))?;
                continue;
            }
            let id = match &b.name {
                Some(name) => g.bond_named(name, &b.from, &b.to)?,
                None => g.bond_named(&format!("b{}", i + 1), &b.from, &b.to)?,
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
            components: Vec::new(),
            include: Vec::new(),
            instances: Vec::new(),
            ports: Vec::new(),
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

/// The reader's error at its line and column, with a hint where its words
/// would puzzle.
fn reader_error(text: &str, e: ron::error::SpannedError) -> Error {
    let (line, column) = (e.span.start.line, e.span.start.col);
    match hint(text, offset(text, line, column), &e.code) {
        Some((at, message)) => {
            let (line, column) = line_column(text, at);
            Error::Ron {
                line,
                column,
                message,
            }
        }
        None => Error::Ron {
            line,
            column,
            message: e.code.to_string(),
        },
    }
}

/// The component of a library file.
pub(crate) fn component_of(spec: &ModelFile) -> Result<std::sync::Arc<super::compose::Component>> {
    compose::component_of(spec)
}

/// What to write instead, for the reader errors that a newcomer meets (a law
/// or an expression written as a bare number), with where the culprit starts.
fn hint(text: &str, at: usize, code: &ron::Error) -> Option<(usize, String)> {
    let (found, at) = layout::token_at(text, at)?;
    let frames = layout::frames_at(text, at);
    let shown = if found.is_empty() || found.starts_with(['(', ')', '[', ']', '{', '}', ':', ',']) {
        "…"
    } else {
        found
    };
    match code {
        ron::Error::SuggestRawIdentifier(_)
        | ron::Error::InvalidIdentifier(_)
        | ron::Error::ExpectedIdentifier => {
            // `kind: R(2.0)`: inside the brackets of an element kind whose law
            // is a variant.
            let [.., outer, inner] = frames.as_slice() else {
                return None;
            };
            let kind = inner.owner.filter(|_| outer.key == Some("kind"))?;
            let forms = ElementKind::law_forms(kind)?;
            let written: Vec<String> = forms
                .iter()
                .enumerate()
                .map(|(i, form)| {
                    let form = if i == 0 {
                        form.replace('…', shown)
                    } else {
                        form.to_string()
                    };
                    format!("`{kind}({form})`")
                })
                .collect();
            let (last, rest) = written.split_last()?;
            Some((
                at,
                format!("`{kind}` takes a law: {} or {last}", rest.join(", ")),
            ))
        }
        ron::Error::ExpectedString => {
            let expression = frames.iter().any(|f| f.key == Some("kind"))
                || frames.first().and_then(|f| f.key) == Some("inputs");
            let what = if expression { "the expression" } else { "it" };
            Some((at, format!("write {what} as a string: \"{shown}\"")))
        }
        _ => None,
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

    /// As [`BondGraph::from_ron`], for the text of a file in `folder`, where
    /// the component files it includes are found.
    ///
    /// # Errors
    /// As [`BondGraph::from_ron`] and [`ModelFile::build_in`].
    pub fn from_ron_in(text: &str, folder: &std::path::Path) -> Result<BondGraph> {
        ModelFile::parse(text)?
            .build_in(folder)
            .map_err(|e| locate(text, e))
    }

    /// The model as RON text.
    pub fn to_ron(&self) -> String {
        ModelFile::from_model(self).to_ron()
    }
}

impl ElementKind {
    /// Reads an element kind as a model file writes it after `kind:`
    /// (`One`, `Se(effort: "V")`, `I(Inertance("m"))`), for programs that take
    /// kinds as text.
    ///
    /// # Errors
    /// [`Error::Ron`] with the line and column in `text`.
    pub fn from_ron(text: &str) -> Result<ElementKind> {
        ron_options().from_str(text).map_err(|e| Error::Ron {
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        })
    }
}

/// The text of an expression law, with the element's locals (placeholders in
/// the arena) written as the plain names text laws use.
pub(crate) fn law_text(arena: &mut Arena, e: ExprId) -> String {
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
///
/// The place is the definition the error is about, found by reading the
/// file's structure: an element's entry in `elements` (its name), a bond's own
/// entry in `bonds`, a parameter, input or initial value by its key in its
/// map, and inside an expression the offending text itself.
pub fn locate(text: &str, error: Error) -> Error {
    let Ok(file) = ModelFile::parse(text) else {
        return error;
    };
    let places = Places::new(&file, text);
    let (offset, error) = match places.of(&error) {
        Some(at) => (Some(at), error),
        // An error about a flattened name is shown at its instance.
        None => match places.instance_of(&error) {
            Some((at, instance)) => (
                Some(at),
                Error::InInstance {
                    path: vec![instance.name.clone()],
                    component: instance.component.clone(),
                    error: Box::new(error),
                },
            ),
            None => (None, error),
        },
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

/// The typed content of a file beside where each part of it is written.
struct Places<'a> {
    file: &'a ModelFile,
    text: &'a str,
    layout: Layout,
}

impl<'a> Places<'a> {
    fn new(file: &'a ModelFile, text: &'a str) -> Self {
        Places {
            file,
            text,
            layout: Layout::scan(text),
        }
    }

    /// The instance an error about a flattened name is inside (the one
    /// whose prefix the name has), and where its entry is.
    fn instance_of(&self, error: &Error) -> Option<(usize, &'a InstanceSpec)> {
        let name = match error {
            Error::InExpression { element, .. }
            | Error::PortCount { element, .. }
            | Error::BondDirection { element, .. }
            | Error::NonlinearDerivative { element }
            | Error::NoInputDerivative { element, .. }
            | Error::SelfBond { element } => element,
            Error::CausalConflict { conflicts } => &conflicts.first()?.at,
            Error::DuplicateName { name, .. } | Error::UnknownName { name, .. } => name,
            _ => return None,
        };
        let bare = name.split_once('_').map_or(name.as_str(), |(_, rest)| rest);
        let (i, instance) = self.file.instances.iter().enumerate().find(|(_, inst)| {
            [name.as_str(), bare].iter().any(|n| {
                n.strip_prefix(inst.name.as_str())
                    .is_some_and(|r| r.starts_with('_'))
            })
        })?;
        Some((self.instance(i)?, instance))
    }

    /// The name in the entry of the `i`-th instance.
    fn instance(&self, i: usize) -> Option<usize> {
        self.layout.instances.get(i)?.string("name").map(|s| s.at)
    }

    fn instance_named(&self, name: &str) -> Option<usize> {
        self.instance(self.file.instances.iter().position(|i| i.name == name)?)
    }

    /// The `n`-th end of a bond written `end` (`stage1.right`).
    fn bond_end_written(&self, end: &str, n: usize) -> Option<usize> {
        self.file
            .bonds
            .iter()
            .zip(&self.layout.bonds)
            .flat_map(|(b, item)| {
                [("from", &b.from), ("to", &b.to)]
                    .into_iter()
                    .filter(|(_, e)| e.as_str() == end)
                    .filter_map(|(field, _)| item.string(field).map(|s| s.at))
            })
            .nth(n)
    }

    /// A string written `"name"` inside field `key` of the `i`-th instance.
    fn in_instance(&self, i: usize, key: &str, name: &str) -> Option<usize> {
        let item = self.layout.instances.get(i)?;
        item.strings_in(key, key)
            .find(|s| self.text.get(s.content..s.content_end) == Some(name))
            .map(|s| s.at)
    }

    /// The byte offset in the text that `error` is about.
    fn of(&self, error: &Error) -> Option<usize> {
        match error {
            Error::InExpression {
                element,
                field,
                error: inner,
                ..
            } => {
                let string = self.expression(element, field)?;
                let within = match inner.as_ref() {
                    symbolic::Error::Syntax { span, .. } => span.start,
                    _ => 0,
                };
                Some(string.offset_of(self.text, within))
            }
            Error::DuplicateName { what, name } => self.duplicate(what, name),
            Error::InvalidName { name } | Error::ReservedName { name } => self
                .parameter(name)
                .or_else(|| self.input(name))
                .or_else(|| self.element(name)),
            Error::NonFinite { name } => self.parameter(name).or_else(|| self.initial(name)),
            Error::UnknownName {
                what: "state",
                name,
            }
            | Error::DerivativeState { state: name, .. } => self.initial(name),
            Error::InputWithoutValue { input } => self.input(input),
            Error::UnknownElement { name } => self.bond_end_named(name),
            Error::SelfBond { element } => {
                let i = self
                    .file
                    .bonds
                    .iter()
                    .position(|b| b.from == *element && b.to == *element)?;
                Some(self.layout.bonds.get(i)?.at)
            }
            Error::BondDirection { bond, .. } => {
                let i = self.bond_names().position(|n| n == *bond)?;
                Some(self.layout.bonds.get(i)?.at)
            }
            Error::PortCount { element, .. }
            | Error::NonlinearDerivative { element }
            | Error::NoInputDerivative { element, .. } => self.element(element),
            Error::CausalConflict { conflicts } => self.element(&conflicts.first()?.at),
            Error::UnknownComponent { name, .. } => {
                let i = self
                    .file
                    .instances
                    .iter()
                    .position(|i| i.component == *name)?;
                self.layout
                    .instances
                    .get(i)?
                    .string("component")
                    .map(|s| s.at)
            }
            Error::UnknownOverride {
                instance,
                parameter,
                ..
            } => {
                let i = self
                    .file
                    .instances
                    .iter()
                    .position(|i| i.name == *instance)?;
                self.in_instance(i, "parameters", parameter)
                    .or_else(|| self.in_instance(i, "signals", parameter))
            }
            Error::PortUnconnected { instance, .. } => self.instance_named(instance),
            Error::InInstance { path, .. } => self.instance_named(path.first()?),
            Error::PortConnectedTwice { instance, port } => {
                self.bond_end_written(&format!("{instance}.{port}"), 1)
            }
            Error::UnknownPort { instance, port, .. }
            | Error::PortDirection { instance, port, .. } => {
                let written = format!("{instance}.{port}");
                self.bond_end_written(&written, 0).or_else(|| {
                    let i = self.file.ports.iter().position(|p| p.element == written)?;
                    self.layout.ports.get(i)?.string("element").map(|s| s.at)
                })
            }
            Error::UnknownInstance { name } => self
                .file
                .bonds
                .iter()
                .flat_map(|b| [&b.from, &b.to])
                .find(|e| e.split_once('.').is_some_and(|(i, _)| i == name))
                .and_then(|e| self.bond_end_written(e, 0)),
            Error::ComponentFile { path, .. } => self
                .layout
                .include
                .iter()
                .find(|s| self.text.get(s.string.content..s.string.content_end) == Some(path))
                .map(|s| s.string.at),
            _ => None,
        }
    }

    /// The key of `name` in a map section.
    fn key<V>(pairs: &[(String, V)], entries: &[Entry], name: &str) -> Option<usize> {
        let i = pairs.iter().position(|(n, _)| n == name)?;
        Some(entries.get(i)?.key.at)
    }

    fn parameter(&self, name: &str) -> Option<usize> {
        Self::key(&self.file.parameters, &self.layout.parameters, name)
    }

    fn input(&self, name: &str) -> Option<usize> {
        Self::key(&self.file.inputs, &self.layout.inputs, name)
    }

    fn initial(&self, name: &str) -> Option<usize> {
        Self::key(&self.file.initial, &self.layout.initial, name)
    }

    /// The name in the entries of the elements called `name`, in order.
    fn elements_named<'s>(&'s self, name: &'s str) -> impl Iterator<Item = usize> + 's {
        self.file
            .elements
            .iter()
            .zip(&self.layout.elements)
            .filter(move |(el, _)| el.name == name)
            .filter_map(|(_, item)| item.string("name").map(|s| s.at))
    }

    fn element(&self, name: &str) -> Option<usize> {
        self.elements_named(name).next()
    }

    /// Each bond's name: the one written, or `b1`, `b2`, … by its place, as
    /// [`ModelFile::build`] names them.
    fn bond_names(&self) -> impl Iterator<Item = String> + '_ {
        self.file
            .bonds
            .iter()
            .enumerate()
            .map(|(i, b)| match &b.name {
                Some(name) => name.clone(),
                None => format!("b{}", i + 1),
            })
    }

    /// The first `from` or `to` of a bond that names `element`.
    fn bond_end_named(&self, element: &str) -> Option<usize> {
        self.file
            .bonds
            .iter()
            .zip(&self.layout.bonds)
            .find_map(|(b, item)| {
                let end = if b.from == element { "from" } else { "to" };
                (b.from == element || b.to == element)
                    .then(|| item.string(end).map(|s| s.at))
                    .flatten()
            })
    }

    /// The second definition of a name given twice.
    fn duplicate(&self, what: &str, name: &str) -> Option<usize> {
        match what {
            "element" => self.elements_named(name).nth(1),
            "bond" => {
                let i = self
                    .bond_names()
                    .enumerate()
                    .filter(|(_, n)| n == name)
                    .nth(1)?
                    .0;
                let item = self.layout.bonds.get(i)?;
                Some(item.string("name").map_or(item.at, |s| s.at))
            }
            // A parameter, state, signal or input named alike, in the order
            // the derivation meets them.
            _ => {
                let defines = |el: &Element| {
                    let state = el.kind.state_prefix().map(|p| format!("{p}_{}", el.name));
                    state.as_deref() == Some(name) || (el.kind.is_sensor() && el.name == name)
                };
                let states = self
                    .file
                    .elements
                    .iter()
                    .zip(&self.layout.elements)
                    .filter(|(el, _)| defines(el))
                    .filter_map(|(_, item)| item.string("name").map(|s| s.at));
                self.parameter(name)
                    .into_iter()
                    .chain(states)
                    .chain(self.input(name))
                    .nth(1)
            }
        }
    }

    /// The string of an expression: an input's value (field `value`) or one
    /// of an element's laws.
    fn expression(&self, owner: &str, field: &str) -> Option<Str> {
        if field == "value" {
            let i = self.file.inputs.iter().position(|(n, _)| n == owner)?;
            return self.layout.inputs.get(i)?.strings.first().map(|s| s.string);
        }
        let i = self.file.elements.iter().position(|el| el.name == owner)?;
        let item = self.layout.elements.get(i)?;
        // A law is written once per field: the first string is the one.
        item.strings_in("kind", field).next()
    }
}

/// The byte offset in `text` of byte `decoded` of the value of the string
/// literal that starts at `at` (its opening quote, or the `r` of a raw string),
/// each escape (`\n`, `\u{56}`) counted as the bytes it stands for: where an
/// error at that place of the value is shown. None when no string starts at `at`.
pub fn offset_in_string(text: &str, at: usize, decoded: usize) -> Option<usize> {
    Str::at(text, at).map(|(string, _)| string.offset_of(text, decoded))
}

/// Byte offset of the first `"needle"` at or after `from`.
pub fn find_quoted(text: &str, needle: &str, from: usize) -> Option<usize> {
    let quoted = format!("\"{needle}\"");
    text.get(from..)?.find(&quoted).map(|i| i + from)
}

/// The byte offset of a 1-based line and column (in characters), the end of
/// the text when it has no such place.
fn offset(text: &str, line: usize, column: usize) -> usize {
    let mut start = 0;
    for _ in 1..line {
        match text[start..].find('\n') {
            Some(i) => start += i + 1,
            None => return text.len(),
        }
    }
    text[start..]
        .char_indices()
        .nth(column.saturating_sub(1))
        .map_or(text.len(), |(i, _)| start + i)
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
