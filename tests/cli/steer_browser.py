#!/usr/bin/env python3
"""hddcal steer in a real browser: headless Chromium driven by its DevTools protocol.

A simulated job (simulate --job) is drilled again into a folder that grows: its stations appended
a few rows at a time, each coil's log appearing once the bore has passed it, and a utility (a
line 1.5 m below the plan, across it, 200 m on) listed in JOB.json. `steer` serves the folder on
the loopback; the page must
  - follow: the md it shows is the last complete row's within 2 s of the row's arrival;
  - show each coil's verdict once its log is there;
  - sound the utility's alarm (caution or stop) once the bore nears it;
  - wait for a half-written last row (the md stays at the row before, no error);
  - report a malformed row on the page, keep the last good state, and clear once it is fixed;
and the page has no console error and fetches nothing but from the server.

    steer_browser.py HDDCAL_BINARY
"""
import csv
import json
import os
import pathlib
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

import websocket

BIN = sys.argv[1]
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
checks = {"passed": 0, "failed": 0}


def ok(what, cond, detail=""):
    if cond:
        checks["passed"] += 1
        print(f"ok: {what}")
    else:
        checks["failed"] += 1
        print(f"FAIL: {what} {detail}")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Page:
    """One page target over the DevTools protocol: commands, and the events it sends."""

    def __init__(self, port):
        for _ in range(100):
            try:
                targets = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=1))
                page = next(t for t in targets if t["type"] == "page")
                break
            except Exception:
                time.sleep(0.1)
        self.ws = websocket.create_connection(page["webSocketDebuggerUrl"], timeout=10, suppress_origin=True)
        self.next_id, self.events = 0, []

    def send(self, method, **params):
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            m = json.loads(self.ws.recv())
            if m.get("id") == self.next_id:
                return m.get("result", {})
            self.events.append(m)

    def value(self, expression):
        r = self.send("Runtime.evaluate", expression=expression, returnByValue=True)
        return r.get("result", {}).get("value")

    def wait(self, expression, seconds):
        """Polls `expression` until it is true; the time it took, or None."""
        start = time.monotonic()
        while time.monotonic() - start < seconds:
            if self.value(expression):
                return time.monotonic() - start
            time.sleep(0.05)
        return None


def main():
    tmp = pathlib.Path(tempfile.mkdtemp())
    procs = []
    try:
        run([BIN, "simulate", "--job", tmp / "full", "--seed", "11", "--job-length", "400"])
        live = tmp / "live"
        shutil.copytree(tmp / "full", live)
        job = json.load(open(live / "job.json"))
        rows = open(tmp / "full" / "stations.csv").read().splitlines(keepends=True)
        truth = json.load(open(tmp / "full" / "truth.json"))["stations"]
        # A utility 1.5 m below the design, across it, where the bore reaches 200 m.
        t = min(truth, key=lambda s: abs(s["md_m"] - 200.0))
        with open(live / "gas.csv", "w") as f:
            f.write("north_m,east_m,tvd_m,sigma_m\n")
            for d in (-30.0, 30.0):
                f.write(f"{t['north_m'] + d},{t['east_m'] - d},{t['tvd_m'] + 1.5},0.05\n")
        job["utilities"] = [{"name": "gas main", "line": "gas.csv"}]
        json.dump(job, open(live / "job.json", "w"))
        coil_md = [c["md_m"] for c in job["coils"]]
        logs = [live / c["log"] for c in job["coils"]]
        for log in logs:
            log.unlink()
        md_col = rows[0].strip().split(",").index("md_m")
        write = lambda n: open(live / "stations.csv", "w").writelines(rows[: n + 1])
        write(6)
        port, dev = free_port(), free_port()
        steer = subprocess.Popen([BIN, "steer", live / "job.json", "--port", str(port), "--poll", "0.1"],
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        procs.append(steer)
        profile = tmp / "profile"
        chrome = subprocess.Popen([CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu", f"--remote-debugging-port={dev}",
                                   f"--user-data-dir={profile}", "--no-first-run", "about:blank"],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        procs.append(chrome)
        page = Page(dev)
        for domain in ("Page", "Runtime", "Network", "Log"):
            page.send(f"{domain}.enable")
        page.send("Page.navigate", url=f"http://127.0.0.1:{port}/")
        shown = "Number((document.querySelector('#offsets tr:nth-child(2) td') || {}).textContent?.split(' ')[0])"
        md_of = lambda n: float(rows[n].split(",")[md_col])
        at = lambda md: f"Math.abs({shown} - {md}) < 0.006"  # the page writes md to 0.01 m
        ok("the page shows the first stations", page.wait(at(md_of(6)), 10) is not None,
           page.value(shown))
        ok("no alarm while the bore is far from the utility",
           page.wait("document.querySelector('#utilities td.clear') !== null", 5) is not None and
           page.value("document.querySelector('#utilities td.stop, #utilities td.caution') === null"))
        # Drilled on: a few rows at a time, each coil's log once the bore has passed it.
        worst, n, coils_seen = 0.0, 6, 0
        while md_of(n) < 150 and n + 4 < len(rows) - 1:
            n += 4
            write(n)
            for i, md in enumerate(coil_md):
                if md <= md_of(n) and not logs[i].exists():
                    shutil.copy(tmp / "full" / job["coils"][i]["log"], logs[i])
            took = page.wait(at(md_of(n)), 5)
            worst = max(worst, took if took is not None else 99.0)
        ok(f"the page follows each new row within 2 s (worst {worst:.2f} s)", worst <= 2.0)
        reached = sum(1 for md in coil_md if md <= md_of(n))
        got = page.wait(f"document.querySelectorAll('#coils tr').length - 1 >= {reached}", 5)
        ok(f"each coil's verdict once its log is there ({reached})", reached > 0 and got is not None,
           page.value("document.querySelector('#coils').innerText"))
        # On to the utility: its alarm.
        while md_of(n) < 215 and n + 4 < len(rows) - 1:
            n += 4
            write(n)
            page.wait(at(md_of(n)), 5)
        alarm = page.wait("document.querySelector('#utilities td.stop, #utilities td.caution') !== null", 5)
        ok("the utility's alarm once the bore nears it", alarm is not None, page.value("document.querySelector('#utilities').innerText"))
        # A half-written row waits for the rest.
        with open(live / "stations.csv", "a") as f:
            f.write(rows[n + 1][: len(rows[n + 1]) // 2])
        time.sleep(1.0)
        ok("a half-written row waits (the md stays, no error)",
           page.value(at(md_of(n))) and page.value("document.querySelector('#error').hidden") is True)
        with open(live / "stations.csv", "a") as f:
            f.write(rows[n + 1][len(rows[n + 1]) // 2:])
        n += 1
        ok("the row once complete is taken", page.wait(at(md_of(n)), 3) is not None)
        # A malformed row: reported, the last good state kept; cleared once fixed.
        with open(live / "stations.csv", "a") as f:
            f.write("not,a,row\n")
        err = page.wait("!document.querySelector('#error').hidden", 3)
        ok("a malformed row is reported on the page", err is not None)
        ok("and the last good state stays", page.value(at(md_of(n))))
        write(n + 1)
        ok("fixed, the error clears and the page follows",
           page.wait(f"document.querySelector('#error').hidden && {at(md_of(n + 1))}", 3) is not None)
        # Nothing but the server; no console error.
        requests = [e["params"]["request"]["url"] for e in page.events if e.get("method") == "Network.requestWillBeSent"]
        outside = [u for u in requests if not u.startswith(f"http://127.0.0.1:{port}/")]
        ok(f"the page fetched only from the server ({len(requests)} requests)", requests and not outside, outside)
        errors = [e for e in page.events if e.get("method") == "Runtime.exceptionThrown" or
                  (e.get("method") == "Runtime.consoleAPICalled" and e["params"]["type"] == "error") or
                  (e.get("method") == "Log.entryAdded" and e["params"]["entry"]["level"] == "error")]
        ok("no console errors", not errors, errors[:3])
        # The same page written with its state by `job --report` (OUT_DIR/steer.html): the job's
        # end shown from the file alone, nothing asked of any server, no console error.
        run([BIN, "job", tmp / "full" / "job.json", "-o", tmp / "out", "--report", "-q"])
        page.events.clear()
        page.send("Page.navigate", url=(tmp / "out" / "steer.html").as_uri())
        ok("job --report's steer.html shows the job's end", page.wait(at(md_of(len(rows) - 1)), 5) is not None,
           page.value(shown))
        ok("steer.html says it is the state as of the report",
           page.value("document.querySelector('#link').textContent") == "as of the report")
        requests = [e["params"]["request"]["url"] for e in page.events if e.get("method") == "Network.requestWillBeSent"]
        ok(f"steer.html fetched nothing but itself ({len(requests)} requests)",
           all(u.startswith("file://") for u in requests), requests)
        errors = [e for e in page.events if e.get("method") == "Runtime.exceptionThrown" or
                  (e.get("method") == "Runtime.consoleAPICalled" and e["params"]["type"] == "error")]
        ok("steer.html: no console errors", not errors, errors[:3])
    finally:
        for p in procs:
            p.terminate()
            try:
                p.wait(5)
            except subprocess.TimeoutExpired:
                p.kill()
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"{checks['passed']} passed, {checks['failed']} failed")
    return 0 if checks["failed"] == 0 and checks["passed"] > 0 else 1


def run(args):
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{args}: {r.stderr}")


if __name__ == "__main__":
    sys.exit(main())
