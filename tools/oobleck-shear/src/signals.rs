//! SIGINT and SIGTERM. The first one asks the run to stop at its next series row with a
//! checkpoint (see `oobleck_run::interrupt`); a second one of either ends the process at once
//! with the status of the second signal, as a kill would (the outputs stay resumable from
//! the last checkpoint, as after SIGKILL).
//!
//! No signal handler is installed. The two signals are blocked in the calling thread
//! (and so in every thread started after it), and a thread of their own takes them with
//! `sigwait`. The reason: the METIS library (GKlib) replaces the SIGTERM and SIGABRT
//! handlers around every ordering and restores them with System V `signal()` semantics
//! (one-shot), so a handler-based scheme loses the second signal and a SIGTERM that
//! lands inside METIS runs GKlib's own error path (seen: a double free). A blocked
//! signal reaches no handler, whatever the dispositions are.

use anyhow::{bail, Context, Result};
use oobleck_run::interrupt::{exit_status, request_flag, signal_name};
use std::sync::atomic::Ordering;

/// Block SIGINT and SIGTERM and start the thread that takes them. Call it before any
/// other thread is started (threads inherit the signal mask).
pub fn install() -> Result<()> {
    // SAFETY: sigset_t is plain data initialised by sigemptyset; the calls only read it.
    let set = unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        libc::sigaddset(&mut set, libc::SIGINT);
        libc::sigaddset(&mut set, libc::SIGTERM);
        let rc = libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut());
        if rc != 0 {
            bail!("cannot block SIGINT and SIGTERM (pthread_sigmask: error {rc})");
        }
        set
    };
    std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            let flag = request_flag();
            loop {
                let mut sig: libc::c_int = 0;
                // SAFETY: `set` lives in this closure; sigwait writes only `sig`.
                if unsafe { libc::sigwait(&set, &mut sig) } != 0 {
                    // only EINVAL, for a bad set: nothing to wait for
                    return;
                }
                if flag.load(Ordering::SeqCst) != 0 {
                    // SAFETY: ends the process without running exit handlers while the main
                    // thread may be inside HDF5; the outputs are as after a kill.
                    unsafe { libc::_exit(exit_status(sig)) };
                }
                flag.store(sig as usize, Ordering::SeqCst);
                eprintln!(
                    "oobleck-shear: {}: finishing the current series interval, then a checkpoint (a second signal ends the run at once)",
                    signal_name(sig)
                );
            }
        })
        .context("cannot start the signal thread")?;
    Ok(())
}
