//! The `bondkit` binary as a user meets it: outputs, error messages, exit codes.

use std::path::PathBuf;
use std::process::{Command, Output};

#[path = "support/scratch.rs"]
mod support;
use support::temp_file;

fn bondkit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bondkit"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn derive_json_has_the_documented_fields_and_exact_matrices() {
    let o = bondkit(&["derive", "examples/models/lever.ron", "--format", "json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(json["linear"], true);
    assert_eq!(json["states"][0]["name"], "p_load");
    assert_eq!(json["states"][0]["kind"], "p");
    assert_eq!(json["states"][1]["kind"], "q");
    assert_eq!(json["inputs"][0], "F");
    assert_eq!(json["parameters"][0]["name"], "n");
    assert_eq!(json["derivative_causality"].as_array().unwrap().len(), 0);
    // n = 0.25, m = 4, k = 100, b = 2: A = [[-b/m, -k], [1/m, 0]], B = [1/n, 0].
    let a: Vec<Vec<f64>> = serde_json::from_value(json["A"].clone()).unwrap();
    assert_eq!(a, vec![vec![-0.5, -100.0], vec![0.25, 0.0]]);
    let b: Vec<Vec<f64>> = serde_json::from_value(json["B"].clone()).unwrap();
    assert_eq!(b, vec![vec![4.0], vec![0.0]]);
    assert_eq!(json["equations"][1]["rhs"], "p_load / m");
    // A linear model is affine too, with zero constant terms.
    assert_eq!(json["affine"], true);
    let e: Vec<f64> = serde_json::from_value(json["e"].clone()).unwrap();
    assert_eq!(e, vec![0.0, 0.0]);
}

#[test]
fn an_affine_model_has_its_matrices_and_constant_terms() {
    let o = bondkit(&[
        "derive",
        "examples/models/quarter-car.ron",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(json["linear"], false);
    assert_eq!(json["affine"], true);
    // The weights of the body (250 kg) and the wheel (35 kg), then the springs.
    let e: Vec<f64> = serde_json::from_value(json["e"].clone()).unwrap();
    let weights = [-250.0 * 9.81, -35.0 * 9.81, 0.0, 0.0];
    for (derived, hand) in e.iter().zip(weights) {
        assert!((derived - hand).abs() < 1e-9, "{e:?}");
    }
    let e_y: Vec<f64> = serde_json::from_value(json["e_y"].clone()).unwrap();
    assert_eq!(e_y, vec![0.0]);
    let b: Vec<Vec<f64>> = serde_json::from_value(json["B"].clone()).unwrap();
    assert_eq!(b, vec![vec![0.0], vec![0.0], vec![0.0], vec![1.0]]);
    let o = bondkit(&["derive", "examples/models/quarter-car.ron"]);
    let text = stdout(&o);
    assert!(
        text.ends_with(
            "affine: ẋ = A x + B u + e, y = C x + D u + e_y (the matrices: --format json)\n"
        ),
        "{text}"
    );
    let o = bondkit(&["derive", "examples/models/lever.ron"]);
    assert!(stdout(&o).contains("linear: ẋ = A x + B u (the matrices"));
}

#[test]
fn an_overflowing_matrix_entry_exits_1_naming_it() {
    let text = std::fs::read_to_string("examples/models/mass-spring-damper.ron")
        .unwrap()
        .replace("\"m\": 2.0", "\"m\": 1e-308");
    let path = temp_file("tiny-mass.ron", &text);
    for format in ["text", "json"] {
        let o = bondkit(&["derive", path.to_str().unwrap(), "--format", format]);
        assert_eq!(o.status.code(), Some(1));
        assert!(
            stderr(&o).contains("A[p_mass, p_mass] is -inf, not a finite number"),
            "{}",
            stderr(&o)
        );
    }
}

#[test]
fn derive_text_and_latex() {
    let o = bondkit(&["derive", "examples/models/dc-motor.ron"]);
    assert!(o.status.success());
    let text = stdout(&o);
    assert!(
        text.contains("d/dt p_La = V - K * p_J / J - Ra * p_La / La"),
        "{text}"
    );
    let o = bondkit(&[
        "derive",
        "examples/models/mass-spring-damper.ron",
        "--format",
        "latex",
    ]);
    assert!(stdout(&o).contains("\\dot{q}_{\\mathrm{spring}} &= \\frac{p_{\\mathrm{mass}}}{m}"));
}

#[test]
fn nonlinear_model_is_not_linear_in_json() {
    let o = bondkit(&["derive", "examples/models/pendulum.ron", "--format", "json"]);
    let json: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(json["linear"], false);
    assert_eq!(json["affine"], false);
    assert!(json.get("A").is_none());
    assert!(json.get("e").is_none());
}

/// A mass of 1 kg hanging on a spring of 100 N/m: it rests 9.81 cm below.
const HANGING: &str = r#"Model(
    name: "hanging mass",
    parameters: { "m": 1.0, "k": 100.0, "g": 9.81 },
    elements: [
        (name: "gravity", kind: Se(effort: "-m*g")),
        (name: "v", kind: One),
        (name: "mass", kind: I(Inertance("m"))),
        (name: "spring", kind: C(Stiffness("k"))),
    ],
    bonds: [(from: "gravity", to: "v"), (from: "v", to: "mass"), (from: "v", to: "spring")],
)"#;

#[test]
fn equilibrium_prints_the_rest_state_by_name() {
    let path = temp_file("hanging.ron", HANGING);
    let file = path.to_str().unwrap();
    let o = bondkit(&["equilibrium", file]);
    assert!(o.status.success(), "{}", stderr(&o));
    // p = 0 and k q = −m g.
    assert_eq!(stdout(&o), "p_mass = 0\nq_spring = -0.0981\n");
    let o = bondkit(&["equilibrium", file, "--format", "json"]);
    let text = stdout(&o);
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["p_mass"], 0.0);
    assert_eq!(json["q_spring"], -0.0981);
    assert!(
        text.find("p_mass") < text.find("q_spring"),
        "in state order"
    );
    // The RON map pasted into the model file gives it the rest state as its
    // initial one.
    let o = bondkit(&["equilibrium", file, "--format", "ron"]);
    let map = stdout(&o);
    assert!(map.starts_with("initial: {\n"), "{map}");
    let at_rest = HANGING.replace("\n)", &format!("\n    {}\n)", map.trim_end()));
    let path = temp_file("hanging-at-rest.ron", &at_rest);
    let o = bondkit(&["derive", path.to_str().unwrap(), "--format", "json"]);
    assert!(o.status.success(), "{at_rest}\n{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(json["states"][0]["initial"], 0.0);
    assert_eq!(json["states"][1]["initial"], -0.0981);
}

#[test]
fn equilibrium_exits_1_when_there_is_none_or_many() {
    let free = |force: &str| {
        HANGING
            .replace("-m*g", force)
            .replace(r#"(name: "spring", kind: C(Stiffness("k"))),"#, "")
            .replace(r#", (from: "v", to: "spring")"#, "")
    };
    let path = temp_file("pushed.ron", &free("9.81"));
    let o = bondkit(&["equilibrium", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("pushed.ron: no equilibrium: no state makes d/dt p_mass zero"),
        "{}",
        stderr(&o)
    );
    assert!(stdout(&o).is_empty());
    let path = temp_file("drifting.ron", &free("0"));
    let o = bondkit(&["equilibrium", path.to_str().unwrap(), "--format", "json"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("drifting.ron: the equilibrium is not unique: `p_mass` can change"),
        "{}",
        stderr(&o)
    );
    // A displacement sensor only integrates: any reading is at rest.
    let o = bondkit(&["equilibrium", "examples/models/mass-spring-damper.ron"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("`q_x` can change"), "{}", stderr(&o));
}

#[test]
fn unknown_name_reports_file_line_column_and_caret() {
    let text = std::fs::read_to_string("examples/models/mass-spring-damper.ron")
        .unwrap()
        .replace("Stiffness(\"k\")", "Stiffness(\"2*kk\")");
    let path = temp_file("unknown.ron", &text);
    let o = bondkit(&["derive", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    let line = text.lines().position(|l| l.contains("2*kk")).unwrap() + 1;
    let column = text.lines().nth(line - 1).unwrap().find("kk").unwrap() + 1;
    assert!(
        err.contains(&format!("unknown.ron:{line}:{column}: error:")),
        "{err}"
    );
    assert!(err.contains("unknown name `kk`"), "{err}");
    assert!(err.lines().last().unwrap().ends_with('^'), "{err}");
}

/// `command` on the example `model` with `from` replaced by `to`: it must fail
/// with exit code 1; its message is returned.
fn refused_example(model: &str, from: &str, to: &str, command: &[&str]) -> String {
    let text = std::fs::read_to_string(format!("examples/models/{model}")).unwrap();
    assert!(text.contains(from), "{from}");
    let path = temp_file(model, &text.replace(from, to));
    let mut args = vec![command[0], path.to_str().unwrap()];
    args.extend_from_slice(&command[1..]);
    let o = bondkit(&args);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    stderr(&o)
}

#[test]
fn a_bond_pointing_the_wrong_way_is_shown_at_the_bond() {
    // `Ra` is also a parameter, written first: the caret is on the bond.
    let err = refused_example(
        "dc-motor.ron",
        "(from: \"armature\", to: \"Ra\")",
        "(from: \"Ra\", to: \"armature\")",
        &["check"],
    );
    assert!(
        err.contains("dc-motor.ron:20:9: error: bond `b2` at `Ra` must point into the element"),
        "{err}"
    );
    assert!(
        err.ends_with("20 |         (from: \"Ra\", to: \"armature\"),\n   |         ^\n"),
        "{err}"
    );
}

#[test]
fn a_number_for_a_law_says_what_the_element_takes() {
    let err = refused_example(
        "dc-motor.ron",
        "R(Resistance(\"bm\"))",
        "R(2.0)",
        &["derive"],
    );
    assert!(
        err.contains(
            "dc-motor.ron:15:36: error: `R` takes a law: `R(Resistance(\"2.0\"))`, `R(Effort(\"…\"))`"
        ),
        "{err}"
    );
    assert!(
        err.ends_with("   |                                    ^\n"),
        "{err}"
    );
    let err = refused_example(
        "dc-motor.ron",
        "Se(effort: \"V\")",
        "Se(effort: 2.0)",
        &["derive"],
    );
    assert!(
        err.contains("dc-motor.ron:8:43: error: write the expression as a string: \"2.0\""),
        "{err}"
    );
}

#[test]
fn ill_posed_model_fails_check_naming_the_sources() {
    let text = r#"Model(
    name: "two sources",
    elements: [
        (name: "a", kind: Se(effort: "1")),
        (name: "b", kind: Se(effort: "2")),
        (name: "node", kind: Zero),
        (name: "r", kind: R(Resistance("1"))),
    ],
    bonds: [(from: "a", to: "node"), (from: "b", to: "node"), (from: "node", to: "r")],
)"#;
    let path = temp_file("conflict.ron", text);
    let o = bondkit(&["check", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("two efforts imposed") && err.contains("`a`") && err.contains("`b`"),
        "{err}"
    );
    // The table marks the two bonds whose efforts collide, not the third.
    let table: Vec<String> = stdout(&o)
        .lines()
        .skip(1)
        .take(4)
        .map(String::from)
        .collect();
    assert_eq!(
        table,
        [
            "bond  from -> to  effort set by",
            "b1    a -> node   a              ! conflict at `node`",
            "b2    b -> node   node           ! conflict at `node`",
            "b3    node -> r   node",
        ]
    );
}

#[test]
fn check_widens_its_columns_for_long_names() {
    let text = r#"Model(
    name: "long names",
    parameters: { "R": 1.0, "C": 1.0 },
    elements: [
        (name: "the_capacitor_that_holds_the_charge", kind: C(Compliance("C"))),
        (name: "common_voltage_node", kind: Zero),
        (name: "leak", kind: R(Resistance("R"))),
    ],
    bonds: [
        (from: "common_voltage_node", to: "the_capacitor_that_holds_the_charge", name: "a_bond_with_a_long_name"),
        (from: "common_voltage_node", to: "leak"),
    ],
)"#;
    let path = temp_file("long-names.ron", text);
    let o = bondkit(&["check", path.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let table: Vec<&str> = out.lines().skip(1).take(3).collect();
    assert_eq!(
        table,
        [
            "bond                     from -> to                                                  effort set by",
            "a_bond_with_a_long_name  common_voltage_node -> the_capacitor_that_holds_the_charge  the_capacitor_that_holds_the_charge",
            "b2                       common_voltage_node -> leak                                 common_voltage_node",
        ]
    );
}

#[test]
fn check_reports_derivative_causality() {
    let text = r#"Model(
    name: "coupled",
    parameters: { "m1": 1.0, "m2": 2.0 },
    inputs: { "F": "1" },
    elements: [
        (name: "push", kind: Se(effort: "F")),
        (name: "v", kind: One),
        (name: "first", kind: I(Inertance("m1"))),
        (name: "second", kind: I(Inertance("m2"))),
    ],
    bonds: [(from: "push", to: "v"), (from: "v", to: "first"), (from: "v", to: "second")],
)"#;
    let path = temp_file("coupled.ron", text);
    let o = bondkit(&["check", path.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("derivative causality: second"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn dot_draws_strokes_at_the_receiving_end() {
    let o = bondkit(&["dot", "examples/models/series-rlc.ron"]);
    assert!(o.status.success());
    let dot = stdout(&o);
    // The source sets the effort of b1: the stroke is at the junction (the head).
    assert!(
        dot.contains("n0 -> n1 [label=\"b1\", dir=both, arrowhead=teelnormal, arrowtail=none]"),
        "{dot}"
    );
    // The resistor sets its effort: the stroke is at the junction (the tail).
    assert!(
        dot.contains("n1 -> n2 [label=\"b2\", dir=both, arrowhead=lnormal, arrowtail=tee]"),
        "{dot}"
    );
}

#[test]
fn dot_renders_an_svg_through_graphviz_where_it_is_installed() {
    // Graphviz is optional (`--engine graphviz`): a machine without it skips.
    if Command::new("dot").arg("-V").output().is_err() {
        #[allow(clippy::print_stderr)] // says why the test did nothing
        {
            eprintln!("skipped: Graphviz `dot` not found");
        }
        return;
    }
    let out = std::env::temp_dir().join(format!("bondkit-lever-{}.svg", std::process::id()));
    let o = bondkit(&[
        "dot",
        "examples/models/lever.ron",
        "--svg",
        out.to_str().unwrap(),
        "--engine",
        "graphviz",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(svg.contains("<svg"), "{svg}");
    let labels = ["Se:push", "TF:lever", "I:load", "C:spring", "R:damper"];
    for label in labels
        .into_iter()
        .chain(["b1", "b2", "b3", "b4", "b5", "b6"])
    {
        assert!(
            svg.contains(&format!(">{label}</text>")),
            "{label} missing: {svg}"
        );
    }
    std::fs::remove_file(out).unwrap();
}

/// The elements (label, name) and the bond count of a model, read from its DOT
/// output, which the built-in SVG must draw the same.
fn dot_contents(model: &str) -> (Vec<(String, String)>, usize) {
    let o = bondkit(&["dot", model]);
    assert!(o.status.success(), "{}", stderr(&o));
    let dot = stdout(&o);
    let attr = |line: &str, key: &str| {
        let from = line.find(&format!("{key}=\"")).unwrap() + key.len() + 2;
        line[from..from + line[from..].find('"').unwrap()].to_string()
    };
    let elements = dot
        .lines()
        .filter(|l| l.contains("tooltip="))
        .map(|l| (attr(l, "label"), attr(l, "tooltip")))
        .collect();
    (elements, dot.lines().filter(|l| l.contains(" -> ")).count())
}

/// Every tag of `svg` closed in order (`<a>…</a>` or `<a/>`), the XML well-formedness
/// a viewer needs, checked without an XML parser.
fn assert_balanced(svg: &str) {
    let mut open: Vec<&str> = Vec::new();
    let mut rest = svg;
    while let Some(start) = rest.find('<') {
        let end = start + rest[start..].find('>').expect("every tag ends");
        let tag = &rest[start + 1..end];
        rest = &rest[end + 1..];
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(open.pop(), Some(name), "unbalanced </{name}>");
        } else if !tag.ends_with('/') {
            open.push(tag.split_whitespace().next().unwrap());
        }
    }
    assert!(open.is_empty(), "unclosed: {open:?}");
}

fn assert_builtin_svg(model: &str) {
    let (elements, bonds) = dot_contents(model);
    let out = std::env::temp_dir().join(format!(
        "bondkit-builtin-{}-{}.svg",
        std::process::id(),
        bonds
    ));
    // The default engine: no Graphviz needed.
    let o = bondkit(&["dot", model, "--svg", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = std::fs::read_to_string(&out).unwrap();
    std::fs::remove_file(&out).unwrap();
    assert!(svg.starts_with("<svg"), "{svg}");
    assert_balanced(&svg);
    for (label, name) in &elements {
        assert!(svg.contains(&format!(">{label}</text>")), "{label} missing");
        assert!(
            svg.contains(&format!("<title>{name}</title>")),
            "{name} missing"
        );
    }
    assert!(bonds > 0);
    assert_eq!(svg.matches("class=\"bond\"").count(), bonds);
    assert_eq!(svg.matches("class=\"half-arrow\"").count(), bonds);
    assert_eq!(svg.matches("class=\"causal-stroke\"").count(), bonds);
}

#[test]
fn dot_draws_an_svg_without_graphviz() {
    assert_builtin_svg("examples/models/dc-motor.ron");
}

#[test]
fn dot_draws_a_formation_model_without_graphviz() {
    let model = std::env::temp_dir().join(format!("bondkit-s1-{}.ron", std::process::id()));
    let o = bondkit(&[
        "formation",
        "model",
        "scenarios/paper/s1.ron",
        "--out",
        model.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_builtin_svg(model.to_str().unwrap());
    std::fs::remove_file(model).unwrap();
}

#[test]
fn usage_errors_exit_2_and_missing_files_exit_1() {
    assert_eq!(bondkit(&["derive"]).status.code(), Some(2));
    assert_eq!(bondkit(&["frobnicate"]).status.code(), Some(2));
    let o = bondkit(&["derive", "no/such/file.ron"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no/such/file.ron: cannot read"));
}

const OSCILLATOR: &str = r#"Model(
    name: "oscillator",
    parameters: { "m": 2.0, "k": 50.0, "b": 3.0 },
    elements: [
        (name: "v", kind: One),
        (name: "mass", kind: I(Inertance("m"))),
        (name: "spring", kind: C(Stiffness("k"))),
        (name: "damper", kind: R(Resistance("b"))),
        (name: "x", kind: DisplacementSensor),
    ],
    bonds: [(from: "v", to: "mass"), (from: "v", to: "spring"), (from: "v", to: "damper"), (from: "v", to: "x")],
    initial: { "q_spring": 0.1 },
)"#;

fn parse_csv(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn simulate_writes_the_analytic_solution_as_csv() {
    let path = temp_file("oscillator.ron", OSCILLATOR);
    let o = bondkit(&[
        "simulate",
        path.to_str().unwrap(),
        "--t-end",
        "5",
        "--every",
        "0.5",
        "--rtol",
        "1e-10",
        "--atol",
        "1e-12",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("rhs evaluations"),
        "statistics on stderr"
    );
    let (header, rows) = parse_csv(&stdout(&o));
    assert_eq!(header, ["t", "p_mass", "q_spring", "q_x", "x"]);
    assert_eq!(rows.len(), 11);
    let (m, k, b, x0) = (2.0f64, 50.0f64, 3.0f64, 0.1f64);
    let w = (k / m).sqrt();
    let zeta = b / (2.0 * (k * m).sqrt());
    let wd = w * (1.0 - zeta * zeta).sqrt();
    for row in &rows {
        let t = row[0];
        let exact =
            (-zeta * w * t).exp() * (x0 * (wd * t).cos() + zeta * w * x0 / wd * (wd * t).sin());
        assert!(
            (row[2] - exact).abs() < 1e-8,
            "t = {t}: {} vs {exact}",
            row[2]
        );
        // The sensor integrates the velocity from zero: x = q_spring − x0.
        assert!((row[4] - (exact - x0)).abs() < 1e-8);
    }
}

#[test]
fn simulate_overrides_initial_values_and_inputs() {
    let text = OSCILLATOR
        .replace(
            "parameters: {",
            "inputs: { \"F\": \"0\" },\n    parameters: {",
        )
        .replace(
            "elements: [",
            "elements: [\n        (name: \"push\", kind: Se(effort: \"F\")),",
        )
        .replace("bonds: [", "bonds: [(from: \"push\", to: \"v\"), ");
    let path = temp_file("forced.ron", &text);
    // A constant force k·0.2 with q starting at 0.2 is an equilibrium.
    let o = bondkit(&[
        "simulate",
        path.to_str().unwrap(),
        "--t-end",
        "1",
        "--every",
        "0.5",
        "--initial",
        "q_spring=0.2",
        "--input",
        "F=0.2*k",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (_, rows) = parse_csv(&stdout(&o));
    for row in &rows {
        assert!(
            (row[2] - 0.2).abs() < 1e-12 && row[1].abs() < 1e-12,
            "{row:?}"
        );
    }
    let o = bondkit(&[
        "simulate",
        path.to_str().unwrap(),
        "--t-end",
        "1",
        "--initial",
        "q_nothing=1",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no state `q_nothing`"));
}

#[test]
fn an_initial_value_for_storage_in_derivative_causality_names_the_state_that_carries_it() {
    let o = bondkit(&[
        "simulate",
        "examples/models/two-rigid-masses.ron",
        "--t-end",
        "1",
        "--initial",
        "p_back=1",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        "--initial: `back` has no state `p_back`: it is in derivative causality, carried by \
         state `p_front`: give the initial value there\n"
    );
    // Given in the model file: shown at its key.
    let err = refused_example(
        "two-rigid-masses.ron",
        "    bonds:",
        "    initial: { \"p_back\": 1.0 },\n    bonds:",
        &["simulate", "--t-end", "1"],
    );
    assert!(
        err.contains(
            "two-rigid-masses.ron:14:16: error: `back` has no state `p_back`: it is in \
             derivative causality, carried by state `p_front`"
        ),
        "{err}"
    );
}

#[test]
fn an_input_without_a_value_is_shown_at_its_entry() {
    let err = refused_example(
        "dc-motor.ron",
        "\"T_load\": \"0\"",
        "\"T_load\": None",
        &["simulate", "--t-end", "1"],
    );
    assert!(
        err.contains(
            "dc-motor.ron:6:25: error: input `T_load` has no value: give it an expression of t \
             in the model, or one when simulating (`--input T_load=EXPR`)"
        ),
        "{err}"
    );
    assert!(err.ends_with("  |                         ^\n"), "{err}");
}

#[test]
fn simulate_blow_up_exits_3_with_the_time() {
    // q̇ = q² from q = 1 blows up at t = 1.
    let text = r#"Model(
    name: "blow-up",
    elements: [
        (name: "feed", kind: MSf(flow: "q_store^2")),
        (name: "node", kind: Zero),
        (name: "store", kind: C(Compliance("1"))),
        (name: "meter", kind: EffortSensor),
    ],
    bonds: [(from: "feed", to: "node"), (from: "node", to: "store"), (from: "node", to: "meter")],
    initial: { "q_store": 1.0 },
)"#;
    let path = temp_file("blowup.ron", text);
    let o = bondkit(&["simulate", path.to_str().unwrap(), "--t-end", "2"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let err = stderr(&o);
    let t: f64 = err
        .split("t = ")
        .nth(1)
        .and_then(|s| s.split([' ', ')', ',']).next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("{err}"));
    assert!((t - 1.0).abs() < 1e-2, "{err}");
}

#[test]
fn dopri5_out_of_steps_on_a_stiff_model_suggests_rodas4() {
    // The motor with an armature time constant of a microsecond, some 10⁵
    // times shorter than the rotor's.
    let text = std::fs::read_to_string("examples/models/dc-motor.ron")
        .unwrap()
        .replace("\"La\": 0.5", "\"La\": 1e-6");
    let path = temp_file("stiff-motor.ron", &text);
    let run = |extra: &[&str]| {
        let mut args = vec![
            "simulate",
            path.to_str().unwrap(),
            "--t-end",
            "2",
            "--every",
            "1",
        ];
        args.extend_from_slice(extra);
        bondkit(&args)
    };
    let o = run(&[]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("more than 100000 steps needed"), "{err}");
    assert!(
        err.contains("hint: the model looks stiff") && err.contains("try `--method rodas4`"),
        "{err}"
    );
    let o = run(&["--method", "rodas4"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Two states (p_La, p_J), factorised dense: 2² entries.
    assert!(
        stderr(&o).contains("(factors of at most 4 entries)"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn max_steps_lets_rk4_take_the_steps_its_dt_asks_for() {
    let run = |extra: &[&str]| {
        let mut args = vec![
            "simulate",
            "examples/models/mass-spring-damper.ron",
            "--t-end",
            "1.5",
            "--every",
            "0.5",
            "--method",
            "rk4",
            "--dt",
            "1e-5",
        ];
        args.extend_from_slice(extra);
        bondkit(&args)
    };
    let o = run(&[]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(
            "hint: rk4 takes 150000 steps of 1e-5: raise `--max-steps` to 150000, or give a \
             larger `--dt`"
        ),
        "{}",
        stderr(&o)
    );
    let o = run(&["--max-steps", "150000"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("steps 150000 (rejected 0)"),
        "{}",
        stderr(&o)
    );
    assert!(stdout(&o).lines().last().unwrap().starts_with("1.5,"));
    // No steps at all is a usage error.
    assert_eq!(run(&["--max-steps", "0"]).status.code(), Some(2));
}

#[test]
fn refused_settings_are_told_in_the_flags_words() {
    let refused = |model: &str, args: &[&str]| {
        let mut all = vec!["simulate", model, "--t-end", "1"];
        all.extend_from_slice(args);
        let o = bondkit(&all);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        let err = stderr(&o);
        assert!(
            !err.contains("Options::") && !err.contains("Method::"),
            "{err}"
        );
        err
    };
    let msd = "examples/models/mass-spring-damper.ron";
    for method in ["rk4", "dopri5"] {
        let err = refused(msd, &["--method", method, "--dt", "0"]);
        assert_eq!(err, "--dt must be a positive, finite step, got 0\n");
    }
    let err = refused(msd, &["--every", "0"]);
    assert_eq!(err, "--every must be a positive interval, got 0\n");
    let err = refused(msd, &["--rtol", "2"]);
    assert!(
        err.starts_with("--rtol 2 with --atol 1e-9: --rtol must lie in [0, 1)"),
        "{err}"
    );
    // Five momenta tied by a sixth mass: the mass matrix is kept.
    let mut elements = String::new();
    let mut bonds = String::new();
    for i in 1..=5 {
        elements +=
            &format!("(name: \"v{i}\", kind: One), (name: \"m{i}\", kind: I(Inertance(\"1\"))),");
        bonds += &format!("(from: \"v{i}\", to: \"m{i}\"), (from: \"v{i}\", to: \"n\"),");
    }
    let text = format!(
        "Model(name: \"coupled\", elements: [{elements} (name: \"n\", kind: Zero), \
         (name: \"w\", kind: One), (name: \"extra\", kind: I(Inertance(\"1\")))], \
         bonds: [{bonds} (from: \"n\", to: \"w\"), (from: \"w\", to: \"extra\")])"
    );
    let path = temp_file("mass-matrix.ron", &text);
    let err = refused(path.to_str().unwrap(), &[]);
    assert_eq!(
        err,
        "the model keeps a mass matrix (derivative causality not eliminated), which --method \
         dopri5 cannot integrate: use --method rodas4\n"
    );
    let o = bondkit(&[
        "simulate",
        path.to_str().unwrap(),
        "--t-end",
        "1",
        "--method",
        "rodas4",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_name_t_is_told_it_means_time() {
    let err = refused_example(
        "mass-spring-damper.ron",
        "\"b\": 3.0",
        "\"b\": 3.0, \"t\": 1.0",
        &["derive"],
    );
    assert!(
        err.contains(
            "mass-spring-damper.ron:5:50: error: `t` is reserved for time: choose another name"
        ),
        "{err}"
    );
}

#[test]
fn a_negative_number_is_told_its_range_not_read_as_a_flag() {
    let msd = "examples/models/mass-spring-damper.ron";
    for (args, message) in [
        (
            &["--t-end", "-1"][..],
            "--t-end must be a positive time, got -1",
        ),
        (&["--t-end=-1"], "--t-end must be a positive time, got -1"),
        (
            &["--t-end", "1", "--every", "-0.1"],
            "--every must be a positive interval, got -0.1",
        ),
        (
            &["--t-end", "1", "--dt", "-1"],
            "--dt must be a positive, finite step, got -1",
        ),
    ] {
        let mut all = vec!["simulate", msd];
        all.extend_from_slice(args);
        let o = bondkit(&all);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        assert_eq!(stderr(&o), format!("{message}\n"), "{args:?}");
    }
}

/// Two robots: the leader tracks a path 100 m long in 2 s, and its follower is
/// tied to it by a link far too soft to keep up.
const LEFT_BEHIND: &str = r#"Scenario(
    name: "left behind",
    formation: Explicit(
        robots: [
            (name: "A", level: 0, position: (0.0, 0.0), velocity: (0.0, 0.0)),
            (name: "B", level: 1, position: (-2.0, 0.0), velocity: (0.0, 0.0)),
        ],
        links: [(follower: "B", partner: "A", coupling: Unidirectional, k: 0.01, b: 0.01, length: 2.0)],
    ),
    mass: 1.0,
    friction: 1.0,
    leader: Tracking(
        trajectory: MinimumJerk(from: (0.0, 0.0), to: (100.0, 0.0), durations: (2.0, 2.0)),
        kp: 100.0,
        kd: 20.0,
    ),
    goal: (100.0, 0.0),
    horizon: 3.0,
    output_step: 0.1,
)"#;

#[test]
fn a_formation_run_warns_when_the_formation_came_apart() {
    let dir = std::env::temp_dir().join(format!("bondkit-apart-{}", std::process::id()));
    let path = temp_file("left-behind.ron", LEFT_BEHIND);
    let out = dir.join("left-behind");
    let o = bondkit(&[
        "formation",
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the formation came apart"),
        "{}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("note:"), "{}", stderr(&o));
    // Run again into the same folder, where something else has appeared: the
    // run says what it did not write, and nothing of its own.
    std::fs::write(out.join("old-figure.png"), "not ours").unwrap();
    let o = bondkit(&[
        "formation",
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let note = format!(
        "note: {} also holds old-figure.png, which this run did not write",
        out.display()
    );
    assert!(stderr(&o).contains(&note), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(out.join("old-figure.png")).unwrap(),
        b"not ours"
    );
    // A formation that holds together gets no warning.
    let out = dir.join("s1");
    let o = bondkit(&[
        "formation",
        "run",
        "scenarios/paper/s1.ron",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("came apart"), "{}", stderr(&o));
}

#[test]
fn paper_into_a_used_folder_names_what_it_did_not_write_and_leaves_it() {
    // One small scenario (with an obstacle spring far off its path, so that the
    // paper's figures 8 and 10 are drawn too) keeps the reproduction quick.
    let scenarios = support::scratch("paper-one");
    let with_obstacle = LEFT_BEHIND.replace(
        "    horizon: 3.0,",
        "    obstacles: [(center: (50.0, 20.0), shape: Square(side: 1.0), motion: Static)],\n    \
         avoidance: (k: 10.0, mu: 0.1, b: 1.0),\n    horizon: 3.0,",
    );
    std::fs::write(scenarios.join("tiny.ron"), with_obstacle).unwrap();
    let out = support::scratch("paper-used");
    std::fs::create_dir_all(out.join("tiny")).unwrap();
    std::fs::write(out.join("old-report.md"), "not ours").unwrap();
    std::fs::write(out.join("tiny").join("old.png"), "not ours either").unwrap();
    let o = bondkit(&[
        "paper",
        "--scenarios",
        scenarios.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for written in ["report.md", "fig08-avoidance.svg", "tiny/trajectory.csv"] {
        assert!(out.join(written).exists(), "{written}");
    }
    // Only the two files of nobody's run, those of the scenario's folder by
    // their place in the output folder.
    let note = format!(
        "note: {} also holds old-report.md, tiny/old.png, which this run did not write (from an earlier run?)\n",
        out.display()
    );
    assert_eq!(stderr(&o), note);
    assert_eq!(
        std::fs::read(out.join("old-report.md")).unwrap(),
        b"not ours"
    );
    assert_eq!(
        std::fs::read(out.join("tiny").join("old.png")).unwrap(),
        b"not ours either"
    );
}

#[test]
fn a_bad_value_in_a_scenario_is_shown_at_its_place() {
    // The scenario with `from` replaced by `to`, run through `command`: it must
    // fail with exit code 1, and its message is returned.
    let refused = |file: &str, from: &str, to: &str, command: &str| {
        let path = temp_file(file, &LEFT_BEHIND.replace(from, to));
        let o = bondkit(&["formation", command, path.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        stderr(&o)
    };
    let err = refused(
        "negative-horizon.ron",
        "horizon: 3.0",
        "horizon: -3.0",
        "run",
    );
    assert!(
        err.contains("negative-horizon.ron:18:14: error: horizon must be positive, got -3"),
        "{err}"
    );
    assert!(err.contains("18 |     horizon: -3.0,"), "{err}");
    // More output rows than can be held: shown at the output step.
    let err = refused("endless.ron", "horizon: 3.0", "horizon: 3e9", "run");
    assert!(
        err.contains("endless.ron:19:18: error: output step must be at least horizon"),
        "{err}"
    );
    // A robot the links name but nobody defines: shown where the link names it.
    let err = refused(
        "unknown-partner.ron",
        "partner: \"A\"",
        "partner: \"Z\"",
        "model",
    );
    assert!(
        err.contains("unknown-partner.ron:8:43: error: unknown robot `Z`"),
        "{err}"
    );
}

/// The scenarios of `scenarios/paper/`, each a folder of the paper's output.
const PAPER_SCENARIOS: [&str; 7] = [
    "s1",
    "s1-moving",
    "s2",
    "s2-saddle",
    "s3",
    "s3-soft",
    "fold",
];

#[test]
fn paper_reproduces_every_scenario_into_one_folder_with_a_report() {
    let out = std::env::temp_dir().join(format!("bondkit-paper-{}", std::process::id()));
    let o = bondkit(&["paper", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    for stem in PAPER_SCENARIOS {
        for file in [
            "trajectory.csv",
            "summary.json",
            "energy.csv",
            "energy.png",
            "snapshots.png",
            "snapshots.svg",
            "paths.png",
        ] {
            assert!(out.join(stem).join(file).exists(), "{stem}/{file}");
        }
    }
    for stem in ["s2", "s3"] {
        assert!(
            out.join(stem).join("potential.png").exists(),
            "{stem} field figure"
        );
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for needle in [
        "| criterion |",
        "moving obstacles possible",
        "Figure 21",
        "| s3-soft |",
        "![s1 snapshots](s1/snapshots.png)",
        // The peaks of (b·s + k) / (m·s² + (b + b_r)·s + k) at m = 1.5, b_r = 1,
        // found by a frequency sweep outside bondkit: (200, 20) and (20, 9).
        "amplified by up to 1.316 in S3 and 1.109 in S3-soft",
        // Strategy 2 under both interpolations of its field, and by the stiff
        // method of its file.
        "| S2 | Bilinear | Dopri5, rtol 1e-9, atol 1e-9 |",
        "| S2 | Hermite | Dopri5, rtol 1e-9, atol 1e-9 |",
        "| S2 | Hermite | Rodas4, rtol 1e-5, atol 1e-5 |",
        "| S2-saddle | Hermite |",
        // The energy of each strategy.
        "## Virtual energy",
        "### Strategy 1: spring-damper obstacle",
        "### Strategy 3: potential of the obstacle",
    ] {
        assert!(report.contains(needle), "report.md lacks {needle}");
    }
    // The summaries behind the table agree with the expected outcomes.
    let summary = |stem: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join(stem).join("summary.json")).unwrap())
            .unwrap()
    };
    assert!(summary("s3")["final_goal_error"].as_f64().unwrap() < 0.01);
    assert!(
        summary("s2")["field"]["residual"].as_f64().unwrap() < 1e-12,
        "potential runs report their field solve"
    );
    assert!(summary("fold")["final_min_pair_distance"].as_f64().unwrap() < 0.1);
    // The energy balance closes to the integration's accuracy: within ten times
    // the relative tolerance of each file (1e-9 for most, 1e-5 for strategy 2).
    for stem in PAPER_SCENARIOS {
        let file =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("scenarios/paper/{stem}.ron"));
        let scenario =
            formation::scenario::Scenario::from_ron(&std::fs::read_to_string(file).unwrap())
                .unwrap();
        let residual = summary(stem)["energy"]["relative_residual"]
            .as_f64()
            .unwrap();
        assert!(
            residual < 10.0 * scenario.solver.rtol,
            "{stem}: {residual:e}"
        );
    }
    // Only a moving obstacle feeds energy in through the obstacle springs.
    assert!(summary("s1-moving")["energy"]["work"]["obstacles"].is_number());
}

#[test]
fn formation_model_writes_the_virtual_bond_graph_for_the_other_commands() {
    use bondgraph::equations::CompileOptions;
    use bondgraph::{equations::Equations, model::BondGraph};
    use formation::{scenario::Scenario, virtual_graph::bond_graph};

    let path = temp_file("s1-model.ron", "");
    let file = path.to_str().unwrap();
    let o = bondkit(&[
        "formation",
        "model",
        "scenarios/paper/s1.ron",
        "--out",
        file,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = bondkit(&["check", file]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The file derives the same equations as the formation built in memory.
    let text = std::fs::read_to_string(&path).unwrap();
    let mut from_file = Equations::derive(&BondGraph::from_ron(&text).unwrap()).unwrap();
    let scenario = Scenario::from_ron(
        &std::fs::read_to_string(
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper/s1.ron"),
        )
        .unwrap(),
    )
    .unwrap();
    let mut direct =
        Equations::derive(&bond_graph(&scenario.formation().unwrap()).unwrap()).unwrap();
    let names = |e: &Equations| e.states.iter().map(|s| s.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(&from_file), names(&direct));
    assert_eq!(from_file.initial_state(), direct.initial_state());
    let mut a = from_file
        .compile_with(&CompileOptions::new().jacobian(false))
        .unwrap();
    let mut b = direct
        .compile_with(&CompileOptions::new().jacobian(false))
        .unwrap();
    let n = direct.states.len();
    let (mut da, mut db) = (vec![0.0; n], vec![0.0; n]);
    for k in 0..20 {
        let x: Vec<f64> = (0..n)
            .map(|i| 1.0 + ((i * 31 + k * 7) as f64 * 0.61).sin())
            .collect();
        let t = 0.9 * k as f64;
        a.rhs(t, &x, &mut da).unwrap();
        b.rhs(t, &x, &mut db).unwrap();
        for i in 0..n {
            assert!(
                (da[i] - db[i]).abs() <= 1e-12 * db[i].abs().max(1.0),
                "state {i} at {k}"
            );
        }
    }
    // A potential field lives in code, not in a model file: refused, clearly.
    let o = bondkit(&["formation", "model", "scenarios/paper/s2.ron"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("potential field"), "{}", stderr(&o));
}

#[test]
fn a_formation_run_whose_integration_fails_exits_3_with_the_time() {
    let s1 = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper/s1.ron"),
    )
    .unwrap();
    let from = "solver: (method: Dopri5, rtol: 1e-9, atol: 1e-9)";
    assert!(s1.contains(from));
    // RK4 steps of 1 µs over 30 s: far more than the integrator's step limit.
    let text = s1.replace(
        from,
        "solver: (method: Rk4, rtol: 1e-9, atol: 1e-9, step: 1e-6)",
    );
    let path = temp_file("s1-too-many-steps.ron", &text);
    let out = temp_file("s1-too-many-steps-out", "");
    let _ = std::fs::remove_file(&out);
    let o = bondkit(&[
        "formation",
        "run",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let err = stderr(&o);
    let t: f64 = err
        .split("more than 100000 steps needed, stopped at t = ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no time in {err}"));
    // 100 000 steps of 1 µs.
    assert!((t - 0.1).abs() < 1e-9, "{err}");
}

/// Runs bondkit with its standard output into a pipe that is closed after the
/// first line is read; returns the exit code and what went to standard error.
fn with_stdout_closed_early(args: &[&str]) -> (Option<i32>, String) {
    use std::io::{BufRead, BufReader, Read};
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_bondkit"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert!(!first.is_empty(), "a first line was written");
    // The reader is gone: the rest of the output meets a closed pipe.
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    (child.wait().unwrap().code(), err)
}

#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    // Far more rows than a pipe buffers, so the writer meets the closed end.
    let (code, err) = with_stdout_closed_early(&[
        "simulate",
        "examples/models/pendulum.ron",
        "--t-end",
        "50",
        "--every",
        "0.001",
    ]);
    assert_eq!(code, Some(141), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    // The statistics still reach standard error.
    assert!(err.starts_with("steps "), "{err}");
}

#[test]
fn a_full_disk_is_an_error_not_a_panic() {
    let full = || {
        std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap()
    };
    let o = Command::new(env!("CARGO_BIN_EXE_bondkit"))
        .args(["derive", "examples/models/pendulum.ron"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(full())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).starts_with("cannot write to standard output: No space left on device"),
        "{}",
        stderr(&o)
    );
    // With standard error full too, the failure is still an exit code, not a panic.
    let o = Command::new(env!("CARGO_BIN_EXE_bondkit"))
        .args(["derive", "missing.ron"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stderr(full())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn no_output_overwrites_an_input_or_another_output() {
    let model = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/models/pendulum.ron"),
    )
    .unwrap();
    let path = temp_file("keep-me.ron", &model);
    let file = path.to_str().unwrap();
    let o = bondkit(&["simulate", file, "--t-end", "1", "--out", file]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("that is the input file"),
        "{}",
        stderr(&o)
    );
    let o = bondkit(&["simulate", file, "--t-end", "1", "--plot", file]);
    assert_eq!(o.status.code(), Some(1));
    let both = path.with_file_name("both.svg");
    let both = both.to_str().unwrap();
    let o = bondkit(&[
        "simulate", file, "--t-end", "1", "--out", both, "--plot", both,
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("--out writes that file already"),
        "{}",
        stderr(&o)
    );
    // The input is untouched.
    assert_eq!(std::fs::read_to_string(&path).unwrap(), model);

    let scenario = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper/s1.ron"),
    )
    .unwrap();
    let s1 = temp_file("keep-s1.ron", &scenario);
    let s1 = s1.to_str().unwrap();
    let o = bondkit(&["formation", "model", s1, "--out", s1]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(std::fs::read_to_string(s1).unwrap(), scenario);
}

#[test]
fn check_and_dot_refuse_a_law_that_does_not_parse() {
    let model = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples/models/mass-spring-damper.ron"),
    )
    .unwrap()
    .replace("Inertance(\"m\")", "Inertance(\"m *\")");
    let path = temp_file("bad-law.ron", &model);
    for command in ["check", "dot"] {
        let o = bondkit(&[command, path.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(1), "{command}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("in inertance of `mass`: unexpected end of expression"),
            "{command}: {}",
            stderr(&o)
        );
    }
}

#[test]
fn a_non_finite_output_is_a_failure_at_its_time() {
    // The input is NaN before t = 0.5 (the square root of a negative number)
    // and reaches the CSV through its column; no state depends on it.
    let text = std::fs::read_to_string("examples/models/mass-spring-damper.ron")
        .unwrap()
        .replace(
            "inputs: { \"F\": \"sin(t)\" }",
            "inputs: { \"F\": \"sin(t)\", \"u\": \"sqrt(0.5 - t)\" }",
        );
    let path = temp_file("nan-output.ron", &text);
    let csv = path.with_extension("csv");
    let o = bondkit(&[
        "simulate",
        path.to_str().unwrap(),
        "--t-end",
        "1",
        "--every",
        "0.25",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    // sqrt(0.5 - t) is first NaN at the output time after 0.5: 0.75.
    assert!(
        stderr(&o).contains("`u` is NaN at t = 0.75"),
        "{}",
        stderr(&o)
    );
    assert!(!csv.exists());
}

#[test]
fn a_byte_order_mark_is_read_past_and_bytes_that_are_not_utf8_are_located() {
    let model = std::fs::read_to_string("examples/models/series-rlc.ron").unwrap();
    let scenario = std::fs::read_to_string("scenarios/paper/s1.ron").unwrap();
    // With a byte-order mark, as some editors save: the same equations, and a
    // scenario that still reads.
    let plain = bondkit(&["derive", "examples/models/series-rlc.ron"]);
    let marked = temp_file("marked.ron", &format!("\u{feff}{model}"));
    let o = bondkit(&["derive", marked.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o), stdout(&plain));
    let marked = temp_file("marked-s1.ron", &format!("\u{feff}{scenario}"));
    let o = bondkit(&[
        "formation",
        "laws",
        marked.to_str().unwrap(),
        "--robot",
        "R0",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // A Latin-1 `é` (0xe9) in the third line's comment: its line and column.
    let mut bytes = model.into_bytes();
    let third = bytes
        .iter()
        .enumerate()
        .filter(|(_, b)| **b == b'\n')
        .nth(1)
        .unwrap()
        .0;
    bytes.splice(third + 1..third + 1, b"// caf\xe9\n".iter().copied());
    let path = temp_file("latin1.ron", "");
    std::fs::write(&path, bytes).unwrap();
    let o = bondkit(&["check", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o).trim_end(),
        format!(
            "{}:3:7: error: byte 0xe9 is not UTF-8; bondkit reads UTF-8 text",
            path.display()
        )
    );
}

#[test]
fn an_error_after_an_escape_in_a_law_is_shown_at_its_name() {
    let model = std::fs::read_to_string("examples/models/series-rlc.ron").unwrap();
    // `\u{56}` reads `V`: the unknown name after it is six bytes on in the file.
    let text = model.replace(r#"Se(effort: "V")"#, r#"Se(effort: "\u{56} + zz")"#);
    assert_ne!(text, model);
    let path = temp_file("escaped.ron", &text);
    let o = bondkit(&["derive", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let (line, written) = text
        .lines()
        .enumerate()
        .find(|(_, l)| l.contains("+ zz"))
        .unwrap();
    let column = written.find("zz").unwrap() + 1;
    let err = stderr(&o);
    let head = format!("{}:{}:{column}: error: ", path.display(), line + 1);
    assert!(err.starts_with(&head), "{err}");
    assert!(err.contains("unknown name `zz`"), "{err}");
}

/// Every command that prints to standard output, with arguments that succeed.
const PRINTING: &[&[&str]] = &[
    &["derive", "examples/models/pendulum.ron"],
    &[
        "derive",
        "examples/models/series-rlc.ron",
        "--format",
        "latex",
    ],
    &[
        "derive",
        "examples/models/series-rlc.ron",
        "--format",
        "json",
    ],
    &["derive", "examples/models/series-rlc.ron", "--format", "ph"],
    &["derive", "examples/models/series-rlc.ron", "--format", "c"],
    &[
        "derive",
        "examples/models/series-rlc.ron",
        "--format",
        "rust",
    ],
    &["check", "examples/models/lever.ron"],
    &["equilibrium", "examples/models/quarter-car.ron"],
    &["dot", "examples/models/two-mass-chain-stages.ron"],
    &[
        "simulate",
        "examples/models/series-rlc.ron",
        "--t-end",
        "0.05",
    ],
    &["formation", "model", "scenarios/paper/s1.ron"],
    &["formation", "laws", "scenarios/paper/s1.ron"],
    &[
        "formation",
        "controller",
        "scenarios/paper/s1.ron",
        "--robot",
        "R1",
    ],
];

#[test]
fn no_command_panics_on_a_full_disk_or_a_closed_pipe() {
    for args in PRINTING {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_bondkit"))
            .args(*args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .stdout(full)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("cannot write to standard output: No space left on device"),
            "{args:?}: {}",
            stderr(&o)
        );
        // A reader that leaves after one line: the end of a pipe, not a failure.
        let (code, err) = with_stdout_closed_early(args);
        assert!(matches!(code, Some(0 | 141)), "{args:?}: {code:?} {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn no_command_panics_when_the_file_it_writes_meets_a_full_disk() {
    let rlc = "examples/models/series-rlc.ron";
    let writing: &[&[&str]] = &[
        &["simulate", rlc, "--t-end", "0.05", "--out", "/dev/full"],
        &["simulate", rlc, "--t-end", "0.05", "--plot", "/dev/full"],
        &[
            "formation",
            "model",
            "scenarios/paper/s1.ron",
            "--out",
            "/dev/full",
        ],
        &["fmu", rlc, "--out", "/dev/full"],
    ];
    for args in writing {
        let o = bondkit(args);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("No space left on device"),
            "{args:?}: {}",
            stderr(&o)
        );
    }
    // A figure named without .svg or .png is refused by name, whatever the disk.
    let o = bondkit(&[
        "simulate",
        rlc,
        "--t-end",
        "0.05",
        "--plot-energy",
        "/dev/full",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("cannot draw `/dev/full`: a figure's file name ends in .svg or .png"),
        "{}",
        stderr(&o)
    );
}
