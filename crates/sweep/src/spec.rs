//! Sweep spec files (RON) and the sweep they stand for: a base scenario, values
//! set on it once, and axes whose every combination is one point.
//!
//! ```ron
//! Sweep(
//!     base: "../../scenarios/paper/s1.ron",  // relative to the spec file
//!     set: {"solver.rtol": 1e-6, "output_step": 0.1},
//!     axes: [
//!         (path: "formation.levels", values: Linear(from: 2, to: 40, count: 20)),
//!         (path: "friction", values: Log(from: 0.5, to: 20, count: 12)),
//!     ],
//! )
//! ```
//!
//! Points are numbered in row-major order: the last axis varies fastest.

use std::collections::BTreeMap;

use formation::scenario::Scenario;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::axis::Axis;
use crate::error::{Error, Result};
use crate::path::NamePath;

/// The most points a sweep may have: far more than any machine runs, so that a
/// slip (`count: 1000000` on three axes) is an error rather than an overflow.
pub const MAX_POINTS: usize = 100_000_000;

/// A spec file as written: `Sweep(base: …, set: …, axes: […])`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Sweep", deny_unknown_fields)]
pub struct SpecFile {
    /// The base scenario file, relative to the spec file's folder.
    pub base: String,
    /// Values set on the base before the axes, by name path (in the order of
    /// their paths, so that `avoidance` comes before `avoidance.k`).
    #[serde(default)]
    pub set: BTreeMap<String, ron::Value>,
    /// The axes.
    pub axes: Vec<Axis>,
}

impl SpecFile {
    /// Reads a spec file from RON text.
    ///
    /// # Errors
    /// [`Error::Ron`] with line and column.
    pub fn from_ron(text: &str) -> Result<SpecFile> {
        ron::Options::default()
            .from_str(text)
            .map_err(|e| Error::Ron {
                line: e.span.start.line,
                column: e.span.start.col,
                message: e.code.to_string(),
            })
    }
}

/// One axis, checked: its path and values.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepAxis {
    /// The name path.
    pub path: NamePath,
    /// Its values, in order.
    pub values: Vec<Value>,
}

/// A sweep: the base scenario's serde form (with the spec's `set` applied) and
/// the axes, every path and value checked against the scenario format.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    base: Value,
    /// The axes, in the spec's order.
    pub axes: Vec<SweepAxis>,
}

/// The serde form of a scenario.
fn serde_form(scenario: &Scenario) -> Value {
    serde_json::to_value(scenario).expect("a scenario always has a serde form")
}

/// RON text of a value, for messages and table cells.
pub fn ron_text(value: &Value) -> String {
    ron::to_string(value).unwrap_or_else(|_| value.to_string())
}

/// Sets `value` at `path` in `form` and reads the scenario back.
fn with_value(form: &mut Value, path: &NamePath, value: &Value) -> Result<Scenario> {
    path.set(form, value.clone())?;
    serde_json::from_value(form.clone()).map_err(|e| Error::BadValue {
        path: path.to_string(),
        value: ron_text(value),
        message: e.to_string(),
    })
}

impl Sweep {
    /// The sweep of a spec over its base scenario.
    ///
    /// # Errors
    /// [`Error::BadPath`] for a path that is malformed or names nothing in the
    /// base; [`Error::BadValue`] for a value its field cannot take (each axis's
    /// values are tried on the base alone); [`Error::BadAxis`] for an axis
    /// without values; [`Error::TooManyPoints`].
    pub fn new(spec: &SpecFile, base: &Scenario) -> Result<Sweep> {
        let mut form = serde_form(base);
        for (path, value) in &spec.set {
            let path = NamePath::parse(path)?;
            let value = serde_json::to_value(value).map_err(|e| Error::BadValue {
                path: path.to_string(),
                value: format!("{value:?}"),
                message: e.to_string(),
            })?;
            with_value(&mut form, &path, &value)?;
        }
        let mut axes = Vec::with_capacity(spec.axes.len());
        for axis in &spec.axes {
            let path = NamePath::parse(&axis.path)?;
            let values = axis.values.expand().map_err(|message| Error::BadAxis {
                path: axis.path.clone(),
                message,
            })?;
            for value in &values {
                with_value(&mut form.clone(), &path, value)?;
            }
            axes.push(SweepAxis { path, values });
        }
        let points = axes
            .iter()
            .try_fold(1_usize, |n, a| n.checked_mul(a.values.len()))
            .unwrap_or(usize::MAX);
        if points > MAX_POINTS {
            return Err(Error::TooManyPoints {
                points,
                max: MAX_POINTS,
            });
        }
        Ok(Sweep { base: form, axes })
    }

    /// How many points the sweep has.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// Whether it has none (never, since every axis has a value).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values of point `point` (below [`Sweep::len`]), one per axis.
    pub fn values(&self, point: usize) -> Vec<&Value> {
        let mut rest = point;
        let mut values: Vec<&Value> = self
            .axes
            .iter()
            .rev()
            .map(|a| {
                let v = &a.values[rest % a.values.len()];
                rest /= a.values.len();
                v
            })
            .collect();
        values.reverse();
        values
    }

    /// The scenario of point `point`.
    ///
    /// # Errors
    /// [`Error::BadValue`] when the values of several axes do not fit together
    /// (each fits the base alone, as [`Sweep::new`] checked).
    pub fn scenario(&self, point: usize) -> Result<Scenario> {
        let mut form = self.base.clone();
        for (axis, value) in self.axes.iter().zip(self.values(point)) {
            axis.path.set(&mut form, value.clone())?;
        }
        serde_json::from_value(form).map_err(|e| Error::BadValue {
            path: self
                .axes
                .iter()
                .map(|a| a.path.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            value: format!("of point {point}"),
            message: e.to_string(),
        })
    }

    /// A fingerprint of everything the results depend on: the base scenario,
    /// the paths and every value, as a 64-bit FNV-1a hash in hex. Two folders with
    /// one fingerprint hold shards of one sweep.
    pub fn fingerprint(&self) -> String {
        let mut hash = 0xCBF2_9CE4_8422_2325_u64;
        let mut feed = |text: &str| {
            for byte in text.bytes().chain([0xFF]) {
                hash ^= u64::from(byte);
                hash = hash.wrapping_mul(0x0000_0100_0000_01B3);
            }
        };
        feed(&self.base.to_string());
        for axis in &self.axes {
            feed(axis.path.as_str());
            for value in &axis.values {
                feed(&value.to_string());
            }
        }
        format!("{hash:016x}")
    }
}

/// The 1-based line and column in the spec file `text` that `error` is about:
/// the quoted path of a bad path, value or axis.
pub fn locate(text: &str, error: &Error) -> Option<(usize, usize)> {
    let path = match error {
        Error::Ron { line, column, .. } => return Some((*line, *column)),
        Error::BadPath { path, .. }
        | Error::BadValue { path, .. }
        | Error::BadAxis { path, .. } => path,
        _ => return None,
    };
    let at = bondgraph::model::file::find_quoted(text, path, 0)?;
    Some(bondgraph::model::file::line_column(text, at + 1))
}
