//! What tests of tapes share: a guard against deadlock and a process of a
//! test's own (for the threads and the memory of native code), and the
//! message of a panic.

use std::any::Any;

/// Runs `test` on a thread of its own and fails if it has not finished within
/// a minute: a guard against deadlock (a hung test would otherwise hang the
/// whole run), far above the time any of these tests takes.
#[cfg(feature = "native")]
pub(super) fn within_a_minute(test: impl FnOnce() + Send + 'static) {
    use std::sync::mpsc::RecvTimeoutError;
    let (done, finished) = std::sync::mpsc::channel();
    let runner = std::thread::spawn(move || {
        test();
        let _ = done.send(());
    });
    match finished.recv_timeout(std::time::Duration::from_secs(60)) {
        Err(RecvTimeoutError::Timeout) => panic!("still running after a minute: deadlocked"),
        // Finished, or panicked (which dropped the sender): the thread's
        // outcome is the test's.
        Ok(()) | Err(RecvTimeoutError::Disconnected) => {
            if let Err(payload) = runner.join() {
                std::panic::resume_unwind(payload);
            }
        }
    }
}

/// Runs `check`, the body of the test at `path` (as `module_path!()` and the
/// test's name give it), in a process of its own: this test binary again,
/// running that test alone. For checks of counts kept per process, which tests
/// running alongside would disturb.
#[cfg(feature = "native")]
pub(super) fn alone(path: &str, check: impl FnOnce()) {
    const ALONE: &str = "SYMBOLIC_TEST_ALONE";
    if std::env::var_os(ALONE).is_some() {
        check();
        return;
    }
    // Test names leave out the crate.
    let (_, name) = path.split_once("::").expect("a path in the crate");
    let binary = std::env::current_exe().expect("the test binary");
    let run = std::process::Command::new(binary)
        .args([name, "--exact", "--test-threads=1"])
        .env(ALONE, "1")
        .output()
        .expect("the test binary runs");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success() && stdout.contains("1 passed"),
        "{name}, alone:\n{stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
}

/// The message a panic was raised with.
pub(super) fn panic_message(payload: &(dyn Any + Send)) -> Option<&str> {
    payload
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| payload.downcast_ref::<&str>().copied())
}
