#!/usr/bin/env bash
# The real SAP6 recordings (tests/data/sap6, README there): calibrate, then survey; the mean
# pointing spread within the roll groups must beat the peer's linear calibration (ellipsoid
# fit then axis fit) on every recording. Its published values are the README's table.
set -u
hddcal=$1; data=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
pass=0; fail=0
while read -r name linear nonlinear; do
  "$hddcal" calibrate "$data/sap6/$name.procedure.csv" -o "$tmp/$name.json" -q || { echo "FAIL: $name calibrate"; fail=$((fail + 1)); continue; }
  ours=$("$hddcal" survey "$data/sap6/$name.procedure.csv" --calibration "$tmp/$name.json" -o "$tmp/$name.csv" \
         | sed -n 's/^mean pointing spread \([0-9.]*\)°$/\1/p')
  if [[ -n "$ours" ]] && awk -v a="$ours" -v b="$linear" 'BEGIN { exit !(a < b) }'; then
    echo "ok: $name pointing spread $ours° < linear $linear° (non-linear $nonlinear°)"; pass=$((pass + 1))
  else
    echo "FAIL: $name pointing spread '$ours'° not below linear $linear°"; fail=$((fail + 1))
  fi
done < <(sed -n 's/^| \([A-Za-z_]*\) | \([0-9.]*\) | \([0-9.]*\) |$/\1 \2 \3/p' "$data/sap6/README.md")
[[ $pass -eq 7 ]] || { echo "FAIL: expected 7 recordings in the README's table, found $((pass + fail))"; fail=$((fail + 1)); }
echo "$pass passed, $fail failed"
[[ $fail -eq 0 ]]
