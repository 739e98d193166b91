//! # oobleck-run
//!
//! A shear run from a packing to its output files: the step loop over the physics of
//! `oobleck`, with the outputs attached to it as writers, checkpoints to continue a run
//! exactly, and stop requests by signal.
//!
//! - [`shear`]: the entry points, fresh ([`run_shear`]) or resumed ([`resume_shear`]);
//! - `drive`: the step loop (step, tell the outputs, adapt, stop requests and trouble);
//! - `output`: the writers attached to the loop, one per file (`series`, `frames`,
//!   `interactions`, `final_state`, `checkpoints`);
//! - `schedule`: strain schedules and the round-off slack of strain comparisons;
//! - `adapt`: adaptation of the spring stiffnesses after each series interval;
//! - [`checkpoint`]: the complete state needed to continue a run bit for bit;
//! - [`fault`]: the deliberate fault a process asks for through its environment (tests of
//!   the failure path);
//! - [`interrupt`]: SIGINT and SIGTERM as stop requests polled by the loop;
//! - [`threads`]: the worker threads the simulation runs on (`--threads`).

mod adapt;
pub use adapt::{AdaptedSpring, StiffnessCeiling};
pub mod checkpoint;
mod drive;
pub mod fault;
pub mod interrupt;
mod output;
mod schedule;
pub mod shear;
pub mod threads;

pub use shear::{
    check_shear, cpu_seconds, discard_unstarted_out_dir, lock_out_dir, prepare_out_dir, resume_shear, resume_warnings, run_shear, Progress,
    RunError, RunLock, RunSummary, LOCK_FILE,
};
