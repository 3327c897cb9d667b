#!/usr/bin/env python3
"""The adaptive time step against the fixed one at the paper's scale (issue 18), from the campaign's runs.

Pairs each run of docs/data/reproduction/adaptive.jsonl (fidelity.adaptive_time_step true) with the
fixed-step run of the same seed, radius, w, Ad and arrival rate (campaign, convergence at
phi_in = 0.01, fixed_beside_adaptive), and writes the table between the markers of docs/fidelity.md:
per Ad, phi and Z of both (mean and standard error over seeds), their mean difference against the
standard error of that difference, and the steps and wall time saved. A point with fewer than three
pairs, or an unsettled run, is reported as not established.

  python3 tests/bench/reproduction/adaptive_report.py
"""
import math
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from report import DOCS, good, load, mean_se, pm, row  # noqa: E402

BEGIN, END = "<!-- adaptive-step:begin -->", "<!-- adaptive-step:end -->"


def with_cost(rec):
    x = row(rec)
    r = rec["result"]
    x["stepped"] = r["steps"] - r.get("coasting", {}).get("steps", 0)
    x["steps"] = r["steps"]
    x["adaptive"] = bool(r.get("time_step", {}).get("adaptive"))
    x["code"] = r.get("provenance", {}).get("code_version")
    fid = rec["spec"]["fidelity"]  # the knobs but the step's: a fixed and an adaptive run of one family pair
    x["family"] = (fid["preset"], fid.get("rest_energy_fraction"), fid.get("stiffness_reduction"))
    return x


def key(x):
    return (x["seed"], x["r"], x["w"], x["ad"], x["phi_in"], x["n"], x["box"], x["family"])


def pairs_by_ad(name="adaptive"):
    fixed = {}
    for fixed_set in ("campaign_until_2026_12_18", "convergence", "fixed_beside_adaptive"):
        for x in good([with_cost(r) for r in load(fixed_set)]):
            if not x["adaptive"]:
                fixed.setdefault(key(x), x)
    out = {}
    for rec in load(name):
        a = with_cost(rec)
        f = fixed.get(key(a))
        out.setdefault(a["ad"], []).append((f, a))
    return out


def diff_se(xs, ys):
    """Mean of ys minus mean of xs and the standard error of that difference (independent seeds)."""
    mx, sx = mean_se(xs)
    my, sy = mean_se(ys)
    if mx is None or my is None or sx is None or sy is None:
        return None, None
    return my - mx, math.sqrt(sx * sx + sy * sy)


def ratio(d, se):
    return "" if d is None or not se else f" ({d / se:+.1f})"


def table(name="adaptive"):
    lines = ["| Ad | seeds (pairs) | φ fixed | φ adaptive | Δφ ± SE of Δ (Δ/SE) | Z fixed | Z adaptive | ΔZ ± SE of Δ (Δ/SE) | "
             "stepped steps fixed / adaptive | wall fixed / adaptive | verdict |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    verdicts = []
    for ad, pairs in sorted(pairs_by_ad(name).items()):
        done = [(f, a) for f, a in pairs if f is not None and a["settled"] and a["valid"]]
        missing = len(pairs) - len(done)
        # Seeds are independent samples: the means use every settled run of each side, paired or not
        # (the SE of the difference treats them as independent); the cost ratios use the pairs.
        alone = [a for f, a in pairs if f is None and a["settled"] and a["valid"]]
        fp, ap = [f["phi"] for f, _ in done], [a["phi"] for _, a in done] + [a["phi"] for a in alone]
        fz, az = [f["z"] for f, _ in done], [a["z"] for _, a in done] + [a["z"] for a in alone]
        dphi, sphi = diff_se(fp, ap)
        dz, sz = diff_se(fz, az)
        steps = statistics.fmean(f["stepped"] / a["stepped"] for f, a in done) if done else None
        wall = statistics.fmean(f["wall"] / a["wall"] for f, a in done) if done else None
        if len(done) < 3 or dphi is None:
            verdict = f"not established ({len(done)} settled pairs{', ' + str(missing) + ' without a fixed twin or unsettled' if missing else ''})"
        else:
            worst = max(abs(dphi) / sphi if sphi else math.inf, abs(dz) / sz if sz else math.inf)
            if worst <= 1.0:
                verdict = "unchanged (|Δ| ≤ SE of Δ for φ and Z)"
            elif worst <= 2.0:
                verdict = "not shown unchanged: SE < |Δ| ≤ 2 SE (more seeds decide whether it is a shift)"
            else:
                verdict = "shifted: |Δ| > 2 SE of Δ"
        verdicts.append((ad, verdict))
        lines.append(f"| {ad:g} | {len(done)}{' (+' + str(len(alone)) + ' adaptive)' if alone else ''} | {pm(*mean_se(fp))} | {pm(*mean_se(ap))} | {pm(dphi, sphi, '.4f')}{ratio(dphi, sphi)} | "
                     f"{pm(*mean_se(fz))} | {pm(*mean_se(az))} | {pm(dz, sz)}{ratio(dz, sz)} | "
                     f"{'—' if steps is None else format(steps, '.2f') + '×'} | "
                     f"{'—' if wall is None else format(wall, '.2f') + '×'} | {verdict} |")
    return "\n".join(lines), verdicts


def half_step_table():
    """Per Ad with fixed_half_step runs: the fixed rule at s = 1, at s = 0.5 and the adaptive step on the
    same seeds; each set against the half step, which is the nearer to converged of the two fixed ones."""
    half = {key(x): x for x in good([with_cost(r) for r in load("fixed_half_step")])}
    if not half:
        return "", []
    lines = ["| Ad | seeds | Z fixed (s = 1) | Z fixed (s = 0.5) | Z adaptive | Z fixed − half (Δ/SE) | Z adaptive − half (Δ/SE) | "
             "φ fixed − half | φ adaptive − half |", "|---|---|---|---|---|---|---|---|---|"]
    verdicts = []
    for ad, pairs in sorted(pairs_by_ad().items()):
        rows = [(f, a, half.get(key(a))) for f, a in pairs if f is not None and a["settled"] and a["valid"]]
        rows = [t for t in rows if t[2] is not None]
        if not rows:
            continue
        fz, az, hz = ([t[i]["z"] for t in rows] for i in range(3))
        fp, ap, hp = ([t[i]["phi"] for t in rows] for i in range(3))
        dfz, sfz = diff_se(hz, fz)
        daz, saz = diff_se(hz, az)
        dfp, sfp = diff_se(hp, fp)
        dap, sap = diff_se(hp, ap)
        lines.append(f"| {ad:g} | {len(rows)} | {pm(*mean_se(fz))} | {pm(*mean_se(hz))} | {pm(*mean_se(az))} | "
                     f"{pm(dfz, sfz)}{ratio(dfz, sfz)} | {pm(daz, saz)}{ratio(daz, saz)} | "
                     f"{pm(dfp, sfp, '.4f')}{ratio(dfp, sfp)} | {pm(dap, sap, '.4f')}{ratio(dap, sap)} |")
        verdicts.append((ad, dfz, sfz, daz, saz))
    return "\n".join(lines), verdicts


def write_block(path, begin, end, body, heading):
    """Puts `body` between the markers `begin` and `end` of the document at `path`, replacing what was
    there, or appends it with the markers under a new `heading` where they are not yet."""
    block = f"{begin}\n{body}\n{end}"
    doc = open(path).read()
    if begin in doc:
        doc = doc[:doc.index(begin)] + block + doc[doc.index(end) + len(end):]
    else:
        doc = doc.rstrip("\n") + f"\n\n## {heading}\n\n" + block + "\n"
    with open(path, "w") as f:
        f.write(doc)


def main():
    text, verdicts = table()
    tenth_text, tenth_verdicts = table("adaptive_tenth")
    if tenth_verdicts:
        text += ("\n\nThe adaptive step with a crossing of δ_C/10 (`fidelity.adaptive_crossing_fraction` 0.1, "
                 "`docs/data/reproduction/adaptive_tenth.jsonl`) against the same fixed runs:\n\n" + tenth_text)
        verdicts += [(f"{ad:g} (δ_C/10)", v) for ad, v in tenth_verdicts]
    half_text, half_verdicts = half_step_table()
    if half_text:
        text += ("\n\nThe fixed rule at half its step (`time_step_factor` 0.5, `docs/data/reproduction/fixed_half_step.jsonl`) "
                 "on the same seeds, as the nearer-to-converged reference for both:\n\n" + half_text)
    body = (f"{text}\n\nWritten by `python3 tests/bench/reproduction/adaptive_report.py` from "
             "`docs/data/reproduction/adaptive.jsonl` and the fixed-step runs it pairs with (same seed, r_p, w, Ad, "
             "arrival rate, N, box and preset). Steps are the stepped ones (coasting excluded); wall times of the "
             "two sides come from different hours of a shared 2-core machine, so the step ratio is the measure, "
             "the wall ratio an indication.")
    write_block(os.path.join(DOCS, "fidelity.md"), BEGIN, END, body, "The adaptive time step at the paper's scale")
    print(text)
    for ad, v in verdicts:
        print(f"Ad {ad if isinstance(ad, str) else format(ad, 'g')}: {v}")
    for ad, dfz, sfz, daz, saz in half_verdicts:
        print(f"Ad {ad:g}: Z against the half step: fixed {dfz:+.3f} +- {sfz or 0:.3f}, adaptive {daz:+.3f} +- {saz or 0:.3f}")


if __name__ == "__main__":
    main()
