//! A second thread for looped tapes: it runs the first part of every large loop
//! of a level while the calling thread runs the rest and the level's other
//! code.
//!
//! Each thread keeps the same rows from one evaluation to the next, so that the
//! values it writes stay in its own core's cache (handing rows out in small
//! blocks to whichever thread is free was a fifth slower). How many rows the
//! helper takes is tuned per level as the tape runs: a little less after an
//! evaluation in which the calling thread had to wait for it, a little more
//! otherwise. The thread lives as long as the tape, so that an evaluation costs
//! two handshakes per level rather than a thread start: it spins briefly for
//! the next evaluation, then sleeps until woken.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicPtr, AtomicUsize, Ordering};
use std::thread::JoinHandle;

use super::ChunkFn;
use super::ExtContext;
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
    matches!(
        job,
        Job::Family {
            external: false,
            ..
        }
    ) && job.rows() >= SPLIT_ROWS
}

/// One evaluation, as the helper sees it.
struct Task {
    plan: *const Plan,
    chunks: *const ChunkFn,
    n_chunks: usize,
    work: *mut f64,
    outputs: *mut f64,
}

/// State shared by the two threads.
struct Shared {
    /// Evaluations started; `usize::MAX` asks the helper to stop.
    started: AtomicUsize,
    task: AtomicPtr<Task>,
    /// Levels each thread has finished in the current evaluation.
    main_done: AtomicUsize,
    helper_done: AtomicUsize,
    /// Held by the thread evaluating with the helper.
    busy: AtomicBool,
    /// The helper's share of each level's shared loops, in `1 / SPLIT_ONE`;
    /// changed by the calling thread only between evaluations.
    split: Vec<AtomicUsize>,
}

impl Shared {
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
}

/// The helper thread of one tape.
pub(super) struct Helper {
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
}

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

/// The helper's loop: wait for an evaluation, run its share level by level.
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
        // SAFETY: the evaluating thread published the task before bumping
        // `started`, and keeps it (and what it points to) alive until this
        // thread reports its last level.
        let task = unsafe { &*shared.task.load(Ordering::Acquire) };
        let (plan, chunks) = unsafe {
            (
                &*task.plan,
                std::slice::from_raw_parts(task.chunks, task.n_chunks),
            )
        };
        // The helper calls no external function; its context is never read.
        let mut ctx = ExtContext {
            funcs: &[],
            panic: None,
        };
        let mut start = 0;
        for (level, &end) in plan.level_ends.iter().enumerate() {
            wait_for(&shared.main_done, level);
            for j in start..end {
                let job = &plan.jobs[j];
                if is_shared(job) {
                    let rows = 0..shared.helper_rows(level, job);
                    // SAFETY: the first part of this loop's rows, which the
                    // other thread leaves alone; earlier levels are complete.
                    unsafe { run_job(plan, chunks, j, rows, task.work, task.outputs, &mut ctx) };
                }
            }
            shared.helper_done.store(level + 1, Ordering::Release);
            start = end;
        }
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
            task: AtomicPtr::new(std::ptr::null_mut()),
            main_done: AtomicUsize::new(0),
            helper_done: AtomicUsize::new(0),
            busy: AtomicBool::new(false),
            split: plan
                .level_ends
                .iter()
                .map(|_| AtomicUsize::new(SPLIT_ONE / 2))
                .collect(),
        });
        let theirs = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name("bondkit-tape".into())
            .spawn(move || serve(&theirs))
            .ok()?;
        Some(Helper {
            shared,
            thread: Some(thread),
        })
    }

    /// Runs the plan on `work` and `outputs` with the helper; `false` (nothing
    /// run) when another thread is using it.
    pub(super) fn run(
        &self,
        plan: &Plan,
        chunks: &[ChunkFn],
        work: &mut [f64],
        outputs: &mut [f64],
        ctx: &mut ExtContext,
    ) -> bool {
        let s = &*self.shared;
        if s.busy
            .compare_exchange(false, true, Ordering::Acquire, Ordering::Relaxed)
            .is_err()
        {
            return false;
        }
        let mut task = Task {
            plan,
            chunks: chunks.as_ptr(),
            n_chunks: chunks.len(),
            work: work.as_mut_ptr(),
            outputs: outputs.as_mut_ptr(),
        };
        s.main_done.store(0, Ordering::Relaxed);
        s.helper_done.store(0, Ordering::Relaxed);
        s.task.store(&mut task, Ordering::Release);
        s.started.fetch_add(1, Ordering::AcqRel);
        if let Some(t) = &self.thread {
            t.thread().unpark();
        }
        let mut start = 0;
        for (level, &end) in plan.level_ends.iter().enumerate() {
            if level > 0 {
                s.tune(level - 1, wait_for(&s.helper_done, level));
            }
            for j in start..end {
                let job = &plan.jobs[j];
                let from = if is_shared(job) {
                    s.helper_rows(level, job)
                } else {
                    0
                };
                // SAFETY: the rows of this level the helper does not run;
                // earlier levels are complete on both threads.
                unsafe {
                    run_job(
                        plan,
                        chunks,
                        j,
                        from..job.rows(),
                        task.work,
                        task.outputs,
                        ctx,
                    );
                }
            }
            s.main_done.store(level + 1, Ordering::Release);
            start = end;
        }
        // The helper is done with `task` and the buffers after this.
        let levels = plan.level_ends.len();
        let waited = wait_for(&s.helper_done, levels);
        if levels > 0 {
            s.tune(levels - 1, waited);
        }
        s.busy.store(false, Ordering::Release);
        true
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
