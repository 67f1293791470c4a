//! The paper's strategy 1 with the obstacle spring-damper swapped for a law of
//! our own, written as expressions: a push away from the obstacle's centre that
//! grows as 1/d² − 1/R² inside a reach R and is zero beyond it.
//!
//! Run with `cargo run --example custom_obstacle_law`.

#![allow(clippy::print_stdout)] // a program that shows its results

use formation::prelude::*;

/// Strength of the push (N·m²) and its reach R (m).
const GAIN: f64 = 40.0;
const REACH: f64 = 2.0;

fn main() -> std::result::Result<(), Box<dyn std::error::Error>> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper/s1.ron");
    let paper = Scenario::from_ron(&std::fs::read_to_string(path)?)?;

    let mut custom = paper.clone();
    custom.name = "S1 with a custom obstacle law".into();
    custom.avoidance = None;
    let [cx, cy] = paper.obstacles[0].center;
    // Expressions of the robot's own x, y (and vx, vy, t): every robot gets
    // its own copy, with its own position substituted.
    let d = format!("sqrt((x - {cx})^2 + (y - {cy})^2)");
    let push = format!("{GAIN} * max(0, 1 / ({d})^2 - {})", 1.0 / (REACH * REACH));
    custom.forces.push(ForceLaw {
        name: "push".into(),
        on: Targets::All,
        fx: format!("{push} * (x - {cx}) / {d}"),
        fy: format!("{push} * (y - {cy}) / {d}"),
    });

    println!(
        "{:<32} {:>16} {:>16}",
        "", "least clearance", "final goal error"
    );
    for scenario in [&paper, &custom] {
        let run = formation::run(scenario)?;
        let metrics = Metrics::of(&run)?;
        let clearance = metrics.min_clearance.expect("the scenario has an obstacle");
        println!(
            "{:<32} {:>14.4} m {:>14.4} m",
            scenario.name, clearance, metrics.final_goal_error
        );
        assert!(
            clearance > 0.0,
            "{}: a robot touched the obstacle",
            scenario.name
        );
    }
    Ok(())
}
