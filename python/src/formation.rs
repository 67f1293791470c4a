//! `bondkit.formation.run(path, horizon=None)` → `Run`: a formation scenario
//! run as `bondkit formation run` runs it.

use formation::metrics::Metrics;
use formation::scenario::Scenario;
use numpy::PyArray1;
use numpy::PyArray2;
use numpy::ndarray::Array2;
use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{Place, from_bondgraph, guarded, model_error};
use crate::trajectory::stats;

/// A formation run: the robots' positions and velocities at every output time,
/// the summary's metrics, the solver's work.
#[pyclass(module = "bondkit.formation", frozen)]
pub struct Run {
    run: formation::Run,
    metrics: Metrics,
}

/// The exception for an error of the `formation` crate about the scenario
/// file `path` (whose text is `text`): placed at its line and column where the
/// file spells the culprit out; a failed integration is a `SolverError`.
fn scenario_error(error: formation::Error, path: &str, text: &str) -> PyErr {
    use formation::Error as E;
    let at = |line, column| Place {
        path: Some(path.to_string()),
        line: Some(line),
        column: Some(column),
    };
    match error {
        E::Ron {
            line,
            column,
            message,
        } => model_error(message, at(line, column)),
        E::BondGraph(e) => from_bondgraph(e, Some(path)),
        other => {
            let place = match formation::source::locate(text, &other) {
                Some((line, column)) => at(line, column),
                None => Place {
                    path: Some(path.to_string()),
                    ..Place::default()
                },
            };
            model_error(other.to_string(), place)
        }
    }
}

/// Runs the scenario file at `path` (RON), to its own horizon or to `horizon`
/// seconds.
///
/// Raises OSError when the file cannot be read, ModelError (with path, line and
/// column) for a scenario that does not parse or check, SolverError (with its
/// time) when the integration fails.
#[pyfunction]
#[pyo3(signature = (path, horizon=None))]
pub fn run(py: Python<'_>, path: std::path::PathBuf, horizon: Option<f64>) -> PyResult<Run> {
    let shown = path.display().to_string();
    let text = crate::errors::read_text(&path)?;
    let mut scenario = Scenario::from_ron(&text).map_err(|e| scenario_error(e, &shown, &text))?;
    if let Some(h) = horizon {
        if !(h.is_finite() && h > 0.0) {
            return Err(model_error(
                format!("horizon must be a positive time, got {h}"),
                Place::default(),
            ));
        }
        scenario.horizon = h;
    }
    scenario
        .check()
        .map_err(|e| scenario_error(e, &shown, &text))?;
    // The run holds no Python object: it goes on without the interpreter lock.
    py.detach(|| {
        guarded(|| {
            let run =
                formation::run::run(&scenario).map_err(|e| scenario_error(e, &shown, &text))?;
            let metrics = Metrics::of(&run).map_err(|e| scenario_error(e, &shown, &text))?;
            Ok(Run { run, metrics })
        })
    })
}

impl Run {
    fn robot(&self, name: &str) -> PyResult<usize> {
        self.run
            .robots
            .iter()
            .position(|r| r == name)
            .ok_or_else(|| {
                PyKeyError::new_err(format!(
                    "no robot `{name}` (the robots: {})",
                    self.run.robots.join(", ")
                ))
            })
    }

    /// A robot's column of `per_time` (positions or velocities) as an n×2 array.
    fn pairs<'py>(
        &self,
        py: Python<'py>,
        per_time: &[Vec<[f64; 2]>],
        robot: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let r = self.robot(robot)?;
        let array = Array2::from_shape_fn((per_time.len(), 2), |(k, axis)| per_time[k][r][axis]);
        Ok(PyArray2::from_owned_array(py, array))
    }
}

#[pymethods]
impl Run {
    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.run.scenario.name
    }
    /// The output times.
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.run.times)
    }
    /// The robots' names, in the topology's order.
    #[getter]
    fn robots(&self) -> Vec<String> {
        self.run.robots.clone()
    }
    /// A robot's position (x, y) at every output time: an n×2 array.
    fn position<'py>(&self, py: Python<'py>, robot: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.pairs(py, &self.run.positions, robot)
    }
    /// A robot's velocity (vx, vy) at every output time: an n×2 array.
    fn velocity<'py>(&self, py: Python<'py>, robot: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.pairs(py, &self.run.velocities, robot)
    }
    /// The summary's metrics, as in summary.json (`final_goal_error`,
    /// `max_tracking_error`, `min_clearance`, …; None where they do not apply).
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(&self.metrics)
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
        py.import("json")?.call_method1("loads", (text,))
    }
    /// The leader's tracking error at every output time (empty without a path).
    #[getter]
    fn tracking_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.metrics.tracking_error)
    }
    /// The largest |l − l0| over the links at every output time.
    #[getter]
    fn shape_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.metrics.shape_error)
    }
    /// The number of states of the derived equations.
    #[getter]
    fn states(&self) -> usize {
        self.run.states
    }
    /// The integrator's work counters.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        stats(py, &self.run.stats)
    }
    fn __repr__(&self) -> String {
        format!(
            "<bondkit.formation.Run {:?}: {} robots, {} times>",
            self.run.scenario.name,
            self.run.robots.len(),
            self.run.times.len()
        )
    }
}
