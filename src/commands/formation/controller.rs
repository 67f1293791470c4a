//! `bondkit formation controller SCENARIO --robot NAME [--format c|rust]`: one
//! robot's derived control law as a self-contained source file.

use std::path::PathBuf;

use formation::laws::controller;

use crate::failure::Failure;

#[derive(clap::Args)]
pub struct Args {
    /// The scenario file (RON).
    scenario: PathBuf,
    /// The robot whose law to write.
    #[arg(long)]
    robot: String,
    /// Source language.
    #[arg(long, value_enum, default_value_t = Language::C)]
    format: Language,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Language {
    C,
    Rust,
}

pub fn run(args: &Args) -> Result<(), Failure> {
    let laws = super::laws::read(&args.scenario, Some(&args.robot))?;
    // `read` kept the named robot alone.
    let law = &laws.robots[0];
    let by = format!(
        "bondkit {} from {}",
        env!("CARGO_PKG_VERSION"),
        args.scenario.display()
    );
    let unit = controller::unit(&laws, law, &by);
    let code = match args.format {
        Language::C => bondgraph::symbolic::codegen::c(&laws.arena, &unit),
        Language::Rust => bondgraph::symbolic::codegen::rust(&laws.arena, &unit),
    };
    let code = code.map_err(|e| {
        Failure::input(format!(
            "{}: robot {}: cannot write its law as code: {e}",
            args.scenario.display(),
            law.robot
        ))
    })?;
    crate::output::stdout(&code)
}
