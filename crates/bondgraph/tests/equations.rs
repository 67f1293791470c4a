//! Derived state equations against equations derived by hand, evaluated at random
//! states, inputs and times.

mod common;

use bondgraph::equations::{Equations, StateKind};
use bondgraph::model::{BondGraph, CLaw, ElementKind, ILaw, RLaw};
use common::{Point, Rng, close, eval, rhs};

fn model(name: &str, params: &[(&str, f64)], inputs: &[(&str, &str)]) -> BondGraph {
    let mut g = BondGraph::new(name);
    for (p, v) in params {
        g.parameter(p, *v).unwrap();
    }
    for (u, e) in inputs {
        g.input(u, Some(e)).unwrap();
    }
    g
}

fn add(g: &mut BondGraph, elements: &[(&str, ElementKind)], bonds: &[(&str, &str)]) {
    for (n, k) in elements {
        g.add(n, k.clone()).unwrap();
    }
    for (a, b) in bonds {
        g.bond(a, b).unwrap();
    }
}

fn state_names(eq: &Equations) -> Vec<&str> {
    eq.states.iter().map(|s| s.name.as_str()).collect()
}

#[test]
fn series_rlc() {
    let (r, l, c) = (10.0, 0.1, 1e-3);
    let mut g = model("rlc", &[("R", r), ("L", l), ("C", c)], &[("V", "sin(t)")]);
    add(
        &mut g,
        &[
            ("source", ElementKind::se("V")),
            ("loop", ElementKind::One),
            ("resistor", ElementKind::resistance("R")),
            ("inductor", ElementKind::inertance("L")),
            ("capacitor", ElementKind::compliance("C")),
        ],
        &[
            ("source", "loop"),
            ("loop", "resistor"),
            ("loop", "inductor"),
            ("loop", "capacitor"),
        ],
    );
    let eq = Equations::derive(&g).unwrap();
    assert_eq!(state_names(&eq), ["p_inductor", "q_capacitor"]);
    assert_eq!(eq.states[0].kind, StateKind::P);
    assert!(eq.is_explicit());
    let mut rng = Rng::new(1);
    for _ in 0..20 {
        let (p, q, v) = (
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1e-3, 1e-3),
            rng.uniform(-5.0, 5.0),
        );
        let at = Point {
            states: &[("p_inductor", p), ("q_capacitor", q)],
            inputs: &[("V", v)],
            t: 0.0,
        };
        close(rhs(&eq, "q_capacitor", &at), p / l, "q̇");
        close(rhs(&eq, "p_inductor", &at), v - r * p / l - q / c, "ṗ");
    }
}

#[test]
fn mass_spring_damper_with_position_sensor() {
    let (m, k, b) = (2.0, 50.0, 3.0);
    let mut g = model("msd", &[("m", m), ("k", k), ("b", b)], &[("F", "sin(t)")]);
    add(
        &mut g,
        &[
            ("force", ElementKind::se("F")),
            ("v", ElementKind::One),
            ("mass", ElementKind::inertance("m")),
            ("spring", ElementKind::stiffness("k")),
            ("damper", ElementKind::resistance("b")),
            ("x", ElementKind::DisplacementSensor),
        ],
        &[
            ("force", "v"),
            ("v", "mass"),
            ("v", "spring"),
            ("v", "damper"),
            ("v", "x"),
        ],
    );
    g.initial("q_spring", 0.25).unwrap();
    let eq = Equations::derive(&g).unwrap();
    assert_eq!(state_names(&eq), ["p_mass", "q_spring", "q_x"]);
    // The value given is kept exactly, bit for bit.
    assert_eq!(
        eq.state("q_spring").unwrap().initial.to_bits(),
        0.25f64.to_bits()
    );
    let mut rng = Rng::new(2);
    for _ in 0..20 {
        let (p, q, x, f) = (
            rng.uniform(-3.0, 3.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-2.0, 2.0),
        );
        let at = Point {
            states: &[("p_mass", p), ("q_spring", q), ("q_x", x)],
            inputs: &[("F", f)],
            t: 0.0,
        };
        close(rhs(&eq, "p_mass", &at), f - k * q - b * p / m, "ṗ");
        close(rhs(&eq, "q_spring", &at), p / m, "q̇");
        close(rhs(&eq, "q_x", &at), p / m, "ẋ");
        close(eval(&eq, eq.outputs[0].value, &at), x, "sensor output");
    }
}

#[test]
fn dc_motor_gyrator() {
    let (ra, la, km, j, bm) = (1.0, 0.5, 0.01, 0.01, 0.1);
    let mut g = model(
        "dc motor",
        &[("Ra", ra), ("La", la), ("K", km), ("J", j), ("bm", bm)],
        &[("V", "1"), ("T_load", "0")],
    );
    add(
        &mut g,
        &[
            ("supply", ElementKind::se("V")),
            ("armature", ElementKind::One),
            ("Ra", ElementKind::resistance("Ra")),
            ("La", ElementKind::inertance("La")),
            ("motor", ElementKind::gy("K")),
            ("rotor", ElementKind::One),
            ("J", ElementKind::inertance("J")),
            ("friction", ElementKind::resistance("bm")),
            ("load", ElementKind::se("-T_load")),
        ],
        &[
            ("supply", "armature"),
            ("armature", "Ra"),
            ("armature", "La"),
            ("armature", "motor"),
            ("motor", "rotor"),
            ("rotor", "J"),
            ("rotor", "friction"),
            ("load", "rotor"),
        ],
    );
    let eq = Equations::derive(&g).unwrap();
    let mut rng = Rng::new(3);
    for _ in 0..20 {
        let (lam, h, v, tl) = (
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(0.0, 24.0),
            rng.uniform(-1.0, 1.0),
        );
        let at = Point {
            states: &[("p_La", lam), ("p_J", h)],
            inputs: &[("V", v), ("T_load", tl)],
            t: 0.0,
        };
        let (i, w) = (lam / la, h / j);
        // GY: e₁ = K·f₂ (back EMF), e₂ = K·f₁ (torque).
        close(rhs(&eq, "p_La", &at), v - ra * i - km * w, "armature");
        close(rhs(&eq, "p_J", &at), km * i - bm * w - tl, "rotor");
    }
}

#[test]
fn lever_transformer() {
    let (n, m, k, b) = (0.25, 4.0, 100.0, 2.0);
    let mut g = model(
        "lever",
        &[("n", n), ("m", m), ("k", k), ("b", b)],
        &[("F", "1")],
    );
    add(
        &mut g,
        &[
            ("push", ElementKind::se("F")),
            ("long_arm", ElementKind::One),
            ("lever", ElementKind::tf("n")),
            ("short_arm", ElementKind::One),
            ("load", ElementKind::inertance("m")),
            ("spring", ElementKind::stiffness("k")),
            ("damper", ElementKind::resistance("b")),
        ],
        &[
            ("push", "long_arm"),
            ("long_arm", "lever"),
            ("lever", "short_arm"),
            ("short_arm", "load"),
            ("short_arm", "spring"),
            ("short_arm", "damper"),
        ],
    );
    let mut eq = Equations::derive(&g).unwrap();
    let mut rng = Rng::new(4);
    for _ in 0..20 {
        let (p, q, f) = (
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-3.0, 3.0),
        );
        let at = Point {
            states: &[("p_load", p), ("q_spring", q)],
            inputs: &[("F", f)],
            t: 0.0,
        };
        // TF: e₁ = n·e₂ so the load side feels F/n; f₂ = n·f₁.
        close(rhs(&eq, "p_load", &at), f / n - k * q - b * p / m, "ṗ");
        close(rhs(&eq, "q_spring", &at), p / m, "q̇");
        // The push moves with f₁ = f₂/n.
        close(eval(&eq, eq.flows[0], &at), p / m / n, "input flow");
    }
    let lin = eq.linear_model().unwrap().expect("the lever is linear");
    let expected_a = [[-b / m, -k], [1.0 / m, 0.0]];
    for (i, row) in expected_a.iter().enumerate() {
        for (jj, v) in row.iter().enumerate() {
            close(lin.a[(i, jj)], *v, "A");
        }
    }
    close(lin.b[(0, 0)], 1.0 / n, "B");
    close(lin.b[(1, 0)], 0.0, "B");
}

#[test]
fn rigidly_coupled_masses_are_one_state() {
    let (m1, m2, b) = (1.5, 2.5, 0.7);
    let mut g = model(
        "two masses",
        &[("m1", m1), ("m2", m2), ("b", b)],
        &[("F", "cos(t)")],
    );
    add(
        &mut g,
        &[
            ("force", ElementKind::se("F")),
            ("v", ElementKind::One),
            ("first", ElementKind::inertance("m1")),
            ("second", ElementKind::inertance("m2")),
            ("drag", ElementKind::resistance("b")),
        ],
        &[
            ("force", "v"),
            ("v", "first"),
            ("v", "second"),
            ("v", "drag"),
        ],
    );
    let mut eq = Equations::derive(&g).unwrap();
    assert_eq!(eq.derivative_elements(), ["second"]);
    assert_eq!(state_names(&eq), ["p_first"]);
    assert!(eq.is_explicit(), "a 1×1 coupling is eliminated");
    let mut rng = Rng::new(5);
    for _ in 0..20 {
        let (p, f) = (rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0));
        let at = Point {
            states: &[("p_first", p)],
            inputs: &[("F", f)],
            t: 0.0,
        };
        // One body of mass m1 + m2 moving with v = p/m1.
        let v = p / m1;
        close(rhs(&eq, "p_first", &at), m1 * (f - b * v) / (m1 + m2), "ṗ₁");
    }
    // Stored energy counts both masses: ½(m1 + m2)v².
    let h = eq.energy().stored.unwrap();
    let at = Point {
        states: &[("p_first", 3.0)],
        inputs: &[("F", 0.0)],
        t: 0.0,
    };
    close(
        eval(&eq, h, &at),
        0.5 * (m1 + m2) * (3.0 / m1) * (3.0 / m1),
        "H",
    );
    assert!(eq.linear_model().unwrap().is_some());
}

#[test]
fn resistor_ladder_loop_is_solved() {
    let (r1, r2, r3, c) = (1.0, 2.0, 3.0, 0.5);
    let mut g = model(
        "ladder",
        &[("R1", r1), ("R2", r2), ("R3", r3), ("C", c)],
        &[("V", "1")],
    );
    add(
        &mut g,
        &[
            ("source", ElementKind::se("V")),
            ("series1", ElementKind::One),
            ("r1", ElementKind::resistance("R1")),
            ("node", ElementKind::Zero),
            ("r2", ElementKind::resistance("R2")),
            ("series3", ElementKind::One),
            ("r3", ElementKind::resistance("R3")),
            ("out", ElementKind::Zero),
            ("cap", ElementKind::compliance("C")),
        ],
        &[
            ("source", "series1"),
            ("series1", "r1"),
            ("series1", "node"),
            ("node", "r2"),
            ("node", "series3"),
            ("series3", "r3"),
            ("series3", "out"),
            ("out", "cap"),
        ],
    );
    let eq = Equations::derive(&g).unwrap();
    assert_eq!(eq.algebraic_loop_elements().len(), 1);
    let in_loop = &eq.algebraic_loop_elements()[0];
    assert!(
        in_loop.contains(&"r1") && in_loop.contains(&"r2"),
        "{in_loop:?}"
    );
    assert!(eq.is_explicit(), "a small linear loop is eliminated");
    let mut rng = Rng::new(6);
    for _ in 0..20 {
        let (q, v) = (rng.uniform(-1.0, 1.0), rng.uniform(-3.0, 3.0));
        let at = Point {
            states: &[("q_cap", q)],
            inputs: &[("V", v)],
            t: 0.0,
        };
        // Node voltage from Kirchhoff's laws, solved by hand.
        let uc = q / c;
        let ub = (r3 * v / r1 + uc) / (1.0 + r3 / r1 + r3 / r2);
        close(rhs(&eq, "q_cap", &at), (ub - uc) / r3, "q̇");
    }
}

#[test]
fn modulated_transformer_with_sensor_signal() {
    let (m, k, b) = (1.2, 30.0, 0.4);
    let mut g = model("mtf", &[("m", m), ("k", k), ("b", b)], &[("F", "sin(t)")]);
    add(
        &mut g,
        &[
            ("force", ElementKind::se("F")),
            ("drive", ElementKind::One),
            ("mass", ElementKind::inertance("m")),
            ("x", ElementKind::DisplacementSensor),
            ("gear", ElementKind::mtf("1 + x^2")),
            ("output", ElementKind::One),
            ("spring", ElementKind::stiffness("k")),
            ("damper", ElementKind::resistance("b")),
        ],
        &[
            ("force", "drive"),
            ("drive", "mass"),
            ("drive", "x"),
            ("drive", "gear"),
            ("gear", "output"),
            ("output", "spring"),
            ("output", "damper"),
        ],
    );
    let eq = Equations::derive(&g).unwrap();
    let mut rng = Rng::new(7);
    for _ in 0..20 {
        let (p, q, x, f) = (
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-2.0, 2.0),
            rng.uniform(-1.0, 1.0),
        );
        let at = Point {
            states: &[("p_mass", p), ("q_x", x), ("q_spring", q)],
            inputs: &[("F", f)],
            t: 0.0,
        };
        let mu = 1.0 + x * x;
        let f2 = mu * p / m;
        let e2 = k * q + b * f2;
        close(rhs(&eq, "p_mass", &at), f - mu * e2, "ṗ");
        close(rhs(&eq, "q_spring", &at), f2, "q̇");
        close(rhs(&eq, "q_x", &at), p / m, "ẋ");
    }
}

#[test]
fn nonlinear_pendulum() {
    let (m, gr, l, c) = (1.0, 9.81, 0.5, 0.05);
    let mut g = model("pendulum", &[("m", m), ("g", gr), ("l", l), ("c", c)], &[]);
    add(
        &mut g,
        &[
            ("swing", ElementKind::One),
            ("inertia", ElementKind::I(ILaw::Inertance("m*l^2".into()))),
            (
                "gravity",
                ElementKind::C(CLaw::Effort("m*g*l*sin(q)".into())),
            ),
            ("pivot", ElementKind::resistance("c")),
        ],
        &[
            ("swing", "inertia"),
            ("swing", "gravity"),
            ("swing", "pivot"),
        ],
    );
    let mut eq = Equations::derive(&g).unwrap();
    assert!(eq.linear_model().unwrap().is_none());
    // The gravity moment integrates to the potential m·g·l·(1 − cos θ).
    let h = eq.energy().stored.expect("sin(q) integrates");
    let mut rng = Rng::new(8);
    for _ in 0..20 {
        let (p, th) = (rng.uniform(-1.0, 1.0), rng.uniform(-3.0, 3.0));
        let at = Point {
            states: &[("p_inertia", p), ("q_gravity", th)],
            inputs: &[],
            t: 0.0,
        };
        let w = p / (m * l * l);
        close(
            rhs(&eq, "p_inertia", &at),
            -m * gr * l * th.sin() - c * w,
            "ṗ",
        );
        close(rhs(&eq, "q_gravity", &at), w, "θ̇");
        let potential = m * gr * l * (1.0 - th.cos());
        close(eval(&eq, h, &at), p * w / 2.0 + potential, "H");
    }
    // Linearised about the bottom: the gravity spring has stiffness m·g·l.
    let lin = eq.linearize(&[0.0, 0.0], &[], 0.0).unwrap();
    close(lin.a[(0, 1)], -m * gr * l, "∂ṗ/∂θ");
    close(lin.a[(1, 0)], 1.0 / (m * l * l), "∂θ̇/∂p");
}

#[test]
fn flow_source_and_every_resistor_law() {
    // Sf → 0 with a capacitor and a resistor: the capacitor sets the effort, so
    // the resistor receives the effort and needs its flow law.
    let (c, g_) = (0.2, 1.5);
    for (law, expected) in [
        (
            RLaw::Resistance("1/G".into()),
            Box::new(move |e: f64| g_ * e) as Box<dyn Fn(f64) -> f64>,
        ),
        (
            RLaw::Flow("G*e^3".into()),
            Box::new(move |e: f64| g_ * e.powi(3)),
        ),
        (
            RLaw::Both {
                effort: "cbrt_unused*f".into(),
                flow: "G*sin(e)".into(),
            },
            Box::new(move |e: f64| g_ * e.sin()),
        ),
    ] {
        let mut g = model(
            "sf",
            &[("C", c), ("G", g_), ("cbrt_unused", 1.0)],
            &[("i", "2*t")],
        );
        add(
            &mut g,
            &[
                ("source", ElementKind::sf("i")),
                ("node", ElementKind::Zero),
                ("cap", ElementKind::compliance("C")),
                ("leak", ElementKind::R(law)),
            ],
            &[("source", "node"), ("node", "cap"), ("node", "leak")],
        );
        let eq = Equations::derive(&g).unwrap();
        let at = Point {
            states: &[("q_cap", 0.3)],
            inputs: &[("i", 0.7)],
            t: 0.0,
        };
        close(rhs(&eq, "q_cap", &at), 0.7 - expected(0.3 / c), "q̇");
    }
}

#[test]
fn resistor_law_given_the_other_way_is_implicit() {
    let mut g = model("implicit", &[("C", 0.5), ("b", 2.0)], &[]);
    add(
        &mut g,
        &[
            ("node", ElementKind::Zero),
            ("cap", ElementKind::compliance("C")),
            ("cubic", ElementKind::R(RLaw::Effort("b*f^3".into()))),
        ],
        &[("node", "cap"), ("node", "cubic")],
    );
    let eq = Equations::derive(&g).unwrap();
    assert!(!eq.is_explicit());
    assert_eq!(eq.algebraic.len(), 1);
    // At the solution f = cbrt(e/b), the residual vanishes and q̇ = −f.
    let (q, z) = (0.8, (0.8 / 0.5 / 2.0f64).cbrt());
    let mut values = std::collections::HashMap::new();
    values.insert(eq.state("q_cap").unwrap().symbol, q);
    values.insert(eq.algebraic[0].unknown, z);
    for (p, v) in &eq.parameters {
        values.insert(p.symbol, *v);
    }
    let residual = eq
        .arena
        .eval(eq.algebraic[0].residual, &|s| values.get(&s).copied())
        .unwrap();
    assert!(residual.abs() < 1e-12, "{residual}");
    let qdot = eq
        .arena
        .eval(eq.rhs[0], &|s| values.get(&s).copied())
        .unwrap();
    close(qdot, -z, "q̇");
}

#[test]
fn sensors_gyrator_modulated_sources_and_nonlinear_inertia() {
    // Left: an MSf feeds a 0-junction with a capacitor, an effort sensor and a
    // momentum sensor. Right: an MSe driven by that effort sensor pushes a
    // 1-junction with a flow sensor into an MGY (modulus growing with t), whose
    // port 2 feeds a 0-junction with a cubic-law inertia and a spring. The MSf is
    // modulated by the flow sensor, closing a signal path from right to left.
    let (c, a, km, kc) = (2.0, 0.3, 1.5, 4.0);
    let mut g = model("mix", &[("C", c), ("a", a), ("K", km), ("kc", kc)], &[]);
    add(
        &mut g,
        &[
            ("flow_in", ElementKind::msf("-v_meas")),
            ("node", ElementKind::Zero),
            ("cap", ElementKind::compliance("C")),
            ("e_meas", ElementKind::EffortSensor),
            ("impulse", ElementKind::MomentumSensor),
            ("push", ElementKind::mse("a*e_meas")),
            ("line", ElementKind::One),
            ("v_meas", ElementKind::FlowSensor),
            ("gyro", ElementKind::mgy("K*(1 + t)")),
            ("rotor", ElementKind::Zero),
            ("body", ElementKind::I(ILaw::Flow("p^3".into()))),
            ("spring", ElementKind::stiffness("kc")),
        ],
        &[
            ("flow_in", "node"),
            ("node", "cap"),
            ("node", "e_meas"),
            ("node", "impulse"),
            ("push", "line"),
            ("line", "v_meas"),
            ("line", "gyro"),
            ("gyro", "rotor"),
            ("rotor", "body"),
            ("rotor", "spring"),
        ],
    );
    let eq = Equations::derive(&g).unwrap();
    assert_eq!(
        state_names(&eq),
        ["q_cap", "p_impulse", "p_body", "q_spring"]
    );
    assert!(eq.derivative_elements().is_empty());
    let mut rng = Rng::new(9);
    for _ in 0..20 {
        let (q, pi, p, qs, t) = (
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(0.0, 2.0),
        );
        let at = Point {
            states: &[
                ("q_cap", q),
                ("p_impulse", pi),
                ("p_body", p),
                ("q_spring", qs),
            ],
            inputs: &[],
            t,
        };
        let r = km * (1.0 + t);
        // The spring sets the rotor effort e₂; the gyrator, setting neither
        // effort, passes f₁ = e₂/r to the line and f₂ = e₁/r to the rotor, with
        // e₁ = a·e_node − 0 (the flow sensor takes no effort).
        let e_node = q / c;
        let e2 = kc * qs;
        let f1 = e2 / r;
        let e1 = a * e_node;
        close(
            rhs(&eq, "q_cap", &at),
            -f1,
            "q̇ of the capacitor (MSf = −v_meas)",
        );
        close(
            rhs(&eq, "p_impulse", &at),
            e_node,
            "momentum sensor integrates the node effort",
        );
        close(rhs(&eq, "p_body", &at), e2, "ṗ of the body");
        close(
            rhs(&eq, "q_spring", &at),
            e1 / r - p.powi(3),
            "q̇ of the spring",
        );
        let output = |name: &str| {
            eval(
                &eq,
                eq.outputs.iter().find(|o| o.name == name).unwrap().value,
                &at,
            )
        };
        close(output("e_meas"), e_node, "effort sensor");
        close(output("v_meas"), f1, "flow sensor");
        close(output("impulse"), pi, "momentum sensor");
    }
}

#[test]
fn external_functions_with_partials() {
    use bondgraph::model::ExternalFunction;
    use std::sync::Arc;
    let mut g = model("external", &[("m", 1.0)], &[]);
    g.function(ExternalFunction {
        name: "cube".into(),
        arity: 1,
        eval: Arc::new(|a: &[f64]| a[0].powi(3)),
        partials: vec![Some("cube_slope".into())],
    })
    .unwrap();
    g.function(ExternalFunction {
        name: "cube_slope".into(),
        arity: 1,
        eval: Arc::new(|a: &[f64]| 3.0 * a[0] * a[0]),
        partials: vec![None],
    })
    .unwrap();
    add(
        &mut g,
        &[
            ("v", ElementKind::One),
            ("mass", ElementKind::inertance("m")),
            ("hard", ElementKind::C(CLaw::Effort("cube(q)".into()))),
        ],
        &[("v", "mass"), ("v", "hard")],
    );
    let mut eq = Equations::derive(&g).unwrap();
    let at = Point {
        states: &[("p_mass", 0.0), ("q_hard", 0.5)],
        inputs: &[],
        t: 0.0,
    };
    close(rhs(&eq, "p_mass", &at), -0.125, "ṗ = −cube(q)");
    let lin = eq.linearize(&[0.0, 0.5], &[], 0.0).unwrap();
    close(lin.a[(0, 1)], -0.75, "∂ṗ/∂q = −cube_slope(q)");
    // A partial naming no function is reported when deriving.
    let mut bad = model("bad", &[], &[]);
    bad.function(ExternalFunction {
        name: "f".into(),
        arity: 1,
        eval: Arc::new(|a: &[f64]| a[0]),
        partials: vec![Some("nowhere".into())],
    })
    .unwrap();
    add(
        &mut bad,
        &[
            ("s", ElementKind::se("f(t)")),
            ("r", ElementKind::resistance("1")),
        ],
        &[("s", "r")],
    );
    assert!(matches!(
        Equations::derive(&bad),
        Err(bondgraph::Error::UnknownName {
            what: "function",
            ..
        })
    ));
}

#[test]
fn a_state_named_like_a_parameter_is_an_error() {
    // The spring's state is `q_spring`, which the parameter already is.
    let mut g = model("clash", &[("k", 2.0), ("q_spring", 1.0)], &[]);
    add(
        &mut g,
        &[
            ("j", ElementKind::Zero),
            ("spring", ElementKind::stiffness("k")),
            ("r", ElementKind::resistance("q_spring")),
        ],
        &[("j", "spring"), ("j", "r")],
    );
    match Equations::derive(&g) {
        Err(bondgraph::Error::DuplicateName { name, .. }) => assert_eq!(name, "q_spring"),
        other => panic!("expected a duplicate name, got {other:?}"),
    }
}
