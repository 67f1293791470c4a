//! Parameter sweeps of formation scenarios: many runs of one scenario, each with
//! some of its values changed, and a table of how each run went.
//!
//! A sweep is a *base scenario* and *axes*. An axis is a name path into the
//! scenario (`friction`, `formation.gains[1].k`, `obstacles[0].center[0]`) and
//! the values it takes there: a list, a linear or logarithmic range, or random
//! samples with a seed. Every combination of one value per axis is a *point*;
//! each point is one run, and gives one row of results — its values, a status
//! (ok, came apart, solver failure, invalid) and the run's summary metrics.
//!
//! ```
//! use sweep::{SpecFile, Sweep};
//! use formation::Scenario;
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/paper/s1.ron");
//! let base = Scenario::from_ron(&std::fs::read_to_string(path).unwrap()).unwrap();
//! let spec = SpecFile::from_ron(r#"Sweep(
//!     base: "s1.ron",
//!     axes: [
//!         (path: "formation.gains[1].k", values: List([100, 200, 400])),
//!         (path: "friction", values: Log(from: 0.5, to: 20, count: 4)),
//!     ],
//! )"#)?;
//! let sweep = Sweep::new(&spec, &base)?;
//! assert_eq!(sweep.len(), 12); // 3 × 4 points, the last axis fastest
//! let scenario = sweep.scenario(5)?; // k = 200, the second friction
//! // One third of the way from 0.5 to 20 in logarithm: 0.5 · 40^(1/3).
//! assert!((scenario.friction - 0.5 * 40f64.cbrt()).abs() < 1e-12);
//! match scenario.formation {
//!     formation::scenario::FormationSpec::Pyramid { gains, .. } => assert_eq!(gains[1].k, 200.0),
//!     _ => unreachable!("S1 is a pyramid"),
//! }
//! # Ok::<(), sweep::Error>(())
//! ```
//!
//! Paths work on the scenario's serde form, so they reach every field without
//! code of their own; a path that names nothing, or a value its field cannot
//! take, is an error before anything runs ([`spec::locate`] finds it in the spec
//! file).
//!
//! A sweep runs into a folder ([`execute::run`]), on a pool of threads, one
//! row appended to `results.csv` as each point finishes; a rerun skips the
//! points already there. A shard `K/N` runs every N-th point from K
//! ([`Shard`]), so that a batch system's array job of N tasks runs the sweep,
//! and [`merge::merge`] joins the shards' folders into the one an unsharded run
//! would have written.
//!
//! # Modules
//!
//! - [`path`]: name paths over a scenario's serde form.
//! - [`axis`], [`random`]: the values of an axis; the seeded generator.
//! - [`spec`]: spec files, and the checked [`Sweep`] with its points.
//! - [`outcome`]: one point's run, status and metrics.
//! - [`table`], [`folder`]: the results table (CSV), the output folder with its
//!   manifest; `parquet` (the default feature of that name): `results.parquet`.
//! - [`shard`], [`execute`], [`merge`]: running, sharding, joining.
//! - [`grid`]: a metric over two axes, for a heat map (drawn by the `report`
//!   crate).

pub mod axis;
pub mod error;
pub mod execute;
pub mod folder;
pub mod grid;
pub mod merge;
pub mod outcome;
#[cfg(feature = "parquet")]
pub mod parquet;
pub mod path;
pub mod random;
pub mod shard;
pub mod spec;
pub mod table;

pub use error::{Error, Result};
pub use shard::Shard;
pub use spec::{SpecFile, Sweep};
pub use table::Table;
