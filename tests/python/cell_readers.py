"""Open the frames of a run in a deforming periodic cell (planar extension in a
Kraynik-Reinelt cell, or a mixed flow in its generalised Kraynik-Reinelt cell) with h5py
and MDAnalysis, and its GSD export with `gsd` and OVITO's Python module; check the cell
each reader sees and the positions against the run's own unwrapped trajectory.

The cell of every frame is exp(G s) A0, with A0 the cell at strain 0 (the first frame), G
the flow's velocity gradient per unit strain and s the strain since the last remap (the
strain modulo the flow's period); docs/model.md, "Flows".

usage: cell_readers.py RUN_DIR GSD_FILE FLOW    (FLOW: extension, or mixed:LAMBDA)
"""
import math
import sys

import gsd.hoomd
import h5py
import numpy as np
from MDAnalysis.coordinates.H5MD import H5MDReader
from ovito.io import import_file

run, gsd_path, flow = sys.argv[1:4]
if flow == "extension":
    # G = (e_x e_x - e_y e_y)/2; period: Hencky strain ln((3 + sqrt 5)/2)
    period = 2 * math.log((3 + math.sqrt(5)) / 2)

    def stretch(s):
        return np.diag([math.exp(s / 2), math.exp(-s / 2), 1.0])

else:
    # G = (e_x e_y + lambda e_y e_x)/(1 + lambda), G^2 = eps^2 I in the x-y plane;
    # exp(G s) = cosh(eps s) I + sinh(eps s) G/eps; period: cosh(eps s_p) = 2
    lam = float(flow.split(":")[1])
    eps = math.sqrt(lam) / (1 + lam)
    g = np.array([[0, 1 / (1 + lam), 0], [lam / (1 + lam), 0, 0], [0, 0, 0]])
    period = math.acosh(2) / eps

    def stretch(s):
        m = math.cosh(eps * s) * np.eye(3) + math.sinh(eps * s) * g / eps
        m[2, 2] = 1.0
        return m


with h5py.File(f"{run}/frames.h5", "r") as f:
    edges = f["particles/all/box/edges/value"][()]
    positions = f["particles/all/position/value"][()]
    images = f["particles/all/image/value"][()].astype(float)
    strain = f["observables/strain/value"][()]
unwrapped = positions + np.einsum("fnk,fkd->fnd", images, edges)
frames, n = positions.shape[:2]
assert strain[0] == 0.0, "the first frame is the undeformed cell"
a0 = edges[0]
size = min(np.linalg.norm(a0[0]), np.linalg.norm(a0[1]))
if flow == "extension":
    # the Kraynik-Reinelt reference cell: a square of side l rotated by -theta
    theta = math.atan((math.sqrt(5) - 1) / 2)
    l = math.sqrt(abs(a0[0][0] * a0[1][1] - a0[0][1] * a0[1][0]))
    assert np.allclose(a0[0], [l * math.cos(theta), -l * math.sin(theta), 0], atol=1e-6 * l), a0
for k in range(frames):
    want = a0 @ stretch(math.fmod(strain[k], period)).T
    assert np.allclose(edges[k], want, atol=1e-6 * size), (k, edges[k], want)
    # every position inside the cell
    a1, a2 = edges[k][0], edges[k][1]
    frac = np.linalg.solve(np.array([a1[:2], a2[:2]]).T, positions[k][:, :2].T).T
    assert np.all(frac >= -1e-9) and np.all(frac < 1 + 1e-9), k
assert strain[-1] > period, "the run crosses a remap"
# unwrapped trajectories are continuous: between frames particles move by the flow, not by cells
for k in range(1, frames):
    affine = unwrapped[k - 1] @ stretch(strain[k] - strain[k - 1]).T
    assert np.max(np.linalg.norm(unwrapped[k] - affine, axis=1)) < 0.5 * size, k

# MDAnalysis reads the triclinic cell as lengths and angles
for k, ts in enumerate(H5MDReader(f"{run}/frames.h5", convert_units=False)):
    a1, a2, a3 = edges[k]
    lengths, angles = ts.dimensions[:3], ts.dimensions[3:]
    assert np.allclose(lengths, [np.linalg.norm(a1), np.linalg.norm(a2), np.linalg.norm(a3)], rtol=1e-5), (k, lengths)
    gamma = math.degrees(math.acos(np.dot(a1, a2) / np.linalg.norm(a1) / np.linalg.norm(a2)))
    assert math.isclose(angles[2], gamma, abs_tol=1e-3), (k, angles, gamma)

gsd_images = []
with gsd.hoomd.open(gsd_path) as traj:
    assert len(traj) == frames
    for k, fr in enumerate(traj):
        lx, ly, lz, xy, xz, yz = fr.configuration.box
        a1, a2, a3 = edges[k]
        phi = fr.log["configuration/frame_rotation"][0]
        q = np.array([[math.cos(phi), -math.sin(phi), 0], [math.sin(phi), math.cos(phi), 0], [0, 0, 1]])
        # the rotated cell is the GSD box: a1 along x
        cell = np.array([[lx, 0, 0], [xy * ly, ly, 0], [0, 0, lz]])
        assert np.allclose(q @ a1, cell[0], atol=1e-4) and np.allclose(q @ a2, cell[1], atol=1e-4), k
        centre = 0.5 * (a1 + a2 + a3)
        gsd_unwrapped = fr.particles.position + fr.particles.image @ cell
        assert np.allclose(gsd_unwrapped, (unwrapped[k] - centre) @ q.T, atol=1e-3), k
        gsd_images.append(fr.particles.image.copy())

pipeline = import_file(gsd_path)
assert pipeline.source.num_frames == frames
for k in range(frames):
    d = pipeline.compute(k)
    cell = d.cell[...]
    rel = np.linalg.solve(cell[:, :3], (d.particles.positions - cell[:, 3]).T).T
    assert np.all(rel > -1e-5) and np.all(rel < 1 + 1e-5), k
    assert np.array_equal(d.particles["Periodic Image"], gsd_images[k]), "OVITO reads particles/image"
print(f"ok {n} particles, {frames} frames, final strain {strain[-1]:.3f}")
