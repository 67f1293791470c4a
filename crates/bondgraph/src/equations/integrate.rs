//! The energy of a nonlinear storage law, `H(x) = ∫₀ˣ Φ(s) ds`, for the forms
//! whose integral has a closed form here: sums of terms `c·xⁿ` (n > −1) and
//! `c·sin(a·x + b)`, `c·cos(a·x + b)`, `c·exp(a·x + b)`, with `c`, `a`, `b`
//! free of `x`. That covers polynomial springs, the pendulum's gravity moment
//! and exponential diode-like laws; anything else has no formula here (the
//! caller says which law, and why).

use symbolic::{Arena, ExprId, Func1, Node};

use crate::error::Result;

/// A one-line statement of what [`integral`] supports, for messages.
pub const SUPPORTED: &str =
    "sums of c·x^n (n > −1) and c·sin, c·cos or c·exp of a linear function of x";

/// `∫₀ˣ law ds`, or `None` when `law` is not of a supported form.
///
/// # Errors
/// As [`Arena::diff`] (an external function without its partials).
pub fn integral(a: &mut Arena, law: ExprId, x: ExprId) -> Result<Option<ExprId>> {
    if !a.depends_on(law, x) {
        return Ok(Some(a.mul(law, x)));
    }
    let node = a.node(law).clone();
    Ok(match node {
        Node::Add(terms) => {
            let mut parts = Vec::with_capacity(terms.len());
            for t in terms {
                match integral(a, t, x)? {
                    Some(p) => parts.push(p),
                    None => return Ok(None),
                }
            }
            Some(a.sum(&parts))
        }
        Node::Mul(factors) => {
            let (dependent, constant): (Vec<ExprId>, Vec<ExprId>) =
                factors.iter().partition(|&&f| a.depends_on(f, x));
            let [f] = dependent[..] else { return Ok(None) };
            let Some(inner) = integral(a, f, x)? else {
                return Ok(None);
            };
            let c = a.product(&constant);
            Some(a.mul(c, inner))
        }
        Node::Symbol(..) if law == x => {
            let half = a.num(0.5);
            let x2 = a.mul(x, x);
            Some(a.mul(half, x2))
        }
        Node::Pow(base, exponent) if base == x => match a.as_num(exponent) {
            Some(n) if n > -1.0 => {
                let n1 = a.num(n + 1.0);
                let power = a.pow(x, n1);
                Some(a.div(power, n1))
            }
            _ => None,
        },
        Node::Call1(f @ (Func1::Sin | Func1::Cos | Func1::Exp), arg) => {
            // arg = a·x + b: the slope must be free of x.
            let slope = a.diff(arg, x)?;
            if a.depends_on(slope, x) {
                return Ok(None);
            }
            let zero = a.num(0.0);
            let at_zero = std::collections::HashMap::from([(x, zero)]);
            let b = a.substitute(arg, &at_zero);
            // An antiderivative F, so that the integral is (F(arg) − F(b)) / slope.
            let anti = |a: &mut Arena, v: ExprId| match f {
                Func1::Sin => {
                    let c = a.call1(Func1::Cos, v);
                    a.neg(c)
                }
                Func1::Cos => a.call1(Func1::Sin, v),
                _ => a.call1(Func1::Exp, v),
            };
            let (upper, lower) = (anti(a, arg), anti(a, b));
            let difference = a.sub(upper, lower);
            Some(a.div(difference, slope))
        }
        _ => None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use symbolic::SymbolKind;

    /// The integral's derivative is the law again, and it is zero at x = 0.
    #[test]
    fn supported_laws_integrate_to_an_antiderivative_that_vanishes_at_zero() {
        let mut a = Arena::new();
        let x = a.symbol(SymbolKind::State, "x");
        let k = a.symbol(SymbolKind::Parameter, "k");
        let lookup = |_: &mut Arena, n: &str| match n {
            "x" => Some(x),
            "k" => Some(k),
            _ => None,
        };
        for text in [
            "k*x",
            "k*x + 3*x^3",
            "k*sin(x)",
            "2*cos(3*x - 1) + x^0.5",
            "exp(k*x + 1) - 1",
            "k",
        ] {
            let law = a.parse(text, &mut { lookup }).unwrap();
            let h = integral(&mut a, law, x).unwrap().expect(text);
            let dh = a.diff(h, x).unwrap();
            for xv in [0.3, 1.1, 2.7] {
                let at = |v: f64| move |s: ExprId| Some(if s == x { v } else { 1.7 });
                let (d, l) = (a.eval(dh, &at(xv)).unwrap(), a.eval(law, &at(xv)).unwrap());
                assert!(
                    (d - l).abs() <= 1e-12 * l.abs().max(1.0),
                    "{text}: {d} vs {l}"
                );
            }
            assert!(
                a.eval(h, &|s| Some(if s == x { 0.0 } else { 1.7 }))
                    .unwrap()
                    .abs()
                    < 1e-15
            );
        }
        for text in ["tanh_like(x)", "1/x", "sin(x^2)", "x*sin(x)"] {
            let law = a.parse(text, &mut { lookup });
            if let Ok(law) = law {
                assert!(integral(&mut a, law, x).unwrap().is_none(), "{text}");
            }
        }
    }
}
