//! Numeric semantics shared by constant folding, tree evaluation and the tape, so
//! that all three compute bit-identical results.

use super::{Func1, Func2};

/// Exact equality of two floats. Canonicalisation needs exact tests (a coefficient
/// of exactly 1 may be dropped, exactly -1 becomes a subtraction); comparing bits
/// states that intent and treats equal NaNs as equal, which interning wants.
pub(crate) fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits()
}

/// The value a number node stores: one key per value, so -0.0 is 0.0 and
/// every NaN is the same NaN.
pub(crate) fn canonical(v: f64) -> f64 {
    if v == 0.0 {
        0.0
    } else if v.is_nan() {
        f64::NAN
    } else {
        v
    }
}

/// The number as an `i32` exponent when it is an integer in range.
pub(crate) fn as_int(v: f64) -> Option<i32> {
    let in_range = v.abs() <= f64::from(i32::MAX);
    // `fract() == 0.0` is an exact integrality test (zero comparisons are exact).
    (in_range && v.fract() == 0.0).then_some(v as i32)
}

/// `a^n` for an integer exponent. The two cheap cases are spelled out so the tape's
/// `Square` and `Recip` instructions agree bit for bit with every other evaluation.
pub(crate) fn powi(a: f64, n: i32) -> f64 {
    match n {
        2 => a * a,
        -1 => 1.0 / a,
        _ => a.powi(n),
    }
}

/// `a^b`: integer powers by repeated multiplication, others by `powf`.
pub(crate) fn pow(a: f64, b: f64) -> f64 {
    match as_int(b) {
        Some(n) => powi(a, n),
        None => a.powf(b),
    }
}

/// -1, 0 or 1; NaN stays NaN (and -0.0 stays -0.0, which is 0).
pub(crate) fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        x
    }
}

/// Heaviside step with step(0) = 1.
pub(crate) fn step(x: f64) -> f64 {
    if x >= 0.0 { 1.0 } else { 0.0 }
}

/// A built-in function of one argument.
pub(crate) fn apply1(f: Func1, x: f64) -> f64 {
    match f {
        Func1::Sin => x.sin(),
        Func1::Cos => x.cos(),
        Func1::Tan => x.tan(),
        Func1::Sqrt => x.sqrt(),
        Func1::Exp => x.exp(),
        Func1::Ln => x.ln(),
        Func1::Abs => x.abs(),
        Func1::Sign => sign(x),
        Func1::Step => step(x),
    }
}

/// A built-in function of two arguments. `min`/`max` pick the first argument on
/// ties, matching the derivative rule in `diff`.
pub(crate) fn apply2(f: Func2, a: f64, b: f64) -> f64 {
    match f {
        Func2::Atan2 => a.atan2(b),
        Func2::Min => {
            if a <= b {
                a
            } else {
                b
            }
        }
        Func2::Max => {
            if a >= b {
                a
            } else {
                b
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integer_exponents() {
        assert_eq!(as_int(3.0), Some(3));
        assert_eq!(as_int(-2.0), Some(-2));
        assert_eq!(as_int(0.5), None);
        assert_eq!(as_int(1e20), None);
        assert_eq!(as_int(f64::NAN), None);
        assert!(same(pow(2.0, 10.0), 1024.0));
        assert!(same(pow(4.0, 0.5), 2.0));
        assert!(same(powi(3.0, -1), 1.0 / 3.0));
    }

    #[test]
    fn sign_step_min_max() {
        assert!(same(sign(-3.0), -1.0));
        assert!(same(sign(0.0), 0.0));
        assert!(same(sign(2.0), 1.0));
        assert!(same(step(0.0), 1.0));
        assert!(same(step(-1e-300), 0.0));
        assert!(same(apply2(Func2::Min, 1.0, 2.0), 1.0));
        assert!(same(apply2(Func2::Max, 1.0, 2.0), 2.0));
    }
}
