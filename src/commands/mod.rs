//! One module per subcommand.

pub mod check;
pub mod derive;
pub mod dot;
pub mod equilibrium;
pub mod formation;
pub mod paper;
pub mod simulate;
pub mod sweep;

use std::path::Path;

use bondgraph::equations::Equations;
use bondgraph::model::BondGraph;
use bondgraph::model::file::locate;

use crate::failure::Failure;

/// Reads a model file.
pub fn load(path: &Path) -> Result<(BondGraph, String), Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::input(format!("{}: cannot read: {e}", path.display())))?;
    let model = BondGraph::from_ron(&text).map_err(|e| Failure::model(path, &text, e))?;
    Ok((model, text))
}

/// Reads a model file and derives its equations; returns them with the file's
/// text.
pub fn load_and_derive(path: &Path) -> Result<(Equations, String), Failure> {
    let (model, text) = load(path)?;
    let equations =
        Equations::derive(&model).map_err(|e| Failure::model(path, &text, locate(&text, e)))?;
    Ok((equations, text))
}
