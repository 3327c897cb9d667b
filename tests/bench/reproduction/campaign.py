#!/usr/bin/env python3
"""The paper's experiment at the paper's scale, run through the daemon as sweeps, resumable.

Liu, Li, Baule & Makse, "Adhesive loose packings of small dry particles", Soft Matter 2015
(arXiv 1410.2165): N = 1000 spheres, box L = 20 r_p, the inlet protocol (spheres enter at U0
through a plane H above the bed), radii 1-50 um, w = 5-30 mJ/m^2, Ad from 0.01 to ~100.

Starts its own `adhpackd serve` on a loopback port with a data directory outside the repository,
submits every run that is not yet in docs/data/reproduction/<set>.jsonl as sweeps (one sweep per
base spec and seed, the Ad values as its axis), and appends each run to that file as soon as it
finishes, with its full spec and result. A rerun skips what is there, so the campaign spans
sessions; a run that failed goes to <set>.failed.jsonl and is tried again on the next rerun. A
campaign run that met the default simulated-time cap unsettled is run on, the same spec and seed with
a longer cap, as the set campaign_continued; the report shows it in the capped run's place.

  python3 tests/bench/reproduction/campaign.py --adhpackd build/server/adhpackd --workers 2 \
      [--sets convergence,campaign] [--radii 1,5] [--min-ad 1] [--w 30] [--hours 2.5] [--list] [--estimate [--fidelity JSON]]

docs/reproduction.md is written from those files by tests/bench/reproduction/report.py.

The daemon's data directory keeps its queue: after a rebuild (a new code version, so new spec
hashes) a rerun on the same directory queues the runs again beside the old ones; cancel the old
queued jobs (DELETE /v1/jobs/{id}) or use a fresh --data-dir.
"""
import argparse
import http.client
import json
import math
import os
import signal
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
sys.path.insert(0, os.path.join(ROOT, "tests", "support"))
import daemon_http  # noqa: E402  (tests/support: one HTTP request to the daemon)
DATA = os.path.join(ROOT, "docs", "data", "reproduction")
G = 9.81
RHO = 2500.0  # default density, kg/m^3
GRAVITY_LIMIT = 0.03  # the paper keeps the gravity effect on the impact speed below 3 %
INLET_HEIGHT_RADII = 10.0  # the schema's default H

# Sets whose H5MD snapshots are kept in the repository (docs/data/reproduction/snapshots/).
SNAPSHOT_SETS = ("fig1",)

# The adhesion numbers of the campaign: 0.01 to 96 (the paper's high point), log-spaced.
CAMPAIGN_ADS = [0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 96.0]


def u0_of(ad, radius_um, w_mJ):
    return math.sqrt(w_mJ * 1e-3 / (2.0 * RHO * ad * radius_um * 1e-6))


def gravity_effect(u0, radius_um, height_radii=INLET_HEIGHT_RADII):
    return math.sqrt(1.0 + 2.0 * G * height_radii * radius_um * 1e-6 / u0 ** 2) - 1.0


def deposition(seed, radius_um, ad=None, velocity=None, w_mJ=30.0, mu=None, preset="standard", count=1000,
               box=20, phi_in=None, youngs=None, gravity=None):
    """A deposition spec; gravity stays on only where it changes the impact speed by < 3 %."""
    d = {"box_side_radii": box, "insertion": "inlet"}
    if ad is not None:
        d["adhesion_number"] = ad
        u0 = u0_of(ad, radius_um, w_mJ)
    else:
        d["velocity_m_s"] = velocity
        u0 = velocity
    if phi_in is not None:
        d["inlet_volume_fraction"] = phi_in
    material = {"work_of_adhesion_mJ_m2": w_mJ}
    if mu is not None:
        material["friction_coefficient"] = mu
    if youngs is not None:
        material["youngs_modulus_Pa"] = youngs
    if gravity is None:
        gravity = gravity_effect(u0, radius_um) < GRAVITY_LIMIT
    return {"scene": "deposition", "seed": seed, "particles": {"count": count, "radius_um": radius_um},
            "material": material, "model": {"gravity": gravity}, "deposition": d, "fidelity": {"preset": preset}}


def adaptive(spec):
    spec["fidelity"]["adaptive_time_step"] = True
    return spec


def crossing(spec, fraction):
    spec["fidelity"]["adaptive_crossing_fraction"] = fraction
    return spec


def half_step(spec):
    spec["fidelity"]["time_step_factor"] = 0.5
    return spec


def reduced(spec, adaptive_crossing=None):
    """`standard` as it was until 2026-12-18, its knobs written out: the reduction at nominal lambda = 1e-2
    (raised by the validity guards) and the rest threshold 1e-7, with the fixed step or, given a crossing,
    the adaptive one. Since then `standard` is full stiffness with the adaptive step and `draft` this
    reduction with it (rest threshold 1e-6), and since 2026-12-18c `draft` reduces only as far as its
    speed needs, at s = 2; with knobs set by hand (these) its lambda is the nominal 1e-2, guarded, and s
    is written out. The sets run before name these knobs, so their records keep their meaning and no
    rerun mixes the two (records made before s was written out carry the spec they were run with as
    spec_before_2026_12_18c)."""
    spec["fidelity"].update({"preset": "draft", "rest_energy_fraction": 1e-7, "time_step_factor": 1.0,
                             "adaptive_time_step": adaptive_crossing is not None})
    if adaptive_crossing is not None:
        spec["fidelity"]["adaptive_crossing_fraction"] = adaptive_crossing
    return spec


def knobs(spec, **fidelity):
    """The spec with these fidelity knobs written out."""
    spec["fidelity"].update(fidelity)
    return spec


def run_sets():
    """Every set of the campaign in the order it is worth running, each a list of specs."""
    sets = {}
    # Arrival rate: halve phi_in until phi moves < 0.01 and Z < 0.05, at Ad ~ 10 and ~ 100, 3 seeds.
    conv = []
    for seed in (1, 2, 3):
        for phi_in in (0.02, 0.01, 0.005, 0.0025):
            for ad in (10.0, 96.0):
                conv.append(reduced(deposition(seed, 1.0, ad=ad, phi_in=phi_in)))
    # At Ad 10 the three seeds left 0.005 below both its neighbours in Z (-0.07, then +0.07): seeds 4-6 at
    # the default and the halving below it tell one rate's scatter from a trend.
    conv += [reduced(deposition(seed, 1.0, ad=10.0, phi_in=phi_in)) for seed in (4, 5, 6) for phi_in in (0.01, 0.005)]
    sets["convergence"] = conv
    # The paper's fig. 1: U0 = 0.5, 2, 6 m/s at 1 um, and 1, 5, 10 um at 1 m/s (w = 30 mJ/m^2).
    sets["fig1"] = [reduced(deposition(1, 1.0, velocity=v)) for v in (0.5, 2.0, 6.0)] + \
                   [reduced(deposition(1, r, velocity=1.0)) for r in (1.0, 5.0, 10.0)]
    # The sweep: w = 30 first at every radius, then 15 and 5; two seeds at Ad >= 1, one below.
    camp = []
    for w in (30.0, 15.0, 5.0):
        for r in (1.0, 5.0, 10.0, 50.0):
            for ad in CAMPAIGN_ADS:
                for seed in ((1, 2) if ad >= 1 else (1,)):
                    camp.append(deposition(seed, r, ad=ad, w_mJ=w))
    # Seed 1 of w = 30 mJ/m^2 at 1 and 5 um first (the curve the paper draws), then the rest.
    camp.sort(key=lambda s: (s["seed"], s["material"]["work_of_adhesion_mJ_m2"] != 30.0,
                             s["particles"]["radius_um"] > 5))
    sets["campaign"] = camp
    # The campaign runs at `standard` (full stiffness, adaptive step) since 2026-12-18; its four runs
    # at the reduction of before are in campaign_until_2026_12_18.jsonl.
    # The reference preset beside the standard one: the fidelity bias at this scale.
    # 1 um first: its reference runs take 14 M steps, the 5 um ones 42 M.
    points = [(seed, r, ad) for r in (1.0, 5.0) for seed in (1, 2) for ad in (3.0, 50.0)]
    sets["reference"] = [deposition(seed, r, ad=ad, preset="reference") for seed, r, ad in points]
    # `standard` and `draft` beside it: the presets' trade at this scale (issue 18).
    sets["standard_beside_reference"] = [deposition(seed, r, ad=ad) for seed, r, ad in points]
    sets["draft_beside_reference"] = [deposition(seed, r, ad=ad, preset="draft") for seed, r, ad in points]
    # `draft` from 2026-12-18 to 2026-12-18c: its nominal reduction (guarded) at s = 1.
    sets["draft_2026_12_18_beside_reference"] = [knobs(deposition(seed, r, ad=ad, preset="draft"), time_step_factor=1.0)
                                                 for seed, r, ad in points if r == 1.0]
    # Candidates for the presets' next revision (issue 18), 1 um first: at Ad 50 `standard`'s step sits at
    # its coarsest, 0.2 of the Rayleigh time, for the whole insertion, so only a coarser ceiling buys
    # speed there. time_step_factor 2 doubles the Rayleigh, Hertz and neck-period limits (0.4 t_R, t_H/10,
    # T_eq/10, all under the Verlet bound) but not the neck resolution nor the adaptive crossing.
    # (1 um only: they decided the revisions; the presets themselves run at 5 um.)
    sets["standard_s2_beside_reference"] = [knobs(deposition(seed, r, ad=ad), time_step_factor=2.0)
                                            for seed, r, ad in points if r == 1.0]
    # A milder reduction than draft's guarded 1e-2 (0.043 at 1 um), with that ceiling: whether Z's shift
    # at Ad 3 shrinks while Ad 50 keeps 10x.
    sets["lambda01_s2_beside_reference"] = [knobs(deposition(seed, r, ad=ad), stiffness_reduction=0.1,
                                                  time_step_factor=2.0, rest_energy_fraction=1e-6)
                                            for seed, r, ad in points if r == 1.0]
    # A draft that reduces only as far as speed needs: the largest lambda whose adaptive coarsest rung
    # (s = 2) is 12x the reference preset's fixed step; at 1 um that is full stiffness at Ad 3 (20x
    # already) and lambda 0.17 at Ad 50 (4.9x at full stiffness, the rung scaling as lambda^(-1/2)).
    draft_lambda = {3.0: 1.0, 50.0: 0.17}
    sets["draft_candidate_beside_reference"] = [
        knobs(deposition(seed, r, ad=ad, preset="draft"), stiffness_reduction=draft_lambda[ad], time_step_factor=2.0)
        for seed, r, ad in points if r == 1.0]
    # Full stiffness with the adaptive step at its first crossing, delta_C / 5 (the reference preset's
    # knobs but the step).
    sets["full_stiffness_adaptive"] = [crossing(adaptive(deposition(seed, r, ad=ad, preset="reference")), 0.2)
                                       for seed, r, ad in points]
    # Without adhesion: frictionless and frictional beds (U0 = 0.5 m/s, 5 um, gravity as the rule says).
    sets["no_adhesion"] = [deposition(seed, 5.0, velocity=0.5, w_mJ=0.0, mu=mu) for seed in (1, 2)
                           for mu in (0.0, 0.3, 1.0)]
    # The sticking threshold scales with (E r_p / w)^(2/3), not with Ad alone: phi at equal Ad, other E.
    # E = 1e10 is the default material: its side is the campaign's own 5 um runs at these Ad. Two
    # seeds at four Ad and two softer E (1e8, and 1e9 between), so whether Ad or
    # U0/v_c collapses E rests on more than the one E 1e8 run inside the 1 um curve's U0/v_c range;
    # and 1 um at E 1e9, the campaign's radius nearest the paper's phi(96), to see E there too.
    sets["stiffness"] = [deposition(seed, 5.0, ad=ad, youngs=youngs) for youngs in (1e8, 1e9)
                         for ad in (3.0, 10.0, 30.0, 96.0) for seed in (1, 2)] + \
                        [deposition(seed, 1.0, ad=ad, youngs=1e9) for ad in (10.0, 96.0) for seed in (1, 2)]
    # The adaptive time step against the fixed one (issue 18): 1 um, w = 30, Ad 1, 10 and 96, three
    # seeds each way. The fixed runs at Ad 10 and 96 are the rate study's phi_in = 0.01 (the default)
    # and the campaign's; Ad 1's are its own set here.
    # Seeds 4-6 at Ad 96 and 1, where three pairs left the difference open (+1.1 SE; +3.2 SE in Z).
    sets["adaptive"] = [reduced(deposition(seed, 1.0, ad=ad), 0.2) for ad in (10.0, 96.0, 1.0) for seed in (1, 2, 3)] + \
                       [reduced(deposition(seed, 1.0, ad=ad), 0.2) for ad in (96.0, 1.0) for seed in (4, 5, 6)]
    # Seeds 4-6 at Ad 10 (and the last two at Ad 1): the fixed side of the adaptive_tenth comparison.
    sets["fixed_beside_adaptive"] = [reduced(deposition(seed, 1.0, ad=1.0)) for seed in (1, 2, 3)] + \
                                    [reduced(deposition(seed, 1.0, ad=ad)) for ad in (96.0, 1.0, 10.0) for seed in (4, 5, 6)]
    # Which side of the Ad 1 shift is off: the fixed rule at half its step (time_step_factor 0.5) on the
    # same seeds; the side it agrees with is the converged one.
    sets["fixed_half_step"] = [half_step(reduced(deposition(seed, 1.0, ad=1.0))) for seed in (1, 2, 3)]
    # The half-step runs side with the fixed one (seeds 1, 2): the adaptive step at half its factor
    # (crossing delta_C/10, coarsest step halved) shows whether its Z converges toward them.
    sets["adaptive_half_step"] = [half_step(reduced(deposition(seed, 1.0, ad=1.0), 0.1)) for seed in (1, 2, 3)]
    # Either limit halved removes the Ad 1 shift; the crossing costs least elsewhere (scratch builds):
    # the adaptive step with a contact moving at most delta_C / 10 per step, at Ad 1, 10 and 96.
    sets["adaptive_tenth"] = [reduced(deposition(seed, 1.0, ad=ad), 0.1) for ad in (1.0, 10.0, 96.0)
                              for seed in (1, 2, 3, 4, 5, 6)]
    # Box size: L = 40 r_p with 4000 spheres (the same bed height) at two Ad.
    sets["box40"] = [deposition(1, 1.0, ad=ad, box=40, count=4000) for ad in (10.0, 96.0)]
    # Below the campaign's range: the companion study's RCP regime (Ad < 0.01) has no campaign run
    # inside it. 5 um, w = 30 (U0 20 and 35 m/s), the campaign's protocol and preset; one seed, as the
    # campaign has below Ad 1.
    sets["rcp_regime"] = [deposition(1, 5.0, ad=ad) for ad in (0.003, 0.001)]
    # Beside it, not judged: its Ad 0.003 run without friction, to see whether friction (mu 0.3) or
    # the way the bed forms keeps it below RCP (5 um at Ad 0.003 came to phi 0.579, Z 3.94).
    sets["rcp_frictionless"] = [deposition(1, 5.0, ad=0.003, mu=0.0)]
    # A campaign run that reached the default simulated-time cap unsettled, run on (continued_specs).
    sets["campaign_continued"] = continued_specs("campaign")
    # The soft campaign (issue 32 §3): E 1e8 and 5e8 Pa, where the spheres are in the JKR regime the
    # paper states (Tabor parameter >= 1, a0/R <= 0.25), every (r_p, w) cell whose impacts gravity
    # changes by less than 3 % (soft_cells), Ad 1-96, two seeds; docs/soft-campaign.md has the
    # prediction written before the runs and the verdict after. It holds the stiffness set's E 1e8
    # runs again, run under the dashpot bound (they ran at 0.54-0.60 m_t/eta_T).
    sets["soft"] = [deposition(seed, r, ad=ad, w_mJ=w, youngs=youngs)
                    for youngs, r, w, ad in soft_cells() for seed in (1, 2)]
    # The (Ad, a0/R) map (issue 32 §3): 1 um, w = 30 (inside the gravity envelope at every Ad), E from
    # 6e7 to 2e11 Pa so a0/R runs from 0.29 to 0.02 (a0/R ~ E^(-1/3)); the E of the soft set (1e8,
    # 5e8) and of the campaign (1e10) are there already. Stiff spheres are dear (steps ~ E^(1/2)):
    # the softest first.
    sets["map"] = [deposition(seed, 1.0, ad=ad, w_mJ=30.0, youngs=youngs)
                   for youngs in MAP_MODULI for ad in SOFT_ADS for seed in (1, 2)]
    # The map's gap (issue 32 §3): at Ad 10-96 the runs inside both the gravity envelope and the JKR
    # regime stopped at a0/R 0.08 (1 um at E <= 3e9), while spheres up to ~4 um at Ad 96 may reach
    # down to a0/R 0.033 (reanalysis.lowest_reachable_a0r). 4 um, w 30 at E 1e9, 2.5e9 and 6e9 Pa
    # (a0/R 0.072, 0.053, 0.040; Tabor 4.5, 2.4, 1.3), two seeds.
    sets["map_gap"] = [deposition(seed, 4.0, ad=ad, w_mJ=30.0, youngs=youngs)
                       for youngs in (1e9, 2.5e9, 6e9) for ad in (10.0, 30.0, 96.0) for seed in (1, 2)]
    # The paper's unknowns, one at a time (issue 32 §3), at three cells of 5 um, w 30, E 1e8 (inside
    # the envelope up to Ad 30; Ad 96 there has gravity off): Ad 30 on the plateau, Ad 10 at the
    # knee, Ad 3 where impacts rebound; two seeds. The damping form (Marshall's alpha sqrt(m k_N)
    # against the calibrated sqrt(2) form, `model.damping_form`) came with a later binary than the
    # other rows; the phi definition (slab, whole bed, Voronoi) is read off the same runs.
    sets["unknowns"] = [variant(deposition(seed, 5.0, ad=ad, youngs=1e8), section, key, value)
                        for ad in (30.0, 10.0, 3.0) for seed in (1, 2) for section, key, value in UNKNOWNS]
    # The presets' error bounds across the material a user may give (issue 32 §0): e, E and Ad at the
    # paper's scale, each preset beside `reference` on the same seeds. 5 um, w 30, the soft moduli
    # first (cheap); E 1e10 is the `reference` set's. The first cell is the material of the LAMMPS inlet
    # peer where `standard` once gave a bed twice as dense (e 0.3, E 1e8, Ad 96), with the peer's own
    # seed, nu and gravity beside the two paired seeds.
    sets["bounds"] = [variant(deposition(seed, 5.0, ad=ad, youngs=youngs, preset=preset), "material", "restitution", e)
                      for youngs, e, ad in BOUNDS_CELLS for seed in (1, 2) for preset in BOUNDS_PRESETS] + \
                     [peer_spec(preset) for preset in BOUNDS_PRESETS]
    # The presets' error against bed size (issue 34): the held-out bed where `draft` and `reference` once
    # differed by 0.038 in phi under a stated 0.02 (3 um, E 3e9 Pa, w 25, Ad 8, L 20 r_p, 400 spheres),
    # at 250, 400 and 1000 spheres, three seeds, every preset: whether a stated bound holds on a smaller
    # slab than the one it was measured on.
    sets["bounds_size"] = [deposition(seed, 3.0, ad=8.0, w_mJ=25.0, youngs=3e9, preset=preset, count=count)
                           for count in (400, 250, 1000) for seed in (1, 2, 3) for preset in BOUNDS_PRESETS]
    # The same unknowns on the plateau, Ad 96, where the paper's 0.154 is: only 1 um is inside the gravity
    # envelope there, so 1 um, w 30, E 1e8 Pa (Tabor 13, a0/R 0.14; the soft set's cell), two seeds.
    sets["unknowns_plateau"] = [variant(deposition(seed, 1.0, ad=96.0, youngs=1e8), section, key, value)
                                for seed in (1, 2) for section, key, value in UNKNOWNS]
    return sets


MAP_MODULI = (6e7, 3e8, 1e9, 3e9, 3e10, 1e11, 2e11)
UNKNOWNS = (("material", "restitution", 0.3), ("material", "restitution", 0.7),
            ("material", "critical_rolling_angle_rad", 0.005), ("material", "critical_rolling_angle_rad", 0.02),
            ("material", "friction_coefficient", 0.1), ("material", "friction_coefficient", 1.0),
            ("material", "rolling_damping", 0.0), ("deposition", "inlet_volume_fraction", 0.0025),
            ("model", "damping_form", "marshall"))

# (E in Pa, restitution, Ad) of the bounds set, cheapest first.
BOUNDS_CELLS = ((1e8, 0.3, 96.0), (1e8, 0.3, 3.0), (1e8, 0.7, 30.0), (1e8, 0.7, 3.0), (1e9, 0.5, 30.0), (1e9, 0.5, 3.0),
                (1e8, 0.5, 0.3), (1e10, 0.3, 30.0))
BOUNDS_PRESETS = ("standard", "draft", "reference")


def peer_spec(preset):
    """The LAMMPS inlet peer's run: 5 um, E 1e8 Pa, nu 0.3, w 30, e 0.3, Ad 96, gravity on, seed 9623."""
    spec = deposition(9623, 5.0, ad=96.0, youngs=1e8, preset=preset, gravity=True)
    spec["material"].update({"restitution": 0.3, "poisson_ratio": 0.3})
    return spec


def variant(spec, section, key, value):
    """The spec with one field changed: one unknown of the paper at a time."""
    spec[section][key] = value
    return spec


SOFT_MODULI = (1e8, 5e8)
SOFT_ADS = (1.0, 3.0, 10.0, 30.0, 96.0)


def soft_cells():
    """(E, r_p, w, Ad) of the soft campaign inside the paper's gravity envelope (< 3 % at H = 10 r_p),
    cheapest radius first so a short session still fills whole (r_p, w) curves."""
    return [(youngs, r, w, ad) for r in (1.0, 5.0, 10.0, 50.0) for youngs in SOFT_MODULI for w in (30.0, 15.0, 5.0)
            for ad in SOFT_ADS if gravity_effect(u0_of(ad, r, w), r) < GRAVITY_LIMIT]


# How far past the default cap a continuation may run. 50 um, w 5, Ad 0.3 (gravity off, as the 3 %
# rule says) met its cap of 0.335 s with 35 spheres rebounded into the space between bed and lid,
# drifting at ~3.5 mm/s: each needs up to ~0.5 s to come back to the bed.
CONTINUE_CAP_FACTOR = 4.0


def continued_specs(name):
    """The runs of a set that stopped unsettled at the default cap, as specs that run on: the same
    spec and seed with `max_sim_time_s` at CONTINUE_CAP_FACTOR times that cap. The cap only ends a
    run, so a continuation (one thread, the same seed) follows the same path and goes on until the
    bed is at rest or the longer cap; report.py shows it in place of the capped run (original_key)."""
    out = []
    for rec in records(name):
        r, spec = rec.get("result") or {}, rec["spec"]
        if r.get("settled") is False and r.get("sim_time_cap_s") and "max_sim_time_s" not in spec["deposition"]:
            more = json.loads(json.dumps(spec))
            more["deposition"]["max_sim_time_s"] = round(CONTINUE_CAP_FACTOR * r["sim_time_cap_s"], 4)
            out.append(more)
    return out


def original_key(spec):
    """The key of the run a continuation continues: its spec without the longer cap."""
    base = json.loads(json.dumps(spec))
    base["deposition"].pop("max_sim_time_s", None)
    return key_of(base)


def stage_of(name, spec):
    """Submission order across sets: first what fixes the protocol and the paper's headline curve
    (the rate study, fig. 1, seed 1 of w = 30 at 1 and 5 um), then the rest."""
    seed, r = spec["seed"], spec["particles"]["radius_um"]
    w = spec["material"]["work_of_adhesion_mJ_m2"]
    if name == "convergence":  # the third seed decides the default rate, and is the adaptive step's baseline
        return 0
    if name in ("fixed_half_step", "adaptive_half_step", "adaptive_tenth"):  # whether the adaptive step becomes the default
        return 0
    if name in ("reference", "full_stiffness_adaptive", "standard_beside_reference",
                "draft_beside_reference", "standard_s2_beside_reference", "lambda01_s2_beside_reference",
                "draft_candidate_beside_reference", "draft_2026_12_18_beside_reference"):  # the presets' trade
        return 0
    if name in ("adaptive", "fixed_beside_adaptive"):
        return 0
    if name == "fig1":
        return 1
    if name == "campaign":
        return 1 if (seed == 1 and w == 30.0 and r <= 5) else 3
    return 3


def key_of(spec):
    return json.dumps(spec, sort_keys=True, separators=(",", ":"))


def records(name):
    path = os.path.join(DATA, name + ".jsonl")
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def done_keys(name):
    return {rec["key"] for rec in records(name)}


class Daemon:
    def __init__(self, adhpackd, data_dir, port, workers):
        self.port = port
        os.makedirs(data_dir, exist_ok=True)
        self.log = open(os.path.join(data_dir, "adhpackd.log"), "a")
        self.proc = subprocess.Popen([adhpackd, "serve", "--listen", f"127.0.0.1:{port}", "--data", data_dir,
                                      "--workers", str(workers)], stdout=self.log, stderr=subprocess.STDOUT)
        for _ in range(200):
            try:
                if self.request("GET", "/readyz")[0] == 200:
                    time.sleep(0.5)
                    if self.proc.poll() is not None:  # refused: a daemon of an earlier run holds the port
                        print(f"using the adhpackd already serving 127.0.0.1:{port} (see {self.log.name})", flush=True)
                    return
            except OSError:
                pass
            if self.proc.poll() is not None:
                sys.exit(f"adhpackd exited with {self.proc.returncode}; see {self.log.name}")
            time.sleep(0.1)
        sys.exit("adhpackd did not become ready")

    def request(self, method, path, body=None):
        status, data = daemon_http.request(self.port, method, path, body)
        return status, (json.loads(data) if data else None)

    def download(self, path, to):
        c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=60)
        c.request("GET", path)
        r = c.getresponse()
        data = r.read()
        c.close()
        if r.status == 200:
            os.makedirs(os.path.dirname(to), exist_ok=True)
            with open(to + ".tmp", "wb") as f:
                f.write(data)
            os.replace(to + ".tmp", to)
        return r.status

    def stop(self):
        self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()


def sweeps_for(specs):
    """Sweep requests covering `specs`: one per base (everything but Ad) and seed, Ad as the axis."""
    groups = {}
    for s in specs:
        base = json.loads(json.dumps(s))
        ad = base["deposition"].pop("adhesion_number", None)
        groups.setdefault(key_of(base), (base, []))[1].append(ad)
    out = []
    for base, ads in groups.values():
        if None in ads:  # given by U0: the spec is its own sweep of one point
            out.append({"base": base})
        else:
            out.append({"base": base, "axes": {"adhesion_number": ads}})
    return out


def append(name, record):
    os.makedirs(DATA, exist_ok=True)
    with open(os.path.join(DATA, name + ".jsonl"), "a") as f:
        f.write(json.dumps(record, sort_keys=True) + "\n")
        f.flush()
        os.fsync(f.fileno())


def selected(spec, a):
    """Whether a spec passes the --radii, --min-ad and --w filters."""
    if a.radii and spec["particles"]["radius_um"] not in {float(x) for x in a.radii.split(",")}:
        return False
    ad = spec["deposition"].get("adhesion_number")
    if a.min_ad is not None and ad is not None and ad < a.min_ad:
        return False
    return not a.w or spec["material"]["work_of_adhesion_mJ_m2"] in {float(x) for x in a.w.split(",")}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--adhpackd", default=os.path.join(ROOT, "build/server/adhpackd"))
    ap.add_argument("--data-dir", default=os.path.expanduser("~/.local/share/adhpack-campaign"))
    ap.add_argument("--port", type=int, default=18480)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--sets", default="convergence,fig1,campaign,standard_beside_reference,reference,no_adhesion,stiffness,box40,"
                                      "adaptive,fixed_beside_adaptive,fixed_half_step,adaptive_half_step,adaptive_tenth,full_stiffness_adaptive,draft_beside_reference,"
                                      "rcp_regime,rcp_frictionless,campaign_continued")
    ap.add_argument("--hours", type=float, default=1e9, help="stop submitting after this many hours")
    ap.add_argument("--list", action="store_true", help="print what is done and what is left, run nothing")
    ap.add_argument("--radii", help="only the runs of these sphere radii in um, comma-separated (e.g. 1,5)")
    ap.add_argument("--min-ad", type=float, help="only the runs at this nominal Ad or above (runs without an Ad, "
                                                 "given by their speed, are kept)")
    ap.add_argument("--w", help="only the runs of these works of adhesion in mJ/m^2, comma-separated")
    ap.add_argument("--estimate", action="store_true",
                    help="print the steps and core-hours `adhpackd run --estimate` expects for the runs left, per set, "
                         "run nothing")
    ap.add_argument("--fidelity", help="with --estimate: a JSON object merged into every spec's fidelity "
                                       "(e.g. '{\"adaptive_time_step\": true}'), to price another choice")
    a = ap.parse_args()

    sets = run_sets()
    names = [n for n in a.sets.split(",") if n]
    todo = []
    for n in names:
        if n not in sets:
            sys.exit(f"unknown set '{n}'; sets: {', '.join(sets)}")
        done = done_keys(n)
        left = [s for s in sets[n] if key_of(s) not in done and selected(s, a)]
        finished = sum(1 for s in sets[n] if key_of(s) in done)
        print(f"{n}: {finished} of {len(sets[n])} done, {len(left)} to run now", flush=True)
        todo.extend((n, s) for s in left)
    if a.estimate:
        return print_estimate(a.adhpackd, todo, json.loads(a.fidelity) if a.fidelity else {})
    if a.list or not todo:
        return

    daemon = Daemon(a.adhpackd, a.data_dir, a.port, a.workers)
    start = time.time()
    pending = {}  # job id -> (set, key)
    try:
        # Submit stage by stage and set by set (the daemon runs its queue in order), as sweeps.
        order = sorted({(stage_of(n, s), names.index(n), n) for n, s in todo})
        for stage, _, n in order:
            specs = [s for m, s in todo if m == n and stage_of(m, s) == stage]
            for req in sweeps_for(specs):
                req["label"] = f"reproduction/{n}"
                status, body = daemon.request("POST", "/v1/sweeps", req)
                if status not in (200, 201, 202):
                    print(f"sweep refused ({status}): {json.dumps(body)[:400]}", flush=True)
                    continue
                status, sweep = daemon.request("GET", f"/v1/sweeps/{body['id']}")
                for j in sweep["jobs"]:
                    _, job = daemon.request("GET", f"/v1/jobs/{j['id']}")
                    spec = raw_of(job["spec"], specs)
                    if spec is not None:  # one job may serve two sets (the daemon deduplicates)
                        pending.setdefault(j["id"], []).append((n, key_of(spec), spec))
        print(f"{len(pending)} runs queued", flush=True)
        while pending and time.time() - start < a.hours * 3600:
            time.sleep(20)
            for jid in list(pending):
                status, job = daemon.request("GET", f"/v1/jobs/{jid}")
                if job["state"] in ("queued", "running"):
                    continue
                res = daemon.request("GET", f"/v1/results/{jid}")[1] if job["state"] == "succeeded" else None
                for n, key, spec in pending.pop(jid):
                    record = {"key": key, "set": n, "job_id": jid, "state": job["state"], "spec": spec,
                              "canonical_spec": job["spec"], "error": job.get("error")}
                    if res is not None:
                        record["result"] = res["result"]
                        if n in SNAPSHOT_SETS:  # fig. 1 is drawn from the packings themselves
                            daemon.download(f"/v1/results/{jid}/snapshot",
                                            os.path.join(DATA, "snapshots", f"{n}-{jid}.h5"))
                        append(n, record)
                        r = res["result"]
                        print(f"{n} job {jid}: phi {r.get('phi')} Z {r.get('z_mean')} settled {r.get('settled')} "
                              f"by {r.get('settled_by')} wall {r.get('wall_time_s', 0) / 60:.1f} min", flush=True)
                    elif job["state"] == "cancelled":  # withdrawn by hand (a budget choice): rerun later
                        print(f"{n} job {jid}: cancelled; it stays to do", flush=True)
                    else:
                        append(n + ".failed", record)
                        print(f"{n} job {jid}: {job['state']}: {job.get('error')}", flush=True)
    finally:
        daemon.stop()


def print_estimate(adhpackd, todo, fidelity):
    """Expected steps and core-hours of the runs left, per set and in all: the dry run's own figures
    (its steps and single-thread wall time, calibrated on this campaign's runs: docs/fidelity.md)."""
    totals = {}
    for name, spec in todo:
        spec = json.loads(json.dumps(spec))
        spec["fidelity"].update(fidelity)
        proc = subprocess.run([adhpackd, "run", "--estimate", "-"], input=json.dumps(spec), capture_output=True, text=True)
        if proc.returncode != 0:
            sys.exit(f"--estimate refused a spec of {name}: {proc.stderr.strip()}")
        e = json.loads(proc.stdout)["estimate"]
        steps, wall = totals.get(name, (0.0, 0.0))
        totals[name] = (steps + e["steps"], wall + e["wall_time_s"])
    every = (sum(t[0] for t in totals.values()), sum(t[1] for t in totals.values()))
    for name, (steps, wall) in list(totals.items()) + [("all", every)]:
        print(f"{name}: {steps / 1e6:.0f} M steps, {wall / 3600:.1f} core-hours expected")


def raw_of(canonical, specs):
    """The script's own spec that the daemon expanded into `canonical` (matched on what a sweep sets)."""
    for s in specs:
        d, c = s["deposition"], canonical["deposition"]
        same = (s["seed"] == canonical["seed"] and s["particles"]["radius_um"] == canonical["particles"]["radius_um"]
                and d.get("adhesion_number") == c.get("adhesion_number") and d.get("velocity_m_s") == c.get("velocity_m_s")
                and all(canonical[sec].get(k) == v for sec in ("material", "model", "fidelity") for k, v in s[sec].items())
                and all(c.get(k) == v for k, v in d.items())
                and canonical["particles"]["count"] == s["particles"]["count"])
        if same:
            return s
    return None


if __name__ == "__main__":
    main()
