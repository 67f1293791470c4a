//! The one error type of the crate.

/// Everything that can go wrong while building formations, fields and scenarios.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    // ----- topologies ------------------------------------------------------------------
    /// A link or setting names a robot that does not exist.
    #[error("unknown robot `{name}`")]
    UnknownRobot {
        /// The name.
        name: String,
    },
    /// Two robots with one name.
    #[error("robot `{name}` is defined twice")]
    DuplicateRobot {
        /// The name.
        name: String,
    },
    /// A link from a robot to itself.
    #[error("robot `{name}` is linked to itself")]
    SelfLink {
        /// The robot.
        name: String,
    },
    /// A robot other than the leader that follows no one.
    #[error("robot `{name}` follows no partner: give it a link")]
    NoPartner {
        /// The robot.
        name: String,
    },
    /// Unidirectional links that go round in a cycle.
    #[error("unidirectional links form a cycle: {}", robots.join(" <- "))]
    UnidirectionalCycle {
        /// The robots on the cycle.
        robots: Vec<String>,
    },
    /// More than one robot marked as leader.
    #[error("two leaders: `{first}` and `{second}`")]
    TwoLeaders {
        /// The first leader.
        first: String,
        /// The second.
        second: String,
    },
    /// No robot marked as leader.
    #[error("the formation has no leader")]
    NoLeader,
    /// A setting that the others make necessary is missing (RK4 without a step).
    #[error("`{field}` is needed: {why}")]
    MissingSetting {
        /// The scenario-file field that is missing.
        field: &'static str,
        /// What needs it.
        why: &'static str,
        /// The field whose value needs it (where an error is shown).
        at: &'static str,
    },
    /// A mass, gain, length or time that must be positive (or non-negative).
    #[error("{what} must be {expected}, got {value}")]
    BadValue {
        /// What the value is for (`mass of R1`, `k of R1 <- R0`, `horizon`).
        what: String,
        /// The scenario-file field that holds it (`mass`, `k`, `horizon`).
        field: &'static str,
        /// What it must be.
        expected: &'static str,
        /// The value given.
        value: f64,
    },
    /// A robot that starts inside an obstacle.
    #[error("robot `{robot}` starts inside obstacle {obstacle}")]
    StartsInsideObstacle {
        /// The robot.
        robot: String,
        /// Index of the obstacle in the scenario.
        obstacle: usize,
    },
    // ----- scenarios and runs ----------------------------------------------------------
    /// A scenario file that is not valid RON or does not fit the format.
    #[error("{line}:{column}: {message}")]
    Ron {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the RON reader said.
        message: String,
    },
    /// An element of the virtual graph is not what the energy bookkeeping
    /// expects of its name (a bug in the graph or the bookkeeping).
    #[error("element `{element}` of the virtual graph: expected {expected}, found {found}")]
    EnergyPart {
        /// The element.
        element: String,
        /// What its part in the energy was expected to be.
        expected: String,
        /// Its share in the power balance.
        found: String,
    },
    /// An error from the bond-graph core while building or deriving the formation.
    #[error(transparent)]
    BondGraph(#[from] bondgraph::Error),
    /// An expression (a force law, a desired path) that does not parse or evaluate.
    #[error(transparent)]
    Expression(#[from] bondgraph::symbolic::Error),
    /// A force law's expression that does not parse or names a quantity the law
    /// cannot see.
    #[error("in {axis} of force `{name}`: {error}")]
    ForceLaw {
        /// The force law's name.
        name: String,
        /// `fx` or `fy`.
        axis: &'static str,
        /// What is wrong, with its place in the expression.
        error: Box<bondgraph::symbolic::Error>,
    },
    // ----- control laws ----------------------------------------------------------------
    /// Equations with a mass matrix or implicit equations, from which no robot's
    /// force can be read as an expression.
    #[error(
        "the formation's derived equations are not explicit (derivative causality or an unsolved algebraic loop), so its control laws cannot be written out"
    )]
    NotExplicit,
    /// A robot whose mass has no momentum state in the equations given.
    #[error(
        "robot `{robot}` has no momentum state in the equations: they are not of this formation's bond graph"
    )]
    NoMomentum {
        /// The robot.
        robot: String,
    },
    /// A bond at a robot's velocity junction that none of the formation's parts
    /// made (a bond graph that was changed after it was built).
    #[error("element `{element}` acts on robot `{robot}` but belongs to no part of the formation")]
    UnattributedForce {
        /// The robot.
        robot: String,
        /// The element at the other end of the bond.
        element: String,
    },
    /// A name in a robot's law that stands for two things (a robot named like a
    /// parameter, say), so that the law's text would be ambiguous.
    #[error("the law of robot `{robot}` would use the name `{name}` for two quantities")]
    SymbolClash {
        /// The robot.
        robot: String,
        /// The name.
        name: String,
    },
    // ----- potential fields ----------------------------------------------------------
    /// A grid, tolerance or solver setting that is out of range.
    #[error("bad potential-field setting `{name}` = {value}")]
    BadFieldSetting {
        /// Which setting.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A node on the workspace border left free: Laplace's equation needs Dirichlet
    /// data on the whole border (fix it with `Grid::fix_border`).
    #[error("border node ({i}, {j}) of the potential grid is free; fix the border")]
    FreeBorderNode {
        /// Node index along x.
        i: usize,
        /// Node index along y.
        j: usize,
    },
    /// A node index outside the grid.
    #[error("node ({i}, {j}) is outside the potential grid of {nx} × {ny} nodes")]
    NodeOutsideGrid {
        /// Node index along x.
        i: usize,
        /// Node index along y.
        j: usize,
        /// Nodes along x.
        nx: usize,
        /// Nodes along y.
        ny: usize,
    },
    /// A point outside the workspace where one inside is needed (a goal, a start).
    #[error("point ({x}, {y}) is outside the potential field's workspace")]
    PointOutsideWorkspace {
        /// x coordinate.
        x: f64,
        /// y coordinate.
        y: f64,
    },
    /// A field solve that used its iteration budget before reaching the tolerance.
    #[error(
        "{solver} did not reach residual {tol:e} in {iterations} iterations (residual {residual:e})"
    )]
    FieldNotConverged {
        /// The solver.
        solver: &'static str,
        /// Iterations made.
        iterations: usize,
        /// Largest scaled residual at the end.
        residual: f64,
        /// The tolerance asked for.
        tol: f64,
    },
    /// A field solve that stopped making progress (a tolerance below round-off, or a
    /// solver that diverges).
    #[error(
        "{solver} stopped making progress after {iterations} iterations at residual {residual:e}"
    )]
    FieldStalled {
        /// The solver.
        solver: &'static str,
        /// Iterations made.
        iterations: usize,
        /// Largest scaled residual at the end.
        residual: f64,
    },
    /// A field solve that would take hours: its estimated work is over
    /// [`crate::field_spec::MAX_FIELD_WORK`] node updates.
    #[error(
        "`solver: {solver}` on {nx} × {ny} nodes needs about {sweeps:.1e} sweeps ({work:.1e} node updates, \
         over the {limit:.0e} bondkit runs): use Multigrid or ConjugateGradient, or fewer nodes"
    )]
    FieldTooSlow {
        /// The solver, as the file names it.
        solver: &'static str,
        /// Nodes along x.
        nx: usize,
        /// Nodes along y.
        ny: usize,
        /// Estimated sweeps to the tolerance.
        sweeps: f64,
        /// Estimated node updates, sweeps × nodes.
        work: f64,
        /// The most node updates a solve may take.
        limit: f64,
    },
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
