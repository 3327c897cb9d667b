#!/usr/bin/env python3
"""Bounded soak test of a real adhpackd on loopback (issue 15).

Starts `adhpackd serve` on a free 127.0.0.1 port with a fresh data directory and, for
--duration seconds, runs mixed clients against it while jobs run: readers (lists, CSV, EOS,
MLP, metrics), writers (short jobs), dry runs, cancels of long jobs, SSE progress streams and a
share of deliberate client mistakes. Then it checks the contract:

  * no answer but the expected ones (each request kind has its set; the mistakes must be 4xx);
  * RSS flat: after the warm-up (the first third: SQLite's page caches and malloc's arenas fill
    up), no sample above 1.2 x the RSS at its end;
  * every job accounted for: each id the daemon gave out is in the ledger, nothing is left
    queued or running once writers stop and long jobs are cancelled, and the ledger holds no
    job it did not give out;
  * PRAGMA integrity_check is "ok" after SIGTERM.

Imports run beside the rest: a bundle of three runs of this daemon's own (re-dated, so each import
stores new rows) posted again and again, with a tampered copy (one checksum wrong) that must be
refused whole; the material map is read (predict, map) while it has too few runs (409) or some.

It prints a JSON summary (the figures docs/security.md reports) and exits 1 if any check fails.
Bounded: at most --max-jobs submissions, --duration seconds, --clients threads.

    python3 tests/soak/soak.py --adhpackd build/server/adhpackd --duration 180
"""
import argparse
import base64
import hashlib
import http.client
import json
import os
import random
import signal
import socket
import sqlite3
import subprocess
import sys
import tempfile
import threading
import time

COLLISION = {"scene": "collision", "collision": {"velocity_m_s": 0.5}}
PULL_OFF = {"scene": "pull_off", "pull_off": {"pull_steps": 20000}}
LONG = {"scene": "deposition", "particles": {"count": 1000}, "deposition": {"adhesion_number": 10},
        "fidelity": {"preset": "reference"}}


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def rss_kib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


class Soak:
    def __init__(self, args):
        self.args = args
        self.port = free_port()
        self.data = tempfile.mkdtemp(prefix="adhpack-soak-")
        self.lock = threading.Lock()
        self.counts = {}        # (kind, status) -> n
        self.unexpected = []    # (kind, status, body head)
        self.ids = set()        # every job id the daemon handed out
        self.long_ids = []
        self.submitted = 0
        self.stop = threading.Event()
        self.proc = None

    # ---- the daemon ----
    def start(self):
        log = open(os.path.join(self.data, "daemon.log"), "w")
        self.proc = subprocess.Popen([self.args.adhpackd, "serve", "--listen", f"127.0.0.1:{self.port}",
                                      "--data", self.data, "--workers", str(self.args.workers),
                                      "--log-level", "warn", "--drain-timeout", "1"], stdout=log, stderr=log)
        deadline = time.time() + 20
        while time.time() < deadline:
            try:
                if self.request("ready", "GET", "/readyz", expect={200}, record=False)[0] == 200:
                    return
            except OSError:
                pass
            time.sleep(0.1)
        raise SystemExit("adhpackd did not become ready")

    # ---- one request, checked against what its kind may answer ----
    def request(self, kind, method, target, body=None, expect=frozenset({200}), record=True, conn=None):
        own = conn is None
        c = conn or http.client.HTTPConnection("127.0.0.1", self.port, timeout=60)
        headers = {}
        if body is not None:
            headers["Content-Type"] = "application/json"
            body = body if isinstance(body, (bytes, str)) else json.dumps(body)
        try:
            c.request(method, target, body=body, headers=headers)
            r = c.getresponse()
            data = r.read()
            status = r.status
        finally:
            if own:
                c.close()
        if record:
            with self.lock:
                self.counts[(kind, status)] = self.counts.get((kind, status), 0) + 1
                if status not in expect:
                    self.unexpected.append((kind, status, data[:200].decode("utf-8", "replace")))
        return status, data

    def submit(self, kind, spec, conn=None):
        with self.lock:
            if self.submitted >= self.args.max_jobs:
                return None
            self.submitted += 1
        status, data = self.request(kind, "POST", "/v1/jobs", spec, expect={200, 202}, conn=conn)
        if status in (200, 202):
            jid = json.loads(data)["id"]
            with self.lock:
                self.ids.add(jid)
            return jid
        return None

    # ---- clients ----
    def reader(self):
        c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=60)
        targets = ["/v1/jobs?limit=50", "/v1/results?format=csv&limit=200", "/v1/results?limit=20", "/healthz", "/metrics",
                   "/v1/eos?points=9", "/v1/mlp", "/v1/phase-diagram?points=5", "/readyz"]
        while not self.stop.is_set():
            try:
                self.request("read", "GET", random.choice(targets), conn=c)
                with self.lock:
                    known = list(self.ids)
                if known:
                    self.request("read-job", "GET", f"/v1/jobs/{random.choice(known)}", conn=c)
            except (OSError, http.client.HTTPException):
                c.close()
                c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=60)
                with self.lock:
                    self.unexpected.append(("read", "connection", "dropped"))

    def writer(self):
        c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=60)
        while not self.stop.is_set():
            spec = dict(random.choice([COLLISION, PULL_OFF]), seed=random.randrange(1, 1 << 31))
            if self.submit("write", spec, conn=c) is None and self.submitted >= self.args.max_jobs:
                break
            self.request("dry-run", "POST", "/v1/jobs?dry_run=true", spec, conn=c)
            # Client mistakes: each must be its 4xx and leave the daemon serving.
            self.request("mistake", "POST", "/v1/jobs", "{", expect={400}, conn=c)
            self.request("mistake", "POST", "/v1/jobs", "[" * 5000 + "]" * 5000, expect={400}, conn=c)
            self.request("mistake", "POST", "/v1/jobs", {"scene": "explode"}, expect={422}, conn=c)
            self.request("mistake", "GET", "/v1/nowhere", expect={404}, conn=c)
            time.sleep(0.05)

    def canceller(self):
        while not self.stop.is_set():
            jid = self.submit("write-long", dict(LONG, seed=random.randrange(1, 1 << 31)))
            if jid is None:
                break
            with self.lock:
                self.long_ids.append(jid)
            self.stop.wait(random.uniform(0.5, 3.0))
            self.request("cancel", "DELETE", f"/v1/jobs/{jid}", expect={200, 202})
            self.request("cancel-finished", "DELETE", f"/v1/jobs/{jid}", expect={202, 409})

    # A bundle record of a finished run of this daemon's, as `adhpack export` writes one.
    def record_of(self, jid):
        job = json.loads(self.request("import-seed", "GET", f"/v1/jobs/{jid}", record=False)[1])
        res = json.loads(self.request("import-seed", "GET", f"/v1/results/{jid}", record=False)[1])
        return {"spec": job["spec"], "spec_hash": job["spec_hash"], "code_version": job["code_version"],
                "seed": job["seed"], "scene": job["scene"], "label": "soak import", "submitter": None,
                "host": "soak", "created_at": job["created_at"], "finished_at": job["finished_at"],
                "origin_job_id": jid, "result": res["result"], "snapshot": None}

    @staticmethod
    def wire_bundle(records, tamper=False):
        text = "".join(json.dumps(r, separators=(",", ":")) + "\n" for r in records).encode()
        digest = hashlib.sha256(text).hexdigest()
        if tamper:
            digest = ("0" if digest[0] != "0" else "1") + digest[1:]
        manifest = {"format": "adhpack-results-bundle", "version": 1, "created_at": "2026-12-01T00:00:00.000Z",
                    "host": "soak", "exported_by": "soak.py", "source": "soak", "records": len(records),
                    "files": [{"path": "results.jsonl", "bytes": len(text), "sha256": digest}]}
        return {"manifest": manifest, "files": {"results.jsonl": base64.b64encode(text).decode()}}

    def importer(self):
        seed = None
        while not self.stop.is_set() and seed is None:
            jid = self.submit("write-import-seed", dict(COLLISION, seed=random.randrange(1, 1 << 31)))
            if jid is None:
                return
            deadline = time.time() + 60
            while time.time() < deadline and not self.stop.is_set():
                st, data = self.request("import-seed", "GET", f"/v1/jobs/{jid}", record=False)
                if st == 200 and json.loads(data)["state"] == "succeeded":
                    seed = self.record_of(jid)
                    break
                time.sleep(0.2)
        k = 0
        while not self.stop.is_set() and seed is not None:
            records = []
            for _ in range(3):
                k += 1
                r = dict(seed, finished_at=f"2026-11-{1 + k // 86400 % 28:02d}T{k // 3600 % 24:02d}:{k // 60 % 60:02d}:{k % 60:02d}.000Z")
                records.append(r)
            status, data = self.request("import", "POST", "/v1/import", self.wire_bundle(records))
            if status == 200:
                with self.lock:
                    for j in json.loads(data).get("jobs", []):
                        self.ids.add(j["id"])
            self.request("import-tampered", "POST", "/v1/import", self.wire_bundle(records, tamper=True), expect={422})
            self.request("predict", "POST", "/v1/predict", LONG, expect={200, 409})
            self.request("material-map", "GET", "/v1/material-map?points=10", expect={200, 409})
            self.stop.wait(0.5)

    def streamer(self):
        while not self.stop.is_set():
            jid = self.submit("write-streamed", dict(PULL_OFF, seed=random.randrange(1, 1 << 31)))
            if jid is None:
                break
            c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=120)
            try:
                c.request("GET", f"/v1/jobs/{jid}/events")
                r = c.getresponse()
                with self.lock:
                    self.counts[("sse", r.status)] = self.counts.get(("sse", r.status), 0) + 1
                    if r.status != 200:
                        self.unexpected.append(("sse", r.status, ""))
                deadline = time.time() + 60
                while time.time() < deadline and not self.stop.is_set():
                    line = r.fp.readline()
                    if not line or line.startswith(b"event: state"):
                        break
            except (OSError, http.client.HTTPException) as e:
                with self.lock:
                    self.unexpected.append(("sse", "connection", str(e)))
            finally:
                c.close()

    # ---- the run ----
    def run(self):
        self.start()
        pid = self.proc.pid
        kinds = [self.reader] * self.args.readers + [self.writer] * self.args.writers_clients + \
                [self.canceller, self.streamer, self.streamer, self.importer]
        threads = [threading.Thread(target=k, daemon=True) for k in kinds]
        t0 = time.time()
        for t in threads:
            t.start()
        samples = []
        while time.time() - t0 < self.args.duration:
            samples.append((time.time() - t0, rss_kib(pid)))
            time.sleep(2)
        self.stop.set()
        for t in threads:
            t.join(timeout=130)
        # Cancel what still runs or waits (the long jobs), then wait for the queue to drain.
        for jid in list(self.ids):
            st, data = self.request("final", "GET", f"/v1/jobs/{jid}", record=False)
            if st == 200 and json.loads(data)["state"] in ("queued", "running") and jid in self.long_ids:
                self.request("final-cancel", "DELETE", f"/v1/jobs/{jid}", expect={200, 202})
        deadline = time.time() + 120
        left = None
        while time.time() < deadline:
            left = [j for j in self.ids
                    if json.loads(self.request("final", "GET", f"/v1/jobs/{j}", record=False)[1])["state"]
                    in ("queued", "running")]
            if not left:
                break
            time.sleep(1)
        elapsed = time.time() - t0
        self.proc.send_signal(signal.SIGTERM)
        self.proc.wait(timeout=60)

        db = sqlite3.connect(os.path.join(self.data, "adhpack.sqlite"))
        integrity = db.execute("PRAGMA integrity_check").fetchone()[0]
        ledger = dict(db.execute("SELECT id, state FROM jobs").fetchall())
        db.close()
        warm = [r for t, r in samples if t <= self.args.duration / 3]
        after = [r for t, r in samples if t > self.args.duration / 3]
        base = warm[-1] if warm else samples[0][1]
        by_state = {}
        for s in ledger.values():
            by_state[s] = by_state.get(s, 0) + 1
        summary = {
            "duration_s": round(elapsed, 1),
            "requests": sum(self.counts.values()),
            "by_kind_and_status": {f"{k} {s}": n for (k, s), n in sorted(self.counts.items(), key=str)},
            "unexpected": self.unexpected[:20],
            "unexpected_count": len(self.unexpected),
            "jobs_given_out": len(self.ids),
            "ledger_jobs_by_state": by_state,
            "jobs_missing_from_ledger": sorted(self.ids - set(ledger))[:20],
            "ledger_jobs_not_given_out": sorted(set(ledger) - self.ids)[:20],
            "jobs_left_unfinished": (left or [])[:20],
            "rss_kib": {"after_warmup": base, "max_after": max(after) if after else base,
                        "end": samples[-1][1], "ratio_max_to_warm": round((max(after) if after else base) / base, 3)},
            "rss_kib_every_10s": [r for i, (t, r) in enumerate(samples) if i % 5 == 0],
            "integrity_check": integrity,
        }
        checks = {
            "no unexpected answers": not self.unexpected,
            "RSS flat within 20 %": summary["rss_kib"]["ratio_max_to_warm"] <= 1.2,
            "every job accounted for": not summary["jobs_missing_from_ledger"] and
                                       not summary["ledger_jobs_not_given_out"] and not left,
            "integrity_check ok": integrity == "ok",
        }
        summary["checks"] = checks
        summary["data_directory"] = self.data
        print(json.dumps(summary, indent=2))
        return all(checks.values())


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--adhpackd", default="build/server/adhpackd")
    p.add_argument("--duration", type=float, default=180, help="seconds of load (default 180)")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--readers", type=int, default=4)
    p.add_argument("--writers-clients", type=int, default=2)
    p.add_argument("--max-jobs", type=int, default=3000)
    args = p.parse_args()
    sys.exit(0 if Soak(args).run() else 1)


if __name__ == "__main__":
    main()
