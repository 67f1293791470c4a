//! `bondkit paper --out DIR`: the whole reproduction — every scenario of
//! `scenarios/paper/` into `DIR/NAME/`, and `DIR/report.md`.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use report::paper::{
    Entry, figure_21_eigenvalues, figure_21_study, interpolation_pairs, interpolation_section,
    paper_figures, report_markdown, reproduce, scenario_files,
};

use crate::failure::Failure;

#[derive(clap::Args)]
pub struct Args {
    /// Output folder (created if needed).
    #[arg(long, default_value = "paper")]
    out: PathBuf,
    /// Folder of scenario files to run.
    #[arg(long, default_value = "scenarios/paper")]
    scenarios: PathBuf,
}

pub fn run(args: &Args) -> Result<(), Failure> {
    let clock = Instant::now();
    let files = scenario_files(&args.scenarios).map_err(|e| {
        Failure::input(format!(
            "{e} (run from the repository's top folder, or give --scenarios DIR)"
        ))
    })?;
    if files.is_empty() {
        return Err(Failure::input(format!(
            "{}: no .ron scenario files",
            args.scenarios.display()
        )));
    }
    let scenarios = files
        .iter()
        .map(|f| {
            super::formation::load(f).map(|s| {
                (
                    f.file_stem()
                        .unwrap_or_default()
                        .to_string_lossy()
                        .into_owned(),
                    s,
                )
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let bar = ProgressBar::new(scenarios.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} scenarios {msg}")
            .expect("a valid template"),
    );
    // Scenarios are independent: run them on every core, one at a time each.
    let next = AtomicUsize::new(0);
    type Reproduced = Result<(Entry, Vec<PathBuf>), String>;
    let results: Mutex<Vec<(usize, Reproduced)>> = Mutex::new(Vec::new());
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(scenarios.len());
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some((stem, scenario)) = scenarios.get(i) else {
                        break;
                    };
                    let entry =
                        reproduce(stem, scenario, &args.out).map_err(|e| format!("{stem}: {e}"));
                    bar.inc(1);
                    bar.set_message(stem.clone());
                    results.lock().expect("no worker panics").push((i, entry));
                }
            });
        }
    });
    bar.finish_and_clear();
    let mut results = results.into_inner().expect("no worker panics");
    results.sort_by_key(|(i, _)| *i);
    let mut entries = Vec::new();
    // What an earlier run left in the scenarios' folders, as `STEM/NAME`.
    let mut left = Vec::new();
    for (_, r) in results {
        let (entry, files) = r.map_err(Failure::input)?;
        let folder = args.out.join(&entry.stem);
        let stale = crate::output::left_from_earlier(&folder, &files);
        left.extend(stale.into_iter().map(|n| format!("{}/{n}", entry.stem)));
        entries.push(entry);
    }
    let eigen = figure_21_eigenvalues(&entries).map_err(|e| Failure::input(e.to_string()))?;
    let mut written =
        paper_figures(&entries, &args.out).map_err(|e| Failure::input(e.to_string()))?;
    let study = figure_21_study(&entries, workers);
    let pairs = interpolation_pairs(&entries).map_err(|e| Failure::input(e.to_string()))?;
    let seconds = clock.elapsed().as_secs_f64();
    let mut report = report_markdown(&entries, &eigen, &study, seconds);
    report.push_str(&interpolation_section(&pairs));
    let path = args.out.join("report.md");
    std::fs::write(&path, report)
        .map_err(|e| Failure::input(format!("{}: {e}", path.display())))?;
    written.push(path.clone());
    let mut stale = crate::output::left_from_earlier(&args.out, &written);
    stale.append(&mut left);
    let mut summary = String::new();
    for e in &entries {
        let m = &e.metrics;
        let _ = writeln!(
            summary,
            "{:<10} goal error {:.4} m, least clearance {}, closest approach {}, final shape error {:.3} m",
            e.run.scenario.name,
            m.final_goal_error,
            m.min_clearance.map_or("–".into(), |c| format!("{c:.3} m")),
            m.min_pair_distance
                .map_or("–".into(), |d| format!("{d:.3} m")),
            m.final_shape_error
        );
    }
    let _ = writeln!(summary, "wrote {} in {seconds:.1} s", path.display());
    crate::output::stdout(&summary)?;
    crate::output::note_left_from_earlier(&args.out, &stale);
    Ok(())
}
