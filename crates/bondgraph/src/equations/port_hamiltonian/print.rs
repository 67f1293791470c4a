//! The port-Hamiltonian form as text and as LaTeX: the same sections in the
//! same order, H, ∇H, J, R (or the resistive ports), G, the ports and `y`.

use std::fmt::Write;

use super::{Dissipation, PortHamiltonian};
use crate::equations::Equations;
use symbolic::{Arena, ExprId};

/// How one format writes the pieces.
trait Style {
    fn expr(&self, a: &Arena, e: ExprId) -> String;
    fn matrix(&self, a: &Arena, name: &str, m: &[Vec<ExprId>]) -> String;
    fn line(&self, lhs: &str, rhs: &str) -> String;
    fn heading(&self, text: &str) -> String;
    /// `∂H/∂x` for the state `x`, named `name`.
    fn partial(&self, a: &Arena, x: ExprId, name: &str) -> String;
    /// Words among the symbols.
    fn words(&self, text: &str) -> String;
}

struct Text;

impl Style for Text {
    fn expr(&self, a: &Arena, e: ExprId) -> String {
        a.to_text(e)
    }
    fn matrix(&self, a: &Arena, name: &str, m: &[Vec<ExprId>]) -> String {
        let mut s = format!("{name} =\n");
        for row in m {
            let entries: Vec<String> = row.iter().map(|&e| a.to_text(e)).collect();
            let _ = writeln!(s, "  [{}]", entries.join(", "));
        }
        if m.is_empty() || m[0].is_empty() {
            s = format!("{name} = [] (empty)\n");
        }
        s
    }
    fn line(&self, lhs: &str, rhs: &str) -> String {
        format!("  {lhs} = {rhs}\n")
    }
    fn heading(&self, text: &str) -> String {
        format!("{text}\n")
    }
    fn partial(&self, _: &Arena, _: ExprId, name: &str) -> String {
        format!("∂H/∂{name}")
    }
    fn words(&self, text: &str) -> String {
        text.to_string()
    }
}

/// LaTeX: one `align*` per section, matrices as `pmatrix`.
struct Latex;

impl Style for Latex {
    fn expr(&self, a: &Arena, e: ExprId) -> String {
        a.to_latex(e)
    }
    fn matrix(&self, a: &Arena, name: &str, m: &[Vec<ExprId>]) -> String {
        let rows: Vec<String> = m
            .iter()
            .map(|row| {
                let entries: Vec<String> = row.iter().map(|&e| a.to_latex(e)).collect();
                entries.join(" & ")
            })
            .collect();
        format!(
            "\\[ {name} = \\begin{{pmatrix}} {} \\end{{pmatrix}} \\]\n",
            rows.join(" \\\\ ")
        )
    }
    fn line(&self, lhs: &str, rhs: &str) -> String {
        format!("\\[ {lhs} = {rhs} \\]\n")
    }
    fn heading(&self, text: &str) -> String {
        format!("% {text}\n")
    }
    fn partial(&self, a: &Arena, x: ExprId, _: &str) -> String {
        format!("\\frac{{\\partial H}}{{\\partial {}}}", a.to_latex(x))
    }
    fn words(&self, text: &str) -> String {
        format!("\\text{{{text}}}")
    }
}

impl PortHamiltonian {
    /// The form as text, the names those of `eq` (the equations it was derived
    /// from).
    pub fn to_text(&self, eq: &Equations) -> String {
        self.write(eq, &Text, |s| s.to_string())
    }

    /// The form as LaTeX display equations.
    pub fn to_latex(&self, eq: &Equations) -> String {
        self.write(eq, &Latex, |s| {
            let s = s.replace('_', "\\_");
            format!("\\mathrm{{{s}}}")
        })
    }

    fn write(&self, eq: &Equations, style: &dyn Style, name: impl Fn(&str) -> String) -> String {
        let a = &eq.arena;
        let mut s = String::new();
        let linear = matches!(self.dissipation, Dissipation::Matrix(_));
        s += &style.heading(&format!("model {}", eq.name));
        let form = match (&self.output_map, linear) {
            (Some((gy, d)), _) => {
                let gy_is_g = gy == &self.g;
                let no_d = d.iter().flatten().all(|&e| a.as_num(e) == Some(0.0));
                let y = match (gy_is_g, no_d) {
                    (true, true) => "y = Gᵀ ∇H",
                    (true, false) => "y = Gᵀ ∇H + D u",
                    (false, _) => "y = G_yᵀ ∇H + D u",
                };
                format!("ẋ = (J − R) ∇H + G u, {y}")
            }
            (None, _) => "ẋ = J ∇H + G_R v + G u, v = r(w) (nonlinear resistors)".to_string(),
        };
        s += &style.heading(&format!("port-Hamiltonian form: {form}"));
        let states: Vec<&str> = eq.states.iter().map(|st| st.name.as_str()).collect();
        s += &style.heading(&format!("x = ({})", states.join(", ")));
        let ports: Vec<&str> = self.ports.iter().map(|p| p.name.as_str()).collect();
        s += &style.heading(&format!("u = ({})", ports.join(", ")));
        s += &style.line("H", &style.expr(a, self.hamiltonian));
        s += &style.heading("∇H:");
        for (st, &g) in eq.states.iter().zip(&self.grad) {
            s += &style.line(&style.partial(a, st.symbol, &st.name), &style.expr(a, g));
        }
        s += &style.matrix(a, "J", &self.j);
        match &self.dissipation {
            Dissipation::Matrix(r) => s += &style.matrix(a, "R", r),
            Dissipation::Map { g_r, resistors } => {
                s += &style.matrix(a, "G_R", g_r);
                s +=
                    &style.heading("resistive ports (v = r(w), each resistor's law at its input):");
                for r in resistors {
                    s += &style.line(&format!("w_{}", name(&r.element)), &style.expr(a, r.input));
                    s += &style.line(&format!("v_{}", name(&r.element)), &style.expr(a, r.output));
                }
            }
        }
        s += &style.matrix(a, "G", &self.g);
        if let Some((gy, d)) = &self.output_map {
            if gy != &self.g {
                s += &style.matrix(a, "G_y", gy);
            }
            if d.iter().flatten().any(|&e| a.as_num(e) != Some(0.0)) {
                s += &style.matrix(a, "D", d);
            }
        }
        s += &style.heading("ports (u: what the source imposes; y: what it receives):");
        for p in &self.ports {
            let what = match p.imposes {
                super::PortVariable::Effort => "effort",
                super::PortVariable::Flow => "flow",
            };
            let of = style.words(&format!(" ({what} of {})", p.element));
            s += &style.line(&format!("{}{of}", name(&p.name)), &style.expr(a, p.value));
            s += &style.line(&format!("y_{}", name(&p.element)), &style.expr(a, p.output));
        }
        s
    }
}
