//! Graph logic of contact networks: union-find clusters, iterative rattler removal
//! and whether a cluster wraps around the periodic (Lees-Edwards) box.
//!
//! - [`UnionFind`]: disjoint sets with path halving and union by size (Tarjan, J. ACM
//!   22, 215 (1975)); [`clusters`] gives the connected components of an edge list.
//! - [`non_rattlers`]: the particles left after repeatedly removing those with fewer
//!   than `k` contacts (a k-core; k = d + 1 for isostatic frictionless rigidity,
//!   4 in 3D and 3 in 2D, as in O'Hern et al., Phys. Rev. E 68, 011306 (2003)).
//! - [`winding`]: percolation of a cluster in a periodic box. The cluster is unwrapped
//!   by walking its bonds breadth first, each bond carrying its minimum-image vector
//!   (with the Lees-Edwards shift already applied, as `SimBox::separation` returns it).
//!   A bond that closes a loop between two already placed particles has a mismatch
//!   `u_i + d_ij - u_j` that is a lattice vector of the sheared periodic lattice,
//!   `(n_x lx + n_y delta, n_y ly, n_z lz)`. The cluster **wraps the gradient
//!   direction** when some loop has `n_y != 0`: it is connected to its own image one
//!   (or more) box heights above, i.e. it is an infinite, system-spanning cluster
//!   along y (the usual criterion for percolation in periodic boxes, e.g.
//!   Livraghi, Hilfer & Mecke, J. Phys. A 54 (2021)); likewise `n_x`, `n_z`.
//!   Because the bond vectors carry the Lees-Edwards shift, a chain that reaches its
//!   own image only through the shifted image above is found, and one that would
//!   close only in an unsheared box is not.

use oobleck_geometry::Vec3;

/// Disjoint sets over `0..n`.
#[derive(Clone, Debug)]
pub struct UnionFind {
    parent: Vec<usize>,
    size: Vec<usize>,
}

impl UnionFind {
    /// `n` singletons.
    pub fn new(n: usize) -> Self {
        UnionFind { parent: (0..n).collect(), size: vec![1; n] }
    }

    /// Representative of the set of `i`.
    pub fn find(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            self.parent[i] = self.parent[self.parent[i]];
            i = self.parent[i];
        }
        i
    }

    /// Merge the sets of `a` and `b`; true when they were distinct.
    pub fn union(&mut self, a: usize, b: usize) -> bool {
        let (mut ra, mut rb) = (self.find(a), self.find(b));
        if ra == rb {
            return false;
        }
        if self.size[ra] < self.size[rb] {
            std::mem::swap(&mut ra, &mut rb);
        }
        self.parent[rb] = ra;
        self.size[ra] += self.size[rb];
        true
    }

    /// Size of the set of `i`.
    pub fn set_size(&mut self, i: usize) -> usize {
        let r = self.find(i);
        self.size[r]
    }
}

/// Connected components of the graph on `0..n` with `edges`, keeping only the nodes
/// that have at least one edge. Each component lists its nodes in increasing order;
/// components are ordered by their smallest node.
pub fn clusters(n: usize, edges: &[(usize, usize)]) -> Vec<Vec<usize>> {
    let mut uf = UnionFind::new(n);
    let mut touched = vec![false; n];
    for &(a, b) in edges {
        uf.union(a, b);
        touched[a] = true;
        touched[b] = true;
    }
    let mut slot = vec![usize::MAX; n];
    let mut out: Vec<Vec<usize>> = Vec::new();
    for i in (0..n).filter(|&i| touched[i]) {
        let r = uf.find(i);
        if slot[r] == usize::MAX {
            slot[r] = out.len();
            out.push(Vec::new());
        }
        out[slot[r]].push(i);
    }
    out
}

/// Which particles remain after repeatedly removing every particle with fewer than
/// `k` edges (and its edges). Self-loops are ignored; parallel edges count each time.
pub fn non_rattlers(n: usize, edges: &[(usize, usize)], k: usize) -> Vec<bool> {
    let mut degree = vec![0usize; n];
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &(a, b) in edges.iter().filter(|(a, b)| a != b) {
        degree[a] += 1;
        degree[b] += 1;
        adj[a].push(b);
        adj[b].push(a);
    }
    let mut alive = vec![true; n];
    let mut stack: Vec<usize> = (0..n).filter(|&i| degree[i] < k).collect();
    for &i in &stack {
        alive[i] = false;
    }
    while let Some(i) = stack.pop() {
        for &j in &adj[i] {
            if alive[j] {
                degree[j] -= 1;
                if degree[j] < k {
                    alive[j] = false;
                    stack.push(j);
                }
            }
        }
    }
    alive
}

/// A bond of a cluster: particles `i`, `j` and the minimum-image vector from i to j.
#[derive(Clone, Copy, Debug)]
pub struct Bond {
    /// First particle.
    pub i: usize,
    /// Second particle.
    pub j: usize,
    /// Minimum-image separation r_j - r_i (Lees-Edwards shift applied), units of a.
    pub d: Vec3,
}

/// Unwrapped coordinates of a cluster and the periodic directions it wraps.
#[derive(Clone, Debug)]
pub struct Winding {
    /// Unwrapped position of each node of the cluster, relative to the first node,
    /// in the order of `nodes` given to [`winding`].
    pub unwrapped: Vec<Vec3>,
    /// Loop image numbers found: the cluster wraps x, y, z when the entry is true.
    pub wraps: [bool; 3],
}

/// Unwrap a connected cluster (`nodes`, and `bonds` between them) and find the
/// periodic directions it wraps (see the module documentation). `edges` are the box
/// edges `[lx, ly, lz]` and `le_offset` its Lees-Edwards offset; nodes not reached
/// from the first one keep the zero vector.
pub fn winding(nodes: &[usize], bonds: &[Bond], edges: [f64; 3], le_offset: f64) -> Winding {
    let mut local = std::collections::HashMap::with_capacity(nodes.len());
    for (k, &n) in nodes.iter().enumerate() {
        local.insert(n, k);
    }
    let mut adj: Vec<Vec<(usize, Vec3)>> = vec![Vec::new(); nodes.len()];
    for b in bonds {
        if let (Some(&a), Some(&c)) = (local.get(&b.i), local.get(&b.j)) {
            adj[a].push((c, b.d));
            adj[c].push((a, -b.d));
        }
    }
    let mut u = vec![Vec3::zeros(); nodes.len()];
    let mut placed = vec![false; nodes.len()];
    let mut wraps = [false; 3];
    let mut queue = std::collections::VecDeque::new();
    if !nodes.is_empty() {
        placed[0] = true;
        queue.push_back(0);
    }
    while let Some(a) = queue.pop_front() {
        for &(c, d) in &adj[a] {
            let target = u[a] + d;
            if !placed[c] {
                placed[c] = true;
                u[c] = target;
                queue.push_back(c);
            } else {
                let mismatch = target - u[c];
                let ny = (mismatch.y / edges[1]).round();
                let rest_x = mismatch.x - ny * le_offset;
                let nx = (rest_x / edges[0]).round();
                let nz = (mismatch.z / edges[2]).round();
                wraps[0] |= nx != 0.0;
                wraps[1] |= ny != 0.0;
                wraps[2] |= nz != 0.0;
            }
        }
    }
    Winding { unwrapped: u, wraps }
}

#[cfg(test)]
mod tests {
    use super::*;
    use oobleck_geometry::SimBox;

    #[test]
    fn union_find_merges_and_counts() {
        let mut uf = UnionFind::new(6);
        assert!(uf.union(0, 1));
        assert!(uf.union(2, 1));
        assert!(!uf.union(0, 2), "already joined");
        assert_eq!(uf.set_size(2), 3);
        assert_eq!(uf.set_size(5), 1);
        assert_ne!(uf.find(3), uf.find(0));
    }

    #[test]
    fn clusters_of_a_hand_built_graph() {
        // two triangles 0-1-2 and 5-6-7 joined to nothing, a pair 3-8, node 4 isolated
        let e = [(0, 1), (1, 2), (2, 0), (5, 6), (6, 7), (8, 3)];
        let c = clusters(9, &e);
        assert_eq!(c, vec![vec![0, 1, 2], vec![3, 8], vec![5, 6, 7]]);
    }

    #[test]
    fn rattlers_are_removed_iteratively() {
        // K5 (every node degree 4) plus a tail 4-5, 5-6: node 6 has 1 contact, node 5
        // has 2; with k = 4 both go and the K5 stays (node 4 keeps 4 after 5 leaves).
        let mut e = Vec::new();
        for a in 0..5 {
            for b in a + 1..5 {
                e.push((a, b));
            }
        }
        e.push((4, 5));
        e.push((5, 6));
        let alive = non_rattlers(8, &e, 4);
        assert_eq!(alive, vec![true, true, true, true, true, false, false, false]);
        // a cascade: a chain of nodes with 3 contacts each collapses completely with k = 4
        let chain = [(0, 1), (1, 2), (2, 3), (0, 2), (1, 3), (0, 3)]; // K4: degree 3 each
        assert!(non_rattlers(4, &chain, 4).iter().all(|a| !a));
        assert!(non_rattlers(4, &chain, 3).iter().all(|a| *a), "K4 is a 3-core");
    }

    fn bonds_of(b: &SimBox, pos: &[Vec3], pairs: &[(usize, usize)]) -> Vec<Bond> {
        pairs.iter().map(|&(i, j)| Bond { i, j, d: b.separation(&pos[i], &pos[j]) }).collect()
    }

    #[test]
    fn vertical_chain_wraps_y_and_an_open_one_does_not() {
        let b = SimBox::new_3d(10.0, 8.0, 10.0);
        // four particles stacked in y at spacing 2 close the loop through the boundary
        let pos: Vec<Vec3> = (0..4).map(|k| Vec3::new(5.0, 1.0 + 2.0 * k as f64, 5.0)).collect();
        let closed = bonds_of(&b, &pos, &[(0, 1), (1, 2), (2, 3), (3, 0)]);
        let w = winding(&[0, 1, 2, 3], &closed, [b.lx, b.ly, b.lz], b.le_offset);
        assert_eq!(w.wraps, [false, true, false]);
        let open = bonds_of(&b, &pos, &[(0, 1), (1, 2), (2, 3)]);
        let w = winding(&[0, 1, 2, 3], &open, [b.lx, b.ly, b.lz], b.le_offset);
        assert_eq!(w.wraps, [false, false, false]);
        assert!((w.unwrapped[3].y - 6.0).abs() < 1e-12);
        // a small ring (a real loop, but no image crossing) does not wrap
        let ring: Vec<Vec3> = vec![Vec3::new(1.0, 1.0, 1.0), Vec3::new(3.0, 1.0, 1.0), Vec3::new(2.0, 2.7, 1.0)];
        let bonds = bonds_of(&b, &ring, &[(0, 1), (1, 2), (2, 0)]);
        assert_eq!(winding(&[0, 1, 2], &bonds, [b.lx, b.ly, b.lz], 0.0).wraps, [false; 3]);
    }

    #[test]
    fn chain_spans_only_through_the_lees_edwards_shifted_image() {
        // A tilted chain: each step (+1, +2) in (x, y); after 4 steps (ly = 8) it arrives
        // at x + 4, which is the image of the start only when the image above is shifted
        // by le_offset = 4 (one box height up, 4 along x). In an unsheared box, the
        // last and first particles are 4 apart in x and not in contact.
        let mut b = SimBox::new_3d(12.0, 8.0, 10.0);
        let pos: Vec<Vec3> = (0..4).map(|k| Vec3::new(2.0 + k as f64, 1.0 + 2.0 * k as f64, 5.0)).collect();
        let contact = |b: &SimBox, i: usize, j: usize| b.separation(&pos[i], &pos[j]).norm() < 2.3;
        b.le_offset = 4.0;
        assert!(contact(&b, 3, 0), "closing contact through the shifted image");
        let w = winding(&[0, 1, 2, 3], &bonds_of(&b, &pos, &[(0, 1), (1, 2), (2, 3), (3, 0)]), [b.lx, b.ly, b.lz], b.le_offset);
        assert_eq!(w.wraps, [false, true, false]);
        b.le_offset = 0.0;
        assert!(!contact(&b, 3, 0), "no such contact without the shift");
        let w = winding(&[0, 1, 2, 3], &bonds_of(&b, &pos, &[(0, 1), (1, 2), (2, 3)]), [b.lx, b.ly, b.lz], 0.0);
        assert_eq!(w.wraps, [false, false, false]);
    }
}
