//! Observations of an evaluated configuration at given velocities: the stresslet sums by
//! the force that carries them ([`StressletSums`]: the lubrication stresslets of
//! [`crate::lubrication::PairResistance`] in the model's [`crate::lubrication::StressletConvention`],
//! the Einstein stresslet of [`crate::onebody`], the virials `-r F` of the contact springs,
//! dashpots and repulsion; Batchelor 1970, planning notes eq. 11), their split by the
//! source of the velocities as the C++ LF-DEM code reports it
//! ([`Observation::by_source`]), and per-pair output: lubrication, dashpot and contact
//! forces, and the sliding and rolling speeds of the frictional contacts that bound the step.
//! The stresslet sums run in parallel over fixed blocks of pairs ([`crate::par`]).

use super::balance::BalanceError;
use super::model::BalanceModel;
use super::pairs::{PairState, SpringFlow};
use super::rhs::Source;
use super::velocities::Velocities;
use crate::contact::{kinematics, ContactHistory};
use crate::onebody;
use crate::stress::StressletSums;
use nalgebra::Matrix3;
use oobleck_geometry::{SimBox, Vec3};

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
        // fixed blocks of pairs, each summed in pair order, then the blocks in order
        // ([`crate::par`]: the same bits whatever the thread count)
        let blocks = crate::par::map_chunks(self.states, STATES_PER_BLOCK, |block| {
            let mut b = StressletSums::default();
            for st in block {
                if let Some(sl) = self.pair_stresslet(st, v, &e) {
                    b.hydro += sl;
                }
                if let Some(c) = &st.contact {
                    if with_static {
                        b.contact -= virial(&st.r_vec, &c.static_force_on_q());
                    }
                    if c.gamma_t > 0.0 || c.dashpot.is_some() {
                        b.dashpot -= virial(&st.r_vec, &self.dashpot_force_on_q(st, v));
                    }
                }
                if with_static && st.repulsion != 0.0 {
                    b.repulsion -= virial(&st.r_vec, &(st.n() * st.repulsion));
                }
            }
            b
        });
        for b in &blocks {
            s.hydro += b.hydro;
            s.contact += b.contact;
            s.dashpot += b.dashpot;
            s.repulsion += b.repulsion;
        }
        s
    }

    /// Counts and the largest overlap over the pair states ([`PairCensus`]), in parallel
    /// over fixed blocks of pairs (integer counts and a maximum: exact in any grouping).
    pub(super) fn census(&self, radius: &[f64]) -> PairCensus {
        let blocks = crate::par::map_chunks(self.states, STATES_PER_BLOCK, |block| {
            let mut c = PairCensus::default();
            for st in block {
                if let Some(contact) = &st.contact {
                    c.contacts += 1;
                    if contact.state.is_frictional() {
                        c.frictional += 1;
                        if contact.state == crate::contact::ContactState::Sliding {
                            c.sliding += 1;
                        }
                    }
                }
                if st.lub.is_some() || st.in_contact() {
                    c.interactions += 1;
                }
                let overlap = st.overlap / radius[st.p as usize].min(radius[st.q as usize]);
                if overlap > c.max_overlap {
                    (c.max_overlap, c.worst) = (overlap, Some((st.p, st.q)));
                }
            }
            c
        });
        let mut all = PairCensus::default();
        for c in blocks {
            all.contacts += c.contacts;
            all.frictional += c.frictional;
            all.sliding += c.sliding;
            all.interactions += c.interactions;
            // the first pair of the largest overlap, in pair order
            if c.max_overlap > all.max_overlap {
                (all.max_overlap, all.worst) = (c.max_overlap, c.worst);
            }
        }
        all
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

    /// For each frictional contact, the error of its springs' update over a step of `dt`:
    /// the difference between the springs it carries to the step's end with the step's
    /// velocities `v` and with the Euler step's `v0` (the embedded pair of the particles'
    /// estimate, applied to the springs' state), each update that of the step itself
    /// ([`crate::contact::ContactLaw::step_history`], from the histories `start` of the
    /// step's start `(box0, x0)`, aligned with the pair list, to the pairs evaluated last).
    /// It is counted as the normal displacement that changes the normal spring's force as
    /// much, units of a: a spring's force is `kt` times its stretch, so the tangential
    /// stretch counts `kt / kn` times, the rolling stretch `kr / kn` times (the stiffness
    /// scale of the `lfdem` model is common to all three). Empty without friction.
    ///
    /// For a sticking contact this is `dt |s - s0|`, the change of its sliding velocity
    /// over the step. The update also caps the stretch at the Coulomb limit, so for a
    /// contact that slides in both updates a change of velocity along its stretch changes
    /// nothing, and one across it turns the stretch by its share of the trial stretch; a
    /// contact that sticks in one and slides in the other counts the difference of the two.
    /// A contact that turns frictional within the step (it touches, or its load crosses
    /// the critical load) gathers stretch after that only, in both updates alike.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn contact_errors(
        &self,
        v0: &Velocities,
        v: &Velocities,
        dt: f64,
        start: &[Option<ContactHistory>],
        box0: &SimBox,
        x0: &[Vec3],
        radius: &[f64],
    ) -> Vec<f64> {
        let law = &self.model.contact;
        let Some(f) = &law.friction else { return Vec::new() };
        let (wt, wr) = (f.kt / law.kn, f.kr / law.kn);
        let (flow0, flow) = (SpringFlow::of(self.model, v0), SpringFlow::of(self.model, v));
        self.frictional_states()
            .map(|st| {
                let c = st.contact.as_ref().expect("a frictional state has a contact");
                let (p, q) = (st.p as usize, st.q as usize);
                let g0 = law.geometry(&box0.separation(&x0[p], &x0[q]), radius[p], radius[q]);
                let h = start.get(st.k as usize).and_then(|h| h.as_ref());
                let update = |flow: &SpringFlow, v: &Velocities| {
                    let (m, spin) = flow.motion(v, p, q);
                    law.step_history(h, &g0, &c.geometry, &m, &spin, dt).unwrap_or_default()
                };
                let (euler, step) = (update(&flow0, v0), update(&flow, v));
                (wt * (step.stretch - euler.stretch).norm()).max(wr * (step.roll - euler.roll).norm())
            })
            .collect()
    }

    /// The states of the frictional contacts (sticking or sliding), in pair order.
    fn frictional_states(&self) -> impl Iterator<Item = &PairState> {
        self.states.iter().filter(|st| st.contact.as_ref().is_some_and(|c| c.state.is_frictional()))
    }

    /// The sliding and rolling velocities (zero without rolling friction) of each
    /// frictional contact at velocities `v`, in pair order, units of a per unit time.
    fn frictional_motions(&self, v: &Velocities) -> Vec<(Vec3, Vec3)> {
        let Some(f) = &self.model.contact.friction else { return Vec::new() };
        let e = self.e_inf * v.gamma_dot;
        let mut motions = Vec::new();
        for st in self.frictional_states() {
            let c = st.contact.as_ref().expect("a frictional state has a contact");
            let (p, q) = (st.p as usize, st.q as usize);
            let m = kinematics::PairMotion { du_p: v.du[p], du_q: v.du[q], dw_p: v.dw(p), dw_q: v.dw(q), e: &e };
            let rolling = if f.mu_rolling > 0.0 { kinematics::rolling_velocity(&c.geometry, &m) } else { Vec3::zeros() };
            motions.push((kinematics::sliding_velocity(&c.geometry, &m), rolling));
        }
        motions
    }
}

/// Counts over the pair states of an evaluation, and their largest overlap.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairCensus {
    /// Pairs in contact; of those the frictional ones (sticking or sliding), and of those
    /// the sliding ones.
    pub contacts: usize,
    pub frictional: usize,
    pub sliding: usize,
    /// Pairs within the lubrication or contact range.
    pub interactions: usize,
    /// Largest overlap over the smaller radius of its pair (0 without overlap).
    pub max_overlap: f64,
    /// The pair `(p, q)` of the largest overlap (the first in pair order); None without overlap.
    pub worst: Option<(u32, u32)>,
}

/// Pair states per block of the stresslet sums (enough work per block that the tasks'
/// dispatch does not matter, and blocks enough to balance the threads at N of a few
/// thousand).
const STATES_PER_BLOCK: usize = 1024;

/// Symmetrised `r F^T`.
#[inline]
fn virial(r: &Vec3, f: &Vec3) -> Matrix3<f64> {
    (r * f.transpose() + f * r.transpose()) * 0.5
}
