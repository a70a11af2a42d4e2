#!/usr/bin/env python3
"""Opens an hddcal HTML report in headless Chromium and checks that it works offline.

    check_report.py REPORT.html --min-charts N [--screenshot OUT.png] [--lead ID]

Checks: the page loads from file:// with every network request refused; the browser logs no
console message (errors, warnings or logs from the page); the report script finished
(body data-status="rendered", data-errors="0"); at least N charts, each with data points
(data-points > 0) placed inside the plot area (data-drawn > 0) and drawn pixels (data-ink); no resource is fetched from outside the page
(no src or href attribute to http). With --lead ID, the page's first element has that id (its
data-* attributes printed: what a reader sees first). With --screenshot, a full-page PNG is kept as an artifact.
Prints one line per report and exits non-zero on the first failure. Standard library only.
"""
import argparse
import html.parser
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

MIN_INK = 2000  # pixels: axes alone draw fewer than a chart with data and its labels


def chromium(args, url, profile):
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if not exe:
        sys.exit("check_report: chromium not found (scripts/setup.sh --test installs Debian's chromium)")
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           "--disable-extensions", "--host-resolver-rules=MAP * ~NOTFOUND", f"--user-data-dir={profile}",
           "--enable-logging=stderr", "--v=0", "--hide-scrollbars", "--virtual-time-budget=10000", *args, url]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=180)


class Dom(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.body, self.canvases, self.external = None, [], []
        self.in_main, self.lead = False, None  # the first element inside <main id="report">

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if self.in_main and self.lead is None:
            self.lead = a
        if tag == "main" and a.get("id") == "report":
            self.in_main = True
        if tag == "body" and self.body is None:
            self.body = a
        elif tag == "canvas":
            self.canvases.append(a)
        for key in ("src", "href"):
            if re.match(r"\s*(https?:)?//", a.get(key) or ""):
                self.external.append(f"<{tag} {key}={a[key]}>")


def fail(report, why):
    print(f"FAIL {report}: {why}")
    sys.exit(1)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("report")
    p.add_argument("--min-charts", type=int, required=True)
    p.add_argument("--screenshot")
    p.add_argument("--lead", help="the id the page's first element must have; its data-* attributes are printed")
    a = p.parse_args()
    path = pathlib.Path(a.report).resolve()
    url = path.as_uri()
    with tempfile.TemporaryDirectory() as profile:
        r = chromium(["--window-size=1280,1000", "--dump-dom"], url, profile)
    if r.returncode != 0:
        fail(path.name, f"chromium exited {r.returncode}: {r.stderr[-500:]}")
    console = [l for l in r.stderr.splitlines() if "CONSOLE" in l]
    if console:
        fail(path.name, "console messages: " + " | ".join(console[:5]))
    dom = Dom()
    dom.feed(r.stdout)
    body = dom.body or {}
    if body.get("data-status") != "rendered":
        fail(path.name, f"report script did not finish (data-status={body.get('data-status')})")
    if body.get("data-errors") != "0":
        fail(path.name, f"{body.get('data-errors')} script errors")
    if dom.external:
        fail(path.name, "external resources: " + ", ".join(dom.external))
    n = len(dom.canvases)
    if n < a.min_charts or int(body.get("data-charts", 0)) != n:
        fail(path.name, f"{n} charts ({body.get('data-charts')} made), at least {a.min_charts} expected")
    for i, c in enumerate(dom.canvases):
        points, drawn, ink = (int(c.get(k, 0)) for k in ("data-points", "data-drawn", "data-ink"))
        if points == 0 or drawn == 0 or ink < MIN_INK:
            fail(path.name, f"chart {i + 1} has {points} data points, {drawn} inside the plot area, {ink} drawn pixels")
    if a.lead:
        lead = dom.lead or {}
        if lead.get("id") != a.lead:
            fail(path.name, f"the page leads with {lead.get('id')!r}, not {a.lead!r}")
        print("lead " + a.lead + " " + " ".join(f"{k}={v}" for k, v in sorted(lead.items()) if k.startswith("data-")))
    if a.screenshot:
        height = min(int(body.get("data-height", 4000)) + 20, 16000)
        with tempfile.TemporaryDirectory() as profile:
            s = chromium([f"--window-size=1280,{height}", f"--screenshot={pathlib.Path(a.screenshot).resolve()}"], url, profile)
        if s.returncode != 0 or not pathlib.Path(a.screenshot).is_file():
            fail(path.name, "no screenshot: " + s.stderr[-300:])
    drawn_min = min(int(c["data-drawn"]) for c in dom.canvases)
    print(f"ok {path.name}: {n} charts rendered with data (fewest points in a plot area {drawn_min}), no console messages, "
          f"no external resources" + (f"; screenshot {a.screenshot}" if a.screenshot else ""))


if __name__ == "__main__":
    main()
