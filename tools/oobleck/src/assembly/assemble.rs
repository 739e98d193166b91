//! Assembly of the resistance matrix `R` and the right-hand sides from the evaluated pairs:
//! the one-body drag on the diagonal ([`crate::onebody`]), for every coupling pair the
//! near-field lubrication blocks (Jeffrey & Onishi 1984; [`crate::lubrication::PairCouplings`])
//! and the contact dashpots (the `lfdem` in-contact resistance, and the tangential dashpot
//! `gamma_t J^T J` of [`crate::contact::kinematics`]); the strain forces `R_FE : E` and the
//! dashpots' response to the imposed flow per unit rate (`b_rate`), the contact springs,
//! friction, repulsion and external forces (`b_force`), and with
//! [`BalanceModel::split_by_source`] their parts by source ([`super::rhs`]). `R` is kept as
//! dense blocks ([`BlockOperator`]).
//!
//! With several threads the assembly runs in parallel with the serial one's bits
//! ([`crate::par`]): each range of particles' blocks and rows are built by one task from
//! the pairs that touch the range, in pair order, and the task lists the range's
//! couplings for the operator's parallel product ([`super::operator::RangeIndex`]).

use super::model::BalanceModel;
use super::operator::{
    BlockOperator,
    PairBlock::{Pp, Pq, Qq},
    PairBlocksMut, PairCoupling,
};
use super::pairs::{ActingPair, PairState};
use super::rhs::RightHandSides;
use crate::contact::kinematics;
use crate::lubrication::PairCouplings;
use crate::onebody;
use nalgebra::Matrix3;
use oobleck_geometry::Vec3;

/// `R` and the right-hand sides of the last assembly.
pub(super) struct Assembly {
    /// `R` as dense blocks (assembled at every solve; the CG products use it).
    operator: BlockOperator,
    sides: RightHandSides,
    /// The parallel assembly's states that touch each range of particles, in pair order.
    touching: Vec<Vec<u32>>,
    /// Per state, the index of its coupling in the operator ([`NOT_COUPLED`] without).
    coupling_rank: Vec<u32>,
}

/// States per task of the parallel assembly's prepass (which states touch which range,
/// and where each coupling goes): enough work per task to outweigh its lists.
const STATES_PER_PREPASS: usize = 4096;

/// [`Assembly::coupling_rank`] of a state that adds no coupling.
const NOT_COUPLED: u32 = u32::MAX;

impl Assembly {
    /// An empty system of `n` particles with `d` unknowns each.
    pub(super) fn new(n: usize, d: usize) -> Self {
        Assembly { operator: BlockOperator::new(n, d), sides: RightHandSides::new(n * d), touching: Vec::new(), coupling_rank: Vec::new() }
    }

    pub(super) fn operator(&self) -> &BlockOperator {
        &self.operator
    }

    pub(super) fn sides(&self) -> &RightHandSides {
        &self.sides
    }

    /// Make `R[0][0]` negative: no Cholesky factor exists ([`crate::fault::FaultKind::Factorisation`]).
    pub(super) fn make_indefinite(&mut self) {
        let v = self.operator.diag_block(0)[0];
        self.operator.add_diagonal(0, 0, -2.0 * v.abs() - 1.0);
    }

    /// Make the first static force NaN ([`crate::fault::FaultKind::NonFinite`]).
    pub(super) fn poison_force(&mut self) {
        self.sides.force[0] = f64::NAN;
    }

    /// Fill `R` and the right-hand sides from the evaluated pair states (`summary`: their
    /// summaries, which the evaluation keeps when it runs in parallel, or none). The
    /// assembly runs in parallel exactly when the evaluation did (its prepass reads the
    /// summaries): one decision, made by the evaluation from the size of the pair list.
    pub(super) fn assemble(&mut self, model: &BalanceModel, states: &[PairState], summary: &[ActingPair], radius: &[f64]) {
        let parallel = !crate::par::serial() && !summary.is_empty();
        assert!(!parallel || summary.len() == states.len(), "one summary per acting pair");
        let by_source = if model.split_by_source { self.sides.rate.len() } else { 0 };
        self.sides.clear(by_source);
        let ext = &model.external_force;
        assert!(ext.is_empty() || ext.len() == radius.len(), "BalanceModel::external_force must be empty or hold one force per particle");
        match (model.d, parallel) {
            (3, false) => self.assemble_serial::<3, 9>(model, states, radius),
            (3, true) => self.assemble_parallel::<3, 9>(model, states, summary, radius),
            (_, false) => self.assemble_serial::<6, 36>(model, states, radius),
            (_, true) => self.assemble_parallel::<6, 36>(model, states, summary, radius),
        }
        if model.fixed.any() {
            self.pin_fixed(model);
        }
    }

    /// Prescribe the motion of the fixed particles ([`super::fixed`]): the mobile rows of the
    /// per-rate side lose `R_mf x_f` (the full operator's product, before pinning), the fixed
    /// rows get `x_f` per unit rate and no static force, and the operator pins them.
    fn pin_fixed(&mut self, model: &BalanceModel) {
        let fixed = &model.fixed;
        let x = fixed.prescribed(model.d);
        let mut coupled = vec![0.0; x.len()];
        self.operator.apply(&x, &mut coupled);
        let d = model.d;
        for (r, (rate, force)) in self.sides.rate.iter_mut().zip(self.sides.force.iter_mut()).enumerate() {
            if fixed.is_fixed(r / d) {
                (*rate, *force) = (x[r], 0.0);
            } else {
                *rate -= coupled[r];
            }
        }
        self.operator.pin(|i| fixed.is_fixed(i));
    }

    /// [`Assembly::assemble`] pair by pair, for `D` unknowns per particle (`DD = D * D`: a
    /// compile-time block size lets the block kernels unroll): the one-body drag and the
    /// external forces first, then each pair's terms added to both of its particles.
    fn assemble_serial<const D: usize, const DD: usize>(&mut self, model: &BalanceModel, states: &[PairState], radius: &[f64]) {
        self.operator.clear(states.iter().filter(|st| st.couples()).count());
        for (j, &a) in radius.iter().enumerate() {
            one_body::<D, DD>(model, a, as_block(self.operator.diag_block_mut(j)));
        }
        for (j, f) in model.external_force.iter().enumerate() {
            add_external::<D>(f, &mut self.sides.force[j * D..(j + 1) * D]);
        }
        let kernel = PairKernel { e: model.flow.rate_of_strain(), w_inf: model.flow.vorticity() };
        for st in states {
            let (k, p, q) = (st.k as usize, st.p as usize, st.q as usize);
            // the blocks go straight into the operator; only the coupling pairs have them
            let mut blocks = st.couples().then(|| self.operator.pair_mut::<D, DD>(k, p, q, &st.n()));
            let terms = kernel.terms::<D, DD>(st, blocks.as_mut());
            terms.add_to(&mut self.sides, p, q, D);
        }
    }

    /// [`Assembly::assemble`] in parallel with the serial one's bits. The particles are
    /// split into one contiguous range per thread (the run's numbering is in slabs, so most
    /// pairs have both particles in one range); each range's task builds its particles'
    /// blocks and rows from the pairs that touch the range, in pair order (the order in
    /// which the serial assembly adds them), running each pair's kernel once (twice for a
    /// pair across two ranges); a pair's coupling is written by the task of its p, and
    /// each task lists the couplings that touch its range for the product.
    fn assemble_parallel<const D: usize, const DD: usize>(
        &mut self,
        model: &BalanceModel,
        states: &[PairState],
        summary: &[ActingPair],
        radius: &[f64],
    ) {
        use rayon::prelude::*;
        let n = radius.len();
        let kernel = PairKernel { e: model.flow.rate_of_strain(), w_inf: model.flow.vorticity() };
        let ranges = rayon::current_num_threads().min(n.div_ceil(crate::par::ITEMS_PER_TASK)).max(1);
        let bounds: Vec<usize> = (0..=ranges).map(|t| t * n / ranges).collect();
        let range_of = |i: u32| bounds.partition_point(|&b| b <= i as usize) - 1;
        // the pairs touching each range, in pair order; the coupling pairs numbered in pair
        // order (their place in the operator): per block of states in parallel, then joined
        // (from the states' summaries: 16 bytes a state, not 430)
        let blocks: Vec<&[ActingPair]> = summary.chunks(STATES_PER_PREPASS).collect();
        let counted = crate::par::map(&blocks, |block| {
            let mut touching = vec![Vec::new(); ranges];
            for (s, st) in block.iter().enumerate() {
                let (rp, rq) = (range_of(st.p), range_of(st.q));
                touching[rp].push(s as u32);
                if rq != rp {
                    touching[rq].push(s as u32);
                }
            }
            (touching, block.iter().filter(|st| st.couples).count())
        });
        let (touching, rank) = (&mut self.touching, &mut self.coupling_rank);
        touching.resize_with(ranges, Vec::new);
        for (t, list) in touching.iter_mut().enumerate() {
            list.clear();
            for (b, (lists, _)) in counted.iter().enumerate() {
                let first = (b * STATES_PER_PREPASS) as u32;
                list.extend(lists[t].iter().map(|&s| first + s));
            }
        }
        let coupled: usize = counted.iter().map(|(_, c)| c).sum();
        self.operator.clear(coupled);
        let (_, off, pairs) = self.operator.parts_mut();
        rank.resize(states.len(), NOT_COUPLED);
        pairs.clear();
        pairs.resize(coupled, (0, 0, 0));
        {
            // each block's ranks and coupling pairs from the couplings of the blocks before it
            let mut work = Vec::with_capacity(blocks.len());
            let (mut rank_rest, mut pairs_rest, mut before) = (&mut rank[..], &mut pairs[..], 0);
            for (block, (_, c)) in blocks.iter().zip(&counted) {
                let (r, rt) = std::mem::take(&mut rank_rest).split_at_mut(block.len());
                let (q, qt) = std::mem::take(&mut pairs_rest).split_at_mut(*c);
                (rank_rest, pairs_rest) = (rt, qt);
                work.push((*block, r, q, before));
                before += c;
            }
            crate::par::map_mut(&mut work, |(block, rank, pairs, before)| {
                let mut next = 0;
                for (st, r) in block.iter().zip(rank.iter_mut()) {
                    *r = if st.couples {
                        pairs[next] = (st.p, st.q, st.k);
                        next += 1;
                        (*before + next - 1) as u32
                    } else {
                        NOT_COUPLED
                    };
                }
            });
        }
        off.clear();
        off.reserve(coupled);
        // the couplings that touch each range, for the parallel product, listed by its task
        let mut index = self.operator.take_ranges();
        index.bounds.clone_from(&bounds);
        index.couplings.resize_with(ranges, Vec::new);
        index.couplings.iter_mut().for_each(Vec::clear);
        let (diag, off, _) = self.operator.parts_mut();
        // each coupling is written by the task of its pair's p, the only one that keeps it
        let couplings = crate::par::DisjointSlots::new(&mut off.spare_capacity_mut()[..coupled]);
        let (touching, rank) = (&self.touching, &self.coupling_rank);
        let sides = &mut self.sides;
        let mut tasks = Vec::with_capacity(ranges);
        {
            let mut lists = index.couplings.iter_mut();
            let (mut diag, mut rate, mut force) = (diag, &mut sides.rate[..], &mut sides.force[..]);
            let (mut contact, mut dashpot, mut repulsion) = (&mut sides.contact[..], &mut sides.dashpot[..], &mut sides.repulsion[..]);
            for t in 0..ranges {
                let len = bounds[t + 1] - bounds[t];
                let (d_head, d_tail) = std::mem::take(&mut diag).split_at_mut(len * DD);
                diag = d_tail;
                let rows = RangeRows {
                    first: bounds[t],
                    diag: d_head,
                    rate: take_front(&mut rate, len * D),
                    force: take_front(&mut force, len * D),
                    contact: take_front(&mut contact, len * D),
                    dashpot: take_front(&mut dashpot, len * D),
                    repulsion: take_front(&mut repulsion, len * D),
                };
                tasks.push((t, rows, lists.next().expect("one list per range")));
            }
        }
        let written: usize = tasks
            .into_par_iter()
            .with_max_len(1)
            .map(|(t, mut rows, list)| {
                let mut written = 0;
                let first = rows.first;
                for l in 0..rows.diag.len() / DD {
                    one_body::<D, DD>(model, radius[first + l], as_block(&mut rows.diag[l * DD..(l + 1) * DD]));
                    if let Some(f) = model.external_force.get(first + l) {
                        add_external::<D>(f, &mut rows.force[l * D..(l + 1) * D]);
                    }
                }
                let end = first + rows.diag.len() / DD;
                let inside = |i: u32| (first..end).contains(&(i as usize));
                for &s in &touching[t] {
                    let s = s as usize;
                    let st = &states[s];
                    let (p_in, q_in) = (inside(st.p), inside(st.q));
                    let (lp, lq) = (st.p as usize - if p_in { first } else { 0 }, st.q as usize - if q_in { first } else { 0 });
                    let mut coupling = PairCoupling::default();
                    let terms = {
                        let (blk_p, blk_q) = rows.two_blocks::<DD>(p_in.then_some(lp), q_in.then_some(lq));
                        let mut blocks = st.couples().then(|| PairBlocksMut::new(blk_p, blk_q, &mut coupling, &st.n()));
                        kernel.terms::<D, DD>(st, blocks.as_mut())
                    };
                    if rank[s] != NOT_COUPLED {
                        list.push(rank[s]);
                    }
                    if p_in {
                        terms.add_side::<D>(&mut rows, lp, true);
                        if rank[s] != NOT_COUPLED {
                            // SAFETY: a pair has one p, in one range: one write per slot
                            unsafe { couplings.write(rank[s] as usize, std::mem::MaybeUninit::new(coupling)) };
                            written += 1;
                        }
                    }
                    if q_in {
                        terms.add_side::<D>(&mut rows, lq, false);
                    }
                }
                written
            })
            .sum();
        drop(couplings);
        assert_eq!(written, coupled, "every coupling written by the task of its p");
        // SAFETY: the first `coupled` spare slots were each written once (counted above)
        unsafe { off.set_len(coupled) };
        self.operator.set_ranges(index);
    }
}

/// Split the first `len` entries off `v` (none when `v` is empty: a part by source that is
/// not kept).
fn take_front<'a>(v: &mut &'a mut [f64], len: usize) -> &'a mut [f64] {
    let len = if v.is_empty() { 0 } else { len };
    let (head, tail) = std::mem::take(v).split_at_mut(len);
    *v = tail;
    head
}

/// The blocks and right-hand side rows of one range of particles, from particle `first`
/// on (the parts by source empty when not kept).
struct RangeRows<'a> {
    first: usize,
    diag: &'a mut [f64],
    rate: &'a mut [f64],
    force: &'a mut [f64],
    contact: &'a mut [f64],
    dashpot: &'a mut [f64],
    repulsion: &'a mut [f64],
}

impl RangeRows<'_> {
    /// The blocks of the range's particles `p` and `q` (local indices, `p < q`), each when
    /// asked for.
    fn two_blocks<const DD: usize>(&mut self, p: Option<usize>, q: Option<usize>) -> (Option<&mut [f64; DD]>, Option<&mut [f64; DD]>) {
        match (p, q) {
            (Some(p), Some(q)) => {
                let (head, tail) = self.diag.split_at_mut(q * DD);
                (Some(as_block(&mut head[p * DD..(p + 1) * DD])), Some(as_block(&mut tail[..DD])))
            }
            (Some(p), None) => (Some(as_block(&mut self.diag[p * DD..(p + 1) * DD])), None),
            (None, Some(q)) => (None, Some(as_block(&mut self.diag[q * DD..(q + 1) * DD]))),
            (None, None) => (None, None),
        }
    }
}

/// The one-body drag on the diagonal of a particle's block (zero before).
#[inline]
fn one_body<const D: usize, const DD: usize>(model: &BalanceModel, a: f64, blk: &mut [f64; DD]) {
    let ob = model.one_body;
    for c in 0..3 {
        blk[c * D + c] += ob.fu * onebody::translational_drag(a);
    }
    if D == 6 {
        for c in 3..6 {
            blk[c * D + c] += ob.tw * onebody::rotational_drag(a);
        }
    }
}

/// An external force into a particle's rows of the static side.
#[inline]
fn add_external<const D: usize>(f: &Vec3, force: &mut [f64]) {
    for c in 0..3 {
        force[c] += f[c];
    }
}

/// A slice of exactly `DD` values as a block.
fn as_block<const DD: usize>(s: &mut [f64]) -> &mut [f64; DD] {
    s.try_into().expect("a d x d block")
}

/// One pair's terms of the right-hand sides, for its particles p and q (`d` entries each,
/// leading entries of 6), and its parts by source.
struct PairTerms {
    rp: [f64; 6],
    rq: [f64; 6],
    fp: [f64; 6],
    fq: [f64; 6],
    /// The dashpots' affine load (by source), when the pair has an `lfdem` dashpot.
    dashpot: Option<([f64; 6], [f64; 6])>,
    /// The springs and friction (by source), when in contact.
    contact: Option<([f64; 6], [f64; 6])>,
    /// The repulsive force on q (by source), when repelled.
    repulsion: Option<Vec3>,
}

impl PairTerms {
    /// Add the terms of particle p (`is_p`) or q to the rows of the range's particle `l`
    /// (local index), `D` unknowns per particle (a compile-time count, as in the serial
    /// [`PairTerms::add_to`]: the row loops unroll).
    #[inline(always)]
    fn add_side<const D: usize>(&self, rows: &mut RangeRows<'_>, l: usize, is_p: bool) {
        let o = l * D;
        let pick = |(p, q): &([f64; 6], [f64; 6])| if is_p { *p } else { *q };
        if !rows.dashpot.is_empty() {
            if let Some(v) = self.dashpot.as_ref().map(pick) {
                for r in 0..D {
                    rows.dashpot[o + r] += v[r];
                }
            }
        }
        if !rows.contact.is_empty() {
            if let Some(f) = self.contact.as_ref().map(pick) {
                for r in 0..D {
                    rows.contact[o + r] += f[r];
                }
            }
        }
        if !rows.repulsion.is_empty() {
            if let Some(f_q) = self.repulsion {
                add3(rows.repulsion, o, &if is_p { -f_q } else { f_q });
            }
        }
        let (rr, ff) = if is_p { (&self.rp, &self.fp) } else { (&self.rq, &self.fq) };
        let (rate, force) = (&mut rows.rate[o..o + D], &mut rows.force[o..o + D]);
        for r in 0..D {
            rate[r] += rr[r];
            force[r] += ff[r];
        }
    }

    /// Add the terms of both particles to the sides (the serial assembly), `d` unknowns
    /// per particle.
    #[inline]
    fn add_to(&self, sides: &mut RightHandSides, p: usize, q: usize, d: usize) {
        let (p, q) = (p * d, q * d);
        if let (Some((lp, lq)), false) = (&self.dashpot, sides.dashpot.is_empty()) {
            for r in 0..d {
                sides.dashpot[p + r] += lp[r];
                sides.dashpot[q + r] += lq[r];
            }
        }
        if let (Some((fp, fq)), false) = (&self.contact, sides.contact.is_empty()) {
            for r in 0..d {
                sides.contact[p + r] += fp[r];
                sides.contact[q + r] += fq[r];
            }
        }
        if let (Some(f_q), false) = (self.repulsion, sides.repulsion.is_empty()) {
            add3(&mut sides.repulsion, p, &(-f_q));
            add3(&mut sides.repulsion, q, &f_q);
        }
        for r in 0..d {
            sides.rate[p + r] += self.rp[r];
            sides.rate[q + r] += self.rq[r];
            sides.force[p + r] += self.fp[r];
            sides.force[q + r] += self.fq[r];
        }
    }
}

/// The terms of one pair: its resistance blocks (added into the blocks given) and its
/// right-hand side terms.
struct PairKernel {
    /// The rate of strain and the vorticity per unit shear rate.
    e: Matrix3<f64>,
    w_inf: Vec3,
}

impl PairKernel {
    /// The pair's lubrication and dashpot resistances into `blocks` (present when the pair
    /// couples: [`PairState::couples`]), its right-hand side terms returned.
    #[inline(always)]
    fn terms<const D: usize, const DD: usize>(&self, st: &PairState, mut blocks: Option<&mut PairBlocksMut<'_, D, DD>>) -> PairTerms {
        let d = D;
        let (e, w_inf) = (self.e, self.w_inf);
        // per unit shear rate, and static
        let mut t = PairTerms { rp: [0.0; 6], rq: [0.0; 6], fp: [0.0; 6], fq: [0.0; 6], dashpot: None, contact: None, repulsion: None };
        if let Some(lub) = &st.lub {
            let blk = blocks.as_mut().expect("a lubricated pair couples");
            add_resistance_blocks(blk, &lub.couplings(), d);
            let sf = lub.strain_forces(&e);
            add3v(&mut t.rp, 0, &sf.f_p);
            add3v(&mut t.rq, 0, &sf.f_q);
            if d == 6 {
                add3v(&mut t.rp, 3, &sf.t_p);
                add3v(&mut t.rq, 3, &sf.t_q);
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
                    t.rp[r] += lp[r];
                    t.rq[r] += lq[r];
                }
                t.dashpot = Some((lp, lq));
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
                add3v(&mut t.rp, 0, &f);
                add3v(&mut t.rq, 0, &(-f));
                add3v(&mut t.rp, 3, &(n.cross(&f) * lp));
                add3v(&mut t.rq, 3, &(n.cross(&f) * lq));
            }
            let f_q = c.static_force_on_q();
            add3v(&mut t.fp, 0, &(-f_q));
            add3v(&mut t.fq, 0, &f_q);
            if d == 6 {
                add3v(&mut t.fp, 3, &c.torque_on_p());
                add3v(&mut t.fq, 3, &c.torque_on_q());
            }
            t.contact = Some((t.fp, t.fq));
        }
        if st.repulsion != 0.0 {
            let f_q = st.n() * st.repulsion;
            add3v(&mut t.fp, 0, &(-f_q));
            add3v(&mut t.fq, 0, &f_q);
            t.repulsion = Some(f_q);
        }
        t
    }
}

/// Add a pair's translation and (with `d = 6`) rotation blocks to its operator blocks.
#[inline(always)]
fn add_resistance_blocks<const D: usize, const DD: usize>(
    blk: &mut super::operator::PairBlocksMut<'_, D, DD>,
    b: &PairCouplings,
    d: usize,
) {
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
