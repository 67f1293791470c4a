//! Components: bond graphs with named external ports, instantiated any number
//! of times in a model (or in another component) and flattened into one plain
//! [`BondGraph`] before causality is assigned.
//!
//! A component is a bond graph of its own (its *body*: elements, bonds,
//! parameters, initial values) with
//! - **power ports**: a name, the element of the body an outside bond
//!   attaches to (usually a junction), and the direction power crosses it,
//!   [`Power::In`] (the outside bond points into the component) or
//!   [`Power::Out`];
//! - **signal ports**: the inputs of its body; an instance binds each to an
//!   expression of the enclosing model (a sensor's signal, a state, `t`), which
//!   is how modulated elements inside read the outside;
//! - **parameters**, with default values an instance can override by a number
//!   or by an expression of the enclosing model's names.
//!
//! # Names
//!
//! Flattening prefixes every name of an instance with the instance's name and
//! `_`: element `spring` of instance `stage2` is `stage2_spring`, its state
//! `q_stage2_spring`, a parameter `k` of it `stage2_k` (unless the instance
//! binds `k` to an expression), a sensor `x` the signal `stage2_x`. Nested
//! instances repeat the rule (`car_front_spring`). The names stay identifiers, so they
//! are valid as they are in expressions, JSON and LaTeX (`q_{stage2,spring}`).
//! Inside a component, laws use the component's own names only; `q_NAME` and
//! `p_NAME` always name a state.
//!
//! ```
//! use std::sync::Arc;
//! use bondgraph::prelude::*;
//! use bondgraph::model::compose::{Component, Power};
//!
//! // A mass on a spring to the ground, with a port for a force on the mass.
//! let mut body = BondGraph::new("mass_on_spring");
//! body.parameter("m", 1.0)?;
//! body.parameter("k", 4.0)?;
//! body.add("v", ElementKind::One)?;
//! body.add("mass", ElementKind::inertance("m"))?;
//! body.add("spring", ElementKind::stiffness("k"))?;
//! body.bond("v", "mass")?;
//! body.bond("v", "spring")?;
//! let mut part = Component::new(body);
//! part.port("push", "v", Power::In)?;
//! let part = Arc::new(part);
//!
//! let mut model = BondGraph::new("pushed");
//! model.add("force", ElementKind::se("2"))?;
//! let mut model = Component::new(model);
//! model.instance("a", &part)?.set("m", 3.0)?;
//! model.connect("force", "a.push")?;
//!
//! let eq = Equations::derive(&model.flatten()?)?;
//! assert!(eq.to_text().contains("d/dt p_a_mass = 2 - a_k * q_a_spring"));
//! # Ok::<(), bondgraph::Error>(())
//! ```

mod flatten;
pub mod library;
mod rename;

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::{BondGraph, End, check_identifier};
use crate::error::{Error, Result};

/// Which way power crosses a port, seen from the component.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Power {
    /// Power enters: the outside bond points into the component.
    In,
    /// Power leaves: the outside bond points away from the component.
    Out,
}

impl Power {
    /// `into` or `out of`, for messages.
    pub(crate) fn words(self) -> &'static str {
        match self {
            Power::In => "into",
            Power::Out => "out of",
        }
    }
}

/// Where a port or a bond end attaches: an element, or a port of an instance,
/// written `instance.port`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Terminal {
    /// An element of the component (or model) itself.
    Element(String),
    /// A power port of one of its instances.
    Port {
        /// The instance.
        instance: String,
        /// Its port.
        port: String,
    },
}

impl Terminal {
    /// `stage1.right` is a port of an instance, anything else an element.
    pub fn parse(text: &str) -> Terminal {
        match text.split_once('.') {
            Some((instance, port)) => Terminal::Port {
                instance: instance.to_string(),
                port: port.to_string(),
            },
            None => Terminal::Element(text.to_string()),
        }
    }
}

impl std::fmt::Display for Terminal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Terminal::Element(name) => f.write_str(name),
            Terminal::Port { instance, port } => write!(f, "{instance}.{port}"),
        }
    }
}

/// A power port of a component.
#[derive(Debug, Clone, PartialEq)]
pub struct Port {
    /// Its name, used from outside as `instance.NAME`.
    pub name: String,
    /// What it attaches to inside: an element, or a port of an instance (so
    /// that a component passes on a port of a part).
    pub at: Terminal,
    /// Which way power crosses it.
    pub power: Power,
}

/// What an instance gives a parameter or a signal port of its component.
#[derive(Debug, Clone, PartialEq)]
pub enum Override {
    /// A value: the instance keeps the parameter, with this value.
    Value(f64),
    /// An expression of the enclosing model's names, written in place of the
    /// parameter or signal wherever the component uses it.
    Expr(String),
}

impl From<f64> for Override {
    fn from(v: f64) -> Self {
        Override::Value(v)
    }
}

impl From<&str> for Override {
    fn from(text: &str) -> Self {
        Override::Expr(text.to_string())
    }
}

impl From<String> for Override {
    fn from(text: String) -> Self {
        Override::Expr(text)
    }
}

/// One use of a component in a model or in another component.
#[derive(Debug, Clone)]
pub struct Instance {
    /// Its name, the prefix of its elements' names.
    pub name: String,
    /// The component it instantiates.
    pub component: Arc<Component>,
    /// Parameters and signal ports given by this instance, in the order given.
    pub overrides: Vec<(String, Override)>,
}

impl Instance {
    /// Gives a parameter a value or an expression, or binds a signal port
    /// (an input of the component) to an expression.
    ///
    /// # Errors
    /// [`Error::UnknownOverride`] when the component has no parameter or input of
    /// that name, [`Error::DuplicateName`] when given twice.
    pub fn set(&mut self, name: &str, value: impl Into<Override>) -> Result<&mut Self> {
        let body = &self.component.body;
        let known = body.parameters().iter().any(|(p, _)| p == name)
            || body.inputs().iter().any(|(u, _)| u == name);
        if !known {
            return Err(Error::UnknownOverride {
                instance: self.name.clone(),
                component: body.name().to_string(),
                parameter: name.to_string(),
            });
        }
        if self.overrides.iter().any(|(n, _)| n == name) {
            return Err(Error::DuplicateName {
                what: "override",
                name: name.to_string(),
            });
        }
        self.overrides.push((name.to_string(), value.into()));
        Ok(self)
    }
}

/// A bond with a port at one end at least.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Connection {
    pub name: Option<String>,
    pub from: Terminal,
    pub to: Terminal,
    pub effort_by: Option<End>,
}

/// A bond graph with ports, parts (instances of other components) and the
/// bonds that connect them. A model built of parts is a component too: its
/// [`Component::flatten`] is the plain bond graph to derive.
#[derive(Debug, Clone)]
pub struct Component {
    body: BondGraph,
    ports: Vec<Port>,
    instances: Vec<Instance>,
    /// The instances' names, to refuse a second one quickly.
    instance_names: rustc_hash::FxHashSet<String>,
    connections: Vec<Connection>,
}

impl Component {
    /// A component with this body and no ports or parts yet; its name is the
    /// body's.
    pub fn new(body: BondGraph) -> Self {
        Component {
            body,
            ports: Vec::new(),
            instances: Vec::new(),
            instance_names: Default::default(),
            connections: Vec::new(),
        }
    }

    /// The component's name.
    pub fn name(&self) -> &str {
        self.body.name()
    }

    /// Its own elements, bonds, parameters, inputs (signal ports) and initial
    /// values.
    pub fn body(&self) -> &BondGraph {
        &self.body
    }

    /// The body, to add to it.
    pub fn body_mut(&mut self) -> &mut BondGraph {
        &mut self.body
    }

    /// Its power ports.
    pub fn ports(&self) -> &[Port] {
        &self.ports
    }

    /// Its parts.
    pub fn instances(&self) -> &[Instance] {
        &self.instances
    }

    /// Adds a power port attached to `at`: an element of the body, or a port
    /// of an instance (`part.port`), checked when flattened.
    ///
    /// # Errors
    /// [`Error::InvalidName`] unless the name is an identifier,
    /// [`Error::DuplicateName`] when the component has a port of that name.
    pub fn port(&mut self, name: &str, at: &str, power: Power) -> Result<()> {
        check_identifier(name)?;
        if self.ports.iter().any(|p| p.name == name) {
            return Err(Error::DuplicateName {
                what: "port",
                name: name.to_string(),
            });
        }
        self.ports.push(Port {
            name: name.to_string(),
            at: Terminal::parse(at),
            power,
        });
        Ok(())
    }

    /// Adds an instance of `component`; returns it, to override its
    /// parameters.
    ///
    /// # Errors
    /// [`Error::InvalidName`] or [`Error::ReservedName`], and
    /// [`Error::DuplicateName`] when an instance has that name.
    pub fn instance(&mut self, name: &str, component: &Arc<Component>) -> Result<&mut Instance> {
        check_identifier(name)?;
        if !self.instance_names.insert(name.to_string()) {
            return Err(Error::DuplicateName {
                what: "instance",
                name: name.to_string(),
            });
        }
        self.instances.push(Instance {
            name: name.to_string(),
            component: Arc::clone(component),
            overrides: Vec::new(),
        });
        Ok(self.instances.last_mut().expect("just pushed"))
    }

    /// A bond from `from` to `to` (the direction of positive power), each an
    /// element of the body or a port of an instance (`stage1.right`). A bond
    /// between two elements goes into the body at once, with its errors.
    ///
    /// # Errors
    /// [`BondGraph::bond`]'s, for a bond between two elements; the others are
    /// checked when flattened.
    pub fn connect(&mut self, from: &str, to: &str) -> Result<()> {
        self.connection(None, from, to, None)
    }

    /// A bond with a port at either end, or none (as [`Component::connect`]),
    /// optionally named and with fixed causality.
    pub(crate) fn connection(
        &mut self,
        name: Option<&str>,
        from: &str,
        to: &str,
        effort_by: Option<End>,
    ) -> Result<()> {
        let (from, to) = (Terminal::parse(from), Terminal::parse(to));
        if let (Terminal::Element(a), Terminal::Element(b)) = (&from, &to) {
            let id = match name {
                Some(name) => self.body.bond_named(name, a, b)?,
                None => self.body.bond(a, b)?,
            };
            if let Some(end) = effort_by {
                self.body.fix_causality(id, end)?;
            }
            return Ok(());
        }
        self.connections.push(Connection {
            name: name.map(str::to_string),
            from,
            to,
            effort_by,
        });
        Ok(())
    }

    /// The plain bond graph: the body as it is, every instance's elements,
    /// bonds, parameters and initial values under its prefix, and the
    /// connections as bonds between the elements the ports attach to.
    ///
    /// # Errors
    /// [`Error::PortUnconnected`], [`Error::PortConnectedTwice`],
    /// [`Error::UnknownPort`], [`Error::UnknownInstance`],
    /// [`Error::PortDirection`], and the builder's errors for the flattened
    /// names (a name given twice); errors inside an instance come wrapped in
    /// [`Error::InInstance`] with its path.
    pub fn flatten(&self) -> Result<BondGraph> {
        flatten::flatten(self)
    }
}

/// Where an instance's elements are in a flattened graph, for drawing it as
/// a cluster and for finding an element's instance.
#[derive(Debug, Clone, PartialEq)]
pub struct InstanceSpan {
    /// The instance's prefix without the last `_` (`car_front`).
    pub path: String,
    /// The component it instantiates.
    pub component: String,
    /// Its elements, its parts' included, by index in the graph.
    pub elements: std::ops::Range<usize>,
}
