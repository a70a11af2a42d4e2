#!/usr/bin/env bash
# hddcal separation on ISCWSA's standard set of clearance scenarios (tests/data/iscwsa/clearance:
# the set's wells, its MWD Rev4 σ and SF listings): an offset crossing close below the reference
# (well 04) and the sidetrack from md 900 m (well 10, --kick-off). Checks: every row's SF within
# 2 % + 0.01 of the set's, the least SF printed; a kick-off beyond the reference refused in one
# line with no output.
set -eu
bin=$1 data=$2
here=$(cd "$(dirname "$0")" && pwd)
source "$here/lib.sh"
cd "$tmp"
set_dir=$data/iscwsa/clearance
# One stations file per well (md, inclination, azimuth; the set's azimuths are grid, convergence 0).
for w in "Reference well" "04 - well" "10 - well"; do
  f=$(echo "$w" | tr -d ' -').csv
  { echo "md,inclination_deg,azimuth_true_deg"; grep "^$w," "$set_dir/wells.csv" | cut -d, -f2-4; } > "$f"
done
tie() { grep "^$1," "$set_dir/wells.csv" | head -1 | awk -F, '{print $2","$3","$4","$5","$6","$7}'; }
common=(--model "$data/iscwsa/mwd-rev4.example-1.model.csv" --reference "$set_dir/reference.json"
        --radius 0.4572 --radius-offset 0.3048 --k 3.5 --surface-margin 0.3 --sigma-pa 0.5)
"$bin" separation Referencewell.csv 04well.csv "${common[@]}" --tie-on "$(tie 'Reference well')" \
  --tie-on-offset "$(tie '04 - well')" -o sep4.csv > out4.txt
# The least SF printed with its level: at most the set's least at a station (0.396), the
# minimum between stations below it.
least=$(sed -n 's/^least separation factor \([0-9.]*\) (stop) at md .*/\1/p' out4.txt)
check "the least SF printed with its level ($(cat out4.txt))" test -n "$least"
check "never above the stations' least" /usr/bin/python3 -c "import sys; sys.exit(0 if 0 < $least <= 0.397 else 1)"
"$bin" separation Referencewell.csv 10well.csv "${common[@]}" --tie-on "$(tie 'Reference well')" \
  --tie-on-offset "$(tie '10 - well')" --kick-off 900 -o sep10.csv > out10.txt
# The levels as configured: every row's level is its SF against them.
"$bin" separation Referencewell.csv 04well.csv "${common[@]}" --tie-on "$(tie 'Reference well')" \
  --tie-on-offset "$(tie '04 - well')" --levels 0.5,2 -o sep4l.csv > /dev/null
/usr/bin/python3 - sep4l.csv <<'PY' && ok "--levels 0.5,2: every row's level by its SF" || ko "levels"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for r in rows:
    sf = float(r["separation_factor"])
    assert r["level"] == ("stop" if sf < 0.5 else "caution" if sf < 2 else "clear"), r
assert {r["level"] for r in rows} == {"stop", "caution", "clear"}
PY
/usr/bin/python3 - "$set_dir/sf.csv" sep4.csv sep10.csv <<'PY' && ok "every row's SF within 2 % + 0.01 of the set's" || ko "SF"
import csv, sys
expect = {}
for r in csv.DictReader(open(sys.argv[1])):
    expect.setdefault(r["offset_well"], {})[float(r["reference_md"])] = float(r["separation_factor"])
for well, path in (("04 - well", sys.argv[2]), ("10 - well", sys.argv[3])):
    rows = [r for r in csv.DictReader(open(path)) if r["kind"] == "station"]
    assert len(rows) == len(expect[well]), (well, len(rows))
    for r in rows:
        assert r["md_unit"] == "m"
        want, got = expect[well][float(r["md"])], float(r["separation_factor"])
        assert abs(got - want) <= 0.02 * abs(want) + 0.01, (well, r["md"], got, want)
print("wells 04 and 10 (sidetrack):", sum(len(expect[w]) for w in ("04 - well", "10 - well")), "rows")
PY
if "$bin" separation Referencewell.csv 10well.csv "${common[@]}" --tie-on "$(tie 'Reference well')" \
  --tie-on-offset "$(tie '10 - well')" --kick-off 5000 -o none.csv 2> err.txt; then ko "a kick-off beyond the well taken"; else ok; fi
check "one line naming the kick-off" test "$(wc -l < err.txt)" = 1
check "it says why" grep -q "kick-off md 5000 m lies outside" err.txt
check "no output" test ! -e none.csv
# An as-built line beside a well: well 04 surveyed as points (its stations' N, E, TVD, σ 0.5 m)
# with the stations' offset in one run: rows named by offset, the least of each and of all.
grep "^04 - well," "$set_dir/wells.csv" | awk -F, 'BEGIN { print "north_m,east_m,tvd_m" } { print $5","$6","$7 }' > line04.csv
"$bin" separation Referencewell.csv 04well.csv "${common[@]}" --tie-on "$(tie 'Reference well')" \
  --tie-on-offset "$(tie '04 - well')" --as-built main=line04.csv --as-built-sigma 0.5 -o sepl.csv > outl.txt
check "two offsets: each one's least" test "$(grep -c '^04well: least separation factor\|^main: least separation factor' outl.txt)" = 2
check "and the least of all" grep -q "^least of all: " outl.txt
/usr/bin/python3 - sepl.csv <<'PY' && ok "the as-built line's distances those of the well's arcs (25 cm: chords for 30 m arcs)" || ko "as-built"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
well = {float(r["md"]): r for r in rows if r["offset"] == "04well" and r["kind"] == "station"}
line = {float(r["md"]): r for r in rows if r["offset"] == "main" and r["kind"] == "station"}
assert well.keys() == line.keys() and len(line) == 100
assert all(r["offset_md_unit"] == "m" for r in line.values())
assert max(abs(float(well[m]["distance_m"]) - float(line[m]["distance_m"])) for m in well) < 0.25
PY
# A path hddcal wrote as the offset (PATH.csv of `path`: positions and covariances as they are, no
# model): the same SF at every station as from the well's stations and model (to 1e-3: the file's
# printed digits).
"$bin" path 04well.csv --model "$data/iscwsa/mwd-rev4.example-1.model.csv" --reference "$set_dir/reference.json" \
  --tie-on "$(tie '04 - well')" -o p04.csv > /dev/null
"$bin" separation Referencewell.csv "${common[@]}" --tie-on "$(tie 'Reference well')" --offset-path w04=p04.csv -o sepp.csv > /dev/null
/usr/bin/python3 - sep4.csv sepp.csv <<'PY' && ok "--offset-path: the written path's SF those of its stations'" || ko "offset path"
import csv, sys
a = {float(r["md"]): r for r in csv.DictReader(open(sys.argv[1])) if r["kind"] == "station"}
b = {float(r["md"]): r for r in csv.DictReader(open(sys.argv[2])) if r["kind"] == "station"}
assert a.keys() == b.keys() and len(a) == 100
assert max(abs(float(a[m]["separation_factor"]) - float(b[m]["separation_factor"])) for m in a) < 1e-3
assert all(r["offset"] == "w04" for r in b.values())
PY
set +e; "$bin" separation Referencewell.csv "${common[@]}" --tie-on "$(tie 'Reference well')" --as-built main=line04.csv \
  -o never.csv > /dev/null 2> err.txt; rc=$?; set -e
check "an as-built line without σ: refused in one line" test "$rc" = 2 -a "$(wc -l < err.txt)" = 1
check "asking for one" grep -q "no σ: give a sigma_m column" err.txt
check "no output" test ! -e never.csv
# The page: the least SF of all (against two offsets: the well and an as-built line) and its
# level first, the charts drawn with data in headless Chromium, nothing fetched from outside.
"$bin" separation Referencewell.csv 04well.csv "${common[@]}" --tie-on "$(tie 'Reference well')" \
  --tie-on-offset "$(tie '04 - well')" --as-built main=line04.csv --as-built-sigma 0.5 -o sepr.csv --report sep.html > outr.txt
cat outr.txt
if /usr/bin/python3 "$here/../report/check_report.py" sep.html --min-charts 4 --lead least-sf > page.txt; then ok; else ko "the page"; fi
cat page.txt
/usr/bin/python3 - sepr.csv page.txt <<'PY' && ok "the page leads with the CSV's least SF and its level" || ko "the page's least SF"
import csv, re, sys
rows = list(csv.DictReader(open(sys.argv[1])))
least = min(rows, key=lambda r: float(r["separation_factor"]))
lead = dict(re.findall(r"(data-[a-z]+)=(\S+)", open(sys.argv[2]).read().split("lead least-sf", 1)[1]))
assert abs(float(lead["data-sf"]) - float(least["separation_factor"])) < 5e-5, (lead, least)
assert lead["data-level"] == least["level"] and lead["data-offset"] == least["offset"], (lead, least)
PY
finish
