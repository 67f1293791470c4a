//! The causal order: the dependency graph of the bond variables and signals,
//! its strongly connected components taken inputs first.

use rustc_hash::FxHashMap as HashMap;

use petgraph::algo::TarjanScc;
use petgraph::graph::{DiGraph, NodeIndex};

use super::{Deriver, Node, PerNode};
use crate::causality::Var;
use crate::error::Result;
use crate::model::ElementId;
use symbolic::ExprId;

impl Deriver<'_> {
    /// Computes every bond variable and signal in causal order.
    pub(super) fn compute_variables(&mut self) -> Result<()> {
        let (deps, nodes) = self.dependency_graph();
        // Tarjan yields components in reverse topological order. Kept in one
        // buffer (most components are single nodes), then taken inputs first.
        let (mut flat, mut ends) = (Vec::new(), Vec::new());
        TarjanScc::new().run(&deps, |scc| {
            flat.extend_from_slice(scc);
            ends.push(flat.len());
        });
        for c in (0..ends.len()).rev() {
            let scc = &flat[if c == 0 { 0 } else { ends[c - 1] }..ends[c]];
            if scc.len() == 1 {
                let node = nodes[scc[0].index()];
                let v = self.formula(node)?;
                self.store(node, v);
            } else {
                let members: Vec<Node> = scc.iter().map(|i| nodes[i.index()]).collect();
                self.solve_loop(&deps, &nodes, scc, &members)?;
            }
        }
        Ok(())
    }

    /// Edges point from what a node is computed from to the node.
    pub(super) fn dependency_graph(&self) -> (DiGraph<(), ()>, Vec<Node>) {
        let model = self.model;
        let mut nodes: Vec<Node> = Vec::new();
        let mut index: PerNode<NodeIndex> = PerNode::new(model);
        let mut g: DiGraph<(), ()> = DiGraph::new();
        let mut node = |g: &mut DiGraph<(), ()>, n: Node| {
            index.get(n).unwrap_or_else(|| {
                nodes.push(n);
                let i = g.add_node(());
                index.insert(n, i);
                i
            })
        };
        for (b, _) in model.bonds() {
            node(&mut g, Node::Var(Var::Effort(b)));
            node(&mut g, Node::Var(Var::Flow(b)));
        }
        let sensor_of: HashMap<ExprId, ElementId> =
            self.signal_symbol.iter().map(|(&e, &s)| (s, e)).collect();
        for (id, el) in model.elements() {
            // Without sensors there is no signal to look for.
            let fields = if sensor_of.is_empty() {
                Vec::new()
            } else {
                el.kind.expressions()
            };
            let signals_used: Vec<ElementId> = fields
                .iter()
                .flat_map(|(field, _)| {
                    let e = self.parsed.get(id, field);
                    self.arena.free_symbols(e)
                })
                .filter_map(|s| sensor_of.get(&s).copied())
                .collect();
            for (out, ins) in self.causality.dependencies(model, id) {
                let o = node(&mut g, Node::Var(out));
                for i in ins {
                    let i = node(&mut g, Node::Var(i));
                    g.add_edge(i, o, ());
                }
                for &s in &signals_used {
                    let s = node(&mut g, Node::Signal(s));
                    g.add_edge(s, o, ());
                }
            }
            if el.kind.is_sensor() {
                let s = node(&mut g, Node::Signal(id));
                if let Some(var) = self.measured(id) {
                    let v = node(&mut g, Node::Var(var));
                    g.add_edge(v, s, ());
                }
            }
        }
        (g, nodes)
    }
}
