//! The solve strategy of the force balance: which factorisation preconditions the solves
//! and when it is refreshed. The direct path keeps a sparse Cholesky factor of the whole of
//! `R` ([`CholeskySolver`], faer), the subdomain path Cholesky factors of overlapping
//! subdomain blocks ([`SubdomainPreconditioner`]); [`super::SolverMethod::Auto`]
//! chooses by size ([`AUTO_DIRECT_MAX_PARTICLES`]). A factor is reused as the
//! preconditioner of conjugate gradients (warm-started from [`super::warm_start`]) until
//! CG needs more than `solver.refactor_after` iterations; single-precision factors are
//! refined to full accuracy by CG (BENCHMARKS.md, "Direct factor against subdomains" and
//! "Memory traffic at large N"). An exact double-precision factor of the current matrix
//! makes the solves direct and lets a Brownian force be drawn through it ([`crate::brownian`]).
//!
//! A new pair list (a neighbour-list rebuild) changes the operator's pattern, not its
//! unknowns, and the pairs entering or leaving are those at the edge of the interaction
//! range, the weakest couplings: the factor of the earlier matrix still preconditions CG
//! well. So, unless `solver.refactor_on_relist` is set, a rebuild keeps the factor and only
//! records the new list; the ordering and symbolic analysis of the new pattern are done
//! when a factorisation is next due (CG beyond `refactor_after` iterations, an exact factor
//! for Brownian forces). In steady shear that halves the factorisations per unit strain
//! at N = 500, where each rebuild used to cost an analysis and a factorisation
//! (BENCHMARKS.md, "Error-controlled steps").
//! The work counters and phase timings are kept here ([`SolveStats`]).

use super::balance::BalanceError;
use super::cg::CgWorkspace;
use super::dashpot_update::{DashpotTerm, DashpotUpdate};
use super::model::SolverMethod;
use super::model::{BalanceModel, AUTO_DIRECT_MAX_PARTICLES};
use super::operator::BlockOperator;
use super::pattern::BlockPattern;
use super::solver::{CholeskySolver, Precision, SolveError};
use super::subdomain::SubdomainPreconditioner;
use super::warm_start::{Slot, WarmStarts};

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

    /// Factorise the assembled operator in `precision` (single: a CG preconditioner).
    fn factorize_in(&mut self, op: &BlockOperator, precision: Precision) -> Result<(), SolveError> {
        self.update_values(op);
        self.solver.factorize_in(&self.pattern, &self.values, precision)
    }
}

impl Preconditioner {
    /// Order and analyse the pair list for the method of `model` (resolving `auto` by size).
    fn analyse(model: &BalanceModel, n: usize, pairs: &[(u32, u32)]) -> Result<Self, SolveError> {
        let subdomains = match model.solver.method {
            SolverMethod::Direct => false,
            SolverMethod::Subdomains => true,
            SolverMethod::Auto => n > AUTO_DIRECT_MAX_PARTICLES,
        };
        Ok(if subdomains {
            Preconditioner::Subdomains(SubdomainPreconditioner::new(
                n,
                model.d,
                pairs,
                model.solver.subdomain_size,
                model.solver.subdomain_overlap,
                model.solver.ordering,
            ))
        } else {
            let pattern = BlockPattern::new(n, model.d, pairs);
            let solver = CholeskySolver::analyse(&pattern, model.solver.ordering)?;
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

/// Work counters of the linear solves, and wall seconds per phase.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveStats {
    /// Numeric Cholesky factorisations.
    pub factorisations: u64,
    /// Solves done by CG with a reused factor.
    pub reused: u64,
    /// Total CG iterations of those solves.
    pub cg_iterations: u64,
    /// Forward passes for the columns of the dashpot update ([`super::dashpot_update`]),
    /// each over the supernodes its pair reaches.
    pub dashpot_passes: u64,
    /// Seconds evaluating pairs and assembling `R` and the right-hand side.
    pub assembly_seconds: f64,
    /// Seconds in numeric factorisations.
    pub factor_seconds: f64,
    /// Seconds in triangular solves and CG iterations.
    pub solve_seconds: f64,
}

/// The preconditioner of the current pair list, the state of its factor, the warm starts
/// and the counters of the solves.
pub(super) struct SolveStrategy {
    /// The preconditioner (direct factor or subdomain factors) of the current pair list.
    preconditioner: Preconditioner,
    /// Subdomain solves since the last factorisation (counted up to 2) and the most CG
    /// iterations among them.
    fresh_iterations: Option<(usize, usize)>,
    /// A factor of the current pattern exists (possibly of an earlier matrix).
    factor_valid: bool,
    /// The factor is the double-precision factor of the matrix assembled last: solves are direct.
    exact_current: bool,
    /// The last solutions (warm starts of reused-factor CG).
    warm: WarmStarts,
    /// Counters: numeric factorisations, CG solves with a reused factor, CG iterations.
    stats: SolveStats,
    /// Particles of the system.
    n: usize,
    /// CG iterations of the reused-factor solves since the last factorisation, and the
    /// dashpot update's forward passes in whole solves with the factor.
    iterations_since_factor: f64,
    /// A pair list newer than the one the preconditioner was analysed for: it is analysed
    /// before the next factorisation (module docs).
    pending: Option<Vec<(u32, u32)>>,
    /// The CG vectors, kept from solve to solve.
    cg: CgWorkspace,
    /// The update of a reused direct factor for the dashpots switched since its factorisation.
    dashpots: DashpotUpdate,
}

impl SolveStrategy {
    /// Order and analyse the pair list of `n` particles for the method of `model`.
    pub(super) fn new(model: &BalanceModel, n: usize, pairs: &[(u32, u32)]) -> Result<Self, SolveError> {
        Ok(SolveStrategy {
            preconditioner: Preconditioner::analyse(model, n, pairs)?,
            fresh_iterations: None,
            factor_valid: false,
            exact_current: false,
            warm: WarmStarts::default(),
            stats: SolveStats::default(),
            n,
            iterations_since_factor: 0.0,
            pending: None,
            cg: CgWorkspace::default(),
            dashpots: DashpotUpdate::default(),
        })
    }

    /// A new pair list: with `solver.refactor_on_relist`, or without a factor to keep, a new
    /// pattern, ordering and symbolic factorisation and no factor yet; otherwise the factor
    /// is kept as the preconditioner and the list analysed before the next factorisation.
    pub(super) fn reanalyse(&mut self, model: &BalanceModel, pairs: &[(u32, u32)]) -> Result<(), SolveError> {
        self.exact_current = false;
        if model.solver.refactor_on_relist || !self.factor_valid {
            self.preconditioner = Preconditioner::analyse(model, self.n, pairs)?;
            self.factor_valid = false;
            self.pending = None;
        } else {
            self.pending = Some(pairs.to_vec());
        }
        Ok(())
    }

    /// Analyse the pending pair list, if any, before a factorisation.
    fn ensure_analysed(&mut self, model: &BalanceModel) -> Result<(), SolveError> {
        if let Some(pairs) = self.pending.take() {
            self.preconditioner = Preconditioner::analyse(model, self.n, &pairs)?;
            self.factor_valid = false;
        }
        Ok(())
    }

    /// The operator was assembled anew: values filled from the old one are stale, and the
    /// factor is no longer exact.
    pub(super) fn operator_changed(&mut self) {
        self.preconditioner.operator_changed();
        self.exact_current = false;
    }

    /// Whether the reused factor is updated for switched dashpots
    /// ([`super::dashpot_update`]): the direct factor with rotations, when asked for.
    pub(super) fn tracks_dashpots(&self, model: &BalanceModel) -> bool {
        model.solver.dashpot_update && model.d == 6 && self.preconditioner.is_direct() && model.solver.reuse_max_iter > 0
    }

    /// The tangential dashpots of the matrix just assembled.
    pub(super) fn set_dashpots(&mut self, terms: Vec<DashpotTerm>) {
        self.dashpots.set_current(terms);
    }

    /// Drop the factor kept for reuse (the next solve factorises afresh).
    pub(super) fn drop_factor(&mut self) {
        self.factor_valid = false;
    }

    /// Stored entries of the factor(s).
    pub(super) fn factor_nnz(&self) -> usize {
        self.preconditioner.factor_nnz()
    }

    pub(super) fn stats(&self) -> SolveStats {
        self.stats
    }

    /// Count `seconds` of pair evaluation and assembly.
    pub(super) fn add_assembly_seconds(&mut self, seconds: f64) {
        self.stats.assembly_seconds += seconds;
    }

    /// See [`WarmStarts::announce_step`].
    pub(super) fn announce_step(&mut self, dt: f64) {
        self.warm.announce_step(dt);
    }

    /// See [`WarmStarts::step_done`].
    pub(super) fn step_done(&mut self) {
        self.warm.step_done();
    }

    /// Factorise `op` in double precision; the solves are then direct until the next
    /// assembly. Needs the direct method.
    pub(super) fn factorize_exact(&mut self, op: &BlockOperator, model: &BalanceModel) -> Result<(), BalanceError> {
        self.ensure_analysed(model)?;
        if !self.preconditioner.is_direct() {
            return Err(BalanceError::Solve(SolveError::Analysis(
                "Brownian forces need the direct factor: set solver.method = \"direct\"".into(),
            )));
        }
        let t = std::time::Instant::now();
        self.preconditioner.direct().factorize(op)?;
        self.stats.factor_seconds += t.elapsed().as_secs_f64();
        self.stats.factorisations += 1;
        self.factor_valid = true;
        self.iterations_since_factor = 0.0;
        self.exact_current = true;
        self.dashpots.factorised();
        Ok(())
    }

    /// `P^T L psi` through the exact factor of the assembled matrix.
    /// Panics unless [`SolveStrategy::factorize_exact`] followed the last assembly.
    pub(super) fn factor_times(&self, psi: &[f64]) -> Vec<f64> {
        assert!(self.exact_current, "a Brownian force needs the exact factor of the assembled matrix");
        self.preconditioner.direct_ref().solver.factor_times(psi)
    }

    /// Solve `op x = b`, warm-starting from slot `slot` of the last solutions: CG
    /// preconditioned by the previous factor when allowed and convergent, else a fresh
    /// numeric factorisation and a direct solve.
    pub(super) fn solve(&mut self, op: &BlockOperator, model: &BalanceModel, slot: Slot, b: &[f64]) -> Result<Vec<f64>, BalanceError> {
        let x = if self.exact_current {
            let mut x = b.to_vec();
            let t = std::time::Instant::now();
            self.preconditioner.direct().solver.solve_in_place(&mut x);
            self.stats.solve_seconds += t.elapsed().as_secs_f64();
            x
        } else {
            self.solve_from_guess(op, model, slot, b)?
        };
        self.warm.record(slot, &x);
        Ok(x)
    }

    fn solve_from_guess(&mut self, op: &BlockOperator, model: &BalanceModel, slot: Slot, b: &[f64]) -> Result<Vec<f64>, BalanceError> {
        let guess = self.warm.guess(slot, b.len());
        if !self.preconditioner.is_direct() {
            return self.subdomain_solve(op, model, guess, b);
        }
        if model.solver.reuse_max_iter > 0 && self.factor_valid {
            if let Some(mut x) = guess.clone() {
                self.iterations_since_factor += self.update_dashpots(model);
                if let Some(it) = self.counted_pcg(op, model, b, &mut x, model.solver.reuse_max_iter) {
                    self.stats.reused += 1;
                    self.iterations_since_factor += it as f64;
                    let budget = model.solver.refactor_budget;
                    let due = if budget > 0 { self.iterations_since_factor > budget as f64 } else { it > model.solver.refactor_after };
                    if due {
                        self.factor_valid = false;
                    }
                    return Ok(x);
                }
            }
        }
        self.ensure_analysed(model)?;
        let storage = model.factor_storage(false);
        if model.solver.reuse_max_iter > 0 && storage != Precision::F64 {
            // a fresh single-precision factor, refined to full accuracy by CG
            let t = std::time::Instant::now();
            let factored = self.preconditioner.direct().factorize_in(op, storage).is_ok();
            self.stats.factor_seconds += t.elapsed().as_secs_f64();
            if factored {
                self.factor_valid = true;
                self.iterations_since_factor = 0.0;
                self.stats.factorisations += 1;
                self.dashpots.factorised();
                let mut x = guess.unwrap_or_else(|| vec![0.0; b.len()]);
                if self.counted_pcg(op, model, b, &mut x, model.solver.reuse_max_iter).is_some() {
                    return Ok(x);
                }
            }
        }
        let t = std::time::Instant::now();
        self.preconditioner.direct().factorize(op)?;
        self.stats.factor_seconds += t.elapsed().as_secs_f64();
        self.factor_valid = true;
        self.iterations_since_factor = 0.0;
        self.stats.factorisations += 1;
        self.dashpots.factorised();
        let mut x = b.to_vec();
        let t = std::time::Instant::now();
        self.preconditioner.direct().solver.solve_in_place(&mut x);
        self.stats.solve_seconds += t.elapsed().as_secs_f64();
        Ok(x)
    }

    /// CG preconditioned by the subdomain factors, refactorised when a solve needs more
    /// than `refactor_after` iterations beyond those of the first two solves after the last
    /// factorisation (the subdomain preconditioner leaves the cut couplings to CG, so its
    /// iteration count does not fall to one as the direct factor's does).
    fn subdomain_solve(
        &mut self,
        op: &BlockOperator,
        model: &BalanceModel,
        guess: Option<Vec<f64>>,
        b: &[f64],
    ) -> Result<Vec<f64>, BalanceError> {
        let max_iter = model.solver.subdomain_max_iter;
        let mut fresh_attempt = false;
        loop {
            if !self.factor_valid {
                self.ensure_analysed(model)?;
                let t = std::time::Instant::now();
                let precision = model.factor_storage(true);
                if let Preconditioner::Subdomains(s) = &mut self.preconditioner {
                    s.factorize(op, precision)?;
                }
                self.stats.factor_seconds += t.elapsed().as_secs_f64();
                self.stats.factorisations += 1;
                self.factor_valid = true;
                self.fresh_iterations = None;
                fresh_attempt = true;
            }
            let mut x = guess.clone().unwrap_or_else(|| vec![0.0; b.len()]);
            match self.counted_pcg(op, model, b, &mut x, max_iter) {
                Some(it) => {
                    self.stats.reused += u64::from(!fresh_attempt);
                    // the base: the most iterations of the first two solves after the
                    // factorisation (a predictor's and a corrector's, whose warm starts differ)
                    let (count, base) = self.fresh_iterations.unwrap_or((0, 0));
                    if count < 2 {
                        self.fresh_iterations = Some((count + 1, base.max(it)));
                    } else if it > base + model.solver.refactor_after {
                        self.factor_valid = false;
                    }
                    return Ok(x);
                }
                None if fresh_attempt => return Err(BalanceError::NotConverged { iterations: max_iter, tol: model.reuse_tol() }),
                None => self.factor_valid = false,
            }
        }
    }

    /// Bring the dashpot update of the reused direct factor to the matrix assembled last
    /// ([`DashpotUpdate::prepare`]); returns the work of its forward passes in whole solves
    /// with the factor, which the refactorisation budget counts like CG iterations (one
    /// solve with the factor each).
    fn update_dashpots(&mut self, model: &BalanceModel) -> f64 {
        if !self.tracks_dashpots(model) {
            return 0.0;
        }
        let Preconditioner::Direct(f) = &mut self.preconditioner else { return 0.0 };
        let t = std::time::Instant::now();
        let (d, dim) = (model.d, self.n * model.d);
        let group = &model.fixed.group;
        let pinned = |p: u32| group.get(p as usize).is_some_and(|&g| g != 0);
        let (passes, work) = self.dashpots.prepare(d, dim, pinned, |entries| f.solver.forward_sparse(entries));
        self.stats.solve_seconds += t.elapsed().as_secs_f64();
        self.stats.dashpot_passes += passes as u64;
        work
    }

    /// CG for `op x = b` preconditioned by the current factor(s), from `x`; counts its time
    /// and iterations. The direct factor may belong to an earlier matrix of the same
    /// pattern: with the factor of the current matrix CG converges in one iteration, with
    /// that of a nearby configuration the preconditioned operator is the identity plus a
    /// perturbation from the pairs whose resistance changed, so few iterations suffice.
    fn counted_pcg(&mut self, op: &BlockOperator, model: &BalanceModel, b: &[f64], x: &mut [f64], max_iter: usize) -> Option<usize> {
        let t = std::time::Instant::now();
        let tol = model.reuse_tol();
        let done = match &mut self.preconditioner {
            Preconditioner::Direct(f) => {
                let dashpots = &self.dashpots;
                let precondition = |z: &mut [f64]| f.solver.apply_inverse_with(z, |y| dashpots.apply(y));
                super::cg::pcg(op, precondition, b, x, tol, max_iter, &mut self.cg)
            }
            Preconditioner::Subdomains(s) => super::cg::pcg(op, |z| s.apply_inverse(z), b, x, tol, max_iter, &mut self.cg),
        };
        self.stats.solve_seconds += t.elapsed().as_secs_f64();
        if let Some(it) = done {
            self.stats.cg_iterations += it as u64;
        }
        done
    }
}
