//! Static equilibrium: the states at which the model rests, `f(x, u(t0), t0) = 0`,
//! with the inputs held at their values at `t0`.
//!
//! An affine model (`f = A·x + B·u + e`) is solved exactly: `A·x = −(B·u + e)`,
//! with `A`'s rows and columns scaled to unit size first, so that a free mode (a
//! singular `A`) is told apart from a regular `A` whatever the units: by LU when
//! its pivots show it regular, else by its singular values. Any other model is solved by Newton's method on
//! the compiled right-hand side and its symbolic Jacobian, globalised by a
//! backtracking line search on the residual, each equation measured against the
//! size of its own terms.
//!
//! With a mass matrix, `E(x)·ẋ = f` is at rest where `f = 0` whatever `E`, so the
//! same `f` is solved. With implicit algebraic unknowns, `f` is evaluated with them
//! solved, and its Jacobian is taken by finite differences (the compiled one
//! leaves out their dependence on the states).

use std::collections::HashMap;

use nalgebra::{DMatrix, DVector};

use super::{CompileOptions, Compiled, Equations};
use crate::error::{Error, Result};
use symbolic::ExprId;

/// A singular value of the scaled `A` this small relative to the largest is zero,
/// and an LU pivot this small sends it to the singular values.
const SINGULAR: f64 = 1e-12;
/// The most states solved for: the matrices are dense (2 000 states: 32 MB each,
/// a few seconds of LU).
const MAX_STATES: usize = 2000;
/// Newton iterations allowed.
const MAX_ITERATIONS: usize = 200;
/// An equation is solved when its residual is this small relative to the size of
/// its terms.
const TOLERANCE: f64 = 1e-10;
/// An equation whose terms vanish at the solution is solved when its residual is
/// `TOLERANCE · FLOOR` of the largest size its terms had on the way.
const FLOOR: f64 = 1e-6;
/// The line search gives up below this step fraction.
const SMALLEST_STEP: f64 = 1e-12;
/// How many times Newton's method may be pushed off a point where its Jacobian is
/// singular and the residual cannot decrease (`k·q³` at `q = 0`).
const MAX_PUSHES: usize = 4;
/// The first push, relative to the largest state (or 1).
const PUSH: f64 = 1e-3;

impl Equations {
    /// The equilibrium: the states at which `f(x, u(t0), t0) = 0`, the inputs held
    /// at their values at `t0` (from the model, or from `inputs`: input name →
    /// expression of `t`, which wins). For a bond graph these are momenta `p` with
    /// `ṗ = 0` and displacements `q` with `q̇ = 0`: a mass hanging on a spring
    /// rests at `p = 0` with the spring stretched by its weight.
    ///
    /// An affine model is solved exactly and `guess` is not used; any other model
    /// by Newton's method from `guess` (usually [`Equations::initial_state`]),
    /// which finds one equilibrium when there are several.
    ///
    /// # Errors
    /// [`Error::NoEquilibrium`] when an affine model has none (a constant force
    /// on a free body), [`Error::EquilibriumNotUnique`] when it has many (a free
    /// body with no force on it), [`Error::EquilibriumNotFound`] when Newton's
    /// method stops short, [`Error::EquilibriumTooLarge`] beyond 2 000 states
    /// (the matrices are dense); [`Error::WrongLength`] for a `guess` of the wrong
    /// length, [`Error::InputWithoutValue`] for an input with no value, and the
    /// errors of evaluation and differentiation.
    pub fn equilibrium(
        &mut self,
        inputs: &HashMap<String, ExprId>,
        t0: f64,
        guess: &[f64],
    ) -> Result<Vec<f64>> {
        if guess.len() != self.states.len() {
            return Err(Error::WrongLength {
                what: "states".to_string(),
                expected: self.states.len(),
                found: guess.len(),
            });
        }
        if self.states.is_empty() {
            return Ok(Vec::new());
        }
        if self.states.len() > MAX_STATES {
            return Err(Error::EquilibriumTooLarge {
                states: self.states.len(),
                limit: MAX_STATES,
            });
        }
        let u0 = self.input_values(inputs, t0)?;
        let x = match self.affine_parts()? {
            Some(model) => {
                let b = -(&model.b * DVector::from_column_slice(&u0) + &model.e);
                let solution = solve_linear(&model.a, &b);
                if !solution.unsatisfied.is_empty() {
                    return Err(Error::NoEquilibrium {
                        states: self.state_names(&solution.unsatisfied),
                        residual: largest(&solution.residual, &solution.unsatisfied),
                    });
                }
                if !solution.free.is_empty() {
                    return Err(Error::EquilibriumNotUnique {
                        states: self.state_names(&solution.free),
                    });
                }
                solution.x.iter().copied().collect()
            }
            None => {
                let names: Vec<String> = self.inputs.iter().map(|u| u.name.clone()).collect();
                let mut held = CompileOptions::new();
                for (name, v) in names.into_iter().zip(u0) {
                    held = held.input(&name, self.arena.num(v));
                }
                let newton = Newton::new(self.compile_with(&held)?, t0);
                newton.solve(guess).map_err(|stop| match stop {
                    Stop::Error(e) => e,
                    Stop::Short {
                        f,
                        unsolved,
                        iterations,
                    } => Error::EquilibriumNotFound {
                        states: self.state_names(&unsolved),
                        residual: largest(&DVector::from_vec(f), &unsolved),
                        iterations,
                    },
                })?
            }
        };
        // No -0.0 in the answer.
        Ok(x.into_iter().map(|v| v + 0.0).collect())
    }

    /// The inputs' values at `t0`, from `overrides` or the model.
    fn input_values(&mut self, overrides: &HashMap<String, ExprId>, t0: f64) -> Result<Vec<f64>> {
        let params = self.parameter_values();
        let t = self.arena.time();
        let mut values = Vec::with_capacity(self.inputs.len());
        for u in &self.inputs {
            let Some(value) = overrides.get(&u.name).copied().or(u.value) else {
                return Err(Error::InputWithoutValue {
                    input: u.name.clone(),
                });
            };
            let value = self.arena.substitute(value, &params);
            let v = self.arena.eval(value, &|s| (s == t).then_some(t0))?;
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    name: format!("input {} at t = {t0}", u.name),
                });
            }
            values.push(v);
        }
        Ok(values)
    }

    fn state_names(&self, indices: &[usize]) -> Vec<String> {
        indices
            .iter()
            .map(|&i| self.states[i].name.clone())
            .collect()
    }
}

/// The largest `|v[i]|` over `indices`, NaN when one is not finite.
fn largest(v: &DVector<f64>, indices: &[usize]) -> f64 {
    indices.iter().fold(0.0, |m: f64, &i| {
        if v[i].is_finite() {
            m.max(v[i].abs())
        } else {
            f64::NAN
        }
    })
}

/// True when a residual is negligible against the size of its equation's terms.
fn solved(f: f64, scale: f64) -> bool {
    f.abs() <= TOLERANCE * scale
}

/// What [`solve_linear`] finds for `a·x = b`.
struct LinearSolution {
    /// The solution when there is one; else the least-squares solution of least
    /// norm.
    x: DVector<f64>,
    /// `a·x − b`.
    residual: DVector<f64>,
    /// Rows whose equation `x` leaves unsatisfied: `b` is outside `a`'s range.
    unsatisfied: Vec<usize>,
    /// Columns (unknowns) that move along `a`'s null space.
    free: Vec<usize>,
    /// The null space, one vector per free direction.
    null: Vec<DVector<f64>>,
}

/// Solves the square system `a·x = b` (finite entries) with its rows and columns
/// scaled to largest entry 1, so that units do not decide whether `a` is singular:
/// by LU when its pivots show it regular, else through its singular values
/// ([`rank_revealing`]).
fn solve_linear(a: &DMatrix<f64>, b: &DVector<f64>) -> LinearSolution {
    let n = a.ncols();
    let inverse_largest = |v: f64| if v > 0.0 { 1.0 / v } else { 1.0 };
    let rows: DVector<f64> =
        DVector::from_iterator(a.nrows(), a.row_iter().map(|r| inverse_largest(r.amax())));
    let scaled_rows = DMatrix::from_diagonal(&rows) * a;
    let columns: DVector<f64> = DVector::from_iterator(
        n,
        scaled_rows.column_iter().map(|c| inverse_largest(c.amax())),
    );
    let scaled = &scaled_rows * DMatrix::from_diagonal(&columns);
    let rb = rows.component_mul(b);
    // A regular matrix shows it by its LU pivots, all well away from zero (the
    // scaled entries are at most 1): no need for the costlier SVD.
    let lu = scaled.clone().lu();
    let pivots = lu.u().diagonal();
    let (y, null) = match pivots.iter().all(|p| p.abs() > SINGULAR) {
        true => (lu.solve(&rb).expect("no pivot is zero"), Vec::new()),
        false => rank_revealing(&scaled, &rb),
    };
    let x = columns.component_mul(&y);
    let residual = a * &x - b;
    // Consistency is judged on the scaled system, where every row and column
    // has the same size: each equation's residual against the size of the
    // whole system's terms (an equation whose terms all vanish, q̇ = p/m at
    // p = 0, has no size of its own).
    let size = scaled.abs().column_sum().amax() * y.amax() + rb.amax();
    let unsatisfied = (0..a.nrows())
        .filter(|&i| !solved(rows[i] * residual[i], size))
        .collect();
    let free = (0..n)
        .filter(|&j| null.iter().any(|v| v[j].abs() > 1e-8 * v.amax()))
        .collect();
    let null = null
        .into_iter()
        .map(|v| {
            let v = columns.component_mul(&v);
            let size = v.amax();
            v / size
        })
        .collect();
    LinearSolution {
        x,
        residual,
        unsatisfied,
        free,
        null,
    }
}

/// The least-squares solution of least norm of the scaled system `s·y = b`, and
/// the null space of `s`, from its singular values (those below [`SINGULAR`]
/// times the largest count as zero).
fn rank_revealing(s: &DMatrix<f64>, b: &DVector<f64>) -> (DVector<f64>, Vec<DVector<f64>>) {
    // nalgebra's default tolerance loses accuracy when a singular value is near
    // zero (dimforge/nalgebra#1072), the very case to detect; one of 1e-14 of the
    // largest entry, well below the rank cut, keeps the others exact.
    let svd = s
        .clone()
        .try_svd(true, true, 1e-14, 0)
        .expect("without an iteration limit the SVD returns");
    let cut = SINGULAR * svd.singular_values.max();
    let v_t = svd.v_t.as_ref().expect("V was computed");
    let null = (0..svd.singular_values.len())
        .filter(|&k| svd.singular_values[k] <= cut)
        .map(|k| v_t.row(k).transpose())
        .collect();
    let y = svd.solve(b, cut).expect("U and V were computed");
    (y, null)
}

/// Why Newton's method stopped without an equilibrium.
enum Stop {
    /// An evaluation failed.
    Error(Error),
    /// It could not get closer: the residual where it stopped (NaN where it or
    /// its derivative is not finite) and the equations it left unsolved.
    Short {
        f: Vec<f64>,
        unsolved: Vec<usize>,
        iterations: usize,
    },
}

impl From<Error> for Stop {
    fn from(e: Error) -> Self {
        Stop::Error(e)
    }
}

/// Newton's method on the compiled equations at a fixed time.
struct Newton {
    compiled: Compiled,
    t: f64,
    n: usize,
    /// The largest size of each equation's terms met so far.
    largest: Vec<f64>,
}

impl Newton {
    fn new(compiled: Compiled, t: f64) -> Self {
        let n = compiled.dim();
        Newton {
            compiled,
            t,
            n,
            largest: vec![0.0; n],
        }
    }

    /// f(x).
    fn residual(&mut self, x: &[f64]) -> Result<Vec<f64>> {
        let mut f = vec![0.0; self.n];
        self.compiled.rhs(self.t, x, &mut f)?;
        Ok(f)
    }

    /// ∂f/∂x at `x` (where the residual is `f`): the symbolic one, or forward
    /// differences when the model has implicit algebraic unknowns.
    fn jacobian(&mut self, x: &[f64], f: &[f64]) -> Result<DMatrix<f64>> {
        let n = self.n;
        let mut jac = vec![0.0; n * n];
        if self.compiled.jacobian(self.t, x, &mut jac)? {
            return Ok(DMatrix::from_row_slice(n, n, &jac));
        }
        let mut m = DMatrix::zeros(n, n);
        let mut shifted = x.to_vec();
        let mut g = vec![0.0; n];
        for j in 0..n {
            let h = f64::EPSILON.sqrt() * x[j].abs().max(1.0);
            shifted[j] = x[j] + h;
            self.compiled.rhs(self.t, &shifted, &mut g)?;
            shifted[j] = x[j];
            for i in 0..n {
                m[(i, j)] = (g[i] - f[i]) / h;
            }
        }
        Ok(m)
    }

    /// The size of each equation's terms at `x`: what its tangent leaves at
    /// x = 0 (the constant part) and each state's share. What the residual is
    /// measured against, so that equations of any unit are judged alike; an
    /// equation whose terms all vanish at the solution (q̇ = p/m with p → 0) is
    /// measured against the largest size its terms had on the way, with a far
    /// tighter tolerance.
    fn sizes(&mut self, jac: &DMatrix<f64>, x: &[f64], f: &[f64]) -> Vec<f64> {
        let sizes: Vec<f64> = (0..self.n)
            .map(|i| {
                let shares = (0..self.n).map(|j| jac[(i, j)] * x[j]);
                let tangent: f64 = shares.clone().sum();
                (f[i] - tangent).abs() + shares.map(f64::abs).sum::<f64>()
            })
            .collect();
        for (l, s) in self.largest.iter_mut().zip(&sizes) {
            *l = l.max(*s);
        }
        sizes
            .iter()
            .zip(&self.largest)
            .map(|(s, l)| s.max(FLOOR * l))
            .collect()
    }

    fn solve(mut self, guess: &[f64]) -> std::result::Result<Vec<f64>, Stop> {
        let n = self.n;
        let mut x = guess.to_vec();
        let mut f = self.residual(&x)?;
        let mut pushes = 0;
        for iteration in 0..MAX_ITERATIONS {
            let short = |f: Vec<f64>, unsolved: Vec<usize>| Stop::Short {
                f,
                unsolved,
                iterations: iteration,
            };
            let jac = self.jacobian(&x, &f)?;
            for (fi, row) in f.iter_mut().zip(jac.row_iter()) {
                if row.iter().any(|v| !v.is_finite()) {
                    *fi = f64::NAN;
                }
            }
            let not_finite: Vec<usize> = (0..n).filter(|&i| !f[i].is_finite()).collect();
            if !not_finite.is_empty() {
                return Err(short(f, not_finite));
            }
            let sizes = self.sizes(&jac, &x, &f);
            let unsolved: Vec<usize> = (0..n).filter(|&i| !solved(f[i], sizes[i])).collect();
            let LinearSolution { x: step, null, .. } =
                solve_linear(&jac, &-DVector::from_column_slice(&f));
            let weight: Vec<f64> = sizes
                .iter()
                .map(|&s| if s > 0.0 { 1.0 / s } else { 1.0 })
                .collect();
            let merit =
                |f: &[f64]| -> f64 { f.iter().zip(&weight).map(|(v, w)| (v * w).powi(2)).sum() };
            let current = merit(&f);
            let try_step = |newton: &mut Newton, fraction: f64| {
                let trial: Vec<f64> = x
                    .iter()
                    .zip(step.iter())
                    .map(|(xi, di)| xi + fraction * di)
                    .collect();
                // A failed evaluation (not finite, or no solution of the algebraic
                // unknowns there) counts as a step too long.
                match newton.residual(&trial) {
                    Ok(g) if g.iter().all(|v| v.is_finite()) => Some((merit(&g), trial, g)),
                    _ => None,
                }
            };
            if unsolved.is_empty() {
                // Solved; one more full step polishes the last digits when it
                // is no worse.
                return Ok(match try_step(&mut self, 1.0) {
                    Some((m, trial, _)) if m <= current => trial,
                    _ => x,
                });
            }
            let mut fraction = 1.0;
            let accepted = loop {
                if let Some((m, trial, g)) = try_step(&mut self, fraction)
                    && m <= (1.0 - 1e-4 * fraction) * current
                {
                    break Some((trial, g));
                }
                fraction /= 2.0;
                if fraction < SMALLEST_STEP {
                    break None;
                }
            };
            match accepted {
                Some((trial, g)) => (x, f) = (trial, g),
                // Stuck where the Jacobian is singular: push along what it does
                // not see, one way and the other, further each time.
                None if !null.is_empty() && pushes < MAX_PUSHES => {
                    pushes += 1;
                    let sign = if pushes % 2 == 1 { 1.0 } else { -1.0 };
                    let reach = x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                    let size = sign * pushes as f64 * PUSH * reach;
                    for v in &null {
                        for (xi, vi) in x.iter_mut().zip(v.iter()) {
                            *xi += size * vi;
                        }
                    }
                    f = self.residual(&x)?;
                }
                None => return Err(short(f, unsolved)),
            }
        }
        let jac = self.jacobian(&x, &f)?;
        let sizes = self.sizes(&jac, &x, &f);
        let unsolved = (0..n).filter(|&i| !solved(f[i], sizes[i])).collect();
        Err(Stop::Short {
            f,
            unsolved,
            iterations: MAX_ITERATIONS,
        })
    }
}
