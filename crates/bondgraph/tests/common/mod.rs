//! Helpers shared by the integration tests: numeric evaluation of derived
//! expressions at chosen states, inputs and time.

#![allow(dead_code)] // each test file uses a different subset

pub mod random;

use std::collections::HashMap;

use bondgraph::equations::Equations;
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
