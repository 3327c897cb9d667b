#!/usr/bin/env python3
"""Reproduction of the paper's phi(Ad) and Z(Ad) (Liu, Li, Baule & Makse 2015), MODEL.md (9).

Runs `adhpackd run` over log-spaced Ad with radii 1, 5 and 10 um mixed and two seeds each, plus
frictionless (w = 0, mu = 0) and frictional (w = 0, mu = 0.5) references, two jobs at a time, and
writes docs/reproduction.md with the table, SVG plots (semi-log in Ad) and the targets of the issue
checked against the numbers. Nothing is tuned: a missed target is reported as missed.

  python3 tests/bench/reproduce_ad_sweep.py --adhpackd build/server/adhpackd [--jobs 2]
"""
import argparse
import concurrent.futures as cf
import json
import math
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MAX_STEPS = 5_000_000  # per run: keeps the sweep near an hour on 2 cores; capped runs say so


def base_spec(seed, radius_um, count, box, phi0, preset):
    return {"scene": "deposition", "seed": seed,
            "particles": {"count": count, "radius_um": radius_um},
            "deposition": {"box_side_radii": box, "insertion": "column", "initial_volume_fraction": phi0},
            "fidelity": {"preset": preset}}


def run(adhpackd, spec):
    text = json.dumps(spec)
    est = subprocess.run([adhpackd, "run", "-", "--estimate"], input=text, capture_output=True, text=True)
    if est.returncode != 0:
        return {"error": est.stderr.strip()}
    dt = json.loads(est.stdout)["time_step"]["time_step_s"]
    spec = json.loads(text)
    spec["deposition"]["max_sim_time_s"] = MAX_STEPS * dt
    t0 = time.time()
    out = subprocess.run([adhpackd, "run", "-"], input=json.dumps(spec), capture_output=True, text=True)
    res = json.loads(out.stdout) if out.stdout.strip() else {}
    res["_wall_s"] = time.time() - t0
    res["_exit"] = out.returncode
    if out.returncode != 0:
        res.setdefault("error", out.stderr.strip()[-300:])
    return res


def svg_plot(series, path, ylabel, ymin, ymax, xlog=True, hlines=()):
    W, H, L, B = 640, 400, 70, 50
    xs = [p[0] for s in series for p in s["points"]]
    xmin, xmax = (math.log10(min(xs)), math.log10(max(xs))) if xlog else (min(xs), max(xs))
    xmin, xmax = math.floor(xmin), math.ceil(xmax)

    def X(x):
        v = math.log10(x) if xlog else x
        return L + (v - xmin) / (xmax - xmin) * (W - L - 20)

    def Y(y):
        return H - B - (y - ymin) / (ymax - ymin) * (H - B - 20)

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
           f'<rect x="0" y="0" width="{W}" height="{H}" fill="white"/>',
           f'<line x1="{L}" y1="{H-B}" x2="{W-20}" y2="{H-B}" stroke="black"/>',
           f'<line x1="{L}" y1="20" x2="{L}" y2="{H-B}" stroke="black"/>']
    for e in range(int(xmin), int(xmax) + 1):
        out.append(f'<text x="{X(10**e):.1f}" y="{H-B+18}" text-anchor="middle">1e{e}</text>')
    for k in range(6):
        y = ymin + k * (ymax - ymin) / 5
        out.append(f'<text x="{L-8}" y="{Y(y)+4:.1f}" text-anchor="end">{y:.2f}</text>')
    out.append(f'<text x="{(L+W)/2}" y="{H-10}" text-anchor="middle">Ad</text>')
    out.append(f'<text x="18" y="{H/2}" transform="rotate(-90 18 {H/2})" text-anchor="middle">{ylabel}</text>')
    for value, label in hlines:
        out.append(f'<line x1="{L}" y1="{Y(value):.1f}" x2="{W-20}" y2="{Y(value):.1f}" stroke="gray" stroke-dasharray="4 3"/>')
        out.append(f'<text x="{W-24}" y="{Y(value)-4:.1f}" text-anchor="end" fill="gray">{label}</text>')
    for k, s in enumerate(series):
        out.append(f'<g id="series-{s["id"]}" fill="{s["color"]}">')
        for x, y, filled in s["points"]:
            fill = s["color"] if filled else "none"
            out.append(f'<circle cx="{X(x):.1f}" cy="{Y(y):.1f}" r="4" fill="{fill}" stroke="{s["color"]}"/>')
        out.append(f'<text x="{L+10}" y="{30+16*k}">{s["label"]}</text></g>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--adhpackd", default=os.path.join(ROOT, "build/server/adhpackd"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--count", type=int, default=100)
    ap.add_argument("--box", type=float, default=5)
    ap.add_argument("--phi0", type=float, default=0.05)
    ap.add_argument("--preset", default="draft")
    ap.add_argument("--points", type=int, default=12)
    ap.add_argument("--out", default=os.path.join(ROOT, "docs"))
    # The paper's regime is Fr >> 1 (gravity under 3 %). A tall dilute column breaks that for large
    # spheres at high Ad (r = 10 um, Ad = 50: Fr = 0.6, gravity doubles the impact speed), so the
    # adhesive runs switch gravity off; the w = 0 references keep it, as nothing else holds them.
    ap.add_argument("--adhesive-gravity", action="store_true", help="keep gravity on in the adhesive runs")
    a = ap.parse_args()

    radii = [1.0, 5.0, 10.0]
    ads = [0.05 * (100 / 0.05) ** (k / (a.points - 1)) for k in range(a.points)]
    jobs = []
    for k, ad in enumerate(ads):
        for seed in (1, 2):
            r = radii[(k + seed) % 3]
            s = base_spec(seed, r, a.count, a.box, a.phi0, a.preset)
            s["deposition"]["adhesion_number"] = ad
            s["model"] = {"gravity": a.adhesive_gravity}
            jobs.append(("adhesive", s))
    for label, mu in (("frictionless", 0.0), ("frictional", 0.5)):
        for seed in (1, 2):
            s = base_spec(seed, 5.0, a.count, a.box, a.phi0, a.preset)
            s["deposition"]["velocity_m_s"] = 0.5
            s["material"] = {"work_of_adhesion_mJ_m2": 0, "friction_coefficient": mu}
            jobs.append((label, s))

    t0 = time.time()
    with cf.ThreadPoolExecutor(a.jobs) as pool:
        results = list(pool.map(lambda j: (j[0], j[1], run(a.adhpackd, j[1])), jobs))
    total = time.time() - t0

    rows, points = [], {"phi": {}, "z": {}}
    for kind, spec, res in results:
        ok = res.get("_exit") == 0 and res.get("phi") is not None
        row = {"kind": kind, "ad": res.get("ad"), "r": spec["particles"]["radius_um"], "seed": spec["seed"],
               "u0": res.get("velocity_m_s"), "w": spec.get("material", {}).get("work_of_adhesion_mJ_m2", 30),
               "mu": spec.get("material", {}).get("friction_coefficient", 0.3),
               "gravity": spec.get("model", {}).get("gravity", True), "fr": res.get("froude"),
               "phi": res.get("phi"), "phi_v": res.get("phi_voronoi"), "z": res.get("z_mean"),
               "settled": res.get("settled"), "wall": res.get("_wall_s"), "error": res.get("error", ""), "ok": ok}
        rows.append(row)
        if kind == "adhesive" and ok:
            for key in ("phi", "z"):
                points[key].setdefault(row["r"], []).append((row["ad"], row[key], bool(row["settled"])))

    def fmt(x, spec=".4f"):
        return "—" if x is None else format(x, spec)

    settled_adh = [r for r in rows if r["kind"] == "adhesive" and r["ok"] and r["settled"]]
    high = sorted([r for r in settled_adh if r["ad"] > 1], key=lambda r: r["ad"])
    low = [r for r in settled_adh if r["ad"] < 1]
    refs = {k: [r for r in rows if r["kind"] == k and r["ok"]] for k in ("frictionless", "frictional")}
    near100 = [r for r in settled_adh if r["ad"] > 50]
    checks = []

    def check(name, passed, evidence):
        checks.append((name, "met" if passed else ("not met" if passed is not None else "not established"), evidence))

    if len(high) >= 3:
        ph = [r["phi"] for r in high]
        falls = all(ph[i + 1] <= ph[i] + 0.03 for i in range(len(ph) - 1))
        check("Ad > 1: φ falls monotonically with Ad within noise (0.03)", falls, ", ".join(f"{r['ad']:.3g}: {r['phi']:.3f}" for r in high))
    else:
        check("Ad > 1: φ falls monotonically with Ad", None, f"only {len(high)} settled runs with Ad > 1")
    if near100:
        best = min(near100, key=lambda r: abs(math.log(r["ad"] / 100)))
        check("φ at Ad ≈ 100 within 0.154 ± 0.03", abs(best["phi"] - 0.154) <= 0.03, f"Ad {best['ad']:.3g}: φ = {best['phi']:.3f}")
        zmin = min(r["z"] for r in settled_adh)
        check("lowest Z within 2.25 ± 0.3", abs(zmin - 2.25) <= 0.3, f"lowest settled Z = {zmin:.3f}")
    else:
        check("φ at Ad ≈ 100 within 0.154 ± 0.03", None, "no settled run with Ad > 50")
    if low:
        check("Ad < 1: φ in [0.53, 0.66] and Z in [4, 6.5]",
              all(0.53 <= r["phi"] <= 0.66 and 4 <= r["z"] <= 6.5 for r in low),
              ", ".join(f"{r['ad']:.3g}: φ {r['phi']:.3f}, Z {r['z']:.2f}" for r in low))
    else:
        check("Ad < 1: φ in [0.53, 0.66] and Z in [4, 6.5]", None, "no settled run with Ad < 1")
    for k, lo, hi, zlo, zhi in (("frictionless", 0.62, 0.655, 5.6, 6.4), ("frictional", 0.54, 0.60, 4, 5)):
        rs = [r for r in refs[k] if r["settled"]]
        check(f"{k}: φ in [{lo}, {hi}], Z in [{zlo}, {zhi}]",
              all(lo <= r["phi"] <= hi and zlo <= r["z"] <= zhi for r in rs) if rs else None,
              ", ".join(f"φ {r['phi']:.3f}, Z {r['z']:.2f}" for r in refs[k]) or "no run finished")

    colors = {1.0: "#1f77b4", 5.0: "#d62728", 10.0: "#2ca02c"}
    for key, label, lo, hi, lines in (("phi", "φ", 0.0, 0.7, ((0.64, "RCP"), (0.55, "RLP"), (0.154, "paper Ad=96"))),
                                      ("z", "Z", 0.0, 7.0, ((6, "Z=6"), (4, "Z=4"), (2.25, "paper lowest"))) ):
        series = [{"id": f"r{int(r)}um", "label": f"r = {r:g} µm (open: not settled)", "color": colors[r], "points": pts}
                  for r, pts in sorted(points[key].items())]
        if series:
            svg_plot(series, os.path.join(a.out, f"reproduction_{key}.svg"), label, lo, hi, hlines=lines)

    with open(os.path.join(a.out, "reproduction.md"), "w") as f:
        f.write("# Reproduction of φ(Ad) and Z(Ad)\n\n")
        f.write(f"Produced by `python3 tests/bench/reproduce_ad_sweep.py --jobs {a.jobs} --count {a.count} --box {a.box} "
                f"--phi0 {a.phi0} --preset {a.preset} --points {a.points}{' --adhesive-gravity' if a.adhesive_gravity else ''}` on {time.strftime('%Y-%m-%d')} "
                f"({os.cpu_count()} cores, {total/60:.1f} min wall). Each run is capped at {MAX_STEPS:,} steps; "
                "a capped run is marked not settled and its φ, Z are of an unsettled bed.\n\n")
        f.write(f"Scene: {a.count} spheres, box {a.box:g} r_p, φ0 = {a.phi0}, fidelity preset `{a.preset}`; "
                "material defaults of MODEL.md (8). The paper's box is 20 r_p with 1000 spheres; this sweep is "
                "smaller so that it finishes in about an hour on 2 cores.\n\n")
        f.write("## Targets\n\n| target | verdict | evidence |\n|---|---|---|\n")
        for name, verdict, ev in checks:
            f.write(f"| {name} | {verdict} | {ev} |\n")
        f.write("\n![φ(Ad)](reproduction_phi.svg)\n\n![Z(Ad)](reproduction_z.svg)\n\n")
        f.write("## Runs\n\n| kind | Ad | r_p (µm) | seed | U0 (m/s) | Fr | gravity | w (mJ/m²) | μ | φ | φ_voronoi | Z | settled | wall (s) | error |\n")
        f.write("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")
        for r in sorted(rows, key=lambda r: (r["kind"], r["ad"] or 0, r["seed"])):
            f.write(f"| {r['kind']} | {fmt(r['ad'], '.3g')} | {r['r']:g} | {r['seed']} | {fmt(r['u0'], '.3g')} | "
                    f"{fmt(r['fr'], '.2g')} | {'on' if r['gravity'] else 'off'} | {r['w']:g} | "
                    f"{r['mu']:g} | {fmt(r['phi'])} | {fmt(r['phi_v'])} | {fmt(r['z'], '.3f')} | {r['settled']} | "
                    f"{fmt(r['wall'], '.0f')} | {r['error'][:80]} |\n")
    print(f"wrote {a.out}/reproduction.md in {total/60:.1f} min")
    for name, verdict, ev in checks:
        print(f"{verdict:>16}: {name} ({ev})")


if __name__ == "__main__":
    sys.exit(main())
