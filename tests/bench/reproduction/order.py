#!/usr/bin/env python3
"""Order in an H5MD snapshot: the volume fraction per r_p-thick layer (from centre counts: layering
shows as alternating full and empty layers), and, for the spheres of the measurement slab, the number
of neighbours within 1.1 diameters (12 in a close-packed crystal, 7-9 in a random packing) and the
local bond-orientational order q6 over the neighbours within 1.2 diameters (Steinhardt et al. 1983:
0.575 for FCC, 0.485 for HCP, about 0.35-0.45 for random packings); then q6 by height over every
sphere. Reads the snapshot with the project's reader (adh_snapshot_json); stdlib only, O(N^2).

  python3 tests/bench/reproduction/order.py SNAPSHOT.h5 [--build build]
"""
import argparse
import math
from collections import Counter

from packing_geometry import load, separation, slab


def y6m(ct, phi):
    """The spherical harmonics Y_6m (m = 0..6, real and imaginary parts) at cos θ = ct."""
    st = math.sqrt(max(0.0, 1 - ct * ct))
    p6 = [(231 * ct ** 6 - 315 * ct ** 4 + 105 * ct ** 2 - 5) / 16,
          21 / 8 * ct * (33 * ct ** 4 - 30 * ct ** 2 + 5) * st,
          105 / 8 * (33 * ct ** 4 - 18 * ct ** 2 + 1) * st ** 2,
          315 / 2 * ct * (11 * ct ** 2 - 3) * st ** 3,
          945 / 2 * (11 * ct ** 2 - 1) * st ** 4,
          10395 * ct * st ** 5,
          10395 * st ** 6]
    out = []
    for m in range(7):
        norm = math.sqrt(13 / (4 * math.pi) * math.factorial(6 - m) / math.factorial(6 + m))
        out.append((norm * p6[m] * math.cos(m * phi), norm * p6[m] * math.sin(m * phi)))
    return out


def local_order(P, side, i):
    """(neighbours within 1.1 d, local q6 over those within 1.2 d) of sphere i; d = 2 r_p."""
    acc = [[0.0, 0.0] for _ in range(7)]
    near = within = 0
    for j in range(len(P)):
        if j == i:
            continue
        (dx, dy, dz), r = separation(P[i], P[j], side)
        if r >= 2.4:
            continue
        within += 1
        near += r < 2.2
        for m, (re_, im) in enumerate(y6m(dz / r, math.atan2(dy, dx))):
            acc[m][0] += re_
            acc[m][1] += im
    s = acc[0][0] ** 2 + acc[0][1] ** 2 + 2 * sum(acc[m][0] ** 2 + acc[m][1] ** 2 for m in range(1, 7))
    return near, (math.sqrt(4 * math.pi / 13 * s) / within if within else 0.0)


ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument("snapshot")
ap.add_argument("--build", default="build")
a = ap.parse_args()
P, side = load(a.build, a.snapshot)
layers = Counter(int(p[2]) for p in P)  # centres per r_p-thick layer, as a volume fraction
print("layer (r_p): phi from centre counts")
print(" ".join(f"{k}:{layers[k] * 4 / 3 * math.pi / (side * side):.2f}" for k in sorted(layers)))
_, sel = slab(P)
order = [local_order(P, side, i) for i in range(len(P))]
q6s = sorted(order[i][1] for i in sel)
print("slab spheres", len(sel), "neighbours within 1.1 d:", sorted(Counter(order[i][0] for i in sel).items()))
print(f"local q6 (neighbours within 1.2 d): median {q6s[len(q6s) // 2]:.3f}, fraction > 0.45: "
      f"{sum(q > 0.45 for q in q6s) / len(q6s):.2f}")
# Order against height, every sphere: floor-templated order decays away from the floor.
bands = {}
for p, (_, q) in zip(P, order):
    bands.setdefault(int(p[2] // 3) * 3, []).append(q)
print("median q6 by height (r_p, 3 r_p bands; the top band is the bed's surface):",
      " ".join(f"{b}-{b + 3}: {sorted(v)[len(v) // 2]:.2f} ({len(v)})" for b, v in sorted(bands.items())))
