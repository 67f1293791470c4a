//! Graphviz DOT output of a bond graph with half-arrows and causal strokes.

use std::fmt::Write;

use crate::causality::Causality;
use crate::model::{BondGraph, End};

/// DOT text: elements as nodes labelled `TYPE:name`, bonds as edges with a half
/// arrow at the head (power direction) and a causal stroke (`tee`) at the end the
/// effort acts on, the end opposite to the one that sets it. The elements of
/// each instance of a composed model are drawn in a cluster labelled with the
/// instance's path and component, nested as the instances are.
pub fn to_dot(graph: &BondGraph, causality: &Causality) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "digraph \"{}\" {{", escape(graph.name()));
    let _ = writeln!(
        s,
        "  rankdir=LR;\n  node [shape=plaintext, fontname=\"Helvetica\"];"
    );
    let spans = graph.instance_spans();
    let mut open: Vec<usize> = Vec::new();
    let mut next_span = 0;
    for (id, el) in graph.elements() {
        let i = id.index();
        while open.last().is_some_and(|&k| spans[k].elements.end <= i) {
            open.pop();
            s.push_str(&"  ".repeat(open.len() + 1));
            s.push_str("}\n");
        }
        while let Some(span) = spans.get(next_span).filter(|span| span.elements.start <= i) {
            if !span.elements.is_empty() {
                let _ = writeln!(
                    s,
                    "{}subgraph cluster_{next_span} {{ label=\"{} ({})\"; style=rounded;",
                    "  ".repeat(open.len() + 1),
                    escape(&span.path),
                    escape(&span.component)
                );
                open.push(next_span);
            }
            next_span += 1;
        }
        let label = el.diagram_label();
        let _ = writeln!(
            s,
            "  n{} [label=\"{}\", tooltip=\"{}\"];",
            id.index(),
            escape(&label),
            escape(&el.name)
        );
    }
    while open.pop().is_some() {
        s.push_str(&"  ".repeat(open.len() + 1));
        s.push_str("}\n");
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::BondGraph;

    #[test]
    fn instances_are_nested_clusters() {
        let text = r#"Model(
            name: "m",
            components: [
                (name: "inner", elements: [(name: "c", kind: C(Stiffness("1")))], ports: [(name: "p", element: "c", power: In)]),
                (
                    name: "outer",
                    instances: [(name: "a", component: "inner")],
                    elements: [(name: "j", kind: Zero)],
                    bonds: [(from: "j", to: "a.p")],
                    ports: [(name: "p", element: "j", power: In)],
                ),
            ],
            instances: [(name: "o", component: "outer")],
            elements: [(name: "s", kind: Se(effort: "1"))],
            bonds: [(from: "s", to: "o.p")],
        )"#;
        let g = BondGraph::from_ron(text).unwrap();
        let dot = to_dot(&g, &Causality::assign(&g));
        let at = |needle: &str| {
            dot.find(needle)
                .unwrap_or_else(|| panic!("{needle}: {dot}"))
        };
        // The model's own element first, outside; then o's cluster holding its
        // junction and a's cluster, which holds the C.
        assert!(at("tooltip=\"s\"") < at("label=\"o (outer)\""));
        assert!(at("label=\"o (outer)\"") < at("tooltip=\"o_j\""));
        assert!(at("tooltip=\"o_j\"") < at("label=\"o_a (inner)\""));
        assert!(at("label=\"o_a (inner)\"") < at("tooltip=\"o_a_c\""));
        assert_eq!(dot.matches("subgraph").count(), 2);
        let closing = &dot[at("tooltip=\"o_a_c\"")..at(" -> ")];
        assert_eq!(closing.matches('}').count(), 2, "{dot}");
    }
}
