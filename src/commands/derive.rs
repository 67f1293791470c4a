//! `bondkit derive FILE [--format text|latex|json|ph|ph-latex|c|rust]`.

use std::path::PathBuf;

use bondgraph::equations::{Equations, Form, LinearModel, StateKind};
use serde::Serialize;

use super::ph::PortHamiltonianJson;
use crate::failure::Failure;

#[derive(clap::Args)]
pub struct Args {
    /// The model file (RON).
    file: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Format {
    Text,
    Latex,
    Json,
    /// The port-Hamiltonian form as text.
    Ph,
    /// The port-Hamiltonian form as LaTeX.
    PhLatex,
    /// Self-contained C source (rhs, Jacobian, outputs, names, defaults).
    C,
    /// The same as a Rust module.
    Rust,
}

pub fn run(args: &Args) -> Result<(), Failure> {
    let (mut eq, model, _) = super::load_and_derive_model(&args.file)?;
    let failed = |e: bondgraph::Error| Failure::input(format!("{}: {e}", args.file.display()));
    let out = match args.format {
        Format::Text => {
            let outputs = !eq.outputs.is_empty();
            let form = match eq.form().map_err(failed)? {
                Form::Linear => Some(("linear", "ẋ = A x + B u", ", y = C x + D u")),
                Form::Affine => Some(("affine", "ẋ = A x + B u + e", ", y = C x + D u + e_y")),
                Form::Neither => None,
            };
            let mut text = eq.to_text();
            if let Some((kind, states, outputs_form)) = form {
                let outputs_form = if outputs { outputs_form } else { "" };
                text += &format!("{kind}: {states}{outputs_form} (the matrices: --format json)\n");
            }
            text
        }
        Format::Latex => eq.to_latex(),
        Format::Ph | Format::PhLatex => {
            let ph = eq.port_hamiltonian(&model).map_err(failed)?;
            match args.format {
                Format::Ph => ph.to_text(&eq),
                _ => ph.to_latex(&eq),
            }
        }
        Format::C | Format::Rust => {
            let by = format!(
                "bondkit {} from {}",
                env!("CARGO_PKG_VERSION"),
                args.file.display()
            );
            let unit = bondgraph::codegen::unit(&mut eq, &by).map_err(failed)?;
            let code = match args.format {
                Format::C => bondgraph::symbolic::codegen::c(&eq.arena, &unit),
                _ => bondgraph::symbolic::codegen::rust(&eq.arena, &unit),
            };
            code.map_err(|e| failed(e.into()))?
        }
        Format::Json => {
            let mut json = Derived::new(&mut eq).map_err(failed)?;
            match eq.port_hamiltonian(&model) {
                Ok(ph) => {
                    json.port_hamiltonian =
                        Some(PortHamiltonianJson::new(&mut eq, &ph).map_err(failed)?);
                }
                Err(e) => json.port_hamiltonian_reason = Some(e.to_string()),
            }
            serde_json::to_string_pretty(&json).expect("plain data serialises") + "\n"
        }
    };
    crate::output::stdout(&out)
}

/// The JSON document of `derive --format json` (documented in docs/cli.md).
#[derive(Serialize)]
struct Derived {
    model: String,
    states: Vec<StateJson>,
    inputs: Vec<String>,
    parameters: Vec<ParameterJson>,
    equations: Vec<EquationJson>,
    mass_matrix: Option<Vec<MassEntry>>,
    algebraic: Vec<EquationJson>,
    outputs: Vec<EquationJson>,
    derivative_causality: Vec<String>,
    algebraic_loops: Vec<Vec<String>>,
    linear: bool,
    affine: bool,
    #[serde(rename = "A", skip_serializing_if = "Option::is_none")]
    a: Option<Vec<Vec<f64>>>,
    #[serde(rename = "B", skip_serializing_if = "Option::is_none")]
    b: Option<Vec<Vec<f64>>>,
    #[serde(rename = "C", skip_serializing_if = "Option::is_none")]
    c: Option<Vec<Vec<f64>>>,
    #[serde(rename = "D", skip_serializing_if = "Option::is_none")]
    d: Option<Vec<Vec<f64>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    e: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    e_y: Option<Vec<f64>>,
    /// `null` when the model has no such form, with the reason beside it.
    port_hamiltonian: Option<PortHamiltonianJson>,
    #[serde(skip_serializing_if = "Option::is_none")]
    port_hamiltonian_reason: Option<String>,
}

#[derive(Serialize)]
struct StateJson {
    name: String,
    element: String,
    kind: StateKind,
    initial: f64,
}

#[derive(Serialize)]
struct ParameterJson {
    name: String,
    value: f64,
}

#[derive(Serialize)]
struct EquationJson {
    name: String,
    rhs: String,
}

#[derive(Serialize)]
struct MassEntry {
    row: String,
    column: String,
    value: String,
}

fn rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

impl Derived {
    fn new(eq: &mut Equations) -> bondgraph::Result<Derived> {
        let affine = eq.affine_model()?;
        let a = &eq.arena;
        let state_name = |i: usize| eq.states[i].name.clone();
        Ok(Derived {
            model: eq.name.clone(),
            states: eq
                .states
                .iter()
                .map(|s| StateJson {
                    name: s.name.clone(),
                    element: eq.element_names[s.element.index()].to_string(),
                    kind: s.kind,
                    initial: s.initial,
                })
                .collect(),
            inputs: eq.inputs.iter().map(|u| u.name.clone()).collect(),
            parameters: eq
                .parameters
                .iter()
                .map(|(p, v)| ParameterJson {
                    name: p.name.clone(),
                    value: *v,
                })
                .collect(),
            equations: eq
                .states
                .iter()
                .zip(&eq.rhs)
                .map(|(s, &r)| EquationJson {
                    name: s.name.clone(),
                    rhs: a.to_text(r),
                })
                .collect(),
            mass_matrix: eq.mass.as_ref().map(|m| {
                m.iter()
                    .map(|&(i, j, e)| MassEntry {
                        row: state_name(i),
                        column: state_name(j),
                        value: a.to_text(e),
                    })
                    .collect()
            }),
            algebraic: eq
                .algebraic
                .iter()
                .map(|z| EquationJson {
                    name: z.name.clone(),
                    rhs: a.to_text(z.residual),
                })
                .collect(),
            outputs: eq
                .outputs
                .iter()
                .map(|o| EquationJson {
                    name: o.name.clone(),
                    rhs: a.to_text(o.value),
                })
                .collect(),
            derivative_causality: eq
                .derivative_elements()
                .iter()
                .map(|s| s.to_string())
                .collect(),
            algebraic_loops: eq
                .algebraic_loop_elements()
                .iter()
                .map(|l| l.iter().map(|s| s.to_string()).collect())
                .collect(),
            linear: affine.as_ref().is_some_and(LinearModel::is_linear),
            affine: affine.is_some(),
            a: affine.as_ref().map(|l| rows(&l.a)),
            b: affine.as_ref().map(|l| rows(&l.b)),
            c: affine.as_ref().map(|l| rows(&l.c)),
            d: affine.as_ref().map(|l| rows(&l.d)),
            e: affine.as_ref().map(|l| l.e.iter().copied().collect()),
            e_y: affine.as_ref().map(|l| l.e_y.iter().copied().collect()),
            port_hamiltonian: None,
            port_hamiltonian_reason: None,
        })
    }
}
