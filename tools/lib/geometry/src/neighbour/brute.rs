//! O(N^2) reference pair search: every unordered pair, minimum image, same criterion
//! as the cell list. Used to test the cell list; too slow for production.

use super::within;
use crate::SimBox;
use crate::Vec3;

/// All pairs `(i, j)` with `i < j` whose minimum-image centre distance is below
/// `cutoff(i, j)` (units of a), sorted lexicographically.
pub fn brute_force_pairs(simbox: &SimBox, positions: &[Vec3], cutoff: impl Fn(usize, usize) -> f64) -> Vec<(usize, usize)> {
    let mut pairs = Vec::new();
    for i in 0..positions.len() {
        for j in i + 1..positions.len() {
            let d = simbox.separation(&positions[i], &positions[j]);
            if within(&d, cutoff(i, j)).is_some() {
                pairs.push((i, j));
            }
        }
    }
    pairs
}
