#!/usr/bin/env bash
# Two drill heads meeting: simulate --intersect → intersect. Checks: MEETING.json's B − A within
# 0.3 m of the simulator's truth where the surveys alone are metres off, and inside its own 99 %
# region; both paths written in path's layout; a ranging fix misplaced by 2 m left out and named;
# a RANGING.csv without a column refused in one line naming it, with no output. From the raw
# recordings (--raw): calibrate the unit, track each log with --ranging-out, intersect on those
# fixes: B − A within 0.3 m and its 99 % region.
set -eu
bin=$1
source "$(dirname "$0")/lib.sh"
cd "$tmp"
"$bin" simulate --intersect x --seed 7 --length 1100 --gap 9 > sim.txt
check "simulate --intersect prints the tie-ons" grep -q "^intersect: --tie-on-a .* --tie-on-b .*; [0-9]* ranging fixes" sim.txt
n=$(grep -o "; [0-9]* ranging" sim.txt | grep -o "[0-9]*")
read -r -a tie <<< "$(grep -o -- '--tie-on-a [^ ]* --tie-on-b [^;]*' sim.txt)"
"$bin" intersect x.a.stations.csv x.b.stations.csv --model x.model.csv --reference x.reference.json "${tie[@]}" \
  --ranging x.ranging.csv -o a.csv --path-b b.csv --meeting m.json --ranging-out v.csv > out.txt
check "console: B − A in A's frame" grep -q "^B − A: .* ahead, .* right, .* up of A's bit" out.txt
check "console: every fix used" grep -q "^ranging fixes: $n of $n used" out.txt
check "both paths in path's layout" grep -q "^md,north_m,east_m,tvd_m,nn_m2" b.csv
/usr/bin/python3 - m.json x.truth.json "$n" <<'PY' && ok "B − A within 0.3 m and its 99 % region, the surveys alone metres off" || ko "meeting"
import json, sys
import numpy as np
m, t = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert m["format"] == "hddcal.meeting.v1"
d = np.array([m["b_minus_a"][k] for k in ("north_m", "east_m", "tvd_m")])
s = np.array([m["b_minus_a_survey_only"][k] for k in ("north_m", "east_m", "tvd_m")])
e, es = d - np.array(t["b_minus_a"]), s - np.array(t["b_minus_a"])
C = np.array(m["b_minus_a"]["covariance_m2"])
m2 = e @ np.linalg.solve(C, e)
print(f"B - A error {np.linalg.norm(e):.3f} m (m2 {m2:.2f}), surveys alone {np.linalg.norm(es):.2f} m")
assert np.linalg.norm(e) < 0.3 and m2 < 11.34 and np.linalg.norm(es) > 1.0
assert m["fixes_used"] == int(sys.argv[3]) and m["fixes_left_out"] == []
for k in ("ahead_m", "right_m", "up_m"): assert k in m["in_a_frame"]
for k in ("inclination_deg", "azimuth_deg", "dogleg_deg_per_30m"): assert k in m["steer"]
PY
"$bin" simulate --intersect y --seed 7 --length 1100 --gap 9 --bad-fix 2,2.0 > /dev/null
"$bin" intersect y.a.stations.csv y.b.stations.csv --model y.model.csv --reference y.reference.json "${tie[@]}" \
  --ranging y.ranging.csv -o a2.csv --path-b b2.csv --meeting m2.json > out2.txt
check "the misplaced fix left out" grep -q "^ranging fixes: $((n - 1)) of $n used" out2.txt
check "and named" grep -q "^left out: the fix at md_a .* (line 4)" out2.txt
# B's tie-on 180° from its first station (a slip of its azimuth): the first course would bend as
# no drill string does; refused in one line naming B's tie-on, no output.
read -r -a flipped <<< "$(echo "${tie[@]}" | /usr/bin/python3 -c "import sys; t = sys.stdin.read().split(); v = t[3].split(','); v[2] = str((float(v[2]) + 180) % 360); t[3] = ','.join(v); print(' '.join(t))")"
set +e; "$bin" intersect x.a.stations.csv x.b.stations.csv --model x.model.csv --reference x.reference.json "${flipped[@]}" \
  --ranging x.ranging.csv -o a5.csv --path-b b5.csv --meeting m5.json > /dev/null 2> err.txt; rc=$?; set -e
check "B's tie-on turned 180°: refused" test "$rc" -ne 0 -a "$(wc -l < err.txt)" = 1
check "naming B's tie-on ($(cat err.txt))" grep -q "bore B's tie-on: the course to the first station" err.txt
check "no output" test ! -e a5.csv -a ! -e m5.json
# md_b mis-entered 3 m short (the coil's offset behind B's bit taken twice): every fix agrees with
# the others but none with the surveys; refused by the pre-test, naming md_b, not a confident
# B − A 3 m off.
/usr/bin/python3 - x.ranging.csv <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
for r in rows[1:]: r[1] = f"{float(r[1]) - 3:.4f}"
csv.writer(open("mdb.csv", "w", newline="")).writerows(rows)
PY
set +e; "$bin" intersect x.a.stations.csv x.b.stations.csv --model x.model.csv --reference x.reference.json "${tie[@]}" \
  --ranging mdb.csv -o a6.csv --path-b b6.csv --meeting m6.json > /dev/null 2> err.txt; rc=$?; set -e
check "md_b 3 m off: refused (exit 3)" test "$rc" -eq 3 -a "$(wc -l < err.txt)" = 1
check "naming md_b ($(cat err.txt))" grep -q "md_b [0-9.]* m too small (the coil's offset behind B's bit)?" err.txt
check "no output" test ! -e a6.csv -a ! -e m6.json
cut -d, -f1-10 x.ranging.csv > broken.csv
set +e; "$bin" intersect x.a.stations.csv x.b.stations.csv --model x.model.csv --reference x.reference.json "${tie[@]}" \
  --ranging broken.csv -o a3.csv --path-b b3.csv --meeting m3.json > /dev/null 2> err.txt; rc=$?; set -e
check "a RANGING.csv without a column: exit ≠ 0" test "$rc" -ne 0
check "one line naming it" grep -q "broken.csv" err.txt
check "no output" test ! -e a3.csv -a ! -e m3.json
"$bin" simulate --intersect r --seed 7 --length 1100 --gap 9 --raw > /dev/null
check "one tracking log per ranging fix" test "$(ls r.ranging-*.tracklog.csv | wc -l)" = "$n"
"$bin" calibrate r.unit.procedure.csv -o cal.json > /dev/null
md_b=$(sed -n 2p r.ranging.csv | cut -d, -f2)
for f in r.ranging-*.tracklog.csv; do
  "$bin" track "$f" --calibration cal.json --reference r.reference.json --ranging-out "fix.$f" --md-b "$md_b" -o "t.$f" > /dev/null
done
{ head -1 r.ranging.csv; for f in fix.r.ranging-*.tracklog.csv; do tail -n +2 "$f"; done; } > raw.ranging.csv
check "track --ranging-out writes RANGING.csv's header" cmp -s <(head -1 "fix.r.ranging-01.tracklog.csv") <(head -1 r.ranging.csv)
"$bin" intersect r.a.stations.csv r.b.stations.csv --model r.model.csv --reference r.reference.json "${tie[@]}" \
  --ranging raw.ranging.csv -o a4.csv --path-b b4.csv --meeting m4.json > out4.txt
check "every raw fix used" grep -q "^ranging fixes: $n of $n used" out4.txt
/usr/bin/python3 - m4.json r.truth.json <<'PY' && ok "from the raw logs: B − A within 0.3 m and its 99 % region" || ko "raw meeting"
import json, sys
import numpy as np
m, t = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
e = np.array([m["b_minus_a"][k] for k in ("north_m", "east_m", "tvd_m")]) - np.array(t["b_minus_a"])
m2 = e @ np.linalg.solve(np.array(m["b_minus_a"]["covariance_m2"]), e)
print(f"raw: B - A error {np.linalg.norm(e):.3f} m (m2 {m2:.2f})")
assert np.linalg.norm(e) < 0.3 and m2 < 11.34
PY
if "$bin" track r.ranging-01.tracklog.csv --calibration cal.json --reference r.reference.json --ranging-out none.csv \
  -o none2.csv 2> err2.txt; then ko "--ranging-out without --md-b taken"; else ok; fi
check "it asks for --md-b" grep -q "give --md-b" err2.txt
check "and writes nothing" test ! -e none.csv -a ! -e none2.csv
finish
