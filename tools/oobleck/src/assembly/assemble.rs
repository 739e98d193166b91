//! Assembly of the resistance matrix `R` and the right-hand sides from the evaluated pairs:
//! the one-body drag on the diagonal ([`crate::onebody`]), for every coupling pair the
//! near-field lubrication blocks (Jeffrey & Onishi 1984; [`crate::lubrication::PairCouplings`])
//! and the contact dashpots (the `lfdem` in-contact resistance, and the tangential dashpot
//! `gamma_t J^T J` of [`crate::contact::kinematics`]); the strain forces `R_FE : E` and the
//! dashpots' response to the imposed flow per unit rate (`b_rate`), the contact springs,
//! friction, repulsion and external forces (`b_force`), and with
//! [`BalanceModel::split_by_source`] their parts by source ([`super::rhs`]). `R` is kept as
//! dense blocks ([`BlockOperator`]).

use super::model::{shear_rate_of_strain, shear_vorticity, BalanceModel};
use super::operator::{
    BlockOperator,
    PairBlock::{Pp, Pq, Qq},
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
}

impl Assembly {
    /// An empty system of `n` particles with `d` unknowns each.
    pub(super) fn new(n: usize, d: usize) -> Self {
        Assembly { operator: BlockOperator::new(n, d), sides: RightHandSides::new(n * d), e_inf: shear_rate_of_strain() }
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
        let d = model.d;
        let coupled = states.iter().filter(|st| st.couples()).count();
        self.operator.clear(coupled);
        let by_source = if model.split_by_source { self.sides.rate.len() } else { 0 };
        self.sides.clear(by_source);
        let ob = model.one_body;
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
        let ext = &model.external_force;
        assert!(ext.is_empty() || ext.len() == radius.len(), "BalanceModel::external_force must be empty or hold one force per particle");
        for (j, f) in ext.iter().enumerate() {
            for c in 0..3 {
                self.sides.force[j * d + c] += f[c];
            }
        }
        match d {
            3 => self.assemble_pairs::<3, 9>(model, states),
            _ => self.assemble_pairs::<6, 36>(model, states),
        }
        self.operator.index_pairs();
    }

    /// The pairs' part of [`Assembly::assemble`], for `D` unknowns per particle
    /// (`DD = D * D`): a compile-time block size lets the block kernels unroll.
    fn assemble_pairs<const D: usize, const DD: usize>(&mut self, model: &BalanceModel, states: &[PairState]) {
        let d = D;
        let e = self.e_inf;
        let w_inf = shear_vorticity();
        let by_source = model.split_by_source;
        for st in states {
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
                            self.sides.dashpot[p * d + r] += lp[r];
                            self.sides.dashpot[q * d + r] += lq[r];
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
                        self.sides.contact[p * d + r] += fp[r];
                        self.sides.contact[q * d + r] += fq[r];
                    }
                }
            }
            if st.repulsion != 0.0 {
                let f_q = st.n() * st.repulsion;
                add3v(&mut fp, 0, &(-f_q));
                add3v(&mut fq, 0, &f_q);
                if by_source {
                    add3(&mut self.sides.repulsion, p * d, &(-f_q));
                    add3(&mut self.sides.repulsion, q * d, &f_q);
                }
            }
            for r in 0..d {
                self.sides.rate[p * d + r] += rp[r];
                self.sides.rate[q * d + r] += rq[r];
                self.sides.force[p * d + r] += fp[r];
                self.sides.force[q * d + r] += fq[r];
            }
        }
    }
}

/// Add a pair's translation and (with `d = 6`) rotation blocks to its operator blocks.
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
