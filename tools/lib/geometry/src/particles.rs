//! The particle set: sphere centres, radii and species labels.
//!
//! Radii are in units of the smallest radius `a` of the packing, so the smallest
//! species has radius 1 by construction in packings that oobleck writes.

use crate::SimBox;
use crate::Vec3;

/// Spheres in a periodic box.
#[derive(Clone, Debug, PartialEq)]
pub struct Particles {
    /// Sphere centres, inside the primary box, units of a.
    pub position: Vec<Vec3>,
    /// Sphere radii, units of a.
    pub radius: Vec<f64>,
    /// Species index of each sphere (index into the species table of the packing).
    pub species: Vec<u32>,
}

impl Particles {
    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True when there are no spheres.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Total solid volume (3D: sum of 4/3 pi a^3) or area (2D: sum of pi a^2) of the spheres.
    pub fn solid_measure(&self, simbox: &SimBox) -> f64 {
        solid_measure(&self.radius, simbox.dim)
    }

    /// The same spheres renumbered: sphere `k` of the result is sphere `order[k]` of `self`
    /// (`order` a permutation, e.g. [`crate::neighbour::slab_order`]).
    pub fn renumbered(&self, order: &[u32]) -> Particles {
        assert_eq!(order.len(), self.len(), "a renumbering lists every sphere once");
        let pick = |i: &u32| *i as usize;
        Particles {
            position: order.iter().map(|i| self.position[pick(i)]).collect(),
            radius: order.iter().map(|i| self.radius[pick(i)]).collect(),
            species: order.iter().map(|i| self.species[pick(i)]).collect(),
        }
    }

    /// Volume (3D) or area (2D) fraction in the box.
    pub fn packing_fraction(&self, simbox: &SimBox) -> f64 {
        self.solid_measure(simbox) / simbox.measure()
    }
}

/// Volume (3D) or cross-section area (2D) of spheres with the given radii.
pub fn solid_measure(radii: &[f64], dim: crate::Dim) -> f64 {
    use std::f64::consts::PI;
    match dim {
        crate::Dim::Three => radii.iter().map(|a| 4.0 / 3.0 * PI * a * a * a).sum(),
        crate::Dim::Two => radii.iter().map(|a| PI * a * a).sum(),
    }
}
