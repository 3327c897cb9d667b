#!/usr/bin/env python3
"""The build a newcomer waits for: configure a fresh build directory for each source tree given, build
the same targets in each, one tree after the other, and print the wall time, the CPU time (user + sys of
the compilers, the measure on a shared machine) and the slowest translation units from ninja's log.

  python3 tests/bench/build/build_time.py --tree before=/path/to/old/checkout --tree after=. \\
      [--targets adhpackd adhpack] [--jobs 2] [--work /tmp/adh-build-time]

The quickstart builds adhpackd and adhpack (deploy/quickstart.sh); add test targets (e.g.
server_daemon_test) to see the translation units that include Beast. Figures: docs/performance.md.
"""
import argparse
import os
import resource
import shutil
import subprocess
import sys
import time


def child_cpu_s():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def slowest_units(build_dir, count):
    """(seconds, output) of the slowest compile steps in .ninja_log (format v5: start end mtime output hash)."""
    steps = []
    with open(os.path.join(build_dir, ".ninja_log")) as f:
        for line in f:
            if line.startswith("#"):
                continue
            start, end, _, out = line.split("\t")[:4]
            if out.endswith(".o"):
                steps.append(((int(end) - int(start)) / 1000.0, out))
    return sorted(steps, reverse=True)[:count]


def build(name, src, targets, jobs, work):
    bdir = os.path.join(work, name)
    shutil.rmtree(bdir, ignore_errors=True)
    subprocess.run(["cmake", "-S", src, "-B", bdir, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
                    "-DADH_BUILD_TESTS=ON"], check=True, stdout=subprocess.DEVNULL)
    cpu0, t0 = child_cpu_s(), time.monotonic()
    subprocess.run(["ninja", "-C", bdir, f"-j{jobs}"] + targets, check=True, stdout=subprocess.DEVNULL)
    return {"wall": time.monotonic() - t0, "cpu": child_cpu_s() - cpu0, "units": slowest_units(bdir, 6),
            "objects": sum(1 for _ in slowest_units(bdir, 10 ** 6))}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tree", action="append", required=True, help="NAME=SOURCE_DIR, in the order to build")
    ap.add_argument("--targets", nargs="+", default=["adhpackd", "adhpack"])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--work", default="/tmp/adh-build-time")
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    results = []
    for spec in a.tree:
        name, src = spec.split("=", 1)
        print(f"building {' '.join(a.targets)} of {name} ({src}) ...", flush=True)
        results.append((name, build(name, os.path.abspath(src), a.targets, a.jobs, a.work)))
    print(f"\n| tree | objects | wall (s, -j{a.jobs}) | CPU (s, user + sys) |\n|---|---|---|---|")
    for name, r in results:
        print(f"| {name} | {r['objects']} | {r['wall']:.0f} | {r['cpu']:.0f} |")
    for name, r in results:
        print(f"\nslowest translation units of {name}:")
        for sec, out in r["units"]:
            print(f"  {sec:6.1f} s  {out}")
    if len(results) == 2 and results[1][1]["cpu"] > 0:
        print(f"\nCPU time {results[0][0]} / {results[1][0]}: {results[0][1]['cpu'] / results[1][1]['cpu']:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
