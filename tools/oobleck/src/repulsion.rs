//! Electrostatic double-layer repulsion between the surfaces of two spheres.
//!
//! `F_R = F_R0 (2 a_p a_q / (a_p + a_q)) exp(-h / lambda_D)` along the line of centres,
//! pushing the spheres apart, with `h = r - a_p - a_q` the surface gap, held at 0 under
//! overlap (Mari, Seto, Morris & Denn, J. Rheol. 58, 1693 (2014), eq. 6; Mari et al.,
//! PNAS 112, 15326 (2015)). The Derjaguin factor `a_p a_q / (a_p + a_q)` is normalised
//! by its value `a/2` for two spheres of the unit radius, so `F_R0` is the force at
//! contact between two of the smallest spheres. The force is cut off at the gap
//! [`REPULSION_CUTOFF_DECAY_LENGTHS`] `lambda_D`, where it has fallen below 1e-5 of its
//! contact value.

/// Gap, in Debye lengths, beyond which the repulsion is dropped (exp(-12) = 6e-6).
pub const REPULSION_CUTOFF_DECAY_LENGTHS: f64 = 12.0;

/// The double-layer repulsion law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Repulsion {
    /// `F_R0`, force units.
    pub force: f64,
    /// Debye length, units of a.
    pub debye_length: f64,
}

impl Repulsion {
    /// Largest surface gap at which the repulsion acts, units of a.
    pub fn cutoff_gap(&self) -> f64 {
        REPULSION_CUTOFF_DECAY_LENGTHS * self.debye_length
    }

    /// Repulsive force on q along `n` (p to q) for radii `a_p`, `a_q` and surface gap `h`.
    pub fn force_on_q(&self, a_p: f64, a_q: f64, h: f64) -> f64 {
        if h > self.cutoff_gap() {
            return 0.0;
        }
        self.force * (2.0 * a_p * a_q / (a_p + a_q)) * (-h.max(0.0) / self.debye_length).exp()
    }
}
