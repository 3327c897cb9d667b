#!/usr/bin/env python3
"""Order in an H5MD snapshot: the volume fraction per r_p-thick layer (from centre counts: layering
shows as alternating full and empty layers), and, for the spheres of the measurement slab, the number
of neighbours within 1.1 diameters (12 in a close-packed crystal, 7-9 in a random packing) and the
local bond-orientational order q6 over the neighbours within 1.2 diameters (Steinhardt et al. 1983:
0.575 for FCC, 0.485 for HCP, about 0.35-0.45 for random packings); then q6 by height over every
sphere. Stdlib only, O(N^2).

  python3 tests/bench/reproduction/order.py SNAPSHOT.h5
"""
import math
import re
import subprocess
import sys

path = sys.argv[1]
def ds(name):
    out = subprocess.run(["h5dump", "-m", "%.17g", "-d", name, "-y", "-w", "0", path], capture_output=True, text=True).stdout
    body = out[out.index("DATA {") + 6:]; body = body[:body.index("}")]
    return [float(x) for x in re.findall(r"[-+]?\d+\.?\d*(?:[eE][-+]?\d+)?", body)]
P = ds("/particles/all/position/value"); P = [P[i:i + 3] for i in range(0, len(P), 3)]
R = ds("/particles/all/radius")[0]; L = ds("/particles/all/box/edges")[0]
n = len(P); d = 2 * R
# density profile: centres per r_p-thick layer, as a volume fraction
prof = {}
for p in P: prof[int(p[2] / R)] = prof.get(int(p[2] / R), 0) + 1
V = 4 / 3 * math.pi * R ** 3
print("layer (r_p): phi from centre counts")
print(" ".join(f"{k}:{prof[k] * V / (L * L * R):.2f}" for k in sorted(prof)))
zs = sorted(p[2] for p in P); top = zs[int(0.95 * n) - 1]
sel = [i for i in range(n) if 5 * R <= P[i][2] <= top - 5 * R]
def ylm6(ct, phi):
    # |q6| building blocks: associated Legendre P6^m(ct) for m = 0..6 (unnormalised; normalisation below)
    st = math.sqrt(max(0.0, 1 - ct * ct))
    P6 = [231*ct**6-315*ct**4+105*ct**2-5, 0, 0, 0, 0, 0, 0]
    P6[0] /= 16
    P6[1] = 21/8*ct*(33*ct**4-30*ct**2+5)*st
    P6[2] = 105/8*(33*ct**4-18*ct**2+1)*st**2
    P6[3] = 315/2*ct*(11*ct**2-3)*st**3
    P6[4] = 945/2*(11*ct**2-1)*st**4
    P6[5] = 10395*ct*st**5
    P6[6] = 10395*st**6
    out = []
    for m in range(7):
        norm = math.sqrt(13 / (4 * math.pi) * math.factorial(6 - m) / math.factorial(6 + m))
        out.append((norm * P6[m] * math.cos(m * phi), norm * P6[m] * math.sin(m * phi)))
    return out
counts, q6s, q6_at = [], [], []
for i in sel + [i for i in range(n) if i not in set(sel)]:
    nb = []
    for j in range(n):
        if j == i: continue
        dx = P[j][0] - P[i][0]; dx -= L * round(dx / L)
        dy = P[j][1] - P[i][1]; dy -= L * round(dy / L)
        dz = P[j][2] - P[i][2]
        r = math.sqrt(dx * dx + dy * dy + dz * dz)
        if r < 1.2 * d: nb.append((dx / r, dy / r, dz / r, r))
    in_slab = len(q6_at) < len(sel)
    if in_slab:
        counts.append(sum(1 for x in nb if x[3] < 1.1 * d))
    acc = [[0.0, 0.0] for _ in range(7)]
    for ux, uy, uz, r in nb:
        for m, (re_, im) in enumerate(ylm6(uz, math.atan2(uy, ux))):
            acc[m][0] += re_; acc[m][1] += im
    k = len(nb)
    s = acc[0][0] ** 2 + acc[0][1] ** 2 + 2 * sum(acc[m][0] ** 2 + acc[m][1] ** 2 for m in range(1, 7))
    q6 = math.sqrt(4 * math.pi / 13 * s) / k if k else 0
    if in_slab:
        q6s.append(q6)
    q6_at.append((P[i][2] / R, q6))
from collections import Counter
print("slab spheres", len(sel), "neighbours within 1.1 d:", sorted(Counter(counts).items()))
q6s.sort()
print(f"local q6 (neighbours within 1.2 d): median {q6s[len(q6s)//2]:.3f}, fraction > 0.45: {sum(q > 0.45 for q in q6s)/len(q6s):.2f}")
# Order against height, every sphere: floor-templated order decays away from the floor.
bands = {}
for z, q in q6_at:
    bands.setdefault(int(z // 3) * 3, []).append(q)
print("median q6 by height (r_p, 3 r_p bands; the top band is the bed's surface):",
      " ".join(f"{b}-{b + 3}: {sorted(v)[len(v) // 2]:.2f} ({len(v)})" for b, v in sorted(bands.items())))
