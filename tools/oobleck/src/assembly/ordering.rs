//! Fill-reducing orderings of the particle graph for the sparse Cholesky factorisation.
//!
//! - [`FillOrdering::Metis`]: nested dissection (Karypis & Kumar, SIAM J. Sci. Comput. 20,
//!   359 (1998)) by METIS `METIS_NodeND`; the default: on the 3D neighbour graphs of dense
//!   suspensions it gives less fill than minimum degree (measured in BENCHMARKS.md).
//! - [`FillOrdering::Amd`]: approximate minimum degree (Amestoy, Davis & Duff, SIAM J.
//!   Matrix Anal. Appl. 17, 886 (1996)), faer's implementation.
//!
//! Both order the `N`-particle graph; the caller expands the permutation to the `d`
//! unknowns of each particle. Permutations follow faer's convention: `fwd[new] = old`,
//! `inv[old] = new`. Both orderings are deterministic, also with several threads in one
//! process: METIS seeds a random number generator that is global to the process at the
//! start of each call, so concurrent calls would draw from each other's stream (the
//! orderings, and with them the Brownian noise drawn through the factor, then depended on
//! thread timing); every METIS call here holds `METIS_LOCK` (a process-wide mutex).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::amd;
use faer::sparse::SymbolicSparseColMatRef;
use serde::{Deserialize, Serialize};

/// Held for the whole of every METIS call (module docs).
static METIS_LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Which fill-reducing ordering to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FillOrdering {
    /// METIS nested dissection.
    Metis,
    /// Approximate minimum degree.
    Amd,
}

/// Order the graph given by its upper triangle (with diagonal) in CSC: `(col_ptr, row_idx)`.
/// Returns `(fwd, inv)`, or an error message.
pub fn order(kind: FillOrdering, n: usize, col_ptr: &[u32], row_idx: &[u32]) -> Result<(Vec<u32>, Vec<u32>), String> {
    match kind {
        FillOrdering::Amd => amd_order(n, col_ptr, row_idx),
        FillOrdering::Metis => metis_order(n, col_ptr, row_idx),
    }
}

fn amd_order(n: usize, col_ptr: &[u32], row_idx: &[u32]) -> Result<(Vec<u32>, Vec<u32>), String> {
    let mut fwd = vec![0u32; n];
    let mut inv = vec![0u32; n];
    let g = SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx);
    let mut mem = MemBuffer::new(amd::order_scratch::<u32>(n, row_idx.len()));
    amd::order(&mut fwd, &mut inv, g, amd::Control::default(), MemStack::new(&mut mem))
        .map_err(|e| format!("AMD ordering failed: {e:?}"))?;
    Ok((fwd, inv))
}

/// The full symmetric adjacency (no self loops) of a graph given by its upper triangle
/// in CSC, in METIS's CSR form `(xadj, adjncy)`.
fn metis_adjacency(n: usize, col_ptr: &[u32], row_idx: &[u32]) -> (Vec<i32>, Vec<i32>) {
    let mut degree = vec![0i32; n];
    for j in 0..n {
        for &i in &row_idx[col_ptr[j] as usize..col_ptr[j + 1] as usize] {
            if i as usize != j {
                degree[i as usize] += 1;
                degree[j] += 1;
            }
        }
    }
    let mut xadj = vec![0i32; n + 1];
    for i in 0..n {
        xadj[i + 1] = xadj[i] + degree[i];
    }
    let mut fill = xadj[..n].to_vec();
    let mut adjncy = vec![0i32; xadj[n] as usize];
    for j in 0..n {
        for &i in &row_idx[col_ptr[j] as usize..col_ptr[j + 1] as usize] {
            let i = i as usize;
            if i != j {
                adjncy[fill[i] as usize] = j as i32;
                fill[i] += 1;
                adjncy[fill[j] as usize] = i as i32;
                fill[j] += 1;
            }
        }
    }
    (xadj, adjncy)
}

/// Split a graph of `n` nodes with weighted edges `(i, j, w)` into `parts` parts of nearly
/// equal size and least total weight of cut edges: METIS `METIS_PartGraphKway` (Karypis &
/// Kumar 1998, as above). Weights are positive integers. Returns the part of each node;
/// deterministic.
pub fn partition(n: usize, edges: &[(u32, u32, i32)], parts: usize) -> Result<Vec<u32>, String> {
    if parts <= 1 || n <= parts {
        return Ok((0..n as u32).map(|i| if parts <= 1 { 0 } else { i }).collect());
    }
    let mut degree = vec![0i32; n];
    for &(i, j, _) in edges {
        degree[i as usize] += 1;
        degree[j as usize] += 1;
    }
    let mut xadj = vec![0i32; n + 1];
    for i in 0..n {
        xadj[i + 1] = xadj[i] + degree[i];
    }
    let mut fill = xadj[..n].to_vec();
    let mut adjncy = vec![0i32; xadj[n] as usize];
    let mut adjwgt = vec![0i32; xadj[n] as usize];
    for &(i, j, w) in edges {
        for (a, b) in [(i as usize, j), (j as usize, i)] {
            adjncy[fill[a] as usize] = b as i32;
            adjwgt[fill[a] as usize] = w;
            fill[a] += 1;
        }
    }
    let mut nv = n as i32;
    let mut ncon = 1i32;
    let mut nparts = parts as i32;
    let mut options = [0i32; metis_sys::METIS_NOPTIONS as usize];
    let mut objval = 0i32;
    let mut part = vec![0i32; n];
    let _metis = METIS_LOCK.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    // SAFETY: array lengths as METIS_PartGraphKway documents (xadj n+1, adjncy and adjwgt
    // xadj[n], part n, options METIS_NOPTIONS); null for the optional node weights and
    // part fractions; all live for the call.
    let status = unsafe {
        metis_sys::METIS_SetDefaultOptions(options.as_mut_ptr());
        options[metis_sys::moptions_et_METIS_OPTION_SEED as usize] = 1;
        metis_sys::METIS_PartGraphKway(
            &mut nv,
            &mut ncon,
            xadj.as_mut_ptr(),
            adjncy.as_mut_ptr(),
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            adjwgt.as_mut_ptr(),
            &mut nparts,
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            options.as_mut_ptr(),
            &mut objval,
            part.as_mut_ptr(),
        )
    };
    if status != metis_sys::rstatus_et_METIS_OK {
        return Err(format!("METIS_PartGraphKway failed with status {status}"));
    }
    Ok(part.into_iter().map(|p| p as u32).collect())
}

fn metis_order(n: usize, col_ptr: &[u32], row_idx: &[u32]) -> Result<(Vec<u32>, Vec<u32>), String> {
    let (mut xadj, mut adjncy) = metis_adjacency(n, col_ptr, row_idx);
    if xadj[n] == 0 {
        // no edges: any order is optimal
        let id: Vec<u32> = (0..n as u32).collect();
        return Ok((id.clone(), id));
    }
    let mut nv = n as i32;
    let mut options = [0i32; metis_sys::METIS_NOPTIONS as usize];
    let mut perm = vec![0i32; n];
    let mut iperm = vec![0i32; n];
    let _metis = METIS_LOCK.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    // SAFETY: the arrays have the lengths METIS_NodeND documents (xadj n+1, adjncy xadj[n],
    // perm and iperm n, options METIS_NOPTIONS), all valid for the duration of the calls.
    let status = unsafe {
        metis_sys::METIS_SetDefaultOptions(options.as_mut_ptr());
        metis_sys::METIS_NodeND(
            &mut nv,
            xadj.as_mut_ptr(),
            adjncy.as_mut_ptr(),
            std::ptr::null_mut(),
            options.as_mut_ptr(),
            perm.as_mut_ptr(),
            iperm.as_mut_ptr(),
        )
    };
    if status != metis_sys::rstatus_et_METIS_OK {
        return Err(format!("METIS_NodeND failed with status {status}"));
    }
    // METIS: row i of the permuted matrix is row perm[i] of the original, i.e. perm = fwd.
    Ok((perm.into_iter().map(|x| x as u32).collect(), iperm.into_iter().map(|x| x as u32).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The upper triangle with diagonal (compressed columns) of the graph of an
    /// `m x m x planes` grid: each node joined to its `-x`, `-y` and `-z` neighbours, and
    /// to its `-x-y` one when `diagonal`. Returns the node count, column pointers, rows.
    fn grid_graph(m: usize, planes: usize, diagonal: bool) -> (usize, Vec<u32>, Vec<u32>) {
        let n = m * m * planes;
        let mut cp = vec![0u32];
        let mut ri = Vec::new();
        for j in 0..n {
            let (x, y, z) = (j % m, (j / m) % m, j / (m * m));
            let mut rows = vec![j as u32];
            if x > 0 {
                rows.push((j - 1) as u32);
            }
            if y > 0 {
                rows.push((j - m) as u32);
            }
            if z > 0 {
                rows.push((j - m * m) as u32);
            }
            if diagonal && x > 0 && y > 0 {
                rows.push((j - m - 1) as u32);
            }
            rows.sort();
            ri.extend(rows);
            cp.push(ri.len() as u32);
        }
        (n, cp, ri)
    }

    /// Determinism across threads: orderings computed by several threads at once equal the
    /// ordering computed alone (METIS's random state is global to the process; without
    /// `METIS_LOCK` concurrent calls draw from each other's stream).
    #[test]
    fn metis_orderings_from_concurrent_threads_are_the_sequential_one() {
        // a 3D grid graph with diagonals in the x-y planes
        let m = 9;
        let (n, cp, ri) = grid_graph(m, m, true);
        let alone = order(FillOrdering::Metis, n, &cp, &ri).unwrap();
        std::thread::scope(|scope| {
            let handles: Vec<_> = (0..4)
                .map(|_| scope.spawn(|| (0..8).map(|_| order(FillOrdering::Metis, n, &cp, &ri).unwrap()).collect::<Vec<_>>()))
                .collect();
            for h in handles {
                for o in h.join().unwrap() {
                    assert_eq!(o, alone, "a concurrent METIS ordering differs from the sequential one");
                }
            }
        });
    }

    #[test]
    fn both_orderings_are_permutations() {
        let (n, cp, ri) = grid_graph(12, 1, false);
        for kind in [FillOrdering::Amd, FillOrdering::Metis] {
            let (fwd, inv) = order(kind, n, &cp, &ri).unwrap();
            let mut seen = vec![false; n];
            for (new, &old) in fwd.iter().enumerate() {
                assert!(!seen[old as usize]);
                seen[old as usize] = true;
                assert_eq!(inv[old as usize] as usize, new);
            }
        }
    }
}
