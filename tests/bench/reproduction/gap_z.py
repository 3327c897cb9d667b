#!/usr/bin/env python3
"""Z of an H5MD snapshot counted with gap tolerances: sphere pairs (and the floor) within g r_p of
touching, per sphere of the measurement slab [5 r_p, top - 5 r_p] (top: the height below which 95 % of
centres lie, docs/analysis.md). Gap <= 0 is the result's own Z (overlapping pairs); the larger
tolerances say how many near contacts a bed without adhesion has that its weight alone closes or
opens. Reads the positions with h5dump (17 digits); stdlib only, O(N^2).

  python3 tests/bench/reproduction/gap_z.py SNAPSHOT.h5
"""
import math
import re
import subprocess
import sys

path = sys.argv[1]
def ds(name):
    out = subprocess.run(["h5dump", "-m", "%.17g", "-d", name, "-y", "-w", "0", path], capture_output=True, text=True).stdout
    body = out[out.index("DATA {") + 6:]
    body = body[:body.index("}")]
    return [float(x) for x in re.findall(r"[-+]?\d+\.?\d*(?:[eE][-+]?\d+)?", body)]
P = ds("/particles/all/position/value"); P = [P[i:i + 3] for i in range(0, len(P), 3)]
R = ds("/particles/all/radius")[0]
L = ds("/particles/all/box/edges")[0]
n = len(P)
zs = sorted(p[2] for p in P); top = zs[int(0.95 * n) - 1]
lo, hi = 5 * R, top - 5 * R
tols = [0.0, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2]
cnt = {t: [0] * n for t in tols}
gaps = []
for i in range(n):
    for j in range(i + 1, n):
        dx = P[i][0] - P[j][0]; dx -= L * round(dx / L)
        dy = P[i][1] - P[j][1]; dy -= L * round(dy / L)
        dz = P[i][2] - P[j][2]
        if abs(dz) > 2.1 * R: continue
        d = math.sqrt(dx * dx + dy * dy + dz * dz)
        g = (d - 2 * R) / R
        if g < 0.02: gaps.append(g)
        for t in tols:
            if g <= t: cnt[t][i] += 1; cnt[t][j] += 1
for i in range(n):  # floor
    g = (P[i][2] - R) / R
    for t in tols:
        if g <= t: cnt[t][i] += 1
sel = [i for i in range(n) if lo <= P[i][2] <= hi]
print(f"n {n} slab {len(sel)} top95 {top/R:.2f} r_p")
for t in tols:
    print(f"gap <= {t:g} r_p: Z = {sum(cnt[t][i] for i in sel) / len(sel):.3f}")
ov = sorted(g for g in gaps if g < 0)
print("overlaps (r_p): n", len(ov), "median", ov[len(ov)//2] if ov else None, "min", ov[0] if ov else None)
