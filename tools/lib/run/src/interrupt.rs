//! Requests to stop a run early and resumably: SIGINT (Ctrl-C) and SIGTERM (a scheduler's
//! time limit, `kill`).
//!
//! The library installs no signal handler. A binary stores the signal number in
//! [`request_flag`] when a signal arrives (`oobleck-shear` takes them with `sigwait` in a
//! thread of its own, see its `signals.rs`); the step loop (module `drive`) polls
//! [`requested`] after every series row. On a request the run finishes the series interval it is in, writes that row,
//! writes a checkpoint exactly as a periodic one, leaves its outputs open for `--resume`
//! (no `final.h5`, tables as part files, `frames.h5` with `@complete = 0`) and returns
//! [`crate::RunError::Interrupted`].
//!
//! Why at the next series row and not at once: the series is a table of averages over
//! fixed strain intervals; a checkpoint in the middle of one would need the partial
//! averages in the checkpoint or a short row that an uninterrupted run does not have.
//! Finishing the interval keeps the rows on the same strain grid, so the series of an
//! interrupted and resumed run has the same rows as an uninterrupted one; they are equal
//! bit for bit up to and including the interrupted row. After it the values agree only to
//! round-off: a checkpoint restarts the solver (neighbour list rebuilt, the reused Cholesky
//! factor and the CG warm start dropped), which the uninterrupted run does only at its
//! periodic checkpoints. Resuming the same checkpoint twice gives the same bits.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

/// SIGINT on Linux (and every POSIX system in use).
pub const SIGINT: i32 = 2;
/// SIGTERM on Linux.
pub const SIGTERM: i32 = 15;

/// Exit status of a run stopped by `signal`: 128 + the signal number, the shell's
/// convention (130 for SIGINT, 143 for SIGTERM).
pub fn exit_status(signal: i32) -> i32 {
    128 + signal
}

/// Name of a signal for messages.
pub fn signal_name(signal: i32) -> String {
    match signal {
        SIGINT => "SIGINT".to_string(),
        SIGTERM => "SIGTERM".to_string(),
        other => format!("signal {other}"),
    }
}

fn flag() -> &'static Arc<AtomicUsize> {
    static FLAG: OnceLock<Arc<AtomicUsize>> = OnceLock::new();
    FLAG.get_or_init(|| Arc::new(AtomicUsize::new(0)))
}

/// The process-wide request: 0 while none, else the number of the signal that asked the
/// run to stop.
pub fn request_flag() -> Arc<AtomicUsize> {
    Arc::clone(flag())
}

/// Ask the running loop to stop at its next series row, as if `signal` had arrived.
pub fn request(signal: i32) {
    flag().store(signal.max(1) as usize, Ordering::SeqCst);
}

/// The signal that asked the run to stop, if any.
pub fn requested() -> Option<i32> {
    match flag().load(Ordering::SeqCst) {
        0 => None,
        s => Some(s as i32),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // The flag itself is process-wide and would stop runs of other tests in this binary,
    // so only the pure functions are tested here; tests/pipeline.rs sends real signals.
    #[test]
    fn statuses_follow_the_shell_convention() {
        assert_eq!(exit_status(SIGINT), 130);
        assert_eq!(exit_status(SIGTERM), 143);
        assert_eq!(signal_name(SIGTERM), "SIGTERM");
        assert_eq!(signal_name(9), "signal 9");
    }
}
