//! The loops behind batches and runs. Each operation is written once, in
//! [`dispatch`], as a closure that every loop shape is instantiated with, so
//! the loops hold no dispatch of their own.

use std::ops::Range;

use super::interpreter::{Kind, Run};

/// Where the second operand of an operation comes from.
#[derive(Clone, Copy)]
enum Operand {
    /// A register.
    Work,
    /// An immediate constant.
    Imm,
    /// Nowhere: the operation is unary.
    Unused,
}

/// A loop shape, run with one operation.
trait Apply {
    fn apply(self, b: Operand, f: impl Fn(f64, f64) -> f64);
}

fn dispatch(kind: Kind, l: impl Apply) {
    use Operand::{Imm, Unused, Work};
    match kind {
        Kind::Add => l.apply(Work, |a, b| a + b),
        Kind::Sub => l.apply(Work, |a, b| a - b),
        Kind::Mul => l.apply(Work, |a, b| a * b),
        Kind::Div => l.apply(Work, |a, b| a / b),
        Kind::AddC => l.apply(Imm, |a, c| a + c),
        Kind::MulC => l.apply(Imm, |a, c| a * c),
        Kind::DivC => l.apply(Imm, |a, c| a / c),
        Kind::CDiv => l.apply(Imm, |a, c| c / a),
        Kind::Neg => l.apply(Unused, |a, _| -a),
        Kind::Square => l.apply(Unused, |a, _| a * a),
        Kind::Recip => l.apply(Unused, |a, _| 1.0 / a),
    }
}

/// `[d, a, b]` triples.
struct Triples<'a> {
    tri: &'a [[u32; 3]],
    w: &'a mut [f64],
    k: &'a [f64],
}

impl Apply for Triples<'_> {
    fn apply(self, b: Operand, f: impl Fn(f64, f64) -> f64) {
        let Triples { tri, w, k } = self;
        for &[d, x, y] in tri {
            let x = w[x as usize];
            let y = match b {
                Operand::Work => w[y as usize],
                Operand::Imm => k[y as usize],
                Operand::Unused => 0.0,
            };
            w[d as usize] = f(x, y);
        }
    }
}

/// Runs a batch of triples.
pub(super) fn batch(kind: Kind, tri: &[[u32; 3]], w: &mut [f64], k: &[f64]) {
    dispatch(kind, Triples { tri, w, k });
}

/// A run with arbitrary strides.
struct Strided<'a> {
    r: Run,
    w: &'a mut [f64],
    k: &'a [f64],
}

impl Apply for Strided<'_> {
    fn apply(self, b: Operand, f: impl Fn(f64, f64) -> f64) {
        let Strided { r, w, k } = self;
        let [mut d, mut x, mut y, sd, sx, sy] =
            [r.d, r.a, r.b, r.sd, r.sa, r.sb].map(|v| v as usize);
        for _ in 0..r.len {
            let v = match b {
                Operand::Work => w[y],
                Operand::Imm => k[y],
                Operand::Unused => 0.0,
            };
            w[d] = f(w[x], v);
            // Stepping the indices (rather than multiplying) keeps the loop cheap.
            (d, x, y) = (d + sd, x + sx, y + sy);
        }
    }
}

/// An operand of a run: the values it steps through (exactly its span).
#[derive(Clone, Copy)]
struct Src<'a> {
    values: &'a [f64],
    stride: usize,
}

impl Src<'_> {
    const UNUSED: Src<'static> = Src {
        values: &[0.0],
        stride: 0,
    };
}

/// A run over slices, split apart from the destinations: no bounds checks in the
/// loops, and plain consecutive runs vectorise.
struct Slices<'a> {
    dst: &'a mut [f64],
    sd: usize,
    a: Src<'a>,
    /// The second operand for each [`Operand`] source.
    work_b: Src<'a>,
    imm_b: Src<'a>,
}

impl Apply for Slices<'_> {
    fn apply(self, b: Operand, f: impl Fn(f64, f64) -> f64) {
        let b = match b {
            Operand::Work => self.work_b,
            Operand::Imm => self.imm_b,
            Operand::Unused => Src::UNUSED,
        };
        let (a, dst, sd) = (self.a, self.dst, self.sd);
        let (x0, y0) = (a.values[0], b.values[0]);
        if sd == 1 && a.stride <= 1 && b.stride <= 1 {
            // Kept apart from the stepped loops below so that these vectorise.
            match (a.stride, b.stride) {
                (0, 0) => dst.fill(f(x0, y0)),
                (0, _) => dst
                    .iter_mut()
                    .zip(b.values)
                    .for_each(|(d, &y)| *d = f(x0, y)),
                (_, 0) => dst
                    .iter_mut()
                    .zip(a.values)
                    .for_each(|(d, &x)| *d = f(x, y0)),
                _ => {
                    let pairs = a.values.iter().zip(b.values);
                    dst.iter_mut()
                        .zip(pairs)
                        .for_each(|(d, (&x, &y))| *d = f(x, y));
                }
            }
            return;
        }
        let dst = dst.iter_mut().step_by(sd);
        let xs = a.values.iter().step_by(a.stride.max(1));
        let ys = b.values.iter().step_by(b.stride.max(1));
        match (a.stride, b.stride) {
            (0, 0) => dst.for_each(|d| *d = f(x0, y0)),
            (0, _) => dst.zip(ys).for_each(|(d, &y)| *d = f(x0, y)),
            (_, 0) => dst.zip(xs).for_each(|(d, &x)| *d = f(x, y0)),
            _ => dst.zip(xs.zip(ys)).for_each(|(d, (&x, &y))| *d = f(x, y)),
        }
    }
}

/// The operand spanning `range` of a buffer whose first value is register `shift`.
fn operand(values: &[f64], range: Range<usize>, stride: u32, shift: usize) -> Src<'_> {
    Src {
        values: &values[range.start - shift..range.end - shift],
        stride: stride as usize,
    }
}

fn reads_b_from_work(kind: Kind) -> bool {
    matches!(kind, Kind::Add | Kind::Sub | Kind::Mul | Kind::Div)
}

fn reads_b_from_imms(kind: Kind) -> bool {
    matches!(kind, Kind::AddC | Kind::MulC | Kind::DivC | Kind::CDiv)
}

/// Runs a strided run, over slices when its destinations lie apart from what it
/// reads (the usual case: destinations are fresh registers or outputs).
pub(super) fn run(kind: Kind, r: Run, w: &mut [f64], k: &[f64]) {
    let len = r.len as usize;
    let span = |start: u32, stride: u32| {
        let start = start as usize;
        start..start + (len - 1) * stride as usize + 1
    };
    let (d, a, b) = (span(r.d, r.sd), span(r.a, r.sa), span(r.b, r.sb));
    let reads_b = reads_b_from_work(kind);
    let below = a.end <= d.start && (!reads_b || b.end <= d.start);
    let above = a.start >= d.end && (!reads_b || b.start >= d.end);
    if r.sd == 0 || !(below || above) {
        dispatch(kind, Strided { r, w, k });
        return;
    }
    // Split the work buffer between what is written and what is read.
    let (dst, src, shift) = if below {
        let (lo, hi) = w.split_at_mut(d.start);
        (&mut hi[..d.len()], &*lo, 0)
    } else {
        let (lo, hi) = w.split_at_mut(d.end);
        (&mut lo[d.start..], &*hi, d.end)
    };
    let slices = Slices {
        dst,
        sd: r.sd as usize,
        a: operand(src, a, r.sa, shift),
        work_b: if reads_b {
            operand(src, b.clone(), r.sb, shift)
        } else {
            Src::UNUSED
        },
        imm_b: if reads_b_from_imms(kind) {
            operand(k, b, r.sb, 0)
        } else {
            Src::UNUSED
        },
    };
    dispatch(kind, slices);
}
