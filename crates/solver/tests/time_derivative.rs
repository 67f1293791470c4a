//! Rodas4 with an analytic `∂f/∂t`: the same accuracy against the exact
//! solution, one right-hand side less per step than with a forward difference.

// Bit-for-bit agreement is the point of one comparison here.
#![allow(clippy::float_cmp)]

mod common;

use common::{Decay, SinExp};
use nalgebra::DMatrix;
use solver::{Method, Options, System, solve};

/// `x' = x·cos t` (exact `exp(sin t)`) with `∂f/∂t = −x·sin t`.
struct SinExpWithTime;

impl System for SinExpWithTime {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        SinExp.rhs(t, x, dx);
    }
    fn jacobian(&self, t: f64, x: &[f64], j: &mut DMatrix<f64>) -> bool {
        SinExp.jacobian(t, x, j)
    }
    fn time_derivative(&self, t: f64, x: &[f64], dfdt: &mut [f64]) -> bool {
        dfdt[0] = -x[0] * t.sin();
        true
    }
}

/// An autonomous decay that says so: `∂f/∂t = 0` (the preset zeros).
struct AutonomousDecay(Decay);

impl System for AutonomousDecay {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.0.rhs(t, x, dx);
    }
    fn time_derivative(&self, _t: f64, _x: &[f64], _dfdt: &mut [f64]) -> bool {
        true
    }
}

#[test]
fn an_analytic_time_derivative_saves_one_rhs_per_step() {
    let h = 0.05;
    let fixed = Options::new(Method::Rodas4).fixed_step(h);
    let with = solve(&SinExpWithTime, 0.0, &[1.0], 2.0, fixed.clone()).unwrap();
    let without = solve(&SinExp, 0.0, &[1.0], 2.0, fixed).unwrap();
    let (t, x) = with.last().unwrap();
    assert!((t - 2.0).abs() < 1e-12);
    // Fourth order at h = 0.05: well below 1e-6 (the difference is 1e-8-accurate).
    let exact = SinExp::exact(2.0);
    assert!((x[0] - exact).abs() < 1e-6, "{} vs {exact}", x[0]);
    assert!((without.last().unwrap().1[0] - exact).abs() < 1e-6);
    assert_eq!(with.stats.steps, without.stats.steps);
    // Every step forms its Jacobian once and, without the analytic derivative,
    // one more right-hand side at t + δ.
    assert_eq!(with.stats.jacobian_evals, with.stats.steps);
    assert_eq!(
        without.stats.rhs_evals - with.stats.rhs_evals,
        with.stats.steps
    );
}

#[test]
fn adaptive_steps_with_the_analytic_derivative_meet_the_tolerance() {
    let opts = Options::new(Method::Rodas4).rtol(1e-8).atol(1e-10);
    let sol = solve(&SinExpWithTime, 0.0, &[1.0], 6.0, opts.clone()).unwrap();
    assert!((sol.last().unwrap().1[0] - SinExp::exact(6.0)).abs() < 1e-6);
    // For an autonomous system the forward difference is exactly zero too, so
    // both take the very same steps; the analytic zero saves its evaluation.
    let with = solve(
        &AutonomousDecay(Decay { k: 3.0 }),
        0.0,
        &[2.0],
        1.5,
        opts.clone(),
    )
    .unwrap();
    let without = solve(&Decay { k: 3.0 }, 0.0, &[2.0], 1.5, opts).unwrap();
    assert!((with.last().unwrap().1[0] - 2.0 * (-4.5f64).exp()).abs() < 1e-8);
    assert_eq!(with.t, without.t);
    assert_eq!(with.x, without.x);
    assert_eq!(
        without.stats.rhs_evals - with.stats.rhs_evals,
        with.stats.jacobian_evals
    );
}
