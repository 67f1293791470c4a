//! Derived equations as self-contained C or Rust source.
//!
//! [`unit()`] lays out a model for [`symbolic::codegen`]: with `x` the states,
//! `u` the inputs and `p` the parameters (all in the equations' order), it
//! writes four functions,
//!
//! - `rhs(t, x, u, p, dx)`: the state derivatives ẋ = f(t, x, u, p);
//! - `jacobian(t, x, u, p, jac)`: ∂f/∂x, row-major (`jac[i·n + j]` = ∂fᵢ/∂xⱼ);
//! - `outputs(t, x, u, p, y)`: the sensor outputs;
//! - `inputs(t, p, u)`: the inputs' laws of time from the model (NaN for an
//!   input the model gives none),
//!
//! and the names, initial states and parameter values as constant arrays, under
//! a header naming the model and what produced it. Parameters stay symbols, so
//! one compiled file serves every parameter value.
//!
//! ```
//! use bondgraph::prelude::*;
//!
//! let text = std::fs::read_to_string("../../examples/models/series-rlc.ron")?;
//! let mut eq = Equations::derive(&BondGraph::from_ron(&text)?)?;
//! let unit = bondgraph::codegen::unit(&mut eq, "an example")?;
//! let c = bondgraph::symbolic::codegen::c(&eq.arena, &unit)?;
//! assert!(c.contains("void series_rlc_rhs(double t, const double x[2]"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use symbolic::codegen::{Arg, Array, Function, Size, Unit, Values};

use crate::equations::Equations;
use crate::error::{Error, Result};

/// A C identifier from a model name: lower case, runs of other characters
/// as one `_`, never starting with a digit (`DC motor` → `dc_motor`).
pub fn identifier(name: &str) -> String {
    let mut id = String::new();
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            id.push(c.to_ascii_lowercase());
        } else if !id.ends_with('_') {
            id.push('_');
        }
    }
    let id = id.trim_matches('_');
    match id.chars().next() {
        None => "model".to_string(),
        Some(c) if c.is_ascii_digit() => format!("m_{id}"),
        Some(_) => id.to_string(),
    }
}

/// The generated-code layout of `eq` (see the module doc); `produced_by`
/// ends the header (`bondkit 0.1.0 from FILE`).
///
/// # Errors
/// [`Error::NotExplicit`] for a model with a mass matrix or implicit
/// algebraic equations; differentiation errors of the Jacobian (an external
/// function without its partial derivatives).
pub fn unit(eq: &mut Equations, produced_by: &str) -> Result<Unit> {
    if !eq.is_explicit() {
        return Err(Error::NotExplicit);
    }
    let xs: Vec<_> = eq.states.iter().map(|s| s.symbol).collect();
    let us: Vec<_> = eq.inputs.iter().map(|u| u.symbol).collect();
    let ps: Vec<_> = eq.parameters.iter().map(|(p, _)| p.symbol).collect();
    let t = eq.arena.time();
    let jacobian = eq.arena.jacobian(&eq.rhs, &xs)?;
    let nan = eq.arena.num(f64::NAN);
    let state_names: Vec<String> = eq.states.iter().map(|s| s.name.clone()).collect();
    let model_args = || {
        vec![
            Arg::scalar("t", t),
            Arg::array("x", xs.clone()),
            Arg::array("u", us.clone()),
            Arg::array("p", ps.clone()),
        ]
    };
    let derivatives = state_names
        .iter()
        .zip(&eq.rhs)
        .map(|(n, &e)| (format!("d/dt {n}"), e))
        .collect();
    let mut entries = Vec::new();
    for (row, fi) in jacobian.iter().zip(&state_names) {
        for (&e, xj) in row.iter().zip(&state_names) {
            entries.push((format!("d(d/dt {fi})/d{xj}"), e));
        }
    }
    let functions = vec![
        Function {
            name: "rhs".into(),
            doc: "The state derivatives dx/dt = f(t, x, u, p).".into(),
            args: model_args(),
            output: "dx".into(),
            values: derivatives,
        },
        Function {
            name: "jacobian".into(),
            doc: "The Jacobian df/dx, row-major: jac[i*N_STATES + j] = df_i/dx_j.".into(),
            args: model_args(),
            output: "jac".into(),
            values: entries,
        },
        Function {
            name: "outputs".into(),
            doc: "The sensor outputs.".into(),
            args: model_args(),
            output: "y".into(),
            values: eq
                .outputs
                .iter()
                .map(|o| (o.name.clone(), o.value))
                .collect(),
        },
        Function {
            name: "inputs".into(),
            doc: "The inputs as the model gives them in time (NaN where it gives none).".into(),
            args: vec![Arg::scalar("t", t), Arg::array("p", ps.clone())],
            output: "u".into(),
            values: eq
                .inputs
                .iter()
                .map(|u| (u.name.clone(), u.value.unwrap_or(nan)))
                .collect(),
        },
    ];
    let names = |v: Vec<String>| Values::Names(v);
    let size = |name: &str, doc: &str, value: usize| Size {
        name: name.into(),
        doc: doc.into(),
        value,
    };
    let array = |name: &str, doc: &str, values: Values| Array {
        name: name.into(),
        doc: doc.into(),
        values,
    };
    Ok(Unit {
        prefix: identifier(&eq.name),
        header: vec![
            format!(
                "Model `{}`: its state equations, Jacobian and sensor outputs.",
                eq.name
            ),
            format!("Generated by {produced_by}."),
        ],
        sizes: vec![
            size("N_STATES", "Number of states (x, dx).", xs.len()),
            size("N_INPUTS", "Number of inputs (u).", us.len()),
            size("N_PARAMETERS", "Number of parameters (p).", ps.len()),
            size(
                "N_OUTPUTS",
                "Number of sensor outputs (y).",
                eq.outputs.len(),
            ),
        ],
        arrays: vec![
            array(
                "STATE_NAMES",
                "The states, in order.",
                names(state_names.clone()),
            ),
            array(
                "STATE_START",
                "The model's initial state.",
                Values::Numbers(eq.initial_state()),
            ),
            array(
                "INPUT_NAMES",
                "The inputs, in order.",
                names(eq.inputs.iter().map(|u| u.name.clone()).collect()),
            ),
            array(
                "PARAMETER_NAMES",
                "The parameters, in order.",
                names(eq.parameters.iter().map(|(p, _)| p.name.clone()).collect()),
            ),
            array(
                "PARAMETER_VALUES",
                "The model's parameter values.",
                Values::Numbers(eq.parameters.iter().map(|&(_, v)| v).collect()),
            ),
            array(
                "OUTPUT_NAMES",
                "The sensor outputs, in order.",
                names(eq.outputs.iter().map(|o| o.name.clone()).collect()),
            ),
        ],
        functions,
    })
}

#[cfg(test)]
mod tests {
    use super::identifier;

    #[test]
    fn identifiers_from_model_names() {
        assert_eq!(identifier("DC motor"), "dc_motor");
        assert_eq!(identifier("mass-spring-damper"), "mass_spring_damper");
        assert_eq!(identifier("  two -- rigid masses "), "two_rigid_masses");
        assert_eq!(identifier("2nd order"), "m_2nd_order");
        assert_eq!(identifier("ÄÖ"), "model");
    }
}
