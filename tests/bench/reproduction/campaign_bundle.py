#!/usr/bin/env python3
"""The campaign's runs as a results bundle, so a new lab's daemon starts with a material map.

  python3 tests/bench/reproduction/campaign_bundle.py OUT_DIR [--sets soft,unknowns,...]
  adhpack import OUT_DIR          # or: adhpackd import OUT_DIR --data DATA

Reads docs/data/reproduction/<set>.jsonl (every set by default; the .failed files never) and writes
the bundle format that `adhpack export` writes (manifest.json with each file's size and SHA-256,
results.jsonl), one record per succeeded run: its canonical spec, the spec hash and code version
its daemon stored (from the result's provenance; the importer checks the hash against the spec),
the seed, the result, no snapshot. Each record is labelled "campaign:<set>" and submitted by
"adhpack-campaign". The files hold no time stamps: a record's created_at and finished_at are the
time of the last commit of its set's file (it finished then or before), so re-importing the same
commit's bundle is recognised as the same runs.
"""
import argparse
import hashlib
import json
import os
import socket
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "..", "..", "docs", "data", "reproduction")


def rfc3339(unix_s):
    return time.strftime("%Y-%m-%dT%H:%M:%S.000Z", time.gmtime(unix_s))


def committed_at(path):
    try:
        out = subprocess.run(["git", "log", "-1", "--format=%ct", "--", os.path.basename(path)], cwd=os.path.dirname(path),
                             capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        out = ""
    # Not in git (a copy of the data): the file's own time.
    return rfc3339(int(out) if out else os.path.getmtime(path))


def records_of(path, set_name):
    stamp = committed_at(path)
    with open(path) as f:
        for line in f:
            if not line.strip():
                continue
            r = json.loads(line)
            res = r.get("result")
            if r.get("state") != "succeeded" or not isinstance(res, dict):
                continue
            prov = res.get("provenance") or {}
            spec = r.get("canonical_spec")
            if not spec or "spec_hash" not in prov or "code_version" not in prov:
                continue
            yield {"spec": spec, "spec_hash": prov["spec_hash"], "code_version": prov["code_version"],
                   "seed": spec.get("seed", prov.get("seed", 1)), "scene": spec.get("scene", "deposition"),
                   "label": "campaign:" + set_name, "submitter": "adhpack-campaign", "host": prov.get("host"),
                   "created_at": stamp, "finished_at": stamp, "origin_job_id": r.get("job_id"), "result": res,
                   "snapshot": None}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out", help="the bundle directory to write (must not exist or be empty)")
    ap.add_argument("--sets", default="", help="comma-separated set names (file stems); default: every set")
    ap.add_argument("--data", default=DATA, help="where the <set>.jsonl files are")
    a = ap.parse_args()
    names = [s for s in a.sets.split(",") if s] or sorted(
        f[:-6] for f in os.listdir(a.data) if f.endswith(".jsonl") and ".failed" not in f)
    records = []
    for name in names:
        path = os.path.join(a.data, name + ".jsonl")
        if not os.path.exists(path):
            sys.exit("no set %s (%s)" % (name, path))
        records.extend(records_of(path, name))
    if os.path.exists(a.out) and os.listdir(a.out):
        sys.exit("%s exists and is not empty" % a.out)
    os.makedirs(os.path.join(a.out, "snapshots"), exist_ok=True)
    text = "".join(json.dumps(r, sort_keys=True, separators=(",", ":")) + "\n" for r in records).encode()
    with open(os.path.join(a.out, "results.jsonl"), "wb") as f:
        f.write(text)
    manifest = {"format": "adhpack-results-bundle", "version": 1,
                "created_at": rfc3339(time.time()), "host": socket.gethostname(),
                "exported_by": "campaign_bundle.py", "source": "docs/data/reproduction (" + ",".join(names) + ")",
                "records": len(records),
                "files": [{"path": "results.jsonl", "bytes": len(text), "sha256": hashlib.sha256(text).hexdigest()}]}
    with open(os.path.join(a.out, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=2)
        f.write("\n")
    print("wrote %d runs of %d sets to %s" % (len(records), len(names), a.out))


if __name__ == "__main__":
    main()
