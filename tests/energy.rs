//! The energy view of the command line: `derive --format ph|ph-latex|json`
//! (the port-Hamiltonian form) and `simulate --energy` (the power balance),
//! on every model in `examples/models/`.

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

fn examples() -> Vec<String> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/models");
    let mut models: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .map(|p| {
            format!(
                "examples/models/{}",
                p.file_name().unwrap().to_string_lossy()
            )
        })
        .collect();
    models.sort();
    assert!(models.len() >= 7, "{models:?}");
    models
}

fn matrix(v: &serde_json::Value) -> Vec<Vec<f64>> {
    serde_json::from_value(v.clone()).unwrap_or_else(|e| panic!("{v}: {e}"))
}

fn product(a: &[Vec<f64>], b: &[Vec<f64>]) -> Vec<Vec<f64>> {
    a.iter()
        .map(|row| {
            (0..b.first().map_or(0, Vec::len))
                .map(|c| row.iter().zip(b).map(|(x, r)| x * r[c]).sum())
                .collect()
        })
        .collect()
}

fn assert_close(got: &[Vec<f64>], expected: &[Vec<f64>], what: &str) {
    assert_eq!(got.len(), expected.len(), "{what}: rows");
    for (g, e) in got.iter().flatten().zip(expected.iter().flatten()) {
        assert!(
            (g - e).abs() <= 1e-12 * e.abs().max(1.0),
            "{what}: {got:?} vs {expected:?}"
        );
    }
}

/// For every linear or affine example, the JSON's values give back its state
/// matrices: A = (J − R)·Q, B = G·∂u/∂(inputs), e = G·u(0).
#[test]
fn the_json_form_reproduces_the_state_matrices_of_every_linear_example() {
    let mut linear = 0;
    for model in examples() {
        let o = bondkit(&["derive", &model, "--format", "json"]);
        assert!(
            o.status.success(),
            "{model}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let ph = &json["port_hamiltonian"];
        assert!(
            ph.is_object(),
            "{model}: {}",
            json["port_hamiltonian_reason"]
        );
        if json["affine"] != true {
            continue;
        }
        linear += 1;
        let (j, r, q) = (
            matrix(&ph["J_values"]),
            matrix(&ph["R_values"]),
            matrix(&ph["Q_values"]),
        );
        let j_minus_r: Vec<Vec<f64>> = j
            .iter()
            .zip(&r)
            .map(|(a, b)| a.iter().zip(b).map(|(x, y)| x - y).collect())
            .collect();
        assert_close(
            &product(&j_minus_r, &q),
            &matrix(&json["A"]),
            &format!("{model}: A"),
        );
        let g = matrix(&ph["G_values"]);
        let input_map = matrix(&ph["input_map_values"]);
        assert_close(
            &product(&g, &input_map),
            &matrix(&json["B"]),
            &format!("{model}: B"),
        );
        let offset: Vec<Vec<f64>> = ph["input_offset_values"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| vec![v.as_f64().unwrap()])
            .collect();
        let e: Vec<Vec<f64>> = json["e"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| vec![v.as_f64().unwrap()])
            .collect();
        assert_close(&product(&g, &offset), &e, &format!("{model}: e"));
    }
    assert!(linear >= 5, "only {linear} linear examples");
}

#[test]
fn derive_prints_the_form_as_text_and_latex() {
    let o = bondkit(&["derive", "examples/models/series-rlc.ron", "--format", "ph"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("J =\n  [0, -1]\n  [1, 0]\n"), "{text}");
    assert!(text.contains("R =\n  [R, 0]\n  [0, 0]\n"), "{text}");
    assert!(
        text.contains("H = p_inductor^2 / 2 / L + q_capacitor^2 / 2 / C"),
        "{text}"
    );
    let o = bondkit(&[
        "derive",
        "examples/models/series-rlc.ron",
        "--format",
        "ph-latex",
    ]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("\\begin{pmatrix}"));
}

/// A resistor whose law is given only as e = Φ(f), where causality asks for
/// its flow, leaves an implicit equation: no form, exit 1, the element named.
#[test]
fn a_model_without_a_form_exits_1_naming_the_element() {
    let model = temp_file(
        "implicit.ron",
        r#"Model(
    name: "implicit",
    parameters: { "C": 1.0 },
    inputs: { "V": "1" },
    elements: [
        (name: "source", kind: Se(effort: "V")),
        (name: "node", kind: Zero),
        (name: "cubic", kind: R(Effort("f^3 + f"))),
        (name: "cap", kind: C(Compliance("C"))),
        (name: "wire", kind: One),
    ],
    bonds: [
        (from: "source", to: "wire"),
        (from: "wire", to: "node"),
        (from: "node", to: "cubic"),
        (from: "node", to: "cap"),
    ],
)"#,
    );
    let path = model.to_str().unwrap();
    let o = bondkit(&["derive", path, "--format", "ph"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no port-Hamiltonian form") && err.contains("cubic"),
        "{err}"
    );
    let o = bondkit(&["derive", path, "--format", "json"]);
    assert!(o.status.success());
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(json["port_hamiltonian"].is_null());
    assert!(
        json["port_hamiltonian_reason"]
            .as_str()
            .unwrap()
            .contains("cubic")
    );
}

fn parse_csv(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// On every example, at default tolerances, the balance residual stays below
/// 1e-6 of the largest of H and the integrated powers.
#[test]
fn the_energy_residual_is_at_integration_error_level_on_every_example() {
    for model in examples() {
        let o = bondkit(&["simulate", &model, "--t-end", "5", "--energy"]);
        assert!(
            o.status.success(),
            "{model}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let (header, rows) = parse_csv(&String::from_utf8_lossy(&o.stdout));
        let col = |name: &str| {
            let i = header
                .iter()
                .position(|h| h == name)
                .unwrap_or_else(|| panic!("{model}: no {name}"));
            rows.iter().map(|r| r[i]).collect::<Vec<f64>>()
        };
        let (t, h, ps, pd, res) = (
            col("t"),
            col("H"),
            col("P_sources"),
            col("P_dissipated"),
            col("energy_residual"),
        );
        // The scale: the largest H, and the trapezoidal integrals of |P|.
        let integral = |p: &[f64]| {
            t.windows(2)
                .zip(p.windows(2))
                .map(|(t, p)| 0.5 * (t[1] - t[0]) * (p[0].abs() + p[1].abs()))
                .sum::<f64>()
        };
        let largest_h = h.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let scale = largest_h.max(integral(&ps)).max(integral(&pd));
        assert!(scale > 0.0, "{model}: nothing happens");
        let worst = res.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(
            worst < 1e-6 * scale,
            "{model}: residual {worst} against {scale}"
        );
        assert!(res[0].abs() == 0.0, "{model}: the balance starts at zero");
    }
}

/// The H column is the stored energy of the states beside it: for the series
/// RLC circuit, p²/2L + q²/2C.
#[test]
fn the_energy_column_is_the_stored_energy_of_the_states() {
    let o = bondkit(&[
        "simulate",
        "examples/models/series-rlc.ron",
        "--t-end",
        "0.1",
        "--energy",
    ]);
    assert!(o.status.success());
    let (header, rows) = parse_csv(&String::from_utf8_lossy(&o.stdout));
    let i = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (l, c) = (0.1, 1e-3);
    for r in &rows {
        let (p, q) = (r[i("p_inductor")], r[i("q_capacitor")]);
        let h = p * p / (2.0 * l) + q * q / (2.0 * c);
        assert!(
            (r[i("H")] - h).abs() <= 1e-12 * h.max(1e-12),
            "H {} vs {h}",
            r[i("H")]
        );
        // The resistor takes R·i².
        let current = p / l;
        let pd = 10.0 * current * current;
        assert!((r[i("P_dissipated")] - pd).abs() <= 1e-12 * pd.max(1e-12));
    }
    let plot = temp_file("rlc-energy.svg", "");
    std::fs::remove_file(&plot).unwrap();
    let o = bondkit(&[
        "simulate",
        "examples/models/series-rlc.ron",
        "--t-end",
        "0.1",
        "--plot-energy",
        plot.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.contains("energy_residual") && svg.contains("P_dissipated"));
}
