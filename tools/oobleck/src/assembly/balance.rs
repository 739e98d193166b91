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
//! `E_inf = gamma_dot E` and `Omega_inf = gamma_dot Omega` per unit rate come from the model's
//! imposed flow ([`crate::flow::ImposedFlow`]); under stress control the flow is simple shear.
//!
//! A Brownian step ([`crate::brownian`]) uses the parts separately: it assembles
//! ([`ForceBalance::assemble_at`]), factorises exactly ([`ForceBalance::factorize_exact`]),
//! solves the deterministic parts ([`ForceBalance::solve_deterministic`]), draws the
//! Brownian force from the factor ([`ForceBalance::brownian_force`]) and solves for its
//! response ([`ForceBalance::solve_force`]); [`ForceBalance::drive_velocities`] then fixes
//! the shear rate (under stress control the imposed stress also carries the stress of that
//!
//! [`ForceBalance`] coordinates parts that each own one job:
//! - [`super::pairs`]: pair evaluation (lubrication, contact, repulsion per listed pair) and
//!   the contact histories;
//! - [`super::assemble`]: `R` and the named right-hand sides of [`super::rhs`];
//! - [`super::strategy`]: the solve strategy (direct factor, reused factor as CG
//!   preconditioner, subdomains) with the warm starts of [`super::warm_start`];
//! - [`super::observe`]: stresslets (by force or by source) and per-pair forces;
//!
//! and itself the sequence of a solve, the drive (rate or stress), the Brownian draws and
//! the injection of faults ([`crate::fault`]).

use super::assemble::Assembly;
use super::dashpot_update::DashpotTerm;
use super::observe::Observation;
pub use super::observe::PairCensus;
use super::pairs::PairList;
use super::pattern::BlockPattern;
use super::rhs::Source;
use super::solver::SolveError;
use super::strategy::SolveStrategy;
use super::warm_start::Slot;
use crate::contact::{ContactHistory, ContactLaw};
use crate::fault::FaultKind;
use crate::stress::StressletSums;
use nalgebra::Matrix3;
use oobleck_geometry::{SimBox, Vec3};
use thiserror::Error;

pub use super::model::{BalanceModel, Drive, AUTO_DIRECT_MAX_PARTICLES};
pub use super::pairs::PairState;
pub use super::strategy::SolveStats;
pub use super::velocities::{DeterministicParts, Velocities};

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

/// Assembles and solves the force balance for a fixed neighbour list.
pub struct ForceBalance {
    /// The physics switched on.
    model: BalanceModel,
    /// Number of particles.
    n: usize,
    /// The pair list, its evaluated states and contact histories.
    pairs: PairList,
    /// `R` and the right-hand sides.
    assembly: Assembly,
    /// Factors, warm starts and counters of the linear solves.
    strategy: SolveStrategy,
    /// A fault to inject into the next solve ([`crate::fault`]).
    pending_fault: Option<FaultKind>,
}

impl ForceBalance {
    /// A balance for particles with the given radii and species, and an initial pair list.
    pub fn new(mut model: BalanceModel, radius: &[f64], species: &[u32], pairs: Vec<(u32, u32)>) -> Result<Self, BalanceError> {
        let n = radius.len();
        // the CG tolerance, when unset, is the system's calibrated one (the contact law has
        // friction exactly when its parameters do, `ContactParams::has_friction`)
        model.solver.reuse_tol.get_or_insert(crate::calibration::for_system(model.contact.friction.is_some(), n).cg);
        let strategy = SolveStrategy::new(&model, n, &pairs)?;
        Ok(ForceBalance {
            assembly: Assembly::new(n, model.d),
            pairs: PairList::new(&model, radius, species, pairs),
            strategy,
            model,
            n,
            pending_fault: None,
        })
    }

    /// The physics switched on.
    pub fn model(&self) -> &BalanceModel {
        &self.model
    }

    /// Impose another rate or stress from the next solve on.
    pub fn set_drive(&mut self, drive: Drive) {
        self.model.drive = drive;
    }

    /// Apply constant external forces from the next assembly on ([`BalanceModel::external_force`]).
    pub fn set_external_force(&mut self, forces: Vec<Vec3>) {
        self.model.external_force = forces;
    }

    /// Replace the contact law (e.g. other spring stiffnesses) from the next evaluation on;
    /// it must keep histories exactly when the current one does.
    pub fn set_contact_law(&mut self, law: ContactLaw) {
        assert_eq!(
            law.tracks_history(),
            self.model.contact.tracks_history(),
            "a contact law that keeps histories cannot replace one that does not, or the reverse"
        );
        self.model.contact = law;
    }

    /// Let the springs of sticking contacts act implicitly over `time` (0: explicitly) from
    /// the next evaluation on ([`ContactLaw::implicit_time`]).
    pub fn set_implicit_time(&mut self, time: f64) {
        self.model.contact.implicit_time = time;
    }

    /// The acting pairs evaluated last, in pair-list order.
    pub fn states(&self) -> &[PairState] {
        self.pairs.states()
    }

    /// Counters of the linear solves, and wall seconds per phase.
    pub fn stats(&self) -> SolveStats {
        self.strategy.stats()
    }

    /// Replace the pair list: rebuilds the pattern, the ordering and the symbolic
    /// factorisation, and carries the contact histories over to the new list.
    pub fn set_pairs(&mut self, pairs: Vec<(u32, u32)>) -> Result<(), BalanceError> {
        self.strategy.reanalyse(&self.model, &pairs)?;
        self.pairs.set_pairs(&self.model, pairs);
        Ok(())
    }

    /// The contacts with a history, as `((p, q), history)` in pair-list order.
    pub fn contact_histories(&self) -> Vec<((u32, u32), ContactHistory)> {
        self.pairs.contact_histories()
    }

    /// Give the pairs of the current list the histories of `kept` (pairs not listed start
    /// without contact); a no-op when the law keeps no histories.
    pub fn restore_histories(&mut self, kept: &[((u32, u32), ContactHistory)]) {
        self.pairs.restore_histories(&self.model, kept);
    }

    /// The current pair list.
    pub fn pairs(&self) -> &[(u32, u32)] {
        self.pairs.pairs()
    }

    /// The contact histories, aligned with [`ForceBalance::pairs`] (empty when none are kept).
    pub fn histories(&self) -> &[Option<ContactHistory>] {
        self.pairs.histories()
    }

    /// Replace the contact histories (aligned with the pair list; from a checkpoint, or
    /// the end-of-step histories of [`ForceBalance::advance_histories`]).
    pub fn set_histories(&mut self, history: Vec<Option<ContactHistory>>) {
        self.pairs.set_histories(history);
    }

    /// Stored entries of the matrix and of its Cholesky factor.
    pub fn matrix_stats(&self) -> (usize, usize) {
        (BlockPattern::nnz_of(self.n, self.model.d, self.pairs.pairs().len()), self.strategy.factor_nnz())
    }

    /// Evaluate every pair at `positions` (no assembly).
    pub fn evaluate_pairs(&mut self, simbox: &SimBox, positions: &[Vec3], radius: &[f64], species: &[u32]) {
        self.pairs.evaluate(&self.model, simbox, positions, radius, species);
    }

    /// Smallest gap `xi` (units of the pair's mean radius) over all listed pairs at the last
    /// evaluation, acting or not; infinite without pairs.
    pub fn min_gap(&self) -> f64 {
        self.pairs.min_gap()
    }

    /// Assemble `R` and the right-hand sides at `positions`, factorise and solve, at the
    /// imposed shear rate or stress of [`BalanceModel::drive`].
    pub fn solve(&mut self, simbox: &SimBox, positions: &[Vec3], radius: &[f64], species: &[u32]) -> Result<Velocities, BalanceError> {
        self.assemble_at(simbox, positions, radius, species);
        let v = self.solve_deterministic(simbox, radius).and_then(|parts| self.drive_velocities(&parts, 0.0));
        self.strategy.step_done();
        v
    }

    /// Announce that the next solve is at the configuration reached by a full step of
    /// length `dt` (time) from the last one (the corrector of a predictor-corrector step,
    /// or every Euler step): its CG starts from the last solution extrapolated linearly
    /// along the previous announced step, `x + (dt / dt_prev) (x - x_prev)`, instead of
    /// from the last solution. This cuts the corrector's CG iterations; it changes only
    /// where CG starts, not the tolerance it stops at.
    pub fn extrapolate_next(&mut self, dt: f64) {
        self.strategy.announce_step(dt);
    }

    /// Evaluate every pair at `positions` and assemble `R` and the right-hand sides.
    pub fn assemble_at(&mut self, simbox: &SimBox, positions: &[Vec3], radius: &[f64], species: &[u32]) {
        let t0 = std::time::Instant::now();
        self.evaluate_pairs(simbox, positions, radius, species);
        self.assembly.assemble(&self.model, self.pairs.states(), self.pairs.summary(), radius);
        self.strategy.operator_changed();
        if self.strategy.tracks_dashpots(&self.model) {
            self.strategy.set_dashpots(dashpot_terms(self.pairs.states()));
        }
        self.strategy.add_assembly_seconds(t0.elapsed().as_secs_f64());
        if let Some(kind) = self.pending_fault.take() {
            self.corrupt(kind);
        }
    }

    /// Factorise the assembled matrix in double precision; the solves of this configuration
    /// are then direct, and [`ForceBalance::brownian_force`] may draw from the factor.
    /// Needs the direct method (with Brownian forces [`BalanceModel::new`] resolves `auto` to it).
    pub fn factorize_exact(&mut self) -> Result<(), BalanceError> {
        self.strategy.factorize_exact(self.assembly.operator(), &self.model)
    }

    /// Solve the deterministic right-hand sides of the assembled system: under rate control
    /// the velocities at the imposed rate, under stress control the responses per unit rate
    /// and to the static forces, with their shear stresses.
    pub fn solve_deterministic(&mut self, simbox: &SimBox, radius: &[f64]) -> Result<DeterministicParts, BalanceError> {
        let (n, d) = (self.n, self.model.d);
        let op = self.assembly.operator();
        let sides = self.assembly.sides();
        match self.model.drive {
            Drive::Rate(gamma_dot) => {
                let x = self.strategy.solve(op, &self.model, Slot::Rate, &sides.at_rate(gamma_dot))?;
                let mut v = velocities_of(&x, n, d, gamma_dot)?;
                self.model.fixed.impose(&mut v);
                Ok(DeterministicParts { fixed: v, per_rate: None, s_rate: 0.0, s_force: 0.0 })
            }
            Drive::Stress(_) => {
                let xr = self.strategy.solve(op, &self.model, Slot::Rate, &sides.rate)?;
                let xf = self.strategy.solve(op, &self.model, Slot::Force, &sides.force)?;
                let vr = velocities_of(&xr, n, d, 1.0)?;
                let vf = velocities_of(&xf, n, d, 0.0)?;
                let c = 6.0 * std::f64::consts::PI / simbox.stress_volume();
                let obs = self.observation();
                let s_rate = obs.stresslet_sums(&vr, radius, false).total()[(0, 1)] * c;
                let s_force = obs.stresslet_sums(&vf, radius, true).total()[(0, 1)] * c;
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
                self.assembly.make_indefinite();
                self.strategy.operator_changed();
                self.strategy.drop_factor();
            }
            FaultKind::NonFinite => self.assembly.poison_force(),
        }
    }

    /// Velocities (at zero shear rate) that respond to the generalised force `f` (forces and,
    /// with rotations, torques interleaved per particle) in the assembled system.
    pub fn solve_force(&mut self, f: &[f64]) -> Result<Velocities, BalanceError> {
        let x = self.strategy.solve(self.assembly.operator(), &self.model, Slot::Brownian, f)?;
        velocities_of(&x, self.n, self.model.d, 0.0)
    }

    /// A Brownian force `sqrt(2 kT / dt) P^T L psi` for the step `dt`, drawn from `noise`
    /// through the exact factor of the assembled matrix (covariance `2 kT R / dt`).
    /// Panics unless [`ForceBalance::factorize_exact`] followed the last assembly.
    pub fn brownian_force(&self, noise: &mut crate::brownian::BrownianNoise, dt: f64) -> Vec<f64> {
        let psi = noise.standard_normals(self.n * self.model.d);
        let scale = noise.force_scale(dt);
        self.strategy.factor_times(&psi).into_iter().map(|y| y * scale).collect()
    }

    /// Stresslet sum of a velocity response at zero shear rate (lubrication and dashpots;
    /// no static forces), units of force times a.
    pub fn response_stresslet(&self, v: &Velocities, radius: &[f64]) -> Matrix3<f64> {
        self.observation().stresslet_sums(v, radius, false).total()
    }

    /// The assembled matrix as a dense symmetric matrix (diagnostics and tests; O(N^2) memory).
    pub fn dense_matrix(&self) -> nalgebra::DMatrix<f64> {
        self.assembly.operator().dense()
    }

    /// The right-hand side parts of the last assembly: per unit shear rate, and static forces.
    pub fn rhs_parts(&self) -> (&[f64], &[f64]) {
        let sides = self.assembly.sides();
        (&sides.rate, &sides.force)
    }

    /// The observations of the last evaluated configuration.
    fn observation(&self) -> Observation<'_> {
        Observation::new(&self.model, self.pairs.states())
    }

    /// Counts of the contacts and interactions of the last evaluated configuration, and its
    /// largest overlap (over the smaller radius of the pair).
    pub fn census(&self, radius: &[f64]) -> PairCensus {
        self.observation().census(radius)
    }

    /// Stresslet sums of the last evaluated configuration for velocities `v` (at their shear rate).
    pub fn stresslets(&self, v: &Velocities, radius: &[f64]) -> StressletSums {
        self.observation().stresslet_sums(v, radius, true)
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
        let (n, d) = (self.n, self.model.d);
        let (model, assembly, strategy) = (&self.model, &self.assembly, &mut self.strategy);
        Observation::new(model, self.pairs.states()).by_source(v, radius, |source: Source| {
            let b = assembly.sides().of(source);
            if b.iter().all(|x| *x == 0.0) {
                return Ok(None);
            }
            let x = strategy.solve(assembly.operator(), model, source.slot(), b)?;
            velocities_of(&x, n, d, 0.0).map(Some)
        })
    }

    /// Force on q of the dashpots of a pair in contact (normal and tangential), force units.
    pub fn dashpot_force_on_q(&self, st: &PairState, v: &Velocities) -> Vec3 {
        self.observation().dashpot_force_on_q(st, v)
    }

    /// Total contact force on q (springs, friction, dashpots), force units; zero out of contact.
    pub fn contact_force_on_q(&self, st: &PairState, v: &Velocities) -> Vec3 {
        self.observation().contact_force_on_q(st, v)
    }

    /// Force of the suspension on each group of fixed particles (`[g - 1]` for group `g`),
    /// force units ([`super::fixed`]); empty without fixed particles.
    pub fn fixed_group_forces(&self, v: &Velocities) -> Vec<Vec3> {
        self.observation().fixed_group_forces(v)
    }

    /// Prescribe the motion of fixed particles ([`super::fixed`]); the pairs of two fixed
    /// particles must not be listed (the caller lists pairs).
    pub fn set_fixed(&mut self, fixed: super::fixed::FixedParticles) {
        self.model.fixed = fixed;
    }

    /// Lubrication force and torque on p and q for velocities `v` (zero when out of range).
    pub fn lubrication_forces(&self, st: &PairState, v: &Velocities) -> crate::lubrication::StrainForces {
        self.observation().lubrication_forces(st, v)
    }

    /// The speed of each frictional contact at velocities `v`, its sliding speed or, with
    /// rolling friction, its rolling speed if larger (empty without friction), units of a
    /// per unit time: they bound the step like the particle speeds do
    /// ([`crate::integrate::contact_step_speed`]).
    pub fn contact_speeds(&self, v: &Velocities) -> Vec<f64> {
        self.observation().contact_speeds(v)
    }

    /// The error of each frictional contact's springs over a step of `dt` with velocities
    /// `v` against the Euler step's `v0`, at the pairs evaluated last, as the equivalent
    /// normal displacement of the normal spring, units of a (empty without friction;
    /// [`super::observe`]'s `contact_errors`). The current histories are those of the
    /// step's start, at `(box0, x0)`.
    pub fn contact_errors(&self, v0: &Velocities, v: &Velocities, dt: f64, box0: &SimBox, x0: &[Vec3], radius: &[f64]) -> Vec<f64> {
        self.observation().contact_errors(v0, v, dt, self.pairs.histories(), box0, x0, radius)
    }

    /// The contact histories at the end of a step from `(box0, x0)` to `(box1, x1)` taken
    /// with velocities `v` over `dt` (module docs of [`crate::contact::law`]); new contacts
    /// start their springs when the spheres touch ([`crate::contact::ContactLaw::form`]),
    /// opened ones are dropped. Empty when no histories are kept.
    #[allow(clippy::too_many_arguments)]
    pub fn advance_histories(
        &self,
        box0: &SimBox,
        x0: &[Vec3],
        box1: &SimBox,
        x1: &[Vec3],
        radius: &[f64],
        v: &Velocities,
        dt: f64,
    ) -> Vec<Option<ContactHistory>> {
        self.pairs.advance_histories(&self.model, box0, x0, box1, x1, radius, v, dt)
    }
}

/// The tangential dashpots of sticking contacts among `states` ([`super::dashpot_update`]).
fn dashpot_terms(states: &[PairState]) -> Vec<DashpotTerm> {
    let term = |st: &PairState| {
        let c = st.contact.as_ref().filter(|c| c.gamma_t > 0.0)?;
        let g = &c.geometry;
        Some(DashpotTerm { p: st.p, q: st.q, gamma: c.gamma_t, n: g.n, lever_p: g.lever_p, lever_q: g.lever_q })
    };
    states.iter().filter_map(term).collect()
}

/// Unpack a solution vector of `n` particles with `d` unknowns each at shear rate
/// `gamma_dot`, checking it is finite.
fn velocities_of(x: &[f64], n: usize, d: usize, gamma_dot: f64) -> Result<Velocities, BalanceError> {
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
