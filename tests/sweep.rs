//! `bondkit sweep` as a user (or a batch system) runs it: shards as separate
//! processes running at once, their merge against the unsharded run, the heat
//! map, and the errors of a bad spec at their place. This is also the test of
//! the shard and merge path without Slurm (tests/slurm/run.sh has Slurm).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bondkit() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_bondkit"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn run(args: &[&str]) -> Output {
    bondkit().args(args).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bondkit-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

const SMALL: &str = "examples/sweeps/small.ron";

#[test]
fn shards_run_as_background_processes_merge_to_the_unsharded_run() {
    let work = folder("shards");
    let whole = work.join("whole");
    let o = run(&[
        "sweep",
        SMALL,
        "--out",
        whole.to_str().unwrap(),
        "--jobs",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary = String::from_utf8_lossy(&o.stdout);
    assert!(
        summary.contains("6 points, shard 0/1: 6 of them, 0 already in"),
        "{summary}"
    );

    // Three shards at once, as an array job's tasks would run.
    let children: Vec<_> = (0..3)
        .map(|k| {
            let out = work.join(format!("shard-{k}"));
            bondkit()
                .args([
                    "sweep",
                    SMALL,
                    "--out",
                    out.to_str().unwrap(),
                    "--jobs",
                    "1",
                ])
                .args(["--shard", &format!("{k}/3")])
                .stdout(std::process::Stdio::null())
                .spawn()
                .expect("the binary starts")
        })
        .collect();
    for mut child in children {
        assert!(child.wait().unwrap().success());
    }
    let merged = work.join("merged");
    let mut args = vec!["sweep", "merge"];
    let shards: Vec<String> = (0..3)
        .map(|k| {
            work.join(format!("shard-{k}"))
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    args.extend(shards.iter().map(String::as_str));
    args.extend(["--out", merged.to_str().unwrap()]);
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    for file in ["results.csv", "results.parquet", "sweep.json"] {
        assert_eq!(read(&merged.join(file)), read(&whole.join(file)), "{file}");
    }
    // The shards together hold every point once: 2 + 2 + 2 rows.
    let rows = |d: &Path| {
        String::from_utf8(read(&d.join("results.csv")))
            .unwrap()
            .lines()
            .count()
            - 1
    };
    assert_eq!(
        (0..3)
            .map(|k| rows(&work.join(format!("shard-{k}"))))
            .sum::<usize>(),
        6
    );

    // A heat map of the merged results, as SVG and PNG.
    for ext in ["svg", "png"] {
        let figure = work.join(format!("map.{ext}"));
        let o = run(&[
            "sweep",
            "plot",
            merged.to_str().unwrap(),
            "--x",
            "friction",
            "--y",
            "formation.gains[1].k",
            "--metric",
            "final_shape_error",
            "--log",
            "--out",
            figure.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let bytes = read(&figure);
        match ext {
            "png" => assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n"),
            _ => {
                let svg = String::from_utf8(bytes).unwrap();
                // Six cells and the colour bar's strips, the axes' names.
                assert!(
                    svg.matches("<rect").count() >= 6 + 100,
                    "too few rectangles"
                );
                assert!(svg.contains("formation.gains[1].k") && svg.contains("friction"));
            }
        }
    }
    std::fs::remove_dir_all(&work).unwrap();
}

#[test]
fn a_bad_path_in_a_spec_exits_1_at_its_place() {
    let work = folder("bad");
    std::fs::create_dir_all(&work).unwrap();
    let spec = work.join("bad.ron");
    let base = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/paper/s1.ron");
    std::fs::write(
        &spec,
        format!(
            "Sweep(\n    base: \"{base}\",\n    axes: [(path: \"formation.gain[1].k\", values: List([1]))],\n)\n"
        ),
    )
    .unwrap();
    let o = run(&[
        "sweep",
        spec.to_str().unwrap(),
        "--out",
        work.join("out").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains(&format!(
            "{}:3:20: error: name path `formation.gain[1].k`: `formation` has no field `gain`",
            spec.display()
        )),
        "{e}"
    );
    assert!(
        e.contains("3 |     axes: [(path: \"formation.gain[1].k\""),
        "{e}"
    );
    assert!(
        !work.join("out").exists(),
        "nothing is written for a bad spec"
    );
    let o = run(&["sweep", SMALL, "--shard", "3/3"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("shard `3/3`: K must be below N"),
        "{}",
        stderr(&o)
    );
    std::fs::remove_dir_all(&work).unwrap();
}
