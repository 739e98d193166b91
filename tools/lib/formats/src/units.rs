//! The unit systems of a run: which force is 1, and the names of the units of force,
//! time, stress and shear rate in each, as written in file metadata and column units.
//!
//! Lengths are always in units of the smallest particle radius `a`. In rate control with
//! [`UnitSystem::Rate`] forces are in `F0 = 6 pi eta0 a^2 gamma_dot`; the other systems make
//! a force of the scene 1 (the repulsion, the critical load, or `kT/a`), so the time unit is
//! the viscous time of that force, `6 pi eta0 a^2 / F` (docs/formats.md, "Units").

use serde::{Deserialize, Serialize};

/// The unit system of a run: which force is 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum UnitSystem {
    /// `F0 = 6 pi eta0 a^2 gamma_dot`: time 1/gamma_dot, stress eta0 gamma_dot (rate control only).
    Rate,
    /// `F_R0` (repulsion.force = 1): time `6 pi eta0 a^2 / F_R0`, stress `sigma_0 = F_R0 / (6 pi a^2)`.
    Repulsion,
    /// `F_CL` (friction.critical_load = 1): time `6 pi eta0 a^2 / F_CL`, stress `sigma_0 = F_CL / (6 pi a^2)`.
    CriticalLoad,
    /// `kT/a` (kT = 1; Brownian forces on): time `6 pi eta0 a^3 / kT` (the time a free sphere
    /// of radius a takes to diffuse over a^2), stress `kT/(6 pi a^3)`, shear rate
    /// `kT/(6 pi eta0 a^3)`, so the shear rate in these units is the Peclet number
    /// `Pe = 6 pi eta0 a^3 gamma_dot / kT`.
    Brownian,
}

impl UnitSystem {
    /// Name of the force unit, as written in file metadata.
    pub fn force_unit(self) -> &'static str {
        match self {
            UnitSystem::Rate => "F0",
            UnitSystem::Repulsion => "F_R0",
            UnitSystem::CriticalLoad => "F_CL",
            UnitSystem::Brownian => "kT/a",
        }
    }
    /// Name of the time unit.
    pub fn time_unit(self) -> &'static str {
        match self {
            UnitSystem::Rate => "1/gamma_dot",
            UnitSystem::Repulsion => "6 pi eta0 a^2/F_R0",
            UnitSystem::CriticalLoad => "6 pi eta0 a^2/F_CL",
            UnitSystem::Brownian => "6 pi eta0 a^3/kT",
        }
    }
    /// Name of the stress unit.
    pub fn stress_unit(self) -> &'static str {
        match self {
            UnitSystem::Rate => "eta0 gamma_dot",
            UnitSystem::Repulsion => "F_R0/(6 pi a^2)",
            UnitSystem::CriticalLoad => "F_CL/(6 pi a^2)",
            UnitSystem::Brownian => "kT/(6 pi a^3)",
        }
    }
    /// Name of the shear-rate unit.
    pub fn rate_unit(self) -> &'static str {
        match self {
            UnitSystem::Rate => "gamma_dot",
            UnitSystem::Repulsion => "F_R0/(6 pi eta0 a^2)",
            UnitSystem::CriticalLoad => "F_CL/(6 pi eta0 a^2)",
            UnitSystem::Brownian => "kT/(6 pi eta0 a^3)",
        }
    }
}
