//! Storage in derivative causality with a law written as a formula of its own
//! state (`C(Effort("k*q"))`, `I(Flow("p/m"))`): the state is solved from the
//! imposed effort or flow when the law is affine in it, and a law that is not is
//! refused with the element named.

mod common;

use bondgraph::Error;
use bondgraph::model::{CLaw, ILaw, Law};
use bondgraph::prelude::*;
use common::Rng;

/// Two capacitors on one node charged through a resistor; the second one's law
/// as given (the first has the state, the second is in derivative causality).
fn parallel_capacitors(second: CLaw) -> BondGraph {
    let mut g = BondGraph::new("parallel capacitors");
    for (name, value) in [("C1", 0.5), ("k", 3.0), ("R", 2.0), ("e0", 0.25)] {
        g.parameter(name, value).unwrap();
    }
    g.input("V", Some("sin(t)")).unwrap();
    g.add("source", ElementKind::se("V")).unwrap();
    g.add("wire", ElementKind::One).unwrap();
    g.add("resistor", ElementKind::resistance("R")).unwrap();
    g.add("node", ElementKind::Zero).unwrap();
    g.add("c1", ElementKind::compliance("C1")).unwrap();
    g.add("c2", ElementKind::C(second)).unwrap();
    g.bond("source", "wire").unwrap();
    g.bond("wire", "resistor").unwrap();
    g.bond("wire", "node").unwrap();
    g.bond("node", "c1").unwrap();
    g.bond("node", "c2").unwrap();
    g
}

/// Two masses on one velocity; the second one's law as given.
fn rigid_masses(back: ILaw) -> BondGraph {
    let mut g = BondGraph::new("two rigid masses");
    for (name, value) in [("m1", 1.0), ("m2", 3.0), ("b", 0.5)] {
        g.parameter(name, value).unwrap();
    }
    g.input("F", Some("cos(2*t)")).unwrap();
    g.add("push", ElementKind::se("F")).unwrap();
    g.add("v", ElementKind::One).unwrap();
    g.add("front", ElementKind::inertance("m1")).unwrap();
    g.add("back", ElementKind::I(back)).unwrap();
    g.add("drag", ElementKind::resistance("b")).unwrap();
    g.bond("push", "v").unwrap();
    for element in ["front", "back", "drag"] {
        g.bond("v", element).unwrap();
    }
    g
}

/// ẋ of `g`'s only state at random (x, t), against `expected(x, t)`.
fn assert_rhs(g: &BondGraph, expected: impl Fn(f64, f64) -> f64) {
    let eq = Equations::derive(g).unwrap();
    assert_eq!(eq.states.len(), 1, "{}", eq.to_text());
    assert_eq!(eq.causality.derivative.len(), 1);
    let mut rng = Rng::new(7);
    for _ in 0..50 {
        let (x, t) = (rng.uniform(-2.0, 2.0), rng.uniform(0.0, 10.0));
        let u = eq.inputs[0].value.unwrap();
        let u = eq.evaluate(u, &[x], &[0.0], t).unwrap();
        let got = eq.evaluate(eq.rhs[0], &[x], &[u], t).unwrap();
        let want = expected(x, t);
        assert!(
            (got - want).abs() <= 1e-12 * want.abs().max(1.0),
            "{got} vs {want}"
        );
    }
}

#[test]
fn a_capacitor_law_affine_in_q_is_inverted_in_derivative_causality() {
    // c2: e = k·q (or with an offset e0), so q₂ = (e − e0)/k and q̇₂ = ė/k. With e = q₁/C₁ shared: q̇₁·(1 + 1/(k·C₁)) = (V − q₁/C₁)/R.
    let (c1, k, r) = (0.5, 3.0, 2.0);
    let expected = |q1: f64, t: f64| (t.sin() - q1 / c1) / r / (1.0 + 1.0 / (k * c1));
    for law in ["k*q", "k*q + e0", "(q + e0) * k"] {
        let g = parallel_capacitors(CLaw::Effort(Law::from(law)));
        assert_rhs(&g, expected);
    }
}

#[test]
fn a_mass_law_by_formula_is_inverted_in_derivative_causality() {
    // back: f = p/m₂, so p₂ = m₂·f and the pair moves as one body of m₁ + m₂:
    // ṗ₁ = m₁/(m₁ + m₂)·(F − b·p₁/m₁).
    let (m1, m2, b) = (1.0, 3.0, 0.5);
    let expected = |p1: f64, t: f64| m1 / (m1 + m2) * ((2.0 * t).cos() - b * p1 / m1);
    assert_rhs(&rigid_masses(ILaw::Flow(Law::from("p/m2"))), expected);
}

#[test]
fn a_storage_law_not_affine_in_its_state_is_refused_by_name() {
    for g in [
        parallel_capacitors(CLaw::Effort(Law::from("k*q^3"))),
        rigid_masses(ILaw::Flow(Law::from("p^3/m2"))),
    ] {
        let element = if g.name() == "parallel capacitors" {
            "c2"
        } else {
            "back"
        };
        match Equations::derive(&g) {
            Err(Error::NonlinearDerivative { element: named }) => assert_eq!(named, element),
            other => panic!("{element}: {other:?}"),
        }
    }
}
