#!/usr/bin/env bash
# The reference field: `hddcal reference` against NOAA's WMM2025 test values
# (tests/data/geomag: total field within 0.06 nT, dip and declination within 0.006°, at the
# table's 2025.0 rows, 1 January 2025), the written file read back by path (the same path with
# --reference FILE as with --site/--date), and the refusals: a date outside 2025–2030 exit 2
# unless --extrapolate, a site off the Earth exit 64, --site without --date exit 64.
set -eu
bin=$1; data=$2
source "$(dirname "$0")/lib.sh"
n=0
while IFS=, read -r year h lat lon x y z hh f inc dec; do
  [[ $year == 2025.0 ]] || continue
  "$bin" reference --site "$lat,$lon,$(/usr/bin/python3 -c "print($h * 1000)")" --date 2025-01-01 -o "$tmp/r$n.json" > /dev/null
  if /usr/bin/python3 - "$tmp/r$n.json" "$f" "$inc" "$dec" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); f, inc, dec = map(float, sys.argv[2:5])
assert abs(r["Btotal (nT)"] - f) < 0.06 and abs(r["Dip (deg)"] - inc) < 0.006 and abs(r["Declination (deg)"] - dec) < 0.006, r
assert r["Btotal sigma (nT)"] == 138 and r["Dip sigma (deg)"] == 0.2 and r["Model"] == "WMM-2025"
PY
  then ok; else ko "test point $lat,$lon,$h km"; fi
  n=$((n + 1))
done < <(tail -n +2 "$data/geomag/WMM2025_TEST_VALUES.csv")
[[ $n -eq 6 ]] && ok || ko "expected 6 test points at 2025.0, found $n"

w=$data/iscwsa/mwd-rev5.example-1
"$bin" reference --site 50.08,14.42,300 --date 2026-12-17 -o "$tmp/site.json" > /dev/null
"$bin" path "$w.wellpath.csv" --model "$w.model.csv" --reference "$tmp/site.json" -o "$tmp/a.csv" > /dev/null
"$bin" path "$w.wellpath.csv" --model "$w.model.csv" --site 50.08,14.42,300 --date 2026-12-17 -o "$tmp/b.csv" > /dev/null
if cmp -s "$tmp/a.csv" "$tmp/b.csv"; then ok; else ko "path --reference FILE and --site/--date differ"; fi

refused() {  # name, exit code, text, args
  local name=$1 want=$2 text=$3; shift 3
  set +e; "$bin" "$@" > /dev/null 2> "$tmp/err"; local rc=$?; set -e
  if [[ $rc -eq $want && $(wc -l < "$tmp/err") -eq 1 ]] && grep -qF -- "$text" "$tmp/err" && [[ ! -e $tmp/x.json ]]; then ok
  else ko "$name (rc $rc): $(cat "$tmp/err")"; fi
}
refused "a date after the model" 2 "--date: 2031-01-01 lies outside WMM-2025's validity" reference --site 50,14,0 --date 2031-01-01 -o "$tmp/x.json"
refused "a date before the model" 2 "--date: 2024-12-31 lies outside" reference --site 50,14,0 --date 2024-12-31 -o "$tmp/x.json"
refused "a latitude of 95°" 64 "--site: a site's latitude lies in −90…90°" reference --site 95,14,0 --date 2026-01-01 -o "$tmp/x.json"
refused "--site without --date" 64 "--site requires --date" survey "$data/paper-unit.stations.csv" --site 50,14,0 -o "$tmp/x.json"
refused "not a date" 64 "--date: must be a date YYYY-MM-DD" reference --site 50,14,0 --date 2026-02-30 -o "$tmp/x.json"
"$bin" reference --site 50,14,0 --date 2031-01-01 --extrapolate -o "$tmp/late.json" > /dev/null && ok || ko "--extrapolate"
refused "extrapolated to 9999" 64 "beyond the 5 years a model's secular variation can be extrapolated" reference --site 50,14,0 --date 9999-12-31 --extrapolate -o "$tmp/x.json"
# A reference given as TOTAL_nT,DIP_deg: swapped, or the dip in radians, or beyond ±90°.
st="$data/paper-unit.stations.csv"
refused "total and dip swapped" 64 "the total field and the dip look swapped" survey "$st" --reference 66.255,49528 -o "$tmp/x.json"
refused "dip in radians" 64 "it looks like radians (66.23°)" survey "$st" --reference 49528,1.156 -o "$tmp/x.json"
refused "dip beyond 90°" 64 "lies outside −90…90°" survey "$st" --reference 49528,96 -o "$tmp/x.json"
finish
[[ $fail -eq 0 ]]
