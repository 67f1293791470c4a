//! The C syntax of generated code: C99 with `<math.h>`, one `.c` file.

use std::fmt::Write;

use super::{Arg, Array, Atom, Function, Helpers, Size, Target, Unit, Values};
use super::{comment, output_doc, round_trip, stored_len};
use crate::{Func1, Func2};

/// C code for a unit; helpers are named after its prefix, so that the
/// files of two models can share a translation unit.
pub(super) struct C {
    pub(super) prefix: String,
}

/// A C string literal.
fn string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\{:03o}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// An array parameter: with its length, or a plain pointer when empty (C has
/// no arrays of length zero).
fn array_param(ty: &str, name: &str, len: usize) -> String {
    if len == 0 {
        format!("{ty} *{name}")
    } else {
        format!("{ty} {name}[{len}]")
    }
}

impl Target for C {
    fn literal(&self, x: f64) -> Atom {
        if x.is_nan() {
            "NAN".into()
        } else if x.is_infinite() {
            if x > 0.0 { "INFINITY" } else { "(-INFINITY)" }.into()
        } else if x < 0.0 {
            format!("({})", round_trip(x))
        } else {
            round_trip(x)
        }
    }

    fn func1(&self, f: Func1, a: &str, _: &mut Helpers) -> String {
        let name = match f {
            Func1::Sin => "sin",
            Func1::Cos => "cos",
            Func1::Tan => "tan",
            Func1::Sqrt => "sqrt",
            Func1::Exp => "exp",
            Func1::Ln => "log",
            Func1::Abs => "fabs",
            // -1, 0 or 1, and NaN stays NaN (as `num::sign`).
            Func1::Sign => return format!("{a} > 0.0 ? 1.0 : ({a} < 0.0 ? -1.0 : {a})"),
            Func1::Step => return format!("{a} >= 0.0 ? 1.0 : 0.0"),
        };
        format!("{name}({a})")
    }

    fn func2(&self, f: Func2, a: &str, b: &str) -> String {
        match f {
            Func2::Atan2 => format!("atan2({a}, {b})"),
            // Ties pick the first argument, as `num::apply2` does.
            Func2::Min => format!("{a} <= {b} ? {a} : {b}"),
            Func2::Max => format!("{a} >= {b} ? {a} : {b}"),
        }
    }

    fn powi(&self, a: &str, n: i32, helpers: &mut Helpers) -> String {
        helpers.powi = true;
        format!("{}_powi({a}, {n})", self.prefix)
    }

    fn powf(&self, a: &str, b: &str) -> String {
        format!("pow({a}, {b})")
    }

    fn pow(&self, a: &str, b: &str, helpers: &mut Helpers) -> String {
        helpers.powi = true;
        helpers.pow = true;
        format!("{}_pow({a}, {b})", self.prefix)
    }

    fn external(&self, name: &str, args: &[Atom]) -> String {
        format!("{name}({})", args.join(", "))
    }

    fn open(&self, unit: &Unit, externals: &[(String, usize)], out: &mut String) {
        out.push_str("/*\n");
        comment(&unit.header, " * ", out);
        out.push_str(
            " *\n * Self-contained C99; link with -lm. Compiled without contraction of\n \
             * a*b + c into fused multiply-adds (-ffp-contract=off), it computes\n \
             * bondkit's values bit for bit.\n */\n#include <math.h>\n\n",
        );
        if !externals.is_empty() {
            out.push_str(
                "/* External functions: supplied by the program that links this file. */\n",
            );
            for (name, arity) in externals {
                let params = vec!["double"; *arity].join(", ");
                let params = if params.is_empty() {
                    "void".into()
                } else {
                    params
                };
                let _ = writeln!(out, "double {name}({params});");
            }
            out.push('\n');
        }
    }

    fn size(&self, unit: &Unit, size: &Size, out: &mut String) {
        let _ = writeln!(
            out,
            "/* {} */\n#define {}_{} {}",
            size.doc,
            unit.prefix.to_uppercase(),
            size.name,
            size.value
        );
    }

    fn array(&self, unit: &Unit, array: &Array, out: &mut String) {
        let items: Vec<String> = match &array.values {
            Values::Numbers(v) if v.is_empty() => vec!["0.0".into()],
            Values::Numbers(v) => v.iter().map(|&x| self.literal(x)).collect(),
            Values::Names(v) if v.is_empty() => vec!["0".into()],
            Values::Names(v) => v.iter().map(|s| string(s)).collect(),
        };
        let ty = match array.values {
            Values::Numbers(_) => "const double",
            Values::Names(_) => "const char *const",
        };
        let empty = if array.values.len() == 0 {
            " (empty: one unused entry)"
        } else {
            ""
        };
        let _ = writeln!(
            out,
            "/* {}{empty} */\n{ty} {}_{}[{}] = {{{}}};",
            array.doc,
            unit.prefix.to_uppercase(),
            array.name,
            stored_len(array),
            items.join(", ")
        );
    }

    fn helpers(&self, helpers: &Helpers, out: &mut String) {
        if helpers.powi {
            out.push('\n');
            out.push_str(&POWI.replace("PREFIX", &self.prefix));
        }
        if helpers.pow {
            out.push_str(&POW.replace("PREFIX", &self.prefix));
        }
    }

    fn function_open(&self, unit: &Unit, f: &Function, _: bool, unused: &[&str], out: &mut String) {
        let mut params: Vec<String> = f
            .args
            .iter()
            .map(|a| match a {
                Arg::Scalar { name, .. } => format!("double {name}"),
                Arg::Array { name, leaves } => array_param("const double", name, leaves.len()),
            })
            .collect();
        params.push(array_param("double", &f.output, f.values.len()));
        let _ = writeln!(
            out,
            "\n/* {}\n * Writes {}. */\nvoid {}_{}({})\n{{",
            f.doc,
            output_doc(f),
            unit.prefix,
            f.name,
            params.join(", ")
        );
        // Quiets -Wunused-parameter for what the values do not read.
        let no_output = f.values.is_empty().then_some(f.output.as_str());
        for name in unused.iter().copied().chain(no_output) {
            let _ = writeln!(out, "    (void){name};");
        }
    }

    fn temporary(&self, k: usize, value: &str, out: &mut String) {
        let _ = writeln!(out, "    const double v{k} = {value};");
    }

    fn assign(&self, output: &str, i: usize, value: &str, out: &mut String) {
        let _ = writeln!(out, "    {output}[{i}] = {value};");
    }
}

/// `a^n` by binary powering, the algorithm of the `powi` that bondkit's own
/// evaluation calls (so the same rounding).
const POWI: &str = "static double PREFIX_powi(double a, int n)
{
    int recip = n < 0;
    double r = 1.0;
    for (;;) {
        if (n & 1) r *= a;
        n /= 2;
        if (n == 0) break;
        a *= a;
    }
    return recip ? 1.0 / r : r;
}
";

/// `a^b`: integer exponents by `PREFIX_powi` (squares and reciprocals spelled
/// out), others by `pow`.
const POW: &str = "
static double PREFIX_pow(double a, double b)
{
    if (fabs(b) <= 2147483647.0 && b == floor(b)) {
        int n = (int)b;
        if (n == 2) return a * a;
        if (n == -1) return 1.0 / a;
        return PREFIX_powi(a, n);
    }
    return pow(a, b);
}
";
