//! `Equations`: the derived state equations, their printouts and state-space
//! matrices, and `simulate`.

use std::time::Instant;

use bondgraph::equations::{Equations as Derived, LinearModel};
use bondgraph::simulation::Method;
use nalgebra::{DMatrix, DVector};
use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::guarded;
use crate::model::Source;
use crate::trajectory::Trajectory;

/// The state equations of a model, from `Model.derive()`:
/// ẋ = f(x, u, t) (or E(x)·ẋ = f when derivative causality leaves a mass
/// matrix), with the sensors' outputs y.
///
/// In a notebook the equations show as LaTeX.
#[pyclass(module = "bondkit")]
pub struct Equations {
    eq: Derived,
    source: Option<Source>,
    /// The state-space form, once asked for (`None` inside: not affine).
    affine: Option<Option<LinearModel>>,
}

impl Equations {
    pub fn new(eq: Derived, source: Option<Source>) -> Equations {
        Equations {
            eq,
            source,
            affine: None,
        }
    }

    fn error(&self, error: bondgraph::Error) -> PyErr {
        Source::error(self.source.as_ref(), error)
    }

    /// The exception for an error of `simulate`: one about its own arguments
    /// (an unknown name, an input's expression, refused settings) has no place
    /// in the model's text; one about the model (an input it leaves without a
    /// value) is placed there.
    fn simulation_error(&self, error: bondgraph::Error) -> PyErr {
        use bondgraph::Error as E;
        match error {
            E::UnknownName { .. }
            | E::DerivativeState { .. }
            | E::InExpression { .. }
            | E::SimulationSettings(_) => crate::errors::from_bondgraph(error, None),
            other => self.error(other),
        }
    }

    /// The affine state-space model, computed on first use.
    fn state_space(&mut self) -> PyResult<Option<&LinearModel>> {
        if self.affine.is_none() {
            let affine = self.eq.affine_model().map_err(|e| self.error(e))?;
            self.affine = Some(affine);
        }
        Ok(self.affine.as_ref().and_then(Option::as_ref))
    }

    /// One of the matrices of the state-space form, `None` without one.
    fn matrix<'py>(
        &mut self,
        py: Python<'py>,
        which: fn(&LinearModel) -> &DMatrix<f64>,
    ) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        guarded(|| Ok(self.state_space()?.map(|l| array2(py, which(l)))))
    }

    fn vector<'py>(
        &mut self,
        py: Python<'py>,
        which: fn(&LinearModel) -> &DVector<f64>,
    ) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        guarded(|| {
            Ok(self
                .state_space()?
                .map(|l| PyArray1::from_slice(py, which(l).as_slice())))
        })
    }
}

/// A matrix as a 2-D numpy array (rows × columns).
fn array2<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let array = Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]);
    PyArray2::from_owned_array(py, array)
}

/// What `simulate` takes as an input's value: an expression of t, or a number.
#[derive(FromPyObject)]
enum InputArg {
    Number(f64),
    Text(String),
}

fn method(name: &str) -> PyResult<Method> {
    match name {
        "dopri5" => Ok(Method::Dopri5),
        "rodas4" => Ok(Method::Rodas4),
        "rk4" => Ok(Method::Rk4),
        other => Err(PyValueError::new_err(format!(
            "unknown method {other:?}: use \"dopri5\", \"rodas4\" or \"rk4\""
        ))),
    }
}

#[pymethods]
impl Equations {
    /// The model's name.
    #[getter]
    fn name(&self) -> &str {
        &self.eq.name
    }
    /// The states' names, in the order of the equations (`q_NAME`, `p_NAME`).
    #[getter]
    fn states(&self) -> Vec<String> {
        self.eq.states.iter().map(|s| s.name.clone()).collect()
    }
    /// The inputs' names, in the order declared.
    #[getter]
    fn inputs(&self) -> Vec<String> {
        self.eq.inputs.iter().map(|u| u.name.clone()).collect()
    }
    /// The sensors' outputs' names.
    #[getter]
    fn outputs(&self) -> Vec<String> {
        self.eq.outputs.iter().map(|o| o.name.clone()).collect()
    }
    /// Parameter name → value.
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for (p, v) in &self.eq.parameters {
            dict.set_item(&p.name, v)?;
        }
        Ok(dict)
    }
    /// State name → its initial value.
    #[getter]
    fn initial<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for s in &self.eq.states {
            dict.set_item(&s.name, s.initial)?;
        }
        Ok(dict)
    }
    /// State name → the right-hand side of its equation, as text
    /// (`"p_inductor / L"`); the row of f in E·ẋ = f when there is a mass matrix.
    #[getter]
    fn rhs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for (s, &f) in self.eq.states.iter().zip(&self.eq.rhs) {
            dict.set_item(&s.name, self.eq.arena.to_text(f))?;
        }
        Ok(dict)
    }
    /// Output name → its expression, as text.
    #[getter]
    fn output_equations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for o in &self.eq.outputs {
            dict.set_item(&o.name, self.eq.arena.to_text(o.value))?;
        }
        Ok(dict)
    }
    /// True when ẋ = f(x, u, t) is explicit: no mass matrix, no implicit
    /// algebraic equation.
    #[getter]
    fn explicit(&self) -> bool {
        self.eq.is_explicit()
    }
    /// The storage elements in derivative causality (they have no state).
    #[getter]
    fn derivative_causality(&self) -> Vec<String> {
        self.eq
            .derivative_elements()
            .into_iter()
            .map(str::to_string)
            .collect()
    }
    /// Each algebraic loop, as the names of its elements.
    #[getter]
    fn algebraic_loops(&self) -> Vec<Vec<String>> {
        self.eq
            .algebraic_loop_elements()
            .into_iter()
            .map(|l| l.into_iter().map(str::to_string).collect())
            .collect()
    }
    /// True for ẋ = A x + B u, y = C x + D u with constant matrices.
    #[getter]
    fn linear(&mut self) -> PyResult<bool> {
        guarded(|| Ok(self.state_space()?.is_some_and(LinearModel::is_linear)))
    }
    /// True for ẋ = A x + B u + e, y = C x + D u + e_y (linear included).
    #[getter]
    fn affine(&mut self) -> PyResult<bool> {
        guarded(|| Ok(self.state_space()?.is_some()))
    }
    /// ∂f/∂x (states × states), `None` unless the model is linear or affine.
    #[getter(A)]
    fn a<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        self.matrix(py, |l| &l.a)
    }
    /// ∂f/∂u (states × inputs), `None` unless the model is linear or affine.
    #[getter(B)]
    fn b<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        self.matrix(py, |l| &l.b)
    }
    /// ∂y/∂x (outputs × states), `None` unless the model is linear or affine.
    #[getter(C)]
    fn c<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        self.matrix(py, |l| &l.c)
    }
    /// ∂y/∂u (outputs × inputs), `None` unless the model is linear or affine.
    #[getter(D)]
    fn d<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f64>>>> {
        self.matrix(py, |l| &l.d)
    }
    /// The constant term of the state equations of an affine model (zeros when
    /// linear), `None` otherwise.
    #[getter]
    fn e<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        self.vector(py, |l| &l.e)
    }
    /// The constant term of the outputs of an affine model, `None` otherwise.
    #[getter]
    fn e_y<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        self.vector(py, |l| &l.e_y)
    }
    /// The equations as text, as `bondkit derive` prints them.
    fn to_text(&self) -> String {
        self.eq.to_text()
    }
    /// The equations as a LaTeX `align*` environment.
    fn to_latex(&self) -> String {
        self.eq.to_latex()
    }
    /// What a notebook shows: the equations in LaTeX.
    fn _repr_latex_(&self) -> String {
        self.eq.to_latex()
    }
    fn __repr__(&self) -> String {
        format!(
            "<bondkit.Equations {:?}: {} states, {} inputs, {} outputs>",
            self.eq.name,
            self.eq.states.len(),
            self.eq.inputs.len(),
            self.eq.outputs.len()
        )
    }

    /// Simulates the equations from t = 0 to `t_end`.
    ///
    /// method: "dopri5" (default), "rodas4" (stiff models, mass matrices) or
    /// "rk4" (fixed step `step`, default t_end / 10 000). rtol, atol: tolerances
    /// of the adaptive methods. every: output interval (default t_end / 500);
    /// at: output times instead. inputs: input name → expression of t (text)
    /// or a number, in place of the model's. initial: state name → initial
    /// value. step: rk4's step or the first step of the others. max_steps: the
    /// most steps (default 100 000).
    ///
    /// Raises ModelError for bad settings or names, SolverError (with its
    /// time) when the integration fails.
    #[pyo3(signature = (t_end, method="dopri5", rtol=1e-6, atol=1e-9, every=None, inputs=None, initial=None, step=None, max_steps=None, at=None))]
    #[allow(clippy::too_many_arguments)]
    fn simulate(
        &mut self,
        py: Python<'_>,
        t_end: f64,
        method: &str,
        rtol: f64,
        atol: f64,
        every: Option<f64>,
        inputs: Option<Bound<'_, PyDict>>,
        initial: Option<Bound<'_, PyDict>>,
        step: Option<f64>,
        max_steps: Option<usize>,
        at: Option<Vec<f64>>,
    ) -> PyResult<Trajectory> {
        let method = self::method(method)?;
        let mut laws = Vec::new();
        for (name, value) in inputs.iter().flat_map(|d| d.iter()) {
            laws.push((name.extract::<String>()?, value.extract::<InputArg>()?));
        }
        let mut starts = Vec::new();
        for (name, value) in initial.iter().flat_map(|d| d.iter()) {
            starts.push((name.extract::<String>()?, value.extract::<f64>()?));
        }
        let eq = &mut self.eq;
        // The integration runs without the interpreter lock, so that other
        // Python threads go on meanwhile.
        let (result, seconds) = py.detach(|| {
            guarded(|| {
                let clock = Instant::now();
                let mut sim = eq.simulate(t_end).method(method).rtol(rtol).atol(atol);
                if let Some(dt) = every {
                    sim = sim.every(dt);
                }
                if let Some(times) = at {
                    sim = sim.at(times);
                }
                if let Some(h) = step {
                    sim = sim.step(h);
                }
                if let Some(n) = max_steps {
                    sim = sim.max_steps(n);
                }
                for (name, law) in &laws {
                    sim = match law {
                        InputArg::Number(v) => sim.input(name, *v),
                        InputArg::Text(text) => sim.input(name, text.as_str()),
                    };
                }
                for (name, value) in &starts {
                    sim = sim.initial(name, *value);
                }
                let result = sim.run();
                Ok((result, clock.elapsed().as_secs_f64()))
            })
        })?;
        let trajectory = result.map_err(|e| self.simulation_error(e))?;
        Ok(Trajectory::new(trajectory, seconds))
    }
}
