//! The state a frictional or cohesive contact carries from step to step.
//!
//! The tangential spring stretch `xi` integrates the sliding velocity and the rolling
//! stretch `psi` the rolling velocity (Mari et al. 2014, eq. 10; Luding 2008, eq. 12).
//! Both live in the tangent plane. When the pair turns during a step, they are turned
//! with it: first by the smallest rotation that carries the old normal onto the new one,
//! then about the new normal by the mean spin of the two spheres about it (Luding 2008,
//! sect. 2.3), so a rigid rotation of the pair turns the history rigidly, magnitude and
//! direction, as a rotation of the frame must.

use oobleck_geometry::Vec3;

/// Whether a contact is frictionless, sticking or sliding.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ContactState {
    /// In contact without friction (no friction in the law, or below the critical load).
    #[default]
    Frictionless,
    /// Frictional, below the Coulomb limit.
    Sticking,
    /// Frictional, at the dynamic Coulomb limit.
    Sliding,
}

impl ContactState {
    /// Code written to `interactions.parquet`: 1 frictionless, 2 sticking, 3 sliding (0 is no contact).
    pub fn code(self) -> u32 {
        match self {
            ContactState::Frictionless => 1,
            ContactState::Sticking => 2,
            ContactState::Sliding => 3,
        }
    }
    /// True for sticking and sliding contacts.
    pub fn is_frictional(self) -> bool {
        self != ContactState::Frictionless
    }
}

/// A contact's springs, units of a.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactHistory {
    /// Tangential stretch `xi` (the tangential spring force on q is `-kt xi`).
    pub stretch: Vec3,
    /// Rolling stretch `psi` (the rolling force on p is `-kr psi`).
    pub roll: Vec3,
    /// State after the last step.
    pub state: ContactState,
}

/// Rotate `v` (normal to `n_old`) by the smallest rotation taking `n_old` to `n_new`,
/// then by `twist` radians about `n_new`; the result is normal to `n_new`.
pub fn carry(v: &Vec3, n_old: &Vec3, n_new: &Vec3, twist: f64) -> Vec3 {
    let axis = n_old.cross(n_new);
    let s = axis.norm();
    let c = n_old.dot(n_new);
    let mut w = *v;
    if s > 0.0 {
        let k = axis / s;
        w = rodrigues(&w, &k, c, s);
    }
    if twist != 0.0 {
        w = rodrigues(&w, n_new, twist.cos(), twist.sin());
    }
    w - n_new * n_new.dot(&w)
}

/// Rotation of `v` about the unit axis `k` by the angle with cosine `c` and sine `s`.
#[inline]
fn rodrigues(v: &Vec3, k: &Vec3, c: f64, s: f64) -> Vec3 {
    v * c + k.cross(v) * s + k * (k.dot(v) * (1.0 - c))
}

impl ContactHistory {
    /// The history turned with the pair (see [`carry`]).
    pub fn carried(&self, n_old: &Vec3, n_new: &Vec3, twist: f64) -> Self {
        ContactHistory {
            stretch: carry(&self.stretch, n_old, n_new, twist),
            roll: carry(&self.roll, n_old, n_new, twist),
            state: self.state,
        }
    }
}
