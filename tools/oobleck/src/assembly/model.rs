//! The physics and solver settings of the force balance, resolved from a scene
//! ([`BalanceModel`]), what the balance imposes ([`Drive`]: a shear rate, or a shear stress
//! after Mari, Seto, Morris & Denn, PNAS 112, 15326 (2015)), and the imposed flow of simple
//! shear, `E_inf = gamma_dot (e_x e_y + e_y e_x)/2`, `Omega_inf = -gamma_dot e_z/2`.

use super::solver::SingleStorage;
use crate::contact::ContactLaw;
use crate::lubrication::StressletConvention;
use crate::onebody::OneBodyFactors;
use crate::repulsion::Repulsion;
use crate::scene::{ContactModel, ControlMode, Lubrication, Regularisation, Scene};
use nalgebra::Matrix3;
use oobleck_geometry::Vec3;
use serde::{Deserialize, Serialize};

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
    /// How the system is solved.
    pub solver: SolverParams,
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

/// Default `solver.reuse_tol`: the relative residual `|b - R x| / |b|` at which CG stops.
/// Against 1e-4 (the default before) and 1e-6 it moves every paired error of the accuracy
/// report by under 1 % of the statistical error (N = 500, three scenes; N = 8000; N = 2000
/// over strain 0.5), and it halves the CG iterations of the subdomain solver at large N
/// (BENCHMARKS.md, "The CG tolerance at large N").
pub const DEFAULT_REUSE_TOL: f64 = 3e-4;

/// Precision of the Cholesky factor used as CG preconditioner.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FactorPrecision {
    /// f64 factor.
    Double,
    /// f32 factor, refined by CG in f64 (falls back to f64 when the f32 factorisation fails).
    Single,
    /// f32 factorisation stored in bfloat16 for the triangular solves (supernodal factors;
    /// simplicial ones, of small systems, stay f32), refined by CG in f64 like `Single`.
    Bfloat16,
    /// `Bfloat16` for subdomain factors, `Single` for a direct factor
    /// ([`BalanceModel::single_storage`]).
    Auto,
}

/// How the resistance system is solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolverMethod {
    /// `direct` up to [`AUTO_DIRECT_MAX_PARTICLES`] particles, `subdomains` above.
    Auto,
    /// A sparse Cholesky factor of the whole matrix (reused as CG preconditioner).
    Direct,
    /// CG preconditioned by Cholesky factors of subdomains of `subdomain_size` particles.
    Subdomains,
}

/// How the resistance system is solved: the `[solver]` settings of a scene (meanings,
/// ranges and defaults in `oobleck::scene::settings`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverParams {
    /// Fill-reducing ordering of the sparse Cholesky factorisation.
    pub ordering: super::ordering::FillOrdering,
    /// Reuse the last Cholesky factor as a conjugate-gradient preconditioner while CG
    /// converges within this many iterations; 0 factorises at every solve.
    pub reuse_max_iter: usize,
    /// Relative residual |b - R x| / |b| accepted from a reused-factor CG solve.
    pub reuse_tol: f64,
    /// A reused-factor solve needing more CG iterations than this triggers a fresh
    /// factorisation at the next solve.
    pub refactor_after: usize,
    /// Precision of the factor when factor reuse is on (`solver.factor_precision`).
    pub factor_precision: FactorPrecision,
    /// How the system is solved (`solver.method`).
    pub method: SolverMethod,
    /// Particles per subdomain of the `subdomains` method.
    pub subdomain_size: usize,
    /// CG iterations allowed to a `subdomains` solve with fresh factors.
    pub subdomain_max_iter: usize,
    /// Layers of coupled particles added to each subdomain (overlapping subdomains).
    pub subdomain_overlap: usize,
}

impl Default for SolverParams {
    fn default() -> Self {
        SolverParams {
            ordering: super::ordering::FillOrdering::Metis,
            reuse_max_iter: 20,
            reuse_tol: DEFAULT_REUSE_TOL,
            refactor_after: 5,
            factor_precision: FactorPrecision::Auto,
            method: SolverMethod::Auto,
            subdomain_size: 250,
            subdomain_max_iter: 500,
            subdomain_overlap: 0,
        }
    }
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
        match self.solver.factor_precision {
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
            // Brownian forces are drawn through the whole factor: `auto` means direct then
            solver: SolverParams {
                method: match (scene.solver.method, scene.thermal_energy()) {
                    (SolverMethod::Auto, Some(_)) => SolverMethod::Direct,
                    (m, _) => m,
                },
                ..scene.solver.clone()
            },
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
