//! The instantaneous force balance `F_H + F_C + F_R = 0` of all particles.
//!
//! With `F_H = -R (U - U_inf) + R_FE : E_inf` (planning notes eqs. 7 and 45; Ball &
//! Melrose 1997, eq. 12) the non-affine velocities solve
//!
//! ```text
//! R (U - U_inf, Omega - Omega_inf) = gamma_dot b_rate + b_force
//! ```
//!
//! where `R` sums the one-body drag (diagonal), for every pair within the lubrication
//! range the near-field blocks of [`crate::lubrication::PairResistance`], and the contact
//! dashpots; `b_rate` holds the strain forces `R_FE : E` (and the dashpots' response to
//! the imposed flow) per unit shear rate, `b_force` the contact springs, friction and
//! repulsion, and any external force per particle ([`BalanceModel::external_force`]). `R`
//! is sparse, symmetric and positive definite and is solved by sparse Cholesky
//! ([`super::CholeskySolver`]).
//!
//! External forces are body forces on the particles: they do work `F_ext . U` but are not
//! interparticle forces, so they add nothing to the stresslet sums (with a non-zero net
//! force their virial would not even be defined in a periodic box). The power balance of
//! the stress (`tests/dynamics_balance.rs`) therefore holds as it stands only without them.
//!
//! Rate control fixes `gamma_dot`. Stress control (Mari, Seto, Morris & Denn, PNAS 112,
//! 15326 (2015), sect. "Methods") uses the linearity: the velocities are
//! `gamma_dot x_rate + x_force`, the particle stress is `gamma_dot S_rate + S_force`, and
//! `gamma_dot` is chosen so that the total shear stress (solvent included) equals the
//! target: `gamma_dot = (sigma - s_force) / (1 + s_rate)` in units of `F/(6 pi a^2)`.
//!
//! `E_inf = gamma_dot (e_x e_y + e_y e_x)/2`, `Omega_inf = -gamma_dot e_z/2`.
//!
//! A Brownian step ([`crate::brownian`]) uses the parts separately: it assembles
//! ([`ForceBalance::assemble_at`]), factorises exactly ([`ForceBalance::factorize_exact`]),
//! solves the deterministic parts ([`ForceBalance::solve_deterministic`]), draws the
//! Brownian force from the factor ([`ForceBalance::brownian_force`]) and solves for its
//! response ([`ForceBalance::solve_force`]); [`ForceBalance::drive_velocities`] then fixes
//! the shear rate (under stress control the imposed stress also carries the stress of that
//! response).

use super::operator::{BlockOperator, PairBlock::{Pp, Pq, Qq}};
use super::pattern::BlockPattern;
use super::solver::{CholeskySolver, SingleStorage, SolveError};
use super::subdomain::SubdomainPreconditioner;
use crate::contact::{kinematics, ContactForce, ContactHistory, ContactLaw};
use oobleck_geometry::SimBox;
use crate::repulsion::Repulsion;
use crate::lubrication::{LubricationLevel, NearFieldCoefficients, PairCouplings, PairResistance, StressletConvention};
use crate::onebody::{self, OneBodyFactors};
use crate::scene::{ContactModel, ControlMode, FactorPrecision, Lubrication, Regularisation, Scene, SolverMethod};
use crate::fault::FaultKind;
use crate::stress::StressletSums;
use oobleck_geometry::Vec3;
use nalgebra::Matrix3;
use thiserror::Error;

/// Imposed rate of strain of simple shear in units of gamma_dot: `E = (e_x e_y + e_y e_x)/2`.
pub fn shear_rate_of_strain() -> Matrix3<f64> {
    Matrix3::new(0.0, 0.5, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0)
}

/// Imposed angular velocity of simple shear in units of gamma_dot: `Omega_inf = -e_z/2`.
pub fn shear_vorticity() -> Vec3 {
    Vec3::new(0.0, 0.0, -0.5)
}

/// Numerical trouble in a force balance.
#[derive(Debug, Error)]
pub enum BalanceError {
    /// Factorisation or analysis failed.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// The solution holds NaN or infinity.
    #[error("non-finite velocity of particle {particle} after the solve")]
    NonFinite { particle: usize },
    /// Subdomain-preconditioned CG did not converge even with fresh factors.
    #[error("conjugate gradients preconditioned by the subdomain factors did not reach the relative residual {tol:.1e} in {iterations} iterations (solver.subdomain_max_iter); use solver.method = \"direct\" or larger solver.subdomain_size")]
    NotConverged { iterations: usize, tol: f64 },
}

/// The preconditioner of the current pair list.
enum Preconditioner {
    /// A Cholesky factor of the whole matrix.
    Direct(DirectFactor),
    /// Cholesky factors of the subdomain blocks.
    Subdomains(SubdomainPreconditioner),
}

/// The direct path: the compressed-column pattern of the whole matrix (every listed pair),
/// its values and its Cholesky factor. The subdomain path keeps none of these: its
/// subdomains have their own patterns.
struct DirectFactor {
    pattern: BlockPattern,
    /// `R` in compressed columns over `pattern`, filled from the operator only when a
    /// factorisation is due.
    values: Vec<f64>,
    /// `values` holds the current operator.
    values_current: bool,
    solver: CholeskySolver,
}

impl DirectFactor {
    /// Fill the compressed columns from the assembled blocks, if not done since the assembly.
    fn update_values(&mut self, op: &BlockOperator) {
        if !self.values_current {
            self.values.resize(self.pattern.nnz(), 0.0);
            op.scatter(&self.pattern, &mut self.values);
            self.values_current = true;
        }
    }

    /// Factorise the assembled operator in double precision.
    fn factorize(&mut self, op: &BlockOperator) -> Result<(), SolveError> {
        self.update_values(op);
        self.solver.factorize(&self.pattern, &self.values)
    }

    /// Factorise the assembled operator in single precision (a CG preconditioner), kept
    /// as `storage`.
    fn factorize_single(&mut self, op: &BlockOperator, storage: SingleStorage) -> Result<(), SolveError> {
        self.update_values(op);
        self.solver.factorize_single(&self.pattern, &self.values, storage)
    }
}

impl Preconditioner {
    /// Order and analyse the pair list for the method of `model` (resolving `auto` by size).
    fn analyse(model: &BalanceModel, n: usize, pairs: &[(u32, u32)]) -> Result<Self, SolveError> {
        let subdomains = match model.method {
            SolverMethod::Direct => false,
            SolverMethod::Subdomains => true,
            SolverMethod::Auto => n > AUTO_DIRECT_MAX_PARTICLES,
        };
        Ok(if subdomains {
            Preconditioner::Subdomains(SubdomainPreconditioner::new(n, model.d, pairs, model.subdomain_size, model.subdomain_overlap, model.ordering))
        } else {
            let pattern = BlockPattern::new(n, model.d, pairs);
            let solver = CholeskySolver::analyse(&pattern, model.ordering)?;
            Preconditioner::Direct(DirectFactor { pattern, values: Vec::new(), values_current: false, solver })
        })
    }

    fn is_direct(&self) -> bool {
        matches!(self, Preconditioner::Direct(_))
    }

    /// The direct factor (only called on the direct path).
    fn direct_ref(&self) -> &DirectFactor {
        match self {
            Preconditioner::Direct(s) => s,
            Preconditioner::Subdomains(_) => unreachable!("direct factor requested with the subdomain preconditioner"),
        }
    }

    /// The direct factor, mutable (only called on the direct path).
    fn direct(&mut self) -> &mut DirectFactor {
        match self {
            Preconditioner::Direct(s) => s,
            Preconditioner::Subdomains(_) => unreachable!("direct solve requested with the subdomain preconditioner"),
        }
    }

    /// The operator changed: compressed values filled from the old one are stale.
    fn operator_changed(&mut self) {
        if let Preconditioner::Direct(f) = self {
            f.values_current = false;
        }
    }

    fn factor_nnz(&self) -> usize {
        match self {
            Preconditioner::Direct(s) => s.solver.factor_nnz(),
            Preconditioner::Subdomains(s) => s.factor_nnz(),
        }
    }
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
    /// ([`ForceBalance::stresslets_by_source`]), instead of by the force that carries it.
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
            repulsion: (scene.repulsion.force > 0.0).then_some(Repulsion { force: scene.repulsion.force, debye_length: scene.repulsion.debye_length }),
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
            stresslet_convention: if scene.contact.model == ContactModel::Lfdem { StressletConvention::Lfdem } else { StressletConvention::Traceless },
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
            Drive::Rate(x) | Drive::Stress(x) => if *x < 0.0 { -1.0 } else { 1.0 },
        }
    }
}

/// One pair of the neighbour list that acts at the current configuration: lubricated,
/// in contact, repelled, or overlapping. Listed pairs that do none of these (about half
/// of the list with the default skin) get no state: they add nothing to `R`, the
/// right-hand sides or the stress.
///
/// The contact is boxed: few listed pairs touch, and an inline contact would make every
/// state 150 bytes larger (the states are the largest per-pair array of the solver).
#[derive(Clone, Debug)]
pub struct PairState {
    /// Particle indices, `p < q`.
    pub p: u32,
    pub q: u32,
    /// Index of the pair in the pair list ([`ForceBalance::pairs`]).
    pub k: u32,
    /// Minimum-image separation `x_q - x_p`, units of a.
    pub r_vec: Vec3,
    /// Centre distance, units of a.
    pub r: f64,
    /// Gap in units of the mean radius: `xi = 2 r / (a_p + a_q) - 2`.
    pub xi: f64,
    /// Overlap `a_p + a_q - r` (positive in contact), units of a.
    pub overlap: f64,
    /// Lubrication of the pair, when within range and switched on.
    pub lub: Option<PairResistance>,
    /// The contact, when the spheres touch.
    pub contact: Option<Box<ContactForce>>,
    /// Repulsive force on q along n (0 when off), force units.
    pub repulsion: f64,
}

impl PairState {
    /// Unit vector from p to q.
    #[inline]
    pub fn n(&self) -> Vec3 {
        self.r_vec / self.r
    }

    /// True while the spheres are in contact (overlapping, or held by cohesion).
    #[inline]
    pub fn in_contact(&self) -> bool {
        self.contact.is_some()
    }

    /// True when the pair adds a resistance block to `R` (lubrication or contact dashpots).
    #[inline]
    pub fn couples(&self) -> bool {
        self.lub.is_some() || self.contact.as_ref().is_some_and(|c| c.gamma_t > 0.0 || c.dashpot.is_some())
    }
}

/// Work counters of the linear solves, and wall seconds per phase.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveStats {
    /// Numeric Cholesky factorisations.
    pub factorisations: u64,
    /// Solves done by CG with a reused factor.
    pub reused: u64,
    /// Total CG iterations of those solves.
    pub cg_iterations: u64,
    /// Seconds evaluating pairs and assembling `R` and the right-hand side.
    pub assembly_seconds: f64,
    /// Seconds in numeric factorisations.
    pub factor_seconds: f64,
    /// Seconds in triangular solves and CG iterations.
    pub solve_seconds: f64,
}

/// Non-affine velocities of all particles and the shear rate they belong to, units of
/// `a` and `1` per unit time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Velocities {
    /// `U_i - U_inf(x_i)`.
    pub du: Vec<Vec3>,
    /// `Omega_i - Omega_inf` (empty when rotation is not solved for).
    pub dw: Vec<Vec3>,
    /// The shear rate `gamma_dot` of the imposed flow.
    pub gamma_dot: f64,
}

impl Velocities {
    /// Largest non-affine speed.
    pub fn max_speed(&self) -> f64 {
        self.du.iter().map(|u| u.norm()).fold(0.0, f64::max)
    }

    /// The non-affine speeds `|dU_i|` of the particles, units of `a gamma_dot`.
    pub fn speeds(&self) -> Vec<f64> {
        self.du.iter().map(|u| u.norm()).collect()
    }

    /// Non-affine angular velocity of particle `i` (zero when rotation is not solved for).
    #[inline]
    pub fn dw(&self, i: usize) -> Vec3 {
        self.dw.get(i).copied().unwrap_or_else(Vec3::zeros)
    }

    /// `a x + b y` of two velocity sets of the same size (`a gamma_x + b gamma_y` for the rate).
    pub fn combine(a: f64, x: &Velocities, b: f64, y: &Velocities) -> Velocities {
        Velocities {
            du: x.du.iter().zip(&y.du).map(|(u, v)| u * a + v * b).collect(),
            dw: x.dw.iter().zip(&y.dw).map(|(u, v)| u * a + v * b).collect(),
            gamma_dot: a * x.gamma_dot + b * y.gamma_dot,
        }
    }
}

/// The deterministic solutions of one configuration ([`ForceBalance::solve_deterministic`]).
#[derive(Clone, Debug)]
pub struct DeterministicParts {
    /// Rate control: the velocities at the imposed rate; stress control: the response to the
    /// static forces (shear rate 0).
    pub fixed: Velocities,
    /// Stress control: the response per unit shear rate.
    pub per_rate: Option<Velocities>,
    /// Stress control: particle shear stress per unit rate, and of the static forces and
    /// their response, units of the stress.
    pub s_rate: f64,
    pub s_force: f64,
}

/// Cached near-field coefficients per species pair.
struct CoefficientCache {
    n_species: usize,
    table: Vec<NearFieldCoefficients>,
    /// Radii are uniform within each species, so the cache is valid.
    valid: bool,
}

impl CoefficientCache {
    fn new(radius: &[f64], species: &[u32]) -> Self {
        let n_species = species.iter().map(|&s| s as usize + 1).max().unwrap_or(0);
        let mut r_of = vec![f64::NAN; n_species];
        let mut valid = true;
        for (a, &s) in radius.iter().zip(species) {
            let slot = &mut r_of[s as usize];
            if slot.is_nan() {
                *slot = *a;
            } else if *slot != *a {
                valid = false;
            }
        }
        let mut table = Vec::new();
        if valid {
            for sp in 0..n_species {
                for sq in 0..n_species {
                    let lambda = if r_of[sp].is_nan() || r_of[sq].is_nan() { 1.0 } else { r_of[sq] / r_of[sp] };
                    table.push(NearFieldCoefficients::new(lambda));
                }
            }
        }
        CoefficientCache { n_species, table, valid }
    }

    /// The coefficients of the pair seen from p (borrowed from the table: they are 288
    /// bytes, and this runs for every lubricated pair at every solve).
    #[inline]
    fn get(&self, sp: u32, sq: u32, a_p: f64, a_q: f64) -> std::borrow::Cow<'_, NearFieldCoefficients> {
        if self.valid {
            std::borrow::Cow::Borrowed(&self.table[sp as usize * self.n_species + sq as usize])
        } else {
            std::borrow::Cow::Owned(NearFieldCoefficients::new(a_q / a_p))
        }
    }
}

/// The right-hand sides whose last solutions are kept as warm starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Slot {
    /// Rate control: the whole right-hand side; stress control: its part per unit rate.
    Rate = 0,
    /// Stress control: the static forces.
    Force = 1,
    /// A Brownian force.
    Brownian = 2,
    /// The sources of [`ForceBalance::stresslets_by_source`]: contact springs, the
    /// dashpots' affine load, the repulsion.
    Contact = 3,
    Dashpot = 4,
    Repulsion = 5,
}

/// Number of [`Slot`]s.
const SLOTS: usize = 6;

/// Assembles and solves the force balance for a fixed neighbour list.
pub struct ForceBalance {
    /// The physics switched on.
    pub model: BalanceModel,
    pairs: Vec<(u32, u32)>,
    /// Number of particles.
    n: usize,
    /// The preconditioner (direct factor or subdomain factors) of the current pair list.
    preconditioner: Preconditioner,
    /// Subdomain solves since the last factorisation (counted up to 2) and the most CG
    /// iterations among them.
    fresh_iterations: Option<(usize, usize)>,
    /// `R` as dense blocks (assembled at every solve; the CG products use it).
    operator: BlockOperator,
    /// The right-hand side being solved.
    rhs: Vec<f64>,
    /// Per unit shear rate: strain forces and the dashpots' response to the imposed flow.
    rhs_rate: Vec<f64>,
    /// Springs, friction, repulsion.
    rhs_force: Vec<f64>,
    /// With [`BalanceModel::split_by_source`]: the parts of the right-hand sides by source,
    /// the contact springs and friction, the `lfdem` dashpots' affine load (per unit rate)
    /// and the repulsion (empty otherwise).
    rhs_contact: Vec<f64>,
    rhs_dashpot: Vec<f64>,
    rhs_repulsion: Vec<f64>,
    /// The acting pairs evaluated by the last [`ForceBalance::solve`], in pair-list order.
    pub states: Vec<PairState>,
    /// Smallest gap `xi` over all listed pairs at the last evaluation (infinite without pairs).
    min_gap: f64,
    /// Contact histories aligned with the pair list (empty unless the law keeps histories).
    history: Vec<Option<ContactHistory>>,
    /// A factor of the current pattern exists (possibly of an earlier matrix).
    factor_valid: bool,
    /// The last solutions (warm starts of reused-factor CG), one per [`Slot`].
    last_x: [Vec<f64>; SLOTS],
    /// Change of each solution over the last step announced by
    /// [`ForceBalance::extrapolate_next`], and that step's length (time).
    step_delta: [Vec<f64>; SLOTS],
    step_delta_dt: f64,
    /// The step (time) from the configuration of the last solve to that of the next, when
    /// announced: the warm start is then extrapolated along the last step.
    pending_step: Option<f64>,
    /// The factor is the double-precision factor of the matrix assembled last: solves are direct.
    exact_current: bool,
    /// Counters: numeric factorisations, CG solves with a reused factor, CG iterations.
    pub stats: SolveStats,
    coefficients: CoefficientCache,
    e_inf: Matrix3<f64>,
    /// A fault to inject into the next solve ([`crate::fault`]).
    pending_fault: Option<FaultKind>,
}

impl ForceBalance {
    /// A balance for particles with the given radii and species, and an initial pair list.
    pub fn new(model: BalanceModel, radius: &[f64], species: &[u32], pairs: Vec<(u32, u32)>) -> Result<Self, BalanceError> {
        let n = radius.len();
        let dim = n * model.d;
        let preconditioner = Preconditioner::analyse(&model, n, &pairs)?;
        let history = if model.contact.tracks_history() { vec![None; pairs.len()] } else { Vec::new() };
        Ok(ForceBalance {
            operator: BlockOperator::new(n, model.d),
            rhs: vec![0.0; dim],
            rhs_rate: vec![0.0; dim],
            rhs_force: vec![0.0; dim],
            rhs_contact: Vec::new(),
            rhs_dashpot: Vec::new(),
            rhs_repulsion: Vec::new(),
            model,
            pairs,
            n,
            preconditioner,
            fresh_iterations: None,
            states: Vec::new(),
            min_gap: f64::INFINITY,
            history,
            factor_valid: false,
            last_x: Default::default(),
            step_delta: Default::default(),
            step_delta_dt: 0.0,
            pending_step: None,
            exact_current: false,
            stats: SolveStats::default(),
            coefficients: CoefficientCache::new(radius, species),
            e_inf: shear_rate_of_strain(),
            pending_fault: None,
        })
    }

    /// Replace the pair list: rebuilds the pattern, the ordering and the symbolic
    /// factorisation, and carries the contact histories over to the new list.
    pub fn set_pairs(&mut self, pairs: Vec<(u32, u32)>) -> Result<(), BalanceError> {
        self.preconditioner = Preconditioner::analyse(&self.model, self.n, &pairs)?;
        let kept = self.contact_histories();
        self.pairs = pairs;
        self.restore_histories(&kept);
        self.factor_valid = false;
        self.exact_current = false;
        Ok(())
    }

    /// The contacts with a history, as `((p, q), history)` in pair-list order.
    pub fn contact_histories(&self) -> Vec<((u32, u32), ContactHistory)> {
        self.pairs.iter().zip(&self.history).filter_map(|(k, h)| h.map(|h| (*k, h))).collect()
    }

    /// Give the pairs of the current list the histories of `kept` (pairs not listed start
    /// without contact); a no-op when the law keeps no histories.
    pub fn restore_histories(&mut self, kept: &[((u32, u32), ContactHistory)]) {
        if !self.model.contact.tracks_history() {
            return;
        }
        let map: std::collections::HashMap<(u32, u32), ContactHistory> = kept.iter().copied().collect();
        self.history = self.pairs.iter().map(|k| map.get(k).copied()).collect();
    }

    /// The current pair list.
    pub fn pairs(&self) -> &[(u32, u32)] {
        &self.pairs
    }

    /// The contact histories, aligned with [`ForceBalance::pairs`] (empty when none are kept).
    pub fn histories(&self) -> &[Option<ContactHistory>] {
        &self.history
    }

    /// Replace the contact histories (aligned with the pair list; from a checkpoint, or
    /// the end-of-step histories of [`ForceBalance::advance_histories`]).
    pub fn set_histories(&mut self, history: Vec<Option<ContactHistory>>) {
        assert!(history.is_empty() || history.len() == self.pairs.len(), "histories must align with the pair list");
        self.history = history;
    }

    /// Stored entries of the matrix and of its Cholesky factor.
    pub fn matrix_stats(&self) -> (usize, usize) {
        (BlockPattern::nnz_of(self.n, self.model.d, self.pairs.len()), self.preconditioner.factor_nnz())
    }

    /// Evaluate every pair at `positions` (no assembly).
    pub fn evaluate_pairs(&mut self, simbox: &SimBox, positions: &[Vec3], radius: &[f64], species: &[u32]) {
        let m = &self.model;
        let level = match m.lubrication {
            Lubrication::Full => Some(LubricationLevel::Full),
            Lubrication::Tangential => Some(LubricationLevel::Tangential),
            Lubrication::Squeeze => Some(LubricationLevel::Squeeze),
            Lubrication::None => None,
        };
        // the lfdem model: lubrication only at positive gaps out of contact, a dashpot in contact
        let dashpot = m.contact.lfdem;
        let tracks = m.contact.tracks_history();
        self.states.clear();
        self.min_gap = f64::INFINITY;
        for (k, &(p, q)) in self.pairs.iter().enumerate() {
            let (pu, qu) = (p as usize, q as usize);
            let r_vec = simbox.separation(&positions[pu], &positions[qu]);
            let (a_p, a_q) = (radius[pu], radius[qu]);
            let geometry = m.contact.geometry(&r_vec, a_p, a_q);
            let (r, n, overlap) = (geometry.r, geometry.n, geometry.overlap);
            let xi = 2.0 * r / (a_p + a_q) - 2.0;
            self.min_gap = self.min_gap.min(xi);
            let history = if tracks { self.history[k].as_ref() } else { None };
            let mut contact = m.contact.in_contact(&geometry, history.is_some()).then(|| Box::new(m.contact.evaluate(&geometry, history)));
            let lub_level = level.filter(|_| xi < m.xi_max && !(dashpot.is_some() && (contact.is_some() || xi <= 0.0)));
            if let (Some(d), Some(c)) = (&dashpot, contact.as_mut()) {
                let cp = self.coefficients.get(species[pu], species[qu], a_p, a_q);
                let cq = self.coefficients.get(species[qu], species[pu], a_q, a_p);
                c.dashpot = Some(d.resistance(a_p, a_q, n, &cp, &cq));
            }
            let repulsion = m.repulsion.map_or(0.0, |rep| rep.force_on_q(a_p, a_q, -overlap));
            if lub_level.is_none() && contact.is_none() && repulsion == 0.0 && overlap <= 0.0 {
                continue;
            }
            self.states.push(PairState { p, q, k: k as u32, r_vec, r, xi, overlap, lub: None, contact, repulsion });
            if let Some(level) = lub_level {
                // built in place: the resistance is most of the state's 430 bytes
                let xe = m.effective_gap(xi);
                let cp = self.coefficients.get(species[pu], species[qu], a_p, a_q);
                let cq = self.coefficients.get(species[qu], species[pu], a_q, a_p);
                let st = self.states.last_mut().expect("just pushed");
                st.lub = Some(PairResistance::new(a_p, a_q, n, cp.evaluate(xe, level), cq.evaluate(xe, level)));
            }
        }
        // the next evaluation will act on about as many pairs (no growth by doubling)
        if self.states.capacity() > self.states.len() + self.states.len() / 4 {
            self.states.shrink_to(self.states.len() + self.states.len() / 8);
        }
    }

    /// Smallest gap `xi` (units of the pair's mean radius) over all listed pairs at the last
    /// evaluation, acting or not; infinite without pairs.
    pub fn min_gap(&self) -> f64 {
        self.min_gap
    }

    /// Assemble `R` and the right-hand sides at `positions`, factorise and solve, at the
    /// imposed shear rate or stress of [`BalanceModel::drive`].
    pub fn solve(&mut self, simbox: &SimBox, positions: &[Vec3], radius: &[f64], species: &[u32]) -> Result<Velocities, BalanceError> {
        self.assemble_at(simbox, positions, radius, species);
        let v = self.solve_deterministic(simbox, radius).and_then(|parts| self.drive_velocities(&parts, 0.0));
        if let Some(dt) = self.pending_step.take() {
            if !self.step_delta[Slot::Rate as usize].is_empty() {
                self.step_delta_dt = dt;
            }
        }
        v
    }

    /// Announce that the next solve is at the configuration reached by a full step of
    /// length `dt` (time) from the last one (the corrector of a predictor-corrector step,
    /// or every Euler step): its CG starts from the last solution extrapolated linearly
    /// along the previous announced step, `x + (dt / dt_prev) (x - x_prev)`, instead of
    /// from the last solution. This cuts the corrector's CG iterations; it changes only
    /// where CG starts, not the tolerance it stops at.
    pub fn extrapolate_next(&mut self, dt: f64) {
        self.pending_step = Some(dt);
    }

    /// Evaluate every pair at `positions` and assemble `R` and the right-hand sides.
    pub fn assemble_at(&mut self, simbox: &SimBox, positions: &[Vec3], radius: &[f64], species: &[u32]) {
        let t0 = std::time::Instant::now();
        self.evaluate_pairs(simbox, positions, radius, species);
        self.assemble(radius);
        self.exact_current = false;
        self.stats.assembly_seconds += t0.elapsed().as_secs_f64();
        if let Some(kind) = self.pending_fault.take() {
            self.corrupt(kind);
        }
    }

    /// Factorise the assembled matrix in double precision; the solves of this configuration
    /// are then direct, and [`ForceBalance::brownian_force`] may draw from the factor.
    /// Needs the direct method (scenes with Brownian forces resolve `auto` to it).
    pub fn factorize_exact(&mut self) -> Result<(), BalanceError> {
        if !self.preconditioner.is_direct() {
            return Err(BalanceError::Solve(SolveError::Analysis("Brownian forces need the direct factor: set solver.method = \"direct\"".into())));
        }
        let t = std::time::Instant::now();
        self.preconditioner.direct().factorize(&self.operator)?;
        self.stats.factor_seconds += t.elapsed().as_secs_f64();
        self.stats.factorisations += 1;
        self.factor_valid = true;
        self.exact_current = true;
        Ok(())
    }

    /// Solve the deterministic right-hand sides of the assembled system: under rate control
    /// the velocities at the imposed rate, under stress control the responses per unit rate
    /// and to the static forces, with their shear stresses.
    pub fn solve_deterministic(&mut self, simbox: &SimBox, radius: &[f64]) -> Result<DeterministicParts, BalanceError> {
        match self.model.drive {
            Drive::Rate(gamma_dot) => {
                self.rhs = self.rhs_rate.iter().zip(&self.rhs_force).map(|(r, f)| gamma_dot * r + f).collect();
                let x = self.linear_solve(Slot::Rate)?;
                Ok(DeterministicParts { fixed: self.velocities_of(&x, gamma_dot)?, per_rate: None, s_rate: 0.0, s_force: 0.0 })
            }
            Drive::Stress(_) => {
                self.rhs.clone_from(&self.rhs_rate);
                let xr = self.linear_solve(Slot::Rate)?;
                self.rhs.clone_from(&self.rhs_force);
                let xf = self.linear_solve(Slot::Force)?;
                let vr = self.velocities_of(&xr, 1.0)?;
                let vf = self.velocities_of(&xf, 0.0)?;
                let c = 6.0 * std::f64::consts::PI / simbox.stress_volume();
                let s_rate = self.stresslet_sums(&vr, radius, false).total()[(0, 1)] * c;
                let s_force = self.stresslet_sums(&vf, radius, true).total()[(0, 1)] * c;
                Ok(DeterministicParts { fixed: vf, per_rate: Some(vr), s_rate, s_force })
            }
        }
    }

    /// The deterministic velocities at the drive. Under stress control the shear rate makes
    /// the total shear stress (solvent included) equal the target, `extra_shear_stress` (a
    /// further response's share, units of the stress) included:
    /// `gamma_dot = (sigma - s_force - extra) / (1 + s_rate)`.
    pub fn drive_velocities(&self, parts: &DeterministicParts, extra_shear_stress: f64) -> Result<Velocities, BalanceError> {
        match (self.model.drive, &parts.per_rate) {
            (Drive::Stress(sigma), Some(vr)) => {
                // total shear stress: gamma_dot (solvent) + gamma_dot s_rate + s_force + extra = sigma
                let gamma_dot = (sigma - parts.s_force - extra_shear_stress) / (1.0 + parts.s_rate);
                if !gamma_dot.is_finite() {
                    return Err(BalanceError::NonFinite { particle: 0 });
                }
                Ok(Velocities::combine(gamma_dot, vr, 1.0, &parts.fixed))
            }
            _ => Ok(parts.fixed.clone()),
        }
    }

    /// Make the next [`ForceBalance::solve`] fail with `kind` (once; see [`crate::fault`]).
    pub fn inject_fault(&mut self, kind: FaultKind) {
        self.pending_fault = Some(kind);
    }

    /// Corrupt the assembled system as [`crate::fault`] describes.
    fn corrupt(&mut self, kind: FaultKind) {
        match kind {
            FaultKind::Factorisation => {
                // make R[0][0] negative: no Cholesky factor exists
                let v = self.operator.diag_block(0)[0];
                self.operator.add_diagonal(0, 0, -2.0 * v.abs() - 1.0);
                self.preconditioner.operator_changed();
                self.factor_valid = false;
            }
            FaultKind::NonFinite => self.rhs_force[0] = f64::NAN,
        }
    }

    /// Velocities (at zero shear rate) that respond to the generalised force `f` (forces and,
    /// with rotations, torques interleaved per particle) in the assembled system.
    pub fn solve_force(&mut self, f: &[f64]) -> Result<Velocities, BalanceError> {
        self.rhs.clear();
        self.rhs.extend_from_slice(f);
        let x = self.linear_solve(Slot::Brownian)?;
        self.velocities_of(&x, 0.0)
    }

    /// A Brownian force `sqrt(2 kT / dt) P^T L psi` for the step `dt`, drawn from `noise`
    /// through the exact factor of the assembled matrix (covariance `2 kT R / dt`).
    /// Panics unless [`ForceBalance::factorize_exact`] followed the last assembly.
    pub fn brownian_force(&self, noise: &mut crate::brownian::BrownianNoise, dt: f64) -> Vec<f64> {
        assert!(self.exact_current, "a Brownian force needs the exact factor of the assembled matrix");
        let psi = noise.standard_normals(self.n * self.model.d);
        let scale = noise.force_scale(dt);
        self.preconditioner.direct_ref().solver.factor_times(&psi).into_iter().map(|y| y * scale).collect()
    }

    /// Stresslet sum of a velocity response at zero shear rate (lubrication and dashpots;
    /// no static forces), units of force times a.
    pub fn response_stresslet(&self, v: &Velocities, radius: &[f64]) -> Matrix3<f64> {
        self.stresslet_sums(v, radius, false).total()
    }

    /// Unpack a solution vector, checking it is finite.
    fn velocities_of(&self, x: &[f64], gamma_dot: f64) -> Result<Velocities, BalanceError> {
        let d = self.model.d;
        let n = self.n;
        let mut v = Velocities { du: Vec::with_capacity(n), dw: Vec::new(), gamma_dot };
        for i in 0..n {
            let u = Vec3::new(x[i * d], x[i * d + 1], x[i * d + 2]);
            if !u.iter().all(|c| c.is_finite()) {
                return Err(BalanceError::NonFinite { particle: i });
            }
            v.du.push(u);
            if d == 6 {
                let w = Vec3::new(x[i * d + 3], x[i * d + 4], x[i * d + 5]);
                if !w.iter().all(|c| c.is_finite()) {
                    return Err(BalanceError::NonFinite { particle: i });
                }
                v.dw.push(w);
            }
        }
        Ok(v)
    }

    /// Solve the assembled system for `self.rhs`, warm-starting from slot `slot` of the
    /// last solutions: CG preconditioned by the previous factor when allowed and
    /// convergent, else a fresh numeric factorisation and a direct solve.
    fn linear_solve(&mut self, slot: Slot) -> Result<Vec<f64>, BalanceError> {
        let slot = slot as usize;
        let x = if self.exact_current {
            let mut x = self.rhs.clone();
            let t = std::time::Instant::now();
            self.preconditioner.direct().solver.solve_in_place(&mut x);
            self.stats.solve_seconds += t.elapsed().as_secs_f64();
            x
        } else {
            self.linear_solve_from_guess(slot)?
        };
        if self.pending_step.is_some() && self.last_x[slot].len() == x.len() {
            let delta = &mut self.step_delta[slot];
            delta.clear();
            delta.extend(x.iter().zip(&self.last_x[slot]).map(|(a, b)| a - b));
        }
        self.last_x[slot].clone_from(&x);
        Ok(x)
    }

    /// The warm start of a CG solve in `slot` (see [`ForceBalance::extrapolate_next`]).
    fn guess(&self, slot: usize) -> Option<Vec<f64>> {
        let last = &self.last_x[slot];
        if last.len() != self.rhs.len() {
            return None;
        }
        let delta = &self.step_delta[slot];
        match self.pending_step {
            Some(dt) if delta.len() == last.len() && self.step_delta_dt > 0.0 => {
                let c = dt / self.step_delta_dt;
                Some(last.iter().zip(delta).map(|(x, d)| x + c * d).collect())
            }
            _ => Some(last.clone()),
        }
    }

    fn linear_solve_from_guess(&mut self, slot: usize) -> Result<Vec<f64>, BalanceError> {
        let guess = self.guess(slot);
        if !self.preconditioner.is_direct() {
            return self.subdomain_solve(guess);
        }
        let m = &self.model;
        if m.reuse_max_iter > 0 && self.factor_valid {
            if let Some(mut x) = guess.clone() {
                if let Some(it) = self.counted_pcg(&mut x, self.model.reuse_max_iter) {
                    self.stats.reused += 1;
                    if it > self.model.refactor_after {
                        self.factor_valid = false;
                    }
                    return Ok(x);
                }
            }
        }
        let m = &self.model;
        if let (true, Some(storage)) = (m.reuse_max_iter > 0, m.single_storage(false)) {
            // a fresh single-precision factor, refined to full accuracy by CG
            let t = std::time::Instant::now();
            let factored = self.preconditioner.direct().factorize_single(&self.operator, storage).is_ok();
            self.stats.factor_seconds += t.elapsed().as_secs_f64();
            if factored {
                self.factor_valid = true;
                self.stats.factorisations += 1;
                let mut x = guess.unwrap_or_else(|| vec![0.0; self.rhs.len()]);
                if self.counted_pcg(&mut x, self.model.reuse_max_iter).is_some() {
                    return Ok(x);
                }
            }
        }
        let t = std::time::Instant::now();
        self.preconditioner.direct().factorize(&self.operator)?;
        self.stats.factor_seconds += t.elapsed().as_secs_f64();
        self.factor_valid = true;
        self.stats.factorisations += 1;
        let mut x = self.rhs.clone();
        let t = std::time::Instant::now();
        self.preconditioner.direct().solver.solve_in_place(&mut x);
        self.stats.solve_seconds += t.elapsed().as_secs_f64();
        Ok(x)
    }

    /// CG preconditioned by the subdomain factors, refactorised when a solve needs more
    /// than `refactor_after` iterations beyond those of the first two solves after the last
    /// factorisation (the subdomain preconditioner leaves the cut couplings to CG, so its
    /// iteration count does not fall to one as the direct factor's does).
    fn subdomain_solve(&mut self, guess: Option<Vec<f64>>) -> Result<Vec<f64>, BalanceError> {
        let max_iter = self.model.subdomain_max_iter;
        let mut fresh_attempt = false;
        loop {
            if !self.factor_valid {
                let t = std::time::Instant::now();
                let single = self.model.single_storage(true);
                if let Preconditioner::Subdomains(s) = &mut self.preconditioner {
                    s.factorize(&self.operator, single)?;
                }
                self.stats.factor_seconds += t.elapsed().as_secs_f64();
                self.stats.factorisations += 1;
                self.factor_valid = true;
                self.fresh_iterations = None;
                fresh_attempt = true;
            }
            let mut x = guess.clone().unwrap_or_else(|| vec![0.0; self.rhs.len()]);
            match self.counted_pcg(&mut x, max_iter) {
                Some(it) => {
                    self.stats.reused += u64::from(!fresh_attempt);
                    // the base: the most iterations of the first two solves after the
                    // factorisation (a predictor's and a corrector's, whose warm starts differ)
                    let (count, base) = self.fresh_iterations.unwrap_or((0, 0));
                    if count < 2 {
                        self.fresh_iterations = Some((count + 1, base.max(it)));
                    } else if it > base + self.model.refactor_after {
                        self.factor_valid = false;
                    }
                    return Ok(x);
                }
                None if fresh_attempt => return Err(BalanceError::NotConverged { iterations: max_iter, tol: self.model.reuse_tol }),
                None => self.factor_valid = false,
            }
        }
    }

    /// CG preconditioned by the current factor(s), from `x`; counts its time and iterations.
    fn counted_pcg(&mut self, x: &mut [f64], max_iter: usize) -> Option<usize> {
        let t = std::time::Instant::now();
        let tol = self.model.reuse_tol;
        let op = &self.operator;
        let done = match &mut self.preconditioner {
            Preconditioner::Direct(f) => f.solver.solve_pcg(op, &self.rhs, x, tol, max_iter),
            Preconditioner::Subdomains(s) => super::cg::pcg(op, |z| s.apply_inverse(z), &self.rhs, x, tol, max_iter),
        };
        self.stats.solve_seconds += t.elapsed().as_secs_f64();
        if let Some(it) = done {
            self.stats.cg_iterations += it as u64;
        }
        done
    }

    /// Fill values and right-hand sides from the evaluated pair states.
    fn assemble(&mut self, radius: &[f64]) {
        let d = self.model.d;
        let coupled = self.states.iter().filter(|st| st.couples()).count();
        self.operator.clear(coupled);
        self.preconditioner.operator_changed();
        self.rhs_rate.iter_mut().for_each(|v| *v = 0.0);
        self.rhs_force.iter_mut().for_each(|v| *v = 0.0);
        let by_source = if self.model.split_by_source { self.rhs_rate.len() } else { 0 };
        for part in [&mut self.rhs_contact, &mut self.rhs_dashpot, &mut self.rhs_repulsion] {
            part.clear();
            part.resize(by_source, 0.0);
        }
        let ob = self.model.one_body;
        for (j, &a) in radius.iter().enumerate() {
            for c in 0..3 {
                self.operator.add_diagonal(j, c, ob.fu * onebody::translational_drag(a));
            }
            if d == 6 {
                for c in 3..6 {
                    self.operator.add_diagonal(j, c, ob.tw * onebody::rotational_drag(a));
                }
            }
        }
        let ext = &self.model.external_force;
        assert!(ext.is_empty() || ext.len() == radius.len(), "BalanceModel::external_force must be empty or hold one force per particle");
        for (j, f) in ext.iter().enumerate() {
            for c in 0..3 {
                self.rhs_force[j * d + c] += f[c];
            }
        }
        match d {
            3 => self.assemble_pairs::<3, 9>(),
            _ => self.assemble_pairs::<6, 36>(),
        }
    }

    /// The pairs' part of [`ForceBalance::assemble`], for `D` unknowns per particle
    /// (`DD = D * D`): a compile-time block size lets the block kernels unroll.
    fn assemble_pairs<const D: usize, const DD: usize>(&mut self) {
        let d = D;
        let e = self.e_inf;
        let w_inf = shear_vorticity();
        let by_source = self.model.split_by_source;
        for st in &self.states {
            let (k, p, q) = (st.k as usize, st.p as usize, st.q as usize);
            // the blocks go straight into the operator; only the coupling pairs have them
            let mut blocks = st.couples().then(|| self.operator.pair_mut::<D, DD>(k, p, q, &st.n()));
            // per unit shear rate, and static
            let mut rp = [0.0f64; 6];
            let mut rq = [0.0f64; 6];
            let mut fp = [0.0f64; 6];
            let mut fq = [0.0f64; 6];
            if let Some(lub) = &st.lub {
                let blk = blocks.as_mut().expect("a lubricated pair couples");
                add_resistance_blocks(blk, &lub.couplings(), d);
                let sf = lub.strain_forces(&e);
                add3v(&mut rp, 0, &sf.f_p);
                add3v(&mut rq, 0, &sf.f_q);
                if d == 6 {
                    add3v(&mut rp, 3, &sf.t_p);
                    add3v(&mut rq, 3, &sf.t_q);
                }
            }
            if let Some(c) = &st.contact {
                let g = &c.geometry;
                let n = g.n;
                if let Some(dp) = &c.dashpot {
                    let blk = blocks.as_mut().expect("a contact with a dashpot couples");
                    add_resistance_blocks(blk, &dp.couplings(), d);
                    // the affine motion of the pair, per unit rate: U_inf(p) - U_inf(q) = -(E r + Omega_inf x r)
                    let u_rel = -(e * st.r_vec + w_inf.cross(&st.r_vec));
                    let load = crate::contact::lfdem::affine_load(dp, &u_rel, &w_inf);
                    let mut lp = [0.0f64; 6];
                    let mut lq = [0.0f64; 6];
                    add3v(&mut lp, 0, &load.f_p);
                    add3v(&mut lq, 0, &(-load.f_p));
                    if d == 6 {
                        add3v(&mut lp, 3, &load.t_p);
                        add3v(&mut lq, 3, &load.t_q);
                    }
                    for r in 0..d {
                        rp[r] += lp[r];
                        rq[r] += lq[r];
                        if by_source {
                            self.rhs_dashpot[p * d + r] += lp[r];
                            self.rhs_dashpot[q * d + r] += lq[r];
                        }
                    }
                }
                if c.gamma_t > 0.0 {
                    // F_q = -gamma_t v_s with v_s = J (U_p, Omega_p, U_q, Omega_q) + T E r,
                    // J = [-T, l_p [n]x, T, l_q [n]x]: R gains gamma_t J^T J (module docs of contact::kinematics)
                    let blk = blocks.as_mut().expect("a contact with a tangential dashpot couples");
                    // T = gamma_t (I - n n); gamma_t l [n]x is add_cross with y = -gamma_t l
                    let gt = c.gamma_t;
                    let (lp, lq) = (g.lever_p, g.lever_q);
                    blk.add_xy(Pp, 0, 0, 0.0, gt, &n);
                    blk.add_cross(Pp, 0, 3, gt * lp, &n, false);
                    blk.add_cross(Pp, 3, 0, -gt * lp, &n, false);
                    blk.add_xy(Pp, 3, 3, 0.0, gt * lp * lp, &n);
                    blk.add_xy(Qq, 0, 0, 0.0, gt, &n);
                    blk.add_cross(Qq, 0, 3, -gt * lq, &n, false);
                    blk.add_cross(Qq, 3, 0, gt * lq, &n, false);
                    blk.add_xy(Qq, 3, 3, 0.0, gt * lq * lq, &n);
                    blk.add_xy(Pq, 0, 0, 0.0, -gt, &n);
                    blk.add_cross(Pq, 0, 3, gt * lq, &n, false);
                    blk.add_cross(Pq, 3, 0, gt * lp, &n, false);
                    blk.add_xy(Pq, 3, 3, 0.0, gt * lp * lq, &n);
                    let v_aff = kinematics::tangential(&n, &(e * (n * g.r)));
                    let f = v_aff * gt; // on p; -f on q
                    add3v(&mut rp, 0, &f);
                    add3v(&mut rq, 0, &(-f));
                    add3v(&mut rp, 3, &(n.cross(&f) * lp));
                    add3v(&mut rq, 3, &(n.cross(&f) * lq));
                }
                let f_q = c.static_force_on_q();
                add3v(&mut fp, 0, &(-f_q));
                add3v(&mut fq, 0, &f_q);
                if d == 6 {
                    add3v(&mut fp, 3, &c.torque_on_p());
                    add3v(&mut fq, 3, &c.torque_on_q());
                }
                if by_source {
                    for r in 0..d {
                        self.rhs_contact[p * d + r] += fp[r];
                        self.rhs_contact[q * d + r] += fq[r];
                    }
                }
            }
            if st.repulsion != 0.0 {
                let f_q = st.n() * st.repulsion;
                add3v(&mut fp, 0, &(-f_q));
                add3v(&mut fq, 0, &f_q);
                if by_source {
                    add3(&mut self.rhs_repulsion, p * d, &(-f_q));
                    add3(&mut self.rhs_repulsion, q * d, &f_q);
                }
            }
            for r in 0..d {
                self.rhs_rate[p * d + r] += rp[r];
                self.rhs_rate[q * d + r] += rq[r];
                self.rhs_force[p * d + r] += fp[r];
                self.rhs_force[q * d + r] += fq[r];
            }
        }
    }

    /// The assembled matrix as a dense symmetric matrix (diagnostics and tests; O(N^2) memory).
    pub fn dense_matrix(&self) -> nalgebra::DMatrix<f64> {
        self.operator.dense()
    }

    /// The assembled right-hand side of the last linear solve.
    pub fn rhs(&self) -> &[f64] {
        &self.rhs
    }

    /// The right-hand side parts of the last assembly: per unit shear rate, and static forces.
    pub fn rhs_parts(&self) -> (&[f64], &[f64]) {
        (&self.rhs_rate, &self.rhs_force)
    }

    /// Stresslet sums of the last evaluated configuration for velocities `v` (at their shear rate).
    pub fn stresslets(&self, v: &Velocities, radius: &[f64]) -> StressletSums {
        self.stresslet_sums(v, radius, true)
    }

    /// Stresslet sums split by the source of the velocities, the way the C++ LF-DEM code
    /// reports its stress (`System::calcStressPerParticle` of ryseto/LF_DEM 00fa7cc0): the
    /// velocities are the sum of the responses `R^-1 b` to each source of the right-hand side,
    /// and each part holds the lubrication stresslet `-G U` of its source's response besides
    /// its own force's virial:
    /// - `contact`: the springs' and the dashpots' virial (the dashpots on the total
    ///   velocities) and `-G U_contact`, `U_contact` the response to the springs and friction;
    /// - `dashpot`: `-G U_dashpot`, the response to the dashpots' affine load;
    /// - `repulsion`: the repulsion's virial and `-G U_repulsion`;
    /// - `hydro`: `M : E - G U_hydro`, the rest of the lubrication stresslets (the response to
    ///   the strain forces `R_FE : E`);
    /// - `einstein` and `brownian` as in [`ForceBalance::stresslets`].
    ///
    /// The totals equal those of [`ForceBalance::stresslets`] (up to the solver tolerance of
    /// the extra solves, which reuse the current factor). Needs the assembly of the
    /// configuration of `v` and [`BalanceModel::split_by_source`]; `v` at its shear rate.
    pub fn stresslets_by_source(&mut self, v: &Velocities, radius: &[f64]) -> Result<StressletSums, BalanceError> {
        assert!(self.model.split_by_source, "stresslets_by_source needs BalanceModel::split_by_source");
        let mut s = self.stresslet_sums(v, radius, true);
        // the dashpots' virial belongs to the contact part in that code
        s.contact += s.dashpot;
        s.dashpot = Matrix3::zeros();
        let sources = [(Slot::Contact, 1.0), (Slot::Dashpot, v.gamma_dot), (Slot::Repulsion, 1.0)];
        for (slot, scale) in sources {
            let b = match slot {
                Slot::Contact => &self.rhs_contact,
                Slot::Dashpot => &self.rhs_dashpot,
                _ => &self.rhs_repulsion,
            };
            if b.iter().all(|x| *x == 0.0) {
                continue;
            }
            self.rhs.clone_from(b);
            let x = self.linear_solve(slot)?;
            let mut u = self.velocities_of(&x, 0.0)?;
            u.du.iter_mut().for_each(|x| *x *= scale);
            u.dw.iter_mut().for_each(|x| *x *= scale);
            let gu = self.lubrication_stresslet(&u);
            s.hydro -= gu;
            match slot {
                Slot::Contact => s.contact += gu,
                Slot::Dashpot => s.dashpot += gu,
                _ => s.repulsion += gu,
            }
        }
        Ok(s)
    }

    /// The lubrication stresslets `-G U - H Omega` of velocities `u` alone (no strain term).
    fn lubrication_stresslet(&self, u: &Velocities) -> Matrix3<f64> {
        let zero = Matrix3::zeros();
        self.states.iter().filter_map(|st| self.pair_stresslet(st, u, &zero)).sum()
    }

    /// The lubrication stresslets of a pair (both spheres) for velocities `v` and the imposed
    /// rate of strain `e`, in the model's convention; None out of lubrication range.
    #[inline]
    fn pair_stresslet(&self, st: &PairState, v: &Velocities, e: &Matrix3<f64>) -> Option<Matrix3<f64>> {
        let lub = st.lub.as_ref()?;
        let (p, q) = (st.p as usize, st.q as usize);
        let (sp, sq) = lub.stresslets_with(&v.du[p], &v.du[q], &v.dw(p), &v.dw(q), e, self.model.stresslet_convention);
        Some(sp + sq)
    }

    /// Stresslet sums: the velocity-dependent parts (lubrication, Einstein, dashpots) at
    /// `v`, plus the static forces' virials (contact springs, repulsion) when `with_static`.
    fn stresslet_sums(&self, v: &Velocities, radius: &[f64], with_static: bool) -> StressletSums {
        let e = self.e_inf * v.gamma_dot;
        let mut s = StressletSums::default();
        let ein: f64 = radius.iter().map(|&a| onebody::einstein_stresslet(a)).sum();
        s.einstein = e * (ein * self.model.one_body.se);
        for st in &self.states {
            if let Some(sl) = self.pair_stresslet(st, v, &e) {
                s.hydro += sl;
            }
            if let Some(c) = &st.contact {
                if with_static {
                    s.contact -= virial(&st.r_vec, &c.static_force_on_q());
                }
                if c.gamma_t > 0.0 || c.dashpot.is_some() {
                    s.dashpot -= virial(&st.r_vec, &self.dashpot_force_on_q(st, v));
                }
            }
            if with_static && st.repulsion != 0.0 {
                s.repulsion -= virial(&st.r_vec, &(st.n() * st.repulsion));
            }
        }
        s
    }

    /// Force on q of the dashpots of a pair in contact (normal and tangential), force units.
    pub fn dashpot_force_on_q(&self, st: &PairState, v: &Velocities) -> Vec3 {
        let Some(c) = &st.contact else { return Vec3::zeros() };
        let (p, q) = (st.p as usize, st.q as usize);
        let e = self.e_inf * v.gamma_dot;
        let mut f = Vec3::zeros();
        if let Some(dp) = &c.dashpot {
            // the lfdem dashpot on the total velocities: U_p - U_q = dU_p - dU_q - (E r + Omega_inf x r)
            let w_inf = shear_vorticity() * v.gamma_dot;
            let rel = v.du[p] - v.du[q] - (e * st.r_vec + w_inf.cross(&st.r_vec));
            f -= crate::contact::lfdem::force_on_p(dp, &rel, &(v.dw(p) + w_inf), &(v.dw(q) + w_inf));
        }
        if c.gamma_t > 0.0 {
            let m = kinematics::PairMotion { du_p: v.du[p], du_q: v.du[q], dw_p: v.dw(p), dw_q: v.dw(q), e: &e };
            f -= kinematics::sliding_velocity(&c.geometry, &m) * c.gamma_t;
        }
        f
    }

    /// Total contact force on q (springs, friction, dashpots), force units; zero out of contact.
    pub fn contact_force_on_q(&self, st: &PairState, v: &Velocities) -> Vec3 {
        match &st.contact {
            Some(c) => c.static_force_on_q() + self.dashpot_force_on_q(st, v),
            None => Vec3::zeros(),
        }
    }

    /// Lubrication force and torque on p and q for velocities `v` (zero when out of range).
    pub fn lubrication_forces(&self, st: &PairState, v: &Velocities) -> crate::lubrication::StrainForces {
        let (p, q) = (st.p as usize, st.q as usize);
        match &st.lub {
            Some(lub) => lub.forces(&v.du[p], &v.du[q], &v.dw(p), &v.dw(q), &(self.e_inf * v.gamma_dot)),
            None => Default::default(),
        }
    }

    /// The speed of each frictional contact at velocities `v`, its sliding speed or, with
    /// rolling friction, its rolling speed if larger (empty without friction), units of a
    /// per unit time: they bound the step like the particle speeds do
    /// ([`crate::integrate::contact_step_speed`]).
    pub fn contact_speeds(&self, v: &Velocities) -> Vec<f64> {
        let Some(f) = &self.model.contact.friction else { return Vec::new() };
        let e = self.e_inf * v.gamma_dot;
        let mut speeds = Vec::new();
        for st in &self.states {
            let Some(c) = &st.contact else { continue };
            if !c.state.is_frictional() {
                continue;
            }
            let (p, q) = (st.p as usize, st.q as usize);
            let m = kinematics::PairMotion { du_p: v.du[p], du_q: v.du[q], dw_p: v.dw(p), dw_q: v.dw(q), e: &e };
            let mut speed = kinematics::sliding_velocity(&c.geometry, &m).norm();
            if f.mu_rolling > 0.0 {
                speed = speed.max(kinematics::rolling_velocity(&c.geometry, &m).norm());
            }
            speeds.push(speed);
        }
        speeds
    }

    /// The contact histories at the end of a step from `(box0, x0)` to `(box1, x1)` taken
    /// with velocities `v` over `dt` (module docs of [`crate::contact::law`]); new contacts
    /// start with unstretched springs, opened ones are dropped. Empty when no histories are kept.
    #[allow(clippy::too_many_arguments)]
    pub fn advance_histories(&self, box0: &SimBox, x0: &[Vec3], box1: &SimBox, x1: &[Vec3], radius: &[f64], v: &Velocities, dt: f64) -> Vec<Option<ContactHistory>> {
        if !self.model.contact.tracks_history() {
            return Vec::new();
        }
        let law = &self.model.contact;
        let e = self.e_inf * v.gamma_dot;
        let w_inf = shear_vorticity() * v.gamma_dot;
        self.pairs
            .iter()
            .zip(&self.history)
            .map(|(&(p, q), h)| {
                let (pu, qu) = (p as usize, q as usize);
                let (a_p, a_q) = (radius[pu], radius[qu]);
                let g1 = law.geometry(&box1.separation(&x1[pu], &x1[qu]), a_p, a_q);
                match h {
                    None => law.in_contact(&g1, false).then(ContactHistory::default),
                    Some(h) => {
                        let g0 = law.geometry(&box0.separation(&x0[pu], &x0[qu]), a_p, a_q);
                        let m = kinematics::PairMotion { du_p: v.du[pu], du_q: v.du[qu], dw_p: v.dw(pu), dw_q: v.dw(qu), e: &e };
                        let spin = (v.dw(pu) + v.dw(qu)) * 0.5 + w_inf;
                        law.advance(h, &g0, &g1, &m, &spin, dt)
                    }
                }
            })
            .collect()
    }
}

/// Symmetrised `r F^T`.
#[inline]
fn virial(r: &Vec3, f: &Vec3) -> Matrix3<f64> {
    (r * f.transpose() + f * r.transpose()) * 0.5
}

/// Add a pair's translation and (with `d = 6`) rotation blocks to its operator blocks.
fn add_resistance_blocks<const D: usize, const DD: usize>(blk: &mut super::operator::PairBlocksMut<'_, D, DD>, b: &PairCouplings, d: usize) {
    let n = &b.n;
    blk.add_xy(Pp, 0, 0, b.a_pp[0], b.a_pp[1], n);
    blk.add_xy(Qq, 0, 0, b.a_qq[0], b.a_qq[1], n);
    blk.add_xy(Pq, 0, 0, b.a_pq[0], b.a_pq[1], n);
    if d == 6 {
        blk.add_cross(Pp, 3, 0, b.b_pp, n, false);
        blk.add_cross(Pp, 0, 3, b.b_pp, n, true);
        blk.add_xy(Pp, 3, 3, b.c_pp[0], b.c_pp[1], n);
        blk.add_cross(Qq, 3, 0, b.b_qq, n, false);
        blk.add_cross(Qq, 0, 3, b.b_qq, n, true);
        blk.add_xy(Qq, 3, 3, b.c_qq[0], b.c_qq[1], n);
        blk.add_cross(Pq, 3, 0, b.b_pq, n, false);
        blk.add_cross(Pq, 0, 3, b.b_qp, n, true);
        blk.add_xy(Pq, 3, 3, b.c_pq[0], b.c_pq[1], n);
    }
}

#[inline]
fn add3(v: &mut [f64], o: usize, x: &Vec3) {
    v[o] += x.x;
    v[o + 1] += x.y;
    v[o + 2] += x.z;
}

#[inline]
fn add3v(v: &mut [f64; 6], o: usize, x: &Vec3) {
    v[o] += x.x;
    v[o + 1] += x.y;
    v[o + 2] += x.z;
}
