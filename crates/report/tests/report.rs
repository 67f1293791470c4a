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
    let e = formation::energy::of(&r).unwrap();
    let files = report::write(&r, &m, &e, &dir).unwrap();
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
    // The energy: one row per trajectory row, the balance closed.
    let energy = std::fs::read_to_string(dir.join("energy.csv")).unwrap();
    assert_eq!(
        energy.lines().next().unwrap(),
        "t,kinetic,link_springs,tracking_spring,obstacle_springs,H,P_path,P_unidirectional,P_dissipated,energy_residual"
    );
    assert_eq!(energy.lines().count(), 3002);
    let times = |text: &str| -> Vec<String> {
        text.lines()
            .skip(1)
            .map(|l| l.split(',').next().unwrap().to_string())
            .collect()
    };
    assert_eq!(times(&energy), times(&csv));
    let last: Vec<f64> = energy
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    // H is the sum of the four stored parts.
    let parts: f64 = last[1..5].iter().sum();
    assert!((last[5] - parts).abs() <= 1e-12 * last[5].abs());
    let e = &json["energy"];
    assert!((e["final"].as_f64().unwrap() - last[5]).abs() <= 1e-12 * last[5].abs());
    assert!(e["largest"].as_f64().unwrap() >= e["initial"].as_f64().unwrap());
    assert!(e["relative_residual"].as_f64().unwrap() < 1e-6, "{e}");
    assert!(e["work"]["path"].is_number() && e["work"]["dissipated"].as_f64().unwrap() > 0.0);
    assert!(
        e["work"]["obstacles"].is_null(),
        "a static obstacle feeds nothing in"
    );
    for name in ["snapshots", "tracking_error", "paths", "energy"] {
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
        ("s2-damped.ron", GoalField, Variant::DampedAgents),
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

/// The pixels of a PNG as RGB triples.
fn pixels(path: &std::path::Path) -> Vec<[u8; 3]> {
    let img = image::open(path).unwrap().to_rgb8();
    img.pixels().map(|p| p.0).collect()
}

#[test]
fn snapshots_draw_each_moment_in_its_own_colour_with_the_workspace_border() {
    let mut s = load("s2.ron");
    s.horizon = 3.0;
    let r = run(&s).unwrap();
    let dir = std::env::temp_dir().join(format!("report-snapshots-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("snapshots.png");
    report::figures::snapshots(&r, &path).unwrap();
    let px = pixels(&path);
    // Viridis: the first snapshot at (68, 1, 84); the last at 0.9 of the map,
    // 0.6 of the way from (94, 201, 98) to (253, 231, 37): (189, 219, 61).
    for colour in [[68, 1, 84], [189, 219, 61]] {
        assert!(px.contains(&colour), "no snapshot drawn in {colour:?}");
    }
    // A middle snapshot, the 2nd of 6 (0.18 of the map, between the first two stops):
    // 0.72 of the way from (68, 1, 84) to (59, 82, 139).
    assert!(px.contains(&[62, 59, 124]), "no second snapshot colour");
    // The workspace border of a field scenario.
    assert!(px.contains(&[120, 60, 0]), "no workspace border");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_report_has_a_section_per_paper_figure_and_the_walls() {
    use report::paper::{Entry, report_markdown};
    let entries: Vec<Entry> = ["s1", "s1-moving", "s2", "s2-damped", "s3", "s3-soft"]
        .into_iter()
        .map(|stem| {
            let mut s = load(&format!("{stem}.ron"));
            s.horizon = 1.0;
            let r = run(&s).unwrap();
            let m = Metrics::of(&r).unwrap();
            let e = formation::energy::of(&r).unwrap();
            Entry::new(stem, r, m, e).unwrap()
        })
        .collect();
    let md = report_markdown(&entries, &[], &[], 1.0);
    for heading in [
        "## Strategy 2 at the walls of its workspace",
        "## Figure by figure",
        "### Figure 8: the avoidance function",
        "### Figure 10: the scenario and the desired trajectory",
        "### Figures 11–12: strategy 1",
        "### Figures 13–14: strategy 1, moving obstacle",
        "### Figure 15: the potential and its field lines",
        "### Figures 16–17: strategy 2 and the leader's path",
        "### Figures 18–20: strategy 3",
        "### Figure 21: the soft formation",
    ] {
        assert!(md.contains(heading), "missing {heading}");
    }
    for image in [
        "fig08-avoidance.png",
        "fig10-scenario.png",
        "s2/paths.png",
        "s3-soft/snapshots.png",
    ] {
        assert!(md.contains(&format!("({image})")), "no image {image}");
    }
    // Each figure's section says what the paper shows, what ours shows, and
    // whether they agree: eight sections.
    assert_eq!(md.matches("\n- Agreement: ").count(), 8);
    // The outside-workspace column, and S2-damped in the walls section.
    assert!(md.contains("farthest outside the workspace (m)"));
    assert!(md.contains("S2-damped is S2 with the agents damped like the leader"));
}
