//! `modelDescription.xml`: the variables of the FMU, in the value-reference
//! order of `fmi2.c` (states, derivatives, inputs, outputs, parameters).

use std::fmt::Write;

use bondgraph::equations::Equations;

use crate::error::{Error, Result};

/// Text with the five XML special characters escaped.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

/// A number that reads back to the same bits.
fn number(x: f64) -> String {
    format!("{x:?}")
}

/// One scalar variable of the description.
struct Variable {
    name: String,
    doc: String,
    attributes: String,
    real: String,
}

/// The model description of `eq` (whose inputs start at `input_start`, the
/// values of their laws at t = 0), for the shared library `identifier`.
pub(crate) fn write(
    eq: &Equations,
    identifier: &str,
    guid: &str,
    generator: &str,
    input_start: &[f64],
) -> Result<String> {
    let mut vars = Vec::new();
    for s in &eq.states {
        vars.push(Variable {
            name: s.name.clone(),
            doc: format!("state of `{}`", &eq.element_names[s.element.index()]),
            attributes: r#"causality="local" variability="continuous" initial="exact""#.into(),
            real: format!(r#"start="{}""#, number(s.initial)),
        });
    }
    for (i, s) in eq.states.iter().enumerate() {
        vars.push(Variable {
            name: format!("der({})", s.name),
            doc: format!("time derivative of {}", s.name),
            attributes: r#"causality="local" variability="continuous" initial="calculated""#.into(),
            // 1-based index of the state in ModelVariables.
            real: format!(r#"derivative="{}""#, i + 1),
        });
    }
    for (u, start) in eq.inputs.iter().zip(input_start) {
        let doc = match u.value {
            Some(law) => format!("input; follows {} until set", eq.arena.to_text(law)),
            None => "input".to_string(),
        };
        vars.push(Variable {
            name: u.name.clone(),
            doc,
            attributes: r#"causality="input" variability="continuous""#.into(),
            real: format!(r#"start="{}""#, number(*start)),
        });
    }
    for o in &eq.outputs {
        vars.push(Variable {
            name: o.name.clone(),
            doc: format!("sensor output, {}", eq.arena.to_text(o.value)),
            attributes: r#"causality="output" variability="continuous" initial="calculated""#
                .into(),
            real: String::new(),
        });
    }
    for (p, v) in &eq.parameters {
        vars.push(Variable {
            name: p.name.clone(),
            doc: "parameter".into(),
            attributes: r#"causality="parameter" variability="fixed" initial="exact""#.into(),
            real: format!(r#"start="{}""#, number(*v)),
        });
    }
    let mut names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
    names.sort_unstable();
    if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
        return Err(Error::DuplicateName {
            name: w[0].to_string(),
        });
    }
    let n = eq.states.len();
    let mut xml = String::new();
    let _ = write!(
        xml,
        r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{guid}" generationTool="{}" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="{identifier}" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false"/>
  <CoSimulation modelIdentifier="{identifier}" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" canRunAsynchronuously="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false"/>
  <ModelVariables>
"#,
        escape(&eq.name),
        escape(generator),
    );
    for (vr, v) in vars.iter().enumerate() {
        let _ = writeln!(
            xml,
            "    <!-- {} -->\n    <ScalarVariable name=\"{}\" valueReference=\"{vr}\" description=\"{}\" {}>\n      <Real {}/>\n    </ScalarVariable>",
            vr + 1,
            escape(&v.name),
            escape(&v.doc),
            v.attributes,
            v.real
        );
    }
    xml.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let first_output = 2 * n + eq.inputs.len() + 1;
    let outputs: Vec<usize> = (first_output..first_output + eq.outputs.len()).collect();
    let derivatives: Vec<usize> = (n + 1..=2 * n).collect();
    for (tag, indices) in [("Outputs", &outputs), ("Derivatives", &derivatives)] {
        if !indices.is_empty() {
            let _ = writeln!(xml, "    <{tag}>");
            for i in indices {
                let _ = writeln!(xml, "      <Unknown index=\"{i}\"/>");
            }
            let _ = writeln!(xml, "    </{tag}>");
        }
    }
    // Outputs and derivatives are calculated at initialisation, in index order.
    if !outputs.is_empty() || !derivatives.is_empty() {
        let mut initial: Vec<usize> = derivatives.iter().chain(&outputs).copied().collect();
        initial.sort_unstable();
        xml.push_str("    <InitialUnknowns>\n");
        for i in initial {
            let _ = writeln!(xml, "      <Unknown index=\"{i}\"/>");
        }
        xml.push_str("    </InitialUnknowns>\n");
    }
    xml.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    Ok(xml)
}
