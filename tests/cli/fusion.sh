#!/usr/bin/env bash
# A crossing pinned by surface coils. simulate --crossing (surveys with a declination
# error, an axial interference, an inclination bias, station noise and a depth scale; a coil 3 m
# beside the bore every 150 m located by the tracker) → path --fixes. Checks against the
# simulator's truth: the fused horizontal error at every station within its 95 % ellipse for
# most stations and ≤ 0.3 m at the exit, the survey-only path beside it metres off; a coil
# misplaced by 3.5 m is left out and named, the others used; PATH.csv's and the verdicts'
# layout; the report's plan view carries the fused path; bad fixes refused in one line with no
# output.
set -eu
bin=$1
source "$(dirname "$0")/lib.sh"
cd "$tmp"
tie=(--tie-on 0,78,90,0,0,0)  # the design's entry: 12° down, heading 90° (declination 0)
"$bin" simulate --crossing c --seed 11 > /dev/null
"$bin" path c.stations.csv --model c.model.csv --reference c.reference.json "${tie[@]}" --fixes c.fixes.csv \
  -o p.csv --fixes-out v.csv --report r.html > out.txt
check "console: the survey-only and fused exit" grep -q "^fused: .* stations to md" out.txt
check "console: every fix used" grep -q "^fixes: \([0-9]*\) of \1 used" out.txt
verify() {  # PATH.csv, truth, verdicts, the fix expected left out (-1: none)
  /usr/bin/python3 - "$@" <<'PY'
import csv, json, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
truth = json.load(open(sys.argv[2]))["stations"]
verdicts = list(csv.DictReader(open(sys.argv[3])))
bad = int(sys.argv[4])
assert len(rows) == len(truth), "one row per station"
for c in ("survey_north_m", "survey_east_m", "survey_tvd_m", "survey_ellipse_major_m"):
    assert c in rows[0], c
def err(r, t, pre=""):
    return math.hypot(float(r[pre + "north_m"]) - t["north_m"], float(r[pre + "east_m"]) - t["east_m"])
inside = 0
for r, t in zip(rows, truth):
    d = [float(r["north_m"]) - t["north_m"], float(r["east_m"]) - t["east_m"]]
    nn, ee, ne = float(r["nn_m2"]), float(r["ee_m2"]), float(r["ne_m2"])
    det = nn * ee - ne * ne
    m2 = (ee * d[0] ** 2 - 2 * ne * d[0] * d[1] + nn * d[1] ** 2) / det
    inside += m2 <= 5.991
fused, survey = err(rows[-1], truth[-1]), err(rows[-1], truth[-1], "survey_")
cover = inside / len(rows)
print(f"exit: fused {fused:.3f} m, survey only {survey:.3f} m; 95 % ellipse holds {100 * cover:.1f} % of the stations")
assert fused <= 0.3, "fused exit error"
assert survey > 3 * fused, "the survey alone is worse"
assert cover >= 0.80, "coverage"
used = [int(v["used"]) for v in verdicts]
for i, u in enumerate(used):
    assert u == (0 if i == bad else 1), f"fix {i} used {u}"
    if i == bad:
        assert float(verdicts[i]["normalised_residual"]) > 4.03, "the bad fix's residual"
PY
}
check "fused against the truth" verify p.csv c.truth.json v.csv -1
check "report: the fused path in the plan view" grep -q '"fused_stations"' r.html
"$bin" simulate --crossing b --seed 11 --bad-fix 3,3.5 > /dev/null
"$bin" path b.stations.csv --model b.model.csv --reference b.reference.json "${tie[@]}" --fixes b.fixes.csv \
  -o pb.csv --fixes-out vb.csv > outb.txt
check "console: the bad fix named" grep -q "^left out: the fix at md .* (line 5)" outb.txt
check "the bad fix left out, the path still fused" verify pb.csv b.truth.json vb.csv 3
# Bad fixes: one line naming the file, line and column; nothing written.
refuse() {  # label, expected text, fixes file
  rm -f bad.csv
  if "$bin" path c.stations.csv --model c.model.csv --reference c.reference.json "${tie[@]}" --fixes "$3" -o bad.csv \
       > /dev/null 2> err.txt; then ko "$1: accepted"; return; fi
  if [ -e bad.csv ]; then ko "$1: output written"; return; fi
  if [ "$(wc -l < err.txt)" != 1 ] || ! grep -q "$2" err.txt; then ko "$1: $(cat err.txt)"; return; fi
  ok "$1: $(cat err.txt)"
}
head -1 c.fixes.csv | sed 's/,cov_ed_m2//' > f1.csv; sed -n 2p c.fixes.csv | sed 's/,[^,]*$//' >> f1.csv
refuse "a missing column" "f1.csv:1:1: missing column 'cov_ed_m2'" f1.csv
{ head -1 c.fixes.csv; sed -n 2p c.fixes.csv | awk -F, -v OFS=, '{$9="-0.1"; print}'; } > f2.csv
refuse "a negative σ" "f2.csv:2:.*a σ lies in (0, 1000) m" f2.csv
{ head -1 c.fixes.csv; sed -n 2p c.fixes.csv | awk -F, -v OFS=, '{$1="5000"; print}'; } > f3.csv
refuse "a fix beyond the path" "f3.csv:2:1: the fix's md 5000 lies outside the stations" f3.csv
{ head -1 c.fixes.csv; sed -n 2p c.fixes.csv | awk -F, -v OFS=, '{$12="0.01"; print}'; } > f4.csv
refuse "a covariance that is none" "f4.csv:2:.*not positive definite" f4.csv
# A relative position of 15 km (mm written for m) is beyond the tracker's reach.
{ head -1 c.fixes.csv; sed -n 2p c.fixes.csv | awk -F, -v OFS=, '{$6=$6*1000; $7=$7*1000; $8=$8*1000; print}'; } > f5.csv
refuse "a relative position in mm" "f5.csv:2:[0-9]*: the coil .* m from the unit lies beyond a tracker's reach" f5.csv
# Fixes that contradict the survey: no path, exit 3, one line naming the fixes' file.
contradict() {  # label, expected text, path options...
  local label=$1 text=$2; shift 2
  rm -f bad.csv; local rc=0
  "$bin" path c.stations.csv --model c.model.csv --reference c.reference.json -o bad.csv "$@" > /dev/null 2> err.txt || rc=$?
  if [ "$rc" = 3 ] && [ ! -e bad.csv ] && [ "$(wc -l < err.txt)" = 1 ] && grep -q "$text" err.txt; then ok "$label: $(cat err.txt)"
  else ko "$label: exit $rc, $(cat err.txt)"; fi
}
# Without --tie-on the path starts at its first station while the fixes are from the entry.
contradict "fixes of the entry's frame, no tie-on" "c.fixes.csv: 6 of 6 coil fixes disagree with the survey" --fixes c.fixes.csv
awk -F, -v OFS=, 'NR > 1 {$2 += 30; $3 += 40} {print}' c.fixes.csv > f6.csv
contradict "every coil 50 m off" "f6.csv: 6 of 6 coil fixes disagree" "${tie[@]}" --fixes f6.csv
awk -F, -v OFS=, 'NR == 1 || NR == 3 {if (NR == 3) $2 += 100; print}' c.fixes.csv > f7.csv
contradict "a lone fix 100 m off" "f7.csv: 1 of 1 coil fixes disagree" "${tie[@]}" --fixes f7.csv
# Two fixes, the second 3.5 m off: the survey tells which one is bad.
awk -F, -v OFS=, 'NR <= 3 {if (NR == 3) $3 += 3.5; print}' c.fixes.csv > f8.csv
"$bin" path c.stations.csv --model c.model.csv --reference c.reference.json "${tie[@]}" --fixes f8.csv -o p8.csv   --fixes-out v8.csv > /dev/null
check "of two fixes the bad one left out" test "$(cut -d, -f5 v8.csv | tr '\n' ' ')" = "used 1 0 "
if "$bin" path c.stations.csv --model c.model.csv --reference c.reference.json -o x.csv --fixes-out y.csv 2> err.txt; then
  ko "--fixes-out without --fixes accepted"
else ok "--fixes-out without --fixes: $(cat err.txt)"; fi
finish
