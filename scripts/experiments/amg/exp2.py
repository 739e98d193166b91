"""Block Jacobi over geometric subdomains (cubes of about 250 particles, exact sparse LU of
each) as the CG preconditioner of a dumped resistance system, alone and with a coarse
correction from the first level of smoothed aggregation (additive, and symmetric
multiplicative: coarse, subdomains, coarse).  Usage: python3 exp2.py DUMP"""
import sys
import numpy as np
import scipy.sparse.linalg as spl
import pyamg
from load import load, rigid_modes

A, b, x0, pos, edges, d = load(sys.argv[1])
n = A.shape[0] // d
A = A.tocsr()
m = max(1, round((n / 250) ** (1 / 3)))
cell = np.floor(np.mod(pos, edges) / (edges / m)).astype(int).clip(0, m - 1)
part = (cell[:, 0] * m + cell[:, 1]) * m + cell[:, 2]
idx = [np.concatenate([np.arange(i * d, i * d + d) for i in np.where(part == k)[0]]) for k in range(m ** 3)]
lus = [spl.splu(A[ix][:, ix].tocsc()) for ix in idx]


def block_jacobi(r):
    z = np.zeros_like(r)
    for ix, lu in zip(idx, lus):
        z[ix] = lu.solve(r[ix])
    return z


def run(apply, name):
    x = np.zeros(n * d)
    res = [1.0]
    M = spl.LinearOperator(A.shape, apply)
    spl.cg(A, b, x0=x, rtol=1e-8, maxiter=1000, M=M, callback=lambda xk: res.append(np.linalg.norm(b - A @ xk) / np.linalg.norm(b)))
    print(f'{name}: {len(res) - 1} iterations to 1e-8, {(res[-1] / res[0]) ** (1 / (len(res) - 1)):.3f} per iteration', flush=True)


print(f'{m ** 3} subdomains of about {n // m ** 3} particles')
run(block_jacobi, 'block Jacobi over subdomains')
ml = pyamg.smoothed_aggregation_solver(A.tobsr(blocksize=(d, d)), B=rigid_modes(pos, d), strength=('symmetric', {'theta': 0.0}), max_coarse=500)
P = ml.levels[0].P.tocsr()
coarse = spl.splu((P.T @ A @ P).tocsc())
print('coarse space', P.shape[1])


def two_level(r):
    z = P @ coarse.solve(P.T @ r)
    z = z + block_jacobi(r - A @ z)
    return z + P @ coarse.solve(P.T @ (r - A @ z))


run(two_level, 'subdomains + coarse, multiplicative')
run(lambda r: block_jacobi(r) + P @ coarse.solve(P.T @ r), 'subdomains + coarse, additive')
