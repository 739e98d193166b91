//! Subdomain (block-Jacobi) preconditioner for large systems: the particles are split into
//! subdomains of bounded size, and `M` is `R` with the couplings between subdomains
//! removed, so `M^-1` is a set of independent sparse Cholesky solves.
//!
//! This is the non-overlapping additive Schwarz method (Smith, Bjorstad & Gropp, *Domain
//! Decomposition*, Cambridge 1996, ch. 1). A Cholesky factor of the whole of `R` has fill
//! growing like `N^(4/3)` for 3D neighbour graphs (nested dissection separators of
//! `N^(2/3)` unknowns; George, SIAM J. Numer. Anal. 10, 345 (1973)), so its memory and its
//! triangular solves grow faster than `N`. With subdomains of a fixed size each factor
//! has a fixed fill, and memory and work per particle stay constant as `N` grows. The
//! price is CG iterations: the lubrication couplings across subdomain boundaries are left
//! to CG. No coarse space is needed because the one-body drag bounds `R` below by a
//! multiple of the identity, so the condition number of `M^-1 R` does not grow with `N`.
//!
//! The split is METIS's k-way partition of the particle graph (fewest cut pairs); it is
//! remade with the neighbour list, and the factors are reused across solves like the
//! direct factor (see [`super::ForceBalance`]). The subdomains are analysed, factorised and
//! solved in parallel ([`crate::par`]); the overlapping solutions are summed in subdomain order.

use super::operator::{write_blocks, BlockOperator};
use super::ordering::{self, FillOrdering};
use super::pattern::BlockPattern;
use super::solver::{CholeskySolver, Precision, SolveError};
use rayon::prelude::*;

/// Marks a pair cut by the split.
const CUT: u32 = u32::MAX;

/// Partition weight of a pair per unit of its coupling strength (the trace of its
/// translational coupling block, units of the one-body drag 6 pi eta a); pairs weaker than
/// `1 / WEIGHT_PER_DRAG` of the drag weigh 1, the least METIS accepts.
const WEIGHT_PER_DRAG: f64 = 10.0;
/// Largest partition weight (keeps METIS's integer sums far from overflow).
const WEIGHT_MAX: f64 = 1e5;

/// One subdomain: its particles, the pattern and factor of its diagonal block of `R`.
struct Subdomain {
    /// Global indices of its particles, in local order (increasing).
    particles: Vec<u32>,
    /// Its pairs: `(k, kk, lq)`, `k` the index in the global pattern, `kk` in the local
    /// one, `lq` the local index of the pair's second particle.
    pairs: Vec<(u32, u32, u32)>,
    pattern: BlockPattern,
    solver: CholeskySolver,
    rhs: Vec<f64>,
}

/// Factors of the diagonal blocks of `R` over a split of the particles.
pub struct SubdomainPreconditioner {
    d: usize,
    n: usize,
    size: usize,
    overlap: usize,
    fill_ordering: FillOrdering,
    /// The global pattern's pair list.
    pairs: Vec<(u32, u32)>,
    /// Per particle, the indices of the pairs `(p, q)` with `p` that particle.
    pairs_of: Vec<Vec<u32>>,
    parts: Vec<Subdomain>,
    /// Cut pairs of the last split (interacting pairs in no subdomain).
    cut: usize,
    /// The subdomains holding each particle, `(subdomain, local index)` in subdomain order:
    /// those of particle `i` at `owners[owner_start[i]..owner_start[i + 1]]`.
    owner_start: Vec<u32>,
    owners: Vec<(u32, u32)>,
    /// Scratch for one subdomain's matrix values during `factorize` (only the factors are
    /// kept).
    values: Vec<f64>,
}

impl SubdomainPreconditioner {
    /// A preconditioner for `n` particles over the global pattern's pair list `pairs`, with
    /// `ceil(n / size)` subdomains, each grown by `overlap` layers of the particles coupled
    /// to it; the split is made at each factorisation.
    pub fn new(n: usize, d: usize, pairs: &[(u32, u32)], size: usize, overlap: usize, fill_ordering: FillOrdering) -> Self {
        let mut pairs_of = vec![Vec::new(); n];
        for (k, &(p, _)) in pairs.iter().enumerate() {
            pairs_of[p as usize].push(k as u32);
        }
        SubdomainPreconditioner {
            d,
            n,
            size: size.max(1),
            overlap,
            fill_ordering,
            pairs: pairs.to_vec(),
            pairs_of,
            parts: Vec::new(),
            cut: 0,
            owner_start: Vec::new(),
            owners: Vec::new(),
            values: Vec::new(),
        }
    }

    /// Number of subdomains.
    pub fn parts(&self) -> usize {
        self.n.div_ceil(self.size).max(1)
    }

    /// Stored values of all the subdomain factors.
    pub fn factor_nnz(&self) -> usize {
        self.parts.iter().map(|s| s.solver.factor_nnz()).sum()
    }

    /// Fraction of the interacting pairs of `op` in no subdomain after the last split.
    pub fn cut_fraction(&self, op: &BlockOperator) -> f64 {
        if op.pair_count() == 0 {
            0.0
        } else {
            self.cut as f64 / op.pair_count() as f64
        }
    }

    /// Split the particles so that the cut pairs of `op` are the weakly coupled ones, grow
    /// each part by the overlap, and analyse each subdomain's pattern.
    fn split(&mut self, op: &BlockOperator) -> Result<(), SolveError> {
        let (n, d) = (self.n, self.d);
        let mut weight = vec![1i32; self.pairs.len()];
        let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); if self.overlap > 0 { n } else { 0 }];
        for (p, q, k, blk) in op.pair_blocks() {
            let trace = (0..3).map(|c| blk[c * d + c].abs()).sum::<f64>();
            weight[k] = (1.0 + trace * WEIGHT_PER_DRAG).min(WEIGHT_MAX) as i32;
            if self.overlap > 0 {
                neighbours[p].push(q as u32);
                neighbours[q].push(p as u32);
            }
        }
        let edges: Vec<(u32, u32, i32)> = self.pairs.iter().zip(&weight).map(|(&(p, q), &w)| (p, q, w)).collect();
        let parts = self.parts();
        let part_of = ordering::partition(n, &edges, parts).map_err(SolveError::Analysis)?;
        let mut members: Vec<Vec<u32>> = vec![Vec::new(); parts];
        for (i, &s) in part_of.iter().enumerate() {
            members[s as usize].push(i as u32);
        }
        // local index of each particle in the part being built (u32::MAX: not in it)
        let mut local = vec![CUT; n];
        let mut covered = vec![false; self.pairs.len()];
        // the subdomains' particles and pairs (serial: they share `local`), then their
        // orderings and symbolic analyses (independent, in parallel)
        let mut built = Vec::with_capacity(parts);
        for mut particles in members {
            for _ in 0..self.overlap {
                for &i in &particles {
                    local[i as usize] = 0;
                }
                let mut grown = particles.clone();
                for &i in &particles {
                    for &j in &neighbours[i as usize] {
                        if local[j as usize] == CUT {
                            local[j as usize] = 0;
                            grown.push(j);
                        }
                    }
                }
                for &i in &grown {
                    local[i as usize] = CUT;
                }
                particles = grown;
            }
            particles.sort_unstable();
            for (l, &i) in particles.iter().enumerate() {
                local[i as usize] = l as u32;
            }
            // the pairs with both particles here, in the order of the global list
            let mut inside: Vec<u32> = particles
                .iter()
                .flat_map(|&i| &self.pairs_of[i as usize])
                .copied()
                .filter(|&k| local[self.pairs[k as usize].1 as usize] != CUT)
                .collect();
            inside.sort_unstable();
            let mut pairs = Vec::with_capacity(inside.len());
            let mut local_pairs = Vec::with_capacity(inside.len());
            for k in inside {
                let (p, q) = self.pairs[k as usize];
                let (lp, lq) = (local[p as usize], local[q as usize]);
                pairs.push((k, local_pairs.len() as u32, lq));
                // local indices keep p < q: particles are listed in increasing global order
                local_pairs.push((lp, lq));
                covered[k as usize] = true;
            }
            for &i in &particles {
                local[i as usize] = CUT;
            }
            built.push((particles, pairs, local_pairs));
        }
        let fill_ordering = self.fill_ordering;
        let analysed = crate::par::map_mut(&mut built, |(particles, pairs, local_pairs)| {
            let pattern = BlockPattern::new(particles.len(), d, local_pairs);
            let solver = CholeskySolver::analyse(&pattern, fill_ordering)?;
            Ok(Subdomain {
                rhs: vec![0.0; pattern.dim()],
                particles: std::mem::take(particles),
                pairs: std::mem::take(pairs),
                pattern,
                solver,
            })
        });
        self.parts = analysed.into_iter().collect::<Result<Vec<_>, SolveError>>()?;
        self.index_owners();
        self.cut = op.pair_blocks().filter(|&(_, _, k, _)| !covered[k]).count();
        Ok(())
    }

    /// Fill the subdomains of each particle ([`Self::owners`]), in subdomain order.
    fn index_owners(&mut self) {
        let mut start = vec![0u32; self.n + 1];
        for part in &self.parts {
            for &i in &part.particles {
                start[i as usize + 1] += 1;
            }
        }
        for i in 0..self.n {
            start[i + 1] += start[i];
        }
        let mut next = start.clone();
        self.owners.clear();
        self.owners.resize(start[self.n] as usize, (0, 0));
        for (s, part) in self.parts.iter().enumerate() {
            for (l, &i) in part.particles.iter().enumerate() {
                let at = &mut next[i as usize];
                self.owners[*at as usize] = (s as u32, l as u32);
                *at += 1;
            }
        }
        self.owner_start = start;
    }

    /// Split by the couplings of `op` and factorise every subdomain's block of `op` in
    /// `precision`.
    pub fn factorize(&mut self, op: &BlockOperator, precision: Precision) -> Result<(), SolveError> {
        self.split(op)?;
        // the operator's coupling of each global pair, if it interacts (expanded to a dense
        // block only as it is written)
        const NO_COUPLING: u32 = u32::MAX;
        let mut coupling_of: Vec<u32> = vec![NO_COUPLING; self.pairs.len()];
        for (i, k) in op.pair_indices().enumerate() {
            coupling_of[k] = i as u32;
        }
        let coupling_of = &coupling_of;
        // one subdomain's block of `op` into `values` (scratch), then its factorisation
        let factorize_part = |part: &mut Subdomain, values: &mut Vec<f64>| {
            values.clear();
            values.resize(part.pattern.nnz(), 0.0);
            let diag = part.particles.iter().enumerate().map(|(l, &i)| (l, op.diag_block(i as usize)));
            let pattern = &part.pattern;
            let pairs = part.pairs.iter().filter_map(|&(k, kk, lq)| {
                let i = coupling_of[k as usize];
                (i != NO_COUPLING).then(|| (lq as usize, kk as usize, op.coupling_block(i as usize)))
            });
            write_blocks(pattern, values, diag, pairs);
            part.solver.factorize_in(&part.pattern, values, precision)
        };
        if crate::par::serial() {
            for part in &mut self.parts {
                factorize_part(part, &mut self.values)?;
            }
            return Ok(());
        }
        // independent subdomains in parallel; the first failure in subdomain order is reported
        let done: Vec<Result<(), SolveError>> =
            self.parts.par_iter_mut().with_max_len(1).map_init(Vec::new, |values, part| factorize_part(part, values)).collect();
        done.into_iter().collect()
    }

    /// `r <- M^-1 r`, `M^-1` the sum over subdomains of the inverses of their blocks
    /// (additive Schwarz; without overlap, block Jacobi).
    pub fn apply_inverse(&mut self, r: &mut [f64]) {
        let d = self.d;
        // the subdomain solves are independent (each reads `r`, writes its own right-hand side)
        let r_in: &[f64] = r;
        let solve = |part: &mut Subdomain| {
            for (l, &i) in part.particles.iter().enumerate() {
                let i = i as usize;
                part.rhs[l * d..(l + 1) * d].copy_from_slice(&r_in[i * d..(i + 1) * d]);
            }
            part.solver.apply_inverse(&mut part.rhs);
        };
        if crate::par::serial() {
            self.parts.iter_mut().for_each(solve);
        } else {
            self.parts.par_iter_mut().with_max_len(1).for_each(solve);
        }
        // each particle's solutions summed in subdomain order (overlapping subdomains share
        // particles), particles in parallel
        let (parts, start, owners) = (&self.parts, &self.owner_start, &self.owners);
        let per_task = crate::par::ELEMENTS_PER_TASK / d;
        crate::par::chunks_mut(r, per_task * d, |t, rows| {
            for (l, ri) in rows.chunks_exact_mut(d).enumerate() {
                let i = t * per_task + l;
                let mine = &owners[start[i] as usize..start[i + 1] as usize];
                for (c, v) in ri.iter_mut().enumerate() {
                    *v = mine.iter().fold(0.0, |sum, &(s, k)| sum + parts[s as usize].rhs[k as usize * d + c]);
                }
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assembly::cg::pcg;
    use crate::assembly::operator::PairBlock;

    /// A chain-and-ring graph of 60 "particles" with random SPD-making blocks: with one
    /// subdomain the preconditioner is the exact inverse (CG converges in one iteration);
    /// with several, CG still reaches the solution of a dense solve (nalgebra Cholesky),
    /// and every particle belongs to exactly one subdomain; with f32 factors CG reaches the
    /// same solution to 1e-12 in at most 50 % more iterations (these small subdomains have
    /// simplicial factors, which stay f32 under bfloat16 storage too).
    #[test]
    fn subdomain_preconditioned_cg_solves_the_system() {
        let n = 60;
        let mut pairs: Vec<(u32, u32)> = (0..n as u32 - 1).map(|i| (i, i + 1)).collect();
        pairs.extend((0..n as u32 - 7).step_by(3).map(|i| (i, i + 7)));
        let mut seed = 99u64;
        let mut rnd = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for d in [3usize, 6] {
            let mut op = BlockOperator::new(n, d);
            for i in 0..n {
                for c in 0..d {
                    op.add_diagonal(i, c, 1.0);
                }
            }
            for (k, &(p, q)) in pairs.iter().enumerate() {
                // a pair resistance A = x n n + y (I - n n) (x, y > 0) on the relative
                // translations and another on the relative rotations: [[A, -A], [-A, A]]
                // is positive semi-definite
                let n = oobleck_geometry::Vec3::new(rnd(), rnd(), rnd()).normalize();
                let w = 10.0 + 100.0 * rnd().abs();
                let (xa, ya, xc, yc) = (w * (1.0 + rnd()), w * (0.6 + rnd()), w * (1.0 + rnd()), w * (0.6 + rnd()));
                let (p, q) = (p as usize, q as usize);
                match d {
                    3 => {
                        let mut b = op.pair_mut::<3, 9>(k, p, q, &n);
                        for (which, s) in [(PairBlock::Pp, 1.0), (PairBlock::Qq, 1.0), (PairBlock::Pq, -1.0)] {
                            b.add_xy(which, 0, 0, s * xa, s * ya, &n);
                        }
                    }
                    _ => {
                        let mut b = op.pair_mut::<6, 36>(k, p, q, &n);
                        for (which, s) in [(PairBlock::Pp, 1.0), (PairBlock::Qq, 1.0), (PairBlock::Pq, -1.0)] {
                            b.add_xy(which, 0, 0, s * xa, s * ya, &n);
                            b.add_xy(which, 3, 3, s * xc, s * yc, &n);
                        }
                    }
                }
            }
            let b: Vec<f64> = (0..n * d).map(|_| rnd()).collect();
            let dense = op.dense();
            let exact = dense.clone().cholesky().unwrap().solve(&nalgebra::DVector::from_column_slice(&b));
            for (size, overlap) in [(n, 0), (15, 0), (7, 0), (15, 1), (7, 2)] {
                let mut pre = SubdomainPreconditioner::new(n, d, &pairs, size, overlap, FillOrdering::Metis);
                assert_eq!(pre.parts(), n.div_ceil(size));
                pre.factorize(&op, Precision::F64).unwrap();
                let mut seen = vec![0; n];
                for part in &pre.parts {
                    for &i in &part.particles {
                        seen[i as usize] += 1;
                    }
                }
                // without overlap every particle is in one subdomain, with it in at least one
                assert!(seen.iter().all(|&c| if overlap == 0 { c == 1 } else { c >= 1 }));
                let mut x = vec![0.0; n * d];
                let it = pcg(&op, |z| pre.apply_inverse(z), &b, &mut x, 1e-12, 500, &mut Default::default()).unwrap();
                if size == n {
                    assert!(it <= 1, "exact preconditioner: {it} iterations");
                } else if overlap == 0 {
                    assert!(pre.cut_fraction(&op) > 0.0);
                }
                let err = x.iter().zip(exact.iter()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                let scale = exact.iter().map(|v| v.abs()).fold(0.0, f64::max);
                assert!(err < 1e-8 * scale, "d {d} size {size}: error {err}");
                // single-precision factors, refined by CG to the same solution (these small
                // subdomains have simplicial factors, which bfloat16 storage leaves in f32:
                // its solve is tested in `solver`)
                pre.factorize(&op, Precision::F32).unwrap();
                let mut x = vec![0.0; n * d];
                let it32 = pcg(&op, |z| pre.apply_inverse(z), &b, &mut x, 1e-12, 500, &mut Default::default()).unwrap();
                let err = x.iter().zip(exact.iter()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                assert!(err < 1e-8 * scale, "d {d} size {size}, f32 factors: error {err}");
                // at a tolerance far below f32's round-off the inexact factors cost iterations
                assert!(it32 <= it + it / 2 + 2, "f32 factors: {it32} iterations against {it}");
            }
        }
    }
}
