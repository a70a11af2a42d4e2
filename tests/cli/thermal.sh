#!/usr/bin/env bash
# A unit whose offsets and sensitivities drift with temperature. simulate --thermal
# (its own drift model) → calibrate --thermal → survey of stations at 10, 25, 45 and 75 °C.
# Checks against the simulator's truth: the compensated azimuth at 75 °C as accurate as at
# 25 °C, the uncompensated one tenths of a degree off; the thermal column; a unit that does not
# drift gets no terms and the calibration without --thermal; the C header carries the arrays and
# compiles; the report draws the temperature page; bad input refused in one line, nothing written.
set -eu
bin=$1
source "$(dirname "$0")/lib.sh"
cd "$tmp"
"$bin" simulate --thermal u --preset random --seed 6 > /dev/null
"$bin" calibrate u.procedure.csv --thermal u.thermal.csv -o cal.json --report rep.html > out.txt
"$bin" calibrate u.procedure.csv -o cal0.json -q
check "console: the thermal terms" grep -q "^thermal: T_ref 25.0 °C, 7 temperatures over -10.0 … 80.0 °C" out.txt
"$bin" survey u.stations.csv --calibration cal.json -o s.csv > /dev/null
"$bin" survey u.stations.csv --calibration cal0.json -o s0.csv > /dev/null
verify() {
  /usr/bin/python3 - "$@" <<'PY'
import csv, json, math, sys
truth = json.load(open("u.truth.json"))["stations"]
def rms(path, T):
    rows = list(csv.DictReader(open(path)))
    assert len(rows) == len(truth)
    d = [((float(r["azimuth_deg"]) - t["azimuth_deg"] + 180) % 360 - 180) for r, t in zip(rows, truth) if t["temperature_c"] == T]
    return math.sqrt(sum(x * x for x in d) / len(d)), rows
c25, rows = rms("s.csv", 25.0)
c75, _ = rms("s.csv", 75.0)
u75, rows0 = rms("s0.csv", 75.0)
print(f"azimuth rms: compensated 25 °C {c25:.4f}°, 75 °C {c75:.4f}°; uncompensated 75 °C {u75:.4f}°")
assert all(r["thermal"] == "compensated" for r in rows), "the thermal column"
# Without thermal terms the calibration keeps the procedure's temperature (25 °C): a station away
# from it is "uncompensated", its σ grown by the assumed drift (0.1 mg, 3 nT, 100 ppm per °C over √3)
# × |ΔT|, so that its error in σ units stays about one (without: 8–11 at 75 °C).
assert json.load(open("cal0.json"))["procedure_temperature_c"] == 25.0
assert all(r["thermal"] == "uncompensated" for r in rows0), "the thermal column without thermal terms"
for T in (10.0, 45.0, 75.0):
    for k, sk in (("azimuth_deg", "sigma_azimuth_deg"), ("inclination_deg", "sigma_inclination_deg")):
        z = [((float(r[k]) - t[k] + 180) % 360 - 180) / float(r[sk]) for r, t in zip(rows0, truth) if t["temperature_c"] == T]
        zr = math.sqrt(sum(x * x for x in z) / len(z))
        print(f"uncompensated {T:.0f} °C {k}: error/σ RMS {zr:.2f}")
        assert 0.3 <= zr <= 1.5, (T, k, zr)
# One unit, 25 stations per temperature: the goal of 1.3 × + 0.01° with 0.02° for the sampling.
assert c75 <= 1.3 * c25 + 0.03, "compensated at 75 °C"
assert u75 > 0.15, "the drift is real"
PY
}
check "survey against the truth" verify
# A chamber that ramps (140 temperatures 0.5 °C apart, one shot each) is a valid thermal
# recording: its shots group into temperatures 1 °C wide (about 47), not chained into one.
ramp=$(/usr/bin/python3 -c "print(','.join(str(-10 + 0.5 * i) for i in range(140)))")
"$bin" simulate --thermal r --preset random --seed 6 --chamber-temperatures "$ramp" --shots-per-temperature 1 > /dev/null
"$bin" calibrate r.procedure.csv --thermal r.thermal.csv -o rcal.json > rout.txt
check "a ramp: 40–50 temperatures" grep -qE "^thermal: T_ref 25.0 °C, 4[0-9] temperatures over -10.0 … 59.5 °C" rout.txt
check "report: the temperature page" grep -q '"thermal":{"reference_c"' rep.html
"$bin" export cal.json --format c-header -o c.h
check "C header: the thermal arrays" grep -q "HDDCAL_MAG1_TH_SENSITIVITY\[3\]\[3\]" c.h
check "C header: T_ref and the range" grep -q "#define HDDCAL_T_MAX_C 80" c.h
if command -v cc > /dev/null; then check "C header compiles" cc -fsyntax-only -Wall -Werror -x c c.h; fi
# A unit that does not drift: no terms, and every number of the calibration as without --thermal.
"$bin" simulate --thermal n --preset random --seed 6 --drift-scale 0 > /dev/null
"$bin" calibrate n.procedure.csv --thermal n.thermal.csv -o ncal.json -q
"$bin" calibrate n.procedure.csv -o ncal0.json -q
same() {
  /usr/bin/python3 - <<'PY'
import json
a, b = json.load(open("ncal.json")), json.load(open("ncal0.json"))
assert a["thermal"]["terms"] == [], a["thermal"]["terms"]
for name, s in a["sensors"].items():
    assert "thermal" not in s, name
    assert s["misalignment_deg"] == b["sensors"][name]["misalignment_deg"] and s["offset"] == b["sensors"][name]["offset"], name
PY
}
check "no drift: no terms, the same calibration" same
# Bad input: one line naming the file, line and column (or the option); nothing written.
refuse() {  # label, expected text, command...
  local label=$1 text=$2; shift 2
  rm -f bad.json
  if "$@" > /dev/null 2> err.txt; then ko "$label: accepted"; return; fi
  if [ -e bad.json ]; then ko "$label: output written"; return; fi
  if [ "$(wc -l < err.txt)" != 1 ] || ! grep -q -e "$text" err.txt; then ko "$label: $(cat err.txt)"; return; fi
  ok "$label: $(cat err.txt)"
}
awk -F, -v OFS=, 'NR == 3 {$5 = "298.15"} {print}' u.thermal.csv > k.csv
refuse "a temperature in kelvin" "k.csv:3:.*temperature_c 298.15 °C is outside -60 … 200 °C" \
  "$bin" calibrate u.procedure.csv --thermal k.csv -o bad.json
awk -F, -v OFS=, '$5 == "-10.00" || $5 == "5.00" || NR == 1' u.thermal.csv > two.csv
refuse "two temperatures" "two.csv has 2 temperature(s); at least 3 are needed" \
  "$bin" calibrate u.procedure.csv --thermal two.csv -o bad.json
cut -d, -f1-3,5- u.procedure.csv > nt.csv
refuse "no T_ref" "the procedure has no temperature_c column" "$bin" calibrate nt.csv --thermal u.thermal.csv -o bad.json
check "--t-ref gives it" "$bin" calibrate nt.csv --thermal u.thermal.csv --t-ref 25 -o tref.json -q
refuse "--t-ref without --thermal" "--t-ref" "$bin" calibrate u.procedure.csv --t-ref 25 -o bad.json
finish
