//! Property: for random well-posed bond graphs, the derived equations satisfy their
//! own power balance dH/dt = P_sources − P_dissipated at random states and times.
//! Junctions, transformers and gyrators conserve power, so any sign or causality
//! mistake in the derivation shows up as an imbalance.

mod common;

use std::collections::HashMap;

use bondgraph::equations::Equations;
use bondgraph::symbolic::ExprId;
use common::Rng;
use common::random::{ResistorLaws, random_graph};

fn evaluate(eq: &Equations, e: ExprId, values: &HashMap<ExprId, f64>, t: f64) -> f64 {
    let time = eq.arena.lookup_time();
    eq.arena
        .eval(e, &|s| {
            if Some(s) == time {
                Some(t)
            } else {
                values.get(&s).copied()
            }
        })
        .expect("all leaves bound")
}

#[test]
fn derived_equations_balance_their_power() {
    let mut checked = 0;
    let mut with_derivative = 0;
    let mut with_loops = 0;
    for seed in 0..400 {
        let g = random_graph(seed, ResistorLaws::Linear);
        let Ok(mut eq) = Equations::derive(&g) else {
            continue; // ill-posed (conflicting sources): not a well-posed sample
        };
        if !eq.is_explicit() || eq.states.is_empty() {
            continue;
        }
        let Some(rate) = eq.energy_rate().unwrap() else {
            continue;
        };
        let energy = eq.energy();
        let inputs: HashMap<ExprId, ExprId> = eq
            .inputs
            .iter()
            .filter_map(|u| u.value.map(|v| (u.symbol, v)))
            .collect();
        let supplied = eq.arena.substitute(energy.sources, &inputs);
        let dissipated = eq.arena.substitute(energy.dissipated, &inputs);
        let mut rng = Rng::new(1000 + seed);
        for _ in 0..5 {
            let mut values: HashMap<ExprId, f64> =
                eq.parameters.iter().map(|(p, v)| (p.symbol, *v)).collect();
            for s in &eq.states {
                values.insert(s.symbol, rng.uniform(-2.0, 2.0));
            }
            let t = rng.uniform(0.0, 5.0);
            let dh = evaluate(&eq, rate, &values, t);
            let ps = evaluate(&eq, supplied, &values, t);
            let pr = evaluate(&eq, dissipated, &values, t);
            // Powers here are of order one; the floor keeps exact cancellations
            // (P = 0 against a rounding error of 1e-16) from counting as errors.
            let scale = (dh.abs() + ps.abs() + pr.abs()).max(1e-3);
            assert!(
                (dh - (ps - pr)).abs() <= 1e-9 * scale,
                "seed {seed}: dH/dt = {dh}, P_s − P_R = {}\n{}",
                ps - pr,
                eq.to_text()
            );
        }
        checked += 1;
        with_derivative += usize::from(!eq.causality.derivative.is_empty());
        with_loops += usize::from(!eq.causality.algebraic_loops.is_empty());
    }
    // The sample must exercise the interesting cases, not only easy graphs.
    assert!(checked >= 150, "only {checked} well-posed explicit graphs");
    assert!(
        with_derivative >= 10,
        "only {with_derivative} with derivative causality"
    );
    assert!(with_loops >= 5, "only {with_loops} with algebraic loops");
}

/// Element by element, the shares of the balance (`energy_share`) add up to
/// the whole: the stored parts to H, the sources' to P_sources, the resistors'
/// to P_dissipated; junctions, transformers and sensors have none.
#[test]
fn element_shares_add_up_to_the_balance() {
    use bondgraph::equations::Share;
    let mut checked = 0;
    for seed in 0..100 {
        let g = random_graph(seed, ResistorLaws::Linear);
        let Ok(mut eq) = Equations::derive(&g) else {
            continue;
        };
        // Implicit equations leave unknowns that no state value binds.
        if !eq.is_explicit() {
            continue;
        }
        let energy = eq.energy();
        let Some(stored) = energy.stored else {
            continue;
        };
        let names: Vec<String> = eq.element_names.iter().map(str::to_string).collect();
        let (mut h, mut ps, mut pr) = (Vec::new(), Vec::new(), Vec::new());
        for name in &names {
            match eq.energy_share(name).unwrap() {
                Some(Share::Stored(e)) => h.push(e),
                Some(Share::Supplied(e)) => ps.push(e),
                Some(Share::Dissipated(e)) => pr.push(e),
                None => {}
            }
        }
        let sums = [h, ps, pr].map(|terms| eq.arena.sum(&terms));
        let mut rng = Rng::new(7000 + seed);
        let mut values: HashMap<ExprId, f64> =
            eq.parameters.iter().map(|(p, v)| (p.symbol, *v)).collect();
        for s in &eq.states {
            values.insert(s.symbol, rng.uniform(-2.0, 2.0));
        }
        for u in &eq.inputs {
            values.insert(u.symbol, rng.uniform(-2.0, 2.0));
        }
        for (whole, part) in [stored, energy.sources, energy.dissipated]
            .into_iter()
            .zip(sums)
        {
            let (w, p) = (
                evaluate(&eq, whole, &values, 0.5),
                evaluate(&eq, part, &values, 0.5),
            );
            assert!(
                (w - p).abs() <= 1e-12 * w.abs().max(1.0),
                "seed {seed}: {w} vs {p}"
            );
        }
        checked += 1;
    }
    assert!(checked >= 40, "only {checked} graphs");
}

#[test]
fn the_share_of_an_unknown_element_is_an_error_naming_it() {
    let mut eq = (0..)
        .find_map(|seed| Equations::derive(&random_graph(seed, ResistorLaws::Linear)).ok())
        .unwrap();
    assert!(matches!(
        eq.energy_share("no such element"),
        Err(bondgraph::Error::UnknownName { what: "element", name }) if name == "no such element"
    ));
}
