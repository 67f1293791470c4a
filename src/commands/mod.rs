//! One module per subcommand.

pub mod check;
pub mod derive;
pub mod dot;
pub mod equilibrium;
pub mod fmu;
pub mod formation;
pub mod paper;
pub mod ph;
pub mod simulate;
pub mod sweep;

use std::path::Path;

use bondgraph::equations::Equations;
use bondgraph::model::BondGraph;
use bondgraph::model::file::{locate, text_from_bytes};

use crate::failure::Failure;

/// Reads a text file (model, scenario, sweep), refusing bytes that are not
/// UTF-8 at their place.
pub fn read_text(path: &Path) -> Result<String, Failure> {
    let bytes = std::fs::read(path)
        .map_err(|e| Failure::input(format!("{}: cannot read: {e}", path.display())))?;
    text_from_bytes(bytes).map_err(|e| match e {
        bondgraph::Error::NotUtf8 { line, column, byte } => Failure::input(format!(
            "{}:{line}:{column}: error: byte 0x{byte:02x} is not UTF-8; bondkit reads UTF-8 text",
            path.display()
        )),
        other => Failure::input(format!("{}: {other}", path.display())),
    })
}

/// Reads a model file.
pub fn load(path: &Path) -> Result<(BondGraph, String), Failure> {
    let text = read_text(path)?;
    // Component files a model includes are found next to it.
    let folder = path.parent().unwrap_or(Path::new(""));
    let model =
        BondGraph::from_ron_in(&text, folder).map_err(|e| Failure::model(path, &text, e))?;
    Ok((model, text))
}

/// Reads a model file and derives its equations; returns them with the file's
/// text.
pub fn load_and_derive(path: &Path) -> Result<(Equations, String), Failure> {
    let (equations, _, text) = load_and_derive_model(path)?;
    Ok((equations, text))
}

/// [`load_and_derive`], with the model too.
pub fn load_and_derive_model(path: &Path) -> Result<(Equations, BondGraph, String), Failure> {
    let (model, text) = load(path)?;
    let equations =
        Equations::derive(&model).map_err(|e| Failure::model(path, &text, locate(&text, e)))?;
    Ok((equations, model, text))
}
