#!/usr/bin/env bash
# track on the shared raw tracking logs: synchronous (coil_state) and asynchronous
# (--coil-frequency 2). Every epoch is located; at 25–40 m the median error is at most 0.2 m
# (sync) and 0.3 m (async; measured 0.11 and 0.22 m); without the calibration it is at least
# 5× larger; every fix carries its σ columns.
set -eu
bin=$1; data=$2
source "$(dirname "$0")/lib.sh"
"$bin" calibrate "$data/paper-unit.procedure.csv" -o "$tmp/cal.json" -q
"$bin" track "$data/paper-unit.tracklog.csv" --calibration "$tmp/cal.json" -o "$tmp/sync.csv"
"$bin" track "$data/paper-unit.tracklog.csv" -o "$tmp/sync-raw.csv"
"$bin" track "$data/paper-unit.tracklog-async.csv" --calibration "$tmp/cal.json" -o "$tmp/async.csv" --coil-frequency 2
if /usr/bin/python3 - "$tmp" "$data" <<'PY'
import csv, json, math, sys
tmp, data = sys.argv[1], sys.argv[2]
def far_median(out, truth):
    rows = list(csv.DictReader(open(out))); t = json.load(open(truth))["epochs"]
    assert len(rows) == len(t), (out, len(rows), len(t))          # every epoch located
    for r in rows:
        for k in ("sigma_north_m", "sigma_east_m", "sigma_down_m", "ellipse_major_m", "snr", "quality"):
            assert r[k] != "", (out, k)
    e = sorted(math.dist([float(r["north_m"]), float(r["east_m"]), float(r["down_m"])],
                         [x["north_m"], x["east_m"], x["down_m"]]) for r, x in zip(rows, t) if 25 <= x["distance_m"] <= 40)
    return e[len(e) // 2]
sync = far_median(f"{tmp}/sync.csv", f"{data}/paper-unit.tracklog.truth.json")
raw = far_median(f"{tmp}/sync-raw.csv", f"{data}/paper-unit.tracklog.truth.json")
asyn = far_median(f"{tmp}/async.csv", f"{data}/paper-unit.tracklog-async.truth.json")
print(f"median error at 25-40 m: sync {sync:.3f} m, async {asyn:.3f} m, uncorrected {raw:.3f} m")
assert sync <= 0.2 and asyn <= 0.3 and raw >= 5 * sync, (sync, asyn, raw)
PY
then ok; else ko "tracklog.sh check 1"; fi
finish
