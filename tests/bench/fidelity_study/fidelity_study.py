#!/usr/bin/env python3
"""The fidelity trade of docs/physics.md (7), measured: wall time, |Δφ| and |ΔZ| of each preset and of a
sweep of the stiffness reduction λ and the time-step factor s, against a full-stiffness, small-Δt
reference on the same seeds.

    python3 tests/bench/fidelity_study/fidelity_study.py run    [--adhpackd PATH] [--out FILE]
    python3 tests/bench/fidelity_study/fidelity_study.py report [--adhpackd PATH] [--out FILE]
                                                                 [--markdown FILE] [--svg FILE]

`run` executes every (Ad, seed, variant) serially on one thread and appends one JSON line per run to
--out; it skips runs already in the file, so an interrupted study resumes. `report` reads the file,
prints the table (markdown), writes the Pareto plot (speed-up against error) as SVG, and checks the
cost estimate of `adhpackd run --estimate` against every measured wall time.
Stdlib only (no numpy).
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
ADS = [0.3, 3.0, 30.0]
SEEDS = [1, 2, 3]

# The scene: the CI-sized deposition of docs/reproduction.md (1 µm silica, 100 spheres, a 5 r_p box,
# no gravity: Fr ≫ 1), with a denser column (φ0 = 0.1) to halve the fall. The reference of each seed is
# full stiffness at half the default step with the strictest stop rule.
REST_STRICT = 1e-8
VARIANTS = {
    "reference (λ=1, s=0.5)": {"stiffness_reduction": 1.0, "time_step_factor": 0.5, "rest_energy_fraction": REST_STRICT},
    "preset reference": {"preset": "reference"},
    # Since 2026-12-18b: full stiffness with the adaptive step (docs/physics.md (3.3), crossing δ_C/10) at
    # s = 2; its rows were run as "standard, s=2" (those knobs by hand) before the table changed.
    "preset standard": {"preset": "standard"},
    # `standard` of 2026-12-18 (its rows were "preset standard" then): the same at s = 1.
    "standard of 2026-12-18 (λ=1, s=1, adaptive)": {"preset": "standard", "time_step_factor": 1.0},
    # Since 2026-12-18c: λ by the speed rule (the largest whose adaptive coarsest rung at s = 2 is 12×
    # the reference's step, never below 1e-2, raised by the guards), the adaptive step, rest 1e-6.
    "preset draft": {"preset": "draft"},
    # `draft` from 2026-12-18 to 2026-12-18c (its rows were "preset draft" then): the reduction at nominal
    # 1e-2 with the adaptive step at s = 1.
    # With a knob set by hand draft's λ is its nominal 1e-2, guarded, as it was.
    "draft of 2026-12-18 (λ=1e-2 guarded, s=1, adaptive, rest 1e-6)": {"preset": "draft", "time_step_factor": 1.0},
    # `standard` until 2026-12-18 (the reduction with the fixed step), and what the adaptive step at its
    # first crossing, δ_C/5, did with the reduction and at full stiffness.
    "λ=1e-2 guarded, fixed step": {"preset": "draft", "adaptive_time_step": False, "rest_energy_fraction": 1e-7,
                                   "time_step_factor": 1.0},
    "λ=1e-2 guarded, adaptive δ_C/5": {"preset": "draft", "adaptive_crossing_fraction": 0.2, "rest_energy_fraction": 1e-7,
                                       "time_step_factor": 1.0},
    "reference's knobs, adaptive δ_C/5": {"preset": "reference", "adaptive_time_step": True,
                                          "adaptive_crossing_fraction": 0.2},
    "λ=1e-1": {"stiffness_reduction": 1e-1, "rest_energy_fraction": REST_STRICT},
    "λ=1e-2": {"stiffness_reduction": 1e-2, "rest_energy_fraction": REST_STRICT},
    "λ=1e-3": {"stiffness_reduction": 1e-3, "rest_energy_fraction": REST_STRICT},
    "λ=1e-1, s=0.5": {"stiffness_reduction": 1e-1, "time_step_factor": 0.5, "rest_energy_fraction": REST_STRICT},
    # With the adaptive step, s scales its coarsest step (the Rayleigh, Hertz and neck-period limits),
    # which a fixed step at the neck resolution never reached: a milder reduction than draft's with it.
    "λ=1e-1, s=2, adaptive, rest 1e-6": {"preset": "standard", "stiffness_reduction": 1e-1, "time_step_factor": 2.0,
                                          "rest_energy_fraction": 1e-6},
}
REFERENCE = "reference (λ=1, s=0.5)"
# s > 1 with the fixed step is not in the sweep: in every scene of this study the neck resolution
# δ_C / (5 U0) sets a fixed Δt, and s never loosens that (`adhpackd run --estimate` gives the same Δt at
# s = 1 and 2), so the runs would be identical. With the adaptive step s moves its coarsest step.


def radius_of(row):
    return row["spec"]["particles"]["radius_um"]


def spec_of(ad, seed, variant, radius_um=1.0):
    fidelity = {"preset": "reference"}
    fidelity.update(VARIANTS[variant])
    return {
        "scene": "deposition",
        "seed": seed,
        "label": f"fidelity study: {variant}, Ad {ad}, seed {seed}",
        "particles": {"count": 100, "radius_um": radius_um},
        "deposition": {"adhesion_number": ad, "box_side_radii": 5, "insertion": "column", "initial_volume_fraction": 0.1},
        "model": {"gravity": False},
        "fidelity": fidelity,
    }


def adhpackd_json(binary, args, spec):
    """The result document, the exit code (2: refused before running, 3: failed) and stderr."""
    proc = subprocess.run([binary, "run", *args, "-"], input=json.dumps(spec), capture_output=True, text=True)
    if proc.returncode not in (0, 2, 3):
        raise RuntimeError(f"adhpackd run {' '.join(args)} exited {proc.returncode}: {proc.stderr.strip()}")
    result = json.loads(proc.stdout) if proc.stdout.strip() else {}
    return result, proc.returncode, proc.stderr.strip()


def done_keys(path):
    keys = set()
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                r = json.loads(line)
                keys.add((radius_of(r), r["ad"], r["seed"], r["variant"]))
    return keys


def run_study(opt):
    done = done_keys(opt.out)
    ads = opt.ads or ADS
    variants = opt.variants or list(VARIANTS)
    seeds = opt.seeds or SEEDS
    todo = [(ad, seed, v) for ad in ads for seed in seeds for v in variants if (opt.radius, ad, seed, v) not in done]
    print(f"{len(done)} runs on record, {len(todo)} to go", flush=True)
    for ad, seed, variant in todo:
        spec = spec_of(ad, seed, variant, opt.radius)
        t0 = time.monotonic()
        res, rc, err = adhpackd_json(opt.adhpackd, ["--threads", "1"], spec)
        row = {"ad": ad, "seed": seed, "variant": variant, "rc": rc, "error": err.splitlines()[-1].strip() if rc else "",
               "wall_s": time.monotonic() - t0, "spec": spec}
        for key in ("phi", "z_mean", "settled", "steps", "sim_time_s", "time_step_s", "wall_time_s",
                    "particle_steps_per_s", "warnings", "lid_reflections"):
            row[key] = res.get(key)
        row["stiffness_reduction"] = res.get("model", {}).get("fidelity", {}).get("stiffness_reduction")
        with open(opt.out, "a") as f:
            f.write(json.dumps(row) + "\n")
        if rc:
            print(f"Ad {ad:5} seed {seed} {variant:24} refused or failed: {row['error']}", flush=True)
            continue
        print(f"Ad {ad:5} seed {seed} {variant:24} rc {rc} phi {row['phi']} Z {row['z_mean']} "
              f"settled {row['settled']} wall {row['wall_s']:.1f} s", flush=True)


# ---- report ----

def load(paths):
    """The rows of the variants defined now; a retired variant's rows stay in the file, unreported."""
    rows = []
    for path in paths:
        with open(path) as f:
            rows += [r for r in map(json.loads, f) if r["variant"] in VARIANTS]
    for r in rows:  # runs from before the inlet became the default insertion: theirs was the column
        r["spec"]["deposition"].setdefault("insertion", "column")
    return rows


def mean(xs):
    return statistics.fmean(xs) if xs else float("nan")


def table(rows):
    def key(r):
        return (radius_of(r), r["ad"], r["seed"])

    ref = {key(r): r for r in rows if r["variant"] == REFERENCE and r["rc"] == 0}
    points = sorted({(radius_of(r), r["ad"]) for r in rows})
    out = []
    for variant in VARIANTS:
        for point in points + [None]:
            sel = [r for r in rows if r["variant"] == variant and (point is None or (radius_of(r), r["ad"]) == point)]
            if not sel:
                continue
            ok = [r for r in sel if r["rc"] == 0 and key(r) in ref]
            # The error of what a result reports as settled: an unsettled run says so itself (and is
            # counted below); its cost is real and stays in the speed-ups.
            at_rest = [r for r in ok if r["settled"]]
            sphi = [r["phi"] - ref[key(r)]["phi"] for r in at_rest]
            sz = [r["z_mean"] - ref[key(r)]["z_mean"] for r in at_rest]
            dphi, dz = [abs(x) for x in sphi], [abs(x) for x in sz]
            speed = [ref[key(r)]["wall_time_s"] / r["wall_time_s"] for r in ok]
            step_speed = [ref[key(r)]["steps"] / r["steps"] for r in ok]
            out.append({"variant": variant, "ad": point, "runs": len(sel), "failed": len(sel) - len(ok),
                        "unsettled": sum(1 for r in ok if not r["settled"]),
                        "wall_s": mean([r["wall_time_s"] for r in ok]),
                        "speedup": math.exp(mean([math.log(s) for s in speed])) if speed else float("nan"),
                        "step_speedup": math.exp(mean([math.log(s) for s in step_speed])) if step_speed else float("nan"),
                        "steps": mean([r["steps"] for r in ok]),
                        "dphi_mean": mean(dphi), "dphi_max": max(dphi) if dphi else float("nan"),
                        "dz_mean": mean(dz), "dz_max": max(dz) if dz else float("nan"),
                        "bias_phi": mean(sphi), "bias_z": mean(sz),
                        "lambda": mean([r["stiffness_reduction"] for r in ok]),
                        "lambda_min": min([r["stiffness_reduction"] for r in ok], default=float("nan"))})
    return out


def seed_scatter(rows):
    """Seed-to-seed standard deviation of the reference at each Ad: the statistical floor."""
    out = {}
    for point in sorted({(radius_of(r), r["ad"]) for r in rows}):
        ref = [r for r in rows if r["variant"] == REFERENCE and (radius_of(r), r["ad"]) == point and r["rc"] == 0]
        if len(ref) >= 2:
            out[point] = (statistics.stdev([r["phi"] for r in ref]), statistics.stdev([r["z_mean"] for r in ref]))
    return out


def markdown(rows, entries, scatter, estimates):
    lines = ["| variant | r_p µm, Ad | λ used | runs | mean steps | step speed-up | mean wall s | wall speed-up | mean \\|Δφ\\| | max \\|Δφ\\| | mean \\|ΔZ\\| | max \\|ΔZ\\| | mean Δφ | mean ΔZ | unsettled | refused |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for e in entries:
        ad = "all" if e["ad"] is None else f"{e['ad'][0]:g}, {e['ad'][1]:g}"
        lines.append(f"| {e['variant']} | {ad} | {e['lambda']:.3g} | {e['runs']} | {e['steps']:.3g} | {e['step_speedup']:.2f} | "
                     f"{e['wall_s']:.1f} | {e['speedup']:.2f} | "
                     f"{e['dphi_mean']:.4f} | {e['dphi_max']:.4f} | {e['dz_mean']:.3f} | {e['dz_max']:.3f} | "
                     f"{e['bias_phi']:+.4f} | {e['bias_z']:+.3f} | {e['unsettled']} | {e['failed']} |")
    lines.append("")
    lines.append("Seed-to-seed scatter of the reference (standard deviation over 3 seeds), the statistical floor:")
    lines.append("")
    lines.append("| r_p µm, Ad | sd(φ) | sd(Z) |")
    lines.append("|---|---|---|")
    for (radius, ad), (sp, sz) in scatter.items():
        lines.append(f"| {radius:g}, {ad:g} | {sp:.4f} | {sz:.3f} |")
    if estimates:
        lines.append("")
        lines.append("Cost estimate (`adhpackd run --estimate`) against the measured run, estimate / measured:")
        lines.append("")
        lines.append("| quantity | runs | median | range | median, settled runs only |")
        lines.append("|---|---|---|---|---|")
        for name, pairs in estimates.items():
            ratios = [x for x, _ in pairs]
            settled = [x for x, ok in pairs if ok]
            lines.append(f"| {name} | {len(ratios)} | {statistics.median(ratios):.2f} | {min(ratios):.2f}–{max(ratios):.2f} | "
                         f"{statistics.median(settled):.2f} |")
    return "\n".join(lines)


def svg(entries, path, metric="dphi_mean", label="mean |Δφ| against the reference"):
    pts = [dict(e, speedup=e["step_speedup"]) for e in entries
           if e["ad"] is None and e["variant"] != REFERENCE and e["step_speedup"] == e["step_speedup"]]
    w, h, left, bottom, top, right = 720, 440, 70, 50, 20, 180
    xs = [math.log10(e["speedup"]) for e in pts]
    ys = [e[metric] for e in pts]
    x0, x1 = min(xs + [0.0]) - 0.1, max(xs) + 0.1
    y1 = max(ys) * 1.15 if ys else 1.0

    def px(x):
        return left + (x - x0) / (x1 - x0) * (w - left - right)

    def py(y):
        return h - bottom - y / y1 * (h - bottom - top)

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
           f'<rect width="{w}" height="{h}" fill="white"/>',
           f'<line x1="{left}" y1="{h-bottom}" x2="{w-right}" y2="{h-bottom}" stroke="black"/>',
           f'<line x1="{left}" y1="{top}" x2="{left}" y2="{h-bottom}" stroke="black"/>',
           f'<text x="{(left + w - right) / 2}" y="{h - 12}" text-anchor="middle">speed-up over the reference in steps (log scale)</text>',
           f'<text x="16" y="{(top + h - bottom) / 2}" transform="rotate(-90 16 {(top + h - bottom) / 2})" '
           f'text-anchor="middle">{label}</text>']
    k = math.floor(x0)
    while k <= x1:
        for m in (1, 2, 5):
            x = k + math.log10(m)
            if x0 <= x <= x1:
                out.append(f'<line x1="{px(x):.1f}" y1="{h-bottom}" x2="{px(x):.1f}" y2="{h-bottom+5}" stroke="black"/>')
                out.append(f'<text x="{px(x):.1f}" y="{h-bottom+18}" text-anchor="middle">{10 ** x:g}×</text>')
        k += 1
    for i in range(6):
        y = y1 * i / 5
        out.append(f'<line x1="{left-5}" y1="{py(y):.1f}" x2="{left}" y2="{py(y):.1f}" stroke="black"/>')
        out.append(f'<text x="{left-8}" y="{py(y)+4:.1f}" text-anchor="end">{y:.3f}</text>')
    # Pareto front: no other point both faster and more accurate.
    front = [p for p in pts if not any(q["speedup"] > p["speedup"] and q[metric] < p[metric] for q in pts)]
    front.sort(key=lambda e: e["speedup"])
    out.append('<polyline fill="none" stroke="#bbb" stroke-dasharray="4 3" points="' +
               " ".join(f"{px(math.log10(e['speedup'])):.1f},{py(e[metric]):.1f}" for e in front) + '"/>')
    for e in pts:
        colour = "#c0392b" if e["variant"].startswith("preset") else "#2c3e50"
        x, y = px(math.log10(e["speedup"])), py(e[metric])
        out.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="5" fill="{colour}"/>')
        out.append(f'<text x="{x+8:.1f}" y="{y-6:.1f}" fill="{colour}">{e["variant"]}</text>')
    out.append(f'<text x="{w-right+10}" y="{top+14}" fill="#c0392b">● presets</text>')
    out.append(f'<text x="{w-right+10}" y="{top+30}" fill="#2c3e50">● λ and s sweep</text>')
    out.append(f'<text x="{w-right+10}" y="{top+46}" fill="#888">- - Pareto front</text>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def estimate_ratios(binary, rows):
    """Estimate over measured, for steps (machine-free) and wall time, of every run that ran."""
    steps, wall = [], []
    for r in rows:
        if r["rc"] != 0:
            continue
        est, rc, err = adhpackd_json(binary, ["--estimate"], r["spec"])
        if rc != 0 or "estimate" not in est:
            raise RuntimeError(f"--estimate failed: {err}")
        steps.append((est["estimate"]["steps"] / r["steps"], r["settled"]))
        wall.append((est["estimate"]["wall_time_s"] / r["wall_time_s"], r["settled"]))
    return {"steps": steps, "wall time": wall}


def report(opt):
    rows = load(opt.out)
    entries = table(rows)
    ratios = estimate_ratios(opt.adhpackd, rows) if opt.adhpackd and os.path.exists(opt.adhpackd) else {}
    text = markdown(rows, entries, seed_scatter(rows), ratios)
    print(text)
    if opt.markdown:
        with open(opt.markdown, "w") as f:
            f.write(text + "\n")
    if opt.svg:
        svg(entries, opt.svg)
        svg(entries, opt.svg.replace(".svg", "_z.svg"), "dz_mean", "mean |ΔZ| against the reference")
    failed = [r for r in rows if r["rc"] != 0]
    for r in failed:
        print(f"failed: Ad {r['ad']} seed {r['seed']} {r['variant']}: {r['error']}", file=sys.stderr)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["run", "report"])
    ap.add_argument("--adhpackd", default=os.path.join(ROOT, "build", "server", "adhpackd"))
    ap.add_argument("--out", action="append", help="JSON-lines file (run: the one to append to; report: repeatable)")
    ap.add_argument("--ads", type=float, nargs="*", help="run only these Ad (to split the study over processes)")
    ap.add_argument("--radius", type=float, default=1.0, help="sphere radius in µm (default 1)")
    ap.add_argument("--seeds", type=int, nargs="*", help="run only these seeds")
    ap.add_argument("--variants", nargs="*", choices=list(VARIANTS), help="run only these variants")
    ap.add_argument("--markdown")
    ap.add_argument("--svg")
    opt = ap.parse_args()
    opt.out = opt.out or ["fidelity_study.jsonl"]
    if opt.mode == "run":
        opt.out = opt.out[0]
    run_study(opt) if opt.mode == "run" else report(opt)


if __name__ == "__main__":
    main()
