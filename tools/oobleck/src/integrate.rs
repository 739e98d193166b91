//! Time integration of overdamped sheared spheres with Lees-Edwards boundaries.
//!
//! Positions advance with the total velocity `U = U_inf(x) + dU`, where the
//! non-affine part `dU` solves the force balance ([`crate::assembly::ForceBalance`]).
//! Explicit Euler (first order), Heun's predictor-corrector (explicit trapezoid,
//! second order; the scheme of the LF-DEM code, Mari et al., J. Rheol. 58, 1693
//! (2014)) or the explicit midpoint (second order). With Brownian forces the step is the
//! midpoint scheme of [`crate::brownian`]: exact factorisation at the start, the noise
//! drawn from it after the step size is fixed, the same noise at the midpoint solve. The affine displacement `gamma_dot y dt` is integrated in the
//! unwrapped frame and the position is then wrapped with the Lees-Edwards offset of
//! the end of the step, which is exact for the image convention of
//! [`oobleck_geometry::SimBox`].
//!
//! The step is adaptive: `dt = disp_max / v_step`, with `v_step` from the non-affine
//! speeds `|dU_i|` by [`step_speed`] (the fastest particle's below `1 / disp_fraction`
//! particles; with Brownian forces over the
//! deterministic velocities only, and at most the step of [`crate::brownian`]'s bound on the
//! free Brownian displacement; and, with friction, the same rule over the
//! sliding and rolling speeds of the frictional contacts too, [`contact_step_speed`]), at least `dt_min`, at most a strain of
//! `dt_max` (`gamma_dot dt <= dt_max`; the step itself in rate units), and below
//! the relaxation time of the friction springs while any contact is frictional
//! ([`StepParams::spring_step_fraction`], see [`SpringStepLimits`]); under rate
//! control it is shortened to land exactly on the next output strain (under stress
//! control the strain of a step is known only after it, so outputs fall on the first step
//! end at or past their strain). The shear rate is that of the force balance (the imposed
//! one, or the one that carries the imposed stress), averaged over the predictor and
//! corrector like the velocities. Contact histories advance with the same velocities
//! ([`crate::assembly::ForceBalance::advance_histories`]). A step smaller than
//! `dt_min`, a failed factorisation, a non-finite velocity or an overlap beyond
//! [`MAX_OVERLAP`] stops the run with a diagnostic (the caller keeps the last good state).
//!
//! With a tolerance ([`StepParams::tolerance`]) the step is error-controlled instead of
//! set by `disp_max`: the predictor-corrector (or midpoint) step and the Euler step it
//! contains differ by `dt/2 |dU_1 - dU_0|` per particle (`dt |dU_mid - dU_0|` midpoint),
//! an estimate of the local error of the Euler step that bounds that of the second-order
//! step (the embedded pair of orders 1 and 2, Hairer, Norsett & Wanner, *Solving Ordinary
//! Differential Equations I*, sec. II.4); for each frictional contact the springs the two
//! steps carry to the step's end, each by the contact law's own update (after the Coulomb
//! limit, from the touching or the crossing of the critical load when the contact turns
//! frictional within the step), differ by an estimate of the error of its springs, counted
//! by the force it makes: `kt / kn` (`kr / kn`) times (`ForceBalance::contact_errors`,
//! `Simulation::error_ratio`). The next step is the one predicted to make [`ERROR_SAFETY`] times the tolerance ([`next_proposal`]), growing at most by
//! [`STEP_GROWTH_MAX`] per step; a step beyond [`REJECT_RATIO`] times the tolerance is
//! retried shorter from the same start ([`retry_step`]); `dt_max`, the friction springs'
//! limit and the landing on output strains apply as before. The first step, and a run
//! without an estimate yet, use the displacement rule. The proposal is part of the saved
//! state ([`ResumeState::dt_proposal`]), so a resumed run takes the same steps. With
//! [`StepParams::implicit_springs`] the springs of sticking contacts act over the proposed
//! step inside the force balance (a tangential dashpot `kt dt`,
//! [`crate::contact::ContactLaw::implicit_time`]), the step is no longer bounded by the
//! sliding springs' stability limit, and the scheme is the predictor-corrector on that
//! damped field: first order in the added dashpot, which vanishes with the step.
//!
//! Each accepted step is counted under the rule that set it ([`crate::step_limit`]): the
//! smallest of the bounds above, the error control's proposal by its largest term.
//!
//! The neighbour list holds pairs within the interaction range plus a skin; it is
//! rebuilt when `2 max_i |sum dU dt| + strain_since * r_list_max` exceeds the skin
//! (the largest change of any pair separation: non-affine motion of both spheres
//! plus the affine shear of a separation of at most `r_list_max`).

use crate::assembly::{BalanceError, BalanceModel, DeterministicParts, Drive, ForceBalance, ModelParams, PairCensus, Velocities};
use crate::brownian::BrownianNoise;
use crate::contact::ContactHistory;
use crate::flow::{FlowType, ImposedFlow};
use crate::step_limit::{StepLimit, StepLimitCounts};
use crate::stress::StressletSums;
use oobleck_geometry::neighbour::CellList;
use oobleck_geometry::particles::Particles;
use oobleck_geometry::SimBox;
use oobleck_geometry::Vec3;
use serde::{Deserialize, Serialize};
use std::time::Instant;
use thiserror::Error;

/// Time integrator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// Explicit Euler, first order.
    Euler,
    /// Heun predictor-corrector (explicit trapezoid), second order.
    PredictorCorrector,
    /// Explicit midpoint, second order: a half step with the velocities of the start, the
    /// full step with those of the midpoint. The scheme Brownian runs need (the drift
    /// correction of Ball & Melrose 1997 and Banchio & Brady 2003; [`crate::brownian`]).
    Midpoint,
}

/// Default [`StepParams::disp_fraction`]: one particle in a thousand may move farther than
/// `disp_max` in a step, so every run below 1000 particles (the accuracy report's N = 500
/// scenes among them) keeps the fastest-particle rule, and a larger run steps at the
/// displacement statistics of those runs instead of at the extreme of its own larger
/// sample (BENCHMARKS.md, "The step rule at large N"); the frictional contacts' sliding
/// speeds follow the same rule (BENCHMARKS.md, "The contacts' step rule at large N").
pub const DEFAULT_DISP_FRACTION: f64 = 1e-3;

/// Default [`StepParams::disp_cap`]: the fastest particle moves at most 4 `disp_max` in a
/// step, the largest displacement per step of the accuracy report's time-step rows
/// (disp_max = 4e-3 at N = 500: every paired error within the reference's statistical error).
pub const DEFAULT_DISP_CAP: f64 = 4.0;

/// Safety factor on the step that the error estimate predicts to meet the tolerance
/// (Hairer, Norsett & Wanner, *Solving Ordinary Differential Equations I*, 2nd ed., Springer
/// 1993, sec. II.4, eq. (4.13): 0.8 to 0.9).
pub const ERROR_SAFETY: f64 = 0.9;

/// Largest growth of the error-controlled step from one step to the next (ibid.: 1.5 to 5;
/// the lower end, since a contact forming within a step is a jump the estimate sees late).
pub const STEP_GROWTH_MAX: f64 = 1.5;

/// Smallest factor by which one error estimate shrinks the step (ibid.: 0.2).
pub const STEP_SHRINK_MIN: f64 = 0.2;

/// A step is rejected and retried when its error estimate exceeds the tolerance by this
/// factor; below it the step is kept and the next one shortened. Retrying every step just
/// above the tolerance bought no accuracy in the accuracy report's frictionless scene
/// (the paired errors are set by the typical step, not by the few beyond it) and cost a
/// third more solves (BENCHMARKS.md, "Error-controlled steps").
pub const REJECT_RATIO: f64 = 2.0;

/// Default [`StepParams::spring_step_fraction`]: the step at most the friction springs'
/// relaxation time against their smallest damping, half the explicit stability bound of a
/// lone spring. With a tangential dashpot the bound holds for a network of springs too: the
/// dashpot acts on the same relative velocities as the springs, so no spring mode relaxes
/// faster than `gamma_t / kt`, and the step keeps `kt dt / gamma_t <= 1 + R / (2 gamma_t)`,
/// below 2 once `gamma_t > R/2`. Under error control 0.5 took 1.4 times the steps in
/// the critical-load DST scene (the limit set nearly every step) and 2 times in the
/// mu = 1 scene without a dashpot, where 1 keeps the paired errors within 5 % of a
/// production run's (BENCHMARKS.md, "The springs' step limit"; `make accuracy-spring`,
/// `make accuracy-implicit`).
pub const DEFAULT_SPRING_STEP_FRACTION: f64 = 1.0;

/// How a simulation steps: the integrator and the rules of the step size (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepParams {
    /// Integrator.
    pub integrator: Integrator,
    /// Largest non-affine displacement per step, units of a, of all but a fraction
    /// `disp_fraction` of the particles.
    pub disp_max: f64,
    /// Fraction of the particles allowed to move farther than `disp_max` in a step,
    /// rounded down to a number of particles ([`step_speed`]); as many frictional contacts
    /// may slide farther ([`contact_step_speed`]).
    pub disp_fraction: f64,
    /// No particle moves farther than `disp_cap * disp_max` in a step (dimensionless).
    pub disp_cap: f64,
    /// Smallest allowed step, units of time; a smaller step needed is an error.
    pub dt_min: f64,
    /// Largest allowed step, as a strain `gamma_dot dt` (the step in 1/gamma_dot in rate units).
    pub dt_max: f64,
    /// Fixed step (0 = adaptive), units of time.
    pub dt_fixed: f64,
    /// Largest step as a fraction of the relaxation time of a friction spring against the
    /// smallest resistance that damps it ([`SpringStepLimits`]); 0 = no such limit.
    pub spring_step_fraction: f64,
    /// With Brownian forces: the largest root-mean-square Brownian displacement per step of
    /// a free sphere of the smallest radius, `sqrt(2 D0 dt)` with `D0 = kT / (6 pi eta0 a_min)`,
    /// units of a.
    pub brownian_step_disp: f64,
    /// Error control: the largest local error of a step, units of a, of all but a fraction
    /// `disp_fraction` of the particles and frictional contacts (module docs); 0 = the
    /// displacement rule `disp_max` sets every step. It applies to deterministic
    /// predictor-corrector and midpoint steps; Euler steps (no second solve to estimate the
    /// error with), Brownian steps (`disp_max` and `brownian_step_disp`) and fixed steps
    /// (`dt_fixed`) keep their own rules. `None`: the calibrated tolerance of the system
    /// ([`crate::calibration::for_system`]).
    pub tolerance: Option<f64>,
    /// Under error control, the springs of sticking contacts act implicitly over the
    /// proposed step ([`crate::contact::ContactLaw::implicit_time`]), and only the rolling
    /// springs keep the stability limit of [`StepParams::spring_step_fraction`]; the error
    /// estimate then sets the step alone (module docs). Without error control the springs
    /// are explicit.
    pub implicit_springs: bool,
}

impl Default for StepParams {
    fn default() -> Self {
        StepParams {
            integrator: Integrator::PredictorCorrector,
            disp_max: 1e-3,
            disp_fraction: DEFAULT_DISP_FRACTION,
            disp_cap: DEFAULT_DISP_CAP,
            dt_min: 1e-9,
            dt_max: 1e-2,
            dt_fixed: 0.0,
            spring_step_fraction: DEFAULT_SPRING_STEP_FRACTION,
            brownian_step_disp: 0.02,
            tolerance: None,
            implicit_springs: false,
        }
    }
}

/// Everything a [`Simulation`] is set up from besides its packing.
#[derive(Clone, Debug, PartialEq)]
pub struct SimParams {
    /// The forces of the balance and how it is solved.
    pub model: ModelParams,
    /// The time step.
    pub step: StepParams,
    /// Skin beyond the interaction range kept in the pair list (and in the sparsity
    /// pattern of the resistance matrix), units of a.
    pub skin: f64,
}

impl Default for SimParams {
    fn default() -> Self {
        SimParams { model: ModelParams::default(), step: StepParams::default(), skin: 0.25 }
    }
}

/// Largest overlap allowed, as a fraction of the smaller radius of the pair: a larger one
/// means the contact springs cannot hold the load at this time step ("runaway overlap").
pub const MAX_OVERLAP: f64 = 0.3;

/// Why a step could not be taken.
#[derive(Debug, Error)]
pub enum StepError {
    /// Factorisation failure or non-finite solution.
    #[error("step {step}, strain {strain:.6}: {source}")]
    Balance { step: u64, strain: f64, source: BalanceError },
    /// The adaptive step fell below [`StepParams::dt_min`].
    #[error("step {step}, strain {strain:.6}: the step needed ({dt:.3e}) is below time.dt_min ({dt_min:.3e}); the speed that sets it (time.disp_fraction, contacts) {speed:.3e}")]
    StepTooSmall { step: u64, strain: f64, dt: f64, dt_min: f64, speed: f64 },
    /// Under error control, a retry would need a step below [`StepParams::dt_min`].
    #[error("step {step}, strain {strain:.6}: the error estimate is {ratio:.3} times time.tolerance and the retry needs a step ({dt:.3e}) below time.dt_min ({dt_min:.3e}); loosen time.tolerance or lower time.dt_min")]
    ErrorTooLarge { step: u64, strain: f64, dt: f64, dt_min: f64, ratio: f64 },
    /// An overlap beyond [`MAX_OVERLAP`].
    #[error("step {step}, strain {strain:.6}: runaway overlap {overlap:.4} (fraction of the smaller radius) between particles {p} and {q}; stiffen contact.kn or lower time.disp_max")]
    RunawayOverlap { step: u64, strain: f64, overlap: f64, p: u32, q: u32 },
    /// The box is too small for the interaction range (minimum image would be ambiguous).
    #[error(
        "the box (smallest periodic edge {edge:.3} a) is too small for the neighbour range {range:.3} a (the largest pair's interaction range, from hydro.xi_max, the contact's reach and repulsion.debye_length, plus neighbour.skin): the range must be below half the edge; lower neighbour.skin or those ranges, or use a larger packing"
    )]
    BoxTooSmall { edge: f64, range: f64 },
    /// Fixed particles that the run cannot hold.
    #[error("fixed particles: {reason}")]
    Fixed { reason: &'static str },
    /// The box does not belong to the flow: planar extension and the mixed flows need a Kraynik-Reinelt box, simple shear a Lees-Edwards one.
    #[error("flow.type = \"{flow}\" given a {} box: planar extension and the mixed flows run in a (generalised) Kraynik-Reinelt box, simple shear in a Lees-Edwards one", if *.kraynik_reinelt { "Kraynik-Reinelt" } else { "Lees-Edwards" })]
    FlowBox { flow: &'static str, kraynik_reinelt: bool },
}

/// The state of a run beyond its box and particles, as saved to continue it exactly
/// ([`Simulation::resume`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ResumeState {
    /// Accumulated strain.
    pub strain: f64,
    /// Time, units of the unit system's time.
    pub time: f64,
    /// Steps taken and neighbour-list rebuilds.
    pub step: u64,
    pub rebuilds: u64,
    /// Signed box strain (the Lees-Edwards offset follows it); `None`: the accumulated strain.
    pub box_strain: Option<f64>,
    /// Spring stiffnesses (kn, kt) in use; `None`: those of the parameters.
    pub stiffness: Option<(f64, f64)>,
    /// Contact histories by pair.
    pub contacts: Vec<((u32, u32), ContactHistory)>,
    /// Position of the Brownian random stream (ChaCha8 word position).
    pub brownian_stream: Option<u128>,
    /// Image counts of the particles relative to the box's edge vectors ([`Simulation::images`]);
    /// `None`: all zero.
    pub images: Option<Vec<[i32; 3]>>,
    /// Under error control, the step the last error estimate proposed ([`Simulation::dt_proposal`]);
    /// `None`: none yet (the displacement rule sets the next step).
    pub dt_proposal: Option<f64>,
    /// Steps rejected by the error control so far.
    pub rejected: u64,
    /// Steps so far by the rule that set them.
    pub step_limits: StepLimitCounts,
    /// What set `dt_proposal` (None: unknown; counted as the displacement rule).
    pub proposal_limit: Option<StepLimit>,
    /// The fixed group of each particle ([`Simulation::set_fixed_groups`]); `None`: none fixed.
    pub fixed_group: Option<Vec<u32>>,
}

/// Why a simulation could not be continued from a checkpoint.
#[derive(Debug, Error)]
pub enum ResumeError {
    /// The simulation could not be set up (box too small, analysis failed).
    #[error(transparent)]
    Setup(#[from] StepError),
    /// The checkpoint does not fit the parameters, or holds an invalid entry.
    #[error("{0}")]
    Checkpoint(String),
}

/// Wall-clock seconds spent in each phase.
#[derive(Clone, Copy, Debug, Default)]
pub struct PhaseTimes {
    /// Neighbour search, ordering and symbolic analysis of the new pattern.
    pub neighbour: f64,
    /// Assembly, numeric factorisation and solve (split in [`crate::assembly::SolveStats`]).
    pub solve: f64,
    /// Stress evaluation.
    pub stress: f64,
}

/// Instantaneous observables of the configuration at the start of a step (with Brownian
/// forces the stresslets and the shear rate are those of the midpoint, see [`crate::brownian`]).
#[derive(Clone, Debug, Default)]
pub struct Snapshot {
    /// Stresslet sums, units of 6 pi eta a^3 gamma_dot.
    pub stresslets: StressletSums,
    /// Contacts, frictional and sliding contacts, interactions, and the largest overlap
    /// relative to the smaller radius, with its pair.
    pub census: PairCensus,
    /// Smallest gap `xi` (units of the pair's mean radius) among listed pairs.
    pub min_gap: f64,
    /// Largest tangential spring stretch, units of a.
    pub max_stretch: f64,
    /// Shear rate of the configuration (imposed, or carrying the imposed stress).
    pub gamma_dot: f64,
    /// Force of the suspension on each group of fixed particles (`[g - 1]` for group `g`),
    /// force units; empty without fixed particles.
    pub fixed_forces: Vec<Vec3>,
}

/// The outcome of one step.
#[derive(Clone, Debug)]
pub struct StepReport {
    /// The step taken, units of time.
    pub dt: f64,
    /// Accumulated and signed box strain at the start of the step.
    pub start_strain: f64,
    pub start_box_strain: f64,
    /// Observables at the start of the step.
    pub snapshot: Snapshot,
}

/// The configuration at the start of a step and what was solved and chosen there
/// ([`Simulation::start_step`]).
struct StepStart {
    simbox: SimBox,
    positions: Vec<Vec3>,
    /// Contact histories at the start (restored after a predictor or midpoint solve).
    start_history: Vec<Option<crate::contact::ContactHistory>>,
    /// Deterministic velocities at the drive.
    v0: Velocities,
    /// With Brownian forces: the deterministic parts, to be combined with the noise's response.
    parts0: Option<DeterministicParts>,
    snapshot: Snapshot,
    dt: f64,
    /// The rule that set `dt`.
    limit: StepLimit,
    /// Accumulated and signed box strain at the start.
    start_strain: f64,
    start_box_strain: f64,
}

/// A simple-shear simulation under rate or stress control. Its state changes only through
/// its steps and the setters below, which keep the balance, the box and the step limits consistent.
pub struct Simulation {
    /// How it steps (its tolerance resolved: the system's calibrated one when unset).
    step_params: StepParams,
    /// The box; its Lees-Edwards offset follows the strain.
    simbox: SimBox,
    /// The particles (positions always in the primary box).
    particles: Particles,
    /// Image counts of each particle along the edge vectors of the unwrapped box,
    /// `(lx, 0, 0)`, `(box_strain ly, ly, 0)`, `(0, 0, lz)`: the particle's position in the
    /// unbounded sheared suspension is `position + n_x (lx, 0, 0) + n_y (box_strain ly, ly, 0)
    /// + n_z (0, 0, lz)`, continuous in time ([`Simulation::images`] gives them for the box's
    /// own edge vectors).
    images: Vec<[i32; 3]>,
    /// Accumulated strain (grows through a shear reversal), the clock of outputs.
    strain: f64,
    /// Signed box strain `int gamma_dot dt`: the Lees-Edwards offset follows it.
    box_strain: f64,
    /// Time, units of 1/gamma_dot.
    time: f64,
    /// Length of the last step (time; 0 before the first).
    last_dt: f64,
    /// Steps taken.
    step: u64,
    /// Under error control ([`StepParams::tolerance`]), the step the last error estimate
    /// proposes for the next one (0 before the first estimate), units of time.
    dt_proposal: f64,
    /// Steps rejected by the error control (each retried with a shorter step).
    rejected: u64,
    /// Accepted steps by the rule that set them.
    step_limits: StepLimitCounts,
    /// What set `dt_proposal`.
    proposal_limit: StepLimit,
    /// Non-affine velocities of the last accepted configuration (with Brownian forces the
    /// deterministic ones, without the response to the noise: see [`Simulation::step_velocities`]).
    velocities: Velocities,
    /// Number of neighbour-list rebuilds.
    rebuilds: u64,
    /// Time spent per phase.
    times: PhaseTimes,
    balance: ForceBalance,
    cells: CellList,
    skin: f64,
    list_range_max: f64,
    /// Largest radius, units of a.
    a_max: f64,
    /// Largest steps the friction springs allow.
    dt_spring: SpringStepLimits,
    drift: Vec<Vec3>,
    strain_at_rebuild: f64,
    last_positions: Vec<Vec3>,
    /// Image counts of `last_positions`, along the edge vectors of the box they were in.
    last_images: Vec<[i32; 3]>,
    /// When set, the next step keeps a copy of the pair states of its starting configuration.
    record_start_states: bool,
    start_states: Vec<crate::assembly::PairState>,
    /// A deliberate fault fired in the step it names ([`crate::fault`]; tests of the failure path).
    fault: Option<crate::fault::Fault>,
    /// The thermal energy and random stream, when Brownian forces are on.
    brownian: Option<BrownianNoise>,
    /// Largest step the bound on the free Brownian displacement allows (infinite without).
    dt_brownian: f64,
    /// The velocities that moved the particles in the last step (with Brownian forces they
    /// include the noise; [`Simulation::velocities`] holds the deterministic ones of the start).
    step_velocities: Velocities,
    /// With Brownian forces: the response to the step's Brownian force at the start
    /// configuration (the Euler velocity of the noise; empty without).
    start_noise_velocities: Velocities,
}

impl Simulation {
    /// Set up a simulation of the packing `particles` in `simbox` at accumulated `strain`
    /// (the box strain starts equal to it): time, steps and contact histories start at zero.
    pub fn from_packing(params: SimParams, mut simbox: SimBox, particles: Particles, strain: f64) -> Result<Self, StepError> {
        simbox.set_strain(strain);
        let kraynik_reinelt = simbox.kr_lattice().is_some();
        if kraynik_reinelt != (params.model.flow.kind != FlowType::SimpleShear) {
            return Err(StepError::FlowBox { flow: params.model.flow.kind.name(), kraynik_reinelt });
        }
        let phi = particles.packing_fraction(&simbox);
        let model = BalanceModel::new(&params.model, phi);
        let a_max = particles.radius.iter().cloned().fold(0.0, f64::max);
        let skin = params.skin;
        let list_range_max = model.interaction_range(a_max, a_max) + skin;
        let edge = simbox.min_periodic_edge();
        if list_range_max >= 0.5 * edge {
            return Err(StepError::BoxTooSmall { edge, range: list_range_max });
        }
        let mut cells = CellList::new(&simbox, list_range_max);
        cells.rebuild(&simbox, &particles.position);
        let pairs = list_pairs(&cells, &simbox, &particles, &model, skin);
        let balance = ForceBalance::new(model, &particles.radius, &particles.species, pairs).map_err(|source| StepError::Balance {
            step: 0,
            strain,
            source,
        })?;
        let n = particles.len();
        let mut step_params = params.step;
        step_params.tolerance.get_or_insert(crate::calibration::for_system(params.model.contact.has_friction(), n).step);
        let dt_spring = SpringStepLimits::new(balance.model(), &particles, step_params.spring_step_fraction);
        let brownian = params.model.brownian.map(|b| BrownianNoise::new(b.kt, b.seed));
        let a_min = particles.radius.iter().cloned().fold(f64::INFINITY, f64::min);
        let dt_brownian = brownian.as_ref().map_or(f64::INFINITY, |b| {
            b.step_for_displacement(step_params.brownian_step_disp, balance.model().one_body.fu * crate::onebody::translational_drag(a_min))
        });
        Ok(Simulation {
            step_params,
            simbox,
            particles,
            images: vec![[0; 3]; n],
            strain,
            box_strain: strain,
            time: 0.0,
            last_dt: 0.0,
            step: 0,
            dt_proposal: 0.0,
            rejected: 0,
            step_limits: StepLimitCounts::default(),
            proposal_limit: StepLimit::Displacement,
            velocities: Velocities::default(),
            rebuilds: 1,
            times: PhaseTimes::default(),
            balance,
            cells,
            skin,
            list_range_max,
            a_max,
            dt_spring,
            drift: vec![Vec3::zeros(); n],
            strain_at_rebuild: strain,
            last_positions: Vec::new(),
            last_images: Vec::new(),
            record_start_states: false,
            start_states: Vec::new(),
            fault: None,
            brownian,
            dt_brownian,
            step_velocities: Velocities::default(),
            start_noise_velocities: Velocities::default(),
        })
    }

    /// Continue a run from its saved state, under `params` (the run's own): its box and
    /// particles, box strain, clock (strain, time, steps, rebuilds), spring stiffnesses,
    /// contact histories and Brownian random stream ([`ResumeState`]). The solver state
    /// starts afresh, as it does at every checkpoint of the run that saved it
    /// ([`Simulation::reset_solver`]), so the continued run is bit-for-bit that run.
    pub fn resume(params: SimParams, simbox: SimBox, particles: Particles, state: ResumeState) -> Result<Self, ResumeError> {
        let mut sim = Simulation::from_packing(params, simbox, particles, state.strain)?;
        if let Some(group) = &state.fixed_group {
            sim.set_fixed_groups(group)?;
        }
        sim.time = state.time;
        sim.step = state.step;
        sim.rebuilds = state.rebuilds;
        sim.dt_proposal = state.dt_proposal.unwrap_or(0.0);
        sim.rejected = state.rejected;
        sim.step_limits = state.step_limits;
        if let Some(l) = state.proposal_limit {
            sim.proposal_limit = l;
        }
        if let Some(b) = state.box_strain {
            sim.set_box_strain(b);
        }
        if let Some((kn, kt)) = state.stiffness {
            sim.set_stiffness(kn, kt);
        }
        if let Some(images) = &state.images {
            if images.len() != sim.particles.len() {
                return Err(ResumeError::Checkpoint(format!("{} images for {} particles", images.len(), sim.particles.len())));
            }
            sim.set_images(images);
        }
        sim.balance.restore_histories(&state.contacts);
        match (state.brownian_stream, sim.brownian.as_mut()) {
            (Some(pos), Some(b)) => b.set_stream_position(pos),
            (None, None) => {}
            (Some(_), None) => {
                return Err(ResumeError::Checkpoint(
                    "the checkpoint holds a Brownian random stream but the run has no Brownian forces".into(),
                ))
            }
            (None, Some(_)) => {
                return Err(ResumeError::Checkpoint(
                    "the run has Brownian forces but the checkpoint holds no position of their random stream".into(),
                ))
            }
        }
        Ok(sim)
    }

    /// The box; its Lees-Edwards offset follows the box strain.
    pub fn simbox(&self) -> &SimBox {
        &self.simbox
    }

    /// The particles (positions always in the primary box).
    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    /// Each particle's image counts `[n_x, n_y, n_z]` along the box's edge vectors `(lx, 0, 0)`,
    /// `(le_offset, ly, 0)`, `(0, 0, lz)` (those of H5MD's `image` and of the `edges` oobleck
    /// writes): `position + n_x (lx, 0, 0) + n_y (le_offset, ly, 0) + n_z (0, 0, lz)` is the
    /// particle's position in the unbounded sheared suspension, continuous in time, so that
    /// displacements (and diffusion along the gradient) can be recovered from the frames.
    pub fn images(&self) -> Vec<[i32; 3]> {
        box_frame_images(&self.images, self.box_strain, &self.simbox)
    }

    /// The image counts of [`Simulation::last_positions`], along the edge vectors of the box
    /// those positions were in (the box at the start of the last step).
    pub fn last_images(&self) -> &[[i32; 3]] {
        &self.last_images
    }

    /// Set the image counts, given along the box's edge vectors as [`Simulation::images`]
    /// returns them (e.g. those of the packing a run continues from).
    pub fn set_images(&mut self, images: &[[i32; 3]]) {
        assert_eq!(images.len(), self.particles.len(), "one image per particle");
        let k = offset_wraps(self.box_strain, &self.simbox);
        self.images = images.iter().map(|&[nx, ny, nz]| [nx - ny * k, ny, nz]).collect();
    }

    /// Move the particles to `positions` (one per particle, in the primary box), e.g. to
    /// repeat a step from the same configuration; the neighbour list is rebuilt for them.
    pub fn set_positions(&mut self, positions: &[Vec3]) -> Result<(), StepError> {
        assert_eq!(positions.len(), self.particles.len(), "one position per particle");
        self.particles.position.clear();
        self.particles.position.extend_from_slice(positions);
        let t0 = Instant::now();
        let pairs = self.relist();
        self.balance.set_pairs(pairs).map_err(|source| StepError::Balance { step: self.step, strain: self.strain, source })?;
        self.times.neighbour += t0.elapsed().as_secs_f64();
        Ok(())
    }

    /// Accumulated strain (grows through a shear reversal), the clock of outputs.
    pub fn strain(&self) -> f64 {
        self.strain
    }

    /// Signed box strain `int gamma_dot dt`: the Lees-Edwards offset follows it.
    pub fn box_strain(&self) -> f64 {
        self.box_strain
    }

    /// Time, units of 1/gamma_dot.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Under error control, the step proposed for the next one by the last error estimate
    /// (units of time); `None` before the first estimate or without error control.
    pub fn dt_proposal(&self) -> Option<f64> {
        (self.dt_proposal > 0.0).then_some(self.dt_proposal)
    }

    /// Steps rejected by the error control and retried with a shorter step.
    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    /// Accepted steps by the rule that set them ([`crate::step_limit`]).
    pub fn step_limits(&self) -> &StepLimitCounts {
        &self.step_limits
    }

    /// What set the error control's proposal for the next step (meaningful with
    /// [`Simulation::dt_proposal`]).
    pub fn proposal_limit(&self) -> StepLimit {
        self.proposal_limit
    }

    /// Number of neighbour-list rebuilds.
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    /// Time spent per phase.
    pub fn times(&self) -> PhaseTimes {
        self.times
    }

    /// Non-affine velocities of the last accepted configuration (with Brownian forces the
    /// deterministic ones, without the response to the noise: see [`Simulation::step_velocities`]).
    pub fn velocities(&self) -> &Velocities {
        &self.velocities
    }

    /// The velocities that moved the particles in the last step (with Brownian forces they
    /// include the noise; [`Simulation::velocities`] holds the deterministic ones of the start).
    pub fn step_velocities(&self) -> &Velocities {
        &self.step_velocities
    }

    /// With Brownian forces: the response to the last step's Brownian force at its start
    /// configuration (the Euler velocity of the noise; empty without).
    pub fn start_noise_velocities(&self) -> &Velocities {
        &self.start_noise_velocities
    }

    /// When set, the next steps keep a copy of the pair states of their starting
    /// configuration ([`Simulation::start_states`]).
    pub fn set_record_start_states(&mut self, record: bool) {
        self.record_start_states = record;
    }

    /// The deliberate fault armed ([`crate::fault`]).
    pub fn fault(&self) -> Option<crate::fault::Fault> {
        self.fault
    }

    /// Arm a deliberate fault, fired in the step it names ([`crate::fault`]; tests of the
    /// failure path), or disarm with None.
    pub fn set_fault(&mut self, fault: Option<crate::fault::Fault>) {
        self.fault = fault;
    }

    /// Positions at the start of the last step taken (the configuration that
    /// [`Simulation::velocities`] and the first solve's pair states describe).
    pub fn last_positions(&self) -> &[Vec3] {
        &self.last_positions
    }

    /// Solve the force balance at the current configuration without moving: afterwards
    /// [`Simulation::last_positions`], [`Simulation::velocities`] (deterministic) and
    /// [`Simulation::start_states`] describe the current state, as they describe the start
    /// of a step after [`Simulation::step`]. The frame of a run's final state.
    pub fn observe(&mut self) -> Result<(), StepError> {
        self.maybe_rebuild()?;
        let simbox = self.simbox.clone();
        let positions = self.particles.position.clone();
        self.velocities = self.solve_at(&simbox, &positions)?;
        self.start_states.clear();
        self.start_states.extend_from_slice(self.balance.states());
        self.last_positions = positions;
        self.last_images = self.images();
        Ok(())
    }

    /// Pair states at the start of the last step, kept when [`Simulation::set_record_start_states`] was set.
    pub fn start_states(&self) -> &[crate::assembly::PairState] {
        &self.start_states
    }

    /// The force balance (pair states of the last solve, matrix statistics).
    pub fn balance(&self) -> &ForceBalance {
        &self.balance
    }

    /// Rebuild the neighbour list and drop all solver state (factor, CG warm start), so the
    /// simulation continues exactly as one created afresh from the current state would:
    /// used at checkpoints to make resumed runs bit-for-bit identical.
    pub fn reset_solver(&mut self) -> Result<(), StepError> {
        let kept = self.balance.contact_histories();
        let pairs = self.relist();
        self.balance = ForceBalance::new(self.balance.model().clone(), &self.particles.radius, &self.particles.species, pairs)
            .map_err(|source| StepError::Balance { step: self.step, strain: self.strain, source })?;
        self.balance.restore_histories(&kept);
        Ok(())
    }

    /// The Brownian noise (thermal energy and random stream), when Brownian forces are on.
    pub fn noise(&self) -> Option<&BrownianNoise> {
        self.brownian.as_ref()
    }

    /// Continue the Brownian random stream from `pos` (from a checkpoint); no-op without.
    pub fn set_noise_position(&mut self, pos: u128) {
        if let Some(b) = self.brownian.as_mut() {
            b.set_stream_position(pos);
        }
    }

    /// Fix the particles of `group` (0 mobile, `g >= 1` fixed in group `g`, one entry per
    /// particle): each group moves rigidly with the flow at its mean height and does not
    /// spin ([`crate::assembly::fixed`]); the pair list is rebuilt without the pairs of two
    /// fixed particles. Simple shear under rate control only, without Brownian forces and
    /// with a stress split by force (not the C++ LF-DEM code's split by source).
    pub fn set_fixed_groups(&mut self, group: &[u32]) -> Result<(), StepError> {
        let model = self.balance.model();
        let refuse = |reason: &'static str| Err(StepError::Fixed { reason });
        if group.len() != self.particles.len() {
            return refuse("one fixed group per particle is needed");
        }
        if group.iter().all(|&g| g == 0) {
            return Ok(());
        }
        if !model.flow.is_simple_shear() {
            return refuse("fixed particles (walls) move with simple shear; flow.type must be \"simple-shear\"");
        }
        if !matches!(model.drive, Drive::Rate(_)) {
            return refuse("fixed particles (walls) need rate control: under stress control the walls' speed would follow the balance");
        }
        if self.brownian.is_some() || model.split_by_source {
            return refuse("fixed particles (walls) are not available with Brownian forces or with contact.model = \"lfdem\"");
        }
        let omega = model.flow.vorticity();
        let fixed = crate::assembly::FixedParticles::new(group.to_vec(), &self.particles.position, omega);
        self.balance.set_fixed(fixed);
        // a fresh list and balance, as at a checkpoint: a resumed run sets its groups the same way
        self.reset_solver()
    }

    /// The fixed particles (none unless [`Simulation::set_fixed_groups`] set some).
    pub fn fixed(&self) -> &crate::assembly::FixedParticles {
        &self.balance.model().fixed
    }

    /// Set the signed box strain (and with it the Lees-Edwards offset), e.g. from a checkpoint.
    pub fn set_box_strain(&mut self, box_strain: f64) {
        self.box_strain = box_strain;
        self.simbox.set_strain(box_strain);
    }

    /// Apply a constant external force to each particle from the next step on (one per
    /// particle, force units; empty for none): see [`BalanceModel::external_force`].
    pub fn set_external_forces(&mut self, forces: Vec<Vec3>) {
        assert!(forces.is_empty() || forces.len() == self.particles.len(), "one external force per particle");
        self.balance.set_external_force(forces);
    }

    /// Impose another rate or stress from the next step on (see [`crate::protocol`]).
    pub fn set_drive(&mut self, drive: Drive) {
        self.balance.set_drive(drive);
    }

    /// Current spring stiffnesses `(kn, kt)` (kt = 0 without friction), force per a.
    pub fn stiffness(&self) -> (f64, f64) {
        let law = self.balance.model().contact;
        (law.kn, law.kt())
    }

    /// Change the spring stiffnesses (adaptation, or restoring a checkpoint); the dashpots
    /// keep their relaxation times and the step limit of the springs follows.
    pub fn set_stiffness(&mut self, kn: f64, kt: f64) {
        let law = self.balance.model().contact.with_stiffness(kn, kt);
        self.balance.set_contact_law(law);
        self.dt_spring = SpringStepLimits::new(self.balance.model(), &self.particles, self.step_params.spring_step_fraction);
    }

    /// Set the contact histories (from a checkpoint), keyed by pair.
    pub fn restore_contacts(&mut self, kept: &[((u32, u32), crate::contact::ContactHistory)]) {
        self.balance.restore_histories(kept);
    }

    /// Re-bin the particles, list the pairs within range plus the skin, and restart the
    /// drift bookkeeping of the rebuild criterion.
    fn relist(&mut self) -> Vec<(u32, u32)> {
        self.cells.rebuild(&self.simbox, &self.particles.position);
        let pairs = list_pairs(&self.cells, &self.simbox, &self.particles, self.balance.model(), self.skin);
        self.drift.iter_mut().for_each(|d| *d = Vec3::zeros());
        self.strain_at_rebuild = self.strain;
        self.rebuilds += 1;
        pairs
    }

    fn maybe_rebuild(&mut self) -> Result<(), StepError> {
        let max_drift = self.drift.iter().map(|d| d.norm()).fold(0.0, f64::max);
        if 2.0 * max_drift + self.balance.model().flow.affine_stretch(self.strain - self.strain_at_rebuild) * self.list_range_max
            <= self.skin
        {
            return Ok(());
        }
        let t0 = Instant::now();
        let pairs = self.relist();
        self.balance.set_pairs(pairs).map_err(|source| StepError::Balance { step: self.step, strain: self.strain, source })?;
        self.times.neighbour += t0.elapsed().as_secs_f64();
        Ok(())
    }

    fn solve_at(&mut self, simbox: &SimBox, positions: &[Vec3]) -> Result<Velocities, StepError> {
        let t0 = Instant::now();
        let v = self
            .balance
            .solve(simbox, positions, &self.particles.radius, &self.particles.species)
            .map_err(|source| StepError::Balance { step: self.step, strain: self.strain, source })?;
        self.times.solve += t0.elapsed().as_secs_f64();
        Ok(v)
    }

    /// Observables of the configuration whose pairs the balance evaluated last (`census`:
    /// its counts, [`ForceBalance::census`]).
    fn snapshot(&mut self, v: &Velocities, census: PairCensus) -> Result<Snapshot, StepError> {
        let t0 = Instant::now();
        let stresslets = if self.balance.model().split_by_source {
            self.balance.stresslets_by_source(v, &self.particles.radius).map_err(|e| self.balance_error(e))?
        } else {
            self.balance.stresslets(v, &self.particles.radius)
        };
        let mut s = Snapshot { stresslets, census, min_gap: self.balance.min_gap(), gamma_dot: v.gamma_dot, ..Default::default() };
        s.max_stretch = self.balance.histories().iter().flatten().map(|h| h.stretch.norm()).fold(0.0, f64::max);
        if self.balance.model().fixed.any() {
            s.fixed_forces = self.balance.fixed_group_forces(v);
        }
        self.times.stress += t0.elapsed().as_secs_f64();
        Ok(s)
    }

    /// The census of the configuration the balance evaluated last; a runaway overlap (the
    /// largest beyond [`MAX_OVERLAP`] of the smaller radius) is an error.
    fn census_checked(&self) -> Result<PairCensus, StepError> {
        let census = self.balance.census(&self.particles.radius);
        match census.worst {
            Some((p, q)) if census.max_overlap > MAX_OVERLAP => {
                Err(StepError::RunawayOverlap { step: self.step, strain: self.strain, overlap: census.max_overlap, p, q })
            }
            _ => Ok(census),
        }
    }

    /// The step for the deterministic velocities `v0` of the start configuration, not going
    /// beyond `strain_limit` under rate control (see the module docs).
    fn choose_dt(&self, v0: &Velocities, frictional: usize, strain_limit: f64) -> Result<(f64, StepLimit), StepError> {
        let t = &self.step_params;
        let (mut dt, mut limit) = if t.dt_fixed > 0.0 {
            (t.dt_fixed, StepLimit::Fixed)
        } else {
            // dt_max bounds the strain of a step (the step itself in rate units)
            let dt_max = if v0.gamma_dot.abs() > 0.0 { t.dt_max / v0.gamma_dot.abs() } else { t.dt_max };
            let (dt, speed, limit) = if self.error_controlled() && self.dt_proposal > 0.0 {
                (self.dt_proposal, 0.0, self.proposal_limit)
            } else {
                let contacts = contact_step_speed(&mut self.balance.contact_speeds(v0), v0.du.len(), t.disp_fraction, t.disp_cap);
                let speed = step_speed(v0, t.disp_fraction, t.disp_cap).max(contacts);
                (if speed > 0.0 { t.disp_max / speed } else { dt_max }, speed, StepLimit::Displacement)
            };
            if dt < t.dt_min {
                return Err(StepError::StepTooSmall { step: self.step, strain: self.strain, dt, dt_min: t.dt_min, speed });
            }
            // the friction springs' limit applies while a contact is frictional, and with
            // implicit springs only to the rolling springs
            let dt_spring = if frictional > 0 { self.dt_spring.limit(self.implicit_time() > 0.0) } else { f64::INFINITY };
            [(dt_max, StepLimit::DtMax), (dt_spring, StepLimit::Springs), (self.dt_brownian, StepLimit::Brownian)]
                .into_iter()
                .fold((dt, limit), |(dt, limit), (bound, by)| if bound < dt { (bound, by) } else { (dt, limit) })
        };
        if !matches!(self.balance.model().drive, Drive::Stress(_)) && v0.gamma_dot != 0.0 {
            // land exactly on the next output strain
            let remaining = strain_limit - self.strain;
            if dt * v0.gamma_dot.abs() >= remaining {
                dt = remaining / v0.gamma_dot.abs();
                limit = StepLimit::Landing;
            }
        }
        Ok((dt, limit))
    }

    /// Make the balance fail in this step when the armed fault names it ([`crate::fault`]).
    fn arm_fault(&mut self) {
        if let Some(f) = self.fault.filter(|f| f.step == self.step) {
            self.balance.inject_fault(f.kind);
        }
    }

    fn balance_error(&self, source: BalanceError) -> StepError {
        StepError::Balance { step: self.step, strain: self.strain, source }
    }

    /// The time over which the sticking springs act implicitly in the next step
    /// ([`StepParams::implicit_springs`]): the step the error control proposes, 0 before it
    /// proposes one and without implicit springs.
    fn implicit_time(&self) -> f64 {
        if self.step_params.implicit_springs && self.error_controlled() {
            self.dt_proposal
        } else {
            0.0
        }
    }

    /// The step tolerance as [`Simulation::from_packing`] resolved it, units of a (0 = the
    /// displacement rule).
    fn tolerance(&self) -> f64 {
        self.step_params.tolerance.expect("Simulation::from_packing resolves the step tolerance")
    }

    /// Whether the step follows the error estimate ([`StepParams::tolerance`]): a tolerance,
    /// an adaptive deterministic step and an integrator with a second solve.
    fn error_controlled(&self) -> bool {
        let t = &self.step_params;
        self.tolerance() > 0.0 && t.dt_fixed == 0.0 && self.brownian.is_none() && t.integrator != Integrator::Euler
    }

    /// Take one step, not going beyond `strain_limit` (rate control). On error the state is unchanged.
    /// Under error control a step whose error estimate exceeds the tolerance is retried with a
    /// shorter one from the same start (the start's solve is kept).
    pub fn step(&mut self, strain_limit: f64) -> Result<StepReport, StepError> {
        let start = self.start_step(strain_limit)?;
        if self.brownian.is_some() {
            return self.step_brownian(start);
        }
        let StepStart { simbox, positions, start_history, v0, snapshot, mut dt, mut limit, start_strain, start_box_strain, .. } = start;
        let v = loop {
            let v = match self.step_params.integrator {
                Integrator::Euler => v0.clone(),
                Integrator::PredictorCorrector | Integrator::Midpoint => {
                    let v1 = self.second_solve(&simbox, &positions, &start_history, &v0, dt)?;
                    let v = self.step_velocities_of(&v0, &v1);
                    if self.error_controlled() {
                        let (ratio, term) = self.error_ratio(&v0, &v1, &v, dt, &simbox, &positions);
                        if ratio > REJECT_RATIO {
                            let shorter = retry_step(dt, ratio);
                            if shorter < self.step_params.dt_min {
                                return Err(StepError::ErrorTooLarge {
                                    step: self.step,
                                    strain: self.strain,
                                    dt: shorter,
                                    dt_min: self.step_params.dt_min,
                                    ratio,
                                });
                            }
                            self.rejected += 1;
                            self.dt_proposal = shorter;
                            self.proposal_limit = term;
                            (dt, limit) = (shorter, term);
                            continue;
                        }
                        self.proposal_limit = proposal_limit(dt, self.dt_proposal, ratio, term);
                        self.dt_proposal = next_proposal(dt, self.dt_proposal, ratio);
                    }
                    v
                }
            };
            break v;
        };
        self.finish_step(&simbox, positions, &v, dt, limit);
        self.velocities = v0;
        self.step_velocities = v;
        Ok(StepReport { dt, start_strain, start_box_strain, snapshot })
    }

    /// The velocities a predictor-corrector or midpoint step moves with, from the start's
    /// `v0` and the second solve's `v1`: their mean (Heun) or `v1` (midpoint); under rate
    /// control at exactly the imposed rate, without round-off.
    fn step_velocities_of(&self, v0: &Velocities, v1: &Velocities) -> Velocities {
        let mut v = if self.step_params.integrator == Integrator::Midpoint { v1.clone() } else { Velocities::combine(0.5, v0, 0.5, v1) };
        if !matches!(self.balance.model().drive, Drive::Stress(_)) {
            v.gamma_dot = v0.gamma_dot;
        }
        v
    }

    /// The second solve of a predictor-corrector or midpoint step of `dt` from `positions`
    /// in `simbox` with start velocities `v0`: the velocities at the end of the Euler
    /// predictor (Heun) or at its midpoint. The contact histories are those of the start again afterwards.
    fn second_solve(
        &mut self,
        simbox: &SimBox,
        positions: &[Vec3],
        start_history: &[Option<ContactHistory>],
        v0: &Velocities,
        dt: f64,
    ) -> Result<Velocities, StepError> {
        let t_pred = if self.step_params.integrator == Integrator::Midpoint { 0.5 * dt } else { dt };
        let mut pred_box = simbox.clone();
        pred_box.set_strain(self.box_strain + v0.gamma_dot * t_pred);
        let predicted = advance(&self.balance.model().flow, &pred_box, positions, &v0.du, v0.gamma_dot, t_pred, None);
        let h = self.balance.advance_histories(simbox, positions, &pred_box, &predicted, &self.particles.radius, v0, t_pred);
        self.balance.set_histories(h);
        self.balance.extrapolate_next(t_pred);
        let v1 = self.solve_at(&pred_box, &predicted);
        self.balance.set_histories(start_history.to_vec());
        v1
    }

    /// The error estimate of a step `dt` with start velocities `v0`, second-solve velocities
    /// `v1` and step velocities `v` ([`Simulation::step_velocities_of`]), over
    /// [`StepParams::tolerance`]: the difference between the step and the Euler step
    /// (Hairer, Norsett & Wanner, sec. II.4, the embedded pair of orders 1 and 2),
    /// `dt |v - v0|` for each particle's non-affine displacement (`dt/2 |v1 - v0|`
    /// predictor-corrector, `dt |v1 - v0|` midpoint), and for each frictional contact the
    /// difference of the springs the two carry to the step's end, counted as the normal
    /// displacement that changes the normal spring's force as much ([`ForceBalance::contact_errors`]: the tangential stretch
    /// `kt / kn` times; from the start `(simbox, positions)`); the overlaps change by the
    /// particles' relative displacement and so are bounded by twice the particles' error.
    /// The particles' and contacts' errors follow the rule of [`step_speed`] (all but
    /// `disp_fraction` of them within the estimate, none beyond `disp_cap` times it). Under
    /// stress control the error of the strain rate is counted over a contact separation
    /// `2 a_max`. With the ratio, the term that set it.
    fn error_ratio(
        &self,
        v0: &Velocities,
        v1: &Velocities,
        v: &Velocities,
        dt: f64,
        simbox: &SimBox,
        positions: &[Vec3],
    ) -> (f64, StepLimit) {
        let t = &self.step_params;
        let weight = if t.integrator == Integrator::Midpoint { dt } else { 0.5 * dt };
        let n = v0.du.len();
        let mut particles: Vec<f64> = v0.du.iter().zip(&v1.du).map(|(a, b)| (b - a).norm()).collect();
        let exceed = exceed_allowed(t.disp_fraction, n);
        let mut contacts = self.balance.contact_errors(v0, v, dt, simbox, positions, &self.particles.radius);
        let terms = [
            (weight * rule_speed(&mut particles, exceed, t.disp_cap), StepLimit::ErrorParticles),
            (rule_speed(&mut contacts, exceed, t.disp_cap), StepLimit::ErrorContacts),
            (weight * ((v1.gamma_dot - v0.gamma_dot).abs() * 2.0 * self.a_max), StepLimit::ErrorShearRate),
        ];
        let (err, term) = terms.into_iter().fold((0.0, StepLimit::ErrorParticles), |a, b| if b.0 > a.0 { b } else { a });
        (err / self.tolerance(), term)
    }

    /// Move the particles from `positions` in `simbox` with `v` over `dt` (set by `limit`),
    /// advance the contact histories, the drift bookkeeping, strains, time and step counts.
    fn finish_step(&mut self, simbox: &SimBox, positions: Vec<Vec3>, v: &Velocities, dt: f64, limit: StepLimit) {
        let mut end_box = simbox.clone();
        let end_box_strain = self.box_strain + v.gamma_dot * dt;
        end_box.set_strain(end_box_strain);
        let wraps = offset_wraps(end_box_strain, &end_box);
        self.last_images = box_frame_images(&self.images, self.box_strain, simbox);
        if let (Some(p0), Some(p1)) = (simbox.remap_periods(), end_box.remap_periods()) {
            // a Kraynik-Reinelt remap within the step: the counts go to the new basis
            if p1 != p0 {
                self.images.iter_mut().for_each(|c| *c = end_box.remap_image_counts(*c, p1 - p0));
            }
        }
        let end_positions =
            advance(&self.balance.model().flow, &end_box, &positions, &v.du, v.gamma_dot, dt, Some((&mut self.images, wraps)));
        let h = self.balance.advance_histories(simbox, &positions, &end_box, &end_positions, &self.particles.radius, v, dt);
        self.balance.set_histories(h);
        self.particles.position = end_positions;
        for (d, u) in self.drift.iter_mut().zip(&v.du) {
            *d += u * dt;
        }
        // accumulated strain runs forward in the imposed direction
        self.strain += self.balance.model().drive.direction() * v.gamma_dot * dt;
        self.box_strain += v.gamma_dot * dt;
        self.simbox = end_box;
        self.time += dt;
        self.last_dt = dt;
        self.step += 1;
        self.step_limits.count(limit);
        self.last_positions = positions;
    }

    /// The start of a step, shared by both schemes: rebuild the neighbour list if due, arm
    /// a fault, solve the deterministic velocities at the current configuration (with
    /// Brownian forces through an exact factorisation, from which the noise is drawn later),
    /// check the overlaps, observe, and choose the step (from the configuration only, not
    /// from any noise).
    fn start_step(&mut self, strain_limit: f64) -> Result<StepStart, StepError> {
        self.maybe_rebuild()?;
        self.arm_fault();
        let simbox = self.simbox.clone();
        let positions = self.particles.position.clone();
        let start_history = self.balance.histories().to_vec();
        let (v0, parts0) = if self.brownian.is_some() {
            let t0 = Instant::now();
            let (radius, species) = (&self.particles.radius, &self.particles.species);
            self.balance.assemble_at(&simbox, &positions, radius, species);
            self.balance.factorize_exact().map_err(|e| self.balance_error(e))?;
            let parts0 = self.balance.solve_deterministic(&simbox, &self.particles.radius).map_err(|e| self.balance_error(e))?;
            let det0 = self.balance.drive_velocities(&parts0, 0.0).map_err(|e| self.balance_error(e))?;
            self.times.solve += t0.elapsed().as_secs_f64();
            (det0, Some(parts0))
        } else {
            if self.step_params.integrator == Integrator::Euler && self.last_dt > 0.0 {
                self.balance.extrapolate_next(self.last_dt);
            }
            self.balance.set_implicit_time(self.implicit_time());
            (self.solve_at(&simbox, &positions)?, None)
        };
        let census = self.census_checked()?;
        let snapshot = self.snapshot(&v0, census)?;
        if self.record_start_states {
            self.start_states.clear();
            self.start_states.extend_from_slice(self.balance.states());
        }
        let (dt, limit) = self.choose_dt(&v0, snapshot.census.frictional, strain_limit)?;
        Ok(StepStart {
            simbox,
            positions,
            start_history,
            v0,
            parts0,
            snapshot,
            dt,
            limit,
            start_strain: self.strain,
            start_box_strain: self.box_strain,
        })
    }

    /// The rest of a step of the Brownian midpoint scheme ([`crate::brownian`]) from its
    /// start. On error the state is unchanged (the random stream has advanced).
    fn step_brownian(&mut self, start: StepStart) -> Result<StepReport, StepError> {
        let StepStart { simbox, positions, start_history, v0: det0, parts0, mut snapshot, dt, limit, start_strain, start_box_strain } =
            start;
        let parts0 = parts0.expect("a Brownian step starts with the deterministic parts");
        let radius = self.particles.radius.clone();
        let species = self.particles.species.clone();
        let stress_c = 6.0 * std::f64::consts::PI / simbox.stress_volume();
        let t0 = Instant::now();
        let noise = self.brownian.as_mut().expect("a Brownian step has noise");
        let f_b = self.balance.brownian_force(noise, dt);
        let vb0 = self.balance.solve_force(&f_b).map_err(|e| self.balance_error(e))?;
        let s0 = self.balance.response_stresslet(&vb0, &radius);
        let det0b = self.balance.drive_velocities(&parts0, s0[(0, 1)] * stress_c).map_err(|e| self.balance_error(e))?;
        let v0 = Velocities::combine(1.0, &det0b, 1.0, &vb0);
        let stress_control = matches!(self.balance.model().drive, Drive::Stress(_));
        let v = match self.step_params.integrator {
            // no drift correction: only for demonstrating its absence (a scene refuses it)
            Integrator::Euler => v0.clone(),
            _ => {
                let half = 0.5 * dt;
                let mut mid_box = simbox.clone();
                mid_box.set_strain(self.box_strain + v0.gamma_dot * half);
                let mid = advance(&self.balance.model().flow, &mid_box, &positions, &v0.du, v0.gamma_dot, half, None);
                let h = self.balance.advance_histories(&simbox, &positions, &mid_box, &mid, &radius, &v0, half);
                self.balance.set_histories(h);
                let b = &mut self.balance;
                let solved = (|| {
                    b.assemble_at(&mid_box, &mid, &radius, &species);
                    let parts = b.solve_deterministic(&mid_box, &radius)?;
                    let vb = b.solve_force(&f_b)?;
                    let s_mid = b.response_stresslet(&vb, &radius);
                    let det = b.drive_velocities(&parts, s_mid[(0, 1)] * stress_c)?;
                    Ok::<_, BalanceError>((det, vb, s_mid))
                })();
                self.balance.set_histories(start_history);
                let (det_mid, vb_mid, s_mid) = solved.map_err(|e| self.balance_error(e))?;
                // the stress of the step: deterministic parts at the midpoint, and the
                // Brownian stress as the midpoint change of the noise's stresslet
                snapshot.stresslets = self.balance.stresslets(&det_mid, &radius);
                snapshot.stresslets.brownian = s_mid - s0;
                snapshot.gamma_dot = det_mid.gamma_dot;
                let mut v = Velocities::combine(1.0, &det_mid, 1.0, &vb_mid);
                if !stress_control {
                    v.gamma_dot = v0.gamma_dot;
                }
                v
            }
        };
        self.times.solve += t0.elapsed().as_secs_f64();
        self.finish_step(&simbox, positions, &v, dt, limit);
        self.velocities = det0;
        self.step_velocities = v;
        self.start_noise_velocities = vb0;
        Ok(StepReport { dt, start_strain, start_box_strain, snapshot })
    }
}

/// The step the error control proposes after an accepted step `dt` whose error estimate
/// was `ratio` times the tolerance, the last proposal having been `proposed` (0: none): the
/// step predicted to make `ERROR_SAFETY` times the tolerance (the estimate grows like
/// `dt^2`), at most [`STEP_GROWTH_MAX`] times the larger of `dt` and the last proposal (a
/// step shortened to land on an output strain does not hold the next one back), at least
/// [`STEP_SHRINK_MIN`] times `dt`.
pub fn next_proposal(dt: f64, proposed: f64, ratio: f64) -> f64 {
    predicted_step(dt, ratio).min(growth_cap(dt, proposed)).max(STEP_SHRINK_MIN * dt)
}

/// What set the proposal [`next_proposal`]`(dt, proposed, ratio)`: the growth limit when it
/// held the prediction back, else `term`, the error estimate's largest term.
pub fn proposal_limit(dt: f64, proposed: f64, ratio: f64, term: StepLimit) -> StepLimit {
    if predicted_step(dt, ratio) > growth_cap(dt, proposed) {
        StepLimit::Growth
    } else {
        term
    }
}

/// The step predicted to make `ERROR_SAFETY` times the tolerance after a step `dt` whose
/// estimate was `ratio` times it (the estimate grows like `dt^2`); unbounded without error.
fn predicted_step(dt: f64, ratio: f64) -> f64 {
    if ratio > 0.0 {
        dt * ERROR_SAFETY / ratio.sqrt()
    } else {
        f64::INFINITY
    }
}

/// The largest proposal after a step `dt` whose last proposal was `proposed`.
fn growth_cap(dt: f64, proposed: f64) -> f64 {
    STEP_GROWTH_MAX * dt.max(proposed)
}

/// The step to retry a rejected step `dt` with, whose error estimate was `ratio` times the
/// tolerance: the error of a step that crosses a contact's formation or a stick-slip
/// transition is a jump of the velocity times the step, linear in `dt` rather than
/// quadratic, so the retry shrinks like `1 / ratio` (at least by [`STEP_SHRINK_MIN`]).
pub fn retry_step(dt: f64, ratio: f64) -> f64 {
    dt * (ERROR_SAFETY / ratio).max(STEP_SHRINK_MIN)
}

/// How many particles, or frictional contacts, may move farther than `disp_max` in a step
/// under [`StepParams::disp_fraction`] `= fraction` in a system of `n_particles`: `floor(fraction N)`.
pub fn exceed_allowed(fraction: f64, n_particles: usize) -> usize {
    (fraction * n_particles as f64).floor() as usize
}

/// The step rule on a set of speeds: the speed exceeded by `exceed` of them, or, if larger,
/// the fastest one's divided by `cap`; with `exceed = 0` the fastest (0 for no speeds).
/// Reorders `speeds`.
pub fn rule_speed(speeds: &mut [f64], exceed: usize, cap: f64) -> f64 {
    if exceed == 0 {
        return speeds.iter().copied().fold(0.0, f64::max);
    }
    if exceed >= speeds.len() {
        return speeds.iter().copied().fold(0.0, f64::max) / cap;
    }
    // the faster ones end up before the selected one
    let (faster, kth, _) = speeds.select_nth_unstable_by(exceed, |a, b| b.total_cmp(a));
    let kth = *kth;
    kth.max(faster.iter().copied().fold(kth, f64::max) / cap)
}

/// The speed that sets the step `disp_max / speed` by the particles: the speed exceeded by
/// `floor(fraction N)` of the `N` particles, or, if larger, the fastest one's divided by
/// `cap`. With `fraction N < 1` it is the fastest particle's (LF-DEM's rule, Mari et al.
/// 2014). The fastest of `N` samples grows with `N` (about like `ln N` for the
/// exponential-like tails of the non-affine speeds), so with the fastest-particle rule a
/// larger system takes more steps per strain for the same displacement statistics; this
/// rule keeps those statistics of a system of `1 / fraction` particles at any size, with
/// `cap` bounding the outliers.
pub fn step_speed(v: &Velocities, fraction: f64, cap: f64) -> f64 {
    rule_speed(&mut v.speeds(), exceed_allowed(fraction, v.du.len()), cap)
}

/// The speed that sets the step by the frictional contacts' sliding (and rolling) speeds
/// `contact_speeds`, in a system of `n_particles`: the same rule as [`step_speed`] with
/// the same number `floor(fraction N)` allowed beyond `disp_max`, so that a larger system
/// keeps the sliding statistics per step of a system of `1 / fraction` particles; below
/// `1 / fraction` particles the fastest contact's.
pub fn contact_step_speed(contact_speeds: &mut [f64], n_particles: usize, fraction: f64, cap: f64) -> f64 {
    rule_speed(contact_speeds, exceed_allowed(fraction, n_particles), cap)
}

/// The largest steps the friction springs allow, units of time (infinite without friction
/// or with `fraction` 0): `fraction` of the shortest relaxation time of a friction spring
/// against the resistance that damps it, `(gamma_t + R/2) / kt` for sliding and
/// `(R_rot/2) / (a_pq^2 kr)` for rolling, with the one-body drags `R`, `R_rot` of the
/// smallest sphere as lower bounds of that resistance (explicit integration of a spring is
/// stable below twice its relaxation time).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpringStepLimits {
    /// The sliding springs' limit.
    pub sliding: f64,
    /// The rolling springs' limit (infinite without rolling friction).
    pub rolling: f64,
}

impl SpringStepLimits {
    /// The limits of the springs of `model` for `particles`.
    pub fn new(model: &BalanceModel, particles: &Particles, fraction: f64) -> Self {
        let mut limits = SpringStepLimits { sliding: f64::INFINITY, rolling: f64::INFINITY };
        let Some(f) = model.contact.friction else { return limits };
        if fraction == 0.0 {
            return limits;
        }
        let a_min = particles.radius.iter().cloned().fold(f64::INFINITY, f64::min);
        // the stiffest pair: the lfdem model's springs grow with the pair's mean radius
        let a_max = particles.radius.iter().cloned().fold(0.0, f64::max);
        let scale = model.contact.stiffness_scale_of(a_max, a_max);
        let ob = model.one_body;
        let drag = ob.fu * crate::onebody::translational_drag(a_min);
        limits.sliding = fraction * (f.gamma_t + 0.5 * drag) / (f.kt * scale);
        if f.mu_rolling > 0.0 {
            let a_pq = 0.5 * a_min;
            let rot = ob.tw * crate::onebody::rotational_drag(a_min);
            limits.rolling = fraction * 0.5 * rot / (a_pq * a_pq * f.kr * scale);
        }
        limits
    }

    /// The limit of a step whose sliding springs act implicitly (`implicit`: only the
    /// rolling springs' limit) or explicitly (the smaller of both).
    pub fn limit(&self, implicit: bool) -> f64 {
        if implicit {
            self.rolling
        } else {
            self.sliding.min(self.rolling)
        }
    }
}

/// Whole box lengths by which the unwrapped offset `box_strain ly` exceeds the `le_offset`
/// of `b` (the box at that box strain, its offset kept in `[0, lx)`).
fn offset_wraps(box_strain: f64, b: &SimBox) -> i32 {
    if b.kr_lattice().is_some() {
        // a Kraynik-Reinelt box has no offset: its counts are along its current basis
        return 0;
    }
    ((box_strain * b.ly - b.le_offset) / b.lx).round() as i32
}

/// Image counts along the unwrapped edge vectors (offset `box_strain ly`) as counts along the
/// edge vectors of `b`, the box at that box strain: `n_y (unwrapped offset, ly, 0) =
/// n_y (le_offset, ly, 0) + n_y wraps (lx, 0, 0)`.
fn box_frame_images(images: &[[i32; 3]], box_strain: f64, b: &SimBox) -> Vec<[i32; 3]> {
    let k = offset_wraps(box_strain, b);
    images.iter().map(|&[nx, ny, nz]| [nx + ny * k, ny, nz]).collect()
}

/// Positions after a step `dt` with non-affine velocities `du` and rate `gamma_dot`
/// (constant over the step), carried by the imposed `flow` (its [`ImposedFlow::step_map`]; in shear
/// `x + du dt + e_x gamma_dot dt (y + du_y dt / 2)`), wrapped into `end_box`.
/// With `images = Some((counts, wraps))` the wrap's images are added to the counts along
/// the unwrapped edge vectors ([`Simulation`]'s `images`; `wraps`: whole box lengths by which
/// the unwrapped offset exceeds `end_box`'s).
fn advance(
    flow: &ImposedFlow,
    end_box: &SimBox,
    positions: &[Vec3],
    du: &[Vec3],
    gamma_dot: f64,
    dt: f64,
    mut images: Option<(&mut [[i32; 3]], i32)>,
) -> Vec<Vec3> {
    let step = flow.step_map(gamma_dot, dt);
    positions
        .iter()
        .zip(du)
        .enumerate()
        .map(|(i, (x, u))| {
            let mut y = step.apply(x, u);
            let [nx, ny, nz] = end_box.wrap(&mut y);
            if let Some((counts, wraps)) = images.as_mut() {
                // removed ny (le_offset, ly, 0) = ny (unwrapped offset, ly, 0) - ny wraps (lx, 0, 0)
                let c = &mut counts[i];
                c[0] += nx - ny * *wraps;
                c[1] += ny;
                c[2] += nz;
            }
            y
        })
        .collect()
}

/// Pairs within the interaction range plus the skin, `p < q`, in the cell list's order,
/// but those of two fixed particles ([`crate::assembly::fixed`]).
fn list_pairs(cells: &CellList, simbox: &SimBox, particles: &Particles, model: &BalanceModel, skin: f64) -> Vec<(u32, u32)> {
    let r = &particles.radius;
    cells
        .pairs(simbox, &particles.position, |i, j| model.interaction_range(r[i], r[j]) + skin)
        .into_iter()
        .filter(|&(i, j)| !model.fixed.both_fixed(i, j))
        .map(|(i, j)| (i as u32, j as u32))
        .collect()
}
