//! Laws built as expressions in the model's arena derive exactly as the same
//! laws written as text, are checked like text, and are written to files as
//! text.

use bondgraph::Error;
use bondgraph::model::{CLaw, Law, RLaw};
use bondgraph::prelude::*;

/// A mass on a hardening spring with a cubic damper, driven by an input: the
/// laws as text, or composed in the arena.
fn oscillator(composed: bool) -> BondGraph {
    let mut g = BondGraph::new("oscillator");
    g.parameter("m", 2.0).unwrap();
    g.parameter("k", 5.0).unwrap();
    g.parameter("c", 0.5).unwrap();
    g.input("F", Some("sin(t)")).unwrap();
    g.add("v", ElementKind::One).unwrap();
    g.add("mass", ElementKind::inertance("m")).unwrap();
    g.add("x", ElementKind::DisplacementSensor).unwrap();
    let (spring, damper, force) = if composed {
        let (k, c, u) = (
            g.symbol("k").unwrap(),
            g.symbol("c").unwrap(),
            g.symbol("F").unwrap(),
        );
        let (q, f) = (g.local("q").unwrap(), g.local("f").unwrap());
        let x = g.symbol("x").unwrap();
        let a = g.arena_mut();
        let three = a.num(3.0);
        let q3 = a.pow(q, three);
        let spring = a.mul(k, q3);
        let f3 = a.pow(f, three);
        let damper = a.mul(c, f3);
        // The force fades as the mass moves away: F·exp(−x²).
        let two = a.num(2.0);
        let x2 = a.pow(x, two);
        let fade = a.neg(x2);
        let fade = a.call1(bondgraph::symbolic::Func1::Exp, fade);
        let force = a.mul(u, fade);
        (Law::from(spring), Law::from(damper), Law::from(force))
    } else {
        (
            Law::from("k * q^3"),
            Law::from("c * f^3"),
            Law::from("F * exp(-x^2)"),
        )
    };
    g.add("spring", ElementKind::C(CLaw::Effort(spring)))
        .unwrap();
    g.add("damper", ElementKind::R(RLaw::Effort(damper)))
        .unwrap();
    g.add("push", ElementKind::mse(force)).unwrap();
    for element in ["mass", "spring", "damper", "x"] {
        g.bond("v", element).unwrap();
    }
    g.bond("push", "v").unwrap();
    g
}

#[test]
fn composed_laws_derive_as_their_text() {
    let text = Equations::derive(&oscillator(false)).unwrap();
    let composed = Equations::derive(&oscillator(true)).unwrap();
    assert_eq!(composed.to_text(), text.to_text());
    assert_eq!(
        composed.arena.to_text(composed.rhs_of("p_mass").unwrap()),
        "F * exp(-q_x^2) - k * q_spring^3 - c * p_mass^3 / m^3"
    );
}

#[test]
fn composed_laws_are_written_to_files_as_text() {
    let file = oscillator(true).to_ron();
    assert!(file.contains(r#"C(Effort("k * q^3"))"#), "{file}");
    let read = BondGraph::from_ron(&file).unwrap();
    let text = Equations::derive(&oscillator(false)).unwrap();
    assert_eq!(Equations::derive(&read).unwrap().to_text(), text.to_text());
}

#[test]
fn a_composed_law_may_use_only_what_its_element_can_see() {
    let mut g = BondGraph::new("wrong local");
    g.add("v", ElementKind::One).unwrap();
    g.add("mass", ElementKind::inertance("1")).unwrap();
    // `e` is a resistor's local; a spring law cannot use it.
    let e = g.local("e").unwrap();
    g.add("spring", ElementKind::C(CLaw::Effort(e.into())))
        .unwrap();
    g.bond("v", "mass").unwrap();
    g.bond("v", "spring").unwrap();
    match Equations::derive(&g).unwrap_err() {
        Error::InExpression { element, field, .. } => {
            assert_eq!((element.as_str(), field), ("spring", "effort"));
        }
        other => panic!("{other}"),
    }
    // A symbol the model does not declare is refused by `symbol` itself.
    assert!(matches!(
        g.symbol("nothing"),
        Err(Error::UnknownName { .. })
    ));
    assert!(g.local("z").is_err());
}

#[test]
fn a_composed_law_may_not_use_a_symbol_the_model_lost() {
    // Two masses on one velocity: the second loses its state to derivative
    // causality, so a law naming `p_back` names nothing.
    let mut g = BondGraph::new("rigid");
    g.add("v", ElementKind::One).unwrap();
    g.add("front", ElementKind::inertance("1")).unwrap();
    g.add("back", ElementKind::inertance("1")).unwrap();
    let p_back = g.symbol("p_back").unwrap();
    g.add("push", ElementKind::se(p_back)).unwrap();
    g.bond("push", "v").unwrap();
    g.bond("v", "front").unwrap();
    g.bond("v", "back").unwrap();
    assert!(matches!(
        Equations::derive(&g).unwrap_err(),
        Error::InExpression { ref element, .. } if element == "push"
    ));
}
