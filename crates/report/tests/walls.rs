//! The first crossing of a field's workspace border, on a run built by hand where
//! the link force is worked out on paper.

use std::sync::Arc;

use formation::run::{FieldRun, Run, Timings};
use formation::scenario::Scenario;
use report::walls::first_crossing;

/// Two robots in S2's field: R1 follows the leader R0 through one stiff link.
const PAIR: &str = r#"Scenario(
    name: "pair",
    formation: Explicit(
        robots: [(name: "R0", level: 0, position: (9.5, 5.0)), (name: "R1", level: 1, position: (8.0, 5.0))],
        links: [(follower: "R1", partner: "R0", coupling: Unidirectional, k: 200.0, b: 20.0, length: 2.0)],
    ),
    mass: 1.5,
    friction: 1.0,
    leader: Free,
    goal: (9.0, 9.0),
    field: (
        workspace: ((0.0, 10.0), (0.0, 10.0)),
        nodes: (100, 100),
        dirichlet: [Border(value: 1.0), Rect(x: (3.0, 4.0), y: (3.0, 4.0), value: 1.0), Nearest(point: (9.0, 9.0), value: 0.0)],
        initial_guess: 1.0,
        solver: Multigrid,
        tolerance: 1e-12,
        law: Saturated(gain: 1e5, max_force: 10.0),
        on: All,
    ),
    horizon: 2.0,
)"#;

fn pair_run(positions: Vec<Vec<[f64; 2]>>, velocities: Vec<Vec<[f64; 2]>>) -> Run {
    let scenario = Scenario::from_ron(PAIR).unwrap();
    let solved = scenario.field.as_ref().unwrap().solve().unwrap();
    Run {
        robots: vec!["R0".into(), "R1".into()],
        times: (0..positions.len()).map(|k| 0.5 * k as f64).collect(),
        positions,
        velocities,
        stats: solver::Stats::default(),
        timings: Timings::default(),
        states: 0,
        field: Some(FieldRun {
            field: Arc::clone(&solved.field),
            solver: "Multigrid".into(),
            nodes: [100, 100],
            iterations: solved.report.iterations,
            residual: solved.report.residual,
        }),
        final_state: vec![],
        scenario,
    }
}

#[test]
fn the_first_crossing_reports_the_link_pull_against_the_capped_field() {
    // t = 0: both inside. t = 0.5: R1 at (10.5, 5), 0.5 m out, moving out at 1 m/s
    // while R0 rests at (9.5, 5): l = 1, l̇ = (−1, 0)·(0 − 1, 0) = 1, so
    // e = 200·(1 − 2) + 20·1 = −180 N. t = 1: R0 out too, but later.
    let rest = vec![[0.0; 2]; 2];
    let run = pair_run(
        vec![
            vec![[9.5, 5.0], [8.0, 5.0]],
            vec![[9.5, 5.0], [10.5, 5.0]],
            vec![[11.0, 5.0], [12.0, 5.0]],
        ],
        vec![rest.clone(), vec![[0.0, 0.0], [1.0, 0.0]], rest],
    );
    let c = first_crossing(&run).unwrap().expect("R1 leaves");
    assert_eq!(
        (c.time, c.robot.as_str(), c.position),
        (0.5, "R1", [10.5, 5.0])
    );
    assert!((c.link_force - 180.0).abs() < 1e-9, "{}", c.link_force);
    assert!((c.largest_link_force - 180.0).abs() < 1e-9);
    assert!((c.speed - 1.0).abs() < 1e-12);
    // At t = 1 the pair is at rest 1 m apart: |e| = 200 N, the run's largest.
    assert!((c.largest_link_force_ever - 200.0).abs() < 1e-9);
    assert_eq!(c.max_force, Some(10.0));
    // The field near its border is steep: 1e5·|∇φ| far above the 10 N cap.
    assert!(c.field_demand > 10.0, "{}", c.field_demand);
    assert!((c.field_force - 10.0).abs() < 1e-12);
    // The force is −∇φ·k_φ, capped, as the law evaluates it at that position.
    let g = run.field.as_ref().unwrap().field.gradient([10.5, 5.0]);
    assert!((c.field_demand - 1e5 * g[0].hypot(g[1])).abs() < 1e-9 * c.field_demand);
}

#[test]
fn no_crossing_when_every_robot_stays_inside() {
    let rest = vec![[0.0; 2]; 2];
    let run = pair_run(
        vec![vec![[9.5, 5.0], [7.5, 5.0]], vec![[10.0, 5.0], [8.0, 10.0]]],
        vec![rest.clone(), rest],
    );
    assert_eq!(
        first_crossing(&run).unwrap(),
        None,
        "the border itself is inside"
    );
}
