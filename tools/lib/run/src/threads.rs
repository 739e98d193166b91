//! The worker threads of a run: the rayon pool the simulation runs in. The physics crate
//! (`oobleck`) only uses rayon's parallel iterators, which run in the pool they are called
//! from, and its results are the same bit for bit whatever the pool's size (fixed-order
//! reductions, `oobleck::par`); this module owns the process state, the pool itself.

use thiserror::Error;

/// The pool could not be started.
#[derive(Debug, Error)]
#[error("cannot start {threads} worker thread(s): {message}")]
pub struct ThreadsError {
    pub threads: usize,
    pub message: String,
}

/// The threads this process may run on: its affinity mask (what a scheduler such as Slurm
/// or `taskset` grants), 1 when unknown.
pub fn available_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Run `f` with `threads` worker threads (the calling thread waits for it): the parallel
/// loops of the simulation called inside `f` run on these threads.
pub fn with_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> Result<R, ThreadsError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .thread_name(|i| format!("oobleck-worker-{i}"))
        .build()
        .map_err(|e| ThreadsError { threads, message: e.to_string() })?;
    Ok(pool.install(f))
}
