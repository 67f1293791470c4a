//! Cross-check against the `differential-equations` crate: its DOPRI5 and
//! Radau5 at the same tolerances, compared at dense-output times on the
//! nonlinear Van der Pol oscillator.

// The differences are printed for the record (visible with --nocapture).
#![allow(clippy::print_stderr)]

mod common;

use common::{VanDerPol, max_abs_diff};
use differential_equations::prelude::{ExplicitRungeKutta, IVP, ImplicitRungeKutta, ODE};
use solver::{Method, Options, System, solve_at};

const MU: f64 = 1.0;

struct DeVanDerPol;

impl ODE<f64, [f64; 2]> for DeVanDerPol {
    fn diff(&self, t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        VanDerPol { mu: MU }.rhs(t, y, dy);
    }
}

fn times() -> Vec<f64> {
    (0..=100).map(|i| 0.2 * i as f64).collect()
}

/// Our solution at `times()`, and the largest difference to `other`.
fn compare(method: Method, tol: f64, other: &[[f64; 2]]) -> f64 {
    let opts = Options::new(method).rtol(tol).atol(tol);
    let sol = solve_at(&VanDerPol { mu: MU }, 0.0, &[2.0, 0.0], &times(), opts).unwrap();
    assert_eq!(sol.x.len(), other.len());
    sol.x
        .iter()
        .zip(other)
        .map(|(a, b)| max_abs_diff(a, b))
        .fold(0.0, f64::max)
}

/// A reference far tighter than the tolerances compared.
fn reference() -> Vec<[f64; 2]> {
    let opts = Options::new(Method::Dopri5).rtol(1e-13).atol(1e-13);
    let sol = solve_at(&VanDerPol { mu: MU }, 0.0, &[2.0, 0.0], &times(), opts).unwrap();
    sol.x.iter().map(|x| [x[0], x[1]]).collect()
}

fn spread(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| max_abs_diff(x, y))
        .fold(0.0, f64::max)
}

#[test]
fn dopri5_agrees_with_differential_equations_dopri5() {
    let exact = reference();
    for tol in [1e-6, 1e-9] {
        let theirs = IVP::ode(&DeVanDerPol, 0.0, 20.0, [2.0, 0.0])
            .t_eval(times())
            .method(ExplicitRungeKutta::dopri5().rtol(tol).atol(tol))
            .solve()
            .unwrap();
        let diff = compare(Method::Dopri5, tol, &theirs.y);
        let (ours_err, theirs_err) = (
            compare(Method::Dopri5, tol, &exact),
            spread(&theirs.y, &exact),
        );
        eprintln!(
            "dopri5 tol {tol:e}: difference {diff:e}; errors ours {ours_err:e}, theirs {theirs_err:e}"
        );
        // Global errors exceed the local tolerance on this limit cycle, and
        // the difference is dominated by the other crate's error (measured
        // against the tight reference and printed above).
        assert!(diff < 1000.0 * tol, "tol {tol}: difference {diff}");
        assert!(ours_err < 50.0 * tol, "tol {tol}: our error {ours_err}");
    }
}

#[test]
fn rodas4_agrees_with_differential_equations_radau5() {
    let exact = reference();
    for tol in [1e-6, 1e-9] {
        let theirs = IVP::ode(&DeVanDerPol, 0.0, 20.0, [2.0, 0.0])
            .t_eval(times())
            .method(ImplicitRungeKutta::radau5().rtol(tol).atol(tol))
            .solve()
            .unwrap();
        let diff = compare(Method::Rodas4, tol, &theirs.y);
        let (ours_err, theirs_err) = (
            compare(Method::Rodas4, tol, &exact),
            spread(&theirs.y, &exact),
        );
        eprintln!(
            "rodas4 vs radau5 tol {tol:e}: difference {diff:e}; errors ours {ours_err:e}, theirs {theirs_err:e}"
        );
        assert!(diff < 2000.0 * tol, "tol {tol}: difference {diff}");
        assert!(ours_err < 50.0 * tol, "tol {tol}: our error {ours_err}");
    }
}
