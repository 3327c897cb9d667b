#!/usr/bin/env python3
"""The DMT normal force (docs/physics.md (2.11)) against LAMMPS's `pair granular ... dmt` on a head-on
collision of two equal spheres: restitution and contact time, at several impact speeds, the same
material, damping and time step on both sides. Only the normal force and its damping act (sliding,
twisting and rolling off; head-on, none of them would load).

  python3 tests/bench/lammps/dmt_collision.py [--adhpackd build/server/adhpackd] [--lmp lmp]
                                             [--write tests/bench/lammps/dmt_collision_reference.json]

adhpack side: `adhpackd run` of the collision scene (model.normal "dmt"), which reports `restitution`
and `contact_time_s` (contact times interpolated to the crossings of touching). LAMMPS side: units si,
two spheres created at the same separation and speed, `pair_coeff * * dmt E cor nu gamma damping tsuji
tangential linear_nohistory 0 0` with γ = w/2 (LAMMPS's DMT pull-off is 4πγR) and the Tsuji input
chosen so that LAMMPS's η_N = α √(m* k_N) equals adhpack's α(e) √(2 m* k_N) (as side_by_side.py does
for JKR); the centre distance and relative speed printed every step, the contact time interpolated to
the crossings of d = 2 r_p the same way. With --write the LAMMPS figures are stored for the ctest
(tests/physics/validation, `Dmt.HeadOnCollisionMatchesLammps`), which compares adhpack to them within
1 % without needing LAMMPS. Python 3 standard library only.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import side_by_side  # noqa: E402 (the same folder): the Tsuji mapping and the schema's defaults

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
SPEEDS_M_S = (0.4, 0.7, 1.0, 2.0)  # relative impact speeds, above the damped sticking speed of the material
MATERIAL = {"radius_um": 1.0, "youngs_modulus_Pa": 1e10, "work_of_adhesion_mJ_m2": 30.0, "restitution": 0.5}

DECK = """units si
atom_style sphere
atom_modify map array
dimension 3
boundary f f f
newton on
comm_modify vel yes
region box block {lo} {hi} {lo} {hi} {lo} {hi}
create_box 1 box
create_atoms 1 single {x1} 0 0
create_atoms 1 single {x2} 0 0
set atom 1 diameter {d} density {rho} vx {v1}
set atom 2 diameter {d} density {rho} vx {v2}
pair_style granular
pair_coeff * * dmt {E} {cor} {nu} {gamma} damping tsuji tangential linear_nohistory 0.0 0.0
neighbor {skin} bin
neigh_modify delay 0 every 1 check yes
fix integrate all nve/sphere
timestep {dt}
variable sep equal x[2]-x[1]
variable vrel equal vx[2]-vx[1]
fix out all print 1 "${{sep}} ${{vrel}}" file trace.txt screen no
thermo 0
run {steps}
"""


def adhpack_collision(adhpackd, speed, workdir):
    spec = {"scene": "collision", "particles": {"radius_um": MATERIAL["radius_um"]},
            "material": {k: v for k, v in MATERIAL.items() if k != "radius_um"},
            "model": {"normal": "dmt", "sliding": False, "twisting": False, "rolling": False, "gravity": False},
            "collision": {"velocity_m_s": speed}}
    path = os.path.join(workdir, f"adhpack_{speed:g}.json")
    with open(path, "w") as f:
        json.dump(spec, f)
    out = subprocess.run([adhpackd, "run", path], capture_output=True, text=True)
    try:
        res = json.loads(out.stdout)
    except json.JSONDecodeError:
        raise SystemExit(f"adhpackd failed at {speed} m/s:\n{out.stdout[-2000:]}{out.stderr[-2000:]}")
    if "restitution" not in res:
        raise SystemExit(f"adhpackd failed at {speed} m/s: {res.get('error', res)}")
    return res


def lammps_collision(lmp, speed, res, workdir):
    mat = side_by_side.material_of({"particles": {"radius_um": MATERIAL["radius_um"]},
                                    "material": {k: v for k, v in MATERIAL.items() if k != "radius_um"}})
    r, dt = mat["radius_m"], res["time_step_s"]
    gap = 10.0 * speed * dt  # the collision scene's ten steps of free approach
    cor = side_by_side.restitution_for_alpha(math.sqrt(side_by_side.TSUJI_MASS_STIFFNESS_FACTOR) *
                                             side_by_side.tsuji_alpha(mat["e"]))
    steps = int(3 * (gap / speed + 4.0 * res["contact_time_s"]) / dt) + 50
    sub = os.path.join(workdir, f"lammps_{speed:g}")
    os.makedirs(sub, exist_ok=True)
    deck = DECK.format(lo=-10 * r, hi=10 * r, x1=-r - 0.5 * gap, x2=r + 0.5 * gap, d=2 * r, rho=mat["density"],
                       v1=0.5 * speed, v2=-0.5 * speed, E=mat["E"], cor=cor, nu=mat["nu"], gamma=0.5 * mat["w"],
                       skin=0.2 * r, dt=dt, steps=steps)
    with open(os.path.join(sub, "collision.lmp"), "w") as f:
        f.write(deck)
    out = subprocess.run([lmp, "-in", "collision.lmp", "-log", "log.lammps", "-screen", "none"], cwd=sub,
                         capture_output=True, text=True)
    if out.returncode:
        raise SystemExit(f"lmp failed at {speed} m/s:\n{out.stdout[-2000:]}{out.stderr[-2000:]}")
    rows = [tuple(map(float, line.split())) for line in open(os.path.join(sub, "trace.txt")) if line[:1] not in "#"]
    touch = 2.0 * r
    t_in = t_out = None
    for k in range(1, len(rows)):
        (d0, _), (d1, _) = rows[k - 1], rows[k]
        if t_in is None and d0 >= touch > d1:
            t_in = (k - 1 + (d0 - touch) / (d0 - d1)) * dt
        elif t_in is not None and d0 <= touch < d1:
            t_out = (k - 1 + (touch - d0) / (d1 - d0)) * dt
            break
    if t_out is None:
        return {"speed_m_s": speed, "stuck": True, "restitution": 0.0, "contact_time_s": None}
    return {"speed_m_s": speed, "stuck": False, "restitution": rows[-1][1] / speed, "contact_time_s": t_out - t_in}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--adhpackd", default=os.path.join(ROOT, "build", "server", "adhpackd"))
    ap.add_argument("--lmp", default="lmp")
    ap.add_argument("--write", help="store the LAMMPS figures here for the ctest")
    a = ap.parse_args()
    work = tempfile.mkdtemp(prefix="adh_dmt_")
    print(f"| U (m/s) | e adhpack | e LAMMPS | Δe | contact time adhpack (ns) | LAMMPS (ns) | Δt/t |\n|---|---|---|---|---|---|---|")
    stored = []
    worst = 0.0
    for speed in SPEEDS_M_S:
        res = adhpack_collision(a.adhpackd, speed, work)
        lam = lammps_collision(a.lmp, speed, res, work)
        if res["stuck"] or lam["stuck"]:
            print(f"| {speed:g} | {'stuck' if res['stuck'] else res['restitution']} | {'stuck' if lam['stuck'] else lam['restitution']} | | | | |")
            continue
        de = res["restitution"] - lam["restitution"]
        dt_rel = res["contact_time_s"] / lam["contact_time_s"] - 1.0
        worst = max(worst, abs(de / lam["restitution"]), abs(dt_rel))
        print(f"| {speed:g} | {res['restitution']:.4f} | {lam['restitution']:.4f} | {de:+.4f} | "
              f"{res['contact_time_s'] * 1e9:.3f} | {lam['contact_time_s'] * 1e9:.3f} | {dt_rel:+.4f} |")
        stored.append(dict(lam, time_step_s=res["time_step_s"]))
    print(f"\nlargest relative difference (e or contact time): {worst:.2e}; material {MATERIAL}, work folder {work}")
    if a.write:
        with open(a.write, "w") as f:
            json.dump({"what": "LAMMPS pair granular dmt, head-on collision of two spheres (tests/bench/lammps/dmt_collision.py)",
                       "lammps": subprocess.run([a.lmp, "-h"], capture_output=True, text=True).stdout.splitlines()[1].strip()
                       if subprocess.run([a.lmp, "-h"], capture_output=True, text=True).stdout else "",
                       "material": MATERIAL, "runs": stored}, f, indent=1)
            f.write("\n")
        print(f"wrote {a.write}")
    return 0 if worst <= 0.01 else 1


if __name__ == "__main__":
    sys.exit(main())
