//! What a run imposes over its course: steady shear, a reversal of the shear direction
//! at a strain, and stepped sequences of the imposed rate or stress.
//!
//! The schedule maps the strain since the start of the run to the [`Drive`] of the force
//! balance. Strain here is accumulated (it keeps growing through a reversal); the
//! Lees-Edwards offset follows the signed box strain instead (see
//! [`crate::integrate::Simulation::box_strain`]). A reversal makes the imposed rate, or
//! stress, negative: the imposed flow becomes `-|gamma_dot| y e_x`.

use crate::assembly::Drive;
use crate::scene::{ControlMode, Scene};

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
    /// The schedule of a scene.
    pub fn new(scene: &Scene) -> Self {
        let c = &scene.control;
        let base = match c.mode {
            ControlMode::Rate => c.shear_rate,
            ControlMode::Stress => c.stress,
        };
        let mut segments = vec![(0.0, base)];
        segments.extend(c.steps.iter().map(|s| (s.from, s.value)));
        Schedule { mode: c.mode, segments, reverse_at: if c.reverse_at > 0.0 { c.reverse_at } else { f64::INFINITY } }
    }

    /// The drive at strain `s` since the start of the run (a change at `s` applies).
    pub fn drive_at(&self, s: f64) -> Drive {
        let value = self.segments.iter().rev().find(|(from, _)| *from <= s).map_or(self.segments[0].1, |x| x.1);
        let signed = if s >= self.reverse_at { -value } else { value };
        match self.mode {
            ControlMode::Rate => Drive::Rate(signed),
            ControlMode::Stress => Drive::Stress(signed),
        }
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
        let mut scene = Scene::default();
        scene.control.units = oobleck_formats::UnitSystem::Repulsion;
        scene.repulsion.force = 1.0;
        scene.control.mode = ControlMode::Stress;
        scene.control.stress = 2.0;
        scene.control.steps =
            vec![crate::scene::ControlStep { from: 1.0, value: 5.0 }, crate::scene::ControlStep { from: 3.0, value: 7.0 }];
        scene.control.reverse_at = 2.0;
        scene.validate("t").unwrap();
        let s = Schedule::new(&scene);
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
