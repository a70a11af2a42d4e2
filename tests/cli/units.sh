#!/usr/bin/env bash
# One units policy (docs/formats.md, "Depths and their units"): the chain from the raw ranging
# logs (calibrate → track --ranging-out → intersect) and the separation run on the same two
# bores with their stations in metres and in feet (the reference's Depth Units ft, the tie-ons'
# md in ft) give the same positions: B − A and the fused ends within 1 mm, every separation row
# the same SF. RANGING.csv names its md's unit (md_a_m, md_b_m) and reads the same beside either.
set -eu
bin=$1
source "$(dirname "$0")/lib.sh"
cd "$tmp"
"$bin" simulate --intersect r --seed 7 --length 1100 --gap 9 --raw > sim.txt
read -r -a tie <<< "$(grep -o -- '--tie-on-a [^ ]* --tie-on-b [^;]*' sim.txt)"
# The same bores in feet: md / 0.3048 in the stations and the tie-ons, the reference in ft.
/usr/bin/python3 - <<'PY'
import csv, json
for w in ("a", "b"):
    rows = list(csv.reader(open(f"r.{w}.stations.csv")))
    out = [rows[0]] + [[f"{float(r[0]) / 0.3048:.6f}"] + r[1:] for r in rows[1:]]
    csv.writer(open(f"ft.{w}.stations.csv", "w", newline="")).writerows(out)
ref = json.load(open("r.reference.json"))
ref["Depth Units"] = "ft"
json.dump(ref, open("ft.reference.json", "w"))
PY
ft_tie=()
for t in "${tie[@]}"; do
  case $t in --*) ft_tie+=("$t") ;; *) ft_tie+=("$(/usr/bin/python3 -c "v='$t'.split(','); v[0]=str(float(v[0])/0.3048); print(','.join(v))")") ;; esac
done
"$bin" calibrate r.unit.procedure.csv -o cal.json > /dev/null
md_b=$(sed -n 2p r.ranging.csv | cut -d, -f2)
for f in r.ranging-*.tracklog.csv; do
  "$bin" track "$f" --calibration cal.json --reference r.reference.json --ranging-out "fix.$f" --md-b "$md_b" -o "t.$f" > /dev/null
done
{ head -1 fix.r.ranging-01.tracklog.csv; for f in fix.r.ranging-*.tracklog.csv; do tail -n +2 "$f"; done; } > raw.ranging.csv
check "track --ranging-out names its md's unit" grep -q "^md_a_m,md_b_m," raw.ranging.csv
"$bin" intersect r.a.stations.csv r.b.stations.csv --model r.model.csv --reference r.reference.json "${tie[@]}" \
  --ranging raw.ranging.csv -o m.a.csv --path-b m.b.csv --meeting m.json > m.txt
"$bin" intersect ft.a.stations.csv ft.b.stations.csv --model r.model.csv --reference ft.reference.json "${ft_tie[@]}" \
  --ranging raw.ranging.csv -o f.a.csv --path-b f.b.csv --meeting f.json > f.txt
check "feet: every fix used, as in metres" test "$(grep '^ranging fixes' f.txt)" = "$(grep '^ranging fixes' m.txt)"
/usr/bin/python3 - <<'PY' && ok "intersect: B − A and both fused ends the same in m and in ft (1 mm)" || ko "intersect m against ft"
import csv, json
m, f = json.load(open("m.json")), json.load(open("f.json"))
for k in ("north_m", "east_m", "tvd_m"):
    assert abs(m["b_minus_a"][k] - f["b_minus_a"][k]) < 1e-3, (k, m["b_minus_a"][k], f["b_minus_a"][k])
for e in ("a_end", "b_end"):  # md as each run's stations write it, md_m in metres in both
    assert abs(m[e]["md"] - m[e]["md_m"]) < 1e-9 and abs(f[e]["md"] * 0.3048 - f[e]["md_m"]) < 1e-3, (e, m[e], f[e])
    assert abs(m[e]["md_m"] - f[e]["md_m"]) < 1e-3
for w in ("a", "b"):
    a, b = list(csv.DictReader(open(f"m.{w}.csv"))), list(csv.DictReader(open(f"f.{w}.csv")))
    assert len(a) == len(b)
    for k in ("north_m", "east_m", "tvd_m"):
        assert abs(float(a[-1][k]) - float(b[-1][k])) < 1e-3, (w, k)
PY
"$bin" separation r.a.stations.csv r.b.stations.csv --model r.model.csv --reference r.reference.json \
  --tie-on "${tie[1]}" --tie-on-offset "${tie[3]}" -o sep.m.csv > /dev/null
"$bin" separation ft.a.stations.csv ft.b.stations.csv --model r.model.csv --reference ft.reference.json \
  --tie-on "${ft_tie[1]}" --tie-on-offset "${ft_tie[3]}" -o sep.ft.csv > /dev/null
/usr/bin/python3 - <<'PY' && ok "separation: the same rows in m and in ft, md named in each" || ko "separation m against ft"
import csv
m, f = list(csv.DictReader(open("sep.m.csv"))), list(csv.DictReader(open("sep.ft.csv")))
assert len(m) == len(f) and m[0]["md_unit"] == "m" and f[0]["md_unit"] == "ft"
for x, y in zip(m, f):
    assert abs(float(x["md"]) - float(y["md"]) * 0.3048) < 1e-3, (x["md"], y["md"])
    assert abs(float(x["offset_md"]) - float(y["offset_md"]) * 0.3048) < 1e-3
    assert abs(float(x["separation_factor"]) - float(y["separation_factor"])) < 1e-4
PY
finish
