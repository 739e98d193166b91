//! The parameters of the contacts of a simulation: the contact model, the normal spring
//! and its dashpot, cohesion, and sliding and rolling friction ([`super::law`] resolves them
//! into the law a force balance evaluates).

use serde::{Deserialize, Serialize};

/// What acts between spheres that overlap.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ContactModel {
    /// No contact force (lubrication alone keeps spheres apart).
    None,
    /// Linear normal spring; the regularised lubrication at zero gap keeps acting in contact.
    Spring,
    /// The in-contact model of the C++ LF-DEM code (ryseto/LF_DEM): lubrication off while
    /// the spheres overlap and a dashpot in its place with the A, B, C blocks of the pair at
    /// zero gap (`1/(xi + delta)` replaced by `4 kn tau`, `log(1/(xi + delta))` by
    /// `log(1/delta)`), springs per unit mean radius of the pair, and that code's stress
    /// conventions ([`super::lfdem`]).
    Lfdem,
    /// Retired: a normal dashpot `4 kn tau` alone, which is not the C++ LF-DEM code's
    /// in-contact resistance. Kept as a name so that a configuration asking for it is
    /// refused with a pointer to `Lfdem`; the law treats it as `Spring`.
    SpringDashpot,
}

/// Sliding and rolling friction of contacts (Mari et al. 2014, eq. 10; Luding 2008).
/// Forces in the force unit of the simulation, stiffnesses in force per a.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrictionParams {
    /// Static friction coefficient: a contact sticks while `|F_t| <= mu (F_n + F_a)`; 0 = frictionless.
    pub mu: f64,
    /// Dynamic friction as a fraction of `mu`: a sliding contact carries `mu_dynamic_ratio mu (F_n + F_a)`.
    pub mu_dynamic_ratio: f64,
    /// Tangential spring stiffness, force per a.
    pub kt: f64,
    /// Relaxation time of the tangential dashpot `4 kt tau_t` acting on sticking contacts, units of time; 0 = none.
    pub tau_t: f64,
    /// Rolling friction coefficient: the rolling spring force is limited to `mu_r (F_n + F_a)`; 0 = none.
    pub mu_r: f64,
    /// Rolling spring stiffness, force per a.
    pub kr: f64,
    /// Critical load `F_CL`: friction acts only while the normal spring force exceeds it
    /// (Seto, Mari, Morris & Denn, PRL 111, 218301 (2013)), force units; 0 = always.
    pub critical_load: f64,
}

impl Default for FrictionParams {
    fn default() -> Self {
        FrictionParams { mu: 0.0, mu_dynamic_ratio: 1.0, kt: 5e3, tau_t: 1e-3, mu_r: 0.0, kr: 5e3, critical_load: 0.0 }
    }
}

/// The contacts of a simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactParams {
    /// Contact model.
    pub model: ContactModel,
    /// Normal spring stiffness, force per a.
    pub kn: f64,
    /// Contact relaxation time of the `Lfdem` model: its normal dashpot factor is `4 kn tau`;
    /// 0 = the lubrication's `1/delta` instead. Units of time.
    pub tau: f64,
    /// Cohesive (pull-off) force `F_a`: a contact persists while `kn delta + F_a >= 0`,
    /// force units; 0 = none.
    pub cohesion: f64,
    /// Sliding and rolling friction.
    pub friction: FrictionParams,
}

impl Default for ContactParams {
    fn default() -> Self {
        ContactParams { model: ContactModel::Spring, kn: 1e4, tau: 1e-3, cohesion: 0.0, friction: FrictionParams::default() }
    }
}

impl ContactParams {
    /// True when contacts carry sliding or rolling friction.
    pub fn has_friction(&self) -> bool {
        self.model != ContactModel::None && (self.friction.mu > 0.0 || self.friction.mu_r > 0.0)
    }
}
