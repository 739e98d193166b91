//! The relative motions that stretch the contact springs.
//!
//! Sliding velocity of q relative to p at the contact point (Mari et al. 2014, eq. 9):
//! `v_s = (I - n n) (U_q - U_p) + n x (l_p Omega_p + l_q Omega_q)`; rolling velocity
//! (Luding 2008, eq. 9): `v_r = a_pq (Omega_p - Omega_q) x n` with the reduced radius
//! `a_pq`. Velocities are split into the imposed flow and the non-affine part; for simple
//! shear `U_q - U_p = dU_q - dU_p + gamma_dot (E + W) r` and `Omega = dOmega + Omega_inf`,
//! and because `l_p + l_q = r` the vorticity terms cancel, leaving
//! `v_s = (I - n n) (dU_q - dU_p + gamma_dot E r) + n x (l_p dOmega_p + l_q dOmega_q)`.
//! Units of `a` per unit time.

use super::geometry::ContactGeometry;
use nalgebra::Matrix3;
use oobleck_geometry::Vec3;

/// The non-affine velocities of the two spheres of a pair and the imposed rate of strain.
#[derive(Clone, Copy, Debug)]
pub struct PairMotion<'a> {
    pub du_p: Vec3,
    pub du_q: Vec3,
    pub dw_p: Vec3,
    pub dw_q: Vec3,
    /// Imposed rate of strain `gamma_dot E`.
    pub e: &'a Matrix3<f64>,
}

/// Remove the normal component: `(I - n n) v`.
#[inline]
pub fn tangential(n: &Vec3, v: &Vec3) -> Vec3 {
    v - n * n.dot(v)
}

/// Sliding velocity of q relative to p at the contact point (tangential).
pub fn sliding_velocity(g: &ContactGeometry, m: &PairMotion) -> Vec3 {
    let affine = m.e * (g.n * g.r);
    tangential(&g.n, &(m.du_q - m.du_p + affine)) + g.n.cross(&(m.dw_p * g.lever_p + m.dw_q * g.lever_q))
}

/// Rolling velocity of the pair (tangential; zero when both spin alike).
pub fn rolling_velocity(g: &ContactGeometry, m: &PairMotion) -> Vec3 {
    (m.dw_p - m.dw_q).cross(&g.n) * g.reduced_radius
}
