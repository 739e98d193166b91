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

/// Solve `R x = b` by CG from the start `x`, with the preconditioner `precondition`
/// (applies `M^-1` in place). Stops when `|b - R x| <= tol |b|`; returns the iterations
/// used, or `None` when `max_iter` iterations did not reach the tolerance (then `x` is
/// unspecified) or the preconditioned operator stopped being positive.
pub fn pcg(
    op: &BlockOperator,
    mut precondition: impl FnMut(&mut [f64]),
    b: &[f64],
    x: &mut [f64],
    tol: f64,
    max_iter: usize,
) -> Option<usize> {
    let n = b.len();
    let bnorm = dot(b, b).sqrt();
    if bnorm == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return Some(0);
    }
    let mut r = vec![0.0; n];
    op.apply(x, &mut r);
    zip_mut(&mut r, b, |r, b| *r = b - *r);
    if dot(&r, &r).sqrt() <= tol * bnorm {
        return Some(0);
    }
    let mut z = r.clone();
    precondition(&mut z);
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    let mut q = vec![0.0; n];
    for it in 1..=max_iter {
        op.apply(&p, &mut q);
        let pq = dot(&p, &q);
        if !(pq > 0.0) {
            return None;
        }
        let alpha = rz / pq;
        zip_mut(x, &p, |x, p| *x += alpha * p);
        zip_mut(&mut r, &q, |r, q| *r -= alpha * q);
        if dot(&r, &r).sqrt() <= tol * bnorm {
            return Some(it);
        }
        zip_mut(&mut z, &r, |z, r| *z = *r);
        precondition(&mut z);
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        zip_mut(&mut p, &z, |p, z| *p = z + beta * *p);
    }
    None
}
