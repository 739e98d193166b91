//! The right-hand sides of the force balance `R (U - U_inf) = gamma_dot b_rate + b_force`
//! (module docs of [`super::balance`]), named: `b_rate` per unit shear rate (the strain
//! forces `R_FE : E` and the dashpots' response to the imposed flow), `b_force` the static
//! forces (contact springs, friction, repulsion, external forces), and, for the stress split
//! by source of the C++ LF-DEM code ([`super::ForceBalance::stresslets_by_source`]), the
//! parts of those by [`Source`]. Generalised forces: force and (with rotations) torque
//! interleaved per particle, `d` entries each.

use super::warm_start::Slot;

/// A source of the right-hand side whose response [`super::ForceBalance::stresslets_by_source`]
/// solves for separately.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Source {
    /// The contact springs and friction (static).
    Contact,
    /// The `lfdem` dashpots' affine load (per unit rate).
    Dashpot,
    /// The repulsion (static).
    Repulsion,
}

impl Source {
    /// Every source, in the order their responses are solved.
    pub(super) const ALL: [Source; 3] = [Source::Contact, Source::Dashpot, Source::Repulsion];

    /// The warm-start slot of the source's solve.
    pub(super) fn slot(self) -> Slot {
        match self {
            Source::Contact => Slot::Contact,
            Source::Dashpot => Slot::Dashpot,
            Source::Repulsion => Slot::Repulsion,
        }
    }
}

/// The right-hand sides of one assembly.
#[derive(Default)]
pub(super) struct RightHandSides {
    /// Per unit shear rate: strain forces and the dashpots' response to the imposed flow.
    pub(super) rate: Vec<f64>,
    /// Springs, friction, repulsion, external forces.
    pub(super) force: Vec<f64>,
    /// With [`super::BalanceModel::split_by_source`]: the parts by [`Source`] (empty otherwise).
    pub(super) contact: Vec<f64>,
    pub(super) dashpot: Vec<f64>,
    pub(super) repulsion: Vec<f64>,
}

impl RightHandSides {
    /// Zeroed sides of `dim` unknowns (the parts by source empty).
    pub(super) fn new(dim: usize) -> Self {
        RightHandSides { rate: vec![0.0; dim], force: vec![0.0; dim], ..Default::default() }
    }

    /// Zero every side, sizing the parts by source to `by_source` entries (0: none kept).
    pub(super) fn clear(&mut self, by_source: usize) {
        self.rate.iter_mut().for_each(|v| *v = 0.0);
        self.force.iter_mut().for_each(|v| *v = 0.0);
        for part in [&mut self.contact, &mut self.dashpot, &mut self.repulsion] {
            part.clear();
            part.resize(by_source, 0.0);
        }
    }

    /// The part of `source`.
    pub(super) fn of(&self, source: Source) -> &[f64] {
        match source {
            Source::Contact => &self.contact,
            Source::Dashpot => &self.dashpot,
            Source::Repulsion => &self.repulsion,
        }
    }

    /// `gamma_dot b_rate + b_force`: the right-hand side at a shear rate.
    pub(super) fn at_rate(&self, gamma_dot: f64) -> Vec<f64> {
        self.rate.iter().zip(&self.force).map(|(r, f)| gamma_dot * r + f).collect()
    }
}
