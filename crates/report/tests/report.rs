//! The files of a run's report, and the roles the paper's report gives the
//! paper's scenarios.

use formation::metrics::Metrics;
use formation::run::run;
use formation::scenario::Scenario;
use report::paper::{Role, Strategy, Variant};

fn load(name: &str) -> Scenario {
    let path = format!(
        "{}/../../scenarios/paper/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    Scenario::from_ron(&std::fs::read_to_string(&path).unwrap())
        .unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn written_files_have_the_documented_shape() {
    let r = run(&load("s1.ron")).unwrap();
    let m = Metrics::of(&r).unwrap();
    let dir = std::env::temp_dir().join(format!("formation-report-{}", std::process::id()));
    let files = report::write(&r, &m, &dir).unwrap();
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("t,R0_x,R0_y,R0_vx,R0_vy,R1_x"),
        "{header}"
    );
    assert_eq!(header.split(',').count(), 1 + 4 * 6);
    assert_eq!(csv.lines().count(), 3002);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for key in [
        "final_goal_error",
        "max_tracking_error",
        "final_tracking_error",
        "min_clearance",
        "final_shape_error",
        "max_shape_error",
        "min_pair_distance",
    ] {
        assert!(json[key].is_number(), "{key}");
    }
    assert!(json["solver"]["steps"].as_u64().unwrap() > 0);
    assert_eq!(json["parameters"]["mass"], 1.5);
    for name in ["snapshots", "tracking_error", "paths"] {
        for ext in ["svg", "png"] {
            let path = dir.join(format!("{name}.{ext}"));
            assert!(files.contains(&path), "{}", path.display());
            assert!(
                std::fs::metadata(&path).unwrap().len() > 1000,
                "{}",
                path.display()
            );
        }
    }
}

#[test]
fn the_paper_scenarios_are_told_apart_by_what_they_are() {
    use Strategy::{GoalField, ObstacleField, SpringDamper};
    for (file, strategy, variant) in [
        ("s1.ron", SpringDamper, Variant::Reference),
        ("s1-moving.ron", SpringDamper, Variant::MovingObstacle),
        ("fold.ron", SpringDamper, Variant::OutOfShape),
        ("s2.ron", GoalField, Variant::Reference),
        ("s2-saddle.ron", GoalField, Variant::LoneLeader),
        ("s3.ron", ObstacleField, Variant::Reference),
        ("s3-soft.ron", ObstacleField, Variant::SoftLinks),
    ] {
        assert_eq!(
            Role::of(&load(file)).unwrap(),
            Role { strategy, variant },
            "{file}"
        );
    }
}
