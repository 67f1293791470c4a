//! Sweeps end to end in the library: name paths on the real scenario format,
//! the points of a spec, shards, the folder (resume, another sweep's folder),
//! merging, and the tables read back (CSV and Parquet).

#![allow(
    clippy::float_cmp,
    reason = "values set through a path read back exactly"
)]

use std::path::{Path, PathBuf};

use formation::obstacle::Obstacle;
use formation::scenario::{FormationSpec, MethodSpec, Scenario};
use proptest::prelude::*;
use sweep::execute::{Options, run};
use sweep::folder::{MANIFEST, RESULTS_CSV};
use sweep::{Error, Shard, SpecFile, Sweep, Table};

fn scenario(name: &str) -> Scenario {
    let path = format!(
        "{}/../../scenarios/paper/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    Scenario::from_ron(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn sweep_of(text: &str, base: &Scenario) -> Result<Sweep, Error> {
    Sweep::new(&SpecFile::from_ron(text)?, base)
}

/// A fresh folder under the system's temporary folder.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sweep-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn paths_reach_every_kind_of_field() {
    let s1 = scenario("s1.ron");
    let sweep = sweep_of(
        r#"Sweep(base: "s1.ron", axes: [
            (path: "formation.gains[1].k", values: List([150.5])),
            (path: "friction", values: List([2.25])),
            (path: "obstacles[0].center", values: List([(6.0, -1.5)])),
            (path: "formation.levels", values: List([5])),
            (path: "solver.method", values: List(["Rodas4"])),
            (path: "avoidance.mu", values: List([0.25])),
        ])"#,
        &s1,
    )
    .unwrap();
    let s = sweep.scenario(0).unwrap();
    let FormationSpec::Pyramid { levels, gains, .. } = &s.formation else {
        panic!("S1 is a pyramid")
    };
    assert_eq!((*levels, gains[1].k, gains[0].k), (5, 150.5, 20.0));
    assert_eq!(s.friction, 2.25);
    assert_eq!(s.obstacles[0].center, [6.0, -1.5]);
    assert_eq!(s.solver.method, MethodSpec::Rodas4);
    assert_eq!(s.avoidance.unwrap().mu, 0.25);
    // Nothing else changed: put the swept values back and it is S1 again.
    let mut back = s.clone();
    back.friction = s1.friction;
    back.obstacles = s1.obstacles.clone();
    back.solver = s1.solver;
    back.avoidance = s1.avoidance;
    back.formation = s1.formation.clone();
    assert_eq!(back, s1);

    // A field's law, in strategy 2's scenario.
    let s2 = scenario("s2.ron");
    let sweep = sweep_of(
        r#"Sweep(base: "s2.ron", axes: [(path: "field.law.gain", values: List([2e4]))])"#,
        &s2,
    )
    .unwrap();
    let law = sweep.scenario(0).unwrap().field.unwrap().law;
    assert_eq!(
        law,
        formation::field_spec::FieldLaw::Saturated {
            gain: 2e4,
            max_force: 10.0
        }
    );
}

#[test]
fn bad_paths_and_values_are_named_at_their_place_in_the_spec() {
    let s1 = scenario("s1.ron");
    let text = "Sweep(\n    base: \"s1.ron\",\n    axes: [\n        (path: \"friction\", values: List([1])),\n        (path: \"formation.gains[2].k\", values: List([1])),\n    ],\n)";
    let e = sweep_of(text, &s1).unwrap_err();
    assert_eq!(
        e.to_string(),
        "name path `formation.gains[2].k`: `formation.gains` has 2 entries, so no index 2"
    );
    // Line 5, the column of the path's first letter (after the quote).
    assert_eq!(sweep::spec::locate(text, &e), Some((5, 17)));

    let text =
        "Sweep(base: \"s1.ron\", axes: [(path: \"formation.levels\", values: List([2, 2.5]))])";
    let e = sweep_of(text, &s1).unwrap_err();
    let Error::BadValue {
        path,
        value,
        message,
    } = &e
    else {
        panic!("{e:?}")
    };
    assert_eq!((path.as_str(), value.as_str()), ("formation.levels", "2.5"));
    assert!(message.contains("expected u32"), "{message}");
    assert_eq!(sweep::spec::locate(text, &e), Some((1, 38)));

    for (path, says) in [
        ("frction", "the scenario has no field `frction`"),
        ("field.law.gain", "`field` is empty in the base scenario"),
        (
            "obstacles[0].center.x",
            "`obstacles[0].center` is a list, which has no field `x`",
        ),
        ("formation..levels", "expected a field name at character 11"),
    ] {
        let text =
            format!("Sweep(base: \"s1.ron\", axes: [(path: \"{path}\", values: List([1]))])");
        let e = sweep_of(&text, &s1).unwrap_err().to_string();
        assert!(e.contains(says), "{path}: {e}");
    }
    // A value of the wrong shape for a point, and one in `set`.
    let text =
        r#"Sweep(base: "s1.ron", axes: [(path: "obstacles[0].center", values: List([3.0]))])"#;
    assert!(matches!(sweep_of(text, &s1), Err(Error::BadValue { .. })));
    let text = r#"Sweep(base: "s1.ron", set: {"horizon": "long"}, axes: [])"#;
    assert!(matches!(sweep_of(text, &s1), Err(Error::BadValue { .. })));
    // RON that does not parse: the reader's own line and column.
    let e = SpecFile::from_ron("Sweep(base: \"s1.ron\",\n  axes: [(path: 1)])").unwrap_err();
    assert!(matches!(e, Error::Ron { line: 2, .. }), "{e:?}");
}

#[test]
fn points_are_every_combination_last_axis_fastest() {
    let s1 = scenario("s1.ron");
    let sweep = sweep_of(
        r#"Sweep(base: "s1.ron", set: {"horizon": 3.0}, axes: [
            (path: "mass", values: List([1, 2])),
            (path: "friction", values: Linear(from: 0.5, to: 1.5, count: 3)),
        ])"#,
        &s1,
    )
    .unwrap();
    assert_eq!(sweep.len(), 6);
    let pairs: Vec<(f64, f64)> = (0..6)
        .map(|p| {
            let s = sweep.scenario(p).unwrap();
            assert_eq!(s.horizon, 3.0, "`set` applies to every point");
            (s.mass, s.friction)
        })
        .collect();
    assert_eq!(
        pairs,
        [
            (1.0, 0.5),
            (1.0, 1.0),
            (1.0, 1.5),
            (2.0, 0.5),
            (2.0, 1.0),
            (2.0, 1.5)
        ]
    );
}

proptest! {
    #[test]
    fn shards_cover_every_point_once(points in 0usize..500, count in 1usize..40) {
        let mut seen = vec![0; points];
        for index in 0..count {
            let shard = Shard { index, count };
            let mine: Vec<usize> = shard.points(points).collect();
            // Deterministic: the same shard gives the same points.
            prop_assert_eq!(&mine, &shard.points(points).collect::<Vec<_>>());
            for p in mine {
                prop_assert!(shard.contains(p));
                seen[p] += 1;
            }
        }
        prop_assert!(seen.iter().all(|&n| n == 1));
    }
}

#[test]
fn shards_parse_and_refuse_what_is_not_one() {
    assert_eq!(
        "2/5".parse::<Shard>().unwrap(),
        Shard { index: 2, count: 5 }
    );
    for bad in ["5/5", "1/0", "a/2", "3", "-1/2"] {
        assert!(bad.parse::<Shard>().is_err(), "{bad}");
    }
}

/// The small sweep of the folder tests: S1 for 2 s at two frictions, with the
/// obstacle where it belongs and on the leader's start (an invalid point).
fn small_sweep() -> Sweep {
    sweep_of(
        r#"Sweep(base: "s1.ron", set: {"horizon": 2.0, "output_step": 0.1}, axes: [
            (path: "obstacles[0].center", values: List([(3.5, 3.5), (1.0, 1.0)])),
            (path: "friction", values: List([1, 4.5])),
        ])"#,
        &scenario("s1.ron"),
    )
    .unwrap()
}

fn results(dir: &Path) -> String {
    std::fs::read_to_string(dir.join(RESULTS_CSV)).unwrap()
}

#[test]
fn a_sweep_runs_resumes_and_its_shards_merge_to_the_whole() {
    let sweep = small_sweep();
    let whole = folder("whole");
    let report = run(&sweep, &whole, Options::default(), |_, _| {}).unwrap();
    assert_eq!((report.points, report.skipped), (4, 0));
    let table = Table::read(&whole.join(RESULTS_CSV)).unwrap();
    assert_eq!(table.rows.len(), 4);

    // Each row holds its values, and the metrics of the run of its scenario.
    let col = |name: &str| table.column(name).unwrap();
    for (p, row) in table.rows.iter().enumerate() {
        assert_eq!(Table::point(row), Some(p));
        let s = sweep.scenario(p).unwrap();
        assert_eq!(row[col("friction")], s.friction.to_string());
        let center = if p < 2 { "[3.5,3.5]" } else { "[1.0,1.0]" };
        assert_eq!(row[col("obstacles[0].center")], center);
        if p < 2 {
            let run = formation::run::run(&s).unwrap();
            let m = formation::Metrics::of(&run).unwrap();
            assert_eq!(row[col("status")], "ok");
            assert_eq!(
                row[col("final_shape_error")],
                m.final_shape_error.to_string()
            );
            assert_eq!(
                row[col("min_clearance")],
                m.min_clearance.unwrap().to_string()
            );
            assert_eq!(row[col("steps")], run.stats.steps.to_string());
            assert_eq!(row[col("robots")], "6");
            // The cascade's bound for S1's stiffest links, by hand: √(20² + 2·200·1.5) − 20.
            let bound: f64 = row[col("string_stable_friction")].parse().unwrap();
            assert!((bound - (1000f64.sqrt() - 20.0)).abs() < 1e-12);
        } else {
            // The leader starts at (1, 1), inside the square.
            assert_eq!(row[col("status")], "invalid");
            assert!(row[col("message")].contains("starts inside obstacle 0"));
            assert_eq!(row[col("final_shape_error")], "");
        }
    }

    // Resume: keep one row and half of another, as an interrupted run leaves them.
    let full = results(&whole);
    let lines: Vec<&str> = full.lines().collect();
    let cut = format!("{}\n{}\n{}", lines[0], lines[3], &lines[1][..10]);
    std::fs::write(whole.join(RESULTS_CSV), cut).unwrap();
    let report = run(&sweep, &whole, Options::default(), |_, _| {}).unwrap();
    assert_eq!((report.points, report.skipped), (4, 1));
    assert_eq!(results(&whole), full);
    // A run with nothing left to do changes nothing.
    let report = run(
        &sweep,
        &whole,
        Options {
            jobs: Some(1),
            ..Options::default()
        },
        |_, _| {},
    )
    .unwrap();
    assert_eq!(report.skipped, 4);
    assert_eq!(results(&whole), full);

    // Three shards, one job each, merged: the unsharded results, byte for byte.
    let shards: Vec<PathBuf> = (0..3)
        .map(|k| {
            let dir = folder(&format!("shard{k}"));
            let options = Options {
                shard: Shard { index: k, count: 3 },
                jobs: Some(1),
            };
            let report = run(&sweep, &dir, options, |_, _| {}).unwrap();
            assert_eq!(report.points, [2, 1, 1][k]);
            dir
        })
        .collect();
    let merged = folder("merged");
    let m = sweep::merge::merge(&shards, &merged).unwrap();
    assert_eq!(m.points, 4);
    assert_eq!(results(&merged), full);
    let manifest = |d: &Path| std::fs::read_to_string(d.join(MANIFEST)).unwrap();
    assert_eq!(manifest(&merged), manifest(&whole));
    #[cfg(feature = "parquet")]
    assert_eq!(parquet_table(&merged), parquet_table(&whole));

    // Two shards leave a point out, and say which.
    let e = sweep::merge::merge(&shards[..2], &folder("partial")).unwrap_err();
    assert!(
        e.to_string()
            .contains("1 of the sweep's 4 points are in none of the folders: 2"),
        "{e}"
    );
    // A shard folder is not another shard's, nor another sweep's.
    let options = Options {
        shard: Shard { index: 1, count: 3 },
        jobs: Some(1),
    };
    let e = run(&sweep, &shards[0], options, |_, _| {}).unwrap_err();
    assert!(
        e.to_string()
            .contains("holds shard 0/3 of this sweep, not 1/3"),
        "{e}"
    );
    let other = sweep_of(
        r#"Sweep(base: "s1.ron", axes: [(path: "friction", values: List([1]))])"#,
        &scenario("s1.ron"),
    )
    .unwrap();
    let e = run(&other, &whole, Options::default(), |_, _| {}).unwrap_err();
    assert!(
        e.to_string().contains("holds the results of another sweep"),
        "{e}"
    );
    assert_eq!(results(&whole), full, "nothing was overwritten");
    for d in shards.iter().chain([&whole, &merged]) {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn a_results_file_the_folder_did_not_make_is_left_alone() {
    let dir = folder("foreign");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(RESULTS_CSV), "mine\n").unwrap();
    let e = run(&small_sweep(), &dir, Options::default(), |_, _| {}).unwrap_err();
    assert!(
        e.to_string().contains("that no sweep.json describes"),
        "{e}"
    );
    assert_eq!(results(&dir), "mine\n");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The Parquet file of a folder read back: per column its name, its physical
/// type and its cells as text (nulls empty), to compare with the CSV.
#[cfg(feature = "parquet")]
fn parquet_table(dir: &Path) -> Vec<(String, String, Vec<String>)> {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;
    let file = std::fs::File::open(dir.join(sweep::folder::RESULTS_PARQUET)).unwrap();
    let reader = SerializedFileReader::new(file).unwrap();
    let schema = reader.metadata().file_metadata().schema_descr_ptr();
    let mut columns: Vec<(String, String, Vec<String>)> = schema
        .columns()
        .iter()
        .map(|c| {
            (
                c.name().to_string(),
                format!("{}", c.physical_type()),
                vec![],
            )
        })
        .collect();
    for row in reader.get_row_iter(None).unwrap() {
        for (c, (_, field)) in row.unwrap().get_column_iter().enumerate() {
            columns[c].2.push(match field {
                Field::Null => String::new(),
                Field::Long(v) => v.to_string(),
                Field::Double(v) => v.to_string(),
                Field::Str(v) => v.clone(),
                other => panic!("unexpected cell {other:?}"),
            });
        }
    }
    columns
}

#[cfg(feature = "parquet")]
#[test]
fn the_parquet_file_holds_the_csv_cells_with_types() {
    let dir = folder("parquet");
    let sweep = small_sweep();
    run(&sweep, &dir, Options::default(), |_, _| {}).unwrap();
    let csv = Table::read(&dir.join(RESULTS_CSV)).unwrap();
    let columns = parquet_table(&dir);
    assert_eq!(columns.len(), csv.columns.len());
    for (c, (name, kind, cells)) in columns.iter().enumerate() {
        assert_eq!(name, &csv.columns[c]);
        let expected = match name.as_str() {
            "point" | "robots" | "states" | "steps" => "INT64",
            "status" | "message" | "obstacles[0].center" => "BYTE_ARRAY",
            // `friction` takes 1 and 4.5: reals.
            _ => "DOUBLE",
        };
        assert_eq!(kind, expected, "{name}");
        let from_csv: Vec<&str> = csv.rows.iter().map(|r| r[c].as_str()).collect();
        assert_eq!(cells, &from_csv, "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn obstacles_are_swept_as_two_coordinates() {
    // The second study's axes: the centre's x and y each over a range.
    let s1 = scenario("s1.ron");
    let sweep = sweep_of(
        r#"Sweep(base: "s1.ron", axes: [
            (path: "obstacles[0].center[0]", values: Linear(from: 0.25, to: 9.75, count: 20)),
            (path: "obstacles[0].center[1]", values: Linear(from: 0.25, to: 9.75, count: 20)),
        ])"#,
        &s1,
    )
    .unwrap();
    assert_eq!(sweep.len(), 400);
    let o: Obstacle = sweep.scenario(21).unwrap().obstacles[0];
    // Point 21 is the second x and the second y: 0.25 + 9.5/19 = 0.75.
    assert_eq!(o.center, [0.75, 0.75]);
}
