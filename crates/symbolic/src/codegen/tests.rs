use super::*;
use crate::SymbolKind;

fn unit_of(name: &str, args: Vec<Arg>, values: Vec<(String, ExprId)>) -> Unit {
    let mut unit = Unit::new("m", "a test");
    unit.functions.push(Function {
        name: name.into(),
        doc: "A function.".into(),
        args,
        output: "out".into(),
        values,
    });
    unit
}

/// A chain `x_{k+1} = x_k · x_k + x_k` of 40 levels is a tree of 2⁴⁰ leaves,
/// but 40 shared nodes: the code has one temporary per level.
#[test]
fn shared_nodes_give_linear_code() {
    let mut a = Arena::new();
    let x = a.symbol(SymbolKind::State, "x");
    let mut e = x;
    for _ in 0..40 {
        let sq = a.mul(e, e);
        e = a.add(sq, e);
    }
    let unit = unit_of("f", vec![Arg::scalar("x", x)], vec![("y".into(), e)]);
    let c = c(&a, &unit).expect("generates");
    let temps = c.matches("const double v").count();
    assert_eq!(temps, 80, "{c}");
    let rust = rust(&a, &unit).expect("generates");
    assert_eq!(rust.matches("let v").count(), 80);
}

#[test]
fn unbound_leaves_and_bad_names_are_errors() {
    let mut a = Arena::new();
    let x = a.symbol(SymbolKind::State, "x");
    let y = a.symbol(SymbolKind::State, "y");
    let e = a.add(x, y);
    let unit = unit_of("f", vec![Arg::scalar("x", x)], vec![("s".into(), e)]);
    assert_eq!(c(&a, &unit), Err(Error::UnboundSymbol { name: "y".into() }));
    let unit = unit_of("f 2", vec![Arg::scalar("x", x)], vec![("s".into(), x)]);
    assert_eq!(rust(&a, &unit), Err(Error::BadName { name: "f 2".into() }));
    let unit = unit_of("f", vec![Arg::scalar("1x", x)], vec![("s".into(), x)]);
    assert_eq!(c(&a, &unit), Err(Error::BadName { name: "1x".into() }));
}

#[test]
fn externals_are_declared_callbacks() {
    let mut a = Arena::new();
    let x = a.symbol(SymbolKind::State, "x");
    let f = a
        .register_external("field", 2, std::sync::Arc::new(|v: &[f64]| v[0] * v[1]))
        .expect("new name");
    let call = a.external(f, &[x, x]).expect("arity");
    let unit = unit_of("f", vec![Arg::scalar("x", x)], vec![("s".into(), call)]);
    let c = c(&a, &unit).expect("generates");
    assert!(c.contains("double field(double, double);"), "{c}");
    assert!(c.contains("field(x, x)"));
    let rust = rust(&a, &unit).expect("generates");
    assert!(
        rust.contains("fn field(&self, a0: f64, a1: f64) -> f64;"),
        "{rust}"
    );
    assert!(rust.contains("ext: &impl Externals"));
}

#[test]
fn literals_read_back_exactly() {
    for x in [0.1, 1e-300, 2.0, 12345678.9, f64::MAX, 5e-324] {
        let s = round_trip(x);
        assert_eq!(s.parse::<f64>().map(f64::to_bits), Ok(x.to_bits()), "{s}");
    }
    assert_eq!(round_trip(3.0), "3.0");
    assert_eq!(c::C { prefix: "m".into() }.literal(-2.5), "(-2.5)");
}
