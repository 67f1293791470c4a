//! Stiff problems against published reference values.
//!
//! References:
//! * Robertson at t = 40: y = (0.7158270687, 9.185534764e-6, 0.2841637457)
//!   to ten digits, as tabulated for this problem (Hairer & Wanner, Solving
//!   ODEs II, Sect. IV.1) and reproduced by independent high-accuracy runs.
//! * Robertson at t = 1e11 and Van der Pol (μ = 1000, t = 2000): the reference
//!   solutions of the Test Set for IVP Solvers (Mazzia & Magherini, Univ. of
//!   Bari; problems ROBER and VDPOL), computed with RADAU in extended precision.
//! * Robertson at t = 1e5: no published value found; compared with
//!   `differential-equations`' Radau5 at tight tolerance instead.

// The work counters are printed for the record (visible with --nocapture).
#![allow(clippy::print_stderr)]

mod common;

use common::{NoJacobian, Robertson, VanDerPol};
use differential_equations::prelude::{IVP, ImplicitRungeKutta, ODE};
use solver::{Method, Options, Solution, System, solve};

/// Test-set reference for ROBER at t = 1e11.
#[allow(clippy::excessive_precision, reason = "digits exactly as published")]
const ROBER_1E11: [f64; 3] = [
    0.2083340149701255e-07,
    0.8333360770334713e-13,
    0.9999999791665050,
];

fn rodas(rtol: f64, atol: f64) -> Options {
    Options::new(Method::Rodas4).rtol(rtol).atol(atol)
}

fn final_state(sol: &Solution) -> &[f64] {
    sol.last().unwrap().1
}

fn report(name: &str, sol: &Solution) {
    let s = sol.stats;
    eprintln!(
        "{name}: {} steps, {} rejected, {} rhs, {} Jacobians, {} LU, final state {:?}",
        s.steps,
        s.rejected,
        s.rhs_evals,
        s.jacobian_evals,
        s.lu_decompositions,
        final_state(sol)
    );
}

#[test]
fn robertson_at_40_matches_the_reference() {
    let reference = [0.7158270687, 9.185534764e-6, 0.2841637457];
    let y0 = [1.0, 0.0, 0.0];
    let sol = solve(&Robertson, 0.0, &y0, 40.0, rodas(1e-10, 1e-16)).unwrap();
    report("Robertson t=40 rtol=1e-10 (analytic J)", &sol);
    let y = final_state(&sol);
    // The reference has ten digits.
    assert!((y[0] - reference[0]).abs() < 2e-10, "{y:?}");
    assert!((y[1] - reference[1]).abs() < 2e-15, "{y:?}");
    assert!((y[2] - reference[2]).abs() < 2e-10, "{y:?}");
    // Rosenbrock methods preserve linear invariants: y1 + y2 + y3 = 1.
    assert!((y.iter().sum::<f64>() - 1.0).abs() < 1e-13);

    // Finite-difference Jacobian, a looser tolerance.
    let sol = solve(&NoJacobian(Robertson), 0.0, &y0, 40.0, rodas(1e-6, 1e-12)).unwrap();
    report("Robertson t=40 rtol=1e-6 (FD J)", &sol);
    let y = final_state(&sol);
    assert!((y[0] - reference[0]).abs() < 1e-5, "{y:?}");
    assert!(((y[1] - reference[1]) / reference[1]).abs() < 1e-4, "{y:?}");
    assert!((y[2] - reference[2]).abs() < 1e-5, "{y:?}");
}

#[test]
fn robertson_at_1e11_matches_the_test_set() {
    let reference = ROBER_1E11;
    let opts = rodas(1e-8, 1e-8).atol_per_component(vec![1e-14, 1e-20, 1e-14]);
    let sol = solve(&Robertson, 0.0, &[1.0, 0.0, 0.0], 1e11, opts).unwrap();
    report("Robertson t=1e11 rtol=1e-8", &sol);
    let y = final_state(&sol);
    for i in 0..3 {
        let rel = ((y[i] - reference[i]) / reference[i]).abs();
        assert!(rel < 1e-5, "component {i}: {y:?} vs {reference:?}");
    }
}

struct DeRobertson;

impl ODE<f64, [f64; 3]> for DeRobertson {
    fn diff(&self, t: f64, y: &[f64; 3], dy: &mut [f64; 3]) {
        Robertson.rhs(t, y, dy);
    }
}

#[test]
fn robertson_at_1e5_agrees_with_radau5() {
    let y0 = [1.0, 0.0, 0.0];
    let radau = IVP::ode(&DeRobertson, 0.0, 1e5, y0)
        .method(ImplicitRungeKutta::radau5().rtol(1e-12).atol(1e-18))
        .solve()
        .unwrap();
    let reference = radau.y.last().unwrap();
    let opts = rodas(1e-9, 1e-9).atol_per_component(vec![1e-15, 1e-21, 1e-15]);
    let sol = solve(&Robertson, 0.0, &y0, 1e5, opts).unwrap();
    report("Robertson t=1e5 rtol=1e-9", &sol);
    let y = final_state(&sol);
    for i in 0..3 {
        let rel = ((y[i] - reference[i]) / reference[i]).abs();
        assert!(rel < 1e-6, "component {i}: {y:?} vs radau5 {reference:?}");
    }
}

#[test]
fn van_der_pol_mu_1000_matches_the_test_set() {
    let reference = [0.1706167732170469e1, -0.8928097010248125e-3];
    let sys = VanDerPol { mu: 1000.0 };
    let sol = solve(&sys, 0.0, &[2.0, 0.0], 2000.0, rodas(1e-9, 1e-9)).unwrap();
    report("Van der Pol mu=1000 t=2000 rtol=1e-9", &sol);
    let y = final_state(&sol);
    assert!((y[0] - reference[0]).abs() < 1e-5, "{y:?}");
    assert!(((y[1] - reference[1]) / reference[1]).abs() < 1e-4, "{y:?}");

    // The same at a working tolerance, with finite differences.
    let sol = solve(
        &NoJacobian(sys),
        0.0,
        &[2.0, 0.0],
        2000.0,
        rodas(1e-6, 1e-6),
    )
    .unwrap();
    report("Van der Pol mu=1000 t=2000 rtol=1e-6 (FD J)", &sol);
    let y = final_state(&sol);
    assert!((y[0] - reference[0]).abs() < 1e-2, "{y:?}");
}

#[test]
fn dopri5_struggles_where_rodas4_does_not() {
    // Stiffness shows as step counts: explicit stability, not accuracy, limits
    // Dormand-Prince on Robertson.
    let y0 = [1.0, 0.0, 0.0];
    let opts = |m| Options::new(m).rtol(1e-6).atol(1e-10);
    let explicit = solve(&Robertson, 0.0, &y0, 40.0, opts(Method::Dopri5)).unwrap();
    let implicit = solve(&Robertson, 0.0, &y0, 40.0, opts(Method::Rodas4)).unwrap();
    report("Robertson t=40 Dopri5", &explicit);
    assert!(explicit.stats.steps > 20 * implicit.stats.steps);
}
