//! `bondkit dot FILE [--svg OUT] [--engine builtin|graphviz]`: Graphviz DOT with
//! causal strokes, or an SVG drawn in Rust ([`svg`]) or by Graphviz's `dot`.

mod svg;

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

use bondgraph::causality::Causality;
use bondgraph::dot::to_dot;
use bondgraph::model::file::locate;

use crate::failure::Failure;

#[derive(clap::Args)]
pub struct Args {
    /// The model file (RON).
    file: PathBuf,
    /// Write an SVG drawing instead of printing DOT.
    #[arg(long)]
    svg: Option<PathBuf>,
    /// What draws the SVG: the built-in renderer, or Graphviz's `dot` (needs
    /// graphviz installed).
    #[arg(long, value_enum, default_value_t = Engine::Builtin, requires = "svg")]
    engine: Engine,
}

/// The SVG renderers.
#[derive(Clone, Copy, clap::ValueEnum)]
enum Engine {
    /// Layered layout and bond-graph notation drawn in Rust, no external program.
    Builtin,
    /// Graphviz's `dot` on the DOT output.
    Graphviz,
}

pub fn run(args: &Args) -> Result<(), Failure> {
    let (model, text) = super::load(&args.file)?;
    model
        .validate()
        .map_err(|e| Failure::model(&args.file, &text, locate(&text, e)))?;
    let causality = Causality::assign(&model);
    // A well-posed model's laws are checked by deriving it (an ill-posed one is
    // still drawn: its picture shows where the conflict is).
    if causality.is_well_posed() {
        bondgraph::equations::Equations::derive(&model)
            .map_err(|e| Failure::model(&args.file, &text, locate(&text, e)))?;
    }
    match (&args.svg, args.engine) {
        (None, _) => crate::output::stdout(&to_dot(&model, &causality)),
        (Some(out), Engine::Builtin) => std::fs::write(out, svg::render(&model, &causality))
            .map_err(|e| Failure::input(format!("{}: cannot write: {e}", out.display()))),
        (Some(out), Engine::Graphviz) => graphviz_svg(&to_dot(&model, &causality), out),
    }
}

fn graphviz_svg(dot: &str, out: &PathBuf) -> Result<(), Failure> {
    let mut child = Command::new("dot")
        .args(["-Tsvg", "-o"])
        .arg(out)
        .stdin(Stdio::piped())
        .spawn()
        .map_err(|e| {
            Failure::input(format!(
                "cannot run Graphviz `dot` ({e}); install graphviz (apt-get install graphviz) or use `--engine builtin`"
            ))
        })?;
    child
        .stdin
        .take()
        .expect("stdin is piped")
        .write_all(dot.as_bytes())
        .map_err(|e| Failure::input(format!("writing to dot: {e}")))?;
    let status = child
        .wait()
        .map_err(|e| Failure::input(format!("dot: {e}")))?;
    if status.success() {
        Ok(())
    } else {
        Err(Failure::input(format!("dot failed with {status}")))
    }
}
