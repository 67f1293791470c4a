//! Conjugate gradients on the free-node system: the reference ("direct") solve, and
//! multigrid's coarsest-level solver.
//!
//! The free-node system (fixed neighbours moved to the right-hand side) is symmetric
//! positive definite on every level, and on the fine level its residual is exactly the
//! scaled residual of [`super::stencil`], so the stop rule is every other solver's.

use super::stencil::{Operator, Rhs, Zero, residual_into};

/// Work vectors, sized to the lattice; entries at fixed nodes stay zero.
#[derive(Debug, Clone)]
pub(crate) struct Scratch {
    r: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
}

impl Scratch {
    pub(crate) fn new(len: usize) -> Self {
        Self {
            r: vec![0.0; len],
            p: vec![0.0; len],
            q: vec![0.0; len],
        }
    }
}

/// How a CG solve ended.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Outcome {
    pub(crate) iterations: usize,
    /// Largest |scaled residual| of the returned `u`, recomputed from `u`.
    pub(crate) residual: f64,
    pub(crate) converged: bool,
}

/// Restarts from the true residual allowed once the recurrence claims convergence
/// (the recurrence drifts from the true residual near round-off).
const MAX_RESTARTS: usize = 4;

/// When to stop: the largest |scaled residual| below `max(tol, rel·initial residual)`,
/// or `max_iterations` iterations.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Limits {
    pub(crate) tol: f64,
    pub(crate) rel: f64,
    pub(crate) max_iterations: usize,
}

/// Solves `A·u = f` on the free nodes in place, from the current `u`; calls
/// `progress` with the iterations made and the largest |residual| of the
/// recurrence after each.
pub(crate) fn solve<A: Operator, R: Rhs>(
    op: &A,
    u: &mut [f64],
    f: R,
    limits: Limits,
    s: &mut Scratch,
    progress: &mut dyn FnMut(usize, f64),
) -> Outcome {
    let Limits {
        tol,
        rel,
        max_iterations,
    } = limits;
    let Scratch { r, p, q } = s;
    let mut iterations = 0;
    let mut threshold = None;
    for _ in 0..=MAX_RESTARTS {
        residual_into(op, u, f, r);
        let rmax = max_abs(r);
        let thr = *threshold.get_or_insert(tol.max(rel * rmax));
        if rmax < thr || rmax <= 0.0 || iterations >= max_iterations {
            return Outcome {
                iterations,
                residual: rmax,
                converged: rmax < thr || rmax <= 0.0,
            };
        }
        p.copy_from_slice(r);
        let mut rr = dot(r, r);
        while iterations < max_iterations {
            iterations += 1;
            // q = −A·p (the residual of p with no right-hand side and zero fixed values).
            residual_into(op, p, Zero, q);
            let alpha = rr / -dot(p, q);
            if !alpha.is_finite() {
                // p·A·p = 0 only for p = 0; never update u with a broken step.
                break;
            }
            let (mut rr_new, mut m) = (0.0, 0.0f64);
            for k in 0..u.len() {
                u[k] += alpha * p[k];
                r[k] += alpha * q[k];
                rr_new += r[k] * r[k];
                m = m.max(r[k].abs());
            }
            progress(iterations, m);
            if m < thr {
                break;
            }
            let beta = rr_new / rr;
            rr = rr_new;
            for (pk, rk) in p.iter_mut().zip(r.iter()) {
                *pk = rk + beta * *pk;
            }
        }
    }
    residual_into(op, u, f, r);
    let residual = max_abs(r);
    let thr = threshold.unwrap_or(tol);
    Outcome {
        iterations,
        residual,
        converged: residual < thr,
    }
}

/// Largest magnitude (entries at fixed nodes are zero).
fn max_abs(r: &[f64]) -> f64 {
    r.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
