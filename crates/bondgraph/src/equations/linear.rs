//! Jacobians, state-space matrices of linear and affine models, and linearisation.

use std::collections::HashMap;

use nalgebra::{DMatrix, DVector};

use super::Equations;
use crate::error::{Error, Result};
use symbolic::{Arena, ExprId};

/// `ẋ = A·x + B·u + e`, `y = C·x + D·u + e_y` with numbers (parameter values
/// substituted). The model is linear when both constant terms are zero, affine
/// when they are not (a constant source such as gravity).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel {
    /// ∂f/∂x.
    pub a: DMatrix<f64>,
    /// ∂f/∂u.
    pub b: DMatrix<f64>,
    /// ∂y/∂x.
    pub c: DMatrix<f64>,
    /// ∂y/∂u.
    pub d: DMatrix<f64>,
    /// The constant term of the state equations (f at x = 0, u = 0 for an
    /// affine model), one entry per state.
    pub e: DVector<f64>,
    /// The constant term of the outputs, one entry per output.
    pub e_y: DVector<f64>,
}

impl LinearModel {
    /// True when both constant terms are zero: `ẋ = A·x + B·u`, `y = C·x + D·u`.
    pub fn is_linear(&self) -> bool {
        self.e.iter().chain(self.e_y.iter()).all(|&v| v == 0.0)
    }
}

/// Where the state-space matrices are taken.
#[derive(Clone, Copy)]
enum At<'a> {
    /// Exactly: every entry and constant term must be a number (an affine model).
    Exact,
    /// At states `x`, inputs `u` and time `t` (a linearisation).
    Point { x: &'a [f64], u: &'a [f64], t: f64 },
}

impl Equations {
    /// The state and input symbols, in order.
    fn state_and_input_symbols(&self) -> (Vec<ExprId>, Vec<ExprId>) {
        (
            self.states.iter().map(|s| s.symbol).collect(),
            self.inputs.iter().map(|u| u.symbol).collect(),
        )
    }

    /// A, B, C, D and the constant terms when the model is explicit and affine:
    /// every Jacobian entry with respect to the states and inputs is a constant
    /// once the parameters have their values, and so is f(0, 0) (time appears only
    /// through the inputs). `None` otherwise: nonlinear, time-varying or implicit,
    /// or with `sign` or `step` of a state or input (whose derivative is taken as
    /// zero although they jump).
    ///
    /// # Errors
    /// [`Error::NonFiniteEntry`] when an entry or a constant term is infinite or
    /// NaN (a parameter value that overflows); when an expression cannot be
    /// differentiated.
    pub fn affine_model(&mut self) -> Result<Option<LinearModel>> {
        if !self.is_explicit() {
            return Ok(None);
        }
        self.affine_parts()
    }

    /// [`Equations::affine_model`] when it is linear (both constant terms zero).
    ///
    /// # Errors
    /// As [`Equations::affine_model`].
    pub fn linear_model(&mut self) -> Result<Option<LinearModel>> {
        Ok(self.affine_model()?.filter(LinearModel::is_linear))
    }

    /// The affine form of the right-hand sides as they are, also when they are the
    /// `f` of `E(x)·ẋ = f` (`A` is then ∂f/∂x, not the matrix of `ẋ`). `None` when
    /// the model has implicit algebraic unknowns, or as [`Equations::affine_model`].
    pub(super) fn affine_parts(&mut self) -> Result<Option<LinearModel>> {
        if !self.algebraic.is_empty() {
            return Ok(None);
        }
        self.state_space(At::Exact)
    }

    /// Linearisation at an operating point: the Jacobians evaluated at states
    /// `x0`, inputs `u0` and time `t0`, and the constant terms that make
    /// `A·x + B·u + e` the tangent of f there (`e = f(x0, u0, t0) − A·x0 − B·u0`,
    /// likewise `e_y` for the outputs).
    ///
    /// # Errors
    /// [`Error::WrongLength`] when `x0` or `u0` has the wrong length, an error for
    /// implicit models ([`Error::NotExplicit`]), [`Error::NonFiniteEntry`] for an
    /// entry that is not finite there, or when evaluation fails.
    pub fn linearize(&mut self, x0: &[f64], u0: &[f64], t0: f64) -> Result<LinearModel> {
        if !self.is_explicit() {
            return Err(Error::NotExplicit);
        }
        for (what, given, expected) in [
            ("states", x0.len(), self.states.len()),
            ("inputs", u0.len(), self.inputs.len()),
        ] {
            if given != expected {
                return Err(Error::WrongLength {
                    what: what.to_string(),
                    expected,
                    found: given,
                });
            }
        }
        let at = At::Point {
            x: x0,
            u: u0,
            t: t0,
        };
        let model = self.state_space(at)?;
        Ok(model.expect("evaluation gives every entry a value"))
    }

    /// Which state-space form the explicit model takes, without forming its
    /// matrices (for a large model they would not fit in memory): what
    /// [`Equations::affine_model`] would find.
    ///
    /// # Errors
    /// As [`Equations::affine_model`].
    pub fn form(&mut self) -> Result<Form> {
        if !self.is_explicit() {
            return Ok(Form::Neither);
        }
        let mut constant = false;
        let affine = self.visit_state_space(At::Exact, &mut |block, _, _, v| {
            constant |= matches!(block, Block::E | Block::Ey) && v != 0.0;
        })?;
        Ok(match (affine, constant) {
            (false, _) => Form::Neither,
            (true, false) => Form::Linear,
            (true, true) => Form::Affine,
        })
    }

    /// The four Jacobian blocks and the two constant terms, taken `at` a point or
    /// exactly (`None`: not affine).
    fn state_space(&mut self, at: At) -> Result<Option<LinearModel>> {
        let (n, m, p) = (self.states.len(), self.inputs.len(), self.outputs.len());
        let mut model = LinearModel {
            a: DMatrix::zeros(n, n),
            b: DMatrix::zeros(n, m),
            c: DMatrix::zeros(p, n),
            d: DMatrix::zeros(p, m),
            e: DVector::zeros(n),
            e_y: DVector::zeros(p),
        };
        let affine = self.visit_state_space(at, &mut |block, i, j, v| match block {
            Block::A => model.a[(i, j)] = v,
            Block::B => model.b[(i, j)] = v,
            Block::C => model.c[(i, j)] = v,
            Block::D => model.d[(i, j)] = v,
            Block::E => model.e[i] = v,
            Block::Ey => model.e_y[i] = v,
        })?;
        Ok(affine.then_some(model))
    }

    /// Calls `visit` with every entry of the state-space model that can be
    /// non-zero (the Jacobian entries of the variables an expression uses, then
    /// the constant terms), parameter values substituted, taken `at` a point or
    /// exactly. `false` (entries visited so far aside) when it is not affine.
    fn visit_state_space(
        &mut self,
        at: At,
        visit: &mut dyn FnMut(Block, usize, usize, f64),
    ) -> Result<bool> {
        let params = self.parameter_values();
        let (xs, us) = self.state_and_input_symbols();
        let outputs: Vec<ExprId> = self.outputs.iter().map(|o| o.value).collect();
        let rhs = self.rhs.clone();
        let vars: Vec<ExprId> = xs.iter().chain(&us).copied().collect();
        let roots: Vec<ExprId> = rhs.iter().chain(&outputs).copied().collect();
        if matches!(at, At::Exact) && self.arena.jumps_in(&roots, &vars) {
            return Ok(false);
        }
        // Each variable's column, in its block: states, then inputs.
        let column: HashMap<ExprId, (bool, usize)> = xs
            .iter()
            .enumerate()
            .map(|(j, &x)| (x, (true, j)))
            .chain(us.iter().enumerate().map(|(j, &u)| (u, (false, j))))
            .collect();
        let (x0, u0) = match at {
            At::Exact => (vec![0.0; xs.len()], vec![0.0; us.len()]),
            At::Point { x, u, .. } => (x.to_vec(), u.to_vec()),
        };
        let point = Point {
            at,
            values: vars
                .iter()
                .copied()
                .zip(x0.iter().chain(&u0).copied())
                .collect(),
            time: self.arena.lookup_time(),
        };
        let mut at_point = params.clone();
        if matches!(at, At::Exact) {
            let zero = self.arena.num(0.0);
            at_point.extend(vars.iter().map(|&v| (v, zero)));
        }
        let state_names: Vec<String> = self.states.iter().map(|s| s.name.clone()).collect();
        let output_names: Vec<String> = self.outputs.iter().map(|o| o.name.clone()).collect();
        let input_names: Vec<String> = self.inputs.iter().map(|u| u.name.clone()).collect();
        for ((on_x, on_u, constant), exprs, rows) in [
            ((Block::A, Block::B, Block::E), &rhs, &state_names),
            ((Block::C, Block::D, Block::Ey), &outputs, &output_names),
        ] {
            for (i, &expr) in exprs.iter().enumerate() {
                // What the tangent's linear part gives at (x0, u0).
                let mut linear_part = 0.0;
                let mut used: Vec<(bool, usize)> = self
                    .arena
                    .free_symbols(expr)
                    .iter()
                    .filter_map(|s| column.get(s).copied())
                    .collect();
                // States first, each block in column order.
                used.sort_unstable_by_key(|&(on_state, j)| (!on_state, j));
                for (on_state, j) in used {
                    let (block, var, names, value) = match on_state {
                        true => (on_x, xs[j], &state_names, x0[j]),
                        false => (on_u, us[j], &input_names, u0[j]),
                    };
                    let entry = self.arena.diff(expr, var)?;
                    let entry = self.arena.substitute(entry, &params);
                    let Some(v) = point.number(&self.arena, entry)? else {
                        return Ok(false);
                    };
                    let v = finite(v, block.name(), &rows[i], Some(&names[j]))?;
                    linear_part += v * value;
                    visit(block, i, j, v);
                }
                let at_origin = self.arena.substitute(expr, &at_point);
                let Some(v) = point.number(&self.arena, at_origin)? else {
                    return Ok(false);
                };
                visit(
                    constant,
                    i,
                    0,
                    finite(v - linear_part, constant.name(), &rows[i], None)?,
                );
            }
        }
        Ok(true)
    }
}

/// How the right-hand sides and outputs depend on the states and inputs
/// ([`Equations::form`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    /// `ẋ = A·x + B·u`, `y = C·x + D·u`.
    Linear,
    /// `ẋ = A·x + B·u + e`, `y = C·x + D·u + e_y`, with `e` or `e_y` not zero.
    Affine,
    /// Neither: nonlinear, time-varying outside the inputs, or implicit.
    Neither,
}

/// The parts of a [`LinearModel`].
#[derive(Clone, Copy)]
enum Block {
    A,
    B,
    C,
    D,
    E,
    Ey,
}

impl Block {
    /// The name errors give.
    fn name(self) -> &'static str {
        match self {
            Block::A => "A",
            Block::B => "B",
            Block::C => "C",
            Block::D => "D",
            Block::E => "e",
            Block::Ey => "e_y",
        }
    }
}

/// The values of [`At`], ready to turn expressions into numbers.
struct Point<'a> {
    at: At<'a>,
    /// The states' and inputs' values at a point (zero when exact).
    values: HashMap<ExprId, f64>,
    /// The handle of `t`, when some expression uses it.
    time: Option<ExprId>,
}

impl Point<'_> {
    /// The value of `e` (parameters substituted): at the point, or exactly when
    /// `e` is a constant (`None` when it is not).
    fn number(&self, arena: &Arena, e: ExprId) -> Result<Option<f64>> {
        match self.at {
            At::Exact if !arena.free_symbols(e).is_empty() => Ok(None),
            At::Exact => Ok(Some(arena.eval(e, &|_| None)?)),
            At::Point { t, .. } => {
                let value = |s: ExprId| {
                    if Some(s) == self.time {
                        Some(t)
                    } else {
                        self.values.get(&s).copied()
                    }
                };
                Ok(Some(arena.eval(e, &value)?))
            }
        }
    }
}

/// `v`, or the error naming the entry when it is infinite or NaN.
fn finite(v: f64, matrix: &'static str, row: &str, column: Option<&str>) -> Result<f64> {
    if v.is_finite() {
        return Ok(v);
    }
    Err(Error::NonFiniteEntry {
        matrix,
        row: row.to_string(),
        column: column.map(str::to_string),
        value: v,
    })
}
