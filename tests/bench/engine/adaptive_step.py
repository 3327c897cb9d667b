#!/usr/bin/env python3
"""What the adaptive time step saves on one scene: fixed and adaptive runs of the same inlet deposition,
interleaved seed by seed on one machine, with steps, wall time, phi and Z of each and the ratios.

  python3 tests/bench/engine/adaptive_step.py [--adhpackd build/server/adhpackd] [--count 80]
      [--radius-um 1] [--ad 10] [--box 5] [--preset draft] [--seeds 1,2,3] [--gravity]

Steps are the measure (they do not depend on the machine's load); wall time is one run beside the
other on a shared machine, so only its ratio within this run means much. The paper-scale comparison
(N = 1000, three seeds at Ad 1, 10 and 96) is tests/bench/reproduction/adaptive_report.py's.
"""
import argparse
import json
import os
import statistics
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))


def run(adhpackd, spec):
    out = subprocess.run([adhpackd, "run", "-"], input=json.dumps(spec), capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--adhpackd", default=os.path.join(ROOT, "build/server/adhpackd"))
    ap.add_argument("--count", type=int, default=80)
    ap.add_argument("--radius-um", type=float, default=1.0)
    ap.add_argument("--ad", type=float, default=10.0)
    ap.add_argument("--box", type=float, default=5.0)
    ap.add_argument("--preset", default="draft")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--gravity", action="store_true")
    a = ap.parse_args()
    print(f"{a.count} spheres of {a.radius_um} um, Ad {a.ad}, box {a.box} r_p, {a.preset}, gravity {a.gravity}")
    print("seed  mode      steps(stepped)  wall_s   phi    Z      settled_by")
    ratios_steps, ratios_wall, dphi, dz = [], [], [], []
    for seed in [int(s) for s in a.seeds.split(",")]:
        base = {"scene": "deposition", "seed": seed, "particles": {"count": a.count, "radius_um": a.radius_um},
                "model": {"gravity": a.gravity},
                "deposition": {"adhesion_number": a.ad, "box_side_radii": a.box, "insertion": "inlet"},
                "fidelity": {"preset": a.preset}}
        res = {}
        for mode in ("fixed", "adaptive"):
            spec = json.loads(json.dumps(base))
            spec["fidelity"]["adaptive_time_step"] = mode == "adaptive"  # both named: presets differ in it
            r = run(a.adhpackd, spec)
            stepped = r["steps"] - r["coasting"]["steps"]
            res[mode] = (stepped, r["wall_time_s"], r["phi"], r["z_mean"])
            print(f"{seed:4d}  {mode:8s}  {stepped:14d}  {r['wall_time_s']:7.1f}  {r['phi']:.3f}  {r['z_mean']:.3f}  "
                  f"{r['settled_by']}", flush=True)
        ratios_steps.append(res["fixed"][0] / res["adaptive"][0])
        ratios_wall.append(res["fixed"][1] / res["adaptive"][1])
        dphi.append(res["adaptive"][2] - res["fixed"][2])
        dz.append(res["adaptive"][3] - res["fixed"][3])
    print(f"stepped steps fixed/adaptive: mean {statistics.fmean(ratios_steps):.2f}x "
          f"(min {min(ratios_steps):.2f}, max {max(ratios_steps):.2f})")
    print(f"wall time fixed/adaptive:     mean {statistics.fmean(ratios_wall):.2f}x "
          f"(min {min(ratios_wall):.2f}, max {max(ratios_wall):.2f})")
    print(f"adaptive - fixed: dphi mean {statistics.fmean(dphi):+.4f}, dZ mean {statistics.fmean(dz):+.3f} "
          f"(seed by seed: {', '.join(f'{x:+.3f}' for x in dphi)} / {', '.join(f'{x:+.2f}' for x in dz)})")


if __name__ == "__main__":
    main()
