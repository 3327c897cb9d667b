#!/usr/bin/env python3
"""The Slurm executor against a real single-node Slurm (no mock).

tests/support/slurm_cluster.sh brings up munge, slurmctld and slurmd on this machine; a real
`adhpackd serve --executor slurm` then runs a sweep of 4 small depositions as one Slurm job array.
Through the daemon's HTTP API the test:
  - sees the waiting jobs as `queued` with Slurm's PENDING state and reason,
  - cancels one of them (DELETE -> scancel; Slurm no longer runs it),
  - kills one running job's `adhpackd run` process (kill -9) and sees the job retried as a second
    attempt that succeeds,
  - kills the daemon (kill -9) mid-sweep, lets a Slurm job finish while it is down, starts it again
    and checks that nothing is lost: every other job succeeds once, with its result and snapshot,
  - checks that a stored result is identical to the same spec run here with `adhpackd run`.
It prints the submission and ingestion latencies it measured (docs/cluster.md quotes them).

Exit status: 0 passed, 1 failed, 77 skipped (Slurm cannot start here; the reason is printed).
"""
import argparse
import datetime
import glob
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import daemon_http  # noqa: E402  (tests/support: one HTTP request to the daemon)

POLL_S = 1.0          # the daemon's squeue interval in this test
SPHERES = 40          # small depositions: ~5-15 s each on a 2-core machine (fixed step, see deposition())
DEADLINE_S = 200      # the whole sweep, retries and the restart included
SKIP = 77


def log(msg):
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", flush=True)


class Failure(Exception):
    pass


def check(cond, what):
    if not cond:
        raise Failure(what)
    log(f"ok: {what}")


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


class Daemon:
    def __init__(self, exe, data, spool, env, log_path):
        self.exe, self.data, self.spool, self.env, self.log_path = exe, data, spool, env, log_path
        self.proc = None
        self.port = None

    def start(self):
        self.port = free_port()
        args = [self.exe, "serve", "--listen", f"127.0.0.1:{self.port}", "--data", self.data,
                "--executor", "slurm", "--slurm-spool", self.spool,
                "--slurm-poll-interval", str(POLL_S), "--log-level", "info"]
        with open(self.log_path, "a") as out:
            self.proc = subprocess.Popen(args, stdout=out, stderr=subprocess.STDOUT, env=self.env)
        deadline = time.time() + 30
        while time.time() < deadline:
            if self.proc.poll() is not None:
                raise Failure(f"adhpackd exited at start (status {self.proc.returncode}); see {self.log_path}")
            try:
                status, _ = self.request("GET", "/readyz")
                if status == 200:
                    return
            except OSError:
                pass
            time.sleep(0.1)
        raise Failure(f"adhpackd did not become ready; see {self.log_path}")

    def kill9(self):
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait()

    def stop(self):
        if self.proc and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.kill9()

    def request(self, method, target, body=None):
        return daemon_http.request(self.port, method, target, body)

    def json(self, method, target, body=None):
        status, data = self.request(method, target, body)
        return status, json.loads(data) if data else None

    def job(self, job_id):
        status, j = self.json("GET", f"/v1/jobs/{job_id}")
        if status != 200:
            raise Failure(f"GET /v1/jobs/{job_id} answered {status}")
        return j


def wait_for(what, pred, timeout, step=0.1):
    deadline = time.time() + timeout
    while time.time() < deadline:
        v = pred()
        if v:
            return v
        time.sleep(step)
    raise Failure(f"timed out after {timeout} s waiting for {what}")


def squeue(env):
    out = subprocess.run(["squeue", "--noheader", "--array", "--states=all", "--format=%F_%K|%j|%T|%r"],
                         env=env, capture_output=True, text=True, timeout=30)
    rows = {}
    for line in out.stdout.splitlines():
        parts = line.strip().split("|")
        if len(parts) >= 3:
            rows[parts[0]] = parts[2]
    return rows


class SpoolWatch(threading.Thread):
    """Notes when each attempt's exit file first appears in the spool (the run is over and its
    result is written): {(job id, attempt folder): time}. The ingestion latency is measured from it."""

    def __init__(self, spool):
        super().__init__(daemon=True)
        self.spool = spool
        self.exit_seen = {}
        self.stop_flag = False

    def run(self):
        while not self.stop_flag:
            for f in glob.glob(os.path.join(self.spool, "jobs", "*", "*", "exit")):
                attempt = os.path.basename(os.path.dirname(f))
                job = int(os.path.basename(os.path.dirname(os.path.dirname(f))))
                if not attempt.endswith(".failed"):
                    self.exit_seen.setdefault((job, attempt), time.time())
            time.sleep(0.05)

    def finished_after(self, t):
        return sorted({job for (job, _), seen in list(self.exit_seen.items()) if seen > t})

    def last_exit(self, job):
        times = [seen for (j, _), seen in list(self.exit_seen.items()) if j == job]
        return max(times) if times else None


def deposition(seed):
    # draft's reduction with the fixed step: long enough that a job is caught running and a Slurm job
    # pending behind two running ones (draft's adaptive step ends these in about a second).
    return {"scene": "deposition", "seed": seed, "particles": {"count": SPHERES, "radius_um": 5},
            "deposition": {"adhesion_number": 5.0, "box_side_radii": 5},
            "fidelity": {"preset": "draft", "adaptive_time_step": False}}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--adhpackd", required=True)
    ap.add_argument("--cluster", required=True, help="tests/support/slurm_cluster.sh")
    ap.add_argument("--keep", action="store_true", help="keep the work folder")
    a = ap.parse_args()

    work = tempfile.mkdtemp(prefix="adh-slurm-")
    cluster_dir = os.path.join(work, "cluster")
    spool = os.path.join(work, "spool")
    data = os.path.join(work, "data")
    daemon_log = os.path.join(work, "adhpackd.log")
    # Two CPUs at most: two jobs run while the others wait, on any machine.
    up = subprocess.run(["bash", a.cluster, "start", cluster_dir], capture_output=True, text=True,
                        env=dict(os.environ, ADH_SLURM_CPUS="2"))
    if up.returncode == SKIP:
        print(f"SKIPPED: {up.stderr.strip()}", flush=True)
        shutil.rmtree(work, ignore_errors=True)
        return SKIP
    if up.returncode != 0:
        print(up.stdout + up.stderr, flush=True)
        for f in glob.glob(os.path.join(cluster_dir, "*.log")):
            print(f"--- {f}\n" + open(f).read()[-2000:])
        subprocess.run(["bash", a.cluster, "stop", cluster_dir])
        return 1
    env = dict(os.environ, SLURM_CONF=os.path.join(cluster_dir, "slurm.conf"))
    log(f"single-node Slurm up ({cluster_dir})")

    daemon = Daemon(a.adhpackd, data, spool, env, daemon_log)
    ok = False
    try:
        daemon.start()
        t_post = time.time()
        status, sweep = daemon.json("POST", "/v1/sweeps", {"base": deposition(1), "axes": {"replicas": 4}})
        check(status == 202 and len(sweep["jobs"]) == 4, "a sweep of 4 depositions is accepted (202, 4 jobs)")
        ids = [j["id"] for j in sweep["jobs"]]
        watch = SpoolWatch(spool)
        watch.start()

        # Submission: every job becomes a task of one Slurm job array.
        placed = wait_for("all 4 jobs to have a Slurm job id",
                          lambda: (lambda js: js if all((j.get("executor") or {}).get("slurm_job_id") for j in js) else None)(
                              [daemon.job(i) for i in ids]), 30, 0.05)
        t_submitted = time.time()
        slurm_ids = {j["id"]: j["executor"]["slurm_job_id"] for j in placed}
        arrays = {s.split("_")[0] for s in slurm_ids.values()}
        check(len(arrays) == 1, f"the sweep went to Slurm as one job array ({sorted(slurm_ids.values())})")
        in_squeue = wait_for("Slurm to list the 4 tasks", lambda: all(s in squeue(env) for s in slurm_ids.values()), 10)
        t_listed = time.time()
        log(f"submission latency: POST -> Slurm job id in the API {t_submitted - t_post:.2f} s, "
            f"-> listed by squeue {t_listed - t_post:.2f} s")

        # Two CPUs: two run, two wait with Slurm's reason.
        def pending_with_reason():
            js = [daemon.job(i) for i in ids]
            waiting = [j for j in js if j["state"] == "queued" and (j.get("executor") or {}).get("slurm_state") == "PENDING"
                       and j["executor"]["reason"] in ("Resources", "Priority")]
            running = [j for j in js if j["state"] == "running"]
            return (waiting, running) if waiting and running else None
        waiting, running = wait_for("a running job and a queued one that Slurm holds for Resources/Priority",
                                    pending_with_reason, 60)
        check(True, f"job {waiting[0]['id']} is queued as Slurm PENDING ({waiting[0]['executor']['reason']}); "
                    f"job {running[0]['id']} is running")

        # Cancel a waiting job: DELETE -> cancelled at once, and Slurm drops it.
        victim = waiting[-1]["id"]
        status, body = daemon.json("DELETE", f"/v1/jobs/{victim}")
        check(status == 200 and body["state"] == "cancelled", f"DELETE of the pending job {victim} answers 200 cancelled")
        wait_for(f"Slurm to stop holding job {victim}",
                 lambda: squeue(env).get(slurm_ids[victim]) in (None, "CANCELLED"), 15)
        check(True, f"squeue shows {slurm_ids[victim]} CANCELLED")

        # Kill a running job's process: the attempt fails without a verdict and the job runs again.
        def running_with_pid():
            for i in ids:
                if i == victim:
                    continue
                j = daemon.job(i)
                pids = glob.glob(os.path.join(spool, "jobs", str(i), "*", "pid"))
                if j["state"] == "running" and pids and j.get("progress") and j["progress"]["steps"] > 0:
                    return i, pids[0]
            return None
        killed, pid_file = wait_for("a running job with progress and a pid file", running_with_pid, 60)
        check(daemon.job(killed)["progress"]["fraction"] >= 0, f"job {killed} reports progress from its progress file")
        os.kill(int(open(pid_file).read().split()[0]), signal.SIGKILL)
        log(f"killed job {killed}'s adhpackd run (kill -9)")
        retried = wait_for(f"job {killed} to be submitted again",
                           lambda: (lambda j: j if j["attempts"] == 1 and j["state"] == "queued"
                                    and "137" in (j.get("error") or "") else
                                    (j if j["attempts"] >= 2 else None))(daemon.job(killed)), 30)
        check("killed by signal 9" in (retried.get("error") or "") or retried["attempts"] >= 2,
              f"job {killed} re-queued after its process was killed: {retried.get('error')!r}")

        # Kill the daemon mid-sweep; let a Slurm job finish while it is down; start it again.
        daemon.kill9()
        t_kill = time.time()
        log("adhpackd killed (kill -9) mid-sweep")
        finished_while_down = wait_for("a job to finish while the daemon is down",
                                       lambda: watch.finished_after(t_kill), 90, 0.2)
        t_restart = time.time()
        daemon.start()
        log(f"adhpackd started again; job(s) {finished_while_down} finished while it was down")
        others = [i for i in ids if i != victim]

        def all_done():
            js = {i: daemon.job(i) for i in ids}
            return js if all(j["state"] in ("succeeded", "failed", "cancelled") for j in js.values()) else None
        final = wait_for("every job to finish", all_done, DEADLINE_S)
        t_all_done = time.time()
        for i in others:
            check(final[i]["state"] == "succeeded", f"job {i} succeeded (attempts {final[i]['attempts']})")
        check(final[victim]["state"] == "cancelled", f"the cancelled job {victim} stayed cancelled")
        check(final[killed]["attempts"] == 2, f"the killed job {killed} succeeded on its second attempt")
        for i in others:
            if i != killed:
                check(final[i]["attempts"] == 1, f"job {i} ran once (no duplicate after the restart)")

        # The results are stored, with snapshots, and are the physics `adhpackd run` gives here.
        for i in others:
            status, r = daemon.json("GET", f"/v1/results/{i}")
            check(status == 200, f"GET /v1/results/{i} answers 200")
            res = r["result"]
            check(res["particle_count"] == SPHERES and res["settled"] is True,
                  f"job {i}: {SPHERES} spheres deposited and settled")
            check(0.1 < res["phi"] < 0.7 and 0.5 < res["z_mean"] < 6,
                  f"job {i}: phi {res['phi']:.3f} in (0.1, 0.7), Z {res['z_mean']:.2f} in (0.5, 6)")
            status, snap = daemon.request("GET", f"/v1/results/{i}/snapshot")
            check(status == 200 and snap[:8] == b"\x89HDF\r\n\x1a\n", f"job {i}: the H5MD snapshot is served")
        spec_path = os.path.join(work, "check.json")
        with open(spec_path, "w") as f:
            json.dump(final[others[0]]["spec"], f)
        here = json.loads(subprocess.run([a.adhpackd, "run", spec_path, "--threads", "1"], capture_output=True,
                                         text=True, check=True).stdout)
        _, stored = daemon.json("GET", f"/v1/results/{others[0]}")
        for k in ("phi", "z_mean", "steps", "particle_count", "n_rattlers"):
            check(stored["result"][k] == here[k],
                  f"job {others[0]}: {k} = {here[k]} equals the same spec run here (bit-identical)")
        status, results = daemon.json("GET", "/v1/results?limit=100")
        check(status == 200 and len(results["items"]) == 3, "the ledger holds exactly 3 results")
        active = [s for s, st in squeue(env).items() if st in ("PENDING", "RUNNING", "COMPLETING")]
        check(not active, "no Slurm job of the sweep is left waiting or running")
        check(not [d for d in glob.glob(os.path.join(spool, "jobs", "*")) if int(os.path.basename(d)) in others],
              "the spool folders of the ingested jobs are removed")

        # Ingestion latency: from the run's exit file appearing in the spool (the watch looks every
        # 50 ms) to the ledger's finished_at, for jobs that finished while the daemon was up.
        lat = []
        status, listing = daemon.json("GET", "/v1/jobs?limit=100")
        for j in listing["items"]:
            seen = watch.last_exit(j["id"])
            if seen and j["id"] not in finished_while_down and j["state"] == "succeeded":
                fin = datetime.datetime.fromisoformat(j["finished_at"].replace("Z", "+00:00")).timestamp()
                lat.append(fin - seen)
        check(bool(lat), "at least one job was ingested while the daemon ran (latency measured)")
        log(f"ingestion latency (exit file in the spool -> ledger finished_at): "
            f"{', '.join(f'{x:.2f}' for x in lat)} s (poll interval {POLL_S} s)")
        log(f"restart: daemon started again -> sweep finished in {t_all_done - t_restart:.1f} s")

        # Cancel a running job: DELETE -> 202 cancelling, scancel, the run stops and the job ends cancelled.
        status, one = daemon.json("POST", "/v1/jobs", deposition(9))
        check(status in (201, 202), f"a fifth deposition is accepted ({status})")
        fifth = one["id"]
        wait_for(f"job {fifth} to run with progress",
                 lambda: (lambda j: j["state"] == "running" and j.get("progress") and j["progress"]["steps"] > 0)(
                     daemon.job(fifth)), 60)
        status, body = daemon.json("DELETE", f"/v1/jobs/{fifth}")
        check(status == 202 and body["state"] == "running", f"DELETE of the running job {fifth} answers 202")
        done = wait_for(f"job {fifth} to end cancelled",
                        lambda: (lambda j: j if j["state"] != "running" else None)(daemon.job(fifth)), 60)
        check(done["state"] == "cancelled" and not done.get("links", {}).get("result"),
              f"job {fifth} is cancelled, with no result ({done.get('error')!r})")
        check(not [s for s, st in squeue(env).items() if st in ("PENDING", "RUNNING")],
              "Slurm runs nothing of ours any more")
        ok = True
        return 0
    except Failure as e:
        print(f"FAILED: {e}", flush=True)
        return 1
    except Exception as e:  # an unexpected answer is a failure too, with the daemon's log below
        print(f"FAILED: {type(e).__name__}: {e}", flush=True)
        return 1
    finally:
        daemon.stop()
        if not ok:
            print(f"--- {daemon_log} (last 4000 bytes)")
            try:
                print(open(daemon_log).read()[-4000:])
            except OSError:
                pass
            for f in glob.glob(os.path.join(spool, "jobs", "*", "*", "run.log")):
                print(f"--- {f}\n" + open(f).read()[-800:])
        subprocess.run(["bash", a.cluster, "stop", cluster_dir], env=env)
        log("single-node Slurm stopped")
        if ok and not a.keep:
            shutil.rmtree(work, ignore_errors=True)
        else:
            print(f"work folder kept: {work}")


if __name__ == "__main__":
    sys.exit(main())
