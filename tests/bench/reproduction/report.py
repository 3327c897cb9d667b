#!/usr/bin/env python3
"""Writes docs/reproduction.md and its figures from the campaign's runs (campaign.py).

Reads docs/data/reproduction/<set>.jsonl, and draws:
  docs/reproduction_convergence.svg  phi and Z against the inlet's arrival rate (the rate study)
  docs/reproduction_fig2.svg         phi against Ad, semi-log, markers per r_p and w, Z(Ad) inset
  docs/reproduction_fig3.svg         (Z, phi) of every settled adhesive run on the adhesive EOS with
                                     the fitted c3 and its band, and P(c) of three runs against theory
  docs/reproduction_fig1.svg         six packings coloured by contact number (from H5MD snapshots)
with the verdict table against the paper's figures. Nothing is tuned: a target missed is reported
as missed, a target without enough settled runs as not established.

  python3 tests/bench/reproduction/report.py [--build build]
"""
import argparse
import ast
import json
import math
import os
import re
import statistics
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import svg  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
DATA = os.path.join(ROOT, "docs", "data", "reproduction")
DOCS = os.path.join(ROOT, "docs")
RADIUS_MARKER = {1.0: "circle", 5.0: "square", 10.0: "triangle", 50.0: "diamond"}
W_COLOUR = {30.0: "#1f4e9c", 15.0: "#d1495b", 5.0: "#2a9d55", 0.0: "#555555"}


def load(name):
    path = os.path.join(DATA, name + ".jsonl")
    if not os.path.exists(path):
        return []
    out, seen = [], set()
    with open(path) as f:
        for line in f:
            if line.strip():
                rec = json.loads(line)
                if rec["key"] not in seen:
                    seen.add(rec["key"])
                    out.append(rec)
    return out


def fidelity_label(fid):
    """A run's fidelity as a reader should see it: the preset's name where only the preset is set; the
    knobs of `standard` until 2026-12-18 (campaign.reduced) by that name; else the preset and the knobs
    set by hand."""
    extra = {k: v for k, v in fid.items() if k != "preset"}
    if not extra:
        return fid["preset"]
    if fid["preset"] == "draft" and extra.get("rest_energy_fraction") == 1e-7:
        step = (f"adaptive δ_C/{1 / extra['adaptive_crossing_fraction']:.0f}" if extra.get("adaptive_time_step")
                else "fixed step")
        half = ", s 0.5" if extra.get("time_step_factor") == 0.5 else ""
        return f"standard of before 2026-12-18 (reduced λ), {step}{half}"
    return fid["preset"] + " + " + ", ".join(f"{k} {v}" for k, v in sorted(extra.items()))


# The campaign's fidelities: `standard` as its table stood on 2026-12-18 (s = 1; every 1 um run) and as it
# stands since 2026-12-18b (s = 2). At 1 um, Ad 3 and 50, both against `reference` on the same seeds:
# docs/fidelity.md, "The presets at the paper's scale".
STANDARD_2026_12_18 = "standard of 2026-12-18 (s 1)"
CAMPAIGN_FIDELITIES = ("standard", STANDARD_2026_12_18)
# The inlet's arrival rate the campaign runs at (the spec's default `inlet_volume_fraction`), and the
# rate study's rule: a halving of the rate that moves phi by less than this and Z by less than that.
CAMPAIGN_PHI_IN = 0.01
RATE_RULE_PHI, RATE_RULE_Z = 0.01, 0.05
# The companion study's random close packing regime starts at this phi.
RCP_PHI = 0.62


def run_fidelity(spec_fidelity, result):
    """fidelity_label, with `standard` named alone told apart by the knobs the run used (its result's
    model.fidelity): s = 1 is the table of 2026-12-18 (those runs' binaries predate `preset_revision`)."""
    label = fidelity_label(spec_fidelity)
    if label == "standard" and used_time_step_factor(result) == 1.0:
        return STANDARD_2026_12_18
    return label


def used_time_step_factor(result):
    return (((result or {}).get("model") or {}).get("fidelity") or {}).get("time_step_factor")


# The runs without adhesion stopped by the preset's energy fraction alone, before the weight's bound
# of docs/physics.md (4.5) (2026-12-22); the same specs and seeds as `no_adhesion`.
NO_ADHESION_BEFORE_WEIGHT_REST = "no_adhesion_before_2026_12_22_weight_rest"
FRICTIONLESS = "frictionless: φ ≤ 0.645, Z = 6 ± 0.3"


def frictionless_verdict(fl, before):
    """The frictionless reference: the settled runs under the weight's bound, then what the same seeds
    counted when the energy rule stopped them by the preset's fraction alone, and why (the probes)."""
    history = ""
    if before:
        zb, zbse = mean_se([x["z"] for x in before])
        history = (f". Before the weight's bound (`{NO_ADHESION_BEFORE_WEIGHT_REST}.jsonl`, the preset's 1e-7 of the "
                   f"arrivals' energy alone) the same seeds counted Z = {pm(zb, zbse)}: those beds still rang by more than "
                   "their contacts' overlaps" + frictionless_measured() + frictionless_rest_probe())
    if not fl:
        return FRICTIONLESS, "not established", "no settled frictionless run under the weight's bound yet" + history + frictionless_probe()
    m, se = mean_se([x["phi"] for x in fl])
    zm, zse = mean_se([x["z"] for x in fl])
    held = sum(1 for x in fl if x["rest_basis"] == "weight_overlap")
    evidence = (f"{len(fl)} run{'s' if len(fl) > 1 else ''}: φ = {pm(m, se)}, Z = {pm(zm, zse)}, ended by "
                + ", ".join(f"{x['by']} at {x['sim_ms']:.1f} ms" for x in fl)
                + f"; {held} of them with the energy rule held to the weight's bound (docs/physics.md (4.5))"
                + history + frictionless_probe())
    return FRICTIONLESS, "met" if m <= 0.645 and abs(zm - 6) <= 0.3 else "not met", evidence


def gap_z(probe):
    """Z by gap tolerance (r_p, as gap_z.py prints it) from a probe's lines: {"0": Z, "1e-06": Z, ...}."""
    return {line.split(" r_p")[0].split("<= ")[1]: float(line.split("Z = ")[1]) for line in probe["z_with_gap_tolerance"]
            if line.startswith("gap <=")}


def probe(name):
    path = os.path.join(DATA, "probes", name)
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def frictionless_measured():
    """Z of seed 1's frictionless bed stopped by the preset's fraction, with gap tolerances, from its snapshot
    (docs/data/reproduction/probes/frictionless_campaign_seed1_measured.json), where measured."""
    p = probe("frictionless_campaign_seed1_measured.json")
    if not p:
        return ""
    z = gap_z(p)
    overlaps = next(line for line in p["z_with_gap_tolerance"] if line.startswith("overlaps"))
    median_overlap = f"{-float(overlaps.split('median ')[1].split()[0]):.0e}".replace("e-0", "e-")
    return (f". Seed 1 counted from its snapshot (`probes/frictionless_campaign_seed1_measured.json`, `gap_z.py`): "
            f"Z {z['0']:.2f} by overlaps, {z['1e-06']:.2f}, {z['1e-05']:.2f} and {z['0.0001']:.2f} with gaps up to 1e-6, "
            f"1e-5 and 1e-4 r_p: about 0.2 more per decade with no plateau, as contacts open and close in a bed that "
            f"still swings by more than its median overlap ({median_overlap} r_p)")


def rcp_past_stop_probe():
    """The RCP regime's Ad 0.003 run stepped on past the structure rule's stop with that rule off (probes/), where run:
    whether the stop cut a compaction short."""
    p = probe("rcp_5um_ad0.003_past_structure_stop.json")
    if not p:
        return ""
    was, r = p["campaign_run"], p["result"]
    return (f"; stepped on past the structure rule's stop to {r['sim_time_s'] * 1e3:.2f} ms with that rule off "
            f"(`probes/rcp_5um_ad0.003_past_structure_stop.json`), the Ad 0.003 bed went from φ {was['phi']:.4f}, "
            f"Z {was['z_mean']:.3f} at {was['sim_time_s'] * 1e3:.2f} ms to φ {r['phi']:.4f}, Z {r['z_mean']:.3f}, its kinetic "
            f"energy from {was['kinetic_energy_J'] / r['rest_energy_threshold_J']:.1f} to "
            f"{r['kinetic_energy_J'] / r['rest_energy_threshold_J']:.1f} times the rest threshold: " +
            ("the stop did not cut a compaction short" if still_by_the_rule(r, was) else
             "the bed was still changing when the rule stopped it, by more than the rule allows a window"))


def still_by_the_rule(after, before):
    """phi and Z moved between two states of a bed by no more than the structure rule allows over one window,
    with the rule's own bounds as the run reports them (Z moves by at most twice the contact change)."""
    rule = after["structure"]
    return (abs(after["phi"] - before["phi"]) <= rule["phi_change_bound"] and
            abs(after["z_mean"] - before["z_mean"]) <= 2 * rule["contact_change_per_sphere_bound"])


def frictionless_rest_probe():
    """The frictionless bed of seed 1 held to 1e-10 of the arrivals' energy (probes/), where run."""
    p, before = probe("frictionless_5um_rest1e-10.json"), probe("frictionless_campaign_seed1_measured.json")
    if not p:
        return ""
    r, z = p["result"], gap_z(p)
    _, _, q6, _, _ = order_figures(p["order"])
    was = f" (against {gap_z(before)['1e-05'] - gap_z(before)['0']:.2f} before)" if before else ""
    return (f". Held to 1e-10 (`probes/frictionless_5um_rest1e-10.json`), seed 1 came to rest at {r['sim_time_s'] * 1e3:.1f} ms "
            f"with φ {r['phi']:.3f}, Z {r['z_mean']:.2f} and {r['n_rattlers']} rattlers; gaps up to 1e-5 r_p add "
            f"{z['1e-05'] - z['0']:.2f}{was}, and it is amorphous (median local q6 {q6:.3f}, `order.py`)")


def order_figures(lines):
    """From order.py's printed lines: slab spheres, those with 12 neighbours within 1.1 d, the slab's
    median local q6 and the lowest and highest median q6 of the height bands."""
    count = next(line for line in lines if line.startswith("slab spheres"))
    slab_n = int(count.split()[2])
    twelve = dict(ast.literal_eval(count.split(": ", 1)[1])).get(12, 0)
    median = float(re.search(r"median ([0-9.]+)", next(line for line in lines if line.startswith("local q6"))).group(1))
    bands = [float(x) for x in re.findall(r"\d+-\d+: ([0-9.]+) \(", next(line for line in lines if line.startswith("median q6 by")))]
    return slab_n, twelve, median, min(bands), max(bands)


def frictionless_probe():
    """What the run of the frictionless bed past its old cap found (docs/data/reproduction/probes/), as
    evidence beside the verdict. Its figures are read from the probe's file and, for its φ at the old cap,
    from the seed's unsettled campaign record of before that cap."""
    path = os.path.join(DATA, "probes", "frictionless_5um_cap80ms.json")
    if not os.path.exists(path):
        return ""
    with open(path) as f:
        p = json.load(f)
    r = p["result"]
    near = [line for line in p["z_with_gap_tolerance"] if line.startswith("gap <= 0.0001")]
    slab_n, twelve, q6, band_lo, band_hi = order_figures(p["order"])
    _, twelve_adh, q6_adh, _, _ = order_figures(p["order_of_an_adhesive_bed_for_comparison"]["lines"])
    old = [x for x in load("no_adhesion_unsettled_before_2026_12_18_gravity_cap")
           if x["spec"]["seed"] == p["spec"]["seed"] and x["spec"]["material"].get("friction_coefficient") == 0.0]
    at_cap = (f"It had φ {old[0]['result']['phi']:.3f} at the old {old[0]['result']['sim_time_cap_s'] * 1e3:.0f} ms cap and "
              if old else "It ")
    return (f". What longer creep does: seed 1 at the `standard` of 2026-12-18 (s = 1) with an 80 ms cap and the "
            "preset's fraction alone (`probes/frictionless_5um_cap80ms.json`) "
            f"came to rest at {r['sim_time_s'] * 1e3:.0f} ms, {(r['sim_time_s'] - r['inlet']['insertion_time_s']) * 1e3:.0f} ms "
            f"after the last arrival, at φ {r['phi']:.3f}, Z {r['z_mean']:.2f} ({near[0].split(': ')[1] if near else '?'} counting "
            f"gaps up to 1e-4 r_p). {at_cap}crept on under gravity into a crystal "
            f"(`order.py`): layers one (111) spacing apart from the floor up, {twelve} of the slab's {slab_n} spheres with 12 "
            f"neighbours within 1.1 d and a median local q6 of {q6:.2f} (FCC 0.575; an adhesive bed of the campaign, Ad 0.03: "
            f"{twelve_adh or 'none'} with 12, q6 {q6_adh:.2f}), the same at every height (median q6 "
            f"{band_lo:.2f}-{band_hi:.2f} in 3 r_p bands). That bed stopped by the preset's fraction alone, at "
            f"{r['kinetic_energy_J']:.1e} J{weight_bound_text(r['kinetic_energy_J'])}: it ordered while it still moved by "
            "more than its weight's overlaps. The runs under the weight's bound came to rest amorphous"
            f"{past_rest_text()}. Whether every seed comes to rest before it orders (the probe is one "
            "trajectory, at s = 1 where the campaign's runs have s = 2), and how the paper stopped its beds (its SI, which "
            "we do not have), is not known. The probe is evidence beside the verdict, not a campaign result")


def past_rest_text():
    """The frictionless bed stepped on to 80 ms with the energy rule out of reach (probes/), if it was run."""
    path = os.path.join(DATA, "probes", "frictionless_5um_past_rest_80ms.json")
    if not os.path.exists(path):
        return " (whether such a bed, stepped on, stays as it is was not run)"
    with open(path) as f:
        p = json.load(f)
    r, bound = p["result"], p["weight_bound_J"]
    after = [(t, e) for t, e in p["kinetic_energy_trace"] if t > r["inlet"]["insertion_time_s"]]
    t_low, e_low = min(after, key=lambda x: x[1])
    t_high, e_high = max((x for x in after if x[0] > t_low), key=lambda x: x[1])
    rested = " and ".join(f"{x['result']['sim_time_s'] * 1e3:.0f} ms" for x in load("no_adhesion")
                          if x["result"].get("rest_energy_basis") == "weight_overlap"
                          and x["spec"]["material"].get("friction_coefficient") == 0.0)
    return (f". Stepped on instead to {r['sim_time_s'] * 1e3:.0f} ms with the energy rule out of reach "
            "(`probes/frictionless_5um_past_rest_80ms.json`: seed 1 again, on the engine of contacts four at a time, "
            "so a trajectory apart from the campaign's by round-off), the bed did not come to rest at all: its kinetic "
            f"energy fell to {e_low / bound:.0f}× the weight's bound at {t_low * 1e3:.0f} ms, then a rearrangement raised it "
            f"to {e_high / bound:.0f}× at {t_high * 1e3:.0f} ms, and at the end it was at "
            f"{r['kinetic_energy_J'] / bound:.0f}×, with φ {r['phi']:.3f} (far below the crystal's φ of the probe above) and "
            f"Z {r['z_mean']:.2f} by overlaps while it moved. So when such a bed rests depends on its trajectory (the "
            f"campaign's seeds at {rested}, this one not by {r['sim_time_s'] * 1e3:.0f} ms), and a bed not yet at rest still "
            "rearranges; whether a bed that rested stays so when stepped on is still open")


def weight_bound_text(kinetic_energy_J):
    """The probe's final kinetic energy against the weight's bound the campaign's frictionless runs rested under."""
    bounds = [x["result"]["rest_energy_threshold_J"] for x in load("no_adhesion")
              if x["result"].get("rest_energy_basis") == "weight_overlap"
              and x["spec"]["material"].get("friction_coefficient") == 0.0]
    if not bounds:
        return ""
    return f", {kinetic_energy_J / max(bounds):.0f} times the weight's bound ({max(bounds):.1e} J)"


def sticking_ratio(spec, result):
    """U0 / v_c: the impact speed over the single-impact sticking threshold of two spheres without
    damping, v_c = sqrt(2 * 0.9355 F_C delta_C / m*) (docs/physics-notes.md; the collision test), from
    the run's own model (pull-off force F_C, critical overlap delta_C) and m* = m / 2. With F_C ~ w r,
    delta_C ~ w^(2/3) r^(1/3) E^(-2/3) and m ~ rho r^3, (U0 / v_c)^2 goes as (E r / w)^(2/3) / Ad: Ad
    alone cannot collapse radii or stiffnesses if sticking is what sets phi."""
    model = (result or {}).get("model") or {}
    f_c, delta_c, u0 = model.get("pull_off_force_N"), model.get("critical_overlap_m"), (result or {}).get("velocity_m_s")
    if not f_c or not delta_c or not u0:
        return None
    r = spec["particles"]["radius_um"] * 1e-6
    rho = spec["particles"].get("density_kg_m3", 2500.0)
    m_eff = rho * 4.0 / 3.0 * math.pi * r ** 3 / 2.0
    return u0 / math.sqrt(2.0 * 0.9355 * f_c * delta_c / m_eff)


def row(rec):
    """The figures of one run a table and a verdict need."""
    s, r = rec["spec"], rec["result"]
    d = s["deposition"]
    return {"job": rec["job_id"], "key": rec.get("key"), "seed": s["seed"], "r": s["particles"]["radius_um"], "n": s["particles"]["count"],
            "w": s["material"]["work_of_adhesion_mJ_m2"], "mu": s["material"].get("friction_coefficient", 0.3),
            "E": s["material"].get("youngs_modulus_Pa", 1e10), "box": d["box_side_radii"], "u_vc": sticking_ratio(s, r),
            "ad": r.get("ad"), "ad_eff": r.get("ad_effective"), "u0": r.get("velocity_m_s"),
            "phi_in": d.get("inlet_volume_fraction", CAMPAIGN_PHI_IN), "gravity": s["model"]["gravity"],
            "g_eff": r.get("gravity_effect"), "phi": r.get("phi"), "phi_v": r.get("phi_voronoi"), "z": r.get("z_mean"),
            "settled": bool(r.get("settled")), "by": r.get("settled_by"), "preset": run_fidelity(s["fidelity"], r),
            "wall": r.get("wall_time_s"), "sim_ms": (r.get("sim_time_s") or 0) * 1e3, "valid": bool(r.get("analysis_valid")), "cdf": r.get("voronoi_cdf"),
            "snapshot": r.get("snapshot"), "phi_bound": r.get("phi_fidelity_bound"), "z_bound": r.get("z_fidelity_bound"),
            "rest_basis": r.get("rest_energy_basis", "rest_energy_fraction")}


def unique(rows):
    """Each run once: a set beside the campaign (e.g. `standard_beside_reference`) may hold the very runs the
    campaign holds (the same spec, so the same key), and a run counted twice would weigh twice."""
    seen, out = set(), []
    for x in rows:
        k = x.get("key") or id(x)
        if k not in seen:
            seen.add(k)
            out.append(x)
    return out


def at_ad(x, ad):
    """The run's nominal Ad is this one, within 5 %."""
    return bool(x["ad"]) and abs(math.log(x["ad"] / ad)) < 0.05


def good(rows):
    return [x for x in rows if x["settled"] and x["valid"] and x["phi"] is not None and x["z"] is not None]


def mean_se(values):
    if not values:
        return None, None
    m = statistics.fmean(values)
    se = statistics.stdev(values) / math.sqrt(len(values)) if len(values) > 1 else None
    return m, se


def fmt(x, spec=".3f"):
    return "—" if x is None else format(x, spec)


def pm(m, se, spec=".3f"):
    if m is None:
        return "—"
    return format(m, spec) + ("" if se is None else " ± " + format(se, spec))


# ---------------------------------------------------------------- convergence in the arrival rate
def convergence(rows):
    """Per Ad: the rates halved in turn; converged at the highest rate whose phi and Z are within
    0.01 and 0.05 of the next (halved) rate's."""
    table, decisions = [], {}
    for ad in sorted({x["ad"] for x in rows}):
        rates = sorted({x["phi_in"] for x in rows if x["ad"] == ad}, reverse=True)
        stats = {}
        for q in rates:
            g = good([x for x in rows if x["ad"] == ad and x["phi_in"] == q])
            allr = [x for x in rows if x["ad"] == ad and x["phi_in"] == q]
            stats[q] = (mean_se([x["phi"] for x in g]), mean_se([x["z"] for x in g]), len(g), len(allr))
            table.append((ad, q, stats[q]))
        # The issue's rule, read strictly: 3 settled seeds at each rate, and the halving that stops
        # moving phi by 0.01 and Z by 0.05 must keep not moving them at every lower rate run.
        pairs = list(zip(rates, rates[1:]))
        def within(a, b):
            (pa, _), (za, _), na, _ = stats[a]
            (pb, _), (zb, _), nb, _ = stats[b]
            return na >= 3 and nb >= 3 and abs(pa - pb) < RATE_RULE_PHI and abs(za - zb) < RATE_RULE_Z
        chosen = None
        for k, (a, _) in enumerate(pairs):
            if all(within(x, y) for x, y in pairs[k:]):
                chosen = a
                break
        decisions[ad] = chosen
    return table, decisions


def rate_diff(a, b):
    """b − a in φ and Z, ± the standard error of the difference, for two rates' (φ, Z, n, runs) statistics."""
    (pa, pa_se), (za, za_se), _, _ = a
    (pb, pb_se), (zb, zb_se), _, _ = b
    return (f"Δφ {pm(pb - pa, math.hypot(pa_se or 0, pb_se or 0))}, "
            f"ΔZ {pm(zb - za, math.hypot(za_se or 0, zb_se or 0))}")


def halving_moves(rows):
    return "; ".join(f"{a:g} → {b:g}: {rate_diff(sa, sb)}" for (a, sa), (b, sb) in zip(rows, rows[1:]))


def convergence_text(ad, chosen, table):
    """What the rate study says at one Ad: converged by the rule, still short of seeds, or complete and not
    converged, then with each halving's move and the default rate against the lowest rate run (± the
    standard error of the difference), so a reader can tell a trend from one rate's scatter."""
    rows = sorted(((q, st) for a, q, st in table if a == ad), reverse=True)
    if chosen:
        return (f"converged at φ_in = {chosen:g} (each halving: {halving_moves(rows)}; the rule's bounds are 0.01 in φ "
                "and 0.05 in Z on the means, ± the standard error of each difference).")
    short = [q for q, (_, _, n, _) in rows if n < 3]
    if short:
        return (f"not converged yet: {len(short)} of {len(rows)} rates hold fewer than 3 settled seeds (a rate counts as "
                "converged when it and every lower rate run hold 3 and each halving moves φ by < 0.01 and Z by < 0.05).")
    moves = halving_moves(rows)
    default = dict(rows).get(CAMPAIGN_PHI_IN)
    lowest_q, lowest = rows[-1]
    against = (f" The default {CAMPAIGN_PHI_IN:g} against the lowest rate, {lowest_q:g}: {rate_diff(default, lowest)}."
               if default and lowest_q != CAMPAIGN_PHI_IN else "")
    return (f"not converged by the rule (each halving, at least 3 seeds a rate: {moves}).{against} A move that reverses at the "
            "next halving points at one rate's seed scatter rather than a trend in the rate (a guess until more seeds); telling them apart to the rule's "
            "0.05 in Z takes more seeds than three (the standard error of a difference of two three-seed means is "
            "0.01-0.04 here).")


def default_rate_text(decisions, default=CAMPAIGN_PHI_IN):
    """Whether the default arrival rate stands on the study: converged by the rule at every Ad studied, at the
    default or a higher rate (so the default, a halving further, is inside the converged range)."""
    if decisions and all(c is not None and c >= default for c in decisions.values()):
        where = ", ".join(f"Ad {ad:g} from φ_in = {c:g}" for ad, c in decisions.items())
        return (f"The default (`inlet_volume_fraction` {default:g}) is converged by the rule at both Ad ({where}): "
                "the campaign runs at it.")
    return (f"The default (`inlet_volume_fraction` {default:g}) is provisional until both Ad have converged by the "
            "rule at it or above; the campaign runs at it.")


def convergence_svg(table, path):
    if not table:
        return False
    body = []
    for k, (key, label, lo, hi) in enumerate((("phi", "φ", 0.0, 0.4), ("z", "Z", 1.5, 3.5))):
        ax = svg.Axes(80 + 380 * k, 30, 300, 260, (0.001, 0.05), (lo, hi), xlog=True)
        ax.frame("φ_in (solid fraction of the incoming stream)", label, [0.001, 0.01], [lo + (hi - lo) * i / 4 for i in range(5)])
        body += ax.out
        ax.out = body
        for j, ad in enumerate(sorted({t[0] for t in table})):
            colour = ["#1f4e9c", "#d1495b"][j % 2]
            pts = []
            for a, q, ((pm_, pse), (zm, zse), n, _) in table:
                if a != ad or n == 0:
                    continue
                m, se = (pm_, pse) if key == "phi" else (zm, zse)
                ax.point(q, m, "circle", colour, yerr=se)
                pts.append((q, m))
            if pts:
                ax.polyline(sorted(pts), colour, 1)
            body.append(f'<text x="{100 + 380 * k}" y="{50 + 16 * j}" fill="{colour}" font-size="12">Ad = {ad:g}</text>')
    with open(path, "w") as f:
        f.write(svg.document(780, 340, body))
    return True


# ---------------------------------------------------------------- fig. 2: phi(Ad), Z(Ad) inset
def marker_legend():
    """The legend of the markers (shape per r_p) and colours (per w) fig. 2 and the U0/v_c figure share."""
    legend = []
    for k, (r, shape) in enumerate(RADIUS_MARKER.items()):
        legend.append(svg.marker(shape, 100, 480 + 16 * k, 4.5, "white", "black"))
        legend.append(f'<text x="112" y="{484 + 16 * k}" font-size="12">r_p = {r:g} µm</text>')
    for k, (w, colour) in enumerate(W_COLOUR.items()):
        if w == 0.0:
            continue
        legend.append(svg.marker("circle", 260, 480 + 16 * k, 4.5, colour, colour))
        legend.append(f'<text x="272" y="{484 + 16 * k}" font-size="12">w = {w:g} mJ/m²</text>')
    return legend


def fig2_svg(rows, path):
    pts = [x for x in rows if x["phi"] is not None and x["valid"] and x["ad"]]
    if not pts:
        return False
    ax = svg.Axes(80, 30, 560, 380, (0.005, 200), (0.0, 0.7), xlog=True)
    ax.frame("Ad (adhesion number, nominal)", "φ", [0.01, 0.1, 1, 10, 100], [0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7])
    ax.hline(0.64, "RCP 0.64")
    ax.vline(1.0, "Ad = 1")
    ax.point(96, 0.154, "down", "black", filled=False, size=6, yerr=0.03)
    for x in pts:
        ax.point(x["ad"], x["phi"], RADIUS_MARKER.get(x["r"], "circle"), W_COLOUR.get(x["w"], "black"), filled=x["settled"])
    # Low Ad and low φ stay empty (beds there are dense): the Z(Ad) inset goes in that corner.
    inset = svg.Axes(130, 225, 210, 130, (0.005, 200), (1.5, 7.0), xlog=True)
    inset.frame("Ad", "Z", [0.01, 1, 100], [2, 4, 6], font=10)
    for x in pts:
        inset.point(x["ad"], x["z"], RADIUS_MARKER.get(x["r"], "circle"), W_COLOUR.get(x["w"], "black"), filled=x["settled"], size=3)
    legend = marker_legend()
    legend.append(svg.marker("down", 420, 480, 6, "white", "black"))
    legend.append('<text x="432" y="484" font-size="12">paper: φ = 0.154 ± 0.03 at Ad = 96</text>')
    legend.append('<text x="420" y="502" font-size="12">open marker: run not settled</text>')
    with open(path, "w") as f:
        f.write(svg.document(680, 560, ax.out + inset.out + legend))
    return True


def sticking_svg(rows, path):
    """φ against U0/v_c (log), the same markers as fig. 2: runs of every radius, w and E on one axis
    that counts how far above its own sticking threshold a sphere lands."""
    pts = [x for x in rows if x["phi"] is not None and x["valid"] and x["u_vc"] and x["w"] > 0]
    if not pts:
        return False
    ax = svg.Axes(80, 30, 560, 380, (1, 1000), (0.0, 0.7), xlog=True)
    ax.frame("U0 / v_c (impact speed over the two-sphere sticking threshold)", "φ", [1, 10, 100, 1000],
             [0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7])
    ax.hline(0.64, "RCP 0.64")
    for x in pts:
        ax.point(x["u_vc"], x["phi"], RADIUS_MARKER.get(x["r"], "circle"), W_COLOUR.get(x["w"], "black"), filled=x["settled"])
    legend = marker_legend()
    legend.append('<text x="420" y="484" font-size="12">open marker: run not settled</text>')
    with open(path, "w") as f:
        f.write(svg.document(680, 560, ax.out + legend))
    return True


# ---------------------------------------------------------------- fig. 3: EOS and P(c)
def eos_report(build, points, cdf_runs):
    tool = os.path.join(build, "tests", "bench", "reproduction", "adh_eos_report")
    if not os.path.exists(tool) or not points:
        return None
    req = {"points": [{"z": x["z"], "phi": x["phi"], "ad": x["ad"]} for x in points if 2 <= x["z"] <= 6],
           "cdf": [{"z": min(max(x["z"], 2.0), 6.0), "c": x["cdf"]["c"]} for x in cdf_runs]}
    out = subprocess.run([tool], input=json.dumps(req), capture_output=True, text=True)
    if out.returncode != 0:
        print(out.stderr, file=sys.stderr)
        return None
    return json.loads(out.stdout)


def fig3_svg(points, eos, cdf_runs, path):
    if eos is None:
        return False
    ax = svg.Axes(80, 30, 420, 360, (1.8, 6.2), (0.0, 0.7))
    ax.frame("Z", "φ", [2, 3, 4, 5, 6], [0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7])
    c = eos["curves"]
    if "fit_low" in c and "fit_high" in c:
        ax.band([tuple(p) for p in c["fit_low"]], [tuple(p) for p in c["fit_high"]], "#1f4e9c")
    if "fit" in c:
        ax.polyline([tuple(p) for p in c["fit"]], "#1f4e9c", 2)
    ax.polyline([tuple(p) for p in c["paper_c3_1"]], "#888888", 1.5, dash="6 4")
    ax.point(2.0, 0.125, "down", "black", filled=False, size=6)
    ax.point(4.0, 0.536, "square", "black", filled=False, size=5)
    ax.point(6.0, 0.634, "diamond", "black", filled=False, size=6)
    for x in points:
        ax.point(x["z"], x["phi"], RADIUS_MARKER.get(x["r"], "circle"), W_COLOUR.get(x["w"], "black"), size=3.5)
    m = eos["mlp"]
    label = (f"fit: c3 = {m['c3']:.3g} ± {1.96 * m['c3_stderr']:.2g} (95 %)" if m.get("c3_stderr") else
             ("fit: c3 = " + format(m["c3"], ".3g") if "c3" in m else "no fit (too few runs)"))
    body = ax.out + [f'<text x="100" y="52" font-size="12" fill="#1f4e9c">{label}</text>',
                     '<text x="100" y="68" font-size="12" fill="#888888">paper: c3 = 1</text>',
                     '<text x="100" y="84" font-size="12">open: MLP (2, 1/8), RLP (4, 0.536), RCP (6, 0.634)</text>']
    px = svg.Axes(580, 30, 300, 360, (1.0, 2.0), (0.0, 1.0))
    px.frame("c (in r_p)", "P(c)", [1.0, 1.25, 1.5, 1.75, 2.0], [0, 0.25, 0.5, 0.75, 1.0])
    body += px.out
    px.out = body  # the curves and their labels go over the frame
    for k, (x, th) in enumerate(zip(cdf_runs, eos["cdf"])):
        colour = ["#1f4e9c", "#d1495b", "#2a9d55"][k % 3]
        px.polyline([(cc, pp) for cc, pp in zip(x["cdf"]["c"], x["cdf"]["p"]) if cc <= 2.0], colour, 2)
        px.polyline([(cc, pp) for cc, pp in zip(th["c"], th["p"]) if cc <= 2.0], colour, 1.2, dash="5 3")
        body.append(f'<text x="690" y="{52 + 16 * k}" font-size="12" fill="{colour}">Ad {x["ad"]:.3g}, Z {x["z"]:.2f}</text>')
    body.append('<text x="690" y="104" font-size="12">solid: measured</text>')
    body.append('<text x="690" y="120" font-size="12">dashed: theory at that Z</text>')
    with open(path, "w") as f:
        f.write(svg.document(920, 440, body))
    return True


# ---------------------------------------------------------------- fig. 1: packings
def fig1_svg(build, recs, path):
    tool = os.path.join(build, "tests", "bench", "reproduction", "adh_snapshot_json")
    panels = []
    for rec in recs:
        snap = os.path.join(DATA, "snapshots", f"{rec['set']}-{rec['job_id']}.h5")
        if not (os.path.exists(tool) and os.path.exists(snap)):
            continue
        out = subprocess.run([tool, snap], capture_output=True, text=True)
        if out.returncode == 0:
            panels.append((rec, json.loads(out.stdout)))
    if not panels:
        return False
    body, cols, cell = [], 3, 300
    for k, (rec, p) in enumerate(panels):
        s = rec["spec"]
        r = rec["result"]
        title = [f"r_p = {s['particles']['radius_um']:g} µm, U0 = {r['velocity_m_s']:.3g} m/s (Ad {r['ad']:.3g})",
                 f"φ {fmt(r.get('phi'))}, Z {fmt(r.get('z_mean'), '.2f')}" + ("" if r.get("settled") else ", not settled")]
        height = max(x[2] for x in p["position_radii"]) + 1
        scale = min(cell / (1.45 * p["box_side_radii"]), (cell - 40) / (0.9 * height + 0.6 * p["box_side_radii"]))
        body += svg.packing(p["position_radii"], p["contacts"], p["box_side_radii"], 20 + (k % cols) * cell,
                            55 + (k // cols) * (cell + 45), scale, title, k)
    rows_n = (len(panels) + cols - 1) // cols
    body += svg.z_legend(20, 55 + rows_n * (cell + 45))
    with open(path, "w") as f:
        f.write(svg.document(cols * cell + 40, rows_n * (cell + 45) + 110, body))
    return True


# ---------------------------------------------------------------- verdicts
def interpolate_log(points, x):
    """Linear interpolation of y in log x over (x, y) points sorted by x; None outside their range."""
    for (x0, y0), (x1, y1) in zip(points, points[1:]):
        if x0 <= x <= x1 and x1 > x0:
            t = (math.log(x) - math.log(x0)) / (math.log(x1) - math.log(x0))
            return y0 + t * (y1 - y0)
    return None


def similarity_check(runs):
    """A check of the engine, not a claim of the paper's: with ρ, E and the other material constants fixed, a
    run's dimensionless groups are Ad, E r_p / w and ρ U0² / E = w / (2 Ad r_p E), so two runs of equal Ad
    and equal r_p / w (5 µm at w 15 and 10 µm at w 30) are one experiment in other units, up to gravity
    (below 3 % of the impact speed in both, or off). Their φ and Z must agree within the seed scatter."""
    target = "check: equal Ad and r_p / w (one experiment in other units) agree within the seed scatter"
    groups = {}
    for x in runs:
        if x["ad"] and x["w"]:
            groups.setdefault((x["ad"], round(x["r"] / x["w"], 6), x["E"]), {}).setdefault((x["r"], x["w"]), []).append(x)
    rows = []
    for (ad, _, _), by in sorted(groups.items()):
        if len(by) < 2:
            continue
        # Every (r_p, w) of the group: its mean φ and Z and its seed count.
        rows.append((ad, [(k, mean_se([x["phi"] for x in v])[0], mean_se([x["z"] for x in v])[0], len(v))
                          for k, v in sorted(by.items())]))
    if not rows:
        return target, "not established", "no Ad yet with two (r_p, w) of equal r_p / w settled"
    ev, worst_phi, worst_z = [], 0.0, 0.0
    for ad, members in rows:
        phis, zs = [m[1] for m in members], [m[2] for m in members]
        worst_phi, worst_z = max(worst_phi, max(phis) - min(phis)), max(worst_z, max(zs) - min(zs))
        ev.append(f"Ad {ad:g}: " + " against ".join(f"{k[0]:g} µm w {k[1]:g} φ {p:.3f}, Z {z:.2f} ({n})"
                                                    for k, p, z, n in members))
    scatter = [statistics.stdev([x["phi"] for x in v]) for by in groups.values() if len(by) >= 2
               for v in by.values() if len(v) >= 2]
    sd = statistics.fmean(scatter) if scatter else None
    bound = 3.0 * sd if sd else 0.03
    verdict = ("consistent" if worst_phi <= bound else "inconsistent") + \
              f": largest |Δφ| {worst_phi:.3f}, |ΔZ| {worst_z:.2f} over {len(rows)} Ad" + \
              (f" (seed sd of φ {sd:.3f}; bound 3 sd)" if sd else " (bound 0.03: no group with two seeds)")
    return target, verdict, "; ".join(ev)


def collapse_check(runs):
    """Do runs of other radii (and w) fall on the 1 um, w = 30 curve at equal Ad, or at equal U0/v_c?
    Each such run with Ad > 1 against that curve interpolated (in log) at its Ad and at its U0/v_c."""
    target = "Ad > 1: other r_p, w and E against the 1 µm, w = 30 curve, at equal Ad and at equal U0/v_c"
    base = [x for x in runs if (x["r"], x["w"], x["E"]) == (1.0, 30.0, 1e10) and x["ad"] and x["u_vc"]]  # every Ad
    others = [x for x in runs if (x["r"], x["w"], x["E"]) != (1.0, 30.0, 1e10) and x["ad"] and x["ad"] > 1 and x["u_vc"]]
    by_ad, by_u = {}, {}
    for x in base:
        by_ad.setdefault(x["ad"], []).append(x["phi"])
        by_u.setdefault(round(x["u_vc"], 6), []).append(x["phi"])
    curve_ad = sorted((a, statistics.fmean(v)) for a, v in by_ad.items())
    curve_u = sorted((u, statistics.fmean(v)) for u, v in by_u.items())
    rows = []
    for x in sorted(others, key=lambda x: (x["r"], x["w"], x["ad"])):
        at_ad, at_u = interpolate_log(curve_ad, x["ad"]), interpolate_log(curve_u, x["u_vc"])
        if at_ad is not None and at_u is not None:
            rows.append((x, x["phi"] - at_ad, x["phi"] - at_u))
    if not rows:
        return target, "not established", "no run of another r_p or w inside the 1 µm curve's range yet"
    parts = []
    for name, sel in (("E 1e10 (other r_p, w)", [t for t in rows if t[0]["E"] == 1e10]),
                      ("other E", [t for t in rows if t[0]["E"] != 1e10])):
        if sel:
            mean_ad = statistics.fmean(abs(d) for _, d, _ in sel)
            mean_u = statistics.fmean(abs(d) for _, _, d in sel)
            parts.append(f"{name}, {len(sel)} run{'s' if len(sel) > 1 else ''}: mean |Δφ| {mean_ad:.3f} at equal Ad, "
                         f"{mean_u:.3f} at equal U0/v_c ({'U0/v_c' if mean_u < mean_ad else 'Ad'} collapses them better)")
    verdict = "measured: " + "; ".join(parts)
    ev = "; ".join(f"{x['r']:g} µm, w {x['w']:g}{'' if x['E'] == 1e10 else ', E ' + format(x['E'], '.0e')}, "
                   f"Ad {x['ad']:g} (U0/v_c {x['u_vc']:.3g}): φ {x['phi']:.3f}, "
                   f"Δ at equal Ad {da:+.3f}, at equal U0/v_c {du:+.3f}" for x, da, du in rows)
    return target, verdict, (ev + ". The 1 µm curve: its settled runs at w = 30 and every Ad, interpolated in log Ad or "
                             "log U0/v_c ((U0/v_c)^2 goes as (E r_p / w)^(2/3) / Ad: a 5 µm bed at Ad 3 lands as a 1 µm "
                             "one near Ad 1)")


def adhesive_regimes_check(runs):
    """The companion study's two regimes above Ad 1: adhesion-controlled (Ad 1-20), where phi falls steeply
    with log Ad, and asymptotic (above 20), where it flattens. Tested per (r_p, w) at E 1e10: the
    least-squares slope of phi per decade of Ad over the settled runs at 1 <= Ad <= 20 against that over
    the runs above 20, each from two Ad values at least; flatter above 20 in every group is met. Each
    group's U0/v_c at its highest Ad is shown, the impact speed over its own sticking threshold."""
    target = "regimes of the companion study above Ad 1: adhesion-controlled (1–20), flatter (asymptotic) above 20"

    def slope(points):
        xs, ys = [math.log10(a) for a, _ in points], [p for _, p in points]
        mx, my = statistics.fmean(xs), statistics.fmean(ys)
        return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)

    groups = {}
    for x in runs:
        if x["ad"] and x["ad"] >= 1 and x["E"] == 1e10:
            groups.setdefault((x["r"], x["w"]), []).append(x)
    rows = []
    for (r, w), xs in sorted(groups.items()):
        steep = [(x["ad"], x["phi"]) for x in xs if x["ad"] <= 20]
        flat = [(x["ad"], x["phi"]) for x in xs if x["ad"] > 20]
        if len({a for a, _ in steep}) >= 2 and len({a for a, _ in flat}) >= 2:
            top = max(xs, key=lambda x: x["ad"])
            rows.append((r, w, slope(steep), slope(flat), top["ad"], top["u_vc"]))
    if not rows:
        return target, "not established", "no (r_p, w) with two settled Ad values on each side of Ad 20 yet"
    flattening = [(r, w) for r, w, s1, s2, _, _ in rows if abs(s2) < abs(s1)]
    verdict = ("met" if len(flattening) == len(rows) else
               f"not met: flatter above Ad 20 in {len(flattening)} of {len(rows)} (r_p, w)" +
               (" (" + ", ".join(f"{r:g} µm w {w:g}" for r, w in flattening) + ")" if flattening else ""))
    ev = "; ".join(f"{r:g} µm, w {w:g}: {s1:+.3f} per decade of Ad at 1–20, {s2:+.3f} above 20 "
                   f"(U0/v_c {u:.3g} at Ad {a:g})" for r, w, s1, s2, a, u in rows)
    u_flat = [u for r, w, s1, s2, _, u in rows if (r, w) in flattening]
    u_steep = [u for r, w, s1, s2, _, u in rows if (r, w) not in flattening]
    split = ""
    if u_flat and u_steep:
        split = (f". The groups that flatten land at U0/v_c {max(u_flat):.3g} or less at their highest Ad, the others at "
                 f"{min(u_steep):.3g} or more: " + ("U0/v_c separates them" if max(u_flat) < min(u_steep) else
                                                     "U0/v_c does not separate them"))
    return target, verdict, (ev + split + ". φ per decade of Ad, least squares over the settled runs of each (r_p, w) "
                             "at E 1e10; U0/v_c at the highest Ad says how far above its own sticking speed each group "
                             "still lands there (the collapse rows above compare the groups at equal U0/v_c)")


def phi96_causes_text(groups, conv_rows, bias, stiff=()):
    """What was measured beside the phi(Ad 96) verdict to find why it is where it is: the group nearest the
    paper's value, the fidelity bias, and phi at the slowest arrival rate of the rate study (same point)."""
    (r, w), v = min(groups.items(), key=lambda kv: abs(statistics.fmean(kv[1]) - 0.154))
    m = statistics.fmean(v)
    out = f". Nearest the paper: {r:g} µm, w {w:g}, {m - 0.154:+.3f} from 0.154"
    if bias.get("phi") is not None:
        inside = abs(m + bias["phi"] - 0.154) <= 0.03
        out += (f"; the `reference` preset moves φ by {bias['phi']:+.3f}, which puts that group at {m + bias['phi']:.3f}, "
                f"{'inside' if inside else 'still outside'} the paper's band")
    soft = {}
    for x in stiff:
        if at_ad(x, 96) and x["E"] != 1e10:
            soft.setdefault((x["E"], x["r"], x["w"]), []).append(x["phi"])
    if soft:
        out += "; softer spheres: " + ", ".join(
            f"{rs:g} µm, w {ws:g}, E {E:.0e}: {pm(*mean_se(v))} "
            f"({'inside' if abs(statistics.fmean(v) - 0.154) <= 0.03 else 'outside'} the paper's band)"
            for (E, rs, ws), v in sorted(soft.items())) + " (the paper's E is in its SI, not known here)"
    slow = [x for x in good(conv_rows) if at_ad(x, 96)]
    at_campaign = [x["phi"] for x in slow if x["phi_in"] == CAMPAIGN_PHI_IN]
    if slow and at_campaign:
        rate = min(x["phi_in"] for x in slow)
        at = [x["phi"] for x in slow if x["phi_in"] == rate]
        moved = statistics.fmean(at) - statistics.fmean(at_campaign)
        out += (f"; in the rate study (1 µm, w 30, the stiffness of before 2026-12-18) φ is {pm(*mean_se(at_campaign))} "
                f"at the campaign's φ_in {CAMPAIGN_PHI_IN:g} and {pm(*mean_se(at))} at {rate:g}: slower arrivals move it "
                f"{moved:+.3f}, {'within' if abs(moved) <= RATE_RULE_PHI else 'beyond'} the rate rule's {RATE_RULE_PHI:g}")
    return out


def stiffness_check(stiff, campaign):
    """phi at equal Ad for softer spheres (1 and 5 um) against the campaign's E 1e10 runs at the same r_p, w and Ad,
    seeds averaged per (E, Ad): does Ad alone collapse E?"""
    target = "the sticking threshold, (E r_p / w)^(2/3), against Ad alone (softer E against 1e10 at the same r_p, w, Ad)"
    if not stiff:
        return target, "not established", "no settled run of the stiffness set yet"
    groups = {}
    for x in stiff:
        groups.setdefault((x["E"], x["ad"], x["r"], x["w"]), []).append(x)
    ev, moved = [], []
    for (E, ad, r, w), xs in sorted(groups.items(), key=lambda kv: (kv[0][2], kv[0][0], kv[0][1])):
        base = [y for y in campaign if y["ad"] == ad and y["r"] == r and y["w"] == w and y["E"] == 1e10]
        m, se = mean_se([x["phi"] for x in xs])
        u = statistics.fmean(x["u_vc"] for x in xs)
        if not base:
            ev.append(f"{r:g} µm, E {E:.0e}, Ad {ad:g}: φ {pm(m, se)} ({len(xs)}), U0/v_c {u:.3g}")
            continue
        mb, _ = mean_se([y["phi"] for y in base])
        moved.append(abs(m - mb))
        ev.append(f"{r:g} µm, E {E:.0e}, Ad {ad:g}: φ {pm(m, se)} ({len(xs)}) against {mb:.3f} at E 1e10 (Δφ {m - mb:+.3f}); "
                  f"U0/v_c {u:.3g} against {statistics.fmean(y['u_vc'] for y in base):.3g}")
    verdict = ("not established" if not moved else
               "Ad collapses E within 0.03" if max(moved) <= 0.03 else
               "Ad does not collapse E (U0/v_c against Ad: the collapse row)")
    return target, verdict, "; ".join(ev)


def low_ad_box_check(lo):
    """Ad < 1: every settled run inside phi 0.55-0.64 and Z 4-6. A run outside by less than its own stated
    fidelity bound (phi_fidelity_bound, z_fidelity_bound) is named and the verdict says so; further out
    it is not met."""
    def outside(x):
        return (max(0.55 - x["phi"], x["phi"] - 0.64, 0.0), max(4.0 - x["z"], x["z"] - 6.0, 0.0))
    out = [(x, *outside(x)) for x in lo if any(d > 0 for d in outside(x))]
    far = [x for x, dp, dz in out if dp > (x["phi_bound"] or 0) or dz > (x["z_bound"] or 0)]
    verdict = ("met" if not out else "not met" if far else
               f"met within the runs' fidelity bounds ({len(out)} of {len(lo)} outside the box by less than their bound)")
    named = "; outside: " + ", ".join(f"Ad {x['ad']:.3g}/{x['r']:g} µm/w {x['w']:g} seed {x['seed']}: φ {x['phi']:.3f}, "
                                      f"Z {x['z']:.3f} (bounds ±{fmt(x['phi_bound'], '.2f')}, ±{fmt(x['z_bound'], '.2f')})"
                                      for x, _, _ in out) if out else ""
    span = (f"{len(lo)} runs: φ {min(x['phi'] for x in lo):.3f}–{max(x['phi'] for x in lo):.3f}, "
            f"Z {min(x['z'] for x in lo):.2f}–{max(x['z'] for x in lo):.2f}")
    return verdict, span + named + "; " + ", ".join(f"Ad {x['ad']:.3g}/{x['r']:g} µm: φ {x['phi']:.3f}, Z {x['z']:.2f}"
                                                    for x in lo[:12]) + (" …" if len(lo) > 12 else "")


def regime_phi_check(xs, lo_phi, hi_phi):
    """One regime of the companion study: every settled run inside its Ad range at lo_phi <= phi < hi_phi.
    As in low_ad_box_check, a run outside by less than its own stated fidelity bound is named and the
    verdict says so; further out (or with no bound) it is not met. Returns (verdict, evidence)."""
    def margin(x):
        return max(lo_phi - x["phi"], x["phi"] - hi_phi, 0.0)
    out = [x for x in xs if not lo_phi <= x["phi"] < hi_phi]
    far = [x for x in out if x["phi_bound"] is None or margin(x) > x["phi_bound"]]
    verdict = "met" if not out else "not met" if far else "met within the runs' fidelity bounds"
    span = f"{len(xs)} runs, φ {min(x['phi'] for x in xs):.3f}–{max(x['phi'] for x in xs):.3f}"
    named = "; outside: " + ", ".join(f"Ad {x['ad']:.3g}/{x['r']:g} µm/w {x['w']:g} seed {x['seed']}: φ {x['phi']:.3f} "
                                      f"(bound ±{fmt(x['phi_bound'], '.2f')})" for x in out) if out else ""
    return verdict, span + named


def verdicts(camp, conv_rows, refs, box40, stiff, bias, extra=(), refs_before=(), below=(), below_frictionless=()):
    out = []

    def add(target, verdict, evidence):
        out.append((target, verdict, evidence))

    g = good(camp)
    near96 = [x for x in g if at_ad(x, 96)]
    if near96:
        m, se = mean_se([x["phi"] for x in near96])
        verdict = "met" if abs(m - 0.154) <= 0.03 else "not met"
        if len(near96) < 2:
            verdict = "provisional (one run): " + verdict
        groups = {}
        for x in near96:
            groups.setdefault((x["r"], x["w"]), []).append(x["phi"])
        each = "; ".join(f"{r:g} µm, w {w:g}: {pm(*mean_se(v))} ({len(v)})" for (r, w), v in sorted(groups.items()))
        add("φ(Ad ≈ 96) = 0.154 ± 0.03", verdict,
            f"{len(near96)} settled runs at Ad = 96: φ = {pm(m, se)} over all; by r_p and w: {each} (the radii do not "
            "collapse at equal Ad, below)" + phi96_causes_text(groups, conv_rows, bias, good(stiff)))
    else:
        add("φ(Ad ≈ 96) = 0.154 ± 0.03", "not established", "no settled campaign run at Ad = 96 yet")
    adh = [x for x in g if x["ad"] and x["ad"] > 1]
    if adh:
        low = min(adh, key=lambda x: x["z"])
        # The campaign runs at `standard`, full stiffness: the verdict is on its Z; the measured
        # reference - standard difference (the adaptive step and the looser rest threshold) is stated.
        ev = f"lowest settled Z {low['z']:.3f} (Ad {low['ad']:.3g}, r_p {low['r']:g} µm, `{low['preset']}`, full stiffness)"
        verdict = "met" if abs(low["z"] - 2.25) <= 0.3 else "not met"
        high = [x for x in adh if x["ad"] >= 90]  # Z falls with Ad: the lowest is at the high end
        if len(high) < 2:
            verdict = ("provisional (no settled run at Ad ≈ 96 yet): " if not high else "provisional (one run at Ad ≈ 96): ") + verdict
        if bias.get("z") is not None:
            z_ref = low["z"] + bias["z"]
            ev += (f"; the `reference` preset differs from `standard` by {bias['z']:+.3f} in Z on {bias['n']} paired runs "
                   f"({bias['where']}): {z_ref:.3f} with it added, "
                   f"{'also' if (abs(z_ref - 2.25) <= 0.3) == (verdict == 'met') else 'but then'} "
                   f"{'within' if abs(z_ref - 2.25) <= 0.3 else 'outside'} the target")
        else:
            ev += "; the reference − standard difference at this scale is not measured yet"
            verdict = "provisional (reference difference not measured): " + verdict
        add("lowest Z = 2.25 ± 0.3", verdict, ev)
    else:
        add("lowest Z = 2.25 ± 0.3", "not established", "no settled run with Ad > 1 yet")
    lo = [x for x in g if x["ad"] and x["ad"] < 1]
    if lo:
        add("Ad < 1: φ in [0.55, 0.64], 4 ≤ Z ≤ 6", *low_ad_box_check(lo))
    else:
        add("Ad < 1: φ in [0.55, 0.64], 4 ≤ Z ≤ 6", "not established", "no settled run with Ad < 1 yet")
    at1 = [x for x in g if x["ad"] == 1.0]
    if at1:
        m, se = mean_se([x["z"] for x in at1])
        verdict = "met" if abs(m - 4) <= 0.5 else "not met"
        add("Z ≈ 4 at Ad ≈ 1 (within 0.5)", verdict if len(at1) >= 2 else "provisional (one run): " + verdict,
            f"{len(at1)} run{'s' if len(at1) != 1 else ''}: Z = {pm(m, se)}")
    else:
        add("Z ≈ 4 at Ad ≈ 1", "not established", "no settled run at Ad = 1 yet")
    spreads = []
    for ad in sorted({x["ad"] for x in adh}):
        groups = {}
        for x in adh:
            if x["ad"] == ad:
                groups.setdefault((x["r"], x["w"]), []).append(x["phi"])
        if len(groups) >= 2:
            means = {k: statistics.fmean(v) for k, v in groups.items()}
            spreads.append((ad, max(means.values()) - min(means.values()), len(groups),
                            min(len(v) for v in groups.values())))
    if spreads:
        worst = max(s for _, s, _, _ in spreads)
        verdict = "met" if worst <= 0.03 else "not met"
        if any(k < 2 for *_, k in spreads):  # a single run's φ carries its seed scatter (~0.01)
            verdict = "provisional (one seed in a group): " + verdict
        add("Ad > 1: different r_p and w at equal Ad on one curve within 0.03", verdict,
            "; ".join(f"Ad {a:g}: spread {s:.3f} over {n} (r_p, w)" for a, s, n, _ in spreads))
    else:
        add("Ad > 1: one curve across r_p and w", "not established", "no Ad yet with two (r_p, w) settled")
    add(*stiffness_check(good(stiff), g))
    add(*collapse_check(unique(g + [x for x in good(extra) if x["preset"] in CAMPAIGN_FIDELITIES])))
    add(*similarity_check(g))
    add(*adhesive_regimes_check(g))
    add(*frictionless_verdict(good([x for x in refs if x["w"] == 0 and x["mu"] == 0]),
                              good([x for x in refs_before if x["w"] == 0 and x["mu"] == 0])))
    b40 = good(box40)
    if b40:
        ev = []
        ok = True
        for x in b40:
            same = [y for y in g if y["ad"] == x["ad"] and y["r"] == x["r"] and y["w"] == x["w"]]
            if len(same) >= 2:
                m, se = mean_se([y["phi"] for y in same])
                sd = statistics.stdev([y["phi"] for y in same])
                ok = ok and abs(x["phi"] - m) <= 2 * sd
                ev.append(f"Ad {x['ad']:g}: L = 40: {x['phi']:.3f} against L = 20: {pm(m, se)} (seed sd {sd:.3f})")
        add("L = 40 r_p against 20 r_p within the seed scatter", ("met" if ok else "not met") if ev else "not established",
            "; ".join(ev) or "the L = 20 runs at the same points are not all in yet")
    else:
        add("L = 40 r_p against 20 r_p within the seed scatter", "not established", "no settled L = 40 run yet")
    # Inside each regime only: Ad = 0.01 and 1 are where the regimes meet, shown but not judged.
    # The runs below the campaign's range (`rcp_regime`, the same protocol and preset) join it here.
    reg, untested = [], []
    g_reg = g + [x for x in good(below) if x["preset"] in CAMPAIGN_FIDELITIES]
    edges = [x for x in g_reg if at_ad(x, 0.01) or at_ad(x, 1.0)]
    for lo_, hi_, name, phi_range in ((0, 0.0095, f"RCP (φ ≥ {RCP_PHI:g})", (RCP_PHI, 1.0)),
                                      (0.0105, 0.95, f"RLP (0.53 ≤ φ < {RCP_PHI:g})", (0.53, RCP_PHI))):
        xs = sorted((x for x in g_reg if x["ad"] and lo_ < x["ad"] < hi_), key=lambda x: x["ad"])
        if xs:
            reg.append((name, *regime_phi_check(xs, *phi_range)))
        else:
            untested.append(name)
    edge_text = ("; at the edges (not judged): " + ", ".join(f"Ad {x['ad']:.3g}: {x['phi']:.3f}" for x in sorted(edges, key=lambda x: x["ad"])[:6])
                 if edges else "")
    untested_text = ("; " + " and ".join(untested) + ": no settled run inside it (the campaign's lowest Ad is 0.01, "
                     "the RCP regime's edge; `rcp_regime` runs 5 µm at Ad 0.003 and 0.001)" if untested else "")
    # Beds without adhesion are Ad = 0, but frictional and under their weight: shown beside, not judged.
    ad0 = [x for x in good(refs) if x["w"] == 0 and (x["mu"] or 0) > 0]
    if ad0:
        untested_text += ("; without adhesion (Ad = 0, not judged: gravity-gathered, U0 0.5 m/s): " +
                          ", ".join(f"μ {x['mu']:g}: {x['phi']:.3f}" for x in sorted(ad0, key=lambda x: (x["mu"], x["phi"]))))
    if any(x["ad"] and x["ad"] < 0.0095 for x in good(below)):
        untested_text += rcp_past_stop_probe()
    # The RCP regime's run without friction, beside it: does friction keep the bed below RCP?
    for x in good(below_frictionless):
        same = [y for y in good(below) if y["ad"] == x["ad"] and y["r"] == x["r"] and y["seed"] == x["seed"]]
        untested_text += (f"; the same run without friction (μ 0, beside, not judged): Ad {x['ad']:.3g}: φ {x['phi']:.3f}, "
                          f"Z {x['z']:.2f}" + (f", against φ {same[0]['phi']:.3f}, Z {same[0]['z']:.2f} at μ "
                                                 f"{same[0]['mu']:g}" if same else ""))
        if x["phi"] < RCP_PHI:
            untested_text += (": without friction the bed is still below RCP, so friction does not explain the miss "
                              "(a guess, not tested: nothing presses these beds as they form, " +
                              (f"the weight's effect being {x['g_eff']:.0e} of the impact speed" if x["g_eff"] is not None
                               else "gravity being off") +
                              ", while the beds without adhesion are gathered by their weight)")
    if reg:
        states = [r[1] for r in reg]
        verdict = ("met" if all(v == "met" for v in states) else "not met" if "not met" in states
                   else "met within the runs' fidelity bounds")
        if len(reg) > 1 and any(v != "met" for v in states):
            verdict += " (" + "; ".join(f"{n.split(' ')[0]}: {v}" for n, v, _ in reg) + ")"
        if untested:
            verdict += " (" + ", ".join(n.split(" ")[0] for n, _, _ in reg) + " only; " + \
                       ", ".join(n.split(" ")[0] for n in untested) + " not tested)"
        add("regimes of the companion study (RCP Ad < 0.01, RLP 0.01–1)", verdict,
            "; ".join(f"{n}: {e}" for n, _, e in reg) + untested_text + edge_text)
    else:
        add("regimes of the companion study", "not established", "no settled run inside a regime yet" + edge_text)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    a = ap.parse_args()
    sets = {n: [row(r) for r in load(n)] for n in ("convergence", "fig1", "campaign", "standard_beside_reference",
                                                     "reference", "no_adhesion", "stiffness", "box40", "rcp_regime",
                                                     "rcp_frictionless")}
    # The tables list each file's runs as they are; the figures and verdicts take a capped run's continuation.
    campaign_runs, sets["campaign_continued"] = with_continuations(sets["campaign"], load("campaign_continued"))
    raw_fig1 = load("fig1")
    conv_table, conv_dec = convergence(sets["convergence"])
    # Fidelity bias at this scale: reference minus standard on the same points and seeds.
    pairs = []
    std = {(x["r"], x["w"], x["ad"], x["seed"]): x for x in good(sets["standard_beside_reference"] + campaign_runs)}
    for x in good(sets["reference"]):
        y = std.get((x["r"], x["w"], x["ad"], x["seed"]))
        if y:
            pairs.append((x["phi"] - y["phi"], x["z"] - y["z"], x["r"], x["ad"]))
    bias = {"phi": statistics.fmean(p[0] for p in pairs) if pairs else None,
            "z": statistics.fmean(p[1] for p in pairs) if len(pairs) >= 2 else None, "n": len(pairs),
            "where": "r_p " + ", ".join(f"{r:g}" for r in sorted({p[2] for p in pairs})) + " µm at Ad " +
                     ", ".join(f"{a:g}" for a in sorted({p[3] for p in pairs}))}
    # The campaign at one fidelity: the rate study's runs (the reduction of before 2026-12-18) are not its points.
    camp = [x for x in campaign_runs if x["phi_in"] == CAMPAIGN_PHI_IN and x["preset"] in CAMPAIGN_FIDELITIES]
    g = good(camp)
    points_eos = [x for x in g if x["ad"] and x["ad"] > 1 and x["preset"] in CAMPAIGN_FIDELITIES and (x["g_eff"] or 0) < 0.03]
    cdf_runs = sorted([x for x in points_eos if x["cdf"]], key=lambda x: x["ad"])
    cdf_runs = [cdf_runs[i] for i in sorted({0, len(cdf_runs) // 2, len(cdf_runs) - 1})] if len(cdf_runs) >= 3 else cdf_runs
    eos = eos_report(a.build, points_eos, cdf_runs)
    figs = {"convergence": convergence_svg(conv_table, os.path.join(DOCS, "reproduction_convergence.svg")),
            "fig2": fig2_svg(camp + sets["rcp_regime"] + sets["no_adhesion"], os.path.join(DOCS, "reproduction_fig2.svg")),
            "sticking": sticking_svg(unique(camp + [x for x in sets["standard_beside_reference"] + sets["stiffness"]
                                                    if x["preset"] in CAMPAIGN_FIDELITIES]),
                                     os.path.join(DOCS, "reproduction_sticking.svg")),
            "fig3": fig3_svg(points_eos, eos, cdf_runs, os.path.join(DOCS, "reproduction_fig3.svg")),
            "fig1": fig1_svg(a.build, raw_fig1, os.path.join(DOCS, "reproduction_fig1.svg"))}
    checks = verdicts(camp, sets["convergence"], sets["no_adhesion"], sets["box40"], sets["stiffness"], bias,
                      extra=sets["standard_beside_reference"] + sets["stiffness"],
                      refs_before=[row(r) for r in load(NO_ADHESION_BEFORE_WEIGHT_REST)], below=sets["rcp_regime"],
                      below_frictionless=sets["rcp_frictionless"])
    write_doc(sets, conv_table, conv_dec, bias, eos, figs, checks, a.build)


def with_continuations(rows, continued_records):
    """The campaign's rows with each run that reached the default cap unsettled replaced by its
    continuation (campaign.py's continued_specs: the same spec and seed, a longer cap), and those rows."""
    import campaign  # noqa: E402 (the same folder)
    continued = {campaign.original_key(rec["spec"]): row(rec) for rec in continued_records}
    return [continued.get(x["key"], x) for x in rows], list(continued.values())


def continued_text(sets):
    """One line on the continued runs, if any: which, and how each ended."""
    import campaign  # noqa: E402 (the same folder)
    rows = sets.get("campaign_continued") or []
    if not rows:
        return ""
    each = "; ".join(f"r_p {x['r']:g} µm, w {x['w']:g}, Ad {x['ad']:g}, seed {x['seed']}: "
                     + (f"settled at {x['sim_ms']:.0f} ms by the {x['by'].replace('_', ' ')} rule, φ {x['phi']:.3f}, Z {x['z']:.2f}"
                        if x["settled"] else f"still not settled at {x['sim_ms']:.0f} ms")
                     for x in rows)
    return (f"\n{len(rows)} campaign run{'s' if len(rows) != 1 else ''} reached the default simulated-time cap "
            "unsettled and ran on as `campaign_continued` (the same spec and seed, `max_sim_time_s` at "
            f"{campaign.CONTINUE_CAP_FACTOR:g} times that cap; the campaign's rows, figures and verdicts use the continuation): {each}.\n")


def campaign_plan():
    """Runs planned per set (campaign.py's run_sets) and the specs of those not yet in, per set."""
    import campaign  # noqa: E402 (the same folder)
    planned, left = {}, {}
    for name, specs in campaign.run_sets().items():
        done = campaign.done_keys(name)
        planned[name] = len(specs)
        left[name] = [x for x in specs if campaign.key_of(x) not in done]
    return planned, left


def left_text(left, build):
    """What is still to run, by set, r_p and w, with the dry run's expected core-hours."""
    groups, hours = {}, 0.0
    adhpackd = os.path.join(build, "server", "adhpackd")
    for name in ("campaign", "campaign_continued", "rcp_regime", "rcp_frictionless", "full_stiffness_adaptive", "stiffness"):
        for spec in left.get(name, []):
            key = (name, spec["particles"]["radius_um"], spec["material"]["work_of_adhesion_mJ_m2"])
            groups.setdefault(key, []).append(spec)
            if os.path.exists(adhpackd):
                proc = subprocess.run([adhpackd, "run", "--estimate", "-"], input=json.dumps(spec),
                                      capture_output=True, text=True)
                if proc.returncode == 0:
                    hours += json.loads(proc.stdout)["estimate"]["wall_time_s"] / 3600
    if not groups:
        return "Every run of the campaign's sets is in."
    parts = []
    for (name, r, wm), specs in sorted(groups.items()):
        ads = sorted({x["deposition"].get("adhesion_number") for x in specs})
        seeds = sorted({x["seed"] for x in specs})
        parts.append(f"{name} {r:g} µm, w {wm:g}: Ad {', '.join(f'{a:g}' for a in ads)} "
                     f"(seed{'s' if len(seeds) > 1 else ''} {', '.join(map(str, seeds))}; {len(specs)} run{'s' if len(specs) != 1 else ''})")
    cost = f", about {hours:.0f} core-hours by the dry run's estimate" if hours else ""
    return (f"Still to run ({sum(len(v) for v in groups.values())} runs{cost}; the verdicts below are on the "
            "runs that are in): " + "; ".join(parts) + ".")


def summary_text(checks):
    """The verdict table in four plain lists: what matches the paper, what does not, what waits on data,
    and what is measured without a target of the paper's."""
    kinds = {"matches the paper": [], "does not match": [], "not settled yet": [], "measured beside the paper": []}
    for target, verdict, _ in checks:
        v = verdict.lower()
        if v.startswith(("provisional", "not established")) or "not tested" in v:
            kind = "not settled yet"
        elif v.startswith(("not met", "inconsistent")):
            kind = "does not match"
        elif v.startswith(("met", "consistent")):
            kind = "matches the paper"
        else:
            kind = "measured beside the paper"
        kinds[kind].append(f"{target} ({verdict})")
    lines = [f"- {kind.capitalize()}: " + "; ".join(items) + "." for kind, items in kinds.items() if items]
    return "\n".join(lines) + "\n\nEach line's evidence is in the verdict table below.\n"


def write_doc(sets, conv_table, conv_dec, bias, eos, figs, checks, build):
    total = sum(len(v) for v in sets.values())
    path = os.path.join(DOCS, "reproduction.md")
    with open(path, "w") as f:
        w = f.write
        w("# Reproducing Liu, Li, Baule & Makse (2015) at the paper's scale\n\n")
        w("Liu, Li, Baule & Makse, *Adhesive loose packings of small dry particles*, Soft Matter 2015 "
          "(arXiv 1410.2165): 1000 spheres in a periodic box of side L = 20 r_p, entering at U0 through the "
          "top of a control volume above the bed, gravity a correction below 3 % of the impact speed; "
          "radii 1–50 µm, w = 5–30 mJ/m², Ad = w / (2 ρ U0² r_p) from 0.01 to ~100.\n\n")
        w(f"This page is written by `python3 tests/bench/reproduction/report.py` from the {total} runs in "
          "`docs/data/reproduction/*.jsonl` (each with its full spec and result), which "
          "`tests/bench/reproduction/campaign.py` appends to as each run finishes, through the daemon as "
          f"sweeps; a rerun of the campaign skips what is there. Written {time.strftime('%Y-%m-%d %H:%M')}.\n\n")
        w("## In short\n\n" + summary_text(checks) + "\n")
        w("## What this replaces\n\n")
        w("An earlier reproduction ran 100 spheres in a 5 r_p box (2.5 diameters), released as one dense "
          "column at the `draft` preset with gravity over a ~200 r_p fall. It is withdrawn: frictionless beds "
          "came out at φ 0.653–0.662, above random close packing, which points at ordering in the tiny box; "
          "10 µm spheres at a nominal Ad = 50 landed at about twice U0 (Ad_effective ≈ 11) while the result "
          "said 50; and φ at Ad = 100 depended on the column's φ0 (0.271 / 0.230 / 0.211 at φ0 = 0.05 / 0.02 "
          "/ 0.01), so it was not converged in the arrival flux. Everything below is the paper's scene.\n\n")
        w("## Protocol and material\n\n")
        w("- Scene: N = 1000, L = 20 r_p, `insertion: inlet` with H = 10 r_p and the arrival rate below; "
          "the floor at z = 0, x and y periodic, a reflecting lid one diameter above the inlet.\n")
        w("- Material (the paper's constants are in its supplementary information, which we do not have): "
          "ρ = 2500 kg/m³, E = 1e10 Pa, ν = 0.33, restitution 0.5, μ = 0.3, Θ_crit = 0.01 rad, "
          "rolling damping η_R = η_N R; w as each run says.\n")
        w("- Gravity is on where its predicted effect on the impact speed is below 3 % (g H / U0² < 0.03) "
          "and off elsewhere (the paper's limit Fr → ∞); every run reports the measured effect "
          "(`gravity_effect`) and Ad_effective beside the nominal Ad.\n")
        w("- Fidelity: the campaign (figs. 2 and 3, the verdicts) at the `standard` preset, full stiffness with "
          "the adaptive time step (its preset since 2026-12-18): every 1 µm run at the table of 2026-12-18 "
          "(time-step factor s = 1), the other radii at that of 2026-12-18b or c (s = 2, which moves only the "
          "adaptive step's coarsest rung; c changed `draft` only). At 1 µm, Ad 3 and 50, two seeds, both lie within 0.005 in φ and "
          "0.04 in Z of `reference` on the same seeds (docs/fidelity.md), so the two are drawn as one "
          "curve, and said so here; `reference` runs beside them at r_p 1 and 5 µm, "
          "Ad 3 and 50 measure the bias. The rate study and fig. 1 were run before, at the reduced stiffness "
          "(nominal λ 1e-2, raised by the validity guard) with the fixed step, the `standard` of then; their "
          "specs name those knobs. No other fidelities are mixed in one curve.\n")
        w("- A run counts only when settled (by the energy rule or the structure rule, `settled_by`); an "
          "unsettled run is drawn open and never enters a verdict.\n\n")
        planned, left = campaign_plan()
        w("## Progress of the campaign\n\n| set | planned | runs in | settled |\n|---|---|---|---|\n")
        for n, v in sets.items():
            w(f"| {n} | {planned.get(n, '')} | {len(v)} | {len(good(v))} |\n")
        w("\n" + left_text(left, build) + "\n" + continued_text(sets))
        w("\n## Arrival rate: the convergence study\n\n")
        w("φ_in = rate · V0 / (U0 L²), the solid fraction of the incoming stream. At Ad = 10 and 96 (r_p = 1 µm, "
          "w = 30 mJ/m²) the rate is halved from φ_in = 0.02 until φ moves by less than 0.01 and Z by less "
          "than 0.05 (at least 3 seeds a rate; at Ad 10, where three left the halving from 0.01 to 0.005 open, six "
          "at those two rates).\n\n| Ad | φ_in | settled / runs | φ | Z |\n|---|---|---|---|---|\n")
        for ad, q, ((pm_, pse), (zm, zse), n, nall) in conv_table:
            w(f"| {ad:g} | {q:g} | {n} / {nall} | {pm(pm_, pse)} | {pm(zm, zse)} |\n")
        for ad, c in conv_dec.items():
            w(f"\nAd = {ad:g}: " + convergence_text(ad, c, conv_table))
        w("\n\n" + default_rate_text(conv_dec) + "\n\n")
        if figs["convergence"]:
            w("![φ and Z against the arrival rate](reproduction_convergence.svg)\n\n")
        w("## Verdicts\n\n| the paper | verdict | evidence |\n|---|---|---|\n")
        for t, v, e in checks:
            w(f"| {t} | {v} | {e} |\n")
        w("\n")
        if bias["n"]:
            w(f"Fidelity bias at this scale (reference − standard, {bias['n']} pairs, {bias['where']}; `standard` as the "
              f"campaign has it at each radius, s = 1 at 1 µm): Δφ = {fmt(bias['phi'], '+.3f')}, "
              f"ΔZ = {fmt(bias['z'], '+.3f')}. Each preset against `reference`, point by point: docs/fidelity.md.\n\n")
        else:
            w("Fidelity bias at this scale: not measured yet (the `reference` runs are queued after the campaign's "
              "first seed).\n\n")
        w("## Figures\n\n")
        if figs["fig2"]:
            w("Fig. 2: φ against Ad (markers per r_p, colours per w; open: not settled), Z(Ad) inset.\n\n"
              "![fig. 2](reproduction_fig2.svg)\n\n")
        if figs["sticking"]:
            w("Not in the paper: φ against U0/v_c, the impact speed over the two-sphere sticking threshold of each "
              "run's own contact (the collapse test of the verdicts; campaign runs, the `standard` runs beside "
              "`reference` and the stiffness set).\n\n![φ against U0/v_c](reproduction_sticking.svg)\n\n")
        if figs["fig3"]:
            w("Fig. 3: (Z, φ) of the settled adhesive runs (Ad > 1, `standard`, gravity effect < 3 %) on the "
              "adhesive branch of the equation of state (docs/eos.md) with the fitted c3 and its 95 % band, "
              "and P(c) of three runs against the theory.\n\n![fig. 3](reproduction_fig3.svg)\n\n")
            for v in eos["mlp"]["verdicts"]:
                w(f"- {v}\n")
            w("\n")
        if figs["fig1"]:
            w("Fig. 1: packings coloured by contact number (U0 = 0.5, 2, 6 m/s at 1 µm; 1, 5, 10 µm at 1 m/s; "
              "w = 30 mJ/m²), drawn from their H5MD snapshots.\n\n![fig. 1](reproduction_fig1.svg)\n\n")
        w("## Runs\n\nU0/v_c: the impact speed over the two-sphere sticking threshold of the run's own contact "
          "(report.py, `sticking_ratio`).\n\n"
          "| set | job | r_p (µm) | w | E (Pa) | Ad | Ad_eff | U0/v_c | gravity | φ_in | preset | seed | φ | Z | settled | wall (min) |\n")
        w("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")
        for n, v in sets.items():
            for x in sorted(v, key=lambda x: (x["w"], x["r"], x["ad"] or 0, x["seed"])):
                w(f"| {n} | {x['job']} | {x['r']:g} | {x['w']:g} | {x['E']:.0e} | {fmt(x['ad'], '.3g')} | {fmt(x['ad_eff'], '.3g')} | "
                  f"{fmt(x['u_vc'], '.3g')} | "
                  f"{'on' if x['gravity'] else 'off'} | {x['phi_in']:g} | {x['preset']} | {x['seed']} | {fmt(x['phi'])} | "
                  f"{fmt(x['z'], '.2f')} | {(x['by'] or 'no') if x['settled'] else 'no'} | {fmt((x['wall'] or 0) / 60, '.1f')} |\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
