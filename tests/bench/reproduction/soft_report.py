#!/usr/bin/env python3
"""The soft campaign's verdict (docs/soft-campaign.md), from docs/data/reproduction/soft.jsonl.

Rewrites the page's "## The verdict" section (everything after that heading) and leaves the
prediction above it as it was written, before the runs. Per (E, r_p, w, Ad) cell: the seed mean of
phi and Z and their standard error; per Ad: the spread of the cell means (largest minus smallest),
over both moduli and per modulus; each of the three predictions judged against its own number;
phi against (ln Ad, ln a0/R) and against ln Ad alone by least squares, with the residual RMS beside
the seed scatter; and the stiffness set's E 1e8 runs, made before the dashpot bound, against the
same specs here.

  python3 tests/bench/reproduction/soft_report.py [--adhpackd build/server/adhpackd]
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign  # noqa: E402

ROOT = campaign.ROOT
PAGE = os.path.join(ROOT, "docs", "soft-campaign.md")
HEADING = "## The verdict"


def cell_of(spec):
    return (spec["material"]["youngs_modulus_Pa"], spec["particles"]["radius_um"],
            spec["material"]["work_of_adhesion_mJ_m2"], spec["deposition"]["adhesion_number"])


def a0_over_R(adhpackd, youngs, r, w, cache):
    key = (youngs, r, w)
    if key not in cache:
        spec = campaign.deposition(1, r, ad=10.0, w_mJ=w, youngs=youngs)
        p = subprocess.run([adhpackd, "run", "--estimate", "-"], input=json.dumps(spec), capture_output=True, text=True,
                           check=True)
        cache[key] = json.loads(p.stdout)["model"]["zero_load_radius_m"] / (0.5 * r * 1e-6)
    return cache[key]


def mean_se(xs):
    m = statistics.fmean(xs)
    return m, (statistics.stdev(xs) / math.sqrt(len(xs)) if len(xs) > 1 else None)


def least_squares(rows, columns):
    """Coefficients of y = sum(c_k x_k) by the normal equations (Gaussian elimination), and the
    residual RMS. rows: (y, [x_1..x_k])."""
    k = len(columns)
    a = [[sum(x[i] * x[j] for _, x in rows) for j in range(k)] + [sum(y * x[i] for y, x in rows)] for i in range(k)]
    for i in range(k):
        p = max(range(i, k), key=lambda r: abs(a[r][i]))
        a[i], a[p] = a[p], a[i]
        for r in range(k):
            if r != i:
                f = a[r][i] / a[i][i]
                a[r] = [u - f * v for u, v in zip(a[r], a[i])]
    coef = [a[i][k] / a[i][i] for i in range(k)]
    rms = math.sqrt(statistics.fmean((y - sum(c * v for c, v in zip(coef, x))) ** 2 for y, x in rows))
    return coef, rms


def unknowns_table(soft_recs):
    """The paper's unknowns one at a time (the unknowns sets) against the same cell of the soft set: the
    seed-mean phi and Z, and the change from the soft set's cell. `unknowns`: 5 um, w 30, E 1e8 at Ad 3,
    10, 30; `unknowns_plateau`: 1 um, w 30, E 1e8 at Ad 96, where the paper's phi is 0.154."""
    recs = [r for n in ("unknowns", "unknowns_plateau") for r in campaign.records(n)
            if (r.get("result") or {}).get("phi") is not None]
    if not recs:
        return []

    def cell(s):
        return (s["particles"]["radius_um"], s["deposition"]["adhesion_number"])

    base = {}
    for r in soft_recs:
        s = r["spec"]
        if s["material"]["work_of_adhesion_mJ_m2"] == 30.0 and s["material"]["youngs_modulus_Pa"] == 1e8 and \
                r["result"].get("phi") is not None:
            base.setdefault(cell(s), []).append((r["result"]["phi"], r["result"]["z_mean"]))
    groups = {}
    for r in recs:
        s = r["spec"]
        changed = next(((sec, k, v) for sec, k, v in campaign.UNKNOWNS if s[sec].get(k) == v), None)
        if changed:
            groups.setdefault(cell(s) + (changed[1], changed[2]), []).append((r["result"]["phi"], r["result"]["z_mean"]))
    lines = ["The paper's unknowns one at a time (sets `unknowns`: 5 µm, w 30, E 1e8 Pa at Ad 3–30, and "
             "`unknowns_plateau`: 1 µm, w 30, E 1e8 Pa at Ad 96; two seeds), against the same cell of the soft set "
             f"({len(recs)} runs):", "",
             "| r_p (µm) | Ad | changed | φ | Δφ | Z | ΔZ |", "|---|---|---|---|---|---|---|"]
    for (r_p, ad, key, value), v in sorted(groups.items(), key=lambda kv: (-kv[0][1], kv[0][2], str(kv[0][3]))):
        phi, z = statistics.fmean(p for p, _ in v), statistics.fmean(z for _, z in v)
        b = base.get((r_p, ad))
        dphi = f"{phi - statistics.fmean(p for p, _ in b):+.3f}" if b else "—"
        dz = f"{z - statistics.fmean(x for _, x in b):+.2f}" if b else "—"
        shown = f"{value:g}" if isinstance(value, (int, float)) else value
        lines.append(f"| {r_p:g} | {ad:g} | {key} = {shown} | {phi:.3f} | {dphi} | {z:.2f} | {dz} |")
    plateau = [(phi, key, value) for (r_p, ad, key, value), v in groups.items() if ad == 96.0
               for phi in [statistics.fmean(p for p, _ in v)]]
    b96 = base.get((1.0, 96.0))
    if plateau and b96:
        lowest = min(plateau)
        shown = f"{lowest[2]:g}" if isinstance(lowest[2], (int, float)) else lowest[2]
        lines += ["", f"At Ad 96 the soft set's cell is at φ {statistics.fmean(p for p, _ in b96):.3f}; the lowest of the "
                  f"unknowns is {lowest[1]} = {shown} at {lowest[0]:.3f}, against the paper's 0.154 ± 0.03."]
    lines += ["", collapse_bound_text(groups, base, soft_recs), ""] + definitions_table(soft_recs)
    lines += ["", "Seeds differ by about 0.01 in φ here (the soft set's seed scatter); a change larger than about "
              "0.02 is the knob's. `damping_form = marshall` is Marshall's literal dashpot α√(m* k_N) in place of the "
              "calibrated α√(2 m* k_N) (weaker damping: a real restitution of 0.62 where 0.5 is asked; docs/physics.md "
              "(2.4)); its rows ran on a later binary than the others, which differs from theirs only by that knob.", ""]
    return lines


def whole_bed_phi(res):
    """φ of the whole bed: the 95 % of the spheres below the bed's top over the box up to that top
    (the floor's first layer included), 0.95 N (4/3) π r_p³ / (L² h_top)."""
    r, h, side, n = res["radius_um"] * 1e-6, res.get("bed_height_m"), res.get("box_side_m"), res.get("particle_count")
    if not (h and side and n):
        return None
    return 0.95 * n * 4.0 / 3.0 * math.pi * r ** 3 / (side * side * h)


def definitions_table(soft_recs):
    """The φ definition, the last of the paper's unknowns: per Ad over the soft set's runs, the Voronoi φ
    of the slab's spheres and the whole bed's φ, each minus the slab's φ every verdict here uses."""
    by_ad = {}
    for r in soft_recs:
        res = r["result"]
        if res.get("phi") is None or res.get("phi_voronoi") is None or not res.get("analysis_valid", True):
            continue
        bed = whole_bed_phi(res)
        if bed is not None:
            by_ad.setdefault(r["spec"]["deposition"]["adhesion_number"], []).append(
                (res["phi"], res["phi_voronoi"] - res["phi"], bed - res["phi"]))
    if not by_ad:
        return []
    lines = ["The φ definition (the soft set's runs): the slab's φ (docs/physics.md (5.1), every verdict here), the "
             "Voronoi φ of the same spheres, and the whole bed's φ (0.95 N (4/3)π r_p³ / (L² h_top), the floor's first "
             "layer included), as differences from the slab's:", "",
             "| Ad | runs | slab φ (mean) | Voronoi − slab (mean, range) | whole bed − slab (mean, range) |",
             "|---|---|---|---|---|"]
    for ad, v in sorted(by_ad.items()):
        dv, db = [x[1] for x in v], [x[2] for x in v]
        lines.append(f"| {ad:g} | {len(v)} | {statistics.fmean(x[0] for x in v):.3f} | {statistics.fmean(dv):+.3f} "
                     f"({min(dv):+.3f} to {max(dv):+.3f}) | {statistics.fmean(db):+.3f} ({min(db):+.3f} to {max(db):+.3f}) |")
    return lines + [""]


def collapse_bound_text(groups, base, soft_recs):
    """Whether an unknown could remove the spread at equal Ad: per Ad, the largest shift of φ any unknown
    made on the one cell it was measured on, beside the soft set's spread of cell means at that Ad."""
    cells = {}
    for r in soft_recs:
        res, sp = r["result"], r["spec"]
        if res.get("phi") is not None:
            key = (sp["material"]["youngs_modulus_Pa"], sp["particles"]["radius_um"], sp["material"]["work_of_adhesion_mJ_m2"])
            cells.setdefault(sp["deposition"]["adhesion_number"], {}).setdefault(key, []).append(res["phi"])
    parts = []
    for ad in sorted({k[1] for k in groups}):
        shifts = [(abs(statistics.fmean(p for p, _ in v) - statistics.fmean(p for p, _ in base[(r_p, a)])), key, value)
                  for (r_p, a, key, value), v in groups.items() if a == ad and (r_p, a) in base]
        means = [statistics.fmean(v) for v in cells.get(ad, {}).values()]
        if shifts and len(means) >= 2:
            big = max(shifts)
            parts.append(f"Ad {ad:g}: {big[0]:.3f} ({big[1]}) against a spread of {max(means) - min(means):.3f} over "
                         f"{len(means)} cells")
    if not parts:
        return ""
    return ("The largest shift of φ any unknown made, measured on one cell per Ad, beside the soft set's spread of cell "
            "means at that Ad: " + "; ".join(parts) + ". A knob that moves each cell by at most δ can narrow a "
            "spread by at most 2δ, so where the spread is larger than twice the shift no single unknown here makes "
            "the cells collapse (if it moves the other cells as it moved this one).")


def verdict(adhpackd):
    recs = [r for r in campaign.records("soft") if r.get("result", {}).get("settled") is not None]
    planned = len(campaign.run_sets()["soft"])
    cells = {}
    for r in recs:
        res = r["result"]
        if res.get("phi") is None or not res.get("analysis_valid", True):
            continue
        cells.setdefault(cell_of(r["spec"]), []).append((res["phi"], res["z_mean"], res.get("settled")))
    lines = [HEADING, ""]
    lines.append(f"Written by `tests/bench/reproduction/soft_report.py` from {len(recs)} of the {planned} planned runs"
                 f" ({sum(1 for r in recs if r['result'].get('settled') is False)} unsettled at their cap, kept and marked).")
    if len(recs) < planned:
        lines.append(f"**Provisional**: {planned - len(recs)} runs are still to come; a verdict below may change.")
    lines.append("")
    # Per-Ad spread of cell means.
    by_ad = {}
    for (youngs, r, w, ad), v in cells.items():
        by_ad.setdefault(ad, []).append(((youngs, r, w), statistics.fmean(p for p, _, _ in v), len(v)))
    lines += ["| Ad | cells | spread of φ (all) | E 1e8 | E 5e8 | lowest cell | highest cell |", "|---|---|---|---|---|---|---|"]
    spread = {}
    for ad in sorted(by_ad):
        items = by_ad[ad]
        lo, hi = min(items, key=lambda t: t[1]), max(items, key=lambda t: t[1])
        spread[ad] = hi[1] - lo[1]
        per_e = []
        for youngs in campaign.SOFT_MODULI:
            sub = [t[1] for t in items if t[0][0] == youngs]
            per_e.append(f"{max(sub) - min(sub):.3f} ({len(sub)})" if len(sub) > 1 else "—")
        name = lambda t: f"{t[0][1]:g} µm, w {t[0][2]:g}, E {t[0][0]:.0e}: {t[1]:.3f}"
        lines.append(f"| {ad:g} | {len(items)} | {spread[ad]:.3f} | {per_e[0]} | {per_e[1]} | {name(lo)} | {name(hi)} |")
    lines.append("")
    # The predictions, each against its own number.
    def judged(ok, have):
        return ("met" if ok else "not met") if have else "not established (no cell yet)"
    high = [spread[a] for a in spread if a >= 30]
    low = [spread[a] for a in spread if a <= 3]
    p96 = [statistics.fmean(p for p, _, _ in v) for (e, r, w, ad), v in cells.items() if ad == 96.0]
    z96 = [statistics.fmean(z for _, z, _ in v) for (e, r, w, ad), v in cells.items() if ad == 96.0]
    lines += ["| prediction | measured | verdict |", "|---|---|---|"]
    lines.append(f"| 1. spread ≤ 0.02 at Ad ≥ 30 | {', '.join(f'{s:.3f}' for s in high) or '—'} | "
                 f"{judged(bool(high) and max(high) <= 0.02, bool(high))} |")
    lines.append(f"| 2. spread ≥ 0.07 at Ad 1–3 | {', '.join(f'{s:.3f}' for s in low) or '—'} | "
                 f"{judged(bool(low) and min(low) >= 0.07, bool(low))} |")
    lines.append(f"| 3. φ(96) = 0.175 ± 0.01 in every cell | " +
                 (f"{min(p96):.3f}–{max(p96):.3f} over {len(p96)} cells, Z {min(z96):.2f}–{max(z96):.2f}" if p96 else "—") +
                 f" | {judged(bool(p96) and all(abs(p - 0.175) <= 0.01 for p in p96), bool(p96))} |")
    lines.append("")
    # The second number: fits of phi over the cells.
    cache, rows_ad, rows_two, scatter = {}, [], [], []
    for (youngs, r, w, ad), v in cells.items():
        x = a0_over_R(adhpackd, youngs, r, w, cache)
        for p, _, _ in v:
            rows_ad.append((p, [1.0, math.log(ad)]))
            rows_two.append((p, [1.0, math.log(ad), math.log(x)]))
        if len(v) > 1:
            scatter.append(statistics.variance([p for p, _, _ in v]))
    if len(rows_two) > 4:
        c1, rms1 = least_squares(rows_ad, [0, 1])
        c2, rms2 = least_squares(rows_two, [0, 1, 2])
        seed = math.sqrt(statistics.fmean(scatter)) if scatter else float("nan")
        lines.append(f"φ fitted over every settled run: φ = {c1[0]:.3f} {c1[1]:+.4f} ln Ad leaves a residual RMS of "
                     f"{rms1:.3f}; φ = {c2[0]:.3f} {c2[1]:+.4f} ln Ad {c2[2]:+.4f} ln(a0/R) leaves {rms2:.3f}; the seed "
                     f"scatter (pooled SD of seed pairs) is {seed:.3f}. A fit within the seed scatter needs no third number; "
                     f"{'the two-number fit is' if rms2 <= 1.5 * seed else 'neither fit is'} within 1.5 times it.")
        lines.append("")
    # Before and after the dashpot bound: the stiffness set's E 1e8 runs.
    before = {campaign.key_of(r["spec"]): r["result"] for r in campaign.records("stiffness")}
    pairs = [(r["spec"], before[r["key"]], r["result"]) for r in recs if r["key"] in before]
    if pairs:
        lines.append("The same specs before the dashpot bound (the stiffness set, which ran at 0.54–0.60 m_t/η_T) and now:")
        lines.append("")
        lines += ["| r_p, w, E, Ad, seed | φ before | φ now | Z before | Z now |", "|---|---|---|---|---|"]
        for s, b, a in sorted(pairs, key=lambda t: (t[0]["deposition"]["adhesion_number"], t[0]["seed"])):
            lines.append(f"| {s['particles']['radius_um']:g} µm, w {s['material']['work_of_adhesion_mJ_m2']:g}, "
                         f"E {s['material']['youngs_modulus_Pa']:.0e}, Ad {s['deposition']['adhesion_number']:g}, seed {s['seed']} | "
                         f"{b['phi']:.3f} | {a['phi']:.3f} | {b['z_mean']:.2f} | {a['z_mean']:.2f} |")
        lines.append("")
    lines += unknowns_table(recs)
    lines.append("Per cell (seed means, standard error over the seeds where there are two):")
    lines.append("")
    lines += ["| E | r_p | w | Ad | runs | φ | Z |", "|---|---|---|---|---|---|---|"]
    for (youngs, r, w, ad) in sorted(cells):
        v = cells[(youngs, r, w, ad)]
        pm, ps = mean_se([p for p, _, _ in v])
        zm, zs = mean_se([z for _, z, _ in v])
        lines.append(f"| {youngs:.0e} | {r:g} | {w:g} | {ad:g} | {len(v)} | {pm:.3f}" + (f" ± {ps:.3f}" if ps else "") +
                     f" | {zm:.2f}" + (f" ± {zs:.2f}" if zs else "") + " |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--adhpackd", default=os.path.join(ROOT, "build", "server", "adhpackd"))
    a = ap.parse_args()
    with open(PAGE) as f:
        page = f.read()
    head = page.split(HEADING)[0]
    with open(PAGE, "w") as f:
        f.write(head + verdict(a.adhpackd))


if __name__ == "__main__":
    main()
