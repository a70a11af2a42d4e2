#!/usr/bin/python3
"""Reruns the tables of docs/results.md from their seeds and writes them into it.

    scripts/results.py [--bin build/bin/hddcal] [--section NAME ...] [--write] [--list]

Each section is a function below that runs the project's own binary (`hddcal simulate ...`,
`hddcal job ...`, `hddcal path ...`) on seeded inputs, compares with the simulators' truth and
returns a Markdown block. docs/results.md holds each block between the markers
`<!-- results.py: NAME -->` and `<!-- /results.py: NAME -->`; with --write the blocks are
replaced in place (the prose around them stays), without it they are printed. Everything is
seeded: the same binary gives the same tables. Long: the default set takes a few minutes on
2 cores (the tests run a seeded sample of each, with the same bounds).

Needs Debian's /usr/bin/python3 with python3-numpy (scripts/setup.sh --test installs it).
"""
import argparse
import csv
import json
import math
import pathlib
import random
import re
import subprocess
import sys
import tempfile

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "results.md"
SECTIONS = {}


def section(name):
    def register(fn):
        SECTIONS[name] = fn
        return fn
    return register


def run(args, **kw):
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True, **kw)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, args))}: exit {r.returncode}: {r.stderr.strip()[-400:]}")
    return r.stdout


def covariance(row):
    f = lambda k: float(row[k])
    return np.array([[f("nn_m2"), f("ne_m2"), f("nv_m2")], [f("ne_m2"), f("ee_m2"), f("ev_m2")],
                     [f("nv_m2"), f("ev_m2"), f("vv_m2")]])


class Tally:
    """Per station: the horizontal error, and whether the 95 % interval along the hole, laterally
    and vertically (each 1-D) and the 95 % region of the cross-section (2-D) hold the truth; the
    3-D squared normalised error."""

    def __init__(self):
        self.horizontal, self.d2, self.cross, self.inside = [], [], [], [[], [], []]

    def add(self, e, C, inc_deg, az_deg):
        i, a = math.radians(inc_deg), math.radians(az_deg)
        t = np.array([math.sin(i) * math.cos(a), math.sin(i) * math.sin(a), math.cos(i)])
        lateral = np.array([-math.sin(a), math.cos(a), 0.0])
        up = np.cross(t, lateral)
        up /= np.linalg.norm(up)
        for k, u in enumerate((t, lateral, up)):
            self.inside[k].append(abs(u @ e) <= 1.959964 * math.sqrt(u @ C @ u))
        P = np.vstack([lateral, up])
        e2, C2 = P @ e, P @ C @ P.T
        self.cross.append(e2 @ np.linalg.solve(C2, e2) <= 5.991465)
        self.d2.append(e @ np.linalg.solve(C, e))
        self.horizontal.append(float(np.linalg.norm(e[:2])))

    def row(self, label):
        h = np.array(self.horizontal)
        pct = lambda v: f"{100 * np.mean(v):.1f} %"
        return (f"| {label} | {len(h)} | {np.median(h):.3f} m | {np.percentile(h, 95):.3f} m | {h.max():.3f} m | "
                f"{pct(self.cross)} | {pct(self.inside[0])} | {pct(self.inside[1])} | {pct(self.inside[2])} | "
                f"{np.mean(self.d2):.2f} |")


SEEDS_INTERSECTS = range(200, 260)

HEADER = ("| | stations | horizontal error, median | 95th | largest | 95 % cross-section region holds | "
          "95 % along | lateral | vertical | mean d² (3 expected) |\n|---|---|---|---|---|---|---|---|---|---|")


def tool_in_hole_draw(seed):
    """The held-out ranges of the tool in the hole, one draw per seed: the housing's sag σ
    0.15–0.3° (× sin I), its tilt 0.05–0.1° per station, the md stretched 0.02–0.1 % and off
    by 1–3 cm per station."""
    r = random.Random(seed)
    return {"sag": r.uniform(0.15, 0.3), "tilt": r.uniform(0.05, 0.1), "stretch": r.uniform(2e-4, 1e-3),
            "md": r.uniform(0.01, 0.03)}


def job_tally(binary, seeds, tool, tmp):
    tally, refused = Tally(), []
    tally.survey, tally.tvd = [], []
    for seed in seeds:
        d = pathlib.Path(tmp) / f"job{seed}{'t' if tool else ''}"
        extra = []
        if tool:
            x = tool_in_hole_draw(seed)
            extra = ["--job-tool-sag", x["sag"], "--job-tool-misalignment", x["tilt"], "--job-md-stretch", x["stretch"],
                     "--job-md-error", x["md"]]
        run([binary, "simulate", "--job", d / "j", "--seed", seed, *extra])
        try:
            run([binary, "job", d / "j" / "job.json", "-o", d / "out"])
        except RuntimeError as e:
            refused.append(f"seed {seed}: {e}")
            continue
        truth = json.load(open(d / "j" / "truth.json"))["stations"]
        by_md = {}
        for t in truth:
            by_md[round(t["md_m"], 3)] = t
        rows = list(csv.DictReader(open(d / "out" / "path.csv")))
        # The path's rows: the stations that pass their checks, in order; matched to the truth by
        # their survey row's place (the recorded md differs from the true one).
        survey = list(csv.DictReader(open(d / "out" / "survey.csv")))
        kept = [i for i, s in enumerate(survey) if s.get("pass", "pass") == "pass" and not s.get("failed_checks")]
        for i, p in zip(kept, rows[-len(kept):]):
            t = truth[i]
            e = np.array([float(p["north_m"]) - t["north_m"], float(p["east_m"]) - t["east_m"],
                          float(p["tvd_m"]) - t["tvd_m"]])
            tally.add(e, covariance(p), float(p["inclination_deg"]), float(p["azimuth_true_deg"]))
            tally.tvd.append(abs(e[2]))
            tally.survey.append(math.hypot(float(p["survey_north_m"]) - t["north_m"], float(p["survey_east_m"]) - t["east_m"]))
    return tally, refused


@section("montecarlo")
def montecarlo(binary, tmp):
    """`hddcal montecarlo --runs 500 --seed 1`: ml and the paper's method against the Cramér–Rao bound."""
    out = run([binary, "montecarlo", "--runs", 500, "--seed", 1])
    lines = ["| triad | angle | CRB (deg) | ml RMS | ml/CRB | ml 2σ coverage | paper RMS | paper/CRB | paper 2σ coverage |",
             "|---|---|---|---|---|---|---|---|---|"]
    for line in out.splitlines():
        f = line.split()
        if len(f) == 9 and f[0] in ("acc", "mag1", "mag2"):
            lines.append(f"| {f[0]} | {f[1]} | {f[2]} | {f[3]} | {f[4]} | {f[5].replace('%', ' %')} | {f[6]} | {f[7]} | "
                         f"{f[8].replace('%', ' %')} |")
    worst = [l for l in out.splitlines() if "worst-angle" in l]
    return "\n".join(lines) + "\n\n" + "; ".join(w.strip() for w in worst) + ".\n"


@section("jobs")
def jobs(binary, tmp):
    """`hddcal job` on 40 simulated jobs (seeds 100–139) without the tool in the hole: fused and survey alone."""
    t, refused = job_tally(binary, range(100, 140), False, tmp)
    h, s = np.array(t.horizontal), np.array(t.survey)
    return (f"| 40 jobs (seeds 100–139), {len(h):,} stations | fused path | survey alone |\n|---|---|---|\n"
            f"| horizontal error, median | {np.median(h):.3f} m | {np.median(s):.2f} m |\n"
            f"| horizontal error, 95th percentile | {np.percentile(h, 95):.3f} m | {np.percentile(s, 95):.2f} m |\n"
            f"| horizontal error, largest | {h.max():.3f} m | |\n"
            f"| TVD error, largest | {max(t.tvd):.3f} m | |\n"
            f"| 95 % region in the bore's cross-section holds | {100 * np.mean(t.cross):.1f} % (mean 3-D squared "
            f"normalised error {np.mean(t.d2) / 3:.2f} of its expected value) | |\n"
            f"\nRefused: {len(refused)}.\n")


@section("jobs-tool-in-hole")
def jobs_tool_in_hole(binary, tmp):
    """`hddcal job` on 40 simulated jobs (seeds 100–139), with and without the tool in the hole."""
    seeds = range(100, 140)
    lines = [HEADER]
    notes = []
    for tool, label in ((True, "tool in the hole (drawn per job)"), (False, "no tool-in-hole error")):
        tally, refused = job_tally(binary, seeds, tool, tmp)
        lines.append(tally.row(label))
        notes += refused
    text = "\n".join(lines) + "\n"
    text += f"\n40 jobs each (seeds 100–139); refused: {len(notes)}" + ("".join(f"\n- {n}" for n in notes)) + "\n"
    return text


@section("crossings-tool-in-hole")
def crossings_tool_in_hole(binary, tmp):
    """`simulate --crossing` + `path --fixes` on 30 crossings (seeds 500–529) with the tool in the hole."""
    lines = [HEADER]
    for tool, label in ((True, "tool in the hole (drawn per crossing)"), (False, "no tool-in-hole error")):
        tally = Tally()
        for seed in range(500, 530):
            p = pathlib.Path(tmp) / f"x{seed}{'t' if tool else ''}"
            extra = []
            if tool:
                x = tool_in_hole_draw(seed)
                extra = ["--tool-sag", x["sag"], "--tool-misalignment", x["tilt"], "--md-error", x["md"]]
            run([binary, "simulate", "--crossing", p, "--seed", seed, "--heading", (12 * seed) % 360, *extra])
            tie = json.load(open(f"{p}.truth.json"))["tie_on"]
            tie_on = f"{tie['md']},{tie['inclination_deg']},{tie['azimuth_true_deg']},0,0,0"
            run([binary, "path", f"{p}.stations.csv", "--model", f"{p}.model.csv", "--reference", f"{p}.reference.json",
                 "--tie-on", tie_on, "--fixes", f"{p}.fixes.csv", "-o", f"{p}.path.csv"])
            truth = json.load(open(f"{p}.truth.json"))["stations"]
            rows = list(csv.DictReader(open(f"{p}.path.csv")))[-len(truth):]
            for t, r in zip(truth, rows):
                e = np.array([float(r["north_m"]) - t["north_m"], float(r["east_m"]) - t["east_m"],
                              float(r["tvd_m"]) - t["tvd_m"]])
                tally.add(e, covariance(r), float(r["inclination_deg"]), float(r["azimuth_true_deg"]))
        lines.append(tally.row(label))
    return "\n".join(lines) + "\n\n30 crossings each (seeds 500–529, headings 12° × seed).\n"


def meeting_error(binary, p, truth, ranging, d):
    """`intersect` on a simulated intersect PREFIX `p` with RANGING `ranging` into folder `d` (a.csv,
    b.csv, m.json): B − A less the truth's, and its squared normalised error."""
    tie = lambda t: f"{t['md']},{t['inclination_deg']},{t['azimuth_true_deg']},{t['north_m']},{t['east_m']},{t['tvd_m']}"
    run([binary, "intersect", f"{p}.a.stations.csv", f"{p}.b.stations.csv", "--model", f"{p}.model.csv",
         "--reference", f"{p}.reference.json", "--tie-on-a", tie(truth["tie_on_a"]), "--tie-on-b",
         tie(truth["tie_on_b"]), "--ranging", ranging, "-o", d / "a.csv", "--path-b", d / "b.csv", "--meeting", d / "m.json"])
    m = json.load(open(d / "m.json"))
    e = np.array([m["b_minus_a"][k] for k in ("north_m", "east_m", "tvd_m")]) - np.array(truth["b_minus_a"])
    return e, e @ np.linalg.solve(np.array(m["b_minus_a"]["covariance_m2"]), e)


@section("intersects")
def intersects(binary, tmp):
    """`simulate --intersect` + `intersect` on 60 intersects (seeds 200–259, designs 800–1600 m, ends
    4–29 m apart) with the drawn fixes, with and without the tool in the hole: B − A against the
    truth, and every station of both bores in their last 100 m."""
    lines = []
    rows_out = [HEADER.replace("| | stations |", "| stations of both bores in their last 100 m | stations |")]
    for tool, label in ((True, "tool in the hole (drawn per intersect)"), (False, "no tool-in-hole error")):
        errs, survey, d2, inside, tally = [], [], [], 0, Tally()
        for seed in SEEDS_INTERSECTS:
            r = random.Random(seed)
            d = pathlib.Path(tmp) / f"d{seed}{'t' if tool else ''}"
            d.mkdir()
            p = d / "s"
            extra = []
            if tool:
                x = tool_in_hole_draw(seed)
                extra = ["--tool-sag", x["sag"], "--tool-misalignment", x["tilt"], "--md-error", x["md"]]
            run([binary, "simulate", "--intersect", p, "--seed", seed, "--length", round(r.uniform(800, 1600)),
                 "--gap", round(r.uniform(4, 29), 1), *extra])
            truth = json.load(open(f"{p}.truth.json"))
            e, x = meeting_error(binary, p, truth, f"{p}.ranging.csv", d)
            errs.append(float(np.linalg.norm(e)))
            d2.append(x)
            inside += x <= 7.814728
            for bore, name in (("a", "a.csv"), ("b", "b.csv")):
                t = truth[bore]
                rows = list(csv.DictReader(open(d / name)))[-len(t):]
                end = t[-1]["md_m"]
                for tt, row in zip(t, rows):
                    if tt["md_m"] < end - 100:
                        continue
                    e = np.array([float(row["north_m"]) - tt["north_m"], float(row["east_m"]) - tt["east_m"],
                                  float(row["tvd_m"]) - tt["tvd_m"]])
                    tally.add(e, covariance(row), float(row["inclination_deg"]), float(row["azimuth_true_deg"]))
        errs = np.array(errs)
        lines.append(f"| {label} | {np.median(errs):.3f} m | {np.percentile(errs, 95):.3f} m | {errs.max():.3f} m | "
                     f"{100 * inside / len(errs):.1f} % | {np.mean(d2):.2f} |")
        rows_out.append(tally.row(label))
    return ("| 60 intersects (seeds 200–259), B − A | median | 95th | largest | 95 % region holds | mean d² (3 expected) |\n"
            "|---|---|---|---|---|---|\n" + "\n".join(lines) + "\n\n" + "\n".join(rows_out) + "\n")


@section("intersects-raw")
def intersects_raw(binary, tmp):
    """The chain from the raw recordings: `simulate --intersect --raw`, `calibrate`, `track --ranging-out`,
    `intersect`, on 30 intersects (seeds 300–329): B − A against the truth, its d²."""
    errs, d2, inside, fixes, refused = [], [], 0, 0, 0
    for seed in range(300, 330):
        r = random.Random(seed)
        d = pathlib.Path(tmp) / f"i{seed}"
        d.mkdir()
        p = d / "r"
        run([binary, "simulate", "--intersect", p, "--seed", seed, "--length", round(r.uniform(800, 1600)),
             "--gap", round(r.uniform(4, 29), 1), "--raw"])
        run([binary, "calibrate", f"{p}.unit.procedure.csv", "-o", d / "cal.json"])
        ranging = list(csv.reader(open(f"{p}.ranging.csv")))
        md_b = ranging[1][1]
        rows = [ranging[0]]
        for log in sorted(d.glob("r.ranging-*.tracklog.csv")):
            out = d / f"fix.{log.name}"
            try:
                run([binary, "track", log, "--calibration", d / "cal.json", "--reference", f"{p}.reference.json",
                     "--ranging-out", out, "--md-b", md_b, "-o", d / f"t.{log.name}"])
            except RuntimeError:
                refused += 1  # the tracker's refusal (no epoch ok): no fix from this log
                continue
            rows += list(csv.reader(open(out)))[1:]
        with open(d / "raw.ranging.csv", "w", newline="") as f:
            csv.writer(f, lineterminator="\n").writerows(rows)
        truth = json.load(open(f"{p}.truth.json"))
        e, x = meeting_error(binary, p, truth, d / "raw.ranging.csv", d)
        errs.append(float(np.linalg.norm(e)))
        d2.append(x)
        inside += x <= 7.814728
        fixes += len(rows) - 1
    errs = np.array(errs)
    return ("| 30 intersects from the raw recordings (seeds 300–329) | B − A |\n|---|---|\n"
            f"| error, median | {np.median(errs):.3f} m |\n| 95th percentile | {np.percentile(errs, 95):.3f} m |\n"
            f"| largest | {errs.max():.3f} m |\n| 95 % region holds | {100 * inside / len(errs):.1f} % |\n"
            f"| mean d² (3 expected) | {np.mean(d2):.2f} |\n\n{fixes} ranging fixes; {refused} logs the tracker "
            "refused (no epoch ok: no fix).\n")


BOULDER = ROOT / "tests" / "data" / "geomag" / "iaga2002"
BOULDER_DAYS = f"{BOULDER / 'bou20141101vmin.min'},{BOULDER / 'bou20141102vmin.min'}"


def field_jobs(binary, tmp, record, start):
    """The survey alone's exit error on 20 jobs (seeds 100–119) drilled under `record` from `start`, four ways."""
    modes = {"WMM": (False, False), "WMM and base station": (False, True), "reference shots": (True, False),
             "reference shots and base station": (True, True)}
    exits = {m: [] for m in modes}
    refused = {m: 0 for m in modes}
    inside = {m: 0 for m in modes}
    for seed in range(100, 120):
        for mode, (shots, base) in modes.items():
            d = pathlib.Path(tmp) / f"sf{seed}{int(shots)}{int(base)}{abs(hash(record)) % 1000}"
            run([binary, "simulate", "--job", d / "j", "--seed", seed, "--job-base-station", record, "--job-start", start,
                 *(["--job-reference-shots"] if shots else [])])
            if not base:  # the field varied while drilling, but the job is not told
                spec = json.load(open(d / "j" / "job.json"))
                spec.pop("base_station")
                json.dump(spec, open(d / "j" / "job.json", "w"))
            r = subprocess.run([str(a) for a in [binary, "job", d / "j" / "job.json", "-o", d / "out", "-q"]],
                               capture_output=True, text=True)
            if r.returncode != 0:  # refused (one line): counted, not an error of this script
                refused[mode] += 1
                continue
            p = list(csv.DictReader(open(d / "out" / "path.csv")))[-1]
            t = json.load(open(d / "j" / "truth.json"))["stations"][-1]
            dn, de = float(p["survey_north_m"]) - t["north_m"], float(p["survey_east_m"]) - t["east_m"]
            exits[mode].append(math.hypot(dn, de))
            # Inside the survey alone's 95 % horizontal ellipse (its axes' azimuth clockwise from north)?
            az = math.radians(float(p["survey_ellipse_azimuth_deg"]))
            a = dn * math.cos(az) + de * math.sin(az)
            b = -dn * math.sin(az) + de * math.cos(az)
            inside[mode] += (a / float(p["survey_ellipse_major_m"])) ** 2 + (b / float(p["survey_ellipse_minor_m"])) ** 2 <= 1
    lines = ["| 20 jobs (seeds 100–119), the survey alone at the exit | median | 95th percentile | largest | inside its 95 % "
             "ellipse | refused |", "|---|---|---|---|---|---|"]
    for mode, e in exits.items():
        lines.append(f"| {mode} | {np.median(e):.2f} m | {np.percentile(e, 95):.2f} m | {max(e):.2f} m | "
                     f"{inside[mode]} of {len(e)} | {refused[mode]} |" if e else f"| {mode} | | | | | {refused[mode]} |")
    return "\n".join(lines) + "\n"


@section("site-field-jobs")
def site_field_jobs(binary, tmp):
    """`simulate --job --job-base-station` (Boulder's 2014-11-02 from 14 UTC) on 20 jobs (seeds 100–119): the survey
    alone's horizontal error at the exit with the WMM, the reference shots, the base station, and both."""
    return field_jobs(binary, tmp, BOULDER_DAYS, "2014-11-02T14:00:00Z")


@section("storm-jobs")
def storm_jobs(binary, tmp):
    """The same 20 jobs drilled through a synthetic storm (`simulate --storm`, seed 1: Dst −150 nT, its onset at
    12:00 UTC) from its main phase (13:00 UTC): the survey alone's exit error four ways, and the jobs refused."""
    record = pathlib.Path(tmp) / "storm.min"
    run([binary, "simulate", "--storm", record, "--seed", 1])
    return field_jobs(binary, tmp, str(record), "2014-11-01T13:00:00Z")


@section("site-field-calibration")
def site_field_calibration(binary, tmp):
    """Procedures (random units, 3 nT per step, a step a minute) under Boulder's real variation, one per hour of
    2014-11-01/02: the field's range in the hour, the worst misalignment error with and without the base station
    against the same procedure under a constant field, and whether field_varied was raised."""
    lines = ["| hour (UTC) | field's range (nT) | worst error, constant field | with the base station | without | "
             "field_varied |", "|---|---|---|---|---|---|"]
    truth_names = ("acc", "mag1", "mag2")
    for day, hour in [(1, h) for h in (3, 7, 16)] + [(2, h) for h in (5, 12, 14, 15, 16, 17)]:
        d = pathlib.Path(tmp) / f"h{day}{hour}"
        d.mkdir()
        start = f"2014-11-0{day}T{hour:02d}:00:00Z"
        seed = 10 * day + hour
        common = ["--preset", "random", "--seed", seed, "--mag-noise", 3, "--start", start]
        run([binary, "simulate", *common, "-o", d / "v.csv", "--truth", d / "t.json", "--base-station", BOULDER_DAYS,
             "--field-declination", 8.9])
        run([binary, "simulate", *common, "-o", d / "c.csv"])
        run([binary, "calibrate", d / "v.csv", "-o", d / "with.json", "-q", "--base-station", BOULDER_DAYS])
        run([binary, "calibrate", d / "v.csv", "-o", d / "without.json", "-q"])
        run([binary, "calibrate", d / "c.csv", "-o", d / "constant.json", "-q"])
        t = json.load(open(d / "t.json"))
        worst = lambda c: max(abs(c["sensors"][n]["misalignment_deg"][a] - t[n][a]) for n in truth_names
                              for a in ("azimuth", "pitch", "roll"))
        w, wo, c = (json.load(open(d / f)) for f in ("with.json", "without.json", "constant.json"))
        flagged = any(f["code"] == "field_varied" for f in wo["flags"])
        lines.append(f"| {start[:13]} | {w['base_station']['range_nT']:.0f} | {worst(c):.4f}° | {worst(w):.4f}° | "
                     f"{worst(wo):.4f}° | {'yes' if flagged else 'no'} |")
    return "\n".join(lines) + "\n"


@section("live-job")
def live_job(binary, tmp):
    """BM_LiveJobNewStation (bench/bench_live_job.cpp, the job simulated with seed 6, a coil every 100 m): from one
    station appended to the updated state, against the bore's length; the median of 5 repetitions."""
    bench = pathlib.Path(binary).with_name("hddcal_bench")
    out = run([bench, "--benchmark_filter=BM_LiveJobNewStation", "--benchmark_format=json",
               "--benchmark_repetitions=5", "--benchmark_report_aggregates_only=true"])
    rows = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("aggregate_name") == "median":
            n = int(b["run_name"].split("/")[1])
            rows[n] = (b["real_time"] * {"ms": 1e-3, "us": 1e-6, "ns": 1e-9, "s": 1.0}[b["time_unit"]], b["extended"])
    asked = {1000: "≤ 0.1 s", 10000: "≤ 0.3 s"}
    lines = ["| stations | refresh | every refresh taken on | asked |", "|---|---|---|---|"]
    for n, (t, extended) in sorted(rows.items()):
        lines.append(f"| {n:,} | {t * 1e3:.0f} ms | {'yes' if extended == 1 else 'no'} | {asked.get(n, '')} |")
    return "\n".join(lines) + "\n"


@section("steer-load")
def steer_load(binary, tmp):
    """tests/cli/steer_server.py at its full length: 20 clients following `steer` on the loopback for 60 s while a
    station arrives every 0.4 s (a simulated job, seed 12): every state seen by every client, the server's memory."""
    r = subprocess.run(["/usr/bin/python3", ROOT / "tests" / "cli" / "steer_server.py", binary, "60", "20"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"steer_server.py: {r.stdout[-600:]}")
    load = re.search(r"ok: (\d+) clients for (\S+) s, (\d+) stations: every state seen by every client \(last (\d+)\)", r.stdout)
    memory = re.search(r"memory flat: (\S+) MB then (\S+) MB", r.stdout)
    clients, seconds, stations, states = load.groups()
    return ("| clients | seconds | stations arrived | states | every state seen by every client | server's memory, first half "
            "→ second half |\n|---|---|---|---|---|---|\n"
            f"| {clients} | {seconds} | {stations} | {states} | yes | {memory.group(1)} MB → {memory.group(2)} MB |\n")


def replace_block(doc, name, body):
    start, end = f"<!-- results.py: {name} -->", f"<!-- /results.py: {name} -->"
    pattern = re.compile(re.escape(start) + r".*?" + re.escape(end), re.S)
    if not pattern.search(doc):
        raise SystemExit(f"results.py: docs/results.md has no block {start} … {end}")
    return pattern.sub(lambda _: f"{start}\n{body}{end}", doc)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=str(ROOT / "build" / "bin" / "hddcal"))
    ap.add_argument("--section", action="append", choices=sorted(SECTIONS))
    ap.add_argument("--write", action="store_true", help="replace the blocks in docs/results.md")
    ap.add_argument("--list", action="store_true")
    a = ap.parse_args()
    if a.list:
        for name, fn in SECTIONS.items():
            print(f"{name}: {fn.__doc__}")
        return
    names = a.section or list(SECTIONS)
    doc = DOC.read_text()
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            print(f"results.py: {name} ...", file=sys.stderr, flush=True)
            body = SECTIONS[name](a.bin, tmp)
            if a.write:
                doc = replace_block(doc, name, body)
            else:
                print(f"## {name}\n{body}")
    if a.write:
        DOC.write_text(doc)
        print(f"results.py: wrote {', '.join(names)} into {DOC.relative_to(ROOT)}", file=sys.stderr)


if __name__ == "__main__":
    main()
