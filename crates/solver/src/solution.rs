//! Whole-interval drivers built on the [`Integrator`]: all accepted steps, or
//! values at requested times.

use crate::{Error, Integrator, Options, Stats, StepOutcome, System};

/// An event that occurred during a drive.
#[derive(Debug, Clone, PartialEq)]
pub struct EventRecord {
    /// Index of the event.
    pub index: usize,
    /// Located time.
    pub t: f64,
    /// State at `t` (from the dense output).
    pub x: Vec<f64>,
}

/// Result of [`solve`] or [`solve_at`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Solution {
    /// Output times: every accepted step for [`solve`] (starting with `t0`),
    /// the requested times reached for [`solve_at`].
    pub t: Vec<f64>,
    /// States at [`t`](Self::t).
    pub x: Vec<Vec<f64>>,
    /// Events in the order they occurred; a terminal one ends the list and the drive.
    pub events: Vec<EventRecord>,
    /// Work done.
    pub stats: Stats,
}

impl Solution {
    /// The last output time and state.
    pub fn last(&self) -> Option<(f64, &[f64])> {
        Some((*self.t.last()?, self.x.last()?))
    }
}

/// Integrate from `(t0, x0)` to `t_end`, recording every accepted step.
pub fn solve<S: System + ?Sized>(
    sys: &S,
    t0: f64,
    x0: &[f64],
    t_end: f64,
    opts: Options,
) -> Result<Solution, Error> {
    Integrator::new(sys, t0, x0, t_end, opts)?.solve()
}

/// The most decimal places of an output interval that [`output_times`] rounds
/// its times to.
pub const DECIMALS: i32 = 9;

/// The decimal places of `v` as Rust writes it in its shortest form, when it
/// is a plain decimal of at most [`DECIMALS`] places.
fn decimal_places(v: f64) -> Option<i32> {
    let text = v.to_string();
    let places = text.split_once('.').map_or(0, |(_, f)| f.len());
    let places = i32::try_from(places).ok()?;
    (!text.contains('e') && places <= DECIMALS).then_some(places)
}

/// The most output times [`output_times`] makes: ten million rows of a state,
/// beyond which a horizon or interval is a slip, not a wish.
pub const MAX_OUTPUT_TIMES: usize = 10_000_000;

/// Output times `0, every, 2·every, …` up to and including `end` (a last
/// interval shorter than a billionth of `every` is merged into the end, so that
/// rounding does not add a near-duplicate time).
///
/// Each time is `k·every`, computed afresh rather than summed, and when `every`
/// is a short decimal (at most [`DECIMALS`] places, as `0.3`) it is rounded to
/// that many places, so that the times read as written: `3·0.3` gives `0.9`,
/// not `0.8999999999999999`.
///
/// # Errors
/// [`Error::BadOption`] when `end` or `every` is not positive and finite, or
/// when there would be more than [`MAX_OUTPUT_TIMES`] of them.
pub fn output_times(end: f64, every: f64) -> Result<Vec<f64>, Error> {
    for (name, value) in [("t_end", end), ("output interval", every)] {
        if !(value > 0.0 && value.is_finite()) {
            return Err(Error::BadOption { name, value });
        }
    }
    let count = end / every;
    if count >= MAX_OUTPUT_TIMES as f64 {
        return Err(Error::BadOption {
            name: "output times (t_end / interval, at most 10⁷)",
            value: count,
        });
    }
    let snap = decimal_places(every).map(|d| 10f64.powi(d));
    let mut times: Vec<f64> = (0..)
        .map(|i| {
            let t = f64::from(i) * every;
            snap.map_or(t, |scale| (t * scale).round() / scale)
        })
        .take_while(|&t| t < end - 1e-9 * every)
        .collect();
    times.push(end);
    Ok(times)
}

/// Integrate from `(t0, x0)` and return the states at `times` (ascending,
/// `≥ t0`; the last one is the end time), interpolated from the dense output.
pub fn solve_at<S: System + ?Sized>(
    sys: &S,
    t0: f64,
    x0: &[f64],
    times: &[f64],
    opts: Options,
) -> Result<Solution, Error> {
    let t_end = times.last().copied().unwrap_or(f64::NAN);
    Integrator::new(sys, t0, x0, t_end, opts)?.solve_at(times)
}

impl<S: System + ?Sized> Integrator<'_, S> {
    /// Run to the end time (or a terminal event), recording every accepted step.
    pub fn solve(mut self) -> Result<Solution, Error> {
        let mut sol = Solution::default();
        sol.push(self.t(), self.x().to_vec());
        loop {
            let outcome = self.step()?;
            // A queued event is reported without a new step.
            if sol.t.last().is_some_and(|&t| self.t() > t) {
                sol.push(self.t(), self.x().to_vec());
            }
            if self.record(outcome, &mut sol)? {
                break;
            }
        }
        sol.stats = self.stats();
        Ok(sol)
    }

    /// Run to the end time (or a terminal event) and return the states at
    /// `times`, which must be ascending and lie in `[t, t_end]`.
    pub fn solve_at(self, times: &[f64]) -> Result<Solution, Error> {
        self.solve_at_with_progress(times, |_| {})
    }

    /// As [`Integrator::solve_at`], calling `progress` with the time reached after
    /// every accepted step (for progress bars over long runs).
    pub fn solve_at_with_progress(
        mut self,
        times: &[f64],
        mut progress: impl FnMut(f64),
    ) -> Result<Solution, Error> {
        let ordered = times.windows(2).all(|w| w[0] <= w[1]);
        let in_range = |t: f64| t >= self.t() && t <= self.t_end();
        if let Some(&bad) = times.iter().find(|&&t| !ordered || !in_range(t)) {
            return Err(Error::BadOption {
                name: "times",
                value: bad,
            });
        }
        let mut sol = Solution::default();
        let mut next = 0;
        let mut done = false;
        loop {
            while next < times.len() && times[next] <= self.t() {
                let mut x = vec![0.0; self.x().len()];
                self.interpolate(times[next], &mut x)?;
                sol.push(times[next], x);
                next += 1;
            }
            if done || next == times.len() {
                break;
            }
            let outcome = self.step()?;
            progress(self.t());
            done = self.record(outcome, &mut sol)?;
        }
        sol.stats = self.stats();
        Ok(sol)
    }

    /// Note an event in `sol`; returns whether the drive is over.
    fn record(&self, outcome: StepOutcome, sol: &mut Solution) -> Result<bool, Error> {
        match outcome {
            StepOutcome::Step => Ok(false),
            StepOutcome::StopTime => Ok(true),
            StepOutcome::Event { index, t } => {
                let mut x = vec![0.0; self.x().len()];
                self.interpolate(t, &mut x)?;
                sol.events.push(EventRecord { index, t, x });
                Ok(self.events()[index].is_terminal())
            }
        }
    }
}

impl Solution {
    fn push(&mut self, t: f64, x: Vec<f64>) {
        self.t.push(t);
        self.x.push(x);
    }
}
