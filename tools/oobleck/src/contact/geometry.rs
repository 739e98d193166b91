//! Where two spheres touch: the normal, the overlap, the lever arms to the contact point.
//!
//! The contact point is taken at the middle of the overlap lens, so the lever arms are
//! `l_p = a_p - delta/2` and `l_q = a_q - delta/2` and add up to the centre distance `r`
//! exactly. With that choice a rigid rotation of the pair produces no slip at all (the
//! surface velocities of the two spheres at the contact point are equal), which is what
//! makes the tangential history frame-invariant. Units of a.

use oobleck_geometry::Vec3;

/// The geometry of one pair at one configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactGeometry {
    /// Unit normal from p to q.
    pub n: Vec3,
    /// Centre distance, units of a.
    pub r: f64,
    /// Overlap `a_p + a_q - r` (negative for a stretched cohesive contact), units of a.
    pub overlap: f64,
    /// Lever arm from the centre of p to the contact point, units of a.
    pub lever_p: f64,
    /// Lever arm from the centre of q to the contact point, units of a.
    pub lever_q: f64,
    /// Reduced radius `a_p a_q / (a_p + a_q)`, the lever of rolling, units of a.
    pub reduced_radius: f64,
}

impl ContactGeometry {
    /// The geometry of spheres of radii `a_p`, `a_q` at separation `r_vec = x_q - x_p`.
    pub fn new(r_vec: &Vec3, a_p: f64, a_q: f64) -> Self {
        let r = r_vec.norm();
        let overlap = a_p + a_q - r;
        ContactGeometry {
            n: r_vec / r,
            r,
            overlap,
            lever_p: a_p - 0.5 * overlap,
            lever_q: a_q - 0.5 * overlap,
            reduced_radius: a_p * a_q / (a_p + a_q),
        }
    }
}
