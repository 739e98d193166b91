//! How many spheres of each species: the counts `n_k` (summing to `N`) whose solid
//! volume shares `s_k = n_k v_k / sum_l n_l v_l` (`v_k` the volume of one sphere of
//! species k, area in 2D) are closest to the requested shares `t_k` in the sense
//!
//! > minimise `max_k |s_k - t_k|` over `n_k >= 0`, `sum_k n_k = N`;
//! > ties go to the lexicographically smallest `(n_0, n_1, ...)`.
//!
//! One or two species: exact, by scanning every `n_0` in `0..=N`. Three or more:
//! the minimum over every composition whose first `K - 1` counts lie within
//! [`COUNT_WINDOW`] of the real-valued ideal counts `N (t_k / v_k) / sum_l (t_l / v_l)`
//! (the last count takes the remainder); the ideal composition has zero error, so
//! the optimum lies next to it.

use crate::spec::Species;
use oobleck_geometry::Dim;

/// Half-width of the search window around the ideal counts for three or more species.
pub const COUNT_WINDOW: i64 = 2;

/// Measure (volume in 3D, cross-section area in 2D) of one sphere of radius `a`, up to a
/// constant factor that cancels in the shares.
fn unit_measure(a: f64, dim: Dim) -> f64 {
    match dim {
        Dim::Three => a * a * a,
        Dim::Two => a * a,
    }
}

/// Solid volume (area) shares of each species for the given counts.
pub fn achieved_shares(counts: &[usize], species: &[Species], dim: Dim) -> Vec<f64> {
    let parts: Vec<f64> = counts.iter().zip(species).map(|(&n, s)| n as f64 * unit_measure(s.radius, dim)).collect();
    let total: f64 = parts.iter().sum();
    parts.iter().map(|p| if total > 0.0 { p / total } else { 0.0 }).collect()
}

/// Largest absolute share error `max_k |s_k - t_k|` of the given counts.
pub fn share_error(counts: &[usize], species: &[Species], dim: Dim) -> f64 {
    achieved_shares(counts, species, dim).iter().zip(species).map(|(s, sp)| (s - sp.volume_share).abs()).fold(0.0, f64::max)
}

/// Counts of each species following the rule of the module doc. `species` must be valid.
pub fn species_counts(n: usize, species: &[Species], dim: Dim) -> Vec<usize> {
    match species.len() {
        0 => Vec::new(),
        1 => vec![n],
        2 => {
            let mut best = (f64::INFINITY, 0);
            for n0 in 0..=n {
                let e = share_error(&[n0, n - n0], species, dim);
                if e < best.0 {
                    best = (e, n0);
                }
            }
            vec![best.1, n - best.1]
        }
        _ => windowed_counts(n, species, dim),
    }
}

fn windowed_counts(n: usize, species: &[Species], dim: Dim) -> Vec<usize> {
    let k = species.len();
    let weights: Vec<f64> = species.iter().map(|s| s.volume_share / unit_measure(s.radius, dim)).collect();
    let wsum: f64 = weights.iter().sum();
    let ideal: Vec<i64> = weights.iter().map(|w| (n as f64 * w / wsum).floor() as i64).collect();
    let width = (2 * COUNT_WINDOW + 1) as usize;
    let mut best: (f64, Vec<usize>) = (f64::INFINITY, Vec::new());
    let mut counts = vec![0usize; k];
    let combos = width.pow((k - 1) as u32);
    'combo: for code in 0..combos {
        let mut rest = code;
        let mut used: i64 = 0;
        for s in 0..k - 1 {
            let c = ideal[s] - COUNT_WINDOW + (rest % width) as i64;
            rest /= width;
            if c < 0 {
                continue 'combo;
            }
            counts[s] = c as usize;
            used += c;
        }
        let last = n as i64 - used;
        if last < 0 {
            continue;
        }
        counts[k - 1] = last as usize;
        let e = share_error(&counts, species, dim);
        if e < best.0 || (e == best.0 && counts < best.1) {
            best = (e, counts.clone());
        }
    }
    best.1
}
