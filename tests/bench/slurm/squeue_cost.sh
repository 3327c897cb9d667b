#!/usr/bin/env bash
# What one poll of the Slurm executor costs as the queue grows: on a single-node Slurm
# (tests/support/slurm_cluster.sh), submit held job arrays of N tasks, as the executor submits a
# sweep, and time the executor's squeue call and its output size. Prints one line per N.
#   bash tests/bench/slurm/squeue_cost.sh [N ...]     (default: 100 1000 10000; needs root)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cluster="$here/../../support/slurm_cluster.sh"
work=$(mktemp -d /tmp/adh-squeue-bench-XXXXXX)
trap 'bash "$cluster" stop "$work/cluster" >/dev/null 2>&1; rm -rf "$work"' EXIT
bash "$cluster" start "$work/cluster" >/dev/null
export SLURM_CONF="$work/cluster/slurm.conf"
# The test cluster's defaults cap arrays at 1001 tasks and the controller at 10000 jobs, as a
# stock slurm.conf does: the executor submits at most max_array_size tasks per array.
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(100 1000 10000)
total=0
for n in "${sizes[@]}"; do
  while [ "$total" -lt "$n" ]; do
    chunk=$(( n - total < 1000 ? n - total : 1000 ))
    sbatch --parsable --hold --job-name=adhpack-bench --array=0-$((chunk - 1)) --output=/dev/null --wrap true >/dev/null
    total=$((total + chunk))
  done
  python3 - "$total" <<'PY'
import subprocess, sys, time, os
n, reps, times, size = int(sys.argv[1]), 5, [], 0
cmd = ["squeue", "--noheader", "--array", "--states=all", f"--user={os.getuid()}", "--format=%F|%K|%j|%T|%r"]
for _ in range(reps):
    t0 = time.perf_counter()
    out = subprocess.run(cmd, capture_output=True, check=True).stdout
    times.append(time.perf_counter() - t0)
    size = len(out)
print(f"squeue for {n:6d} held array tasks: mean {sum(times) / reps:.3f} s, best {min(times):.3f} s, "
      f"{size} bytes of output ({reps} runs)")
PY
done
scancel --user="$(id -u)" >/dev/null 2>&1 || true
