//! Graphviz DOT output of a bond graph with half-arrows and causal strokes.

use std::fmt::Write;

use crate::causality::Causality;
use crate::model::{BondGraph, End};

/// DOT text: elements as nodes labelled `TYPE:name`, bonds as edges with a half
/// arrow at the head (power direction) and a causal stroke (`tee`) at the end the
/// effort acts on, the end opposite to the one that sets it.
pub fn to_dot(graph: &BondGraph, causality: &Causality) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "digraph \"{}\" {{", escape(graph.name()));
    let _ = writeln!(
        s,
        "  rankdir=LR;\n  node [shape=plaintext, fontname=\"Helvetica\"];"
    );
    for (id, el) in graph.elements() {
        let label = match el.kind.type_name() {
            "0" | "1" => el.kind.type_name().to_string(),
            t => format!("{t}:{}", el.name),
        };
        let _ = writeln!(
            s,
            "  n{} [label=\"{}\", tooltip=\"{}\"];",
            id.index(),
            escape(&label),
            escape(&el.name)
        );
    }
    for (id, bond) in graph.bonds() {
        let (a, b) = graph.bond_ends(id);
        let (head, tail) = match causality.effort_by(id) {
            End::From => ("teelnormal", "none"),
            End::To => ("lnormal", "tee"),
        };
        let _ = writeln!(
            s,
            "  n{} -> n{} [label=\"{}\", dir=both, arrowhead={head}, arrowtail={tail}];",
            a.index(),
            b.index(),
            escape(&bond.name)
        );
    }
    s.push_str("}\n");
    s
}

fn escape(text: &str) -> String {
    text.replace('\\', "\\\\").replace('"', "\\\"")
}
