//! The deliberate fault a process asks for through its environment (tests of the failure
//! path, [`oobleck::fault`]): [`ENV_VAR`] = `<kind>@<step>`, kind `factorisation` or `nan`,
//! e.g. `OOBLECK_INJECT_FAULT=factorisation@120`. A binary reads it once at start
//! ([`from_env`]) and passes the fault to the run loop.

use oobleck::fault::{Fault, FaultKind};
use thiserror::Error;

/// The environment variable a binary reads its fault from: `<kind>@<step>`, kind
/// `factorisation` or `nan`.
pub const ENV_VAR: &str = "OOBLECK_INJECT_FAULT";

/// A value of [`ENV_VAR`] that is not a fault.
#[derive(Debug, Error)]
#[error("environment variable {var} = {value:?}: expected <kind>@<step> with kind \"factorisation\" or \"nan\" and step an integer >= 0 (e.g. factorisation@120)")]
pub struct FaultParseError {
    var: &'static str,
    value: String,
}

/// The fault written `<kind>@<step>` (the value of [`ENV_VAR`]).
pub fn parse(s: &str) -> Result<Fault, FaultParseError> {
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

/// The fault asked for by [`ENV_VAR`], if it is set (an error when it is set but malformed).
pub fn from_env() -> Result<Option<Fault>, FaultParseError> {
    match std::env::var(ENV_VAR) {
        Ok(v) => parse(&v).map(Some),
        Err(std::env::VarError::NotPresent) => Ok(None),
        Err(std::env::VarError::NotUnicode(v)) => Err(FaultParseError { var: ENV_VAR, value: v.to_string_lossy().into_owned() }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_and_steps() {
        assert_eq!(parse("factorisation@120").unwrap(), Fault { kind: FaultKind::Factorisation, step: 120 });
        assert_eq!(parse(" nan@0 ").unwrap(), Fault { kind: FaultKind::NonFinite, step: 0 });
        for bad in ["cholesky@3", "nan", "nan@-1", "nan@x"] {
            assert!(parse(bad).unwrap_err().to_string().contains(ENV_VAR), "{bad}");
        }
    }
}
