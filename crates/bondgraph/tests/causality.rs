//! Causality assignment: strokes, conflicts, derivative causality, loops, and the
//! structural errors that come before it.

use bondgraph::Error;
use bondgraph::causality::{Causality, ConflictKind};
use bondgraph::equations::Equations;
use bondgraph::model::{BondGraph, ElementKind, End};

fn graph(elements: &[(&str, ElementKind)], bonds: &[(&str, &str)]) -> BondGraph {
    let mut g = BondGraph::new("test");
    for name in ["R", "C", "L", "m", "k"] {
        g.parameter(name, 1.0).unwrap();
    }
    g.input("V", Some("1")).unwrap();
    for (n, k) in elements {
        g.add(n, k.clone()).unwrap();
    }
    for (a, b) in bonds {
        g.bond(a, b).unwrap();
    }
    g
}

fn names<'a>(g: &'a BondGraph, ids: &[bondgraph::model::ElementId]) -> Vec<&'a str> {
    ids.iter().map(|&i| g.element(i).name.as_str()).collect()
}

#[test]
fn series_rlc_strokes() {
    let g = graph(
        &[
            ("src", ElementKind::se("V")),
            ("j", ElementKind::One),
            ("r", ElementKind::resistance("R")),
            ("l", ElementKind::inertance("L")),
            ("c", ElementKind::compliance("C")),
        ],
        &[("src", "j"), ("j", "r"), ("j", "l"), ("j", "c")],
    );
    let c = Causality::assign(&g);
    assert!(c.is_well_posed());
    let setters: Vec<End> = g.bonds().map(|(b, _)| c.effort_by(b)).collect();
    // Source sets its effort; the inductor sets the common flow so the junction
    // gives it its effort; the resistor and capacitor receive the flow and set
    // their efforts.
    assert_eq!(setters, [End::From, End::To, End::From, End::To]);
    assert!(c.derivative.is_empty() && c.algebraic_loops.is_empty());
}

#[test]
fn two_effort_sources_on_a_zero_junction_conflict() {
    let g = graph(
        &[
            ("a", ElementKind::se("V")),
            ("b", ElementKind::se("V")),
            ("n", ElementKind::Zero),
            ("c", ElementKind::compliance("C")),
        ],
        &[("a", "n"), ("b", "n"), ("n", "c")],
    );
    let c = Causality::assign(&g);
    assert_eq!(c.conflicts.len(), 1);
    assert_eq!(c.conflicts[0].kind, ConflictKind::TwoEfforts);
    assert_eq!(g.element(c.conflicts[0].at).name, "n");
    let involved = names(&g, &c.conflicts[0].involved);
    assert!(
        involved.contains(&"a") && involved.contains(&"b"),
        "{involved:?}"
    );
    let err = Equations::derive(&g).unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, Error::CausalConflict { .. }));
    assert!(
        text.contains("`n`") && text.contains("`a`") && text.contains("`b`"),
        "{text}"
    );
}

#[test]
fn two_flow_sources_on_a_one_junction_conflict() {
    let g = graph(
        &[
            ("a", ElementKind::sf("V")),
            ("b", ElementKind::sf("V")),
            ("j", ElementKind::One),
            ("r", ElementKind::resistance("R")),
        ],
        &[("a", "j"), ("b", "j"), ("j", "r")],
    );
    let c = Causality::assign(&g);
    assert_eq!(c.conflicts.len(), 1);
    assert_eq!(c.conflicts[0].kind, ConflictKind::TwoFlows);
    let involved = names(&g, &c.conflicts[0].involved);
    assert!(
        involved.contains(&"a") && involved.contains(&"b"),
        "{involved:?}"
    );
}

#[test]
fn conflict_through_a_transformer_names_the_far_source() {
    let g = graph(
        &[
            ("far", ElementKind::se("V")),
            ("lever", ElementKind::tf("k")),
            ("n", ElementKind::Zero),
            ("near", ElementKind::se("V")),
            ("c", ElementKind::compliance("C")),
        ],
        &[("far", "lever"), ("lever", "n"), ("near", "n"), ("n", "c")],
    );
    let c = Causality::assign(&g);
    assert_eq!(c.conflicts.len(), 1);
    let involved = names(&g, &c.conflicts[0].involved);
    assert!(
        involved.contains(&"far") && involved.contains(&"near"),
        "{involved:?}"
    );
}

#[test]
fn storage_forced_by_a_source_is_in_derivative_causality() {
    let g = graph(
        &[
            ("src", ElementKind::se("V")),
            ("c", ElementKind::compliance("C")),
        ],
        &[("src", "c")],
    );
    let c = Causality::assign(&g);
    assert!(c.is_well_posed());
    assert_eq!(names(&g, &c.derivative), ["c"]);
    // f = C·dV/dt with V = 1: zero flow, no state.
    let eq = Equations::derive(&g).unwrap();
    assert!(eq.states.is_empty());
}

#[test]
fn derivative_causality_needs_an_input_expression() {
    let mut g = BondGraph::new("needs u̇");
    g.parameter("m", 1.0).unwrap();
    g.input("v", None).unwrap();
    g.add("src", ElementKind::sf("v")).unwrap();
    g.add("mass", ElementKind::inertance("m")).unwrap();
    g.bond("src", "mass").unwrap();
    let err = Equations::derive(&g).unwrap_err();
    assert!(
        matches!(&err, Error::NoInputDerivative { input, element } if input == "v" && element == "mass"),
        "{err}"
    );
}

#[test]
fn user_fixed_causality_is_respected() {
    let mut g = graph(
        &[
            ("n", ElementKind::Zero),
            ("c", ElementKind::compliance("C")),
            ("r", ElementKind::resistance("R")),
            ("src", ElementKind::sf("V")),
        ],
        &[("src", "n"), ("n", "c"), ("n", "r")],
    );
    // Let the resistor set the junction's effort: the capacitor is then forced.
    let r_bond = g
        .bonds()
        .find(|(b, _)| g.element(g.bond_end(*b, End::To)).name == "r")
        .unwrap()
        .0;
    g.fix_causality(r_bond, End::To).unwrap();
    let c = Causality::assign(&g);
    assert_eq!(c.effort_by(r_bond), End::To);
    assert_eq!(names(&g, &c.derivative), ["c"]);
}

#[test]
fn fixed_causality_against_a_source_is_a_conflict() {
    let mut g = graph(
        &[
            ("src", ElementKind::se("V")),
            ("r", ElementKind::resistance("R")),
        ],
        &[("src", "r")],
    );
    let b = g.bonds().next().unwrap().0;
    g.fix_causality(b, End::To).unwrap();
    let c = Causality::assign(&g);
    assert_eq!(c.conflicts.len(), 1);
    assert_eq!(c.conflicts[0].kind, ConflictKind::Forced);
    // The source, and the element holding the user's fixed end.
    assert_eq!(names(&g, &c.conflicts[0].involved), ["src", "r"]);
}

#[test]
fn structural_errors() {
    let mut g = BondGraph::new("bad");
    g.add("j", ElementKind::One).unwrap();
    g.add("c", ElementKind::compliance("1")).unwrap();
    assert!(matches!(
        g.add("j", ElementKind::Zero),
        Err(Error::DuplicateName {
            what: "element",
            ..
        })
    ));
    assert!(matches!(
        g.add("2x", ElementKind::Zero),
        Err(Error::InvalidName { .. })
    ));
    assert!(matches!(
        g.add("t", ElementKind::Zero),
        Err(Error::ReservedName { .. })
    ));
    assert!(
        matches!(g.bond("j", "nowhere"), Err(Error::UnknownElement { name }) if name == "nowhere")
    );
    assert!(matches!(g.bond("j", "j"), Err(Error::SelfBond { .. })));
    assert!(matches!(
        g.parameter("k", f64::NAN),
        Err(Error::NonFinite { .. })
    ));
    g.bond("j", "c").unwrap();
    // A junction with one bond.
    assert!(
        matches!(g.validate(), Err(Error::PortCount { element, found: 1, .. }) if element == "j")
    );
    let mut g = BondGraph::new("backwards");
    g.add("c", ElementKind::compliance("1")).unwrap();
    g.add("s", ElementKind::se("1")).unwrap();
    g.bond("c", "s").unwrap();
    assert!(matches!(g.validate(), Err(Error::BondDirection { .. })));
}

#[test]
fn resistors_between_junctions_form_a_loop() {
    let g = graph(
        &[
            ("src", ElementKind::se("V")),
            ("a", ElementKind::One),
            ("r1", ElementKind::resistance("R")),
            ("n", ElementKind::Zero),
            ("r2", ElementKind::resistance("R")),
            ("b", ElementKind::One),
            ("r3", ElementKind::resistance("R")),
            ("out", ElementKind::Zero),
            ("c", ElementKind::compliance("C")),
        ],
        &[
            ("src", "a"),
            ("a", "r1"),
            ("a", "n"),
            ("n", "r2"),
            ("n", "b"),
            ("b", "r3"),
            ("b", "out"),
            ("out", "c"),
        ],
    );
    let c = Causality::assign(&g);
    assert_eq!(c.algebraic_loops.len(), 1);
    let elements = names(&g, &c.algebraic_loops[0].elements);
    for e in ["r1", "r2", "r3", "n", "a", "b"] {
        assert!(elements.contains(&e), "{e} not in {elements:?}");
    }
    assert!(!elements.contains(&"c") && !elements.contains(&"src"));
}
