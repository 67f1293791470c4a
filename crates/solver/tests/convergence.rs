//! Measured order of convergence on fixed steps: the slope of log(error)
//! against log(h) must match each method's classical order.

// The measured slopes are printed for the record (visible with --nocapture).
#![allow(clippy::print_stderr)]

mod common;

use common::{Oscillator, SinExp, SpringDamper, fitted_slope};
use solver::{Method, Options, System, solve};

/// Global error at `t_end` with fixed steps `t_end / n` for each `n`.
fn errors(
    method: Method,
    sys: &dyn System,
    x0: &[f64],
    t_end: f64,
    steps: &[usize],
    exact: &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let mut hs = Vec::new();
    let mut errs = Vec::new();
    for &n in steps {
        let h = t_end / n as f64;
        let sol = solve(sys, 0.0, x0, t_end, Options::new(method).fixed_step(h)).unwrap();
        assert_eq!(sol.stats.steps, n, "fixed steps must land on t_end");
        let (_, x) = sol.last().unwrap();
        hs.push(h);
        errs.push(common::max_abs_diff(x, exact));
    }
    (hs, errs)
}

/// Slopes on three problems: a non-autonomous scalar one (exp(sin t)), the
/// linear oscillator over two periods and a damped mass-spring-damper. Step
/// counts are chosen inside the asymptotic range and above round-off.
fn slopes(method: Method) -> [f64; 3] {
    let (hs, errs) = errors(
        method,
        &SinExp,
        &[1.0],
        1.0,
        &[10, 20, 40, 80],
        &[SinExp::exact(1.0)],
    );
    let scalar = fitted_slope(&hs, &errs);

    let t_end = 2.0 * std::f64::consts::TAU;
    let exact = [t_end.cos(), -t_end.sin()];
    let osc = Oscillator { omega: 1.0 };
    let (hs, errs) = errors(
        method,
        &osc,
        &[1.0, 0.0],
        t_end,
        &[40, 80, 160, 320],
        &exact,
    );
    let oscillator = fitted_slope(&hs, &errs);

    let msd = SpringDamper {
        m: 1.0,
        c: 0.4,
        k: 4.0,
    };
    let exact = msd.exact(1.0, 0.0, 3.0);
    let (hs, errs) = errors(method, &msd, &[1.0, 0.0], 3.0, &[20, 40, 80, 160], &exact);
    let damper = fitted_slope(&hs, &errs);
    [scalar, oscillator, damper]
}

fn check(method: Method, order: f64) {
    let s = slopes(method);
    eprintln!("{method:?}: fitted slopes {s:?}");
    assert!(
        s.iter().all(|p| (p - order).abs() < 0.3),
        "{method:?}: slopes {s:?}, expected {order}"
    );
}

#[test]
fn rk4_converges_with_order_4() {
    check(Method::Rk4, 4.0);
}

#[test]
fn dopri5_converges_with_order_5() {
    check(Method::Dopri5, 5.0);
}

#[test]
fn rodas4_converges_with_order_4() {
    check(Method::Rodas4, 4.0);
}
