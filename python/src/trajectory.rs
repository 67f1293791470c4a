//! `Trajectory`: a simulation's time, states, outputs and inputs, read by name
//! as numpy arrays.

use bondgraph::simulation::Trajectory as Simulated;
use numpy::PyArray1;
use pyo3::exceptions::{PyImportError, PyKeyError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A simulated trajectory: `t`, and every state, sensor output and input at each
/// output time. `traj.state("q_spring")`, `traj.output("x")`,
/// `traj.input("F")`, or `traj["q_spring"]` for any of them; `to_pandas()` for a
/// data frame indexed by t.
#[pyclass(module = "bondkit", frozen)]
pub struct Trajectory {
    run: Simulated,
    seconds: f64,
}

impl Trajectory {
    pub fn new(run: Simulated, seconds: f64) -> Trajectory {
        Trajectory { run, seconds }
    }

    fn column<'py>(
        &self,
        py: Python<'py>,
        found: Option<&[f64]>,
        what: &str,
        name: &str,
        names: &[String],
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        match found {
            Some(values) => Ok(PyArray1::from_slice(py, values)),
            None => Err(PyKeyError::new_err(format!(
                "no {what} `{name}` (the {what}s: {})",
                names.join(", ")
            ))),
        }
    }
}

/// An integrator's work counters as a dict.
pub fn stats<'py>(py: Python<'py>, s: &solver::Stats) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    dict.set_item("steps", s.steps)?;
    dict.set_item("rejected", s.rejected)?;
    dict.set_item("rhs_evaluations", s.rhs_evals)?;
    dict.set_item("jacobians", s.jacobian_evals)?;
    dict.set_item("lu_factorisations", s.lu_decompositions)?;
    dict.set_item("lu_entries", s.lu_entries)?;
    Ok(dict)
}

#[pymethods]
impl Trajectory {
    /// The output times.
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.run.t())
    }
    /// A state's values (`q_spring`, `p_mass`). Raises KeyError for an unknown one.
    fn state<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let r = &self.run;
        self.column(py, r.state(name), "state", name, r.state_names())
    }
    /// A sensor output's values, by the sensor's name.
    fn output<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let r = &self.run;
        self.column(py, r.output(name), "output", name, r.output_names())
    }
    /// An input's values.
    fn input<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let r = &self.run;
        self.column(py, r.input(name), "input", name, r.input_names())
    }
    fn __getitem__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let r = &self.run;
        self.column(py, r.get(name), "variable", name, r.names())
    }
    fn __len__(&self) -> usize {
        self.run.len()
    }
    /// Every variable's name: states, then outputs, then inputs.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.run.names().to_vec()
    }
    /// The states' names.
    #[getter]
    fn states(&self) -> Vec<String> {
        self.run.state_names().to_vec()
    }
    /// The sensor outputs' names.
    #[getter]
    fn outputs(&self) -> Vec<String> {
        self.run.output_names().to_vec()
    }
    /// The inputs' names.
    #[getter]
    fn inputs(&self) -> Vec<String> {
        self.run.input_names().to_vec()
    }
    /// The integrator's work: steps, rejected, rhs_evaluations, jacobians,
    /// lu_factorisations.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        stats(py, &self.run.stats())
    }
    /// Wall-clock seconds: `compile` (the equations to machine code),
    /// `integrate`, and `total`, the whole call inside Rust (the rest of a
    /// `simulate` call is the Python boundary).
    #[getter]
    fn timings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let [compile, integrate] = self.run.timings();
        let dict = PyDict::new(py);
        dict.set_item("compile", compile.as_secs_f64())?;
        dict.set_item("integrate", integrate.as_secs_f64())?;
        dict.set_item("total", self.seconds)?;
        Ok(dict)
    }
    /// A pandas DataFrame indexed by t, one column per variable (needs pandas).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas").map_err(|_| {
            PyImportError::new_err("Trajectory.to_pandas needs pandas: pip install pandas")
        })?;
        let columns = PyDict::new(py);
        for name in self.run.names() {
            let values = self.run.get(name).unwrap_or_default();
            columns.set_item(name, PyArray1::from_slice(py, values))?;
        }
        let kwargs = PyDict::new(py);
        kwargs.set_item("name", "t")?;
        let index = pandas
            .getattr("Index")?
            .call((self.t(py),), Some(&kwargs))?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("index", index)?;
        pandas.getattr("DataFrame")?.call((columns,), Some(&kwargs))
    }
    fn __repr__(&self) -> String {
        format!(
            "<bondkit.Trajectory: {} times, {} variables>",
            self.run.len(),
            self.run.names().len()
        )
    }
}
