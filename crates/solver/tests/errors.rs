//! Failure paths: each reports a structured error with the time of failure,
//! and nothing panics.

mod common;

use common::Decay;
use solver::{Error, Integrator, Method, Options, System, solve, solve_at};

/// x' = x², x(0) = 1: x = 1/(1 − t) blows up at t = 1.
struct BlowUp;

impl System for BlowUp {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[0] * x[0];
    }
}

/// Returns NaN once t passes `from`.
struct NanAfter {
    from: f64,
}

impl System for NanAfter {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, t: f64, _x: &[f64], dx: &mut [f64]) {
        dx[0] = if t > self.from { f64::NAN } else { 1.0 };
    }
}

#[test]
fn blow_up_reports_step_size_underflow_near_the_singularity() {
    for method in [Method::Dopri5, Method::Rodas4] {
        let err = solve(&BlowUp, 0.0, &[1.0], 2.0, Options::new(method)).unwrap_err();
        // The time the error carries is the one it is reported at.
        let at = err.time().expect("a failure during integration has a time");
        assert!((at - 1.0).abs() < 1e-6, "{method:?}: time() = {at}");
        match err {
            Error::StepSizeUnderflow { t, h } => {
                assert!(
                    (t - 1.0).abs() < 1e-6 && h < 1e-12,
                    "{method:?}: t = {t}, h = {h}"
                );
            }
            other => panic!("{method:?}: expected underflow, got {other:?}"),
        }
    }
}

#[test]
fn nan_right_hand_side_reports_its_time() {
    for opts in [
        Options::new(Method::Dopri5),
        Options::new(Method::Rodas4),
        Options::new(Method::Rk4).fixed_step(0.01),
    ] {
        let method = opts.method;
        let err = solve(&NanAfter { from: 0.5 }, 0.0, &[0.0], 1.0, opts).unwrap_err();
        match err {
            Error::NonFinite { t } => assert!((t - 0.5).abs() < 0.011, "{method:?}: t = {t}"),
            other => panic!("{method:?}: expected NonFinite, got {other:?}"),
        }
    }
    // NaN from the very start, and a NaN initial state.
    let err = solve(
        &NanAfter { from: -1.0 },
        0.0,
        &[0.0],
        1.0,
        Options::default(),
    )
    .unwrap_err();
    assert_eq!(err, Error::NonFinite { t: 0.0 });
    assert_eq!(err.time(), Some(0.0));
    let err = solve(&Decay { k: 1.0 }, 0.0, &[f64::NAN], 1.0, Options::default()).unwrap_err();
    assert_eq!(err, Error::NonFinite { t: 0.0 });
}

#[test]
fn bad_tolerances_are_rejected() {
    let sys = Decay { k: 1.0 };
    for (rtol, atol) in [
        (-1e-6, 1e-9),
        (1e-6, -1.0),
        (f64::NAN, 1e-9),
        (0.0, 0.0),
        (1e-6, f64::INFINITY),
        (2.0, 1e-9),
    ] {
        let opts = Options::new(Method::Dopri5).rtol(rtol).atol(atol);
        let err = solve(&sys, 0.0, &[1.0], 1.0, opts).unwrap_err();
        assert!(
            matches!(err, Error::BadTolerance { .. }),
            "rtol {rtol}, atol {atol}: {err:?}"
        );
        // Refused before anything was integrated: no time.
        assert_eq!(err.time(), None);
    }
    let opts = Options::default().atol_per_component(vec![1e-9, 1e-9]);
    let err = solve(&sys, 0.0, &[1.0], 1.0, opts).unwrap_err();
    assert_eq!(
        err,
        Error::DimensionMismatch {
            what: "atol",
            expected: 1,
            found: 2
        }
    );
}

#[test]
fn bad_options_and_arguments_are_rejected() {
    let sys = Decay { k: 1.0 };
    let bad = |opts: Options| solve(&sys, 0.0, &[1.0], 1.0, opts).unwrap_err();
    assert_eq!(bad(Options::new(Method::Rk4)), Error::FixedStepRequired);
    assert!(matches!(
        bad(Options::default().fixed_step(0.0)),
        Error::BadOption {
            name: "fixed_step",
            ..
        }
    ));
    assert!(matches!(
        bad(Options::default().max_step(-1.0)),
        Error::BadOption {
            name: "max_step",
            ..
        }
    ));
    assert!(matches!(
        bad(Options::default().initial_step(f64::NAN)),
        Error::BadOption {
            name: "initial_step",
            ..
        }
    ));

    let err = solve(&sys, 0.0, &[1.0, 2.0], 1.0, Options::default()).unwrap_err();
    assert_eq!(
        err,
        Error::DimensionMismatch {
            what: "x0",
            expected: 1,
            found: 2
        }
    );
    let err = solve(&sys, 1.0, &[1.0], 0.0, Options::default()).unwrap_err();
    assert!(matches!(err, Error::BadOption { name: "t_end", .. }));
    let err = solve_at(&sys, 0.0, &[1.0], &[], Options::default()).unwrap_err();
    assert!(matches!(err, Error::BadOption { name: "t_end", .. }));
    let err = solve_at(&sys, 0.0, &[1.0], &[0.5, 0.2, 1.0], Options::default()).unwrap_err();
    assert!(matches!(err, Error::BadOption { name: "times", .. }));
}

#[test]
fn step_limit_reports_the_time_reached() {
    let opts = Options::new(Method::Dopri5).max_steps(10).max_step(0.01);
    let err = solve(&Decay { k: 1.0 }, 0.0, &[1.0], 1.0, opts).unwrap_err();
    match err {
        Error::TooManySteps { t, max: 10 } => assert!(t > 0.0 && t < 0.2, "t = {t}"),
        other => panic!("expected TooManySteps, got {other:?}"),
    }
}

#[test]
fn interpolation_outside_the_last_step_is_an_error() {
    let sys = Decay { k: 1.0 };
    let mut integ = Integrator::new(&sys, 0.0, &[1.0], 1.0, Options::default()).unwrap();
    integ.step().unwrap();
    let (start, end) = integ.last_step();
    let mut out = [0.0];
    integ.interpolate(0.5 * (start + end), &mut out).unwrap();
    let err = integ.interpolate(end + 1.0, &mut out).unwrap_err();
    assert_eq!(
        err,
        Error::OutsideStep {
            t: end + 1.0,
            start,
            end
        }
    );
    let err = integ.interpolate(end, &mut [0.0, 0.0]).unwrap_err();
    assert!(matches!(
        err,
        Error::DimensionMismatch { what: "output", .. }
    ));
}

#[test]
fn errors_display_their_context() {
    let msg = Error::StepSizeUnderflow { t: 0.999, h: 1e-16 }.to_string();
    assert!(msg.contains("0.999") && msg.contains("1e-16"), "{msg}");
}

#[test]
// Output times are exact by construction, and checked exactly.
#[allow(clippy::float_cmp)]
fn output_times_step_to_the_end_and_refuse_what_cannot_be_held() {
    assert_eq!(
        solver::output_times(1.0, 0.25).unwrap(),
        [0.0, 0.25, 0.5, 0.75, 1.0]
    );
    // A last interval shorter than the step ends at the end itself.
    assert_eq!(
        solver::output_times(1.0, 0.375).unwrap(),
        [0.0, 0.375, 0.75, 1.0]
    );
    // 3 · 0.3 rounds to just below 0.9: no near-duplicate of the end.
    assert_eq!(
        solver::output_times(0.9, 0.3).unwrap(),
        [0.0, 0.3, 0.6, 0.9]
    );
    // Times read as written, not as sums of rounded steps.
    let times = solver::output_times(3.0, 0.3).unwrap();
    assert_eq!(times[3], 0.9);
    assert_eq!(times[7], 2.1);
    let printed: Vec<String> = times.iter().map(|t| t.to_string()).collect();
    assert!(printed.iter().all(|t| t.len() <= 3), "{printed:?}");
    // An interval that is no short decimal keeps k·every.
    let third = 1.0 / 3.0;
    assert_eq!(solver::output_times(1.0, third).unwrap()[2], 2.0 * third);
    for (end, every) in [
        (0.0, 0.1),
        (1.0, 0.0),
        (f64::NAN, 0.1),
        (1.0, f64::INFINITY),
    ] {
        assert!(matches!(
            solver::output_times(end, every),
            Err(Error::BadOption { .. })
        ));
    }
    let too_many = solver::output_times(1e6, 1e-3);
    assert!(
        matches!(too_many, Err(Error::BadOption { value, .. }) if value > solver::MAX_OUTPUT_TIMES as f64),
        "{too_many:?}"
    );
}

#[test]
fn times_in_messages_read_with_sensible_precision() {
    use solver::Time;
    let shown = |t: f64| Time(t).to_string();
    assert_eq!(shown(0.09999999999999999), "0.1");
    assert_eq!(shown(12.5), "12.5");
    assert_eq!(shown(0.0), "0");
    assert_eq!(shown(1e-300), "1e-300");
    // Ten digits at most, even for a subnormal time (once 320 digits).
    assert_eq!(shown(1e-320), "9.999888672e-321");
    assert_eq!(shown(-3.25e-7), "-3.25e-7");
    assert_eq!(shown(2.0 / 3.0), "0.6666666667");
    assert_eq!(shown(1.5e12), "1.5e12");
    let message = Error::TooManySteps {
        t: 0.09999999999999999,
        max: 10,
    }
    .to_string();
    assert_eq!(message, "more than 10 steps needed, stopped at t = 0.1");
}
