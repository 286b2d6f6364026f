#!/usr/bin/env python3
"""fi_csv_test.py FI.csv: `spherig experiment --fi-csv` holds, for each of p = 1, 2, 4 and each
of M1, M2, M1-A, the torso spheres with their defining points, and each sphere's f_i are what
the methods guarantee: every point inside (f_i >= 0 up to rounding) and the radius reaching the
farthest point (min f_i = 0: M1 and M1-A shrink to it, M2's minimum ball touches its support)."""
import csv
import sys


def main():
    with open(sys.argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    spheres = {}
    for r in rows:
        key = (r["character"], int(r["per_level"]), r["method"], int(r["sphere"]))
        spheres.setdefault(key, []).append(float(r["f_percent_d"]))
    problems = []
    combos = {(k[1], k[2]) for k in spheres}
    for p in (1, 2, 4):
        for m in ("M1", "M2", "M1-A"):
            if (p, m) not in combos:
                problems.append(f"no spheres for p = {p}, {m}")
    for key, f in spheres.items():
        if min(f) < -1e-3 or abs(min(f)) > 1e-3:
            problems.append(f"{key}: min f_i {min(f):.3g} % D, expected 0")
    for p in problems:
        print(f"FAIL {p}")
    print(f"{sys.argv[1]}: {len(rows)} points, {len(spheres)} spheres, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
