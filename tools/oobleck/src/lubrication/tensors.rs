//! Contractions of the two-sphere resistance tensors with velocities and the strain rate.
//!
//! Tensor forms of Jeffrey & Onishi (1984, eqs. 1.6-1.8) and Jeffrey (1992, eqs.
//! 1.5-1.7), with `n` the unit vector from sphere 1 to sphere 2 and the scalar
//! functions `X`, `Y` multiplying the basis tensors:
//!
//! - `A_ij = X n_i n_j + Y (delta_ij - n_i n_j)` (and `C` alike),
//! - `B_ij = Y eps_ijk n_k`, so `B u = u x n`,
//! - `G_ijk = X (n_i n_j - delta_ij/3) n_k + Y (n_i delta_jk + n_j delta_ik - 2 n_i n_j n_k)`,
//! - `H_ijk = Y (n_i eps_jkl n_l + n_j eps_ikl n_l)`,
//! - `M_ijkl E_kl = (3/2) X (n n - I/3)(n.E.n) + Y (n (E n) + (E n) n - 2 n n (n.E.n))`
//!   for traceless symmetric `E` (the `Z^M` part is O(1), not singular, and not kept).
//!
//! The functions here return these contractions for unit scalars and unit
//! dimensional prefactors; the caller multiplies by the scalar function and by
//! the dimensional scale (`6 pi eta a1`, `4 pi eta a1^2`, ...).

use nalgebra::Matrix3;
use oobleck_geometry::Vec3;

/// `n n^T`.
#[inline]
pub fn nn(n: &Vec3) -> Matrix3<f64> {
    n * n.transpose()
}

/// `X n n + Y (I - n n)`: the form of `A` and `C`.
#[inline]
pub fn xy_tensor(x: f64, y: f64, n: &Vec3) -> Matrix3<f64> {
    let p = nn(n);
    p * (x - y) + Matrix3::identity() * y
}

/// Matrix of `u -> Y (u x n)`: the form of `B` (torque from translation).
#[inline]
pub fn b_tensor(y: f64, n: &Vec3) -> Matrix3<f64> {
    // (u x n) = -[n]_x u
    -n.cross_matrix() * y
}

/// `G . u`: stresslet from a translation `u` (symmetric, traceless).
#[inline]
pub fn g_dot_u(x: f64, y: f64, n: &Vec3, u: &Vec3) -> Matrix3<f64> {
    let nu = n.dot(u);
    let p = nn(n);
    (p - Matrix3::identity() / 3.0) * (x * nu) + (n * u.transpose() + u * n.transpose() - p * (2.0 * nu)) * y
}

/// `G^T : E`, i.e. `f_k = G_ijk E_ij`: force from the strain rate (E traceless symmetric).
#[inline]
pub fn g_colon_e(x: f64, y: f64, n: &Vec3, e: &Matrix3<f64>) -> Vec3 {
    let en = e * n;
    let nen = n.dot(&en);
    n * (x * nen) + (en - n * nen) * (2.0 * y)
}

/// `H . w`: stresslet from a rotation `w`.
#[inline]
pub fn h_dot_w(y: f64, n: &Vec3, w: &Vec3) -> Matrix3<f64> {
    let t = w.cross(n);
    (n * t.transpose() + t * n.transpose()) * y
}

/// `H^T : E`, i.e. `t_k = H_ijk E_ij`: torque from the strain rate.
#[inline]
pub fn h_colon_e(y: f64, n: &Vec3, e: &Matrix3<f64>) -> Vec3 {
    n.cross(&(e * n)) * (2.0 * y)
}

/// `M : E`: stresslet from the strain rate (X^M and Y^M parts).
#[inline]
pub fn m_colon_e(x: f64, y: f64, n: &Vec3, e: &Matrix3<f64>) -> Matrix3<f64> {
    let en = e * n;
    let nen = n.dot(&en);
    let p = nn(n);
    (p - Matrix3::identity() / 3.0) * (1.5 * x * nen) + (n * en.transpose() + en * n.transpose() - p * (2.0 * nen)) * y
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute-force index contractions of the tensor definitions above.
    fn eps(i: usize, j: usize, k: usize) -> f64 {
        match (i, j, k) {
            (0, 1, 2) | (1, 2, 0) | (2, 0, 1) => 1.0,
            (0, 2, 1) | (2, 1, 0) | (1, 0, 2) => -1.0,
            _ => 0.0,
        }
    }
    fn d(i: usize, j: usize) -> f64 {
        (i == j) as u8 as f64
    }

    #[test]
    fn contractions_match_index_definitions() {
        let n = Vec3::new(0.3, -0.5, 0.7).normalize();
        let u = Vec3::new(0.2, 1.1, -0.4);
        let w = Vec3::new(-0.7, 0.3, 0.9);
        let mut e = Matrix3::new(0.1, 0.5, -0.2, 0.5, 0.3, 0.4, -0.2, 0.4, -0.4);
        e = (e + e.transpose()) / 2.0;
        let (x, y) = (1.7, -0.6);
        let g = |i: usize, j: usize, k: usize| {
            x * (n[i] * n[j] - d(i, j) / 3.0) * n[k] + y * (n[i] * d(j, k) + n[j] * d(i, k) - 2.0 * n[i] * n[j] * n[k])
        };
        let h = |i: usize, j: usize, k: usize| (0..3).map(|l| y * (n[i] * eps(j, k, l) * n[l] + n[j] * eps(i, k, l) * n[l])).sum::<f64>();
        let (gu, ge, hw, he, bu) =
            (g_dot_u(x, y, &n, &u), g_colon_e(x, y, &n, &e), h_dot_w(y, &n, &w), h_colon_e(y, &n, &e), b_tensor(y, &n) * u);
        for i in 0..3 {
            let b: f64 = (0..3).flat_map(|j| (0..3).map(move |k| (j, k))).map(|(j, k)| y * eps(i, j, k) * n[k] * u[j]).sum();
            assert!((bu[i] - b).abs() < 1e-12);
            let mut f = 0.0;
            let mut t = 0.0;
            for j in 0..3 {
                for k in 0..3 {
                    f += g(j, k, i) * e[(j, k)];
                    t += h(j, k, i) * e[(j, k)];
                }
                let s: f64 = (0..3).map(|k| g(i, j, k) * u[k]).sum();
                assert!((gu[(i, j)] - s).abs() < 1e-12);
                let s: f64 = (0..3).map(|k| h(i, j, k) * w[k]).sum();
                assert!((hw[(i, j)] - s).abs() < 1e-12);
                // M from its index definition (X^M and Y^M parts), Jeffrey 1992 eq. 1.7
                let mut m = 0.0;
                for k in 0..3 {
                    for l in 0..3 {
                        let mx = 1.5 * x * (n[i] * n[j] - d(i, j) / 3.0) * (n[k] * n[l] - d(k, l) / 3.0);
                        let my = 0.5
                            * y
                            * (n[i] * d(j, l) * n[k] + n[j] * d(i, l) * n[k] + n[i] * d(j, k) * n[l] + n[j] * d(i, k) * n[l]
                                - 4.0 * n[i] * n[j] * n[k] * n[l]);
                        m += (mx + my) * e[(k, l)];
                    }
                }
                assert!((m_colon_e(x, y, &n, &e)[(i, j)] - m).abs() < 1e-12);
            }
            assert!((ge[i] - f).abs() < 1e-12);
            assert!((he[i] - t).abs() < 1e-12);
        }
    }
}
