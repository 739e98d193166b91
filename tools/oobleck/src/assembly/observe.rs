//! Observations of an evaluated configuration at given velocities: the stresslet sums by
//! the force that carries them ([`StressletSums`]: the lubrication stresslets of
//! [`crate::lubrication::PairResistance`] in the model's [`crate::lubrication::StressletConvention`],
//! the Einstein stresslet of [`crate::onebody`], the virials `-r F` of the contact springs,
//! dashpots and repulsion; Batchelor 1970, planning notes eq. 11), their split by the
//! source of the velocities as the C++ LF-DEM code reports it
//! ([`Observation::by_source`]), and per-pair output: lubrication, dashpot and contact
//! forces, and the sliding and rolling speeds of the frictional contacts that bound the step.
//! The pairs' stresslet terms are computed in parallel and summed in pair order
//! ([`crate::par`]).

use super::balance::BalanceError;
use super::model::BalanceModel;
use super::pairs::PairState;
use super::rhs::Source;
use super::velocities::Velocities;
use crate::contact::kinematics;
use crate::onebody;
use crate::stress::StressletSums;
use nalgebra::Matrix3;
use oobleck_geometry::Vec3;

/// The pair states of the last evaluation seen through the model.
pub(super) struct Observation<'a> {
    model: &'a BalanceModel,
    states: &'a [PairState],
    e_inf: Matrix3<f64>,
}

impl<'a> Observation<'a> {
    pub(super) fn new(model: &'a BalanceModel, states: &'a [PairState]) -> Self {
        Observation { model, states, e_inf: model.flow.rate_of_strain() }
    }

    /// Stresslet sums split by source (see [`super::ForceBalance::stresslets_by_source`]);
    /// `response(source)` solves for the velocities that respond to the right-hand side of
    /// `source` at zero shear rate (None when that side is zero).
    pub(super) fn by_source(
        &self,
        v: &Velocities,
        radius: &[f64],
        mut response: impl FnMut(Source) -> Result<Option<Velocities>, BalanceError>,
    ) -> Result<StressletSums, BalanceError> {
        let mut s = self.stresslet_sums(v, radius, true);
        // the dashpots' virial belongs to the contact part in that code
        s.contact += s.dashpot;
        s.dashpot = Matrix3::zeros();
        for source in Source::ALL {
            // the dashpots' affine load is per unit rate
            let scale = if source == Source::Dashpot { v.gamma_dot } else { 1.0 };
            let Some(mut u) = response(source)? else { continue };
            u.du.iter_mut().for_each(|x| *x *= scale);
            u.dw.iter_mut().for_each(|x| *x *= scale);
            let gu = self.lubrication_stresslet(&u);
            s.hydro -= gu;
            match source {
                Source::Contact => s.contact += gu,
                Source::Dashpot => s.dashpot += gu,
                Source::Repulsion => s.repulsion += gu,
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
    pub(super) fn stresslet_sums(&self, v: &Velocities, radius: &[f64], with_static: bool) -> StressletSums {
        let e = self.e_inf * v.gamma_dot;
        let mut s = StressletSums::default();
        let ein: f64 = radius.iter().map(|&a| onebody::einstein_stresslet(a)).sum();
        s.einstein = e * (ein * self.model.one_body.se);
        if crate::par::serial() {
            // the operations of `pair_terms` and `PairTerms::add_to`, without the terms kept
            for st in self.states {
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
            return s;
        }
        // the pairs' terms in parallel, block by block, summed in pair order
        use rayon::prelude::*;
        let mut terms = Vec::with_capacity(STATES_PER_BLOCK.min(self.states.len()));
        for block in self.states.chunks(STATES_PER_BLOCK) {
            block
                .par_iter()
                .with_min_len(crate::par::ITEMS_PER_TASK)
                .map(|st| self.pair_terms(st, v, &e, with_static))
                .collect_into_vec(&mut terms);
            for t in &terms {
                t.add_to(&mut s);
            }
        }
        s
    }

    /// A pair's terms of the stresslet sums (module docs): its lubrication stresslets at
    /// `v` and rate of strain `e`, its dashpots' virial, and with `with_static` its springs'
    /// and repulsion's virials.
    #[inline]
    fn pair_terms(&self, st: &PairState, v: &Velocities, e: &Matrix3<f64>, with_static: bool) -> PairTerms {
        let mut t = PairTerms { hydro: self.pair_stresslet(st, v, e), ..Default::default() };
        if let Some(c) = &st.contact {
            if with_static {
                t.contact = Some(virial(&st.r_vec, &c.static_force_on_q()));
            }
            if c.gamma_t > 0.0 || c.dashpot.is_some() {
                t.dashpot = Some(virial(&st.r_vec, &self.dashpot_force_on_q(st, v)));
            }
        }
        if with_static && st.repulsion != 0.0 {
            t.repulsion = Some(virial(&st.r_vec, &(st.n() * st.repulsion)));
        }
        t
    }

    /// Force on q of the dashpots of a pair in contact (normal and tangential), force units.
    pub(super) fn dashpot_force_on_q(&self, st: &PairState, v: &Velocities) -> Vec3 {
        let Some(c) = &st.contact else { return Vec3::zeros() };
        let (p, q) = (st.p as usize, st.q as usize);
        let e = self.e_inf * v.gamma_dot;
        let mut f = Vec3::zeros();
        if let Some(dp) = &c.dashpot {
            // the lfdem dashpot on the total velocities: U_p - U_q = dU_p - dU_q - (E r + Omega_inf x r)
            let w_inf = self.model.flow.vorticity() * v.gamma_dot;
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
    pub(super) fn contact_force_on_q(&self, st: &PairState, v: &Velocities) -> Vec3 {
        match &st.contact {
            Some(c) => c.static_force_on_q() + self.dashpot_force_on_q(st, v),
            None => Vec3::zeros(),
        }
    }

    /// Force of the suspension on each group of fixed particles (`[g - 1]` for group `g`),
    /// force units: the pair forces on the group's particles (lubrication, contacts,
    /// repulsion; [`super::fixed`]).
    pub(super) fn fixed_group_forces(&self, v: &Velocities) -> Vec<Vec3> {
        let fixed = &self.model.fixed;
        let mut out = vec![Vec3::zeros(); fixed.groups];
        for st in self.states {
            let (p, q) = (st.p as usize, st.q as usize);
            if !(fixed.is_fixed(p) || fixed.is_fixed(q)) {
                continue;
            }
            let lub = self.lubrication_forces(st, v);
            let on_q = self.contact_force_on_q(st, v) + st.n() * st.repulsion;
            for (i, f) in [(p, lub.f_p - on_q), (q, lub.f_q + on_q)] {
                if fixed.is_fixed(i) {
                    out[fixed.group[i] as usize - 1] += f;
                }
            }
        }
        out
    }

    /// Lubrication force and torque on p and q for velocities `v` (zero when out of range).
    pub(super) fn lubrication_forces(&self, st: &PairState, v: &Velocities) -> crate::lubrication::StrainForces {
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
    pub(super) fn contact_speeds(&self, v: &Velocities) -> Vec<f64> {
        self.frictional_motions(v).iter().map(|(sliding, rolling)| sliding.norm().max(rolling.norm())).collect()
    }

    /// For each frictional contact, the rate at which the change of its velocities from `v0`
    /// to `v1` changes its spring forces, as the displacement rate that would change the
    /// normal spring's force as much, units of a per unit time (empty without friction): the
    /// error estimate of its springs' update ([`crate::integrate`], error control). A
    /// spring's force changes by `kt` times its stretch, so the change of the sliding
    /// velocity counts `kt / kn` times, that of the rolling velocity `kr / kn` times (the
    /// stiffness scale of the `lfdem` model is common to all three). The whole change
    /// counts, sliding contacts included: a sliding contact's stretch decides when it sticks
    /// again.
    pub(super) fn contact_error_rates(&self, v0: &Velocities, v1: &Velocities) -> Vec<f64> {
        let Some(f) = &self.model.contact.friction else { return Vec::new() };
        let kn = self.model.contact.kn;
        let (wt, wr) = (f.kt / kn, f.kr / kn);
        let (m0, m1) = (self.frictional_motions(v0), self.frictional_motions(v1));
        m0.iter().zip(&m1).map(|((s0, r0), (s1, r1))| (wt * (s1 - s0).norm()).max(wr * (r1 - r0).norm())).collect()
    }

    /// The sliding and rolling velocities (zero without rolling friction) of each
    /// frictional contact at velocities `v`, in pair order, units of a per unit time.
    fn frictional_motions(&self, v: &Velocities) -> Vec<(Vec3, Vec3)> {
        let Some(f) = &self.model.contact.friction else { return Vec::new() };
        let e = self.e_inf * v.gamma_dot;
        let mut motions = Vec::new();
        for st in self.states {
            let Some(c) = &st.contact else { continue };
            if !c.state.is_frictional() {
                continue;
            }
            let (p, q) = (st.p as usize, st.q as usize);
            let m = kinematics::PairMotion { du_p: v.du[p], du_q: v.du[q], dw_p: v.dw(p), dw_q: v.dw(q), e: &e };
            let rolling = if f.mu_rolling > 0.0 { kinematics::rolling_velocity(&c.geometry, &m) } else { Vec3::zeros() };
            motions.push((kinematics::sliding_velocity(&c.geometry, &m), rolling));
        }
        motions
    }
}

/// Pair states per block of the parallel stresslet sums: their terms are kept for one
/// block at a time, in one buffer for all blocks, then summed in order (few enough blocks
/// that the tasks' dispatch does not dominate, and a buffer of a few megabytes).
const STATES_PER_BLOCK: usize = 16384;

/// One pair's terms of the stresslet sums ([`Observation::stresslet_sums`]).
#[derive(Default)]
struct PairTerms {
    /// Lubrication stresslets of both spheres.
    hydro: Option<Matrix3<f64>>,
    /// Virials `r F` of the springs, the dashpots and the repulsion (subtracted).
    contact: Option<Matrix3<f64>>,
    dashpot: Option<Matrix3<f64>>,
    repulsion: Option<Matrix3<f64>>,
}

impl PairTerms {
    /// Add the terms to the sums (the serial loop's operations, in its order).
    #[inline]
    fn add_to(&self, s: &mut StressletSums) {
        if let Some(sl) = &self.hydro {
            s.hydro += sl;
        }
        if let Some(m) = &self.contact {
            s.contact -= m;
        }
        if let Some(m) = &self.dashpot {
            s.dashpot -= m;
        }
        if let Some(m) = &self.repulsion {
            s.repulsion -= m;
        }
    }
}

/// Symmetrised `r F^T`.
#[inline]
fn virial(r: &Vec3, f: &Vec3) -> Matrix3<f64> {
    (r * f.transpose() + f * r.transpose()) * 0.5
}
