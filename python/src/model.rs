//! `Model` (a bond graph, read from a model file or built call by call, as the
//! Rust builder `bondgraph::model::BondGraph` is) and `ElementKind`.

use bondgraph::equations::Equations as Derived;
use bondgraph::model::file::locate;
use bondgraph::model::{BondGraph, ElementKind as Kind};
use pyo3::prelude::*;

use crate::equations::Equations;
use crate::errors::{from_bondgraph, guarded};

/// The text a model was read from, so that errors found later (deriving,
/// simulating) are reported at their line and column in it.
#[derive(Debug, Clone)]
pub struct Source {
    pub text: String,
    pub path: Option<String>,
}

impl Source {
    /// The exception for `error`, at its place in this text when it has one.
    pub fn error(source: Option<&Source>, error: bondgraph::Error) -> PyErr {
        match source {
            Some(s) => from_bondgraph(locate(&s.text, error), s.path.as_deref()),
            None => from_bondgraph(error, None),
        }
    }
}

/// What an element is, with its law: `ElementKind.inertance("m")`,
/// `ElementKind.ONE`, or `ElementKind.parse('R(Resistance("b"))')` in the model
/// file's own syntax. `Model.add` also takes that text directly.
#[pyclass(module = "bondkit", frozen, eq, from_py_object)]
#[derive(Debug, Clone, PartialEq)]
pub struct ElementKind {
    pub kind: Kind,
}

fn kind(kind: Kind) -> ElementKind {
    ElementKind { kind }
}

#[pymethods]
impl ElementKind {
    /// An element kind written as in a model file after `kind:`
    /// (`One`, `Se(effort: "V")`, `C(Stiffness("k"))`).
    ///
    /// Raises ModelError (with line and column in `text`) when it does not read.
    #[staticmethod]
    fn parse(text: &str) -> PyResult<ElementKind> {
        guarded(|| {
            Kind::from_ron(text)
                .map(kind)
                .map_err(|e| from_bondgraph(e, None))
        })
    }
    /// Effort source imposing `effort` (an expression).
    #[staticmethod]
    fn se(effort: &str) -> ElementKind {
        kind(Kind::se(effort))
    }
    /// Flow source imposing `flow` (an expression).
    #[staticmethod]
    fn sf(flow: &str) -> ElementKind {
        kind(Kind::sf(flow))
    }
    /// Modulated effort source (its effort an expression of signals, states or t).
    #[staticmethod]
    fn mse(effort: &str) -> ElementKind {
        kind(Kind::mse(effort))
    }
    /// Modulated flow source.
    #[staticmethod]
    fn msf(flow: &str) -> ElementKind {
        kind(Kind::msf(flow))
    }
    /// Linear C element with compliance `c`: e = q / c.
    #[staticmethod]
    fn compliance(c: &str) -> ElementKind {
        kind(Kind::compliance(c))
    }
    /// Linear C element with stiffness `k`: e = k·q.
    #[staticmethod]
    fn stiffness(k: &str) -> ElementKind {
        kind(Kind::stiffness(k))
    }
    /// Linear I element with inertance `i`: f = p / i.
    #[staticmethod]
    fn inertance(i: &str) -> ElementKind {
        kind(Kind::inertance(i))
    }
    /// Linear R element with resistance `r`: e = r·f.
    #[staticmethod]
    fn resistance(r: &str) -> ElementKind {
        kind(Kind::resistance(r))
    }
    /// Transformer with modulus `m`: e1 = m·e2, f2 = m·f1.
    #[staticmethod]
    fn tf(m: &str) -> ElementKind {
        kind(Kind::tf(m))
    }
    /// Modulated transformer.
    #[staticmethod]
    fn mtf(m: &str) -> ElementKind {
        kind(Kind::mtf(m))
    }
    /// Gyrator with modulus `r`: e1 = r·f2, e2 = r·f1.
    #[staticmethod]
    fn gy(r: &str) -> ElementKind {
        kind(Kind::gy(r))
    }
    /// Modulated gyrator.
    #[staticmethod]
    fn mgy(r: &str) -> ElementKind {
        kind(Kind::mgy(r))
    }
    /// 0-junction: one effort, flows summing to zero.
    #[classattr]
    #[pyo3(name = "ZERO")]
    fn zero() -> ElementKind {
        kind(Kind::Zero)
    }
    /// 1-junction: one flow, efforts summing to zero.
    #[classattr]
    #[pyo3(name = "ONE")]
    fn one() -> ElementKind {
        kind(Kind::One)
    }
    /// Reads its bond's effort as a signal named after it.
    #[classattr]
    #[pyo3(name = "EFFORT_SENSOR")]
    fn effort_sensor() -> ElementKind {
        kind(Kind::EffortSensor)
    }
    /// Reads its bond's flow as a signal named after it.
    #[classattr]
    #[pyo3(name = "FLOW_SENSOR")]
    fn flow_sensor() -> ElementKind {
        kind(Kind::FlowSensor)
    }
    /// Integrates its bond's flow into a state q_NAME, its signal.
    #[classattr]
    #[pyo3(name = "DISPLACEMENT_SENSOR")]
    fn displacement_sensor() -> ElementKind {
        kind(Kind::DisplacementSensor)
    }
    /// Integrates its bond's effort into a state p_NAME, its signal.
    #[classattr]
    #[pyo3(name = "MOMENTUM_SENSOR")]
    fn momentum_sensor() -> ElementKind {
        kind(Kind::MomentumSensor)
    }
    /// The kind's name in files and messages (`Se`, `I`, `0`, …).
    #[getter]
    fn type_name(&self) -> &'static str {
        self.kind.type_name()
    }
    fn __repr__(&self) -> String {
        match ron::to_string(&self.kind) {
            Ok(text) => format!("ElementKind.parse({text:?})"),
            Err(_) => format!("ElementKind({:?})", self.kind),
        }
    }
}

/// What `Model.add` takes as a kind: an `ElementKind` or its file text.
#[derive(FromPyObject)]
pub enum KindArg {
    Kind(ElementKind),
    Text(String),
}

/// A bond graph: elements, the bonds between them, parameters, inputs and
/// initial values. Read one with `bondkit.load(path)` / `bondkit.loads(text)`,
/// or build one as in Rust:
///
/// >>> m = Model("rlc")
/// >>> m.parameter("R", 10.0).input("V", "sin(t)")
/// >>> m.add("source", ElementKind.se("V")).add("loop", "One")
/// >>> m.bond("source", "loop")
///
/// Every builder method returns the model, so calls chain.
#[pyclass(module = "bondkit")]
pub struct Model {
    graph: BondGraph,
    source: Option<Source>,
}

impl Model {
    fn from_text(text: String, path: Option<String>) -> PyResult<Model> {
        let graph = BondGraph::from_ron(&text).map_err(|e| from_bondgraph(e, path.as_deref()))?;
        Ok(Model {
            graph,
            source: Some(Source { text, path }),
        })
    }

    /// Applies a builder call; the model no longer matches a text it was read
    /// from, so later errors are not placed in it.
    fn change(
        slf: Bound<'_, Self>,
        f: impl FnOnce(&mut BondGraph) -> bondgraph::Result<()>,
    ) -> PyResult<Bound<'_, Self>> {
        guarded(|| {
            let mut model = slf.borrow_mut();
            f(&mut model.graph).map_err(|e| from_bondgraph(e, None))?;
            model.source = None;
            Ok(())
        })?;
        Ok(slf)
    }
}

#[pymethods]
impl Model {
    /// An empty model called `name`.
    #[new]
    fn new(name: &str) -> Model {
        Model {
            graph: BondGraph::new(name),
            source: None,
        }
    }
    /// The model's name.
    #[getter]
    fn name(&self) -> &str {
        self.graph.name()
    }
    /// Declares a parameter with its value.
    fn parameter<'py>(slf: Bound<'py, Self>, name: &str, value: f64) -> PyResult<Bound<'py, Self>> {
        Model::change(slf, |g| g.parameter(name, value))
    }
    /// Changes the value of a declared parameter.
    fn set_parameter<'py>(
        slf: Bound<'py, Self>,
        name: &str,
        value: f64,
    ) -> PyResult<Bound<'py, Self>> {
        Model::change(slf, |g| g.set_parameter(name, value))
    }
    /// Declares an input, optionally with its value as an expression of t.
    #[pyo3(signature = (name, expr=None))]
    fn input<'py>(
        slf: Bound<'py, Self>,
        name: &str,
        expr: Option<&str>,
    ) -> PyResult<Bound<'py, Self>> {
        Model::change(slf, |g| g.input(name, expr))
    }
    /// Adds element `name` of `kind`: an ElementKind, or its text as a model
    /// file writes it (`"One"`, `'I(Inertance("m"))'`).
    fn add<'py>(slf: Bound<'py, Self>, name: &str, kind: KindArg) -> PyResult<Bound<'py, Self>> {
        let kind = match kind {
            KindArg::Kind(k) => k.kind,
            KindArg::Text(text) => Kind::from_ron(&text).map_err(|e| from_bondgraph(e, None))?,
        };
        Model::change(slf, |g| g.add(name, kind).map(drop))
    }
    /// Adds a bond from element `a` to element `b` (power flows from a to b),
    /// named `name` or `b1`, `b2`, … in order.
    #[pyo3(signature = (a, b, name=None))]
    fn bond<'py>(
        slf: Bound<'py, Self>,
        a: &str,
        b: &str,
        name: Option<&str>,
    ) -> PyResult<Bound<'py, Self>> {
        Model::change(slf, |g| {
            match name {
                Some(name) => g.bond_named(name, a, b),
                None => g.bond(a, b),
            }
            .map(drop)
        })
    }
    /// Sets the initial value of a state (`q_spring`, `p_mass`).
    fn initial<'py>(slf: Bound<'py, Self>, state: &str, value: f64) -> PyResult<Bound<'py, Self>> {
        Model::change(slf, |g| g.initial(state, value))
    }
    /// The elements' names, in the order added.
    #[getter]
    fn elements(&self) -> Vec<String> {
        self.graph.elements().map(|(_, e)| e.name.clone()).collect()
    }
    /// The bonds as (from, to) element names, in order.
    #[getter]
    fn bonds(&self) -> Vec<(String, String)> {
        self.graph
            .bonds()
            .map(|(id, _)| {
                let (a, b) = self.graph.bond_ends(id);
                (
                    self.graph.element(a).name.clone(),
                    self.graph.element(b).name.clone(),
                )
            })
            .collect()
    }
    /// The model as model-file text (RON), which `bondkit.loads` reads back.
    fn to_ron(&self) -> String {
        self.graph.to_ron()
    }
    /// Assigns causality and derives the state equations.
    ///
    /// Raises ModelError for an ill-posed model (a causal conflict, a law that
    /// does not parse), at its line and column when the model was read from text.
    fn derive(&self) -> PyResult<Equations> {
        guarded(|| {
            let derived =
                Derived::derive(&self.graph).map_err(|e| Source::error(self.source.as_ref(), e))?;
            Ok(Equations::new(derived, self.source.clone()))
        })
    }
    fn __repr__(&self) -> String {
        format!(
            "<bondkit.Model {:?}: {} elements, {} bonds>",
            self.graph.name(),
            self.graph.element_count(),
            self.graph.bond_count()
        )
    }
}

/// Reads a model file (RON). Raises OSError when it cannot be read and
/// ModelError (with path, line and column) when it is not a valid model.
#[pyfunction]
pub fn load(path: std::path::PathBuf) -> PyResult<Model> {
    guarded(|| {
        let text = crate::errors::read_text(&path)?;
        Model::from_text(text, Some(path.display().to_string()))
    })
}

/// Reads a model from model-file text (RON). Raises ModelError (with line and
/// column) when it is not a valid model.
#[pyfunction]
pub fn loads(text: String) -> PyResult<Model> {
    guarded(|| Model::from_text(text, None))
}
