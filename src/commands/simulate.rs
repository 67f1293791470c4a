//! `bondkit simulate FILE --t-end T …`: integrate a model and write its states and
//! outputs as CSV (and optionally an SVG plot).

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::PathBuf;

use bondgraph::expr::ExprId;
use bondgraph::simulation::ModelSystem;
use indicatif::{ProgressBar, ProgressStyle};
use solver::{Integrator, Method, Options};

use crate::failure::Failure;

#[derive(clap::Args)]
pub struct Args {
    /// The model file (RON).
    file: PathBuf,
    /// End time of the simulation (it starts at t = 0).
    #[arg(long)]
    t_end: f64,
    /// Integration method.
    #[arg(long, value_enum, default_value_t = MethodArg::Dopri5)]
    method: MethodArg,
    /// Relative tolerance (adaptive methods).
    #[arg(long, default_value_t = 1e-6)]
    rtol: f64,
    /// Absolute tolerance (adaptive methods).
    #[arg(long, default_value_t = 1e-9)]
    atol: f64,
    /// Step size: the fixed step of rk4 (default t_end/10 000), else the first step.
    #[arg(long)]
    dt: Option<f64>,
    /// Output interval (default t_end/500).
    #[arg(long)]
    every: Option<f64>,
    /// Write the CSV here instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also plot the states and outputs over time into this SVG file.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Override an initial state, `NAME=VALUE` (repeatable).
    #[arg(long = "initial", value_name = "NAME=VALUE")]
    initial: Vec<String>,
    /// Override an input with an expression of t, `NAME=EXPR` (repeatable).
    #[arg(long = "input", value_name = "NAME=EXPR")]
    input: Vec<String>,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum MethodArg {
    Rk4,
    Dopri5,
    Rodas4,
}

fn split(pair: &str) -> Result<(&str, &str), Failure> {
    pair.split_once('=')
        .map(|(a, b)| (a.trim(), b.trim()))
        .ok_or_else(|| Failure::input(format!("`{pair}`: expected NAME=VALUE")))
}

pub fn run(args: &Args) -> Result<(), Failure> {
    if args.t_end.is_nan() || args.t_end <= 0.0 || args.t_end.is_infinite() {
        return Err(Failure::input(format!(
            "--t-end must be a positive time, got {}",
            args.t_end
        )));
    }
    let (_, mut eq) = super::load_and_derive(&args.file)?;
    let mut x0 = eq.initial_state();
    for pair in &args.initial {
        let (name, value) = split(pair)?;
        let i = eq
            .states
            .iter()
            .position(|s| s.name == name)
            .ok_or_else(|| {
                Failure::input(format!(
                    "--initial: no state `{name}` (states: {})",
                    state_list(&eq)
                ))
            })?;
        x0[i] = value
            .parse()
            .map_err(|_| Failure::input(format!("--initial {name}: `{value}` is not a number")))?;
    }
    let mut overrides: HashMap<String, ExprId> = HashMap::new();
    for pair in &args.input {
        let (name, text) = split(pair)?;
        if !eq.inputs.iter().any(|u| u.name == name) {
            return Err(Failure::input(format!(
                "--input: the model has no input `{name}`"
            )));
        }
        let params: HashMap<String, ExprId> = eq
            .parameters
            .iter()
            .map(|(p, _)| (p.name.clone(), p.symbol))
            .collect();
        let e = eq
            .arena
            .parse(text, &mut |a, n| {
                if n == "t" {
                    Some(a.time())
                } else {
                    params.get(n).copied()
                }
            })
            .map_err(|e| Failure::input(format!("--input {name}: {e}")))?;
        overrides.insert(name.to_string(), e);
    }
    let stiff = matches!(args.method, MethodArg::Rodas4);
    let sys = ModelSystem::new(&mut eq, &overrides, stiff)
        .map_err(|e| Failure::input(format!("{}: {e}", args.file.display())))?;
    let every = args.every.unwrap_or(args.t_end / 500.0);
    let times = solver::output_times(args.t_end, every)
        .map_err(|e| Failure::input(format!("--every {every}: {e}")))?;
    let opts = match args.method {
        MethodArg::Rk4 => {
            Options::new(Method::Rk4).fixed_step(args.dt.unwrap_or(args.t_end / 10_000.0))
        }
        MethodArg::Dopri5 | MethodArg::Rodas4 => {
            let method = if matches!(args.method, MethodArg::Rodas4) {
                Method::Rodas4
            } else {
                Method::Dopri5
            };
            let o = Options::new(method).rtol(args.rtol).atol(args.atol);
            match args.dt {
                Some(h) => o.initial_step(h),
                None => o,
            }
        }
    };
    let integrator = Integrator::new(&sys, 0.0, &x0, args.t_end, opts)
        .map_err(|e| Failure::input(e.to_string()))?;
    let bar = ProgressBar::new(1000);
    bar.set_style(ProgressStyle::with_template("{bar:40} t = {msg}").expect("a valid template"));
    let solution = integrator.solve_at_with_progress(&times, |t| {
        bar.set_position((1000.0 * t / args.t_end) as u64);
        bar.set_message(format!("{t:.4}"));
    });
    bar.finish_and_clear();
    let solution = solution.map_err(|e| {
        let cause = sys
            .take_failure()
            .map(|c| format!(" ({c})"))
            .unwrap_or_default();
        Failure::solver(format!("simulation failed: {e}{cause}"))
    })?;
    let mut outputs = vec![vec![0.0; sys.output_count()]; solution.t.len()];
    for ((t, x), y) in solution.t.iter().zip(&solution.x).zip(outputs.iter_mut()) {
        sys.outputs(*t, x, y)
            .map_err(|e| Failure::solver(format!("outputs at t = {t}: {e}")))?;
    }
    let mut columns: Vec<String> = eq.states.iter().map(|s| s.name.clone()).collect();
    columns.extend(eq.outputs.iter().map(|o| o.name.clone()));
    let mut csv = format!("t,{}\n", columns.join(","));
    for ((t, x), y) in solution.t.iter().zip(&solution.x).zip(&outputs) {
        let row: Vec<String> = std::iter::once(t)
            .chain(x)
            .chain(y)
            .map(|v| v.to_string())
            .collect();
        let _ = writeln!(csv, "{}", row.join(","));
    }
    match &args.out {
        Some(path) => std::fs::write(path, &csv)
            .map_err(|e| Failure::input(format!("{}: {e}", path.display())))?,
        None => {
            #[allow(clippy::print_stdout)] // the command's output
            {
                print!("{csv}");
            }
        }
    }
    if let Some(path) = &args.plot {
        let series: Vec<(String, Vec<f64>)> = columns
            .iter()
            .enumerate()
            .map(|(k, name)| {
                let n = eq.states.len();
                let v = (0..solution.t.len())
                    .map(|r| {
                        if k < n {
                            solution.x[r][k]
                        } else {
                            outputs[r][k - n]
                        }
                    })
                    .collect();
                (name.clone(), v)
            })
            .collect();
        report::time_series(path, &eq.name, &solution.t, &series)
            .map_err(|e| Failure::input(e.to_string()))?;
    }
    let s = solution.stats;
    #[allow(clippy::print_stderr)] // solver statistics are a report for the user
    {
        eprintln!(
            "steps {} (rejected {}), rhs evaluations {}, Jacobians {}, LU factorisations {}",
            s.steps, s.rejected, s.rhs_evals, s.jacobian_evals, s.lu_decompositions
        );
    }
    Ok(())
}

fn state_list(eq: &bondgraph::equations::Equations) -> String {
    eq.states
        .iter()
        .map(|s| s.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}
