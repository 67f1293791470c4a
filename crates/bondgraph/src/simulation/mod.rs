//! Simulating derived equations on the `solver` crate's integrators (feature
//! `solver`, on by default).
//!
//! [`Equations::simulate`](crate::equations::Equations::simulate) starts a
//! [`Simulation`] with defaults for everything but the end time; its
//! [`run`](Simulation::run) compiles the equations, integrates them and returns
//! a [`Trajectory`] whose states, sensor outputs and inputs are read by name.
//! [`ModelSystem`] is the layer beneath: compiled equations as a
//! [`solver::System`], for callers that drive an integrator themselves.

mod builder;
mod system;
mod trajectory;

pub use builder::{
    DEFAULT_OUTPUT_INTERVALS, DEFAULT_RK4_STEPS, InputLaw, MAX_TRAJECTORY_VALUES, Simulation,
};
pub use solver::{Method, Options, Stats};
pub use system::ModelSystem;
pub use trajectory::Trajectory;
