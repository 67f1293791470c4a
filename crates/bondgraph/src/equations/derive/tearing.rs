//! Algebraic loops: torn greedily, expressed in the torn variables, and solved
//! symbolically when linear and small, or left as implicit equations.

use rustc_hash::FxHashMap as HashMap;

use petgraph::algo::tarjan_scc;
use petgraph::graph::{DiGraph, NodeIndex};

use super::{Deriver, Node};
use crate::causality::Var;
use crate::equations::Algebraic;
use crate::error::Result;
use symbolic::linsolve::{self, MAX_SYMBOLIC};
use symbolic::{ExprId, SymbolKind};

impl Deriver<'_> {
    /// Tears an algebraic loop, expresses it in the torn variables and solves it
    /// symbolically when linear and small; otherwise leaves implicit equations.
    pub(super) fn solve_loop(
        &mut self,
        deps: &DiGraph<(), ()>,
        nodes: &[Node],
        scc: &[NodeIndex],
        members: &[Node],
    ) -> Result<()> {
        let torn = self.choose_tears(deps, scc, members);
        // Implicit resistor laws met inside the loop push equations of their own,
        // written in the torn variables; a symbolic solution must reach them too.
        let first_inner = self.algebraic.len();
        let mut unknowns = Vec::new();
        for &t in &torn {
            let name = format!("z_{}", self.node_name(t));
            let z = self.arena.symbol(SymbolKind::Signal, &name);
            unknowns.push((z, name));
            self.store(t, z);
        }
        // With the tears cut, the rest of the loop is acyclic.
        let order = acyclic_order(deps, nodes, scc, &torn);
        for n in &order {
            let v = self.formula(*n)?;
            self.store(*n, v);
        }
        let mut residuals = Vec::new();
        for (&t, (z, _)) in torn.iter().zip(&unknowns) {
            let v = self.formula(t)?;
            residuals.push(self.arena.sub(v, *z));
        }
        let zs: Vec<ExprId> = unknowns.iter().map(|(z, _)| *z).collect();
        let solved = if zs.len() <= MAX_SYMBOLIC {
            match linsolve::linear_form(&mut self.arena, &residuals, &zs)? {
                Some((jac, r0)) => {
                    let rhs: Vec<ExprId> = r0.iter().map(|&r| self.arena.neg(r)).collect();
                    linsolve::solve(&mut self.arena, jac, rhs)
                }
                None => None,
            }
        } else {
            None
        };
        match solved {
            Some(values) => {
                let map: HashMap<ExprId, ExprId> = zs.iter().copied().zip(values).collect();
                for n in order.iter().chain(&torn) {
                    let v = self.value.get(*n).expect("solved by the loop");
                    let v = self.arena.substitute(v, &map);
                    self.store(*n, v);
                }
                for inner in first_inner..self.algebraic.len() {
                    let residual = self.algebraic[inner].residual;
                    self.algebraic[inner].residual = self.arena.substitute(residual, &map);
                }
            }
            None => {
                for ((z, name), residual) in unknowns.into_iter().zip(residuals) {
                    self.algebraic.push(Algebraic {
                        unknown: z,
                        name,
                        residual,
                    });
                }
            }
        }
        Ok(())
    }

    /// Greedy tearing: cut the member with the most loop edges until no cycle is left.
    pub(super) fn choose_tears(
        &self,
        deps: &DiGraph<(), ()>,
        scc: &[NodeIndex],
        members: &[Node],
    ) -> Vec<Node> {
        let members_set: std::collections::HashSet<NodeIndex> = scc.iter().copied().collect();
        let mut torn: Vec<NodeIndex> = Vec::new();
        loop {
            let inside = |i: &NodeIndex| members_set.contains(i) && !torn.contains(i);
            let sub = deps.filter_map(
                |i, _| inside(&i).then_some(i),
                |e, _| {
                    let (a, b) = deps.edge_endpoints(e)?;
                    (inside(&a) && inside(&b)).then_some(())
                },
            );
            let Some(cycle) = tarjan_scc(&sub).into_iter().find(|c| c.len() > 1) else {
                break;
            };
            let best = cycle
                .iter()
                .max_by_key(|&&i| {
                    let deg = |d| sub.neighbors_directed(i, d).count();
                    (
                        deg(petgraph::Direction::Incoming) * deg(petgraph::Direction::Outgoing),
                        std::cmp::Reverse(i.index()),
                    )
                })
                .expect("a cycle has members");
            torn.push(sub[*best]);
        }
        torn.iter()
            .map(|t| {
                members[scc
                    .iter()
                    .position(|s| s == t)
                    .expect("torn nodes are members")]
            })
            .collect()
    }

    pub(super) fn node_name(&self, node: Node) -> String {
        match node {
            Node::Var(Var::Effort(b)) => format!("e_{}", self.model.bond_data(b).name),
            Node::Var(Var::Flow(b)) => format!("f_{}", self.model.bond_data(b).name),
            Node::Signal(s) => self.model.element(s).name.clone(),
        }
    }
}

/// Topological order of the loop's members other than the torn ones.
fn acyclic_order(
    deps: &DiGraph<(), ()>,
    nodes: &[Node],
    scc: &[NodeIndex],
    torn: &[Node],
) -> Vec<Node> {
    let members: std::collections::HashSet<NodeIndex> = scc.iter().copied().collect();
    let is_torn = |i: NodeIndex| torn.contains(&nodes[i.index()]);
    let inside = |i: NodeIndex| members.contains(&i) && !is_torn(i);
    let sub = deps.filter_map(
        |i, _| inside(i).then_some(i),
        |e, _| {
            let (a, b) = deps.edge_endpoints(e)?;
            (inside(a) && inside(b)).then_some(())
        },
    );
    let order = petgraph::algo::toposort(&sub, None).expect("tearing leaves no cycle");
    order.into_iter().map(|i| nodes[sub[i].index()]).collect()
}
