//! Frictionless normal contact: a linear spring on the overlap.
//!
//! Overlap `delta = a_p + a_q - r > 0`; the spring pushes the spheres apart with
//! `F_q = -F_p = kn delta n` (`n` from p to q), the model of the LF-DEM papers
//! (Mari, Seto, Morris & Denn, J. Rheol. 58, 1693 (2014), eq. 8 without friction),
//! with `kn` in units of `F0 / a` chosen so overlaps stay at a few percent of a.

use oobleck_geometry::Vec3;

/// Coefficient multiplying `k tau` in a dashpot of relaxation time `tau` on a spring of
/// stiffness `k` (the tangential dashpot `4 kt tau_t` of sticking contacts; the C++ LF-DEM
/// code's convention, `ContactDashpot.cpp`).
pub const DASHPOT_KN_TAU_FACTOR: f64 = 4.0;

/// Spring force on q (the force on p is its opposite), units of F0.
#[inline]
pub fn spring_force_on_q(kn: f64, overlap: f64, n: &Vec3) -> Vec3 {
    n * (kn * overlap)
}
