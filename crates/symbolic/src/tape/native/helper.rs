//! A second thread for large looped tapes, and for the vector work of whoever
//! evaluates them.
//!
//! The thread lives as long as the tape and runs one closure at a time, handed
//! over by [`Helper::pair`] while the calling thread runs another: an
//! evaluation then costs a handshake per level rather than a thread start. It
//! spins briefly for the next closure, then sleeps until woken.
//!
//! An evaluation gives the helper the first part of every large loop of each
//! level, while the calling thread runs the rest and the level's other code.
//! Each thread keeps the same rows from one evaluation to the next, so that the
//! values it writes stay in its own core's cache (handing rows out in small
//! blocks to whichever thread is free was a fifth slower). How many rows the
//! helper takes is tuned per level as the tape runs: a little less after an
//! evaluation in which the calling thread had to wait for it, a little more
//! otherwise.
//!
//! A panic on either thread (a panicking external function, raised again once
//! its job has returned) ends that thread's part of the evaluation and marks
//! it abandoned, so that the other thread stops waiting for its levels; the
//! panic then reaches the caller through [`Helper::pair`], and the helper
//! waits for the next closure as usual.

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::atomic::{AtomicBool, AtomicPtr, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;

use super::abi::{ExtContext, JobFn};
use super::loops::{Job, Plan, run_job};

/// Rows from which a loop is shared between the two threads (smaller in unit
/// tests, so that small tapes take this path).
const SPLIT_ROWS: usize = if cfg!(test) { 64 } else { 1024 };

/// Shared rows in all from which a tape gets a helper thread.
const PARALLEL_ROWS: usize = if cfg!(test) { 1000 } else { 50_000 };

/// The helper's share of a loop is `split / SPLIT_ONE` of its rows, moved by
/// `SPLIT_STEP` after each evaluation.
const SPLIT_ONE: usize = 1 << 12;
const SPLIT_STEP: usize = 4;

/// Spins before a waiting thread yields, and before the idle helper sleeps.
const SPINS: u32 = 1 << 14;

/// Whether the helper takes part of job `job`.
fn is_shared(job: &Job) -> bool {
    matches!(job, Job::Family { .. }) && job.rows() >= SPLIT_ROWS
}

/// The count of levels a thread has finished once it has abandoned the
/// evaluation: more than any level the other thread waits for.
const ABANDONED: usize = usize::MAX;

/// A closure handed to the helper.
type Part<'a> = &'a (dyn Fn() + Sync);

/// State shared by the two threads.
struct Shared {
    /// Closures handed over; `usize::MAX` asks the helper to stop.
    started: AtomicUsize,
    /// Closures the helper has finished.
    finished: AtomicUsize,
    /// The closure to run, as a pointer to a [`Part`].
    part: AtomicPtr<()>,
    /// Held by the thread handing closures over.
    busy: AtomicBool,
    /// A panic of the helper's closure, to be raised on the calling thread.
    panic: Mutex<Option<Box<dyn Any + Send>>>,
}

/// The helper thread of one tape.
pub(super) struct Helper {
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
    /// The helper's share of each level's shared loops, in `1 / SPLIT_ONE`;
    /// changed by the calling thread only while the helper is past that level.
    split: Vec<AtomicUsize>,
}

/// The buffers of one evaluation, for both threads.
#[derive(Clone, Copy)]
struct Buffers {
    work: *mut f64,
    outputs: *mut f64,
}

// SAFETY: the two threads touch disjoint places of the buffers within a level,
// and the level handshakes order what one writes before the other reads.
unsafe impl Sync for Buffers {}

/// Waits until `counter` reaches `value`; returns whether it had to.
fn wait_for(counter: &AtomicUsize, value: usize) -> bool {
    if counter.load(Ordering::Acquire) >= value {
        return false;
    }
    let mut spins = 0;
    while counter.load(Ordering::Acquire) < value {
        if spins < SPINS {
            spins += 1;
            std::hint::spin_loop();
        } else {
            std::thread::yield_now();
        }
    }
    true
}

/// Waits until the other thread has finished `levels` levels (`done` is its
/// count); `Some(whether it had to)`, or `None` when it has abandoned the
/// evaluation.
fn wait_levels(done: &AtomicUsize, levels: usize) -> Option<bool> {
    let waited = wait_for(done, levels);
    (done.load(Ordering::Acquire) != ABANDONED).then_some(waited)
}

/// Runs one thread's part of an evaluation (`done` counting its levels); if
/// it panics, marks it abandoned so that the other thread stops waiting for
/// it, and lets the panic go on.
fn or_abandon(done: &AtomicUsize, part: impl FnOnce()) {
    if let Err(payload) = catch_unwind(AssertUnwindSafe(part)) {
        done.store(ABANDONED, Ordering::Release);
        resume_unwind(payload);
    }
}

/// The helper's loop: wait for a closure, run it, report.
fn serve(shared: &Shared) {
    let mut seen = 0;
    loop {
        let mut spins = 0;
        let now = loop {
            let now = shared.started.load(Ordering::Acquire);
            if now != seen {
                break now;
            }
            if spins < SPINS {
                spins += 1;
                std::hint::spin_loop();
            } else {
                std::thread::park();
            }
        };
        if now == usize::MAX {
            return;
        }
        seen = now;
        // SAFETY: the calling thread published the closure before bumping
        // `started`, and keeps it (and all it refers to) alive until this
        // thread reports it finished.
        let part: Part = unsafe { *shared.part.load(Ordering::Acquire).cast::<Part>() };
        if let Err(payload) = catch_unwind(AssertUnwindSafe(part)) {
            // Never poisoned (nothing panics while holding it), and the
            // payload must not be lost: the calling thread raises it.
            *shared.panic.lock().unwrap_or_else(PoisonError::into_inner) = Some(payload);
        }
        shared.finished.store(seen, Ordering::Release);
    }
}

impl Helper {
    /// A helper for `plan`, when this machine has a second processor and the
    /// plan enough rows to share.
    pub(super) fn for_plan(plan: &Plan) -> Option<Helper> {
        let rows: usize = plan
            .jobs
            .iter()
            .filter(|j| is_shared(j))
            .map(Job::rows)
            .sum();
        let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
        if rows < PARALLEL_ROWS || cpus < 2 {
            return None;
        }
        let shared = Arc::new(Shared {
            started: AtomicUsize::new(0),
            finished: AtomicUsize::new(0),
            part: AtomicPtr::new(std::ptr::null_mut()),
            busy: AtomicBool::new(false),
            panic: Mutex::new(None),
        });
        let theirs = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name("bondkit-tape".into())
            .spawn(move || serve(&theirs))
            .ok()?;
        Some(Helper {
            shared,
            thread: Some(thread),
            split: plan
                .level_ends
                .iter()
                .map(|_| AtomicUsize::new(SPLIT_ONE / 2))
                .collect(),
        })
    }

    /// Runs `theirs` on the helper while `ours` runs on this thread, and
    /// returns when both are done (re-raising a panic of either); `false`
    /// (nothing run) when another thread is using the helper.
    pub(super) fn pair(&self, theirs: &(dyn Fn() + Sync), ours: impl FnOnce()) -> bool {
        let s = &*self.shared;
        if s.busy
            .compare_exchange(false, true, Ordering::Acquire, Ordering::Relaxed)
            .is_err()
        {
            return false;
        }
        let part: Part = theirs;
        s.part
            .store((&raw const part).cast_mut().cast(), Ordering::Release);
        let ticket = s.started.fetch_add(1, Ordering::AcqRel) + 1;
        if let Some(t) = &self.thread {
            t.thread().unpark();
        }
        // Whatever `ours` does, the helper must be waited for: its closure
        // borrows from this frame.
        let ours = catch_unwind(AssertUnwindSafe(ours));
        wait_for(&s.finished, ticket);
        let theirs = s
            .panic
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take();
        s.busy.store(false, Ordering::Release);
        if let Err(payload) = ours {
            resume_unwind(payload);
        }
        if let Some(payload) = theirs {
            resume_unwind(payload);
        }
        true
    }

    /// The rows of job `job` (of level `level`) the helper runs; the calling
    /// thread runs the rest.
    fn helper_rows(&self, level: usize, job: &Job) -> usize {
        job.rows() * self.split[level].load(Ordering::Relaxed) / SPLIT_ONE
    }

    /// After `level` of an evaluation (and before the helper can read the
    /// share again): give the helper less of it if the calling thread had to
    /// wait for it, more otherwise.
    fn tune(&self, level: usize, waited: bool) {
        let split = &self.split[level];
        let now = split.load(Ordering::Relaxed);
        let next = if waited {
            now - SPLIT_STEP
        } else {
            now + SPLIT_STEP
        };
        split.store(
            next.clamp(SPLIT_STEP, SPLIT_ONE - SPLIT_STEP),
            Ordering::Relaxed,
        );
    }

    /// Runs the plan on `work` and `outputs` with the helper; `false` (nothing
    /// run) when another thread is using it.
    pub(super) fn run(
        &self,
        plan: &Plan,
        jobs: &[JobFn],
        work: &mut [f64],
        outputs: &mut [f64],
        ctx: &ExtContext,
    ) -> bool {
        let buffers = Buffers {
            work: work.as_mut_ptr(),
            outputs: outputs.as_mut_ptr(),
        };
        // Levels each thread has finished, or `ABANDONED`.
        let main_done = AtomicUsize::new(0);
        let helper_done = AtomicUsize::new(0);
        let theirs = || {
            or_abandon(&helper_done, || {
                let b = buffers;
                let mut start = 0;
                for (level, &end) in plan.level_ends.iter().enumerate() {
                    if wait_levels(&main_done, level).is_none() {
                        return;
                    }
                    for j in (start..end).filter(|&j| is_shared(&plan.jobs[j])) {
                        let rows = 0..self.helper_rows(level, &plan.jobs[j]);
                        // SAFETY: the first part of this loop's rows, which
                        // the other thread leaves alone; earlier levels are
                        // complete on both threads.
                        unsafe { run_job(plan, jobs, j, rows, b.work, b.outputs, ctx) };
                    }
                    helper_done.store(level + 1, Ordering::Release);
                    start = end;
                }
            });
        };
        let ours = || {
            or_abandon(&main_done, || {
                let b = buffers;
                let mut start = 0;
                for (level, &end) in plan.level_ends.iter().enumerate() {
                    if level > 0 {
                        // An abandoning helper panicked: `pair` raises it.
                        let Some(waited) = wait_levels(&helper_done, level) else {
                            return;
                        };
                        self.tune(level - 1, waited);
                    }
                    for j in start..end {
                        let job = &plan.jobs[j];
                        let from = if is_shared(job) {
                            self.helper_rows(level, job)
                        } else {
                            0
                        };
                        // SAFETY: the rows of this level the helper does not
                        // run; earlier levels are complete on both threads.
                        unsafe { run_job(plan, jobs, j, from..job.rows(), b.work, b.outputs, ctx) };
                    }
                    main_done.store(level + 1, Ordering::Release);
                    start = end;
                }
                let levels = plan.level_ends.len();
                if let Some(waited) = wait_levels(&helper_done, levels)
                    && levels > 0
                {
                    self.tune(levels - 1, waited);
                }
            });
        };
        self.pair(&theirs, ours)
    }
}

impl Drop for Helper {
    fn drop(&mut self) {
        self.shared.started.store(usize::MAX, Ordering::Release);
        if let Some(t) = self.thread.take() {
            t.thread().unpark();
            let _ = t.join();
        }
    }
}
