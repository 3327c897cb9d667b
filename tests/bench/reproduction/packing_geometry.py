"""A stored packing as the analysis scripts of this folder read it: positions and box side in units
of r_p from the project's own H5MD reader (`adh_snapshot_json`, built beside this folder), the
measurement slab of docs/analysis.md and the periodic separation of two centres. Stdlib only."""
import json
import math
import os
import subprocess


def load(build, path):
    """(positions in r_p, box side in r_p) of an H5MD snapshot."""
    tool = os.path.join(build, "tests", "bench", "reproduction", "adh_snapshot_json")
    out = subprocess.run([tool, path], capture_output=True, text=True, check=True)
    p = json.loads(out.stdout)
    return p["position_radii"], p["box_side_radii"]


def slab(positions, margin_radii=5.0, top_quantile=0.95):
    """(top, indices of the spheres in the slab [margin, top - margin]); top: the height below which
    top_quantile of the centres lie (docs/analysis.md)."""
    zs = sorted(p[2] for p in positions)
    top = zs[int(top_quantile * len(zs)) - 1]
    return top, [i for i, p in enumerate(positions) if margin_radii <= p[2] <= top - margin_radii]


def separation(a, b, side):
    """b - a across the periodic x and y, and its length."""
    dx = b[0] - a[0]
    dx -= side * round(dx / side)
    dy = b[1] - a[1]
    dy -= side * round(dy / side)
    dz = b[2] - a[2]
    return (dx, dy, dz), math.sqrt(dx * dx + dy * dy + dz * dz)
