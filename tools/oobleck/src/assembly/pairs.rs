//! Pair evaluation: for every pair of the neighbour list, the geometry at the current
//! configuration and what acts between the two spheres, the near-field lubrication blocks
//! of [`crate::lubrication::PairResistance`] (Jeffrey & Onishi 1984, Jeffrey 1992, at the
//! regularised gap of [`crate::lubrication::LubricationParams::effective_gap`]), the contact springs, dashpots and
//! friction of [`crate::contact`], and the double-layer repulsion of [`crate::repulsion`]
//! ([`PairState`]). The list also carries the contact histories (tangential and rolling
//! spring stretches, module docs of [`crate::contact::law`]) aligned with it, and advances
//! them over a step.

use super::model::BalanceModel;
use super::velocities::Velocities;
use crate::contact::{kinematics, ContactForce, ContactHistory};
use crate::lubrication::{Lubrication, NearFieldCoefficients, PairResistance};
use oobleck_geometry::{SimBox, Vec3};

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
    /// Index of the pair in the pair list ([`super::ForceBalance::pairs`]).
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

/// What the parallel assembly's prepass needs of an acting pair ([`PairList::summary`]),
/// 16 bytes where its state is about 430: its particles and place in the pair list
/// (as in [`PairState`]), and whether it adds a coupling.
#[derive(Clone, Copy, Debug)]
pub struct ActingPair {
    pub p: u32,
    pub q: u32,
    pub k: u32,
    /// [`PairState::couples`].
    pub couples: bool,
}

/// The imposed flow of velocities `v` as the contact springs' update sees it: the rate of
/// strain `gamma_dot E` and the vorticity `gamma_dot w_inf` at their shear rate.
pub(super) struct SpringFlow {
    e: nalgebra::Matrix3<f64>,
    w_inf: Vec3,
}

impl SpringFlow {
    pub(super) fn of(model: &BalanceModel, v: &Velocities) -> Self {
        SpringFlow { e: model.flow.rate_of_strain() * v.gamma_dot, w_inf: model.flow.vorticity() * v.gamma_dot }
    }

    /// The motion of pair `(p, q)` at `v`, and the spin about the line of centres that
    /// twists its springs (the mean of the two spheres' angular velocities, imposed
    /// vorticity included).
    pub(super) fn motion(&self, v: &Velocities, p: usize, q: usize) -> (kinematics::PairMotion<'_>, Vec3) {
        let m = kinematics::PairMotion { du_p: v.du[p], du_q: v.du[q], dw_p: v.dw(p), dw_q: v.dw(q), e: &self.e };
        (m, (v.dw(p) + v.dw(q)) * 0.5 + self.w_inf)
    }
}

/// Pairs per task of the parallel pair evaluation.
/// (Their states, about 430 bytes each, stay below glibc's threshold for memory mapped
/// allocations, whose page faults would cost more than the pairs.)
const PAIRS_PER_TASK: usize = 256;

/// The acting pairs of one task of the parallel evaluation, found by its first pass: bit
/// `k % 64` of word `k / 64` is set when the task's `k`-th pair acts; and the smallest gap
/// among all of the task's pairs.
struct TaskActing {
    mask: [u64; PAIRS_PER_TASK / 64],
    min_gap: f64,
}

const _: () = assert!(PAIRS_PER_TASK % 64 == 0, "a task's pairs fill whole mask words");

impl TaskActing {
    fn count(&self) -> usize {
        self.mask.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// The acting pairs' indices within the task, increasing.
    fn pairs(&self) -> impl Iterator<Item = usize> + '_ {
        self.mask.iter().enumerate().flat_map(|(w, &word)| {
            let mut bits = word;
            std::iter::from_fn(move || {
                (bits != 0).then(|| {
                    let b = bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    w * 64 + b
                })
            })
        })
    }
}

/// The states' room beyond the acting pairs, as a fraction `1 / STATE_HEADROOM` of them:
/// the acting pairs change by a few per cent between evaluations, so the states' storage
/// (hundreds of kilobytes to tens of megabytes) is rarely reallocated, and never doubled.
const STATE_HEADROOM: usize = 8;

/// Make room in the cleared `v` for `len` items, plus [`STATE_HEADROOM`] when it must
/// grow (a growth by doubling would leave half of a large allocation unused, to be
/// shrunk, and its pages faulted in again at the next growth).
fn reserve_with_headroom<T>(v: &mut Vec<T>, len: usize) {
    debug_assert!(v.is_empty(), "the storage of an evaluation starts cleared");
    if v.capacity() < len {
        v.reserve_exact(len + len / STATE_HEADROOM);
    }
}

/// Whether a pair gets a state: it is lubricated, in contact, repelled, or overlapping
/// (an overlap without contact still counts in the overlap statistics).
#[inline(always)]
fn acts(lubricated: bool, contact: bool, repulsion: f64, overlap: f64) -> bool {
    lubricated || contact || repulsion != 0.0 || overlap > 0.0
}

/// Where [`PairList::evaluate_slice`] puts the states: the end of a list, or the slots
/// counted for a task.
trait StateSink {
    /// Store the state `make` builds; returns it in place.
    fn put(&mut self, make: impl FnOnce() -> PairState) -> &mut PairState;

    /// Record the summary of the state put last (kept by the parallel evaluation only).
    fn summarise(&mut self, _summary: ActingPair) {}
}

impl StateSink for Vec<PairState> {
    #[inline(always)]
    fn put(&mut self, make: impl FnOnce() -> PairState) -> &mut PairState {
        self.push(make());
        self.last_mut().expect("just pushed")
    }
}

/// The uninitialised slots of one task's states and their summaries, filled front to back.
struct Slots<'a> {
    free: &'a mut [std::mem::MaybeUninit<PairState>],
    summaries: &'a mut [std::mem::MaybeUninit<ActingPair>],
}

impl StateSink for Slots<'_> {
    #[inline(always)]
    fn put(&mut self, make: impl FnOnce() -> PairState) -> &mut PairState {
        let (slot, tail) = std::mem::take(&mut self.free).split_first_mut().expect("a slot was counted for every acting pair");
        self.free = tail;
        slot.write(make())
    }

    #[inline(always)]
    fn summarise(&mut self, summary: ActingPair) {
        let (slot, tail) = std::mem::take(&mut self.summaries).split_first_mut().expect("a summary slot was counted for every acting pair");
        self.summaries = tail;
        slot.write(summary);
    }
}

/// The configuration a pair list is evaluated at, with the model's rules of what acts.
struct Configuration<'a> {
    model: &'a BalanceModel,
    simbox: &'a SimBox,
    positions: &'a [Vec3],
    radius: &'a [f64],
    species: &'a [u32],
    rules: Rules,
}

/// The model's rules of what acts on a pair, copied out of it for the pair loops.
#[derive(Clone, Copy)]
struct Rules {
    /// The lubrication level, when lubrication is on.
    lubrication: Option<Lubrication>,
    /// The lubrication range, in gaps `xi`.
    xi_max: f64,
    /// The `lfdem` contact model: lubrication only at positive gaps out of contact, a
    /// dashpot in contact.
    lfdem: bool,
    /// The contact law keeps histories.
    tracks: bool,
}

impl<'a> Configuration<'a> {
    fn new(model: &'a BalanceModel, simbox: &'a SimBox, positions: &'a [Vec3], radius: &'a [f64], species: &'a [u32]) -> Self {
        let rules = Rules {
            lubrication: Some(model.lubrication.level).filter(|&l| l != Lubrication::None),
            xi_max: model.lubrication.xi_max,
            lfdem: model.contact.lfdem.is_some(),
            tracks: model.contact.tracks_history(),
        };
        Configuration { model, simbox, positions, radius, species, rules }
    }
}

impl Rules {
    /// The lubrication of a pair at gap `xi`, in contact or not: within range, and in the
    /// `lfdem` model only at positive gaps out of contact (a dashpot acts in contact).
    #[inline(always)]
    fn lubrication_at(&self, xi: f64, in_contact: bool) -> Option<Lubrication> {
        self.lubrication.filter(|_| xi < self.xi_max && !(self.lfdem && (in_contact || xi <= 0.0)))
    }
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

/// The neighbour list's pairs, their states at the last evaluation, and the contact
/// histories aligned with them.
pub(super) struct PairList {
    pairs: Vec<(u32, u32)>,
    /// The acting pairs evaluated last, in pair-list order.
    states: Vec<PairState>,
    /// Their summaries, when the last evaluation ran in parallel (empty otherwise).
    summary: Vec<ActingPair>,
    /// Smallest gap `xi` over all listed pairs at the last evaluation (infinite without pairs).
    min_gap: f64,
    /// Contact histories aligned with the pair list (empty unless the law keeps histories).
    history: Vec<Option<ContactHistory>>,
    coefficients: CoefficientCache,
}

impl PairList {
    /// A list for particles with the given radii and species.
    pub(super) fn new(model: &BalanceModel, radius: &[f64], species: &[u32], pairs: Vec<(u32, u32)>) -> Self {
        let history = if model.contact.tracks_history() { vec![None; pairs.len()] } else { Vec::new() };
        PairList {
            pairs,
            states: Vec::new(),
            summary: Vec::new(),
            min_gap: f64::INFINITY,
            history,
            coefficients: CoefficientCache::new(radius, species),
        }
    }

    /// Replace the pairs, carrying the contact histories over to the new list.
    pub(super) fn set_pairs(&mut self, model: &BalanceModel, pairs: Vec<(u32, u32)>) {
        let kept = self.contact_histories();
        self.pairs = pairs;
        self.restore_histories(model, &kept);
    }

    /// The contacts with a history, as `((p, q), history)` in pair-list order.
    pub(super) fn contact_histories(&self) -> Vec<((u32, u32), ContactHistory)> {
        self.pairs.iter().zip(&self.history).filter_map(|(k, h)| h.map(|h| (*k, h))).collect()
    }

    /// Give the pairs of the current list the histories of `kept` (pairs not listed start
    /// without contact); a no-op when the law keeps no histories.
    pub(super) fn restore_histories(&mut self, model: &BalanceModel, kept: &[((u32, u32), ContactHistory)]) {
        if !model.contact.tracks_history() {
            return;
        }
        let map: std::collections::HashMap<(u32, u32), ContactHistory> = kept.iter().copied().collect();
        self.history = self.pairs.iter().map(|k| map.get(k).copied()).collect();
    }

    pub(super) fn pairs(&self) -> &[(u32, u32)] {
        &self.pairs
    }

    pub(super) fn states(&self) -> &[PairState] {
        &self.states
    }

    /// The states' summaries, aligned with them when the last evaluation ran in parallel
    /// (the parallel assembly's case), empty otherwise.
    pub(super) fn summary(&self) -> &[ActingPair] {
        &self.summary
    }

    pub(super) fn histories(&self) -> &[Option<ContactHistory>] {
        &self.history
    }

    pub(super) fn set_histories(&mut self, history: Vec<Option<ContactHistory>>) {
        assert!(history.is_empty() || history.len() == self.pairs.len(), "histories must align with the pair list");
        self.history = history;
    }

    pub(super) fn min_gap(&self) -> f64 {
        self.min_gap
    }

    /// Evaluate every pair at `positions`: the acting pairs' states (lubrication, contact,
    /// repulsion) and the smallest gap. In parallel over tasks of [`PAIRS_PER_TASK`] pairs
    /// ([`crate::par`]) in two passes: the first finds each task's acting pairs (and the
    /// smallest gap), which places its states in the list; the second evaluates only those
    /// pairs, straight into their places (no per-task buffers to allocate and copy: a state
    /// is about 430 bytes).
    pub(super) fn evaluate(&mut self, model: &BalanceModel, simbox: &SimBox, positions: &[Vec3], radius: &[f64], species: &[u32]) {
        let at = Configuration::new(model, simbox, positions, radius, species);
        let mut states = std::mem::take(&mut self.states);
        crate::par::clear(&mut states);
        let mut summary = std::mem::take(&mut self.summary);
        summary.clear();
        if crate::par::serial() || self.pairs.len() <= PAIRS_PER_TASK {
            self.min_gap = self.evaluate_slice(&at, 0, &self.pairs, 0..self.pairs.len(), &mut states);
        } else {
            let tasks: Vec<(usize, &[(u32, u32)])> =
                self.pairs.chunks(PAIRS_PER_TASK).enumerate().map(|(t, c)| (t * PAIRS_PER_TASK, c)).collect();
            let counts = crate::par::map(&tasks, |&(first, chunk)| self.count_acting(&at, first, chunk));
            let total: usize = counts.iter().map(TaskActing::count).sum();
            reserve_with_headroom(&mut states, total);
            reserve_with_headroom(&mut summary, total);
            let mut rest = &mut states.spare_capacity_mut()[..total];
            let mut rest_summary = &mut summary.spare_capacity_mut()[..total];
            let mut work = Vec::with_capacity(tasks.len());
            for (&(first, chunk), acting) in tasks.iter().zip(&counts) {
                let (place, tail) = std::mem::take(&mut rest).split_at_mut(acting.count());
                let (place_summary, tail_summary) = std::mem::take(&mut rest_summary).split_at_mut(acting.count());
                (rest, rest_summary) = (tail, tail_summary);
                work.push((first, chunk, acting, Slots { free: place, summaries: place_summary }));
            }
            crate::par::map_mut(&mut work, |(first, chunk, acting, slots)| {
                self.evaluate_slice(&at, *first, chunk, acting.pairs(), slots);
                assert!(slots.free.is_empty() && slots.summaries.is_empty(), "the second pass acted on the pairs the first counted");
            });
            // the smallest gap over all listed pairs, acting or not (a minimum: exact in any order)
            self.min_gap = counts.iter().map(|c| c.min_gap).fold(f64::INFINITY, f64::min);
            // SAFETY: the tasks' slots split the first `total` spare slots of each vector,
            // and each task wrote all of its slots (asserted above)
            unsafe {
                states.set_len(total);
                summary.set_len(total);
            }
        }
        self.states = states;
        self.summary = summary;
        // the next evaluation will act on about as many pairs: room for an eighth more,
        // and no shrinking until a quarter of the room is unused
        if self.states.capacity() > self.states.len() + self.states.len() / 4 {
            self.states.shrink_to(self.states.len() + self.states.len() / STATE_HEADROOM);
        }
    }

    /// The acting pairs among `pairs` (at most [`PAIRS_PER_TASK`]), the pairs of the list
    /// from index `first` on, and the smallest gap among them all: the decisions of
    /// [`PairList::evaluate_slice`] without the evaluation.
    fn count_acting(&self, at: &Configuration<'_>, first: usize, pairs: &[(u32, u32)]) -> TaskActing {
        let (m, rules) = (at.model, at.rules);
        let mut acting = TaskActing { mask: [0; PAIRS_PER_TASK / 64], min_gap: f64::INFINITY };
        for (k, &(p, q)) in pairs.iter().enumerate() {
            let (pu, qu) = (p as usize, q as usize);
            let r_vec = at.simbox.separation(&at.positions[pu], &at.positions[qu]);
            let (a_p, a_q) = (at.radius[pu], at.radius[qu]);
            let geometry = m.contact.geometry(&r_vec, a_p, a_q);
            let xi = 2.0 * geometry.r / (a_p + a_q) - 2.0;
            let was_in_contact = rules.tracks && self.history[first + k].is_some();
            let contact = m.contact.in_contact(&geometry, was_in_contact);
            let repulsion = m.repulsion.map_or(0.0, |rep| rep.force_on_q(a_p, a_q, -geometry.overlap));
            acting.min_gap = acting.min_gap.min(xi);
            if acts(rules.lubrication_at(xi, contact).is_some(), contact, repulsion, geometry.overlap) {
                acting.mask[k / 64] |= 1 << (k % 64);
            }
        }
        acting
    }

    /// Evaluate the pairs `which` (indices into `pairs`, increasing) of `pairs`, the pairs
    /// of the list from index `first` on, putting the acting ones' states into `out`;
    /// returns the smallest gap among the pairs evaluated (infinite without pairs).
    fn evaluate_slice(
        &self,
        at: &Configuration<'_>,
        first: usize,
        pairs: &[(u32, u32)],
        which: impl Iterator<Item = usize>,
        out: &mut impl StateSink,
    ) -> f64 {
        let (m, positions, radius, species, rules) = (at.model, at.positions, at.radius, at.species, at.rules);
        let dashpot = m.contact.lfdem;
        let mut min_gap = f64::INFINITY;
        for k in which {
            let (p, q) = pairs[k];
            let k = first + k;
            let (pu, qu) = (p as usize, q as usize);
            let r_vec = at.simbox.separation(&positions[pu], &positions[qu]);
            let (a_p, a_q) = (radius[pu], radius[qu]);
            let geometry = m.contact.geometry(&r_vec, a_p, a_q);
            let (r, n, overlap) = (geometry.r, geometry.n, geometry.overlap);
            let xi = 2.0 * r / (a_p + a_q) - 2.0;
            min_gap = min_gap.min(xi);
            let history = if rules.tracks { self.history[k].as_ref() } else { None };
            let mut contact = m.contact.in_contact(&geometry, history.is_some()).then(|| Box::new(m.contact.evaluate(&geometry, history)));
            let lub_level = rules.lubrication_at(xi, contact.is_some());
            if let (Some(d), Some(c)) = (&dashpot, contact.as_mut()) {
                let cp = self.coefficients.get(species[pu], species[qu], a_p, a_q);
                let cq = self.coefficients.get(species[qu], species[pu], a_q, a_p);
                c.dashpot = Some(d.resistance(a_p, a_q, n, &cp, &cq));
            }
            let repulsion = m.repulsion.map_or(0.0, |rep| rep.force_on_q(a_p, a_q, -overlap));
            if !acts(lub_level.is_some(), contact.is_some(), repulsion, overlap) {
                continue;
            }
            let st = out.put(|| PairState { p, q, k: k as u32, r_vec, r, xi, overlap, lub: None, contact, repulsion });
            if let Some(level) = lub_level {
                // built in place: the resistance is most of the state's 430 bytes
                let xe = m.lubrication.effective_gap(xi);
                let cp = self.coefficients.get(species[pu], species[qu], a_p, a_q);
                let cq = self.coefficients.get(species[qu], species[pu], a_q, a_p);
                st.lub = Some(PairResistance::new(a_p, a_q, n, cp.evaluate(xe, level), cq.evaluate(xe, level)));
            }
            let couples = st.couples();
            out.summarise(ActingPair { p, q, k: k as u32, couples });
        }
        min_gap
    }

    /// The contact histories at the end of a step from `(box0, x0)` to `(box1, x1)` taken
    /// with velocities `v` over `dt` (module docs of [`crate::contact::law`]); new contacts
    /// start their springs when the spheres touch ([`crate::contact::ContactLaw::form`]),
    /// opened ones are dropped. Empty when no histories are kept.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn advance_histories(
        &self,
        model: &BalanceModel,
        box0: &SimBox,
        x0: &[Vec3],
        box1: &SimBox,
        x1: &[Vec3],
        radius: &[f64],
        v: &Velocities,
        dt: f64,
    ) -> Vec<Option<ContactHistory>> {
        if !model.contact.tracks_history() {
            return Vec::new();
        }
        let law = &model.contact;
        let flow = SpringFlow::of(model, v);
        self.pairs
            .iter()
            .zip(&self.history)
            .map(|(&(p, q), h)| {
                let (pu, qu) = (p as usize, q as usize);
                let (a_p, a_q) = (radius[pu], radius[qu]);
                let g1 = law.geometry(&box1.separation(&x1[pu], &x1[qu]), a_p, a_q);
                if h.is_none() && !law.in_contact(&g1, false) {
                    return None;
                }
                let g0 = law.geometry(&box0.separation(&x0[pu], &x0[qu]), a_p, a_q);
                let (m, spin) = flow.motion(v, pu, qu);
                law.step_history(h.as_ref(), &g0, &g1, &m, &spin, dt)
            })
            .collect()
    }
}
