//! Derived equations compiled for fast numeric evaluation.
//!
//! Parameters are replaced by their values (so constants fold), inputs by their
//! expressions of `t`, and every right-hand side, residual and Jacobian entry is
//! compiled into one [`Tape`] each (right-hand sides and Jacobians with common
//! factors pulled out of their sums first). Implicit algebraic unknowns are solved by
//! a globalised Newton's method at every evaluation, warm-started from the previous
//! solution.

use std::collections::HashMap;

use super::{Equations, root};
use crate::error::{Error, Result};
use symbolic::{Backend, ExprId, Tape};

/// Equations ready for numeric evaluation: `E(x)·ẋ = f(x, t)` (E = identity unless
/// [`Compiled::has_mass_matrix`]).
#[derive(Debug, Clone)]
pub struct Compiled {
    n: usize,
    /// f, inputs `[x, z, t]`.
    rhs: Tape,
    /// ∂f/∂x as (row, column) entries, same inputs.
    jacobian: Option<Tape>,
    jacobian_pattern: Vec<(usize, usize)>,
    /// ∂f/∂t of the rows that mention `t` (same inputs), compiled with the
    /// Jacobian; `None` without it or when some law has no derivative in `t`.
    time_derivative: Option<(Tape, Vec<usize>)>,
    /// E(x) entries, inputs `[x, z, t]`.
    mass: Option<(Tape, Vec<(usize, usize)>)>,
    /// True when E depends on neither the states nor time.
    mass_constant: bool,
    /// Sensor outputs, then the inputs' values; same inputs.
    observed: Tape,
    output_count: usize,
    algebraic: Option<Algebraic>,
    /// Inputs `[x, z, t]` and then work space, shared by all the tapes.
    frame: Vec<f64>,
    /// Values of Jacobian or mass-matrix entries, before scattering.
    entries: Vec<f64>,
}

/// The implicit part: residuals r(x, z, t) = 0 and ∂r/∂z.
#[derive(Debug, Clone)]
struct Algebraic {
    residual: Tape,
    jacobian: Tape,
    z: Vec<f64>,
}

/// The algebraic residuals as [`root::solve`] sees them: z written into the
/// frame beside x and t, then the tapes run.
struct Unknowns<'a> {
    frame: &'a mut [f64],
    n: usize,
    residual: &'a Tape,
    jacobian: &'a Tape,
}

impl root::Residual for Unknowns<'_> {
    fn residual(&mut self, z: &[f64], r: &mut [f64]) {
        self.frame[self.n..self.n + z.len()].copy_from_slice(z);
        let len = self.residual.frame_len();
        self.residual.eval_frame(&mut self.frame[..len], r);
    }

    fn jacobian(&mut self, z: &[f64], j: &mut [f64]) {
        self.frame[self.n..self.n + z.len()].copy_from_slice(z);
        let len = self.jacobian.frame_len();
        self.jacobian.eval_frame(&mut self.frame[..len], j);
    }
}

/// What [`Equations::compile_with`] builds, beyond the right-hand side.
#[derive(Debug, Clone)]
pub struct CompileOptions {
    inputs: HashMap<String, ExprId>,
    jacobian: bool,
}

impl Default for CompileOptions {
    fn default() -> Self {
        CompileOptions {
            inputs: HashMap::new(),
            jacobian: true,
        }
    }
}

impl CompileOptions {
    /// The model's inputs, with the symbolic Jacobian.
    pub fn new() -> Self {
        Self::default()
    }
    /// Gives input `name` the value `value` (an expression of `t` and the
    /// parameters, in the equations' arena) in place of the model's.
    pub fn input(mut self, name: &str, value: ExprId) -> Self {
        self.inputs.insert(name.to_string(), value);
        self
    }
    /// Whether to form the symbolic Jacobian (on by default). Explicit methods
    /// never ask for it, and for large models it is most of the compile time;
    /// without it [`Compiled::jacobian`] reports it unavailable.
    pub fn jacobian(mut self, on: bool) -> Self {
        self.jacobian = on;
        self
    }
}

impl Equations {
    /// Compiles the equations for numeric evaluation, with the model's inputs
    /// and the symbolic Jacobian.
    ///
    /// # Errors
    /// [`Error::InputWithoutValue`] for an input with no expression; differentiation
    /// errors for the Jacobians.
    pub fn compile(&mut self) -> Result<Compiled> {
        self.compile_with(&CompileOptions::new())
    }

    /// As [`Equations::compile`], with other inputs or without the Jacobian.
    ///
    /// # Errors
    /// As [`Equations::compile`].
    pub fn compile_with(&mut self, options: &CompileOptions) -> Result<Compiled> {
        let jacobian = options.jacobian;
        let mut map = self.parameter_values();
        let mut input_values = Vec::with_capacity(self.inputs.len());
        for u in &self.inputs {
            let value = options.inputs.get(&u.name).copied().or(u.value);
            match value {
                Some(v) => {
                    let v = self.arena.substitute(v, &map);
                    map.insert(u.symbol, v);
                    input_values.push(v);
                }
                None => {
                    return Err(Error::InputWithoutValue {
                        input: u.name.clone(),
                    });
                }
            }
        }
        let n = self.states.len();
        let xs: Vec<ExprId> = self.states.iter().map(|s| s.symbol).collect();
        let zs: Vec<ExprId> = self.algebraic.iter().map(|a| a.unknown).collect();
        let t = self.arena.time();
        let leaves: Vec<ExprId> = xs.iter().chain(&zs).copied().chain([t]).collect();
        let numeric = |eq: &mut Equations, es: &[ExprId]| eq.arena.substitute_all(es, &map);
        let rhs = numeric(self, &self.rhs.clone());
        let mut jacobian_pattern = Vec::new();
        let mut jacobian_entries = Vec::new();
        // Only the states an equation mentions can have a non-zero entry: look
        // them up from its free symbols rather than testing every state.
        let state_index: HashMap<ExprId, usize> =
            xs.iter().enumerate().map(|(j, &x)| (x, j)).collect();
        for (i, &f) in rhs.iter().enumerate().filter(|_| jacobian) {
            let mut columns: Vec<usize> = self
                .arena
                .free_symbols(f)
                .iter()
                .filter_map(|s| state_index.get(s).copied())
                .collect();
            columns.sort_unstable();
            let vars: Vec<ExprId> = columns.iter().map(|&j| xs[j]).collect();
            jacobian_entries.extend(self.arena.gradient(f, &vars)?);
            jacobian_pattern.extend(columns.into_iter().map(|j| (i, j)));
        }
        let time_derivative = match jacobian {
            true => self.time_derivative(&rhs, &leaves)?,
            false => None,
        };
        let mut mass_constant = true;
        let mass = match self.mass.clone() {
            Some(entries) => {
                let pattern: Vec<(usize, usize)> =
                    entries.iter().map(|&(i, j, _)| (i, j)).collect();
                let values: Vec<ExprId> = entries.iter().map(|&(_, _, e)| e).collect();
                let values = numeric(self, &values);
                mass_constant = values
                    .iter()
                    .all(|&v| self.arena.free_symbols(v).is_empty());
                Some((Tape::compile(&self.arena, &values, &leaves)?, pattern))
            }
            None => None,
        };
        let algebraic = if zs.is_empty() {
            None
        } else {
            let residuals: Vec<ExprId> = self.algebraic.iter().map(|a| a.residual).collect();
            let residuals = numeric(self, &residuals);
            let mut entries = Vec::with_capacity(zs.len() * zs.len());
            for &r in &residuals {
                for &z in &zs {
                    entries.push(self.arena.diff(r, z)?);
                }
            }
            let m = zs.len();
            Some(Algebraic {
                residual: Tape::compile(&self.arena, &residuals, &leaves)?,
                jacobian: Tape::compile(&self.arena, &entries, &leaves)?,
                z: vec![0.0; m],
            })
        };
        // What runs at every step is factored (fewer operations; the printed
        // equations keep their canonical form).
        let rhs = self.arena.factor_sums(&rhs);
        // Simulations start on quickly made code while native code is generated.
        let rhs_tape = Tape::compile_with(&self.arena, &rhs, &leaves, Backend::Tiered)?;
        let outputs: Vec<ExprId> = self.outputs.iter().map(|o| o.value).collect();
        let mut observed = numeric(self, &outputs);
        observed.extend(input_values);
        // Outputs and inputs are read at output times, not at every step: the
        // interpreter's cheaper compile wins.
        let observed = Tape::compile_with(&self.arena, &observed, &leaves, Backend::Interpreter)?;
        let jacobian = match jacobian {
            true => {
                let entries = self.arena.factor_sums(&jacobian_entries);
                Some(Tape::compile(&self.arena, &entries, &leaves)?)
            }
            false => None,
        };
        let frame_len = [
            Some(rhs_tape.frame_len()),
            jacobian.as_ref().map(Tape::frame_len),
            time_derivative.as_ref().map(|(tape, _)| tape.frame_len()),
            Some(observed.frame_len()),
            mass.as_ref().map(|(m, _)| m.frame_len()),
            algebraic
                .as_ref()
                .map(|a| a.residual.frame_len().max(a.jacobian.frame_len())),
        ]
        .into_iter()
        .flatten()
        .max()
        .unwrap_or(0);
        let entries = vec![
            0.0;
            jacobian_pattern
                .len()
                .max(mass.as_ref().map_or(0, |(_, p)| p.len()))
                .max(time_derivative.as_ref().map_or(0, |(_, rows)| rows.len()))
        ];
        Ok(Compiled {
            n,
            entries,
            rhs: rhs_tape,
            jacobian,
            jacobian_pattern,
            time_derivative,
            mass,
            mass_constant,
            observed,
            output_count: self.outputs.len(),
            algebraic,
            frame: vec![0.0; frame_len],
        })
    }
}

impl Equations {
    /// The tape of `∂f/∂t` for the rows of the numeric right-hand side `rhs` that
    /// mention `t`, with those rows (an autonomous model has none: its tape
    /// computes nothing). `None` when a row has no derivative in `t` (an external
    /// function without its partial), for which the solver differences instead.
    fn time_derivative(
        &mut self,
        rhs: &[ExprId],
        leaves: &[ExprId],
    ) -> Result<Option<(Tape, Vec<usize>)>> {
        let t = self.arena.time();
        let rows: Vec<usize> = (0..rhs.len())
            .filter(|&i| self.arena.depends_on(rhs[i], t))
            .collect();
        let mut entries = Vec::with_capacity(rows.len());
        for &i in &rows {
            match self.arena.diff(rhs[i], t) {
                Ok(d) => entries.push(d),
                Err(_) => return Ok(None),
            }
        }
        let entries = self.arena.factor_sums(&entries);
        Ok(Some((Tape::compile(&self.arena, &entries, leaves)?, rows)))
    }
}

impl Compiled {
    /// Number of states.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Number of sensor outputs.
    pub fn output_count(&self) -> usize {
        self.output_count
    }

    /// Number of inputs.
    pub fn input_count(&self) -> usize {
        self.observed.n_outputs() - self.output_count
    }

    /// True when the equations are `E(x)·ẋ = f` with a non-identity `E`.
    pub fn has_mass_matrix(&self) -> bool {
        self.mass.is_some()
    }

    /// True when `E` (if any) depends on neither the states nor time.
    pub fn mass_is_constant(&self) -> bool {
        self.mass_constant
    }

    /// The sensor outputs at (x, t), then the inputs' values, into `y` (of
    /// length [`Compiled::output_count`] + [`Compiled::input_count`]).
    ///
    /// # Errors
    /// As [`Compiled::rhs`].
    pub fn observe(&mut self, t: f64, x: &[f64], y: &mut [f64]) -> Result<()> {
        self.prepare(t, x)?;
        self.observed
            .eval_frame(&mut self.frame[..self.observed.frame_len()], y);
        Ok(())
    }

    /// Writes `x` and `t` into the frame's inputs and solves the algebraic
    /// unknowns.
    fn prepare(&mut self, t: f64, x: &[f64]) -> Result<()> {
        let n = self.n;
        self.frame[..n].copy_from_slice(x);
        // `t` is the last input of every tape.
        self.frame[self.rhs.n_inputs() - 1] = t;
        let Some(alg) = self.algebraic.as_mut() else {
            return Ok(());
        };
        let mut unknowns = Unknowns {
            frame: &mut self.frame,
            n,
            residual: &alg.residual,
            jacobian: &alg.jacobian,
        };
        let solved = root::solve(&mut unknowns, &mut alg.z);
        // The tapes read z from the frame: leave the solution there.
        self.frame[n..n + alg.z.len()].copy_from_slice(&alg.z);
        if solved {
            Ok(())
        } else {
            Err(Error::AlgebraicFailure { t })
        }
    }

    /// The right-hand side's helper thread, for the integrator's vector work
    /// (what the `solver` crate's `System::in_halves` asks for).
    pub fn halves(&self) -> symbolic::Halves<'_> {
        self.rhs.halves()
    }

    /// f(x, t) into `dx`.
    ///
    /// # Errors
    /// [`Error::AlgebraicFailure`] when Newton's method does not converge for the
    /// algebraic unknowns.
    pub fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<()> {
        self.prepare(t, x)?;
        self.rhs
            .eval_frame(&mut self.frame[..self.rhs.frame_len()], dx);
        Ok(())
    }

    /// The (row, column) entries of ∂f/∂x that can be non-zero (a state an
    /// equation mentions), in the order [`Compiled::sparse_jacobian`] writes
    /// them; `None` when the Jacobian is unavailable (as for
    /// [`Compiled::jacobian`]).
    pub fn jacobian_pattern(&self) -> Option<&[(usize, usize)]> {
        match self.algebraic.is_some() || self.jacobian.is_none() {
            true => None,
            false => Some(&self.jacobian_pattern),
        }
    }

    /// ∂f/∂x at (x, t) at the entries of [`Compiled::jacobian_pattern`], in its
    /// order. Returns `false` (and leaves `values` alone) when it is unavailable.
    ///
    /// # Errors
    /// As [`Compiled::rhs`].
    pub fn sparse_jacobian(&mut self, t: f64, x: &[f64], values: &mut [f64]) -> Result<bool> {
        if self.jacobian_pattern().is_none() {
            return Ok(false);
        }
        self.prepare(t, x)?;
        let tape = self.jacobian.as_ref().expect("checked above");
        tape.eval_frame(&mut self.frame[..tape.frame_len()], values);
        Ok(true)
    }

    /// ∂f/∂x at (x, t) into a dense row-major `n × n` slice. Returns `false`
    /// (and leaves `jac` alone) when compiled without it, or when the model has
    /// algebraic unknowns: their
    /// dependence on x would need the implicit-function correction, so callers
    /// should fall back to finite differences.
    ///
    /// # Errors
    /// As [`Compiled::rhs`].
    pub fn jacobian(&mut self, t: f64, x: &[f64], jac: &mut [f64]) -> Result<bool> {
        let mut values = std::mem::take(&mut self.entries);
        let available = self.sparse_jacobian(t, x, &mut values[..self.jacobian_pattern.len()]);
        if let Ok(true) = available {
            jac.fill(0.0);
            for (&(i, j), v) in self.jacobian_pattern.iter().zip(&values) {
                jac[i * self.n + j] = *v;
            }
        }
        self.entries = values;
        available
    }

    /// ∂f/∂t at (x, t) into `dfdt` (length [`Compiled::dim`]; zero for the rows
    /// that do not mention `t`). Returns `false` (and leaves `dfdt` alone) when
    /// it is unavailable, as for [`Compiled::jacobian`].
    ///
    /// # Errors
    /// As [`Compiled::rhs`].
    pub fn time_derivative(&mut self, t: f64, x: &[f64], dfdt: &mut [f64]) -> Result<bool> {
        if self.algebraic.is_some() {
            return Ok(false);
        }
        let autonomous = match &self.time_derivative {
            None => return Ok(false),
            Some((_, rows)) => rows.is_empty(),
        };
        dfdt.fill(0.0);
        if autonomous {
            return Ok(true);
        }
        self.prepare(t, x)?;
        let (tape, rows) = self.time_derivative.as_ref().expect("checked above");
        let values = &mut self.entries[..rows.len()];
        tape.eval_frame(&mut self.frame[..tape.frame_len()], values);
        for (&i, v) in rows.iter().zip(values.iter()) {
            dfdt[i] = *v;
        }
        Ok(true)
    }

    /// E(x) into a dense row-major `n × n` slice (identity without a mass matrix).
    pub fn mass_matrix(&mut self, t: f64, x: &[f64], mass: &mut [f64]) -> Result<()> {
        mass.fill(0.0);
        let n = self.n;
        match &self.mass {
            None => {
                for i in 0..n {
                    mass[i * n + i] = 1.0;
                }
            }
            Some(_) => {
                self.prepare(t, x)?;
                let (tape, pattern) = self.mass.as_ref().expect("checked above");
                let values = &mut self.entries[..pattern.len()];
                tape.eval_frame(&mut self.frame[..tape.frame_len()], values);
                for (&(i, j), v) in pattern.iter().zip(values.iter()) {
                    mass[i * n + j] = *v;
                }
            }
        }
        Ok(())
    }
}
