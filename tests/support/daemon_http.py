"""One HTTP request to an adhpackd on loopback, for the Python drivers of the daemon
(tests/server/slurm/slurm_executor_test.py, tests/bench/reproduction/campaign.py). Python 3
standard library only; the drivers put this folder on sys.path."""
import http.client
import json


def request(port, method, target, body=None, timeout=30):
    """(HTTP status, the raw body) of METHOD target on 127.0.0.1:port; `body` goes as JSON."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout)
    headers = {"Content-Type": "application/json"} if body is not None else {}
    try:
        conn.request(method, target, body=json.dumps(body) if body is not None else None, headers=headers)
        r = conn.getresponse()
        return r.status, r.read()
    finally:
        conn.close()
