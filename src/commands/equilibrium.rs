//! `bondkit equilibrium FILE [--format text|json|ron]`: the state at which the
//! model rests.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use bondgraph::equations::Equations;
use bondgraph::symbolic::ExprId;
use serde::Serialize;

use crate::failure::Failure;

#[derive(clap::Args)]
pub struct Args {
    /// The model file (RON).
    file: PathBuf,
    /// Output format: `name = value` lines, a JSON object, or the `initial` map
    /// of a model file.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Format {
    Text,
    Json,
    Ron,
}

pub fn run(args: &Args) -> Result<(), Failure> {
    let (mut eq, _) = super::load_and_derive(&args.file)?;
    let x = initial_state(&args.file, &mut eq, &HashMap::new())?;
    let state: Vec<(&str, f64)> = eq.states.iter().map(|s| s.name.as_str()).zip(x).collect();
    let mut out = String::new();
    match args.format {
        Format::Text => {
            for (name, v) in &state {
                let _ = writeln!(out, "{name} = {v}");
            }
        }
        Format::Json => {
            out = serde_json::to_string_pretty(&InOrder(&state)).expect("plain data serialises");
            out.push('\n');
        }
        Format::Ron => {
            out.push_str("initial: {\n");
            for (name, v) in &state {
                // `{:?}` always writes a float RON reads back exactly (`0.0`, `1e-10`).
                let _ = writeln!(out, "    \"{name}\": {v:?},");
            }
            out.push_str("},\n");
        }
    }
    crate::output::stdout(&out)
}

/// The equilibrium of a model, for a run to start from: inputs held at their
/// values at t = 0 (those of `inputs`, input name → expression of `t`, win over
/// the model's, as with `simulate --input`), Newton's method (for a nonlinear
/// model) started from the model's initial state. What `simulate --initial
/// equilibrium` can call.
pub fn initial_state(
    file: &Path,
    eq: &mut Equations,
    inputs: &HashMap<String, ExprId>,
) -> Result<Vec<f64>, Failure> {
    let guess = eq.initial_state();
    eq.equilibrium(inputs, 0.0, &guess)
        .map_err(|e| Failure::input(format!("{}: {e}", file.display())))
}

/// Name → value pairs as a JSON object in their order (the states').
struct InOrder<'a>(&'a [(&'a str, f64)]);

impl Serialize for InOrder<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_map(self.0.iter().copied())
    }
}
