//! The paper's scenarios run end to end, judged by the outcomes its section 5
//! reports (our own scenarios by what they are built to show), and bad scenarios
//! rejected with clear errors.

use formation::Error;
use formation::metrics::Metrics;
use formation::run::run;
use formation::scenario::Scenario;

fn load(name: &str) -> Scenario {
    let path = format!(
        "{}/../../scenarios/paper/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    Scenario::from_ron(&std::fs::read_to_string(&path).unwrap())
        .unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn s1_keeps_every_robot_out_and_ends_near_but_not_on_the_goal() {
    let s = load("s1.ron");
    let r = run(&s).unwrap();
    let m = Metrics::of(&r).unwrap();
    assert!(
        m.min_clearance.unwrap() > 0.0,
        "a robot entered the square: {m:?}"
    );
    assert!(
        m.final_goal_error < 0.05,
        "the leader ends near (9, 9): {}",
        m.final_goal_error
    );
    assert!(
        m.final_goal_error > 1e-4,
        "but the obstacle spring still pushes it off: {}",
        m.final_goal_error
    );
    let closest = m.min_pair_distance.unwrap();
    assert!(closest > 1.0, "no two robots come close: {closest}");
    // Outputs every 0.01 s from 0 to the horizon.
    assert_eq!(r.times.len(), 3001);
    assert!((r.times[1] - 0.01).abs() < 1e-12 && (r.times[3000] - 30.0).abs() < 1e-12);
}

#[test]
fn s1_moving_keeps_every_robot_clear_of_the_moving_square() {
    let r = run(&load("s1-moving.ron")).unwrap();
    let m = Metrics::of(&r).unwrap();
    assert!(m.min_clearance.unwrap() > 0.0, "{m:?}");
    assert!(m.final_goal_error < 0.1);
}

#[test]
fn results_do_not_depend_on_the_step_size() {
    // The paper runs use tight tolerances so that a tenfold looser one changes
    // the answer by far less than any figure reported.
    let tight = run(&load("s1.ron")).unwrap();
    let mut loose = load("s1.ron");
    loose.solver.rtol = 1e-7;
    loose.solver.atol = 1e-7;
    let loose = run(&loose).unwrap();
    let (a, b) = (
        tight.positions.last().unwrap(),
        loose.positions.last().unwrap(),
    );
    for (p, q) in a.iter().zip(b) {
        assert!(
            (p[0] - q[0]).abs() < 1e-5 && (p[1] - q[1]).abs() < 1e-5,
            "{p:?} vs {q:?}"
        );
    }
}

#[test]
fn the_stiff_strategy_2_run_is_short_and_does_not_depend_on_its_tolerance() {
    // S2's robots come to rest on a goal node that acts as a very stiff spring;
    // its file integrates with Rodas4 at a loose tolerance. That must cost few
    // steps, and a tenfold tighter tolerance must not move the answer.
    let file = run(&load("s2.ron")).unwrap();
    assert!(file.stats.steps < 5_000, "{} steps", file.stats.steps);
    let mut tight = load("s2.ron");
    tight.solver.rtol /= 10.0;
    tight.solver.atol /= 10.0;
    let tight = run(&tight).unwrap();
    let (a, b) = (
        file.positions.last().unwrap(),
        tight.positions.last().unwrap(),
    );
    for (p, q) in a.iter().zip(b) {
        assert!(
            (p[0] - q[0]).abs() < 2e-5 && (p[1] - q[1]).abs() < 2e-5,
            "{p:?} vs {q:?}"
        );
    }
}

#[test]
fn bad_scenarios_are_rejected_with_reasons() {
    let text = std::fs::read_to_string(format!(
        "{}/../../scenarios/paper/s1.ron",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    // A robot starting inside the obstacle.
    let s = Scenario::from_ron(&text.replace("center: (3.5, 3.5)", "center: (1.0, 1.0)")).unwrap();
    assert!(matches!(run(&s), Err(Error::StartsInsideObstacle { robot, .. }) if robot == "R0"));
    // Non-positive mass, gain and horizon.
    let s = Scenario::from_ron(&text.replace("mass: 1.5", "mass: 0.0")).unwrap();
    assert!(matches!(run(&s), Err(Error::BadValue { what, .. }) if what == "mass"));
    let s = Scenario::from_ron(&text.replace("kp: 61.0", "kp: -61.0")).unwrap();
    assert!(matches!(run(&s), Err(Error::BadValue { what, .. }) if what == "K_P"));
    let s = Scenario::from_ron(&text.replace("horizon: 30.0", "horizon: 0.0")).unwrap();
    assert!(matches!(run(&s), Err(Error::BadValue { what, .. }) if what == "horizon"));
    let s = Scenario::from_ron(&text.replace("k: 20.0", "k: 0.0")).unwrap();
    assert!(matches!(run(&s), Err(Error::BadValue { .. })));
    // A pyramid with no levels, or more than a run could hold.
    for levels in [0, formation::scenario::MAX_PYRAMID_LEVELS + 1] {
        let s =
            Scenario::from_ron(&text.replace("levels: 3", &format!("levels: {levels}"))).unwrap();
        let message = run(&s).unwrap_err().to_string();
        let limit = formation::scenario::MAX_PYRAMID_LEVELS.to_string();
        assert!(
            message.contains(&limit) && message.contains(&format!("got {levels}")),
            "{message}"
        );
    }
    // Malformed RON gives line and column.
    match Scenario::from_ron(&text.replace("mass: 1.5,", "mass: 1.5")) {
        Err(Error::Ron { line, .. }) => assert!(line > 10),
        other => panic!("{other:?}"),
    }
    // Unknown fields are not silently ignored.
    assert!(matches!(
        Scenario::from_ron(&text.replace("mass: 1.5,", "mass: 1.5, masss: 2.0,")),
        Err(Error::Ron { .. })
    ));
}

#[test]
fn s2_leader_reaches_the_goal_within_a_grid_spacing_and_nobody_enters_the_square() {
    let r = run(&load("s2.ron")).unwrap();
    let m = Metrics::of(&r).unwrap();
    let spacing = 10.0 / 99.0;
    assert!(m.final_goal_error < spacing, "{}", m.final_goal_error);
    assert!(m.min_clearance.unwrap() > 0.0, "{m:?}");
    let field = r.field.as_ref().expect("a potential run reports its field");
    assert!(field.residual < 1e-12 && field.iterations > 0);
}

#[test]
fn s2_saddle_stalls_in_front_of_the_obstacle_corner() {
    let r = run(&load("s2-saddle.ron")).unwrap();
    // Somewhere between the start and the corner (3, 3), on the diagonal, the
    // leader comes to rest: the saddle of the field. Only rounding breaks the
    // symmetry later and lets it slide off.
    let stall = r
        .times
        .iter()
        .zip(&r.positions)
        .zip(&r.velocities)
        .find(|((t, p), v)| {
            **t > 1.0
                && v[0][0].hypot(v[0][1]) < 1e-3
                && p[0][0] < 3.0
                && (p[0][0] - p[0][1]).abs() < 1e-6
        });
    let ((t, p), _) = stall.expect("the leader stalls at the saddle");
    assert!(p[0][0] > 1.5, "at t = {t} the leader is at {:?}", p[0]);
}

#[test]
fn s3_ends_on_the_goal_in_shape_and_out_of_the_square() {
    let r = run(&load("s3.ron")).unwrap();
    let m = Metrics::of(&r).unwrap();
    assert!(m.min_clearance.unwrap() > 0.0, "{m:?}");
    assert!(m.final_goal_error < 0.01, "{}", m.final_goal_error);
    assert!(m.final_shape_error < 0.05, "{}", m.final_shape_error);
    let closest = m.min_pair_distance.unwrap();
    assert!(closest > 1.0, "{closest}");
}

#[test]
fn the_fold_puts_two_robots_on_one_point_with_every_link_at_rest() {
    let r = run(&load("fold.ron")).unwrap();
    let m = Metrics::of(&r).unwrap();
    let closest = m.final_min_pair_distance.unwrap();
    assert!(closest < 0.1, "{closest}");
    assert!(
        m.final_shape_error < 0.05,
        "the shape error does not see it: {}",
        m.final_shape_error
    );
}

#[test]
fn a_deep_pyramid_holds_together_only_with_string_stable_friction() {
    // Below the least string-stable friction (formation::cascade), every
    // unidirectional level amplifies the motion of the one before it.
    let s1 = load("s1.ron");
    let least = formation::cascade::string_stable_friction(s1.mass, 200.0, 20.0);
    assert!(s1.friction < least && least < 12.0, "{least}");
    let shape_after_30_s = |friction: f64| {
        let mut s = s1.clone();
        if let formation::scenario::FormationSpec::Pyramid { levels, .. } = &mut s.formation {
            *levels = 25;
        }
        s.friction = friction;
        s.solver.rtol = 1e-6;
        s.solver.atol = 1e-6;
        s.output_step = 1.0;
        Metrics::of(&run(&s).unwrap()).unwrap().final_shape_error
    };
    let paper = shape_after_30_s(s1.friction);
    assert!(paper > 1e3, "b_r = 1: the far levels fly apart ({paper} m)");
    let stable = shape_after_30_s(12.0);
    assert!(
        stable < 2.0,
        "b_r = 12: the pyramid stays whole ({stable} m)"
    );
}

#[test]
fn non_finite_positions_are_refused_at_their_field_before_anything_runs() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/paper/s1.ron");
    let s1 = std::fs::read_to_string(path).unwrap();
    for (from, to, field, line) in [
        ("goal: (9.0, 9.0)", "goal: (inf, 9.0)", "goal", 24),
        ("goal: (9.0, 9.0)", "goal: (9.0, NaN)", "goal", 24),
        ("center: (3.5, 3.5)", "center: (NaN, 3.5)", "center", 25),
        ("to: (9.0, 9.0)", "to: (9.0, -inf)", "to", 20),
    ] {
        assert!(s1.contains(from), "{from}");
        let text = s1.replace(from, to);
        let scenario = Scenario::from_ron(&text).unwrap();
        let e = formation::run(&scenario).unwrap_err();
        match &e {
            Error::BadValue {
                field: f,
                expected: "finite",
                value,
                ..
            } => {
                assert_eq!(*f, field);
                assert!(!value.is_finite());
            }
            other => panic!("{to}: {other}"),
        }
        let (at_line, _) = formation::source::locate(&text, &e).expect("located");
        assert_eq!(at_line, line, "{to}");
    }
}

#[test]
fn a_non_finite_number_is_shown_at_itself_inside_its_tuple() {
    let read = |name: &str| {
        let path = format!(
            "{}/../../scenarios/paper/{name}.ron",
            env!("CARGO_MANIFEST_DIR")
        );
        std::fs::read_to_string(path).unwrap()
    };
    // Each tuple-valued setting with one member made infinite or NaN; the
    // line and column are those of that member in the mutated file.
    for (file, from, to, message, line, column) in [
        (
            "s1",
            "apex: (1.0, 1.0)",
            "apex: (1.0, NaN)",
            "pyramid apex must be finite, got NaN",
            9,
            21,
        ),
        (
            "s1",
            "goal: (9.0, 9.0)",
            "goal: (9.0, NaN)",
            "goal must be finite, got NaN",
            24,
            17,
        ),
        (
            "s1",
            "center: (3.5, 3.5)",
            "center: (inf, 3.5)",
            "centre of an obstacle must be finite, got inf",
            25,
            27,
        ),
        (
            "s1",
            "to: (9.0, 9.0)",
            "to: (9.0, -inf)",
            "end of the path must be finite, got -inf",
            20,
            61,
        ),
        (
            "s1",
            "durations: (16.0, 20.0)",
            "durations: (16.0, inf)",
            "duration of the y axis must be positive, got inf",
            20,
            85,
        ),
        (
            "s1-moving",
            "velocity: (-0.45, 0.45)",
            "velocity: (-0.45, NaN)",
            "velocity of an obstacle must be finite, got NaN",
            25,
            97,
        ),
        (
            "s2-saddle",
            "position: (1.0, 1.0)",
            "position: (1.0, inf)",
            "start of a robot must be finite, got inf",
            9,
            57,
        ),
        (
            "s2",
            "((0.0, 10.0), (0.0, 10.0))",
            "((0.0, 10.0), (NaN, 10.0))",
            "bad potential-field setting `workspace.1.0 (y from)` = NaN",
            23,
            35,
        ),
        (
            "s2",
            "y: (3.0, 4.0)",
            "y: (3.0, inf)",
            "bad potential-field setting `y (y range of a fixed rectangle)` = inf",
            27,
            42,
        ),
        (
            "s2",
            "Border(value: 1.0),",
            "Border(value: 1.0), Disc(center: (5.0, NaN), radius: 0.5, value: 1.0),",
            "bad potential-field setting `center (centre of a fixed disc)` = NaN",
            26,
            52,
        ),
        (
            "s2",
            "y: (3.0, 4.0)",
            "y: (4.0, 3.0)",
            "bad potential-field setting `y (y range of a fixed rectangle, which ends below its start)` = 3",
            27,
            42,
        ),
        (
            "s2",
            "Border(value: 1.0),",
            "Border(value: 1.0), Disc(center: (5.0, 5.0), radius: -0.5, value: 1.0),",
            "bad potential-field setting `radius (radius of a fixed disc, negative)` = -0.5",
            26,
            66,
        ),
        (
            "s2",
            "point: (9.0, 9.0)",
            "point: (-inf, 9.0)",
            "bad potential-field setting `point (point of a fixed node)` = -inf",
            28,
            29,
        ),
        (
            "s2",
            "point: (9.0, 9.0), value: 0.0",
            "point: (9.0, 9.0), value: NaN",
            "bad potential-field setting `value (a fixed value)` = NaN",
            28,
            47,
        ),
    ] {
        let text = read(file);
        assert_eq!(text.matches(from).count(), 1, "{file}: {from}");
        let mutated = text.replace(from, to);
        let e = Scenario::from_ron(&mutated).unwrap().check().unwrap_err();
        assert_eq!(e.to_string(), message, "{to}");
        let at = formation::source::locate(&mutated, &e);
        assert_eq!(at, Some((line, column)), "{file}: {to}");
    }
}

#[test]
fn bad_solver_settings_are_bad_input_in_the_files_own_words() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/paper/s1.ron");
    let s1 = std::fs::read_to_string(path).unwrap();
    let from = "method: Dopri5, rtol: 1e-9, atol: 1e-9";
    assert!(s1.contains(from));
    for (settings, message) in [
        (
            "method: Rk4, rtol: 1e-9, atol: 1e-9",
            "`step` is needed: method Rk4 runs on fixed steps",
        ),
        (
            "method: Rk4, rtol: 1e-9, atol: 1e-9, step: 0.0",
            "step must be positive, got 0",
        ),
        (
            "method: Dopri5, rtol: -1.0, atol: 1e-9",
            "relative tolerance must be zero or positive, got -1",
        ),
        (
            "method: Dopri5, rtol: 1e-9, atol: inf",
            "absolute tolerance must be zero or positive, got inf",
        ),
        (
            "method: Dopri5, rtol: 0.0, atol: 0.0",
            "tolerances must be positive when rtol is 0, got 0",
        ),
    ] {
        let text = s1.replace(from, settings);
        let e = formation::run(&Scenario::from_ron(&text).unwrap()).unwrap_err();
        assert_eq!(e.to_string(), message);
        let (line, column) = formation::source::locate(&text, &e).expect("located");
        // On the `solver:` line, inside its settings.
        assert_eq!(line, 28, "{settings}");
        assert!(column > 13, "{settings}: {column}");
    }
}

#[test]
fn bad_field_settings_and_a_bad_apex_are_refused_at_their_place_before_anything_runs() {
    let read = |name: &str| {
        let path = format!(
            "{}/../../scenarios/paper/{name}",
            env!("CARGO_MANIFEST_DIR")
        );
        std::fs::read_to_string(path).unwrap()
    };
    let (s1, saddle) = (read("s1.ron"), read("s2-saddle.ron"));
    for (text, from, to, message, line, column) in [
        (
            &s1,
            "apex: (1.0, 1.0)",
            "apex: (NaN, 1.0)",
            "pyramid apex must be finite, got NaN",
            9,
            16,
        ),
        (
            &s1,
            "axis_degrees: 225.0",
            "axis_degrees: inf",
            "pyramid axis must be finite, got inf",
            11,
            23,
        ),
        (
            &saddle,
            "tolerance: 1e-12",
            "tolerance: -1.0",
            "bad potential-field setting `tolerance` = -1",
            28,
            20,
        ),
        (
            &saddle,
            "nodes: (100, 100)",
            "nodes: (100, 2)",
            "bad potential-field setting `nodes.1 (nodes along y)` = 2",
            20,
            22,
        ),
        (
            &saddle,
            "(0.0, 10.0), (0.0, 10.0)",
            "(0.0, 10.0), (0.0, -10.0)",
            "bad potential-field setting `workspace height` = -10",
            19,
            40,
        ),
        (
            &saddle,
            "gain: 1e5",
            "gain: 0.0",
            "bad potential-field setting `gain` = 0",
            32,
            30,
        ),
    ] {
        assert!(text.contains(from), "{from}");
        let mutated = text.replace(from, to);
        let e = Scenario::from_ron(&mutated).unwrap().check().unwrap_err();
        assert_eq!(e.to_string(), message);
        let at = formation::source::locate(&mutated, &e).expect("located");
        assert_eq!(at, (line, column), "{to}");
    }
}

#[test]
fn a_field_solve_that_would_take_hours_is_refused_up_front_at_its_solver() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper/s2-saddle.ron"
    );
    let saddle = std::fs::read_to_string(path).unwrap();
    let with = |solver: &str, nodes: &str| {
        let text = saddle
            .replace("solver: Multigrid", solver)
            .replace("nodes: (100, 100)", nodes);
        assert_ne!(text, saddle);
        let scenario = Scenario::from_ron(&text).unwrap();
        (text, scenario)
    };
    // Gauss–Seidel on 10⁶ nodes to 1e-12: millions of sweeps.
    let (text, big) = with("solver: GaussSeidel", "nodes: (1000, 1000)");
    let e = big.check().unwrap_err();
    let message = e.to_string();
    assert!(
        message.starts_with("`solver: GaussSeidel` on 1000 × 1000 nodes needs about 2.8e6 sweeps"),
        "{message}"
    );
    assert!(
        message.contains("use Multigrid or ConjugateGradient"),
        "{message}"
    );
    assert_eq!(formation::source::locate(&text, &e), Some((27, 9)));
    // The same grid with multigrid, and the paper's Gauss–Seidel on 100 × 100,
    // are fine; so is SOR on 1000 × 1000 (about 4400 sweeps).
    assert!(
        with("solver: Multigrid ", "nodes: (1000, 1000)")
            .1
            .check()
            .is_ok()
    );
    assert!(
        with("solver: GaussSeidel", "nodes: (100, 101)")
            .1
            .check()
            .is_ok()
    );
    assert!(with("solver: Sor", "nodes: (1000, 1000)").1.check().is_ok());
}

#[test]
fn the_sweep_estimate_of_gauss_seidel_is_the_right_size() {
    // The estimate behind the refusal, against the sweeps a real solve takes.
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper/s2-saddle.ron"
    );
    let text = std::fs::read_to_string(path)
        .unwrap()
        .replace("solver: Multigrid", "solver: GaussSeidel")
        .replace("nodes: (100, 100)", "nodes: (40, 40)")
        .replace("tolerance: 1e-12", "tolerance: 1e-8");
    let field = Scenario::from_ron(&text).unwrap().field.unwrap();
    let estimate = (1e8_f64).ln() * 40.0 * 40.0 / std::f64::consts::PI.powi(2);
    let sweeps = field.solve().unwrap().report.iterations as f64;
    assert!(
        (estimate / 3.0..estimate * 3.0).contains(&sweeps),
        "{sweeps} sweeps against an estimate of {estimate}"
    );
}

#[test]
fn a_bad_force_law_is_refused_at_its_place_naming_the_law() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/paper/s1.ron");
    let s1 = std::fs::read_to_string(path).unwrap();
    let end = s1.rfind(')').unwrap();
    for (fx, fy, message, column) in [
        (
            "zz * 2",
            "0",
            "in fx of force `pull`: unknown name `zz`",
            46,
        ),
        (
            "2",
            "vx +",
            "in fy of force `pull`: unexpected end of expression",
            59,
        ),
        // Escapes before the bad name: `\u{78}` (six characters) reads `x`,
        // `\t` (two) a tab, so `zz`, at byte 4 of the law, is written at
        // column 46 + 9 and 46 + 5.
        (
            "\\u{78} + zz",
            "0",
            "in fx of force `pull`: unknown name `zz`",
            55,
        ),
        (
            "x +\\tzz",
            "0",
            "in fx of force `pull`: unknown name `zz`",
            51,
        ),
    ] {
        let line =
            format!("    forces: [(name: \"pull\", on: Agents, fx: \"{fx}\", fy: \"{fy}\")],\n");
        let text = format!("{}{line}{}", &s1[..end], &s1[end..]);
        let e = Scenario::from_ron(&text).unwrap().check().unwrap_err();
        assert_eq!(e.to_string(), message);
        let row = text.lines().position(|l| l.contains("forces:")).unwrap() + 1;
        assert_eq!(
            formation::source::locate(&text, &e),
            Some((row, column)),
            "{fy}"
        );
    }
}

#[test]
fn a_run_reports_its_field_solve_and_then_its_integration() {
    use formation::run::{Progress, run_with_progress};
    let mut s = load("s2-saddle.ron");
    s.horizon = 0.5;
    let mut seen = Vec::new();
    let r = run_with_progress(&s, |p| seen.push(p)).unwrap();
    let field = r.field.as_ref().unwrap();
    // Every cycle of the field's solve, one by one, before the first step.
    let cycles: Vec<usize> = seen
        .iter()
        .map_while(|p| match p {
            Progress::Field(report) => Some(report.iterations),
            Progress::Time(_) => None,
        })
        .collect();
    assert_eq!(cycles, (1..=field.iterations).collect::<Vec<_>>());
    let times: Vec<f64> = seen[cycles.len()..]
        .iter()
        .map(|p| match p {
            Progress::Time(t) => *t,
            Progress::Field(_) => panic!("a field report after the solve"),
        })
        .collect();
    assert!(times.windows(2).all(|w| w[0] < w[1]), "{times:?}");
    assert!((times.last().unwrap() - 0.5).abs() < 1e-12, "{times:?}");
}
