"""Read a linear system dumped by dump-system.patch: the resistance matrix R (6 x 6 blocks
per particle and per interacting pair), the right-hand side b, the CG warm start x0 of
that solve, and the particle positions and box edges (units of a)."""
import numpy as np
import scipy.sparse as sp


def load(path):
    a = np.fromfile(path + '.sys', dtype='<f8')
    n, d, npairs = int(a[0]), int(a[1]), int(a[2])
    o = 3
    diag = a[o:o + n * d * d].reshape(n, d, d)
    o += n * d * d
    pairs = a[o:o + npairs * (2 + d * d)].reshape(npairs, 2 + d * d)
    o += npairs * (2 + d * d)
    rhs = a[o:o + n * d]
    o += n * d
    x0 = a[o:o + n * d]
    o += n * d
    assert o == len(a), "not a complete dump"
    p, q = pairs[:, 0].astype(int), pairs[:, 1].astype(int)
    blk = pairs[:, 2:].reshape(npairs, d, d)
    # block (row particle, column particle, d x d values): diagonal, pq and its transpose qp
    rows = np.concatenate([np.arange(n), p, q])
    cols = np.concatenate([np.arange(n), q, p])
    data = np.concatenate([diag, blk, blk.transpose(0, 2, 1)])
    r = rows[:, None, None] * d + np.arange(d)[None, :, None] + 0 * np.arange(d)[None, None, :]
    c = cols[:, None, None] * d + np.arange(d)[None, None, :] + 0 * np.arange(d)[None, :, None]
    A = sp.csr_matrix((data.ravel(), (r.ravel(), c.ravel())), shape=(n * d, n * d))
    pos = np.fromfile(path + '.pos', dtype='<f8')
    edges, pos = pos[-3:], pos[:-3].reshape(n, 3)
    return A, rhs, x0, pos, edges, d


def rigid_modes(pos, d):
    """Per particle: the 3 translations and the 3 rigid rotations about the origin
    (u = Omega x r, omega = Omega), the near-null space of the pair resistances."""
    n = len(pos)
    B = np.zeros((n * d, 6))
    for i in range(n):
        B[i * d:i * d + 3, :3] = np.eye(3)
        for k in range(3):
            e = np.zeros(3)
            e[k] = 1
            B[i * d:i * d + 3, 3 + k] = np.cross(e, pos[i])
            B[i * d + 3 + k, 3 + k] = 1
    return B
