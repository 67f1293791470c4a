//! Resistor laws given only the other way round become implicit equations, solved
//! at every step. They must be solved from the points where Newton's method alone
//! fails: an odd power at rest (zero slope) and a saturating law far out.

use bondgraph::model::{Law, RLaw};
use bondgraph::prelude::*;

/// A capacitor discharging through a resistor `e = b·f^power` (so the flow is the
/// implicit unknown, started at its singular point f = 0).
fn discharge(power: u32) -> BondGraph {
    let mut g = BondGraph::new("odd-power discharge");
    g.parameter("C", 1.0).unwrap();
    g.parameter("b", 2.0).unwrap();
    g.add("node", ElementKind::Zero).unwrap();
    g.add("cap", ElementKind::compliance("C")).unwrap();
    let law = Law::from(format!("b * f^{power}").as_str());
    g.add("drain", ElementKind::R(RLaw::Effort(law))).unwrap();
    g.bond("node", "cap").unwrap();
    g.bond("node", "drain").unwrap();
    g
}

#[test]
fn an_odd_power_resistor_discharges_from_rest_as_solved_by_hand() {
    // q̇ = −f with q/C = b·f³: q̇ = −(q/(C·b))^(1/3), so
    // q(t)^(2/3) = q₀^(2/3) − (2/3)·(C·b)^(−1/3)·t.
    let mut eq = Equations::derive(&discharge(3)).unwrap();
    let run = eq
        .simulate(1.0)
        .initial("q_cap", 1.0)
        .rtol(1e-10)
        .atol(1e-12)
        .run()
        .unwrap();
    let cb = 2.0f64;
    for (t, q) in run.t().iter().zip(run.state("q_cap").unwrap()) {
        let exact = (1.0 - 2.0 / 3.0 * cb.powf(-1.0 / 3.0) * t).powf(1.5);
        assert!((q - exact).abs() < 1e-7, "t = {t}: {q} vs {exact}");
    }
}

#[test]
fn a_fifth_power_resistor_starts_at_its_singular_point_too() {
    // q̇ = −(q/(C·b))^(1/5): q^(4/5) = q₀^(4/5) − (4/5)·(C·b)^(−1/5)·t.
    let mut eq = Equations::derive(&discharge(5)).unwrap();
    let run = eq
        .simulate(0.5)
        .initial("q_cap", 1.0)
        .rtol(1e-10)
        .atol(1e-12)
        .run()
        .unwrap();
    for (t, q) in run.t().iter().zip(run.state("q_cap").unwrap()) {
        let exact = (1.0 - 0.8 * 2f64.powf(-0.2) * t).powf(1.25);
        assert!((q - exact).abs() < 1e-7, "t = {t}: {q} vs {exact}");
    }
}

/// A mass slowed by friction whose flow law saturates: f = v₀·e/√(e₀² + e²). The
/// mass imposes the flow, so the friction force is the implicit unknown; with
/// `explicit` the same friction is written the other way round,
/// e = e₀·f/√(v₀² − f²).
fn saturating_friction(explicit: bool) -> BondGraph {
    let mut g = BondGraph::new("saturating friction");
    g.parameter("m", 1.0).unwrap();
    g.parameter("v0", 2.0).unwrap();
    g.parameter("e0", 0.5).unwrap();
    g.add("v", ElementKind::One).unwrap();
    g.add("mass", ElementKind::inertance("m")).unwrap();
    let law = if explicit {
        RLaw::Effort(Law::from("e0 * f / sqrt(v0^2 - f^2)"))
    } else {
        RLaw::Flow(Law::from("v0 * e / sqrt(e0^2 + e^2)"))
    };
    g.add("friction", ElementKind::R(law)).unwrap();
    g.bond("v", "mass").unwrap();
    g.bond("v", "friction").unwrap();
    g
}

#[test]
fn a_saturating_law_solved_implicitly_follows_its_explicit_inverse() {
    // Started at p = 1.9, near the saturation v₀ = 2, where the force is large and
    // the law's slope tiny: a full Newton step from the last force overshoots.
    let run = |explicit| {
        let mut eq = Equations::derive(&saturating_friction(explicit)).unwrap();
        assert_eq!(eq.algebraic.len(), usize::from(!explicit));
        eq.simulate(2.0)
            .initial("p_mass", 1.9)
            .every(0.1)
            .rtol(1e-11)
            .atol(1e-12)
            .run()
            .unwrap()
    };
    let (implicit, explicit) = (run(false), run(true));
    let (a, b) = (
        implicit.state("p_mass").unwrap(),
        explicit.state("p_mass").unwrap(),
    );
    assert_eq!(a.len(), 21);
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!((x - y).abs() < 1e-8, "sample {k}: {x} vs {y}");
    }
    // And it did slow down.
    assert!(a[20] < 0.5 * a[0]);
}
