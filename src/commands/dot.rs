//! `bondkit dot FILE [--svg OUT]`: Graphviz output with causal strokes.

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
    /// Also render an SVG with Graphviz's `dot` (needs graphviz installed).
    #[arg(long)]
    svg: Option<PathBuf>,
}

pub fn run(args: &Args) -> Result<(), Failure> {
    let (model, text) = super::load(&args.file)?;
    model
        .validate()
        .map_err(|e| Failure::model(&args.file, &text, locate(&text, e)))?;
    let causality = Causality::assign(&model);
    let dot = to_dot(&model, &causality);
    match &args.svg {
        None => {
            #[allow(clippy::print_stdout)] // the command's output
            {
                print!("{dot}");
            }
            Ok(())
        }
        Some(out) => render_svg(&dot, out),
    }
}

fn render_svg(dot: &str, out: &PathBuf) -> Result<(), Failure> {
    let mut child = Command::new("dot")
        .args(["-Tsvg", "-o"])
        .arg(out)
        .stdin(Stdio::piped())
        .spawn()
        .map_err(|e| {
            Failure::input(format!(
                "cannot run Graphviz `dot` ({e}); install graphviz (apt-get install graphviz) or use the DOT output"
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
