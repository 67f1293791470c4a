//! The execution order, and where inputs and outputs live.
//!
//! Operations are ordered by level (the longest path from the leaves), and within
//! a level by batch kind, so independent alike operations sit together. A long
//! batch is further ordered by role and operands so that alike operations
//! (`p_i / m_i` for every i) form families whose registers step evenly; such a
//! batch is a *vector* batch and gets fresh consecutive destinations.

use super::interpreter::Kind;
use super::lower::{Ir, Op};

/// Batches at least this long are laid out for strided runs.
const VECTOR_MIN: usize = 8;

pub(super) struct Plan {
    /// Needed non-leaf operations, in execution order.
    pub(super) order: Vec<usize>,
    /// Per position of `order`: part of a vector batch.
    pub(super) vector: Vec<bool>,
    /// Per position of `order`: first of its level and kind (where a batch must
    /// end, since later levels read what earlier ones write).
    pub(super) starts: Vec<bool>,
}

/// A small number per operation, distinguishing what a value is used for.
fn tag(op: &Op) -> u8 {
    use super::lower::{Bin, Un};
    match op {
        Op::Input(_) => 0,
        Op::Const(_) => 1,
        Op::Un(u, _) => match u {
            Un::Neg => 2,
            Un::Square => 3,
            Un::Recip => 4,
            Un::Powi(_) => 5,
            Un::F1(_) => 6,
        },
        Op::Bin(b, _) => match b {
            Bin::Add => 7,
            Bin::Sub => 8,
            Bin::Mul => 9,
            Bin::Div => 10,
            Bin::Powf => 11,
            Bin::Pow => 12,
            Bin::F2(_) => 13,
        },
        Op::Sum(_) => 14,
        Op::Prod(_) => 15,
        Op::Ext(..) => 16,
    }
}

pub(super) fn plan(ops: &[Op], needed: &[bool], kinds: &[Option<Kind>]) -> Plan {
    let n = ops.len();
    let is_leaf = |i: usize| matches!(ops[i], Op::Input(_) | Op::Const(_));
    // Operands sit on lower levels, so sorting by level keeps them first.
    let mut level = vec![0u32; n];
    let mut order = Vec::new();
    for i in 0..n {
        if needed[i] && !is_leaf(i) {
            let below = ops[i].operands().iter().map(|&o| level[o as usize]).max();
            level[i] = 1 + below.unwrap_or(0);
            order.push(i);
        }
    }
    let group = |i: usize| (level[i], kinds[i].map_or(u8::MAX, |k| k as u8));
    order.sort_by_key(|&i| (group(i), i));

    // The role of a value: how its first (needed) user uses it. It tells apart
    // families whose operands interleave (`p_i / m_i` and `b_i · p_i / m_i`).
    let mut role: Vec<(u8, usize)> = vec![(u8::MAX, 0); n];
    for op in ops
        .iter()
        .zip(needed)
        .filter_map(|(op, &needed)| needed.then_some(op))
    {
        for (k, &o) in op.operands().iter().enumerate() {
            if role[o as usize].0 == u8::MAX {
                role[o as usize] = (tag(op), k);
            }
        }
    }

    let mut pos = vec![0usize; n];
    let mut vector = vec![false; order.len()];
    let mut starts = vec![false; order.len()];
    let mut start = 0;
    while start < order.len() {
        let g = group(order[start]);
        let end = start
            + order[start..]
                .iter()
                .take_while(|&&i| group(i) == g)
                .count();
        starts[start] = true;
        if kinds[order[start]].is_some() && end - start >= VECTOR_MIN {
            // An operand ranks by its input slot, or by its own position, which
            // orders its register the same way.
            let rank = |o: Ir| match ops[o as usize] {
                Op::Input(s) => (0, s as usize),
                Op::Const(_) => (1, o as usize),
                _ => (2, pos[o as usize]),
            };
            order[start..end].sort_by_cached_key(|&i| {
                let operands = ops[i].operands();
                (
                    role[i],
                    rank(operands[0]),
                    operands.get(1).map(|&o| rank(o)),
                )
            });
            vector[start..end].fill(true);
        }
        for (p, &i) in order.iter().enumerate().take(end).skip(start) {
            pos[i] = p;
        }
        start = end;
    }
    Plan {
        order,
        vector,
        starts,
    }
}
