//! Property: derived equations are closed. On random graphs mixing every resistor
//! law form (so that loops through implicit laws are torn), no equation mentions a
//! symbol that is not a state, an input, a parameter, `t`, or an unknown with an
//! implicit equation of its own — and the unknowns are exactly the implicit ones.

mod common;

use std::collections::HashSet;

use bondgraph::equations::Equations;
use bondgraph::model::{BondGraph, ElementKind, Law, RLaw};
use bondgraph::symbolic::ExprId;
use common::random::{ResistorLaws, random_graph};

/// Every symbol of every equation is one the equations define.
fn assert_closed(eq: &Equations, what: &str) {
    let mut known: HashSet<ExprId> = eq.states.iter().map(|s| s.symbol).collect();
    known.extend(eq.inputs.iter().map(|u| u.symbol));
    known.extend(eq.parameters.iter().map(|(p, _)| p.symbol));
    known.extend(eq.algebraic.iter().map(|a| a.unknown));
    known.extend(eq.arena.lookup_time());
    let mut roots: Vec<(String, ExprId)> = Vec::new();
    for (s, &rhs) in eq.states.iter().zip(&eq.rhs) {
        roots.push((format!("d/dt {}", s.name), rhs));
    }
    for a in &eq.algebraic {
        roots.push((format!("residual for {}", a.name), a.residual));
    }
    for o in &eq.outputs {
        roots.push((format!("output {}", o.name), o.value));
    }
    for &(i, j, e) in eq.mass.iter().flatten() {
        roots.push((format!("E[{i}][{j}]"), e));
    }
    for (label, root) in roots {
        for s in eq.arena.free_symbols(root) {
            assert!(
                known.contains(&s),
                "{what}: {label} mentions `{}`, defined nowhere\n{}",
                eq.arena.to_text(s),
                eq.to_text()
            );
        }
    }
}

#[test]
fn equations_with_every_resistor_law_mention_only_defined_symbols() {
    let (mut derived, mut implicit) = (0, 0);
    for seed in 0..400 {
        let g = random_graph(seed, ResistorLaws::Mixed);
        let Ok(eq) = Equations::derive(&g) else {
            continue; // ill-posed (conflicting sources, nonlinear derivative causality)
        };
        assert_closed(&eq, &format!("seed {seed}"));
        derived += 1;
        implicit += usize::from(!eq.algebraic.is_empty());
    }
    assert!(derived >= 150, "only {derived} graphs derived");
    assert!(implicit >= 20, "only {implicit} with implicit equations");
}

/// An effort source on a 1-junction with two resistors `e = k·f^power`, as in the
/// report that found the tearing bug: no storage, one flow shared (and measured).
fn two_resistors(first: RLaw, second: RLaw) -> BondGraph {
    let mut g = BondGraph::new("two resistors");
    g.input("V", Some("1 + t")).unwrap();
    g.add("source", ElementKind::se("V")).unwrap();
    g.add("j", ElementKind::One).unwrap();
    g.add("r1", ElementKind::R(first)).unwrap();
    g.add("r2", ElementKind::R(second)).unwrap();
    g.add("flow", ElementKind::FlowSensor).unwrap();
    for element in ["r1", "r2", "flow"] {
        g.bond("j", element).unwrap();
    }
    g.bond("source", "j").unwrap();
    g
}

#[test]
fn two_implicit_resistors_on_one_flow_share_the_source_effort() {
    // V = Φ₁(f) + Φ₂(f): for f³ laws f = (V/2)^(1/3); for 2f and 3f, f = V/5.
    type Flow = fn(f64) -> f64;
    let cases: [(&str, &str, Flow); 3] = [
        ("f^3", "f^3", |v| (v / 2.0).cbrt()),
        ("2*f", "3*f", |v| v / 5.0),
        ("f^3", "2*f", |v| {
            // f³ + 2f = V, by bisection (monotone).
            let (mut lo, mut hi) = (0.0, v);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid * mid * mid + 2.0 * mid > v {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            lo
        }),
    ];
    for (a, b, exact) in cases {
        let law = |text: &str| RLaw::Effort(Law::from(text));
        let mut eq = Equations::derive(&two_resistors(law(a), law(b))).unwrap();
        assert_closed(&eq, &format!("{a} and {b}"));
        // The sensed flow, then the input, at t = 1.5 (V = 2.5).
        let mut compiled = eq.compile().unwrap();
        let mut y = [0.0; 2];
        compiled.observe(1.5, &[], &mut y).unwrap();
        let [f, v] = y;
        assert!((v - 2.5).abs() < 1e-15, "V(1.5) = {v}");
        let want = exact(2.5);
        assert!((f - want).abs() < 1e-10, "{a}, {b}: f = {f}, want {want}");
    }
}
