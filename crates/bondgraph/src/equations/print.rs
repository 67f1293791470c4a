//! The equations as plain text and as LaTeX.

use std::fmt::Write;

use super::Equations;
use symbolic::ExprId;

impl Equations {
    /// A readable summary: states, causality findings and the equations.
    pub fn to_text(&self) -> String {
        let a = &self.arena;
        let mut s = String::new();
        let _ = writeln!(s, "model {}", self.name);
        let list = |names: Vec<&str>| {
            if names.is_empty() {
                "none".to_string()
            } else {
                names.join(", ")
            }
        };
        let states: Vec<String> = self
            .states
            .iter()
            .map(|st| format!("{} ({})", st.name, &self.element_names[st.element.index()]))
            .collect();
        let _ = writeln!(
            s,
            "states: {}",
            list(states.iter().map(String::as_str).collect())
        );
        let inputs: Vec<&str> = self.inputs.iter().map(|u| u.name.as_str()).collect();
        let _ = writeln!(s, "inputs: {}", list(inputs));
        let _ = writeln!(
            s,
            "derivative causality: {}",
            list(self.derivative_elements())
        );
        let loops: Vec<String> = self
            .algebraic_loop_elements()
            .iter()
            .map(|l| format!("[{}]", l.join(", ")))
            .collect();
        let _ = writeln!(
            s,
            "algebraic loops: {}",
            list(loops.iter().map(String::as_str).collect())
        );
        let _ = writeln!(s, "equations:");
        let line = |s: &mut String, lhs: &str, e: ExprId| {
            let _ = writeln!(s, "  {lhs} = {}", a.to_text(e));
        };
        if let Some(mass) = &self.mass {
            let _ = writeln!(s, "  E(x)·dx/dt = f(x, u, t) with E entries:");
            for &(i, j, e) in mass {
                line(
                    &mut s,
                    &format!("E[{}, {}]", self.states[i].name, self.states[j].name),
                    e,
                );
            }
        }
        for (st, &rhs) in self.states.iter().zip(&self.rhs) {
            let lhs = if self.mass.is_some() {
                format!("f[{}]", st.name)
            } else {
                format!("d/dt {}", st.name)
            };
            line(&mut s, &lhs, rhs);
        }
        for z in &self.algebraic {
            line(&mut s, &format!("0 (for {})", z.name), z.residual);
        }
        if !self.outputs.is_empty() {
            let _ = writeln!(s, "outputs:");
            for o in &self.outputs {
                line(&mut s, &o.name, o.value);
            }
        }
        s
    }

    /// The equations as a LaTeX `align*` environment.
    pub fn to_latex(&self) -> String {
        let a = &self.arena;
        let mut s = String::from("\\begin{align*}\n");
        let mut rows = Vec::new();
        for (st, &rhs) in self.states.iter().zip(&self.rhs) {
            let sym = a.to_latex(st.symbol);
            let lhs = match &self.mass {
                // `p_{\mathrm{mass}}` → `\dot{p}_{\mathrm{mass}}`: the dot on the letter.
                None => match sym.split_once('_') {
                    Some((letter, rest)) => format!("\\dot{{{letter}}}_{rest}"),
                    None => format!("\\dot{{{sym}}}"),
                },
                Some(_) => format!("f_{{{sym}}}"),
            };
            rows.push(format!("{lhs} &= {}", a.to_latex(rhs)));
        }
        if let Some(mass) = &self.mass {
            for &(i, j, e) in mass {
                rows.push(format!(
                    "E_{{{},{}}} &= {}",
                    a.to_latex(self.states[i].symbol),
                    a.to_latex(self.states[j].symbol),
                    a.to_latex(e)
                ));
            }
        }
        for z in &self.algebraic {
            rows.push(format!("0 &= {}", a.to_latex(z.residual)));
        }
        for o in &self.outputs {
            rows.push(format!("{} &= {}", o.name, a.to_latex(o.value)));
        }
        s.push_str(&rows.join(" \\\\\n"));
        s.push_str("\n\\end{align*}\n");
        s
    }
}
