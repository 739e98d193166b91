//! Sparse Cholesky solve of the resistance system `R x = b` (faer).
//!
//! The fill-reducing ordering ([`super::ordering`]: METIS nested dissection or AMD) is
//! computed on the *particle* graph and expanded to the `d` unknowns of each particle:
//! ordering the `N`-node graph is cheaper than ordering the scalar matrix and keeps each
//! particle's unknowns together, which suits the supernodal factorisation. The
//! ordering and symbolic analysis are redone only when the pattern is rebuilt.

use super::ordering::{self, FillOrdering};
use super::pattern::BlockPattern;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};
use thiserror::Error;

/// A failed factorisation or analysis.
#[derive(Debug, Error)]
pub enum SolveError {
    /// The matrix is not numerically positive definite (a non-positive pivot).
    #[error("the resistance matrix is not positive definite (Cholesky pivot failed): {0}")]
    NotPositiveDefinite(String),
    /// Symbolic analysis failed (out of memory or index overflow).
    #[error("symbolic analysis of the resistance matrix failed: {0}")]
    Analysis(String),
}

/// Cholesky factorisation of the resistance matrix for one sparsity pattern.
///
/// The storage of each precision's factor (values and scratch) is allocated by its first
/// factorisation, so a solver used only as a single-precision preconditioner (the default)
/// never holds a double-precision factor, and the reverse.
pub struct CholeskySolver {
    symbolic: SymbolicCholesky<u32>,
    dim: usize,
    par: Par,
    /// Double-precision factor, allocated on first use.
    double: Option<Factor<f64>>,
    /// Single-precision factor (a preconditioner only), allocated on first use. Asked for
    /// [`Precision::Bf16`], a supernodal factor its `l_values` live only during
    /// the factorisation, and `packed` keeps them.
    single: Option<Factor<f32>>,
    /// The single-precision factor's values rounded to bfloat16 (empty unless
    /// [`Precision::Bf16`]).
    packed: Vec<half::bf16>,
    /// Which factor the last successful factorisation produced.
    current: Precision,
}

/// The stored values of the single-precision supernodal factor, in either storage.
enum StoredValues<'a> {
    F32(&'a [f32]),
    Bf16(&'a [half::bf16]),
}

/// The parts of the single-precision supernodal factor that its split solves use
/// ([`CholeskySolver::split_factor`]): the symbolic factor, the permutation (new to old,
/// old to new), the values, and the right-hand side and scratch of the solves.
struct SplitFactor<'a> {
    symbolic: &'a SymbolicSupernodalCholesky<u32>,
    fwd: &'a [u32],
    inv: &'a [u32],
    values: StoredValues<'a>,
    rhs: &'a mut [f32],
    scratch: &'a mut Vec<f32>,
}

/// Precision of a Cholesky factor: the one asked of a factorisation
/// ([`CholeskySolver::factorize_in`]) and the one of the stored factor
/// ([`CholeskySolver::precision`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// Double precision: a direct solver.
    F64,
    /// Single precision: half the memory traffic and twice the SIMD width; accurate only
    /// to about `kappa * 6e-8`, so it is used as a CG preconditioner.
    F32,
    /// Factorised in single precision, stored in bfloat16 (8 significant bits, f32's
    /// exponent range; rounded to nearest even after the factorisation): a quarter of the
    /// f64 factor's memory traffic in the triangular solves, which at large N are limited by
    /// memory bandwidth. A preconditioner only. Only a supernodal factor is packed; a
    /// simplicial one (small systems, solved by faer) stays f32. Measured in BENCHMARKS.md
    /// ("Memory traffic at large N"): the same CG iterations as f32 factors, because the
    /// preconditioner's error is dominated by the couplings it leaves out (cut pairs, a
    /// factor of an earlier configuration), not by its rounding.
    Bf16,
}

/// The values of `L` in one precision, the scratch of its solves, and (single precision
/// only: the f64 solve works in the caller's vector) a right-hand side in that precision.
struct Factor<T> {
    l_values: Vec<T>,
    mem: MemBuffer,
    rhs: Vec<T>,
    /// Scratch of the supernodal solve (`super::trisolve`), one supernode's row pattern.
    scratch: Vec<T>,
}

impl<T: faer::traits::ComplexField + Copy + Default> Factor<T> {
    /// Storage for a factor of `symbolic`, with a right-hand side of `rhs_len` entries.
    fn new(symbolic: &SymbolicCholesky<u32>, par: Par, rhs_len: usize) -> Self {
        Factor {
            l_values: vec![T::default(); symbolic.len_val()],
            mem: MemBuffer::new(symbolic.solve_in_place_scratch::<T>(1, par)),
            rhs: vec![T::default(); rhs_len],
            scratch: Vec::new(),
        }
    }

    /// Numeric factorisation of `a` into `l_values`. The factorisation's scratch (of the
    /// order of the largest frontal matrix: for a subdomain of 500 particles 0.65 MB, 40 %
    /// of its single-precision factor) lives only during the call, so the many
    /// subdomain factors do not each keep one.
    fn factorize(
        &mut self,
        symbolic: &SymbolicCholesky<u32>,
        a: SparseColMatRef<'_, u32, T>,
        par: Par,
    ) -> Result<(), faer::linalg::cholesky::llt::factor::LltError> {
        // released after packing a bfloat16 copy (CholeskySolver::factorize_single)
        self.l_values.resize(symbolic.len_val(), T::default());
        let mut scratch = MemBuffer::new(symbolic.factorize_numeric_llt_scratch::<T>(par, Default::default()));
        symbolic
            .factorize_numeric_llt::<T>(
                &mut self.l_values,
                a,
                Side::Upper,
                Default::default(),
                par,
                MemStack::new(&mut scratch),
                Default::default(),
            )
            .map(|_| ())
    }
}

impl CholeskySolver {
    /// Ordering and symbolic analysis of `pattern`.
    pub fn analyse(pattern: &BlockPattern, fill_ordering: FillOrdering) -> Result<Self, SolveError> {
        let n = pattern.n_particles;
        let d = pattern.d;
        let (gcp, gri) = pattern.particle_graph();
        let (fwd, _) = ordering::order(fill_ordering, n, &gcp, &gri).map_err(SolveError::Analysis)?;
        let dim = n * d;
        let mut big_fwd = vec![0u32; dim];
        let mut big_inv = vec![0u32; dim];
        for new in 0..n {
            let old = fwd[new] as usize;
            for r in 0..d {
                big_fwd[new * d + r] = (old * d + r) as u32;
                big_inv[old * d + r] = (new * d + r) as u32;
            }
        }
        let a = SymbolicSparseColMatRef::new_checked(dim, dim, &pattern.col_ptr, None, &pattern.row_idx);
        let perm = faer::perm::PermRef::new_checked(&big_fwd, &big_inv, dim);
        let symbolic = factorize_symbolic_cholesky(a, Side::Upper, SymmetricOrdering::Custom(perm), CholeskySymbolicParams::default())
            .map_err(|e| SolveError::Analysis(format!("{e:?}")))?;
        Ok(CholeskySolver { symbolic, dim, par: Par::Seq, double: None, single: None, packed: Vec::new(), current: Precision::F64 })
    }

    /// Number of stored values of the factor `L` (a measure of fill).
    pub fn factor_nnz(&self) -> usize {
        self.symbolic.len_val()
    }

    /// Precision of the current factor.
    pub fn precision(&self) -> Precision {
        self.current
    }

    /// Numeric factorisation of the matrix with `pattern` and `values` (upper triangle) in
    /// `precision`: [`CholeskySolver::factorize`] for f64, else in single precision (for use
    /// as a CG preconditioner).
    pub fn factorize_in(&mut self, pattern: &BlockPattern, values: &[f64], precision: Precision) -> Result<(), SolveError> {
        match precision {
            Precision::F64 => self.factorize(pattern, values),
            Precision::F32 | Precision::Bf16 => self.factorize_single(pattern, values, precision == Precision::Bf16),
        }
    }

    /// Numeric factorisation in single precision (for use as a CG preconditioner), its
    /// values packed to bfloat16 when `bf16` is set ([`Precision::Bf16`]); the
    /// single-precision copy of the matrix lives only during the call.
    fn factorize_single(&mut self, pattern: &BlockPattern, values: &[f64], bf16: bool) -> Result<(), SolveError> {
        let dim = self.dim;
        let (symbolic, par) = (&self.symbolic, self.par);
        let single = self.single.get_or_insert_with(|| Factor::new(symbolic, par, dim));
        let a_values: Vec<f32> = values.iter().map(|v| *v as f32).collect();
        let sym = SymbolicSparseColMatRef::new_checked(dim, dim, &pattern.col_ptr, None, &pattern.row_idx);
        let a = SparseColMatRef::new(sym, &a_values);
        self.packed = Vec::new();
        single.factorize(&self.symbolic, a, par).map_err(|e| SolveError::NotPositiveDefinite(format!("single precision: {e:?}")))?;
        self.current = Precision::F32;
        if bf16 && matches!(self.symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_)) {
            self.packed = single.l_values.iter().map(|&v| half::bf16::from_f32(v)).collect();
            single.l_values = Vec::new();
            self.current = Precision::Bf16;
        }
        Ok(())
    }

    /// Numeric factorisation of the matrix with `pattern` and `values` (upper triangle).
    pub fn factorize(&mut self, pattern: &BlockPattern, values: &[f64]) -> Result<(), SolveError> {
        let dim = self.dim;
        let (symbolic, par) = (&self.symbolic, self.par);
        let double = self.double.get_or_insert_with(|| Factor::new(symbolic, par, 0));
        let sym = SymbolicSparseColMatRef::new_checked(dim, dim, &pattern.col_ptr, None, &pattern.row_idx);
        let a = SparseColMatRef::new(sym, values);
        double.factorize(&self.symbolic, a, par).map_err(|e| SolveError::NotPositiveDefinite(format!("{e:?}")))?;
        self.current = Precision::F64;
        Ok(())
    }

    /// Apply the inverse of the current factor (of any precision) to `rhs` in place.
    pub fn apply_inverse(&mut self, rhs: &mut [f64]) {
        self.apply_inverse_with(rhs, |_| {});
    }

    /// Whether the current factor is the single-precision supernodal one, whose solves
    /// split at the middle ([`CholeskySolver::apply_inverse_with`],
    /// [`CholeskySolver::forward_sparse`]).
    pub fn splits(&self) -> bool {
        matches!(self.current, Precision::F32 | Precision::Bf16)
            && self.single.is_some()
            && matches!((self.symbolic.raw(), self.symbolic.perm()), (SymbolicCholeskyRaw::Supernodal(_), Some(_)))
    }

    /// The parts of the single-precision supernodal factor, when it is the current one
    /// ([`CholeskySolver::splits`]).
    fn split_factor(&mut self) -> Option<SplitFactor<'_>> {
        if !self.splits() {
            return None;
        }
        let (Some(Factor { l_values, rhs, scratch, .. }), SymbolicCholeskyRaw::Supernodal(symbolic), Some(perm)) =
            (self.single.as_mut(), self.symbolic.raw(), self.symbolic.perm())
        else {
            unreachable!("splits() checked the factor")
        };
        let values = if self.current == Precision::Bf16 { StoredValues::Bf16(&self.packed) } else { StoredValues::F32(l_values) };
        let (fwd, inv) = perm.arrays();
        Some(SplitFactor { symbolic, fwd, inv, values, rhs, scratch })
    }

    /// `rhs <- P^T L^-T g(L^-1 P rhs)` with the single-precision supernodal factor
    /// `P R P^T = L L^T` ([`CholeskySolver::splits`]), `middle` (g) acting on the
    /// permuted single-precision vector between the two passes (our single-pass solve,
    /// `super::trisolve`); with any other factor, its solve (and `middle` is not applied).
    pub fn apply_inverse_with(&mut self, rhs: &mut [f64], middle: impl FnOnce(&mut [f32])) {
        if let Some(f) = self.split_factor() {
            for (a, &old) in f.rhs.iter_mut().zip(f.fwd) {
                *a = rhs[old as usize] as f32;
            }
            match f.values {
                StoredValues::F32(l) => super::trisolve::solve_llt_in_place_with(f.symbolic, l, f.rhs, f.scratch, middle),
                StoredValues::Bf16(l) => super::trisolve::solve_llt_in_place_with(f.symbolic, l, f.rhs, f.scratch, middle),
            }
            for (a, &old) in f.rhs.iter().zip(f.fwd) {
                rhs[old as usize] = *a as f64;
            }
            return;
        }
        match (self.current, self.single.as_mut()) {
            (Precision::F32 | Precision::Bf16, Some(s)) => {
                for (a, v) in s.rhs.iter_mut().zip(rhs.iter()) {
                    *a = *v as f32;
                }
                let llt = LltRef::<u32, f32>::new(&self.symbolic, &s.l_values);
                let m = MatMut::from_column_major_slice_mut(&mut s.rhs, self.dim, 1);
                llt.solve_in_place_with_conj(Conj::No, m, self.par, MemStack::new(&mut s.mem));
                for (v, a) in rhs.iter_mut().zip(&s.rhs) {
                    *v = *a as f64;
                }
            }
            _ => self.solve_in_place(rhs),
        }
    }

    /// `L^-1 P b` for `b` nonzero only at `entries` (unknown, value; original ordering),
    /// with the single-precision supernodal factor ([`CholeskySolver::splits`]), by the
    /// forward pass over the supernodes `b` reaches ([`super::trisolve::reach`]): its
    /// nonzero entries, (permuted row, value), and the pass's work as a fraction of a
    /// whole solve ([`super::trisolve::forward_sparse`]). None without such a factor.
    pub fn forward_sparse(&mut self, entries: &[(usize, f64)]) -> Option<(Vec<(u32, f32)>, f64)> {
        let f = self.split_factor()?;
        f.rhs.iter_mut().for_each(|a| *a = 0.0);
        let mut columns = Vec::with_capacity(entries.len());
        for &(i, v) in entries {
            let c = f.inv[i] as usize;
            f.rhs[c] += v as f32;
            columns.push(c);
        }
        let reach = super::trisolve::reach(f.symbolic, &columns);
        let work = match f.values {
            StoredValues::F32(l) => super::trisolve::forward_sparse(f.symbolic, l, f.rhs, f.scratch, &reach),
            StoredValues::Bf16(l) => super::trisolve::forward_sparse(f.symbolic, l, f.rhs, f.scratch, &reach),
        };
        let (begin, end) = (f.symbolic.supernode_begin(), f.symbolic.supernode_end());
        let mut out = Vec::new();
        for k in reach {
            for r in begin[k] as usize..end[k] as usize {
                if f.rhs[r] != 0.0 {
                    out.push((r as u32, f.rhs[r]));
                }
            }
        }
        Some((out, work))
    }

    /// Solve `R x = b` in place with the last double-precision factorisation.
    ///
    /// Panics if no double-precision factorisation was made.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) {
        let double = self.double.as_mut().expect("solve_in_place needs a double-precision factorisation");
        let llt = LltRef::<u32, f64>::new(&self.symbolic, &double.l_values);
        let m = MatMut::from_column_major_slice_mut(rhs, self.dim, 1);
        llt.solve_in_place_with_conj(Conj::No, m, self.par, MemStack::new(&mut double.mem));
    }

    /// The double-precision values of `L` (panics without a double-precision factorisation).
    fn double_values(&self) -> &[f64] {
        &self.double.as_ref().expect("the double-precision factor was never computed").l_values
    }
}

impl CholeskySolver {
    /// `y = P^T L psi` with the last double-precision factor `P R P^T = L L^T`, so that
    /// `y y^T` has mean `R` when `psi` has independent standard normal entries
    /// (`(P^T L)(P^T L)^T = R`): the square root used for Brownian forces
    /// ([`crate::brownian`]). Works on either storage of faer's factor: simplicial (a
    /// compressed-column `L`) or supernodal (per supernode a dense column-major block whose
    /// first rows are the lower-triangular diagonal block and whose other rows are listed
    /// in the supernode's row pattern).
    ///
    /// Panics unless the current factor is the double-precision one.
    pub fn factor_times(&self, psi: &[f64]) -> Vec<f64> {
        assert_eq!(self.current, Precision::F64, "factor_times needs the double-precision factor");
        assert_eq!(psi.len(), self.dim);
        let mut y = vec![0.0; self.dim];
        let l_values = self.double_values();
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => {
                let (cp, ri) = (s.col_ptr(), s.row_idx());
                for c in 0..self.dim {
                    let pc = psi[c];
                    for k in cp[c] as usize..cp[c + 1] as usize {
                        y[ri[k] as usize] += l_values[k] * pc;
                    }
                }
            }
            SymbolicCholeskyRaw::Supernodal(s) => {
                let (begin, end) = (s.supernode_begin(), s.supernode_end());
                let (rp, vp, ri, len) = (s.col_ptr_for_row_idx(), s.col_ptr_for_val(), s.row_idx(), s.nnz_per_super());
                for k in 0..s.n_supernodes() {
                    let (c0, c1) = (begin[k] as usize, end[k] as usize);
                    let ncols = c1 - c0;
                    let pattern = &ri[rp[k] as usize..][..len[k] as usize];
                    let nrows = ncols + pattern.len();
                    let block = &l_values[vp[k] as usize..][..nrows * ncols];
                    for j in 0..ncols {
                        let pc = psi[c0 + j];
                        let col = &block[j * nrows..(j + 1) * nrows];
                        // the diagonal block is lower triangular: rows j.. of column j
                        for i in j..ncols {
                            y[c0 + i] += col[i] * pc;
                        }
                        for (i, &r) in pattern.iter().enumerate() {
                            y[r as usize] += col[ncols + i] * pc;
                        }
                    }
                }
            }
        }
        // undo the fill-reducing permutation: row `new` of L belongs to unknown fwd[new]
        let mut out = vec![0.0; self.dim];
        match self.symbolic.perm() {
            Some(perm) => {
                let (fwd, _) = perm.arrays();
                for (new, &old) in fwd.iter().enumerate() {
                    out[old as usize] = y[new];
                }
            }
            None => out = y,
        }
        out
    }
}

/// `y = A x` for a symmetric matrix stored as its upper triangle in `pattern` (the
/// entry-by-entry product; [`super::operator::BlockOperator::apply`] is the fast one, this is its check).
pub fn sym_upper_matvec(pattern: &BlockPattern, values: &[f64], x: &[f64], y: &mut [f64]) {
    y.iter_mut().for_each(|v| *v = 0.0);
    for c in 0..pattern.dim() {
        let xc = x[c];
        let mut acc = 0.0;
        for k in pattern.col_ptr[c] as usize..pattern.col_ptr[c + 1] as usize {
            let r = pattern.row_idx[k] as usize;
            let v = values[k];
            if r == c {
                acc += v * xc;
            } else {
                y[r] += v * xc;
                acc += v * x[r];
            }
        }
        y[c] += acc;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::linalg::cholesky::SymbolicCholeskyRaw;
    use rand::{Rng, SeedableRng};

    /// A random symmetric positive definite matrix on `pattern` (upper triangle):
    /// entries uniform in [-1, 1], diagonal raised above the row sums (Gershgorin).
    fn spd_values(pattern: &BlockPattern, seed: u64) -> Vec<f64> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let dim = pattern.dim();
        let mut values = vec![0.0; pattern.nnz()];
        let mut row_sum = vec![0.0; dim];
        let mut diag = vec![0usize; dim];
        for c in 0..dim {
            for k in pattern.col_ptr[c] as usize..pattern.col_ptr[c + 1] as usize {
                let r = pattern.row_idx[k] as usize;
                if r == c {
                    diag[c] = k;
                } else {
                    values[k] = rng.random::<f64>() * 2.0 - 1.0;
                    row_sum[r] += values[k].abs();
                    row_sum[c] += values[k].abs();
                }
            }
        }
        for c in 0..dim {
            values[diag[c]] = row_sum[c] + 0.5 + rng.random::<f64>();
        }
        values
    }

    /// A `side^3` lattice of particles coupled to their nearest and diagonal neighbours: a
    /// 3D graph whose factor has both small supernodes with row patterns and large dense
    /// ones. The particle count and the pairs.
    fn lattice(side: u32) -> (usize, Vec<(u32, u32)>) {
        let id = |x: u32, y: u32, z: u32| x + side * (y + side * z);
        let mut pairs = Vec::new();
        for z in 0..side {
            for y in 0..side {
                for x in 0..side {
                    for (dx, dy, dz) in [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0), (1, 0, 1), (0, 1, 1)] {
                        if x + dx < side && y + dy < side && z + dz < side {
                            pairs.push((id(x, y, z), id(x + dx, y + dy, z + dz)));
                        }
                    }
                }
            }
        }
        ((side * side * side) as usize, pairs)
    }

    /// The 6 x 6 x 6 [`lattice`] with 6 unknowns per particle: its pattern, SPD values of
    /// seed `seed` ([`spd_values`]) and their analysed solver (METIS ordering).
    fn lattice_system(seed: u64) -> (BlockPattern, Vec<f64>, CholeskySolver) {
        let (n, pairs) = lattice(6);
        let pattern = BlockPattern::new(n, 6, &pairs);
        let values = spd_values(&pattern, seed);
        let solver = CholeskySolver::analyse(&pattern, FillOrdering::Metis).unwrap();
        (pattern, values, solver)
    }

    /// Reference: a Cholesky factor of the permuted matrix gives `R = (P^T L)(P^T L)^T`
    /// exactly. The columns of `P^T L` are [`CholeskySolver::factor_times`] of the unit
    /// vectors; their outer product must reproduce the assembled matrix to round-off.
    /// Checked on a sparse chain (faer picks its simplicial factor) and on a complete
    /// graph (supernodal factor), so both storage layouts are covered.
    #[test]
    fn factor_times_is_a_square_root_of_the_matrix() {
        let chain: Vec<(u32, u32)> = (0..29).map(|i| (i, i + 1)).chain((0..20).map(|i| (i, i + 7))).collect();
        let complete: Vec<(u32, u32)> = (0..40u32).flat_map(|i| (i + 1..40).map(move |j| (i, j))).collect();
        let mut kinds = Vec::new();
        for (n, d, pairs) in [(30usize, 3usize, chain), (40, 6, complete)] {
            let pattern = BlockPattern::new(n, d, &pairs);
            let values = spd_values(&pattern, n as u64);
            let mut solver = CholeskySolver::analyse(&pattern, FillOrdering::Metis).unwrap();
            kinds.push(matches!(solver.symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_)));
            solver.factorize(&pattern, &values).unwrap();
            let dim = pattern.dim();
            let mut b = nalgebra::DMatrix::<f64>::zeros(dim, dim);
            for k in 0..dim {
                let mut e = vec![0.0; dim];
                e[k] = 1.0;
                let col = solver.factor_times(&e);
                for r in 0..dim {
                    b[(r, k)] = col[r];
                }
            }
            let bbt = &b * b.transpose();
            let mut r = nalgebra::DMatrix::<f64>::zeros(dim, dim);
            for c in 0..dim {
                for k in pattern.col_ptr[c] as usize..pattern.col_ptr[c + 1] as usize {
                    let row = pattern.row_idx[k] as usize;
                    r[(row, c)] = values[k];
                    r[(c, row)] = values[k];
                }
            }
            let err = (&bbt - &r).amax() / r.amax();
            assert!(err < 1e-13, "n = {n}, d = {d}: |(P^T L)(P^T L)^T - R| / |R| = {err:.3e}");
        }
        assert_eq!(kinds, [false, true], "one simplicial and one supernodal factor (supernodal flags {kinds:?})");
    }

    /// The split solve of the dashpot update (`super::dashpot_update`), on the 3D lattice
    /// of the next test: a sparse forward pass (`forward_sparse`, only the supernodes the
    /// right-hand side reaches in the elimination tree) gives, to the bit, the forward pass
    /// over every supernode, for right-hand sides with the 12 nonzeros of a pair; and the
    /// split solve with nothing between its passes is `apply_inverse`, to the bit.
    #[test]
    fn sparse_forward_pass_is_the_whole_forward_pass() {
        let (pattern, values, mut solver) = lattice_system(5);
        let dim = pattern.dim();
        for precision in [Precision::F32, Precision::Bf16] {
            solver.factorize_in(&pattern, &values, precision).unwrap();
            assert!(solver.splits());
            let mut fewer = 0;
            for (p, q) in [(0usize, 1usize), (37, 43), (100, 101), (5, 200), (215, 214)] {
                let entries: Vec<(usize, f64)> = (0..12).map(|k| ((if k < 6 { p } else { q }) * 6 + k % 6, 0.3 + k as f64 * 0.1)).collect();
                let (sparse, work) = solver.forward_sparse(&entries).unwrap();
                let mut b = vec![0.0; dim];
                entries.iter().for_each(|&(i, v)| b[i] += v);
                let mut whole = Vec::new();
                solver.apply_inverse_with(&mut b, |y| whole = y.to_vec());
                let mut scattered = vec![0.0f32; dim];
                sparse.iter().for_each(|&(r, v)| scattered[r as usize] = v);
                assert_eq!(scattered, whole, "pair ({p}, {q}), {precision:?}");
                assert!(work > 0.0 && work <= 0.5, "a forward pass is at most half a solve: {work}");
                fewer += usize::from(work < 0.5);
            }
            assert!(fewer > 0, "some pass should skip supernodes");
            let b: Vec<f64> = (0..dim).map(|i| ((i * 7919) % 101) as f64 / 50.0 - 1.0).collect();
            let (mut split, mut plain) = (b.clone(), b);
            solver.apply_inverse_with(&mut split, |_| {});
            solver.apply_inverse(&mut plain);
            assert_eq!(split, plain);
        }
    }

    /// The single-pass supernodal solve (`super::trisolve`) that `apply_inverse` uses with
    /// the single-precision factor agrees with faer's own solve with the same factor (to
    /// f32 round-off) and with the double-precision solve (to single precision), on a
    /// 6 x 6 x 6 lattice of particles coupled to their nearest and diagonal neighbours: a
    /// 3D graph whose factor has both small supernodes with row patterns and large dense ones.
    /// With bfloat16 storage the solve is faer's f32 solve with the factor's values rounded
    /// to bfloat16 (the same arithmetic, to f32 round-off), and it differs from the f32
    /// solve by the rounding: more than f32's round-off, at most the `kappa * 2^-8` of an
    /// 8-bit significand.
    #[test]
    fn supernodal_single_precision_solve_matches_faer() {
        let (pattern, values, mut solver) = lattice_system(3);
        assert!(matches!(solver.symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_)));
        let dim = pattern.dim();
        let b: Vec<f64> = (0..dim).map(|i| ((i * 7919) % 101) as f64 / 50.0 - 1.0).collect();
        solver.factorize(&pattern, &values).unwrap();
        let mut exact = b.clone();
        solver.solve_in_place(&mut exact);
        let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let max_diff = |a: &[f64], b: &[f64]| a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale;
        // faer's f32 solve of b with the factor values `l`
        let faer_solve = |solver: &mut CholeskySolver, l: &[f32]| -> Vec<f64> {
            let single = solver.single.as_mut().unwrap();
            let mut x: Vec<f32> = b.iter().map(|&v| v as f32).collect();
            let llt = LltRef::<u32, f32>::new(&solver.symbolic, l);
            llt.solve_in_place_with_conj(
                Conj::No,
                MatMut::from_column_major_slice_mut(&mut x, dim, 1),
                solver.par,
                MemStack::new(&mut single.mem),
            );
            x.iter().map(|&v| v as f64).collect()
        };
        solver.factorize_in(&pattern, &values, Precision::F32).unwrap();
        assert_eq!(solver.precision(), Precision::F32);
        let mut ours = b.clone();
        solver.apply_inverse(&mut ours);
        let l32 = solver.single.as_ref().unwrap().l_values.clone();
        let theirs = faer_solve(&mut solver, &l32);
        assert!(max_diff(&ours, &theirs) < 1e-5, "against faer's f32 solve: {:.2e}", max_diff(&ours, &theirs));
        assert!(max_diff(&ours, &exact) < 1e-4, "against the f64 solve: {:.2e}", max_diff(&ours, &exact));
        solver.factorize_in(&pattern, &values, Precision::Bf16).unwrap();
        assert_eq!(solver.precision(), Precision::Bf16);
        assert!(solver.single.as_ref().unwrap().l_values.is_empty(), "the f32 values are released");
        let mut packed = b.clone();
        solver.apply_inverse(&mut packed);
        let rounded: Vec<f32> = l32.iter().map(|&v| half::bf16::from_f32(v).to_f32()).collect();
        let theirs = faer_solve(&mut solver, &rounded);
        assert!(
            max_diff(&packed, &theirs) < 1e-5,
            "bfloat16 against faer's f32 solve of the rounded factor: {:.2e}",
            max_diff(&packed, &theirs)
        );
        let vs_f32 = max_diff(&packed, &ours);
        assert!(vs_f32 > 1e-5 && vs_f32 < 0.05, "bfloat16 against the f32 factor: {vs_f32:.2e}");
    }

    /// A solver used only as a single-precision preconditioner holds no double-precision
    /// factor (its storage is the largest array of the solver), and the single-precision
    /// factor solves the system to single precision (against the f64 factor's solve).
    #[test]
    fn each_precision_is_allocated_only_when_used() {
        let pairs: Vec<(u32, u32)> = (0..29).map(|i| (i, i + 1)).chain((0..20).map(|i| (i, i + 7))).collect();
        let pattern = BlockPattern::new(30, 6, &pairs);
        let values = spd_values(&pattern, 7);
        let mut solver = CholeskySolver::analyse(&pattern, FillOrdering::Metis).unwrap();
        assert!(solver.double.is_none() && solver.single.is_none());
        solver.factorize_in(&pattern, &values, Precision::F32).unwrap();
        assert!(solver.double.is_none() && solver.single.is_some());
        assert_eq!(solver.precision(), Precision::F32);
        let b: Vec<f64> = (0..pattern.dim()).map(|i| (i as f64 * 0.37).sin()).collect();
        let mut x32 = b.clone();
        solver.apply_inverse(&mut x32);
        solver.factorize(&pattern, &values).unwrap();
        assert!(solver.double.is_some());
        assert_eq!(solver.precision(), Precision::F64);
        let mut x64 = b.clone();
        solver.solve_in_place(&mut x64);
        // the f64 solve is exact to round-off
        let mut y = vec![0.0; pattern.dim()];
        sym_upper_matvec(&pattern, &values, &x64, &mut y);
        let res = y.iter().zip(&b).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(res < 1e-12, "f64 residual {res:.2e}");
        let scale = x64.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let err = x64.iter().zip(&x32).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / scale;
        assert!(err > 0.0 && err < 1e-4, "f32 against f64 solve: {err:.2e}");
    }
}
