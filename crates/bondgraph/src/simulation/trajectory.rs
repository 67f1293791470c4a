//! [`Trajectory`]: what a simulation returns, read by name.

use std::io::{self, Write};
use std::time::Duration;

/// A simulated trajectory: time, and every state, sensor output and input at
/// each output time, each one reachable by name.
///
/// Columns are stored one per variable, in the order states, outputs, inputs
/// (the order of the CSV that [`Trajectory::write_csv`] writes).
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    t: Vec<f64>,
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
    states: usize,
    outputs: usize,
    /// Energy and extra columns, after the inputs ([`Trajectory::energy`]).
    energy: usize,
    final_state: Vec<f64>,
    stats: solver::Stats,
    timings: [Duration; 2],
}

/// Which group of variables a name belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Group {
    States,
    Outputs,
    Inputs,
    Energy,
}

impl Trajectory {
    /// A trajectory from rows: `states[k]` and `observed[k]` (sensor outputs,
    /// then inputs) at `t[k]`. Consumes the rows one by one, so the rows and
    /// the columns are not both held at full size.
    pub(crate) fn from_rows(
        t: Vec<f64>,
        names: Vec<String>,
        counts: [usize; 2],
        states: Vec<Vec<f64>>,
        observed: Vec<Vec<f64>>,
        stats: solver::Stats,
        timings: [Duration; 2],
    ) -> Trajectory {
        let [n_states, n_outputs] = counts;
        let mut columns: Vec<Vec<f64>> = (0..names.len())
            .map(|_| Vec::with_capacity(t.len()))
            .collect();
        let mut final_state = Vec::new();
        for (x, y) in states.into_iter().zip(observed) {
            for (column, v) in columns.iter_mut().zip(x.iter().chain(&y)) {
                column.push(*v);
            }
            final_state = x;
        }
        Trajectory {
            t,
            names,
            columns,
            states: n_states,
            outputs: n_outputs,
            energy: 0,
            final_state,
            stats,
            timings,
        }
    }

    /// The output times.
    pub fn t(&self) -> &[f64] {
        &self.t
    }

    /// Number of output times.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when there is no output time.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The values of a state, sensor output or input, by name.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        let i = self.names.iter().position(|n| n == name)?;
        Some(&self.columns[i])
    }

    /// The values of a state, by name (`q_spring`, `p_mass`).
    pub fn state(&self, name: &str) -> Option<&[f64]> {
        self.in_group(Group::States, name)
    }

    /// The values of a sensor output, by the sensor's name.
    pub fn output(&self, name: &str) -> Option<&[f64]> {
        self.in_group(Group::Outputs, name)
    }

    /// The values of an input, by name.
    pub fn input(&self, name: &str) -> Option<&[f64]> {
        self.in_group(Group::Inputs, name)
    }

    /// Every variable's name: states, then outputs, then inputs.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The states' names, in the order of the equations.
    pub fn state_names(&self) -> &[String] {
        &self.names[..self.states]
    }

    /// The sensor outputs' names.
    pub fn output_names(&self) -> &[String] {
        &self.names[self.states..self.states + self.outputs]
    }

    /// The inputs' names.
    pub fn input_names(&self) -> &[String] {
        &self.names[self.range(Group::Inputs)]
    }

    /// The values of an energy column (`H`, `P_sources`, `P_dissipated`,
    /// `energy_residual`), present when the simulation was asked for them
    /// ([`crate::simulation::Simulation::energy`]), or of an extra column
    /// ([`crate::simulation::Simulation::record`],
    /// [`crate::simulation::Simulation::accumulate`]), which follow them.
    pub fn energy(&self, name: &str) -> Option<&[f64]> {
        self.in_group(Group::Energy, name)
    }

    /// The energy and extra columns' names (empty unless asked for).
    pub fn energy_names(&self) -> &[String] {
        &self.names[self.range(Group::Energy)]
    }

    /// Appends an energy column.
    pub(crate) fn push_energy(&mut self, name: &str, column: Vec<f64>) {
        self.names.push(name.to_string());
        self.columns.push(column);
        self.energy += 1;
    }

    /// The earliest value that is infinite or NaN, with its variable's name and
    /// time: a sensor output or an input outside its domain (`sqrt(t - 0.5)`
    /// before t = 0.5). The integrator refuses non-finite states, so only
    /// outputs and inputs can hold one. Of two at the same time, the first
    /// column's.
    pub fn first_non_finite(&self) -> Option<(&str, f64, f64)> {
        let (row, column) = self
            .columns
            .iter()
            .enumerate()
            .filter_map(|(c, values)| Some((values.iter().position(|v| !v.is_finite())?, c)))
            .min()?;
        Some((&self.names[column], self.t[row], self.columns[column][row]))
    }

    /// Every state at the last output time (empty when there is none).
    pub fn final_state(&self) -> &[f64] {
        &self.final_state
    }

    /// The integrator's statistics.
    pub fn stats(&self) -> solver::Stats {
        self.stats
    }

    /// Wall-clock time spent compiling the equations and integrating them, in
    /// that order (the outputs and inputs, evaluated afterwards at the output
    /// times, are in neither).
    pub fn timings(&self) -> [Duration; 2] {
        self.timings
    }

    /// The column range of a group.
    fn range(&self, group: Group) -> std::ops::Range<usize> {
        let (s, o) = (self.states, self.outputs);
        match group {
            Group::States => 0..s,
            Group::Outputs => s..s + o,
            Group::Inputs => s + o..self.names.len() - self.energy,
            Group::Energy => self.names.len() - self.energy..self.names.len(),
        }
    }

    fn in_group(&self, group: Group, name: &str) -> Option<&[f64]> {
        let range = self.range(group);
        let i = self.names[range.clone()].iter().position(|n| n == name)?;
        Some(&self.columns[range.start + i])
    }

    /// Writes the trajectory as CSV: a header `t,NAME,…` (states, outputs,
    /// inputs, energy columns when present), then one row per output time. Numbers are written in Rust's
    /// shortest form that reads back to the same value.
    ///
    /// # Errors
    /// What the writer reports (a closed pipe, a full disk).
    pub fn write_csv(&self, out: &mut dyn Write) -> io::Result<()> {
        let mut w = io::BufWriter::new(out);
        write!(w, "t")?;
        for name in &self.names {
            write!(w, ",{name}")?;
        }
        writeln!(w)?;
        for (k, t) in self.t.iter().enumerate() {
            write!(w, "{t}")?;
            for column in &self.columns {
                write!(w, ",{}", column[k])?;
            }
            writeln!(w)?;
        }
        w.flush()
    }
}
