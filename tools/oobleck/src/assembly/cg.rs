//! Preconditioned conjugate gradients for the resistance system `R x = b`.
//!
//! `R` is symmetric positive definite (one-body drag plus positive semi-definite pair
//! resistances), so CG converges for any symmetric positive definite preconditioner
//! (Golub & Van Loan, *Matrix Computations*, 4th ed., alg. 11.5.1). The preconditioners
//! used are a Cholesky factor of `R` itself, possibly of an earlier configuration and in
//! single precision ([`super::CholeskySolver`]), or factors of the diagonal blocks of
//! subdomains ([`super::SubdomainPreconditioner`]).
//!
//! The vector updates and the dot products run in parallel ([`crate::par`]); the dot
//! products are summed in fixed blocks, so the iterates are the same to the bit whatever
//! the thread count.

use super::operator::BlockOperator;
use crate::par::{dot, zip_mut};

/// The four vectors of a CG solve (residual, preconditioned residual, direction, and the
/// operator's product with it), kept from solve to solve: at the system sizes of large
/// runs each is hundreds of kilobytes, which the allocator would return to the system at
/// every solve and fault back in, page by page, at the next (with several threads, every
/// unmapping also stops the other cores to flush their address translations).
#[derive(Default)]
pub struct CgWorkspace {
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
}

impl CgWorkspace {
    /// The four vectors at length `n` (their values are left over from earlier solves:
    /// [`pcg`] writes each before it reads it).
    fn vectors(&mut self, n: usize) -> [&mut [f64]; 4] {
        for v in [&mut self.r, &mut self.z, &mut self.p, &mut self.q] {
            v.resize(n, 0.0);
        }
        [&mut self.r[..], &mut self.z[..], &mut self.p[..], &mut self.q[..]]
    }
}

/// Solve `R x = b` by CG from the start `x`, with the preconditioner `precondition`
/// (applies `M^-1` in place), in the vectors of `work`. Stops when `|b - R x| <= tol |b|`;
/// returns the iterations used, or `None` when `max_iter` iterations did not reach the
/// tolerance (then `x` is unspecified) or the preconditioned operator stopped being positive.
pub fn pcg(
    op: &BlockOperator,
    mut precondition: impl FnMut(&mut [f64]),
    b: &[f64],
    x: &mut [f64],
    tol: f64,
    max_iter: usize,
    work: &mut CgWorkspace,
) -> Option<usize> {
    let n = b.len();
    let bnorm = dot(b, b).sqrt();
    if bnorm == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return Some(0);
    }
    let [r, z, p, q] = work.vectors(n);
    op.apply(x, r);
    zip_mut(r, b, |r, b| *r = b - *r);
    if dot(r, r).sqrt() <= tol * bnorm {
        return Some(0);
    }
    zip_mut(z, r, |z, r| *z = *r);
    precondition(z);
    zip_mut(p, z, |p, z| *p = *z);
    let mut rz = dot(r, z);
    for it in 1..=max_iter {
        op.apply(p, q);
        let pq = dot(p, q);
        if !(pq > 0.0) {
            return None;
        }
        let alpha = rz / pq;
        zip_mut(x, p, |x, p| *x += alpha * p);
        zip_mut(r, q, |r, q| *r -= alpha * q);
        if dot(r, r).sqrt() <= tol * bnorm {
            return Some(it);
        }
        zip_mut(z, r, |z, r| *z = *r);
        precondition(z);
        let rz_new = dot(r, z);
        let beta = rz_new / rz;
        rz = rz_new;
        zip_mut(p, z, |p, z| *p = z + beta * *p);
    }
    None
}
