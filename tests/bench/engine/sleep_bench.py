#!/usr/bin/env python3
"""Sleeping islands on a whole deposition (issue 34, docs/performance.md "Sleeping islands").

Runs paper-scale-like depositions (inlet, `standard`, N = 1000, L = 20 r_p by default) with
sleeping off and at each bound b of --bounds, alternated in one sitting (cell by cell, seed by
seed, every variant of a seed before the next seed), and prints for each run its wall and CPU
time, steps, sphere-steps skipped, wake-ups, phi and Z; then, per cell and bound, the mean phi and
Z differences from sleeping off over the seeds beside the seed scatter of the off runs. Timings are
ratios within one sitting (CPU time is the one to compare on a shared machine), never absolute.

    tests/bench/engine/sleep_bench.py --cells 5um-w15-ad10 --seeds 1,2 --bounds 0,0.01,0.03
    tests/bench/engine/sleep_bench.py --list
    tests/bench/engine/sleep_bench.py --count 200 --box 10 --cells 5um-w15-ad10 --seeds 1,2,3

--base BINARY adds today's binary (sleeping off, no `sleep_bound` in its spec) as a variant, to
check that sleeping off is bit-identical to it (same steps, phi, Z) and costs the same.
--threads N runs every variant on N threads ("auto" lets adhpackd pick).
"""
import argparse
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

# The six cells of issue 34: (radius um, w mJ/m^2, Ad).
CELLS = {
    "1um-w30-ad96": (1.0, 30.0, 96.0),
    "1um-w30-ad3": (1.0, 30.0, 3.0),
    "5um-w15-ad10": (5.0, 15.0, 10.0),
    "10um-w5-ad30": (10.0, 5.0, 30.0),
    "50um-w5-ad1": (50.0, 5.0, 1.0),
    "50um-w30-ad0.1": (50.0, 30.0, 0.1),
}
GRAVITY_LIMIT = 0.03  # the paper's 3 %: gravity stays on only where it changes the impact speed less
DENSITY = 2500.0
G = 9.81


def impact_speed(radius_um, w_mJ, ad):
    """U0 from Ad = w / (2 rho U0^2 r_p) (docs/physics.md (1))."""
    return math.sqrt(w_mJ * 1e-3 / (2.0 * DENSITY * ad * radius_um * 1e-6))


def spec_of(cell, seed, count, box, bound):
    r, w, ad = CELLS[cell]
    u0 = impact_speed(r, w, ad)
    fall_m = 10.0 * r * 1e-6
    gravity = math.sqrt(1.0 + 2.0 * G * fall_m / u0 ** 2) - 1.0 < GRAVITY_LIMIT
    spec = {"scene": "deposition", "seed": seed, "particles": {"count": count, "radius_um": r},
            "material": {"work_of_adhesion_mJ_m2": w}, "model": {"gravity": gravity},
            "deposition": {"box_side_radii": box, "insertion": "inlet", "adhesion_number": ad},
            "fidelity": {"preset": "standard"}}
    if bound is not None:
        spec["fidelity"]["sleep_bound"] = bound
    return spec


def run(binary, spec, threads):
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(spec, f)
        path = f.name
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    out = subprocess.run([binary, "run", "--threads", str(threads), path], capture_output=True, text=True)
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    os.unlink(path)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if out.returncode != 0:
        return {"error": out.stderr.strip().splitlines()[-1:] or ["failed"], "wall_s": wall, "cpu_s": cpu}
    res = json.loads(out.stdout)
    return {"wall_s": wall, "cpu_s": cpu, "result": res}


def row(cell, seed, name, r):
    if "error" in r:
        return f"{cell:15} {seed:4} {name:10} failed: {r['error']}"
    res = r["result"]
    sl = res.get("sleeping") or {}
    return (f"{cell:15} {seed:4} {name:10} {r['wall_s']:8.1f} {r['cpu_s']:8.1f} {res['steps']:10d} "
            f"{sl.get('sphere_steps_skipped_fraction', 0.0):8.3f} {sl.get('wake_ups', 0):7d} "
            f"{res['phi']:.4f} {res['z_mean']:.3f} {res.get('settled_by')} threads {res.get('threads')}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--binary", default=os.path.join(here, "..", "..", "..", "build", "server", "adhpackd"))
    ap.add_argument("--base", help="today's adhpackd, run with sleeping off as one more variant")
    ap.add_argument("--cells", default="5um-w15-ad10", help="comma-separated names (--list), or 'all'")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--bounds", default="0,0.01", help="sleep_bound values; 0 is sleeping off")
    ap.add_argument("--count", type=int, default=1000)
    ap.add_argument("--box", type=float, default=20.0)
    ap.add_argument("--threads", default="1")
    ap.add_argument("--jsonl", help="append every run's record to this file")
    ap.add_argument("--list", action="store_true")
    a = ap.parse_args()
    if a.list:
        for name, (r, w, ad) in CELLS.items():
            print(f"{name:15} r_p {r} um, w {w} mJ/m^2, Ad {ad}, U0 {impact_speed(r, w, ad):.3g} m/s")
        return 0
    cells = list(CELLS) if a.cells == "all" else a.cells.split(",")
    seeds = [int(s) for s in a.seeds.split(",")]
    bounds = [float(b) for b in a.bounds.split(",")]
    variants = [("base", a.base, None)] if a.base else []
    variants += [("off" if b == 0 else f"b={b:g}", a.binary, None if b == 0 else b) for b in bounds]
    print(f"{'cell':15} {'seed':>4} {'variant':10} {'wall_s':>8} {'cpu_s':>8} {'steps':>10} {'skipped':>8} "
          f"{'wakes':>7} phi    Z")
    records = []
    for cell in cells:
        for seed in seeds:
            for name, binary, bound in variants:
                r = run(binary, spec_of(cell, seed, a.count, a.box, bound), a.threads)
                print(row(cell, seed, name, r), flush=True)
                rec = {"cell": cell, "seed": seed, "variant": name, "count": a.count, "box": a.box, **r}
                records.append(rec)
                if a.jsonl:
                    with open(a.jsonl, "a") as f:
                        f.write(json.dumps(rec) + "\n")
    summarize(records, cells, variants)
    return 0


def summarize(records, cells, variants):
    """Per cell and variant: CPU time over sleeping off's, mean dphi and dZ over the paired seeds
    beside the off runs' seed scatter (standard deviation over seeds)."""
    print("\ncell            variant    cpu/off  mean dphi  mean dZ   off phi sd  off Z sd  seeds")
    for cell in cells:
        off = {r["seed"]: r for r in records if r["cell"] == cell and r["variant"] == "off" and "result" in r}
        if not off:
            continue
        phis = [r["result"]["phi"] for r in off.values()]
        zs = [r["result"]["z_mean"] for r in off.values()]
        sd = (lambda v: statistics.stdev(v) if len(v) > 1 else float("nan"))
        for name, _, _ in variants:
            runs = [r for r in records if r["cell"] == cell and r["variant"] == name and "result" in r and r["seed"] in off]
            if not runs:
                continue
            cpu = sum(r["cpu_s"] for r in runs) / sum(off[r["seed"]]["cpu_s"] for r in runs)
            dphi = statistics.mean(r["result"]["phi"] - off[r["seed"]]["result"]["phi"] for r in runs)
            dz = statistics.mean(r["result"]["z_mean"] - off[r["seed"]]["result"]["z_mean"] for r in runs)
            print(f"{cell:15} {name:10} {cpu:7.2f} {dphi:+10.4f} {dz:+8.3f} {sd(phis):11.4f} {sd(zs):9.3f}  {len(runs)}")


if __name__ == "__main__":
    sys.exit(main())
