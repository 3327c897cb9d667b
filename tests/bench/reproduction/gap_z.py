#!/usr/bin/env python3
"""Z of an H5MD snapshot counted with gap tolerances: sphere pairs (and the floor) within g r_p of
touching, per sphere of the measurement slab [5 r_p, top - 5 r_p] (top: the height below which 95 % of
centres lie, docs/analysis.md). Gap <= 0 is the result's own Z (overlapping pairs); the larger
tolerances say how many near contacts a bed without adhesion has that its weight alone closes or
opens. Reads the snapshot with the project's reader (adh_snapshot_json); stdlib only, O(N^2).

  python3 tests/bench/reproduction/gap_z.py SNAPSHOT.h5 [--build build]
"""
import argparse

from packing_geometry import load, separation, slab

TOLERANCES = [0.0, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2]

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument("snapshot")
ap.add_argument("--build", default="build")
a = ap.parse_args()
P, side = load(a.build, a.snapshot)
n = len(P)
top, sel = slab(P)
gaps = [[] for _ in range(n)]  # every near gap (< 0.02 r_p) of each sphere, the floor's too
pair_gaps = []
for i in range(n):
    for j in range(i + 1, n):
        if abs(P[i][2] - P[j][2]) > 2.1:
            continue
        g = separation(P[i], P[j], side)[1] - 2.0
        if g < 0.02:
            pair_gaps.append(g)
            gaps[i].append(g)
            gaps[j].append(g)
    if P[i][2] - 1.0 < 0.02:
        gaps[i].append(P[i][2] - 1.0)
print(f"n {n} slab {len(sel)} top95 {top:.2f} r_p")
for t in TOLERANCES:
    print(f"gap <= {t:g} r_p: Z = {sum(sum(g <= t for g in gaps[i]) for i in sel) / len(sel):.3f}")
ov = sorted(g for g in pair_gaps if g < 0)
print("overlaps (r_p): n", len(ov), "median", ov[len(ov) // 2] if ov else None, "min", ov[0] if ov else None)
