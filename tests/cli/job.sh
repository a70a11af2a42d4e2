#!/usr/bin/env bash
# The crossing as one command: simulate --job DIR → job DIR/job.json -o OUT. Checks: every file
# of OUT_DIR, each readable by the command that reads its format (path --fixes takes fixes.csv,
# path --model takes model.csv, --reference takes reference.json, survey takes calibration.json);
# the fused path against the simulator's truth (exit within 0.15 m, the survey alone beside it
# metres off); the terminal's lines are job.log's; a job whose inputs disagree (another unit's
# calibration, a missing coil log) stops in one line naming the file, exit ≠ 0, no OUT_DIR and
# an OUT_DIR that existed left as it was; simulate --job refuses options of other modes.
set -eu
bin=$1
source "$(dirname "$0")/lib.sh"
cd "$tmp"
"$bin" simulate --job j --seed 21 --job-poles 2 > sim.txt
check "simulate --job: its one line" grep -q "^job: 105 stations, 6 coils" sim.txt
for f in job.json unit.procedure.csv stations.csv bha.json coil-01.tracklog.csv coil-06.tracklog.csv truth.json; do
  check "simulate --job wrote $f" test -s "j/$f"
done
"$bin" job j/job.json -o out --report > term.txt
for f in calibration.json reference.json survey.csv interference.json fixes.csv model.csv path.csv report.html steer.html job.log; do
  check "OUT_DIR has $f" test -s "out/$f"
done
# steer.html: the driller's screen with its state embedded, the state the job's own (its
# stations and their positions those of path.csv, the picture at the last station).
/usr/bin/python3 - out/steer.html out/path.csv <<'PY' && ok "steer.html holds the job's state" || ko "steer.html's state"
import csv, json, re, sys
page = open(sys.argv[1]).read()
state = json.loads(re.search(r'<script id="state" type="application/json">(.*?)</script>', page, re.S).group(1))
rows = list(csv.DictReader(open(sys.argv[2])))
assert state["format"] == "hddcal.steer.v1" and len(state["stations"]) == len(rows), (len(state["stations"]), len(rows))
last = rows[-1]
assert abs(state["picture"]["md_m"] - float(last["md"])) < 1e-3, (state["picture"]["md_m"], last["md"])
assert abs(state["stations"][-1]["north_m"] - float(last["north_m"])) < 1e-3
assert all(c["used"] for c in state["coils"]) and len(state["coils"]) == 6, state["coils"]
PY
check "the terminal's lines are job.log's" cmp -s term.txt out/job.log
check "job.log: every fix used" grep -q "; 6 of 6 fixes used" out/job.log
check "survey.csv has the true azimuth" grep -q "azimuth_true_deg" out/survey.csv
# Every file reads back through its own reader: the results of the job are other commands' inputs.
"$bin" survey j/stations.csv --calibration out/calibration.json --reference out/reference.json -o s2.csv > /dev/null
check "calibration.json and reference.json feed survey" test -s s2.csv
# The tie-on as a survey result's rows read: the magnetic azimuth (true − the declination).
tie=$(/usr/bin/python3 -c 'import json; j = json.load(open("j/job.json"))["tie_on"]; d = json.load(open("out/reference.json"))["Declination (deg)"]; print(",".join(str(v) for v in (j["md_m"], j["inclination_deg"], (j["azimuth_deg"] - d) % 360, 0, 0, 0)))')
"$bin" path out/survey.csv --model out/model.csv --reference out/reference.json --fixes out/fixes.csv --tie-on "$tie" -o p2.csv > p2.txt
check "model.csv and fixes.csv feed path" grep -q "^fixes: 6 of 6 used" p2.txt
/usr/bin/python3 - out/path.csv j/truth.json <<'PY' && ok "the fused exit within 0.15 m of the truth, the survey alone metres off" || ko "fused exit"
import csv, json, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
truth = json.load(open(sys.argv[2]))["stations"]
assert len(rows) == len(truth)
r, t = rows[-1], truth[-1]
fused = math.hypot(float(r["north_m"]) - t["north_m"], float(r["east_m"]) - t["east_m"])
survey = math.hypot(float(r["survey_north_m"]) - t["north_m"], float(r["survey_east_m"]) - t["east_m"])
print(f"exit: fused {fused:.3f} m, survey alone {survey:.2f} m")
assert fused < 0.15 and survey > 5 * fused, (fused, survey)
PY
# Coil logs without their epoch column: each log one epoch (the unit still at its station).
cp -r j jne
for f in jne/coil-*.tracklog.csv; do /usr/bin/python3 - "$f" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
i = rows[0].index("epoch")
csv.writer(open(sys.argv[1], "w", newline="")).writerows([r[:i] + r[i + 1:] for r in rows])
PY
done
"$bin" job jne/job.json -o outne -q
check "logs without an epoch column: every fix used" grep -q "; 6 of 6 fixes used" outne/job.log
# Inputs that disagree: one line naming the file, no OUT_DIR.
"$bin" simulate --job k --seed 22 --job-poles 1 > /dev/null
/usr/bin/python3 - j/job.json out/calibration.json <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j["procedure"] = None; j["calibration"] = "../" + sys.argv[2]
json.dump(j, open("k/other-unit.json", "w"))
j = json.load(open("k/job.json")); j["coils"][3]["log"] = "no-such.tracklog.csv"
json.dump(j, open("k/missing-log.json", "w"))
PY
cp k/unit.procedure.csv before.csv
for job in other-unit missing-log; do
  set +e; "$bin" job "k/$job.json" -o bad-out > /dev/null 2> err.txt; rc=$?; set -e
  check "$job: exit ≠ 0" test "$rc" -ne 0
  check "$job: one line" test "$(wc -l < err.txt)" -eq 1
  check "$job: no OUT_DIR" test ! -e bad-out
done
check "another unit's calibration named" grep -q "calibration.json: the stations of .* do not fit" <(set +e; "$bin" job k/other-unit.json -o bad-out 2>&1)
check "the missing log named" grep -q "no-such.tracklog.csv" <(set +e; "$bin" job k/missing-log.json -o bad-out 2>&1)
mkdir keep && echo "old" > keep/path.csv
set +e; "$bin" job k/other-unit.json -o keep > /dev/null 2>&1; set -e
check "an existing OUT_DIR left as it was" test "$(cat keep/path.csv)" = "old"
check "the inputs untouched" cmp -s before.csv k/unit.procedure.csv
set +e; "$bin" simulate --job x --coil-every 50 > /dev/null 2> err.txt; rc=$?; set -e
check "simulate --job refuses another mode's option" test "$rc" -ne 0
check "and says which" grep -q -- "--coil-every does nothing with --job" err.txt
# simulate --job --job-drill: the job as it is drilled ends as the job written at once (the same
# stations, every coil's log, the design as plan.csv).
"$bin" simulate --job once --seed 21 > /dev/null
"$bin" simulate --job drilled --seed 21 --job-drill 0 > drilled.txt
check "drilled: the stations one by one, the same in the end" cmp -s once/stations.csv drilled/stations.csv
check "drilled: every file" test "$(ls once)" = "$(ls drilled)"
check "drilled: a line per station" test "$(grep -c '^station ' drilled.txt)" -eq "$(($(wc -l < once/stations.csv) - 1))"
check "the design as the plan" grep -q '"plan": "plan.csv"' once/job.json
finish
