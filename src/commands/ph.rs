//! The port-Hamiltonian form for `bondkit derive`: the `ph` and `ph-latex`
//! formats, and the `port_hamiltonian` field of `--format json` (documented in
//! docs/cli.md).

use bondgraph::equations::{Dissipation, Equations, PortHamiltonian, PortVariable};
use bondgraph::symbolic::ExprId;
use serde::Serialize;

/// The form as JSON: expression texts, and numbers where they are constant.
#[derive(Serialize)]
pub struct PortHamiltonianJson {
    hamiltonian: String,
    #[serde(rename = "grad_H")]
    grad_h: Vec<String>,
    inputs: Vec<PortJson>,
    #[serde(rename = "J")]
    j: Rows<String>,
    /// `matrix` (linear resistors, `R`) or `map` (nonlinear: `G_R` and the
    /// resistive ports).
    dissipation: &'static str,
    #[serde(rename = "R", skip_serializing_if = "Option::is_none")]
    r: Option<Rows<String>>,
    #[serde(rename = "G_R", skip_serializing_if = "Option::is_none")]
    g_r: Option<Rows<String>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    resistive_ports: Option<Vec<ResistiveJson>>,
    #[serde(rename = "G")]
    g: Rows<String>,
    #[serde(rename = "G_y", skip_serializing_if = "Option::is_none")]
    g_y: Option<Rows<String>>,
    #[serde(rename = "D", skip_serializing_if = "Option::is_none")]
    d: Option<Rows<String>>,
    #[serde(rename = "J_values", skip_serializing_if = "Option::is_none")]
    j_values: Option<Rows<f64>>,
    #[serde(rename = "R_values", skip_serializing_if = "Option::is_none")]
    r_values: Option<Rows<f64>>,
    #[serde(rename = "G_values", skip_serializing_if = "Option::is_none")]
    g_values: Option<Rows<f64>>,
    #[serde(rename = "G_y_values", skip_serializing_if = "Option::is_none")]
    g_y_values: Option<Rows<f64>>,
    #[serde(rename = "D_values", skip_serializing_if = "Option::is_none")]
    d_values: Option<Rows<f64>>,
    #[serde(rename = "Q_values", skip_serializing_if = "Option::is_none")]
    q_values: Option<Rows<f64>>,
    /// ∂u/∂(model inputs): `B = G · input_map_values`.
    #[serde(skip_serializing_if = "Option::is_none")]
    input_map_values: Option<Rows<f64>>,
    /// u at zero model inputs: `e = G · input_offset_values`.
    #[serde(skip_serializing_if = "Option::is_none")]
    input_offset_values: Option<Vec<f64>>,
}

type Rows<T> = Vec<Vec<T>>;

#[derive(Serialize)]
struct PortJson {
    name: String,
    element: String,
    imposes: PortVariable,
    value: String,
    output: String,
}

#[derive(Serialize)]
struct ResistiveJson {
    element: String,
    input: String,
    output: String,
}

fn texts(eq: &Equations, m: &[Vec<ExprId>]) -> Rows<String> {
    m.iter()
        .map(|row| row.iter().map(|&e| eq.arena.to_text(e)).collect())
        .collect()
}

/// The value of `e` when it depends on parameters only.
fn constant(eq: &Equations, e: ExprId) -> Option<f64> {
    let parameters: Vec<ExprId> = eq.parameters.iter().map(|(p, _)| p.symbol).collect();
    let free = eq.arena.free_symbols(e);
    if !free.iter().all(|s| parameters.contains(s)) {
        return None;
    }
    let x = vec![0.0; eq.states.len()];
    let u = vec![0.0; eq.inputs.len()];
    eq.evaluate(e, &x, &u, 0.0).ok().filter(|v| v.is_finite())
}

fn values(eq: &Equations, m: &[Vec<ExprId>]) -> Option<Rows<f64>> {
    m.iter()
        .map(|row| row.iter().map(|&e| constant(eq, e)).collect())
        .collect()
}

impl PortHamiltonianJson {
    pub fn new(eq: &mut Equations, ph: &PortHamiltonian) -> bondgraph::Result<Self> {
        let inputs: Vec<ExprId> = eq.inputs.iter().map(|u| u.symbol).collect();
        let port_values: Vec<ExprId> = ph.ports.iter().map(|p| p.value).collect();
        let input_map = eq.arena.jacobian(&port_values, &inputs)?;
        let zero = eq.arena.num(0.0);
        let at_zero: std::collections::HashMap<ExprId, ExprId> =
            inputs.iter().map(|&u| (u, zero)).collect();
        let offsets: Vec<ExprId> = port_values
            .iter()
            .map(|&v| eq.arena.substitute(v, &at_zero))
            .collect();
        let eq = &*eq;
        let (r, g_r, resistive) = match &ph.dissipation {
            Dissipation::Matrix(r) => (Some(r), None, None),
            Dissipation::Map { g_r, resistors } => (
                None,
                Some(g_r),
                Some(
                    resistors
                        .iter()
                        .map(|r| ResistiveJson {
                            element: r.element.clone(),
                            input: eq.arena.to_text(r.input),
                            output: eq.arena.to_text(r.output),
                        })
                        .collect(),
                ),
            ),
        };
        let (g_y, d) = match &ph.output_map {
            Some((gy, d)) => (Some(gy), Some(d)),
            None => (None, None),
        };
        Ok(PortHamiltonianJson {
            hamiltonian: eq.arena.to_text(ph.hamiltonian),
            grad_h: ph.grad.iter().map(|&g| eq.arena.to_text(g)).collect(),
            inputs: ph
                .ports
                .iter()
                .map(|p| PortJson {
                    name: p.name.clone(),
                    element: p.element.clone(),
                    imposes: p.imposes,
                    value: eq.arena.to_text(p.value),
                    output: eq.arena.to_text(p.output),
                })
                .collect(),
            j: texts(eq, &ph.j),
            dissipation: if r.is_some() { "matrix" } else { "map" },
            r: r.map(|r| texts(eq, r)),
            g_r: g_r.map(|m| texts(eq, m)),
            resistive_ports: resistive,
            g: texts(eq, &ph.g),
            g_y: g_y.map(|m| texts(eq, m)),
            d: d.map(|m| texts(eq, m)),
            j_values: values(eq, &ph.j),
            r_values: r.and_then(|r| values(eq, r)),
            g_values: values(eq, &ph.g),
            g_y_values: g_y.and_then(|m| values(eq, m)),
            d_values: d.and_then(|m| values(eq, m)),
            q_values: ph.hessian.as_ref().and_then(|q| values(eq, q)),
            input_map_values: values(eq, &input_map),
            input_offset_values: offsets.iter().map(|&v| constant(eq, v)).collect(),
        })
    }
}
