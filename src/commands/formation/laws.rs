//! `bondkit formation laws SCENARIO [--robot NAME] [--format text|latex|json]`:
//! every robot's derived control force in the quantities it senses.

use std::path::{Path, PathBuf};

use formation::laws::{Laws, RobotLaw};
use serde::Serialize;

use crate::failure::Failure;

#[derive(clap::Args)]
pub struct Args {
    /// The scenario file (RON).
    scenario: PathBuf,
    /// Only this robot's law.
    #[arg(long)]
    robot: Option<String>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    format: Format,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Format {
    Text,
    Latex,
    Json,
}

pub fn run(args: &Args) -> Result<(), Failure> {
    let laws = read(&args.scenario, args.robot.as_deref())?;
    let out = match args.format {
        Format::Text => laws.to_text(),
        Format::Latex => laws.to_latex(),
        Format::Json => {
            let doc: Vec<LawJson> = laws.robots.iter().map(|r| LawJson::new(&laws, r)).collect();
            serde_json::to_string_pretty(&doc).expect("plain data serialises") + "\n"
        }
    };
    crate::output::stdout(&out)
}

/// The laws of a scenario file's robots, or of the one named.
pub fn read(path: &Path, robot: Option<&str>) -> Result<Laws, Failure> {
    let scenario = super::load(path)?;
    let input = |e: formation::Error| Failure::input(format!("{}: {e}", path.display()));
    let laws = Laws::of_scenario(&scenario).map_err(input)?;
    let Some(robot) = robot else {
        return Ok(laws);
    };
    let known: Vec<&str> = laws.robots.iter().map(|r| r.robot.as_str()).collect();
    let known = known.join(", ");
    laws.only(robot)
        .map_err(|e| Failure::input(format!("{}: {e} (its robots: {known})", path.display())))
}

/// One robot's law in the JSON of `formation laws` (documented in docs/cli.md).
#[derive(Serialize)]
struct LawJson {
    robot: String,
    role: String,
    equation: &'static str,
    ux: String,
    uy: String,
    symbols: Vec<SymbolJson>,
    parameters: Vec<ParameterJson>,
    terms: Vec<TermJson>,
    states: Vec<StateJson>,
}

#[derive(Serialize)]
struct SymbolJson {
    name: String,
    meaning: String,
}

#[derive(Serialize)]
struct ParameterJson {
    name: String,
    value: f64,
}

#[derive(Serialize)]
struct TermJson {
    source: String,
    equation: Option<&'static str>,
    ux: String,
    uy: String,
}

#[derive(Serialize)]
struct StateJson {
    state: String,
    equals: String,
    initial: f64,
    substituted: bool,
}

impl LawJson {
    fn new(laws: &Laws, r: &RobotLaw) -> LawJson {
        let text = |e| laws.arena.to_text(e);
        LawJson {
            robot: r.robot.clone(),
            role: r.role(),
            equation: r.equation(),
            ux: text(r.ux),
            uy: text(r.uy),
            symbols: r
                .symbols
                .iter()
                .map(|s| SymbolJson {
                    name: s.name.clone(),
                    meaning: s.meaning.clone(),
                })
                .collect(),
            parameters: r
                .parameters
                .iter()
                .map(|p| ParameterJson {
                    name: p.name.clone(),
                    value: p.value,
                })
                .collect(),
            terms: r
                .terms
                .iter()
                .map(|t| TermJson {
                    source: t.source.to_string(),
                    equation: t.equation,
                    ux: text(t.ux),
                    uy: text(t.uy),
                })
                .collect(),
            states: r
                .states
                .iter()
                .map(|s| StateJson {
                    state: s.state.clone(),
                    equals: text(s.equals),
                    initial: s.initial,
                    substituted: s.substituted,
                })
                .collect(),
        }
    }
}
