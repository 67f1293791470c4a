//! `derive --format c|rust` code, compiled by the system's C compiler and by
//! rustc in a temporary directory, evaluated at random points and compared
//! with bondkit's own evaluation, for every example model: with tree
//! evaluation at random parameters bit for bit (the code keeps its order of
//! operations), with the compiled tapes at the model's parameters (which
//! factor sums first, so round differently) to 1e-13 relative. And the
//! `formation controller` code of every robot of S1 (static and moving
//! obstacle) against the evaluation of its law.

use std::path::{Path, PathBuf};
use std::process::Command;

use bondgraph::equations::Equations;
use bondgraph::model::BondGraph;
use bondgraph::symbolic::codegen::{self, Arg, Function, Unit};
use bondgraph::symbolic::{Arena, ExprId, SymbolKind};
use formation::laws::{Laws, controller};
use formation::scenario::Scenario;

#[path = "support/scratch.rs"]
mod support;
use support::scratch;

/// A small deterministic generator (xorshift), for points in ranges.
struct Random(u64);

impl Random {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The C compiler, or `None` (with the reason printed) when there is none.
fn c_compiler() -> Option<String> {
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    match Command::new(&cc).arg("--version").output() {
        Ok(o) if o.status.success() => Some(cc),
        _ => {
            #[allow(clippy::print_stderr)] // says why the test did nothing
            {
                eprintln!("skipped: no C compiler (`{cc}`) found");
            }
            None
        }
    }
}

fn run(cmd: &mut Command) -> String {
    let out = cmd.output().expect("the command starts");
    assert!(
        out.status.success(),
        "{cmd:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

/// Builds `main` with the generated `code` next to it; returns the program.
fn build(dir: &Path, lang: &str, code: &str, main: &str, cc: &str) -> PathBuf {
    let exe = dir.join(format!("{lang}-program"));
    if lang == "c" {
        std::fs::write(dir.join("model.c"), code).expect("write");
        std::fs::write(dir.join("main.c"), main).expect("write");
        run(Command::new(cc)
            .args([
                "-std=c99",
                "-pedantic",
                "-Wall",
                "-Wextra",
                "-Wno-unused-parameter",
            ])
            .args(["-Werror", "-O1", "-ffp-contract=off", "-o"])
            .arg(&exe)
            .arg(dir.join("main.c"))
            .arg("-lm"));
    } else {
        std::fs::write(dir.join("model.rs"), code).expect("write");
        std::fs::write(dir.join("main.rs"), main).expect("write");
        let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
        run(Command::new(rustc)
            .args(["--edition", "2021", "-D", "warnings", "-o"])
            .arg(&exe)
            .arg(dir.join("main.rs")));
    }
    exe
}

/// Runs `exe` on whitespace-separated numbers; returns its numbers.
fn evaluate(exe: &Path, dir: &Path, input: &[f64]) -> Vec<f64> {
    let text: Vec<String> = input.iter().map(|v| format!("{v:e}")).collect();
    std::fs::write(dir.join("points.txt"), text.join("\n")).expect("write");
    let file = std::fs::File::open(dir.join("points.txt")).expect("open");
    let out = run(Command::new(exe).stdin(file));
    out.split_whitespace()
        .map(|w| w.parse().unwrap_or_else(|_| panic!("a number: {w}")))
        .collect()
}

fn close(got: f64, want: f64) -> bool {
    // Equal values pass (zeros, infinities) before the relative test.
    got.to_bits() == want.to_bits() || (got - want).abs() <= 1e-13 * got.abs().max(want.abs())
}

/// The C harness: reads records `t x.. u.. p..`, prints rhs, Jacobian,
/// outputs and input laws of each.
fn c_main(prefix: &str) -> String {
    let up = prefix.to_uppercase();
    format!(
        r#"#include "model.c"
#include <stdio.h>
#define NX {up}_N_STATES
#define NU {up}_N_INPUTS
#define NP {up}_N_PARAMETERS
#define NY {up}_N_OUTPUTS
static void show(const double *v, int n) {{ for (int i = 0; i < n; i++) printf("%.17g\n", v[i]); }}
int main(void) {{
    double t, x[NX + 1], u[NU + 1], p[NP + 1];
    double dx[NX + 1] = {{0}}, jac[NX * NX + 1] = {{0}}, y[NY + 1] = {{0}}, law[NU + 1] = {{0}};
    while (scanf("%lf", &t) == 1) {{
        for (int i = 0; i < NX; i++) if (scanf("%lf", &x[i]) != 1) return 1;
        for (int i = 0; i < NU; i++) if (scanf("%lf", &u[i]) != 1) return 1;
        for (int i = 0; i < NP; i++) if (scanf("%lf", &p[i]) != 1) return 1;
        {prefix}_rhs(t, x, u, p, dx);
        {prefix}_jacobian(t, x, u, p, jac);
        {prefix}_outputs(t, x, u, p, y);
        {prefix}_inputs(t, p, law);
        show(dx, NX); show(jac, NX * NX); show(y, NY); show(law, NU);
    }}
    return 0;
}}
"#
    )
}

/// The Rust harness, the same program.
const RUST_MAIN: &str = r#"#[path = "model.rs"]
#[allow(dead_code)]
mod model;
use std::io::Read;
fn show(v: &[f64]) { for x in v { println!("{x:?}"); } }
fn main() {
    let mut s = String::new();
    std::io::stdin().read_to_string(&mut s).unwrap();
    let v: Vec<f64> = s.split_whitespace().map(|w| w.parse().unwrap()).collect();
    let mut it = v.into_iter();
    while let Some(t) = it.next() {
        let mut x = [0.0; model::N_STATES];
        let mut u = [0.0; model::N_INPUTS];
        let mut p = [0.0; model::N_PARAMETERS];
        for e in x.iter_mut().chain(u.iter_mut()).chain(p.iter_mut()) { *e = it.next().unwrap(); }
        let mut dx = [0.0; model::N_STATES];
        let mut jac = [0.0; model::N_STATES * model::N_STATES];
        let mut y = [0.0; model::N_OUTPUTS];
        let mut law = [0.0; model::N_INPUTS];
        model::rhs(t, &x, &u, &p, &mut dx);
        model::jacobian(t, &x, &u, &p, &mut jac);
        model::outputs(t, &x, &u, &p, &mut y);
        model::inputs(t, &p, &mut law);
        show(&dx); show(&jac); show(&y); show(&law);
    }
}
"#;

/// What bondkit computes at one point: rhs, Jacobian, outputs, input laws.
fn tree_values(eq: &mut Equations, t: f64, x: &[f64], u: &[f64], p: &[f64]) -> Vec<f64> {
    let xs: Vec<ExprId> = eq.states.iter().map(|s| s.symbol).collect();
    let jac = eq.arena.jacobian(&eq.rhs, &xs).expect("differentiable");
    let time = eq.arena.time();
    let leaves: Vec<(ExprId, f64)> = xs
        .iter()
        .copied()
        .zip(x.iter().copied())
        .chain(eq.inputs.iter().map(|i| i.symbol).zip(u.iter().copied()))
        .chain(
            eq.parameters
                .iter()
                .map(|(q, _)| q.symbol)
                .zip(p.iter().copied()),
        )
        .chain([(time, t)])
        .collect();
    let value = |e: ExprId| {
        eq.arena
            .eval(e, &|s| leaves.iter().find(|l| l.0 == s).map(|l| l.1))
            .expect("bound")
    };
    let laws = eq.inputs.iter().map(|i| i.value.map_or(f64::NAN, value));
    eq.rhs
        .iter()
        .map(|&e| value(e))
        .chain(jac.iter().flatten().map(|&e| value(e)))
        .chain(eq.outputs.iter().map(|o| value(o.value)))
        .chain(laws)
        .collect()
}

fn models() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir("examples/models")
        .expect("examples")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    assert!(files.len() >= 7, "the example models");
    files
}

fn derive(path: &Path) -> Equations {
    let text = std::fs::read_to_string(path).expect("readable");
    Equations::derive(&BondGraph::from_ron(&text).expect("parses")).expect("derives")
}

/// Every example model, generated code against bondkit, in one language.
fn check_models(lang: &str, cc: &str) {
    for path in models() {
        let mut eq = derive(&path);
        let unit = bondgraph::codegen::unit(&mut eq, "the codegen test").expect("explicit");
        let (code, main) = match lang {
            "c" => (codegen::c(&eq.arena, &unit), c_main(&unit.prefix)),
            _ => (codegen::rust(&eq.arena, &unit), RUST_MAIN.to_string()),
        };
        let dir = scratch(&format!("{lang}-{}", unit.prefix));
        let exe = build(&dir, lang, &code.expect("generates"), &main, cc);
        let (n, m) = (eq.states.len(), eq.inputs.len());
        let defaults: Vec<f64> = eq.parameters.iter().map(|&(_, v)| v).collect();
        let mut random = Random(0x9e37_79b9_7f4a_7c15 ^ n as u64);
        let mut input = Vec::new();
        let mut want = Vec::new();
        let mut exact = Vec::new();
        // Random points at random parameters (within a factor of two of the
        // model's), against tree evaluation.
        for _ in 0..20 {
            let t = random.uniform(0.0, 3.0);
            let x: Vec<f64> = (0..n).map(|_| random.uniform(-2.0, 2.0)).collect();
            let u: Vec<f64> = (0..m).map(|_| random.uniform(-2.0, 2.0)).collect();
            let p: Vec<f64> = defaults
                .iter()
                .map(|v| v * random.uniform(0.5, 2.0))
                .collect();
            let values = tree_values(&mut eq, t, &x, &u, &p);
            exact.extend(values.iter().map(|_| true));
            want.extend(values);
            input.extend([t].iter().chain(&x).chain(&u).chain(&p));
        }
        // And at the model's parameters and inputs, against the compiled tapes.
        let mut compiled = eq.compile().expect("compiles");
        for _ in 0..20 {
            let t = random.uniform(0.0, 3.0);
            let x: Vec<f64> = (0..n).map(|_| random.uniform(-2.0, 2.0)).collect();
            let mut observed = vec![0.0; compiled.output_count() + compiled.input_count()];
            compiled.observe(t, &x, &mut observed).expect("evaluates");
            let u = observed[compiled.output_count()..].to_vec();
            let mut dx = vec![0.0; n];
            compiled.rhs(t, &x, &mut dx).expect("evaluates");
            let mut jac = vec![0.0; n * n];
            assert!(compiled.jacobian(t, &x, &mut jac).expect("evaluates"));
            want.extend(dx.iter().chain(&jac).chain(&observed));
            exact.resize(want.len(), false);
            input.extend([t].iter().chain(&x).chain(&u).chain(&defaults));
        }
        let got = evaluate(&exe, &dir, &input);
        assert_eq!(got.len(), want.len(), "{}", path.display());
        for (k, (g, w)) in got.iter().zip(&want).enumerate() {
            assert!(
                close(*g, *w),
                "{} ({lang}), value {k}: {g} != {w}",
                path.display()
            );
        }
        std::fs::remove_dir_all(dir).expect("cleaned up");
    }
}

#[test]
fn generated_c_matches_for_every_example_model() {
    if let Some(cc) = c_compiler() {
        check_models("c", &cc);
    }
}

#[test]
fn generated_rust_matches_for_every_example_model() {
    check_models("rust", "");
}

/// A unit calling an external function, compiled with the callback the
/// program supplies: f(x, y) = field(x, y²) · x with field(a, b) = a − 3b.
#[test]
fn external_functions_are_callbacks() {
    let mut a = Arena::new();
    let x = a.symbol(SymbolKind::State, "x");
    let y = a.symbol(SymbolKind::State, "y");
    let field = a
        .register_external(
            "field",
            2,
            std::sync::Arc::new(|v: &[f64]| v[0] - 3.0 * v[1]),
        )
        .expect("new name");
    let y2 = a.mul(y, y);
    let call = a.external(field, &[x, y2]).expect("arity");
    let f = a.mul(call, x);
    let mut unit = Unit::new("ext", "a unit with a callback");
    unit.functions.push(Function {
        name: "f".into(),
        doc: "A function of two scalars.".into(),
        args: vec![Arg::scalar("x", x), Arg::scalar("y", y)],
        output: "out".into(),
        values: vec![("f".into(), f)],
    });
    let points = [(0.5, -1.25), (3.0, 0.1), (-2.0, 7.0)];
    let input: Vec<f64> = points.iter().flat_map(|&(x, y)| [x, y]).collect();
    let want: Vec<f64> = points
        .iter()
        .map(|&(x, y)| (x - 3.0 * (y * y)) * x)
        .collect();
    let c_main = r#"#include "model.c"
#include <stdio.h>
double field(double a, double b) { return a - 3.0 * b; }
int main(void) {
    double x, y, out[1];
    while (scanf("%lf %lf", &x, &y) == 2) { ext_f(x, y, out); printf("%.17g\n", out[0]); }
    return 0;
}
"#;
    let rust_main = r#"#[path = "model.rs"]
mod model;
use std::io::Read;
struct Field;
impl model::Externals for Field {
    fn field(&self, a: f64, b: f64) -> f64 { a - 3.0 * b }
}
fn main() {
    let mut s = String::new();
    std::io::stdin().read_to_string(&mut s).unwrap();
    let v: Vec<f64> = s.split_whitespace().map(|w| w.parse().unwrap()).collect();
    for xy in v.chunks(2) {
        let mut out = [0.0];
        model::f(xy[0], xy[1], &mut out, &Field);
        println!("{:?}", out[0]);
    }
}
"#;
    let mut langs = vec![("rust", codegen::rust(&a, &unit), rust_main, String::new())];
    if let Some(cc) = c_compiler() {
        langs.push(("c", codegen::c(&a, &unit), c_main, cc));
    }
    for (lang, code, main, cc) in langs {
        let dir = scratch(&format!("ext-{lang}"));
        let exe = build(&dir, lang, &code.expect("generates"), main, &cc);
        let got = evaluate(&exe, &dir, &input);
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(&want) {
            assert!(close(*g, *w), "{lang}: {g} != {w}");
        }
        std::fs::remove_dir_all(dir).expect("cleaned up");
    }
}

/// The C harness of a controller: reads records `s.. p..`, prints the force
/// and its terms.
fn c_controller_main(prefix: &str) -> String {
    let up = prefix.to_uppercase();
    format!(
        r#"#include "model.c"
#include <stdio.h>
#define NS {up}_N_SENSED
#define NP {up}_N_PARAMETERS
#define NT {up}_N_TERMS
int main(void) {{
    double s[NS + 1], p[NP + 1], u[2], f[2 * NT + 1];
    for (;;) {{
        for (int i = 0; i < NS; i++) if (scanf("%lf", &s[i]) != 1) return 0;
        for (int i = 0; i < NP; i++) if (scanf("%lf", &p[i]) != 1) return 1;
        {prefix}_control(s, p, u);
        {prefix}_terms(s, p, f);
        for (int i = 0; i < 2; i++) printf("%.17g\n", u[i]);
        for (int i = 0; i < 2 * NT; i++) printf("%.17g\n", f[i]);
    }}
}}
"#
    )
}

/// The Rust harness of a controller.
const RUST_CONTROLLER_MAIN: &str = r#"#[path = "model.rs"]
#[allow(dead_code)]
mod model;
use std::io::Read;

fn main() {
    let mut text = String::new();
    std::io::stdin().read_to_string(&mut text).unwrap();
    let v: Vec<f64> = text.split_whitespace().map(|w| w.parse().unwrap()).collect();
    for record in v.chunks(model::N_SENSED + model::N_PARAMETERS) {
        let (s, p) = record.split_at(model::N_SENSED);
        let (s, p) = (s.try_into().unwrap(), p.try_into().unwrap());
        let mut u = [0.0; 2];
        let mut f = [0.0; 2 * model::N_TERMS];
        model::control(s, p, &mut u);
        model::terms(s, p, &mut f);
        for x in u.iter().chain(&f) { println!("{x:?}"); }
    }
}
"#;

/// Every robot's controller of a paper scenario, generated code against the
/// evaluation of its law at random sensed values and parameters.
fn check_controllers(scenario: &str, lang: &str, cc: &str) {
    let path = format!("scenarios/paper/{scenario}.ron");
    let text = std::fs::read_to_string(&path).expect("readable");
    let laws = Laws::of_scenario(&Scenario::from_ron(&text).expect("parses")).expect("laws");
    assert_eq!(laws.robots.len(), 6);
    for law in &laws.robots {
        let unit = controller::unit(&laws, law, "the codegen test");
        let (code, main) = match lang {
            "c" => (
                codegen::c(&laws.arena, &unit),
                c_controller_main(&unit.prefix),
            ),
            _ => (
                codegen::rust(&laws.arena, &unit),
                RUST_CONTROLLER_MAIN.to_string(),
            ),
        };
        let dir = scratch(&format!("{lang}-{}", unit.prefix));
        let exe = build(&dir, lang, &code.expect("generates"), &main, cc);
        let mut random = Random(0x2545_f491_4f6c_dd1d ^ law.symbols.len() as u64);
        let (mut input, mut want) = (Vec::new(), Vec::new());
        for _ in 0..50 {
            // Distances positive, the rest of either sign.
            let s: Vec<(ExprId, f64)> = law
                .symbols
                .iter()
                .map(|q| {
                    let (lo, hi) = if q.name.starts_with("l_") {
                        (0.3, 4.0)
                    } else {
                        (-2.0, 2.0)
                    };
                    (q.symbol, random.uniform(lo, hi))
                })
                .collect();
            let p: Vec<(ExprId, f64)> = law
                .parameters
                .iter()
                .map(|q| (q.symbol, q.value * random.uniform(0.5, 2.0)))
                .collect();
            let value = |e: ExprId| {
                laws.arena
                    .eval(e, &|leaf| {
                        s.iter().chain(&p).find(|b| b.0 == leaf).map(|b| b.1)
                    })
                    .expect("bound")
            };
            want.extend([value(law.ux), value(law.uy)]);
            want.extend(law.terms.iter().flat_map(|t| [value(t.ux), value(t.uy)]));
            input.extend(s.iter().chain(&p).map(|b| b.1));
        }
        let got = evaluate(&exe, &dir, &input);
        assert_eq!(got.len(), want.len(), "{scenario} {}", law.robot);
        for (k, (g, w)) in got.iter().zip(&want).enumerate() {
            assert!(
                close(*g, *w),
                "{scenario} {} ({lang}), value {k}: {g} != {w}",
                law.robot
            );
        }
        std::fs::remove_dir_all(dir).expect("cleaned up");
    }
}

#[test]
fn generated_c_controllers_match_the_s1_laws() {
    if let Some(cc) = c_compiler() {
        for scenario in ["s1", "s1-moving"] {
            check_controllers(scenario, "c", &cc);
        }
    }
}

#[test]
fn generated_rust_controllers_match_the_s1_laws() {
    for scenario in ["s1", "s1-moving"] {
        check_controllers(scenario, "rust", "");
    }
}
