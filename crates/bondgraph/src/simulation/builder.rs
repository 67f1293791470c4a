//! [`Simulation`]: derive → compile → integrate → collect, with defaults for
//! everything but the end time.

use std::time::Instant;

use solver::{Integrator, Method, Options};
use symbolic::{ExprId, SymbolKind};

use super::{ModelSystem, Trajectory};
use crate::equations::{CompileOptions, Equations, Output, State, StateKind};
use crate::error::{Error, Result};
use crate::model::ElementId;

/// Output points when no interval is given: `t_end / DEFAULT_OUTPUT_INTERVALS`
/// apart.
pub const DEFAULT_OUTPUT_INTERVALS: u32 = 500;

/// The most numbers a trajectory keeps (rows × columns): 400 MB of values, held
/// twice over while rows become columns. A request for more is refused before
/// the run, with its size.
pub const MAX_TRAJECTORY_VALUES: usize = 50_000_000;

/// RK4's steps over the whole run when no step is given.
pub const DEFAULT_RK4_STEPS: u32 = 10_000;

/// The value of an input for one simulation, in place of the model's.
#[derive(Debug, Clone, PartialEq)]
pub enum InputLaw {
    /// An expression of `t` and the parameters, as text (`"sin(2*t)"`).
    Text(String),
    /// An expression of the equations' arena.
    Expr(ExprId),
    /// A constant.
    Constant(f64),
}

impl From<&str> for InputLaw {
    fn from(text: &str) -> Self {
        InputLaw::Text(text.to_string())
    }
}

impl From<String> for InputLaw {
    fn from(text: String) -> Self {
        InputLaw::Text(text)
    }
}

impl From<ExprId> for InputLaw {
    fn from(e: ExprId) -> Self {
        InputLaw::Expr(e)
    }
}

impl From<f64> for InputLaw {
    fn from(v: f64) -> Self {
        InputLaw::Constant(v)
    }
}

/// When to record the trajectory.
#[derive(Debug, Clone, PartialEq)]
enum Times {
    /// Every `dt` from 0, and the end time.
    Every(f64),
    /// At these times (ascending, in `[0, t_end]`).
    At(Vec<f64>),
}

/// A simulation of derived equations from `t = 0`, set up by chained calls and
/// started by [`Simulation::run`]; made by [`Equations::simulate`].
///
/// Defaults: Dormand–Prince 5(4) at `rtol = 1e-6`, `atol = 1e-9`, the model's
/// initial state and inputs, output every `t_end / 500`. RK4 takes
/// `t_end / 10 000` as its fixed step unless given [`Simulation::step`].
///
/// ```
/// use bondgraph::prelude::*;
///
/// let mut g = BondGraph::new("decay");
/// g.parameter("R", 2.0)?;
/// g.parameter("C", 0.5)?;
/// g.add("c", ElementKind::compliance("C"))?;
/// g.add("r", ElementKind::resistance("R"))?;
/// g.add("node", ElementKind::Zero)?;
/// g.bond("node", "c")?;
/// g.bond("node", "r")?;
/// g.initial("q_c", 1.0)?;
///
/// let mut eq = Equations::derive(&g)?;
/// let run = eq.simulate(2.0).every(0.5).rtol(1e-10).atol(1e-12).run()?;
/// // q' = -q / (R C): q(t) = exp(-t).
/// let q = run.state("q_c").unwrap();
/// for (t, q) in run.t().iter().zip(q) {
///     assert!((q - (-t).exp()).abs() < 1e-8);
/// }
/// # Ok::<(), bondgraph::Error>(())
/// ```
#[derive(Debug)]
#[must_use = "a simulation does nothing until `run` is called"]
pub struct Simulation<'a> {
    eq: &'a mut Equations,
    t_end: f64,
    options: Options,
    step: Option<f64>,
    times: Option<Times>,
    inputs: Vec<(String, InputLaw)>,
    initial: Vec<(String, f64)>,
    state: Option<Vec<f64>>,
    energy: bool,
    /// Extra columns: expressions recorded at the output times.
    recorded: Vec<(String, ExprId)>,
    /// Extra columns: integrals from 0, integrated with the model.
    accumulated: Vec<(String, ExprId)>,
}

impl Equations {
    /// A simulation of these equations from `t = 0` to `t_end`, with defaults
    /// for everything else (see [`Simulation`]).
    pub fn simulate(&mut self, t_end: f64) -> Simulation<'_> {
        Simulation {
            eq: self,
            t_end,
            options: Options::new(Method::Dopri5).rtol(1e-6).atol(1e-9),
            step: None,
            times: None,
            inputs: Vec::new(),
            initial: Vec::new(),
            state: None,
            energy: false,
            recorded: Vec::new(),
            accumulated: Vec::new(),
        }
    }
}

impl Simulation<'_> {
    /// Adds the energy balance to the trajectory ([`Trajectory::energy`]): the
    /// stored energy `H`, the power of the sources `P_sources` and of the
    /// resistors `P_dissipated`, and `energy_residual`, `H(t) − H(0) −
    /// ∫(P_sources − P_dissipated) dt`. The two integrals are integrated with
    /// the model, as two more states under the same error control, so the
    /// residual measures the integration error (it is zero for the exact
    /// solution, whose power balances).
    ///
    /// # Errors (of `run`)
    /// [`Error::StorageEnergy`] when a storage law has no supported integral.
    pub fn energy(mut self) -> Self {
        self.energy = true;
        self
    }

    /// Adds a column `name` holding `value`, an expression of the states,
    /// inputs and `t` in the equations' arena, at every output time; read it
    /// with [`Trajectory::energy`] (it follows the energy balance's columns).
    pub fn record(mut self, name: &str, value: ExprId) -> Self {
        self.recorded.push((name.to_string(), value));
        self
    }

    /// Adds a column `name` holding `∫₀ᵗ integrand dt`, integrated with the
    /// model as one more state under the same error control (as the energy
    /// balance integrates the powers); it follows the columns of
    /// [`Simulation::record`].
    pub fn accumulate(mut self, name: &str, integrand: ExprId) -> Self {
        self.accumulated.push((name.to_string(), integrand));
        self
    }

    /// The integration method (Dormand–Prince by default; Rodas4 for stiff
    /// models and mass matrices, with the symbolic Jacobian).
    pub fn method(mut self, method: Method) -> Self {
        self.options.method = method;
        self
    }
    /// Relative tolerance of the adaptive methods.
    pub fn rtol(mut self, rtol: f64) -> Self {
        self.options = self.options.rtol(rtol);
        self
    }
    /// Absolute tolerance of the adaptive methods.
    pub fn atol(mut self, atol: f64) -> Self {
        self.options = self.options.atol(atol);
        self
    }
    /// RK4's fixed step, or the first step of the adaptive methods.
    pub fn step(mut self, h: f64) -> Self {
        self.step = Some(h);
        self
    }
    /// The most steps the integrator may take (100 000 by default).
    pub fn max_steps(mut self, n: usize) -> Self {
        self.options = self.options.max_steps(n);
        self
    }
    /// Every integrator setting at once, replacing the method and tolerances
    /// set so far.
    pub fn options(mut self, options: Options) -> Self {
        self.options = options;
        self
    }
    /// Records the trajectory every `dt` from 0, and at the end time.
    pub fn every(mut self, dt: f64) -> Self {
        self.times = Some(Times::Every(dt));
        self
    }
    /// Records the trajectory at these times (ascending, within `[0, t_end]`).
    pub fn at(mut self, times: Vec<f64>) -> Self {
        self.times = Some(Times::At(times));
        self
    }
    /// Gives input `name` another value for this run.
    pub fn input(mut self, name: &str, law: impl Into<InputLaw>) -> Self {
        self.inputs.push((name.to_string(), law.into()));
        self
    }
    /// Starts state `name` at `value` instead of the model's initial value.
    pub fn initial(mut self, name: &str, value: f64) -> Self {
        self.initial.push((name.to_string(), value));
        self
    }
    /// Starts from this state (one value per state, in order), before the
    /// changes of [`Simulation::initial`].
    pub fn initial_state(mut self, x0: Vec<f64>) -> Self {
        self.state = Some(x0);
        self
    }

    /// Runs the simulation.
    ///
    /// # Errors
    /// [`Error::UnknownName`] for an input or state the equations do not have;
    /// [`Error::DerivativeState`] for the state of a storage element in
    /// derivative causality, which has none;
    /// [`Error::InExpression`] for an input law that does not parse;
    /// [`Error::InputWithoutValue`] for an input left without a value;
    /// [`Error::SimulationSettings`] for settings the integrator refuses
    /// (among them a model Rodas4 would have to hold in dense matrices beyond
    /// [`solver::MAX_DENSE_STATES`]: one with algebraic loops or a mass matrix);
    /// [`Error::TrajectoryTooLarge`] for a trajectory that would not fit in memory;
    /// [`Error::Simulation`] when the integration fails (with its time and,
    /// when an evaluation failed, the cause).
    pub fn run(self) -> Result<Trajectory> {
        self.run_with_progress(|_| {})
    }

    /// As [`Simulation::run`], calling `progress` with the time reached after
    /// every accepted step.
    ///
    /// # Errors
    /// As [`Simulation::run`].
    pub fn run_with_progress(mut self, progress: impl FnMut(f64)) -> Result<Trajectory> {
        let times = self.output_times()?;
        let columns = self.eq.states.len() + self.eq.outputs.len() + self.eq.inputs.len();
        if times.len().saturating_mul(columns) > MAX_TRAJECTORY_VALUES {
            return Err(Error::TrajectoryTooLarge {
                rows: times.len(),
                columns,
                bytes: times.len().saturating_mul(columns).saturating_mul(8),
            });
        }
        let mut x0 = self.initial_values()?;
        let options = self.integrator_options();
        let mut compile = CompileOptions::new().jacobian(options.method == Method::Rodas4);
        for (name, law) in std::mem::take(&mut self.inputs) {
            let value = self.input_value(&name, &law)?;
            compile = compile.input(&name, value);
        }
        // The balance's H and powers and the recorded expressions join the
        // outputs, the integrals (the balance's two first) the states, in a
        // copy of the equations.
        let (mut recorded, mut accumulated) = match self.energy {
            true => energy_columns(self.eq)?,
            false => (Vec::new(), Vec::new()),
        };
        recorded.append(&mut self.recorded);
        accumulated.append(&mut self.accumulated);
        x0.extend(accumulated.iter().map(|_| 0.0));
        let mut extended = match recorded.is_empty() && accumulated.is_empty() {
            true => None,
            false => Some(with_columns(self.eq, &recorded, &accumulated)),
        };
        let (n, outputs) = (self.eq.states.len(), self.eq.outputs.len());
        let names: Vec<String> = self
            .eq
            .states
            .iter()
            .map(|s| &s.name)
            .chain(self.eq.outputs.iter().map(|o| &o.name))
            .chain(self.eq.inputs.iter().map(|u| &u.name))
            .cloned()
            .collect();
        let eq: &mut Equations = match extended.as_mut() {
            Some(extended) => extended,
            None => &mut *self.eq,
        };
        let clock = Instant::now();
        let sys = ModelSystem::new(eq.compile_with(&compile)?);
        let compiling = clock.elapsed();
        let clock = Instant::now();
        let integrator = Integrator::new(&sys, 0.0, &x0, self.t_end, options)
            .map_err(Error::SimulationSettings)?;
        let mut solution = integrator
            .solve_at_with_progress(&times, progress)
            .map_err(|error| Error::Simulation {
                error,
                cause: sys.take_failure().map(Box::new),
            })?;
        let integrating = clock.elapsed();
        let mut compiled = sys.compiled();
        let width = compiled.output_count() + compiled.input_count();
        let mut observed = Vec::with_capacity(solution.t.len());
        // The extra columns: the recorded outputs, then the integrals.
        let mut extra: Vec<Vec<f64>> = vec![Vec::new(); recorded.len() + accumulated.len()];
        for (t, x) in solution.t.iter().zip(solution.x.iter_mut()) {
            let mut y = vec![0.0; width];
            compiled.observe(*t, x, &mut y)?;
            if extended.is_some() {
                // The extra outputs follow the model's own, the integrals its states.
                let values: Vec<f64> = y.drain(outputs..outputs + recorded.len()).collect();
                let integrals = x.split_off(n);
                for (column, v) in extra.iter_mut().zip(values.iter().chain(&integrals)) {
                    column.push(*v);
                }
            }
            observed.push(y);
        }
        let mut trajectory = Trajectory::from_rows(
            solution.t,
            names,
            [n, outputs],
            solution.x,
            observed,
            solution.stats,
            [compiling, integrating],
        );
        let names = recorded.iter().chain(&accumulated).map(|(name, _)| name);
        let mut columns: Vec<(&String, Vec<f64>)> = names.zip(extra).collect();
        if self.energy {
            // The balance's columns come first: H and the powers, then their
            // integrals, which only enter the residual.
            let mut balance = columns.drain(..BALANCE_OUTPUTS.len() + BALANCE_INTEGRALS.len());
            let mut next = || balance.next().map(|(_, c)| c).unwrap_or_default();
            let (h, supplied, dissipated, e_in, e_out) = (next(), next(), next(), next(), next());
            let h0 = h.first().copied().unwrap_or(0.0);
            let residual = h
                .iter()
                .zip(e_in.iter().zip(&e_out))
                .map(|(h, (i, o))| h - h0 - (i - o))
                .collect();
            trajectory.push_energy("H", h);
            trajectory.push_energy("P_sources", supplied);
            trajectory.push_energy("P_dissipated", dissipated);
            trajectory.push_energy("energy_residual", residual);
        }
        for (name, column) in columns {
            trajectory.push_energy(name, column);
        }
        Ok(trajectory)
    }

    fn output_times(&self) -> Result<Vec<f64>> {
        let every = match &self.times {
            Some(Times::At(times)) => return Ok(times.clone()),
            Some(Times::Every(dt)) => *dt,
            None => self.t_end / f64::from(DEFAULT_OUTPUT_INTERVALS),
        };
        solver::output_times(self.t_end, every).map_err(Error::SimulationSettings)
    }

    fn initial_values(&self) -> Result<Vec<f64>> {
        let mut x0 = match &self.state {
            Some(x0) => x0.clone(),
            None => self.eq.initial_state(),
        };
        for (name, value) in &self.initial {
            let i = self
                .eq
                .state_index(name)
                .ok_or_else(|| self.eq.not_a_state(name))?;
            if let Some(slot) = x0.get_mut(i) {
                *slot = *value;
            }
        }
        Ok(x0)
    }

    fn integrator_options(&self) -> Options {
        let options = self.options.clone();
        if options.method != Method::Rk4 {
            return match self.step {
                Some(h) => options.initial_step(h),
                None => options,
            };
        }
        match (self.step, options.fixed_step) {
            (Some(h), _) => options.fixed_step(h),
            (None, Some(_)) => options,
            (None, None) => {
                let h = self.t_end / f64::from(DEFAULT_RK4_STEPS);
                options.fixed_step(h)
            }
        }
    }

    fn input_value(&mut self, name: &str, law: &InputLaw) -> Result<ExprId> {
        if !self.eq.inputs.iter().any(|u| u.name == name) {
            return Err(Error::UnknownName {
                what: "input",
                name: name.to_string(),
            });
        }
        match law {
            InputLaw::Text(text) => self.eq.parse_law_of_time(name, text),
            InputLaw::Expr(e) => Ok(*e),
            InputLaw::Constant(v) => Ok(self.eq.arena.num(*v)),
        }
    }
}

/// The energy balance's outputs (H, P_sources, P_dissipated) and integrals.
const BALANCE_OUTPUTS: [&str; 3] = ["H", "P_sources", "P_dissipated"];
const BALANCE_INTEGRALS: [&str; 2] = ["E_sources", "E_dissipated"];

/// Extra columns by name, with their expressions.
type Columns = Vec<(String, ExprId)>;

/// The energy balance's outputs, H and the two powers, and the two powers
/// again as the integrands of `∫P_sources dt` and `∫P_dissipated dt`.
fn energy_columns(eq: &mut Equations) -> Result<(Columns, Columns)> {
    let stored = eq.storage_energies()?;
    let energy = eq.energy();
    let h = match energy.stored {
        Some(h) => h,
        None => {
            let terms: Vec<ExprId> = stored.iter().map(|(_, h)| *h).collect();
            eq.arena.sum(&terms)
        }
    };
    let named = |names: &[&str], values: &[ExprId]| {
        names
            .iter()
            .zip(values)
            .map(|(n, v)| (n.to_string(), *v))
            .collect()
    };
    Ok((
        named(&BALANCE_OUTPUTS, &[h, energy.sources, energy.dissipated]),
        named(&BALANCE_INTEGRALS, &[energy.sources, energy.dissipated]),
    ))
}

/// A copy of `eq` with one more state per integral (its derivative the
/// integrand, from 0) and one more output per recorded expression, after the
/// model's own.
fn with_columns(
    eq: &Equations,
    recorded: &[(String, ExprId)],
    accumulated: &[(String, ExprId)],
) -> Equations {
    let mut extended = eq.clone();
    let a = &mut extended.arena;
    let n = extended.states.len();
    for (name, integrand) in accumulated {
        let symbol = a.symbol(SymbolKind::State, &format!("%{name}"));
        extended.states.push(State {
            name: name.clone(),
            // Not an element's state: the element is only a label here, never
            // shown (these states leave the trajectory).
            element: eq.states.first().map_or(ElementId::new(0), |s| s.element),
            kind: StateKind::Q,
            symbol,
            initial: 0.0,
        });
        extended.rhs.push(*integrand);
    }
    if let Some(mass) = extended.mass.as_mut() {
        let one = a.num(1.0);
        mass.extend((n..n + accumulated.len()).map(|i| (i, i, one)));
    }
    for (name, value) in recorded {
        extended.outputs.push(Output {
            name: name.clone(),
            value: *value,
        });
    }
    extended
}
