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
//! simulation; nothing is process-global. Binaries read the environment variable
//! [`ENV_VAR`] once at start ([`from_env`]).
//! `oobleck-shear` does this: `OOBLECK_INJECT_FAULT=factorisation@120` or `nan@120`.
//! For tests of the failure path only; no scene field sets it.

use thiserror::Error;

/// The environment variable a binary reads its fault from: `<kind>@<step>`, kind
/// `factorisation` or `nan`.
pub const ENV_VAR: &str = "OOBLECK_INJECT_FAULT";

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

/// A value of [`ENV_VAR`] that is not a fault.
#[derive(Debug, Error)]
#[error("environment variable {var} = {value:?}: expected <kind>@<step> with kind \"factorisation\" or \"nan\" and step an integer >= 0 (e.g. factorisation@120)")]
pub struct FaultParseError {
    var: &'static str,
    value: String,
}

impl std::str::FromStr for Fault {
    type Err = FaultParseError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || FaultParseError { var: ENV_VAR, value: s.to_string() };
        let (kind, step) = s.trim().split_once('@').ok_or_else(bad)?;
        let kind = match kind {
            "factorisation" => FaultKind::Factorisation,
            "nan" => FaultKind::NonFinite,
            _ => return Err(bad()),
        };
        let step = step.parse().map_err(|_| bad())?;
        Ok(Fault { kind, step })
    }
}

/// The fault asked for by [`ENV_VAR`], if it is set (an error when it is set but malformed).
pub fn from_env() -> Result<Option<Fault>, FaultParseError> {
    match std::env::var(ENV_VAR) {
        Ok(v) => v.parse().map(Some),
        Err(std::env::VarError::NotPresent) => Ok(None),
        Err(std::env::VarError::NotUnicode(v)) => Err(FaultParseError { var: ENV_VAR, value: v.to_string_lossy().into_owned() }),
    }
}
