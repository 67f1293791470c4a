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

/// A model whose names are written in more than one place: the model is named
/// after an element, parameters after the elements they belong to.
const ALIKE: &str = r#"Model(
    name: "spring",
    parameters: { "spring": 50.0, "mass": 2.0 },
    inputs: { "F": "sin(t)" },
    elements: [
        (name: "force", kind: Se(effort: "F")),
        (name: "v", kind: One),
        (name: "mass", kind: I(Inertance("mass"))),
        (name: "spring", kind: C(Stiffness("spring"))),
    ],
    bonds: [
        (from: "force", to: "v"),
        (from: "v", to: "mass"),
        (from: "v", to: "spring"),
    ],
    initial: { "q_spring": 0.5 },
)"#;

/// The line, column and error of `ALIKE` with `from` replaced by `to`, read
/// and derived; with the text from the column on, to check the caret.
fn located(from: &str, to: &str) -> (usize, usize, Error, String) {
    located_after(&[(from, to)])
}

/// As [`located`], after several replacements.
fn located_after(edits: &[(&str, &str)]) -> (usize, usize, Error, String) {
    let mut text = ALIKE.to_string();
    for (from, to) in edits {
        assert!(text.contains(from), "{from}");
        text = text.replace(from, to);
    }
    let error = match BondGraph::from_ron(&text) {
        Ok(model) => bondgraph::model::file::locate(&text, Equations::derive(&model).unwrap_err()),
        Err(e) => e,
    };
    match error {
        Error::At {
            line,
            column,
            error,
        } => {
            let rest: String = text
                .lines()
                .nth(line - 1)
                .unwrap()
                .chars()
                .skip(column - 1)
                .collect();
            (line, column, *error, rest)
        }
        other => panic!("not located: {other:?}"),
    }
}

#[test]
fn an_element_error_points_at_the_element_entry() {
    // The spring without a bond: not at the model's name nor at the parameter.
    let (line, column, error, rest) = located("        (from: \"v\", to: \"spring\"),\n", "");
    assert!(matches!(error, Error::PortCount { .. }), "{error}");
    assert_eq!((line, column), (9, 16));
    assert!(rest.starts_with("\"spring\", kind: C"), "{rest}");
    // A conflict is shown at the element where the demands met: two flows
    // imposed on the 1-junction `v`.
    let (line, column, error, _) = located_after(&[
        ("Se(effort: \"F\")", "Sf(flow: \"F\")"),
        ("I(Inertance(\"mass\"))", "Sf(flow: \"1\")"),
        ("(from: \"v\", to: \"mass\")", "(from: \"mass\", to: \"v\")"),
    ]);
    assert!(matches!(error, Error::CausalConflict { .. }), "{error}");
    assert_eq!((line, column), (7, 16));
}

#[test]
fn a_bond_error_points_at_the_bond_entry() {
    let (line, column, error, rest) = located(
        "(from: \"v\", to: \"spring\")",
        "(from: \"spring\", to: \"v\")",
    );
    assert!(matches!(error, Error::BondDirection { .. }), "{error}");
    assert_eq!((line, column), (14, 9));
    assert!(rest.starts_with("(from: \"spring\""), "{rest}");
    let (line, column, error, _) = located(
        "(from: \"v\", to: \"mass\")",
        "(from: \"mass\", to: \"mass\")",
    );
    assert!(matches!(error, Error::SelfBond { .. }), "{error}");
    assert_eq!((line, column), (13, 9));
    // An unknown end: at the name where the bond gives it.
    let (line, column, error, rest) = located(
        "(from: \"v\", to: \"mass\")",
        "(from: \"v\", to: \"spring2\")",
    );
    assert!(matches!(error, Error::UnknownElement { .. }), "{error}");
    assert_eq!((line, column), (13, 25));
    assert!(rest.starts_with("\"spring2\""), "{rest}");
    // A bond name given twice: at the second.
    let (line, column, error, _) = located(
        "(from: \"v\", to: \"spring\")",
        "(from: \"v\", to: \"spring\", name: \"b1\")",
    );
    assert!(
        matches!(error, Error::DuplicateName { what: "bond", .. }),
        "{error}"
    );
    assert_eq!((line, column), (14, 41));
}

#[test]
fn a_name_given_twice_points_at_the_second_definition() {
    // A parameter named like the spring's state: shown at the spring, which
    // brings the state in after the parameter.
    let (line, column, error, _) = located("\"mass\": 2.0", "\"mass\": 2.0, \"q_spring\": 1.0");
    assert!(
        matches!(error, Error::DuplicateName { what: "name", .. }),
        "{error}"
    );
    assert_eq!((line, column), (9, 16));
    let (line, column, error, _) = located(
        "(name: \"v\", kind: One),",
        "(name: \"v\", kind: One), (name: \"v\", kind: Zero),",
    );
    assert!(
        matches!(
            error,
            Error::DuplicateName {
                what: "element",
                ..
            }
        ),
        "{error}"
    );
    assert_eq!((line, column), (7, 40));
}

#[test]
fn a_parameter_error_points_at_its_key() {
    let (line, column, error, rest) = located("\"spring\": 50.0", "\"spring\": inf");
    assert!(matches!(error, Error::NonFinite { .. }), "{error}");
    assert_eq!((line, column), (3, 19));
    assert!(rest.starts_with("\"spring\": inf"), "{rest}");
    // `t` is time.
    let (line, column, error, _) = located("\"mass\": 2.0", "\"t\": 2.0");
    assert_eq!(error, Error::ReservedName { name: "t".into() });
    assert_eq!((line, column), (3, 35));
    assert_eq!(
        error.to_string(),
        "`t` is reserved for time: choose another name"
    );
}

#[test]
fn an_input_error_points_at_its_key_or_into_its_value() {
    let (line, column, error, _) = located(
        "{ \"F\": \"sin(t)\" }",
        "{ \"F\": \"sin(t)\", \"2F\": None }",
    );
    assert!(matches!(error, Error::InvalidName { .. }), "{error}");
    assert_eq!((line, column), (4, 30));
    let (line, column, error, rest) = located("\"sin(t)\"", "\"sin(w*t)\"");
    assert!(matches!(error, Error::InExpression { .. }), "{error}");
    assert_eq!((line, column), (4, 25));
    assert!(rest.starts_with("w*t"), "{rest}");
}

#[test]
fn an_initial_value_error_points_at_its_key() {
    let (line, column, error, rest) = located("\"q_spring\": 0.5", "\"q_sprung\": 0.5");
    assert!(
        matches!(error, Error::UnknownName { what: "state", .. }),
        "{error}"
    );
    assert_eq!((line, column), (16, 16));
    assert!(rest.starts_with("\"q_sprung\""), "{rest}");
}

#[test]
fn an_expression_error_points_into_its_law() {
    // The law's text is also a parameter's and the element's name: the caret
    // is on the unknown name inside the law of that element.
    let (line, column, error, rest) =
        located("Stiffness(\"spring\")", "Stiffness(\"spring + kk\")");
    assert!(matches!(error, Error::InExpression { .. }), "{error}");
    assert_eq!((line, column), (9, 54));
    assert!(rest.starts_with("kk\")"), "{rest}");
    // A syntax error: at the offending character.
    let (line, column, error, rest) = located("Inertance(\"mass\")", "Inertance(\"mass $\")");
    assert_eq!((line, column), (8, 48), "{error}");
    assert!(rest.starts_with("$"), "{rest}");
}

/// The RON error of `GOOD` with `from` replaced by `to`: line, column, message.
fn ron_error(from: &str, to: &str) -> (usize, usize, String) {
    assert!(GOOD.contains(from), "{from}");
    match BondGraph::from_ron(&GOOD.replace(from, to)) {
        Err(Error::Ron {
            line,
            column,
            message,
        }) => (line, column, message),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_number_in_place_of_a_law_says_how_the_laws_are_written() {
    let (line, column, message) = ron_error("I(Inertance(\"m\"))", "I(2.0)");
    assert_eq!((line, column), (8, 32));
    assert_eq!(
        message,
        "`I` takes a law: `I(Inertance(\"2.0\"))` or `I(Flow(\"…\"))`"
    );
    let (line, column, message) = ron_error("C(Stiffness(\"k\"))", "C(\"k\")");
    assert_eq!((line, column), (9, 34));
    assert_eq!(
        message,
        "`C` takes a law: `C(Compliance(\"k\"))`, `C(Stiffness(\"…\"))` or `C(Effort(\"…\"))`"
    );
    let text = GOOD.replace(
        "(name: \"v\", kind: One),",
        "(name: \"v\", kind: One),\n        (name: \"r\", kind: R(2.0)),",
    );
    match BondGraph::from_ron(&text) {
        Err(Error::Ron {
            line: 8,
            column: 29,
            message,
        }) => assert_eq!(
            message,
            "`R` takes a law: `R(Resistance(\"2.0\"))`, `R(Effort(\"…\"))`, `R(Flow(\"…\"))` \
             or `R(Both(effort: \"…\", flow: \"…\"))`"
        ),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_number_in_place_of_a_string_says_to_quote_it() {
    // At the number, not at the space before it.
    let (line, column, message) = ron_error("Se(effort: \"F\")", "Se(effort: 2.0)");
    assert_eq!((line, column), (6, 42));
    assert_eq!(message, "write the expression as a string: \"2.0\"");
    let (line, column, message) = ron_error("\"F\": \"sin(t)\"", "\"F\": 1");
    assert_eq!((line, column), (4, 20));
    assert_eq!(message, "write the expression as a string: \"1\"");
    let (line, column, message) = ron_error("name: \"msd\"", "name: 7");
    assert_eq!((line, column), (2, 11));
    assert_eq!(message, "write it as a string: \"7\"");
}

#[test]
fn an_element_kind_reads_as_a_file_writes_it() {
    use bondgraph::model::ElementKind;
    use bondgraph::model::{ILaw, Law};
    assert_eq!(ElementKind::from_ron("One").unwrap(), ElementKind::One);
    assert_eq!(
        ElementKind::from_ron(r#"Se(effort: "V")"#).unwrap(),
        ElementKind::se("V")
    );
    assert_eq!(
        ElementKind::from_ron(r#"I(Inertance("m"))"#).unwrap(),
        ElementKind::I(ILaw::Inertance(Law::Text("m".into())))
    );
    // The position is the one in the kind's own text: line 2, column 3.
    match ElementKind::from_ron("R(\n  Resistanc(\"b\"))") {
        Err(Error::Ron { line, column, .. }) => assert_eq!((line, column), (2, 3)),
        other => panic!("expected a RON error, got {other:?}"),
    }
}

#[test]
fn a_sensor_is_named_in_messages_as_the_file_writes_it() {
    let text = r#"(
    name: "sensed",
    elements: [
        (name: "v", kind: One),
        (name: "mass", kind: I(Inertance("1"))),
        (name: "force", kind: Se(effort: "1")),
        (name: "x", kind: DisplacementSensor),
    ],
    bonds: [
        (from: "force", to: "v"),
        (from: "v", to: "mass"),
    ],
)"#;
    let graph = BondGraph::from_ron(text).unwrap();
    let error = graph.validate().unwrap_err().to_string();
    // The message uses the kind's word in the file, not the diagram's `Dq`.
    assert!(
        error.contains("DisplacementSensor element `x` needs 1 bond(s), has 0"),
        "{error}"
    );
    assert!(!error.contains("Dq"), "{error}");
}

#[test]
fn a_place_in_a_string_value_is_found_in_the_text_through_its_escapes() {
    use bondgraph::model::file::offset_in_string;
    // `\u{78}` is six bytes of text for one of value, `\"` two for one; in a
    // raw string a backslash is itself.
    let text = r###"(a: "\u{78}+\"zz", b: r#"x\+zz"#, c: "xy")"###;
    let a = text.find('"').unwrap();
    assert_eq!(&text[offset_in_string(text, a, 2).unwrap()..][..2], "\\\"");
    assert_eq!(&text[offset_in_string(text, a, 3).unwrap()..][..2], "zz");
    let b = text.find("r#").unwrap();
    assert_eq!(&text[offset_in_string(text, b, 3).unwrap()..][..2], "zz");
    let c = text.rfind("\"xy").unwrap();
    assert_eq!(offset_in_string(text, c, 1), Some(c + 2));
    // No string there.
    assert_eq!(offset_in_string(text, 0, 0), None);
}
