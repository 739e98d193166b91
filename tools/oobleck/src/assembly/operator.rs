//! The resistance matrix as one dense `d x d` block per particle and one coupling per
//! *interacting* pair, the latter in its tensor form.
//!
//! The sparse Cholesky needs the matrix in compressed sparse columns over the superset
//! pattern of [`super::BlockPattern`] (every listed pair, interacting or not). Conjugate
//! gradients only need products `R x`, and most solves reuse an earlier factor, so the
//! assembly writes these blocks and the compressed columns are filled from them only when
//! a factorisation is due ([`BlockOperator::scatter`]). The product skips the listed pairs
//! that are out of range (zero blocks of the superset pattern), about half of them with
//! the default skin.
//!
//! Every coupling block of a pair has the tensor form of the two-sphere resistances
//! (Jeffrey & Onishi, J. Fluid Mech. 139, 261 (1984); `crate::lubrication::pair`) about
//! the pair's line of centres `n`, which the contact dashpots share:
//!
//! ```text
//! B_pq = [ xa n n + ya (I - n n)    tr [x n] ]      [x n] u = u x n
//!        [ rt [x n]                 xc n n + yc (I - n n) ]
//! ```
//!
//! so it is stored as `n` and six scalars ([`PairCoupling`], 72 bytes against the 288 of a
//! dense 6 x 6 block): at large N the CG products are limited by memory bandwidth, and the
//! couplings are most of the operator's bytes. Diagonal blocks sum the self terms of
//! several pairs with different `n` and stay dense.
//!
//! After a parallel assembly the product runs in parallel over the assembly's ranges of
//! particles ([`RangeIndex`]), each adding the terms of the couplings that touch its rows
//! in pair order ([`crate::par`]): the same bits as the serial product, which adds them
//! pair by pair.
//!
//! Block layout: row-major `d x d`; the pair block of `(p, q)`, `p < q`, is the `(p, q)`
//! block of `R` (rows of `p`, columns of `q`); the `(q, p)` block is its transpose.

use super::pattern::BlockPattern;
use oobleck_geometry::Vec3;

/// The coupling block `(p, q)` of a pair in tensor form (module docs): the unit vector
/// `n` and the scalars `xa`, `ya` (translation), `xc`, `yc` (rotation), `tr` (rows of
/// translation, columns of rotation), `rt` (the reverse); resistance units.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairCoupling {
    pub n: [f64; 3],
    pub xa: f64,
    pub ya: f64,
    pub xc: f64,
    pub yc: f64,
    pub tr: f64,
    pub rt: f64,
}

impl PairCoupling {
    /// The block as a dense row-major `d x d` array (leading `d * d` entries of 36).
    pub fn dense(&self, d: usize) -> [f64; 36] {
        let mut b = [0.0; 36];
        add_xy_to(&mut b, d, 0, 0, self.xa, self.ya, &self.n);
        if d == 6 {
            add_xy_to(&mut b, d, 3, 3, self.xc, self.yc, &self.n);
            add_cross_to(&mut b, d, 0, 3, self.tr, &self.n);
            add_cross_to(&mut b, d, 3, 0, self.rt, &self.n);
        }
        b
    }
}

/// Add `x n n + y (I - n n)` at rows `r0..r0 + 3`, columns `c0..c0 + 3` of the row-major
/// `d x d` block `blk`.
#[inline(always)]
fn add_xy_to(blk: &mut [f64], d: usize, r0: usize, c0: usize, x: f64, y: f64, n: &[f64; 3]) {
    let xy = x - y;
    for r in 0..3 {
        for c in 0..3 {
            // n_r n_c first: the block stays exactly symmetric
            blk[(r0 + r) * d + c0 + c] += xy * (n[r] * n[c]);
        }
        blk[(r0 + r) * d + c0 + r] += y;
    }
}

/// Add `s` times the matrix of `u -> u x n` at rows `r0..r0 + 3`, columns `c0..c0 + 3` of
/// the row-major `d x d` block `blk`.
#[inline(always)]
fn add_cross_to(blk: &mut [f64], d: usize, r0: usize, c0: usize, s: f64, n: &[f64; 3]) {
    let (a, b, c) = (s * n[0], s * n[1], s * n[2]);
    let at = |r: usize, col: usize| (r0 + r) * d + c0 + col;
    blk[at(0, 1)] += c;
    blk[at(0, 2)] -= b;
    blk[at(1, 0)] -= c;
    blk[at(1, 2)] += a;
    blk[at(2, 0)] += b;
    blk[at(2, 1)] -= a;
}

#[inline(always)]
fn dot3(a: &[f64; 3], b: &[f64]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `u x n`.
#[inline(always)]
fn cross_n(u: &[f64], n: &[f64; 3]) -> [f64; 3] {
    [u[1] * n[2] - u[2] * n[1], u[2] * n[0] - u[0] * n[2], u[0] * n[1] - u[1] * n[0]]
}

/// `y_i = B_ii x_i` for one particle's diagonal block (row-major `D x D`).
#[inline(always)]
fn diag_product<const D: usize, const DD: usize>(blk: &[f64], xi: &[f64], yi: &mut [f64]) {
    for r in 0..D {
        let mut acc = 0.0;
        for c in 0..D {
            acc += blk[r * D + c] * xi[c];
        }
        yi[r] = acc;
    }
}

/// The rows of `p` of a coupling's product: `B x_q` (module docs), `x_q` the `D` unknowns
/// of `q` (leading `D` entries of the result).
#[inline(always)]
fn coupling_to_p<const D: usize>(b: &PairCoupling, xq: &[f64]) -> [f64; 6] {
    let n = &b.n;
    let uq = &xq[..3];
    let nuq = dot3(n, uq);
    let da = b.xa - b.ya;
    let mut yp = [0.0; 6];
    for c in 0..3 {
        yp[c] = b.ya * uq[c] + da * nuq * n[c];
    }
    if D == 6 {
        let wq = &xq[3..6];
        let nwq = dot3(n, wq);
        let dc = b.xc - b.yc;
        let (wq_n, uq_n) = (cross_n(wq, n), cross_n(uq, n));
        for c in 0..3 {
            yp[c] += b.tr * wq_n[c];
            yp[3 + c] = b.rt * uq_n[c] + b.yc * wq[c] + dc * nwq * n[c];
        }
    }
    yp
}

/// The rows of `q` of a coupling's product: `B^T x_p` (module docs; `[x n]^T v = n x v =
/// -(v x n)`), `x_p` the `D` unknowns of `p`.
#[inline(always)]
fn coupling_to_q<const D: usize>(b: &PairCoupling, xp: &[f64]) -> [f64; 6] {
    let n = &b.n;
    let up = &xp[..3];
    let nup = dot3(n, up);
    let da = b.xa - b.ya;
    let mut yq = [0.0; 6];
    for c in 0..3 {
        yq[c] = b.ya * up[c] + da * nup * n[c];
    }
    if D == 6 {
        let wp = &xp[3..6];
        let nwp = dot3(n, wp);
        let dc = b.xc - b.yc;
        let (wp_n, up_n) = (cross_n(wp, n), cross_n(up, n));
        for c in 0..3 {
            yq[c] -= b.rt * wp_n[c];
            yq[3 + c] = -b.tr * up_n[c] + b.yc * wp[c] + dc * nwp * n[c];
        }
    }
    yq
}

/// `R` as diagonal blocks and the couplings of the interacting pairs.
#[derive(Clone, Debug, Default)]
pub struct BlockOperator {
    /// Unknowns per particle (3 or 6).
    d: usize,
    /// Per particle, its `d x d` diagonal block (full, symmetric), row-major.
    diag: Vec<f64>,
    /// Per interacting pair, its coupling block.
    off: Vec<PairCoupling>,
    /// Per interacting pair: `(p, q, k)`, `k` its index in the pattern's pair list.
    pairs: Vec<(u32, u32, u32)>,
    /// The couplings of each range of particles, for the parallel product.
    ranges: RangeIndex,
}

/// The particles split into contiguous ranges, `bounds[t]..bounds[t + 1]`, and for each
/// range the couplings (indices into the operator's pairs) with p or q in it, in pair
/// order: the parallel assembly builds it, the parallel product reads it.
#[derive(Clone, Debug, Default)]
pub struct RangeIndex {
    pub bounds: Vec<usize>,
    pub couplings: Vec<Vec<u32>>,
    /// Built for the current couplings ([`BlockOperator::set_ranges`]).
    current: bool,
}

impl BlockOperator {
    /// An operator for `n` particles with `d` unknowns each, all blocks zero.
    pub fn new(n: usize, d: usize) -> Self {
        assert!(d == 3 || d == 6, "3 or 6 unknowns per particle");
        BlockOperator { d, diag: vec![0.0; n * d * d], off: Vec::new(), pairs: Vec::new(), ranges: RangeIndex::default() }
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
    /// `pairs` couplings: the storage is resized to `pairs` plus a sixteenth when it is too
    /// small or more than a quarter too large, instead of doubling as it grows.
    pub fn clear(&mut self, pairs: usize) {
        crate::par::chunks_mut(&mut self.diag, crate::par::ELEMENTS_PER_TASK, |_, block| block.fill(0.0));
        self.off.clear();
        self.pairs.clear();
        self.ranges.current = false;
        let cap = self.pairs.capacity();
        if cap < pairs || cap > pairs + pairs / 4 {
            let room = pairs + pairs / 16;
            self.off = Vec::with_capacity(room);
            self.pairs = Vec::with_capacity(room);
        }
    }

    /// Add `value` to diagonal entry `(c, c)` of particle `i`'s block.
    pub fn add_diagonal(&mut self, i: usize, c: usize, value: f64) {
        let d = self.d;
        self.diag[i * d * d + c * d + c] += value;
    }

    /// Start the blocks of pair `k = (p, q)` of the pattern, `p < q`, about the line of
    /// centres `n` (unit): a zero coupling is appended, and the returned view adds into it
    /// and into the diagonal blocks of `p` and `q` in place (the assembly's contributions
    /// are summed there). `D` must be the operator's unknowns per particle and `DD = D * D`.
    pub fn pair_mut<const D: usize, const DD: usize>(&mut self, k: usize, p: usize, q: usize, n: &Vec3) -> PairBlocksMut<'_, D, DD> {
        assert!(p < q, "pair blocks need p < q");
        assert!(D == self.d && DD == D * D, "block size {D} of an operator with {} unknowns per particle", self.d);
        self.ranges.current = false;
        self.off.push(PairCoupling { n: [n.x, n.y, n.z], ..Default::default() });
        self.pairs.push((p as u32, q as u32, k as u32));
        let (head, tail) = self.diag.split_at_mut(q * DD);
        PairBlocksMut {
            pp: Some(as_block(&mut head[p * DD..(p + 1) * DD])),
            qq: Some(as_block(&mut tail[..DD])),
            pq: self.off.last_mut().expect("just pushed"),
        }
    }

    /// The diagonal block of particle `i` (row-major `d x d`), mutable.
    pub fn diag_block_mut(&mut self, i: usize) -> &mut [f64] {
        let dd = self.d * self.d;
        &mut self.diag[i * dd..(i + 1) * dd]
    }

    /// The storage an assembly fills in parallel: the diagonal blocks (row-major `d x d`
    /// per particle), the couplings and their pairs `(p, q, k)` (aligned).
    pub fn parts_mut(&mut self) -> (&mut [f64], &mut Vec<PairCoupling>, &mut Vec<(u32, u32, u32)>) {
        self.ranges.current = false;
        (&mut self.diag, &mut self.off, &mut self.pairs)
    }

    /// The range index, to be refilled by an assembly (its storage reused).
    pub fn take_ranges(&mut self) -> RangeIndex {
        let mut r = std::mem::take(&mut self.ranges);
        r.current = false;
        r
    }

    /// Give the operator the range index of its couplings, built by the assembly that
    /// filled them: the product then runs in parallel over the ranges.
    pub fn set_ranges(&mut self, mut ranges: RangeIndex) {
        assert_eq!(ranges.bounds.len(), ranges.couplings.len() + 1, "one coupling list per range");
        assert_eq!(ranges.bounds.last().copied(), Some(self.dim() / self.d), "the ranges cover the particles");
        ranges.current = true;
        self.ranges = ranges;
    }

    /// Pin the particles for which `fixed(i)` holds ([`super::fixed`]): their couplings are
    /// zeroed and their diagonal blocks set to the identity (their unknowns then decouple
    /// and equal their right-hand side). The couplings keep their places, zeroed.
    pub fn pin(&mut self, fixed: impl Fn(usize) -> bool) {
        for (b, &(p, q, _)) in self.off.iter_mut().zip(&self.pairs) {
            if fixed(p as usize) || fixed(q as usize) {
                *b = PairCoupling { n: b.n, ..Default::default() };
            }
        }
        let d = self.d;
        for (i, blk) in self.diag.chunks_exact_mut(d * d).enumerate() {
            if fixed(i) {
                blk.iter_mut().enumerate().for_each(|(k, v)| *v = if k % (d + 1) == 0 { 1.0 } else { 0.0 });
            }
        }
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
        if !crate::par::serial() && self.ranges.current {
            return self.apply_ranges::<D, DD>(x, y);
        }
        for ((blk, xi), yi) in self.diag.chunks_exact(DD).zip(x.chunks_exact(D)).zip(y.chunks_exact_mut(D)) {
            diag_product::<D, DD>(blk, xi, yi);
        }
        for (b, &(p, q, _)) in self.off.iter().zip(&self.pairs) {
            let (p, q) = (p as usize * D, q as usize * D);
            let yp = coupling_to_p::<D>(b, &x[q..q + D]);
            let yq = coupling_to_q::<D>(b, &x[p..p + D]);
            for r in 0..D {
                y[p + r] += yp[r];
                y[q + r] += yq[r];
            }
        }
    }

    /// [`BlockOperator::apply`] in parallel over the ranges of [`RangeIndex`]: each range's
    /// rows are their diagonal blocks' products plus the terms of the couplings touching
    /// them in pair order, the order in which the serial product adds them, so the result
    /// is the same to the bit.
    fn apply_ranges<const D: usize, const DD: usize>(&self, x: &[f64], y: &mut [f64]) {
        use rayon::prelude::*;
        let r = &self.ranges;
        let mut parts = Vec::with_capacity(r.couplings.len());
        let mut rest = y;
        for (t, w) in r.bounds.windows(2).enumerate() {
            let (head, tail) = std::mem::take(&mut rest).split_at_mut((w[1] - w[0]) * D);
            rest = tail;
            parts.push((t, head));
        }
        parts.into_par_iter().with_max_len(1).for_each(|(t, ys)| {
            let (first, end) = (r.bounds[t], r.bounds[t + 1]);
            for (l, yi) in ys.chunks_exact_mut(D).enumerate() {
                let i = first + l;
                diag_product::<D, DD>(&self.diag[i * DD..(i + 1) * DD], &x[i * D..(i + 1) * D], yi);
            }
            for &k in &r.couplings[t] {
                let (b, (p, q, _)) = (&self.off[k as usize], self.pairs[k as usize]);
                let (p, q) = (p as usize, q as usize);
                if (first..end).contains(&p) {
                    let yp = coupling_to_p::<D>(b, &x[q * D..q * D + D]);
                    let o = (p - first) * D;
                    for c in 0..D {
                        ys[o + c] += yp[c];
                    }
                }
                if (first..end).contains(&q) {
                    let yq = coupling_to_q::<D>(b, &x[p * D..p * D + D]);
                    let o = (q - first) * D;
                    for c in 0..D {
                        ys[o + c] += yq[c];
                    }
                }
            }
        });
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

    /// The interacting pairs: `(p, q, k, block)`, `k` the pair's index in the pattern,
    /// `block` the coupling as a dense row-major `d x d` array (leading entries of 36).
    pub fn pair_blocks(&self) -> impl Iterator<Item = (usize, usize, usize, [f64; 36])> + '_ {
        let d = self.d;
        self.off.iter().zip(&self.pairs).map(move |(b, &(p, q, k))| (p as usize, q as usize, k as usize, b.dense(d)))
    }

    /// The pattern index `k` of each interacting pair, in the operator's order.
    pub fn pair_indices(&self) -> impl Iterator<Item = usize> + '_ {
        self.pairs.iter().map(|&(_, _, k)| k as usize)
    }

    /// The coupling of the operator's `i`-th interacting pair as a dense row-major `d x d`
    /// block (leading entries of 36).
    pub fn coupling_block(&self, i: usize) -> [f64; 36] {
        self.off[i].dense(self.d)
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
        for (p, q, _, blk) in self.pair_blocks() {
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
/// diagonal blocks of `p` and `q` (row-major `D x D`) and their coupling `(p, q)`. A
/// parallel assembly builds one particle's block at a time: the other diagonal block is
/// then absent, and what would be added into it is skipped.
pub struct PairBlocksMut<'a, const D: usize, const DD: usize> {
    pp: Option<&'a mut [f64; DD]>,
    qq: Option<&'a mut [f64; DD]>,
    pq: &'a mut PairCoupling,
}

/// Which block of a pair: the diagonal block of `p` or `q`, or the coupling block `(p, q)`.
#[derive(Clone, Copy, Debug)]
pub enum PairBlock {
    Pp,
    Qq,
    Pq,
}

/// The coupling's `n` and a contribution's `n` agree to this (both are the pair's line of
/// centres, computed from the same positions).
const SAME_AXIS: f64 = 1e-9;

impl<'a, const D: usize, const DD: usize> PairBlocksMut<'a, D, DD> {
    /// The blocks of a pair about the line of centres `n` (unit) with the diagonal blocks
    /// given (either may be absent) and the coupling `pq`, which is reset to zero about `n`.
    pub fn new(pp: Option<&'a mut [f64; DD]>, qq: Option<&'a mut [f64; DD]>, pq: &'a mut PairCoupling, n: &Vec3) -> Self {
        *pq = PairCoupling { n: [n.x, n.y, n.z], ..Default::default() };
        PairBlocksMut { pp, qq, pq }
    }

    #[inline(always)]
    fn diag_block(&mut self, block: PairBlock) -> Option<&mut [f64; DD]> {
        match block {
            PairBlock::Pp => self.pp.as_deref_mut(),
            PairBlock::Qq => self.qq.as_deref_mut(),
            PairBlock::Pq => unreachable!("the coupling block is kept in tensor form"),
        }
    }

    #[inline(always)]
    fn check_axis(&self, n: &Vec3) {
        let m = &self.pq.n;
        debug_assert!(
            (m[0] - n.x).abs() + (m[1] - n.y).abs() + (m[2] - n.z).abs() < SAME_AXIS,
            "a coupling about another axis: {m:?} and {n}"
        );
    }

    /// Add `x n n + y (I - n n)` at rows `r0..r0 + 3`, columns `c0..c0 + 3` of `block`
    /// (`r0`, `c0` in {0, 3}: translation or rotation; a rotation part is skipped when the
    /// operator has 3 unknowns per particle): the form of translational and rotational
    /// resistances of a pair, and of dashpots along and across `n`. In the coupling block
    /// only the diagonal parts (`r0 == c0`) have this form, about the pair's own `n`.
    #[inline(always)]
    pub fn add_xy(&mut self, block: PairBlock, r0: usize, c0: usize, x: f64, y: f64, n: &Vec3) {
        if r0 >= D || c0 >= D {
            return;
        }
        if let PairBlock::Pq = block {
            assert_eq!(r0, c0, "the coupling's off-diagonal parts are cross products");
            self.check_axis(n);
            if r0 == 0 {
                self.pq.xa += x;
                self.pq.ya += y;
            } else {
                self.pq.xc += x;
                self.pq.yc += y;
            }
            return;
        }
        if let Some(blk) = self.diag_block(block) {
            add_xy_to(blk, D, r0, c0, x, y, &[n.x, n.y, n.z]);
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
        // -y [n]x; the transpose flips the sign
        let y = if transposed { -y } else { y };
        if let PairBlock::Pq = block {
            assert_ne!(r0, c0, "the coupling's diagonal parts are x n n + y (I - n n)");
            self.check_axis(n);
            if r0 == 0 {
                self.pq.tr += y;
            } else {
                self.pq.rt += y;
            }
            return;
        }
        if let Some(blk) = self.diag_block(block) {
            add_cross_to(blk, D, r0, c0, y, &[n.x, n.y, n.z]);
        }
    }
}

/// Add blocks into the compressed columns `values` of `pattern` (upper triangle):
/// `diag` yields `(j, block)` for the diagonal block of particle `j` of the pattern,
/// `pairs` yields `(q, k, block)` for the `(p, q)` block of the pattern's pair `k`
/// (row-major `d x d`, the leading entries of 36).
pub fn write_blocks<'a>(
    pattern: &BlockPattern,
    values: &mut [f64],
    diag: impl Iterator<Item = (usize, &'a [f64])>,
    pairs: impl Iterator<Item = (usize, usize, [f64; 36])>,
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

    /// Random scalars in every form of every block of a pair: the diagonal blocks stay
    /// symmetric (a cross block and its transpose), the coupling gets both cross blocks,
    /// each in both orientations.
    fn add_random_forms<const D: usize, const DD: usize>(b: &mut PairBlocksMut<'_, D, DD>, n: &Vec3, rnd: &mut impl FnMut() -> f64) {
        for which in [PairBlock::Pp, PairBlock::Qq, PairBlock::Pq] {
            b.add_xy(which, 0, 0, rnd(), rnd(), n);
            b.add_xy(which, 3, 3, rnd(), rnd(), n);
            if let PairBlock::Pq = which {
                for transposed in [false, true] {
                    b.add_cross(which, 0, 3, rnd(), n, transposed);
                    b.add_cross(which, 3, 0, rnd(), n, transposed);
                }
            } else {
                let y = rnd();
                b.add_cross(which, 3, 0, y, n, false);
                b.add_cross(which, 0, 3, y, n, true);
            }
        }
    }

    /// A random symmetric block matrix of the assembly's forms (random `n` per pair,
    /// random scalars of `x n n + y (I - n n)` and `y [x n]` in every block): the product
    /// (from the couplings' scalars), the scattered compressed columns (through the
    /// independent scalar product `sym_upper_matvec`) and the dense matrix (from the
    /// couplings expanded entry by entry) agree to round-off.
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
                let n = Vec3::new(rnd(), rnd(), rnd()).normalize();
                match d {
                    3 => add_random_forms(&mut op.pair_mut::<3, 9>(k, p as usize, q as usize, &n), &n, &mut rnd),
                    _ => add_random_forms(&mut op.pair_mut::<6, 36>(k, p as usize, q as usize, &n), &n, &mut rnd),
                }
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
