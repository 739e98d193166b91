//! Pair lubrication: the 12x12 (or 6x6 at squeeze level) resistance of two spheres
//! and their stresslets, built from the near-field scalars of both "views".
//!
//! Jeffrey & Onishi (1984) and Jeffrey (1992) write, for spheres 1 and 2,
//!
//! ```text
//! F_1 = -(A11 dU1 + A12 dU2 + B~11 dW1 + B~12 dW2) + (G~11 + G~12) : E
//! T_1 = -(B11 dU1 + B12 dU2 + C11 dW1 + C12 dW2)  + (H~11 + H~12) : E
//! S_1 = -(G11 dU1 + G12 dU2 + H11 dW1 + H12 dW2)  + (M11 + M12) : E
//! ```
//!
//! with `dU = U - U_inf(x)`, `dW = Omega - Omega_inf`, `B~ab = (B_ba)^T`, `G~ab_ijk = G_ba_jki`
//! (likewise H). The functions "11" and "12" are evaluated with sphere p as sphere 1
//! (radius ratio `a_q/a_p`, `n` from p to q, scale `a_p`); the functions of sphere q
//! ("22" and "21") are the same functions seen from q: ratio `a_p/a_q`, `-n`, scale `a_q`.
//! So one routine serves both spheres and the blocks of p and q cannot disagree.
//! The matrix is symmetric by construction: `R_qp = R_pq^T`, and `R_pq` takes its
//! translation and rotation blocks from p's view (exchange symmetry makes q's view give
//! the same values; a test checks it).
//!
//! Units (rate control): forces in `6 pi eta a^2 gamma_dot`, torques and stresslets in
//! `6 pi eta a^3 gamma_dot`, with `a` the smallest radius. The dimensional scales of
//! the scalar functions (normalised by `6 pi eta a1`, `4 pi eta a1^2`, `8 pi eta a1^3`,
//! `(20/3) pi eta a1^3`) therefore become `a1`, `(2/3) a1^2`, `(4/3) a1^3`, `(10/9) a1^3`.

use super::scalars::PairScalars;
use super::tensors::*;
use nalgebra::Matrix3;
use oobleck_geometry::Vec3;

/// Scale of A (normalised by 6 pi eta a1) in rate units: `a1`.
#[inline]
fn scale_a(a1: f64) -> f64 {
    a1
}
/// Scale of B and G (normalised by 4 pi eta a1^2) in rate units: `(2/3) a1^2`.
#[inline]
fn scale_bg(a1: f64) -> f64 {
    2.0 / 3.0 * a1 * a1
}
/// Scale of C and H (normalised by 8 pi eta a1^3) in rate units: `(4/3) a1^3`.
#[inline]
fn scale_ch(a1: f64) -> f64 {
    4.0 / 3.0 * a1 * a1 * a1
}
/// Scale of M (normalised by (20/3) pi eta a1^3) in rate units: `(10/9) a1^3`.
#[inline]
fn scale_m(a1: f64) -> f64 {
    10.0 / 9.0 * a1 * a1 * a1
}

/// One sphere's view of a pair: its radius, the unit vector to the other sphere,
/// and the near-field scalars with itself as sphere 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairView {
    /// Radius of this sphere ("sphere 1"), units of a.
    pub a1: f64,
    /// Unit vector from this sphere to the other.
    pub n: Vec3,
    /// Scalars with this sphere as sphere 1.
    pub s: PairScalars,
}

impl PairView {
    /// `A11`: force on this sphere from its own translation.
    pub fn a11(&self) -> Matrix3<f64> {
        xy_tensor(self.s.xa11, self.s.ya11, &self.n) * scale_a(self.a1)
    }
    /// `A12`: force on this sphere from the other's translation.
    pub fn a12(&self) -> Matrix3<f64> {
        xy_tensor(self.s.xa12, self.s.ya12, &self.n) * scale_a(self.a1)
    }
    /// `B11`: torque on this sphere from its own translation.
    pub fn b11(&self) -> Matrix3<f64> {
        b_tensor(self.s.yb11, &self.n) * scale_bg(self.a1)
    }
    /// `B12`: torque on this sphere from the other's translation.
    pub fn b12(&self) -> Matrix3<f64> {
        b_tensor(self.s.yb12, &self.n) * scale_bg(self.a1)
    }
    /// `C11`: torque on this sphere from its own rotation (the non-singular X^C is not kept).
    pub fn c11(&self) -> Matrix3<f64> {
        xy_tensor(0.0, self.s.yc11, &self.n) * scale_ch(self.a1)
    }
    /// `C12`: torque on this sphere from the other's rotation.
    pub fn c12(&self) -> Matrix3<f64> {
        xy_tensor(0.0, self.s.yc12, &self.n) * scale_ch(self.a1)
    }
    /// Stresslet on this sphere given the non-affine velocities of both spheres:
    /// `M : E - G11 . dU_self - G12 . dU_other - H11 . dW_self - H12 . dW_other`, the forms
    /// of [`super::tensors`] (`g_dot_u`, `h_dot_w`, `m_colon_e`) summed before they are built:
    /// all of them are `alpha n n + beta I + n w^T + w n^T`, so only `alpha`, `beta` and
    /// `w` are accumulated (tested against the sum of the separate tensors).
    fn stresslet(
        &self,
        du_self: &Vec3,
        du_other: &Vec3,
        dw_self: &Vec3,
        dw_other: &Vec3,
        e: &Matrix3<f64>,
        convention: StressletConvention,
    ) -> Matrix3<f64> {
        let (s, n) = (&self.s, &self.n);
        let (sg, sh, sm) = (scale_bg(self.a1), scale_ch(self.a1), scale_m(self.a1));
        // the rotation term's coefficients: Y^H, or that code's Y^M in their place
        let (rot11, rot12, s_rot) = match convention {
            StressletConvention::Traceless => (s.yh11, s.yh12, sh),
            StressletConvention::Lfdem => (s.ym11, s.ym12, sm),
        };
        let en = e * n;
        let nen = n.dot(&en);
        let (nu1, nu2) = (n.dot(du_self), n.dot(du_other));
        // X parts (n n - I/3) c and the -2 n n (Y n.u) parts
        let c_m = 1.5 * (s.xm11 + s.xm12) * nen * sm;
        let c_g = (s.xg11 * nu1 + s.xg12 * nu2) * sg;
        let y_m = (s.ym11 + s.ym12) * sm;
        let alpha = c_m - c_g - 2.0 * y_m * nen + 2.0 * (s.yg11 * nu1 + s.yg12 * nu2) * sg;
        let beta = match convention {
            StressletConvention::Traceless => (c_g - c_m) / 3.0,
            StressletConvention::Lfdem => 0.0,
        };
        // the symmetrised n w^T parts
        let w = en * y_m - (du_self * s.yg11 + du_other * s.yg12) * sg - (dw_self * rot11 + dw_other * rot12).cross(n) * s_rot;
        let mut out = n * (n * alpha + w).transpose() + w * n.transpose();
        for i in 0..3 {
            out[(i, i)] += beta;
        }
        out
    }
}

/// How the pair stresslets are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StressletConvention {
    /// Jeffrey (1992): the `X^G` and `X^M` terms carry `(n n - I/3)`, so the stresslets are
    /// traceless and the pair lubrication adds no particle pressure.
    Traceless,
    /// The C++ LF-DEM code's (ryseto/LF_DEM 00fa7cc0, `Lubrication::addGUStresslet` and
    /// `addMEStresslet`): the `X^G` and `X^M` terms carry `n n` without the trace removal
    /// (so its particle pressure has a lubrication part), and the rotation term
    /// `H . Omega` is evaluated with the `Y^M` coefficients in place of `Y^H` (for equal
    /// spheres the two sums `11 + 12` agree; the terms differ for unequal rotations).
    Lfdem,
}

/// The lubrication resistance of one pair (p, q), from both views.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairResistance {
    /// View of sphere p (n from p to q).
    pub p: PairView,
    /// View of sphere q (n from q to p).
    pub q: PairView,
}

/// Translation-translation, rotation-translation and rotation-rotation blocks of a pair.
#[derive(Clone, Copy, Debug)]
pub struct PairBlocks {
    /// `R_FU` blocks: pp, pq, qq (qp is the transpose of pq).
    pub a_pp: Matrix3<f64>,
    pub a_pq: Matrix3<f64>,
    pub a_qq: Matrix3<f64>,
    /// `R_TU` blocks: torque on the first index from translation of the second.
    pub b_pp: Matrix3<f64>,
    pub b_pq: Matrix3<f64>,
    pub b_qp: Matrix3<f64>,
    pub b_qq: Matrix3<f64>,
    /// `R_TW` blocks: pp, pq, qq.
    pub c_pp: Matrix3<f64>,
    pub c_pq: Matrix3<f64>,
    pub c_qq: Matrix3<f64>,
}

/// The blocks of [`PairBlocks`] as the scalars of their tensor forms about `n` (from p to
/// q): `A` and `C` blocks are `X n n + Y (I - n n)` (`[X, Y]`), `B` blocks are
/// `b_tensor(Y, n)` (`u -> Y (u x n)`, so a view seen along `-n` changes the sign). The
/// assembly adds these straight into the matrix without building 3 x 3 tensors.
#[derive(Clone, Copy, Debug)]
pub struct PairCouplings {
    pub n: Vec3,
    pub a_pp: [f64; 2],
    pub a_pq: [f64; 2],
    pub a_qq: [f64; 2],
    pub b_pp: f64,
    pub b_pq: f64,
    pub b_qp: f64,
    pub b_qq: f64,
    pub c_pp: [f64; 2],
    pub c_pq: [f64; 2],
    pub c_qq: [f64; 2],
}

/// Forces and torques on p and q from the imposed strain rate, `R_FE : E`.
#[derive(Clone, Copy, Debug, Default)]
pub struct StrainForces {
    pub f_p: Vec3,
    pub f_q: Vec3,
    pub t_p: Vec3,
    pub t_q: Vec3,
}

impl PairResistance {
    /// Build from the radii, the unit vector `n` from p to q, and the scalars of both views
    /// (`s_p` with ratio `a_q/a_p`, `s_q` with ratio `a_p/a_q`).
    pub fn new(a_p: f64, a_q: f64, n: Vec3, s_p: PairScalars, s_q: PairScalars) -> Self {
        PairResistance { p: PairView { a1: a_p, n, s: s_p }, q: PairView { a1: a_q, n: -n, s: s_q } }
    }

    /// The resistance blocks (see module doc).
    pub fn blocks(&self) -> PairBlocks {
        PairBlocks {
            a_pp: self.p.a11(),
            a_pq: self.p.a12(),
            a_qq: self.q.a11(),
            b_pp: self.p.b11(),
            b_pq: self.p.b12(),
            b_qp: self.q.b12(),
            b_qq: self.q.b11(),
            c_pp: self.p.c11(),
            c_pq: self.p.c12(),
            c_qq: self.q.c11(),
        }
    }

    /// The blocks as scalars of their tensor forms ([`PairCouplings`]); the same blocks as
    /// [`PairResistance::blocks`] (tested to round-off).
    #[inline]
    pub fn couplings(&self) -> PairCouplings {
        let (p, q) = (&self.p, &self.q);
        let (sa_p, sa_q) = (scale_a(p.a1), scale_a(q.a1));
        let (sb_p, sb_q) = (scale_bg(p.a1), scale_bg(q.a1));
        let (sc_p, sc_q) = (scale_ch(p.a1), scale_ch(q.a1));
        PairCouplings {
            n: p.n,
            a_pp: [p.s.xa11 * sa_p, p.s.ya11 * sa_p],
            a_pq: [p.s.xa12 * sa_p, p.s.ya12 * sa_p],
            a_qq: [q.s.xa11 * sa_q, q.s.ya11 * sa_q],
            b_pp: p.s.yb11 * sb_p,
            b_pq: p.s.yb12 * sb_p,
            // q's view has -n
            b_qp: -q.s.yb12 * sb_q,
            b_qq: -q.s.yb11 * sb_q,
            c_pp: [0.0, p.s.yc11 * sc_p],
            c_pq: [0.0, p.s.yc12 * sc_p],
            c_qq: [0.0, q.s.yc11 * sc_q],
        }
    }

    /// `R_FE : E` for both spheres: `F_p = G11p^T:E + G12q^T:E` (G~ symmetry), likewise
    /// torques. With `g(x, y) = (x - 2 y)(n.E.n) n + 2 y E n` (`tensors::g_colon_e` about
    /// p's `n`; odd in `n`, so q's view, along `-n`, enters with a minus sign) and
    /// `h(y) = 2 y n x E n` (`tensors::h_colon_e`, even in `n`), both linear in the scalars,
    /// each force and torque is one such form (tested against the separate contractions).
    #[inline]
    pub fn strain_forces(&self, e: &Matrix3<f64>) -> StrainForces {
        let (p, q) = (&self.p.s, &self.q.s);
        let n = &self.p.n;
        let en = e * n;
        let nen = n.dot(&en);
        let g = |x: f64, y: f64| n * ((x - 2.0 * y) * nen) + en * (2.0 * y);
        let h = n.cross(&en) * 2.0;
        let (sg_p, sg_q) = (scale_bg(self.p.a1), scale_bg(self.q.a1));
        let (sh_p, sh_q) = (scale_ch(self.p.a1), scale_ch(self.q.a1));
        StrainForces {
            f_p: g(p.xg11 * sg_p - q.xg12 * sg_q, p.yg11 * sg_p - q.yg12 * sg_q),
            f_q: g(p.xg12 * sg_p - q.xg11 * sg_q, p.yg12 * sg_p - q.yg11 * sg_q),
            t_p: h * (p.yh11 * sh_p + q.yh12 * sh_q),
            t_q: h * (q.yh11 * sh_q + p.yh12 * sh_p),
        }
    }

    /// Lubrication stresslets of p and q for non-affine velocities `du`, `dw` (traceless).
    pub fn stresslets(&self, du_p: &Vec3, du_q: &Vec3, dw_p: &Vec3, dw_q: &Vec3, e: &Matrix3<f64>) -> (Matrix3<f64>, Matrix3<f64>) {
        self.stresslets_with(du_p, du_q, dw_p, dw_q, e, StressletConvention::Traceless)
    }

    /// Lubrication stresslets of p and q in a given [`StressletConvention`].
    pub fn stresslets_with(
        &self,
        du_p: &Vec3,
        du_q: &Vec3,
        dw_p: &Vec3,
        dw_q: &Vec3,
        e: &Matrix3<f64>,
        convention: StressletConvention,
    ) -> (Matrix3<f64>, Matrix3<f64>) {
        (self.p.stresslet(du_p, du_q, dw_p, dw_q, e, convention), self.q.stresslet(du_q, du_p, dw_q, dw_p, e, convention))
    }

    /// Lubrication forces and torques on p and q for given non-affine velocities:
    /// `F = -R (dU, dW) + R_FE : E` (used for output and for the power balance).
    pub fn forces(&self, du_p: &Vec3, du_q: &Vec3, dw_p: &Vec3, dw_q: &Vec3, e: &Matrix3<f64>) -> StrainForces {
        let b = self.blocks();
        let se = self.strain_forces(e);
        StrainForces {
            f_p: se.f_p - (b.a_pp * du_p + b.a_pq * du_q + b.b_pp.transpose() * dw_p + b.b_qp.transpose() * dw_q),
            f_q: se.f_q - (b.a_pq.transpose() * du_p + b.a_qq * du_q + b.b_pq.transpose() * dw_p + b.b_qq.transpose() * dw_q),
            t_p: se.t_p - (b.b_pp * du_p + b.b_pq * du_q + b.c_pp * dw_p + b.c_pq * dw_q),
            t_q: se.t_q - (b.b_qp * du_p + b.b_qq * du_q + b.c_pq.transpose() * dw_p + b.c_qq * dw_q),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lubrication::{Lubrication, NearFieldCoefficients};

    /// The fused strain forces and stresslets equal the sums of the separate tensor
    /// contractions of [`super::super::tensors`] (themselves tested against their index
    /// definitions), for unequal spheres, both views, random velocities and a general
    /// symmetric traceless rate of strain.
    #[test]
    fn fused_forms_equal_the_separate_contractions() {
        let mut e = Matrix3::new(0.1, 0.5, -0.2, 0.5, 0.3, 0.4, -0.2, 0.4, -0.4);
        e = (e + e.transpose()) / 2.0;
        let u = [Vec3::new(0.2, 1.1, -0.4), Vec3::new(-0.9, 0.3, 0.5)];
        let w = [Vec3::new(-0.7, 0.3, 0.9), Vec3::new(0.4, -1.3, 0.2)];
        for &(a_p, a_q, xi) in &[(1.0, 1.4, 1e-3), (1.4, 1.0, 0.05), (1.0, 3.0, 0.3)] {
            let n = Vec3::new(0.3, -0.5, 0.7).normalize();
            let sp = NearFieldCoefficients::new(a_q / a_p).evaluate(xi, Lubrication::Full);
            let sq = NearFieldCoefficients::new(a_p / a_q).evaluate(xi, Lubrication::Full);
            let pr = PairResistance::new(a_p, a_q, n, sp, sq);
            let (vp, vq) = (&pr.p, &pr.q);
            // strain forces from the separate G^T:E and H^T:E of each view
            let g = |v: &PairView, x: f64, y: f64| g_colon_e(x, y, &v.n, &e) * scale_bg(v.a1);
            let h = |v: &PairView, y: f64| h_colon_e(y, &v.n, &e) * scale_ch(v.a1);
            let f = pr.strain_forces(&e);
            let f_p = g(vp, vp.s.xg11, vp.s.yg11) + g(vq, vq.s.xg12, vq.s.yg12);
            let f_q = g(vq, vq.s.xg11, vq.s.yg11) + g(vp, vp.s.xg12, vp.s.yg12);
            let t_p = h(vp, vp.s.yh11) + h(vq, vq.s.yh12);
            let t_q = h(vq, vq.s.yh11) + h(vp, vp.s.yh12);
            for (a, b) in [(f.f_p, f_p), (f.f_q, f_q), (f.t_p, t_p), (f.t_q, t_q)] {
                assert!((a - b).norm() <= 1e-12 * (1.0 + b.norm()), "{a_p} {a_q} {xi}: {a} vs {b}");
            }
            // stresslets from the separate G . u, H . w and M : E
            for (v, us, uo, ws, wo) in [(vp, u[0], u[1], w[0], w[1]), (vq, u[1], u[0], w[1], w[0])] {
                let s = &v.s;
                let reference = m_colon_e(s.xm11 + s.xm12, s.ym11 + s.ym12, &v.n, &e) * scale_m(v.a1)
                    - (g_dot_u(s.xg11, s.yg11, &v.n, &us) + g_dot_u(s.xg12, s.yg12, &v.n, &uo)) * scale_bg(v.a1)
                    - (h_dot_w(s.yh11, &v.n, &ws) + h_dot_w(s.yh12, &v.n, &wo)) * scale_ch(v.a1);
                let fused = v.stresslet(&us, &uo, &ws, &wo, &e, StressletConvention::Traceless);
                assert!((fused - reference).norm() <= 1e-12 * (1.0 + reference.norm()), "{a_p} {a_q} {xi}: {fused} vs {reference}");
            }
        }
    }
}
