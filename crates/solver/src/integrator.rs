//! The step-level API: an [`Integrator`] advances one accepted step per call
//! to [`step`](Integrator::step), handles events and offers dense output.

use std::collections::VecDeque;

use crate::any_scheme::AnyScheme;
use crate::control::{Controller, ErrorNorm, initial_step};
use crate::event::{Event, locate};
use crate::scheme::{Scheme, Trial};
use crate::system::{Mass, all_finite};
use crate::{Error, Method, Options, Stats, System};

/// Why [`Integrator::step`] returned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOutcome {
    /// One step was accepted; the integrator is at [`Integrator::t`].
    Step,
    /// Event `index` (in the order events were added) occurred at `t`. For a
    /// terminal event the integrator has been moved back to `t`; otherwise it
    /// stays at the end of the step and `t` lies within
    /// [`last_step`](Integrator::last_step).
    Event {
        /// Index of the event.
        index: usize,
        /// Located time of the event.
        t: f64,
    },
    /// The end time has been reached (returned again on further calls).
    StopTime,
}

/// The step size given in the options, or 0 to have it chosen automatically.
fn preset_step(opts: &Options) -> f64 {
    opts.fixed_step.or(opts.initial_step).unwrap_or(0.0)
}

/// Consecutive singular iteration matrices tolerated, each halving the step.
const MAX_SINGULAR: usize = 5;

/// Integrates a [`System`] from `t0` towards `t_end`, one step at a time.
///
/// ```
/// use solver::{Event, Integrator, Method, Options, StepOutcome, System};
///
/// struct Fall;
/// impl System for Fall {
///     fn dim(&self) -> usize { 2 }
///     fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
///         dx[0] = x[1];
///         dx[1] = -9.81;
///     }
/// }
///
/// let mut integ = Integrator::new(&Fall, 0.0, &[10.0, 0.0], 5.0, Options::new(Method::Dopri5))?;
/// integ.add_event(Event::new(|_t, x| x[0]).terminal(true));
/// loop {
///     match integ.step()? {
///         StepOutcome::Step => {}
///         StepOutcome::Event { t, .. } => {
///             assert!((t - (2.0 * 10.0 / 9.81_f64).sqrt()).abs() < 1e-9);
///             break;
///         }
///         StepOutcome::StopTime => unreachable!("the ball lands first"),
///     }
/// }
/// # Ok::<(), solver::Error>(())
/// ```
///
/// After a terminal event, calling [`step`](Self::step) again continues from
/// the event; [`restart`](Self::restart) continues from a changed state
/// instead (a bounce, a switch).
#[derive(Debug)]
pub struct Integrator<'a, S: System + ?Sized> {
    sys: &'a S,
    opts: Options,
    norm: ErrorNorm,
    scheme: AnyScheme,
    controller: Controller,
    events: Vec<Event<'a>>,
    /// `g` of each event at the current point.
    g_now: Vec<f64>,
    pending: VecDeque<(usize, f64)>,
    t: f64,
    x: Vec<f64>,
    t_end: f64,
    /// Start and size of the last accepted step (size 0: none since the start),
    /// and the state it started from.
    step_start: f64,
    step_size: f64,
    x_start: Vec<f64>,
    /// Next step size to try (0: not yet chosen).
    h: f64,
    x_new: Vec<f64>,
    scratch: Vec<f64>,
    needs_start: bool,
    attempts: usize,
    /// Fixed steps are laid on a grid, `t = origin + k·h`, so that rounding
    /// does not pile up over many steps (and add a sliver of a last step).
    grid_origin: f64,
    grid_steps: u64,
    stats: Stats,
}

impl<'a, S: System + ?Sized> Integrator<'a, S> {
    /// Set up an integration of `sys` from `(t0, x0)` to `t_end > t0`.
    ///
    /// Fails on invalid options, a wrong `x0` length, a non-finite `x0`, or a
    /// mass matrix with an explicit method.
    pub fn new(sys: &'a S, t0: f64, x0: &[f64], t_end: f64, opts: Options) -> Result<Self, Error> {
        let n = sys.dim();
        let atol = opts.validate(n)?;
        if x0.len() != n {
            return Err(Error::DimensionMismatch {
                what: "x0",
                expected: n,
                found: x0.len(),
            });
        }
        if !t0.is_finite() {
            return Err(Error::BadOption {
                name: "t0",
                value: t0,
            });
        }
        if !(t_end.is_finite() && t_end > t0) {
            return Err(Error::BadOption {
                name: "t_end",
                value: t_end,
            });
        }
        if !all_finite(x0) {
            return Err(Error::NonFinite { t: t0 });
        }
        if sys.mass() != Mass::Identity && opts.method != Method::Rodas4 {
            return Err(Error::MassMatrixUnsupported {
                method: opts.method,
            });
        }
        let scheme = AnyScheme::new(opts.method, sys)?;
        let (order, law) = scheme.control();
        Ok(Self {
            sys,
            norm: ErrorNorm::new(opts.rtol, atol),
            h: preset_step(&opts),
            opts,
            scheme,
            controller: Controller::new(order, law),
            events: Vec::new(),
            g_now: Vec::new(),
            pending: VecDeque::new(),
            t: t0,
            x: x0.to_vec(),
            t_end,
            step_start: t0,
            step_size: 0.0,
            x_start: x0.to_vec(),
            x_new: vec![0.0; n],
            scratch: vec![0.0; n],
            needs_start: true,
            attempts: 0,
            grid_origin: t0,
            grid_steps: 0,
            stats: Stats::default(),
        })
    }

    /// Watch for `event`; returns its index as reported in [`StepOutcome::Event`].
    pub fn add_event(&mut self, event: Event<'a>) -> usize {
        self.g_now.push(event.value(self.t, &self.x));
        self.events.push(event);
        self.events.len() - 1
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Current state.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// End time.
    pub fn t_end(&self) -> f64 {
        self.t_end
    }

    /// Work done so far.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// The events being watched.
    pub fn events(&self) -> &[Event<'a>] {
        &self.events
    }

    /// The interval `[start, end]` on which [`interpolate`](Self::interpolate)
    /// is valid: the last accepted step, cut short at a terminal event.
    pub fn last_step(&self) -> (f64, f64) {
        (self.step_start, self.t)
    }

    /// Dense output: the state at `t` within [`last_step`](Self::last_step),
    /// written into `out`.
    pub fn interpolate(&self, t: f64, out: &mut [f64]) -> Result<(), Error> {
        if out.len() != self.x.len() {
            return Err(Error::DimensionMismatch {
                what: "output",
                expected: self.x.len(),
                found: out.len(),
            });
        }
        let (start, end) = self.last_step();
        // Requested times computed by the caller may miss the ends by rounding.
        let slack = 4.0 * f64::EPSILON * start.abs().max(end.abs());
        if !(t >= start - slack && t <= end + slack) {
            return Err(Error::OutsideStep { t, start, end });
        }
        if self.step_size > 0.0 {
            let theta = ((t - start) / self.step_size).clamp(0.0, 1.0);
            self.scheme.interpolate(theta, &self.x_start, out);
        } else {
            out.copy_from_slice(&self.x);
        }
        Ok(())
    }

    /// Continue from a new state `x` at time `t` (e.g. after a bounce): the
    /// step history, step size, dense output and pending events are discarded
    /// and the events are re-armed at the new point.
    ///
    /// Restarting from a terminal event's state leaves that event's `g` just
    /// past zero; give the event a [`Direction`](crate::Direction) so that the
    /// way back (a ball leaving the floor) is not reported as a new crossing.
    pub fn restart(&mut self, t: f64, x: &[f64]) -> Result<(), Error> {
        if x.len() != self.x.len() {
            return Err(Error::DimensionMismatch {
                what: "x",
                expected: self.x.len(),
                found: x.len(),
            });
        }
        if !t.is_finite() {
            return Err(Error::BadOption {
                name: "t",
                value: t,
            });
        }
        if !all_finite(x) {
            return Err(Error::NonFinite { t });
        }
        self.t = t;
        self.x.copy_from_slice(x);
        self.step_start = t;
        self.step_size = 0.0;
        self.pending.clear();
        // The old step size knows nothing of the new state (a bounce reverses
        // the motion): choose afresh.
        self.h = preset_step(&self.opts);
        self.controller.reset();
        self.needs_start = true;
        self.grid_origin = t;
        self.grid_steps = 0;
        self.rearm_events();
        Ok(())
    }

    fn rearm_events(&mut self) {
        for (g, ev) in self.g_now.iter_mut().zip(&self.events) {
            *g = ev.value(self.t, &self.x);
        }
    }

    /// Advance by one accepted step (or report a pending event).
    pub fn step(&mut self) -> Result<StepOutcome, Error> {
        if let Some((index, t)) = self.pending.pop_front() {
            return Ok(StepOutcome::Event { index, t });
        }
        if self.t >= self.t_end {
            return Ok(StepOutcome::StopTime);
        }
        if self.needs_start {
            self.scheme
                .start(self.sys, &mut self.stats, self.t, &self.x)?;
            self.needs_start = false;
        }
        if self.h <= 0.0 {
            self.h = self.first_step();
        }
        let (h, reaches_end) = self.advance()?;
        self.scheme.accept(&self.x_new, h);
        self.step_start = self.t;
        self.step_size = h;
        // Land exactly on the end time, whatever the rounding of t + h.
        self.t = match (reaches_end, self.opts.fixed_step) {
            (true, _) => self.t_end,
            (false, Some(step)) if h >= step => {
                self.grid_steps += 1;
                self.grid_origin + self.grid_steps as f64 * step
            }
            // A shortened step (to `max_step`) starts a new grid.
            (false, _) => {
                self.grid_origin = self.t + h;
                self.grid_steps = 0;
                self.grid_origin
            }
        };
        // x_start ← x ← x_new, without copying.
        std::mem::swap(&mut self.x_start, &mut self.x);
        std::mem::swap(&mut self.x, &mut self.x_new);
        self.stats.steps += 1;
        self.find_events()?;
        Ok(match self.pending.pop_front() {
            Some((index, t)) => StepOutcome::Event { index, t },
            None if self.t >= self.t_end => StepOutcome::StopTime,
            None => StepOutcome::Step,
        })
    }

    fn first_step(&mut self) -> f64 {
        let span = self.t_end - self.t;
        let h = if self.sys.mass() == Mass::Identity {
            let (order, _) = self.scheme.control();
            initial_step(
                self.sys,
                &mut self.stats,
                &self.norm,
                self.t,
                &self.x,
                order,
                self.opts.max_step.min(span),
            )
        } else {
            // f is not x' for a DAE, so the heuristic does not apply; this is
            // the default of Hairer's RODAS.
            1e-6
        };
        h.min(span)
    }

    /// Attempt steps until one is accepted; leaves the new state in `x_new`
    /// and returns the step size taken and whether it ends at `t_end`.
    fn advance(&mut self) -> Result<(f64, bool), Error> {
        let fixed = self.opts.fixed_step.is_some();
        let mut singular = 0;
        let mut non_finite = false;
        loop {
            if self.attempts >= self.opts.max_steps {
                return Err(Error::TooManySteps {
                    t: self.t,
                    max: self.opts.max_steps,
                });
            }
            self.attempts += 1;
            let remaining = self.t_end - self.t;
            let mut h = self.h.min(self.opts.max_step);
            // Stretch to the end rather than leave a sliver of a last step; on
            // the fixed grid, by counting steps rather than comparing times.
            let reaches_end = match self.opts.fixed_step {
                Some(step) => {
                    let left = (self.t_end - self.grid_origin) / step - self.grid_steps as f64;
                    left <= 1.0 + 1e-9
                }
                None => h * 1.01 >= remaining,
            };
            if reaches_end {
                h = remaining;
            }
            if h <= 10.0 * f64::EPSILON * self.t.abs().max(1e-290) {
                return Err(if non_finite {
                    Error::NonFinite { t: self.t }
                } else {
                    Error::StepSizeUnderflow { t: self.t, h }
                });
            }
            let trial = self.scheme.attempt(
                self.sys,
                &mut self.stats,
                &self.norm,
                self.t,
                &self.x,
                h,
                &mut self.x_new,
            )?;
            match (trial, fixed) {
                (Trial::Done { .. }, true) => return Ok((h, reaches_end)),
                (Trial::Done { error }, false) => {
                    let (accepted, h_next) = self.controller.judge(h, error);
                    self.h = h_next;
                    if accepted {
                        return Ok((h, reaches_end));
                    }
                }
                (Trial::NonFinite, true) => return Err(Error::NonFinite { t: self.t }),
                (Trial::Singular, true) => return Err(Error::SingularMatrix { t: self.t }),
                (Trial::NonFinite, false) => {
                    non_finite = true;
                    self.h = 0.25 * h;
                }
                (Trial::Singular, false) => {
                    singular += 1;
                    if singular > MAX_SINGULAR {
                        return Err(Error::SingularMatrix { t: self.t });
                    }
                    self.h = 0.5 * h;
                }
            }
            self.stats.rejected += 1;
        }
    }

    /// Look for sign changes of the event functions over the step just
    /// accepted, queue them in time order, and cut the step at the first
    /// terminal one.
    fn find_events(&mut self) -> Result<(), Error> {
        if self.events.is_empty() {
            return Ok(());
        }
        let (t0, t1) = (self.step_start, self.t);
        let mut hits = Vec::new();
        for (i, ev) in self.events.iter().enumerate() {
            let g1 = ev.value(t1, &self.x);
            if ev.crosses(self.g_now[i], g1) {
                let tol = self.opts.event_tol.max(4.0 * f64::EPSILON * t1.abs());
                let (scheme, buf, h) = (&self.scheme, &mut self.scratch, self.step_size);
                let x0 = &self.x_start;
                let g = |t: f64| {
                    scheme.interpolate(((t - t0) / h).clamp(0.0, 1.0), x0, buf);
                    ev.value(t, buf)
                };
                hits.push((i, locate(g, (t0, self.g_now[i]), (t1, g1), tol)));
            }
            self.g_now[i] = g1;
        }
        hits.sort_by(|a, b| a.1.total_cmp(&b.1));
        if let Some(k) = hits.iter().position(|&(i, _)| self.events[i].is_terminal()) {
            hits.truncate(k + 1);
            let t_cut = hits[k].1;
            let mut x_cut = vec![0.0; self.x.len()];
            self.interpolate(t_cut, &mut x_cut)?;
            self.t = t_cut;
            self.x = x_cut;
            self.needs_start = true;
            self.rearm_events();
        }
        self.pending.extend(hits);
        Ok(())
    }
}
