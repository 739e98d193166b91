//! What a run imposes over its course: steady shear, a reversal of the shear direction
//! at a strain, and stepped sequences of the imposed rate or stress.
//!
//! The schedule maps the strain since the start of the run to the [`Drive`] of the force
//! balance. Strain here is accumulated (it keeps growing through a reversal); the
//! Lees-Edwards offset follows the signed box strain instead (see
//! [`crate::integrate::Simulation::box_strain`]). A reversal makes the imposed rate, or
//! stress, negative: the imposed flow becomes `-|gamma_dot| y e_x`.

use crate::assembly::Drive;
use serde::{Deserialize, Serialize};

/// What is imposed: the shear rate or the shear stress.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControlMode {
    /// An imposed shear rate.
    Rate,
    /// An imposed shear stress; the shear rate follows from the force balance.
    Stress,
}

impl ControlMode {
    /// The drive imposing `value`: a rate (units of the unit system's rate) or a stress
    /// sigma_xy (units of its stress).
    pub fn drive(self, value: f64) -> Drive {
        match self {
            ControlMode::Rate => Drive::Rate(value),
            ControlMode::Stress => Drive::Stress(value),
        }
    }
}

/// One step of a stepped rate or stress sequence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlStep {
    /// Strain from the start of the run at which the step begins.
    pub from: f64,
    /// Imposed shear rate (rate control) or stress (stress control) from then on.
    pub value: f64,
}

/// What a run imposes over its course.
#[derive(Clone, Debug, PartialEq)]
pub struct ControlParams {
    /// Rate or stress control.
    pub mode: ControlMode,
    /// The imposed rate or stress from the start (units of the unit system's rate or stress).
    pub value: f64,
    /// Strain from the start of the run at which the direction of shear reverses; 0 = never.
    pub reverse_at: f64,
    /// From each step's strain on, the imposed value is the step's (strains increasing).
    pub steps: Vec<ControlStep>,
}

/// The imposed rate or stress as a function of strain.
#[derive(Clone, Debug, PartialEq)]
pub struct Schedule {
    mode: ControlMode,
    /// `(from strain, value)`, the first from 0.
    segments: Vec<(f64, f64)>,
    /// Strain of the reversal (infinite for none).
    reverse_at: f64,
}

impl Schedule {
    /// The schedule of the control `c`.
    pub fn new(c: &ControlParams) -> Self {
        let mut segments = vec![(0.0, c.value)];
        segments.extend(c.steps.iter().map(|s| (s.from, s.value)));
        Schedule { mode: c.mode, segments, reverse_at: if c.reverse_at > 0.0 { c.reverse_at } else { f64::INFINITY } }
    }

    /// The drive at strain `s` since the start of the run (a change at `s` applies).
    pub fn drive_at(&self, s: f64) -> Drive {
        let value = self.segments.iter().rev().find(|(from, _)| *from <= s).map_or(self.segments[0].1, |x| x.1);
        let signed = if s >= self.reverse_at { -value } else { value };
        self.mode.drive(signed)
    }

    /// The first strain after `s` at which the drive changes (infinite when it does not).
    pub fn next_change(&self, s: f64) -> f64 {
        self.segments.iter().map(|x| x.0).chain(std::iter::once(self.reverse_at)).filter(|&c| c > s).fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_and_reversal() {
        let c = ControlParams {
            mode: ControlMode::Stress,
            value: 2.0,
            reverse_at: 2.0,
            steps: vec![ControlStep { from: 1.0, value: 5.0 }, ControlStep { from: 3.0, value: 7.0 }],
        };
        let s = Schedule::new(&c);
        assert_eq!(s.drive_at(0.5), Drive::Stress(2.0));
        assert_eq!(s.drive_at(1.0), Drive::Stress(5.0));
        assert_eq!(s.drive_at(2.5), Drive::Stress(-5.0));
        assert_eq!(s.drive_at(3.5), Drive::Stress(-7.0));
        assert_eq!(s.next_change(0.0), 1.0);
        assert_eq!(s.next_change(1.0), 2.0);
        assert_eq!(s.next_change(2.0), 3.0);
        assert_eq!(s.next_change(3.0), f64::INFINITY);
    }
}
