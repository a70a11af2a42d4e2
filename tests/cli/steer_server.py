#!/usr/bin/env python3
"""hddcal steer's server: safe by default, and under load (the loopback only, bounded in count
and time).

  - it serves its page, its state and the job's outputs; any other path is 404 (a path out of
    the outputs included), any other method 405;
  - beyond the loopback it will not start without a token, and with one every request needs it;
  - a bounded number of clients follow the events: one more is refused (503);
  - CLIENTS clients (20) follow the events for SECONDS (8 here; 60 for the record) while a
    station arrives every 0.4 s: each sees every state from its first to the last (no update
    missed), and the server's memory stays flat (its resident size in the second half of the
    run within 8 MB of its first half's).

    steer_server.py HDDCAL_BINARY [SECONDS] [CLIENTS]
"""
import json
import os
import pathlib
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time
import urllib.error
import urllib.request

BIN = sys.argv[1]
SECONDS = float(sys.argv[2]) if len(sys.argv) > 2 else 8.0
CLIENTS = int(sys.argv[3]) if len(sys.argv) > 3 else 20
checks = {"passed": 0, "failed": 0}


def ok(what, cond, detail=""):
    checks["passed" if cond else "failed"] += 1
    print(("ok: " if cond else "FAIL: ") + what + ("" if cond else f" {detail}"))


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def status(url, method="GET", headers=None):
    try:
        with urllib.request.urlopen(urllib.request.Request(url, method=method, headers=headers or {}), timeout=5) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        return e.code, b""


def start(args, port):
    p = subprocess.Popen([BIN, "steer", *map(str, args), "--port", str(port), "--poll", "0.1"], stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True)
    for _ in range(100):
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
            return p
        except OSError:
            time.sleep(0.05)
    return p


def stop(p):
    p.terminate()
    try:
        p.wait(5)
    except subprocess.TimeoutExpired:
        p.kill()


def follow(url, seen, until):
    """An event stream's versions, until `until`."""
    try:
        with urllib.request.urlopen(url, timeout=2) as r:
            for line in r:
                if line.startswith(b"data: "):
                    seen.append(json.loads(line[6:])["version"])
                if time.monotonic() > until:
                    return
    except (socket.timeout, TimeoutError):  # no new state within 2 s
        if time.monotonic() <= until:
            seen.append("error: no state within 2 s")
    except Exception as e:  # the server stopped
        seen.append(f"error: {e}")


def rss_kb(pid):
    for line in open(f"/proc/{pid}/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return 0


def main():
    tmp = pathlib.Path(tempfile.mkdtemp())
    try:
        # Long enough for a station every 0.4 s all through the load (600 m: 63 stations).
        length = max(600, int(SECONDS / 0.4 * 10 + 200))
        r = subprocess.run([BIN, "simulate", "--job", tmp / "full", "--seed", "12", "--job-length", str(length)],
                           capture_output=True)
        assert r.returncode == 0, r.stderr
        live = tmp / "live"
        shutil.copytree(tmp / "full", live)
        rows = open(tmp / "full" / "stations.csv").read().splitlines(keepends=True)
        write = lambda n: open(live / "stations.csv", "w").writelines(rows[: n + 1])
        write(8)
        port = free_port()
        p = start([live / "job.json"], port)
        base = f"http://127.0.0.1:{port}"
        time.sleep(1.0)
        code, body = status(base + "/")
        ok("the page", code == 200 and b"<html" in body, code)
        code, body = status(base + "/state")
        ok("the state", code == 200 and json.loads(body)["format"] == "hddcal.steer.v1", code)
        code, body = status(base + "/files/path.csv")
        ok("the job's path", code == 200 and body.startswith(b"md,north_m"), code)
        ok("a path out of the outputs: 404", status(base + "/files/..%2F..%2Fetc%2Fpasswd")[0] == 404)
        ok("another path: 404", status(base + "/job.json")[0] == 404)
        ok("read-only: POST refused (405)", status(base + "/state", "POST")[0] == 405)
        ok("read-only: DELETE refused (405)", status(base + "/files/path.csv", "DELETE")[0] == 405)
        stop(p)
        # Beyond the loopback: a token or no start.
        r = subprocess.run([BIN, "steer", live / "job.json", "--bind", "0.0.0.0", "--port", str(free_port())],
                           capture_output=True, text=True, timeout=10)
        ok("beyond the loopback without a token: refused in one line",
           r.returncode != 0 and len(r.stderr.strip().splitlines()) == 1 and "token" in r.stderr, r.stderr)
        port = free_port()
        p = start([live / "job.json", "--bind", "0.0.0.0", "--token", "s3cret", "--max-clients", "2"], port)
        base = f"http://127.0.0.1:{port}"
        time.sleep(0.5)
        ok("with a token: a request without it 401", status(base + "/state")[0] == 401)
        ok("with it in the query 200", status(base + "/state?token=s3cret")[0] == 200)
        ok("with it as a bearer 200", status(base + "/state", headers={"Authorization": "Bearer s3cret"})[0] == 200)
        until = time.monotonic() + 3
        held = [[], []]
        threads = [threading.Thread(target=follow, args=(base + "/events?token=s3cret", held[i], until)) for i in range(2)]
        for t in threads:
            t.start()
        time.sleep(0.5)
        ok("one client beyond --max-clients 2: 503", status(base + "/events?token=s3cret")[0] == 503)
        for t in threads:
            t.join()
        stop(p)
        # Load: CLIENTS clients while stations arrive.
        write(8)
        port = free_port()
        p = start([live / "job.json"], port)
        time.sleep(1.0)
        until = time.monotonic() + SECONDS
        seen = [[] for _ in range(CLIENTS)]
        threads = [threading.Thread(target=follow, args=(f"http://127.0.0.1:{port}/events", seen[i], until + 1.5))
                   for i in range(CLIENTS)]
        for t in threads:
            t.start()
        n, memory = 8, []
        while time.monotonic() < until and n + 1 < len(rows):
            n += 1
            write(n)
            memory.append(rss_kb(p.pid))
            time.sleep(0.4)
        for t in threads:
            t.join()
        final = json.loads(status(f"http://127.0.0.1:{port}/state")[1])["version"]
        stop(p)
        missed = []
        for s in seen:
            v = [x for x in s if isinstance(x, int)]
            if not v or v[-1] != final or any(b - a != 1 for a, b in zip(v, v[1:])) or len(v) != len(s):
                missed.append(s[-5:])
        ok(f"{CLIENTS} clients for {SECONDS:g} s, {n - 8} stations: every state seen by every client (last {final})",
           not missed, missed[:3])
        half = len(memory) // 2
        if "ASAN_OPTIONS" in os.environ:  # ASan's quarantine keeps freed memory: measured in the Release run
            print(f"memory under ASan: {max(memory) / 1024:.1f} MB (not checked)")
        elif half:
            grow = max(memory[half:]) - max(memory[:half])
            ok(f"memory flat: {max(memory[:half]) / 1024:.1f} MB then {max(memory[half:]) / 1024:.1f} MB", grow < 8 * 1024)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"{checks['passed']} passed, {checks['failed']} failed")
    return 0 if checks["failed"] == 0 and checks["passed"] > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
