//! The `bondkit` command-line tool: thin subcommands over the bondkit crates.
//!
//! Exit codes: 0 success, 1 bad input (a malformed or ill-posed model), 2 usage,
//! 3 a solver failure.

mod commands;
mod failure;
mod output;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "bondkit",
    version,
    about = "Bond-graph modelling: causality, state equations, simulation"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Assign causality and print the state equations of a model file.
    Derive(commands::derive::Args),
    /// Report causality (conflicts, derivative causality, algebraic loops); exit 1
    /// when the model is ill-posed.
    Check(commands::check::Args),
    /// Print the state at which the model rests (every derivative zero, the inputs
    /// held at their values at t = 0); exit 1 when there is none or it is not
    /// unique.
    Equilibrium(commands::equilibrium::Args),
    /// Write the bond graph as Graphviz DOT with half-arrows and causal strokes, or draw it as SVG.
    Dot(commands::dot::Args),
    /// Simulate a model: CSV of states and outputs over time, optional SVG plot.
    Simulate(commands::simulate::Args),
    /// Export a model as an FMI 2.0 FMU, Model Exchange and Co-Simulation (built with the system's C compiler).
    Fmu(commands::fmu::Args),
    /// Reproduce the paper: every scenario of scenarios/paper and a report.
    Paper(commands::paper::Args),
    /// Formation scenarios: virtual bond graphs of multi-robot formations.
    #[command(subcommand)]
    Formation(commands::formation::Command),
    /// Parameter sweeps of a formation scenario: run (sharded, resumable), merge, plot.
    Sweep(commands::sweep::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Derive(args) => commands::derive::run(&args),
        Command::Check(args) => commands::check::run(&args),
        Command::Equilibrium(args) => commands::equilibrium::run(&args),
        Command::Dot(args) => commands::dot::run(&args),
        Command::Simulate(args) => commands::simulate::run(&args),
        Command::Formation(command) => commands::formation::run(&command),
        Command::Paper(args) => commands::paper::run(&args),
        Command::Fmu(args) => commands::fmu::run(&args),
        Command::Sweep(args) => commands::sweep::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            if !failure.message.is_empty() {
                output::stderr(&failure.message);
            }
            ExitCode::from(failure.code)
        }
    }
}
