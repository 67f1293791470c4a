//! Symbolic solution of small linear systems, used to eliminate linear algebraic
//! loops and derivative causality.

use crate::error::Result;
use crate::{Arena, ExprId};

/// Largest system solved symbolically. Beyond it, Gaussian elimination on
/// expressions grows them quickly; larger systems stay implicit and are solved
/// numerically at evaluation.
pub const MAX_SYMBOLIC: usize = 4;

/// `J·z + r₀`: the coefficient rows J and the constant terms r₀.
pub type LinearForm = (Vec<Vec<ExprId>>, Vec<ExprId>);

/// Splits `residuals` (expressions in the `unknowns`, among others) into `J·z + r₀`
/// when they are linear in the unknowns; `None` when some coefficient depends on
/// an unknown.
///
/// # Errors
/// As [`Arena::diff`].
pub fn linear_form(
    arena: &mut Arena,
    residuals: &[ExprId],
    unknowns: &[ExprId],
) -> Result<Option<LinearForm>> {
    let zero = arena.num(0.0);
    let at_zero: std::collections::HashMap<ExprId, ExprId> =
        unknowns.iter().map(|&z| (z, zero)).collect();
    let mut jac = Vec::with_capacity(residuals.len());
    let mut r0 = Vec::with_capacity(residuals.len());
    for &r in residuals {
        let mut row = Vec::with_capacity(unknowns.len());
        for &z in unknowns {
            let d = arena.diff(r, z)?;
            if unknowns.iter().any(|&u| arena.depends_on(d, u)) {
                return Ok(None);
            }
            row.push(d);
        }
        jac.push(row);
        r0.push(arena.substitute(r, &at_zero));
    }
    Ok(Some((jac, r0)))
}

/// Solves `a·z = b` by Gaussian elimination on expressions. Pivots are the first
/// entry that is not the number zero; `None` when the matrix is structurally
/// singular (a column with no such entry).
pub fn solve(
    arena: &mut Arena,
    mut a: Vec<Vec<ExprId>>,
    mut b: Vec<ExprId>,
) -> Option<Vec<ExprId>> {
    let n = b.len();
    let is_zero = |arena: &Arena, e: ExprId| arena.as_num(e).is_some_and(|v| v == 0.0);
    for col in 0..n {
        let pivot = (col..n).find(|&r| !is_zero(arena, a[r][col]))?;
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..n {
            if is_zero(arena, a[row][col]) {
                continue;
            }
            let factor = arena.div(a[row][col], a[col][col]);
            let pivot_row = a[col].clone();
            for (k, &p) in pivot_row.iter().enumerate().skip(col) {
                let t = arena.mul(factor, p);
                a[row][k] = arena.sub(a[row][k], t);
            }
            let t = arena.mul(factor, b[col]);
            b[row] = arena.sub(b[row], t);
        }
    }
    let mut z = vec![arena.num(0.0); n];
    for row in (0..n).rev() {
        let mut acc = b[row];
        for k in row + 1..n {
            let t = arena.mul(a[row][k], z[k]);
            acc = arena.sub(acc, t);
        }
        z[row] = arena.div(acc, a[row][row]);
    }
    Some(z)
}
