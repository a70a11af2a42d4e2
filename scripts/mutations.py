#!/usr/bin/env python3
"""Mutation run over `hddcal job` and `hddcal intersect`: their inputs mutated as a crew's slips
and their neighbours go, each mutation run once. Every outcome must be a refusal (exit 2, 3 or
64 with one line on stderr and no output) or an answer within 5σ (+5 cm) of the simulator's
truth: the job's fused exit (truth.json beside the job), the intersect's B − A (PREFIX.truth.json).
Anything else (an unexpected exit, a signal, a confident wrong answer, a partial output) is
reported and the run fails.

    scripts/mutations.py --bin build/bin/hddcal --job DIR [--runs 200] [--seed 1]
    scripts/mutations.py --bin build/bin/hddcal --intersect PREFIX [--runs 200] [--seed 1]
    scripts/mutations.py --bin build/bin/hddcal --records DB --procedure P.csv [--runs 200] [--seed 1]
    scripts/mutations.py --bin build/bin/hddcal --separation PREFIX [--runs 200] [--seed 1]

The separation and `track --ranging-out` (on a simulated intersect's raw logs, PREFIX from
`simulate --intersect PREFIX --raw`): a stations file's cell or a tie-on's number mutated for the
separation, a tracking log's cell or --md-b for the track; each ends with exit 0 or a one-line
refusal with no output, and every RANGING.csv written reads back through `intersect`.

The records: bytes of the SQLite file overwritten at random places, then `records DB list`,
`diff`, `export` and a `calibrate --unit` storing into it: each ends with exit 0 or a one-line
refusal (exit 2), a refusal leaves the file byte for byte as it was, and no reader ever writes.

The test suite runs a seeded sample of each (tests/cli/mutations.sh).
"""
import argparse
import copy
import csv
import json
import math
import os
import random
import shutil
import subprocess
import sys


def mutations(job, rng):
    """One mutated copy of `job` (a dict) and what was done, chosen by `rng`."""
    j = copy.deepcopy(job)

    def paths(d, at=()):
        if isinstance(d, dict):
            for k, v in d.items():
                yield from paths(v, at + (k,))
        elif isinstance(d, list):
            for i, v in enumerate(d):
                yield from paths(v, at + (i,))
        else:
            yield at

    leaves = [p for p in paths(j) if p and p[0] != "format"]
    at = rng.choice(leaves)
    parent = j
    for k in at[:-1]:
        parent = parent[k]
    key, value = at[-1], parent[at[-1]]
    kind = rng.choice(["drop", "misspell", "sign", "feet", "metres", "power", "swap", "duplicate", "control", "zero"])
    name = "/".join(str(a) for a in at)
    if kind == "drop" and isinstance(parent, dict):
        del parent[key]
    elif kind == "misspell" and isinstance(parent, dict):
        parent[key[:-1] + key[-1].upper() if len(key) > 1 else key + "x"] = parent.pop(key)
    elif kind == "sign" and isinstance(value, (int, float)) and not isinstance(value, bool):
        parent[key] = -value
    elif kind == "feet" and isinstance(value, (int, float)) and not isinstance(value, bool):
        parent[key] = value / 0.3048
    elif kind == "metres" and isinstance(value, (int, float)) and not isinstance(value, bool):
        parent[key] = value * 0.3048
    elif kind == "power" and isinstance(value, (int, float)) and not isinstance(value, bool):
        parent[key] = value * rng.choice([1e-3, 1e3])
    elif kind == "swap" and isinstance(value, str) and value.endswith(".csv"):
        others = [p for p in ("stations.csv", "unit.procedure.csv") + tuple(c["log"] for c in job["coils"]) if p != value]
        parent[key] = rng.choice(others)
    elif kind == "duplicate" and j.get("coils"):
        j["coils"].append(copy.deepcopy(rng.choice(j["coils"])))
    elif kind == "control" and isinstance(value, str):
        parent[key] = value + rng.choice(["\u0000x", "\n", "\t"])
    elif kind == "zero" and isinstance(value, (int, float)) and not isinstance(value, bool):
        parent[key] = 0
    else:
        return None, None
    return j, f"{kind} {name}"


def fused_exit_ok(out_dir, truth):
    """Whether the fused exit lies within 5σ (+5 cm) of the truth, and the numbers."""
    rows = list(csv.DictReader(open(os.path.join(out_dir, "path.csv"))))
    t = {round(s["md_m"], 3): s for s in truth["stations"]}
    r = rows[-1]
    s = t.get(round(float(r["md"]), 3))
    if s is None:
        return False, f"the last row's md {r['md']} is no true station's"
    dn, de = float(r["north_m"]) - s["north_m"], float(r["east_m"]) - s["east_m"]
    sigma = math.sqrt(float(r["nn_m2"]) + float(r["ee_m2"]))
    err = math.hypot(dn, de)
    return err <= 5 * sigma + 0.05, f"exit {err:.3f} m off, σ {sigma:.3f} m"


def ranging_mutation(rows, rng):
    """One mutated copy of RANGING.csv's rows (header first) and what was done."""
    r = [list(x) for x in rows]
    h = r[0]
    i = rng.randrange(1, len(r))
    c = rng.randrange(len(h))
    kind = rng.choice(["sign", "feet", "metres", "power", "shift", "duplicate", "drop", "swap"])
    if kind == "duplicate":
        r.append(list(r[i]))
        return r, f"duplicate row {i}"
    if kind == "drop":
        return [x[:c] + x[c + 1:] for x in r], f"drop column {h[c]}"
    if kind == "swap":
        a, b = h.index("md_a_m"), h.index("md_b_m")
        for x in r[1:]:
            x[a], x[b] = x[b], x[a]
        return r, "swap md_a and md_b"
    v = float(r[i][c])
    r[i][c] = repr({"sign": -v, "feet": v / 0.3048, "metres": v * 0.3048, "power": v * rng.choice([1e-3, 1e3]),
                    "shift": v + rng.choice([-3.0, 3.0, -0.5, 0.5])}[kind])
    return r, f"{kind} row {i} {h[c]}"


def run_intersect(args, rng):
    """The intersect's mutations: RANGING.csv's cells and rows, and the tie-ons' numbers."""
    pre = args.intersect
    truth = json.load(open(pre + ".truth.json"))
    sim = subprocess.run([args.bin, "simulate", "--help"], capture_output=True, text=True)  # the binary answers
    assert sim.returncode == 0
    tie = [truth["tie_on_a"], truth["tie_on_b"]]
    keys = ("md", "inclination_deg", "azimuth_true_deg", "north_m", "east_m", "tvd_m")
    rows = list(csv.reader(open(pre + ".ranging.csv")))
    bad, counts, done = [], {"refused": 0, "answered": 0}, 0
    while done < args.runs:
        done += 1
        ties = [[t[k] for k in keys] for t in tie]
        r = rows
        if rng.random() < 0.7:
            r, what = ranging_mutation(rows, rng)
        else:
            w, k = rng.randrange(2), rng.randrange(6)
            f = rng.choice([-1, 1 / 0.3048, 0.3048, 1e3])
            ties[w][k] = ties[w][k] * f if ties[w][k] else f
            what = f"tie-on {'ab'[w]} {keys[k]} ×{f:g}"
        name = f"{pre}.m{done:04d}.csv"
        csv.writer(open(name, "w", newline="")).writerows(r)
        out = f"{pre}.out{done:04d}"
        cmd = [args.bin, "intersect", pre + ".a.stations.csv", pre + ".b.stations.csv", "--model", pre + ".model.csv",
               "--reference", pre + ".reference.json", "--tie-on-a", ",".join(repr(x) for x in ties[0]),
               "--tie-on-b", ",".join(repr(x) for x in ties[1]), "--ranging", name, "-o", out + ".a.csv",
               "--path-b", out + ".b.csv", "--meeting", out + ".json"]
        p = subprocess.run(cmd, capture_output=True, text=True)
        outputs = [os.path.exists(out + s) for s in (".a.csv", ".b.csv", ".json")]
        if p.returncode in (2, 3, 64):
            if len(p.stderr.strip().splitlines()) != 1 or any(outputs):
                bad.append(f"{what}: refused (exit {p.returncode}) but not in one line or with output")
            counts["refused"] += 1
        elif p.returncode == 0:
            m = json.load(open(out + ".json"))
            d = [m["b_minus_a"][k] - t for k, t in zip(("north_m", "east_m", "tvd_m"), truth["b_minus_a"])]
            C = m["b_minus_a"]["covariance_m2"]
            err, sigma = math.sqrt(sum(x * x for x in d)), math.sqrt(C[0][0] + C[1][1] + C[2][2])
            if err > 5 * sigma + 0.05:
                bad.append(f"{what}: answered, B − A {err:.3f} m off, σ {sigma:.3f} m")
            counts["answered"] += 1
        else:
            bad.append(f"{what}: exit {p.returncode}: {p.stderr.strip()[:200]}")
        for s in (".a.csv", ".b.csv", ".json"):
            if os.path.exists(out + s):
                os.remove(out + s)
        os.remove(name)
        print(f"{what}: exit {p.returncode} {p.stderr.strip()[:160]}")
    return counts, bad, done


def run_records(args, rng):
    """The records' mutations: the file's bytes overwritten, every command run on a copy."""
    original = open(args.records, "rb").read()
    bad, counts, done = [], {"refused": 0, "answered": 0}, 0
    work = args.records + ".mutated"
    while done < args.runs:
        done += 1
        b = bytearray(original)
        for _ in range(rng.choice([1, 4, 64])):
            at = rng.randrange(len(b))
            n = rng.choice([1, 8, 512])
            b[at:at + n] = bytes(rng.randrange(256) for _ in range(min(n, len(b) - at)))
        what = f"mutation {done}"
        for cmd in (["records", work, "list"], ["records", work, "diff", "SN1"], ["records", work, "export", work + ".out"],
                    ["calibrate", args.procedure, "-o", work + ".cal.json", "--unit", "SN1", "--records", work,
                     "--date", "2026-12-01"]):
            open(work, "wb").write(b)
            p = subprocess.run([args.bin] + cmd, capture_output=True, text=True, errors="replace")
            after = open(work, "rb").read()
            name = f"{what} {cmd[0]} {cmd[2] if cmd[0] == 'records' else 'store'}"
            if p.returncode == 2:
                counts["refused"] += 1
                if len(p.stderr.strip().splitlines()) != 1:
                    bad.append(f"{name}: refused in {len(p.stderr.strip().splitlines())} lines")
                if after != bytes(b):
                    bad.append(f"{name}: refused, and the file was changed")
            elif p.returncode == 0:
                counts["answered"] += 1
                if cmd[0] == "records" and after != bytes(b):
                    bad.append(f"{name}: a reader wrote to the file")
            else:
                bad.append(f"{name}: exit {p.returncode}: {p.stderr.strip()[:200]}")
            shutil.rmtree(work + ".out", ignore_errors=True)
            for suffix in ("-wal", "-shm", ".cal.json"):
                if os.path.exists(work + suffix):
                    os.remove(work + suffix)
    os.remove(work)
    return counts, bad, done


def mutate_cell(rows, rng):
    """rows (header first) with one cell mutated, and what was done."""
    r = [list(x) for x in rows]
    i, c = rng.randrange(1, len(r)), rng.randrange(len(r[0]))
    try:
        v = float(r[i][c])
    except ValueError:
        return r, "none"
    kind = rng.choice(["sign", "feet", "metres", "power", "rad", "nan", "text"])
    r[i][c] = {"sign": repr(-v), "feet": repr(v / 0.3048), "metres": repr(v * 0.3048), "power": repr(v * 1e3),
               "rad": repr(v * 3.141592653589793 / 180), "nan": "nan", "text": "x"}[kind]
    return r, f"{kind} line {i + 1} {r[0][c]}"


def run_separation(args, rng):
    """The separation's and track --ranging-out's mutations on a simulated intersect's files."""
    pre = args.separation
    truth = json.load(open(pre + ".truth.json"))
    keys = ("md", "inclination_deg", "azimuth_true_deg", "north_m", "east_m", "tvd_m")
    ties = [",".join(repr(truth[t][k]) for k in keys) for t in ("tie_on_a", "tie_on_b")]
    logs = sorted(f for f in os.listdir(os.path.dirname(pre) or ".") if f.startswith(os.path.basename(pre) + ".ranging-"))
    cal = pre + ".m.cal.json"
    subprocess.run([args.bin, "calibrate", pre + ".unit.procedure.csv", "-o", cal, "-q"], check=True)
    bad, counts, done = [], {"refused": 0, "answered": 0}, 0
    while done < args.runs:
        done += 1
        out = f"{pre}.mout{done:04d}.csv"
        if rng.random() < 0.5:
            w = rng.choice("ab")
            rows, what = mutate_cell(list(csv.reader(open(f"{pre}.{w}.stations.csv"))), rng)
            st = f"{pre}.m{done:04d}.csv"
            csv.writer(open(st, "w", newline="")).writerows(rows)
            files = [st if w == "a" else pre + ".a.stations.csv", st if w == "b" else pre + ".b.stations.csv"]
            t = list(ties)
            if rng.random() < 0.3:
                k = rng.randrange(2)
                v = t[k].split(",")
                j = rng.randrange(6)
                v[j] = repr(float(v[j]) * rng.choice([-1, 1 / 0.3048, 1e3]))
                t[k] = ",".join(v)
                what += f", tie-on {'ab'[k]} {keys[j]}"
            cmd = [args.bin, "separation", files[0], files[1], "--model", pre + ".model.csv", "--reference",
                   pre + ".reference.json", "--tie-on", t[0], "--tie-on-offset", t[1], "-o", out]
            what = "separation: " + what
            made = [st]
        else:
            log = os.path.join(os.path.dirname(pre) or ".", rng.choice(logs))
            rows, what = mutate_cell(list(csv.reader(open(log))), rng)
            lg = f"{pre}.m{done:04d}.tracklog.csv"
            csv.writer(open(lg, "w", newline="")).writerows(rows)
            md_b = rng.choice(["546.6", "-1", "1e308", "100001", "nan"])
            cmd = [args.bin, "track", lg, "--calibration", cal, "--reference", pre + ".reference.json", "--ranging-out", out,
                   "--md-b", md_b, "-o", out + ".track.csv"]
            what = f"track: {what}, --md-b {md_b}"
            made = [lg]
        p = subprocess.run(cmd, capture_output=True, text=True, errors="replace")
        if p.returncode in (2, 3, 64):
            counts["refused"] += 1
            if len(p.stderr.strip().splitlines()) != 1 or os.path.exists(out):
                bad.append(f"{what}: refused (exit {p.returncode}) but not in one line or with output")
        elif p.returncode == 0:
            counts["answered"] += 1
            if cmd[1] == "track":
                # What the writer wrote, its reader takes: intersect reads the rows.
                q = subprocess.run([args.bin, "intersect", pre + ".a.stations.csv", pre + ".b.stations.csv", "--model",
                                    pre + ".model.csv", "--reference", pre + ".reference.json", "--tie-on-a", ties[0],
                                    "--tie-on-b", ties[1], "--ranging", out, "-o", out + ".a", "--path-b", out + ".b",
                                    "--meeting", out + ".json"], capture_output=True, text=True, errors="replace")
                if "lies beyond" in q.stderr or q.returncode not in (0, 2, 3):
                    bad.append(f"{what}: its RANGING.csv read back: exit {q.returncode} {q.stderr.strip()[:160]}")
                for x in (".a", ".b", ".json"):
                    if os.path.exists(out + x):
                        os.remove(out + x)
        else:
            bad.append(f"{what}: exit {p.returncode}: {p.stderr.strip()[:200]}")
        for f in made + [out, out + ".track.csv"]:
            if os.path.exists(f):
                os.remove(f)
        print(f"{what}: exit {p.returncode} {p.stderr.strip()[:160]}")
    os.remove(cal)
    return counts, bad, done


def report(bad, summary):
    """Prints what went wrong and the summary line; the exit status: 1 where anything did."""
    for b in bad:
        print("BAD:", b)
    print(f"{summary}, {len(bad)} bad")
    return 1 if bad else 0


def main():
    a = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    a.add_argument("--bin", required=True)
    g = a.add_mutually_exclusive_group(required=True)
    g.add_argument("--job", help="a simulated job's folder (simulate --job)")
    g.add_argument("--intersect", help="a simulated intersect's prefix (simulate --intersect PREFIX)")
    g.add_argument("--records", help="calibration records (SQLite) to mutate copies of")
    g.add_argument("--separation", help="a simulated raw intersect's prefix (simulate --intersect PREFIX --raw)")
    a.add_argument("--procedure", help="--records: a procedure to store into the mutated records")
    a.add_argument("--runs", type=int, default=200)
    a.add_argument("--seed", type=int, default=1)
    args = a.parse_args()
    runs = {"separation": (run_separation, "separation and track mutations", "refused", "answered"),
            "records": (run_records, "records mutations", "commands refused", "answered"),
            "intersect": (run_intersect, "intersect mutations", "refused", "answered within 5σ")}
    for mode, (run, label, refused, answered) in runs.items():
        if getattr(args, mode):
            counts, bad, done = run(args, random.Random(args.seed))
            return report(bad, f"{done} {label}: {counts['refused']} {refused}, {counts['answered']} {answered}")
    job = json.load(open(os.path.join(args.job, "job.json")))
    truth = json.load(open(os.path.join(args.job, "truth.json")))
    rng = random.Random(args.seed)
    counts = {"refused": 0, "answered": 0}
    bad = []
    done = 0
    while done < args.runs:
        j, what = mutations(job, rng)
        if j is None:
            continue
        done += 1
        name = os.path.join(args.job, f"m{done:04d}.json")
        with open(name, "w") as f:
            json.dump(j, f)
        out = os.path.join(args.job, f"out{done:04d}")
        p = subprocess.run([args.bin, "job", name, "-o", out, "-q"], capture_output=True, text=True)
        if p.returncode in (2, 3, 64):
            lines = p.stderr.strip().splitlines()
            if len(lines) != 1 or os.path.exists(out):
                bad.append(f"{what}: refused (exit {p.returncode}) but {len(lines)} lines, OUT_DIR {os.path.exists(out)}")
            counts["refused"] += 1
        elif p.returncode == 0:
            good, numbers = fused_exit_ok(out, truth)
            if not good:
                bad.append(f"{what}: answered, {numbers}")
            counts["answered"] += 1
            shutil.rmtree(out, ignore_errors=True)
        else:
            bad.append(f"{what}: exit {p.returncode}: {p.stderr.strip()[:200]}")
        os.remove(name)
        print(f"{what}: exit {p.returncode} {p.stderr.strip()[:160]}")
    return report(bad, f"{done} mutations: {counts['refused']} refused, {counts['answered']} answered within 5σ")


if __name__ == "__main__":
    sys.exit(main())
