//! Problems with exact solutions, adaptive and fixed-step, including the
//! accuracy of the dense output between steps.

// Step ends and event stops are placed exactly (t_end is assigned, not
// accumulated), and the tests check that exactly.
#![allow(clippy::float_cmp)]

mod common;

use common::{Decay, Oscillator, SpringDamper, max_abs_diff};
use solver::{Method, Options, solve, solve_at};

const ADAPTIVE: [Method; 2] = [Method::Dopri5, Method::Rodas4];

#[test]
fn exponential_decay_meets_the_tolerance() {
    let sys = Decay { k: 2.0 };
    let times: Vec<f64> = (0..=50).map(|i| 0.1 * i as f64).collect();
    for method in ADAPTIVE {
        for rtol in [1e-4, 1e-7, 1e-10] {
            let opts = Options::new(method).rtol(rtol).atol(rtol * 1e-3);
            let sol = solve_at(&sys, 0.0, &[1.0], &times, opts).unwrap();
            assert_eq!(sol.t, times);
            let worst = sol
                .t
                .iter()
                .zip(&sol.x)
                .map(|(t, x)| ((x[0] - (-2.0 * t).exp()) / (-2.0 * t).exp()).abs())
                .fold(0.0, f64::max);
            // Global error stays within a small multiple of the local tolerance.
            assert!(
                worst < 20.0 * rtol,
                "{method:?} rtol {rtol}: relative error {worst}"
            );
        }
    }
}

#[test]
fn tighter_tolerance_gives_smaller_error_and_more_steps() {
    let sys = Oscillator { omega: 1.0 };
    for method in ADAPTIVE {
        let run = |rtol: f64| {
            let sol = solve(
                &sys,
                0.0,
                &[1.0, 0.0],
                10.0,
                Options::new(method).rtol(rtol).atol(rtol),
            )
            .unwrap();
            let (_, x) = sol.last().unwrap();
            (
                max_abs_diff(x, &[10f64.cos(), -10f64.sin()]),
                sol.stats.steps,
            )
        };
        let (e1, n1) = run(1e-5);
        let (e2, n2) = run(1e-9);
        assert!(
            e2 < e1 / 100.0 && n2 > n1,
            "{method:?}: {e1} ({n1} steps) vs {e2} ({n2} steps)"
        );
    }
}

#[test]
fn harmonic_oscillator_over_100_periods() {
    let sys = Oscillator { omega: 1.0 };
    let t_end = 100.0 * std::f64::consts::TAU;
    let exact = [t_end.cos(), -t_end.sin()];
    let cases = [
        (Options::new(Method::Dopri5).rtol(1e-10).atol(1e-12), 1e-6),
        (Options::new(Method::Rodas4).rtol(1e-10).atol(1e-12), 1e-5),
        (Options::new(Method::Rk4).fixed_step(0.01), 1e-6),
    ];
    for (opts, bound) in cases {
        let method = opts.method;
        let sol = solve(&sys, 0.0, &[1.0, 0.0], t_end, opts).unwrap();
        let (t, x) = sol.last().unwrap();
        assert_eq!(t, t_end);
        let err = max_abs_diff(x, &exact);
        assert!(err < bound, "{method:?}: error {err} after 100 periods");
        // The energy x² + v² is conserved by the exact flow.
        let energy = x[0] * x[0] + x[1] * x[1];
        assert!(
            (energy - 1.0).abs() < 2.0 * bound,
            "{method:?}: energy {energy}"
        );
    }
}

#[test]
fn damped_mass_spring_damper_matches_the_exact_solution() {
    let sys = SpringDamper {
        m: 2.0,
        c: 0.8,
        k: 50.0,
    };
    let (x0, v0) = (0.1, -0.5);
    // Dense output between steps, not only step ends.
    let times: Vec<f64> = (0..=200).map(|i| 0.05 * i as f64).collect();
    let cases = [
        (Options::new(Method::Dopri5).rtol(1e-9).atol(1e-12), 1e-8),
        (Options::new(Method::Rodas4).rtol(1e-9).atol(1e-12), 1e-8),
        (Options::new(Method::Rk4).fixed_step(1e-3), 1e-9),
    ];
    for (opts, bound) in cases {
        let method = opts.method;
        let sol = solve_at(&sys, 0.0, &[x0, v0], &times, opts).unwrap();
        assert_eq!(sol.t.len(), times.len());
        for (t, x) in sol.t.iter().zip(&sol.x) {
            let err = max_abs_diff(x, &sys.exact(x0, v0, *t));
            assert!(err < bound, "{method:?}: error {err} at t = {t}");
        }
    }
}

#[test]
fn solve_records_every_accepted_step() {
    let sys = Decay { k: 1.0 };
    let sol = solve(&sys, 0.0, &[1.0], 3.0, Options::default()).unwrap();
    assert_eq!(sol.t.len(), sol.stats.steps + 1);
    assert_eq!(sol.t[0], 0.0);
    assert_eq!(*sol.t.last().unwrap(), 3.0);
    assert!(sol.t.windows(2).all(|w| w[0] < w[1]));
    // FSAL: six new evaluations per attempt, plus start and initial-step heuristic.
    let attempts = sol.stats.steps + sol.stats.rejected;
    assert_eq!(sol.stats.rhs_evals, 6 * attempts + 3);
    assert_eq!(sol.stats.jacobian_evals, 0);
}

#[test]
fn fixed_steps_are_exact_and_rk4_costs_four_evaluations() {
    let sys = Decay { k: 1.0 };
    let sol = solve(
        &sys,
        0.0,
        &[1.0],
        1.0,
        Options::new(Method::Rk4).fixed_step(0.1),
    )
    .unwrap();
    assert_eq!(sol.stats.steps, 10);
    assert_eq!(sol.stats.rejected, 0);
    assert_eq!(sol.stats.rhs_evals, 4 * 10 + 1);
    // The last step is shortened to land on t_end.
    let sol = solve(
        &sys,
        0.0,
        &[1.0],
        1.05,
        Options::new(Method::Rk4).fixed_step(0.1),
    )
    .unwrap();
    assert_eq!(sol.stats.steps, 11);
    assert_eq!(*sol.t.last().unwrap(), 1.05);
}

#[test]
fn fixed_steps_lie_on_a_grid_and_count_exactly() {
    let sys = Decay { k: 1.0 };
    for (t_end, n) in [(1.0, 10_000u32), (7.3, 10_000), (10.0, 3_000), (0.3, 3)] {
        let h = t_end / f64::from(n);
        let opts = Options::new(Method::Rk4).fixed_step(h);
        let sol = solve(&sys, 0.0, &[1.0], t_end, opts).unwrap();
        assert_eq!(sol.stats.steps, n as usize, "t_end = {t_end}");
        assert_eq!(*sol.t.last().unwrap(), t_end);
        // Every step ends at k·h, not at a sum of rounded steps.
        for (k, t) in sol.t.iter().enumerate().take(n as usize) {
            assert_eq!(*t, k as f64 * h);
        }
    }
}
