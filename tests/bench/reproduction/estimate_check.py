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

With --calibrate the wall time instead (issue 34): every stored run, settled or not, of every preset,
estimated as it ran (`--estimate --threads` of the run), the estimated wall time over the measured one
by preset, data set and Ad (median, 10th and 90th percentile), the throughput constant refitted as the
median of the runs' particle-steps per second counted as the estimate counts them (N/2 spheres while
they arrive, N after, coasted steps left out) over the runs of the engine of four-at-a-time contacts
(the code versions that contain commit 245a3b6), the same ratios with the refitted constant, and the
campaign's core-hours: measured, and at the refitted constant for the steps each run took.
--cache FILE keeps the estimates between calls (they take about a second each on the shared VM).

  python3 tests/bench/reproduction/estimate_check.py --calibrate [--cache /tmp/estimates.json]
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


FOUR_WIDE_COMMIT = "245a3b6"  # Engine: contact loads four at a time


def stored(keep, skip_failed=False):
    """(set, spec, result) of every stored run whose result `keep` accepts, once per spec key (the first)."""
    seen = set()
    for path in sorted(glob.glob(os.path.join(DATA, "*.jsonl"))):
        name = os.path.basename(path)[:-len(".jsonl")]
        if skip_failed and name.endswith(".failed"):
            continue
        with open(path) as f:
            for line in f:
                if not line.strip():
                    continue
                rec = json.loads(line)
                res = rec.get("result") or {}
                if rec["key"] in seen or not keep(res):
                    continue
                seen.add(rec["key"])
                yield name, rec["spec"], res


def all_runs():
    """(set, spec, result) of every stored deposition with a result, once per spec key."""
    return stored(lambda res: res.get("wall_time_s") and res.get("steps"))


def is_four_wide(version, memo={}):
    """Whether code version 0.1.0+HASH[-dirty] contains the four-at-a-time force loop."""
    commit = version.split("+")[-1].split("-")[0]
    if commit not in memo:
        memo[commit] = subprocess.run(["git", "-C", ROOT, "merge-base", "--is-ancestor", FOUR_WIDE_COMMIT, commit],
                                      capture_output=True).returncode == 0
    return memo[commit]


def percentiles(xs):
    xs = sorted(xs)
    if not xs:
        return "-"
    def q(p):
        k = p * (len(xs) - 1)
        lo = math.floor(k)
        return xs[lo] + (xs[min(lo + 1, len(xs) - 1)] - xs[lo]) * (k - lo)
    return f"{q(0.5):.2f} ({q(0.1):.2f}-{q(0.9):.2f})"


def calibrate(a):
    cache = {}
    if a.cache and os.path.exists(a.cache):
        cache = json.load(open(a.cache))
    rows = []
    for name, spec, res in all_runs():
        spec_run = as_run(spec, res)
        threads = int(res.get("threads") or 1)
        key = json.dumps([spec_run, threads], sort_keys=True)
        if key not in cache:
            proc = subprocess.run([a.adhpackd, "run", "--estimate", "--threads", str(threads), "-"],
                                  input=json.dumps(spec_run), capture_output=True, text=True)
            if proc.returncode != 0:
                print(f"--estimate refused a run of {name}: {proc.stderr.strip()[:200]}", file=sys.stderr)
                continue
            cache[key] = json.loads(proc.stdout)["estimate"]
        est = cache[key]
        arrivals = res["inlet"]["insertion_time_s"] if res.get("inlet") else 0.0
        fid = (res.get("model") or {}).get("fidelity") or {}
        rows.append({"set": name, "preset": fid.get("preset"), "ad": res.get("ad"), "r": res.get("radius_um"),
                     "n": res.get("particle_count"), "threads": threads, "settled": bool(res.get("settled")),
                     "four": is_four_wide(res["provenance"]["code_version"]), "wall": res["wall_time_s"],
                     "counted": counted_particle_steps(res, arrivals), "est_wall": est["wall_time_s"],
                     "est_ps": est["particle_steps"], "est_rate": est["particle_steps"] / est["wall_time_s"]})
    if a.cache:
        with open(a.cache, "w") as f:
            json.dump(cache, f)
    four = [x for x in rows if x["four"]]
    # the constant is the single-thread rate; every stored run is single-threaded (asserted)
    assert all(x["threads"] == 1 for x in rows), "a multi-threaded run: divide by estimate.cpp's thread_speedup"
    old_rate = statistics.median(x["est_rate"] for x in rows)
    new_rate = statistics.median(x["counted"] / x["wall"] for x in four)
    centring = old_rate * statistics.median(x["est_wall"] / x["wall"] for x in four)
    print(f"{len(rows)} runs ({len(four)} of the four-wide engine, {sum(x['settled'] for x in rows)} settled); "
          f"the estimate's rate {old_rate / 1e6:.3g} M particle-steps/s; the four-wide runs' measured rate, counted "
          f"as the estimate counts: median {new_rate / 1e6:.3g} M ({percentiles([x['counted'] / x['wall'] / 1e6 for x in four])} "
          f"M by percentile); the rate that centres their estimated / measured wall: {centring / 1e6:.3g} M")
    rate = a.rate or new_rate

    def table(title, key, subset):
        print(f"\n| {title} | runs | estimated / measured wall, at {old_rate / 1e6:.3g} M: median (10th-90th %) | "
              f"at {rate / 1e6:.3g} M |")
        print("|---|---|---|---|")
        groups = {}
        for x in subset:
            groups.setdefault(key(x), []).append(x)
        for g in sorted(groups, key=lambda k: (str(type(k)), k)):
            xs = groups[g]
            before = [x["est_wall"] / x["wall"] for x in xs]
            after = [x["est_wall"] * x["est_rate"] / rate / x["wall"] for x in xs]
            print(f"| {g} | {len(xs)} | {percentiles(before)} | {percentiles(after)} |")

    table("engine", lambda x: "four-wide" if x["four"] else "before 245a3b6", rows)
    table("preset (four-wide)", lambda x: x["preset"], four)
    table("data set (four-wide)", lambda x: x["set"], four)
    table("Ad (four-wide)", lambda x: round(x["ad"], 4) if x["ad"] is not None else "-", four)
    table("settled (four-wide)", lambda x: x["settled"], four)
    # Core-hours: every stored record with a result, re-runs of a spec (another code version, a
    # later rule) included, since each took its core; one stored twice (same spec, same wall) once.
    spent, seen = {}, set()
    for path in sorted(glob.glob(os.path.join(DATA, "*.jsonl"))):
        name = os.path.basename(path)[:-len(".jsonl")]
        for line in open(path):
            if not line.strip():
                continue
            rec = json.loads(line)
            res = rec.get("result") or {}
            if not res.get("wall_time_s") or (rec["key"], res["wall_time_s"]) in seen:
                continue
            seen.add((rec["key"], res["wall_time_s"]))
            arrivals = res["inlet"]["insertion_time_s"] if res.get("inlet") else 0.0
            s_ = spent.setdefault(name, [0, 0.0, 0.0, 0.0])
            s_[0] += 1
            s_[1] += res["wall_time_s"] * int(res.get("threads") or 1) / 3600
            s_[2] += counted_particle_steps(res, arrivals) / rate / 3600
            s_[3] += res["wall_time_s"] / 3600 if is_four_wide(res["provenance"]["code_version"]) else 0.0
    total = [sum(v[k] for v in spent.values()) for k in range(4)]
    print(f"\ncore-hours of the campaign's {total[0]} stored runs (re-runs included): measured {total[1]:.1f} "
          f"({total[3]:.1f} of them on the four-wide engine); their steps at the refitted {rate / 1e6:.3g} M: "
          f"{total[2]:.1f}; the dry-run estimates of the {len(rows)} distinct specs at {rate / 1e6:.3g} M: "
          f"{sum(x['est_wall'] * x['est_rate'] / rate for x in rows) / 3600:.1f}")
    print("| data set | runs | measured core-h | their steps at the refitted rate |\n|---|---|---|---|")
    for name in sorted(spent):
        n, h, today, _ = spent[name]
        print(f"| {name} | {n} | {h:.2f} | {today:.2f} |")


def runs():
    """(set, spec, result) of every settled adaptive-step run, once per spec."""
    return stored(lambda res: res.get("settled") and res.get("adaptive_time_step"), skip_failed=True)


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
    ap.add_argument("--calibrate", action="store_true", help="the wall time over every stored run (above)")
    ap.add_argument("--cache", help="--calibrate: keep the estimates in this JSON file")
    ap.add_argument("--rate", type=float, help="--calibrate: the rate to show the 'after' column at (default: refitted)")
    a = ap.parse_args()
    if a.calibrate:
        calibrate(a)
        return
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
