#!/usr/bin/env bash
# A crossing surveyed by the unit comes out the right way up. simulate --bore
# (hddcal's own crossing: entry 12° down, bends of 300 m radius, level at 27 m, exit 10° up to
# the surface) → calibrate the unit's procedure → survey the stations → path with the Rev5
# model. Checks against the simulator's truth: TVD within 0.5 m at every station (the tie-on
# at the entry; without it the first station at the origin, the truth taken from there); the
# deepest station on the level run; never above ground; the truth's drilling inclination is
# 90° + pitch at every station and survey's within 0.1°; the plan's tie-on; a survey result of
# the old convention and references in µT or m/s² refused with one line.
set -eu
bin=$1; data=$2
source "$(dirname "$0")/lib.sh"
model=$data/iscwsa/mwd-rev5.example-1.model.csv

# Two crossings: the paper's unit heading East (declination 0) and a random unit heading
# North-East at a site with a declination of 4°.
run_crossing() {  # name, preset, seed, heading, declination
  local n=$1
  "$bin" simulate --preset "$2" --seed "$3" -o "$tmp/$n.proc.csv" --bore "$tmp/$n.st.csv" --bore-truth "$tmp/$n.truth.json" \
      --depth 27 --heading "$4" --declination "$5"
  "$bin" calibrate "$tmp/$n.proc.csv" -o "$tmp/$n.cal.json" -q
  "$bin" survey "$tmp/$n.st.csv" --calibration "$tmp/$n.cal.json" -o "$tmp/$n.sv.csv" > /dev/null
  printf '{"G (m/s2)": 9.80665, "Btotal (nT)": 48280.4, "Dip (deg)": 65.56, "Declination (deg)": %s, "Depth Units": "m"}\n' \
      "$5" > "$tmp/$n.ref.json"
  local tie
  tie=$(/usr/bin/python3 -c "import json,sys; t=json.load(open(sys.argv[1]))['tie_on']; print(f\"{t['md_m']},{t['inclination_deg']},{t['azimuth_deg']},{t['north_m']},{t['east_m']},{t['tvd_m']}\")" "$tmp/$n.truth.json")
  "$bin" path "$tmp/$n.sv.csv" --model "$model" --reference "$tmp/$n.ref.json" -o "$tmp/$n.free.csv" > /dev/null
  "$bin" path "$tmp/$n.sv.csv" --model "$model" --reference "$tmp/$n.ref.json" -o "$tmp/$n.tied.csv" --tie-on "$tie" > /dev/null
  if /usr/bin/python3 - "$tmp/$n" <<'PY'
import csv, json, sys
base = sys.argv[1]
truth = json.load(open(base + ".truth.json"))
st, tie = truth["stations"], truth["tie_on"]
survey = list(csv.DictReader(open(base + ".sv.csv")))
# The truth's convention and survey's: inclination = 90° + pitch (formats.md).
assert all(abs(t["inclination_deg"] - (90 + t["pitch_deg"])) < 1e-9 for t in st)
worst_inc = max(abs(float(r["inclination_deg"]) - t["inclination_deg"]) for r, t in zip(survey, st))
assert worst_inc < 0.1, worst_inc
assert min(t["inclination_deg"] for t in st) < 80 and max(t["inclination_deg"] for t in st) > 99  # down, then up
for name, origin in (("tied", (0.0, 0.0, 0.0)), ("free", (st[0]["north_m"], st[0]["east_m"], st[0]["tvd_m"]))):
    rows = list(csv.DictReader(open(f"{base}.{name}.csv")))
    assert len(rows) == len(st)
    dtvd = [float(r["tvd_m"]) - (t["tvd_m"] - origin[2]) for r, t in zip(rows, st)]
    worst = max(abs(d) for d in dtvd)
    assert worst <= 0.5, (name, worst)
    # The deepest station lies on the level run, at its depth; the exit back at the surface.
    deep = max(range(len(rows)), key=lambda k: float(rows[k]["tvd_m"]))
    assert abs(st[deep]["inclination_deg"] - 90) < 1e-9, st[deep]
    assert abs(float(rows[deep]["tvd_m"]) + origin[2] - truth["cfg"]["depth_m"]) <= 0.5
    assert min(float(r["tvd_m"]) + origin[2] for r in rows) > -0.5  # never above ground
    print(f"{name}: {len(rows)} stations, worst |ΔTVD| {worst:.3f} m, deepest {float(rows[deep]['tvd_m']) + origin[2]:.2f} m "
          f"at md {rows[deep]['md']}, exit TVD {float(rows[-1]['tvd_m']) + origin[2]:.2f} m")
# With the tie-on the first station is where the truth has it (within the first course's error).
r0, t0 = list(csv.DictReader(open(base + ".tied.csv")))[0], st[0]
assert all(abs(float(r0[k]) - t0[k]) < 0.05 for k in ("north_m", "east_m", "tvd_m")), (r0, t0)
PY
  then ok; else ko "crossing $n"; fi
}
run_crossing east paper 1 90 0
run_crossing northeast random 5 45 4

# The plan's tie-on: the design itself as the plan, tied at the entry, gives deviations below
# 0.5 m (the survey's error); tied 2 m deeper it reads 2 m high.
/usr/bin/python3 - "$tmp/east.truth.json" > "$tmp/plan.csv" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))
print("md,inclination_deg,azimuth_true_deg")
for s in [t["tie_on"]] + t["stations"]:
    print(f"{s['md_m']},{s['inclination_deg']},{s['azimuth_true_deg']}")
PY
tie="0,78,90,0,0,0"
"$bin" path "$tmp/east.sv.csv" --model "$model" --reference "$tmp/east.ref.json" -o "$tmp/plan0.csv" --tie-on "$tie" \
    --plan "$tmp/plan.csv" > /dev/null
"$bin" path "$tmp/east.sv.csv" --model "$model" --reference "$tmp/east.ref.json" -o "$tmp/plan2.csv" --tie-on "$tie" \
    --plan "$tmp/plan.csv" --plan-tie-on 0,78,90,0,0,2 > /dev/null
if /usr/bin/python3 - "$tmp/plan0.csv" "$tmp/plan2.csv" <<'PY'
import csv, sys
a = list(csv.DictReader(open(sys.argv[1]))); b = list(csv.DictReader(open(sys.argv[2])))
assert max(abs(float(r["high_m"])) for r in a) < 0.5 and max(abs(float(r["right_m"])) for r in a) < 0.5
# The plan 2 m deeper: every station about 2 m above it (high is across the bore, ≈ vertical).
assert all(abs(float(y["high_m"]) - float(x["high_m"]) - 2.0) < 0.1 for x, y in zip(a, b))
PY
then ok; else ko "plan tie-on"; fi

bad() {  # name, expected text (grep -E), expected rc, command arguments...
  local name=$1 text=$2 want=$3; shift 3
  set +e; "$bin" "$@" 2> "$tmp/err" > /dev/null; local rc=$?; set -e
  if [[ $rc -eq $want && $(wc -l < "$tmp/err") -eq 1 ]] && grep -qE -e "$text" "$tmp/err"; then ok
  else ko "$name (rc $rc): $(cat "$tmp/err")"; fi
}
# A survey result written as 90° − pitch (an earlier version): refused at its cell.
awk -F, -v OFS=, 'NR == 1 { for (i = 1; i <= NF; i++) { if ($i == "pitch_deg") p = i; if ($i == "inclination_deg") c = i }; print; next }
                  { $c = sprintf("%.4f", 90 - $p); print }' "$tmp/east.sv.csv" > "$tmp/old.sv.csv"
bad "old convention" "old.sv.csv:2:[0-9]+: inclination_deg .* is not 90° \+ pitch_deg" 2 \
    path "$tmp/old.sv.csv" --model "$model" --reference "$tmp/east.ref.json" -o "$tmp/never.csv"
bad "tie-on beyond the first station" "tie-on: its md 50 m lies beyond" 64 \
    path "$tmp/east.sv.csv" --model "$model" --reference "$tmp/east.ref.json" -o "$tmp/never.csv" --tie-on 50,78,90,0,0,0
bad "tie-on inclination" "--tie-on: the inclination 278° lies outside 0…180°" 64 \
    path "$tmp/east.sv.csv" --model "$model" --reference "$tmp/east.ref.json" -o "$tmp/never.csv" --tie-on 0,278,90,0,0,0
# References checked like readings (the examples' site: 48,332 nT, dip 65.556°).
st=$data/paper-unit.stations.csv
bad "reference in µT" "--reference: the total field 48.332 nT is outside .*; it looks like µT" 64 survey "$st" -o "$tmp/never.csv" --reference 48.332,65.556
bad "gravity in m/s²" "--reference-gravity: 9.81 mg is outside .*; it looks like m/s²" 64 survey "$st" -o "$tmp/never.csv" --reference-gravity 9.81
bad "gravity in g" "--reference-gravity: 1 mg is outside .*; it looks like g" 64 survey "$st" -o "$tmp/never.csv" --reference-gravity 1
bad "track reference in µT" "--reference: the total field 48.332 nT is outside .*; it looks like µT" 64 \
    track "$data/paper-unit.tracking.csv" -o "$tmp/never.csv" --reference 48.332,65.556
bad "track reference not finite" "--reference: the total field nan nT is outside" 64 \
    track "$data/paper-unit.tracking.csv" -o "$tmp/never.csv" --reference nan,65
[[ ! -e $tmp/never.csv ]] && ok || ko "an output was written by a refused run"
finish
[[ $fail -eq 0 ]]
