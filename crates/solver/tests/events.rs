//! Events: location accuracy, direction, terminal and non-terminal events,
//! restarts.

// Step ends and event stops are placed exactly (t_end is assigned, not
// accumulated), and the tests check that exactly.
#![allow(clippy::float_cmp)]

mod common;

use std::f64::consts::PI;

use common::Oscillator;
use nalgebra::DMatrix;
use solver::{Direction, Event, Integrator, Method, Options, StepOutcome, System, solve_at};

const G: f64 = 9.81;

/// Free fall, state (height, velocity).
struct Ball;

impl System for Ball {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -G;
    }
    fn jacobian(&self, _t: f64, _x: &[f64], j: &mut DMatrix<f64>) -> bool {
        j[(0, 1)] = 1.0;
        true
    }
}

fn all_methods() -> [Options; 3] {
    [
        Options::new(Method::Dopri5),
        Options::new(Method::Rodas4),
        Options::new(Method::Rk4).fixed_step(0.05),
    ]
}

#[test]
fn falling_ball_lands_at_the_exact_time() {
    let h0 = 10.0;
    let exact = (2.0 * h0 / G).sqrt();
    for opts in all_methods() {
        let method = opts.method;
        let mut integ = Integrator::new(&Ball, 0.0, &[h0, 0.0], 10.0, opts).unwrap();
        integ.add_event(
            Event::new(|_, x| x[0])
                .direction(Direction::Falling)
                .terminal(true),
        );
        let t = loop {
            match integ.step().unwrap() {
                StepOutcome::Step => {}
                StepOutcome::Event { index: 0, t } => break t,
                other => panic!("{method:?}: unexpected {other:?}"),
            }
        };
        assert!((t - exact).abs() < 1e-10, "{method:?}: {t} vs {exact}");
        // The integrator stopped at the event, just past the root.
        assert_eq!(integ.t(), t);
        assert!(
            integ.x()[0] <= 0.0 && integ.x()[0] > -1e-9,
            "{:?}",
            integ.x()
        );
        assert!((integ.x()[1] + G * exact).abs() < 1e-9);
    }
}

fn crossing_times(direction: Direction) -> Vec<f64> {
    let sys = Oscillator { omega: 1.0 };
    let opts = Options::new(Method::Dopri5).rtol(1e-10).atol(1e-12);
    let mut integ = Integrator::new(&sys, 0.0, &[1.0, 0.0], 10.0, opts).unwrap();
    integ.add_event(Event::new(|_, x| x[0]).direction(direction));
    let mut times = Vec::new();
    loop {
        match integ.step().unwrap() {
            StepOutcome::Step => {}
            StepOutcome::Event { t, .. } => times.push(t),
            StepOutcome::StopTime => break,
        }
    }
    // Non-terminal events do not stop the integration.
    assert_eq!(integ.t(), 10.0);
    times
}

fn close(got: &[f64], want: &[f64], tol: f64) -> bool {
    got.len() == want.len() && got.iter().zip(want).all(|(a, b)| (a - b).abs() < tol)
}

#[test]
fn direction_selects_crossings() {
    // x = cos t falls through zero at π/2 and 5π/2 and rises at 3π/2 (in [0, 10]).
    let falling = crossing_times(Direction::Falling);
    assert!(close(&falling, &[0.5 * PI, 2.5 * PI], 1e-8), "{falling:?}");
    let rising = crossing_times(Direction::Rising);
    assert!(close(&rising, &[1.5 * PI], 1e-8), "{rising:?}");
    let both = crossing_times(Direction::Both);
    assert!(
        close(&both, &[0.5 * PI, 1.5 * PI, 2.5 * PI], 1e-8),
        "{both:?}"
    );
}

#[test]
fn terminal_event_ends_a_drive_and_non_terminal_ones_are_recorded() {
    let sys = Oscillator { omega: 1.0 };
    let opts = Options::new(Method::Rodas4).rtol(1e-9).atol(1e-12);
    let mut integ = Integrator::new(&sys, 0.0, &[1.0, 0.0], 20.0, opts).unwrap();
    integ.add_event(Event::new(|_, x| x[0]));
    integ.add_event(Event::new(|t, _| t - 6.0).terminal(true));
    let times: Vec<f64> = (0..=20).map(f64::from).collect();
    let sol = integ.solve_at(&times).unwrap();
    let indices: Vec<usize> = sol.events.iter().map(|e| e.index).collect();
    assert_eq!(indices, [0, 0, 1]);
    assert!((sol.events[0].t - 0.5 * PI).abs() < 1e-7);
    assert!((sol.events[1].t - 1.5 * PI).abs() < 1e-7);
    assert!((sol.events[2].t - 6.0).abs() < 1e-11);
    // Event states come from the dense output.
    assert!(sol.events[0].x[0].abs() < 1e-8 && (sol.events[0].x[1] + 1.0).abs() < 1e-7);
    // Outputs stop at the terminal event.
    assert_eq!(sol.t, [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0][..sol.t.len()]);
    assert!(sol.t.len() >= 6);
}

#[test]
fn several_events_in_one_step_come_in_time_order() {
    // Loose tolerance: long steps that each contain both crossings.
    let sys = Oscillator { omega: 1.0 };
    let opts = Options::new(Method::Dopri5)
        .rtol(1e-3)
        .atol(1e-6)
        .max_step(1.0);
    let mut integ = Integrator::new(&sys, 0.0, &[1.0, 0.0], 3.0, opts).unwrap();
    // Added in the opposite order of occurrence.
    integ.add_event(Event::new(|_, x| x[0] + 0.5));
    integ.add_event(Event::new(|_, x| x[0] - 0.5));
    let sol = integ.solve().unwrap();
    let got: Vec<(usize, f64)> = sol.events.iter().map(|e| (e.index, e.t)).collect();
    assert_eq!(got.len(), 2);
    assert_eq!((got[0].0, got[1].0), (1, 0));
    // cos t = ±1/2 at π/3 and 2π/3, to the accuracy of the loose run.
    assert!((got[0].1 - PI / 3.0).abs() < 1e-3 && (got[1].1 - 2.0 * PI / 3.0).abs() < 1e-3);
}

#[test]
fn stepping_on_after_a_terminal_event_continues_from_it() {
    let sys = Oscillator { omega: 1.0 };
    let opts = Options::new(Method::Dopri5).rtol(1e-10).atol(1e-12);
    let mut integ = Integrator::new(&sys, 0.0, &[1.0, 0.0], 10.0, opts).unwrap();
    integ.add_event(Event::new(|_, x| x[0]).terminal(true));
    let mut times = Vec::new();
    while let Ok(outcome) = integ.step() {
        match outcome {
            StepOutcome::Event { t, .. } => times.push(t),
            StepOutcome::Step => {}
            StepOutcome::StopTime => break,
        }
    }
    assert!(
        close(&times, &[0.5 * PI, 1.5 * PI, 2.5 * PI], 1e-8),
        "{times:?}"
    );
}

#[test]
fn bouncing_ball_restarts_with_reversed_velocity() {
    let (h0, restitution) = (10.0, 0.8);
    for opts in all_methods() {
        let method = opts.method;
        let mut integ = Integrator::new(&Ball, 0.0, &[h0, 0.0], 10.0, opts).unwrap();
        integ.add_event(
            Event::new(|_, x| x[0])
                .direction(Direction::Falling)
                .terminal(true),
        );
        // Exact impact times: first fall, then flights of 2 v / g with v shrinking.
        let mut t_exact = (2.0 * h0 / G).sqrt();
        let mut v = G * t_exact;
        for bounce in 0..5 {
            let t = loop {
                match integ.step().unwrap() {
                    StepOutcome::Step => {}
                    StepOutcome::Event { t, .. } => break t,
                    StepOutcome::StopTime => panic!("{method:?}: bounce {bounce} missed"),
                }
            };
            assert!(
                (t - t_exact).abs() < 1e-9,
                "{method:?} bounce {bounce}: {t} vs {t_exact}"
            );
            let x = integ.x().to_vec();
            integ.restart(t, &[x[0], -restitution * x[1]]).unwrap();
            v *= restitution;
            t_exact += 2.0 * v / G;
        }
    }
}

#[test]
fn solve_at_reports_outputs_and_events_together() {
    let times = [0.0, 1.0, 2.0];
    let opts = Options::new(Method::Dopri5).rtol(1e-10).atol(1e-12);
    let sol = solve_at(&Oscillator { omega: 1.0 }, 0.0, &[1.0, 0.0], &times, opts).unwrap();
    assert_eq!(sol.t, times);
    assert!(sol.events.is_empty());
    assert!((sol.x[2][0] - 2f64.cos()).abs() < 1e-9);
}

const OMEGA_1: Oscillator = Oscillator { omega: 1.0 };

/// The dense output of the step a terminal event cut stays that of the step,
/// even after the next step has started from the event and failed.
#[test]
fn dense_output_of_a_cut_step_survives_a_failed_next_step() {
    let event = || Event::new(|_t, x: &[f64]| x[0] - 2.0).terminal(true);
    let run = |opts: Options| {
        let mut integ = Integrator::new(&OMEGA_1, 0.0, &[5.0, 0.0], 10.0, opts).unwrap();
        integ.add_event(event());
        loop {
            if let StepOutcome::Event { .. } = integ.step().unwrap() {
                return integ;
            }
        }
    };
    let opts = || Options::new(Method::Dopri5).rtol(1e-8).atol(1e-10);
    let mut reference = run(opts());
    let (start, cut) = reference.last_step();
    let t = 0.5 * (start + cut);
    let mut before = [0.0; 2];
    reference.interpolate(t, &mut before).unwrap();
    // The same run with no attempt left: the next step starts, then fails.
    let used = reference.stats().steps + reference.stats().rejected;
    let mut failing = run(opts().max_steps(used));
    assert!(failing.step().is_err());
    let mut after = [0.0; 2];
    failing.interpolate(t, &mut after).unwrap();
    assert_eq!(before, after);
    // And the interpolant is the solution, x = 5 cos t.
    assert!((before[0] - 5.0 * t.cos()).abs() < 1e-6);
    assert!(reference.step().is_ok());
}
