//! The built-in SVG renderer of `bondkit dot`: a layered layout and a drawing of
//! the bond-graph notation, so that `--svg` works without Graphviz.
//!
//! Graphviz-free DOT renderers (the `layout-rs` crate) draw only whole arrows and
//! plain line ends, not the half arrow and causal stroke that carry the meaning
//! of a bond graph, so the notation is drawn here; the layout is small enough to
//! write too: longest-path layers along the power direction (left to right, as
//! `rankdir=LR` in the DOT), then barycentre ordering within each layer.

use std::fmt::Write;

use bondgraph::causality::Causality;
use bondgraph::model::{BondGraph, End};

/// Horizontal distance between layers and vertical distance between rows (px).
const LAYER_GAP: f64 = 150.0;
const ROW_GAP: f64 = 70.0;
const MARGIN: f64 = 60.0;
/// Approximate Helvetica advance at `FONT_SIZE`, to size the label boxes a bond
/// stops at; exact metrics would need a font, and a few pixels of slack are harmless.
const FONT_SIZE: f64 = 14.0;
const CHAR_WIDTH: f64 = 8.0;
const BOX_HALF_HEIGHT: f64 = 11.0;
/// Half-arrow barb length and offset; causal stroke half length.
const BARB_BACK: f64 = 12.0;
const BARB_SIDE: f64 = 7.0;
const STROKE_HALF: f64 = 8.0;
/// Barycentre sweeps: a handful settle the small graphs bondkit draws.
const SWEEPS: usize = 8;

/// One node to draw: its label, its name (the tooltip) and its box centre.
struct Node {
    label: String,
    name: String,
    x: f64,
    y: f64,
    half_width: f64,
}

/// SVG of the bond graph: every element as its `TYPE:name` label (junctions `0`
/// and `1`, the name in a `<title>` tooltip as in Graphviz's SVG), every bond as
/// a line with its name, a half arrow (`class="half-arrow"`) at the end power
/// flows to and a causal stroke (`class="causal-stroke"`) at the end the effort
/// acts on, the end opposite to the one that sets it (as in [`bondgraph::dot`]).
pub fn render(graph: &BondGraph, causality: &Causality) -> String {
    let ids: Vec<_> = graph.elements().map(|(id, _)| id).collect();
    let index_of = |id| {
        ids.iter()
            .position(|&i| i == id)
            .expect("a bond joins elements of its graph")
    };
    let edges: Vec<(usize, usize)> = graph
        .bonds()
        .map(|(id, _)| {
            let (a, b) = graph.bond_ends(id);
            (index_of(a), index_of(b))
        })
        .collect();
    let layers = layers(ids.len(), &edges);
    let rows = rows(&layers, &edges);

    let nodes: Vec<Node> = graph
        .elements()
        .enumerate()
        .map(|(i, (_, el))| {
            let label = el.diagram_label();
            Node {
                half_width: label.chars().count() as f64 * CHAR_WIDTH / 2.0 + 4.0,
                label,
                name: el.name.clone(),
                x: MARGIN + layers[i] as f64 * LAYER_GAP,
                y: MARGIN + rows[i] * ROW_GAP,
            }
        })
        .collect();
    let width = nodes.iter().map(|n| n.x + n.half_width).fold(0.0, f64::max) + MARGIN;
    let height = nodes.iter().map(|n| n.y).fold(0.0, f64::max) + MARGIN;

    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" viewBox=\"0 0 {width:.0} {height:.0}\" font-family=\"Helvetica, Arial, sans-serif\" font-size=\"{FONT_SIZE}\">"
    );
    let _ = writeln!(s, "<title>{}</title>", escape(graph.name()));
    let _ = writeln!(s, "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>");
    for node in &nodes {
        let _ = writeln!(
            s,
            "<g class=\"element\"><title>{}</title><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" dominant-baseline=\"central\">{}</text></g>",
            escape(&node.name),
            node.x,
            node.y,
            escape(&node.label)
        );
    }
    for ((id, bond), &(a, b)) in graph.bonds().zip(&edges) {
        let stroke_at_head = causality.effort_by(id) == End::From;
        draw_bond(&mut s, &nodes[a], &nodes[b], &bond.name, stroke_at_head);
    }
    s.push_str("</svg>\n");
    s
}

/// Longest-path layer of every node along the bonds, after dropping the bonds
/// that close a cycle (depth-first back edges), which power may well do; nodes
/// without incoming bonds then sit just before their nearest successor.
fn layers(n: usize, edges: &[(usize, usize)]) -> Vec<usize> {
    let mut out: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (k, &(a, _)) in edges.iter().enumerate() {
        out[a].push(k);
    }
    // Depth-first search with an explicit stack: 0 unvisited, 1 on the path, 2 done.
    let mut state = vec![0u8; n];
    let mut acyclic = vec![true; edges.len()];
    let mut order = Vec::with_capacity(n); // post-order
    for root in 0..n {
        if state[root] != 0 {
            continue;
        }
        let mut stack = vec![(root, 0usize)];
        state[root] = 1;
        while let Some(&mut (v, ref mut next)) = stack.last_mut() {
            if let Some(&k) = out[v].get(*next) {
                *next += 1;
                let w = edges[k].1;
                match state[w] {
                    0 => {
                        state[w] = 1;
                        stack.push((w, 0));
                    }
                    1 => acyclic[k] = false,
                    _ => {}
                }
            } else {
                state[v] = 2;
                order.push(v);
                stack.pop();
            }
        }
    }
    // Reverse post-order is a topological order of the kept edges.
    let mut layer = vec![0usize; n];
    for &v in order.iter().rev() {
        for &k in &out[v] {
            if acyclic[k] {
                let w = edges[k].1;
                layer[w] = layer[w].max(layer[v] + 1);
            }
        }
    }
    // Longest path puts every node without incoming bonds (sources, mostly) in
    // layer 0; a source feeding a late junction then draws a long bond across the
    // picture, so move each such node next to its nearest successor instead.
    let mut has_input = vec![false; n];
    for (k, &(_, b)) in edges.iter().enumerate() {
        has_input[b] |= acyclic[k];
    }
    for &v in &order {
        let nearest = out[v]
            .iter()
            .filter(|&&k| acyclic[k])
            .map(|&k| layer[edges[k].1])
            .min();
        if let (false, Some(l)) = (has_input[v], nearest) {
            layer[v] = l - 1;
        }
    }
    layer
}

/// Row of every node within its layer: nodes start in model order, then sweeps
/// alternately sort each layer by the mean row of its neighbours in the previous
/// (or next) layer, the barycentre heuristic that untangles most crossings.
fn rows(layer: &[usize], edges: &[(usize, usize)]) -> Vec<f64> {
    let depth = layer.iter().max().map_or(0, |&m| m + 1);
    let mut by_layer: Vec<Vec<usize>> = vec![Vec::new(); depth];
    for (v, &l) in layer.iter().enumerate() {
        by_layer[l].push(v);
    }
    let mut row = vec![0.0; layer.len()];
    let place = |by_layer: &[Vec<usize>], row: &mut [f64]| {
        for members in by_layer {
            for (r, &v) in members.iter().enumerate() {
                row[v] = r as f64;
            }
        }
    };
    place(&by_layer, &mut row);
    for sweep in 0..SWEEPS {
        let forward = sweep % 2 == 0;
        for l in 0..depth {
            let l = if forward { l } else { depth - 1 - l };
            let mut keyed: Vec<(f64, usize)> = by_layer[l]
                .iter()
                .map(|&v| {
                    // Neighbours on the side already swept: lower layers going forward.
                    let near: Vec<f64> = edges
                        .iter()
                        .filter_map(|&(a, b)| match (a == v, b == v) {
                            (true, false) => Some(b),
                            (false, true) => Some(a),
                            _ => None,
                        })
                        .filter(|&w| if forward { layer[w] < l } else { layer[w] > l })
                        .map(|w| row[w])
                        .collect();
                    let key = if near.is_empty() {
                        row[v]
                    } else {
                        near.iter().sum::<f64>() / near.len() as f64
                    };
                    (key, v)
                })
                .collect();
            // Stable sort: ties keep their current order, so sweeps converge.
            keyed.sort_by(|x, y| x.0.total_cmp(&y.0));
            by_layer[l] = keyed.into_iter().map(|(_, v)| v).collect();
            place(&by_layer, &mut row);
        }
    }
    // Centre each layer on the tallest one, so short layers sit mid-height.
    let tallest = by_layer.iter().map(Vec::len).max().unwrap_or(0) as f64;
    for members in &by_layer {
        let shift = (tallest - members.len() as f64) / 2.0;
        for &v in members {
            row[v] += shift;
        }
    }
    row
}

/// One bond from `a` to `b`: the line between the label boxes, the half arrow at
/// `b` (a single barb, on the left of the power direction), the causal stroke
/// across the line at `b` or `a`, and the bond name beside the midpoint.
fn draw_bond(s: &mut String, a: &Node, b: &Node, name: &str, stroke_at_head: bool) {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let len = dx.hypot(dy).max(1e-9);
    let (ux, uy) = (dx / len, dy / len);
    // The left normal in SVG coordinates (y grows downwards).
    let (nx, ny) = (uy, -ux);
    let start = boundary(a, ux, uy);
    let end = boundary(b, -ux, -uy);
    let (tail, head) = (
        (a.x + ux * start, a.y + uy * start),
        (b.x - ux * end, b.y - uy * end),
    );
    let barb = (
        head.0 - ux * BARB_BACK + nx * BARB_SIDE,
        head.1 - uy * BARB_BACK + ny * BARB_SIDE,
    );
    let at = if stroke_at_head { head } else { tail };
    let _ = writeln!(
        s,
        "<g class=\"bond\"><title>{}</title>\
<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"black\"/>\
<polyline class=\"half-arrow\" points=\"{:.1},{:.1} {:.1},{:.1}\" fill=\"none\" stroke=\"black\"/>\
<line class=\"causal-stroke\" x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"black\" stroke-width=\"2\"/>\
<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" dominant-baseline=\"central\" font-size=\"{}\">{}</text></g>",
        escape(name),
        tail.0,
        tail.1,
        head.0,
        head.1,
        head.0,
        head.1,
        barb.0,
        barb.1,
        at.0 + nx * STROKE_HALF,
        at.1 + ny * STROKE_HALF,
        at.0 - nx * STROKE_HALF,
        at.1 - ny * STROKE_HALF,
        (tail.0 + head.0) / 2.0 + nx * 12.0,
        (tail.1 + head.1) / 2.0 + ny * 12.0,
        FONT_SIZE - 2.0,
        escape(name)
    );
}

/// Distance from a node's centre along (ux, uy) to the edge of its label box.
fn boundary(node: &Node, ux: f64, uy: f64) -> f64 {
    let tx = if ux.abs() > 1e-9 {
        node.half_width / ux.abs()
    } else {
        f64::INFINITY
    };
    let ty = if uy.abs() > 1e-9 {
        BOX_HALF_HEIGHT / uy.abs()
    } else {
        f64::INFINITY
    };
    tx.min(ty)
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_power_cycle_is_layered_without_its_closing_bond() {
        // 0 -> 1 -> 2 -> 0: the back edge 2 -> 0 is ignored for the layers.
        assert_eq!(layers(3, &[(0, 1), (1, 2), (2, 0)]), [0, 1, 2]);
    }

    #[test]
    fn a_source_sits_just_before_the_node_it_feeds() {
        // 0 -> 1 -> 2 -> 3 and a source 4 -> 3: 4 goes to layer 2, not 0.
        assert_eq!(
            layers(5, &[(0, 1), (1, 2), (2, 3), (4, 3)]),
            [0, 1, 2, 3, 2]
        );
    }

    #[test]
    fn barycentres_uncross_two_parallel_bonds() {
        // 0 -> 3 and 1 -> 2 cross when the layer {2, 3} keeps its order.
        let row = rows(&[0, 0, 1, 1], &[(0, 3), (1, 2)]);
        assert!(row[3] < row[2], "{row:?}");
    }
}
