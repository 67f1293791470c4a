//! Property: for random well-posed bond graphs, the derived equations satisfy their
//! own power balance dH/dt = P_sources − P_dissipated at random states and times.
//! Junctions, transformers and gyrators conserve power, so any sign or causality
//! mistake in the derivation shows up as an imbalance.

mod common;

use std::collections::HashMap;

use bondgraph::equations::Equations;
use bondgraph::model::{BondGraph, ElementKind};
use bondgraph::symbolic::ExprId;
use common::Rng;

fn pick(rng: &mut Rng, n: usize) -> usize {
    (rng.uniform(0.0, n as f64) as usize).min(n - 1)
}

/// A random bond graph: a tree of junctions joined by bonds, TFs or GYs, sometimes
/// one extra link closing a loop, each junction carrying storage, resistors and,
/// here and there, a source driven by a sine of time.
fn random_graph(seed: u64) -> BondGraph {
    let mut rng = Rng::new(seed);
    let mut g = BondGraph::new(&format!("random {seed}"));
    let mut next_param = 0;
    let mut param = |g: &mut BondGraph, rng: &mut Rng| {
        next_param += 1;
        let name = format!("k{next_param}");
        g.parameter(&name, rng.uniform(0.5, 2.0)).unwrap();
        name
    };
    let n_junctions = 2 + pick(&mut rng, 4);
    for j in 0..n_junctions {
        let kind = if rng.uniform(0.0, 1.0) < 0.5 {
            ElementKind::Zero
        } else {
            ElementKind::One
        };
        g.add(&format!("j{j}"), kind).unwrap();
    }
    let mut link = |g: &mut BondGraph, rng: &mut Rng, a: usize, b: usize, tag: &str| {
        let (a, b) = (format!("j{a}"), format!("j{b}"));
        let roll = rng.uniform(0.0, 1.0);
        if roll < 0.6 {
            g.bond(&a, &b).unwrap();
        } else {
            let m = param(g, rng);
            let name = format!("two_port{tag}");
            let kind = if roll < 0.8 {
                ElementKind::tf(&m)
            } else {
                ElementKind::gy(&m)
            };
            g.add(&name, kind).unwrap();
            g.bond(&a, &name).unwrap();
            g.bond(&name, &b).unwrap();
        }
    };
    for j in 1..n_junctions {
        let parent = pick(&mut rng, j);
        link(&mut g, &mut rng, parent, j, &j.to_string());
    }
    if n_junctions > 2 && rng.uniform(0.0, 1.0) < 0.3 {
        let a = pick(&mut rng, n_junctions);
        let b = (a + 1 + pick(&mut rng, n_junctions - 1)) % n_junctions;
        link(&mut g, &mut rng, a, b, "_extra");
    }
    let mut sources = 0;
    let mut count = 0;
    for j in 0..n_junctions {
        let junction = format!("j{j}");
        for _ in 0..1 + pick(&mut rng, 3) {
            count += 1;
            let name = format!("e{count}");
            let roll = rng.uniform(0.0, 1.0);
            if roll < 0.15 && sources < 2 {
                sources += 1;
                let u = format!("u{sources}");
                let (amp, w) = (rng.uniform(0.5, 2.0), rng.uniform(0.5, 3.0));
                g.input(&u, Some(&format!("{amp}*sin({w}*t) + 0.3")))
                    .unwrap();
                let kind = if rng.uniform(0.0, 1.0) < 0.5 {
                    ElementKind::se(&u)
                } else {
                    ElementKind::sf(&u)
                };
                g.add(&name, kind).unwrap();
                g.bond(&name, &junction).unwrap();
                continue;
            }
            let p = param(&mut g, &mut rng);
            let kind = match pick(&mut rng, 4) {
                0 => ElementKind::compliance(&p),
                1 => ElementKind::stiffness(&p),
                2 => ElementKind::inertance(&p),
                _ => ElementKind::resistance(&p),
            };
            g.add(&name, kind).unwrap();
            g.bond(&junction, &name).unwrap();
        }
    }
    g
}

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
        let g = random_graph(seed);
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
