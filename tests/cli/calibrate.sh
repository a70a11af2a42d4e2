#!/usr/bin/env bash
# calibrate → JSON with the keys of formats.md, for both methods, and simulate → calibrate.
set -eu
bin=$1; data=$2
source "$(dirname "$0")/lib.sh"
py=/usr/bin/python3
for m in ml paper; do
  "$bin" calibrate "$data/unit-b.procedure.csv" -o "$tmp/$m.json" --method $m -q
  if $py - "$tmp/$m.json" "$data/unit-b.truth.json" "$m" <<'PY'
import json, sys
c = json.load(open(sys.argv[1])); t = json.load(open(sys.argv[2])); m = sys.argv[3]
assert c["format"] == "hddcal.calibration.v1"
tol = 0.02 if m == "ml" else 0.2   # the goals on the shared examples: ml 0.02°, paper 0.2°
for k in ("acc", "mag1", "mag2"):
    s = c["sensors"][k]
    for key in ("misalignment_deg", "sigma_deg", "offset", "unit"):
        assert key in s, (k, key)
    assert s["unit"] == ("mg" if k == "acc" else "nT")
    for a in ("azimuth", "pitch", "roll"):
        assert abs(s["misalignment_deg"][a] - t[k][a]) < tol, (m, k, a, s["misalignment_deg"][a], t[k][a])
        assert s["sigma_deg"][a] > 0
print(m, "ok")
PY
  then ok; else ko "calibrate.sh check 1"; fi
done
"$bin" simulate --preset random --seed 9 -o "$tmp/sim.csv" --truth "$tmp/sim.truth.json" --blank-angles
"$bin" calibrate "$tmp/sim.csv" -o "$tmp/sim.json" -q
if $py - "$tmp/sim.json" "$tmp/sim.truth.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1])); t = json.load(open(sys.argv[2]))
for k in ("acc", "mag1", "mag2"):
    for a in ("azimuth", "pitch", "roll"):
        d = c["sensors"][k]["misalignment_deg"][a] - t[k][a]
        assert abs(d) < 5 * c["sensors"][k]["sigma_deg"][a], (k, a, d)   # 5σ
print("simulate → calibrate ok")
PY
then ok; else ko "calibrate.sh check 2"; fi
finish
