"""Open a GSD export with the `gsd` package and with OVITO's Python module, and check what
they see against the run's own frames (h5py) and interactions (pyarrow).

usage: gsd_ovito.py RUN_DIR GSD_FILE UNITS
"""
import math
import sys
import tomllib

import gsd.hoomd
import h5py
import numpy as np
import pyarrow.parquet as pq
from ovito.io import import_file

run, gsd_path, units = sys.argv[1:4]
with h5py.File(f"{run}/frames.h5", "r") as f:
    radius = f["particles/all/radius"][()]
    edges = f["particles/all/box/edges/value"][()]
    steps = f["particles/all/position/step"][()]
    positions = f["particles/all/position/value"][()]
    unwrapped = positions + np.einsum("fnk,fkd->fnd", f["particles/all/image/value"][()].astype(float), edges)
t = pq.read_table(f"{run}/interactions.parquet").to_pydict()
contacts = {}  # frame -> {(i, j): f_contact_normal}
for k, i, j, s, fn in zip(t["frame"], t["i"], t["j"], t["contact_state"], t["f_contact_normal"]):
    if s > 0:
        contacts.setdefault(k, {})[(i, j)] = fn
n, frames = len(radius), len(steps)


def lattice_ok(lx, ly, tilt, offset):
    """The cell is the Lees-Edwards lattice (tilt = offset mod lx) and tilted by at most half a box."""
    return -lx / 2 - 1e-4 <= tilt < lx / 2 + 1e-4 and abs(math.remainder(tilt - offset, lx)) < 1e-4 * lx


no_contacts_seen = 0
gsd_images = []
with gsd.hoomd.open(gsd_path) as traj:
    assert len(traj) == frames
    for k, fr in enumerate(traj):
        assert fr.configuration.step == steps[k]
        assert fr.particles.N == n
        assert np.allclose(fr.particles.diameter / 2, radius, rtol=1e-6)
        lx, ly, lz, xy, xz, yz = fr.configuration.box
        assert math.isclose(lx, edges[k, 0, 0], rel_tol=1e-6) and math.isclose(ly, edges[k, 1, 1], rel_tol=1e-6)
        assert xz == 0 and yz == 0
        assert lattice_ok(lx, ly, xy * ly, edges[k, 1, 0]), (k, xy * ly, edges[k, 1, 0])
        # particles/image: position + image . cell is the unwrapped position less (lx, ly, lz)/2
        cell = np.array([[lx, 0, 0], [xy * ly, ly, 0], [0, 0, lz]])
        gsd_unwrapped = fr.particles.position + fr.particles.image @ cell
        assert np.allclose(gsd_unwrapped, unwrapped[k] - 0.5 * np.array([lx, ly, lz]), atol=1e-3), k
        gsd_images.append(fr.particles.image.copy())
        expected = contacts.get(k, {})
        assert fr.bonds.N == len(expected), (k, fr.bonds.N, len(expected))
        if fr.bonds.N == 0:
            no_contacts_seen += 1
            continue
        fn = fr.log["bonds/force_normal"]
        for (i, j), f in zip(fr.bonds.group, fn):
            assert math.isclose(f, expected[(int(i), int(j))], rel_tol=1e-6, abs_tol=1e-6)
assert no_contacts_seen > 0, "the run has a frame without contacts (its first, from a packing without overlaps)"
assert len(contacts) > 0, "and frames with contacts"

pipeline = import_file(gsd_path)
assert pipeline.source.num_frames == frames
for k in range(frames):
    d = pipeline.compute(k)
    assert d.particles.count == n
    assert np.allclose(d.particles["Radius"], radius, rtol=1e-6)
    cell = d.cell[...]  # columns: a, b, c, origin
    lx, ly, lz = cell[0, 0], cell[1, 1], cell[2, 2]
    assert cell[1, 0] == cell[2, 0] == cell[2, 1] == cell[0, 2] == cell[1, 2] == 0
    assert lattice_ok(lx, ly, cell[0, 1], edges[k, 1, 0])
    # every particle inside the tilted cell, and an image of its position in frames.h5
    rel = np.linalg.solve(cell[:, :3], (d.particles.positions - cell[:, 3]).T).T
    assert np.all(rel > -1e-5) and np.all(rel < 1 + 1e-5)
    # (the export centres the primary box on 0: r - (lx, ly, lz)/2, moved by lattice vectors)
    sep = d.particles.positions + 0.5 * np.array([lx, ly, lz]) - positions[k]
    frac = np.linalg.solve(cell[:, :3], sep.T).T
    assert np.allclose(frac, np.round(frac), atol=1e-4), "positions differ from the run's by lattice vectors only"
    assert np.array_equal(d.particles["Periodic Image"], gsd_images[k]), "OVITO reads particles/image"
    bonds = d.particles.bonds
    nb = 0 if bonds is None else bonds.count
    assert nb == len(contacts.get(k, {}))
    if nb:
        fn = bonds["force_normal"]
        for (i, j), f in zip(bonds.topology, fn):
            assert math.isclose(f, contacts[k][(int(i), int(j))], rel_tol=1e-6, abs_tol=1e-6)

side = tomllib.load(open(gsd_path + ".provenance.toml", "rb"))
params = tomllib.loads(side["oobleck.parameters"])
assert params["units"] == units, params
print(f"ok {n} particles, {frames} frames, {sum(map(len, contacts.values()))} contact bonds, units {units}")
