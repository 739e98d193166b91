"""Open a run's H5MD files with the readers people use (h5py, pyh5md, MDAnalysis) and
check what they see against facts of the run, not against oobleck's own reader.

usage: h5md_readers.py RUN_DIR PACKING UNITS TIME_UNIT VELOCITY_UNIT

RUN_DIR holds frames.h5 and final.h5 of an oobleck-shear run from PACKING; UNITS is the
scene's control.units, TIME_UNIT and VELOCITY_UNIT the unit names expected for it.
"""
import math
import sys

import h5py
import numpy as np
import pyh5md
from MDAnalysis.coordinates.H5MD import H5MDReader

run, packing, units, time_unit, velocity_unit = sys.argv[1:6]
frames_path, final_path = f"{run}/frames.h5", f"{run}/final.h5"


def string_attributes(f):
    """(object, name, dtype) of every string attribute of the file."""
    found = []

    def visit(name, obj):
        for k in obj.attrs:
            dt = obj.attrs.get_id(k).dtype
            if dt.kind in "SOU":
                found.append((name, k, dt))

    visit("/", f)
    f.visititems(visit)
    return found


def check_h5py_conventions(path):
    with h5py.File(path, "r") as f:
        strings = string_attributes(f)
        assert strings, path
        for obj, k, dt in strings:
            # H5MD 1.1 asks for fixed-length strings; h5py maps variable-length ones to object dtype
            assert dt.kind == "S", f"{path}: {obj}@{k} is a {dt} string, not fixed-length"
            assert k != "unit", f"{path}: {obj} has a 'unit' outside H5MD's units grammar"
        assert list(f["h5md"].attrs["version"]) == [1, 1]
        assert f["particles/all/box"].attrs["dimension"] == 3
        assert [b.decode() for b in f["particles/all/box"].attrs["boundary"]] == ["periodic"] * 3


check_h5py_conventions(frames_path)
check_h5py_conventions(final_path)
check_h5py_conventions(packing)

with h5py.File(frames_path, "r") as f:
    all_ = f["particles/all"]
    assert f["parameters"].attrs["units"].decode() == units
    pos = all_["position"]
    assert pos["value"].attrs["oobleck_unit"].decode() == "a"
    assert pos["time"].attrs["oobleck_unit"].decode() == time_unit, pos["time"].attrs["oobleck_unit"]
    assert all_["velocity/value"].attrs["oobleck_unit"].decode() == velocity_unit
    for element in ["velocity", "box/edges", "angular_velocity", "image"]:
        if element in all_:
            # linked step and time: the same HDF5 objects as position's
            assert all_[element]["step"] == pos["step"], element
            assert all_[element]["time"] == pos["time"], element
    assert f["observables/strain/step"] == pos["step"]
    positions = pos["value"][()]
    velocities = all_["velocity/value"][()]
    steps = pos["step"][()]
    times = pos["time"][()]
    edges = all_["box/edges/value"][()]
    strain = f["observables/strain/value"][()]
    ids = all_["id"][()]
    images = all_["image/value"][()]
    assert images.dtype.kind == "i" and images.shape == positions.shape
    n = positions.shape[1]
    assert sorted(ids.tolist()) == list(range(n)), "id is a permutation of the input's numbering"
    assert np.all(np.diff(steps) > 0) and np.all(np.diff(times) > 0)

# The Lees-Edwards box: edge vectors (lx,0,0), (offset,ly,0), (0,0,lz) with offset = strain*ly mod lx
lx, ly, lz = edges[0, 0, 0], edges[0, 1, 1], edges[0, 2, 2]
for k in range(len(steps)):
    e = edges[k]
    assert e[0, 1] == e[0, 2] == e[1, 2] == e[2, 0] == e[2, 1] == 0.0
    offset = math.fmod(strain[k] * ly, lx)
    assert abs(e[1, 0] - offset) <= 1e-9 * lx, (k, e[1, 0], offset)
assert strain[-1] > 0 and edges[-1, 1, 0] > 0, "the run sheared the box"

# images: position + image . edge vectors is continuous. Between frames the unwrapped
# position moves by the affine flow at its mean height plus a small non-affine part, while
# a wrapped position that crossed a boundary jumps by a box length.
unwrapped = positions + np.einsum("fnk,fkd->fnd", images.astype(float), edges)
crossed = 0
for k in range(1, len(steps)):
    d = unwrapped[k] - unwrapped[k - 1]
    d[:, 0] -= (strain[k] - strain[k - 1]) * 0.5 * (unwrapped[k, :, 1] + unwrapped[k - 1, :, 1])
    assert np.abs(d).max() < 0.5, ("unwrapped positions jump", np.abs(d).max())
    crossed += int(np.any(images[k] != images[k - 1], axis=1).sum())
assert crossed > 0, "some particle crossed a boundary (else the check above tests nothing)"

# the last frame is the final state (same run, same step)
with h5py.File(final_path, "r") as g:
    assert np.array_equal(g["particles/all/position"][()], positions[-1])
    assert np.array_equal(g["particles/all/box/edges"][()], edges[-1])
    assert np.array_equal(g["particles/all/id"][()], ids)
    assert np.array_equal(g["particles/all/image"][()], images[-1])

# pyh5md: the reference implementation of H5MD's elements
with pyh5md.File(frames_path, "r") as f:
    all_ = f.particles_group("all")
    p = pyh5md.element(all_, "position")
    assert p.element_type == "TimeElement"
    assert np.array_equal(p.value[()], positions) and np.array_equal(p.step[()], steps) and np.array_equal(p.time[()], times)
    all_.create_box()
    e = pyh5md.element(all_.box, "edges")
    assert e.element_type == "TimeElement" and np.array_equal(e.value[-1], edges[-1])
    assert pyh5md.element(all_, "radius").element_type == "FixedElement"
    assert pyh5md.element(all_, "id").element_type == "FixedElement"
for path in [final_path, packing]:
    with pyh5md.File(path, "r") as f:
        all_ = f.particles_group("all")
        p = pyh5md.element(all_, "position")
        assert p.element_type == "FixedElement" and p.shape[1] == 3
        all_.create_box()
        assert pyh5md.element(all_.box, "edges").shape == (3, 3)

# MDAnalysis's H5MD reader: reduced units are not in its table, so it reads without conversion
try:
    H5MDReader(frames_path)
    raise AssertionError("MDAnalysis found units it could convert: a reduced unit is labelled as a physical one")
except ValueError:
    pass
r = H5MDReader(frames_path, convert_units=False)
assert r.n_frames == len(steps) and r.n_atoms == n
for k, ts in enumerate(r):
    assert np.allclose(ts.positions, positions[k], rtol=1e-6, atol=1e-5)  # MDAnalysis stores float32
    assert np.allclose(ts.velocities, velocities[k], rtol=1e-6, atol=1e-5)
    assert math.isclose(ts.time, times[k], rel_tol=1e-6)
    a, b, c, alpha, beta, gamma = ts.dimensions
    offset = edges[k, 1, 0]
    assert math.isclose(a, lx, rel_tol=1e-6) and math.isclose(c, lz, rel_tol=1e-6)
    assert math.isclose(b, math.hypot(offset, ly), rel_tol=1e-6)
    assert math.isclose(alpha, 90, abs_tol=1e-4) and math.isclose(beta, 90, abs_tol=1e-4)
    assert math.isclose(gamma, math.degrees(math.atan2(ly, offset)), abs_tol=1e-3), (gamma, offset)
r.close()
print(f"ok {n} particles, {len(steps)} frames, units {units}")
