#!/usr/bin/env python3
"""The presets' error bounds across the material a user may give (issue 32 §0), from the `bounds` set of
campaign.py: `standard` and `draft` beside `reference` on the same seeds at the paper's scale (N = 1000,
L = 20 r_p, the inlet), over restitution e 0.3-0.7, E 1e8-1e10 Pa and Ad 0.3-96 at 5 um, w 30 mJ/m², and
the LAMMPS inlet peer's own run (e 0.3, E 1e8 Pa, nu 0.3, Ad 96, gravity on, seed 9623), where `standard`
once gave a bed twice as dense as `reference`.

Also the presets against bed size (set `bounds_size`, issue 34): whether a stated bound holds on a
slab smaller than the ones it was measured on, and the bound a result states now.

Per cell and preset: phi and Z of each seed, the per-seed difference from `reference`'s same seed, and
whether it lies within the bound the preset's result states (`phi_fidelity_bound`, `z_fidelity_bound`:
a per-bed bound, so the per-seed difference is the test). Writes the table between the markers of
docs/fidelity.md and prints it.

  python3 tests/bench/reproduction/bounds_report.py
"""
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign  # noqa: E402
from adaptive_report import write_block  # noqa: E402
from presets_report import geo_mean  # noqa: E402
from report import DOCS  # noqa: E402

BEGIN, END = "<!-- presets-material-space:begin -->", "<!-- presets-material-space:end -->"
PRESETS = ("standard", "draft")


def cell_of(spec):
    """(E, e, Ad, the peer's run or not): the material and scene a preset is judged on."""
    m = spec["material"]
    return (m.get("youngs_modulus_Pa", 1e10), m.get("restitution", 0.5), spec["deposition"]["adhesion_number"],
            "poisson_ratio" in m)


def runs():
    """{(cell, seed): {preset: result}} of the settled runs with a valid analysis."""
    out = {}
    for rec in campaign.records("bounds"):
        r = rec.get("result") or {}
        if r.get("phi") is None or not r.get("settled") or not r.get("analysis_valid", True):
            continue
        s = rec["spec"]
        out.setdefault((cell_of(s), s["seed"]), {})[s["fidelity"]["preset"]] = r
    return out


def cell_label(cell):
    youngs, e, ad, peer = cell
    return f"E {youngs:.0e}, e {e:g}, Ad {ad:g}" + (" (the LAMMPS peer's run: ν 0.3, gravity on)" if peer else "")


def stepped(r):
    return r["steps"] - (r.get("coasting") or {}).get("steps", 0)


def pairs_with_reference(data, key=None):
    """(key, preset, reference's result, preset's result) for each preset run with a reference run of the
    same key, in key order."""
    for k, by in sorted(data.items(), key=key):
        ref = by.get("reference")
        for p in PRESETS:
            if ref is not None and p in by:
                yield k, p, ref, by[p]


def table(data):
    lines = ["| cell (5 µm, w 30) | seed | `reference` φ / Z | preset | φ / Z | Δφ / ΔZ | stated bound | within | "
             "speed-up in steps |", "|---|---|---|---|---|---|---|---|---|"]
    worst = {p: [0.0, 0.0, 0, 0] for p in PRESETS}  # largest |dphi|, |dZ|, pairs, pairs outside
    for (cell, seed), p, ref, x in pairs_with_reference(data, key=lambda kv: (kv[0][0][3], kv[0][0], kv[0][1])):
        dphi, dz = x["phi"] - ref["phi"], x["z_mean"] - ref["z_mean"]
        bphi, bz = x.get("phi_fidelity_bound"), x.get("z_fidelity_bound")
        inside = bphi is not None and bz is not None and abs(dphi) <= bphi and abs(dz) <= bz
        w = worst[p]
        w[0], w[1], w[2], w[3] = max(w[0], abs(dphi)), max(w[1], abs(dz)), w[2] + 1, w[3] + (not inside)
        lines.append(f"| {cell_label(cell)} | {seed} | {ref['phi']:.3f} / {ref['z_mean']:.2f} | `{p}` | "
                     f"{x['phi']:.3f} / {x['z_mean']:.2f} | {dphi:+.3f} / {dz:+.2f} | "
                     f"{bphi if bphi is not None else '—'} / {bz if bz is not None else '—'} | "
                     f"{'yes' if inside else '**no**'} | {stepped(ref) / stepped(x):.1f}× |")
    return lines, worst


def summary(data, worst):
    planned = len(campaign.run_sets()["bounds"])
    done = sum(len(by) for by in data.values())
    out = [f"{done} of the {planned} planned runs are in (settled, valid analysis)."]
    have = {(cell, seed, preset) for (cell, seed), by in data.items() for preset in by}
    missing = sorted({(cell_of(sp), sp["seed"], sp["fidelity"]["preset"]) for sp in campaign.run_sets()["bounds"]} - have)
    if missing:
        out.append("Not run yet (the set resumes them): " + "; ".join(f"{cell_label(c)}, seed {seed}, `{preset}`"
                                                                   for c, seed, preset in missing) + ".")
    for p in PRESETS:
        big_phi, big_z, pairs, outside = worst[p]
        if not pairs:
            continue
        speed = geo_mean([stepped(by["reference"]) / stepped(by[p]) for by in data.values() if p in by and "reference" in by])
        out.append(f"`{p}`: {pairs} seed pairs, largest |Δφ| {big_phi:.3f} and |ΔZ| {big_z:.2f}; "
                   f"{'every pair within its stated bound' if not outside else f'{outside} outside its stated bound'}; "
                   f"{speed:.1f}× fewer steps than `reference` (geometric mean).")
    diffs = [by[p]["phi"] - by["reference"]["phi"] for by in data.values() for p in PRESETS if p in by and "reference" in by]
    if len(diffs) >= 2:
        out.append(f"Signed mean Δφ over every pair {statistics.fmean(diffs):+.4f} (SD {statistics.stdev(diffs):.4f}).")
    return " ".join(out)


SIZE_BEGIN, SIZE_END = "<!-- presets-bed-size:begin -->", "<!-- presets-bed-size:end -->"


def size_rows():
    """{(N, seed): {preset: result}} of the bounds_size set (3 um, E 3e9 Pa, w 25, Ad 8, L 20 r_p), every
    finished run (a bed too thin for a slab has no phi)."""
    out = {}
    for rec in campaign.records("bounds_size"):
        s = rec["spec"]
        out.setdefault((s["particles"]["count"], s["seed"]), {})[s["fidelity"]["preset"]] = rec.get("result") or {}
    return out


def size_table(rows):
    """Each preset against `reference` on the same seed at each bed size: the slab counts, the difference,
    the bound the run stated (the preset's alone, as the binary that ran it did) and the bound stated now
    (never below the count scatter of the preset's slab, `phi_count_error`)."""
    lines = ["| N | seed | slab spheres (reference / preset) | preset | Δφ / ΔZ | bound stated then | within | "
             "count scatter | bound stated now | within |", "|---|---|---|---|---|---|---|---|---|---|"]
    tally = {"then": [0, 0], "now": [0, 0]}
    for (n, seed), p, ref, x in pairs_with_reference(rows):
        if ref.get("phi") is None or x.get("phi") is None:
            lines.append(f"| {n} | {seed} | — | `{p}` | no slab: {x.get('analysis_reason') or ref.get('analysis_reason')} "
                         "| | | | | |")
            continue
        dphi, dz = x["phi"] - ref["phi"], x["z_mean"] - ref["z_mean"]
        then = x["phi_fidelity_bound"]
        scatter = x.get("phi_count_error") or 0.0
        now = max(then, scatter)
        ok_then, ok_now = abs(dphi) <= then, abs(dphi) <= now
        for k, ok in (("then", ok_then), ("now", ok_now)):
            tally[k][0] += 1
            tally[k][1] += ok
        lines.append(f"| {n} | {seed} | {ref['n_in_slab']} / {x['n_in_slab']} | `{p}` | {dphi:+.3f} / {dz:+.2f} | "
                     f"{then:g} | {'yes' if ok_then else '**no**'} | {scatter:.3f} | {now:.3f} | "
                     f"{'yes' if ok_now else '**no**'} |")
    summary = (f"Within the bound stated then: {tally['then'][1]} of {tally['then'][0]} pairs; within the bound "
               f"stated now: {tally['now'][1]} of {tally['now'][0]}.")
    return summary, lines


def main():
    rows = size_rows()
    if rows:
        size_summary, lines = size_table(rows)
        body = (size_summary + "\n\n" + "\n".join(lines) + "\n\nWritten by `python3 tests/bench/reproduction/bounds_report.py` "
                "from `docs/data/reproduction/bounds_size.jsonl` (set `bounds_size` of campaign.py: 3 µm, E 3e9 Pa, w 25 "
                "mJ/m², Ad 8, L 20 r_p, seeds 1-3). The count scatter is the seed scatter of φ the preset's slab predicts, "
                "c φ / √n (docs/physics.md (5.1)); a result states the larger of it and the preset's bound.")
        write_block(os.path.join(DOCS, "fidelity.md"), SIZE_BEGIN, SIZE_END, body, "The presets against bed size")
        print(body)
    data = runs()
    lines, worst = table(data)
    body = (summary(data, worst) + "\n\n" + "\n".join(lines) + "\n\nWritten by `python3 tests/bench/reproduction/bounds_report.py` "
            "from `docs/data/reproduction/bounds.jsonl` (set `bounds` of campaign.py; seeds 1 and 2 of each cell, the "
            "peer's seed 9623). A per-seed difference mixes any bias of the preset with the chaotic decorrelation of "
            "two trajectories of one seed, so it is the test a per-bed bound must pass.")
    write_block(os.path.join(DOCS, "fidelity.md"), BEGIN, END, body, "The presets across the material space")
    print(body)


if __name__ == "__main__":
    main()
