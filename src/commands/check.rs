//! `bondkit check FILE`: the causality report.

use std::fmt::Write;
use std::path::PathBuf;

use bondgraph::causality::Causality;
use bondgraph::model::file::locate;

use crate::failure::Failure;

#[derive(clap::Args)]
pub struct Args {
    /// The model file (RON).
    file: PathBuf,
}

pub fn run(args: &Args) -> Result<(), Failure> {
    let (model, text) = super::load(&args.file)?;
    model
        .validate()
        .map_err(|e| Failure::model(&args.file, &text, locate(&text, e)))?;
    let causality = Causality::assign(&model);
    let name = |id: bondgraph::model::ElementId| model.element(id).name.as_str();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "model {}: {} elements, {} bonds",
        model.name(),
        model.element_count(),
        model.bond_count()
    );
    let _ = writeln!(out, "bond        from -> to            effort set by");
    for (id, bond) in model.bonds() {
        let (from, to) = model.bond_ends(id);
        let setter = model.bond_end(id, causality.effort_by(id));
        let _ = writeln!(
            out,
            "{:<11} {:<20} {}{}",
            bond.name,
            format!("{} -> {}", name(from), name(to)),
            name(setter),
            if causality.arbitrary.contains(&id) {
                " (arbitrary)"
            } else {
                ""
            }
        );
    }
    let list = |ids: &[bondgraph::model::ElementId]| {
        if ids.is_empty() {
            "none".to_string()
        } else {
            ids.iter().map(|&i| name(i)).collect::<Vec<_>>().join(", ")
        }
    };
    let _ = writeln!(out, "derivative causality: {}", list(&causality.derivative));
    if causality.algebraic_loops.is_empty() {
        let _ = writeln!(out, "algebraic loops: none");
    }
    for l in &causality.algebraic_loops {
        let _ = writeln!(out, "algebraic loop through: {}", list(&l.elements));
    }
    #[allow(clippy::print_stdout)] // the command's output
    {
        print!("{out}");
    }
    if causality.is_well_posed() {
        return Ok(());
    }
    let conflicts = bondgraph::equations::Equations::derive(&model)
        .err()
        .map(|e| locate(&text, e));
    match conflicts {
        Some(e) => Err(Failure::model(&args.file, &text, e)),
        None => Err(Failure::input("ill-posed model".into())),
    }
}
