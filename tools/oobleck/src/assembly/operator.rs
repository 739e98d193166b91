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
        let d = self.d;
        let blk = self.pair_mut(k, p, q);
        for r in 0..d {
            for c in 0..d {
                blk.pp[r * d + c] += bpp[r][c];
                blk.qq[r * d + c] += bqq[r][c];
                blk.pq[r * d + c] += bpq[r][c];
            }
        }
    }

    /// Start the blocks of pair `k = (p, q)` of the pattern, `p < q`: a zero coupling block
    /// is appended, and the returned view adds into it and into the diagonal blocks of `p`
    /// and `q` in place (no temporaries; the assembly's contributions are summed there).
    pub fn pair_mut(&mut self, k: usize, p: usize, q: usize) -> PairBlocksMut<'_> {
        assert!(p < q, "pair blocks need p < q");
        let dd = self.d * self.d;
        let start = self.off.len();
        self.off.resize(start + dd, 0.0);
        self.pairs.push((p as u32, q as u32, k as u32));
        let (head, tail) = self.diag.split_at_mut(q * dd);
        PairBlocksMut { d: self.d, pp: &mut head[p * dd..(p + 1) * dd], qq: &mut tail[..dd], pq: &mut self.off[start..] }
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

/// The three blocks of one pair being assembled ([`BlockOperator::pair_mut`]): the
/// diagonal blocks of `p` and `q` and their coupling block `(p, q)`, each row-major `d x d`.
pub struct PairBlocksMut<'a> {
    d: usize,
    pp: &'a mut [f64],
    qq: &'a mut [f64],
    pq: &'a mut [f64],
}

/// Which block of a pair: the diagonal block of `p` or `q`, or the coupling block `(p, q)`.
#[derive(Clone, Copy, Debug)]
pub enum PairBlock {
    Pp,
    Qq,
    Pq,
}

impl PairBlocksMut<'_> {
    /// Add the 3 x 3 matrix `m` at rows `r0..r0 + 3`, columns `c0..c0 + 3` of `block`
    /// (`r0`, `c0` in {0, 3}: translation or rotation); a rotation part is skipped when the
    /// operator has 3 unknowns per particle.
    #[inline]
    pub fn add3(&mut self, block: PairBlock, r0: usize, c0: usize, m: &nalgebra::Matrix3<f64>) {
        let d = self.d;
        if r0 >= d || c0 >= d {
            return;
        }
        let blk: &mut [f64] = match block {
            PairBlock::Pp => self.pp,
            PairBlock::Qq => self.qq,
            PairBlock::Pq => self.pq,
        };
        for r in 0..3 {
            let row = &mut blk[(r0 + r) * d + c0..(r0 + r) * d + c0 + 3];
            for c in 0..3 {
                row[c] += m[(r, c)];
            }
        }
    }

    /// Add `m` to the diagonal block of `p` and of `q`, and `-m` to the coupling block
    /// (a resistance on the relative motion), at the same rows and columns.
    #[inline]
    pub fn add3_relative(&mut self, r0: usize, c0: usize, m: &nalgebra::Matrix3<f64>) {
        self.add3(PairBlock::Pp, r0, c0, m);
        self.add3(PairBlock::Qq, r0, c0, m);
        self.add3(PairBlock::Pq, r0, c0, &(-m));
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
