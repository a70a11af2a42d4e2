#!/usr/bin/env bash
# A crossing through the drill string's interference. simulate --bore with a BHA of
# interference.md's geometry (two poles, cross-axial fields) at a site whose local field is
# drawn within the WMM2025's σ of the model → calibrate the unit's procedure → survey with the
# model's reference (reference --site) and --interference auto|dual|msa. Checks against the
# simulator's truth: the corrected azimuths' RMS error within 1.5× that of the same crossing
# without interference + 0.03°, their 2σ coverage 80–99.5 % in one run (88–99.5 % pooled over runs in
# tests/navigation/survey/test_interference.cpp), the uncorrected ones far off; the
# estimate's axial fields at the magnetometers within 4σ of the truth; EST.json's layout; bad
# BHA files and modes refused in one line with no output.
set -eu
bin=$1
source "$(dirname "$0")/lib.sh"
cat > "$tmp/bha.json" <<'JSON'
{"format": "hddcal.bha.v1",
 "mag_positions_m": {"mag1": 0.5, "mag2": -0.5},
 "steel_ahead_m": 2.0,
 "steel_behind_m": -2.5}
JSON
site=(--site 50.1,14.4,300 --date 2027-06-01)
"$bin" reference "${site[@]}" -o "$tmp/ref.json" > /dev/null
check() {  # survey csv, truth json, clean survey csv, clean truth json, label
  /usr/bin/python3 - "$@" <<'PY'
import csv, json, math, sys
def errors(sv, tr, col="azimuth_deg"):
    rows = list(csv.DictReader(open(sv)))
    st = json.load(open(tr))["stations"]
    return rows, [(float(r[col]) - s["azimuth_deg"] + 180) % 360 - 180 for r, s in zip(rows, st)]
rows, e = errors(sys.argv[1], sys.argv[2])
_, e0 = errors(sys.argv[3], sys.argv[4])
_, u = errors(sys.argv[1], sys.argv[2], "azimuth_uncorrected_deg")
rms = lambda v: math.sqrt(sum(x * x for x in v) / len(v))
cov = sum(abs(x) <= 2 * float(r["sigma_azimuth_deg"]) for x, r in zip(e, rows)) / len(e)
print(f"{sys.argv[5]}: RMS corrected {rms(e):.4f}°, without interference {rms(e0):.4f}°, uncorrected {rms(u):.4f}°, 2σ coverage {cov:.3f}")
assert rms(e) <= 1.5 * rms(e0) + 0.03, "RMS"
# One run's coverage moves with the error of its common estimate (all its stations share it):
# the 88–99.5 % coverage goal is checked pooled over runs (tests/navigation/survey/test_interference.cpp);
# a single run must still not be confidently wrong.
assert 0.80 <= cov <= 0.995, "coverage"
assert rms(u) > 5 * rms(e), "uncorrected"
PY
}
for heading in 90 315; do
  for mode in auto dual msa; do
    n=h$heading
    "$bin" simulate -o "$tmp/$n.proc.csv" --bore "$tmp/$n.st.csv" --bore-truth "$tmp/$n.truth.json" --heading $heading \
        --bha "$tmp/bha.json" --poles 1200,-900 --cross-axial 20,-30,15,10 "${site[@]}"
    "$bin" simulate -o "$tmp/$n.p0.csv" --bore "$tmp/$n.st0.csv" --bore-truth "$tmp/$n.truth0.json" --heading $heading "${site[@]}"
    "$bin" calibrate "$tmp/$n.proc.csv" -o "$tmp/$n.cal.json" -q
    "$bin" survey "$tmp/$n.st.csv" --calibration "$tmp/$n.cal.json" --reference "$tmp/ref.json" --bha "$tmp/bha.json" \
        --interference $mode -o "$tmp/$n.$mode.csv" --interference-out "$tmp/$n.$mode.json" > "$tmp/$n.$mode.out"
    "$bin" survey "$tmp/$n.st0.csv" --calibration "$tmp/$n.cal.json" -o "$tmp/$n.clean.csv" > /dev/null
    if check "$tmp/$n.$mode.csv" "$tmp/$n.truth.json" "$tmp/$n.clean.csv" "$tmp/$n.truth0.json" "heading $heading $mode"; then ok
    else ko "heading $heading $mode: accuracy"; fi
    # The estimate's axial field at each magnetometer against the truth's (1200/9 + 900/2.25 at
    # mag1, 1200/4 + 900/6.25 at mag2: 533.3 and 444.0 nT).
    if /usr/bin/python3 - "$tmp/$n.$mode.json" "$tmp/$n.truth.json" <<'PY'
import json, sys
e, t = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert e["format"] == "hddcal.interference.v1" and e["mode"] in ("auto", "dual", "msa")
terms = {x["name"]: x for x in e["terms"]}
for mag in ("mag1", "mag2"):
    est, true = terms[f"{mag} axial field"], t["cfg"]["interference_H_nT"][mag][0]
    assert est["determined"], est
    assert abs(est["value"] - true) <= 4 * est["sigma"] + 2.0, (mag, est, true)  # + the calibration's offset σ
n = len(e["theta"]["names"])
assert len(e["theta"]["covariance"]) == n and all(len(r) == n for r in e["theta"]["covariance"])
assert e["stations"] > 100 and e["stations_rejected"] == []
PY
    then ok; else ko "heading $heading $mode: EST.json"; fi
  done
done
grep -q "mag1 axial field" "$tmp/h90.auto.out" && ok || ko "the terminal shows the terms"

# The unit's tool model with AMIL sized by what the run left (export --interference): the mean
# magnetometer's axial σ instead of Rev5's 220 nT; path then shows what the correction bought:
# the horizontal 95 % ellipse at the exit of the East crossing shrinks.
"$bin" export "$tmp/h90.cal.json" --format owsg -o "$tmp/tool.model.csv" > /dev/null
"$bin" export "$tmp/h90.cal.json" --format owsg --interference "$tmp/h90.auto.json" -o "$tmp/tooli.model.csv" > "$tmp/exp.out"
if /usr/bin/python3 - "$tmp/tool.model.csv" "$tmp/tooli.model.csv" "$tmp/h90.auto.json" <<'PY'
import csv, json, sys
amil = lambda f: next(float(r["Magnitude"]) for r in csv.DictReader(open(f)) if r["Code"] == "AMIL")
e = json.load(open(sys.argv[3]))
sig = {t["name"]: t["sigma"] for t in e["terms"]}
assert amil(sys.argv[1]) == 220.0
# The mean of two axial fields: at most the larger σ, at least half of it.
own = amil(sys.argv[2])
assert 0.5 * max(sig["mag1 axial field"], sig["mag2 axial field"]) <= own <= max(sig["mag1 axial field"], sig["mag2 axial field"]) + 1e-6, own
PY
then ok; else ko "export --interference: AMIL"; fi
"$bin" path "$tmp/h90.auto.csv" --model "$tmp/tool.model.csv" --reference "$tmp/ref.json" -o "$tmp/p_generic.csv" > /dev/null
"$bin" path "$tmp/h90.auto.csv" --model "$tmp/tooli.model.csv" --reference "$tmp/ref.json" -o "$tmp/p_own.csv" > /dev/null
if /usr/bin/python3 - "$tmp/p_generic.csv" "$tmp/p_own.csv" <<'PY'
import csv, sys
last = lambda f: list(csv.DictReader(open(f)))[-1]
g, o = last(sys.argv[1]), last(sys.argv[2])
print(f"exit: 95 % major axis {float(g['ellipse_major_m']):.2f} m with AMIL 220 nT, {float(o['ellipse_major_m']):.2f} m with the run's")
assert float(o["ellipse_major_m"]) < 0.9 * float(g["ellipse_major_m"])
PY
then ok; else ko "path: the correction shrinks the ellipse"; fi

# Bad input: one line, a non-zero exit, no output.
refuse() {  # expected exit, expected text, args...
  local code=$1 text=$2; shift 2
  rm -f "$tmp/out.csv"
  set +e; "$bin" survey "$@" -o "$tmp/out.csv" > "$tmp/o" 2> "$tmp/e"; local rc=$?; set -e
  if [ "$rc" = "$code" ] && grep -q "$text" "$tmp/e" && [ "$(wc -l < "$tmp/e")" = 1 ] && [ ! -e "$tmp/out.csv" ]; then ok
  else ko "refuse $text: rc $rc $(cat "$tmp/e")"; fi
}
st=$tmp/h90.st.csv; cal=$tmp/h90.cal.json
echo '{"format": "hddcal.bha.v1", "mag_positions_m": {"mag1": 2.5, "mag2": -0.5}, "steel_ahead_m": 2.0}' > "$tmp/bad1.json"
refuse 2 "not behind the steel ahead" "$st" --calibration "$cal" --bha "$tmp/bad1.json" --interference auto --reference "$tmp/ref.json"
echo '{"format": "hddcal.bha.v1", "mag_positions_m": {"mag1": 0.5}, "steel_ahead_m": 2.0}' > "$tmp/bad2.json"
refuse 2 "bad2.json: no position for magnetometer 'mag2', which .*h90.st.csv has" "$st" --calibration "$cal" --bha "$tmp/bad2.json" --interference auto --reference "$tmp/ref.json"
echo '{"format": "hddcal.bha.v1", "mag_positions_m": {"mag1": "near"}, "steel_ahead_m": 2.0}' > "$tmp/bad3.json"
refuse 2 "expected a number" "$st" --calibration "$cal" --bha "$tmp/bad3.json" --interference auto
refuse 64 "msa: a reference field is needed" "$st" --calibration "$cal" --interference msa
refuse 64 "interference off" "$st" --calibration "$cal" --bha "$tmp/bha.json"
refuse 64 "interference" "$st" --calibration "$cal" --interference always

# Readings the calibration does not fit: exit 3 with the misfit's size and likely cause, never
# an abort. No calibration at all; another unit's (the random preset, up to 3° askew); the
# unit's own with its accelerometer's y offset moved by 10 mg and by 5 mg (15–30σ of its noise).
"$bin" simulate -o "$tmp/other.csv" --preset random --seed 77 > /dev/null
"$bin" calibrate "$tmp/other.csv" -o "$tmp/other.json" -q
for mode in auto dual msa; do
  refuse 3 "do not fit the run's model: acc median residual" "$st" --bha "$tmp/bha.json" --interference $mode --reference "$tmp/ref.json"
  refuse 3 "another unit" "$st" --calibration "$tmp/other.json" --bha "$tmp/bha.json" --interference $mode --reference "$tmp/ref.json"
done
for moved in 10 5; do
  /usr/bin/python3 - "$cal" "$tmp/moved$moved.json" "$moved" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
c["sensors"]["acc"]["offset"][1] += float(sys.argv[3])
json.dump(c, open(sys.argv[2], "w"))
PY
  refuse 3 "acc median residual [0-9.]* mg" "$st" --calibration "$tmp/moved$moved.json" --bha "$tmp/bha.json" --interference auto --reference "$tmp/ref.json"
done

# An estimate's file for export --interference: a negative σ, a value null, a mode no estimate
# has: refused in one line naming the file (exit 2), nothing written.
for bad in 'e["terms"][0]["sigma"] = -1:must be ≥ 0' 'e["terms"][1]["value"] = None:terms[1].value: expected a number' \
           'e["mode"] = "bogus":must be "auto", "dual" or "msa"' 'e["theta"]["covariance"][0][0] = -5:a negative variance'; do
  /usr/bin/python3 - "$tmp/h90.auto.json" "$tmp/badest.json" "${bad%%:*}" <<'PY'
import json, sys
e = json.load(open(sys.argv[1]))
exec(sys.argv[3])
json.dump(e, open(sys.argv[2], "w"))
PY
  rm -f "$tmp/x.model.csv"; set +e
  "$bin" export "$cal" --format owsg --interference "$tmp/badest.json" -o "$tmp/x.model.csv" > /dev/null 2> "$tmp/e"; rc=$?; set -e
  if [ "$rc" = 2 ] && grep -qF "badest.json: " "$tmp/e" && grep -qF "${bad#*:}" "$tmp/e" && [ ! -e "$tmp/x.model.csv" ]; then ok
  else ko "export --interference ${bad%%:*}: rc $rc $(cat "$tmp/e")"; fi
done

echo "interference: $pass passed, $fail failed"
[ "$fail" = 0 ]
