//! What one point of a sweep gives: its status and the summary metrics of its
//! run, as the cells of its row.

use formation::metrics::Metrics;
use formation::scenario::Scenario;

/// How a point's run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// The run finished and the formation held together.
    Ok,
    /// The run finished but a link stretched past
    /// [`formation::metrics::COME_APART`] times the longest natural length.
    CameApart,
    /// The integration failed (the message has the time).
    SolverFailure(String),
    /// The point's scenario was refused before it ran (a robot that starts
    /// inside the obstacle, a negative friction drawn from a normal
    /// distribution).
    Invalid(String),
}

impl Status {
    /// The `status` cell.
    pub fn name(&self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::CameApart => "came apart",
            Status::SolverFailure(_) => "solver failure",
            Status::Invalid(_) => "invalid",
        }
    }

    /// The `message` cell.
    pub fn message(&self) -> &str {
        match self {
            Status::Ok | Status::CameApart => "",
            Status::SolverFailure(m) | Status::Invalid(m) => m,
        }
    }
}

/// The status and metric columns of a row, after the point and its values.
pub const COLUMNS: [&str; 16] = [
    "status",
    "message",
    "robots",
    "states",
    "steps",
    "final_goal_error",
    "time_to_goal",
    "max_tracking_error",
    "final_tracking_error",
    "min_clearance",
    "final_shape_error",
    "max_shape_error",
    "min_pair_distance",
    "final_min_pair_distance",
    "peak_gain",
    "string_stable_friction",
];

/// Columns that hold whole numbers (Int64 in Parquet).
pub const COUNT_COLUMNS: [&str; 4] = ["point", "robots", "states", "steps"];

/// Columns that hold text whatever they look like.
pub const TEXT_COLUMNS: [&str; 2] = ["status", "message"];

/// A point's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// How it ended.
    pub status: Status,
    /// The cells of [`COLUMNS`] after `status` and `message`.
    metrics: Vec<String>,
}

fn cell(x: Option<f64>) -> String {
    x.map_or_else(String::new, |v| v.to_string())
}

/// The cascade's figures of a scenario (which need only its topology): the
/// largest peak gain of a unidirectional link, and the friction that would
/// bring it to 1 for the link that needs the most.
fn cascade(scenario: &Scenario) -> [Option<f64>; 2] {
    let Ok(topology) = scenario.topology() else {
        return [None, None];
    };
    let peak = formation::cascade::largest_peak_gain(scenario)
        .ok()
        .flatten();
    let least = topology
        .links
        .iter()
        .filter(|l| l.coupling == formation::topology::Coupling::Unidirectional)
        .map(|l| formation::cascade::string_stable_friction(scenario.mass, l.k, l.b))
        .reduce(f64::max);
    [peak, least]
}

impl Outcome {
    /// Runs a point's scenario and measures it.
    pub fn of(scenario: &Scenario) -> Outcome {
        let [peak, least] = cascade(scenario);
        let robots = scenario.topology().ok().map(|t| t.robots.len() as f64);
        let mut outcome = Outcome {
            status: Status::Ok,
            metrics: vec![cell(robots)],
        };
        let run = match formation::run::run(scenario) {
            Ok(run) => run,
            Err(formation::Error::BondGraph(e @ bondgraph::Error::Simulation { .. })) => {
                outcome.status = Status::SolverFailure(e.to_string());
                return outcome.with_cascade(peak, least);
            }
            Err(e) => {
                outcome.status = Status::Invalid(e.to_string());
                return outcome.with_cascade(peak, least);
            }
        };
        let metrics = match Metrics::of(&run) {
            Ok(m) => m,
            Err(e) => {
                outcome.status = Status::Invalid(e.to_string());
                return outcome.with_cascade(peak, least);
            }
        };
        if scenario.topology().is_ok_and(|t| metrics.came_apart(&t)) {
            outcome.status = Status::CameApart;
        }
        outcome.metrics.extend(
            [
                Some(run.states as f64),
                Some(run.stats.steps as f64),
                Some(metrics.final_goal_error),
                metrics.time_to_goal,
                metrics.max_tracking_error,
                metrics.final_tracking_error,
                metrics.min_clearance,
                Some(metrics.final_shape_error),
                Some(metrics.max_shape_error),
                metrics.min_pair_distance,
                metrics.final_min_pair_distance,
                peak,
                least,
            ]
            .map(cell),
        );
        outcome
    }

    /// An outcome without a run: empty metrics but the cascade's.
    fn with_cascade(mut self, peak: Option<f64>, least: Option<f64>) -> Outcome {
        let runs = COLUMNS.len() - 2 - self.metrics.len() - 2;
        self.metrics
            .extend(std::iter::repeat_n(String::new(), runs));
        self.metrics.extend([cell(peak), cell(least)]);
        self
    }

    /// A point that could not even be made into a scenario.
    pub fn invalid(message: String) -> Outcome {
        Outcome {
            status: Status::Invalid(message),
            metrics: vec![String::new()],
        }
        .with_cascade(None, None)
    }

    /// The cells of [`COLUMNS`].
    pub fn cells(&self) -> Vec<String> {
        let mut cells = vec![
            self.status.name().to_string(),
            self.status.message().to_string(),
        ];
        cells.extend(self.metrics.iter().cloned());
        cells
    }
}
