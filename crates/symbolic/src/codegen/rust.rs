//! The Rust syntax of generated code: one module, no dependencies, no `unsafe`.

use std::fmt::Write;

use super::{Arg, Array, Atom, Function, Helpers, Size, Target, Unit, Values};
use super::{comment, output_doc, round_trip};
use crate::{Func1, Func2};

pub(super) struct Rust;

/// An array parameter type.
fn array_type(len: usize) -> String {
    format!("[f64; {len}]")
}

impl Target for Rust {
    fn literal(&self, x: f64) -> Atom {
        if x.is_nan() {
            "f64::NAN".into()
        } else if x.is_infinite() {
            if x > 0.0 {
                "f64::INFINITY"
            } else {
                "f64::NEG_INFINITY"
            }
            .into()
        } else if x < 0.0 {
            format!("({})", round_trip(x))
        } else {
            round_trip(x)
        }
    }

    // Methods are called as `f64::sin(a)`: a literal receiver would need a
    // type suffix.
    fn func1(&self, f: Func1, a: &str, _: &mut Helpers) -> String {
        let name = match f {
            Func1::Sin => "sin",
            Func1::Cos => "cos",
            Func1::Tan => "tan",
            Func1::Sqrt => "sqrt",
            Func1::Exp => "exp",
            Func1::Ln => "ln",
            Func1::Abs => "abs",
            // -1, 0 or 1, and NaN stays NaN (as bondkit's `sign`).
            Func1::Sign => {
                return format!(
                    "if {a} > 0.0 {{ 1.0 }} else if {a} < 0.0 {{ -1.0 }} else {{ {a} }}"
                );
            }
            Func1::Step => return format!("if {a} >= 0.0 {{ 1.0 }} else {{ 0.0 }}"),
        };
        format!("f64::{name}({a})")
    }

    fn func2(&self, f: Func2, a: &str, b: &str) -> String {
        match f {
            Func2::Atan2 => format!("f64::atan2({a}, {b})"),
            // Ties pick the first argument, as bondkit's `min` and `max` do.
            Func2::Min => format!("if {a} <= {b} {{ {a} }} else {{ {b} }}"),
            Func2::Max => format!("if {a} >= {b} {{ {a} }} else {{ {b} }}"),
        }
    }

    fn powi(&self, a: &str, n: i32, _: &mut Helpers) -> String {
        format!("f64::powi({a}, {n})")
    }

    fn powf(&self, a: &str, b: &str) -> String {
        format!("f64::powf({a}, {b})")
    }

    fn pow(&self, a: &str, b: &str, helpers: &mut Helpers) -> String {
        helpers.pow = true;
        format!("pow({a}, {b})")
    }

    fn external(&self, name: &str, args: &[Atom]) -> String {
        format!("ext.{name}({})", args.join(", "))
    }

    fn open(&self, unit: &Unit, externals: &[(String, usize)], out: &mut String) {
        comment(&unit.header, "//! ", out);
        out.push_str(
            "//!\n//! Self-contained Rust (no dependencies); it computes bondkit's values\n\
             //! bit for bit.\n\n",
        );
        if !externals.is_empty() {
            out.push_str(
                "/// The external functions the model calls, supplied by the program\n\
                 /// that uses this module.\n#[allow(non_snake_case)]\npub trait Externals {\n",
            );
            for (name, arity) in externals {
                let params: Vec<String> = (0..*arity).map(|i| format!("a{i}: f64")).collect();
                let _ = writeln!(
                    out,
                    "    /// `{name}`.\n    fn {name}(&self, {}) -> f64;",
                    params.join(", ")
                );
            }
            out.push_str("}\n\n");
        }
    }

    fn size(&self, _: &Unit, size: &Size, out: &mut String) {
        let _ = writeln!(
            out,
            "/// {}\npub const {}: usize = {};",
            size.doc, size.name, size.value
        );
    }

    fn array(&self, _: &Unit, array: &Array, out: &mut String) {
        let (ty, items): (&str, Vec<String>) = match &array.values {
            Values::Numbers(v) => ("f64", v.iter().map(|&x| self.literal(x)).collect()),
            Values::Names(v) => ("&str", v.iter().map(|s| format!("{s:?}")).collect()),
        };
        let _ = writeln!(
            out,
            "/// {}\npub const {}: [{ty}; {}] = [{}];",
            array.doc,
            array.name,
            items.len(),
            items.join(", ")
        );
    }

    fn helpers(&self, helpers: &Helpers, out: &mut String) {
        if helpers.pow {
            out.push_str(POW);
        }
    }

    fn function_open(&self, _: &Unit, f: &Function, externals: bool, _: &[&str], out: &mut String) {
        let mut params: Vec<String> = f
            .args
            .iter()
            .map(|a| match a {
                Arg::Scalar { name, .. } => format!("{name}: f64"),
                Arg::Array { name, leaves } => format!("{name}: &{}", array_type(leaves.len())),
            })
            .collect();
        params.push(format!("{}: &mut {}", f.output, array_type(f.values.len())));
        if externals {
            params.push("ext: &impl Externals".into());
        }
        let _ = writeln!(
            out,
            "\n/// {}\n///\n/// Writes {}.\n#[allow(unused_variables, clippy::all)]\npub fn {}({}) {{",
            f.doc,
            output_doc(f).replace('[', "\\["),
            f.name,
            params.join(", ")
        );
    }

    fn temporary(&self, k: usize, value: &str, out: &mut String) {
        let _ = writeln!(out, "    let v{k}: f64 = {value};");
    }

    fn assign(&self, output: &str, i: usize, value: &str, out: &mut String) {
        let _ = writeln!(out, "    {output}[{i}] = {value};");
    }
}

/// `a^b`: integer exponents by `powi` (squares and reciprocals spelled out),
/// others by `powf`.
const POW: &str = "
/// `a^b` as bondkit computes it.
fn pow(a: f64, b: f64) -> f64 {
    if b.abs() <= f64::from(i32::MAX) && b.fract() == 0.0 {
        match b as i32 {
            2 => a * a,
            -1 => 1.0 / a,
            n => a.powi(n),
        }
    } else {
        a.powf(b)
    }
}
";
