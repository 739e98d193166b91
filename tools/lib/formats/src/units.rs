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
    /// Name of the velocity unit (a length per time unit, `a` over [`UnitSystem::time_unit`],
    /// simplified).
    pub fn velocity_unit(self) -> String {
        match self {
            UnitSystem::Rate => "a gamma_dot",
            UnitSystem::Repulsion => "F_R0/(6 pi eta0 a)",
            UnitSystem::CriticalLoad => "F_CL/(6 pi eta0 a)",
            UnitSystem::Brownian => "kT/(6 pi eta0 a^2)",
        }
        .to_string()
    }
    /// Name of the unit of a stiffness (a force per length, [`UnitSystem::force_unit`] over
    /// `a`, simplified): `contact.kn`, `friction.kt`, `friction.kr` and the `kn`, `kt`
    /// columns of the series.
    pub fn stiffness_unit(self) -> &'static str {
        match self {
            UnitSystem::Rate => "F0/a",
            UnitSystem::Repulsion => "F_R0/a",
            UnitSystem::CriticalLoad => "F_CL/a",
            UnitSystem::Brownian => "kT/a^2",
        }
    }
    /// The scene's name of the system (`control.units`), as stored in `@units` and `oobleck.units`.
    pub fn key(self) -> &'static str {
        match self {
            UnitSystem::Rate => "rate",
            UnitSystem::Repulsion => "repulsion",
            UnitSystem::CriticalLoad => "critical-load",
            UnitSystem::Brownian => "brownian",
        }
    }
    /// The system named `key` (see [`UnitSystem::key`]).
    pub fn from_key(key: &str) -> Option<UnitSystem> {
        UnitSystem::ALL.into_iter().find(|u| u.key() == key)
    }
    /// Every unit system.
    pub const ALL: [UnitSystem; 4] = [UnitSystem::Rate, UnitSystem::Repulsion, UnitSystem::CriticalLoad, UnitSystem::Brownian];
    /// The sentence that files carry as their unit-system description.
    pub fn describe(self) -> String {
        format!(
            "lengths in a (smallest particle radius); times in {}; forces in {}{}; stresses in {}; shear rates in {}; \
             viscosities in eta0; axes x flow, y gradient, z vorticity",
            self.time_unit(),
            self.force_unit(),
            match self {
                UnitSystem::Rate => " = 6 pi eta0 a^2 gamma_dot",
                UnitSystem::Repulsion => " (the repulsion at contact)",
                UnitSystem::CriticalLoad => " (the critical load)",
                UnitSystem::Brownian => "",
            },
            self.stress_unit(),
            self.rate_unit(),
        )
    }
}

/// The unit-system description of a file that holds lengths only (a packing).
pub const LENGTHS_ONLY: &str = "lengths in a (smallest particle radius); axes x flow, y gradient, z vorticity";

#[cfg(test)]
mod tests {
    use super::*;
    use serde::de::value::{Error, StrDeserializer};
    use serde::de::IntoDeserializer;

    /// The key is the scene's own spelling (serde reads it back as the same system), and
    /// names one system only.
    #[test]
    fn keys_are_the_serde_names_and_read_back() {
        for u in UnitSystem::ALL {
            let d: StrDeserializer<Error> = u.key().into_deserializer();
            assert_eq!(UnitSystem::deserialize(d).unwrap(), u);
            assert_eq!(UnitSystem::from_key(u.key()), Some(u));
        }
        assert_eq!(UnitSystem::from_key("F0"), None);
    }

    /// Every unit name is written in one form: powers of `a` as `a^k`, never `a/a`, `/a/`
    /// or a factor `a` beside a power of `a`.
    #[test]
    fn unit_names_are_simplified() {
        for u in UnitSystem::ALL {
            let names =
                [u.force_unit(), u.time_unit(), u.stress_unit(), u.rate_unit(), &u.velocity_unit(), u.stiffness_unit()].map(str::to_string);
            for n in names {
                assert!(!n.contains("a/a") && !n.contains("/a/") && !n.contains("a^1"), "{}: {n}", u.key());
                assert!(!(n.starts_with("a ") && n.contains("a^")), "{}: {n}", u.key());
            }
        }
        assert_eq!(UnitSystem::Brownian.stiffness_unit(), "kT/a^2");
        assert_eq!(UnitSystem::Brownian.velocity_unit(), "kT/(6 pi eta0 a^2)");
        assert_eq!(UnitSystem::Repulsion.velocity_unit(), "F_R0/(6 pi eta0 a)");
        assert_eq!(UnitSystem::Rate.stiffness_unit(), "F0/a");
    }
}
