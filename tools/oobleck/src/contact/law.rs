//! The contact law of a scene and the forces of one contact.
//!
//! Normal: a spring `F_n = kn delta` along `n` on q (Mari et al. 2014, eq. 8), with the
//! normal dashpot of the `spring-dashpot` model. Cohesion (pull-off force `F_a`): once
//! formed, a contact persists while `kn delta + F_a >= 0`, so the spring may pull with up
//! to `F_a` before the spheres come apart, and friction sees the load `F_n + F_a`.
//! Tangential: a spring `F_t = -kt xi` on q with the Coulomb limit: a sticking contact
//! starts to slide when `kt |xi| > mu (F_n + F_a)`, a sliding one keeps sliding while
//! `kt |xi| > mu_d (F_n + F_a)`, and a sliding contact's stretch is held at
//! `|xi| = mu_d (F_n + F_a) / kt` (Mari et al. 2014, eq. 10). Sticking contacts also carry
//! a tangential dashpot `4 kt tau_t` on the sliding velocity. Rolling: a spring
//! `F_r = -kr psi` limited by `mu_r (F_n + F_a)`, acting as the couple `a_pq n x F_r` on p
//! and its opposite on q (Luding 2008). Critical load (Seto et al. 2013): friction
//! acts only while `kn delta > F_CL`; below it the contact is frictionless and its
//! stretches are dropped.

use super::geometry::ContactGeometry;
use super::history::{ContactHistory, ContactState};
use super::kinematics::{self, PairMotion};
use super::normal::{dashpot_coefficient, DASHPOT_KN_TAU_FACTOR};
use crate::scene::{ContactModel, Scene};
use crate::Vec3;

/// Relative tolerance of the Coulomb test of a sliding contact, whose stretch was set to the
/// limit (up to round-off) at the end of the last step.
const COULOMB_TOLERANCE: f64 = 1e-12;

/// Friction parameters (forces in the scene's force unit, stiffnesses per a).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Friction {
    /// Tangential stiffness.
    pub kt: f64,
    /// Tangential dashpot coefficient of sticking contacts, `4 kt tau_t`, units of 6 pi eta a.
    pub gamma_t: f64,
    /// Relaxation time of the tangential dashpot.
    pub tau_t: f64,
    /// Static and dynamic friction coefficients.
    pub mu_static: f64,
    pub mu_dynamic: f64,
    /// Rolling friction coefficient (0: no rolling friction) and rolling stiffness.
    pub mu_rolling: f64,
    pub kr: f64,
    /// Critical load (0: always frictional).
    pub critical_load: f64,
}

/// The contact law resolved from a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLaw {
    /// Contact model.
    pub model: ContactModel,
    /// Normal stiffness, force per a.
    pub kn: f64,
    /// Normal dashpot coefficient (spring-dashpot model, else 0), units of 6 pi eta a.
    pub gamma_n: f64,
    /// Contact relaxation time of the spring-dashpot model.
    pub tau: f64,
    /// Cohesive pull-off force (0: none).
    pub cohesion: f64,
    /// Friction, when the scene has any.
    pub friction: Option<Friction>,
}

/// The forces of one contact at one configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactForce {
    /// Where the spheres touch.
    pub geometry: ContactGeometry,
    /// Normal spring force on q along n (negative: a cohesive contact pulling).
    pub normal: f64,
    /// Tangential spring (or sliding) force on q; the force on p is its opposite.
    pub tangential: Vec3,
    /// Rolling spring force "on p": the couple `a_pq n x F_r` acts on p, its opposite on q.
    pub rolling: Vec3,
    /// Normal dashpot coefficient (0 unless spring-dashpot), units of 6 pi eta a.
    pub gamma_n: f64,
    /// Tangential dashpot coefficient (sticking contacts only), units of 6 pi eta a.
    pub gamma_t: f64,
    /// Frictionless, sticking or sliding.
    pub state: ContactState,
}

impl ContactForce {
    /// The velocity-independent force on q (spring, sliding), force units.
    pub fn static_force_on_q(&self) -> Vec3 {
        self.geometry.n * self.normal + self.tangential
    }
    /// The velocity-independent torque on p, force units times a.
    pub fn torque_on_p(&self) -> Vec3 {
        let g = &self.geometry;
        -g.n.cross(&self.tangential) * g.lever_p + g.n.cross(&self.rolling) * g.reduced_radius
    }
    /// The velocity-independent torque on q, force units times a.
    pub fn torque_on_q(&self) -> Vec3 {
        let g = &self.geometry;
        -g.n.cross(&self.tangential) * g.lever_q - g.n.cross(&self.rolling) * g.reduced_radius
    }
}

impl ContactLaw {
    /// The law of a scene.
    pub fn new(scene: &Scene) -> Self {
        let c = &scene.contact;
        let f = &scene.friction;
        ContactLaw {
            model: c.model,
            kn: c.kn,
            gamma_n: if c.model == ContactModel::SpringDashpot { dashpot_coefficient(c.kn, c.tau) } else { 0.0 },
            tau: c.tau,
            cohesion: c.cohesion,
            friction: scene.has_friction().then(|| Friction {
                kt: f.kt,
                gamma_t: DASHPOT_KN_TAU_FACTOR * f.kt * f.tau_t,
                tau_t: f.tau_t,
                mu_static: f.mu,
                mu_dynamic: f.mu * f.mu_dynamic_ratio,
                mu_rolling: f.mu_r,
                kr: f.kr,
                critical_load: f.critical_load,
            }),
        }
    }

    /// The law with other spring stiffnesses (the dashpots keep their relaxation times).
    pub fn with_stiffness(&self, kn: f64, kt: f64) -> ContactLaw {
        let mut law = *self;
        law.kn = kn;
        if law.gamma_n > 0.0 {
            law.gamma_n = dashpot_coefficient(kn, law.tau);
        }
        if let Some(f) = law.friction.as_mut() {
            f.kt = kt;
            f.gamma_t = DASHPOT_KN_TAU_FACTOR * kt * f.tau_t;
        }
        law
    }

    /// The tangential stiffness (0 without friction).
    pub fn kt(&self) -> f64 {
        self.friction.map_or(0.0, |f| f.kt)
    }

    /// True when contacts carry a history (friction or cohesion).
    pub fn tracks_history(&self) -> bool {
        self.friction.is_some() || self.cohesion > 0.0
    }

    /// How far apart (gap `-delta`, units of a) a formed cohesive contact can be stretched.
    pub fn reach(&self) -> f64 {
        if self.model == ContactModel::None {
            0.0
        } else {
            self.cohesion / self.kn
        }
    }

    /// Whether a pair with this overlap is in contact, given whether it was at the end of the last step.
    pub fn in_contact(&self, overlap: f64, was_in_contact: bool) -> bool {
        self.model != ContactModel::None && (overlap > 0.0 || (was_in_contact && self.kn * overlap + self.cohesion >= 0.0))
    }

    /// The load that friction sees, `kn delta + F_a`.
    #[inline]
    fn load(&self, overlap: f64) -> f64 {
        (self.kn * overlap + self.cohesion).max(0.0)
    }

    /// True when friction acts at this overlap (there is friction, and the normal spring
    /// force is above the critical load).
    pub fn is_frictional(&self, overlap: f64) -> bool {
        match &self.friction {
            Some(f) => f.critical_load == 0.0 || self.kn * overlap > f.critical_load,
            None => false,
        }
    }

    /// The forces of a contact with geometry `g` and history `h` (None: no history kept).
    pub fn evaluate(&self, g: &ContactGeometry, h: Option<&ContactHistory>) -> ContactForce {
        let mut cf = ContactForce {
            geometry: *g,
            normal: self.kn * g.overlap,
            tangential: Vec3::zeros(),
            rolling: Vec3::zeros(),
            gamma_n: self.gamma_n,
            gamma_t: 0.0,
            state: ContactState::Frictionless,
        };
        if let (Some(f), Some(h), true) = (&self.friction, h, self.is_frictional(g.overlap)) {
            let load = self.load(g.overlap);
            let xi = h.stretch.norm();
            let sliding = xi > 0.0
                && (f.kt * xi > f.mu_static * load || (h.state == ContactState::Sliding && f.kt * xi >= f.mu_dynamic * load * (1.0 - COULOMB_TOLERANCE)));
            if sliding {
                cf.state = ContactState::Sliding;
                cf.tangential = -h.stretch * (f.mu_dynamic * load / xi);
            } else {
                cf.state = ContactState::Sticking;
                cf.tangential = -h.stretch * f.kt;
                cf.gamma_t = f.gamma_t;
            }
            if f.mu_rolling > 0.0 {
                let psi = h.roll.norm();
                let rlimit = f.mu_rolling * load;
                cf.rolling = if f.kr * psi > rlimit { -h.roll * (rlimit / psi) } else { -h.roll * f.kr };
            }
        }
        cf
    }

    /// The history at the end of a step of length `dt`: integrate the sliding and rolling
    /// velocities `m` (at the start geometry `g0`), turn the stretches into the end
    /// geometry `g1` (`spin`: the pair's mean total angular velocity, for the twist), and
    /// apply the Coulomb limits at the end load. None when the contact has opened.
    pub fn advance(&self, h: &ContactHistory, g0: &ContactGeometry, g1: &ContactGeometry, m: &PairMotion, spin: &Vec3, dt: f64) -> Option<ContactHistory> {
        if !self.in_contact(g1.overlap, true) {
            return None;
        }
        let Some(f) = &self.friction else {
            return Some(ContactHistory::default());
        };
        if !self.is_frictional(g1.overlap) {
            return Some(ContactHistory::default());
        }
        let was = if self.is_frictional(g0.overlap) { *h } else { ContactHistory::default() };
        let mut stretch = was.stretch + kinematics::sliding_velocity(g0, m) * dt;
        let mut roll = was.roll;
        if f.mu_rolling > 0.0 {
            roll += kinematics::rolling_velocity(g0, m) * dt;
        }
        let twist = 0.5 * spin.dot(&(g0.n + g1.n)) * dt;
        stretch = super::history::carry(&stretch, &g0.n, &g1.n, twist);
        roll = super::history::carry(&roll, &g0.n, &g1.n, twist);
        let load = self.load(g1.overlap);
        let xi = stretch.norm();
        let limit = if was.state == ContactState::Sliding { f.mu_dynamic } else { f.mu_static } * load;
        let state = if f.kt * xi > limit {
            let cap = f.mu_dynamic * load / f.kt;
            stretch *= if xi > 0.0 { cap / xi } else { 0.0 };
            ContactState::Sliding
        } else {
            ContactState::Sticking
        };
        if f.mu_rolling > 0.0 {
            let psi = roll.norm();
            let cap = f.mu_rolling * load / f.kr;
            if psi > cap {
                roll *= cap / psi;
            }
        }
        Some(ContactHistory { stretch, roll, state })
    }
}
