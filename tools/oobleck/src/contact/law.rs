//! The contact law of a simulation and the forces of one contact.
//!
//! Normal: a spring `F_n = kn delta` along `n` on q (Mari et al. 2014, eq. 8). In the
//! `lfdem` model (the C++ LF-DEM code's, [`super::lfdem`]) the springs are per unit mean
//! radius of the pair (`kn (a_p + a_q)/2`, likewise kt and kr), the lever arms are the
//! radii, and a dashpot with the pair's zero-gap lubrication blocks acts in contact. Cohesion (pull-off force `F_a`): once
//! formed, a contact persists while `kn delta + F_a >= 0`, so the spring may pull with up
//! to `F_a` before the spheres come apart, and friction sees the load `F_n + F_a`.
//! Tangential: a spring `F_t = -kt xi` on q with the Coulomb limit: a sticking contact
//! starts to slide when `kt |xi| > mu (F_n + F_a)`, a sliding one keeps sliding while
//! `kt |xi| > mu_d (F_n + F_a)`, and a sliding contact's stretch is held at
//! `|xi| = mu_d (F_n + F_a) / kt` (Mari et al. 2014, eq. 10). Sticking contacts also carry
//! a tangential dashpot `4 kt tau_t` on the sliding velocity (and, with implicit springs,
//! `kt implicit_time`: [`ContactLaw::implicit_time`]). Rolling: a spring
//! `F_r = -kr psi` limited by `mu_r (F_n + F_a)`, acting as the couple `a_pq n x F_r` on p
//! and its opposite on q (Luding 2008). Critical load (Seto et al. 2013): friction
//! acts only while `kn delta > F_CL`; below it the contact is frictionless and its
//! stretches are dropped. A contact that turns frictional within a step (it touches, or
//! its load crosses the critical load) starts its springs from rest at that instant, the
//! normal force taken linear over the step ([`ContactLaw::frictional_span`]); the `lfdem`
//! model keeps the C++ code's convention (from the end of the step a new contact formed in,
//! over the whole step for one crossing the critical load).

use super::geometry::ContactGeometry;
use super::history::{ContactHistory, ContactState};
use super::kinematics::{self, PairMotion};
use super::lfdem::LfdemDashpot;
use super::normal::DASHPOT_KN_TAU_FACTOR;
use super::params::{ContactModel, ContactParams};
use crate::lubrication::PairResistance;
use crate::lubrication::{Lubrication, LubricationParams};
use oobleck_geometry::Vec3;

/// Relative tolerance of the Coulomb test of a sliding contact, whose stretch was set to the
/// limit (up to round-off) at the end of the last step.
const COULOMB_TOLERANCE: f64 = 1e-12;

/// The friction of the law, resolved from [`super::FrictionParams`] (forces in the force
/// unit of the simulation, stiffnesses per a).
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

/// The contact law resolved from [`ContactParams`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLaw {
    /// The time over which the springs of sticking contacts act implicitly, units of time
    /// (0: explicitly). Over a step `dt` a sticking spring's force changes by `-kt v_s dt`
    /// with the sliding velocity `v_s` of the step; counting that change in the force
    /// balance (the linearised backward Euler step of the spring) is a tangential dashpot
    /// `kt implicit_time` beside the contact's own, set by the integrator to its step
    /// ([`crate::integrate::StepParams::implicit_springs`]). It removes the springs'
    /// stability limit of explicit steps (twice their relaxation time against the dashpot
    /// and lubrication that damp them), which in stiff scenes sets the step.
    pub implicit_time: f64,
    /// Contact model.
    pub model: ContactModel,
    /// Normal stiffness, force per a (`lfdem`: per a and per unit mean radius of the pair).
    pub kn: f64,
    /// Contact relaxation time of the `lfdem` dashpot, units of time (`<= 0`: `1/delta`).
    pub tau: f64,
    /// The `lfdem` model's in-contact dashpot (None for the other models).
    pub lfdem: Option<LfdemDashpot>,
    /// Cohesive pull-off force (0: none).
    pub cohesion: f64,
    /// Friction, when the contacts have any.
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
    /// Tangential dashpot coefficient (sticking contacts only), units of 6 pi eta a.
    pub gamma_t: f64,
    /// Frictionless, sticking or sliding.
    pub state: ContactState,
    /// The `lfdem` model's dashpot of this pair (its A, B, C blocks), set by the force balance.
    pub dashpot: Option<PairResistance>,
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
    /// The law of the contacts `c`; the `Lfdem` model's dashpot takes the pair lubrication
    /// `lubrication` at zero gap.
    pub fn new(c: &ContactParams, lubrication: &LubricationParams) -> Self {
        let f = &c.friction;
        let lfdem_tangential = lubrication.level == Lubrication::Tangential || c.has_friction();
        ContactLaw {
            implicit_time: 0.0,
            model: c.model,
            kn: c.kn,
            tau: c.tau,
            lfdem: (c.model == ContactModel::Lfdem).then(|| LfdemDashpot::new(c.kn, c.tau, lubrication.delta, lfdem_tangential)),
            cohesion: c.cohesion,
            friction: c.has_friction().then(|| Friction {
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
        law.lfdem = law.lfdem.map(|d| d.with_kn(kn, law.tau));
        if let Some(f) = law.friction.as_mut() {
            f.kt = kt;
            f.gamma_t = DASHPOT_KN_TAU_FACTOR * kt * f.tau_t;
        }
        law
    }

    /// The geometry of a pair at separation `r_vec = x_q - x_p` (radii `a_p`, `a_q`, units of
    /// a), with the lever arms of the model: to the middle of the overlap, or the radii in
    /// the `lfdem` model (`Contact.cpp`, `addUpForceTorque`: `a0 n x F`).
    pub fn geometry(&self, r_vec: &Vec3, a_p: f64, a_q: f64) -> ContactGeometry {
        let mut g = ContactGeometry::new(r_vec, a_p, a_q);
        if self.model == ContactModel::Lfdem {
            g.lever_p = a_p;
            g.lever_q = a_q;
        }
        g
    }

    /// Factor of the spring stiffnesses for a pair of radii `a_p`, `a_q` (units of a): 1, or
    /// the pair's mean radius in the `lfdem` model.
    #[inline]
    pub fn stiffness_scale_of(&self, a_p: f64, a_q: f64) -> f64 {
        if self.model == ContactModel::Lfdem {
            0.5 * (a_p + a_q)
        } else {
            1.0
        }
    }

    /// [`ContactLaw::stiffness_scale_of`] for a pair with geometry `g` (`a_p + a_q = r + overlap`).
    #[inline]
    pub fn stiffness_scale(&self, g: &ContactGeometry) -> f64 {
        self.stiffness_scale_of(0.5 * (g.r + g.overlap), 0.5 * (g.r + g.overlap))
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

    /// Whether a pair with geometry `g` is in contact, given whether it was at the end of the last step.
    pub fn in_contact(&self, g: &ContactGeometry, was_in_contact: bool) -> bool {
        self.model != ContactModel::None && (g.overlap > 0.0 || (was_in_contact && self.normal_force(g) + self.cohesion >= 0.0))
    }

    /// The normal spring force `kn delta` (times the stiffness scale), force units.
    #[inline]
    pub fn normal_force(&self, g: &ContactGeometry) -> f64 {
        self.kn * self.stiffness_scale(g) * g.overlap
    }

    /// The load that friction sees, `kn delta + F_a`.
    #[inline]
    fn load(&self, g: &ContactGeometry) -> f64 {
        (self.normal_force(g) + self.cohesion).max(0.0)
    }

    /// True when friction acts at this geometry (there is friction, and the normal spring
    /// force is above the critical load).
    pub fn is_frictional(&self, g: &ContactGeometry) -> bool {
        match &self.friction {
            Some(f) => f.critical_load == 0.0 || self.normal_force(g) > f.critical_load,
            None => false,
        }
    }

    /// The forces of a contact with geometry `g` and history `h` (None: no history kept).
    pub fn evaluate(&self, g: &ContactGeometry, h: Option<&ContactHistory>) -> ContactForce {
        let mut cf = ContactForce {
            geometry: *g,
            normal: self.normal_force(g),
            tangential: Vec3::zeros(),
            rolling: Vec3::zeros(),
            gamma_t: 0.0,
            state: ContactState::Frictionless,
            dashpot: None,
        };
        if let (Some(f), Some(h), true) = (&self.friction, h, self.is_frictional(g)) {
            let scale = self.stiffness_scale(g);
            let (kt, kr) = (f.kt * scale, f.kr * scale);
            let load = self.load(g);
            let xi = h.stretch.norm();
            let sliding = xi > 0.0
                && (kt * xi > f.mu_static * load
                    || (h.state == ContactState::Sliding && kt * xi >= f.mu_dynamic * load * (1.0 - COULOMB_TOLERANCE)));
            if sliding {
                cf.state = ContactState::Sliding;
                cf.tangential = -h.stretch * (f.mu_dynamic * load / xi);
            } else {
                cf.state = ContactState::Sticking;
                cf.tangential = -h.stretch * kt;
                cf.gamma_t = f.gamma_t + kt * self.implicit_time;
            }
            if f.mu_rolling > 0.0 {
                let psi = h.roll.norm();
                let rlimit = f.mu_rolling * load;
                cf.rolling = if kr * psi > rlimit { -h.roll * (rlimit / psi) } else { -h.roll * kr };
            }
        }
        cf
    }

    /// The history at the end of a step of length `dt`: integrate the sliding and rolling
    /// velocities `m` (at the start geometry `g0`), turn the stretches into the end
    /// geometry `g1` (`spin`: the pair's mean total angular velocity, for the twist), and
    /// apply the Coulomb limits at the end load. None when the contact has opened. A
    /// contact that turns frictional within the step (its load crossing the critical load)
    /// starts its springs from rest at the crossing ([`ContactLaw::frictional_span`]).
    pub fn advance(
        &self,
        h: &ContactHistory,
        g0: &ContactGeometry,
        g1: &ContactGeometry,
        m: &PairMotion,
        spin: &Vec3,
        dt: f64,
    ) -> Option<ContactHistory> {
        self.step_history(Some(h), g0, g1, m, spin, dt)
    }

    /// The history at the end of a step of length `dt` of a pair that touches within it (it
    /// was apart at the start geometry `g0`, the other arguments as in
    /// [`ContactLaw::advance`]); None when it is still apart at `g1`. Its springs start from
    /// rest when the spheres touch ([`ContactLaw::frictional_span`]); in the `lfdem` model,
    /// as in the C++ LF-DEM code, at the end of the step.
    pub fn form(&self, g0: &ContactGeometry, g1: &ContactGeometry, m: &PairMotion, spin: &Vec3, dt: f64) -> Option<ContactHistory> {
        self.step_history(None, g0, g1, m, spin, dt)
    }

    /// The history at the end of a step of a pair with history `h` at its start (None: it
    /// was apart): [`ContactLaw::advance`], or [`ContactLaw::form`] when `h` is None; the
    /// springs' update of both.
    pub fn step_history(
        &self,
        h: Option<&ContactHistory>,
        g0: &ContactGeometry,
        g1: &ContactGeometry,
        m: &PairMotion,
        spin: &Vec3,
        dt: f64,
    ) -> Option<ContactHistory> {
        if !self.in_contact(g1, h.is_some()) {
            return None;
        }
        if h.is_none() && self.model == ContactModel::Lfdem {
            return Some(ContactHistory::default());
        }
        let Some(f) = &self.friction else {
            return Some(ContactHistory::default());
        };
        if !self.is_frictional(g1) {
            return Some(ContactHistory::default());
        }
        let scale = self.stiffness_scale(g1);
        let (kt, kr) = (f.kt * scale, f.kr * scale);
        let carried = self.carried(h, g0);
        let gathering = self.span_after(carried.is_some(), g0, g1) * dt;
        let was = carried.copied().unwrap_or_default();
        let mut stretch = was.stretch + kinematics::sliding_velocity(g0, m) * gathering;
        let mut roll = was.roll;
        if f.mu_rolling > 0.0 {
            roll += kinematics::rolling_velocity(g0, m) * gathering;
        }
        let twist = 0.5 * spin.dot(&(g0.n + g1.n)) * dt;
        stretch = super::history::carry(&stretch, &g0.n, &g1.n, twist);
        roll = super::history::carry(&roll, &g0.n, &g1.n, twist);
        let load = self.load(g1);
        let xi = stretch.norm();
        let limit = if was.state == ContactState::Sliding { f.mu_dynamic } else { f.mu_static } * load;
        let state = if kt * xi > limit {
            let cap = f.mu_dynamic * load / kt;
            stretch *= if xi > 0.0 { cap / xi } else { 0.0 };
            ContactState::Sliding
        } else {
            ContactState::Sticking
        };
        if f.mu_rolling > 0.0 {
            let psi = roll.norm();
            let cap = f.mu_rolling * load / kr;
            if psi > cap {
                roll *= cap / psi;
            }
        }
        Some(ContactHistory { stretch, roll, state })
    }

    /// The part of a step from `g0` to `g1` over which a contact frictional at `g1` gathers
    /// stretch: 1 when it was frictional at the start (history `h`), else the part after its
    /// normal force, taken linear over the step, crosses the critical load (zero without
    /// one, the touching of a pair that was apart: `h` None). The `lfdem` model counts the
    /// whole step, as the C++ LF-DEM code does for a contact that crosses the critical load.
    pub fn frictional_span(&self, h: Option<&ContactHistory>, g0: &ContactGeometry, g1: &ContactGeometry) -> f64 {
        self.span_after(self.carried(h, g0).is_some(), g0, g1)
    }

    /// The history `h` a contact carries into the springs' update of a step from `g0`: its
    /// own when it was frictional at the start, None when it formed within the step or was
    /// below the critical load (its springs start from rest).
    fn carried<'h>(&self, h: Option<&'h ContactHistory>, g0: &ContactGeometry) -> Option<&'h ContactHistory> {
        h.filter(|_| self.is_frictional(g0))
    }

    /// [`ContactLaw::frictional_span`] of a contact that carries its history into the step
    /// (`carried`) or starts from rest.
    fn span_after(&self, carried: bool, g0: &ContactGeometry, g1: &ContactGeometry) -> f64 {
        let Some(f) = &self.friction else { return 1.0 };
        if self.model == ContactModel::Lfdem || carried {
            return 1.0;
        }
        let (f0, f1) = (self.normal_force(g0), self.normal_force(g1));
        if f0 >= f.critical_load || f1 <= f0 {
            1.0
        } else {
            ((f1 - f.critical_load) / (f1 - f0)).clamp(0.0, 1.0)
        }
    }
}
