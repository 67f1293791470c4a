//! RON model files: the examples load and derive, errors carry line and column,
//! and a model survives being written and read back; the documented examples
//! derive as the documentation says.

mod common;

use bondgraph::Error;
use bondgraph::equations::Equations;
use bondgraph::model::BondGraph;

fn examples() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/models")
}

#[test]
fn every_example_model_derives() {
    let mut count = 0;
    for entry in std::fs::read_dir(examples()).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let model =
            BondGraph::from_ron(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let eq = Equations::derive(&model).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(!eq.states.is_empty(), "{}", path.display());
        count += 1;
    }
    assert!(count >= 5);
}

const GOOD: &str = r#"Model(
    name: "msd",
    parameters: { "m": 2.0, "k": 50.0 },
    inputs: { "F": "sin(t)" },
    elements: [
        (name: "force", kind: Se(effort: "F")),
        (name: "v", kind: One),
        (name: "mass", kind: I(Inertance("m"))),
        (name: "spring", kind: C(Stiffness("k"))),
    ],
    bonds: [
        (from: "force", to: "v"),
        (from: "v", to: "mass"),
        (from: "v", to: "spring"),
    ],
    initial: { "q_spring": 0.5 },
)"#;

#[test]
fn malformed_ron_gives_line_and_column() {
    let bad = GOOD.replace("(name: \"v\", kind: One),", "(name: \"v\" kind: One),");
    match BondGraph::from_ron(&bad) {
        Err(Error::Ron { line, column, .. }) => {
            // `        (name: "v" kind: One),`: the reader stops at `kind`.
            assert_eq!((line, column), (7, 20));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn unknown_element_kind_is_a_ron_error() {
    let bad = GOOD.replace("kind: One", "kind: Three");
    assert!(matches!(
        BondGraph::from_ron(&bad),
        Err(Error::Ron { line: 7, .. })
    ));
}

#[test]
fn a_key_given_twice_is_reported() {
    let bad = GOOD.replace("\"k\": 50.0", "\"m\": 50.0");
    match BondGraph::from_ron(&bad) {
        Err(Error::Ron {
            line: 3, message, ..
        }) => assert!(message.contains("twice"), "{message}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn unknown_name_in_an_expression_points_into_the_string() {
    let bad = GOOD.replace("Stiffness(\"k\")", "Stiffness(\"2*kk\")");
    let model = BondGraph::from_ron(&bad).unwrap();
    let err = bondgraph::model::file::locate(&bad, Equations::derive(&model).unwrap_err());
    match err {
        Error::At {
            line,
            column,
            error,
        } => {
            assert_eq!(line, 9);
            let line_text = bad.lines().nth(8).unwrap();
            assert_eq!(&line_text[column - 1..column + 1], "kk", "{line_text}");
            assert!(error.to_string().contains("kk"));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn unknown_bond_end_points_at_the_name() {
    let bad = GOOD.replace(
        "(from: \"v\", to: \"spring\")",
        "(from: \"v\", to: \"sprung\")",
    );
    match BondGraph::from_ron(&bad) {
        Err(Error::At {
            line: 14, error, ..
        }) => assert!(matches!(*error, Error::UnknownElement { .. })),
        other => panic!("{other:?}"),
    }
}

#[test]
fn written_and_read_back_gives_the_same_model() {
    let model = BondGraph::from_ron(GOOD).unwrap();
    let text = model.to_ron();
    let again = BondGraph::from_ron(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(again.to_ron(), text);
    let a = Equations::derive(&model).unwrap();
    let b = Equations::derive(&again).unwrap();
    assert_eq!(a.to_text(), b.to_text());
    assert_eq!(
        b.state("q_spring").unwrap().initial.to_bits(),
        0.5f64.to_bits()
    );
}

/// The RON example of `docs/model-format.md` whose model is named `name`.
fn documented(name: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/model-format.md");
    let doc = std::fs::read_to_string(path).unwrap();
    doc.split("```ron\n")
        .skip(1)
        .filter_map(|block| block.split("```").next())
        .find(|block| block.contains(&format!("name: \"{name}\"")))
        .unwrap_or_else(|| panic!("no example `{name}`"))
        .to_string()
}

#[test]
fn the_documented_link_between_two_masses_derives_as_by_hand() {
    let text = documented("two masses");
    let eq = Equations::derive(&BondGraph::from_ron(&text).unwrap()).unwrap();
    let names: Vec<&str> = eq.states.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["p_a", "p_b", "q_spring"]);
    let (ma, mb, k, b) = (1.0, 2.0, 40.0, 3.0);
    let mut rng = common::Rng::new(11);
    for _ in 0..20 {
        let (pa, pb, q, f) = (
            rng.uniform(-2.0, 2.0),
            rng.uniform(-2.0, 2.0),
            rng.uniform(-0.1, 0.1),
            rng.uniform(-5.0, 5.0),
        );
        let at = common::Point {
            states: &[("p_a", pa), ("p_b", pb), ("q_spring", q)],
            inputs: &[("F", f)],
            t: 0.0,
        };
        // The link's relative velocity, positive while a closes in on b.
        let closing = pa / ma - pb / mb;
        let link = k * q + b * closing;
        common::close(common::rhs(&eq, "p_a", &at), f - link, "ṗ_a");
        common::close(common::rhs(&eq, "p_b", &at), link, "ṗ_b");
        common::close(common::rhs(&eq, "q_spring", &at), closing, "q̇");
    }
    // Pushed by F = 1, the pair accelerates for ever: ṗ_a + ṗ_b = F whatever the
    // state, and the least-squares residual is F/2 on each momentum, none on
    // the spring.
    let mut eq = eq;
    let guess = eq.initial_state();
    match eq.equilibrium(&std::collections::HashMap::new(), 0.0, &guess) {
        Err(Error::NoEquilibrium { states, residual }) => {
            assert_eq!(states, ["p_a", "p_b"]);
            common::close(residual, 0.5, "F/2");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_documented_hanging_mass_rests_where_the_text_says() {
    let text = documented("hanging mass");
    let mut eq = Equations::derive(&BondGraph::from_ron(&text).unwrap()).unwrap();
    let x = eq
        .equilibrium(&std::collections::HashMap::new(), 0.0, &[0.0, 0.0])
        .unwrap();
    assert_eq!(x, [0.0, -0.0981]);
}
