#!/usr/bin/env bash
# The field's variation in a calibration (docs/site-field.md), from the command line: a
# procedure simulated under Boulder's real variation (tests/data/geomag/iaga2002, 2014-11-02
# 14:00 UTC, 38 nT in the hour) with each step's time_utc; `calibrate --base-station` with the
# same files removes it (what it removed, 20–60 nT, in the calibration's "base_station") and
# gives the misalignments of the same procedure under a constant field within 1.25× + 0.005°;
# without it the calibration carries field_varied. The refusals: a step without a time, a base
# station that does not cover the procedure, --declination without --base-station, a start
# that is not UTC; each one line, no output. Reference shots: the same kind of unit on a staked
# line at 63.2° under a declination of 10.3° (the WMM says about 7.9° at the site), spot 3 over
# steel: `reference --shots` gives the declination within 3σ, leaves spot 3 out naming it, puts
# the WMM's values beside with the difference in σ and a warning beyond 4σ; its REFERENCE.json
# is read as any other (`path --reference`).
set -eu
bin=$1; data=$2
source "$(dirname "$0")/lib.sh"
cd "$tmp"
d=$data/geomag/iaga2002
bou=$d/bou20141101vmin.min,$d/bou20141102vmin.min
"$bin" simulate --preset random --seed 2 --mag-noise 3 -o varied.csv --truth truth.json --base-station "$bou" \
  --start 2014-11-02T14:00:00Z --field-declination 8.9
"$bin" simulate --preset random --seed 2 --mag-noise 3 -o constant.csv --start 2014-11-02T14:00:00Z
if head -1 varied.csv | grep -q ",time_utc," && sed -n 2p varied.csv | grep -q ",2014-11-02T14:00:00.000Z,"; then ok
else ko "the procedure without its times: $(head -2 varied.csv)"; fi
"$bin" calibrate varied.csv -o with.json -q --base-station "$bou"
"$bin" calibrate varied.csv -o without.json -q
"$bin" calibrate constant.csv -o constant.json -q
# WITH WITHOUT CONSTANT TRUTH STATION MIN_NT MAX_NT: the calibration with the base station names
# it and its range; field_varied without it only; its worst misalignment error within 1.25× +
# 0.005° of the same procedure's under a constant field.
compare_base_station() {
  /usr/bin/python3 - "$@" <<'PY'
import json, sys
w, wo, c, t = (json.load(open(f)) for f in sys.argv[1:5])
station, lo, hi = sys.argv[5], float(sys.argv[6]), float(sys.argv[7])
b = w["base_station"]
assert b["station"] == station and lo < b["range_nT"] < hi, b
codes = lambda cal: [f["code"] for f in cal["flags"]]
assert "field_varied" in codes(wo) and "field_varied" not in codes(w) and "field_varied" not in codes(c), (codes(wo), codes(c))
def worst(cal):
    return max(abs(cal["sensors"][name]["misalignment_deg"][a] - t[name][a])
               for name in ("acc", "mag1", "mag2") for a in ("azimuth", "pitch", "roll"))
print(f"{station}: worst misalignment error with the base station {worst(w):.4f}°, without {worst(wo):.4f}°, constant field {worst(c):.4f}°")
assert worst(w) <= 1.25 * worst(c) + 0.005
PY
}
check "calibrate --base-station" compare_base_station with.json without.json constant.json truth.json BOU 20 60
check "the base station's record: its start and duration" /usr/bin/python3 -c '
import json, sys; b = json.load(open("with.json"))["base_station"]
assert b["elements"] == "vector" and b["start_utc"] == "2014-11-02T14:00:00.000Z" and b["duration_s"] == 47 * 60, b'


refused() {  # name, exit code, text, args
  local name=$1 want=$2 text=$3; shift 3
  set +e; "$bin" "$@" > /dev/null 2> err; local rc=$?; set -e
  if [[ $rc -eq $want && $(wc -l < err) -eq 1 ]] && grep -qF -- "$text" err && [[ ! -e x.json ]]; then ok
  else ko "$name (rc $rc): $(cat err)"; fi
}
grep -v "^roll,5," varied.csv | sed 's/^roll,4,60,2014-11-02T14:04:00.000Z/roll,4,60,/' > untimed.csv
refused "a step without a time" 64 "step 4 of the roll rotation (line 6) has no time" calibrate untimed.csv -o x.json --base-station "$bou"
refused "a base station that does not cover the procedure" 64 "does not cover the recording" calibrate varied.csv -o x.json --base-station "$d/bou20141101vmin.min"
refused "--declination without --base-station" 64 "--declination" calibrate varied.csv -o x.json --declination 9
refused "a start not in UTC" 64 "not in UTC" calibrate constant.csv -o x.json --start 2014-11-02T14:00:00+01:00

"$bin" simulate --preset random --seed 5 -o unit.csv --reference-shots shots.csv --shots-line 63.2 --shots-declination 10.3 \
  --steel-spot 3
"$bin" calibrate unit.csv -o unit.json -q
"$bin" reference --shots shots.csv --calibration unit.json --line-azimuth 63.2,0.05 --site 40.1,-105.2,1600 --date 2026-06-01 \
  -o ref.json > ref.txt
if /usr/bin/python3 - ref.json <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["Source"] == "reference shots", r
assert abs(r["Declination (deg)"] - 10.3) <= 3 * r["Declination sigma (deg)"], r
spots = {s["Spot"]: s for s in r["Spots"]}
assert not spots["spot3"]["Used"] and "from the other spots" in spots["spot3"]["Left out"], spots["spot3"]
assert all(s["Used"] for n, s in spots.items() if n != "spot3")
assert 7 < r["Model Declination (deg)"] < 9 and r["Declination difference (sigma)"] > 4 and "Warning" in r, r
PY
then ok; else ko "reference --shots: $(cat ref.txt)"; fi
w=$data/iscwsa/mwd-rev5.example-1
check "path reads the shots' REFERENCE.json" "$bin" path "$w.wellpath.csv" --model "$w.model.csv" --reference ref.json -o p.csv
refused "--shots without --calibration" 64 "--calibration" reference --shots shots.csv --line-azimuth 63.2 -o x.json
cut -d, -f1,3- shots.csv > nodir.csv
refused "shots without a direction" 2 "need a 'direction' column" reference --shots nodir.csv --calibration unit.json --line-azimuth 63.2 -o x.json

# The survey of a crossing drilled under the variation (simulate --job --job-base-station): the
# stations carry time_utc; `survey --base-station` removes tens of nT from them and turns their
# azimuths by hundredths of a degree (the declination turning through the afternoon).
"$bin" simulate --job drilled --seed 100 --job-base-station "$bou" > /dev/null
"$bin" calibrate drilled/unit.procedure.csv -o drilled.json -q
"$bin" survey drilled/stations.csv --calibration drilled.json -o plain.csv > /dev/null
"$bin" survey drilled/stations.csv --calibration drilled.json -o based.csv --base-station "$bou" > based.txt
if grep -q "^base station BOU: the field's variation since .* removed, up to [1-9][0-9]" based.txt && /usr/bin/python3 - plain.csv based.csv <<'PY'
import csv, sys
a, b = (list(csv.DictReader(open(f))) for f in sys.argv[1:3])
d = max(abs((float(x["azimuth_deg"]) - float(y["azimuth_deg"]) + 180) % 360 - 180) for x, y in zip(a, b))
assert 0.01 < d < 1, d
PY
then ok; else ko "survey --base-station: $(cat based.txt)"; fi
refused "--base-station without --calibration" 64 "needs --calibration" survey drilled/stations.csv -o x.json --base-station "$bou"

# A synthetic storm (simulate --storm, an IAGA-2002 minute file): read as any base station's
# record; a procedure in its main phase (13 h after the start) calibrated with it lies within
# 1.25× + 0.005° of the same procedure under a constant field, and is flagged without it.
"$bin" simulate --storm storm.min --seed 3 --storm-hours 24
if head -1 storm.min | grep -q "IAGA-2002" && grep -q "^DATE       TIME         DOY     SYNX" storm.min; then ok
else ko "the storm's file: $(head -3 storm.min)"; fi
"$bin" simulate --preset random --seed 4 --mag-noise 3 -o stormy.csv --truth stormy-truth.json --base-station storm.min \
  --start 2014-11-01T13:00:00Z --field-declination 5.47
"$bin" simulate --preset random --seed 4 --mag-noise 3 -o calm.csv --start 2014-11-01T13:00:00Z
"$bin" calibrate stormy.csv -o s-with.json -q --base-station storm.min
"$bin" calibrate stormy.csv -o s-without.json -q
"$bin" calibrate calm.csv -o s-calm.json -q
check "the calibration under the synthetic storm" compare_base_station s-with.json s-without.json s-calm.json stormy-truth.json SYN 20 10000
refused "--storm-dst without --storm" 64 "--storm-dst does nothing" simulate --job x --storm-dst -100
refused "a storm with a positive Dst" 64 "--storm-dst: Value 50 not in range" simulate --storm x.min --storm-dst 50
finish
