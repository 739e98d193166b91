#!/usr/bin/env python3
"""Means over packings of the paired errors of accuracy reports (BENCHMARKS.md, "Tolerances by
system"; `make accuracy-ensemble`), each against the calibration's criterion.

Usage: accuracy_ensemble.py [--n N] accuracy.csv [accuracy.csv ...]

Each accuracy.csv is one packing's `make accuracy-report` table (oobleck-accuracy --csv). For
every scene and variant the paired errors of eta_r, N1 and Z are averaged over the tables,
with the standard error of the mean from the tables' own errors (independent packings), and
divided by the criterion: 5 % of the statistical error of a strain-10 production run of the
scene at N = 500 (BENCHMARKS.md, "Error-controlled steps", "The calibration"), scaled by
sqrt(500 / N) for another N (intensive means fluctuate as N^-1/2).
"""
import csv
import math
import sys
from collections import defaultdict

# 5 % of a strain-10 run's statistical error at N = 500: eta_r, N1, Z
CRITERION = {
    "frictionless-0.50": (0.008, 0.010, 0.00067),
    "frictionless-0.56": (0.016, 0.017, 0.0013),
    "frictional-0.55": (0.73, 0.69, 0.0007),
}
COLUMNS = [
    ("eta_r", "eta_r_error [eta0]", "eta_r_error_err [eta0]"),
    ("N1", "n1_error [eta0 gamma_dot]", "n1_error_err [eta0 gamma_dot]"),
    ("Z", "z_error [contacts per particle]", "z_error_err [contacts per particle]"),
]


def main(argv):
    n = 500
    if argv and argv[0] == "--n":
        n, argv = int(argv[1]), argv[2:]
    if not argv:
        sys.exit(__doc__)
    scale = math.sqrt(500.0 / n)
    rows = defaultdict(list)
    for path in argv:
        with open(path) as f:
            for r in csv.DictReader(f):
                if r["variant"] != "reference":
                    rows[(r["scene"], r["variant"])].append(r)
    print("| scene | variant | packings | steps / strain | CPU s / strain | " + " | ".join(f"Δ{q} (of the criterion)" for q, _, _ in COLUMNS) + " | within |")
    print("|---|---|---|---|---|---|---|---|---|")
    for (scene, variant), rs in sorted(rows.items()):
        k = len(rs)
        crit = [c * scale for c in CRITERION[scene]]
        cells, within = [], True
        for (q, col, err), c in zip(COLUMNS, crit):
            m = sum(float(r[col]) for r in rs) / k
            se = math.sqrt(sum(float(r[err]) ** 2 for r in rs)) / k
            within &= abs(m) < c
            cells.append(f"{m:+.2g} ± {se:.1g} ({abs(m) / c:.2f})")
        steps = sum(float(r["steps_per_strain"]) for r in rs) / k
        cpu = sorted(float(r["cpu_s_per_strain [s]"]) for r in rs)[k // 2]
        print(f"| {scene} | {variant} | {k} | {steps:.0f} | {cpu:.1f} | " + " | ".join(cells) + f" | {'yes' if within else 'no'} |")


if __name__ == "__main__":
    main(sys.argv[1:])
