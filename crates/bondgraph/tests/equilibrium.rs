//! Static equilibria against formulas worked out by hand, and the models that
//! have none or many.

mod common;

use std::collections::HashMap;

use bondgraph::Error;
use bondgraph::equations::Equations;
use bondgraph::model::{BondGraph, ElementKind};
use common::close;

fn derive(text: &str) -> Equations {
    Equations::derive(&BondGraph::from_ron(text).unwrap()).unwrap()
}

fn example(name: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/models")
        .join(name);
    std::fs::read_to_string(path).unwrap()
}

/// The equilibrium from the model's initial state, inputs as in the model, at t = 0.
fn rest(eq: &mut Equations) -> Result<Vec<f64>, Error> {
    let guess = eq.initial_state();
    eq.equilibrium(&HashMap::new(), 0.0, &guess)
}

/// The residual f(x) at `x`, inputs at t = 0: what must be zero at rest.
fn residual(eq: &mut Equations, x: &[f64]) -> Vec<f64> {
    let mut compiled = eq.compile().unwrap();
    let mut f = vec![0.0; x.len()];
    compiled.rhs(0.0, x, &mut f).unwrap();
    f
}

/// A mass on a spring, pulled down by gravity: ṗ = −m g − Φ(q), q̇ = p/m with q
/// the spring's upward stretch (its bond points out of the mass's 1-junction).
fn hanging(law: &str) -> String {
    format!(
        r#"Model(
    name: "hanging mass",
    parameters: {{ "m": 2.0, "k": 50.0, "g": 9.81 }},
    elements: [
        (name: "gravity", kind: Se(effort: "-m*g")),
        (name: "v", kind: One),
        (name: "mass", kind: I(Inertance("m"))),
        (name: "spring", kind: C({law})),
    ],
    bonds: [(from: "gravity", to: "v"), (from: "v", to: "mass"), (from: "v", to: "spring")],
)"#
    )
}

#[test]
fn a_mass_on_a_spring_rests_stretched_by_its_weight() {
    let (m, k, g) = (2.0, 50.0, 9.81);
    let mut eq = derive(&hanging("Stiffness(\"k\")"));
    let x = rest(&mut eq).unwrap();
    // ṗ = 0 needs k q = −m g; q̇ = p/m = 0 needs p = 0.
    assert_eq!(x[0].to_bits(), 0.0f64.to_bits(), "p = 0, and not -0");
    close(x[1], -m * g / k, "q = −m g / k");
}

#[test]
fn the_quarter_car_rests_with_both_springs_carrying_the_weight_above_them() {
    let (ms, mu, ks, kt, g) = (250.0, 35.0, 16000.0, 160000.0, 9.81);
    let text = example("quarter-car-flat.ron");
    let mut eq = derive(&text);
    let x = rest(&mut eq).unwrap();
    // At rest both masses are still (v_road(0) = 0), the suspension carries the
    // body and the tyre carries both.
    let hand = [0.0, 0.0, ms * g / ks, (ms + mu) * g / kt];
    for (i, (&derived, expected)) in x.iter().zip(hand).enumerate() {
        close(derived, expected, &eq.states[i].name);
    }
    // The example starts at rest: its `initial` is this equilibrium.
    for (state, &value) in eq.states.iter().zip(&x) {
        close(state.initial, value, &format!("initial {}", state.name));
    }
    for v in residual(&mut eq, &x) {
        assert!(v.abs() < 1e-9, "{v}");
    }
}

#[test]
fn a_cubic_spring_rests_at_the_cube_root_of_the_weight() {
    let (m, k, g): (f64, f64, f64) = (2.0, 50.0, 9.81);
    let mut eq = derive(&hanging("Effort(\"k*q^3\")"));
    // Newton's method from q = 0, where the Jacobian is singular (3 k q² = 0).
    let x = rest(&mut eq).unwrap();
    close(x[0], 0.0, "p");
    close(x[1], -(m * g / k).cbrt(), "q = −∛(m g / k)");
    // From further away, on the other side.
    let x = eq.equilibrium(&HashMap::new(), 0.0, &[3.0, 40.0]).unwrap();
    close(x[1], -(m * g / k).cbrt(), "q from q = 40");
}

#[test]
fn a_spring_that_never_balances_the_weight_is_no_equilibrium_found() {
    // k·e^q > 0 can never balance the weight pulling down.
    let mut eq = derive(&hanging("Effort(\"k*exp(q)\")"));
    let err = rest(&mut eq).unwrap_err();
    let Error::EquilibriumNotFound {
        states, residual, ..
    } = &err
    else {
        panic!("{err}");
    };
    assert_eq!(states, &["p_mass"]);
    assert!((residual - 2.0 * 9.81).abs() < 1e-6, "{err}");
    let message = err.to_string();
    assert!(
        message.starts_with("no equilibrium found: Newton's method stopped after")
            && message.ends_with("with d/dt p_mass still 19.62 away from zero"),
        "{message}"
    );
}

#[test]
fn inputs_are_held_at_their_value_at_t0() {
    // A mass on a spring pushed by F: at rest k q = F.
    let text = hanging("Stiffness(\"k\")")
        .replace("-m*g", "F")
        .replace("elements:", r#"inputs: { "F": "2 + sin(t)" }, elements:"#);
    let mut eq = derive(&text);
    let k = 50.0;
    let x = rest(&mut eq).unwrap();
    close(x[1], 2.0 / k, "q at t = 0");
    let x = eq.equilibrium(&HashMap::new(), 1.0, &[0.0, 0.0]).unwrap();
    close(x[1], (2.0 + 1f64.sin()) / k, "q at t = 1");
    // An input given another value wins.
    let three = eq.arena.num(3.0);
    let overrides = HashMap::from([("F".to_string(), three)]);
    let x = eq.equilibrium(&overrides, 0.0, &[0.0, 0.0]).unwrap();
    close(x[1], 3.0 / k, "q with F = 3");
    // Without any value there is nothing to hold.
    let text = text.replace("\"2 + sin(t)\"", "None");
    assert_eq!(
        rest(&mut derive(&text)).unwrap_err(),
        Error::InputWithoutValue { input: "F".into() }
    );
}

/// A mass with nothing but a constant force `F` on it.
fn free_mass(force: &str) -> String {
    format!(
        r#"Model(
    name: "free mass",
    parameters: {{ "m": 2.0 }},
    elements: [
        (name: "push", kind: Se(effort: "{force}")),
        (name: "v", kind: One),
        (name: "mass", kind: I(Inertance("m"))),
    ],
    bonds: [(from: "push", to: "v"), (from: "v", to: "mass")],
)"#
    )
}

#[test]
fn a_constant_force_on_a_free_mass_has_no_equilibrium() {
    let err = rest(&mut derive(&free_mass("9.81"))).unwrap_err();
    assert_eq!(
        err,
        Error::NoEquilibrium {
            states: vec!["p_mass".into()],
            residual: 9.81,
        }
    );
    assert_eq!(
        err.to_string(),
        "no equilibrium: no state makes d/dt p_mass zero (A is singular and the constant \
         terms are outside its range; the least residual is 9.81)"
    );
}

#[test]
fn a_free_mass_with_no_force_has_no_unique_equilibrium() {
    let err = rest(&mut derive(&free_mass("0"))).unwrap_err();
    assert_eq!(
        err,
        Error::EquilibriumNotUnique {
            states: vec!["p_mass".into()]
        }
    );
    assert_eq!(
        err.to_string(),
        "the equilibrium is not unique: `p_mass` can change without leaving rest (a free \
         mode, such as a body that no spring holds or a sensor that only integrates)"
    );
}

#[test]
fn two_free_masses_on_a_spring_name_their_common_motion() {
    // The spring between them rests unstretched; the pair may drift at any common
    // velocity, which moves both momenta but not the spring.
    let text = r#"Model(
    name: "dumbbell",
    parameters: { "m1": 1.0, "m2": 3.0, "k": 10.0 },
    elements: [
        (name: "a", kind: I(Inertance("m1"))),
        (name: "b", kind: I(Inertance("m2"))),
        (name: "spring", kind: C(Stiffness("k"))),
        (name: "v_a", kind: One),
        (name: "v_b", kind: One),
        (name: "stretch", kind: Zero),
    ],
    bonds: [
        (from: "v_a", to: "a"),
        (from: "v_b", to: "b"),
        (from: "v_b", to: "stretch"),
        (from: "stretch", to: "v_a"),
        (from: "stretch", to: "spring"),
    ],
)"#;
    let err = rest(&mut derive(text)).unwrap_err();
    assert_eq!(
        err,
        Error::EquilibriumNotUnique {
            states: vec!["p_a".into(), "p_b".into()]
        }
    );
    // Pushed, the pair accelerates for ever: ṗ_a + ṗ_b = 2 whatever the state.
    // What cannot be zero are the momenta's derivatives, not the spring's.
    let pushed = text
        .replace(
            r#"(name: "a", kind"#,
            r#"(name: "push", kind: Se(effort: "2")), (name: "a", kind"#,
        )
        .replace(
            r#"(from: "v_a", to: "a"),"#,
            r#"(from: "push", to: "v_a"), (from: "v_a", to: "a"),"#,
        );
    match rest(&mut derive(&pushed)) {
        Err(Error::NoEquilibrium { states, residual }) => {
            assert_eq!(states, ["p_a", "p_b"]);
            close(residual, 1.0, "half the push on each");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_mass_matrix_rests_where_its_right_hand_side_is_zero() {
    // Five masses on springs under gravity whose velocities add up to drive a
    // sixth, in derivative causality: E(x)·ẋ = f keeps a mass matrix. At rest the
    // sixth does not accelerate, so it pushes on none, and each spring carries
    // its own mass: q_i = −m_i g / k.
    let (masses, k, g) = ([1.0, 1.5, 2.0, 2.5, 3.0], 10.0, 9.81);
    let mut model = BondGraph::new("differential under gravity");
    model.parameter("k", k).unwrap();
    model.parameter("g", g).unwrap();
    model.parameter("M", 4.0).unwrap();
    model.add("sum", ElementKind::Zero).unwrap();
    model.add("carrier", ElementKind::One).unwrap();
    model.bond("sum", "carrier").unwrap();
    for (i, m) in masses.iter().enumerate() {
        let mass = format!("mass{i}");
        model.parameter(&mass, *m).unwrap();
        model.add(&format!("v{i}"), ElementKind::One).unwrap();
        model
            .add(&format!("m{i}"), ElementKind::inertance(&mass))
            .unwrap();
        model
            .add(&format!("s{i}"), ElementKind::stiffness("k"))
            .unwrap();
        model
            .add(&format!("w{i}"), ElementKind::se(format!("-{mass}*g")))
            .unwrap();
        model.bond(&format!("w{i}"), &format!("v{i}")).unwrap();
        model.bond(&format!("v{i}"), &format!("m{i}")).unwrap();
        model.bond(&format!("v{i}"), &format!("s{i}")).unwrap();
        model.bond(&format!("v{i}"), "sum").unwrap();
    }
    model.add("body", ElementKind::inertance("M")).unwrap();
    model.bond("carrier", "body").unwrap();
    let mut eq = Equations::derive(&model).unwrap();
    assert!(eq.mass.is_some(), "the 5×5 coupling stays implicit");
    let x = rest(&mut eq).unwrap();
    for (i, m) in masses.iter().enumerate() {
        close(x[2 * i], 0.0, &format!("p_m{i}"));
        close(x[2 * i + 1], -m * g / k, &format!("q_s{i}"));
    }
}

#[test]
fn an_implicit_damper_law_is_solved_with_the_states() {
    // A mass on a spring and a damper in series (they share a force: a
    // 0-junction), under gravity. The damper's law gives the force from the
    // velocity, but the spring sets the force: its velocity z is an implicit
    // unknown, b z + c z³ = k q. At rest the spring holds the weight, k q = −m g,
    // and the mass sinks at the damper's velocity, p = m z: the root of
    // c z³ + b z + m g = 0 (Cardano: one real root, b and c being positive).
    let (m, k, b, c, g): (f64, f64, f64, f64, f64) = (2.0, 50.0, 3.0, 0.5, 9.81);
    let text = r#"Model(
    name: "sinking mass",
    parameters: { "m": 2.0, "k": 50.0, "b": 3.0, "c": 0.5, "g": 9.81 },
    elements: [
        (name: "gravity", kind: Se(effort: "-m*g")),
        (name: "v", kind: One),
        (name: "mass", kind: I(Inertance("m"))),
        (name: "series", kind: Zero),
        (name: "spring", kind: C(Stiffness("k"))),
        (name: "damper", kind: R(Effort("b*f + c*f^3"))),
    ],
    bonds: [
        (from: "gravity", to: "v"),
        (from: "v", to: "mass"),
        (from: "v", to: "series"),
        (from: "series", to: "spring"),
        (from: "series", to: "damper"),
    ],
)"#;
    let mut eq = derive(text);
    assert!(
        !eq.algebraic.is_empty(),
        "the damper's velocity is implicit"
    );
    let x = rest(&mut eq).unwrap();
    let (p, q) = (b / c, m * g / c);
    let root = (q * q / 4.0 + p * p * p / 27.0).sqrt();
    let z = (-q / 2.0 + root).cbrt() + (-q / 2.0 - root).cbrt();
    close(x[0], m * z, "p = m z");
    close(x[1], -m * g / k, "q = −m g / k");
}

#[test]
fn a_guess_of_the_wrong_length_is_an_error() {
    let mut eq = derive(&hanging("Stiffness(\"k\")"));
    assert_eq!(
        eq.equilibrium(&HashMap::new(), 0.0, &[0.0]).unwrap_err(),
        Error::WrongLength {
            what: "states".into(),
            expected: 2,
            found: 1
        }
    );
}

#[test]
fn a_long_list_of_states_is_cut_short_in_the_message() {
    // Eight free masses, each pushed: none can rest.
    let mut model = BondGraph::new("pushed masses");
    for i in 0..8 {
        let (v, m, f) = (format!("v{i}"), format!("m{i}"), format!("f{i}"));
        model.add(&v, ElementKind::One).unwrap();
        model.add(&m, ElementKind::inertance("1")).unwrap();
        model.add(&f, ElementKind::se("1")).unwrap();
        model.bond(&f, &v).unwrap();
        model.bond(&v, &m).unwrap();
    }
    let err = rest(&mut Equations::derive(&model).unwrap()).unwrap_err();
    let Error::NoEquilibrium { states, .. } = &err else {
        panic!("{err}");
    };
    assert_eq!(states.len(), 8, "the error keeps them all");
    assert!(
        err.to_string().starts_with(
            "no equilibrium: no state makes d/dt p_m0, d/dt p_m1, d/dt p_m2, d/dt p_m3, \
             d/dt p_m4, d/dt p_m5 and 2 more zero"
        ),
        "{err}"
    );
}

#[test]
fn a_model_too_large_for_dense_matrices_is_refused() {
    // 2 001 free masses: one state too many.
    let mut model = BondGraph::new("crowd");
    for i in 0..2001 {
        let (v, m, f) = (format!("v{i}"), format!("m{i}"), format!("f{i}"));
        model.add(&v, ElementKind::One).unwrap();
        model.add(&m, ElementKind::inertance("1")).unwrap();
        model.add(&f, ElementKind::se("0")).unwrap();
        model.bond(&f, &v).unwrap();
        model.bond(&v, &m).unwrap();
    }
    let err = rest(&mut Equations::derive(&model).unwrap()).unwrap_err();
    assert_eq!(
        err.to_string(),
        "the equilibrium is solved with dense matrices, for up to 2000 states; this model \
         has 2001"
    );
}
