#!/usr/bin/env bash
# The real SAP6 recordings (tests/data/sap6, README there): calibrate, then survey; the mean
# pointing spread within the roll groups must beat the peer's linear calibration (ellipsoid
# fit then axis fit) on every recording. Its published values are the README's table.
# Non-linear terms (chosen by cross-validation): in sample never worse than hddcal's
# own linear fit (--nonlinear off); out of sample (calibrated on the static shots and one roll
# group, the other group surveyed, both ways) better than the linear fit wherever they were
# chosen; and at or below the peer's non-linear calibration (per-axis radial basis terms after
# the ellipsoid fit, the README's third column) on every recording, in sample as the peer
# measures it.
set -u
hddcal=$1; data=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
pass=0; fail=0
spread() {  # calibration procedure → mean pointing spread
  "$hddcal" survey "$2" --calibration "$1" -o "$tmp/s.csv" | sed -n 's/^mean pointing spread \([0-9.]*\)°$/\1/p'
}
held_out() {  # recording nonlinear-option → mean held-out spread over the two groups
  local sum=0 s
  for hold in A B; do
    awk -F, -v h=$hold '/^#/ || $1=="rotation" || !($1=="roll" && $2==h)' "$1" >"$tmp/train.csv"
    awk -F, -v h=$hold '/^#/ || $1=="rotation" || ($1=="roll" && $2==h)' "$1" >"$tmp/test.csv"
    "$hddcal" calibrate "$tmp/train.csv" -o "$tmp/fold.json" --nonlinear "$2" -q || return 1
    s=$(spread "$tmp/fold.json" "$tmp/test.csv"); [[ -n "$s" ]] || return 1
    sum=$(awk -v a="$sum" -v b="$s" 'BEGIN { print a + b }')
  done
  awk -v a="$sum" 'BEGIN { printf "%.3f", a / 2 }'
}
lt() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a < b) }'; }
le() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a <= b) }'; }
echo "recording | in sample: hddcal (linear) | peer linear, non-linear | out of sample: hddcal, linear | terms"
while read -r name linear nonlinear; do
  f="$data/sap6/$name.procedure.csv"
  "$hddcal" calibrate "$f" -o "$tmp/$name.json" -q || { echo "FAIL: $name calibrate"; fail=$((fail + 1)); continue; }
  "$hddcal" calibrate "$f" -o "$tmp/$name.linear.json" --nonlinear off -q || { echo "FAIL: $name calibrate --nonlinear off"; fail=$((fail + 1)); continue; }
  ours=$(spread "$tmp/$name.json" "$f"); lin=$(spread "$tmp/$name.linear.json" "$f")
  degrees=$(/usr/bin/python3 -c "
import json, sys
d = json.load(open(sys.argv[1]))
def terms(nl):  # the --nonlinear text of a triad's terms: D, D+xy or D+xz
    cross = {'y': '+xy', 'z': '+xz'}[nl['cross_coupling']['partner'][0]] if 'cross_coupling' in nl else ''
    return str(nl.get('degree', 1)) + cross
print(','.join(k + '=' + terms(v.get('nonlinearity', {})) for k, v in d['sensors'].items()))" "$tmp/$name.json")
  oos=$(held_out "$f" "$degrees") || oos=""; oos_lin=$(held_out "$f" off) || oos_lin=""
  echo "$name | $ours ($lin) | $linear, $nonlinear | $oos, $oos_lin | $degrees"
  if [[ -n "$ours" ]] && lt "$ours" "$linear"; then pass=$((pass + 1)); else echo "FAIL: $name pointing spread '$ours'° not below the peer's linear $linear°"; fail=$((fail + 1)); fi
  if [[ -n "$ours" && -n "$lin" ]] && le "$ours" "$lin"; then pass=$((pass + 1)); else echo "FAIL: $name: with terms $ours°, worse than linear $lin°"; fail=$((fail + 1)); fi
  if [[ ! "$degrees" =~ =[2-9] ]] || { [[ -n "$oos" && -n "$oos_lin" ]] && lt "$oos" "$oos_lin"; }; then pass=$((pass + 1)); else echo "FAIL: $name: terms chosen but out of sample $oos° not below linear $oos_lin°"; fail=$((fail + 1)); fi
  if [[ -n "$ours" ]] && le "$ours" "$nonlinear"; then pass=$((pass + 1)); else echo "FAIL: $name pointing spread '$ours'° above the peer's non-linear $nonlinear°"; fail=$((fail + 1)); fi
done < <(sed -n 's/^| \([A-Za-z_]*\) | \([0-9.]*\) | \([0-9.]*\) |$/\1 \2 \3/p' "$data/sap6/README.md")
[[ $pass -eq 28 ]] || { echo "FAIL: expected 4 checks on each of 7 recordings, $pass passed"; fail=$((fail + 1)); }
# The hard case (the real SAP5 recordings, tests/data/sap6/README.md): SAP5 bh, whose magnetometer leaves
# ~140 nT after a linear fit. The cross-validation sets the robust loss aside (least squares
# predicts the held-out roll groups better), gives the accelerometer degree 4, and, looking two
# changes ahead, both triads' static shots an offset of their own (acc ~14 mg, mag1 ~700 nT,
# flagged): at or below the goal of 0.20° (the peer's linear 0.458°, non-linear 0.179°, the
# instrument's 0.167°).
bh="$data/sap5/bh.procedure.csv"
if "$hddcal" calibrate "$bh" -o "$tmp/bh.json" > "$tmp/bh.txt"; then
  s=$(spread "$tmp/bh.json" "$bh"); echo "bh | $s | 0.458, 0.179"
  if [[ -n "$s" ]] && le "$s" 0.20 && grep -q "^flag robust_loss_off" "$tmp/bh.txt" &&
     [[ $(grep -c "^flag static_offset_apart" "$tmp/bh.txt") -eq 2 ]]; then pass=$((pass + 1))
  else echo "FAIL: bh spread '$s'° (the aim 0.20°), or no robust_loss_off, or not both triads' static offsets"; fail=$((fail + 1)); fi
else echo "FAIL: bh calibrate"; fail=$((fail + 1)); fi
# bh's terms move both roll groups' pointing ~1.1–1.2° from the linear fit's (beyond 3σ): the
# held-out spread within groups cannot see such a move, so it is flagged with its size. The
# sizes the flag gives (the model's group pointing) against the groups' mean pointing surveyed
# with either calibration (an independent computation from the shots): within 0.15°.
"$hddcal" calibrate "$bh" -o "$tmp/bhlin.json" -q --nonlinear off
"$hddcal" survey "$bh" --calibration "$tmp/bhlin.json" -o "$tmp/bhlin.csv" >/dev/null
"$hddcal" survey "$bh" --calibration "$tmp/bh.json" -o "$tmp/bhch.csv" >/dev/null
if /usr/bin/python3 - "$tmp/bh.json" "$tmp/bhlin.csv" "$tmp/bhch.csv" <<'PY'
import csv, json, math, re, sys
flag = [f["message"] for f in json.load(open(sys.argv[1]))["flags"] if f["code"] == "group_direction_moved"]
assert len(flag) == 1, flag
moved = {g: float(d) for g, d in re.findall(r"\b([AB]) ([0-9.]+)°", flag[0])}
def means(path):
    out = {}
    for r in csv.DictReader(open(path)):
        if r["rotation"] != "roll": continue
        A, P = math.radians(float(r["azimuth_deg"])), math.radians(float(r["pitch_deg"]))
        v = out.setdefault(r["group"], [0.0, 0.0, 0.0])
        for i, x in enumerate((math.cos(P) * math.cos(A), math.cos(P) * math.sin(A), -math.sin(P))): v[i] += x
    return {g: [x / math.hypot(*v) for x in v] for g, v in out.items()}
a, b = means(sys.argv[2]), means(sys.argv[3])
for g in ("A", "B"):
    surveyed = math.degrees(math.acos(min(1.0, sum(x * y for x, y in zip(a[g], b[g])))))
    print(f"bh group {g}: moved {moved[g]:.3f}° (flag), {surveyed:.3f}° (surveyed means)")
    assert abs(moved[g] - surveyed) <= 0.15 and moved[g] > 0.5
PY
then pass=$((pass + 1)); else echo "FAIL: bh's group move flag"; fail=$((fail + 1)); fi
# bh with five static shots (5–7 left out): too few for the magnetometer's degree-4 terms, whose
# fold fits then need a coefficient beyond 0.1 of the field (which no sensor has, and the reader
# refuses). The search must not take them: the calibration is written, read back by survey, and
# no coefficient lies beyond 0.1.
awk -F, '!($1=="static" && $3>=5)' "$bh" >"$tmp/bh5.csv"
if "$hddcal" calibrate "$tmp/bh5.csv" -o "$tmp/bh5.json" -q && s=$(spread "$tmp/bh5.json" "$tmp/bh5.csv") && [[ -n "$s" ]] &&
   /usr/bin/python3 -c "
import json, sys
d = json.load(open(sys.argv[1]))
def flat(x): return [abs(y) for z in x for y in flat(z)] if isinstance(x, list) else [abs(x)]
nl = [v['nonlinearity'] for v in d['sensors'].values() if 'nonlinearity' in v]
c = [y for n in nl for y in flat(n['coefficients']) + flat(n.get('cross_coupling', {}).get('coefficients', []))]
sys.exit(0 if all(x <= 0.1 for x in c) else 1)" "$tmp/bh5.json"; then
  pass=$((pass + 1)); echo "bh, static shots 0-4 only | $s"
else echo "FAIL: bh without static shots 5-7: no calibration the reader accepts"; fail=$((fail + 1)); fi
# The same terms given (--nonlinear mag1=4): refused with one line naming the triad, nothing written.
if ! "$hddcal" calibrate "$tmp/bh5.csv" --nonlinear mag1=4 -o "$tmp/bh5.4.json" 2>"$tmp/err.txt" &&
   grep -q "mag1: the fitted non-linearity (4) has a coefficient of" "$tmp/err.txt" && [[ ! -e "$tmp/bh5.4.json" ]]; then
  pass=$((pass + 1))
else echo "FAIL: bh5 --nonlinear mag1=4 not refused: $(cat "$tmp/err.txt")"; fail=$((fail + 1)); fi
echo "$pass passed, $fail failed"
[[ $fail -eq 0 ]]
