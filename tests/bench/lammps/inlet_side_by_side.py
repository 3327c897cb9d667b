#!/usr/bin/env python3
"""Inlet deposition, adhpack against LAMMPS on the same experiment (issue 34, "time to answer").

Where side_by_side.py times both codes over one fixed window of one column, this runs the question a
user asks: an inlet deposition to a settled bed, one sphere at a time, gravity on, at a fixed step,
and prints for each code the wall time to the settled bed, the ratio, and phi and Z of the bed,
measured the same way on both final configurations, over several seeds.

  python3 tests/bench/lammps/inlet_side_by_side.py [--adhpackd PATH] [--lmp PATH] [--seeds 9623,17]
                                                   [--count N] [--run-factor F] [--workdir DIR] [--json FILE]

Per seed, one after the other on one core each (adhpack, then LAMMPS, alternating seed by seed):
(a) `adhpackd run SPEC --result R --snapshot S --threads 1` of the inlet scene (the user's
material, the `reference` preset: full stiffness, fixed step); (b) the LAMMPS deck inlet.lmp.in
with adhpack's coefficients (side_by_side.derive), adhpack's time step, its arrival interval, inlet
height and window, run for F x adhpack's simulated time (default 1.3), dumping the configuration at
every structure window; (c) the stop rule adhpack settled by, applied to the LAMMPS dumps (below);
(d) phi and Z of both final beds by adhpack's slab definition, in this script (checked against
adhpack's own numbers on adhpack's snapshot). Python 3 standard library; needs h5dump and lmp.

The settle criterion. adhpack ends a run by its stop rules (ARCHITECTURE.md; its result says which in
`settled_by`). This scene at Ad 96 settles by `structure`: once every sphere is in, three windows of
20 r_p/U0 in which no more than 0.001 contacts per sphere are made or broken, phi changes by at most
0.002 and the kinetic energy is below 1e-3 of N 1/2 m U0^2, with at most 16 spheres in flight above the
bed's top. LAMMPS has no such rule, so the deck dumps the configuration every window (adhpack's
window, from its result) and this script applies the same rule to consecutive dumps: contacts are
pairs that overlap (centre distance < 2 r_p), phi is the slab's, the kinetic energy is computed from
the dumped velocities; the bed is what is joined to the floor through contacts. The LAMMPS time to a
settled bed is the thermo `cpu` (elapsed wall seconds of the run) at the dump that closes the third
quiet window, plus its setup; adhpack's is the process's wall time (setup, the run, the analysis of
the bed and the snapshot included). Windows start at step 0 in LAMMPS and where the rule first
watches in adhpack, so the LAMMPS settle time is resolved to one window (2 % of the run here).
"""
import argparse
import json
import math
import os
import re
import statistics
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import side_by_side as sbs  # noqa: E402

TEMPLATE = os.path.join(HERE, "inlet.lmp.in")
G = 9.80665  # what adhpack uses (core/units.hpp kGravity_m_s2)

# The user's material (issue 34): 5 um spheres, E 1e8 Pa, w 30 mJ/m^2, Ad 96, the reference preset.
SCENE = {"scene": "deposition",
         "particles": {"count": 1000, "radius_um": 5, "density_kg_m3": 2500},
         "material": {"youngs_modulus_Pa": 1e8, "poisson_ratio": 0.3, "work_of_adhesion_mJ_m2": 30,
                      "restitution": 0.3, "friction_coefficient": 0.3, "critical_rolling_angle_rad": 0.01},
         "deposition": {"adhesion_number": 96, "box_side_radii": 20, "insertion": "inlet"},
         "model": {"gravity": True},
         "fidelity": {"preset": "reference"}}

# adhpack's structure rule (common/scene/stop_rule.hpp, deposition.cpp)
QUIET_WINDOWS = 3
CONTACT_CHANGE_PER_SPHERE = 1e-3
PHI_CHANGE = 2e-3
KE_FRACTION = 1e-3
MAX_FLYERS = 16


def uptime():
    return open("/proc/loadavg").read().split()[:3]


# ---------------------------------------------------------------- the bed, the same way for both


def cap_volume_between(zc, r, lo, hi):
    """Volume of a sphere (centre zc, radius r) between the planes lo < hi (analysis/slab.cpp)."""
    a, b = max(lo, zc - r) - zc, min(hi, zc + r) - zc
    if b <= a:
        return 0.0
    return math.pi * (r * r * (b - a) - (b ** 3 - a ** 3) / 3.0)


def measure(pos, r, L, contacts):
    """adhpack's slab phi and Z (docs/physics.md (5), analysis/packing.cpp): the bed top is the
    ceil(0.95 N)-th smallest centre height, the slab runs from 5 r_p above the floor to 5 r_p below
    that top, phi counts the spheres' parts inside it exactly, Z is the mean contact count of the
    spheres whose centres lie in it (contacts with any sphere count)."""
    zs = sorted(p[2] for p in pos)
    top = zs[max(0, math.ceil(0.95 * len(zs)) - 1)]
    lo, hi = 5.0 * r, top - 5.0 * r
    vol = sum(cap_volume_between(p[2], r, lo, hi) for p in pos)
    phi = vol / (L * L * (hi - lo)) if hi > lo else float("nan")
    per = [0] * len(pos)
    for i, j in contacts:
        per[i] += 1
        per[j] += 1
    inside = [k for k, p in enumerate(pos) if lo <= p[2] <= hi]
    z = sum(per[k] for k in inside) / len(inside) if inside else float("nan")
    return {"phi": phi, "z": z, "n_in_slab": len(inside), "top_m": top}


def joined_to_floor(pos, r, contacts, floor_reach):
    """Spheres joined to the floor through contacts (the bed), as a flood fill from those touching it."""
    adj = [[] for _ in pos]
    for i, j in contacts:
        adj[i].append(j)
        adj[j].append(i)
    bed = [p[2] < floor_reach for p in pos]
    stack = [k for k, b in enumerate(bed) if b]
    while stack:
        k = stack.pop()
        for m in adj[k]:
            if not bed[m]:
                bed[m] = True
                stack.append(m)
    return bed


def frame_state(atoms, lu, vu, mass, r, L, u0):
    if not atoms:
        return {"n": 0, "pos": [], "contacts": set(), "ke": 0.0, "phi": float("nan"), "z": float("nan"),
                "n_in_slab": 0, "watchable": False, "flyers": 0}
    pos = [(a["x"] * lu, a["y"] * lu, a["z"] * lu) for a in atoms]
    contacts = sbs.pair_contacts(pos, [r] * len(pos), L, L)
    ke = sum(0.5 * mass * ((a["vx"] ** 2 + a["vy"] ** 2 + a["vz"] ** 2) * vu * vu) for a in atoms)
    bed = joined_to_floor(pos, r, contacts, r)
    m = measure(pos, r, L, contacts)
    flyers = [k for k, b in enumerate(bed) if not b]
    watchable = len(flyers) <= MAX_FLYERS and all(pos[k][2] >= m["top_m"] for k in flyers)
    return {"n": len(pos), "pos": pos, "contacts": set(contacts), "ke": ke, "phi": m["phi"], "z": m["z"],
            "n_in_slab": m["n_in_slab"], "watchable": watchable, "flyers": len(flyers)}


def read_frames(path):
    """Every frame of a `dump custom` file: (step, [atom dicts])."""
    frames, lines = [], open(path).read().splitlines()
    i = 0
    while i < len(lines):
        if not lines[i].startswith("ITEM: TIMESTEP"):
            i += 1
            continue
        step, n = int(lines[i + 1]), int(lines[i + 3])
        hdr = i + 8
        cols = lines[hdr].split()[2:]
        atoms = [dict(zip(cols, map(float, lines[hdr + 1 + k].split()))) for k in range(n)]
        frames.append((step, atoms))
        i = hdr + 1 + n
    return frames


def structure_settle(states, count, ref_energy):
    """Index of the first state that closes QUIET_WINDOWS quiet windows with every sphere in since
    the first of them, by adhpack's structure rule; None if none does."""
    quiet = 0
    for k in range(1, len(states)):
        a, b = states[k - 1], states[k]
        if a["n"] < count or not (a["watchable"] and b["watchable"]):
            quiet = 0
            continue
        changed = len(a["contacts"] ^ b["contacts"]) / count
        ok = (changed <= CONTACT_CHANGE_PER_SPHERE and abs(b["phi"] - a["phi"]) <= PHI_CHANGE
              and b["ke"] <= KE_FRACTION * ref_energy)
        quiet = quiet + 1 if ok else 0
        if quiet >= QUIET_WINDOWS:
            return k
    return None


# ---------------------------------------------------------------- the two runs


def run_adhpack(args, seed, workdir):
    spec = json.loads(json.dumps(SCENE))
    spec["seed"] = seed
    spec["particles"]["count"] = args.count
    path = os.path.join(workdir, f"adhpack_{seed}.json")
    with open(path, "w") as f:
        json.dump(spec, f, indent=1)
    res_path, h5 = os.path.join(workdir, f"adhpack_{seed}.result.json"), os.path.join(workdir, f"adhpack_{seed}.h5")
    load0 = uptime()
    _, wall, cpu = sbs.run_cmd([args.adhpackd, "run", path, "--result", res_path, "--snapshot", h5, "--threads", "1"],
                               f"adhpackd (seed {seed})")
    doc = json.load(open(res_path))
    if doc.get("status") != "succeeded":
        raise sbs.BenchError(f"adhpackd (seed {seed}): {doc.get('status')}: {doc.get('error')}")
    res = doc["result"]
    if not res.get("settled"):
        raise sbs.BenchError(f"adhpackd (seed {seed}) did not settle: {res.get('settled_reason')}")
    snap = sbs.read_snapshot(args.h5dump, h5, workdir)
    r, L = res["radius_um"] * 1e-6, res["box_side_m"]
    bonded = [tuple(c) for c in snap["contacts"]]
    own = measure(snap["pos"], r, L, bonded)
    # the script's slab measurement must be adhpack's: on adhpack's snapshot and bonded contacts
    if res.get("phi") is None:
        raise sbs.BenchError(f"adhpackd (seed {seed}): the bed is not measurable: {res.get('analysis_reason')}")
    if abs(own["phi"] - res["phi"]) > 1e-9 or abs(own["z"] - res["z_mean"]) > 1e-9:
        raise sbs.BenchError(f"this script's phi/Z {own['phi']:.9f}/{own['z']:.9f} differ from adhpack's "
                             f"{res['phi']:.9f}/{res['z_mean']:.9f} on the same snapshot")
    geo = measure(snap["pos"], r, L, sbs.pair_contacts(snap["pos"], [r] * len(snap["pos"]), L, L))
    return {"seed": seed, "wall_s": wall, "cpu_s": cpu, "load_before": load0, "load_after": uptime(),
            "steps": res["steps"], "sim_time_s": res["sim_time_s"], "settled_by": res["settled_by"],
            "coasted_steps": (res.get("coasting") or {}).get("steps", 0), "result_wall_s": res["wall_time_s"],
            "phi": res["phi"], "z_bonded": res["z_mean"], "z_overlap": geo["z"], "n_in_slab": res["n_in_slab"],
            "phi_count_error": res.get("phi_count_error"), "z_count_error": res.get("z_count_error"),
            "impact_speed_mean_m_s": res.get("impact_speed_mean_m_s"), "_res": res, "_spec": spec}


def write_molecule(path, diameter):
    with open(path, "w") as f:
        f.write("one sphere of mass 1 (inlet_side_by_side.py)\n\n1 atoms\n\nCoords\n\n1 0 0 0\n\nTypes\n\n1 1\n\n"
                f"Diameters\n\n1 {diameter:.17g}\n\nMasses\n\n1 1.0\n")


def write_deck(path, values):
    with open(TEMPLATE) as f:
        body = f.read()
    head = ["# Generated by tests/bench/lammps/inlet_side_by_side.py from inlet.lmp.in."]
    for k, v in values.items():
        head.append(f"variable {k} index {v:.17g}" if isinstance(v, float) else f"variable {k} index {v}")
    missing = set(re.findall(r"\$\{(\w+)\}", body)) - set(values)
    if missing:
        raise sbs.BenchError(f"deck template uses variables the script does not set: {sorted(missing)}")
    with open(path, "w") as f:
        f.write("\n".join(head) + "\n\n" + body)


def run_lammps(args, a, workdir):
    res, spec = a["_res"], a["_spec"]
    mat = sbs.material_of(spec)
    d = sbs.derive(mat, res)
    lu, tu, mass, u0 = d["units"]["length_m"], d["units"]["time_s"], d["mass_kg"], d["u0"]
    vu = lu / tu
    r, L = mat["radius_m"], res["box_side_m"]
    dt = res["time_step_s"]
    sub = os.path.join(workdir, f"lammps_{a['seed']}")
    os.makedirs(sub, exist_ok=True)
    write_molecule(os.path.join(sub, "sphere.mol"), 2.0 * r / lu)
    every = max(1, round(1.0 / (res["inlet"]["arrival_rate_per_s"] * dt)))
    window = math.ceil(res["structure"]["window_s"] / dt)
    nsteps = window * math.ceil(args.run_factor * res["sim_time_s"] / dt / window)
    values = {k: v for k, v in d["lj"].items() if k != "lid"}
    values.update({
        "L": L / lu, "zhi": 1.5 * res["lid_height_m"] / lu, "count": args.count, "every": every, "seed": a["seed"],
        # adhpack's inlet plane: H above the top of the bed's highest sphere, i.e. H + r_p above its centre
        "lo": (res["inlet"]["height_m"] + r) / lu, "delta": 2.0 * r / lu, "near": 2.0 * r / lu,
        "molfile": "sphere.mol", "g": G * lu / (u0 * u0), "nsteps": nsteps, "dt": dt / tu,
        "thermo_every": window, "dump_every": window, "dumpfile": "beds.dump"})
    deck = os.path.join(sub, "inlet.lmp")
    write_deck(deck, values)
    load0 = uptime()
    log = os.path.join(sub, "log.lammps")
    env = dict(os.environ, OMP_NUM_THREADS="1")
    out, wall, cpu = sbs.run_cmd([args.lmp, "-nocite", "-in", deck, "-log", log], f"lmp (seed {a['seed']})", cwd=sub, env=env)
    text = open(log).read()
    if re.search(r"^ERROR", text, re.M):
        raise sbs.BenchError(f"lmp log has an ERROR:\n{sbs.tail(text)}")
    m = sbs.LOOP_RE.search(text)
    thermo = {int(row["Step"]): row for row in sbs.parse_thermo(text)}
    frames = read_frames(os.path.join(sub, "beds.dump"))
    states = [frame_state(atoms, lu, vu, mass, r, L, u0) for _, atoms in frames]
    ref_energy = args.count * 0.5 * mass * u0 * u0
    k = structure_settle(states, args.count, ref_energy)
    setup_s = wall - float(m.group(1)) if m else 0.0
    out = {"seed": a["seed"], "process_wall_s": wall, "cpu_s": cpu, "loop_s": float(m.group(1)) if m else None,
           "setup_s": setup_s, "load_before": load0, "load_after": uptime(), "steps_run": nsteps, "every": every,
           "window_steps": window, "inserted": states[-1]["n"] if states else 0,
           "warnings": sorted(set(ln for ln in text.splitlines() if ln.startswith("WARNING")))}
    if k is None:
        out.update({"settled": False, "phi": states[-1]["phi"], "z_overlap": states[-1]["z"]})
        return out
    step = frames[k][0]
    st = states[k]
    out.update({"settled": True, "settle_step": step, "sim_time_s": step * dt,
                "wall_s": thermo[step]["CPU"] + setup_s, "phi": st["phi"], "z_overlap": st["z"],
                "n_in_slab": st["n_in_slab"], "ke_fraction": st["ke"] / ref_energy})
    return out


def mean_sd(xs):
    return statistics.mean(xs), (statistics.stdev(xs) if len(xs) > 1 else float("nan"))


def compare(name, a, b, predicted):
    """Within the seed scatter: |mean_a - mean_b| <= 2 sqrt(s_a^2/n_a + s_b^2/n_b), each code's s the
    larger of its sample sd over seeds and the seed scatter adhpack predicts from the slab's count
    (phi_count_error, z_count_error; with two seeds a sample sd alone is a poor estimate)."""
    ma, sa = mean_sd(a)
    mb, sb = mean_sd(b)
    sa = max(sa if sa == sa else 0.0, predicted)
    sb = max(sb if sb == sb else 0.0, predicted)
    se = math.sqrt(sa * sa / len(a) + sb * sb / len(b))
    diff = ma - mb
    return {"quantity": name, "adhpack_mean": ma, "lammps_mean": mb, "difference": diff, "combined_se": se,
            "within": abs(diff) <= 2.0 * se}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--adhpackd", default=os.path.join(sbs.ROOT, "build/server/adhpackd"))
    ap.add_argument("--lmp", default="lmp")
    ap.add_argument("--h5dump", default="h5dump")
    ap.add_argument("--seeds", default="9623,17")
    ap.add_argument("--count", type=int, default=1000)
    ap.add_argument("--run-factor", type=float, default=1.3, help="LAMMPS runs this x adhpack's simulated time")
    ap.add_argument("--workdir")
    ap.add_argument("--json")
    args = ap.parse_args()
    workdir = args.workdir or tempfile.mkdtemp(prefix="adh_inlet_bench_")
    os.makedirs(workdir, exist_ok=True)
    seeds = [int(s) for s in args.seeds.split(",")]
    print(f"work folder: {workdir}; lmp: {sbs.lmp_version(args.lmp)}; load average at the start: {' '.join(uptime())}",
          flush=True)
    rows = []
    try:
        for seed in seeds:
            t0 = time.time()
            a = run_adhpack(args, seed, workdir)
            print(f"seed {seed}: adhpack {a['wall_s']:.1f} s ({a['settled_by']}, {a['steps']} steps, "
                  f"{a['coasted_steps']} coasted), phi {a['phi']:.4f}, Z {a['z_bonded']:.3f}; load {' '.join(a['load_after'])}",
                  flush=True)
            b = run_lammps(args, a, workdir)
            print(f"seed {seed}: LAMMPS {'settled at step ' + str(b.get('settle_step')) if b['settled'] else 'NOT settled'}, "
                  f"{b.get('wall_s', float('nan')):.1f} s to it ({b['process_wall_s']:.1f} s in all), phi {b['phi']:.4f}, "
                  f"Z {b['z_overlap']:.3f}; load {' '.join(b['load_after'])}; {time.time() - t0:.0f} s for the seed",
                  flush=True)
            rows.append((a, b))
    except sbs.BenchError as e:
        sbs.fail(str(e))
    print()
    print("| seed | code | wall to a settled bed [s] | CPU/wall | steps | simulated [s] | settled by | phi | Z (overlap) | Z (own) | load before / after |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for a, b in rows:
        print(f"| {a['seed']} | adhpack | {a['wall_s']:.1f} | {a['cpu_s'] / a['wall_s']:.2f} | {a['steps']} "
              f"({a['coasted_steps']} coasted) | {a['sim_time_s']:.4g} | {a['settled_by']} | {a['phi']:.4f} | "
              f"{a['z_overlap']:.3f} | {a['z_bonded']:.3f} (bonded) | {' '.join(a['load_before'])} / {' '.join(a['load_after'])} |")
        if b["settled"]:
            print(f"| {b['seed']} | LAMMPS | {b['wall_s']:.1f} | {b['cpu_s'] / b['process_wall_s']:.2f} | {b['settle_step']} | "
                  f"{b['sim_time_s']:.4g} | structure rule on the dumps | {b['phi']:.4f} | {b['z_overlap']:.3f} | - | "
                  f"{' '.join(b['load_before'])} / {' '.join(b['load_after'])} |")
        else:
            print(f"| {b['seed']} | LAMMPS | not settled in {b['steps_run']} steps | | | | | {b['phi']:.4f} | {b['z_overlap']:.3f} | | |")
    settled = [(a, b) for a, b in rows if b["settled"]]
    summary = {"rows": [({k: v for k, v in a.items() if not k.startswith("_")}, b) for a, b in rows],
               "workdir": workdir}
    if settled:
        ratios = [b["wall_s"] / a["wall_s"] for a, b in settled]
        print()
        print("LAMMPS / adhpack wall time to a settled bed, per seed: " + ", ".join(f"{x:.2f}x" for x in ratios) +
              f"; median {statistics.median(ratios):.2f}x (issue 34 asks >= 10x: "
              f"{'met' if min(ratios) >= 10 else 'NOT met'})")
        pe = max(a["phi_count_error"] or 0.0 for a, _ in rows)
        ze = max(a["z_count_error"] or 0.0 for a, _ in rows)
        tests = [compare("phi", [a["phi"] for a, _ in rows], [b["phi"] for _, b in settled], pe),
                 compare("Z (overlap > 0, both)", [a["z_overlap"] for a, _ in rows], [b["z_overlap"] for _, b in settled], ze)]
        for t in tests:
            print(f"{t['quantity']}: adhpack {t['adhpack_mean']:.4f}, LAMMPS {t['lammps_mean']:.4f}, difference "
                  f"{t['difference']:+.4f}, 2 x combined standard error {2 * t['combined_se']:.4f}: "
                  f"{'within' if t['within'] else 'OUTSIDE'} the seed scatter")
        summary.update({"ratios": ratios, "tests": tests})
    print(f"load average at the end: {' '.join(uptime())}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(summary, f, indent=1, default=lambda o: sorted(o) if isinstance(o, set) else str(o))


if __name__ == "__main__":
    main()
