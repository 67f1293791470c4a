//! State-space matrices of linear and affine models against matrices derived by
//! hand, and the models that are neither.

mod common;

use bondgraph::Error;
use bondgraph::equations::{Equations, Form};
use bondgraph::model::BondGraph;
use common::close;
use nalgebra::DMatrix;

fn derive(text: &str) -> Equations {
    Equations::derive(&BondGraph::from_ron(text).unwrap()).unwrap()
}

fn example(name: &str) -> Equations {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/models")
        .join(name);
    derive(&std::fs::read_to_string(path).unwrap())
}

fn same_matrix(derived: &DMatrix<f64>, hand: &DMatrix<f64>, what: &str) {
    assert_eq!(derived.shape(), hand.shape(), "{what}");
    for (i, j) in (0..hand.nrows()).flat_map(|i| (0..hand.ncols()).map(move |j| (i, j))) {
        close(derived[(i, j)], hand[(i, j)], &format!("{what}[{i}, {j}]"));
    }
}

/// A mass hanging on a spring: gravity is a constant effort on the mass's
/// velocity, and an effort sensor reads the weight through a 0-junction.
const HANGING: &str = r#"Model(
    name: "hanging mass",
    parameters: { "m": 2.0, "k": 50.0, "g": 9.81 },
    elements: [
        (name: "gravity", kind: Se(effort: "-m*g")),
        (name: "weight", kind: Zero),
        (name: "scale", kind: EffortSensor),
        (name: "v", kind: One),
        (name: "mass", kind: I(Inertance("m"))),
        (name: "spring", kind: C(Stiffness("k"))),
    ],
    bonds: [
        (from: "gravity", to: "weight"),
        (from: "weight", to: "scale"),
        (from: "weight", to: "v"),
        (from: "v", to: "mass"),
        (from: "v", to: "spring"),
    ],
)"#;

#[test]
fn quarter_car_matrices_are_the_hand_derived_ones() {
    let mut eq = example("quarter-car-flat.ron");
    let names: Vec<&str> = eq.states.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["p_body", "p_wheel", "q_spring", "q_tyre"]);
    let (ms, mu, ks, bs, kt, g) = (250.0, 35.0, 16000.0, 1000.0, 160000.0, 9.81);
    // By hand, with the suspension's relative velocity v_wheel − v_body (both
    // springs count compression):
    //   ṗ_body  = −m_s g + k_s q_spring + b_s (p_wheel/m_u − p_body/m_s)
    //   ṗ_wheel = −m_u g − k_s q_spring − b_s (p_wheel/m_u − p_body/m_s) + k_t q_tyre
    //   q̇_spring = p_wheel/m_u − p_body/m_s
    //   q̇_tyre   = v_road − p_wheel/m_u
    // and the sensor reads the tyre's force k_t q_tyre.
    #[rustfmt::skip]
    let a = DMatrix::from_row_slice(4, 4, &[
        -bs / ms,  bs / mu,  ks, 0.0,
         bs / ms, -bs / mu, -ks, kt,
        -1.0 / ms, 1.0 / mu, 0.0, 0.0,
         0.0,     -1.0 / mu, 0.0, 0.0,
    ]);
    let b = DMatrix::from_row_slice(4, 1, &[0.0, 0.0, 0.0, 1.0]);
    let c = DMatrix::from_row_slice(1, 4, &[0.0, 0.0, 0.0, kt]);
    let d = DMatrix::from_row_slice(1, 1, &[0.0]);
    let e = [-ms * g, -mu * g, 0.0, 0.0];
    let model = eq
        .affine_model()
        .unwrap()
        .expect("the quarter car is affine");
    same_matrix(&model.a, &a, "A");
    same_matrix(&model.b, &b, "B");
    same_matrix(&model.c, &c, "C");
    same_matrix(&model.d, &d, "D");
    for (i, (&derived, hand)) in model.e.iter().zip(e).enumerate() {
        close(derived, hand, &format!("e[{i}]"));
    }
    assert_eq!(model.e_y.as_slice(), [0.0]);
    assert!(!model.is_linear());
    assert!(
        eq.linear_model().unwrap().is_none(),
        "gravity makes it affine, not linear"
    );
    assert_eq!(eq.form().unwrap(), Form::Affine);
}

#[test]
fn a_linear_model_has_zero_constant_terms() {
    let mut eq = example("lever.ron");
    let model = eq.affine_model().unwrap().unwrap();
    assert!(model.is_linear());
    assert_eq!(model.e.as_slice(), [0.0, 0.0]);
    assert_eq!(eq.linear_model().unwrap(), Some(model));
    assert_eq!(eq.form().unwrap(), Form::Linear);
    assert_eq!(example("pendulum.ron").form().unwrap(), Form::Neither);
}

#[test]
fn an_output_offset_is_the_sensor_reading_at_the_origin() {
    let (m, k, g) = (2.0, 50.0, 9.81);
    let mut eq = derive(HANGING);
    let model = eq.affine_model().unwrap().unwrap();
    // ṗ = −m g − k q, q̇ = p/m; the scale reads −m g whatever the state.
    same_matrix(
        &model.a,
        &DMatrix::from_row_slice(2, 2, &[0.0, -k, 1.0 / m, 0.0]),
        "A",
    );
    close(model.e[0], -m * g, "e[p_mass]");
    close(model.e[1], 0.0, "e[q_spring]");
    assert_eq!(model.c.as_slice(), [0.0, 0.0]);
    close(model.e_y[0], -m * g, "e_y[scale]");
}

#[test]
fn time_in_a_source_is_not_affine_but_time_in_an_input_is() {
    let direct = HANGING.replace("-m*g", "-m*g*sin(t)");
    assert!(derive(&direct).affine_model().unwrap().is_none());
    assert_eq!(derive(&direct).form().unwrap(), Form::Neither);
    let through_input = HANGING
        .replace("-m*g", "F")
        .replace("elements:", r#"inputs: { "F": "-m*g*sin(t)" }, elements:"#);
    let mut eq = derive(&through_input);
    let model = eq.affine_model().unwrap().unwrap();
    assert!(model.is_linear(), "the whole force is the input");
    assert_eq!(model.b.as_slice(), [1.0, 0.0]);
}

#[test]
fn a_jump_in_a_state_is_not_linear() {
    // Coulomb friction: its derivative is zero wherever it is defined, so the
    // Jacobian alone would call the model linear and leave the friction out of A.
    let friction = r#"Model(
    name: "sliding block",
    parameters: { "m": 1.0, "k": 10.0, "F_c": 2.0 },
    elements: [
        (name: "v", kind: One),
        (name: "block", kind: I(Inertance("m"))),
        (name: "spring", kind: C(Stiffness("k"))),
        (name: "friction", kind: R(Effort("F_c*sign(f)"))),
    ],
    bonds: [(from: "v", to: "block"), (from: "v", to: "spring"), (from: "v", to: "friction")],
)"#;
    let mut eq = derive(friction);
    assert!(eq.affine_model().unwrap().is_none());
    // Away from the jump it still linearises.
    let lin = eq.linearize(&[1.0, 0.0], &[], 0.0).unwrap();
    close(lin.a[(0, 1)], -10.0, "∂ṗ/∂q");
    close(lin.e[0], -2.0, "the friction force, constant on this side");
}

#[test]
fn linearisation_constant_terms_make_the_tangent() {
    // The pendulum at angle θ0 at rest: f_p = −m g l sin θ, so the tangent is
    // −m g l (sin θ0 + cos θ0 (θ − θ0)): e_p = −m g l (sin θ0 − θ0 cos θ0).
    let (m, g, l) = (1.0, 9.81, 0.5);
    let th = 0.3;
    let mut eq = example("pendulum.ron");
    let names: Vec<&str> = eq.states.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["p_inertia", "q_gravity"]);
    let lin = eq.linearize(&[0.0, th], &[], 0.0).unwrap();
    close(lin.a[(0, 1)], -m * g * l * th.cos(), "∂ṗ/∂θ");
    close(
        lin.e[0],
        -m * g * l * (th.sin() - th * th.cos()),
        "e_p at θ0",
    );
    close(lin.e[1], 0.0, "e_θ");
}

#[test]
fn an_overflowing_entry_is_an_error_naming_it() {
    // b/m with m = 1e-308 is 3e308: past the largest double.
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples/models/mass-spring-damper.ron"),
    )
    .unwrap()
    .replace("\"m\": 2.0", "\"m\": 1e-308");
    let mut eq = derive(&text);
    let err = eq.affine_model().unwrap_err();
    assert_eq!(
        err,
        Error::NonFiniteEntry {
            matrix: "A",
            row: "p_mass".into(),
            column: Some("p_mass".into()),
            value: f64::NEG_INFINITY,
        }
    );
    assert_eq!(
        err.to_string(),
        "A[p_mass, p_mass] is -inf, not a finite number: the parameter values in the \
         equation of `p_mass` overflow"
    );
    assert_eq!(eq.linear_model().unwrap_err(), err);
    assert_eq!(eq.form().unwrap_err(), err);
    assert!(matches!(
        eq.linearize(&[0.0; 3], &[0.0], 0.0),
        Err(Error::NonFiniteEntry { .. })
    ));
}

#[test]
fn a_constant_that_does_not_fold_is_still_checked() {
    // m·m underflows to 0, and 1/0 does not fold into a number: the entry is
    // the expression 1/0, a constant all the same, and infinite.
    let text = HANGING
        .replace("Inertance(\"m\")", "Inertance(\"m*m\")")
        .replace("\"m\": 2.0", "\"m\": 1e-200");
    let err = derive(&text).affine_model().unwrap_err();
    assert!(
        matches!(&err, Error::NonFiniteEntry { matrix: "A", row, column: Some(column), .. }
            if row == "q_spring" && column == "p_mass"),
        "{err}"
    );
}
