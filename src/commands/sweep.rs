//! `bondkit sweep SPEC --out DIR`: run a parameter sweep of a formation scenario
//! (or one shard of it) into a folder; `bondkit sweep merge DIR... --out DIR`:
//! join the shards; `bondkit sweep plot DIR --x … --y … --metric …`: a heat map.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};
use sweep::execute::Options;
use sweep::grid::Grid;
use sweep::{Shard, SpecFile, Sweep, Table};

use crate::failure::Failure;

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Args {
    #[command(subcommand)]
    command: Option<Command>,
    /// The sweep spec (RON): a base scenario and axes (docs/sweeps.md).
    #[arg(required = true)]
    spec: Option<PathBuf>,
    /// Output folder (created if needed); a rerun into it resumes.
    #[arg(long, default_value = "sweep")]
    out: PathBuf,
    /// Points run at once (default: every core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Run only shard K of N (0 <= K < N): every N-th point from K.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
}

#[derive(clap::Subcommand)]
enum Command {
    /// Join the folders of a sweep's shards into one (as an unsharded run writes it).
    Merge {
        /// The shards' folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// The merged folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Draw a heat map of one metric over two axes (SVG or PNG by --out's extension).
    Plot {
        /// The sweep's folder.
        dir: PathBuf,
        /// The axis along x (its name path).
        #[arg(long)]
        x: String,
        /// The axis along y.
        #[arg(long)]
        y: String,
        /// The metric (a column of results.csv).
        #[arg(long)]
        metric: String,
        /// The figure (default DIR/METRIC.svg).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Colour by the logarithm of the metric.
        #[arg(long)]
        log: bool,
        /// The caption (default: the metric's name).
        #[arg(long)]
        title: Option<String>,
    },
}

pub fn run(args: &Args) -> Result<(), Failure> {
    match &args.command {
        Some(Command::Merge { dirs, out }) => merge(dirs, out),
        Some(Command::Plot {
            dir,
            x,
            y,
            metric,
            out,
            log,
            title,
        }) => {
            let out = out
                .clone()
                .unwrap_or_else(|| dir.join(format!("{metric}.svg")));
            let title = title.clone().unwrap_or_else(|| metric.clone());
            plot(
                dir,
                [x, y, metric],
                &out,
                report::heatmap::Options { title, log: *log },
            )
        }
        None => {
            let spec = args.spec.as_deref().expect("clap requires the spec");
            run_sweep(spec, &args.out, args.jobs, args.shard.as_deref())
        }
    }
}

fn failure(e: sweep::Error) -> Failure {
    Failure::input(format!("error: {e}"))
}

/// Reads a spec file and its base scenario, with `file:line:column` on errors.
fn load(path: &Path) -> Result<Sweep, Failure> {
    let text = super::read_text(path)?;
    let at = |e: &sweep::Error| match sweep::spec::locate(&text, e) {
        Some((line, column)) => {
            let message = match e {
                sweep::Error::Ron { message, .. } => message.clone(),
                other => other.to_string(),
            };
            Failure::at(path, &text, line, column, &message)
        }
        None => Failure::input(format!("{}: error: {e}", path.display())),
    };
    let spec = SpecFile::from_ron(&text).map_err(|e| at(&e))?;
    let base_path = path.parent().unwrap_or(Path::new(".")).join(&spec.base);
    let base = super::formation::load(&base_path)?;
    Sweep::new(&spec, &base).map_err(|e| at(&e))
}

fn run_sweep(
    path: &Path,
    out: &Path,
    jobs: Option<usize>,
    shard: Option<&str>,
) -> Result<(), Failure> {
    let shard: Shard = match shard {
        Some(text) => text.parse().map_err(failure)?,
        None => Shard::WHOLE,
    };
    if jobs == Some(0) {
        return Err(Failure::input("--jobs must be at least 1".to_string()));
    }
    crate::output::distinct_files(&[path], &[("--out", out)])?;
    let sweep = load(path)?;
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} points, {eta} left")
            .expect("a valid template"),
    );
    let result = sweep::execute::run(&sweep, out, Options { shard, jobs }, |done, todo| {
        bar.set_length(todo as u64);
        bar.set_position(done as u64);
    });
    bar.finish_and_clear();
    let report = result.map_err(failure)?;
    let mut text = format!(
        "{}: {} points, shard {shard}: {} of them, {} already in {}\n",
        path.display(),
        sweep.len(),
        report.points,
        report.skipped,
        out.display()
    );
    let counts: Vec<String> = report
        .statuses
        .iter()
        .map(|(status, n)| format!("{status} {n}"))
        .collect();
    let _ = writeln!(text, "  {}", counts.join(", "));
    for f in &report.files {
        let _ = writeln!(text, "  wrote {}", f.display());
    }
    crate::output::stdout(&text)
}

fn merge(dirs: &[PathBuf], out: &Path) -> Result<(), Failure> {
    let merged = sweep::merge::merge(dirs, out).map_err(failure)?;
    let mut text = format!("merged {} folders: {} points\n", dirs.len(), merged.points);
    for f in &merged.files {
        let _ = writeln!(text, "  wrote {}", f.display());
    }
    crate::output::stdout(&text)
}

fn plot(
    dir: &Path,
    [x, y, metric]: [&String; 3],
    out: &Path,
    options: report::heatmap::Options,
) -> Result<(), Failure> {
    let results = dir.join(sweep::folder::RESULTS_CSV);
    crate::output::distinct_files(&[&results], &[("--out", out)])?;
    let table = Table::read(&results).map_err(failure)?;
    let grid = Grid::of(&table, x, y, metric).map_err(failure)?;
    report::heatmap::heatmap(&grid, &options, out)
        .map_err(|e| Failure::input(format!("error: {e}")))?;
    crate::output::stdout(&format!("wrote {}\n", out.display()))
}
