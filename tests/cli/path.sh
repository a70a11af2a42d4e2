#!/usr/bin/env bash
# hddcal path on the ISCWSA example wells (tests/data/iscwsa): SOURCES.csv against
# the workbooks' diagnostic covariances (every source, six elements, 1 % + 0.002 m²); the same
# well in feet gives the same positions (m) and covariances (m²); a plan offset by a known
# amount is seen as that deviation; bad inputs get one line, exit 2 and no output.
set -eu
bin=$1; data=$2/iscwsa
source "$(dirname "$0")/lib.sh"
for rev in rev4 rev5; do
  w=$data/mwd-$rev.example-1
  "$bin" path "$w.wellpath.csv" --model "$w.model.csv" --reference "$w.reference.json" \
      -o "$tmp/$rev.csv" --per-source "$tmp/$rev.sources.csv" > "$tmp/$rev.out"
  if /usr/bin/python3 - "$tmp/$rev.sources.csv" "$w.validation.csv" <<'PY'
import csv, sys
got = {}
for r in csv.DictReader(open(sys.argv[1])):
    got[(float(r["md"]), r["source"])] = [float(r[k]) for k in ("nn", "ee", "vv", "ne", "nv", "ev")]
worst, n = 0.0, 0
for r in csv.DictReader(open(sys.argv[2])):
    src = {"XCLA": "XCLL", "Totals": "TOTAL"}.get(r["source"], r["source"])   # the workbooks' names
    g = got[(float(r["md"]), src)]
    for k, v in zip(("nn", "ee", "vv", "ne", "nv", "ev"), g):
        ref = float(r[k]); tol = 0.01 * abs(ref) + 0.002
        worst = max(worst, abs(v - ref) / tol); n += 1
print(f"{sys.argv[2]}: {n} elements, worst deviation {worst:.3f} of the tolerance")
sys.exit(0 if worst <= 1 else 1)
PY
  then ok; else ko "$rev diagnostics"; fi
done

# Feet: the same well with md in ft and the reference saying ft.
w=$data/mwd-rev5.example-1
awk -F, 'NR == 1 { print; next } { printf "%.10g,%s,%s\n", $1 / 0.3048, $2, $3 }' "$w.wellpath.csv" > "$tmp/ft.csv"
sed 's/"Depth Units": "m"/"Depth Units": "ft"/' "$w.reference.json" > "$tmp/ft.reference.json"
"$bin" path "$tmp/ft.csv" --model "$w.model.csv" --model-info "$w.model-info.json" --reference "$tmp/ft.reference.json" \
    -o "$tmp/ft.path.csv" > /dev/null
if /usr/bin/python3 - "$tmp/rev5.csv" "$tmp/ft.path.csv" <<'PY'
import csv, sys
a = list(csv.DictReader(open(sys.argv[1]))); b = list(csv.DictReader(open(sys.argv[2])))
assert len(a) == len(b)
for x, y in zip(a, b):
    assert abs(float(x["md"]) - float(y["md"]) * 0.3048) < 1e-5
    for k in ("north_m", "east_m", "tvd_m"): assert abs(float(x[k]) - float(y[k])) < 2e-4, (k, x[k], y[k])
    for k in ("nn_m2", "ee_m2", "vv_m2", "ne_m2"): assert abs(float(x[k]) - float(y[k])) <= 1e-6 * max(1, abs(float(x[k]))), (k, x[k], y[k])
PY
then ok; else ko "feet"; fi

# A horizontal plan heading east and a bore drilled straight at 1° below it (inclination 89°,
# azimuth 91°): at md L it is L·sin 1° low, L·cos 1°·sin 1° to the right (south) of the
# plan, abreast of the plan's md L·cos² 1° (closed form, to 1 mm).
printf 'md,inclination_deg,azimuth_true_deg\n0,90,90\n500,90,90\n' > "$tmp/plan.csv"
printf 'md,inclination_deg,azimuth_true_deg\n0,89,91\n100,89,91\n200,89,91\n300,89,91\n' > "$tmp/bore.csv"
"$bin" path "$tmp/bore.csv" --model "$w.model.csv" --reference "$w.reference.json" --plan "$tmp/plan.csv" \
    -o "$tmp/dev.csv" > /dev/null
if /usr/bin/python3 - "$tmp/dev.csv" <<'PY'
import csv, math, sys
s = math.sin(math.radians(1)); c = math.cos(math.radians(1))
for r in csv.DictReader(open(sys.argv[1])):
    L = float(r["md"])
    assert abs(float(r["high_m"]) + L * s) < 1e-3, r
    assert abs(float(r["right_m"]) - L * s * c) < 1e-3, r
    assert abs(float(r["plan_md_m"]) - L * c * c) < 1e-3, r
    if L > 0:
        assert abs(float(r["high_in_sigma"]) - float(r["high_m"]) / float(r["sigma_high_m"])) < 2e-3, r
PY
then ok; else ko "plan"; fi

# A survey result with md_m (a simulated crossing's stations, surveyed): its magnetic azimuth
# turned by the reference's declination (5°), its md in metres whatever the reference's units.
"$bin" simulate -o "$tmp/proc.csv" --bore "$tmp/st.csv" --heading 60 --length 300 > /dev/null
"$bin" calibrate "$tmp/proc.csv" -o "$tmp/cal.json" -q
"$bin" survey "$tmp/st.csv" --calibration "$tmp/cal.json" -o "$tmp/survey.csv" > /dev/null
"$bin" path "$tmp/survey.csv" --model "$w.model.csv" --reference "$2/hdd/reference.json" -o "$tmp/sp.csv" > /dev/null
if /usr/bin/python3 - "$tmp/survey.csv" "$tmp/sp.csv" <<'PY'
import csv, sys
s = list(csv.DictReader(open(sys.argv[1]))); p = list(csv.DictReader(open(sys.argv[2])))
assert len(s) == len(p) > 20
for a, b in zip(s, p):
    assert abs(float(a["md_m"]) - float(b["md"])) < 1e-9
    assert abs((float(a["azimuth_deg"]) + 5 - float(b["azimuth_true_deg"]) + 180) % 360 - 180) < 1e-3, (a["azimuth_deg"], b["azimuth_true_deg"])
    assert abs(float(a["inclination_deg"]) - float(b["inclination_deg"])) < 1e-3
PY
then ok; else ko "survey result as stations"; fi

# Without --model the ISCWSA MWD Rev5 model built in: the same path as the Rev5 example's table.
"$bin" path "$data/mwd-rev5.example-1.wellpath.csv" --reference "$data/mwd-rev5.example-1.reference.json" -o "$tmp/nomodel.csv" > "$tmp/nomodel.out"
"$bin" path "$data/mwd-rev5.example-1.wellpath.csv" --reference "$data/mwd-rev5.example-1.reference.json" \
  --model "$data/mwd-rev5.example-1.model.csv" -o "$tmp/withmodel.csv" > /dev/null
if grep -q "^model built-in (ISCWSA MWD Rev5): 35 terms" "$tmp/nomodel.out" && /usr/bin/python3 - "$tmp/nomodel.csv" "$tmp/withmodel.csv" <<'PY'
import csv, sys
a, b = (list(csv.DictReader(open(f))) for f in sys.argv[1:3])
assert len(a) == len(b)
for x, y in zip(a, b):
    for k in ("north_m", "east_m", "tvd_m", "nn_m2", "ee_m2", "vv_m2"):
        assert abs(float(x[k]) - float(y[k])) <= 1e-6 * max(1.0, abs(float(y[k]))), (k, x[k], y[k])
PY
then ok; else ko "path without --model"; fi

# Bad inputs: one line naming the file (line, column), exit 2, no output.
bad() {  # name, expected text, args...
  local name=$1 text=$2; shift 2
  rm -f "$tmp/out.csv"
  set +e; "$bin" path "$@" -o "$tmp/out.csv" > /dev/null 2> "$tmp/err"; rc=$?; set -e
  if [[ $rc -eq 2 && ! -e "$tmp/out.csv" && $(wc -l < "$tmp/err") -eq 1 ]] && grep -q -- "$text" "$tmp/err"; then ok
  else ko "$name (rc $rc): $(cat "$tmp/err")"; fi
}
bad_stations() {  # name, expected text, file name, station rows after the header
  local name=$1 text=$2 file=$tmp/$3; shift 3
  { echo "md,inclination_deg,azimuth_true_deg"; printf '%s\n' "$@"; } > "$file"
  bad "$name" "$text" "$file" --model "$w.model.csv" --reference "$w.reference.json"
}
bad_stations "md not increasing" "dup.csv:4:1: the measured depth must increase" dup.csv 0,0,0 30,2,10 30,3,10
bad_stations "inclination out of range" "inc.csv:3:4: an inclination lies" inc.csv 0,0,0 30,200,10
bad_stations "180° dogleg" "round.csv:3:4: the course turns the bore round" round.csv 0,0,0 30,180,0
bad_stations "absurd depth" "deep.csv:3:1: a measured depth beyond 100 km" deep.csv 0,0,0 1e300,10,0
# An HDD crossing written in radians (a vertical well 993 m deep if taken for degrees), a course
# that bends 92° in 9.6 m (no drill string bends beyond 30°/30 m).
bad_stations "angles in radians" "rad.csv:1:[0-9]*: .*the angles look like radians" rad.csv 0,1.36,1.57 9.6,1.37,1.57 19.2,1.40,1.58 \
  28.8,1.45,1.58 38.4,1.50,1.58
bad_stations "a dogleg beyond any bend" "bend.csv:4:[0-9]*: the course from md 9.6 bends 92.0° in 9.6 m" bend.csv 0,78,90 9.6,78,90 19.2,170,90
# Tie-ons no bore has: exit 64, one line.
for t in "0,78,720,0,0,0:the azimuth 720° lies outside" "0,78,-90,0,0,0:the azimuth -90° lies outside" \
         "0,180,90,0,0,0:the inclination 180° lies outside" "-100,78,90,0,0,0:the md -100 is negative" \
         "0,78,90,0,0,-1e5:the TVD -100000 m lies beyond 20 km"; do
  set +e; "$bin" path "$w.wellpath.csv" --model "$w.model.csv" --reference "$w.reference.json" --tie-on "${t%%:*}" \
    -o "$tmp/out.csv" > /dev/null 2> "$tmp/err"; rc=$?; set -e
  if [[ $rc -eq 64 && ! -e "$tmp/out.csv" && $(wc -l < "$tmp/err") -eq 1 ]] && grep -qF -- "${t#*:}" "$tmp/err"; then ok
  else ko "tie-on ${t%%:*} (rc $rc): $(cat "$tmp/err")"; fi
done
sed 's/^6,ABZ,\(.*\),0.004,m\/s2,/6,ABZ,\1,0.004,furlong,/' "$w.model.csv" > "$tmp/unit.model.csv"
bad "unknown unit" "unit.model.csv:7:.*unknown unit 'furlong'" "$w.wellpath.csv" --model "$tmp/unit.model.csv" --reference "$w.reference.json"
sed 's/-Sin(Inc) \/ Gfield/-Sin(Incl) \/ Gfield/' "$w.model.csv" > "$tmp/name.model.csv"
bad "unknown variable" "name.model.csv:7:.*incl" "$w.wellpath.csv" --model "$tmp/name.model.csv" --reference "$w.reference.json"
sed 's/"Dip (deg)": 72/"Dip (deg)": 95/' "$w.reference.json" > "$tmp/dip.json"
bad "dip out of range" "dip.json: Dip (deg): 95° lies outside -89.9…89.9°" "$w.wellpath.csv" --model "$w.model.csv" --reference "$tmp/dip.json"
sed 's/,S,1,0,0,,0,-Sin(Inc)/,Q,1,0,0,,0,-Sin(Inc)/' "$w.model.csv" > "$tmp/prop.model.csv"
bad "unknown propagation" "unsupported propagation 'Q'" "$w.wellpath.csv" --model "$tmp/prop.model.csv" --reference "$w.reference.json"
printf '{"reference": {"G (m/s2)": 9.8, "Btotal (nT)": 50000, "Dip (deg)": 60}}' > "$tmp/nodec.json"
bad "missing declination" "nodec.json: Declination (deg): missing" "$w.wellpath.csv" --model "$w.model.csv" --reference "$tmp/nodec.json"
printf 'Code,Magnitude,Units,Prop.,Depth Formula,Inclination Formula,Azimuth Formula\nX,1,deg,S,0,Sqr(-1),0\n' > "$tmp/nan.model.csv"
bad "formula not finite" "nan.model.csv:2:13: term X: its inclination formula is nan at md 30" "$w.wellpath.csv" --model "$tmp/nan.model.csv" --reference "$w.reference.json"
# A term singular at vertical without singularity formulas: refused at the term's line.
sed "s/,0,Abs(Sin(Inc)),0,,,/,0,1 \/ Sin(Inc),0,,,/" "$w.model.csv" > "$tmp/sing.model.csv"
bad "singular without formulas" "sing.model.csv:31:98: term XYM1: its inclination formula is inf at md 30: .*no singularity formulas" "$w.wellpath.csv" --model "$tmp/sing.model.csv" --reference "$w.reference.json"
cp "$w.wellpath.csv" "$tmp/in.csv"; before=$(sha256sum < "$tmp/in.csv")
set +e; "$bin" path "$tmp/in.csv" --model "$w.model.csv" --reference "$w.reference.json" -o "$tmp/in.csv" 2>/dev/null; rc=$?; set -e
if [[ $rc -ne 0 && $(sha256sum < "$tmp/in.csv") == "$before" ]]; then ok; else ko "output over input"; fi
finish
[[ $fail -eq 0 ]]
