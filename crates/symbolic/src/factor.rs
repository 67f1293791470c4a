//! Factoring: common factors pulled out of sums, `a·x + b·x → (a + b)·x`.
//!
//! Canonical products are flat (`c·p·Δx·l⁻¹`), which is right for simplifying but
//! wasteful to evaluate: the elongation rate of a formation link,
//! `c·p₁·Δx·l⁻¹ − c·p₂·Δx·l⁻¹ + c·p₃·Δy·l⁻¹ − c·p₄·Δy·l⁻¹`, costs three
//! operations a term. Factoring greedily by what most terms share (a factor, or
//! the magnitude of the coefficient) gives `c·(Δx·(p₁ − p₂) + Δy·(p₃ − p₄))·l⁻¹`. The result is mathematically equal,
//! not bit-identical (it rounds differently), so it is applied only where
//! expressions are compiled for simulation, never to what is printed.

use rustc_hash::FxHashMap;

use super::arena::children;
use super::num::same;
use super::{Arena, ExprId, Node, Operands};

/// A term of a sum: coefficient × factors.
struct Part {
    coef: f64,
    factors: Vec<ExprId>,
}

/// What a group of terms shares.
#[derive(Clone, Copy, PartialEq)]
enum Common {
    Factor(ExprId),
    /// The magnitude of the coefficient.
    Coefficient(f64),
}

impl Arena {
    /// `roots` with common factors pulled out of every sum below them.
    pub fn factor_sums(&mut self, roots: &[ExprId]) -> Vec<ExprId> {
        let order = self.post_order(roots);
        let mut new: FxHashMap<ExprId, ExprId> =
            FxHashMap::with_capacity_and_hasher(order.len(), Default::default());
        for id in order {
            let kids: Operands = children(self.node(id)).map(|c| new[&c]).collect();
            let r = match self.node(id) {
                Node::Add(_) => self.factored_sum(&kids),
                _ if children(self.node(id)).zip(&kids).any(|(a, &b)| a != b) => {
                    self.rebuild(id, &kids)
                }
                _ => id,
            };
            new.insert(id, r);
        }
        roots.iter().map(|r| new[r]).collect()
    }

    fn part(&self, t: ExprId) -> Part {
        match self.node(t) {
            Node::Mul(ops) => match self.as_num(ops[0]) {
                Some(coef) => Part {
                    coef,
                    factors: ops[1..].to_vec(),
                },
                None => Part {
                    coef: 1.0,
                    factors: ops.to_vec(),
                },
            },
            _ => Part {
                coef: 1.0,
                factors: vec![t],
            },
        }
    }

    /// The sum of `terms`, factored.
    fn factored_sum(&mut self, terms: &[ExprId]) -> ExprId {
        let mut rest: Vec<ExprId> = Vec::new();
        let mut parts: Vec<Part> = Vec::new();
        for &t in terms {
            if self.as_num(t).is_some() {
                rest.push(t);
            } else {
                parts.push(self.part(t));
            }
        }
        let mut factored = false;
        while let Some(common) = most_shared(&parts) {
            factored = true;
            let (group, others): (Vec<Part>, Vec<Part>) =
                parts.into_iter().partition(|p| shares(p, common));
            parts = others;
            let reduced: Vec<ExprId> = group
                .into_iter()
                .map(|mut p| {
                    match common {
                        Common::Factor(f) => {
                            let at = p.factors.iter().position(|&g| g == f).expect("shared");
                            p.factors.remove(at);
                        }
                        Common::Coefficient(c) => p.coef /= c,
                    }
                    self.assemble(p)
                })
                .collect();
            let inner = self.factored_sum(&reduced);
            let outer = match common {
                Common::Factor(f) => f,
                Common::Coefficient(c) => self.make_num(c),
            };
            rest.push(self.make_product(&[outer, inner]));
        }
        if !factored {
            return self.make_sum(terms);
        }
        for p in parts {
            let t = self.assemble(p);
            rest.push(t);
        }
        self.make_sum(&rest)
    }

    fn assemble(&mut self, p: Part) -> ExprId {
        let mut ops = p.factors;
        ops.push(self.make_num(p.coef));
        self.make_product(&ops)
    }
}

fn shares(p: &Part, common: Common) -> bool {
    match common {
        Common::Factor(f) => p.factors.contains(&f),
        Common::Coefficient(c) => same(p.coef.abs(), c),
    }
}

/// The factor or coefficient magnitude most terms share, when at least two do
/// (ties go to the factor with the smallest id, so the result is deterministic).
fn most_shared(parts: &[Part]) -> Option<Common> {
    let mut count: FxHashMap<ExprId, usize> = FxHashMap::default();
    let mut coefs: Vec<(f64, usize)> = Vec::new();
    for p in parts {
        let mut seen: Vec<ExprId> = Vec::with_capacity(p.factors.len());
        for &f in &p.factors {
            if !seen.contains(&f) {
                seen.push(f);
                *count.entry(f).or_insert(0) += 1;
            }
        }
        let c = p.coef.abs();
        if !same(c, 1.0) {
            match coefs.iter_mut().find(|(v, _)| same(*v, c)) {
                Some((_, n)) => *n += 1,
                None => coefs.push((c, 1)),
            }
        }
    }
    let factor = count
        .into_iter()
        .filter(|&(_, n)| n >= 2)
        .max_by_key(|&(f, n)| (n, std::cmp::Reverse(f)));
    let coef = coefs
        .into_iter()
        .filter(|&(_, n)| n >= 2)
        .max_by_key(|&(_, n)| n);
    match (factor, coef) {
        (Some((f, n)), Some((_, m))) if n >= m => Some(Common::Factor(f)),
        (_, Some((c, _))) => Some(Common::Coefficient(c)),
        (Some((f, _)), None) => Some(Common::Factor(f)),
        (None, None) => None,
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Arena, SymbolKind};

    fn parse(a: &mut Arena, src: &str) -> super::ExprId {
        a.parse(src, &mut |a, n| Some(a.symbol(SymbolKind::State, n)))
            .expect(src)
    }

    #[test]
    fn pulls_out_shared_factors_and_coefficients() {
        let mut a = Arena::new();
        let e = parse(
            &mut a,
            "2 * p * dx / l - 2 * r * dx / l + 2 * s * dy / l - 2 * u * dy / l",
        );
        let f = a.factor_sums(&[e])[0];
        // Seven operations instead of fifteen.
        let want = parse(&mut a, "2 * (dx * (p - r) + dy * (s - u)) / l");
        assert_eq!(a.to_text(f), a.to_text(want));
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for (k, name) in ["p", "r", "s", "u", "dx", "dy", "l"].iter().enumerate() {
            let id = a.symbol(SymbolKind::State, name);
            x.push(id);
            y.push(0.3 + 0.7 * k as f64);
        }
        let value = |id| x.iter().position(|&s| s == id).map(|k| y[k]);
        let (before, after) = (a.eval(e, &value).unwrap(), a.eval(f, &value).unwrap());
        assert!((before - after).abs() <= 1e-14 * before.abs());
    }

    #[test]
    fn leaves_sums_without_common_factors_alone() {
        let mut a = Arena::new();
        let e = parse(&mut a, "3 * x + 2 * y * z - w + 1");
        assert_eq!(a.factor_sums(&[e]), vec![e]);
    }
}
