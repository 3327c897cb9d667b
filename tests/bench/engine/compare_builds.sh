#!/usr/bin/env bash
# Two builds of the engine side by side: speed of adh_bench_engine and of the LAMMPS side-by-side
# scene, old against new, and bit-identity of what their adhpackd computes.
#
#   tests/bench/engine/compare_builds.sh OLD_BUILD NEW_BUILD [OUT_DIR]
#
# OLD_BUILD and NEW_BUILD are build folders holding tests/bench/engine/adh_bench_engine and
# server/adhpackd (only those two targets are needed). The machine is shared, so the runs
# alternate (old, new, old, new, ...) and every figure is a ratio new/old of runs made together.
# Environment (defaults in brackets): PAIRS [5] alternated pairs of adh_bench_engine runs, REPS [3]
# --benchmark_repetitions per run, FILTER [.] --benchmark_filter, MIN_TIME [0.2] seconds per
# benchmark (a plain number of seconds: --benchmark_min_time), SBS_PAIRS [3] alternated pairs of the
# side-by-side window run, WINDOW_FACTOR [1.5] its window (side_by_side.py --window-factor),
# SKIP_SBS [0] 1 skips the side-by-side part, SKIP_BENCH [0] 1 skips adh_bench_engine (the
# bit-identity of three small specs always runs, last).
# Exits 1 if any result differs beyond the fields that name the code version or time the run (a
# field only the new build writes is listed as added, not counted).
set -euo pipefail

if [[ $# -lt 2 ]]; then
  sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
OLD=$(cd "$1" && pwd)
NEW=$(cd "$2" && pwd)
OUT=${3:-$(mktemp -d /tmp/adh-compare-XXXXXX)}
mkdir -p "$OUT"
PAIRS=${PAIRS:-5} REPS=${REPS:-3} FILTER=${FILTER:-.} MIN_TIME=${MIN_TIME:-0.2}
SBS_PAIRS=${SBS_PAIRS:-3} WINDOW_FACTOR=${WINDOW_FACTOR:-1.5} SKIP_SBS=${SKIP_SBS:-0} SKIP_BENCH=${SKIP_BENCH:-0}
for b in "$OLD" "$NEW"; do
  for exe in tests/bench/engine/adh_bench_engine server/adhpackd; do
    [[ -x "$b/$exe" ]] || { echo "compare_builds.sh: $b/$exe is not built" >&2; exit 2; }
  done
done
H5DUMP=$(command -v h5dump) || { echo "compare_builds.sh: h5dump is not installed" >&2; exit 2; }
echo "old: $OLD"
echo "new: $NEW"
echo "out: $OUT"
echo "machine: $(nproc) cores, $(uname -r); load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"

# The fields that may differ between two builds: the code version (and the spec hash, which hashes
# it in) and the timing of the run. Everything else must be equal to the byte.
VOLATILE='wall_time_s particle_steps_per_s provenance.code_version provenance.spec_hash provenance.host'

# run_spec SIDE SPEC NAME: adhpackd run of build SIDE (old or new) on one thread, in $OUT/SIDE:
# NAME.result.json, NAME.h5 (named relative to it, so the result's "snapshot" reads the same).
run_spec() {
  local b=$OLD
  [[ $1 == new ]] && b=$NEW
  mkdir -p "$OUT/$1"
  (cd "$OUT/$1" && "$b/server/adhpackd" run "$2" --snapshot "$3.h5" --threads 1 >"$3.result.json" 2>"$3.log") ||
    { echo "compare_builds.sh: $b/server/adhpackd run $2 failed:" >&2; cat "$OUT/$1/$3.log" >&2; exit 1; }
}
# positions_md5 H5: the md5 of the final positions printed with 17 significant digits.
positions_md5() {
  "$H5DUMP" -m %.17g -d /particles/all/position/value "$1" | grep -v '^HDF5 "' | md5sum | cut -d' ' -f1
}
# same_result A.json B.json: equal but for $VOLATILE; prints the fields that differ otherwise.
same_result() {
  python3 - "$1" "$2" "$VOLATILE" <<'EOF'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
volatile = sys.argv[3].split()
def flat(j, pre=""):
    if isinstance(j, dict):
        for k, v in j.items():
            yield from flat(v, f"{pre}{k}.")
    else:
        yield pre[:-1], json.dumps(j)
fa, fb = dict(flat(a)), dict(flat(b))
# A field only the new build writes (a feature added since the old one) is listed, not a difference.
added = sorted(k for k in set(fb) - set(fa) if k not in volatile)
diff = sorted(k for k in set(fa) | set(fb) if fa.get(k) != fb.get(k) and k not in volatile and k not in added)
for k in added:
    print(f"  added in the new build: {k} = {fb[k]}")
for k in diff:
    print(f"  differs: {k}: old {fa.get(k)} new {fb.get(k)}")
sys.exit(1 if diff else 0)
EOF
}
identical=1
# check_identity NAME: old and new runs of one spec, result JSON and positions.
check_identity() {
  local name=$1 mo mn
  if same_result "$OUT/old/$name.result.json" "$OUT/new/$name.result.json"; then
    echo "  $name: result JSON identical but for: $VOLATILE"
  else
    echo "  $name: result JSON DIFFERS"; identical=0
  fi
  if [[ -f "$OUT/old/$name.h5" || -f "$OUT/new/$name.h5" ]]; then
    mo=$(positions_md5 "$OUT/old/$name.h5") mn=$(positions_md5 "$OUT/new/$name.h5")
    if [[ "$mo" == "$mn" ]]; then echo "  $name: positions (%.17g) md5 $mo in both"
    else echo "  $name: positions DIFFER: old md5 $mo, new md5 $mn"; identical=0; fi
  fi
}

if [[ "$SKIP_BENCH" != 1 ]]; then
  echo
  echo "== adh_bench_engine: $PAIRS alternated pairs (old, new), $REPS repetitions each, filter '$FILTER'"
  for i in $(seq 1 "$PAIRS"); do
    for side in old new; do
      b=$OLD; [[ $side == new ]] && b=$NEW
      "$b/tests/bench/engine/adh_bench_engine" --benchmark_filter="$FILTER" --benchmark_repetitions="$REPS" \
        --benchmark_min_time="$MIN_TIME" --benchmark_format=json --benchmark_out="$OUT/bench.$side.$i.json" \
        --benchmark_out_format=json >/dev/null 2>"$OUT/bench.$side.$i.log"
      echo "  pair $i $side done (load $(cut -d' ' -f1 /proc/loadavg))"
    done
  done
  python3 - "$OUT" "$PAIRS" <<'EOF'
import json, statistics, sys
out, pairs = sys.argv[1], int(sys.argv[2])
def times(side, i):
    """benchmark name -> the times of its repetitions (aggregates left out): CPU time, which a
    process waiting for a shared core does not accrue, except where the benchmark measures
    wall time itself (UseRealTime: the threaded steps)."""
    d = json.load(open(f"{out}/bench.{side}.{i}.json"))
    t = {}
    for b in d["benchmarks"]:
        if b.get("run_type") == "iteration":
            key = "real_time" if b["run_name"].endswith("/real_time") else "cpu_time"
            t.setdefault(b["run_name"], []).append(b[key])
    return t, d["benchmarks"][0]["time_unit"] if d["benchmarks"] else ""
old = [times("old", i) for i in range(1, pairs + 1)]
new = [times("new", i) for i in range(1, pairs + 1)]
print(f"{'benchmark':<44} {'old min':>10} {'new min':>10} {'min ratio':>9} {'old med':>10} {'new med':>10} "
      f"{'med ratio':>9} {'per-pair median ratios (min..max)':>34}")
names = list(old[0][0])
unit = {}
for i in range(pairs):
    for b in json.load(open(f"{out}/bench.old.{i + 1}.json"))["benchmarks"]:
        unit[b["run_name"]] = b["time_unit"]
worst = []
for n in names:
    o = [x for t, _ in old for x in t.get(n, [])]
    w = [x for t, _ in new for x in t.get(n, [])]
    per_pair = [statistics.median(new[i][0][n]) / statistics.median(old[i][0][n]) for i in range(pairs)]
    rmin, rmed = min(w) / min(o), statistics.median(w) / statistics.median(o)
    worst.append((rmed, n, min(per_pair), max(per_pair)))
    print(f"{n:<44} {min(o):>8.4g}{unit[n]:>2} {min(w):>8.4g}{unit[n]:>2} {rmin:>9.4f} {statistics.median(o):>8.4g}{unit[n]:>2} "
          f"{statistics.median(w):>8.4g}{unit[n]:>2} {rmed:>9.4f} {min(per_pair):>16.4f} .. {max(per_pair):.4f}")
print("ratio = new/old CPU time (wall time for */real_time; below 1: the new build is faster); min and median over")
print("all repetitions of all pairs; per-pair: the ratio of the medians of one old run and the new run after it")
slow = [x for x in worst if x[0] > 1.02 and x[2] > 1.0]
for rmed, n, lo, hi in slow:
    print(f"  SLOWER by more than 2 % beyond the pair-to-pair spread: {n}: {100 * (rmed - 1):.1f} % (pairs {lo:.4f}..{hi:.4f})")
if not slow:
    print("  no benchmark is more than 2 % slower with every pair agreeing")
EOF
fi

if [[ "$SKIP_SBS" != 1 ]]; then
  echo
  echo "== LAMMPS side-by-side scene (tests/bench/lammps), window factor $WINDOW_FACTOR"
  SBS=$OUT/side_by_side
  mkdir -p "$SBS"
  # Once with the new build: the LAMMPS figure, the collision check and the window's spec.
  python3 "$ROOT/tests/bench/lammps/side_by_side.py" --adhpackd "$NEW/server/adhpackd" --workdir "$SBS" \
    --window-factor "$WINDOW_FACTOR" --json "$OUT/side_by_side.json" | tee "$OUT/side_by_side.txt"
  # Then the window itself, old and new alternated, one thread each.
  for i in $(seq 1 "$SBS_PAIRS"); do
    for side in old new; do
      run_spec "$side" "$SBS/adhpack_window.json" "window.$i"
      echo "  window pair $i $side: $(python3 -c "import json,sys; r=json.load(open(sys.argv[1])); print(f\"{r['particle_steps_per_s']/1e6:.3f} M particle-steps/s, {r['steps']} steps\")" "$OUT/$side/window.$i.result.json") (load $(cut -d' ' -f1 /proc/loadavg))"
    done
  done
  python3 - "$OUT" "$SBS_PAIRS" <<'EOF'
import json, statistics, sys
out, pairs = sys.argv[1], int(sys.argv[2])
ps = {s: [json.load(open(f"{out}/{s}/window.{i}.result.json"))["particle_steps_per_s"] for i in range(1, pairs + 1)]
      for s in ("old", "new")}
per_pair = [ps["old"][i] / ps["new"][i] for i in range(pairs)]
lm = json.load(open(f"{out}/side_by_side.json"))
print(f"window: old {statistics.median(ps['old'])/1e6:.3f} M, new {statistics.median(ps['new'])/1e6:.3f} M particle-steps/s "
      f"(medians of {pairs}); time ratio new/old {statistics.median(ps['old'])/statistics.median(ps['new']):.4f} "
      f"(pairs {min(per_pair):.4f}..{max(per_pair):.4f})")
EOF
  for i in $(seq 1 "$SBS_PAIRS"); do check_identity "window.$i"; done
fi

echo
echo "== bit-identity: the same specs through both adhpackd builds (--threads 1)"
python3 - "$ROOT" "$OUT" <<'EOF'
import json, os, sys
root, out = sys.argv[1:3]
draft = json.load(open(os.path.join(root, "examples", "deposition-draft.json")))
# The draft deposition (JKR, all roles) as it stands, and the same without adhesion and rolling
# (the Hertz policy): the two normal policies through the whole scene.
hertz = json.loads(json.dumps(draft))
hertz["model"] = {"adhesion": False, "rolling": False}
hertz["seed"] = 2
for name, spec in (("draft_jkr", draft), ("draft_hertz", hertz),
                   ("collision", json.load(open(os.path.join(root, "examples", "collision.json"))))):
    json.dump(spec, open(os.path.join(out, f"{name}.spec.json"), "w"), indent=1)
EOF
for name in draft_jkr draft_hertz collision; do
  run_spec old "$OUT/$name.spec.json" "$name"
  run_spec new "$OUT/$name.spec.json" "$name"
  check_identity "$name"
done

echo
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
if [[ $identical == 1 ]]; then echo "bit-identity: every result and snapshot identical"; else echo "bit-identity: FAILED"; exit 1; fi
