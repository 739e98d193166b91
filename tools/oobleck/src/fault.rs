//! Deliberate numerical faults, for testing what a run does when its numerics fail: the
//! diagnostic, the last good state on disk, and outputs that do not look complete.
//!
//! A fault corrupts the force balance of one chosen step the way real trouble would, so
//! that the ordinary checks catch it and the ordinary failure path runs:
//! - [`FaultKind::Factorisation`]: the first diagonal entry of the assembled resistance
//!   matrix is made negative, and the factor kept for reuse is dropped. No positive-definite
//!   matrix has a negative diagonal entry, and a Cholesky pivot never exceeds the diagonal
//!   entry it comes from (it is that entry minus a sum of squares), so the factorisation
//!   meets a non-positive pivot and fails ([`crate::assembly::SolveError::NotPositiveDefinite`]);
//! - [`FaultKind::NonFinite`]: one component of the right-hand side is made NaN, so the
//!   solution holds NaN ([`crate::assembly::BalanceError::NonFinite`]).
//!
//! A fault fires once, in the first force-balance solve of step number `step` (the steps
//! already taken when it starts; the failing step's diagnostic names it).
//! Library users call [`crate::integrate::Simulation::set_fault`], or pass the fault to the
//! run loop (`oobleck_run::run_shear`, `oobleck_run::resume_shear`), which hands it to its
//! simulation; nothing is process-global (a binary reads it from its environment once at
//! start, `oobleck_run::fault`). For tests of the failure path only; no parameter sets it.

/// What goes wrong.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaultKind {
    /// The Cholesky factorisation fails (a negative diagonal entry).
    Factorisation,
    /// The solution is not finite (a NaN in the right-hand side).
    NonFinite,
}

/// A fault and the step in which it fires.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fault {
    /// Kind of fault.
    pub kind: FaultKind,
    /// Number of steps taken when it fires (0: the first step).
    pub step: u64,
}
