//! The resistance matrix as dense `d x d` blocks: one symmetric block per particle and
//! one coupling block per *interacting* pair.
//!
//! The sparse Cholesky needs the matrix in compressed sparse columns over the superset
//! pattern of [`super::BlockPattern`] (every listed pair, interacting or not). Conjugate
//! gradients only need products `R x`, and most solves reuse an earlier factor, so the
//! assembly writes these blocks and the compressed columns are filled from them only when
//! a factorisation is due ([`BlockOperator::scatter`]). The product then runs over dense
//! blocks with contiguous storage (no per-entry index lookups) and skips the listed pairs
//! that are out of range (zero blocks of the superset pattern), about half of them with
//! the default skin.
//!
//! Block layout: row-major `d x d`; the pair block of `(p, q)`, `p < q`, is the `(p, q)`
//! block of `R` (rows of `p`, columns of `q`); the `(q, p)` block is its transpose.

use super::pattern::BlockPattern;
use crate::Vec3;

/// `R` as diagonal blocks and the coupling blocks of the interacting pairs.
#[derive(Clone, Debug, Default)]
pub struct BlockOperator {
    /// Unknowns per particle (3 or 6).
    d: usize,
    /// Per particle, its `d x d` diagonal block (full, symmetric), row-major.
    diag: Vec<f64>,
    /// Per interacting pair, its `d x d` coupling block, row-major.
    off: Vec<f64>,
    /// Per interacting pair: `(p, q, k)`, `k` its index in the pattern's pair list.
    pairs: Vec<(u32, u32, u32)>,
}

impl BlockOperator {
    /// An operator for `n` particles with `d` unknowns each, all blocks zero.
    pub fn new(n: usize, d: usize) -> Self {
        assert!(d == 3 || d == 6, "3 or 6 unknowns per particle");
        BlockOperator { d, diag: vec![0.0; n * d * d], off: Vec::new(), pairs: Vec::new() }
    }

    /// Unknowns per particle.
    pub fn d(&self) -> usize {
        self.d
    }

    /// Dimension of `R`.
    pub fn dim(&self) -> usize {
        self.diag.len() / self.d
    }

    /// Number of interacting pairs (non-zero coupling blocks).
    pub fn pair_count(&self) -> usize {
        self.pairs.len()
    }

    /// Set every block to zero and forget the pairs (start of an assembly), with room for
    /// `pairs` coupling blocks: the storage is resized to `pairs` plus a sixteenth when it
    /// is too small or more than a quarter too large, instead of doubling as it grows
    /// (which can leave half of the largest array of the solver unused).
    pub fn clear(&mut self, pairs: usize) {
        self.diag.iter_mut().for_each(|v| *v = 0.0);
        self.off.clear();
        self.pairs.clear();
        let cap = self.pairs.capacity();
        if cap < pairs || cap > pairs + pairs / 4 {
            let room = pairs + pairs / 16;
            self.off = Vec::with_capacity(room * self.d * self.d);
            self.pairs = Vec::with_capacity(room);
        }
    }

    /// Add `value` to diagonal entry `(c, c)` of particle `i`'s block.
    pub fn add_diagonal(&mut self, i: usize, c: usize, value: f64) {
        let d = self.d;
        self.diag[i * d * d + c * d + c] += value;
    }

    /// Add the blocks of pair `k = (p, q)` of the pattern, `p < q`: `bpp` and `bqq` to the
    /// diagonal blocks, `bpq` as the pair's coupling block (only the leading `d x d` of
    /// each 6 x 6 array is read; `bpp` and `bqq` must be symmetric).
    pub fn add_pair(&mut self, k: usize, p: usize, q: usize, bpp: &[[f64; 6]; 6], bqq: &[[f64; 6]; 6], bpq: &[[f64; 6]; 6]) {
        match self.d {
            3 => self.pair_mut::<3, 9>(k, p, q).add_full(bpp, bqq, bpq),
            _ => self.pair_mut::<6, 36>(k, p, q).add_full(bpp, bqq, bpq),
        }
    }

    /// Start the blocks of pair `k = (p, q)` of the pattern, `p < q`: a zero coupling block
    /// is appended, and the returned view adds into it and into the diagonal blocks of `p`
    /// and `q` in place (no temporaries; the assembly's contributions are summed there).
    /// `D` must be the operator's unknowns per particle and `DD = D * D`.
    pub fn pair_mut<const D: usize, const DD: usize>(&mut self, k: usize, p: usize, q: usize) -> PairBlocksMut<'_, D, DD> {
        assert!(p < q, "pair blocks need p < q");
        assert!(D == self.d && DD == D * D, "block size {D} of an operator with {} unknowns per particle", self.d);
        let start = self.off.len();
        self.off.resize(start + DD, 0.0);
        self.pairs.push((p as u32, q as u32, k as u32));
        let (head, tail) = self.diag.split_at_mut(q * DD);
        PairBlocksMut { pp: as_block(&mut head[p * DD..(p + 1) * DD]), qq: as_block(&mut tail[..DD]), pq: as_block(&mut self.off[start..]) }
    }

    /// `y = R x`.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        match self.d {
            3 => self.apply_d::<3, 9>(x, y),
            _ => self.apply_d::<6, 36>(x, y),
        }
    }

    fn apply_d<const D: usize, const DD: usize>(&self, x: &[f64], y: &mut [f64]) {
        assert_eq!(x.len(), self.dim());
        assert_eq!(y.len(), self.dim());
        for ((blk, xi), yi) in self.diag.chunks_exact(DD).zip(x.chunks_exact(D)).zip(y.chunks_exact_mut(D)) {
            for r in 0..D {
                let mut acc = 0.0;
                for c in 0..D {
                    acc += blk[r * D + c] * xi[c];
                }
                yi[r] = acc;
            }
        }
        for (blk, &(p, q, _)) in self.off.chunks_exact(DD).zip(&self.pairs) {
            let (p, q) = (p as usize * D, q as usize * D);
            let xp: [f64; D] = x[p..p + D].try_into().unwrap();
            let xq: [f64; D] = x[q..q + D].try_into().unwrap();
            let mut yp = [0.0; D];
            let mut yq = [0.0; D];
            for r in 0..D {
                for c in 0..D {
                    let b = blk[r * D + c];
                    yp[r] += b * xq[c];
                    yq[c] += b * xp[r];
                }
            }
            for r in 0..D {
                y[p + r] += yp[r];
                y[q + r] += yq[r];
            }
        }
    }

    /// Write `R` into `values`, the upper triangle over `pattern` (zero where a listed
    /// pair does not interact), for a factorisation.
    pub fn scatter(&self, pattern: &BlockPattern, values: &mut [f64]) {
        assert_eq!(pattern.d, self.d);
        assert_eq!(values.len(), pattern.nnz());
        values.iter_mut().for_each(|v| *v = 0.0);
        let diag = (0..self.dim() / self.d).map(|i| (i, self.diag_block(i)));
        let pairs = self.pair_blocks().map(|(_, q, k, blk)| (q, k, blk));
        write_blocks(pattern, values, diag, pairs);
    }

    /// The diagonal block of particle `i` (row-major `d x d`).
    pub fn diag_block(&self, i: usize) -> &[f64] {
        let dd = self.d * self.d;
        &self.diag[i * dd..(i + 1) * dd]
    }

    /// The interacting pairs: `(p, q, k, block)`, `k` the pair's index in the pattern.
    pub fn pair_blocks(&self) -> impl Iterator<Item = (usize, usize, usize, &[f64])> {
        self.off.chunks_exact(self.d * self.d).zip(&self.pairs).map(|(blk, &(p, q, k))| (p as usize, q as usize, k as usize, blk))
    }

    /// `R` as a dense symmetric matrix (tests and diagnostics; O(dim^2) memory).
    pub fn dense(&self) -> nalgebra::DMatrix<f64> {
        let d = self.d;
        let mut m = nalgebra::DMatrix::zeros(self.dim(), self.dim());
        for (i, blk) in self.diag.chunks_exact(d * d).enumerate() {
            for r in 0..d {
                for c in 0..d {
                    m[(i * d + r, i * d + c)] += blk[r * d + c];
                }
            }
        }
        for (blk, &(p, q, _)) in self.off.chunks_exact(d * d).zip(&self.pairs) {
            let (p, q) = (p as usize, q as usize);
            for r in 0..d {
                for c in 0..d {
                    m[(p * d + r, q * d + c)] += blk[r * d + c];
                    m[(q * d + c, p * d + r)] += blk[r * d + c];
                }
            }
        }
        m
    }
}

/// A slice of exactly `DD` values as a block.
fn as_block<const DD: usize>(s: &mut [f64]) -> &mut [f64; DD] {
    s.try_into().expect("a d x d block")
}

/// The three blocks of one pair being assembled ([`BlockOperator::pair_mut`]): the
/// diagonal blocks of `p` and `q` and their coupling block `(p, q)`, each row-major `D x D`.
pub struct PairBlocksMut<'a, const D: usize, const DD: usize> {
    pp: &'a mut [f64; DD],
    qq: &'a mut [f64; DD],
    pq: &'a mut [f64; DD],
}

/// Which block of a pair: the diagonal block of `p` or `q`, or the coupling block `(p, q)`.
#[derive(Clone, Copy, Debug)]
pub enum PairBlock {
    Pp,
    Qq,
    Pq,
}

impl<const D: usize, const DD: usize> PairBlocksMut<'_, D, DD> {
    #[inline(always)]
    fn block(&mut self, block: PairBlock) -> &mut [f64; DD] {
        match block {
            PairBlock::Pp => self.pp,
            PairBlock::Qq => self.qq,
            PairBlock::Pq => self.pq,
        }
    }

    /// Add the leading `D x D` of each 6 x 6 array (`bpp`, `bqq`, `bpq`) to the blocks.
    fn add_full(mut self, bpp: &[[f64; 6]; 6], bqq: &[[f64; 6]; 6], bpq: &[[f64; 6]; 6]) {
        for (which, m) in [(PairBlock::Pp, bpp), (PairBlock::Qq, bqq), (PairBlock::Pq, bpq)] {
            let blk = self.block(which);
            for r in 0..D {
                for c in 0..D {
                    blk[r * D + c] += m[r][c];
                }
            }
        }
    }

    /// Add `x n n + y (I - n n)` at rows `r0..r0 + 3`, columns `c0..c0 + 3` of `block`
    /// (`r0`, `c0` in {0, 3}: translation or rotation; a rotation part is skipped when the
    /// operator has 3 unknowns per particle): the form of translational and rotational
    /// resistances of a pair, and of dashpots along and across `n`.
    #[inline(always)]
    pub fn add_xy(&mut self, block: PairBlock, r0: usize, c0: usize, x: f64, y: f64, n: &Vec3) {
        if r0 >= D || c0 >= D {
            return;
        }
        let blk = self.block(block);
        let n = [n.x, n.y, n.z];
        let xy = x - y;
        for r in 0..3 {
            for c in 0..3 {
                // n_r n_c first: the block stays exactly symmetric
                blk[(r0 + r) * D + c0 + c] += xy * (n[r] * n[c]);
            }
            blk[(r0 + r) * D + c0 + r] += y;
        }
    }

    /// Add `y` times the matrix of `u -> u x n` (that is `-y [n]x`, the form of a
    /// torque-translation coupling; [`crate::lubrication::tensors::b_tensor`]) at rows
    /// `r0..r0 + 3`, columns `c0..c0 + 3` of `block` (skipped like
    /// [`PairBlocksMut::add_xy`]), or its transpose when `transposed`.
    #[inline(always)]
    pub fn add_cross(&mut self, block: PairBlock, r0: usize, c0: usize, y: f64, n: &Vec3, transposed: bool) {
        if r0 >= D || c0 >= D {
            return;
        }
        let blk = self.block(block);
        // -y [n]x; the transpose flips the sign
        let y = if transposed { -y } else { y };
        let (a, b, c) = (y * n.x, y * n.y, y * n.z);
        let at = |r: usize, col: usize| (r0 + r) * D + c0 + col;
        blk[at(0, 1)] += c;
        blk[at(0, 2)] -= b;
        blk[at(1, 0)] -= c;
        blk[at(1, 2)] += a;
        blk[at(2, 0)] += b;
        blk[at(2, 1)] -= a;
    }
}

/// Add blocks into the compressed columns `values` of `pattern` (upper triangle):
/// `diag` yields `(j, block)` for the diagonal block of particle `j` of the pattern,
/// `pairs` yields `(q, k, block)` for the `(p, q)` block of the pattern's pair `k`.
pub fn write_blocks<'a>(
    pattern: &BlockPattern,
    values: &mut [f64],
    diag: impl Iterator<Item = (usize, &'a [f64])>,
    pairs: impl Iterator<Item = (usize, usize, &'a [f64])>,
) {
    let d = pattern.d;
    for (j, blk) in diag {
        for c in 0..d {
            for r in 0..=c {
                values[pattern.diag_entry(j, r, c)] += blk[r * d + c];
            }
        }
    }
    for (q, k, blk) in pairs {
        let base = pattern.pair_base(k);
        for c in 0..d {
            let col = base + pattern.col_offset(q, c);
            for r in 0..d {
                values[col + r] += blk[r * d + c];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assembly::solver::sym_upper_matvec;

    /// A random symmetric block matrix: the block product, the scattered compressed
    /// columns (through the independent scalar product `sym_upper_matvec`) and the dense
    /// matrix agree to round-off.
    #[test]
    fn product_scatter_and_dense_agree() {
        let pairs = vec![(0u32, 3u32), (1, 3), (0, 1), (2, 4), (1, 4)];
        let mut seed = 12345u64;
        let mut rnd = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for d in [3usize, 6] {
            let pattern = BlockPattern::new(5, d, &pairs);
            let mut op = BlockOperator::new(5, d);
            for i in 0..5 {
                for c in 0..d {
                    op.add_diagonal(i, c, 3.0 + i as f64);
                }
            }
            // pair 3 = (2, 4) left out: a listed pair that does not interact
            for (k, &(p, q)) in pairs.iter().enumerate().filter(|(k, _)| *k != 3) {
                let mut bpp = [[0.0; 6]; 6];
                let mut bqq = [[0.0; 6]; 6];
                let mut bpq = [[0.0; 6]; 6];
                for r in 0..6 {
                    for c in 0..=r {
                        bpp[r][c] = rnd();
                        bpp[c][r] = bpp[r][c];
                        bqq[r][c] = rnd();
                        bqq[c][r] = bqq[r][c];
                    }
                    for c in 0..6 {
                        bpq[r][c] = rnd();
                    }
                }
                op.add_pair(k, p as usize, q as usize, &bpp, &bqq, &bpq);
            }
            let x: Vec<f64> = (0..5 * d).map(|_| rnd()).collect();
            let mut y_block = vec![0.0; 5 * d];
            op.apply(&x, &mut y_block);
            let mut values = vec![1.0; pattern.nnz()];
            op.scatter(&pattern, &mut values);
            let mut y_csc = vec![0.0; 5 * d];
            sym_upper_matvec(&pattern, &values, &x, &mut y_csc);
            let dense = op.dense();
            let y_dense = &dense * nalgebra::DVector::from_column_slice(&x);
            assert!((&dense - dense.transpose()).abs().max() == 0.0);
            for i in 0..5 * d {
                assert!((y_block[i] - y_csc[i]).abs() < 1e-13, "d {d} row {i}: {} vs {}", y_block[i], y_csc[i]);
                assert!((y_block[i] - y_dense[i]).abs() < 1e-13);
            }
            // the non-interacting pair's block is zero in the compressed columns
            let base = pattern.pair_base(3);
            assert_eq!(values[base], 0.0);
        }
    }
}
