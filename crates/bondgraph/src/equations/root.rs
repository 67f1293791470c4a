//! The algebraic unknowns' solver: Newton's method made global.
//!
//! Plain Newton fails exactly where implicit bond-graph laws like to start: a
//! resistor `e = b·f³` solved for `f` at rest has a zero derivative at `f = 0`,
//! a saturating law overshoots from far out. So every Newton step is damped by
//! backtracking until the residual shrinks, a step through a singular or
//! non-finite Jacobian is replaced, and one scalar unknown (the common case, one
//! nonlinear resistor) falls back to bracketing the root and bisecting, which
//! cannot fail once a sign change is found.

/// Newton iterations allowed at one evaluation.
const ITERATIONS: usize = 60;
/// Halvings of one Newton step before it counts as failed.
const HALVINGS: usize = 30;
/// Doublings of the search interval around a scalar guess (2⁶⁰ times the first).
const EXPANSIONS: usize = 60;

/// The equations r(z) = 0 to solve, with their Jacobian ∂r/∂z.
pub(crate) trait Residual {
    /// r(z) into `r`.
    fn residual(&mut self, z: &[f64], r: &mut [f64]);
    /// ∂r/∂z at `z`, row-major, into `j`.
    fn jacobian(&mut self, z: &[f64], j: &mut [f64]);
}

/// True when `r` is zero to the tolerance the unknowns' size allows.
fn converged(r: &[f64], z: &[f64]) -> bool {
    let size = r.iter().fold(0.0f64, |a, r| a.max(r.abs()));
    let scale = z.iter().fold(1.0f64, |a, z| a.max(z.abs()));
    size <= 1e-13 * scale
}

fn norm(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// Solves r(z) = 0 from the guess in `z`, leaving the root there. Returns false
/// (with `z` unchanged) when no root was found.
pub(crate) fn solve(f: &mut impl Residual, z: &mut [f64]) -> bool {
    let m = z.len();
    let guess = z.to_vec();
    let (mut r, mut jac) = (vec![0.0; m], vec![0.0; m * m]);
    let mut trial = vec![0.0; m];
    let mut r_trial = vec![0.0; m];
    f.residual(z, &mut r);
    for _ in 0..ITERATIONS {
        if r.iter().any(|v| !v.is_finite()) {
            break;
        }
        if converged(&r, z) {
            return true;
        }
        f.jacobian(z, &mut jac);
        let step = nalgebra::DMatrix::from_row_slice(m, m, &jac)
            .lu()
            .solve(&nalgebra::DVector::from_column_slice(&r))
            .filter(|s| s.iter().all(|v| v.is_finite()));
        let Some(step) = step else {
            // A singular point: the tangent says nothing here. One unknown is
            // bracketed; several are pushed off the point and tried again.
            if m == 1 {
                break;
            }
            for (k, zk) in z.iter_mut().enumerate() {
                let push = 1e-3 * (1.0 + zk.abs());
                *zk += if k % 2 == 0 { push } else { -push };
            }
            f.residual(z, &mut r);
            continue;
        };
        let current = norm(&r);
        let mut fraction = 1.0;
        let mut accepted = false;
        for _ in 0..HALVINGS {
            for ((t, zk), s) in trial.iter_mut().zip(z.iter()).zip(step.iter()) {
                *t = zk - fraction * s;
            }
            f.residual(&trial, &mut r_trial);
            let size = norm(&r_trial);
            if size.is_finite() && size <= (1.0 - 1e-4 * fraction) * current {
                accepted = true;
                break;
            }
            fraction *= 0.5;
        }
        if !accepted {
            break;
        }
        z.copy_from_slice(&trial);
        r.copy_from_slice(&r_trial);
    }
    if m == 1 && bracket_and_bisect(f, guess[0], &mut z[0]) {
        return true;
    }
    z.copy_from_slice(&guess);
    false
}

/// One unknown: widens an interval around `guess` until r changes sign, then
/// bisects it (halving until the residual is zero to tolerance or the interval
/// is two neighbouring floats).
fn bracket_and_bisect(f: &mut impl Residual, guess: f64, root: &mut f64) -> bool {
    let mut eval = |z: f64| {
        let mut r = [0.0];
        f.residual(&[z], &mut r);
        r[0]
    };
    let r0 = eval(guess);
    if !r0.is_finite() {
        return false;
    }
    let mut width = 1e-3 * (1.0 + guess.abs());
    let mut found = None;
    for _ in 0..EXPANSIONS {
        for side in [guess + width, guess - width] {
            let r = eval(side);
            if r.is_finite() && (r == 0.0 || r.signum() != r0.signum()) {
                found = Some((side, r));
                break;
            }
        }
        if found.is_some() {
            break;
        }
        width *= 2.0;
    }
    let Some((end, r_end)) = found else {
        return false;
    };
    // The half of the interval next to `guess` holds no sign change only if the
    // whole does not: [guess, end] is a bracket.
    let (mut lo, mut hi, mut r_lo) = (guess, end, r0);
    if r_end == 0.0 {
        *root = end;
        return true;
    }
    loop {
        let mid = 0.5 * (lo + hi);
        // No float strictly between the ends: the sign change is pinned.
        if !(lo.min(hi) < mid && mid < lo.max(hi)) {
            *root = if r_lo.abs() <= eval(hi).abs() { lo } else { hi };
            return true;
        }
        let r = eval(mid);
        if !r.is_finite() {
            return false;
        }
        if converged(&[r], &[mid]) {
            *root = mid;
            return true;
        }
        if r.signum() == r_lo.signum() {
            (lo, r_lo) = (mid, r);
        } else {
            hi = mid;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// r(z) given by closures over one or two unknowns.
    struct Equations<F, J>(F, J);

    impl<F: FnMut(&[f64], &mut [f64]), J: FnMut(&[f64], &mut [f64])> Residual for Equations<F, J> {
        fn residual(&mut self, z: &[f64], r: &mut [f64]) {
            (self.0)(z, r)
        }
        fn jacobian(&mut self, z: &[f64], j: &mut [f64]) {
            (self.1)(z, j)
        }
    }

    fn scalar(f: impl Fn(f64) -> f64, df: impl Fn(f64) -> f64) -> impl Residual {
        Equations(
            move |z: &[f64], r: &mut [f64]| r[0] = f(z[0]),
            move |z: &[f64], j: &mut [f64]| j[0] = df(z[0]),
        )
    }

    #[test]
    fn an_odd_power_is_solved_from_its_singular_point() {
        // 0 = V − b·z³ with V = 2, b = 0.5: z = ∛4, started at z = 0 where ∂r/∂z = 0.
        let mut f = scalar(|z| 2.0 - 0.5 * z.powi(3), |z| -1.5 * z * z);
        let mut z = [0.0];
        assert!(solve(&mut f, &mut z));
        assert!((z[0] - 4f64.cbrt()).abs() < 1e-12, "{}", z[0]);
        // A negative drive, and a fifth power.
        let mut f = scalar(|z| -3.0 - z.powi(5), |z| -5.0 * z.powi(4));
        let mut z = [0.0];
        assert!(solve(&mut f, &mut z));
        assert!((z[0] + 3f64.powf(0.2)).abs() < 1e-12, "{}", z[0]);
    }

    #[test]
    fn a_saturating_law_is_solved_from_far_out() {
        // 0 = 0.9 − tanh(z): plain Newton from z = 3 jumps to z ≈ −44 and diverges.
        let mut f = scalar(|z| 0.9 - z.tanh(), |z| -1.0 / z.cosh().powi(2));
        let mut z = [3.0];
        assert!(solve(&mut f, &mut z));
        assert!((z[0] - 0.9f64.atanh()).abs() < 1e-12, "{}", z[0]);
    }

    #[test]
    fn no_root_leaves_the_guess_and_says_so() {
        // tanh never reaches 2.
        let mut f = scalar(|z| 2.0 - z.tanh(), |z| -1.0 / z.cosh().powi(2));
        let mut z = [0.5];
        assert!(!solve(&mut f, &mut z));
        assert_eq!(z[0].to_bits(), 0.5f64.to_bits(), "the guess is kept");
    }

    #[test]
    fn two_unknowns_are_pushed_off_a_singular_point() {
        // z₁³ + z₂ = 9, z₂ = 1 ⇒ z₁ = 2; ∂r/∂z is singular at z₁ = 0.
        let mut f = Equations(
            |z: &[f64], r: &mut [f64]| {
                r[0] = z[0].powi(3) + z[1] - 9.0;
                r[1] = z[1] - 1.0;
            },
            |z: &[f64], j: &mut [f64]| {
                j.copy_from_slice(&[3.0 * z[0] * z[0], 1.0, 0.0, 1.0]);
            },
        );
        let mut z = [0.0, 0.0];
        assert!(solve(&mut f, &mut z));
        assert!(
            (z[0] - 2.0).abs() < 1e-12 && (z[1] - 1.0).abs() < 1e-12,
            "{z:?}"
        );
    }
}
