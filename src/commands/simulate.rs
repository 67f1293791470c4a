//! `bondkit simulate FILE --t-end T …`: integrate a model and write its states and
//! outputs as CSV (and optionally an SVG plot).

use std::path::PathBuf;

use bondgraph::Error;
use bondgraph::model::file::locate;
use bondgraph::simulation::{DEFAULT_RK4_STEPS, Method};
use clap::ValueEnum;
use indicatif::{ProgressBar, ProgressStyle};

use crate::failure::Failure;

/// The numeric flags take negative numbers (`--t-end -1`), so that a value out
/// of range is told what range it must lie in rather than read as a flag.
#[derive(clap::Args)]
pub struct Args {
    /// The model file (RON).
    file: PathBuf,
    /// End time of the simulation (it starts at t = 0).
    #[arg(long, allow_negative_numbers = true)]
    t_end: f64,
    /// Integration method.
    #[arg(long, value_enum, default_value_t = MethodArg::Dopri5)]
    method: MethodArg,
    /// Relative tolerance (adaptive methods; default 1e-6, with the energy
    /// balance 1e-8).
    #[arg(long, allow_negative_numbers = true)]
    rtol: Option<f64>,
    /// Absolute tolerance (adaptive methods; default 1e-9, with the energy
    /// balance 1e-11).
    #[arg(long, allow_negative_numbers = true)]
    atol: Option<f64>,
    /// Step size: the fixed step of rk4 (default t_end/10 000), else the first step.
    #[arg(long, allow_negative_numbers = true)]
    dt: Option<f64>,
    /// The most steps the integrator may take, rejected ones included
    /// (default 100 000).
    #[arg(long, value_name = "N", value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..))]
    max_steps: Option<usize>,
    /// Output interval (default t_end/500).
    #[arg(long, allow_negative_numbers = true)]
    every: Option<f64>,
    /// Write the CSV here instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also plot the states and outputs over time into this SVG file.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Add the energy balance to the CSV: columns H, P_sources, P_dissipated
    /// and energy_residual = H(t) − H(0) − ∫(P_sources − P_dissipated) dt.
    #[arg(long)]
    energy: bool,
    /// Plot the energy balance into this file (SVG, or PNG by its extension).
    #[arg(long, value_name = "OUT")]
    plot_energy: Option<PathBuf>,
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
    let outputs: Vec<(&str, &std::path::Path)> = [
        ("--out", &args.out),
        ("--plot", &args.plot),
        ("--plot-energy", &args.plot_energy),
    ]
    .into_iter()
    .filter_map(|(flag, path)| path.as_deref().map(|p| (flag, p)))
    .collect();
    crate::output::distinct_files(&[&args.file], &outputs)?;
    let (mut eq, text) = super::load_and_derive(&args.file)?;
    let method = match args.method {
        MethodArg::Rk4 => Method::Rk4,
        MethodArg::Dopri5 => Method::Dopri5,
        MethodArg::Rodas4 => Method::Rodas4,
    };
    let (rtol, atol) = tolerances(args);
    let mut simulation = eq.simulate(args.t_end).method(method).rtol(rtol).atol(atol);
    if let Some(h) = args.dt {
        simulation = simulation.step(h);
    }
    if let Some(every) = args.every {
        simulation = simulation.every(every);
    }
    if let Some(n) = args.max_steps {
        simulation = simulation.max_steps(n);
    }
    if args.energy || args.plot_energy.is_some() {
        simulation = simulation.energy();
    }
    for pair in &args.initial {
        let (name, value) = split(pair)?;
        let value = value
            .parse()
            .map_err(|_| Failure::input(format!("--initial {name}: `{value}` is not a number")))?;
        simulation = simulation.initial(name, value);
    }
    for pair in &args.input {
        let (name, text) = split(pair)?;
        simulation = simulation.input(name, text);
    }
    let bar = ProgressBar::new(1000);
    bar.set_style(ProgressStyle::with_template("{bar:40} t = {msg}").expect("a valid template"));
    let trajectory = simulation.run_with_progress(|t| {
        bar.set_position((1000.0 * t / args.t_end) as u64);
        bar.set_message(format!("{t:.4}"));
    });
    bar.finish_and_clear();
    // The state list is written only into a message about an unknown state.
    let trajectory = trajectory.map_err(|e| failure(args, &text, &state_list(&eq), e))?;
    if let Some((name, t, value)) = trajectory.first_non_finite() {
        return Err(Failure::solver(format!(
            "`{name}` is {value} at t = {}: an output or input left its domain (nothing written)",
            shortest(t)
        )));
    }
    let mut csv = Vec::new();
    trajectory
        .write_csv(&mut csv)
        .map_err(|e| Failure::input(format!("cannot write the CSV: {e}")))?;
    // A reader that stops early (`| head`) ends the output, not the command:
    // the plot is still drawn.
    let printed = match &args.out {
        Some(path) => std::fs::write(path, &csv)
            .map_err(|e| Failure::input(format!("{}: {e}", path.display()))),
        None => crate::output::stdout(&String::from_utf8_lossy(&csv)),
    };
    if let Some(path) = &args.plot {
        let series: Vec<(String, Vec<f64>)> = trajectory
            .names()
            .iter()
            .take(trajectory.state_names().len() + trajectory.output_names().len())
            .map(|name| {
                (
                    name.clone(),
                    trajectory.get(name).unwrap_or_default().to_vec(),
                )
            })
            .collect();
        report::time_series(path, &eq.name, trajectory.t(), &series)
            .map_err(|e| Failure::input(e.to_string()))?;
    }
    if let Some(path) = &args.plot_energy {
        let column = |name: &str| trajectory.energy(name).unwrap_or_default().to_vec();
        let series: Vec<(String, Vec<f64>)> = ["H", "P_sources", "P_dissipated"]
            .iter()
            .map(|name| (name.to_string(), column(name)))
            .collect();
        let title = format!("{}: energy", eq.name);
        report::energy_balance(
            path,
            &title,
            trajectory.t(),
            &series,
            &column("energy_residual"),
        )
        .map_err(|e| Failure::input(e.to_string()))?;
    }
    let s = trajectory.stats();
    let factors = match s.lu_entries {
        0 => String::new(),
        entries => format!(" (factors of at most {entries} entries)"),
    };
    crate::output::stderr(&format!(
        "steps {} (rejected {}), rhs evaluations {}, Jacobians {}, LU factorisations {}{factors}",
        s.steps, s.rejected, s.rhs_evals, s.jacobian_evals, s.lu_decompositions
    ));
    printed
}

/// The tolerances given, or the defaults: tighter with the energy balance,
/// whose residual measures the integration error and should read well below
/// a millionth of the energies (at 1e-6 it comes to a few millionths on the
/// pendulum and the RLC circuit).
fn tolerances(args: &Args) -> (f64, f64) {
    let balance = args.energy || args.plot_energy.is_some();
    let (rtol, atol) = if balance { (1e-8, 1e-11) } else { (1e-6, 1e-9) };
    (args.rtol.unwrap_or(rtol), args.atol.unwrap_or(atol))
}

/// The command's words for a simulation error: a failure of the integration
/// exits 3, bad settings and unknown names exit 1; an error about the model
/// (an input it leaves without a value) is shown at its place in the file.
fn failure(args: &Args, text: &str, states: &str, e: Error) -> Failure {
    let file = &args.file;
    match e {
        Error::Simulation { ref error, .. } => match gave_up(args, error) {
            Some(hint) => Failure::solver(format!("{e}\nhint: {hint}")),
            None => Failure::solver(e.to_string()),
        },
        Error::UnknownName {
            what: "state",
            name,
        } => Failure::input(format!("--initial: no state `{name}` (states: {states})")),
        Error::DerivativeState { .. } => Failure::input(format!("--initial: {e}")),
        Error::UnknownName {
            what: "input",
            name,
        } => Failure::input(format!("--input: the model has no input `{name}`")),
        Error::InExpression { element, error, .. } => {
            Failure::input(format!("--input {element}: {error}"))
        }
        Error::SimulationSettings(e) => Failure::input(settings(args, e)),
        other => Failure::model(file, text, locate(text, other)),
    }
}

/// The command's words for settings the integrator refuses: its flags, not the
/// solver's option names.
fn settings(args: &Args, e: solver::Error) -> String {
    use solver::Error as E;
    match e {
        E::BadTolerance { rtol, atol } => format!(
            "--rtol {} with --atol {}: --rtol must lie in [0, 1), --atol be at least 0, both \
             finite and not both 0",
            shortest(rtol),
            shortest(atol)
        ),
        E::BadOption {
            name: "fixed_step" | "initial_step",
            value,
        } => format!("--dt must be a positive, finite step, got {value}"),
        E::BadOption {
            name: "output interval",
            value,
        } => format!("--every must be a positive interval, got {value}"),
        E::BadOption { name, value } if name.starts_with("output times") => format!(
            "--every gives {value:.0} output times up to --t-end, more than 10⁷: give a larger --every"
        ),
        E::FixedStepRequired => "rk4 needs a step: give --dt".to_string(),
        E::MassMatrixUnsupported { .. } => {
            let method = args
                .method
                .to_possible_value()
                .map(|v| v.get_name().to_string());
            format!(
                "the model keeps a mass matrix (derivative causality not eliminated), which \
                 --method {} cannot integrate: use --method rodas4",
                method.unwrap_or_default()
            )
        }
        other => other.to_string(),
    }
}

/// A number as written in the shorter of its plain and scientific forms
/// (`1e-9`, not `0.000000001`).
fn shortest(v: f64) -> String {
    let (plain, scientific) = (v.to_string(), format!("{v:e}"));
    if scientific.len() < plain.len() {
        scientific
    } else {
        plain
    }
}

/// What to try when the integrator ran out of steps: for Dormand–Prince, the
/// stiff method, since running out is what it does on a stiff model (its
/// steps stay tiny however smooth the solution; a step size shrinking to
/// nothing is a blow-up or a singularity instead, and gets no hint); for rk4,
/// the steps its `--dt` takes; else more steps.
fn gave_up(args: &Args, error: &solver::Error) -> Option<String> {
    let &solver::Error::TooManySteps { max, .. } = error else {
        return None;
    };
    Some(match args.method {
        MethodArg::Dopri5 => "the model looks stiff (time scales far apart, which Dormand–Prince \
                              crosses only in tiny steps): try `--method rodas4`, or raise \
                              `--max-steps`"
            .to_string(),
        MethodArg::Rk4 => {
            let dt = args.dt.unwrap_or(args.t_end / f64::from(DEFAULT_RK4_STEPS));
            // The steps of the grid, a step's rounding aside.
            let steps = (args.t_end / dt - 1e-9).ceil();
            format!(
                "rk4 takes {steps} steps of {}: raise `--max-steps` to {steps}, or give a larger \
                 `--dt`",
                shortest(dt)
            )
        }
        MethodArg::Rodas4 => format!("raise `--max-steps` (now {max})"),
    })
}

fn state_list(eq: &bondgraph::equations::Equations) -> String {
    eq.states
        .iter()
        .map(|s| s.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}
