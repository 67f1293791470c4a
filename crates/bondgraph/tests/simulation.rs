//! `Equations::simulate` against analytic solutions, and its errors.

// Inputs given as constants come back as those very numbers: compared exactly.
#![allow(clippy::float_cmp)]

use bondgraph::Error;
use bondgraph::equations::CompileOptions;
use bondgraph::model::file::ModelFile;
use bondgraph::prelude::*;

fn model(name: &str) -> BondGraph {
    let path = format!(
        "{}/../../examples/models/{name}.ron",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(path).unwrap();
    ModelFile::parse(&text).unwrap().build().unwrap()
}

/// The mass–spring–damper of `examples/models` (m = 2, k = 50, b = 3, the spring
/// stretched 0.1 at rest) under a constant force `f`: the damped oscillation
/// about f/k, q(t) = f/k + (q₀ − f/k)·e^(−ζω₀t)·(cos ω_d t + ζω₀/ω_d · sin ω_d t).
fn spring_extension(t: f64, f: f64) -> f64 {
    let (m, k, b, q0) = (2.0f64, 50.0, 3.0, 0.1);
    let w0 = (k / m).sqrt();
    let zeta = b / (2.0 * (k * m).sqrt());
    let wd = w0 * (1.0 - zeta * zeta).sqrt();
    let decay = (-zeta * w0 * t).exp();
    f / k + (q0 - f / k) * decay * ((wd * t).cos() + zeta * w0 / wd * (wd * t).sin())
}

#[test]
fn states_outputs_and_inputs_are_read_by_name() {
    let mut eq = Equations::derive(&model("mass-spring-damper")).unwrap();
    let run = eq
        .simulate(4.0)
        .input("F", 5.0)
        .every(0.25)
        .rtol(1e-10)
        .atol(1e-12)
        .run()
        .unwrap();
    assert_eq!(run.len(), 17);
    for (k, &t) in run.t().iter().enumerate() {
        assert!((t - 0.25 * k as f64).abs() < 1e-12);
    }
    let q = run.state("q_spring").unwrap();
    let x = run.output("x").unwrap();
    let force = run.input("F").unwrap();
    for (k, &t) in run.t().iter().enumerate() {
        assert!((q[k] - spring_extension(t, 5.0)).abs() < 1e-8, "t = {t}");
        // The sensor integrates the velocity from zero: the stretch gained.
        assert!((x[k] - (q[k] - 0.1)).abs() < 1e-9);
        assert_eq!(force[k], 5.0);
    }
    assert_eq!(run.get("q_spring"), Some(q));
    assert_eq!(run.final_state()[1], *q.last().unwrap());
    assert_eq!(run.state_names(), ["p_mass", "q_spring", "q_x"]);
    assert_eq!(run.output_names(), ["x"]);
    assert_eq!(run.input_names(), ["F"]);
    assert!(run.state("x").is_none(), "an output is not a state");
}

#[test]
fn an_input_law_given_as_text_is_a_function_of_time() {
    let mut eq = Equations::derive(&model("mass-spring-damper")).unwrap();
    let run = eq
        .simulate(1.0)
        .input("F", "3 * cos(2 * t) + k")
        .run()
        .unwrap();
    for (t, f) in run.t().iter().zip(run.input("F").unwrap()) {
        assert!((f - (3.0 * (2.0 * t).cos() + 50.0)).abs() < 1e-12);
    }
    // The default output step is t_end / 500.
    assert_eq!(run.len(), 501);
}

#[test]
fn an_initial_value_replaces_the_models() {
    let mut eq = Equations::derive(&model("mass-spring-damper")).unwrap();
    let run = eq
        .simulate(2.0)
        .input("F", 0.0)
        .initial("q_spring", 0.0)
        .run()
        .unwrap();
    // At rest at zero force: nothing moves.
    assert!(
        run.state("q_spring")
            .unwrap()
            .iter()
            .all(|q| q.abs() < 1e-15)
    );
}

#[test]
fn rk4_takes_its_default_number_of_steps() {
    let mut eq = Equations::derive(&model("mass-spring-damper")).unwrap();
    // Steps of t_end / 10 000 that do not add up exactly to t_end in floating
    // point once left a sliver of an extra step.
    for t_end in [1.0, 3.0, 7.3, 10.0] {
        let run = eq
            .simulate(t_end)
            .method(Method::Rk4)
            .input("F", 5.0)
            .run()
            .unwrap();
        assert_eq!(
            run.stats().steps,
            bondgraph::simulation::DEFAULT_RK4_STEPS as usize,
            "t_end = {t_end}"
        );
        let q = *run.state("q_spring").unwrap().last().unwrap();
        assert!((q - spring_extension(t_end, 5.0)).abs() < 1e-9);
    }
}

#[test]
fn rodas4_agrees_with_the_analytic_solution() {
    let mut eq = Equations::derive(&model("mass-spring-damper")).unwrap();
    let run = eq
        .simulate(2.0)
        .method(Method::Rodas4)
        .input("F", 5.0)
        .rtol(1e-9)
        .atol(1e-12)
        .run()
        .unwrap();
    let q = *run.state("q_spring").unwrap().last().unwrap();
    assert!((q - spring_extension(2.0, 5.0)).abs() < 1e-6);
    assert!(run.stats().jacobian_evals > 0);
}

#[test]
fn the_rhs_of_a_state_is_found_by_name() {
    let eq = Equations::derive(&model("mass-spring-damper")).unwrap();
    let rhs = eq.rhs_of("q_spring").unwrap();
    // A 1-junction: the spring's flow is the mass's velocity.
    assert_eq!(eq.arena.to_text(rhs), "p_mass / m");
    assert!(eq.rhs_of("q_nothing").is_none());
}

#[test]
fn unknown_names_are_errors_naming_them() {
    let mut eq = Equations::derive(&model("mass-spring-damper")).unwrap();
    let e = eq.simulate(1.0).initial("q_mass", 1.0).run().unwrap_err();
    assert_eq!(
        e,
        Error::UnknownName {
            what: "state",
            name: "q_mass".into()
        }
    );
    let e = eq.simulate(1.0).input("G", 1.0).run().unwrap_err();
    assert_eq!(
        e,
        Error::UnknownName {
            what: "input",
            name: "G".into()
        }
    );
    let e = eq.simulate(1.0).input("F", "sin(").run().unwrap_err();
    assert!(matches!(e, Error::InExpression { ref element, .. } if element == "F"));
}

#[test]
fn a_storage_element_in_derivative_causality_has_no_state_to_start() {
    // `back` moves with `front`: its momentum follows from `p_front`.
    let mut eq = Equations::derive(&model("two-rigid-masses")).unwrap();
    let e = eq.simulate(1.0).initial("p_back", 1.0).run().unwrap_err();
    let expected = Error::DerivativeState {
        state: "p_back".into(),
        element: "back".into(),
        tied_to: vec!["p_front".into()],
        states: vec!["p_front".into()],
    };
    assert_eq!(e, expected);
    assert_eq!(
        e.to_string(),
        "`back` has no state `p_back`: it is in derivative causality, carried by state \
         `p_front`: give the initial value there"
    );
    // The model's own initial values: the derivation says the same.
    let mut g = model("two-rigid-masses");
    g.initial("p_back", 1.0).unwrap();
    assert_eq!(Equations::derive(&g).unwrap_err(), expected);
    // A name that would be no state anyway stays unknown.
    let e = eq.simulate(1.0).initial("p_drag", 1.0).run().unwrap_err();
    assert!(matches!(e, Error::UnknownName { what: "state", .. }), "{e}");
    // Two capacitors on one effort: the second's charge follows the first's.
    let mut g = BondGraph::new("two capacitors");
    g.add("node", ElementKind::Zero).unwrap();
    g.add("c1", ElementKind::compliance("1")).unwrap();
    g.add("c2", ElementKind::compliance("2")).unwrap();
    g.add("leak", ElementKind::resistance("1")).unwrap();
    for end in ["c1", "c2", "leak"] {
        g.bond("node", end).unwrap();
    }
    let mut eq = Equations::derive(&g).unwrap();
    match eq.simulate(1.0).initial("q_c2", 1.0).run().unwrap_err() {
        Error::DerivativeState { tied_to, .. } => assert_eq!(tied_to, ["q_c1"]),
        other => panic!("{other}"),
    }
}

#[test]
fn bad_settings_and_failures_are_told_apart() {
    let mut eq = Equations::derive(&model("mass-spring-damper")).unwrap();
    let e = eq.simulate(1.0).every(-1.0).run().unwrap_err();
    assert!(matches!(e, Error::SimulationSettings(_)), "{e}");
    let e = eq.simulate(1.0).rtol(-1.0).run().unwrap_err();
    assert!(matches!(e, Error::SimulationSettings(_)), "{e}");
    let e = eq.simulate(10.0).max_steps(5).run().unwrap_err();
    match e {
        Error::Simulation {
            error: solver::Error::TooManySteps { t, max: 5 },
            ..
        } => assert!(t > 0.0 && t < 10.0),
        other => panic!("{other}"),
    }
}

#[test]
fn an_input_without_a_value_says_how_to_give_one() {
    let mut g = BondGraph::new("open");
    g.input("u", None).unwrap();
    g.add("source", ElementKind::se("u")).unwrap();
    g.add("r", ElementKind::resistance("1")).unwrap();
    g.bond("source", "r").unwrap();
    let mut eq = Equations::derive(&g).unwrap();
    let e = eq.simulate(1.0).run().unwrap_err();
    assert_eq!(e, Error::InputWithoutValue { input: "u".into() });
    assert!(e.to_string().contains("--input u=EXPR"));
    let run = eq.simulate(1.0).input("u", "2 * t").run().unwrap();
    assert_eq!(*run.input("u").unwrap().last().unwrap(), 2.0);
}

#[test]
fn a_trajectory_too_large_to_keep_is_refused_before_the_run() {
    // Twelve capacitors on one node behind a resistor: 12 states and an input.
    let mut g = BondGraph::new("wide");
    g.input("V", Some("1")).unwrap();
    g.add("source", ElementKind::se("V")).unwrap();
    g.add("wire", ElementKind::One).unwrap();
    g.add("resistor", ElementKind::resistance("1")).unwrap();
    g.bond("source", "wire").unwrap();
    g.bond("wire", "resistor").unwrap();
    for k in 0..12 {
        let (junction, cap) = (format!("node{k}"), format!("c{k}"));
        g.add(&junction, ElementKind::Zero).unwrap();
        g.add(&cap, ElementKind::compliance("1")).unwrap();
        g.add(&format!("r{k}"), ElementKind::resistance("1"))
            .unwrap();
        g.bond("wire", &junction).unwrap();
        g.bond(&junction, &cap).unwrap();
        g.bond(&junction, &format!("r{k}")).unwrap();
    }
    let mut eq = Equations::derive(&g).unwrap();
    let columns = eq.states.len() + eq.outputs.len() + eq.inputs.len();
    assert_eq!(columns, 13);
    // 5·10⁶ rows of 13 values: 6.5·10⁷ > 5·10⁷, refused before anything runs.
    match eq.simulate(5.0).every(1e-6).run() {
        Err(Error::TrajectoryTooLarge {
            rows,
            columns,
            bytes,
        }) => {
            assert_eq!((rows, columns), (5_000_001, 13));
            assert_eq!(bytes, 5_000_001 * 13 * 8);
        }
        other => panic!("expected a refusal, got {:?}", other.map(|t| t.len())),
    }
    // The same output interval over a short time is within the limit, and runs.
    let run = eq.simulate(0.01).every(1e-6).run().unwrap();
    assert_eq!(run.len(), 10_001);
}

#[test]
fn the_time_derivative_is_symbolic_and_zero_where_t_does_not_appear() {
    // ṗ = F(t) − k·q − b·p/m with F = 3·cos(2t) + k: ∂f/∂t = (−6·sin 2t, 0, 0).
    let mut eq = Equations::derive(&model("mass-spring-damper")).unwrap();
    let law = eq.parse_law_of_time("F", "3 * cos(2 * t) + k").unwrap();
    let mut forced = eq
        .compile_with(&CompileOptions::new().input("F", law))
        .unwrap();
    let mut dfdt = [f64::NAN; 3];
    for (t, x) in [(0.3, [0.1, -0.2, 0.4]), (2.9, [-1.5, 0.05, 3.0])] {
        assert!(forced.time_derivative(t, &x, &mut dfdt).unwrap());
        assert!((dfdt[0] + 6.0 * (2.0 * t).sin()).abs() < 1e-12, "t = {t}");
        assert_eq!(dfdt[1..], [0.0, 0.0]);
    }
    // A constant force: autonomous, so all zero.
    let five = eq.parse_law_of_time("F", "5").unwrap();
    let mut constant = eq
        .compile_with(&CompileOptions::new().input("F", five))
        .unwrap();
    dfdt = [f64::NAN; 3];
    assert!(
        constant
            .time_derivative(1.0, &[0.1, 0.2, 0.3], &mut dfdt)
            .unwrap()
    );
    assert_eq!(dfdt, [0.0; 3]);
    // Without the Jacobian there is no time derivative either.
    let mut bare = eq
        .compile_with(&CompileOptions::new().input("F", law).jacobian(false))
        .unwrap();
    assert!(
        !bare
            .time_derivative(1.0, &[0.1, 0.2, 0.3], &mut dfdt)
            .unwrap()
    );
}

#[test]
fn rodas4_takes_the_time_derivative_from_the_equations() {
    // The forced oscillator with F = 5 (autonomous): one right-hand side per
    // Jacobian fewer than a forward difference in t would take; the answer is
    // the analytic one.
    let mut eq = Equations::derive(&model("mass-spring-damper")).unwrap();
    let run = eq
        .simulate(4.0)
        .input("F", 5.0)
        .method(Method::Rodas4)
        .rtol(1e-9)
        .atol(1e-11)
        .every(0.5)
        .run()
        .unwrap();
    let s = run.stats();
    assert!(s.jacobian_evals > 0);
    for (k, &t) in run.t().iter().enumerate() {
        let q = run.state("q_spring").unwrap()[k];
        assert!((q - spring_extension(t, 5.0)).abs() < 1e-6, "t = {t}");
    }
    // f at each Jacobian, five per attempt, and the initial step's guesses (two).
    assert_eq!(
        s.rhs_evals,
        s.jacobian_evals + 5 * (s.steps + s.rejected) + 2
    );
}

/// Extra columns: a recorded expression of the state and an integral of one,
/// on the RC decay q(t) = e^(−t) (R = 2, C = 0.5), whose integral from 0 is
/// 1 − e^(−t).
#[test]
fn recorded_and_accumulated_columns_follow_the_solution() {
    let mut g = BondGraph::new("decay");
    g.parameter("R", 2.0).unwrap();
    g.parameter("C", 0.5).unwrap();
    g.add("c", ElementKind::compliance("C")).unwrap();
    g.add("r", ElementKind::resistance("R")).unwrap();
    g.add("node", ElementKind::Zero).unwrap();
    g.bond("node", "c").unwrap();
    g.bond("node", "r").unwrap();
    g.initial("q_c", 1.0).unwrap();
    let mut eq = Equations::derive(&g).unwrap();
    let q = eq.state("q_c").unwrap().symbol;
    let square = eq.arena.mul(q, q);
    let run = eq
        .simulate(2.0)
        .every(0.5)
        .rtol(1e-10)
        .atol(1e-12)
        .record("q2", square)
        .accumulate("area", q)
        .run()
        .unwrap();
    assert_eq!(run.energy_names(), ["q2", "area"]);
    assert_eq!(
        run.state_names(),
        ["q_c"],
        "the integral is no state of the model"
    );
    for (k, t) in run.t().iter().enumerate() {
        let exact = (-t).exp();
        assert!((run.energy("q2").unwrap()[k] - exact * exact).abs() < 1e-8);
        assert!((run.energy("area").unwrap()[k] - (1.0 - exact)).abs() < 1e-8);
    }
}

#[test]
fn rodas4_runs_a_model_beyond_its_dense_limit_in_the_sparse_pattern() {
    // A chain of independent RC cells, one state each, MAX_DENSE_STATES + 1 of
    // them, with different time constants R·C = 1 + k/n: dense matrices would
    // take 1.6 GB, the pattern has one entry per state.
    let n = solver::MAX_DENSE_STATES + 1;
    let tau = |k: usize| 1.0 + k as f64 / n as f64;
    let mut g = BondGraph::new("cells");
    for k in 0..n {
        let (node, cap, res) = (format!("n{k}"), format!("c{k}"), format!("r{k}"));
        g.add(&node, ElementKind::Zero).unwrap();
        g.add(&cap, ElementKind::compliance("1")).unwrap();
        g.add(&res, ElementKind::resistance(tau(k).to_string()))
            .unwrap();
        g.bond(&node, &cap).unwrap();
        g.bond(&node, &res).unwrap();
    }
    let mut eq = Equations::derive(&g).unwrap();
    assert_eq!(eq.states.len(), n);
    let run = eq
        .simulate(1.0)
        .method(Method::Rodas4)
        .rtol(1e-8)
        .atol(1e-10)
        .every(1.0)
        .initial_state(vec![1.0; n])
        .run()
        .unwrap();
    // q_k(t) = e^{−t/τ_k}.
    let last = run.final_state();
    for (k, q) in last.iter().enumerate() {
        let exact = (-1.0 / tau(k)).exp();
        assert!((q - exact).abs() < 1e-7, "cell {k}: {q} against {exact}");
    }
    assert!(run.stats().lu_decompositions > 0);
}
