//! Events: zero crossings of a scalar function `g(t, x)`, located on the dense output.

/// Which sign changes of `g` count as an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Direction {
    /// `g` goes from negative to zero or positive.
    Rising,
    /// `g` goes from positive to zero or negative.
    Falling,
    /// Either.
    #[default]
    Both,
}

type EventFn<'a> = dyn Fn(f64, &[f64]) -> f64 + 'a;

/// An event function `g(t, x)` with its direction and whether it stops the
/// integration.
///
/// After every accepted step `g` is evaluated at the step end; a sign change
/// (in the chosen [`Direction`]) is then located on the step's interpolant by
/// the Illinois variant of regula falsi to [`Options::event_tol`](crate::Options).
/// The accuracy of the event time is therefore that of the dense output.
/// Two sign changes within one step cancel and go unseen.
///
/// The reported time lies just *past* the root (where `g` already has its new
/// sign), so continuing from a terminal event does not detect it again.
pub struct Event<'a> {
    g: Box<EventFn<'a>>,
    direction: Direction,
    terminal: bool,
}

impl std::fmt::Debug for Event<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Event")
            .field("direction", &self.direction)
            .field("terminal", &self.terminal)
            .finish_non_exhaustive()
    }
}

impl<'a> Event<'a> {
    /// A non-terminal event on crossings of `g` in both directions.
    pub fn new(g: impl Fn(f64, &[f64]) -> f64 + 'a) -> Self {
        Self {
            g: Box::new(g),
            direction: Direction::Both,
            terminal: false,
        }
    }

    /// Only report crossings in `direction`.
    pub fn direction(mut self, direction: Direction) -> Self {
        self.direction = direction;
        self
    }

    /// Stop the integration at this event (`true`) or just record it.
    pub fn terminal(mut self, terminal: bool) -> Self {
        self.terminal = terminal;
        self
    }

    /// Whether this event stops the integration.
    pub fn is_terminal(&self) -> bool {
        self.terminal
    }

    pub(crate) fn value(&self, t: f64, x: &[f64]) -> f64 {
        (self.g)(t, x)
    }

    /// Does going from `g0` to `g1` count? A start exactly on zero does not,
    /// so an event found at a step end is not found again by the next step.
    pub(crate) fn crosses(&self, g0: f64, g1: f64) -> bool {
        let rising = g0 < 0.0 && g1 >= 0.0;
        let falling = g0 > 0.0 && g1 <= 0.0;
        match self.direction {
            Direction::Rising => rising,
            Direction::Falling => falling,
            Direction::Both => rising || falling,
        }
    }
}

/// Locate a sign change of `g` in `[ta, tb]`, given `g(ta) = ga ≠ 0` and
/// `g(tb) = gb` zero or of the other sign, by the Illinois method. Returns a
/// time within `tol` of the root on the `tb` side.
pub(crate) fn locate(
    mut g: impl FnMut(f64) -> f64,
    (mut ta, mut ga): (f64, f64),
    (mut tb, mut gb): (f64, f64),
    tol: f64,
) -> f64 {
    // Which end was replaced last: +1 for b, -1 for a.
    let mut side = 0;
    for _ in 0..200 {
        if gb == 0.0 || tb - ta <= tol {
            break;
        }
        let mut tc = tb - gb * (tb - ta) / (gb - ga);
        if !(tc > ta && tc < tb) {
            tc = 0.5 * (ta + tb);
        }
        let gc = g(tc);
        if gc == 0.0 || (gc > 0.0) != (ga > 0.0) {
            tb = tc;
            gb = gc;
            // `a` kept twice in a row: halve its weight so the secant moves it.
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        } else {
            ta = tc;
            ga = gc;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        }
    }
    tb
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn illinois_finds_a_root_to_tolerance() {
        let root = 2f64.sqrt();
        let t = locate(|t| t * t - 2.0, (0.0, -2.0), (3.0, 7.0), 1e-13);
        assert!(t >= root && t - root < 1e-13, "{t}");
    }

    #[test]
    fn direction_filters_crossings() {
        let rising = Event::new(|_, _| 0.0).direction(Direction::Rising);
        assert!(rising.crosses(-1.0, 1.0));
        assert!(!rising.crosses(1.0, -1.0));
        assert!(!rising.crosses(0.0, 1.0));
        let both = Event::new(|_, _| 0.0);
        assert!(both.crosses(1.0, 0.0) && both.crosses(-1.0, 2.0));
    }
}
