//! # oobleck-run
//!
//! A shear run from a packing to its output files: the step loop over the physics of
//! `oobleck`, with the outputs (series rows, frames, interactions, final state) written as
//! it goes, checkpoints to continue a run exactly, and stop requests by signal.
//!
//! - [`shear`]: the run loop, fresh ([`run_shear`]) or resumed ([`resume_shear`]);
//! - [`checkpoint`]: the complete state needed to continue a run bit for bit;
//! - [`fault`]: the deliberate fault a process asks for through its environment (tests of
//!   the failure path);
//! - [`interrupt`]: SIGINT and SIGTERM as stop requests polled by the loop.

pub mod checkpoint;
pub mod fault;
pub mod interrupt;
pub mod shear;

pub use shear::{cpu_seconds, prepare_out_dir, resume_shear, run_shear, Progress, RunError, RunSummary};
