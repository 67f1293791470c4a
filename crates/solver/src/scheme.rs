//! The contract between the [`Integrator`](crate::Integrator) and a method,
//! and the dispatch over the methods.

use std::ops::Range;
use std::sync::Mutex;

use crate::control::ErrorNorm;
use crate::{Error, Stats, System};

/// What became of a step attempt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Trial {
    /// The candidate is ready to be judged by `error`, the weighted RMS norm of
    /// its local error estimate (0 for a method without one).
    Done { error: f64 },
    /// Some stage produced NaN or infinity; a smaller step may help.
    NonFinite,
    /// The iteration matrix could not be factorised.
    Singular,
}

/// One-step method. The integrator owns the state and the step-size control;
/// a method only knows how to attempt a step and how to interpolate the last
/// accepted one.
pub(crate) trait Scheme {
    /// Prepare to step from the accepted point `(t, x)` (initially and after a
    /// restart): e.g. evaluate `f(t, x)` for first-same-as-last methods.
    fn start<S: System + ?Sized>(
        &mut self,
        sys: &S,
        stats: &mut Stats,
        t: f64,
        x: &[f64],
    ) -> Result<(), Error>;

    /// Attempt a step of size `h` from `(t, x)`: write the candidate into
    /// `x_new` and, for adaptive methods, measure its local error with `norm`.
    #[allow(clippy::too_many_arguments)] // the integrator's state, passed apart to be borrowed apart
    fn attempt<S: System + ?Sized>(
        &mut self,
        sys: &S,
        stats: &mut Stats,
        norm: &ErrorNorm,
        t: f64,
        x: &[f64],
        h: f64,
        x_new: &mut [f64],
    ) -> Result<Trial, Error>;

    /// The last attempt, to `x_new` over `h`, was accepted: set up its
    /// dense output and carry over what the next step reuses.
    fn accept(&mut self, x_new: &[f64], h: f64);

    /// Dense output at fraction `theta ∈ [0, 1]` of the last accepted step,
    /// which started from `x0`.
    fn interpolate(&self, theta: f64, x0: &[f64], out: &mut [f64]);
}

/// Elements per block of [`combine`]: its vectors stay in L1 across the stages.
pub(crate) const BLOCK: usize = 256;

/// The non-zero terms `scale · coefs[j] · ks[j]` of a linear combination of
/// stages. `coefs` may be shorter than `ks`.
pub(crate) struct Terms<'a> {
    // The methods have at most eight stages; kept on the stack.
    terms: [(f64, &'a [f64]); 8],
    len: usize,
}

impl<'a> Terms<'a> {
    pub(crate) fn new(scale: f64, coefs: &[f64], ks: &'a [Vec<f64>]) -> Self {
        let mut terms: [(f64, &[f64]); 8] = [(0.0, &[]); 8];
        let mut len = 0;
        for (c, k) in coefs.iter().zip(ks).filter(|(c, _)| **c != 0.0) {
            terms[len] = (scale * c, k);
            len += 1;
        }
        Self { terms, len }
    }

    /// These terms and `scale · coef · k` after them.
    pub(crate) fn with(mut self, coef: f64, scale: f64, k: &'a [f64]) -> Self {
        if coef != 0.0 {
            self.terms[self.len] = (scale * coef, k);
            self.len += 1;
        }
        self
    }

    /// `out = base + Σ terms` over the elements `start..start + out.len()`
    /// (no `base`: zero): one vectorisable pass per term over a block held
    /// in L1, summed in the same order as whole-vector passes would.
    pub(crate) fn block(&self, out: &mut [f64], base: Option<&[f64]>, start: usize) {
        let range = start..start + out.len();
        let mut terms = self.terms[..self.len].iter();
        match (base, terms.next()) {
            (Some(base), Some(&(a, k))) => out
                .iter_mut()
                .zip(&base[range.clone()])
                .zip(&k[range.clone()])
                .for_each(|((o, b), k)| *o = b + a * k),
            (Some(base), None) => out.copy_from_slice(&base[range.clone()]),
            (None, Some(&(a, k))) => out
                .iter_mut()
                .zip(&k[range.clone()])
                .for_each(|(o, k)| *o = 0.0 + a * k),
            (None, None) => out.fill(0.0),
        }
        for &(a, k) in terms {
            out.iter_mut()
                .zip(&k[range.clone()])
                .for_each(|(o, k)| *o += a * k);
        }
    }

    /// [`block`](Self::block) over `out` (the elements `start..`), one block
    /// at a time.
    pub(crate) fn blocks(&self, out: &mut [f64], base: Option<&[f64]>, start: usize) {
        for (b, o) in out.chunks_mut(BLOCK).enumerate() {
            self.block(o, base, start + b * BLOCK);
        }
    }
}

/// `out = base + scale · Σ_j coefs[j] · ks[j]` (no `base`: zero): the one
/// vector operation every stage needs. `coefs` may be shorter than `ks`.
pub(crate) fn combine(
    out: &mut [f64],
    base: Option<&[f64]>,
    scale: f64,
    coefs: &[f64],
    ks: &[Vec<f64>],
) {
    Terms::new(scale, coefs, ks).blocks(out, base, 0);
}

/// States from which the explicit methods split their vector work through
/// [`System::in_halves`]: below this, handing half over costs more than it
/// saves.
const HALVES_MIN: usize = 1 << 15;

/// Runs `work` on the two halves of `0..n`, each with its part of `parts`,
/// through [`System::in_halves`] when `n` is large, and returns the two
/// results. The halves meet at a block boundary, so that a blocked pass gives
/// the bits of one over the whole range.
pub(crate) fn in_halves<S, P, T>(
    sys: &S,
    n: usize,
    parts: [P; 2],
    work: impl Fn(Range<usize>, P) -> T + Sync,
) -> [T; 2]
where
    S: System + ?Sized,
    P: Send,
    T: Send,
{
    let mid = split_point(n);
    let ranges = [0..mid, mid..n];
    let slots = parts.map(|p| Mutex::new((Some(p), None)));
    let run = |h: usize| {
        if let Ok(mut slot) = slots[h].lock()
            && let Some(part) = slot.0.take()
        {
            slot.1 = Some(work(ranges[h].clone(), part));
        }
    };
    if n >= HALVES_MIN {
        sys.in_halves(&run);
    }
    // Whatever `in_halves` left undone (all of it for small `n`).
    run(0);
    run(1);
    slots.map(|slot| {
        let (_, result) = slot.into_inner().unwrap_or_else(|e| e.into_inner());
        result.expect("a half whose work panicked has re-raised the panic")
    })
}

/// Where the second half of `0..n` starts: a multiple of [`BLOCK`].
fn split_point(n: usize) -> usize {
    (n / 2).next_multiple_of(BLOCK).min(n)
}

/// [`combine`] with the work split in halves through [`System::in_halves`].
pub(crate) fn combine_in_halves<S: System + ?Sized>(
    sys: &S,
    out: &mut [f64],
    base: Option<&[f64]>,
    scale: f64,
    coefs: &[f64],
    ks: &[Vec<f64>],
) {
    let terms = Terms::new(scale, coefs, ks);
    let n = out.len();
    let (first, second) = out.split_at_mut(split_point(n));
    in_halves(sys, n, [first, second], |range, out| {
        terms.blocks(out, base, range.start);
    });
}

/// The first stage of an explicit method: f(t, x) into `k0`, which must be finite.
pub(crate) fn first_stage<S: System + ?Sized>(
    sys: &S,
    stats: &mut Stats,
    t: f64,
    x: &[f64],
    k0: &mut [f64],
) -> Result<(), Error> {
    crate::system::eval_rhs(sys, stats, t, x, k0);
    if crate::system::all_finite(k0) {
        Ok(())
    } else {
        Err(Error::NonFinite { t })
    }
}
