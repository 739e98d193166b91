//! A low-rank update of a reused Cholesky factor for the tangential dashpots switched on or
//! off since its factorisation.
//!
//! The tangential dashpot of a sticking contact adds `gamma_t J^T J` to `R`, `J` the map
//! from the pair's velocities `(U_p, Omega_p, U_q, Omega_q)` to its sliding velocity
//! (module docs of [`crate::contact::kinematics`]; Mari et al., J. Rheol. 58, 1693 (2014),
//! eq. 9). It has rank 2: with `t_1, t_2` an orthonormal basis of the contact plane,
//! `gamma_t J^T J = gamma_t (j_1 j_1^T + j_2 j_2^T)`, `j_i = (-t_i, l_p t_i x n, t_i,
//! l_q t_i x n)` ([`DashpotTerm::rows`]). A contact that starts or stops sticking (or
//! touches, or parts) switches that term, a change as large as the pair's lubrication, so
//! CG with the factor of a matrix before the switches spends about one iteration per
//! switched direction (BENCHMARKS.md, "Switched dashpots"). The factor's matrix `A` plus
//! the switched terms, `M = A + U C U^T` (`C = +gamma_t` for a dashpot switched on since the
//! factorisation, `-gamma_t` for one switched off, at the geometry of the factorisation),
//! is the preconditioner instead. With the factor `P A P^T = L L^T` and `Y = L^-1 P U`,
//! the Sherman-Morrison-Woodbury identity (Hager, SIAM Review 31, 221 (1989), eq. 1.1)
//! gives `M^-1 = P^T L^-T (I - Y S^-1 Y^T) L^-1 P`, `S = C^-1 + Y^T Y`: the update acts
//! between the forward and the backward pass of the factor's solve
//! ([`super::CholeskySolver::apply_inverse_with`]). A column of `Y` is a forward pass of a
//! right-hand side with 12 nonzeros, which visits only the supernodes on their paths to
//! the root of the elimination tree ([`super::CholeskySolver::forward_sparse`]), made when
//! the switched dashpot is first seen; `S` is small (two rows per switched dashpot, at most
//! [`MAX_SWITCHED`] dashpots). Only the preconditioner changes: the equations and the
//! tolerance CG stops at are the same.

use nalgebra::{DMatrix, DVector};
use oobleck_geometry::Vec3;

/// Most switched dashpots the update carries. Beyond it the factor preconditions alone
/// (CG and the refactorisation budget take over). At N = 500 the budget refactorises before
/// that many accumulate (BENCHMARKS.md, "Switched dashpots"); the bound keeps the update's
/// work per CG iteration (its 64 columns) below a triangular solve's at larger N.
pub const MAX_SWITCHED: usize = 32;

/// Unknowns of a pair in the order of [`DashpotTerm::rows`]: translation and rotation of
/// p, then of q.
const PAIR_UNKNOWNS: usize = 12;

/// Most dropped switched dashpots kept with their columns ([`DashpotUpdate::parked`]).
const PARKED_MAX: usize = 4 * MAX_SWITCHED;

/// The tangential dashpot of a sticking contact, as it enters `R`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DashpotTerm {
    /// Particles, `p < q`.
    pub p: u32,
    pub q: u32,
    /// `gamma_t`, force per (a per unit time).
    pub gamma: f64,
    /// Contact normal from p to q.
    pub n: Vec3,
    /// Distances from the centres of p and q to the contact point, units of a.
    pub lever_p: f64,
    pub lever_q: f64,
}

impl DashpotTerm {
    /// The rows `j_1, j_2` over `(U_p, Omega_p, U_q, Omega_q)` with
    /// `gamma_t J^T J = gamma_t (j_1 j_1^T + j_2 j_2^T)` (module docs).
    pub fn rows(&self) -> [[f64; PAIR_UNKNOWNS]; 2] {
        let n = self.n;
        // any axis far from parallel to n seeds the basis of the contact plane
        let seed = if n.x.abs() < 0.9 { Vec3::x() } else { Vec3::y() };
        let t1 = (seed - n * n.dot(&seed)).normalize();
        let t2 = n.cross(&t1);
        [t1, t2].map(|t| {
            let s = t.cross(&n);
            let (rp, rq) = (s * self.lever_p, s * self.lever_q);
            [-t.x, -t.y, -t.z, rp.x, rp.y, rp.z, t.x, t.y, t.z, rq.x, rq.y, rq.z]
        })
    }

    fn key(&self) -> (u32, u32) {
        (self.p, self.q)
    }
}

/// One column of `Y = L^-1 P U` (a direction of a switched dashpot, scaled by nothing:
/// its weight is in `C`): its nonzero entries, (permuted row, value).
struct Column {
    y: Vec<(u32, f32)>,
}

impl Column {
    /// `y . z`.
    fn dot(&self, z: &[f32]) -> f64 {
        self.y.iter().map(|&(r, v)| f64::from(v) * f64::from(z[r as usize])).sum()
    }
}

/// A dashpot switched since the factorisation, with the sign of its change.
struct Switched {
    term: DashpotTerm,
    /// +1 switched on, -1 switched off.
    sign: f64,
    columns: [Column; 2],
}

/// The dashpots of the factor's matrix and of the current one, and the update between them.
#[derive(Default)]
pub(super) struct DashpotUpdate {
    /// The dashpots of the matrix assembled last, sorted by pair.
    current: Vec<DashpotTerm>,
    /// The dashpots of the factor's matrix, sorted by pair (None: no factor yet).
    factored: Option<Vec<DashpotTerm>>,
    /// The switched dashpots the update carries.
    switched: Vec<Switched>,
    /// Switched dashpots dropped from the update since the factorisation, with their
    /// columns, for when they switch again (the predictor's configuration and the next
    /// step's start often differ in a few contacts' state, back and forth); at most
    /// [`PARKED_MAX`], the oldest dropped first.
    parked: Vec<Switched>,
    /// `S^-1`, two rows per switched dashpot.
    s_inverse: DMatrix<f64>,
    /// A dense copy of one column (building `S`), of the system's size.
    dense: Vec<f32>,
}

impl DashpotUpdate {
    /// The dashpots of the matrix just assembled (any order).
    pub(super) fn set_current(&mut self, mut terms: Vec<DashpotTerm>) {
        terms.sort_unstable_by_key(DashpotTerm::key);
        self.current = terms;
    }

    /// A factorisation of the matrix assembled last: its dashpots are the factor's, and
    /// nothing is switched.
    pub(super) fn factorised(&mut self) {
        self.factored = Some(self.current.clone());
        self.clear();
    }

    /// Nothing switched, nothing parked.
    fn clear(&mut self) {
        self.drop_update();
        self.parked.clear();
    }

    /// The factor alone: no switched dashpots in the update (the parked ones kept).
    fn drop_update(&mut self) {
        self.switched.clear();
        self.s_inverse = DMatrix::zeros(0, 0);
    }

    /// The dashpots switched between the factor's matrix and the current one, with their
    /// signs, in pair order; None when there are more than [`MAX_SWITCHED`].
    fn wanted(&self) -> Option<Vec<(DashpotTerm, f64)>> {
        let factored = self.factored.as_deref().unwrap_or(&[]);
        let current = &self.current;
        let mut want = Vec::new();
        let (mut i, mut j) = (0, 0);
        while i < factored.len() || j < current.len() {
            match (factored.get(i), current.get(j)) {
                (Some(a), Some(b)) if a.key() == b.key() => {
                    if a.gamma != b.gamma {
                        want.push((*a, -1.0));
                        want.push((*b, 1.0));
                    }
                    i += 1;
                    j += 1;
                }
                (Some(a), Some(b)) if a.key() < b.key() => {
                    want.push((*a, -1.0));
                    i += 1;
                }
                (Some(a), None) => {
                    want.push((*a, -1.0));
                    i += 1;
                }
                (_, Some(b)) => {
                    want.push((*b, 1.0));
                    j += 1;
                }
                (None, None) => unreachable!("the loop runs while either list has terms"),
            }
            if want.len() > MAX_SWITCHED {
                return None;
            }
        }
        Some(want)
    }

    /// Bring the update to the current matrix before a solve with the reused factor: keep
    /// the switched dashpots that are still switched (with the geometry they were first
    /// seen at), drop the others, and make the columns `L^-1 P u` of the new ones
    /// (`forward`: the sparse forward pass of a right-hand side given by its nonzeros, with
    /// its work as a fraction of a whole solve; None without a factor that splits, and then
    /// no update). `d` unknowns per particle (6), `dim` in all; `pinned(p)`: particle p's
    /// unknowns are pinned (a fixed particle), and its entries left out. Returns the
    /// forward passes it made and their work, in whole solves with the factor.
    pub(super) fn prepare(
        &mut self,
        d: usize,
        dim: usize,
        pinned: impl Fn(u32) -> bool,
        mut forward: impl FnMut(&[(usize, f64)]) -> Option<(Vec<(u32, f32)>, f64)>,
    ) -> (usize, f64) {
        let Some(want) = self.wanted() else {
            self.drop_update();
            return (0, 0.0);
        };
        let mut old: Vec<Option<Switched>> = std::mem::take(&mut self.switched).into_iter().map(Some).collect();
        let old_len = old.len();
        let (mut passes, mut work) = (0, 0.0);
        let mut kept = 0;
        let same = |s: &Switched, term: &DashpotTerm, sign: f64| s.term.key() == term.key() && s.sign == sign;
        for (term, sign) in want {
            let found = old.iter_mut().find(|s| s.as_ref().is_some_and(|s| same(s, &term, sign)));
            if let Some(s) = found.and_then(Option::take) {
                kept += 1;
                self.switched.push(s);
                continue;
            }
            if let Some(i) = self.parked.iter().position(|s| same(s, &term, sign)) {
                self.switched.push(self.parked.remove(i));
                continue;
            }
            let mut columns = Vec::with_capacity(2);
            for row in term.rows() {
                let particle = |k: usize| if k < 6 { term.p } else { term.q };
                let entries: Vec<(usize, f64)> = row
                    .iter()
                    .enumerate()
                    .filter(|&(k, _)| !pinned(particle(k)))
                    .map(|(k, &v)| (particle(k) as usize * d + k % 6, v))
                    .collect();
                let Some((y, w)) = forward(&entries) else {
                    self.clear();
                    return (passes, work);
                };
                passes += 1;
                work += w;
                columns.push(Column { y });
            }
            let columns: [Column; 2] = columns.try_into().unwrap_or_else(|_| unreachable!("two rows per dashpot"));
            self.switched.push(Switched { term, sign, columns });
        }
        self.parked.extend(old.into_iter().flatten());
        if self.parked.len() > PARKED_MAX {
            self.parked.drain(..self.parked.len() - PARKED_MAX);
        }
        let unchanged = kept == old_len && self.switched.len() == old_len;
        if !unchanged && !self.build_s(dim) {
            self.clear();
        }
        (passes, work)
    }

    /// `S^-1` of the switched dashpots (`dim` unknowns); false when `S` is singular.
    fn build_s(&mut self, dim: usize) -> bool {
        let columns: Vec<(&Column, f64)> =
            self.switched.iter().flat_map(|s| s.columns.iter().map(move |c| (c, 1.0 / (s.sign * s.term.gamma)))).collect();
        let k = columns.len();
        let dense = &mut self.dense;
        dense.clear();
        dense.resize(dim, 0.0);
        let mut s = DMatrix::zeros(k, k);
        for (a, (ca, c_inverse)) in columns.iter().enumerate() {
            ca.y.iter().for_each(|&(r, v)| dense[r as usize] = v);
            for (b, (cb, _)) in columns.iter().enumerate().skip(a) {
                let v = cb.dot(dense);
                s[(a, b)] = v;
                s[(b, a)] = v;
            }
            ca.y.iter().for_each(|&(r, _)| dense[r as usize] = 0.0);
            s[(a, a)] += c_inverse;
        }
        match s.try_inverse() {
            Some(inv) => {
                self.s_inverse = inv;
                true
            }
            None => false,
        }
    }

    /// `z <- z - Y S^-1 Y^T z`, for `z` after the forward pass `L^-1 P` (module docs).
    pub(super) fn apply(&self, z: &mut [f32]) {
        if self.switched.is_empty() {
            return;
        }
        let columns = || self.switched.iter().flat_map(|s| s.columns.iter());
        let t = DVector::from_iterator(2 * self.switched.len(), columns().map(|c| c.dot(z)));
        let s = &self.s_inverse * t;
        for (c, &coef) in columns().zip(s.iter()) {
            for &(r, v) in &c.y {
                z[r as usize] -= (coef * f64::from(v)) as f32;
            }
        }
    }

    /// Switched dashpots the update carries now.
    #[cfg(test)]
    pub(super) fn switched(&self) -> usize {
        self.switched.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::geometry::ContactGeometry;
    use crate::contact::kinematics::{sliding_velocity, PairMotion};
    use nalgebra::Matrix3;

    fn term(p: u32, q: u32, gamma: f64, seed: f64) -> DashpotTerm {
        let n = Vec3::new(0.3 + seed, -0.5, 0.8 - seed).normalize();
        DashpotTerm { p, q, gamma, n, lever_p: 1.0 - 0.01 * seed, lever_q: 1.4 - 0.02 * seed }
    }

    /// `j_1 j_1^T + j_2 j_2^T` is `J^T J` of the sliding velocity of `contact::kinematics`
    /// (Mari et al. 2014, eq. 9): `|J w|^2 = sum_i (j_i . w)^2` for any pair velocities `w`.
    #[test]
    fn rows_span_the_sliding_velocity() {
        let t = term(0, 1, 1.0, 0.1);
        let g = ContactGeometry { n: t.n, r: 2.39, overlap: 0.01, lever_p: t.lever_p, lever_q: t.lever_q, reduced_radius: 0.58 };
        let e = Matrix3::zeros();
        for s in 0..20 {
            let f = |k: usize| ((s * 12 + k) as f64 * 0.7).sin();
            let w: [f64; 12] = std::array::from_fn(f);
            let m = PairMotion {
                du_p: Vec3::new(w[0], w[1], w[2]),
                dw_p: Vec3::new(w[3], w[4], w[5]),
                du_q: Vec3::new(w[6], w[7], w[8]),
                dw_q: Vec3::new(w[9], w[10], w[11]),
                e: &e,
            };
            let vs = sliding_velocity(&g, &m);
            let rows = t.rows();
            let proj: f64 = rows.iter().map(|j| j.iter().zip(&w).map(|(a, b)| a * b).sum::<f64>().powi(2)).sum();
            assert!((proj - vs.norm_squared()).abs() < 1e-12 * (1.0 + vs.norm_squared()), "{proj} against {}", vs.norm_squared());
            // and the normal sliding velocity is zero: the rows lie in the contact plane
            assert!(vs.dot(&t.n).abs() < 1e-12);
        }
    }

    /// A dense SPD matrix with known dashpot terms: with the update between the passes of
    /// its factor, `M^-1 (A + U C U^T)` is the identity (the Woodbury identity), whichever
    /// terms were switched on or off.
    #[test]
    fn the_update_inverts_the_switched_matrix() {
        let (n, d) = (4usize, 6usize);
        let dim = n * d;
        let base = DMatrix::from_fn(dim, dim, |i, j| if i == j { 5.0 + i as f64 * 0.1 } else { 0.3 / (1.0 + (i as f64 - j as f64).abs()) });
        let add = |m: &mut DMatrix<f64>, t: &DashpotTerm, sign: f64| {
            for row in t.rows() {
                let idx: Vec<usize> = (0..12).map(|k| (if k < 6 { t.p } else { t.q }) as usize * d + k % 6).collect();
                for a in 0..12 {
                    for b in 0..12 {
                        m[(idx[a], idx[b])] += sign * t.gamma * row[a] * row[b];
                    }
                }
            }
        };
        let (t01, t12, t23) = (term(0, 1, 2.0, 0.0), term(1, 2, 3.0, 0.2), term(2, 3, 1.5, 0.4));
        // factored: dashpots 0-1 and 1-2; now: 1-2 and 2-3 (0-1 switched off, 2-3 on)
        let mut a = base.clone();
        add(&mut a, &t01, 1.0);
        add(&mut a, &t12, 1.0);
        let mut now = base.clone();
        add(&mut now, &t12, 1.0);
        add(&mut now, &t23, 1.0);
        // the factor A = L L^T (no permutation), the passes in single precision as the
        // solver's
        let l = a.clone().cholesky().unwrap().l();
        let forward = |entries: &[(usize, f64)]| {
            let mut b = DVector::zeros(dim);
            entries.iter().for_each(|&(i, v)| b[i] += v);
            let y = l.solve_lower_triangular(&b).unwrap();
            Some(((0..dim).filter(|&r| y[r] != 0.0).map(|r| (r as u32, y[r] as f32)).collect(), 0.0))
        };
        let mut up = DashpotUpdate::default();
        up.set_current(vec![t12, t01]);
        up.factorised();
        up.set_current(vec![t23, t12]);
        assert_eq!((up.prepare(d, dim, |_| false, forward).0, up.switched()), (4, 2));
        for s in 0..3 {
            let x = DVector::from_fn(dim, |i, _| ((i + 7 * s) as f64).cos());
            let y = l.solve_lower_triangular(&(&now * &x)).unwrap();
            let mut y32: Vec<f32> = y.iter().map(|&v| v as f32).collect();
            up.apply(&mut y32);
            let z = l.transpose().solve_upper_triangular(&DVector::from_iterator(dim, y32.iter().map(|&v| f64::from(v)))).unwrap();
            let err = (z - &x).norm() / x.norm();
            assert!(err < 1e-5, "relative error {err} (single precision: 6e-8 times the condition number)");
        }
        // nothing switched anew: no passes, the same update
        assert_eq!(up.prepare(d, dim, |_| false, forward).0, 0);
        // 0-1 sticks again: only 2-3 is left switched
        up.set_current(vec![t01, t12, t23]);
        assert_eq!((up.prepare(d, dim, |_| false, forward).0, up.switched()), (0, 1));
    }

    /// More switched dashpots than [`MAX_SWITCHED`]: no update (the factor alone).
    #[test]
    fn too_many_switches_leave_the_factor_alone() {
        let mut up = DashpotUpdate::default();
        up.factorised();
        up.set_current((0..=MAX_SWITCHED as u32).map(|i| term(2 * i, 2 * i + 1, 1.0, 0.0)).collect());
        let dim = 6 * (2 * MAX_SWITCHED + 2);
        assert_eq!(up.prepare(6, dim, |_| false, |_| panic!("no pass")).0, 0);
        assert_eq!(up.switched(), 0);
        let mut z = vec![1.0f32; dim];
        up.apply(&mut z);
        assert!(z.iter().all(|&v| v == 1.0));
    }
}
