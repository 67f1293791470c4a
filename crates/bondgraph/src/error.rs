//! The one error type of the crate.

/// Everything that can go wrong while building, parsing, analysing or evaluating a
/// bond graph. Variants carry the names and positions a user needs to find the cause.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    // ----- expressions -------------------------------------------------------------
    /// An error of the expression engine outside any one element's law.
    #[error(transparent)]
    Expression(#[from] symbolic::Error),

    // ----- model ---------------------------------------------------------------------
    /// A name that is not an identifier.
    #[error("`{name}` is not a valid name: use letters, digits and `_`, not starting with a digit")]
    InvalidName {
        /// The name.
        name: String,
    },
    /// A name that expressions already give a meaning: `t`, the time.
    #[error("`{name}` is reserved for time: choose another name")]
    ReservedName {
        /// The name.
        name: String,
    },
    /// A name given twice.
    #[error("{what} `{name}` is defined twice")]
    DuplicateName {
        /// What kind of thing (element, bond, parameter, input, initial value).
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A name that refers to nothing.
    #[error("unknown {what} `{name}`")]
    UnknownName {
        /// What kind of thing was looked for.
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A bond names an element that does not exist.
    #[error("unknown element `{name}`")]
    UnknownElement {
        /// The name.
        name: String,
    },
    /// A bond handle or name that does not exist.
    #[error("unknown bond `{name}`")]
    UnknownBond {
        /// The name.
        name: String,
    },
    /// A bond from an element to itself.
    #[error("element `{element}` is bonded to itself")]
    SelfBond {
        /// The element.
        element: String,
    },
    /// A value that is NaN or infinite.
    #[error("`{name}` is not a finite number")]
    NonFinite {
        /// What the value is for.
        name: String,
    },
    /// An element with the wrong number of bonds.
    #[error("{kind} element `{element}` needs {expected} bond(s), has {found}")]
    PortCount {
        /// The element.
        element: String,
        /// Its type (`C`, `TF`, `0`, …).
        kind: &'static str,
        /// How many bonds it takes.
        expected: String,
        /// How many it has.
        found: usize,
    },
    /// A bond pointing the wrong way for its element.
    #[error("bond `{bond}` at `{element}` must point {expected}")]
    BondDirection {
        /// The element.
        element: String,
        /// The bond.
        bond: String,
        /// The direction it must have.
        expected: &'static str,
    },
    /// An error inside one expression of an element (the span in `error` is relative
    /// to that expression's text).
    #[error("in {field} of `{element}`: {error}")]
    InExpression {
        /// The element (or `parameters`, `inputs`).
        element: String,
        /// Which of its expressions.
        field: &'static str,
        /// The expression text.
        text: String,
        /// What went wrong.
        error: Box<symbolic::Error>,
    },
    /// A model or scenario file that is not valid RON or does not fit the format.
    #[error("{line}:{column}: {message}")]
    Ron {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the RON reader said.
        message: String,
    },
    /// An error in a file's content, with the position of the text it comes from.
    #[error("{line}:{column}: {error}")]
    At {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong there.
        error: Box<Error>,
    },

    // ----- components ----------------------------------------------------------------
    /// A port of an instance that nothing connects: a power port no bond
    /// reaches, or a signal port (an input of the component without a value)
    /// the instance does not bind.
    #[error("port `{port}` of instance `{instance}` is not connected")]
    PortUnconnected {
        /// The instance.
        instance: String,
        /// The port.
        port: String,
    },
    /// A power port reached by two bonds: a port takes one.
    #[error("port `{port}` of instance `{instance}` is connected twice: a port takes one bond")]
    PortConnectedTwice {
        /// The instance.
        instance: String,
        /// The port.
        port: String,
    },
    /// A port its component does not have.
    #[error("instance `{instance}` of `{component}` has no port `{port}`; its ports: {}", names(.ports))]
    UnknownPort {
        /// The instance.
        instance: String,
        /// Its component.
        component: String,
        /// The port asked for.
        port: String,
        /// The ports it has.
        ports: Vec<String>,
    },
    /// A bond or port names an instance that does not exist.
    #[error("unknown instance `{name}`")]
    UnknownInstance {
        /// The name.
        name: String,
    },
    /// An instance of a component that is neither in the file, nor in a file
    /// it includes, nor in the library.
    #[error("unknown component `{name}`: not defined in the file, in the files it includes, or in the library ({})", names(.library))]
    UnknownComponent {
        /// The name.
        name: String,
        /// The library's components.
        library: Vec<String>,
    },
    /// An instance overrides a parameter its component does not have.
    #[error(
        "component `{component}` has no parameter or signal port `{parameter}` for instance `{instance}` to set"
    )]
    UnknownOverride {
        /// The instance.
        instance: String,
        /// Its component.
        component: String,
        /// The name given.
        parameter: String,
    },
    /// A component that contains itself, directly or through others.
    #[error("component `{}` contains itself: {}", .cycle[0], .cycle.join(" → "))]
    ComponentCycle {
        /// The components around the cycle, the first repeated at the end.
        cycle: Vec<String>,
    },
    /// A power port used against its direction.
    #[error("power-direction conflict at port `{instance}.{port}`: power goes {} the component there (`{declared:?}`), but {used}", .declared.words())]
    PortDirection {
        /// The instance.
        instance: String,
        /// The port.
        port: String,
        /// Its direction.
        declared: crate::model::compose::Power,
        /// How it was used.
        used: String,
    },
    /// An error inside an instance, with the path of instances to it.
    #[error("in instance `{}` of `{component}`: {error}", .path.join("_"))]
    InInstance {
        /// The instances, outermost first; joined by `_` they are the prefix
        /// of the names inside.
        path: Vec<String>,
        /// The component of the innermost instance.
        component: String,
        /// What is wrong there.
        error: Box<Error>,
    },
    /// An error in another file (a component file a model includes); its
    /// line and column are in that file.
    #[error("{path}: {error}")]
    InFile {
        /// The file, as written in the including file, joined to its folder.
        path: String,
        /// What is wrong there.
        error: Box<Error>,
    },
    /// A file whose bytes are not UTF-8 text.
    #[error(
        "line {line}, column {column}: byte 0x{byte:02x} is not UTF-8; bondkit reads UTF-8 text"
    )]
    NotUtf8 {
        /// 1-based line of the first byte that is not UTF-8.
        line: usize,
        /// 1-based column, in characters.
        column: usize,
        /// The byte.
        byte: u8,
    },
    /// A component file that cannot be read, or a path that is not allowed.
    #[error("cannot read component file `{path}`: {reason}")]
    ComponentFile {
        /// The path as written.
        path: String,
        /// Why.
        reason: String,
    },

    // ----- causality and equations ---------------------------------------------------
    /// Causality cannot be assigned consistently: the model is ill-posed.
    #[error("{}", conflicts.iter().map(|c| c.to_string()).collect::<Vec<_>>().join("; "))]
    CausalConflict {
        /// Every conflict found.
        conflicts: Vec<ConflictReport>,
    },
    /// An initial value for the state of a storage element in derivative
    /// causality: such an element has no state, its variable follows from the
    /// states of the storage it is rigidly tied to.
    #[error("{}", derivative_state(state, element, tied_to, states))]
    DerivativeState {
        /// The state named (`p_back`).
        state: String,
        /// The element in derivative causality (`back`).
        element: String,
        /// The states its variable is computed from (`p_front`); empty when
        /// none are.
        tied_to: Vec<String>,
        /// Every state of the model.
        states: Vec<String>,
    },
    /// A storage element in derivative causality whose law is not affine in its
    /// state, so its state cannot be solved from the imposed effort or flow.
    #[error(
        "`{element}` is in derivative causality: its state must be solved from its law, \
         which needs a law affine in the state (such as `k*q` or `p/m`)"
    )]
    NonlinearDerivative {
        /// The element.
        element: String,
    },
    /// Newton's method found no solution of the algebraic equations.
    #[error("the algebraic equations have no solution near the last one at t = {t}")]
    AlgebraicFailure {
        /// Time of the evaluation.
        t: f64,
    },
    /// An operation that needs explicit equations ẋ = f(x, u, t) met a model with
    /// a mass matrix or implicit algebraic equations.
    #[error("the equations are implicit (derivative causality or an unsolved algebraic loop)")]
    NotExplicit,
    /// Derivative causality needs the time derivative of an input given without an
    /// expression of `t`.
    #[error(
        "`{element}` is in derivative causality and needs the derivative of input `{input}`: give the input as an expression of t"
    )]
    NoInputDerivative {
        /// The input.
        input: String,
        /// The element in derivative causality.
        element: String,
    },
    /// An input that has no expression of `t`, when the equations are compiled
    /// for evaluation.
    #[error(
        "input `{input}` has no value: give it an expression of t in the model, or one when simulating (`--input {input}=EXPR`)"
    )]
    InputWithoutValue {
        /// The input.
        input: String,
    },
    /// A trajectory that would hold more than
    /// [`crate::simulation::MAX_TRAJECTORY_VALUES`] numbers, refused before the run.
    #[cfg(feature = "solver")]
    #[error(
        "the trajectory would have {rows} rows of {columns} values, about {} MB; \
         at most {} values (about {} MB) are kept: ask for a longer output interval \
         or a shorter time",
        bytes / 1_000_000,
        crate::simulation::MAX_TRAJECTORY_VALUES,
        crate::simulation::MAX_TRAJECTORY_VALUES * 8 / 1_000_000
    )]
    TrajectoryTooLarge {
        /// Output times asked for.
        rows: usize,
        /// Values per row (states, outputs and inputs).
        columns: usize,
        /// The memory the values would take, in bytes.
        bytes: usize,
    },
    /// Simulation settings the integrator refuses (a tolerance, a step, the
    /// output times).
    #[cfg(feature = "solver")]
    #[error("{0}")]
    SimulationSettings(solver::Error),
    /// The integration failed; `cause` is the evaluation error behind it, when
    /// there was one (Newton failing on an algebraic loop).
    #[cfg(feature = "solver")]
    #[error("simulation failed: {error}{}", cause.as_ref().map(|c| format!(" ({c})")).unwrap_or_default())]
    Simulation {
        /// What the integrator reported, with the time.
        error: solver::Error,
        /// The evaluation error behind it.
        cause: Option<Box<Error>>,
    },
    /// A list of values with the wrong number of entries.
    #[error("{what}: expected {expected} value(s), got {found}")]
    WrongLength {
        /// What the values are (`states`, `inputs`, `partial derivatives of f`).
        what: String,
        /// How many were expected.
        expected: usize,
        /// How many were given.
        found: usize,
    },
    /// An entry of the state-space matrices, or of their constant terms, that is
    /// infinite or NaN with the parameter values substituted: a value overflows
    /// (a mass of 1e-308 makes b/m infinite).
    #[error(
        "{matrix}[{}] is {value}, not a finite number: the parameter values in the equation of `{row}` overflow",
        entry_index(.row, .column.as_deref())
    )]
    NonFiniteEntry {
        /// `A`, `B`, `C`, `D`, `e` or `e_y`.
        matrix: &'static str,
        /// The entry's row: a state (`A`, `B`, `e`) or an output (`C`, `D`, `e_y`).
        row: String,
        /// The entry's column, a state or an input; `None` for `e` and `e_y`.
        column: Option<String>,
        /// What it came out as.
        value: f64,
    },

    // ----- energy and the port-Hamiltonian form -------------------------------------
    /// A nonlinear storage law whose integral, the element's stored energy, has
    /// no form bondkit integrates.
    #[error(
        "the stored energy of `{element}` is the integral of its law `{law}`, which bondkit integrates only for {}",
        crate::equations::integrate::SUPPORTED
    )]
    StorageEnergy {
        /// The storage element.
        element: String,
        /// Its law, as text.
        law: String,
    },
    /// Derivative causality whose mass matrix could not be eliminated
    /// symbolically: `E(x)·ẋ = f` has no explicit port-Hamiltonian form.
    #[error(
        "no port-Hamiltonian form: the derivative causality of {} leaves a mass matrix that could not be eliminated",
        names(.elements)
    )]
    PortHamiltonianMassMatrix {
        /// The storage elements in derivative causality.
        elements: Vec<String>,
    },
    /// An algebraic loop left implicit (nonlinear, or too large to solve
    /// symbolically).
    #[error(
        "no port-Hamiltonian form: the algebraic equations of {} stay implicit (nonlinear, or too large to solve symbolically)",
        names(.elements)
    )]
    PortHamiltonianImplicitLoop {
        /// The elements of the loops (or the unknowns, for an implicit law in
        /// no loop).
        elements: Vec<String>,
    },
    /// A storage element whose energy depends on more than its own state (a law
    /// modulated by time, an input, a signal or another state): ∇H would not be
    /// its co-energy.
    #[error(
        "no port-Hamiltonian form: the energy of `{element}` depends on {depends}, not on its own state alone"
    )]
    PortHamiltonianModulatedStorage {
        /// The storage element.
        element: String,
        /// What else it depends on (names).
        depends: String,
    },
    /// A storage element in derivative causality that follows a source: its
    /// energy's rate would need the derivative of the source's value.
    #[error(
        "no port-Hamiltonian form: `{element}` is in derivative causality and follows the source `{supply}`, so ẋ would depend on the rate of the input"
    )]
    PortHamiltonianDerivativeSource {
        /// The storage element in derivative causality.
        element: String,
        /// The source.
        supply: String,
    },
    /// Derivative causality in a model whose equations are not linear, or too
    /// large for the symbolic elimination of the coupled energy.
    #[error(
        "no port-Hamiltonian form: with {} in derivative causality bondkit derives it only for linear models of up to {limit} states",
        names(.elements)
    )]
    PortHamiltonianDerivative {
        /// The storage elements in derivative causality.
        elements: Vec<String>,
        /// The most states.
        limit: usize,
    },
    /// Equations that are not affine in the co-energies, the source values and
    /// the resistor outputs (a law that couples them nonlinearly), or nonlinear
    /// resistors whose inputs depend on each other.
    #[error("no port-Hamiltonian form: {why} (through {})", names(.elements))]
    PortHamiltonianNonlinear {
        /// What is not linear.
        why: &'static str,
        /// The elements involved.
        elements: Vec<String>,
    },

    // ----- equilibrium ---------------------------------------------------------------
    /// An affine model with no equilibrium: `A·x = −(B·u + e)` has no solution
    /// (`A` is singular and the right side is outside its range), as for a constant
    /// force on a body that nothing holds.
    #[error(
        "no equilibrium: no state makes {} zero (A is singular and the constant terms are outside its range; the least residual is {})",
        derivatives(.states),
        shown(*.residual)
    )]
    NoEquilibrium {
        /// The states whose derivative cannot be brought to zero.
        states: Vec<String>,
        /// The largest of those derivatives at the least-squares solution.
        residual: f64,
    },
    /// An affine model whose equilibrium is not unique: `A` is singular and the
    /// constant terms are in its range, so a free mode (a body that no spring
    /// holds, a sensor that only integrates) can take any value at rest.
    #[error(
        "the equilibrium is not unique: {} can change without leaving rest (a free mode, such as a body that no spring holds or a sensor that only integrates)",
        names(.states)
    )]
    EquilibriumNotUnique {
        /// The states that move along the free modes.
        states: Vec<String>,
    },
    /// Newton's method found no equilibrium of a nonlinear model from its guess.
    #[error(
        "no equilibrium found: Newton's method stopped after {iterations} iteration(s) with {} {}",
        derivatives(.states),
        match residual.is_finite() {
            true => format!("still {} away from zero", shown(*.residual)),
            false => "not finite (or their derivatives)".to_string(),
        }
    )]
    EquilibriumNotFound {
        /// The states whose derivative it could not bring to zero.
        states: Vec<String>,
        /// The largest of those derivatives where it stopped (NaN: not finite).
        residual: f64,
        /// Iterations made.
        iterations: usize,
    },
    /// A model too large for the dense matrices the equilibrium is solved with.
    #[error(
        "the equilibrium is solved with dense matrices, for up to {limit} states; this model has {states}"
    )]
    EquilibriumTooLarge {
        /// The model's states.
        states: usize,
        /// The most there may be.
        limit: usize,
    },
}

/// `d/dt a, d/dt b` for states `a`, `b`.
fn derivatives(states: &[String]) -> String {
    listed(states, |s| format!("d/dt {s}"))
}

/// `` `a`, `b` ``.
fn names(states: &[String]) -> String {
    listed(states, |s| format!("`{s}`"))
}

/// The first few items, each written by `item`, and how many more there are.
fn listed(items: &[String], item: impl Fn(&str) -> String) -> String {
    const SHOWN: usize = 6;
    let list: Vec<String> = items.iter().take(SHOWN).map(|s| item(s)).collect();
    match items.len() > SHOWN {
        true => format!("{} and {} more", list.join(", "), items.len() - SHOWN),
        false => list.join(", "),
    }
}

/// A number for a message: four significant digits, in exponent form when
/// very large or small.
fn shown(v: f64) -> String {
    if v == 0.0 {
        "0".to_string()
    } else if (1e-3..1e6).contains(&v.abs()) {
        // Digits after the point for four significant ones.
        let decimals = (3 - v.abs().log10().floor() as i32).max(0) as usize;
        let text = format!("{v:.decimals$}");
        match text.contains('.') {
            true => text.trim_end_matches('0').trim_end_matches('.').to_string(),
            false => text,
        }
    } else {
        format!("{v:.3e}")
    }
}

/// `row` or `row, column`, for a matrix entry in a message.
fn entry_index(row: &str, column: Option<&str>) -> String {
    match column {
        Some(column) => format!("{row}, {column}"),
        None => row.to_string(),
    }
}

/// The message of [`Error::DerivativeState`].
fn derivative_state(state: &str, element: &str, tied_to: &[String], states: &[String]) -> String {
    let list = |names: &[String]| {
        names
            .iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let head = format!("`{element}` has no state `{state}`: it is in derivative causality");
    match tied_to {
        [] if states.is_empty() => format!("{head}, and the model has no states"),
        [] => format!("{head}; the states are {}", list(states)),
        [one] => format!("{head}, carried by state `{one}`: give the initial value there"),
        many => format!(
            "{head}, carried by states {}: set those instead",
            list(many)
        ),
    }
}

/// Why causality could not be assigned consistently.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConflictKind {
    /// Two efforts imposed on one 0-junction.
    TwoEfforts,
    /// Two flows imposed on one 1-junction.
    TwoFlows,
    /// Nothing imposes the effort of a 0-junction (every bond takes it).
    NoEffort,
    /// Nothing imposes the flow of a 1-junction.
    NoFlow,
    /// A transformer or gyrator whose two bonds disagree.
    TwoPort,
    /// A source, sensor or user-fixed bond forced against its causality.
    Forced,
}

/// One causal conflict, by name.
#[derive(Debug, Clone, PartialEq)]
pub struct ConflictReport {
    /// What went wrong.
    pub kind: ConflictKind,
    /// The element where the demands met.
    pub at: String,
    /// Its type (`0`, `1`, `TF`, …).
    pub at_type: &'static str,
    /// The bond on which they met.
    pub bond: String,
    /// The elements whose demands collided.
    pub involved: Vec<String>,
}

impl std::fmt::Display for ConflictReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use ConflictKind as K;
        let what = match self.kind {
            K::TwoEfforts => "two efforts imposed",
            K::TwoFlows => "two flows imposed",
            K::NoEffort => "no element imposes the effort",
            K::NoFlow => "no element imposes the flow",
            K::TwoPort => "its two bonds disagree",
            K::Forced => "a fixed causality is forced the other way",
        };
        let names: Vec<String> = self.involved.iter().map(|n| format!("`{n}`")).collect();
        write!(
            f,
            "causal conflict at {} `{}` (bond `{}`): {what}; involved: {}",
            self.at_type,
            self.at,
            self.bond,
            names.join(", ")
        )
    }
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
