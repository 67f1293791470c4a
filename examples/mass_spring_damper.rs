//! A mass on a spring and a damper, built in Rust: derive its equations, print
//! them, simulate it and read a state by name.
//!
//! Run with `cargo run --example mass_spring_damper`.

#![allow(clippy::print_stdout)] // a program that shows its results

use bondgraph::prelude::*;

fn main() -> Result<()> {
    // One velocity shared by the force, the mass, the spring and the damper:
    // one 1-junction. Every bond points the way positive power flows.
    let mut g = BondGraph::new("mass-spring-damper");
    g.parameter("m", 2.0)?;
    g.parameter("k", 50.0)?;
    g.parameter("b", 3.0)?;
    g.input("F", Some("1"))?;
    g.add("force", ElementKind::se("F"))?;
    g.add("v", ElementKind::One)?;
    g.add("mass", ElementKind::inertance("m"))?;
    g.add("spring", ElementKind::stiffness("k"))?;
    g.add("damper", ElementKind::resistance("b"))?;
    g.bond("force", "v")?;
    for element in ["mass", "spring", "damper"] {
        g.bond("v", element)?;
    }

    let mut eq = Equations::derive(&g)?;
    println!("{}", eq.to_text());

    let run = eq.simulate(10.0).every(1.0).run()?;
    let stretch = run.state("q_spring").expect("the spring has a state");
    println!("t      q_spring");
    for (t, q) in run.t().iter().zip(stretch) {
        println!("{t:<6} {q:.6}");
    }
    // A step force of 1 N settles the spring at F/k = 0.02 m.
    let last = *stretch.last().expect("at least one output time");
    assert!((last - 1.0 / 50.0).abs() < 1e-3, "settles at F/k: {last}");
    Ok(())
}
