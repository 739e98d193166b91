"""Digest of the data in a run directory, provenance aside (scripts/golden/run.sh).

Every Parquet column and every HDF5 dataset is hashed by its bytes (sha256, first 16 hex
digits); attributes, Parquet key-value metadata and the timing columns (provenance: tool version, command line,
creation time, input hashes) are left out. Two runs with equal digests wrote the same numbers.
"""
import hashlib
import sys
from pathlib import Path

import h5py
import numpy as np
import pyarrow.parquet as pq


# Columns that time the run (wall and CPU seconds): not results.
TIMING_COLUMNS = {"wall_s", "cpu_s"}


def h(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()[:16]


def parquet_lines(path: Path, rel: str):
    table = pq.read_table(path)
    for name in table.column_names:
        if name in TIMING_COLUMNS:
            continue
        col = table.column(name).combine_chunks()
        if hasattr(col, "to_numpy"):
            try:
                arr = col.to_numpy(zero_copy_only=False)
                yield f"{rel}:{name} {h(np.ascontiguousarray(arr).tobytes() if arr.dtype != object else repr(arr.tolist()).encode())}"
                continue
            except Exception:
                pass
        yield f"{rel}:{name} {h(repr(col.to_pylist()).encode())}"


def h5_lines(path: Path, rel: str):
    out = []

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset):
            data = obj[()]
            if isinstance(data, np.ndarray) and data.dtype != object:
                b = np.ascontiguousarray(data).tobytes()
            else:
                b = repr(data).encode()
            out.append(f"{rel}:{name} {h(b)}")

    with h5py.File(path, "r") as f:
        f.visititems(visit)
    return out


def main(run_dir: str):
    root = Path(run_dir)
    for path in sorted(root.rglob("*")):
        rel = str(path.relative_to(root))
        if path.suffix == ".parquet":
            for line in parquet_lines(path, rel):
                print(line)
        elif path.suffix == ".h5":
            for line in h5_lines(path, rel):
                print(line)


if __name__ == "__main__":
    main(sys.argv[1])
