//! Run metrics on runs built by hand, where the right answer is known.

use formation::metrics::Metrics;
use formation::run::{Run, Timings};
use formation::scenario::Scenario;

fn load(name: &str) -> Scenario {
    let path = format!(
        "{}/../../scenarios/paper/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    Scenario::from_ron(&std::fs::read_to_string(&path).unwrap())
        .unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// A run of `scenario` through the given positions (one row per time, at rest).
fn run_through(scenario: Scenario, positions: Vec<Vec<[f64; 2]>>) -> Run {
    let n = positions[0].len();
    Run {
        robots: (0..n).map(|i| format!("R{i}")).collect(),
        times: (0..positions.len()).map(|k| k as f64).collect(),
        velocities: vec![vec![[0.0; 2]; n]; positions.len()],
        positions,
        scenario,
        stats: solver::Stats::default(),
        timings: Timings::default(),
        states: 0,
        field: None,
        final_state: vec![],
    }
}

#[test]
#[allow(clippy::float_cmp, reason = "hand-computed distances, exact in binary")]
fn the_outside_workspace_metric_is_the_farthest_excursion() {
    // S2's workspace is [0, 10] x [0, 10]. At t = 1 R3 is 2.5 m above the top
    // edge; at t = 2 R5 is beyond the corner (10, 0) by (3, -4), 5 m.
    let inside =
        |k: f64| -> Vec<[f64; 2]> { (0..6).map(|i| [1.0 + f64::from(i) + k, 5.0]).collect() };
    let mut above = inside(0.0);
    above[3] = [4.0, 12.5];
    let mut corner = inside(1.0);
    corner[5] = [13.0, -4.0];
    let m = Metrics::of(&run_through(
        load("s2.ron"),
        vec![inside(0.0), above, corner],
    ))
    .unwrap();
    assert_eq!(m.max_outside_workspace, Some(5.0));
    let m = Metrics::of(&run_through(load("s2.ron"), vec![inside(0.0), inside(2.0)])).unwrap();
    assert_eq!(
        m.max_outside_workspace,
        Some(0.0),
        "all on or inside the border"
    );
    // Without a field there is no workspace to leave.
    let m = Metrics::of(&run_through(load("s1.ron"), vec![inside(0.0)])).unwrap();
    assert_eq!(m.max_outside_workspace, None);
}
