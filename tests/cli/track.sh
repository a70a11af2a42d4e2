#!/usr/bin/env bash
# track and survey through the CLI on the shared example: the columns of formats.md, and the
# calibrated coil positions within 1 % of the range of the truth.
set -eu
bin=$1; data=$2
source "$(dirname "$0")/lib.sh"
"$bin" calibrate "$data/paper-unit.procedure.csv" -o "$tmp/cal.json" -q
"$bin" track "$data/paper-unit.tracking.csv" --calibration "$tmp/cal.json" -o "$tmp/pos.csv" --coil-noise 0.02
"$bin" survey "$data/paper-unit.tracking.csv" --calibration "$tmp/cal.json" -o "$tmp/survey.csv" --reference 48332,65.56
if /usr/bin/python3 - "$tmp/pos.csv" "$data/paper-unit.tracking.truth.json" "$tmp/survey.csv" <<'PY'
import csv, json, math, sys
rows = list(csv.DictReader(open(sys.argv[1]))); truth = json.load(open(sys.argv[2]))
for key in ("epoch", "north_m", "east_m", "down_m", "azimuth_deg", "pitch_deg", "roll_deg"):
    assert key in rows[0], key
assert len(rows) == len(truth) == 20
for r, t in zip(rows, truth):
    e = math.dist([float(r["north_m"]), float(r["east_m"]), float(r["down_m"])], [t["north_m"], t["east_m"], t["down_m"]])
    assert e <= 0.01 * t["distance_m"], (r["epoch"], e)
# Every fix carries its covariance (formats.md): for the example's 20 epochs (coil noise
# 0.02 nT, the calibration's own noise and covariance) the RMS of error/σ per component lies
# within 0.6–1.5 (its sampling 1σ for 20 draws is ~0.16), and the 95 % ellipse is ≥ 2σ_min.
for key in ("sigma_north_m", "sigma_east_m", "sigma_down_m", "cov_ne_m2", "cov_nd_m2", "cov_ed_m2",
            "ellipse_major_m", "ellipse_minor_m", "ellipse_azimuth_deg", "snr", "quality"):
    assert key in rows[0], key
for key, s in (("north_m", "sigma_north_m"), ("east_m", "sigma_east_m"), ("down_m", "sigma_down_m")):
    z = [(float(r[key]) - t[key]) / float(r[s]) for r, t in zip(rows, truth)]
    assert 0.6 < math.sqrt(sum(x * x for x in z) / len(z)) < 1.5, (key, z)
assert all(r["quality"] == "ok" for r in rows), [r["quality"] for r in rows]
s = list(csv.DictReader(open(sys.argv[3])))
for key in ("epoch", "azimuth_deg", "pitch_deg", "roll_deg", "inclination_deg", "gtotal_mg", "btotal_nT", "dip_deg"):
    assert key in s[0], key
for r, t in zip(s, truth):
    assert abs(float(r["pitch_deg"]) - t["pitch_deg"]) < 0.1
    assert abs(float(r["inclination_deg"]) - (90 + t["pitch_deg"])) < 0.1
PY
then ok; else ko "track.sh check 1"; fi

# Without a calibration, or with another unit's (the unit-b example's), no fix of the paper
# unit is "ok": each is flagged uncalibrated or magnetometers_disagree (the paper unit's
# magnetometers sit 1.3–2.9° askew: their Earth-field readings differ by ~1 000 nT across the
# axis), the uncalibrated σ that of ±3° misalignments (σ_north ≥ 1 cm, not the calibrated mm).
"$bin" calibrate "$data/unit-b.procedure.csv" -o "$tmp/calb.json" -q
"$bin" track "$data/paper-unit.tracking.csv" -o "$tmp/none.csv" --coil-noise 0.02 --acc-sigma 0.3 --mag-sigma 10
"$bin" track "$data/paper-unit.tracking.csv" --calibration "$tmp/calb.json" -o "$tmp/other.csv" --coil-noise 0.02
if /usr/bin/python3 - "$tmp/none.csv" "$tmp/other.csv" "$tmp/pos.csv" <<'PY'
import csv, sys
none, other, own = (list(csv.DictReader(open(f))) for f in sys.argv[1:4])
assert all("uncalibrated" in r["quality"] for r in none), [r["quality"] for r in none]
assert all("magnetometers_disagree" in r["quality"] for r in other), [r["quality"] for r in other]
assert all("magnetometers differ by" in r["quality_detail"] for r in other)
for a, b in zip(none, own):
    assert float(a["sigma_north_m"]) > 5 * float(b["sigma_north_m"]), (a["sigma_north_m"], b["sigma_north_m"])
PY
then ok; else ko "track without its calibration"; fi

# The run as one fix for path --fixes (--fixes-out): the ok epochs' mean turned from magnetic to
# true north by the declination (5°), their mean covariance turned likewise, at full precision;
# path reads it back.
"$bin" track "$data/paper-unit.tracking.csv" --calibration "$tmp/cal.json" -o "$tmp/pos5.csv" --coil-noise 0.02 \
  --fixes-out "$tmp/fix.csv" --md 153.6 --coil-position 12.31,150.02,0 --coil-sigma 0.02 --declination 5
if /usr/bin/python3 - "$tmp/pos5.csv" "$tmp/fix.csv" <<'PY'
import csv, math, sys
import numpy as np
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["quality"] == "ok"]
f = list(csv.DictReader(open(sys.argv[2])))
assert len(f) == 1 and float(f[0]["md"]) == 153.6 and float(f[0]["coil_sigma_m"]) == 0.02
d = math.radians(5.0)
T = np.array([[math.cos(d), -math.sin(d), 0], [math.sin(d), math.cos(d), 0], [0, 0, 1]])
mean = np.mean([[float(r["north_m"]), float(r["east_m"]), float(r["down_m"])] for r in rows], axis=0)
def cov(r, p=""):
    n, e, dn = (float(r[p + k]) for k in ("sigma_north_m", "sigma_east_m", "sigma_down_m"))
    ne, nd, ed = (float(r[k]) for k in ("cov_ne_m2", "cov_nd_m2", "cov_ed_m2"))
    return np.array([[n * n, ne, nd], [ne, e * e, ed], [nd, ed, dn * dn]])
rel = np.array([float(f[0][k]) for k in ("rel_north_m", "rel_east_m", "rel_down_m")])
assert np.max(np.abs(rel - T @ mean)) < 2e-6, (rel, T @ mean)
C = T @ np.mean([cov(r) for r in rows], axis=0) @ T.T
assert np.max(np.abs(cov(f[0]) - C)) < 1e-9 * np.max(np.abs(C)), (cov(f[0]), C)
PY
then ok; else ko "track --fixes-out"; fi
# A recording with an md_m column (the unit at two stations: epochs 0–9 at 150 m, the rest at
# 180 m): without --md, one fix per md, each the mean of its own ok epochs.
awk -F, -v OFS=, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "epoch") c = i; print $0, "md_m"; next }
                  { print $0, ($c < 10 ? 150 : 180) }' "$data/paper-unit.tracking.csv" > "$tmp/md.tracking.csv"
"$bin" track "$tmp/md.tracking.csv" --calibration "$tmp/cal.json" -o "$tmp/posmd.csv" --coil-noise 0.02 \
  --fixes-out "$tmp/fixmd.csv" --coil-position 12.31,150.02,0 --declination 5
if /usr/bin/python3 - "$tmp/posmd.csv" "$tmp/fixmd.csv" <<'PY'
import csv, math, sys
import numpy as np
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["quality"] == "ok"]
f = list(csv.DictReader(open(sys.argv[2])))
assert [float(x["md"]) for x in f] == [150.0, 180.0], [x["md"] for x in f]
d = math.radians(5.0)
T = np.array([[math.cos(d), -math.sin(d), 0], [math.sin(d), math.cos(d), 0], [0, 0, 1]])
for fix, group in zip(f, (lambda e: e < 10, lambda e: e >= 10)):
    mine = [r for r in rows if group(int(r["epoch"]))]
    mean = np.mean([[float(r["north_m"]), float(r["east_m"]), float(r["down_m"])] for r in mine], axis=0)
    rel = np.array([float(fix[k]) for k in ("rel_north_m", "rel_east_m", "rel_down_m")])
    assert np.max(np.abs(rel - T @ mean)) < 2e-6, (rel, T @ mean)
PY
then ok; else ko "track --fixes-out per md_m"; fi
printf 'md,inclination_deg,azimuth_true_deg\n0,90,90\n100,90,90\n200,90,90\n' > "$tmp/line.csv"
set +e; "$bin" path "$tmp/line.csv" --reference "$data/hdd/reference.json" --model "$data/iscwsa/mwd-rev5.example-1.model.csv" \
  -o "$tmp/p.csv" --fixes "$tmp/fix.csv" > /dev/null 2> "$tmp/err.txt"; rc=$?; set -e
# The example's coil is not beside this made-up line: a verdict (exit 0) or the refusal of a fix
# that disagrees (exit 3), never a file path cannot read (exit 2).
if [ "$rc" = 0 ] || { [ "$rc" = 3 ] && grep -q "coil fixes disagree" "$tmp/err.txt"; }; then ok
else ko "path reading track's fix: rc $rc $(cat "$tmp/err.txt")"; fi
# The run's interference (track --interference EST.json): the tracking recording's Earth-field
# readings carry a drill string's field (400/300 nT axial, tens of nT across, in H, put into
# each magnetometer's sensor frame with the calibration's C_sensor_housing); tracked with the
# estimate's correction the fixes are the clean ones (within 2 mm), without it metres off.
/usr/bin/python3 - "$data/paper-unit.tracking.csv" "$tmp/cal.json" "$tmp/interf.csv" "$tmp/est.json" <<'PY'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1]))); cal = json.load(open(sys.argv[2]))
dB = {"mag1": [400.0, 30.0, -20.0], "mag2": [300.0, 10.0, 15.0]}
for m, d in dB.items():
    C = cal["sensors"][m]["C_sensor_housing"]
    s = [sum(C[i][j] * d[j] for j in range(3)) for i in range(3)]
    for r in rows:
        for i, a in enumerate("xyz"): r[f"{m}_{a}"] = f"{float(r[f'{m}_{a}']) + s[i]:.4f}"
w = csv.DictWriter(open(sys.argv[3], "w", newline=""), fieldnames=list(rows[0].keys())); w.writeheader(); w.writerows(rows)
json.dump({"format": "hddcal.interference.v1", "mode": "dual", "theta": {"names": ["a"], "covariance": [[1.0]]},
           "field_map": {"mag1": [[0], [0], [0]], "mag2": [[0], [0], [0]]}, "field_H_nT": dB,
           "terms": [{"name": "mag1 axial field", "value": 400.0, "sigma": 1.0, "determined": True}]}, open(sys.argv[4], "w"))
PY
"$bin" track "$tmp/interf.csv" --calibration "$tmp/cal.json" -o "$tmp/pos_i.csv" --coil-noise 0.02 --interference "$tmp/est.json"
"$bin" track "$tmp/interf.csv" --calibration "$tmp/cal.json" -o "$tmp/pos_u.csv" --coil-noise 0.02
if /usr/bin/python3 - "$tmp/pos.csv" "$tmp/pos_i.csv" "$tmp/pos_u.csv" <<'PY'
import csv, math, sys
clean, corr, unc = (list(csv.DictReader(open(f))) for f in sys.argv[1:4])
d = lambda a, b: math.dist([float(a[k]) for k in ("north_m", "east_m", "down_m")], [float(b[k]) for k in ("north_m", "east_m", "down_m")])
worst_c = max(d(a, b) for a, b in zip(clean, corr)); worst_u = max(d(a, b) for a, b in zip(clean, unc))
print(f"interference: corrected fixes within {worst_c:.4f} m of the clean ones, uncorrected {worst_u:.3f} m")
assert worst_c <= 0.002 and worst_u > 0.05
PY
then ok; else ko "track --interference"; fi
echo '{"format": "hddcal.interference.v1", "mode": "dual", "theta": {"covariance": [[1.0]]}, "field_map": {"mag1": [[0], [0], [0]]}, "field_H_nT": {"mag1": [1, 2, 3]}, "terms": []}' > "$tmp/est1.json"
set +e; "$bin" track "$data/paper-unit.tracking.csv" --calibration "$tmp/cal.json" -o "$tmp/x.csv" --interference "$tmp/est1.json" 2> "$tmp/err.txt"; rc=$?; set -e
if [ "$rc" = 64 ] && grep -q "no correction for magnetometer 'mag2'" "$tmp/err.txt" && [ ! -e "$tmp/x.csv" ]; then ok
else ko "--interference without mag2: rc $rc $(cat "$tmp/err.txt")"; fi
# The library names its parameters, the CLI adds its flag: a recording without the coil's moment.
head -3 "$data/paper-unit.tracking.csv" | cut -d, -f1-16 > "$tmp/nomom.csv"
set +e; "$bin" track "$tmp/nomom.csv" -o "$tmp/x.csv" 2> "$tmp/err.txt"; rc=$?; set -e
if [ "$rc" = 2 ] && grep -q "nomom.csv:2:1: no coil moment: give the coil moment (--coil-moment) or coil_m_n/e/d columns" "$tmp/err.txt"; then ok
else ko "no coil moment: rc $rc $(cat "$tmp/err.txt")"; fi
# Without an ok epoch there is no fix: one line, exit 3 (the unit-b calibration: every epoch
# magnetometers_disagree).
set +e; "$bin" track "$data/paper-unit.tracking.csv" --calibration "$tmp/calb.json" -o "$tmp/nf.csv" --fixes-out "$tmp/nf.fix.csv" \
  --md 10 --coil-position 0,0,0 --declination 0 2> "$tmp/err.txt"; rc=$?; set -e
if [ "$rc" = 3 ] && grep -q "no epoch of 20 is ok" "$tmp/err.txt" && [ ! -e "$tmp/nf.csv" ] && [ ! -e "$tmp/nf.fix.csv" ]; then ok
else ko "no ok epoch: rc $rc $(cat "$tmp/err.txt")"; fi
finish
