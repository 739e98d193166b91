//! The physics and solver settings of the force balance, resolved from a scene
//! ([`BalanceModel`]), what the balance imposes ([`Drive`]: a shear rate, or a shear stress
//! after Mari, Seto, Morris & Denn, PNAS 112, 15326 (2015)), and the imposed flow of simple
//! shear, `E_inf = gamma_dot (e_x e_y + e_y e_x)/2`, `Omega_inf = -gamma_dot e_z/2`.

use super::solver::SingleStorage;
use crate::contact::ContactLaw;
use crate::lubrication::StressletConvention;
use crate::onebody::OneBodyFactors;
use crate::repulsion::Repulsion;
use crate::scene::{ContactModel, ControlMode, FactorPrecision, Lubrication, Regularisation, Scene, SolverMethod};
use nalgebra::Matrix3;
use oobleck_geometry::Vec3;

/// Imposed rate of strain of simple shear in units of gamma_dot: `E = (e_x e_y + e_y e_x)/2`.
pub fn shear_rate_of_strain() -> Matrix3<f64> {
    Matrix3::new(0.0, 0.5, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0)
}

/// Imposed angular velocity of simple shear in units of gamma_dot: `Omega_inf = -e_z/2`.
pub fn shear_vorticity() -> Vec3 {
    Vec3::new(0.0, 0.0, -0.5)
}

/// The physics parameters of the balance, resolved from a scene.
#[derive(Clone, Debug)]
pub struct BalanceModel {
    /// Lubrication level (None: one-body only).
    pub lubrication: Lubrication,
    /// Gap regularisation and its gap `delta` (units of the pair's mean radius).
    pub regularisation: Regularisation,
    pub delta: f64,
    /// Lubrication range, gap in units of the pair's mean radius.
    pub xi_max: f64,
    /// Contact law (normal, cohesion, friction).
    pub contact: ContactLaw,
    /// Double-layer repulsion, when switched on.
    pub repulsion: Option<Repulsion>,
    /// What the solve imposes: the shear rate, or the shear stress.
    pub drive: Drive,
    /// One-body multipliers.
    pub one_body: OneBodyFactors,
    /// Unknowns per particle: 6 when anything couples to rotation, else 3.
    pub d: usize,
    /// Fill-reducing ordering of the Cholesky factorisation.
    pub ordering: super::ordering::FillOrdering,
    /// Reuse the last Cholesky factor as a conjugate-gradient preconditioner, refactorising
    /// only when CG needs more than `reuse_max_iter` iterations (0: factorise every solve).
    pub reuse_max_iter: usize,
    /// Relative residual at which a reused-factor CG solve is accepted.
    pub reuse_tol: f64,
    /// A reused-factor solve that needed more iterations than this makes the next solve
    /// refactorise (the factor has drifted too far from the matrix).
    pub refactor_after: usize,
    /// Precision of the preconditioner's factors ([`BalanceModel::single_storage`]).
    pub factor_precision: FactorPrecision,
    /// Direct factor, subdomain factors, or chosen by size.
    pub method: SolverMethod,
    /// Particles per subdomain, and the CG iterations a subdomain solve may take.
    pub subdomain_size: usize,
    pub subdomain_max_iter: usize,
    /// Layers of coupled particles added to each subdomain.
    pub subdomain_overlap: usize,
    /// Constant external force on each particle (e.g. two spheres pressed together), force
    /// units (`F0 = 6 pi eta0 a^2 gamma_dot` in rate units, else the scene's force unit);
    /// empty = none, else one per particle. Not set by any scene: a library input.
    pub external_force: Vec<Vec3>,
    /// How the pair stresslets are written (traceless, or the C++ LF-DEM code's way).
    pub stresslet_convention: StressletConvention,
    /// Split the stress by the source of the velocities, as the C++ LF-DEM code reports it
    /// ([`super::ForceBalance::stresslets_by_source`]), instead of by the force that carries it.
    pub split_by_source: bool,
}

/// Largest system (particles) that [`SolverMethod::Auto`] solves with a direct factor;
/// above it the subdomain preconditioner is used (the crossover measured in
/// BENCHMARKS.md, "Direct factor against subdomains").
pub const AUTO_DIRECT_MAX_PARTICLES: usize = 2000;

impl BalanceModel {
    /// How the factors of the direct solver (`subdomains` false) or of the subdomain
    /// preconditioner are kept: `None` in double precision, else factorised in single
    /// precision and stored as returned. `auto` stores subdomain factors in bfloat16 and a
    /// direct factor in f32 (BENCHMARKS.md, "Memory traffic at large N"): a subdomain's f32 values
    /// are transient, so bfloat16 cuts memory and the traffic of the bandwidth-bound
    /// solves at large N; a direct factor would hold both copies during each
    /// factorisation (a higher peak), and at N = 500 it is in cache, where the widening
    /// costs instructions and saves nothing.
    pub fn single_storage(&self, subdomains: bool) -> Option<SingleStorage> {
        match self.factor_precision {
            FactorPrecision::Double => None,
            FactorPrecision::Single => Some(SingleStorage::F32),
            FactorPrecision::Bfloat16 => Some(SingleStorage::Bf16),
            FactorPrecision::Auto => Some(if subdomains { SingleStorage::Bf16 } else { SingleStorage::F32 }),
        }
    }

    /// Resolve a scene for a packing at volume fraction `phi`.
    pub fn new(scene: &Scene, phi: f64) -> Self {
        BalanceModel {
            lubrication: scene.hydro.lubrication,
            regularisation: scene.hydro.regularisation,
            delta: scene.hydro.delta,
            xi_max: scene.hydro.xi_max,
            contact: ContactLaw::new(scene),
            repulsion: (scene.repulsion.force > 0.0)
                .then_some(Repulsion { force: scene.repulsion.force, debye_length: scene.repulsion.debye_length }),
            drive: match scene.control.mode {
                ControlMode::Rate => Drive::Rate(scene.control.shear_rate),
                ControlMode::Stress => Drive::Stress(scene.control.stress),
            },
            one_body: OneBodyFactors::new(&scene.hydro, phi),
            d: if scene.needs_rotation() { 6 } else { 3 },
            ordering: scene.solver.ordering,
            reuse_max_iter: scene.solver.reuse_max_iter,
            reuse_tol: scene.solver.reuse_tol,
            refactor_after: scene.solver.refactor_after,
            factor_precision: scene.solver.factor_precision,
            // Brownian forces are drawn through the whole factor: `auto` means direct then
            method: match (scene.solver.method, scene.thermal_energy()) {
                (SolverMethod::Auto, Some(_)) => SolverMethod::Direct,
                (m, _) => m,
            },
            subdomain_size: scene.solver.subdomain_size,
            subdomain_max_iter: scene.solver.subdomain_max_iter,
            subdomain_overlap: scene.solver.subdomain_overlap,
            external_force: Vec::new(),
            stresslet_convention: if scene.contact.model == ContactModel::Lfdem {
                StressletConvention::Lfdem
            } else {
                StressletConvention::Traceless
            },
            split_by_source: scene.contact.model == ContactModel::Lfdem,
        }
    }

    /// The regularised gap at which the near-field forms are evaluated.
    #[inline]
    pub fn effective_gap(&self, xi: f64) -> f64 {
        match self.regularisation {
            Regularisation::Shift => xi.max(0.0) + self.delta,
            Regularisation::Cutoff => xi.max(self.delta),
        }
    }

    /// Largest centre distance at which a pair interacts: lubrication, a stretched
    /// cohesive contact, or repulsion.
    #[inline]
    pub fn interaction_range(&self, a_p: f64, a_q: f64) -> f64 {
        let mut range = a_p + a_q + self.contact.reach();
        if self.lubrication != Lubrication::None {
            range = range.max(0.5 * (a_p + a_q) * (2.0 + self.xi_max));
        }
        if let Some(rep) = &self.repulsion {
            range = range.max(a_p + a_q + rep.cutoff_gap());
        }
        range
    }
}

/// What a force balance imposes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Drive {
    /// The shear rate, in the unit system's rate unit.
    Rate(f64),
    /// The total shear stress sigma_xy, in the unit system's stress unit `F/(6 pi a^2)`.
    Stress(f64),
}

impl Drive {
    /// +1 for a forward drive, -1 for a reversed one.
    pub fn direction(&self) -> f64 {
        match self {
            Drive::Rate(x) | Drive::Stress(x) => {
                if *x < 0.0 {
                    -1.0
                } else {
                    1.0
                }
            }
        }
    }
}
