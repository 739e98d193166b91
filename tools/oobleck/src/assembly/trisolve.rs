//! The two triangular solves `L L^T x = b` with a supernodal Cholesky factor, in single
//! precision arithmetic with the factor's values stored in f32 or bfloat16: the
//! preconditioner applied at every conjugate-gradient iteration.
//!
//! Each supernode of faer's supernodal factor (columns `c0..c1`) stores a dense
//! column-major block of `ncols + len` rows: the lower-triangular diagonal block, then the
//! rows listed in the supernode's row pattern (George & Liu, *Computer Solution of Large
//! Sparse Positive Definite Systems*, 1981, ch. 5; the layout `CholeskySolver::factor_times`
//! reads too). The resistance matrix's supernodes are small (a particle's 6 unknowns, a few
//! particles at the top of the elimination tree), so a general dense kernel per supernode
//! spends much of its time on dispatch. Here each supernode is one pass: the below-diagonal
//! rows are gathered once into a contiguous scratch, and every column is one contiguous
//! `axpy` (forward) or dot product (backward) over it, which the compiler vectorises (the
//! dot products keep 8 partial sums). Measured in BENCHMARKS.md ("Assembly and triangular solves").
//! The two passes can be split, with the dashpot update (`super::dashpot_update`) between
//! them, and a forward pass of a right-hand side with few nonzeros visits only the
//! supernodes those reach in the elimination tree ([`reach`]).

use faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky;

/// Lanes of the partial sums of [`dot`] (one AVX register of f32).
const LANES: usize = 8;

/// `x <- L^-T g(L^-1 x)` for the supernodal factor `l` (values in faer's layout) of
/// `symbolic`, in the factor's (permuted) ordering, with `middle` (g) applied between the
/// forward and the backward pass (the low-rank update of [`super::dashpot_update`] acts
/// there; the identity for `(L L^T)^-1 x`); `scratch` grows as needed.
pub fn solve_llt_in_place_with<V: FactorValue>(
    symbolic: &SymbolicSupernodalCholesky<u32>,
    l: &[V],
    x: &mut [f32],
    scratch: &mut Vec<f32>,
    middle: impl FnOnce(&mut [f32]),
) {
    forward(symbolic, l, x, scratch, 0..symbolic.n_supernodes());
    middle(x);
    backward(symbolic, l, x, scratch);
}

/// The block of supernode `k`: (first column, columns, rows, its row pattern, its values).
#[inline]
fn block<'a, V>(symbolic: &'a SymbolicSupernodalCholesky<u32>, l: &'a [V], k: usize) -> (usize, usize, usize, &'a [u32], &'a [V]) {
    let (begin, end) = (symbolic.supernode_begin(), symbolic.supernode_end());
    let (row_ptr, val_ptr, rows, len) =
        (symbolic.col_ptr_for_row_idx(), symbolic.col_ptr_for_val(), symbolic.row_idx(), symbolic.nnz_per_super());
    let (c0, ncols) = (begin[k] as usize, (end[k] - begin[k]) as usize);
    let pattern = &rows[row_ptr[k] as usize..][..len[k] as usize];
    let nrows = ncols + pattern.len();
    (c0, ncols, nrows, pattern, &l[val_ptr[k] as usize..][..nrows * ncols])
}

/// The forward pass `L y = b` over the supernodes `ks`, in ascending order: all of them,
/// or those a right-hand side with few nonzeros reaches ([`reach`]).
fn forward<V: FactorValue>(
    symbolic: &SymbolicSupernodalCholesky<u32>,
    l: &[V],
    x: &mut [f32],
    scratch: &mut Vec<f32>,
    ks: impl Iterator<Item = usize>,
) {
    for k in ks {
        let (c0, ncols, nrows, pattern, values) = block(symbolic, l, k);
        let xs = &mut x[c0..c0 + ncols];
        for j in 0..ncols {
            let col = &values[j * nrows..j * nrows + ncols];
            let xj = xs[j] / col[j].get();
            xs[j] = xj;
            for (x, &v) in xs[j + 1..].iter_mut().zip(&col[j + 1..]) {
                *x -= v.get() * xj;
            }
        }
        if scratch.len() < pattern.len() {
            scratch.resize(pattern.len(), 0.0);
        }
        let tmp = &mut scratch[..pattern.len()];
        tmp.fill(0.0);
        for j in 0..ncols {
            let xj = x[c0 + j];
            for (t, &v) in tmp.iter_mut().zip(&values[j * nrows + ncols..(j + 1) * nrows]) {
                *t += v.get() * xj;
            }
        }
        for (&r, &t) in pattern.iter().zip(tmp.iter()) {
            x[r as usize] -= t;
        }
    }
}

/// The backward pass `L^T x = y` over every supernode.
fn backward<V: FactorValue>(symbolic: &SymbolicSupernodalCholesky<u32>, l: &[V], x: &mut [f32], scratch: &mut Vec<f32>) {
    for k in (0..symbolic.n_supernodes()).rev() {
        let (c0, ncols, nrows, pattern, values) = block(symbolic, l, k);
        if scratch.len() < pattern.len() {
            scratch.resize(pattern.len(), 0.0);
        }
        let tmp = &mut scratch[..pattern.len()];
        for (t, &r) in tmp.iter_mut().zip(pattern) {
            *t = x[r as usize];
        }
        for j in 0..ncols {
            x[c0 + j] -= dot(&values[j * nrows + ncols..(j + 1) * nrows], tmp);
        }
        let xs = &mut x[c0..c0 + ncols];
        for j in (0..ncols).rev() {
            let col = &values[j * nrows..j * nrows + ncols];
            let v = xs[j] - dot(&col[j + 1..], &xs[j + 1..]);
            xs[j] = v / col[j].get();
        }
    }
}

/// The supernodes on the paths of the elimination tree from those holding the (permuted)
/// columns `columns` to the root, ascending: the ones whose rows of `L^-1 b` can be
/// nonzero when `b` is nonzero only at `columns` (Gilbert, SIAM J. Matrix Anal. Appl. 15,
/// 62 (1994), thm. 5.1: the nonzeros of `L^-1 b` are the reach of those of `b` in the
/// tree). The parent of a supernode is the one holding the first row of its pattern.
pub fn reach(symbolic: &SymbolicSupernodalCholesky<u32>, columns: &[usize]) -> Vec<usize> {
    let begin = symbolic.supernode_begin();
    let (row_ptr, rows, len) = (symbolic.col_ptr_for_row_idx(), symbolic.row_idx(), symbolic.nnz_per_super());
    let supernode_of = |c: usize| begin.partition_point(|&b| b as usize <= c) - 1;
    let mut seen = vec![false; symbolic.n_supernodes()];
    let mut out = Vec::new();
    for &c in columns {
        let mut k = supernode_of(c);
        while !seen[k] {
            seen[k] = true;
            out.push(k);
            if len[k] == 0 {
                break;
            }
            k = supernode_of(rows[row_ptr[k] as usize] as usize);
        }
    }
    out.sort_unstable();
    out
}

/// `x <- L^-1 x` for `x` nonzero only in the columns whose [`reach`] is `supernodes`:
/// the forward pass over those supernodes alone. Returns its work as a fraction of a
/// whole solve: the entries of `l` it read, against twice all of them.
pub fn forward_sparse<V: FactorValue>(
    symbolic: &SymbolicSupernodalCholesky<u32>,
    l: &[V],
    x: &mut [f32],
    scratch: &mut Vec<f32>,
    supernodes: &[usize],
) -> f64 {
    forward(symbolic, l, x, scratch, supernodes.iter().copied());
    let read: usize = supernodes.iter().map(|&k| block(symbolic, l, k).4.len()).sum();
    read as f64 / (2 * l.len()) as f64
}

/// `a . b` with `LANES` partial sums (so that it vectorises).
#[inline]
fn dot<V: FactorValue>(a: &[V], b: &[f32]) -> f32 {
    let (ca, ra) = a.as_chunks::<LANES>();
    let (cb, rb) = b.as_chunks::<LANES>();
    let mut acc = [0.0f32; LANES];
    for (x, y) in ca.iter().zip(cb) {
        for l in 0..LANES {
            acc[l] += x[l].get() * y[l];
        }
    }
    let mut s: f32 = acc.iter().sum();
    for (x, y) in ra.iter().zip(rb) {
        s += x.get() * y;
    }
    s
}

/// A stored value of the factor, read as f32 by the solves.
pub trait FactorValue: Copy {
    /// The value as f32 (exact: both storages are subsets of f32).
    fn get(self) -> f32;
}
impl FactorValue for f32 {
    #[inline(always)]
    fn get(self) -> f32 {
        self
    }
}
/// bfloat16 is the upper half of an f32's bits, so widening is a shift (which vectorises;
/// `half::bf16::to_f32` has a branch for NaN, which the shift maps to a NaN as well).
impl FactorValue for half::bf16 {
    #[inline(always)]
    fn get(self) -> f32 {
        f32::from_bits((self.to_bits() as u32) << 16)
    }
}
