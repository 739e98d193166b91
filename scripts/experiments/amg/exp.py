"""Smoothed-aggregation AMG (pyamg) as the CG preconditioner of a dumped resistance system:
levels, operator complexity, CG iterations from the run's warm start to 1e-4 and from zero
to 1e-8, and the mean residual reduction per iteration.  Usage: python3 exp.py DUMP"""
import sys
import time
import numpy as np
import scipy.sparse.linalg as spl
import pyamg
from load import load, rigid_modes

A, b, x0, pos, edges, d = load(sys.argv[1])
n = A.shape[0] // d
print('particles', n, 'nnz', A.nnz, flush=True)


def cg(M, x, tol):
    res = [np.linalg.norm(b - A @ x) / np.linalg.norm(b)]
    spl.cg(A, b, x0=x.copy(), rtol=tol, maxiter=500, M=M, callback=lambda xk: res.append(np.linalg.norm(b - A @ xk) / np.linalg.norm(b)))
    factor = (res[-1] / res[0]) ** (1 / (len(res) - 1)) if len(res) > 1 else 0
    return res[0], len(res) - 1, factor


B = rigid_modes(pos, d)
for name, BB in [('translations', B[:, :3]), ('rigid', B)]:
    for theta in [0.0, 0.1, 0.25]:
        t = time.time()
        ml = pyamg.smoothed_aggregation_solver(A.tobsr(blocksize=(d, d)), B=BB, strength=('symmetric', {'theta': theta}), max_coarse=500,
                                               presmoother=('block_gauss_seidel', {'sweep': 'symmetric'}), postsmoother=('block_gauss_seidel', {'sweep': 'symmetric'}))
        setup = time.time() - t
        M = ml.aspreconditioner(cycle='V')
        r0, it, _ = cg(M, x0, 1e-4)
        _, itz, factor = cg(M, np.zeros(n * d), 1e-8)
        print(f'{name} theta {theta}: levels {len(ml.levels)}, operator complexity {ml.operator_complexity():.2f}, setup {setup:.1f} s | '
              f'warm start: residual {r0:.1e}, {it} iterations to 1e-4 | from zero: {itz} iterations to 1e-8, {factor:.3f} per iteration', flush=True)
