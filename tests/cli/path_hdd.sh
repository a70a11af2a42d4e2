#!/usr/bin/env bash
# The ellipse at the exit of a typical HDD crossing (tests/data/hdd) with the generic ISCWSA
# MWD Rev5 model and with the paper unit's own tool model (export --format owsg from the
# calibration of the shared paper-unit procedure): docs/results.md's table. Checks: the
# terms hddcal does not replace give the same covariance in both; the sensor terms' ellipse
# of the own model is smaller than the generic one (its σ are the calibration's, all below
# the generic magnitudes), and so is the total.
set -eu
bin=$1; data=$2
source "$(dirname "$0")/lib.sh"
"$bin" calibrate "$data/paper-unit.procedure.csv" -o "$tmp/cal.json" -q
"$bin" export "$tmp/cal.json" --format owsg -o "$tmp/unit.model.csv" --unit paper-unit > "$tmp/export.txt"
cat "$tmp/export.txt"
"$bin" export "$tmp/cal.json" --format owsg -o "$tmp/rev5.model.csv" --base "$data/iscwsa/mwd-rev5.example-1.model.csv" > /dev/null
for m in generic own; do
  model=$tmp/unit.model.csv; [[ $m == generic ]] && model=$data/iscwsa/mwd-rev5.example-1.model.csv
  "$bin" path "$data/hdd/crossing.stations.csv" --model "$model" --reference "$data/hdd/reference.json" \
      -o "$tmp/$m.csv" --per-source "$tmp/$m.src.csv" > /dev/null
done
if /usr/bin/python3 - "$tmp" <<'PY'
import csv, math, sys
tmp = sys.argv[1]
def last_station(path):
    rows = list(csv.DictReader(open(path))); md = rows[-1]["md"]
    return {r["source"]: [float(r[k]) for k in ("nn", "ee", "vv", "ne", "nv", "ev")] for r in rows if r["md"] == md}
def ellipse(c):  # horizontal 95 % semi-axes and the vertical σ
    nn, ee, vv, ne = c[0], c[1], c[2], c[3]
    t, d = (nn + ee) / 2, math.sqrt(((nn - ee) / 2) ** 2 + ne ** 2)
    k = 5.991464547107979
    return math.sqrt(k * (t + d)), math.sqrt(k * max(t - d, 0)), math.sqrt(vv)
sensor = lambda s: s.startswith(("AB", "AS", "MB", "MS", "XYM"))
rows = []
res = {}
for m in ("generic", "own"):
    src = last_station(f"{tmp}/{m}.src.csv")
    total = src.pop("TOTAL")
    sens = [sum(v[j] for s, v in src.items() if sensor(s)) for j in range(6)]
    other = [sum(v[j] for s, v in src.items() if not sensor(s)) for j in range(6)]
    res[m] = (ellipse(total), ellipse(sens), other)
    for name, c in (("total", total), ("sensor terms", sens), ("other terms", other)):
        a, b, v = ellipse(c)
        rows.append(f"| {m} | {name} | {a:.2f} | {b:.2f} | {v:.2f} |")
print("| model | terms | 95 % major (m) | 95 % minor (m) | σ vertical (m) |\n|---|---|---|---|---|")
print("\n".join(rows))
g, o = res["generic"], res["own"]
assert all(abs(x - y) <= 1e-6 * max(1, abs(x)) for x, y in zip(g[2], o[2])), "the other terms must not change"
assert o[1][0] < g[1][0] and o[1][2] < g[1][2], "the own sensor terms must be smaller"
assert o[0][0] <= g[0][0] and o[0][2] <= g[0][2], "the own total must not be larger"
PY
then ok; else ko "path_hdd.sh check 1"; fi
if cmp <(tail -n +2 "$tmp/unit.model.csv") <(tail -n +2 "$tmp/rev5.model.csv"); then ok "built-in base = the shared Rev5 table"; else ko "built-in base = the shared Rev5 table"; fi
finish
