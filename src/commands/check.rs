//! `bondkit check FILE`: the causality report.

use std::fmt::Write;
use std::path::PathBuf;

use bondgraph::causality::Causality;
use bondgraph::model::file::locate;
use bondgraph::model::{BondId, ElementId};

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
    let name = |id: ElementId| model.element(id).name.as_str();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "model {}: {} elements, {} bonds",
        model.name(),
        model.element_count(),
        model.bond_count()
    );
    // The bonds of each conflict: the one where the demands met, and those
    // from its element to the elements whose demands collided.
    let mut conflicts: Vec<(BondId, ElementId)> = Vec::new();
    for c in &causality.conflicts {
        conflicts.push((c.bond, c.at));
        for &(bond, _) in model.bonds_at(c.at) {
            let (from, to) = model.bond_ends(bond);
            let other = if from == c.at { to } else { from };
            if c.involved.contains(&other) {
                conflicts.push((bond, c.at));
            }
        }
    }
    let rows: Vec<[String; 4]> = model
        .bonds()
        .map(|(id, bond)| {
            let (from, to) = model.bond_ends(id);
            let setter = model.bond_end(id, causality.effort_by(id));
            let mut notes: Vec<String> = Vec::new();
            if let Some(&(_, at)) = conflicts.iter().find(|(b, _)| *b == id) {
                notes.push(format!("! conflict at `{}`", name(at)));
            }
            if causality.arbitrary.contains(&id) {
                notes.push("(arbitrary)".to_string());
            }
            [
                bond.name.clone(),
                format!("{} -> {}", name(from), name(to)),
                name(setter).to_string(),
                notes.join(" "),
            ]
        })
        .collect();
    let header = ["bond", "from -> to", "effort set by", ""].map(String::from);
    let width = |column: usize| {
        std::iter::once(&header)
            .chain(&rows)
            .map(|row| row[column].chars().count())
            .max()
            .unwrap_or(0)
    };
    let widths = [width(0), width(1), width(2)];
    for row in std::iter::once(&header).chain(&rows) {
        let line = format!(
            "{:<w0$}  {:<w1$}  {:<w2$}  {}",
            row[0],
            row[1],
            row[2],
            row[3],
            w0 = widths[0],
            w1 = widths[1],
            w2 = widths[2]
        );
        let _ = writeln!(out, "{}", line.trim_end());
    }
    let list = |ids: &[ElementId]| {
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
    crate::output::stdout(&out)?;
    // Deriving checks what the table cannot show: every law parses and names
    // what exists, and the conflicts are named.
    match bondgraph::equations::Equations::derive(&model) {
        Err(e) => Err(Failure::model(&args.file, &text, locate(&text, e))),
        Ok(_) if causality.is_well_posed() => Ok(()),
        Ok(_) => Err(Failure::input("ill-posed model".into())),
    }
}
