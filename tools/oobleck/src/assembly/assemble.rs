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
//! With three threads or more the assembly runs in parallel with the serial one's bits
//! ([`crate::par`]): each particle's block and rows are built by one task from its pairs
//! in pair order (a pair's kernel runs once for each of its particles).

use super::model::{shear_rate_of_strain, shear_vorticity, BalanceModel};
use super::operator::{
    BlockOperator,
    PairBlock::{Pp, Pq, Qq},
    PairBlocksMut, PairCoupling,
};
use super::pairs::PairState;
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
    e_inf: Matrix3<f64>,
    /// The parallel assembly's pairs of each particle, in compressed rows: particle `i`'s
    /// entries are `incidence[incidence_ptr[i]..incidence_ptr[i + 1]]`, `2 s` where it is
    /// the p of state `s`, `2 s + 1` where its q.
    incidence_ptr: Vec<u32>,
    incidence: Vec<u32>,
    /// Per state, the index of its coupling in the operator ([`NOT_COUPLED`] without).
    coupling_rank: Vec<u32>,
}

/// Threads from which the assembly runs in parallel. The parallel assembly runs each pair's
/// kernel once for each of its particles and reads the pair states out of order: measured
/// at N = 8000 (BENCHMARKS.md, "Threads"), it costs 2.7 times the serial assembly's CPU
/// time, so it gains nothing on two threads, and the serial assembly runs there.
const PARALLEL_MIN_THREADS: usize = 3;

/// [`Assembly::coupling_rank`] of a state that adds no coupling.
const NOT_COUPLED: u32 = u32::MAX;

impl Assembly {
    /// An empty system of `n` particles with `d` unknowns each.
    pub(super) fn new(n: usize, d: usize) -> Self {
        Assembly {
            operator: BlockOperator::new(n, d),
            sides: RightHandSides::new(n * d),
            e_inf: shear_rate_of_strain(),
            incidence_ptr: Vec::new(),
            incidence: Vec::new(),
            coupling_rank: Vec::new(),
        }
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

    /// Fill `R` and the right-hand sides from the evaluated pair states.
    pub(super) fn assemble(&mut self, model: &BalanceModel, states: &[PairState], radius: &[f64]) {
        let coupled = states.iter().filter(|st| st.couples()).count();
        self.operator.clear(coupled);
        let by_source = if model.split_by_source { self.sides.rate.len() } else { 0 };
        self.sides.clear(by_source);
        let ext = &model.external_force;
        assert!(ext.is_empty() || ext.len() == radius.len(), "BalanceModel::external_force must be empty or hold one force per particle");
        let parallel = rayon::current_num_threads() >= PARALLEL_MIN_THREADS && states.len() > crate::par::ITEMS_PER_TASK;
        match (model.d, parallel) {
            (3, false) => self.assemble_serial::<3, 9>(model, states, radius),
            (3, true) => self.assemble_parallel::<3, 9>(model, states, radius),
            (_, false) => self.assemble_serial::<6, 36>(model, states, radius),
            (_, true) => self.assemble_parallel::<6, 36>(model, states, radius),
        }
        self.operator.index_pairs();
    }

    /// [`Assembly::assemble`] pair by pair, for `D` unknowns per particle (`DD = D * D`: a
    /// compile-time block size lets the block kernels unroll): the one-body drag and the
    /// external forces first, then each pair's terms added to both of its particles.
    fn assemble_serial<const D: usize, const DD: usize>(&mut self, model: &BalanceModel, states: &[PairState], radius: &[f64]) {
        for (j, &a) in radius.iter().enumerate() {
            one_body::<D, DD>(model, a, as_block(self.operator.diag_block_mut(j)));
        }
        for (j, f) in model.external_force.iter().enumerate() {
            add_external::<D>(f, &mut self.sides.force[j * D..(j + 1) * D]);
        }
        let kernel = PairKernel { e: self.e_inf, w_inf: shear_vorticity() };
        for st in states {
            let (k, p, q) = (st.k as usize, st.p as usize, st.q as usize);
            // the blocks go straight into the operator; only the coupling pairs have them
            let mut blocks = st.couples().then(|| self.operator.pair_mut::<D, DD>(k, p, q, &st.n()));
            let terms = kernel.terms::<D, DD>(st, blocks.as_mut());
            terms.add_to(&mut self.sides, p, q, D);
        }
    }

    /// [`Assembly::assemble`] in parallel with the serial one's bits: each particle's
    /// diagonal block and right-hand side rows are built by one task, which runs the pair
    /// kernel of each of the particle's pairs in pair order for that particle's side only
    /// (the order in which the serial assembly adds them); a pair's coupling is kept from
    /// the run for its p.
    fn assemble_parallel<const D: usize, const DD: usize>(&mut self, model: &BalanceModel, states: &[PairState], radius: &[f64]) {
        use rayon::prelude::*;
        let n = radius.len();
        let kernel = PairKernel { e: self.e_inf, w_inf: shear_vorticity() };
        // each particle's pairs, in pair order: 2 s for the p of state s, 2 s + 1 for its q;
        // the coupling pairs numbered in pair order (their place in the operator)
        let (ptr, entries, rank) = (&mut self.incidence_ptr, &mut self.incidence, &mut self.coupling_rank);
        let (_, off, pairs) = self.operator.parts_mut();
        ptr.clear();
        ptr.resize(n + 1, 0);
        rank.clear();
        pairs.clear();
        for st in states {
            ptr[st.p as usize + 1] += 1;
            ptr[st.q as usize + 1] += 1;
            rank.push(if st.couples() {
                pairs.push((st.p, st.q, st.k));
                (pairs.len() - 1) as u32
            } else {
                NOT_COUPLED
            });
        }
        off.clear();
        off.resize(pairs.len(), PairCoupling::default());
        for i in 0..n {
            ptr[i + 1] += ptr[i];
        }
        entries.clear();
        entries.resize(2 * states.len(), 0);
        let mut next: Vec<u32> = ptr[..n].to_vec();
        for (s, st) in states.iter().enumerate() {
            let s = s as u32;
            entries[next[st.p as usize] as usize] = s << 1;
            next[st.p as usize] += 1;
            entries[next[st.q as usize] as usize] = (s << 1) | 1;
            next[st.q as usize] += 1;
        }
        let (ptr, entries, rank) = (&self.incidence_ptr, &self.incidence, &self.coupling_rank);
        // the rows of tasks of ITEMS_PER_TASK particles
        let per = crate::par::ITEMS_PER_TASK;
        let chunks = n.div_ceil(per);
        let sides = &mut self.sides;
        let rows = split_rows(&mut sides.rate, per * D, chunks)
            .into_iter()
            .zip(split_rows(&mut sides.force, per * D, chunks))
            .zip(split_rows(&mut sides.contact, per * D, chunks))
            .zip(split_rows(&mut sides.dashpot, per * D, chunks))
            .zip(split_rows(&mut sides.repulsion, per * D, chunks));
        let (diag, off, _) = self.operator.parts_mut();
        // each coupling is written by the task of its pair's p, the only one that has it
        let couplings = crate::par::DisjointSlots::new(off);
        let tasks: Vec<_> = split_rows(diag, per * DD, chunks).into_iter().zip(rows).enumerate().collect();
        tasks.into_par_iter().with_max_len(1).for_each(|(c, (diag, ((((rate, force), contact), dashpot), repulsion)))| {
            let first = c * per;
            for (l, blk) in diag.chunks_exact_mut(DD).enumerate() {
                let i = first + l;
                let blk = as_block::<DD>(blk);
                one_body::<D, DD>(model, radius[i], blk);
                let mut own = SideRows {
                    rate: particle_rows(rate, l, D),
                    force: particle_rows(force, l, D),
                    contact: particle_rows(contact, l, D),
                    dashpot: particle_rows(dashpot, l, D),
                    repulsion: particle_rows(repulsion, l, D),
                };
                if let Some(f) = model.external_force.get(i) {
                    add_external::<D>(f, own.force);
                }
                for &e in &entries[ptr[i] as usize..ptr[i + 1] as usize] {
                    let s = (e >> 1) as usize;
                    let st = &states[s];
                    let is_p = e & 1 == 0;
                    if is_p {
                        let coupling = kernel.side::<D, DD, true>(st, blk, &mut own);
                        if rank[s] != NOT_COUPLED {
                            // SAFETY: a pair has one p, which one task owns: one write per slot
                            unsafe { couplings.write(rank[s] as usize, coupling) };
                        }
                    } else {
                        kernel.side::<D, DD, false>(st, blk, &mut own);
                    }
                }
            }
        });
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

/// `v` in `chunks` consecutive pieces of `len` entries (the last may be shorter), or
/// `chunks` empty pieces when `v` is empty (a part by source that is not kept).
fn split_rows(v: &mut [f64], len: usize, chunks: usize) -> Vec<&mut [f64]> {
    if v.is_empty() {
        (0..chunks).map(|_| <&mut [f64]>::default()).collect()
    } else {
        v.chunks_mut(len).collect()
    }
}

/// The `d` rows of particle `i` in `v`, or nothing when `v` is empty.
fn particle_rows(v: &mut [f64], i: usize, d: usize) -> &mut [f64] {
    if v.is_empty() {
        v
    } else {
        &mut v[i * d..(i + 1) * d]
    }
}

/// The rows of one particle in the right-hand sides (the parts by source empty when not kept).
struct SideRows<'a> {
    rate: &'a mut [f64],
    force: &'a mut [f64],
    contact: &'a mut [f64],
    dashpot: &'a mut [f64],
    repulsion: &'a mut [f64],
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
    /// Add the terms of particle p (`is_p`) or q to its rows.
    #[inline(always)]
    fn add_side(&self, rows: &mut SideRows<'_>, is_p: bool) {
        let d = rows.rate.len();
        let pick = |(p, q): &([f64; 6], [f64; 6])| if is_p { *p } else { *q };
        if !rows.dashpot.is_empty() {
            if let Some(l) = self.dashpot.as_ref().map(pick) {
                for r in 0..d {
                    rows.dashpot[r] += l[r];
                }
            }
        }
        if !rows.contact.is_empty() {
            if let Some(f) = self.contact.as_ref().map(pick) {
                for r in 0..d {
                    rows.contact[r] += f[r];
                }
            }
        }
        if !rows.repulsion.is_empty() {
            if let Some(f_q) = self.repulsion {
                add3(rows.repulsion, 0, &if is_p { -f_q } else { f_q });
            }
        }
        let (rr, ff) = if is_p { (&self.rp, &self.fp) } else { (&self.rq, &self.fq) };
        for r in 0..d {
            rows.rate[r] += rr[r];
            rows.force[r] += ff[r];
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
    /// The pair's terms for one of its particles only, p (`IS_P`) or q: added into that
    /// particle's block `blk` and rows; returns the pair's coupling (meaningful for p; a
    /// compile-time side lets the other side's arithmetic be dropped).
    #[inline(always)]
    fn side<const D: usize, const DD: usize, const IS_P: bool>(
        &self,
        st: &PairState,
        blk: &mut [f64; DD],
        rows: &mut SideRows<'_>,
    ) -> PairCoupling {
        let mut coupling = PairCoupling::default();
        let mut blocks = st.couples().then(|| {
            let (pp, qq) = if IS_P { (Some(&mut *blk), None) } else { (None, Some(&mut *blk)) };
            PairBlocksMut::new(pp, qq, &mut coupling, &st.n())
        });
        let terms = self.terms::<D, DD>(st, blocks.as_mut());
        terms.add_side(rows, IS_P);
        coupling
    }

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
