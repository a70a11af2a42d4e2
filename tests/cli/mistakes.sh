#!/usr/bin/env bash
# The slips a crew makes, each refused in one line naming the file and the key, with the likely
# cause, exit ≠ 0 and no OUT_DIR (never a confident wrong answer); or, where the slip is
# harmless, the same answer: a site with its longitude's sign flipped (with the interference
# estimated and without), JOB.json keys misspelt (the nearest key named), a tie-on azimuth
# given magnetic, a tie-on md in feet, every coil's moment of the wrong sign, one coil log
# listed twice, a NUL in a file name; a coil log listing mag2 before mag1 (the same path), a
# station that fails its checks (left out, named), no coils (said), a run into the OUT_DIR of
# an earlier one (only this run's files). A job interrupted while it calibrates: interrupt.sh.
set -eu
bin=$1
source "$(dirname "$0")/lib.sh"
cd "$tmp"
"$bin" simulate --job j --seed 23 --job-poles 0 > /dev/null
"$bin" job j/job.json -o base -q
check "the job as simulated: every fix used" grep -q "; 6 of 6 fixes used" base/job.log
# edit NAME PYTHON: j/NAME.json from j/job.json, changed by the Python statements (on `j`).
edit() {
  /usr/bin/python3 - "$1" "$2" <<'PY'
import json, sys
j = json.load(open("j/job.json"))
exec(sys.argv[2])
open("j/" + sys.argv[1] + ".json", "w").write(json.dumps(j))
PY
}
# refused NAME WORDS...: the job j/NAME.json refused in one line that holds each of WORDS, exit
# ≠ 0, no OUT_DIR.
refused() {
  local name=$1; shift
  set +e; "$bin" job "j/$name.json" -o "out-$name" > /dev/null 2> err.txt; local rc=$?; set -e
  check "$name: exit ≠ 0" test "$rc" -ne 0
  check "$name: one line" test "$(wc -l < err.txt)" -eq 1
  check "$name: no OUT_DIR" test ! -e "out-$name"
  for w in "$@"; do check "$name: the line says '$w' ($(cat err.txt))" grep -qF -- "$w" err.txt; done
}
edit site 'j["site"]["longitude_deg"] = -j["site"]["longitude_deg"]'
refused site "j/site.json: site:" "is not the reference's" "a longitude or latitude sign?"
edit site-off 'j["site"]["longitude_deg"] = -j["site"]["longitude_deg"]; j["interference"] = "off"'
refused site-off "j/site-off.json: site:" "none of the 105 stations passes its checks" "a wrong site"
edit coil 'j["coil"] = j.pop("coils")'
refused coil "j/coil.json: coil: an unknown key; did you mean \`coils\`?"
edit sigma 'j["coils"][2]["position_sigma"] = j["coils"][2].pop("position_sigma_m")'
refused sigma "coils[2].position_sigma: an unknown key; did you mean \`position_sigma_m\`?"
edit bha 'j["BHA"] = j.pop("bha")'
refused bha "BHA: an unknown key; did you mean \`bha\`?"
edit plna 'j["plna"] = None'
refused plna "plna: an unknown key; did you mean \`plan\`?"
dec=$(/usr/bin/python3 -c 'import json; print(json.load(open("base/reference.json"))["Declination (deg)"])')
edit magnetic "j['tie_on']['azimuth_deg'] = (j['tie_on']['azimuth_deg'] - $dec) % 360"
refused magnetic "tie_on: the course to the first station" "a magnetic azimuth given as true? the declination here is"
edit feet 'j["tie_on"]["md_m"] = 9.6 / 0.3048'
refused feet "j/feet.json: tie_on: its md 31.4961 m lies beyond the first station's (9.6 m); in ft?"
edit coilfeet 'j["coils"][5]["md_m"] = j["coils"][5]["md_m"] / 0.3048'
refused coilfeet "coils[5].md_m:" "lies beyond the survey" "in ft?"
edit sign 'for c in j["coils"]: c["moment_Am2"] = [-x for x in c["moment_Am2"]]'
refused sign "coils: every one of the 6 coils is left out" "moment_Am2 of the wrong sign"
edit twice 'j["coils"][4]["log"] = j["coils"][1]["log"]'
refused twice "coils[4].log: coil-02.tracklog.csv is coils[1]'s log again"
edit nul 'j["coils"][0]["log"] += "\u0000x"'
refused nul "coils[0].log: a file name with a control character"
# A coil log that lists mag2 before mag1: each magnetometer keeps its own place (the BHA's, by
# name): the same fixes, the same path.
cp -r j swapped
for f in swapped/coil-*.tracklog.csv; do /usr/bin/python3 - "$f" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
h = rows[0]
order = [h.index(c) for c in h if not c.startswith("mag")]
at = h.index("mag1_x")
m1 = [h.index("mag1_" + a) for a in "xyz"]; m2 = [h.index("mag2_" + a) for a in "xyz"]
cols = order[:at] + m2 + m1 + order[at:]
csv.writer(open(sys.argv[1], "w", newline="")).writerows([[r[i] for i in cols] for r in rows])
PY
done
check "the swapped log's header" grep -q "mag2_x,mag2_y,mag2_z,mag1_x" swapped/coil-01.tracklog.csv
"$bin" job swapped/job.json -o out-swapped -q
/usr/bin/python3 - base/path.csv out-swapped/path.csv <<'PY' && ok "mag2 before mag1: the same path (within 1 mm)" || ko "swapped magnetometers"
import csv, sys
a, b = (list(csv.DictReader(open(f))) for f in sys.argv[1:3])
assert len(a) == len(b)
worst = max(abs(float(x[k]) - float(y[k])) for x, y in zip(a, b) for k in ("north_m", "east_m", "tvd_m"))
assert worst < 1e-3, worst
PY
# A station that fails its checks (its accelerometer 3 % off: |g| 30 mg from the reference) is
# left out of the path and named; the path is still right.
cp -r j badstation
/usr/bin/python3 - badstation/stations.csv <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
h = rows[0]
for c in ("acc_x", "acc_y", "acc_z"):
    rows[40][h.index(c)] = f"{float(rows[40][h.index(c)]) * 1.03:.4f}"
csv.writer(open(sys.argv[1], "w", newline="")).writerows(rows)
PY
md40=$(sed -n 41p badstation/stations.csv | cut -d, -f2)
"$bin" job badstation/job.json -o out-bad -q
check "a station failing its checks: named as left out" grep -q "104 pass the checks; left out of the path: md $md40 (|g|" out-bad/job.log
check "and the path has one station fewer" test "$(tail -n +2 out-bad/path.csv | wc -l)" = 104
# path on that survey.csv leaves the station out too, and says so.
tie=$(/usr/bin/python3 -c 'import json; j = json.load(open("badstation/job.json"))["tie_on"]; d = json.load(open("out-bad/reference.json"))["Declination (deg)"]; print(",".join(str(v) for v in (j["md_m"], j["inclination_deg"], (j["azimuth_deg"] - d) % 360, 0, 0, 0)))')
"$bin" path out-bad/survey.csv --model out-bad/model.csv --reference out-bad/reference.json --tie-on "$tie" -o p-bad.csv > p-bad.txt
check "path: the failing station left out and said" grep -q "^left out: 1 station that fail their checks: md $md40 (|g|" p-bad.txt
check "path: 104 stations" test "$(tail -n +2 p-bad.csv | wc -l)" = 104
# No coils: said, in the log and on the terminal.
edit nocoils 'j["coils"] = []'
"$bin" job j/nocoils.json -o out-none > term.txt
check "no coils: said" grep -q "^coils: none" term.txt
# An OUT_DIR of an earlier run (with its report and interference estimate) holds only this
# run's files afterwards.
"$bin" job j/job.json -o again --report -q
check "the first run's report" test -s again/report.html
edit off 'j["interference"] = "off"'
"$bin" job j/off.json -o again -q
check "the earlier run's report.html gone" test ! -e again/report.html
check "and its interference.json" test ! -e again/interference.json
check "this run's job.log: no interference estimated" test -z "$(grep "^interference" again/job.log)"
# Sizes bounded before any work: a simulated job of 10⁶ coils, a ranging md beyond 100 km.
set +e; timeout 10 "$bin" simulate --job huge --job-coil-every 1e-3 > /dev/null 2> err.txt; rc=$?; set -e
check "10⁶ coils: refused at once" test "$rc" -ne 0 -a "$rc" -ne 124
check "and says why" grep -q "makes up to 2e+06 coils, beyond 10000" err.txt
check "nothing written" test ! -e huge
set +e; "$bin" track j/coil-01.tracklog.csv --calibration base/calibration.json -o t.csv --ranging-out r.csv --md-b 1e308 \
  --declination 1 > /dev/null 2> err.txt; rc=$?; set -e
check "--md-b 1e308: refused" test "$rc" -ne 0
check "--md-b: one line naming it" grep -q -- "--md-b" err.txt
check "--md-b: nothing written" test ! -e r.csv -a ! -e t.csv
finish
