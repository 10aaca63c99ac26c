//! Long calls off the GIL, stoppable by Ctrl-C within a second.

use pyo3::prelude::*;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

/// How often (s) a waiting call looks for a pending Ctrl-C: well under the one-second promise.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Runs `work` on a fresh thread with the GIL released, polling for Ctrl-C every
/// [`SIGNAL_POLL`]. On a signal the cancel flag is raised (the work stops at its next check)
/// and `KeyboardInterrupt` is returned at once.
pub(crate) fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce(Arc<AtomicBool>) -> T + Send + 'static,
) -> PyResult<T> {
    let cancel = Arc::new(AtomicBool::new(false));
    let (tx, rx) = mpsc::channel();
    let flag = Arc::clone(&cancel);
    std::thread::spawn(move || {
        // The receiver may be gone after an interrupt: nothing to report then.
        let _ = tx.send(work(flag));
    });
    let mut rx = rx;
    loop {
        // The receiver is moved into the GIL-free closure and back: it is Send, not Sync.
        let (got, back) = py.detach(move || (rx.recv_timeout(SIGNAL_POLL), rx));
        rx = back;
        match got {
            Ok(v) => return Ok(v),
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals() {
                    cancel.store(true, Ordering::Relaxed);
                    return Err(e);
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(crate::errors::internal(
                    "the worker thread stopped unexpectedly",
                ));
            }
        }
    }
}
