#!/usr/bin/env python3
"""The cost estimate (`adhpackd run --estimate`) against the paper-scale runs it is meant to predict.

Reads every settled run of docs/data/reproduction/*.jsonl that stepped adaptively (the `standard` and
`draft` presets), asks `adhpackd run --estimate` for its spec with the time-step factor and crossing
the run used set by hand (so a run of an older preset table is estimated as it ran), and prints, per
nominal Ad:

- the simulated time measured / estimated, and the time after the last arrival measured / estimated
  (where rebounding spheres make the estimate short),
- the mean stepped step over the adaptive step's coarsest rung (the estimate's step fraction),
- the steps measured / estimated,

as medians with their ranges, and, with --fit, the constants of the two low-Ad factors of
common/scene/estimate.cpp, fitted by least squares in ln to the runs at s = 2 and full stiffness:
the mean step, the harmonic mean of the coarsest rung and k(Ad) f delta_C / U0 with
k = k_b (Ad / Ad_b)^-a up to Ad_b and k_b (Ad / Ad_b)^b above, and the settling after the last arrival,
H(Ad) = 1 + (Ad_H / Ad)^p times the allowance without rebounds.

  python3 tests/bench/reproduction/estimate_check.py --adhpackd build/server/adhpackd [--fit] [--wall-version V]
"""
import argparse
import glob
import itertools
import json
import math
import os
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
DATA = os.path.join(ROOT, "docs", "data", "reproduction")


def runs():
    """(set, spec, result) of every settled adaptive-step run, once per spec."""
    seen = set()
    for path in sorted(glob.glob(os.path.join(DATA, "*.jsonl"))):
        name = os.path.basename(path)[:-len(".jsonl")]
        if name.endswith(".failed"):
            continue
        with open(path) as f:
            for line in f:
                if not line.strip():
                    continue
                rec = json.loads(line)
                res = rec.get("result") or {}
                if rec["key"] in seen or not res.get("settled") or not res.get("adaptive_time_step"):
                    continue
                seen.add(rec["key"])
                yield name, rec["spec"], res


def as_run(spec, result):
    """The spec with the knobs its run used that a preset's revision may have changed, set by hand."""
    spec = json.loads(json.dumps(spec))
    used = (result.get("model") or {}).get("fidelity") or {}
    for knob in ("time_step_factor", "stiffness_reduction"):
        if knob in used and knob not in spec["fidelity"]:
            spec["fidelity"][knob] = used[knob]
    return spec


def estimate(adhpackd, spec):
    proc = subprocess.run([adhpackd, "run", "--estimate", "-"], input=json.dumps(spec), capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"--estimate refused a spec: {proc.stderr.strip()}")
    return json.loads(proc.stdout)["estimate"]


def measured(name, spec, result, est):
    a = result["adaptive_time_step"]
    arrivals = result["inlet"]["insertion_time_s"] if result.get("inlet") else 0.0
    est_after = est["sim_time_s"] - arrivals
    base_after = est.get("settle_after_arrivals_s", est_after) / est.get("rebound_settle_factor", 1.0)
    t = result["time_step"]
    crossing = a.get("crossing_fraction", 0.2)
    return {"set": name, "ad": result.get("ad"), "arrivals": arrivals, "est_after": est_after,
            "base_after": base_after,
            "coarsest": a["coarsest_s"], "u0_step": t.get("neck_resolution_cap_s", 0.0) * crossing / 0.2,
            "lambda": ((result.get("model") or {}).get("fidelity") or {}).get("stiffness_reduction"),
            "sim_s": result["sim_time_s"], "steps_n": result["steps"],
            "version": result["provenance"]["code_version"], "wall": result["wall_time_s"] / est["wall_time_s"],
            "rate": counted_particle_steps(result, arrivals) / result["wall_time_s"], "r": result["radius_um"], "w": result["work_of_adhesion_mJ_m2"],
            "s": ((result.get("model") or {}).get("fidelity") or {}).get("time_step_factor"),
            "sim": result["sim_time_s"] / est["sim_time_s"],
            "after": (result["sim_time_s"] - arrivals) / est_after if est_after > 0 else None,
            "fraction": a["mean_stepped_s"] / a["coarsest_s"],
            "steps": result["steps"] / est["steps"],
            "cap": result["sim_time_s"] <= (result.get("sim_time_cap_s") or math.inf)}


def counted_particle_steps(result, arrivals):
    """The run's steps counted as the estimate counts them: N/2 spheres while they arrive, N after
    (the steps taken to be spread evenly over the simulated time), the coasted ones left out."""
    n = result["particle_count"]
    stepped = result["steps"] - ((result.get("coasting") or {}).get("steps") or 0)
    filling = stepped * min(1.0, arrivals / result["sim_time_s"])
    return filling * 0.5 * n + (stepped - filling) * n


def median_range(xs):
    xs = [x for x in xs if x is not None]
    if not xs:
        return "-"
    return f"{statistics.median(xs):.3g} ({min(xs):.3g}–{max(xs):.3g})"


def grid_fit(points, form, grids):
    """Least squares in ln over a grid: points are (row, measured), form(row, *params) the model."""
    best = None
    for params in itertools.product(*grids):
        err = sum((math.log(y) - math.log(form(x, *params))) ** 2 for x, y in points)
        if best is None or err < best[0]:
            best = (err, params)
    return best[1], math.sqrt(best[0] / len(points))


def step_fraction(x, k_b, ad_b, below, above):
    """estimate.cpp's mean adaptive step over the coarsest: the harmonic mean of the coarsest rung
    and k(Ad) f delta_C / U0, k = k_b (Ad / Ad_b)^-below up to Ad_b and k_b (Ad / Ad_b)^above beyond."""
    t = x["ad"] / ad_b
    k = k_b * (t ** -below if t <= 1 else t ** above)
    return 1.0 / (1.0 + x["coarsest"] / (k * x["u0_step"]))


def settle_factor(x, ad_h, p):
    return 1.0 + (ad_h / x["ad"]) ** p


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--adhpackd", default=os.path.join(ROOT, "build/server/adhpackd"))
    ap.add_argument("--fit", action="store_true")
    ap.add_argument("--wall-version", help="also the wall time, measured / estimated, of the runs of this code "
                    "version (e.g. 0.1.0+6c16678): the throughput constant's check")
    a = ap.parse_args()
    rows = [measured(n, s, r, estimate(a.adhpackd, as_run(s, r))) for n, s, r in runs()]
    rows = [x for x in rows if x["ad"] is not None]
    print("| Ad | runs | simulated time, measured / estimated | after the last arrival | mean step / coarsest | "
          "steps, measured / estimated |")
    print("|---|---|---|---|---|---|")
    for ad in sorted({round(x["ad"], 6) for x in rows}):
        xs = [x for x in rows if abs(x["ad"] - ad) < 1e-6 * ad]
        print(f"| {ad:g} | {len(xs)} | {median_range(x['sim'] for x in xs)} | {median_range(x['after'] for x in xs)} | "
              f"{median_range(x['fraction'] for x in xs)} | {median_range(x['steps'] for x in xs)} |")
    if a.wall_version:
        walls = [x["wall"] for x in rows if x["version"] == a.wall_version]
        rates = [x["rate"] / 1e6 for x in rows if x["version"] == a.wall_version]
        print(f"wall time, measured / estimated, {len(walls)} runs of {a.wall_version}: {median_range(walls)}; "
              f"M particle-steps/s, counted as the estimate counts them: {median_range(rates)}")
    if a.fit:  # the runs at the adaptive presets' s = 2 and full stiffness (`standard`)
        s2 = [x for x in rows if x["s"] == 2.0 and x["lambda"] == 1.0 and x["u0_step"] > 0]
        (k_b, ad_b, below, above), rms = grid_fit(
            [(x, x["fraction"]) for x in s2], step_fraction,
            [range(10, 61), [10 ** (i / 10) for i in range(-15, 6)], [i / 20 for i in range(0, 13)],
             [0.4 + i / 25 for i in range(0, 16)]])
        print(f"step fraction: k(Ad) = {k_b} (Ad / {ad_b:.3g})^-{below:g} up to Ad {ad_b:.3g}, "
              f"{k_b} (Ad / {ad_b:.3g})^{above:g} above, over {len(s2)} runs, rms {rms:.3f} in ln")
        after = [(x, (x["sim_s"] - x["arrivals"]) / x["base_after"]) for x in s2 if x["base_after"] > 0]
        (ad_h, p), rms = grid_fit(after, settle_factor, [[10 ** (i / 20) for i in range(-20, 21)],
                                                        [i / 10 for i in range(5, 25)]])
        print(f"settle factor: H(Ad) = 1 + ({ad_h:.3g} / Ad)^{p:g} over {len(after)} runs, rms {rms:.3f} in ln")


if __name__ == "__main__":
    main()
