//! The setup of a derivation: a symbol for every parameter, state, input and
//! signal, the model's functions registered, and every element expression
//! parsed.

use rustc_hash::FxHashMap as HashMap;

use super::{Deriver, PerNode};
use crate::causality::Causality;
use crate::equations::{Input, Named, State, StateKind};
use crate::error::{Error, Result};
use crate::model::{BondGraph, ElementId, ElementKind, Law};
use symbolic::{Arena, ExprId, SymbolKind};

/// The parsed expressions of the elements' fields (signals still symbolic),
/// element after element in one vector.
#[derive(Default)]
pub(super) struct Parsed {
    /// Where each element's fields begin, by element index.
    starts: Vec<usize>,
    fields: Vec<(&'static str, ExprId)>,
}

impl Parsed {
    /// Begins the fields of `id`, the next element in index order.
    fn start(&mut self, id: ElementId) {
        debug_assert_eq!(id.index(), self.starts.len());
        self.starts.push(self.fields.len());
    }

    fn push(&mut self, field: &'static str, e: ExprId) {
        self.fields.push((field, e));
    }

    pub(super) fn get(&self, id: ElementId, field: &str) -> ExprId {
        let i = id.index();
        let end = self.starts.get(i + 1).copied().unwrap_or(self.fields.len());
        self.fields[self.starts[i]..end]
            .iter()
            .find(|(f, _)| *f == field)
            .map(|&(_, e)| e)
            .expect("every field of an element is parsed")
    }
}

impl<'m> Deriver<'m> {
    /// A derivation in a clone of the model's arena, or in `arena` (one grown
    /// from it by an earlier derivation, its functions registered).
    pub(super) fn new(
        model: &'m BondGraph,
        causality: Causality,
        arena: Option<Arena>,
    ) -> Result<Self> {
        // A mass–spring chain derives to 1.7 nodes per element and bond; room
        // for twice that spares most models the growing of the arena.
        // Expression laws are handles into the model's arena: start from it.
        let mut arena = match arena {
            Some(arena) => arena,
            None => {
                let mut arena = model.arena().clone();
                register_functions(&mut arena, model)?;
                arena
            }
        };
        arena.reserve(2 * (model.element_count() + model.bond_count()));
        let mut parameters = Vec::new();
        for (name, value) in model.parameters() {
            let symbol = arena.symbol(SymbolKind::Parameter, name);
            parameters.push((
                Named {
                    name: name.clone(),
                    symbol,
                },
                *value,
            ));
        }
        // States: storage in integral causality, and integrating sensors.
        let mut states = Vec::new();
        let mut state_of = vec![None; model.element_count()];
        let mut signal_symbol = HashMap::default();
        for (id, el) in model.elements() {
            if let Some(prefix) = el.kind.state_prefix()
                && !causality.derivative.contains(&id)
            {
                let name = format!("{prefix}_{}", el.name);
                let symbol = arena.symbol(SymbolKind::State, &name);
                state_of[id.index()] = Some(states.len());
                states.push(State {
                    name,
                    element: id,
                    kind: if prefix == "q" {
                        StateKind::Q
                    } else {
                        StateKind::P
                    },
                    symbol,
                    initial: 0.0,
                });
            }
            if el.kind.is_sensor() {
                let symbol = arena.symbol(SymbolKind::Signal, &el.name);
                signal_symbol.insert(id, symbol);
            }
        }
        set_initial_values(model, &mut states)?;
        // Inputs: their values may use parameters and `t` only.
        let param_names: HashMap<&str, ExprId> = parameters
            .iter()
            .map(|(p, _): &(Named, f64)| (p.name.as_str(), p.symbol))
            .collect();
        let mut inputs = Vec::new();
        for (name, value) in model.inputs() {
            let symbol = arena.symbol(SymbolKind::Input, name);
            let value = match value {
                Some(text) => Some(parse_in(
                    &mut arena,
                    text,
                    &|n| param_names.get(n).copied(),
                    name,
                    "value",
                )?),
                None => None,
            };
            inputs.push(Input {
                name: name.clone(),
                symbol,
                value,
            });
        }
        drop(param_names);
        let globals = global_names(
            model,
            &parameters,
            &states,
            &state_of,
            &signal_symbol,
            &inputs,
        )?;
        // Locals of element laws: `q`/`p` are the element's own state (or, in
        // derivative causality, where it has none, placeholders solved for at
        // use), `e`/`f` its bond's effort and flow (placeholders, substituted at use).
        let local_e = arena.placeholder("e");
        let local_f = arena.placeholder("f");
        let local_q = arena.placeholder("q");
        let local_p = arena.placeholder("p");
        let mut parsed = Parsed::default();
        for (id, el) in model.elements() {
            parsed.start(id);
            let own_state = state_of[id.index()].map(|i| states[i].symbol);
            let own_local = match el.kind {
                ElementKind::C(_) => Some(("q", own_state.unwrap_or(local_q))),
                ElementKind::I(_) => Some(("p", own_state.unwrap_or(local_p))),
                _ => None,
            };
            let resistor = matches!(el.kind, ElementKind::R(_));
            for (field, law) in el.kind.expressions() {
                let lookup = |n: &str| match n {
                    "e" if resistor => Some(local_e),
                    "f" if resistor => Some(local_f),
                    _ => match own_local {
                        Some((local, state)) if local == n => Some(state),
                        _ => globals.get(n).copied(),
                    },
                };
                let e = match law {
                    Law::Text(text) => parse_in(&mut arena, text, &lookup, &el.name, field)?,
                    Law::Expr(e) => {
                        let own = own_local.map(|(local, state)| (arena.placeholder(local), state));
                        let e = match own {
                            Some((placeholder, state)) => {
                                let map: HashMap<ExprId, ExprId> =
                                    std::iter::once((placeholder, state)).collect();
                                arena.substitute(*e, &map)
                            }
                            None => *e,
                        };
                        let locals = if resistor {
                            vec![local_e, local_f]
                        } else {
                            vec![]
                        };
                        check_expression_law(&arena, e, &lookup, &locals, &el.name, field)?;
                        e
                    }
                };
                parsed.push(field, e);
            }
        }
        Ok(Deriver {
            model,
            causality,
            arena,
            states,
            state_of,
            parameters,
            inputs,
            signal_symbol,
            parsed,
            value: PerNode::new(model),
            signal_value: HashMap::default(),
            state_derivative: Vec::new(),
            algebraic: Vec::new(),
            local_e,
            local_f,
            local_q,
            local_p,
            strong_bond: HashMap::default(),
            ports: None,
        })
    }
}

/// Registers the model's external functions, then links each to its partials.
fn register_functions(arena: &mut Arena, model: &BondGraph) -> Result<()> {
    for f in model.functions() {
        arena.register_external(&f.name, f.arity, f.eval.clone())?;
    }
    for f in model.functions() {
        let id = arena.external_by_name(&f.name).expect("registered above");
        for (arg, partial) in f.partials.iter().enumerate() {
            let Some(partial) = partial else { continue };
            let p = arena
                .external_by_name(partial)
                .ok_or_else(|| Error::UnknownName {
                    what: "function",
                    name: partial.clone(),
                })?;
            arena.set_partial(id, arg, p)?;
        }
    }
    Ok(())
}

/// The initial values the model gives, by state name.
fn set_initial_values(model: &BondGraph, states: &mut [State]) -> Result<()> {
    if model.initial_values().is_empty() {
        return Ok(());
    }
    let index: HashMap<&str, usize> = states
        .iter()
        .enumerate()
        .map(|(i, s)| (s.name.as_str(), i))
        .collect();
    let mut initial = vec![0.0; states.len()];
    for (name, value) in model.initial_values() {
        match index.get(name.as_str()) {
            Some(&i) => initial[i] = *value,
            None => {
                return Err(Error::UnknownName {
                    what: "state",
                    name: name.clone(),
                });
            }
        }
    }
    for (s, v) in states.iter_mut().zip(initial) {
        s.initial = v;
    }
    Ok(())
}

/// Every name an element law may use (parameters, states, signals, inputs),
/// with its symbol; the first name given twice is an error.
fn global_names<'a>(
    model: &'a BondGraph,
    parameters: &'a [(Named, f64)],
    states: &'a [State],
    state_of: &[Option<usize>],
    signal_symbol: &HashMap<ElementId, ExprId>,
    inputs: &'a [Input],
) -> Result<HashMap<&'a str, ExprId>> {
    let mut globals = HashMap::default();
    globals.reserve(parameters.len() + states.len() + signal_symbol.len() + inputs.len());
    let params = parameters.iter().map(|(p, _)| (p.name.as_str(), p.symbol));
    let elements = model.elements().flat_map(|(id, el)| {
        let state = state_of[id.index()].map(|i| (states[i].name.as_str(), states[i].symbol));
        let signal = signal_symbol.get(&id).map(|&s| (el.name.as_str(), s));
        state.into_iter().chain(signal)
    });
    let ins = inputs.iter().map(|u| (u.name.as_str(), u.symbol));
    for (name, symbol) in params.chain(elements).chain(ins) {
        if globals.insert(name, symbol).is_some() {
            return Err(Error::DuplicateName {
                what: "name",
                name: name.to_string(),
            });
        }
    }
    Ok(globals)
}

/// Checks that an expression law uses only what a text law could name: every
/// symbol in it must be the one `lookup` gives for its name, and every
/// placeholder one of the element's `locals`.
fn check_expression_law(
    arena: &Arena,
    e: ExprId,
    lookup: &dyn Fn(&str) -> Option<ExprId>,
    locals: &[ExprId],
    element: &str,
    field: &'static str,
) -> Result<()> {
    for s in arena.free_symbols(e) {
        let Some((kind, name)) = arena.as_symbol(s) else {
            continue;
        };
        let known = match kind {
            SymbolKind::Placeholder => locals.contains(&s),
            _ => lookup(name) == Some(s),
        };
        if !known {
            return Err(Error::InExpression {
                element: element.to_string(),
                field,
                text: arena.to_text(e),
                error: Box::new(symbolic::Error::UnboundSymbol {
                    name: name.to_string(),
                }),
            });
        }
    }
    Ok(())
}

/// Parses an element's expression, wrapping errors with the element and field.
fn parse_in(
    arena: &mut Arena,
    text: &str,
    lookup: &dyn Fn(&str) -> Option<ExprId>,
    element: &str,
    field: &'static str,
) -> Result<ExprId> {
    arena
        .parse(text, &mut |a: &mut Arena, name: &str| {
            if name == "t" {
                Some(a.time())
            } else {
                lookup(name)
            }
        })
        .map_err(|error| Error::InExpression {
            element: element.to_string(),
            field,
            text: text.to_string(),
            error: Box::new(error),
        })
}
