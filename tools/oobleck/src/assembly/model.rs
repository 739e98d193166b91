//! The physics and solver settings of the force balance: its parameters ([`ModelParams`])
//! and the model resolved from them for a packing ([`BalanceModel`]), what the balance imposes ([`Drive`]: a shear rate, or a shear stress
//! after Mari, Seto, Morris & Denn, PNAS 112, 15326 (2015)), and the imposed flow
//! ([`crate::flow`]).

use super::fixed::FixedParticles;
use super::solver::Precision;
use crate::brownian::BrownianParams;
use crate::contact::{ContactLaw, ContactModel, ContactParams};
use crate::flow::{FlowParams, ImposedFlow};
use crate::lubrication::{Lubrication, LubricationParams, StressletConvention};
use crate::onebody::{OneBodyFactors, OneBodyParams};
use crate::repulsion::Repulsion;
use oobleck_geometry::Vec3;
use serde::{Deserialize, Serialize};

/// The forces that act in a force balance and how it is solved.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModelParams {
    /// Pair lubrication.
    pub lubrication: LubricationParams,
    /// One-body resistance.
    pub one_body: OneBodyParams,
    /// Contacts: springs, dashpots, cohesion, friction.
    pub contact: ContactParams,
    /// Double-layer repulsion; `None`: none.
    pub repulsion: Option<Repulsion>,
    /// What the balance imposes at the start: the shear rate, or the shear stress.
    pub drive: Drive,
    /// How the resistance system is solved.
    pub solver: SolverParams,
    /// Brownian forces; `None`: none.
    pub brownian: Option<BrownianParams>,
    /// The imposed flow.
    pub flow: FlowParams,
}

impl ModelParams {
    /// True when anything couples to particle rotation (log terms of the lubrication,
    /// friction), so the solve needs 6 unknowns per particle instead of 3.
    pub fn needs_rotation(&self) -> bool {
        self.lubrication.level.has_log_terms() || self.contact.has_friction()
    }
}

/// The physics of the balance, resolved from [`ModelParams`] for a packing.
#[derive(Clone, Debug)]
pub struct BalanceModel {
    /// The imposed flow, per unit rate.
    pub flow: ImposedFlow,
    /// Pair lubrication (level `None`: one-body only).
    pub lubrication: LubricationParams,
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
    /// units (`F0 = 6 pi eta0 a^2 gamma_dot` in rate units, else the unit system's force unit);
    /// empty = none, else one per particle. Not in [`ModelParams`]: a library input.
    pub external_force: Vec<Vec3>,
    /// Particles whose motion is prescribed (walls; [`super::fixed`]); none by default. Not
    /// in [`ModelParams`]: a property of the packing.
    pub fixed: FixedParticles,
    /// How the pair stresslets are written (traceless, or the C++ LF-DEM code's way).
    pub stresslet_convention: StressletConvention,
    /// Split the stress by the source of the velocities, as the C++ LF-DEM code reports it
    /// ([`super::ForceBalance::stresslets_by_source`]), instead of by the force that carries it.
    pub split_by_source: bool,
}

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
    /// ([`BalanceModel::factor_storage`]).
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

/// How the resistance system is solved (the `[solver]` table of a scene, whose settings
/// table states each field's meaning and range).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverParams {
    /// Fill-reducing ordering of the sparse Cholesky factorisation.
    pub ordering: super::ordering::FillOrdering,
    /// Reuse the last Cholesky factor as a conjugate-gradient preconditioner while CG
    /// converges within this many iterations; 0 factorises at every solve.
    pub reuse_max_iter: usize,
    /// Relative residual |b - R x| / |b| accepted from a reused-factor CG solve; `None`:
    /// the calibrated tolerance of the system ([`crate::calibration::for_system`]), which
    /// [`super::ForceBalance::new`] resolves.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reuse_tol: Option<f64>,
    /// A reused-factor solve needing more CG iterations than this triggers a fresh
    /// factorisation at the next solve.
    pub refactor_after: usize,
    /// Direct factor: when the CG iterations of the reused-factor solves since the last
    /// factorisation add up to more than this, the next solve factorises afresh (0 = no
    /// budget: `refactor_after` decides). When set it replaces `refactor_after` for the
    /// direct factor (the subdomain factors keep `refactor_after`). A factorisation costs
    /// about as much as 40 CG iterations at N = 500, with or without rotations
    /// (BENCHMARKS.md, "Error-controlled steps"): the budget refactorises once the
    /// iterations spent reach about that cost (the rule of renting against buying), and
    /// so suits both a frictionless factor, which stays good for many steps, and a
    /// frictional one, which stick-slip changes age within a few.
    pub refactor_budget: usize,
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
    /// Analyse and factorise anew at every neighbour-list rebuild; false keeps the last
    /// factor as the preconditioner across rebuilds until CG needs a new one (see
    /// [`super::strategy`]).
    pub refactor_on_relist: bool,
    /// Direct factor: a reused factor is updated for the tangential dashpots switched on
    /// or off since its factorisation (a low-rank update, [`super::dashpot_update`]), so
    /// that CG sees only the continuous change of the matrix; false = the factor alone.
    pub dashpot_update: bool,
}

/// Default [`SolverParams::refactor_budget`]: the CG iterations of about one
/// factorisation's cost at N = 500 and a margin (50 against 35: the same cost within the
/// noise, frictionless and mu = 1; BENCHMARKS.md, "Error-controlled steps").
pub const DEFAULT_REFACTOR_BUDGET: usize = 50;

impl Default for SolverParams {
    fn default() -> Self {
        SolverParams {
            ordering: super::ordering::FillOrdering::Metis,
            reuse_max_iter: 20,
            reuse_tol: None,
            refactor_after: 5,
            refactor_budget: DEFAULT_REFACTOR_BUDGET,
            factor_precision: FactorPrecision::Auto,
            method: SolverMethod::Auto,
            subdomain_size: 250,
            subdomain_max_iter: 500,
            subdomain_overlap: 0,
            refactor_on_relist: false,
            dashpot_update: true,
        }
    }
}

/// Largest system (particles) that [`SolverMethod::Auto`] solves with a direct factor;
/// above it the subdomain preconditioner is used (the crossover measured in
/// BENCHMARKS.md, "Direct factor against subdomains").
pub const AUTO_DIRECT_MAX_PARTICLES: usize = 2000;

impl BalanceModel {
    /// How the factors of the direct solver (`subdomains` false) or of the subdomain
    /// preconditioner are kept: [`Precision::F64`], or factorised in single precision and
    /// stored as returned. `auto` stores subdomain factors in bfloat16 and a
    /// direct factor in f32 (BENCHMARKS.md, "Memory traffic at large N"): a subdomain's f32 values
    /// are transient, so bfloat16 cuts memory and the traffic of the bandwidth-bound
    /// solves at large N; a direct factor would hold both copies during each
    /// factorisation (a higher peak), and at N = 500 it is in cache, where the widening
    /// costs instructions and saves nothing.
    pub fn factor_storage(&self, subdomains: bool) -> Precision {
        match self.solver.factor_precision {
            FactorPrecision::Double => Precision::F64,
            FactorPrecision::Single => Precision::F32,
            FactorPrecision::Bfloat16 => Precision::Bf16,
            FactorPrecision::Auto => {
                if subdomains {
                    Precision::Bf16
                } else {
                    Precision::F32
                }
            }
        }
    }

    /// The relative residual at which CG stops, as [`super::ForceBalance::new`] resolved it.
    pub fn reuse_tol(&self) -> f64 {
        self.solver.reuse_tol.expect("ForceBalance::new resolves the CG tolerance")
    }

    /// Resolve the parameters `p` for a packing at volume fraction `phi`.
    pub fn new(p: &ModelParams, phi: f64) -> Self {
        BalanceModel {
            flow: ImposedFlow::from_params(&p.flow),
            lubrication: p.lubrication,
            contact: ContactLaw::new(&p.contact, &p.lubrication),
            repulsion: p.repulsion,
            drive: p.drive,
            one_body: OneBodyFactors::new(&p.one_body, phi),
            d: if p.needs_rotation() { 6 } else { 3 },
            // Brownian forces are drawn through the whole factor: `auto` means direct then
            solver: SolverParams {
                method: match (p.solver.method, p.brownian) {
                    (SolverMethod::Auto, Some(_)) => SolverMethod::Direct,
                    (m, _) => m,
                },
                ..p.solver.clone()
            },
            external_force: Vec::new(),
            fixed: FixedParticles::default(),
            stresslet_convention: if p.contact.model == ContactModel::Lfdem {
                StressletConvention::Lfdem
            } else {
                StressletConvention::Traceless
            },
            split_by_source: p.contact.model == ContactModel::Lfdem,
        }
    }

    /// Largest centre distance at which a pair interacts: lubrication, a stretched
    /// cohesive contact, or repulsion.
    #[inline]
    pub fn interaction_range(&self, a_p: f64, a_q: f64) -> f64 {
        let mut range = a_p + a_q + self.contact.reach();
        if self.lubrication.level != Lubrication::None {
            range = range.max(0.5 * (a_p + a_q) * (2.0 + self.lubrication.xi_max));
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

impl Default for Drive {
    /// The unit shear rate (rate units).
    fn default() -> Self {
        Drive::Rate(1.0)
    }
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
