#!/usr/bin/env python3
"""Writes docs/reproduction.md, its evidence and reanalysis pages and its figures from the campaign's runs
(campaign.py; reproduce.py for a campaign of your own).

Reads <data-dir>/<set>.jsonl (default docs/data/reproduction/) and writes into <out-dir> (default docs/):
  reproduction.md                    the verdict table (one line a claim, the paper's number, ours, the
                                     verdict on all runs and inside the gravity envelope), what the
                                     reanalysis found, the figures, how to reproduce fig. 2
  reproduction-evidence.md           each claim's full verdict and the runs it rests on; the rate study
  reproduction-reanalysis.md         the envelope, the fits of φ and Z against two numbers, the EOS end
                                     point (reanalysis.py computes them)
  data/reproduction/runs.csv         every run, one line each
  reproduction_convergence.svg       phi and Z against the inlet's arrival rate (the rate study)
  reproduction_fig2.svg              phi against Ad, semi-log, markers per r_p and w, Z(Ad) inset
  reproduction_fig2_a0r.svg          the same coloured by a0/R, and Z(Ad) beside it
  reproduction_map.svg               the (Ad, a0/R) map of the runs, coloured by phi
  reproduction_sticking.svg          phi against U0/v_c
  reproduction_fig3.svg              (Z, phi) of every settled adhesive run on the adhesive EOS with
                                     the fitted c3 and its band, and P(c) of three runs against theory
  reproduction_eos_ends.svg          the same runs with three curve forms held at either end point
  reproduction_fig1.svg              six packings coloured by contact number (from H5MD snapshots)
Nothing is tuned: a target missed is reported as missed, a target without enough settled runs as not
established.

  python3 tests/bench/reproduction/report.py [--build build] [--data-dir DIR] [--out-dir DIR]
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
import eos_branch  # noqa: E402
import reanalysis  # noqa: E402
import reanalysis_figures  # noqa: E402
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
    knobs of the early `standard` (reduced stiffness; campaign.reduced) by that name; else the preset and
    the knobs set by hand. Names say what the knobs are, not when a revision was made (PRESET_REVISIONS)."""
    extra = {k: v for k, v in fid.items() if k != "preset"}
    if not extra:
        return fid["preset"]
    if fid["preset"] == "draft" and extra.get("rest_energy_fraction") == 1e-7:
        step = (f"adaptive δ_C/{1 / extra['adaptive_crossing_fraction']:.0f}" if extra.get("adaptive_time_step")
                else "fixed step")
        half = ", s 0.5" if extra.get("time_step_factor") == 0.5 else ""
        return f"early standard (reduced λ), {step}{half}"
    return fid["preset"] + " + " + ", ".join(f"{k} {v}" for k, v in sorted(extra.items()))


# The campaign's fidelities: `standard` as its table stood on 2026-12-18 (s = 1; every 1 um run) and as it
# stands since 2026-12-18b (s = 2). At 1 um, Ad 3 and 50, both against `reference` on the same seeds:
# docs/fidelity.md, "The presets at the paper's scale".
STANDARD_2026_12_18 = "standard at s = 1"
# What a preset revision is, said once on the page; the names above are by their knobs.
PRESET_REVISIONS = (
    "A *preset revision* is one version of the table that says what a fidelity preset's knobs are "
    "(stiffness reduction λ, time step, rest threshold); every result records the one it ran with "
    "(`preset_revision`). The runs here span three, named on this page by their knobs: the *early "
    "standard* (reduced stiffness, nominal λ 1e-2, fixed time step: the rate study and fig. 1), "
    "*standard at s = 1* (full stiffness, adaptive step, time-step factor 1: every 1 µm campaign run) "
    "and *standard* (the same at s = 2, which doubles only the adaptive step's coarsest rung: the other radii).")
CAMPAIGN_FIDELITIES = ("standard", STANDARD_2026_12_18)
# The inlet's arrival rate the campaign runs at (the spec's default `inlet_volume_fraction`), and the
# rate study's rule: a halving of the rate that moves phi by less than this and Z by less than that.
CAMPAIGN_PHI_IN = 0.01
RATE_RULE_PHI, RATE_RULE_Z = 0.01, 0.05
# The companion study's random close packing regime starts at this phi.
RCP_PHI = 0.62


def run_fidelity(spec_fidelity, result):
    """fidelity_label, with `standard` named alone told apart by the knobs the run used (its result's
    model.fidelity): s = 1 is the revision before the current one (those runs' binaries predate
    `preset_revision`)."""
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
        history = (f". Before the weight's bound (the same seeds stopped by the preset's 1e-7 of the "
                   f"arrivals' energy alone, stored apart in `{NO_ADHESION_BEFORE_WEIGHT_REST}.jsonl`) they counted "
                   f"Z = {pm(zb, zbse)}: those beds still rang by more than "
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
    return (f". What longer creep does: seed 1 at `standard` at s = 1 with an 80 ms cap and the "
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
            "rest_basis": r.get("rest_energy_basis", "rest_energy_fraction"),
            "a0R": reanalysis.a0_over_r(r, s["particles"]["radius_um"]),
            "tabor": reanalysis.tabor_parameter(rec.get("canonical_spec") or s),
            "g_pred": reanalysis.predicted_gravity_effect(r, rec.get("canonical_spec") or s)}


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
    lo, hi = reanalysis_figures.log_range([x["ad"] for x in pts] + [96.0])
    xr = (min(lo, 0.005), max(hi, 200.0))  # every run inside the axes, the Ad 0.001 and 0.003 ones too
    ax = svg.Axes(80, 30, 560, 380, xr, (0.0, 0.7), xlog=True)
    ax.frame("Ad (adhesion number, nominal)", "φ", reanalysis_figures.decades(*xr), [0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7])
    reanalysis_figures.inside_or_raise(ax, [(x["ad"], x["phi"]) for x in pts], "fig. 2")
    ax.hline(0.64, "RCP 0.64")
    ax.vline(1.0, "Ad = 1")
    ax.point(96, 0.154, "down", "black", filled=False, size=6, yerr=0.03)
    for x in pts:
        ax.point(x["ad"], x["phi"], RADIUS_MARKER.get(x["r"], "circle"), W_COLOUR.get(x["w"], "black"), filled=x["settled"])
    # Low Ad and low φ stay empty (beds there are dense): the Z(Ad) inset goes in that corner.
    inset = svg.Axes(130, 225, 210, 130, xr, (1.5, 7.0), xlog=True)
    inset.frame("Ad", "Z", [t for t in reanalysis_figures.decades(*xr) if abs(math.log10(t)) % 2 == 0], [2, 4, 6], font=10)
    reanalysis_figures.inside_or_raise(inset, [(x["ad"], x["z"]) for x in pts], "fig. 2's Z inset")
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
    lo, hi = reanalysis_figures.log_range([x["u_vc"] for x in pts])
    xr = (min(lo, 1.0), max(hi, 1000.0))
    ax = svg.Axes(80, 30, 560, 380, xr, (0.0, 0.7), xlog=True)
    ax.frame("U0 / v_c (impact speed over the two-sphere sticking threshold)", "φ", reanalysis_figures.decades(*xr),
             [0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7])
    reanalysis_figures.inside_or_raise(ax, [(x["u_vc"], x["phi"]) for x in pts], "φ against U0/v_c")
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
        out += (f"; in the rate study (1 µm, w 30, the early standard's reduced stiffness) φ is {pm(*mean_se(at_campaign))} "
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


def claim(cid, kind, target, paper, ours, verdict, evidence):
    """One line of the verdict table: an id (the evidence page's anchor), whether it is the paper's claim
    or a check of our own, the claim in a few words, the paper's number, ours, the verdict and the evidence."""
    return {"id": cid, "kind": kind, "target": target, "paper": paper, "ours": ours, "verdict": verdict,
            "evidence": evidence}


def short_verdict(verdict):
    """The verdict's first words, for a table cell: up to its first colon, then up to its first
    parenthesis ("not met: flatter in 2 of 12" is "not met"); a provisional verdict keeps its reason."""
    if verdict.startswith("provisional"):
        return verdict.split(":")[0]
    return verdict.split(":")[0].split(" (")[0].strip()


def span(values, spec=".3f"):
    return f"{min(values):{spec}}–{max(values):{spec}}"


def verdicts(camp, conv_rows, refs, box40, stiff, bias, extra=(), refs_before=(), below=(), below_frictionless=()):
    """Every claim of the paper and every check of our own on these runs, as claim() records."""
    out = []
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
        means = [statistics.fmean(v) for v in groups.values()]
        ours = (f"{span(means)} over {len(groups)} (r_p, w); {pm(m, se)} over all {len(near96)} runs" if len(groups) > 1
                else f"{pm(m, se)} ({len(near96)} runs, one (r_p, w))")
        out.append(claim("phi96", "paper", "φ at Ad ≈ 96", "0.154 ± 0.03", ours, verdict,
                         f"{len(near96)} settled runs at Ad = 96: φ = {pm(m, se)} over all; by r_p and w: {each} (the radii do not "
                         "collapse at equal Ad, below)" + phi96_causes_text(groups, conv_rows, bias, good(stiff))))
    else:
        out.append(claim("phi96", "paper", "φ at Ad ≈ 96", "0.154 ± 0.03", "—", "not established",
                         "no settled campaign run at Ad = 96 yet"))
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
        out.append(claim("lowest-z", "paper", "lowest Z", "2.25 ± 0.3",
                         f"{low['z']:.2f} ({low['r']:g} µm, w {low['w']:g}, Ad {low['ad']:g})", verdict, ev))
    else:
        out.append(claim("lowest-z", "paper", "lowest Z", "2.25 ± 0.3", "—", "not established", "no settled run with Ad > 1 yet"))
    lo = [x for x in g if x["ad"] and x["ad"] < 1]
    if lo:
        verdict, ev = low_ad_box_check(lo)
        out.append(claim("low-ad", "paper", "Ad < 1: dense beds", "φ 0.55–0.64, Z 4–6",
                         f"φ {span([x['phi'] for x in lo])}, Z {span([x['z'] for x in lo], '.2f')} ({len(lo)} runs)", verdict, ev))
    else:
        out.append(claim("low-ad", "paper", "Ad < 1: dense beds", "φ 0.55–0.64, Z 4–6", "—", "not established",
                         "no settled run with Ad < 1 yet"))
    at1 = [x for x in g if x["ad"] == 1.0]
    if at1:
        m, se = mean_se([x["z"] for x in at1])
        verdict = "met" if abs(m - 4) <= 0.5 else "not met"
        out.append(claim("z-ad1", "paper", "Z at Ad ≈ 1", "4 ± 0.5", f"{pm(m, se, '.2f')} ({len(at1)} runs)",
                         verdict if len(at1) >= 2 else "provisional (one run): " + verdict,
                         f"{len(at1)} run{'s' if len(at1) != 1 else ''}: Z = {pm(m, se)}"))
    else:
        out.append(claim("z-ad1", "paper", "Z at Ad ≈ 1", "4 ± 0.5", "—", "not established", "no settled run at Ad = 1 yet"))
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
        out.append(claim("one-curve", "paper", "Ad > 1: one curve for every r_p and w", "spread ≤ 0.03 at equal Ad",
                         f"spread {span([s for _, s, _, _ in spreads], '.2f')} at Ad {', '.join(f'{a:g}' for a, *_ in spreads)}",
                         verdict, "; ".join(f"Ad {a:g}: spread {s:.3f} over {n} (r_p, w)" for a, s, n, _ in spreads)))
    else:
        out.append(claim("one-curve", "paper", "Ad > 1: one curve for every r_p and w", "spread ≤ 0.03 at equal Ad", "—",
                         "not established", "no Ad yet with two (r_p, w) settled"))
    target, verdict, ev = adhesive_regimes_check(g)
    found = re.search(r"in (\d+) of (\d+)", verdict)
    ours = (f"flatter above Ad 20 in {found.group(1)} of {found.group(2)} (r_p, w)" if found else
            "flatter above Ad 20 in every (r_p, w)" if verdict == "met" else "—")
    out.append(claim("asymptotic", "paper", "flatter above Ad 20 than at Ad 1–20", "every (r_p, w) (companion study)",
                     ours, verdict, ev))
    # The companion study's regimes below Ad 1, inside each only: Ad = 0.01 and 1 are where the regimes
    # meet, shown but not judged. The runs below the campaign's range (`rcp_regime`, the same protocol and
    # preset) join it here.
    g_reg = g + [x for x in good(below) if x["preset"] in CAMPAIGN_FIDELITIES]
    edges = [x for x in g_reg if at_ad(x, 0.01) or at_ad(x, 1.0)]
    edge_text = ("; at the edges (not judged): " + ", ".join(f"Ad {x['ad']:.3g}: {x['phi']:.3f}" for x in sorted(edges, key=lambda x: x["ad"])[:6])
                 if edges else "")
    beside_rcp = ""
    if any(x["ad"] and x["ad"] < 0.0095 for x in good(below)):
        beside_rcp += rcp_past_stop_probe()
    for x in good(below_frictionless):  # the RCP regime's run without friction: does friction keep it below RCP?
        same = [y for y in good(below) if y["ad"] == x["ad"] and y["r"] == x["r"] and y["seed"] == x["seed"]]
        beside_rcp += (f"; the same run without friction (μ 0, beside, not judged): Ad {x['ad']:.3g}: φ {x['phi']:.3f}, "
                       f"Z {x['z']:.2f}" + (f", against φ {same[0]['phi']:.3f}, Z {same[0]['z']:.2f} at μ "
                                              f"{same[0]['mu']:g}" if same else ""))
        if x["phi"] < RCP_PHI:
            beside_rcp += (": without friction the bed is still below RCP, so friction does not explain the miss "
                           "(a guess, not tested: nothing presses these beds as they form, " +
                           (f"the weight's effect being {x['g_eff']:.0e} of the impact speed" if x["g_eff"] is not None
                            else "gravity being off") +
                           ", while the beds without adhesion are gathered by their weight)")
    ad0 = [x for x in good(refs) if x["w"] == 0 and (x["mu"] or 0) > 0]  # Ad = 0, frictional: beside, not judged
    beside_rlp = ("; without adhesion (Ad = 0, not judged: gravity-gathered, U0 0.5 m/s): " +
                  ", ".join(f"μ {x['mu']:g}: {x['phi']:.3f}" for x in sorted(ad0, key=lambda x: (x["mu"], x["phi"])))) if ad0 else ""
    for cid, lo_, hi_, target, paper, phi_range, beside in (
            ("rcp", 0, 0.0095, "Ad < 0.01: the RCP regime", f"φ ≥ {RCP_PHI:g} (companion study)", (RCP_PHI, 1.0), beside_rcp),
            ("rlp", 0.0105, 0.95, "0.01 < Ad < 1: the RLP regime", f"0.53 ≤ φ < {RCP_PHI:g} (companion study)",
             (0.53, RCP_PHI), beside_rlp + edge_text)):
        xs = sorted((x for x in g_reg if x["ad"] and lo_ < x["ad"] < hi_), key=lambda x: x["ad"])
        if xs:
            verdict, ev = regime_phi_check(xs, *phi_range)
            out.append(claim(cid, "paper", target, paper, f"φ {span([x['phi'] for x in xs])} ({len(xs)} runs)", verdict, ev + beside))
        else:
            out.append(claim(cid, "paper", target, paper, "—", "not established",
                             "no settled run inside it (the campaign's lowest Ad is 0.01, the RCP regime's edge; "
                             "`rcp_regime` runs 5 µm at Ad 0.003 and 0.001)" + beside))
    target, verdict, ev = frictionless_verdict(good([x for x in refs if x["w"] == 0 and x["mu"] == 0]),
                                               good([x for x in refs_before if x["w"] == 0 and x["mu"] == 0]))
    fl = good([x for x in refs if x["w"] == 0 and x["mu"] == 0])
    ours = (f"φ {pm(*mean_se([x['phi'] for x in fl]))}, Z {pm(*mean_se([x['z'] for x in fl]), '.2f')} ({len(fl)} runs)"
            if fl else "—")
    out.append(claim("frictionless", "paper", "no adhesion, no friction: RCP", "φ ≤ 0.645, Z = 6 ± 0.3", ours, verdict, ev))
    # Checks of our own: no number of the paper's, but they say how far the campaign can be read.
    target, verdict, ev = stiffness_check(good(stiff), g)
    moved = [float(v) for v in re.findall(r"Δφ ([+-][0-9.]+)", ev)]
    out.append(claim("stiffness", "check", "softer E at the same r_p, w and Ad", "—",
                     f"φ moves by {span(moved, '+.3f')}" if moved else "—", verdict, ev))
    target, verdict, ev = collapse_check(unique(g + [x for x in good(extra) if x["preset"] in CAMPAIGN_FIDELITIES]))
    found = re.search(r"mean \|Δφ\| ([0-9.]+) at equal Ad, ([0-9.]+) at equal U0/v_c", verdict)
    out.append(claim("collapse", "check", "Ad > 1: equal Ad against equal U0/v_c", "—",
                     f"mean |Δφ| {found.group(1)} at equal Ad, {found.group(2)} at equal U0/v_c (E 1e10)" if found else "—",
                     verdict, ev))
    target, verdict, ev = similarity_check(g)
    found = re.search(r"largest \|Δφ\| ([0-9.]+), \|ΔZ\| ([0-9.]+) over (\d+) Ad", verdict)
    out.append(claim("similarity", "check", "equal Ad and r_p / w: one experiment in other units", "—",
                     f"largest |Δφ| {found.group(1)}, |ΔZ| {found.group(2)} over {found.group(3)} Ad" if found else "—",
                     verdict, ev))
    b40 = good(box40)
    ev, ok, diffs = [], True, []
    for x in b40:
        same = [y for y in g if y["ad"] == x["ad"] and y["r"] == x["r"] and y["w"] == x["w"]]
        if len(same) >= 2:
            m, se = mean_se([y["phi"] for y in same])
            sd = statistics.stdev([y["phi"] for y in same])
            ok = ok and abs(x["phi"] - m) <= 2 * sd
            diffs.append(f"{x['phi'] - m:+.3f} at Ad {x['ad']:g}")
            ev.append(f"Ad {x['ad']:g}: L = 40: {x['phi']:.3f} against L = 20: {pm(m, se)} (seed sd {sd:.3f})")
    out.append(claim("box40", "check", "box of 40 r_p against 20 r_p", "—", ("Δφ " + ", ".join(diffs)) if diffs else "—",
                     (("met" if ok else "not met") if ev else "not established") if b40 else "not established",
                     "; ".join(ev) or ("the L = 20 runs at the same points are not all in yet" if b40 else "no settled L = 40 run yet")))
    return out


def phi96_paper_like(rows):
    """φ at Ad ≈ 96 on the runs the paper describes: inside the gravity envelope and in the JKR regime
    (Tabor parameter ≥ 1). The campaign has none there (its 1 µm spheres at E 1e10 have Tabor 0.2–0.6);
    the soft and map sets vary E at 1 µm, where the envelope reaches Ad 96."""
    xs = [x for x in good(unique(rows)) if at_ad(x, 96) and x["preset"] in CAMPAIGN_FIDELITIES
          and reanalysis.in_envelope(x) and reanalysis.in_jkr(x)]
    target = "φ at Ad ≈ 96, the paper's spheres (JKR, gravity < 3 %)"
    if len(xs) < 2:
        return claim("phi96-jkr", "paper", target, "0.154 ± 0.03", "—", "not established", "fewer than two such runs")
    m, se = mean_se([x["phi"] for x in xs])
    groups = {}
    for x in xs:
        groups.setdefault((x["r"], x["w"], x["E"]), []).append(x["phi"])
    means = {k: statistics.fmean(v) for k, v in groups.items()}
    a0r = {(x["r"], x["w"], x["E"]): x["a0R"] for x in xs}
    inside_band = sum(1 for v in means.values() if abs(v - 0.154) <= 0.03)
    verdict = "met" if abs(m - 0.154) <= 0.03 else "not met"
    ours = f"{pm(m, se)} over {len(xs)} runs; {span(list(means.values()))} over {len(means)} (r_p, w, E)"
    evidence = (f"{len(xs)} settled runs at Ad 96 inside the envelope with Tabor ≥ 1 (the campaign's E 1e10 runs have none): "
                + "; ".join(f"{r:g} µm, w {w:g}, E {E:.0e} (a0/R {a0r[(r, w, E)]:.3f}): "
                            f"{means[(r, w, E)]:.3f} ({len(groups[(r, w, E)])})" for r, w, E in sorted(means))
                + f". {inside_band} of {len(means)} cells lie inside the paper's band 0.124–0.184; over a0/R "
                  f"{min(a0r.values()):.3f}–{max(a0r.values()):.3f} the cells' means spread by {max(means.values()) - min(means.values()):.3f}, "
                  f"and the lowest is {min(means.values()) - 0.154:+.3f} from the paper's 0.154")
    return claim("phi96-jkr", "paper", target, "0.154 ± 0.03", ours, verdict, evidence)


def eos_claims(ea, points):
    """The equation of state's two claims (fig. 3): c3 = 1, and the MLP end point (2, 1/8), from the
    reanalysis (reanalysis.eos_analysis) of the runs fig. 3 draws."""
    if not ea or len(points) < 4:
        return [claim("c3", "paper", "EOS gap decay c3 (fig. 3)", "1", "—", "not established", "too few runs"),
                claim("mlp", "paper", "EOS end point (fig. 3)", "MLP: Z = 2, φ = 1/8", "—", "not established", "too few runs")]
    full, sv = ea["subsets"]["all"], ea["subsets"]["single-valued"]
    fa, fs = full["c3_at_147"], sv["c3_at_147"]
    va, vs = reanalysis.c3_verdict(fa), reanalysis.c3_verdict(fs)
    word = {"differs": "not met", "consistent": "met", "not established": "not established"}
    verdict = word[va] + ("" if va == vs else f" on all runs, {word[vs]} below Z {reanalysis.Z_SINGLE_VALUED:g}")
    logo = [d["c3_at_147"]["c3"] for d in ea["logo"].get("all", {}).values()]
    ev = (f"c3 fitted with b(2) = 1.47 held (the project's fit, as fig. 3): {fa['c3']:.3f} ± {fa['c3_se']:.3f} on all "
          f"{fa['n']} runs ({(fa['c3'] - 1) / fa['c3_se']:+.1f} σ from 1); {fs['c3']:.3f} ± {fs['c3_se']:.3f} on the "
          f"{fs['n']} below Z {reanalysis.Z_SINGLE_VALUED:g} ({(fs['c3'] - 1) / fs['c3_se']:+.1f} σ)" +
          (f"; leaving one (r_p, w) group out at a time, {span(logo)} on all runs" if logo else "") +
          "; with the cut at " + ", ".join(f"Z {cut:g}: {f['c3']:.3f} ± {f['c3_se']:.3f} ({f['n']} runs)"
                                         for cut, f in ea["c3_cuts"].items()) +
          ". The rule is the library's (common/eos/fit.cpp): consistent within 1.96 σ, σ ≤ 25 %")
    out = [claim("c3", "paper", "EOS gap decay c3 (fig. 3)", "1",
                 f"{fa['c3']:.2f} ± {fa['c3_se']:.2f} on all runs, {fs['c3']:.2f} ± {fs['c3_se']:.2f} below Z {reanalysis.Z_SINGLE_VALUED:g}",
                 verdict, ev)]
    phis = [t["free"]["phi2"] for f, t in full.items() if f != "c3_at_147"]
    phis_sv = [t["free"]["phi2"] for f, t in sv.items() if f != "c3_at_147"]
    v = reanalysis.end_point_verdict(ea)
    ev = "; ".join(f"{'all runs' if name == 'all' else 'below Z ' + format(reanalysis.Z_SINGLE_VALUED, 'g')}, {FORM_NAMES[f]}: "
                   f"ΔAIC(MLP − ballistic) {t['daic']:+.1f} ({reanalysis.preference(t['daic'])} preferred), φ(2) free "
                   f"{t['free']['phi2']:.3f} [{t['band']['phi_low']:.3f}, {t['band']['phi_high']:.3f}]"
                   for name, sub in ea["subsets"].items() for f, t in sub.items() if f != "c3_at_147")
    out.append(claim("mlp", "paper", "EOS end point (fig. 3)", "MLP: Z = 2, φ = 1/8",
                     f"φ(2) {span(phis)} by curve form; {span(phis_sv)} below Z {reanalysis.Z_SINGLE_VALUED:g}",
                     v if v != "not decided" else "not established: the preferred end point changes with the curve form",
                     ev + ". Criterion: ΔAIC beyond ±2 prefers one end point (the two held fits have as many parameters, "
                          "so ΔAIC = ΔBIC = n ln(SSR_MLP / SSR_ballistic)); an end point is preferred only if it is in every "
                          "form and in both treatments of the Z ≈ 4 runs"))
    return out


FORM_NAMES = {"eos": "EOS branch", "quadratic": "quadratic", "cubic": "cubic"}


def main():
    global DATA, DOCS
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--data-dir", default=DATA, help="where the <set>.jsonl files are (default docs/data/reproduction)")
    ap.add_argument("--out-dir", default=DOCS, help="where the pages, figures and the runs' CSV are written (default "
                                                    "docs/; the CSV goes to <out-dir>/data/reproduction/runs.csv)")
    a = ap.parse_args()
    DATA, DOCS = os.path.abspath(a.data_dir), os.path.abspath(a.out_dir)
    import campaign  # noqa: E402 (the same folder): its plan is read from the same data
    campaign.DATA = DATA
    os.makedirs(DOCS, exist_ok=True)
    reanalysis.self_check()
    sets = {n: [row(r) for r in load(n)] for n in ("convergence", "fig1", "campaign", "standard_beside_reference",
                                                     "reference", "no_adhesion", "stiffness", "box40", "rcp_regime",
                                                     "rcp_frictionless", "soft", "map", "map_gap")}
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
    # The campaign at one fidelity: the rate study's runs (the early standard's reduction) are not its points.
    camp = [x for x in campaign_runs if x["phi_in"] == CAMPAIGN_PHI_IN and x["preset"] in CAMPAIGN_FIDELITIES]
    stiff = [x for x in sets["stiffness"] if x["preset"] in CAMPAIGN_FIDELITIES]
    g = good(camp)
    points_eos = [x for x in g if x["ad"] and x["ad"] > 1 and x["preset"] in CAMPAIGN_FIDELITIES and (x["g_eff"] or 0) < 0.03]
    cdf_runs = sorted([x for x in points_eos if x["cdf"]], key=lambda x: x["ad"])
    cdf_runs = [cdf_runs[i] for i in sorted({0, len(cdf_runs) // 2, len(cdf_runs) - 1})] if len(cdf_runs) >= 3 else cdf_runs
    eos = eos_report(a.build, points_eos, cdf_runs)
    # The reanalysis: the envelope, the two numbers, the end point (reanalysis.py).
    env = [x for x in points_eos if reanalysis.in_envelope(x)]
    gp_tool = os.path.join(a.build, "tests", "bench", "reproduction", "adh_map_gp")
    rean = {"eos": reanalysis.eos_analysis(points_eos) if len(points_eos) >= 8 else None,
            "eos_env": reanalysis.eos_analysis(env, logo=False) if len(env) >= 8 else None,
            "eos_points": points_eos, "eos_points_env": env,
            "multivalued": reanalysis.multivalued(points_eos),
            "fits": {name: dict(reanalysis.map_fits(rows), gp=reanalysis.gp_fits(gp_tool, rows)) for name, rows in
                     map_fit_sets(camp, stiff, sets["soft"] + sets["map"] + sets["map_gap"]).items() if len(rows) >= 12},
            "envelope": reanalysis.envelope_table(camp), "camp": camp,
            "a0r_range": [(min(v), max(v)) if v else (0.0, 0.0) for v in
                          ([x["a0R"] for x in camp if x["a0R"]], [x["a0R"] for x in stiff if x["a0R"]])]}
    figs = {"convergence": convergence_svg(conv_table, os.path.join(DOCS, "reproduction_convergence.svg")),
            "fig2": fig2_svg(camp + sets["rcp_regime"] + sets["no_adhesion"], os.path.join(DOCS, "reproduction_fig2.svg")),
            "fig2_a0r": reanalysis_figures.fig2_by_a0r_svg(camp + sets["rcp_regime"] + stiff,
                                                           os.path.join(DOCS, "reproduction_fig2_a0r.svg")),
            "map": reanalysis_figures.map_svg(camp + sets["rcp_regime"] + sets["soft"] + sets["map"] + sets["map_gap"],
                                              os.path.join(DOCS, "reproduction_map.svg")),
            "sticking": sticking_svg(unique(camp + [x for x in sets["standard_beside_reference"] + sets["stiffness"]
                                                    if x["preset"] in CAMPAIGN_FIDELITIES]),
                                     os.path.join(DOCS, "reproduction_sticking.svg")),
            "fig3": fig3_svg(points_eos, eos, cdf_runs, os.path.join(DOCS, "reproduction_fig3.svg")),
            "eos_ends": bool(rean["eos"]) and reanalysis_figures.eos_ends_svg(points_eos, rean["eos"],
                                                                               os.path.join(DOCS, "reproduction_eos_ends.svg")),
            "fig1": fig1_svg(a.build, raw_fig1, os.path.join(DOCS, "reproduction_fig1.svg"))}
    refs_before = [row(r) for r in load(NO_ADHESION_BEFORE_WEIGHT_REST)]

    def judged(keep):
        k = (lambda rows: [x for x in rows if keep(x)])
        return (verdicts(k(camp), k(sets["convergence"]), k(sets["no_adhesion"]), k(sets["box40"]), k(sets["stiffness"]),
                         bias, extra=k(sets["standard_beside_reference"] + sets["stiffness"]), refs_before=k(refs_before),
                         below=k(sets["rcp_regime"]), below_frictionless=k(sets["rcp_frictionless"])))
    paper_like = phi96_paper_like(camp + sets["soft"] + sets["map"] + sets["map_gap"])
    checks = judged(lambda x: True) + [paper_like] + eos_claims(rean["eos"], points_eos)
    inside = judged(reanalysis.in_envelope) + [paper_like] + eos_claims(rean["eos_env"], env)
    inside_measured = judged(lambda x: reanalysis.in_envelope(x, measured=True))
    write_runs_csv(sets, os.path.join(DOCS, "data", "reproduction", "runs.csv"))
    write_doc(sets, conv_table, conv_dec, bias, eos, figs, checks, inside, inside_measured, rean, a.build)
    write_evidence(checks, inside, inside_measured, conv_table, conv_dec, bias, figs)
    write_reanalysis(rean, checks, inside, inside_measured, figs)


def map_fit_sets(camp, stiff, soft_and_map):
    """The runs each map fit is made on, settled, Ad ≥ 1: the campaign at E 1e10; with the stiffness
    set's softer spheres (5 and 1 µm at E 1e8, 1e9); the campaign with the soft and map sets, which
    vary E at fixed r_p and w under the dashpot bound (the stiffness set's runs ran above it and the
    soft set reruns its E 1e8 cells, so it is left out there); and of those the runs the paper could
    have had: inside the gravity envelope and the JKR regime (Tabor parameter ≥ 1)."""
    every = reanalysis.fit_rows(camp + soft_and_map)
    return {"E 1e10 (campaign)": reanalysis.fit_rows(camp), "with E 1e8, 1e9 (stiffness set)": reanalysis.fit_rows(camp + stiff),
            "E 6e7–3e10 (campaign, soft and map sets)": every,
            "inside the gravity envelope and JKR": [x for x in every if reanalysis.in_envelope(x) and reanalysis.in_jkr(x)]}


RUNS_CSV_FIELDS = ("set", "job", "seed", "r_p_um", "w_mJ_m2", "E_Pa", "Ad", "Ad_effective", "a0_over_R", "U0_over_vc",
                   "gravity", "gravity_effect", "gravity_effect_predicted_if_on", "inside_envelope", "phi_in", "preset",
                   "phi", "Z", "settled_by", "wall_min")


def write_runs_csv(sets, path):
    """Every stored run of the report's sets, one line each (the run-by-run evidence)."""
    import csv  # noqa: E402
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(RUNS_CSV_FIELDS)
        for n, v in sets.items():
            for x in sorted(v, key=lambda x: (x["w"], x["r"], x["E"], x["ad"] or 0, x["seed"])):
                out.writerow([n, x["job"], x["seed"], f"{x['r']:g}", f"{x['w']:g}", f"{x['E']:.3g}", fmt(x["ad"], ".4g"),
                              fmt(x["ad_eff"], ".4g"), fmt(x["a0R"], ".4g"), fmt(x["u_vc"], ".4g"),
                              "on" if x["gravity"] else "off", fmt(x["g_eff"], ".3g"), fmt(x["g_pred"], ".3g"),
                              "yes" if reanalysis.in_envelope(x) else "no", f"{x['phi_in']:g}", x["preset"],
                              fmt(x["phi"], ".4f"), fmt(x["z"], ".3f"), (x["by"] or "") if x["settled"] else "not settled",
                              fmt((x["wall"] or 0) / 60, ".1f")])
    print(f"wrote {path}")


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


def envelope_cell(full, inside):
    """The table's envelope column: the verdict on the runs inside the envelope, marked when it changes."""
    a, b = short_verdict(full["verdict"]), short_verdict(inside["verdict"])
    if b == a:
        return f"same ({inside['ours']})" if inside["ours"] != full["ours"] else "same"
    return f"**{b}** ({inside['ours']})"


def changed(checks, inside):
    """The claims whose verdict changes when only the runs inside the envelope count."""
    by = {c["id"]: c for c in inside}
    return [(c, by[c["id"]]) for c in checks if c["id"] in by and short_verdict(c["verdict"]) != short_verdict(by[c["id"]]["verdict"])]


def verdict_table(w, checks, inside, kind):
    by = {c["id"]: c for c in inside}
    if kind == "paper":
        w("| claim | the paper | ours | verdict | inside the gravity envelope | evidence |\n|---|---|---|---|---|---|\n")
    else:
        w("| check | ours | verdict | inside the gravity envelope | evidence |\n|---|---|---|---|---|\n")
    for c in checks:
        if c["kind"] != kind:
            continue
        cells = [c["target"]] + ([c["paper"]] if kind == "paper" else []) + [
            c["ours"], short_verdict(c["verdict"]), envelope_cell(c, by[c["id"]]) if c["id"] in by else "—",
            f"[evidence](reproduction-evidence.md#{c['id']})"]
        w("| " + " | ".join(x.replace("|", "\\|") for x in cells) + " |\n")
    w("\n")


def best_two_number(fit):
    """The two-number model of a map fit with the smallest leave-one-group-out error."""
    two = [(n, d, m) for n, d, m in fit["models"] if n not in reanalysis.ONE_NUMBER and m["logo_rms"] is not None]
    return min(two, key=lambda t: t[2]["logo_rms"]) if two else None


def num(v):
    """A number for prose: three significant digits, no exponent below 1e4."""
    return f"{v:.0f}" if v >= 100 else f"{v:.3g}"


def moved_text(checks, inside):
    """What moves inside the envelope without changing a verdict: each claim whose value changes, all → inside."""
    by = {c["id"]: c for c in inside}
    return "; ".join(f"{c['target']}: {c['ours']} → {by[c['id']]['ours']}" for c in checks
                     if c["id"] in by and by[c["id"]]["ours"] != c["ours"] and c["kind"] == "paper")


def envelope_reach(env):
    by_r = {}
    for r, _, lim, _ in env:
        by_r.setdefault(r, []).append(lim)
    return "; ".join(f"{r:g} µm up to Ad {num(min(v))}" + (f"–{num(max(v))}" if max(v) > min(v) else "")
                     for r, v in sorted(by_r.items()))


def fits_table(w, fits):
    """The main page's table of the map fits: per data set and field, the seed scatter and the residual RMS of
    each one-number fit and of the best two-number fit (by its leave-one-group-out error), that error beside."""
    if not fits:
        w("\nToo few runs at Ad ≥ 1 for a fit (at least 12).\n\n")
        return
    w("| runs (Ad ≥ 1) | | seed scatter | ln Ad alone | ln U0/v_c alone | best two-number form | "
      + " | ".join(f"smooth fit in {name}" for name, _ in reanalysis.GP_COORDINATES) + " |\n|---|---|---|---|---|---|"
      + "---|" * len(reanalysis.GP_COORDINATES) + "\n")
    for name, fit in fits.items():
        for field, label in (("phi", "φ"), ("z", "Z")):
            f = fit[field]
            by = {n: m for n, _, m in f["models"]}
            best = best_two_number(f)
            cells = [f"{name}, {fit['n']} runs" if field == "phi" else "", label, fmt(f["seed_sd"][0], ".4f")]
            cells += [f"{by[n]['rms']:.4f} ({by[n]['logo_rms']:.4f})" for n in reanalysis.ONE_NUMBER]
            cells.append(f"{best[2]['rms']:.4f} ({best[2]['logo_rms']:.4f})" if best else "—")
            cells += [gp_cell(g) for _, g in fit["gp"][field]]
            w("| " + " | ".join(cells) + " |\n")
    w("\nEach cell: the residual RMS, and in parentheses the RMS when each (r_p, w, E) group is predicted by the fit to "
      f"the others. The best two-number form is the one of the {sum(1 for n, _, _ in reanalysis.MODELS if n not in reanalysis.ONE_NUMBER and 'alone' not in n)} tried "
      "with the smallest of the latter (the reanalysis page names it and lists every form tried). *Smooth fit*: the "
      "project's Gaussian process (the one behind `POST /v1/predict`), each run's noise floored at the seed scatter; "
      "its cell gives the leave-one-out RMS, in parentheses the group-out RMS, then τ, the scatter the two numbers "
      "leave beyond the seeds', with ✓ where τ = 0 is not rejected (likelihood ratio under "
      f"{reanalysis.LR_BOUNDARY_95:.2f}, the 95 % point of a variance tested against zero): there the two numbers set the "
      "runs within their seed scatter. Ad_eff is Ad at the measured mean impact speed (gravity's speed-up inside "
      "the envelope reaches 3 %).\n\n")


def gp_cell(g):
    """A smooth fit's table cell: leave-one-out RMS (group-out RMS); τ, ✓ where it is not significant."""
    if not g:
        return "—"
    return (f"{g['loo_rms']:.4f} ({g['logo']['rms']:.4f}); τ {g['extra_noise_sd']:.3f}"
            + (" ✓" if g["within_seed_scatter"] else f", LR {g['likelihood_ratio_tau']:.1f}"))


def wide_fits_text(fits):
    """What the fits over every modulus (the soft and map sets, which fill a0/R between the campaign's and the
    stiffness set's) and over the runs inside the envelope and JKR say, in the same terms."""
    out = []
    for name in ("E 6e7–3e10 (campaign, soft and map sets)", "inside the gravity envelope and JKR"):
        fit = fits.get(name)
        if not fit:
            continue
        best, sd = best_two_number(fit["phi"]), fit["phi"]["seed_sd"][0]
        best_z, sd_z = best_two_number(fit["z"]), fit["z"]["seed_sd"][0]
        alone = {n: m for n, _, m in fit["phi"]["models"]}["ln Ad alone"]
        if not (best and sd and sd_z):
            continue
        out.append(f"Over {name} ({fit['n']} runs, {fit['groups']} groups): ln Ad alone leaves φ {alone['rms'] / sd:.1f} "
                   f"times the seed scatter; two numbers ({best[1]}) {best[2]['rms'] / sd:.1f} times in-sample and "
                   f"{best[2]['logo_rms'] / sd:.1f} times with each group predicted from the others; Z {best_z[2]['rms'] / sd_z:.1f} "
                   f"({best_z[2]['logo_rms'] / sd_z:.1f}) times.")
    return (" " + " ".join(out)) if out else ""


def smooth_fit_text(fits, name="inside the gravity envelope and JKR"):
    """What the Gaussian-process fit over `name`'s runs says: per field and coordinates, the leave-one-out RMS
    over the seed scatter and whether τ = 0 holds (issue 32 §3's test of the map's density)."""
    fit = fits.get(name)
    if not fit or not fit.get("gp"):
        return ""

    def one(g):
        return (f"{g['loo_rms'] / g['seed_sd']:.2f}× (group out {g['logo']['rms'] / g['seed_sd']:.2f}×), τ "
                f"{g['extra_noise_sd']:.3f}" + (" not significant" if g["within_seed_scatter"]
                                                 else f" significant (likelihood ratio {g['likelihood_ratio_tau']:.1f})"))
    parts = [f"{label}: " + "; ".join(f"in {coords} {one(g)}" for coords, g in fit["gp"][field] if g)
             for field, label in (("phi", "φ"), ("z", "Z"))]
    within = {(f, c): g["within_seed_scatter"] for f in ("phi", "z") for c, g in fit["gp"][f] if g}
    if all(within.values()):
        verdict = "both are set by the two numbers within their seed scatter, with either Ad"
    elif not within.get(("phi", "ln Ad, ln a0/R")):
        verdict = "φ is not set by the two numbers within its seed scatter"
    elif within.get(("z", "ln Ad_eff, ln a0/R")):
        verdict = ("φ is set by the two numbers within its seed scatter with either Ad; Z only with the effective Ad "
                   "(the impact speed measured, gravity's speed-up of up to 3 % in it): the nominal Ad leaves a "
                   "significant part of Z that the effective one brings under significance")
    else:
        verdict = "φ is set by the two numbers within its seed scatter; Z keeps a part beyond its seeds' that neither Ad removes"
    latent = [g["loo_latent_rms"] / g["seed_sd"] for f in ("phi", "z") for _, g in fit["gp"][f] if g]
    return (f"Over the {fit['n']} runs {name}, the smooth fit's error on a run left out, over the seed scatter: "
            + "; ".join(parts) + f". So {verdict}. Of a left-out run's error the surface's own uncertainty is "
            f"{min(latent):.2f}–{max(latent):.2f}× the seed scatter: more runs would shrink that, not τ.")


def reanalysis_summary(rean, checks, inside, inside_measured):
    """The main page's bullets of what the reanalysis found, its numbers from reanalysis.py."""
    out = []
    moved = changed(checks, inside)
    moved_m = [(c, i) for c, i in changed(checks, inside_measured) if c["id"] not in {x["id"] for x, _ in moved}]
    out.append("**The paper's envelope.** Gravity below 3 % of the impact speed over H = 10 r_p holds, over w = 5–30 mJ/m², "
               f"for {envelope_reach(rean['envelope'])}; the campaign ran gravity off beyond it. Inside it "
               + (("the verdict changes for " + "; ".join(f"{c['target']} ({short_verdict(c['verdict'])} → "
                                                          f"{short_verdict(i['verdict'])})" for c, i in moved)) if moved
                  else "no verdict changes")
               + (" (with the measured effect too: " + "; ".join(f"{c['target']} becomes {short_verdict(i['verdict'])}"
                                                               for c, i in moved_m) + ")" if moved_m else "")
               + "; the table's envelope column gives each claim's number there.")
    ea = rean["eos"]
    if ea:
        mv = rean["multivalued"]
        out.append(f"**The EOS end point.** {short_verdict(next(c['verdict'] for c in checks if c['id'] == 'mlp')).capitalize()}: ΔAIC(MLP − "
                   "ballistic) is " + "; ".join(f"{t['daic']:+.1f} ({FORM_NAMES[f]}, {'all runs' if n == 'all' else 'Z < ' + format(reanalysis.Z_SINGLE_VALUED, 'g')})"
                                               for n, sub in ea["subsets"].items() for f, t in sub.items() if f != "c3_at_147")
                   + " (negative prefers MLP (2, 1/8), positive ballistic deposition (2, 0.15); beyond ±2 counts). "
                   + (f"The {mv['n']} runs at Z {mv['z_min']:.2f}–{mv['z_max']:.2f} span φ {mv['phi_min']:.2f}–{mv['phi_max']:.2f}, "
                      f"falling with a0/R (Pearson r {mv['r']:+.2f} with ln a0/R): φ(Z) is not single-valued there, and a "
                      "least-squares fit in φ counts that spread as noise. Without them (Z < "
                      f"{reanalysis.Z_SINGLE_VALUED:g}) c3 is {ea['subsets']['single-valued']['c3_at_147']['c3']:.2f}, the paper's 1, "
                      "and the free end point lies between MLP and ballistic." if mv else ""))
    return out


def reproduce_text(build, sets):
    """The section "Reproduce fig. 2 yourself": commands, the dry run's core-hours for the whole campaign and
    for one curve, and what the stored runs of the same selections took."""
    import campaign  # noqa: E402 (the same folder)
    adhpackd = os.path.join(build, "server", "adhpackd")
    specs = campaign.run_sets()["campaign"] + campaign.run_sets()["rcp_regime"]
    curve = [s for s in specs if s["particles"]["radius_um"] == 5.0 and s["material"]["work_of_adhesion_mJ_m2"] == 15.0]

    def estimate(sel):
        if not os.path.exists(adhpackd):
            return None
        total = 0.0
        for spec in sel:
            proc = subprocess.run([adhpackd, "run", "--estimate", "-"], input=json.dumps(spec), capture_output=True, text=True)
            if proc.returncode != 0:
                return None
            total += json.loads(proc.stdout)["estimate"]["wall_time_s"]
        return total / 3600

    def measured(sel):
        keys = {campaign.key_of(s) for s in sel}
        done = [x for x in sets.get("campaign", []) + sets.get("rcp_regime", []) if x["key"] in keys]
        return sum((x["wall"] or 0) for x in done) / 3600, len(done)

    e_all, e_curve = estimate(specs), estimate(curve)
    (m_all, n_all), (m_curve, n_curve) = measured(specs), measured(curve)
    est = (lambda e: f"{e:.1f} core-hours by the dry run" if e is not None else "the dry run's estimate needs the built daemon")
    lines = [
        "The runs go to a folder of your own, never into docs/: `tests/bench/reproduction/reproduce.py` is "
        "`campaign.py` with its data folder moved there (`OUT/data`, one `<set>.jsonl` per set, empty at first) and "
        "the daemon's queue beside it (`OUT/daemon`); `report.py --data-dir --out-dir` writes this page, its figures "
        "and the runs' CSV from that folder. A rerun skips what is in `OUT/data`, so an interrupted reproduction "
        "resumes; to start from an empty one, give a new folder (or delete `OUT`). After a rebuild of the engine, give "
        "a new `OUT` too, or at least a new `--data-dir` for the daemon: its queue keeps the old jobs.\n",
        "    cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release && cmake --build build -j2",
        "    OUT=$HOME/adhpack-fig2",
        "    python3 tests/bench/reproduction/reproduce.py $OUT --sets campaign --estimate      # the cost, nothing run",
        "    python3 tests/bench/reproduction/reproduce.py $OUT --sets campaign,rcp_regime --workers 2",
        "    python3 tests/bench/reproduction/reproduce.py $OUT --sets campaign_continued --workers 2   # runs that met their cap unsettled, run on",
        "    python3 tests/bench/reproduction/report.py --data-dir $OUT/data --out-dir $OUT/report\n",
        f"The whole fig. 2 is {len(specs)} runs, the campaign's 168 (4 radii × 3 w × 9 Ad, two seeds at Ad ≥ 1, one below) "
        f"and `rcp_regime`'s 2 (5 µm at Ad 0.003 and 0.001): {est(e_all)}"
        + (f"; the stored ones took {m_all:.1f} core-hours of measured wall time ({n_all} runs; the 1 µm runs among them ran "
           "at s = 1, a revision slower than the dry run assumes, and took several times its estimate)" if n_all else "") + ". "
        "`--estimate` prints the dry run's figure for whatever the other options select.\n",
        "**One curve in under an hour**: r_p = 5 µm, w = 15 mJ/m², all nine Ad (14 runs), on two cores:\n",
        "    python3 tests/bench/reproduction/reproduce.py $OUT --sets campaign --radii 5 --w 15 --workers 2",
        "    python3 tests/bench/reproduction/report.py --data-dir $OUT/data --out-dir $OUT/report\n",
        f"It is {est(e_curve)}" + (f" and took {m_curve:.1f} core-hours stored ({n_curve} runs, at the current revision), "
                                    f"so about {m_curve / 2 * 60:.0f} minutes with two workers" if n_curve else "")
        + "; `--min-ad 1` keeps its adhesive half (10 runs). The report of a partial data set says \"not established\" "
        "for every claim it has no runs for; its figures draw what there is.\n"]
    return "\n".join(lines) + "\n"


def write_doc(sets, conv_table, conv_dec, bias, eos, figs, checks, inside, inside_measured, rean, build):
    total = sum(len(v) for v in sets.values())
    path = os.path.join(DOCS, "reproduction.md")
    with open(path, "w") as f:
        w = f.write
        w("# Reproducing Liu, Li, Baule & Makse (2015) at the paper's scale\n\n")
        w("Liu, Li, Baule & Makse, *Adhesive loose packings of small dry particles*, Soft Matter 2015 "
          "(arXiv 1410.2165): 1000 spheres in a periodic box of side L = 20 r_p, entering at U0 through the "
          "top of a control volume above the bed, gravity a correction below 3 % of the impact speed; "
          "radii 1–50 µm, w = 5–30 mJ/m², Ad = w / (2 ρ U0² r_p) from 0.01 to ~100.\n\n")
        w(f"Written by `python3 tests/bench/reproduction/report.py` from the {total} runs in "
          "`docs/data/reproduction/*.jsonl` (each with its full spec and result; `tests/bench/reproduction/campaign.py` "
          "appends to them as runs finish). The run-by-run evidence is in [the evidence page](reproduction-evidence.md) "
          "and [runs.csv](data/reproduction/runs.csv); the reanalysis (the gravity envelope, φ and Z against two numbers, "
          "the EOS end point) in [its own page](reproduction-reanalysis.md). "
          f"Written {time.strftime('%Y-%m-%d %H:%M')}.\n\n")
        w("## Verdicts\n\n")
        w(summary_text([(c["target"], short_verdict(c["verdict"]), "") for c in checks]).replace(
            "\n\nEach line's evidence is in the verdict table below.\n", "\n\n"))
        w("The paper's claims. *Ours* is the mean ± its standard error over runs, or the range over runs or (r_p, w) "
          "groups as the cell says. *Inside the gravity envelope*: the same claim judged only on the runs the paper "
          "could have had (gravity's effect on the impact speed below 3 % over the inlet height, as the paper keeps it); "
          "a verdict in bold changes there.\n\n")
        verdict_table(w, checks, inside, "paper")
        w("Checks of our own (no number of the paper's; they say how far the campaign can be read):\n\n")
        verdict_table(w, checks, inside, "check")
        w("A verdict is *met* when our value is inside the paper's bound; *met within the runs' fidelity bounds* when a "
          "run is outside by less than its preset's stated error; *not met* otherwise; *not established* without "
          "enough settled runs. A run counts only when settled (by the energy or the structure rule); nothing is tuned "
          "to the paper's numbers. " + PRESET_REVISIONS + "\n\n")
        w("## What the reanalysis found\n\n")
        lines = reanalysis_summary(rean, checks, inside, inside_measured)
        w(f"- {lines[0]}\n- **φ and Z against two numbers.** At equal Ad the runs of different r_p and w do not collapse; "
          "dimensional analysis leaves φ a function of Ad and a0/R (the JKR contact radius at zero load over R = r_p / 2; "
          "U0/v_c = 1.31 / (√Ad · a0/R)). Least-squares and smooth fits:\n\n")
        fits_table(w, rean["fits"])
        if smooth_fit_text(rean["fits"]):
            w(f"- **The map's density.** {smooth_fit_text(rean['fits'])}\n")
        for line in lines[1:]:
            w(f"- {line}\n")
        w("\nThe numbers, the models tried and the criterion: [docs/reproduction-reanalysis.md](reproduction-reanalysis.md).\n\n")
        w("## Figures\n\n")
        if figs["fig2"]:
            w("Fig. 2 as the paper draws it: φ against Ad (markers per r_p, colours per w; open: not settled), Z(Ad) inset.\n\n"
              "![fig. 2](reproduction_fig2.svg)\n\n")
        if figs["fig2_a0r"]:
            w("Fig. 2 again, each run coloured by a0/R, the JKR contact radius at zero load over the pair radius "
              "(markers per r_p; filled: inside the gravity envelope); Z beside it. At equal Ad the colours sort the "
              "runs: φ is set by Ad and a0/R together. The stiffness set's softer spheres (E 1e8, 1e9 Pa) are drawn too.\n\n"
              "![fig. 2 coloured by a0/R](reproduction_fig2_a0r.svg)\n\n")
        if figs["map"]:
            w("The (Ad, a0/R) map: where the stored runs are, each cell coloured by its φ; dashed, the lines of equal "
              "U0/v_c; filled, the runs inside the gravity envelope and the JKR regime (Tabor parameter ≥ 1); red, the lowest "
              "a0/R a run can have inside both (any E, r_p ≤ 50 µm, w ≤ 30 mJ/m²): the paper's spheres lie above it.\n\n"
              "![the (Ad, a0/R) map](reproduction_map.svg)\n\n")
        if figs["sticking"]:
            w("Not in the paper: φ against U0/v_c, the impact speed over the two-sphere sticking threshold of each "
              "run's own contact (campaign runs, the `standard` runs beside `reference` and the stiffness set).\n\n"
              "![φ against U0/v_c](reproduction_sticking.svg)\n\n")
        if figs["fig3"]:
            w("Fig. 3: (Z, φ) of the settled adhesive runs (Ad > 1, `standard`, gravity effect < 3 %) on the "
              "adhesive branch of the equation of state (docs/eos.md) with the fitted c3 and its 95 % band, "
              "and P(c) of three runs against the theory. The library's own check (`adh_eos_report`):\n\n")
            for v in eos["mlp"]["verdicts"]:
                w(f"- {v}\n")
            w("\n![fig. 3](reproduction_fig3.svg)\n\n")
        if figs["eos_ends"]:
            w("The same runs coloured by a0/R, with three curve forms each held at either end point: the end point is "
              "where the forms disagree (the reanalysis page).\n\n![the EOS end points](reproduction_eos_ends.svg)\n\n")
        if figs["fig1"]:
            w("Fig. 1: packings coloured by contact number (U0 = 0.5, 2, 6 m/s at 1 µm; 1, 5, 10 µm at 1 m/s; "
              "w = 30 mJ/m²), drawn from their H5MD snapshots.\n\n![fig. 1](reproduction_fig1.svg)\n\n")
        w("## Reproduce fig. 2 yourself\n\n" + reproduce_text(build, sets))
        w("## Protocol and material\n\n")
        w("- Scene: N = 1000, L = 20 r_p, `insertion: inlet` with H = 10 r_p and the arrival rate φ_in = 0.01 (the "
          "solid fraction of the incoming stream; converged by halving, the evidence page); the floor at z = 0, x and y "
          "periodic, a reflecting lid one diameter above the inlet.\n")
        w("- Material (the paper's constants are in its supplementary information, which we do not have): "
          "ρ = 2500 kg/m³, E = 1e10 Pa, ν = 0.33, restitution 0.5, μ = 0.3, Θ_crit = 0.01 rad, "
          "rolling damping η_R = η_N R; w as each run says.\n")
        w("- Gravity is on where its predicted effect on the impact speed is below 3 % (sqrt(1 + 2 g H / U0²) − 1 < 0.03) "
          "and off elsewhere (the paper's limit Fr → ∞); every run reports the measured effect "
          "(`gravity_effect`) and Ad_effective beside the nominal Ad.\n")
        w("- Fidelity: the campaign at the `standard` preset, full stiffness with the adaptive time step: every 1 µm run "
          "at s = 1, the other radii at s = 2 (a preset revision apart, above). At 1 µm, Ad 3 and 50, two seeds, both lie "
          "within 0.005 in φ and 0.04 in Z of `reference` on the same seeds (docs/fidelity.md), so they are drawn as one "
          "curve; `reference` runs beside them at r_p 1 and 5 µm, Ad 3 and 50, measure the bias"
          + (f" (reference − standard: Δφ {fmt(bias['phi'], '+.3f')}, ΔZ {fmt(bias['z'], '+.3f')} over {bias['n']} pairs)"
             if bias["n"] else "") + ". The rate study and fig. 1 ran at the early standard (reduced stiffness, fixed step).\n")
        w("- A run counts only when settled (by the energy rule or the structure rule, `settled_by`); an "
          "unsettled run is drawn open and never enters a verdict.\n\n")
        planned, left = campaign_plan()
        w("## The runs\n\n| set | planned | runs in | settled |\n|---|---|---|---|\n")
        for n, v in sets.items():
            w(f"| {n} | {planned.get(n, '')} | {len(v)} | {len(good(v))} |\n")
        w("\n" + left_text(left, build) + "\n" + continued_text(sets))
        w("\nEvery run, one line each (its set, r_p, w, E, Ad, a0/R, U0/v_c, gravity, the envelope, φ, Z, how it "
          "settled): [data/reproduction/runs.csv](data/reproduction/runs.csv).\n\n")
        w("## What this replaces\n\n")
        w("An earlier reproduction ran 100 spheres in a 5 r_p box (2.5 diameters), released as one dense "
          "column at the `draft` preset with gravity over a ~200 r_p fall. It is withdrawn: frictionless beds "
          "came out at φ 0.653–0.662, above random close packing, which points at ordering in the tiny box; "
          "10 µm spheres at a nominal Ad = 50 landed at about twice U0 (Ad_effective ≈ 11) while the result "
          "said 50; and φ at Ad = 100 depended on the column's φ0 (0.271 / 0.230 / 0.211 at φ0 = 0.05 / 0.02 "
          "/ 0.01), so it was not converged in the arrival flux. Everything above is the paper's scene.\n")
    print(f"wrote {path}")


def write_evidence(checks, inside, inside_measured, conv_table, conv_dec, bias, figs):
    """docs/reproduction-evidence.md: each claim's full verdict and evidence, on all runs and inside the
    envelope, then the arrival-rate study and the fidelity bias."""
    path = os.path.join(DOCS, "reproduction-evidence.md")
    by, by_m = {c["id"]: c for c in inside}, {c["id"]: c for c in inside_measured}
    with open(path, "w") as f:
        w = f.write
        w("# The evidence behind docs/reproduction.md\n\n")
        w("Written by `python3 tests/bench/reproduction/report.py` with [docs/reproduction.md](reproduction.md), one "
          "section per line of its verdict tables: the verdict in full, the runs it rests on, and the same claim on the "
          "runs inside the paper's gravity envelope (the effect of gravity on the impact speed below 3 % over the inlet "
          "height, predicted; and, where it differs, with the measured effect of the runs that had gravity on also below "
          "3 %). Every run: [data/reproduction/runs.csv](data/reproduction/runs.csv).\n\n")
        for c in checks:
            w(f'<a id="{c["id"]}"></a>\n\n## {c["target"]}\n\n')
            if c["kind"] == "paper":
                w(f"The paper: {c['paper']}. Ours: {c['ours']}.\n\n")
            else:
                w(f"A check of our own. Ours: {c['ours']}.\n\n")
            w(f"**Verdict**: {c['verdict']}.\n\n**Evidence**: {c['evidence']}.\n\n")
            if c["id"] in by:
                i = by[c["id"]]
                w(f"**Inside the gravity envelope**: {i['verdict']} ({i['ours']}). " +
                  ("Every run this claim rests on is inside.\n\n" if i["evidence"] == c["evidence"] else f"{i['evidence']}.\n\n"))
            if c["id"] in by_m and short_verdict(by_m[c["id"]]["verdict"]) != short_verdict(by.get(c["id"], c)["verdict"]):
                m = by_m[c["id"]]
                w(f"**With the measured effect too**: {m['verdict']} ({m['ours']}). {m['evidence']}.\n\n")
        w('<a id="rate"></a>\n\n## The arrival rate: the convergence study\n\n')
        w("φ_in = rate · V0 / (U0 L²), the solid fraction of the incoming stream. At Ad = 10 and 96 (r_p = 1 µm, "
          "w = 30 mJ/m², the early standard) the rate is halved from φ_in = 0.02 until φ moves by less than 0.01 and Z "
          "by less than 0.05 (at least 3 seeds a rate; at Ad 10, where three left the halving from 0.01 to 0.005 open, "
          "six at those two rates).\n\n| Ad | φ_in | settled / runs | φ | Z |\n|---|---|---|---|---|\n")
        for ad, q, ((pm_, pse), (zm, zse), n, nall) in conv_table:
            w(f"| {ad:g} | {q:g} | {n} / {nall} | {pm(pm_, pse)} | {pm(zm, zse)} |\n")
        for ad, c in conv_dec.items():
            w(f"\nAd = {ad:g}: " + convergence_text(ad, c, conv_table))
        w("\n\n" + default_rate_text(conv_dec) + "\n\n")
        if figs["convergence"]:
            w("![φ and Z against the arrival rate](reproduction_convergence.svg)\n\n")
        w('<a id="bias"></a>\n\n## Fidelity bias at this scale\n\n')
        if bias["n"]:
            w(f"reference − standard, {bias['n']} pairs, {bias['where']} (`standard` as the campaign has it at each radius, "
              f"s = 1 at 1 µm): Δφ = {fmt(bias['phi'], '+.3f')}, ΔZ = {fmt(bias['z'], '+.3f')}. Each preset against "
              "`reference`, point by point: docs/fidelity.md.\n")
        else:
            w("Not measured yet.\n")
    print(f"wrote {path}")



def mv_share(rean, ea):
    """The share of fig. 3's residual (c3 fitted with b(2) = 1.47 held) that the runs at Z ≥ 3.8 carry."""
    fit = ea["subsets"]["all"]["c3_at_147"]
    res = [(x["z"], (eos_branch.phi(x["z"], fit["b"], fit["c3"]) - x["phi"]) ** 2) for x in rean["eos_points"]]
    total = sum(r for _, r in res)
    return sum(r for z, r in res if z >= reanalysis.Z_SINGLE_VALUED) / total if total else 0.0


def write_reanalysis(rean, checks, inside, inside_measured, figs):
    """docs/reproduction-reanalysis.md: the envelope, the map fits and the end-point test in full."""
    path = os.path.join(DOCS, "reproduction-reanalysis.md")
    with open(path, "w") as f:
        w = f.write
        w("# The reanalysis: the paper's envelope, two numbers, the EOS end point\n\n")
        w("Written by `python3 tests/bench/reproduction/report.py` (the numbers by `tests/bench/reproduction/reanalysis.py`) "
          "from the stored runs, with no new run; [docs/reproduction.md](reproduction.md) has the verdicts. Every run "
          "with its a0/R, U0/v_c and envelope flag: [data/reproduction/runs.csv](data/reproduction/runs.csv). The soft "
          "and map sets (docs/soft-campaign.md: E 6e7–3e10 Pa at fixed r_p and w) enter the last two fits.\n\n")
        # 1. the envelope
        w("## 1. The paper's gravity envelope\n\n")
        w("The paper keeps gravity a correction below 3 % of the impact speed. Over the inlet height H = 10 r_p that is "
          "sqrt(1 + 2 g H / U0²) − 1 < 0.03, the engine's own prediction (`gravity_effect_predicted` of a run with gravity "
          "on); with U0² = w / (2 ρ Ad r_p) it bounds Ad by 0.0609 w / (4 ρ g H r_p). A run is *inside* when its predicted "
          "effect is below 3 %: the runs the campaign made with gravity off because the effect was 3 % or more are outside, "
          "whatever their φ. E does not enter: the envelope is the same for the softer spheres.\n\n")
        w("| r_p (µm) | w (mJ/m²) | highest Ad inside | the campaign's Ad inside |\n|---|---|---|---|\n")
        for r, w_, lim, ads in rean["envelope"]:
            w(f"| {r:g} | {w_:g} | {lim:.3g} | {', '.join(f'{a:g}' for a in ads) or 'none'} |\n")
        w("\nSo 1 µm is inside at every Ad of the campaign, 50 µm at none from Ad 1 up, and φ at Ad 96 rests on 1 µm alone. ")
        camp = rean["camp"]
        ms = [x for x in camp if x["gravity"] and x["g_eff"] is not None and x["g_eff"] >= 0.03 and reanalysis.in_envelope(x)]
        ratio = [x["g_eff"] / x["g_pred"] for x in camp if x["gravity"] and x["g_eff"] and x["g_pred"] and x["g_pred"] > 1e-3]
        w(f"The measured effect of a run with gravity on is {min(ratio):.2f}–{max(ratio):.2f} times the prediction (where "
          "the prediction is above 0.1 %), so a few runs inside by the prediction are outside by measurement"
          + (": " + ", ".join(f"{x['r']:g} µm, w {x['w']:g}, Ad {x['ad']:g} seed {x['seed']} ({100 * x['g_eff']:.1f} %)" for x in ms)
             if ms else "") + "; the evidence page gives each verdict that way too where it differs.\n\n")
        w("Each verdict on all runs and on the runs inside:\n\n| claim | all runs | inside (predicted effect) | inside (measured too) |\n"
          "|---|---|---|---|\n")
        by, by_m = {c["id"]: c for c in inside}, {c["id"]: c for c in inside_measured}
        for c in checks:
            i, m = by.get(c["id"]), by_m.get(c["id"])
            w(f"| {c['target']} | {short_verdict(c['verdict'])} | {short_verdict(i['verdict']) if i else '—'} | "
              f"{short_verdict(m['verdict']) if m else '—'} |\n")
        moved, moved_m = changed(checks, inside), changed(checks, inside_measured)
        w("\n" + ("Changed inside the envelope: " + "; ".join(f"{c['target']}: {short_verdict(c['verdict'])} on all runs, "
                                                              f"{short_verdict(i['verdict'])} inside ({i['ours']})" for c, i in moved)
                  if moved else "No verdict changes inside the envelope (by the predicted effect).")
          + (" With the measured effect too: " + "; ".join(f"{c['target']} becomes {i['verdict']}" for c, i in moved_m) + "."
             if moved_m else "") + " The numbers that move: " + (moved_text(checks, inside) or "none") + ".\n\n")
        # 2. the map fits
        w("## 2. φ and Z against (ln Ad, ln a0/R)\n\n")
        w("With ρ and the dimensionless material constants fixed, a run's φ and Z are functions of two numbers: Ad and "
          "E r_p / w, or equally Ad and a0/R, the JKR contact radius at zero load over the pair radius R = r_p / 2 "
          "(a0³ = 9π w R² / (2 E*), the engine's `model.zero_load_radius_m`). With the project's sticking speed v_c "
          "(report.py, `sticking_ratio`), U0/v_c = 1.31 / (√Ad · a0/R) for every run here, so ln U0/v_c = ln 1.31 − ½ ln Ad "
          "− ln a0/R: a fit in (ln Ad, ln U0/v_c) is one in (ln Ad, ln a0/R). Least squares, every form tried listed, "
          "on the settled runs at Ad ≥ 1 (`standard`, φ_in 0.01). *LOGO*: the RMS of each run's error when its whole "
          "(r_p, w, E) group is left out of the fit, the test of a collapse (a group's curve predicted from the "
          "others'). *Seed scatter*: the pooled standard deviation of the runs of one spec over its seeds, the "
          "floor no fit can go under.\n\n")
        for name, fit in rean["fits"].items():
            w(f"### {name}: {fit['n']} runs, {fit['groups']} (r_p, w, E) groups\n\n")
            for field, label in (("phi", "φ"), ("z", "Z")):
                sd, dof = fit[field]["seed_sd"]
                w(f"{label}: seed scatter {fmt(sd, '.4f')} ({dof} degrees of freedom).\n\n"
                  "| numbers | form | parameters | RMS | LOGO RMS | worst group left out (its RMS) |\n|---|---|---|---|---|---|\n")
                for n, desc, m in fit[field]["models"]:
                    g_, rms_g = m["logo_worst"]
                    worst = f"{g_[0]:g} µm, w {g_[1]:g}, E {g_[2]:.0e} ({rms_g:.4f})" if g_ else "—"
                    w(f"| {n} | {desc} | {m['p']} | {m['rms']:.4f} | {fmt(m['logo_rms'], '.4f')} | {worst} |\n")
                w("\n")
        fits = rean["fits"]
        if fits:
            first = next(iter(fits.values()))
            by_phi = {n: m for n, _, m in first["phi"]["models"]}
            best = best_two_number(first["phi"])
            sd = first["phi"]["seed_sd"][0]
            by_z = {n: m for n, _, m in first["z"]["models"]}
            best_z, sd_z = best_two_number(first["z"]), first["z"]["seed_sd"][0]
            (lo10, hi10), (los, his) = rean["a0r_range"]
            w(f"Read ({next(iter(fits))}): ln Ad alone leaves φ "
              f"{by_phi['ln Ad alone']['rms'] / sd:.1f} times the seed scatter, ln U0/v_c alone "
              f"{by_phi['ln U0/v_c alone']['rms'] / sd:.1f} times, and two numbers (" + best[1] +
              f") {best[2]['rms'] / sd:.1f} times in-sample, {best[2]['logo_rms'] / sd:.1f} times with each group predicted "
              f"from the others. For Z the same three are {by_z['ln Ad alone']['rms'] / sd_z:.1f}, "
              f"{by_z['ln U0/v_c alone']['rms'] / sd_z:.1f} and {best_z[2]['rms'] / sd_z:.1f} "
              f"({best_z[2]['logo_rms'] / sd_z:.1f}) times its seed scatter: two numbers bring φ to the seed scatter, Z "
              "close to it, one number does not. With the stiffness set's softer spheres the fits are worse and their "
              f"groups the worst left out: they sit at a0/R {los:.3f}–{his:.3f}, past the campaign's {lo10:.3f}–{hi10:.3f}, so "
              "leaving one out is an extrapolation, and the E 1e8 runs ran above the dashpot's time-step bound "
              "(docs/soft-campaign.md), so they are not clean evidence either way.")
            w(wide_fits_text(fits) + "\n\n")
            w("### The smooth fit\n\n" + smooth_fit_text(fits) + "\n\n"
              "| runs | | coordinates | length scales | RMS | leave-one-out | group out (worst group) | τ | likelihood ratio |\n"
              "|---|---|---|---|---|---|---|---|---|\n")
            for name, fit in fits.items():
                for field, label in (("phi", "φ"), ("z", "Z")):
                    for coords, g in fit["gp"][field]:
                        if g:
                            scales = ", ".join("flat" if v > 20 else f"{v:.2f}" for v in g["length_scale"])
                            w(f"| {name} | {label} | {coords} | {scales} | {g['rms']:.4f} | {g['loo_rms']:.4f} | "
                              f"{g['logo']['rms']:.4f} ({g['logo']['worst_group']}: {g['logo']['worst_rms']:.4f}) | "
                              f"{g['extra_noise_sd']:.4f} | {g['likelihood_ratio_tau']:.1f} |\n")
            w("\nThe Gaussian process is `common/predict/gp.hpp` (squared-exponential kernel with a length scale per "
              "coordinate, in natural-log units; *flat*: over 20, the coordinate does not matter), its hyperparameters by "
              "marginal likelihood polished by a pattern search, with τ free and with τ = 0 (`adh_map_gp`, "
              "tests/bench/reproduction/map_gp.cpp). Group out: each (r_p, w, E) group predicted by the process "
              "conditioned on the others at the same hyperparameters.\n\n")
        # 3. the end point
        ea = rean["eos"]
        if ea:
            b = ea["b_ends"]
            w("## 3. The EOS end point and its shape uncertainty\n\n")
            w(f"The runs of fig. 3: {len(rean['eos_points'])} settled runs at Ad > 1 (`standard`, gravity effect < 3 % or off, "
              "2 ≤ Z ≤ 6). Three curve forms, each fitted by least squares in φ at the measured Z: the project's adhesive "
              "branch (docs/eos.md: the gap law b(Z) with b(2) and c3; solved by `eos_branch.py`, the library's equations "
              "in Python, which gives its φ(2; 1.47) = 0.124906 and its c3 fit to four digits), and φ = φ(2) + Σ a_k (Z − 2)^k, "
              "quadratic and cubic. Each is fitted with its end point held at MLP, (2, 1/8) "
              f"(b(2) = {b['mlp']:.4f} in the branch), at hit-and-stick ballistic deposition, (2, 0.15) "
              f"(b(2) = {b['ballistic']:.4f}), and free.\n\n")
            w("Criterion: with Gaussian errors of one unknown variance, −2 ln L = n ln(SSR / n) "
              "+ const. The two held fits have as many parameters, so ΔAIC = ΔBIC = n ln(SSR_MLP / SSR_ballistic); beyond "
              "±2 one end point is preferred (negative: MLP). Each held fit against the free one is a likelihood ratio "
              "n ln(SSR_held / SSR_free), χ² with one degree of freedom if that end point is right (p below). The free end "
              "point's 95 % band is where that ratio stays under 3.84. An end point is *preferred* by these runs only if it "
              "is in every form and with the runs near Z ≈ 4 in or out.\n\n")
            w("| runs | form | ΔAIC (MLP − ballistic) | preferred | p, MLP held | p, ballistic held | φ(2) free [95 %] |\n"
              "|---|---|---|---|---|---|---|\n")
            sets_ = [(f"all ({len(rean['eos_points'])})", ea["subsets"]["all"]),
                     (f"Z < {reanalysis.Z_SINGLE_VALUED:g} ({ea['subsets']['single-valued']['eos']['n']})", ea["subsets"]["single-valued"])]
            if rean["eos_env"]:
                for key, label in (("all", "inside the envelope"), ("single-valued", f"inside, Z < {reanalysis.Z_SINGLE_VALUED:g}")):
                    sub = rean["eos_env"]["subsets"][key]
                    sets_.append((f"{label} ({sub['eos']['n']})", sub))
            for label, sub in sets_:
                for form in ("eos", "quadratic", "cubic"):
                    t = sub[form]
                    w(f"| {label} | {FORM_NAMES[form]} | {t['daic']:+.1f} | {reanalysis.preference(t['daic'])} | "
                      f"{t['p']['mlp']:.2g} | {t['p']['ballistic']:.2g} | {t['free']['phi2']:.3f} "
                      f"[{t['band']['phi_low']:.3f}, {t['band']['phi_high']:.3f}] |\n")
            w("\nLeaving one (r_p, w) group out at a time (12 fits a row):\n\n"
              "| runs | form | ΔAIC over the 12 | MLP / neither / ballistic preferred | φ(2) free over the 12 |\n|---|---|---|---|---|\n")
            for key, label in (("all", "all"), ("single-valued", f"Z < {reanalysis.Z_SINGLE_VALUED:g}")):
                fits_ = ea["logo"].get(key, {})
                for form in ("eos", "quadratic", "cubic"):
                    d = [v[form]["daic"] for v in fits_.values()]
                    p2 = [v[form]["free"]["phi2"] for v in fits_.values()]
                    if not d:
                        continue
                    prefs = [reanalysis.preference(x) for x in d]
                    w(f"| {label} | {FORM_NAMES[form]} | {min(d):+.1f} to {max(d):+.1f} | {prefs.count('MLP')} / "
                      f"{prefs.count('neither')} / {prefs.count('ballistic')} | {span(p2)} |\n")
            c3 = {key: [v["c3_at_147"]["c3"] for v in ea["logo"].get(key, {}).values()] for key in ("all", "single-valued")}
            fa, fs = ea["subsets"]["all"]["c3_at_147"], ea["subsets"]["single-valued"]["c3_at_147"]
            w(f"\nc3 with b(2) = 1.47 held (fig. 3's fit): {fa['c3']:.3f} ± {fa['c3_se']:.3f} on all runs"
              + (f" ({span(c3['all'])} leaving one group out)" if c3["all"] else "")
              + f", {fs['c3']:.3f} ± {fs['c3_se']:.3f} below Z {reanalysis.Z_SINGLE_VALUED:g}"
              + (f" ({span(c3['single-valued'])})" if c3["single-valued"] else "") + "; with the cut at "
              + ", ".join(f"Z {cut:g}: {v['c3']:.3f} ± {v['c3_se']:.3f} ({v['n']} runs)" for cut, v in ea["c3_cuts"].items())
              + ".\n\n")
            mv = rean["multivalued"]
            if mv:
                sd = next(iter(rean["fits"].values()))["phi"]["seed_sd"][0] if rean["fits"] else None
                w(f"**The runs near Z ≈ 4.** {mv['n']} of the {len(rean['eos_points'])} runs lie at Z {mv['z_min']:.2f}–"
                  f"{mv['z_max']:.2f} with φ from {mv['phi_min']:.3f} to {mv['phi_max']:.3f}: at one Z, a spread "
                  + (f"{(mv['phi_max'] - mv['phi_min']) / sd:.0f} times the seed scatter" if sd else "far beyond the seed scatter")
                  + ", so φ(Z) is not single-valued there. Their φ falls with a0/R (Pearson r "
                  f"{mv['r']:+.2f} with ln a0/R, {mv['slope']:+.3f} in φ per unit ln a0/R): stiffer contacts (smaller a0/R) "
                  "pack denser at the same Z. A least-squares fit in φ at the measured Z, as fig. 3's and every row *all* "
                  f"above, treats that spread as noise around one curve: they are {mv['n']} of the {len(rean['eos_points'])} "
                  f"points and {100 * mv_share(rean, ea):.0f} % of the residual of fig. 3's fit, and they set its c3. The rows "
                  f"*Z < {reanalysis.Z_SINGLE_VALUED:g}* leave them out, the part where φ(Z) is one curve (the cut is the lower "
                  "edge of that pile; c3 at cuts 3.7 and 3.9 is above). Neither treatment is the answer: the EOS as a "
                  "function of Z alone has no place for a second number, and these runs need one.\n\n")
            sv_eos = ea["subsets"]["single-valued"]["eos"]
            flips = [(reanalysis.preference(v[f_]["daic"]) != reanalysis.preference(ea["subsets"][k][f_]["daic"]))
                     for k, fits_ in ea["logo"].items() for v in fits_.values() for f_ in ("eos", "quadratic", "cubic")]
            w("**Verdict.** The end point is " + next(c["verdict"] for c in checks if c["id"] == "mlp").replace(
                "not established: the preferred end point", "not established: the preferred one")
              + " (on all runs the branch prefers MLP, the quadratic ballistic); below Z "
              f"{reanalysis.Z_SINGLE_VALUED:g} every form puts the free φ(2) at "
              f"{span([t['free']['phi2'] for f_, t in ea['subsets']['single-valued'].items() if f_ != 'c3_at_147'])}, between "
              f"the two, and the branch's band [{sv_eos['band']['phi_low']:.3f}, {sv_eos['band']['phi_high']:.3f}] holds "
              f"{'neither' if not (sv_eos['band']['phi_low'] <= reanalysis.PHI_MLP <= sv_eos['band']['phi_high'] or sv_eos['band']['phi_low'] <= reanalysis.PHI_BALLISTIC <= sv_eos['band']['phi_high']) else 'one of them'}. "
              f"Leaving one (r_p, w) group out changes the preference in {sum(flips)} of the {len(flips)} fits: the shape "
              "of the curve decides, not one group. "
              "c3 = 1: " + next(c["verdict"] for c in checks if c["id"] == "c3")
              + f" (c3 = {fa['c3']:.2f} ± {fa['c3_se']:.2f} with the runs near Z ≈ 4, {fs['c3']:.2f} ± {fs['c3_se']:.2f} "
              "without them).\n\n")
            if figs.get("eos_ends"):
                w("![the EOS end points](reproduction_eos_ends.svg)\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
