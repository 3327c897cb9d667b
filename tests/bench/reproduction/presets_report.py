#!/usr/bin/env python3
"""The presets' trade at the paper's scale (issue 18): each variant against the reference preset on the
same beds, from the campaign's runs.

Variants (docs/data/reproduction/<set>.jsonl): `reference` (full stiffness, fixed step, the converged
answer), `standard_beside_reference` (`standard`: full stiffness, adaptive step at delta_C / 10, split by
the preset table's revision: s = 1 until 2026-12-18b, s = 2 since; `standard_s2_beside_reference` the
same s = 2 with its knobs by hand),
`draft_beside_reference` (`draft`: the reduction with that step) and `full_stiffness_adaptive` (the
reference's knobs with the adaptive step at its first crossing, delta_C / 5), at N = 1000, L = 20 r_p, the
inlet protocol. Per point (r_p, Ad) and variant: phi and
Z (mean and standard error over seeds), the difference of means from the reference with its standard
error, and the speed-up in stepped steps and in wall time (geometric means over seeds with a reference
run). Writes the table between the markers of docs/fidelity.md.

  python3 tests/bench/reproduction/presets_report.py
"""
import math
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from adaptive_report import diff_se, ratio, with_cost, write_block  # noqa: E402
from report import DOCS, good, load, mean_se, pm, used_time_step_factor  # noqa: E402

BEGIN, END = "<!-- presets-paper-scale:begin -->", "<!-- presets-paper-scale:end -->"
REFERENCE = "reference"
# (set, the time-step factor its runs used or None for any, label). `standard_beside_reference` holds
# `standard` of two tables: s = 1 until 2026-12-18b (the 1 um runs), s = 2 since; before it became the
# preset, s = 2 was run with its knobs by hand (`standard_s2_beside_reference`).
VARIANTS = [("reference", None, "`reference`: λ = 1, fixed step"),
            ("standard_beside_reference", 1.0, "`standard` of 2026-12-18: λ = 1, adaptive δ_C/10, s = 1"),
            ("standard_beside_reference", 2.0, "`standard`: λ = 1, adaptive δ_C/10, s = 2"),
            ("standard_s2_beside_reference", None, "`standard`'s knobs by hand before 2026-12-18b: λ = 1, adaptive δ_C/10, s = 2"),
            ("draft_beside_reference", None, "`draft`: λ by the speed rule, adaptive δ_C/10, s = 2"),
            ("draft_candidate_beside_reference", None, "`draft`'s rule by hand before 2026-12-18c (λ 1 at Ad 3, 0.17 at Ad 50)"),
            ("draft_2026_12_18_beside_reference", None, "`draft` of 2026-12-18: λ 1e-2 guarded, adaptive δ_C/10, s = 1"),
            ("full_stiffness_adaptive", None, "λ = 1, adaptive δ_C/5"),
            ("lambda01_s2_beside_reference", None, "λ = 0.1, adaptive δ_C/10, s = 2, rest 1e-6")]


def runs_by_point(name, factor=None):
    out = {}
    recs = [r for r in load(name) if factor is None or used_time_step_factor(r.get("result")) == factor]
    for x in good([with_cost(r) for r in recs]):
        out.setdefault((x["r"], x["ad"]), {})[x["seed"]] = x
    return out


# The presets among the variants: their runs are held-out seeds for the bounds the 100-sphere study set.
PRESETS = ("standard_beside_reference", "draft_beside_reference")


def per_seed_against_bound(paired):
    """The largest |Δφ| and |ΔZ| of one seed against the reference's same seed, beside the bound the
    preset's results carry (a per-bed bound, so per seed is the comparison), and whether it holds."""
    if not paired:
        return "—"
    dphi = max(abs(x["phi"] - f["phi"]) for f, x in paired)
    dz = max(abs(x["z"] - f["z"]) for f, x in paired)
    bphi, bz = paired[0][1]["phi_bound"], paired[0][1]["z_bound"]
    if bphi is None or bz is None:
        return f"{dphi:.4f} / {dz:.3f} (no bound)"
    holds = "holds" if dphi <= bphi and dz <= bz else "**exceeded**"
    return f"{dphi:.4f} / {dz:.3f} ({bphi:g} / {bz:g}: {holds})"


def geo_mean(xs):
    return math.exp(statistics.fmean(math.log(x) for x in xs)) if xs else None


def table():
    data = {(name, rev): runs_by_point(name, rev) for name, rev, _ in VARIANTS}
    ref = data[(REFERENCE, None)]
    lines = ["| r_p µm, Ad | variant | seeds | φ | Z | Δφ vs reference (Δ/SE) | ΔZ vs reference (Δ/SE) | "
             "largest per-seed \\|Δφ\\| / \\|ΔZ\\| (preset's bound) | speed-up in steps | in wall time |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    points = sorted(set().union(*(d.keys() for d in data.values())))
    for point in points:
        for name, rev, label in VARIANTS:
            runs = data[(name, rev)].get(point, {})
            if not runs:
                continue
            phis, zs = [x["phi"] for x in runs.values()], [x["z"] for x in runs.values()]
            rref = ref.get(point, {})
            dphi, sphi = diff_se([x["phi"] for x in rref.values()], phis) if name != REFERENCE else (None, None)
            dz, sz = diff_se([x["z"] for x in rref.values()], zs) if name != REFERENCE else (None, None)
            paired = [(rref[s], x) for s, x in runs.items() if s in rref]
            steps = geo_mean([f["stepped"] / x["stepped"] for f, x in paired]) if name != REFERENCE else None
            wall = geo_mean([f["wall"] / x["wall"] for f, x in paired]) if name != REFERENCE else None
            held_out = per_seed_against_bound(paired) if name in PRESETS else "—"
            lines.append(f"| {point[0]:g}, {point[1]:g} | {label} | {len(runs)} | {pm(*mean_se(phis))} | {pm(*mean_se(zs))} | "
                         f"{'—' if dphi is None else pm(dphi, sphi, '.4f') + ratio(dphi, sphi)} | "
                         f"{'—' if dz is None else pm(dz, sz) + ratio(dz, sz)} | {held_out} | "
                         f"{'—' if steps is None else format(steps, '.2f') + '×'} | "
                         f"{'—' if wall is None else format(wall, '.2f') + '×'} |")
    return "\n".join(lines)


def main():
    text = table()
    body = (f"{text}\n\nWritten by `python3 tests/bench/reproduction/presets_report.py` from "
             "`docs/data/reproduction/{" + ",".join(dict.fromkeys(name for name, _, _ in VARIANTS)) + "}.jsonl` (settled runs with a valid analysis; a difference needs two "
             "seeds on each side for its SE). Wall times of the two sides come from different hours of a shared "
             "2-core machine: the step ratio is the measure.")
    write_block(os.path.join(DOCS, "fidelity.md"), BEGIN, END, body, "The presets at the paper's scale")
    print(text)


if __name__ == "__main__":
    main()
