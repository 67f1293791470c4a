//! The laws as text (which the symbolic parser reads back) and as a standalone
//! LaTeX document.

use std::fmt::Write as _;

use bondgraph::symbolic::{Arena, ExprId, Node};

use super::{Laws, Parameter, RobotLaw};
use crate::topology::Scheme;

/// The LaTeX commands [`Laws::to_latex`] writes outside the expressions, which
/// themselves use those of `symbolic`'s LaTeX printer (documented with the
/// command in `docs/cli.md`).
pub const LATEX_PREAMBLE: &str = "\\documentclass{article}\n\\usepackage{amsmath}\n\\usepackage[margin=2cm]{geometry}\n\\allowdisplaybreaks\n";

impl RobotLaw {
    /// What kind of robot it is: `leader`, `scheme A`, ….
    pub fn role(&self) -> String {
        match self.scheme {
            None => "leader".into(),
            Some(Scheme::A) => "scheme A".into(),
            Some(Scheme::B) => "scheme B".into(),
            Some(Scheme::Other { above, same }) => {
                format!("{above} partners above, {same} on its level")
            }
        }
    }
}

impl Laws {
    /// The parameters that the laws use, in the order declared.
    fn used_parameters(&self) -> Vec<&Parameter> {
        self.parameters
            .iter()
            .filter(|p| {
                self.robots
                    .iter()
                    .any(|r| r.parameters.iter().any(|q| q.symbol == p.symbol))
            })
            .collect()
    }

    /// Plain text: per robot `ux = …` and `uy = …` in sensed quantities, then
    /// each term with its source and equation, the sensed quantities with their
    /// meanings, and what each spring state stands for. Every expression reads
    /// back with `symbolic`'s parser.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let params: Vec<String> = self
            .used_parameters()
            .iter()
            .map(|p| format!("{} = {}", p.name, p.value))
            .collect();
        let _ = writeln!(out, "{}: control laws in sensed quantities", self.name);
        let _ = writeln!(out, "parameters: {}", params.join(", "));
        for r in &self.robots {
            let _ = writeln!(out, "\n{} ({}, {})", r.robot, r.role(), r.equation());
            let _ = writeln!(out, "  ux = {}", self.arena.to_text(r.ux));
            let _ = writeln!(out, "  uy = {}", self.arena.to_text(r.uy));
            for t in &r.terms {
                let label = t.equation.map(|e| format!(" ({e})")).unwrap_or_default();
                let _ = writeln!(out, "  {}{label}", t.source);
                let _ = writeln!(out, "    ux = {}", self.arena.to_text(t.ux));
                let _ = writeln!(out, "    uy = {}", self.arena.to_text(t.uy));
            }
            let _ = writeln!(out, "  sensed:");
            let width = r.symbols.iter().map(|s| s.name.len()).max().unwrap_or(0);
            for s in &r.symbols {
                let _ = writeln!(out, "    {:<width$}  {}", s.name, s.meaning);
            }
            for s in &r.states {
                let equals = self.arena.to_text(s.equals);
                let _ = if s.substituted {
                    writeln!(
                        out,
                        "  state {} = {equals} (substituted: both start at {})",
                        s.state, s.initial
                    )
                } else {
                    writeln!(
                        out,
                        "  state {} kept: it starts at {}, {equals} at {}",
                        s.state, s.initial, s.start
                    )
                };
            }
        }
        out
    }

    /// A standalone LaTeX document (article class, `amsmath`, `geometry`): a
    /// section per robot with u_x, u_y, each term, the sensed quantities and the
    /// spring states.
    pub fn to_latex(&self) -> String {
        let mut out = String::from(LATEX_PREAMBLE);
        let a = &self.arena;
        out += "\\begin{document}\n";
        let _ = writeln!(
            out,
            "\\section*{{{}: control laws in sensed quantities}}",
            escape(&self.name)
        );
        let params: Vec<String> = self
            .used_parameters()
            .iter()
            .map(|p| {
                // Rust writes numbers without exponents, as LaTeX reads them.
                format!("${} = {}$", a.to_latex(p.symbol), p.value)
            })
            .collect();
        let _ = writeln!(out, "Parameters: {}.", params.join(", "));
        for r in &self.robots {
            let _ = writeln!(
                out,
                "\n\\subsection*{{{} ({}, {})}}",
                escape(&r.robot),
                escape(&r.role()),
                escape(r.equation())
            );
            let pairs = |ux, uy, x: &str, y: &str| {
                format!(
                    "\\begin{{align*}}\n{x} &= {} \\\\\n{y} &= {}\n\\end{{align*}}\n",
                    latex_lines(a, ux),
                    latex_lines(a, uy)
                )
            };
            out += &pairs(r.ux, r.uy, "u_x", "u_y");
            for t in &r.terms {
                let label = t.equation.map(|e| format!(" ({e})")).unwrap_or_default();
                let _ = writeln!(
                    out,
                    "\\subsubsection*{{{}}}",
                    escape(&format!("{}{label}", t.source))
                );
                out += &pairs(t.ux, t.uy, "u_x", "u_y");
            }
            out += "\\subsubsection*{Sensed}\n\\begin{itemize}\n";
            for s in &r.symbols {
                let _ = writeln!(
                    out,
                    "\\item ${}$: {}",
                    a.to_latex(s.symbol),
                    escape(&s.meaning)
                );
            }
            out += "\\end{itemize}\n";
            for s in &r.states {
                let (state, equals) = (escape(&s.state), a.to_latex(s.equals));
                let _ = if s.substituted {
                    writeln!(
                        out,
                        "\nState {state} $= {equals}$ (substituted: both start at {}).",
                        s.initial
                    )
                } else {
                    writeln!(
                        out,
                        "\nState {state} is kept: it starts at {}, ${equals}$ at {}.",
                        s.initial, s.start
                    )
                };
            }
        }
        out += "\\end{document}\n";
        out
    }
}

/// Text for LaTeX's text mode: its special characters escaped, the Greek
/// letters of the meanings in math mode.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '#' | '$' | '%' | '&' | '_' | '{' | '}' => {
                out.push('\\');
                out.push(c);
            }
            '^' | '~' => {
                out.push('\\');
                out.push(c);
                out.push_str("{}");
            }
            '\\' => out.push_str("\\textbackslash{}"),
            '<' | '>' => {
                out.push('$');
                out.push(c);
                out.push('$');
            }
            'α' => out.push_str("$\\alpha$"),
            'β' => out.push_str("$\\beta$"),
            c => out.push(c),
        }
    }
    out
}

/// A sum with one term per line of an `align*` (the whole force of a robot is
/// too wide for one), anything else on one line.
fn latex_lines(a: &Arena, e: ExprId) -> String {
    let Node::Add(terms) = a.node(e) else {
        return a.to_latex(e);
    };
    let mut out = String::new();
    for (i, &t) in terms.iter().enumerate() {
        let term = a.to_latex(t);
        match (i, term.strip_prefix('-')) {
            (0, _) => out += &term,
            (_, Some(rest)) => out += &format!(" \\\\\n  &\\quad - {rest}"),
            (_, None) => out += &format!(" \\\\\n  &\\quad + {term}"),
        }
    }
    out
}
