//! Flattening: each instance's body is written into the one graph under its
//! prefix, with its laws renamed, then the bonds that reach ports are tied to
//! the elements the ports attach to.

use rustc_hash::FxHashMap;

use super::rename::rename;
use super::{Component, Instance, InstanceSpan, Override, Power, Terminal};
use crate::error::{Error, Result};
use crate::model::file::law_text;
use crate::model::{BondGraph, Law};

/// A port of an emitted instance: the flat element it attaches to, its
/// direction, and how many bonds reached it so far.
struct Resolved {
    name: String,
    element: String,
    power: Power,
    uses: usize,
}

/// What each name of a component's text becomes in the flat graph.
struct Scope<'a> {
    /// The instance's prefix, `stage2_` (empty at the top).
    prefix: &'a str,
    /// Parameters and signal ports bound to expressions (already in flat
    /// names, in parentheses).
    bound: FxHashMap<&'a str, String>,
    /// The body's element names, which are never taken for states.
    elements: &'a BondGraph,
}

impl Scope<'_> {
    fn name(&self, n: &str) -> String {
        if let Some(text) = self.bound.get(n) {
            return text.clone();
        }
        if matches!(n, "t" | "q" | "p" | "e" | "f") {
            return n.to_string();
        }
        match n.split_once('_') {
            Some((kind @ ("q" | "p"), rest)) if self.elements.element_id(n).is_err() => {
                format!("{kind}_{}{rest}", self.prefix)
            }
            _ => format!("{}{n}", self.prefix),
        }
    }

    fn text(&self, text: &str) -> String {
        rename(text, &mut |n| self.name(n))
    }
}

pub(super) fn flatten(top: &Component) -> Result<BondGraph> {
    let mut g = top.body.clone();
    let scope = Scope {
        prefix: "",
        bound: FxHashMap::default(),
        elements: &top.body,
    };
    let ports = parts(&mut g, top, &scope)?;
    all_connected(top, &ports)?;
    Ok(g)
}

/// The instances of `c` and the connections between them, into `g`.
fn parts(g: &mut BondGraph, c: &Component, scope: &Scope) -> Result<Vec<Vec<Resolved>>> {
    let index: FxHashMap<&str, usize> = c
        .instances
        .iter()
        .enumerate()
        .map(|(i, inst)| (inst.name.as_str(), i))
        .collect();
    let mut ports = Vec::with_capacity(c.instances.len());
    for instance in &c.instances {
        let emitted = emit(g, instance, scope).map_err(|e| in_instance(instance, e))?;
        ports.push(emitted);
    }
    let body_bonds = c.body.bond_count();
    for (k, conn) in c.connections.iter().enumerate() {
        let name = match &conn.name {
            Some(n) => format!("{}{n}", scope.prefix),
            None if scope.prefix.is_empty() => format!("b{}", g.bond_count() + 1),
            None => format!("{}b{}", scope.prefix, body_bonds + k + 1),
        };
        let from = end(c, &index, &mut ports, scope, &conn.from, Power::Out, &name)?;
        let to = end(c, &index, &mut ports, scope, &conn.to, Power::In, &name)?;
        let id = g.bond_named(&name, &from, &to)?;
        if let Some(end) = conn.effort_by {
            g.fix_causality(id, end)?;
        }
    }
    Ok(ports)
}

/// The flat element at one end of a connection named `bond`; a port there
/// must pass power the way the bond does.
fn end(
    c: &Component,
    index: &FxHashMap<&str, usize>,
    ports: &mut [Vec<Resolved>],
    scope: &Scope,
    terminal: &Terminal,
    power: Power,
    bond: &str,
) -> Result<String> {
    let used = match power {
        Power::In => format!("bond `{bond}` points into it"),
        Power::Out => format!("bond `{bond}` points out of it"),
    };
    match terminal {
        Terminal::Element(n) => Ok(format!("{}{n}", scope.prefix)),
        Terminal::Port { instance, port } => {
            let i = index.get(instance.as_str()).copied();
            use_port(c, i, ports, instance, port, power, used)
        }
    }
}

/// Takes port `port` of instance `instance` of `c` (the `i`-th, if there is
/// one) for one use that passes power `power` (described by `used`).
fn use_port(
    c: &Component,
    i: Option<usize>,
    ports: &mut [Vec<Resolved>],
    instance: &str,
    port: &str,
    power: Power,
    used: String,
) -> Result<String> {
    let Some(i) = i else {
        return Err(Error::UnknownInstance {
            name: instance.to_string(),
        });
    };
    let inst = &c.instances[i];
    let Some(p) = ports[i].iter_mut().find(|p| p.name == port) else {
        return Err(Error::UnknownPort {
            instance: instance.to_string(),
            component: inst.component.name().to_string(),
            port: port.to_string(),
            ports: inst
                .component
                .ports
                .iter()
                .map(|p| p.name.clone())
                .collect(),
        });
    };
    if p.power != power {
        return Err(Error::PortDirection {
            instance: instance.to_string(),
            port: port.to_string(),
            declared: p.power,
            used,
        });
    }
    p.uses += 1;
    if p.uses > 1 {
        return Err(Error::PortConnectedTwice {
            instance: instance.to_string(),
            port: port.to_string(),
        });
    }
    Ok(p.element.clone())
}

/// Writes one instance into `g`; returns its ports.
fn emit(g: &mut BondGraph, instance: &Instance, outer: &Scope) -> Result<Vec<Resolved>> {
    let c = &*instance.component;
    let body = &c.body;
    let prefix = format!("{}{}_", outer.prefix, instance.name);
    let mut bound = FxHashMap::default();
    for (name, value) in &instance.overrides {
        let is_parameter = body.parameters().iter().any(|(p, _)| p == name);
        let is_input = body.inputs().iter().any(|(u, _)| u == name);
        if !is_parameter && !is_input {
            return Err(Error::UnknownOverride {
                instance: instance.name.clone(),
                component: c.name().to_string(),
                parameter: name.clone(),
            });
        }
        match value {
            Override::Value(v) if is_parameter => {
                g.parameter(&format!("{prefix}{name}"), *v)?;
            }
            Override::Value(v) => {
                bound.insert(name.as_str(), format!("({v:?})"));
            }
            Override::Expr(text) => {
                bound.insert(name.as_str(), format!("({})", outer.text(text)));
            }
        }
    }
    for (name, value) in body.parameters() {
        if !instance.overrides.iter().any(|(n, _)| n == name) {
            g.parameter(&format!("{prefix}{name}"), *value)?;
        }
    }
    let scope = Scope {
        prefix: &prefix,
        bound,
        elements: body,
    };
    for (name, value) in body.inputs() {
        if scope.bound.contains_key(name.as_str()) {
            continue;
        }
        let Some(value) = value else {
            return Err(Error::PortUnconnected {
                instance: instance.name.clone(),
                port: name.clone(),
            });
        };
        g.input(&format!("{prefix}{name}"), Some(&scope.text(value)))?;
    }
    for function in body.functions() {
        if !g.functions().iter().any(|f| f.name == function.name) {
            g.function(function.clone())?;
        }
    }
    let start = g.element_count();
    let span = g.spans.len();
    g.spans.push(InstanceSpan {
        path: prefix[..prefix.len() - 1].to_string(),
        component: c.name().to_string(),
        elements: start..start,
    });
    let mut arena = None;
    for (_, el) in body.elements() {
        let mut kind = el.kind.clone();
        for law in kind.laws_mut() {
            let text = match law {
                Law::Text(text) => scope.text(text),
                Law::Expr(e) => {
                    let arena = arena.get_or_insert_with(|| body.arena().clone());
                    scope.text(&law_text(arena, *e))
                }
            };
            *law = Law::Text(text);
        }
        g.add(&format!("{prefix}{}", el.name), kind)?;
    }
    for (id, bond) in body.bonds() {
        let (a, b) = body.bond_ends(id);
        let (a, b) = (&body.element(a).name, &body.element(b).name);
        let flat = g.bond_named(
            &format!("{prefix}{}", bond.name),
            &format!("{prefix}{a}"),
            &format!("{prefix}{b}"),
        )?;
        if let Some(end) = bond.effort_by {
            g.fix_causality(flat, end)?;
        }
    }
    let mut parts = parts(g, c, &scope)?;
    let mut ports = Vec::with_capacity(c.ports.len());
    for port in &c.ports {
        let element = match &port.at {
            Terminal::Element(n) => {
                let flat = format!("{prefix}{n}");
                g.element_id(&flat)
                    .map_err(|_| Error::UnknownElement { name: n.clone() })?;
                flat
            }
            Terminal::Port {
                instance,
                port: inner,
            } => {
                let used = format!("it is passed on as port `{}` ({:?})", port.name, port.power);
                let i = c.instances.iter().position(|i| i.name == *instance);
                use_port(c, i, &mut parts, instance, inner, port.power, used)?
            }
        };
        ports.push(Resolved {
            name: port.name.clone(),
            element,
            power: port.power,
            uses: 0,
        });
    }
    all_connected(c, &parts)?;
    for (state, value) in body.initial_values() {
        let flat = scope.name(state);
        // A value the model gives the same state wins over the component's.
        if !g.initial_names.contains(&flat) {
            g.initial(&flat, *value)?;
        }
    }
    g.spans[span].elements.end = g.element_count();
    Ok(ports)
}

/// Checks that a bond reached every port of the instances of `c`.
fn all_connected(c: &Component, ports: &[Vec<Resolved>]) -> Result<()> {
    for (part, resolved) in c.instances.iter().zip(ports) {
        if let Some(p) = resolved.iter().find(|p| p.uses == 0) {
            return Err(Error::PortUnconnected {
                instance: part.name.clone(),
                port: p.name.clone(),
            });
        }
    }
    Ok(())
}

/// An error inside `instance`, with the instance's path in front.
fn in_instance(instance: &Instance, error: Error) -> Error {
    let (mut path, component, error) = match error {
        Error::InInstance {
            path,
            component,
            error,
        } => (path, component, error),
        other => (
            Vec::new(),
            instance.component.name().to_string(),
            Box::new(other),
        ),
    };
    path.insert(0, instance.name.clone());
    Error::InInstance {
        path,
        component,
        error,
    }
}

#[cfg(test)]
mod tests {
    use super::super::Connection;
    use super::*;

    #[test]
    fn a_connection_needs_its_instance() {
        let c = Connection {
            name: None,
            from: Terminal::parse("nobody.x"),
            to: Terminal::parse("v"),
            effort_by: None,
        };
        let mut model = Component::new(BondGraph::new("m"));
        model.connections.push(c);
        assert_eq!(
            model.flatten().unwrap_err(),
            Error::UnknownInstance {
                name: "nobody".into()
            }
        );
    }
}
