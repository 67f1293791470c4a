//! Index-1 DAEs and mass matrices through Rodas4, against exact solutions.

// The measured slopes are printed for the record (visible with --nocapture).
#![allow(clippy::print_stderr)]

mod common;

use common::fitted_slope;
use nalgebra::DMatrix;
use solver::{Error, Mass, Method, Options, System, solve, solve_at};

/// x' = −x + y, 0 = y − sin t (M = diag(1, 0)).
/// Exact: y = sin t, x = (x0 + 1/2) e^{−t} + (sin t − cos t)/2.
struct Linear;

fn linear_exact(t: f64) -> [f64; 2] {
    [0.5 * (-t).exp() + 0.5 * (t.sin() - t.cos()), t.sin()]
}

impl System for Linear {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = -x[0] + x[1];
        dx[1] = x[1] - t.sin();
    }
    fn mass(&self) -> Mass {
        Mass::Constant
    }
    fn mass_matrix(&self, _t: f64, _x: &[f64], m: &mut DMatrix<f64>) {
        m[(0, 0)] = 1.0;
    }
}

/// x' = y, 0 = y − x², x(0) = 1/2: x = 1/(2 − t), y = x². Nonlinear constraint.
struct Quadratic;

impl System for Quadratic {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = x[1] - x[0] * x[0];
    }
    fn mass(&self) -> Mass {
        Mass::Constant
    }
    fn mass_matrix(&self, _t: f64, _x: &[f64], m: &mut DMatrix<f64>) {
        m[(0, 0)] = 1.0;
    }
}

/// A singular mass matrix that is not diagonal: M = [[1, 1], [1, 1]],
/// f = (−(x+y), −(x+y) + y − sin t). The rows say (x+y)' = −(x+y) and
/// y = sin t, so x = x0 e^{−t} − sin t for y0 = 0.
struct Coupled;

impl System for Coupled {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        let s = x[0] + x[1];
        dx[0] = -s;
        dx[1] = -s + x[1] - t.sin();
    }
    fn mass(&self) -> Mass {
        Mass::Constant
    }
    fn mass_matrix(&self, _t: f64, _x: &[f64], m: &mut DMatrix<f64>) {
        m.fill(1.0);
    }
}

/// State-dependent mass: e^x x' = 1 together with 0 = y − x, x(0) = 0:
/// x = y = ln(1 + t).
struct Logarithm;

impl System for Logarithm {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = 1.0;
        dx[1] = x[1] - x[0];
    }
    fn mass(&self) -> Mass {
        Mass::StateDependent
    }
    fn mass_matrix(&self, _t: f64, x: &[f64], m: &mut DMatrix<f64>) {
        m[(0, 0)] = x[0].exp();
    }
}

fn rodas(rtol: f64) -> Options {
    Options::new(Method::Rodas4).rtol(rtol).atol(rtol)
}

#[test]
fn linear_index1_dae_matches_the_exact_solution() {
    let x0 = linear_exact(0.0);
    // Step ends carry the full accuracy.
    let sol = solve(&Linear, 0.0, &x0, 10.0, rodas(1e-9)).unwrap();
    for (t, x) in sol.t.iter().zip(&sol.x) {
        let e = linear_exact(*t);
        assert!(
            (x[0] - e[0]).abs() < 1e-8 && (x[1] - e[1]).abs() < 1e-8,
            "t = {t}: {x:?} vs {e:?}"
        );
    }
    // The dense output is of order 3 only, hence the looser bound in between.
    let times: Vec<f64> = (0..=40).map(|i| 0.25 * i as f64).collect();
    let sol = solve_at(&Linear, 0.0, &x0, &times, rodas(1e-9)).unwrap();
    for (t, x) in sol.t.iter().zip(&sol.x) {
        let e = linear_exact(*t);
        assert!(
            (x[0] - e[0]).abs() < 1e-7 && (x[1] - e[1]).abs() < 1e-7,
            "t = {t}: {x:?} vs {e:?}"
        );
    }
}

#[test]
fn rodas4_keeps_order_4_on_the_index1_dae() {
    let mut hs = Vec::new();
    let mut errs = Vec::new();
    for n in [10, 20, 40, 80] {
        let h = 2.0 / n as f64;
        let opts = Options::new(Method::Rodas4).fixed_step(h);
        let sol = solve(&Linear, 0.0, &linear_exact(0.0), 2.0, opts).unwrap();
        let x = sol.last().unwrap().1;
        let e = linear_exact(2.0);
        hs.push(h);
        errs.push((x[0] - e[0]).abs().max((x[1] - e[1]).abs()));
    }
    let slope = fitted_slope(&hs, &errs);
    eprintln!("Rodas4 on the index-1 DAE: fitted slope {slope}, errors {errs:?}");
    assert!((slope - 4.0).abs() < 0.3, "slope {slope}, errors {errs:?}");
}

#[test]
fn nonlinear_constraint_is_satisfied() {
    let sol = solve(&Quadratic, 0.0, &[0.5, 0.25], 1.5, rodas(1e-9)).unwrap();
    for (t, x) in sol.t.iter().zip(&sol.x) {
        let exact = 1.0 / (2.0 - t);
        assert!(((x[0] - exact) / exact).abs() < 1e-7, "t = {t}: {x:?}");
        // Stiffly accurate: the constraint holds at every step end.
        assert!((x[1] - x[0] * x[0]).abs() < 1e-10 * x[1], "t = {t}: {x:?}");
    }
}

#[test]
fn singular_non_diagonal_mass_matrix() {
    let x0 = 1.0;
    let sol = solve(&Coupled, 0.0, &[x0, 0.0], 5.0, rodas(1e-9)).unwrap();
    let (t, x) = sol.last().unwrap();
    assert!((x[0] - (x0 * (-t).exp() - t.sin())).abs() < 1e-8, "{x:?}");
    assert!((x[1] - t.sin()).abs() < 1e-8, "{x:?}");
}

#[test]
fn state_dependent_mass_matrix_is_first_order_in_its_variation() {
    // M(x) is frozen at the start of each step, an O(h²) local error that the
    // embedded estimate does not see: accuracy is governed by the step size.
    // This test pins down that documented behaviour.
    let mut hs = Vec::new();
    let mut errs = Vec::new();
    for h_max in [4e-3, 2e-3, 1e-3, 5e-4] {
        let opts = rodas(1e-8).max_step(h_max);
        let sol = solve(&Logarithm, 0.0, &[0.0, 0.0], 3.0, opts).unwrap();
        let worst = sol
            .t
            .iter()
            .zip(&sol.x)
            .map(|(t, x)| {
                let exact = (1.0 + t).ln();
                // The algebraic equation y = x holds exactly regardless.
                assert!((x[1] - x[0]).abs() < 1e-12);
                (x[0] - exact).abs()
            })
            .fold(0.0, f64::max);
        hs.push(h_max);
        errs.push(worst);
    }
    let slope = fitted_slope(&hs, &errs);
    eprintln!("state-dependent mass: slope {slope} in max_step, errors {errs:?}");
    assert!((slope - 1.0).abs() < 0.3, "slope {slope}, errors {errs:?}");
    assert!(errs[3] < 1e-3, "{errs:?}");
}

/// M = diag(1, 0) with the second equation 0 = 0: y is undetermined.
struct Underdetermined;

impl System for Underdetermined {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = -x[0];
        dx[1] = 0.0;
    }
    fn mass(&self) -> Mass {
        Mass::Constant
    }
    fn mass_matrix(&self, _t: f64, _x: &[f64], m: &mut DMatrix<f64>) {
        m[(0, 0)] = 1.0;
    }
}

#[test]
fn structurally_singular_dae_is_reported() {
    let err = solve(&Underdetermined, 0.0, &[1.0, 0.0], 1.0, rodas(1e-6)).unwrap_err();
    assert!(
        matches!(err, Error::SingularMatrix { t } if t == 0.0),
        "{err:?}"
    );
}

#[test]
fn explicit_methods_refuse_a_mass_matrix() {
    for method in [Method::Dopri5, Method::Rk4] {
        let opts = Options::new(method).fixed_step(0.1);
        let err = solve(&Linear, 0.0, &[0.0, 0.0], 1.0, opts).unwrap_err();
        assert_eq!(err, Error::MassMatrixUnsupported { method });
    }
}
