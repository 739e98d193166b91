//! The box that holds a given solid measure at exactly the target fraction.
//!
//! 3D: `lx ly lz = V_solid / phi` with `lx : ly : lz` the requested aspect.
//! 2D monolayer: `phi` is the area fraction, `lx ly = A_solid / phi` (A_solid the
//! sum of the sphere cross-sections `pi a^2`) with `lx : ly` the requested aspect,
//! and `lz = 2 a_max` is the slab thickness, used only to turn forces into stresses.

use crate::compress::VERLET_SKIN;
use crate::error::PackError;
use oobleck_geometry::{Dim, SimBox};

/// Shortest allowed periodic edge, in units of the pair-list reach of the largest pair
/// `2 a_max + VERLET_SKIN`: at twice that reach every listed pair has a unique minimum
/// image, so no contact can be reached through a second, unlisted image (and touching
/// spheres are closer than half an edge).
pub const MIN_EDGE_REACHES: f64 = 2.0;

/// Box of measure `solid / phi` and the given aspect; `max_radius` sets the 2D slab
/// thickness and the minimum edge ([`MIN_EDGE_REACHES`]).
pub fn box_for(solid: f64, phi: f64, aspect: [f64; 3], dim: Dim, max_radius: f64) -> Result<SimBox, PackError> {
    let measure = solid / phi;
    let simbox = match dim {
        Dim::Three => {
            let s = (measure / (aspect[0] * aspect[1] * aspect[2])).cbrt();
            SimBox::new_3d(s * aspect[0], s * aspect[1], s * aspect[2])
        }
        Dim::Two => {
            let s = (measure / (aspect[0] * aspect[1])).sqrt();
            SimBox::new_2d(s * aspect[0], s * aspect[1], 2.0 * max_radius)
        }
    };
    let min = MIN_EDGE_REACHES * (2.0 * max_radius + VERLET_SKIN);
    let edges = [simbox.lx, simbox.ly, simbox.lz];
    let periodic = if dim == Dim::Three { 3 } else { 2 };
    for (axis, &edge) in edges.iter().enumerate().take(periodic) {
        if edge < min {
            return Err(PackError::BoxTooSmall { axis, edge, min });
        }
    }
    Ok(simbox)
}
