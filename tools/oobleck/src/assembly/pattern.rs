//! Block sparsity pattern of the resistance matrix.
//!
//! The resistance matrix couples the `d` unknowns of each particle (`d = 3`:
//! translation; `d = 6`: translation and rotation) to those of its neighbours.
//! The pattern holds the upper triangle in compressed sparse columns, one dense
//! `d x d` block per particle pair of the neighbour list (pairs within the
//! interaction range plus a skin) and the upper triangle of each diagonal block.
//! It is built once per neighbour-list rebuild, so the fill-reducing ordering and
//! the symbolic factorisation are computed once per pattern and the numeric
//! factorisation is repeated at every solve (the superset pattern keeps pairs
//! that drift in and out of range in the pattern, with zero values when out).

/// Upper-triangular block CSC pattern with direct offsets for every block.
#[derive(Clone, Debug)]
pub struct BlockPattern {
    /// Unknowns per particle (3 or 6).
    pub d: usize,
    /// Number of particles.
    pub n_particles: usize,
    /// Column pointers, length `n_particles * d + 1`.
    pub col_ptr: Vec<u32>,
    /// Row indices, sorted within each column.
    pub row_idx: Vec<u32>,
    /// For pair `k = (i, j)`, `i < j`: offset of entry `(i*d, j*d + c)` is `pair_offset[k] + c * col_len(j)`... see [`BlockPattern::pair_entry`].
    pair_start: Vec<u32>,
    /// For particle j: offset of the first entry of column `j*d` that belongs to the diagonal block.
    diag_start: Vec<u32>,
    /// For particle j: number of off-diagonal blocks in its block column (rows above).
    upper_count: Vec<u32>,
}

impl BlockPattern {
    /// Build the pattern for `n` particles with `d` unknowns each, from pairs `(i, j)` with
    /// `i < j` (any order, no duplicates).
    pub fn new(n: usize, d: usize, pairs: &[(u32, u32)]) -> Self {
        // Group pairs by column block j, sorted by row block i.
        let mut by_col: Vec<Vec<(u32, u32)>> = vec![Vec::new(); n];
        for (k, &(i, j)) in pairs.iter().enumerate() {
            debug_assert!(i < j);
            by_col[j as usize].push((i, k as u32));
        }
        let mut col_ptr = Vec::with_capacity(n * d + 1);
        // exact size: growing by doubling would leave up to half of it unused
        let mut row_idx = Vec::with_capacity(Self::nnz_of(n, d, pairs.len()));
        let mut pair_start = vec![0u32; pairs.len()];
        let mut diag_start = vec![0u32; n];
        let mut upper_count = vec![0u32; n];
        col_ptr.push(0u32);
        for j in 0..n {
            let col = &mut by_col[j];
            col.sort_unstable();
            upper_count[j] = col.len() as u32;
            for c in 0..d {
                let start = row_idx.len() as u32;
                if c == 0 {
                    for (slot, &(_, k)) in col.iter().enumerate() {
                        pair_start[k as usize] = start + (slot * d) as u32;
                    }
                    diag_start[j] = start + (col.len() * d) as u32;
                }
                for &(i, _) in col.iter() {
                    for r in 0..d {
                        row_idx.push((i as usize * d + r) as u32);
                    }
                }
                for r in 0..=c {
                    row_idx.push((j * d + r) as u32);
                }
                col_ptr.push(row_idx.len() as u32);
            }
        }
        BlockPattern { d, n_particles: n, col_ptr, row_idx, pair_start, diag_start, upper_count }
    }

    /// Number of unknowns (`n_particles * d`).
    pub fn dim(&self) -> usize {
        self.n_particles * self.d
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Stored entries of the pattern of `n` particles with `d` unknowns and `pairs` pairs
    /// (upper triangle: a full block per pair, the upper half of each diagonal block),
    /// without building it.
    pub fn nnz_of(n: usize, d: usize, pairs: usize) -> usize {
        pairs * d * d + n * d * (d + 1) / 2
    }

    /// Length of column `c` of block column `j`.
    #[inline]
    fn col_len(&self, j: usize, c: usize) -> usize {
        self.upper_count[j] as usize * self.d + c + 1
    }

    /// Index into the value array of entry `(i*d + r, j*d + c)` of the off-diagonal block of pair `k`.
    #[inline]
    pub fn pair_entry(&self, k: usize, j: usize, r: usize, c: usize) -> usize {
        // columns of block column j before column c: each is col_len(j, c') long
        let mut off = self.pair_start[k] as usize;
        for cc in 0..c {
            off += self.col_len(j, cc);
        }
        off + r
    }

    /// Index of the first entry (row `i*d`, column `j*d`) of pair `k`'s block; entry `(r, c)`
    /// is at `base + col_offset(j, c) + r`.
    #[inline]
    pub fn pair_base(&self, k: usize) -> usize {
        self.pair_start[k] as usize
    }

    /// Offset from column `j*d` to column `j*d + c` inside block column `j`.
    #[inline]
    pub fn col_offset(&self, j: usize, c: usize) -> usize {
        let u = self.upper_count[j] as usize * self.d;
        // sum_{cc < c} (u + cc + 1) = c*u + c(c+1)/2
        c * u + c * (c + 1) / 2
    }

    /// Index of diagonal entry `(j*d + r, j*d + c)`, `r <= c`.
    #[inline]
    pub fn diag_entry(&self, j: usize, r: usize, c: usize) -> usize {
        debug_assert!(r <= c);
        self.diag_start[j] as usize + self.col_offset(j, c) + r
    }

    /// The particle-level pattern (upper triangle including the diagonal), for the
    /// fill-reducing ordering: returns `(col_ptr, row_idx)` of the `n x n` graph.
    pub fn particle_graph(&self) -> (Vec<u32>, Vec<u32>) {
        let d = self.d;
        let mut cp = Vec::with_capacity(self.n_particles + 1);
        let mut ri = Vec::new();
        cp.push(0);
        for j in 0..self.n_particles {
            // first column of block column j lists the row blocks
            let start = self.col_ptr[j * d] as usize;
            let u = self.upper_count[j] as usize;
            for s in 0..u {
                ri.push(self.row_idx[start + s * d] / d as u32);
            }
            ri.push(j as u32);
            cp.push(ri.len() as u32);
        }
        (cp, ri)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The entry count reported without building a pattern (the subdomain path) is that of
    /// the built pattern, whose row index array is allocated to exactly that size.
    #[test]
    fn nnz_without_building_matches_the_pattern() {
        let pairs = vec![(0u32, 3u32), (1, 3), (0, 1), (2, 4), (3, 4)];
        for d in [3usize, 6] {
            for k in 0..=pairs.len() {
                let p = BlockPattern::new(5, d, &pairs[..k]);
                assert_eq!(BlockPattern::nnz_of(5, d, k), p.nnz());
                assert_eq!(p.row_idx.capacity(), p.nnz());
            }
        }
    }

    #[test]
    fn offsets_address_the_right_rows_and_columns() {
        let pairs = vec![(0u32, 3u32), (1, 3), (0, 1), (2, 4)];
        for d in [3usize, 6] {
            let p = BlockPattern::new(5, d, &pairs);
            // column of each value index
            let mut col_of = vec![0usize; p.nnz()];
            for c in 0..p.dim() {
                for v in p.col_ptr[c] as usize..p.col_ptr[c + 1] as usize {
                    col_of[v] = c;
                }
            }
            for (k, &(i, j)) in pairs.iter().enumerate() {
                for r in 0..d {
                    for c in 0..d {
                        let v = p.pair_entry(k, j as usize, r, c);
                        assert_eq!(v, p.pair_base(k) + p.col_offset(j as usize, c) + r);
                        assert_eq!(p.row_idx[v] as usize, i as usize * d + r);
                        assert_eq!(col_of[v], j as usize * d + c);
                    }
                }
            }
            for j in 0..5 {
                for c in 0..d {
                    for r in 0..=c {
                        let v = p.diag_entry(j, r, c);
                        assert_eq!(p.row_idx[v] as usize, j * d + r);
                        assert_eq!(col_of[v], j * d + c);
                    }
                }
            }
            // every entry is addressed exactly once
            assert_eq!(p.nnz(), pairs.len() * d * d + 5 * d * (d + 1) / 2);
            let (cp, ri) = p.particle_graph();
            assert_eq!(cp.len(), 6);
            assert_eq!(&ri[cp[3] as usize..cp[4] as usize], &[0, 1, 3]);
        }
    }
}
