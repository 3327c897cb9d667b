#!/usr/bin/env python3
"""LAMMPS side-by-side speed benchmark (issue 8).

The same 1000-sphere adhesive deposition (all contact roles, Ad = 1, no gravity, standard fidelity)
run in adhpack and in LAMMPS (`pair_style granular`, Debian `lmp`, 29 Sep 2021) with the same initial
positions, the same reduced material, the same time step and the same number of steps, one core each,
one after the other. Prints the throughput of both, their ratio, contact counts at the end of the
window in both, and the machine.

  python3 tests/bench/lammps/side_by_side.py [--adhpackd PATH] [--lmp PATH] [--window-factor F]
                                             [--count N] [--repeat K] [--workdir DIR] [--json FILE]

Steps: (a) a one-step adhpack run with --snapshot gives the initial column (read with h5dump);
(b) the adhpack deposition over the window T = F x the fall time of the column, --threads 1;
(c) a LAMMPS data file from (a) and a deck from deposition.lmp.in with the converted coefficients;
(d) `lmp -in deck` for the steps adhpack ran; (e) the table. Before (b), a one-impact check of
the coefficient mapping (adhpack's collision scene against the same LAMMPS coefficients). Units and
the remaining model differences: README.md beside this file. Python 3 standard library only.
"""
import argparse
import json
import math
import os
import platform
import re
import resource
import shutil
import struct
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
SCHEMA = os.path.join(ROOT, "schemas", "v1", "job_spec.schema.json")
SCENE = os.path.join(HERE, "scene.json")
TEMPLATE = os.path.join(HERE, "deposition.lmp.in")

# With the length unit r_p / S, fix wall/gran's faulty JKR pull-off distance equals
# the correct one. S = x^-3 where x^2 - (4/3) sqrt(x) = 1/3.
S = 0.38230854937939246
TSUJI = (1.2728, -4.2783, 11.087, -22.348, 27.467, -18.022, 4.8218)
TSUJI_MASS_STIFFNESS_FACTOR = 2.0  # adhpack: eta_N = alpha sqrt(2 m* k_N) (docs/physics-notes.md)
LOOP_RE = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")


class BenchError(Exception):
    pass


def fail(msg):
    print(f"side_by_side.py: FAILED: {msg}", file=sys.stderr)
    sys.exit(1)


def tail(text, n=25):
    return "\n".join(text.strip().splitlines()[-n:])


def child_cpu_s():
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def run_cmd(cmd, what, cwd=None, env=None):
    """Runs cmd; returns (stdout, process wall s, process CPU s). Raises BenchError on failure."""
    cpu0, t0 = child_cpu_s(), time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, env=env)
    except OSError as e:
        raise BenchError(f"{what}: cannot start {cmd[0]}: {e}")
    wall, cpu = time.perf_counter() - t0, child_cpu_s() - cpu0
    if p.returncode != 0:
        raise BenchError(f"{what} exited with status {p.returncode}: {' '.join(cmd)}\n"
                         f"--- stdout (tail) ---\n{tail(p.stdout)}\n--- stderr (tail) ---\n{tail(p.stderr)}")
    return p.stdout, wall, cpu


# ---------------------------------------------------------------- adhpack side


def schema_defaults():
    with open(SCHEMA) as f:
        schema = json.load(f)
    out = {}
    for group in ("particles", "material"):
        props = schema["properties"][group]["properties"]
        out[group] = {k: v["default"] for k, v in props.items() if "default" in v}
    return out


def material_of(spec):
    """SI material of the spec: the schema's defaults overridden by the spec."""
    d = schema_defaults()
    part = {**d["particles"], **spec.get("particles", {})}
    mat = {**d["material"], **spec.get("material", {})}
    return {
        "radius_m": part["radius_um"] * 1e-6,
        "density": part["density_kg_m3"],
        "E": mat["youngs_modulus_Pa"],
        "nu": mat["poisson_ratio"],
        "w": mat["work_of_adhesion_mJ_m2"] * 1e-3,
        "mu": mat["friction_coefficient"],
        "theta": mat["critical_rolling_angle_rad"],
        "e": mat["restitution"],
        "rolling_damping": mat["rolling_damping"],
    }


def run_adhpack(adhpackd, spec, workdir, name, threads=1,
                need=("steps", "time_step_s", "wall_time_s", "particle_steps_per_s")):
    path = os.path.join(workdir, f"{name}.json")
    with open(path, "w") as f:
        json.dump(spec, f, indent=1)
    h5 = os.path.join(workdir, f"{name}.h5")
    out, wall, cpu = run_cmd([adhpackd, "run", path, "--snapshot", h5, "--threads", str(threads)], f"adhpackd ({name})")
    try:
        res = json.loads(out)
    except json.JSONDecodeError:
        raise BenchError(f"adhpackd ({name}) did not print a JSON result:\n{tail(out)}")
    if res.get("status") in ("failed", "cancelled") or "error" in res:
        raise BenchError(f"adhpackd ({name}) run failed: {res.get('error', res.get('status'))}")
    for key in need:
        if key not in res:
            raise BenchError(f"adhpackd ({name}) result has no '{key}'")
    with open(os.path.join(workdir, f"{name}.result.json"), "w") as f:
        f.write(out)
    res["_process_wall_s"], res["_process_cpu_s"] = wall, cpu
    return res, h5


def h5_array(h5dump, h5, dataset, fmt, width, workdir):
    """A dataset as a list of rows of `width` values, via `h5dump -b LE` (raw little-endian)."""
    binpath = os.path.join(workdir, "h5dump.bin")
    if os.path.exists(binpath):
        os.remove(binpath)
    run_cmd([h5dump, "-d", dataset, "-b", "LE", "-o", binpath, h5], f"h5dump {dataset}")
    with open(binpath, "rb") as f:
        raw = f.read()
    size = struct.calcsize("<" + fmt)
    n = len(raw) // size
    vals = struct.unpack(f"<{n}{fmt}", raw[: n * size])
    return [vals[i:i + width] for i in range(0, n, width)]


def read_snapshot(h5dump, h5, workdir):
    pos = h5_array(h5dump, h5, "/particles/all/position/value", "d", 3, workdir)
    vel = h5_array(h5dump, h5, "/particles/all/velocity/value", "d", 3, workdir)
    rad = [r[0] for r in h5_array(h5dump, h5, "/particles/all/radius", "d", 1, workdir)]
    edges = [e[0] for e in h5_array(h5dump, h5, "/particles/all/box/edges", "d", 1, workdir)]
    contacts = h5_array(h5dump, h5, "/connectivity/contacts", "I", 2, workdir)
    if not pos or len(pos) != len(rad):
        raise BenchError(f"{h5}: could not read positions/radii ({len(pos)} positions, {len(rad)} radii)")
    return {"pos": pos, "vel": vel, "radius": rad, "edges": edges, "contacts": contacts}


# ---------------------------------------------------------------- the model in LAMMPS units


def tsuji_alpha(e):
    return max(0.0, sum(c * e ** k for k, c in enumerate(TSUJI)))


def restitution_for_alpha(target):
    """e' with alpha(e') = target (alpha falls monotonically on [0, 1])."""
    lo, hi = 0.0, 1.0
    if not (tsuji_alpha(hi) <= target <= tsuji_alpha(lo)):
        raise BenchError(f"no restitution in [0, 1] gives Tsuji alpha = {target}")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if tsuji_alpha(mid) > target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def derive(mat, res):
    """adhpack's coefficients (SI) and their LAMMPS lj values. Cross-checked against the result."""
    model = res["model"]
    lam = model["fidelity"]["stiffness_reduction"]
    r, nu = mat["radius_m"], mat["nu"]
    m = mat["density"] * 4.0 / 3.0 * math.pi * r ** 3
    u0 = res["velocity_m_s"]
    E_r = lam * mat["E"]
    w_r = mat["w"] * lam ** 0.4                          # docs/physics.md (7)
    gamma_r = 0.5 * w_r                                  # LAMMPS jkr takes gamma = w/2
    E_star = E_r / (2.0 * (1.0 - nu * nu))               # docs/physics.md (1), equal spheres (and the floor)
    G_r = E_r / (2.0 * (1.0 + nu))
    G_star = G_r / (2.0 * (2.0 - nu))
    alpha = tsuji_alpha(mat["e"])

    def pair(R, m_eff):
        fc_orig = 1.5 * math.pi * mat["w"] * R           # limits keep the original F_C, docs/physics.md (7)
        fc_red = 1.5 * math.pi * w_r * R
        a0 = (9.0 * math.pi * gamma_r * R * R / E_star) ** (1.0 / 3.0)
        delta_c = a0 * a0 / (2.0 * 6.0 ** (1.0 / 3.0) * R)
        eta0 = alpha * math.sqrt(TSUJI_MASS_STIFFNESS_FACTOR * m_eff * 4.0 / 3.0 * E_star * a0)
        return {"R": R, "m_eff": m_eff, "fc_orig": fc_orig, "fc_red": fc_red, "a0": a0, "delta_c": delta_c,
                "eta_N_a0": eta0,
                "k_roll": 4.0 * fc_orig / R,             # M = k_R xi, k_R = 4 F_C at a = a0; LAMMPS M = R k_roll xi
                "gamma_roll": mat["rolling_damping"] * eta0}  # eta_R = f eta_N R; LAMMPS M = R gamma_roll v_L

    sp = pair(r / 2.0, m / 2.0)
    fl = pair(r, m)
    # cross-check against what adhpack says it used
    checks = [("pull_off_force_N", sp["fc_orig"]), ("contact_pull_off_force_N", sp["fc_red"]),
              ("zero_load_radius_m", sp["a0"]), ("critical_overlap_m", sp["delta_c"]), ("damping_alpha", alpha)]
    for key, mine in checks:
        theirs = model.get(key)
        if theirs is None or abs(mine - theirs) > 1e-9 * abs(theirs):
            raise BenchError(f"derived {key} = {mine!r} but adhpack reports {theirs!r}: the material mapping is off")
    if not model["roles"].get("rolling") or not model["roles"].get("adhesion"):
        raise BenchError(f"the benchmark needs every role on; adhpack ran {model['roles']}")

    lu = r / S                  # length unit
    mu_ = m                     # mass unit
    eu = m * u0 * u0            # energy unit
    tu = lu * math.sqrt(mu_ / eu)  # time unit = lu / U0
    pressure = lu ** 3 / eu     # SI Pa -> lj
    limit_ratio = sp["fc_orig"] / sp["fc_red"]  # = lambda^-0.4, the same for the floor
    lj = {
        "E": E_r * pressure,
        "E_wall": E_r / (1.0 + nu) * pressure,
        "nu": nu,
        "gamma": gamma_r * lu ** 2 / eu,
        "cor": restitution_for_alpha(math.sqrt(TSUJI_MASS_STIFFNESS_FACTOR) * alpha),
        "kt": 8.0 * G_star * pressure,
        "mu_t": mat["mu"] * limit_ratio,
        "kroll": sp["k_roll"] * lu ** 2 / eu,
        "groll_pair": sp["gamma_roll"] * tu / mu_,
        "groll_wall": fl["gamma_roll"] * tu / mu_,
        "muroll": 2.0 * mat["theta"] * limit_ratio,
        "dt": res["time_step_s"] / tu,
        "skin": 0.2 * r / lu,
        "lid": res["lid_height_m"] / lu,
    }
    if abs(fl["k_roll"] - sp["k_roll"]) > 1e-12 * sp["k_roll"]:
        raise BenchError("sphere-floor and sphere-sphere rolling stiffness differ; the deck uses one kroll")
    return {"lambda": lam, "density": mat["density"], "mass_kg": m, "u0": u0, "E_r": E_r, "w_r": w_r, "gamma_r": gamma_r, "E_star": E_star,
            "G_star": G_star, "alpha": alpha, "sphere": sp, "floor": fl, "limit_ratio": limit_ratio,
            "units": {"length_m": lu, "mass_kg": mu_, "energy_J": eu, "time_s": tu}, "lj": lj}


# ---------------------------------------------------------------- LAMMPS side


def write_data(path, d, pos_m, vel_m_s, radius_m, edges_m):
    """LAMMPS data file (atom_style sphere) in lj units: positions, diameters, densities giving
    each sphere its mass in the mass unit, and velocities (no spin)."""
    lu = d["units"]["length_m"]
    vu = lu / d["units"]["time_s"]
    mu_ = d["units"]["mass_kg"]
    L, Ly = edges_m[0] / lu, edges_m[1] / lu
    zhi = d["lj"]["lid"] + 2.0 * radius_m[0] / lu
    lines = ["LAMMPS data file: adhpack issue 8 benchmark (lj units, see tests/bench/lammps/README.md)", "",
             f"{len(pos_m)} atoms", "1 atom types", "",
             f"0.0 {L:.17g} xlo xhi", f"0.0 {Ly:.17g} ylo yhi", f"{-2.0 * radius_m[0] / lu:.17g} {zhi:.17g} zlo zhi", "",
             "Atoms # sphere", ""]
    for i, (p, rad) in enumerate(zip(pos_m, radius_m), start=1):
        r_lj = rad / lu
        mass = d["density"] * 4.0 / 3.0 * math.pi * rad ** 3 / mu_
        density = mass / (4.0 / 3.0 * math.pi * r_lj ** 3)
        x, y, z = (p[0] / lu) % L, (p[1] / lu) % Ly, p[2] / lu
        lines.append(f"{i} 1 {2.0 * r_lj:.17g} {density:.17g} {x:.17g} {y:.17g} {z:.17g}")
    lines += ["", "Velocities", ""]
    for i, v in enumerate(vel_m_s, start=1):
        lines.append(f"{i} {v[0] / vu:.17g} {v[1] / vu:.17g} {v[2] / vu:.17g} 0 0 0")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def write_deck(path, values):
    with open(TEMPLATE) as f:
        body = f.read()
    head = ["# Generated by tests/bench/lammps/side_by_side.py from deposition.lmp.in."]
    for k, v in values.items():
        head.append(f"variable {k} index {v:.17g}" if isinstance(v, float) else f"variable {k} index {v}")
    used = set(re.findall(r"\$\{(\w+)\}", body))
    missing = used - set(values)
    if missing:
        raise BenchError(f"deck template uses variables the script does not set: {sorted(missing)}")
    with open(path, "w") as f:
        f.write("\n".join(head) + "\n\n" + body)


def run_lammps(lmp, deck, workdir):
    log = os.path.join(workdir, "log.lammps")
    env = dict(os.environ, OMP_NUM_THREADS="1")
    out, wall, cpu = run_cmd([lmp, "-nocite", "-in", deck, "-log", log], "lmp", cwd=workdir, env=env)
    text = open(log).read() if os.path.exists(log) else out
    m = LOOP_RE.search(text)
    if not m:
        raise BenchError(f"lmp finished but printed no 'Loop time' line:\n{tail(text)}")
    if re.search(r"^ERROR", text, re.M):
        raise BenchError(f"lmp log has an ERROR:\n{tail(text)}")
    loop_s, procs, steps, atoms = float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))
    thermo = parse_thermo(text)
    return {"loop_s": loop_s, "procs": procs, "steps": steps, "atoms": atoms,
            "particle_steps_per_s": steps * atoms / loop_s, "process_wall_s": wall, "process_cpu_s": cpu, "thermo": thermo,
            "warnings": [ln for ln in text.splitlines() if ln.startswith("WARNING")]}


def parse_thermo(text):
    rows, cols = [], None
    for ln in text.splitlines():
        parts = ln.split()
        if parts[:2] == ["Step", "Time"]:
            cols = parts
            continue
        if cols and len(parts) == len(cols):
            try:
                rows.append(dict(zip(cols, (float(p) for p in parts))))
            except ValueError:
                cols = None
        elif cols and ln.startswith("Loop time"):
            cols = None
    return rows


def read_dump_last(path):
    """The last frame of a `dump custom` text file: list of dicts keyed by column name."""
    with open(path) as f:
        lines = f.read().splitlines()
    starts = [i for i, ln in enumerate(lines) if ln.startswith("ITEM: TIMESTEP")]
    if not starts:
        raise BenchError(f"{path}: no frame")
    s = starts[-1]
    step = int(lines[s + 1])
    n = int(lines[s + 3])
    hdr = next(i for i in range(s, len(lines)) if lines[i].startswith("ITEM: ATOMS"))
    cols = lines[hdr].split()[2:]
    atoms = [dict(zip(cols, map(float, lines[hdr + 1 + k].split()))) for k in range(n)]
    return step, atoms


def collision_check(args, scene, d, edges_m, workdir):
    """The mapping on one impact at U0: adhpack's collision scene against the same LAMMPS deck
    (one sphere onto the floor; two spheres head-on at relative speed U0). Returns rows of
    (case, e adhpack, e LAMMPS, adhpack stuck, LAMMPS stuck)."""
    r = scene["particles"]["radius_um"] * 1e-6
    u0 = d["u0"]
    L = edges_m[0]
    gap = 1e-3 * r
    rows = []
    for target in ("floor", "sphere"):
        spec = {"scene": "collision", "particles": dict(scene["particles"]),
                "collision": {"velocity_m_s": u0, "target": target},
                "model": dict(scene.get("model", {})), "fidelity": dict(scene.get("fidelity", {}))}
        spec["particles"].pop("count", None)
        if "material" in scene:
            spec["material"] = scene["material"]
        res, _ = run_adhpack(args.adhpackd, spec, workdir, f"adhpack_collision_{target}",
                             need=("steps", "time_step_s", "restitution"))
        sub = os.path.join(workdir, f"collision_{target}")
        os.makedirs(sub, exist_ok=True)
        if target == "floor":
            pos, vel = [(0.5 * L, 0.5 * L, r + gap)], [(0.0, 0.0, -u0)]
        else:
            pos = [(0.5 * L - r - 0.5 * gap, 0.5 * L, 10.0 * r), (0.5 * L + r + 0.5 * gap, 0.5 * L, 10.0 * r)]
            vel = [(0.5 * u0, 0.0, 0.0), (-0.5 * u0, 0.0, 0.0)]
        write_data(os.path.join(sub, "collision.data"), d, pos, vel, [r] * len(pos), edges_m)
        steps = max(1000, 3 * int(res["steps"]))
        values = dict(d["lj"])
        values.update({"dt": res["time_step_s"] / d["units"]["time_s"], "datafile": "collision.data",
                       "dumpfile": "final.dump", "nsteps": steps, "thermo_every": steps})
        write_deck(os.path.join(sub, "collision.lmp"), values)
        run_lammps(args.lmp, os.path.join(sub, "collision.lmp"), sub)
        _, atoms = read_dump_last(os.path.join(sub, "final.dump"))
        vu = d["units"]["length_m"] / d["units"]["time_s"]
        if target == "floor":
            e_l = atoms[0]["vz"] * vu / u0
            stuck_l = atoms[0]["z"] * d["units"]["length_m"] < r + d["sphere"]["delta_c"] * 2
        else:
            e_l = (atoms[1]["vx"] - atoms[0]["vx"]) * vu / u0
            stuck_l = (atoms[1]["x"] - atoms[0]["x"]) * d["units"]["length_m"] < 2 * r + d["sphere"]["delta_c"]
        rows.append((target, res.get("restitution", float("nan")), e_l, bool(res.get("stuck")), stuck_l))
    return rows


# ---------------------------------------------------------------- the same contact count for both


def pair_contacts(pos, radius, Lx, Ly, extra=0.0):
    """Pairs with centre distance < r_i + r_j + extra (periodic x, y), by a cell list."""
    rmax = max(radius)
    cell = 2.0 * rmax + extra
    nx, ny = max(1, int(Lx // cell)), max(1, int(Ly // cell))
    cx, cy = Lx / nx, Ly / ny
    grid = {}
    for i, (x, y, z) in enumerate(pos):
        key = (int((x % Lx) // cx) % nx, int((y % Ly) // cy) % ny, int(math.floor(z / cell)))
        grid.setdefault(key, []).append(i)
    pairs = []
    for (gx, gy, gz), members in grid.items():
        neigh = set()
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    neigh.add(((gx + dx) % nx, (gy + dy) % ny, gz + dz))
        cand = [j for k in neigh for j in grid.get(k, ())]
        for i in members:
            xi, yi, zi = pos[i]
            for j in cand:
                if j <= i:
                    continue
                ddx = xi - pos[j][0]
                ddy = yi - pos[j][1]
                ddx -= Lx * round(ddx / Lx)
                ddy -= Ly * round(ddy / Ly)
                ddz = zi - pos[j][2]
                lim = radius[i] + radius[j] + extra
                if ddx * ddx + ddy * ddy + ddz * ddz < lim * lim:
                    pairs.append((i, j))
    return pairs


def bed_stats(pos, radius, Lx, Ly, vel, r, u0):
    """Geometric contacts (overlap > 0) and the bed, the same way for both codes (SI input)."""
    n = len(pos)
    pairs = pair_contacts(pos, radius, Lx, Ly)
    per = [0] * n
    for i, j in pairs:
        per[i] += 1
        per[j] += 1
    floor = sum(1 for p in pos if p[2] < r)
    zs = sorted(p[2] for p in pos)
    top = zs[min(n - 1, int(math.ceil(0.95 * n)) - 1)]
    lo, hi = 5.0 * r, top - 5.0 * r
    slab = [i for i, p in enumerate(pos) if lo <= p[2] <= hi]
    z_slab = sum(per[i] for i in slab) / len(slab) if slab else float("nan")
    moving = sum(1 for v in vel if v[0] ** 2 + v[1] ** 2 + v[2] ** 2 > (0.01 * u0) ** 2)
    above = sum(1 for p in pos if p[2] > top + 2.0 * r)
    free = sum(1 for i in range(n) if per[i] == 0 and pos[i][2] >= r)  # touching nothing, not on the floor
    return {"pair_contacts": len(pairs), "floor_contacts": floor, "z_all": 2.0 * len(pairs) / n,
            "z_slab": z_slab, "n_slab": len(slab), "bed_top_r": top / r, "z_max_r": zs[-1] / r,
            "moving": moving, "above": above, "free": free}


# ---------------------------------------------------------------- report


def machine():
    model = "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for ln in f:
                if ln.startswith("model name"):
                    model = ln.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        nproc = subprocess.run(["nproc"], capture_output=True, text=True).stdout.strip()
    except OSError:
        nproc = str(os.cpu_count())
    try:
        load = open("/proc/loadavg").read().split()[:3]
    except OSError:
        load = []
    return {"nproc": nproc, "cpu": model, "os": platform.platform(), "loadavg": " ".join(load)}


def lmp_version(lmp):
    try:
        out = subprocess.run([lmp, "-h"], capture_output=True, text=True).stdout
    except OSError:
        return "unknown"
    for ln in out.splitlines():
        if "Large-scale" in ln:
            return ln.split(" - ", 1)[-1].strip()
    return "unknown"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--adhpackd", default=os.path.join(ROOT, "build", "server", "adhpackd"),
                    help="adhpackd binary (default: build/server/adhpackd under the repository root)")
    ap.add_argument("--lmp", default=shutil.which("lmp") or "/usr/bin/lmp", help="LAMMPS binary (default: lmp on PATH)")
    ap.add_argument("--h5dump", default=shutil.which("h5dump") or "/usr/bin/h5dump", help="h5dump binary")
    ap.add_argument("--window-factor", type=float, default=1.5,
                    help="window T = this x the fall time (2 r_p + column height) / U0 (default 1.5)")
    ap.add_argument("--count", type=int, default=None, help="number of spheres (default: scene.json's, 1000)")
    ap.add_argument("--workdir", default=None, help="where specs, snapshots, deck, data and logs go (default: a new temp dir)")
    ap.add_argument("--no-collision-check", action="store_true",
                    help="skip the one-impact check of the coefficient mapping (sphere-floor, sphere-sphere at U0)")
    ap.add_argument("--repeat", type=int, default=1,
                    help="time each code this many times, alternating (the ratio uses the medians, and the "
                         "ratio of each code's fastest run is printed beside it; default 1)")
    ap.add_argument("--json", default=None, help="also write the figures to this JSON file")
    args = ap.parse_args()

    for tool, what in ((args.adhpackd, "--adhpackd"), (args.lmp, "--lmp"), (args.h5dump, "--h5dump")):
        if not (os.path.isfile(tool) and os.access(tool, os.X_OK)):
            fail(f"{what} {tool} is not an executable file")
    workdir = os.path.abspath(args.workdir or tempfile.mkdtemp(prefix="adh-lammps-"))
    os.makedirs(workdir, exist_ok=True)
    with open(SCENE) as f:
        scene = json.load(f)
    if args.count:
        scene["particles"]["count"] = args.count

    try:
        report = bench(args, scene, workdir)
    except BenchError as e:
        fail(f"{e}\n(work folder: {workdir})")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(report, f, indent=1)


def median(xs):
    xs = sorted(xs)
    k = len(xs) // 2
    return xs[k] if len(xs) % 2 else 0.5 * (xs[k - 1] + xs[k])


def bench(args, scene, workdir):
    mat = material_of(scene)
    r = mat["radius_m"]
    n = scene["particles"]["count"]

    # (a) the initial column: one step, with a snapshot
    first = json.loads(json.dumps(scene))
    first["deposition"]["max_sim_time_s"] = 1e-12
    res0, h5_0 = run_adhpack(args.adhpackd, first, workdir, "adhpack_initial")
    if res0["steps"] != 1:
        raise BenchError(f"the one-step run made {res0['steps']} steps")
    snap0 = read_snapshot(args.h5dump, h5_0, workdir)
    u0 = res0["velocity_m_s"]
    dt = res0["time_step_s"]
    # The first step is force-free (non-overlapping column, base 2 r_p above the floor), so the
    # snapshot is the initial column moved by -U0 dt: undo that.
    for v in snap0["vel"]:
        if abs(v[0]) > 0 or abs(v[1]) > 0 or abs(v[2] + u0) > 1e-12 * u0:
            raise BenchError(f"the first step was not force-free (velocity {v} after one step)")
    z_shift = u0 * dt * res0["steps"]

    fall = (2.0 * r + res0["column_height_m"]) / u0
    window = args.window_factor * fall
    spec = json.loads(json.dumps(scene))
    spec["deposition"]["max_sim_time_s"] = window
    d = derive(mat, res0)
    checks = [] if args.no_collision_check else collision_check(args, scene, d, snap0["edges"], workdir)

    # (c) data file and deck (the step count is filled in once adhpack has run)
    write_data(os.path.join(workdir, "column.data"), d, [(p[0], p[1], p[2] + z_shift) for p in snap0["pos"]],
               [(0.0, 0.0, -u0)] * n, snap0["radius"], snap0["edges"])
    deck = os.path.join(workdir, "deposition.lmp")

    # (b) and (d), alternating, serially
    runs_a, runs_l = [], []
    for k in range(max(1, args.repeat)):
        print(f"adhpack: {n} spheres, window {window:.4g} s = {args.window_factor} x fall time {fall:.4g} s, "
              f"dt {dt:.4g} s -> about {int(math.ceil(window / dt))} steps (run {k + 1}) ...", flush=True)
        res, h5 = run_adhpack(args.adhpackd, spec, workdir, "adhpack_window", threads=1)
        if res["time_step_s"] != dt:
            raise BenchError("the time step of the window run differs from the one-step run")
        steps = int(res["steps"])
        if runs_a and steps != runs_a[0]["steps"]:
            raise BenchError("adhpack ran a different number of steps on a repeat")
        # loop wall time, as LAMMPS's Loop time (wall_time_s also counts setup, analysis, snapshot)
        res["_loop_s"] = steps * n / res["particle_steps_per_s"]
        runs_a.append(res)
        print(f"adhpack: {steps} steps in {res['_loop_s']:.2f} s (job {res['wall_time_s']:.2f} s)", flush=True)
        values = dict(d["lj"])
        values.update({"datafile": "column.data", "dumpfile": "final.dump", "nsteps": steps,
                       "thermo_every": max(1, min(10000, steps))})
        write_deck(deck, values)
        print(f"lammps:  {steps} steps (run {k + 1}) ...", flush=True)
        lm = run_lammps(args.lmp, deck, workdir)
        if lm["steps"] != steps or lm["atoms"] != n:
            raise BenchError(f"LAMMPS ran {lm['steps']} steps with {lm['atoms']} atoms, expected {steps} with {n}")
        if lm["procs"] != 1:
            raise BenchError(f"LAMMPS ran on {lm['procs']} procs, expected 1")
        runs_l.append(lm)
        print(f"lammps:  {lm['steps']} steps in {lm['loop_s']:.2f} s", flush=True)
    res, lm = runs_a[-1], runs_l[-1]
    snap = read_snapshot(args.h5dump, h5, workdir)
    dstep, atoms = read_dump_last(os.path.join(workdir, "final.dump"))
    if dstep != steps or len(atoms) != n:
        raise BenchError(f"final dump is step {dstep} with {len(atoms)} atoms, expected {steps} with {n}")

    # (e) physics sanity: the same geometric count in both, plus each code's own
    lu = d["units"]["length_m"]
    vu = lu / d["units"]["time_s"]
    Lx, Ly = snap["edges"][0], snap["edges"][1]
    st_a = bed_stats(snap["pos"], snap["radius"], Lx, Ly, snap["vel"], r, u0)
    pos_l = [(a["x"] * lu, a["y"] * lu, a["z"] * lu) for a in atoms]
    vel_l = [(a["vx"] * vu, a["vy"] * vu, a["vz"] * vu) for a in atoms]
    st_l = bed_stats(pos_l, [r] * n, Lx, Ly, vel_l, r, u0)
    own_a = len(snap["contacts"])                       # adhpack's bonded contacts (tensile ones too)
    own_l = sum(a["c_cn"] for a in atoms) / 2.0          # compute contact/atom (overlap >= 0, pairs only)
    ke_l = lm["thermo"][-1]["KinEng"] * d["units"]["energy_J"] if lm["thermo"] else float("nan")

    mach = machine()
    ps_a = median([x["particle_steps_per_s"] for x in runs_a])
    ps_l = median([x["particle_steps_per_s"] for x in runs_l])
    ratio = ps_a / ps_l
    # The fastest run of each code: on a shared host whose speed drifts between minutes (a LAMMPS
    # run is five adhpack runs long) the medians can pair a fast run of one code with a slow run of
    # the other; each code's fastest run is the nearest to the host at full speed.
    ratio_fastest = max(x["particle_steps_per_s"] for x in runs_a) / max(x["particle_steps_per_s"] for x in runs_l)
    print()
    print(f"Scene: {n} spheres r = {r * 1e6:g} um, Ad = {res['ad']:g} (U0 = {u0:.4g} m/s), box {Lx / r:g} r_p periodic x y, "
          f"floor + lid at {res['lid_height_m'] / r:.2f} r_p, no gravity, all roles, preset "
          f"{res['model']['fidelity']['preset']} (lambda = {d['lambda']:g}), single core")
    print(f"Window: {res['sim_time_s']:.4g} s simulated ({args.window_factor} x fall time {fall:.4g} s)")
    print()
    hdr = f"{'code':<24} {'steps':>8} {'dt [s]':>11} {'wall [s]':>9} {'p-steps/s':>11} {'CPU/wall':>9}"
    print(hdr)
    print("-" * len(hdr))
    for k, (a, l) in enumerate(zip(runs_a, runs_l)):
        tag = f" #{k + 1}" if len(runs_a) > 1 else ""
        print(f"{'adhpack (--threads 1)' + tag:<24} {steps:>8d} {dt:>11.4e} {a['_loop_s']:>9.2f} "
              f"{a['particle_steps_per_s']:>11.4g} {a['_process_cpu_s'] / a['_process_wall_s']:>9.2f}")
        print(f"{'LAMMPS (1 proc)' + tag:<24} {l['steps']:>8d} {dt:>11.4e} {l['loop_s']:>9.2f} "
              f"{l['particle_steps_per_s']:>11.4g} {l['process_cpu_s'] / l['process_wall_s']:>9.2f}")
    print(f"ratio adhpack / LAMMPS{' (medians)' if len(runs_a) > 1 else ''}: {ratio:.2f}x"
          + ("  (below 3x)" if ratio < 3.0 else ""))
    if len(runs_a) > 1:
        print(f"ratio of each code's fastest run: {ratio_fastest:.2f}x")
    print(f"(LAMMPS dt = {d['lj']['dt']:.6g} lj time units. wall = the time-stepping loop: steps x N / adhpack's particle_steps_per_s, LAMMPS's 'Loop time'; "
          f"CPU/wall = the whole process's CPU time over its wall time, below 1 when the core was shared)")
    print()
    print("End of the window (geometric counts from the final positions, overlap > 0; "
          "slab = 5 r_p above the floor to 5 r_p below the 95% top):")
    print(f"{'':<34} {'adhpack':>10} {'LAMMPS':>10}")
    rows = [("sphere-sphere contacts", st_a["pair_contacts"], st_l["pair_contacts"], "d"),
            ("  code's own count", own_a, own_l, "g"),
            ("floor contacts", st_a["floor_contacts"], st_l["floor_contacts"], "d"),
            ("mean coordination (all spheres)", st_a["z_all"], st_l["z_all"], ".3f"),
            ("Z in slab", st_a["z_slab"], st_l["z_slab"], ".3f"),
            ("spheres in slab", st_a["n_slab"], st_l["n_slab"], "d"),
            ("bed top (95% of centres) [r_p]", st_a["bed_top_r"], st_l["bed_top_r"], ".2f"),
            ("highest centre [r_p]", st_a["z_max_r"], st_l["z_max_r"], ".2f"),
            ("centres > 2 r_p above the top", st_a["above"], st_l["above"], "d"),
            ("spheres touching nothing", st_a["free"], st_l["free"], "d"),
            ("spheres faster than 1% of U0", st_a["moving"], st_l["moving"], "d"),
            ("kinetic energy [J]", res["kinetic_energy_J"], ke_l, ".3e")]
    for name, a, b, fmt in rows:
        print(f"{name:<34} {format(a, fmt):>10} {format(b, fmt):>10}")
    print(f"(initial kinetic energy {0.5 * n * d['mass_kg'] * u0 * u0:.3e} J; adhpack's own z_mean (bonded, slab) = "
          f"{res['z_mean'] if res.get('z_mean') is None else format(res['z_mean'], '.3f')}, n_rattlers = {res.get('n_rattlers')}, "
          f"lid reflections = {res.get('lid_reflections')}, settled = {res.get('settled')}; LAMMPS atoms at the end = {len(atoms)})")
    print("(code's own count: adhpack = bonded contacts in its history table, tensile ones included;"
          " LAMMPS = compute contact/atom, overlap >= 0)")
    if checks:
        print()
        print("Mapping check, one impact at U0 (adhpack collision scene vs the same LAMMPS coefficients):")
        print(f"{'':<34} {'adhpack':>10} {'LAMMPS':>10}")
        for target, e_a, e_l, st_a_, st_l_ in checks:
            print(f"{'restitution, sphere-' + target:<34} {e_a:>10.4f} {e_l:>10.4f}"
                  + ("" if st_a_ == st_l_ else f"   (stuck: adhpack {st_a_}, LAMMPS {st_l_})"))
    if lm["warnings"]:
        print("LAMMPS warnings: " + "; ".join(sorted(set(lm["warnings"]))))
    print()
    print(f"Machine: nproc = {mach['nproc']}, CPU = {mach['cpu']}, load average at the end = {mach['loadavg']}")
    print(f"adhpack {res.get('provenance', {}).get('code_version', '?')} ({args.adhpackd}); "
          f"LAMMPS {lmp_version(args.lmp)} ({args.lmp})")
    print(f"Work folder (deck, data, logs, snapshots): {workdir}")

    return {"scene": spec, "window_s": window, "fall_time_s": fall, "steps": steps, "time_step_s": dt,
            "adhpack": {"runs": [{"loop_s": x["_loop_s"], "wall_time_s": x["wall_time_s"],
                                  "particle_steps_per_s": x["particle_steps_per_s"],
                                  "process_cpu_s": x["_process_cpu_s"], "process_wall_s": x["_process_wall_s"]}
                                 for x in runs_a],
                        "z_mean": res.get("z_mean"), "stats": st_a, "own_contacts": own_a},
            "lammps": {"runs": [{"loop_s": x["loop_s"], "particle_steps_per_s": x["particle_steps_per_s"],
                                 "process_cpu_s": x["process_cpu_s"], "process_wall_s": x["process_wall_s"]}
                                for x in runs_l],
                       "stats": st_l, "own_contacts": own_l, "lj": d["lj"]},
            "collision_check": checks, "ratio": ratio, "ratio_fastest": ratio_fastest, "units": d["units"], "machine": mach, "workdir": workdir}


if __name__ == "__main__":
    main()
