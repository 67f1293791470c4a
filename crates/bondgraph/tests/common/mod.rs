//! Helpers shared by the integration tests: numeric evaluation of derived
//! expressions at chosen states, inputs and time.

#![allow(dead_code)] // each test file uses a different subset

use std::collections::HashMap;

use bondgraph::equations::Equations;
use bondgraph::model::{BondGraph, ElementKind};
use bondgraph::symbolic::ExprId;

/// Values for one evaluation: states and inputs by name, and the time.
pub struct Point<'a> {
    pub states: &'a [(&'a str, f64)],
    pub inputs: &'a [(&'a str, f64)],
    pub t: f64,
}

/// Evaluates `e` with the model's parameter values and the point's values.
pub fn eval(eq: &Equations, e: ExprId, at: &Point) -> f64 {
    let mut values: HashMap<ExprId, f64> =
        eq.parameters.iter().map(|(p, v)| (p.symbol, *v)).collect();
    for (name, v) in at.states {
        let s = eq.state(name).unwrap_or_else(|| panic!("no state {name}"));
        values.insert(s.symbol, *v);
    }
    for (name, v) in at.inputs {
        let u = eq
            .inputs
            .iter()
            .find(|u| u.name == *name)
            .expect("input exists");
        values.insert(u.symbol, *v);
    }
    let t = eq.arena.lookup_time();
    eq.arena
        .eval(e, &|s| {
            if Some(s) == t {
                Some(at.t)
            } else {
                values.get(&s).copied()
            }
        })
        .expect("every leaf has a value")
}

/// The right-hand side of the state named `state` at a point.
pub fn rhs(eq: &Equations, state: &str, at: &Point) -> f64 {
    let i = eq
        .states
        .iter()
        .position(|s| s.name == state)
        .unwrap_or_else(|| panic!("no state {state}"));
    eval(eq, eq.rhs[i], at)
}

/// Asserts `a ≈ b` to a relative tolerance (absolute near zero).
pub fn close(a: f64, b: f64, what: &str) {
    let scale = a.abs().max(b.abs()).max(1.0);
    assert!(
        (a - b).abs() <= 1e-12 * scale,
        "{what}: derived {a}, expected {b}"
    );
}

/// Deterministic pseudo-random numbers in [lo, hi) (xorshift), so that tests are
/// reproducible without a dependency.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn pick(rng: &mut Rng, n: usize) -> usize {
    (rng.uniform(0.0, n as f64) as usize).min(n - 1)
}

/// A random bond graph: a tree of junctions joined by bonds, TFs or GYs, sometimes
/// one extra link closing a loop, each junction carrying storage, resistors and,
/// here and there, a source driven by a sine of time.
pub fn random_graph(seed: u64) -> BondGraph {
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
