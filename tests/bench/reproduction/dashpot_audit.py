#!/usr/bin/env python3
"""Which stored campaign runs the dashpot bound changes (docs/physics.md (3.4)).

Before the bound, neither the fixed time-step rule nor the adaptive ladder knew the explicit
dashpot's limit: the default preset's coarsest rung for a soft, strongly damped material sat at
0.98 m_t / eta_T and its bed collapsed (phi 0.36 against 0.18). For every record in
docs/data/reproduction/*.jsonl this asks the current `adhpackd run --estimate` for the spec's step
and coarsest rung and compares them with the ones the run used (its result's time_step): a run
whose step or coarsest rung is now lower ran above the bound, and is listed with how far (the
step it ran at over m_t / eta_T). Runs that are unchanged ran under the bound already.

  python3 tests/bench/reproduction/dashpot_audit.py [--adhpackd build/server/adhpackd] [--out FILE.json]
"""
import argparse
import glob
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign  # noqa: E402  (records of a set)

ROOT = campaign.ROOT
DATA = campaign.DATA


def estimate(adhpackd, spec, cache):
    key = json.dumps(spec, sort_keys=True)
    if key not in cache:
        p = subprocess.run([adhpackd, "run", "--estimate", "-"], input=json.dumps(spec), capture_output=True, text=True)
        cache[key] = json.loads(p.stdout)["time_step"] if p.returncode == 0 else {"refused": p.stderr.strip()}
    return cache[key]


def audit(adhpackd):
    cache, touched, unchanged = {}, [], 0
    names = [os.path.basename(p)[:-len(".jsonl")] for p in sorted(glob.glob(os.path.join(DATA, "*.jsonl")))]
    for name in (n for n in names if not n.endswith(".failed")):
        for rec in campaign.records(name):
            old = (rec.get("result") or {}).get("time_step")
            if not old:
                continue
            new = estimate(adhpackd, rec.get("canonical_spec") or rec["spec"], cache)
            if "refused" in new:
                touched.append({"set": name, "job_id": rec.get("job_id"), "refused_now": new["refused"]})
                continue
            ran = old["adaptive_max_time_step_s"] if old.get("adaptive") else old["time_step_s"]
            now = new["adaptive_max_time_step_s"] if new.get("adaptive") else new["time_step_s"]
            if now >= ran * (1 - 1e-9):
                unchanged += 1
                continue
            spec, canonical = rec["spec"], rec.get("canonical_spec") or rec["spec"]
            touched.append({"set": name, "job_id": rec.get("job_id"), "adaptive": bool(old.get("adaptive")),
                            "radius_um": spec["particles"]["radius_um"],
                            "youngs_modulus_Pa": canonical["material"]["youngs_modulus_Pa"],
                            "restitution": canonical["material"]["restitution"],
                            "ad": spec["deposition"].get("adhesion_number"), "seed": spec["seed"],
                            "step_ran_s": ran, "step_now_s": now, "ran_over_dashpot_time": ran / new["dashpot_time_s"],
                            "phi": rec["result"].get("phi"), "z_mean": rec["result"].get("z_mean")})
    return touched, unchanged


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--adhpackd", default=os.path.join(ROOT, "build", "server", "adhpackd"))
    ap.add_argument("--out", default=os.path.join(DATA, "probes", "dashpot_audit.json"))
    a = ap.parse_args()
    touched, unchanged = audit(a.adhpackd)
    with open(a.out, "w") as f:
        json.dump({"unchanged": unchanged, "touched": touched}, f, indent=1, sort_keys=True)
        f.write("\n")
    print(f"{unchanged} stored runs ran under the dashpot bound already; {len(touched)} ran above it:")
    for t in sorted(touched, key=lambda t: -t.get("ran_over_dashpot_time", 0)):
        if "refused_now" in t:
            print(f"  {t['set']} job {t['job_id']}: refused now: {t['refused_now'][:120]}")
        else:
            print(f"  {t['set']} job {t['job_id']}: r {t['radius_um']} um, E {t['youngs_modulus_Pa']:.0e}, e {t['restitution']}, "
                  f"Ad {t['ad']}, seed {t['seed']}: {'coarsest rung' if t['adaptive'] else 'step'} "
                  f"{t['step_ran_s']:.3g} s = {t['ran_over_dashpot_time']:.2f} m_t/eta_T (now {t['step_now_s']:.3g} s); "
                  f"phi {t['phi']}, Z {t['z_mean']}")


if __name__ == "__main__":
    sys.exit(main())
