//! What tests of tapes share: a guard against deadlock (for the threads of
//! native code), and the message of a panic.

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

/// The message a panic was raised with.
pub(super) fn panic_message(payload: &(dyn Any + Send)) -> Option<&str> {
    payload
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| payload.downcast_ref::<&str>().copied())
}
